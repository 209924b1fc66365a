//! Projection onto a scenario's local metres: exact for 1-D lon/lat grids,
//! resampled at about the native resolution for curvilinear ones; and the
//! resolving of a scenario's NetCDF references with refusals that name the field.

use clpt_engine::Scenario;
use clpt_engine::base::geom::{GeoOrigin, Vec2};
use clpt_engine::flows::flow::{ModelFlow, OutsidePolicy};
use clpt_engine::simulation::simulate::simulate_prepared;
use clpt_ocean::{LoadOptions, OceanFile, resolve, to_gridded};
use rand::{Rng, SeedableRng};
use std::f64::consts::PI;

const CMEMS: &[u8] = include_bytes!("data/cmems-like-uovo.nc");
const HYCOM: &[u8] = include_bytes!("data/hycom-like-water-uv.nc");
const PROJECTED: &[u8] = include_bytes!("data/projected.nc");
const T0_UNIX_S: f64 = 1_796_083_200.0;
const ORIGIN: GeoOrigin = GeoOrigin {
    lat_deg: 33.3,
    lon_deg: -78.6,
};

#[test]
fn rectilinear_grids_map_node_for_node() {
    for bytes in [CMEMS, HYCOM] {
        let field = OceanFile::from_bytes(bytes)
            .unwrap()
            .load(&LoadOptions::default())
            .unwrap();
        let t0 = T0_UNIX_S + 6.0 * 3600.0;
        let g = to_gridded(&field, &ORIGIN, t0, OutsidePolicy::Error).unwrap();
        assert_eq!((g.x_m.len(), g.y_m.len()), (field.nx, field.ny));
        assert_eq!(g.t_s[0], -6.0 * 3600.0);
        let flow = ModelFlow::Gridded(g).field("model_flow", 3600.0).unwrap();
        let mut rng = rand_pcg::Pcg64::seed_from_u64(11);
        let mut n = 0;
        for _ in 0..500 {
            let (lat, lon) = (33.0 + rng.random::<f64>(), -79.5 + 1.5 * rng.random::<f64>());
            let t = 20_000.0 * rng.random::<f64>();
            let p = ORIGIN.local_from_lat_lon(lat, lon);
            // Bilinear in lon/lat is bilinear in x/y: the same value wherever the file has water.
            if let Some((u, v)) = field.velocity(t0 + t, lat, lon) {
                let s = flow.sample(p, t);
                assert!(
                    (s.velocity - Vec2::new(u, v)).norm() < 1e-9,
                    "{lat} {lon} t {t}: {:?} vs ({u}, {v})",
                    s.velocity
                );
                n += 1;
            } else {
                // Land somewhere in the cell: the engine's nearest node may be water or land,
                // but the interpolant stays finite.
                assert!(flow.sample(p, t).velocity.iter().all(|x| x.is_finite()));
            }
        }
        assert!(n > 250);
        // Land at the nodes is the file's land.
        for j in 0..field.ny {
            for i in 0..field.nx {
                let (lon, lat) = field.node_lon_lat(j, i);
                assert_eq!(
                    flow.is_land(ORIGIN.local_from_lat_lon(lat, lon)),
                    field.land[j * field.nx + i]
                );
            }
        }
    }
}

#[test]
fn curvilinear_grids_are_resampled_at_their_resolution() {
    let field = OceanFile::from_bytes(PROJECTED)
        .unwrap()
        .load(&LoadOptions::default())
        .unwrap();
    let g = to_gridded(&field, &ORIGIN, T0_UNIX_S, OutsidePolicy::Clamp).unwrap();
    // The projected grid's nodes are 3 km apart in both directions.
    let dx = g.x_m[1] - g.x_m[0];
    assert!((dx - 3000.0).abs() < 30.0, "{dx}");
    assert!((g.y_m[1] - g.y_m[0] - dx).abs() < 1e-6);
    let flow = ModelFlow::Gridded(g).field("model_flow", 3600.0).unwrap();
    // Against the analytic field: the resampled nodes carry the file's bilinear
    // value (error ≤ E = the bound of tests/layouts.rs) and the engine interpolates
    // them bilinearly again at 3 km (another E at most): 2E.
    let dlon = 3.0 / (6371.0 * 33.5f64.to_radians().cos()) * 180.0 / PI;
    let dlat = 3.0 / 6371.0 * 180.0 / PI;
    let tol_u = 2.0 * (2.0 * dlon * dlon / 8.0 * 0.05 * 60f64.to_radians().powi(2) + 1e-6);
    let tol_v = 2.0 * (2.0 * dlat * dlat / 8.0 * 0.04 * 90f64.to_radians().powi(2) + 1e-6);
    let t_m2 = 12.420_601_2 * 3600.0;
    let (s0, c0) = (2.0 * PI * T0_UNIX_S / t_m2).sin_cos();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(12);
    let mut n = 0;
    for _ in 0..2000 {
        let (lat, lon) = (33.3 + 0.4 * rng.random::<f64>(), -79.0 + 0.5 * rng.random::<f64>());
        let p = ORIGIN.local_from_lat_lon(lat, lon);
        // Only where the file has water in the whole neighbourhood (no land node within 6 km).
        let clear = (-2..=2).all(|a| {
            (-2..=2).all(|b| {
                let q = p + Vec2::new(a as f64 * 3000.0, b as f64 * 3000.0);
                let (la, lo) = ORIGIN.lat_lon_from_local(q);
                field.velocity(T0_UNIX_S, la, lo).is_some()
            })
        });
        if !clear {
            continue;
        }
        let s = flow.sample(p, 0.0);
        let eu = 0.10 + 0.05 * (60.0 * (lon + 79.5)).to_radians().sin() + 0.12 * c0;
        let ev = -0.03 + 0.04 * (90.0 * (lat - 33.0)).to_radians().cos() + 0.05 * s0;
        assert!(
            (s.velocity.x - eu).abs() <= tol_u && (s.velocity.y - ev).abs() <= tol_v,
            "({lat}, {lon}): {:?} vs ({eu}, {ev})",
            s.velocity
        );
        assert!(!flow.is_land(p));
        n += 1;
    }
    assert!(n > 300, "{n}");
}

fn scenario(model: &str, extra: &str) -> Scenario {
    let text = format!(
        r#"{{"speed": 0.3, "start": [-8000, -6000], "goal": [8000, 4000],
        "origin": {{"lat_deg": 33.3, "lon_deg": -78.6}},
        "model_flow": {{"kind": "netcdf", "path": "{model}" {extra}}},
        "bias": {{"kind": "constant", "velocity": [0.02, 0.0]}},
        "duration_s": 86400, "dt_s": 60}}"#
    );
    Scenario::from_json(&text).unwrap()
}

fn files(p: &str) -> Result<Vec<u8>, String> {
    match p {
        "cmems.nc" => Ok(CMEMS.to_vec()),
        "hycom.nc" => Ok(HYCOM.to_vec()),
        "projected.nc" => Ok(PROJECTED.to_vec()),
        other => Err(format!("{other}: no such file")),
    }
}

#[test]
fn resolve_loads_and_projects_a_scenario_reference() {
    let s = scenario("cmems.nc", r#", "start_time": "2026-12-01T06:00:00Z""#);
    let res = resolve(&s, &mut files).unwrap();
    let g = res.flows.values().next().unwrap();
    // t = 0 is 06:00; the window 06:00–30:00 is bracketed by the file's 6-hourly times.
    assert_eq!(g.t_s.first(), Some(&0.0));
    assert_eq!(g.t_s.last(), Some(&86_400.0));
    assert_eq!(g.t_s.len(), 5);
    let run = simulate_prepared(&s.prepare_with(&res).unwrap()).unwrap();
    assert!(run.arrival_virtual_s.is_some());
    // Default start: the file's first time.
    let s = scenario("hycom.nc", "");
    let g = resolve(&s, &mut files).unwrap().flows.into_values().next().unwrap();
    assert_eq!(g.t_s[0], 0.0);
}

#[test]
fn resolve_refusals_name_the_field() {
    for (model, extra, field, needle) in [
        ("missing.nc", "", "model_flow.path", "no such file"),
        (
            "cmems.nc",
            r#", "start_time": "2026-12-02T06:00:00Z""#,
            "model_flow.start_time",
            "not inside the file's times",
        ),
        (
            "cmems.nc",
            r#", "start_time": "yesterday""#,
            "model_flow.start_time",
            "ISO 8601",
        ),
        ("cmems.nc", r#", "u": "uo", "v": "nope""#, "model_flow.v", "nope"),
        ("cmems.nc", r#", "layer": "depth:5000""#, "", ""),
    ] {
        let s = scenario(model, extra);
        match resolve(&s, &mut files) {
            Err(e) => {
                assert_eq!(e.field(), field, "{e}");
                assert!(e.to_string().contains(needle), "{e}");
            }
            Ok(_) => assert!(field.is_empty(), "{model} {extra} accepted"),
        }
    }
    let mut s = scenario("cmems.nc", "");
    s.origin = None;
    assert_eq!(resolve(&s, &mut files).unwrap_err().field(), "origin");
}
