//! `deltaspace demo`.

use std::path::PathBuf;
use std::process::ExitCode;

use deltaspace_map::jobs::{run_demo, DemoRequest};

use crate::args::AdapterArg;
use crate::errors::CommandError;

#[derive(Debug, clap::Args)]
pub struct DemoArgs {
    /// The gallery folder (created; files already there are replaced, others kept).
    #[arg(long, default_value = "outputs")]
    pub out: PathBuf,
    /// Grid step of the map, mm.
    #[arg(long, default_value_t = 2.0)]
    pub step: f64,
    #[command(flatten)]
    pub adapter: AdapterArg,
}

pub fn run(args: DemoArgs) -> Result<ExitCode, CommandError> {
    let request = DemoRequest {
        out: args.out,
        step: args.step,
        adapter: args.adapter.adapter,
        checkout: PathBuf::from(env!("CARGO_MANIFEST_DIR")),
    };
    run_demo(&request, &deltaspace_gpu::Wgpu, &mut |line| {
        println!("{line}")
    })?;
    Ok(ExitCode::SUCCESS)
}
