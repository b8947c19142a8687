//! Unit tests of the topological mesh.
use hydrofrac_topo::signed_area;

#[test]
fn clockwise_triangle_has_negative_area() {
    assert_eq!(signed_area([0.0, 0.0], [0.0, 1.0], [1.0, 0.0]), -0.5);
}
