//! Command-line arguments (clap). `main.rs` parses these and hands them to
//! [`crate::commands::run`]; nothing here computes anything.

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

const FRAME_HELP: &str = "Frame: origin at the centre of the base plane, z points DOWN toward \
the workspace, x and y in the base plane (leg 1 of igus-delta-360 on +y). Lengths in mm, angles \
in degrees, joint values are carriage travel along each rail in mm.";

#[derive(Debug, Parser)]
#[command(name = "deltaspace", version, about = "Workspace maps of delta parallel robots", long_about = FRAME_HELP)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// List the preset robots; with NAME, print it as a robot TOML file that --robot accepts.
    Robots(RobotsArgs),
    /// Inverse kinematics: platform position X Y Z (mm) → carriage travel q1 q2 q3 (mm).
    #[command(long_about = FRAME_HELP)]
    Ik(IkArgs),
    /// Forward kinematics: carriage travel Q1 Q2 Q3 (mm) → platform position x y z (mm).
    #[command(long_about = FRAME_HELP)]
    Fk(FkArgs),
}

#[derive(Debug, Args)]
pub struct RobotsArgs {
    /// A preset name (igus-delta-360, kossel-mini).
    pub name: Option<String>,
}

#[derive(Debug, Args)]
pub struct RobotArg {
    /// A preset name (igus-delta-360, kossel-mini) or a path to a robot TOML file.
    #[arg(long, default_value = "igus-delta-360")]
    pub robot: String,
}

#[derive(Debug, Args)]
pub struct BatchArgs {
    /// Batch mode: a CSV file with a header ('-' = stdin). One output row per input row.
    #[arg(long)]
    pub input: Option<PathBuf>,
    /// Where batch results go ('-' = stdout, the default). Written atomically.
    #[arg(long, requires = "input")]
    pub output: Option<PathBuf>,
    /// Print machine-readable JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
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

#[derive(Debug, Args)]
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
