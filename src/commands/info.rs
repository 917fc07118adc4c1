//! `deltaspace info`.

use std::process::ExitCode;

use serde_json::json;

use deltaspace_gpu::{list_adapters, GpuContext};
use deltaspace_map::MapError;

use super::print_json;
use crate::args::AdapterArg;
use crate::errors::CommandError;

#[derive(Debug, clap::Args)]
pub struct InfoArgs {
    #[command(flatten)]
    pub adapter: AdapterArg,
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: InfoArgs) -> Result<ExitCode, CommandError> {
    let adapters = list_adapters().map_err(MapError::from)?;
    let chosen = GpuContext::new(args.adapter.adapter.as_deref());
    if let Err(err) = &chosen {
        if err.is_unmet_request() {
            return Err(MapError::from(err.clone()).into());
        }
    }
    let chosen_label = match &chosen {
        Ok(ctx) => format!("gpu: {}", ctx.adapter.label()),
        Err(err) => format!("cpu (f64 reference): {err}"),
    };
    if args.json {
        let value = json!({
            "adapters": adapters,
            "map_backend": chosen_label,
            "cpu_threads": rayon::current_num_threads(),
        });
        print_json(&value);
        return Ok(ExitCode::SUCCESS);
    }
    if adapters.is_empty() {
        println!("no GPU adapters found");
    }
    for adapter in &adapters {
        println!("{}", adapter.label());
        println!("  type {}, driver {}", adapter.device_type, adapter.driver);
        println!(
            "  max_storage_buffer_binding_size {} MiB, max_buffer_size {} MiB",
            adapter.max_storage_buffer_binding_size >> 20,
            adapter.max_buffer_size >> 20
        );
        println!(
            "  max_compute_workgroups_per_dimension {}, max_compute_invocations_per_workgroup {}, workgroup storage {} KiB",
            adapter.max_compute_workgroups_per_dimension,
            adapter.max_compute_invocations_per_workgroup,
            adapter.max_compute_workgroup_storage_size >> 10
        );
    }
    println!("map --backend auto uses: {chosen_label}");
    println!(
        "cpu backend: f64 reference on {} rayon threads",
        rayon::current_num_threads()
    );
    Ok(ExitCode::SUCCESS)
}
