//! `deltaspace sweep` and `deltaspace sweep-merge`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use serde_json::json;

use deltaspace_map::jobs::{run_merge, run_sweep, SweepRequest};
use deltaspace_map::sweep::{
    fields, finish, params, rank, Finished, Row, State, DEFAULT_MAX_DESIGNS, RESULTS,
};
use deltaspace_map::Backend;

use super::print_json;
use crate::args::{parse_backend, AdapterArg};
use crate::errors::CommandError;
use crate::progress::Bar;

const AFTER_HELP: &str = "\
Spec (TOML): robot = PRESET or FILE; step = MM; optional box = [x0, x1, y0, y1, z0, z1], \
cylinder_diameter = MM, near_type1, near_type2, batch = DESIGNS, accel_mm_s2 = MM/S² and \
payload_kg = KG (map --accel and --payload for every design, with the base robot's [masses]: \
the dynamics.* fields); [params] FIELD = [v, ...] or \
{ start, stop, step } (the Cartesian product; fields: base_radius, effector_radius, rod_length, \
rail_angle_deg, azimuths_deg[0..2], stroke_min, stroke_max, ball_joint_cone_deg); [objective] \
maximise = \"FIELD\" or minimise = \"FIELD\" (optionally then_maximise / then_minimise); \
[constraints] FIELD = \">= 0.2\"; optional [plot] x, y. FIELD is a path in map's summary.json, \
e.g. cylinder_at_diameter.height_mm, cylinder.diameter_mm, volume_l, gci, dynamics.worst_max. See \
examples/sweep-igus.toml.

The spec is read up to 1 MiB (a larger file is refused).

Outputs in --out: results.csv (one row per design: its parameters, error, every summary field, \
and row_digest, a digest of the row), sweep.json (the normalised spec and the common grid), \
best.toml (a robot file --robot accepts), sweep_<objective>.png. Rerunning with the same --out \
skips the designs already done, after checking each row's swept values against the design list \
and its row_digest against its cells; a spec whose rows or ranking changed is refused, naming \
the keys that changed, unless --restart (or --rerank, when only the objective, constraints or \
plot changed). The spec's file name, batch, comments and number formatting (341 or 341.0) do \
not count as changes. --shard K/N computes part K of N; combine the parts with sweep-merge.";

#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
#[command(after_help = AFTER_HELP)]
pub struct SweepArgs {
    /// The sweep spec (TOML).
    #[arg(long)]
    pub spec: PathBuf,
    /// Output folder [default: deltaspace-out/sweep-<spec stem>, and shard-K-of-N inside it
    /// with --shard].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Where the designs are evaluated: auto, gpu, cpu.
    #[arg(long, default_value = "auto", value_parser = parse_backend)]
    pub backend: Backend,
    #[command(flatten)]
    pub adapter: AdapterArg,
    /// Print the best design and its summary as JSON (also quiets the progress bar).
    #[arg(long)]
    pub json: bool,
    /// Discard the results already in --out and start again.
    #[arg(long)]
    pub restart: bool,
    /// Keep the rows already in --out although [objective], [constraints] or [plot] changed.
    #[arg(long)]
    pub rerank: bool,
    /// Compute only part K of N (1-based): design i belongs to part (i mod N) + 1.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Refuse, before any work, a spec with more designs than this.
    #[arg(long, default_value_t = DEFAULT_MAX_DESIGNS)]
    pub max_designs: u64,
    /// Stop after this many batches; a later run with the same --out continues.
    #[arg(long)]
    pub max_batches: Option<u64>,
}

#[derive(Debug, clap::Args)]
pub struct SweepMergeArgs {
    /// The output folders of the shards (each holding sweep.json and results.csv).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Output folder [default: deltaspace-out/sweep-<spec stem>].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the best design and its summary as JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: SweepArgs) -> Result<ExitCode, CommandError> {
    let request = SweepRequest {
        spec: args.spec.clone(),
        out: args.out.clone(),
        backend: args.backend,
        adapter: args.adapter.adapter.clone(),
        restart: args.restart,
        rerank: args.rerank,
        shard: args.shard.clone(),
        max_designs: args.max_designs,
        max_batches: args.max_batches,
    };
    let outcome = run_sweep(&request, &deltaspace_gpu::Wgpu, &Bar::new(!args.json))?;
    for note in &outcome.notes {
        eprintln!("note: {note}");
    }
    let (spec, out, shard, report) = (&outcome.spec, &outcome.out, outcome.shard, &outcome.report);
    let state = &report.state;
    let counts = json!({
        "out": out,
        "shard": shard.to_string(),
        "shard_designs": shard.size(state.designs),
        "skipped": report.skipped,
        "computed": report.computed,
        "complete": report.complete,
        "seconds": report.seconds,
        "designs_per_s": report.designs_per_s(),
    });
    if !args.json {
        println!(
            "{}: {} designs ({}) on {} ({}); grid {} at {} mm, box_mm {}",
            spec.name,
            state.designs,
            spec.params
                .iter()
                .map(|p| format!("{} × {}", p.name, p.values.len()))
                .collect::<Vec<_>>()
                .join(", "),
            state.backend,
            state.adapter,
            state
                .dims
                .map_or("none".into(), |d| format!("{}×{}×{}", d[0], d[1], d[2])),
            spec.step_mm,
            json!(state.box_mm),
        );
        println!(
            "computed {} designs in {:.2} s ({:.1} designs/s){}",
            report.computed,
            report.seconds,
            report.designs_per_s(),
            if report.skipped > 0 {
                format!("; {} were already done", report.skipped)
            } else {
                String::new()
            }
        );
    }
    if !report.complete {
        let done = report.skipped + report.computed;
        if args.json {
            print_json(&counts);
        } else {
            println!(
                "stopped after {} batch(es): {done} of {} designs done in {}; rerun the same command to continue",
                args.max_batches.unwrap_or(0),
                shard.size(state.designs),
                out.display()
            );
        }
        return Ok(ExitCode::SUCCESS);
    }
    let Some(finished) = &outcome.finished else {
        if args.json {
            print_json(&counts);
        } else {
            println!(
                "shard {shard} complete in {}; when every shard is done: deltaspace sweep-merge <the {} shard folders> --out DIR",
                out.display(),
                shard.count
            );
        }
        return Ok(ExitCode::SUCCESS);
    };
    report_outputs(out, state, &report.rows, finished, args.json, counts);
    Ok(ExitCode::SUCCESS)
}

pub fn run_merge_command(args: SweepMergeArgs) -> Result<ExitCode, CommandError> {
    let merged = run_merge(&args.dirs, args.out.as_deref())?;
    if !args.json {
        println!(
            "merged {} shards of {}: {} designs",
            merged.state.spec.name,
            args.dirs.len(),
            merged.rows.len()
        );
    }
    let counts = json!({ "out": merged.out, "merged_shards": args.dirs.len() });
    report_outputs(
        &merged.out,
        &merged.state,
        &merged.rows,
        &merged.finished,
        args.json,
        counts,
    );
    Ok(ExitCode::SUCCESS)
}

fn report_outputs(
    out: &Path,
    state: &State,
    rows: &[Row],
    finished: &Finished,
    as_json: bool,
    extra: serde_json::Value,
) {
    if as_json {
        let value = finish::json(state, finished, extra);
        print_json(&value);
        return;
    }
    let spec = &state.spec;
    let mut written = vec![out.join(RESULTS)];
    written.extend(finished.best_file.clone());
    written.extend(finished.plot_file.clone());
    for path in &written {
        println!("wrote {}", path.display());
    }
    println!(
        "{} of {} designs feasible ({} invalid); objective: {}",
        finished.feasible,
        rows.len(),
        finished.errors,
        spec.objective.describe()
    );
    let Some(best) = &finished.best else {
        let failing: Vec<String> = spec.constraints.iter().map(|c| c.describe()).collect();
        if failing.is_empty() {
            println!(
                "no design is feasible: none has a value of {}",
                spec.objective.field
            );
        } else {
            println!(
                "no design is feasible: none has a value of {} and satisfies {}",
                spec.objective.field,
                failing.join(", ")
            );
        }
        return;
    };
    let params = |row: &Row| {
        spec.params
            .iter()
            .zip(&row.values)
            .map(|(p, v)| format!("{} = {v} {}", p.name, params::unit(&p.name)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    // The objective, then the tie-break and the constrained fields: why a row ranks where it does.
    let mut shown = vec![spec.objective.field.as_str()];
    shown.extend(
        spec.objective
            .then
            .as_ref()
            .map(|(field, _)| field.as_str()),
    );
    for constraint in &spec.constraints {
        if !shown.contains(&constraint.field.as_str()) {
            shown.push(&constraint.field);
        }
    }
    let explain = |row: &Row, paths: &[&str]| {
        paths
            .iter()
            .map(|path| format!("{path} = {}", show(row, path)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    println!(
        "best: design {} ({}): {}",
        best.row.design,
        params(&best.row),
        explain(&best.row, &shown)
    );
    let summary = [
        "volume_l",
        "max_disc_diameter_mm",
        "cylinder.diameter_mm",
        "cylinder.height_mm",
        "near_type1",
        "near_type2",
    ];
    println!("  its summary: {}", explain(&best.row, &summary));
    let ranked = rank::ranking(rows, &spec.objective, &spec.constraints);
    for row in ranked.iter().skip(1).take(3).map(|&i| &rows[i]) {
        println!(
            "  runner-up: design {} ({}): {}",
            row.design,
            params(row),
            explain(row, &shown)
        );
    }
    println!(
        "check the best row: {}",
        finish::map_command(state, &out.join("best.toml").display().to_string())
    );
}

/// A field of `row` for a person: counts whole, mm to 0.1, litres to 0.001, ratios to 0.0001.
fn show(row: &Row, path: &str) -> String {
    let Some(index) = fields::index(path) else {
        return "—".into();
    };
    let field = &fields::FIELDS[index];
    match row
        .fields
        .as_ref()
        .and_then(|values| values.get(index).copied().flatten())
    {
        None => "none".into(),
        Some(v) if field.count => format!("{v}"),
        Some(v) => match field.unit {
            "mm" => format!("{v:.1} mm"),
            "L" => format!("{v:.3} L"),
            "N" => format!("{v:.1} N"),
            "mm/s²" => format!("{v:.0} mm/s²"),
            _ => format!("{v:.4}"),
        },
    }
}
