//! The f64 reference of the evaluation contract (DESIGN §1, §3 and §7), behind the robot's
//! [`Architecture`]: [`Model`] holds either architecture's model, and IK, FK, the Jacobian
//! and the evaluation dispatch to its module ([`crate::linear`], [`crate::rotary`]). Joint
//! values here are in interface units: mm of carriage travel, or degrees of arm angle.

use glam::DVec3;

use crate::errors::{FkError, GeometryError, IkError, IkFailure};
use crate::geometry::{Architecture, Geometry, MAX_LENGTH_MM};
use crate::limits::limit_roundoff_mm;
use crate::linear_geometry::LinearGeometry;
use crate::linear_lanes::LaneWork;
use crate::robot::{Joints, LaneNeeds, LanePoints, LaneSamples, LinearModel, Point, Sample};
use crate::rotary::RotaryModel;
use crate::{linear, linear_lanes, rotary, rotary_bounds, rotary_fk, rotary_ik, rotary_metrics};

impl LinearModel {
    /// The model of `geometry`, validated, with its home pose (FK at mid-stroke).
    pub fn new(geometry: &LinearGeometry) -> Result<Self, GeometryError> {
        geometry.validate()?;
        let alpha = geometry.rail_angle_deg.to_radians();
        let radial = geometry.azimuths_deg.map(|deg| {
            let theta = deg.to_radians();
            DVec3::new(theta.cos(), theta.sin(), 0.0)
        });
        let rail = radial.map(|u| -alpha.cos() * u + alpha.sin() * DVec3::Z);
        let mut model = LinearModel {
            geometry: geometry.clone(),
            radial,
            rail,
            pivot_offset: geometry.base_radius - geometry.effector_radius,
            home: DVec3::ZERO,
            home_rod_dir: [DVec3::Z; 3],
        };
        let mid_stroke = 0.5 * (geometry.stroke_min + geometry.stroke_max);
        let home = linear::sphere_intersection(&model, [mid_stroke; 3])
            .map_err(|reason| GeometryError::NoHomePose { mid_stroke, reason })?;
        model.home = home;
        model.home_rod_dir =
            std::array::from_fn(|leg| (home - model.sphere_centre(leg, mid_stroke)).normalize());
        Ok(model)
    }
}

/// A robot of either architecture with its per-leg vectors and home pose precomputed: what
/// every evaluation takes.
#[derive(Debug, Clone)]
pub enum Model {
    Linear(LinearModel),
    Rotary(RotaryModel),
}

impl From<LinearModel> for Model {
    fn from(model: LinearModel) -> Self {
        Model::Linear(model)
    }
}

impl From<RotaryModel> for Model {
    fn from(model: RotaryModel) -> Self {
        Model::Rotary(model)
    }
}

impl Model {
    /// The model of `geometry` (a [`Geometry`], or either architecture's own form),
    /// validated, with its home pose.
    pub fn new<G: Clone + Into<Geometry>>(geometry: &G) -> Result<Self, GeometryError> {
        Ok(match &geometry.clone().into() {
            Geometry::Linear(geometry) => Model::Linear(LinearModel::new(geometry)?),
            Geometry::Rotary(geometry) => Model::Rotary(RotaryModel::new(geometry)?),
        })
    }

    pub fn architecture(&self) -> Architecture {
        match self {
            Model::Linear(_) => Architecture::LinearDelta,
            Model::Rotary(_) => Architecture::RotaryDelta,
        }
    }

    /// The robot file this model was built from.
    pub fn geometry(&self) -> Geometry {
        match self {
            Model::Linear(model) => Geometry::Linear(model.geometry.clone()),
            Model::Rotary(model) => Geometry::Rotary(model.geometry.clone()),
        }
    }

    /// The robot's label.
    pub fn name(&self) -> &str {
        match self {
            Model::Linear(model) => &model.geometry.name,
            Model::Rotary(model) => &model.geometry.name,
        }
    }

    /// The linear delta's model, if it is one.
    pub fn linear(&self) -> Option<&LinearModel> {
        match self {
            Model::Linear(model) => Some(model),
            Model::Rotary(_) => None,
        }
    }

    /// The rotary delta's model, if it is one.
    pub fn rotary(&self) -> Option<&RotaryModel> {
        match self {
            Model::Linear(_) => None,
            Model::Rotary(model) => Some(model),
        }
    }

    /// The joint range in interface units (the stroke in mm, the arm angles in degrees).
    pub fn joint_range(&self) -> (f64, f64) {
        match self {
            Model::Linear(model) => model.stroke(),
            Model::Rotary(model) => (model.geometry.joint_min_deg, model.geometry.joint_max_deg),
        }
    }

    /// How far past [`Self::joint_range`] IK and FK still take a joint value, in interface
    /// units: [`crate::LIMIT_ROUNDOFF`] of the rod length in mm of travel, or of arc at a
    /// rotary arm's elbow in degrees.
    pub fn joint_roundoff(&self) -> f64 {
        match self {
            Model::Linear(model) => limit_roundoff_mm(model.geometry.rod_length),
            Model::Rotary(model) => (limit_roundoff_mm(model.geometry.rod_length)
                / model.geometry.upper_arm_length)
                .to_degrees(),
        }
    }

    /// The rod length (L_b on a rotary delta), mm.
    pub fn rod_length(&self) -> f64 {
        match self {
            Model::Linear(model) => model.geometry.rod_length,
            Model::Rotary(model) => model.geometry.rod_length,
        }
    }

    pub fn ball_joint_cone_deg(&self) -> Option<f64> {
        match self {
            Model::Linear(model) => model.geometry.ball_joint_cone_deg,
            Model::Rotary(model) => model.geometry.ball_joint_cone_deg,
        }
    }

    /// The platform position at home (mid-stroke, or every arm at mid-range).
    pub fn home(&self) -> Point {
        match self {
            Model::Linear(model) => model.home,
            Model::Rotary(model) => model.home,
        }
    }

    /// uᵢ: leg `leg`'s radial unit vector.
    pub fn radial(&self, leg: usize) -> DVec3 {
        match self {
            Model::Linear(model) => model.radial[leg],
            Model::Rotary(model) => model.radial[leg],
        }
    }

    /// The centre of leg `leg`'s rod sphere at joint value `q` (interface units): the
    /// platform centre lies a rod length from it.
    pub fn sphere_centre(&self, leg: usize, q: f64) -> DVec3 {
        match self {
            Model::Linear(model) => model.sphere_centre(leg, q),
            Model::Rotary(model) => model.sphere_centre(leg, q.to_radians()),
        }
    }

    /// ∂(sphere centre)/∂q at joint value `q`, mm per interface unit: the rail direction, or
    /// L_a·n̂ᵢ per degree. Its dot product with the rod is the leg's ρᵢ·bᵢ.
    pub fn joint_tangent(&self, leg: usize, q: f64) -> DVec3 {
        match self {
            Model::Linear(model) => model.rail[leg],
            Model::Rotary(model) => {
                let (_, normal) = model.arm_frame(leg, q.to_radians());
                model.geometry.upper_arm_length.to_radians() * normal
            }
        }
    }

    /// ∂²(sphere centre)/∂q² at joint value `q`, mm per interface unit²: 0 on a rail, the
    /// centripetal −L_a·âᵢ per degree² on an arm.
    pub fn joint_curvature(&self, leg: usize, q: f64) -> DVec3 {
        match self {
            Model::Linear(_) => DVec3::ZERO,
            Model::Rotary(model) => {
                let (along, _) = model.arm_frame(leg, q.to_radians());
                -model.geometry.upper_arm_length * 1f64.to_radians().powi(2) * along
            }
        }
    }

    /// Where joint value `q` lies against the joint range: `None` inside, `Some(Less)`
    /// below it, `Some(Greater)` above it (for the rotary delta, the nearer end around the
    /// circle, as the reason bits have it).
    pub fn joint_limit_side(&self, q: f64) -> Option<std::cmp::Ordering> {
        use std::cmp::Ordering;
        if self.joint_in_range(q) {
            return None;
        }
        let above = match self {
            Model::Linear(model) => q > model.stroke().1,
            Model::Rotary(model) => model.joint_offset(q.to_radians()) > 0.0,
        };
        Some(if above {
            Ordering::Greater
        } else {
            Ordering::Less
        })
    }

    /// The directions from which leg `leg`'s two ball-joint angles are measured at joint
    /// value `q`: the platform joint's (the home rod direction) and the carriage's or
    /// elbow's (the same on a linear delta; on a rotary one, carried with the arm).
    pub fn ball_joint_references(&self, leg: usize, q: f64) -> [DVec3; 2] {
        match self {
            Model::Linear(model) => [model.home_rod_dir[leg]; 2],
            Model::Rotary(model) => [
                model.home_rod_dir[leg],
                model.elbow_reference(leg, q.to_radians()),
            ],
        }
    }

    /// Whether joint value `q` (interface units) lies in the joint range (for the rotary
    /// delta around the circle: a range may end at ±180°).
    pub fn joint_in_range(&self, q: f64) -> bool {
        match self {
            Model::Linear(model) => {
                let (min, max) = model.stroke();
                q.is_finite() && (min..=max).contains(&q)
            }
            Model::Rotary(model) => {
                q.is_finite()
                    && model.joint_offset(q.to_radians()).abs() <= model.joint_half_range_rad
            }
        }
    }

    /// Leg `leg`'s IK root at `p` in interface units, before any limit, or `None` where it
    /// has none.
    pub fn leg_joint(&self, leg: usize, p: Point) -> Option<f64> {
        match self {
            Model::Linear(model) => linear::leg_root(model, leg, p).q,
            Model::Rotary(model) => {
                let root = rotary::leg_root(model, leg, p);
                (root.discriminant >= 0.0).then(|| root.q.to_degrees())
            }
        }
    }

    /// Leg `leg`'s IK discriminant at `p`, mm²: a real root where ≥ 0, a double root (a
    /// type-1 singularity) at 0.
    pub fn leg_discriminant(&self, leg: usize, p: Point) -> f64 {
        match self {
            Model::Linear(model) => linear::leg_root(model, leg, p).discriminant,
            Model::Rotary(model) => rotary::leg_root(model, leg, p).discriminant,
        }
    }

    /// The same model with its rods `factor` times as long, for probing how near a joint
    /// triple is to FK's boundary (its home pose is not recomputed).
    pub fn with_rods_scaled(&self, factor: f64) -> Model {
        let mut model = self.clone();
        match &mut model {
            Model::Linear(model) => model.geometry.rod_length *= factor,
            Model::Rotary(model) => model.geometry.rod_length *= factor,
        }
        model
    }

    /// The box [lo, hi] (mm) holding leg `leg`'s sphere centres over the whole joint range:
    /// a segment's two ends, or an arc's ends and the extremes of its circle it passes.
    pub fn sphere_centre_bounds(&self, leg: usize) -> (DVec3, DVec3) {
        let (min, max) = self.joint_range();
        let (a, b) = (self.sphere_centre(leg, min), self.sphere_centre(leg, max));
        let (mut lo, mut hi) = (a.min(b), a.max(b));
        if let Model::Rotary(model) = self {
            // The arm's circle reaches its extremes along uᵢ and z at q = 0°, ±90°, 180°.
            for extreme in [-90.0, 0.0, 90.0, 180.0] {
                if model.joint_offset(f64::to_radians(extreme)).abs() <= model.joint_half_range_rad
                {
                    let c = self.sphere_centre(leg, extreme);
                    (lo, hi) = (lo.min(c), hi.max(c));
                }
            }
        }
        (lo, hi)
    }
}

/// The evaluation contract: IK, limits, Jacobian metrics and ball-joint angle at `p`.
pub fn evaluate(model: &Model, p: Point) -> Sample {
    match model {
        Model::Linear(model) => linear::evaluate(model, p),
        Model::Rotary(model) => rotary_metrics::evaluate(model, p),
    }
}

/// The evaluation contract at each point of a batch, as `needs` asks, into `out`: lane `i`
/// is [`evaluate`] at point `i` (the fields `needs` leaves out aside). The rotary delta's is
/// the one-lane case lane by lane, with every field.
pub fn evaluate_lanes<const N: usize>(
    model: &Model,
    points: &LanePoints<N>,
    needs: LaneNeeds,
    out: &mut LaneSamples<N>,
) {
    evaluate_lanes_in(model, points, needs, out, &mut LaneWork::default())
}

/// [`evaluate_lanes`] with the batch's working lanes in `work`, which a caller evaluating
/// batch after batch keeps, so that no batch zeroes them first.
pub fn evaluate_lanes_in<const N: usize>(
    model: &Model,
    points: &LanePoints<N>,
    needs: LaneNeeds,
    out: &mut LaneSamples<N>,
    work: &mut LaneWork<N>,
) {
    match model {
        Model::Linear(model) => linear_lanes::evaluate_lanes(model, points, needs, out, work),
        Model::Rotary(model) => {
            out.clear();
            for lane in 0..points.len {
                let p = DVec3::new(points.x[lane], points.y[lane], points.z[lane]);
                out.set_sample(lane, &rotary_metrics::evaluate(model, p));
            }
        }
    }
}

/// True when a bound proves that every point of the box [lo, hi] (mm) fails some leg's root
/// or stroke (not counting a ball-joint cone), so that [`evaluate`] finds none of them
/// reachable and a robot without a cone gives them no reason bit but those: the summary
/// kernels' box test, per architecture (a rotary delta's proves only a leg with no root).
pub fn box_fails_a_leg(model: &Model, lo: Point, hi: Point) -> bool {
    match model {
        Model::Linear(model) => (0..3).any(|leg| linear_lanes::box_fails_leg(model, leg, lo, hi)),
        Model::Rotary(model) => (0..3).any(|leg| rotary_bounds::box_fails_leg(model, leg, lo, hi)),
    }
}

/// Inverse kinematics with every limit checked; the first failing leg is reported. A point
/// with a coordinate that is not finite or beyond [`MAX_LENGTH_MM`] is refused first.
pub fn ik(model: &Model, p: Point) -> Result<Joints, IkError> {
    if !p.to_array().iter().all(|c| c.abs() <= MAX_LENGTH_MM) {
        return Err(IkError {
            leg: 0,
            failure: IkFailure::PointOutOfRange {
                x: p.x,
                y: p.y,
                z: p.z,
                limit_mm: MAX_LENGTH_MM,
            },
        });
    }
    match model {
        Model::Linear(model) => linear::ik(model, p),
        Model::Rotary(model) => rotary_ik::ik_deg(model, p).map_err(IkError::from),
    }
}

/// Forward kinematics: joint values finite and inside the limits, and the platform on IK's
/// branch, so that `ik(fk(q)) = q` wherever `fk` succeeds.
pub fn fk(model: &Model, q: Joints) -> Result<Point, FkError> {
    match model {
        Model::Linear(model) => linear::fk(model, q),
        Model::Rotary(model) => rotary_fk::fk_deg(model, q).map_err(FkError::from),
    }
}

/// FK's raw intersection (the root FK takes), without its limit and branch checks.
pub fn sphere_intersection(model: &Model, q: Joints) -> Result<Point, FkError> {
    match model {
        Model::Linear(model) => linear::sphere_intersection(model, q),
        Model::Rotary(model) => {
            rotary::sphere_intersection(model, q.map(f64::to_radians)).map_err(FkError::from)
        }
    }
}

/// J = dq/dp at `p` with joints `q`, in interface units: row i is ∂qᵢ/∂p (mm/mm, or
/// degrees per mm).
pub fn jacobian(model: &Model, p: Point, q: Joints) -> [DVec3; 3] {
    match model {
        Model::Linear(model) => linear::jacobian(model, p, q),
        Model::Rotary(model) => rotary::jacobian(model, p, q.map(f64::to_radians))
            .map(|row| row * 180.0 / std::f64::consts::PI),
    }
}
