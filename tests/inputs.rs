//! Input caps and excerpts (Hardening item 6): the robot file, the waypoint file and the
//! sweep spec are read up to 1 MiB, so an endless special file fails at once; a larger file
//! is refused with the cap in the message; and a message that quotes a huge value (in TOML
//! or CSV) quotes a short excerpt of it, on stderr and in the batch CSV's error column.

mod common;

use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};

use common::{parse_csv, Run};

/// The longest stderr line or CSV error cell a message about a huge value may give.
const SHORT: usize = 300;

/// Runs the binary with `args` in `dir`, stdin empty, killed (and the test failed) if it
/// has not ended after `limit`.
fn run_within(dir: &Path, args: &[&str], limit: Duration) -> Run {
    let mut child = common::spawn_in(dir, args, Stdio::null());
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > limit {
            child.kill().unwrap();
            child.wait().unwrap();
            panic!("deltaspace {args:?} still ran after {limit:?}: it reads without end");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let output = child.wait_with_output().unwrap();
    Run {
        code: output.status.code(),
        stdout: String::from_utf8_lossy(&output.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&output.stderr).into_owned(),
    }
}

fn run(dir: &Path, args: &[&str]) -> Run {
    run_within(dir, args, Duration::from_secs(60))
}

/// Every stderr line is short.
#[track_caller]
fn assert_short_stderr(run: &Run) {
    for line in run.stderr.lines() {
        assert!(
            line.chars().count() < SHORT,
            "a stderr line of {} chars: {}…",
            line.chars().count(),
            line.chars().take(200).collect::<String>()
        );
    }
}

const WAYPOINTS: &str = "points = [[0, 0, 400], [20, 0, 400]]\nmode = \"linear\"\n\
                         v_max = [10, 10, 10]\na_max = [100, 100, 100]\n";

fn robot_text() -> String {
    deltaspace_model::LinearGeometry::igus_delta_360().to_toml()
}

/// `--robot /dev/zero`, `--waypoints /dev/zero` and `--spec /dev/zero` read at most the cap
/// and fail at once, naming the file and the cap (before: read without end, 5.8 GB in 20 s).
#[test]
fn endless_inputs_fail_fast_with_the_cap() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("w.toml"), WAYPOINTS).unwrap();
    let limit = Duration::from_secs(10);
    let cases: [&[&str]; 4] = [
        &["ik", "--robot", "/dev/zero", "0", "0", "400"],
        &["traj", "--robot", "/dev/zero", "--waypoints", "w.toml"],
        &["traj", "--waypoints", "/dev/zero", "--out", "t"],
        &[
            "sweep",
            "--spec",
            "/dev/zero",
            "--out",
            "s",
            "--backend",
            "cpu",
        ],
    ];
    for args in cases {
        let start = Instant::now();
        let run = run_within(dir.path(), args, limit);
        run.assert_exit(1, &["/dev/zero", "larger than 1 MiB", "at most 1 MiB"]);
        assert!(start.elapsed() < limit, "{args:?}");
        assert_short_stderr(&run);
    }
}

/// A file of 2 MiB is refused with the cap, though its TOML is valid (a long comment); one
/// just under the cap is read.
#[test]
fn inputs_over_one_mib_are_refused_and_under_it_are_read() {
    let dir = tempfile::tempdir().unwrap();
    let padded = |text: &str, total: usize| {
        let comment = total - text.len() - 3;
        format!("# {}\n{text}", "x".repeat(comment))
    };
    let big = 2 << 20;
    let under = (1 << 20) - 10;
    let write = |name: &str, text: String| {
        std::fs::write(dir.path().join(name), text).unwrap();
    };
    write("big-robot.toml", padded(&robot_text(), big));
    write("robot.toml", padded(&robot_text(), under));
    write("big-w.toml", padded(WAYPOINTS, big));
    write("w.toml", padded(WAYPOINTS, under));
    let spec = common::SWEEP_SPEC.replace("\"igus-delta-360\"", "\"robot.toml\"");
    write("big-spec.toml", padded(&spec, big));
    write("spec.toml", padded(&spec, under));
    let ik = |robot: &str| run(dir.path(), &["ik", "--robot", robot, "0", "0", "400"]);
    ik("big-robot.toml").assert_exit(1, &["big-robot.toml", "larger than 1 MiB"]);
    ik("robot.toml").assert_exit(0, &[]);
    let traj = |waypoints: &str| {
        let args = ["traj", "--waypoints", waypoints, "--out", "t", "--json"];
        run(dir.path(), &args)
    };
    traj("big-w.toml").assert_exit(1, &["big-w.toml", "larger than 1 MiB"]);
    let fine = traj("w.toml");
    assert!(!fine.stderr.contains("larger than"), "{}", fine.stderr);
    assert!(fine.stdout.contains("\"samples\""), "{}", fine.stdout);
    let sweep = |spec: &str| {
        let args = ["sweep", "--spec", spec, "--out", "s", "--backend", "cpu"];
        run(dir.path(), &args)
    };
    sweep("big-spec.toml").assert_exit(1, &["big-spec.toml", "larger than 1 MiB"]);
    sweep("spec.toml").assert_exit(0, &[]);
}

/// A value of about 5 MB: over the cap it is refused by size; under the cap (900 KB in a TOML
/// file, 60 KB in a CSV line) the message quotes a short excerpt of it.
#[test]
fn a_huge_value_is_quoted_as_a_short_excerpt() {
    let dir = tempfile::tempdir().unwrap();
    let huge = "A".repeat(900_000);
    let write = |name: &str, text: String| {
        std::fs::write(dir.path().join(name), text).unwrap();
    };
    let sweep = |spec: &str| {
        let args = ["sweep", "--spec", spec, "--out", "s", "--backend", "cpu"];
        run(dir.path(), &args)
    };
    // A mistyped value, an unknown key and an unknown robot in a sweep spec.
    let spec = common::SWEEP_SPEC;
    for (name, from, to) in [
        ("step.toml", "step = 12.0", format!("step = \"{huge}\"")),
        ("key.toml", "[params]", format!("[params]\n{huge} = [1]")),
        (
            "unknown-robot.toml",
            "\"igus-delta-360\"",
            format!("\"{huge}\""),
        ),
        ("constraint.toml", "\">= 0.15\"", format!("\">= {huge}\"")),
        ("op.toml", "\">= 0.15\"", "\"~ 0.2\"".to_string()),
        ("range.toml", "step = 20 }", "step = 1e-300 }".to_string()),
    ] {
        write(name, spec.replace(from, &to));
    }
    for (name, needles) in [
        (
            "step.toml",
            &["step", "AAAA", "bytes in all", "expected f64"][..],
        ),
        (
            "key.toml",
            &["AAAA", "not a geometry field", "bytes in all"],
        ),
        (
            "unknown-robot.toml",
            &["AAAA", "neither a preset nor", "bytes in all"],
        ),
        (
            "constraint.toml",
            &["[constraints] gci", "AAAA", "accepted"],
        ),
        // The constraint as written, not TOML-quoted twice ("\"~ 0.2\"").
        ("op.toml", &["[constraints] gci = \"~ 0.2\": accepted"]),
        (
            "range.toml",
            &[
                "base_radius",
                "step = 1e-300 makes 4.000e301 values from 200 to 240",
                "accepted a step ≥ 4.0000e-11",
            ],
        ),
    ] {
        let run = sweep(name);
        run.assert_exit(1, needles);
        assert_short_stderr(&run);
    }
    // A waypoint file's unknown planner, mistyped dwell, unknown key and bad syntax.
    write("planner.toml", format!("planner = \"{huge}\"\n{WAYPOINTS}"));
    write("dwell.toml", format!("{WAYPOINTS}dwell = \"{huge}\"\n"));
    write("key.toml", format!("{WAYPOINTS}{huge} = 1\n"));
    write("syntax.toml", format!("{WAYPOINTS}dwell = {huge}\n"));
    for (name, needle) in [
        ("planner.toml", "planner"),
        ("dwell.toml", "dwell"),
        ("key.toml", "unknown field"),
        ("syntax.toml", "line 5"),
    ] {
        let run = run(dir.path(), &["traj", "--waypoints", name, "--out", "t"]);
        run.assert_exit(1, &[needle, "AAAA"]);
        assert_short_stderr(&run);
    }
    // CSV: a 60 KB non-number (under the line cap) and a 5 MB field (over it).
    let field = "A".repeat(60_000);
    let line = "B".repeat(5_000_000);
    write(
        "in.csv",
        format!("x,y,z\n0,0,400\n{field},0,400\n0,{line},400\n0,0,400\n"),
    );
    let run = run(
        dir.path(),
        &["ik", "--input", "in.csv", "--output", "out.csv"],
    );
    run.assert_exit(3, &["2 of 4 rows failed"]);
    assert_short_stderr(&run);
    let (header, rows) = parse_csv(&std::fs::read_to_string(dir.path().join("out.csv")).unwrap());
    let error = header.iter().position(|h| h == "error").unwrap();
    assert_eq!(rows.len(), 4);
    for row in &rows {
        assert!(row[error].chars().count() < SHORT, "{}", row[error].len());
    }
    assert!(
        rows[1][error].contains("line 3: x = 'AAAA"),
        "{}",
        rows[1][error]
    );
    assert!(
        rows[1][error].contains("(60000 bytes in all)"),
        "{}",
        rows[1][error]
    );
    assert!(
        rows[2][error].contains("line 4 is 5000006 bytes long")
            && rows[2][error].contains("at most 64 KiB"),
        "{}",
        rows[2][error]
    );
    assert!(rows[0][error].is_empty() && rows[3][error].is_empty());
}
