//! `deltaspace sweep` and `deltaspace sweep-merge`: a design sweep into its folder, resumed
//! where an earlier run stopped, and the shards of a sharded sweep merged.

use std::path::{Path, PathBuf};

use crate::sweep::{finish, merge, Finished, Row, RunOptions, RunReport, Shard, State, SweepSpec};
use crate::{choose, Accelerator, Backend, Error, MapError, Progress};

/// What to sweep.
#[derive(Debug, Clone)]
pub struct SweepRequest {
    pub spec: PathBuf,
    /// Output folder; default deltaspace-out/sweep-<spec stem> (and shard-K-of-N inside it).
    pub out: Option<PathBuf>,
    pub backend: Backend,
    pub adapter: Option<String>,
    pub restart: bool,
    pub rerank: bool,
    /// "K/N".
    pub shard: Option<String>,
    pub max_designs: u64,
    pub max_batches: Option<u64>,
}

/// What a sweep run did.
pub struct SweepOutcome {
    pub spec: SweepSpec,
    pub out: PathBuf,
    pub shard: Shard,
    pub report: RunReport,
    /// The outputs of a complete, unsharded sweep (best.toml, the plot).
    pub finished: Option<Finished>,
    /// What a person should know (a CPU fallback, resumed rows).
    pub notes: Vec<String>,
}

fn default_out(name: &str) -> PathBuf {
    PathBuf::from("deltaspace-out").join(format!("sweep-{name}"))
}

pub fn run_sweep(
    request: &SweepRequest,
    accelerator: &dyn Accelerator,
    progress: &dyn Progress,
) -> Result<SweepOutcome, Error> {
    if request.max_batches == Some(0) {
        return Err(MapError::bad_parameter("max_batches", 0, "a number of batches >= 1").into());
    }
    let spec = SweepSpec::from_file(&request.spec, request.max_designs)?;
    let shard = request
        .shard
        .as_deref()
        .map(Shard::parse)
        .transpose()?
        .unwrap_or(Shard::ALL);
    let out = request.out.clone().unwrap_or_else(|| {
        let base = default_out(&spec.name);
        if shard == Shard::ALL {
            base
        } else {
            base.join(format!("shard-{}-of-{}", shard.index, shard.count))
        }
    });
    let options = RunOptions {
        out: out.clone(),
        restart: request.restart,
        rerank: request.rerank,
        shard,
        max_batches: request.max_batches,
    };
    let chosen = choose(request.backend, request.adapter.as_deref(), accelerator)?;
    let mut evaluator = chosen.evaluator()?;
    let mut notes = Vec::new();
    if let Some(err) = &chosen.fallback {
        notes.push(format!("{err}"));
        notes.push("using the CPU backend (f64 reference)".into());
    }
    let report = crate::sweep::run(&spec, &options, evaluator.as_mut(), progress)?;
    notes.extend(report.notes.iter().cloned());
    let finished = if report.complete && shard == Shard::ALL {
        Some(finish(&out, &report.state, &report.rows)?)
    } else {
        None
    };
    Ok(SweepOutcome {
        spec,
        out,
        shard,
        report,
        finished,
        notes,
    })
}

/// What a merge produced.
pub struct MergeOutcome {
    pub out: PathBuf,
    pub state: State,
    pub rows: Vec<Row>,
    pub finished: Finished,
}

/// Merges the shard folders `dirs` into `out` (default deltaspace-out/sweep-<spec stem>).
pub fn run_merge(dirs: &[PathBuf], out: Option<&Path>) -> Result<MergeOutcome, Error> {
    let name = dirs
        .first()
        .and_then(|dir| State::read(dir).ok().flatten())
        .map_or("merged".to_string(), |state| state.spec.name);
    let out = out.map_or_else(|| default_out(&name), Path::to_path_buf);
    let merged = merge(dirs, &out)?;
    Ok(MergeOutcome {
        out,
        state: merged.state,
        rows: merged.rows,
        finished: merged.finished,
    })
}
