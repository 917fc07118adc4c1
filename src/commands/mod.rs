//! The CLI commands. Each returns the process exit code or a [`CommandError`].

mod batch;
pub mod bench;
pub mod check;
pub mod demo;
mod ikfk;
mod info;
pub mod jointmap;
pub mod map;
pub mod render;
mod robots;
pub mod sweep;
pub mod traj;

pub use check::{check_grid, step_for_samples};

use std::process::ExitCode;

use crate::cli::{Cli, Command};
use crate::errors::CommandError;

/// Exit code of a batch in which some rows failed (the others are still written).
pub const EXIT_PARTIAL_BATCH: u8 = 3;

pub fn run(cli: Cli) -> Result<ExitCode, CommandError> {
    match cli.command {
        Command::Robots(args) => robots::run(args),
        Command::Ik(args) => ikfk::run_ik(args),
        Command::Fk(args) => ikfk::run_fk(args),
        Command::Info(args) => info::run(args),
        Command::Bench(args) => bench::run(args),
        Command::Map(args) => map::run(args),
        Command::Jointmap(args) => jointmap::run(args),
        Command::Check(args) => check::run(args),
        Command::Render(args) => render::run_render(args),
        Command::Pose(args) => render::run_pose(args),
        Command::Demo(args) => demo::run(args),
        Command::Sweep(args) => sweep::run(args),
        Command::SweepMerge(args) => sweep::run_merge(args),
        Command::Traj(args) => traj::run(args),
    }
}
