//! Benchmarks of hydrofrac-lbm: MLUPS of the fused kernel on ≥ 16 M cells (all-fluid and
//! PSM-heavy, fp64 and fp32, 1 and 2 threads), each reported with the ratio of bytes moved
//! per second (9 reads + 9 writes per cell) to a copy kernel's bandwidth measured in the
//! same run, and a coupled-scene crack band (≈ 430 × 30) with solid-fraction and force
//! updates each step.
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use hydrofrac_lbm::*;
use std::hint::black_box;
use std::time::Instant;

const NX: usize = 4096;
const NY: usize = 4096;

fn pool(n: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .unwrap()
}

/// Copy-kernel bandwidth (bytes read + written per second) over `bytes_each` per array.
fn copy_bandwidth(threads: usize, bytes_each: usize) -> f64 {
    use rayon::prelude::*;
    let n = bytes_each / 8;
    let a = vec![1.0f64; n];
    let mut b = vec![0.0f64; n];
    let p = pool(threads);
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let t = Instant::now();
        p.install(|| {
            b.par_chunks_mut(1 << 16)
                .zip(a.par_chunks(1 << 16))
                .for_each(|(d, s)| d.copy_from_slice(s))
        });
        best = best.min(t.elapsed().as_secs_f64());
        black_box(&b);
    }
    2.0 * bytes_each as f64 / best
}

/// Bandwidth of one glibc `memcpy` over the whole array (bytes read + written per second).
/// At this size glibc switches to non-temporal stores, so this copy pays no read-for-ownership
/// on the destination, while the chunked copy above (like the LBM kernel) does.
fn memcpy_bandwidth(bytes_each: usize) -> f64 {
    let n = bytes_each / 8;
    let a = vec![1.0f64; n];
    let mut b = vec![0.0f64; n];
    let mut best = f64::INFINITY;
    for _ in 0..4 {
        let t = Instant::now();
        b.copy_from_slice(black_box(&a));
        black_box(&b);
        best = best.min(t.elapsed().as_secs_f64());
    }
    2.0 * bytes_each as f64 / best
}

fn all_fluid<T: Real>() -> Lattice<T> {
    let mut c = Config::new(NX, NY, 0.8);
    c.pressure_drop_x = 1e-6;
    Lattice::new(c).unwrap()
}

fn psm_heavy<T: Real>() -> Lattice<T> {
    // horizontal solid strips 2.5 cells thick every 8 rows at sub-cell offsets:
    // ≈ 25 % partial, 19 % solid, 56 % fluid cells
    let mut lat = all_fluid::<T>();
    let objs = (0..NY / 8)
        .map(|k| {
            let y = 8.0 * k as f64 + 0.25;
            SolidObject::rectangle(-1.0, y, NX as f64 + 1.0, y + 2.5, [0.0; 2]).unwrap()
        })
        .collect();
    lat.set_objects(objs).unwrap();
    lat
}

/// Best-of-`reps` step time → (MLUPS over active cells, bytes/s ÷ copy bandwidth).
fn measure<T: Real>(lat: &mut Lattice<T>, threads: usize, bw: f64, reps: usize) -> (f64, f64) {
    let p = pool(threads);
    let (active, _) = lat.cell_counts();
    let mut best = f64::INFINITY;
    for _ in 0..reps {
        let t = Instant::now();
        p.install(|| lat.step().unwrap());
        best = best.min(t.elapsed().as_secs_f64());
    }
    let mlups = active as f64 / best / 1e6;
    let bytes = active as f64 * 18.0 * T::BYTES as f64 / best;
    (mlups, bytes / bw)
}

fn bench_large(c: &mut Criterion) {
    let cells = NX * NY;
    let mut g = c.benchmark_group("lbm_16M");
    g.sample_size(10);
    g.throughput(Throughput::Elements(cells as u64));
    for threads in [1usize, 2] {
        let bw64 = copy_bandwidth(threads, cells * 9 * 8);
        let bw32 = copy_bandwidth(threads, cells * 9 * 4);
        let mc64 = memcpy_bandwidth(cells * 9 * 8);
        eprintln!(
            "copy bandwidth ({threads} thr): {:.2} GB/s (fp64-size arrays), {:.2} GB/s (fp32-size); \
             whole-array memcpy (non-temporal, 1 thr) {:.2} GB/s",
            bw64 / 1e9,
            bw32 / 1e9,
            mc64 / 1e9
        );
        {
            let mut lat = all_fluid::<f64>();
            let (m, r) = measure(&mut lat, threads, bw64, 4);
            eprintln!(
                "SUMMARY all-fluid fp64 {threads} thr: {m:.1} MLUPS, {:.0} % of copy bandwidth, {:.0} % of memcpy",
                100.0 * r,
                100.0 * r * bw64 / mc64
            );
            let p = pool(threads);
            g.bench_function(format!("all_fluid_f64_{threads}t"), |b| {
                b.iter(|| p.install(|| lat.step().unwrap()))
            });
        }
        {
            let mut lat = all_fluid::<f32>();
            let (m, r) = measure(&mut lat, threads, bw32, 4);
            eprintln!(
                "SUMMARY all-fluid fp32 {threads} thr: {m:.1} MLUPS, {:.0} % of copy bandwidth",
                100.0 * r
            );
            let p = pool(threads);
            g.bench_function(format!("all_fluid_f32_{threads}t"), |b| {
                b.iter(|| p.install(|| lat.step().unwrap()))
            });
        }
        {
            let mut lat = psm_heavy::<f64>();
            let (a, pc) = lat.cell_counts();
            let (m, r) = measure(&mut lat, threads, bw64, 3);
            eprintln!(
                "SUMMARY psm-heavy fp64 {threads} thr: {m:.1} MLUPS (active {a}, partial {pc}), {:.0} % of copy bandwidth",
                100.0 * r
            );
            let p = pool(threads);
            g.bench_function(format!("psm_heavy_f64_{threads}t"), |b| {
                b.iter(|| p.install(|| lat.step().unwrap()))
            });
        }
        {
            let mut lat = psm_heavy::<f32>();
            let (m, r) = measure(&mut lat, threads, bw32, 3);
            eprintln!(
                "SUMMARY psm-heavy fp32 {threads} thr: {m:.1} MLUPS, {:.0} % of copy bandwidth",
                100.0 * r
            );
            let p = pool(threads);
            g.bench_function(format!("psm_heavy_f32_{threads}t"), |b| {
                b.iter(|| p.install(|| lat.step().unwrap()))
            });
        }
    }
    g.finish();
}

/// Crack faces of the coupled scene: a lens-shaped crack of half-length 180 cells, max
/// aperture 6 cells, in a 430 × 30 band; both faces as objects closing along the crack line.
fn crack_faces(t: f64) -> [SolidObject; 2] {
    let (nx, ny, yc) = (430.0, 30.0, 15.0);
    let (xc, a) = (215.0, 180.0);
    let w = |x: f64| {
        let s = ((x - xc) / a).powi(2);
        if s < 1.0 {
            (6.0 + 0.5 * t.sin()) * (1.0 - s).sqrt()
        } else {
            0.0
        }
    };
    let xs: Vec<f64> = (0..=86).map(|i| i as f64 * nx / 86.0).collect();
    let mut up: Vec<[f64; 2]> = xs.iter().map(|&x| [x, yc + 0.5 * w(x)]).collect();
    up[0][0] = -1.0;
    up.last_mut().unwrap()[0] = nx + 1.0;
    let mut lo: Vec<[f64; 2]> = up.iter().map(|p| [p[0], 2.0 * yc - p[1]]).collect();
    up.push([nx + 1.0, ny + 1.0]);
    up.push([-1.0, ny + 1.0]);
    lo.push([nx + 1.0, -1.0]);
    lo.push([-1.0, -1.0]);
    let n = up.len();
    [
        SolidObject::new(up, vec![[0.0, 1e-4]; n]).unwrap(),
        SolidObject::new(lo, vec![[0.0, -1e-4]; n]).unwrap(),
    ]
}

fn bench_crack_band(c: &mut Criterion) {
    let mut lat: Lattice = Lattice::new(Config::new(430, 30, 0.8)).unwrap();
    lat.set_objects(crack_faces(0.0).to_vec()).unwrap();
    lat.add_source(&[(215, 15)], 1e-3).unwrap();
    let mut g = c.benchmark_group("crack_band_430x30");
    g.throughput(Throughput::Elements(430 * 30));
    g.bench_function("step_only", |b| b.iter(|| lat.step().unwrap()));
    let mut t = 0.0;
    g.bench_function("step_plus_geometry_and_forces", |b| {
        b.iter(|| {
            t += 1e-3;
            let [u, l] = crack_faces(t);
            lat.update_objects(vec![(0, u), (1, l)]).unwrap();
            lat.step().unwrap();
            black_box(lat.face_forces(0, 2.0).unwrap());
            black_box(lat.face_forces(1, 2.0).unwrap());
        })
    });
    g.finish();
}

criterion_group!(benches, bench_crack_band, bench_large);
criterion_main!(benches);
