//! The evaluator contract: one slab of z layers in, per-layer reductions (and optionally the
//! per-sample records) out. Two implementations: `CpuEvaluator` (the f64 reference over rayon)
//! and deltaspace-gpu's evaluator (WGSL f32); both evaluate exactly the same grid indices.

use deltaspace_model::{GridSpec, Model};

use crate::contract::{DynamicsRecord, MapDynamics};
use crate::{LayerStats, MapError, SampleRecord, Thresholds};

/// One slab request: layers `z_begin .. z_begin + layers` of `grid`.
#[derive(Debug, Clone, Copy)]
pub struct Slab<'a> {
    pub model: &'a Model,
    pub grid: &'a GridSpec,
    pub z_begin: u32,
    pub layers: u32,
    pub thresholds: Thresholds,
    /// Per-sample records also carry |FK(IK(p)) − p| (full maps only).
    pub roundtrip: bool,
    /// A `map --accel`: each reachable sample's dynamics too (its record, and the layers'
    /// dynamics extremes).
    pub dynamics: Option<MapDynamics>,
}

/// One slab's per-sample records, x fastest: the kinematic records and, with dynamics, one
/// dynamics record per sample (empty without).
#[derive(Debug, Clone, Default)]
pub struct SlabRecords {
    pub samples: Vec<SampleRecord>,
    pub dynamics: Vec<DynamicsRecord>,
}

impl<'a> Slab<'a> {
    /// The whole grid cut into slabs of at most `slab_layers` layers, in z order.
    pub fn cover(
        model: &'a Model,
        grid: &'a GridSpec,
        slab_layers: u32,
        thresholds: Thresholds,
        roundtrip: bool,
        dynamics: Option<MapDynamics>,
    ) -> Vec<Slab<'a>> {
        let mut slabs = Vec::new();
        let mut z_begin = 0;
        while z_begin < grid.nz() {
            let layers = slab_layers.max(1).min(grid.nz() - z_begin);
            slabs.push(Slab {
                model,
                grid,
                z_begin,
                layers,
                thresholds,
                roundtrip,
                dynamics,
            });
            z_begin += layers;
        }
        slabs
    }
}

/// Host bytes an evaluator holds for one map (records in flight, staging buffers).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct EvaluatorMemory {
    /// The most at once while it evaluates.
    pub during: u64,
    /// Still held after the evaluator is dropped (a driver's buffer pool keeps the largest).
    pub after: u64,
}

pub trait Evaluator {
    /// "gpu" or "cpu".
    fn backend_name(&self) -> &'static str;
    /// The adapter (GPU) or the thread pool (CPU) that evaluates.
    fn adapter(&self) -> String;
    /// The most layers one slab may hold for this grid.
    fn max_slab_layers(&self, grid: &GridSpec, with_samples: bool) -> u32;
    /// The host memory this evaluator holds for a map of `grid`: at most while it
    /// evaluates, and what it still holds afterwards (see [`crate::MemoryEstimate`]).
    fn host_memory(&self, grid: &GridSpec, with_samples: bool) -> EvaluatorMemory;
    /// Evaluates a slab. When `records` is given it is filled with `layers × nx × ny` records
    /// in x-fastest order (and as many dynamics records where the slab asks for dynamics).
    fn evaluate_slab(
        &mut self,
        slab: &Slab,
        records: Option<&mut SlabRecords>,
    ) -> Result<Vec<LayerStats>, MapError>;
    /// Evaluates `slabs` in order and hands each one's results to `sink` (records only with
    /// `with_samples`). An evaluator may start a slab before the previous one's results are
    /// back (the GPU overlaps slab N+1's dispatch with slab N's readback); the default runs
    /// them one at a time.
    fn evaluate_slabs(
        &mut self,
        slabs: &[Slab],
        with_samples: bool,
        sink: &mut SlabSink,
    ) -> Result<(), MapError> {
        let mut records = SlabRecords::default();
        for slab in slabs {
            let stats = self.evaluate_slab(slab, with_samples.then_some(&mut records))?;
            sink(slab, stats, with_samples.then_some(&records))?;
        }
        Ok(())
    }
    /// Samples one batch of a design sweep should hold: about a second of work.
    fn design_batch_samples(&self) -> u64;
    /// The per-layer reductions of every model over `grid` (a design sweep: summary-only
    /// maps). The default maps the designs one after another; the GPU runs many designs per
    /// dispatch.
    fn evaluate_designs(
        &mut self,
        models: &[&Model],
        grid: &GridSpec,
        thresholds: Thresholds,
        dynamics: Option<MapDynamics>,
    ) -> Result<Vec<Vec<LayerStats>>, MapError> {
        let slab_layers = self.max_slab_layers(grid, false);
        let mut out = Vec::with_capacity(models.len());
        for model in models {
            let slabs = Slab::cover(model, grid, slab_layers, thresholds, false, dynamics);
            let mut layers = Vec::with_capacity(grid.nz() as usize);
            self.evaluate_slabs(&slabs, false, &mut |_, stats, _| {
                layers.extend(stats);
                Ok(())
            })?;
            out.push(layers);
        }
        Ok(out)
    }
}

/// Receives one slab's layer reductions and, for full maps, its records.
pub type SlabSink<'s> =
    dyn FnMut(&Slab, Vec<LayerStats>, Option<&SlabRecords>) -> Result<(), MapError> + 's;
