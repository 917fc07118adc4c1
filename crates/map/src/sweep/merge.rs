//! `sweep-merge`: the shards of one sweep combined into the outputs a single run writes.
//! Every shard must belong to the same spec and grid (the spec file's name and `batch` may
//! differ), all N must be there once each, and each must be complete, with exactly its own
//! designs, each row checked as a resumed run checks it.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::changes::Changes;
use super::error::SweepError;
use super::finish::{finish, Finished};
use super::results::{self, Row};
use super::run::RESULTS;
use super::state::{Shard, State};

#[derive(Debug)]
pub struct Merged {
    pub state: State,
    pub rows: Vec<Row>,
    pub finished: Finished,
}

fn fail(message: String) -> SweepError {
    SweepError::Merge { message }
}

fn same_folder(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Merged, SweepError> {
    if dirs.is_empty() {
        return Err(fail("give the shard folders to merge".into()));
    }
    let mut shards: Vec<(PathBuf, State)> = Vec::new();
    for dir in dirs {
        let state = State::read(dir)?.ok_or_else(|| {
            fail(format!(
                "{} has no {}: not a sweep output folder",
                dir.display(),
                State::FILE
            ))
        })?;
        if same_folder(dir, out) {
            return Err(fail(format!(
                "--out {} is one of the shard folders; merge into another folder",
                out.display()
            )));
        }
        shards.push((dir.clone(), state));
    }
    let (first_dir, first) = &shards[0];
    let mut by_index: BTreeMap<u64, &Path> = BTreeMap::new();
    for (dir, state) in &shards {
        let differs = |what: &str| {
            fail(format!(
                "{} and {} are not shards of one sweep: their {what} differ",
                first_dir.display(),
                dir.display()
            ))
        };
        // By value, key by key: shards of one spec saved under two file names still merge.
        let changes = Changes::between(&first.spec, &state.spec);
        let mut changed = changes.table;
        changed.extend(changes.ranking);
        if state.table_hash != first.table_hash && changed.is_empty() {
            changed.push("the table digest".into());
        }
        if !changed.is_empty() {
            return Err(differs(&format!("specs ({})", changed.join("; "))));
        }
        if state.box_mm != first.box_mm || state.dims != first.dims {
            return Err(differs("grids"));
        }
        if state.backend != first.backend {
            return Err(differs("backends (gpu and cpu rows are never mixed)"));
        }
        if state.shard.count != first.shard.count {
            return Err(differs("shard counts"));
        }
        if let Some(other) = by_index.insert(state.shard.index, dir) {
            return Err(fail(format!(
                "{} and {} are both shard {}: duplicate shards",
                other.display(),
                dir.display(),
                state.shard
            )));
        }
    }
    let count = first.shard.count;
    let missing: Vec<String> = (1..=count)
        .filter(|k| !by_index.contains_key(k))
        .map(|k| format!("{k}/{count}"))
        .collect();
    if !missing.is_empty() {
        return Err(fail(format!("missing shard(s) {}", missing.join(", "))));
    }
    let spec = &first.spec;
    let mut rows = Vec::with_capacity(first.designs as usize);
    for (dir, state) in &shards {
        let path = dir.join(RESULTS);
        // A shard's results that cannot be resumed cannot be merged either: its own run must
        // be redone (the reader's advice, --restart, is the sweep's flag, not this command's).
        let loaded = results::read(&path, spec).map_err(|err| match err {
            SweepError::Resume { dir, message } => fail(format!(
                "{dir}: {message}; rerun that shard with `sweep --shard {} --restart` into its \
                 folder",
                state.shard
            )),
            other => other,
        })?;
        let expected = state.shard.size(state.designs);
        let incomplete = || {
            fail(format!(
                "shard {} in {} is incomplete: {} of its {expected} designs done; rerun it with the same --shard and --out to finish it",
                state.shard,
                dir.display(),
                loaded.rows.len()
            ))
        };
        if loaded.discarded_bytes > 0 {
            // A last line without its newline: a run cut short mid-row, or bytes added to a
            // finished file. Either way it is not a row, and the shard's own run redoes it.
            return Err(fail(format!(
                "{} ends with {} bytes that are not a whole row (a line without its newline: \
                 a run cut short, or an edit); {} of shard {}'s {expected} designs are whole \
                 rows before it; rerun it with the same --shard and --out to finish it",
                path.display(),
                loaded.discarded_bytes,
                loaded.rows.len(),
                state.shard,
            )));
        }
        let mut designs: Vec<u64> = loaded.rows.iter().map(|r| r.design).collect();
        designs.sort_unstable();
        if let Some(twice) = designs.windows(2).find(|w| w[0] == w[1]) {
            return Err(fail(format!(
                "{} holds design {} twice",
                path.display(),
                twice[0]
            )));
        }
        if let Some(stray) = designs
            .iter()
            .find(|&&d| !state.shard.contains(d) || d >= state.designs)
        {
            return Err(fail(format!(
                "{} holds design {stray}, which is not in shard {}",
                path.display(),
                state.shard
            )));
        }
        if designs.len() as u64 != expected {
            return Err(incomplete());
        }
        rows.extend(loaded.rows);
    }
    crate::output::create_folder(out).map_err(|err| SweepError::write(out, err))?;
    let into = |message: String| fail(format!("--out {}: {message}", out.display()));
    super::run::refuse_foreign(out).map_err(into)?;
    match State::read(out)? {
        Some(earlier) if earlier.shard != Shard::ALL => {
            return Err(into(format!(
                "it is the folder of shard {}; merge into another folder",
                earlier.shard
            )))
        }
        Some(earlier) if earlier.table_hash != first.table_hash => {
            return Err(into(
                "it holds the results of another sweep; merge into another folder".into(),
            ))
        }
        _ => {}
    }
    let mut adapters: Vec<String> = shards.iter().map(|(_, s)| s.adapter.clone()).collect();
    adapters.sort();
    adapters.dedup();
    let state = State {
        shard: Shard::ALL,
        adapter: adapters.join("; "),
        ..first.clone()
    };
    state.write(out)?;
    results::write_sorted(&out.join(RESULTS), spec, &mut rows)?;
    let finished = finish(out, &state, &rows)?;
    Ok(Merged {
        state,
        rows,
        finished,
    })
}
