//! The closed loop in f64 (DESIGN §9): the plant integrated with RK4 in task coordinates
//! (p, v), the joints from IK; the controller at its own period. Its f32 twin is
//! `shaders/simulate.wgsl` (many runs per dispatch, `simulate --batch`; either architecture).
//!
//! Each integration step of h: at a control tick the controller reads the joints (quantised
//! by the encoder, rates by backward difference where there is one) and holds its feedback
//! kp·e + kd·ė for the control period; the feed-forward (the model's inverse dynamics of
//! the command, or its holding effort at the commanded pose) is a function of time and is
//! evaluated at every RK4 stage. The effort, feed-forward plus feedback, saturates at the
//! limit. The plant's acceleration solves M(p)·a = E − h(p, v) with the plant's masses and
//! friction ([`deltaspace_model::equation_of_motion`]).

use glam::{DMat3, DVec3};

use deltaspace_model::{
    equation_of_motion, evaluate, ik, inverse_dynamics, jacobian, DynamicsError, Friction, Model,
    RobotMasses, RodModel, State,
};

use super::command::{Command, Commanded};
use super::control::{gain_units, Controller};
use crate::{NoProgress, Progress};

/// Everything one run needs, resolved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimSetup {
    /// The plant's masses, in the robot's architecture's form.
    pub plant: RobotMasses,
    pub plant_friction: Friction,
    /// The controller's model of the plant (no friction).
    pub model_masses: RobotMasses,
    pub controller: Controller,
    /// Per joint in interface units: N/mm and N·s/mm (linear), N·m/deg and N·m·s/deg
    /// (rotary).
    pub kp: f64,
    pub kd: f64,
    /// The integration step, s.
    pub dt: f64,
    pub steps_per_control: u32,
    pub controls_per_sample: u32,
    /// The number of integration steps.
    pub steps: u64,
    /// Encoder resolution in joint units, mm or deg (0: exact); the name is the linear
    /// delta's.
    pub encoder_mm: f64,
    pub effort_max: Option<f64>,
    pub t2_min: f64,
}

/// One recorded instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimSample {
    pub t: f64,
    pub segment: usize,
    pub p_cmd: DVec3,
    pub p: DVec3,
    pub v: DVec3,
    pub q_cmd: [f64; 3],
    pub q: [f64; 3],
    /// The effort applied at this instant, N (N·m on a rotary delta), after saturation.
    pub effort: [f64; 3],
    pub saturated: [bool; 3],
}

impl SimSample {
    /// |p − p_cmd|, mm.
    pub fn tracking_error(&self) -> f64 {
        (self.p - self.p_cmd).length()
    }
}

/// Why a run ended early.
#[derive(Debug, Clone, PartialEq)]
pub struct Stop {
    pub t: f64,
    pub p: DVec3,
    /// "left_workspace", "near_type2" or "dynamics".
    pub kind: &'static str,
    pub message: String,
}

/// One stretch of time in which an actuator was saturated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Saturation {
    /// 0-based actuator.
    pub actuator: usize,
    pub t_start: f64,
    pub t_end: f64,
    pub segment: usize,
}

/// Tracking error statistics over control ticks, mm.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ErrorStats {
    pub max: f64,
    pub sum_squares: f64,
    pub count: u64,
}

impl ErrorStats {
    pub fn add(&mut self, error: f64) {
        self.max = self.max.max(error);
        self.sum_squares += error * error;
        self.count += 1;
    }

    pub fn rms(&self) -> f64 {
        if self.count == 0 {
            0.0
        } else {
            (self.sum_squares / self.count as f64).sqrt()
        }
    }
}

/// What a run produced.
#[derive(Debug, Clone, PartialEq)]
pub struct SimRun {
    pub samples: Vec<SimSample>,
    pub tracking: ErrorStats,
    /// Per segment, then one for the settling phase.
    pub per_segment: Vec<ErrorStats>,
    /// |p − p_cmd| at the last instant, mm.
    pub final_error: f64,
    pub effort_max: [f64; 3],
    /// The largest |effort| the controller asked for, before saturation, N.
    pub effort_demand_max: [f64; 3],
    pub saturated_s: [f64; 3],
    pub saturations: Vec<Saturation>,
    /// ∫ Σ Eᵢ·q̇ᵢ dt, J, and its positive part per actuator summed.
    pub energy_j: f64,
    pub positive_work_j: f64,
    /// The simulated time, s (less than planned where it stopped).
    pub simulated_s: f64,
    pub stop: Option<Stop>,
}

/// The diagonal of the joint-space mass matrix Kₐ·J⁻¹ of `masses` at `p` (N per mm/s², or
/// N·m per deg/s² on a rotary delta): q̇ = J·v with J's rows jᵢ, so a = J⁻¹·q̈ and
/// E = Kₐ·J⁻¹·q̈ at rest.
pub fn joint_masses(model: &Model, masses: &RobotMasses, p: DVec3) -> Result<[f64; 3], String> {
    let eom = equation_of_motion(
        model,
        masses,
        Friction::default(),
        p,
        DVec3::ZERO,
        RodModel::Exact,
    )
    .map_err(|err| err.to_string())?;
    let [j0, j1, j2] = jacobian(model, p, eom.q);
    let j_inv = DMat3::from_cols(j0, j1, j2).transpose().inverse();
    let [k0, k1, k2] = eom.mass_rows;
    let joint_mass = DMat3::from_cols(k0, k1, k2).transpose() * j_inv;
    Ok(std::array::from_fn(|i| joint_mass.col(i)[i]))
}

/// Joint-space gains from a closed-loop frequency and damping: kp = m·ω², kd = 2ζ·m·ω, m
/// the largest diagonal term of the model's joint-space mass matrix at `p` (N/mm and
/// N·s/mm, or N·m/deg and N·m·s/deg: m in N·m·s²/deg, ω in rad/s of time, so the degrees
/// stay the joint's); an error where the model has no mass to tune for.
pub fn default_gains(
    model: &Model,
    masses: &RobotMasses,
    p: DVec3,
    bandwidth_hz: f64,
    damping_ratio: f64,
) -> Result<(f64, f64), String> {
    let m = joint_masses(model, masses, p)?
        .into_iter()
        .fold(f64::NEG_INFINITY, f64::max);
    if !(m.is_finite() && m > 0.0) {
        return Err(format!(
            "the controller's model has no joint-space mass to tune for (largest {m:e} {}): \
             give kp and kd",
            gain_units(model.architecture()).mass
        ));
    }
    let omega = 2.0 * std::f64::consts::PI * bandwidth_hz;
    Ok((m * omega * omega, 2.0 * damping_ratio * m * omega))
}

/// The joints and their rates at (p, v).
fn joints(model: &Model, p: DVec3, v: DVec3) -> Result<([f64; 3], [f64; 3]), String> {
    let q = ik(model, p).map_err(|err| err.to_string())?;
    let rows = jacobian(model, p, q);
    Ok((q, rows.map(|row| row.dot(v))))
}

/// The controller's feed-forward at one commanded instant, N.
fn feedforward(model: &Model, setup: &SimSetup, command: &Commanded) -> Result<[f64; 3], String> {
    let state = match setup.controller {
        Controller::None => return Ok([0.0; 3]),
        Controller::PdGravity => State::at_rest(command.p),
        Controller::ComputedEffort => State {
            p: command.p,
            v: command.v,
            a: command.a,
        },
    };
    inverse_dynamics(
        model,
        &setup.model_masses,
        Friction::default(),
        &state,
        RodModel::Exact,
    )
    .map(|forces| forces.effort)
    .map_err(|err| format!("the controller's model at the commanded pose: {err}"))
}

fn saturate(effort: [f64; 3], limit: Option<f64>) -> ([f64; 3], [bool; 3]) {
    match limit {
        None => (effort, [false; 3]),
        Some(limit) => (
            effort.map(|e| e.clamp(-limit, limit)),
            effort.map(|e| e.abs() > limit),
        ),
    }
}

/// The plant's (v, a) and the power Σ Eᵢ·q̇ᵢ (W per actuator) at one stage.
fn plant(
    model: &Model,
    setup: &SimSetup,
    p: DVec3,
    v: DVec3,
    effort: [f64; 3],
) -> Result<(DVec3, [f64; 3]), DynamicsError> {
    let eom = equation_of_motion(
        model,
        &setup.plant,
        setup.plant_friction,
        p,
        v,
        RodModel::Exact,
    )?;
    // N·mm/s → W, or N·m·deg/s → W.
    let watts = match model {
        Model::Linear(_) => 1e-3,
        Model::Rotary(_) => std::f64::consts::PI / 180.0,
    };
    let power = std::array::from_fn(|i| effort[i] * eom.q_dot[i] * watts);
    Ok((eom.acceleration(effort), power))
}

/// Runs the closed loop from the command's start at rest, `setup.steps` steps of `setup.dt`.
pub fn simulate(model: &Model, command: &dyn Command, setup: &SimSetup) -> SimRun {
    simulate_reporting(model, command, setup, &NoProgress)
}

/// [`simulate`], reporting the steps done to `progress`.
pub fn simulate_reporting(
    model: &Model,
    command: &dyn Command,
    setup: &SimSetup,
    progress: &dyn Progress,
) -> SimRun {
    progress.start("simulating", "steps", setup.steps + 1);
    let run = integrate(model, command, setup, progress);
    progress.finish();
    run
}

fn integrate(
    model: &Model,
    command: &dyn Command,
    setup: &SimSetup,
    progress: &dyn Progress,
) -> SimRun {
    let h = setup.dt;
    let mut run = SimRun {
        samples: Vec::new(),
        tracking: ErrorStats::default(),
        per_segment: vec![ErrorStats::default(); command.segments() + 1],
        final_error: 0.0,
        effort_max: [0.0; 3],
        effort_demand_max: [0.0; 3],
        saturated_s: [0.0; 3],
        saturations: Vec::new(),
        energy_j: 0.0,
        positive_work_j: 0.0,
        simulated_s: 0.0,
        stop: None,
    };
    let start = match command.at(0.0) {
        Ok(start) => start,
        Err(message) => {
            run.stop = Some(Stop {
                t: 0.0,
                p: DVec3::NAN,
                kind: "dynamics",
                message,
            });
            return run;
        }
    };
    let (mut p, mut v) = (start.p, DVec3::ZERO);
    let mut feedback = [0.0; 3];
    let mut measured_prev: Option<[f64; 3]> = None;
    let mut open: [Option<Saturation>; 3] = [None; 3];
    let mut saturated_steps = [0u64; 3];
    let mut ff_cache: Option<(u64, Commanded, [f64; 3])> = None;
    let ticks = setup.steps_per_control as u64;
    let sample_every = ticks * setup.controls_per_sample as u64;
    for step in 0..=setup.steps {
        if step % 4096 == 0 {
            progress.set(step);
        }
        let t = step as f64 * h;
        // The state at t has been reached (integrated to), whatever stops the run below.
        run.simulated_s = t;
        let stop = |kind, message| Stop {
            t,
            p,
            kind,
            message,
        };
        // The command and feed-forward at t (the previous step's end).
        let (now, ff_now) = match ff_cache.take().filter(|(at, _, _)| *at == step) {
            Some((_, now, ff)) => (now, ff),
            None => match command
                .at(t)
                .and_then(|now| Ok((now, feedforward(model, setup, &now)?)))
            {
                Ok(pair) => pair,
                Err(message) => {
                    run.stop = Some(stop("dynamics", message));
                    break;
                }
            },
        };
        let is_tick = step % ticks == 0;
        let is_end = step == setup.steps;
        // The state's checks at every step, the controller's work at its ticks.
        let sample = evaluate(model, p);
        if !sample.reachable {
            let why = ik(model, p)
                .err()
                .map_or("outside the stroke".into(), |e| e.to_string());
            run.stop = Some(stop(
                "left_workspace",
                format!("the platform left the workspace: {why}"),
            ));
            break;
        }
        if sample.t2 < setup.t2_min {
            run.stop = Some(stop(
                "near_type2",
                format!(
                    "t2 = {:.4} fell below t2_min = {} (a type-2 singularity nears)",
                    sample.t2, setup.t2_min
                ),
            ));
            break;
        }
        if is_tick || is_end {
            let (q, q_dot) = match joints(model, p, v) {
                Ok(joints) => joints,
                Err(message) => {
                    run.stop = Some(stop("left_workspace", message));
                    break;
                }
            };
            let (q_cmd, q_dot_cmd) = match joints(model, now.p, now.v) {
                Ok(joints) => joints,
                Err(message) => {
                    run.stop = Some(stop("dynamics", format!("the command: {message}")));
                    break;
                }
            };
            let error = (p - now.p).length();
            run.tracking.add(error);
            run.per_segment[now.segment].add(error);
            run.final_error = error;
            if is_tick && setup.controller != Controller::None {
                let (q_m, q_dot_m) = if setup.encoder_mm > 0.0 {
                    let q_m = q.map(|q| (q / setup.encoder_mm).round() * setup.encoder_mm);
                    let period = h * ticks as f64;
                    let rate = match measured_prev {
                        Some(prev) => std::array::from_fn(|i| (q_m[i] - prev[i]) / period),
                        None => [0.0; 3],
                    };
                    measured_prev = Some(q_m);
                    (q_m, rate)
                } else {
                    (q, q_dot)
                };
                feedback = std::array::from_fn(|i| {
                    setup.kp * (q_cmd[i] - q_m[i]) + setup.kd * (q_dot_cmd[i] - q_dot_m[i])
                });
            }
            let (effort, saturated) = saturate(add(ff_now, feedback), setup.effort_max);
            if step % sample_every == 0 || is_end {
                run.samples.push(SimSample {
                    t,
                    segment: now.segment,
                    p_cmd: now.p,
                    p,
                    v,
                    q_cmd,
                    q,
                    effort,
                    saturated,
                });
            }
        }
        if is_end {
            break;
        }
        // One RK4 step; stages at t, t + h/2 (twice) and t + h.
        let mid = match command
            .at(t + 0.5 * h)
            .and_then(|c| Ok((c, feedforward(model, setup, &c)?)))
        {
            Ok(pair) => pair,
            Err(message) => {
                run.stop = Some(stop("dynamics", message));
                break;
            }
        };
        let end = match command
            .at(t + h)
            .and_then(|c| Ok((c, feedforward(model, setup, &c)?)))
        {
            Ok(pair) => pair,
            Err(message) => {
                run.stop = Some(stop("dynamics", message));
                break;
            }
        };
        let efforts =
            [ff_now, mid.1, mid.1, end.1].map(|ff| saturate(add(ff, feedback), setup.effort_max));
        let (effort0, saturated0) = efforts[0];
        let demand0 = add(ff_now, feedback);
        for i in 0..3 {
            run.effort_max[i] = run.effort_max[i].max(effort0[i].abs());
            run.effort_demand_max[i] = run.effort_demand_max[i].max(demand0[i].abs());
        }
        let stages = (|| -> Result<_, DynamicsError> {
            let (a1, w1) = plant(model, setup, p, v, efforts[0].0)?;
            let (p2, v2) = (p + 0.5 * h * v, v + 0.5 * h * a1);
            let (a2, w2) = plant(model, setup, p2, v2, efforts[1].0)?;
            let (p3, v3) = (p + 0.5 * h * v2, v + 0.5 * h * a2);
            let (a3, w3) = plant(model, setup, p3, v3, efforts[2].0)?;
            let (p4, v4) = (p + h * v3, v + h * a3);
            let (a4, w4) = plant(model, setup, p4, v4, efforts[3].0)?;
            let dp = (h / 6.0) * (v + 2.0 * v2 + 2.0 * v3 + v4);
            let dv = (h / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
            let power = |i: usize| (w1[i] + 2.0 * w2[i] + 2.0 * w3[i] + w4[i]) * (h / 6.0);
            Ok((dp, dv, [power(0), power(1), power(2)]))
        })();
        match stages {
            Ok((dp, dv, work)) => {
                p += dp;
                v += dv;
                // Time in saturation counts the steps integrated, so it never exceeds
                // simulated_s (it did by a step when the next state left the workspace).
                for i in 0..3 {
                    let steps = &mut saturated_steps[i];
                    account_saturation(
                        &mut run,
                        &mut open[i],
                        steps,
                        saturated0[i],
                        t,
                        i,
                        now.segment,
                    );
                }
                run.energy_j += work.iter().sum::<f64>();
                run.positive_work_j += work.iter().map(|w| w.max(0.0)).sum::<f64>();
            }
            Err(err) => {
                // Between ticks an RK4 stage may already be outside: the same stop as at a tick.
                let kind = match err {
                    DynamicsError::Unreachable(_) => "left_workspace",
                    DynamicsError::TypeTwo { .. } => "near_type2",
                    _ => "dynamics",
                };
                run.stop = Some(stop(kind, format!("the plant: {err}")));
                break;
            }
        }
        ff_cache = Some((step + 1, end.0, end.1));
    }
    run.saturated_s = saturated_steps.map(|count| count as f64 * h);
    let t_end = run.simulated_s;
    for slot in open.iter_mut() {
        if let Some(mut interval) = slot.take() {
            interval.t_end = t_end;
            run.saturations.push(interval);
        }
    }
    run.saturations
        .sort_by(|a, b| a.t_start.total_cmp(&b.t_start));
    run
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| a[i] + b[i])
}

/// Counts the step from `t` (integrated) for `actuator` in `steps`, opening or closing its
/// saturation interval. The time is the count × h at the end, never a sum of h's, so that it
/// stays at most simulated_s (= the step × h) and equals the GPU's count × dt.
fn account_saturation(
    run: &mut SimRun,
    open: &mut Option<Saturation>,
    steps: &mut u64,
    saturated: bool,
    t: f64,
    actuator: usize,
    segment: usize,
) {
    if saturated {
        *steps += 1;
        open.get_or_insert(Saturation {
            actuator,
            t_start: t,
            t_end: t,
            segment,
        });
    } else if let Some(mut interval) = open.take() {
        interval.t_end = t;
        run.saturations.push(interval);
    }
}
