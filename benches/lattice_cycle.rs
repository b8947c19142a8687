//! One coupling cycle of scene A with the lattice fluid (`scenes/scene_a_lattice.toml`: the
//! FEM steps at the lattice step, one FEM step per lattice step) and its parts: the solid's
//! predicted faces, the lattice's geometry update (the faces mapped onto the cells they cut:
//! solid fractions, links, wall velocities), the lattice step (collision, streaming, injection,
//! cavitation floor, face forces), the force transfer to the face segments, and the solid's
//! load update and explicit FEM step.
//!
//! The scene (h = 1.11 mm, 15 396 T3; Δx = 0.558 mm, 431 × 30 cells) is first run to t = 0.3 s
//! (crack ℓ ≈ 25 mm), then each part is timed on that state and the whole cycle by stepping on.
//! The parts are timed separately, so their sum estimates the cycle's cost, printed with the
//! shares (docs/performance.md).
//!
//! `cargo bench --bench lattice_cycle -- --warm-up-time 1 --measurement-time 3`
use criterion::{Criterion, criterion_group, criterion_main};
use hydrofrac::kgd::KgdScene;
use hydrofrac::scene::SceneSpec;
use hydrofrac_coupling::{FluidModel, FluidStep, SolidModel};
use std::hint::black_box;
use std::time::Instant;

fn scene_at(t: f64) -> KgdScene {
    let s =
        SceneSpec::from_toml_str(include_str!("../scenes/scene_a_lattice.toml")).expect("scene");
    let mut scene = KgdScene::new(&s).expect("scene builds");
    while scene.cycle().time() < t {
        scene.cycle_mut().step().expect("scene A (lattice) runs");
    }
    scene
}

/// Mean wall time (s) of `f` over `n` calls.
fn mean_time(n: u32, mut f: impl FnMut()) -> f64 {
    let t = Instant::now();
    for _ in 0..n {
        f();
    }
    t.elapsed().as_secs_f64() / f64::from(n)
}

fn bench(c: &mut Criterion) {
    let mut scene = scene_at(0.3);
    let rate = scene.spec.injection.rate;
    let cy = scene.cycle_mut();
    let dt = cy.config().max_step;
    let pred = cy.solid.predicted_boundary(dt, 1);
    let step = FluidStep {
        dt,
        response_time2: cy.solid.response_time2(dt, &[1.0]),
    };
    let now = cy.solid.boundary();
    let loads = cy.fluid.loads(&now).expect("loads");
    println!(
        "scene A (lattice) at t = {:.3} s: {} crack stations, lattice dt = {dt:.3e} s",
        cy.time(),
        now.cracks.first().map_or(0, |k| k.upper.len())
    );
    let n = 300;
    let parts = [
        (
            "solid: predicted faces",
            mean_time(n, || {
                black_box(cy.solid.predicted_boundary(dt, 1));
            }),
        ),
        (
            "lattice: geometry update",
            mean_time(n, || {
                cy.fluid.update_geometry(&pred, &step).expect("geometry");
            }),
        ),
        (
            "lattice: step + face forces",
            mean_time(n, || {
                cy.fluid.advance(dt, rate).expect("advance");
            }),
        ),
        (
            "transfer: face loads",
            mean_time(n, || {
                black_box(cy.fluid.loads(&now).expect("loads"));
            }),
        ),
        (
            "solid: apply loads + FEM step",
            mean_time(n, || {
                cy.solid.apply_loads(&loads).expect("apply");
                cy.solid.advance(dt).expect("advance");
            }),
        ),
    ];
    let sum: f64 = parts.iter().map(|p| p.1).sum();
    let whole = mean_time(n, || {
        cy.step().expect("cycle step");
    });
    println!("| part | time | share of the parts' sum |");
    println!("|---|---|---|");
    for (name, t) in parts {
        println!("| {name} | {:.1} µs | {:.1} % |", t * 1e6, 100.0 * t / sum);
    }
    println!(
        "| sum of the parts | {:.1} µs | 100 % |\n| whole cycle step (measured) | {:.1} µs | |",
        sum * 1e6,
        whole * 1e6
    );

    let mut g = c.benchmark_group("scene_a_lattice_cycle");
    g.sample_size(20);
    g.bench_function("whole_cycle_step", |b| {
        b.iter(|| cy.step().expect("cycle step"))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
