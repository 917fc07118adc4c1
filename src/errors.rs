//! Every error the library returns. Each carries the field or leg, the value and the
//! accepted range, so that a message alone tells a user what to change.

use thiserror::Error;

/// A robot description that cannot be used.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum GeometryError {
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
    #[error("cannot read robot file {path}: {message}")]
    Read { path: String, message: String },
    #[error("--robot {spec}: neither a preset nor an existing file (presets: {presets})")]
    UnknownRobot { spec: String, presets: String },
    #[error(
        "the robot has no home pose: FK at mid-stroke ({mid_stroke} mm on every rail) fails: {reason}"
    )]
    NoHomePose { mid_stroke: f64, reason: FkError },
}

/// Why a leg cannot reach a point.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
#[non_exhaustive]
pub enum IkFailure {
    #[error("no real solution: the rod cannot reach the rail (discriminant {discriminant:.6} mm² < 0)")]
    NoRealSolution { discriminant: f64 },
    #[error("carriage travel {q:.6} mm is below stroke_min = {stroke_min} mm")]
    BelowStroke { q: f64, stroke_min: f64 },
    #[error("carriage travel {q:.6} mm is above stroke_max = {stroke_max} mm")]
    AboveStroke { q: f64, stroke_max: f64 },
    #[error("ball-joint angle {angle_deg:.6}° exceeds ball_joint_cone_deg = {limit_deg}°")]
    BallJointCone { angle_deg: f64, limit_deg: f64 },
}

/// Inverse kinematics failed for one leg (the first failing leg, 1-based).
#[derive(Debug, Clone, Copy, PartialEq, Error)]
#[error("leg {leg}: {failure}")]
pub struct IkError {
    pub leg: usize,
    pub failure: IkFailure,
}

/// Forward kinematics has no platform position for these joint values.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
#[non_exhaustive]
pub enum FkError {
    #[error(
        "the three rod spheres do not meet (height² = {height_squared:.6} mm² < 0): \
         the carriages are too far apart for rod_length"
    )]
    NoIntersection { height_squared: f64 },
    #[error("degenerate sphere centres ({what}); FK has no unique solution")]
    Degenerate { what: &'static str },
    #[error("joint value q{leg} = {value} is not finite")]
    NotFinite { leg: usize, value: f64 },
    #[error("joint value q{leg} = {value} mm is outside the stroke [{stroke_min}, {stroke_max}] mm")]
    OutsideStroke {
        leg: usize,
        value: f64,
        stroke_min: f64,
        stroke_max: f64,
    },
}

/// What a CLI command can fail with; `main.rs` prints it and exits with [`CommandError::exit_code`].
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum CommandError {
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    #[error("{0}")]
    Ik(#[from] IkError),
    #[error("{0}")]
    Fk(#[from] FkError),
    #[error("{path}: {message}")]
    Io { path: String, message: String },
    #[error("{origin}: {message}")]
    Input { origin: String, message: String },
}

impl CommandError {
    pub fn io(path: impl std::fmt::Display, err: impl std::fmt::Display) -> Self {
        CommandError::Io {
            path: path.to_string(),
            message: err.to_string(),
        }
    }

    pub fn input(origin: impl std::fmt::Display, message: impl std::fmt::Display) -> Self {
        CommandError::Input {
            origin: origin.to_string(),
            message: message.to_string(),
        }
    }

    /// 1 for every failure; clap's usage errors exit with 2 and a partial batch with 3.
    pub fn exit_code(&self) -> u8 {
        1
    }
}
