//! `deltaspace forces`: the actuator efforts, leg forces and power of one platform state, or
//! of a CSV batch (DESIGN §8, §9).

use std::process::ExitCode;

use serde_json::json;

use deltaspace_map::jobs::{
    effort_columns, run_forces, run_forces_batch, Dynamics, ForcesRequest, PayloadSource,
};
use deltaspace_model::{Architecture, Forces, Point, RodModel, State};

use super::ikfk::{batch_exit, BatchArgs};
use super::print_json;
use crate::args::{parse_triple, RobotArg};
use crate::errors::CommandError;

pub const FORCES_HELP: &str = "Inverse dynamics (DESIGN §8): the actuator forces F1..F3 \
(N along each rail; on a rotary delta the torques T1..T3, N·m about each shoulder axis, \
positive where the arm angle grows; friction from the robot's [actuators] included), the leg (rod-pair) \
forces leg1..leg3 (N, tension positive) and the power (W) that move the platform through \
position --p (mm, z down), velocity --v (mm/s) and acceleration --a (mm/s²); gravity acts \
along +z. The robot needs a [masses] block. The payload is, in order: a batch row's \
payload_kg cell, --payload, the robot's [masses] payload_kg. Batch: --input F.csv with \
columns x,y,z,vx,vy,vz,ax,ay,az and an optional payload_kg adds F1,F2,F3,leg1,leg2,leg3,\
power_w,error (exit 3 when a row failed).";

#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct ForcesArgs {
    #[command(flatten)]
    pub robot: RobotArg,
    /// Platform position X,Y,Z in mm (z down from the base plane).
    #[arg(long, value_parser = parse_triple, allow_hyphen_values = true, required_unless_present = "input", conflicts_with = "input")]
    pub p: Option<[f64; 3]>,
    /// Platform velocity VX,VY,VZ in mm/s; default at rest.
    #[arg(long, value_parser = parse_triple, allow_hyphen_values = true, conflicts_with = "input")]
    pub v: Option<[f64; 3]>,
    /// Platform acceleration AX,AY,AZ in mm/s² (+z is down; gravity is accounted for, so 0
    /// holds the platform still); default 0.
    #[arg(long, value_parser = parse_triple, allow_hyphen_values = true, conflicts_with = "input")]
    pub a: Option<[f64; 3]>,
    /// Payload at the platform centre, kg, over the robot's [masses] payload_kg (a batch
    /// row's payload_kg cell beats it).
    #[arg(long)]
    pub payload: Option<f64>,
    /// How the rods' mass enters: exact (uniform slender rods with their inertia) or lumped
    /// (the textbook model: half of each rod on its carriage, half on the platform).
    #[arg(long, value_parser = ["exact", "lumped"], default_value = "exact")]
    pub rod_model: String,
    #[command(flatten)]
    pub batch: BatchArgs,
}

fn rod_model_name(rods: RodModel) -> &'static str {
    match rods {
        RodModel::Exact => "exact",
        RodModel::Lumped => "lumped",
    }
}

fn payload_source_name(source: PayloadSource) -> &'static str {
    match source {
        PayloadSource::Request => "--payload",
        PayloadSource::Robot => "[masses] payload_kg",
    }
}

/// The JSON key of the efforts: forces in N on a linear delta, torques in N·m on a rotary
/// one (DESIGN §9).
fn effort_key(architecture: Architecture) -> &'static str {
    match architecture {
        Architecture::LinearDelta => "forces_n",
        Architecture::RotaryDelta => "torques_nm",
    }
}

pub fn run(args: ForcesArgs) -> Result<ExitCode, CommandError> {
    let request = ForcesRequest {
        robot: args.robot.robot.clone(),
        // −0 kg is 0 kg (it printed "payload -0 kg").
        payload_kg: args.payload.map(|kg| kg + 0.0),
        rod_model: match args.rod_model.as_str() {
            "lumped" => RodModel::Lumped,
            _ => RodModel::Exact,
        },
    };
    let dynamics = request.prepare()?;
    if let Some(input) = &args.batch.input {
        let counts = run_forces_batch(
            &dynamics,
            input,
            args.batch.output.as_deref(),
            args.batch.json,
        )?;
        return Ok(batch_exit(counts));
    }
    let vector = |value: Option<[f64; 3]>| Point::from_array(value.unwrap_or_default());
    let state = State {
        p: vector(args.p),
        v: vector(args.v),
        a: vector(args.a),
    };
    let result = run_forces(&dynamics, &state).map_err(CommandError::from);
    if args.batch.json {
        print_json(&forces_json(&dynamics, &state, &result));
    } else if let Ok(forces) = &result {
        print_text(&dynamics, forces);
    }
    // A state with no forces (unreachable, singular) fails as `ik` does an unreachable point.
    result.map(|_| ExitCode::SUCCESS)
}

/// The state, what it was computed with, and its forces or its error.
fn forces_json(
    dynamics: &Dynamics,
    state: &State,
    result: &Result<Forces, CommandError>,
) -> serde_json::Value {
    let friction = dynamics.friction;
    let keys = json_keys(dynamics.geometry.architecture());
    let mut value = json!({
        "robot": dynamics.geometry.name(),
        "p_mm": state.p.to_array(),
        "v_mm_s": state.v.to_array(),
        "a_mm_s2": state.a.to_array(),
        "payload_kg": dynamics.masses.payload_kg(),
        "payload_source": payload_source_name(dynamics.payload_source),
        "rod_model": rod_model_name(dynamics.rod_model),
    });
    value["friction"] = json!({ keys.viscous: friction.viscous, keys.coulomb: friction.coulomb });
    match result {
        Ok(forces) => {
            value[keys.q] = json!(forces.q);
            value[keys.q_dot] = json!(forces.q_dot);
            value[keys.q_ddot] = json!(forces.q_ddot);
            value[effort_key(dynamics.geometry.architecture())] = json!(forces.effort);
            value["leg_forces_n"] = json!(forces.leg_force);
            value["power_w"] = json!(forces.power_w);
        }
        Err(err) => value["error"] = json!(crate::errors::bounded(&err.to_string())),
    }
    value
}

/// The JSON keys whose units differ by architecture (DESIGN §7: joint values in degrees).
struct JsonKeys {
    q: &'static str,
    q_dot: &'static str,
    q_ddot: &'static str,
    viscous: &'static str,
    coulomb: &'static str,
}

fn json_keys(architecture: Architecture) -> JsonKeys {
    match architecture {
        Architecture::LinearDelta => JsonKeys {
            q: "q_mm",
            q_dot: "q_dot_mm_s",
            q_ddot: "q_ddot_mm_s2",
            viscous: "viscous_n_s_per_mm",
            coulomb: "coulomb_n",
        },
        Architecture::RotaryDelta => JsonKeys {
            q: "q_deg",
            q_dot: "q_dot_deg_s",
            q_ddot: "q_ddot_deg_s2",
            viscous: "viscous_nm_s_per_deg",
            coulomb: "coulomb_nm",
        },
    }
}

fn print_text(dynamics: &Dynamics, forces: &Forces) {
    let architecture = dynamics.geometry.architecture();
    let names = effort_columns(architecture);
    let (unit, joint) = (architecture.effort_unit(), architecture.joint_unit());
    for (leg, name) in names.iter().enumerate() {
        println!(
            "{name} = {:.6} {unit}    leg{} = {:.6} N",
            forces.effort[leg],
            leg + 1,
            forces.leg_force[leg]
        );
    }
    println!("power = {:.6} W", forces.power_w);
    let friction = dynamics.friction;
    let friction = if friction.viscous == 0.0 && friction.coulomb == 0.0 {
        "none".to_string()
    } else {
        format!(
            "viscous {} {unit}·s/{joint}, coulomb {} {unit}",
            friction.viscous, friction.coulomb
        )
    };
    println!(
        "q = {:.6}, {:.6}, {:.6} {joint}  payload {} kg ({})  rod model {}  friction {}  \
         (leg forces: tension positive)",
        forces.q[0],
        forces.q[1],
        forces.q[2],
        dynamics.masses.payload_kg(),
        payload_source_name(dynamics.payload_source),
        rod_model_name(dynamics.rod_model),
        friction
    );
}
