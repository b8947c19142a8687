//! Plots Ω_m(ξ) and Π_m(ξ) of the universal KGD solution for several K to
//! docs/img/analytic-profiles.svg, and prints the table of γ, Ω(0), Π(0) against K with the
//! solve and evaluation times (docs/validation/analytic.md).
//!
//! Run: `cargo run -p hydrofrac-analytic --release --example analytic_profiles`
use hydrofrac_analytic::{UniversalKgd, dontsov};
use plotters::prelude::*;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let ks = [
        0.0, 0.25, 0.3474, 0.5, 0.7, 1.0, 1.25, 1.5535, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0,
    ];
    println!(
        "| K | γ_m | Ω_m(0) | Π_m(0) | Dontsov ℓ (%) | Dontsov w(0) (%) | energy imbalance | solve (s) |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let mut sols = Vec::new();
    for &k in &ks {
        let t0 = Instant::now();
        let s = UniversalKgd::solve(k)?;
        let dt = t0.elapsed().as_secs_f64();
        let d = dontsov(k)?;
        println!(
            "| {k} | {:.5} | {:.5} | {:.5} | {:+.2} | {:+.2} | {:+.1e} | {dt:.2} |",
            s.gamma(),
            s.omega0(),
            s.pi0(),
            100.0 * (d.gamma / s.gamma() - 1.0),
            100.0 * (d.omega0 / s.omega0() - 1.0),
            s.energy_balance().relative_imbalance()
        );
        sols.push(s);
    }
    std::fs::create_dir_all("docs/img")?;
    let root = SVGBackend::new("docs/img/analytic-profiles.svg", (1000, 450)).into_drawing_area();
    root.fill(&WHITE)?;
    let (left, right) = root.split_horizontally(500);
    let plotted = [0.0, 0.5, 1.0, 1.5535, 2.5, 4.0];
    let colours = [BLACK, BLUE, GREEN, RED, MAGENTA, CYAN];
    let mut c1 = ChartBuilder::on(&left)
        .caption("opening Ω/Ω(0) (viscosity scaling)", ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(45)
        .build_cartesian_2d(0.0..1.0, 0.0..1.05)?;
    c1.configure_mesh()
        .x_desc("ξ = x/ℓ")
        .y_desc("Ω/Ω(0)")
        .draw()?;
    let mut c2 = ChartBuilder::on(&right)
        .caption("net pressure Π/Π(0)", ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(45)
        .build_cartesian_2d(0.0..1.0, -0.6..1.1)?;
    c2.configure_mesh()
        .x_desc("ξ = x/ℓ")
        .y_desc("Π/Π(0)")
        .draw()?;
    for (k, col) in plotted.iter().zip(colours) {
        let s = sols.iter().find(|s| s.k() == *k).unwrap();
        let xs: Vec<f64> = (0..400)
            .map(|i| 1.0 - (1.0 - i as f64 / 400.0).powi(2))
            .collect();
        c1.draw_series(LineSeries::new(
            xs.iter().map(|&x| (x, s.omega(x).unwrap() / s.omega0())),
            &col,
        ))?
        .label(format!("K = {k}"))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], col));
        c2.draw_series(LineSeries::new(
            xs.iter()
                .filter(|&&x| x < 0.999)
                .map(|&x| (x, s.pi(x).unwrap() / s.pi0()))
                .filter(|p| p.1 > -0.6),
            &col,
        ))?;
    }
    c1.configure_series_labels()
        .border_style(BLACK)
        .background_style(WHITE)
        .draw()?;
    root.present()?;
    // Evaluation cost per call for scenes (ℓ, w(0), p(0) are stored constants; profiles sum
    // the series).
    let s = &sols[7];
    let n = 200_000;
    let t0 = Instant::now();
    let mut acc = 0.0;
    for i in 0..n {
        acc += s.omega(i as f64 / n as f64 * 0.999)?;
    }
    println!(
        "profile evaluation Ω(ξ): {:.2} µs/point (checksum {acc:.3})",
        t0.elapsed().as_secs_f64() / n as f64 * 1e6
    );
    Ok(())
}
