//! Prints mesh-quality and timing figures of the generators for docs/validation/topo.md.
//! Run: `cargo run -p hydrofrac-topo --release --example topo_quality`.
use hydrofrac_topo::Mesh;
use hydrofrac_topo::generate::{
    GradedRectangle, RandomRectangle, StructuredRectangle, min_angle_deg,
};
use std::time::Instant;

/// Total element area (m²), summed in element order.
fn total_area(m: &Mesh) -> f64 {
    (0..m.num_elements() as u32)
        .map(|e| m.element_area(e))
        .sum()
}

fn main() {
    println!("| generator | h (m) | elements | min angle (deg) | area error | build (ms) |");
    println!("|---|---|---|---|---|---|");
    for h in [0.2, 0.1, 0.05, 0.025] {
        let t = Instant::now();
        let m = RandomRectangle {
            width: 4.0,
            height: 2.0,
            h,
            jitter: 0.3,
            seed: 1,
            crack_line: true,
        }
        .build()
        .unwrap();
        let ms = t.elapsed().as_secs_f64() * 1e3;
        let a = total_area(&m);
        println!(
            "| RandomRectangle jitter 0.3 | {h} | {} | {:.1} | {:.1e} | {ms:.1} |",
            m.num_elements(),
            min_angle_deg(&m),
            (a - 8.0).abs() / 8.0
        );
    }
    for h in [0.2, 0.1, 0.05, 0.025] {
        let t = Instant::now();
        let m = StructuredRectangle {
            width: 40.0,
            height: 20.0,
            h_fine: h,
            fine_half_length: 2.0,
            fine_half_height: 0.5,
            grading: 1.2,
        }
        .build()
        .unwrap();
        let ms = t.elapsed().as_secs_f64() * 1e3;
        let a = total_area(&m);
        println!(
            "| StructuredRectangle 40×20, grading 1.2 | {h} | {} | {:.1} | {:.1e} | {ms:.1} |",
            m.num_elements(),
            min_angle_deg(&m),
            (a - 800.0).abs() / 800.0
        );
    }
    // The KGD scene: 1 m × 1 m around a 0.24 m × 0.012 m fine zone, and finer variants.
    for (h, grading) in [
        (1.12e-3, 2.0),
        (1.12e-3, 1.5),
        (1.12e-3, 1.3),
        (0.56e-3, 2.0),
        (0.28e-3, 2.0),
    ] {
        for generator in ["GradedRectangle", "StructuredRectangle"] {
            // Best of 5 builds (the machine is shared).
            let mut best = f64::INFINITY;
            let mut m = None;
            for _ in 0..5 {
                let t = Instant::now();
                let built = if generator == "GradedRectangle" {
                    GradedRectangle {
                        width: 1.0,
                        height: 1.0,
                        h_fine: h,
                        fine_half_length: 0.12,
                        fine_half_height: 0.006,
                        grading,
                    }
                    .build()
                } else {
                    StructuredRectangle {
                        width: 1.0,
                        height: 1.0,
                        h_fine: h,
                        fine_half_length: 0.12,
                        fine_half_height: 0.006,
                        grading,
                    }
                    .build()
                }
                .unwrap();
                best = best.min(t.elapsed().as_secs_f64() * 1e3);
                m = Some(built);
            }
            let m = m.unwrap();
            let a = total_area(&m);
            println!(
                "| {generator} 1×1, fine 0.24×0.012, grading {grading} | {h} | {} | {:.2} | {:.1e} | {best:.1} |",
                m.num_elements(),
                min_angle_deg(&m),
                (a - 1.0).abs()
            );
        }
    }
}
