//! Issue 13's items on the model, the map's report and the command line: each test here
//! reproduces a defect of the first release (named in its comment) and fails on it.

mod common;

use std::path::Path;

use deltaspace_map::contract::{metric_index, ARRAYS, METRICS};
use deltaspace_map::export::{read_npy, OwnedArray};
use deltaspace_map::{
    compute_map, CpuEvaluator, MapOptions, NoProgress, Summary, Thresholds, MAP_FIGURES,
};
use deltaspace_model::{default_box, Geometry, GridSpec, Model};

use common::{command, deltaspace, ok, stderr};

/// A `map --backend cpu` into a new folder with `args`: the folder, stdout and the summary.
fn cpu_map(args: &[&str]) -> (tempfile::TempDir, String, serde_json::Value) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("map");
    let stdout = ok(&deltaspace(
        &[
            &["map", "--backend", "cpu", "--no-render"],
            args,
            &["--out", out.to_str().unwrap()],
        ]
        .concat(),
    ));
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    (dir, stdout, serde_json::from_str(&summary).unwrap())
}

/// A run that must fail with exit 1 and name each of `needles` on stderr.
#[track_caller]
fn refused(output: std::process::Output, needles: &[&str]) {
    let err = stderr(&output);
    assert_eq!(output.status.code(), Some(1), "{err}");
    for needle in needles {
        // Rust writes NaN where a user types nan.
        let found = err.to_lowercase().contains(&needle.to_lowercase());
        assert!(found, "{needle:?} not in: {err}");
    }
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_string()
}

// Item 2: `robots NAME` printed `name = "igus-delta-360"`, so an edited copy kept igus's
// identity and its Ø360 claim.
#[test]
fn a_printed_preset_has_no_name_and_an_edited_copy_is_not_the_preset() {
    let text = ok(&deltaspace(&["robots", "igus-delta-360"]));
    let table: toml::Table = toml::from_str(&text).unwrap();
    assert!(!table.contains_key("name"), "{text}");
    let dir = tempfile::tempdir().unwrap();
    let same = write(dir.path(), "copy.toml", &text);
    let edited = write(
        dir.path(),
        "mine.toml",
        &text.replace("rod_length = 400.0", "rod_length = 380.0"),
    );
    assert_ne!(std::fs::read_to_string(&edited).unwrap(), text);
    let (_a, stdout, summary) = cpu_map(&["--robot", &same, "--step", "12"]);
    assert_eq!(summary["robot"], "copy");
    assert_eq!(
        summary["preset"], "igus-delta-360",
        "an exact copy is the preset"
    );
    assert!(
        stdout.contains("igus's \"360 mm working diameter\""),
        "{stdout}"
    );
    let (_b, stdout, summary) = cpu_map(&["--robot", &edited, "--step", "12"]);
    assert_eq!(summary["robot"], "mine");
    assert!(summary.get("preset").is_none(), "{summary}");
    assert!(summary.get("cylinder_at_diameter").is_none(), "{summary}");
    assert!(!stdout.contains("igus"), "{stdout}");
}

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
    let mut geometry = Geometry::igus_delta_360();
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
        ("--samples", "0", ">= 1"),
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

// Item 11: a box smaller than the workspace was reported as "the widest reachable section".
#[test]
fn a_box_that_cuts_the_workspace_says_which_faces() {
    let (_dir, stdout, summary) = cpu_map(&["--step", "10"]);
    assert_eq!(
        summary["clipped_faces"],
        serde_json::json!([]),
        "the default box holds it"
    );
    assert!(!stdout.contains("CLIPPED"), "{stdout}");
    let (_dir, stdout, summary) = cpu_map(&["--step", "10", "--box=-100,100,-400,400,300,600"]);
    assert_eq!(
        summary["clipped_faces"],
        serde_json::json!(["x_min", "x_max"]),
        "{summary}"
    );
    assert!(
        stdout.contains("CLIPPED") && stdout.contains("x_min, x_max"),
        "{stdout}"
    );
    assert!(stdout.contains("(inside the clipping box)"), "{stdout}");
    let (_dir, _, summary) = cpu_map(&["--step", "10", "--box=-400,400,-400,400,400,600"]);
    assert_eq!(
        summary["clipped_faces"],
        serde_json::json!(["z_min"]),
        "{summary}"
    );
}

// Item 12: `--cylinder-diameter 300` printed "a Ø360 mm cylinder is usable over" the Ø300
// height.
#[test]
fn the_makers_claim_is_printed_only_for_its_diameter() {
    let (_dir, stdout, summary) = cpu_map(&["--step", "8"]);
    let height = summary["cylinder_at_diameter"]["height_mm"]
        .as_f64()
        .unwrap();
    assert_eq!(summary["cylinder_at_diameter"]["diameter_mm"], 360.0);
    let claim = format!("a Ø360 mm cylinder is usable over {height:.1} mm");
    assert!(stdout.contains(&claim), "{claim}: {stdout}");
    let (_dir, stdout, summary) = cpu_map(&["--step", "8", "--cylinder-diameter", "300"]);
    assert_eq!(summary["cylinder_at_diameter"]["diameter_mm"], 300.0);
    assert!(
        !stdout.contains("Ø360") && !stdout.contains("working diameter"),
        "{stdout}"
    );
    let (_dir, stdout, _) = cpu_map(&["--robot", "kossel-mini", "--step", "12"]);
    assert!(!stdout.contains("working diameter"), "{stdout}");
}

// Item 13: `--roundtrip` never wrote roundtrip_mm.npy. Every array and figure the contract
// declares is written, and the README names each of them.
#[test]
fn every_documented_output_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m");
    // A robot with an effort limit and --accel: the dynamics arrays, accel_max among them.
    let mut geometry = deltaspace_model::Geometry::igus_delta_360();
    geometry.actuators = Some(deltaspace_model::Actuators {
        force_max_n: Some(40.0),
        ..Default::default()
    });
    let robot = dir.path().join("limited.toml");
    std::fs::write(&robot, geometry.to_toml()).unwrap();
    ok(&deltaspace(&[
        "map",
        "--robot",
        robot.to_str().unwrap(),
        "--backend",
        "cpu",
        "--step",
        "12",
        "--roundtrip",
        "--accel",
        "19620",
        "--out",
        out.to_str().unwrap(),
    ]));
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let mut names: Vec<String> = ARRAYS.iter().map(|a| format!("{}.npy", a.name)).collect();
    names.extend(["summary.json", "layers.csv", "workspace.vti", "robot.toml"].map(String::from));
    let figures_drawn = out.join("view3d.png").exists();
    for name in &names {
        assert!(out.join(name).is_file(), "{name} was not written");
        assert!(readme.contains(name), "the README does not name {name}");
    }
    for figure in MAP_FIGURES {
        assert!(readme.contains(figure), "the README does not name {figure}");
        if figures_drawn && figure != "slice_xy_mid.png" {
            assert!(out.join(figure).is_file(), "{figure} was not drawn");
        }
    }
}

// Item 14: unreachable samples held 0 in float arrays, which reads as singular.
#[test]
fn float_arrays_hold_nan_where_there_is_no_value() {
    let model = Model::new(&Geometry::igus_delta_360()).unwrap();
    let grid = GridSpec::from_box(default_box(&model), 14.0).unwrap();
    let options = MapOptions {
        roundtrip: true,
        ..MapOptions::unlimited(Thresholds::default(), true)
    };
    let map = compute_map(&mut CpuEvaluator, &model, &grid, &options, &NoProgress).unwrap();
    let arrays = map.arrays.as_ref().unwrap();
    let reachable = arrays.reasons.iter().filter(|&&r| r == 0).count();
    assert!(reachable > 0 && reachable < arrays.reasons.len());
    for (index, metric) in METRICS.iter().enumerate() {
        for (sample, &value) in arrays.metric(index).iter().enumerate() {
            let unreachable = arrays.reasons[sample] != 0;
            assert_eq!(value.is_nan(), unreachable, "{} at {sample}", metric.name);
        }
    }
    for (sample, &value) in arrays.roundtrip_mm.iter().enumerate() {
        if arrays.reasons[sample] != 0 {
            assert!(
                value.is_nan(),
                "roundtrip_mm at unreachable {sample}: {value}"
            );
        } else {
            assert!(value.is_nan() || value >= 0.0);
        }
    }
    // The files hold the same NaN: t1 = 0 means singular, NaN means no value.
    let dir = tempfile::tempdir().unwrap();
    let summary = map.summary(&model, options.thresholds, None);
    deltaspace_map::write_map_folder(dir.path(), &map, &summary, &model.geometry).unwrap();
    let t1 = read_npy(&dir.path().join("t1.npy")).unwrap();
    let OwnedArray::F32(t1) = t1.data else {
        panic!("t1 is f32")
    };
    assert_eq!(t1.len(), arrays.reasons.len());
    assert!(t1
        .iter()
        .zip(&arrays.reasons)
        .all(|(v, &r)| v.is_nan() == (r != 0)));
    assert!(arrays.metric(metric_index("t1")).iter().all(|v| *v != 0.0));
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

// Item 16: summary.json held peak_rss_mib at the top level, which differs between runs.
#[test]
fn identical_maps_differ_only_in_their_run() {
    let strip = |mut summary: serde_json::Value| {
        let run = summary.as_object_mut().unwrap().remove("run").unwrap();
        for key in ["seconds", "samples_per_s", "peak_rss_mib", "total_seconds"] {
            assert!(run.get(key).is_some(), "run.{key}: {run}");
        }
        assert!(run["total_seconds"].as_f64() >= run["seconds"].as_f64());
        let object = summary.as_object_mut().unwrap();
        assert!(object.remove("seconds").is_some() && object.remove("samples_per_s").is_some());
        assert!(!object.contains_key("peak_rss_mib"));
        summary
    };
    let (_a, _, first) = cpu_map(&["--step", "12"]);
    let (_b, _, second) = cpu_map(&["--step", "12"]);
    assert_eq!(strip(first), strip(second));
    // The Rust type reads what the binary wrote.
    let (_c, _, third) = cpu_map(&["--step", "12"]);
    let summary: Summary = serde_json::from_value(third).unwrap();
    assert!(summary.run.total_seconds >= summary.seconds);
}

// Item 15: `render` on a folder without robot.toml, and a spec's `box`, named flags the user
// never typed (`--robot`, `--box`).
#[test]
fn messages_name_what_the_user_wrote() {
    let (dir, _, _) = cpu_map(&["--step", "14"]);
    let folder = dir.path().join("map");
    std::fs::remove_file(folder.join("robot.toml")).unwrap();
    let output = deltaspace(&["render", folder.to_str().unwrap()]);
    refused(
        output,
        &["robot.toml: not found", "deltaspace map --out DIR"],
    );
    let err = stderr(&deltaspace(&["render", folder.to_str().unwrap()]));
    assert!(!err.contains("--robot"), "{err}");
    let spec = write(
        dir.path(),
        "s.toml",
        "robot = \"igus-delta-360\"\nstep = 5.0\nbox = [100, -100, -200, 200, 300, 500]\n\
         [params]\nrod_length = { start = 380, stop = 400, step = 10 }\n\
         [objective]\nmaximise = \"volume_l\"\n",
    );
    let output = deltaspace(&[
        "sweep",
        "--spec",
        &spec,
        "--out",
        dir.path().join("o").to_str().unwrap(),
    ]);
    let err = stderr(&output);
    refused(output, &["box: x range [100, -100]"]);
    assert!(!err.contains("--box"), "{err}");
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
    ] {
        let err = stderr(&deltaspace(&[&args[..], &["--out", out]].concat()[..]));
        let err = if err.contains("unexpected argument '--out'") {
            stderr(&deltaspace(&args))
        } else {
            err
        };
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
    let run = common::run_cli(
        dir.path(),
        &[
            "map",
            "--backend",
            "cpu",
            "--step",
            "20",
            "--no-render",
            "--out",
            ".",
        ],
        "",
    );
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

/// stdout of a run, whatever its exit.
fn ok_or_stdout(output: &std::process::Output) -> String {
    String::from_utf8_lossy(&output.stdout).into_owned()
}
