//! `deltaspace bench`: every map path timed side by side in one process, against two
//! calibration kernels per adapter that bound what the hardware can do on this grid.
//!
//! A map run's flops per sample are counted from its kernel path by path ([`flops`]) and
//! weighted by how many samples took each path in that very run: the summary kernel reports
//! how many samples it evaluated (the rest were in tiles its box test skipped), and the map's
//! reductions give the reachable and assembly-mode counts. The roofline bound of a map run is
//! the smaller of its floor's samples/s and the FMA ceiling ÷ flops per sample, both from the
//! calibration kernels' fastest run; the map's own rate is its median.
//!
//! With an acceleration (`bench --accel`) a third map run, "summary_accel", is the same
//! summary-only map with every reachable sample's dynamics at rest (igus masses), its repeats
//! interleaved with the kinematics summary run's so that the machine's drift falls on both.

use serde::Serialize;

use deltaspace_map::contract::{layer_reduction_index, MapDynamics};
use deltaspace_map::jobs::{map_dynamics, MAP_DYNAMICS_NAMES};
use deltaspace_map::{
    compute_map, CpuEvaluator, Error, Evaluator, GpuError, LayerStats, MapError, MapOptions,
    NoProgress, Thresholds, CPU_TILE_SAMPLES, FULL_MAP_BYTES_PER_SAMPLE,
};
use deltaspace_model::{
    snapped_default_box, step_for_samples, Geometry, GeometryError, GridSpec, Model,
};

use crate::ceiling::{Ceiling, CeilingOp};
use crate::cpu_ceiling::CpuCeiling;
use crate::memcpy_floor::MemcpyFloor;
use crate::summary_kernel::{SummaryKernel, TileShape};
use crate::{GpuContext, GpuEvaluator};

/// Flops of each part of the kernels, counted from shaders/kinematics_linear.wgsl,
/// map_summary.wgsl, map_records.wgsl and dynamics_linear.wgsl: an FMA counts 2; an add, multiply, division, sqrt, inverseSqrt or atan2
/// counts 1; compares, selects, abs, min and max count 0. PERFORMANCE.md has the table.
pub mod flops {
    /// The sample's position from its grid indices (3 FMA).
    pub const POSITION: f64 = 6.0;
    /// One leg's root: d, b, c, D, √D and the cancellation-free q.
    pub const LEG_ROOT: f64 = 23.0;
    /// One solved leg's unit rod vector (15) and cone cosine (5).
    pub const LEG_ROD: f64 = 20.0;
    /// 1/L, once per evaluated sample.
    pub const INV_ROD: f64 = 1.0;
    /// Assembly mode: three sphere centres, n_z and det[ρ̂₁ρ̂₂ρ̂₃].
    pub const ASSEMBLY: f64 = 50.0;
    /// The Jacobian's rows ρ̂ᵢ/(ρ̂ᵢ·wᵢ) and t1.
    pub const ROWS: f64 = 24.0;
    /// One-sided Jacobi: SVD_SWEEPS (3) × 3 rotations × 49 (three dot products 15, the
    /// rotation 16, the two column updates 18).
    pub const SVD: f64 = 441.0;
    /// Three column norms and lci.
    pub const NORMS: f64 = 19.0;
    /// The reachable sample's fixed-point lci.
    pub const REDUCTION: f64 = 2.0;
    /// The full map's ball-joint angle: cross 9, length 6, dot 5, atan2 1, degrees 1.
    pub const BALL_JOINT_ANGLE: f64 = 22.0;
    /// r² of an unreachable sample, for the smallest unreachable radius.
    pub const R2: f64 = 3.0;
    /// The summary kernel's box test of each of its workgroup's tiles (3 legs × 106, the
    /// tile's corners 12) and, for a skipped tile, the nearest-sample search (≈ 20): an upper
    /// bound. Every invocation of the workgroup runs it.
    pub const TILE_TEST: f64 = 350.0;
    /// `dynamics_at_rest` of a reachable sample (`map --accel`), as written, a uniform's
    /// arithmetic included (as leg_root's L²): per leg its sphere centre 9, rod 3,
    /// normalisation 9, row ρ/(ρ·w) 8 and ρ̂·w 5 (3 × 34); det 14; rhs_z 3; per leg ρ̂·w 5,
    /// the inverse's row (cross 9, three divisions) 12, μ's gradient 4 + 3 × 13, μ₀ 1, hold
    /// 7, K of the effort 25, g and K of the leg 5 + 23, the four worst cases 8 (3 × 129).
    /// Folding the five values into the extremes takes compares and max only.
    pub const DYNAMICS: f64 = 3.0 * 34.0 + 14.0 + 3.0 + 3.0 * 129.0;

    /// Position and the three legs' roots. Counted once per sample, as the algorithm needs
    /// them. On CPU adapters both kernels evaluate again what their first pass computed for
    /// the samples it passed (the summary kernel the roots, 75 flops; the map kernel the
    /// roots, rods, assembly test and rows, ≈ 210), and a lane with an odd number of such
    /// rows evaluates its last one twice. None of that is counted, so the fraction of the
    /// roofline is not raised by the kernels' own redundancy.
    const ROOTS: f64 = POSITION + 3.0 * LEG_ROOT;
    /// Every solved leg's rod and cone cosine.
    const RODS: f64 = INV_ROD + 3.0 * LEG_ROD;
    const METRICS: f64 = ROWS + SVD + NORMS + REDUCTION;

    /// Summary kernel: a sample that fails a leg stops after the roots.
    pub const SUMMARY_LEG_REJECTED: f64 = ROOTS + R2;
    /// Either kernel: the roots, the rods, then the assembly test fails.
    pub const ASSEMBLY_REJECTED: f64 = ROOTS + RODS + ASSEMBLY + R2;
    /// Summary kernel: the full path of a reachable sample.
    pub const SUMMARY_REACHABLE: f64 = ROOTS + RODS + ASSEMBLY + METRICS;
    /// Summary kernel with dynamics: a reachable sample's full path and its dynamics (the
    /// other paths are the summary's).
    pub const DYNAMICS_REACHABLE: f64 = SUMMARY_REACHABLE + DYNAMICS;
    /// Map kernel: an unreachable sample returns after its legs (an upper bound: a leg
    /// without a root skips its rod).
    pub const FULL_UNREACHABLE: f64 = ROOTS + RODS + R2;
    pub const FULL_REACHABLE: f64 = SUMMARY_REACHABLE + BALL_JOINT_ANGLE;
}

/// How many samples of one map took each path.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PathCounts {
    pub samples: u64,
    /// Samples that ran any kinematics (all of them for full maps).
    pub evaluated: u64,
    pub reachable: u64,
    /// Unreachable only because of the assembly mode (they run the longest rejected path).
    pub assembly: u64,
}

impl PathCounts {
    /// Flops per sample of a summary-only map run with workgroup shape `tile`, for a robot
    /// without a ball-joint cone (the bench's igus preset): with a cone the kernel takes no
    /// shortcut and every sample is evaluated like the map kernel's. `dynamics`: the map
    /// computes every reachable sample's dynamics too (`--accel`).
    pub fn summary_flops(&self, tile: TileShape, dynamics: bool) -> f64 {
        let rejected = self.evaluated - self.reachable - self.assembly;
        let reachable = if dynamics {
            flops::DYNAMICS_REACHABLE
        } else {
            flops::SUMMARY_REACHABLE
        };
        let total = self.reachable as f64 * reachable
            + self.assembly as f64 * flops::ASSEMBLY_REJECTED
            + rejected as f64 * flops::SUMMARY_LEG_REJECTED;
        let invocations = (tile.lanes_x * tile.lanes_y) as f64;
        total / self.samples as f64 + flops::TILE_TEST * invocations / tile.samples() as f64
    }

    /// Flops per sample of a CPU summary-only map (the same paths, counted as the GPU's),
    /// whose box test runs once per tile of `tile_samples`.
    pub fn cpu_summary_flops(&self, tile_samples: usize) -> f64 {
        let rejected = self.evaluated - self.reachable - self.assembly;
        let total = self.reachable as f64 * flops::SUMMARY_REACHABLE
            + self.assembly as f64 * flops::ASSEMBLY_REJECTED
            + rejected as f64 * flops::SUMMARY_LEG_REJECTED;
        total / self.samples as f64 + flops::TILE_TEST / tile_samples as f64
    }

    /// Flops per sample of a full map.
    pub fn full_flops(&self) -> f64 {
        let unreachable = self.samples - self.reachable - self.assembly;
        let total = self.reachable as f64 * flops::FULL_REACHABLE
            + self.assembly as f64 * flops::ASSEMBLY_REJECTED
            + unreachable as f64 * flops::FULL_UNREACHABLE;
        total / self.samples as f64
    }
}

/// One row of `bench --json`'s `runs`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BenchRun {
    /// "summary" | "summary_accel" | "full" | "sweep" | "floor" | "ceiling" | "cpu" (the CPU
    /// summary-only map) | "cpu_full" | "cpu_ceiling".
    pub kind: &'static str,
    pub adapter: String,
    pub backend: String,
    /// For floor runs: the map whose dispatch shape and bytes they reproduce.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shape: Option<&'static str>,
    /// For ceiling runs `samples` counts the chained operations (FMAs for "fma").
    /// For ceiling runs: the chained operation ("fma" is the roofline's ceiling; "div", "sqrt"
    /// and "inverse_sqrt" show what each costs, counted as one flop).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub op: Option<&'static str>,
    pub samples: u64,
    pub median_s: f64,
    pub min_s: f64,
    pub max_s: f64,
    pub samples_per_s: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub flops_per_sample: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub roofline_samples_per_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub roofline_fraction: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gflops: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub designs_per_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vs_cpu: Option<f64>,
    /// summary_accel runs: the acceleration bound of the dynamics (mm/s²) and the run's
    /// median time over the kinematics summary run's (the two interleaved).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub accel_mm_s2: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_vs_summary: Option<f64>,
    /// Map runs: the fractions of the grid that ran kinematics (the summary kernel skips
    /// tiles no leg can reach) and that are reachable, from which flops_per_sample comes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub evaluated_fraction: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reachable_fraction: Option<f64>,
    /// GPU full-map runs: the median seconds of the readback (the copy of the slabs' values
    /// from staging into the map's arrays, overlapped with the next slab's dispatch), and its
    /// bytes per second (read and written) over the memcpy floor's.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub readback_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub readback_memcpy_fraction: Option<f64>,
    /// Full-map runs: samples/s over the memcpy floor's (a copy of the map's host bytes).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub memcpy_fraction: Option<f64>,
    /// The memcpy floor: GB/s moved, read plus write.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gbytes_per_s: Option<f64>,
    /// The `main` run: its phases (of its median run), s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub phases: Option<Vec<deltaspace_map::PhaseTime>>,
}

/// Median, min and max of `times` (s).
pub fn stats(times: &mut [f64]) -> (f64, f64, f64) {
    times.sort_by(f64::total_cmp);
    let n = times.len();
    let median = if n % 2 == 1 {
        times[n / 2]
    } else {
        0.5 * (times[n / 2 - 1] + times[n / 2])
    };
    (median, times[0], times[n - 1])
}

/// Runs `once` after one warm-up, `repeats` times, and returns the row for it.
fn timed(
    kind: &'static str,
    adapter: &str,
    backend: &str,
    samples: u64,
    repeats: usize,
    mut once: impl FnMut() -> Result<f64, MapError>,
) -> Result<BenchRun, MapError> {
    let mut rows = timed_each(
        &[kind],
        adapter,
        backend,
        samples,
        repeats,
        &mut [()],
        |_| once(),
    )?;
    Ok(rows.remove(0))
}

/// Runs `once` on each of `items` (row `kinds[i]`) after one warm-up each, `repeats` times
/// in turn, so that a drift of the machine's speed falls on all of them alike.
fn timed_each<T>(
    kinds: &[&'static str],
    adapter: &str,
    backend: &str,
    samples: u64,
    repeats: usize,
    items: &mut [T],
    mut once: impl FnMut(&mut T) -> Result<f64, MapError>,
) -> Result<Vec<BenchRun>, MapError> {
    for item in items.iter_mut() {
        once(item)?;
    }
    let mut times = vec![Vec::with_capacity(repeats); items.len()];
    for _ in 0..repeats {
        for (item, item_times) in items.iter_mut().zip(&mut times) {
            item_times.push(once(item)?);
        }
    }
    Ok(kinds
        .iter()
        .zip(&mut times)
        .map(|(kind, item_times)| row(kind, adapter, backend, samples, item_times))
        .collect())
}

impl BenchRun {
    /// A row of `samples` samples with no time yet and no derived value.
    pub fn new(kind: &'static str, adapter: &str, backend: &str, samples: u64) -> Self {
        row(kind, adapter, backend, samples, &mut [f64::NAN])
    }
}

/// The row of `times` (s) of `samples` each.
fn row(
    kind: &'static str,
    adapter: &str,
    backend: &str,
    samples: u64,
    times: &mut [f64],
) -> BenchRun {
    let (median_s, min_s, max_s) = stats(times);
    BenchRun {
        kind,
        adapter: adapter.to_string(),
        backend: backend.to_string(),
        shape: None,
        op: None,
        samples,
        median_s,
        min_s,
        max_s,
        samples_per_s: samples as f64 / median_s,
        flops_per_sample: None,
        roofline_samples_per_s: None,
        roofline_fraction: None,
        gflops: None,
        designs_per_s: None,
        vs_cpu: None,
        accel_mm_s2: None,
        time_vs_summary: None,
        evaluated_fraction: None,
        reachable_fraction: None,
        readback_s: None,
        readback_memcpy_fraction: None,
        memcpy_fraction: None,
        gbytes_per_s: None,
        phases: None,
    }
}

/// (evaluation seconds, readback seconds, path counts) of one map; `evaluated` is filled in
/// by the caller.
fn map_run(
    evaluator: &mut dyn Evaluator,
    model: &Model,
    grid: &GridSpec,
    full: bool,
    dynamics: Option<&MapDynamics>,
) -> Result<(f64, f64, PathCounts), MapError> {
    let options = MapOptions {
        dynamics: dynamics.copied(),
        ..MapOptions::unlimited(Thresholds::default(), full)
    };
    let map = compute_map(evaluator, model, grid, &options, &NoProgress)?;
    let counts = PathCounts {
        samples: grid.len(),
        evaluated: grid.len(),
        reachable: map.layers.iter().map(LayerStats::reachable).sum(),
        assembly: map
            .layers
            .iter()
            .map(|layer| layer.count(ASSEMBLY_MODE))
            .sum(),
    };
    Ok((map.seconds, map.readback_seconds, counts))
}

const ASSEMBLY_MODE: usize = layer_reduction_index("assembly_mode");

/// Designs of the sweep row: the igus family with rod lengths 380 … 420 mm.
pub const SWEEP_DESIGNS: usize = 32;

fn sweep_family(model: &Model) -> Result<Vec<Model>, GeometryError> {
    (0..SWEEP_DESIGNS)
        .map(|i| {
            let rod_length = 380.0 + 40.0 * i as f64 / (SWEEP_DESIGNS - 1) as f64;
            Model::new(&Geometry {
                rod_length,
                ..model.geometry.clone()
            })
        })
        .collect()
}

/// Every run of `deltaspace bench` on about `size`³ samples of the igus preset's default
/// box, with a summary_accel run at `accel` mm/s² (igus masses) when given; returns the grid
/// with the runs.
pub fn run_igus(
    size: u32,
    repeats: usize,
    accel: Option<f64>,
) -> Result<(GridSpec, Vec<BenchRun>), Error> {
    let geometry = Geometry::igus_delta_360();
    let model = Model::new(&geometry)?;
    let dynamics = map_dynamics(&geometry, accel, None, MAP_DYNAMICS_NAMES)?;
    let coarse = snapped_default_box(&model, 1.0);
    let step = step_for_samples(&coarse, (size as u64).pow(3));
    let grid = GridSpec::from_box(snapped_default_box(&model, step), step)?;
    let runs = run(&model, &grid, repeats, dynamics.as_ref())?;
    Ok((grid, runs))
}

/// One map run of a group timed together: its evaluator, the dynamics it computes and the
/// path counts of its last repeat.
struct MapSlot {
    kind: &'static str,
    gpu: GpuEvaluator,
    dynamics: Option<MapDynamics>,
    counts: PathCounts,
    /// Each run's readback seconds, the warm-up's first.
    readbacks: Vec<f64>,
}

/// Every run of `deltaspace bench` on `grid` for the igus preset `model`; with `dynamics`,
/// a summary_accel run beside the summary run.
pub fn run(
    model: &Model,
    grid: &GridSpec,
    repeats: usize,
    dynamics: Option<&MapDynamics>,
) -> Result<Vec<BenchRun>, Error> {
    let samples = grid.len();
    let mut runs = Vec::new();
    let mut cpu_runs = cpu_rows(model, grid, repeats)?;
    let cpu_rate = cpu_runs[1].samples_per_s;
    let memcpy = memcpy_row(samples, repeats)?;
    // The bound uses the floor's fastest run, as the compute ceilings do.
    let memcpy_bytes_per_s =
        2.0 * (samples * FULL_MAP_BYTES_PER_SAMPLE) as f64 / memcpy.min_s / 1e9;
    for run in cpu_runs.iter_mut().filter(|run| run.kind == "cpu_full") {
        run.memcpy_fraction = Some(run.samples_per_s / memcpy.samples_per_s);
    }
    for ctx in GpuContext::all().map_err(MapError::from)? {
        let ctx = ctx.map_err(MapError::from)?;
        let label = ctx.adapter.name.clone();
        let backend = ctx.adapter.backend.clone();
        let ceiling = Ceiling::new(ctx.clone(), 1024).map_err(MapError::from)?;
        let flops = ceiling.flops() as f64;
        let mut ceiling_run = timed("ceiling", &label, &backend, ceiling.ops(), repeats, || {
            Ok(ceiling.run()?)
        })?;
        let gflops = flops / ceiling_run.median_s / 1e9;
        ceiling_run.gflops = Some(gflops);
        // The bound uses the calibration kernels' fastest run: they measure what the hardware
        // can do, and a slower run only means it was busy.
        let best_gflops = flops / ceiling_run.min_s / 1e9;
        ceiling_run.op = Some(CeilingOp::Fma.name());
        let mut op_runs = Vec::new();
        for op in &CeilingOp::ALL[1..] {
            let kernel = Ceiling::with_op(ctx.clone(), 256, *op).map_err(MapError::from)?;
            let mut op_run = timed("ceiling", &label, &backend, kernel.ops(), repeats, || {
                Ok(kernel.run()?)
            })?;
            op_run.gflops = Some(kernel.flops() as f64 / op_run.median_s / 1e9);
            op_run.op = Some(op.name());
            op_runs.push(op_run);
        }
        let tile = TileShape::for_adapter(&ctx.adapter.device_type);
        for (kind, full) in [("summary", false), ("full", true)] {
            let mut floor_eval = GpuEvaluator::memory_floor(ctx.clone()).map_err(MapError::from)?;
            let mut floor = timed("floor", &label, &backend, samples, repeats, || {
                Ok(map_run(&mut floor_eval, model, grid, full, None)?.0)
            })?;
            floor.shape = Some(kind);
            // The summary_accel run shares the summary's floor: the same dispatch, and
            // its dynamics reductions add one more set of workgroup atomics at most.
            let accel = dynamics
                .filter(|_| !full)
                .map(|d| ("summary_accel", Some(*d)));
            let mut slots = [(kind, None)]
                .into_iter()
                .chain(accel)
                .map(|(kind, dynamics)| {
                    Ok(MapSlot {
                        kind,
                        gpu: GpuEvaluator::new(ctx.clone())?,
                        dynamics,
                        counts: PathCounts::default(),
                        readbacks: Vec::new(),
                    })
                })
                .collect::<Result<Vec<_>, GpuError>>()
                .map_err(MapError::from)?;
            let kinds: Vec<_> = slots.iter().map(|slot| slot.kind).collect();
            let timed_runs = timed_each(
                &kinds,
                &label,
                &backend,
                samples,
                repeats,
                &mut slots,
                |slot| {
                    slot.gpu.take_summary_samples_evaluated();
                    let (seconds, readback, mut counts) =
                        map_run(&mut slot.gpu, model, grid, full, slot.dynamics.as_ref())?;
                    if !full {
                        counts.evaluated = slot.gpu.take_summary_samples_evaluated();
                    }
                    slot.counts = counts;
                    slot.readbacks.push(readback);
                    Ok(seconds)
                },
            )?;
            let floor_best = samples as f64 / floor.min_s;
            let first_median = timed_runs[0].median_s;
            runs.push(floor);
            for (mut run, slot) in timed_runs.into_iter().zip(&slots) {
                let counts = slot.counts;
                let flops_per_sample = if full {
                    counts.full_flops()
                } else {
                    counts.summary_flops(tile, slot.dynamics.is_some())
                };
                let roofline = floor_best.min(best_gflops * 1e9 / flops_per_sample);
                run.flops_per_sample = Some(flops_per_sample);
                run.roofline_samples_per_s = Some(roofline);
                run.roofline_fraction = Some(run.samples_per_s / roofline);
                run.vs_cpu = Some(run.samples_per_s / cpu_rate);
                run.evaluated_fraction = Some(counts.evaluated as f64 / counts.samples as f64);
                run.reachable_fraction = Some(counts.reachable as f64 / counts.samples as f64);
                if let Some(d) = slot.dynamics {
                    run.accel_mm_s2 = Some(d.accel_mm_s2);
                    run.time_vs_summary = Some(run.median_s / first_median);
                }
                if full {
                    let mut readbacks = slot.readbacks[1..].to_vec();
                    let readback = stats(&mut readbacks).0;
                    run.readback_s = Some(readback);
                    run.memcpy_fraction = Some(run.samples_per_s / memcpy.samples_per_s);
                    let moved = (samples * READBACK_BYTES_PER_SAMPLE) as f64 / readback;
                    run.readback_memcpy_fraction =
                        Some(moved / (memcpy_bytes_per_s * 1e9).max(f64::MIN_POSITIVE));
                }
                runs.push(run);
            }
        }
        runs.push(ceiling_run);
        runs.extend(op_runs);
        let family = sweep_family(model)?;
        let designs: Vec<&Model> = family.iter().collect();
        let mut sweeper = SummaryKernel::new(ctx.clone()).map_err(MapError::from)?;
        let mut sweep = timed(
            "sweep",
            &label,
            &backend,
            samples * SWEEP_DESIGNS as u64,
            repeats,
            || {
                let start = std::time::Instant::now();
                sweeper.evaluate_batch(&designs, grid, Thresholds::default(), None)?;
                Ok(start.elapsed().as_secs_f64())
            },
        )?;
        sweep.designs_per_s = Some(SWEEP_DESIGNS as f64 / sweep.median_s);
        runs.push(sweep);
    }
    runs.extend(cpu_runs);
    let mut decode = decode_row(samples, repeats)?;
    decode.readback_memcpy_fraction = Some(
        (samples * READBACK_BYTES_PER_SAMPLE) as f64 / decode.median_s / (memcpy_bytes_per_s * 1e9),
    );
    runs.push(memcpy);
    runs.push(decode);
    Ok(runs)
}

/// The readback and decode alone, without a device: a full map's per-sample words (as the
/// kernel leaves them in staging, warm) copied into fresh arrays by the very code that
/// copies a slab (`columns::copy_samples`), first touch of the arrays' pages included, as a
/// map pays it; `readback_memcpy_fraction` is its bytes per second over the memcpy floor's.
fn decode_row(samples: u64, repeats: usize) -> Result<BenchRun, Error> {
    let words = deltaspace_map::sample_words(false, false);
    let staged: Vec<u8> = (0..samples as usize * words * 4)
        .map(|i| if i % 4 == 3 { 0x3f } else { i as u8 })
        .collect();
    let adapter = format!("host memory, {} threads", rayon::current_num_threads());
    let run = timed("decode", &adapter, "cpu", samples, repeats, || {
        let mut arrays = deltaspace_map::MapArrays::try_zeroed(samples as usize, false, false)
            .map_err(|_| MapError::OutOfMemory {
                what: "the decode row's arrays",
                mib: (samples * FULL_MAP_BYTES_PER_SAMPLE).div_ceil(1 << 20),
            })?;
        // The whole arrays as one slab's columns.
        let columns = deltaspace_map::SlabColumns {
            reasons: &mut arrays.reasons,
            metrics: arrays.metrics.iter_mut().map(Vec::as_mut_slice).collect(),
            roundtrip: None,
            dynamics: Vec::new(),
            joints: None,
        };
        let started = std::time::Instant::now();
        crate::columns::copy_samples(&staged, samples as usize, false, columns);
        let seconds = started.elapsed().as_secs_f64();
        std::hint::black_box(&arrays);
        Ok(seconds)
    })?;
    Ok(run)
}

/// Bytes a full map's readback moves per sample: the staging's values read (reasons and
/// metrics, a word each) and the host arrays' bytes written.
const READBACK_BYTES_PER_SAMPLE: u64 =
    4 * deltaspace_map::sample_words(false, false) as u64 + FULL_MAP_BYTES_PER_SAMPLE;

/// The memcpy floor: the full map's host bytes ([`FULL_MAP_BYTES_PER_SAMPLE`] a sample)
/// copied once, on every thread; `samples_per_s` is the samples whose bytes it copies per
/// second, `gbytes_per_s` what it moves (read plus write).
fn memcpy_row(samples: u64, repeats: usize) -> Result<BenchRun, MapError> {
    let mut floor = MemcpyFloor::new((samples * FULL_MAP_BYTES_PER_SAMPLE) as usize);
    let adapter = format!("host memory, {} threads", rayon::current_num_threads());
    let mut run = timed("memcpy", &adapter, "cpu", samples, repeats, || {
        Ok(floor.run())
    })?;
    run.gbytes_per_s = Some(2.0 * floor.bytes() as f64 / run.median_s / 1e9);
    Ok(run)
}

/// The CPU rows: its f64 FMA ceiling ("cpu_ceiling", both cores), the summary-only map
/// ("cpu") and the full map ("cpu_full", `vs_cpu` its rate over the summary's), each map with
/// its flops per sample and fraction of the ceiling's bound.
fn cpu_rows(model: &Model, grid: &GridSpec, repeats: usize) -> Result<Vec<BenchRun>, Error> {
    let samples = grid.len();
    let adapter = format!("f64 reference, {} threads", rayon::current_num_threads());
    let ceiling = CpuCeiling::new();
    let mut ceiling_run = timed(
        "cpu_ceiling",
        &adapter,
        "cpu",
        ceiling.ops(),
        repeats,
        || Ok(ceiling.run()),
    )?;
    ceiling_run.gflops = Some(ceiling.flops() as f64 / ceiling_run.median_s / 1e9);
    ceiling_run.op = Some(CeilingOp::Fma.name());
    let best_gflops = ceiling.flops() as f64 / ceiling_run.min_s / 1e9;
    let evaluated = CpuEvaluator::summary_samples_evaluated(model, grid);
    let mut runs = vec![ceiling_run];
    let mut summary_rate = None;
    for (kind, full) in [("cpu", false), ("cpu_full", true)] {
        let mut counts = PathCounts::default();
        let mut run = timed(kind, &adapter, "cpu", samples, repeats, || {
            let (seconds, _, map_counts) = map_run(&mut CpuEvaluator, model, grid, full, None)?;
            counts = map_counts;
            Ok(seconds)
        })?;
        let flops_per_sample = if full {
            counts.full_flops()
        } else {
            counts.evaluated = evaluated;
            counts.cpu_summary_flops(CPU_TILE_SAMPLES)
        };
        let roofline = best_gflops * 1e9 / flops_per_sample;
        run.flops_per_sample = Some(flops_per_sample);
        run.roofline_samples_per_s = Some(roofline);
        run.roofline_fraction = Some(run.samples_per_s / roofline);
        run.evaluated_fraction = Some(counts.evaluated as f64 / counts.samples as f64);
        run.reachable_fraction = Some(counts.reachable as f64 / counts.samples as f64);
        let rate = *summary_rate.get_or_insert(run.samples_per_s);
        run.vs_cpu = Some(run.samples_per_s / rate);
        runs.push(run);
    }
    Ok(runs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn path_counts_weight_each_kernel_path() {
        let counts = PathCounts {
            samples: 1000,
            evaluated: 300,
            reachable: 180,
            assembly: 20,
        };
        // 180 reachable, 20 assembly-rejected, 100 leg-rejected, 700 in skipped tiles.
        // CPU tile: 8 invocations of 32 rows, each running the tile's box test.
        let tile = TileShape::for_adapter("Cpu");
        let summary = (180.0 * 672.0 + 20.0 * 189.0 + 100.0 * 78.0) / 1000.0 + 350.0 * 8.0 / 256.0;
        assert!((counts.summary_flops(tile, false) - summary).abs() < 1e-9);
        // With dynamics, only the reachable samples' path grows, by dynamics_at_rest's 506.
        let accel = summary + 180.0 * 506.0 / 1000.0;
        assert!((counts.summary_flops(tile, true) - accel).abs() < 1e-9);
        let full = (180.0 * 694.0 + 20.0 * 189.0 + 800.0 * 139.0) / 1000.0;
        assert!((counts.full_flops() - full).abs() < 1e-9);
        // Skipping tiles lowers the summary count; a full map evaluates everything.
        let unskipped = PathCounts {
            evaluated: 1000,
            ..counts
        };
        assert!(unskipped.summary_flops(tile, false) > counts.summary_flops(tile, false));
    }
}
