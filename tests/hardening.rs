//! Issue 13's items on the map's report, its output folder and the names it prints: each test
//! here reproduces a defect of the first release (named in its comment) and fails on it. The
//! items on the model's and the command line's inputs are in `hardening_inputs.rs`.

mod common;
mod hardening_common;

use deltaspace_map::contract::{metric_index, ARRAYS, METRICS};
use deltaspace_map::export::{read_npy, OwnedArray};
use deltaspace_map::{
    compute_map, CpuEvaluator, MapOptions, NoProgress, Summary, Thresholds, MAP_FIGURES,
};
use deltaspace_model::{default_box, GridSpec, LinearGeometry, Model};

use common::{deltaspace, ok, stderr};
use hardening_common::{refused, write};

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
    let mut geometry = deltaspace_model::LinearGeometry::igus_delta_360();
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
    let model = Model::new(&LinearGeometry::igus_delta_360()).unwrap();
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
            // The reach margin is defined everywhere (its sign is the class).
            let no_value = unreachable && !metric.everywhere;
            assert_eq!(value.is_nan(), no_value, "{} at {sample}", metric.name);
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
    deltaspace_map::write_map_folder(
        dir.path(),
        &map,
        &summary,
        &model.geometry(),
        None,
        &deltaspace_map::NoProgress,
    )
    .unwrap();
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

// The run's phases partition its time: in order, each ≥ 0, adding up to no more than the
// whole (the summary's last write comes after), and the report prints them with the rate.
#[test]
fn the_run_records_its_phases_in_order() {
    let (_dir, stdout, summary) = cpu_map(&["--step", "12"]);
    let run = &summary["run"];
    let phases = run["phases"].as_array().expect("run.phases");
    let names: Vec<&str> = phases.iter().map(|p| p["name"].as_str().unwrap()).collect();
    assert_eq!(
        names,
        [
            "set-up",
            "adapter",
            "evaluation",
            "readback",
            "exports: slabs",
            "summary",
            "exports: rest"
        ],
        "{run}"
    );
    let seconds: Vec<f64> = phases
        .iter()
        .map(|p| p["seconds"].as_f64().unwrap())
        .collect();
    assert!(seconds.iter().all(|&s| s >= 0.0), "{seconds:?}");
    let total = run["total_seconds"].as_f64().unwrap();
    assert!(
        seconds.iter().sum::<f64>() <= total + 1e-9,
        "{seconds:?} > {total}"
    );
    // The CPU writes its values in place: no readback.
    assert_eq!(seconds[3], 0.0);
    assert!(
        stdout.contains(" samples in ") && stdout.contains(" s in all"),
        "{stdout}"
    );
    assert!(stdout.contains("  phases: set-up "), "{stdout}");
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
