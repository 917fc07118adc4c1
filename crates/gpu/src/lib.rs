//! deltaspace's GPU layer (DESIGN §4, layer 3): a headless wgpu context, the WGSL kernels, the
//! Pod mirrors of the map layer's contract, and the figures. It implements the map layer's
//! traits (`Accelerator`, `Device`, `Evaluator`, `ForwardEvaluator`, `FigureRenderer`,
//! `BatchRunner`) and owns no domain decision. Its public surface: [`Wgpu`] (what the command line hands the map
//! layer), the evaluators and kernels by name (for benches and kernel tests), the adapter
//! list, and the bench.

pub mod bench;
mod bench_host;
mod bench_rotary;
mod bench_rows;
mod ceiling;
mod columns;
mod context;
mod contract_wgsl;
pub mod cpu_ceiling;
mod devices;
mod dispatch;
mod forward_kernel;
mod map_status;
pub mod memcpy_floor;
mod params;
mod records_kernel;
mod render;
mod rotary_params;
#[cfg(test)]
mod rotary_twin_tests;
mod shaders;
mod simulate_kernel;
mod simulate_params;
mod summary_kernel;
#[doc(hidden)]
pub mod test_gpu;

pub use ceiling::{Ceiling, CeilingOp};
pub use context::{list_adapters, AdapterSummary, GpuContext};
pub use devices::Wgpu;
pub use forward_kernel::GpuForward;
pub use params::DynamicsParams;
pub use records_kernel::{lanes_for_adapter, lanes_for_cpu, GpuEvaluator, GPU_LANES, WORKGROUP};
pub use render::{can_draw, Renderer};
pub use rotary_params::RotaryRobotParams;
pub use simulate_kernel::GpuBatch;
pub use summary_kernel::{SummaryKernel, TileShape};
