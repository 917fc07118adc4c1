//! The rotary (Clavel) delta (DESIGN §7), the f64 reference: the model, each leg's IK root,
//! IK with every limit checked and the Jacobian; FK is [`crate::rotary_fk`], and
//! [`crate::rotary_metrics`] evaluates the contract (DESIGN §3) on top of both. Angles are
//! radians here and degrees at the interface (the `_deg` functions and [`crate::Sample`]).
//!
//! Written to be transcribed to f32 WGSL: no acos or asin (flat ends lose half the digits),
//! one atan2 per root whose arguments are O(|d|²) with O(ε·|d|²) errors (so the angle is good
//! to O(ε)), and the sphere intersection of the linear delta's FK.

use glam::DVec3;

use crate::errors::GeometryError;
use crate::geometry::MAX_LENGTH_MM;
use crate::robot::Point;
use crate::rotary_errors::{BallJoint, RotaryIkError, RotaryIkFailure};
use crate::rotary_fk::sphere_intersection;
use crate::rotary_geometry::RotaryGeometry;
use crate::rotary_metrics::{assembly_slack, cone_slack_mm, holds, leg_check, BallJointCos};

/// Arm angles of legs 1–3, radians (degrees at the interface).
pub type ArmAngles = [f64; 3];

/// A rotary geometry with its per-leg unit vectors, joint range and home pose precomputed.
#[derive(Debug, Clone)]
pub struct RotaryModel {
    pub geometry: RotaryGeometry,
    /// uᵢ: radial unit vectors.
    pub radial: [DVec3; 3],
    /// τᵢ = ẑ × uᵢ: the shoulder axis directions (unit, horizontal).
    pub shoulder_axis: [DVec3; 3],
    /// R − r: the horizontal offset between a shoulder axis and its platform pivot.
    pub pivot_offset: f64,
    /// `joint_min_deg` and `joint_max_deg` in radians.
    pub joint_min_rad: f64,
    pub joint_max_rad: f64,
    /// The middle of the joint range, radians: the home pose's arm angle.
    pub joint_centre_rad: f64,
    /// Half the joint range, radians in (0, π).
    pub joint_half_range_rad: f64,
    /// The platform position with every arm at mid-range.
    pub home: Point,
    /// Unit rod directions at home, base frame: the platform joints' reference (the platform
    /// only translates, so its frame is the base frame).
    pub home_rod_dir: [DVec3; 3],
    /// The same directions in each arm's frame (components along the arm, along its normal
    /// b̂ and along τᵢ): the elbow joints' reference, carried with the arm (see
    /// [`RotaryModel::elbow_reference`]).
    pub home_rod_in_arm: [DVec3; 3],
}

/// One leg's IK root for a platform position, before any limit is checked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotaryLegRoot {
    /// Dᵢ = aᵢ² + zᵢ² − Kᵢ², mm²: a real root where ≥ 0.
    pub discriminant: f64,
    /// √(aᵢ² + zᵢ²) + |Kᵢ| (mm): D / this is a distance-like slack (DESIGN, rotary section).
    pub discriminant_scale: f64,
    /// The elbow-out root qᵢ = atan2(zᵢ, aᵢ) − atan2(√Dᵢ, Kᵢ) in (−π, π], where Dᵢ ≥ 0; where
    /// Dᵢ < 0, its limit as Dᵢ → 0 (√Dᵢ taken as 0), so that slacks built on it are continuous.
    pub q: f64,
}

impl RotaryModel {
    /// The model of `geometry`, validated, with its home pose (FK with every arm at the middle
    /// of its range). A robot that cannot be assembled there is refused, naming `rod_length`.
    pub fn new(geometry: &RotaryGeometry) -> Result<Self, GeometryError> {
        geometry.validate()?;
        let radial = geometry.azimuths_deg.map(|deg| {
            let theta = deg.to_radians();
            DVec3::new(theta.cos(), theta.sin(), 0.0)
        });
        let (joint_min_rad, joint_max_rad) = (
            geometry.joint_min_deg.to_radians(),
            geometry.joint_max_deg.to_radians(),
        );
        let joint_centre_rad = 0.5 * (joint_min_rad + joint_max_rad);
        let mut model = RotaryModel {
            geometry: geometry.clone(),
            radial,
            shoulder_axis: radial.map(|u| DVec3::Z.cross(u)),
            pivot_offset: geometry.base_radius - geometry.effector_radius,
            joint_min_rad,
            joint_max_rad,
            joint_centre_rad,
            joint_half_range_rad: 0.5 * (joint_max_rad - joint_min_rad),
            home: DVec3::ZERO,
            home_rod_dir: [DVec3::Z; 3],
            home_rod_in_arm: [DVec3::Z; 3],
        };
        let home = sphere_intersection(&model, [joint_centre_rad; 3]).map_err(|reason| {
            GeometryError::OutOfRange {
                field: "rod_length".to_string(),
                value: geometry.rod_length,
                accepted: format!(
                    "a length that assembles the robot with every arm at mid-range ({}°): {reason}",
                    0.5 * (geometry.joint_min_deg + geometry.joint_max_deg)
                ),
            }
        })?;
        model.home = home;
        for leg in 0..3 {
            let dir = (home - model.sphere_centre(leg, joint_centre_rad)).normalize();
            let (along, normal) = model.arm_frame(leg, joint_centre_rad);
            model.home_rod_dir[leg] = dir;
            model.home_rod_in_arm[leg] = DVec3::new(
                dir.dot(along),
                dir.dot(normal),
                dir.dot(model.shoulder_axis[leg]),
            );
        }
        Ok(model)
    }

    /// (âᵢ, n̂ᵢ): the arm's direction cos q·uᵢ + sin q·ẑ and its normal −sin q·uᵢ + cos q·ẑ
    /// in the leg's vertical plane, so that bᵢ = ∂Bᵢ/∂qᵢ = L_a·n̂ᵢ.
    pub fn arm_frame(&self, leg: usize, q: f64) -> (DVec3, DVec3) {
        let (sin, cos) = q.sin_cos();
        let u = self.radial[leg];
        (cos * u + sin * DVec3::Z, -sin * u + cos * DVec3::Z)
    }

    /// Elbow (ball-pair midpoint) Bᵢ = R·uᵢ + L_a·(cos q·uᵢ + sin q·ẑ).
    pub fn elbow(&self, leg: usize, q: f64) -> DVec3 {
        let (along, _) = self.arm_frame(leg, q);
        self.geometry.base_radius * self.radial[leg] + self.geometry.upper_arm_length * along
    }

    /// FK's sphere centre Bᵢ − r·uᵢ: the platform centre lies at L_b from it.
    pub fn sphere_centre(&self, leg: usize, q: f64) -> DVec3 {
        let (along, _) = self.arm_frame(leg, q);
        self.pivot_offset * self.radial[leg] + self.geometry.upper_arm_length * along
    }

    /// ρᵢ = Eᵢ − Bᵢ: the rod from elbow to platform pivot.
    pub fn rod_vector(&self, leg: usize, p: Point, q: f64) -> DVec3 {
        p - self.sphere_centre(leg, q)
    }

    /// The elbow joint's reference direction at arm angle `q`: the home rod direction as the
    /// arm carries it (fixed in the arm's frame), the direction from which the elbow's
    /// ball-joint angle is measured.
    pub fn elbow_reference(&self, leg: usize, q: f64) -> DVec3 {
        let (along, normal) = self.arm_frame(leg, q);
        let home = self.home_rod_in_arm[leg];
        home.x * along + home.y * normal + home.z * self.shoulder_axis[leg]
    }

    /// Δ = q − centre of the joint range, wrapped into (−π, π]: the range is |Δ| ≤ half
    /// range, a test that is continuous across ±180° (see DESIGN's rotary section).
    pub fn joint_offset(&self, q: f64) -> f64 {
        wrap_angle(q - self.joint_centre_rad)
    }
}

/// `angle` (in (−3π, 3π)) wrapped into (−π, π].
pub(crate) fn wrap_angle(angle: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if angle > PI {
        angle - TAU
    } else if angle <= -PI {
        angle + TAU
    } else {
        angle
    }
}

/// Solves leg `leg` for platform position `p`: the elbow-out root of
/// aᵢ·cos q + zᵢ·sin q = Kᵢ, as the one atan2 of the difference of the two angles.
pub fn leg_root(model: &RotaryModel, leg: usize, p: Point) -> RotaryLegRoot {
    let arm = model.geometry.upper_arm_length;
    let rod = model.geometry.rod_length;
    let u = model.radial[leg];
    let d = p - model.pivot_offset * u;
    let (a, z) = (d.dot(u), d.z);
    let k = (d.length_squared() + arm * arm - rod * rod) / (2.0 * arm);
    let in_plane_squared = a * a + z * z;
    let discriminant = in_plane_squared - k * k;
    // NaN stays NaN in `discriminant`; the root uses 0 there.
    let root = discriminant.max(0.0).sqrt();
    // q = φ − α, φ = atan2(z, a), α = atan2(√D, K): sin and cos of the difference, both
    // scaled by a² + z², so that one atan2 gives q in (−π, π] with no wrap.
    let q = (z * k - a * root).atan2(a * k + z * root);
    RotaryLegRoot {
        discriminant,
        discriminant_scale: in_plane_squared.sqrt() + k.abs(),
        q,
    }
}

/// Inverse kinematics with every limit checked, radians: each leg's root, joint range and
/// ball-joint cones (first failing leg reported), then the assembly mode, so that `ik`
/// succeeds exactly where [`crate::rotary_evaluate`] calls the point reachable. A point with
/// a coordinate that is not finite or beyond [`MAX_LENGTH_MM`] is refused first.
pub fn ik(model: &RotaryModel, p: Point) -> Result<ArmAngles, RotaryIkError> {
    if !p.to_array().iter().all(|c| c.abs() <= MAX_LENGTH_MM) {
        let (x, y, z) = (p.x, p.y, p.z);
        let limit_mm = MAX_LENGTH_MM;
        return Err(point_error(RotaryIkFailure::PointOutOfRange {
            x,
            y,
            z,
            limit_mm,
        }));
    }
    let mut q = [0.0; 3];
    for (leg, slot) in q.iter_mut().enumerate() {
        let check = leg_check(model, leg, p);
        let fail = |failure| RotaryIkError {
            leg: leg + 1,
            failure,
        };
        if !check.solved() {
            return Err(fail(RotaryIkFailure::NoRealSolution {
                discriminant: check.root.discriminant,
            }));
        }
        let q_deg = check.root.q.to_degrees();
        if !holds(check.slack_joint_mm) {
            let geometry = &model.geometry;
            return Err(fail(if check.offset < 0.0 {
                let joint_min_deg = geometry.joint_min_deg;
                RotaryIkFailure::BelowJointMin {
                    q_deg,
                    joint_min_deg,
                }
            } else {
                let joint_max_deg = geometry.joint_max_deg;
                RotaryIkFailure::AboveJointMax {
                    q_deg,
                    joint_max_deg,
                }
            }));
        }
        if let Some((joint, angle_deg, limit_deg)) = cone_excess(model, &check.cos) {
            return Err(fail(RotaryIkFailure::BallJointCone {
                joint,
                angle_deg,
                limit_deg,
            }));
        }
        *slot = check.root.q;
    }
    let slack_mm = assembly_slack(model, p, q);
    if !holds(slack_mm) {
        return Err(point_error(RotaryIkFailure::AssemblyMode { slack_mm }));
    }
    Ok(q)
}

fn point_error(failure: RotaryIkFailure) -> RotaryIkError {
    RotaryIkError { leg: 0, failure }
}

/// [`ik`] in degrees, the interface unit.
pub fn ik_deg(model: &RotaryModel, p: Point) -> Result<ArmAngles, RotaryIkError> {
    ik(model, p).map(|q| q.map(f64::to_degrees))
}

/// The wider ball joint where it is beyond the cone (its slack not ≥ 0, the test
/// [`crate::rotary_evaluate`] makes): (joint, angle°, limit°).
pub(crate) fn cone_excess(
    model: &RotaryModel,
    cos: &BallJointCos,
) -> Option<(BallJoint, f64, f64)> {
    let limit_deg = model.geometry.ball_joint_cone_deg?;
    if holds(cone_slack_mm(model, cos)) {
        return None;
    }
    let (joint, angle_deg) = cos.widest();
    Some((joint, angle_deg, limit_deg))
}

/// J = dq/dp at `p` with arm angles `q` (radians): row i is ρᵢ / (ρᵢ·bᵢ), rad/mm, from
/// differentiating |ρᵢ|² = L_b² (q̇ᵢ = ρᵢ·ṗ / ρᵢ·bᵢ).
pub fn jacobian(model: &RotaryModel, p: Point, q: ArmAngles) -> [DVec3; 3] {
    std::array::from_fn(|leg| {
        let rod = model.rod_vector(leg, p, q[leg]);
        let (_, normal) = model.arm_frame(leg, q[leg]);
        rod / (rod.dot(normal) * model.geometry.upper_arm_length)
    })
}
