//! The rotary delta's evaluation contract (DESIGN §3 and §7): the sample's class, reason bits
//! and reach margin agree with IK; the metrics have their stated units (σ in deg/mm); the
//! two ball-joint angles are measured from their own references; the reach margin is
//! continuous with about unit slope across the boundary. Each check also runs a wrong
//! version (a shifted bit layout, rad/mm, the elbow measured in the base frame, the raw
//! discriminant) and asserts that it is caught.

use deltaspace_model::{
    reason_bit, rotary_evaluate, rotary_fk, rotary_ik, rotary_jacobian, rotary_leg_root, Point,
    RotaryIkFailure, RotaryModel, REASON_ABOVE_STROKE, REASON_ASSEMBLY_MODE_BIT, REASON_BALL_JOINT,
    REASON_BELOW_STROKE, REASON_NO_SOLUTION,
};
use glam::DVec3;

mod rotary_common;
use rotary_common::{random_geometry, random_point, random_point_near, random_reachable, SplitMix};

fn models(seed: u64) -> Vec<RotaryModel> {
    let mut rng = SplitMix::new(seed);
    (0..24)
        .map(|_| RotaryModel::new(&random_geometry(&mut rng, false)).expect("valid"))
        .collect()
}

/// The reason bit IK's error stands for, with the reason kinds counted from `first_kind`
/// (0 is the contract's layout).
fn expected_bit(failure: RotaryIkFailure, leg: usize, first_kind: u32) -> u16 {
    let kind = match failure {
        RotaryIkFailure::NoRealSolution { .. } => REASON_NO_SOLUTION,
        RotaryIkFailure::BelowJointMin { .. } => REASON_BELOW_STROKE,
        RotaryIkFailure::AboveJointMax { .. } => REASON_ABOVE_STROKE,
        RotaryIkFailure::BallJointCone { .. } => REASON_BALL_JOINT,
        RotaryIkFailure::AssemblyMode { .. } => return REASON_ASSEMBLY_MODE_BIT,
        RotaryIkFailure::PointOutOfRange { .. } => panic!("random points are in range"),
    };
    reason_bit(leg - 1, (kind + first_kind) % 4)
}

/// Over random points: how many disagree between the sample and IK (class, margin sign,
/// joint values, IK's failure among the reason bits laid out from `first_kind`), and the
/// count of each failure kind seen.
fn disagreements(models: &[RotaryModel], first_kind: u32) -> (usize, [usize; 6]) {
    let mut rng = SplitMix::new(21);
    let (mut wrong, mut kinds) = (0, [0usize; 6]);
    for model in models {
        for index in 0..2000 {
            let p = if index % 3 == 0 {
                random_point(model, &mut rng)
            } else {
                random_point_near(model, &mut rng)
            };
            let sample = rotary_evaluate(model, p);
            let ik = rotary_ik(model, p);
            wrong += (sample.reachable != ik.is_ok()) as usize;
            wrong += (sample.reachable != (sample.reach_margin >= 0.0)) as usize;
            match ik {
                Ok(q) => {
                    kinds[5] += 1;
                    let q_deg = q.map(f64::to_degrees);
                    wrong += (0..3).any(|leg| sample.q[leg] != q_deg[leg]) as usize;
                }
                Err(err) => {
                    let bit = expected_bit(err.failure, err.leg.max(1), first_kind);
                    wrong += (sample.reasons & bit == 0) as usize;
                    kinds[match err.failure {
                        RotaryIkFailure::NoRealSolution { .. } => 0,
                        RotaryIkFailure::BelowJointMin { .. } => 1,
                        RotaryIkFailure::AboveJointMax { .. } => 2,
                        RotaryIkFailure::BallJointCone { .. } => 3,
                        _ => 4,
                    }] += 1;
                }
            }
        }
    }
    (wrong, kinds)
}

#[test]
fn the_sample_agrees_with_ik_and_its_margin_sign_is_its_class() {
    let models = models(20);
    let (wrong, kinds) = disagreements(&models, 0);
    println!(
        "evaluate vs ik: no root {}, below {}, above {}, cone {}, assembly {}, reachable {}",
        kinds[0], kinds[1], kinds[2], kinds[3], kinds[4], kinds[5]
    );
    assert_eq!(wrong, 0);
    assert!(kinds.iter().all(|&count| count > 0), "{kinds:?}");
    // Caught: the reason kinds read one place off.
    let (shifted, _) = disagreements(&models, 1);
    assert!(shifted > 100, "a shifted bit layout passes ({shifted})");
}

/// Over reachable points: the largest violation of σmin ≤ |J v|·`to_unit` ≤ σmax for random
/// unit v, of max |J v|·`to_unit` ≥ 0.98 σmax, and of the other metrics' definitions.
fn metric_violation(models: &[RotaryModel], to_unit: f64) -> (f64, usize) {
    let mut rng = SplitMix::new(22);
    let (mut worst, mut count) = (0.0f64, 0);
    for model in models {
        for _ in 0..100 {
            let Some((p, q)) = random_reachable(model, &mut rng, 50) else {
                continue;
            };
            let sample = rotary_evaluate(model, p);
            let rows = rotary_jacobian(model, p, q);
            let mut largest = 0.0f64;
            for _ in 0..2000 {
                let v = DVec3::new(
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                );
                let v = v.normalize();
                let speed = DVec3::new(rows[0].dot(v), rows[1].dot(v), rows[2].dot(v)).length();
                let speed = speed * to_unit;
                largest = largest.max(speed);
                worst = worst.max(speed / sample.sigma_max - 1.0);
                worst = worst.max(1.0 - speed / sample.sigma_min);
            }
            worst = worst.max(0.98 - largest / sample.sigma_max);
            let unit: [DVec3; 3] =
                std::array::from_fn(|leg| model.rod_vector(leg, p, q[leg]).normalize());
            let t1 = (0..3)
                .map(|leg| unit[leg].dot(model.arm_frame(leg, q[leg]).1).abs())
                .fold(f64::INFINITY, f64::min);
            let t2 = unit[0].dot(unit[1].cross(unit[2])).abs();
            let (low, high) = (model.geometry.joint_min_deg, model.geometry.joint_max_deg);
            let stroke = sample
                .q
                .iter()
                .map(|&q| (q - low).min(high - q))
                .fold(f64::INFINITY, f64::min);
            for (found, expected) in [
                (sample.lci, sample.sigma_min / sample.sigma_max),
                (sample.t1, t1),
                (sample.t2, t2),
                (sample.stroke_margin, stroke),
            ] {
                worst = worst.max((found - expected).abs() - 1e-9);
            }
            count += 1;
        }
    }
    (worst, count)
}

#[test]
fn the_metrics_have_their_units() {
    let models = models(23);
    let (worst, count) = metric_violation(&models, 180.0 / std::f64::consts::PI);
    println!("metrics: {count} reachable points, largest violation {worst:.3e}");
    assert!(count >= 1000, "only {count} points");
    assert!(worst <= 1e-9, "{worst:e}");
    // Caught: J's speeds read in rad/mm against σ in deg/mm.
    let (rad, _) = metric_violation(&models, 1.0);
    assert!(rad > 0.5, "rad/mm passes for deg/mm ({rad:e})");
}

/// On the axis the rods of a leg stay in its vertical plane: with ψ(q) the rod's angle in
/// that plane, the platform joint turns by ψ − ψ_home and the elbow joint, which turns with
/// the arm, by (ψ − q) − (ψ_home − q_home). The largest difference between the sample's
/// `ball_joint_deg` and `expected(elbow°, platform°)`, and the largest elbow angle.
fn axis_ball_joint_error(models: &[RotaryModel], expected: impl Fn(f64, f64) -> f64) -> (f64, f64) {
    let mut rng = SplitMix::new(24);
    let (mut worst, mut widest_elbow) = (0.0f64, 0.0f64);
    for model in models {
        let rod_angle = |q: f64| {
            let p = rotary_fk(model, [q; 3]).ok()?;
            let rod = model.rod_vector(0, p, q);
            Some((p, rod.z.atan2(rod.dot(model.radial[0]))))
        };
        let home_q = model.joint_centre_rad;
        let (_, home_psi) = rod_angle(home_q).expect("home assembles");
        for _ in 0..100 {
            let q = rng.range(model.joint_min_rad, model.joint_max_rad);
            let Some((p, psi)) = rod_angle(q) else {
                continue;
            };
            let platform = (psi - home_psi).abs().to_degrees();
            let elbow = ((psi - q) - (home_psi - home_q)).abs().to_degrees();
            widest_elbow = widest_elbow.max(elbow - platform);
            let sample = rotary_evaluate(model, p);
            if sample.reachable {
                worst = worst.max((sample.ball_joint_deg - expected(elbow, platform)).abs());
            }
        }
    }
    (worst, widest_elbow)
}

#[test]
fn each_ball_joint_angle_is_measured_from_its_own_reference() {
    let mut rng = SplitMix::new(25);
    let models: Vec<RotaryModel> = (0..24)
        .map(|_| {
            let mut geometry = random_geometry(&mut rng, true);
            geometry.ball_joint_cone_deg = None;
            RotaryModel::new(&geometry).expect("valid")
        })
        .collect();
    let (worst, elbow_beyond_platform) = axis_ball_joint_error(&models, f64::max);
    println!("ball joints on the axis: max error {worst:.3e}°, elbow up to {elbow_beyond_platform:.2}° wider than platform");
    assert!(worst <= 1e-9, "{worst:e}°");
    assert!(
        elbow_beyond_platform > 1.0,
        "the elbow never is the wider joint"
    );
    // Caught: the elbow's angle measured in the base frame (equal to the platform's).
    let (base_frame, _) = axis_ball_joint_error(&models, |_, platform| platform);
    assert!(
        base_frame > 1.0,
        "the base-frame elbow passes ({base_frame:e}°)"
    );
    for model in &models {
        assert!(rotary_evaluate(model, model.home).ball_joint_deg <= 1e-6);
    }
}

/// The constraint a crossing fails, from the reasons just outside: no root, joint range,
/// cone, assembly mode.
const KINDS: [&str; 4] = ["no root", "joint range", "cone", "assembly"];

fn kind_of(reasons: u16) -> usize {
    let any = |kind| (0..3).any(|leg| reasons & reason_bit(leg, kind) != 0);
    if any(REASON_NO_SOLUTION) {
        0
    } else if any(REASON_BELOW_STROKE) || any(REASON_ABOVE_STROKE) {
        1
    } else if any(REASON_BALL_JOINT) {
        2
    } else {
        3
    }
}

/// A boundary crossing: the constraint it fails ([`KINDS`]), the margin there and the
/// length of the margin's gradient (mm per mm).
struct Crossing {
    kind: usize,
    margin: f64,
    slope: f64,
}

/// Where rays from reachable points leave the reachable set (bisected to 1e-10 mm), with
/// `margin`'s value and gradient (central differences, 1e-5 mm) there.
fn crossings(models: &[RotaryModel], margin: impl Fn(&RotaryModel, Point) -> f64) -> Vec<Crossing> {
    let mut rng = SplitMix::new(26);
    let mut found = Vec::new();
    for model in models {
        for _ in 0..40 {
            let Some((start, _)) = random_reachable(model, &mut rng, 50) else {
                continue;
            };
            let dir = DVec3::new(
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            );
            let dir = dir.normalize();
            let reachable = |t: f64| rotary_evaluate(model, start + t * dir).reachable;
            let step = 0.02 * model.geometry.rod_length;
            let Some(far) = (1..200).map(|k| k as f64 * step).find(|&t| !reachable(t)) else {
                continue;
            };
            let (mut inside, mut outside) = (far - step, far);
            while outside - inside > 1e-10 {
                let mid = 0.5 * (inside + outside);
                if reachable(mid) {
                    inside = mid
                } else {
                    outside = mid
                }
            }
            let crossing = start + inside * dir;
            let h = 1e-5;
            let gradient = DVec3::from_array(std::array::from_fn(|axis| {
                let offset = DVec3::AXES[axis] * h;
                (margin(model, crossing + offset) - margin(model, crossing - offset)) / (2.0 * h)
            }));
            found.push(Crossing {
                kind: kind_of(rotary_evaluate(model, start + outside * dir).reasons),
                margin: margin(model, crossing),
                slope: gradient.length(),
            });
        }
    }
    found
}

/// The median slope of the crossings of `kind` (all with `None`), and how many.
fn median_slope(found: &[Crossing], kind: Option<usize>) -> (f64, usize) {
    let mut slopes: Vec<f64> = found
        .iter()
        .filter(|c| kind.is_none_or(|k| c.kind == k))
        .map(|c| c.slope)
        .collect();
    slopes.sort_by(f64::total_cmp);
    (
        slopes.get(slopes.len() / 2).copied().unwrap_or(f64::NAN),
        slopes.len(),
    )
}

#[test]
fn the_reach_margin_crosses_zero_at_the_boundary_at_about_one_mm_per_mm() {
    let models = models(27);
    let found = crossings(&models, |m, p| rotary_evaluate(m, p).reach_margin);
    let at_boundary = found.iter().map(|c| c.margin.abs()).fold(0.0, f64::max);
    for (kind, name) in KINDS.iter().enumerate() {
        let of_kind = found.iter().filter(|c| c.kind == kind);
        let (low, high) = of_kind.fold((f64::INFINITY, 0.0f64), |(l, h), c| {
            (l.min(c.slope), h.max(c.slope))
        });
        let (typical, count) = median_slope(&found, Some(kind));
        println!("reach margin, {count} {name} crossings: |∇margin| median {typical:.3}, range [{low:.3}, {high:.3}] mm/mm");
    }
    let (typical, count) = median_slope(&found, None);
    let low = found.iter().map(|c| c.slope).fold(f64::INFINITY, f64::min);
    println!("reach margin, {count} crossings: |margin| ≤ {at_boundary:.2e} mm there, |∇margin| median {typical:.3}");
    assert!(count >= 500, "only {count} crossings");
    assert!(at_boundary <= 1e-7, "{at_boundary:e} mm");
    assert!((0.5..=3.0).contains(&typical), "median slope {typical}");
    assert!(low >= 0.01, "a crossing with slope {low}");
    // The no-root slack's gradient has length 1 where D = 0, by construction.
    let (no_root, no_root_count) = median_slope(&found, Some(0));
    assert!(
        no_root_count >= 50 && (no_root - 1.0).abs() <= 1e-3,
        "{no_root} ({no_root_count})"
    );
    // Caught: the raw discriminant (mm²) as the no-root slack.
    let raw = crossings(&models, |m, p| {
        let discriminant = (0..3)
            .map(|leg| rotary_leg_root(m, leg, p).discriminant)
            .fold(f64::INFINITY, f64::min);
        rotary_evaluate(m, p).reach_margin.min(discriminant)
    });
    let (raw_no_root, _) = median_slope(&raw, Some(0));
    assert!(
        raw_no_root > 10.0,
        "the raw discriminant passes ({raw_no_root})"
    );
}
