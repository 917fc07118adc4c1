//! `deltaspace bench`: every map path timed side by side in one process, against two
//! calibration kernels per adapter that bound what the hardware can do on this grid.
//!
//! Flops per sample are counted from shaders/kinematics.wgsl (`evaluate`) along the full
//! path of a reachable sample, counting an FMA as 2 and sqrt, division and inverseSqrt as 1
//! each (a SIMD machine pays the full path for a whole vector whenever one lane takes it):
//! grid position 6; per leg 43 (root 23, rod and cone test 20), × 3 = 129; assembly mode 50;
//! Jacobian rows 24; Jacobi SVD 3 sweeps × 3 rotations × 48 = 432; norms and lci 19;
//! reduction 2. The full-map kernel adds the ball-joint angle (atan2 form, ≈ 36).
//! An unreachable sample stops earlier: the summary kernel (sweep.wgsl) rejects it with the
//! three legs' roots alone (3 × 22 = 66) or skips its whole tile, and the full kernel
//! returns after the legs (≈ 135). A run's flops per sample are the mix of the two over the
//! grid (from the map's own reachable count), an upper bound where whole tiles are skipped.

use serde::Serialize;

use crate::errors::{CommandError, GeometryError, MapError};
use crate::geometry::Geometry;
use crate::gpu::ceiling::Ceiling;
use crate::gpu::sweep::GpuSweeper;
use crate::gpu::{GpuContext, GpuEvaluator};
use crate::grid::GridSpec;
use crate::kinematics::Model;
use crate::workspace::{compute_map, CpuEvaluator, Evaluator, MapOptions, Thresholds};

pub const FLOPS_PER_SAMPLE_SUMMARY: f64 = 662.0;
pub const FLOPS_PER_SAMPLE_FULL: f64 = 698.0;
pub const FLOPS_PER_UNREACHABLE_SUMMARY: f64 = 66.0;
pub const FLOPS_PER_UNREACHABLE_FULL: f64 = 135.0;

/// One row of `bench --json`'s `runs`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BenchRun {
    /// "summary" | "full" | "sweep" | "floor" | "ceiling" | "cpu".
    pub kind: &'static str,
    pub adapter: String,
    pub backend: String,
    /// For floor runs: the map whose dispatch shape and bytes they reproduce.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shape: Option<&'static str>,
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
    once()?;
    let mut times = (0..repeats)
        .map(|_| once())
        .collect::<Result<Vec<_>, _>>()?;
    let (median_s, min_s, max_s) = stats(&mut times);
    Ok(BenchRun {
        kind,
        adapter: adapter.to_string(),
        backend: backend.to_string(),
        shape: None,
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
    })
}

/// (evaluation seconds, reachable samples) of one map.
fn map_run(
    evaluator: &mut dyn Evaluator,
    model: &Model,
    grid: &GridSpec,
    full: bool,
) -> Result<(f64, u64), MapError> {
    let options = MapOptions {
        thresholds: Thresholds::default(),
        full,
        memory_limit_bytes: u64::MAX,
        progress: false,
    };
    let map = compute_map(evaluator, model, grid, &options)?;
    Ok((
        map.seconds,
        map.layers.iter().map(|layer| layer.reachable).sum(),
    ))
}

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

/// Every run of `deltaspace bench` on `grid` for the igus preset `model`.
pub fn run(model: &Model, grid: &GridSpec, repeats: usize) -> Result<Vec<BenchRun>, CommandError> {
    let samples = grid.len();
    let mut runs = Vec::new();
    let cpu = timed("cpu", "f64 reference", "cpu", samples, repeats, || {
        Ok(map_run(&mut CpuEvaluator, model, grid, false)?.0)
    })?;
    let cpu_rate = cpu.samples_per_s;
    for ctx in GpuContext::all() {
        let ctx = ctx.map_err(MapError::from)?;
        let label = ctx.adapter.name.clone();
        let backend = ctx.adapter.backend.clone();
        let ceiling = Ceiling::new(ctx.clone(), 1024).map_err(MapError::from)?;
        let flops = ceiling.flops() as f64;
        let mut ceiling_run = timed(
            "ceiling",
            &label,
            &backend,
            ceiling.flops() / FLOPS_PER_SAMPLE_SUMMARY as u64,
            repeats,
            || Ok(ceiling.run()?),
        )?;
        let gflops = flops / ceiling_run.median_s / 1e9;
        ceiling_run.gflops = Some(gflops);
        for (kind, full, reachable_flops, unreachable_flops) in [
            (
                "summary",
                false,
                FLOPS_PER_SAMPLE_SUMMARY,
                FLOPS_PER_UNREACHABLE_SUMMARY,
            ),
            (
                "full",
                true,
                FLOPS_PER_SAMPLE_FULL,
                FLOPS_PER_UNREACHABLE_FULL,
            ),
        ] {
            let mut floor_eval = GpuEvaluator::memory_floor(ctx.clone()).map_err(MapError::from)?;
            let mut floor = timed("floor", &label, &backend, samples, repeats, || {
                Ok(map_run(&mut floor_eval, model, grid, full)?.0)
            })?;
            floor.shape = Some(kind);
            let mut gpu = GpuEvaluator::new(ctx.clone()).map_err(MapError::from)?;
            let mut reachable = 0;
            let mut run = timed(kind, &label, &backend, samples, repeats, || {
                let (seconds, count) = map_run(&mut gpu, model, grid, full)?;
                reachable = count;
                Ok(seconds)
            })?;
            let fraction = reachable as f64 / samples as f64;
            let flops_per_sample =
                fraction * reachable_flops + (1.0 - fraction) * unreachable_flops;
            let roofline = floor.samples_per_s.min(gflops * 1e9 / flops_per_sample);
            run.flops_per_sample = Some(flops_per_sample);
            run.roofline_samples_per_s = Some(roofline);
            run.roofline_fraction = Some(run.samples_per_s / roofline);
            run.vs_cpu = Some(run.samples_per_s / cpu_rate);
            runs.push(floor);
            runs.push(run);
        }
        runs.push(ceiling_run);
        let family = sweep_family(model)?;
        let designs: Vec<&Model> = family.iter().collect();
        let mut sweeper = GpuSweeper::new(ctx.clone()).map_err(MapError::from)?;
        let mut sweep = timed(
            "sweep",
            &label,
            &backend,
            samples * SWEEP_DESIGNS as u64,
            repeats,
            || {
                let start = std::time::Instant::now();
                sweeper.evaluate_batch(&designs, grid, Thresholds::default())?;
                Ok(start.elapsed().as_secs_f64())
            },
        )?;
        sweep.designs_per_s = Some(SWEEP_DESIGNS as f64 / sweep.median_s);
        runs.push(sweep);
    }
    runs.push(cpu);
    Ok(runs)
}
