//! The built `deltaspace` binary in batch mode: CSV through files and stdin/stdout ('-'). One
//! output row per input row, in order, with the input columns kept; a failing row fills the
//! error column and the batch goes on. Exit codes: 0 all rows ok, 1 error, 3 some rows failed.

use std::io::Write;

use deltaspace_model::{fk, ik, Point};
use rand::Rng;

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
                Err(message) => row[5..8].iter().all(String::is_empty) && row[8].contains(message),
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
    assert_json_close(&[rows[0]["z"].as_f64().unwrap()], &[model.home.z]);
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
}

/// One line of random CSV-ish text (no line break): numbers, quotes, random bytes, huge
/// fields, blanks, too many or too few fields.
fn random_line(rng: &mut impl Rng) -> Vec<u8> {
    let number = |rng: &mut dyn rand::RngCore| -> String {
        match rng.random_range(0..6) {
            0 => format!("{:.3}", rng.random_range(-200.0..200.0)),
            1 => format!("{}", rng.random_range(380..420)),
            2 => "nan".into(),
            3 => "1e400".into(),
            4 => format!("\"{}\"", rng.random_range(-50..50)),
            _ => format!(" {} ", rng.random_range(-50..50)),
        }
    };
    match rng.random_range(0..12) {
        0 => Vec::new(),
        1 => b"  \t ".to_vec(),
        2 => (0..rng.random_range(1..200))
            .map(|_| rng.random::<u8>())
            .filter(|&b| b != b'\n')
            .collect(),
        3 => {
            let size = if rng.random_bool(0.5) { 70_000 } else { 20_000 };
            format!("{},0,400", "9".repeat(size)).into_bytes()
        }
        4 => format!("\"{},0,400", number(rng)).into_bytes(),
        5 => format!(
            "\"a \"\"quoted\"\", field\",{},{}",
            number(rng),
            number(rng)
        )
        .into_bytes(),
        6 => {
            let count = rng.random_range(0..7);
            let fields: Vec<String> = (0..count).map(|_| number(rng)).collect();
            fields.join(",").into_bytes()
        }
        7 => b"\xff\xfe,0,400".to_vec(),
        8 => b"0,\r0,400".to_vec(),
        _ => format!("{},{},{}", number(rng), number(rng), number(rng)).into_bytes(),
    }
}

/// Hardening item 8, the property: over 200 generated CSV inputs (random bytes, blank lines,
/// quotes, huge fields, CRLF, a last line with or without its break) batch `ik` never panics,
/// exits 0 or 3, writes exactly one row per input line, each with the output's columns and a
/// short error cell, and runs within a bounded address space ([`ADDRESS_SPACE_LIMIT`]).
#[test]
fn batch_ik_gives_one_row_per_input_line_for_generated_csv() {
    let mut rng = common::rng(8);
    let mut with_errors = 0;
    for case in 0..200 {
        let header: &[u8] = match rng.random_range(0..4) {
            0 => b"x,y,z",
            1 => b"\xef\xbb\xbfz,\"x\", y ,note",
            2 => b"note,X,Y,Z",
            _ => b"y,x,z",
        };
        let mut input = header.to_vec();
        let lines = rng.random_range(0..40);
        for _ in 0..lines {
            input.extend_from_slice(if rng.random_bool(0.3) { b"\r\n" } else { b"\n" });
            input.extend(random_line(&mut rng));
        }
        if rng.random_bool(0.5) {
            input.push(b'\n');
        }
        // The lines after the header: each ends at a line break or at the end of the input
        // (an empty tail is no line).
        let breaks = input.iter().filter(|&&b| b == b'\n').count();
        let expected = breaks + usize::from(input.last() != Some(&b'\n')) - 1;
        let fed = feed(&["ik", "--input", "-"], input.clone(), true);
        let context = || format!("case {case}: {:?}", String::from_utf8_lossy(&input));
        assert!(
            matches!(fed.code, Some(0 | 3)) && !fed.stderr.contains("panicked"),
            "{}: exit {:?}: {}",
            context(),
            fed.code,
            fed.stderr
        );
        let stdout = String::from_utf8(fed.stdout).unwrap();
        let mut reader = csv::ReaderBuilder::new().from_reader(stdout.as_bytes());
        let columns = reader.headers().unwrap().len();
        let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
        assert_eq!(rows.len(), expected, "{}", context());
        for row in &rows {
            assert_eq!(row.len(), columns, "{}", context());
            assert!(row[columns - 1].chars().count() < 300, "{}", context());
        }
        assert!(fed.peak_rss_kib < 100 * 1024, "{} KiB", fed.peak_rss_kib);
        with_errors += usize::from(fed.code == Some(3));
    }
    assert!(
        with_errors > 100,
        "the generator makes failing rows: {with_errors}"
    );
}

/// Hardening item 8: batch rows stream, so the peak memory does not grow with the row count
/// (before: 1.24 GiB for 3 M rows). The input is generated on the fly into the child's stdin
/// and its output counted as it comes, so the test holds neither.
#[test]
fn batch_memory_stays_flat_in_the_row_count() {
    let chunk: String = (0..1000)
        .map(|i| {
            let angle = i as f64 * 0.37;
            format!(
                "{:.3},{:.3},{}\n",
                60.0 * angle.cos(),
                60.0 * angle.sin(),
                390 + i % 30
            )
        })
        .collect();
    // Release builds run ten million rows; test-profile builds (slower) one million.
    let big = if cfg!(debug_assertions) {
        1_000
    } else {
        10_000
    };
    let peak = |chunks: usize| {
        let input = b"x,y,z\n".to_vec();
        let chunk = chunk.clone();
        let fed = feed_with(&["ik", "--input", "-"], false, move |stdin| {
            stdin.write_all(&input)?;
            for _ in 0..chunks {
                stdin.write_all(chunk.as_bytes())?;
            }
            Ok(())
        });
        assert_eq!(fed.code, Some(0), "{}", fed.stderr);
        assert_eq!(fed.stdout_lines, 1 + 1000 * chunks as u64);
        fed.peak_rss_kib
    };
    let small = peak(big / 10);
    let large = peak(big);
    eprintln!(
        "peak RSS: {small} KiB for {} rows, {large} KiB for {} rows",
        big * 100,
        big * 1000
    );
    assert!(large > 0, "the child ran too briefly to be sampled");
    assert!(large < 100 * 1024, "{large} KiB");
    assert!(large < small + 16 * 1024, "{small} KiB → {large} KiB");
}

/// What [`feed`] saw of a child.
struct Fed {
    code: Option<i32>,
    stdout: Vec<u8>,
    stdout_lines: u64,
    stderr: String,
    /// The child's peak resident memory (VmHWM), KiB, as last sampled while it ran (every
    /// 10 ms: 0 for a child that ended before the first sample).
    peak_rss_kib: u64,
}

/// The child's address space limit in [`feed`]: an allocation beyond it fails, and the
/// child aborts (it needs some 20 MiB).
const ADDRESS_SPACE_LIMIT: u64 = 512 << 20;

/// Runs the binary with `args`, writing `input` to its stdin.
fn feed(args: &[&str], input: Vec<u8>, keep_stdout: bool) -> Fed {
    feed_with(args, keep_stdout, move |stdin| stdin.write_all(&input))
}

/// VmHWM of process `pid` in KiB, if it is running.
fn vm_hwm_kib(pid: u32) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let line = status.lines().find(|line| line.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// Runs the binary with `args` under [`ADDRESS_SPACE_LIMIT`], `write` filling its stdin from
/// a thread while stdout is read (kept, or only its lines counted) and its memory sampled.
fn feed_with(
    args: &[&str],
    keep_stdout: bool,
    write: impl FnOnce(&mut std::process::ChildStdin) -> std::io::Result<()> + Send + 'static,
) -> Fed {
    use std::io::Read;
    use std::os::unix::process::CommandExt;
    let xdg = std::env::temp_dir().join("deltaspace-xdg");
    std::fs::create_dir_all(&xdg).unwrap();
    let mut command = std::process::Command::new(env!("CARGO_BIN_EXE_deltaspace"));
    command
        .args(args)
        .env("XDG_RUNTIME_DIR", xdg)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped());
    // SAFETY: setrlimit is async-signal-safe; the closure touches nothing else.
    unsafe {
        command.pre_exec(|| {
            let limit = libc::rlimit {
                rlim_cur: ADDRESS_SPACE_LIMIT as libc::rlim_t,
                rlim_max: ADDRESS_SPACE_LIMIT as libc::rlim_t,
            };
            match libc::setrlimit(libc::RLIMIT_AS, &limit) {
                0 => Ok(()),
                _ => Err(std::io::Error::last_os_error()),
            }
        });
    }
    let mut child = command.spawn().unwrap();
    let mut stdin = child.stdin.take().unwrap();
    // The child may stop reading (an error): a broken pipe here is its business.
    let writer = std::thread::spawn(move || drop(write(&mut stdin)));
    let mut stdout = child.stdout.take().unwrap();
    let reader = std::thread::spawn(move || {
        let (mut kept, mut lines, mut buffer) = (Vec::new(), 0u64, vec![0u8; 1 << 16]);
        loop {
            let n = stdout.read(&mut buffer).unwrap();
            if n == 0 {
                return (kept, lines);
            }
            lines += buffer[..n].iter().filter(|&&b| b == b'\n').count() as u64;
            if keep_stdout {
                kept.extend_from_slice(&buffer[..n]);
            }
        }
    });
    let mut stderr = child.stderr.take().unwrap();
    let errors = std::thread::spawn(move || {
        let mut text = String::new();
        stderr.read_to_string(&mut text).unwrap();
        text
    });
    let mut peak = 0;
    let status = loop {
        peak = peak.max(vm_hwm_kib(child.id()).unwrap_or(0));
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    };
    writer.join().unwrap();
    let (stdout, stdout_lines) = reader.join().unwrap();
    Fed {
        code: status.code(),
        stdout,
        stdout_lines,
        stderr: errors.join().unwrap(),
        peak_rss_kib: peak,
    }
}
