//! Unit tests of hydrofrac-coupling: Eq. 9, schedules, pressure reference, face data.
use hydrofrac_coupling::*;

#[test]
fn zero_step_is_rejected() {
    assert!(matches!(
        substeps(1e-6, 0.0),
        Err(CouplingError::TimeStep {
            field: "dt_small",
            ..
        })
    ));
    assert!(substeps(f64::NAN, 1e-6).is_err());
}

#[test]
fn substep_count_follows_seed_eq_9() {
    // n = ⌊Δt/dt⌋ + 1, so Δt/n < dt always (each substep below the fast side's limit).
    for (a, b, n) in [
        (1e-6, 3e-7, 4),
        (1.0, 1.0, 2),
        (1.0, 2.0, 1),
        (9.9e-5, 1e-5, 10),
    ] {
        let got = substeps(a, b).unwrap();
        assert_eq!(got, n);
        assert!(a / got as f64 <= b);
    }
}

#[test]
fn bad_schedules_name_the_point() {
    use Interpolation::*;
    assert!(matches!(
        InjectionSchedule::new(&[], PiecewiseConstant),
        Err(CouplingError::Schedule { index: 0, .. })
    ));
    assert!(matches!(
        InjectionSchedule::new(&[(0.0, 1.0), (1.0, -1.0)], PiecewiseConstant),
        Err(CouplingError::Schedule { index: 1, .. })
    ));
    assert!(matches!(
        InjectionSchedule::new(&[(0.0, 1.0), (2.0, 1.0), (2.0, 0.0)], PiecewiseLinear),
        Err(CouplingError::Schedule { index: 2, .. })
    ));
    assert!(matches!(
        InjectionSchedule::new(&[(0.5, 1.0)], PiecewiseLinear),
        Err(CouplingError::Schedule { index: 0, .. })
    ));
}

#[test]
fn schedule_volume_is_the_exact_integral() {
    // Pressurisation ramp, plateau, shut-in: the volume over any window equals the closed-form
    // area of the trapezoids (1e-15 relative: only round-off).
    let s = InjectionSchedule::new(
        &[(0.0, 0.0), (1.0, 2.0), (3.0, 2.0), (3.5, 0.0)],
        Interpolation::PiecewiseLinear,
    )
    .unwrap();
    let area = |t: f64| -> f64 {
        // ∫₀ᵗ Q dt in closed form
        if t <= 1.0 {
            t * t
        } else if t <= 3.0 {
            1.0 + 2.0 * (t - 1.0)
        } else if t <= 3.5 {
            let u = t - 3.0;
            5.0 + 2.0 * u - 2.0 * u * u
        } else {
            5.5
        }
    };
    for (a, b) in [(0.0, 0.5), (0.3, 2.7), (0.9, 3.2), (2.0, 10.0), (3.6, 4.0)] {
        let v = s.volume(a, b);
        assert!((v - (area(b) - area(a))).abs() < 1e-14, "{a}..{b}: {v}");
    }
    assert_eq!(s.rate(2.0), 2.0);
    assert_eq!(s.rate(4.0), 0.0);
    assert_eq!(s.rate(-1.0), 0.0);
    let c = InjectionSchedule::constant_then_shut_in(3.0, 2.0).unwrap();
    assert!((c.mean_rate(1.0, 3.0) - 1.5).abs() < 1e-15);
}

fn flat_crack(n: usize, gap: f64) -> SolidBoundary {
    let face = |y: f64, off: usize| FacePolyline {
        node_ids: (0..=n).map(|i| i + off).collect(),
        positions: (0..=n).map(|i| [i as f64 / n as f64, y]).collect(),
        velocities: vec![[0.0, 0.0]; n + 1],
        inverse_masses: vec![],
    };
    SolidBoundary {
        time: 0.0,
        cracks: vec![CrackFaces {
            upper: face(gap, 0),
            lower: face(0.0, 100),
            well_station: Some(0),
        }],
        well: Well::default(),
    }
}

#[test]
fn net_pressure_reference_removes_sigma0_normal_to_each_face() {
    // Absolute p on the faces → net p − σ0: upper face traction (0, p − σ0), lower (0, −(p − σ0)).
    let b = flat_crack(4, 1e-3);
    let mut l = FaceLoads::zeros_like(&b);
    for t in &mut l.cracks[0].upper {
        *t = [0.0, 3e6];
    }
    for t in &mut l.cracks[0].lower {
        *t = [0.0, -3e6];
    }
    PressureReference::Net { sigma0: 1e6 }.to_solid(&mut l, &b);
    assert!(l.cracks[0].upper.iter().all(|t| *t == [0.0, 2e6]));
    assert!(l.cracks[0].lower.iter().all(|t| *t == [0.0, -2e6]));
    // the resultant of a uniform pressure on both faces is zero (self-equilibrated)
    let r = l.resultant(&b);
    assert!(r[0].abs() < 1e-9 && r[1].abs() < 1e-9);
}

#[test]
fn interpolation_uses_chord_velocities_and_same_shape() {
    let a = flat_crack(3, 0.0);
    let mut b = flat_crack(3, 2e-3);
    b.time = 0.5;
    let m = a.interpolate(&b, 0.25);
    assert!((m.time - 0.125).abs() < 1e-15);
    assert!((m.cracks[0].upper.positions[1][1] - 5e-4).abs() < 1e-18);
    assert!((m.cracks[0].upper.velocities[1][1] - 4e-3).abs() < 1e-15);
    assert!(a.same_shape(&b));
    let c = flat_crack(4, 0.0);
    assert!(!a.same_shape(&c));
    let e = m.extrapolate(0.1);
    assert!((e.cracks[0].upper.positions[1][1] - (5e-4 + 4e-4)).abs() < 1e-15);
}
