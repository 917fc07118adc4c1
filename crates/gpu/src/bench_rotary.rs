//! The `rotary_summary` row of `deltaspace bench`: a summary-only map of the irb360-class
//! preset (a rotary delta, shaders/kinematics_rotary.wgsl) on about as many samples of its
//! default box as the igus grid has, timed in the linear summary map's group (the same
//! warm-up and repeats, interleaved), with its own memory floor, its flops per sample from
//! [`flops::rotary`](crate::bench_rows::flops::rotary) weighted by the paths its samples
//! took, and two comparisons with the same adapter's linear summary row: samples evaluated
//! per second over the linear map's, and the difference of the roofline fractions.

use deltaspace_map::{Error, MapError};
use deltaspace_model::{
    default_box, snapped_default_box, step_for_samples, Architecture, Geometry, GridSpec, Model,
};

use crate::bench_rows::{map_run, timed, BenchRun, PathCounts};
use crate::summary_kernel::TileShape;
use crate::{GpuContext, GpuEvaluator};

/// The row's kind.
pub(crate) const KIND: &str = "rotary_summary";

/// The rotary preset the row maps.
pub const ROTARY_PRESET: &str = "irb360-class";

/// The [`ROTARY_PRESET`] robot and a grid over its default box with a step that gives about
/// `samples` samples.
pub fn rotary_case(samples: u64) -> Result<(Model, GridSpec), Error> {
    let geometry = Geometry::preset(ROTARY_PRESET).expect("irb360-class is a preset");
    let model = Model::new(&geometry)?;
    let step = step_for_samples(&default_box(&model), samples);
    let grid = GridSpec::from_box(snapped_default_box(&model, step), step)?;
    Ok((model, grid))
}

/// The memory floor of the rotary summary map: its dispatch and reductions on its grid with
/// no kinematics.
pub(crate) fn floor_row(
    ctx: &GpuContext,
    model: &Model,
    grid: &GridSpec,
    repeats: usize,
) -> Result<BenchRun, MapError> {
    let label = ctx.adapter.name.clone();
    let backend = ctx.adapter.backend.clone();
    let mut floor_eval = GpuEvaluator::memory_floor(ctx.clone())?;
    let mut floor = timed("floor", &label, &backend, grid.len(), repeats, || {
        Ok(map_run(&mut floor_eval, model, grid, false, None)?.0)
    })?;
    floor.shape = Some(KIND);
    Ok(floor)
}

/// Completes the rotary summary row `run`, timed in the linear summary's group (whose
/// sample count it carries): its own samples, flops per sample from `counts`, its roofline
/// (the smaller of its floor's fastest rate and `best_gflops` ÷ flops) and fractions.
pub(crate) fn finish_row(
    run: &mut BenchRun,
    counts: PathCounts,
    tile: TileShape,
    floor: &BenchRun,
    best_gflops: f64,
) {
    run.samples = counts.samples;
    run.samples_per_s = counts.samples as f64 / run.median_s;
    let flops_per_sample = counts
        .summary_flops_for(Architecture::RotaryDelta, tile, false)
        .expect("a rotary summary map without dynamics is counted");
    let floor_best = counts.samples as f64 / floor.min_s;
    let roofline = floor_best.min(best_gflops * 1e9 / flops_per_sample);
    let evaluated = counts.evaluated as f64 / counts.samples as f64;
    run.flops_per_sample = Some(flops_per_sample);
    run.roofline_samples_per_s = Some(roofline);
    run.roofline_fraction = Some(run.samples_per_s / roofline);
    run.evaluated_fraction = Some(evaluated);
    run.reachable_fraction = Some(counts.reachable as f64 / counts.samples as f64);
    run.evaluated_per_s = Some(run.samples_per_s * evaluated);
}

/// Sets every rotary_summary row's comparisons with the linear summary row of its adapter
/// and backend: evaluated samples/s over the linear row's, and roofline fraction less the
/// linear row's.
pub(crate) fn compare_with_linear(runs: &mut [BenchRun]) {
    let linear: Vec<(String, String, Option<f64>, Option<f64>)> = runs
        .iter()
        .filter(|run| run.kind == "summary")
        .map(|run| {
            let (adapter, backend) = (run.adapter.clone(), run.backend.clone());
            (adapter, backend, run.evaluated_per_s, run.roofline_fraction)
        })
        .collect();
    for run in runs.iter_mut().filter(|run| run.kind == KIND) {
        let Some((_, _, evaluated, fraction)) = linear
            .iter()
            .find(|(adapter, backend, ..)| *adapter == run.adapter && *backend == run.backend)
        else {
            continue;
        };
        run.vs_linear_per_evaluated = run.evaluated_per_s.zip(*evaluated).map(|(r, l)| r / l);
        run.roofline_fraction_vs_linear = run.roofline_fraction.zip(*fraction).map(|(r, l)| r - l);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bench_rows::flops;

    #[test]
    fn rotary_path_counts_weight_each_kernel_path() {
        // The rotary paths, summed from their parts.
        assert_eq!(flops::rotary::LEG_ROOT, 64.0);
        assert_eq!(flops::rotary::SUMMARY_LEG_REJECTED, 6.0 + 3.0 * 64.0 + 3.0);
        assert_eq!(
            flops::rotary::ASSEMBLY_REJECTED,
            6.0 + 3.0 * 64.0 + 1.0 + 3.0 * 47.0 + 25.0 + 3.0
        );
        assert_eq!(
            flops::rotary::SUMMARY_REACHABLE,
            6.0 + 3.0 * 64.0 + 1.0 + 3.0 * 47.0 + 25.0 + 53.0 + 441.0 + 19.0 + 2.0
        );
        let counts = PathCounts {
            samples: 1000,
            evaluated: 300,
            reachable: 180,
            assembly: 20,
        };
        // 180 reachable, 20 assembly-rejected, 100 leg-rejected, 700 in skipped tiles;
        // CPU tile: 8 invocations of 32 rows, each running the tile's box test (758).
        let tile = TileShape::for_cpu(8);
        let summary = (180.0 * 880.0 + 20.0 * 368.0 + 100.0 * 201.0) / 1000.0 + 758.0 * 8.0 / 256.0;
        let rotary = counts.summary_flops_for(Architecture::RotaryDelta, tile, false);
        assert!((rotary.unwrap() - summary).abs() < 1e-9);
        // The linear delta's are summary_flops'; the rotary dynamics are not counted.
        assert_eq!(
            counts.summary_flops_for(Architecture::LinearDelta, tile, true),
            Some(counts.summary_flops(tile, true))
        );
        assert_eq!(
            counts.summary_flops_for(Architecture::RotaryDelta, tile, true),
            None
        );
        // Skipping tiles lowers the count.
        let unskipped = PathCounts {
            evaluated: 1000,
            ..counts
        };
        assert!(unskipped.summary_flops_for(Architecture::RotaryDelta, tile, false) > rotary);
    }

    #[test]
    fn compare_with_linear_takes_the_same_adapters_summary() {
        let mut linear = BenchRun::new("summary", "a", "vulkan", 100);
        linear.evaluated_per_s = Some(50.0);
        linear.roofline_fraction = Some(0.6);
        let mut other = BenchRun::new("summary", "b", "gl", 100);
        other.evaluated_per_s = Some(1.0);
        other.roofline_fraction = Some(0.1);
        let mut rotary = BenchRun::new(KIND, "a", "vulkan", 100);
        rotary.evaluated_per_s = Some(40.0);
        rotary.roofline_fraction = Some(0.58);
        let mut runs = vec![other, linear, rotary];
        compare_with_linear(&mut runs);
        assert!((runs[2].vs_linear_per_evaluated.unwrap() - 0.8).abs() < 1e-12);
        assert!((runs[2].roofline_fraction_vs_linear.unwrap() + 0.02).abs() < 1e-12);
    }
}
