//! Gmsh MSH 4.1 reader (ASCII) for 2D triangle meshes.
//!
//! Reads `$MeshFormat`, `$PhysicalNames`, `$Entities`, `$Nodes` and `$Elements`; other sections
//! are skipped. Supported element types: 15 (point), 1 (2-node line), 2 (3-node triangle); any
//! other type is an error naming its line. Nodes must lie in `z = 0`. Nodes not used by any
//! triangle (e.g. CAD points) are dropped and the rest renumbered densely in tag order.
//!
//! Physical groups become named sets (the physical name, or `"<dim>:<tag>"` when unnamed):
//! every group gives a node set (nodes of its elements); 1D groups also give a facet set (each
//! line element must be a triangle edge); 2D groups give an element set.
//!
//! Binary MSH (file-type 1) is **not supported** and returns
//! [`TopoError::MshBinaryUnsupported`]: the only Rust reader, `mshio`, is a small 2020-era crate
//! and not a dependency worth taking here. Malformed input never panics; errors give the line
//! and section.

use crate::error::TopoError;
use crate::mesh::Mesh;
use std::collections::{BTreeMap, BTreeSet, HashMap};

struct Tokens<'a> {
    toks: Vec<(&'a str, usize)>,
    pos: usize,
    section: String,
}

impl<'a> Tokens<'a> {
    /// An error at `line` in the current section.
    fn err_at(&self, line: usize, msg: impl Into<String>) -> TopoError {
        TopoError::Msh {
            line,
            section: self.section.clone(),
            message: msg.into(),
        }
    }
    /// An error at the current token (the last one past the end of the file).
    fn err(&self, msg: impl Into<String>) -> TopoError {
        let line = self
            .toks
            .get(self.pos.min(self.toks.len().saturating_sub(1)))
            .map(|t| t.1)
            .unwrap_or(0);
        self.err_at(line, msg)
    }
    /// Line of the next token (0 at the end of the file).
    fn line(&self) -> usize {
        self.toks.get(self.pos).map(|t| t.1).unwrap_or(0)
    }
    fn next(&mut self, what: &str) -> Result<(&'a str, usize), TopoError> {
        match self.toks.get(self.pos) {
            Some(&t) => {
                self.pos += 1;
                Ok(t)
            }
            None => Err(self.err(format!("unexpected end of file, expected {what}"))),
        }
    }
    fn int(&mut self, what: &str) -> Result<i64, TopoError> {
        let (t, line) = self.next(what)?;
        t.parse::<i64>()
            .map_err(|_| self.err_at(line, format!("expected integer {what}, found {t:?}")))
    }
    fn count(&mut self, what: &str) -> Result<usize, TopoError> {
        let (t, line) = self.next(what)?;
        match t.parse::<usize>() {
            // Any count must fit in the remaining tokens; guards huge allocations.
            Ok(v) if v <= self.toks.len() => Ok(v),
            _ => Err(self.err_at(
                line,
                format!("expected a plausible count for {what}, found {t:?}"),
            )),
        }
    }
    fn float(&mut self, what: &str) -> Result<f64, TopoError> {
        let (t, line) = self.next(what)?;
        match t.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(self.err_at(line, format!("expected finite real {what}, found {t:?}"))),
        }
    }
    fn expect(&mut self, word: &str) -> Result<(), TopoError> {
        let (t, line) = self.next(word)?;
        if t != word {
            return Err(self.err_at(line, format!("expected {word}, found {t:?}")));
        }
        Ok(())
    }
    /// A count (`count_what`) followed by that many integers (`what`).
    fn ints(&mut self, count_what: &str, what: &str) -> Result<Vec<i64>, TopoError> {
        let n = self.count(count_what)?;
        let mut v = Vec::with_capacity(n);
        for _ in 0..n {
            v.push(self.int(what)?);
        }
        Ok(v)
    }
}

/// Reads a Gmsh MSH 4.1 file from disk (see [`parse_msh`]).
pub fn read_msh_file(path: impl AsRef<std::path::Path>) -> Result<Mesh, TopoError> {
    let bytes = std::fs::read(path.as_ref()).map_err(|e| TopoError::Msh {
        line: 0,
        section: String::new(),
        message: format!("cannot read {}: {e}", path.as_ref().display()),
    })?;
    parse_msh(&bytes)
}

/// Parses a Gmsh MSH 4.1 file held in memory.
pub fn parse_msh(bytes: &[u8]) -> Result<Mesh, TopoError> {
    // Binary files start with an ASCII $MeshFormat header "4.1 1 8" then raw bytes.
    let head_end = bytes.len().min(256);
    let head = String::from_utf8_lossy(&bytes[..head_end]);
    {
        let mut it = head.split_whitespace();
        if it.next() == Some("$MeshFormat") {
            let _ver = it.next();
            if it.next() == Some("1") {
                return Err(TopoError::MshBinaryUnsupported);
            }
        }
    }
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let line = 1 + bytes[..e.valid_up_to()]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
        TopoError::Msh {
            line,
            section: String::new(),
            message: "file is not valid UTF-8 text".into(),
        }
    })?;
    // PhysicalNames contain quoted strings; handle that section by lines first.
    let lines: Vec<&str> = text.lines().collect();
    let mut toks = Vec::new();
    let mut phys_names: HashMap<(i64, i64), String> = HashMap::new();
    let mut i = 0;
    while i < lines.len() {
        let l = lines[i].trim();
        if l == "$PhysicalNames" {
            i += 1;
            let mk = |line: usize, m: String| TopoError::Msh {
                line,
                section: "$PhysicalNames".into(),
                message: m,
            };
            let n: usize = lines
                .get(i)
                .and_then(|s| s.trim().parse().ok())
                .ok_or_else(|| mk(i + 1, "expected the number of physical names".into()))?;
            for _ in 0..n {
                i += 1;
                let s = lines
                    .get(i)
                    .ok_or_else(|| mk(i + 1, "unexpected end of file".into()))?
                    .trim();
                let mut parts = s.splitn(3, char::is_whitespace);
                let dim = parts.next().and_then(|x| x.parse::<i64>().ok());
                let tag = parts.next().and_then(|x| x.parse::<i64>().ok());
                let name = parts.next().map(|x| x.trim().trim_matches('"').to_string());
                match (dim, tag, name) {
                    (Some(d), Some(t), Some(nm)) if (0..=3).contains(&d) => {
                        phys_names.insert((d, t), nm);
                    }
                    _ => {
                        return Err(mk(
                            i + 1,
                            format!("expected `dim tag \"name\"`, found {s:?}"),
                        ));
                    }
                }
            }
            i += 1;
            if lines.get(i).map(|s| s.trim()) != Some("$EndPhysicalNames") {
                return Err(mk(i + 1, "expected $EndPhysicalNames".into()));
            }
            i += 1;
            continue;
        }
        for t in l.split_whitespace() {
            toks.push((t, i + 1));
        }
        i += 1;
    }
    let mut tk = Tokens {
        toks,
        pos: 0,
        section: String::new(),
    };

    let mut have_format = false;
    // (dim, entity tag) -> physical tags
    let mut ent_phys: HashMap<(i64, i64), Vec<i64>> = HashMap::new();
    let mut nodes: HashMap<i64, [f64; 2]> = HashMap::new();
    let mut node_order: Vec<i64> = Vec::new();
    let mut have_nodes = false;
    // (dim, entity tag, element type, nodes)
    let mut tris: Vec<([i64; 3], i64, usize)> = Vec::new(); // nodes, entity, line
    let mut lines1: Vec<([i64; 2], i64, usize)> = Vec::new();
    let mut points: Vec<(i64, i64)> = Vec::new();
    let mut have_elements = false;

    while tk.pos < tk.toks.len() {
        let (t, line) = tk.next("a section")?;
        if !t.starts_with('$') {
            return Err(tk.err_at(line, format!("expected a $Section header, found {t:?}")));
        }
        tk.section = t.to_string();
        match t {
            "$MeshFormat" => {
                let (v, vl) = tk.next("version")?;
                if !v.starts_with("4.1") {
                    return Err(tk.err_at(vl, format!("unsupported MSH version {v} (need 4.1)")));
                }
                let ft = tk.int("file-type")?;
                if ft != 0 {
                    return Err(TopoError::MshBinaryUnsupported);
                }
                let _ds = tk.int("data-size")?;
                tk.expect("$EndMeshFormat")?;
                have_format = true;
            }
            "$Entities" => {
                let np = tk.count("numPoints")?;
                let nc = tk.count("numCurves")?;
                let ns = tk.count("numSurfaces")?;
                let nv = tk.count("numVolumes")?;
                for (dim, n) in [(0, np), (1, nc), (2, ns), (3, nv)] {
                    // A point has its coordinates; a curve, surface or volume its bounding box,
                    // then (after its physical tags) its bounding entities.
                    let (tag_what, nx, x_what) = if dim == 0 {
                        ("pointTag", 3, "point coordinate")
                    } else {
                        ("entity tag", 6, "bounding box")
                    };
                    for _ in 0..n {
                        let tag = tk.int(tag_what)?;
                        for _ in 0..nx {
                            tk.float(x_what)?;
                        }
                        let ph = tk.ints("numPhysicalTags", "physicalTag")?;
                        if dim > 0 {
                            tk.ints("numBounding", "bounding entity tag")?;
                        }
                        ent_phys.insert((dim, tag), ph);
                    }
                }
                tk.expect("$EndEntities")?;
            }
            "$Nodes" => {
                let nblocks = tk.count("numEntityBlocks")?;
                let _nn = tk.count("numNodes")?;
                tk.int("minNodeTag")?;
                tk.int("maxNodeTag")?;
                for _ in 0..nblocks {
                    let dim = tk.int("entityDim")?;
                    tk.int("entityTag")?;
                    let param = tk.int("parametric")?;
                    let tags = tk.ints("numNodesInBlock", "nodeTag")?;
                    for &tag in &tags {
                        let x = tk.float("x")?;
                        let y = tk.float("y")?;
                        let zl = tk.line();
                        let z = tk.float("z")?;
                        if param != 0 {
                            for _ in 0..dim.clamp(0, 3) {
                                tk.float("parametric coordinate")?;
                            }
                        }
                        if z != 0.0 {
                            return Err(tk.err_at(
                                zl,
                                format!("node {tag}: z = {z} (2D meshes must lie in z = 0)"),
                            ));
                        }
                        if nodes.insert(tag, [x, y]).is_some() {
                            return Err(tk.err_at(zl, format!("node tag {tag} defined twice")));
                        }
                        node_order.push(tag);
                    }
                }
                tk.expect("$EndNodes")?;
                have_nodes = true;
            }
            "$Elements" => {
                let nblocks = tk.count("numEntityBlocks")?;
                tk.count("numElements")?;
                tk.int("minElementTag")?;
                tk.int("maxElementTag")?;
                for _ in 0..nblocks {
                    tk.int("entityDim")?;
                    let ent = tk.int("entityTag")?;
                    let tyl = tk.line();
                    let ty = tk.int("elementType")?;
                    let n = tk.count("numElementsInBlock")?;
                    let nv = match ty {
                        15 => 1,
                        1 => 2,
                        2 => 3,
                        _ => {
                            return Err(tk.err_at(
                                tyl,
                                format!(
                                    "element type {ty} unsupported (only 15 point, 1 line, 2 triangle)"
                                ),
                            ));
                        }
                    };
                    for _ in 0..n {
                        let l = tk.line();
                        tk.int("elementTag")?;
                        let mut v = [0i64; 3];
                        for x in v.iter_mut().take(nv) {
                            *x = tk.int("element node tag")?;
                        }
                        match ty {
                            15 => points.push((v[0], ent)),
                            1 => lines1.push(([v[0], v[1]], ent, l)),
                            _ => tris.push((v, ent, l)),
                        }
                    }
                }
                tk.expect("$EndElements")?;
                have_elements = true;
            }
            _ => {
                // Skip an unknown section.
                let end = format!("$End{}", &t[1..]);
                loop {
                    let (w, _) = tk.next(&end)?;
                    if w == end {
                        break;
                    }
                }
            }
        }
    }
    tk.section = String::new();
    if !have_format || !have_nodes || !have_elements {
        return Err(tk.err("missing $MeshFormat, $Nodes or $Elements section"));
    }
    if tris.is_empty() {
        return Err(tk.err("no triangle (type 2) elements"));
    }
    // Dense ids for nodes used by triangles, in tag order of appearance.
    let mut used: BTreeSet<i64> = BTreeSet::new();
    for (v, _, l) in &tris {
        for t in v {
            if !nodes.contains_key(t) {
                return Err(TopoError::Msh {
                    line: *l,
                    section: "$Elements".into(),
                    message: format!("triangle uses undefined node tag {t}"),
                });
            }
            used.insert(*t);
        }
    }
    let mut dense: HashMap<i64, usize> = HashMap::new();
    let mut coords = Vec::new();
    for &tag in &node_order {
        if used.contains(&tag) {
            dense.insert(tag, coords.len());
            coords.push(nodes[&tag]);
        }
    }
    let triangles: Vec<[usize; 3]> = tris
        .iter()
        .map(|(v, _, _)| [dense[&v[0]], dense[&v[1]], dense[&v[2]]])
        .collect();
    let mut mesh = Mesh::from_triangles(coords, triangles)?;

    let group_name = |d: i64, p: i64| {
        phys_names
            .get(&(d, p))
            .cloned()
            .unwrap_or_else(|| format!("{d}:{p}"))
    };
    let mut node_sets: BTreeMap<String, Vec<u32>> = BTreeMap::new();
    let mut facet_sets: BTreeMap<String, Vec<u32>> = BTreeMap::new();
    let mut elem_sets: BTreeMap<String, Vec<u32>> = BTreeMap::new();
    let phys_of = |d: i64, ent: i64| ent_phys.get(&(d, ent)).cloned().unwrap_or_default();
    for (tag, ent) in &points {
        for p in phys_of(0, *ent) {
            if let Some(&n) = dense.get(tag) {
                node_sets
                    .entry(group_name(0, p))
                    .or_default()
                    .push(n as u32);
            }
        }
    }
    for (v, ent, l) in &lines1 {
        let ph = phys_of(1, *ent);
        if ph.is_empty() {
            continue;
        }
        // Both nodes used by triangles, and the facet joining them.
        let edge = dense.get(&v[0]).zip(dense.get(&v[1])).and_then(|(&a, &b)| {
            let (a, b) = (a as u32, b as u32);
            let f = mesh.facets_around_node(a).into_iter().find(|&f| {
                let n = mesh.facet_nodes(f);
                (n[0] == a && n[1] == b) || (n[0] == b && n[1] == a)
            })?;
            Some((a, b, f))
        });
        let Some((a, b, f)) = edge else {
            return Err(TopoError::Msh {
                line: *l,
                section: "$Elements".into(),
                message: format!(
                    "line element ({}, {}) is not an edge of a triangle",
                    v[0], v[1]
                ),
            });
        };
        for p in ph {
            let name = group_name(1, p);
            node_sets.entry(name.clone()).or_default().extend([a, b]);
            facet_sets.entry(name).or_default().push(f);
        }
    }
    for (e, (v, ent, _)) in tris.iter().enumerate() {
        for p in phys_of(2, *ent) {
            let name = group_name(2, p);
            node_sets
                .entry(name.clone())
                .or_default()
                .extend(v.iter().map(|t| dense[t] as u32));
            elem_sets.entry(name).or_default().push(e as u32);
        }
    }
    for (name, s) in node_sets {
        mesh.add_node_set(&name, s)?;
    }
    for (name, s) in facet_sets {
        mesh.add_facet_set(&name, s)?;
    }
    for (name, s) in elem_sets {
        mesh.add_element_set(&name, s)?;
    }
    Ok(mesh)
}
