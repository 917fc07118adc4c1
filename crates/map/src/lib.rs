//! deltaspace's map layer (DESIGN §4, layer 2): the evaluation contract that the CPU and the
//! GPU share (the per-sample record and the per-layer reductions), the `Evaluator` trait and
//! the f64 CPU evaluator, the slab loop, summaries, GPU-vs-CPU comparison, round trips, joint
//! maps, sweeps, trajectories, exports and the map folder. No GPU, no command line.

mod backend;
mod compare;
pub mod contract;
mod cpu;
mod errors;
mod evaluator;
pub mod export;
pub mod figures;
mod folder;
pub mod font;
pub mod jobs;
pub mod jointmap;
mod output;
mod progress;
mod robot_file;
mod roundtrip;
mod summary;
pub mod sweep;
pub mod trajectory;
mod workspace;

pub use backend::{choose, Accelerator, Backend, Chosen, Device};
pub use compare::{
    check_grid, compare_slab, in_boundary_band, CheckReport, Tolerances, MODE_MARGIN,
};
pub use contract::{LayerStats, MapArrays, SampleRecord};
pub use cpu::CpuEvaluator;
pub use errors::{Error, GpuError, MapError};
pub use evaluator::{Evaluator, Slab, SlabSink, Thresholds};
pub use folder::{load as load_map_folder, write as write_map_folder, SavedMap};
pub use output::{remove_stale_partials, write_atomic, write_bytes_atomic};
pub use progress::{NoProgress, Progress};
pub use robot_file::resolve_robot;
pub use roundtrip::{round_trip, ErrorStats, RoundTrip};
pub use summary::{
    cylinder_at_diameter, disc_radius, largest_cylinder, peak_rss_mib, reduce, Cylinder,
    CylinderAtDiameter, Reductions, Summary,
};
pub use workspace::{
    check_memory, compute_map, MapOptions, WorkspaceMap, FULL_MAP_BYTES_PER_SAMPLE,
};
