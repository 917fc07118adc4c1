//! The closed loop on a rotary delta (DESIGN §9, §11.2): the irb360-class follows
//! examples/rotary-pick.toml with the computed-torque controller and an exact model (and
//! does not with its model's masses 20 % off); PD with gravity compensation holds a pose
//! with the model's static torques; the CLI's report.json and samples.csv speak degrees and
//! N·m; a batch runs on the CPU and on the GPU (tests/rotary_simulate_gpu.rs compares the two
//! lane by lane).

mod common;

use std::path::{Path, PathBuf};

use deltaspace_map::resolve_model;
use deltaspace_map::simulation::{
    resolve, simulate, Command, Commanded, ControlSpec, Controller, Origin, PlanCommand,
    PlantActuators, SimRun,
};
use deltaspace_map::trajectory::{plan, Overrides, Waypoints};
use deltaspace_model::{rest_affine, Architecture, Geometry, Model, RodModel};
use glam::DVec3;

const ROTARY_PICK: &str = include_str!("../examples/rotary-pick.toml");

fn irb360() -> (Geometry, Model) {
    resolve_model("irb360-class").expect("the preset")
}

fn origin() -> Origin<'static> {
    Origin {
        file: "rotary-pick.toml",
        payload_error: "payload_error_kg",
        robot: "test-robot.toml",
    }
}

fn rotary_spec() -> ControlSpec {
    ControlSpec {
        architecture: Architecture::RotaryDelta,
        ..ControlSpec::default()
    }
}

/// The pick followed with `spec` on the irb360-class (no friction: the preset has no
/// `[actuators]`).
fn follow(spec: &ControlSpec) -> SimRun {
    let (geometry, model) = irb360();
    let waypoints =
        Waypoints::parse(ROTARY_PICK, "rotary-pick.toml", Overrides::default()).unwrap();
    let plan = plan(&model, &waypoints).expect("plannable");
    let command = PlanCommand {
        model: &model,
        plan: &plan,
    };
    let masses = geometry.masses().expect("irb360-class has [masses]");
    let actuators = PlantActuators::of(&geometry);
    assert_eq!(actuators.friction, Default::default());
    let resolved = resolve(&model, &command, masses, actuators, spec, origin()).unwrap();
    assert_eq!(resolved.gains_source, "bandwidth");
    simulate(&model, &command, &resolved.setup)
}

/// Computed torque on the exact model: what is left is RK4's quadrature defect of the plan's
/// own motion where its acceleration jumps (trapezoid profiles), measured 2.03e-3 mm (rms 3.9e-4); with the
/// model's bodies 20 % light the same run misses by 0.354 mm (held to > 50 × the bound).
#[test]
fn computed_torque_with_the_exact_model_tracks_the_pick() {
    let run = follow(&rotary_spec());
    assert!(run.stop.is_none(), "{:?}", run.stop);
    let bound = 5e-3;
    println!(
        "exact model: tracking max {:.3e} mm, rms {:.3e} mm, final {:.3e} mm, torque peaks {:?} N·m",
        run.tracking.max,
        run.tracking.rms(),
        run.final_error,
        run.effort_max
    );
    assert!(run.tracking.max < bound, "{}", run.tracking.max);
    assert!(run.effort_max.iter().all(|&tau| tau > 1.0 && tau < 1e3));
    // The planted error: the controller's model 20 % light.
    let off = follow(&ControlSpec {
        model_mass_scale: 0.8,
        ..rotary_spec()
    });
    println!(
        "model masses x 0.8: tracking max {:.3e} mm",
        off.tracking.max
    );
    assert!(
        off.stop.is_some() || off.tracking.max > 50.0 * bound,
        "{}",
        off.tracking.max
    );
}

/// At rest at one pose.
struct Hold(DVec3, f64);

impl Command for Hold {
    fn at(&self, _t: f64) -> Result<Commanded, String> {
        Ok(Commanded {
            p: self.0,
            v: DVec3::ZERO,
            a: DVec3::ZERO,
            segment: 0,
        })
    }

    fn duration(&self) -> f64 {
        self.1
    }

    fn segments(&self) -> usize {
        1
    }
}

/// PD with gravity compensation at rest: the torques are the model's holding torques G of
/// `rest_affine` and the platform does not move; the actuators do no work.
#[test]
fn pd_gravity_at_rest_holds_with_the_static_torques() {
    let (geometry, model) = irb360();
    let masses = geometry.masses().unwrap();
    for p in [DVec3::new(0.0, 0.0, 815.0), DVec3::new(-150.0, 40.0, 840.0)] {
        let command = Hold(p, 0.1);
        let spec = ControlSpec {
            controller: Controller::PdGravity,
            settle_s: 0.0,
            ..rotary_spec()
        };
        let setup = resolve(
            &model,
            &command,
            masses,
            PlantActuators::of(&geometry),
            &spec,
            origin(),
        )
        .unwrap()
        .setup;
        let run = simulate(&model, &command, &setup);
        assert!(run.stop.is_none());
        let g = rest_affine(&model, &masses, p, RodModel::Exact)
            .unwrap()
            .effort_g;
        let worst_torque = run
            .samples
            .iter()
            .flat_map(|s| (0..3).map(move |i| (s.effort[i] - g[i]).abs()))
            .fold(0.0, f64::max);
        println!(
            "{p}: G {g:?} N·m, |τ − G| ≤ {worst_torque:.2e} N·m, drift {:.2e} mm, energy {:.2e} J",
            run.tracking.max, run.energy_j
        );
        assert!(g.iter().any(|g| g.abs() > 1.0), "{g:?}");
        assert!(worst_torque < 1e-6, "{worst_torque}");
        assert!(run.tracking.max < 1e-6, "{}", run.tracking.max);
        assert!(run.energy_j.abs() < 1e-9, "{}", run.energy_j);
    }
}

fn example(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
        .display()
        .to_string()
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap()
}

#[test]
fn the_cli_reports_degrees_and_newton_metres() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let waypoints = example("rotary-pick.toml");
    let run = common::run_cli(
        dir.path(),
        &[
            "simulate",
            "--robot",
            "irb360-class",
            "--waypoints",
            &waypoints,
            "--out",
            &out.display().to_string(),
            "--effort-max",
            "500",
        ],
        "",
    );
    run.assert_exit(0, &[]);
    assert!(run.stdout.contains("N·m/deg"), "{}", run.stdout);
    let report: serde_json::Value = serde_json::from_str(&read(&out.join("report.json"))).unwrap();
    assert_eq!(report["units"]["joint"], "deg");
    assert_eq!(report["units"]["effort"], "N·m");
    assert_eq!(report["effort_unit"], "N·m");
    assert!(report["gains"]["kp_nm_per_deg"].as_f64().unwrap() > 0.0);
    assert!(report["gains"]["kd_nm_s_per_deg"].as_f64().unwrap() > 0.0);
    assert!(report["gains"].get("kp_n_per_mm").is_none());
    assert_eq!(report["effort_limit_nm"], 500.0);
    assert!(report.get("effort_limit_n").is_none());
    assert!(report["integration"].get("encoder_deg").is_some());
    assert!(report["friction"].get("viscous_nm_s_per_deg").is_some());
    assert!(report["tracking_error_mm"]["max"].as_f64().unwrap() < 5e-3);
    let (header, rows) = common::parse_csv(&read(&out.join("samples.csv")));
    for column in ["q1_cmd_deg", "q3_deg", "e2_deg", "T1", "T3", "sat1"] {
        assert!(header.iter().any(|h| h == column), "{column}: {header:?}");
    }
    assert!(!header.iter().any(|h| h == "F1" || h == "q1_mm"));
    assert!(rows.len() > 100);
    for figure in ["tracking.png", "efforts.png"] {
        assert!(out.join(figure).exists());
    }
}

/// The command line's rotary batch on the CPU, and on the GPU with `--compare-cpu`: the same
/// runs, their largest differences within the lane tolerance's scale (tracking 1e-4 mm,
/// torques 1e-3 N·m: see tests/rotary_simulate_gpu.rs), the results in N·m.
#[test]
fn a_rotary_batch_runs_on_the_cpu_and_on_the_gpu() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("batch.toml");
    std::fs::write(
        &spec,
        format!(
            "robot = \"irb360-class\"\nwaypoints = {:?}\n[vary]\npayload_kg = [0, 0.5]\nmodel_mass_scale = [1, 1.1]\n",
            example("rotary-pick.toml")
        ),
    )
    .unwrap();
    let out = dir.path().join("cpu");
    let spec_arg = spec.display().to_string();
    let run = common::run_cli(
        dir.path(),
        &[
            "simulate",
            "--batch",
            &spec_arg,
            "--backend",
            "cpu",
            "--out",
            &out.display().to_string(),
        ],
        "",
    );
    run.assert_exit(0, &[]);
    let (header, rows) = common::parse_csv(&read(&out.join("results.csv")));
    assert_eq!(rows.len(), 4);
    assert!(header.iter().any(|h| h == "effort_max_nm"));
    let tracking = header.iter().position(|h| h == "tracking_max_mm").unwrap();
    // Run 1: the exact model, no payload: the single run's tracking.
    let exact: f64 = rows[0][tracking].parse().unwrap();
    assert!(exact < 5e-3, "{exact}");
    let summary: serde_json::Value = serde_json::from_str(&read(&out.join("batch.json"))).unwrap();
    assert_eq!(summary["units"]["kp"], "N·m/deg");
    if !common::has_gpu() {
        eprintln!("no GPU adapter: the GPU batch is not checked");
        return;
    }
    let gpu_out = dir.path().join("gpu");
    let run = common::run_cli(
        dir.path(),
        &[
            "simulate",
            "--batch",
            &spec_arg,
            "--backend",
            "gpu",
            "--compare-cpu",
            "--json",
            "--out",
            &gpu_out.display().to_string(),
        ],
        "",
    );
    run.assert_exit(0, &[]);
    let summary: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    assert_eq!(summary["runs"], 4);
    assert_eq!(summary["rate"]["backend"], "gpu");
    assert_eq!(summary["cpu_rate"]["backend"], "cpu");
    assert_eq!(summary["units"]["effort"], "N·m");
    let d = &summary["cpu_differences"];
    println!("GPU vs CPU over the rotary CLI batch: {d}");
    assert_eq!(d["stops_differ"], 0);
    assert!(d["tracking_max_mm"].as_f64().unwrap() < 1e-4, "{d}");
    assert!(d["effort_max_n"].as_f64().unwrap() < 1e-3, "{d}");
    let (gpu_header, gpu_rows) = common::parse_csv(&read(&gpu_out.join("results.csv")));
    assert_eq!(gpu_header, header);
    for (gpu_row, cpu_row) in gpu_rows.iter().zip(&rows) {
        let (g, c): (f64, f64) = (
            gpu_row[tracking].parse().unwrap(),
            cpu_row[tracking].parse().unwrap(),
        );
        assert!((g - c).abs() < 1e-4, "tracking {g} vs {c}");
    }
}
