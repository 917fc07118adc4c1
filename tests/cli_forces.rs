//! `deltaspace forces` (DESIGN §8, §9), the built binary: one state as text and JSON, checked
//! against `inverse_dynamics` and against the statics of the lumped model; batches (one row
//! per input line, the error column, exit 3); the payload's precedence; refusals.

use std::path::Path;

use deltaspace_model::{
    inverse_dynamics, rod_vector, Forces, Friction, Geometry, Masses, Model, Point, RodModel, State,
};

mod common;
use common::{igus, parse_csv, run_cli, Run};

/// g in m/s², for forces in N from masses in kg.
const G: f64 = 9.81;

fn forces(dir: &Path, args: &[&str]) -> Run {
    let mut full = vec!["forces"];
    full.extend_from_slice(args);
    run_cli(dir, &full, "")
}

/// The `--json` answer of a run that must succeed.
fn json_of(run: &Run) -> serde_json::Value {
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    serde_json::from_str(&run.stdout).unwrap()
}

fn triple(value: &serde_json::Value, key: &str) -> [f64; 3] {
    let array = value[key]
        .as_array()
        .unwrap_or_else(|| panic!("{key}: {value}"));
    assert_eq!(array.len(), 3, "{key}");
    std::array::from_fn(|i| array[i].as_f64().unwrap())
}

#[track_caller]
fn assert_close(found: &[f64], expected: &[f64], tolerance: f64) {
    assert_eq!(found.len(), expected.len());
    for (a, b) in found.iter().zip(expected) {
        assert!(
            (a - b).abs() <= tolerance * b.abs().max(1.0),
            "{found:?} vs {expected:?}"
        );
    }
}

fn igus_masses() -> Masses {
    Geometry::igus_delta_360().masses.unwrap()
}

fn state(p: [f64; 3], v: [f64; 3], a: [f64; 3]) -> State {
    State {
        p: Point::from_array(p),
        v: Point::from_array(v),
        a: Point::from_array(a),
    }
}

fn reference(masses: &Masses, friction: Friction, state: &State, rods: RodModel) -> Forces {
    inverse_dynamics(&igus(), masses, friction, state, rods).unwrap()
}

/// The values of `name = VALUE unit` in the text output, in order.
fn text_values(text: &str, name: &str) -> Vec<f64> {
    text.split_whitespace()
        .collect::<Vec<_>>()
        .windows(3)
        .filter(|words| words[0] == name && words[1] == "=")
        .map(|words| words[2].parse().unwrap())
        .collect()
}

/// igus-delta-360's robot file with `extra` appended to it, written into `dir`.
fn igus_file(dir: &Path, name: &str, edit: &dyn Fn(String) -> String) -> String {
    let toml = common::ok(&common::deltaspace(&["robots", "igus-delta-360"]));
    let path = dir.join(name);
    std::fs::write(&path, edit(toml)).unwrap();
    path.to_string_lossy().into_owned()
}

#[test]
fn one_state_as_text_and_json_is_the_models_inverse_dynamics() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "--p",
        "10,-20,370",
        "--v",
        "100,50,-30",
        "--a",
        "500,-200,1000",
    ];
    let expected = reference(
        &igus_masses(),
        Friction::default(),
        &state(
            [10.0, -20.0, 370.0],
            [100.0, 50.0, -30.0],
            [500.0, -200.0, 1000.0],
        ),
        RodModel::Exact,
    );
    // Not a trivial state: every leg moves, and the power is not zero.
    assert!(expected.power_w.abs() > 1e-3 && expected.q_dot.iter().all(|q| q.abs() > 1.0));
    let mut with_json = args.to_vec();
    with_json.push("--json");
    let value = json_of(&forces(dir.path(), &with_json));
    assert_close(&triple(&value, "forces_n"), &expected.effort, 1e-12);
    assert_close(&triple(&value, "leg_forces_n"), &expected.leg_force, 1e-12);
    assert_close(
        &[value["power_w"].as_f64().unwrap()],
        &[expected.power_w],
        1e-12,
    );
    assert_close(&triple(&value, "q_mm"), &expected.q, 1e-12);
    assert_close(&triple(&value, "q_dot_mm_s"), &expected.q_dot, 1e-12);
    assert_eq!(value["rod_model"], "exact");
    assert_eq!(value["payload_kg"], 0.0);
    assert_eq!(value["friction"]["coulomb_n"], 0.0);
    assert_eq!(value["robot"], "igus-delta-360");

    let run = forces(dir.path(), &args);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let text = &run.stdout;
    let efforts = ["F1", "F2", "F3"].map(|name| text_values(text, name)[0]);
    let legs = ["leg1", "leg2", "leg3"].map(|name| text_values(text, name)[0]);
    assert_close(&efforts, &expected.effort, 1e-5);
    assert_close(&legs, &expected.leg_force, 1e-5);
    assert_close(&text_values(text, "power"), &[expected.power_w], 1e-5);
    assert!(text.contains("rod model exact"), "{text}");
    // The comparison can fail: another state's forces are not these.
    let other = reference(
        &igus_masses(),
        Friction::default(),
        &state([10.0, -20.0, 370.0], [0.0; 3], [0.0; 3]),
        RodModel::Exact,
    );
    assert!((other.effort[0] - efforts[0]).abs() > 1e-3);
}

#[test]
fn friction_comes_from_the_robots_actuators() {
    let dir = tempfile::tempdir().unwrap();
    let robot = igus_file(dir.path(), "rubbing.toml", &|toml| {
        toml + "\n[actuators]\nviscous_n_s_per_mm = 0.01\ncoulomb_n = 0.5\n"
    });
    let p = [0.0, 30.0, 390.0];
    let v = [0.0, 0.0, 200.0];
    let run = forces(
        dir.path(),
        &[
            "--robot", &robot, "--p", "0,30,390", "--v", "0,0,200", "--json",
        ],
    );
    let value = json_of(&run);
    let friction = Friction {
        viscous: 0.01,
        coulomb: 0.5,
    };
    let expected = reference(
        &igus_masses(),
        friction,
        &state(p, v, [0.0; 3]),
        RodModel::Exact,
    );
    let frictionless = reference(
        &igus_masses(),
        Friction::default(),
        &state(p, v, [0.0; 3]),
        RodModel::Exact,
    );
    assert_close(&triple(&value, "forces_n"), &expected.effort, 1e-12);
    assert_eq!(value["friction"]["viscous_n_s_per_mm"], 0.01);
    assert_eq!(value["friction"]["coulomb_n"], 0.5);
    // Each carriage moves, so friction adds c·q̇ + F_c·sign(q̇) to its effort.
    for leg in 0..3 {
        let rate = expected.q_dot[leg];
        let added = expected.effort[leg] - frictionless.effort[leg];
        assert!(rate.abs() > 1.0, "{rate}");
        assert!(
            (added - (0.01 * rate + 0.5 * rate.signum())).abs() < 1e-9,
            "{added}"
        );
    }
}

/// Static equilibrium, written from scratch for the lumped model (massless rod pairs, half of
/// each rod on its carriage and half on the platform), at rest at `p`: the platform hangs
/// from its rods, Σ Tᵢρ̂ᵢ = M·g·ẑ; each carriage holds its weight and its rod's pull along
/// its rail, Fᵢ = −(m_s + m_rod)·g·(ẑ·wᵢ) − Tᵢ(ρ̂ᵢ·wᵢ).
fn statics_mismatch(model: &Model, masses: &Masses, p: [f64; 3], run: &Run) -> Result<(), String> {
    let value = json_of(run);
    let effort = triple(&value, "forces_n");
    let tension = triple(&value, "leg_forces_n");
    let q = triple(&value, "q_mm");
    let p = Point::from_array(p);
    let platform = masses.platform_kg + masses.payload_kg + 3.0 * masses.rod_kg;
    let mut hanging = Point::ZERO;
    for leg in 0..3 {
        let rod = rod_vector(model, leg, p, q[leg]).normalize();
        hanging += tension[leg] * rod;
        let w = model.rail[leg];
        let held = -(masses.slider_kg + masses.rod_kg) * G * w.z - tension[leg] * rod.dot(w);
        if (held - effort[leg]).abs() > 1e-9 {
            return Err(format!(
                "leg {}: effort {} vs statics {held}",
                leg + 1,
                effort[leg]
            ));
        }
    }
    let weight = Point::Z * platform * G;
    if (hanging - weight).length() > 1e-9 {
        return Err(format!("rods hold {hanging}, the platform weighs {weight}"));
    }
    Ok(())
}

#[test]
fn at_rest_the_forces_hold_the_weight() {
    let dir = tempfile::tempdir().unwrap();
    let model = igus();
    let masses = igus_masses();
    let on_axis = |rods: &str| {
        forces(
            dir.path(),
            &["--p", "0,0,380", "--rod-model", rods, "--json"],
        )
    };
    let lumped = on_axis("lumped");
    statics_mismatch(&model, &masses, [0.0, 0.0, 380.0], &lumped).unwrap();
    let value = json_of(&lumped);
    let (effort, tension) = (triple(&value, "forces_n"), triple(&value, "leg_forces_n"));
    // On the axis the legs are alike: three equal forces, the rods in tension.
    assert_close(&effort, &[effort[0]; 3], 1e-12);
    assert_close(&tension, &[tension[0]; 3], 1e-12);
    assert!(tension[0] > 0.0, "{tension:?}");
    // Off the axis too, with a payload.
    let off = forces(
        dir.path(),
        &[
            "--p",
            "30,-20,400",
            "--payload",
            "0.4",
            "--rod-model",
            "lumped",
            "--json",
        ],
    );
    let heavy = Masses {
        payload_kg: 0.4,
        ..masses
    };
    statics_mismatch(&model, &heavy, [30.0, -20.0, 400.0], &off).unwrap();
    // The check can fail: the payload left out, or the exact model's leg forces (whose rods
    // carry their own weight), are not in balance with the lumped statics.
    assert!(statics_mismatch(&model, &masses, [30.0, -20.0, 400.0], &off).is_err());
    let exact = on_axis("exact");
    assert!(statics_mismatch(&model, &masses, [0.0, 0.0, 380.0], &exact).is_err());
    // At rest a uniform rod's weight rests half on each end, so the exact efforts are the
    // lumped ones; each exact pair's tension is less by its own weight's share along it.
    let exact = json_of(&exact);
    assert_close(&triple(&exact, "forces_n"), &effort, 1e-12);
    let q = triple(&exact, "q_mm");
    for leg in 0..3 {
        let rod = rod_vector(&model, leg, Point::new(0.0, 0.0, 380.0), q[leg]).normalize();
        let expected = tension[leg] - 2.0 * masses.rod_kg * 0.5 * G * rod.z;
        assert_close(&[triple(&exact, "leg_forces_n")[leg]], &[expected], 1e-9);
    }
}

#[test]
fn lumped_rods_differ_from_exact_ones_in_motion() {
    let dir = tempfile::tempdir().unwrap();
    let args = |rods: &'static str| {
        [
            "--p",
            "20,10,375",
            "--v",
            "300,0,-100",
            "--a",
            "0,2000,5000",
            "--rod-model",
            rods,
            "--json",
        ]
    };
    let exact = json_of(&forces(dir.path(), &args("exact")));
    let lumped = json_of(&forces(dir.path(), &args("lumped")));
    assert_eq!(lumped["rod_model"], "lumped");
    let s = state(
        [20.0, 10.0, 375.0],
        [300.0, 0.0, -100.0],
        [0.0, 2000.0, 5000.0],
    );
    let masses = igus_masses();
    let want_lumped = reference(&masses, Friction::default(), &s, RodModel::Lumped);
    let want_exact = reference(&masses, Friction::default(), &s, RodModel::Exact);
    assert_close(&triple(&lumped, "forces_n"), &want_lumped.effort, 1e-12);
    assert_close(
        &triple(&lumped, "leg_forces_n"),
        &want_lumped.leg_force,
        1e-12,
    );
    assert_close(&triple(&exact, "forces_n"), &want_exact.effort, 1e-12);
    let (e, l) = (triple(&exact, "forces_n"), triple(&lumped, "forces_n"));
    assert!(
        (0..3).any(|leg| (e[leg] - l[leg]).abs() > 1e-3),
        "exact {e:?} vs lumped {l:?}"
    );
}

/// A batch's CSV input and what each row must give (`Err`: a piece of its error).
fn batch_input(rows: usize) -> (String, Vec<Result<Forces, &'static str>>) {
    let masses = igus_masses();
    let mut text = String::from("id,x,y,z,vx,vy,vz,ax,ay,az,payload_kg\n");
    let mut expected = Vec::new();
    for i in 0..rows {
        let angle = i as f64 * 0.41;
        let p = [
            30.0 * angle.cos(),
            30.0 * angle.sin(),
            390.0 + (i % 30) as f64,
        ];
        let v = [100.0 * angle.sin(), -80.0, 10.0 * i as f64];
        let a = [1000.0, 300.0 * angle.cos(), -2000.0];
        let row = |p: [f64; 3], payload: &str| {
            let cells: Vec<String> = p.iter().chain(&v).chain(&a).map(f64::to_string).collect();
            format!("r{i},{},{payload}\n", cells.join(","))
        };
        if i == 7 {
            text.push_str(&row([p[0], p[1], p[2] + 900.0], ""));
            expected.push(Err("not reachable"));
        } else if i == 12 {
            text.push_str(&row(p, "-0.5"));
            expected.push(Err(
                "payload_kg = -0.5 is out of range: accepted a finite mass in [0, 1e4] kg",
            ));
        } else if i == 20 {
            text.push_str(&row(p, "heavy"));
            expected.push(Err("payload_kg = 'heavy' is not a finite number"));
        } else {
            let payload = (i % 3) as f64 * 0.25;
            text.push_str(&row(p, &payload.to_string()));
            let masses = Masses {
                payload_kg: payload,
                ..masses
            };
            let s = state(p, v, a);
            expected.push(Ok(reference(
                &masses,
                Friction::default(),
                &s,
                RodModel::Exact,
            )));
        }
    }
    (text, expected)
}

const OUTPUT_COLUMNS: [&str; 8] = ["F1", "F2", "F3", "leg1", "leg2", "leg3", "power_w", "error"];

/// Where a batch's CSV `output` departs from `expected`, if anywhere.
fn batch_mismatch(output: &str, expected: &[Result<Forces, &str>]) -> Result<(), String> {
    let (header, rows) = parse_csv(output);
    let input_header = [
        "id",
        "x",
        "y",
        "z",
        "vx",
        "vy",
        "vz",
        "ax",
        "ay",
        "az",
        "payload_kg",
    ];
    if header[..11] != input_header || header[11..] != OUTPUT_COLUMNS {
        return Err(format!("header {header:?}"));
    }
    if rows.len() != expected.len() {
        return Err(format!("{} rows for {}", rows.len(), expected.len()));
    }
    for (i, (row, want)) in rows.iter().zip(expected).enumerate() {
        let value = |column: usize| row[column].parse::<f64>().ok();
        let fine = row[0] == format!("r{i}")
            && match want {
                Ok(forces) => {
                    let wanted = forces
                        .effort
                        .iter()
                        .chain(&forces.leg_force)
                        .chain([&forces.power_w]);
                    row[18].is_empty()
                        && wanted.enumerate().all(|(k, want)| {
                            value(11 + k).is_some_and(|found| (found - want).abs() <= 1e-8)
                        })
                }
                Err(message) => {
                    row[11..18].iter().all(String::is_empty) && row[18].contains(message)
                }
            };
        if !fine {
            return Err(format!("row {i}: {row:?}, expected {want:?}"));
        }
    }
    Ok(())
}

#[test]
fn a_batch_keeps_its_rows_and_fills_the_error_column() {
    let dir = tempfile::tempdir().unwrap();
    let (input, expected) = batch_input(40);
    std::fs::write(dir.path().join("in.csv"), &input).unwrap();
    let run = forces(dir.path(), &["--input", "in.csv", "--output", "out.csv"]);
    run.assert_exit(3, &["3 of 40 rows failed"]);
    assert!(run.stdout.is_empty());
    let output = std::fs::read_to_string(dir.path().join("out.csv")).unwrap();
    batch_mismatch(&output, &expected).unwrap();
    // The check can fail: a row's expectation moved, or another payload, is caught.
    let mut swapped = expected.clone();
    swapped.swap(0, 1);
    assert!(batch_mismatch(&output, &swapped).is_err());
    assert!(batch_mismatch(&output, &expected[1..]).is_err());

    // Through stdin and stdout, as JSON: the same values, row by row.
    let run = run_cli(dir.path(), &["forces", "--input", "-", "--json"], &input);
    assert_eq!(run.code, Some(3), "{}", run.stderr);
    let rows: Vec<serde_json::Value> = serde_json::from_str(&run.stdout).unwrap();
    assert_eq!(rows.len(), 40);
    let Ok(first) = &expected[0] else { panic!() };
    assert_close(
        &[rows[0]["F1"].as_f64().unwrap()],
        &[first.effort[0]],
        1e-12,
    );
    assert_eq!(rows[0]["error"], serde_json::Value::Null);
    assert!(rows[7]["error"].as_str().unwrap().contains("not reachable"));
    assert!(rows[7].get("F1").is_none());

    // Every row fine: exit 0, no message.
    let good: String = input
        .lines()
        .enumerate()
        .filter(|(i, _)| ![8, 13, 21].contains(i))
        .map(|(_, line)| format!("{line}\n"))
        .collect();
    let run = run_cli(dir.path(), &["forces", "--input", "-"], &good);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert_eq!(parse_csv(&run.stdout).1.len(), 37);
}

#[test]
fn a_header_only_batch_writes_a_header_only_output() {
    let dir = tempfile::tempdir().unwrap();
    let header = "x,y,z,vx,vy,vz,ax,ay,az\n";
    let run = run_cli(dir.path(), &["forces", "--input", "-"], header);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert_eq!(
        run.stdout,
        "x,y,z,vx,vy,vz,ax,ay,az,F1,F2,F3,leg1,leg2,leg3,power_w,error\n"
    );
    let run = run_cli(dir.path(), &["forces", "--input", "-", "--json"], header);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    assert_eq!(run.stdout, "[]\n");
    // A header without a needed column is refused as a whole.
    let run = run_cli(
        dir.path(),
        &["forces", "--input", "-"],
        "x,y,z,vx,vy,vz,ax,ay\n",
    );
    run.assert_exit(1, &["no column 'az'"]);
}

/// The at-rest forces at the axis, from a batch of one row whose payload_kg cell is `cell`.
fn batch_payload_forces(dir: &Path, robot: &str, flag: Option<&str>, cell: &str) -> [f64; 3] {
    let input = format!("x,y,z,vx,vy,vz,ax,ay,az,payload_kg\n0,0,380,0,0,0,0,0,0,{cell}\n");
    let mut args = vec!["forces", "--robot", robot, "--input", "-"];
    if let Some(kg) = flag {
        args.extend(["--payload", kg]);
    }
    let run = run_cli(dir, &args, &input);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let (_, rows) = parse_csv(&run.stdout);
    std::array::from_fn(|i| rows[0][10 + i].parse().unwrap())
}

#[test]
fn the_payload_is_the_column_then_the_flag_then_the_robot_file() {
    let dir = tempfile::tempdir().unwrap();
    let robot = igus_file(dir.path(), "carrying.toml", &|toml| {
        toml.replace("payload_kg = 0.0", "payload_kg = 0.3")
    });
    let at_rest = state([0.0, 0.0, 380.0], [0.0; 3], [0.0; 3]);
    let with = |kg: f64| {
        let masses = Masses {
            payload_kg: kg,
            ..igus_masses()
        };
        reference(&masses, Friction::default(), &at_rest, RodModel::Exact).effort
    };
    let from_file = batch_payload_forces(dir.path(), &robot, None, "");
    let from_flag = batch_payload_forces(dir.path(), &robot, Some("0.8"), "");
    let from_column = batch_payload_forces(dir.path(), &robot, Some("0.8"), "1.5");
    assert_close(&from_file, &with(0.3), 1e-8);
    assert_close(&from_flag, &with(0.8), 1e-8);
    assert_close(&from_column, &with(1.5), 1e-8);
    // Heavier is harder to hold: three different answers, in order.
    assert!(from_column[0].abs() > from_flag[0].abs() + 1.0);
    assert!(from_flag[0].abs() > from_file[0].abs() + 1.0);
    assert!(from_file[0].abs() > with(0.0)[0].abs() + 0.5);

    // One state: the flag over the file, and JSON says which it used.
    let run = forces(dir.path(), &["--robot", &robot, "--p", "0,0,380", "--json"]);
    let value = json_of(&run);
    assert_eq!(value["payload_kg"], 0.3);
    assert_eq!(value["payload_source"], "[masses] payload_kg");
    assert_close(&triple(&value, "forces_n"), &with(0.3), 1e-12);
    let run = forces(
        dir.path(),
        &[
            "--robot",
            &robot,
            "--p",
            "0,0,380",
            "--payload",
            "0.8",
            "--json",
        ],
    );
    let value = json_of(&run);
    assert_eq!(value["payload_source"], "--payload");
    assert_close(&triple(&value, "forces_n"), &with(0.8), 1e-12);
}

#[test]
fn a_robot_without_masses_is_refused_before_any_row() {
    let dir = tempfile::tempdir().unwrap();
    let needles = [
        "kossel-mini",
        "[masses]",
        "slider_kg",
        "rod_kg",
        "platform_kg",
    ];
    forces(dir.path(), &["--robot", "kossel-mini", "--p", "0,0,200"]).assert_exit(1, &needles);
    // The rows are never read: an input that is not CSV at all does not come into it.
    std::fs::write(dir.path().join("in.csv"), "not, a, header\n\u{1}\n").unwrap();
    let run = forces(
        dir.path(),
        &[
            "--robot",
            "kossel-mini",
            "--input",
            "in.csv",
            "--output",
            "out.csv",
        ],
    );
    run.assert_exit(1, &needles);
    assert!(!run.stderr.contains("column"), "{}", run.stderr);
    assert!(!dir.path().join("out.csv").exists());
}

#[test]
fn bad_payloads_and_unreachable_states_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    for bad in ["-1", "NaN", "20000", "inf"] {
        let run = forces(dir.path(), &["--p", "0,0,380", "--payload", bad]);
        run.assert_exit(1, &["--payload", "accepted a finite mass in [0, 1e4] kg"]);
        assert!(run.stdout.is_empty());
    }
    // The batch is refused before its rows, too (from a file: the run may end before it
    // would read a pipe).
    std::fs::write(dir.path().join("in.csv"), "x\n").unwrap();
    let run = forces(dir.path(), &["--input", "in.csv", "--payload", "-1"]);
    run.assert_exit(1, &["--payload -1"]);
    // An unreachable point exits as `ik` does for it, naming the leg.
    let ik = run_cli(dir.path(), &["ik", "0", "0", "1300"], "");
    let run = forces(dir.path(), &["--p", "0,0,1300"]);
    assert_eq!(run.code, ik.code);
    run.assert_exit(1, &["not reachable", "leg 1"]);
    let run = forces(dir.path(), &["--p", "0,0,1300", "--json"]);
    assert_eq!(run.code, Some(1));
    let value: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    assert!(value["error"].as_str().unwrap().contains("not reachable"));
    assert!(value.get("forces_n").is_none());
    // A rate out of range names its flag and the limit.
    forces(dir.path(), &["--p", "0,0,380", "--a", "0,0,1e12"])
        .assert_exit(1, &["--a: z = ", "<= 1e9"]);
}
