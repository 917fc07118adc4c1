//! `deltaspace bench`: every map path timed side by side in one process, against two
//! calibration kernels per adapter that bound what the hardware can do on this grid.
//!
//! A map run's flops per sample are counted from its kernel path by path ([`flops`]) and
//! weighted by how many samples took each path in that very run: the summary kernel reports
//! how many samples it evaluated (the rest were in tiles its box test skipped), and the map's
//! reductions give the reachable and assembly-mode counts. The roofline bound of a map run is
//! the smaller of its floor's samples/s and the FMA ceiling ÷ flops per sample, both from the
//! calibration kernels' fastest run; the map's own rate is its median. Beside it each GPU map
//! row has `ceiling_beside_fraction`: an FMA ceiling dispatch is timed right after each of the
//! map's repeats, and the row keeps the median of the map's GFLOP/s over that ceiling's, a
//! compute fraction that holds where the machine's speed moves between one row and the next.
//!
//! With an acceleration (`bench --accel`) a third map run, "summary_accel", is the same
//! summary-only map with every reachable sample's dynamics at rest (igus masses), its repeats
//! interleaved with the kinematics summary run's so that the machine's drift falls on both.

use deltaspace_map::contract::MapDynamics;
use deltaspace_map::jobs::{map_dynamics, MAP_DYNAMICS_NAMES};
use deltaspace_map::{Error, GpuError, MapError, Progress, Thresholds, FULL_MAP_BYTES_PER_SAMPLE};
use deltaspace_model::{
    snapped_default_box, step_for_samples, Geometry, GeometryError, GridSpec, Model,
};

pub use crate::bench_rotary::{rotary_case, ROTARY_PRESET};
pub use crate::bench_rows::{flops, stats, BenchRun, PathCounts};

use crate::bench_host::{
    cpu_rows, decode_row, first_touch_row, memcpy_row, READBACK_BYTES_PER_SAMPLE,
};
use crate::bench_rotary;
use crate::bench_rows::{map_run, timed, timed_each};
use crate::ceiling::{Ceiling, CeilingOp};
use crate::summary_kernel::{SummaryKernel, TileShape};
use crate::{GpuContext, GpuEvaluator};

/// Designs of the sweep row: the igus family with rod lengths 380 … 420 mm.
pub const SWEEP_DESIGNS: usize = 32;

fn sweep_family(model: &Model) -> Result<Vec<Model>, GeometryError> {
    (0..SWEEP_DESIGNS)
        .map(|i| {
            let rod_length = 380.0 + 40.0 * i as f64 / (SWEEP_DESIGNS - 1) as f64;
            let mut geometry = model.geometry();
            geometry.set_rod_length(rod_length);
            Model::new(&geometry)
        })
        .collect()
}

/// Host memory per sample of the bench at its peak, bytes: a GPU full map's host arrays and
/// the device's records and two staging buffers of a word a value (llvmpipe keeps device
/// memory in host memory), 130 bytes, and a quarter more. Measured: 130 and 135 bytes a
/// sample (peak RSS less `--size 60`'s, at `--size 180` and `300`).
pub const PEAK_BYTES_PER_SAMPLE: u64 =
    (FULL_MAP_BYTES_PER_SAMPLE + 3 * 4 * deltaspace_map::sample_words(false, false) as u64) * 5 / 4;

/// Host memory of the bench beside its samples, bytes: the process, the adapters' drivers and
/// compiled kernels (150–200 MiB were measured on llvmpipe at `--size 16` and `60`; a
/// machine with a GPU driver as well loads more).
pub const BASE_BYTES: u64 = 384 << 20;

/// The bench's igus grid: about `size`³ samples over the preset's default box.
pub fn igus_grid(size: u32) -> Result<GridSpec, Error> {
    let model = Model::new(&Geometry::igus_delta_360())?;
    let coarse = snapped_default_box(&model, 1.0);
    let step = step_for_samples(&coarse, (size as u64).pow(3));
    Ok(GridSpec::from_box(snapped_default_box(&model, step), step)?)
}

/// The estimated peak host memory of `deltaspace bench --size size`, bytes.
pub fn estimated_peak_bytes(size: u32) -> Result<u64, Error> {
    let samples = igus_grid(size)?.len();
    Ok(samples
        .saturating_mul(PEAK_BYTES_PER_SAMPLE)
        .saturating_add(BASE_BYTES))
}

/// Every run of `deltaspace bench` on about `size`³ samples of the igus preset's default
/// box, with a summary_accel run at `accel` mm/s² (igus masses) when given, and the
/// rotary_summary run on about as many samples of the irb360-class preset's; returns the
/// two grids (igus, rotary) with the runs. `progress` counts the rows as they are timed.
pub fn run_igus(
    size: u32,
    repeats: usize,
    accel: Option<f64>,
    progress: &dyn Progress,
) -> Result<(GridSpec, GridSpec, Vec<BenchRun>), Error> {
    let geometry = Geometry::igus_delta_360();
    let model = Model::new(&geometry)?;
    let dynamics = map_dynamics(&geometry, accel, None, MAP_DYNAMICS_NAMES)?;
    let grid = igus_grid(size)?;
    let (rotary_model, rotary_grid) = bench_rotary::rotary_case(grid.len())?;
    let rotary = (&rotary_model, &rotary_grid);
    let runs = run(
        &model,
        &grid,
        Some(rotary),
        repeats,
        dynamics.as_ref(),
        progress,
    )?;
    Ok((grid, rotary_grid, runs))
}

/// Workgroups of the FMA ceiling timed beside each map repeat (a quarter of the roofline's
/// ceiling, about a summary map's time on llvmpipe).
const BESIDE_WORKGROUPS: u32 = 256;

/// One map run of a group timed together: its evaluator, robot and grid, the dynamics it
/// computes and the path counts of its last repeat.
struct MapSlot<'a> {
    kind: &'static str,
    model: &'a Model,
    grid: &'a GridSpec,
    gpu: GpuEvaluator,
    dynamics: Option<MapDynamics>,
    counts: PathCounts,
    /// Each run's readback seconds, the warm-up's first.
    readbacks: Vec<f64>,
    /// Each run's seconds and the GFLOP/s of the FMA ceiling timed right after it, the
    /// warm-up's first.
    seconds: Vec<f64>,
    beside: Vec<f64>,
}

/// The median over a slot's repeats (its warm-up left out) of the map's GFLOP/s over the FMA
/// ceiling's timed right after it: the compute fraction at the moment of each repeat, where
/// the machine's speed moves between rows (a VM's second core that comes and goes).
fn beside_fraction(slot: &MapSlot, flops_per_sample: f64) -> Option<f64> {
    let gflops = slot.grid.len() as f64 * flops_per_sample / 1e9;
    let mut fractions: Vec<f64> = (slot.seconds.iter().zip(&slot.beside))
        .skip(1)
        .map(|(seconds, ceiling)| gflops / seconds / ceiling)
        .collect();
    (!fractions.is_empty()).then(|| stats(&mut fractions).0)
}

/// Rows that `run` times with no adapter: the CPU's (cpu_ceiling, cpu, cpu_full) and the
/// host memory's (memcpy, decode, first_touch).
const HOST_ROWS: u64 = 6;

/// Rows that `run` times on each adapter: a ceiling per [`CeilingOp`], the summary and full
/// maps with their floors, the sweep, and the optional rows (the rotary map and its floor,
/// the summary_accel map).
fn adapter_rows(rotary: bool, dynamics: bool) -> u64 {
    CeilingOp::ALL.len() as u64 + 2 * 2 + 1 + 2 * rotary as u64 + dynamics as u64
}

/// The rows timed so far, reported to a [`Progress`] as one task.
struct RowCount<'a> {
    progress: &'a dyn Progress,
    done: u64,
}

impl RowCount<'_> {
    fn add(&mut self, rows: usize) {
        if rows > 0 {
            self.done += rows as u64;
            self.progress.set(self.done);
        }
    }
}

/// Every run of `deltaspace bench` on `grid` for the igus preset `model`; with `dynamics`,
/// a summary_accel run beside the summary run; with `rotary` (a rotary model and its grid),
/// a rotary_summary run beside it too, compared with the summary run. `progress` has one
/// task, "bench", of as many rows as are returned.
pub fn run(
    model: &Model,
    grid: &GridSpec,
    rotary: Option<(&Model, &GridSpec)>,
    repeats: usize,
    dynamics: Option<&MapDynamics>,
    progress: &dyn Progress,
) -> Result<Vec<BenchRun>, Error> {
    let contexts = GpuContext::all().map_err(MapError::from)?;
    let total =
        HOST_ROWS + contexts.len() as u64 * adapter_rows(rotary.is_some(), dynamics.is_some());
    progress.start("bench", "rows", total);
    let runs = rows(model, grid, rotary, repeats, dynamics, contexts, progress);
    progress.finish();
    runs
}

fn rows(
    model: &Model,
    grid: &GridSpec,
    rotary: Option<(&Model, &GridSpec)>,
    repeats: usize,
    dynamics: Option<&MapDynamics>,
    contexts: Vec<Result<GpuContext, GpuError>>,
    progress: &dyn Progress,
) -> Result<Vec<BenchRun>, Error> {
    let samples = grid.len();
    let mut count = RowCount { progress, done: 0 };
    let mut runs = Vec::new();
    let mut cpu_runs = cpu_rows(model, grid, repeats)?;
    count.add(cpu_runs.len());
    let cpu_rate = cpu_runs[1].samples_per_s;
    let memcpy = memcpy_row(samples, repeats)?;
    count.add(1);
    // The bound uses the floor's fastest run, as the compute ceilings do.
    let memcpy_bytes_per_s =
        2.0 * (samples * FULL_MAP_BYTES_PER_SAMPLE) as f64 / memcpy.min_s / 1e9;
    for run in cpu_runs.iter_mut().filter(|run| run.kind == "cpu_full") {
        run.memcpy_fraction = Some(run.samples_per_s / memcpy.samples_per_s);
    }
    for ctx in contexts {
        let ctx = ctx.map_err(MapError::from)?;
        let label = ctx.adapter.name.clone();
        let backend = ctx.adapter.backend.clone();
        let ceiling = Ceiling::new(ctx.clone(), 1024).map_err(MapError::from)?;
        let flops = ceiling.flops() as f64;
        let mut ceiling_run = timed("ceiling", &label, &backend, ceiling.ops(), repeats, || {
            Ok(ceiling.run()?)
        })?;
        count.add(1);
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
            count.add(1);
        }
        let tile = TileShape::for_adapter(&ctx.adapter);
        let beside = Ceiling::new(ctx.clone(), BESIDE_WORKGROUPS).map_err(MapError::from)?;
        for (kind, full) in [("summary", false), ("full", true)] {
            let mut floor_eval = GpuEvaluator::memory_floor(ctx.clone()).map_err(MapError::from)?;
            let mut floor = timed("floor", &label, &backend, samples, repeats, || {
                Ok(map_run(&mut floor_eval, model, grid, full, None)?.0)
            })?;
            floor.shape = Some(kind);
            count.add(1);
            // The summary_accel run shares the summary's floor: the same dispatch, and
            // its dynamics reductions add one more set of workgroup atomics at most.
            let accel = dynamics
                .filter(|_| !full)
                .map(|d| ("summary_accel", Some(*d), model, grid));
            // The rotary summary map is timed in the same group, so that the machine's drift
            // falls on it and on the linear summary alike; its floor is its own grid's.
            let rotary = rotary.filter(|_| !full);
            let rotary_floor = match rotary {
                Some((rotary_model, rotary_grid)) => Some(bench_rotary::floor_row(
                    &ctx,
                    rotary_model,
                    rotary_grid,
                    repeats,
                )?),
                None => None,
            };
            let rotary_slot = rotary.map(|(m, g)| (bench_rotary::KIND, None, m, g));
            let mut slots = [(kind, None, model, grid)]
                .into_iter()
                .chain(accel)
                .chain(rotary_slot)
                .map(|(kind, dynamics, model, grid)| {
                    Ok(MapSlot {
                        kind,
                        model,
                        grid,
                        gpu: GpuEvaluator::new(ctx.clone())?,
                        dynamics,
                        counts: PathCounts::default(),
                        readbacks: Vec::new(),
                        seconds: Vec::new(),
                        beside: Vec::new(),
                    })
                })
                .collect::<Result<Vec<_>, GpuError>>()
                .map_err(MapError::from)?;
            count.add(rotary_floor.iter().len());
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
                    let (seconds, readback, mut counts) = map_run(
                        &mut slot.gpu,
                        slot.model,
                        slot.grid,
                        full,
                        slot.dynamics.as_ref(),
                    )?;
                    if !full {
                        counts.evaluated = slot.gpu.take_summary_samples_evaluated();
                    }
                    slot.counts = counts;
                    slot.readbacks.push(readback);
                    slot.seconds.push(seconds);
                    let ceiling_s = beside.run()?;
                    slot.beside.push(beside.flops() as f64 / ceiling_s / 1e9);
                    Ok(seconds)
                },
            )?;
            count.add(timed_runs.len());
            let floor_best = samples as f64 / floor.min_s;
            let first_median = timed_runs[0].median_s;
            runs.push(floor);
            runs.extend(rotary_floor.clone());
            for (mut run, slot) in timed_runs.into_iter().zip(&slots) {
                let counts = slot.counts;
                if let (Some(rotary_floor), true) = (&rotary_floor, slot.kind == bench_rotary::KIND)
                {
                    bench_rotary::finish_row(&mut run, counts, tile, rotary_floor, best_gflops);
                    run.ceiling_beside_fraction =
                        run.flops_per_sample.and_then(|f| beside_fraction(slot, f));
                    runs.push(run);
                    continue;
                }
                let flops_per_sample = if full {
                    counts.full_flops()
                } else {
                    counts.summary_flops(tile, slot.dynamics.is_some())
                };
                let roofline = floor_best.min(best_gflops * 1e9 / flops_per_sample);
                run.flops_per_sample = Some(flops_per_sample);
                run.roofline_samples_per_s = Some(roofline);
                run.roofline_fraction = Some(run.samples_per_s / roofline);
                run.ceiling_beside_fraction = beside_fraction(slot, flops_per_sample);
                run.vs_cpu = Some(run.samples_per_s / cpu_rate);
                run.evaluated_fraction = Some(counts.evaluated as f64 / counts.samples as f64);
                run.reachable_fraction = Some(counts.reachable as f64 / counts.samples as f64);
                if !full {
                    run.evaluated_per_s =
                        Some(run.samples_per_s * counts.evaluated as f64 / counts.samples as f64);
                }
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
        count.add(1);
    }
    bench_rotary::compare_with_linear(&mut runs);
    runs.extend(cpu_runs);
    let mut decode = decode_row(grid, repeats)?;
    count.add(1);
    decode.readback_memcpy_fraction = Some(
        (samples * READBACK_BYTES_PER_SAMPLE) as f64 / decode.median_s / (memcpy_bytes_per_s * 1e9),
    );
    runs.push(memcpy);
    runs.push(decode);
    runs.push(first_touch_row(samples, repeats)?);
    count.add(1);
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
        let tile = TileShape::for_cpu(8);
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
