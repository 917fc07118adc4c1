//! The CLI commands. Each returns the process exit code or a [`CommandError`].

mod batch;
mod ikfk;
mod robots;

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
    }
}
