//! Shared by the scene benches: timing a part of a cycle and printing the shares.
use std::time::Instant;

/// Mean wall time (s) of `f` over `n` calls.
pub fn mean_time(n: u32, mut f: impl FnMut()) -> f64 {
    let t = Instant::now();
    for _ in 0..n {
        f();
    }
    t.elapsed().as_secs_f64() / f64::from(n)
}

/// Prints the parts' times and shares of their sum as a Markdown table, then the sum and the
/// measured whole cycle (s).
pub fn print_shares(parts: &[(&str, f64)], whole: f64) {
    let sum: f64 = parts.iter().map(|p| p.1).sum();
    println!("| part | time | share of the parts' sum |");
    println!("|---|---|---|");
    for (name, t) in parts {
        println!("| {name} | {:.1} µs | {:.1} % |", t * 1e6, 100.0 * t / sum);
    }
    println!(
        "| sum of the parts | {:.1} µs | 100 % |\n| whole cycle step (measured) | {:.1} µs | |",
        sum * 1e6,
        whole * 1e6
    );
}
