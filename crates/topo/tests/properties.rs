//! Property tests (proptest) of cohesive insertion on random structured and unstructured meshes
//! with random insertion sequences. Every check is computed independently of the mesh's own
//! bookkeeping, from the connectivity as built and the set of fractured facets the test keeps.
use hydrofrac_topo::generate::{RandomRectangle, StructuredRectangle};
use hydrofrac_topo::{CrackEnd, FacetKind, Mesh};
use proptest::prelude::*;
use proptest::sample::Index;
use std::collections::{BTreeMap, BTreeSet, HashMap};

mod common;
use common::total_area;

/// A mesh description drawn by proptest.
#[derive(Clone, Debug)]
enum MeshSpec {
    Structured {
        nx: usize,
        ny: usize,
        grading: f64,
        fine: f64,
    },
    Random {
        seed: u64,
        h: f64,
        crack_line: bool,
    },
}

impl MeshSpec {
    fn build(&self) -> Mesh {
        match *self {
            MeshSpec::Structured {
                nx,
                ny,
                grading,
                fine,
            } => StructuredRectangle {
                width: nx as f64,
                height: ny as f64,
                h_fine: 0.5,
                fine_half_length: fine * nx as f64 * 0.5,
                fine_half_height: fine * ny as f64 * 0.5,
                grading,
            }
            .build()
            .unwrap(),
            MeshSpec::Random {
                seed,
                h,
                crack_line,
            } => RandomRectangle {
                width: 2.0,
                height: 1.5,
                h,
                jitter: 0.3,
                seed,
                crack_line,
            }
            .build()
            .unwrap(),
        }
    }
}

fn mesh_spec() -> impl Strategy<Value = MeshSpec> {
    prop_oneof![
        (2usize..6, 2usize..6, 1.0f64..1.6, 0.2f64..1.0).prop_map(|(nx, ny, grading, fine)| {
            MeshSpec::Structured {
                nx: 2 * nx,
                ny: 2 * ny,
                grading,
                fine,
            }
        }),
        (any::<u64>(), 0.2f64..0.4, any::<bool>()).prop_map(|(seed, h, crack_line)| {
            MeshSpec::Random {
                seed,
                h,
                crack_line,
            }
        }),
    ]
}

/// The mesh as built, kept by the test.
struct Reference {
    elems: Vec<[u32; 3]>,
    coords: Vec<[f64; 2]>,
    area: f64,
}

impl Reference {
    fn of(m: &Mesh) -> Self {
        let area = total_area(m);
        Reference {
            elems: m.elements().to_vec(),
            coords: m.coordinates().to_vec(),
            area,
        }
    }
}

fn key(a: u32, b: u32) -> (u32, u32) {
    (a.min(b), a.max(b))
}

/// Original node pair of facet `f` (via the original connectivity of its minus element).
fn orig_pair(r: &Reference, m: &Mesh, f: u32) -> (u32, u32) {
    let e = m.facet_elements(f)[0].unwrap() as usize;
    let k = m.facet_local_indices(f)[0];
    key(r.elems[e][k], r.elems[e][(k + 1) % 3])
}

struct Dsu(Vec<usize>);
impl Dsu {
    fn new(n: usize) -> Self {
        Dsu((0..n).collect())
    }
    fn find(&mut self, i: usize) -> usize {
        let mut i = i;
        while self.0[i] != i {
            self.0[i] = self.0[self.0[i]];
            i = self.0[i];
        }
        i
    }
    fn union(&mut self, a: usize, b: usize) {
        let (a, b) = (self.find(a), self.find(b));
        if a != b {
            self.0[a.max(b)] = a.min(b);
        }
    }
}

/// Brute force: for each original node, union-find over its elements (original connectivity)
/// linked by shared edges through the node that are not fractured; then the mesh must use one
/// distinct node id per component at that node, the same id within a component, and no others.
fn check_fan_components(r: &Reference, m: &Mesh, fractured: &BTreeSet<(u32, u32)>) {
    let mut around: Vec<Vec<usize>> = vec![Vec::new(); r.coords.len()];
    for (e, t) in r.elems.iter().enumerate() {
        for &n in t {
            around[n as usize].push(e);
        }
    }
    let mut expected_nodes = 0;
    for (o, fan) in around.iter().enumerate() {
        let mut dsu = Dsu::new(fan.len());
        for i in 0..fan.len() {
            for j in i + 1..fan.len() {
                let (ti, tj) = (r.elems[fan[i]], r.elems[fan[j]]);
                for &x in &ti {
                    if x != o as u32 && tj.contains(&x) && !fractured.contains(&key(o as u32, x)) {
                        dsu.union(i, j);
                    }
                }
            }
        }
        let mut comp_to_id: BTreeMap<usize, u32> = BTreeMap::new();
        let mut ids = BTreeSet::new();
        for (i, &e) in fan.iter().enumerate() {
            let k = r.elems[e].iter().position(|&x| x == o as u32).unwrap();
            let id = m.elements()[e][k];
            ids.insert(id);
            let c = dsu.find(i);
            let prev = *comp_to_id.entry(c).or_insert(id);
            assert_eq!(prev, id, "node {o}: one fan component uses two node ids");
            // Reference coordinates are preserved.
            assert_eq!(m.coordinates()[id as usize], r.coords[o]);
        }
        assert_eq!(
            ids.len(),
            comp_to_id.len(),
            "node {o}: copies != fan components (two components share a node id)"
        );
        expected_nodes += comp_to_id.len();
    }
    assert_eq!(m.num_nodes(), expected_nodes, "extra or missing nodes");
}

/// Area, facet sharing and cohesive face coincidence.
fn check_geometry(r: &Reference, m: &Mesh, fractured: &BTreeSet<(u32, u32)>) {
    let area = total_area(m);
    // Same coordinates, same triangles: equal up to summation round-off (1e-12 relative).
    assert!(
        (area - r.area).abs() <= 1e-12 * r.area,
        "area {area} vs {}",
        r.area
    );
    let mut edge_count: HashMap<(u32, u32), usize> = HashMap::new();
    for t in m.elements() {
        for k in 0..3 {
            *edge_count.entry(key(t[k], t[(k + 1) % 3])).or_default() += 1;
        }
    }
    let mut n_fractured = 0;
    for f in 0..m.num_facets() as u32 {
        let op = orig_pair(r, m, f);
        match m.facet_kind(f) {
            FacetKind::Interior => {
                assert!(!fractured.contains(&op));
                let [a, b] = m.facet_nodes(f);
                assert_eq!(
                    m.facet_nodes_plus(f),
                    Some([a, b]),
                    "facet {f}: nodes differ"
                );
                assert_eq!(
                    edge_count[&key(a, b)],
                    2,
                    "facet {f} not shared by exactly 2"
                );
            }
            FacetKind::Boundary => assert_eq!(m.facet_elements(f)[1], None),
            FacetKind::Cohesive(_) | FacetKind::Cut => {
                assert!(fractured.contains(&op));
                n_fractured += 1;
            }
        }
    }
    assert_eq!(n_fractured, fractured.len());
    for (i, c) in m.cohesives().iter().enumerate() {
        assert_eq!(m.facet_kind(c.facet), FacetKind::Cohesive(i as u32));
        let [e1, e2] = m.facet_elements(c.facet);
        let (t1, t2) = (m.element_nodes(e1.unwrap()), m.element_nodes(e2.unwrap()));
        let [l1, l2] = m.facet_local_indices(c.facet);
        assert_eq!(
            [t1[l1], t1[(l1 + 1) % 3]],
            c.minus,
            "minus face = minus bulk facet"
        );
        assert_eq!(
            [t2[(l2 + 1) % 3], t2[l2]],
            c.plus,
            "plus face = plus bulk facet"
        );
        let op = orig_pair(r, m, c.facet);
        for k in 0..2 {
            let (pm, pp) = (
                m.coordinates()[c.minus[k] as usize],
                m.coordinates()[c.plus[k] as usize],
            );
            assert_eq!(pm, pp, "faces coincide");
            assert!(pm == r.coords[op.0 as usize] || pm == r.coords[op.1 as usize]);
        }
    }
}

/// Checks the crack polylines against the cohesive/cut faces.
fn check_cracks(m: &Mesh) {
    let cracks = m.cracks();
    let mut seen = BTreeSet::new();
    let mut face_nodes = BTreeSet::new();
    for c in &cracks {
        let n = c.facets.len();
        assert!(n >= 1);
        assert_eq!(c.faces[0].len(), n + 1);
        assert_eq!(c.faces[1].len(), n + 1);
        assert!(
            c.face0_is_minus[0],
            "faces[0] is the minus side of facets[0]"
        );
        for (i, &f) in c.facets.iter().enumerate() {
            assert!(seen.insert(f), "facet in two cracks");
            let mn = m.facet_nodes(f);
            let pl = m.facet_nodes_plus(f).unwrap();
            let (s0, s1) = if c.face0_is_minus[i] {
                (mn, pl)
            } else {
                (pl, mn)
            };
            let a = [c.faces[0][i], c.faces[0][i + 1]];
            let b = [c.faces[1][i], c.faces[1][i + 1]];
            // The polylines run along each facet in one direction or the other.
            assert!(
                a == s0 || a == [s0[1], s0[0]],
                "face 0 = a side of facet {f}"
            );
            assert_eq!(a == s0, b == s1, "both faces use the same direction");
            assert!(b == s1 || b == [s1[1], s1[0]]);
            face_nodes.extend(a);
            face_nodes.extend(b);
        }
        for (k, end) in c.ends.iter().enumerate() {
            let i = if k == 0 { 0 } else { n };
            match end {
                CrackEnd::Tip(t) => {
                    assert_eq!(c.faces[0][i], *t);
                    assert_eq!(c.faces[1][i], *t);
                    assert!(!m.node_on_boundary(*t));
                }
                CrackEnd::Mouth(o) => assert!(m.node_on_boundary(*o)),
                CrackEnd::Closed => {
                    assert_eq!(c.faces[0][0], c.faces[0][n]);
                    assert_eq!(c.faces[1][0], c.faces[1][n]);
                }
                CrackEnd::Junction(_) => {}
            }
        }
        let tips: Vec<u32> = c
            .ends
            .iter()
            .filter_map(|e| {
                if let CrackEnd::Tip(t) = e {
                    Some(*t)
                } else {
                    None
                }
            })
            .collect();
        assert_eq!(tips, c.tips);
    }
    let all: BTreeSet<u32> = m.fractured_facets().iter().copied().collect();
    assert_eq!(seen, all, "cracks cover exactly the fractured facets");
    // The faces' nodes are exactly the nodes of the fractured facets' two sides.
    let mut sides = BTreeSet::new();
    for &f in &all {
        sides.extend(m.facet_nodes(f));
        sides.extend(m.facet_nodes_plus(f).unwrap());
    }
    assert_eq!(face_nodes, sides);
}

fn interior(m: &Mesh) -> Vec<u32> {
    (0..m.num_facets() as u32)
        .filter(|&f| m.facet_kind(f) == FacetKind::Interior)
        .collect()
}

/// Picks distinct facets from `pool` by proptest indices.
fn pick(pool: &[u32], idx: &[Index]) -> Vec<u32> {
    let mut out = Vec::new();
    let mut avail = pool.to_vec();
    for i in idx {
        if avail.is_empty() {
            break;
        }
        out.push(avail.swap_remove(i.index(avail.len())));
    }
    out
}

/// Canonical form of the topology up to node numbering: every node is named by its original
/// node and the smallest element that uses it.
/// A node named by (original node, smallest element using it).
type Name = (u32, u32);

fn canonical(r: &Reference, m: &Mesh) -> (Vec<[Name; 3]>, BTreeMap<u32, [Name; 4]>) {
    let mut first: HashMap<u32, u32> = HashMap::new();
    for (e, t) in m.elements().iter().enumerate() {
        for &n in t {
            first.entry(n).or_insert(e as u32);
        }
    }
    let name = |e: usize, k: usize| (r.elems[e][k], first[&m.elements()[e][k]]);
    let elems = (0..m.num_elements())
        .map(|e| [name(e, 0), name(e, 1), name(e, 2)])
        .collect();
    let nm = |n: u32| {
        let e = first[&n] as usize;
        let k = m.elements()[e].iter().position(|&x| x == n).unwrap();
        name(e, k)
    };
    let coh = m
        .cohesives()
        .iter()
        .map(|c| {
            (
                c.facet,
                [nm(c.minus[0]), nm(c.minus[1]), nm(c.plus[0]), nm(c.plus[1])],
            )
        })
        .collect();
    (elems, coh)
}

/// Self-avoiding walk of interior facets through interior original nodes only.
fn interior_path(m: &Mesh, start: Index, steps: &[Index]) -> Vec<u32> {
    let inner: Vec<u32> = (0..m.num_nodes() as u32)
        .filter(|&n| !m.node_on_boundary(n))
        .collect();
    if inner.is_empty() {
        return Vec::new();
    }
    let mut v = inner[start.index(inner.len())];
    let mut visited = BTreeSet::from([v]);
    let mut path = Vec::new();
    for s in steps {
        let cand: Vec<(u32, u32)> = m
            .facets_around_node(v)
            .into_iter()
            .filter(|&f| m.facet_kind(f) == FacetKind::Interior)
            .filter_map(|f| {
                let [a, b] = m.facet_nodes(f);
                let w = if a == v { b } else { a };
                (!m.node_on_boundary(w) && !visited.contains(&w)).then_some((f, w))
            })
            .collect();
        if cand.is_empty() {
            break;
        }
        let (f, w) = cand[s.index(cand.len())];
        path.push(f);
        visited.insert(w);
        v = w;
    }
    path
}

proptest! {
    #![proptest_config(ProptestConfig { cases: if cfg!(feature = "slow-tests") { 4000 } else { 128 }, ..ProptestConfig::default() })]

    /// Random insertion and cut sequences: node copies = brute-force fan components, area
    /// conserved, facets shared correctly, cohesive faces coincide, cracks consistent.
    #[test]
    fn duplicate_count_equals_fan_components(
        spec in mesh_spec(),
        idx in prop::collection::vec(any::<Index>(), 0..80),
        cuts in prop::collection::vec(any::<bool>(), 80),
    ) {
        let mut m = spec.build();
        let r = Reference::of(&m);
        let seq = pick(&interior(&m), &idx);
        let mut fractured = BTreeSet::new();
        for (i, &f) in seq.iter().enumerate() {
            fractured.insert(orig_pair(&r, &m, f));
            let n_before = m.num_nodes();
            let rec = if cuts[i] { m.cut_facet(f).unwrap() } else { m.insert_cohesive(f).unwrap() };
            // New nodes are appended, parents are older nodes at the same place.
            for (j, nn) in rec.new_nodes.iter().enumerate() {
                prop_assert_eq!(nn.node as usize, n_before + j);
                prop_assert!((nn.parent as usize) < n_before + j);
                prop_assert_eq!(m.coordinates()[nn.node as usize], m.coordinates()[nn.parent as usize]);
            }
            if i % 7 == 0 || i + 1 == seq.len() {
                check_fan_components(&r, &m, &fractured);
                check_geometry(&r, &m, &fractured);
                check_cracks(&m);
            }
        }
        check_fan_components(&r, &m, &fractured);
        check_geometry(&r, &m, &fractured);
        check_cracks(&m);
    }

    /// Same facet set in any order gives the same topology up to node numbering; the same order
    /// gives identical numbering; the batch call is independent of the input order.
    #[test]
    fn insertion_order_independence(
        spec in mesh_spec(),
        idx in prop::collection::vec(any::<Index>(), 1..60),
        perm in prop::collection::vec(any::<Index>(), 60),
    ) {
        let base = spec.build();
        let r = Reference::of(&base);
        let set = pick(&interior(&base), &idx);
        let shuffled = pick(&set, &perm);
        prop_assert_eq!(shuffled.len(), set.len());
        let run = |order: &[u32]| {
            let mut m = base.clone();
            for &f in order { m.insert_cohesive(f).unwrap(); }
            m
        };
        let (a, b, a2) = (run(&set), run(&shuffled), run(&set));
        prop_assert_eq!(a.num_nodes(), b.num_nodes());
        prop_assert_eq!(canonical(&r, &a), canonical(&r, &b));
        prop_assert_eq!(a.elements(), a2.elements());
        prop_assert_eq!(a.cohesives(), a2.cohesives());
        let mut c = base.clone();
        let mut d = base.clone();
        let rc = c.insert_cohesives(&set).unwrap();
        let rd = d.insert_cohesives(&shuffled).unwrap();
        prop_assert_eq!(rc, rd);
        prop_assert_eq!(c.elements(), d.elements());
        prop_assert_eq!(c.cohesives(), d.cohesives());
        prop_assert_eq!(canonical(&r, &c), canonical(&r, &a));
    }

    /// A crack along the whole line y = 0 splits the mesh into exactly two node-disjoint parts;
    /// further random fractures never reconnect them.
    #[test]
    fn crack_across_domain_separates_two_components(
        nx in 2usize..8, ny in 1usize..5, seed in any::<u64>(), structured in any::<bool>(),
        idx in prop::collection::vec(any::<Index>(), 0..30),
    ) {
        let spec = if structured {
            MeshSpec::Structured { nx: 2 * nx, ny: 2 * ny, grading: 1.3, fine: 0.5 }
        } else {
            MeshSpec::Random { seed, h: 0.25, crack_line: true }
        };
        let mut m = spec.build();
        let r = Reference::of(&m);
        let line: Vec<u32> = m.facet_set("crack_line").unwrap().iter().copied()
            .filter(|&f| m.facet_kind(f) == FacetKind::Interior).collect();
        m.insert_cohesives(&line).unwrap();
        let comps = node_components(&m);
        prop_assert_eq!(comps, 2);
        let extra = pick(&interior(&m), &idx);
        m.insert_cohesives(&extra).unwrap();
        let (mut up, mut down) = (BTreeSet::new(), BTreeSet::new());
        for (e, t) in m.elements().iter().enumerate() {
            let yc: f64 = r.elems[e].iter().map(|&n| r.coords[n as usize][1]).sum::<f64>();
            let s = if yc > 0.0 { &mut up } else { &mut down };
            s.extend(t.iter().copied());
        }
        prop_assert!(up.is_disjoint(&down), "a node is used on both sides of the crack");
    }

    /// Random insertion sequences along a self-avoiding interior path: after every insertion
    /// each crack's faces are connected, ordered tip to tip and made of exactly the cohesive
    /// faces' nodes; once the whole path is in, it is one crack in path order with two tips.
    #[test]
    fn crack_polylines_follow_the_path(
        spec in mesh_spec(),
        start in any::<Index>(),
        steps in prop::collection::vec(any::<Index>(), 1..25),
        perm in prop::collection::vec(any::<Index>(), 25),
    ) {
        let mut m = spec.build();
        let path = interior_path(&m, start, &steps);
        prop_assume!(!path.is_empty());
        let order = pick(&path, &perm);
        for &f in &order {
            m.insert_cohesive(f).unwrap();
            check_cracks(&m);
        }
        let cr = m.cracks();
        prop_assert_eq!(cr.len(), 1);
        let c = &cr[0];
        let mut rev = path.clone();
        rev.reverse();
        prop_assert!(c.facets == path || c.facets == rev);
        prop_assert_eq!(c.tips.len(), 2);
        // Interior faces are split apart, ends are pinched.
        let n = c.facets.len();
        for i in 1..n {
            prop_assert_ne!(c.faces[0][i], c.faces[1][i]);
        }
    }
}

/// Number of connected components of the element graph where elements sharing any node id are
/// linked (brute force union-find).
fn node_components(m: &Mesh) -> usize {
    let mut owner: HashMap<u32, usize> = HashMap::new();
    let mut dsu = Dsu::new(m.num_elements());
    for (e, t) in m.elements().iter().enumerate() {
        for &n in t {
            if let Some(&o) = owner.get(&n) {
                dsu.union(o, e);
            } else {
                owner.insert(n, e);
            }
        }
    }
    let roots: BTreeSet<usize> = (0..m.num_elements()).map(|e| dsu.find(e)).collect();
    roots.len()
}
