//! The FK route: GPU forward kinematics against the f64 reference over ≥ 1M joint triples,
//! and the joint map crossed with the IK map (coverage → 1, nothing outside the IK map).

mod common;

use std::process::Command;

use deltaspace_gpu::{GpuContext, GpuEvaluator, GpuForward};
use deltaspace_map::jointmap::{
    compare_forward, joint_grid, run_routes, FkComparison, ForwardEvaluator,
};
use deltaspace_model::{snapped_default_box, GridSpec, LinearGeometry, Model};

/// |Δp| bound where t2 ≥ 0.1: the f32 trilateration loses ε·L² ≈ 0.01 mm² in height² and
/// height = L·t2-ish, so |Δh| ≲ 0.01/(2·0.1·L) ≈ 1e-4 mm at L = 400, plus ~1e-4 mm from the
/// positions themselves; 2e-3 mm leaves a factor of ten.
const DP_TOL_MM: f64 = 2e-3;

fn compare(ctx: &GpuContext, gpu_model: &Model, reference: &Model, n: u32) -> FkComparison {
    let mut forward = GpuForward::new(ctx.clone()).unwrap();
    let joints = joint_grid(reference, n).unwrap();
    let voxels = GridSpec::from_box(snapped_default_box(reference, 8.0), 8.0).unwrap();
    let mut points = Vec::new();
    forward
        .run(gpu_model, &joints, &voxels, (0.1, 0.0), Some(&mut points))
        .unwrap();
    assert_eq!(points.len() as u64, joints.triples());
    compare_forward(reference, &joints, &points, 0.1)
}

fn assert_agrees(c: &FkComparison, what: &str) {
    eprintln!("{what}: {c:?}");
    assert_eq!(
        c.class_mismatches, c.mismatches_at_boundary,
        "{what}: class mismatches away from a boundary"
    );
    assert!(
        c.max_dp_mm <= DP_TOL_MM,
        "{what}: |Δp| = {} mm",
        c.max_dp_mm
    );
}

#[test]
fn gpu_fk_matches_the_reference_on_a_million_triples() {
    let Some(ctx) = common::gpu_ctx() else { return };
    let model = Model::new(&LinearGeometry::igus_delta_360()).unwrap();
    let c = compare(&ctx, &model, &model, 102);
    assert!(c.triples >= 1_000_000);
    assert!(c.compared > 900_000, "{c:?}");
    assert_agrees(&c, "igus");
    let kossel = Model::new(&LinearGeometry::kossel_mini()).unwrap();
    let c = compare(&ctx, &kossel, &kossel, 64);
    assert!(c.compared > 50_000, "{c:?}");
    assert_agrees(&c, "kossel-mini");
}

#[test]
fn negative_control_fails() {
    let Some(ctx) = common::gpu_ctx() else { return };
    let reference = Model::new(&LinearGeometry::igus_delta_360()).unwrap();
    let perturbed = Model::new(&LinearGeometry {
        rod_length: 400.05,
        ..LinearGeometry::igus_delta_360()
    })
    .unwrap();
    let c = compare(&ctx, &perturbed, &reference, 48);
    assert!(
        c.max_dp_mm > DP_TOL_MM,
        "a 0.05 mm rod change went unnoticed: {c:?}"
    );
}

fn routes(
    ctx: &GpuContext,
    model: &Model,
    n: u32,
    step: f64,
) -> deltaspace_map::jointmap::JointMapSummary {
    let grid = GridSpec::from_box(snapped_default_box(model, step), step).unwrap();
    let mut ik = GpuEvaluator::new(ctx.clone()).unwrap();
    let mut forward = GpuForward::new(ctx.clone()).unwrap();
    run_routes(
        &mut ik,
        &mut forward,
        model,
        joint_grid(model, n).unwrap(),
        grid,
        0.1,
        u64::MAX,
    )
    .unwrap()
    .summary
}

#[test]
fn coverage_grows_to_one_and_nothing_lies_outside_the_ik_map() {
    let Some(ctx) = common::gpu_ctx() else { return };
    let model = Model::new(&LinearGeometry::igus_delta_360()).unwrap();
    let mut last = 0.0;
    for n in [32, 64, 128, 192] {
        let s = routes(&ctx, &model, n, 2.0);
        eprintln!(
            "N = {n}: coverage {} fk_outside_ik {}",
            s.coverage, s.fk_outside_ik
        );
        assert!(
            s.coverage >= last,
            "coverage fell from {last} to {} at N = {n}",
            s.coverage
        );
        assert_eq!(s.fk_outside_ik, 0, "N = {n}: {s:?}");
        // Coverage counts the hit voxels that are IK-reachable, never more than those.
        assert!(s.ik_reachable_voxels_hit <= s.ik_reachable_voxels.min(s.voxels_hit));
        let ratio = s.ik_reachable_voxels_hit as f64 / s.ik_reachable_voxels as f64;
        assert_eq!(s.coverage, ratio, "{s:?}");
        last = s.coverage;
    }
    assert!(last > 0.99, "coverage at N = 192 (2 mm voxels): {last}");
}

#[test]
fn random_geometries_have_nothing_outside_the_ik_map() {
    let Some(ctx) = common::gpu_ctx() else { return };
    let mut checked = 0;
    for (geometry, model) in common::random_robots(23, 14) {
        let bounds = snapped_default_box(&model, 1.0);
        let extent = (0..3)
            .map(|a| bounds[2 * a + 1] - bounds[2 * a])
            .fold(0.0, f64::max);
        let s = routes(&ctx, &model, 64, (extent / 80.0).max(1.0));
        eprintln!("{}: {s:?}", geometry.name);
        assert_eq!(s.fk_outside_ik, 0, "{geometry:?}: {s:?}");
        checked += 1;
    }
    assert!(checked >= 10, "{checked}");
}

fn refused(args: &[&str], needle: &str) {
    let output = Command::new(env!("CARGO_BIN_EXE_deltaspace"))
        .args(args)
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .output()
        .unwrap();
    assert!(!output.status.success(), "{args:?} accepted");
    let message = String::from_utf8_lossy(&output.stderr);
    assert!(
        message.contains(needle),
        "{args:?}: '{needle}' not in {message}"
    );
}

#[test]
fn bad_joint_grids_are_refused() {
    refused(&["jointmap", "--steps", "1"], "--steps 1");
    refused(
        &["jointmap", "--steps", "5000"],
        "--steps 5000: accepted 2 ≤ N ≤ 2048",
    );
    refused(
        &["jointmap", "--joint-step", "1e-9"],
        "accepted a step ≥ 7.1715e-2 mm",
    );
    refused(
        &["jointmap", "--joint-step", "500"],
        "fewer than 2 joint values",
    );
    refused(&["jointmap", "--joint-step", "0"], "--joint-step 0");
}

/// `map --roundtrip`: |FK(IK(p)) − p| per reachable sample, f32 on the GPU, f64 on the CPU.
#[test]
fn round_trip_maps_bound_the_f32_error() {
    use deltaspace_map::{compute_map, CpuEvaluator, MapOptions, NoProgress, Thresholds};
    let model = Model::new(&LinearGeometry::igus_delta_360()).unwrap();
    let grid = GridSpec::from_box(snapped_default_box(&model, 4.0), 4.0).unwrap();
    let options = MapOptions {
        roundtrip: true,
        ..MapOptions::unlimited(Thresholds::default(), true)
    };
    let cpu = compute_map(&mut CpuEvaluator, &model, &grid, &options, &NoProgress).unwrap();
    let cpu_trip = cpu
        .summary(&model, options.thresholds, None)
        .roundtrip
        .unwrap();
    assert!(cpu_trip.all.samples > 100_000);
    assert!(cpu_trip.all.max_mm < 1e-9, "f64 round trip {cpu_trip:?}");
    let Some(mut gpu) = common::gpu() else { return };
    let map = compute_map(&mut gpu, &model, &grid, &options, &NoProgress).unwrap();
    let trip = map
        .summary(&model, options.thresholds, None)
        .roundtrip
        .unwrap();
    eprintln!("f32 round trip: {trip:?}");
    assert_eq!(trip.all.samples, cpu_trip.all.samples);
    assert_eq!(trip.fk_failed, 0);
    // f32: positions carry ~3e-5 mm, IK ~1e-4 mm, FK another ~1e-4 mm.
    assert!(trip.all.max_mm < 1e-3 && trip.all.max_mm > 1e-6, "{trip:?}");
    assert!(trip.all.p999_mm <= trip.all.max_mm);
    // Without --roundtrip there is no array and no summary field.
    let plain = MapOptions {
        roundtrip: false,
        ..options
    };
    let plain = compute_map(&mut gpu, &model, &grid, &plain, &NoProgress).unwrap();
    assert!(plain.arrays.as_ref().unwrap().roundtrip_mm.is_empty());
    assert!(plain
        .summary(&model, options.thresholds, None)
        .roundtrip
        .is_none());
}
