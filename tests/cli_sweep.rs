//! `deltaspace sweep` and `sweep-merge` from the command line: the outputs, best.toml
//! reproducing its row through `map --summary-only` on both backends, bad input refused with
//! a message and exit code 1, a changed spec refused without --restart, and merged shards.

mod common;

use std::path::Path;
use std::process::Output;

use common::{deltaspace, ok};

/// The sweep tests' spec with the default batch size.
fn spec_text() -> String {
    common::SWEEP_SPEC.replace("batch = 2\n", "")
}

/// `deltaspace sweep --spec SPEC --out OUT --backend cpu` and `extra`.
fn cpu_sweep(spec: &str, out: &str, extra: &[&str]) -> Output {
    let args = ["sweep", "--spec", spec, "--out", out, "--backend", "cpu"];
    deltaspace(&[&args[..], extra].concat())
}

fn refused(output: &Output) -> String {
    assert_eq!(output.status.code(), Some(1), "{output:?}");
    String::from_utf8_lossy(&output.stderr).into_owned()
}

fn write_spec(dir: &Path, text: &str) -> String {
    let path = dir.join("spec.toml");
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_string()
}

/// The row of `design` in results.csv, by column name.
fn row(csv_path: &Path, design: u64) -> Vec<(String, String)> {
    let (header, rows) = common::parse_csv(&std::fs::read_to_string(csv_path).unwrap());
    let record = rows
        .into_iter()
        .find(|r| r[0].parse::<u64>().unwrap() == design)
        .unwrap();
    header.into_iter().zip(record).collect()
}

/// A summary field of `map --json` by its results.csv path (`a.b`, `z_range_mm[1]`).
fn json_field(json: &serde_json::Value, path: &str) -> Option<f64> {
    let value = match path.split_once('.') {
        Some((a, b)) => &json[a][b],
        None => match path.strip_suffix(']') {
            Some(indexed) => {
                let (name, index) = indexed.split_once('[').unwrap();
                &json[name][index.parse::<usize>().unwrap()]
            }
            None => &json[path],
        },
    };
    value.as_f64()
}

/// Runs the sweep on `backend`, then `map --summary-only` of best.toml with the command the
/// sweep prints; every summary field of the map equals the best design's row.
fn best_reproduces_its_row(backend: &str) {
    let dir = tempfile::tempdir().unwrap();
    let spec = write_spec(dir.path(), &spec_text());
    let out = dir.path().join("out");
    let stdout = ok(&deltaspace(&[
        "sweep",
        "--spec",
        &spec,
        "--out",
        out.to_str().unwrap(),
        "--backend",
        backend,
        "--json",
    ]));
    let json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let best = &json["best"];
    assert_eq!(json["designs"], 6);
    for name in [
        "results.csv",
        "best.toml",
        "sweep.json",
        "sweep_cylinder_at_diameter_height_mm.png",
    ] {
        assert!(out.join(name).exists(), "{name}");
    }
    let png = image::open(out.join("sweep_cylinder_at_diameter_height_mm.png")).unwrap();
    assert_eq!((png.width(), png.height()), (1400, 1000));
    let command = best["map_command"]
        .as_str()
        .unwrap()
        .replace("best.toml", out.join("best.toml").to_str().unwrap());
    let mut args: Vec<&str> = command.split_whitespace().skip(1).collect();
    let map_out = dir.path().join("map");
    args.extend(["--json", "--no-render", "--out", map_out.to_str().unwrap()]);
    let map: serde_json::Value = serde_json::from_str(&ok(&deltaspace(&args))).unwrap();
    assert_eq!(map["backend"], backend);
    let design = best["design"].as_u64().unwrap();
    let cells = row(&out.join("results.csv"), design);
    let mut compared = 0;
    // serde_json's default float parser may be one ulp off on 17-digit numbers (the rows are
    // equal bit for bit in memory: tests/sweep.rs), so JSON values are compared to 1e-15.
    let same = |a: Option<f64>, b: Option<f64>| match (a, b) {
        (Some(a), Some(b)) => (a - b).abs() <= 1e-15 * a.abs().max(b.abs()),
        (a, b) => a == b,
    };
    let summary_cells = cells
        .iter()
        .skip_while(|(c, _)| c != "error")
        .skip(1)
        .filter(|(c, _)| c != "row_digest");
    for (column, cell) in summary_cells {
        let expected: Option<f64> = (!cell.is_empty()).then(|| cell.parse().unwrap());
        let map_value = json_field(&map, column);
        assert!(
            same(map_value, expected),
            "{column} of design {design}: map {map_value:?}, row {expected:?}"
        );
        let printed = json_field(&best["summary"], column);
        assert!(
            same(printed, expected),
            "--json {column}: {printed:?}, row {expected:?}"
        );
        compared += 1;
    }
    assert_eq!(
        compared,
        deltaspace_map::sweep::fields::columns(false).len()
    );
    assert!(compared >= 19, "the fixed fields alone are 19");
    // The comparison can fail: another design's row differs from this map.
    let other = row(&out.join("results.csv"), (design + 1) % 6);
    assert!(other.iter().zip(&cells).skip(3).any(|(a, b)| a != b));
}

#[test]
fn cpu_sweep_writes_its_outputs_and_best_toml_reproduces_the_row() {
    best_reproduces_its_row("cpu");
}

#[test]
fn gpu_sweep_writes_its_outputs_and_best_toml_reproduces_the_row() {
    if !common::has_gpu() {
        return;
    }
    best_reproduces_its_row("gpu");
}

#[test]
fn bad_input_is_refused_with_the_field_and_exit_code_1() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let out = out.to_str().unwrap();
    let bad = |from: &str, to: &str| {
        let spec = write_spec(dir.path(), &spec_text().replace(from, to));
        refused(&cpu_sweep(&spec, out, &[]))
    };
    assert!(bad("rod_length = [380", "rod_lenght = [380").contains("rod_lenght"));
    assert!(bad("step = 20 }", "step = 0 }").contains("step = 0"));
    assert!(bad("start = 200, stop = 240", "start = 240, stop = 200")
        .contains("stop = 200 < start = 240"));
    assert!(bad("\"gci\"", "\"dexterity\"").contains("dexterity"));
    let spec = write_spec(dir.path(), &spec_text());
    let many = refused(&deltaspace(&[
        "sweep",
        "--spec",
        &spec,
        "--out",
        out,
        "--max-designs",
        "5",
    ]));
    assert!(
        many.contains("6 designs") && many.contains("--max-designs 5"),
        "{many}"
    );
    let shard = refused(&deltaspace(&[
        "sweep", "--spec", &spec, "--out", out, "--shard", "0/4",
    ]));
    assert!(shard.contains("--shard 0/4"), "{shard}");
    // The same spec runs; then a changed one is refused until --restart.
    ok(&cpu_sweep(&spec, out, &[]));
    let rerun = cpu_sweep(&spec, out, &[]);
    assert!(String::from_utf8_lossy(&rerun.stderr).contains("skipping 6 designs already done"));
    let changed = write_spec(dir.path(), &spec_text().replace("[380, 420]", "[380, 400]"));
    let message = refused(&cpu_sweep(&changed, out, &[]));
    assert!(
        message.contains("params") && message.contains("--restart"),
        "{message}"
    );
    ok(&cpu_sweep(&changed, out, &["--restart"]));
}

#[test]
fn sweep_merge_combines_shards_into_the_single_run_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let spec = write_spec(dir.path(), &spec_text());
    let path = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    ok(&cpu_sweep(&spec, &path("single"), &[]));
    for k in 1..=3 {
        let shard = format!("{k}/3");
        let stdout = ok(&cpu_sweep(
            &spec,
            &path(&format!("s{k}")),
            &["--shard", &shard],
        ));
        assert!(
            stdout.contains(&format!("shard {shard} complete")),
            "{stdout}"
        );
    }
    let missing = refused(&deltaspace(&[
        "sweep-merge",
        &path("s1"),
        &path("s2"),
        "--out",
        &path("merged"),
    ]));
    assert!(missing.contains("missing shard(s) 3/3"), "{missing}");
    let stdout = ok(&deltaspace(&[
        "sweep-merge",
        &path("s1"),
        &path("s2"),
        &path("s3"),
        "--out",
        &path("merged"),
    ]));
    assert!(stdout.contains("best: design"), "{stdout}");
    for name in [
        "results.csv",
        "best.toml",
        "sweep_cylinder_at_diameter_height_mm.png",
    ] {
        let merged = std::fs::read(dir.path().join("merged").join(name)).unwrap();
        let single = std::fs::read(dir.path().join("single").join(name)).unwrap();
        assert_eq!(merged, single, "{name}");
    }
    // A merge into its own earlier output replaces it; into a shard's folder, a folder of
    // someone's own files or another sweep's folder it is refused, and nothing there changes.
    let merge_into = |out: &str| {
        deltaspace(&[
            "sweep-merge",
            &path("s1"),
            &path("s2"),
            &path("s3"),
            "--out",
            out,
        ])
    };
    ok(&merge_into(&path("merged")));
    let mine = dir.path().join("mine");
    std::fs::create_dir(&mine).unwrap();
    std::fs::write(mine.join("best.toml"), "my robot").unwrap();
    // Refused, naming the file, and the folder left as it was.
    let refused_untouched = |output: &Output| {
        let err = refused(output);
        assert!(
            err.contains("best.toml exists but sweep.json does not"),
            "{err}"
        );
        let kept = std::fs::read_to_string(mine.join("best.toml")).unwrap();
        assert_eq!(kept, "my robot");
        assert!(!mine.join("results.csv").exists());
    };
    refused_untouched(&merge_into(mine.to_str().unwrap()));
    refused_untouched(&cpu_sweep(&spec, mine.to_str().unwrap(), &["--restart"]));
    ok(&cpu_sweep(&spec, &path("s4"), &["--shard", "1/2"]));
    let err = refused(&merge_into(&path("s4")));
    assert!(err.contains("it is the folder of shard 1/2"), "{err}");
    let other_dir = dir.path().join("other-spec");
    std::fs::create_dir(&other_dir).unwrap();
    let other = write_spec(
        &other_dir,
        &spec_text().replace("step = 12.0", "step = 14.0"),
    );
    ok(&cpu_sweep(&other, &path("other"), &[]));
    let before = std::fs::read(dir.path().join("other").join("results.csv")).unwrap();
    let err = refused(&merge_into(&path("other")));
    assert!(
        err.contains("it holds the results of another sweep"),
        "{err}"
    );
    let after = std::fs::read(dir.path().join("other").join("results.csv")).unwrap();
    assert_eq!(before, after);
}

/// A sweep killed (SIGKILL) in the middle, then rerun with the same --out, says how many
/// designs it skips and ends with the results.csv of an uninterrupted run.
#[test]
fn a_killed_sweep_resumes_to_the_uninterrupted_table() {
    let dir = tempfile::tempdir().unwrap();
    let text = spec_text()
        .replace("step = 12.0", "step = 8.0\nbatch = 1")
        .replace("[380, 420]", "{ start = 370, stop = 430, step = 10 }");
    let spec = write_spec(dir.path(), &text);
    let path = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    ok(&cpu_sweep(&spec, &path("whole"), &[]));
    let expected = std::fs::read(dir.path().join("whole/results.csv")).unwrap();
    let mut child = common::command(&[
        "sweep",
        "--spec",
        &spec,
        "--out",
        &path("killed"),
        "--backend",
        "cpu",
    ])
    .stdout(std::process::Stdio::null())
    .spawn()
    .unwrap();
    let csv = dir.path().join("killed/results.csv");
    let rows = || std::fs::read_to_string(&csv).map_or(0, |t| t.lines().count().saturating_sub(1));
    let start = std::time::Instant::now();
    while rows() < 2 && start.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let kept = std::fs::read_to_string(&csv).unwrap();
    let complete_rows = kept.matches('\n').count() - 1;
    assert!(
        complete_rows < 21,
        "the run finished before it was killed; nothing was tested"
    );
    let rerun = cpu_sweep(&spec, &path("killed"), &[]);
    ok(&rerun);
    let note = String::from_utf8_lossy(&rerun.stderr);
    assert!(
        note.contains(&format!("skipping {complete_rows} designs already done")),
        "{note}"
    );
    assert_eq!(std::fs::read(&csv).unwrap(), expected);
}

/// Hardening item 5 through the binary, the layout that failed: the first run's spec saved
/// again under another file name with only `batch`, a comment or `341` → `341.0` changed was
/// refused, blamed on "[objective], [constraints] or [plot]". It resumes now (noting the new
/// name); an edited results.csv row is refused naming the line; a real change names its key.
#[test]
fn a_spec_saved_under_another_name_resumes_and_edits_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let base = spec_text().replace("cylinder_diameter = 250.0", "cylinder_diameter = 341");
    let write = |name: &str, text: &str| {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        path.to_str().unwrap().to_string()
    };
    let first = write("spec.toml", &format!("batch = 2\n{base}"));
    let out = dir.path().join("out");
    let out = out.to_str().unwrap();
    let whole = dir.path().join("whole");
    ok(&cpu_sweep(&first, whole.to_str().unwrap(), &[]));
    let expected = std::fs::read(whole.join("results.csv")).unwrap();
    ok(&cpu_sweep(&first, out, &["--max-batches", "1"]));
    let variants = [
        ("batch.toml", format!("batch = 3\n{base}")),
        ("comment.toml", format!("batch = 2\n# again\n{base}")),
        (
            "float.toml",
            format!("batch = 2\n{}", base.replace("= 341", "= 341.0")),
        ),
    ];
    for (name, text) in &variants {
        let spec = write(name, text);
        let run = cpu_sweep(&spec, out, &["--max-batches", "1"]);
        let stderr = String::from_utf8_lossy(&run.stderr).into_owned();
        assert!(run.status.success(), "{name}: {stderr}");
        let stem = name.trim_end_matches(".toml");
        assert!(
            stderr.contains(&format!("now named {stem}")),
            "{name}: {stderr}"
        );
    }
    ok(&cpu_sweep(&first, out, &[]));
    assert_eq!(
        std::fs::read(dir.path().join("out/results.csv")).unwrap(),
        expected
    );

    // An edited row: reachable of design 2 (line 4) plus 1.
    let csv_path = dir.path().join("out/results.csv");
    let text = std::fs::read_to_string(&csv_path).unwrap();
    let (header, rows) = common::parse_csv(&text);
    let reachable = header.iter().position(|h| h == "reachable").unwrap();
    let cell = &rows[2][reachable];
    let line = text.lines().nth(3).unwrap();
    let edited_line = line.replacen(
        &format!(",{cell},"),
        &format!(",{},", cell.parse::<u64>().unwrap() + 1),
        1,
    );
    std::fs::write(&csv_path, text.replacen(line, &edited_line, 1)).unwrap();
    let message = refused(&cpu_sweep(&first, out, &[]));
    assert!(
        message.contains("line 4: design 2") && message.contains("row_digest"),
        "{message}"
    );
    // After --restart, a real change is refused, named with its values.
    ok(&cpu_sweep(&first, out, &["--restart"]));
    let changed = base.replace("= 341", "= 300");
    let changed = write("changed.toml", &format!("batch = 2\n{changed}"));
    let message = refused(&cpu_sweep(&changed, out, &[]));
    assert!(
        message.contains("cylinder_diameter: 341.0 → 300.0"),
        "{message}"
    );
}

/// Designs with no reachable sample have no gci (a mean over no samples): the column is
/// empty and no design is ranked by it (gci was 0, which `minimise = "gci"` picked).
#[test]
fn empty_designs_have_no_gci_and_are_not_ranked_by_it() {
    let dir = tempfile::tempdir().unwrap();
    let spec = write_spec(
        dir.path(),
        "robot = \"igus-delta-360\"\nstep = 20.0\nbox = [1000, 2000, 1000, 2000, 0, 100]\n\
         [params]\nrod_length = [380, 420]\n[objective]\nminimise = \"gci\"\n",
    );
    let out = dir.path().join("out");
    let stdout = ok(&cpu_sweep(&spec, out.to_str().unwrap(), &[]));
    assert!(
        stdout.contains("no design is feasible: none has a value of gci"),
        "{stdout}"
    );
    for design in 0..2 {
        let row = row(&out.join("results.csv"), design);
        let cell = |name: &str| row.iter().find(|(k, _)| k == name).unwrap().1.clone();
        assert_eq!(cell("reachable"), "0");
        assert_eq!(cell("gci"), "", "{row:?}");
    }
    assert!(!out.join("best.toml").exists());
}
