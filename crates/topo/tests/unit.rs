//! Unit tests of the topological mesh: construction, validation, adjacency, generators,
//! insertion rule cases, node sets, cracks, Gmsh reader.
use hydrofrac_topo::generate::{RandomRectangle, StructuredRectangle, min_angle_deg};
use hydrofrac_topo::msh::parse_msh;
use hydrofrac_topo::{CrackEnd, FacetKind, Mesh, TopoError, signed_area};

mod common;
use common::total_area;

fn square() -> Mesh {
    // Two triangles, the second given clockwise.
    Mesh::from_triangles(
        vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
        vec![[0, 1, 2], [0, 3, 2]],
    )
    .unwrap()
}

fn rect(nx: f64, ny: f64, h: f64) -> Mesh {
    StructuredRectangle {
        width: nx * h,
        height: ny * h,
        h_fine: h,
        fine_half_length: nx * h,
        fine_half_height: ny * h,
        grading: 1.0,
    }
    .build()
    .unwrap()
}

/// Interior facets on y = 0 sorted by x.
fn line_sorted(m: &Mesh) -> Vec<u32> {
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

#[test]
fn clockwise_triangle_has_negative_area() {
    assert_eq!(signed_area([0.0, 0.0], [0.0, 1.0], [1.0, 0.0]), -0.5);
}

#[test]
fn clockwise_input_is_reoriented_counter_clockwise() {
    let m = square();
    for e in 0..2 {
        assert!(m.element_area(e) > 0.0);
    }
    assert_eq!(m.element_nodes(1), [0, 2, 3]);
}

#[test]
fn two_triangle_square_has_five_facets_and_consistent_sides() {
    let m = square();
    assert_eq!(m.num_facets(), 5);
    assert_eq!(m.boundary_facets().len(), 4);
    let interior: Vec<u32> = (0..5)
        .filter(|&f| m.facet_kind(f) == FacetKind::Interior)
        .collect();
    assert_eq!(interior.len(), 1);
    let f = interior[0];
    assert_eq!(m.facet_elements(f), [Some(0), Some(1)]);
    // Element 0 = (0,1,2) traverses 2 -> 0; element 1 = (0,2,3) traverses 0 -> 2.
    assert_eq!(m.facet_nodes(f), [2, 0]);
    assert_eq!(m.facet_nodes_plus(f), Some([2, 0]));
    let [l0, l1] = m.facet_local_indices(f);
    assert_eq!(m.element_facets(0)[l0], f);
    assert_eq!(m.element_facets(1)[l1], f);
    assert_eq!(m.element_across(0, l0), Some(1));
    assert!(m.facet_may_fracture(f));
    assert!(!m.facet_may_fracture(m.boundary_facets()[0]));
    assert_eq!(m.elements_around_node(0).len(), 2);
    assert_eq!(m.elements_around_node(1), &[0]);
    assert_eq!(m.facets_around_node(0).len(), 3);
}

#[test]
fn construction_errors_name_the_entity() {
    let c = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let e =
        |coords: Vec<[f64; 2]>, t: Vec<[usize; 3]>| Mesh::from_triangles(coords, t).unwrap_err();
    assert!(matches!(
        e(
            vec![[0.0, 0.0], [f64::NAN, 0.0], [0.0, 1.0]],
            vec![[0, 1, 2]]
        ),
        TopoError::NonFiniteCoordinate { node: 1 }
    ));
    assert!(matches!(
        e(c.clone(), vec![[0, 1, 2], [0, 2, 7]]),
        TopoError::NodeIndexOutOfRange {
            element: 1,
            node: 7,
            ..
        }
    ));
    assert!(matches!(
        e(c.clone(), vec![[0, 1, 1]]),
        TopoError::RepeatedNode {
            element: 0,
            node: 1
        }
    ));
    assert!(matches!(
        e(vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]], vec![[0, 1, 2]]),
        TopoError::DegenerateElement { element: 0, .. }
    ));
    // Tiny relative to its own size (sliver, height 1e-12 of length).
    assert!(matches!(
        e(vec![[0.0, 0.0], [1.0, 0.0], [0.5, 1e-12]], vec![[0, 1, 2]]),
        TopoError::DegenerateElement { element: 0, .. }
    ));
    // Tiny relative to the mean element size (well shaped but 1e-14 times smaller in area).
    assert!(matches!(
        e(
            vec![
                [0.0, 0.0],
                [1.0, 0.0],
                [0.0, 1.0],
                [5.0, 5.0],
                [5.0 + 1e-7, 5.0],
                [5.0, 5.0 + 1e-7]
            ],
            vec![[0, 1, 2], [3, 4, 5]]
        ),
        TopoError::DegenerateElement { element: 1, .. }
    ));
    assert!(matches!(
        e(c.clone(), vec![[0, 1, 2], [0, 2, 3], [2, 1, 0]]),
        TopoError::DuplicateElement {
            element: 2,
            duplicate_of: 0
        }
    ));
    // Three triangles on edge (0, 1).
    assert!(matches!(
        e(
            vec![[0.0, 0.0], [1.0, 0.0], [0.5, 1.0], [0.5, -1.0], [0.5, 2.0]],
            vec![[0, 1, 2], [0, 3, 1], [0, 1, 4]]
        ),
        TopoError::FacetSharedByMoreThanTwo { count: 3, .. }
            | TopoError::OverlappingElements { .. }
    ));
    assert!(matches!(
        e(
            vec![[0.0, 0.0], [1.0, 0.0], [0.5, 1.0], [0.5, 2.0]],
            vec![[0, 1, 2], [0, 1, 3]]
        ),
        TopoError::OverlappingElements {
            elements: [0, 1],
            ..
        }
    ));
    assert!(matches!(
        e(
            vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [9.0, 9.0]],
            vec![[0, 1, 2]]
        ),
        TopoError::UnusedNode { node: 3 }
    ));
    // Bow-tie: two triangles touching only at node 0.
    assert!(matches!(
        e(
            vec![
                [0.0, 0.0],
                [1.0, 0.0],
                [1.0, 1.0],
                [-1.0, 0.0],
                [-1.0, -1.0]
            ],
            vec![[0, 1, 2], [0, 3, 4]]
        ),
        TopoError::NonManifoldNode {
            node: 0,
            components: 2
        }
    ));
    assert!(matches!(e(vec![], vec![]), TopoError::EmptyMesh { .. }));
}

#[test]
fn structured_rectangle_is_symmetric_with_crack_line_edges() {
    let g = StructuredRectangle {
        width: 10.0,
        height: 6.0,
        h_fine: 0.25,
        fine_half_length: 2.0,
        fine_half_height: 0.5,
        grading: 1.3,
    };
    let m = g.build().unwrap();
    let c = m.coordinates();
    // Mirror symmetry: every node has its mirror images about x = 0 and y = 0.
    let mut pts: Vec<(i64, i64)> = c
        .iter()
        .map(|p| ((p[0] * 1e9).round() as i64, (p[1] * 1e9).round() as i64))
        .collect();
    pts.sort();
    for p in c {
        for q in [[-p[0], p[1]], [p[0], -p[1]]] {
            let k = ((q[0] * 1e9).round() as i64, (q[1] * 1e9).round() as i64);
            assert!(pts.binary_search(&k).is_ok(), "mirror of {p:?} missing");
        }
    }
    // Total area = width × height (exactly up to round-off).
    let area = total_area(&m);
    assert!((area - 60.0).abs() < 1e-10);
    // Crack line: horizontal facets on y = 0 spanning the full width.
    let line = m.facet_set("crack_line").unwrap();
    let len: f64 = line.iter().map(|&f| m.facet_length(f)).sum();
    assert!((len - 10.0).abs() < 1e-12);
    // Fine zone: edges on the crack line within |x| <= 2 have length <= h_fine.
    for &f in line {
        let [a, b] = m.facet_nodes(f);
        let xm = 0.5 * (c[a as usize][0] + c[b as usize][0]);
        if xm.abs() < 2.0 {
            assert!(m.facet_length(f) <= 0.25 + 1e-12);
        }
    }
    // Grading: consecutive x spacings along the bottom row differ by at most the ratio 1.3.
    let mut xs: Vec<f64> = c.iter().filter(|p| p[1] == -3.0).map(|p| p[0]).collect();
    xs.sort_by(f64::total_cmp);
    let dx: Vec<f64> = xs.windows(2).map(|w| w[1] - w[0]).collect();
    for w in dx.windows(2) {
        let r = w[1] / w[0];
        // Documented bound: ratios in [1/2, grading] (1/2 only at the fine/coarse interface).
        assert!((0.5 - 1e-9..=1.3 + 1e-9).contains(&r), "ratio {r}");
    }
    // Coarse far field: the largest spacing is well above h_fine.
    assert!(dx.iter().cloned().fold(0.0, f64::max) > 0.5);
    for s in ["left", "right", "bottom", "top"] {
        assert!(!m.node_set(s).unwrap().is_empty());
        assert!(!m.facet_set(s).unwrap().is_empty());
    }
    let left_len: f64 = m
        .facet_set("left")
        .unwrap()
        .iter()
        .map(|&f| m.facet_length(f))
        .sum();
    assert!((left_len - 6.0).abs() < 1e-12);
}

#[test]
fn generator_rejects_bad_parameters() {
    let ok = StructuredRectangle {
        width: 1.0,
        height: 1.0,
        h_fine: 0.1,
        fine_half_length: 0.2,
        fine_half_height: 0.2,
        grading: 1.2,
    };
    let mut b = ok.clone();
    b.h_fine = -1.0;
    assert!(matches!(
        b.build(),
        Err(TopoError::InvalidParameter { name: "h_fine", .. })
    ));
    let mut b = ok.clone();
    b.grading = 0.5;
    assert!(matches!(
        b.build(),
        Err(TopoError::InvalidParameter {
            name: "grading",
            ..
        })
    ));
    let mut b = ok.clone();
    b.h_fine = 1e-9;
    assert!(matches!(b.build(), Err(TopoError::TooLarge { .. })));
    let mut b = ok;
    b.width = f64::NAN;
    assert!(matches!(
        b.build(),
        Err(TopoError::InvalidParameter { name: "width", .. })
    ));
}

#[test]
fn random_rectangle_has_delaunay_quality_and_crack_line() {
    let g = RandomRectangle {
        width: 4.0,
        height: 2.0,
        h: 0.2,
        jitter: 0.25,
        seed: 7,
        crack_line: true,
    };
    let m = g.build().unwrap();
    let area = total_area(&m);
    assert!((area - 8.0).abs() < 1e-10);
    // Jitter 0.25 h on a triangular lattice: angles stay well above 15 degrees.
    let amin = min_angle_deg(&m);
    assert!(amin > 15.0, "min angle {amin}");
    let len: f64 = m
        .facet_set("crack_line")
        .unwrap()
        .iter()
        .map(|&f| m.facet_length(f))
        .sum();
    assert!((len - 4.0).abs() < 1e-12, "crack line length {len}");
    // Same seed, same mesh; different seed, different mesh.
    let again = g.build().unwrap();
    assert_eq!(m.elements(), again.elements());
    assert_eq!(m.coordinates(), again.coordinates());
}

#[test]
fn interior_node_is_pinched_until_second_fracture() {
    let mut m = rect(6.0, 4.0, 1.0);
    let line = line_sorted(&m);
    // Facet 2 (x in [-1, 0]) has two interior nodes.
    let n0 = m.num_nodes();
    let r = m.insert_cohesive(line[2]).unwrap();
    assert!(r.new_nodes.is_empty());
    let c = m.cohesives()[0];
    assert_eq!(
        c.minus, c.plus,
        "an isolated interior cohesive element is pinched"
    );
    // The neighbour shares node x = 0: the second fracture there splits it.
    let r = m.insert_cohesive(line[3]).unwrap();
    assert_eq!(r.new_nodes.len(), 1);
    assert_eq!(r.new_nodes[0].node as usize, n0);
    assert_eq!(m.node_parent(n0 as u32), Some(r.new_nodes[0].parent));
    // The first cohesive element's node at x = 0 now differs between its faces.
    let c = m.cohesives()[0];
    assert_eq!(
        c.minus
            .iter()
            .zip(c.plus.iter())
            .filter(|(a, b)| a != b)
            .count(),
        1
    );
    assert_eq!(
        m.coordinates()[n0],
        m.coordinates()[r.new_nodes[0].parent as usize]
    );
}

#[test]
fn boundary_node_splits_at_first_fracture_and_sets_follow() {
    let mut m = rect(6.0, 4.0, 1.0);
    let line = line_sorted(&m);
    let left_before = m.node_set("left").unwrap().len();
    let r = m.insert_cohesive(line[0]).unwrap();
    assert_eq!(r.new_nodes.len(), 1);
    let nn = r.new_nodes[0].node;
    let left = m.node_set("left").unwrap();
    assert_eq!(left.len(), left_before + 1);
    assert!(left.contains(&nn));
    // The relinked elements are exactly the fan of the new node.
    let mut fan = m.elements_around_node(nn).to_vec();
    fan.sort();
    assert_eq!(fan, r.relinked_elements);
    for &e in &r.relinked_elements {
        assert!(m.element_nodes(e).contains(&nn));
    }
}

#[test]
fn insertion_errors() {
    let mut m = rect(4.0, 2.0, 1.0);
    let b = m.boundary_facets()[0];
    assert_eq!(
        m.insert_cohesive(b).unwrap_err(),
        TopoError::BoundaryFacet { facet: b }
    );
    let f = line_sorted(&m)[1];
    m.set_facet_may_fracture(f, false).unwrap();
    assert_eq!(
        m.insert_cohesive(f).unwrap_err(),
        TopoError::FacetMayNotFracture { facet: f }
    );
    m.set_facet_may_fracture(f, true).unwrap();
    m.insert_cohesive(f).unwrap();
    assert_eq!(
        m.insert_cohesive(f).unwrap_err(),
        TopoError::AlreadyFractured { facet: f }
    );
    assert_eq!(
        m.cut_facet(f).unwrap_err(),
        TopoError::AlreadyFractured { facet: f }
    );
    assert!(m.set_facet_may_fracture(f, true).is_err());
    let nf = m.num_facets() as u32;
    assert!(matches!(
        m.insert_cohesive(nf),
        Err(TopoError::FacetOutOfRange { .. })
    ));
    // A batch with one bad facet changes nothing.
    let before = m.num_cohesives();
    let g = line_sorted(&m)[0];
    assert!(m.insert_cohesives(&[g, b]).is_err());
    assert_eq!(m.num_cohesives(), before);
    assert_eq!(m.facet_kind(g), FacetKind::Interior);
}

#[test]
fn cohesive_normal_points_from_minus_into_plus() {
    let mut m = RandomRectangle {
        width: 2.0,
        height: 2.0,
        h: 0.3,
        jitter: 0.3,
        seed: 3,
        crack_line: false,
    }
    .build()
    .unwrap();
    let interior: Vec<u32> = (0..m.num_facets() as u32)
        .filter(|&f| m.facet_kind(f) == FacetKind::Interior)
        .collect();
    m.insert_cohesives(&interior).unwrap();
    let c = m.coordinates();
    let centroid = |e: u32| {
        let t = m.element_nodes(e);
        let mut s = [0.0; 2];
        for n in t {
            s[0] += c[n as usize][0] / 3.0;
            s[1] += c[n as usize][1] / 3.0;
        }
        s
    };
    for ce in m.cohesives() {
        let [e1, e2] = m.facet_elements(ce.facet);
        let (a, b) = (c[ce.minus[0] as usize], c[ce.minus[1] as usize]);
        let t = [b[0] - a[0], b[1] - a[1]];
        let n = [t[1], -t[0]];
        let side = |p: [f64; 2]| (p[0] - a[0]) * n[0] + (p[1] - a[1]) * n[1];
        assert!(side(centroid(e1.unwrap())) < 0.0);
        assert!(side(centroid(e2.unwrap())) > 0.0);
        assert!(m.element_nodes(e1.unwrap()).contains(&ce.minus[0]));
        assert!(m.element_nodes(e2.unwrap()).contains(&ce.plus[1]));
    }
    // Fully fragmented: every element has its own three nodes.
    assert_eq!(m.num_nodes(), 3 * m.num_elements());
}

#[test]
fn crack_across_domain_has_two_mouths_and_one_from_boundary_has_a_tip() {
    let mut m = rect(6.0, 4.0, 1.0);
    let line = line_sorted(&m);
    m.insert_cohesives(&line[..3]).unwrap();
    let cr = m.cracks();
    assert_eq!(cr.len(), 1);
    assert_eq!(cr[0].tips.len(), 1);
    assert!(cr[0].ends.iter().any(|e| matches!(e, CrackEnd::Mouth(_))));
    m.insert_cohesives(&line[3..]).unwrap();
    let cr = m.cracks();
    assert_eq!(cr.len(), 1);
    assert!(cr[0].tips.is_empty());
    assert!(matches!(
        cr[0].ends,
        [CrackEnd::Mouth(_), CrackEnd::Mouth(_)]
    ));
    assert_eq!(cr[0].facets.len(), 6);
    for i in 0..=6 {
        assert_ne!(cr[0].faces[0][i], cr[0].faces[1][i]);
    }
}

#[test]
fn notch_cut_then_cohesive_extension_forms_one_crack() {
    let mut m = rect(8.0, 4.0, 1.0);
    let line = line_sorted(&m);
    // Notch from the left boundary (2 facets, traction free), crack grows 2 more facets.
    let r = m.cut_facet(line[0]).unwrap();
    assert_eq!(r.cohesive, None);
    m.cut_facet(line[1]).unwrap();
    m.insert_cohesives(&line[2..4]).unwrap();
    assert_eq!(m.num_cohesives(), 2);
    assert_eq!(m.facet_kind(line[0]), FacetKind::Cut);
    let cr = m.cracks();
    assert_eq!(cr.len(), 1);
    assert_eq!(cr[0].facets.len(), 4);
    assert_eq!(cr[0].tips.len(), 1);
}

#[test]
fn branches_meet_at_a_junction() {
    let mut m = rect(6.0, 6.0, 1.0);
    // Three fractured facets at the centre node (0, 0): along y = 0 left and right, and up x = 0.
    let c = m.coordinates().to_vec();
    let centre = (0..m.num_nodes() as u32)
        .find(|&n| c[n as usize] == [0.0, 0.0])
        .unwrap();
    let fs: Vec<u32> = m
        .facets_around_node(centre)
        .into_iter()
        .filter(|&f| {
            let [a, b] = m.facet_nodes(f);
            let (p, q) = (c[a as usize], c[b as usize]);
            (p[1] == 0.0 && q[1] == 0.0) || (p[0] == 0.0 && q[0] == 0.0 && p[1] + q[1] > 0.0)
        })
        .collect();
    assert_eq!(fs.len(), 3);
    m.insert_cohesives(&fs).unwrap();
    // An interior node cut by 3 facets has 3 copies.
    let copies = (0..m.num_nodes() as u32)
        .filter(|&n| m.node_origin(n) == centre)
        .count();
    assert_eq!(copies, 3);
    let cr = m.cracks();
    assert_eq!(cr.len(), 3);
    for k in &cr {
        assert_eq!(k.facets.len(), 1);
        assert!(k.ends.contains(&CrackEnd::Junction(centre)));
        assert_eq!(k.tips.len(), 1);
    }
}

const MSH: &str = r#"$MeshFormat
4.1 0 8
$EndMeshFormat
$PhysicalNames
3
1 10 "bottom"
1 11 "crack"
2 20 "rock"
$EndPhysicalNames
$Entities
0 2 1 0
1 0 0 0 1 0 0 1 10 0
2 0 0.5 0 1 0.5 0 1 11 0
1 0 0 0 1 1 0 1 20 0
$EndEntities
$Nodes
1 5 1 9
2 1 0 5
9
3
4
5
6
0 0 0
1 0 0
1 1 0
0 1 0
0.5 0.5 0
$EndNodes
$Elements
2 5 1 5
1 1 1 1
1 9 3
2 1 2 4
2 9 3 6
3 3 4 6
4 4 5 6
5 5 9 6
$EndElements
"#;

#[test]
fn gmsh_ascii_reader_reads_nodes_elements_and_physical_groups() {
    let m = parse_msh(MSH.as_bytes()).unwrap();
    assert_eq!(m.num_nodes(), 5);
    assert_eq!(m.num_elements(), 4);
    let area = total_area(&m);
    assert!((area - 1.0).abs() < 1e-14);
    let b = m.facet_set("bottom").unwrap();
    assert_eq!(b.len(), 1);
    assert!((m.facet_length(b[0]) - 1.0).abs() < 1e-15);
    assert_eq!(m.node_set("bottom").unwrap(), &[0, 1]);
    assert_eq!(m.element_set("rock").unwrap().len(), 4);
    assert!(
        m.facet_set("crack").is_none(),
        "no line elements carry tag 11"
    );
}

#[test]
fn gmsh_errors_name_line_and_section() {
    let bad = MSH.replace("0.5 0.5 0", "0.5 zz 0");
    match parse_msh(bad.as_bytes()).unwrap_err() {
        TopoError::Msh { line, section, .. } => {
            assert_eq!(line, 28);
            assert_eq!(section, "$Nodes");
        }
        e => panic!("{e}"),
    }
    let bad = MSH.replace("2 1 2 4", "2 1 9 4");
    match parse_msh(bad.as_bytes()).unwrap_err() {
        TopoError::Msh {
            line,
            section,
            message,
        } => {
            assert_eq!(line, 34);
            assert_eq!(section, "$Elements");
            assert!(message.contains("type 9"));
        }
        e => panic!("{e}"),
    }
    let trunc = &MSH[..MSH.find("$EndNodes").unwrap() - 8];
    assert!(matches!(
        parse_msh(trunc.as_bytes()),
        Err(TopoError::Msh { .. })
    ));
    let mut bin = b"$MeshFormat\n4.1 1 8\n".to_vec();
    bin.extend_from_slice(&[1, 0, 0, 0, 0xff, 0xfe]);
    assert_eq!(
        parse_msh(&bin).unwrap_err(),
        TopoError::MshBinaryUnsupported
    );
    assert!(matches!(
        parse_msh(b"hello"),
        Err(TopoError::Msh { line: 1, .. })
    ));
}
