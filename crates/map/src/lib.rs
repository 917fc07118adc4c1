//! deltaspace's map layer (DESIGN §4, layer 2): the evaluation contract that the CPU and the
//! GPU share (the per-sample record and the per-layer reductions), the `Evaluator` trait and
//! the f64 CPU evaluator, the slab loop, summaries, GPU-vs-CPU comparison, round trips, joint
//! maps, sweeps, trajectories, exports and the map folder. No GPU, no command line.

pub mod area;
mod backend;
mod compare;
pub mod contract;
mod cpu;
mod cpu_band;
mod errors;
mod evaluator;
pub mod export;
pub mod figures;
pub mod firmware;
mod folder;
pub mod font;
pub mod input;
pub mod jobs;
pub mod jointmap;
pub mod mesh;
mod output;
mod phases;
mod placed;
mod progress;
mod robot_file;
mod roundtrip;
pub mod simulation;
mod stream;
mod summary;
mod swap;
pub mod sweep;
pub mod trajectory;
mod workspace;

pub use backend::{choose, Accelerator, Backend, Chosen, Device};
pub use compare::{
    check_grid, compare_slab, in_boundary_band, CheckReport, Tolerances, MODE_MARGIN,
};
pub use contract::{LayerStats, MapArrays, Thresholds};
pub use cpu::{CpuEvaluator, CPU_TILE_SAMPLES};
pub use errors::{GpuError, MapError};
pub use evaluator::EvaluatorMemory;
pub use evaluator::{
    sample_words, Evaluator, LayersOnly, Slab, SlabColumns, SlabOutput, SlabRecords,
    MAP_SAMPLE_BYTES,
};
pub use folder::write_summary as write_map_summary;
pub use folder::{
    grid_frame, load as load_map_folder, load_summary as load_map_summary,
    write as write_map_folder, SavedMap,
};
pub use folder::{owns as map_folder_owns, FIGURES as MAP_FIGURES};
pub use output::{
    remove_stale_partials, write_atomic, write_bytes_atomic, FileSetShare, JoinedFileSet,
    WriteError,
};
pub use phases::{PhaseClock, PhaseTime};
pub use progress::{NoProgress, Progress};
pub use robot_file::{resolve_model, resolve_robot};
pub use roundtrip::{round_trip, ErrorStats, RoundTrip};
pub use summary::{clipped_faces, RunStats, FACES};
pub use summary::{
    cylinder_at_diameter, disc_radius, largest_cylinder, peak_rss_mib, reduce, Cylinder,
    CylinderAtDiameter, DynamicsSummary, Reductions, Summary,
};
pub use swap::{lock_folder, FolderLock, InsideFolder, LockMode, MapFolder, Staging, MARKER};
pub use workspace::{
    bytes_per_sample, check_memory, compute_map, compute_map_into, MapOptions, WorkspaceMap,
    DYNAMICS_BYTES_PER_SAMPLE, FULL_MAP_BYTES_PER_SAMPLE,
};
pub use workspace::{current_rss_bytes, MemoryEstimate};

use deltaspace_model::{DynamicsError, FkError, GeometryError, GridError, IkError};
use thiserror::Error;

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
    #[error("{0}")]
    Dynamics(#[from] DynamicsError),
    /// The dynamics read the robot's `[masses]`, and its file has none.
    #[error(
        "robot {robot} has no [masses] block, which the dynamics need: add one with {fields} \
         (payload_kg optional) to its robot file (`deltaspace robots {example}` prints a \
         robot file with [masses] to start from)"
    )]
    NoMasses {
        robot: String,
        fields: &'static str,
        /// A preset of the robot's architecture that has `[masses]`.
        example: &'static str,
    },
    #[error(transparent)]
    Trajectory(#[from] trajectory::TrajectoryError),
    #[error(transparent)]
    Sweep(#[from] sweep::SweepError),
    #[error("{path}: {message}")]
    Io { path: String, message: String },
    #[error("{origin}: {message}")]
    Input { origin: String, message: String },
    /// Another run holds the lock of the folder `dir` (see `swap`'s rules).
    #[error("another deltaspace run is writing {dir}")]
    Busy { dir: String },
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

impl From<WriteError> for Error {
    fn from(err: WriteError) -> Self {
        Error::Io {
            path: err.path,
            message: err.message,
        }
    }
}
