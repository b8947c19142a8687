//! The README's main job: scene A with the seed's lattice-Boltzmann fluid, beside the same
//! scene with the lubrication fluid.
//!
//! Loads `scenes/scene_a_seed_lag_lattice_fast.toml` (a soft gel driven by glycerol at the
//! dimensionless toughness K = 0.347 of the seed paper's 1 N/m case, T = 4 s, its fluid lag as
//! short against the run as in the seed's case: explicit FEM, extrinsic PPR cohesive insertion
//! and D2Q9 lattice Boltzmann (TRT at τ⁺ = 0.65, Λ = 0.01) with partially saturated cells, the lattice's geometry
//! updated once a face has moved 0.002 cells except near the crack tips) and
//! `scenes/scene_a_seed_lag.toml` (the same scene and mesh with the implicit cubic-law fluid),
//! runs both at once (the lubrication run, about 25 s, on the second core) with progress bars
//! (2.5–4 minutes on 2 cores), and writes to `out/scene_a_seed_lag_lattice_fast/` and
//! `out/scene_a_seed_lag/`:
//!
//! * `scene.toml` — the effective parameters (SI);
//! * `history.csv`, `profiles.csv` — inlet pressure and aperture, the three half-lengths,
//!   volumes, energies and (lattice) max Mach, max δp/p0 and the terms of the lattice's volume
//!   balance against time; opening and pressure along the crack;
//! * `*.vtk` — the deformed mesh at the output times (ParaView);
//! * SVG plots laid out like the seed's Fig. 2–3 with the universal KGD solution overlaid, and
//!   in `out/scene_a_seed_lag_lattice_fast/` `compare-*.svg`: lattice, lubrication and the
//!   universal solution on one plot.
//!
//! It prints the lattice run's relative errors against the universal KGD solution at the
//! scene's K, its differences from the lubrication run at the same times, and the wall times
//! (`docs/validation.md` has the measured figures and what they mean).
mod common;

use hydrofrac::compare::interpolate_at;
use hydrofrac::kgd::{Sample, summary_table};
use hydrofrac::output::{LinePlot, Series, SeriesStyle};
use hydrofrac::scene::SceneSpec;
use indicatif::{MultiProgress, ProgressBar};
use std::path::{Path, PathBuf};

fn main() -> std::process::ExitCode {
    common::exit_code(run())
}

type AnyError = Box<dyn std::error::Error + Send + Sync>;

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let lattice = SceneSpec::from_file(&root.join("scenes/scene_a_seed_lag_lattice_fast.toml"))?;
    let lubrication = SceneSpec::from_file(&root.join("scenes/scene_a_seed_lag.toml"))?;
    let out_lat = PathBuf::from("out").join(&lattice.name);
    let out_lub = PathBuf::from("out").join(&lubrication.name);
    let bars = MultiProgress::new();
    let (bar_lat, bar_lub) = (
        bars.add(ProgressBar::new(1000)),
        bars.add(ProgressBar::new(1000)),
    );
    bar_lat.set_prefix("lattice    ");
    bar_lub.set_prefix("lubrication");
    let started = std::time::Instant::now();
    let (lat, lub) = std::thread::scope(|s| {
        let lub = s.spawn(|| common::run_scene_with(&lubrication, &out_lub, bar_lub, false, false));
        let lat = common::run_scene_with(&lattice, &out_lat, bar_lat, true, true);
        let lub = lub
            .join()
            .unwrap_or_else(|_| Err::<_, AnyError>("the lubrication run panicked".into()));
        (lat, lub)
    });
    let wall = started.elapsed().as_secs_f64();
    let lat = lat.map_err(|e| e as Box<dyn std::error::Error>)?;
    let lub = lub.map_err(|e| e as Box<dyn std::error::Error>)?;
    let (lat_summary, lub_summary) = (&lat.summary, &lub.summary);

    println!("\nlattice fluid against the universal KGD solution:");
    println!("{}", summary_table(lat_summary));
    println!("lattice fluid against the lubrication fluid on the same mesh (same times):");
    println!(
        "| t [s] | ℓ lattice [mm] | ℓ lubrication | diff ℓ | w0 lattice [mm] | w0 lubrication | diff w0 | p0 lattice [Pa] | p0 lubrication | diff p0 |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let lub_cols = columns(&lub.history);
    let mut worst = [0.0f64; 3];
    for c in &lat_summary.comparisons {
        let at = |k: usize| interpolate_at(&lub_cols[0], &lub_cols[k + 1], c.t);
        let (Some(l), Some(w), Some(p)) = (at(0), at(1), at(2)) else {
            continue;
        };
        let lub = [l, w, p];
        let d = [0, 1, 2].map(|i| hydrofrac::compare::relative_error(c.sim[i], lub[i]));
        for i in 0..3 {
            worst[i] = worst[i].max(d[i].abs());
        }
        println!(
            "| {:.3} | {:.2} | {:.2} | {:+.2} % | {:.3} | {:.3} | {:+.2} % | {:.0} | {:.0} | {:+.2} % |",
            c.t,
            c.sim[0] * 1e3,
            l * 1e3,
            100.0 * d[0],
            c.sim[1] * 1e3,
            w * 1e3,
            100.0 * d[1],
            c.sim[2],
            p,
            100.0 * d[2]
        );
    }
    let worst_universal = [0, 1, 2].map(|i| {
        lat_summary
            .comparisons
            .iter()
            .map(|c| c.error[i].abs())
            .fold(0.0, f64::max)
    });
    println!(
        "\nlargest |difference| over [T/4, T]: against the universal solution ℓ {:.2} %, w0 {:.2} %, \
         p0 {:.2} %; against the lubrication run ℓ {:.2} %, w0 {:.2} %, p0 {:.2} %",
        100.0 * worst_universal[0],
        100.0 * worst_universal[1],
        100.0 * worst_universal[2],
        100.0 * worst[0],
        100.0 * worst[1],
        100.0 * worst[2]
    );
    write_overlays(&out_lat, &lat, &lub)?;
    println!(
        "wall: lattice run {:.1} s, lubrication run {:.1} s (beside it), both {:.1} s",
        lat_summary.wall_s, lub_summary.wall_s, wall
    );
    println!("outputs in {} and {}", out_lat.display(), out_lub.display());
    Ok(())
}

/// t, ℓ, w(0), p(0) of a history as columns.
fn columns(h: &[Sample]) -> [Vec<f64>; 4] {
    [
        h.iter().map(|s| s.t).collect(),
        h.iter().map(|s| s.half_length).collect(),
        h.iter().map(|s| s.inlet_aperture).collect(),
        h.iter().map(|s| s.inlet_pressure).collect(),
    ]
}

/// `compare-*.svg` in `out`: the lattice and the lubrication run (markers) with the universal
/// solution (line, from T/50 on: its early pressure is singular).
fn write_overlays(
    out: &Path,
    lattice: &common::Run,
    lubrication: &common::Run,
) -> Result<(), Box<dyn std::error::Error>> {
    let quantities = [
        ("half-length", "ℓ [m]"),
        ("inlet-aperture", "w(0) [m]"),
        ("inlet-pressure", "p(0) − σ0 [Pa]"),
    ];
    let value = |s: &Sample, k: usize| match k {
        0 => s.half_length,
        1 => s.inlet_aperture,
        _ => s.inlet_pressure,
    };
    let t_end = lattice.history.last().map_or(0.0, |s| s.t);
    for (k, (name, y_label)) in quantities.into_iter().enumerate() {
        let markers = |label: &str, h: &[Sample]| Series {
            label: label.into(),
            // thinned to ~200 markers
            points: h
                .iter()
                .skip(1)
                .step_by((h.len() / 200).max(1))
                .map(|s| (s.t, value(s, k)))
                .collect(),
            style: SeriesStyle::Points,
        };
        let series = vec![
            markers("lattice Boltzmann", &lattice.history),
            markers("lubrication (cubic law)", &lubrication.history),
            Series {
                label: "universal KGD solution".into(),
                points: lattice
                    .history
                    .iter()
                    .zip(&lattice.reference)
                    .filter(|(s, _)| s.t >= 0.02 * t_end)
                    .map(|(s, r)| (s.t, r[k]))
                    .collect(),
                style: SeriesStyle::Line,
            },
        ];
        LinePlot {
            title: format!("scene A, {name}: lattice and lubrication fluid"),
            x_label: "t [s]".into(),
            y_label: y_label.into(),
            log_log: false,
            series,
        }
        .write_svg(&out.join(format!("compare-{name}.svg")))?;
    }
    Ok(())
}
