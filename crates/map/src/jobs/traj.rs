//! `deltaspace traj`: plan a waypoint file, sample it, check every sample, write the outputs
//! (samples.csv, report.json, velocities.png, path.png).

use std::path::{Path, PathBuf};

use crate::trajectory::plot_velocity::FigureLabels;
use crate::trajectory::report::Report;
use crate::trajectory::{
    plan, plot_path, plot_velocity, report, sample_plan, samples_csv, validate, DriveLimits,
    Overrides, TrajectoryError, Waypoints,
};
use crate::{resolve_model, write_atomic, write_bytes_atomic, Error};

/// What to plan.
#[derive(Debug, Clone)]
pub struct TrajRequest {
    pub robot: String,
    pub waypoints: PathBuf,
    /// Output folder; default deltaspace-out/<robot>/traj.
    pub out: Option<PathBuf>,
    /// Sampling step, s.
    pub dt: f64,
    /// Lowest accepted lci on the path.
    pub min_lci: f64,
    pub overrides: Overrides,
}

/// What a trajectory run produced.
pub struct TrajOutcome {
    pub report: Report,
    /// report.json's text.
    pub json: String,
    /// Every sample passed every check.
    pub clean: bool,
}

/// A robot name as one path component.
pub fn file_safe(name: &str) -> String {
    let cleaned: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if cleaned.is_empty() || cleaned.chars().all(|c| c == '.') {
        "robot".into()
    } else {
        cleaned
    }
}

pub fn run_traj(request: &TrajRequest) -> Result<TrajOutcome, Error> {
    if !(request.min_lci.is_finite() && (0.0..=1.0).contains(&request.min_lci)) {
        return Err(TrajectoryError::BadOption {
            option: "min_lci".into(),
            value: request.min_lci,
            accepted: "[0, 1]".into(),
        }
        .into());
    }
    let (geometry, model) = resolve_model(&request.robot)?;
    let waypoints = Waypoints::from_file(&request.waypoints, request.overrides)?;
    let plan = plan(&model, &waypoints)?;
    let samples = sample_plan(&model, &plan, request.dt)?;
    let limits = DriveLimits {
        joint_v_max: waypoints.joint_v_max,
        joint_a_max: waypoints.joint_a_max,
        min_lci: request.min_lci,
    };
    let validation = validate(&plan, &samples, &limits);
    let mut report = report::build(
        &geometry.name,
        &waypoints,
        &plan,
        &samples,
        &validation,
        &limits,
        request.dt,
    );
    let out = request.out.clone().unwrap_or_else(|| {
        PathBuf::from("deltaspace-out")
            .join(file_safe(&geometry.name))
            .join("traj")
    });
    std::fs::create_dir_all(&out).map_err(|err| Error::io(out.display(), err))?;
    let csv_path = out.join("samples.csv");
    write_atomic(&csv_path, |writer| {
        samples_csv::write(writer, &samples, &validation)
    })?;
    let labels = FigureLabels {
        robot: &geometry.name,
        planner: plan.planner.name(),
    };
    let velocities_path = out.join("velocities.png");
    plot_velocity::draw(
        &velocities_path,
        &labels,
        &plan,
        &samples,
        &validation,
        &limits,
    )?;
    let path_path = out.join("path.png");
    plot_path::draw(&path_path, &labels, &model, &samples, &waypoints.targets())?;
    let report_path = out.join("report.json");
    report.files = [&csv_path, &report_path, &velocities_path, &path_path]
        .iter()
        .map(|p: &&PathBuf| Path::new(p).display().to_string())
        .collect();
    let json = serde_json::to_string_pretty(&report).expect("the report is plain data");
    write_bytes_atomic(&report_path, format!("{json}\n").as_bytes())?;
    Ok(TrajOutcome {
        report,
        json,
        clean: validation.is_clean(),
    })
}
