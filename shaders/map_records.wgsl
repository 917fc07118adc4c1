// The records kernel: a full map, one slab of z layers per dispatch, every sample's values
// written for the exports (summary-only maps run map_summary.wgsl for one design).
#import kinematics
#import map_grid
#import record
#import reductions
#import floor
#import dynamics
#import dynamics_reductions

// Dispatch: workgroup_id.y = layer within the slab; workgroup_id.x + workgroup_id.z·num.x =
// chunk of WORKGROUP samples within the layer, so no workgroup straddles two layers and the
// per-layer reductions can be done in workgroup memory before one set of global atomics.
// WORKGROUP (samples per workgroup) comes from crates/gpu/src/records_kernel.rs.
// Pipeline constant: also run FK on each reachable sample's joints and store |FK(IK(p)) − p|.
override ROUNDTRIP: bool = false;
// Pipeline constant for `deltaspace bench`'s memory floor: the same dispatch, reductions,
// writes and readback, with the kinematics replaced by a few operations on the position.
override NULL_KINEMATICS: bool = false;
// Pipeline constant of `check`: the joint values too (no export needs them).
override JOINTS: bool = false;
// Pipeline constant of `map --accel`: each sample's dynamics record (NaN where unreachable)
// and each layer's dynamics extremes too.
override DYNAMICS: bool = false;

// Lanes per workgroup and the samples each takes (LANES · ROWS = WORKGROUP, ROWS ≤ 32): one
// sample per invocation on a GPU; 8 lanes of 32 samples on llvmpipe, which executes every
// branch of its 8-lane vectors and stops only loops early (DESIGN §7, "The kernels'
// loops"), so that only the samples that pass every leg and the assembly test pay for the
// singular values. A lane's fixed-point sums (SUM_SCALE) stay below 2^32.
override LANES: u32 = 256u;
override ROWS: u32 = 1u;
// Several samples per invocation (a CPU adapter): a first pass over the rows, then the
// reachable ones two at a time (`evaluate_pair`), as PAIRED does in map_summary.wgsl. With one
// sample per invocation (a GPU) each sample is evaluated at once (`evaluate`, whose branches
// skip the singular values of an unreachable sample there).
override PAIRED: bool = ROWS > 1u;

@group(0) @binding(0) var<uniform> robot: Robot;
// The slab's per-sample values, column by column (`write_columns`).
@group(0) @binding(2) var<storage, read_write> samples: array<u32>;
@group(0) @binding(3) var<storage, read_write> layers: array<LayerAccum>;
@group(0) @binding(4) var<uniform> dyn_params: DynamicsParams;
@group(0) @binding(5) var<storage, read_write> dyn_samples: array<DynamicsSample>;
@group(0) @binding(6) var<storage, read_write> dyn_layers: array<DynamicsAccum>;

fn position_of(index: u32, iz: u32) -> vec3<f32> {
    return position(index % grid.nx, index / grid.nx, iz);
}

// Writes sample `index` of `layer` of a slab of `n` samples (and its dynamics, folded into
// `dyn_sums`). `reachable_path` is a constant at each call, so that the round trip and the
// dynamics compile out of the call for samples already known to be unreachable.
fn write_record(layer: u32, index: u32, n: u32, s: Sample, p: vec3<f32>, reachable_path: bool,
                dyn_sums: ptr<function, DynamicsSums>) {
    var roundtrip_mm = 0.0;
    if (ROUNDTRIP && reachable_path && s.reasons == 0u) {
        let back = forward(robot, s.q);
        roundtrip_mm = select(length(back.p - p), -1.0,
            back.status == FK_NO_INTERSECTION || back.status == FK_DEGENERATE);
    }
    let at = layer * grid.nx * grid.ny + index;
    write_columns(at, n, s, roundtrip_mm);
    if (DYNAMICS) {
        var d = dynamics_none();
        if (reachable_path && s.reasons == 0u) {
            d = dynamics_at_rest(robot, dyn_params, p, s.q);
            add_dynamics(dyn_sums, d);
        }
        dyn_samples[at] = d;
    }
}

@compute @workgroup_size(LANES)
fn main(
    @builtin(workgroup_id) wg: vec3<u32>,
    @builtin(num_workgroups) num_wg: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
) {
    if (lid == 0u) {
        reset_workgroup_sums();
        if (DYNAMICS) {
            reset_dynamics_sums();
        }
    }
    workgroupBarrier();

    let layer = wg.y;
    let layer_len = grid.nx * grid.ny;
    // Samples in the slab: one dispatch row of workgroups per layer.
    let n = num_wg.y * layer_len;
    let iz = grid.z_begin + layer;
    let base = (wg.x + wg.z * num_wg.x) * WORKGROUP + lid;
    var sums: Sums;
    var dyn_sums: DynamicsSums;
    // First every sample up to its singular values: an unreachable one is written at once, a
    // reachable one gets a bit in `todo`.
    var todo = 0u;
    for (var row = 0u; row < ROWS; row++) {
        let index = base + row * LANES;
        if (index >= layer_len) {
            break;
        }
        let p = position_of(index, iz);
        if (NULL_KINEMATICS) {
            let s = floor_sample(p);
            add_sample(&sums, s, p, grid.near_type1, grid.near_type2);
            write_record(layer, index, n, s, p, false, &dyn_sums);
            continue;
        }
        if (!PAIRED) {
            let s = evaluate(robot, p, true);
            add_sample(&sums, s, p, grid.near_type1, grid.near_type2);
            write_record(layer, index, n, s, p, true, &dyn_sums);
            continue;
        }
        let prepared = prepare_roots(robot, p, leg_roots(robot, p), true);
        if (prepared.sample.reasons == 0u) {
            todo |= 1u << row;
        } else {
            add_sample(&sums, prepared.sample, p, grid.near_type1, grid.near_type2);
            write_record(layer, index, n, prepared.sample, p, false, &dyn_sums);
        }
    }
    // Then the reachable ones, two at a time (evaluate_pair; a lane with one left evaluates
    // it twice and writes it once).
    for (var row = 0u; row < ROWS; row++) {
        if (todo == 0u) {
            break;
        }
        let first = firstTrailingBit(todo);
        todo &= todo - 1u;
        let has_second = todo != 0u;
        let second = select(first, firstTrailingBit(todo), has_second);
        todo &= todo - 1u;
        let i0 = base + first * LANES;
        let i1 = base + second * LANES;
        let p0 = position_of(i0, iz);
        let p1 = position_of(i1, iz);
        let pair = evaluate_pair(robot, p0, p1, true);
        add_sample(&sums, pair[0], p0, grid.near_type1, grid.near_type2);
        write_record(layer, i0, n, pair[0], p0, true, &dyn_sums);
        if (has_second) {
            add_sample(&sums, pair[1], p1, grid.near_type1, grid.near_type2);
            write_record(layer, i1, n, pair[1], p1, true, &dyn_sums);
        }
    }
    add_to_workgroup(sums);
    if (DYNAMICS) {
        dynamics_to_workgroup(dyn_sums);
    }
    workgroupBarrier();

    if (lid == 0u) {
        flush_layer(layer, 0u);
        if (DYNAMICS) {
            flush_dynamics(layer);
        }
    }
}
