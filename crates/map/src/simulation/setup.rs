//! From a robot, a command and a [`ControlSpec`] to the [`SimSetup`] of one run: the plant's
//! and the controller model's masses, the gains, the effort limit and the step count.

use deltaspace_model::{
    evaluate, ik, Friction, Masses, Model, RobotMasses, RotaryMasses, MAX_MASS_KG,
};

use super::command::Command;
use super::control::SetBy;
use super::control::{gain_units, ControlSpec, GainUnits, MAX_SAMPLES, MAX_STEPS};
use super::run::{default_gains, joint_masses, SimSetup};
use super::stiffness::{Stiffness, MAX_RATE_STEP};
use crate::trajectory::TrajectoryError;

/// A [`SimSetup`] and where its values came from, for the report.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resolved {
    pub setup: SimSetup,
    /// "given" (kp and kd set), "bandwidth" (both from bandwidth_hz and damping_ratio) or
    /// "mixed" (one of each: `kp_source` and `kd_source` say which).
    pub gains_source: &'static str,
    /// Each gain's: "given" or "bandwidth".
    pub kp_source: &'static str,
    pub kd_source: &'static str,
    /// "[actuators] force_max_n" (a rotary delta's "[actuators] torque_max_nm"),
    /// "--effort-max", "control.effort_max_n", "vary.effort_max_n" (or "effort_max_n", set by
    /// a caller), or "none".
    pub effort_max_source: &'static str,
}

/// Where the values of a run came from, for its errors: the waypoint file (or batch spec
/// and run) and the name that sets the payload error.
#[derive(Debug, Clone, Copy)]
pub struct Origin<'a> {
    pub file: &'a str,
    pub payload_error: &'a str,
    /// The robot as the user named it (a preset, or its file): where `[masses]` is.
    pub robot: &'a str,
}

/// The robot's actuators as the loop reads them: the plant's friction per actuator and the
/// robot file's effort limit (`[actuators] force_max_n`, N, or `torque_max_nm`, N·m).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlantActuators {
    pub friction: Friction,
    pub effort_max: Option<f64>,
}

impl PlantActuators {
    /// A robot file's: [`deltaspace_model::Geometry::friction`] and `effort_max`.
    pub fn of(geometry: &deltaspace_model::Geometry) -> Self {
        PlantActuators {
            friction: geometry.friction(),
            effort_max: geometry.effort_max(),
        }
    }
}

impl From<deltaspace_model::Actuators> for PlantActuators {
    fn from(actuators: deltaspace_model::Actuators) -> Self {
        PlantActuators {
            friction: Friction {
                viscous: actuators.viscous_n_s_per_mm,
                coulomb: actuators.coulomb_n,
            },
            effort_max: actuators.force_max_n,
        }
    }
}

/// The controller model's masses: `robot`'s bodies times `model_mass_scale` and each body's
/// own factor (`model_slider_scale` on the actuated body: a linear delta's carriage, a
/// rotary delta's arm, its mass and its inertias about the shoulder, rotor included), the
/// payload the trajectory's.
pub fn model_masses(robot: &RobotMasses, spec: &ControlSpec) -> RobotMasses {
    let scale = spec.model_mass_scale;
    let (actuated, rod, platform) = (
        scale * spec.model_slider_scale,
        scale * spec.model_rod_scale,
        scale * spec.model_platform_scale,
    );
    match *robot {
        RobotMasses::Linear(m) => RobotMasses::Linear(Masses {
            slider_kg: m.slider_kg * actuated,
            rod_kg: m.rod_kg * rod,
            platform_kg: m.platform_kg * platform,
            payload_kg: m.payload_kg,
        }),
        RobotMasses::Rotary(m) => RobotMasses::Rotary(RotaryMasses {
            arm_kg: m.arm_kg * actuated,
            arm_inertia_kgm2: m.arm_inertia_kgm2 * actuated,
            rotor_inertia_kgm2: m.rotor_inertia_kgm2 * actuated,
            rod_kg: m.rod_kg * rod,
            platform_kg: m.platform_kg * platform,
            ..m
        }),
    }
}

/// The run of `command` for a robot with `robot_masses` (its payload already the
/// trajectory's) and `actuators`. Refused: a start outside the workspace, a plant without
/// mass, default gains for a model without mass, and gains too stiff for the step or the
/// control period.
pub fn resolve(
    model: &Model,
    command: &dyn Command,
    robot_masses: impl Into<RobotMasses>,
    actuators: impl Into<PlantActuators>,
    spec: &ControlSpec,
    origin: Origin,
) -> Result<Resolved, TrajectoryError> {
    let robot_masses: RobotMasses = robot_masses.into();
    let actuators: PlantActuators = actuators.into();
    let units = gain_units(model.architecture());
    let conflict = |field: &str, message: String| TrajectoryError::Conflict {
        origin: origin.file.to_string(),
        field: field.to_string(),
        message,
    };
    let plant_payload = robot_masses.payload_kg() + spec.payload_error_kg;
    if !(plant_payload.is_finite() && (0.0..=MAX_MASS_KG).contains(&plant_payload)) {
        return Err(TrajectoryError::BadOption {
            option: origin.payload_error.into(),
            value: spec.payload_error_kg,
            accepted: format!(
                "a payload error that leaves the plant's payload ({} kg + error) in [0, {MAX_MASS_KG:e}] kg",
                robot_masses.payload_kg()
            ),
        });
    }
    let plant = robot_masses.with_payload(plant_payload);
    let model_masses = model_masses(&robot_masses, spec);
    let total = command.duration() + spec.settle_s;
    // The start (a job checks the whole plan once, with `check_plan`).
    check_plan(model, command, 0.0, 1.0).map_err(|message| conflict("points[0]", message))?;
    let start = command
        .at(0.0)
        .map_err(|message| conflict("points[0]", message))?;
    let plant_mass = joint_masses(model, &plant, start.p)
        .map_err(|message| conflict("points[0]", message))?
        .into_iter()
        .fold(f64::INFINITY, f64::min);
    if !(plant_mass.is_finite() && plant_mass > 0.0) {
        return Err(massless(origin.robot, &plant, plant_mass, units));
    }
    let kp_source = if spec.kp.is_some() {
        "given"
    } else {
        "bandwidth"
    };
    let kd_source = if spec.kd.is_some() {
        "given"
    } else {
        "bandwidth"
    };
    let (kp, kd) = match (spec.kp, spec.kd) {
        (Some(kp), Some(kd)) => (kp, kd),
        (kp, kd) => {
            let (kp_default, kd_default) = default_gains(
                model,
                &model_masses,
                start.p,
                spec.bandwidth_hz,
                spec.damping_ratio,
            )
            .map_err(|message| conflict("control.kp", message))?;
            (kp.unwrap_or(kp_default), kd.unwrap_or(kd_default))
        }
    };
    let gains_source = match (kp_source, kd_source) {
        ("given", "given") => "given",
        ("bandwidth", "bandwidth") => "bandwidth",
        _ => "mixed",
    };
    let stiffness = Stiffness {
        kp,
        kd,
        kp_given: spec.kp.is_some(),
        kd_given: spec.kd.is_some(),
        plant_mass,
    };
    // The control period is a whole number of steps, at least one: a loop stable over the
    // period is stable over the step.
    let period = spec.control_period_s.unwrap_or(spec.dt_s).max(spec.dt_s);
    if stiffness.rate() * period > MAX_RATE_STEP {
        return Err(stiffness.refusal(spec, origin.file, units));
    }
    let robot_limit = match model {
        Model::Linear(_) => "[actuators] force_max_n",
        Model::Rotary(_) => "[actuators] torque_max_nm",
    };
    let given_limit = match spec.set_by("effort_max_n") {
        Some(SetBy::Flag) => "--effort-max",
        Some(SetBy::Table) => "control.effort_max_n",
        Some(SetBy::Vary) => "vary.effort_max_n",
        None => "effort_max_n",
    };
    let (effort_max, effort_max_source) = match (spec.effort_max_n, actuators.effort_max) {
        (Some(limit), _) => (Some(limit), given_limit),
        (None, Some(limit)) => (Some(limit), robot_limit),
        (None, None) => (None, "none"),
    };
    let steps = (total / spec.dt_s - 1e-9).ceil().max(1.0);
    if steps > MAX_STEPS as f64 {
        return Err(spec.refuse(
            origin.file,
            "dt_s",
            spec.dt_s,
            &format!(
                "a step that integrates the {total:.3} s run in at most {MAX_STEPS} steps \
                 (>= {:.3e} s)",
                total / MAX_STEPS as f64
            ),
        ));
    }
    let samples = steps / (spec.steps_per_control() as f64 * spec.controls_per_sample() as f64);
    if samples + 2.0 > MAX_SAMPLES as f64 {
        return Err(spec.refuse(
            origin.file,
            "sample_dt_s",
            spec.sample_dt_s,
            &format!(
                "a sample step that records the {total:.3} s run in at most {MAX_SAMPLES} \
                 samples (>= {:.3e} s)",
                total / (MAX_SAMPLES as f64 - 2.0)
            ),
        ));
    }
    Ok(Resolved {
        setup: SimSetup {
            plant,
            plant_friction: actuators.friction,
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
        kp_source,
        kd_source,
        effort_max_source,
    })
}

/// The refusal of a plant with no joint-space mass at the start (`min_joint_mass`, the
/// lightest joint's). Its masses are the robot file's `[masses]`, which the origin names as
/// `robot NAME` (the command line names the file).
fn massless(
    robot: &str,
    plant: &RobotMasses,
    min_joint_mass: f64,
    units: GainUnits,
) -> TrajectoryError {
    let (bodies, fields) = match *plant {
        RobotMasses::Linear(m) => (
            format!(
                "slider_kg = {}, rod_kg = {}, platform_kg = {}",
                m.slider_kg, m.rod_kg, m.platform_kg
            ),
            "slider_kg, rod_kg or platform_kg",
        ),
        RobotMasses::Rotary(m) => (
            format!(
                "arm_kg = {}, arm_inertia_kgm2 = {}, rotor_inertia_kgm2 = {}, rod_kg = {}, \
                 platform_kg = {}",
                m.arm_kg, m.arm_inertia_kgm2, m.rotor_inertia_kgm2, m.rod_kg, m.platform_kg
            ),
            "arm_kg, arm_inertia_kgm2, rotor_inertia_kgm2, rod_kg or platform_kg",
        ),
    };
    TrajectoryError::Conflict {
        // The robot file (a preset's masses are never all 0, but a preset is named as such).
        origin: match deltaspace_model::Geometry::preset(robot) {
            Some(_) => format!("robot {robot}"),
            None => robot.to_string(),
        },
        field: "[masses]".into(),
        message: format!(
            "{bodies} with a {} kg payload give the plant a joint-space mass of {} {} at the \
             start, which no effort can move: accepted [masses] with {fields} > 0 (or a \
             payload > 0)",
            plant.payload_kg(),
            min_joint_mass,
            units.mass
        ),
    }
}

/// The commanded motion inside the workspace at every `every` seconds over `total` (and at
/// its end): else where it leaves it.
pub fn check_plan(
    model: &Model,
    command: &dyn Command,
    total: f64,
    every: f64,
) -> Result<(), String> {
    let count = (total / every).ceil() as u64;
    for k in 0..=count {
        let t = (k as f64 * every).min(total);
        let commanded = command.at(t)?;
        if !evaluate(model, commanded.p).reachable {
            let why = ik(model, commanded.p)
                .err()
                .map_or_else(|| "the assembly mode".to_string(), |err| err.to_string());
            let p = commanded.p;
            return Err(format!(
                "the plan leaves the workspace at t = {t:.4} s (segment {}), p = ({:.3}, \
                 {:.3}, {:.3}) mm: {why}; `deltaspace traj` shows where",
                commanded.segment + 1,
                p.x,
                p.y,
                p.z
            ));
        }
    }
    Ok(())
}
