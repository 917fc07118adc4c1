//! `deltaspace demo --out outputs`: regenerates the committed gallery.
// PLACEHOLDER (rendering helper owns this file).
use std::path::PathBuf;
use std::process::ExitCode;

use crate::errors::CommandError;

#[derive(Debug, clap::Args)]
pub struct DemoArgs {
    #[arg(long, default_value = "outputs")]
    pub out: PathBuf,
}

pub fn run(_args: DemoArgs) -> Result<ExitCode, CommandError> {
    Err(CommandError::input("demo", "not yet written"))
}
