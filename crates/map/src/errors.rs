//! The map layer's errors. Each names the parameter (by its field name, never a command-line
//! flag: the CLI maps those), the value and the accepted range.

use thiserror::Error;

use deltaspace_model::{FkError, GeometryError, GridError, IkError};

/// A map that cannot be computed as asked.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum MapError {
    #[error(transparent)]
    Grid(#[from] GridError),
    #[error(
        "a full map of {samples} samples needs about {needed_mib} MiB of host memory, over the \
         {limit_mib} MiB limit; make a summary-only map (per-layer reductions only), use a \
         coarser step or a smaller box"
    )]
    TooLargeForMemory {
        samples: u64,
        needed_mib: u64,
        limit_mib: u64,
    },
    /// A parameter of a map, a check or a joint map outside its accepted range.
    #[error("{parameter} = {value}: accepted {accepted}")]
    BadParameter {
        parameter: &'static str,
        value: String,
        accepted: String,
    },
    #[error(transparent)]
    Gpu(#[from] GpuError),
}

impl MapError {
    pub fn bad_parameter(
        parameter: &'static str,
        value: impl std::fmt::Display,
        accepted: impl std::fmt::Display,
    ) -> Self {
        MapError::BadParameter {
            parameter,
            value: value.to_string(),
            accepted: accepted.to_string(),
        }
    }
}

/// The accelerator could not be used (its layer reports its failures in these terms).
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum GpuError {
    #[error("no GPU adapter{requested} (adapters found: {available}); install a Vulkan/GL driver such as Mesa's (mesa-vulkan-drivers), or use the CPU backend")]
    NoAdapter {
        requested: String,
        available: String,
    },
    #[error("the adapter {adapter} refused a device: {message}")]
    RequestDevice { adapter: String, message: String },
    #[error("the GPU device was lost or failed: {message}")]
    DeviceLost { message: String },
    /// The device refused a command (a validation or out-of-memory error): a bug, or a grid
    /// or buffer beyond what the adapter allows.
    #[error("the GPU refused a command: {message}")]
    Rejected { message: String },
    #[error("reading GPU results back failed: {message}")]
    Readback { message: String },
}

/// Everything the library's operations can fail with.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum Error {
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
    #[error(transparent)]
    Sweep(#[from] crate::sweep::SweepError),
    #[error("{path}: {message}")]
    Io { path: String, message: String },
    #[error("{origin}: {message}")]
    Input { origin: String, message: String },
}

impl From<GridError> for Error {
    fn from(err: GridError) -> Self {
        Error::Map(MapError::Grid(err))
    }
}

impl From<GpuError> for Error {
    fn from(err: GpuError) -> Self {
        Error::Map(MapError::Gpu(err))
    }
}

impl Error {
    pub fn io(path: impl std::fmt::Display, err: impl std::fmt::Display) -> Self {
        Error::Io {
            path: path.to_string(),
            message: err.to_string(),
        }
    }

    pub fn input(origin: impl std::fmt::Display, message: impl std::fmt::Display) -> Self {
        Error::Input {
            origin: origin.to_string(),
            message: message.to_string(),
        }
    }
}
