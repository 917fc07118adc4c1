//! The built `deltaspace` binary in batch mode: CSV through files and stdin/stdout ('-'). One
//! output row per input row, in order, with the input columns kept; a failing row fills the
//! error column and the batch goes on. Exit codes: 0 all rows ok, 1 error, 3 some rows failed.
//! Generated hostile CSV and the memory of a streamed batch are in `cli_ikfk_batch_stress.rs`.

use deltaspace_model::{fk, ik, Point};

mod common;
use common::{igus, parse_csv, run_cli as deltaspace};

/// serde_json (without its float_roundtrip feature) may parse a float 1 ulp off what was printed.
fn assert_json_close(found: &[f64], expected: &[f64]) {
    for (a, b) in found.iter().zip(expected) {
        assert!(
            (a - b).abs() <= 1e-12 * b.abs().max(1.0),
            "{found:?} vs {expected:?}"
        );
    }
}

/// Rows `id,z,note,x,y`, columns deliberately out of order; every 7th is unreachable and
/// every 11th has a non-number, so the failures are spread through the batch.
fn ik_batch_input(rows: usize) -> (String, Vec<Result<[f64; 3], &'static str>>) {
    let model = igus();
    let mut text = String::from("id,z,note,x,y\n");
    let mut expected = Vec::new();
    for i in 0..rows {
        let angle = i as f64 * 0.37;
        let (x, y, z) = (
            60.0 * angle.cos(),
            60.0 * angle.sin(),
            380.0 + (i % 40) as f64,
        );
        if i % 11 == 5 {
            text.push_str(&format!("r{i},{z},\"bad, value\",{x},oops\n"));
            expected.push(Err("y = 'oops' is not a finite number"));
        } else if i % 7 == 3 {
            text.push_str(&format!("r{i},{},far,{x},{y}\n", z + 900.0));
            expected.push(Err("leg 1: no real solution"));
        } else {
            text.push_str(&format!("r{i},{z},ok,{x},{y}\n"));
            expected.push(Ok(ik(&model, Point::new(x, y, z)).unwrap()));
        }
    }
    (text, expected)
}

/// Where `output` departs from `expected`, if anywhere.
fn ik_batch_mismatch(output: &str, expected: &[Result<[f64; 3], &str>]) -> Result<(), String> {
    let (header, rows) = parse_csv(output);
    if header != ["id", "z", "note", "x", "y", "q1", "q2", "q3", "error"] {
        return Err(format!("header {header:?}"));
    }
    if rows.len() != expected.len() {
        return Err(format!(
            "{} rows for {} input rows",
            rows.len(),
            expected.len()
        ));
    }
    for (i, (row, want)) in rows.iter().zip(expected).enumerate() {
        let fine = row[0] == format!("r{i}")
            && match want {
                Ok(q) => {
                    row[8].is_empty()
                        && (0..3).all(|leg| {
                            row[5 + leg]
                                .parse::<f64>()
                                .is_ok_and(|found| (found - q[leg]).abs() <= 1e-9)
                        })
                }
                // Every error names its line (the header is line 1).
                Err(message) => {
                    row[5..8].iter().all(String::is_empty)
                        && row[8].contains(message)
                        && row[8].starts_with(&format!("line {}: ", i + 2))
                }
            };
        if !fine {
            return Err(format!("row {i}: {row:?}, expected {want:?}"));
        }
    }
    Ok(())
}

#[test]
fn ik_batch_through_files_keeps_rows_and_reports_failures() {
    let dir = tempfile::tempdir().unwrap();
    let (input, expected) = ik_batch_input(300);
    std::fs::write(dir.path().join("in.csv"), &input).unwrap();
    std::fs::write(dir.path().join("out.csv"), "stale content that must go\n").unwrap();
    let run = deltaspace(
        dir.path(),
        &["ik", "--input", "in.csv", "--output", "out.csv"],
        "",
    );
    assert_eq!(run.code, Some(3), "some rows failed: {}", run.stderr);
    assert!(run.stdout.is_empty());
    let failed = expected.iter().filter(|row| row.is_err()).count();
    assert!(
        run.stderr.contains(&format!("{failed} of 300 rows failed")),
        "{}",
        run.stderr
    );
    let output = std::fs::read_to_string(dir.path().join("out.csv")).unwrap();
    ik_batch_mismatch(&output, &expected).unwrap();
    // Written atomically: nothing but the input and the output is left in the folder.
    let mut names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["in.csv", "out.csv"]);
    // The check can fail: a shifted expectation is caught.
    assert!(ik_batch_mismatch(&output, &expected[1..]).is_err());
    let mut swapped = expected.clone();
    swapped.swap(0, 1);
    assert!(ik_batch_mismatch(&output, &swapped).is_err());
}

#[test]
fn ik_batch_through_stdin_and_stdout() {
    let dir = tempfile::tempdir().unwrap();
    let (input, expected) = ik_batch_input(40);
    for args in [
        &["ik", "--input", "-"][..],
        &["ik", "--input", "-", "--output", "-"][..],
    ] {
        let run = deltaspace(dir.path(), args, &input);
        assert_eq!(run.code, Some(3), "{}", run.stderr);
        ik_batch_mismatch(&run.stdout, &expected).unwrap();
    }
    // All rows good: exit 0 and an empty error column.
    let good = "x,y,z\n0,0,400\n10,-20,420\n";
    let run = deltaspace(dir.path(), &["ik", "--input", "-"], good);
    assert_eq!(run.code, Some(0), "{}", run.stderr);
    let (header, rows) = parse_csv(&run.stdout);
    assert_eq!(header, ["x", "y", "z", "q1", "q2", "q3", "error"]);
    assert_eq!(rows.len(), 2);
    assert!(rows.iter().all(|row| row[6].is_empty()), "{rows:?}");
    assert!(
        dir.path().read_dir().unwrap().next().is_none(),
        "stdout mode writes no file"
    );
}

#[test]
fn fk_batch_and_json_batch() {
    let dir = tempfile::tempdir().unwrap();
    let model = igus();
    let input = "q3,q1,q2,label\n73.4,73.4,73.4,home\n10,200,10,over\n140,5,60,corner\n1,2\n";
    let run = deltaspace(
        dir.path(),
        &["fk", "--input", "-", "--output", "fk.csv"],
        input,
    );
    assert_eq!(run.code, Some(3), "{}", run.stderr);
    let (header, rows) = parse_csv(&std::fs::read_to_string(dir.path().join("fk.csv")).unwrap());
    assert_eq!(header, ["q3", "q1", "q2", "label", "x", "y", "z", "error"]);
    assert_eq!(rows.len(), 4);
    let point =
        |row: &Vec<String>| -> [f64; 3] { std::array::from_fn(|i| row[4 + i].parse().unwrap()) };
    for (row, q) in [(&rows[0], [73.4; 3]), (&rows[2], [5.0, 60.0, 140.0])] {
        let p = fk(&model, q).unwrap().to_array();
        assert!(
            (0..3).all(|i| (point(row)[i] - p[i]).abs() <= 1e-9),
            "{row:?} vs {p:?}"
        );
        assert_eq!(row[7], "");
    }
    assert!(
        rows[1][7].contains("q1 = 200 mm is outside the stroke"),
        "{:?}",
        rows[1]
    );
    assert!(
        rows[3][7].contains("column 'q2' is missing"),
        "short row: {:?}",
        rows[3]
    );
    assert_eq!(
        rows[3][..4],
        ["1", "2", "", ""],
        "a short row is padded, not dropped"
    );

    let run = deltaspace(
        dir.path(),
        &["fk", "--input", "-", "--json"],
        "q1,q2,q3\n73.4,73.4,73.4\n0,0,-5\n",
    );
    assert_eq!(run.code, Some(3), "{}", run.stderr);
    let value: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    let rows = value.as_array().unwrap();
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0]["error"], serde_json::Value::Null);
    assert_json_close(&[rows[0]["z"].as_f64().unwrap()], &[model.home().z]);
    assert!(
        rows[1]["error"].as_str().unwrap().contains("q3 = -5 mm"),
        "{}",
        rows[1]
    );
}

#[test]
fn a_header_without_the_needed_columns_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("in.csv"), "x,y,height\n0,0,400\n").unwrap();
    let run = deltaspace(
        dir.path(),
        &["ik", "--input", "in.csv", "--output", "out.csv"],
        "",
    );
    assert_eq!(run.code, Some(1));
    assert!(run.stdout.is_empty());
    for part in [
        "in.csv",
        "no column 'z'",
        "expected columns x,y,z",
        "found x,y,height",
    ] {
        assert!(run.stderr.contains(part), "{:?} lacks {part:?}", run.stderr);
    }
    assert!(
        !dir.path().join("out.csv").exists(),
        "no output on a failed batch"
    );
    let leftovers: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(leftovers.len(), 1, "only in.csv: {leftovers:?}");

    deltaspace(dir.path(), &["fk", "--input", "-"], "x,y,z\n0,0,400\n")
        .assert_exit(1, &["no column 'q1'"]);
    deltaspace(dir.path(), &["ik", "--input", "missing.csv"], "").assert_exit(1, &["missing.csv"]);
}

/// Hardening item 8: a blank line was dropped and a line with extra fields converted as if
/// they were not there; each is now an error row in its place (exit 3), so the output has
/// one row per input line, in CSV and in JSON. CRLF line ends, a line of spaces and a last
/// line without its line break included.
#[test]
fn blank_lines_and_extra_fields_are_error_rows_in_place() {
    let dir = tempfile::tempdir().unwrap();
    let input = "x,y,z\r\n0,0,400\r\n\r\n10,-20,420,99\r\n   \n10,-20,420";
    let run = deltaspace(dir.path(), &["ik", "--input", "-"], input);
    run.assert_exit(3, &["3 of 5 rows failed"]);
    let (header, rows) = parse_csv(&run.stdout);
    assert_eq!(header, ["x", "y", "z", "q1", "q2", "q3", "error"]);
    assert_eq!(rows.len(), 5, "{rows:?}");
    let q = ik(&igus(), Point::new(10.0, -20.0, 420.0)).unwrap();
    assert_eq!(rows[4][..3], ["10", "-20", "420"]);
    assert!((rows[4][3].parse::<f64>().unwrap() - q[0]).abs() < 1e-9);
    assert!(rows[0][6].is_empty() && rows[4][6].is_empty(), "{rows:?}");
    assert!(rows[1][6].contains("line 3 is blank"), "{:?}", rows[1]);
    assert_eq!(
        rows[2][..3],
        ["10", "-20", "420"],
        "the header's columns are kept"
    );
    assert!(rows[2][3..6].iter().all(String::is_empty), "{:?}", rows[2]);
    assert!(
        rows[2][6].contains("line 4 has 4 fields, the header 3"),
        "{:?}",
        rows[2]
    );
    assert!(rows[3][6].contains("line 5 is blank"), "{:?}", rows[3]);

    let run = deltaspace(dir.path(), &["ik", "--input", "-", "--json"], input);
    run.assert_exit(3, &[]);
    let value: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    let objects = value.as_array().unwrap();
    assert_eq!(objects.len(), 5);
    for (object, error) in
        objects
            .iter()
            .zip([None, Some("blank"), Some("4 fields"), Some("blank"), None])
    {
        match error {
            None => assert!(object["error"].is_null(), "{object}"),
            Some(part) => assert!(object["error"].as_str().unwrap().contains(part), "{object}"),
        }
    }
    // The JSON array keeps serde_json's pretty layout, and an empty batch is `[]`.
    let run = deltaspace(dir.path(), &["ik", "--input", "-", "--json"], "x,y,z\n");
    run.assert_exit(0, &[]);
    assert_eq!(run.stdout, "[]\n");
}

/// Hardening item 8: a header that names a column twice was read with the first of the two
/// (and JSON objects lost one of them); it is refused with exit 1, naming the column, and no
/// output file is written.
#[test]
fn a_header_naming_a_column_twice_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    for (header, needle) in [
        ("x,y,z,x", "column 'x' twice (columns 1 and 4)"),
        ("x,y,Z,z", "column 'z' twice (columns 3 and 4)"),
        ("id,x,y,z,id", "column 'id' twice (columns 1 and 5)"),
    ] {
        let input = format!("{header}\n0,0,400,1,2\n");
        std::fs::write(dir.path().join("in.csv"), input).unwrap();
        let run = deltaspace(
            dir.path(),
            &["ik", "--input", "in.csv", "--output", "out.csv"],
            "",
        );
        run.assert_exit(1, &["in.csv", needle]);
        assert!(!dir.path().join("out.csv").exists(), "{header}");
    }
    // A column the output adds would be named twice in the output's header.
    for (command, header, column) in [
        ("ik", "x,y,z,q1,q2,q3,error", "q1"),
        ("ik", "x,y,z,error", "error"),
        ("fk", "q1,q2,q3,Z", "z"),
    ] {
        let input = format!("{header}\n0,0,400,1,2,3,x\n");
        std::fs::write(dir.path().join("in.csv"), input).unwrap();
        let run = deltaspace(
            dir.path(),
            &[command, "--input", "in.csv", "--output", "out.csv"],
            "",
        );
        let needle = format!("the header has a column '{column}', which the output adds");
        run.assert_exit(1, &["in.csv", &needle]);
        assert!(!dir.path().join("out.csv").exists(), "{header}");
    }
}
