//! Benchmarks of the PPR law.
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    c.bench_function("extrinsic_final_opening", |b| {
        b.iter(|| hydrofrac_ppr::extrinsic_final_opening(black_box(20.0), 1e6, 2.0))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
