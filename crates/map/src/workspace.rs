//! Workspace maps: stream a grid through an evaluator slab by slab, keep the per-layer
//! reductions (always) and the per-sample arrays (full maps only), and summarise.

use std::time::Instant;

use deltaspace_model::{GridSpec, Model};

use crate::contract::{
    dynamics_index, ArrayDecl, ArraySource, DynamicsRecord, MapDynamics, ARRAYS,
};
use crate::export::ArrayFiles;
use crate::progress::Progress;
use crate::summary::{self, RunStats, Summary};
use crate::{
    roundtrip, Evaluator, EvaluatorMemory, LayerStats, MapArrays, MapError, Slab, SlabColumns,
    SlabOutput, Thresholds,
};

/// Host bytes a full map keeps per sample: reasons (u16) and one f32 per metric.
pub const FULL_MAP_BYTES_PER_SAMPLE: u64 = 2 + 4 * crate::contract::METRICS.len() as u64;

/// Host bytes a full map with dynamics adds per sample: one f32 per dynamics value.
pub const DYNAMICS_BYTES_PER_SAMPLE: u64 = 4 * crate::contract::DYNAMICS.len() as u64;

/// Host bytes a full map keeps per sample, with or without dynamics.
pub fn bytes_per_sample(dynamics: bool) -> u64 {
    FULL_MAP_BYTES_PER_SAMPLE + dynamics as u64 * DYNAMICS_BYTES_PER_SAMPLE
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
    /// `map --accel`: every reachable sample's dynamics (arrays in a full map, per-layer
    /// extremes always).
    pub dynamics: Option<MapDynamics>,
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
            dynamics: None,
        }
    }

    /// The arrays a full map with these options exports, in file order ([`ARRAYS`]): the
    /// round trip's only in a round-trip map, the dynamics values only with dynamics, and
    /// `accel_max` only with an effort limit (without one the map drops that array).
    pub fn exported_arrays(&self) -> Vec<ArrayDecl> {
        let roundtrip = self.roundtrip && self.full;
        ARRAYS
            .iter()
            .filter(|decl| match decl.source {
                ArraySource::RoundTrip => roundtrip,
                ArraySource::Dynamics(index) => self
                    .dynamics
                    .is_some_and(|dynamics| dynamics_kept(&dynamics, index)),
                _ => true,
            })
            .copied()
            .collect()
    }
}

/// Whether a map with `dynamics` keeps the array of dynamics value `index`: every one but
/// `accel_max`, which is the effort limit's.
pub(crate) fn dynamics_kept(dynamics: &MapDynamics, index: usize) -> bool {
    index != dynamics_index("accel_max") || dynamics.effort_max.is_some()
}

/// A computed map.
#[derive(Debug, Clone)]
pub struct WorkspaceMap {
    pub grid: GridSpec,
    pub layers: Vec<LayerStats>,
    pub arrays: Option<MapArrays>,
    /// Evaluation and reduction time, s (no set-up), the readback included, and the writes of
    /// streamed exports.
    pub seconds: f64,
    /// Of `seconds`, the time spent writing slabs to the streamed exports
    /// (`compute_map_into`; on a GPU, while the device runs the next slab).
    pub export_seconds: f64,
    /// Of `seconds`, the time spent copying per-sample values from the device into the
    /// arrays (0 on the CPU, which writes them in place).
    pub readback_seconds: f64,
    pub backend: String,
    pub adapter: String,
    /// The dynamics the map was asked for (`map --accel`).
    pub dynamics: Option<MapDynamics>,
}

/// The peak host memory of a map, before it runs: what the process holds now (its devices
/// open) and what each phase will add. The phases follow one another, so the peak is the
/// base, the arrays and the largest phase. [`MemoryEstimate::peak_bytes`] adds 5 % and
/// 24 MiB for what no one declares (the allocator, the progress bar, pipelines and shader
/// modules); the memory
/// test of `map` holds peak RSS ≤ estimate ≤ 1.25 × peak RSS on the CPU, Vulkan and GL
/// backends at 2 mm and 1 mm, figures included.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct MemoryEstimate {
    pub samples: u64,
    /// Resident now (Linux; 0 where the platform does not say).
    pub base: u64,
    /// The per-sample arrays ([`FULL_MAP_BYTES_PER_SAMPLE`], 4 more with the round trip).
    pub arrays: u64,
    /// The evaluator's slabs while it runs, and what it leaves behind.
    pub evaluation: EvaluatorMemory,
    /// Writing a slab to the streamed exports, during the evaluation: the slab's
    /// `reachable` array (a byte a sample).
    pub export: u64,
    /// Drawing the figures ([`crate::figures::FigureRenderer::host_memory`]); 0 without.
    pub figures: u64,
}

impl MemoryEstimate {
    /// The estimate of a map of `grid` with `options` on `evaluator`, with `figures` bytes
    /// of figures; call it with every device the map uses already open.
    pub fn new(
        grid: &GridSpec,
        options: &MapOptions,
        evaluator: &dyn Evaluator,
        figures: u64,
    ) -> Self {
        let samples = grid.len();
        let per_sample =
            bytes_per_sample(options.dynamics.is_some()) + 4 * options.roundtrip as u64;
        // Dynamics records go with the sample records, slab for slab and buffer for buffer.
        let mut evaluation = evaluator.host_memory(grid, options.full);
        if options.dynamics.is_some() {
            let record = crate::MAP_SAMPLE_BYTES;
            let more = |bytes: u64| bytes + bytes / record * size_of::<DynamicsRecord>() as u64;
            evaluation.during = more(evaluation.during);
            evaluation.after = more(evaluation.after);
        }
        MemoryEstimate {
            samples,
            base: current_rss_bytes().unwrap_or(0),
            arrays: options.full as u64 * samples.saturating_mul(per_sample),
            evaluation,
            export: options.full as u64
                * (evaluator.max_slab_layers(grid, options.full) as u64 * grid.layer_len())
                    .min(samples),
            figures,
        }
    }

    /// The estimated peak resident memory, bytes.
    pub fn peak_bytes(&self) -> u64 {
        let phase = self
            .evaluation
            .during
            .saturating_add(self.export)
            .max(self.figures.saturating_add(self.evaluation.after));
        let declared = self.base.saturating_add(self.arrays).saturating_add(phase);
        declared
            .saturating_add(declared / 20)
            .saturating_add(24 << 20)
    }

    /// The estimated peak, MiB.
    pub fn peak_mib(&self) -> f64 {
        self.peak_bytes() as f64 / (1u64 << 20) as f64
    }

    /// Refuses, before any work, a map whose estimated peak is over `limit` bytes.
    pub fn check(&self, limit: u64) -> Result<(), MapError> {
        if self.peak_bytes() > limit {
            return Err(MapError::TooLargeForMemory {
                samples: self.samples,
                what: "its estimated peak is",
                needed_mib: self.peak_bytes().div_ceil(1 << 20),
                limit_mib: limit >> 20,
            });
        }
        Ok(())
    }
}

/// Refuses, before any work, a full map whose arrays alone would not fit in `limit` bytes
/// (before a device is open; [`MemoryEstimate`] then holds the whole run to the limit).
pub fn check_memory(
    grid: &GridSpec,
    full: bool,
    dynamics: bool,
    limit: u64,
) -> Result<(), MapError> {
    let needed = (full as u64) * grid.len().saturating_mul(bytes_per_sample(dynamics));
    if needed > limit {
        return Err(MapError::TooLargeForMemory {
            samples: grid.len(),
            what: "its per-sample arrays alone need",
            needed_mib: needed.div_ceil(1 << 20),
            limit_mib: limit >> 20,
        });
    }
    Ok(())
}

/// VmRSS of /proc/self/status: what the process holds resident now, bytes.
pub fn current_rss_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|line| line.starts_with("VmRSS:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib << 10)
}

/// A map's slabs go into its arrays (a full map) and its layers, each slab's progress shown.
struct MapOutput<'a> {
    arrays: Option<&'a mut MapArrays>,
    layers: Vec<LayerStats>,
    progress: &'a dyn Progress,
    /// The export files each slab goes to once it is in the arrays (`compute_map_into`).
    exports: Option<&'a mut ArrayFiles>,
    /// Seconds spent writing them.
    export_seconds: f64,
}

impl SlabOutput for MapOutput<'_> {
    fn per_sample(&self) -> bool {
        self.arrays.is_some()
    }

    fn columns(&mut self, slab: &Slab) -> Option<SlabColumns<'_>> {
        self.arrays.as_mut().map(|arrays| arrays.columns(slab))
    }

    fn finish(&mut self, slab: &Slab, stats: Vec<LayerStats>) -> Result<(), MapError> {
        if let (Some(files), Some(arrays)) = (self.exports.as_mut(), self.arrays.as_ref()) {
            let layer_len = slab.grid.layer_len() as usize;
            let start = slab.z_begin as usize * layer_len;
            let started = Instant::now();
            files.write(arrays, start..start + slab.layers as usize * layer_len)?;
            self.export_seconds += started.elapsed().as_secs_f64();
        }
        self.layers.extend(stats);
        self.progress.set((slab.z_begin + slab.layers) as u64);
        Ok(())
    }
}

/// Streams `grid` through `evaluator` in z slabs, reporting the layers done to `progress`.
pub fn compute_map(
    evaluator: &mut dyn Evaluator,
    model: &Model,
    grid: &GridSpec,
    options: &MapOptions,
    progress: &dyn Progress,
) -> Result<WorkspaceMap, MapError> {
    compute_map_into(evaluator, model, grid, options, progress, None)
}

/// [`compute_map`], each slab of a full map also written to `exports` (files made for
/// [`MapOptions::exported_arrays`] over `grid`) as soon as it is in the arrays: while a GPU
/// evaluates the next slab, and with no copy of the map's bytes.
pub fn compute_map_into(
    evaluator: &mut dyn Evaluator,
    model: &Model,
    grid: &GridSpec,
    options: &MapOptions,
    progress: &dyn Progress,
    exports: Option<&mut ArrayFiles>,
) -> Result<WorkspaceMap, MapError> {
    let roundtrip = options.roundtrip && options.full;
    MemoryEstimate::new(grid, options, evaluator, 0).check(options.memory_limit_bytes)?;
    let slab_layers = evaluator.max_slab_layers(grid, options.full);
    progress.start(
        &format!("{} map", evaluator.backend_name()),
        "layers",
        grid.nz() as u64,
    );
    let mut arrays = match options.full {
        false => None,
        true => Some(
            MapArrays::try_zeroed(grid.len() as usize, roundtrip, options.dynamics.is_some())
                .map_err(|_| MapError::OutOfMemory {
                    what: "the per-sample arrays",
                    mib: grid
                        .len()
                        .saturating_mul(
                            bytes_per_sample(options.dynamics.is_some()) + 4 * roundtrip as u64,
                        )
                        .div_ceil(1 << 20),
                })?,
        ),
    };
    let slabs = Slab::cover(
        model,
        grid,
        slab_layers,
        options.thresholds,
        roundtrip,
        options.dynamics,
    );
    let start = Instant::now();
    let readback_before = evaluator.readback_seconds();
    let mut output = MapOutput {
        arrays: arrays.as_mut(),
        layers: Vec::with_capacity(grid.nz() as usize),
        progress,
        exports,
        export_seconds: 0.0,
    };
    let result = evaluator.evaluate_slabs(&slabs, &mut output);
    let (layers, export_seconds) = (output.layers, output.export_seconds);
    progress.finish();
    result?;
    // accel_max is the effort limit's: without one there is no array.
    if let (Some(arrays), Some(dynamics)) = (arrays.as_mut(), &options.dynamics) {
        for (index, array) in arrays.dynamics.iter_mut().enumerate() {
            if !dynamics_kept(dynamics, index) {
                *array = Vec::new();
            }
        }
    }
    // With the streamed exports' writes: on a GPU they overlap the next slab's kernel, so
    // no part of the loop's time can be said to be the evaluation's alone.
    let seconds = start.elapsed().as_secs_f64();
    Ok(WorkspaceMap {
        grid: *grid,
        layers,
        arrays,
        seconds,
        export_seconds,
        readback_seconds: evaluator.readback_seconds() - readback_before,
        backend: evaluator.backend_name().to_string(),
        adapter: evaluator.adapter(),
        dynamics: options.dynamics,
    })
}

impl WorkspaceMap {
    /// The summary of DESIGN §5.
    pub fn summary(&self, model: &Model, thresholds: Thresholds, diameter: Option<f64>) -> Summary {
        let samples = self.grid.len();
        let samples_per_s = if self.seconds > 0.0 {
            samples as f64 / self.seconds
        } else {
            0.0
        };
        Summary {
            robot: model.name().to_string(),
            backend: self.backend.clone(),
            adapter: self.adapter.clone(),
            step_mm: self.grid.step,
            box_mm: self.grid.bounds(),
            clipped_faces: summary::clipped_faces(model, &self.grid, &self.layers),
            dims: self.grid.dims,
            samples,
            preset: model
                .geometry()
                .preset_facts()
                .map(|facts| facts.name.to_string()),
            reductions: summary::reduce(&self.layers, &self.grid, thresholds, diameter),
            seconds: self.seconds,
            samples_per_s,
            run: RunStats {
                seconds: self.seconds,
                samples_per_s,
                peak_rss_mib: summary::peak_rss_mib(),
                total_seconds: self.seconds,
                estimated_peak_mib: None,
                phases: Vec::new(),
            },
            roundtrip: self.arrays.as_ref().and_then(|arrays| {
                roundtrip::round_trip(
                    &self.grid,
                    arrays,
                    (thresholds.near_type1, thresholds.near_type2),
                )
            }),
            dynamics: self
                .dynamics
                .as_ref()
                .map(|request| summary::DynamicsSummary::over(&self.layers, request)),
            area: None,
            meshes: Vec::new(),
            claim: claim_summary(model, self.grid.step),
            firmware: None,
        }
    }
}

/// A rotary preset's claim held against the robot at `step` mm, for the preset's very
/// geometry only (an edited copy is another robot).
fn claim_summary(model: &Model, step: f64) -> Option<crate::summary::ClaimSummary> {
    let preset = model.geometry().preset_facts()?;
    let claim = deltaspace_model::RotaryClaim::of(preset.name)?;
    let coverage = claim.coverage(model, step);
    Some(crate::summary::ClaimSummary {
        source: claim.source.to_string(),
        radius_mm: claim.radius_mm,
        z_top_mm: claim.z_top_mm,
        z_bottom_mm: claim.z_bottom_mm,
        z_end_mm: claim.z_extent().1,
        samples: coverage.samples,
        reachable: coverage.reachable,
        reachable_fraction: coverage.reachable as f64 / coverage.samples.max(1) as f64,
    })
}
