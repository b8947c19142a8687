//! The README's main job: scene A with the lubrication fluid.
//!
//! Loads `scenes/scene_a_long.toml` (a soft gel driven by glycerol at the dimensionless
//! toughness K = 0.347 of the seed paper's 1 N/m case, run to T = 16 s so that the cohesive zone
//! and the fluid lag are as small against the crack as in the seed's case), runs the coupled
//! explicit FEM + extrinsic PPR cohesive insertion + implicit cubic-law fluid with a progress
//! bar (about 3 minutes on 2 cores), and writes to `out/scene_a_long/`:
//!
//! * `scene.toml` — the effective parameters (SI);
//! * `history.csv`, `profiles.csv` — inlet pressure and aperture, the three half-lengths,
//!   volumes and energies against time; opening and pressure along the crack;
//! * `*.vtk` — the deformed mesh at the output times (ParaView);
//! * SVG plots laid out like the seed's Fig. 2–3 with the universal KGD solution overlaid.
//!
//! It prints the relative errors against the universal KGD solution at the scene's K and the
//! wall time (`docs/validation/scenes.md` has the measured figures and what they mean).
mod common;

use hydrofrac::scene::SceneSpec;
use std::path::{Path, PathBuf};

fn main() -> std::process::ExitCode {
    common::exit_code(run())
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let spec = SceneSpec::from_file(&root.join("scenes/scene_a_long.toml"))?;
    let out = PathBuf::from("out").join(&spec.name);
    common::run_scene(&spec, &out)
}
