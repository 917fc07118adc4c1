//! Where a batch of designs is evaluated: many designs per dispatch on the GPU
//! ([`GpuSweeper`]), or design after design through the f64 reference ([`CpuEvaluator`]
//! and [`compute_map`], exactly what `map --summary-only --backend cpu` runs).

use crate::errors::MapError;
use crate::gpu::sweep::GpuSweeper;
use crate::gpu::GpuContext;
use crate::grid::GridSpec;
use crate::kinematics::Model;
use crate::workspace::Thresholds;
use crate::workspace::{compute_map, Backend, CpuEvaluator, Evaluator, LayerStats, MapOptions};

/// Samples one GPU batch holds (about a second on llvmpipe, far less on a GPU).
const GPU_BATCH_SAMPLES: u64 = 1 << 26;
/// Samples one CPU batch holds (about a second on two cores).
const CPU_BATCH_SAMPLES: u64 = 1 << 23;

pub enum SweepBackend {
    Gpu(Box<GpuSweeper>),
    Cpu(CpuEvaluator),
}

impl SweepBackend {
    /// The backend `--backend` asks for; `auto` falls back to the CPU and says so on stderr.
    pub fn new(backend: Backend, adapter: Option<&str>) -> Result<Self, MapError> {
        let gpu = || -> Result<Self, MapError> {
            let ctx = GpuContext::new(adapter)?;
            Ok(SweepBackend::Gpu(Box::new(GpuSweeper::new(ctx)?)))
        };
        match backend {
            Backend::Cpu => Ok(SweepBackend::Cpu(CpuEvaluator)),
            Backend::Gpu => gpu(),
            Backend::Auto => gpu().or_else(|err| {
                eprintln!("note: {err}\nnote: using the CPU backend (f64 reference)");
                Ok(SweepBackend::Cpu(CpuEvaluator))
            }),
        }
    }

    /// "gpu" or "cpu".
    pub fn name(&self) -> &'static str {
        match self {
            SweepBackend::Gpu(_) => "gpu",
            SweepBackend::Cpu(cpu) => cpu.backend_name(),
        }
    }

    pub fn adapter(&self) -> String {
        match self {
            SweepBackend::Gpu(gpu) => gpu.context().adapter.label(),
            SweepBackend::Cpu(cpu) => cpu.adapter(),
        }
    }

    /// Designs per batch for this grid when the spec does not say.
    pub fn batch_designs(&self, grid: &GridSpec) -> u64 {
        let samples = match self {
            SweepBackend::Gpu(_) => GPU_BATCH_SAMPLES,
            SweepBackend::Cpu(_) => CPU_BATCH_SAMPLES,
        };
        (samples / grid.len().max(1)).clamp(1, 4096)
    }

    /// The per-layer reductions of every model over `grid`.
    pub fn evaluate(
        &mut self,
        models: &[&Model],
        grid: &GridSpec,
        thresholds: Thresholds,
    ) -> Result<Vec<Vec<LayerStats>>, MapError> {
        match self {
            SweepBackend::Gpu(gpu) => Ok(gpu.evaluate_batch(models, grid, thresholds)?),
            SweepBackend::Cpu(cpu) => {
                let options = MapOptions {
                    thresholds,
                    full: false,
                    memory_limit_bytes: u64::MAX,
                    progress: false,
                };
                models
                    .iter()
                    .map(|model| Ok(compute_map(cpu, model, grid, &options)?.layers))
                    .collect()
            }
        }
    }
}
