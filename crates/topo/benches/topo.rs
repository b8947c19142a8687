//! Benchmarks of the topological mesh.
//!
//! * `adjacency_build/1M`: `Mesh::from_triangles` (validation + facets + fans) on a structured
//!   mesh of 1,002,528 elements, against `copy_kernel`: copying as many bytes as the built mesh
//!   holds (the memory-bandwidth floor for producing the representation).
//! * `crack_path/{10k,100k,1M}`: inserting the same 10,000 facets, one call each, in meshes of
//!   10,368 / 100,352 / 1,002,528 elements. A self-avoiding 10k-facet path does not fit in a
//!   10k-element mesh (it has ≈5k nodes), so the "path" is a fixed sequence: the diagonal,
//!   right and top edges of each cell of a 58×58-cell block at the mesh centre, row by row
//!   (the first 10,000). Flat cost per insertion ⇔ time ratio 1M/10k ≈ 1. `*_reserved`
//!   first calls `Mesh::reserve` (outside the timing), removing the one-off doubling of the
//!   per-node arrays that the first duplication of a freshly built mesh triggers.
//! * `fragment_all/100k`: `insert_cohesives` on every interior facet of the 100k mesh.
use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use hydrofrac_topo::{FacetKind, Mesh};
use std::hint::black_box;
use std::time::Duration;

/// Structured n×n-cell unit grid (2n² elements), every cell split along its (i,j)–(i+1,j+1)
/// diagonal; built directly so that the input arrays can be reused by the build bench.
fn grid(n: usize) -> (Vec<[f64; 2]>, Vec<[usize; 3]>) {
    let id = |i: usize, j: usize| i + j * (n + 1);
    let mut c = Vec::with_capacity((n + 1) * (n + 1));
    for j in 0..=n {
        for i in 0..=n {
            c.push([i as f64, j as f64]);
        }
    }
    let mut t = Vec::with_capacity(2 * n * n);
    for j in 0..n {
        for i in 0..n {
            t.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            t.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    (c, t)
}

/// Facet joining two grid nodes.
fn facet_between(m: &Mesh, a: u32, b: u32) -> u32 {
    m.facets_around_node(a)
        .into_iter()
        .find(|&f| {
            let [p, q] = m.facet_nodes(f);
            (p == a && q == b) || (p == b && q == a)
        })
        .expect("grid edge exists")
}

/// The 10,000-facet sequence of the centre 58×58 block.
fn block_path(m: &Mesh, n: usize) -> Vec<u32> {
    let id = |i: usize, j: usize| (i + j * (n + 1)) as u32;
    let w = 58;
    let o = (n - w) / 2;
    let mut p = Vec::with_capacity(10_000);
    'outer: for j in o..o + w {
        for i in o..o + w {
            for (a, b) in [
                (id(i, j), id(i + 1, j + 1)),
                (id(i + 1, j), id(i + 1, j + 1)),
                (id(i, j + 1), id(i + 1, j + 1)),
            ] {
                p.push(facet_between(m, a, b));
                if p.len() == 10_000 {
                    break 'outer;
                }
            }
        }
    }
    p
}

fn bench(c: &mut Criterion) {
    // Copy kernel and adjacency build, 1M elements.
    let (coords, tris) = grid(708);
    let mesh = Mesh::from_triangles(coords.clone(), tris.clone()).unwrap();
    let bytes = mesh.heap_bytes();
    println!(
        "1M mesh: {} elements, {} facets, {} nodes, {} heap bytes = {:.1} B/element",
        mesh.num_elements(),
        mesh.num_facets(),
        mesh.num_nodes(),
        bytes,
        bytes as f64 / mesh.num_elements() as f64
    );
    let src = vec![1u8; bytes];
    let mut g = c.benchmark_group("adjacency_build");
    g.sample_size(10);
    g.bench_function("copy_kernel_mesh_bytes", |b| {
        let mut dst = vec![0u8; bytes];
        b.iter(|| {
            dst.copy_from_slice(black_box(&src));
            black_box(&dst);
        })
    });
    g.bench_function("1M", |b| {
        b.iter_batched(
            || (coords.clone(), tris.clone()),
            |(c, t)| black_box(Mesh::from_triangles(c, t).unwrap()),
            BatchSize::LargeInput,
        )
    });
    g.finish();
    drop(src);

    let mut g = c.benchmark_group("crack_path");
    g.sample_size(10);
    for (label, n) in [("10k", 72usize), ("100k", 224), ("1M", 708)] {
        let (cc, tt) = grid(n);
        let m = Mesh::from_triangles(cc, tt).unwrap();
        let path = block_path(&m, n);
        assert_eq!(path.len(), 10_000);
        g.bench_function(label, |b| {
            b.iter_batched(
                || m.clone(),
                |mut m| {
                    for &f in &path {
                        black_box(m.insert_cohesive(f).unwrap());
                    }
                    m
                },
                BatchSize::LargeInput,
            )
        });
        g.bench_function(format!("{label}_reserved"), |b| {
            b.iter_batched(
                || {
                    let mut m = m.clone();
                    m.reserve(2 * path.len(), path.len());
                    m
                },
                |mut m| {
                    for &f in &path {
                        black_box(m.insert_cohesive(f).unwrap());
                    }
                    m
                },
                BatchSize::LargeInput,
            )
        });
    }
    g.finish();

    let mut g = c.benchmark_group("fragment_all");
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(5));
    let (cc, tt) = grid(224);
    let m = Mesh::from_triangles(cc, tt).unwrap();
    let all: Vec<u32> = (0..m.num_facets() as u32)
        .filter(|&f| m.facet_kind(f) == FacetKind::Interior)
        .collect();
    println!("fragment_all/100k: {} interior facets", all.len());
    g.bench_function("100k", |b| {
        b.iter_batched(
            || m.clone(),
            |mut m| {
                black_box(m.insert_cohesives(&all).unwrap());
                m
            },
            BatchSize::LargeInput,
        )
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
