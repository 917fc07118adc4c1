// Full workspace map kernel: one slab of z layers per dispatch, every sample's record
// written for the exports (summary-only maps run sweep.wgsl for one design). Composed after
// kinematics.wgsl.
// Dispatch: workgroup_id.y = layer within the slab; workgroup_id.x + workgroup_id.z·num.x =
// chunk of WORKGROUP samples within the layer, so no workgroup straddles two layers and the
// per-layer reductions can be done in workgroup memory before one set of global atomics.
// Keep in sync with GridParams, SampleRecord and LayerAccum in src/gpu/params.rs.

const WORKGROUP: u32 = 256u;
// Pipeline constant: also run FK on each reachable sample's joints and store |FK(IK(p)) − p|.
override ROUNDTRIP: bool = false;
// Pipeline constant for `deltaspace bench`'s memory floor: the same dispatch, reductions,
// writes and readback, with the kinematics replaced by a few operations on the position.
override NULL_KINEMATICS: bool = false;

// lci is accumulated in fixed point (2^20 per unit): integer sums are exact and
// order-independent, so the GCI is deterministic; 256 samples · 2^20 fits in u32.
const LCI_SCALE: f32 = 1048576.0;

struct Grid {
    // xyz: position of sample (0, 0, 0) of the whole grid, mm.
    origin: vec4<f32>,
    step: f32,
    nx: u32,
    ny: u32,
    // First layer of this slab (absolute k).
    z_begin: u32,
    near_type1: f32,
    near_type2: f32,
    _pad0: u32,
    _pad1: u32,
}

// 11 × 4 bytes; no vec3 (16-byte alignment in WGSL).
struct SampleRecord {
    q0: f32,
    q1: f32,
    q2: f32,
    reasons: u32,
    lci: f32,
    sigma_max: f32,
    sigma_min: f32,
    t1: f32,
    t2: f32,
    ball_joint_deg: f32,
    roundtrip_mm: f32,
}

@group(0) @binding(0) var<uniform> robot: Robot;
@group(0) @binding(1) var<uniform> grid: Grid;
@group(0) @binding(2) var<storage, read_write> samples: array<SampleRecord>;
@group(0) @binding(3) var<storage, read_write> layers: array<LayerAccum>;

@compute @workgroup_size(256)
fn main(
    @builtin(workgroup_id) wg: vec3<u32>,
    @builtin(num_workgroups) num_wg: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
) {
    if (lid == 0u) {
        reset_workgroup_sums();
    }
    workgroupBarrier();

    let layer = wg.y;
    let layer_len = grid.nx * grid.ny;
    let index = (wg.x + wg.z * num_wg.x) * WORKGROUP + lid;
    if (index < layer_len) {
        let ix = index % grid.nx;
        let iy = index / grid.nx;
        let iz = grid.z_begin + layer;
        let p = grid.origin.xyz + grid.step * vec3<f32>(f32(ix), f32(iy), f32(iz));
        var s: Sample;
        if (NULL_KINEMATICS) {
            s = floor_sample(p);
        } else {
            s = evaluate(robot, p, true);
        }
        if (s.reasons == 0u) {
            atomicAdd(&wg_reachable, 1u);
            atomicAdd(&wg_lci, u32(round(s.lci * LCI_SCALE)));
            if (s.t1 < grid.near_type1) {
                atomicAdd(&wg_near1, 1u);
            }
            if (s.t2 < grid.near_type2) {
                atomicAdd(&wg_near2, 1u);
            }
        } else {
            // A plain load first: max is monotone, so a stale value only costs an extra atomic,
            // and most unreachable samples then skip the read-modify-write.
            let r2_inv = ~bitcast<u32>(dot(p.xy, p.xy));
            if (r2_inv > atomicLoad(&wg_r2_inv)) {
                atomicMax(&wg_r2_inv, r2_inv);
            }
            if ((s.reasons & BALL_JOINT_BITS) != 0u) {
                atomicAdd(&wg_ball, 1u);
            }
            if ((s.reasons & REASON_ASSEMBLY_MODE_BIT) != 0u) {
                atomicAdd(&wg_mode, 1u);
            }
        }
        {
            var record: SampleRecord;
            record.q0 = s.q.x;
            record.q1 = s.q.y;
            record.q2 = s.q.z;
            record.reasons = s.reasons;
            record.lci = s.lci;
            record.sigma_max = s.sigma_max;
            record.sigma_min = s.sigma_min;
            record.t1 = s.t1;
            record.t2 = s.t2;
            record.ball_joint_deg = s.ball_joint_deg;
            record.roundtrip_mm = 0.0;
            if (ROUNDTRIP && s.reasons == 0u) {
                let back = forward(robot, s.q);
                record.roundtrip_mm = select(length(back.p - p), -1.0,
                    back.status == FK_NO_INTERSECTION || back.status == FK_DEGENERATE);
            }
            samples[layer * layer_len + index] = record;
        }
    }
    workgroupBarrier();

    if (lid == 0u) {
        let acc = &layers[layer];
        atomicAdd(&(*acc).reachable, atomicLoad(&wg_reachable));
        atomicMax(&(*acc).min_unreachable_r2_inv, atomicLoad(&wg_r2_inv));
        let lci = atomicLoad(&wg_lci);
        let old = atomicAdd(&(*acc).lci_lo, lci);
        if (old + lci < old) {
            atomicAdd(&(*acc).lci_hi, 1u);
        }
        atomicAdd(&(*acc).near_type1, atomicLoad(&wg_near1));
        atomicAdd(&(*acc).near_type2, atomicLoad(&wg_near2));
        atomicAdd(&(*acc).ball_joint_limited, atomicLoad(&wg_ball));
        atomicAdd(&(*acc).assembly_mode, atomicLoad(&wg_mode));
    }
}
