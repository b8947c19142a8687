//! Draws the figures of docs/validation/topo.md:
//! `docs/img/topo-structured-crack.svg` (graded structured mesh, crack from a pre-notch along
//! y = 0) and `docs/img/topo-random-crack.svg` (Delaunay mesh, a random interior crack path with
//! a branch), and `docs/img/topo-graded.svg` (the 1 m KGD `GradedRectangle`, whole domain and a
//! zoom on the end of the fine zone, crack line in red). Duplicated nodes are drawn pulled towards the centroid of their fan so that the
//! split faces become visible; pinched (shared) nodes stay in place.
//!
//! Run from the workspace root: `cargo run -p hydrofrac-topo --release --example topo_plots`.
use hydrofrac_topo::generate::{
    GradedRectangle, RandomRectangle, StructuredRectangle, min_angle_deg,
};
use hydrofrac_topo::{FacetKind, Mesh};
use plotters::prelude::*;

fn exploded(m: &Mesh, scale: f64) -> Vec<[f64; 2]> {
    let c = m.coordinates();
    let mut out = c.to_vec();
    let mut copies = vec![0usize; m.num_original_nodes()];
    for n in 0..m.num_nodes() as u32 {
        copies[m.node_origin(n) as usize] += 1;
    }
    for n in 0..m.num_nodes() as u32 {
        if copies[m.node_origin(n) as usize] < 2 {
            continue;
        }
        let fan = m.elements_around_node(n);
        let mut g = [0.0; 2];
        for &e in fan {
            for k in m.element_nodes(e) {
                g[0] += c[k as usize][0] / (3 * fan.len()) as f64;
                g[1] += c[k as usize][1] / (3 * fan.len()) as f64;
            }
        }
        let p = c[n as usize];
        out[n as usize] = [p[0] + scale * (g[0] - p[0]), p[1] + scale * (g[1] - p[1])];
    }
    out
}

fn draw(m: &Mesh, path: &str, title: &str, view: [f64; 4], scale: f64) {
    let x = exploded(m, scale);
    let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).unwrap();
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(40)
        .build_cartesian_2d(view[0]..view[1], view[2]..view[3])
        .unwrap();
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .draw()
        .unwrap();
    for t in m.elements() {
        let p: Vec<(f64, f64)> = t
            .iter()
            .chain(std::iter::once(&t[0]))
            .map(|&n| (x[n as usize][0], x[n as usize][1]))
            .collect();
        chart
            .draw_series(std::iter::once(PathElement::new(
                p,
                BLUE.mix(0.5).stroke_width(1),
            )))
            .unwrap();
    }
    for f in 0..m.num_facets() as u32 {
        let color = match m.facet_kind(f) {
            FacetKind::Cohesive(_) => RED,
            FacetKind::Cut => BLACK,
            _ => continue,
        };
        for side in [m.facet_nodes(f), m.facet_nodes_plus(f).unwrap()] {
            let p: Vec<(f64, f64)> = side
                .iter()
                .map(|&n| (x[n as usize][0], x[n as usize][1]))
                .collect();
            chart
                .draw_series(std::iter::once(PathElement::new(p, color.stroke_width(2))))
                .unwrap();
        }
    }
    for c in m.cracks() {
        for &t in &c.tips {
            let p = x[t as usize];
            chart
                .draw_series(std::iter::once(Circle::new(
                    (p[0], p[1]),
                    4,
                    GREEN.filled(),
                )))
                .unwrap();
        }
    }
    root.present().unwrap();
}

fn sorted_line(m: &Mesh) -> Vec<u32> {
    let mut l: Vec<u32> = m
        .facet_set("crack_line")
        .unwrap()
        .iter()
        .copied()
        .filter(|&f| m.facet_kind(f) == FacetKind::Interior)
        .collect();
    let cx = |f: u32| {
        let [a, b] = m.facet_nodes(f);
        m.coordinates()[a as usize][0] + m.coordinates()[b as usize][0]
    };
    l.sort_by(|&f, &g| cx(f).total_cmp(&cx(g)));
    l
}

/// The KGD-scene graded mesh: whole domain (left) and the end of the fine zone (right).
fn draw_graded() {
    let m = GradedRectangle {
        width: 1.0,
        height: 1.0,
        h_fine: 1.12e-3,
        fine_half_length: 0.12,
        fine_half_height: 0.006,
        grading: 2.0,
    }
    .build()
    .unwrap();
    println!(
        "graded: {} elements, min angle {:.2} deg",
        m.num_elements(),
        min_angle_deg(&m)
    );
    let c = m.coordinates();
    let root = SVGBackend::new("docs/img/topo-graded.svg", (1200, 600)).into_drawing_area();
    root.fill(&WHITE).unwrap();
    let panels = root.split_evenly((1, 2));
    let views = [
        (
            [-0.5, 0.5, -0.5, 0.5],
            "GradedRectangle 1 m × 1 m, h = 1.11 mm, grading 2",
        ),
        (
            [0.09, 0.15, -0.03, 0.03],
            "zoom: end of the fine zone (x = 0.12 m)",
        ),
    ];
    for (panel, (v, title)) in panels.iter().zip(views) {
        let mut chart = ChartBuilder::on(panel)
            .caption(title, ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(45)
            .build_cartesian_2d(v[0]..v[1], v[2]..v[3])
            .unwrap();
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .draw()
            .unwrap();
        // Each facet once, only those in view. In the whole-domain panel the facets shorter
        // than 3 h (the fine cells and their first transition layer, unreadable at that
        // scale) are replaced by a filled box over them, to keep the SVG small.
        let whole = v[1] - v[0] > 0.5;
        let h = 0.12 / 108.0;
        let inside = |p: [f64; 2]| p[0] >= v[0] && p[0] <= v[1] && p[1] >= v[2] && p[1] <= v[3];
        if whole {
            let mut bb = [
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            ];
            for f in 0..m.num_facets() as u32 {
                if m.facet_length(f) < 3.0 * h {
                    for p in m.facet_nodes(f).map(|n| c[n as usize]) {
                        bb = [
                            bb[0].min(p[0]),
                            bb[1].max(p[0]),
                            bb[2].min(p[1]),
                            bb[3].max(p[1]),
                        ];
                    }
                }
            }
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(bb[0], bb[2]), (bb[1], bb[3])],
                    BLUE.mix(0.6).filled(),
                )))
                .unwrap();
        }
        for f in 0..m.num_facets() as u32 {
            let [a, b] = m.facet_nodes(f).map(|n| c[n as usize]);
            if !(inside(a) || inside(b)) || (whole && m.facet_length(f) < 3.0 * h) {
                continue;
            }
            let on_line = m.facet_set("crack_line").unwrap().binary_search(&f).is_ok();
            let style = if on_line {
                RED.stroke_width(2)
            } else {
                BLUE.mix(0.6).stroke_width(1)
            };
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(a[0], a[1]), (b[0], b[1])],
                    style,
                )))
                .unwrap();
        }
    }
    root.present().unwrap();
}

fn main() {
    std::fs::create_dir_all("docs/img").unwrap();
    draw_graded();
    // Structured: notch (cut) from the left boundary, cohesive crack beyond.
    let mut m = StructuredRectangle {
        width: 8.0,
        height: 4.0,
        h_fine: 0.25,
        fine_half_length: 2.0,
        fine_half_height: 0.5,
        grading: 1.4,
    }
    .build()
    .unwrap();
    let line = sorted_line(&m);
    let k = line.len();
    m.cut_facets(&line[..k / 4]).unwrap();
    m.insert_cohesives(&line[k / 4..k / 2 + 3]).unwrap();
    let cr = m.cracks();
    println!(
        "structured: {} elements, {} cracks, {} facets, ends {:?}",
        m.num_elements(),
        cr.len(),
        cr[0].facets.len(),
        cr[0].ends
    );
    draw(
        &m,
        "docs/img/topo-structured-crack.svg",
        "Graded structured mesh: pre-notch (black, cut) + cohesive crack (red); tip in green",
        [-4.0, 4.0, -2.0, 2.0],
        0.25,
    );

    // Random mesh: an interior path with a branch.
    let mut m = RandomRectangle {
        width: 4.0,
        height: 2.0,
        h: 0.18,
        jitter: 0.3,
        seed: 11,
        crack_line: false,
    }
    .build()
    .unwrap();
    let c = m.coordinates().to_vec();
    let nearest = |p: [f64; 2], m: &Mesh| {
        (0..m.num_nodes() as u32)
            .min_by(|&a, &b| {
                let d =
                    |n: u32| (c[n as usize][0] - p[0]).powi(2) + (c[n as usize][1] - p[1]).powi(2);
                d(a).total_cmp(&d(b))
            })
            .unwrap()
    };
    // Greedy walk towards a target through interior facets.
    let walk = |m: &Mesh, from: [f64; 2], to: [f64; 2]| {
        let mut v = nearest(from, m);
        let goal = nearest(to, m);
        let mut out = Vec::new();
        while v != goal {
            let d =
                |n: u32| (c[n as usize][0] - to[0]).powi(2) + (c[n as usize][1] - to[1]).powi(2);
            let (f, w) = m
                .facets_around_node(v)
                .into_iter()
                .map(|f| {
                    let [a, b] = m.facet_nodes(f);
                    (
                        f,
                        if m.node_origin(a) == v {
                            m.node_origin(b)
                        } else {
                            m.node_origin(a)
                        },
                    )
                })
                .min_by(|x, y| d(x.1).total_cmp(&d(y.1)))
                .unwrap();
            if d(w) >= d(v) {
                break;
            }
            out.push(f);
            v = w;
        }
        out
    };
    let main_path = walk(&m, [-1.2, -0.3], [1.2, 0.3]);
    let branch = walk(&m, [0.0, 0.0], [0.5, 0.7]);
    let mut all = main_path.clone();
    all.extend(branch.iter().filter(|f| !main_path.contains(f)));
    for &f in &all {
        m.insert_cohesive(f).unwrap();
    }
    let cr = m.cracks();
    println!(
        "random: {} elements, {} branches, tips {:?}",
        m.num_elements(),
        cr.len(),
        cr.iter().map(|c| c.tips.len()).collect::<Vec<_>>()
    );
    draw(
        &m,
        "docs/img/topo-random-crack.svg",
        "Delaunay mesh: branched cohesive crack (faces pulled apart for display); tips in green",
        [-2.0, 2.0, -1.0, 1.0],
        0.3,
    );
}
