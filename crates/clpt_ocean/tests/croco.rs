//! The real CROCO file (curvilinear C-grid, `angle`, `mask_rho`, sigma levels,
//! time in seconds without a reference date) against values computed
//! independently by `scripts/croco_expected.py` (netCDF4-python + numpy),
//! committed as `tests/data/croco_expected.json`.

use clpt_ocean::{GridKind, Layer, LoadOptions, OceanFile};
use serde_json::Value;

const CROCO: &[u8] = include_bytes!("data/croco_his.nc");
const EXPECTED: &str = include_str!("data/croco_expected.json");

fn load(layer: Layer) -> clpt_ocean::OceanField {
    let f = OceanFile::from_bytes(CROCO).expect("opens");
    f.load(&LoadOptions {
        layer,
        ..LoadOptions::default()
    })
    .expect("loads")
}

/// float32 data averaged and rotated in f64 by both sides: agreement to 1e-6 m/s.
const TOL_M_S: f64 = 1e-6;

#[test]
fn node_values_match_the_independent_computation() {
    let exp: Value = serde_json::from_str(EXPECTED).unwrap();
    let surface = load(Layer::Surface);
    let average = load(Layer::DepthAverage);
    assert_eq!(surface.kind, GridKind::CGrid);
    let mut nonzero = 0;
    for e in exp["node_values"].as_array().unwrap() {
        let f = |k: &str| e[k].as_f64().unwrap();
        let field = if e["layer"] == "surface" { &surface } else { &average };
        let (u, v) = field
            .velocity(f("t_unix_s"), f("lat_deg"), f("lon_deg"))
            .unwrap_or_else(|| panic!("water node {e}"));
        assert!(
            (u - f("u_east_m_s")).abs() < TOL_M_S && (v - f("v_north_m_s")).abs() < TOL_M_S,
            "{e}: got ({u}, {v})"
        );
        // The rotation by `angle` is a rotation: the grid-relative speed is kept.
        assert!((u.hypot(v) - f("grid_speed_m_s")).abs() < TOL_M_S, "{e}");
        if u.abs() > 1e-3 {
            nonzero += 1;
        }
    }
    assert!(nonzero >= 12, "the comparison must include moving water, got {nonzero}");
}

#[test]
fn cell_centres_locate_and_interpolate() {
    let exp: Value = serde_json::from_str(EXPECTED).unwrap();
    let field = load(Layer::Surface);
    for e in exp["cell_centres"].as_array().unwrap() {
        let f = |k: &str| e[k].as_f64().unwrap();
        // Field nodes are the interior rho points: file index minus one.
        let (fj, fi) = field.locate(f("lat_deg"), f("lon_deg")).expect("inside");
        assert!(
            (fj - (f("j") - 1.0)).abs() < 1e-6 && (fi - (f("i") - 1.0)).abs() < 1e-6,
            "{e}: ({fj}, {fi})"
        );
        let (u, v) = field.velocity(f("t_unix_s"), f("lat_deg"), f("lon_deg")).unwrap();
        assert!(
            (u - f("u_east_m_s")).abs() < TOL_M_S && (v - f("v_north_m_s")).abs() < TOL_M_S,
            "{e}"
        );
    }
}

#[test]
fn land_comes_from_mask_rho_and_times_from_1970() {
    let exp: Value = serde_json::from_str(EXPECTED).unwrap();
    let f = OceanFile::from_bytes(CROCO).unwrap();
    let info = f.inspect().unwrap();
    let shape = exp["interior_shape"].as_array().unwrap();
    assert_eq!(info.grid.ny as u64, shape[0].as_u64().unwrap());
    assert_eq!(info.grid.nx as u64, shape[1].as_u64().unwrap());
    let want = exp["interior_land_fraction"].as_f64().unwrap();
    assert!(
        (info.land.fraction - want).abs() < 1e-12,
        "{} vs {want}",
        info.land.fraction
    );
    // "second" without a reference date: seconds from 1970, with a warning.
    assert_eq!(info.times.first.as_deref(), Some("1970-01-01T00:00:00Z"));
    assert_eq!(info.times.last.as_deref(), Some("1970-01-04T00:00:00Z"));
    assert!(
        info.warnings.iter().any(|w| w.contains("no reference date")),
        "{:?}",
        info.warnings
    );
    assert!(info.notes.iter().any(|w| w.contains("angle")), "{:?}", info.notes);
    // A land rho point (mask 0) samples as land.
    let field = load(Layer::Surface);
    let mut land_hits = 0;
    for j in 0..field.ny {
        for i in 0..field.nx {
            if field.land[j * field.nx + i] {
                let (lon, lat) = field.node_lon_lat(j, i);
                assert_eq!(field.velocity(0.0, lat, lon), None);
                land_hits += 1;
            }
        }
    }
    assert!(land_hits > 100);
}

#[test]
fn depth_levels_per_node_from_the_bathymetry() {
    // The three sigma levels are the bottom ones; asking for 10 km depth picks the
    // deepest (index 0) everywhere, asking for 0 m the topmost (index 2, = surface).
    let deep = load(Layer::Depth(10_000.0));
    let shallow = load(Layer::Depth(0.0));
    let surface = load(Layer::Surface);
    assert_eq!(shallow.u_east_m_s, surface.u_east_m_s);
    assert_ne!(deep.u_east_m_s, surface.u_east_m_s);
}
