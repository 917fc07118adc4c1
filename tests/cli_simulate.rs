//! The built `deltaspace simulate`: the seed's example at 2 g end to end (files, --json),
//! saturation (where and how long, exit 4), stops, and bad input naming its field.

mod common;

use std::path::{Path, PathBuf};

use common::{parse_csv, Run};

fn example(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
        .display()
        .to_string()
}

/// `deltaspace simulate --waypoints WAYPOINTS --out DIR/out ARGS --json` in `dir`.
fn simulate(dir: &Path, waypoints: &str, args: &[&str]) -> (Run, Option<serde_json::Value>) {
    let out = dir.join("out").display().to_string();
    let base = [
        "simulate",
        "--waypoints",
        waypoints,
        "--out",
        out.as_str(),
        "--json",
    ];
    let run = common::run_cli(dir, &[&base[..], args].concat(), "");
    let json = serde_json::from_str(&run.stdout).ok();
    (run, json)
}

/// `deltaspace simulate --batch SPEC --backend cpu ARGS` in `dir`.
fn batch(dir: &Path, spec: &Path, args: &[&str]) -> Run {
    let spec = spec.display().to_string();
    let base = ["simulate", "--batch", spec.as_str(), "--backend", "cpu"];
    common::run_cli(dir, &[&base[..], args].concat(), "")
}

fn numbers(value: &serde_json::Value) -> Vec<f64> {
    value
        .as_array()
        .unwrap_or_else(|| panic!("an array: {value}"))
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect()
}

#[test]
fn the_seed_example_at_2g_follows_and_writes_every_file() {
    let dir = tempfile::tempdir().unwrap();
    let (run, json) = simulate(dir.path(), &example("seed-pick-2g.toml"), &[]);
    assert_eq!(run.code, Some(0), "{}{}", run.stdout, run.stderr);
    let report = json.expect("--json prints the report");
    let tracking = &report["tracking_error_mm"];
    let (max, rms) = (
        tracking["max"].as_f64().unwrap(),
        tracking["rms"].as_f64().unwrap(),
    );
    assert!(max > 0.0 && max < 0.01 && rms <= max, "{tracking}");
    assert_eq!(numbers(&report["effort_max"]).len(), 3);
    assert_eq!(numbers(&report["saturated_s"]), vec![0.0; 3]);
    assert_eq!(report["outcome"], "ok");
    assert_eq!(report["controller"], "computed-effort");
    // Two segments and the settling phase, each with its error.
    let segments = report["segments"].as_array().unwrap();
    assert_eq!(segments.len(), 3, "{segments:?}");
    assert_eq!(segments[2]["segment"], "settle");
    assert!(report["final_error_mm"].as_f64().unwrap() < 1e-6);
    for file in ["samples.csv", "report.json", "tracking.png", "efforts.png"] {
        let path = dir.path().join("out").join(file);
        assert!(path.is_file(), "{}", path.display());
    }
    let text = std::fs::read_to_string(dir.path().join("out/samples.csv")).unwrap();
    let (header, rows) = parse_csv(&text);
    assert_eq!(header[0], "t_s");
    for column in ["x_cmd_mm", "x_mm", "error_mm", "e1_mm", "F1", "sat3"] {
        assert!(header.iter().any(|h| h == column), "{column}");
    }
    // Every millisecond of the 0.252 s plan and its 0.2 s of settling, and the end.
    assert!((452..=454).contains(&rows.len()), "{}", rows.len());
    let saved: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("out/report.json")).unwrap())
            .unwrap();
    assert_eq!(saved["tracking_error_mm"], report["tracking_error_mm"]);
}

#[test]
fn a_move_too_fast_for_the_effort_limit_saturates_and_says_where() {
    let dir = tempfile::tempdir().unwrap();
    let (run, json) = simulate(
        dir.path(),
        &example("seed-pick-2g.toml"),
        &["--effort-max", "5"],
    );
    assert_eq!(run.code, Some(4), "{}", run.stderr);
    let report = json.unwrap();
    assert_eq!(report["outcome"], "saturated");
    assert_eq!(report["effort_limit_n"], 5.0);
    let saturated = numbers(&report["saturated_s"]);
    assert!(saturated.iter().all(|&s| s > 0.01), "{saturated:?}");
    let stretches = report["saturations"].as_array().unwrap();
    assert!(!stretches.is_empty());
    // The stretches add up to each actuator's time in saturation, and name a segment.
    for actuator in 1..=3 {
        let total: f64 = stretches
            .iter()
            .filter(|s| s["actuator"] == actuator)
            .map(|s| s["duration_s"].as_f64().unwrap())
            .sum();
        assert!(
            (total - saturated[actuator - 1]).abs() < 1e-9 + 1e-4 * 3.0,
            "{actuator}: {total}"
        );
    }
    assert!(stretches
        .iter()
        .all(|s| ["1", "2", "settle"].contains(&s["segment"].as_str().unwrap())));
    // Never more time in saturation than was simulated: with a limit of 1e-9 N every step
    // saturates, and the time is the whole run's to the bit (a sum of dt's was 8.6e-16 over).
    let (_, always) = simulate(
        dir.path(),
        &example("seed-pick-2g.toml"),
        &["--effort-max", "1e-9"],
    );
    let always = always.unwrap();
    let simulated = always["simulated_s"].as_f64().unwrap();
    for s in numbers(&always["saturated_s"]) {
        assert!(s <= simulated && s > 0.99 * simulated, "{s} of {simulated}");
    }
    assert!(numbers(&report["effort_max"])
        .iter()
        .all(|&e| (e - 5.0).abs() < 1e-12));
    // samples.csv flags the same actuators.
    let text = std::fs::read_to_string(dir.path().join("out/samples.csv")).unwrap();
    let (header, rows) = parse_csv(&text);
    let sat = header.iter().position(|h| h == "sat1").unwrap();
    assert!(rows.iter().any(|row| row[sat] == "1"));
    // The seed's own slow example stays far under the same limit.
    let (slow, json) = simulate(
        dir.path(),
        &example("seed-pick.toml"),
        &["--effort-max", "5", "--step", "1e-3", "--dt", "0.01"],
    );
    assert_eq!(slow.code, Some(0), "{}", slow.stderr);
    assert_eq!(json.unwrap()["outcome"], "ok");
}

#[test]
fn a_run_that_leaves_the_workspace_or_nears_type2_stops_with_exit_4() {
    let dir = tempfile::tempdir().unwrap();
    // Free carriages: the platform falls until a carriage leaves its stroke.
    let (run, json) = simulate(
        dir.path(),
        &example("seed-pick-2g.toml"),
        &["--controller", "none", "--settle", "2"],
    );
    assert_eq!(run.code, Some(4), "{}", run.stderr);
    let report = json.unwrap();
    assert_eq!(report["outcome"], "stopped");
    assert_eq!(report["stopped"]["kind"], "left_workspace");
    let t = report["stopped"]["t_s"].as_f64().unwrap();
    assert!(t > 0.0 && t < 2.2, "{t}");
    assert!(report["stopped"]["message"]
        .as_str()
        .unwrap()
        .contains("stroke"));
    // A t2 threshold above the whole path stops it at once.
    let (run, json) = simulate(
        dir.path(),
        &example("seed-pick-2g.toml"),
        &["--settle", "0"],
    );
    assert_eq!(run.code, Some(0));
    drop(json);
    let waypoints = dir.path().join("t2.toml");
    let text = std::fs::read_to_string(example("seed-pick-2g.toml")).unwrap()
        + "\n[control]\nt2_min = 0.999\n";
    std::fs::write(&waypoints, text).unwrap();
    let (run, json) = simulate(dir.path(), &waypoints.display().to_string(), &[]);
    assert_eq!(run.code, Some(4), "{}", run.stderr);
    let report = json.unwrap();
    assert_eq!(report["stopped"]["kind"], "near_type2");
    assert_eq!(report["stopped"]["t_s"], 0.0);
}

#[test]
fn control_tables_and_flags_are_checked_and_named() {
    let dir = tempfile::tempdir().unwrap();
    let base = std::fs::read_to_string(example("seed-pick-2g.toml")).unwrap();
    let cases: [(&str, &[&str], &[&str]); 9] = [
        (
            "[control]\nkpp = 1\n",
            &[],
            &["unknown field `control.kpp`"],
        ),
        ("[control]\nkp = -1\n", &[], &["`control.kp` = -1", "N/mm"]),
        (
            "[control]\ncontroller = \"pid\"\n",
            &[],
            &["control.controller", "pd-gravity"],
        ),
        (
            "[control]\ndt_s = 0.5\n",
            &[],
            &["control.dt_s", "[1e-6, 1e-3]"],
        ),
        (
            "[control]\ncontrol_period_s = 0.00015\n",
            &[],
            &["control.control_period_s", "whole multiple"],
        ),
        (
            "",
            &["--payload-error", "-1"],
            &["--payload-error", "plant's payload"],
        ),
        ("", &["--effort-max", "0"], &["--effort-max", "(0, 1e9] N"]),
        ("", &["--dt", "0.00015"], &["--dt", "whole multiple"]),
        (
            "",
            &["--model-mass-scale", "nan"],
            &["--model-mass-scale", "[1e-3, 1e3]"],
        ),
    ];
    for (index, (table, args, needles)) in cases.iter().enumerate() {
        let path = dir.path().join(format!("case{index}.toml"));
        std::fs::write(&path, format!("{base}\n{table}")).unwrap();
        let (run, _) = simulate(dir.path(), &path.display().to_string(), args);
        run.assert_exit(1, needles);
    }
    // Refused before any work: a plan that leaves the workspace, gains too stiff for the
    // step, flags of batches on a single run, and an --out that is a file.
    let outside = dir.path().join("outside.toml");
    std::fs::write(
        &outside,
        "planner = \"trapezoid\"\nmode = \"linear\"\nv_max = [100, 100, 100]\n\
         a_max = [1000, 1000, 1000]\npoints = [[0, 0, 400], [300, 0, 400]]\n",
    )
    .unwrap();
    let (run, _) = simulate(dir.path(), &outside.display().to_string(), &[]);
    run.assert_exit(
        1,
        &[
            "`points`",
            "leaves the workspace at t = 2.049",
            "stroke_max",
        ],
    );
    let (run, _) = simulate(
        dir.path(),
        &example("seed-pick-2g.toml"),
        &["--kp", "1e6", "--kd", "1"],
    );
    run.assert_exit(
        1,
        &[
            "--kp = 1000000 is out of range: accepted kp <= 205700 N/mm",
            "or an integration step <= 0.00004536 s",
            "(0.0001 s, the default)",
        ],
    );
    let (run, _) = simulate(
        dir.path(),
        &example("seed-pick-2g.toml"),
        &[
            "--kp",
            "100",
            "--kd",
            "0.1",
            "--control-period",
            "0.01",
            "--dt",
            "0.01",
        ],
    );
    run.assert_exit(
        1,
        &[
            "--kp = 100 is out of range: accepted kp <= 20.57 N/mm",
            "or a control period <= 0.004536 s (--control-period)",
        ],
    );
    let (run, _) = simulate(
        dir.path(),
        &example("seed-pick-2g.toml"),
        &["--compare-cpu"],
    );
    run.assert_exit(1, &["--compare-cpu", "only with --batch"]);
    let file = dir.path().join("a-file");
    std::fs::write(&file, "x").unwrap();
    let file = file.display().to_string();
    let run = common::run_cli(
        dir.path(),
        &[
            "simulate",
            "--waypoints",
            &example("seed-pick-2g.toml"),
            "--out",
            &file,
        ],
        "",
    );
    run.assert_exit(1, &["--out", "exists and is not a folder"]);
    // A robot without [masses] has no dynamics to simulate.
    let robot = dir.path().join("bare.toml");
    let printed = common::run_cli(dir.path(), &["robots", "igus-delta-360"], "").stdout;
    let bare: String = printed.split("[masses]").next().unwrap().to_string();
    std::fs::write(&robot, bare).unwrap();
    let (run, _) = simulate(
        dir.path(),
        &example("seed-pick-2g.toml"),
        &["--robot", &robot.display().to_string()],
    );
    run.assert_exit(1, &["[masses]"]);
}

#[test]
fn a_batch_on_the_cpu_writes_one_row_per_variation() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("batch.toml");
    std::fs::write(
        &spec,
        format!(
            "waypoints = {:?}\n[control]\nsettle_s = 0.05\n[vary]\npayload_error_kg = [0, 0.5]\nkp = {{ start = 5, stop = 15, step = 5 }}\n",
            example("seed-pick-2g.toml")
        ),
    )
    .unwrap();
    let out = dir.path().join("batch").display().to_string();
    let run = batch(dir.path(), &spec, &["--out", &out, "--json"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let summary: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    assert_eq!(summary["runs"], 6);
    assert_eq!(summary["rate"]["backend"], "cpu");
    assert!(summary["rate"]["runs_per_s"].as_f64().unwrap() > 0.0);
    let text = std::fs::read_to_string(dir.path().join("batch/results.csv")).unwrap();
    let (header, rows) = parse_csv(&text);
    assert_eq!(rows.len(), 6);
    let kp = header.iter().position(|h| h == "kp").unwrap();
    let error = header.iter().position(|h| h == "payload_error_kg").unwrap();
    let tracking = header.iter().position(|h| h == "tracking_max_mm").unwrap();
    assert_eq!(
        rows.iter().map(|r| r[kp].as_str()).collect::<Vec<_>>(),
        ["5", "10", "15", "5", "10", "15"]
    );
    // An unknown payload tracks worse, and stiffer gains track it better.
    let value = |row: &Vec<String>| row[tracking].parse::<f64>().unwrap();
    assert!(rows[3..]
        .iter()
        .zip(&rows[..3])
        .all(|(heavy, light)| value(heavy) > value(light)));
    assert!(value(&rows[5]) < value(&rows[3]));
    assert_eq!(rows[3][error], "0.5");
    // Each row equals the single run with the same values.
    let (single, json) = simulate(
        dir.path(),
        &example("seed-pick-2g.toml"),
        &[
            "--kp",
            "10",
            "--kd",
            &rows[4][header.iter().position(|h| h == "kd").unwrap()],
            "--payload-error",
            "0.5",
            "--settle",
            "0.05",
        ],
    );
    assert_eq!(single.code, Some(0), "{}", single.stderr);
    let single_max = json.unwrap()["tracking_error_mm"]["max"].as_f64().unwrap();
    assert!(
        (single_max - value(&rows[4])).abs() <= 1e-9 * single_max,
        "{single_max} vs {}",
        rows[4][tracking]
    );
    // A bad spec names its key.
    std::fs::write(&spec, "waypoints = \"x.toml\"\n[vary]\nmass = [1]\n").unwrap();
    let run = batch(dir.path(), &spec, &[]);
    run.assert_exit(1, &["unknown field `vary.mass`"]);
}
