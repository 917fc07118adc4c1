//! The WGSL twin of the dynamics at rest (shaders/dynamics_linear.wgsl) against the f64
//! reference (`deltaspace_model::rest_affine`) on the igus preset and on random geometries
//! with random mass sets, accelerations and effort limits. Held where the pose is at least
//! 0.1 from either singularity (t1, t2 ≥ 0.1), where f32 keeps its digits.

mod common;

use deltaspace_gpu::{DynamicsParams, DynamicsRecord, GpuDynamics};
use deltaspace_model::{default_box, evaluate, rest_affine, Geometry, Masses, Model, RodModel};
use glam::DVec3;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// |GPU − f64| over the scale of the sample: its worst effort for the efforts, its largest
/// worst leg force for the legs, E_max/minᵢ‖Kᵢ‖ for accel_max.
const TOLERANCE: f64 = 5e-5;

/// A robot's case: masses, the acceleration bound and the effort limit.
struct Case {
    model: Model,
    masses: Masses,
    accel: f64,
    effort_max: Option<f64>,
}

fn cases() -> Vec<Case> {
    let mut rng = common::rng(15);
    let igus = Geometry::igus_delta_360();
    let mut cases = vec![Case {
        model: Model::new(&igus).unwrap(),
        masses: igus.masses.unwrap(),
        accel: 19620.0,
        effort_max: Some(40.0),
    }];
    for (_, model) in common::random_robots(15, 24) {
        cases.push(Case {
            model,
            masses: common::random_masses(&mut rng),
            accel: rng.random_range(0.0..40000.0),
            effort_max: rng.random_bool(0.7).then(|| rng.random_range(5.0..200.0)),
        });
    }
    cases
}

/// Points in the robot's default box (x0, x1, y0, y1, z0, z1), the box its maps cover.
fn points(model: &Model, rng: &mut ChaCha8Rng, count: usize) -> Vec<[f32; 3]> {
    let [x0, x1, y0, y1, z0, z1] = default_box(model);
    (0..count)
        .map(|_| {
            [
                rng.random_range(x0..x1) as f32,
                rng.random_range(y0..y1) as f32,
                rng.random_range(z0..z1) as f32,
            ]
        })
        .collect()
}

/// The largest scaled difference between the GPU's records and the f64 reference under
/// `rods`, and how many samples were compared.
fn max_error(
    case: &Case,
    points: &[[f32; 3]],
    gpu: &[DynamicsRecord],
    rods: RodModel,
) -> (f64, usize) {
    let mut worst = 0.0f64;
    let mut compared = 0;
    for (point, record) in points.iter().zip(gpu) {
        let p = DVec3::from(point.map(f64::from));
        let sample = evaluate(&case.model, p);
        if !sample.reachable || record.effort_hold.is_nan() || sample.t1 < 0.1 || sample.t2 < 0.1 {
            continue;
        }
        let affine = rest_affine(&case.model, &case.masses, p, rods).unwrap();
        let want = affine.sample(case.accel, case.effort_max);
        let effort_scale = want.effort_worst.max(1e-9);
        let leg_scale = want
            .leg_tension_worst
            .max(want.leg_compression_worst)
            .max(1e-9);
        let mut errors = vec![
            (record.effort_hold as f64 - want.effort_hold).abs() / effort_scale,
            (record.effort_worst as f64 - want.effort_worst).abs() / effort_scale,
            (record.leg_tension_worst as f64 - want.leg_tension_worst).abs() / leg_scale,
            (record.leg_compression_worst as f64 - want.leg_compression_worst).abs() / leg_scale,
        ];
        match case.effort_max {
            None => assert!(
                record.accel_max.is_nan(),
                "accel_max without a limit is NaN"
            ),
            // (E_max − |Gᵢ|)/‖Kᵢ‖ cancels where the limit barely holds the weight: its
            // error scales with E_max/‖Kᵢ‖, the acceleration the whole limit would give.
            Some(limit) => {
                let k_min = affine
                    .effort_k
                    .iter()
                    .map(|k| k.length())
                    .fold(f64::INFINITY, f64::min);
                errors.push((record.accel_max as f64 - want.accel_max).abs() / (limit / k_min))
            }
        }
        worst = errors.into_iter().fold(worst, f64::max);
        compared += 1;
    }
    (worst, compared)
}

#[test]
fn the_wgsl_twin_agrees_with_the_f64_reference() {
    let Some(ctx) = common::gpu_ctx() else { return };
    let mut gpu = GpuDynamics::new(ctx).unwrap();
    let mut rng = common::rng(150);
    let cases = cases();
    let mut robots = 0;
    for (index, case) in cases.iter().enumerate() {
        let points = points(&case.model, &mut rng, 8000);
        let params =
            DynamicsParams::new(&case.masses, RodModel::Exact, case.accel, case.effort_max);
        let records = gpu.at_points(&case.model, &params, &points).unwrap();
        let (error, compared) = max_error(case, &points, &records, RodModel::Exact);
        println!("case {index}: {compared} samples, max scaled error {error:.2e}");
        assert!(
            index > 0 || compared >= 100,
            "igus: only {compared} samples compared"
        );
        // Robots with small or near-singular workspaces contribute what they have.
        robots += (compared >= 100) as usize;
        assert!(
            error <= TOLERANCE,
            "case {index}: GPU vs f64 {error:.3e} > {TOLERANCE:e}"
        );
        // NaN exactly where the point is unreachable, but for f32's own verdict on points
        // at the boundary.
        let disagree = points
            .iter()
            .zip(&records)
            .filter(|(point, record)| {
                let p = DVec3::from(point.map(f64::from));
                evaluate(&case.model, p).reachable == record.effort_hold.is_nan()
            })
            .count();
        assert!(
            disagree * 200 <= points.len(),
            "case {index}: {disagree} NaN mismatches"
        );
    }
    assert!(
        robots >= 11,
        "the igus preset and at least 10 random robots: {robots}"
    );
}

/// The comparison fails where it should: against the lumped model, and with the GPU given a
/// payload 1 % heavier than the reference's.
#[test]
fn the_twin_comparison_can_fail() {
    let Some(ctx) = common::gpu_ctx() else { return };
    let mut gpu = GpuDynamics::new(ctx).unwrap();
    let mut rng = common::rng(151);
    let case = &cases()[0];
    let points = points(&case.model, &mut rng, 2000);
    let params = DynamicsParams::new(&case.masses, RodModel::Exact, case.accel, case.effort_max);
    let records = gpu.at_points(&case.model, &params, &points).unwrap();
    let (lumped, _) = max_error(case, &points, &records, RodModel::Lumped);
    assert!(lumped > TOLERANCE, "the lumped model differs: {lumped:.3e}");
    let mut heavier = case.masses;
    heavier.payload_kg += 0.01 * (heavier.platform_kg + heavier.payload_kg);
    let params = DynamicsParams::new(&heavier, RodModel::Exact, case.accel, case.effort_max);
    let records = gpu.at_points(&case.model, &params, &points).unwrap();
    let (planted, _) = max_error(case, &points, &records, RodModel::Exact);
    assert!(
        planted > TOLERANCE,
        "a 1 % heavier platform is caught: {planted:.3e}"
    );
}
