// The closed-loop simulation batch (`simulate --batch`) in f32, the twin of `simulate()` in
// crates/map/src/simulation/run.rs step for step: one invocation per lane, CHUNK_STEPS steps
// per dispatch, the lane's whole state in `states` between dispatches (the host dispatches
// until every step is done; a stopped or finished lane only breaks out).
//
// Each step at t = step·h: at a control tick (and the last step) the stop checks, the
// tracking error and (ticks only) the held feedback kp·e + kd·ė; then one RK4 step, stages
// at t, t + h/2 (twice) and t + h, the feed-forward of the command's entry at each stage
// time plus the held feedback, saturated, driving the plant's M(p)·a = E − h(p, v).
// Position, velocity, the sum of squares and the energy are (hi, lo) pairs summed with
// two_sum, so that their f32 rounding does not grow with the step count.
// CHUNK_STEPS, the STOP_* codes and the CONTROLLER_* codes come from crates/gpu/src/shaders.rs.
#import kinematics
#import dynamics_motion

// Invocations per workgroup.
override WORKGROUP: u32 = 64u;

// What every lane shares (SimParams in simulate_kernel.rs; layout-tested).
struct SimParams {
    lanes: u32,
    steps: u32,
    steps_per_control: u32,
    controller: u32,
    // h, s.
    dt: f32,
    // Encoder resolution, joint units: mm or deg (0: exact).
    encoder_mm: f32,
    t2_min: f32,
    // g, mm/s².
    gravity: f32,
    // The plant's friction: N per mm/s and N, or N·m per deg/s and N·m.
    viscous: f32,
    coulomb: f32,
    // Exactly 1, read at run time: two_sum multiplies by it so that no shader compiler can
    // simplify its error term to 0, as Mesa does without it (float arithmetic may be
    // reassociated; tests/simulate_gpu.rs then fails 400-fold, on GL and Vulkan alike).
    one: f32,
    _pad: f32,
}

// The command at t = j·h/2: p as hi + lo (p exact to ~1e-9 mm), v, a (w unused).
struct CommandPoint {
    p_hi: vec4<f32>,
    p_lo: vec4<f32>,
    v: vec4<f32>,
    a: vec4<f32>,
}

// One lane's variation (LaneSpec).
struct LaneParams {
    plant: Bodies,
    model: Bodies,
    // N/mm and N·s/mm, or N·m/deg and N·m·s/deg.
    kp: f32,
    kd: f32,
    // N or N·m; negative without a limit.
    effort_max: f32,
    _pad: f32,
}

// One lane's run so far (w components unused unless named).
struct LaneState {
    p_hi: vec4<f32>,
    p_lo: vec4<f32>,
    v_hi: vec4<f32>,
    v_lo: vec4<f32>,
    // The feedback held since the last tick, N or N·m.
    feedback: vec4<f32>,
    // The feed-forward at the next step's t (the last stage's), N or N·m.
    ff_next: vec4<f32>,
    // The encoder counts at the last tick; w: 1 once there was one.
    counts_prev: vec4<f32>,
    effort_max: vec4<f32>,
    // Steps saturated, per actuator.
    saturated: vec4<u32>,
    // The platform where the lane stopped, mm.
    stop_p: vec4<f32>,
    // The next step to run.
    step: u32,
    // STOP_RUNNING, STOP_DONE or why it stopped.
    status: u32,
    // The last step reached: simulated_s = simulated_steps·h.
    simulated_steps: u32,
    // Tracking samples (control ticks and the end).
    ticks: u32,
    tracking_max: f32,
    sum_squares_hi: f32,
    sum_squares_lo: f32,
    final_error: f32,
    energy_hi: f32,
    energy_lo: f32,
    _pad0: f32,
    _pad1: f32,
}

@group(0) @binding(0) var<uniform> params: SimParams;
@group(0) @binding(1) var<uniform> robot: Robot;
@group(0) @binding(2) var<storage, read> table: array<CommandPoint>;
@group(0) @binding(3) var<storage, read> lanes: array<LaneParams>;
@group(0) @binding(4) var<storage, read_write> states: array<LaneState>;

// (s, e) with s + e = a + b exactly (Knuth's two-sum).
fn two_sum(a: f32, b: f32) -> vec2<f32> {
    let s = (a + b) * params.one;
    let b_virtual = (s - a) * params.one;
    let a_virtual = s - b_virtual;
    return vec2<f32>(s, (a - a_virtual) + (b - b_virtual));
}

// hi + lo + x as a normalised (hi, lo) pair.
fn add_compensated(hi: f32, lo: f32, x: f32) -> vec2<f32> {
    let sum = two_sum(hi, x);
    return two_sum(sum.x, lo + sum.y);
}

// (hi, lo) + big + small per component, `big` the part to sum exactly.
struct Pair3 {
    hi: vec3<f32>,
    lo: vec3<f32>,
}

fn add3(hi: vec3<f32>, lo: vec3<f32>, big: vec3<f32>, small: vec3<f32>) -> Pair3 {
    var out: Pair3;
    for (var k = 0u; k < 3u; k++) {
        let sum = add_compensated(hi[k], lo[k] + small[k], big[k]);
        out.hi[k] = sum.x;
        out.lo[k] = sum.y;
    }
    return out;
}

// The controller's feed-forward at one command entry (run.rs `feedforward`).
fn feedforward(lane: LaneParams, c: CommandPoint) -> Forces {
    let p = c.p_hi.xyz + c.p_lo.xyz;
    if (params.controller == CONTROLLER_COMPUTED_EFFORT) {
        return inverse_dynamics(robot, lane.model, params.gravity, p, c.v.xyz, c.a.xyz);
    }
    if (params.controller == CONTROLLER_PD_GRAVITY) {
        return inverse_dynamics(robot, lane.model, params.gravity, p, vec3<f32>(0.0), vec3<f32>(0.0));
    }
    return Forces(vec3<f32>(0.0), true);
}

struct Saturated {
    effort: vec3<f32>,
    saturated: vec3<bool>,
}

fn saturate(effort: vec3<f32>, limit: f32) -> Saturated {
    if (limit < 0.0) {
        return Saturated(effort, vec3<bool>(false));
    }
    return Saturated(clamp(effort, vec3<f32>(-limit), vec3<f32>(limit)), abs(effort) > vec3<f32>(limit));
}

fn stop_lane(s: ptr<function, LaneState>, code: u32, p: vec3<f32>) {
    (*s).status = code;
    (*s).stop_p = vec4<f32>(p, 0.0);
}

// Every step: the state's stop checks in the reference's order. False where the lane
// stopped; else the evaluation, for a tick.
struct Checked {
    sample: Prepared,
    ok: bool,
}

fn check_state(s: ptr<function, LaneState>, p: vec3<f32>) -> Checked {
    let sample = prepare_roots(robot, p, leg_roots(robot, p), false);
    if (!position_in_range(p) || sample.sample.reasons != 0u) {
        stop_lane(s, STOP_LEFT_WORKSPACE, p);
        return Checked(sample, false);
    }
    if (sample.sample.t2 < params.t2_min) {
        stop_lane(s, STOP_NEAR_TYPE_TWO, p);
        return Checked(sample, false);
    }
    return Checked(sample, true);
}

// A control tick or the last step: the tracking error, and at a tick the feedback. False
// where the lane stopped.
fn tick(lane: LaneParams, s: ptr<function, LaneState>, now: CommandPoint, sample: Prepared, v: vec3<f32>, is_tick: bool) -> bool {
    let p = (*s).p_hi.xyz + (*s).p_lo.xyz;
    var q_dot: vec3<f32>;
    for (var leg = 0u; leg < 3u; leg++) {
        q_dot[leg] = dot(sample.rows[leg], v);
    }
    let command = ik_joints(robot, now.p_hi.xyz + now.p_lo.xyz, now.v.xyz);
    if (!command.ok) {
        stop_lane(s, STOP_DYNAMICS, p);
        return false;
    }
    // p − p_cmd from the pairs: the hi parts are close, so their difference is exact.
    let offset = ((*s).p_hi.xyz - now.p_hi.xyz) + ((*s).p_lo.xyz - now.p_lo.xyz);
    let error = length(offset);
    (*s).tracking_max = max((*s).tracking_max, error);
    let squares = add_compensated((*s).sum_squares_hi, (*s).sum_squares_lo, error * error);
    (*s).sum_squares_hi = squares.x;
    (*s).sum_squares_lo = squares.y;
    (*s).ticks += 1u;
    (*s).final_error = error;
    if (is_tick && params.controller != CONTROLLER_NONE) {
        // q_cmd − q from the offset, not as a difference of two IK solutions.
        var q_error = -joint_offsets(robot, command, now.p_hi.xyz, now.p_lo.xyz, offset);
        var q_dot_m = q_dot;
        if (params.encoder_mm > 0.0) {
            // round() half away from zero, as f64::round.
            let x = (command.q - q_error) / params.encoder_mm;
            let counts = sign(x) * floor(abs(x) + 0.5);
            q_error = command.q - counts * params.encoder_mm;
            let period = params.dt * f32(params.steps_per_control);
            q_dot_m = select(vec3<f32>(0.0), (counts - (*s).counts_prev.xyz) * params.encoder_mm / period, (*s).counts_prev.w > 0.0);
            (*s).counts_prev = vec4<f32>(counts, 1.0);
        }
        let feedback = lane.kp * q_error + lane.kd * (command.q_dot - q_dot_m);
        (*s).feedback = vec4<f32>(feedback, 0.0);
    }
    return true;
}

// One plant stage: its acceleration, the power Eᵢ·q̇ᵢ per actuator (W), and `ok` where the
// reference's plant has an equation of motion.
struct Stage {
    a: vec3<f32>,
    power: vec3<f32>,
    ok: bool,
    // The stop a failed stage makes, as the reference classifies its DynamicsError.
    stop: u32,
}

fn stage(lane: LaneParams, p: vec3<f32>, v: vec3<f32>, effort: vec3<f32>) -> Stage {
    let friction = vec2<f32>(params.viscous, params.coulomb);
    let m = equation_of_motion(robot, lane.plant, params.gravity, friction, p, v);
    var stop = STOP_DYNAMICS;
    if (m.failure == MOTION_UNREACHABLE) {
        stop = STOP_LEFT_WORKSPACE;
    } else if (m.failure == MOTION_TYPE_TWO) {
        stop = STOP_NEAR_TYPE_TWO;
    }
    return Stage(motion_acceleration(m, effort), effort * m.q_dot * WATTS_PER_EFFORT_RATE, m.ok, stop);
}

// One step of the reference loop's body.
fn advance(lane: LaneParams, s: ptr<function, LaneState>) {
    let step = (*s).step;
    let h = params.dt;
    let p = (*s).p_hi.xyz + (*s).p_lo.xyz;
    let v = (*s).v_hi.xyz + (*s).v_lo.xyz;
    let now = table[2u * step];
    var ff_now = (*s).ff_next.xyz;
    if (step == 0u) {
        let first = feedforward(lane, now);
        if (!first.ok) {
            stop_lane(s, STOP_DYNAMICS, p);
            return;
        }
        ff_now = first.effort;
    }
    let is_tick = step % params.steps_per_control == 0u;
    let is_end = step == params.steps;
    let checked = check_state(s, p);
    if (!checked.ok) {
        return;
    }
    if ((is_tick || is_end) && !tick(lane, s, now, checked.sample, v, is_tick)) {
        return;
    }
    (*s).simulated_steps = step;
    if (is_end) {
        (*s).status = STOP_DONE;
        return;
    }
    let mid = feedforward(lane, table[2u * step + 1u]);
    let end = feedforward(lane, table[2u * step + 2u]);
    if (!mid.ok || !end.ok) {
        stop_lane(s, STOP_DYNAMICS, p);
        return;
    }
    let feedback = (*s).feedback.xyz;
    let e1 = saturate(ff_now + feedback, lane.effort_max);
    let e2 = saturate(mid.effort + feedback, lane.effort_max).effort;
    let e4 = saturate(end.effort + feedback, lane.effort_max).effort;
    (*s).effort_max = vec4<f32>(max((*s).effort_max.xyz, abs(e1.effort)), 0.0);
    // Stage positions as p_hi + (p_lo + δ): the small parts are added first.
    let p_hi = (*s).p_hi.xyz;
    let p_lo = (*s).p_lo.xyz;
    let v_hi = (*s).v_hi.xyz;
    let v_lo = (*s).v_lo.xyz;
    let s1 = stage(lane, p, v, e1.effort);
    let v2 = v + 0.5 * h * s1.a;
    let s2 = stage(lane, p_hi + (p_lo + 0.5 * h * v), v2, e2);
    let v3 = v + 0.5 * h * s2.a;
    let s3 = stage(lane, p_hi + (p_lo + 0.5 * h * v2), v3, e2);
    let v4 = v + h * s3.a;
    let s4 = stage(lane, p_hi + (p_lo + h * v3), v4, e4);
    if (!(s1.ok && s2.ok && s3.ok && s4.ok)) {
        // The first stage that failed, as the reference meets them.
        var stop = s4.stop;
        if (!s3.ok) {
            stop = s3.stop;
        }
        if (!s2.ok) {
            stop = s2.stop;
        }
        if (!s1.ok) {
            stop = s1.stop;
        }
        stop_lane(s, stop, p);
        return;
    }
    // A step in saturation counts once it is integrated, so that the time saturated never
    // exceeds the time simulated (the reference's account_saturation).
    (*s).saturated += vec4<u32>(select(vec3<u32>(0u), vec3<u32>(1u), e1.saturated), 0u);
    // (h/6)(v + 2v₂ + 2v₃ + v₄) = h·v + (h²/6)(a₁ + a₂ + a₃), v = v_hi + v_lo.
    let dp_small = h * v_lo + (h * h / 6.0) * (s1.a + s2.a + s3.a);
    let position = add3(p_hi, p_lo, h * v_hi, dp_small);
    let velocity = add3(v_hi, v_lo, (h / 6.0) * (s1.a + 2.0 * s2.a + 2.0 * s3.a + s4.a), vec3<f32>(0.0));
    (*s).p_hi = vec4<f32>(position.hi, 0.0);
    (*s).p_lo = vec4<f32>(position.lo, 0.0);
    (*s).v_hi = vec4<f32>(velocity.hi, 0.0);
    (*s).v_lo = vec4<f32>(velocity.lo, 0.0);
    let work = (s1.power + 2.0 * s2.power + 2.0 * s3.power + s4.power) * (h / 6.0);
    let energy = add_compensated((*s).energy_hi, (*s).energy_lo, work.x + work.y + work.z);
    (*s).energy_hi = energy.x;
    (*s).energy_lo = energy.y;
    (*s).ff_next = vec4<f32>(end.effort, 0.0);
    (*s).step = step + 1u;
}

@compute @workgroup_size(WORKGROUP)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let index = id.x;
    if (index >= params.lanes) {
        return;
    }
    let lane = lanes[index];
    var s = states[index];
    for (var k = 0u; k < CHUNK_STEPS; k++) {
        if (s.status != STOP_RUNNING || s.step > params.steps) {
            break;
        }
        advance(lane, &s);
    }
    states[index] = s;
}
