//! The evaluator contract: one slab of z layers in, per-layer reductions (and optionally the
//! per-sample records) out. Two implementations: `CpuEvaluator` (the f64 reference over rayon)
//! and `crate::gpu::GpuEvaluator` (WGSL f32); both evaluate exactly the same grid indices.

use crate::errors::MapError;
use crate::gpu::params::SampleRecord;
use crate::grid::GridSpec;
use crate::kinematics::{Model, Sample};

/// Where a map is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Backend {
    /// The GPU when an adapter exists, else the CPU (and it says so).
    Auto,
    Gpu,
    Cpu,
}

/// Thresholds below which a reachable sample counts as near a singularity.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Thresholds {
    /// t1 = minᵢ |ρ̂ᵢ·wᵢ| below this is near type 1.
    pub near_type1: f64,
    /// t2 = |det[ρ̂₁ ρ̂₂ ρ̂₃]| below this is near type 2.
    pub near_type2: f64,
}

impl Default for Thresholds {
    fn default() -> Self {
        Thresholds {
            near_type1: 0.1,
            near_type2: 0.1,
        }
    }
}

/// The reductions of one z layer.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LayerStats {
    pub reachable: u64,
    /// Distance from the z axis of the closest unreachable sample, mm; `None` if none.
    pub min_unreachable_radius: Option<f64>,
    /// Σ lci over reachable samples.
    pub lci_sum: f64,
    pub near_type1: u64,
    pub near_type2: u64,
    /// Samples refused by the ball-joint cone.
    pub ball_joint_limited: u64,
    /// Samples refused because FK would return the other assembly mode.
    pub assembly_mode: u64,
}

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
}

pub trait Evaluator {
    /// "gpu" or "cpu".
    fn backend_name(&self) -> &'static str;
    /// The adapter (GPU) or the thread pool (CPU) that evaluates.
    fn adapter(&self) -> String;
    /// The most layers one slab may hold for this grid.
    fn max_slab_layers(&self, grid: &GridSpec, with_samples: bool) -> u32;
    /// Evaluates a slab. When `samples` is given it is filled with `layers × nx × ny` records
    /// in x-fastest order.
    fn evaluate_slab(
        &mut self,
        slab: &Slab,
        samples: Option<&mut Vec<SampleRecord>>,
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
        let mut records = Vec::new();
        for slab in slabs {
            let stats = self.evaluate_slab(slab, with_samples.then_some(&mut records))?;
            sink(slab, stats, with_samples.then_some(records.as_slice()))?;
        }
        Ok(())
    }
}

/// Receives one slab's layer reductions and, for full maps, its records.
pub type SlabSink<'s> =
    dyn FnMut(&Slab, Vec<LayerStats>, Option<&[SampleRecord]>) -> Result<(), MapError> + 's;

impl SampleRecord {
    /// The f32 record of an f64 reference sample.
    pub fn from_sample(sample: &Sample) -> Self {
        SampleRecord {
            q: sample.q.map(|q| q as f32),
            reasons: sample.reasons as u32,
            lci: sample.lci as f32,
            sigma_max: sample.sigma_max as f32,
            sigma_min: sample.sigma_min as f32,
            t1: sample.t1 as f32,
            t2: sample.t2 as f32,
            ball_joint_deg: sample.ball_joint_deg as f32,
            roundtrip_mm: 0.0,
        }
    }

    pub fn reachable(&self) -> bool {
        self.reasons == 0
    }
}
