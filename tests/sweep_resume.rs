//! Design sweeps: a resumed run, sharded runs merged, and the state file give exactly the
//! results of one uninterrupted run.

mod common;

use std::path::Path;

use deltaspace_map::sweep::{merge, Shard};
use deltaspace_map::Backend;

use common::{run, sweep_options as options, sweep_spec as spec, RunOptions, SWEEP_SPEC as SPEC};

fn read(dir: &Path, name: &str) -> Vec<u8> {
    std::fs::read(dir.join(name)).unwrap_or_else(|err| panic!("{name}: {err}"))
}

#[test]
fn a_resumed_run_gives_the_uninterrupted_table() {
    let spec = spec(SPEC).unwrap();
    let whole = tempfile::tempdir().unwrap();
    run(&spec, &options(whole.path(), Backend::Cpu)).unwrap();
    let expected = read(whole.path(), "results.csv");
    // Killed after the first batch, in the middle of appending the second.
    let dir = tempfile::tempdir().unwrap();
    let first = run(
        &spec,
        &RunOptions {
            max_batches: Some(1),
            ..options(dir.path(), Backend::Cpu)
        },
    )
    .unwrap();
    assert!(!first.complete && first.computed == 2);
    let text = String::from_utf8(read(dir.path(), "results.csv")).unwrap();
    let torn = String::from_utf8(expected.clone())
        .unwrap()
        .lines()
        .nth(3)
        .unwrap()[..20]
        .to_string();
    std::fs::write(dir.path().join("results.csv"), format!("{text}{torn}")).unwrap();
    let resumed = run(&spec, &options(dir.path(), Backend::Cpu)).unwrap();
    assert_eq!((resumed.skipped, resumed.computed), (2, 4));
    assert_eq!(resumed.discarded_bytes, 20);
    assert_eq!(read(dir.path(), "results.csv"), expected);
    // Rerunning a complete folder computes nothing.
    let again = run(&spec, &options(dir.path(), Backend::Cpu)).unwrap();
    assert_eq!((again.skipped, again.computed), (6, 0));
    assert_eq!(read(dir.path(), "results.csv"), expected);
    // A changed spec is refused without --restart, and accepted with it.
    let changed = self::spec(&SPEC.replace("step = 12.0", "step = 14.0")).unwrap();
    let refused = run(&changed, &options(dir.path(), Backend::Cpu))
        .unwrap_err()
        .to_string();
    assert!(
        refused.contains("step_mm") && refused.contains("--restart"),
        "{refused}"
    );
    let reranked = self::spec(&SPEC.replace(">= 0.15", ">= 0.2")).unwrap();
    let refused = run(&reranked, &options(dir.path(), Backend::Cpu))
        .unwrap_err()
        .to_string();
    assert!(refused.contains("--rerank"), "{refused}");
    let cpu_with = |restart: bool, rerank: bool| RunOptions {
        restart,
        rerank,
        ..options(dir.path(), Backend::Cpu)
    };
    let kept = run(&reranked, &cpu_with(false, true)).unwrap();
    assert_eq!((kept.skipped, kept.computed), (6, 0));
    let restarted = run(&changed, &cpu_with(true, false)).unwrap();
    assert_eq!((restarted.skipped, restarted.computed), (0, 6));
}

#[test]
fn merged_shards_equal_the_unsharded_run() {
    let spec = spec(SPEC).unwrap();
    let whole = tempfile::tempdir().unwrap();
    let single = run(&spec, &options(whole.path(), Backend::Cpu)).unwrap();
    deltaspace_map::sweep::finish(whole.path(), &single.state, &single.rows).unwrap();
    let root = tempfile::tempdir().unwrap();
    let dirs: Vec<_> = (1..=4)
        .map(|k| root.path().join(format!("shard-{k}")))
        .collect();
    for (k, dir) in dirs.iter().enumerate() {
        let shard = Shard::parse(&format!("{}/4", k + 1)).unwrap();
        let report = run(
            &spec,
            &RunOptions {
                shard,
                ..options(dir, Backend::Cpu)
            },
        )
        .unwrap();
        assert!(report.rows.iter().all(|r| r.design % 4 == k as u64));
    }
    // Incomplete, missing and duplicate shards are refused.
    let out = root.path().join("merged");
    let missing = merge::merge(&dirs[..3], &out).unwrap_err().to_string();
    assert!(missing.contains("missing shard(s) 4/4"), "{missing}");
    let twice = merge::merge(&[dirs[0].clone(), dirs[0].clone()], &out)
        .unwrap_err()
        .to_string();
    assert!(twice.contains("duplicate"), "{twice}");
    let csv = dirs[1].join("results.csv");
    let full = std::fs::read_to_string(&csv).unwrap();
    let cut: String = full.lines().take(1).map(|l| format!("{l}\n")).collect();
    std::fs::write(&csv, cut).unwrap();
    let incomplete = merge::merge(&dirs, &out).unwrap_err().to_string();
    assert!(
        incomplete.contains("incomplete") && incomplete.contains("2/4"),
        "{incomplete}"
    );
    std::fs::write(&csv, full).unwrap();
    let merged = merge::merge(&dirs, &out).unwrap();
    assert_eq!(merged.rows, single.rows);
    for name in [
        "results.csv",
        "best.toml",
        "sweep_cylinder_at_diameter_height_mm.png",
    ] {
        assert_eq!(read(&out, name), read(whole.path(), name), "{name}");
    }
}

/// sweep.json keeps the spec and the box bit for bit (17-digit numbers included), so that a
/// resumed or merged run sees the very numbers of the first.
#[test]
fn the_state_file_keeps_every_number_exactly() {
    let mut spec = spec(SPEC).unwrap();
    spec.params[0].values = vec![380.00000000000006, 0.1 + 0.2, 1.0 / 3.0];
    let state = deltaspace_map::sweep::State {
        format: deltaspace_map::sweep::state::FORMAT,
        table_hash: spec.table_hash(),
        spec_hash: spec.spec_hash(),
        designs: spec.design_count(),
        shard: Shard::ALL,
        box_mm: Some([
            -0.1 * 3721.0,
            372.09999999999997,
            -1.0 / 3.0,
            2.0 / 3.0,
            0.7,
            1e-9,
        ]),
        dims: None,
        samples_per_design: 0,
        backend: "cpu".into(),
        adapter: String::new(),
        spec: spec.clone(),
        exact: String::new(),
    };
    let dir = tempfile::tempdir().unwrap();
    state.write(dir.path()).unwrap();
    let back = deltaspace_map::sweep::State::read(dir.path())
        .unwrap()
        .unwrap();
    assert_eq!(back.spec, spec);
    assert_eq!(back.box_mm, state.box_mm);
    assert_eq!(back.spec.table_hash(), state.table_hash);
}
