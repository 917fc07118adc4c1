//! A map shows its progress phase by phase — the evaluation, the exports and the figures —
//! each task started, moved and finished in order, and records every phase's time.

mod common;

use std::sync::Mutex;

use deltaspace_map::figures::{FigureSettings, Metric, PoseRequest, ViewOptions};
use deltaspace_map::jobs::{run_map, MapRequest};
use deltaspace_map::mesh::MeshRequest;
use deltaspace_map::{Backend, Progress, Thresholds};

/// Every call, in order: ("start", task), ("set", done) and ("finish", "").
#[derive(Default)]
struct Recorder {
    calls: Mutex<Vec<(String, String)>>,
}

impl Progress for Recorder {
    fn start(&self, task: &str, unit: &str, total: u64) {
        self.calls
            .lock()
            .unwrap()
            .push(("start".into(), format!("{task} [{total} {unit}]")));
    }
    fn set(&self, done: u64) {
        self.calls
            .lock()
            .unwrap()
            .push(("set".into(), done.to_string()));
    }
    fn finish(&self) {
        self.calls
            .lock()
            .unwrap()
            .push(("finish".into(), String::new()));
    }
}

fn request(out: &std::path::Path, backend: Backend) -> MapRequest {
    MapRequest {
        robot: "igus-delta-360".into(),
        step: 8.0,
        bounds: None,
        backend,
        adapter: None,
        cylinder_diameter: None,
        out: Some(out.to_path_buf()),
        summary_only: false,
        roundtrip: false,
        thresholds: Thresholds::default(),
        max_memory_mib: 16 << 10,
        figures: FigureSettings {
            metric: Metric::default(),
            z: None,
            pose: PoseRequest::Home,
            view: ViewOptions {
                azimuth_deg: 30.0,
                elevation_deg: 20.0,
                size: (480, 360),
            },
        },
        draw: true,
        accel: None,
        payload: None,
        area: None,
        mesh: MeshRequest {
            formats: Vec::new(),
            z_up: false,
            region: None,
            colour: Metric::default(),
            picture: false,
            memory_limit_bytes: 16 << 30,
        },
        firmware: None,
    }
}

#[test]
fn a_map_shows_each_phase_and_times_it() {
    if !common::has_gpu() {
        return;
    }
    for backend in [Backend::Cpu, Backend::Gpu] {
        let dir = tempfile::tempdir().unwrap();
        let recorder = Recorder::default();
        let outcome = run_map(
            &request(&dir.path().join("m"), backend),
            &deltaspace_gpu::Wgpu,
            &recorder,
        )
        .unwrap();
        let calls = recorder.calls.into_inner().unwrap();
        let started: Vec<&str> = calls
            .iter()
            .filter(|(kind, _)| kind == "start")
            .map(|(_, task)| task.as_str())
            .collect();
        let name = backend.name();
        assert_eq!(started.len(), 3, "{calls:?}");
        assert!(
            started[0].starts_with(&format!("{name} map [")),
            "{started:?}"
        );
        assert_eq!(started[1], "exports [11 files]", "{started:?}");
        assert_eq!(started[2], "figures [7 steps]", "{started:?}");
        // Each task moves to its total and finishes before the next starts.
        let mut open = false;
        for (kind, _) in &calls {
            match kind.as_str() {
                "start" => {
                    assert!(!open, "{calls:?}");
                    open = true;
                }
                "set" => assert!(open, "{calls:?}"),
                _ => {
                    assert!(open, "{calls:?}");
                    open = false;
                }
            }
        }
        assert!(!open);
        for task in ["exports", "figures"] {
            let at = calls.iter().position(|(_, t)| t.starts_with(task)).unwrap();
            let last = calls[at + 1..]
                .iter()
                .take_while(|(kind, _)| kind == "set")
                .last()
                .map(|(_, done)| done.clone());
            let total = started.iter().find(|t| t.starts_with(task)).unwrap();
            let total: String = total
                .split('[')
                .nth(1)
                .unwrap()
                .split(' ')
                .next()
                .unwrap()
                .into();
            assert_eq!(last, Some(total), "{task}: {calls:?}");
        }
        // The phases: one per step, the figures' own, adding up to at most the whole.
        let phases = &outcome.summary.run.phases;
        let names: Vec<&str> = phases.iter().map(|p| p.name.as_str()).collect();
        for wanted in [
            "set-up",
            "adapter",
            "evaluation",
            "readback",
            "exports: slabs",
            "exports: rest",
            "figure view3d.png",
        ] {
            assert!(names.contains(&wanted), "{wanted}: {names:?}");
        }
        let sum: f64 = phases.iter().map(|p| p.seconds).sum();
        assert!(sum <= outcome.summary.run.total_seconds + 1e-9);
        assert_eq!(outcome.figures.len(), 5);
    }
}

/// `bench` reports one task counting its rows: it moves up to its total, which is the number
/// of rows it returns (a row added without being counted, or counted twice, fails this).
#[test]
fn bench_counts_its_rows() {
    let recorder = Recorder::default();
    let (_, _, runs) = deltaspace_gpu::bench::run_igus(12, 1, Some(9810.0), &recorder).unwrap();
    let calls = recorder.calls.into_inner().unwrap();
    let (first, last) = (calls.first().unwrap(), calls.last().unwrap());
    assert_eq!(first.0, "start");
    assert_eq!(first.1, format!("bench [{} rows]", runs.len()), "{calls:?}");
    assert_eq!(last.0, "finish", "{calls:?}");
    let sets: Vec<u64> = calls[1..calls.len() - 1]
        .iter()
        .map(|(kind, done)| {
            assert_eq!(kind, "set", "{calls:?}");
            done.parse().unwrap()
        })
        .collect();
    assert!(sets.windows(2).all(|w| w[0] < w[1]), "{sets:?}");
    assert_eq!(sets.last().copied(), Some(runs.len() as u64), "{sets:?}");
}
