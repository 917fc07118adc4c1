//! Shared by the rotary-delta tests: a seeded generator (SplitMix64: the model crate has no
//! rand dependency and needs none), random rotary geometries, and random reachable poses.
#![allow(
    dead_code,
    reason = "each test binary uses a different part of this module"
)]

use deltaspace_model::{
    rotary_ik, rotary_sphere_intersection, Point, RotaryArchitecture, RotaryGeometry, RotaryModel,
};

/// SplitMix64 (Steele, Lea, Flood 2014): tiny, seeded, good enough to spread test points.
pub struct SplitMix(u64);

impl SplitMix {
    pub fn new(seed: u64) -> Self {
        SplitMix(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1), 53 bits.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    pub fn range(&mut self, low: f64, high: f64) -> f64 {
        low + (high - low) * self.unit()
    }

    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

/// A plausible Clavel delta: shoulders at R = 120, arms of 150, rods of 320, platform
/// radius 40, legs at 90°, 210°, 330°, arms from −60° (up) to 100° (down, slightly inward).
pub fn example() -> RotaryGeometry {
    RotaryGeometry {
        name: "test-clavel".into(),
        architecture: RotaryArchitecture::RotaryDelta,
        base_radius: 120.0,
        effector_radius: 40.0,
        upper_arm_length: 150.0,
        rod_length: 320.0,
        azimuths_deg: [90.0, 210.0, 330.0],
        joint_min_deg: -60.0,
        joint_max_deg: 100.0,
        ball_joint_cone_deg: None,
        rod_pair_spacing: Some(50.0),
        masses: None,
        actuators: None,
    }
}

/// A random geometry that [`RotaryModel::new`] accepts: radii, arm and rod of any proportion
/// a built robot has; legs near, not at, 120° apart (`symmetric` puts them exactly there);
/// a joint range inside (−180, 180]; a cone on one geometry in three.
pub fn random_geometry(rng: &mut SplitMix, symmetric: bool) -> RotaryGeometry {
    loop {
        let base_radius = rng.range(50.0, 250.0);
        let effector_radius = rng.range(15.0, 0.7 * base_radius);
        let upper_arm_length = rng.range(0.5, 1.6) * base_radius;
        let rod_length = rng.range(1.3, 3.0) * upper_arm_length + rng.range(0.0, 100.0);
        let first = rng.range(-180.0, 180.0);
        let jitter = |rng: &mut SplitMix| {
            if symmetric {
                0.0
            } else {
                rng.range(-12.0, 12.0)
            }
        };
        let azimuths_deg = [
            first,
            first + 120.0 + jitter(rng),
            first + 240.0 + jitter(rng),
        ];
        let joint_min_deg = rng.range(-100.0, -10.0);
        let joint_max_deg = rng.range(40.0, 120.0);
        let ball_joint_cone_deg = (rng.below(3) == 0).then(|| rng.range(30.0, 70.0));
        let geometry = RotaryGeometry {
            name: String::new(),
            architecture: RotaryArchitecture::RotaryDelta,
            base_radius,
            effector_radius,
            upper_arm_length,
            rod_length,
            azimuths_deg,
            joint_min_deg,
            joint_max_deg,
            ball_joint_cone_deg,
            rod_pair_spacing: None,
            masses: None,
            actuators: None,
        };
        if RotaryModel::new(&geometry).is_ok() {
            return geometry;
        }
    }
}

/// A random joint triple, radians, inside the range.
pub fn random_q(model: &RotaryModel, rng: &mut SplitMix) -> [f64; 3] {
    std::array::from_fn(|_| rng.range(model.joint_min_rad, model.joint_max_rad))
}

/// A random reachable pose (point and IK's joint triple, radians), from random joint
/// triples (the sphere intersection of a triple may lie on another branch: the triple
/// returned is IK's); `None` after `tries` triples that reach nothing.
pub fn random_reachable(
    model: &RotaryModel,
    rng: &mut SplitMix,
    tries: usize,
) -> Option<(Point, [f64; 3])> {
    for _ in 0..tries {
        let q = random_q(model, rng);
        if let Ok(p) = rotary_sphere_intersection(model, q) {
            if let Ok(q) = rotary_ik(model, p) {
                return Some((p, q));
            }
        }
    }
    None
}

/// A random point near the robot's reach, about half of them reachable: the sphere
/// intersection of a random joint triple, moved by up to a tenth of the rod length each way.
pub fn random_point_near(model: &RotaryModel, rng: &mut SplitMix) -> Point {
    let spread = 0.1 * model.geometry.rod_length;
    loop {
        if let Ok(p) = rotary_sphere_intersection(model, random_q(model, rng)) {
            let offset = Point::new(
                rng.range(-spread, spread),
                rng.range(-spread, spread),
                rng.range(-spread, spread),
            );
            return p + offset;
        }
    }
}

/// A random point in a box that holds the robot's whole reach (and some of what it cannot
/// reach): |x|, |y| ≤ R − r + L_a + L_b, z within L_a + L_b of the shoulders.
pub fn random_point(model: &RotaryModel, rng: &mut SplitMix) -> Point {
    let geometry = &model.geometry;
    let reach = geometry.upper_arm_length + geometry.rod_length;
    let half = model.pivot_offset.abs() + reach;
    Point::new(
        rng.range(-half, half),
        rng.range(-half, half),
        rng.range(-0.5 * reach, reach),
    )
}

/// `p` turned by `deg` about +z.
pub fn rotate_z(p: Point, deg: f64) -> Point {
    let (sin, cos) = deg.to_radians().sin_cos();
    Point::new(cos * p.x - sin * p.y, sin * p.x + cos * p.y, p.z)
}
