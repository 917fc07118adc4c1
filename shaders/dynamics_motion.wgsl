// The closed loop's dynamics in f32, the twin of crates/model/src/forward_dynamics.rs
// (`equation_of_motion`, `acceleration`) and of `inverse_dynamics`' checks: the joints and
// their rates by IK, the efforts by the `dynamics` part's `leg_dynamics`, and the equation of
// motion E = M·a + h built from those efforts alone. Kernels import this as
// `dynamics_motion`.
#import kinematics
#import dynamics

// One body set as `Bodies::new(masses, RodModel::Exact, ·)` assigns it (LaneParams' `plant`
// and `model` in crates/gpu/src/simulate_kernel.rs; layout-tested).
struct Bodies {
    // Platform and payload, kg.
    platform: f32,
    // One leg's rod pair (2·rod_kg), kg.
    pair: f32,
    // One carriage, kg.
    actuated: f32,
    // 1 where the masses pass `Masses::validate`; the reference refuses every state else.
    valid: u32,
}

// The joints at p with IK's limits (stroke, ball-joint cone: `ik`), and their rates
// q̇ = J·v with J's rows ρᵢ/(ρᵢ·wᵢ) (`jacobian`).
struct Joints {
    q: vec3<f32>,
    q_dot: vec3<f32>,
    ok: bool,
}

// Every component finite (by its bits: no NaN or infinity can compare true) and within
// `limit` (State::validate, MAX_LENGTH_MM and MAX_RATE).
fn within(x: vec3<f32>, limit: f32) -> bool {
    let exponent = bitcast<vec3<u32>>(x) & vec3<u32>(0x7f800000u);
    return all(exponent != vec3<u32>(0x7f800000u)) && all(abs(x) <= vec3<f32>(limit));
}

fn position_in_range(p: vec3<f32>) -> bool {
    return within(p, 1e6);
}

fn ik_joints(robot: Robot, p: vec3<f32>, v: vec3<f32>) -> Joints {
    var out: Joints;
    let prepared = prepare_roots(robot, p, leg_roots(robot, p), false);
    // IK checks the legs and the cone, not the assembly mode: prepare_roots returns before
    // that test whenever a leg fails.
    out.ok = position_in_range(p) && (prepared.sample.reasons & ~REASON_ASSEMBLY_MODE_BIT) == 0u;
    out.q = prepared.sample.q;
    for (var leg = 0u; leg < 3u; leg++) {
        let rod = p - sphere_centre(robot, leg, out.q[leg]);
        out.q_dot[leg] = dot(rod / dot(rod, robot.rail[leg].xyz), v);
    }
    return out;
}

// The legs at p: IK (its limits: the reference's Unreachable), then `legs_at`.
fn motion_legs(robot: Robot, p: vec3<f32>) -> Legs {
    let joints = ik_joints(robot, p, vec3<f32>(0.0));
    var out = legs_at(robot, p, joints.q);
    out.failure = select(MOTION_UNREACHABLE, out.failure, joints.ok);
    out.ok = out.ok && joints.ok;
    return out;
}

fn rod_bodies(b: Bodies) -> RodBodies {
    return RodBodies(b.platform, b.pair, b.actuated);
}

// Efforts (N) where the reference's `inverse_dynamics` gives them, without friction (the
// controller's model has none).
struct Forces {
    effort: vec3<f32>,
    ok: bool,
}

fn inverse_dynamics(robot: Robot, b: Bodies, gravity: f32, p: vec3<f32>, v: vec3<f32>, a: vec3<f32>) -> Forces {
    let legs = motion_legs(robot, p);
    let solved = leg_dynamics(robot, rod_bodies(b), legs, v, a, gravity);
    let ok = legs.ok && b.valid != 0u && within(v, 1e9) && within(a, 1e9);
    return Forces(N_PER_KG_MM_S2 * solved.effort, ok);
}

// E = M·a + h at (p, v): the rows of M (N per mm/s²), h (N: gravity, velocity terms and
// friction c·q̇ + F_c·sign(q̇), sign 0 at rest) and q̇.
struct Motion {
    rows: array<vec3<f32>, 3>,
    bias: vec3<f32>,
    q_dot: vec3<f32>,
    ok: bool,
    // MOTION_*: why not `ok`.
    failure: u32,
}

// `friction`: (viscous N per mm/s, Coulomb N).
fn equation_of_motion(robot: Robot, b: Bodies, gravity: f32, friction: vec2<f32>, p: vec3<f32>, v: vec3<f32>) -> Motion {
    var out: Motion;
    let legs = motion_legs(robot, p);
    let state_ok = b.valid != 0u && within(v, 1e9);
    out.ok = legs.ok && state_ok;
    // The reference checks the state and the masses before the legs.
    out.failure = select(MOTION_OTHER, legs.failure, state_ok);
    let bias = leg_dynamics(robot, rod_bodies(b), legs, v, vec3<f32>(0.0), gravity);
    out.q_dot = bias.q_dot;
    out.bias = N_PER_KG_MM_S2 * bias.effort + friction.x * bias.q_dot + friction.y * sign(bias.q_dot);
    for (var k = 0u; k < 3u; k++) {
        var unit = vec3<f32>(0.0);
        unit[k] = 1.0;
        let column = leg_dynamics(robot, rod_bodies(b), legs, vec3<f32>(0.0), unit, 0.0);
        for (var leg = 0u; leg < 3u; leg++) {
            out.rows[leg][k] = N_PER_KG_MM_S2 * column.effort[leg];
        }
    }
    return out;
}

// a with M·a = effort − h (Cramer: M⁻¹'s columns are the rows' cross products over det M;
// no guard, as the reference's DMat3::inverse has none: M is regular wherever `ok`).
fn motion_acceleration(m: Motion, effort: vec3<f32>) -> vec3<f32> {
    let rhs = effort - m.bias;
    let c0 = cross(m.rows[1], m.rows[2]);
    let c1 = cross(m.rows[2], m.rows[0]);
    let c2 = cross(m.rows[0], m.rows[1]);
    return (rhs.x * c0 + rhs.y * c1 + rhs.z * c2) / dot(m.rows[0], c0);
}
