//! Unit tests of hydrofrac-lubrication: typed errors and small exact properties.
use hydrofrac_lubrication::*;

fn stations(n: usize, len: f64) -> Vec<f64> {
    (0..=n).map(|i| len * i as f64 / n as f64).collect()
}

#[test]
fn negative_viscosity_is_rejected() {
    assert!(matches!(
        Fluid::new(-1.0, WATER_COMPRESSIBILITY, 0.0),
        Err(LubricationError::Viscosity { value }) if value == -1.0
    ));
    assert!(matches!(
        cubic_law_flux(1e-3, f64::NAN, 1.0),
        Err(LubricationError::Viscosity { .. })
    ));
}

#[test]
fn zero_or_nan_compressibility_is_rejected() {
    for c in [0.0, -1e-10, f64::NAN] {
        assert!(matches!(
            Fluid::new(1e-3, c, 0.0),
            Err(LubricationError::NotPositive {
                field: "compressibility",
                ..
            })
        ));
    }
    assert!(matches!(
        Fluid::new(1e-3, 1e-10, f64::INFINITY),
        Err(LubricationError::NotFinite {
            field: "reference_pressure",
            ..
        })
    ));
}

#[test]
fn non_increasing_stations_are_rejected_with_index() {
    let f = Fluid::water(0.0).unwrap();
    let cfg = LubricationConfig::new(vec![0.0, 1.0, 1.0, 2.0], f, Well::SymmetryPlane);
    assert!(matches!(
        LubricationSolver::new(cfg),
        Err(LubricationError::Stations { index: 2 })
    ));
    let cfg = LubricationConfig::new(vec![0.0], f, Well::SymmetryPlane);
    assert!(matches!(
        LubricationSolver::new(cfg),
        Err(LubricationError::Stations { index: 0 })
    ));
}

#[test]
fn well_on_path_end_is_rejected() {
    let f = Fluid::water(0.0).unwrap();
    for k in [0, 4, 9] {
        let cfg = LubricationConfig::new(stations(4, 1.0), f, Well::Station(k));
        assert!(matches!(
            LubricationSolver::new(cfg),
            Err(LubricationError::WellStation { station, stations: 5 }) if station == k
        ));
    }
}

#[test]
fn bad_step_inputs_are_rejected() {
    let f = Fluid::water(0.0).unwrap();
    let mut s = LubricationSolver::new(LubricationConfig::new(
        stations(4, 1.0),
        f,
        Well::SymmetryPlane,
    ))
    .unwrap();
    let w = [1e-4; 5];
    let g = Geometry::stations(&w);
    assert!(matches!(
        s.step(0.0, 1e-6, &g),
        Err(LubricationError::NotPositive { field: "dt", .. })
    ));
    assert!(matches!(
        s.step(1e-3, -1e-6, &g),
        Err(LubricationError::Negative {
            field: "total_rate",
            ..
        })
    ));
    assert!(matches!(
        s.step(1e-3, 1e-6, &Geometry::stations(&[1e-4; 4])),
        Err(LubricationError::Length {
            field: "apertures",
            expected: 5,
            got: 4
        })
    ));
    assert!(matches!(
        s.step(
            1e-3,
            1e-6,
            &Geometry::stations(&[1e-4, 1e-4, f64::NAN, 1e-4, 1e-4])
        ),
        Err(LubricationError::BadGeometry {
            field: "apertures",
            index: 2,
            ..
        })
    ));
    let c = [0.0, 0.0, -1.0, 0.0, 0.0];
    assert!(matches!(
        s.step(1e-3, 1e-6, &g.with_compliance(&c)),
        Err(LubricationError::NegativeCompliance { index: 2, .. })
    ));
}

#[test]
fn injection_without_a_well_is_rejected() {
    let f = Fluid::water(0.0).unwrap();
    let mut s =
        LubricationSolver::new(LubricationConfig::new(stations(4, 1.0), f, Well::None)).unwrap();
    let w = [1e-4; 5];
    s.fill(&Geometry::stations(&w), 0.0).unwrap();
    assert!(s.step(1e-3, 1e-6, &Geometry::stations(&w)).is_err());
    assert!(s.step(1e-3, 0.0, &Geometry::stations(&w)).is_ok());
}

#[test]
fn empty_open_crack_without_fluid_is_a_typed_decompression_error() {
    // Zero lag: an open cell must be full; an open crack with no fluid at all cannot be, and the
    // solver says so instead of returning a negative density.
    let f = Fluid::water(0.0).unwrap();
    let mut s =
        LubricationSolver::new(LubricationConfig::new(stations(4, 1.0), f, Well::None)).unwrap();
    let w = [1e-4; 5];
    assert!(matches!(
        s.step(1e-3, 0.0, &Geometry::stations(&w)),
        Err(LubricationError::Decompressed { .. })
    ));
}

#[test]
fn regrid_rejects_bad_carry() {
    let f = Fluid::water(0.0).unwrap();
    let mut s = LubricationSolver::new(LubricationConfig::new(
        stations(2, 1.0),
        f,
        Well::SymmetryPlane,
    ))
    .unwrap();
    assert!(matches!(
        s.regrid(
            stations(3, 1.5),
            Well::SymmetryPlane,
            &[Some(0), Some(0), None]
        ),
        Err(LubricationError::Carry { index: 1, old: 0 })
    ));
    assert!(matches!(
        s.regrid(stations(3, 1.5), Well::SymmetryPlane, &[Some(0), None]),
        Err(LubricationError::Length { field: "carry", .. })
    ));
}

#[test]
fn full_model_splits_rate_between_wings_symmetrically() {
    // Symmetric geometry about the well: the solution must be mirror-symmetric and each wing
    // must hold half the injected fluid.
    let f = Fluid::new(1e-3, WATER_COMPRESSIBILITY, 0.0).unwrap();
    let st: Vec<f64> = (0..=10).map(|i| -0.5 + 0.1 * i as f64).collect();
    let mut s =
        LubricationSolver::new(LubricationConfig::new(st.clone(), f, Well::Station(5))).unwrap();
    let w: Vec<f64> = st
        .iter()
        .map(|x| 1e-4 * (1.0 - (2.0 * x).powi(2)).max(0.0).sqrt())
        .collect();
    s.fill(&Geometry::stations(&w), 0.0).unwrap();
    for _ in 0..20 {
        s.step(1e-4, 1e-7, &Geometry::stations(&w)).unwrap();
    }
    let p = s.cell_pressures();
    let m = s.cell_fluid();
    for i in 0..5 {
        assert!((p[i] - p[9 - i]).abs() <= 1e-9 * p[4].abs());
    }
    let left: f64 = m[..5].iter().sum();
    let right: f64 = m[5..].iter().sum();
    assert!((left - right).abs() < 1e-12 * (left + right));
    let (a, b) = s.fronts();
    // zero lag: the fronts are the crack tips (the end stations, where w = 0)
    assert_eq!(a, Some(-0.5));
    assert_eq!(b, Some(0.5));
}
