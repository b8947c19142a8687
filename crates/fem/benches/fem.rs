//! Benchmarks of hydrofrac-fem: internal-force updates on a 1 M-element mesh with 1 and 2
//! threads, against a copy kernel measured in the same run (memory-bandwidth limit).
//!
//! Run with `cargo bench -p hydrofrac-fem -- --warm-up-time 1 --measurement-time 3`.
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use hydrofrac_fem::{BilinearLaw, ElasticMaterial, Model};
use hydrofrac_topo::generate::StructuredRectangle;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let n_side = 708.0; // 708² × 2 ≈ 1.0 M triangles: ~220 MB of state, beyond the 300 MiB LLC with the copy arrays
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
    let bytes = model.internal_force_bytes();
    eprintln!(
        "mesh: {} elements, {} nodes, {:.1} MB moved per update ({:.1} B/element)",
        model.mesh().num_elements(),
        model.num_nodes(),
        bytes / 1e6,
        bytes / model.mesh().num_elements() as f64
    );
    let mut g = c.benchmark_group("fem");
    g.sample_size(10);
    // copy kernel: 512 MB read + write-allocate + write of 2 × 256 MB arrays
    let src = vec![1.0f64; 32 << 20];
    let mut dst = vec![0.0f64; 32 << 20];
    g.throughput(Throughput::Bytes(2 * 8 * src.len() as u64));
    g.bench_function("copy_256MiB", |b| {
        b.iter(|| {
            dst.copy_from_slice(black_box(&src));
            black_box(&dst);
        })
    });
    g.throughput(Throughput::Bytes(bytes as u64));
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        g.bench_function(
            format!("internal_force_1M_elements_{threads}_threads"),
            |b| pool.install(|| b.iter(|| model.update_internal_force())),
        );
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
