//! Partially saturated cells: sub-cell wall positions (hydraulic aperture), the weighting
//! B = ε counter-check, Couette with a moving PSM wall (direction of Ω^s), and the exact
//! momentum balance of the momentum-exchange forces.
mod common;
use common::{rel_l2, run_to_steady, slot_walls};
use hydrofrac_lbm::*;

/// x-invariant slot between two PSM walls at y = a and y = a + h in a 1-column periodic
/// grid driven by a pressure drop `dp` over the column (gradient dp / 1).
fn slot(tau: f64, a: f64, h: f64, dp: f64, weighting: Weighting) -> Lattice {
    let ny = (a + h).ceil() as usize + 4;
    let mut cfg = Config::new(1, ny, tau);
    cfg.pressure_drop_x = dp;
    cfg.weighting = weighting;
    let mut lat: Lattice = Lattice::new(cfg).unwrap();
    lat.set_objects(slot_walls(a, a + h, ny, [0.0; 2], [0.0; 2]).into())
        .unwrap();
    lat
}

/// Hydraulic aperture (12 ν Q / G)^{1/3} of a steady slot.
fn hydraulic_aperture(tau: f64, d: f64, weighting: Weighting) -> f64 {
    let h = 16.0;
    let nu = (tau - 0.5) / 3.0;
    let g = 8.0 * nu * 0.01 / (h * h); // centre-line speed 0.01
    let mut lat = slot(tau, 3.0 + d, h, g, weighting);
    run_to_steady(&mut lat, 200, 1e-10, 400_000).unwrap();
    let q = lat.flux_through_column_face(0);
    (12.0 * nu * q / g).cbrt()
}

#[test]
fn psm_subcell_walls_hydraulic_aperture_within_a_tenth_of_a_cell() {
    // Issue: |w_h − w| ≤ 0.1 cell for d ∈ {0, ¼, ½, ¾}, τ ∈ [0.6, 1] with NT weighting
    // (reference notes §2.6: ΔH = −0.08 … +0.05 at H = 16).
    for tau in [0.6, 0.8, 1.0] {
        for d in [0.0, 0.25, 0.5, 0.75] {
            let w = hydraulic_aperture(tau, d, Weighting::NobleTorczynski);
            println!("NT  tau={tau} d={d}: w_h - w = {:+.4}", w - 16.0);
            assert!((w - 16.0).abs() <= 0.1, "tau {tau} d {d}: w_h = {w}");
        }
    }
}

#[test]
fn solid_fraction_weighting_misplaces_partial_walls() {
    // The simpler B = ε narrows the aperture by 0.4–0.8 cell at d = ½ (reference notes §2.6);
    // this is what the 0.1-cell test above catches.
    for tau in [0.6, 1.0] {
        let w = hydraulic_aperture(tau, 0.5, Weighting::SolidFraction);
        println!("B=eps tau={tau} d=0.5: w_h - w = {:+.4}", w - 16.0);
        assert!(w - 16.0 < -0.3, "tau {tau}: w_h = {w}");
    }
}

/// Couette: resting PSM wall at y = a, PSM wall at y = a + h moving at U in x.
fn couette(op: SolidOperator, tau: f64, d: f64) -> (f64, f64, f64) {
    let (h, u) = (16.0, 0.01);
    let a = 3.0 + d;
    let ny = (a + h).ceil() as usize + 4;
    let mut cfg = Config::new(1, ny, tau);
    cfg.operator = op;
    let mut lat: Lattice = Lattice::new(cfg).unwrap();
    lat.set_objects(slot_walls(a, a + h, ny, [0.0; 2], [u, 0.0]).into())
        .unwrap();
    run_to_steady(&mut lat, 200, 1e-10, 400_000).unwrap();
    let f = lat.fields();
    let (mut num, mut ana) = (Vec::new(), Vec::new());
    for y in 0..ny {
        if f.kind[y] == kind::FLUID {
            num.push(f.ux[y]);
            ana.push(u * (y as f64 + 0.5 - a) / h);
        }
    }
    let mean = num.iter().sum::<f64>() / num.len() as f64;
    let nu = (tau - 0.5) / 3.0;
    let fx = lat.object_forces()[1].total()[0];
    (rel_l2(&num, &ana), mean / (0.5 * u), fx / (-nu * u / h))
}

#[test]
fn couette_moving_psm_wall_profile_within_one_percent() {
    // Issue: profile within 1 % (L2 over the pure-fluid cells); wall shear within 1 % of
    // μU/H (reference notes §2.6: B2+SC1 within 1.2 % at H = 8, half that at H = 16).
    for tau in [0.6, 0.8, 1.0] {
        for d in [0.0, 0.25, 0.5] {
            let (e, mean, force) = couette(SolidOperator::NobleTorczynski, tau, d);
            println!(
                "Couette NT tau={tau} d={d}: L2 {e:.2e}, mean/(U/2) {mean:.4}, F/(muU/H) {force:.4}"
            );
            assert!(e <= 0.01, "tau {tau} d {d}: L2 {e}");
            assert!(
                (force - 1.0).abs() <= 0.01,
                "tau {tau} d {d}: force ratio {force}"
            );
        }
    }
}

#[test]
fn fluid_moves_with_the_wall_and_seed_printed_eq8_drags_it_backwards() {
    // The NT operator uses p^eq_α(p, v_s): the fluid follows the wall (mean speed U/2).
    let (_, mean, force) = couette(SolidOperator::NobleTorczynski, 0.8, 0.5);
    assert!(mean > 0.98, "NT: mean/(U/2) = {mean}");
    assert!(force > 0.0);
    // The seed's printed Eq. (8) (p^eq_{−α}(p, v_s)) pushes the partial cells' fluid towards
    // −v_s. Here the fully solid cells behind the wall still bounce back with +v_s, so the net
    // effect is a brake: the fluid lags far behind the wall (measured mean 0.09 U/2), and
    // the profile misses the 1 % criterion by two orders of magnitude.
    let (e_s, mean_s, force_s) = couette(SolidOperator::SeedPrinted, 0.8, 0.5);
    println!("seed-printed: L2 {e_s:.3}, mean/(U/2) {mean_s:.3}, F ratio {force_s:.3}");
    assert!(mean_s < 0.5, "seed-printed: mean/(U/2) = {mean_s}");
    assert!(e_s > 0.5, "seed-printed: L2 = {e_s}");
}

#[test]
fn momentum_exchange_balances_pressure_drop_to_round_off() {
    // Steady periodic slot driven by a pressure jump Δp at the periodic seam. Per step the
    // jump injects Δp·(N − 1/3) of x-momentum (N active rows; the two diagonal links next
    // to the fully solid rows do not cross the seam: 3·Δp·2·(N/9 + 2(N−1)/36)). In steady
    // state the walls' momentum exchange (Ω^s + links) must take exactly that: relative
    // error limited by round-off and the 1e-13 steady-state residual → 1e-8.
    for (tau, d) in [(0.8, 0.3), (0.6, 0.0), (1.0, 0.75)] {
        let dp = 1e-5;
        let mut lat = slot(tau, 3.0 + d, 15.6, dp, Weighting::NobleTorczynski);
        run_to_steady(&mut lat, 500, 1e-13, 2_000_000).unwrap();
        let n = (0..lat.ny())
            .filter(|&y| lat.cell_kind(0, y) != kind::SOLID)
            .count() as f64;
        let fx: f64 = lat.object_forces().iter().map(|f| f.total()[0]).sum();
        let fy: f64 = lat.object_forces().iter().map(|f| f.total()[1]).sum();
        let expect = dp * (n - 1.0 / 3.0);
        let rel = (fx - expect).abs() / expect;
        println!("momentum balance tau={tau} d={d}: rel err {rel:.2e}, fy {fy:.1e}");
        assert!(rel < 1e-8, "tau {tau} d {d}: {fx} vs {expect}");
        assert!(fy.abs() < 1e-8 * expect);
    }
}
