//! Design sweeps: a resumed run, sharded runs merged, and the state file give exactly the
//! results of one uninterrupted run.

mod common;

use std::path::Path;

use deltaspace_map::sweep::{merge, Shard, SweepSpec};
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
        refused.contains("step: 12.0 → 14.0") && refused.contains("--restart"),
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
    // Bytes after the last whole row (here not even UTF-8) are named as such, not as a shard
    // short of designs.
    let mut torn = full.clone().into_bytes();
    torn.extend([0xff, 0xfe]);
    std::fs::write(&csv, torn).unwrap();
    let tail = merge::merge(&dirs, &out).unwrap_err().to_string();
    assert!(
        tail.contains("ends with 2 bytes that are not a whole row") && tail.contains("2/4"),
        "{tail}"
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

/// The spec of `text` as if read from a file with stem `name`.
fn named(text: &str, name: &str) -> SweepSpec {
    SweepSpec::from_toml_str(text, "spec.toml", name, Path::new("."), 100_000).unwrap()
}

/// A folder with the first batch (2 designs) of `spec` done.
fn first_batch(spec: &SweepSpec) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let options = RunOptions {
        max_batches: Some(1),
        ..options(dir.path(), Backend::Cpu)
    };
    assert_eq!(run(spec, &options).unwrap().computed, 2);
    dir
}

/// Line `line` (0 = the header) of results.csv with cell `column` replaced by `value`.
fn edit_cell(dir: &Path, line: usize, column: &str, value: &str) {
    let path = dir.join("results.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let at = lines[0].split(',').position(|c| c == column).unwrap();
    let mut cells: Vec<String> = lines[line].split(',').map(str::to_string).collect();
    assert_ne!(cells[at], value, "the edit must change the cell");
    cells[at] = value.to_string();
    lines[line] = cells.join(",");
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
}

/// Hardening item 5: a row whose swept value is not the design list's (rod_length 999), and
/// a row whose `reachable` was altered, were resumed as if computed; both are refused, and
/// the message says which line, which design and what is wrong.
#[test]
fn an_edited_row_is_refused_with_what_is_wrong() {
    let spec = spec(SPEC).unwrap();
    let dir = first_batch(&spec);
    edit_cell(dir.path(), 1, "rod_length", "999");
    let refused = run(&spec, &options(dir.path(), Backend::Cpu))
        .unwrap_err()
        .to_string();
    for part in [
        "results.csv: line 2: design 0",
        "design 0 has rod_length = 999",
        "design 0 of this spec has rod_length = 380",
        "--restart",
    ] {
        assert!(refused.contains(part), "{part}: {refused}");
    }

    let dir = first_batch(&spec);
    let csv = std::fs::read_to_string(dir.path().join("results.csv")).unwrap();
    let reachable = common::parse_csv(&csv).1[1][4].clone();
    let altered = (reachable.parse::<u64>().unwrap() + 1000).to_string();
    edit_cell(dir.path(), 2, "reachable", &altered);
    let refused = run(&spec, &options(dir.path(), Backend::Cpu))
        .unwrap_err()
        .to_string();
    for part in ["results.csv: line 3: design 1", "row_digest", "reachable"] {
        assert!(refused.contains(part), "{part}: {refused}");
    }
    // The same check guards sweep-merge.
    let merged = merge::merge(&[dir.path().to_path_buf()], &dir.path().join("merged"))
        .unwrap_err()
        .to_string();
    assert!(merged.contains("row_digest"), "{merged}");
    // It names sweep's flag as sweep's: sweep-merge has no --restart of its own.
    assert!(
        merged.contains("rerun that shard with `sweep --shard 1/1 --restart`"),
        "{merged}"
    );
    assert!(!merged.contains("rerun with --restart"), "{merged}");
    // Untouched, the folder resumes.
    let dir = first_batch(&spec);
    let resumed = run(&spec, &options(dir.path(), Backend::Cpu)).unwrap();
    assert_eq!((resumed.skipped, resumed.computed), (2, 4));
}

/// Hardening item 5, the layout that failed: a spec whose only change was `batch`, a comment
/// or `341` written as `341.0` resumed when edited in place, but was refused, blamed on
/// "[objective], [constraints] or [plot]", when saved under another file name (the file's
/// stem, the sweep's name, was part of the digest the refusal compared). Each resumes now,
/// in place and renamed, to the table of one uninterrupted run.
#[test]
fn a_spec_changed_only_in_batch_a_comment_or_a_number_format_resumes() {
    let base = SPEC.replace("cylinder_diameter = 250.0", "cylinder_diameter = 341");
    let whole = tempfile::tempdir().unwrap();
    run(&named(&base, "test"), &options(whole.path(), Backend::Cpu)).unwrap();
    let expected = read(whole.path(), "results.csv");
    let variants = [
        ("batch", base.replace("batch = 2", "batch = 3")),
        ("comment", format!("# tried again on Monday\n{base}")),
        ("341.0", base.replace("= 341", "= 341.0")),
    ];
    for (what, text) in &variants {
        assert_ne!(text, &base);
        for name in ["test", "test-edited"] {
            let dir = first_batch(&named(&base, "test"));
            let resumed = run(&named(text, name), &options(dir.path(), Backend::Cpu))
                .unwrap_or_else(|err| panic!("{what}, named {name}: {err}"));
            assert_eq!(
                (resumed.skipped, resumed.computed),
                (2, 4),
                "{what}, {name}"
            );
            assert_eq!(read(dir.path(), "results.csv"), expected, "{what}, {name}");
            let renamed = resumed
                .notes
                .iter()
                .any(|n| n.contains("now named test-edited"));
            assert_eq!(
                renamed,
                name != "test",
                "{what}, {name}: {:?}",
                resumed.notes
            );
        }
    }
}

/// Hardening item 5: a refused spec names the keys that changed, with their values before
/// and after, instead of a fixed list of sections.
#[test]
fn a_refused_spec_names_what_changed() {
    let spec = spec(SPEC).unwrap();
    let dir = first_batch(&spec);
    let changed = self::spec(
        &SPEC
            .replace("step = 12.0", "step = 14.0")
            .replace("[380, 420]", "[380, 400]"),
    )
    .unwrap();
    let refused = run(&changed, &options(dir.path(), Backend::Cpu))
        .unwrap_err()
        .to_string();
    for part in [
        "step: 12.0 → 14.0",
        "[params] rod_length: [380.0,420.0] → [380.0,400.0]",
    ] {
        assert!(refused.contains(part), "{part}: {refused}");
    }
    assert!(!refused.contains("base_radius"), "{refused}");
    let robot = self::spec(&SPEC.replace("[params]", "[params]\nstroke_max = [146.8]")).unwrap();
    let refused = run(&robot, &options(dir.path(), Backend::Cpu))
        .unwrap_err()
        .to_string();
    assert!(
        refused.contains("[params]: rod_length, base_radius → stroke_max, rod_length, base_radius"),
        "{refused}"
    );
    let ranking = [
        (
            SPEC.replace(">= 0.15", ">= 0.2"),
            "[constraints]: gci >= 0.15 → gci >= 0.2",
        ),
        (
            SPEC.replace("then_maximise = \"gci\"", "then_minimise = \"gci\""),
            "[objective]: maximise cylinder_at_diameter.height_mm (ties: maximise gci) → \
             maximise cylinder_at_diameter.height_mm (ties: minimise gci)",
        ),
        (
            format!("{SPEC}[plot]\nx = \"base_radius\"\n"),
            "[plot]: none → {\"x\":\"base_radius\",\"y\":null}",
        ),
    ];
    for (text, part) in ranking {
        let refused = run(
            &self::spec(&text).unwrap(),
            &options(dir.path(), Backend::Cpu),
        )
        .unwrap_err()
        .to_string();
        assert!(
            refused.contains(part) && refused.contains("--rerank"),
            "{part}: {refused}"
        );
        assert!(
            !refused.contains("[objective], [constraints] or [plot]"),
            "{refused}"
        );
    }
}
