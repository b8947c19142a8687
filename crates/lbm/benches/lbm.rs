//! Benchmarks of hydrofrac-lbm.
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    c.bench_function("lattice_viscosity", |b| {
        b.iter(|| hydrofrac_lbm::lattice_viscosity(black_box(0.8)))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
