//! The coupling cycle against an analytic spring-mass / reservoir problem, and impulse
//! conservation across subcycles.
//!
//! Toy solid: a rigid piston (upper face, length A = 1 m, mass m, spring k) over a fixed lower
//! face. Toy fluid: a compressible reservoir fed at rate Q, p = (Q t − A x)/(c V₀). Coupled:
//! m ẍ = A p − k x, whose solution from rest is x = (F′/K)(t − sin ωt/ω), K = k + A²/(cV₀),
//! F′ = A Q/(cV₀), ω = √(K/m).
use hydrofrac_coupling::*;

const M: f64 = 1.0;
const K: f64 = 100.0;
const CV0: f64 = 0.01;
const Q: f64 = 1.0;

fn exact(t: f64) -> f64 {
    let kk = K + 1.0 / CV0;
    let fp = Q / CV0;
    let w = (kk / M).sqrt();
    fp / kk * (t - (w * t).sin() / w)
}

struct Piston {
    x: f64,
    v: f64,
    f: f64,
    dt: f64,
    impulse: f64,
}
impl SolidModel for Piston {
    type Error = CouplingError;
    fn stable_time_step(&self) -> f64 {
        self.dt
    }
    fn boundary(&self) -> SolidBoundary {
        let face = |y: f64, v: f64, id: usize| FacePolyline {
            node_ids: vec![id, id + 1],
            positions: vec![[0.0, y], [1.0, y]],
            velocities: vec![[0.0, v]; 2],
            inverse_masses: vec![],
        };
        SolidBoundary {
            time: 0.0,
            cracks: vec![CrackFaces {
                upper: face(self.x, self.v, 0),
                lower: face(0.0, 0.0, 2),
                well_station: None,
            }],
            well: Well::default(),
        }
    }
    fn apply_loads(&mut self, l: &FaceLoads) -> Result<(), CouplingError> {
        self.f = l.cracks[0].upper[0][1] * 1.0; // traction × length A = 1
        Ok(())
    }
    fn advance(&mut self, dt: f64) -> Result<(), CouplingError> {
        self.impulse += dt * self.f;
        self.v += dt * (self.f - K * self.x) / M;
        self.x += dt * self.v;
        Ok(())
    }
}

struct Reservoir {
    vin: f64,
    x: f64,
    dt: f64,
    impulse: f64,
}
impl Reservoir {
    fn p(&self) -> f64 {
        (self.vin - self.x) / CV0
    }
}
impl FluidModel for Reservoir {
    type Error = CouplingError;
    fn stable_time_step(&self) -> f64 {
        self.dt
    }
    fn update_geometry(&mut self, b: &SolidBoundary, _s: &FluidStep) -> Result<(), CouplingError> {
        self.x = b.cracks[0].upper.positions[0][1];
        Ok(())
    }
    fn advance(&mut self, dt: f64, q: f64) -> Result<(), CouplingError> {
        self.vin += q * dt;
        self.impulse += dt * self.p();
        Ok(())
    }
    fn loads(&self, b: &SolidBoundary) -> Result<FaceLoads, CouplingError> {
        let mut l = FaceLoads::zeros_like(b);
        l.cracks[0].upper[0] = [0.0, self.p()];
        Ok(l)
    }
}

fn run(
    dt_s: f64,
    dt_f: f64,
    interp: LoadInterpolation,
    t_end: f64,
) -> (CouplingCycle<Piston, Reservoir>, Vec<CycleReport>) {
    let cfg = CycleConfig {
        max_step: 1.0,
        schedule: InjectionSchedule::constant(Q).unwrap(),
        pressure_reference: PressureReference::Absolute,
        load_interpolation: interp,
        fluid_substeps: FluidSubsteps::Interpolated,
    };
    let s = Piston {
        x: 0.0,
        v: 0.0,
        f: 0.0,
        dt: dt_s,
        impulse: 0.0,
    };
    let f = Reservoir {
        vin: 0.0,
        x: 0.0,
        dt: dt_f,
        impulse: 0.0,
    };
    let mut c = CouplingCycle::new(s, f, cfg).unwrap();
    let mut reps = vec![];
    while c.time() < t_end - 1e-12 {
        reps.push(c.step().unwrap());
    }
    (c, reps)
}

#[test]
fn solid_subcycling_matches_analytic_and_improves_with_the_fluid_step() {
    // Solid fast (dt_s = 1e-4), fluid slow. The fluid steps first on faces extrapolated with
    // their velocities, the solid subcycles under linearly interpolated loads. Error budget:
    // the solid's own symplectic Euler (O(ω dt_s) ≈ 1.4e-3 of phase, ~2e-4 in x) plus the
    // staggering lag O(Δt_f). Tolerance 1e-3 relative at both Δt_f (measured 4.2e-4, 2.6e-4), and
    // the error must decrease when Δt_f halves.
    let mut errs = vec![];
    for dtf in [5e-3, 2.5e-3] {
        let (c, reps) = run(1e-4, dtf, LoadInterpolation::Linear, 1.0);
        assert!(
            matches!(reps[0].subcycling, Subcycling::Solid(n) if n == substeps(dtf, 1e-4).unwrap())
        );
        errs.push((c.solid.x - exact(c.time())).abs() / exact(c.time()));
    }
    assert!(errs.iter().all(|e| *e < 1e-3), "{errs:?}");
    assert!(errs[1] < errs[0], "{errs:?}");
}

#[test]
fn fluid_subcycling_matches_analytic() {
    // Fluid fast (dt_f = 1e-4), solid slow (dt_s = 2.5e-3): the solid feels the impulse-averaged
    // loads lagged by one solid step; O(Δt_s) error, < 1 % of x(1 s) (measured 0.54 %) (printed below when run
    // with --nocapture; see docs/validation/coupling.md).
    let (c, reps) = run(2.5e-3, 1e-4, LoadInterpolation::Hold, 1.0);
    assert_eq!(reps[0].subcycling, Subcycling::Fluid(26));
    let e = (c.solid.x - exact(c.time())).abs() / exact(c.time());
    println!("fluid-subcycling relative error at t = 1 s: {e:e}");
    assert!(e < 1e-2, "{e}");
}

#[test]
fn impulse_is_conserved_across_subcycles() {
    // Solid subcycles: what the solid integrates (Σ h F) equals what the cycle reports, and with
    // Hold equals Σ Δt·p_new from the fluid's side — to round-off (1e-12 relative).
    for interp in [LoadInterpolation::Hold, LoadInterpolation::Linear] {
        let (c, reps) = run(1e-4, 3.3e-3, interp, 0.5);
        let reported: f64 = reps.iter().map(|r| r.impulse_to_solid[1]).sum();
        assert!((c.solid.impulse - reported).abs() < 1e-12 * reported.abs());
        assert!((c.impulse_to_solid()[1] - reported).abs() < 1e-12 * reported.abs());
        if interp == LoadInterpolation::Hold {
            // the fluid's own impulse uses the same p_new per step
            assert!((c.fluid.impulse - reported).abs() < 1e-12 * reported.abs());
        }
        assert!((c.injected() - Q * c.time()).abs() < 1e-12);
    }
    // Fluid subcycles: the averaged load carries exactly the fluid's impulse of the previous
    // cycle into the solid's next step, so solid impulse = fluid impulse minus the last cycle's
    // (not yet delivered) plus the first cycle's start-up load (p = 0 here).
    let (c, _) = run(2e-3, 1.7e-4, LoadInterpolation::Hold, 0.5);
    let mut c = c;
    let before = c.fluid.impulse;
    c.step().unwrap();
    let solid_after = c.solid.impulse;
    assert!(
        (solid_after - before).abs() < 1e-12 * before.abs(),
        "{solid_after} vs {before}"
    );
}

/// A fluid that, like the lattice and lubrication adapters, has no loads before it has seen
/// the faces: a pre-pressurised reservoir (p = P0 at rest).
struct PreloadedReservoir {
    seen: bool,
    p0: f64,
}
impl FluidModel for PreloadedReservoir {
    type Error = CouplingError;
    fn stable_time_step(&self) -> f64 {
        0.01
    }
    fn update_geometry(&mut self, _b: &SolidBoundary, _s: &FluidStep) -> Result<(), CouplingError> {
        self.seen = true;
        Ok(())
    }
    fn advance(&mut self, _dt: f64, _q: f64) -> Result<(), CouplingError> {
        Ok(())
    }
    fn loads(&self, b: &SolidBoundary) -> Result<FaceLoads, CouplingError> {
        let mut l = FaceLoads::zeros_like(b);
        if self.seen {
            l.cracks[0].upper[0] = [0.0, self.p0];
        }
        Ok(l)
    }
}

/// Fluid-fast cycle (solid first): the solid's very first step must already carry the fluid's
/// load. Before the fix the first cycle asked a fluid that had never seen the faces for its
/// loads and stepped the solid unloaded, releasing a pre-pressurised crack for one step (the
/// lattice probe of docs/validation/lattice.md).
#[test]
fn first_fluid_fast_cycle_loads_the_solid_with_the_fluid_pressure() {
    let cfg = CycleConfig {
        max_step: 1.0,
        schedule: InjectionSchedule::constant(0.0).unwrap(),
        pressure_reference: PressureReference::Absolute,
        load_interpolation: LoadInterpolation::Hold,
        fluid_substeps: FluidSubsteps::Interpolated,
    };
    let s = Piston {
        x: 0.0,
        v: 0.0,
        f: 0.0,
        dt: 0.1,
        impulse: 0.0,
    };
    let f = PreloadedReservoir {
        seen: false,
        p0: 250.0,
    };
    let mut c = CouplingCycle::new(s, f, cfg).unwrap();
    let r = c.step().unwrap();
    assert!(
        matches!(r.subcycling, Subcycling::Fluid(_)),
        "{:?}",
        r.subcycling
    );
    // the solid's first step held the fluid's pressure × A (A = 1 m): impulse 250 × 0.1
    assert!(
        (c.solid.impulse - 250.0 * 0.1).abs() < 1e-12,
        "first-step impulse {}",
        c.solid.impulse
    );
}

/// What a fluid saw: each call in order ("geometry" with the upper face's height, "advance",
/// "advance without loads", "loads").
#[derive(Default)]
struct RecordingFluid {
    calls: Vec<(&'static str, f64)>,
    p: f64,
}
impl FluidModel for RecordingFluid {
    type Error = CouplingError;
    fn stable_time_step(&self) -> f64 {
        0.03
    }
    fn update_geometry(&mut self, b: &SolidBoundary, _s: &FluidStep) -> Result<(), CouplingError> {
        self.calls
            .push(("geometry", b.cracks[0].upper.positions[0][1]));
        Ok(())
    }
    fn advance(&mut self, _dt: f64, _q: f64) -> Result<(), CouplingError> {
        self.p += 1.0;
        self.calls.push(("advance", self.p));
        Ok(())
    }
    fn advance_without_loads(&mut self, _dt: f64, _q: f64) -> Result<(), CouplingError> {
        self.p += 1.0;
        self.calls.push(("advance without loads", self.p));
        Ok(())
    }
    fn loads(&self, b: &SolidBoundary) -> Result<FaceLoads, CouplingError> {
        let mut l = FaceLoads::zeros_like(b);
        l.cracks[0].upper[0] = [0.0, self.p];
        Ok(l)
    }
}

/// A fluid subcycling n = ⌊0.1/0.03⌋ + 1 = 4 times under the solid's step: with
/// `FluidSubsteps::Interpolated` it sees the faces at the end of each substep (heights
/// interpolated from the solid's start to its end) and is asked for its loads after each, the
/// solid taking their average at its next step; with `FluidSubsteps::LastLoads` it sees the
/// same faces, steps three times without loads and once with, and the solid takes that one
/// load.
#[test]
fn last_loads_substeps_evaluate_the_loads_once_per_solid_step() {
    let run = |mode: FluidSubsteps| {
        let cfg = CycleConfig {
            max_step: 1.0,
            schedule: InjectionSchedule::constant(0.0).unwrap(),
            pressure_reference: PressureReference::Absolute,
            load_interpolation: LoadInterpolation::Hold,
            fluid_substeps: mode,
        };
        let s = Piston {
            x: 0.0,
            v: 1.0,
            f: 0.0,
            dt: 0.1,
            impulse: 0.0,
        };
        let mut c = CouplingCycle::new(s, RecordingFluid::default(), cfg).unwrap();
        let r = c.step().unwrap();
        assert_eq!(r.subcycling, Subcycling::Fluid(4));
        let (x0, x1) = (0.0, c.solid.x);
        let calls = std::mem::take(&mut c.fluid.calls);
        // the next step's solid load: the substeps' average or the last substep's
        c.step().unwrap();
        (calls, x0, x1, c.solid.impulse)
    };
    let (every, x0, x1, imp_every) = run(FluidSubsteps::Interpolated);
    let (last, y0, y1, imp_last) = run(FluidSubsteps::LastLoads);
    assert_eq!((x0, x1), (y0, y1), "the solid's first step is the same");
    let heights = |c: &[(&str, f64)]| -> Vec<f64> {
        c.iter()
            .filter(|(k, _)| *k == "geometry")
            .map(|c| c.1)
            .collect()
    };
    // the first call hands the fluid the starting faces, then one geometry per substep at
    // x0 + (k + 1)/4 (x1 − x0)
    let want: Vec<f64> = std::iter::once(x0)
        .chain((1..=4).map(|k| x0 + k as f64 / 4.0 * (x1 - x0)))
        .collect();
    for (h, w) in heights(&every).iter().zip(&want) {
        assert!((h - w).abs() < 1e-12, "{h} vs {w}");
    }
    assert_eq!(heights(&every), heights(&last));
    let count = |c: &[(&str, f64)], k: &str| c.iter().filter(|x| x.0 == k).count();
    assert_eq!(count(&every, "advance"), 4);
    assert_eq!(count(&every, "advance without loads"), 0);
    assert_eq!(count(&last, "advance"), 1);
    assert_eq!(count(&last, "advance without loads"), 3);
    // the fluid's pressure after substep k is k: the second solid step holds the mean
    // (1 + 2 + 3 + 4)/4 = 2.5 or the last, 4, over its 0.1 s (the first held the loads of
    // the fluid's first look at the faces, 0)
    assert!((imp_every - 0.1 * 2.5).abs() < 1e-12, "{imp_every}");
    assert!((imp_last - 0.1 * 4.0).abs() < 1e-12, "{imp_last}");
}
