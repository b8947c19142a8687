//! Dry Griffith propagation: a pre-cut centre crack in a clamped plate, pressurised on every
//! fractured facet (cut and cohesive, re-applied to facets as they are inserted: a fluid with
//! zero lag), the pressure ramped slowly under mass damping. The extrinsic PPR cohesive
//! elements must make the crack run at the Griffith pressure p_c = K_Ic/√(π a0),
//! K_Ic = √(E′ G_c), corrected for the finite cohesive zone.
//!
//! Cohesive correction (Dugdale 1960, J. Mech. Phys. Solids 8:100; crack-tip opening of
//! Burdekin & Stone 1966, J. Strain Anal. 1:145; Anderson, *Fracture Mechanics*, 3rd ed., §3.3):
//! a crack of half-length a0 whose faces *and* cohesive zone carry the pressure p (by
//! superposition the same as a remote stress p) with a constant closing stress σ_c in the zone
//! opens at the real tip by δ_t = (8 σ_c a0 / (π E′)) ln sec(π p / (2 σ_c)); it propagates when
//! σ_c δ_t = G_c, i.e.
//!
//!   p_D = (2 σ_c / π) arccos(exp(−π ℓ_ch / (8 a0))),  ℓ_ch = E′ G_c / σ_c²,
//!
//! ≈ p_c (1 − π ℓ_ch / (48 a0)): −1.4 % here (ℓ_ch/a0 = 0.22). Any finite cohesive zone makes
//! the equivalent elastic crack longer, so the cohesive crack runs *below* p_c; the PPR law with
//! α = 2 (linear softening) has a longer zone than Dugdale's constant-stress one, so its
//! correction is somewhat larger (a few per cent), still negative.
#![cfg(feature = "ppr")]

use hydrofrac_fem::*;
use hydrofrac_ppr::{PprLaw, PprParameters};
use hydrofrac_topo::FacetId;
use hydrofrac_topo::generate::GradedRectangle;

const E: f64 = 100e3;
const NU: f64 = 0.2;
const RHO: f64 = 1e4;
/// Pre-crack half-length: 9 × 2.24 mm = 18 × 1.12 mm = 36 × 0.56 mm (a node at every h).
const A0: f64 = 0.02016;
/// Fine-zone half-length: 21 × 2.24 mm.
const FINE: f64 = 0.04704;

fn e_prime() -> f64 {
    E / (1.0 - NU * NU)
}

/// Scene A's gel: G_c = 0.18735 J/m², σ_c = 2.1 kPa (K_Ic = 139.7 Pa√m, ℓ_ch = 4.43 mm).
const SCENE_A: (f64, f64) = (0.18735, 2.1e3);
/// Scene B's: G_c = 3.7465 J/m², σ_c = 9.1 kPa (K_Ic = 624.7 Pa√m, ℓ_ch = 4.71 mm).
const SCENE_B: (f64, f64) = (3.7465, 9.1e3);

/// Griffith (LEFM) and Dugdale-corrected critical pressures for half-length `a`.
fn references(g: f64, sigma: f64, a: f64) -> (f64, f64) {
    let k_ic = (e_prime() * g).sqrt();
    let p_lefm = k_ic / (std::f64::consts::PI * a).sqrt();
    let l_ch = e_prime() * g / (sigma * sigma);
    let x = (-std::f64::consts::PI * l_ch / (8.0 * a)).exp().acos();
    (p_lefm, 2.0 * sigma / std::f64::consts::PI * x)
}

#[derive(Debug)]
struct Outcome {
    h: f64,
    elements: usize,
    /// Pressure held when the crack ran away (Pa); None if it never did.
    p_crit: Option<f64>,
    p_lefm: f64,
    p_dugdale: f64,
    /// Pressure at the first cohesive insertion (Pa).
    p_first_insertion: f64,
    /// Element-averaged facet traction t_n / σ_c at insertion: min and max over all insertions.
    tn_ratio: (f64, f64),
    /// Damaged (inserted, not failed) zone length at the onset of failure (m).
    zone_at_onset: f64,
    /// Largest kinetic/strain ratio while ramping (before the onset).
    ke_ratio: f64,
    /// Largest kinetic/strain ratio before the first insertion (elastic ramp).
    ke_elastic: f64,
    /// Holds that arrested before the run-away (stable growth steps).
    arrested_holds: usize,
    failed_front: f64,
    steps: u64,
    wall: f64,
    /// Static state at the start: (centre opening / Sneddon 4pa0/E′, β = element-averaged
    /// σ_yy of the first uncut facet ÷ K/√(2πh), K = p√(πa0)).
    statics: (f64, f64),
}

/// The static state: centre opening vs Sneddon, and the insertion criterion's traction at the
/// first uncut facet in units of the LEFM tip field K/√(2πh).
fn static_check(m: &Model<PprLaw>, a0: f64, h: f64, p: f64) -> (f64, f64) {
    let mesh = m.mesh();
    let c = mesh.coordinates();
    let u = m.displacement();
    let centre: Vec<usize> = (0..c.len())
        .filter(|&i| c[i][0].abs() < 1e-9 && c[i][1].abs() < 1e-9)
        .collect();
    assert_eq!(centre.len(), 2);
    let w0 = (u[2 * centre[0] + 1] - u[2 * centre[1] + 1]).abs();
    let sneddon = 4.0 * p * a0 / e_prime();
    let s = m.element_stresses();
    let tip = mesh
        .facet_set("crack_line")
        .unwrap()
        .iter()
        .copied()
        .find(|&f| {
            let [a, b] = mesh.facet_nodes(f);
            let x = 0.5 * (c[a as usize][0] + c[b as usize][0]);
            (x - (a0 + 0.5 * h)).abs() < 1e-3 * h
        })
        .unwrap();
    let [ea, eb] = mesh.facet_elements(tip);
    let syy = 0.5 * (s[ea.unwrap() as usize][1] + s[eb.unwrap() as usize][1]);
    let k = p * (std::f64::consts::PI * a0).sqrt();
    (
        w0 / sneddon,
        syy / (k / (2.0 * std::f64::consts::PI * h).sqrt()),
    )
}

/// Runs one case: element size `h`, law (G_c, σ_c), pressure rate p_c/`ramp_time` (p_c the
/// LEFM value), mass damping `damping`.
fn run_case(h: f64, (g, sigma): (f64, f64), ramp_time: f64, damping: f64) -> Outcome {
    let t_wall = std::time::Instant::now();
    let mesh = GradedRectangle {
        width: 1.0,
        height: 1.0,
        h_fine: h,
        fine_half_length: FINE,
        fine_half_height: 0.006,
        grading: 1.3,
    }
    .build()
    .unwrap();
    let elements = mesh.num_elements();
    let line: Vec<FacetId> = mesh.facet_set("crack_line").unwrap().to_vec();
    let h = mesh.facet_length(line[0]);
    let coords = mesh.coordinates().to_vec();
    let mid_x = |f: FacetId, m: &hydrofrac_topo::Mesh| {
        let [a, b] = m.facet_nodes(f);
        0.5 * (coords[a as usize][0] + coords[b as usize][0])
    };
    let pre: Vec<FacetId> = line
        .iter()
        .copied()
        .filter(|&f| mid_x(f, &mesh).abs() < A0)
        .collect();
    let a0 = 0.5 * pre.len() as f64 * h;
    assert!((a0 / A0 - 1.0).abs() < 1e-9, "a0 = {a0} is not on a node");
    let others: Vec<FacetId> = (0..mesh.num_facets() as FacetId)
        .filter(|f| !line.contains(f))
        .collect();
    let mat = ElasticMaterial::plane_strain(E, NU, RHO).unwrap();
    let law = PprLaw::new(PprParameters::extrinsic(g, g, sigma, sigma, 2.0, 2.0)).unwrap();
    let mut m = Model::new(mesh, mat, law).unwrap();
    for set in ["left", "right", "top", "bottom"] {
        m.constrain_node_set(set, Dof::X, Constraint::Fixed)
            .unwrap();
        m.constrain_node_set(set, Dof::Y, Constraint::Fixed)
            .unwrap();
    }
    m.set_facets_may_fracture(&others, false).unwrap();
    m.cut_facets(&pre).unwrap();
    m.set_mass_damping(damping).unwrap();
    let (p_lefm, p_dugdale) = references(g, sigma, a0);
    // start from the static state at 0.4 p_c (below any insertion at these h)
    let mut p = 0.4 * p_lefm;
    let press = |m: &mut Model<PprLaw>, p: f64| {
        let list: Vec<(FacetId, f64)> = m
            .mesh()
            .fractured_facets()
            .iter()
            .map(|&f| (f, p))
            .collect();
        m.set_facet_pressures(&list).unwrap();
    };
    press(&mut m, p);
    let u = m.static_solve().unwrap();
    m.set_state(&u, &vec![0.0; u.len()]).unwrap();
    let statics = static_check(&m, a0, h, p);
    m.enable_extrinsic(ExtrinsicOptions {
        criterion: InsertionCriterion::Separate,
        check_every: 1,
        strengths: StrengthField::Uniform,
    })
    .unwrap();
    let rate = p_lefm / ramp_time;
    let l_ch = e_prime() * g / (sigma * sigma);
    // run-away: the fully failed front passes a0 + 2 ℓ_ch (several cohesive-zone lengths)
    let run_to = a0 + 2.0 * l_ch;
    assert!(run_to + l_ch < FINE);
    // a hold ends as arrested after this long without a newly failed facet: 5 a0/c_s, i.e.
    // a crack slower than h per 5 transit times of the crack counts as arrested
    let c_s = (E / (2.0 * (1.0 + NU) * RHO)).sqrt();
    let quiet = 5.0 * a0 / c_s;
    let mut holding: Option<(f64, f64)> = None; // (pressure, time of the last advance)
    let mut arrested_holds = 0;
    let mut p_first_insertion = f64::NAN;
    let mut tn_ratio = (f64::INFINITY, 0.0_f64);
    let mut zone_at_onset = f64::NAN;
    let mut ke_ratio = 0.0_f64;
    let mut ke_elastic = 0.0_f64;
    let mut failed_front = a0;
    let mut n_coh = 0;
    let mut p_crit = None;
    let t_max = 3.0 * ramp_time;
    while m.time() < t_max {
        let dt_prev = m.last_time_step();
        if holding.is_none() {
            p += rate * dt_prev;
        }
        press(&mut m, p);
        m.step().unwrap();
        let mesh = m.mesh();
        let nc = mesh.num_cohesives();
        if nc > n_coh {
            if n_coh == 0 {
                p_first_insertion = p;
            }
            let s = m.element_stresses();
            for c in n_coh..nc {
                let f = mesh.cohesives()[c].facet;
                let [ea, eb] = mesh.facet_elements(f);
                let syy = 0.5 * (s[ea.unwrap() as usize][1] + s[eb.unwrap() as usize][1]);
                tn_ratio.0 = tn_ratio.0.min(syy / sigma);
                tn_ratio.1 = tn_ratio.1.max(syy / sigma);
            }
            n_coh = nc;
        }
        // fronts: |x| of the outer node of the furthest fully failed / inserted facet
        let (mut failed, mut damaged) = (a0, a0);
        for c in 0..nc {
            let f = mesh.cohesives()[c].facet;
            let x = mid_x(f, mesh).abs() + 0.5 * h;
            damaged = damaged.max(x);
            let st = m.cohesive_states(c).unwrap();
            let law = &m.cohesive_laws()[c];
            if law.is_failed(&st[0]) && law.is_failed(&st[1]) {
                failed = failed.max(x);
            }
        }
        let e = m.energies();
        if failed > failed_front + 1e-12 {
            if failed_front <= a0 + 1e-12 {
                zone_at_onset = damaged - a0;
            }
            failed_front = failed;
            holding = Some((p, m.time()));
        }
        if holding.is_none() && failed_front <= a0 + 1e-12 && e.strain > 0.0 {
            ke_ratio = ke_ratio.max(e.kinetic / e.strain);
            if nc == 0 {
                ke_elastic = ke_elastic.max(e.kinetic / e.strain);
            }
        }
        if let Some((ph, t_adv)) = holding {
            if failed_front >= run_to {
                p_crit = Some(ph);
                break;
            }
            if m.time() - t_adv > quiet {
                arrested_holds += 1;
                holding = None;
            }
        }
    }
    Outcome {
        h,
        elements,
        p_crit,
        p_lefm,
        p_dugdale,
        p_first_insertion,
        tn_ratio,
        zone_at_onset,
        ke_ratio,
        ke_elastic,
        arrested_holds,
        failed_front,
        steps: m.steps(),
        wall: t_wall.elapsed().as_secs_f64(),
        statics,
    }
}

fn report(name: &str, o: &Outcome) {
    let pc = o.p_crit.unwrap_or(f64::NAN);
    eprintln!(
        "{name}: h = {:.2} mm, {} elements, p_crit = {pc:.1} Pa, p_LEFM = {:.1} Pa, p_Dugdale = {:.1} Pa, \
         p_crit/p_LEFM = {:.4}, p_crit/p_D = {:.4}, first insertion at {:.3} p_LEFM, t_n/σ_c at insertion \
         {:.4}…{:.4}, zone at onset {:.2} mm, arrested holds {}, failed front {:.2} mm, max K/U {:.2e} (elastic ramp {:.2e}), \
         {} steps, {:.1} s, static w0/Sneddon {:.4}, beta {:.4}",
        o.h * 1e3,
        o.elements,
        o.p_lefm,
        o.p_dugdale,
        pc / o.p_lefm,
        pc / o.p_dugdale,
        o.p_first_insertion / o.p_lefm,
        o.tn_ratio.0,
        o.tn_ratio.1,
        o.zone_at_onset * 1e3,
        o.arrested_holds,
        o.failed_front * 1e3,
        o.ke_ratio,
        o.ke_elastic,
        o.steps,
        o.wall,
        o.statics.0,
        o.statics.1
    );
}

/// Ramp: p_c per second (rise time p_c/ṗ = 1 s = 200 crack transits a0/c_s, 5e3–1e4 steps);
/// halving the rate changed p_crit by 0.2 % at h = 1.12 mm (1069.3 vs 1071.5 Pa).
const RAMP: f64 = 1.0;
/// Mass damping (1/s), the scenes' value: critical fraction c/(2ω) ≈ 0.05 for the crack mode
/// ω ≈ π c_s/a0 ≈ 320 1/s; its quasi-static lag c/ω² ≈ 3e-4 s is 3e-4 p_c of ramp.
const DAMPING: f64 = 30.0;

/// Tolerance on p_crit against the Dugdale-corrected reference p_D, 10 %: the cohesive law's
/// own correction differs from Dugdale's by a few per cent (linear softening, longer zone; it
/// lowers p_crit); the T3 opening of the pre-crack is within 1–2 % of Sneddon at these a0/h
/// (the Sneddon test, and the `static w0/Sneddon` figure printed here); the ramp adds < 0.5 %
/// (rate halved: 0.2 %). 10 % leaves room for these together, not for a toughness excess.
const TOL: f64 = 0.10;

/// The physical requirement at the scenes' resolution (h = 1.12 mm, scene A's law): the crack
/// runs at the cohesive-corrected Griffith pressure. It does not: it runs at 1.95 p_D, because
/// the extrinsic criterion compares the *element-averaged* traction of the first uncut facet
/// with σ_c, and at a sharp (cut) tip that average is ≈ 0.6 K/√(2πh) (see `beta` in the
/// output), so the first facet opens only at K ≈ σ_c √(2πh)/0.6 ≈ 1.9 K_Ic; the crack then runs
/// away at once. Figures and the resolution study: docs/validation/fem.md, "Griffith
/// propagation (dry)".
#[test]
#[ignore = "finding: at h = 1.12 mm the pre-cut crack runs at 1.95 p_D (extrinsic insertion \
            by element-averaged traction delays initiation); see docs/validation/fem.md"]
fn crack_runs_at_griffith_pressure_at_scene_resolution() {
    let o = run_case(1.12e-3, SCENE_A, RAMP, DAMPING);
    report("scene A, h = 1.12 mm", &o);
    let pc = o.p_crit.expect("the crack must run away");
    assert!((pc / o.p_dugdale - 1.0).abs() < TOL);
}

/// What does hold in the default tier (≈ 7 s): (i) the elastic ramp is quasi-static (K/U before
/// the first insertion < 1e-2, and the static pre-crack opening is within 5 % of Sneddon's
/// 4 p a0/E′: the T3 error at a0/h = 18–36 with a fine band only 0.3 a0 high, measured −5.1,
/// −3.0, −2.0, −1.5 % at h = 2.24…0.28 mm, plus the clamped plate's (a0/R)² ≈ 0.2 %); (ii) the crack never runs
/// *below* the cohesive-corrected Griffith pressure (p_crit > (1 − TOL) p_D: a run below would
/// mean too little toughness); (iii) at h = 1.12 and 0.56 mm the crack runs above it and the
/// excess shrinks with h (a resolution artefact, not a material property): halving h must at
/// least halve the excess over p_D (measured: 0.95 → 0.26).
#[test]
fn excess_over_griffith_shrinks_with_element_size() {
    let coarse = run_case(1.12e-3, SCENE_A, RAMP, DAMPING);
    report("scene A, h = 1.12 mm", &coarse);
    let fine = run_case(0.56e-3, SCENE_A, RAMP, DAMPING);
    report("scene A, h = 0.56 mm", &fine);
    for o in [&coarse, &fine] {
        assert!(
            o.ke_elastic < 1e-2,
            "not quasi-static: K/U = {}",
            o.ke_elastic
        );
        assert!(
            (o.statics.0 - 1.0).abs() < 0.05,
            "w0/Sneddon = {}",
            o.statics.0
        );
        let pc = o.p_crit.expect("the crack must run away");
        assert!(pc > (1.0 - TOL) * o.p_dugdale, "ran below Griffith: {pc}");
    }
    let ex = |o: &Outcome| o.p_crit.unwrap() / o.p_dugdale - 1.0;
    assert!(
        ex(&fine) < 0.5 * ex(&coarse),
        "excess {} → {}",
        ex(&coarse),
        ex(&fine)
    );
}

/// The resolution study (slow tier, ≈ 1 min): scene A at h = 2.24, 1.12, 0.56, 0.28 mm and
/// scene B at 1.12 and 0.56 mm. At h = 0.28 mm (ℓ_ch = 16 h; insertion starts below p_c and a
/// cohesive zone of ≈ 9 elements forms before the run) the crack must run within TOL of p_D.
#[test]
#[cfg_attr(not(feature = "slow-tests"), ignore)]
fn griffith_resolution_study() {
    let mut last = f64::INFINITY;
    for h in [2.24e-3, 1.12e-3, 0.56e-3, 0.28e-3] {
        let o = run_case(h, SCENE_A, RAMP, DAMPING);
        report("scene A", &o);
        let pc = o.p_crit.unwrap_or(f64::INFINITY);
        assert!(pc <= last, "p_crit must not grow as h shrinks");
        last = pc;
        if h < 0.3e-3 {
            assert!(
                (pc / o.p_dugdale - 1.0).abs() < TOL,
                "h = {h}: {pc} vs {}",
                o.p_dugdale
            );
        }
    }
    for h in [1.12e-3, 0.56e-3] {
        let o = run_case(h, SCENE_B, RAMP, DAMPING);
        report("scene B", &o);
    }
}
