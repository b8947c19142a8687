//! Shared helpers: meshes built directly with `Mesh::from_triangles`.
#![allow(dead_code)]

use hydrofrac_topo::Mesh;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A rectangle [0, lx] × [0, ly] of nx × ny cells, each split into two triangles (alternating
/// diagonals), interior nodes displaced by up to `distortion` × cell size (seeded), and x
/// coordinates graded by `grading` (cell size ratio between neighbours, 1 = uniform).
pub fn grid(
    lx: f64,
    ly: f64,
    nx: usize,
    ny: usize,
    distortion: f64,
    grading: f64,
    seed: u64,
) -> Mesh {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    // graded x-axis
    let mut xs = vec![0.0];
    let mut s = 1.0;
    for _ in 0..nx {
        let last = *xs.last().unwrap();
        xs.push(last + s);
        s *= grading;
    }
    let total = *xs.last().unwrap();
    xs.iter_mut().for_each(|x| *x *= lx / total);
    let hy = ly / ny as f64;
    let mut coords = vec![];
    for j in 0..=ny {
        for i in 0..=nx {
            let mut p = [xs[i], j as f64 * hy];
            if i > 0 && i < nx && j > 0 && j < ny && distortion > 0.0 {
                let hx = (xs[i + 1] - xs[i]).min(xs[i] - xs[i - 1]);
                p[0] += distortion * hx * (2.0 * rng.random::<f64>() - 1.0);
                p[1] += distortion * hy * (2.0 * rng.random::<f64>() - 1.0);
            }
            coords.push(p);
        }
    }
    let id = |i: usize, j: usize| j * (nx + 1) + i;
    let mut tris = vec![];
    for j in 0..ny {
        for i in 0..nx {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            if (i + j) % 2 == 0 {
                tris.push([a, b, c]);
                tris.push([a, c, d]);
            } else {
                tris.push([a, b, d]);
                tris.push([b, c, d]);
            }
        }
    }
    Mesh::from_triangles(coords, tris).expect("valid grid")
}

/// Node index of grid point (i, j).
pub fn grid_node(nx: usize, i: usize, j: usize) -> u32 {
    (j * (nx + 1) + i) as u32
}
