//! Layouts that real files have and the two synthetic products lack, on small
//! files written by `scripts/make_test_files.py`: a projected x/y grid with
//! 2-D latitude/longitude and grid-relative velocities (rotated by the grid's
//! own geometry, its grid-mapping attributes being wrong on purpose), and
//! packed integers whose missing value the packed type cannot hold (land then
//! comes from the mask alone).

use clpt_ocean::{GridKind, Layer, LoadOptions, OceanFile};
use rand::{Rng, SeedableRng};
use std::f64::consts::PI;

const PROJECTED: &[u8] = include_bytes!("data/projected.nc");
const PACKED_MASK: &[u8] = include_bytes!("data/packed_mask.nc");
const T_M2_S: f64 = 12.420_601_2 * 3600.0;
const T0_UNIX_S: f64 = 1_796_083_200.0;

fn analytic(t: f64, lat: f64, lon: f64) -> (f64, f64) {
    let (s, c) = (2.0 * PI * t / T_M2_S).sin_cos();
    (
        0.10 + 0.05 * (60.0 * (lon + 79.5)).to_radians().sin() + 0.12 * c,
        -0.03 + 0.04 * (90.0 * (lat - 33.0)).to_radians().cos() + 0.05 * s,
    )
}

fn is_land(lat: f64, lon: f64) -> bool {
    lat - (33.5 + (lon + 79.2) * 0.45 / 0.8) > 0.0
}

#[test]
fn projected_grid_is_rotated_by_its_geometry() {
    let file = OceanFile::from_bytes(PROJECTED).unwrap();
    let info = file.inspect().unwrap();
    assert_eq!(info.grid.kind, GridKind::Projected);
    assert!(info.times.steady);
    assert!(
        info.notes.iter().any(|n| n.contains("from its longitudes/latitudes")),
        "{:?}",
        info.notes
    );
    let field = file.load(&LoadOptions::default()).unwrap();
    // At the nodes: the analytic east/north (float32 storage: 1e-7 m/s), at any time (steady).
    let (mut water, mut land) = (0, 0);
    for j in 0..field.ny {
        for i in 0..field.nx {
            let (lon, lat) = field.node_lon_lat(j, i);
            if field.land[j * field.nx + i] {
                assert!(is_land(lat, lon));
                land += 1;
                continue;
            }
            assert!(!is_land(lat, lon));
            let idx = [(j as f64, i as f64)];
            let (u, v) = field
                .velocity_at_index(idx[0].0, idx[0].1, [(0, 1.0), (0, 0.0)])
                .unwrap_or((9.0, 9.0));
            let (eu, ev) = analytic(T0_UNIX_S, lat, lon);
            if (u, v) != (9.0, 9.0) {
                assert!(
                    (u - eu).abs() < 2e-7 && (v - ev).abs() < 2e-7,
                    "node ({j}, {i}): ({u}, {v}) vs ({eu}, {ev})"
                );
                water += 1;
            }
        }
    }
    assert!(water > 100 && land > 5, "{water} {land}");
    // Between nodes: bilinear in index space. A node is 3 km ≈ 0.0322° of longitude
    // and 0.027° of latitude; along either index both change by at most those, so
    // the error is at most (Δlon_i² + Δlon_j²)/8·max|u_lonlon| (and likewise for v).
    let dlon = 3.0 / (6371.0 * 33.5f64.to_radians().cos()) * 180.0 / PI;
    let dlat = 3.0 / 6371.0 * 180.0 / PI;
    let tol_u = 2.0 * dlon * dlon / 8.0 * 0.05 * 60f64.to_radians().powi(2) + 1e-6;
    let tol_v = 2.0 * dlat * dlat / 8.0 * 0.04 * 90f64.to_radians().powi(2) + 1e-6;
    let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
    let mut checked = 0;
    for _ in 0..3000 {
        let (lat, lon) = (33.3 + 0.4 * rng.random::<f64>(), -79.0 + 0.5 * rng.random::<f64>());
        let t = T0_UNIX_S + 1e6 * rng.random::<f64>();
        if let Some((u, v)) = field.velocity(t, lat, lon) {
            let (eu, ev) = analytic(T0_UNIX_S, lat, lon);
            assert!(
                (u - eu).abs() <= tol_u && (v - ev).abs() <= tol_v,
                "({lat}, {lon}): ({u}, {v}) vs ({eu}, {ev})"
            );
            assert!(!is_land(lat, lon));
            checked += 1;
        }
    }
    assert!(checked > 1000, "{checked}");
}

#[test]
fn packed_fill_that_int16_cannot_hold_leaves_land_to_the_mask() {
    let file = OceanFile::from_bytes(PACKED_MASK).unwrap();
    let info = file.inspect().unwrap();
    assert!(info.land.from.contains("mask"), "{}", info.land.from);
    let field = file
        .load(&LoadOptions {
            layer: Layer::Surface,
            ..LoadOptions::default()
        })
        .unwrap();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
    let (mut water, mut land) = (0, 0);
    for _ in 0..2000 {
        let (lat, lon) = (33.0 + rng.random::<f64>(), -79.5 + 1.5 * rng.random::<f64>());
        let t = T0_UNIX_S + 3600.0 * rng.random::<f64>();
        // The cell's nodes at the file's own coordinates (a node can lie on the coast line).
        let (fj, fi) = field.locate(lat, lon).unwrap();
        let (j, i) = (
            (fj.floor() as usize).min(field.ny - 2),
            (fi.floor() as usize).min(field.nx - 2),
        );
        let cell_land = [(0, 0), (1, 0), (0, 1), (1, 1)].iter().any(|(a, b)| {
            let (lo, la) = field.node_lon_lat(j + b, i + a);
            assert!(
                ((la - 33.0) / 0.1 - (j + b) as f64).abs() < 1e-9,
                "rows are 0.1° apart from 33°N"
            );
            is_land(la, lo)
        });
        match field.velocity(t, lat, lon) {
            None => {
                assert!(cell_land, "water at ({lat}, {lon}) read as land");
                land += 1;
            }
            Some((u, v)) => {
                assert!(!cell_land, "land at ({lat}, {lon}) read as water");
                // Packing (0.00025) + bilinear (0.1°) + linear over 1 h of M2 bounds.
                let om = 2.0 * PI / T_M2_S;
                let (a, b) = analytic(t, lat, lon);
                let tu =
                    0.00025 + 0.01 / 8.0 * 0.05 * 60f64.to_radians().powi(2) + 3600f64.powi(2) / 8.0 * 0.12 * om * om;
                let tv =
                    0.00025 + 0.01 / 8.0 * 0.04 * 90f64.to_radians().powi(2) + 3600f64.powi(2) / 8.0 * 0.05 * om * om;
                assert!(
                    (u - a).abs() <= tu + 1e-6 && (v - b).abs() <= tv + 1e-6,
                    "({u}, {v}) vs ({a}, {b})"
                );
                water += 1;
            }
        }
    }
    assert!(water > 500 && land > 200);
}

#[test]
fn c_grids_with_zero_or_rho_sized_staggered_coordinates() {
    // u at (j, i + ½), v at (j + ½, i) of a field linear in lon/lat, grid-relative on
    // a grid rotated 0.3 rad; lon_u/lat_u/lon_v/lat_v are all zero. Averaging to rho
    // points is exact for a linear field, so every water node gives the field itself.
    let (lat0, lon0) = (33.5, -78.75);
    for bytes in [
        &include_bytes!("data/cgrid_exact.nc")[..],
        &include_bytes!("data/cgrid_rho_sized.nc")[..],
    ] {
        let file = OceanFile::from_bytes(bytes).unwrap();
        let field = file.load(&LoadOptions::default()).unwrap();
        assert_eq!(field.kind, GridKind::CGrid);
        // Interior rho points of the 12 × 14 grid.
        assert_eq!((field.ny, field.nx), (10, 12));
        let mut checked = 0;
        for j in 0..field.ny {
            for i in 0..field.nx {
                let (lon, lat) = field.node_lon_lat(j, i);
                let Some((u, v)) = field.velocity(T0_UNIX_S, lat, lon) else {
                    continue;
                };
                let (eu, ev) = (0.1 + 0.5 * (lon - lon0), -0.05 + 0.3 * (lat - lat0));
                assert!(
                    (u - eu).abs() < 1e-6 && (v - ev).abs() < 1e-6,
                    "({j}, {i}): ({u}, {v}) vs ({eu}, {ev})"
                );
                checked += 1;
            }
        }
        assert!(checked > 80, "{checked}");
        // mask_rho rows 9–11, columns 0–2 are land: interior rows 8–9, columns 0–1.
        assert!(field.land[9 * field.nx] && field.land[8 * field.nx + 1] && !field.land[7 * field.nx + 2]);
    }
}
