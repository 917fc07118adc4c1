//! deltaspace's GPU layer (DESIGN §4, layer 3): a headless wgpu context, the WGSL kernels, the
//! Pod mirrors of the map layer's contract, and the figures. It implements the map layer's
//! traits (`Evaluator`, `ForwardEvaluator`) and owns no domain decision.

pub mod bench;
mod ceiling;
mod context;
mod contract_wgsl;
mod devices;
mod dispatch;
mod forward_kernel;
mod params;
mod records_kernel;
pub mod render;
pub mod shaders;
mod summary_kernel;
#[cfg(test)]
mod test_gpu;

pub use ceiling::{Ceiling, CeilingOp};
pub use context::{list_adapters, AdapterSummary, GpuContext};
pub use devices::Wgpu;
pub use forward_kernel::GpuForward;
pub use params::{LayerAccum, MapGridParams, RobotParams};
pub use records_kernel::{lanes_for_adapter, GpuEvaluator, WORKGROUP};

pub use summary_kernel::{SummaryKernel, TileShape};
