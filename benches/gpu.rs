//! The GPU summary-only map dispatch at three grid sizes, and the CPU reference beside it.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use deltaspace_gpu::{GpuContext, GpuEvaluator};
use deltaspace_map::{compute_map, CpuEvaluator, MapOptions, NoProgress, Thresholds};
use deltaspace_model::snapped_default_box;
use deltaspace_model::step_for_samples;
use deltaspace_model::GridSpec;
use deltaspace_model::{Geometry, Model};

fn maps(c: &mut Criterion) {
    let model = Model::new(&Geometry::igus_delta_360()).unwrap();
    let options = MapOptions::unlimited(Thresholds::default(), false);
    let mut group = c.benchmark_group("summary_map");
    group.sample_size(10);
    let mut gpu = GpuContext::new(None).and_then(GpuEvaluator::new).ok();
    for samples in [100_000u64, 1_000_000, 8_000_000] {
        let bounds = snapped_default_box(&model, 1.0);
        let step = step_for_samples(&bounds, samples);
        let grid = GridSpec::from_box(snapped_default_box(&model, step), step).unwrap();
        group.throughput(Throughput::Elements(grid.len()));
        if let Some(gpu) = gpu.as_mut() {
            group.bench_with_input(BenchmarkId::new("gpu", samples), &grid, |b, grid| {
                b.iter(|| compute_map(gpu, &model, grid, &options, &NoProgress).unwrap())
            });
        }
        group.bench_with_input(BenchmarkId::new("cpu", samples), &grid, |b, grid| {
            b.iter(|| compute_map(&mut CpuEvaluator, &model, grid, &options, &NoProgress).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, maps);
criterion_main!(benches);
