//! Whole-scene tests of the root package.
use hydrofrac::{KgdParameters, SceneError};

#[test]
fn scene_a_has_the_seed_one_newton_per_metre_toughness() {
    // kgd.md §0: the seed's G_c = 1 N/m case has K = 0.3474; scene A is built to match it.
    let k = KgdParameters::scene_a().dimensionless_toughness();
    assert!((k - 0.3474).abs() < 5e-4, "K = {k}");
}

#[test]
fn negative_viscosity_names_the_key() {
    let p = KgdParameters {
        viscosity: -1.0,
        ..KgdParameters::scene_a()
    };
    assert!(matches!(
        p.validate(),
        Err(SceneError::Parameter {
            key: "viscosity",
            ..
        })
    ));
}
