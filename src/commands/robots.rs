//! `deltaspace robots`.

use std::process::ExitCode;

use deltaspace_model::{excerpt, Geometry, EXCERPT_CHARS, PRESET_NAMES};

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
            let Some(mut robot) = Geometry::preset(&name) else {
                return Err(CommandError::flag(
                    "robots",
                    excerpt(&name, EXCERPT_CHARS),
                    format!(
                        "a preset name ({}); a robot file is used with --robot FILE",
                        PRESET_NAMES.join(", ")
                    ),
                ));
            };
            // No `name` key: a file made from this is named after its own stem, and an
            // edited copy does not pass for the preset (its facts follow the geometry).
            robot.name.clear();
            print!("# deltaspace robot file, from the preset {name}: lengths in mm, angles in degrees, z down from the base plane.\n{}", robot.to_toml());
        }
    }
    Ok(ExitCode::SUCCESS)
}
