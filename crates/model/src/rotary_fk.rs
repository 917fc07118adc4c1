//! The rotary delta's forward kinematics (DESIGN §7): the three rod spheres, the root with
//! larger z (the platform below the elbows), then the checks that put the result on IK's
//! branch, so that IK of FK's result gives the arm angles back.

use crate::limits::limit_roundoff_mm;
use crate::robot::Point;
use crate::rotary::{arm_direction, sphere_intersection, ArmAngles, RotaryModel};
use crate::rotary_errors::RotaryFkError;
use crate::rotary_geometry::RotaryGeometry;
use crate::rotary_ik::cone_excess;
use crate::rotary_metrics::BallJointCos;

/// Forward kinematics, radians: arm angles finite and inside the joint range, the platform on
/// IK's elbow-out branch (ρᵢ·bᵢ ≥ 0 on every leg) and, with a cone, every ball joint inside
/// it, so that `ik(fk(q)) = q` wherever `fk` succeeds. The range holds to
/// [`crate::LIMIT_ROUNDOFF`] at the elbow, as IK's does.
pub fn fk(model: &RotaryModel, q: ArmAngles) -> Result<Point, RotaryFkError> {
    let geometry = &model.geometry;
    let slack = roundoff_rad(geometry);
    let range = (model.joint_min_rad - slack, model.joint_max_rad + slack);
    check_angles(q, range, f64::to_degrees, geometry)?;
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
        let cos = BallJointCos::of(model, leg, rod, arm_direction(value));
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
/// The range is checked in degrees first, so that an error names the angle as it was given
/// (converted to radians and back, 1e9° would read 1000000000.0000001°); `to_radians` is
/// monotone, so an angle inside the range in degrees is inside it in radians too.
pub fn fk_deg(model: &RotaryModel, q_deg: ArmAngles) -> Result<Point, RotaryFkError> {
    let geometry = &model.geometry;
    let slack = roundoff_rad(geometry).to_degrees();
    let range = (
        geometry.joint_min_deg - slack,
        geometry.joint_max_deg + slack,
    );
    check_angles(q_deg, range, |deg| deg, geometry)?;
    fk(model, q_deg.map(f64::to_radians))
}

/// [`crate::LIMIT_ROUNDOFF`] at the elbow as an angle, rad: the joint range's slack, as IK's.
fn roundoff_rad(geometry: &RotaryGeometry) -> f64 {
    limit_roundoff_mm(geometry.rod_length) / geometry.upper_arm_length
}

/// Every angle finite and inside `range` (the unit of `q`); `to_deg` gives the error's degrees.
fn check_angles(
    q: ArmAngles,
    range: (f64, f64),
    to_deg: impl Fn(f64) -> f64,
    geometry: &RotaryGeometry,
) -> Result<(), RotaryFkError> {
    for (leg, &value) in q.iter().enumerate() {
        if !value.is_finite() {
            return Err(RotaryFkError::NotFinite {
                leg: leg + 1,
                value,
            });
        }
        if !(range.0..=range.1).contains(&value) {
            return Err(RotaryFkError::OutsideJointRange {
                leg: leg + 1,
                q_deg: to_deg(value),
                joint_min_deg: geometry.joint_min_deg,
                joint_max_deg: geometry.joint_max_deg,
            });
        }
    }
    Ok(())
}
