// The summary kernel: per-layer reductions only, of many designs in one dispatch (a sweep)
// or of one (`map --summary-only`).
#import kinematics
#import map_grid
#import reductions
#import floor
#import dynamics
#import dynamics_reductions

// Dispatch: workgroup_id.z = design (+ grid.design_begin, an index into `robots`),
// workgroup_id.y = layer (+ grid.z_begin), both through dispatch_row; workgroup_id.x = group
// (+ grid.group_begin) of TILES_PER_GROUP tiles along x, each of TILE_X × TILE_Y samples
// within the layer, groups x-fastest. A workgroup never straddles two layers or two designs,
// so the per-(design, layer) reductions are done in registers and workgroup memory before one
// set of global atomics, into the same LayerAccum as the records kernel's, flushed by the
// same code.

// Lanes along x; lanes along y, each taking ROWS_PER_LANE rows LANES_Y apart.
override TILE_X: u32 = 16u;
override LANES_Y: u32 = 4u;
override ROWS_PER_LANE: u32 = 4u;
override TILE_Y: u32 = LANES_Y * ROWS_PER_LANE;
// Tiles along x that one workgroup takes in turn, at most 32 (a bit each).
override TILES_PER_GROUP: u32 = 1u;
// Evaluate a lane's rows two at a time (evaluate_pair), for CPU adapters.
override PAIRED: bool = false;
// Skip the leg test of a tile whose four corner samples pass every leg (corners_pass), for
// shapes with many rows a lane (CPU adapters), where that test costs an eighth of the pass
// it saves; with a GPU's four rows it would cost as much.
override CORNERS: bool = PAIRED;
// A lane's fixed-point sums (SUM_SCALE), at most 1024 samples' (32 tiles of 32 rows,
// TileShape::is_valid), stay below 2^32; the workgroup's carry into their high words.
// Pipeline constant for `deltaspace bench`'s memory floor: the same dispatch and reductions
// with the kinematics replaced by `floor_sample` (and no tile or leg shortcuts).
override NULL_KINEMATICS: bool = false;
// Pipeline constant of `map --accel` and of sweeps with `accel_mm_s2`: each reachable
// sample's dynamics folded into its layer's dynamics extremes too.
override DYNAMICS: bool = false;

@group(0) @binding(0) var<storage, read> robots: array<Robot>;
// layers[design · layer_count + k − layer_base]
@group(0) @binding(2) var<storage, read_write> layers: array<LayerAccum>;
@group(0) @binding(3) var<uniform> dyn_params: DynamicsParams;
// dyn_layers[design · layer_count + k − layer_base], as `layers`.
@group(0) @binding(4) var<storage, read_write> dyn_layers: array<DynamicsAccum>;

// The row that workgroup row `k` of a dispatch's `rows` takes: (k · stride) mod rows, a
// permutation (stride and rows coprime, rows < 2¹⁶, so the product fits). llvmpipe splits a
// dispatch's workgroups, in order, into one contiguous run per thread; in z order one run
// would hold the workspace's busy layers and another its empty ones. The host's stride
// (crates/gpu/src/dispatch.rs, `row_stride`) is near rows·(√5 − 1)/2, which spreads every
// run over all the rows (DESIGN §7, "Rows spread over the threads").
fn dispatch_row(k: u32, rows: u32, stride: u32) -> u32 {
    return (k * stride) % rows;
}

// Folds a sample's dynamics, where it is reachable, into a lane's extremes.
fn add_dynamics_of(dyn_sums: ptr<function, DynamicsSums>, robot: Robot, dyn: DynamicsParams,
                   s: Sample, p: vec3<f32>) {
    if (DYNAMICS && !NULL_KINEMATICS && s.reasons == 0u) {
        add_dynamics(dyn_sums, dynamics_at_rest(robot, dyn, p, s.q));
    }
}

// The index in [first, last] whose coordinate origin + step·i (component `axis` of
// position) is nearest 0; that coordinate is monotone in i, so it is one of three.
fn nearest_axis_index(axis: u32, first: u32, last: u32, iz: u32) -> u32 {
    let guess = u32(clamp(round(-grid.origin[axis] / grid.step), f32(first), f32(last)));
    var best = guess;
    var best_abs = abs(position(guess, guess, iz)[axis]);
    let start = max(guess, first + 1u) - 1u;
    let end = min(guess + 1u, last);
    for (var k = 0u; k < 3u; k++) {
        let i = start + k;
        if (i > end) {
            break;
        }
        let value = abs(position(i, i, iz)[axis]);
        if (value < best_abs) {
            best = i;
            best_abs = value;
        }
    }
    return best;
}

// The sample bounds of tile (tx, ty) of a layer: (ix0, iy0, ix1, iy1), inclusive.
fn tile_bounds(tx: u32, ty: u32) -> vec4<u32> {
    let ix0 = tx * TILE_X;
    let iy0 = ty * TILE_Y;
    return vec4<u32>(ix0, iy0, min(ix0 + TILE_X, grid.nx) - 1u, min(iy0 + TILE_Y, grid.ny) - 1u);
}

// True when the box test proves that every sample of the tile fails a leg.
fn tile_fails(robot: Robot, bounds: vec4<u32>, iz: u32) -> bool {
    let lo = position(bounds.x, bounds.y, iz);
    let hi = position(bounds.z, bounds.w, iz);
    // Each leg by a constant, not a loop (see leg_slack in the kinematics part).
    return box_fails_leg(robot, 0u, lo, hi) || box_fails_leg(robot, 1u, lo, hi)
        || box_fails_leg(robot, 2u, lo, hi);
}

// The tile's sample with the smallest |x| and the smallest |y| (r² is monotone in both): all
// that a tile whose samples all fail a leg adds to the reductions is its r².
fn tile_nearest(bounds: vec4<u32>, iz: u32) -> vec3<f32> {
    return position(
        nearest_axis_index(0u, bounds.x, bounds.z, iz),
        nearest_axis_index(1u, bounds.y, bounds.w, iz),
        iz,
    );
}

// True when the four corner samples of the tile pass every leg's root and stroke: then its
// samples are taken to pass too, and its leg test is skipped. Only a shortcut, never a
// result: a sample inside that fails a leg anyway (a leg's reach is not convex) is evaluated
// whole, `evaluate` sets its leg bits as the leg test reads them, and `add_sample` folds such
// a sample (no ball-joint cone, so no other bit) as `add_leg_failure` does: its r² only.
fn corners_pass(robot: Robot, g: MapGrid, bounds: vec4<u32>, iz: u32) -> bool {
    return !(fails_a_leg(robot, leg_roots(robot, position_in(g, bounds.x, bounds.y, iz)))
        || fails_a_leg(robot, leg_roots(robot, position_in(g, bounds.z, bounds.y, iz)))
        || fails_a_leg(robot, leg_roots(robot, position_in(g, bounds.x, bounds.w, iz)))
        || fails_a_leg(robot, leg_roots(robot, position_in(g, bounds.z, bounds.w, iz))));
}

// The bits of the rows of the tile that this lane (ix, row offset lane_y) has: rows
// lane_y + k·LANES_Y ≤ bounds.w − bounds.y, none where ix is past the tile.
fn lane_rows(bounds: vec4<u32>, ix: u32, lane_y: u32) -> u32 {
    let height = bounds.w - bounds.y + 1u;
    if (ix > bounds.z || lane_y >= height) {
        return 0u;
    }
    let count = min(ROWS_PER_LANE, (height - 1u - lane_y) / LANES_Y + 1u);
    return select((1u << count) - 1u, 0xffffffffu, count >= 32u);
}

// llvmpipe runs a workgroup's lanes as one SIMD vector and executes every branch, taken by a
// lane or not; only a loop stops early, once no lane goes on. So this kernel keeps the costly
// work inside loops that run only as often as some lane has work: the tiles that the box test
// cannot rule out (a bit each in `live`), and in each of them the rows whose samples pass
// every leg (a bit each in `todo`).
@compute @workgroup_size(TILE_X, LANES_Y)
fn main(
    @builtin(workgroup_id) wg: vec3<u32>,
    @builtin(local_invocation_id) lid: vec3<u32>,
    @builtin(local_invocation_index) lindex: u32,
    @builtin(num_workgroups) num_wg: vec3<u32>,
) {
    if (lindex == 0u) {
        reset_workgroup_sums();
        if (DYNAMICS) {
            reset_dynamics_sums();
        }
    }
    workgroupBarrier();

    // The grid and the dynamics' parameters read once, before the loops, as the robot is
    // (see position_in).
    let g = grid;
    let dyn_once = dyn_params;
    let design = g.design_begin + dispatch_row(wg.z, num_wg.z, g.design_stride);
    let robot = robots[design];
    let quick = robot.cone_limit_deg < 0.0 && !NULL_KINEMATICS;
    let iz = g.z_begin + dispatch_row(wg.y, num_wg.y, g.layer_stride);
    // Workgroup wg.x takes the TILES_PER_GROUP tiles from (first_tx, ty) along x.
    let groups_x = (g.tiles_x + TILES_PER_GROUP - 1u) / TILES_PER_GROUP;
    let group = g.group_begin + wg.x;
    let ty = group / groups_x;
    let first_tx = (group % groups_x) * TILES_PER_GROUP;

    var sums: Sums;
    var dyn_sums: DynamicsSums;
    var live = 0u;
    var evaluated = 0u;
    for (var k = 0u; k < TILES_PER_GROUP; k++) {
        if (first_tx + k >= g.tiles_x) {
            break;
        }
        let bounds = tile_bounds(first_tx + k, ty);
        if (quick && tile_fails(robot, bounds, iz)) {
            add_leg_failure(&sums, tile_nearest(bounds, iz));
        } else {
            live |= 1u << k;
            evaluated += (bounds.z - bounds.x + 1u) * (bounds.w - bounds.y + 1u);
        }
    }

    for (var k = 0u; k < TILES_PER_GROUP; k++) {
        if (live == 0u) {
            break;
        }
        let bounds = tile_bounds(first_tx + firstTrailingBit(live), ty);
        live &= live - 1u;
        let ix = bounds.x + lid.x;
        // The leg test first (none where the tile's corners pass, corners_pass), keeping a
        // bit per row whose sample passes every leg.
        var todo = 0u;
        if (CORNERS && quick && corners_pass(robot, g, bounds, iz)) {
            todo = lane_rows(bounds, ix, lid.y);
        } else {
            for (var row = 0u; row < ROWS_PER_LANE; row++) {
                let iy = bounds.y + lid.y + row * LANES_Y;
                if (ix > bounds.z || iy > bounds.w) {
                    break;
                }
                let p = position_in(g, ix, iy, iz);
                if (quick && fails_a_leg(robot, leg_roots(robot, p))) {
                    add_leg_failure(&sums, p);
                } else {
                    todo |= 1u << row;
                }
            }
        }
        // Then the whole evaluation of those rows only: on CPU adapters two at a time
        // (evaluate_pair; a lane with one row left evaluates it twice and counts it once).
        for (var row = 0u; row < ROWS_PER_LANE; row++) {
            if (todo == 0u) {
                break;
            }
            let first = firstTrailingBit(todo);
            todo &= todo - 1u;
            let p0 = position_in(g, ix, bounds.y + lid.y + first * LANES_Y, iz);
            if (!PAIRED) {
                var s: Sample;
                if (NULL_KINEMATICS) {
                    s = floor_sample(p0);
                } else {
                    s = evaluate(robot, p0, false);
                }
                add_sample(&sums, s, p0, g.near_type1, g.near_type2);
                add_dynamics_of(&dyn_sums, robot, dyn_once, s, p0);
                continue;
            }
            let has_second = todo != 0u;
            let second = select(first, firstTrailingBit(todo), has_second);
            todo &= todo - 1u;
            let p1 = position_in(g, ix, bounds.y + lid.y + second * LANES_Y, iz);
            var pair: array<Sample, 2>;
            if (NULL_KINEMATICS) {
                pair = array<Sample, 2>(floor_sample(p0), floor_sample(p1));
            } else {
                pair = evaluate_pair(robot, p0, p1, false);
            }
            add_sample(&sums, pair[0], p0, g.near_type1, g.near_type2);
            add_dynamics_of(&dyn_sums, robot, dyn_once, pair[0], p0);
            if (has_second) {
                add_sample(&sums, pair[1], p1, g.near_type1, g.near_type2);
                add_dynamics_of(&dyn_sums, robot, dyn_once, pair[1], p1);
            }
        }
    }
    add_to_workgroup(sums);
    if (DYNAMICS) {
        dynamics_to_workgroup(dyn_sums);
    }
    workgroupBarrier();

    // One set of global atomics per workgroup, each skipped when it would change nothing.
    if (lindex == 0u) {
        flush_layer(design * grid.layer_count + iz - grid.layer_base, evaluated);
        if (DYNAMICS) {
            flush_dynamics(design * grid.layer_count + iz - grid.layer_base);
        }
    }
}
