//! From a robot, a command and a [`ControlSpec`] to the [`SimSetup`] of one run: the plant's
//! and the controller model's masses, the gains, the effort limit and the step count.

use deltaspace_model::{Actuators, Friction, Masses, Model, MAX_MASS_KG};

use super::command::Command;
use super::control::{ControlSpec, MAX_SAMPLES, MAX_STEPS};
use super::run::{default_gains, SimSetup};
use crate::trajectory::TrajectoryError;

/// A [`SimSetup`] and where its values came from, for the report.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resolved {
    pub setup: SimSetup,
    /// "given" (kp and kd set) or "bandwidth" (from bandwidth_hz and damping_ratio).
    pub gains_source: &'static str,
    /// "[actuators] force_max_n", "--effort-max" / "control.effort_max_n", or "none".
    pub effort_max_source: &'static str,
}

/// The run of `command` for a robot with `robot_masses` (its payload already the
/// trajectory's) and `actuators`.
pub fn resolve(
    model: &Model,
    command: &dyn Command,
    robot_masses: Masses,
    actuators: Actuators,
    spec: &ControlSpec,
) -> Result<Resolved, TrajectoryError> {
    let plant_payload = robot_masses.payload_kg + spec.payload_error_kg;
    if !(plant_payload.is_finite() && (0.0..=MAX_MASS_KG).contains(&plant_payload)) {
        return Err(TrajectoryError::BadOption {
            option: "--payload-error".into(),
            value: spec.payload_error_kg,
            accepted: format!(
                "a payload error that leaves the plant's payload ({} kg + error) in [0, {MAX_MASS_KG:e}] kg",
                robot_masses.payload_kg
            ),
        });
    }
    let plant = Masses {
        payload_kg: plant_payload,
        ..robot_masses
    };
    let scale = spec.model_mass_scale;
    let model_masses = Masses {
        slider_kg: robot_masses.slider_kg * scale * spec.model_slider_scale,
        rod_kg: robot_masses.rod_kg * scale * spec.model_rod_scale,
        platform_kg: robot_masses.platform_kg * scale * spec.model_platform_scale,
        payload_kg: robot_masses.payload_kg,
    };
    let start = command
        .at(0.0)
        .map_err(|message| TrajectoryError::BadOption {
            option: "waypoints".into(),
            value: 0.0,
            accepted: message,
        })?;
    let (kp, kd, gains_source) = match (spec.kp, spec.kd) {
        (Some(kp), Some(kd)) => (kp, kd, "given"),
        (kp, kd) => {
            let (kp_default, kd_default) = default_gains(
                model,
                &model_masses,
                start.p,
                spec.bandwidth_hz,
                spec.damping_ratio,
            )
            .map_err(|message| TrajectoryError::BadOption {
                option: "waypoints".into(),
                value: 0.0,
                accepted: format!("a start pose where the dynamics hold: {message}"),
            })?;
            (
                kp.unwrap_or(kp_default),
                kd.unwrap_or(kd_default),
                "bandwidth",
            )
        }
    };
    let (effort_max, effort_max_source) = match (spec.effort_max_n, actuators.force_max_n) {
        (Some(limit), _) => (Some(limit), "--effort-max"),
        (None, Some(limit)) => (Some(limit), "[actuators] force_max_n"),
        (None, None) => (None, "none"),
    };
    let total = command.duration() + spec.settle_s;
    let steps = (total / spec.dt_s - 1e-9).ceil().max(1.0);
    if steps > MAX_STEPS as f64 {
        return Err(TrajectoryError::BadOption {
            option: "--step".into(),
            value: spec.dt_s,
            accepted: format!(
                "a step that integrates the {total:.3} s run in at most {MAX_STEPS} steps \
                 (>= {:.3e} s)",
                total / MAX_STEPS as f64
            ),
        });
    }
    let samples = steps / (spec.steps_per_control() as f64 * spec.controls_per_sample() as f64);
    if samples + 2.0 > MAX_SAMPLES as f64 {
        return Err(TrajectoryError::BadOption {
            option: "--dt".into(),
            value: spec.sample_dt_s,
            accepted: format!(
                "a sample step that records the {total:.3} s run in at most {MAX_SAMPLES} \
                 samples (>= {:.3e} s)",
                total / (MAX_SAMPLES as f64 - 2.0)
            ),
        });
    }
    Ok(Resolved {
        setup: SimSetup {
            plant,
            plant_friction: Friction {
                viscous: actuators.viscous_n_s_per_mm,
                coulomb: actuators.coulomb_n,
            },
            model_masses,
            controller: spec.controller,
            kp,
            kd,
            dt: spec.dt_s,
            steps_per_control: spec.steps_per_control(),
            controls_per_sample: spec.controls_per_sample(),
            steps: steps as u64,
            encoder_mm: spec.encoder_mm,
            effort_max,
            t2_min: spec.t2_min,
        },
        gains_source,
        effort_max_source,
    })
}
