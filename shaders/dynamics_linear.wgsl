// The linear delta's dynamics at rest in f32, the twin of crates/model/src/dynamics.rs and
// linear_dynamics.rs (DESIGN §8): E = K·a + G for the efforts and T = K_T·a + G_T for the leg
// forces, and what a map records of them. One part per architecture, imported as `dynamics`.
//
// At rest q̈ᵢ = Jᵢ·a with Jᵢ = ρᵢ/(ρᵢ·wᵢ), and a leg's axial force μᵢ = rᵢ·rhs, rᵢ the rows of
// [ρ̂₁ ρ̂₂ ρ̂₃]⁻¹ and rhs = (M + m)a + (m/6)Σⱼ wⱼ(Jⱼ·a) − (M + 3m/2)g ẑ (M the platform, m one
// rod pair). Then Fᵢ = (mc + m/3)q̈ᵢ + (m/6)a·wᵢ − (mc + m/2)g wᵢ_z + μᵢ ρ̂ᵢ·wᵢ and
// Tᵢ = (m/6)(q̈ᵢ ρ̂ᵢ·wᵢ + 2a·ρ̂ᵢ) − (m/2)g ρ̂ᵢ_z − μᵢ.
#import kinematics
#import dynamics_record

// The masses as the rod model assigns them, and the map's acceleration bound (DynamicsParams
// in crates/gpu/src/params.rs; layout-tested).
struct DynamicsParams {
    // Platform and payload (with the rods' halves in the lumped model), kg.
    platform: f32,
    // One leg's rod pair as a body with inertia (0 in the lumped model), kg.
    pair: f32,
    // One carriage (with its rods' halves in the lumped model), kg.
    actuated: f32,
    // g, mm/s².
    gravity: f32,
    // A: the largest acceleration magnitude of the worst cases, mm/s².
    accel: f32,
    // The effort limit, N; negative without one.
    effort_max: f32,
    _pad0: f32,
    _pad1: f32,
}

// Newtons per kg·mm/s².
const N_PER_KG_MM_S2: f32 = 0.001;

fn dynamics_at_rest(robot: Robot, d: DynamicsParams, p: vec3<f32>, q: vec3<f32>) -> DynamicsSample {
    var hat: array<vec3<f32>, 3>;
    var jac: array<vec3<f32>, 3>;
    var t1 = 1.0;
    for (var leg = 0u; leg < 3u; leg++) {
        let rod = p - sphere_centre(robot, leg, q[leg]);
        hat[leg] = normalize(rod);
        jac[leg] = rod / dot(rod, robot.rail[leg].xyz);
        t1 = min(t1, dot(hat[leg], robot.rail[leg].xyz));
    }
    let det = dot(hat[0], cross(hat[1], hat[2]));
    let inf = bitcast<f32>(0x7f800000u);
    // At a singularity (the f64 reference's thresholds, SINGULAR_T1 and SINGULAR_T2) the
    // forces are infinite and no acceleration is allowed.
    if (!(abs(det) > 1e-12) || !(t1 > 1e-12)) {
        var at_singularity = DynamicsSample(inf, inf, inf, inf, 0.0);
        at_singularity.accel_max = select(bitcast<f32>(0x7fc00000u), 0.0, d.effort_max >= 0.0);
        return at_singularity;
    }
    let m = d.pair;
    let g = d.gravity;
    // rhs at a = 0 is vertical.
    let rhs_z = -(d.platform + 1.5 * m) * g;
    var out: DynamicsSample;
    var tension = -1e38;
    var compression = -1e38;
    var accel_max = inf;
    for (var leg = 0u; leg < 3u; leg++) {
        let w = robot.rail[leg].xyz;
        let along = dot(hat[leg], w);
        let inv = cross(hat[(leg + 1u) % 3u], hat[(leg + 2u) % 3u]) / det;
        // μᵢ's gradient in a.
        var grad = (d.platform + m) * inv;
        for (var k = 0u; k < 3u; k++) {
            grad += (m / 6.0) * dot(inv, robot.rail[k].xyz) * jac[k];
        }
        let mu0 = inv.z * rhs_z;
        let hold = N_PER_KG_MM_S2 * abs(mu0 * along - (d.actuated + 0.5 * m) * g * w.z);
        let k_effort = N_PER_KG_MM_S2 * length((d.actuated + m / 3.0) * jac[leg] + (m / 6.0) * w + along * grad);
        let g_leg = N_PER_KG_MM_S2 * (-0.5 * m * g * hat[leg].z - mu0);
        let k_leg = N_PER_KG_MM_S2 * length((m / 6.0) * (along * jac[leg] + 2.0 * hat[leg]) - grad);
        out.effort_hold = max(out.effort_hold, hold);
        out.effort_worst = max(out.effort_worst, hold + d.accel * k_effort);
        tension = max(tension, g_leg + d.accel * k_leg);
        compression = max(compression, -g_leg + d.accel * k_leg);
        // A leg whose force no acceleration changes (no mass moves) limits nothing.
        accel_max = min(accel_max, select((d.effort_max - hold) / k_effort, inf, k_effort <= 0.0));
    }
    out.leg_tension_worst = max(tension, 0.0);
    out.leg_compression_worst = max(compression, 0.0);
    // NaN without a limit: 0/0 is not portable WGSL, so the bits.
    out.accel_max = select(bitcast<f32>(0x7fc00000u), max(accel_max, 0.0), d.effort_max >= 0.0);
    return out;
}
