//! The built `deltaspace` binary in batch mode under stress: generated hostile CSV (random
//! bytes, quotes, huge fields, CRLF) gives one row per input line, and a streamed batch's peak
//! memory stays flat in the row count, each child run under a bounded address space. The
//! batch round trips and the CSV format are in `cli_ikfk_batch.rs`.

use std::io::Write;

use rand::Rng;

mod common;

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
