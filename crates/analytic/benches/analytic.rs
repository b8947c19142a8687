//! Benchmarks of hydrofrac-analytic.
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    c.bench_function("sneddon_centre_opening", |b| {
        b.iter(|| hydrofrac_analytic::sneddon_centre_opening(black_box(1e6), 1.0, 4e9))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
