//! Shared by the scene examples: runs a KGD scene file with a progress bar, writes its outputs
//! and prints the summary. `KGD_STEP_LOG=1` adds the per-step diagnostic `steps.csv`
//! (`KgdScene::set_step_log`); `KGD_DEBUG=1` prints a thinned history (also when the run fails).
use hydrofrac::kgd::{KgdScene, summary_table};
use hydrofrac::scene::SceneSpec;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::Path;

/// The process exit code of a run, printing an error's message (it names the scene key and the
/// bound) rather than its Debug form.
pub fn exit_code(result: Result<(), Box<dyn std::error::Error>>) -> std::process::ExitCode {
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

/// Runs `spec` to its end time, writing into `out`.
pub fn run_scene(spec: &SceneSpec, out: &Path) -> Result<(), Box<dyn std::error::Error>> {
    let mut scene = KgdScene::new(spec)?;
    if std::env::var_os("KGD_STEP_LOG").is_some() {
        // per-step diagnostics (kgd.rs `set_step_log`)
        scene.set_step_log(&out.join("steps.csv"))?;
    }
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
    let result = scene.run(|t| {
        bar.set_position((1000.0 * t / t_end) as u64);
        bar.set_message(format!("{t:.3}"));
    });
    if std::env::var_os("KGD_DEBUG").is_some() {
        let n = scene.history.len();
        for s in scene.history.iter().step_by((n / 60).max(1)) {
            eprintln!(
                "t {:.4} p {:.0} w {:.3e} l {:.4} ff {:.4} dmg {:.4} coh {:.4} kin {:.2e} str {:.2e} bal {:.1e} Vs {:.3e} Vf {:.3e}",
                s.t,
                s.inlet_pressure,
                s.inlet_aperture,
                s.half_length,
                s.fluid_front,
                s.damaged_front,
                s.cohesive_tip,
                s.kinetic,
                s.strain,
                s.balance,
                s.solid_volume,
                s.fracture_volume
            );
        }
    }
    let summary = result?;
    bar.finish();
    scene.write_outputs(out, &summary)?;
    println!("{}", summary_table(&summary));
    println!("outputs in {}", out.display());
    Ok(())
}
