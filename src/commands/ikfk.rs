use std::process::ExitCode;

use serde_json::json;

use super::batch::{self, BatchSpec};
use crate::cli::{FkArgs, IkArgs};
use crate::errors::{CommandError, IkFailure};
use crate::geometry::Geometry;
use crate::kinematics::{evaluate, fk, ik, Model, Point};

fn model_for(robot: &str) -> Result<Model, CommandError> {
    Ok(Model::new(&Geometry::resolve(robot)?)?)
}

pub fn run_ik(args: IkArgs) -> Result<ExitCode, CommandError> {
    let model = model_for(&args.robot.robot)?;
    if let Some(input) = &args.batch.input {
        let convert = |p: [f64; 3]| ik(&model, Point::from_array(p)).map_err(|err| err.to_string());
        let spec = BatchSpec {
            input_columns: ["x", "y", "z"],
            output_columns: ["q1", "q2", "q3"],
            convert: &convert,
        };
        return batch::run(&spec, input, args.batch.output.as_deref(), args.batch.json);
    }
    let p = Point::new(args.point[0], args.point[1], args.point[2]);
    match ik(&model, p) {
        Ok(q) => {
            let sample = evaluate(&model, p);
            if args.batch.json {
                let value = json!({
                    "robot": model.geometry.name,
                    "point_mm": p.to_array(),
                    "q_mm": q,
                    "lci": sample.lci,
                    "sigma_max": sample.sigma_max,
                    "sigma_min": sample.sigma_min,
                    "t1": sample.t1,
                    "t2": sample.t2,
                    "ball_joint_deg": sample.ball_joint_deg,
                });
                println!(
                    "{}",
                    serde_json::to_string_pretty(&value).expect("plain JSON")
                );
            } else {
                println!(
                    "q1 = {:.6} mm\nq2 = {:.6} mm\nq3 = {:.6} mm",
                    q[0], q[1], q[2]
                );
                println!(
                    "lci = {:.6}  sigma_max = {:.6}  sigma_min = {:.6}  t1 = {:.6}  t2 = {:.6}  ball_joint = {:.3}°",
                    sample.lci, sample.sigma_max, sample.sigma_min, sample.t1, sample.t2, sample.ball_joint_deg
                );
            }
            Ok(ExitCode::SUCCESS)
        }
        Err(err) => {
            if args.batch.json {
                let value = json!({
                    "robot": model.geometry.name,
                    "point_mm": p.to_array(),
                    "error": err.to_string(),
                    "leg": err.leg,
                    "reason": failure_name(&err.failure),
                });
                println!(
                    "{}",
                    serde_json::to_string_pretty(&value).expect("plain JSON")
                );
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
        let spec = BatchSpec {
            input_columns: ["q1", "q2", "q3"],
            output_columns: ["x", "y", "z"],
            convert: &convert,
        };
        return batch::run(&spec, input, args.batch.output.as_deref(), args.batch.json);
    }
    let q = [args.joints[0], args.joints[1], args.joints[2]];
    match fk(&model, q) {
        Ok(p) => {
            if args.batch.json {
                let value =
                    json!({ "robot": model.geometry.name, "q_mm": q, "point_mm": p.to_array() });
                println!(
                    "{}",
                    serde_json::to_string_pretty(&value).expect("plain JSON")
                );
            } else {
                println!("x = {:.6} mm\ny = {:.6} mm\nz = {:.6} mm", p.x, p.y, p.z);
            }
            Ok(ExitCode::SUCCESS)
        }
        Err(err) => {
            if args.batch.json {
                let value =
                    json!({ "robot": model.geometry.name, "q_mm": q, "error": err.to_string() });
                println!(
                    "{}",
                    serde_json::to_string_pretty(&value).expect("plain JSON")
                );
            }
            Err(CommandError::from(err))
        }
    }
}

fn failure_name(failure: &IkFailure) -> &'static str {
    match failure {
        IkFailure::NoRealSolution { .. } => "no_real_solution",
        IkFailure::BelowStroke { .. } => "below_stroke_min",
        IkFailure::AboveStroke { .. } => "above_stroke_max",
        IkFailure::BallJointCone { .. } => "ball_joint_cone",
    }
}
