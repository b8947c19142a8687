//! One coupling cycle of scene A with the lubrication fluid (lockstep: one fluid solve per FEM
//! step) and its parts: the solid's predicted face geometry, the fluid's geometry update and
//! implicit solve, the face loads, and the solid's load update and explicit step.
//!
//! The scene (`scenes/scene_a.toml`, h = 1.11 mm, 15 396 T3) is first run to t = 1 s (crack
//! ℓ ≈ 42 mm, ≈ 80 stations), then each part is timed on that state; the whole cycle is timed
//! by stepping the cycle on (the state moves ≈ 1 ms of the 4 s run per 5 steps). The parts are
//! timed separately, so their sum is an estimate of the cycle's cost, printed with the shares.
//!
//! `cargo bench --bench scene_cycle -- --warm-up-time 1 --measurement-time 3`
mod common;

use common::{mean_time, print_shares};
use criterion::{Criterion, criterion_group, criterion_main};
use hydrofrac::kgd::KgdScene;
use hydrofrac::scene::SceneSpec;
use hydrofrac_coupling::{FluidModel, FluidStep, SolidModel};
use std::hint::black_box;

fn scene_at_one_second() -> KgdScene {
    let mut s = SceneSpec::from_toml_str(include_str!("../scenes/scene_a.toml")).expect("scene");
    s.run.end_time = 1.0;
    s.run.outputs = 2;
    let mut scene = KgdScene::new(&s).expect("scene builds");
    scene.run(|_| {}).expect("scene A runs to 1 s");
    scene
}

fn bench(c: &mut Criterion) {
    let mut scene = scene_at_one_second();
    let rate = scene.spec.injection.rate;
    let cy = scene.cycle_mut();
    let dt = cy.solid.stable_time_step();
    let pred = cy.solid.predicted_boundary(dt, 1);
    let step = FluidStep {
        dt,
        response_time2: cy.solid.response_time2(dt, &[1.0]),
    };
    let now = cy.solid.boundary();
    let loads = cy.fluid.loads(&now).expect("loads");
    println!(
        "scene A at t = {:.3} s: {} crack stations, FEM dt = {dt:.3e} s",
        cy.time(),
        now.cracks.first().map_or(0, |k| k.upper.len())
    );

    // shares (a quick pass before criterion; the parts are timed on the same state)
    let n = 200;
    let parts = [
        (
            "solid: predicted faces",
            mean_time(n, || {
                black_box(cy.solid.predicted_boundary(dt, 1));
            }),
        ),
        (
            "fluid: geometry + implicit step",
            mean_time(n, || {
                cy.fluid.update_geometry(&pred, &step).expect("geometry");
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
    let whole = mean_time(n, || {
        cy.step().expect("cycle step");
    });
    print_shares(&parts, whole);

    let mut g = c.benchmark_group("scene_a_cycle");
    g.sample_size(20);
    g.bench_function("whole_cycle_step", |b| {
        b.iter(|| cy.step().expect("cycle step"))
    });
    g.bench_function("solid_predicted_faces", |b| {
        b.iter(|| black_box(cy.solid.predicted_boundary(dt, 1)))
    });
    g.bench_function("fluid_geometry_and_step", |b| {
        b.iter(|| {
            cy.fluid.update_geometry(&pred, &step).expect("geometry");
            cy.fluid.advance(dt, rate).expect("advance");
        })
    });
    g.bench_function("transfer_face_loads", |b| {
        b.iter(|| black_box(cy.fluid.loads(&now).expect("loads")))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
