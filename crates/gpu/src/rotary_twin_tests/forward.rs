//! The twin's FK against `rotary_fk` on joint triples (the pose where both succeed and t2 ≥
//! 0.1, the status everywhere outside a band), and its legs' box test (`box_fails_leg`, what
//! the summary kernel skips tiles with) never claiming a box that holds a point with a root.
//! Each also runs against a planted wrong reference and is seen to fail.

use deltaspace_map::jointmap::{
    FK_BALL_JOINT, FK_DEGENERATE, FK_NO_INTERSECTION, FK_OK, FK_OTHER_BRANCH,
};
use deltaspace_model::{rotary_fk_deg, rotary_leg_slacks, RotaryFkError, RotaryModel};
use glam::{DVec3, Vec3};

use super::inputs::{joint_triples, models, point_in_box, point_near, SplitMix};
use super::probe;
use super::probe::RotaryProbeForward;

/// |Δp| bound where both succeed and t2 ≥ 0.1, per metre of the robot's reach (R − r + L_a +
/// L_b), and at least this for a robot under a metre. The sphere centres carry f32's ε·reach
/// (and the built-in sin and cos theirs), and the intersection amplifies a centre's error by
/// up to 1/t2 (the height over their plane is about t2·L_b): measured 4 to 6e-4 mm per metre
/// on the largest robots, 6e-4 mm on a 0.47 m one near t2 = 0.1.
const DP_TOL_MM: f64 = 1e-3;
const NEAR_TYPE2: f64 = 0.1;
/// A triple is in the band when moving one joint by this much changes the f64 status (°).
const FK_BAND_DEG: f64 = 1e-3;

/// The reference's status code and pose; `None` outside the joint range (a triple rounded to
/// f32 past a limit: the twin assumes the range, as the linear one assumes the stroke).
fn reference(model: &RotaryModel, q_deg: [f64; 3]) -> Option<(u32, DVec3)> {
    Some(match rotary_fk_deg(model, q_deg) {
        Ok(p) => (FK_OK, p),
        Err(err) => (
            match err {
                RotaryFkError::NoIntersection { .. } => FK_NO_INTERSECTION,
                RotaryFkError::Degenerate { .. } => FK_DEGENERATE,
                RotaryFkError::OtherBranch { .. } => FK_OTHER_BRANCH,
                RotaryFkError::BallJointCone { .. } => FK_BALL_JOINT,
                RotaryFkError::OutsideJointRange { .. } | RotaryFkError::NotFinite { .. } => {
                    return None
                }
            },
            DVec3::ZERO,
        ),
    })
}

fn t2(model: &RotaryModel, p: DVec3, q_deg: [f64; 3]) -> f64 {
    let unit: [DVec3; 3] = std::array::from_fn(|leg| {
        model
            .rod_vector(leg, p, q_deg[leg].to_radians())
            .normalize()
    });
    unit[0].dot(unit[1].cross(unit[2])).abs()
}

#[derive(Debug, Default)]
struct FkReport {
    triples: usize,
    ok: usize,
    status_mismatches: usize,
    mismatches_outside_band: usize,
    compared: usize,
    max_dp_mm: f64,
    /// max |Δp| / max(1, reach in metres): what [`DP_TOL_MM`] bounds.
    max_dp_per_metre_mm: f64,
    max_dt2: f64,
}

impl FkReport {
    fn passes(&self) -> bool {
        self.mismatches_outside_band == 0
            && self.max_dp_per_metre_mm <= DP_TOL_MM
            && self.max_dt2 <= 1e-4
    }
}

/// The robot's reach in metres, at least 1 (the unit of [`DP_TOL_MM`]'s scaling).
fn reach_metres(model: &RotaryModel) -> f64 {
    let geometry = &model.geometry;
    let reach = model.pivot_offset.abs() + geometry.upper_arm_length + geometry.rod_length;
    (reach / 1000.0).max(1.0)
}

fn compare_fk(
    model: &RotaryModel,
    joints: &[Vec3],
    gpu: &[RotaryProbeForward],
    report: &mut FkReport,
) {
    for (q, got) in joints.iter().zip(gpu) {
        let q_deg = q.as_dvec3().to_array();
        let Some((status, p)) = reference(model, q_deg) else {
            continue;
        };
        report.triples += 1;
        if got.status != status {
            report.status_mismatches += 1;
            let in_band = (0..6).any(|step| {
                let mut moved = q_deg;
                moved[step / 2] += if step % 2 == 0 {
                    FK_BAND_DEG
                } else {
                    -FK_BAND_DEG
                };
                reference(model, moved).is_some_and(|(other, _)| other != status)
            });
            report.mismatches_outside_band += !in_band as usize;
            continue;
        }
        if status != FK_OK {
            continue;
        }
        report.ok += 1;
        let t2_want = t2(model, p, q_deg);
        if t2_want < NEAR_TYPE2 {
            continue;
        }
        report.compared += 1;
        let dp = (Vec3::from_array(got.p).as_dvec3() - p).length();
        let dp = if dp.is_nan() { f64::INFINITY } else { dp };
        report.max_dp_mm = report.max_dp_mm.max(dp);
        report.max_dp_per_metre_mm = report.max_dp_per_metre_mm.max(dp / reach_metres(model));
        report.max_dt2 = report.max_dt2.max((got.t2 as f64 - t2_want).abs());
    }
}

#[test]
fn the_twin_fk_matches_the_f64_reference() {
    let Some(probe) = probe() else { return };
    let mut rng = SplitMix::new(60);
    let (mut total, mut planted) = (FkReport::default(), FkReport::default());
    for model in models(61, 20) {
        let joints = joint_triples(&model, &mut rng, 24_000);
        let gpu = probe.forward(&model, &joints).unwrap();
        let mut one = FkReport::default();
        compare_fk(&model, &joints, &gpu, &mut one);
        let geometry = &model.geometry;
        eprintln!(
            "robot of reach {:.0} mm (L_a {:.0}, L_b {:.0} mm): max |Δp| {:.2e} mm over {} poses",
            model.pivot_offset + geometry.upper_arm_length + geometry.rod_length,
            geometry.upper_arm_length,
            geometry.rod_length,
            one.max_dp_mm,
            one.compared
        );
        compare_fk(&model, &joints, &gpu, &mut total);
        let mut longer = model.geometry.clone();
        longer.rod_length += 0.01;
        compare_fk(
            &RotaryModel::new(&longer).unwrap(),
            &joints,
            &gpu,
            &mut planted,
        );
    }
    eprintln!("rotary FK twin against f64: {total:#?}");
    eprintln!("against a reference with rod_length + 0.01 mm: {planted:#?}");
    assert!(
        total.triples >= 500_000 && total.compared >= 200_000,
        "{total:#?}"
    );
    assert!(total.passes(), "{total:#?}");
    // The pose comparison itself fails, not only the statuses.
    assert!(
        planted.max_dp_per_metre_mm > DP_TOL_MM,
        "a 0.01 mm longer rod passes: {planted:#?}"
    );
}

/// Random boxes of up to a summary tile's size near the reach, and for each leg that
/// `box_fails_leg` claims: points of the box (corners, centre, random) at which `model`'s
/// reference finds a root on that leg. Returns (boxes, claims, points contradicting a claim).
fn box_claims(
    probe: &probe::RotaryProbe,
    reference: impl Fn(&RotaryModel) -> RotaryModel,
) -> (usize, usize, usize) {
    let mut rng = SplitMix::new(70);
    let (mut boxes_seen, mut claims, mut contradictions) = (0, 0, 0);
    for model in models(71, 20) {
        let boxes: Vec<(Vec3, Vec3)> = (0..4000)
            .map(|index| {
                let centre = if index % 2 == 0 {
                    point_near(&model, &mut rng)
                } else {
                    point_in_box(&model, &mut rng)
                };
                let half = DVec3::new(
                    rng.range(0.0, 40.0),
                    rng.range(0.0, 20.0),
                    rng.range(0.0, 2.0),
                );
                ((centre - half).as_vec3(), (centre + half).as_vec3())
            })
            .collect();
        let bits = probe.box_tests(&model, &boxes).unwrap();
        let checked = reference(&model);
        for ((lo, hi), bits) in boxes.iter().zip(bits) {
            boxes_seen += 1;
            let (lo, hi) = (lo.as_dvec3(), hi.as_dvec3());
            for leg in (0..3).filter(|leg| bits & 1 << leg != 0) {
                claims += 1;
                let has_root = (0..32).any(|k| {
                    let t = if k < 8 {
                        DVec3::new((k & 1) as f64, (k >> 1 & 1) as f64, (k >> 2 & 1) as f64)
                    } else if k == 8 {
                        DVec3::splat(0.5)
                    } else {
                        DVec3::new(
                            rng.range(0.0, 1.0),
                            rng.range(0.0, 1.0),
                            rng.range(0.0, 1.0),
                        )
                    };
                    let p = lo + t * (hi - lo);
                    rotary_leg_slacks(&checked, leg, p).discriminant_mm >= 0.0
                });
                contradictions += has_root as usize;
            }
        }
    }
    (boxes_seen, claims, contradictions)
}

#[test]
fn box_fails_leg_claims_only_boxes_without_a_root() {
    let Some(probe) = probe() else { return };
    let (boxes, claims, contradictions) = box_claims(probe, RotaryModel::clone);
    eprintln!("box_fails_leg: {claims} claims over {boxes} boxes, {contradictions} contradicted");
    assert_eq!(contradictions, 0);
    assert!(
        claims > boxes / 2,
        "the test is nearly vacuous: {claims} claims"
    );
    // Caught: the same claims against rods 0.5 % longer and shorter.
    for scale in [1.005, 0.995] {
        let (_, _, wrong) = box_claims(probe, |model| {
            let mut geometry = model.geometry.clone();
            geometry.rod_length *= scale;
            RotaryModel::new(&geometry).unwrap()
        });
        eprintln!("against rod_length × {scale}: {wrong} contradicted");
        assert!(wrong > 0, "rod_length × {scale} passes");
    }
}
