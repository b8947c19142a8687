//! Comparison of simulated histories with reference solutions.

/// Relative error (sim − reference)/|reference|; `NaN` if the reference is zero.
pub fn relative_error(sim: f64, reference: f64) -> f64 {
    (sim - reference) / reference.abs()
}

/// Component-wise [`relative_error`] of (ℓ, w(0), p(0))-like triples.
pub fn relative_errors(sim: &[f64; 3], reference: &[f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| relative_error(sim[i], reference[i]))
}

/// Least-squares slope of log(y) against log(x) over the pairs with x, y > 0, or `None`
/// if fewer than two such pairs (or all x equal).
///
/// ```
/// let t = [1.0, 2.0, 4.0, 8.0];
/// let l: Vec<f64> = t.iter().map(|t: &f64| 3.0 * t.powf(2.0 / 3.0)).collect();
/// let s = hydrofrac::compare::log_log_slope(&t, &l).unwrap();
/// assert!((s - 2.0 / 3.0).abs() < 1e-12);
/// ```
pub fn log_log_slope(x: &[f64], y: &[f64]) -> Option<f64> {
    let pts: Vec<(f64, f64)> = x
        .iter()
        .zip(y)
        .filter(|(a, b)| **a > 0.0 && **b > 0.0 && a.is_finite() && b.is_finite())
        .map(|(a, b)| (a.ln(), b.ln()))
        .collect();
    if pts.len() < 2 {
        return None;
    }
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// The largest |relative error| of `sim` against `reference` over paired samples.
pub fn max_abs_relative_error(sim: &[f64], reference: &[f64]) -> f64 {
    sim.iter()
        .zip(reference)
        .map(|(s, r)| relative_error(*s, *r).abs())
        .fold(0.0, f64::max)
}

/// Linear interpolation of the samples (t, y) at time `at`; the times must be ascending.
/// `None` outside [t₀, t_last] or without samples. Used to compare two runs of one
/// scene whose output times differ (the lattice and the lubrication fluid take different steps).
///
/// ```
/// let t = [0.0, 1.0, 3.0];
/// let y = [0.0, 2.0, 6.0];
/// assert_eq!(hydrofrac::compare::interpolate_at(&t, &y, 2.0), Some(4.0));
/// assert_eq!(hydrofrac::compare::interpolate_at(&t, &y, 3.5), None);
/// ```
pub fn interpolate_at(t: &[f64], y: &[f64], at: f64) -> Option<f64> {
    let n = t.len().min(y.len());
    if n == 0 || !(at >= t[0] && at <= t[n - 1]) {
        return None;
    }
    // first sample at or after `at`
    let j = t[..n].partition_point(|&s| s < at);
    if t[j] == at || j == 0 {
        return Some(y[j]);
    }
    let (t0, t1) = (t[j - 1], t[j]);
    let s = (at - t0) / (t1 - t0);
    Some(y[j - 1] + s * (y[j] - y[j - 1]))
}
