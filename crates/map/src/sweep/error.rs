//! What a sweep can fail with. Every variant names the field, the value and what is accepted;
//! a key or value taken from the spec is quoted as a short excerpt, however long it is.

use thiserror::Error;

use crate::{MapError, WriteError};
use deltaspace_model::{excerpt, GeometryError, EXCERPT_CHARS};

/// The characters of a key (a parameter or field name) a message quotes: every real one fits.
const KEY_CHARS: usize = 40;

#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SweepError {
    #[error("cannot read {path}: {message}")]
    Read { path: String, message: String },
    #[error("cannot write {path}: {message}")]
    Write { path: String, message: String },
    #[error("sweep spec {origin}: {message}")]
    Parse { origin: String, message: String },
    #[error("sweep spec: base robot: {0}")]
    Robot(GeometryError),
    #[error(
        "[params] {}: not a geometry field that can be swept; accepted: {accepted}",
        excerpt(.name, KEY_CHARS)
    )]
    UnknownParam { name: String, accepted: String },
    #[error("[params] {}: {message}", excerpt(.name, KEY_CHARS))]
    BadParam { name: String, message: String },
    #[error("[params] is empty: give at least one parameter, e.g. rod_length = [380, 400, 420]")]
    NoParams,
    #[error(
        "the spec has {count} designs (the product of the [params] value counts: {counts}), \
         over --max-designs {limit}; narrow the ranges or raise --max-designs"
    )]
    TooManyDesigns {
        count: u128,
        counts: String,
        limit: u64,
    },
    #[error(
        "{role} {}: not a summary field; accepted: {accepted}",
        excerpt(.field, KEY_CHARS)
    )]
    UnknownField {
        role: &'static str,
        field: String,
        accepted: String,
    },
    #[error("{role} {field}: needs `cylinder_diameter` (mm) at the top of the spec")]
    NeedsDiameter { role: &'static str, field: String },
    #[error(
        "{role} {field}: a dynamics field; needs `accel_mm_s2` (mm/s², the bound on the \
         acceleration's magnitude) at the top of the spec, and [masses] in the base robot"
    )]
    NeedsAccel { role: &'static str, field: String },
    #[error(
        "{role} {field}: the largest acceleration an effort limit allows; needs \
         [actuators] force_max_n in the base robot"
    )]
    NeedsForceLimit { role: &'static str, field: String },
    /// `accel_mm_s2` or `payload_kg` refused, or a base robot without `[masses]`.
    #[error("sweep spec: {message}")]
    Dynamics { message: String },
    #[error("[objective]: {message}; accepted: maximise = \"FIELD\" or minimise = \"FIELD\", optionally then_maximise / then_minimise = \"FIELD\" to break ties")]
    BadObjective { message: String },
    #[error("[constraints] {} = {}: accepted \"OP NUMBER\" with OP one of >=, >, <=, <, e.g. \">= 0.2\" (or a list of such)", excerpt(.field, KEY_CHARS), excerpt(.text, EXCERPT_CHARS))]
    BadConstraint { field: String, text: String },
    #[error("{field} = {value}: accepted {accepted}")]
    BadValue {
        field: &'static str,
        value: f64,
        accepted: &'static str,
    },
    #[error("--shard {}: {message}; accepted K/N with 1 <= K <= N, e.g. --shard 2/8", excerpt(.text, EXCERPT_CHARS))]
    BadShard { text: String, message: String },
    #[error("{dir}: {message}; rerun with --restart to discard the earlier results")]
    Resume { dir: String, message: String },
    #[error("sweep-merge: {message}")]
    Merge { message: String },
    #[error(transparent)]
    Map(#[from] MapError),
}

impl From<deltaspace_model::GridError> for SweepError {
    fn from(err: deltaspace_model::GridError) -> Self {
        SweepError::Map(MapError::Grid(err))
    }
}

impl SweepError {
    pub fn write(path: &std::path::Path, err: impl std::fmt::Display) -> Self {
        SweepError::Write {
            path: path.display().to_string(),
            message: err.to_string(),
        }
    }

    /// An error of [`crate::write_atomic`] (it only fails on I/O), for `path`.
    pub fn from_output(_path: &std::path::Path, err: WriteError) -> Self {
        SweepError::Write {
            path: err.path,
            message: err.message,
        }
    }
}
