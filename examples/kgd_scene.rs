//! Runs any KGD scene file: `cargo run --release --example kgd_scene -- scenes/scene_b.toml [out_dir]`.
//!
//! Outputs go to `out/<scene name>/` (or `out_dir`); prints the errors against the universal
//! KGD solution and the wall time.
mod common;

use hydrofrac::scene::SceneSpec;
use std::path::PathBuf;

fn main() -> std::process::ExitCode {
    common::exit_code(run())
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = PathBuf::from(
        args.next()
            .ok_or("usage: kgd_scene <scene.toml> [out_dir]")?,
    );
    let spec = SceneSpec::from_file(&path)?;
    let out = args
        .next()
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("out").join(&spec.name));
    common::run_scene(&spec, &out)
}
