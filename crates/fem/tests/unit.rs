//! Unit tests of hydrofrac-fem: kernels, laws, conditions, errors, determinism.
#![allow(clippy::needless_range_loop)]
mod common;

use common::grid;
use hydrofrac_fem::*;
use hydrofrac_topo::Mesh;

fn steel() -> ElasticMaterial {
    ElasticMaterial::plane_strain(200e9, 0.3, 7800.0).unwrap()
}

#[test]
fn incompressible_poisson_ratio_is_rejected() {
    assert_eq!(
        plane_strain_modulus(1e9, 0.5),
        Err(FemError::PoissonRatio { value: 0.5 })
    );
    assert_eq!(
        ElasticMaterial::plane_strain(1e9, 0.55, 1000.0),
        Err(FemError::PoissonRatio { value: 0.55 })
    );
}

#[test]
fn negative_density_and_modulus_are_rejected() {
    assert!(matches!(
        ElasticMaterial::plane_strain(1e9, 0.2, -1.0),
        Err(FemError::NonPositive {
            field: "density",
            ..
        })
    ));
    assert!(matches!(
        ElasticMaterial::plane_strain(f64::NAN, 0.2, 1.0),
        Err(FemError::NonPositive { field: "young", .. })
    ));
}

#[test]
fn zero_area_element_is_a_typed_error() {
    // Collinear triangle: rejected by the mesh (typed TopoError) before the model sees it.
    let r = Mesh::from_triangles(
        vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [0.0, 1.0]],
        vec![[0, 1, 2], [0, 1, 3]],
    );
    assert!(r.is_err());
}

/// Patch test: a linear displacement field on a distorted patch gives the exact uniform stress and
/// zero internal force at interior nodes (constant-strain elements reproduce it exactly; the
/// 1e-10 bound leaves room for round-off of O(1e-16) × the ~1e3 condition of the distorted map).
#[test]
fn patch_test_linear_field_gives_exact_uniform_stress() {
    let (nx, ny) = (6, 5);
    let mesh = grid(1.0, 0.8, nx, ny, 0.3, 1.0, 7);
    let mat = steel();
    let law = BilinearLaw::new(1e6, 1e6, 10.0, 0.01).unwrap();
    let mut model = Model::new(mesh, mat, law).unwrap();
    let (a, b, c, d, e, f) = (1e-4, -2e-4, 3e-4, 0.5e-4, 1e-5, -3e-5);
    let coords = model.mesh().coordinates().to_vec();
    let mut u = vec![0.0; 2 * coords.len()];
    for (i, p) in coords.iter().enumerate() {
        u[2 * i] = e + a * p[0] + b * p[1];
        u[2 * i + 1] = f + c * p[0] + d * p[1];
    }
    let v = vec![0.0; u.len()];
    model.set_state(&u, &v).unwrap();
    let (d11, d12, d33) = mat.d_constants();
    let eps = [a, d, b + c];
    let exact = [
        d11 * eps[0] + d12 * eps[1],
        d12 * eps[0] + d11 * eps[1],
        d33 * eps[2],
    ];
    let smax = exact.iter().fold(0.0f64, |m, s| m.max(s.abs()));
    for s in model.element_stresses() {
        for k in 0..3 {
            assert!(
                (s[k] - exact[k]).abs() <= 1e-10 * smax,
                "{s:?} vs {exact:?}"
            );
        }
    }
    // interior nodes: zero force relative to the force scale σ·h
    let fscale = smax * 0.8 / ny as f64;
    let mut checked = 0;
    for j in 1..ny {
        for i in 1..nx {
            let n = common::grid_node(nx, i, j) as usize;
            let fi = model.internal_force();
            assert!(fi[2 * n].abs() <= 1e-10 * fscale && fi[2 * n + 1].abs() <= 1e-10 * fscale);
            checked += 1;
        }
    }
    assert_eq!(checked, (nx - 1) * (ny - 1));
}

/// The bilinear law dissipates exactly φ when driven to failure (envelope area ½ σ_c δ_c).
#[test]
fn bilinear_law_dissipates_phi() {
    let law = BilinearLaw::new(2e6, 2e6, 50.0, 0.05).unwrap();
    let mut s = law.initial_state();
    let (mut w, mut prev_d, mut prev_t) = (0.0, 0.0, 0.0);
    let n = 20000;
    for i in 1..=n {
        let d = 1.2 * law.delta_c() * i as f64 / n as f64;
        let r = law.evaluate(&s, d, 0.0);
        w += 0.5 * (d - prev_d) * (r.traction_n + prev_t);
        prev_d = d;
        prev_t = r.traction_n;
        s = r.state;
    }
    assert!(law.is_failed(&s));
    // trapezoid error on a piecewise-linear curve with kinks: O(step) ≈ 6e-5 relative
    assert!((w - 50.0).abs() < 1e-3 * 50.0, "w = {w}");
    assert!((law.dissipated_energy(&s) - 50.0).abs() < 1e-12);
}

#[test]
fn facet_pressure_on_a_cut_is_self_equilibrated_and_sized_p_l() {
    let mesh = grid(1.0, 1.0, 4, 4, 0.0, 1.0, 1);
    let mut model =
        Model::new(mesh, steel(), BilinearLaw::new(1e6, 1e6, 1.0, 0.1).unwrap()).unwrap();
    // the horizontal facets (0,2)-(1,2) (touches the boundary) and (1,2)-(2,2)
    let find = |m: &Mesh, a: u32, b: u32| {
        (0..m.num_facets() as u32)
            .find(|&f| {
                let n = m.facet_nodes(f);
                (n[0] == a && n[1] == b) || (n[0] == b && n[1] == a)
            })
            .unwrap()
    };
    let g = |i| common::grid_node(4, i, 2);
    let fa = find(model.mesh(), g(0), g(1));
    let fb = find(model.mesh(), g(1), g(2));
    assert!(matches!(
        model.set_facet_pressure(fa, 1e6),
        Err(FemError::FacetNotLoadable { .. })
    ));
    model.cut_facets(&[fa, fb]).unwrap();
    model.set_facet_pressures(&[(fa, 1e6), (fb, 1e6)]).unwrap();
    let fe = model.external_force();
    let (sx, sy): (f64, f64) = (
        fe.iter().step_by(2).sum(),
        fe.iter().skip(1).step_by(2).sum(),
    );
    // self-equilibrated: the two faces push apart with equal and opposite resultants
    assert!(sx.abs() < 1e-6 && sy.abs() < 1e-6);
    // p L per face, half to each node; at the still-shared (pinched) node (2,2) the two faces'
    // halves cancel: the upward sum is p (L_a + L_b / 2) = 1e6 × 0.375
    let up: f64 = fe.iter().skip(1).step_by(2).filter(|&&x| x > 0.0).sum();
    assert!((up - 1e6 * 0.375).abs() < 1e-6, "{up}");
}

/// The fused tile kernel (the default internal-force update) and the two-pass reference kernel
/// (element buffer + CSR gather) must give the same bits: both sum each node's element
/// contributions in ascending element order. Checked on a distorted multi-tile mesh with an
/// initial stress, after cutting facets (new nodes appended at the end), on a node-scrambled
/// mesh (where the fused kernel must step aside), and with 1- and 2-thread pools.
#[test]
fn fused_internal_force_equals_two_pass_bit_for_bit() {
    use rand::{Rng, SeedableRng};
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let check = |m: &mut Model<BilinearLaw>, threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            m.update_internal_force();
            let fused = bits(m.internal_force());
            m.update_internal_force_two_pass();
            let two = bits(m.internal_force());
            assert_eq!(fused, two, "{threads} threads");
            fused
        })
    };
    let (nx, ny) = (300, 120);
    let mesh = grid(3.0, 1.2, nx, ny, 0.2, 1.01, 9);
    let nn = mesh.num_nodes();
    let law = BilinearLaw::new(1e6, 1e6, 1.0, 0.1).unwrap();
    let mut m = Model::new(mesh, steel(), law).unwrap();
    m.set_initial_stress([-1e6, -2e6, 3e5]).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
    let u: Vec<f64> = (0..2 * nn)
        .map(|_| 1e-6 * (2.0 * rng.random::<f64>() - 1.0))
        .collect();
    m.set_state(&u, &vec![0.0; 2 * nn]).unwrap();
    assert!(nn > 2 * 16384, "the mesh must span several node tiles");
    assert!(m.uses_fused_internal_force());
    let r = m.internal_force_redundancy();
    eprintln!("fused kernel on a banded mesh: redundancy {r:.3}");
    assert!((1.0..1.5).contains(&r));
    let a = check(&mut m, 1);
    let b = check(&mut m, 2);
    assert_eq!(a, b);
    // a cut through the middle row appends nodes at the end
    let row: Vec<u32> = (0..m.mesh().num_facets() as u32)
        .filter(|&f| {
            let [p, q] = m.mesh().facet_nodes(f);
            let (p, q) = (p as usize, q as usize);
            p / (nx + 1) == ny / 2
                && q / (nx + 1) == ny / 2
                && p % (nx + 1) > 10
                && q % (nx + 1) > 10
                && p % (nx + 1) < 290
                && q % (nx + 1) < 290
        })
        .collect();
    assert!(row.len() > 250);
    m.cut_facets(&row).unwrap();
    assert!(m.num_nodes() > nn);
    let a = check(&mut m, 1);
    let b = check(&mut m, 2);
    assert_eq!(a, b);
    // scrambled node numbering: tiles would recompute most elements, so the two-pass kernel runs
    let mesh = grid(3.0, 1.2, nx, ny, 0.2, 1.01, 9);
    let mut perm: Vec<usize> = (0..nn).collect();
    for i in (1..nn).rev() {
        perm.swap(i, rng.random_range(0..=i));
    }
    let mut coords = vec![[0.0; 2]; nn];
    for (old, &new) in perm.iter().enumerate() {
        coords[new] = mesh.coordinates()[old];
    }
    let tris: Vec<[usize; 3]> = mesh
        .elements()
        .iter()
        .map(|t| t.map(|n| perm[n as usize]))
        .collect();
    let mut s = Model::new(Mesh::from_triangles(coords, tris).unwrap(), steel(), law).unwrap();
    assert!(!s.uses_fused_internal_force());
    s.set_state(&u, &vec![0.0; 2 * nn]).unwrap();
    let a = check(&mut s, 1);
    let b = check(&mut s, 2);
    assert_eq!(a, b);
}

/// `rekick_load_change` turns velocity Verlet's half-old/half-new load split into the leapfrog
/// of the new load: with a load L set between steps n−1 and n (and re-kicked),
/// x_{n+1} − 2x_n + x_{n−1} = Δt² M⁻¹ (F(x_n) + L) on every free dof (undamped), where the
/// un-kicked step gives Δt² M⁻¹ (F(x_n) + ½L_old + ½L). Checked against two runs that differ
/// only in the re-kick.
#[test]
fn rekicked_load_acts_over_the_whole_step() {
    let make = || {
        let mesh = grid(1.0, 1.0, 4, 4, 0.0, 1.0, 1);
        let mut m =
            Model::new(mesh, steel(), BilinearLaw::new(1e6, 1e6, 1.0, 0.1).unwrap()).unwrap();
        for i in 0..=4 {
            let n = common::grid_node(4, i, 0);
            m.set_constraint(n, Dof::X, Constraint::Fixed).unwrap();
            m.set_constraint(n, Dof::Y, Constraint::Fixed).unwrap();
        }
        m
    };
    let top = common::grid_node(4, 2, 4);
    let dt = 0.5 * make().stable_time_step().limit;
    let mut runs = vec![];
    for rekick in [false, true] {
        let mut m = make();
        m.set_nodal_force(top, [0.0, 1e6]).unwrap();
        m.step_with(dt).unwrap();
        let x_prev = m.displacement().to_vec();
        m.step_with(dt).unwrap();
        let x_now = m.displacement().to_vec();
        let before = m.external_force().to_vec();
        m.set_nodal_force(top, [0.0, 3e6]).unwrap();
        if rekick {
            m.rekick_load_change(&before, dt).unwrap();
        }
        m.step_with(dt).unwrap();
        let x_next = m.displacement().to_vec();
        let mass = m.mass().to_vec();
        // the second difference minus the internal-force part (F_int at x_now is the same in
        // both runs): Δt² (L_eff − f_int)/m → compare L_eff between the runs
        let i = 2 * top as usize + 1;
        let d2 = x_next[i] - 2.0 * x_now[i] + x_prev[i];
        runs.push((d2 * mass[top as usize] / (dt * dt), m.energies()));
    }
    // the difference of the effective loads is ½(L_new − L_old) = 1e6 N
    let diff = runs[1].0 - runs[0].0;
    assert!((diff - 1e6).abs() < 1e-6 * 1e6, "{diff}");
    // energy: the re-kick's kinetic change is booked as external work. Over three steps with
    // a load jump the explicit balance is only O(Δt) (measured: 1.2 % of the work with the
    // re-kick, 37 % without, where half the new load's kick is missing from the work); 5 %
    // catches a missing or doubled booking (≈ 30 % of the work each)
    let (e0, e1) = (runs[0].1, runs[1].1);
    assert!(e1.residual.abs() < 0.05 * e1.external_work.abs(), "{e1:?}");
    assert!(e1.residual.abs() < e0.residual.abs(), "{e1:?} vs {e0:?}");
    assert!(make().rekick_load_change(&[0.0; 3], dt).is_err());
}

/// `begin_step` then `finish_step` is `step_with` (the same displacements, velocities and
/// energy books at every step) through steps that insert cohesive elements: the insertion
/// check, moved before the bulk forces, reads the displacement only, and `begin_step` says
/// beforehand whether the finish will insert. Between the two the displacement and the clock
/// are the step's end, the velocities its start's; a step begun and not finished refuses
/// another, a finish without a begun step is an error.
#[test]
fn begun_and_finished_steps_equal_whole_steps_through_insertions() {
    let nx = 8;
    let make = || {
        let mesh = grid(1.0, 1.0, nx, nx, 0.1, 1.0, 3);
        let law = BilinearLaw::new(1e6, 1e6, 10.0, 0.01).unwrap();
        let mut m = Model::new(mesh, steel(), law).unwrap();
        for i in 0..=nx {
            let (bottom, top) = (common::grid_node(nx, i, 0), common::grid_node(nx, i, nx));
            m.set_constraint(bottom, Dof::Y, Constraint::Velocity(-1e-3))
                .unwrap();
            m.set_constraint(top, Dof::Y, Constraint::Velocity(1e-3))
                .unwrap();
        }
        m.set_constraint(common::grid_node(nx, 0, 0), Dof::X, Constraint::Fixed)
            .unwrap();
        m.enable_extrinsic(ExtrinsicOptions {
            criterion: InsertionCriterion::Separate,
            check_every: 1,
            strengths: StrengthField::Uniform,
        })
        .unwrap();
        m.set_time_step_check(false);
        m
    };
    let (mut whole, mut split) = (make(), make());
    let dt = 0.5 * whole.stable_time_step().limit;
    assert!(matches!(
        split.finish_step(),
        Err(FemError::NoStepInProgress)
    ));
    let mut inserting_steps = 0;
    for _ in 0..600 {
        whole.step_with(dt).unwrap();
        let before = split.mesh().num_cohesives();
        let v0 = split.velocity().to_vec();
        let inserts = split.begin_step(dt).unwrap();
        assert!(split.step_in_progress());
        // (the whole step may have added nodes: the insertion comes with the finish)
        let n = split.displacement().len();
        assert_eq!(split.displacement(), &whole.displacement()[..n]);
        assert_eq!(split.time(), whole.time());
        assert_eq!(split.velocity(), &v0[..]);
        assert!(matches!(split.step_with(dt), Err(FemError::StepInProgress)));
        assert!(matches!(split.step(), Err(FemError::StepInProgress)));
        split.finish_step().unwrap();
        assert!(!split.step_in_progress());
        assert_eq!(inserts, split.mesh().num_cohesives() > before);
        inserting_steps += usize::from(inserts);
        assert_eq!(split.displacement(), whole.displacement());
        assert_eq!(split.velocity(), whole.velocity());
        assert_eq!(split.energies(), whole.energies());
    }
    assert!(inserting_steps > 0, "the pull inserts cohesive elements");
    assert_eq!(split.mesh().num_cohesives(), whole.mesh().num_cohesives());
}

/// While a begun step awaits its finish, every method that would change loads, conditions,
/// state, topology or masses is refused with `StepInProgress`, and the refusals change
/// nothing: the finished step equals a whole step bit for bit; after the finish they act.
#[test]
fn mutators_during_a_begun_step_are_refused_and_change_nothing() {
    let make = || {
        let mesh = grid(1.0, 1.0, 4, 4, 0.0, 1.0, 1);
        let mut m =
            Model::new(mesh, steel(), BilinearLaw::new(1e6, 1e6, 1.0, 0.1).unwrap()).unwrap();
        m.set_nodal_force(common::grid_node(4, 2, 4), [1e6, 1e6])
            .unwrap();
        m.set_constraint(common::grid_node(4, 0, 0), Dof::Y, Constraint::Fixed)
            .unwrap();
        m
    };
    let (mut whole, mut split) = (make(), make());
    let dt = 0.5 * whole.stable_time_step().limit;
    whole.step_with(dt).unwrap();
    split.begin_step(dt).unwrap();
    let n = 2 * split.num_nodes();
    let node = common::grid_node(4, 1, 1);
    let facet = split.mesh().boundary_facets()[0];
    let refused = |r: Result<(), FemError>| matches!(r, Err(FemError::StepInProgress));
    assert!(refused(split.set_constraint(
        node,
        Dof::X,
        Constraint::Fixed
    )));
    assert!(refused(split.set_velocity_ramp(1.0)));
    assert!(refused(split.set_nodal_force(node, [1.0, 2.0])));
    assert!(refused(split.set_nodal_forces(&[(node, [1.0, 2.0])])));
    assert!(refused(split.set_facet_pressure(facet, 1e5)));
    assert!(refused(split.set_facet_pressures(&[(facet, 1e5)])));
    assert!(refused(split.set_facet_traction(
        facet,
        Side::Minus,
        [1e5, 0.0]
    )));
    assert!(refused(split.set_body_acceleration([0.0, -9.81])));
    assert!(refused(split.set_initial_stress([-1e6, -1e6, 0.0])));
    assert!(refused(split.set_mass_damping(10.0)));
    assert!(refused(split.rekick_load_change(&vec![0.0; n], dt)));
    assert!(refused(split.set_absorbing_boundary(&[facet])));
    assert!(refused(split.set_state(&vec![0.0; n], &vec![0.0; n])));
    assert!(refused(split.set_facets_may_fracture(&[facet], false)));
    assert!(refused(split.cut_facets(&[facet]).map(|_| ())));
    assert!(refused(split.insert_cohesives(&[facet]).map(|_| ())));
    assert!(refused(split.apply_mass_scaling(dt).map(|_| ())));
    split.finish_step().unwrap();
    assert_eq!(split.displacement(), whole.displacement());
    assert_eq!(split.velocity(), whole.velocity());
    assert_eq!(split.energies(), whole.energies());
    // between steps they act again
    split.set_mass_damping(10.0).unwrap();
    split.set_nodal_force(node, [1.0, 2.0]).unwrap();
}

#[test]
fn conditions_set_between_steps_act_from_the_next_step() {
    // A free plate under a nodal load steps three times; then one corner is fixed and another
    // given a prescribed velocity. From the next step on the fixed dofs stand still and the
    // prescribed one moves at its velocity (the step caches the list of constrained dofs: a
    // condition set between steps must reach it), and a prescribed dof released to Free
    // follows its forces again.
    let mesh = grid(1.0, 1.0, 4, 4, 0.0, 1.0, 1);
    let mut m = Model::new(mesh, steel(), BilinearLaw::new(1e6, 1e6, 1.0, 0.1).unwrap()).unwrap();
    let (load, fixed, driven) = (
        common::grid_node(4, 2, 4),
        common::grid_node(4, 0, 0),
        common::grid_node(4, 4, 0),
    );
    m.set_nodal_force(load, [1e6, 1e6]).unwrap();
    let dt = 0.5 * m.stable_time_step().limit;
    for _ in 0..3 {
        m.step_with(dt).unwrap();
    }
    let (f, d) = (fixed as usize, driven as usize);
    m.set_constraint(fixed, Dof::X, Constraint::Fixed).unwrap();
    m.set_constraint(fixed, Dof::Y, Constraint::Fixed).unwrap();
    m.set_constraint(driven, Dof::X, Constraint::Velocity(2.0))
        .unwrap();
    let u0 = m.displacement().to_vec();
    for _ in 0..5 {
        m.step_with(dt).unwrap();
    }
    let u = m.displacement();
    assert_eq!(u[2 * f], u0[2 * f]);
    assert_eq!(u[2 * f + 1], u0[2 * f + 1]);
    assert_eq!(m.velocity()[2 * f], 0.0);
    assert!((u[2 * d] - u0[2 * d] - 5.0 * dt * 2.0).abs() < 1e-12 * dt);
    assert_eq!(m.velocity()[2 * d], 2.0);
    // released: the dof's velocity follows its forces again
    m.set_constraint(driven, Dof::X, Constraint::Free).unwrap();
    for _ in 0..5 {
        m.step_with(dt).unwrap();
    }
    assert_ne!(m.velocity()[2 * d], 2.0);
}
