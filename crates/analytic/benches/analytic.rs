//! Benchmarks of hydrofrac-analytic: per-output-step evaluation cost of the KGD references
//! (what a scene pays per output), the one-off solve, and a reference kernel (a 4-flop
//! scaled sum) measured in the same run to quote ratios.
use criterion::{Criterion, criterion_group, criterion_main};
use hydrofrac_analytic::{KgdParams, KgdSolution, UniversalKgd, dontsov};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let p = KgdParams::from_fracture_energy(5e9, 0.2, 1.5e-3, 20.0, 7.6e-5).unwrap();
    let sol = KgdSolution::new(p).unwrap();
    let l = sol.inlet(1.0).unwrap().length;
    c.bench_function("reference_scaled_sum", |b| {
        b.iter(|| black_box(1.3) * black_box(2.1) + black_box(0.7) * black_box(1.9))
    });
    c.bench_function("kgd_inlet_l_w0_p0_per_call", |b| {
        b.iter(|| sol.inlet(black_box(1.0)).unwrap())
    });
    c.bench_function("kgd_opening_w_x_t_per_point", |b| {
        b.iter(|| sol.opening(black_box(0.37 * l), black_box(1.0)).unwrap())
    });
    c.bench_function("kgd_pressure_p_x_t_per_point", |b| {
        b.iter(|| sol.pressure(black_box(0.37 * l), black_box(1.0)).unwrap())
    });
    c.bench_function("kgd_profile_200_points", |b| {
        b.iter(|| {
            let mut s = 0.0;
            for i in 0..200 {
                s += sol.opening(l * i as f64 / 200.0, 1.0).unwrap();
            }
            s
        })
    });
    c.bench_function("dontsov_closed_form", |b| {
        b.iter(|| dontsov(black_box(1.5535)).unwrap())
    });
    let mut g = c.benchmark_group("solve_once_per_k");
    g.sample_size(10);
    g.bench_function("universal_solve_k10", |b| {
        b.iter(|| UniversalKgd::solve_uncached(black_box(10.0)).unwrap())
    });
    g.bench_function("universal_solve_k0", |b| {
        b.iter(|| UniversalKgd::solve_uncached(black_box(0.0)).unwrap())
    });
    // the seed's 1 N/m case (the main job's K): four solves at N = 240 … 640, extrapolated
    g.bench_function("universal_solve_k0347_extrapolated", |b| {
        b.iter(|| UniversalKgd::solve_uncached(black_box(0.3474)).unwrap())
    });
    // what a second scene of the same K pays (the memo's clone)
    g.bench_function("universal_solve_k0347_memoised", |b| {
        b.iter(|| UniversalKgd::solve(black_box(0.3474)).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
