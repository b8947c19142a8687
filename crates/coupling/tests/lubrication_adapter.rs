//! The lubrication fluid as a FluidModel (feature `lubrication`), with toy solids built here.
#![cfg(feature = "lubrication")]
use hydrofrac_coupling::lubrication::LubricationFluid;
use hydrofrac_coupling::*;
use hydrofrac_lubrication::{Fluid, FrontModel, GLYCEROL_COMPRESSIBILITY};

/// Per-station spring solid: upper face node j at height w_j (lower face fixed at 0), local
/// stiffness k_s per unit length, lumped mass ρh per unit length, mass-proportional damping;
/// central differences (explicit).
struct Springs {
    n: usize,
    h: f64,
    w: Vec<f64>,
    v: Vec<f64>,
    f: Vec<f64>,
    ks: f64,
    rho_h: f64,
    zeta: f64,
    w0: f64,
}
impl Springs {
    fn trib(&self, j: usize) -> f64 {
        if j == 0 || j == self.n {
            0.5 * self.h
        } else {
            self.h
        }
    }
}
impl SolidModel for Springs {
    type Error = CouplingError;
    fn stable_time_step(&self) -> f64 {
        0.9 * 2.0 / (self.ks / self.rho_h).sqrt()
    }
    fn boundary(&self) -> SolidBoundary {
        let n = self.n;
        let im: Vec<f64> = (0..=n).map(|j| 1.0 / (self.rho_h * self.trib(j))).collect();
        SolidBoundary {
            time: 0.0,
            cracks: vec![CrackFaces {
                upper: FacePolyline {
                    node_ids: (0..=n).collect(),
                    positions: (0..=n).map(|j| [j as f64 * self.h, self.w[j]]).collect(),
                    velocities: (0..=n).map(|j| [0.0, self.v[j]]).collect(),
                    inverse_masses: im,
                },
                lower: FacePolyline {
                    node_ids: (1000..=1000 + n).collect(),
                    positions: (0..=n).map(|j| [j as f64 * self.h, 0.0]).collect(),
                    velocities: vec![[0.0; 2]; n + 1],
                    inverse_masses: vec![0.0; n + 1], // fixed (infinite mass)
                },
                well_station: Some(0),
            }],
            well: Well::default(),
        }
    }
    fn apply_loads(&mut self, l: &FaceLoads) -> Result<(), CouplingError> {
        self.f.iter_mut().for_each(|x| *x = 0.0);
        for (k, t) in l.cracks[0].upper.iter().enumerate() {
            self.f[k] += 0.5 * self.h * t[1];
            self.f[k + 1] += 0.5 * self.h * t[1];
        }
        Ok(())
    }
    fn advance(&mut self, dt: f64) -> Result<(), CouplingError> {
        for j in 0..=self.n {
            let m = self.rho_h * self.trib(j);
            let a = (self.f[j] - self.ks * self.trib(j) * (self.w[j] - self.w0)) / m
                - self.zeta * self.v[j];
            self.v[j] += dt * a;
            self.w[j] += dt * self.v[j];
        }
        Ok(())
    }
}

fn springs(n: usize, ks: f64) -> Springs {
    Springs {
        n,
        h: 0.1 / n as f64,
        w: vec![2e-3; n + 1],
        v: vec![0.0; n + 1],
        f: vec![0.0; n + 1],
        ks,
        rho_h: 25.0,
        zeta: 20.0,
        w0: 2e-3,
    }
}

fn cycle(
    n: usize,
    ks: f64,
    compliance: bool,
    max_step: f64,
) -> CouplingCycle<Springs, LubricationFluid> {
    cycle_with(
        n,
        ks,
        compliance,
        max_step,
        InjectionSchedule::constant(2e-4).unwrap(),
    )
}

fn cycle_with(
    n: usize,
    ks: f64,
    compliance: bool,
    max_step: f64,
    schedule: InjectionSchedule,
) -> CouplingCycle<Springs, LubricationFluid> {
    let fluid = LubricationFluid::new(
        Fluid::new(0.1, GLYCEROL_COMPRESSIBILITY, 0.0).unwrap(),
        FrontModel::ZeroLag,
        max_step,
        true,
    )
    .unwrap()
    .with_compliance(compliance)
    .fill_initial_crack(0.0);
    let cfg = CycleConfig {
        max_step: 1.0,
        schedule,
        pressure_reference: PressureReference::Absolute,
        load_interpolation: LoadInterpolation::Hold,
        fluid_substeps: FluidSubsteps::Interpolated,
    };
    CouplingCycle::new(springs(n, ks), fluid, cfg).unwrap()
}

#[test]
fn lubrication_fluid_conserves_volume_and_settles_after_shut_in() {
    // Closed half crack on local springs, injection Q = 2e-4 m²/s until shut-in at 0.25 s, then
    // left to settle until 1.5 s (≈ 30 damping times 1/ζ). The fluid's accounts are exact
    // (1e-12). After shut-in the coupled equilibrium is: crack opening Σ trib (w − w₀) = the
    // injected half-path volume Q·t_s/2 (less compression c_f p V ≈ 1e-7 relative), and a
    // uniform pressure p = k_s (w − w₀) at every station. Tolerance 1 % (the dynamic-relaxation
    // residual after 30 damping times is e⁻³⁰ × …; the station load p̄ equals p once uniform).
    let sched = InjectionSchedule::constant_then_shut_in(2e-4, 0.25).unwrap();
    let mut c = cycle_with(20, 1e6, true, 2e-2, sched);
    let mut rep = None;
    while c.time() < 1.5 {
        rep = Some(c.step().unwrap());
    }
    let rep = rep.unwrap();
    assert_eq!(rep.subcycling, Subcycling::Solid(3)); // ⌊2e-2 / 8.1e-3⌋ + 1
    let sv = c.fluid.solver().unwrap();
    let b = sv.balance();
    assert!(b.residual().abs() < 1e-12 * b.stored);
    // the cycle's well volume is the total Q t; the half path holds half of it
    assert!((b.injected - 0.5 * c.injected()).abs() < 1e-15);
    assert!((c.injected() - 2e-4 * 0.25).abs() < 1e-15);
    let s = &c.solid;
    let opened: f64 = (0..=s.n).map(|j| s.trib(j) * (s.w[j] - s.w0)).sum();
    assert!(
        (opened - b.injected).abs() < 1e-2 * b.injected,
        "{opened} vs {}",
        b.injected
    );
    let p = sv.cell_pressures();
    for j in 0..=s.n {
        let pj = p[j.min(s.n - 1)];
        assert!(
            (s.ks * (s.w[j] - s.w0) - pj).abs() < 1e-2 * pj,
            "station {j}"
        );
    }
}

#[test]
fn compliance_from_inverse_masses_keeps_the_staggered_cycle_stable() {
    // Same scene with the compliance off: the glycerol-filled crack is a spring ~1e12 Pa/m ≫ k_s,
    // so the explicit solid at its own step diverges (a typed fluid error or blow-up).
    let mut ok = cycle(20, 1e6, true, 2e-2);
    for _ in 0..300 {
        ok.step().unwrap();
    }
    assert!(
        ok.solid
            .w
            .iter()
            .all(|w| w.is_finite() && *w > 0.0 && *w < 0.1)
    );
    let mut bad = cycle(20, 1e6, false, 2e-2);
    let mut failed = false;
    for _ in 0..300 {
        if bad.step().is_err() || bad.solid.w.iter().any(|w| !w.is_finite() || w.abs() > 0.1) {
            failed = true;
            break;
        }
    }
    assert!(failed);
}
