// Design-sweep kernel: many geometries in one dispatch. Composed after kinematics.wgsl.
// Dispatch: workgroup_id.z = design (+ grid.design_begin, an index into `robots`),
// workgroup_id.y = layer (+ grid.z_begin), workgroup_id.x = tile (+ grid.tile_begin) of
// TILE_X × TILE_Y samples within the layer, tiles x-fastest. A workgroup never straddles two
// layers or two designs, so the per-(design, layer) reductions are done in registers and
// workgroup memory before one set of global atomics, into the LayerAccum layout of
// workspace.wgsl; the host converts them exactly as it converts the map's.
// Keep in sync with SweepGridParams in src/gpu/sweep.rs, RobotParams and LayerAccum in
// src/gpu/params.rs.

// Lanes along x; lanes along y, each taking ROWS_PER_LANE rows LANES_Y apart.
override TILE_X: u32 = 16u;
override LANES_Y: u32 = 4u;
override ROWS_PER_LANE: u32 = 4u;
override TILE_Y: u32 = LANES_Y * ROWS_PER_LANE;
// lci in fixed point (2^20 per unit), as in workspace.wgsl: integer sums are exact and
// order-independent. ROWS_PER_LANE · 2^20 per lane, TILE_X · TILE_Y · 2^20 per workgroup:
// both fit in u32 while a tile holds at most 4096 samples.
const LCI_SCALE: f32 = 1048576.0;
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
    // First layer (absolute k), tile and design of this dispatch.
    z_begin: u32,
    tile_begin: u32,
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

// True when evaluate_roots(robot, p, roots) flags a leg with no real root or a root outside
// the stroke: the same comparisons. For a robot without a ball-joint cone such a sample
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
    let tile = grid.tile_begin + wg.x;
    let ix0 = (tile % grid.tiles_x) * TILE_X;
    let iy0 = (tile / grid.tiles_x) * TILE_Y;
    let ix1 = min(ix0 + TILE_X, grid.nx) - 1u;
    let iy1 = min(iy0 + TILE_Y, grid.ny) - 1u;
    let lo = position(ix0, iy0, iz);
    let hi = position(ix1, iy1, iz);
    var skip = false;
    if (quick) {
        for (var leg = 0u; leg < 3u; leg++) {
            skip = skip || box_fails_leg(robot, leg, lo, hi);
        }
    }
    if (skip) {
        // Every sample fails a leg: the tile adds only its smallest r², at the sample with
        // the smallest |x| and the smallest |y| (r² is monotone in both).
        if (lindex == 0u) {
            let near = position(
                nearest_axis_index(0u, ix0, ix1, iz),
                nearest_axis_index(1u, iy0, iy1, iz),
                iz,
            );
            atomicStore(&wg_r2_inv, ~bitcast<u32>(dot(near.xy, near.xy)));
        }
    } else {
        var reachable = 0u;
        var r2_inv = 0u;
        var lci = 0u;
        var near1 = 0u;
        var near2 = 0u;
        var ball = 0u;
        var mode = 0u;
        let ix = ix0 + lid.x;
        for (var row = 0u; row < ROWS_PER_LANE; row++) {
            let iy = iy0 + lid.y + row * LANES_Y;
            if (ix > ix1 || iy > iy1) {
                break;
            }
            let p = grid.origin.xyz + grid.step * vec3<f32>(f32(ix), f32(iy), f32(iz));
            var s: Sample;
            if (NULL_KINEMATICS) {
                s = floor_sample(p);
            } else {
                // The roots once: the leg test below and then evaluate_roots use them.
                let roots = leg_roots(robot, p);
                if (quick && fails_a_leg(robot, roots)) {
                    r2_inv = max(r2_inv, ~bitcast<u32>(dot(p.xy, p.xy)));
                    continue;
                }
                s = evaluate_roots(robot, p, roots, false);
            }
            if (s.reasons == 0u) {
                reachable += 1u;
                lci += u32(round(s.lci * LCI_SCALE));
                near1 += select(0u, 1u, s.t1 < grid.near_type1);
                near2 += select(0u, 1u, s.t2 < grid.near_type2);
            } else {
                r2_inv = max(r2_inv, ~bitcast<u32>(dot(p.xy, p.xy)));
                ball += select(0u, 1u, (s.reasons & BALL_JOINT_BITS) != 0u);
                mode += select(0u, 1u, (s.reasons & REASON_ASSEMBLY_MODE_BIT) != 0u);
            }
        }
        if (reachable != 0u) {
            atomicAdd(&wg_reachable, reachable);
            atomicAdd(&wg_lci, lci);
            atomicAdd(&wg_near1, near1);
            atomicAdd(&wg_near2, near2);
        }
        if (r2_inv != 0u) {
            atomicMax(&wg_r2_inv, r2_inv);
            atomicAdd(&wg_ball, ball);
            atomicAdd(&wg_mode, mode);
        }
    }
    workgroupBarrier();

    if (lindex == 0u) {
        let acc = &layers[design * grid.layer_count + iz - grid.layer_base];
        let reachable = atomicLoad(&wg_reachable);
        if (reachable != 0u) {
            atomicAdd(&(*acc).reachable, reachable);
            let sum = atomicLoad(&wg_lci);
            let old = atomicAdd(&(*acc).lci_lo, sum);
            if (old + sum < old) {
                atomicAdd(&(*acc).lci_hi, 1u);
            }
            atomicAdd(&(*acc).near_type1, atomicLoad(&wg_near1));
            atomicAdd(&(*acc).near_type2, atomicLoad(&wg_near2));
        }
        atomicMax(&(*acc).min_unreachable_r2_inv, atomicLoad(&wg_r2_inv));
        atomicAdd(&(*acc).ball_joint_limited, atomicLoad(&wg_ball));
        atomicAdd(&(*acc).assembly_mode, atomicLoad(&wg_mode));
        if (!skip) {
            atomicAdd(&(*acc).evaluated, (ix1 - ix0 + 1u) * (iy1 - iy0 + 1u));
        }
    }
}
