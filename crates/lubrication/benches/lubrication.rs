//! Benchmarks of hydrofrac-lubrication: one implicit step and a copy kernel of the same arrays
//! (the memory-traffic limit the step is compared with).
use criterion::{Criterion, criterion_group, criterion_main};
use hydrofrac_lubrication::*;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    for n in [1_000usize, 100_000] {
        let st: Vec<f64> = (0..=n).map(|i| i as f64 / n as f64).collect();
        let f = Fluid::new(1e-3, WATER_COMPRESSIBILITY, 0.0).unwrap();
        let mut s =
            LubricationSolver::new(LubricationConfig::new(st, f, Well::SymmetryPlane)).unwrap();
        let w = vec![1e-4; n + 1];
        s.fill(&Geometry::stations(&w), 0.0).unwrap();
        c.bench_function(&format!("step_{n}_cells"), |b| {
            b.iter(|| {
                s.step(black_box(1e-4), 1e-6, &Geometry::stations(&w))
                    .unwrap()
            })
        });
        // copy kernel over the ~20 f64 arrays a step touches
        let src = vec![1.0f64; 20 * n];
        let mut dst = vec![0.0f64; 20 * n];
        c.bench_function(&format!("copy_20x{n}_f64"), |b| {
            b.iter(|| dst.copy_from_slice(black_box(&src)))
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
