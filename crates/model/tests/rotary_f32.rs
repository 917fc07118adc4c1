//! How far the rotary IK moves when its formulas run in f32, as the WGSL twin will run them:
//! the f32 transcription below against the f64 reference on the same (f32) points, near the
//! joint limits, near D = 0 (the rod in line with the arm, a type-1 singularity, where q is
//! not even Lipschitz in p) and near the shoulder plane (z ≈ 0). The measured maxima are
//! printed; the asserted bounds are the ones DESIGN states for the twin. Two other forms run
//! through the same measure: the acos form DESIGN rules out (printed: near D = 0 it is no
//! worse here, because the conditioning of D itself dominates), and Klipper's, which divides
//! by the height above the shoulders and is shown to miss the bound near z = 0.

use deltaspace_model::{rotary_leg_root, rotary_sphere_intersection, RotaryModel};
use glam::{DVec3, Vec3};

mod rotary_common;
use rotary_common::{random_geometry, SplitMix};

/// The bound on |q_f32 − q_f64| (degrees) for a leg whose no-root slack is δ mm:
/// min(0.1°, 2e-3°·(1 mm/δ)^½) + 1e-4°. The error grows as 1/√δ toward D = 0, where q has
/// an infinite derivative, and is capped there by √ of D's own rounding.
fn bound_deg(slack_mm: f64) -> f64 {
    (2e-3 / slack_mm.max(0.0).sqrt()).min(0.1) + 1e-4
}

/// The largest slack (mm) at which f32 may find no root where f64 finds one.
const LOST_ROOT_SLACK_MM: f64 = 1e-3;

/// Which f32 formula for the root.
#[derive(Clone, Copy)]
enum Form {
    /// The reference's: q = atan2(z·K − a·√D, a·K + z·√D).
    Atan2,
    /// q = atan2(z, a) − acos(K / √(a² + z²)): what DESIGN rules out.
    Acos,
    /// Klipper's `rotary_two_arm_calc` (kin_rotary_delta.c) in its frame (z up, angle
    /// upward), converted: elbow on the line elbow_y = c1 − c2·elbow_x, c1 and c2 over dy.
    Klipper,
}

/// Leg `leg`'s root in f32 (radians), `None` where f32 finds D < 0.
fn leg_q_f32(model: &RotaryModel, leg: usize, p: Vec3, form: Form) -> Option<f32> {
    let u = model.radial[leg].as_vec3();
    let offset = model.pivot_offset as f32;
    let arm = model.geometry.upper_arm_length as f32;
    let rod = model.geometry.rod_length as f32;
    let d = p - offset * u;
    let (a, z) = (d.dot(u), d.z);
    let k = (d.length_squared() + arm * arm - rod * rod) / (2.0 * arm);
    let discriminant = a * a + z * z - k * k;
    if discriminant.is_nan() || discriminant < 0.0 {
        return None;
    }
    let root = discriminant.sqrt();
    Some(match form {
        Form::Atan2 => (z * k - a * root).atan2(a * k + z * root),
        Form::Acos => {
            let q = z.atan2(a) - (k / (a * a + z * z).sqrt()).clamp(-1.0, 1.0).acos();
            if q <= -std::f32::consts::PI {
                q + std::f32::consts::TAU
            } else {
                q
            }
        }
        Form::Klipper => {
            let (dx, dy) = (a, -z);
            let upper_arm2 = arm * arm;
            let lower_arm2 = rod * rod - (d - a * u - z * Vec3::Z).length_squared();
            let inv_dy = 1.0 / dy;
            let c1 = 0.5 * inv_dy * (dx * dx + dy * dy + upper_arm2 - lower_arm2);
            let c2 = dx * inv_dy;
            let scale = c2 * c2 + 1.0;
            let scaled_elbow_x = c1 * c2 + (scale * upper_arm2 - c1 * c1).sqrt();
            let scaled_elbow_y = c1 * scale - c2 * scaled_elbow_x;
            -scaled_elbow_y.atan2(scaled_elbow_x)
        }
    })
}

/// |q_f32 − q_f64| in degrees for leg `leg` at `p` rounded to f32 (both see the same
/// point); `None` where either finds no root.
fn error_deg(model: &RotaryModel, leg: usize, p: DVec3, form: Form) -> Option<f32> {
    let p32 = p.as_vec3();
    let reference = rotary_leg_root(model, leg, p32.as_dvec3());
    if reference.discriminant.is_nan() || reference.discriminant < 0.0 {
        return None;
    }
    let q32 = leg_q_f32(model, leg, p32, form)?;
    let difference = (q32 as f64 - reference.q).to_degrees().abs();
    Some(difference.min(360.0 - difference) as f32)
}

fn models(seed: u64) -> Vec<RotaryModel> {
    let mut rng = SplitMix::new(seed);
    (0..24)
        .map(|_| {
            let mut geometry = random_geometry(&mut rng, false);
            // Robot sizes up to a metre of reach: f32 error grows with |p|.
            let scale = rng.range(0.5, 3.0);
            geometry.base_radius *= scale;
            geometry.effector_radius *= scale;
            geometry.upper_arm_length *= scale;
            geometry.rod_length *= scale;
            RotaryModel::new(&geometry).expect("valid")
        })
        .collect()
}

/// Leg `leg`'s distance-like slack to D = 0 at `p`, mm (the reach margin's no-root term).
fn discriminant_slack_mm(model: &RotaryModel, leg: usize, p: DVec3) -> f64 {
    let root = rotary_leg_root(model, leg, p);
    let (arm, rod) = (model.geometry.upper_arm_length, model.geometry.rod_length);
    root.discriminant * arm / (rod * root.discriminant_scale)
}

/// The largest error over the legs measured (degrees, and as a fraction of [`bound_deg`]),
/// how many, and how many f32 called rootless where f64 has a root (with the largest slack,
/// mm, at which that happened).
#[derive(Default, Debug)]
struct Tally {
    worst_deg: f64,
    worst_of_bound: f64,
    count: usize,
    lost: usize,
    lost_at_mm: f64,
}

impl Tally {
    fn add(&mut self, model: &RotaryModel, leg: usize, p: DVec3, form: Form) {
        let slack = discriminant_slack_mm(model, leg, p.as_vec3().as_dvec3());
        match error_deg(model, leg, p, form) {
            Some(error) => {
                let error = error as f64;
                self.worst_deg = self.worst_deg.max(error);
                self.worst_of_bound = self.worst_of_bound.max(error / bound_deg(slack));
                self.count += 1;
            }
            None if slack >= 0.0 => {
                self.lost += 1;
                self.lost_at_mm = self.lost_at_mm.max(slack);
            }
            None => {}
        }
    }

    fn passes(&self) -> bool {
        self.worst_of_bound <= 1.0 && self.lost_at_mm <= LOST_ROOT_SLACK_MM
    }
}

/// Poses with one arm within 1° of a limit (either side); every leg at least 1 mm from
/// D = 0 is measured.
fn near_limits(models: &[RotaryModel], form: Form) -> Tally {
    let mut rng = SplitMix::new(41);
    let mut tally = Tally::default();
    for model in models {
        for _ in 0..2000 {
            let mut q = rotary_common::random_q(model, &mut rng);
            let leg = rng.below(3);
            let edge = if rng.below(2) == 0 {
                model.joint_min_rad
            } else {
                model.joint_max_rad
            };
            q[leg] = edge + rng.range(-1.0, 1.0).to_radians();
            let Ok(p) = rotary_sphere_intersection(model, q) else {
                continue;
            };
            for leg in 0..3 {
                if discriminant_slack_mm(model, leg, p) >= 1.0 {
                    tally.add(model, leg, p, form);
                }
            }
        }
    }
    tally
}

/// Points δ = 10^U(−6, 0) mm inside leg 1's D = 0 boundary, the arm pointing at the
/// platform pivot (outstretched) or away from it (folded).
fn near_discriminant_zero(models: &[RotaryModel], form: Form) -> Tally {
    let mut rng = SplitMix::new(42);
    let mut tally = Tally::default();
    for model in models {
        let (arm, rod) = (model.geometry.upper_arm_length, model.geometry.rod_length);
        let (u, axis) = (model.radial[0], model.shoulder_axis[0]);
        for _ in 0..4000 {
            let phi = rng.range(0.05, 0.95) * std::f64::consts::PI;
            let tangential = rng.range(-0.6, 0.6) * rod;
            let reach = (rod * rod - tangential * tangential).sqrt();
            let inside = 10f64.powf(rng.range(-6.0, 0.0));
            let folded = rng.below(2) == 0 && reach > arm + 2.0;
            let s = if folded {
                reach - arm + inside
            } else {
                arm + reach - inside
            };
            let p = model.pivot_offset * u
                + s * (phi.cos() * u + phi.sin() * DVec3::Z)
                + tangential * axis;
            tally.add(model, 0, p, form);
        }
    }
    tally
}

/// Points within 1 mm of the shoulder plane (|z| ≤ 1 mm), legs at least 1 mm from D = 0.
fn near_shoulder_plane(models: &[RotaryModel], form: Form) -> Tally {
    let mut rng = SplitMix::new(43);
    let mut tally = Tally::default();
    for model in models {
        let reach =
            model.pivot_offset + model.geometry.upper_arm_length + model.geometry.rod_length;
        for _ in 0..4000 {
            let p = DVec3::new(
                rng.range(-reach, reach),
                rng.range(-reach, reach),
                rng.range(-1.0, 1.0),
            );
            for leg in 0..3 {
                if discriminant_slack_mm(model, leg, p) >= 1.0 {
                    tally.add(model, leg, p, form);
                }
            }
        }
    }
    tally
}

#[test]
fn the_f32_ik_stays_within_its_stated_bounds() {
    let models = models(40);
    let sets = [
        (
            "near the joint limits (≥ 1 mm from D = 0)",
            near_limits(&models, Form::Atan2),
        ),
        (
            "within 1 mm of D = 0",
            near_discriminant_zero(&models, Form::Atan2),
        ),
        (
            "near the shoulder plane",
            near_shoulder_plane(&models, Form::Atan2),
        ),
    ];
    println!("f32 IK against min(0.1°, 2e-3°·(1 mm/δ)^½) + 1e-4°, δ the leg's no-root slack:");
    for (what, tally) in &sets {
        println!(
            "  {what}: max |q_f32 − q_f64| = {:.3e}° ({:.2} of the bound) over {} legs; f32 rootless where f64 is not: {} (slack up to {:.2e} mm)",
            tally.worst_deg, tally.worst_of_bound, tally.count, tally.lost, tally.lost_at_mm
        );
    }
    for (what, tally) in &sets {
        assert!(tally.count >= 50_000, "{what}: {tally:?}");
        assert!(tally.passes(), "{what}: {tally:?}");
    }
    let acos = [
        near_limits(&models, Form::Acos),
        near_discriminant_zero(&models, Form::Acos),
    ];
    println!(
        "  acos form: {:.3e}° near the limits, {:.3e}° within 1 mm of D = 0",
        acos[0].worst_deg, acos[1].worst_deg
    );
    // Caught: Klipper's form, which divides by the height above the shoulders.
    let klipper = near_shoulder_plane(&models, Form::Klipper);
    println!(
        "  Klipper's form near the shoulder plane: {:.3e}° ({:.2e} of the bound)",
        klipper.worst_deg, klipper.worst_of_bound
    );
    assert!(!klipper.passes(), "Klipper's form passes: {klipper:?}");
}
