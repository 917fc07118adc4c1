//! `deltaspace simulate`: plan a waypoint file with `traj`'s planner, follow it in closed
//! loop with the robot's dynamics, and write samples.csv, report.json, tracking.png and
//! efforts.png.

use std::path::PathBuf;
use std::time::Instant;

use deltaspace_model::RobotMasses;

use super::forces::{mass_fields, masses_example};
use super::traj::file_safe;
use crate::output::parent_of;
use crate::simulation::report::{ReportInputs, SimReport};
use crate::simulation::{
    check_plan, plot_efforts, plot_tracking, resolve, samples_csv, simulate_reporting,
    ControlOverrides, ControlSpec, Origin, PlanCommand, PlantActuators, Resolved,
};
use crate::trajectory::{
    forces, joint_units, plan, Dynamics, DynamicsSetup, Overrides, Plan, TrajectoryError, Waypoints,
};
use crate::{
    resolve_model, write_atomic, write_bytes_atomic, Error, InsideFolder, LockMode, Progress,
};

/// What to simulate.
#[derive(Debug, Clone)]
pub struct SimulateRequest {
    pub robot: String,
    pub waypoints: PathBuf,
    /// Output folder; default deltaspace-out/<robot>/simulate.
    pub out: Option<PathBuf>,
    pub overrides: Overrides,
    /// `--payload`, kg: the trajectory's payload (the model's; the plant adds the error).
    pub payload_kg: Option<f64>,
    pub control: ControlOverrides,
}

/// What a run produced.
pub struct SimulateOutcome {
    pub report: SimReport,
    /// report.json's text.
    pub json: String,
}

/// Everything a simulation of a waypoint file starts from (shared with `simulate --batch`).
pub struct Prepared {
    /// The robot as the user named it: a preset, or the robot file's path.
    pub robot: String,
    pub geometry: deltaspace_model::Geometry,
    pub model: deltaspace_model::Model,
    pub waypoints: Waypoints,
    pub plan: Plan,
    /// The robot's masses with the trajectory's payload (a linear or a rotary delta's).
    pub masses: RobotMasses,
    pub spec: ControlSpec,
}

/// Reads the robot and the waypoint file, plans, and checks the `[control]` table with the
/// command line's replacements.
pub fn prepare(
    robot: &str,
    waypoints: &std::path::Path,
    overrides: Overrides,
    payload_kg: Option<f64>,
    control: &ControlOverrides,
) -> Result<Prepared, Error> {
    let (geometry, model) = resolve_model(robot)?;
    let waypoints = Waypoints::from_file(waypoints, overrides)?;
    let spec = ControlSpec::from_table_for(
        geometry.architecture(),
        waypoints.control.as_ref(),
        &waypoints.origin,
        control,
    )?;
    let masses = match forces::setup(&geometry, waypoints.payload_kg, payload_kg)? {
        Dynamics::Computed(DynamicsSetup { masses, .. }) => masses,
        Dynamics::NotComputed(_) => {
            return Err(Error::NoMasses {
                robot: geometry.name().to_string(),
                fields: mass_fields(geometry.architecture()),
                example: masses_example(geometry.architecture()),
            })
        }
    };
    let plan = plan(&model, &waypoints)?;
    Ok(Prepared {
        robot: robot.to_string(),
        geometry,
        model,
        waypoints,
        plan,
        masses,
        spec,
    })
}

pub fn run_simulate(
    request: &SimulateRequest,
    progress: &dyn Progress,
) -> Result<SimulateOutcome, Error> {
    let prepared = prepare(
        &request.robot,
        &request.waypoints,
        request.overrides,
        request.payload_kg,
        &request.control,
    )?;
    let (geometry, model, waypoints) = (&prepared.geometry, &prepared.model, &prepared.waypoints);
    let (plan, masses, spec) = (&prepared.plan, &prepared.masses, &prepared.spec);
    let command = PlanCommand { model, plan };
    let total = plan.duration + spec.settle_s;
    check_plan(model, &command, total, spec.sample_dt_s.max(1e-3)).map_err(|message| {
        TrajectoryError::Conflict {
            origin: waypoints.origin.clone(),
            field: "points".into(),
            message,
        }
    })?;
    let resolved: Resolved = resolve(
        model,
        &command,
        *masses,
        PlantActuators::of(geometry),
        spec,
        Origin {
            file: &waypoints.origin,
            payload_error: "--payload-error",
            robot: &prepared.robot,
        },
    )?;
    // The output folder first: a bad --out is refused before the work.
    let out = request.out.clone().unwrap_or_else(|| {
        PathBuf::from("deltaspace-out")
            .join(file_safe(geometry.name()))
            .join("simulate")
    });
    let folder = InsideFolder::open(&out, parent_of(&out), LockMode::Shared)?;
    let started = Instant::now();
    let run = simulate_reporting(model, &command, &resolved.setup, progress);
    let wall_s = started.elapsed().as_secs_f64();
    let mut report = SimReport::build(
        &ReportInputs {
            robot: geometry.name(),
            waypoints: &waypoints.origin,
            name: waypoints.name.clone(),
            planner: plan.planner.name(),
            planned_s: plan.duration,
            segments: plan.segments.len(),
            spec,
            resolved: &resolved,
            wall_s,
            architecture: geometry.architecture(),
        },
        &run,
    );
    let csv_path = out.join("samples.csv");
    write_atomic(&csv_path, |writer| {
        samples_csv::write(
            writer,
            &run.samples,
            plan.segments.len(),
            geometry.architecture(),
        )
    })?;
    let labels = plot_tracking::SimLabels {
        units: joint_units(geometry.architecture()),
        robot: geometry.name(),
        controller: resolved.setup.controller.name(),
        title_note: &title_note(
            waypoints.name.as_deref(),
            &resolved,
            joint_units(geometry.architecture()).effort,
        ),
    };
    let tracking_path = out.join("tracking.png");
    plot_tracking::draw(&tracking_path, &labels, &run)?;
    let efforts_path = out.join("efforts.png");
    plot_efforts::draw(&efforts_path, &labels, &run, resolved.setup.effort_max)?;
    let report_path = out.join("report.json");
    report.files = [&csv_path, &report_path, &tracking_path, &efforts_path]
        .iter()
        .map(|p| p.display().to_string())
        .collect();
    let json = serde_json::to_string_pretty(&report).expect("the report is plain data");
    write_bytes_atomic(&report_path, format!("{json}\n").as_bytes())?;
    folder.finish()?;
    Ok(SimulateOutcome { report, json })
}

/// The figures' title note: the waypoint file's name and what differs from a plain run (the
/// plant's payload where the model's differs, the effort limit, a wrong model mass, an
/// encoder, a slower controller).
fn title_note(name: Option<&str>, resolved: &Resolved, effort_unit: &str) -> String {
    let setup = &resolved.setup;
    let mut parts: Vec<String> = name.map(str::to_string).into_iter().collect();
    let (plant, model) = (setup.plant.payload_kg(), setup.model_masses.payload_kg());
    if plant != model {
        parts.push(format!("plant payload {plant} kg, model's {model} kg"));
    }
    if let Some(limit) = setup.effort_max {
        parts.push(format!("effort limit {limit} {effort_unit}"));
    }
    // The bodies alone: the payloads are told above.
    if setup.model_masses.with_payload(0.0) != setup.plant.with_payload(0.0) {
        parts.push("model masses off".into());
    }
    if setup.encoder_mm > 0.0 {
        let joint = if effort_unit == "N" { "mm" } else { "deg" };
        parts.push(format!("encoder {} {joint}", setup.encoder_mm));
    }
    if setup.steps_per_control > 1 {
        parts.push(format!(
            "control every {} s",
            setup.dt * setup.steps_per_control as f64
        ));
    }
    parts.join("; ")
}
