//! What a waypoint file or a plan can fail with. Every variant names the field (or the
//! segment) and, where there is one, the value and the accepted range. A value or key taken
//! from the file is quoted as a short excerpt, however long it is.

use deltaspace_model::{excerpt, IkError, EXCERPT_CHARS};

/// Errors of waypoint files and planning.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TrajectoryError {
    #[error("cannot read waypoint file {path}: {message}")]
    Read { path: String, message: String },
    #[error("waypoint file {origin}: {message}")]
    Parse { origin: String, message: String },
    #[error("{origin}: missing field `{field}`: {expected}")]
    MissingField {
        origin: String,
        field: String,
        expected: String,
    },
    #[error(
        "{origin}: `{field}` has the wrong type: expected {expected}, found {}",
        excerpt(.found, 2 * EXCERPT_CHARS)
    )]
    WrongType {
        origin: String,
        field: String,
        expected: String,
        found: String,
    },
    #[error(
        "{origin}: unknown field `{}` (accepted: {accepted})",
        excerpt(.field, 40)
    )]
    UnknownField {
        origin: String,
        field: String,
        accepted: String,
    },
    #[error("{origin}: `{field}` = {value} is out of range: accepted {accepted}")]
    OutOfRange {
        origin: String,
        field: String,
        value: f64,
        accepted: String,
    },
    #[error(
        "{origin}: `{field}` = \"{}\" is not one of {accepted}",
        excerpt(.value, EXCERPT_CHARS)
    )]
    UnknownChoice {
        origin: String,
        field: String,
        value: String,
        accepted: String,
    },
    #[error("{origin}: `points` holds {count} point(s); a trajectory needs at least 2")]
    TooFewPoints { origin: String, count: usize },
    #[error(
        "{origin}: `segments` holds {count} table(s), but {points} points make {expected} \
         segments (one [[segments]] table per segment, or none)"
    )]
    SegmentCount {
        origin: String,
        count: usize,
        points: usize,
        expected: usize,
    },
    #[error("{origin}: `{field}`: {message}")]
    Conflict {
        origin: String,
        field: String,
        message: String,
    },
    /// The seed's `trajectory_gen` on a segment where no axis moves: Ta = T = 0, and its
    /// `displacement / (Ta·(T − Ta))` is 0/0 (NaN in MATLAB).
    #[error(
        "segment {segment}: no axis moves, and the seed's trajectory_gen divides 0/0 here \
         (accelerate time = total time = 0, so its v = d/(T − Ta) is NaN); use \
         planner = \"trapezoid\" (a zero-length segment takes no time) or a `dwell`"
    )]
    SeedZeroLength { segment: usize },
    #[error(
        "points[{index}] = ({x}, {y}, {z}) mm (offset applied) is unreachable: {error}; \
         a joint move needs joint values at both of its ends",
        x = point[0], y = point[1], z = point[2]
    )]
    WaypointUnreachable {
        index: usize,
        point: [f64; 3],
        error: IkError,
    },
    #[error(
        "the planned trajectory lasts {duration:.3} s, more than the {limit_s:.0} s that \
         {samples} samples cover at the coarsest --dt ({dt} s): raise v_max or a_max (or \
         j_max), or shorten the dwells, in the waypoint file"
    )]
    TooLong {
        duration: f64,
        limit_s: f64,
        samples: usize,
        dt: f64,
    },
    #[error(
        "segment {segment}'s ramps last {ramp_s:.3e} s, so --dt must be at most {dt_max:.3e} s \
         ({ramp_samples} samples a ramp, to see its speed and acceleration peaks), and the \
         {duration:.3} s trajectory then needs more than {samples} samples: lower v_max or \
         raise a_max (or j_max) for that segment, or split the trajectory, in the waypoint file"
    )]
    RampTooShort {
        /// The samples a ramp must hold.
        ramp_samples: f64,
        segment: usize,
        ramp_s: f64,
        dt_max: f64,
        duration: f64,
        samples: usize,
    },
    #[error("{option} = {value} is out of range: accepted {accepted}")]
    BadOption {
        option: String,
        value: f64,
        accepted: String,
    },
}
