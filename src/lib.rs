//! deltaspace: workspace maps of delta parallel robots, evaluated on the GPU (WGSL) and
//! checked against an f64 CPU reference. See DESIGN.md for the model and the contract.

pub mod bench;
pub mod cli;
pub mod commands;
pub mod errors;
pub mod export;
pub mod geometry;
pub mod gpu;
pub mod grid;
pub mod jointmap;
pub mod kinematics;
pub mod linalg;
pub mod output;
pub mod render;
pub mod sweep;
pub mod trajectory;
pub mod workspace;

pub use errors::{CommandError, FkError, GeometryError, GpuError, IkError, IkFailure, MapError};
pub use geometry::{Architecture, Geometry};
pub use kinematics::{evaluate, fk, ik, jacobian, Joints, Model, Point, Sample};
