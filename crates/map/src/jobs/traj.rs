//! `deltaspace traj`: plan a waypoint file, sample it, check every sample, write the outputs
//! (samples.csv, report.json, velocities.png, path.png, and forces.png where the robot has
//! masses).

use std::path::{Path, PathBuf};

use crate::output::parent_of;
use crate::trajectory::plot_velocity::FigureLabels;
use crate::trajectory::report::Report;
use crate::trajectory::units::joint_units;
use crate::trajectory::{
    forces, plan, plot_forces, plot_path, plot_velocity, report, sample_plan, samples_csv,
    validate_with_forces, DriveLimits, Dynamics, Overrides, TrajectoryError, Waypoints,
};
use crate::{resolve_model, write_atomic, write_bytes_atomic, Error, InsideFolder, LockMode};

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
    /// `--payload`, kg: replaces the waypoint file's `payload_kg` and the robot's.
    pub payload_kg: Option<f64>,
}

/// What a trajectory run produced.
pub struct TrajOutcome {
    pub report: Report,
    /// report.json's text.
    pub json: String,
    /// Every sample passed every check.
    pub clean: bool,
}

/// The longest name [`file_safe`] gives, in bytes: far under any file system's limit.
const MAX_NAME: usize = 100;

/// A robot name as one path component: the one sanitiser of every default output path
/// (`deltaspace-out/<name>/…`). A name is a label: letters, digits, `-`, `_` and `.` are
/// kept, anything else (`/`, `\`, spaces, …) becomes `_`; a leading `.` becomes `_` (no
/// hidden folder, no `..`); an empty name, or one of dots only, is `robot`; the result is
/// at most 100 bytes.
pub fn file_safe(name: &str) -> String {
    if name.is_empty() || name.chars().all(|c| c == '.') {
        return "robot".into();
    }
    let mut cleaned = String::new();
    for (i, c) in name.chars().enumerate() {
        let keep = c.is_ascii_alphanumeric() || c == '-' || c == '_' || (c == '.' && i > 0);
        if cleaned.len() >= MAX_NAME {
            break;
        }
        cleaned.push(if keep { c } else { '_' });
    }
    cleaned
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
    let dynamics = forces::setup(&geometry, waypoints.payload_kg, request.payload_kg)?;
    let samples = sample_plan(&model, &plan, request.dt)?;
    let limits = DriveLimits {
        joint_v_max: waypoints.joint_v_max,
        joint_a_max: waypoints.joint_a_max,
        min_lci: request.min_lci,
        force_max_n: geometry.effort_max(),
        ball_joint_preload_n: geometry.ball_joint_preload_n(),
    };
    let sample_forces = match &dynamics {
        Dynamics::Computed(setup) => Some(forces::sample_forces(&model, setup, &samples)),
        Dynamics::NotComputed(_) => None,
    };
    let validation = validate_with_forces(
        &plan,
        &samples,
        sample_forces.as_deref().unwrap_or(&[]),
        &limits,
    );
    let joint = joint_units(geometry.architecture());
    let labels = FigureLabels {
        robot: geometry.name(),
        planner: plan.planner.name(),
        joint,
    };
    let mut report = report::build(
        &labels,
        &waypoints,
        &plan,
        &samples,
        &validation,
        &limits,
        request.dt,
    );
    report.attach_dynamics(&dynamics, &samples, sample_forces.as_deref().unwrap_or(&[]));
    let out = request.out.clone().unwrap_or_else(|| {
        PathBuf::from("deltaspace-out")
            .join(file_safe(geometry.name()))
            .join("traj")
    });
    // The folder `out` sits in is the robot's: a map run may be replacing it.
    let folder = InsideFolder::open(&out, parent_of(&out), LockMode::Shared)?;
    let csv_path = out.join("samples.csv");
    write_atomic(&csv_path, |writer| {
        samples_csv::write(
            writer,
            &samples,
            &validation,
            sample_forces.as_deref(),
            &joint,
        )
    })?;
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
    let mut files = vec![csv_path, report_path.clone(), velocities_path, path_path];
    if let Some(sample_forces) = &sample_forces {
        let forces_path = out.join("forces.png");
        plot_forces::draw(
            &forces_path,
            &labels,
            &plan,
            &samples,
            sample_forces,
            &validation,
            &limits,
        )?;
        files.push(forces_path);
    }
    report.files = files
        .iter()
        .map(|p: &PathBuf| Path::new(p).display().to_string())
        .collect();
    let json = serde_json::to_string_pretty(&report).expect("the report is plain data");
    write_bytes_atomic(&report_path, format!("{json}\n").as_bytes())?;
    folder.finish()?;
    Ok(TrajOutcome {
        report,
        json,
        clean: validation.is_clean(),
    })
}

#[cfg(test)]
mod tests {
    use super::file_safe;

    #[test]
    fn a_robot_name_is_one_harmless_path_component() {
        for (name, safe) in [
            ("igus-delta-360", "igus-delta-360"),
            ("..", "robot"),
            ("", "robot"),
            ("../../etc/x", "_._.._etc_x"),
            ("/abs/y", "_abs_y"),
            (".hidden", "_hidden"),
            ("a b\\c", "a_b_c"),
        ] {
            assert_eq!(file_safe(name), safe, "{name:?}");
        }
        assert_eq!(file_safe(&"x".repeat(300)).len(), 100);
        assert_eq!(file_safe(&"é".repeat(300)).len(), 100);
    }
}
