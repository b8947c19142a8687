//! Tests of the graded quadtree generator `GradedRectangle`: quality, exact geometry, mirror
//! symmetry, the crack line, grading, determinism, errors, and the KGD-scene size and speed.
use hydrofrac_topo::generate::{GradedRectangle, StructuredRectangle, min_angle_deg};
use hydrofrac_topo::{FacetKind, Mesh, TopoError};
use std::collections::HashSet;
use std::time::Instant;

mod common;
use common::total_area as area;

/// The KGD scene: 1 m × 1 m around a 0.24 m × 0.012 m fine zone, h = 1.12 mm.
fn kgd(grading: f64) -> GradedRectangle {
    GradedRectangle {
        width: 1.0,
        height: 1.0,
        h_fine: 1.12e-3,
        fine_half_length: 0.12,
        fine_half_height: 0.006,
        grading,
    }
}

fn small() -> GradedRectangle {
    GradedRectangle {
        width: 3.0,
        height: 2.0,
        h_fine: 0.05,
        fine_half_length: 0.4,
        fine_half_height: 0.1,
        grading: 1.3,
    }
}

/// Bit patterns of all node coordinates, for exact mirror look-ups.
fn node_keys(m: &Mesh) -> HashSet<(u64, u64)> {
    m.coordinates()
        .iter()
        .map(|p| ((p[0] + 0.0).to_bits(), (p[1] + 0.0).to_bits()))
        .collect()
}

fn longest_edge(m: &Mesh, e: u32) -> f64 {
    let p = m.element_nodes(e).map(|n| m.coordinates()[n as usize]);
    (0..3)
        .map(|k| {
            let (a, b) = (p[k], p[(k + 1) % 3]);
            ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
        })
        .fold(0.0, f64::max)
}

fn check_quality_area_symmetry(m: &Mesh, width: f64, height: f64) {
    // Quality: the bound of the construction is atan(0.6) = 30.96° (cell aspect ≤ 1/0.6 from
    // the outer stretch); the requirement is 20°.
    let a = min_angle_deg(m);
    assert!(a >= 30.9, "min angle {a}");
    // Area: the triangles tile the rectangle exactly; round-off of the sum of N terms of
    // size ~ area/N is ≲ N·eps relative; 1e-12 is well above that for N ≤ 1e5.
    let rel = (area(m) - width * height).abs() / (width * height);
    assert!(rel < 1e-12, "area error {rel}");
    // Mirror symmetry: every node has its mirror about y = 0 (and about x = 0), bit for bit
    // (coordinates are computed from |ξ| and then signed).
    let keys = node_keys(m);
    for p in m.coordinates() {
        // `+ 0.0` maps −0.0 to 0.0.
        let (x, y) = (p[0] + 0.0, p[1] + 0.0);
        assert!(keys.contains(&(x.to_bits(), (-y + 0.0).to_bits())), "{p:?}");
        assert!(keys.contains(&((-x + 0.0).to_bits(), y.to_bits())), "{p:?}");
    }
    // Element mirror symmetry: the mirror image of every triangle is a triangle (the diagonal
    // rule and the transition fans are symmetric, not only the nodes).
    let tri_key = |t: [[f64; 2]; 3]| {
        let mut k = t.map(|p| ((p[0] + 0.0).to_bits(), (p[1] + 0.0).to_bits()));
        k.sort_unstable();
        k
    };
    let tris: Vec<[[f64; 2]; 3]> = m
        .elements()
        .iter()
        .map(|t| t.map(|n| m.coordinates()[n as usize]))
        .collect();
    let set: HashSet<_> = tris.iter().map(|&t| tri_key(t)).collect();
    for t in &tris {
        assert!(set.contains(&tri_key(t.map(|p| [p[0], -p[1]]))), "{t:?}");
        assert!(set.contains(&tri_key(t.map(|p| [-p[0], p[1]]))), "{t:?}");
    }
    // The outer boundary is exactly the rectangle.
    for &f in m.boundary_facets().iter() {
        let [a, b] = m.facet_nodes(f).map(|n| m.coordinates()[n as usize]);
        let on = |p: [f64; 2]| p[0].abs() == 0.5 * width || p[1].abs() == 0.5 * height;
        assert!(on(a) && on(b));
    }
}

/// The crack line: facets on y = 0 covering exactly [−L, L], uniform spacing h ≤ h_fine.
fn check_crack_line(m: &Mesh, g: &GradedRectangle) {
    let set = m.facet_set("crack_line").unwrap();
    let n = (g.fine_half_length / g.h_fine).ceil() as usize;
    let h = g.fine_half_length / n as f64;
    assert_eq!(set.len(), 2 * n);
    let mut segs: Vec<[f64; 2]> = set
        .iter()
        .map(|&f| {
            assert_eq!(m.facet_kind(f), FacetKind::Interior);
            let [a, b] = m.facet_nodes(f).map(|k| m.coordinates()[k as usize]);
            assert!(a[1] == 0.0 && b[1] == 0.0);
            [a[0].min(b[0]), a[0].max(b[0])]
        })
        .collect();
    segs.sort_by(|a, b| a[0].total_cmp(&b[0]));
    assert_eq!(segs[0][0], -g.fine_half_length);
    assert_eq!(segs[2 * n - 1][1], g.fine_half_length);
    for w in segs.windows(2) {
        assert_eq!(w[0][1], w[1][0], "gap or overlap");
    }
    for s in &segs {
        // Node positions are L·(k/n): spacing h to a few ulps of L.
        assert!((s[1] - s[0] - h).abs() < 1e-12 * g.fine_half_length);
        assert!(s[1] - s[0] <= g.h_fine * (1.0 + 1e-12));
    }
    // No other facet on y = 0 lies inside the fine zone (the set is the whole line there).
    let on_line_inside = (0..m.num_facets() as u32)
        .filter(|&f| {
            let [a, b] = m.facet_nodes(f).map(|k| m.coordinates()[k as usize]);
            a[1] == 0.0
                && b[1] == 0.0
                && a[0].abs() <= g.fine_half_length
                && b[0].abs() <= g.fine_half_length
        })
        .count();
    assert_eq!(on_line_inside, 2 * n);
}

#[test]
fn graded_rectangle_small_has_quality_exact_area_mirror_symmetry_and_crack_line() {
    let g = small();
    let m = g.build().unwrap();
    check_quality_area_symmetry(&m, g.width, g.height);
    check_crack_line(&m, &g);
    for name in ["left", "right", "bottom", "top"] {
        assert!(!m.node_set(name).unwrap().is_empty());
        let len: f64 = m
            .facet_set(name)
            .unwrap()
            .iter()
            .map(|&f| m.facet_length(f))
            .sum();
        let want = if name == "left" || name == "right" {
            g.height
        } else {
            g.width
        };
        assert!((len - want).abs() < 1e-12 * want, "{name}: {len}");
    }
}

#[test]
fn graded_rectangle_kgd_scene_quality_size_and_speed() {
    // The 1 m KGD case; the default tier builds it (it is fast), timing in release.
    for grading in [2.0, 1.3] {
        let g = kgd(grading);
        let t = Instant::now();
        let m = g.build().unwrap();
        let secs = t.elapsed().as_secs_f64();
        check_quality_area_symmetry(&m, 1.0, 1.0);
        check_crack_line(&m, &g);
        let fine = 2 * 4 * 108 * 6; // fine-zone triangles: 2·(2·108)·(2·6)
        eprintln!(
            "GradedRectangle 1 m, grading {grading}: {} elements ({} in the fine zone), {} nodes, min angle {:.2}°, build {:.1} ms",
            m.num_elements(),
            fine,
            m.num_nodes(),
            min_angle_deg(&m),
            secs * 1e3
        );
        // O(fine zone + graded layers): for grading 2 the graded part is a 2:1 tree, a few
        // times the fine zone's perimeter in cells; 4× the fine-zone count bounds it. A
        // tensor grid of the same fine zone (StructuredRectangle, below) is far larger.
        if grading == 2.0 {
            assert!(m.num_elements() < 4 * fine, "{}", m.num_elements());
        }
        // "Well under a second" even in a debug build of the tests on a loaded machine.
        let limit = if cfg!(debug_assertions) { 5.0 } else { 0.5 };
        assert!(secs < limit, "build took {secs} s");
    }
    // The tensor grid on the same scene: slivers (the problem this generator solves).
    let s = StructuredRectangle {
        width: 1.0,
        height: 1.0,
        h_fine: 1.12e-3,
        fine_half_length: 0.12,
        fine_half_height: 0.006,
        grading: 1.3,
    }
    .build()
    .unwrap();
    assert!(min_angle_deg(&s) < 5.0);
}

#[test]
fn graded_rectangle_neighbours_differ_at_most_two_to_one() {
    // 2:1 balance: across every interior facet the longest edges of the two triangles differ
    // by at most a factor 2 (√2 from the transition fans on square cells, times the outer
    // stretch jump ≤ 1.25 at one root line: ≤ 1.77 < 2).
    for g in [small(), kgd(2.0)] {
        let m = g.build().unwrap();
        let mut worst = 1.0f64;
        for f in 0..m.num_facets() as u32 {
            if let [Some(a), Some(b)] = m.facet_elements(f) {
                let (la, lb) = (longest_edge(&m, a), longest_edge(&m, b));
                worst = worst.max(la.max(lb) / la.min(lb));
            }
        }
        assert!(worst <= 2.0, "neighbour size ratio {worst}");
    }
}

#[test]
fn graded_rectangle_sizes_follow_the_grading() {
    // Along y = 0 beyond the fine zone, facet lengths (cell sizes) never decrease, grow by at
    // most 2 per step (2:1), and the size of each cell is at most h·(1 + (g−1)·d/h)·1.25 with
    // d its distance from the fine zone (split criterion evaluated at the cell centre, ≤ 1.25
    // outer stretch). With g = 1.3 there are ≈ 1/(g−1) = 3.3 cells per level, so over the
    // graded band (22 h for `small`, 342 h for the KGD scene) the size field 1 + 0.3·d reaches
    // 7.6 h and 104 h: the last cells must be at least level 2 (4h) and level 6 (64h), times
    // the smallest stretch 0.75.
    for (g, coarsest) in [(small(), 3.0), (kgd(1.3), 48.0)] {
        let m = g.build().unwrap();
        let n = (g.fine_half_length / g.h_fine).ceil();
        let h = g.fine_half_length / n;
        let mut segs: Vec<[f64; 2]> = (0..m.num_facets() as u32)
            .filter_map(|f| {
                let [a, b] = m.facet_nodes(f).map(|k| m.coordinates()[k as usize]);
                (a[1] == 0.0 && b[1] == 0.0 && a[0].min(b[0]) >= g.fine_half_length)
                    .then(|| [a[0].min(b[0]), a[0].max(b[0])])
            })
            .collect();
        segs.sort_by(|a, b| a[0].total_cmp(&b[0]));
        assert_eq!(segs.last().unwrap()[1], 0.5 * g.width);
        let mut prev = h;
        for s in &segs {
            let len = s[1] - s[0];
            assert!(
                len >= prev * (1.0 - 1e-9) / 1.25 && len <= 2.0 * 1.25 * prev,
                "{len} after {prev}"
            );
            let d = s[0] + 0.5 * len - g.fine_half_length;
            assert!(
                len <= 1.25 * (h + (g.grading - 1.0) * d) + 1e-12,
                "{len} at {d}"
            );
            prev = len;
        }
        assert!(
            prev >= coarsest * h * (1.0 - 1e-9),
            "the mesh coarsens: last size {prev}"
        );
    }
}

#[test]
fn graded_rectangle_is_deterministic() {
    let a = small().build().unwrap();
    let b = small().build().unwrap();
    assert_eq!(a.coordinates(), b.coordinates());
    assert_eq!(a.elements(), b.elements());
    assert_eq!(a.facet_set("crack_line"), b.facet_set("crack_line"));
}

#[test]
fn graded_rectangle_rejects_bad_parameters() {
    let bad = |f: &dyn Fn(&mut GradedRectangle), name: &str| {
        let mut g = small();
        f(&mut g);
        match g.build() {
            Err(TopoError::InvalidParameter { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{name}: {other:?}"),
        }
    };
    bad(&|g| g.width = 0.0, "width");
    bad(&|g| g.height = f64::NAN, "height");
    bad(&|g| g.h_fine = -1.0, "h_fine");
    bad(&|g| g.fine_half_length = 0.0, "fine_half_length");
    bad(&|g| g.fine_half_length = 1.45, "fine_half_length");
    bad(&|g| g.fine_half_height = -0.1, "fine_half_height");
    bad(&|g| g.fine_half_height = 0.9, "fine_half_height");
    bad(&|g| g.grading = 0.9, "grading");
    bad(&|g| g.grading = f64::INFINITY, "grading");
    // Too many elements is a typed error, not an allocation failure.
    let mut g = small();
    g.h_fine = 1e-9;
    g.grading = 1.0;
    assert!(matches!(g.build(), Err(TopoError::TooLarge { .. })));
}
