//! The lattice-Boltzmann fluid as a FluidModel (feature `lbm`), on toy slots built here.
#![cfg(feature = "lbm")]
use hydrofrac_coupling::lattice::*;
use hydrofrac_coupling::*;
use hydrofrac_lbm::LbmError;

// Physical units of every scene here: Δx = 0.1 mm, ρ = 1000 kg/m³, μ = 0.1 Pa·s (ν = 1e-4 m²/s),
// τ = 0.8 → Δt = (τ − ½)Δx²/(3ν) = 1e-5 s, C_u = 10 m/s, C_p = ρC_u² = 1e5 Pa, p0 = C_p/3.
const DX: f64 = 1e-4;
const RHO: f64 = 1000.0;
const MU: f64 = 0.1;
const TAU: f64 = 0.8;
const DT: f64 = 1e-5;
const SIGMA0: f64 = 1e6;

/// A closed slot: `n` segments along direction θ from `start`, length `len`; interior
/// stations offset by ±h/2 along the left normal, the end stations on the centre line (the
/// faces meet there, as at crack tips). Interior stations move apart at ±`v` (m/s).
fn slot(start: [f64; 2], len: f64, h: f64, n: usize, theta: f64, v: f64) -> SolidBoundary {
    let d = [theta.cos(), theta.sin()];
    let nl = [-d[1], d[0]];
    let face = |s: f64, ids: usize| {
        let mut f = FacePolyline::default();
        for k in 0..=n {
            let x = [
                start[0] + d[0] * len * k as f64 / n as f64,
                start[1] + d[1] * len * k as f64 / n as f64,
            ];
            let (o, w) = if k == 0 || k == n {
                (0.0, 0.0)
            } else {
                (0.5 * h, v)
            };
            f.node_ids.push(ids + k);
            f.positions
                .push([x[0] + s * o * nl[0], x[1] + s * o * nl[1]]);
            f.velocities.push([s * w * nl[0], s * w * nl[1]]);
        }
        f
    };
    let mut upper = face(1.0, 0);
    let mut lower = face(-1.0, 1000);
    // the tips are shared nodes
    lower.node_ids[0] = upper.node_ids[0];
    lower.node_ids[n] = upper.node_ids[n];
    upper.inverse_masses = vec![];
    lower.inverse_masses = vec![];
    let mid = [start[0] + 0.5 * len * d[0], start[1] + 0.5 * len * d[1]];
    SolidBoundary {
        time: 0.0,
        cracks: vec![CrackFaces {
            upper,
            lower,
            well_station: Some(n / 2),
        }],
        well: Well {
            position: mid,
            velocity: [0.0; 2],
        },
    }
}

/// A closed rectangular slot of length `len` and opening `h` along x from `start`: stations
/// 1 … n−1 on the flat faces (x from 0 to L), stations 0 and n on the centre line at x = 0
/// and L (vertical end segments, the faces meet there). Flat stations move apart at ±`v`.
/// Area h·L; an opening rate 2vL.
fn rect_slot(start: [f64; 2], len: f64, h: f64, n: usize, v: f64) -> SolidBoundary {
    let mut b = slot(start, len, h, n, 0.0, v);
    let c = &mut b.cracks[0];
    for (s, f) in [(1.0, &mut c.upper), (-1.0, &mut c.lower)] {
        for k in 1..n {
            let x = start[0] + len * (k - 1) as f64 / (n - 2) as f64;
            f.positions[k] = [x, start[1] + s * 0.5 * h];
        }
    }
    b
}

fn config(region: Region) -> LatticeConfig {
    let mut c = LatticeConfig::new(region, DX, MU, RHO, TAU);
    c.reference_pressure = SIGMA0;
    c.initial_pressure = SIGMA0;
    c.expected_max_speed = 0.1;
    c.expected_max_excursion = 500.0;
    c
}

fn step0() -> FluidStep {
    FluidStep {
        dt: DT,
        response_time2: 0.0,
    }
}

#[test]
fn units_and_cost_follow_the_lbm_conversion() {
    // Δt = (τ − ½)Δx²/(3ν) = 0.3·1e-8/3e-4 = 1e-5 s: 1e5 steps per simulated second.
    let cfg = config(Region {
        origin: [0.0, 0.0],
        size: [8e-3, 2e-3],
    });
    let cost = cfg.estimate().unwrap();
    assert!((cost.dt - DT).abs() < 1e-18);
    assert!((cost.steps_per_simulated_second - 1e5).abs() < 1e-6);
    assert_eq!((cost.nx, cost.ny), (80, 20));
    assert!(cost.to_string().contains("1.0e5 lattice steps"));
    // excursion budget: at Δx = 0.1 mm a 333 Pa excursion is 1 % of p0 = 33.3 kPa, so the
    // budget for 1 % gives back this Δx and Δt
    let mut c = cfg.clone();
    c.expected_max_excursion = 1e5 / 3.0 * 0.01;
    let b = c.excursion_budget(0.01).unwrap();
    assert!((b.dx / DX - 1.0).abs() < 1e-12 && (b.dt / DT - 1.0).abs() < 1e-12);
    assert!((b.steps_per_simulated_second * DT - 1.0).abs() < 1e-12);
}

/// Static closed slot at uniform pressure σ0 + δp. Returns (upper, lower) excursion forces,
/// the chord normal, length, and the fluid.
fn static_slot(theta: f64) -> (LatticeFluid, SolidBoundary, [f64; 2], f64, f64) {
    let dp = 100.0; // Pa: δp/p0 = 100/(1e5/3) = 0.3 %
    let len = 4.0e-3; // 40 cells
    let h = 0.63e-3; // 6.3 cells: sub-cell faces
    let start = [1.03e-3, 1.57e-3];
    let b = slot(start, len, h, 10, theta, 0.0);
    let mut cfg = config(Region {
        origin: [0.0, 0.0],
        size: [6.2e-3, 5.4e-3],
    });
    cfg.initial_pressure = SIGMA0 + dp;
    let mut f = LatticeFluid::new(cfg).unwrap();
    for _ in 0..200 {
        f.update_geometry(&b, &step0()).unwrap();
        f.advance(DT, 0.0).unwrap();
    }
    let nl = [-theta.sin(), theta.cos()];
    (f, b, nl, len, dp)
}

#[test]
fn static_pressurised_slot_load_is_p_times_length_and_transfer_is_conserved() {
    // Reference: a uniform pressure p on an open face whose ends lie on the chord of length L
    // loads the solid with exactly p·L along the chord's normal (the divergence theorem),
    // whatever the face's shape. At rest the lattice state is uniform (δp, u = 0) and stays so
    // (PSM Ω^s = 0, bounce-back reflects the equilibrium), and face_forces samples δp along the
    // segments, so the only errors are the sampling weights' round-off: tolerance 1e-9
    // relative (the lbm crate's slot test held 1e-6 on an axis-aligned slot; ours is tilted,
    // with sub-cell faces and slanted end segments). The transfer of force and moment from the
    // lattice's edges to the face segments is exact by construction (one edge = one segment,
    // uniform traction): tolerance 1e-12 relative, round-off.
    for theta in [0.0, 0.52] {
        let (f, b, nl, len, dp) = static_slot(theta);
        let (up, lo) = f.segment_forces();
        let fu: [f64; 2] = up.iter().fold([0.0; 2], |a, x| [a[0] + x[0], a[1] + x[1]]);
        let fl: [f64; 2] = lo.iter().fold([0.0; 2], |a, x| [a[0] + x[0], a[1] + x[1]]);
        let pl = dp * len;
        let eu = (fu[0] - pl * nl[0]).hypot(fu[1] - pl * nl[1]) / pl;
        let el = (fl[0] + pl * nl[0]).hypot(fl[1] + pl * nl[1]) / pl;
        println!(
            "theta {theta}: upper {fu:?} lower {fl:?} p·L = {pl}: rel err {eu:.2e} / {el:.2e}"
        );
        assert!(eu < 1e-9 && el < 1e-9, "{eu} {el}");
        let chk = f.transfer_check();
        println!(
            "  transfer: force {:.2e}, moment {:.2e}, unassigned {:?}; worst {:?}",
            chk.relative_force_error(),
            chk.relative_moment_error(),
            chk.unassigned_force,
            f.worst_transfer()
        );
        assert!(chk.relative_force_error() < 1e-12);
        assert!(chk.relative_moment_error() < 1e-12);
        assert!(f.worst_transfer().0 < 1e-12 && f.worst_transfer().1 < 1e-12);
        // the loads handed to the solid are absolute: (σ0 + δp)·L on each face
        let loads = f.loads(&b).unwrap();
        let one = |upper: bool| {
            let mut l = loads.clone();
            if upper {
                l.cracks[0].lower.iter_mut().for_each(|t| *t = [0.0; 2]);
            } else {
                l.cracks[0].upper.iter_mut().for_each(|t| *t = [0.0; 2]);
            }
            l.resultant(&b)
        };
        let pa = (SIGMA0 + dp) * len;
        let ru = one(true);
        let rl = one(false);
        assert!((ru[0] - pa * nl[0]).hypot(ru[1] - pa * nl[1]) < 1e-9 * pa);
        assert!((rl[0] + pa * nl[0]).hypot(rl[1] + pa * nl[1]) < 1e-9 * pa);
        // the state stayed at rest: no fluid in the rock, Mach ~ round-off
        let m = f.monitor();
        assert!(m.max_mach < 1e-10, "{m:?}");
        assert!((m.max_dp_over_p0 - dp / (1e5 / 3.0)).abs() < 1e-9);
        assert_eq!(f.balance().in_solid_cells, 0.0);
    }
}

/// Opening slot with injection at the rate of its volume growth, 3000 steps; returns the
/// balance, the mean pressure at half time and at the end, and the closed-slot pressure rise
/// over the second half.
fn opening_run(rect: bool, len: f64) -> (VolumeBalance, f64, f64, f64, Monitor) {
    let (bal, p_half, p_end, rise, m, _) = opening_run_with(rect, len, 0.0);
    (bal, p_half, p_end, rise, m)
}

/// [`opening_run`] with a geometry tolerance (cells); also returns the geometry update counts.
fn opening_run_with(
    rect: bool,
    len: f64,
    tolerance: f64,
) -> (VolumeBalance, f64, f64, f64, Monitor, (u64, u64)) {
    let (h0, n) = (0.6e-3, (len / 0.4e-3).round() as usize);
    let v = 5e-3;
    let geo = |h: f64| {
        let start = [0.8e-3, 1.03e-3];
        if rect {
            rect_slot(start, len, h, n, v)
        } else {
            slot(start, len, h, n, 0.0, v)
        }
    };
    let q = if rect {
        2.0 * v * len
    } else {
        (len - len / n as f64) * 2.0 * v
    };
    let mut cfg = config(Region {
        origin: [0.0, 0.0],
        size: [len + 1.6e-3, 2.1e-3],
    });
    cfg.expected_max_speed = q / (2.0 * h0);
    cfg.expected_max_excursion = 500.0;
    cfg.geometry_tolerance = tolerance;
    let mut f = LatticeFluid::new(cfg).unwrap();
    let steps = 3000;
    let (mut p_half, mut v_half) = (0.0, 0.0);
    for k in 0..steps {
        let b = geo(h0 + 2.0 * v * (k + 1) as f64 * DT);
        f.update_geometry(&b, &step0()).unwrap();
        f.advance(DT, q).unwrap();
        if k + 1 == steps / 2 {
            p_half = f.mean_pressure();
            v_half = crack_area(&b.cracks[0]);
        }
    }
    let bal = f.balance();
    assert!((bal.injected - q * steps as f64 * DT).abs() < 1e-12 * bal.injected);
    assert_eq!(bal.in_solid_cells, 0.0);
    assert!(f.worst_transfer().0 < 1e-12, "{:?}", f.worst_transfer());
    let k_bulk = RHO * (DX / DT).powi(2) / 3.0;
    let closed_rise = k_bulk * q * (steps / 2) as f64 * DT / v_half;
    (
        bal,
        p_half,
        f.mean_pressure(),
        closed_rise,
        f.monitor(),
        f.geometry_updates(),
    )
}

#[test]
fn injection_into_a_slot_opening_at_the_matching_rate_keeps_pressure_and_volume() {
    // Rectangular slot, 96 × 6 → 9 cells (faces move at v = 5e-3 m/s = 5e-4 cells/step); the
    // well injects Q = 2vL = 6.4e-5 m²/s, exactly the rate of volume growth. References:
    // (i) volume balance — injected = Δ(area between the faces) + lattice storage ΔΣδp/p0 −
    //     fluid created in opened cells: the 0.5 %;
    // (ii) the pressure stays near constant: over the second half the mean pressure changes by
    //     less than 2 % of what the same injection would do to the closed slot (K·QΔt/V with
    //     K = ρc_s²), i.e. the lattice sees the walls make the room.
    // (iii) no end effect is left: the residual used to fall like 1/L (0.70 % at 48 cells,
    //     0.37 % at 96, residual·L ≈ 3.4 cells) because the bounce-back links at the corners
    //     where the moving faces meet the still end walls took the velocity of the *nearest*
    //     boundary point (often on the moving face) instead of the point where the link
    //     crosses the boundary. With the crossing-point velocity (lbm crate) the residual is
    //     3.9e-4 at 48 cells and 3.6e-4 at 96 (no 1/L trend left; what remains is the
    //     compressibility/partial-cell error): checked < 0.1 % at both, a margin of 2.5×
    //     that the old end effect (0.37–0.70 %) fails by 4–7×.
    let (b48, ..) = opening_run(true, 4.8e-3);
    let (bal, p_half, p_end, rise, m) = opening_run(true, 9.6e-3);
    let (r48, r96) = (b48.residual() / b48.injected, bal.residual() / bal.injected);
    println!("rectangular, 96 cells: {bal:?}");
    println!(
        "  residual {r96:.3e} of injected (48 cells: {r48:.3e}); mean p − σ0: {:.2} Pa at half, \
         {:.2} Pa at end; closed-slot rise {rise:.0} Pa; {m:?}",
        p_half - SIGMA0,
        p_end - SIGMA0
    );
    assert!(r96.abs() < 5e-3);
    assert!(r48.abs() < 1e-3 && r96.abs() < 1e-3);
    assert!((p_end - p_half).abs() < 0.02 * rise);
}

#[test]
fn geometry_tolerance_holds_the_opening_slot_balance_with_few_full_updates() {
    // The opening slot of the test above (faces at 5e-4 cells per step) with a geometry
    // tolerance of 0.05 cells: the solid fractions are recomputed only when a face vertex has
    // moved 0.05 cells (every ≈ 100 steps), the wall velocities every step. References: the
    // same volume balance (the 0.5 %) and pressure constancy (2 % of the closed-slot
    // rise) as the exact run, and the exact run itself (tolerance 0: only full updates).
    let (exact, .., counts0) = opening_run_with(true, 9.6e-3, 0.0);
    let (bal, p_half, p_end, rise, _, counts) = opening_run_with(true, 9.6e-3, 0.05);
    let r = bal.residual() / bal.injected;
    println!(
        "tolerance 0.05 cells: residual {r:.3e} (exact {:.3e}); mean p − σ0 {:.2} → {:.2} Pa \
         (closed rise {rise:.0} Pa); updates full / velocity only {counts:?} (exact {counts0:?})",
        exact.residual() / exact.injected,
        p_half - SIGMA0,
        p_end - SIGMA0
    );
    assert_eq!(counts0.1, 0);
    assert!(
        counts.1 > 0 && counts.0 * 50 < counts.0 + counts.1,
        "{counts:?}"
    );
    assert!(r.abs() < 5e-3);
    assert!((p_end - p_half).abs() < 0.02 * rise);
    // a tolerance beyond half a cell is refused up front, naming the field
    let mut c = config(Region {
        origin: [0.0, 0.0],
        size: [8e-3, 2e-3],
    });
    c.geometry_tolerance = 0.6;
    assert!(matches!(
        LatticeFluid::new(c),
        Err(LatticeError::Config {
            field: "geometry_tolerance",
            ..
        })
    ));
}

#[test]
fn tip_zone_follows_the_faces_near_the_ends_and_holds_the_rest() {
    // The opening slot of the tests above with the 0.05-cell tolerance and a 5-cell tip zone:
    // the end stations and their neighbours (the tops of the vertical end walls, 3.0 → 4.5
    // cells from the ends) follow the faces at every update, the interior ones (5.3 → 6.3
    // cells away) wait for the tolerance. References: the lattice's polygons against the true
    // faces after the last update, and the same volume balance (the 0.5 %) and
    // pressure constancy (2 % of the closed-slot rise) as the exact run.
    let (len, h0, v): (f64, f64, f64) = (9.6e-3, 0.6e-3, 5e-3);
    let n = (len / 0.4e-3).round() as usize;
    let start = [0.8e-3, 1.03e-3];
    let q = 2.0 * v * len;
    let mut cfg = config(Region {
        origin: [0.0, 0.0],
        size: [len + 1.6e-3, 2.1e-3],
    });
    cfg.expected_max_speed = q / (2.0 * h0);
    cfg.geometry_tolerance = 0.05;
    cfg.tip_zone = 5.0;
    let mut f = LatticeFluid::new(cfg).unwrap();
    let steps = 3000;
    let faces = |k: usize| rect_slot(start, len, h0 + 2.0 * v * k as f64 * DT, n, v);
    let (mut p_half, mut v_half) = (0.0, 0.0);
    for k in 0..steps {
        let b = faces(k + 1);
        f.update_geometry(&b, &step0()).unwrap();
        f.advance(DT, q).unwrap();
        if k + 1 == steps / 2 {
            p_half = f.mean_pressure();
            v_half = crack_area(&b.cracks[0]);
        }
    }
    let (full, velocity_only) = f.geometry_updates();
    let tip = f.tip_updates();
    // every update after the first moved the tip zone; few moved everything
    assert_eq!(velocity_only, 0);
    assert_eq!(full + tip, steps as u64);
    assert!(full * 50 < steps as u64, "{full} full, {tip} tip");
    // the upper polygon holds stations 1 and n − 1 where the faces are now, an interior
    // station within the tolerance of it but not on it
    let held = f.lattice().objects()[0].vertices();
    let on = |p: [f64; 2]| {
        let l = f.to_lattice(p);
        held.iter()
            .any(|q| (q[0] - l[0]).abs() < 1e-12 && (q[1] - l[1]).abs() < 1e-12)
    };
    let b = faces(steps);
    let up = &b.cracks[0].upper;
    assert!(on(up.positions[1]) && on(up.positions[n - 1]));
    let mid = f.to_lattice(up.positions[n / 2]);
    let near = held
        .iter()
        .map(|q| (q[0] - mid[0]).abs().max((q[1] - mid[1]).abs()))
        .fold(f64::INFINITY, f64::min);
    assert!(near > 0.0 && near <= 0.05, "{near}");
    // the balance and the pressure as the exact run's
    let bal = f.balance();
    let r = bal.residual() / bal.injected;
    let k_bulk = RHO * (DX / DT).powi(2) / 3.0;
    let rise = k_bulk * q * (steps / 2) as f64 * DT / v_half;
    let p_end = f.mean_pressure();
    println!("tip zone 5 cells: residual {r:.3e}, {full} full and {tip} tip updates");
    assert!(r.abs() < 5e-3);
    assert!((p_end - p_half).abs() < 0.02 * rise);
    // a negative zone is refused up front, naming the field
    let mut c = config(Region {
        origin: [0.0, 0.0],
        size: [8e-3, 2e-3],
    });
    c.tip_zone = -1.0;
    assert!(matches!(
        LatticeFluid::new(c),
        Err(LatticeError::Config {
            field: "tip_zone",
            ..
        })
    ));
}

/// A slot with pointed ends: `n` segments over `len` along x from `start`, half opening
/// `profile(ξ)·h` (ξ ∈ [0, 1], profile 0 at both ends, which are shared nodes) opening at
/// `profile(ξ)·v` per face.
fn pointed_slot(
    start: [f64; 2],
    len: f64,
    n: usize,
    profile: &dyn Fn(f64) -> f64,
    h: f64,
    v: f64,
) -> SolidBoundary {
    let mut b = slot(start, len, 0.0, n, 0.0, 0.0);
    let c = &mut b.cracks[0];
    for (s, f) in [(1.0, &mut c.upper), (-1.0, &mut c.lower)] {
        for k in 0..=n {
            let g = profile(k as f64 / n as f64);
            f.positions[k][1] = start[1] + s * g * h;
            f.velocities[k] = [0.0, s * g * v];
        }
    }
    b
}

#[test]
fn pointed_slot_opening_keeps_the_volume_balance() {
    // Slots 64 cells long with elliptic and KGD-like (near-tip (1 − ξ²)^(2/3)) faces, 3 cells
    // half opening at the centre growing at 5e-4 cells per step, self-similar (node velocities
    // ∝ the profile), the well injecting the geometric rate of area growth. Reference: the
    // volume balance (injected = Δ area between the faces + lattice storage, the issue's
    // 0.5 %). Until session 9 the links of the sliver cells at the pointed ends took the wall
    // velocity at the boundary point nearest to the solid cell's centre and the lattice swept
    // 0.90 % (ellipse) and 0.76 % (KGD profile) more than the faces; following the link's line
    // to the boundary: 0.043 % and 0.037 % (measured), checked < 0.1 %.
    let (len, n, h0, v): (f64, usize, f64, f64) = (6.4e-3, 32, 0.3e-3, 5e-3);
    let start = [0.8e-3, 2.03e-3];
    let ellipse = |xi: f64| (1.0 - (2.0 * xi - 1.0).powi(2)).max(0.0).sqrt();
    let kgd = |xi: f64| (1.0 - (2.0 * xi - 1.0).powi(2)).max(0.0).powf(2.0 / 3.0);
    for (name, profile) in [("ellipse", &ellipse as &dyn Fn(f64) -> f64), ("KGD", &kgd)] {
        let mut cfg = config(Region {
            origin: [0.0, 0.0],
            size: [len + 1.6e-3, 4.1e-3],
        });
        cfg.conserve_opened_mass = true;
        let mut f = LatticeFluid::new(cfg).unwrap();
        let faces = |k: usize| pointed_slot(start, len, n, profile, h0 + v * k as f64 * DT, v);
        for k in 0..3000 {
            let (b, next) = (faces(k + 1), faces(k + 2));
            let q = (crack_area(&next.cracks[0]) - crack_area(&b.cracks[0])) / DT;
            f.update_geometry(&b, &step0()).unwrap();
            f.advance(DT, q).unwrap();
        }
        let bal = f.balance();
        let r = bal.residual() / bal.injected;
        println!("{name} slot: residual {r:.3e}; {bal:?}");
        assert_eq!(bal.created, 0.0);
        assert!(r.abs() < 1e-3, "{name}: {r:e}");
    }
}

#[test]
fn tip_chamfers_with_velocity_gradients_cost_half_a_percent_of_the_swept_volume() {
    // The same with 37° end chamfers over 4 cells whose node velocities fall from v to 0 at
    // the tips. The lattice sweeps more than the geometry: +2.1 % of the injected volume
    // until session 9, when the cause was found in the bounce-back links of sliver cells
    // (partial cells whose centre lies inside the solid too): their link to the solid cell
    // does not cross the boundary, and the wall velocity was taken at the boundary point
    // nearest to the solid cell's centre — on a steep face with a velocity gradient a point
    // towards the faster station (a column-by-column count of the links' mass flux put 80 %
    // of the excess in the last 5 columns at each tip). The lbm crate now follows the link's
    // line to the boundary; measured +0.53 %, pinned at < 1 % (the old figure fails it by
    // 2 ×). What is left is not resolved here; a smooth pointed slot (elliptic ends,
    // `pointed_slot_opening_keeps_the_volume_balance`) is within 0.05 %.
    let (bal, p_half, p_end, rise, _) = opening_run(false, 6.4e-3);
    let r = bal.residual() / bal.injected;
    println!(
        "chamfered: residual {r:.3e}; mean p − σ0 {:.1} → {:.1} Pa (closed rise {rise:.0} Pa)",
        p_half - SIGMA0,
        p_end - SIGMA0
    );
    assert!(r.abs() < 1e-2);
}

#[test]
fn limits_breaking_inputs_are_typed_errors_before_the_first_step() {
    let region = Region {
        origin: [0.0, 0.0],
        size: [8e-3, 2e-3],
    };
    // BGK at τ = 0.5 (and below): the Tau error of the unit conversion
    for tau in [0.5, 0.45] {
        let mut c = config(region);
        c.tau = tau;
        assert!(matches!(
            LatticeFluid::new(c.clone()),
            Err(LatticeError::Lbm(LbmError::Tau { .. }))
        ));
        assert!(c.estimate().is_err());
    }
    // δp/p0 > 10 %: p0 = C_p/3 = 33.3 kPa, so 4 kPa is 12 %
    let mut c = config(region);
    c.expected_max_excursion = 4e3;
    match LatticeFluid::new(c) {
        Err(LatticeError::Lbm(LbmError::PressureExcursion { value, limit })) => {
            assert!((value - 0.12).abs() < 1e-12 && limit == 0.1);
        }
        other => panic!("{other:?}"),
    }
    // an initial pressure far from the reference counts too
    let mut c = config(region);
    c.initial_pressure = SIGMA0 + 4e3;
    assert!(matches!(
        LatticeFluid::new(c),
        Err(LatticeError::Lbm(LbmError::PressureExcursion { .. }))
    ));
    // Mach > 0.3: c_s = 10/√3 m/s, so 2 m/s is Ma 0.35
    let mut c = config(region);
    c.expected_max_speed = 2.0;
    assert!(matches!(
        LatticeFluid::new(c),
        Err(LatticeError::Lbm(LbmError::Mach { .. }))
    ));
    // a bad field is named
    let mut c = config(region);
    c.monitor_every = 0;
    assert!(matches!(
        LatticeFluid::new(c),
        Err(LatticeError::Config {
            field: "monitor_every",
            ..
        })
    ));
}

#[test]
fn injection_into_a_rigid_closed_slot_stops_at_the_pressure_limit_with_a_typed_error() {
    // The same injection into a slot that does not open compresses the lattice fluid:
    // δp/p0 = QΔt/V rises about 0.2 % per step-hundred, and the run must stop with the typed
    // pressure-excursion error (hard limit 10 %) — never a NaN — with the monitor showing it.
    let b = slot([0.8e-3, 1.03e-3], 6.4e-3, 0.6e-3, 16, 0.0, 0.0);
    let mut f = LatticeFluid::new(config(Region {
        origin: [0.0, 0.0],
        size: [8e-3, 2.1e-3],
    }))
    .unwrap();
    let mut err = None;
    for _ in 0..20_000 {
        f.update_geometry(&b, &step0()).unwrap();
        if let Err(e) = f.advance(DT, 6e-5) {
            err = Some(e);
            break;
        }
    }
    let m = f.monitor();
    println!("{err:?} after {} steps, monitor {m:?}", m.steps);
    assert!(matches!(
        err,
        Some(LatticeError::Lbm(LbmError::PressureExcursion { .. }))
    ));
    assert!(m.max_dp_over_p0 > 0.1 && m.max_dp_over_p0 < 0.11);
}

/// The run compared across thread counts: the opening slot, 300 steps; the loads' bits.
fn load_bits() -> Vec<u64> {
    let (len, h0, n, v) = (6.4e-3, 0.6e-3, 16, 5e-3);
    let q = (len - len / n as f64) * 2.0 * v;
    let mut cfg = config(Region {
        origin: [0.0, 0.0],
        size: [8e-3, 2.1e-3],
    });
    cfg.min_cells_per_task = 1; // one row per task (the default steps this grid as one task)
    let mut f = LatticeFluid::new(cfg).unwrap();
    let mut b = slot([0.8e-3, 1.03e-3], len, h0, n, 0.0, v);
    for k in 0..300 {
        b = slot(
            [0.8e-3, 1.03e-3],
            len,
            h0 + 2.0 * v * (k + 1) as f64 * DT,
            n,
            0.0,
            v,
        );
        f.update_geometry(&b, &step0()).unwrap();
        f.advance(DT, q).unwrap();
    }
    let l = f.loads(&b).unwrap();
    l.cracks[0]
        .upper
        .iter()
        .chain(&l.cracks[0].lower)
        .flat_map(|t| [t[0].to_bits(), t[1].to_bits()])
        .chain([f.mean_pressure().to_bits()])
        .collect()
}

#[test]
#[ignore = "helper: run by one_and_two_threads_give_bit_identical_loads in a child process"]
fn child_prints_load_bits() {
    if std::env::var("HYDROFRAC_LATTICE_CHILD").is_ok() {
        let bits: Vec<String> = load_bits().iter().map(|b| format!("{b:x}")).collect();
        println!("LOADBITS {}", bits.join(","));
    }
}

#[test]
fn one_and_two_threads_give_bit_identical_loads() {
    // The lattice runs rows on rayon's global pool; its size is fixed per process, so each
    // thread count runs in a child process of this test binary (RAYON_NUM_THREADS = 1, 2).
    let exe = std::env::current_exe().unwrap();
    let run = |threads: &str| {
        let out = std::process::Command::new(&exe)
            .args([
                "--exact",
                "child_prints_load_bits",
                "--ignored",
                "--nocapture",
                "--test-threads=1",
            ])
            .env("RAYON_NUM_THREADS", threads)
            .env("HYDROFRAC_LATTICE_CHILD", "1")
            .output()
            .unwrap();
        let s = String::from_utf8_lossy(&out.stdout).to_string();
        s.split_whitespace()
            .skip_while(|w| *w != "LOADBITS")
            .nth(1)
            .map(|x| x.to_string())
            .unwrap_or_else(|| panic!("child output: {s}"))
    };
    let (a, b) = (run("1"), run("2"));
    assert!(a.split(',').count() > 60);
    assert_eq!(a, b);
}

/// A "solid" whose faces follow the prescribed opening of the rectangular slot; it takes the
/// loads but ignores them. Its stable step is 2.5 lattice steps, so the fluid subcycles with
/// substeps shorter than its own step.
struct Prescribed {
    t: f64,
    v: f64,
    loads: Option<FaceLoads>,
}
impl SolidModel for Prescribed {
    type Error = CouplingError;
    fn stable_time_step(&self) -> f64 {
        2.5 * DT
    }
    fn boundary(&self) -> SolidBoundary {
        let mut b = rect_slot(
            [0.8e-3, 1.03e-3],
            6.4e-3,
            0.6e-3 + 2.0 * self.v * self.t,
            16,
            self.v,
        );
        b.time = self.t;
        b
    }
    fn apply_loads(&mut self, l: &FaceLoads) -> Result<(), CouplingError> {
        self.loads = Some(l.clone());
        Ok(())
    }
    fn advance(&mut self, dt: f64) -> Result<(), CouplingError> {
        self.t += dt;
        Ok(())
    }
}

#[test]
fn in_a_coupling_cycle_the_lattice_clock_and_injected_volume_follow_the_cycle() {
    // Fluid-fast cycle: macro step 2.5 Δt, n = ⌊2.5⌋ + 1 = 3 substeps of 0.83 Δt, so some fluid
    // calls run no lattice step and some one. References: the lattice clock stays within half
    // a lattice step of the cycle time, the volume injected on the lattice equals the cycle's
    // (up to the volume of calls still waiting for a step, < Q·Δt), and the volume balance of
    // the opening slot holds as in the driven test (0.5 %; this slot is 64 cells; 1 % here
    // dates from the former 0.54 % end effect, measured 0.045 % since the links take the
    // wall velocity where they cross the boundary).
    let v = 5e-3;
    let q = 2.0 * v * 6.4e-3;
    let mut cfg = config(Region {
        origin: [0.0, 0.0],
        size: [8e-3, 2.1e-3],
    });
    cfg.expected_max_speed = q / 1.2e-3;
    let fluid = LatticeFluid::new(cfg).unwrap();
    let cc = CycleConfig {
        max_step: 1.0,
        schedule: InjectionSchedule::constant(q).unwrap(),
        pressure_reference: PressureReference::Net { sigma0: SIGMA0 },
        load_interpolation: LoadInterpolation::Hold,
        fluid_substeps: FluidSubsteps::Interpolated,
    };
    let solid = Prescribed {
        t: 0.0,
        v,
        loads: None,
    };
    let mut c = CouplingCycle::new(solid, fluid, cc).unwrap();
    let mut last = None;
    for _ in 0..800 {
        last = Some(c.step().unwrap());
    }
    assert_eq!(last.unwrap().subcycling, Subcycling::Fluid(3));
    let t = c.time();
    assert!((c.fluid.lattice_time() - t).abs() <= 0.5 * DT + 1e-15);
    let bal = c.fluid.balance();
    assert!(c.injected() - bal.injected >= -1e-15 && c.injected() - bal.injected < q * DT);
    let r = bal.residual() / bal.injected;
    println!(
        "cycle: t = {t:.4e} s, lattice {:.4e} s, {} steps; residual {r:.3e}; transfer worst {:?}",
        c.fluid.lattice_time(),
        c.fluid.monitor().steps,
        c.fluid.worst_transfer()
    );
    assert!(r.abs() < 1e-2);
    // the solid got net pressures (σ0 removed by the cycle): |traction| ≪ σ0
    let l = c.solid.loads.as_ref().unwrap();
    assert!(l.cracks[0].upper.iter().all(|t| t[1].abs() < 1e3));
}

/// A crack that grew between two lattice steps (an insertion in the solid step): the fluid takes
/// the longer faces and is asked for loads before it steps again. The loads must match the new
/// faces: one finite traction per segment of the new faces. Before the fix the per-segment forces of the old faces were indexed with the new count
/// (index out of bounds, a panic).
#[test]
fn loads_follow_faces_that_grew_since_the_last_step() {
    let region = Region {
        origin: [0.0, 0.0],
        size: [8e-3, 2.1e-3],
    };
    let mut f = LatticeFluid::new(config(region)).unwrap();
    let a = slot([1.0e-3, 1.03e-3], 5.0e-3, 0.6e-3, 20, 0.0, 0.0);
    f.update_geometry(&a, &step0()).unwrap();
    for _ in 0..50 {
        f.advance(DT, 0.0).unwrap();
    }
    // the same slot with two more segments (the crack tips moved on by one segment each)
    let b = slot([0.75e-3, 1.03e-3], 5.5e-3, 0.6e-3, 22, 0.0, 0.0);
    f.update_geometry(&b, &step0()).unwrap();
    let l = f.loads(&b).unwrap();
    assert_eq!(l.cracks[0].upper.len(), 22);
    assert_eq!(l.cracks[0].lower.len(), 22);
    assert!(
        l.cracks[0]
            .upper
            .iter()
            .all(|t| t[0].is_finite() && t[1].is_finite())
    );
}

/// A crack-like slot: faces y = ±(h/2)(1 − (x/a)²) about the centre line y = 1.03 mm, x from
/// the centre at 6 mm, half-length a and opening h at time t; stations every 0.25 mm from the
/// centre and at the tips (which meet there), with the velocities of that shape at fixed x.
fn growing_slot(t: f64) -> SolidBoundary {
    let (a0, c, h0, hdot) = (1.0e-3, 0.05, 0.3e-3, 2.5e-3);
    let (a, h) = (a0 + c * t, h0 + hdot * t);
    let (xc, yc, s) = (6.0e-3, 1.03e-3, 0.25e-3);
    let m = ((a / s) - 1e-9).floor() as i64;
    let mut xs: Vec<f64> = vec![-a];
    xs.extend((-m..=m).map(|j| j as f64 * s));
    xs.push(a);
    let face = |sign: f64, id0: usize| {
        let mut f = FacePolyline::default();
        for (k, &x) in xs.iter().enumerate() {
            let xi2 = (x / a).powi(2);
            let y = 0.5 * h * (1.0 - xi2);
            let vy = 0.5 * hdot * (1.0 - xi2) + h * xi2 * c / a;
            let vx = if k == 0 {
                -c
            } else if k + 1 == xs.len() {
                c
            } else {
                0.0
            };
            f.node_ids.push(id0 + k);
            f.positions.push([xc + x, yc + sign * y]);
            f.velocities.push([vx, sign * vy]);
        }
        f
    };
    let (mut upper, mut lower) = (face(1.0, 0), face(-1.0, 1000));
    let n = xs.len() - 1;
    lower.node_ids[0] = upper.node_ids[0];
    lower.node_ids[n] = upper.node_ids[n];
    upper.positions[0][1] = yc;
    lower.positions[0][1] = yc;
    upper.positions[n][1] = yc;
    lower.positions[n][1] = yc;
    SolidBoundary {
        time: t,
        cracks: vec![CrackFaces {
            upper,
            lower,
            well_station: Some(xs.len() / 2),
        }],
        well: Well {
            position: [xc, yc],
            velocity: [0.0; 2],
        },
    }
}

/// The lattice of the [`growing_slot`] tests: the tip bookkeeping of the scenes, the fluid
/// lagging behind the tips as in a scene (the floor holds it 1.5 kPa below σ0), and a band
/// margin (cells; 0 = the whole region).
fn growing_slot_config(region: Region, margin: f64) -> LatticeConfig {
    let mut cfg = config(region);
    cfg.expected_max_speed = 0.06;
    cfg.conserve_opened_mass = true;
    cfg.conserve_closed_mass = true;
    cfg.cavitation_pressure = Some(SIGMA0 - 1500.0);
    cfg.condensation = true;
    cfg.band_margin = margin;
    cfg
}

/// Issue 9's band that grows with the crack: a crack-like slot that opens and lengthens from
/// 1 to 4.5 mm half-length (10 to 45 cells) with the matching injection, once on the whole
/// 120-cell region and once on a band that follows it (`band_margin` = 4 cells). The band
/// starts around the faces, grows as the tips approach its edges and never shrinks; its
/// cells join ahead of the tips, solid, so nothing is created or lost; the pressures, the
/// segment loads and the volume balance are those of the whole-region run to round-off (the
/// same cells step alike; only the polygons' coordinates are shifted), and the force and moment
/// handed to the solid are those the lattice computed.
#[test]
fn growing_band_follows_the_crack_and_matches_the_whole_region() {
    let region = Region {
        origin: [0.0, 0.0],
        size: [12e-3, 2.1e-3],
    };
    let steps = 7000;
    let run = |margin: f64| {
        let mut f = LatticeFluid::new(growing_slot_config(region, margin)).unwrap();
        // before the first geometry: all fluid at rest at the reference pressure, band or not
        assert_eq!(f.pressure_at([6e-3, 1.03e-3]), Some(SIGMA0));
        let mut widths = vec![];
        for k in 0..steps {
            let (t0, t1) = (k as f64 * DT, (k + 1) as f64 * DT);
            let b = growing_slot(t1);
            let q = (crack_area(&b.cracks[0]) - crack_area(&growing_slot(t0).cracks[0])) / DT;
            f.update_geometry(&b, &step0()).unwrap();
            f.advance(DT, q)
                .unwrap_or_else(|e| panic!("margin {margin}, step {k}: {e:?}"));
            widths.push(f.band().size[0]);
        }
        let loads = f.loads(&growing_slot(steps as f64 * DT)).unwrap();
        let t: Vec<[f64; 2]> = [&loads.cracks[0].upper, &loads.cracks[0].lower]
            .into_iter()
            .flatten()
            .copied()
            .collect();
        let worst = f.worst_transfer();
        assert!(
            worst.0 < 1e-12 && worst.1 < 1e-9,
            "margin {margin}: {worst:?}"
        );
        (f.balance(), f.mean_pressure(), t, widths, f.band_growths())
    };
    let (whole, p_whole, t_whole, w_whole, g_whole) = run(0.0);
    let (band, p_band, t_band, w_band, g_band) = run(4.0);
    assert_eq!(g_whole, 0);
    assert!(w_whole.iter().all(|&w| (w - 12e-3).abs() < 1e-12));
    // the band starts at about a third of the region and grows in steps, never shrinking
    assert!(w_band[0] < 0.4 * 12e-3, "{}", w_band[0]);
    assert!(g_band >= 2, "{g_band} growths");
    assert!(w_band.windows(2).all(|w| w[1] >= w[0]));
    assert!(*w_band.last().unwrap() > 2.0 * 4.5e-3);
    // nothing created or lost by the growth; the same books as the whole region
    assert_eq!(band.created, whole.created);
    assert_eq!(band.lost, whole.lost);
    let scale = whole.injected;
    assert!(
        (band.residual() - whole.residual()).abs() < 1e-9 * scale,
        "{band:?} vs {whole:?}"
    );
    let dp = p_whole - SIGMA0;
    assert!(
        (p_band - p_whole).abs() < 1e-9 * dp.abs().max(1.0),
        "{p_band} vs {p_whole}"
    );
    assert_eq!(t_band.len(), t_whole.len());
    // a negative or non-finite margin, or a margin with the gap closure, is a typed error
    for (margin, closure) in [(-1.0, false), (f64::INFINITY, false), (4.0, true)] {
        let mut cfg = config(region);
        cfg.band_margin = margin;
        cfg.gap_closure = closure.then(hydrofrac_lbm::GapClosure::default);
        assert!(matches!(
            LatticeFluid::new(cfg),
            Err(LatticeError::Config {
                field: "band_margin",
                ..
            })
        ));
    }
    let tmax = t_whole.iter().map(|t| t[0].hypot(t[1])).fold(0.0, f64::max);
    for (a, b) in t_band.iter().zip(&t_whole) {
        assert!((a[0] - b[0]).abs() <= 1e-9 * tmax && (a[1] - b[1]).abs() <= 1e-9 * tmax);
    }
}

/// `LatticeConfig::wall_volume_correction` on the growing slot of
/// `growing_band_follows_the_crack_and_matches_the_whole_region`: without it the links miss the
/// slot's change of area (the stations inserted next to the tips add area that no wall
/// velocity swept: a balance residual of 7.2 % of the injected volume); with it every cell's
/// mass follows its fluid area, so the residual is only the difference between the faces'
/// polygon area and the cells' fluid fractions (2.1e-4 of the injected volume measured;
/// asserted below 1e-3), the same on the whole region and on a band that grows twice (the
/// books are carried into the larger band, 1e-9), and the correction booked is the residual
/// it removed (within 20 %: the runs differ after the first correction).
#[test]
fn wall_volume_correction_closes_the_books_of_a_growing_slot() {
    let region = Region {
        origin: [0.0, 0.0],
        size: [12e-3, 2.1e-3],
    };
    let steps = 7000;
    let run = |margin: f64, correct: bool| {
        let mut cfg = growing_slot_config(region, margin);
        cfg.wall_volume_correction = correct;
        let mut f = LatticeFluid::new(cfg).unwrap();
        for k in 0..steps {
            let (t0, t1) = (k as f64 * DT, (k + 1) as f64 * DT);
            let b = growing_slot(t1);
            let q = (crack_area(&b.cracks[0]) - crack_area(&growing_slot(t0).cracks[0])) / DT;
            f.update_geometry(&b, &step0()).unwrap();
            f.advance(DT, q).unwrap();
        }
        (f.balance(), f.band_growths())
    };
    let (plain, _) = run(0.0, false);
    let (whole, _) = run(0.0, true);
    let (band, growths) = run(4.0, true);
    let rel = |b: &hydrofrac_coupling::lattice::VolumeBalance| b.residual() / b.injected;
    println!(
        "growing slot: residual ÷ injected {:.3e} links only, {:.3e} corrected (band {:.3e}, {growths} growths); correction {:.3e}",
        rel(&plain),
        rel(&whole),
        rel(&band),
        whole.wall_correction / whole.injected
    );
    assert_eq!(plain.wall_correction, 0.0);
    assert!(rel(&plain).abs() > 1e-2, "{plain:?}");
    assert!(growths >= 2);
    for b in [&whole, &band] {
        assert!(rel(b).abs() < 1e-3, "{b:?}");
    }
    assert!(
        (rel(&band) - rel(&whole)).abs() < 1e-9,
        "{band:?} vs {whole:?}"
    );
    // with a geometry tolerance the corrections would come in lumps at the full updates: a
    // typed error naming the tolerance
    let mut cfg = growing_slot_config(region, 0.0);
    cfg.wall_volume_correction = true;
    cfg.geometry_tolerance = 0.002;
    assert!(matches!(
        LatticeFluid::new(cfg),
        Err(LatticeError::Config {
            field: "geometry_tolerance",
            ..
        })
    ));
    // what the correction added is what the links missed (the runs differ after the first
    // correction, so to the size of the residual, not round-off)
    assert!(
        (whole.wall_correction - plain.residual()).abs() < 0.2 * plain.residual().abs(),
        "{} vs {}",
        whole.wall_correction,
        plain.residual()
    );
}
