//! The model layer's errors. Each carries the field or leg, the value and the accepted
//! range, so that a message alone tells a user what to change.

use thiserror::Error;

use crate::rotary_errors::{RotaryFkError, RotaryIkError, RotaryIkFailure};

/// A robot description that cannot be used.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum GeometryError {
    /// A robot's name is a label printed in reports: short, printable.
    #[error("name = {name:?}: accepted a label of at most {max_chars} characters without control characters")]
    BadName { name: String, max_chars: usize },
    #[error("{field} = {value} is out of range: accepted {accepted}")]
    OutOfRange {
        field: String,
        value: f64,
        accepted: String,
    },
    #[error(
        "azimuths_deg: leg {first} ({first_deg}°) and leg {second} ({second_deg}°) are the same \
         azimuth; the three legs need distinct azimuths"
    )]
    RepeatedAzimuth {
        first: usize,
        second: usize,
        first_deg: f64,
        second_deg: f64,
    },
    #[error(
        "stroke_min = {stroke_min} must be < stroke_max = {stroke_max} (an empty stroke reaches nothing)"
    )]
    EmptyStroke { stroke_min: f64, stroke_max: f64 },
    #[error("robot file {origin}: {message}")]
    Parse { origin: String, message: String },
    /// A robot file that reads but holds a value out of range (or no robot that assembles):
    /// the check's error, with the file it is in.
    #[error("robot file {path}: {error}")]
    InFile {
        path: String,
        error: Box<GeometryError>,
    },
    #[error("cannot read robot file {path}: {message}")]
    Read { path: String, message: String },
    #[error("robot {spec}: neither a preset nor an existing file (presets: {presets})")]
    UnknownRobot { spec: String, presets: String },
    #[error(
        "the robot cannot be assembled at its home pose (every carriage at mid-stroke, \
         {mid_stroke} mm): {reason}"
    )]
    NoHomePose { mid_stroke: f64, reason: FkError },
}

/// Why a leg cannot reach a point. Exhaustive on purpose: a new reason must be handled by
/// every caller that explains failures.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum IkFailure {
    #[error(
        "no real solution: the rod cannot reach the rail (discriminant {discriminant:.6} mm² < 0)"
    )]
    NoRealSolution { discriminant: f64 },
    #[error("carriage travel {q:.6} mm is below stroke_min = {stroke_min} mm")]
    BelowStroke { q: f64, stroke_min: f64 },
    #[error("carriage travel {q:.6} mm is above stroke_max = {stroke_max} mm")]
    AboveStroke { q: f64, stroke_max: f64 },
    #[error("ball-joint angle {angle_deg:.6}° exceeds ball_joint_cone_deg = {limit_deg}°")]
    BallJointCone { angle_deg: f64, limit_deg: f64 },
    /// The point itself, before any leg: a coordinate not finite or beyond `limit_mm`.
    #[error(
        "the point ({x:?}, {y:?}, {z:?}) mm is out of range: accepted finite coordinates with \
         |x|, |y|, |z| <= {limit_mm:e} mm"
    )]
    PointOutOfRange {
        x: f64,
        y: f64,
        z: f64,
        limit_mm: f64,
    },
    /// A rotary delta's reason, in its own words and units (arm angles in degrees).
    #[error(transparent)]
    Rotary(RotaryIkFailure),
}

/// Inverse kinematics failed for one leg (the first failing leg, 1-based), or for the point
/// itself (`leg` 0, [`IkFailure::PointOutOfRange`]).
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub struct IkError {
    pub leg: usize,
    pub failure: IkFailure,
}

impl std::fmt::Display for IkError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match (self.leg, self.failure) {
            (_, IkFailure::PointOutOfRange { .. }) | (0, _) => write!(f, "{}", self.failure),
            (leg, failure) => write!(f, "leg {leg}: {failure}"),
        }
    }
}

/// Forward kinematics has no platform position for these joint values (exhaustive, like
/// [`IkFailure`]).
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum FkError {
    #[error(
        "the three rod spheres do not meet (height² = {height_squared:.6} mm² < 0): \
         the carriages are too far apart for rod_length"
    )]
    NoIntersection { height_squared: f64 },
    #[error("degenerate sphere centres ({what}); FK has no unique solution")]
    Degenerate { what: &'static str },
    #[error(
        "leg {leg}: the platform this would give has its rod pointing back up the rail \
         (ρ·w = {rod_dot_rail:.6} mm < 0), the other IK branch, which the robot cannot reach"
    )]
    OtherBranch { leg: usize, rod_dot_rail: f64 },
    #[error("joint value q{leg} = {value} is not finite")]
    NotFinite { leg: usize, value: f64 },
    #[error(
        "joint value q{leg} = {value} mm is outside the stroke [{stroke_min}, {stroke_max}] mm"
    )]
    OutsideStroke {
        leg: usize,
        value: f64,
        stroke_min: f64,
        stroke_max: f64,
    },
    /// A rotary delta's reason, in its own words and units.
    #[error(transparent)]
    Rotary(RotaryFkError),
}

/// The inverse dynamics has no answer for this state.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum DynamicsError {
    #[error(
        "{field} = {value} is out of range: accepted a finite value with |{field}| <= {limit:e}"
    )]
    StateOutOfRange {
        field: String,
        value: f64,
        limit: f64,
    },
    #[error("the point is not reachable: {0}")]
    Unreachable(IkError),
    #[error(
        "leg {leg}: its rod is perpendicular to its rail (t1 = {t1:.3e}), a type-1 singularity \
         where the carriage cannot move the platform along the rod"
    )]
    TypeOne { leg: usize, t1: f64 },
    #[error(
        "the three rods are coplanar (t2 = {t2:.3e}), a type-2 singularity where they cannot \
         hold the platform"
    )]
    TypeTwo { t2: f64 },
    #[error("{0}")]
    Masses(GeometryError),
    /// Something of the dynamics (`what`) that this architecture does not have.
    #[error("{what} of a {architecture} robot is not built")]
    Architecture {
        what: &'static str,
        architecture: &'static str,
    },
}

/// A sample grid that cannot be laid out.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum GridError {
    #[error("step = {step}: accepted a grid step in (0, 1e6] mm")]
    BadStep { step: f64 },
    #[error("box: {axis} range [{low}, {high}] is empty, inverted or too large; accepted: {axis}0 < {axis}1 within ±1e6 mm")]
    BadBox {
        axis: &'static str,
        low: f64,
        high: f64,
    },
    #[error(
        "step = {step} mm gives {} {what} over this box, more than the limit of {limit}: \
         accepted a step of at least {min_step:.4e} mm for this box (or a smaller box)",
        count_text(*count)
    )]
    TooManySamples {
        what: &'static str,
        /// A float: the count asked for can be far beyond any integer type.
        count: f64,
        limit: u64,
        step: f64,
        /// The smallest step that keeps this count within `limit` (rounded up).
        min_step: f64,
    },
}

/// A count, exact up to 10¹⁵, else as 5.0e302 (or beyond what a float holds).
fn count_text(count: f64) -> String {
    if count < 1e15 {
        format!("{count:.0}")
    } else if count.is_finite() {
        format!("{count:.1e}")
    } else {
        format!("more than {:.1e}", f64::MAX)
    }
}

impl From<RotaryIkError> for IkError {
    fn from(err: RotaryIkError) -> Self {
        IkError {
            leg: err.leg,
            failure: IkFailure::Rotary(err.failure),
        }
    }
}

impl From<RotaryFkError> for FkError {
    fn from(err: RotaryFkError) -> Self {
        FkError::Rotary(err)
    }
}
