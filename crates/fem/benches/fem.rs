//! Benchmarks of hydrofrac-fem: internal-force updates on a 1 M-element mesh with 1 and 2
//! threads (fused tile kernel and the two-pass reference kernel), against a copy kernel measured
//! in the same run (memory-bandwidth limit).
//!
//! Run with `cargo bench -p hydrofrac-fem --bench fem -- --warm-up-time 1 --measurement-time 3`.
//! Besides criterion's figures, a best-of-N table (interleaved copy, read and kernel rounds,
//! robust against other processes on a shared machine) is printed to stderr with bandwidth
//! ratios: to the copy kernel (the limit, read + write counted) and to a read-only
//! stream kernel (the internal force is a read stream: ~76 of its 84 B/element are reads),
//! each run on the same number of threads as the kernel it is compared with (a 2-thread
//! kernel against a 1-thread copy would overstate its ratio where one core does not saturate
//! the memory system); the 2-thread limits are never taken below the 1-thread ones.
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use hydrofrac_fem::{BilinearLaw, ElasticMaterial, Model};
use hydrofrac_topo::generate::StructuredRectangle;
use std::hint::black_box;
use std::time::Instant;

/// Copy kernel: 2 × 256 MiB arrays (beyond the last-level cache); read + write counted. Run
/// inside a rayon pool, the arrays are split into one chunk per thread of the pool (chunks of
/// ≥ 128 MiB: `memcpy` then streams its stores past the cache, as a single-thread copy of the
/// whole array does; 4-MiB chunks took about 1.5 × the time on the 2026-12 AMD VM).
struct Copy {
    src: Vec<f64>,
    dst: Vec<f64>,
}

impl Copy {
    fn new() -> Self {
        Copy {
            src: vec![1.0f64; 32 << 20],
            dst: vec![0.0f64; 32 << 20],
        }
    }
    fn bytes(&self) -> f64 {
        2.0 * 8.0 * self.src.len() as f64
    }
    fn run(&mut self) {
        use rayon::prelude::*;
        let chunk = self.src.len().div_ceil(rayon::current_num_threads());
        self.dst
            .par_chunks_mut(chunk)
            .zip(black_box(&self.src).par_chunks(chunk))
            .for_each(|(d, s)| d.copy_from_slice(s));
        black_box(&self.dst);
    }
    /// Read-only stream: sums the 256 MiB source (8 independent partial sums per chunk, one
    /// chunk per thread of the pool); bytes counted are the 256 MiB read.
    fn read(&self) -> f64 {
        use rayon::prelude::*;
        let chunk = self.src.len().div_ceil(rayon::current_num_threads());
        let s: f64 = black_box(&self.src)
            .par_chunks(chunk)
            .map(|c| {
                let mut acc = [0.0f64; 8];
                for c in c.as_chunks::<8>().0 {
                    for (a, x) in acc.iter_mut().zip(c) {
                        *a += x;
                    }
                }
                acc.iter().sum::<f64>()
            })
            .sum();
        black_box(s)
    }
    fn read_bytes(&self) -> f64 {
        8.0 * self.src.len() as f64
    }
}

fn best_and_median(mut t: Vec<f64>) -> (f64, f64) {
    t.sort_by(f64::total_cmp);
    (t[0], t[t.len() / 2])
}

fn model(n_side: f64) -> Model<BilinearLaw> {
    let mesh = StructuredRectangle {
        width: 1.0,
        height: 1.0,
        h_fine: 1.0 / n_side,
        fine_half_length: 0.5,
        fine_half_height: 0.5,
        grading: 1.2,
    }
    .build()
    .expect("mesh");
    let mat = ElasticMaterial::plane_strain(10e9, 0.25, 2500.0).unwrap();
    let law = BilinearLaw::new(1e6, 1e6, 10.0, 0.05).unwrap();
    let mut model = Model::new(mesh, mat, law).unwrap();
    let n = 2 * model.num_nodes();
    let u: Vec<f64> = (0..n).map(|i| 1e-6 * ((i as f64) * 0.37).sin()).collect();
    model.set_state(&u, &vec![0.0; n]).unwrap();
    model
}

/// Compute cost in cache: best-of-N ns/element on a 20 000-element mesh, 1 thread.
fn in_cache() {
    let mut model = model(100.0);
    let ne = model.mesh().num_elements() as f64;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let (reps, rounds) = (4, 300);
    let (mut fused, mut two) = (f64::INFINITY, f64::INFINITY);
    pool.install(|| {
        // the kernels alternate round by round (the same load on both), each timed after one
        // untimed call: the other kernel's buffers (the two-pass one's 0.96 MB of element
        // forces) leave the caches cold and dirty, which made the first of the timed calls
        // several times slower and the in-cache figure ≈ 1.75 × too high (before session 16)
        for _ in 0..rounds {
            model.update_internal_force();
            let s = Instant::now();
            for _ in 0..reps {
                model.update_internal_force();
            }
            fused = fused.min(s.elapsed().as_secs_f64() / reps as f64);
            model.update_internal_force_two_pass();
            let s = Instant::now();
            for _ in 0..reps {
                model.update_internal_force_two_pass();
            }
            two = two.min(s.elapsed().as_secs_f64() / reps as f64);
        }
    });
    eprintln!(
        "in cache ({ne} elements, 1 thread, best of {rounds}×{reps}): fused {:.2} ns/element, \
         two-pass {:.2} ns/element",
        1e9 * fused / ne,
        1e9 * two / ne
    );
}

fn bench(c: &mut Criterion) {
    in_cache();
    let mut model = model(708.0); // 708² × 2 ≈ 1.0 M triangles
    let ne = model.mesh().num_elements() as f64;
    let fused_bytes = model.internal_force_bytes();
    let two_bytes = model.internal_force_bytes_two_pass();
    eprintln!(
        "mesh: {} elements, {} nodes; fused kernel: {} (redundancy {:.3}), {:.1} B/element; \
         two-pass: {:.1} B/element",
        ne,
        model.num_nodes(),
        model.uses_fused_internal_force(),
        model.internal_force_redundancy(),
        fused_bytes / ne,
        two_bytes / ne
    );
    let mut copy = Copy::new();
    let pools: Vec<_> = [1, 2]
        .iter()
        .map(|&t| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .unwrap()
        })
        .collect();

    // best-of-N, interleaved so that copy and kernels see the same machine load
    let rounds = 15;
    let mut tc = vec![vec![]; 2];
    let mut tr = vec![vec![]; 2];
    let mut tk = vec![vec![]; 4];
    for _ in 0..rounds {
        for (p, pool) in pools.iter().enumerate() {
            pool.install(|| {
                let s = Instant::now();
                copy.run();
                tc[p].push(s.elapsed().as_secs_f64());
                let s = Instant::now();
                copy.read();
                tr[p].push(s.elapsed().as_secs_f64());
                let s = Instant::now();
                model.update_internal_force();
                tk[2 * p].push(s.elapsed().as_secs_f64());
                let s = Instant::now();
                model.update_internal_force_two_pass();
                tk[2 * p + 1].push(s.elapsed().as_secs_f64());
            });
        }
    }
    let gib = (1u64 << 30) as f64;
    let mut bw = [0.0; 2];
    let mut rbw = [0.0; 2];
    for p in 0..2 {
        let (cb, cm) = best_and_median(std::mem::take(&mut tc[p]));
        bw[p] = copy.bytes() / cb;
        let (rb, rm) = best_and_median(std::mem::take(&mut tr[p]));
        rbw[p] = copy.read_bytes() / rb;
        eprintln!(
            "best of {rounds}: {} thread(s): copy {:.1} ms (median {:.1}) = {:.2} GiB/s; \
             read-only 256 MiB {:.1} ms (median {:.1}) = {:.2} GiB/s",
            p + 1,
            1e3 * cb,
            1e3 * cm,
            bw[p] / gib,
            1e3 * rb,
            1e3 * rm,
            rbw[p] / gib
        );
    }
    // what one thread moves, two can: the 2-thread limits are at least the 1-thread ones
    bw[1] = bw[1].max(bw[0]);
    rbw[1] = rbw[1].max(rbw[0]);
    for (k, t) in tk.into_iter().enumerate() {
        let (b, m) = best_and_median(t);
        let (name, bytes) = if k % 2 == 0 {
            ("fused   ", fused_bytes)
        } else {
            ("two-pass", two_bytes)
        };
        eprintln!(
            "best of {rounds}: {name} {} thread(s): {:.2} ms (median {:.2}), {:.2} ns/element, \
             {:.1} M elements/s, {:.2} GiB/s, ratio to copy {:.3}, to read-only {:.3}",
            1 + k / 2,
            1e3 * b,
            1e3 * m,
            1e9 * b / ne,
            ne / b / 1e6,
            bytes / b / gib,
            bytes / b / bw[k / 2],
            bytes / b / rbw[k / 2]
        );
    }

    let mut g = c.benchmark_group("fem");
    g.sample_size(10);
    for (p, pool) in pools.iter().enumerate() {
        let threads = p + 1;
        g.throughput(Throughput::Bytes(copy.bytes() as u64));
        g.bench_function(format!("copy_256MiB_{threads}_threads"), |b| {
            pool.install(|| b.iter(|| copy.run()))
        });
        g.throughput(Throughput::Bytes(fused_bytes as u64));
        g.bench_function(
            format!("internal_force_1M_elements_{threads}_threads"),
            |b| pool.install(|| b.iter(|| model.update_internal_force())),
        );
        g.throughput(Throughput::Bytes(two_bytes as u64));
        g.bench_function(
            format!("internal_force_two_pass_1M_elements_{threads}_threads"),
            |b| pool.install(|| b.iter(|| model.update_internal_force_two_pass())),
        );
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
