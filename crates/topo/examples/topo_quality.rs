//! Prints mesh-quality and timing figures of the generators for docs/validation/topo.md.
//! Run: `cargo run -p hydrofrac-topo --release --example topo_quality`.
use hydrofrac_topo::generate::{RandomRectangle, StructuredRectangle, min_angle_deg};
use std::time::Instant;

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
        let a: f64 = (0..m.num_elements() as u32)
            .map(|e| m.element_area(e))
            .sum();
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
        let a: f64 = (0..m.num_elements() as u32)
            .map(|e| m.element_area(e))
            .sum();
        println!(
            "| StructuredRectangle 40×20, grading 1.2 | {h} | {} | {:.1} | {:.1e} | {ms:.1} |",
            m.num_elements(),
            min_angle_deg(&m),
            (a - 800.0).abs() / 800.0
        );
    }
}
