//! The README's main job: scene A with the lubrication fluid.
//!
//! Loads `scenes/scene_a.toml` (a soft gel driven by glycerol at the dimensionless toughness
//! K = 0.347 of the seed paper's 1 N/m case), runs the coupled explicit FEM + extrinsic PPR
//! cohesive insertion + implicit cubic-law fluid to T = 4 s with a progress bar, and writes to
//! `out/scene_a/`:
//!
//! * `scene.toml` — the effective parameters (SI);
//! * `history.csv`, `profiles.csv` — inlet pressure and aperture, the three half-lengths,
//!   volumes and energies against time; opening and pressure along the crack;
//! * `*.vtk` — the deformed mesh at the output times (ParaView);
//! * SVG plots laid out like the seed's Fig. 2–3 with the universal KGD solution overlaid.
//!
//! It prints the relative errors against the universal KGD solution at the scene's K and the
//! wall time (`docs/validation/scenes.md` has the measured figures and what they mean).
use hydrofrac::kgd::{KgdScene, summary_table};
use hydrofrac::scene::SceneSpec;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let spec = SceneSpec::from_file(&root.join("scenes/scene_a.toml"))?;
    let out = PathBuf::from("out").join(&spec.name);
    let mut scene = KgdScene::new(&spec)?;
    println!(
        "{}: K = {:.4}, h = {:.3e} m, {} elements, cohesive length {:.3e} m, T = {} s",
        spec.name,
        spec.dimensionless_toughness(),
        scene.element_size(),
        scene.elements(),
        spec.cohesive_length(),
        spec.run.end_time
    );
    let t_end = spec.run.end_time;
    let bar = ProgressBar::new(1000);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {percent:>3}% t = {msg} s, eta {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let summary = scene.run(|t| {
        bar.set_position((1000.0 * t / t_end) as u64);
        bar.set_message(format!("{t:.3}"));
    })?;
    bar.finish();
    scene.write_outputs(&out, &summary)?;
    println!("{}", summary_table(&summary));
    println!("outputs in {}", out.display());
    Ok(())
}
