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
// Pipeline constant for `deltaspace bench`'s memory floor: the same dispatch, passes,
// reductions, writes and readback, with the kinematics replaced by a few operations on the
// position (`floor_sample`).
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
// The slab's per-sample values, column by column (`write_class`, `write_values`).
@group(0) @binding(2) var<storage, read_write> samples: array<u32>;
@group(0) @binding(3) var<storage, read_write> layers: array<LayerAccum>;
@group(0) @binding(4) var<uniform> dyn_params: DynamicsParams;
@group(0) @binding(5) var<storage, read_write> dyn_samples: array<DynamicsSample>;
@group(0) @binding(6) var<storage, read_write> dyn_layers: array<DynamicsAccum>;

fn position_of(g: MapGrid, index: u32, iz: u32) -> vec3<f32> {
    return position_in(g, index % g.nx, index / g.nx, iz);
}

// The sample at `p`, whole (one sample per invocation).
fn sample_at(robot: Robot, p: vec3<f32>) -> Sample {
    if (NULL_KINEMATICS) {
        return floor_sample(p);
    }
    return evaluate(robot, p, true);
}

// The sample at `p` as the first pass of several samples per invocation needs it: its class
// (`write_class`; the other metrics and the rows of J compile out); a reachable one is
// evaluated again whole in the second pass, where its reach margin compiles out.
fn sample_class_at(robot: Robot, p: vec3<f32>) -> Sample {
    if (NULL_KINEMATICS) {
        return floor_sample(p);
    }
    return prepare_roots(robot, p, leg_roots(robot, p), true).sample;
}

// Two samples whole, each bit for bit `evaluate`'s (the second pass).
fn sample_pair(robot: Robot, p0: vec3<f32>, p1: vec3<f32>) -> array<Sample, 2> {
    if (NULL_KINEMATICS) {
        return array<Sample, 2>(floor_sample(p0), floor_sample(p1));
    }
    return evaluate_pair(robot, p0, p1, true);
}

// Writes the values of sample `at` of a slab of `n` samples, known to be reachable, but for
// its class (`write_class`): its metrics, round trip and dynamics (folded into `dyn_sums`).
fn write_reachable(robot: Robot, dyn: DynamicsParams, at: u32, n: u32, s: Sample, p: vec3<f32>,
                   dyn_sums: ptr<function, DynamicsSums>) {
    var roundtrip_mm = 0.0;
    if (ROUNDTRIP) {
        let back = forward(robot, s.q);
        roundtrip_mm = select(length(back.p - p), -1.0,
            back.status == FK_NO_INTERSECTION || back.status == FK_DEGENERATE);
    }
    write_values(at, n, s, roundtrip_mm);
    if (DYNAMICS) {
        let d = dynamics_at_rest(robot, dyn, p, s.q);
        add_dynamics(dyn_sums, d);
        dyn_samples[at] = d;
    }
}

// The dynamics record of sample `at`, known to be unreachable: NaN throughout.
fn write_unreachable(at: u32) {
    if (DYNAMICS) {
        dyn_samples[at] = dynamics_none();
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

    // The robot's parameters, the dynamics' and the grid read once, before the loops: a
    // uniform used in the loops is read again at each use, and llvmpipe reads it lane by lane
    // (DESIGN §7, "Uniforms read once, legs by constants"). The copies are written where no
    // dispatch goes (none has zero workgroups): without a write, Mesa's GLSL front end (wgpu's
    // GL backend) forwards the uniform's fields into the loops again.
    var robot_once = robot;
    var dyn_once = dyn_params;
    var g = grid;
    if (num_wg.x == 0u) {
        robot_once.rod_length = 0.0;
        dyn_once.platform = 0.0;
        g.step = 0.0;
    }
    let layer = wg.y;
    let layer_len = g.nx * g.ny;
    // Samples in the slab: one dispatch row of workgroups per layer.
    let n = num_wg.y * layer_len;
    let iz = g.z_begin + layer;
    let layer_first = layer * layer_len;
    let base = (wg.x + wg.z * num_wg.x) * WORKGROUP + lid;
    var sums: Sums;
    var dyn_sums: DynamicsSums;
    // First every sample's class: an unreachable one is written at once, a reachable one gets
    // a bit in `todo`.
    var todo = 0u;
    for (var row = 0u; row < ROWS; row++) {
        let index = base + row * LANES;
        if (index >= layer_len) {
            break;
        }
        let p = position_of(g, index, iz);
        let at = layer_first + index;
        if (!PAIRED) {
            let s = sample_at(robot_once, p);
            add_sample(&sums, s, p, g.near_type1, g.near_type2);
            write_class(at, n, s);
            if (s.reasons == 0u) {
                write_reachable(robot_once, dyn_once, at, n, s, p, &dyn_sums);
            } else {
                write_unreachable(at);
            }
            continue;
        }
        // Every sample's class here, a reachable one's other values in the second pass.
        let s = sample_class_at(robot_once, p);
        write_class(at, n, s);
        if (s.reasons == 0u) {
            todo |= 1u << row;
        } else {
            add_sample(&sums, s, p, g.near_type1, g.near_type2);
            write_unreachable(at);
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
        let p0 = position_of(g, i0, iz);
        let p1 = position_of(g, i1, iz);
        let pair = sample_pair(robot_once, p0, p1);
        add_sample(&sums, pair[0], p0, g.near_type1, g.near_type2);
        write_reachable(robot_once, dyn_once, layer_first + i0, n, pair[0], p0, &dyn_sums);
        if (has_second) {
            add_sample(&sums, pair[1], p1, g.near_type1, g.near_type2);
            write_reachable(robot_once, dyn_once, layer_first + i1, n, pair[1], p1, &dyn_sums);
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
