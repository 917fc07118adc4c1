// The linear delta's dynamics in motion in f32, the twin of crates/model/src/dynamics.rs
// (`solve`, `inverse_dynamics`, `friction_effort`), linear_dynamics.rs (`leg_motions`,
// `efforts`), rods.rs (`rods_and_platform`, exact rods) and forward_dynamics.rs
// (`equation_of_motion`, `acceleration`): efforts from (p, v, a) with gravity on or off and the
// velocity terms, and the equation of motion E = M·a + h built from those efforts alone. The
// at-rest closed forms of the maps are the `dynamics` part; kernels import this one as
// `dynamics_motion`.
//
// With ρᵢ = p − cᵢ(qᵢ): q̇ᵢ = ρᵢ·v/(ρᵢ·wᵢ), q̈ᵢ = (ρᵢ·a + |v − q̇ᵢwᵢ|²)/(ρᵢ·wᵢ); the platform's
// M(a − g) = Σ fᵢ solved for the axial μᵢ (rows of [ρ̂₁ ρ̂₂ ρ̂₃]⁻¹); then
// Fᵢ = m_c(q̈ᵢ − g·wᵢ_z) + F_aᵢ·wᵢ with F_aᵢ = (m/6)(2q̈ᵢwᵢ + a) − (m/2)g + μᵢρ̂ᵢ.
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

// A rate within this fraction of the rounding of ρᵢ·v (f32's, ~1.2e-7·|ρ||v|) is none, as
// the reference's 1e-12 is for f64: Coulomb friction then takes sign 0.
const RATE_AT_REST: f32 = 1e-6;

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

// The legs at p for the dynamics: rods, units, ρᵢ·wᵢ, det[ρ̂₁ ρ̂₂ ρ̂₃]; `ok` false where the
// reference fails (IK, t1 ≤ 1e-12: SINGULAR_T1, |det| ≤ 1e-12: SINGULAR_T2).
struct Legs {
    q: vec3<f32>,
    rod: array<vec3<f32>, 3>,
    hat: array<vec3<f32>, 3>,
    along: vec3<f32>,
    det: f32,
    ok: bool,
}

fn motion_legs(robot: Robot, p: vec3<f32>) -> Legs {
    var out: Legs;
    let joints = ik_joints(robot, p, vec3<f32>(0.0));
    out.ok = joints.ok;
    out.q = joints.q;
    for (var leg = 0u; leg < 3u; leg++) {
        let rod = p - sphere_centre(robot, leg, out.q[leg]);
        let length_of_rod = length(rod);
        out.rod[leg] = rod;
        out.hat[leg] = rod / length_of_rod;
        out.along[leg] = dot(rod, robot.rail[leg].xyz);
        out.ok = out.ok && out.along[leg] > 1e-12 * length_of_rod;
    }
    out.det = dot(out.hat[0], cross(out.hat[1], out.hat[2]));
    out.ok = out.ok && abs(out.det) > 1e-12;
    return out;
}

// The efforts of motion (v, a) without friction, kg·mm/s², and the joint rates.
struct Efforts {
    effort: vec3<f32>,
    q_dot: vec3<f32>,
}

fn motion_efforts(robot: Robot, b: Bodies, legs: Legs, v: vec3<f32>, a: vec3<f32>, gravity: f32) -> Efforts {
    var out: Efforts;
    var q_ddot: vec3<f32>;
    let speed = length(v);
    for (var leg = 0u; leg < 3u; leg++) {
        let w = robot.rail[leg].xyz;
        let rod = legs.rod[leg];
        var rate = dot(rod, v) / legs.along[leg];
        if (abs(rate) <= RATE_AT_REST * length(rod) * speed / legs.along[leg]) {
            rate = 0.0;
        }
        let rod_rate = v - rate * w;
        out.q_dot[leg] = rate;
        q_ddot[leg] = (dot(rod, a) + dot(rod_rate, rod_rate)) / legs.along[leg];
    }
    let g = vec3<f32>(0.0, 0.0, gravity);
    let m = b.pair;
    var rhs = b.platform * (a - g);
    for (var leg = 0u; leg < 3u; leg++) {
        rhs += (m / 6.0) * (q_ddot[leg] * robot.rail[leg].xyz + 2.0 * a) - (m / 2.0) * g;
    }
    for (var leg = 0u; leg < 3u; leg++) {
        let w = robot.rail[leg].xyz;
        let mu = dot(cross(legs.hat[(leg + 1u) % 3u], legs.hat[(leg + 2u) % 3u]), rhs) / legs.det;
        let at_end = (m / 6.0) * (2.0 * q_ddot[leg] * w + a) - (m / 2.0) * g + mu * legs.hat[leg];
        out.effort[leg] = b.actuated * (q_ddot[leg] - gravity * w.z) + dot(at_end, w);
    }
    return out;
}

// Efforts (N) where the reference's `inverse_dynamics` gives them, without friction (the
// controller's model has none).
struct Forces {
    effort: vec3<f32>,
    ok: bool,
}

fn inverse_dynamics(robot: Robot, b: Bodies, gravity: f32, p: vec3<f32>, v: vec3<f32>, a: vec3<f32>) -> Forces {
    let legs = motion_legs(robot, p);
    let solved = motion_efforts(robot, b, legs, v, a, gravity);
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
}

// `friction`: (viscous N per mm/s, Coulomb N).
fn equation_of_motion(robot: Robot, b: Bodies, gravity: f32, friction: vec2<f32>, p: vec3<f32>, v: vec3<f32>) -> Motion {
    var out: Motion;
    let legs = motion_legs(robot, p);
    out.ok = legs.ok && b.valid != 0u && within(v, 1e9);
    let bias = motion_efforts(robot, b, legs, v, vec3<f32>(0.0), gravity);
    out.q_dot = bias.q_dot;
    out.bias = N_PER_KG_MM_S2 * bias.effort + friction.x * bias.q_dot + friction.y * sign(bias.q_dot);
    for (var k = 0u; k < 3u; k++) {
        var unit = vec3<f32>(0.0);
        unit[k] = 1.0;
        let column = motion_efforts(robot, b, legs, vec3<f32>(0.0), unit, 0.0);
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
