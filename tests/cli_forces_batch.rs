//! `deltaspace forces` (DESIGN §8, §9), the built binary, on batches: one row per input line,
//! the error column, exit 3; the payload's precedence; refusals. One state is in
//! tests/cli_forces.rs.

use std::path::Path;

use deltaspace_model::{Forces, Friction, Masses, RodModel};

mod cli_forces_common;
mod common;
use cli_forces_common::{
    assert_close, forces, igus_file, igus_masses, json_of, reference, state, triple,
};
use common::{parse_csv, run_cli};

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
