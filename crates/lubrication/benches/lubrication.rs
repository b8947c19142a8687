//! Benchmarks of hydrofrac-lubrication.
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    c.bench_function("cubic_law_flux", |b| {
        b.iter(|| hydrofrac_lubrication::cubic_law_flux(black_box(1e-3), 1e-3, -12.0))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
