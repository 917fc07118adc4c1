//! `deltaspace bench`'s host rows, beside the adapters' (bench.rs): the CPU maps against a
//! CPU FMA ceiling, the memcpy floor of a full map's host bytes, and the readback and decode
//! alone.

use deltaspace_map::{CpuEvaluator, Error, MapError, CPU_TILE_SAMPLES, FULL_MAP_BYTES_PER_SAMPLE};
use deltaspace_model::{GridSpec, Model};

use crate::bench_rows::{map_run, timed, BenchRun, PathCounts};
use crate::ceiling::CeilingOp;
use crate::cpu_ceiling::CpuCeiling;
use crate::memcpy_floor::{first_touch, MemcpyFloor};

/// The readback and decode alone, without a device: a full map of `grid`'s per-sample words
/// (as the kernel leaves them in staging, warm, each layer padded to an even count) copied
/// into new arrays by the very code that copies a slab (`columns::copy_samples`);
/// `readback_memcpy_fraction` is its bytes per second over the memcpy floor's. Like every map row, its arrays come from memory the
/// process has freed before (the bench keeps freed memory, `deltaspace bench`); what fresh
/// pages add is the [`first_touch_row`].
pub(crate) fn decode_row(grid: &GridSpec, repeats: usize) -> Result<BenchRun, Error> {
    let samples = grid.len();
    let words = deltaspace_map::sample_words(false, false);
    let layer_words = crate::columns::padded_layer_len(grid.layer_len()) as usize;
    let staged: Vec<u8> = (0..grid.nz() as usize * layer_words * words * 4)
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
        let layer_len = grid.layer_len() as usize;
        crate::columns::copy_samples(&staged, layer_len, false, columns);
        let seconds = started.elapsed().as_secs_f64();
        std::hint::black_box(&arrays);
        Ok(seconds)
    })?;
    Ok(run)
}

/// The first touch of a full map's host bytes in fresh pages ([`first_touch`]): what a map
/// run on its own (the `main` row, a new process) pays on top of the map rows, whose arrays
/// reuse memory the process freed. `gbytes_per_s` is the bytes made resident per second.
pub(crate) fn first_touch_row(samples: u64, repeats: usize) -> Result<BenchRun, MapError> {
    let bytes = (samples * FULL_MAP_BYTES_PER_SAMPLE) as usize;
    let adapter = format!("host memory, {} threads", rayon::current_num_threads());
    let mut run = timed("first_touch", &adapter, "cpu", samples, repeats, || {
        first_touch(bytes).ok_or(MapError::OutOfMemory {
            what: "the first_touch row's mapping",
            mib: (bytes as u64).div_ceil(1 << 20),
        })
    })?;
    run.gbytes_per_s = Some(bytes as f64 / run.median_s / 1e9);
    Ok(run)
}

/// Bytes a full map's readback moves per sample: the staging's values read (reasons and
/// metrics, a word each) and the host arrays' bytes written.
pub(crate) const READBACK_BYTES_PER_SAMPLE: u64 =
    4 * deltaspace_map::sample_words(false, false) as u64 + FULL_MAP_BYTES_PER_SAMPLE;

/// The memcpy floor: the full map's host bytes ([`FULL_MAP_BYTES_PER_SAMPLE`] a sample)
/// copied once, on every thread; `samples_per_s` is the samples whose bytes it copies per
/// second, `gbytes_per_s` what it moves (read plus write).
pub(crate) fn memcpy_row(samples: u64, repeats: usize) -> Result<BenchRun, MapError> {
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
pub(crate) fn cpu_rows(
    model: &Model,
    grid: &GridSpec,
    repeats: usize,
) -> Result<Vec<BenchRun>, Error> {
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
