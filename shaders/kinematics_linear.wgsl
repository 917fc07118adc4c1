// The linear delta's kinematics in f32, the twin of crates/model/src/kinematics.rs (DESIGN §1
// and §3): the robot's parameters, IK with its reasons, the Jacobian metrics of a sample, the
// legs' reach tests the summary kernel skips tiles with, and FK. One part per architecture;
// kernels import it as `kinematics`.
#import constants
#import sample
#import svd
#import evaluate
#import spheres

// The robot's parameters (RobotParams in crates/gpu/src/params.rs; layout-tested).
struct Robot {
    // xyz: uᵢ, the radial unit vectors; w unused (no vec3 in buffers).
    radial: array<vec4<f32>, 3>,
    // xyz: wᵢ, the unit rail directions.
    rail: array<vec4<f32>, 3>,
    // xyz: unit rod directions at home (mid-stroke); ball-joint angles are measured from these.
    home_dir: array<vec4<f32>, 3>,
    // R_b − r_e, mm.
    pivot_offset: f32,
    rod_length: f32,
    stroke_min: f32,
    stroke_max: f32,
    // Ball-joint cone limit in degrees; negative when the robot has none.
    cone_limit_deg: f32,
    // cos(cone_limit_deg), or −2 when there is no cone: the kernel compares cosines, not angles.
    cone_cos: f32,
    _pad0: f32,
    _pad1: f32,
}

// `Sample` and `reason_bit` come from the contract (the `sample` part).

// The seed's branch s = b − √D, in the form without cancellation when b > 0.
// Returns (q, D); D < 0 means no real solution.
fn leg_root(robot: Robot, leg: u32, p: vec3<f32>) -> vec2<f32> {
    let d = p - robot.pivot_offset * robot.radial[leg].xyz;
    let b = dot(d, robot.rail[leg].xyz);
    let c = dot(d, d) - robot.rod_length * robot.rod_length;
    let disc = b * b - c;
    if (disc < 0.0) {
        return vec2<f32>(0.0, disc);
    }
    let root = sqrt(disc);
    var q: f32;
    if (b > 0.0) {
        q = c / (b + root);
    } else {
        q = b - root;
    }
    return vec2<f32>(q, disc);
}

fn sphere_centre(robot: Robot, leg: u32, q: f32) -> vec3<f32> {
    return robot.pivot_offset * robot.radial[leg].xyz + q * robot.rail[leg].xyz;
}

// Angle between two vectors in degrees, atan2 form (exact near 0°, unlike acos).
fn angle_deg(a: vec3<f32>, b: vec3<f32>) -> f32 {
    return degrees(atan2(length(cross(a, b)), dot(a, b)));
}

// The legs' roots as `evaluate` (the evaluate part) passes them on.
alias Roots = array<vec2<f32>, 3>;

// Every leg's (q, D) at p.
fn leg_roots(robot: Robot, p: vec3<f32>) -> array<vec2<f32>, 3> {
    return array<vec2<f32>, 3>(leg_root(robot, 0u, p), leg_root(robot, 1u, p), leg_root(robot, 2u, p));
}


// One leg's part of reach_margin: `margin` with the leg's slacks folded in, its rod and its
// travel (the root, or the vertex b where D < 0). The legs' parts are called with constant
// legs, never from a loop: llvmpipe keeps such a loop, and then reads the robot's per-leg
// vectors lane by lane (DESIGN §7, "Uniforms read once, legs by constants").
struct LegSlack {
    margin: f32,
    rod: vec3<f32>,
    travel: f32,
}

fn leg_slack(robot: Robot, leg: u32, p: vec3<f32>, root: vec2<f32>, margin: f32,
             cone_scale: f32) -> LegSlack {
    let rod = robot.rod_length;
    let d = p - robot.pivot_offset * robot.radial[leg].xyz;
    let s = select(dot(d, robot.rail[leg].xyz), root.x, root.y >= 0.0);
    var folded = min(margin, min(root.y / (2.0 * rod), min(s - robot.stroke_min, robot.stroke_max - s)));
    let r = p - sphere_centre(robot, leg, s);
    if (robot.cone_cos >= -1.0) {
        folded = min(folded, (dot(r, robot.home_dir[leg].xyz) / rod - robot.cone_cos) * cone_scale);
    }
    return LegSlack(folded, r, s);
}

// The reach margin (linear::reach_margin in the reference), mm: the smallest slack of the
// constraints of reachability, defined at every sample. Per leg D/(2L), the stroke slacks of
// the root (the vertex b where D < 0), the cone slack; then the assembly mode L·det[ρ]/L³.
fn reach_margin(robot: Robot, p: vec3<f32>, roots: array<vec2<f32>, 3>) -> f32 {
    let rod = robot.rod_length;
    // L / max(sin θmax, 0.25), from cos θmax (cone_cos < −1: no cone).
    let cone_scale = rod / max(sqrt(max(1.0 - robot.cone_cos * robot.cone_cos, 0.0)), 0.25);
    let leg0 = leg_slack(robot, 0u, p, roots[0], 1e30, cone_scale);
    let leg1 = leg_slack(robot, 1u, p, roots[1], leg0.margin, cone_scale);
    let leg2 = leg_slack(robot, 2u, p, roots[2], leg1.margin, cone_scale);
    let c0 = sphere_centre(robot, 0u, leg0.travel);
    let normal_z = cross(sphere_centre(robot, 1u, leg1.travel) - c0,
        sphere_centre(robot, 2u, leg2.travel) - c0).z;
    let det = dot(leg0.rod, cross(leg1.rod, leg2.rod)) / (rod * rod);
    return min(leg2.margin, select(-det, det, normal_z >= 0.0));
}

// One leg of prepare_roots (called with a constant leg, as leg_slack): its reason bits and
// joint value into `s`, the smallest cosine to home so far and its leg; returns its unit rod,
// (0, 0, 1) where it has no root.
fn prepare_leg(robot: Robot, leg: u32, p: vec3<f32>, root: vec2<f32>, inv_rod: f32,
               s: ptr<function, Sample>, min_cos: ptr<function, f32>,
               worst_leg: ptr<function, u32>) -> vec3<f32> {
    if (root.y < 0.0) {
        (*s).reasons |= reason_bit(leg, REASON_NO_SOLUTION);
        return vec3<f32>(0.0, 0.0, 1.0);
    }
    let q = root.x;
    (*s).q[leg] = q;
    if (q < robot.stroke_min) {
        (*s).reasons |= reason_bit(leg, REASON_BELOW_STROKE);
    }
    if (q > robot.stroke_max) {
        (*s).reasons |= reason_bit(leg, REASON_ABOVE_STROKE);
    }
    let unit = (p - sphere_centre(robot, leg, q)) * inv_rod;
    let cos_home = dot(unit, robot.home_dir[leg].xyz);
    if (cos_home < robot.cone_cos) {
        (*s).reasons |= reason_bit(leg, REASON_BALL_JOINT);
    }
    if (cos_home < *min_cos) {
        *min_cos = cos_home;
        *worst_leg = leg;
    }
    return unit;
}

// Row `leg` of J, ρ̂/(ρ̂·w), folding |ρ̂·w| into `t1` (a constant leg, as leg_slack).
fn jacobian_row(robot: Robot, leg: u32, unit: vec3<f32>, t1: ptr<function, f32>) -> vec3<f32> {
    let along = dot(unit, robot.rail[leg].xyz);
    *t1 = min(*t1, abs(along));
    return unit / along;
}

// Everything of `evaluate` but the singular values: q, the reasons, t1, t2 and (when
// `full`) the reach margin and the ball-joint angle, with the rows of J for a reachable
// sample.
fn prepare_roots(robot: Robot, p: vec3<f32>, roots: array<vec2<f32>, 3>, full: bool) -> Prepared {
    var out: Prepared;
    out.rows = array<vec3<f32>, 3>(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 1.0, 0.0), vec3<f32>(0.0, 0.0, 1.0));
    // Zero-initialised, as WGSL does: every metric is 0 until it is computed.
    var s: Sample;
    if (full) {
        s.reach_margin = reach_margin(robot, p, roots);
    }
    // Unit rods: |ρ| = L on every solved leg, so ρ/L needs no square root.
    let inv_rod = 1.0 / robot.rod_length;
    var min_cos = 2.0;
    var worst_leg = 0u;
    let units = array<vec3<f32>, 3>(
        prepare_leg(robot, 0u, p, roots[0], inv_rod, &s, &min_cos, &worst_leg),
        prepare_leg(robot, 1u, p, roots[1], inv_rod, &s, &min_cos, &worst_leg),
        prepare_leg(robot, 2u, p, roots[2], inv_rod, &s, &min_cos, &worst_leg),
    );
    if (s.reasons != 0u) {
        out.sample = s;
        return out;
    }
    // FK takes the root on the side of n = (c₂−c₁)×(c₃−c₁) with positive z, and
    // det[ρ₁ρ₂ρ₃] = (P − c₁)·n says which side this configuration is on.
    let c0 = sphere_centre(robot, 0u, s.q.x);
    let c1 = sphere_centre(robot, 1u, s.q.y);
    let c2 = sphere_centre(robot, 2u, s.q.z);
    let normal_z = cross(c1 - c0, c2 - c0).z;
    let det = dot(units[0], cross(units[1], units[2]));
    let same_mode = select(det <= 0.0, det >= 0.0, normal_z >= 0.0);
    if (!same_mode) {
        s.reasons |= REASON_ASSEMBLY_MODE_BIT;
        out.sample = s;
        return out;
    }
    // Rows of J: ρᵢ/(ρᵢ·wᵢ) = ρ̂ᵢ/(ρ̂ᵢ·wᵢ).
    var t1 = 1e30;
    out.rows = array<vec3<f32>, 3>(
        jacobian_row(robot, 0u, units[0], &t1),
        jacobian_row(robot, 1u, units[1], &t1),
        jacobian_row(robot, 2u, units[2], &t1),
    );
    s.t1 = t1;
    s.t2 = abs(det);
    let margins = min(s.q - vec3<f32>(robot.stroke_min), vec3<f32>(robot.stroke_max) - s.q);
    s.stroke_margin = min(margins.x, min(margins.y, margins.z));
    if (full) {
        // The worst leg's vectors by selects, not by index (see leg_slack).
        let worst_unit = select(select(units[0], units[1], worst_leg == 1u), units[2], worst_leg == 2u);
        let home = robot.home_dir;
        let worst_home = select(select(home[0].xyz, home[1].xyz, worst_leg == 1u), home[2].xyz,
            worst_leg == 2u);
        s.ball_joint_deg = angle_deg(worst_unit, worst_home);
    }
    out.sample = s;
    return out;
}

// True when prepare_roots(robot, p, roots, ·) (and so evaluate) flags a leg with no real root
// or a root outside the stroke: the same comparisons. For a robot without a ball-joint cone such a sample
// carries no ball-joint bit and never reaches the assembly-mode test, so the reductions need
// nothing more from it.
fn fails_a_leg(robot: Robot, roots: array<vec2<f32>, 3>) -> bool {
    return leg_fails(robot, roots[0]) || leg_fails(robot, roots[1]) || leg_fails(robot, roots[2]);
}

fn leg_fails(robot: Robot, root: vec2<f32>) -> bool {
    return root.y < 0.0 || root.x < robot.stroke_min || root.x > robot.stroke_max;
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

// The FK status codes (FK_*) come from crates/map/src/jointmap/contract.rs.
struct Forward {
    p: vec3<f32>,
    status: u32,
    // |det[ρ̂₁ ρ̂₂ ρ̂₃]| of the pose (0 unless status is FK_OK).
    t2: f32,
}

// The f32 twin of `fk` in src/kinematics.rs: the three rod spheres intersected by
// trilateration for any azimuths, the root with the larger z, then IK's branch (ρᵢ·wᵢ ≥ 0)
// and the ball-joint cone checked. The joint values are assumed inside the stroke.
fn forward(robot: Robot, q: vec3<f32>) -> Forward {
    var out: Forward;
    out.p = vec3<f32>(0.0);
    out.status = FK_OK;
    out.t2 = 0.0;
    let c0 = sphere_centre(robot, 0u, q.x);
    let c1 = sphere_centre(robot, 1u, q.y);
    let c2 = sphere_centre(robot, 2u, q.z);
    // f32 resolves lengths to about 1e-7 of the scale; closer than 1e-6 is degenerate.
    let scale = robot.rod_length + abs(robot.pivot_offset) + abs(q.x) + abs(q.y) + abs(q.z);
    let hit = three_spheres(c0, c1, c2, robot.rod_length, scale);
    if (hit.status != FK_OK) {
        out.status = hit.status;
        return out;
    }
    let p = hit.p;
    out.p = p;
    let inv_rod = 1.0 / robot.rod_length;
    let u0 = (p - c0) * inv_rod;
    let u1 = (p - c1) * inv_rod;
    let u2 = (p - c2) * inv_rod;
    if (dot(u0, robot.rail[0].xyz) < 0.0 || dot(u1, robot.rail[1].xyz) < 0.0
        || dot(u2, robot.rail[2].xyz) < 0.0) {
        out.status = FK_OTHER_BRANCH;
        return out;
    }
    if (dot(u0, robot.home_dir[0].xyz) < robot.cone_cos || dot(u1, robot.home_dir[1].xyz) < robot.cone_cos
        || dot(u2, robot.home_dir[2].xyz) < robot.cone_cos) {
        out.status = FK_BALL_JOINT;
        return out;
    }
    out.t2 = abs(dot(u0, cross(u1, u2)));
    return out;
}
