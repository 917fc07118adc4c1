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

// Lanes per workgroup and the samples each takes (LANES · ROWS = WORKGROUP, ROWS even and at
// most 32), in pairs of neighbours (samples 2m and 2m + 1 of a layer, whose values `store_pair`
// writes in one store, the `record` part): one pair per invocation on a GPU; on llvmpipe one
// vector of lanes (8 of 16 pairs at 256 bits, 16 of 8 at 512), which executes every branch of
// its vectors and stops only loops early (DESIGN §7, "The kernels' loops"), so that only the pairs with a sample that passes
// every leg and the assembly test pay for the singular values. A lane's fixed-point sums
// (SUM_SCALE) stay below 2^32.
override LANES: u32 = 128u;
override ROWS: u32 = 2u;
// Several pairs per invocation (a CPU adapter): a first pass over the pairs, then the ones
// with a reachable sample (`evaluate_pair`), as PAIRED does in map_summary.wgsl. With one
// pair per invocation (a GPU) each sample is evaluated at once (`evaluate`, whose branches
// skip the singular values of an unreachable sample there).
override PAIRED: bool = ROWS > 2u;

@group(0) @binding(0) var<uniform> robot: Robot;
// Binding 2, the slab's per-sample values, is `record_store`'s (crates/gpu/src/contract_wgsl.rs).
@group(0) @binding(3) var<storage, read_write> layers: array<LayerAccum>;
@group(0) @binding(4) var<uniform> dyn_params: DynamicsParams;
@group(0) @binding(5) var<storage, read_write> dyn_samples: array<DynamicsSample>;
@group(0) @binding(6) var<storage, read_write> dyn_layers: array<DynamicsAccum>;

// Where a chunk of a layer begins: its first sample's (ix, iy), split once per invocation (an
// integer division, which llvmpipe does lane by lane).
struct ChunkStart {
    ix: u32,
    iy: u32,
}

fn chunk_start(g: MapGrid, first: u32) -> ChunkStart {
    return ChunkStart(first % g.nx, first / g.nx);
}

// Sample `local` (< WORKGROUP) of the chunk at `start` in layer `iz`: start.ix + local split by
// nx from a float reciprocal, corrected by one step either way. Its quotient is at most
// WORKGROUP, so the estimate's rounding error (a few units of 2⁻²⁴, relatively) is far below
// one and the result exact for every grid (a layer holds fewer than 2³¹ samples).
fn position_of(g: MapGrid, inv_nx: f32, start: ChunkStart, local: u32, iz: u32) -> vec3<f32> {
    let t = start.ix + local;
    var dy = u32(f32(t) * inv_nx);
    var ix = t - dy * g.nx;
    // One too many: ix wrapped below zero.
    let over = ix > 0x7fffffffu;
    dy = select(dy, dy - 1u, over);
    ix = select(ix, ix + g.nx, over);
    // One too few.
    let under = ix >= g.nx;
    dy = select(dy, dy + 1u, under);
    ix = select(ix, ix - g.nx, under);
    return position_in(g, ix, start.iy + dy, iz);
}

// The sample at `p`, whole (one pair per invocation).
fn sample_at(robot: Robot, p: vec3<f32>) -> Sample {
    if (NULL_KINEMATICS) {
        return floor_sample(p);
    }
    return evaluate(robot, p, true);
}

// The sample at `p` as the first pass of several pairs per invocation needs it: its class
// (`write_class_pair`; the other metrics and the rows of J compile out); a pair with a
// reachable sample is evaluated again whole in the second pass, where the reach margin
// compiles out.
fn sample_class_at(robot: Robot, p: vec3<f32>) -> Sample {
    if (NULL_KINEMATICS) {
        return floor_sample(p);
    }
    return prepare_roots(robot, p, leg_roots(robot, p), true).sample;
}

// Two samples (a pair) whole, each bit for bit `evaluate`'s (the second pass).
fn sample_pair(robot: Robot, p0: vec3<f32>, p1: vec3<f32>) -> array<Sample, 2> {
    if (NULL_KINEMATICS) {
        return array<Sample, 2>(floor_sample(p0), floor_sample(p1));
    }
    return evaluate_pair(robot, p0, p1, true);
}

// A pair of neighbours of the slab: its first sample's index in its layer, the two positions,
// its first word in each column (`at`) and its first dynamics record (`dyn_at`, unpadded),
// and whether its second sample is in the layer (else the layer's padding word).
struct PairAt {
    first: u32,
    p0: vec3<f32>,
    p1: vec3<f32>,
    at: u32,
    dyn_at: u32,
    has_second: bool,
}

// The pair at offset `local` of the chunk at `start` (first sample `chunk_first`) of layer
// `layer` (absolute `iz`), whose layers hold `layer_len` samples in `stride` words.
fn pair_at(g: MapGrid, inv_nx: f32, start: ChunkStart, chunk_first: u32, local: u32,
           layer: u32, iz: u32, layer_len: u32, stride: u32) -> PairAt {
    let first = chunk_first + local;
    return PairAt(first, position_of(g, inv_nx, start, local, iz),
        position_of(g, inv_nx, start, local + 1u, iz), layer * stride + first,
        layer * layer_len + first, first + 1u < layer_len);
}

// |FK(IK(p)) − p| of reachable sample `s` at `p`, mm; −1 where FK failed.
fn roundtrip_mm(robot: Robot, s: Sample, p: vec3<f32>) -> f32 {
    let back = forward(robot, s.q);
    return select(length(back.p - p), -1.0,
        back.status == FK_NO_INTERSECTION || back.status == FK_DEGENERATE);
}

// Folds reachable sample `s` at `p` into the sums, and its dynamics (record `dyn_at`).
fn fold_reachable(robot: Robot, dyn: DynamicsParams, s: Sample, p: vec3<f32>, dyn_at: u32,
                  g: MapGrid, sums: ptr<function, Sums>, dyn_sums: ptr<function, DynamicsSums>) {
    add_sample(sums, s, p, g.near_type1, g.near_type2);
    if (DYNAMICS) {
        let d = dynamics_at_rest(robot, dyn, p, s.q);
        add_dynamics(dyn_sums, d);
        dyn_samples[dyn_at] = d;
    }
}

// Folds unreachable sample `s` at `p` into the sums; its dynamics record `dyn_at` is NaN
// throughout.
fn fold_unreachable(s: Sample, p: vec3<f32>, dyn_at: u32, g: MapGrid, sums: ptr<function, Sums>) {
    add_sample(sums, s, p, g.near_type1, g.near_type2);
    if (DYNAMICS) {
        dyn_samples[dyn_at] = dynamics_none();
    }
}

// Writes the values of pair `a` of a slab of `n` words a column (samples `pair`) but for its
// class (`write_class_pair`), one of them reachable, and folds each reachable one.
fn write_reachable_pair(robot: Robot, dyn: DynamicsParams, a: PairAt, n: u32,
                        pair: array<Sample, 2>, g: MapGrid, sums: ptr<function, Sums>,
                        dyn_sums: ptr<function, DynamicsSums>) {
    var roundtrip0 = 0.0;
    var roundtrip1 = 0.0;
    if (ROUNDTRIP) {
        roundtrip0 = roundtrip_mm(robot, pair[0], a.p0);
        roundtrip1 = roundtrip_mm(robot, pair[1], a.p1);
    }
    write_values_pair(a.at, n, pair[0], pair[1], roundtrip0, roundtrip1);
    if (pair[0].reasons == 0u) {
        fold_reachable(robot, dyn, pair[0], a.p0, a.dyn_at, g, sums, dyn_sums);
    }
    if (a.has_second && pair[1].reasons == 0u) {
        fold_reachable(robot, dyn, pair[1], a.p1, a.dyn_at + 1u, g, sums, dyn_sums);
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
    let inv_nx = 1.0 / f32(g.nx);
    let layer = wg.y;
    let layer_len = g.nx * g.ny;
    // A layer's words in each column: its samples, and one more where their count is odd, so
    // that every pair starts at an even word (the host skips it).
    let stride = layer_len + (layer_len & 1u);
    // Words per column in the slab: one dispatch row of workgroups per layer.
    let n = num_wg.y * stride;
    let iz = g.z_begin + layer;
    // The chunk's first sample in the layer, and the lane's first pair in the chunk.
    let chunk_first = (wg.x + wg.z * num_wg.x) * WORKGROUP;
    let start = chunk_start(g, chunk_first);
    let base = 2u * lid;
    var sums: Sums;
    var dyn_sums: DynamicsSums;
    // First every pair's class: an unreachable sample is folded at once, a pair with a
    // reachable one gets a bit in `todo`.
    var todo = 0u;
    for (var row = 0u; row < ROWS / 2u; row++) {
        let local = base + 2u * row * LANES;
        if (chunk_first + local >= layer_len) {
            break;
        }
        let a = pair_at(g, inv_nx, start, chunk_first, local, layer, iz, layer_len, stride);
        var s0: Sample;
        var s1: Sample;
        if (PAIRED) {
            // Their class here, a reachable one's other values in the second pass.
            s0 = sample_class_at(robot_once, a.p0);
            s1 = sample_class_at(robot_once, a.p1);
        } else {
            s0 = sample_at(robot_once, a.p0);
            s1 = sample_at(robot_once, a.p1);
        }
        write_class_pair(a.at, n, s0, s1);
        if (s0.reasons != 0u) {
            fold_unreachable(s0, a.p0, a.dyn_at, g, &sums);
        }
        if (a.has_second && s1.reasons != 0u) {
            fold_unreachable(s1, a.p1, a.dyn_at + 1u, g, &sums);
        }
        if (s0.reasons == 0u || (a.has_second && s1.reasons == 0u)) {
            if (PAIRED) {
                todo |= 1u << row;
            } else {
                write_reachable_pair(robot_once, dyn_once, a, n, array<Sample, 2>(s0, s1), g,
                    &sums, &dyn_sums);
            }
        }
    }
    // Then the pairs with a reachable sample, each evaluated whole (evaluate_pair).
    for (var row = 0u; row < ROWS / 2u; row++) {
        if (todo == 0u) {
            break;
        }
        let pair_row = firstTrailingBit(todo);
        todo &= todo - 1u;
        let local = base + 2u * pair_row * LANES;
        let a = pair_at(g, inv_nx, start, chunk_first, local, layer, iz, layer_len, stride);
        let pair = sample_pair(robot_once, a.p0, a.p1);
        write_reachable_pair(robot_once, dyn_once, a, n, pair, g, &sums, &dyn_sums);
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
