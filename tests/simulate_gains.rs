//! What the built `simulate` says about its gains: each gain's own source (given, and where,
//! or the bandwidth), and a note where one gain setting makes another moot.

mod common;
mod simulate_cli_common;

use simulate_cli_common::*;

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
