//! The robots and inputs the twin is held to: a seeded generator (SplitMix64, as
//! crates/model/tests/rotary_common has it; this crate has no rand dependency), random rotary
//! geometries scaled to reaches of metres (f32 error grows with |p|), an IRB-360-sized robot,
//! and points that crowd the places where f32 is weakest: near the reach (about half
//! reachable), near each leg's D = 0 and near the joint limits.

use deltaspace_model::{
    rotary_sphere_intersection, Point, RotaryArchitecture, RotaryGeometry, RotaryModel,
};
use glam::{DVec3, Vec3};

/// SplitMix64 (Steele, Lea, Flood 2014).
pub struct SplitMix(u64);

impl SplitMix {
    pub fn new(seed: u64) -> Self {
        SplitMix(seed)
    }

    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    pub fn range(&mut self, low: f64, high: f64) -> f64 {
        let unit = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        low + (high - low) * unit
    }

    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

/// The IRB-360-sized robot: R 200, r 45, L_a 350, L_b 800 mm, arms from −46.1° to 100°.
pub fn irb_360() -> RotaryGeometry {
    RotaryGeometry {
        name: "irb-360-sized".into(),
        architecture: RotaryArchitecture::RotaryDelta,
        base_radius: 200.0,
        effector_radius: 45.0,
        upper_arm_length: 350.0,
        rod_length: 800.0,
        azimuths_deg: [90.0, 210.0, 330.0],
        joint_min_deg: -46.1,
        joint_max_deg: 100.0,
        ball_joint_cone_deg: None,
        rod_pair_spacing: None,
        masses: None,
        actuators: None,
    }
}

/// A random geometry that [`RotaryModel::new`] accepts (rotary_common's generator: radii, arm
/// and rod of any built proportion, legs near 120° apart, a cone on one in three), scaled by
/// 0.5–3 as the f32 measure of crates/model/tests/rotary_f32.rs scales its robots.
pub fn random_geometry(rng: &mut SplitMix) -> RotaryGeometry {
    loop {
        let base_radius = rng.range(50.0, 250.0);
        let effector_radius = rng.range(15.0, 0.7 * base_radius);
        let upper_arm_length = rng.range(0.5, 1.6) * base_radius;
        let rod_length = rng.range(1.3, 3.0) * upper_arm_length + rng.range(0.0, 100.0);
        let scale = rng.range(0.5, 3.0);
        let first = rng.range(-180.0, 180.0);
        let azimuths_deg = [
            first,
            first + 120.0 + rng.range(-12.0, 12.0),
            first + 240.0 + rng.range(-12.0, 12.0),
        ];
        let geometry = RotaryGeometry {
            name: String::new(),
            architecture: RotaryArchitecture::RotaryDelta,
            base_radius: scale * base_radius,
            effector_radius: scale * effector_radius,
            upper_arm_length: scale * upper_arm_length,
            rod_length: scale * rod_length,
            azimuths_deg,
            joint_min_deg: rng.range(-100.0, -10.0),
            joint_max_deg: rng.range(40.0, 120.0),
            ball_joint_cone_deg: (rng.below(3) == 0).then(|| rng.range(30.0, 70.0)),
            rod_pair_spacing: None,
            masses: None,
            actuators: None,
        };
        if RotaryModel::new(&geometry).is_ok() {
            return geometry;
        }
    }
}

/// The robots of the comparison: `count` random ones, then the IRB-360-sized one.
pub fn models(seed: u64, count: usize) -> Vec<RotaryModel> {
    let mut rng = SplitMix::new(seed);
    let mut geometries: Vec<RotaryGeometry> =
        (0..count).map(|_| random_geometry(&mut rng)).collect();
    geometries.push(irb_360());
    geometries
        .iter()
        .map(|geometry| RotaryModel::new(geometry).expect("valid"))
        .collect()
}

/// A random joint triple, radians, inside the range.
pub fn random_q(model: &RotaryModel, rng: &mut SplitMix) -> [f64; 3] {
    std::array::from_fn(|_| rng.range(model.joint_min_rad, model.joint_max_rad))
}

/// The sphere intersection of a random joint triple, moved by up to a tenth of the rod length.
pub fn point_near(model: &RotaryModel, rng: &mut SplitMix) -> Point {
    let spread = 0.1 * model.geometry.rod_length;
    loop {
        if let Ok(p) = rotary_sphere_intersection(model, random_q(model, rng)) {
            let offset = DVec3::new(
                rng.range(-spread, spread),
                rng.range(-spread, spread),
                rng.range(-spread, spread),
            );
            return p + offset;
        }
    }
}

/// A point in a box that holds the whole reach and some of what lies beyond.
pub fn point_in_box(model: &RotaryModel, rng: &mut SplitMix) -> Point {
    let reach = model.geometry.upper_arm_length + model.geometry.rod_length;
    let half = model.pivot_offset.abs() + reach;
    DVec3::new(
        rng.range(-half, half),
        rng.range(-half, half),
        rng.range(-0.5 * reach, reach),
    )
}

/// A point 10^U(−6, 1) mm inside or outside a random leg's D = 0 boundary (the arm
/// outstretched towards the platform pivot or folded back), as rotary_f32.rs places them.
fn point_near_no_root(model: &RotaryModel, rng: &mut SplitMix) -> Point {
    let (arm, rod) = (model.geometry.upper_arm_length, model.geometry.rod_length);
    let leg = rng.below(3);
    let (u, axis) = (model.radial[leg], model.shoulder_axis[leg]);
    let phi = rng.range(0.05, 0.95) * std::f64::consts::PI;
    let tangential = rng.range(-0.6, 0.6) * rod;
    let reach = (rod * rod - tangential * tangential).sqrt();
    let inside = 10f64.powf(rng.range(-6.0, 1.0)) * if rng.below(4) == 0 { -1.0 } else { 1.0 };
    let s = if rng.below(2) == 0 && reach > arm + 20.0 {
        reach - arm + inside
    } else {
        arm + reach - inside
    };
    model.pivot_offset * u + s * (phi.cos() * u + phi.sin() * DVec3::Z) + tangential * axis
}

/// The pose of a random triple with one arm within 1° of a limit, either side.
fn point_near_limit(model: &RotaryModel, rng: &mut SplitMix) -> Point {
    loop {
        let mut q = random_q(model, rng);
        let edge = if rng.below(2) == 0 {
            model.joint_min_rad
        } else {
            model.joint_max_rad
        };
        q[rng.below(3)] = edge + rng.range(-1.0, 1.0).to_radians();
        if let Ok(p) = rotary_sphere_intersection(model, q) {
            return p;
        }
    }
}

/// `count` points for `model`, rounded to f32 (the kernel's input; the reference is evaluated
/// at the same rounded points): 2/5 near the reach, 1/5 each in the box, near D = 0 and near
/// the joint limits.
pub fn points(model: &RotaryModel, rng: &mut SplitMix, count: usize) -> Vec<Vec3> {
    (0..count)
        .map(|index| {
            let p = match index % 5 {
                0 | 1 => point_near(model, rng),
                2 => point_in_box(model, rng),
                3 => point_near_no_root(model, rng),
                _ => point_near_limit(model, rng),
            };
            p.as_vec3()
        })
        .collect()
}

/// `count` joint triples in degrees (f32, the kernel's input) inside the range; a fifth of
/// them with an arm within 0.5° of a limit.
pub fn joint_triples(model: &RotaryModel, rng: &mut SplitMix, count: usize) -> Vec<Vec3> {
    let geometry = &model.geometry;
    (0..count)
        .map(|index| {
            let mut q = random_q(model, rng).map(f64::to_degrees);
            if index % 5 == 0 {
                let leg = rng.below(3);
                q[leg] = if rng.below(2) == 0 {
                    geometry.joint_min_deg + rng.range(0.0, 0.5)
                } else {
                    geometry.joint_max_deg - rng.range(0.0, 0.5)
                };
            }
            DVec3::from_array(q).as_vec3()
        })
        .collect()
}
