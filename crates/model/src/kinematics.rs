//! The f64 reference of the evaluation contract (DESIGN §1 and §3). Its f32 twin is
//! `shaders/kinematics.wgsl`: keep the two in sync — same branch, same root form, same flags.

use glam::DVec3;

use crate::errors::{FkError, GeometryError, IkError, IkFailure};
use crate::geometry::Geometry;
use crate::linalg::singular_values3;

/// A platform position (centre of the platform pivots) in mm, base frame, z down.
pub type Point = DVec3;
/// Carriage travel along each rail, mm, legs 1–3.
pub type Joints = [f64; 3];

/// Reason bits, 4 per leg: bit `4·leg + k`, leg 0-based (see [`reason_bit`]).
pub const REASON_NO_SOLUTION: u32 = 0;
pub const REASON_BELOW_STROKE: u32 = 1;
pub const REASON_ABOVE_STROKE: u32 = 2;
pub const REASON_BALL_JOINT: u32 = 3;
/// Bit 12: the platform lies above the plane of the three rod-sphere centres, so FK's
/// larger-z root is the mirror image and the robot would cross a type-2 singularity to get
/// here from home. Such points are not reachable in the working assembly mode.
pub const REASON_ASSEMBLY_MODE_BIT: u16 = 1 << 12;

/// The bit for reason `kind` (one of the `REASON_*` indices) on 0-based `leg`.
pub const fn reason_bit(leg: usize, kind: u32) -> u16 {
    1 << (4 * leg as u32 + kind)
}

/// A geometry with its per-leg unit vectors and home pose precomputed.
#[derive(Debug, Clone)]
pub struct Model {
    pub geometry: Geometry,
    /// uᵢ: radial unit vectors.
    pub radial: [DVec3; 3],
    /// wᵢ: rail directions (unit), pointing toward increasing travel.
    pub rail: [DVec3; 3],
    /// R_b − r_e: the horizontal offset between carriage and platform pivots at s = 0.
    pub pivot_offset: f64,
    /// The platform position at mid-stroke on every rail.
    pub home: Point,
    /// Unit rod directions at home; ball-joint angles are measured from these.
    pub home_rod_dir: [DVec3; 3],
}

impl Model {
    pub fn new(geometry: &Geometry) -> Result<Self, GeometryError> {
        geometry.validate()?;
        let alpha = geometry.rail_angle_deg.to_radians();
        let radial = geometry.azimuths_deg.map(|deg| {
            let theta = deg.to_radians();
            DVec3::new(theta.cos(), theta.sin(), 0.0)
        });
        let rail = radial.map(|u| -alpha.cos() * u + alpha.sin() * DVec3::Z);
        let mut model = Model {
            geometry: geometry.clone(),
            radial,
            rail,
            pivot_offset: geometry.base_radius - geometry.effector_radius,
            home: DVec3::ZERO,
            home_rod_dir: [DVec3::Z; 3],
        };
        let mid_stroke = 0.5 * (geometry.stroke_min + geometry.stroke_max);
        let home = sphere_intersection(&model, [mid_stroke; 3])
            .map_err(|reason| GeometryError::NoHomePose { mid_stroke, reason })?;
        model.home = home;
        model.home_rod_dir =
            std::array::from_fn(|leg| rod_vector(&model, leg, home, mid_stroke).normalize());
        Ok(model)
    }

    pub fn stroke(&self) -> (f64, f64) {
        (self.geometry.stroke_min, self.geometry.stroke_max)
    }

    /// Sphere centre of leg `leg` at travel `q`: Cᵢ(q) − r_e·uᵢ.
    pub fn sphere_centre(&self, leg: usize, q: f64) -> DVec3 {
        self.pivot_offset * self.radial[leg] + q * self.rail[leg]
    }

    /// Carriage pivot Cᵢ(q) = R_b·uᵢ + q·wᵢ.
    pub fn carriage_pivot(&self, leg: usize, q: f64) -> DVec3 {
        self.geometry.base_radius * self.radial[leg] + q * self.rail[leg]
    }
}

/// One leg's IK root, before any limit is checked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegRoot {
    /// Dᵢ = bᵢ² − |dᵢ|² + L², mm².
    pub discriminant: f64,
    /// The seed's branch, sᵢ = bᵢ − √Dᵢ; `None` when Dᵢ < 0.
    pub q: Option<f64>,
}

/// Solves leg `leg` for platform position `p`, with the cancellation-free smaller root.
pub fn leg_root(model: &Model, leg: usize, p: Point) -> LegRoot {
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
pub fn rod_vector(model: &Model, leg: usize, p: Point, q: f64) -> DVec3 {
    p - model.sphere_centre(leg, q)
}

/// Angle between a rod and its home direction, degrees (atan2 form: exact near 0°).
pub fn ball_joint_angle_deg(model: &Model, leg: usize, rod: DVec3) -> f64 {
    let home = model.home_rod_dir[leg];
    rod.cross(home).length().atan2(rod.dot(home)).to_degrees()
}

/// Inverse kinematics with every limit checked; the first failing leg is reported.
pub fn ik(model: &Model, p: Point) -> Result<Joints, IkError> {
    let (stroke_min, stroke_max) = model.stroke();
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
        if value < stroke_min {
            return Err(fail(IkFailure::BelowStroke {
                q: value,
                stroke_min,
            }));
        }
        if value > stroke_max {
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

/// Forward kinematics: joint values must be finite and inside the stroke, and the platform
/// must be on IK's branch (every rod pointing down its rail, ρᵢ·wᵢ ≥ 0), so that
/// `ik(fk(q)) = q` wherever `fk` succeeds.
pub fn fk(model: &Model, q: Joints) -> Result<Point, FkError> {
    let (stroke_min, stroke_max) = model.stroke();
    for (leg, &value) in q.iter().enumerate() {
        if !value.is_finite() {
            return Err(FkError::NotFinite {
                leg: leg + 1,
                value,
            });
        }
        if !(stroke_min..=stroke_max).contains(&value) {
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
pub fn sphere_intersection(model: &Model, q: Joints) -> Result<Point, FkError> {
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
pub fn jacobian(model: &Model, p: Point, q: Joints) -> [DVec3; 3] {
    std::array::from_fn(|leg| {
        let rod = rod_vector(model, leg, p, q[leg]);
        rod / rod.dot(model.rail[leg])
    })
}

/// Everything a map records about one point (DESIGN §3). Metrics are 0 where unreachable.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample {
    /// Joint values where a leg has a real root (0 where it has none), mm.
    pub q: Joints,
    pub reachable: bool,
    /// Bit field of `reason_bit` flags and [`REASON_ASSEMBLY_MODE_BIT`].
    pub reasons: u16,
    /// 1/κ(J), κ = σmax/σmin.
    pub lci: f64,
    pub sigma_max: f64,
    pub sigma_min: f64,
    /// minᵢ |ρ̂ᵢ·wᵢ|: 0 at a type-1 (serial) singularity.
    pub t1: f64,
    /// |det[ρ̂₁ ρ̂₂ ρ̂₃]|: 0 at a type-2 (parallel) singularity.
    pub t2: f64,
    /// Largest angle between a rod and its home direction, degrees.
    pub ball_joint_deg: f64,
}

/// The evaluation contract: IK, limits, Jacobian metrics and ball-joint angle at `p`.
pub fn evaluate(model: &Model, p: Point) -> Sample {
    let (stroke_min, stroke_max) = model.stroke();
    let mut sample = Sample::default();
    let mut rods = [DVec3::ZERO; 3];
    // The cone test compares cosines (|ρ| = L on a solved leg); only the widest leg's angle
    // is turned into degrees, once, for reachable samples.
    let cone_cos = model
        .geometry
        .ball_joint_cone_deg
        .map(|limit| limit.to_radians().cos());
    let mut widest = (f64::INFINITY, 0);
    for (leg, rod_slot) in rods.iter_mut().enumerate() {
        let Some(q) = leg_root(model, leg, p).q else {
            sample.reasons |= reason_bit(leg, REASON_NO_SOLUTION);
            continue;
        };
        sample.q[leg] = q;
        if q < stroke_min {
            sample.reasons |= reason_bit(leg, REASON_BELOW_STROKE);
        }
        if q > stroke_max {
            sample.reasons |= reason_bit(leg, REASON_ABOVE_STROKE);
        }
        let rod = rod_vector(model, leg, p, q);
        let cos_home = rod.dot(model.home_rod_dir[leg]) / model.geometry.rod_length;
        if cone_cos.is_some_and(|limit| cos_home < limit) {
            sample.reasons |= reason_bit(leg, REASON_BALL_JOINT);
        }
        if cos_home < widest.0 {
            widest = (cos_home, leg);
        }
        *rod_slot = rod;
    }
    if sample.reasons != 0 {
        return sample;
    }
    let det = rods[0].dot(rods[1].cross(rods[2]));
    if !fk_returns_this_mode(model, sample.q, det) {
        sample.reasons |= REASON_ASSEMBLY_MODE_BIT;
        return sample;
    }
    let rows: [DVec3; 3] = std::array::from_fn(|leg| rods[leg] / rods[leg].dot(model.rail[leg]));
    let [sigma_max, _, sigma_min] = singular_values3(rows);
    let unit: [DVec3; 3] = rods.map(DVec3::normalize);
    sample.reachable = true;
    sample.sigma_max = sigma_max;
    sample.sigma_min = sigma_min;
    sample.lci = if sigma_max > 0.0 {
        sigma_min / sigma_max
    } else {
        0.0
    };
    sample.t1 = (0..3)
        .map(|leg| unit[leg].dot(model.rail[leg]).abs())
        .fold(f64::INFINITY, f64::min);
    sample.t2 = unit[0].dot(unit[1].cross(unit[2])).abs();
    sample.ball_joint_deg = ball_joint_angle_deg(model, widest.1, rods[widest.1]);
    sample
}

/// True when FK's larger-z root is this configuration: det[ρ₁ρ₂ρ₃] = (P − c₁)·n with
/// n = (c₂−c₁)×(c₃−c₁), and FK takes the root on the side of n whose z is positive.
fn fk_returns_this_mode(model: &Model, q: Joints, det: f64) -> bool {
    let c: [DVec3; 3] = std::array::from_fn(|leg| model.sphere_centre(leg, q[leg]));
    let normal_z = (c[1] - c[0]).cross(c[2] - c[0]).z;
    if normal_z >= 0.0 {
        det >= 0.0
    } else {
        det <= 0.0
    }
}
