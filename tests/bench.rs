//! `deltaspace bench --size` smoke test: every field present and positive; no timing asserted.

mod common;

/// The runs of `bench --size 16 --repeats 1 --json` with `extra` flags; its peak memory
/// stays within its estimate.
fn bench_runs(extra: &[&str]) -> Vec<serde_json::Value> {
    let mut args = vec!["bench", "--size", "16", "--repeats", "1", "--json"];
    args.extend(extra);
    let stdout = common::ok(&common::deltaspace(&args));
    let json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let memory = &json["memory"];
    let estimate = memory["estimated_peak_mib"].as_f64().unwrap();
    // The peak is known where /proc is.
    if let Some(peak) = memory["peak_rss_mib"].as_f64() {
        assert!(0.0 < peak && peak <= estimate, "{memory}");
    }
    json["runs"].as_array().unwrap().clone()
}

/// `bench --size N --repeats 1 --no-main --json`'s peak memory and its estimate, MiB; `None`
/// where the peak is not known (no /proc).
fn peak_and_estimate(size: &str) -> Option<(f64, f64)> {
    let args = [
        "bench",
        "--size",
        size,
        "--repeats",
        "1",
        "--no-main",
        "--json",
    ];
    let json: serde_json::Value =
        serde_json::from_str(&common::ok(&common::deltaspace(&args))).unwrap();
    let memory = &json["memory"];
    Some((
        memory["peak_rss_mib"].as_f64()?,
        memory["estimated_peak_mib"].as_f64().unwrap(),
    ))
}

/// The estimate's part per sample holds: from `--size 16` to `--size 140` (2.6 M samples) the
/// peak grows by no more than the estimate, and by at least half as much (an estimate far
/// above the peak would refuse sizes that fit).
#[test]
fn the_peak_grows_as_the_estimate_does() {
    let (Some((small, small_estimate)), Some((large, large_estimate))) =
        (peak_and_estimate("16"), peak_and_estimate("140"))
    else {
        eprintln!("skipped: no peak RSS on this system");
        return;
    };
    assert!(large <= large_estimate, "{large} MiB over {large_estimate}");
    let (grown, allowed) = (large - small, large_estimate - small_estimate);
    eprintln!("the peak grew by {grown:.0} MiB, the estimate by {allowed:.0}");
    assert!(
        grown <= allowed && grown >= 0.5 * allowed,
        "{grown} vs {allowed}"
    );
}

/// A size whose estimated peak is over --max-memory-mib is refused before any work, naming
/// the estimate and the largest size that fits.
#[test]
fn a_size_over_the_memory_limit_is_refused() {
    let output = common::deltaspace(&["bench", "--size", "700", "--no-main"]);
    let err = common::stderr(&output);
    assert_eq!(output.status.code(), Some(1), "{err}");
    assert!(err.contains("--size 700 (an estimated peak of"), "{err}");
    assert!(
        err.contains("within the 8192 MiB limit of --max-memory-mib"),
        "{err}"
    );
    let output = common::deltaspace(&["bench", "--size", "64", "--max-memory-mib", "1"]);
    let err = common::stderr(&output);
    assert_eq!(output.status.code(), Some(1), "{err}");
    assert!(
        err.contains("accepted none within the 1 MiB limit"),
        "{err}"
    );
}

#[test]
fn bench_smoke() {
    let runs = bench_runs(&[]);
    let kinds: Vec<&str> = runs.iter().map(|r| r["kind"].as_str().unwrap()).collect();
    for kind in [
        "cpu",
        "cpu_full",
        "cpu_ceiling",
        "memcpy",
        "decode",
        "first_touch",
    ] {
        assert!(kinds.contains(&kind), "no {kind} run: {kinds:?}");
    }
    if std::env::var("DELTASPACE_REQUIRE_GPU").as_deref() == Ok("1") {
        for kind in ["summary", "full", "floor", "ceiling", "sweep"] {
            assert!(kinds.contains(&kind), "no {kind} run: {kinds:?}");
        }
    }
    for run in &runs {
        for field in ["adapter", "backend"] {
            assert!(run[field].is_string(), "{field}: {run}");
        }
        for field in ["samples", "median_s", "min_s", "max_s", "samples_per_s"] {
            assert!(
                run[field].as_f64().is_some_and(|v| v > 0.0),
                "{field}: {run}"
            );
        }
        assert!(run["min_s"].as_f64() <= run["median_s"].as_f64());
        assert!(run["median_s"].as_f64() <= run["max_s"].as_f64());
        match run["kind"].as_str().unwrap() {
            "summary" | "full" | "cpu" | "cpu_full" => {
                for field in ["flops_per_sample", "roofline_samples_per_s"] {
                    assert!(
                        run[field].as_f64().is_some_and(|v| v > 0.0),
                        "{field}: {run}"
                    );
                }
                // GPU map rows carry the compute fraction against the ceiling timed beside
                // each repeat; the CPU rows, timed with no GPU ceiling beside them, do not.
                let beside = run["ceiling_beside_fraction"].as_f64();
                if run["backend"] == "cpu" {
                    assert!(beside.is_none(), "{run}");
                } else {
                    assert!(beside.is_some_and(|v| v > 0.0 && v.is_finite()), "{run}");
                }
            }
            "ceiling" | "cpu_ceiling" => {
                assert!(run["gflops"].as_f64().is_some_and(|v| v > 0.0));
                assert!(run["op"].is_string(), "{run}");
            }
            "sweep" => assert!(run["designs_per_s"].as_f64().is_some_and(|v| v > 0.0)),
            "memcpy" | "first_touch" => {
                assert!(
                    run["gbytes_per_s"].as_f64().is_some_and(|v| v > 0.0),
                    "{run}"
                )
            }
            _ => {}
        }
    }
}

/// `bench --accel`: a summary_accel run beside every adapter's summary run, its flops per
/// sample above the summary's (the reachable samples' dynamics on top) and its time ratio.
#[test]
fn bench_accel_runs_beside_the_summary() {
    let runs = bench_runs(&["--accel", "9810"]);
    let of_kind = |kind: &str| -> Vec<&serde_json::Value> {
        runs.iter().filter(|r| r["kind"] == kind).collect()
    };
    let (summaries, accels) = (of_kind("summary"), of_kind("summary_accel"));
    assert_eq!(summaries.len(), accels.len(), "{runs:?}");
    if std::env::var("DELTASPACE_REQUIRE_GPU").as_deref() == Ok("1") {
        assert!(!accels.is_empty(), "no summary_accel run: {runs:?}");
    }
    for (summary, accel) in summaries.iter().zip(&accels) {
        assert_eq!(summary["adapter"], accel["adapter"]);
        assert_eq!(accel["accel_mm_s2"].as_f64(), Some(9810.0));
        assert!(accel["time_vs_summary"].as_f64().is_some_and(|v| v > 0.0));
        assert!(accel["roofline_fraction"].as_f64().is_some_and(|v| v > 0.0));
        let flops = |run: &serde_json::Value| run["flops_per_sample"].as_f64().unwrap();
        assert!(flops(accel) > flops(summary), "{summary} {accel}");
        assert!(summary.get("time_vs_summary").is_none());
    }
}
