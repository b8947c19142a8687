//! Benchmarks of hydrofrac-fem.
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    c.bench_function("plane_strain_modulus", |b| {
        b.iter(|| hydrofrac_fem::plane_strain_modulus(black_box(5e9), 0.2))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
