//! Shared helpers of the topology tests.
use hydrofrac_topo::Mesh;

/// Total reference area of the bulk elements (m²), summed in element order (deterministic).
pub fn total_area(m: &Mesh) -> f64 {
    (0..m.num_elements() as u32)
        .map(|e| m.element_area(e))
        .sum()
}
