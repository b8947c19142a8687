//! dev probe (not committed)
use hydrofrac::kgd::KgdScene;
use hydrofrac::scene::SceneSpec;
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let a: Vec<String> = std::env::args().collect();
    let spec = SceneSpec::from_file(std::path::Path::new(&a[1]))?;
    let n: usize = a[2].parse()?;
    let every: usize = a[3].parse()?;
    let mut scene = KgdScene::new(&spec)?;
    for i in 0..n {
        if let Err(e) = scene.cycle_mut().step() {
            println!("step {i}: {e}");
            break;
        }
        if i % every == 0 {
            let s = scene.sample().0;
            let lf = scene.cycle().fluid.lattice().unwrap();
            println!(
                "{i} t {:.5} p {:.0} w {:.3e} l {:.4} coh {} kin {:.2e} bal {:+.2e} mach {:.2e} dp {:.3} gaps {}",
                s.t,
                s.inlet_pressure,
                s.inlet_aperture,
                s.half_length,
                s.cohesives,
                s.kinetic,
                s.balance,
                s.max_mach,
                s.max_dp_over_p0,
                lf.lattice().closed_gaps().len()
            );
        }
    }
    Ok(())
}
