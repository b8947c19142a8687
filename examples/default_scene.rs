//! The README's main job.
//!
//! Until the coupled FEM–fluid scene exists, this example loads scene A's parameters,
//! validates them, prints its dimensionless toughness and writes them to
//! `out/default_scene/scene.toml`.
use hydrofrac::{KgdParameters, SceneError};
use std::path::PathBuf;

fn main() -> Result<(), SceneError> {
    let p = KgdParameters::scene_a();
    p.validate()?;
    let dir = PathBuf::from("out/default_scene");
    let path = dir.join("scene.toml");
    let io = |source| SceneError::Io {
        path: path.clone(),
        source,
    };
    std::fs::create_dir_all(&dir).map_err(io)?;
    let text = format!(
        "# Scene A (kgd.md §7.2), SI units\nyoung_modulus = {:e}\npoisson_ratio = {}\nfracture_energy = {}\nviscosity = {}\ninjection_rate = {:e}\n# derived\ndimensionless_toughness = {:.4}\n",
        p.young_modulus,
        p.poisson_ratio,
        p.fracture_energy,
        p.viscosity,
        p.injection_rate,
        p.dimensionless_toughness()
    );
    std::fs::write(&path, text).map_err(io)?;
    println!(
        "scene A: dimensionless toughness K = {:.4}",
        p.dimensionless_toughness()
    );
    println!("wrote {}", path.display());
    Ok(())
}
