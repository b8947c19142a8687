//! Benchmarks of the PPR law: traction + tangent evaluations per second (extrinsic α = β = 2,
//! extrinsic general α, β with φn ≠ φt, intrinsic), and a representative T3 internal-force
//! update (gather 6 displacements, B u, plane-strain D, Bᵀσ·A, scatter-add) as the yardstick:
//! a FEM evaluates the law at every cohesive integration point every step.
//!
//! All arrays (4096 items) stay in L1/L2: both kernels are compute-bound, which is how they
//! run inside a cache-blocked FEM step.
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use hydrofrac_ppr::{PprLaw, PprParameters, PprState};
use std::hint::black_box;

const N: usize = 4096;

/// Deterministic pseudo-random numbers in [0, 1) (SplitMix64).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Separations (SoA) spread over loading, unloading and (5 %) failed/contact points, and
/// states with history from a previous loading step, as in a running simulation.
fn workload(law: &PprLaw) -> (Vec<f64>, Vec<f64>, Vec<PprState>) {
    let mut rng = Rng(42);
    let (mut dn, mut dt, mut st) = (
        Vec::with_capacity(N),
        Vec::with_capacity(N),
        Vec::with_capacity(N),
    );
    for _ in 0..N {
        let (hx, hy) = (0.6 * rng.next(), 0.3 * rng.next());
        let s = law
            .evaluate(&law.initial_state(), hx * law.delta_n(), hy * law.delta_t())
            .state;
        st.push(s);
        dn.push((1.05 * rng.next() - 0.02) * law.delta_n());
        dt.push((0.6 * rng.next() - 0.3) * law.delta_t());
    }
    (dn, dt, st)
}

fn bench_law(c: &mut Criterion, name: &str, law: &PprLaw) {
    let (dn, dt, st) = workload(law);
    let mut out_t = vec![[0.0f64; 2]; N];
    let mut out_d = vec![[0.0f64; 4]; N];
    let mut out_s = st.clone();
    let mut g = c.benchmark_group("ppr");
    g.throughput(Throughput::Elements(N as u64));
    g.bench_function(name, |b| {
        b.iter(|| {
            let law = black_box(law);
            for i in 0..N {
                let r = law.evaluate(&st[i], dn[i], dt[i]);
                out_t[i] = [r.traction_n, r.traction_t];
                out_d[i] = [
                    r.tangent[(0, 0)],
                    r.tangent[(0, 1)],
                    r.tangent[(1, 0)],
                    r.tangent[(1, 1)],
                ];
                out_s[i] = r.state;
            }
            black_box((&out_t, &out_d, &out_s));
        })
    });
    g.finish();
}

/// One T3 internal-force update per element: f_e = A Bᵀ D B u_e, scattered to the nodes.
fn bench_t3(c: &mut Criterion) {
    let mut rng = Rng(7);
    // A structured 64 × 34 node grid split into 4096 triangles (mesh-like indices).
    let (nx, ny) = (64usize, 34usize);
    let nodes = nx * ny;
    let xy: Vec<[f64; 2]> = (0..nodes)
        .map(|k| [(k % nx) as f64 * 1e-3, (k / nx) as f64 * 1e-3])
        .collect();
    let mut conn = Vec::with_capacity(N);
    'outer: for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            let a = j * nx + i;
            conn.push([a, a + 1, a + nx + 1]);
            conn.push([a, a + nx + 1, a + nx]);
            if conn.len() >= N {
                break 'outer;
            }
        }
    }
    // Precomputed per element (SoA): gradient coefficients b, c and area.
    let mut bc = Vec::with_capacity(N);
    let mut area = Vec::with_capacity(N);
    for e in &conn {
        let p: Vec<[f64; 2]> = e.iter().map(|&k| xy[k]).collect();
        let a2 =
            (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[2][0] - p[0][0]) * (p[1][1] - p[0][1]);
        let b = [p[1][1] - p[2][1], p[2][1] - p[0][1], p[0][1] - p[1][1]].map(|v| v / a2);
        let cc = [p[2][0] - p[1][0], p[0][0] - p[2][0], p[1][0] - p[0][0]].map(|v| v / a2);
        bc.push([b[0], b[1], b[2], cc[0], cc[1], cc[2]]);
        area.push(0.5 * a2.abs());
    }
    let u: Vec<f64> = (0..2 * nodes).map(|_| 1e-6 * rng.next()).collect();
    let (e, nu) = (5e9, 0.2);
    let k = e / ((1.0 + nu) * (1.0 - 2.0 * nu));
    let (d11, d12, d33) = (k * (1.0 - nu), k * nu, k * (0.5 - nu));
    let mut f = vec![0.0f64; 2 * nodes];
    let mut g = c.benchmark_group("fem");
    g.throughput(Throughput::Elements(N as u64));
    g.bench_function("t3_internal_force", |bch| {
        bch.iter(|| {
            f.iter_mut().for_each(|v| *v = 0.0);
            let u = black_box(&u);
            for el in 0..N {
                let [n0, n1, n2] = conn[el];
                let [b0, b1, b2, c0, c1, c2] = bc[el];
                let (ux, uy) = (
                    [u[2 * n0], u[2 * n1], u[2 * n2]],
                    [u[2 * n0 + 1], u[2 * n1 + 1], u[2 * n2 + 1]],
                );
                let exx = b0 * ux[0] + b1 * ux[1] + b2 * ux[2];
                let eyy = c0 * uy[0] + c1 * uy[1] + c2 * uy[2];
                let gxy =
                    c0 * ux[0] + c1 * ux[1] + c2 * ux[2] + b0 * uy[0] + b1 * uy[1] + b2 * uy[2];
                let a = area[el];
                let (sxx, syy, sxy) = (
                    a * (d11 * exx + d12 * eyy),
                    a * (d12 * exx + d11 * eyy),
                    a * d33 * gxy,
                );
                for (n, bi, ci) in [(n0, b0, c0), (n1, b1, c1), (n2, b2, c2)] {
                    f[2 * n] += bi * sxx + ci * sxy;
                    f[2 * n + 1] += ci * syy + bi * sxy;
                }
            }
            black_box(&f);
        })
    });
    g.finish();
}

fn bench(c: &mut Criterion) {
    let seed = PprLaw::new(PprParameters::extrinsic(20.0, 20.0, 1e6, 1e6, 2.0, 2.0)).unwrap();
    bench_law(c, "extrinsic_alpha2_beta2", &seed);
    let general =
        PprLaw::new(PprParameters::extrinsic(100.0, 200.0, 40e6, 30e6, 3.3, 1.7)).unwrap();
    bench_law(c, "extrinsic_general_alpha3.3_beta1.7", &general);
    let intrinsic = PprLaw::new(PprParameters::intrinsic(
        100.0, 200.0, 40e6, 30e6, 3.0, 1.3, 0.1, 0.2,
    ))
    .unwrap();
    bench_law(c, "intrinsic_general_set_b", &intrinsic);
    bench_t3(c);
}

criterion_group!(benches, bench);
criterion_main!(benches);
