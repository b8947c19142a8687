//! Benchmarks of the topological mesh.
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    c.bench_function("signed_area", |b| {
        b.iter(|| hydrofrac_topo::signed_area(black_box([0.0, 0.0]), [1.0, 0.0], [0.0, 1.0]))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
