//! Shared by the scene examples: runs a KGD scene file with a progress bar, writes its outputs
//! and prints the summary. `KGD_STEP_LOG=1` adds the per-step diagnostic `steps.csv`
//! (`KgdScene::set_step_log`); `KGD_DEBUG=1` prints a thinned history (also when the run fails).
// Each example uses a part of this module.
#![allow(dead_code)]

use hydrofrac::kgd::{KgdScene, Sample, Summary, summary_table};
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
    let bar = ProgressBar::new(1000);
    // a lattice run overlaps its fluid and solid on two threads, the second spinning between
    // cycles; a lubrication run has no such overlap to gain from
    let lattice = spec.fluid.model == hydrofrac::scene::FluidKind::Lattice;
    let summary = run_scene_with(spec, out, bar, true, lattice)
        .map_err(|e| e as Box<dyn std::error::Error>)?
        .summary;
    println!("{}", summary_table(&summary));
    println!("outputs in {}", out.display());
    Ok(())
}

/// The progress bar style of the scene examples.
pub fn bar_style() -> ProgressStyle {
    ProgressStyle::with_template("{prefix} {bar:40} {percent:>3}% t = {msg} s, eta {eta}")
        .unwrap_or_else(|_| ProgressStyle::default_bar())
}

/// A finished run: its history, summary, and the universal solution's ℓ, w(0), p(0) at each
/// history time (zeros at t = 0).
pub struct Run {
    /// The scene's history.
    pub history: Vec<Sample>,
    /// What the run measured.
    pub summary: Summary,
    /// The universal KGD solution at the history's times.
    pub reference: Vec<[f64; 3]>,
}

/// Runs `spec` to its end time with progress on `bar`, writes its outputs into `out` and
/// returns the run; prints the scene's header line first if `header`. With `spinning_helper`
/// the run takes a pool of two threads of its own, the second spinning for the fluid's
/// substeps (`KgdScene::run_with_spinning_helper`; the same results): for a run with a core to
/// spare.
pub fn run_scene_with(
    spec: &SceneSpec,
    out: &Path,
    bar: ProgressBar,
    header: bool,
    spinning_helper: bool,
) -> Result<Run, Box<dyn std::error::Error + Send + Sync>> {
    let mut scene = KgdScene::new(spec)?;
    if std::env::var_os("KGD_STEP_LOG").is_some() {
        // per-step diagnostics (kgd.rs `set_step_log`)
        scene.set_step_log(&out.join("steps.csv"))?;
    }
    if header {
        println!(
            "{}: K = {:.4}, h = {:.3e} m, {} elements, cohesive length {:.3e} m, T = {} s",
            spec.name,
            spec.dimensionless_toughness(),
            scene.element_size(),
            scene.elements(),
            spec.cohesive_length(),
            spec.run.end_time
        );
    }
    let t_end = spec.run.end_time;
    bar.set_style(bar_style());
    let show = |t: f64| {
        bar.set_position((1000.0 * t / t_end) as u64);
        bar.set_message(format!("{t:.3}"));
    };
    let result = if spinning_helper {
        scene.run_with_spinning_helper(show)
    } else {
        scene.run(show)
    };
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
    let reference = scene
        .history
        .iter()
        .map(|s| {
            if s.t > 0.0 {
                let r = scene.reference.inlet(s.t)?;
                Ok([r.length, r.opening, r.pressure])
            } else {
                Ok([0.0; 3])
            }
        })
        .collect::<Result<_, hydrofrac_analytic::AnalyticError>>()?;
    Ok(Run {
        history: scene.history.clone(),
        summary,
        reference,
    })
}
