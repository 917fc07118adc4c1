//! GPU compute with wgpu: a headless context, the WGSL sources and the map evaluator.

pub mod ceiling;
pub mod context;
mod dispatch;
pub mod forward;
pub mod params;
pub mod shaders;
pub mod sweep;
pub mod workspace;

pub use context::{list_adapters, AdapterSummary, GpuContext};
pub use workspace::GpuEvaluator;
