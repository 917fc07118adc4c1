//! `deltaspace sweep` and `deltaspace sweep-merge`.
// PLACEHOLDER (sweep helper owns this file).
use std::path::PathBuf;
use std::process::ExitCode;

use crate::errors::CommandError;

#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    #[arg(long)]
    pub spec: PathBuf,
}

#[derive(Debug, clap::Args)]
pub struct SweepMergeArgs {
    pub dirs: Vec<PathBuf>,
}

pub fn run(_args: SweepArgs) -> Result<ExitCode, CommandError> {
    Err(CommandError::input("sweep", "not yet written"))
}

pub fn run_merge(_args: SweepMergeArgs) -> Result<ExitCode, CommandError> {
    Err(CommandError::input("sweep-merge", "not yet written"))
}
