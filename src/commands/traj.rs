//! `deltaspace traj`: plan a waypoint file, sample it, check every sample, write the outputs.

use std::path::PathBuf;
use std::process::ExitCode;

use crate::errors::CommandError;
use crate::geometry::Geometry;
use crate::kinematics::Model;
use crate::trajectory::plot_velocity::FigureLabels;
use crate::trajectory::{
    plan, plot_path, plot_velocity, report, sample_plan, samples_csv, summary_text, validate,
    DriveLimits, Mode, Overrides, Planner, TrajectoryError, Waypoints,
};

/// Exit code when the trajectory was planned and written but some sample broke a check.
pub const EXIT_VIOLATIONS: u8 = 4;

const AFTER_HELP: &str = "\
Waypoint file (TOML): points = [[x, y, z], ...] (mm), offset = [dx, dy, dz] (added to every \
point), mode = \"linear\" | \"joint\", v_max / a_max per axis (mm/s, mm/s²; joint moves: of \
carriage travel), planner = \"seed\" | \"trapezoid\" | \"scurve\" (j_max, mm/s³), dwell (s), \
blend = true, joint_v_max / joint_a_max (drive limits), [[segments]] for per-segment \
overrides. See examples/seed-pick.toml.

Outputs in --out: samples.csv, report.json, velocities.png, path.png.

Exit codes: 0 every sample passed; 1 bad input (the message names the field); 2 bad \
command line; 4 planned and written, but some sample broke a check (unreachable, outside the \
stroke, over joint_v_max/joint_a_max, under --min-lci, or over the segment's own limits); the \
first one is printed with its time, segment, leg, check and value.";

#[derive(Debug, clap::Args)]
#[command(after_help = AFTER_HELP)]
pub struct TrajArgs {
    /// A preset name (igus-delta-360, kossel-mini) or a path to a robot TOML file.
    #[arg(long, default_value = "igus-delta-360")]
    pub robot: String,
    /// The waypoint file (TOML).
    #[arg(long)]
    pub waypoints: PathBuf,
    /// Output folder [default: deltaspace-out/ROBOT/traj, ROBOT the robot's name].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Sampling step, s.
    #[arg(long, default_value_t = 0.001)]
    pub dt: f64,
    /// Lowest accepted local condition index on the path (0 = only singular points fail).
    #[arg(long, default_value_t = 0.0)]
    pub min_lci: f64,
    /// Run every segment in this mode instead of the file's (the seed runs its example once
    /// with moveL, once with moveJ).
    #[arg(long, value_parser = ["linear", "joint"])]
    pub mode: Option<String>,
    /// Use this planner instead of the file's.
    #[arg(long, value_parser = ["seed", "trapezoid", "scurve"])]
    pub planner: Option<String>,
    /// Print report.json to stdout instead of the text summary.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: TrajArgs) -> Result<ExitCode, CommandError> {
    if !(args.min_lci.is_finite() && (0.0..=1.0).contains(&args.min_lci)) {
        return Err(TrajectoryError::BadOption {
            option: "--min-lci".into(),
            value: args.min_lci,
            accepted: "[0, 1]".into(),
        }
        .into());
    }
    let geometry = Geometry::resolve(&args.robot)?;
    let model = Model::new(&geometry)?;
    let overrides = Overrides {
        mode: args.mode.as_deref().and_then(Mode::parse),
        planner: args.planner.as_deref().and_then(Planner::parse),
    };
    let waypoints = Waypoints::from_file(&args.waypoints, overrides)?;
    let plan = plan(&model, &waypoints)?;
    let samples = sample_plan(&model, &plan, args.dt)?;
    let limits = DriveLimits {
        joint_v_max: waypoints.joint_v_max,
        joint_a_max: waypoints.joint_a_max,
        min_lci: args.min_lci,
    };
    let validation = validate(&plan, &samples, &limits);
    let mut report = report::build(
        &geometry.name,
        &waypoints,
        &plan,
        &samples,
        &validation,
        &limits,
        args.dt,
    );

    let out = args.out.clone().unwrap_or_else(|| {
        PathBuf::from("deltaspace-out")
            .join(file_safe(&geometry.name))
            .join("traj")
    });
    std::fs::create_dir_all(&out).map_err(|err| CommandError::io(out.display(), err))?;
    let csv_path = out.join("samples.csv");
    crate::output::write_atomic(&csv_path, |writer| {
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
        .map(|p| p.display().to_string())
        .collect();
    let json = serde_json::to_string_pretty(&report).expect("the report is plain data");
    crate::output::write_bytes_atomic(&report_path, format!("{json}\n").as_bytes())?;

    if args.json {
        println!("{json}");
    } else {
        print!("{}", summary_text::render(&report));
        println!("wrote {}", report.files.join(", "));
    }
    Ok(if validation.is_clean() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(EXIT_VIOLATIONS)
    })
}

/// A robot name as one path component.
fn file_safe(name: &str) -> String {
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
