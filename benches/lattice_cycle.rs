//! One coupling cycle of the README's main job, scene A with the lattice fluid at the seed's lag
//! clock (`scenes/scene_a_seed_lag_lattice_fast.toml`: geometry tolerance, tip zone, growing
//! band; one FEM step of n = `lattice.lattice_steps_per_fem_step` lattice steps, the lattice
//! subcycling) and
//! its parts: the solid's faces at both ends of the step and their interpolation, the lattice's
//! geometry update (the faces mapped onto the cells they cut: solid fractions, links, wall
//! velocities), the lattice step (collision, streaming, injection, cavitation floor; n of
//! each), the face forces and their transfer to the face segments (n, or one with
//! `lattice.substeps = "last_loads"`), and the solid's load update and explicit FEM step (one).
//!
//! The scene (h = 1.11 mm, 15 396 T3; Δx = 0.558 mm, TRT τ⁺ = 0.65) is first run to t = 0.3 s (crack
//! ℓ ≈ 18 mm), then each part is timed on that state and the whole cycle by stepping on. The
//! geometry update alternates between the faces of two consecutive FEM steps (same stations),
//! so each call moves the tip zone as a step of the run does (a call on unchanged faces moves
//! nothing). The parts are timed separately, so their sum estimates the cycle's cost, printed
//! with the shares (docs/performance/coupling.md), and the whole cycle once more as the main
//! job runs it (`CouplingCycle::step_overlapped` beside a spinning helper thread).
//!
//! `cargo bench --bench lattice_cycle -- --warm-up-time 1 --measurement-time 3`
mod common;

use common::{mean_time, print_shares};
use criterion::{Criterion, criterion_group, criterion_main};
use hydrofrac::kgd::KgdScene;
use hydrofrac::scene::{LatticeSubsteps, SceneSpec};
use hydrofrac_coupling::{FluidModel, FluidStep, SolidModel};
use std::hint::black_box;

fn scene_at(t: f64) -> KgdScene {
    let s = SceneSpec::from_toml_str(include_str!("../scenes/scene_a_seed_lag_lattice_fast.toml"))
        .expect("scene");
    let mut scene = KgdScene::new(&s).expect("scene builds");
    while scene.cycle().time() < t {
        scene.cycle_mut().step().expect("scene A (lattice) runs");
    }
    scene
}

fn bench(c: &mut Criterion) {
    let mut scene = scene_at(0.3);
    let rate = scene.spec.injection.rate;
    let n = f64::from(scene.spec.lattice.lattice_steps_per_fem_step);
    // the lattice steps that evaluate the face forces: all n, or the last one
    // (`lattice.substeps = "last_loads"`)
    let k = match scene.spec.lattice.substeps {
        LatticeSubsteps::Interpolated => n,
        LatticeSubsteps::LastLoads => 1.0,
    };
    let cy = scene.cycle_mut();
    let dt = cy.config().max_step;
    let h = dt / n;
    let step = FluidStep {
        dt: h,
        response_time2: 0.0,
    };
    // two consecutive FEM steps' faces with the same stations (no insertion between them)
    let (now, next) = loop {
        let a = cy.solid.boundary();
        cy.step().expect("cycle step");
        let b = cy.solid.boundary();
        if a.same_shape(&b) {
            break (a, b);
        }
    };
    let loads = cy.fluid.loads(&next).expect("loads");
    println!(
        "scene A (lattice) at t = {:.3} s: {} crack stations, FEM step {dt:.3e} s = {n} lattice \
         steps",
        cy.time(),
        now.cracks.first().map_or(0, |k| k.upper.len())
    );
    // one FEM step of the fluid-fast cycle: the solid steps once, then the lattice takes n
    // substeps, each on the faces interpolated between the solid's two states
    let reps = 300;
    let parts = [
        (
            "solid: faces at both ends + interpolation (1×)",
            mean_time(reps, || {
                let b = cy.solid.boundary();
                black_box(b.interpolate(&now, 0.5));
            }),
        ),
        (
            "lattice: geometry update (n×)",
            n * mean_time(reps, || {
                for b in [&now, &next] {
                    cy.fluid.update_geometry(b, &step).expect("geometry");
                }
            }) / 2.0,
        ),
        (
            "lattice: one step + injection + floor (n×) + face forces (k×)",
            k * mean_time(reps, || {
                cy.fluid.advance(h, rate).expect("advance");
            }) + if k < n {
                (n - k)
                    * mean_time(reps, || {
                        cy.fluid.advance_without_loads(h, rate).expect("advance");
                    })
            } else {
                // every lattice step evaluates the face forces: nothing to time (and no
                // extra lattice steps to run on the bench's state)
                0.0
            },
        ),
        (
            "transfer: face loads (k×)",
            k * mean_time(reps, || {
                black_box(cy.fluid.loads(&next).expect("loads"));
            }),
        ),
        (
            "solid: apply loads + FEM step (1×)",
            mean_time(reps, || {
                cy.solid.apply_loads(&loads).expect("apply");
                cy.solid.advance(dt).expect("advance");
            }),
        ),
    ];
    let whole = mean_time(reps, || {
        cy.step().expect("cycle step");
    });
    print_shares(&parts, whole);
    // the main job's way: the fluid's substeps on a second, spinning thread beside the rest of
    // the FEM step, the lattice's parts split as `run_with_spinning_helper` sets them (same bits)
    if let Some(l) = cy.fluid.lattice_mut() {
        l.set_min_cells_per_task(hydrofrac::kgd::HELPER_MIN_CELLS_PER_TASK);
    }
    let overlapped = hydrofrac::kgd::with_spinning_helper(|| {
        mean_time(reps, || {
            cy.step_overlapped().expect("cycle step");
        })
    })
    .expect("a pool of two threads");
    println!(
        "whole cycle overlapped on two threads: {:.1} µs = {:.3} × the sequential cycle",
        overlapped * 1e6,
        overlapped / whole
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
