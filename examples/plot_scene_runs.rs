//! Plots the measured error of the KGD scenes against wall time (docs/validation.md).
//!
//! Reads `docs/validation/data/scene_runs.csv` (one row per run: scene, fluid cells, h, elements,
//! wall time, errors of ℓ, w(0), p(0) at the last output (t = 3.75 s for T = 4 s) and their
//! maxima over [T/4, T], in %) and writes `docs/img/scenes-error-vs-wall.svg`: |error of ℓ| at
//! the last output against wall time, one series per scene and cell layout, log–log.
//!
//! `cargo run --release --example plot_scene_runs [csv] [svg]`
use hydrofrac::output::{LinePlot, Series, SeriesStyle};
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let csv = PathBuf::from(
        args.next()
            .unwrap_or_else(|| "docs/validation/data/scene_runs.csv".into()),
    );
    let svg = PathBuf::from(
        args.next()
            .unwrap_or_else(|| "docs/img/scenes-error-vs-wall.svg".into()),
    );
    let text = std::fs::read_to_string(&csv)?;
    let mut series: Vec<Series> = vec![];
    for (i, line) in text.lines().enumerate().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() < 12 {
            return Err(format!("{}:{}: expected 12 fields", csv.display(), i + 1).into());
        }
        let label = format!("scene {}, {} cells", f[0], f[1]);
        let wall: f64 = f[4].parse()?;
        let err_l: f64 = f[5].parse()?;
        let point = (wall, err_l.abs());
        match series.iter_mut().find(|s| s.label == label) {
            Some(s) => s.points.push(point),
            None => series.push(Series {
                label,
                points: vec![point],
                style: SeriesStyle::Points,
            }),
        }
    }
    LinePlot {
        title: "KGD scenes: |error of ℓ| at the last output against wall time (2-core VM)".into(),
        x_label: "wall time [s]".into(),
        y_label: "|ℓ − ℓ_ref| / ℓ_ref [%]".into(),
        log_log: true,
        series,
    }
    .write_svg(&svg)?;
    println!("wrote {}", svg.display());
    Ok(())
}
