//! The linear delta (DESIGN §1), the f64 reference of the evaluation contract: carriages on
//! straight rails. Its f32 twin is `shaders/kinematics_linear.wgsl`: same branch, same root
//! form, same flags. [`crate::kinematics`] dispatches here on `Architecture::LinearDelta`.

use glam::DVec3;

use crate::errors::{FkError, IkError, IkFailure};
use crate::limits::limit_roundoff_mm;
use crate::linear_lanes::{ball_joint_angle_deg, evaluate_lanes, LaneWork};
use crate::robot::{Joints, LaneNeeds, LanePoints, LaneSamples, LinearModel, Point, Sample};

/// One leg's IK root, before any limit is checked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegRoot {
    /// Dᵢ = bᵢ² − |dᵢ|² + L², mm².
    pub discriminant: f64,
    /// The seed's branch, sᵢ = bᵢ − √Dᵢ; `None` when Dᵢ < 0.
    pub q: Option<f64>,
}

/// Solves leg `leg` for platform position `p`, with the cancellation-free smaller root.
pub fn leg_root(model: &LinearModel, leg: usize, p: Point) -> LegRoot {
    let d = p - model.pivot_offset * model.radial[leg];
    let b = d.dot(model.rail[leg]);
    let rod = model.geometry.rod_length;
    let c = d.length_squared() - rod * rod;
    let discriminant = b * b - c;
    if discriminant.is_nan() || discriminant < 0.0 {
        return LegRoot {
            discriminant,
            q: None,
        };
    }
    let root = discriminant.sqrt();
    // b − √D cancels when b > 0; (b − √D)(b + √D) = c gives the same root without it.
    let q = if b > 0.0 { c / (b + root) } else { b - root };
    LegRoot {
        discriminant,
        q: Some(q),
    }
}

/// ρᵢ = Eᵢ − Cᵢ = dᵢ − qᵢ·wᵢ: the rod from carriage pivot to platform pivot.
pub fn rod_vector(model: &LinearModel, leg: usize, p: Point, q: f64) -> DVec3 {
    p - model.sphere_centre(leg, q)
}

/// Inverse kinematics with every limit checked (the stroke's to
/// [`crate::LIMIT_ROUNDOFF`]); the
/// first failing leg is reported.
pub(crate) fn ik(model: &LinearModel, p: Point) -> Result<Joints, IkError> {
    let (stroke_min, stroke_max) = model.stroke();
    let roundoff = limit_roundoff_mm(model.geometry.rod_length);
    let mut q = [0.0; 3];
    for (leg, slot) in q.iter_mut().enumerate() {
        let root = leg_root(model, leg, p);
        let fail = |failure| IkError {
            leg: leg + 1,
            failure,
        };
        let value = root.q.ok_or(fail(IkFailure::NoRealSolution {
            discriminant: root.discriminant,
        }))?;
        if value < stroke_min - roundoff {
            return Err(fail(IkFailure::BelowStroke {
                q: value,
                stroke_min,
            }));
        }
        if value > stroke_max + roundoff {
            return Err(fail(IkFailure::AboveStroke {
                q: value,
                stroke_max,
            }));
        }
        if let Some(limit_deg) = model.geometry.ball_joint_cone_deg {
            let angle_deg = ball_joint_angle_deg(model, leg, rod_vector(model, leg, p, value));
            if angle_deg > limit_deg {
                return Err(fail(IkFailure::BallJointCone {
                    angle_deg,
                    limit_deg,
                }));
            }
        }
        *slot = value;
    }
    Ok(q)
}

/// Forward kinematics: joint values must be finite and inside the stroke (to
/// [`crate::LIMIT_ROUNDOFF`], as IK's), and the platform
/// must be on IK's branch (every rod pointing down its rail, ρᵢ·wᵢ ≥ 0), so that
/// `ik(fk(q)) = q` wherever `fk` succeeds.
pub(crate) fn fk(model: &LinearModel, q: Joints) -> Result<Point, FkError> {
    let (stroke_min, stroke_max) = model.stroke();
    let roundoff = limit_roundoff_mm(model.geometry.rod_length);
    for (leg, &value) in q.iter().enumerate() {
        if !value.is_finite() {
            return Err(FkError::NotFinite {
                leg: leg + 1,
                value,
            });
        }
        let range = stroke_min - roundoff..=stroke_max + roundoff;
        if !range.contains(&value) {
            return Err(FkError::OutsideStroke {
                leg: leg + 1,
                value,
                stroke_min,
                stroke_max,
            });
        }
    }
    let p = sphere_intersection(model, q)?;
    for (leg, &value) in q.iter().enumerate() {
        let rod_dot_rail = rod_vector(model, leg, p, value).dot(model.rail[leg]);
        if rod_dot_rail < 0.0 {
            return Err(FkError::OtherBranch {
                leg: leg + 1,
                rod_dot_rail,
            });
        }
    }
    Ok(p)
}

/// The intersection of the three rod spheres, for any azimuths, larger-z root; no stroke check.
pub(crate) fn sphere_intersection(model: &LinearModel, q: Joints) -> Result<Point, FkError> {
    let c: [DVec3; 3] = std::array::from_fn(|leg| model.sphere_centre(leg, q[leg]));
    let scale =
        model.geometry.rod_length + model.pivot_offset.abs() + q.map(f64::abs).iter().sum::<f64>();
    let e21 = c[1] - c[0];
    let d = e21.length();
    if d <= 1e-12 * scale {
        return Err(FkError::Degenerate {
            what: "two sphere centres coincide",
        });
    }
    let ex = e21 / d;
    let e31 = c[2] - c[0];
    let i = ex.dot(e31);
    let ey_raw = e31 - i * ex;
    let j = ey_raw.length();
    if j <= 1e-12 * scale {
        return Err(FkError::Degenerate {
            what: "the three sphere centres are collinear",
        });
    }
    let ey = ey_raw / j;
    let ez = ex.cross(ey);
    // Equal radii: the radical plane of spheres 1 and 2 is x = d/2.
    let x = 0.5 * d;
    let y = (i * i + j * j) / (2.0 * j) - (i / j) * x;
    let rod = model.geometry.rod_length;
    let height_squared = rod * rod - x * x - y * y;
    if height_squared.is_nan() || height_squared < 0.0 {
        return Err(FkError::NoIntersection { height_squared });
    }
    let h = height_squared.sqrt();
    let up = if ez.z >= 0.0 { ez } else { -ez };
    Ok(c[0] + x * ex + y * ey + h * up)
}

/// J = dq/dp: row i is ρᵢ / (ρᵢ·wᵢ) (joint mm per Cartesian mm).
pub(crate) fn jacobian(model: &LinearModel, p: Point, q: Joints) -> [DVec3; 3] {
    std::array::from_fn(|leg| {
        let rod = rod_vector(model, leg, p, q[leg]);
        rod / rod.dot(model.rail[leg])
    })
}

/// The evaluation contract: IK, limits, Jacobian metrics and ball-joint angle at `p`: the
/// one-lane case of [`evaluate_lanes`], where the reference is written.
pub(crate) fn evaluate(model: &LinearModel, p: Point) -> Sample {
    let mut points = LanePoints::<1>::default();
    points.push(p.to_array());
    let mut out = LaneSamples::default();
    evaluate_lanes(
        model,
        &points,
        LaneNeeds::ALL,
        &mut out,
        &mut LaneWork::default(),
    );
    out.sample(0)
}
