//! `deltaspace info`.

use std::process::ExitCode;

use serde_json::json;

use deltaspace_gpu::{can_draw, list_adapters, AdapterSummary, GpuContext};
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
        // Each adapter as listed, with a CPU adapter's SIMD lanes (null for a GPU).
        let adapters: Vec<_> = adapters
            .iter()
            .map(|adapter| {
                let mut value = serde_json::to_value(adapter).unwrap_or_default();
                value["simd_lanes"] = json!(adapter.simd_lanes());
                value
            })
            .collect();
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
        if let Some(line) = simd_line(adapter) {
            println!("  {line}");
        }
    }
    println!("map --backend auto uses: {chosen_label}");
    println!(
        "cpu backend: f64 reference on {} rayon threads",
        rayon::current_num_threads()
    );
    Ok(ExitCode::SUCCESS)
}

/// A CPU adapter's vector width and what it means here (DESIGN §7, "Workgroups as wide as
/// llvmpipe's vector"): where it cannot draw, why; at 256 bits on an AVX-512 host, what 512
/// gives.
fn simd_line(adapter: &AdapterSummary) -> Option<String> {
    let lanes = adapter.simd_lanes()?;
    let head = format!("SIMD vectors of {lanes} f32 lanes ({} bits)", lanes * 32);
    Some(if let Err(err) = can_draw(adapter) {
        // Mesa's cache key leaves the width out: the default folder mixes both widths' code.
        let cache = if std::env::var_os("MESA_SHADER_CACHE_DIR").is_none() {
            "; give this width a shader cache of its own (MESA_SHADER_CACHE_DIR)"
        } else {
            ""
        };
        format!("{head}: {err}{cache}")
    } else if lanes < 16 && AdapterSummary::host_has_avx512() {
        format!(
            "{head}; this host has AVX-512: LP_NATIVE_VECTOR_WIDTH=512 gives 16, which ran \
             summary maps and sweeps 1.5–2× as fast on a Zen 5 host, without figures \
             (PERFORMANCE.md, \"512-bit vectors\")"
        )
    } else {
        head
    })
}
