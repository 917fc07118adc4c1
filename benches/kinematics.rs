//! Per-sample cost of the f64 reference: ik, fk and the full evaluate.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use deltaspace_model::{evaluate, fk, ik, Geometry, Model, Point};

fn reference(c: &mut Criterion) {
    let model = Model::new(&Geometry::igus_delta_360()).unwrap();
    let p = Point::new(-60.0, 40.0, 405.0);
    let q = ik(&model, p).unwrap();
    c.bench_function("ik", |b| b.iter(|| ik(&model, black_box(p))));
    c.bench_function("fk", |b| b.iter(|| fk(&model, black_box(q))));
    c.bench_function("evaluate", |b| b.iter(|| evaluate(&model, black_box(p))));
}

criterion_group!(benches, reference);
criterion_main!(benches);
