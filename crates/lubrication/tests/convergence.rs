//! Convergence orders of hydrofrac-lubrication against closed forms.
mod common;

#[test]
fn rigid_slot_error_falls_at_second_order_in_h_with_dt_refined_as_h_squared() {
    // Backward Euler O(Δt) + centred FV O(h²): refining h by 2 and Δt by 4 should divide the
    // error by ≈ 4 (accept 3–5: the series reference is exact to 1e-12 at 200 terms).
    let mut prev = None;
    for (n, steps) in [(25, 100), (50, 400), (100, 1600)] {
        let t0 = std::time::Instant::now();
        let e = common::rigid_slot_error(n, steps);
        println!(
            "rigid slot: {n} cells, {steps} steps: max error {e:.3e} ({:?})",
            t0.elapsed()
        );
        if let Some(p) = prev {
            let r: f64 = p / e;
            assert!((3.0..5.0).contains(&r), "ratio {r}");
        }
        prev = Some(e);
    }
}
