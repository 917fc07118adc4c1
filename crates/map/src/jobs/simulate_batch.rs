//! `deltaspace simulate --batch F.toml`: many closed-loop runs of one trajectory, one lane
//! each, on the GPU or the CPU (`BatchRunner`), into results.csv and batch.json; with
//! `compare_cpu` the f64 CPU runs too, for the rates side by side and the largest lane
//! differences.

use std::path::PathBuf;
use std::time::Instant;

use serde::Serialize;

use deltaspace_model::{Architecture, RobotMasses};

use super::simulate::{prepare, Prepared};
use super::traj::file_safe;
use crate::output::parent_of;
use crate::simulation::batch::{
    BatchProblem, BatchRunner, CommandTable, CpuBatch, LaneResult, LaneSpec,
};
use crate::simulation::batch_spec::{gain_notes, BatchFile, Variation};
use crate::simulation::{
    check_plan, resolve, ControlOverrides, ControlSpec, Origin, PlanCommand, PlantActuators,
};
use crate::trajectory::spec::{payload_in_range, payload_range};
use crate::trajectory::{Overrides, TrajectoryError};
use crate::{write_atomic, write_bytes_atomic, Error, InsideFolder, LockMode, Progress};

#[derive(Debug, Clone)]
pub struct SimulateBatchRequest {
    pub spec: PathBuf,
    /// `--robot`, where the spec names none.
    pub robot: String,
    pub out: Option<PathBuf>,
    pub overrides: Overrides,
    pub control: ControlOverrides,
    pub compare_cpu: bool,
}

/// The rate of one backend.
#[derive(Debug, Clone, Serialize)]
pub struct BatchRate {
    pub backend: &'static str,
    pub adapter: String,
    pub runs: usize,
    pub wall_s: f64,
    pub runs_per_s: f64,
    pub simulated_s_per_wall_s: f64,
}

/// The largest differences of the compared backend from the CPU's f64 lanes.
#[derive(Debug, Clone, Serialize, Default)]
pub struct LaneDifferences {
    pub tracking_max_mm: f64,
    pub tracking_rms_mm: f64,
    pub final_error_mm: f64,
    /// In the summary's effort unit: N, or N·m on a rotary delta (`units.effort`).
    pub effort_max_n: f64,
    pub saturated_s: f64,
    pub stops_differ: usize,
}

#[derive(Debug, Clone, Serialize)]
pub struct BatchSummary {
    pub robot: String,
    pub spec: String,
    pub waypoints: String,
    pub controller: &'static str,
    /// A rotary delta's units of results.csv (kp, kd, the efforts); absent on a linear one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub units: Option<crate::simulation::report::Units>,
    pub step_s: f64,
    pub steps: u64,
    pub simulated_s_per_run: f64,
    pub runs: usize,
    pub saturated_runs: usize,
    pub stopped_runs: usize,
    /// Building the backend's kernel, s (not in `rate`).
    pub prepare_s: f64,
    pub rate: BatchRate,
    pub cpu_rate: Option<BatchRate>,
    pub cpu_differences: Option<LaneDifferences>,
    pub files: Vec<String>,
}

pub struct BatchOutcome {
    pub summary: BatchSummary,
    /// Notes on gain settings that others make moot (`gain_notes`).
    pub notes: Vec<String>,
    pub json: String,
    /// Every run followed without saturation or a stop.
    pub clean: bool,
}

/// results.csv's columns (a linear delta's; [`columns`] renames the effort limit's for a
/// rotary one).
const COLUMNS: [&str; 24] = [
    "run",
    "payload_kg",
    "payload_error_kg",
    "model_slider_scale",
    "model_rod_scale",
    "model_platform_scale",
    "kp",
    "kd",
    "effort_max_n",
    "tracking_max_mm",
    "tracking_rms_mm",
    "final_error_mm",
    "effort_max_1",
    "effort_max_2",
    "effort_max_3",
    "saturated_s_1",
    "saturated_s_2",
    "saturated_s_3",
    "energy_j",
    "simulated_s",
    "stopped",
    "stop_x_mm",
    "stop_y_mm",
    "stop_z_mm",
];

/// results.csv's columns for `architecture`: on a rotary delta `effort_max_nm` for
/// `effort_max_n` (kp, kd and the efforts in N·m/deg, N·m·s/deg and N·m, as batch.json's
/// `units` says; `model_slider_scale` is the arm's).
fn columns(architecture: Architecture) -> Vec<&'static str> {
    COLUMNS
        .iter()
        .map(|&name| match (architecture, name) {
            (Architecture::RotaryDelta, "effort_max_n") => "effort_max_nm",
            _ => name,
        })
        .collect()
}

/// The model's masses over the plant's per body (actuated body, rod, platform), 1 where
/// the plant's is 0.
fn mass_ratios(model: &RobotMasses, plant: &RobotMasses) -> [f64; 3] {
    let ratio = |model: f64, plant: f64| if plant == 0.0 { 1.0 } else { model / plant };
    match (model, plant) {
        (RobotMasses::Linear(m), RobotMasses::Linear(p)) => [
            ratio(m.slider_kg, p.slider_kg),
            ratio(m.rod_kg, p.rod_kg),
            ratio(m.platform_kg, p.platform_kg),
        ],
        (RobotMasses::Rotary(m), RobotMasses::Rotary(p)) => [
            ratio(m.arm_kg, p.arm_kg),
            ratio(m.rod_kg, p.rod_kg),
            ratio(m.platform_kg, p.platform_kg),
        ],
        _ => [f64::NAN; 3],
    }
}

/// One lane: the variation applied to the base spec and payload; `origin` names the spec
/// and the run in errors.
fn lane(
    prepared: &Prepared,
    command: &PlanCommand,
    base: &ControlSpec,
    variation: &Variation,
    origin: &str,
) -> Result<(LaneSpec, crate::simulation::SimSetup), Error> {
    let mut spec = *base;
    let mut masses = prepared.masses;
    for &(key, value) in variation {
        match key {
            "payload_kg" => {
                if !payload_in_range(value) {
                    return Err(TrajectoryError::BadOption {
                        option: format!("{origin}: vary.payload_kg"),
                        value,
                        accepted: payload_range(),
                    }
                    .into());
                }
                masses = masses.with_payload(value);
            }
            // Every other key of VARY_KEYS is a `[control]` key.
            _ => spec.set(key, value),
        }
    }
    spec.check(&|field, value, accepted| TrajectoryError::BadOption {
        option: format!("{origin}: vary.{field}"),
        value,
        accepted: accepted.into(),
    })?;
    let actuators = PlantActuators::of(&prepared.geometry);
    let payload_error = format!("{origin}: vary.payload_error_kg");
    let names = Origin {
        file: origin,
        payload_error: &payload_error,
        robot: &prepared.robot,
    };
    let setup = resolve(&prepared.model, command, masses, actuators, &spec, names)?.setup;
    Ok((
        LaneSpec {
            plant: setup.plant,
            model_masses: setup.model_masses,
            kp: setup.kp,
            kd: setup.kd,
            effort_max: setup.effort_max,
        },
        setup,
    ))
}

/// The rate of `results`: runs, and the time each lane really simulated (less where it
/// stopped), per wall second.
fn rate(runner: &dyn BatchRunner, results: &[LaneResult], wall_s: f64) -> BatchRate {
    let simulated: f64 = results.iter().map(|r| r.simulated_s).sum();
    BatchRate {
        backend: runner.backend_name(),
        adapter: runner.adapter(),
        runs: results.len(),
        wall_s,
        runs_per_s: results.len() as f64 / wall_s.max(1e-9),
        simulated_s_per_wall_s: simulated / wall_s.max(1e-9),
    }
}

fn differences(a: &[LaneResult], b: &[LaneResult]) -> LaneDifferences {
    let mut d = LaneDifferences::default();
    for (x, y) in a.iter().zip(b) {
        d.tracking_max_mm = d
            .tracking_max_mm
            .max((x.tracking_max - y.tracking_max).abs());
        d.tracking_rms_mm = d
            .tracking_rms_mm
            .max((x.tracking_rms - y.tracking_rms).abs());
        d.final_error_mm = d.final_error_mm.max((x.final_error - y.final_error).abs());
        for i in 0..3 {
            d.effort_max_n = d
                .effort_max_n
                .max((x.effort_max[i] - y.effort_max[i]).abs());
            d.saturated_s = d
                .saturated_s
                .max((x.saturated_s[i] - y.saturated_s[i]).abs());
        }
        d.stops_differ += usize::from(x.stop != y.stop);
    }
    d
}

pub fn run_simulate_batch(
    request: &SimulateBatchRequest,
    runner: &dyn BatchRunner,
    progress: &dyn Progress,
) -> Result<BatchOutcome, Error> {
    let file = BatchFile::from_file(&request.spec)?;
    let robot = file.robot.clone().unwrap_or_else(|| request.robot.clone());
    let prepared = prepare(
        &robot,
        &file.waypoints,
        request.overrides,
        None,
        &ControlOverrides::default(),
    )?;
    // The spec's [control] keys replace the waypoint file's; the flags replace both.
    let mut control = prepared.waypoints.control.clone().unwrap_or_default();
    for (key, value) in file.control.iter().flatten() {
        control.insert(key.clone(), value.clone());
    }
    let architecture = prepared.geometry.architecture();
    let base =
        ControlSpec::from_table_for(architecture, Some(&control), &file.origin, &request.control)?;
    let notes = gain_notes(&file, &prepared.waypoints.origin, &base);
    let command = PlanCommand {
        model: &prepared.model,
        plan: &prepared.plan,
    };
    let variations = file.variations();
    let mut lanes = Vec::with_capacity(variations.len());
    let mut first = None;
    let total = prepared.plan.duration + base.settle_s;
    check_plan(&prepared.model, &command, total, base.sample_dt_s.max(1e-3)).map_err(
        |message| TrajectoryError::Conflict {
            origin: prepared.waypoints.origin.clone(),
            field: "points".into(),
            message,
        },
    )?;
    for (run, variation) in variations.iter().enumerate() {
        let origin = format!("{} (run {})", file.origin, run + 1);
        let (spec, setup) = lane(&prepared, &command, &base, variation, &origin)?;
        first.get_or_insert(setup);
        lanes.push(spec);
    }
    let first = first.expect("a product has at least one run");
    let table = CommandTable::new(&command, first.dt, first.steps).map_err(|message| {
        TrajectoryError::Conflict {
            origin: file.origin.clone(),
            field: "control.dt_s".into(),
            message,
        }
    })?;
    let problem = BatchProblem {
        table,
        controller: first.controller,
        plant_friction: first.plant_friction,
        dt: first.dt,
        steps_per_control: first.steps_per_control,
        steps: first.steps,
        encoder_mm: first.encoder_mm,
        t2_min: first.t2_min,
        lanes,
    };
    let simulated = first.steps as f64 * first.dt;
    // The output folder first: a bad --out is refused before the work.
    let out = request.out.clone().unwrap_or_else(|| {
        PathBuf::from("deltaspace-out")
            .join(file_safe(prepared.geometry.name()))
            .join("simulate-batch")
    });
    let folder = InsideFolder::open(&out, parent_of(&out), LockMode::Shared)?;
    let prepared_at = Instant::now();
    runner.prepare(&prepared.model)?;
    let prepare_s = prepared_at.elapsed().as_secs_f64();
    let started = Instant::now();
    let results = runner.run_reporting(&prepared.model, &problem, progress)?;
    let main_rate = rate(runner, &results, started.elapsed().as_secs_f64());
    let (cpu_rate, cpu_differences) = if request.compare_cpu && runner.backend_name() != "cpu" {
        let started = Instant::now();
        let cpu = CpuBatch.run_reporting(&prepared.model, &problem, progress)?;
        let cpu_rate = rate(&CpuBatch, &cpu, started.elapsed().as_secs_f64());
        (Some(cpu_rate), Some(differences(&results, &cpu)))
    } else {
        (None, None)
    };
    let csv_path = out.join("results.csv");
    write_atomic(&csv_path, |writer| {
        let mut csv = csv::Writer::from_writer(writer);
        csv.write_record(columns(architecture))?;
        for (run, (lane, result)) in problem.lanes.iter().zip(&results).enumerate() {
            let limit = lane.effort_max.map_or(String::new(), |l| l.to_string());
            // The model's masses over the plant's, per body (model_mass_scale folded in).
            let [actuated, rod, platform] = mass_ratios(&lane.model_masses, &lane.plant);
            let mut row = vec![
                (run + 1).to_string(),
                lane.model_masses.payload_kg().to_string(),
                (lane.plant.payload_kg() - lane.model_masses.payload_kg()).to_string(),
                actuated.to_string(),
                rod.to_string(),
                platform.to_string(),
                lane.kp.to_string(),
                lane.kd.to_string(),
                limit,
            ];
            row.extend(
                [result.tracking_max, result.tracking_rms, result.final_error]
                    .into_iter()
                    .chain(result.effort_max)
                    .chain(result.saturated_s)
                    .chain([result.energy_j, result.simulated_s])
                    .map(|x| format!("{x:.9e}")),
            );
            row.push(result.stop.map_or(String::new(), |s| s.name().into()));
            row.extend(result.stop_p.to_array().map(|x| {
                if x.is_nan() {
                    String::new()
                } else {
                    format!("{x:.6}")
                }
            }));
            csv.write_record(&row)?;
        }
        csv.flush()
    })?;
    let json_path = out.join("batch.json");
    let saturated_runs = results
        .iter()
        .filter(|r| r.saturated_s.iter().any(|&s| s > 0.0))
        .count();
    let stopped_runs = results.iter().filter(|r| r.stop.is_some()).count();
    let summary = BatchSummary {
        robot: prepared.geometry.name().to_string(),
        spec: file.origin.clone(),
        waypoints: prepared.waypoints.origin.clone(),
        controller: problem.controller.name(),
        units: (architecture == Architecture::RotaryDelta).then(|| {
            let units = crate::simulation::gain_units(architecture);
            crate::simulation::report::Units {
                joint: units.joint,
                effort: units.effort,
                kp: units.kp,
                kd: units.kd,
            }
        }),
        step_s: problem.dt,
        steps: problem.steps,
        simulated_s_per_run: simulated,
        runs: results.len(),
        saturated_runs,
        stopped_runs,
        prepare_s,
        rate: main_rate,
        cpu_rate,
        cpu_differences,
        files: vec![
            csv_path.display().to_string(),
            json_path.display().to_string(),
        ],
    };
    let json = serde_json::to_string_pretty(&summary).expect("plain data");
    write_bytes_atomic(&json_path, format!("{json}\n").as_bytes())?;
    folder.finish()?;
    Ok(BatchOutcome {
        notes,
        clean: saturated_runs == 0 && stopped_runs == 0,
        summary,
        json,
    })
}
