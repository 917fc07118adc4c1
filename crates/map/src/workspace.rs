//! Workspace maps: stream a grid through an evaluator slab by slab, keep the per-layer
//! reductions (always) and the per-sample arrays (full maps only), and summarise.

use std::time::Instant;

use deltaspace_model::{GridSpec, Model};

use crate::progress::Progress;
use crate::summary::{self, Summary};
use crate::{roundtrip, Evaluator, LayerStats, MapArrays, MapError, Slab, Thresholds};

/// Host bytes a full map keeps per sample: reasons (u16) and one f32 per metric.
pub const FULL_MAP_BYTES_PER_SAMPLE: u64 = 2 + 4 * crate::contract::METRICS.len() as u64;

/// How to run a map.
#[derive(Debug, Clone, Copy)]
pub struct MapOptions {
    pub thresholds: Thresholds,
    /// Keep per-sample arrays (a full map); otherwise only per-layer reductions.
    pub full: bool,
    /// Refuse a full map whose arrays would need more host memory than this.
    pub memory_limit_bytes: u64,
    /// With a full map: the records also carry |FK(IK(p)) − p| of every reachable sample,
    /// computed by the evaluator itself (the array `roundtrip_mm`).
    pub roundtrip: bool,
}

impl MapOptions {
    /// A map with no host-memory limit and no round trip, as the benchmark and the tests run
    /// them; `full` keeps the per-sample arrays.
    pub fn unlimited(thresholds: Thresholds, full: bool) -> Self {
        MapOptions {
            thresholds,
            full,
            memory_limit_bytes: u64::MAX,
            roundtrip: false,
        }
    }
}

/// A computed map.
#[derive(Debug, Clone)]
pub struct WorkspaceMap {
    pub grid: GridSpec,
    pub layers: Vec<LayerStats>,
    pub arrays: Option<MapArrays>,
    /// Evaluation and reduction time, s (no export, no set-up).
    pub seconds: f64,
    pub backend: String,
    pub adapter: String,
}

/// Refuses, before any work, a full map that would not fit in `limit` bytes of host memory.
pub fn check_memory(grid: &GridSpec, full: bool, limit: u64) -> Result<(), MapError> {
    if !full {
        return Ok(());
    }
    let needed = grid.len().saturating_mul(FULL_MAP_BYTES_PER_SAMPLE);
    if needed > limit {
        return Err(MapError::TooLargeForMemory {
            samples: grid.len(),
            needed_mib: needed.div_ceil(1 << 20),
            limit_mib: limit >> 20,
        });
    }
    Ok(())
}

/// Streams `grid` through `evaluator` in z slabs, reporting the layers done to `progress`.
pub fn compute_map(
    evaluator: &mut dyn Evaluator,
    model: &Model,
    grid: &GridSpec,
    options: &MapOptions,
    progress: &dyn Progress,
) -> Result<WorkspaceMap, MapError> {
    let roundtrip = options.roundtrip && options.full;
    check_memory(grid, options.full, options.memory_limit_bytes)?;
    let slab_layers = evaluator.max_slab_layers(grid, options.full);
    progress.start(
        &format!("{} map", evaluator.backend_name()),
        "layers",
        grid.nz() as u64,
    );
    let mut arrays = options
        .full
        .then(|| MapArrays::with_capacity(grid.len() as usize));
    let slabs = Slab::cover(model, grid, slab_layers, options.thresholds, roundtrip);
    let mut layers = Vec::with_capacity(grid.nz() as usize);
    let start = Instant::now();
    let result = evaluator.evaluate_slabs(&slabs, options.full, &mut |slab, stats, records| {
        layers.extend(stats);
        if let (Some(arrays), Some(records)) = (arrays.as_mut(), records) {
            arrays.push(records, roundtrip);
        }
        progress.set((slab.z_begin + slab.layers) as u64);
        Ok(())
    });
    progress.finish();
    result?;
    let seconds = start.elapsed().as_secs_f64();
    Ok(WorkspaceMap {
        grid: *grid,
        layers,
        arrays,
        seconds,
        backend: evaluator.backend_name().to_string(),
        adapter: evaluator.adapter(),
    })
}

impl WorkspaceMap {
    /// The summary of DESIGN §5.
    pub fn summary(&self, model: &Model, thresholds: Thresholds, diameter: Option<f64>) -> Summary {
        let samples = self.grid.len();
        Summary {
            robot: model.geometry.name.clone(),
            backend: self.backend.clone(),
            adapter: self.adapter.clone(),
            step_mm: self.grid.step,
            box_mm: self.grid.bounds(),
            dims: self.grid.dims,
            samples,
            reductions: summary::reduce(&self.layers, &self.grid, thresholds, diameter),
            seconds: self.seconds,
            samples_per_s: if self.seconds > 0.0 {
                samples as f64 / self.seconds
            } else {
                0.0
            },
            peak_rss_mib: summary::peak_rss_mib(),
            roundtrip: self.arrays.as_ref().and_then(|arrays| {
                roundtrip::round_trip(
                    &self.grid,
                    arrays,
                    (thresholds.near_type1, thresholds.near_type2),
                )
            }),
        }
    }
}
