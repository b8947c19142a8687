//! Benchmarks of hydrofrac-coupling.
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    c.bench_function("substeps", |b| {
        b.iter(|| hydrofrac_coupling::substeps(black_box(1e-6), 3e-7))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
