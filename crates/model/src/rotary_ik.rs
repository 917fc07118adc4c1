//! The rotary delta's inverse kinematics with every limit checked (DESIGN §11): each leg's
//! root, joint range and ball-joint cones, then the assembly mode.

use crate::limits::{limit_roundoff_mm, MAX_LENGTH_MM};
use crate::robot::Point;
use crate::rotary::{ArmAngles, RotaryModel};
use crate::rotary_errors::{BallJoint, RotaryIkError, RotaryIkFailure};
use crate::rotary_metrics::{assembly_slack, cone_slack_mm, holds, leg_check, BallJointCos};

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
    let mut arms = [[1.0, 0.0]; 3];
    for (leg, slot) in q.iter_mut().enumerate() {
        let check = leg_check(model, leg, p);
        arms[leg] = check.root.arm;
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
        // The joint range to the round-off that FK and IK leave at a limit.
        if !holds(check.slack_joint_mm + limit_roundoff_mm(model.geometry.rod_length)) {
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
    // The roots' own directions, as `evaluate` takes them: the two agree on the assembly mode.
    let slack_mm = assembly_slack(model, p, arms);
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
