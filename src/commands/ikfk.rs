//! `deltaspace ik` and `deltaspace fk`, for one point or a CSV batch.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use serde_json::json;

use deltaspace_map::contract::METRICS;
use deltaspace_map::jobs::{run_batch, BatchCounts, BatchSpec};
use deltaspace_map::resolve_model;
use deltaspace_model::{evaluate, fk, ik, Architecture, IkFailure, Model, Point, RotaryIkFailure};

use super::print_json;
use crate::args::RobotArg;
use crate::errors::CommandError;

/// Exit code of a batch in which some rows failed (the others are still written).
pub const EXIT_PARTIAL_BATCH: u8 = 3;

#[derive(Debug, clap::Args)]
pub struct BatchArgs {
    /// Batch mode: a CSV file with a header ('-' = stdin), streamed row by row. One output row
    /// per input line: a blank line, a line with more fields than the header, one over 64 KiB
    /// or one that is not UTF-8 is an error row (exit 3); a header that names a column twice
    /// is refused (exit 1).
    #[arg(long)]
    pub input: Option<PathBuf>,
    /// Where batch results go ('-' = stdout, the default). Written atomically.
    #[arg(long, requires = "input")]
    pub output: Option<PathBuf>,
    /// Print machine-readable JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct IkArgs {
    #[command(flatten)]
    pub robot: RobotArg,
    /// Platform position x y z in mm (z down from the base plane). Batch input columns: x,y,z.
    #[arg(num_args = 3, value_names = ["X", "Y", "Z"], required_unless_present = "input", conflicts_with = "input")]
    pub point: Vec<f64>,
    #[command(flatten)]
    pub batch: BatchArgs,
}

#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct FkArgs {
    #[command(flatten)]
    pub robot: RobotArg,
    /// Carriage travel q1 q2 q3 in mm along each rail. Batch input columns: q1,q2,q3.
    #[arg(num_args = 3, value_names = ["Q1", "Q2", "Q3"], required_unless_present = "input", conflicts_with = "input")]
    pub joints: Vec<f64>,
    #[command(flatten)]
    pub batch: BatchArgs,
}

fn model_for(robot: &str) -> Result<Model, CommandError> {
    Ok(resolve_model(robot)?.1)
}

impl BatchArgs {
    /// Converts every row of `input` with `convert`, from `columns.0` to `columns.1`, and
    /// writes the results; the exit code says whether some rows failed.
    fn run(
        &self,
        input: &Path,
        columns: ([&'static str; 3], [&'static str; 3]),
        convert: &dyn Fn([f64; 3]) -> Result<[f64; 3], String>,
    ) -> Result<ExitCode, CommandError> {
        let row = |inputs: &[f64], _: &[Option<f64>], out: &mut [f64]| {
            out.copy_from_slice(&convert([inputs[0], inputs[1], inputs[2]])?);
            Ok(())
        };
        let spec = BatchSpec::three(&columns.0, &columns.1, &row);
        let counts = run_batch(&spec, input, self.output.as_deref(), self.json)?;
        Ok(batch_exit(counts))
    }
}

/// A finished batch's exit code: [`EXIT_PARTIAL_BATCH`] when some rows failed (said on
/// stderr), else success.
pub fn batch_exit(counts: BatchCounts) -> ExitCode {
    if counts.failed > 0 {
        eprintln!(
            "{} of {} rows failed; see the error column",
            counts.failed, counts.rows
        );
        ExitCode::from(EXIT_PARTIAL_BATCH)
    } else {
        ExitCode::SUCCESS
    }
}

pub fn run_ik(args: IkArgs) -> Result<ExitCode, CommandError> {
    let model = model_for(&args.robot.robot)?;
    if let Some(input) = &args.batch.input {
        let convert = |p: [f64; 3]| ik(&model, Point::from_array(p)).map_err(|err| err.to_string());
        return args
            .batch
            .run(input, (["x", "y", "z"], ["q1", "q2", "q3"]), &convert);
    }
    let p = Point::new(args.point[0], args.point[1], args.point[2]);
    match ik(&model, p) {
        Ok(q) => {
            // IK forgives the round-off at a joint limit (LIMIT_ROUNDOFF); the evaluation keeps
            // the maps' exact test, and has no metrics for a point it counts unreachable.
            let sample = evaluate(&model, p);
            let evaluated = sample.reasons == 0;
            let metrics = METRICS
                .iter()
                .map(|metric| (metric.name, evaluated.then(|| (metric.of)(&sample))));
            if args.batch.json {
                let mut value = json!({
                    "robot": model.name(),
                    "point_mm": p.to_array(),
                });
                value[joint_key(&model)] = json!(q);
                for (name, metric) in metrics {
                    value[name] = json!(metric);
                }
                print_json(&value);
            } else {
                let unit = model.architecture().joint_unit();
                println!(
                    "q1 = {:.6} {unit}\nq2 = {:.6} {unit}\nq3 = {:.6} {unit}",
                    q[0], q[1], q[2]
                );
                if evaluated {
                    let line: Vec<String> = metrics
                        .map(|(name, metric)| format!("{name} = {:.6}", metric.unwrap_or(f64::NAN)))
                        .collect();
                    println!("{}", line.join("  "));
                } else {
                    println!(
                        "no metrics: a joint is within round-off of its limit, where a map counts \
                         the point unreachable"
                    );
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        Err(err) => {
            if args.batch.json {
                let value = json!({
                    "robot": model.name(),
                    "point_mm": p.to_array(),
                    "error": err.to_string(),
                    "leg": (err.leg > 0).then_some(err.leg),
                    "reason": failure_name(&err.failure),
                });
                print_json(&value);
            }
            Err(CommandError::from(err))
        }
    }
}

pub fn run_fk(args: FkArgs) -> Result<ExitCode, CommandError> {
    let model = model_for(&args.robot.robot)?;
    if let Some(input) = &args.batch.input {
        let convert = |q: [f64; 3]| {
            fk(&model, q)
                .map(|p| p.to_array())
                .map_err(|err| err.to_string())
        };
        return args
            .batch
            .run(input, (["q1", "q2", "q3"], ["x", "y", "z"]), &convert);
    }
    let q = [args.joints[0], args.joints[1], args.joints[2]];
    match fk(&model, q) {
        Ok(p) => {
            if args.batch.json {
                let mut value = json!({ "robot": model.name(), "point_mm": p.to_array() });
                value[joint_key(&model)] = json!(q);
                print_json(&value);
            } else {
                println!("x = {:.6} mm\ny = {:.6} mm\nz = {:.6} mm", p.x, p.y, p.z);
            }
            Ok(ExitCode::SUCCESS)
        }
        Err(err) => {
            if args.batch.json {
                let mut value = json!({ "robot": model.name(), "error": err.to_string() });
                value[joint_key(&model)] = json!(q);
                print_json(&value);
            }
            Err(CommandError::from(err))
        }
    }
}

/// The JSON key of the joint values: `q_mm` (carriage travel) or `q_deg` (arm angles).
fn joint_key(model: &Model) -> &'static str {
    match model.architecture() {
        Architecture::LinearDelta => "q_mm",
        Architecture::RotaryDelta => "q_deg",
    }
}

fn failure_name(failure: &IkFailure) -> &'static str {
    match failure {
        IkFailure::NoRealSolution { .. }
        | IkFailure::Rotary(RotaryIkFailure::NoRealSolution { .. }) => "no_real_solution",
        IkFailure::BelowStroke { .. } => "below_stroke_min",
        IkFailure::AboveStroke { .. } => "above_stroke_max",
        IkFailure::Rotary(RotaryIkFailure::BelowJointMin { .. }) => "below_joint_min",
        IkFailure::Rotary(RotaryIkFailure::AboveJointMax { .. }) => "above_joint_max",
        IkFailure::BallJointCone { .. }
        | IkFailure::Rotary(RotaryIkFailure::BallJointCone { .. }) => "ball_joint_cone",
        IkFailure::Rotary(RotaryIkFailure::AssemblyMode { .. }) => "assembly_mode",
        IkFailure::PointOutOfRange { .. }
        | IkFailure::Rotary(RotaryIkFailure::PointOutOfRange { .. }) => "point_out_of_range",
    }
}
