// The joint-space kernel: FK over one slab of an N³ grid of joint triples per dispatch,
// classified and scattered into the voxel grid of the IK map.
#import kinematics

// Dispatch: workgroup_id.y = q3 layer within the slab; workgroup_id.x + workgroup_id.z·num.x =
// chunk of 256 triples of that layer (i fastest, then j).
// JointGridParams and FkRecord in crates/gpu/src/forward_kernel.rs (layout-tested); the
// class counts' indices (FK_* and COUNT_*) and WORKGROUP come from the Rust side.
// Pipeline constant: 1 to store every triple's point and status (for the GPU-vs-CPU check).
override WRITE_POINTS: bool = false;

struct JointGrid {
    // Voxel grid: sample (0,0,0) at origin, spacing step, nx·ny·nz samples.
    origin: vec4<f32>,
    step: f32,
    nx: u32,
    ny: u32,
    nz: u32,
    // Joint grid: q = q_min + q_step·(i, j, k), i, j, k < n; this slab starts at k = k_begin.
    q_min: f32,
    q_step: f32,
    n: u32,
    k_begin: u32,
    // Voxel layers [vz_begin, vz_end) that this pass's hit buffer holds.
    vz_begin: u32,
    vz_end: u32,
    count_classes: u32,
    near_type2: f32,
    // Joint travel within which a triple is in the boundary band (one voxel's worth of
    // carriage motion): only triples deeper inside the stroke box go to `interior_hits`.
    q_band: f32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

struct FkRecord {
    x: f32,
    y: f32,
    z: f32,
    status: u32,
}

@group(0) @binding(0) var<uniform> robot: Robot;
@group(0) @binding(1) var<uniform> jgrid: JointGrid;
@group(0) @binding(2) var<storage, read_write> points: array<FkRecord>;
// Indexed by the FK_* status codes, then COUNT_NEAR_TYPE2 and COUNT_OUTSIDE_BOX.
@group(0) @binding(3) var<storage, read_write> counts: array<atomic<u32>, FK_COUNTS>;
@group(0) @binding(4) var<storage, read_write> hits: array<atomic<u32>>;
@group(0) @binding(5) var<storage, read_write> interior_hits: array<atomic<u32>>;

var<workgroup> wg_counts: array<atomic<u32>, FK_COUNTS>;

@compute @workgroup_size(WORKGROUP)
fn main(
    @builtin(workgroup_id) wg: vec3<u32>,
    @builtin(num_workgroups) num_wg: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
) {
    if (lid < FK_COUNTS) {
        atomicStore(&wg_counts[lid], 0u);
    }
    workgroupBarrier();
    let layer_len = jgrid.n * jgrid.n;
    let index = (wg.x + wg.z * num_wg.x) * WORKGROUP + lid;
    if (index < layer_len) {
        let k = jgrid.k_begin + wg.y;
        let ijk = vec3<f32>(f32(index % jgrid.n), f32(index / jgrid.n), f32(k));
        let q = vec3<f32>(jgrid.q_min) + jgrid.q_step * ijk;
        let fk = forward(robot, q);
        if (jgrid.count_classes != 0u) {
            atomicAdd(&wg_counts[fk.status], 1u);
        }
        if (fk.status == FK_OK) {
            let cell = round((fk.p - jgrid.origin.xyz) / jgrid.step);
            let inside = all(cell >= vec3<f32>(0.0))
                && all(cell < vec3<f32>(f32(jgrid.nx), f32(jgrid.ny), f32(jgrid.nz)));
            if (jgrid.count_classes != 0u) {
                if (fk.t2 < jgrid.near_type2) {
                    atomicAdd(&wg_counts[COUNT_NEAR_TYPE2], 1u);
                }
                if (!inside) {
                    atomicAdd(&wg_counts[COUNT_OUTSIDE_BOX], 1u);
                }
            }
            let v = vec3<u32>(cell);
            if (inside && v.z >= jgrid.vz_begin && v.z < jgrid.vz_end) {
                let voxel = v.x + jgrid.nx * (v.y + jgrid.ny * (v.z - jgrid.vz_begin));
                atomicAdd(&hits[voxel], 1u);
                let q_max = jgrid.q_min + jgrid.q_step * f32(jgrid.n - 1u);
                let margin = min(min(q - vec3<f32>(jgrid.q_min), vec3<f32>(q_max) - q), vec3<f32>(1e30));
                if (min(margin.x, min(margin.y, margin.z)) >= jgrid.q_band) {
                    atomicAdd(&interior_hits[voxel], 1u);
                }
            }
        }
        if (WRITE_POINTS) {
            points[wg.y * layer_len + index] = FkRecord(fk.p.x, fk.p.y, fk.p.z, fk.status);
        }
    }
    workgroupBarrier();
    if (lid < FK_COUNTS) {
        atomicAdd(&counts[lid], atomicLoad(&wg_counts[lid]));
    }
}
