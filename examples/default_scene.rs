//! The README's main job.
//!
//! The coupled FEM–fluid scene does not yet run a whole scene stably (see
//! `docs/validation/scenes.md`), so until it does this example does what exists end to end:
//! it loads scene A (`scenes/scene_a.toml`: a soft gel driven by glycerol at the dimensionless
//! toughness K = 0.347 of the seed paper's 1 N/m case), validates it, solves the universal
//! plane-strain KGD solution at the scene's K (`hydrofrac-analytic`), and writes the reference
//! history the coupled scene will be compared with:
//!
//! * `out/scene_a/scene.toml` — the effective parameters (SI);
//! * `out/scene_a/reference.csv` — ℓ(t), w(0, t), p(0, t) of the universal solution;
//! * `out/scene_a/reference.svg` — the same, normalised by their values at T.
use hydrofrac::SceneError;
use hydrofrac::output::{CsvTable, LinePlot, Series, SeriesStyle, write_text};
use hydrofrac::scene::SceneSpec;
use hydrofrac_analytic::{KgdParams, KgdSolution};
use std::path::{Path, PathBuf};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let start = Instant::now();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let spec = SceneSpec::from_file(&root.join("scenes/scene_a.toml"))?;
    let dir = PathBuf::from("out").join(&spec.name);
    write_text(&dir.join("scene.toml"), &spec.to_toml_string())?;

    let s = &spec.solid;
    let params = KgdParams::from_fracture_energy(
        s.young_modulus,
        s.poisson_ratio,
        spec.fluid.viscosity,
        spec.cohesive.fracture_energy,
        spec.injection.rate,
    )?;
    println!(
        "{}: K = {:.4}, cohesive length {:.2} mm, T = {} s",
        spec.name,
        spec.dimensionless_toughness(),
        spec.cohesive_length() * 1e3,
        spec.run.end_time
    );
    let solution = KgdSolution::new(params)?;
    let mut table = CsvTable::new([
        "t_s",
        "half_length_m",
        "inlet_aperture_m",
        "inlet_net_pressure_pa",
    ]);
    let n = spec.run.outputs;
    for i in 1..=n {
        let t = spec.run.end_time * i as f64 / n as f64;
        let inlet = solution.inlet(t)?;
        table.push(vec![t, inlet.length, inlet.opening, inlet.pressure])?;
    }
    table.write(&dir.join("reference.csv"))?;
    let at_end = table.rows.last().cloned().unwrap_or_default();
    let series = |j: usize, label: &str| Series {
        label: label.to_string(),
        points: table
            .rows
            .iter()
            .map(|r| (r[0], r[j] / at_end[j]))
            .collect(),
        style: SeriesStyle::Line,
    };
    LinePlot {
        title: format!(
            "{}: universal KGD solution at K = {:.3}",
            spec.name,
            spec.dimensionless_toughness()
        ),
        x_label: "t (s)".into(),
        y_label: "value / value at T".into(),
        log_log: true,
        series: vec![
            series(1, "half-length ℓ"),
            series(2, "inlet opening w(0)"),
            series(3, "inlet pressure p(0)"),
        ],
    }
    .write_svg(&dir.join("reference.svg"))
    .map_err(|e: SceneError| Box::new(e) as Box<dyn std::error::Error>)?;
    println!(
        "universal KGD at t = T: ℓ = {:.1} mm, w(0) = {:.2} mm, p(0) = {:.0} Pa",
        at_end[1] * 1e3,
        at_end[2] * 1e3,
        at_end[3]
    );
    println!(
        "wrote {} (wall time {:.1} s)",
        dir.display(),
        start.elapsed().as_secs_f64()
    );
    println!(
        "the coupled FEM–fluid run of this scene does not yet reach T stably: see docs/validation/scenes.md"
    );
    Ok(())
}
