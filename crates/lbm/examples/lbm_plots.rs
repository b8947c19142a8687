//! Plots the channel validations of hydrofrac-lbm against their analytic references into
//! `docs/img/lbm-*.svg`:
//! * `lbm-poiseuille.svg`: body-force Poiseuille between half-way bounce-back walls, H = 16,
//!   τ = 0.6 / 0.8 / 1.0, against u(y) = G/(2ν)·y(H − y);
//! * `lbm-couette.svg`: Couette with a moving PSM wall at sub-cell offsets d = 0, ¼, ½,
//!   against the linear profile;
//! * `lbm-psm-aperture.svg`: hydraulic aperture (12νQ/G)^{1/3} − w of a PSM slot vs the
//!   sub-cell wall position d, for τ = 0.6 / 0.8 / 1.0 (issue bound ±0.1 cell).
//!
//! Run from the workspace root: `cargo run -p hydrofrac-lbm --release --example lbm_plots`
use hydrofrac_lbm::*;
use plotters::prelude::*;

/// Runs until the x-velocity changes by less than `tol` (relative) over 200 steps.
fn steady(lat: &mut Lattice) -> Result<(), LbmError> {
    let mut prev = lat.fields().ux;
    for _ in 0..2000 {
        lat.run(200)?;
        let u = lat.fields().ux;
        let m = u.iter().fold(1e-300f64, |m, v| m.max(v.abs()));
        let r = u
            .iter()
            .zip(&prev)
            .fold(0.0f64, |r, (a, b)| r.max((a - b).abs() / m));
        prev = u;
        if r < 1e-10 {
            break;
        }
    }
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all("docs/img")?;
    let taus = [0.6, 0.8, 1.0];
    let cols = [BLUE, GREEN, RED];

    // ---- Poiseuille
    let h = 16usize;
    let root = SVGBackend::new("docs/img/lbm-poiseuille.svg", (640, 420)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut ch = ChartBuilder::on(&root)
        .caption(
            "Poiseuille, bounce-back walls, H = 16 (BGK)",
            ("sans-serif", 18),
        )
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..h as f64, 0.0..1.1)?;
    ch.configure_mesh()
        .x_desc("y [cells]")
        .y_desc("u / u_max")
        .draw()?;
    let umax = 0.02;
    ch.draw_series(LineSeries::new(
        (0..=200).map(|i| {
            let y = i as f64 * h as f64 / 200.0;
            (y, 4.0 * y * (h as f64 - y) / (h * h) as f64)
        }),
        &BLACK,
    ))?
    .label("analytic")
    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
    for (&tau, col) in taus.iter().zip(cols) {
        let nu = lattice_viscosity(tau)?;
        let g = 8.0 * nu * umax / (h * h) as f64;
        let mut cfg = Config::new(4, h, tau)
            .with_side(Side::South, Bc::Wall { velocity: [0.0; 2] })
            .with_side(Side::North, Bc::Wall { velocity: [0.0; 2] });
        cfg.body_force = [g, 0.0];
        let mut lat: Lattice = Lattice::new(cfg)?;
        steady(&mut lat)?;
        let f = lat.fields();
        ch.draw_series(
            (0..h).map(|y| Circle::new((y as f64 + 0.5, f.ux[y * 4 + 1] / umax), 3, col.filled())),
        )?
        .label(format!("LBM τ = {tau}"))
        .legend(move |(x, y)| Circle::new((x + 10, y), 3, col.filled()));
    }
    ch.configure_series_labels()
        .border_style(BLACK)
        .background_style(WHITE)
        .position(SeriesLabelPosition::LowerMiddle)
        .draw()?;
    root.present()?;

    // ---- Couette with a moving PSM wall
    let (hc, u): (f64, f64) = (16.0, 0.01);
    let tau = 0.8;
    let root = SVGBackend::new("docs/img/lbm-couette.svg", (640, 420)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut ch = ChartBuilder::on(&root)
        .caption(
            "Couette, moving PSM wall, H = 16, τ = 0.8",
            ("sans-serif", 18),
        )
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(50)
        .build_cartesian_2d(-0.5..1.05, -0.05..1.05)?;
    ch.configure_mesh()
        .x_desc("(y − y_wall) / H")
        .y_desc("u / U")
        .draw()?;
    ch.draw_series(LineSeries::new(vec![(0.0, 0.0), (1.0, 1.0)], &BLACK))?
        .label("analytic (wall moves at +U)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
    for (&d, col) in [0.0f64, 0.25, 0.5].iter().zip(cols) {
        let a = 3.0 + d;
        let ny = (a + hc).ceil() as usize + 4;
        let mut lat: Lattice = Lattice::new(Config::new(1, ny, tau))?;
        lat.set_objects(vec![
            SolidObject::rectangle(-1.0, -1.0, 2.0, a, [0.0; 2])?,
            SolidObject::rectangle(-1.0, a + hc, 2.0, ny as f64 + 1.0, [u, 0.0])?,
        ])?;
        steady(&mut lat)?;
        let f = lat.fields();
        ch.draw_series(
            (0..ny)
                .filter(|&y| f.kind[y] == kind::FLUID)
                .map(|y| Circle::new(((y as f64 + 0.5 - a) / hc, f.ux[y] / u), 3, col.filled())),
        )?
        .label(format!("LBM d = {d}"))
        .legend(move |(x, y)| Circle::new((x + 10, y), 3, col.filled()));
    }
    ch.configure_series_labels()
        .border_style(BLACK)
        .background_style(WHITE)
        .position(SeriesLabelPosition::UpperLeft)
        .draw()?;
    root.present()?;

    // ---- hydraulic aperture vs sub-cell wall position
    let hs: f64 = 16.0;
    let ds: Vec<f64> = (0..=8).map(|i| i as f64 / 8.0).collect();
    let root = SVGBackend::new("docs/img/lbm-psm-aperture.svg", (640, 420)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut ch = ChartBuilder::on(&root)
        .caption(
            "PSM slot, w = 16: hydraulic − geometric aperture",
            ("sans-serif", 18),
        )
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(55)
        .build_cartesian_2d(0.0..1.0, -0.15..0.15)?;
    ch.configure_mesh()
        .x_desc("wall offset d within its cell")
        .y_desc("w_h − w [cells]")
        .draw()?;
    for lim in [-0.1, 0.1] {
        ch.draw_series(LineSeries::new(
            vec![(0.0, lim), (1.0, lim)],
            BLACK.mix(0.5),
        ))?;
    }
    println!("| τ | d | w_h − w |");
    println!("|---|---|---|");
    for (&tau, col) in taus.iter().zip(cols) {
        let nu = lattice_viscosity(tau)?;
        let g = 8.0 * nu * 0.01 / (hs * hs);
        let mut pts = Vec::new();
        for &d in &ds {
            let a = 3.0 + d;
            let ny = (a + hs).ceil() as usize + 4;
            let mut cfg = Config::new(1, ny, tau);
            cfg.pressure_drop_x = g;
            let mut lat: Lattice = Lattice::new(cfg)?;
            lat.set_objects(vec![
                SolidObject::rectangle(-1.0, -1.0, 2.0, a, [0.0; 2])?,
                SolidObject::rectangle(-1.0, a + hs, 2.0, ny as f64 + 1.0, [0.0; 2])?,
            ])?;
            steady(&mut lat)?;
            let w = (12.0 * nu * lat.flux_through_column_face(0) / g).cbrt();
            println!("| {tau} | {d} | {:+.4} |", w - hs);
            pts.push((d, w - hs));
        }
        ch.draw_series(LineSeries::new(pts.clone(), &col))?
            .label(format!("τ = {tau}"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], col));
        ch.draw_series(pts.iter().map(|&p| Circle::new(p, 3, col.filled())))?;
    }
    ch.configure_series_labels()
        .border_style(BLACK)
        .background_style(WHITE)
        .position(SeriesLabelPosition::LowerRight)
        .draw()?;
    root.present()?;
    Ok(())
}
