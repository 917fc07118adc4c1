//! `deltaspace robots`.

use std::process::ExitCode;

use deltaspace_model::{Geometry, GeometryError, PRESET_NAMES};

use crate::errors::CommandError;

#[derive(Debug, clap::Args)]
pub struct RobotsArgs {
    /// A preset name (igus-delta-360, kossel-mini).
    pub name: Option<String>,
}

pub fn run(args: RobotsArgs) -> Result<ExitCode, CommandError> {
    match args.name {
        None => {
            for name in PRESET_NAMES {
                let robot = Geometry::preset(name).expect("every listed preset exists");
                println!(
                    "{name:16} rail {:>4}°  rod {:>6} mm  base_radius {:>8} mm  effector_radius {:>5} mm  stroke {}…{} mm",
                    robot.rail_angle_deg,
                    robot.rod_length,
                    robot.base_radius,
                    robot.effector_radius,
                    robot.stroke_min,
                    robot.stroke_max
                );
            }
            println!(
                "\n`deltaspace robots NAME > my-robot.toml` starts a custom robot from a preset."
            );
        }
        Some(name) => {
            let robot = Geometry::preset(&name).ok_or_else(|| GeometryError::UnknownRobot {
                spec: name.clone(),
                presets: PRESET_NAMES.join(", "),
            })?;
            print!("# deltaspace robot file: lengths in mm, angles in degrees, z down from the base plane.\n{}", robot.to_toml());
        }
    }
    Ok(ExitCode::SUCCESS)
}
