//! One function per command: what the command line calls, after parsing and before printing.
//! Each validates its request before any work and returns what the command prints.

mod batch;
mod check;
mod demo;
mod forces;
mod jointmap;
mod map;
mod render;
mod sweep;
mod traj;

pub use batch::{run_batch, BatchCounts, BatchSpec, RowFn};
pub use check::{run_check, CheckOutcome, CheckRequest, FkCheck};
pub use demo::{run_demo, DemoRequest, GALLERY_METRICS};
pub use forces::{
    effort_columns, map_dynamics, run_forces, run_forces_batch, Dynamics, ForcesRequest,
    PayloadSource, FORCES_INPUT_COLUMNS, PAYLOAD_COLUMN,
};
pub use jointmap::{run_jointmap, JointMapOutcome, JointMapRequest, JointSpacing};
pub use map::{run_map, validate_thresholds, MapOutcome, MapRequest};
use render::renderer;
pub use render::{draw_pose, render_folder, PoseOutcome};
pub use sweep::{run_merge, run_sweep, MergeOutcome, SweepOutcome, SweepRequest};
pub use traj::{file_safe, run_traj, TrajOutcome, TrajRequest};
