//! Workspace maps: stream a grid through an evaluator slab by slab, keep the per-layer
//! reductions (always) and the per-sample arrays (full maps only), and summarise.

use std::time::Instant;

use deltaspace_model::{GridSpec, Model};

use crate::progress::Progress;
use crate::summary::{self, Summary};
use crate::{roundtrip, Evaluator, LayerStats, MapError, SampleRecord, Slab, Thresholds};

/// Host bytes a full map keeps per sample: reasons (u16) and five f32 metrics.
pub const FULL_MAP_BYTES_PER_SAMPLE: u64 = 2 + 5 * 4;

/// The per-sample arrays of a full map, x fastest, then y, then z.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MapArrays {
    /// Reason bits; a sample is reachable exactly when its reasons are 0.
    pub reasons: Vec<u16>,
    pub lci: Vec<f32>,
    pub sigma_max: Vec<f32>,
    pub t1: Vec<f32>,
    pub t2: Vec<f32>,
    pub ball_joint_deg: Vec<f32>,
    /// |FK(IK(p)) − p| in mm (−1 where FK failed); empty unless the map is a round trip.
    pub roundtrip_mm: Vec<f32>,
}

impl MapArrays {
    fn with_capacity(samples: usize) -> Self {
        MapArrays {
            reasons: Vec::with_capacity(samples),
            lci: Vec::with_capacity(samples),
            sigma_max: Vec::with_capacity(samples),
            t1: Vec::with_capacity(samples),
            t2: Vec::with_capacity(samples),
            ball_joint_deg: Vec::with_capacity(samples),
            roundtrip_mm: Vec::new(),
        }
    }

    fn push(&mut self, records: &[SampleRecord]) {
        for record in records {
            self.reasons.push(record.reasons as u16);
            self.lci.push(record.lci);
            self.sigma_max.push(record.sigma_max);
            self.t1.push(record.t1);
            self.t2.push(record.t2);
            self.ball_joint_deg.push(record.ball_joint_deg);
        }
    }

    fn push_round_trip(&mut self, records: &[SampleRecord]) {
        self.roundtrip_mm
            .extend(records.iter().map(|r| r.roundtrip_mm));
    }

    /// 1 where reachable, else 0.
    pub fn reachable(&self) -> Vec<u8> {
        self.reasons.iter().map(|&r| (r == 0) as u8).collect()
    }
}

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
            arrays.push(records);
            if roundtrip {
                arrays.push_round_trip(records);
            }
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
        let r = summary::reduce(&self.layers, &self.grid, diameter);
        let samples = self.grid.len();
        Summary {
            robot: model.geometry.name.clone(),
            backend: self.backend.clone(),
            adapter: self.adapter.clone(),
            step_mm: self.grid.step,
            box_mm: self.grid.bounds(),
            dims: self.grid.dims,
            samples,
            reachable: r.reachable,
            volume_l: r.volume_l,
            z_range_mm: r.z_range_mm,
            max_disc_diameter_mm: r.max_disc_diameter_mm,
            max_disc_z_mm: r.max_disc_z_mm,
            cylinder: r.cylinder,
            cylinder_at_diameter: r.cylinder_at_diameter,
            gci: r.gci,
            near_type1: r.near_type1,
            near_type2: r.near_type2,
            thresholds,
            ball_joint_limited: r.ball_joint_limited,
            assembly_mode_excluded: r.assembly_mode_excluded,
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
