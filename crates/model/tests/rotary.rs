//! The rotary delta's f64 reference against its own identities (DESIGN §6 and §7): FK∘IK and
//! IK∘FK are the identity, J = dq/dp matches central differences, turning the point by 120°
//! about z permutes the legs, and on the axis FK has a closed form. Each check is a function
//! that a perturbed formula or a wrong convention also runs through, and each test asserts
//! that the perturbed version is caught.

use deltaspace_model::{
    rotary_evaluate, rotary_fk, rotary_ik, rotary_jacobian, rotary_leg_root, Point, RotaryModel,
};
use glam::DVec3;

mod rotary_common;
use rotary_common::{
    random_geometry, random_point, random_point_near, random_q, random_reachable, rotate_z,
    SplitMix,
};

/// Random geometries per test (the brief: at least 20).
const GEOMETRIES: usize = 24;

fn models(seed: u64, symmetric: bool) -> Vec<RotaryModel> {
    let mut rng = SplitMix::new(seed);
    (0..GEOMETRIES)
        .map(|_| RotaryModel::new(&random_geometry(&mut rng, symmetric)).expect("valid"))
        .collect()
}

/// The largest |fk(ik(p)) − p| (mm) over `points` random points per model where `ik`
/// succeeds, and how many; `Err` where fk refuses what ik returned.
fn fk_ik_error(
    models: &[RotaryModel],
    points: usize,
    ik: impl Fn(&RotaryModel, Point) -> Option<[f64; 3]>,
) -> Result<(f64, usize), String> {
    let mut rng = SplitMix::new(11);
    let (mut worst, mut count) = (0.0f64, 0);
    for model in models {
        for index in 0..points {
            // Near the reach and in the whole box, so that the boundary is in the sample.
            let p = if index % 4 == 0 {
                random_point(model, &mut rng)
            } else {
                random_point_near(model, &mut rng)
            };
            let Some(q) = ik(model, p) else { continue };
            let back = rotary_fk(model, q).map_err(|err| format!("fk refuses ik({p}): {err}"))?;
            worst = worst.max((back - p).length());
            count += 1;
        }
    }
    Ok((worst, count))
}

/// IK's other root, the elbow-in branch q = φ + α (a wrong convention).
fn elbow_in_ik(model: &RotaryModel, p: Point) -> Option<[f64; 3]> {
    rotary_ik(model, p).ok()?;
    let (arm, rod) = (model.geometry.upper_arm_length, model.geometry.rod_length);
    Some(std::array::from_fn(|leg| {
        let u = model.radial[leg];
        let d = p - model.pivot_offset * u;
        let (a, z) = (d.dot(u), d.z);
        let k = (d.length_squared() + arm * arm - rod * rod) / (2.0 * arm);
        let root = (a * a + z * z - k * k).max(0.0).sqrt();
        (z * k + a * root).atan2(a * k - z * root)
    }))
}

#[test]
fn fk_of_ik_is_the_identity() {
    let models = models(1, false);
    let (worst, count) = fk_ik_error(&models, 6000, |m, p| rotary_ik(m, p).ok()).unwrap();
    println!("FK∘IK: {count} reachable points on {GEOMETRIES} geometries, max |fk(ik(p)) − p| = {worst:.3e} mm");
    assert!(count >= 5000, "only {count} reachable points");
    assert!(worst <= 1e-9, "{worst:e} mm");
    // Caught: one arm 1e-7 rad off, and the elbow-in branch.
    let nudged = |m: &RotaryModel, p| rotary_ik(m, p).ok().map(|q| [q[0] + 1e-7, q[1], q[2]]);
    let nudged = fk_ik_error(&models, 6000, nudged);
    assert!(!matches!(nudged, Ok((w, _)) if w <= 1e-9), "{nudged:?}");
    let elbow_in = fk_ik_error(&models, 6000, elbow_in_ik);
    assert!(!matches!(elbow_in, Ok((w, _)) if w <= 1e-9), "{elbow_in:?}");
}

/// The largest |ik(fk(q)) − q| (rad) over random joint triples where fk succeeds, with the
/// joint values that fk is given mapped by `convention` first.
fn ik_fk_error(
    models: &[RotaryModel],
    triples: usize,
    convention: impl Fn([f64; 3]) -> [f64; 3],
) -> Result<(f64, usize), String> {
    let mut rng = SplitMix::new(12);
    let (mut worst, mut count) = (0.0f64, 0);
    for model in models {
        for _ in 0..triples {
            let q = random_q(model, &mut rng);
            let Ok(p) = rotary_fk(model, convention(q)) else {
                continue;
            };
            let back = rotary_ik(model, p).map_err(|err| format!("ik refuses fk({q:?}): {err}"))?;
            for leg in 0..3 {
                worst = worst.max((back[leg] - q[leg]).abs());
            }
            count += 1;
        }
    }
    Ok((worst, count))
}

#[test]
fn ik_of_fk_is_the_identity() {
    let models = models(2, false);
    let (worst, count) = ik_fk_error(&models, 3000, |q| q).unwrap();
    println!("IK∘FK: {count} joint triples on {GEOMETRIES} geometries, max |ik(fk(q)) − q| = {worst:.3e} rad");
    assert!(count >= 5000, "only {count} triples assemble");
    assert!(worst <= 1e-10, "{worst:e} rad");
    // Caught: fk given Klipper's upward angle (−q), and legs 1 and 2 swapped.
    let upward = ik_fk_error(&models, 3000, |q| q.map(|v| -v));
    assert!(!matches!(upward, Ok((w, _)) if w <= 1e-10), "{upward:?}");
    let swapped = ik_fk_error(&models, 3000, |q| [q[1], q[0], q[2]]);
    assert!(!matches!(swapped, Ok((w, _)) if w <= 1e-10), "{swapped:?}");
}

/// The largest relative error of `jacobian` against central differences of each leg's root
/// (step 1e-4 mm) over reachable points away from type-1 singularities (t1 ≥ 0.05).
fn jacobian_error(
    models: &[RotaryModel],
    jacobian: impl Fn(&RotaryModel, Point, [f64; 3]) -> [DVec3; 3],
) -> (f64, usize) {
    let mut rng = SplitMix::new(13);
    let step = 1e-4;
    let (mut worst, mut count) = (0.0f64, 0);
    for model in models {
        for _ in 0..200 {
            let Some((p, q)) = random_reachable(model, &mut rng, 50) else {
                continue;
            };
            if rotary_evaluate(model, p).t1 < 0.05 {
                continue;
            }
            let rows = jacobian(model, p, q);
            for (leg, row) in rows.iter().enumerate() {
                let difference: [f64; 3] = std::array::from_fn(|axis| {
                    let offset = DVec3::AXES[axis] * step;
                    let plus = rotary_leg_root(model, leg, p + offset).q;
                    let minus = rotary_leg_root(model, leg, p - offset).q;
                    (plus - minus) / (2.0 * step)
                });
                let difference = DVec3::from_array(difference);
                worst = worst.max((difference - *row).length() / row.length());
            }
            count += 1;
        }
    }
    (worst, count)
}

#[test]
fn jacobian_matches_central_differences() {
    let models = models(3, false);
    let (worst, count) = jacobian_error(&models, rotary_jacobian);
    println!("J vs central differences: {count} points, max relative error {worst:.3e}");
    assert!(count >= 1000, "only {count} points");
    assert!(worst <= 1e-6, "{worst:e}");
    // Caught: bᵢ taken along the arm instead of ∂Bᵢ/∂qᵢ (normal to it).
    let along_arm = |m: &RotaryModel, p: Point, q: [f64; 3]| -> [DVec3; 3] {
        std::array::from_fn(|leg| {
            let rod = m.rod_vector(leg, p, q[leg]);
            let (along, _) = m.arm_frame(leg, q[leg]);
            rod / (rod.dot(along) * m.geometry.upper_arm_length)
        })
    };
    let (wrong, _) = jacobian_error(&models, along_arm);
    assert!(wrong > 1e-2, "the wrong Jacobian passes: {wrong:e}");
}

/// The largest difference between leg `(i + shift) % 3` at p turned by 120° and leg i at p,
/// over joint values (rad) and the rotation-invariant metrics.
fn symmetry_error(models: &[RotaryModel], shift: usize) -> (f64, usize) {
    let mut rng = SplitMix::new(14);
    let (mut worst, mut count) = (0.0f64, 0);
    for model in models {
        for _ in 0..200 {
            let p = random_point_near(model, &mut rng);
            let (Ok(q), Ok(turned)) = (rotary_ik(model, p), rotary_ik(model, rotate_z(p, 120.0)))
            else {
                continue;
            };
            for leg in 0..3 {
                worst = worst.max((turned[(leg + shift) % 3] - q[leg]).abs());
            }
            let (a, b) = (
                rotary_evaluate(model, p),
                rotary_evaluate(model, rotate_z(p, 120.0)),
            );
            for (x, y) in [
                (a.lci, b.lci),
                (a.sigma_max, b.sigma_max),
                (a.t1, b.t1),
                (a.t2, b.t2),
                (a.ball_joint_deg, b.ball_joint_deg),
                (a.reach_margin, b.reach_margin),
            ] {
                worst = worst.max((x - y).abs());
            }
            count += 1;
        }
    }
    (worst, count)
}

#[test]
fn turning_the_point_by_120_degrees_permutes_the_legs() {
    let models = models(4, true);
    let (worst, count) = symmetry_error(&models, 1);
    println!("120° symmetry: {count} points, max difference {worst:.3e}");
    assert!(count >= 500, "only {count} points");
    assert!(worst <= 1e-9, "{worst:e}");
    // Caught: the permutation the other way round.
    let (wrong, _) = symmetry_error(&models, 2);
    assert!(wrong > 1e-3, "the wrong permutation passes: {wrong:e}");
}

/// The largest |fk([q; 3]) − (0, 0, z(q))| (mm) over joint values in range where fk
/// succeeds, with z(q) = L_a·sin q + √(L_b² − (offset + L_a·cos q)²), `offset` from `radius`.
fn axis_error(models: &[RotaryModel], radius: impl Fn(&RotaryModel) -> f64) -> (f64, usize) {
    let mut rng = SplitMix::new(15);
    let (mut worst, mut count) = (0.0f64, 0);
    for model in models {
        let (arm, rod) = (model.geometry.upper_arm_length, model.geometry.rod_length);
        for _ in 0..200 {
            let q = rng.range(model.joint_min_rad, model.joint_max_rad);
            let Ok(p) = rotary_fk(model, [q; 3]) else {
                continue;
            };
            let reach = radius(model) + arm * q.cos();
            let z = arm * q.sin() + (rod * rod - reach * reach).sqrt();
            worst = worst.max((p - DVec3::new(0.0, 0.0, z)).length());
            count += 1;
        }
    }
    (worst, count)
}

#[test]
fn on_the_axis_fk_has_its_closed_form() {
    let models = models(5, false);
    let (worst, count) = axis_error(&models, |m| {
        m.geometry.base_radius - m.geometry.effector_radius
    });
    println!("axis closed form: {count} joint values, max error {worst:.3e} mm");
    assert!(count >= 2000, "only {count} joint values");
    assert!(worst <= 1e-9, "{worst:e} mm");
    // Caught: R + r where R − r belongs.
    let (wrong, _) = axis_error(&models, |m| {
        m.geometry.base_radius + m.geometry.effector_radius
    });
    assert!(wrong > 1.0, "the wrong closed form passes: {wrong:e} mm");
}
