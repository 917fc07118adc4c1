//! What the built `simulate` says about its inputs: each gain's own source (given, and
//! where, or the bandwidth) and a note where one gain setting makes another moot; a
//! massless plant blamed on the robot file; NaN and infinities refused with the field's own
//! range; a batch spec's counts, and the run and key that make a run too stiff; times,
//! counts and the settings a range depends on printed as they are.

mod common;

use std::path::Path;

use common::Run;
use deltaspace_map::simulation::summary_text::seconds;

/// The seed's pick at 2 g, two points.
const PICK: &str = "planner = \"trapezoid\"\nmode = \"linear\"\noffset = [0, 0, 70]\n\
                    points = [[-60, 40, 335], [-40, -90, 335]]\nv_max = 1000\na_max = 19620\n";

fn write(dir: &Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

/// `deltaspace simulate ARGS --out DIR/out` in `dir`.
fn simulate(dir: &Path, args: &[&str]) -> Run {
    let out = dir.join("out").display().to_string();
    let base = ["simulate", "--out", out.as_str()];
    common::run_cli(dir, &[&base[..], args].concat(), "")
}

/// `deltaspace simulate --batch SPEC --backend cpu ARGS --out DIR/batch` in `dir`.
fn batch(dir: &Path, spec: &str, args: &[&str]) -> Run {
    let out = dir.join("batch").display().to_string();
    let base = [
        "simulate",
        "--batch",
        spec,
        "--backend",
        "cpu",
        "--out",
        out.as_str(),
    ];
    common::run_cli(dir, &[&base[..], args].concat(), "")
}

fn report(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("out/report.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

#[test]
fn each_gain_reports_its_own_source() {
    let dir = tempfile::tempdir().unwrap();
    let pick = write(dir.path(), "pick.toml", PICK);
    let quick = ["--waypoints", pick.as_str(), "--settle", "0.01"];
    // kp given, kd from the bandwidth: was `source: "bandwidth"` and "(bandwidth)" alone.
    let run = simulate(dir.path(), &[&quick[..], &["--kp", "5"]].concat());
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert!(
        run.stdout.contains(
            "kp 5.0000 N/mm (given: --kp), kd 0.16405 N·s/mm (from the bandwidth: 20 Hz, ζ 1)"
        ),
        "{}",
        run.stdout
    );
    assert!(!run.stderr.contains("note:"), "{}", run.stderr);
    let gains = &report(dir.path())["gains"];
    assert_eq!(gains["source"], "mixed");
    assert_eq!(gains["kp_source"], "given");
    assert_eq!(gains["kd_source"], "bandwidth");
    assert_eq!(gains["kp_given_by"], "--kp");
    assert!(gains.get("kd_given_by").is_none(), "{gains}");
    assert_eq!(gains["kp_n_per_mm"], 5.0);
    // Both from the bandwidth.
    let run = simulate(dir.path(), &quick);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert!(
        run.stdout
            .contains("kd 0.16405 N·s/mm (from the bandwidth: 20 Hz, ζ 1), step"),
        "{}",
        run.stdout
    );
    let gains = &report(dir.path())["gains"];
    assert_eq!(gains["source"], "bandwidth");
    assert_eq!(gains["kp_source"], "bandwidth");
    assert_eq!(gains["kd_source"], "bandwidth");
    let default_kd = gains["kd_n_s_per_mm"].as_f64().unwrap();
    // Both given, one in the file and one by flag; the file's effort limit named as its key.
    let file = write(
        dir.path(),
        "given.toml",
        &format!("{PICK}[control]\nkp = 5\neffort_max_n = 100\n"),
    );
    let run = simulate(
        dir.path(),
        &["--waypoints", &file, "--settle", "0.01", "--kd", "0.1"],
    );
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert!(
        run.stdout
            .contains("kp 5.0000 N/mm (given: control.kp), kd 0.10000 N·s/mm (given: --kd)"),
        "{}",
        run.stdout
    );
    let report = report(dir.path());
    assert_eq!(report["gains"]["source"], "given");
    assert_eq!(report["gains"]["kp_given_by"], "control.kp");
    assert_eq!(report["gains"]["kd_given_by"], "--kd");
    // Was "--effort-max", a flag the user never typed.
    assert_eq!(report["effort_limit_source"], "control.effort_max_n");
    assert!(run
        .stdout
        .contains("effort limit 100 N (control.effort_max_n)"));
    assert!(default_kd > 0.1);
}

#[test]
fn a_gain_setting_that_another_makes_moot_gets_a_note() {
    let dir = tempfile::tempdir().unwrap();
    let file = write(
        dir.path(),
        "kp-and-bandwidth.toml",
        &format!("{PICK}[control]\nkp = 5\nbandwidth_hz = 10\n"),
    );
    let quick = ["--waypoints", file.as_str(), "--settle", "0.01"];
    // kp given: the bandwidth sets kd alone (at 10 Hz, half the 20 Hz default's).
    let run = simulate(dir.path(), &quick);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let note = format!(
        "note: kp is given (control.kp), so control.bandwidth_hz = 10 Hz ({file}) sets kd \
         alone (kd = 2ζ·m·ω): the loop's natural frequency is √(kp/m), not 10 Hz"
    );
    assert!(run.stderr.contains(&note), "{}", run.stderr);
    assert!(run.stdout.contains("(from the bandwidth: 10 Hz, ζ 1)"));
    let gains = report(dir.path())["gains"].clone();
    assert_eq!(gains["kd_source"], "bandwidth");
    assert!((gains["kd_n_s_per_mm"].as_f64().unwrap() - 0.16405 / 2.0).abs() < 1e-5);
    // Both given: the bandwidth is ignored, and said to be.
    let run = simulate(dir.path(), &[&quick[..], &["--kd", "0.1"]].concat());
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let ignored = format!(
        "note: control.bandwidth_hz = 10 Hz ({file}) is ignored: kp and kd are both given \
         (control.kp, --kd)"
    );
    assert!(run.stderr.contains(&ignored), "{}", run.stderr);
    let notes = report(dir.path())["notes"].clone();
    assert_eq!(notes.as_array().map(Vec::len), Some(1), "{notes}");
    // kd given: kp = m·ω² does not depend on the damping ratio.
    let file = write(
        dir.path(),
        "kd-and-damping.toml",
        &format!("{PICK}[control]\nkd = 0.1\ndamping_ratio = 0.7\n"),
    );
    let run = simulate(dir.path(), &["--waypoints", &file, "--settle", "0.01"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert!(
        run.stderr.contains(&format!(
            "note: control.damping_ratio = 0.7 ({file}) is ignored: kd is given (control.kd)"
        )),
        "{}",
        run.stderr
    );
    // A batch: the spec's bandwidth with both gains varied, named in the spec; the waypoint
    // file's, named in the waypoint file.
    let waypoints = write(
        dir.path(),
        "pick-10hz.toml",
        &format!("{PICK}[control]\nbandwidth_hz = 10\n"),
    );
    let spec = write(
        dir.path(),
        "spec.toml",
        "waypoints = \"pick-10hz.toml\"\n[control]\nsettle_s = 0.01\ndamping_ratio = 0.7\n\
         [vary]\nkp = [5]\nkd = [0.1]\n",
    );
    let run = batch(dir.path(), &spec, &[]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    for needle in [
        format!(
            "note: control.bandwidth_hz = 10 Hz ({waypoints}) is ignored: kp and kd are both \
             given (vary.kp, vary.kd)"
        ),
        format!("note: control.damping_ratio = 0.7 ({spec}) is ignored"),
    ] {
        assert!(run.stderr.contains(&needle), "{needle}: {}", run.stderr);
    }
}

#[test]
fn a_massless_plant_is_the_robot_files() {
    let dir = tempfile::tempdir().unwrap();
    let pick = write(dir.path(), "pick.toml", PICK);
    let printed = common::run_cli(dir.path(), &["robots", "igus-delta-360"], "").stdout;
    let massless: String = printed
        .lines()
        .map(|line| match line.split_once(" = ") {
            Some((key, _)) if ["slider_kg", "rod_kg", "platform_kg"].contains(&key) => {
                format!("{key} = 0\n")
            }
            _ => format!("{line}\n"),
        })
        .collect();
    let robot = write(dir.path(), "massless.toml", &massless);
    let expected = format!(
        "error: {robot}: `[masses]`: slider_kg = 0, rod_kg = 0, platform_kg = 0 with a 0 kg \
         payload give the plant a joint-space mass of 0 N·s²/mm at the start, which no \
         effort can move: accepted [masses] with slider_kg, rod_kg or platform_kg > 0 (or a \
         payload > 0)"
    );
    // Was "error: pick.toml: [masses]: …", the waypoint file.
    let run = simulate(dir.path(), &["--robot", &robot, "--waypoints", &pick]);
    run.assert_exit(1, &[&expected]);
    let spec = write(
        dir.path(),
        "spec.toml",
        "waypoints = \"pick.toml\"\nrobot = \"massless.toml\"\n[vary]\nkp = [5]\n",
    );
    batch(dir.path(), &spec, &[]).assert_exit(1, &["error: massless.toml: `[masses]`"]);
    let spec = write(
        dir.path(),
        "spec2.toml",
        "waypoints = \"pick.toml\"\n[vary]\nkp = [5]\n",
    );
    batch(dir.path(), &spec, &["--robot", &robot]).assert_exit(1, &[&expected]);
}

#[test]
fn nan_and_inf_are_refused_with_the_fields_own_range() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, &str, &str); 9] = [
        (
            "[-60, 40, 335]",
            "[nan, 40, 335]",
            "`points[0][0]` = NaN is out of range: accepted a coordinate in [−1e6, 1e6] mm",
        ),
        (
            "offset = [0, 0, 70]",
            "offset = [0, 0, inf]",
            "`offset[2]` = inf is out of range: accepted a coordinate in [−1e6, 1e6] mm",
        ),
        (
            "v_max = 1000",
            "v_max = nan",
            "`v_max` = NaN is out of range: accepted a limit in (0, 1e9] mm/s",
        ),
        (
            "a_max = 19620",
            "a_max = [19620, inf, 19620]",
            "`a_max[1]` = inf is out of range: accepted a limit in (0, 1e9] mm/s²",
        ),
        (
            "a_max = 19620",
            "a_max = 19620\ndwell = nan",
            "`dwell` = NaN is out of range: accepted a time in [0, 1e9] s",
        ),
        (
            "a_max = 19620",
            "a_max = 19620\npayload_kg = nan",
            "`payload_kg` = NaN is out of range: accepted a finite mass in [0, 1e4] kg",
        ),
        (
            "a_max = 19620",
            "a_max = 19620\n[control]\nbandwidth_hz = nan",
            "`control.bandwidth_hz` = NaN is out of range: accepted a frequency in [0.01, 1e4] Hz",
        ),
        (
            "a_max = 19620",
            "a_max = 19620\n[control]\nkp = -inf",
            "`control.kp` = -inf is out of range: accepted a gain in [0, 1e6] N/mm",
        ),
        (
            "a_max = 19620",
            "a_max = 19620\n[control]\ndt_s = nan",
            "`control.dt_s` = NaN is out of range: accepted a step in [1e-6, 1e-3] s",
        ),
    ];
    for (index, (from, to, needle)) in cases.iter().enumerate() {
        assert!(PICK.contains(from), "{from}");
        let file = write(
            dir.path(),
            &format!("case{index}.toml"),
            &PICK.replace(from, to),
        );
        let run = simulate(dir.path(), &["--waypoints", &file]);
        run.assert_exit(1, &[needle]);
        // Was "a finite number of magnitude at most 1e9" for every field.
        assert!(!run.stderr.contains("magnitude"), "{}", run.stderr);
    }
    write(dir.path(), "pick.toml", PICK);
    for (vary, needle) in [
        (
            "kp = [5, nan]",
            "(run 2): vary.kp = NaN is out of range: accepted a gain in [0, 1e6] N/mm",
        ),
        (
            "payload_kg = [inf]",
            "(run 1): vary.payload_kg = inf is out of range: accepted a finite mass in [0, 1e4] kg",
        ),
        (
            "model_mass_scale = [nan]",
            "(run 1): vary.model_mass_scale = NaN is out of range: accepted a factor in [1e-3, 1e3]",
        ),
    ] {
        let spec = write(
            dir.path(),
            "spec.toml",
            &format!("waypoints = \"pick.toml\"\n[vary]\n{vary}\n"),
        );
        let run = batch(dir.path(), &spec, &[]);
        run.assert_exit(1, &[needle]);
        assert!(!run.stderr.contains("magnitude"), "{}", run.stderr);
    }
}

#[test]
fn batch_specs_name_counts_and_the_run_that_is_too_stiff() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "pick.toml", PICK);
    let spec_with = |vary: &str| {
        write(
            dir.path(),
            "spec.toml",
            &format!("waypoints = \"pick.toml\"\n[control]\nsettle_s = 0.01\n[vary]\n{vary}\n"),
        )
    };
    let spec = spec_with("kp = []");
    let run = batch(dir.path(), &spec, &[]);
    // Was "`vary.kp` = 0 is out of range": the 0 is a count.
    run.assert_exit(
        1,
        &[&format!(
            "error: {spec}: `vary.kp`: an empty list (0 values): accepted a list of 1 to \
             100000 values"
        )],
    );
    let run = batch(
        dir.path(),
        &spec_with("kp = { start = 0, stop = 1e6, step = 1e-3 }"),
        &[],
    );
    run.assert_exit(
        1,
        &[
            "`vary.kp`: { start = 0, stop = 1000000, step = 0.001 } makes 1000000001 values: \
           accepted at most 100000 (a step >= 10.0001)",
        ],
    );
    let run = batch(
        dir.path(),
        &spec_with("kp = { start = 0, stop = 1, step = 0 }"),
        &[],
    );
    run.assert_exit(
        1,
        &["`vary.kp.step` = 0 is out of range: accepted a finite step > 0"],
    );
    let run = batch(
        dir.path(),
        &spec_with("payload_error_kg = [0, 0.1, 0.2]\nkp = { start = 1, stop = 40000, step = 1 }"),
        &[],
    );
    run.assert_exit(
        1,
        &[
            "`vary`: its lists make 120000 runs (3 × 40000): accepted a product of at most \
           100000 runs",
        ],
    );
    // Was "error: --step = 0.0001 is out of range", a flag the user never passed.
    let spec = spec_with("kp = [5, 1e6]");
    let run = batch(dir.path(), &spec, &[]);
    run.assert_exit(
        1,
        &[&format!(
            "error: {spec} (run 2): vary.kp = 1000000 is out of range: accepted kp <= 205700 \
             N/mm, or an integration step <= 0.00004536 s (--step or control.dt_s): the \
             loop's fastest rate"
        )],
    );
    assert!(!run.stderr.contains("--step ="), "{}", run.stderr);
    // One run is one run.
    let run = batch(dir.path(), &spec_with("kp = [5]"), &[]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert!(run.stdout.contains(": 1 run of "), "{}", run.stdout);
    assert!(run.stdout.contains("): 1 run in "), "{}", run.stdout);
    assert!(
        !(run.stdout.contains("1 runs of") || run.stdout.contains("1 runs in")),
        "{}",
        run.stdout
    );
}

#[test]
fn times_and_the_settings_a_range_depends_on_are_printed_as_they_are() {
    let dir = tempfile::tempdir().unwrap();
    // A 1 µm move lasts 0.45 ms: was "after 0.201 s of 0.000 s planned".
    let short = write(
        dir.path(),
        "short.toml",
        &PICK.replace("[-40, -90, 335]", "[-60, 40, 335.001]"),
    );
    let run = simulate(dir.path(), &["--waypoints", &short, "--settle", "0.01"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let planned = report(dir.path())["planned_s"].as_f64().unwrap();
    assert!((1e-4..1e-3).contains(&planned), "{planned}");
    let expected = format!("of {} s planned", seconds(planned, 3));
    assert!(run.stdout.contains(&expected), "{expected}: {}", run.stdout);
    let printed: f64 = expected[3..expected.len() - 10].parse().unwrap();
    assert!(
        (printed - planned).abs() <= 5e-3 * planned,
        "{printed} vs {planned}"
    );
    assert_eq!(seconds(0.000447, 3), "0.000447");
    assert_eq!(seconds(0.252, 3), "0.252");
    assert_eq!(seconds(12.5, 3), "12.500");
    assert_eq!(seconds(0.0, 4), "0.0000");
    // The control period's range names the step as it was set: was "a whole multiple of
    // dt_s = 0.0001 s", a key of the waypoint file's [control] table.
    let pick = write(dir.path(), "pick.toml", PICK);
    let on_pick = |args: &[&str]| simulate(dir.path(), &[&["--waypoints", &pick], args].concat());
    let run = on_pick(&["--control-period", "1.5e-4"]);
    run.assert_exit(
        1,
        &[
            "error: --control-period = 0.00015 is out of range: accepted a whole multiple of the \
           integration step (0.0001 s, the default), at most 1e4 of them",
        ],
    );
    assert!(!run.stderr.contains("dt_s"), "{}", run.stderr);
    on_pick(&["--control-period", "1e-3", "--step", "3e-4"]).assert_exit(
        1,
        &[
            "--control-period = 0.001 is out of range: accepted a whole multiple of the \
           integration step (--step 0.0003 s)",
        ],
    );
    // A file's period that a flag's step breaks is the file's key.
    let file = write(
        dir.path(),
        "period.toml",
        &format!("{PICK}[control]\ncontrol_period_s = 1e-3\n"),
    );
    simulate(dir.path(), &["--waypoints", &file, "--step", "3e-4"]).assert_exit(
        1,
        &[&format!(
            "error: {file}: `control.control_period_s` = 0.001 is out of range: accepted a \
             whole multiple of the integration step (--step 0.0003 s)"
        )],
    );
    let file = write(
        dir.path(),
        "step.toml",
        &format!("{PICK}[control]\ndt_s = 2.5e-4\n"),
    );
    simulate(
        dir.path(),
        &["--waypoints", &file, "--control-period", "6e-4"],
    )
    .assert_exit(
        1,
        &[
            "--control-period = 0.0006 is out of range: accepted a whole multiple of the \
           integration step (control.dt_s = 0.00025 s)",
        ],
    );
    // A default that a flag breaks is named as the default.
    on_pick(&["--control-period", "3e-4"]).assert_exit(
        1,
        &[
            "error: the default --dt = 0.001 is out of range: accepted a whole multiple of the \
           control period (--control-period 0.0003 s)",
        ],
    );
}
