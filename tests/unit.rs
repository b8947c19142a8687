//! Unit tests of the root package's output writers and comparison helpers.
use hydrofrac::compare::{log_log_slope, max_abs_relative_error};
use hydrofrac::output::{CsvTable, LinePlot, Series, SeriesStyle, VtkField, write_vtk};

fn scratch(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("hydrofrac-unit-{}-{name}", std::process::id()))
}

#[test]
fn csv_keeps_full_precision_and_rejects_ragged_rows() {
    let mut t = CsvTable::new(["t_s", "half_length_m"]);
    t.push(vec![0.1, 1.0 / 3.0]).unwrap();
    assert!(t.push(vec![1.0]).is_err());
    let text = t.to_csv();
    let value: f64 = text
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(value, 1.0 / 3.0);
    // a missing (non-finite) value is an empty field, never NaN
    t.push(vec![0.2, f64::NAN]).unwrap();
    let last = t.to_csv().lines().last().unwrap().to_string();
    assert_eq!(last, "2e-1,");
}

#[test]
fn vtk_lists_every_point_and_cell() {
    let p = scratch("mesh.vtk");
    let pts = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]];
    let tri = [[0, 1, 2], [1, 3, 2]];
    let u = [[0.0; 2]; 4];
    write_vtk(
        &p,
        &pts,
        &tri,
        &[[1, 2]],
        &[
            VtkField::PointVector("u", &u),
            VtkField::CellScalar("d", &[0.0, 1.0, 2.0]),
        ],
    )
    .unwrap();
    let text = std::fs::read_to_string(&p).unwrap();
    assert!(text.contains("POINTS 4 double"));
    assert!(text.contains("CELLS 3 11"));
    assert!(text.contains("CELL_DATA 3"));
    // A field of the wrong length is an error, not a corrupt file.
    assert!(write_vtk(&p, &pts, &tri, &[], &[VtkField::PointScalar("p", &[1.0])]).is_err());
    std::fs::remove_file(p).ok();
}

#[test]
fn svg_plot_is_written() {
    let p = scratch("plot.svg");
    let plot = LinePlot {
        title: "t".into(),
        x_label: "x".into(),
        y_label: "y".into(),
        log_log: true,
        series: vec![Series {
            label: "a".into(),
            points: vec![(1.0, 1.0), (10.0, 4.0)],
            style: SeriesStyle::Line,
        }],
    };
    plot.write_svg(&p).unwrap();
    assert!(std::fs::read_to_string(&p).unwrap().starts_with("<svg"));
    std::fs::remove_file(p).ok();
}

#[test]
fn slope_of_power_law_is_recovered_and_errors_are_relative() {
    let t: Vec<f64> = (1..10).map(|i| i as f64).collect();
    let w: Vec<f64> = t.iter().map(|t| 2.0 * t.powf(-1.0 / 3.0)).collect();
    assert!((log_log_slope(&t, &w).unwrap() + 1.0 / 3.0).abs() < 1e-12);
    assert!(log_log_slope(&[1.0], &[1.0]).is_none());
    assert!((max_abs_relative_error(&[1.1, 0.95], &[1.0, 1.0]) - 0.1).abs() < 1e-12);
}

#[test]
fn every_shipped_scene_file_loads_and_validates() {
    use hydrofrac::scene::SceneSpec;
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut n = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let spec =
                SceneSpec::from_file(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            // The effective parameters round-trip through scene.toml unchanged.
            assert_eq!(
                SceneSpec::from_toml_str(&spec.to_toml_string()).unwrap(),
                spec
            );
            n += 1;
        }
    }
    assert!(
        n >= 4,
        "expected the scene files A, B and the two seed Table 1 cases"
    );
}

#[test]
fn scene_dimensionless_toughness_matches_kgd_reference_table() {
    // kgd.md §6 and §7.2: K = 0.3474 (A, seed G_c = 1 N/m) and 1.5535 (B, seed G_c = 20 N/m).
    use hydrofrac::scene::SceneSpec;
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    for (file, k) in [
        ("scene_a.toml", 0.3474),
        ("seed_table1_g1.toml", 0.3474),
        ("scene_b.toml", 1.5535),
        ("seed_table1_g20.toml", 1.5535),
    ] {
        let spec = SceneSpec::from_file(&dir.join(file)).unwrap();
        let got = spec.dimensionless_toughness();
        assert!((got - k).abs() < 2e-4, "{file}: K = {got}, expected {k}");
    }
}

#[test]
fn bad_scene_values_name_their_key() {
    use hydrofrac::SceneError;
    use hydrofrac::scene::SceneSpec;
    let text = include_str!("../scenes/scene_a.toml");
    let negative_viscosity = text.replace("viscosity = 1.0 ", "viscosity = -1.0 ");
    assert!(matches!(
        SceneSpec::from_toml_str(&negative_viscosity),
        Err(SceneError::Parameter {
            key: "fluid.viscosity",
            ..
        })
    ));
    let zero_rate = text.replace("rate = 2.0e-4", "rate = 0.0");
    assert!(matches!(
        SceneSpec::from_toml_str(&zero_rate),
        Err(SceneError::Parameter {
            key: "injection.rate",
            ..
        })
    ));
    // lattice.substeps takes "interpolated" or "last_loads"
    let lattice_text = include_str!("../scenes/scene_a_seed_lag_lattice_fast.toml");
    let spec = SceneSpec::from_toml_str(lattice_text).unwrap();
    assert_eq!(
        spec.lattice.substeps,
        hydrofrac::scene::LatticeSubsteps::LastLoads
    );
    let bad = lattice_text.replace("substeps = \"last_loads\"", "substeps = \"average\"");
    assert!(matches!(
        SceneSpec::from_toml_str(&bad),
        Err(SceneError::Toml { .. })
    ));
    let typo = text.replace("grading =", "gradding =");
    match SceneSpec::from_toml_str(&typo) {
        Err(SceneError::Toml { message }) => assert!(message.contains("gradding"), "{message}"),
        other => panic!("expected a TOML error, got {other:?}"),
    }
    // the lattice's geometry tolerance lies in [0, 0.5] cells, its tip zone and band margin
    // are finite lengths >= 0 cells, its smallest fluid fraction lies in [0, 0.5), its TRT
    // magic parameter is finite and > 0: a valid
    // value is read back, a bad one is a typed error naming the key (the scene's own line of
    // that key, if any, is dropped first)
    let lattice = include_str!("../scenes/scene_a_lattice.toml");
    for (name, value, ok) in [
        ("geometry_tolerance", "0.002", true),
        ("geometry_tolerance", "0.7", false),
        ("geometry_tolerance", "-0.1", false),
        ("tip_zone", "8.0", true),
        ("tip_zone", "-1.0", false),
        ("tip_zone", "inf", false),
        ("min_fluid_fraction", "0.01", true),
        ("min_fluid_fraction", "0.5", false),
        ("min_fluid_fraction", "-0.01", false),
        ("band_margin", "16.0", true),
        ("band_margin", "-1.0", false),
        ("band_margin", "nan", false),
        ("trt_magic", "0.01", true),
        ("trt_magic", "0.0", false),
        ("trt_magic", "inf", false),
    ] {
        let own = format!("{name} = ");
        let t: String = lattice
            .lines()
            .filter(|l| !l.starts_with(&own))
            .map(|l| format!("{l}\n"))
            .collect();
        let t = t.replace(
            "lattice_steps_per_fem_step = 2",
            &format!("lattice_steps_per_fem_step = 2\n{name} = {value}"),
        );
        let r = SceneSpec::from_toml_str(&t);
        let field = |s: &SceneSpec| match name {
            "tip_zone" => s.lattice.tip_zone,
            "min_fluid_fraction" => s.lattice.min_fluid_fraction,
            "band_margin" => s.lattice.band_margin,
            "trt_magic" => s.lattice.trt_magic,
            _ => s.lattice.geometry_tolerance,
        };
        match (ok, &r) {
            (true, Ok(s)) => assert_eq!(field(s), value.parse::<f64>().unwrap()),
            (false, Err(SceneError::Parameter { key, .. }))
                if *key == format!("lattice.{name}") => {}
            _ => panic!("{name} = {value}: {r:?}"),
        }
    }
}
