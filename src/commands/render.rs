//! `deltaspace render` and `deltaspace pose`, and the figure options `map` shares.
// PLACEHOLDER (rendering helper owns this file).
use std::path::PathBuf;
use std::process::ExitCode;

use crate::errors::CommandError;

/// Figure options shared by `map` and `render`.
#[derive(Debug, Clone, clap::Args)]
pub struct FigureArgs {}

#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    /// A folder written by `deltaspace map`.
    pub dir: PathBuf,
}

#[derive(Debug, clap::Args)]
pub struct PoseArgs {}

pub fn run_render(_args: RenderArgs) -> Result<ExitCode, CommandError> {
    Err(CommandError::input("render", "not yet written"))
}

pub fn run_pose(_args: PoseArgs) -> Result<ExitCode, CommandError> {
    Err(CommandError::input("pose", "not yet written"))
}
