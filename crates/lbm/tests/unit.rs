//! Unit tests: units, geometry (exact solid fraction), errors, determinism, fp32, sources.
mod common;
use hydrofrac_lbm::*;
use proptest::prelude::*;

#[test]
fn tau_one_half_is_rejected() {
    assert_eq!(lattice_viscosity(0.5), Err(LbmError::Tau { value: 0.5 }));
    assert!(matches!(
        Lattice::<f64>::new(Config::new(4, 4, 0.5)),
        Err(LbmError::Tau { .. })
    ));
    assert!(matches!(
        Units::new(1e-5, 1e-6, 1e3, TimeStep::Tau(0.4)),
        Err(LbmError::Tau { .. })
    ));
    // a Δt too small for the viscosity gives τ ≤ ½ only at Δt = 0, which is rejected as a field
    assert!(matches!(
        Units::new(1e-5, 1e-6, 1e3, TimeStep::Dt(0.0)),
        Err(LbmError::InvalidParameter { name: "dt", .. })
    ));
}

#[test]
fn units_round_trip_and_report_mach_and_pressure_excursion() {
    let u = Units::new(10e-6, 1e-6, 1000.0, TimeStep::Tau(1.0)).unwrap();
    let v = Units::new(10e-6, 1e-6, 1000.0, TimeStep::Dt(u.dt())).unwrap();
    assert!((v.tau() - 1.0).abs() < 1e-12);
    assert!((u.velocity_to_physical(u.velocity_to_lattice(0.03)) - 0.03).abs() < 1e-15);
    assert!((u.force_to_physical(u.force_to_lattice(2.5)) - 2.5).abs() < 1e-12);
    // worked example of reference notes §1.4: C_u = 0.6 m/s, C_p = 360 Pa
    assert!((u.pressure_scale() - 360.0).abs() < 1e-9);
    assert!((u.mach(0.06) - 0.1 * 3f64.sqrt()).abs() < 1e-12);
    assert!((u.pressure_excursion(1.2) - 0.01).abs() < 1e-12);
    assert!((u.reynolds(0.01, 1e-4) - 1.0).abs() < 1e-12);
    let lim = Limits::default();
    let ok = u.check(0.01, 0.5, &lim).unwrap();
    assert!(ok.warnings.is_empty());
    let warn = u.check(0.06, 2.0, &lim).unwrap();
    assert_eq!(warn.warnings.len(), 2);
    assert!(matches!(
        u.check(0.2, 0.5, &lim),
        Err(LbmError::Mach { .. })
    ));
    assert!(matches!(
        u.check(0.01, 20.0, &lim),
        Err(LbmError::PressureExcursion { .. })
    ));
}

#[test]
fn bad_configuration_is_a_typed_error() {
    let c = Config::new(4, 4, 0.8).with_side(Side::West, Bc::Pressure { dp: 0.0 });
    assert!(matches!(
        Lattice::<f64>::new(c),
        Err(LbmError::Boundary { .. })
    ));
    let mut c = Config::new(4, 4, 0.8);
    c.collision = Collision::Trt { magic: -1.0 };
    assert!(matches!(
        Lattice::<f64>::new(c),
        Err(LbmError::InvalidParameter { name: "magic", .. })
    ));
    let c = Config::new(4, 4, 0.8)
        .with_side(
            Side::West,
            Bc::Velocity {
                profile: vec![[0.0; 2]; 3],
            },
        )
        .with_side(Side::East, Bc::Pressure { dp: 0.0 });
    assert!(matches!(
        Lattice::<f64>::new(c),
        Err(LbmError::Boundary { .. })
    ));
    let mut lat: Lattice = Lattice::new(Config::new(4, 4, 0.8)).unwrap();
    assert!(matches!(
        lat.add_source(&[(9, 0)], 1.0),
        Err(LbmError::CellOutOfRange { .. })
    ));
    assert!(SolidObject::rigid(vec![[0.0, 0.0], [1.0, 1.0]], [0.0; 2]).is_err());
}

#[test]
fn exact_solid_fraction_of_a_tilted_half_plane_cell() {
    // Cell [0,1]², solid below the line y = 0.25 + 0.5 x: area = 0.25 + 0.25 = 0.5.
    let o = SolidObject::rigid(
        vec![[-1.0, -0.25], [3.0, 1.75], [3.0, -5.0], [-1.0, -5.0]],
        [0.0; 2],
    )
    .unwrap();
    assert!((o.cell_area(0.0, 0.0) - 0.5).abs() < 1e-14);
    // triangle fully inside one cell
    let t = SolidObject::rigid(vec![[0.1, 0.1], [0.9, 0.1], [0.1, 0.7]], [0.0; 2]).unwrap();
    assert!((t.cell_area(0.0, 0.0) - 0.24).abs() < 1e-14);
    assert_eq!(t.cell_area(1.0, 0.0), 0.0);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]
    #[test]
    fn solid_fractions_sum_to_the_polygon_area(
        ax in 2.0f64..18.0, ay in 2.0f64..18.0, bx in 2.0f64..18.0, by in 2.0f64..18.0,
        cx in 2.0f64..18.0, cy in 2.0f64..18.0)
    {
        // Exact clipping: Σ_cells ε = polygon area to round-off (waLBerla only to 1 cell).
        let v = vec![[ax, ay], [bx, by], [cx, cy]];
        prop_assume!(geometry::signed_area(&v).abs() > 1e-3);
        let o = SolidObject::rigid(v, [0.0; 2]).unwrap();
        let mut lat: Lattice = Lattice::new(Config::new(20, 20, 0.8)).unwrap();
        lat.set_objects(vec![o.clone()]).unwrap();
        let mut s = 0.0;
        for y in 0..20 { for x in 0..20 { s += lat.solid_fraction(x, y); } }
        prop_assert!((s - o.area()).abs() < 1e-9 * o.area().max(1.0), "{} vs {}", s, o.area());
    }
}

#[test]
fn two_objects_in_one_cell_share_it_and_sum_to_at_most_one() {
    // Two faces closer than a cell (crack tip): both objects hold a share of the same cells.
    let mut lat: Lattice = Lattice::new(Config::new(8, 8, 0.8)).unwrap();
    lat.set_objects(vec![
        SolidObject::rectangle(-1.0, -1.0, 9.0, 4.2, [0.0; 2]).unwrap(),
        SolidObject::rectangle(-1.0, 4.7, 9.0, 9.0, [0.0, 0.01]).unwrap(),
    ])
    .unwrap();
    let sh = lat.shares(3, 4);
    assert_eq!(sh.len(), 2);
    assert!((sh[0].eps - 0.2).abs() < 1e-12 && (sh[1].eps - 0.3).abs() < 1e-12);
    assert_eq!(sh[1].v, [0.0, 0.01]);
    assert_eq!(lat.cell_kind(3, 3), kind::SOLID);
    // overlapping objects are renormalised to Σε = 1 (solid)
    lat.set_objects(vec![
        SolidObject::rectangle(-1.0, -1.0, 9.0, 4.6, [0.0; 2]).unwrap(),
        SolidObject::rectangle(-1.0, 4.3, 9.0, 9.0, [0.0; 2]).unwrap(),
    ])
    .unwrap();
    assert_eq!(lat.cell_kind(3, 4), kind::SOLID);
}

#[test]
fn cells_with_less_fluid_than_the_minimum_fraction_are_solid() {
    // Two faces 0.008 cells apart in row 4 (a nearly closed cohesive zone): with the default
    // minimum (rounding only) the row is active and bounces back from both faces; with a
    // minimum fluid fraction of 0.01 it is solid, and a gap of 0.02 stays active.
    let faces = |gap: f64| {
        vec![
            SolidObject::rectangle(-1.0, -1.0, 9.0, 4.5 - 0.5 * gap, [0.0, -1e-3]).unwrap(),
            SolidObject::rectangle(-1.0, 4.5 + 0.5 * gap, 9.0, 9.0, [0.0, 1e-3]).unwrap(),
        ]
    };
    let lattice = |min: f64| {
        let mut c = Config::new(8, 8, 0.8);
        c.min_fluid_fraction = min;
        Lattice::<f64>::new(c).unwrap()
    };
    let mut lat = lattice(DEFAULT_MIN_FLUID_FRACTION);
    lat.set_objects(faces(0.008)).unwrap();
    assert_eq!(lat.cell_kind(3, 4), kind::PARTIAL);
    let mut lat = lattice(0.01);
    lat.set_objects(faces(0.008)).unwrap();
    assert_eq!(lat.cell_kind(3, 4), kind::SOLID);
    assert_eq!(lat.cell_counts().0, 0, "no active cell is left");
    lat.set_objects(faces(0.02)).unwrap();
    assert_eq!(lat.cell_kind(3, 4), kind::PARTIAL);
    // the bound is [0, 1/2): a cell half full of fluid is never solid
    for bad in [-1e-3, 0.5, f64::NAN] {
        let mut c = Config::new(8, 8, 0.8);
        c.min_fluid_fraction = bad;
        assert!(matches!(
            Lattice::<f64>::new(c),
            Err(LbmError::InvalidParameter {
                name: "min_fluid_fraction",
                ..
            })
        ));
    }
}

#[test]
fn incremental_geometry_update_equals_full_rebuild() {
    let slot = |dy: f64| {
        vec![
            SolidObject::rigid(
                vec![
                    [-1.0, 3.3 - dy],
                    [25.0, 4.1 - dy],
                    [25.0, -1.0],
                    [-1.0, -1.0],
                ],
                [0.0, -0.01],
            )
            .unwrap(),
            SolidObject::rigid(
                vec![
                    [-1.0, 12.2 + dy],
                    [-1.0, 17.0],
                    [25.0, 17.0],
                    [25.0, 11.6 + dy],
                ],
                [0.0, 0.01],
            )
            .unwrap(),
        ]
    };
    let mut a: Lattice = Lattice::new(Config::new(24, 16, 0.8)).unwrap();
    a.set_objects(slot(0.0)).unwrap();
    let mut b = a.clone();
    let new = slot(0.7);
    a.update_object(0, new[0].clone()).unwrap();
    a.update_object(1, new[1].clone()).unwrap();
    b.set_objects(new).unwrap();
    for y in 0..16 {
        for x in 0..24 {
            assert_eq!(a.cell_kind(x, y), b.cell_kind(x, y));
            assert_eq!(a.shares(x, y), b.shares(x, y));
        }
    }
}

/// The two faces of a crack along y = 12.3 in a 160 × 24 grid with stations every cell from
/// x = −1 to past the grid: opening `w(x)` (≥ 0), face velocities ±`v(x)`/2.
fn crack_faces(w: &dyn Fn(f64) -> f64, v: &dyn Fn(f64) -> f64) -> [SolidObject; 2] {
    let (ym, l, r, t, b) = (12.3, -1.0, 161.0, 25.0, -1.0);
    let xs: Vec<f64> = (0..=162).map(|i| -1.0 + i as f64).collect();
    let face = |sign: f64| -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
        let p = xs.iter().map(|&x| [x, ym + sign * w(x) / 2.0]).collect();
        let u = xs.iter().map(|&x| [0.0, sign * v(x) / 2.0]).collect();
        (p, u)
    };
    common::crack_solids(face(1.0), face(-1.0), [l, r, b, t])
}

/// An incremental geometry update rebuilds the row plans only over the columns near the cells
/// it recomputed: after moves confined to the crack's tips (as the coupling's tip zone moves
/// them, every step), a tip that advances into new cells, a face that closes a few cells and
/// a move of every vertex, each with steps between them so cells open and close, every row's
/// plan is the one a rebuild from scratch gives (same general cells, shares, links, crossing
/// points and wall velocities, bit for bit), and the partial rebuilds did skip most columns.
#[test]
fn column_wise_plan_rebuilds_equal_whole_row_rebuilds() {
    let mut cfg = Config::new(160, 24, 0.6);
    // walls at rest (as the coupling's crack band; periodic x sides rebuild whole rows)
    cfg.sides = std::array::from_fn(|_| Bc::Wall { velocity: [0.0; 2] });
    cfg.conserve_opened_mass = true;
    cfg.conserve_closed_mass = true;
    cfg.min_fluid_fraction = 0.005;
    let mut lat: Lattice = Lattice::new(cfg).unwrap();
    // a lens between x = 30 and 130 (centre 80), opening 3 cells at the centre
    let lens = |half: f64, w0: f64, bump: f64| {
        move |x: f64| {
            let r = ((x - 80.0) / half).abs();
            let w = w0 * (1.0 - r * r).max(0.0).sqrt();
            // `bump` opens the cells near each tip (within 6 cells of it) a little more
            let near = (half - (x - 80.0).abs()).abs() < 6.0;
            if w > 0.0 && near { w + bump } else { w }
        }
    };
    let vel = |x: f64| 1e-3 * (1.0 + 0.01 * x);
    lat.set_objects(crack_faces(&lens(50.0, 3.0, 0.0), &vel).to_vec())
        .unwrap();
    lat.add_source(&[(80, 12)], 1e-3).unwrap();
    assert!(lat.stale_plan_rows().is_empty());
    let mut moves: Vec<(f64, f64, f64)> = Vec::new();
    // tip-zone moves: the tips open by 0.01 … 0.2 cells
    for k in 1..=20 {
        moves.push((50.0, 3.0, 0.01 * k as f64));
    }
    // the tips advance by a quarter cell at a time (into new cells)
    for k in 1..=8 {
        moves.push((50.0 + 0.25 * k as f64, 3.0, 0.2));
    }
    // the tips close back (cells close), then every vertex moves
    moves.push((51.0, 3.0, 0.0));
    moves.push((51.0, 3.4, 0.0));
    moves.push((49.5, 2.6, 0.05));
    let mut skipped = false;
    for (half, w0, bump) in moves {
        let [u, l] = crack_faces(&lens(half, w0, bump), &vel);
        let upd = lat.update_objects(vec![(0, u), (1, l)]).unwrap();
        skipped |= upd.cells_recomputed < 160 * 24 / 4;
        assert_eq!(
            lat.stale_plan_rows(),
            Vec::<usize>::new(),
            "after {half} {w0} {bump}"
        );
        for _ in 0..3 {
            lat.step().unwrap();
        }
    }
    // the tip-zone moves recomputed a small part of the grid
    assert!(skipped);
}

/// A slot between two faces whose vertex velocities vary along them (a wall velocity
/// gradient, scaled by `s`), the lower face's second vertex raised by `lift` cells.
fn slot_faces(s: f64, lift: f64) -> [SolidObject; 2] {
    let lower = vec![
        [-1.0, 3.3],
        [9.0, 3.7 + lift],
        [17.0, 4.4],
        [25.0, 4.1],
        [25.0, -1.0],
        [-1.0, -1.0],
    ];
    let upper = vec![
        [-1.0, 12.2],
        [-1.0, 17.0],
        [25.0, 17.0],
        [25.0, 11.6],
        [16.0, 11.9],
        [8.0, 12.4],
    ];
    let vel = |pts: &[[f64; 2]], sign: f64| -> Vec<[f64; 2]> {
        pts.iter()
            .map(|p| [1e-3 * s * p[1], sign * s * 1e-3 * (1.0 + 0.1 * p[0])])
            .collect()
    };
    let (vl, vu) = (vel(&lower, -1.0), vel(&upper, 1.0));
    [
        SolidObject::new(lower, vl).unwrap(),
        SolidObject::new(upper, vu).unwrap(),
    ]
}

/// A velocity-only update re-evaluates every wall velocity where the last geometry update took
/// it: the lattice is then the same, bit for bit, as after a full update with a shape that
/// differs only in its velocities (the cells, shares and row plans of the full update), and it
/// keeps being the same over further steps.
#[test]
fn velocity_only_update_equals_full_update_with_the_same_shape() {
    let faces = |s: f64| slot_faces(s, 0.0);
    let mut lat: Lattice = Lattice::new(Config::new(24, 16, 0.8)).unwrap();
    let [l0, u0] = faces(1.0);
    lat.set_objects(vec![l0, u0]).unwrap();
    lat.add_source(&[(12, 8)], 1e-3).unwrap();
    for _ in 0..40 {
        lat.step().unwrap();
    }
    let (mut full, mut fast, mut stale) = (lat.clone(), lat.clone(), lat);
    let [l1, u1] = faces(-2.5);
    fast.update_object_velocities(0, l1.velocities()).unwrap();
    fast.update_object_velocities(1, u1.velocities()).unwrap();
    full.update_objects(vec![(0, l1), (1, u1)]).unwrap();
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for _ in 0..40 {
        full.step().unwrap();
        fast.step().unwrap();
        stale.step().unwrap();
    }
    for y in 0..16 {
        for x in 0..24 {
            assert_eq!(full.shares(x, y), fast.shares(x, y), "cell ({x}, {y})");
        }
    }
    let (a, b) = (full.fields(), fast.fields());
    assert_eq!(bits(&a.dp), bits(&b.dp));
    assert_eq!(bits(&a.ux), bits(&b.ux));
    assert_eq!(bits(&a.uy), bits(&b.uy));
    assert_eq!(full.object_forces(), fast.object_forces());
    // the new velocities did act: the flow differs from the one under the old velocities
    assert_ne!(bits(&stale.fields().uy), bits(&b.uy));
    // bad input is a typed error, not a panic
    assert!(matches!(
        fast.update_object_velocities(2, &[[0.0; 2]; 6]),
        Err(LbmError::Geometry { object: 2, .. })
    ));
    assert!(matches!(
        fast.update_object_velocities(0, &[[0.0; 2]; 5]),
        Err(LbmError::Geometry { object: 0, .. })
    ));
    assert!(matches!(
        fast.update_object_velocities(0, &[[f64::NAN, 0.0]; 6]),
        Err(LbmError::Geometry { object: 0, .. })
    ));
}

/// A geometry update that moves a few vertices and gives every vertex a new velocity
/// recomputes the cells near the moved edges and re-evaluates the wall velocities elsewhere in
/// place: the lattice is the same, bit for bit, as one whose every cell was recomputed from the
/// new shapes (`set_objects`), and it keeps being the same over further steps.
#[test]
fn moving_some_vertices_equals_recomputing_every_cell() {
    let faces = slot_faces;
    let mut lat: Lattice = Lattice::new(Config::new(24, 16, 0.8)).unwrap();
    lat.set_objects(faces(1.0, 0.0).to_vec()).unwrap();
    lat.add_source(&[(12, 8)], 1e-3).unwrap();
    for _ in 0..40 {
        lat.step().unwrap();
    }
    let (mut part, mut whole) = (lat.clone(), lat.clone());
    let [l1, u1] = faces(-2.5, 0.3);
    let upd = part
        .update_objects(vec![(0, l1.clone()), (1, u1.clone())])
        .unwrap();
    whole.set_objects(vec![l1, u1]).unwrap();
    // only the lower face moved: fewer cells were recomputed than the grid holds
    assert!(upd.cells_recomputed > 0 && upd.cells_recomputed < 24 * 16 / 2);
    for y in 0..16 {
        for x in 0..24 {
            assert_eq!(
                part.cell_kind(x, y),
                whole.cell_kind(x, y),
                "cell ({x}, {y})"
            );
            assert_eq!(part.shares(x, y), whole.shares(x, y), "cell ({x}, {y})");
        }
    }
    // the upper face kept its place, yet its cells took the new wall velocities
    let upper_cell = (0..24)
        .flat_map(|x| (0..16).map(move |y| (x, y)))
        .find(|&(x, y)| part.shares(x, y).iter().any(|s| s.object == 1))
        .expect("a cell cut by the upper face");
    let before = lat.shares(upper_cell.0, upper_cell.1)[0].v;
    let after = part.shares(upper_cell.0, upper_cell.1)[0].v;
    assert_ne!(before, after);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for _ in 0..40 {
        part.step().unwrap();
        whole.step().unwrap();
    }
    let (a, b) = (part.fields(), whole.fields());
    assert_eq!(bits(&a.dp), bits(&b.dp));
    assert_eq!(bits(&a.ux), bits(&b.ux));
    assert_eq!(bits(&a.uy), bits(&b.uy));
    assert_eq!(part.object_forces(), whole.object_forces());
}

/// Cells that close hand their fluid to active neighbours and keep none, in either population
/// buffer: over a closing slot, stepped between geometry updates, fully solid cells hold
/// nothing after every step, and the lattice's mass changes only by what no neighbour took.
#[test]
fn closing_cells_leave_no_fluid_in_solid_cells() {
    let face = |y: f64| {
        SolidObject::rigid(
            vec![
                [-1.0, 12.2 - y],
                [-1.0, 17.0],
                [25.0, 17.0],
                [25.0, 11.6 - y],
            ],
            [0.0, -0.01],
        )
        .unwrap()
    };
    let floor = SolidObject::rectangle(-1.0, -1.0, 25.0, 3.3, [0.0; 2]).unwrap();
    let mut lat: Lattice = Lattice::new(Config::new(24, 16, 0.8)).unwrap();
    lat.set_objects(vec![floor, face(0.0)]).unwrap();
    lat.add_source(&[(12, 7)], 1e-3).unwrap();
    let (mut closed, mut lost) = (0, 0.0);
    for k in 1..=60 {
        let m0 = lat.total_mass();
        let upd = lat.update_object(1, face(0.1 * k as f64)).unwrap();
        closed += upd.cells_closed;
        lost += upd.mass_lost;
        // mass is conserved by the update except what no neighbour could take
        assert!((lat.total_mass() + upd.mass_lost - upd.mass_created - m0).abs() < 1e-12);
        lat.step().unwrap();
        assert_eq!(lat.fluid_in_solid_cells(), 0.0, "after update {k}");
    }
    assert!(
        closed >= 24,
        "the face swept whole rows of cells: {closed} closed"
    );
    assert!(lost.abs() < 1e-12);
}

fn psm_scene<T: Real>() -> Lattice<T> {
    let mut cfg = Config::new(40, 20, 0.7);
    cfg.pressure_drop_x = 1e-4;
    let mut lat: Lattice<T> = Lattice::new(cfg).unwrap();
    lat.set_objects(vec![
        SolidObject::rigid(
            vec![[-1.0, 2.3], [41.0, 5.1], [41.0, -1.0], [-1.0, -1.0]],
            [0.001, 0.0],
        )
        .unwrap(),
        SolidObject::rectangle(12.2, 8.4, 17.7, 12.9, [0.0; 2]).unwrap(),
        SolidObject::rectangle(-1.0, 17.6, 41.0, 21.0, [0.0; 2]).unwrap(),
    ])
    .unwrap();
    lat.add_source(&[(30, 10), (31, 10)], 1e-3).unwrap();
    lat
}

#[test]
fn a_band_copied_into_a_larger_lattice_steps_bit_for_bit_as_before() {
    // A closed slot (two moving faces, dyadic coordinates so that shifting them by whole cells
    // is exact) with a source in a 24 x 12 band, copied after 100 steps into a 40 x 16 lattice
    // at offset (10, 3): the next 100 steps give the same cells bit for bit.
    let faces = |d: [f64; 2]| {
        let r = |x0: f64, y0: f64, x1: f64, y1: f64, v: [f64; 2]| {
            SolidObject::rectangle(x0 + d[0], y0 + d[1], x1 + d[0], y1 + d[1], v).unwrap()
        };
        // lower and upper faces opening at ±2e-3, closed at x = 2 and x = 22 by end caps:
        // the fluid never reaches the small band's sides
        vec![
            r(-20.0, -20.0, 60.0, 4.25, [0.0, -2e-3]),
            r(-20.0, 7.75, 60.0, 30.0, [0.0, 2e-3]),
            r(-20.0, 3.0, 2.0, 9.0, [0.0; 2]),
            r(22.0, 3.0, 60.0, 9.0, [0.0; 2]),
        ]
    };
    let walls = |nx: usize, ny: usize| {
        let mut c = Config::new(nx, ny, 0.8);
        c.sides = std::array::from_fn(|_| Bc::Wall { velocity: [0.0; 2] });
        c.conserve_opened_mass = true;
        c
    };
    let mut small: Lattice = Lattice::new(walls(24, 12)).unwrap();
    small.set_objects(faces([0.0; 2])).unwrap();
    small.add_source(&[(11, 6), (12, 6)], 1e-3).unwrap();
    small.run(100).unwrap();
    let mut big: Lattice = Lattice::new(walls(40, 16)).unwrap();
    big.set_objects(faces([10.0, 3.0])).unwrap();
    let copy = big.copy_cells_from(&small, [10, 3]).unwrap();
    assert_eq!(copy.dropped, 0);
    assert_eq!(copy.unfilled, 0, "{copy:?}");
    assert_eq!(copy.copied, small.cell_counts().0);
    assert_eq!(big.total_mass().to_bits(), small.total_mass().to_bits());
    assert_eq!(big.time_step(), 100);
    big.add_source(&[(21, 9), (22, 9)], 1e-3).unwrap();
    small.run(100).unwrap();
    big.run(100).unwrap();
    for y in 0..12 {
        for x in 0..24 {
            let (a, b) = (small.cell_state(x, y), big.cell_state(x + 10, y + 3));
            assert_eq!(a.is_some(), b.is_some());
            if let (Some(a), Some(b)) = (a, b) {
                assert_eq!(a.dp.to_bits(), b.dp.to_bits(), "cell ({x}, {y})");
                assert_eq!(a.u[0].to_bits(), b.u[0].to_bits());
                assert_eq!(a.u[1].to_bits(), b.u[1].to_bits());
            }
        }
    }
    // a source lattice that does not fit is a typed error
    assert!(matches!(
        big.copy_cells_from(&small, [20, 0]),
        Err(LbmError::InvalidParameter { name: "offset", .. })
    ));
}

#[test]
fn serial_and_parallel_runs_are_bitwise_identical() {
    let run = |threads: usize| {
        common::in_pool(threads, || {
            let mut lat = psm_scene::<f64>();
            lat.run(300).unwrap();
            (lat.fields(), lat.object_forces().to_vec())
        })
    };
    let (f1, o1) = run(1);
    let (f2, o2) = run(2);
    assert_eq!(common::bits(&f1.ux), common::bits(&f2.ux));
    assert_eq!(common::bits(&f1.dp), common::bits(&f2.dp));
    assert_eq!(o1, o2);
}

#[test]
fn fp32_storage_follows_fp64_closely() {
    // Deviation storage p̃ = p − w p0 keeps fp32 round-off at ~1e-7 of the deviation itself;
    // after 2000 steps the velocity field differs by < 1e-4 relative (L2).
    let mut a = psm_scene::<f64>();
    let mut b = psm_scene::<f32>();
    a.run(2000).unwrap();
    b.run(2000).unwrap();
    let (fa, fb) = (a.fields(), b.fields());
    let e = common::rel_l2(&fb.ux, &fa.ux);
    println!("fp32 vs fp64 L2 = {e:.2e}");
    assert!(e < 1e-4, "{e}");
}

/// n × n box with bounce-back walls, the north one (the lid) moving at `lid`.
fn walled_box(n: usize, tau: f64, lid: [f64; 2]) -> Config {
    Config::new(n, n, tau)
        .with_side(Side::West, Bc::Wall { velocity: [0.0; 2] })
        .with_side(Side::East, Bc::Wall { velocity: [0.0; 2] })
        .with_side(Side::South, Bc::Wall { velocity: [0.0; 2] })
        .with_side(Side::North, Bc::Wall { velocity: lid })
}

#[test]
fn injection_source_adds_p0_times_volume_rate_each_step() {
    // Closed box: Σδp grows by exactly p0·Q per step (mass source of the He–Luo continuity).
    let c = walled_box(16, 0.8, [0.0; 2]);
    let mut lat: Lattice = Lattice::new(c).unwrap();
    let q = 2e-3;
    lat.add_source(&[(7, 7), (8, 8), (7, 8)], q).unwrap();
    lat.run(500).unwrap();
    let expect = 500.0 * q / 3.0;
    assert!((lat.total_mass() - expect).abs() < 1e-12 * expect.max(1.0));
}

#[test]
fn tau_sweep_is_stable_or_rejected_with_a_typed_error() {
    // Lid-driven cavity (lid 0.05, 32²) for τ from 0.51 to 2: each run either stays finite
    // and bounded by the lid speed (max |u| ≤ 1.5 U) or stops with LbmError::NonFinite.
    for tau in [0.51, 0.52, 0.55, 0.6, 0.8, 1.0, 1.5, 2.0] {
        let c = walled_box(32, tau, [0.05, 0.0]);
        let mut lat: Lattice = Lattice::new(c).unwrap();
        match lat.run(3000) {
            Ok(()) => {
                let s = lat.summary(&Limits::default()).unwrap();
                println!("tau {tau}: stable, Ma = {:.3}", s.limits.mach);
                assert!(s.limits.mach / 3f64.sqrt() <= 1.5 * 0.05);
            }
            Err(LbmError::NonFinite { step, .. }) => println!("tau {tau}: diverged at step {step}"),
            Err(e) => panic!("unexpected error {e}"),
        }
    }
    for tau in [0.5, 0.3, f64::NAN] {
        assert!(matches!(
            Lattice::<f64>::new(Config::new(8, 8, tau)),
            Err(LbmError::Tau { .. })
        ));
    }
}

#[test]
fn divergence_is_reported_with_cell_and_step() {
    // τ → ½ with a lid at Ma ≈ 0.7: BGK diverges; the first non-finite step is reported
    // with a cell that really holds a non-finite value, and earlier steps were finite.
    let c = walled_box(48, 0.5001, [0.4, 0.0]);
    let mut lat: Lattice = Lattice::new(c).unwrap();
    let mut got = None;
    for _ in 0..20_000 {
        match lat.step() {
            Ok(()) => {
                let ok = lat.fields().dp.iter().all(|v| v.is_finite());
                assert!(ok, "a non-finite state went unreported");
            }
            Err(e) => {
                got = Some(e);
                break;
            }
        }
    }
    match got {
        Some(LbmError::NonFinite { x, y, step }) => {
            assert!(x < 48 && y < 48 && step > 0);
            // the reported cell's stored populations are non-finite, so the next pre-collision
            // state of it or of a neighbour is non-finite
            let f = lat.fields();
            let bad =
                |c: usize| !(f.dp[c].is_finite() && f.ux[c].is_finite() && f.uy[c].is_finite());
            let near = (y.saturating_sub(1)..=(y + 1).min(47))
                .any(|yy| (x.saturating_sub(1)..=(x + 1).min(47)).any(|xx| bad(yy * 48 + xx)));
            assert!(
                near,
                "reported cell ({x}, {y}) at step {step} is not next to a bad value"
            );
        }
        other => panic!("expected NonFinite, got {other:?}"),
    }
}

/// The cavitation floor raises exactly the cells below it to it (on the stored, post-collision
/// densities), returns the fluid it added (Σ of the deficits), leaves the cells above it alone
/// (a second call adds nothing), and adds the fluid at rest (the total momentum after the next
/// streaming is unchanged on a periodic lattice); a non-finite floor is a typed error.
#[test]
fn cavitation_floor_adds_the_deficit_at_rest_and_nothing_else() {
    let mut cfg = Config::new(6, 4, 0.8);
    for side in [Side::West, Side::East, Side::South, Side::North] {
        cfg = cfg.with_side(side, Bc::Periodic);
    }
    let mut lat: Lattice = Lattice::new(cfg).unwrap();
    // a pressure ramp from −0.02 to +0.005 with a shear flow
    let dp = |x: usize| -0.02 + 0.005 * x as f64;
    lat.set_equilibrium(|x, y| (dp(x), [1e-3 * y as f64, -5e-4]));
    let momentum = |lat: &Lattice| {
        let mut j = [0.0; 2];
        for y in 0..4 {
            for x in 0..6 {
                let c = lat.cell_state(x, y).unwrap();
                j[0] += c.u[0];
                j[1] += c.u[1];
            }
        }
        j
    };
    let j0 = momentum(&lat);
    let floor = -0.01;
    let deficit: f64 = 4.0 * (0..6).map(|x| (floor - dp(x)).max(0.0)).sum::<f64>();
    let want: f64 = 4.0 * (0..6).map(|x| dp(x).max(floor)).sum::<f64>();
    let added = lat.apply_cavitation(floor).unwrap();
    assert!((added - deficit).abs() < 1e-15, "{added} vs {deficit}");
    assert!((lat.total_mass() - want).abs() < 1e-14);
    // the raised cells sit at the floor to round-off
    assert!(lat.apply_cavitation(floor).unwrap() < 1e-15);
    let j1 = momentum(&lat);
    assert!((j1[0] - j0[0]).abs() < 1e-15 && (j1[1] - j0[1]).abs() < 1e-15);
    assert!(matches!(
        lat.apply_cavitation(f64::NAN),
        Err(LbmError::InvalidParameter { name: "dp_min", .. })
    ));
}

/// With condensation the floor books what it added as each cell's vapour and takes it back
/// once the cell's pressure stands above the floor again — never more than the cell received,
/// never from a cell that never cavitated — so the total mass changes by exactly (added −
/// removed) and the vapour held is their difference; a non-finite floor is a typed error.
#[test]
fn condensation_takes_back_the_cavitation_fill_once_the_liquid_returns() {
    let mut cfg = Config::new(6, 4, 0.8);
    for side in [Side::West, Side::East, Side::South, Side::North] {
        cfg = cfg.with_side(side, Bc::Periodic);
    }
    let mut lat: Lattice = Lattice::new(cfg).unwrap();
    let floor = -0.01;
    // columns 0–1 below the floor (deficits 0.01, 0.005), the rest above it
    let dp = |x: usize| -0.02 + 0.005 * x as f64;
    lat.set_equilibrium(|x, _| (dp(x), [0.0, 0.0]));
    let m0 = lat.total_mass();
    let (added, removed) = lat.apply_cavitation_reversible(floor).unwrap();
    let deficit = 4.0 * (0.01 + 0.005);
    assert!(
        (added - deficit).abs() < 1e-15 && removed == 0.0,
        "{added} {removed}"
    );
    assert!((lat.vapour() - deficit).abs() < 1e-15);
    assert!((lat.total_mass() - m0 - deficit).abs() < 1e-14);
    // the liquid returns: every cell at +0.004 above the floor → the two vapour columns give
    // back min(vapour, 0.004) each, the others (no vapour) keep their fluid
    lat.set_equilibrium(|_, _| (floor + 0.004, [0.0, 0.0]));
    let m1 = lat.total_mass();
    let (added, removed) = lat.apply_cavitation_reversible(floor).unwrap();
    let back = 4.0 * (0.004 + 0.004);
    assert!(
        added == 0.0 && (removed - back).abs() < 1e-15,
        "{added} {removed}"
    );
    assert!((lat.total_mass() - (m1 - back)).abs() < 1e-14);
    assert!((lat.vapour() - (deficit - back)).abs() < 1e-15);
    // the vapour cells now stand at the floor: a second call moves nothing
    let (a2, r2) = lat.apply_cavitation_reversible(floor).unwrap();
    assert!(a2 < 1e-15 && r2 < 1e-15, "{a2} {r2}");
    // well above the floor: column 0 (vapour 0.006 left) and column 1 (0.001) empty out
    lat.set_equilibrium(|_, _| (0.05, [0.0, 0.0]));
    let (_, removed) = lat.apply_cavitation_reversible(floor).unwrap();
    assert!((removed - 4.0 * (0.006 + 0.001)).abs() < 1e-15, "{removed}");
    assert!(lat.vapour().abs() < 1e-15);
    assert!(matches!(
        lat.apply_cavitation_reversible(f64::INFINITY),
        Err(LbmError::InvalidParameter { name: "dp_min", .. })
    ));
}

/// A sliver cell (one active cell walled in on all eight sides, the open channel two rows
/// above) that closes: with `conserve_closed_mass` its fluid goes to the channel's cells within
/// two cells (nothing lost, Σδp conserved) and its vapour moves with it (the lattice's vapour
/// unchanged by the update); without, its fluid is booked as lost.
#[test]
fn closing_sliver_cells_hand_their_fluid_and_vapour_to_cells_two_away() {
    let rect = |x0: f64, y0: f64, x1: f64, y1: f64| {
        SolidObject::rectangle(x0, y0, x1, y1, [0.0; 2]).unwrap()
    };
    for conserve in [true, false] {
        let mut cfg = Config::new(24, 12, 0.8);
        cfg.conserve_closed_mass = conserve;
        let mut lat: Lattice = Lattice::new(cfg).unwrap();
        // rows 0–2 and row 4 solid, row 3 solid except the pocket cell (5, 3); rows 5–9 open
        lat.set_objects(vec![
            rect(-1.0, -1.0, 25.0, 3.0),
            rect(-1.0, 4.0, 25.0, 5.0),
            rect(-1.0, 3.0, 5.0, 4.0),
            rect(6.0, 3.0, 25.0, 4.0),
            rect(-1.0, 10.0, 25.0, 13.0),
        ])
        .unwrap();
        assert_eq!(
            lat.cell_kind(5, 3),
            lattice::kind::FLUID,
            "the pocket is open"
        );
        assert_eq!(lat.cell_kind(5, 4), lattice::kind::SOLID);
        lat.set_equilibrium(|_, _| (-0.02, [0.0; 2]));
        // the floor fills every open cell to −0.01: 0.01 of vapour each
        let (added, _) = lat.apply_cavitation_reversible(-0.01).unwrap();
        assert!(added > 0.0);
        let (m0, v0) = (lat.total_mass(), lat.vapour());
        let pocket = lat.cell_state(5, 3).unwrap().dp;
        let upd = lat.update_object(2, rect(-1.0, 3.0, 6.0, 4.0)).unwrap();
        assert_eq!(upd.cells_closed, 1);
        if conserve {
            assert_eq!(upd.mass_lost, 0.0);
            assert!((lat.total_mass() - m0).abs() < 1e-14, "Σδp conserved");
            assert!((lat.vapour() - v0).abs() < 1e-14, "the vapour moved");
            // the channel's cells within two cells of the pocket took its fluid
            assert!(lat.cell_state(5, 5).unwrap().dp < -0.01);
        } else {
            assert!((upd.mass_lost - pocket).abs() < 1e-14, "{upd:?}");
            assert!((lat.total_mass() + upd.mass_lost - m0).abs() < 1e-14);
        }
    }
}

/// With `conserve_opened_mass` a cell that opens takes its fluid from its active neighbours:
/// over an opening slot (the upper face lifting through whole rows of cells, fluid injected
/// and pressurised), every geometry update conserves Σδp exactly and books nothing as
/// created; without it the same updates create fluid at the neighbours' pressure (booked, and
/// nonzero here since the fluid is pressurised).
#[test]
fn opening_cells_take_their_fluid_from_their_neighbours() {
    let face = |y: f64| {
        SolidObject::rigid(
            vec![[-1.0, 8.2 + y], [-1.0, 17.0], [25.0, 17.0], [25.0, 8.6 + y]],
            [0.0, 0.01],
        )
        .unwrap()
    };
    for conserve in [true, false] {
        let floor = SolidObject::rectangle(-1.0, -1.0, 25.0, 3.3, [0.0; 2]).unwrap();
        let mut cfg = Config::new(24, 16, 0.8);
        cfg.conserve_opened_mass = conserve;
        let mut lat: Lattice = Lattice::new(cfg).unwrap();
        lat.set_objects(vec![floor, face(0.0)]).unwrap();
        lat.add_source(&[(12, 5)], 2e-3).unwrap();
        let (mut opened, mut created) = (0, 0.0);
        for k in 1..=50 {
            lat.step().unwrap();
            let m0 = lat.total_mass();
            let upd = lat.update_object(1, face(0.1 * k as f64)).unwrap();
            opened += upd.cells_opened;
            created += upd.mass_created.abs();
            assert!((lat.total_mass() + upd.mass_lost - upd.mass_created - m0).abs() < 1e-12);
            if conserve {
                assert_eq!(upd.mass_created, 0.0, "update {k}");
            }
        }
        assert!(opened >= 96, "the face opened four rows of cells: {opened}");
        if conserve {
            assert_eq!(created, 0.0);
        } else {
            assert!(
                created > 1e-3,
                "pressurised cells opened: created {created:e}"
            );
        }
    }
}
