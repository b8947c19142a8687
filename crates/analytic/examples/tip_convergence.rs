//! Convergence of γ, Ω(0), Π(0) in the number of sine modes N at small K
//! (each refinement warm-started from the previous one).
//!
//! `cargo run --release --example tip_convergence -- 0.25,0.3474 160,240,320 [M/N ratio]`
use hydrofrac_analytic::*;
use std::time::Instant;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let ks: Vec<f64> = args[1].split(',').map(|s| s.parse().unwrap()).collect();
    let ns: Vec<usize> = args[2].split(',').map(|s| s.parse().unwrap()).collect();
    let ratio: Option<usize> = args.get(3).map(|s| s.parse().unwrap());
    for &k in &ks {
        let mut prev: Option<UniversalKgd> = None;
        for &n in &ns {
            let t0 = Instant::now();
            let solver = UniversalSolver::new(UniversalOptions {
                modes: n,
                collocation: ratio.map(|r| r * n + 8),
                ..Default::default()
            })
            .unwrap();
            let t1 = Instant::now();
            let res = match &prev {
                Some(p) => solver.solve_refining(k, p),
                None => solver.solve(k),
            };
            let s = match res {
                Ok(s) => s,
                Err(e) => {
                    println!("K {k} N {n}: {e}");
                    continue;
                }
            };
            let t2 = Instant::now();
            println!(
                "K {k} N {n}: γ {:.8} Ω {:.8} Π {:.8}  it {} basis {:.2}s solve {:.2}s",
                s.gamma(),
                s.omega0(),
                s.pi0(),
                s.report().iterations,
                (t1 - t0).as_secs_f64(),
                (t2 - t1).as_secs_f64()
            );
            prev = Some(s);
        }
        if std::env::var_os("DEFAULT_EXTRAPOLATION").is_some() {
            let t0 = Instant::now();
            let s = UniversalKgd::solve(k).unwrap();
            let dt = t0.elapsed().as_secs_f64();
            println!(
                "K {k} default solve {dt:.2}s: γ {:.8} Ω {:.8} Π {:.8}",
                s.gamma(),
                s.omega0(),
                s.pi0()
            );
            if let Some(e) = s.extrapolation() {
                println!("  {e:?}");
            }
        }
    }
}
