//! The built `deltaspace traj`: the seed's example end to end (text, --json, files), the
//! exit code for violations, and bad input.

mod common;

use std::path::{Path, PathBuf};

use common::Run;

/// Runs `deltaspace traj` with `args` in `dir` (also its XDG_RUNTIME_DIR).
fn traj(dir: &Path, args: &[&str]) -> Run {
    common::run_cli(dir, &[&["traj"], args].concat(), "")
}

/// [`traj`] of the seed's example waypoints (examples/seed-pick.toml), with `args`.
fn traj_seed(dir: &Path, args: &[&str]) -> Run {
    let waypoints = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("examples/seed-pick.toml")
        .display()
        .to_string();
    traj(dir, &[&["--waypoints", waypoints.as_str()], args].concat())
}

fn number(value: &serde_json::Value) -> f64 {
    value
        .as_f64()
        .unwrap_or_else(|| panic!("a number: {value}"))
}

fn check_png(path: &Path) {
    let image = image::open(path).unwrap_or_else(|err| panic!("{}: {err}", path.display()));
    assert!(
        image.width() >= 1000 && image.height() >= 600,
        "{}",
        path.display()
    );
    // Not blank: a drawn figure has many distinct colours.
    let rgb = image.to_rgb8();
    let mut colours: Vec<[u8; 3]> = rgb.pixels().step_by(97).map(|p| p.0).collect();
    colours.sort_unstable();
    colours.dedup();
    assert!(colours.len() > 20, "{} looks empty", path.display());
}

#[test]
fn seed_example_prints_the_report_and_writes_every_file() {
    let dir = tempfile::tempdir().unwrap();
    let run = traj_seed(dir.path(), &["--robot", "igus-delta-360"]);
    assert_eq!(run.code, Some(0), "{}{}", run.stdout, run.stderr);
    for expected in [
        "t_accel = 7.000000000 s",
        "t_total = 25.571428571 s",
        "v_cruise = (1.076923077, -7.000000000, 0.000000000) mm/s",
        "t_accel = 3.000000000 s",
        "t_total = 11.333333333 s",
        "violations: none",
    ] {
        assert!(run.stdout.contains(expected), "{expected}: {}", run.stdout);
    }
    // The default output folder.
    let out = dir.path().join("deltaspace-out/igus-delta-360/traj");
    let csv = std::fs::read_to_string(out.join("samples.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(
        header.starts_with("t_s,segment,mode,x_mm,y_mm,z_mm,vx_mm_s"),
        "{header}"
    );
    assert_eq!(
        csv.lines().count() - 1,
        36926,
        "one row per 1 ms sample and the end"
    );
    assert!(!csv.contains("NaN") && !csv.contains("inf"));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    let segments = report["segments"].as_array().unwrap();
    assert_eq!(segments.len(), 2);
    assert_eq!(segments[0]["mode"], "linear");
    assert!((number(&segments[0]["t_total"]) - 179.0 / 7.0).abs() < 1e-9);
    assert!((number(&segments[0]["v_cruise"][0]) - 14.0 / 13.0).abs() < 1e-9);
    assert!((number(&segments[1]["v_cruise"][2]) - 3.0).abs() < 1e-9);
    for key in ["duration", "max_joint_speed", "min_lci", "t_accel"] {
        assert!(segments[1][key].is_number(), "{key}");
    }
    assert_eq!(report["violations"]["count"], 0);
    check_png(&out.join("velocities.png"));
    check_png(&out.join("path.png"));
}

#[test]
fn json_prints_what_report_json_holds() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let out_arg = out.display().to_string();
    let run = traj_seed(dir.path(), &["--out", &out_arg, "--json", "--dt", "0.01"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let printed: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(printed, written);
    assert_eq!(printed["planner"], "seed");
    assert_eq!(printed["dt"], 0.01);
}

#[test]
fn the_seeds_move_j_breaks_its_own_limit_and_exits_4() {
    let dir = tempfile::tempdir().unwrap();
    let run = traj_seed(dir.path(), &["--mode", "joint", "--out", "o", "--json"]);
    assert_eq!(run.code, Some(4), "{}", run.stderr);
    let report: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    let first = &report["violations"]["first"];
    assert_eq!(first["check"], "segment_v_max");
    assert_eq!(
        (first["segment"].as_u64(), first["leg"].as_u64()),
        (Some(1), Some(1))
    );
    assert!(number(&first["value"]) > 3.0);
    assert!(
        number(&report["segments"][0]["max_chord_deviation"]) > 1.0,
        "moveJ curves"
    );
    // The corrected planner keeps the limits: exit 0.
    let fixed = traj_seed(
        dir.path(),
        &["--mode", "joint", "--planner", "trapezoid", "--out", "o"],
    );
    assert_eq!(fixed.code, Some(0), "{}{}", fixed.stdout, fixed.stderr);
}

#[test]
fn drive_limits_and_min_lci_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("fast.toml");
    std::fs::write(
        &file,
        "mode = \"linear\"\nv_max = 100\na_max = 1000\njoint_v_max = [40, 40, 40]\n\
         points = [[-60, 40, 405], [-40, -90, 405]]\n",
    )
    .unwrap();
    let path = file.display().to_string();
    let run = traj(dir.path(), &["--waypoints", &path, "--out", "o"]);
    assert_eq!(run.code, Some(4), "{}{}", run.stdout, run.stderr);
    assert!(run.stdout.contains("joint_v_max"), "{}", run.stdout);
    let run = traj(
        dir.path(),
        &[
            "--waypoints",
            &path,
            "--out",
            "o",
            "--min-lci",
            "0.9",
            "--json",
        ],
    );
    let report: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    let checks: Vec<&str> = report["violations"]["by_check"]
        .as_array()
        .unwrap()
        .iter()
        .map(|g| g["check"].as_str().unwrap())
        .collect();
    assert!(
        checks.contains(&"min_lci") && checks.contains(&"joint_v_max"),
        "{checks:?}"
    );
    assert_eq!(
        report["violations"]["first"]["t"], 0.0,
        "lci < 0.9 from the start"
    );
}

#[test]
fn bad_input_exits_1_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "mode = \"linear\"\na_max = 1\npoints = [[0, 0, 400], [1, 0, 400]]\n",
            "`v_max`",
        ),
        (
            "mode = \"linear\"\nv_max = 0\na_max = 1\npoints = [[0, 0, 400], [1, 0, 400]]\n",
            "`v_max`",
        ),
        (
            "mode = \"sideways\"\nv_max = 1\na_max = 1\npoints = [[0, 0, 400], [1, 0, 400]]\n",
            "`mode`",
        ),
        (
            "mode = \"linear\"\nv_max = 1\na_max = 1\npoints = [[0, 0, 400]]\n",
            "`points`",
        ),
    ];
    for (index, (text, field)) in cases.iter().enumerate() {
        let file = dir.path().join(format!("bad{index}.toml"));
        std::fs::write(&file, text).unwrap();
        let path = file.display().to_string();
        let run = traj(dir.path(), &["--waypoints", &path, "--out", "o"]);
        run.assert_exit(1, &[field]);
        assert!(!run.stderr.contains("panicked"), "{}", run.stderr);
    }
    traj(dir.path(), &["--waypoints", "nowhere.toml"]).assert_exit(1, &["nowhere.toml"]);
    traj_seed(dir.path(), &["--dt", "0"]).assert_exit(1, &["--dt"]);
    // A coarse step would step over the peaks it checks (two samples, "violations: none").
    for dt in ["100", "1e308", "0.011"] {
        traj_seed(dir.path(), &["--dt", dt]).assert_exit(1, &["--dt", "(0, 0.01] s"]);
    }
    let seed_zero = dir.path().join("still.toml");
    std::fs::write(
        &seed_zero,
        "planner = \"seed\"\nmode = \"linear\"\nv_max = 1\na_max = 1\npoints = [[0, 0, 400], [0, 0, 400]]\n",
    )
    .unwrap();
    let path = seed_zero.display().to_string();
    traj(dir.path(), &["--waypoints", &path, "--out", "o"]).assert_exit(1, &["0/0"]);
}

#[test]
fn help_documents_the_exit_codes() {
    let dir = tempfile::tempdir().unwrap();
    let run = traj(dir.path(), &["--help"]);
    assert_eq!(run.code, Some(0));
    assert!(
        run.stdout
            .contains("4 planned and written, but some sample broke a check"),
        "{}",
        run.stdout
    );
    assert!(run.stdout.contains("--min-lci") && run.stdout.contains("--dt"));
}

/// The folder's files are one set: a run that fails on the way (here a figure's path is a
/// folder) replaces none of them, and leaves no temporary.
#[test]
fn a_failed_run_replaces_none_of_the_folders_files() {
    let dir = tempfile::tempdir().unwrap();
    traj_seed(dir.path(), &["--out", "o"]).assert_exit(0, &[]);
    let out = dir.path().join("o");
    let read = |name: &str| std::fs::read(out.join(name)).unwrap();
    let before = (
        read("samples.csv"),
        read("report.json"),
        read("velocities.png"),
    );
    std::fs::remove_file(out.join("path.png")).unwrap();
    std::fs::create_dir(out.join("path.png")).unwrap();
    traj_seed(dir.path(), &["--out", "o", "--dt", "0.005"])
        .assert_exit(1, &["path.png: is a folder"]);
    assert_eq!(
        (
            read("samples.csv"),
            read("report.json"),
            read("velocities.png")
        ),
        before
    );
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "forces.png",
            "path.png",
            "report.json",
            "samples.csv",
            "velocities.png"
        ]
    );
}
