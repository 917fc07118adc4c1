//! A robot pose to draw: joint values or a platform position, resolved with the f64
//! reference and checked leg by leg against the robot's limits.

use glam::DVec3;

use deltaspace_model::MAX_LENGTH_MM;
use deltaspace_model::{
    evaluate, fk, Joints, Model, REASON_ABOVE_STROKE, REASON_ASSEMBLY_MODE_BIT, REASON_BALL_JOINT,
    REASON_BELOW_STROKE, REASON_NO_SOLUTION,
};

use crate::Error;

/// What pose to draw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PoseRequest {
    /// Every carriage at mid-stroke (every arm at mid-range).
    Home,
    /// Joint values q1, q2, q3 in interface units, mm or degrees (each must lie in the
    /// joint range).
    Joints(Joints),
    /// A platform position in mm; legs whose joint would leave its range are drawn red.
    Point(DVec3),
}

/// A pose and the limits it violates, leg by leg.
#[derive(Debug, Clone, PartialEq)]
pub struct Pose {
    /// Joint values in interface units (`unit`).
    pub q: Joints,
    /// "mm" or "deg".
    pub unit: &'static str,
    pub p: DVec3,
    /// Why each leg is drawn red (empty when it is within every limit).
    pub violations: [Vec<String>; 3],
}

impl Pose {
    pub fn violates(&self) -> bool {
        self.violations.iter().any(|leg| !leg.is_empty())
    }

    /// "q = (…) mm, P = (…) mm" (q in degrees on a rotary delta).
    pub fn describe(&self) -> String {
        let f = |v: f64| {
            let text = format!("{v:.1}");
            if text == "-0.0" {
                "0.0".to_string()
            } else {
                text
            }
        };
        format!(
            "q = ({}, {}, {}) {}, P = ({}, {}, {}) mm",
            f(self.q[0]),
            f(self.q[1]),
            f(self.q[2]),
            self.unit,
            f(self.p.x),
            f(self.p.y),
            f(self.p.z)
        )
    }
}

/// Resolves and checks a pose. `origin` names the option in error messages.
pub fn resolve_pose(model: &Model, request: PoseRequest, origin: &str) -> Result<Pose, Error> {
    let (stroke_min, stroke_max) = model.joint_range();
    let mid = 0.5 * (stroke_min + stroke_max);
    let unit = model.architecture().joint_unit();
    let range = match model {
        Model::Linear(_) => "the stroke",
        Model::Rotary(_) => "the joint range",
    };
    let (q, p) = match request {
        PoseRequest::Home => ([mid; 3], model.home()),
        PoseRequest::Joints(q) => {
            for (leg, value) in q.iter().enumerate() {
                if !model.joint_in_range(*value) {
                    return Err(Error::input(
                        origin,
                        format!(
                            "q{} = {value} {unit} is outside {range}: each joint value must lie \
                             in [{stroke_min}, {stroke_max}] {unit} (home: {mid},{mid},{mid})",
                            leg + 1
                        ),
                    ));
                }
            }
            let p = fk(model, q).map_err(|err| Error::input(origin, err))?;
            (q, p)
        }
        PoseRequest::Point(p) => {
            if !p.to_array().iter().all(|c| c.abs() <= MAX_LENGTH_MM) {
                return Err(Error::input(
                    origin,
                    format!(
                        "({:?}, {:?}, {:?}) mm is out of range: accepted finite coordinates \
                         with |x|, |y|, |z| <= {MAX_LENGTH_MM:e} mm",
                        p.x, p.y, p.z
                    ),
                ));
            }
            let mut q = [0.0; 3];
            for (leg, slot) in q.iter_mut().enumerate() {
                *slot = model.leg_joint(leg, p).ok_or_else(|| {
                    Error::input(
                        origin,
                        format!(
                            "leg {}: no rod of length {} mm reaches its {} from \
                             ({}, {}, {}) mm; the robot cannot be drawn there",
                            leg + 1,
                            model.rod_length(),
                            match model {
                                Model::Linear(_) => "rail",
                                Model::Rotary(_) => "arm's circle",
                            },
                            p.x,
                            p.y,
                            p.z
                        ),
                    )
                })?;
            }
            (q, p)
        }
    };
    let sample = evaluate(model, p);
    let mut violations: [Vec<String>; 3] = Default::default();
    // The stroke is judged on the joint values themselves, to the round-off IK and FK forgive:
    // FK of `--q 0,0,0` evaluated again gives q ≈ −4e-14, which the map's exact test would
    // call "0.0 mm below stroke_min 0 mm".
    let roundoff = model.joint_roundoff();
    for (leg, messages) in violations.iter_mut().enumerate() {
        let bit = |kind: u32| sample.reasons & (1 << (4 * leg as u32 + kind)) != 0;
        let below = bit(REASON_BELOW_STROKE) && q[leg] < stroke_min - roundoff;
        let above = bit(REASON_ABOVE_STROKE) && q[leg] > stroke_max + roundoff;
        let (low, high) = match model {
            Model::Linear(_) => ("stroke_min", "stroke_max"),
            Model::Rotary(_) => ("joint_min_deg", "joint_max_deg"),
        };
        if below {
            messages.push(format!(
                "leg {}: q = {:.1} {unit} below {low} {stroke_min} {unit}",
                leg + 1,
                q[leg]
            ));
        }
        if above {
            messages.push(format!(
                "leg {}: q = {:.1} {unit} above {high} {stroke_max} {unit}",
                leg + 1,
                q[leg]
            ));
        }
        if bit(REASON_BALL_JOINT) {
            messages.push(format!("leg {}: ball-joint cone exceeded", leg + 1));
        }
        if bit(REASON_NO_SOLUTION) {
            messages.push(format!("leg {}: no IK solution", leg + 1));
        }
        if sample.reasons & REASON_ASSEMBLY_MODE_BIT != 0 {
            messages.push("the platform is in the other assembly mode".to_string());
        }
    }
    Ok(Pose {
        q,
        unit,
        p,
        violations,
    })
}
