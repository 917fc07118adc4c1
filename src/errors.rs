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
        "the robot cannot be assembled at its home pose (every carriage at mid-stroke, \
         {mid_stroke} mm): {reason}; its workspace is empty there — is rod_length too short?"
    )]
    NoHomePose { mid_stroke: f64, reason: FkError },
}

/// Why a leg cannot reach a point.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
#[non_exhaustive]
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
}

/// A map that cannot be computed as asked.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum MapError {
    #[error("--step {step}: the grid step must be a finite length > 0 mm")]
    BadStep { step: f64 },
    #[error("--box: {axis} range [{low}, {high}] is empty or inverted; accepted: finite {axis}0 < {axis}1 (mm)")]
    BadBox {
        axis: &'static str,
        low: f64,
        high: f64,
    },
    #[error(
        "{count} {what} exceeds the limit of {limit}; use a coarser --step or a smaller --box"
    )]
    TooManySamples {
        what: &'static str,
        count: u64,
        limit: u64,
    },
    #[error(
        "a full map of {samples} samples needs about {needed_mib} MiB of host memory, over the \
         {limit_mib} MiB limit; use --summary-only (per-layer reductions only), a coarser --step \
         or a smaller --box"
    )]
    TooLargeForMemory {
        samples: u64,
        needed_mib: u64,
        limit_mib: u64,
    },
    #[error("{message}")]
    BadJointGrid { message: String },
    #[error("--cylinder-diameter {value}: accepted a finite diameter > 0 mm")]
    BadDiameter { value: f64 },
    #[error("--{name} {value}: accepted {accepted}")]
    BadThreshold {
        name: &'static str,
        value: f64,
        accepted: &'static str,
    },
    #[error(transparent)]
    Gpu(#[from] GpuError),
}

/// The GPU could not be used.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum GpuError {
    #[error("no GPU adapter{requested} (adapters found: {available}); use --backend cpu, or install a Vulkan/GL driver such as Mesa's (mesa-vulkan-drivers)")]
    NoAdapter {
        requested: String,
        available: String,
    },
    #[error("the adapter {adapter} refused a device: {message}")]
    RequestDevice { adapter: String, message: String },
    #[error("the GPU device was lost or failed: {message}")]
    DeviceLost { message: String },
    /// wgpu refused a command (a validation or out-of-memory error): a bug, or a grid or
    /// buffer beyond what the adapter allows.
    #[error("the GPU refused a command: {message}")]
    Rejected { message: String },
    #[error("reading GPU results back failed: {message}")]
    Readback { message: String },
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
    #[error(transparent)]
    Map(#[from] MapError),
    #[error(transparent)]
    Trajectory(#[from] crate::trajectory::TrajectoryError),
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
