//! Map folders replaced as one set (crates/map/src/swap.rs): killed at any moment,
//! summary-only over a full map, symlinked, foreign, with carried entries, two runs into one
//! folder; failed runs that leave nothing (the lock of map, traj and render:
//! tests/folder_lock.rs).

mod common;
mod folder_common;

use std::collections::BTreeSet;
use std::path::Path;
use std::process::{Output, Stdio};
use std::time::{Duration, Instant};

use deltaspace_map::{load_map_folder, MARKER};

use common::{ok, stderr};
use folder_common::{cpu_map, cpu_map_command, leftovers, names, path_str};

/// The step of the map in `dir`, from its summary.json.
fn step_of(dir: &Path) -> f64 {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    json["step_mm"].as_f64().unwrap()
}

/// A map folder: which files it holds and at which step.
#[derive(Debug, Clone, PartialEq)]
struct Kind {
    step: f64,
    args: Vec<&'static str>,
    files: BTreeSet<String>,
}

/// The reference folder of a map made with `args` (`--step` among them), in `dir`.
fn reference(dir: &Path, args: &[&'static str]) -> Kind {
    ok(&cpu_map(dir, args));
    Kind {
        step: step_of(dir),
        args: args.to_vec(),
        files: names(dir),
    }
}

/// `dir` is wholly one map of `kinds`: its files are that map's and no other's, its
/// summary's step is that map's and the arrays have the summary's shape (read with the
/// reader `render` uses, which checks every array against the summary's grid).
fn whole_map<'k>(dir: &Path, kinds: &'k [Kind]) -> &'k Kind {
    let files = names(dir);
    let kind = kinds
        .iter()
        .find(|kind| kind.files == files)
        .unwrap_or_else(|| panic!("a mix of files: {files:?}"));
    let saved = load_map_folder(dir).unwrap_or_else(|err| panic!("not a whole map: {err}"));
    assert_eq!(saved.summary.step_mm, kind.step);
    assert_eq!(step_of(dir), kind.step);
    let samples = saved.grid.len() as usize;
    assert_eq!(saved.arrays.reasons.len(), samples);
    assert_eq!(
        saved.arrays.roundtrip_mm.is_empty(),
        !kind.args.contains(&"--roundtrip"),
        "roundtrip_mm.npy belongs to the map with --roundtrip only"
    );
    kind
}

/// Issue "Hardening" 3: SIGKILL at many moments of a map over an old one leaves the folder
/// wholly the old map or wholly the new one; a normal run then removes every leftover.
#[test]
fn a_map_killed_at_any_moment_leaves_the_old_map_or_the_new_one() {
    let temp = tempfile::tempdir().unwrap();
    let root = temp.path();
    let kinds = [
        reference(&root.join("ref-a"), &["--step", "4", "--roundtrip"]),
        reference(&root.join("ref-b"), &["--step", "3"]),
    ];
    assert_ne!(kinds[0].files, kinds[1].files);
    let out = root.join("map");
    ok(&cpu_map(&out, &kinds[0].args));
    let (mut old, mut new, mut partial_seen) = (0, 0, false);
    for delay_ms in (0..24).map(|i| 40 * i) {
        let before = whole_map(&out, &kinds).clone();
        let next = kinds.iter().find(|kind| **kind != before).unwrap();
        let mut child = cpu_map_command(&out, &next.args)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(delay_ms));
        // Child::kill is SIGKILL on Unix.
        child.kill().unwrap();
        child.wait().unwrap();
        partial_seen |= !leftovers(root).is_empty();
        let after = whole_map(&out, &kinds);
        if *after == before {
            old += 1;
        } else {
            new += 1;
        }
        assert!(leftovers(&out).is_empty(), "{:?}", leftovers(&out));
    }
    eprintln!("kills: {old} left the old map, {new} the new one");
    assert!(
        partial_seen,
        "no kill came while a new folder was being built"
    );
    ok(&cpu_map(&out, &kinds[1].args));
    whole_map(&out, &kinds);
    assert!(leftovers(root).is_empty(), "{:?}", leftovers(root));
    assert!(leftovers(&out).is_empty());
}

/// A marked map folder with the entries a map does not own (and some it does).
fn old_map_with_foreign_entries(out: &Path) {
    ok(&cpu_map(out, &["--step", "10"]));
    std::fs::create_dir_all(out.join("traj")).unwrap();
    std::fs::write(out.join("traj/report.json"), "{}").unwrap();
    std::fs::create_dir_all(out.join("jointmap")).unwrap();
    std::fs::write(out.join("jointmap/jointmap.json"), "{}").unwrap();
    std::fs::write(out.join("pose.png"), "pose").unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    // Figures of the old map (a map with figures writes these names).
    std::fs::write(out.join("view3d.png"), "old").unwrap();
    std::fs::write(out.join("slice_xy.png"), "old").unwrap();
}

fn assert_carried(out: &Path) {
    for (name, text) in [
        ("traj/report.json", "{}"),
        ("jointmap/jointmap.json", "{}"),
        ("pose.png", "pose"),
        ("notes.txt", "mine"),
    ] {
        assert_eq!(
            std::fs::read_to_string(out.join(name)).unwrap(),
            text,
            "{name}"
        );
    }
}

/// Issue "Hardening" 3: a summary-only run into an old full map leaves none of the old
/// map's arrays or figures, and keeps traj/, jointmap/, pose.png (and other foreign files).
#[test]
fn a_summary_only_run_replaces_a_full_map_and_carries_the_rest() {
    let temp = tempfile::tempdir().unwrap();
    let out = temp.path().join("robot");
    old_map_with_foreign_entries(&out);
    assert!(out.join("lci.npy").exists());
    ok(&cpu_map(&out, &["--step", "12", "--summary-only"]));
    let expected: BTreeSet<String> = [
        MARKER,
        "summary.json",
        "layers.csv",
        "robot.toml",
        "traj",
        "jointmap",
        "pose.png",
        "notes.txt",
    ]
    .map(String::from)
    .into();
    assert_eq!(names(&out), expected);
    assert_eq!(step_of(&out), 12.0);
    assert_carried(&out);
    assert_eq!(names(temp.path()), BTreeSet::from(["robot".to_string()]));
}

/// Issue "Hardening" 3: a folder that is not empty and not marked is refused and left as it
/// was, `--out .` included.
#[test]
fn a_foreign_folder_is_refused_and_untouched() {
    let temp = tempfile::tempdir().unwrap();
    let out = temp.path().join("mine");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let output = cpu_map(&out, &["--step", "12", "--summary-only"]);
    assert!(!output.status.success(), "a foreign folder was replaced");
    let message = stderr(&output);
    assert!(
        message.contains(path_str(&out)) && message.contains("refusing to replace"),
        "{message}"
    );
    assert_eq!(names(&out), BTreeSet::from(["notes.txt".to_string()]));
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );
    assert_eq!(names(temp.path()), BTreeSet::from(["mine".to_string()]));
    let run = common::run_cli(
        &out,
        &[
            "map",
            "--backend",
            "cpu",
            "--step",
            "12",
            "--summary-only",
            "--out",
            ".",
        ],
        "",
    );
    // Refused before the marker is looked at: the current folder is never swapped.
    run.assert_exit(1, &["is the current folder or holds it"]);
    assert_eq!(names(&out), BTreeSet::from(["notes.txt".to_string()]));
}

/// Issue "Hardening" 3: a symlinked --out is followed; its target is replaced as a whole and
/// the link stays.
#[cfg(unix)]
#[test]
fn a_symlinked_out_replaces_its_target_and_keeps_the_link() {
    let temp = tempfile::tempdir().unwrap();
    let target = temp.path().join("maps/robot");
    old_map_with_foreign_entries(&target);
    let link = temp.path().join("link");
    std::os::unix::fs::symlink("maps/robot", &link).unwrap();
    ok(&cpu_map(&link, &["--step", "12", "--summary-only"]));
    let meta = std::fs::symlink_metadata(&link).unwrap();
    assert!(meta.file_type().is_symlink(), "the link was replaced");
    assert_eq!(std::fs::read_link(&link).unwrap(), Path::new("maps/robot"));
    assert_eq!(step_of(&target), 12.0);
    assert!(!target.join("lci.npy").exists() && !target.join("view3d.png").exists());
    assert!(target.join(MARKER).is_file());
    assert_carried(&target);
    assert!(leftovers(temp.path()).is_empty() && leftovers(&temp.path().join("maps")).is_empty());
    // A dangling link: its target is made.
    let dangling = temp.path().join("dangling");
    std::os::unix::fs::symlink("maps/new", &dangling).unwrap();
    ok(&cpu_map(&dangling, &["--step", "12", "--summary-only"]));
    assert!(std::fs::symlink_metadata(&dangling)
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(step_of(&temp.path().join("maps/new")), 12.0);
}

/// Issue "Hardening" 4: of two map runs into one --out, one fails with "another deltaspace
/// run is writing DIR"; the folder is wholly the other's.
#[test]
fn two_runs_into_one_folder_one_is_refused() {
    let temp = tempfile::tempdir().unwrap();
    let root = temp.path();
    // The first run must still be writing when the second starts: at 1.5 mm a CPU map takes
    // about a second here (at 2.5 mm it had finished within the 200 ms below).
    let big = reference(&root.join("ref-big"), &["--step", "1.5"]);
    let small = reference(&root.join("ref-small"), &["--step", "12", "--summary-only"]);
    let out = root.join("map");
    let out_arg = path_str(&out);
    let first = cpu_map_command(&out, &big.args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while !out.exists() {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the first run made no folder"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    std::thread::sleep(Duration::from_millis(50));
    let second = cpu_map(&out, &small.args);
    let first = first.wait_with_output().unwrap();
    let busy = |output: &Output| {
        !output.status.success()
            && stderr(output).contains(&format!("another deltaspace run is writing {out_arg}"))
    };
    let winner = match (first.status.success(), second.status.success()) {
        (true, false) if busy(&second) => &big,
        (false, true) if busy(&first) => &small,
        _ => panic!(
            "one run must be refused as busy: first {:?} {}, second {:?} {}",
            first.status,
            stderr(&first),
            second.status,
            stderr(&second)
        ),
    };
    assert_eq!(names(&out), winner.files);
    assert_eq!(step_of(&out), winner.step);
    assert!(leftovers(root).is_empty());
}

/// Issue "Hardening" 3: a run that fails before it writes anything leaves no folder, nor
/// any of the parents it would have made.
#[test]
fn a_failed_run_leaves_no_folder() {
    let temp = tempfile::tempdir().unwrap();
    let root = temp.path();
    let deep = root.join("new/deep");
    let cases: [&[&str]; 3] = [
        &["map", "--step", "0"],
        &common::MAP_ON_A_MISSING_ADAPTER,
        &[
            "jointmap",
            "--adapter",
            "no-such-adapter-xyz",
            "--steps",
            "8",
            "--step",
            "12",
        ],
    ];
    for args in cases {
        let output = common::deltaspace(&[args, &["--out", path_str(&deep)]].concat());
        assert!(!output.status.success(), "{args:?} succeeded");
        assert!(!root.join("new").exists(), "{args:?} left a folder");
        // With the default folder, in a new working folder.
        let run = common::run_cli(root, args, "");
        assert_eq!(run.code, Some(1), "{args:?}: {}", run.stderr);
        assert!(
            !root.join("deltaspace-out").exists(),
            "{args:?} left deltaspace-out"
        );
    }
}

/// Issue "Hardening" 10: `jointmap --near-type2` outside [0, 1] (or NaN) is refused before
/// any work, naming the flag.
#[test]
fn jointmap_refuses_a_near_type2_outside_0_1() {
    let temp = tempfile::tempdir().unwrap();
    for value in ["nan", "-1", "5", "inf"] {
        let flag = format!("--near-type2={value}");
        let run = common::run_cli(
            temp.path(),
            &[
                "jointmap", &flag, "--steps", "8", "--step", "12", "--out", "jm",
            ],
            "",
        );
        run.assert_exit(1, &["--near-type2", "[0, 1]"]);
        assert!(!temp.path().join("jm").exists());
    }
}

/// With figures: every file a map writes is one the map owns (so that the next map drops
/// it), the printed paths name the folder and not its temporary, and a --no-render run
/// leaves no old figure.
#[test]
fn the_maps_figures_are_its_own_and_go_with_the_next_map() {
    if !common::has_gpu() {
        return;
    }
    let temp = tempfile::tempdir().unwrap();
    let out = temp.path().join("robot");
    let stdout = ok(&common::deltaspace(&[
        "map",
        "--step",
        "12",
        "--size",
        "480x360",
        "--out",
        path_str(&out),
    ]));
    assert!(out.join("view3d.png").is_file());
    for name in names(&out) {
        assert!(
            name == MARKER || deltaspace_map::map_folder_owns(&name),
            "the map wrote {name}, which it does not own"
        );
    }
    for line in stdout.lines().filter(|line| line.ends_with(".png")) {
        let path = Path::new(line.trim_start_matches("wrote "));
        assert!(path.starts_with(&out) && path.is_file(), "{line}");
    }
    ok(&cpu_map(&out, &["--step", "12"]));
    assert!(names(&out).iter().all(|name| !name.ends_with(".png")));
}

/// A saved full map whose lci.npy is gone still loads its lci, from workspace.vti; with
/// neither, lci is empty and `render` says which file the figures need.
#[test]
fn a_lost_npy_is_read_from_the_vti_and_named_when_both_are_gone() {
    use deltaspace_map::contract::metric_index;
    let temp = tempfile::tempdir().unwrap();
    let out = temp.path().join("robot");
    ok(&cpu_map(&out, &["--step", "12"]));
    let lci = metric_index("lci");
    let whole = load_map_folder(&out).unwrap();
    assert!(!whole.arrays.metric(lci).is_empty());
    std::fs::remove_file(out.join("lci.npy")).unwrap();
    let from_vti = load_map_folder(&out).unwrap();
    let bits = |values: &[f32]| values.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(
        bits(from_vti.arrays.metric(lci)),
        bits(whole.arrays.metric(lci))
    );
    std::fs::remove_file(out.join("workspace.vti")).unwrap();
    assert!(load_map_folder(&out).unwrap().arrays.metric(lci).is_empty());
    if common::has_gpu() {
        let output = common::deltaspace(&["render", path_str(&out)]);
        assert_eq!(output.status.code(), Some(1));
        let err = stderr(&output);
        assert!(err.contains("the map has no array lci (lci.npy"), "{err}");
    }
}
