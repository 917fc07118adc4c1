//! Sampling a plan at a fixed step, in both spaces.
//!
//! Linear moves are commanded in task space; joint values come from IK, joint rates through
//! the Jacobian, q̇ᵢ = ρᵢ·ṗ/(ρᵢ·tᵢ), and joint accelerations from the constraint |ρᵢ| = L
//! differentiated twice, q̈ᵢ = (ρᵢ·p̈ + |ρ̇ᵢ|² − q̇ᵢ²ρᵢ·cᵢ″)/(ρᵢ·tᵢ) with ρ̇ᵢ = ṗ − q̇ᵢtᵢ. Here
//! ρᵢ = p − cᵢ(qᵢ), cᵢ the leg's sphere centre, tᵢ = cᵢ′ its joint tangent (the rail wᵢ, or
//! the arm's L_a·n̂ᵢ per degree) and cᵢ″ its curvature (0 on a rail, −L_a·âᵢ per degree² on
//! an arm); joint values are in interface units (mm, or degrees). Joint moves are commanded
//! in joint space; the TCP comes from FK and its velocity and acceleration from the same two
//! equations solved for ṗ and p̈ (the rows ρᵢ make a 3×3 system, singular at a type-2
//! singularity).

use glam::{DMat3, DVec3};

use super::plan::Plan;
use super::spec::Mode;
use super::TrajectoryError;
use deltaspace_model::singular_values3;
use deltaspace_model::{
    ball_joint_angle_deg, evaluate, fk, ik, jacobian, sphere_intersection, Joints, Model,
};
use deltaspace_model::{FkError, IkFailure, RotaryFkError, RotaryIkFailure};

/// More samples than this is a mistyped `--dt`, not a trajectory (each sample is ~300 bytes).
pub const MAX_SAMPLES: usize = 2_000_000;

/// Why a commanded sample is outside the workspace.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum OutReason {
    /// The rod cannot reach the rail (value: discriminant, mm²).
    NoSolution,
    /// Carriage below stroke_min (value: q, mm).
    BelowStroke,
    /// Carriage above stroke_max (value: q, mm).
    AboveStroke,
    /// Ball joint past its cone (value: angle, degrees).
    BallJoint,
    /// IK's carriages place the platform in the other assembly mode (value: 0).
    AssemblyMode,
    /// The rod spheres of the commanded carriages do not meet (value: height², mm²).
    NoForwardKinematics,
    /// A rod has swung past perpendicular to its rail: the carriages left IK's branch through
    /// a type-1 singularity (value: ρ̂·w, ≤ 0).
    RodPastPerpendicular,
    /// The three rods are coplanar: task velocity is undefined (value: |det[ρ̂₁ ρ̂₂ ρ̂₃]|).
    Type2Singular,
}

impl OutReason {
    pub fn name(self) -> &'static str {
        match self {
            OutReason::NoSolution => "no_ik_solution",
            OutReason::BelowStroke => "below_stroke_min",
            OutReason::AboveStroke => "above_stroke_max",
            OutReason::BallJoint => "ball_joint_cone",
            OutReason::AssemblyMode => "assembly_mode",
            OutReason::NoForwardKinematics => "no_fk_solution",
            OutReason::RodPastPerpendicular => "rod_past_perpendicular",
            OutReason::Type2Singular => "type2_singular",
        }
    }
}

/// Whether a sample is inside the workspace.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Reach {
    Reachable {
        lci: f64,
    },
    Unreachable {
        /// 1-based leg, where one leg is at fault.
        leg: Option<usize>,
        reason: OutReason,
        value: f64,
    },
}

/// One commanded instant in both spaces. `None` where a quantity does not exist there
/// (no IK root, no FK point); never NaN.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajSample {
    pub t: f64,
    /// Index of the latest segment that has started.
    pub segment: usize,
    pub chain: usize,
    pub mode: Mode,
    /// TCP position (mm), velocity (mm/s), acceleration (mm/s²).
    pub p: Option<DVec3>,
    pub v: Option<DVec3>,
    pub a: Option<DVec3>,
    /// Carriage travel (mm), speed (mm/s), acceleration (mm/s²).
    pub q: Option<Joints>,
    pub qd: Option<[f64; 3]>,
    pub qdd: Option<[f64; 3]>,
    /// Velocity, acceleration and jerk on the planned axes (x, y, z or q1, q2, q3).
    pub axis_v: [f64; 3],
    pub axis_a: [f64; 3],
    pub axis_j: [f64; 3],
    pub reach: Reach,
}

/// The coarsest sample step, s: 10 ms, a tenth of the shortest moves' ramps.
pub const MAX_DT_S: f64 = 0.01;

/// The sample times: 0, dt, 2·dt, … and the end itself.
pub fn sample_times(duration: f64, dt: f64) -> Result<Vec<f64>, TrajectoryError> {
    // A coarser step would step over the speed and acceleration peaks it is to check.
    if !(dt.is_finite() && dt > 0.0 && dt <= MAX_DT_S) {
        return Err(TrajectoryError::BadOption {
            option: "--dt".into(),
            value: dt,
            accepted: format!("a step in (0, {MAX_DT_S}] s"),
        });
    }
    // The shortest step that keeps to MAX_SAMPLES; past MAX_DT_S no --dt can, and the plan
    // (its limits and dwells) is what to change.
    let shortest = duration / (MAX_SAMPLES as f64 - 2.0);
    if shortest > MAX_DT_S {
        return Err(TrajectoryError::TooLong {
            duration,
            limit_s: MAX_DT_S * (MAX_SAMPLES as f64 - 2.0),
            samples: MAX_SAMPLES,
            dt: MAX_DT_S,
        });
    }
    let steps = (duration / dt + 1e-9).floor();
    if steps + 2.0 > MAX_SAMPLES as f64 {
        return Err(TrajectoryError::BadOption {
            option: "--dt".into(),
            value: dt,
            accepted: format!(
                "a step that samples the {duration:.3} s trajectory in at most {MAX_SAMPLES} \
                 samples: [{}, {MAX_DT_S}] s",
                rounded_up(shortest)
            ),
        });
    }
    let steps = steps as usize;
    let mut times: Vec<f64> = (0..=steps).map(|n| n as f64 * dt).collect();
    if duration - steps as f64 * dt > 1e-9 * dt {
        times.push(duration);
    }
    Ok(times)
}

/// `x` > 0 to four significant digits, rounded up (so that the printed bound is accepted).
fn rounded_up(x: f64) -> String {
    let scale = 10f64.powi(x.log10().floor() as i32 - 3);
    format!("{:.3e}", (x / scale).ceil() * scale)
}

/// The samples a segment's ramp holds at least: with fewer, the step would pass over the
/// ramp's speed and acceleration peaks (a 0.4 ms move sampled every ms is two samples at rest).
pub const RAMP_SAMPLES: f64 = 10.0;

/// The segment (1-based, as reports number them) with the shortest ramp, and that ramp, s.
fn shortest_ramp(plan: &Plan) -> Option<(usize, f64)> {
    plan.segments
        .iter()
        .enumerate()
        .filter(|(_, segment)| segment.profile.t_accel > 0.0)
        .map(|(index, segment)| (index + 1, segment.profile.t_accel))
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// `dt` against the plan's ramps: at most a [`RAMP_SAMPLES`]th of the shortest.
fn check_dt_against_ramps(plan: &Plan, dt: f64) -> Result<(), TrajectoryError> {
    let Some((segment, ramp_s)) = shortest_ramp(plan) else {
        return Ok(());
    };
    let dt_max = ramp_s / RAMP_SAMPLES;
    // `dt` is finite and positive here (sample_times checked it).
    if dt <= dt_max {
        return Ok(());
    }
    let shortest = plan.duration / (MAX_SAMPLES as f64 - 2.0);
    if shortest > dt_max {
        return Err(TrajectoryError::RampTooShort {
            ramp_samples: RAMP_SAMPLES,
            segment,
            ramp_s,
            dt_max,
            duration: plan.duration,
            samples: MAX_SAMPLES,
        });
    }
    Err(TrajectoryError::BadOption {
        option: "--dt".into(),
        value: dt,
        accepted: format!(
            "a step of at most a {RAMP_SAMPLES}th of the shortest ramp (segment {segment}'s, \
             {ramp_s:.3e} s): [{}, {}] s",
            rounded_up(shortest),
            rounded_down(dt_max)
        ),
    })
}

/// `x` > 0 to four significant digits, rounded down (so that the printed bound is accepted).
fn rounded_down(x: f64) -> String {
    let scale = 10f64.powi(x.log10().floor() as i32 - 3);
    format!("{:.3e}", (x / scale).floor() * scale)
}

/// Samples `plan` every `dt` seconds; `dt` must hold [`RAMP_SAMPLES`] samples in every ramp.
pub fn sample_plan(
    model: &Model,
    plan: &Plan,
    dt: f64,
) -> Result<Vec<TrajSample>, TrajectoryError> {
    let times = sample_times(plan.duration, dt)?;
    check_dt_against_ramps(plan, dt)?;
    Ok(times
        .into_iter()
        .map(|t| sample_at(model, plan, t))
        .collect())
}

/// The commanded sample at time `t`.
pub fn sample_at(model: &Model, plan: &Plan, t: f64) -> TrajSample {
    let state = plan.state_at(t);
    let mut sample = TrajSample {
        t,
        segment: state.segment,
        chain: state.chain,
        mode: state.mode,
        p: None,
        v: None,
        a: None,
        q: None,
        qd: None,
        qdd: None,
        axis_v: state.velocity,
        axis_a: state.acceleration,
        axis_j: state.jerk,
        reach: Reach::Reachable { lci: 0.0 },
    };
    match state.mode {
        Mode::Linear => fill_from_task(model, &mut sample, &state),
        Mode::Joint => fill_from_joints(model, &mut sample, &state),
    }
    sample
}

fn fill_from_task(model: &Model, sample: &mut TrajSample, state: &super::plan::PlanState) {
    let p = DVec3::from_array(state.position);
    let v = DVec3::from_array(state.velocity);
    let a = DVec3::from_array(state.acceleration);
    (sample.p, sample.v, sample.a) = (Some(p), Some(v), Some(a));
    let evaluated = evaluate(model, p);
    sample.reach = if evaluated.reachable {
        Reach::Reachable { lci: evaluated.lci }
    } else {
        unreachable_reason(model, p)
    };
    // Joint values exist wherever every leg has a root, inside the stroke or not, so that
    // the plots show what the drives would be asked for.
    let mut q = [0.0; 3];
    for (leg, slot) in q.iter_mut().enumerate() {
        match model.leg_joint(leg, p) {
            Some(root) => *slot = root,
            None => return,
        }
    }
    let rows = jacobian(model, p, q);
    let mut qd = [0.0; 3];
    let mut qdd = [0.0; 3];
    for leg in 0..3 {
        let rod = p - model.sphere_centre(leg, q[leg]);
        let tangent = model.joint_tangent(leg, q[leg]);
        let along_rail = rod.dot(tangent);
        if along_rail <= 0.0 {
            return;
        }
        // Row i of J is ρᵢ/(ρᵢ·tᵢ), so J·p̈ is the first term of q̈ᵢ.
        qd[leg] = rows[leg].dot(v);
        let rod_rate = v - qd[leg] * tangent;
        let curvature = qd[leg] * qd[leg] * rod.dot(model.joint_curvature(leg, q[leg]));
        qdd[leg] = rows[leg].dot(a) + (rod_rate.length_squared() - curvature) / along_rail;
    }
    if qd.iter().chain(qdd.iter()).all(|x| x.is_finite()) {
        (sample.q, sample.qd, sample.qdd) = (Some(q), Some(qd), Some(qdd));
    }
}

/// Why IK rejects `p` (the first failing leg), or the assembly mode when IK accepts it.
fn unreachable_reason(model: &Model, p: DVec3) -> Reach {
    match ik(model, p) {
        Err(err) => {
            let (reason, value) = match err.failure {
                IkFailure::NoRealSolution { discriminant } => (OutReason::NoSolution, discriminant),
                IkFailure::BelowStroke { q, .. } => (OutReason::BelowStroke, q),
                IkFailure::AboveStroke { q, .. } => (OutReason::AboveStroke, q),
                IkFailure::BallJointCone { angle_deg, .. } => (OutReason::BallJoint, angle_deg),
                IkFailure::PointOutOfRange { .. } => (OutReason::NoSolution, f64::NAN),
                IkFailure::Rotary(failure) => match failure {
                    RotaryIkFailure::NoRealSolution { discriminant } => {
                        (OutReason::NoSolution, discriminant)
                    }
                    RotaryIkFailure::BelowJointMin { q_deg, .. } => (OutReason::BelowStroke, q_deg),
                    RotaryIkFailure::AboveJointMax { q_deg, .. } => (OutReason::AboveStroke, q_deg),
                    RotaryIkFailure::BallJointCone { angle_deg, .. } => {
                        (OutReason::BallJoint, angle_deg)
                    }
                    RotaryIkFailure::AssemblyMode { slack_mm } => {
                        (OutReason::AssemblyMode, slack_mm)
                    }
                    RotaryIkFailure::PointOutOfRange { .. } => (OutReason::NoSolution, f64::NAN),
                },
            };
            Reach::Unreachable {
                leg: (err.leg > 0).then_some(err.leg),
                reason,
                value: if value.is_finite() { value } else { 0.0 },
            }
        }
        Ok(_) => Reach::Unreachable {
            leg: None,
            reason: OutReason::AssemblyMode,
            value: 0.0,
        },
    }
}

fn fill_from_joints(model: &Model, sample: &mut TrajSample, state: &super::plan::PlanState) {
    let q = state.position;
    let qd = state.velocity;
    let qdd = state.acceleration;
    (sample.q, sample.qd, sample.qdd) = (Some(q), Some(qd), Some(qdd));
    let out = |leg: Option<usize>, reason, value: f64| Reach::Unreachable {
        leg,
        reason,
        value: if value.is_finite() { value } else { 0.0 },
    };
    // The commanded joints are checked directly: re-solving IK from the FK point would flag
    // a joint sitting exactly on a limit as rounding puts it 1e-14 outside.
    for (leg, &value) in q.iter().enumerate() {
        match model.joint_limit_side(value) {
            Some(std::cmp::Ordering::Greater) => {
                sample.reach = out(Some(leg + 1), OutReason::AboveStroke, value);
                return;
            }
            Some(_) => {
                sample.reach = out(Some(leg + 1), OutReason::BelowStroke, value);
                return;
            }
            None => {}
        }
    }
    // A ball joint past its cone is a violation, but the motion is still defined: the TCP
    // rates below are computed anyway so that the plots show them.
    let mut cone = None;
    let rod = model.rod_length();
    let p = match fk(model, q) {
        Ok(p) => p,
        Err(err) => {
            let reach = match err {
                FkError::OtherBranch { leg, rod_dot_rail } => out(
                    Some(leg),
                    OutReason::RodPastPerpendicular,
                    rod_dot_rail / rod,
                ),
                FkError::Rotary(RotaryFkError::OtherBranch { leg, rod_dot_arm }) => {
                    let tangent = model.joint_tangent(leg - 1, q[leg - 1]).length();
                    let cosine = rod_dot_arm / (rod * tangent * 180.0 / std::f64::consts::PI);
                    out(Some(leg), OutReason::RodPastPerpendicular, cosine)
                }
                FkError::NoIntersection { height_squared }
                | FkError::Rotary(RotaryFkError::NoIntersection { height_squared }) => {
                    out(None, OutReason::NoForwardKinematics, height_squared)
                }
                FkError::Rotary(RotaryFkError::BallJointCone { leg, angle_deg, .. }) => {
                    out(Some(leg), OutReason::BallJoint, angle_deg)
                }
                // Not reached after the joint check above; kept as a plain FK failure.
                _ => out(None, OutReason::NoForwardKinematics, 0.0),
            };
            match (reach, sphere_intersection(model, q)) {
                (
                    reach @ Reach::Unreachable {
                        reason: OutReason::BallJoint,
                        ..
                    },
                    Ok(p),
                ) => {
                    cone = Some(reach);
                    p
                }
                (reach, _) => {
                    sample.reach = reach;
                    return;
                }
            }
        }
    };
    sample.p = Some(p);
    let rods: [DVec3; 3] = std::array::from_fn(|leg| p - model.sphere_centre(leg, q[leg]));
    let tangents: [DVec3; 3] = std::array::from_fn(|leg| model.joint_tangent(leg, q[leg]));
    let along_rail: [f64; 3] = std::array::from_fn(|leg| rods[leg].dot(tangents[leg]));
    for leg in 0..3 {
        // IK's branch (the smaller root) has ρ·w = √D ≥ 0 (fk rejects < 0); exactly 0 is the
        // type-1 singularity itself, where the joint rates below would divide by zero.
        if along_rail[leg] <= 0.0 {
            let cosine = along_rail[leg] / rods[leg].length();
            sample.reach = out(Some(leg + 1), OutReason::RodPastPerpendicular, cosine);
            return;
        }
        // The rotary delta's FK checks its two cones (above).
        if let Some(linear) = model.linear() {
            if let Some(limit) = linear.geometry.ball_joint_cone_deg {
                let angle = ball_joint_angle_deg(linear, leg, rods[leg]);
                if angle > limit && cone.is_none() {
                    cone = Some(out(Some(leg + 1), OutReason::BallJoint, angle));
                }
            }
        }
    }
    let unit = rods.map(DVec3::normalize);
    let coplanarity = unit[0].dot(unit[1].cross(unit[2])).abs();
    let system = DMat3::from_cols(rods[0], rods[1], rods[2]).transpose();
    if coplanarity < 1e-12 {
        sample.reach = out(None, OutReason::Type2Singular, coplanarity);
        return;
    }
    let inverse = system.inverse();
    let v = inverse * DVec3::from_array(std::array::from_fn(|leg| qd[leg] * along_rail[leg]));
    let rhs = DVec3::from_array(std::array::from_fn(|leg| {
        let rod_rate = v - qd[leg] * tangents[leg];
        let curvature = qd[leg] * qd[leg] * rods[leg].dot(model.joint_curvature(leg, q[leg]));
        qdd[leg] * along_rail[leg] - rod_rate.length_squared() + curvature
    }));
    let a = inverse * rhs;
    if v.is_finite() && a.is_finite() {
        (sample.v, sample.a) = (Some(v), Some(a));
    }
    let rows: [DVec3; 3] = std::array::from_fn(|leg| rods[leg] / along_rail[leg]);
    let [sigma_max, _, sigma_min] = singular_values3(rows);
    let lci = if sigma_max > 0.0 {
        sigma_min / sigma_max
    } else {
        0.0
    };
    sample.reach = cone.unwrap_or(Reach::Reachable { lci });
}

/// The largest gap between the Jacobian's joint rates and central differences of the sampled
/// joint values, over linear-move samples whose neighbours are one step away in the same
/// chain (mm/s). `None` when there are no such samples.
pub fn jacobian_fd_error(samples: &[TrajSample], dt: f64) -> Option<f64> {
    let mut worst: Option<f64> = None;
    for window in samples.windows(3) {
        let [before, here, after] = window else {
            continue;
        };
        let same_chain = before.chain == here.chain && after.chain == here.chain;
        let even = ((here.t - before.t) - dt).abs() < 1e-9 * dt
            && ((after.t - here.t) - dt).abs() < 1e-9 * dt;
        if here.mode != Mode::Linear || !same_chain || !even {
            continue;
        }
        let (Some(q0), Some(q2), Some(rate)) = (before.q, after.q, here.qd) else {
            continue;
        };
        for leg in 0..3 {
            let difference = (q2[leg] - q0[leg]) / (2.0 * dt);
            let gap = (difference - rate[leg]).abs();
            worst = Some(worst.map_or(gap, |w| w.max(gap)));
        }
    }
    worst
}
