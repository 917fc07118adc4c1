//! Issue 13's items on the model's and the command line's inputs: bad values and flags, and
//! requests of the GPU, are refused, naming what the user wrote, in short messages. Each test
//! here reproduces a defect of the first release (named in its comment) and fails on it. The
//! items on the map's report and output folder are in `hardening.rs`.

mod common;
mod hardening_common;

use deltaspace_model::{LinearGeometry, Model};

use common::{command, deltaspace, ok, stderr};
use hardening_common::{quick_map, refused, write};

// Item 15: `robots ../x.toml` blamed `--robot`, a flag the user never typed.
#[test]
fn robots_names_itself_for_an_unknown_preset() {
    let output = deltaspace(&["robots", "../x.toml"]);
    refused(output, &["robots ../x.toml", "kossel-mini", "--robot FILE"]);
    let err = stderr(&deltaspace(&["robots", "nope"]));
    assert!(!err.contains("--robot nope"), "{err}");
}

// Item 9: a fourth and fifth azimuth were dropped without a word.
#[test]
fn azimuths_must_be_exactly_three() {
    let text = ok(&deltaspace(&["robots", "kossel-mini"]));
    let dir = tempfile::tempdir().unwrap();
    for (list, count) in [("[210.0, 330.0, 90.0, 45.0]", "4"), ("[1.0, 2.0]", "2")] {
        let path = write(
            dir.path(),
            "r.toml",
            &text.replace("[210.0, 330.0, 90.0]", list),
        );
        assert_ne!(std::fs::read_to_string(&path).unwrap(), text);
        refused(
            deltaspace(&["ik", "0", "0", "300", "--robot", &path]),
            &["azimuths_deg", &format!("holds {count} value"), "exactly 3"],
        );
    }
}

// Item 15: a rod_length of 1e30 was asked "is rod_length too short?".
#[test]
fn huge_lengths_are_refused_by_range() {
    let mut geometry = LinearGeometry::igus_delta_360();
    geometry.rod_length = 1e30;
    let message = Model::new(&geometry).unwrap_err().to_string();
    assert!(
        message.contains("rod_length") && message.contains("1e6"),
        "{message}"
    );
    assert!(!message.contains("too short"), "{message}");
}

// Item 10: NaN, negative and zero values of check's numeric flags printed PASS.
#[test]
fn check_refuses_every_bad_numeric_flag() {
    for (flag, value, accepted) in [
        ("--band-mm", "nan", "[0, 1e6] mm"),
        ("--band-mm", "-1", "[0, 1e6] mm"),
        ("--near-type1", "nan", "[0, 1]"),
        ("--near-type1", "5", "[0, 1]"),
        ("--tol-q", "nan", ">= 0"),
        ("--tol-lci", "-1", ">= 0"),
        ("--tol-sigma", "inf", ">= 0"),
        ("--samples", "0", "1 ≤ N ≤ 2e8"),
    ] {
        let output = deltaspace(&["check", flag, value]);
        refused(output, &[&format!("{flag} {value}"), accepted]);
    }
    refused(
        deltaspace(&["check", "--fk", "--fk-steps", "1"]),
        &["--fk-steps 1", "2 ≤ N"],
    );
    refused(
        deltaspace(&["check", "--fk", "--tol-fk", "nan"]),
        &["--tol-fk nan"],
    );
}

// Item 15: `ik nan 0 400` said "discriminant NaN < 0".
#[test]
fn a_point_out_of_range_is_named_as_such() {
    for point in [
        ["nan", "0", "400"],
        ["1e308", "0", "400"],
        ["0", "inf", "400"],
    ] {
        let output = deltaspace(&[&["ik"], &point[..]].concat());
        let err = stderr(&output);
        assert_eq!(output.status.code(), Some(1), "{err}");
        assert!(err.contains("point") && err.contains("1e6"), "{err}");
        assert!(
            !err.contains("discriminant") && !err.contains("leg "),
            "{err}"
        );
    }
}

// Item 15: WGPU_BACKEND=bogus gave "adapters found: none" without naming the variable, and
// an adapter asked for by name fell back to the CPU with exit 0.
#[test]
fn what_the_user_asked_of_the_gpu_is_a_requirement() {
    let map = ["map", "--summary-only", "--step", "20", "--out"];
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m");
    let args = [&map[..], &[out.to_str().unwrap()]].concat();
    let bogus = command(&args)
        .env("WGPU_BACKEND", "bogus")
        .output()
        .unwrap();
    refused(bogus, &["WGPU_BACKEND = 'bogus'", "vulkan, gl"]);
    let named = [&args[..], &["--adapter", "no-such-adapter-here"]].concat();
    refused(
        deltaspace(&named),
        &["--adapter = 'no-such-adapter-here'", "adapters found"],
    );
    let by_env = command(&args)
        .env("WGPU_ADAPTER_NAME", "no-such-adapter-here")
        .output()
        .unwrap();
    refused(by_env, &["WGPU_ADAPTER_NAME = 'no-such-adapter-here'"]);
    assert!(!out.exists(), "a refused run leaves no folder");
    // Without a name, auto still falls back to the CPU.
    let plain = command(&args)
        .env("WGPU_BACKEND", "vulkan")
        .env("VK_ICD_FILENAMES", "/nonexistent.json")
        .output()
        .unwrap();
    assert!(plain.status.success(), "{}", stderr(&plain));
}

// Item 15: `--adapter gl` found nothing although `info` lists "(Gl)".
#[test]
fn an_adapter_is_found_by_its_backend_name() {
    if !common::has_gpu() {
        return;
    }
    let info: serde_json::Value =
        serde_json::from_str(&ok(&deltaspace(&["info", "--json"]))).unwrap();
    let backend = info["adapters"][0]["backend"]
        .as_str()
        .unwrap()
        .to_lowercase();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m");
    let stdout = ok(&deltaspace(&[
        "map",
        "--summary-only",
        "--backend",
        "gpu",
        "--step",
        "20",
        "--adapter",
        &backend,
        "--out",
        out.to_str().unwrap(),
    ]));
    assert!(
        stdout.to_lowercase().contains(&format!("({backend})")),
        "{stdout}"
    );
}

// A hostile review after the first fixes: each of these passed through before.
#[test]
fn every_value_is_bounded_and_every_message_short() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m");
    let out = out.to_str().unwrap();
    // An endless header line is refused, not read forever.
    refused(
        deltaspace(&["ik", "--input", "/dev/zero"]),
        &["line 1 goes on for more than 64 MiB"],
    );
    // clap's own refusals and huge numbers are printed short.
    let long = "A".repeat(100_000);
    let err = stderr(&deltaspace(&["map", "--step", &long]));
    assert!(err.len() < 400 && err.contains("bytes in all"), "{err}");
    for (args, needle) in [
        (
            vec!["map", "--cylinder-diameter", "1e300"],
            "--cylinder-diameter 1e300",
        ),
        (vec!["check", "--band-mm", "1e308"], "--band-mm 1e308"),
        (vec!["map", "--box=-1e7,1e7,-1,1,0,1"], "within ±1e6 mm"),
        (vec!["pose", "--p=1e308,0,400"], "out of range"),
        (vec!["jointmap", "--near-type2", "-1"], "--near-type2 -1"),
        (
            vec!["sweep", "--spec", "x.toml", "--max-batches", "0"],
            "--max-batches 0",
        ),
        (
            vec!["check", "--samples", "0", "--step", "20"],
            "--samples 0",
        ),
        (vec!["check", "--tol-fk", "nan"], "--tol-fk NaN"),
        // Past what one layer's records can bind on a GPU: refused up front, not by wgpu.
        (
            vec!["check", "--samples", "99999999999"],
            "--samples 99999999999: accepted 1 ≤ N ≤ 2e8 samples",
        ),
        (
            vec!["check", "--step", "0.01"],
            "--step 0.01: accepted a step ≥ ",
        ),
        (
            vec!["map", "--step", "1e-3"],
            "step = 0.001 mm gives 238155722749 samples in one z layer",
        ),
    ] {
        let err = stderr_into(&args, out);
        assert!(err.contains(needle), "{args:?}: {needle:?} not in {err}");
        assert!(err.len() < 400, "{err}");
    }
    // A check that compares nothing fails.
    let output = deltaspace(&["check", "--samples", "1"]);
    if common::has_gpu() {
        assert_eq!(output.status.code(), Some(1));
        assert!(ok_or_stdout(&output).contains("FAIL: nothing was compared"));
    }
    // WGPU_BACKEND set but empty searches no backend: an error, not a quiet CPU run; and a
    // named adapter is required for the figures of a CPU map too.
    let empty = command(&["map", "--step", "20", "--summary-only", "--out", out])
        .env("WGPU_BACKEND", "")
        .output()
        .unwrap();
    refused(empty, &["WGPU_BACKEND = ''"]);
    refused(
        deltaspace(&[
            "map",
            "--backend",
            "cpu",
            "--adapter",
            "nvidia",
            "--step",
            "20",
            "--out",
            out,
        ]),
        &["--adapter = 'nvidia'"],
    );
    // The current folder is never swapped away.
    let run = common::run_cli(dir.path(), &quick_map("."), "");
    run.assert_exit(1, &["is the current folder or holds it"]);
    // A waypoint beyond 1e6 mm is named as such, not blamed on --dt.
    let waypoints = write(
        dir.path(),
        "w.toml",
        "points = [[1e308, 0, 400], [0, 0, 410]]\nv_max = 10\na_max = 100\n",
    );
    let err = stderr(&deltaspace(&["traj", "--waypoints", &waypoints]));
    assert!(
        err.contains("points[0][0]") && !err.contains("--dt"),
        "{err}"
    );
}

// A second hostile review: `map --no-render` took bad figure flags with exit 0, since only
// drawn figures were checked.
#[test]
fn figure_flags_are_checked_without_figures_too() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m");
    let out = out.to_str().unwrap();
    let map = quick_map(out);
    let with = |flags: &[&str]| deltaspace(&[&map[..], flags].concat());
    for (flags, needle) in [
        (&["--z", "nan"][..], "--z NaN: accepted a finite z"),
        (&["--z", "5000"], "outside the grid"),
        (&["--pose", "nan,0,0"], "outside the stroke"),
        (&["--azimuth", "nan"], "--azimuth NaN"),
        (&["--elevation", "91"], "--elevation 91: accepted −90 … 90"),
        (&["--size", "0x0"], "--size 0x0: accepted 480x360"),
        (
            &["--metric", "effort_hold"],
            "effort_hold: accepted a metric this map will have",
        ),
        // accel_max needs an effort limit, which the igus preset has not.
        (
            &["--accel", "9810", "--metric", "accel_max"],
            "accel_max: accepted a metric this map will have (it is of an effort limit: the robot's \
             [actuators] force_max_n)",
        ),
    ] {
        refused(with(flags), &[needle]);
        assert!(!dir.path().join("m").exists(), "{flags:?}");
    }
    // The flags' good values pass.
    let good = with(&["--accel", "9810", "--metric", "effort_hold", "--z", "400"]);
    assert_eq!(good.status.code(), Some(0), "{}", stderr(&good));
}

// The same review: messages that named a flag the user never typed, or a count or bound
// that could not be read.
#[test]
fn each_message_names_what_was_wrong() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m");
    let out = out.to_str().unwrap();
    for (args, needle) in [
        (
            vec!["map", "--step", "1e308"],
            "--step 1e308: accepted a grid step in (0, 1e6] mm",
        ),
        (
            vec!["demo", "--step", "1e9"],
            "--step 1000000000: accepted a grid step in (0, 1e6]",
        ),
        (
            vec!["map", "--step", "1e-300"],
            "4.6e302 samples along one axis",
        ),
        (
            vec!["jointmap", "--joint-step", "1e-300"],
            "--joint-step 1e-300: accepted a step ≥ 7.1715e-2 mm",
        ),
        (
            vec!["check", "--tol-reach-margin", "-1"],
            "--tol-reach-margin -1",
        ),
    ] {
        let err = stderr_into(&args, out);
        assert!(err.contains(needle), "{args:?}: {needle:?} not in {err}");
        assert!(!err.contains("--box"), "{args:?}: {err}");
    }
    // A plan too long for any --dt names the plan, not --dt.
    let slow = write(
        dir.path(),
        "slow.toml",
        "planner = \"trapezoid\"\npoints = [[-60, 40, 405], [-40, -90, 405]]\nmode = \"linear\"\n\
         v_max = 1000\na_max = 1e-9\n",
    );
    let err = stderr(&deltaspace(&["traj", "--waypoints", &slow, "--out", out]));
    assert!(
        err.contains("raise v_max or a_max") && !err.contains("--dt ="),
        "{err}"
    );
    // A --dt below the shortest step states that step, not 0.000000.
    let fine = write(
        dir.path(),
        "fine.toml",
        "planner = \"trapezoid\"\npoints = [[-60, 40, 405], [-40, -90, 405]]\nmode = \"linear\"\n\
         v_max = 1000\na_max = 19620\n",
    );
    let err = stderr(&deltaspace(&[
        "traj",
        "--waypoints",
        &fine,
        "--dt",
        "1e-9",
        "--out",
        out,
    ]));
    assert!(
        err.contains("--dt = 0.000000001") && err.contains("e-8, 0.01] s"),
        "{err}"
    );
    // A saved map's bad field is named as the folder's, not as --step.
    let map = common::run_cli(dir.path(), &quick_map("m"), "");
    assert_eq!(map.code, Some(0), "{}", map.stderr);
    let summary = dir.path().join("m/summary.json");
    let text = std::fs::read_to_string(&summary).unwrap();
    let text = text.replace("\"step_mm\": 20.0", "\"step_mm\": -1.0");
    std::fs::write(&summary, text).unwrap();
    let err = stderr(&deltaspace(&["render", out]));
    assert!(
        err.contains("summary.json: box_mm and step_mm do not lay out a grid")
            && !err.contains("--step"),
        "{err}"
    );
    // A --box off the step's grid is laid out from its first bounds, and the run says so.
    let boxed = common::run_cli(
        dir.path(),
        &[
            "map",
            "--backend",
            "cpu",
            "--step",
            "10",
            "--box=-95,103,-100,100,300,505",
            "--no-render",
            "--out",
            "b",
        ],
        "",
    );
    boxed.assert_exit(
        0,
        &[
            "the last samples lie on the 10 mm grid",
            "x1 103 → 95, z1 505 → 500",
        ],
    );
    // An output folder that is a file is named so (the OS said "File exists").
    let file = write(dir.path(), "file", "");
    let err = stderr(&deltaspace(&["demo", "--out", &format!("{file}/sub")]));
    assert!(err.contains("is a file, not a folder"), "{err}");
}

/// stderr of `args` run with `--out out`, or without it for a command that has no --out.
fn stderr_into(args: &[&str], out: &str) -> String {
    let err = stderr(&deltaspace(&[args, &["--out", out]].concat()));
    if err.contains("unexpected argument '--out'") {
        stderr(&deltaspace(args))
    } else {
        err
    }
}

/// stdout of a run, whatever its exit.
fn ok_or_stdout(output: &std::process::Output) -> String {
    String::from_utf8_lossy(&output.stdout).into_owned()
}
