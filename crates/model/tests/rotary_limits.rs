//! The rotary delta's limits, one at a time: each failure sets its own reason bit (and IK
//! refuses the point), the mirror assembly is found and refused, and the joint-range test is
//! continuous across ±180° (a range that ends at 180° is left past its end, not re-entered
//! from −180°).

use deltaspace_model::{
    reason_bit, rotary_evaluate, rotary_ik, rotary_leg_root, rotary_leg_slacks,
    rotary_sphere_intersection, Point, RotaryIkFailure, RotaryModel, REASON_ABOVE_STROKE,
    REASON_ASSEMBLY_MODE_BIT, REASON_BALL_JOINT, REASON_BELOW_STROKE, REASON_NO_SOLUTION,
};
use glam::DVec3;

mod rotary_common;
use rotary_common::{example, SplitMix};

#[test]
fn each_failure_sets_its_own_reason_bit() {
    let model = RotaryModel::new(&example()).expect("valid");
    let centre = model.joint_centre_rad;
    let posed = |q: [f64; 3]| rotary_sphere_intersection(&model, q).expect("assembles");
    let every_leg = |kind| {
        (0..3)
            .map(|leg| reason_bit(leg, kind))
            .fold(0, |a, b| a | b)
    };
    // (what, point, its reasons, what a layout with below and above swapped or the legs
    // counted from 1 would give instead).
    let cases = [
        (
            "no root",
            Point::new(0.0, 0.0, 2000.0),
            every_leg(REASON_NO_SOLUTION),
            reason_bit(0, REASON_NO_SOLUTION),
        ),
        (
            "past joint_max on leg 2",
            posed([centre, model.joint_max_rad + 0.05, centre]),
            reason_bit(1, REASON_ABOVE_STROKE),
            reason_bit(1, REASON_BELOW_STROKE),
        ),
        (
            "past joint_min on leg 3",
            posed([centre, centre, model.joint_min_rad - 0.05]),
            reason_bit(2, REASON_BELOW_STROKE),
            reason_bit(2, REASON_ABOVE_STROKE),
        ),
    ];
    for (what, p, expected, wrong) in cases {
        let sample = rotary_evaluate(&model, p);
        assert_eq!(sample.reasons, expected, "{what}: {:#06x}", sample.reasons);
        assert_ne!(sample.reasons, wrong, "{what}");
        assert!(
            rotary_ik(&model, p).is_err() && sample.reach_margin < 0.0,
            "{what}"
        );
    }
    let mut geometry = example();
    geometry.ball_joint_cone_deg = Some(30.0);
    let coned = RotaryModel::new(&geometry).expect("valid");
    let cone = rotary_evaluate(&coned, coned.home + Point::new(0.0, 150.0, 0.0));
    let cone_bits = every_leg(REASON_BALL_JOINT);
    assert!(
        cone.reasons != 0 && cone.reasons & !cone_bits == 0,
        "cone: {:#06x}",
        cone.reasons
    );
    // The mirror assembly: a pose whose platform is reflected through the plane of its sphere
    // centres, where every leg keeps its elbow-out root inside the range.
    let mut rng = SplitMix::new(28);
    let mut mirrored = 0;
    for _ in 0..20_000 {
        let q = rotary_common::random_q(&model, &mut rng);
        let Ok(p) = rotary_sphere_intersection(&model, q) else {
            continue;
        };
        let c: [DVec3; 3] = std::array::from_fn(|leg| model.sphere_centre(leg, q[leg]));
        let n = (c[1] - c[0]).cross(c[2] - c[0]).normalize();
        let mirror = p - 2.0 * (p - c[0]).dot(n) * n;
        let sample = rotary_evaluate(&model, mirror);
        if sample.reasons == REASON_ASSEMBLY_MODE_BIT {
            let err = rotary_ik(&model, mirror).expect_err("mirror assembly");
            assert!(
                matches!(err.failure, RotaryIkFailure::AssemblyMode { .. }),
                "{err}"
            );
            assert!(sample.reach_margin < 0.0);
            mirrored += 1;
        }
    }
    println!("mirror-assembly points found: {mirrored}");
    assert!(mirrored > 0, "no mirror-assembly point found");
}

/// A robot whose arms turn from 0° to 180° (horizontal outward to horizontal inward).
fn half_turn() -> RotaryModel {
    let mut geometry = example();
    (geometry.joint_min_deg, geometry.joint_max_deg) = (0.0, 180.0);
    RotaryModel::new(&geometry).expect("valid")
}

/// A point whose leg-1 elbow-out root is `q_deg` (its rod leaning off the arm's normal n̂,
/// ρ·n̂ > 0), with that leg's reason bits and joint slack (mm) there.
fn leg_one_at(model: &RotaryModel, q_deg: f64) -> (u16, f64, f64) {
    let q = q_deg.to_radians();
    let (along, normal) = model.arm_frame(0, q);
    let rod = (0.8 * normal - 0.6 * along) * model.geometry.rod_length;
    let p = model.sphere_centre(0, q) + rod;
    let root = rotary_leg_root(model, 0, p);
    assert!(
        (root.q - wrap(q)).abs() < 1e-9,
        "{q_deg}°: root {}",
        root.q.to_degrees()
    );
    let bits = rotary_evaluate(model, p).reasons & 0xf;
    (bits, rotary_leg_slacks(model, 0, p).joint_mm, root.q)
}

fn wrap(q: f64) -> f64 {
    let q = q.rem_euclid(std::f64::consts::TAU);
    if q > std::f64::consts::PI {
        q - std::f64::consts::TAU
    } else {
        q
    }
}

#[test]
fn the_joint_range_is_continuous_across_180_degrees() {
    let model = half_turn();
    let arm = model.geometry.upper_arm_length;
    let step = arm * 0.1f64.to_radians();
    let (inside, inside_slack, _) = leg_one_at(&model, 179.9);
    let (past, past_slack, past_q) = leg_one_at(&model, 180.1);
    let (below, below_slack, _) = leg_one_at(&model, -0.1);
    let (above_min, above_min_slack, _) = leg_one_at(&model, 0.1);
    println!(
        "joint slack at 179.9°: {inside_slack:.6} mm, at 180.1° (−179.9°): {past_slack:.6} mm"
    );
    assert_eq!((inside, above_min), (0, 0));
    assert_eq!(past, reason_bit(0, REASON_ABOVE_STROKE));
    assert_eq!(below, reason_bit(0, REASON_BELOW_STROKE));
    // L_a·0.1° on each side of either end.
    for (slack, expected) in [
        (inside_slack, step),
        (past_slack, -step),
        (below_slack, -step),
        (above_min_slack, step),
    ] {
        assert!((slack - expected).abs() < 1e-9, "{slack} vs {expected}");
    }
    // Caught: min(q − min, max − q) on q in (−180°, 180°] jumps by L_a·π at 180°.
    let naive = |q: f64| arm * (q - model.joint_min_rad).min(model.joint_max_rad - q);
    let jump = (naive(past_q) - naive(179.9f64.to_radians())).abs();
    assert!(jump > 100.0 * (past_slack - inside_slack).abs(), "{jump}");
}
