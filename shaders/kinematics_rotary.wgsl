// The rotary (Clavel) delta's kinematics in f32, the twin of crates/model/src/rotary.rs,
// rotary_metrics.rs and rotary_fk.rs (DESIGN §7 and §11): the robot's parameters, each leg's
// root, the evaluation contract with its reasons, the legs' reach tests and FK, under the
// same names as kinematics_linear.wgsl so that a kernel importing `kinematics` runs on either.
//
// Units: radians inside; `Sample.q` and `forward`'s joint values are degrees (the interface
// unit, as the f64 reference's Sample), so that a kernel's round trip forward(robot, s.q)
// needs no conversion. σ is exported in deg/mm (J is rad/mm), `stroke_margin` and
// `ball_joint_deg` in degrees, `reach_margin` in mm.
//
// Precision: WGSL guarantees little of sin, cos and atan2 (sin and cos to 2⁻¹¹ absolute on
// [−π, π], atan2 to 4096 ulp; llvmpipe's atan2 is off by 3.3e-6 rad, which alone put q past
// its bound at a far point of a large robot). The evaluation uses no sin or cos: the arm's
// direction (cos q, sin q) at the root is the normalised pair whose atan2 is q, exact algebra.
// q itself, the offset from the range's middle and the ball-joint angle come from
// `atan2_precise` (2.6e-7 rad, about an ulp of π, on llvmpipe), once each, of arguments with
// relative error O(ε). FK, given angles, has to take the built-in sin and cos.
#import constants
#import sample
#import svd
#import evaluate
#import spheres

// The robot's parameters (RotaryRobotParams in crates/gpu/src/rotary_params.rs;
// layout-tested). The same 176 bytes as the linear delta's Robot.
struct RotaryRobot {
    // xyz: uᵢ, the radial unit vectors; w unused (no vec3 in buffers). τᵢ = ẑ × uᵢ, the
    // shoulder axis, is (−u.y, u.x, 0).
    radial: array<vec4<f32>, 3>,
    // xyz: unit rod directions at home, base frame: the platform joints' reference.
    home_dir: array<vec4<f32>, 3>,
    // xyz: the same directions along (the arm âᵢ, its normal n̂ᵢ, τᵢ) at home: the elbow
    // joints' reference, carried with the arm.
    home_in_arm: array<vec4<f32>, 3>,
    // R − r, mm.
    pivot_offset: f32,
    // L_a, mm.
    upper_arm_length: f32,
    // L_b, mm.
    rod_length: f32,
    // cos and sin of c, the middle of the joint range: the offset Δ = q − c comes from one
    // atan2 of the arm direction turned by −c, wrapped into (−π, π] by construction.
    centre_cos: f32,
    centre_sin: f32,
    // h, half the joint range, radians in (0, π).
    half_range: f32,
    // Ball-joint cone limit in degrees; negative when the robot has none (map_summary reads it).
    cone_limit_deg: f32,
    // cos(cone_limit_deg), or −2 when there is no cone: the kernel compares cosines, not angles.
    cone_cos: f32,
}

// The kernels name the architecture's parameters `Robot`.
alias Robot = RotaryRobot;

// `Sample` and `reason_bit` come from the contract (the `sample` part).

// One leg's root (rotary::leg_root and the slacks of rotary_metrics::leg_check).
struct LegRoot {
    // The elbow-out root, radians in (−π, π]; where D < 0, its limit as D → 0.
    q: f32,
    // D = a² + z² − K², mm²: a real root where ≥ 0.
    discriminant: f32,
    // The reach margin's no-root term D·L_a / (L_b·(√(a² + z²) + |K|)), mm: unit slope at D = 0.
    slack_mm: f32,
    // Δ = q − c wrapped into (−π, π].
    offset: f32,
    // (cos q, sin q).
    arm: vec2<f32>,
}

// atan2(y, x) in (−π, π] to about an ulp of π, for any WGSL implementation: octant
// reduction to t = min/max in [0, 1], then t > tan(π/8) mapped to (t − 1)/(t + 1) about π/4,
// and Cephes' atanf polynomial (2 ulp relative on |s| ≤ tan(π/8)). y = ±0 with x < 0 gives
// π, the end the range includes; (0, 0) gives 0.
fn atan2_precise(y: f32, x: f32) -> f32 {
    let ax = abs(x);
    let ay = abs(y);
    let big = max(ax, ay);
    let t = select(min(ax, ay) / big, 0.0, big == 0.0);
    let reduced = t > 0.41421356;
    let s = select(t, (t - 1.0) / (t + 1.0), reduced);
    let z = s * s;
    var r = (((0.0805374449538 * z - 0.138776856032) * z + 0.199777106478) * z - 0.333329491539) * z * s + s;
    r += select(0.0, 0.7853981633974483, reduced);
    r = select(r, 1.5707963267948966 - r, ay > ax);
    r = select(r, 3.141592653589793 - r, x < 0.0);
    return select(r, -r, y < 0.0);
}

fn shoulder_axis(robot: Robot, leg: u32) -> vec3<f32> {
    let u = robot.radial[leg];
    return vec3<f32>(-u.y, u.x, 0.0);
}

// The elbow-out root of a·cos q + z·sin q = K. With X = a·K + z·√D and Y = z·K − a·√D,
// q = atan2(Y, X) is atan2(z, a) − atan2(√D, K) with no cancellation and no wrap (the
// reference's one atan2), and (X, Y)/|(X, Y)| is (cos q, sin q).
fn leg_root(robot: Robot, leg: u32, p: vec3<f32>) -> LegRoot {
    let arm_length = robot.upper_arm_length;
    let rod = robot.rod_length;
    let u = robot.radial[leg].xyz;
    let d = p - robot.pivot_offset * u;
    let a = dot(d, u);
    let z = d.z;
    let k = (dot(d, d) + arm_length * arm_length - rod * rod) / (2.0 * arm_length);
    let in_plane_squared = a * a + z * z;
    let disc = in_plane_squared - k * k;
    let root = sqrt(max(disc, 0.0));
    let xy = vec2<f32>(a * k + z * root, z * k - a * root);
    var out: LegRoot;
    out.q = atan2_precise(xy.y, xy.x);
    out.discriminant = disc;
    let scale = sqrt(in_plane_squared) + abs(k);
    out.slack_mm = disc * arm_length / (rod * max(scale, 1.1754944e-38));
    // X = Y = 0 only with the point on the shoulder axis and K = 0: any direction will do.
    let norm = length(xy);
    out.arm = select(vec2<f32>(1.0, 0.0), xy / norm, norm > 0.0);
    // The arm direction turned by −c: (cos Δ, sin Δ).
    let c = vec2<f32>(robot.centre_cos, robot.centre_sin);
    out.offset = atan2_precise(out.arm.y * c.x - out.arm.x * c.y, out.arm.x * c.x + out.arm.y * c.y);
    return out;
}

// The legs' roots as `evaluate` (the evaluate part) passes them on.
alias Roots = array<LegRoot, 3>;

// Every leg's root at p.
fn leg_roots(robot: Robot, p: vec3<f32>) -> array<LegRoot, 3> {
    return array<LegRoot, 3>(leg_root(robot, 0u, p), leg_root(robot, 1u, p), leg_root(robot, 2u, p));
}

// The joint-range slack h − |Δ|, radians (L_a times it is the reach margin's joint term).
fn joint_slack(robot: Robot, root: LegRoot) -> f32 {
    return robot.half_range - abs(root.offset);
}

// FK's sphere centre Bᵢ − r·uᵢ for the arm direction (cos q, sin q).
fn sphere_centre(robot: Robot, leg: u32, arm: vec2<f32>) -> vec3<f32> {
    let u = robot.radial[leg].xyz;
    return robot.pivot_offset * u + robot.upper_arm_length * (arm.x * u + vec3<f32>(0.0, 0.0, arm.y));
}

// Angle between two vectors in degrees, atan2 form (exact near 0°, unlike acos).
fn angle_deg(a: vec3<f32>, b: vec3<f32>) -> f32 {
    return degrees(atan2_precise(length(cross(a, b)), dot(a, b)));
}

// A leg at its root: what the contract needs beyond the root itself.
struct LegPose {
    // ρᵢ = P − (Bᵢ − r·uᵢ), mm, and the sphere centre it starts from.
    rod: vec3<f32>,
    centre: vec3<f32>,
    // n̂ᵢ = −sin q·uᵢ + cos q·ẑ: bᵢ = ∂Bᵢ/∂qᵢ = L_a·n̂ᵢ.
    normal: vec3<f32>,
    // The elbow joint's reference, the home rod direction as the arm carries it.
    elbow_ref: vec3<f32>,
    // ρ·ĥ/L_b of the elbow and of the platform joint.
    cos_elbow: f32,
    cos_platform: f32,
}

fn leg_pose(robot: Robot, leg: u32, p: vec3<f32>, arm: vec2<f32>) -> LegPose {
    let u = robot.radial[leg].xyz;
    let along = arm.x * u + vec3<f32>(0.0, 0.0, arm.y);
    let normal = -arm.y * u + vec3<f32>(0.0, 0.0, arm.x);
    let home = robot.home_in_arm[leg].xyz;
    var out: LegPose;
    out.centre = sphere_centre(robot, leg, arm);
    out.rod = p - out.centre;
    out.normal = normal;
    out.elbow_ref = home.x * along + home.y * normal + home.z * shoulder_axis(robot, leg);
    let inv_rod = 1.0 / robot.rod_length;
    out.cos_elbow = dot(out.rod, out.elbow_ref) * inv_rod;
    out.cos_platform = dot(out.rod, robot.home_dir[leg].xyz) * inv_rod;
    return out;
}

// The wider of the leg's two ball joints, degrees.
fn widest_deg(robot: Robot, leg: u32, pose: LegPose) -> f32 {
    let reference = select(robot.home_dir[leg].xyz, pose.elbow_ref, pose.cos_elbow <= pose.cos_platform);
    return angle_deg(pose.rod, reference);
}

// det[ρ₁ ρ₂ ρ₃]/L_b², mm, signed positive on the side of the sphere centres' plane that FK
// takes (its normal's positive-z side): rotary_metrics::assembly_slack.
fn assembly_slack(robot: Robot, poses: array<LegPose, 3>) -> f32 {
    let c0 = poses[0].centre;
    let normal_z = cross(poses[1].centre - c0, poses[2].centre - c0).z;
    let rod = robot.rod_length;
    let det = dot(poses[0].rod, cross(poses[1].rod, poses[2].rod)) / (rod * rod);
    return select(-det, det, normal_z >= 0.0);
}


// The reach margin (rotary_metrics::evaluate), mm, defined at every sample: per leg the
// no-root term, L_a·(h − |Δ|) at the root (at its D → 0 limit where D < 0), with a cone
// (cos − cos θmax)·L_b/max(sin θmax, 0.25) of the wider joint; then the assembly slack.
fn reach_margin(robot: Robot, roots: array<LegRoot, 3>, poses: array<LegPose, 3>) -> f32 {
    // L_b / max(sin θmax, 0.25), from cos θmax (cone_cos < −1: no cone).
    let cone_scale = robot.rod_length
        / max(sqrt(max(1.0 - robot.cone_cos * robot.cone_cos, 0.0)), 0.25);
    var margin = 1e30;
    for (var leg = 0u; leg < 3u; leg++) {
        let root = roots[leg];
        margin = min(margin, min(root.slack_mm, robot.upper_arm_length * joint_slack(robot, root)));
        if (robot.cone_cos >= -1.0) {
            let pose = poses[leg];
            let cos = min(pose.cos_elbow, pose.cos_platform);
            margin = min(margin, (cos - robot.cone_cos) * cone_scale);
        }
    }
    return min(margin, assembly_slack(robot, poses));
}

// Everything of `evaluate` but the singular values: q, the reasons, t1, t2, the joint margin
// and (when `full`) the reach margin and the ball-joint angle, with the rows of J for a
// reachable sample.
fn prepare_roots(robot: Robot, p: vec3<f32>, roots: array<LegRoot, 3>, full: bool) -> Prepared {
    var out: Prepared;
    out.rows = array<vec3<f32>, 3>(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 1.0, 0.0), vec3<f32>(0.0, 0.0, 1.0));
    // Zero-initialised, as WGSL does: every metric is 0 until it is computed.
    var s: Sample;
    var poses: array<LegPose, 3>;
    for (var leg = 0u; leg < 3u; leg++) {
        let root = roots[leg];
        poses[leg] = leg_pose(robot, leg, p, root.arm);
        if (root.discriminant < 0.0) {
            s.reasons |= reason_bit(leg, REASON_NO_SOLUTION);
            continue;
        }
        s.q[leg] = degrees(root.q);
        if (joint_slack(robot, root) < 0.0) {
            // The nearer end around the circle.
            s.reasons |= reason_bit(leg, select(REASON_ABOVE_STROKE, REASON_BELOW_STROKE, root.offset < 0.0));
        }
        if (min(poses[leg].cos_elbow, poses[leg].cos_platform) < robot.cone_cos) {
            s.reasons |= reason_bit(leg, REASON_BALL_JOINT);
        }
    }
    if (full) {
        s.reach_margin = reach_margin(robot, roots, poses);
    }
    if (s.reasons != 0u) {
        out.sample = s;
        return out;
    }
    let assembly = assembly_slack(robot, poses);
    if (assembly < 0.0) {
        s.reasons |= REASON_ASSEMBLY_MODE_BIT;
        out.sample = s;
        return out;
    }
    // Rows of J: ρᵢ/(ρᵢ·bᵢ) = ρ̂ᵢ/(L_a·ρ̂ᵢ·n̂ᵢ) rad/mm, scaled to deg/mm so that the singular
    // values come out in the exported unit. |ρ| = L_b on a solved leg: ρ/L_b needs no root.
    let inv_rod = 1.0 / robot.rod_length;
    var units: array<vec3<f32>, 3>;
    var t1 = 1e30;
    var joint_margin = 1e30;
    var ball_joint = 0.0;
    for (var leg = 0u; leg < 3u; leg++) {
        let unit = poses[leg].rod * inv_rod;
        let along = dot(unit, poses[leg].normal);
        units[leg] = unit;
        out.rows[leg] = unit * (57.29577951308232 / (robot.upper_arm_length * along));
        t1 = min(t1, abs(along));
        joint_margin = min(joint_margin, joint_slack(robot, roots[leg]));
        if (full) {
            ball_joint = max(ball_joint, widest_deg(robot, leg, poses[leg]));
        }
    }
    s.t1 = t1;
    s.t2 = abs(dot(units[0], cross(units[1], units[2])));
    s.stroke_margin = degrees(joint_margin);
    s.ball_joint_deg = ball_joint;
    out.sample = s;
    return out;
}

// True when prepare_roots(robot, p, roots, ·) (and so evaluate) flags a leg with no real root
// or a root outside the joint range: the same comparisons. For a robot without a ball-joint
// cone such a sample carries no ball-joint bit and never reaches the assembly-mode test, so
// the reductions need nothing more from it.
fn fails_a_leg(robot: Robot, roots: array<LegRoot, 3>) -> bool {
    var fails = false;
    for (var leg = 0u; leg < 3u; leg++) {
        let root = roots[leg];
        fails = fails || root.discriminant < 0.0 || joint_slack(robot, root) < 0.0;
    }
    return fails;
}

// True when no point of the box [lo, hi] is at rod_length from any point of the whole
// circle of leg `leg`'s sphere centres (radius L_a about s = (R − r)·uᵢ in the leg's vertical
// plane): then each of its samples has D < 0 on that leg, so fails_a_leg holds for all of
// them. The joint range is not used (the circle holds every arc of it), so a box that fails
// only on the range is not skipped. The distance of x to the circle's farthest point,
// √(t² + (ρ + L_a)²) (t along τᵢ, ρ in the plane), is convex in x, so "all nearer than L_b"
// is exact at the corners; "all farther than L_b" uses three lower bounds of the distance to
// the circle: its value at the centre less the half diagonal (it is 1-Lipschitz), the box's
// distance to s less L_a, and the box's smallest |t|. The margin, 1e-3·L_b, is far above
// leg_root's f32 error in D (ε·|d|², a distance error of ε·|d|).
fn box_fails_leg(robot: Robot, leg: u32, lo: vec3<f32>, hi: vec3<f32>) -> bool {
    let u = robot.radial[leg].xyz;
    let axis = shoulder_axis(robot, leg);
    let s = robot.pivot_offset * u;
    let arm_length = robot.upper_arm_length;
    let rod = robot.rod_length;
    let margin = 1e-3 * rod;
    var farthest = 0.0;
    for (var k = 0u; k < 8u; k++) {
        let corner = select(lo, hi, vec3<bool>((k & 1u) != 0u, (k & 2u) != 0u, (k & 4u) != 0u));
        farthest = max(farthest, circle_distances(corner - s, u, axis, arm_length).y);
    }
    if (farthest < rod - margin) {
        return true;
    }
    let centre = 0.5 * (lo + hi);
    let half = 0.5 * (hi - lo);
    let gap = max(vec3<f32>(0.0), max(lo - s, s - hi));
    let t_centre = dot(centre - s, axis);
    let t_spread = dot(abs(axis), half);
    let near = max(
        circle_distances(centre - s, u, axis, arm_length).x - length(half),
        max(length(gap) - arm_length, abs(t_centre) - t_spread),
    );
    return near > rod + margin;
}

// (nearest, farthest) distance of the offset x from the circle of radius `radius` about the
// origin in the plane spanned by u and ẑ (normal `axis`).
fn circle_distances(x: vec3<f32>, u: vec3<f32>, axis: vec3<f32>, radius: f32) -> vec2<f32> {
    let t = dot(x, axis);
    let in_plane = length(vec2<f32>(dot(x, u), x.z));
    return vec2<f32>(length(vec2<f32>(t, in_plane - radius)), length(vec2<f32>(t, in_plane + radius)));
}

// The FK status codes (FK_*) come from crates/map/src/jointmap/contract.rs.
struct Forward {
    p: vec3<f32>,
    status: u32,
    // |det[ρ̂₁ ρ̂₂ ρ̂₃]| of the pose (0 unless status is FK_OK).
    t2: f32,
}

// The f32 twin of rotary_fk::fk, joint values in degrees: the three rod spheres (centres
// Bᵢ − r·uᵢ, radius L_b) intersected by trilateration for any azimuths, the root with the
// larger z, then IK's branch (ρᵢ·bᵢ ≥ 0) and the ball-joint cone checked. The joint values
// are assumed inside the joint range (a joint grid spans it; `evaluate`'s roots are in it).
fn forward(robot: Robot, q_deg: vec3<f32>) -> Forward {
    var out: Forward;
    out.p = vec3<f32>(0.0);
    out.status = FK_OK;
    out.t2 = 0.0;
    let q = radians(q_deg);
    var arms: array<vec2<f32>, 3>;
    arms[0] = vec2<f32>(cos(q.x), sin(q.x));
    arms[1] = vec2<f32>(cos(q.y), sin(q.y));
    arms[2] = vec2<f32>(cos(q.z), sin(q.z));
    let c0 = sphere_centre(robot, 0u, arms[0]);
    let c1 = sphere_centre(robot, 1u, arms[1]);
    let c2 = sphere_centre(robot, 2u, arms[2]);
    // f32 resolves lengths to about 1e-7 of the scale; closer than 1e-6 is degenerate.
    let scale = robot.rod_length + abs(robot.pivot_offset) + robot.upper_arm_length;
    let hit = three_spheres(c0, c1, c2, robot.rod_length, scale);
    if (hit.status != FK_OK) {
        out.status = hit.status;
        return out;
    }
    let p = hit.p;
    out.p = p;
    // Leg by leg, the branch and then the cone, as the reference reports the first failure.
    var poses: array<LegPose, 3>;
    var status = FK_OK;
    for (var leg = 0u; leg < 3u; leg++) {
        let pose = leg_pose(robot, leg, p, arms[leg]);
        poses[leg] = pose;
        if (status == FK_OK && dot(pose.rod, pose.normal) < 0.0) {
            status = FK_OTHER_BRANCH;
        }
        if (status == FK_OK && min(pose.cos_elbow, pose.cos_platform) < robot.cone_cos) {
            status = FK_BALL_JOINT;
        }
    }
    if (status != FK_OK) {
        out.status = status;
        return out;
    }
    let inv_rod = 1.0 / robot.rod_length;
    out.t2 = abs(dot(poses[0].rod * inv_rod, cross(poses[1].rod * inv_rod, poses[2].rod * inv_rod)));
    return out;
}
