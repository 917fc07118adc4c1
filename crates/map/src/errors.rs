//! The map layer's errors. Each names the parameter (by its field name, never a command-line
//! flag: the CLI maps those), the value and the accepted range.

use thiserror::Error;

use deltaspace_model::GridError;

/// A map that cannot be computed as asked.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum MapError {
    #[error(transparent)]
    Grid(#[from] GridError),
    #[error(
        "a map of {samples} samples: {what} {needed_mib} MiB of host memory, over the \
         {limit_mib} MiB limit; make a summary-only map (per-layer reductions only), use a \
         coarser step or a smaller box"
    )]
    TooLargeForMemory {
        samples: u64,
        /// "its per-sample arrays alone need" or "its estimated peak is".
        what: &'static str,
        needed_mib: u64,
        limit_mib: u64,
    },
    /// The allocator refused memory the estimate allowed (other processes hold it).
    #[error(
        "could not allocate {mib} MiB for {what}: the machine has less free memory than the \
         limit allows; use a coarser step, a smaller box or a summary-only map"
    )]
    OutOfMemory { what: &'static str, mib: u64 },
    /// A parameter of a map, a check or a joint map outside its accepted range.
    #[error("{parameter} = {value}: accepted {accepted}")]
    BadParameter {
        parameter: &'static str,
        value: String,
        accepted: String,
    },
    #[error(transparent)]
    Gpu(#[from] GpuError),
    /// An evaluator was handed per-sample columns that do not fit its slab (a caller's
    /// error, refused before any value is written).
    #[error("the per-sample columns do not fit the slab: {message}")]
    Columns { message: String },
    /// An export file the map streams its slabs to could not be written.
    #[error(transparent)]
    Export(#[from] crate::WriteError),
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
    /// An adapter asked for by name (`--adapter` or WGPU_ADAPTER_NAME) is not there: a
    /// requirement, so `auto` does not fall back to the CPU.
    #[error("no GPU adapter matches {source_name} = '{wanted}' (by name or backend, case-insensitive; adapters found: {available})")]
    NoNamedAdapter {
        source_name: &'static str,
        wanted: String,
        available: String,
    },
    /// An environment variable wgpu reads holds a value it does not know.
    #[error("{variable} = '{value}': accepted {accepted}")]
    BadEnvironment {
        variable: &'static str,
        value: String,
        accepted: &'static str,
    },
    /// The adapter computes but cannot draw the figures.
    #[error("the adapter {adapter} cannot draw figures: {reason}")]
    CannotDraw {
        adapter: String,
        reason: &'static str,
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

impl GpuError {
    /// Whether the user asked for what is missing (a named adapter, a valid WGPU_BACKEND):
    /// `auto` then fails instead of falling back to the CPU.
    pub fn is_unmet_request(&self) -> bool {
        matches!(
            self,
            GpuError::NoNamedAdapter { .. } | GpuError::BadEnvironment { .. }
        )
    }
}
