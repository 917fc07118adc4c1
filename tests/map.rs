//! `deltaspace map`: exports round-trip against the in-memory map, bad input is refused with a
//! clear message and a non-zero exit, and nothing half-written is left behind.

mod common;

use std::path::Path;
use std::process::Output;

use deltaspace_map::contract::{metric_index, METRICS};
use deltaspace_map::export::{read_npy, read_vti, OwnedArray};
use deltaspace_map::write_map_folder;
use deltaspace_map::{compute_map, CpuEvaluator, MapOptions, NoProgress, Thresholds};
use deltaspace_model::Model;
use deltaspace_model::{default_box, GridSpec, LinearGeometry};

use common::{ok, stderr};

/// `deltaspace map --backend cpu` with `args`: the f64 reference, the same on every machine.
fn cpu_map(args: &[&str]) -> Output {
    common::deltaspace(&[&["map", "--backend", "cpu"], args].concat())
}

/// A [`cpu_map`] with `args` into a new temporary folder, which must succeed: the folder and
/// what the run printed.
fn cpu_map_ok(args: &[&str]) -> (tempfile::TempDir, String) {
    let dir = tempfile::tempdir().unwrap();
    let stdout = ok(&cpu_map(
        &[args, &["--out", dir.path().to_str().unwrap()]].concat(),
    ));
    (dir, stdout)
}

fn no_partial_files(dir: &Path) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.ends_with(".partial"), "left behind: {name}");
    }
}

#[test]
fn exports_round_trip_the_in_memory_map() {
    let model = Model::new(&LinearGeometry::igus_delta_360()).unwrap();
    let grid = GridSpec::from_box(default_box(&model), 12.0).unwrap();
    let options = MapOptions::unlimited(Thresholds::default(), true);
    let map = compute_map(&mut CpuEvaluator, &model, &grid, &options, &NoProgress).unwrap();
    let summary = map.summary(&model, options.thresholds, None);
    let dir = tempfile::tempdir().unwrap();
    write_map_folder(
        dir.path(),
        &map,
        &summary,
        &model.geometry(),
        None,
        &NoProgress,
    )
    .unwrap();
    no_partial_files(dir.path());
    let arrays = map.arrays.as_ref().unwrap();
    let nzyx = vec![grid.nz() as usize, grid.ny() as usize, grid.nx() as usize];
    // Every array of the contract's export list, from the in-memory map.
    let mut expected = vec![
        ("reachable", OwnedArray::U8(arrays.reachable())),
        ("reasons", OwnedArray::U16(arrays.reasons.clone())),
    ];
    for (index, metric) in METRICS.iter().enumerate() {
        if metric.export {
            expected.push((metric.name, OwnedArray::F32(arrays.metric(index).to_vec())));
        }
    }
    let names: Vec<&str> = expected.iter().map(|(name, _)| *name).collect();
    for documented in ["lci", "sigma_max", "t1", "t2", "ball_joint_deg"] {
        assert!(names.contains(&documented), "{documented} is not exported");
    }
    for (name, data) in &expected {
        let npy = read_npy(&dir.path().join(format!("{name}.npy"))).unwrap();
        assert_eq!(npy.shape, nzyx, "{name}");
        assert_eq!(&npy.data, data, "{name}.npy");
    }
    let (frame, vti_arrays) = read_vti(&dir.path().join("workspace.vti")).unwrap();
    assert_eq!(frame.dims, grid.dims.map(|n| n as usize));
    assert_eq!(frame.origin, grid.origin);
    assert_eq!(frame.spacing, [grid.step; 3]);
    assert_eq!(vti_arrays.len(), expected.len());
    for ((name, data), (vti_name, vti_data)) in expected.iter().zip(&vti_arrays) {
        assert_eq!(name, vti_name);
        assert_eq!(data, vti_data, "{name} in workspace.vti");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(
        json["reachable"].as_u64().unwrap(),
        summary.reductions.reachable
    );
    assert!(summary.reductions.reachable > 0);
    // A comparison that can fail: a one-sample change is seen.
    let mut changed = arrays.metric(metric_index("lci")).to_vec();
    let first_reachable = arrays.reasons.iter().position(|&r| r == 0).unwrap();
    changed[first_reachable] += 1e-3;
    assert_ne!(OwnedArray::F32(changed), expected[2].1);
}

#[test]
fn map_json_has_every_design_field() {
    let (dir, stdout) = cpu_map_ok(&["--robot", "igus-delta-360", "--step", "8", "--json"]);
    let json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    for field in [
        "robot",
        "backend",
        "adapter",
        "step_mm",
        "dims",
        "samples",
        "reachable",
        "volume_l",
        "z_range_mm",
        "max_disc_diameter_mm",
        "max_disc_z_mm",
        "cylinder",
        "cylinder_at_diameter",
        "gci",
        "near_type1",
        "near_type2",
        "seconds",
        "samples_per_s",
    ] {
        assert!(json.get(field).is_some(), "summary lacks {field}: {json}");
    }
    for field in ["diameter_mm", "height_mm", "z_top_mm", "z_bottom_mm"] {
        assert!(
            json["cylinder"].get(field).is_some(),
            "cylinder lacks {field}"
        );
    }
    assert_eq!(json["cylinder_at_diameter"]["diameter_mm"], 360.0);
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(file, json);
    for name in ["workspace.vti", "lci.npy", "reachable.npy", "layers.csv"] {
        assert!(dir.path().join(name).exists(), "{name}");
    }
}

/// σmin, which the contract declares once as an exported, drawn metric with a summary
/// minimum: its array is written, figures can take it, and `sigma_min_min` is the smallest
/// value of that array over reachable samples (the f64 reference's, in f32).
#[test]
fn sigma_min_is_exported_drawn_and_summarised() {
    let (dir, _) = cpu_map_ok(&["--step", "8", "--no-render"]);
    let out = dir.path();
    let sigma_min = read_npy(&out.join("sigma_min.npy")).unwrap();
    let reasons = read_npy(&out.join("reasons.npy")).unwrap();
    let (OwnedArray::F32(values), OwnedArray::U16(reasons)) = (sigma_min.data, reasons.data) else {
        panic!("sigma_min.npy is float32 and reasons.npy uint16");
    };
    let smallest = values
        .iter()
        .zip(&reasons)
        .filter(|(_, &r)| r == 0)
        .map(|(&v, _)| v)
        .fold(f32::INFINITY, f32::min);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let reported = summary["sigma_min_min"].as_f64().unwrap();
    assert_eq!(reported as f32, smallest);
    assert!(smallest > 0.0 && smallest < 2.0, "{smallest}");
    assert!(deltaspace_map::figures::Metric::from_name("sigma_min").is_some());
}

#[test]
fn summary_only_writes_no_arrays() {
    let (dir, text) = cpu_map_ok(&["--step", "8", "--summary-only"]);
    assert!(dir.path().join("summary.json").exists());
    assert!(!dir.path().join("workspace.vti").exists());
    assert!(!dir.path().join("lci.npy").exists());
    assert!(text.contains("Ø360 mm cylinder"), "{text}");
}

/// `cpu_map(args)` fails, and its message holds every one of `needles`.
fn refused(args: &[&str], needles: &[&str]) {
    let output = cpu_map(args);
    assert!(!output.status.success(), "{args:?} was accepted");
    let message = stderr(&output);
    for needle in needles {
        assert!(
            message.contains(needle),
            "{args:?}: '{needle}' not in: {message}"
        );
    }
}

#[test]
fn bad_steps_and_boxes_are_refused() {
    let cases: [(&[&str], &[&str]); 9] = [
        (
            &["--step", "0"],
            &["--step 0", "accepted a grid step in (0, 1e6] mm"],
        ),
        (&["--step", "-2"], &["--step -2"]),
        (&["--step", "NaN"], &["--step NaN"]),
        (&["--step", "inf"], &["--step inf"]),
        (
            &["--box", "10,-10,-10,10,300,400"],
            &["x range [10, -10]", "x0 < x1"],
        ),
        (&["--box", "-10,10,5,5,300,400"], &["y range [5, 5]"]),
        (&["--box", "1,2,3"], &["expected 6 values"]),
        (&["--cylinder-diameter", "-5"], &["--cylinder-diameter -5"]),
        (&["--near-type1", "2"], &["--near-type1 2", "[0, 1]"]),
    ];
    for (args, needles) in cases {
        refused(args, needles);
    }
}

#[test]
fn a_full_map_too_large_is_refused_up_front() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("big");
    let start = std::time::Instant::now();
    refused(
        &["--step", "0.05", "--out", out.to_str().unwrap()],
        &["MiB", "--summary-only"],
    );
    assert!(
        start.elapsed().as_secs() < 30,
        "refusal must come before any evaluation"
    );
    assert!(!out.exists(), "nothing is written for a refused map");
}

#[test]
fn an_empty_workspace_is_reported_without_nan() {
    // A box above the base plane (z < 0): nothing there is reachable.
    let (dir, stdout) = cpu_map_ok(&["--step", "10", "--box", "-100,100,-100,100,-300,-100"]);
    assert!(stdout.contains("EMPTY"));
    // A grid too coarse for the workspace is blamed on the step, not on the robot.
    let (_coarse_dir, coarse) = cpu_map_ok(&["--step", "500"]);
    assert!(
        coarse.contains("EMPTY") && coarse.contains("try a finer --step"),
        "{coarse}"
    );
    let text = std::fs::read_to_string(dir.path().join("summary.json")).unwrap();
    assert!(!text.to_lowercase().contains("nan"), "{text}");
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(json["reachable"], 0);
    assert!(json["gci"].is_null(), "{json}");
    assert!(json["z_range_mm"].is_null());
    // A rod too short to assemble the robot at all: a clear error naming rod_length.
    let robot = dir.path().join("short.toml");
    let toml = LinearGeometry::igus_delta_360()
        .to_toml()
        .replace("rod_length = 400.0", "rod_length = 50.0");
    std::fs::write(&robot, toml).unwrap();
    refused(
        &["--robot", robot.to_str().unwrap()],
        &["rod_length", "cannot be assembled"],
    );
}

#[test]
fn an_unwritable_out_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("a-file");
    std::fs::write(&file, "not a folder").unwrap();
    let inside = file.join("out");
    refused(
        &["--step", "10", "--out", inside.to_str().unwrap()],
        &["a-file"],
    );
}

#[test]
fn explicit_gpu_without_adapter_is_an_error() {
    let output = common::deltaspace(&common::MAP_ON_A_MISSING_ADAPTER);
    assert!(!output.status.success());
    let message = stderr(&output);
    assert!(
        message.contains("no GPU adapter matches --adapter = 'no-such-adapter-xyz'"),
        "{message}"
    );
    assert!(!message.contains("panicked"), "{message}");
}

/// DESIGN §4 / issue 3: a summary-only map of 1024³ samples streams in bounded memory.
#[test]
fn summary_only_1024_cubed_stays_under_1_gib() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let stdout = ok(&common::deltaspace(&[
        "map",
        "--summary-only",
        "--json",
        "--step",
        "0.5",
        "--box",
        "-256,255.5,-256,255.5,250,761.5",
        "--out",
        out,
    ]));
    let json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(json["dims"], serde_json::json!([1024, 1024, 1024]));
    assert_eq!(json["samples"].as_u64(), Some(1 << 30));
    let peak = json["run"]["peak_rss_mib"]
        .as_f64()
        .expect("peak RSS is known on Linux");
    eprintln!(
        "1024³ summary-only: peak RSS {peak:.1} MiB, {} s on {}",
        json["seconds"], json["adapter"]
    );
    assert!(peak < 1024.0, "peak RSS {peak} MiB");
    assert!(json["reachable"].as_u64().unwrap() > 1_000_000);
}

/// The new folder is built beside the old one and swapped in: a run killed in mid-write
/// leaves no file in the folder half-written (the folder is as it was, or whole), its
/// temporaries beside it; the next run clears them.
#[test]
fn a_kill_in_mid_write_leaves_no_half_file() {
    let dir = tempfile::tempdir().unwrap();
    let out_path = dir.path().join("out");
    let out = out_path.to_str().unwrap();
    let mut child = common::command(&[
        "map",
        "--backend",
        "cpu",
        "--step",
        "1.5",
        "--no-render",
        "--out",
        out,
    ])
    .stdout(std::process::Stdio::null())
    .stderr(std::process::Stdio::null())
    .spawn()
    .unwrap();
    let partial_seen = (0..6000).any(|_| {
        std::thread::sleep(std::time::Duration::from_millis(5));
        std::fs::read_dir(dir.path())
            .unwrap()
            .flatten()
            .any(|e| e.file_name().to_string_lossy().ends_with(".partial"))
    });
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        partial_seen,
        "the run finished before a temporary file was seen"
    );
    for entry in std::fs::read_dir(&out_path).unwrap().flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.ends_with(".npy") {
            read_npy(&entry.path()).unwrap_or_else(|err| panic!("{name} is not whole: {err}"));
        } else if name.ends_with(".json") {
            serde_json::from_str::<serde_json::Value>(
                &std::fs::read_to_string(entry.path()).unwrap(),
            )
            .unwrap_or_else(|err| panic!("{name} is not whole: {err}"));
        } else if name.ends_with(".vti") {
            read_vti(&entry.path()).unwrap_or_else(|err| panic!("{name} is not whole: {err}"));
        } else {
            assert!(
                name.ends_with(".csv") || name.ends_with(".toml") || name == deltaspace_map::MARKER,
                "unexpected {name}"
            );
        }
    }
    // The next run removes what the killed one left.
    ok(&cpu_map(&["--step", "10", "--no-render", "--out", out]));
    no_partial_files(dir.path());
    no_partial_files(&out_path);
}
