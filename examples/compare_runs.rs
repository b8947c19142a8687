//! Overlays the histories of several runs of one scene — e.g. the lattice and the lubrication
//! fluid on the same mesh — with the universal KGD solution, and prints their differences.
//!
//! `cargo run --release --example compare_runs -- <out dir> <label>=<run dir> [<label>=<run dir> …]`
//!
//! Each run directory holds the `history.csv` a scene example wrote. The first run's `ref_*`
//! columns give the universal solution (every run of one scene has the same; drawn from T/50 on,
//! its early pressure being singular). Writes
//! `<out dir>/compare-half-length.svg`, `compare-inlet-aperture.svg`,
//! `compare-inlet-pressure.svg` (one marker series per run, the reference as a line) and
//! prints, at twelve times of the first run's history in its second half, the relative
//! differences of ℓ, w(0), p(0) of every run (interpolated linearly in time) against the first,
//! then the crack tip at the last output (`profiles.csv`): opening and net pressure of every
//! run at the stations of the first run in the outer fifth of its half-length (x > 0), with
//! the universal solution's.
use hydrofrac::compare::interpolate_at;
use hydrofrac::output::{LinePlot, Series, SeriesStyle};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The columns of a `history.csv` by name (missing values as NaN).
fn read_history(dir: &Path) -> Result<BTreeMap<String, Vec<f64>>, Box<dyn std::error::Error>> {
    let path = dir.join("history.csv");
    let text =
        std::fs::read_to_string(&path).map_err(|e| format!("reading {}: {e}", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .ok_or(format!("{}: empty", path.display()))?
        .split(',')
        .map(str::to_owned)
        .collect();
    let mut cols: BTreeMap<String, Vec<f64>> = header.iter().map(|h| (h.clone(), vec![])).collect();
    for (i, line) in lines.enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != header.len() {
            return Err(format!("{}:{}: {} fields", path.display(), i + 2, f.len()).into());
        }
        for (h, v) in header.iter().zip(f) {
            let x = if v.is_empty() { f64::NAN } else { v.parse()? };
            cols.get_mut(h).ok_or("column")?.push(x);
        }
    }
    Ok(cols)
}

/// The last output's profile of a run: (x, opening, pressure, reference opening, reference
/// pressure), x > 0 only, sorted by x.
type Profile = Vec<[f64; 5]>;

fn last_profile(dir: &Path) -> Result<Profile, Box<dyn std::error::Error>> {
    let path = dir.join("profiles.csv");
    let text =
        std::fs::read_to_string(&path).map_err(|e| format!("reading {}: {e}", path.display()))?;
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .map(|v| {
                    if v.is_empty() {
                        Ok(f64::NAN)
                    } else {
                        v.parse()
                    }
                })
                .collect::<Result<Vec<f64>, _>>()
        })
        .collect::<Result<_, _>>()?;
    let t_last = rows.iter().map(|r| r[0]).fold(f64::NEG_INFINITY, f64::max);
    let mut p: Profile = rows
        .iter()
        .filter(|r| r[0] == t_last && r[1] > 0.0)
        .map(|r| [r[1], r[2], r[3], r[4], r[5]])
        .collect();
    p.sort_by(|a, b| a[0].total_cmp(&b[0]));
    Ok(p)
}

/// Linear interpolation of column `k` of a profile at x (NaN outside).
fn at_x(p: &Profile, x: f64, k: usize) -> f64 {
    p.windows(2)
        .find(|w| w[0][0] <= x && x <= w[1][0])
        .map_or(f64::NAN, |w| {
            let th = (x - w[0][0]) / (w[1][0] - w[0][0]);
            w[0][k] + th * (w[1][k] - w[0][k])
        })
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out = PathBuf::from(
        args.next()
            .ok_or("usage: compare_runs <out dir> label=dir …")?,
    );
    let dirs: Vec<(String, PathBuf)> = args
        .map(|a| {
            let (label, dir) = a
                .split_once('=')
                .ok_or(format!("{a}: expected label=dir"))?;
            Ok((label.to_owned(), PathBuf::from(dir)))
        })
        .collect::<Result<_, Box<dyn std::error::Error>>>()?;
    let runs: Vec<(String, BTreeMap<String, Vec<f64>>)> = dirs
        .iter()
        .map(|(l, d)| Ok((l.clone(), read_history(d)?)))
        .collect::<Result<_, Box<dyn std::error::Error>>>()?;
    let first = &runs.first().ok_or("no runs given")?.1;
    let quantities = [
        ("half-length", "half_length_m", "ref_half_length_m", "ℓ [m]"),
        (
            "inlet-aperture",
            "inlet_aperture_m",
            "ref_inlet_aperture_m",
            "w(0) [m]",
        ),
        (
            "inlet-pressure",
            "inlet_pressure_pa",
            "ref_inlet_pressure_pa",
            "p(0) − σ0 [Pa]",
        ),
    ];
    for (name, col, ref_col, y_label) in quantities {
        let mut series = vec![];
        for (label, h) in &runs {
            // thin to ~200 markers per run
            let n = h["t_s"].len();
            let step = (n / 200).max(1);
            series.push(Series {
                label: label.clone(),
                points: (1..n)
                    .step_by(step)
                    .map(|i| (h["t_s"][i], h[col][i]))
                    .collect(),
                style: SeriesStyle::Points,
            });
        }
        // the reference from t = T/50 on (its early pressure is singular, p ∝ t^(−1/3))
        let n = first["t_s"].len();
        let t0 = 0.02 * first["t_s"][n - 1];
        series.push(Series {
            label: "universal KGD solution".into(),
            points: (1..n)
                .filter(|&i| first["t_s"][i] >= t0)
                .map(|i| (first["t_s"][i], first[ref_col][i]))
                .collect(),
            style: SeriesStyle::Line,
        });
        LinePlot {
            title: format!("{name}: runs against the universal KGD solution"),
            x_label: "t [s]".into(),
            y_label: y_label.into(),
            log_log: false,
            series,
        }
        .write_svg(&out.join(format!("compare-{name}.svg")))?;
    }
    // differences against the first run at shared times
    println!(
        "| t [s] | run | ℓ vs {0} | w(0) vs {0} | p(0) vs {0} |",
        runs[0].0
    );
    println!("|---|---|---|---|---|");
    for (label, h) in runs.iter().skip(1) {
        let n = first["t_s"].len();
        for i in (n / 2..n).step_by((n / 24).max(1)) {
            let t = first["t_s"][i];
            // this run interpolated at the first run's time; skipped outside this run
            let d = |c: &str| {
                interpolate_at(&h["t_s"], &h[c], t).map(|v| 100.0 * (v / first[c][i] - 1.0))
            };
            let (Some(l), Some(w), Some(p)) = (
                d("half_length_m"),
                d("inlet_aperture_m"),
                d("inlet_pressure_pa"),
            ) else {
                continue;
            };
            println!("| {t:.3} | {label} | {l:+.2} % | {w:+.2} % | {p:+.2} % |");
        }
    }
    // the tip at the last output
    let profiles: Vec<Profile> = dirs
        .iter()
        .map(|(_, d)| last_profile(d))
        .collect::<Result<_, _>>()?;
    let p0 = &profiles[0];
    let l0 = runs[0].1["half_length_m"]
        .last()
        .copied()
        .unwrap_or(f64::NAN);
    print!(
        "\ntip at the last output (ℓ of {} = {:.2} mm):\n| x/ℓ |",
        runs[0].0,
        l0 * 1e3
    );
    for (label, _) in &runs {
        print!(" w {label} [mm] | p {label} [Pa] |");
    }
    println!(" w ref [mm] | p ref [Pa] |");
    println!("|---|{}---|---|", "---|---|".repeat(runs.len()));
    for row in p0.iter().filter(|r| r[0] > 0.8 * l0 && r[0] < 1.1 * l0) {
        let x = row[0];
        print!("| {:.3} |", x / l0);
        for p in &profiles {
            print!(" {:.3} | {:.0} |", at_x(p, x, 1) * 1e3, at_x(p, x, 2));
        }
        println!(" {:.3} | {:.0} |", row[3] * 1e3, row[4]);
    }
    println!("plots in {}", out.display());
    Ok(())
}
