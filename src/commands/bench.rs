//! `deltaspace bench`: see crates/gpu/src/bench.rs.

use std::process::ExitCode;

use serde_json::json;

use deltaspace_gpu::bench;

use deltaspace_map::Progress;

use super::print_json;
use crate::errors::CommandError;
use crate::progress::Bar;

#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct BenchArgs {
    /// About N³ samples over the igus preset's default box.
    #[arg(long, default_value_t = 256)]
    pub size: u32,
    /// Timed repeats after one warm-up.
    #[arg(long, default_value_t = 5)]
    pub repeats: usize,
    /// Also time the summary-only map with every reachable sample's dynamics at rest for
    /// accelerations up to this, mm/s² (igus masses), beside the kinematics summary map.
    #[arg(long, value_name = "MM_S2")]
    pub accel: Option<f64>,
    /// Leave out the `main` run (the README's main command, `map --robot igus-delta-360`,
    /// end to end in a child process, phase by phase).
    #[arg(long)]
    pub no_main: bool,
    /// Refuse a --size whose estimated peak host memory is over this (MiB): 162 bytes a
    /// sample and 384 MiB for the process (PERFORMANCE.md).
    #[arg(long, default_value_t = 8192)]
    pub max_memory_mib: u64,
    #[arg(long)]
    pub json: bool,
}

/// From here on, freed memory stays with the process and the next allocations reuse it:
/// no block gets its own mapping, and the heap is never trimmed (after main.rs's fixed
/// mmap threshold, which the other commands keep). The bench calls it first, so that its
/// rows time maps run one after another in one process (as its memcpy floor copies warm
/// memory), not the kernel's page faults on fresh memory, which it times apart (the
/// `first_touch` row): on this project's VM a fresh page costs up to 20× a warm
/// one, because the VM hands freed memory back to its host (PERFORMANCE.md).
fn keep_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only changes the allocator's policy for later allocations.
    unsafe {
        libc::mallopt(libc::M_MMAP_MAX, 0);
        libc::mallopt(libc::M_TRIM_THRESHOLD, i32::MAX);
    }
}

/// Refuses, before any work, a `--size` whose estimated peak is over `limit_mib`, naming the
/// largest size that fits.
fn check_memory(size: u32, limit_mib: u64) -> Result<(), CommandError> {
    let limit = limit_mib.saturating_mul(1 << 20);
    let needed = bench::estimated_peak_bytes(size)?;
    if needed <= limit {
        return Ok(());
    }
    // The estimate grows with the size: the largest that fits, by bisection.
    let (mut fits, mut over) = (1, size);
    while over - fits > 1 {
        let mid = (fits + over) / 2;
        if bench::estimated_peak_bytes(mid)? <= limit {
            fits = mid;
        } else {
            over = mid;
        }
    }
    let accepted = if fits >= 2 {
        format!("2 ≤ N ≤ {fits} within the {limit_mib} MiB limit of --max-memory-mib")
    } else {
        format!("none within the {limit_mib} MiB limit of --max-memory-mib")
    };
    Err(CommandError::flag(
        "--size",
        format!(
            "{size} (an estimated peak of {} MiB of host memory)",
            needed.div_ceil(1 << 20)
        ),
        accepted,
    ))
}

pub fn run(args: BenchArgs) -> Result<ExitCode, CommandError> {
    if !(2..=2048).contains(&args.size) {
        return Err(CommandError::flag("--size", args.size, "2 ≤ N ≤ 2048"));
    }
    if !(1..=100).contains(&args.repeats) {
        return Err(CommandError::flag("--repeats", args.repeats, "1 ≤ R ≤ 100"));
    }
    check_memory(args.size, args.max_memory_mib)?;
    keep_freed_memory();
    // On a terminal, and not under --json, a bar counts the rows, then the main runs.
    let bar = Bar::new(!args.json);
    let (grid, rotary_grid, mut runs) = bench::run_igus(args.size, args.repeats, args.accel, &bar)?;
    if !args.no_main {
        // The other rows stand without it: a main command that fails is reported, not fatal.
        match main_run(args.repeats, &bar) {
            Ok(run) => runs.push(run),
            Err(err) => eprintln!("warning: the main row was left out: {err}"),
        }
    }
    let step = grid.step;
    // This process's peak (the main row's map runs in a child of its own) and the estimate.
    let peak_mib = deltaspace_map::peak_rss_mib();
    let estimated_mib = bench::estimated_peak_bytes(args.size)? as f64 / (1u64 << 20) as f64;
    if args.json {
        print_json(&json!({
            "grid": { "dims": grid.dims, "step_mm": step },
            "memory": { "peak_rss_mib": peak_mib, "estimated_peak_mib": estimated_mib },
            "rotary_grid": {
                "robot": bench::ROTARY_PRESET,
                "dims": rotary_grid.dims,
                "step_mm": rotary_grid.step,
            },
            "runs": runs,
        }));
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "igus-delta-360, {}×{}×{} = {} samples (step {step:.3} mm), warm-up + {} runs each; median [min–max]",
        grid.dims[0], grid.dims[1], grid.dims[2], grid.len(), args.repeats
    );
    println!(
        "rotary_summary: {}, {}×{}×{} = {} samples (step {:.3} mm)",
        bench::ROTARY_PRESET,
        rotary_grid.dims[0],
        rotary_grid.dims[1],
        rotary_grid.dims[2],
        rotary_grid.len(),
        rotary_grid.step
    );
    for run in &runs {
        let rate = match run.kind {
            "ceiling" | "cpu_ceiling" => format!("{:.1} GFLOP/s", run.gflops.unwrap_or(0.0)),
            "sweep" => format!(
                "{:.2} designs/s ({:.2} M samples/s)",
                run.designs_per_s.unwrap_or(0.0),
                run.samples_per_s / 1e6
            ),
            _ => format!("{:.2} M samples/s", run.samples_per_s / 1e6),
        };
        let mut extra = match run.roofline_fraction {
            Some(fraction) => format!(
                "  {:.2} of roofline ({:.1} M/s)",
                fraction,
                run.roofline_samples_per_s.unwrap_or(0.0) / 1e6,
            ),
            None => String::new(),
        };
        if let Some(fraction) = run.ceiling_beside_fraction {
            extra += &format!(", {fraction:.2} of the FMA ceiling timed beside it");
        }
        if let Some(vs_cpu) = run.vs_cpu {
            extra += &format!(", {vs_cpu:.2}× the CPU summary map");
        }
        if let Some(flops) = run.flops_per_sample {
            extra += &format!(", {flops:.1} flops/sample");
        }
        if let (Some(evaluated), Some(fraction)) = (run.evaluated_per_s, run.evaluated_fraction) {
            extra += &format!(
                ", {:.2} M evaluated/s ({:.3} evaluated)",
                evaluated / 1e6,
                fraction
            );
        }
        if let (Some(ratio), Some(delta)) =
            (run.vs_linear_per_evaluated, run.roofline_fraction_vs_linear)
        {
            extra += &format!(
                ", {ratio:.2}× the linear summary per evaluated sample, roofline fraction {delta:+.3} vs linear"
            );
        }
        if let (Some(ratio), Some(accel)) = (run.time_vs_summary, run.accel_mm_s2) {
            extra += &format!(", {ratio:.2}× the summary's time (|a| ≤ {accel} mm/s²)");
        }
        let kind = match (run.shape, run.op) {
            (Some(shape), _) => format!("floor({shape})"),
            (None, Some(op)) => format!("{}({op})", run.kind),
            (None, None) => run.kind.to_string(),
        };
        if let Some(fraction) = run.memcpy_fraction {
            extra += &format!(", {fraction:.2} of memcpy");
        }
        match (run.readback_s, run.readback_memcpy_fraction) {
            (Some(readback), Some(fraction)) => {
                extra += &format!(", readback {readback:.4} s at {fraction:.2} of memcpy bandwidth")
            }
            (None, Some(fraction)) => extra += &format!(", {fraction:.2} of memcpy bandwidth"),
            _ => {}
        }
        match (run.gbytes_per_s, run.kind) {
            (Some(gbytes), "first_touch") => extra += &format!(", {gbytes:.1} GB/s of fresh pages"),
            (Some(gbytes), _) => extra += &format!(", {gbytes:.1} GB/s read + write"),
            _ => {}
        }
        println!(
            "{kind:21} {:32} {:7} {:.4} s [{:.4}–{:.4}]  {rate}{extra}",
            run.adapter, run.backend, run.median_s, run.min_s, run.max_s
        );
        if let Some(phases) = &run.phases {
            let phases: Vec<String> = phases
                .iter()
                .map(|phase| format!("{} {:.3} s", phase.name, phase.seconds))
                .collect();
            println!("{:21} phases: {}", "", phases.join(", "));
        }
    }
    if let Some(peak) = peak_mib {
        println!("memory: peak {peak:.0} MiB resident (estimated: {estimated_mib:.0} MiB)");
    }
    Ok(ExitCode::SUCCESS)
}

/// The README's main command, `deltaspace map --robot igus-delta-360`, end to end: this very
/// executable run as a child process into a temporary folder, after one warm-up, `repeats`
/// times; the row's time is the child's wall time and its phases are those that the median
/// run's summary.json records.
fn main_run(repeats: usize, progress: &dyn Progress) -> Result<bench::BenchRun, CommandError> {
    progress.start("bench: the main command", "runs", repeats as u64 + 1);
    let run = main_runs(repeats, progress);
    progress.finish();
    run
}

/// Whether the map folder `out` holds a PNG.
fn drew_figures(out: &std::path::Path) -> bool {
    std::fs::read_dir(out).is_ok_and(|entries| {
        entries
            .flatten()
            .any(|entry| entry.path().extension().is_some_and(|ext| ext == "png"))
    })
}

fn main_runs(repeats: usize, progress: &dyn Progress) -> Result<bench::BenchRun, CommandError> {
    let failed = |what: &str, message: String| {
        CommandError::from(deltaspace_map::Error::Io {
            path: format!("bench main: {what}"),
            message,
        })
    };
    let exe = std::env::current_exe().map_err(|err| failed("this executable", err.to_string()))?;
    let dir = tempfile::tempdir().map_err(|err| failed("a temporary folder", err.to_string()))?;
    let mut runs = Vec::new();
    for run in 0..=repeats {
        // A fresh folder each run, as a newcomer's first run has: replacing the previous
        // run's map would add its removal to the time.
        let out = dir.path().join(format!("igus-delta-360-{run}"));
        let started = std::time::Instant::now();
        let child = std::process::Command::new(&exe)
            .args(["map", "--robot", "igus-delta-360", "--out"])
            .arg(&out)
            .stdout(std::process::Stdio::null())
            .output()
            .map_err(|err| failed("map --robot igus-delta-360", err.to_string()))?;
        let seconds = started.elapsed().as_secs_f64();
        if !child.status.success() {
            return Err(failed(
                "map --robot igus-delta-360",
                String::from_utf8_lossy(&child.stderr)
                    .trim()
                    .trim_start_matches("error: ")
                    .to_string(),
            ));
        }
        let summary = deltaspace_map::load_map_summary(&out)?;
        if run == 0 && !drew_figures(&out) {
            // An adapter that computes but cannot draw (llvmpipe at 512 bits): the row then
            // times the map without its figures, and says so.
            let said = String::from_utf8_lossy(&child.stderr);
            let why = said
                .lines()
                .find(|line| line.contains("figures"))
                .unwrap_or("");
            eprintln!(
                "note: bench: the main command drew no figures on this adapter, so its row \
                 leaves them out ({})",
                why.trim().trim_start_matches("note: ")
            );
        }
        // Outside the timed window.
        let _ = std::fs::remove_dir_all(&out);
        runs.push((seconds, summary));
        progress.set(runs.len() as u64);
    }
    // The warm-up brings the executable and the driver into the page cache.
    let mut timed: Vec<_> = runs.into_iter().skip(1).collect();
    timed.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut times: Vec<f64> = timed.iter().map(|(seconds, _)| *seconds).collect();
    let (median_s, min_s, max_s) = bench::stats(&mut times);
    let (_, summary) = &timed[timed.len() / 2];
    Ok(bench::BenchRun {
        min_s,
        max_s,
        median_s,
        samples_per_s: summary.samples as f64 / median_s,
        phases: Some(summary.run.phases.clone()),
        ..bench::BenchRun::new("main", &summary.adapter, &summary.backend, summary.samples)
    })
}
