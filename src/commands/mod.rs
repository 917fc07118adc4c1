//! The CLI commands. Each returns the process exit code or a [`CommandError`].

mod batch;
pub mod check;
mod ikfk;
mod info;
pub mod map;
mod robots;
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
        Command::Map(args) => map::run(args),
        Command::Check(args) => check::run(args),
        Command::Traj(args) => traj::run(args),
    }
}
