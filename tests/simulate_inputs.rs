//! What the built `simulate` says about its inputs: a massless plant blamed on the robot
//! file; NaN and infinities refused with the field's own range; a batch spec's counts, and
//! the run and key that make a run too stiff; times, counts and the settings a range depends
//! on printed as they are. (Each gain's source and the notes: tests/simulate_gains.rs.)

mod common;
mod simulate_cli_common;

use deltaspace_map::simulation::summary_text::seconds;
use simulate_cli_common::*;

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
