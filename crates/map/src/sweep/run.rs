//! Running a sweep into an output folder: check the folder's state, find the common grid,
//! skip the designs already done, evaluate the rest batch by batch and append each batch.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::bounds::common_box;
use super::changes::Changes;
use super::error::SweepError;
use super::fields;
use super::results::{self, Row};
use super::spec::SweepSpec;
use super::state::{Shard, State, FORMAT};
use crate::contract::MapDynamics;
use crate::reduce;
use crate::summary::DynamicsSummary;
use crate::{Evaluator, Progress};
use deltaspace_model::GridSpec;
use deltaspace_model::Model;

pub const RESULTS: &str = "results.csv";

/// How to run a sweep.
#[derive(Debug, Clone)]
pub struct RunOptions {
    pub out: PathBuf,
    /// Discard the folder's earlier results.
    pub restart: bool,
    /// Keep earlier rows although the objective, constraints or plot changed.
    pub rerank: bool,
    pub shard: Shard,
    /// Stop after this many batches (the rest is done by a later run).
    pub max_batches: Option<u64>,
}

/// What a run did.
#[derive(Debug, Clone)]
pub struct RunReport {
    pub state: State,
    /// This shard's rows so far, sorted by design.
    pub rows: Vec<Row>,
    /// Designs found already done in the folder.
    pub skipped: u64,
    pub computed: u64,
    /// Bytes of a torn last row (a killed run) that were cut off results.csv.
    pub discarded_bytes: u64,
    /// Wall time of the grid set-up and the batches, s.
    pub seconds: f64,
    /// Every design of the shard is done.
    pub complete: bool,
    /// What a person should know about this run (resumed rows, a torn row cut off, another
    /// adapter than the earlier rows').
    pub notes: Vec<String>,
}

impl RunReport {
    /// Designs computed per second of wall time (0 when none was computed).
    pub fn designs_per_s(&self) -> f64 {
        if self.computed > 0 && self.seconds > 0.0 {
            self.computed as f64 / self.seconds
        } else {
            0.0
        }
    }
}

/// Files a sweep writes into its folder (what `--restart` removes).
fn owned_files(dir: &Path) -> Vec<PathBuf> {
    let mut files = vec![
        dir.join(RESULTS),
        dir.join(State::FILE),
        dir.join(super::finish::BEST),
    ];
    if let Ok(entries) = std::fs::read_dir(dir) {
        for entry in entries.flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            if name.starts_with("sweep_") && name.ends_with(".png") {
                files.push(entry.path());
            }
        }
    }
    files
}

/// Refuses `dir` when it holds a file a sweep writes ([`owned_files`]) but no sweep.json: a
/// folder of someone's own files, which a sweep (or its `--restart`) would overwrite.
pub(super) fn refuse_foreign(dir: &Path) -> Result<(), String> {
    if dir.join(State::FILE).symlink_metadata().is_ok() {
        return Ok(());
    }
    match owned_files(dir)
        .into_iter()
        .find(|file| file.symlink_metadata().is_ok())
    {
        Some(file) => Err(format!(
            "{} exists but {} does not: not a folder a sweep wrote (give a new or empty folder)",
            file.file_name().unwrap_or_default().to_string_lossy(),
            State::FILE
        )),
        None => Ok(()),
    }
}

/// Why the folder's earlier run cannot be continued with this spec, if it cannot; else what
/// a person should know about the difference (a renamed spec). The specs are compared key
/// by key (see [`Changes`]), so a refusal names what changed; the spec file's name and
/// `batch` change no row and no ranking, and a comment or `341` written as `341.0` is not a
/// change at all (the spec is compared as read, not as written).
fn compare(
    previous: &State,
    spec: &SweepSpec,
    options: &RunOptions,
    backend: &str,
) -> Result<Vec<String>, String> {
    let changes = Changes::between(&previous.spec, spec);
    if !changes.table.is_empty() || previous.table_hash != spec.table_hash() {
        let what = if changes.table.is_empty() {
            "the table digest".to_string()
        } else {
            changes.table.join("; ")
        };
        return Err(format!(
            "the spec changed since the earlier run in this folder ({what}), so its rows are \
             not this sweep's"
        ));
    }
    if previous.shard != options.shard {
        return Err(format!(
            "the earlier run here was shard {}, this is shard {}",
            previous.shard, options.shard
        ));
    }
    if previous.backend != backend {
        return Err(format!(
            "the earlier rows were computed on the {} backend, this run uses {backend}; the \
             two are never mixed in one table",
            previous.backend
        ));
    }
    if !changes.ranking.is_empty() && !options.rerank {
        return Err(format!(
            "the ranking changed since the earlier run ({}); its rows are still valid: rerun \
             with --rerank to keep them and rank them anew",
            changes.ranking.join("; ")
        ));
    }
    let mut notes = Vec::new();
    if let Some((before, after)) = &changes.name {
        notes.push(format!(
            "the spec is now named {after} (the earlier run here was {before}); the rows are \
             the same, best.toml takes the new name"
        ));
    }
    Ok(notes)
}

/// Runs `spec` into `options.out` on `backend`, reporting the designs done to `progress`.
pub fn run(
    spec: &SweepSpec,
    options: &RunOptions,
    backend: &mut dyn Evaluator,
    progress: &dyn Progress,
) -> Result<RunReport, SweepError> {
    let dir = &options.out;
    let refuse = |message: String| SweepError::Resume {
        dir: dir.display().to_string(),
        message,
    };
    crate::output::create_folder(dir).map_err(|err| SweepError::write(dir, err))?;
    refuse_foreign(dir).map_err(refuse)?;
    if options.restart {
        for file in owned_files(dir) {
            match std::fs::remove_file(&file) {
                Ok(()) => {}
                Err(err) if err.kind() == std::io::ErrorKind::NotFound => {}
                Err(err) => return Err(SweepError::write(&file, err)),
            }
        }
    }
    let mut notes = Vec::new();
    let previous = State::read(dir)?;
    let results_path = dir.join(RESULTS);
    if let Some(previous) = &previous {
        notes.extend(compare(previous, spec, options, backend.backend_name()).map_err(refuse)?);
    }
    if let Some(previous) = previous.as_ref().filter(|p| p.adapter != backend.adapter()) {
        notes.push(format!(
            "the earlier rows here were computed on {}, the new ones on {}",
            previous.adapter,
            backend.adapter()
        ));
    }
    let dynamics = spec.dynamics()?;
    let start = Instant::now();
    let total = spec.design_count();
    let models: Vec<Result<Model, String>> = (0..total)
        .map(|design| Model::new(&spec.design_geometry(design)).map_err(|err| err.to_string()))
        .collect();
    let box_mm = match (&previous, spec.box_mm) {
        (Some(previous), _) => previous.box_mm,
        (None, Some(bounds)) => Some(bounds),
        (None, None) => {
            let valid: Vec<&Model> = models.iter().filter_map(|m| m.as_ref().ok()).collect();
            common_box(&valid, spec.step_mm)
        }
    };
    let grid = box_mm
        .map(|bounds| GridSpec::from_box(bounds, spec.step_mm))
        .transpose()?;
    let state = State {
        format: FORMAT,
        table_hash: spec.table_hash(),
        spec_hash: spec.spec_hash(),
        designs: total,
        shard: options.shard,
        box_mm: grid.map(|g| g.bounds()).or(box_mm),
        dims: grid.map(|g| g.dims),
        samples_per_design: grid.map_or(0, |g| g.len()),
        backend: backend.backend_name().to_string(),
        adapter: backend.adapter(),
        spec: spec.clone(),
        exact: String::new(),
    };
    state.write(dir)?;
    let loaded = results::load(&results_path, spec)?;
    if !loaded.has_header {
        results::create(&results_path, spec)?;
    }
    let mut done = BTreeSet::new();
    for row in &loaded.rows {
        if !options.shard.contains(row.design) || row.design >= total || !done.insert(row.design) {
            return Err(refuse(format!(
                "{RESULTS} holds design {} twice or outside shard {}",
                row.design, options.shard
            )));
        }
    }
    let skipped = done.len() as u64;
    let pending: Vec<u64> = options
        .shard
        .designs(total)
        .filter(|design| !done.contains(design))
        .collect();
    if loaded.discarded_bytes > 0 {
        notes.push(format!(
            "cut a torn last row ({} bytes) off {} — the batch in flight when the earlier run stopped",
            loaded.discarded_bytes,
            results_path.display()
        ));
    }
    if skipped > 0 {
        notes.push(format!(
            "resuming: skipping {skipped} designs already done in {}; {} to compute",
            results_path.display(),
            pending.len()
        ));
    }
    let batch = spec.batch.unwrap_or_else(|| {
        grid.map_or(64, |g| {
            (backend.design_batch_samples() / g.len().max(1)).clamp(1, 4096)
        })
    });
    // Even batches: 169 designs at 42 a batch run as 43 + 42 + 42 + 42, not 4 × 42 + 1.
    let batches = (pending.len() as u64).div_ceil(batch).max(1);
    let batch = (pending.len() as u64).div_ceil(batches).max(1);
    progress.start(
        &format!("{} sweep", backend.backend_name()),
        "designs",
        pending.len() as u64,
    );
    let mut rows = loaded.rows;
    let mut computed = 0;
    for (number, designs) in pending.chunks(batch as usize).enumerate() {
        if options
            .max_batches
            .is_some_and(|limit| number as u64 >= limit)
        {
            break;
        }
        let batch_rows =
            match evaluate_batch(spec, &models, designs, grid.as_ref(), dynamics, backend) {
                Ok(rows) => rows,
                Err(err) => {
                    progress.finish();
                    return Err(err);
                }
            };
        results::append(&results_path, spec, &batch_rows)?;
        computed += batch_rows.len() as u64;
        rows.extend(batch_rows);
        progress.set(computed);
    }
    progress.finish();
    let seconds = start.elapsed().as_secs_f64();
    let complete = skipped + computed == options.shard.size(total);
    if complete {
        results::write_sorted(&results_path, spec, &mut rows)?;
    } else {
        rows.sort_by_key(|row| row.design);
    }
    Ok(RunReport {
        state,
        rows,
        skipped,
        computed,
        discarded_bytes: loaded.discarded_bytes,
        seconds,
        complete,
        notes,
    })
}

/// The rows of one batch: the valid designs evaluated together (with the spec's
/// `dynamics`, the same for every design), the others with their error.
fn evaluate_batch(
    spec: &SweepSpec,
    models: &[Result<Model, String>],
    designs: &[u64],
    grid: Option<&GridSpec>,
    dynamics: Option<MapDynamics>,
    backend: &mut dyn Evaluator,
) -> Result<Vec<Row>, SweepError> {
    let valid: Vec<&Model> = designs
        .iter()
        .filter_map(|&d| models[d as usize].as_ref().ok())
        .collect();
    let mut layers = match (grid, valid.is_empty()) {
        (Some(grid), false) => {
            backend.evaluate_designs(&valid, grid, spec.thresholds(), dynamics)?
        }
        _ => Vec::new(),
    }
    .into_iter();
    designs
        .iter()
        .map(|&design| {
            let values = spec.design_values(design);
            let (error, fields) = match (&models[design as usize], grid) {
                (Err(message), _) => (Some(message.clone()), None),
                (Ok(_), None) => (
                    Some("no design of the sweep reaches any point, so there is no grid".into()),
                    None,
                ),
                (Ok(_), Some(grid)) => {
                    let stats = layers.next().expect("one result per valid design");
                    let reductions =
                        reduce(&stats, grid, spec.thresholds(), spec.cylinder_diameter_mm);
                    let dynamics = dynamics
                        .as_ref()
                        .map(|request| DynamicsSummary::over(&stats, request));
                    (None, Some(fields::values(&reductions, dynamics.as_ref())))
                }
            };
            Ok(Row {
                design,
                values,
                error,
                fields,
            })
        })
        .collect()
}
