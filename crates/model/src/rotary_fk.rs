//! The rotary delta's forward kinematics (DESIGN §7): the three rod spheres, the root with
//! larger z (the platform below the elbows), then the checks that put the result on IK's
//! branch, so that IK of FK's result gives the arm angles back.

use glam::DVec3;

use crate::robot::Point;
use crate::rotary::{cone_excess, ArmAngles, RotaryModel};
use crate::rotary_errors::RotaryFkError;
use crate::rotary_metrics::BallJointCos;

/// Forward kinematics, radians: arm angles finite and inside the joint range, the platform on
/// IK's elbow-out branch (ρᵢ·bᵢ ≥ 0 on every leg) and, with a cone, every ball joint inside
/// it, so that `ik(fk(q)) = q` wherever `fk` succeeds.
pub fn fk(model: &RotaryModel, q: ArmAngles) -> Result<Point, RotaryFkError> {
    let geometry = &model.geometry;
    for (leg, &value) in q.iter().enumerate() {
        if !value.is_finite() {
            return Err(RotaryFkError::NotFinite {
                leg: leg + 1,
                value,
            });
        }
        if !(model.joint_min_rad..=model.joint_max_rad).contains(&value) {
            return Err(RotaryFkError::OutsideJointRange {
                leg: leg + 1,
                q_deg: value.to_degrees(),
                joint_min_deg: geometry.joint_min_deg,
                joint_max_deg: geometry.joint_max_deg,
            });
        }
    }
    let p = sphere_intersection(model, q)?;
    for (leg, &value) in q.iter().enumerate() {
        let rod = model.rod_vector(leg, p, value);
        let (_, normal) = model.arm_frame(leg, value);
        let rod_dot_arm = rod.dot(normal) * geometry.upper_arm_length;
        if rod_dot_arm < 0.0 {
            return Err(RotaryFkError::OtherBranch {
                leg: leg + 1,
                rod_dot_arm,
            });
        }
        let cos = BallJointCos::of(model, leg, rod, value);
        if let Some((joint, angle_deg, limit_deg)) = cone_excess(model, &cos) {
            return Err(RotaryFkError::BallJointCone {
                leg: leg + 1,
                joint,
                angle_deg,
                limit_deg,
            });
        }
    }
    Ok(p)
}

/// [`fk`] with arm angles in degrees, the interface unit.
pub fn fk_deg(model: &RotaryModel, q_deg: ArmAngles) -> Result<Point, RotaryFkError> {
    fk(model, q_deg.map(f64::to_radians))
}

/// The intersection of the three rod spheres (centres Bᵢ − r·uᵢ, radius L_b) for any
/// azimuths, the root with larger z; no limit or branch check. The linear delta's
/// construction: a frame on the centres, the radical planes, one square root.
pub fn sphere_intersection(model: &RotaryModel, q: ArmAngles) -> Result<Point, RotaryFkError> {
    let c: [DVec3; 3] = std::array::from_fn(|leg| model.sphere_centre(leg, q[leg]));
    let geometry = &model.geometry;
    let scale = geometry.rod_length + model.pivot_offset.abs() + geometry.upper_arm_length;
    let e21 = c[1] - c[0];
    let d = e21.length();
    if d.is_nan() || d <= 1e-12 * scale {
        return Err(RotaryFkError::Degenerate {
            what: "two sphere centres coincide",
        });
    }
    let ex = e21 / d;
    let e31 = c[2] - c[0];
    let i = ex.dot(e31);
    let ey_raw = e31 - i * ex;
    let j = ey_raw.length();
    if j.is_nan() || j <= 1e-12 * scale {
        return Err(RotaryFkError::Degenerate {
            what: "the three sphere centres are collinear",
        });
    }
    let ey = ey_raw / j;
    let ez = ex.cross(ey);
    // Equal radii: the radical plane of spheres 1 and 2 is x = d/2.
    let x = 0.5 * d;
    let y = (i * i + j * j) / (2.0 * j) - (i / j) * x;
    let rod = geometry.rod_length;
    let height_squared = rod * rod - x * x - y * y;
    if height_squared.is_nan() || height_squared < 0.0 {
        return Err(RotaryFkError::NoIntersection { height_squared });
    }
    let h = height_squared.sqrt();
    let down = if ez.z >= 0.0 { ez } else { -ez };
    Ok(c[0] + x * ex + y * ey + h * down)
}
