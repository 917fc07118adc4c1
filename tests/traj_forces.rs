//! `deltaspace traj` on a robot with masses: the force columns of samples.csv against the
//! model's inverse dynamics and, independently, against the rate of the mechanical energy;
//! report.json's peaks against the rows; force and preload violations (exit 4); a robot
//! without masses unchanged; forces.png; the payload's sources and validation.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use common::Run;
use deltaspace_model::{
    inverse_dynamics, Actuators, Friction, Geometry, Masses, Model, RodModel, State, GRAVITY_MM_S2,
};
use glam::DVec3;

const FORCE_COLUMNS: [&str; 7] = ["F1", "F2", "F3", "leg1", "leg2", "leg3", "power_w"];

/// The seed's points at 2 g (19 620 mm/s²) and up to 1000 mm/s, jerk-limited so that the
/// acceleration, and with it the power, is continuous.
const FAST_SCURVE: &str = "planner = \"scurve\"\noffset = [0, 0, 70]\n\
    points = [[-60, 40, 335], [-40, -90, 335], [-40, -90, 360]]\n\
    mode = \"linear\"\nv_max = 1000\na_max = 19620\nj_max = 2e6\n";

/// The same with trapezoids (acceleration steps).
const FAST_TRAPEZOID: &str = "planner = \"trapezoid\"\noffset = [0, 0, 70]\n\
    points = [[-60, 40, 335], [-40, -90, 335], [-40, -90, 360]]\n\
    mode = \"linear\"\nv_max = 1000\na_max = 19620\n";

fn traj(dir: &Path, args: &[&str]) -> Run {
    common::run_cli(dir, &[&["traj"], args].concat(), "")
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

/// A robot file: igus-delta-360 with `actuators` and `masses` replaced.
fn robot_file(
    dir: &Path,
    name: &str,
    masses: Option<Masses>,
    actuators: Option<Actuators>,
) -> String {
    let geometry = Geometry {
        name: name.into(),
        masses,
        actuators,
        ..Geometry::igus_delta_360()
    };
    write(dir, &format!("{name}.toml"), &geometry.to_toml())
}

fn igus_masses() -> Masses {
    Geometry::igus_delta_360().masses.unwrap()
}

/// samples.csv as its header and rows of cells (no quoting: no cell holds a comma).
struct Csv {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Csv {
    fn read(path: &Path) -> Csv {
        let text = std::fs::read_to_string(path).unwrap();
        let mut lines = text
            .lines()
            .map(|l| l.split(',').map(str::to_string).collect());
        let header: Vec<String> = lines.next().unwrap();
        let rows: Vec<Vec<String>> = lines.collect();
        for row in &rows {
            assert_eq!(row.len(), header.len());
        }
        Csv { header, rows }
    }

    fn column(&self, name: &str) -> usize {
        self.header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name} in {:?}", self.header))
    }

    /// Cell `name` of `row`, `None` where empty.
    fn get(&self, row: &[String], name: &str) -> Option<f64> {
        let cell = &row[self.column(name)];
        (!cell.is_empty()).then(|| cell.parse().unwrap())
    }

    fn vec3(&self, row: &[String], names: [&str; 3]) -> Option<DVec3> {
        Some(DVec3::new(
            self.get(row, names[0])?,
            self.get(row, names[1])?,
            self.get(row, names[2])?,
        ))
    }

    fn state(&self, row: &[String]) -> Option<State> {
        Some(State {
            p: self.vec3(row, ["x_mm", "y_mm", "z_mm"])?,
            v: self.vec3(row, ["vx_mm_s", "vy_mm_s", "vz_mm_s"])?,
            a: self.vec3(row, ["ax_mm_s2", "ay_mm_s2", "az_mm_s2"])?,
        })
    }

    fn triple(&self, row: &[String], names: [&str; 3]) -> Option<[f64; 3]> {
        self.vec3(row, names).map(|v| v.to_array())
    }
}

fn report(run: &Run) -> serde_json::Value {
    serde_json::from_str(&run.stdout).unwrap_or_else(|err| panic!("{err}: {}", run.stderr))
}

fn number(value: &serde_json::Value) -> f64 {
    value
        .as_f64()
        .unwrap_or_else(|| panic!("a number: {value}"))
}

/// The forces in samples.csv are the model's inverse dynamics of each row's own (p, v, a),
/// friction and payload included, on linear and on joint moves (whose p, v, a the sampler
/// derives from the joint motion); power_w is Σ Fᵢ·q̇ᵢ of the row's own columns.
#[test]
fn force_columns_are_the_inverse_dynamics_of_each_samples_state() {
    let dir = tempfile::tempdir().unwrap();
    let actuators = Actuators {
        viscous_n_s_per_mm: 0.002,
        coulomb_n: 0.3,
        ..Actuators::default()
    };
    let robot = robot_file(
        dir.path(),
        "igus-friction",
        Some(igus_masses()),
        Some(actuators),
    );
    let waypoints = write(dir.path(), "fast.toml", FAST_SCURVE);
    let geometry = Geometry::from_toml_str(&std::fs::read_to_string(&robot).unwrap(), "robot")
        .expect("valid robot file");
    let model = Model::new(&geometry).unwrap();
    let masses = Masses {
        payload_kg: 0.25,
        ..igus_masses()
    };
    let friction = Friction {
        viscous: 0.002,
        coulomb: 0.3,
    };
    for mode in ["linear", "joint"] {
        let out = dir.path().join(mode);
        let run = traj(
            dir.path(),
            &[
                "--robot",
                &robot,
                "--waypoints",
                &waypoints,
                "--mode",
                mode,
                "--payload",
                "0.25",
                "--out",
                out.to_str().unwrap(),
            ],
        );
        assert_eq!(run.code, Some(0), "{}{}", run.stdout, run.stderr);
        let csv = Csv::read(&out.join("samples.csv"));
        assert_eq!(&csv.header[csv.header.len() - 7..], FORCE_COLUMNS);
        let mut checked = 0;
        for row in &csv.rows {
            let state = csv
                .state(row)
                .expect("every sample of this path has a motion");
            let expected = inverse_dynamics(&model, &masses, friction, &state, RodModel::Exact)
                .expect("reachable");
            let effort = csv.triple(row, ["F1", "F2", "F3"]).unwrap();
            let legs = csv.triple(row, ["leg1", "leg2", "leg3"]).unwrap();
            let power = csv.get(row, "power_w").unwrap();
            let qd = csv
                .triple(row, ["qd1_mm_s", "qd2_mm_s", "qd3_mm_s"])
                .unwrap();
            for i in 0..3 {
                assert!((effort[i] - expected.effort[i]).abs() < 1e-8, "{mode} F{i}");
                assert!(
                    (legs[i] - expected.leg_force[i]).abs() < 1e-8,
                    "{mode} leg{i}"
                );
            }
            assert!((power - expected.power_w).abs() < 1e-8, "{mode} power");
            let own: f64 = (0..3).map(|i| effort[i] * qd[i]).sum::<f64>() * 1e-3;
            assert!(
                (power - own).abs() < 1e-6 * (1.0 + own.abs()),
                "{mode}: {power} vs {own}"
            );
            checked += 1;
        }
        assert!(checked > 100, "{mode}: {checked} rows");
    }
}

/// The mechanical energy of the robot in the state of one CSV row (kg·mm²/s²): the platform
/// and payload, the carriages, and each uniform slender rod's (m/6)(|v_a|² + v_a·v_b + |v_b|²),
/// with the potential −g·Σ m·z of every centre of mass (z down).
fn energy(model: &Model, masses: &Masses, p: DVec3, v: DVec3, q: [f64; 3], qd: [f64; 3]) -> f64 {
    let g = GRAVITY_MM_S2;
    let platform = masses.platform_kg + masses.payload_kg;
    let mut kinetic = 0.5 * platform * v.length_squared();
    let mut potential = -g * platform * p.z;
    for leg in 0..3 {
        let carriage_v = qd[leg] * model.rail[leg];
        let carriage = model.carriage_pivot(leg, q[leg]);
        let platform_end = p + model.geometry.effector_radius * model.radial[leg];
        kinetic += 0.5 * masses.slider_kg * qd[leg] * qd[leg];
        kinetic += 2.0 * masses.rod_kg / 6.0
            * (carriage_v.length_squared() + carriage_v.dot(v) + v.length_squared());
        potential -= g * masses.slider_kg * carriage.z;
        potential -= g * 2.0 * masses.rod_kg * 0.5 * (carriage.z + platform_end.z);
    }
    kinetic + potential
}

/// Without friction power_w is dE/dt, E the kinetic plus potential energy of the sampled
/// states, on linear and joint moves at 2 g with a 0.5 kg payload: ∫ power_w dt (trapezoid
/// rule, error O(dt²)) matches the energy gained to 3e-4 of the energy moved (6e-5 measured), and dE/dt by
/// central differences matches power_w to 1e-4 of the peak power at the median sample (at a
/// jerk switch the difference itself is off by up to dt·|Δ(dP/dt)|/8, about 1 % here).
#[test]
fn power_is_the_rate_of_the_mechanical_energy() {
    let dir = tempfile::tempdir().unwrap();
    let waypoints = write(dir.path(), "fast.toml", FAST_SCURVE);
    let model = Model::new(&Geometry::igus_delta_360()).unwrap();
    let masses = Masses {
        payload_kg: 0.5,
        ..igus_masses()
    };
    let dt = 0.0005;
    for mode in ["linear", "joint"] {
        let out = dir.path().join(mode);
        let run = traj(
            dir.path(),
            &[
                "--waypoints",
                &waypoints,
                "--mode",
                mode,
                "--payload",
                "0.5",
                "--dt",
                "0.0005",
                "--out",
                out.to_str().unwrap(),
            ],
        );
        assert_eq!(run.code, Some(0), "{}{}", run.stdout, run.stderr);
        let csv = Csv::read(&out.join("samples.csv"));
        let energies: Vec<f64> = csv
            .rows
            .iter()
            .map(|row| {
                let p = csv.vec3(row, ["x_mm", "y_mm", "z_mm"]).unwrap();
                let v = csv.vec3(row, ["vx_mm_s", "vy_mm_s", "vz_mm_s"]).unwrap();
                let q = csv.triple(row, ["q1_mm", "q2_mm", "q3_mm"]).unwrap();
                let qd = csv
                    .triple(row, ["qd1_mm_s", "qd2_mm_s", "qd3_mm_s"])
                    .unwrap();
                energy(&model, &masses, p, v, q, qd)
            })
            .collect();
        let power: Vec<f64> = csv
            .rows
            .iter()
            .map(|row| csv.get(row, "power_w").unwrap())
            .collect();
        let peak = power.iter().fold(0.0_f64, |m, p| m.max(p.abs()));
        assert!(peak > 5.0, "{mode}: a fast move draws watts, not {peak}");
        let t: Vec<f64> = csv
            .rows
            .iter()
            .map(|row| csv.get(row, "t_s").unwrap())
            .collect();
        // E(t_k) − E(t_0) against the trapezoid rule's ∫ power_w dt, kg·mm²/s² → J.
        let mut integral = 0.0;
        let mut worst = 0.0_f64;
        let mut throughput = 0.0;
        for k in 1..csv.rows.len() {
            let step = t[k] - t[k - 1];
            integral += 0.5 * (power[k] + power[k - 1]) * step;
            throughput += 0.5 * (power[k].abs() + power[k - 1].abs()) * step;
            let gained = (energies[k] - energies[0]) * 1e-6;
            worst = worst.max((gained - integral).abs());
        }
        eprintln!(
            "{mode}: |ΔE − ∫P dt| ≤ {worst:.3e} J over {throughput:.3} J moved, peak {peak:.3} W"
        );
        assert!(
            worst < 3e-4 * throughput,
            "{mode}: {worst} J against {throughput} J"
        );
        // Pointwise, dE/dt by central differences, away from the jerk switches where the
        // difference itself is off by up to dt·|Δ(dP/dt)|/8.
        let mut pointwise = Vec::new();
        for k in 1..csv.rows.len() - 1 {
            if ((t[k + 1] - t[k - 1]) - 2.0 * dt).abs() > 1e-9 {
                continue;
            }
            let rate = (energies[k + 1] - energies[k - 1]) / (2.0 * dt) * 1e-6;
            pointwise.push((rate - power[k]).abs());
        }
        pointwise.sort_by(f64::total_cmp);
        let median = pointwise[pointwise.len() / 2];
        eprintln!("{mode}: median |dE/dt − power_w| = {median:.3e} W");
        assert!(
            median < 1e-4 * peak,
            "{mode}: median {median} W against {peak} W"
        );
    }
}

/// `traj --json` of [`FAST_TRAPEZOID`] into `dir`/o: its report and the run.
fn fast_run(dir: &Path) -> (serde_json::Value, Run) {
    let waypoints = write(dir, "fast.toml", FAST_TRAPEZOID);
    let run = traj(dir, &["--waypoints", &waypoints, "--out", "o", "--json"]);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    (report(&run), run)
}

/// Per segment and overall, report.json's peaks are the maxima over the CSV's rows.
#[test]
fn report_peaks_are_the_maxima_of_the_rows() {
    let dir = tempfile::tempdir().unwrap();
    let (report, _) = fast_run(dir.path());
    let csv = Csv::read(&dir.path().join("o/samples.csv"));
    // segment (0 = all) → [|F1|, |F2|, |F3|, |P|, tension, compression]
    let mut peaks: BTreeMap<usize, [f64; 6]> = BTreeMap::new();
    for row in &csv.rows {
        let segment = csv.get(row, "segment").unwrap() as usize;
        let effort = csv.triple(row, ["F1", "F2", "F3"]).unwrap();
        let legs = csv.triple(row, ["leg1", "leg2", "leg3"]).unwrap();
        let power = csv.get(row, "power_w").unwrap();
        let values = [
            effort[0].abs(),
            effort[1].abs(),
            effort[2].abs(),
            power.abs(),
            legs.iter().fold(0.0, |m: f64, t| m.max(*t)),
            legs.iter().fold(0.0, |m: f64, t| m.max(-t)),
        ];
        for key in [0, segment] {
            let slot = peaks.entry(key).or_insert([0.0; 6]);
            for (s, v) in slot.iter_mut().zip(values) {
                *s = s.max(v);
            }
        }
    }
    let check = |json: &serde_json::Value, expected: &[f64; 6], what: &str| {
        let got = [
            number(&json["peak_effort_n"][0]),
            number(&json["peak_effort_n"][1]),
            number(&json["peak_effort_n"][2]),
            number(&json["peak_power_w"]),
            number(&json["peak_leg_tension_n"]),
            number(&json["peak_leg_compression_n"]),
        ];
        for (g, e) in got.iter().zip(expected) {
            // The CSV holds 9 decimals.
            assert!((g - e).abs() < 2e-9, "{what}: {got:?} vs {expected:?}");
        }
        let max_effort = got[..3].iter().fold(0.0_f64, |m, f| m.max(*f));
        assert!((number(&json["peak_effort_max_n"]) - max_effort).abs() < 1e-12);
        assert_eq!(
            json["leg_in_tension"].as_bool(),
            Some(got[4] > 0.0),
            "{what}"
        );
    };
    let dynamics = &report["dynamics"];
    assert_eq!(dynamics["computed"], true);
    assert_eq!(number(&dynamics["samples"]) as usize, csv.rows.len());
    check(&dynamics["peaks"], &peaks[&0], "overall");
    let segments = report["segments"].as_array().unwrap();
    assert_eq!(segments.len(), 2);
    for (index, segment) in segments.iter().enumerate() {
        check(
            &segment["forces"],
            &peaks[&(index + 1)],
            &format!("segment {}", index + 1),
        );
    }
    // 2 g moves the efforts well past the holding efforts (about 2 N).
    assert!(number(&dynamics["peaks"]["peak_effort_max_n"]) > 5.0);
}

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

/// forces.png is a PNG of velocities.png's size, with drawn curves in it.
#[test]
fn forces_png_sits_beside_velocities_png() {
    let dir = tempfile::tempdir().unwrap();
    let (_, run) = fast_run(dir.path());
    let out = dir.path().join("o");
    let bytes = std::fs::read(out.join("forces.png")).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let image = image::load_from_memory_with_format(&bytes, image::ImageFormat::Png).unwrap();
    let velocities = image::open(out.join("velocities.png")).unwrap();
    assert_eq!((image.width(), image.height()), (1600, 1000));
    assert_eq!(
        (image.width(), image.height()),
        (velocities.width(), velocities.height())
    );
    let rgb = image.to_rgb8();
    let mut colours: Vec<[u8; 3]> = rgb.pixels().step_by(97).map(|p| p.0).collect();
    colours.sort_unstable();
    colours.dedup();
    assert!(colours.len() > 20, "forces.png looks empty");
    // The three actuator colours of the velocity plot are drawn.
    for colour in [[214, 39, 40], [44, 160, 44], [31, 119, 180]] {
        assert!(rgb.pixels().any(|p| p.0 == colour), "{colour:?}");
    }
    let files = report(&run)["files"].to_string();
    assert!(files.contains("forces.png"), "{files}");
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
