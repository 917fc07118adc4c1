// Design-sweep kernel: many geometries in one dispatch. Composed after kinematics.wgsl.
// Dispatch: workgroup_id.z = design (+ grid.design_begin, an index into `robots`),
// workgroup_id.y = layer (+ grid.z_begin), workgroup_id.x = group (+ grid.group_begin) of
// TILES_PER_GROUP tiles along x, each of TILE_X × TILE_Y samples within the layer, groups
// x-fastest. A workgroup never straddles two layers or two designs, so the per-(design,
// layer) reductions are done in registers and workgroup memory before one set of global
// atomics, into the LayerAccum layout of workspace.wgsl; the host converts them exactly as it
// converts the map's.
// Keep in sync with SweepGridParams in src/gpu/sweep.rs, RobotParams and LayerAccum in
// src/gpu/params.rs.

// Lanes along x; lanes along y, each taking ROWS_PER_LANE rows LANES_Y apart.
override TILE_X: u32 = 16u;
override LANES_Y: u32 = 4u;
override ROWS_PER_LANE: u32 = 4u;
override TILE_Y: u32 = LANES_Y * ROWS_PER_LANE;
// Tiles along x that one workgroup takes in turn, at most 32 (a bit each).
override TILES_PER_GROUP: u32 = 1u;
// Evaluate a lane's rows two at a time (evaluate_pair), for CPU adapters.
override PAIRED: bool = false;
// A lane's lci sum (LCI_SCALE of kinematics.wgsl), at most 1024 samples' (32 tiles of 32
// rows, TileShape::is_valid), stays below 2^32; the workgroup's carries into wg_lci_hi.
// Pipeline constant for `deltaspace bench`'s memory floor: the same dispatch and reductions
// with the kinematics replaced by `floor_sample` (and no tile or leg shortcuts).
override NULL_KINEMATICS: bool = false;

struct SweepGrid {
    // xyz: position of sample (0, 0, 0) of the whole grid, mm.
    origin: vec4<f32>,
    step: f32,
    nx: u32,
    ny: u32,
    nz: u32,
    // First layer (absolute k), group and design of this dispatch.
    z_begin: u32,
    group_begin: u32,
    design_begin: u32,
    // Tiles along x: ceil(nx / TILE_X).
    tiles_x: u32,
    near_type1: f32,
    near_type2: f32,
    // The layers this readback holds: [layer_base, layer_base + layer_count).
    layer_base: u32,
    layer_count: u32,
}

@group(0) @binding(0) var<storage, read> robots: array<Robot>;
@group(0) @binding(1) var<uniform> grid: SweepGrid;
// layers[design · layer_count + k − layer_base]
@group(0) @binding(2) var<storage, read_write> layers: array<LayerAccum>;

// The position of sample (ix, iy, iz): the very expression of workspace.wgsl, so that a
// design's samples are bit for bit those of its map.
fn position(ix: u32, iy: u32, iz: u32) -> vec3<f32> {
    return grid.origin.xyz + grid.step * vec3<f32>(f32(ix), f32(iy), f32(iz));
}

// True when prepare_roots(robot, p, roots, ·) (and so evaluate) flags a leg with no real root
// or a root outside the stroke: the same comparisons. For a robot without a ball-joint cone such a sample
// carries no ball-joint bit and never reaches the assembly-mode test, so the reductions need
// nothing more from it.
fn fails_a_leg(robot: Robot, roots: array<vec2<f32>, 3>) -> bool {
    var fails = false;
    for (var leg = 0u; leg < 3u; leg++) {
        let root = roots[leg];
        fails = fails || root.y < 0.0 || root.x < robot.stroke_min || root.x > robot.stroke_max;
    }
    return fails;
}

fn segment_distance(p: vec3<f32>, a: vec3<f32>, b: vec3<f32>) -> f32 {
    let ab = b - a;
    let t = clamp(dot(p - a, ab) / max(dot(ab, ab), 1e-30), 0.0, 1.0);
    return length(p - (a + t * ab));
}

// True when no point of the box [lo, hi] is at rod_length from leg `leg`'s sphere centre
// for any travel in the stroke: then each of its samples has no real root on that leg or
// both roots outside the stroke, so fails_a_leg holds for all of them. Over the stroke the
// distance to a point is largest at an end of the segment of sphere centres, so "all nearer
// than L" is exact; "all farther than L" uses two lower bounds of the box-segment distance.
// The margin, 1e-3·L, is far above leg_root's f32 error, and a root is at least as far
// outside the stroke as the margin (the distance changes by at most 1 mm per mm of travel).
fn box_fails_leg(robot: Robot, leg: u32, lo: vec3<f32>, hi: vec3<f32>) -> bool {
    let a = sphere_centre(robot, leg, robot.stroke_min);
    let b = sphere_centre(robot, leg, robot.stroke_max);
    let margin = 1e-3 * robot.rod_length;
    let far_a = max(abs(lo - a), abs(hi - a));
    let far_b = max(abs(lo - b), abs(hi - b));
    if (max(length(far_a), length(far_b)) < robot.rod_length - margin) {
        return true;
    }
    let gap = max(vec3<f32>(0.0), max(min(a, b) - hi, lo - max(a, b)));
    let centre = 0.5 * (lo + hi);
    let near = max(length(gap), segment_distance(centre, a, b) - 0.5 * length(hi - lo));
    return near > robot.rod_length + margin;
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
    var fails = false;
    for (var leg = 0u; leg < 3u; leg++) {
        fails = fails || box_fails_leg(robot, leg, lo, hi);
    }
    return fails;
}

// !bits(r²) of the tile's sample with the smallest |x| and the smallest |y| (r² is monotone
// in both): all that a tile whose samples all fail a leg adds to the reductions.
fn tile_r2_inv(bounds: vec4<u32>, iz: u32) -> u32 {
    let near = position(
        nearest_axis_index(0u, bounds.x, bounds.z, iz),
        nearest_axis_index(1u, bounds.y, bounds.w, iz),
        iz,
    );
    return ~bitcast<u32>(dot(near.xy, near.xy));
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
) {
    if (lindex == 0u) {
        reset_workgroup_sums();
    }
    workgroupBarrier();

    let design = grid.design_begin + wg.z;
    let robot = robots[design];
    let quick = robot.cone_limit_deg < 0.0 && !NULL_KINEMATICS;
    let iz = grid.z_begin + wg.y;
    // Workgroup wg.x takes the TILES_PER_GROUP tiles from (first_tx, ty) along x.
    let groups_x = (grid.tiles_x + TILES_PER_GROUP - 1u) / TILES_PER_GROUP;
    let group = grid.group_begin + wg.x;
    let ty = group / groups_x;
    let first_tx = (group % groups_x) * TILES_PER_GROUP;

    var live = 0u;
    var evaluated = 0u;
    var r2_inv_skipped = 0u;
    for (var k = 0u; k < TILES_PER_GROUP; k++) {
        if (first_tx + k >= grid.tiles_x) {
            break;
        }
        let bounds = tile_bounds(first_tx + k, ty);
        if (quick && tile_fails(robot, bounds, iz)) {
            r2_inv_skipped = max(r2_inv_skipped, tile_r2_inv(bounds, iz));
        } else {
            live |= 1u << k;
            evaluated += (bounds.z - bounds.x + 1u) * (bounds.w - bounds.y + 1u);
        }
    }

    var sums = Sums(0u, 0u, 0u, 0u, 0u, 0u, 0u);
    for (var k = 0u; k < TILES_PER_GROUP; k++) {
        if (live == 0u) {
            break;
        }
        let bounds = tile_bounds(first_tx + firstTrailingBit(live), ty);
        live &= live - 1u;
        let ix = bounds.x + lid.x;
        // The leg test first, keeping a bit per row whose sample passes every leg.
        var todo = 0u;
        for (var row = 0u; row < ROWS_PER_LANE; row++) {
            let iy = bounds.y + lid.y + row * LANES_Y;
            if (ix > bounds.z || iy > bounds.w) {
                break;
            }
            let p = position(ix, iy, iz);
            if (quick && fails_a_leg(robot, leg_roots(robot, p))) {
                sums.r2_inv = max(sums.r2_inv, ~bitcast<u32>(dot(p.xy, p.xy)));
            } else {
                todo |= 1u << row;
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
            let p0 = position(ix, bounds.y + lid.y + first * LANES_Y, iz);
            if (!PAIRED) {
                var s: Sample;
                if (NULL_KINEMATICS) {
                    s = floor_sample(p0);
                } else {
                    s = evaluate(robot, p0, false);
                }
                add_sample(&sums, s, p0, grid.near_type1, grid.near_type2);
                continue;
            }
            let has_second = todo != 0u;
            let second = select(first, firstTrailingBit(todo), has_second);
            todo &= todo - 1u;
            let p1 = position(ix, bounds.y + lid.y + second * LANES_Y, iz);
            var pair: array<Sample, 2>;
            if (NULL_KINEMATICS) {
                pair = array<Sample, 2>(floor_sample(p0), floor_sample(p1));
            } else {
                pair = evaluate_pair(robot, p0, p1, false);
            }
            add_sample(&sums, pair[0], p0, grid.near_type1, grid.near_type2);
            if (has_second) {
                add_sample(&sums, pair[1], p1, grid.near_type1, grid.near_type2);
            }
        }
    }
    sums.r2_inv = max(sums.r2_inv, r2_inv_skipped);
    add_to_workgroup(sums);
    workgroupBarrier();

    // One set of global atomics per workgroup, each skipped when it would change nothing.
    if (lindex == 0u) {
        let acc = &layers[design * grid.layer_count + iz - grid.layer_base];
        let reachable = atomicLoad(&wg_reachable);
        if (reachable != 0u) {
            atomicAdd(&(*acc).reachable, reachable);
            let sum = atomicLoad(&wg_lci);
            let old = atomicAdd(&(*acc).lci_lo, sum);
            atomicAdd(&(*acc).lci_hi, atomicLoad(&wg_lci_hi) + select(0u, 1u, old + sum < old));
            atomicAdd(&(*acc).near_type1, atomicLoad(&wg_near1));
            atomicAdd(&(*acc).near_type2, atomicLoad(&wg_near2));
        }
        let r2_inv = atomicLoad(&wg_r2_inv);
        if (r2_inv > atomicLoad(&(*acc).min_unreachable_r2_inv)) {
            atomicMax(&(*acc).min_unreachable_r2_inv, r2_inv);
        }
        let ball = atomicLoad(&wg_ball);
        if (ball != 0u) {
            atomicAdd(&(*acc).ball_joint_limited, ball);
        }
        let mode = atomicLoad(&wg_mode);
        if (mode != 0u) {
            atomicAdd(&(*acc).assembly_mode, mode);
        }
        if (evaluated != 0u) {
            atomicAdd(&(*acc).evaluated, evaluated);
        }
    }
}
