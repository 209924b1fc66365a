//! The synthetic Copernicus-like (NetCDF-4, packed int16, deflate+shuffle) and
//! HYCOM-like (NetCDF-3, float32, 0–360 longitudes) files hold a known analytic
//! field with land; sampling must recover it to packing precision plus the
//! interpolation error bound derived below.
//!
//! The field (u east, v north, m/s; lon, lat in degrees; t in s since 1970; z
//! depth in m; angles in degrees inside the trigonometric functions):
//!   w = cos(2π t/T), T = 12.4206012 h
//!   u = (0.10 + 0.05 sin(60°(lon + 79.5)) + 0.12 w)(1 − z/200)
//!   v = (−0.03 + 0.04 cos(90°(lat − 33)) + 0.05 sin(2π t/T))(1 − z/200)
//! Land: lat − (33.5 + (lon + 79.2)·0.45/0.8) > 0 (at the nodes, as fill values).
//!
//! Error bound: u is A(lon) + B(t) (times a depth factor) and v is C(lat) + D(t),
//! so bilinear-in-space × linear-in-time interpolation errs by at most
//! h_lon²/8·max|A''| + Δt²/8·max|B''| (and likewise for v), plus the packing
//! error of the nodes (half a quantum), since the weights are convex.

use clpt_ocean::{Layer, LoadOptions, LonLatBox, OceanFile};
use rand::{Rng, SeedableRng};
use std::f64::consts::PI;

const CMEMS: &[u8] = include_bytes!("data/cmems-like-uovo.nc");
const HYCOM: &[u8] = include_bytes!("data/hycom-like-water-uv.nc");
const T_M2_S: f64 = 12.420_601_2 * 3600.0;
/// 2026-12-01T00:00:00Z.
const T0_UNIX_S: f64 = 1_796_083_200.0;

fn analytic(t: f64, lat: f64, lon: f64, z: f64) -> (f64, f64) {
    let w = (2.0 * PI * t / T_M2_S).cos();
    let s = (2.0 * PI * t / T_M2_S).sin();
    let f = 1.0 - z / 200.0;
    let u = (0.10 + 0.05 * (60.0 * (lon + 79.5)).to_radians().sin() + 0.12 * w) * f;
    let v = (-0.03 + 0.04 * (90.0 * (lat - 33.0)).to_radians().cos() + 0.05 * s) * f;
    (u, v)
}

fn is_land(lat: f64, lon: f64) -> bool {
    lat - (33.5 + (lon + 79.2) * 0.45 / 0.8) > 0.0
}

struct Product {
    bytes: &'static [u8],
    /// Grid spacing, degrees; first longitude (−180..180) and latitude.
    h_deg: f64,
    lon0: f64,
    lat0: f64,
    nx: usize,
    ny: usize,
    step_s: f64,
    times: usize,
    /// Half the packing quantum plus float rounding, m/s.
    packing_m_s: f64,
    depths_m: &'static [f64],
    /// The file writes longitudes in 0–360.
    lon_360: bool,
}

const CMEMS_P: Product = Product {
    bytes: CMEMS,
    h_deg: 0.05,
    lon0: -79.5,
    lat0: 33.0,
    nx: 31,
    ny: 21,
    step_s: 6.0 * 3600.0,
    times: 9,
    packing_m_s: 0.000_610_370_2 / 2.0 + 1e-6,
    depths_m: &[0.494, 5.078, 10.536],
    lon_360: false,
};

const HYCOM_P: Product = Product {
    bytes: HYCOM,
    h_deg: 0.1,
    lon0: -79.5,
    lat0: 33.0,
    nx: 16,
    ny: 11,
    step_s: 3.0 * 3600.0,
    times: 13,
    packing_m_s: 1e-6,
    depths_m: &[0.0, 10.0],
    lon_360: true,
};

impl Product {
    /// The bound on |interpolated − analytic| for a depth factor, at a time
    /// on (`on_time`) or between the file's times.
    fn tolerance(&self, depth_factor: f64, on_time: bool) -> (f64, f64) {
        let h = self.h_deg;
        let om = 2.0 * PI / T_M2_S;
        let dt2 = if on_time { 0.0 } else { self.step_s * self.step_s / 8.0 };
        let u_space = h * h / 8.0 * 0.05 * (60f64.to_radians()).powi(2);
        let v_space = h * h / 8.0 * 0.04 * (90f64.to_radians()).powi(2);
        (
            self.packing_m_s + depth_factor * (u_space + dt2 * 0.12 * om * om),
            self.packing_m_s + depth_factor * (v_space + dt2 * 0.05 * om * om),
        )
    }

    /// True when any node of the cell holding (lat, lon) is land.
    fn cell_has_land(&self, lat: f64, lon: f64) -> bool {
        let fi = ((lon - self.lon0) / self.h_deg)
            .floor()
            .clamp(0.0, (self.nx - 2) as f64);
        let fj = ((lat - self.lat0) / self.h_deg)
            .floor()
            .clamp(0.0, (self.ny - 2) as f64);
        [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)]
            .iter()
            .any(|(di, dj)| is_land(self.lat0 + (fj + dj) * self.h_deg, self.lon0 + (fi + di) * self.h_deg))
    }

    fn query_lon(&self, lon: f64, rng: &mut impl Rng) -> f64 {
        // Query in either convention: the answer must not depend on it.
        if self.lon_360 && rng.random_bool(0.5) {
            lon + 360.0
        } else {
            lon
        }
    }
}

fn check_recovery(p: &Product, layer: Layer, depth_factor: f64, seed: u64) {
    let file = OceanFile::from_bytes(p.bytes).expect("opens");
    let field = file
        .load(&LoadOptions {
            layer,
            ..LoadOptions::default()
        })
        .expect("loads");
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let (mut water, mut land) = (0, 0);
    let span_deg = p.h_deg * (p.nx - 1) as f64;
    let span_lat = p.h_deg * (p.ny - 1) as f64;
    let t_last = T0_UNIX_S + p.step_s * (p.times - 1) as f64;
    for n in 0..2000 {
        let lon = p.lon0 + rng.random::<f64>() * span_deg;
        let lat = p.lat0 + rng.random::<f64>() * span_lat;
        let on_time = n % 2 == 0;
        let t = if on_time {
            T0_UNIX_S + p.step_s * rng.random_range(0..p.times) as f64
        } else {
            T0_UNIX_S + rng.random::<f64>() * (t_last - T0_UNIX_S)
        };
        let got = field.velocity(t, lat, p.query_lon(lon, &mut rng));
        if p.cell_has_land(lat, lon) {
            assert_eq!(got, None, "land cell at ({lat}, {lon})");
            land += 1;
            continue;
        }
        let (u, v) = got.unwrap_or_else(|| panic!("water at ({lat}, {lon}), t {t}"));
        let (eu, ev) = layer_value(p, layer, t, lat, lon);
        let (tu, tv) = p.tolerance(depth_factor, on_time);
        assert!(
            (u - eu).abs() <= tu && (v - ev).abs() <= tv,
            "{layer} at ({lat}, {lon}), t {t}: got ({u}, {v}), want ({eu}, {ev}) ± ({tu}, {tv})"
        );
        water += 1;
    }
    assert!(water > 800 && land > 200, "water {water}, land {land}");
}

/// The analytic value of a layer: one level's depth, or the mean of the levels.
fn layer_value(p: &Product, layer: Layer, t: f64, lat: f64, lon: f64) -> (f64, f64) {
    match layer {
        Layer::DepthAverage => {
            let n = p.depths_m.len() as f64;
            p.depths_m.iter().fold((0.0, 0.0), |(a, b), &z| {
                let (u, v) = analytic(t, lat, lon, z);
                (a + u / n, b + v / n)
            })
        }
        Layer::Surface => analytic(t, lat, lon, p.depths_m[0]),
        Layer::Depth(d) => {
            let z = p
                .depths_m
                .iter()
                .copied()
                .min_by(|a, b| (a - d).abs().total_cmp(&(b - d).abs()))
                .unwrap();
            analytic(t, lat, lon, z)
        }
    }
}

#[test]
fn cmems_surface_recovers_the_analytic_field() {
    check_recovery(&CMEMS_P, Layer::Surface, 1.0, 1);
}

#[test]
fn cmems_depth_and_average_layers() {
    check_recovery(&CMEMS_P, Layer::Depth(9.0), 1.0, 2);
    check_recovery(&CMEMS_P, Layer::DepthAverage, 1.0, 3);
}

#[test]
fn hycom_surface_recovers_the_analytic_field_in_either_longitude_convention() {
    check_recovery(&HYCOM_P, Layer::Surface, 1.0, 4);
    check_recovery(&HYCOM_P, Layer::Depth(10.0), 1.0, 5);
}

#[test]
fn linear_in_time_between_the_file_times() {
    // Between two file times the value is the linear blend of the analytic
    // values at those times, to packing precision plus the spatial bound.
    let field = OceanFile::from_bytes(CMEMS)
        .unwrap()
        .load(&LoadOptions::default())
        .unwrap();
    let p = &CMEMS_P;
    let (tu, tv) = p.tolerance(1.0, true);
    let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
    let mut n = 0;
    while n < 300 {
        let (lat, lon) = (33.0 + rng.random::<f64>() * 0.3, -78.6 + rng.random::<f64>() * 0.5);
        if p.cell_has_land(lat, lon) {
            continue;
        }
        let k = rng.random_range(0..p.times - 1);
        let w = rng.random::<f64>();
        let (ta, tb) = (T0_UNIX_S + p.step_s * k as f64, T0_UNIX_S + p.step_s * (k + 1) as f64);
        let (ua, va) = analytic(ta, lat, lon, 0.494);
        let (ub, vb) = analytic(tb, lat, lon, 0.494);
        let (u, v) = field.velocity(ta + w * (tb - ta), lat, lon).unwrap();
        assert!((u - (ua + w * (ub - ua))).abs() <= tu && (v - (va + w * (vb - va))).abs() <= tv);
        n += 1;
    }
}

#[test]
fn outside_times_and_grid_are_empty() {
    for p in [&CMEMS_P, &HYCOM_P] {
        let field = OceanFile::from_bytes(p.bytes)
            .unwrap()
            .load(&LoadOptions::default())
            .unwrap();
        let t_last = T0_UNIX_S + p.step_s * (p.times - 1) as f64;
        let (lat, lon) = (33.1, -78.2);
        assert!(field.velocity(T0_UNIX_S, lat, lon).is_some());
        assert!(field.velocity(t_last, lat, lon).is_some());
        assert_eq!(field.velocity(T0_UNIX_S - 1.0, lat, lon), None);
        assert_eq!(field.velocity(t_last + 1.0, lat, lon), None);
        assert_eq!(field.velocity(T0_UNIX_S, 32.99, lon), None);
        assert_eq!(field.velocity(T0_UNIX_S, lat, -78.0 + 0.01), None);
        assert_eq!(field.velocity(T0_UNIX_S, lat, -79.5 - 0.01), None);
        assert_eq!(field.velocity(f64::NAN, lat, lon), None);
    }
}

#[test]
fn times_grid_and_land_are_reported() {
    let i = OceanFile::from_bytes(CMEMS).unwrap().inspect().unwrap();
    assert_eq!(i.velocity.u, "uo");
    assert!(
        i.velocity
            .found_by
            .starts_with("standard_name eastward_sea_water_velocity")
    );
    assert_eq!((i.times.count, i.times.step.as_deref()), (9, Some("PT6H")));
    assert_eq!(i.times.first.as_deref(), Some("2026-12-01T00:00:00Z"));
    assert_eq!(i.times.last.as_deref(), Some("2026-12-03T00:00:00Z"));
    assert_eq!((i.grid.ny, i.grid.nx), (21, 31));
    // Land nodes of the analytic coast line, counted independently.
    let land_nodes = (0..21)
        .flat_map(|j| (0..31).map(move |k| (j, k)))
        .filter(|&(j, k)| is_land(33.0 + 0.05 * j as f64, -79.5 + 0.05 * k as f64))
        .count();
    assert!(
        (i.land.fraction - land_nodes as f64 / 651.0).abs() < 1e-12,
        "{}",
        i.land.fraction
    );

    let h = OceanFile::from_bytes(HYCOM).unwrap().inspect().unwrap();
    assert_eq!(h.velocity.u, "water_u");
    assert_eq!(h.velocity.found_by, "name water_u/water_v");
    assert_eq!((h.times.count, h.times.step.as_deref()), (13, Some("PT3H")));
    assert_eq!(h.times.first.as_deref(), Some("2026-12-01T00:00:00Z"));
    assert_eq!(h.times.last.as_deref(), Some("2026-12-02T12:00:00Z"));
    // 280.5–282.0 east is 79.5–78.0 west.
    assert_eq!((h.grid.lon_min_deg, h.grid.lon_max_deg), (-79.5, -78.0));
}

#[test]
fn a_region_and_window_read_only_their_part() {
    let file = OceanFile::from_bytes(CMEMS).unwrap();
    let full = file.load(&LoadOptions::default()).unwrap();
    let part = file
        .load(&LoadOptions {
            region: Some(LonLatBox {
                lon_min_deg: -78.825,
                lon_max_deg: -78.475,
                lat_min_deg: 33.075,
                lat_max_deg: 33.325,
            }),
            time_window_unix_s: Some((T0_UNIX_S + 7.0 * 3600.0, T0_UNIX_S + 11.0 * 3600.0)),
            ..LoadOptions::default()
        })
        .unwrap();
    // The box holds the nodes −78.8…−78.5 and 33.1…33.3 (7 × 5 at 0.05°), plus one
    // around: 9 × 7; the window 7–11 h is bracketed by the times 6 h and 12 h.
    assert_eq!((part.nx, part.ny, part.times_unix_s.len()), (9, 7, 2));
    let mut rng = rand_pcg::Pcg64::seed_from_u64(9);
    for _ in 0..200 {
        let (lat, lon) = (33.1 + 0.2 * rng.random::<f64>(), -78.8 + 0.3 * rng.random::<f64>());
        let t = T0_UNIX_S + (7.0 + 4.0 * rng.random::<f64>()) * 3600.0;
        let (a, b) = (part.velocity(t, lat, lon), full.velocity(t, lat, lon));
        assert_eq!(a.is_some(), b.is_some());
        if let (Some(a), Some(b)) = (a, b) {
            assert!((a.0 - b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-12, "{a:?} vs {b:?}");
        }
    }
}
