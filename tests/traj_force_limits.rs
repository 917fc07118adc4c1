//! `deltaspace traj` on a robot with masses, its limits and inputs: force and preload
//! violations (exit 4); a robot without masses unchanged; the payload's sources and
//! validation. The force columns, peaks and forces.png are in tests/traj_forces.rs.

mod common;
mod traj_forces_common;

use std::path::PathBuf;

use deltaspace_model::Actuators;
use traj_forces_common::{
    igus_masses, number, report, robot_file, traj, write, Csv, FAST_TRAPEZOID,
};

/// The first row (in time) where `check` breaks, from the CSV's violations column.
fn first_flagged(csv: &Csv, check: &str) -> Option<(f64, usize)> {
    csv.rows.iter().find_map(|row| {
        let flags = &row[csv.column("violations")];
        flags.split(';').any(|f| f == check).then(|| {
            (
                csv.get(row, "t_s").unwrap(),
                csv.get(row, "segment").unwrap() as usize,
            )
        })
    })
}

/// An effort over force_max_n, or a leg's tension over ball_joint_preload_n, exits 4 and
/// names the segment and the actuator or leg; generous limits exit 0.
#[test]
fn force_and_preload_limits_are_violations_with_exit_4() {
    let dir = tempfile::tempdir().unwrap();
    let waypoints = write(dir.path(), "fast.toml", FAST_TRAPEZOID);
    let with = |name: &str, force: Option<f64>, preload: Option<f64>| {
        let actuators = Actuators {
            force_max_n: force,
            ball_joint_preload_n: preload,
            ..Actuators::default()
        };
        robot_file(dir.path(), name, Some(igus_masses()), Some(actuators))
    };
    let cases = [
        (
            with("weak", Some(5.0), None),
            "force_max_n",
            5.0,
            "actuator",
        ),
        (
            with("loose", None, Some(1.0)),
            "ball_joint_preload_n",
            1.0,
            "leg",
        ),
    ];
    for (robot, check, limit, word) in &cases {
        let run = traj(
            dir.path(),
            &["--robot", robot, "--waypoints", &waypoints, "--out", "o"],
        );
        assert_eq!(run.code, Some(4), "{}{}", run.stdout, run.stderr);
        let csv = Csv::read(&dir.path().join("o/samples.csv"));
        let (t, segment) = first_flagged(&csv, check).expect("flagged rows");
        let row = csv
            .rows
            .iter()
            .find(|row| csv.get(row, "t_s") == Some(t))
            .unwrap();
        let columns = if *check == "force_max_n" {
            ["F1", "F2", "F3"]
        } else {
            ["leg1", "leg2", "leg3"]
        };
        let values = csv.triple(row, columns).unwrap();
        let leg = (0..3)
            .find(|&i| {
                let value = if *check == "force_max_n" {
                    values[i].abs()
                } else {
                    values[i]
                };
                value > *limit
            })
            .expect("a value over the limit")
            + 1;
        let named = format!("segment {segment}, {word} {leg}: {check}");
        assert!(run.stdout.contains(&named), "{named}: {}", run.stdout);
        let json = traj(
            dir.path(),
            &[
                "--robot",
                robot,
                "--waypoints",
                &waypoints,
                "--out",
                "o",
                "--json",
            ],
        );
        assert_eq!(json.code, Some(4));
        let first = &report(&json)["violations"]["first"];
        assert_eq!(first["check"], *check);
        assert_eq!(first["segment"].as_u64(), Some(segment as u64));
        assert_eq!(first["leg"].as_u64(), Some(leg as u64));
        assert_eq!(number(&first["limit"]), *limit);
        assert!(number(&first["value"]) > *limit);
    }
    let generous = with("strong", Some(100.0), Some(100.0));
    let run = traj(
        dir.path(),
        &[
            "--robot",
            &generous,
            "--waypoints",
            &waypoints,
            "--out",
            "o",
        ],
    );
    assert_eq!(run.code, Some(0), "{}{}", run.stdout, run.stderr);
    assert!(run.stdout.contains("violations: none"), "{}", run.stdout);
}

/// A robot without [masses]: the same samples.csv as before (no force columns), no
/// forces.png, and report.json says why; --payload does not make it fail.
#[test]
fn a_robot_without_masses_runs_as_before() {
    let dir = tempfile::tempdir().unwrap();
    let waypoints = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("examples/seed-pick.toml")
        .display()
        .to_string();
    let bare = robot_file(dir.path(), "igus-bare", None, None);
    let bare_run = |extra: &[&str]| {
        let args = ["--robot", &bare, "--waypoints", &waypoints, "--out", "bare"];
        let run = traj(dir.path(), &[&args[..], extra].concat());
        assert_eq!(run.code, Some(0), "{}", run.stderr);
        run
    };
    let run = bare_run(&["--json"]);
    let report_bare = report(&run);
    let dynamics = &report_bare["dynamics"];
    assert_eq!(dynamics["computed"], false);
    assert!(
        dynamics["reason"].as_str().unwrap().contains("no [masses]"),
        "{dynamics}"
    );
    assert!(dynamics["peaks"].is_null());
    assert!(report_bare["segments"][0]["forces"].is_null());
    let out = dir.path().join("bare");
    assert!(!out.join("forces.png").exists());
    assert!(!report_bare["files"].to_string().contains("forces.png"));
    let bare_csv = std::fs::read_to_string(out.join("samples.csv")).unwrap();
    assert!(bare_csv.lines().next().unwrap().ends_with(",violations"));
    // With the preset's masses: the same rows, the force columns after them.
    let run = traj(dir.path(), &["--waypoints", &waypoints, "--out", "massed"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let massed = std::fs::read_to_string(dir.path().join("massed/samples.csv")).unwrap();
    assert_eq!(bare_csv.lines().count(), massed.lines().count());
    for (bare, massed) in bare_csv.lines().zip(massed.lines()) {
        let cut = massed.rsplitn(8, ',').last().unwrap();
        assert_eq!(bare, cut);
    }
    let run = bare_run(&["--payload", "0.5"]);
    assert!(run
        .stdout
        .contains("forces: not computed: the robot has no [masses]"));
    assert!(
        run.stdout.contains("--payload is not used"),
        "{}",
        run.stdout
    );
}

/// The payload: --payload, else the waypoint file's payload_kg, else the robot's; a negative
/// or non-finite one is an error naming its field.
#[test]
fn the_payload_comes_from_the_flag_the_file_or_the_robot_and_is_checked() {
    let dir = tempfile::tempdir().unwrap();
    let plain = write(dir.path(), "plain.toml", FAST_TRAPEZOID);
    let loaded = write(
        dir.path(),
        "loaded.toml",
        &format!("payload_kg = 0.5\n{FAST_TRAPEZOID}"),
    );
    let payload = |args: &[&str]| {
        let run = traj(dir.path(), &[&["--out", "o", "--json"], args].concat());
        assert_eq!(run.code, Some(0), "{}", run.stderr);
        let report = report(&run);
        let dynamics = &report["dynamics"];
        (
            number(&dynamics["payload_kg"]),
            dynamics["payload_source"].as_str().unwrap().to_string(),
            number(&dynamics["peaks"]["peak_effort_max_n"]),
        )
    };
    let (kg, source, light) = payload(&["--waypoints", &plain]);
    assert_eq!((kg, source.as_str()), (0.0, "[masses] payload_kg"));
    let (kg, source, heavy) = payload(&["--waypoints", &loaded]);
    assert_eq!((kg, source.as_str()), (0.5, "waypoints payload_kg"));
    assert!(heavy > light + 1.0, "{heavy} vs {light}");
    let (kg, source, _) = payload(&["--waypoints", &loaded, "--payload", "1.5"]);
    assert_eq!((kg, source.as_str()), (1.5, "--payload"));
    for bad in ["-1", "NaN", "inf", "1e5"] {
        traj(
            dir.path(),
            &["--waypoints", &plain, "--payload", bad, "--out", "o"],
        )
        .assert_exit(1, &["--payload"]);
    }
    for bad in ["-0.5", "nan", "inf"] {
        let file = write(
            dir.path(),
            "bad.toml",
            &format!("payload_kg = {bad}\n{FAST_TRAPEZOID}"),
        );
        traj(dir.path(), &["--waypoints", &file, "--out", "o"]).assert_exit(1, &["`payload_kg`"]);
    }
}

/// A path that leaves the stroke on a robot with masses (the igus preset has them) still
/// writes samples.csv and exits 4: the rows where no forces exist have the header's width,
/// their effort and force cells empty.
#[test]
fn unreachable_rows_leave_the_force_cells_empty() {
    let dir = tempfile::tempdir().unwrap();
    let waypoints = write(
        dir.path(),
        "up.toml",
        "planner = \"trapezoid\"\npoints = [[0, 0, 405], [0, 0, 340]]\nmode = \"linear\"\n\
         v_max = 1000\na_max = 19620\n",
    );
    let run = traj(dir.path(), &["--waypoints", &waypoints, "--out", "o"]);
    assert_eq!(run.code, Some(4), "{}{}", run.stdout, run.stderr);
    let csv = Csv::read(&dir.path().join("o/samples.csv"));
    let force = ["F1", "F2", "F3", "leg1", "leg2", "leg3", "power_w"];
    let (mut reachable, mut unreachable) = (0, 0);
    for row in &csv.rows {
        assert_eq!(row.len(), csv.header.len(), "{row:?}");
        if csv.get(row, "reachable") == Some(1.0) {
            reachable += 1;
            assert!(
                force.iter().all(|name| csv.get(row, name).is_some()),
                "{row:?}"
            );
        } else {
            unreachable += 1;
            assert!(
                force.iter().all(|name| row[csv.column(name)].is_empty()),
                "{row:?}"
            );
        }
    }
    assert!(
        reachable > 0 && unreachable > 0,
        "{reachable} / {unreachable}"
    );
}
