//! Figures of hydrofrac-fem, written to `docs/img/fem-*.svg`:
//! * `fem-sneddon.svg` — opening profile of a pressurised pre-cut crack (static solve, a/h = 40,
//!   plate 40a clamped) against Sneddon's w(x) = (4pa/E′)√(1 − x²/a²);
//! * `fem-mode-i-energy.svg` — energy history of the Mode-I PPR separation of a strip (kinetic,
//!   strain, cohesive dissipated, external work, balance residual).
//!
//! Run with `cargo run --release -p hydrofrac-fem --example fem_plots`.
use hydrofrac_fem::{
    BilinearLaw, CohesiveLaw, Constraint, Dof, ElasticMaterial, ExtrinsicOptions,
    InsertionCriterion, Model, StrengthField,
};
use hydrofrac_ppr::{PprLaw, PprParameters};
use hydrofrac_topo::generate::StructuredRectangle;
use plotters::prelude::*;
use std::error::Error;

type Curve = (String, Vec<(f64, f64)>, bool);

/// Lines (or points where the flag is set) on one chart.
fn plot(
    path: &str,
    title: &str,
    xlabel: &str,
    ylabel: &str,
    curves: &[Curve],
) -> Result<(), Box<dyn Error>> {
    let (mut xmin, mut xmax, mut ymin, mut ymax) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (_, c, _) in curves {
        for &(x, y) in c {
            xmin = xmin.min(x);
            xmax = xmax.max(x);
            ymin = ymin.min(y);
            ymax = ymax.max(y);
        }
    }
    let pad = 0.05 * (ymax - ymin).max(1e-30);
    let root = SVGBackend::new(path, (760, 500)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(xmin..xmax, (ymin - pad)..(ymax + pad))?;
    chart
        .configure_mesh()
        .x_desc(xlabel)
        .y_desc(ylabel)
        .draw()?;
    for (i, (name, c, points)) in curves.iter().enumerate() {
        let color = Palette99::pick(i).to_rgba();
        if *points {
            chart
                .draw_series(c.iter().map(|&p| Circle::new(p, 3, color.filled())))?
                .label(name.as_str())
                .legend(move |(x, y)| Circle::new((x + 10, y), 3, color.filled()));
        } else {
            chart
                .draw_series(LineSeries::new(c.iter().copied(), color.stroke_width(2)))?
                .label(name.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

fn rock() -> ElasticMaterial {
    ElasticMaterial::plane_strain(10e9, 0.25, 2500.0).expect("valid material")
}

fn sneddon(path: &str) -> Result<(), Box<dyn Error>> {
    let (a, p) = (1.0, 1e6);
    let mesh = StructuredRectangle {
        width: 40.0 * a,
        height: 40.0 * a,
        h_fine: a / 40.0,
        fine_half_length: 1.25 * a,
        fine_half_height: 0.25 * a,
        grading: 1.15,
    }
    .build()?;
    let mut m = Model::new(mesh, rock(), BilinearLaw::new(1e6, 1e6, 10.0, 0.05)?)?;
    let crack: Vec<u32> = m
        .mesh()
        .facet_set("crack_line")
        .ok_or("no crack_line set")?
        .iter()
        .copied()
        .filter(|&f| {
            let [i, j] = m.mesh().facet_nodes(f);
            let c = m.mesh().coordinates();
            (0.5 * (c[i as usize][0] + c[j as usize][0])).abs() < a
        })
        .collect();
    m.cut_facets(&crack)?;
    for set in ["left", "right", "top", "bottom"] {
        m.constrain_node_set(set, Dof::X, Constraint::Fixed)?;
        m.constrain_node_set(set, Dof::Y, Constraint::Fixed)?;
    }
    let loads: Vec<(u32, f64)> = crack.iter().map(|&f| (f, p)).collect();
    m.set_facet_pressures(&loads)?;
    let u = m.static_solve()?;
    let c = m.mesh().coordinates().to_vec();
    let mut fem = vec![];
    for (i, pi) in c.iter().enumerate() {
        if pi[1].abs() > 1e-9 || pi[0].abs() > a {
            continue;
        }
        // the twin node at the same place (the other crack face), taken once (i < j)
        if let Some(j) =
            (i + 1..c.len()).find(|&j| (c[j][0] - pi[0]).abs() < 1e-9 && c[j][1].abs() < 1e-9)
        {
            fem.push((pi[0] / a, (u[2 * i + 1] - u[2 * j + 1]).abs() * 1e3));
        }
    }
    fem.sort_by(|x, y| x.0.total_cmp(&y.0));
    let e_prime = 10e9 / (1.0 - 0.25 * 0.25);
    let w0 = 4.0 * p * a / e_prime;
    let exact: Vec<(f64, f64)> = (0..=400)
        .map(|k| {
            let x = -1.0 + 2.0 * k as f64 / 400.0;
            (x, w0 * (1.0 - x * x).max(0.0).sqrt() * 1e3)
        })
        .collect();
    let centre = fem
        .iter()
        .min_by(|x, y| x.0.abs().total_cmp(&y.0.abs()))
        .map_or(f64::NAN, |q| q.1 / (w0 * 1e3) - 1.0);
    println!(
        "Sneddon: {} crack-face node pairs, centre error {:.2e} ({} elements)",
        fem.len(),
        centre,
        m.mesh().num_elements()
    );
    plot(
        path,
        "Sneddon crack, p = 1 MPa, E = 10 GPa, ν = 0.25, a/h = 40 (static FEM)",
        "x / a",
        "opening w (mm)",
        &[
            ("(4pa/E′)√(1 − x²/a²)".into(), exact, false),
            ("FEM (T3, faer Cholesky)".into(), fem, true),
        ],
    )
}

fn mode_i(path: &str) -> Result<(), Box<dyn Error>> {
    let (w, h, phi) = (0.05, 0.1, 50.0);
    let mesh = StructuredRectangle {
        width: w,
        height: h,
        h_fine: 0.005,
        fine_half_length: w,
        fine_half_height: h,
        grading: 1.2,
    }
    .build()?;
    let law = PprLaw::new(PprParameters::extrinsic(phi, phi, 5e6, 5e6, 3.0, 3.0))?;
    let mut m = Model::new(mesh, rock(), law)?;
    let line: Vec<u32> = m
        .mesh()
        .facet_set("crack_line")
        .ok_or("no crack_line set")?
        .to_vec();
    let others: Vec<u32> = (0..m.mesh().num_facets() as u32)
        .filter(|f| !line.contains(f))
        .collect();
    m.set_facets_may_fracture(&others, false)?;
    m.constrain_node_set("top", Dof::Y, Constraint::Velocity(0.05))?;
    m.constrain_node_set("bottom", Dof::Y, Constraint::Velocity(-0.05))?;
    m.constrain_node_set("left", Dof::X, Constraint::Fixed)?;
    m.constrain_node_set("right", Dof::X, Constraint::Fixed)?;
    m.set_velocity_ramp(2e-4)?;
    m.enable_extrinsic(ExtrinsicOptions {
        criterion: InsertionCriterion::Separate,
        check_every: 1,
        strengths: StrengthField::Uniform,
    })?;
    let mut hist: [Vec<(f64, f64)>; 5] = Default::default();
    let mut broken_at = None;
    for _ in 0..20_000 {
        m.step()?;
        let e = m.energies();
        let t = m.time() * 1e3;
        for (k, v) in [
            e.kinetic,
            e.strain,
            e.cohesive_dissipated,
            e.external_work,
            e.residual,
        ]
        .into_iter()
        .enumerate()
        {
            hist[k].push((t, v));
        }
        let nc = m.mesh().num_cohesives();
        let broken = nc > 0
            && (0..nc).all(|c| {
                m.cohesive_states(c).is_some_and(|s| {
                    m.cohesive_laws()[c].is_failed(&s[0]) && m.cohesive_laws()[c].is_failed(&s[1])
                })
            });
        if broken && broken_at.is_none() {
            broken_at = Some(m.steps());
        }
        // keep going a little after full separation to show the energies settle
        if broken_at.is_some_and(|s| m.steps() > s + s / 5) {
            break;
        }
    }
    let e = m.energies();
    println!(
        "Mode I: {} steps, dissipated {:.4} J/m (φn·w = {:.4}), residual/W_ext = {:.2e}",
        m.steps(),
        e.cohesive_dissipated,
        phi * w,
        e.residual.abs() / e.external_work
    );
    let names = [
        "kinetic",
        "strain",
        "cohesive dissipated",
        "external work",
        "residual",
    ];
    let curves: Vec<Curve> = names
        .iter()
        .zip(hist)
        .map(|(n, c)| (n.to_string(), c, false))
        .collect();
    plot(
        path,
        "Mode-I PPR separation (φn = 50 N/m, width 0.05 m): energies per unit thickness",
        "time (ms)",
        "energy (J/m)",
        &curves,
    )
}

fn main() -> Result<(), Box<dyn Error>> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/img");
    std::fs::create_dir_all(dir)?;
    sneddon(&format!("{dir}/fem-sneddon.svg"))?;
    mode_i(&format!("{dir}/fem-mode-i-energy.svg"))?;
    Ok(())
}
