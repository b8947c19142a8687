//! Writes traction–separation plots of the PPR law into `docs/img/ppr-*.svg`:
//! the seed's Table 1 parameters (σ = τ = 1 MPa, α = β = 2, φ = 1 and 20 N/m, extrinsic),
//! normal curves at several fixed Δt (mixed mode), a load–unload–reload cycle, and one
//! intrinsic set (Park–Paulino GUI set (b)).
//!
//! Run from the workspace root: `cargo run -p hydrofrac-ppr --release --example traction_separation`.
use hydrofrac_ppr::{PprLaw, PprParameters};
use plotters::prelude::*;
use std::error::Error;

type Curve = (String, Vec<(f64, f64)>);

fn plot(
    path: &str,
    title: &str,
    xlabel: &str,
    ylabel: &str,
    curves: &[Curve],
) -> Result<(), Box<dyn Error>> {
    let (mut xmin, mut xmax, mut ymin, mut ymax) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (_, c) in curves {
        for &(x, y) in c {
            xmin = xmin.min(x);
            xmax = xmax.max(x);
            ymin = ymin.min(y);
            ymax = ymax.max(y);
        }
    }
    let pad = 0.05 * (ymax - ymin).max(1e-30);
    let root = SVGBackend::new(path, (720, 480)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(xmin..xmax, (ymin - pad)..(ymax + pad))?;
    chart
        .configure_mesh()
        .x_desc(xlabel)
        .y_desc(ylabel)
        .draw()?;
    for (i, (name, c)) in curves.iter().enumerate() {
        let color = Palette99::pick(i).to_rgba();
        chart
            .draw_series(LineSeries::new(c.iter().copied(), color.stroke_width(2)))?
            .label(name.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

/// Tn(Δn, Δt fixed) along the envelope in µm / MPa.
fn normal_curve(law: &PprLaw, dt: f64, n: usize, upto: f64) -> Vec<(f64, f64)> {
    (0..=n)
        .map(|k| {
            let dn = upto * law.delta_n() * k as f64 / n as f64;
            (
                dn * 1e6,
                law.evaluate(&law.initial_state(), dn, dt).traction_n / 1e6,
            )
        })
        .collect()
}

/// Tt(Δn fixed, Δt) along the envelope at the given Δt, in µm / MPa.
fn tangential_curve(law: &PprLaw, dn: f64, dts: impl Iterator<Item = f64>) -> Vec<(f64, f64)> {
    dts.map(|dt| {
        (
            dt * 1e6,
            law.evaluate(&law.initial_state(), dn, dt).traction_t / 1e6,
        )
    })
    .collect()
}

fn main() -> Result<(), Box<dyn Error>> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/img");
    std::fs::create_dir_all(dir)?;
    // 1. Seed Table 1, normal mode, φ = 1 and 20 N/m.
    let mut curves = vec![];
    for phi in [1.0, 20.0] {
        let law = PprLaw::new(PprParameters::extrinsic(phi, phi, 1e6, 1e6, 2.0, 2.0))?;
        curves.push((
            format!("φ = {phi} N/m (δn = {:.0} µm)", law.delta_n() * 1e6),
            normal_curve(&law, 0.0, 400, 1.1),
        ));
    }
    plot(
        &format!("{dir}/ppr-seed-normal.svg"),
        "Extrinsic PPR, seed Table 1 (σ = 1 MPa, α = 2): Tn(Δn, 0)",
        "Δn (µm)",
        "Tn (MPa)",
        &curves,
    )?;
    // 2. Mixed mode: Tn(Δn) at fixed Δt/δt, and Tt(Δt) at fixed Δn/δn (φ = 20 N/m).
    let law = PprLaw::new(PprParameters::extrinsic(20.0, 20.0, 1e6, 1e6, 2.0, 2.0))?;
    let mut curves = vec![];
    for f in [0.0, 0.25, 0.5, 0.75] {
        curves.push((
            format!("Tn at Δt = {f} δt"),
            normal_curve(&law, f * law.delta_t(), 400, 1.1),
        ));
    }
    for f in [0.0, 0.5] {
        let dts = (0..=400).map(|k| 1.1 * law.delta_t() * (k as f64 / 200.0 - 1.0));
        curves.push((
            format!("Tt at Δn = {f} δn"),
            tangential_curve(&law, f * law.delta_n(), dts),
        ));
    }
    plot(
        &format!("{dir}/ppr-seed-mixed.svg"),
        "Extrinsic PPR, φ = 20 N/m: mixed-mode coupling",
        "Δn or Δt (µm)",
        "T (MPa)",
        &curves,
    )?;
    // 3. Load–unload–reload path with contact (φ = 20 N/m).
    let path: Vec<f64> = [0.0, 0.3, 0.1, -0.02, 0.6, 0.2, 1.05]
        .windows(2)
        .flat_map(|w| (0..200).map(move |k| w[0] + (w[1] - w[0]) * k as f64 / 200.0))
        .collect();
    let mut st = law.initial_state();
    let mut c = vec![];
    for a in path {
        let r = law.evaluate(&st, a * law.delta_n(), 0.0);
        c.push((a * law.delta_n() * 1e6, r.traction_n / 1e6));
        st = r.state;
    }
    plot(
        &format!("{dir}/ppr-seed-cycle.svg"),
        "Extrinsic PPR, φ = 20 N/m: unloading/reloading (Park & Paulino 2012) and contact",
        "Δn (µm)",
        "Tn (MPa)",
        &[("path 0 → 0.3 → 0.1 → −0.02 → 0.6 → 0.2 → 1.05 δn".into(), c)],
    )?;
    // 4. Intrinsic set (b): σ = 40, τ = 30 MPa, φn = 100, φt = 200 N/m, α = 3, β = 1.3, λ = 0.1/0.2.
    let law = PprLaw::new(PprParameters::intrinsic(
        100.0, 200.0, 40e6, 30e6, 3.0, 1.3, 0.1, 0.2,
    ))?;
    let mut curves = vec![];
    for f in [0.0, 0.2, 0.4] {
        curves.push((
            format!("Tn at Δt = {f} δt"),
            normal_curve(&law, f * law.delta_t(), 400, 1.05),
        ));
    }
    for f in [0.0, 0.3] {
        let dts = (0..=400).map(|k| 1.05 * law.delta_t() * k as f64 / 400.0);
        curves.push((
            format!("Tt at Δn = {f} δn"),
            tangential_curve(&law, f * law.delta_n(), dts),
        ));
    }
    plot(
        &format!("{dir}/ppr-intrinsic.svg"),
        "Intrinsic PPR (σ = 40, τ = 30 MPa, φn = 100, φt = 200 N/m, α = 3, β = 1.3, λ = 0.1, 0.2)",
        "Δn or Δt (µm)",
        "T (MPa)",
        &curves,
    )?;
    println!(
        "wrote {dir}/ppr-seed-normal.svg, ppr-seed-mixed.svg, ppr-seed-cycle.svg, ppr-intrinsic.svg"
    );
    Ok(())
}
