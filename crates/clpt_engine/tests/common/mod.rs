//! Helpers shared by the land tests: coastline files written from the
//! format's spec (docs/coast.md), independently of the decoder, and a gridded
//! flow with a land mask.

#![allow(dead_code)] // each test binary uses some of them

use clpt_engine::Scenario;
use clpt_engine::base::geom::{GeoOrigin, Vec2};
use clpt_engine::land::Land;
use clpt_engine::presets::PresetId;
use std::sync::Arc;

/// A header and payload written from the spec in docs/coast.md (independent of the decoder).
pub fn encode(polygons: &[Vec<Vec<[u32; 2]>>], lon0: f64, lat0: f64, step: f64) -> Vec<u8> {
    fn varint(mut v: u64, out: &mut Vec<u8>) {
        loop {
            let b = (v & 0x7f) as u8;
            v >>= 7;
            if v == 0 {
                out.push(b);
                return;
            }
            out.push(b | 0x80);
        }
    }
    let zz = |d: i64| ((d << 1) ^ (d >> 63)) as u64;
    let mut payload = Vec::new();
    let (mut rings, mut points) = (0u32, 0u32);
    for poly in polygons {
        varint(poly.len() as u64, &mut payload);
        for ring in poly {
            rings += 1;
            points += ring.len() as u32;
            varint(ring.len() as u64, &mut payload);
            varint(ring[0][0] as u64, &mut payload);
            varint(ring[0][1] as u64, &mut payload);
            for w in ring.windows(2) {
                varint(zz(w[1][0] as i64 - w[0][0] as i64), &mut payload);
                varint(zz(w[1][1] as i64 - w[0][1] as i64), &mut payload);
            }
        }
    }
    let mut out = Vec::new();
    out.extend_from_slice(b"CLPTLAND");
    out.extend_from_slice(&1u16.to_le_bytes());
    out.extend_from_slice(&64u16.to_le_bytes());
    out.extend_from_slice(&10_000_000u32.to_le_bytes());
    for v in [lon0, lat0, step, step] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    for v in [polygons.len() as u32, rings, points, crc32fast::hash(&payload)] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out.extend_from_slice(&payload);
    out
}

/// An origin, and a land polygon given in its local metres, quantized to a
/// 1e-5 degree grid; returns the land and the vertices' exact local positions.
pub fn synthetic_land(origin: GeoOrigin, local_ring: &[Vec2]) -> (Arc<Land>, Vec<Vec2>) {
    let (lon0, lat0, step) = (-80.0, 32.0, 1e-5);
    let ring: Vec<[u32; 2]> = local_ring
        .iter()
        .map(|p| {
            let (lat, lon) = origin.lat_lon_from_local(*p);
            [
                ((lon - lon0) / step).round() as u32,
                ((lat - lat0) / step).round() as u32,
            ]
        })
        .collect();
    let exact = ring
        .iter()
        .map(|q| origin.local_from_lat_lon(lat0 + q[1] as f64 * step, lon0 + q[0] as f64 * step))
        .collect();
    let bytes = encode(&[vec![ring]], lon0, lat0, step);
    (Arc::new(Land::from_bytes(&bytes).unwrap()), exact)
}

/// East-going flow of 0.15 m/s on a 1 km grid whose nodes at x ≥ 5 km are land (zero velocity).
pub fn masked_scenario() -> Scenario {
    let x_m: Vec<f64> = (-31..=10).map(|i| i as f64 * 1000.0).collect();
    let y_m = vec![-5000.0, 0.0, 5000.0];
    let land: Vec<Vec<bool>> = y_m.iter().map(|_| x_m.iter().map(|&x| x >= 5000.0).collect()).collect();
    let u: Vec<Vec<f64>> = land
        .iter()
        .map(|row| row.iter().map(|&l| if l { 0.0 } else { 0.15 }).collect())
        .collect();
    let v = vec![vec![0.0; x_m.len()]; y_m.len()];
    let mut s = PresetId::Simulation1.scenario();
    s.model_flow = serde_json::from_value(serde_json::json!({
        "kind": "gridded", "x_m": x_m, "y_m": y_m, "t_s": [0.0], "u": [u], "v": [v], "land": land
    }))
    .unwrap();
    s.start = [0.0, 0.0];
    s.goal = [-30_000.0, 0.0];
    // The real vehicle: −0.24 (toward the goal) + 0.15 (flow) + 0.2 (bias) = +0.11 m/s east.
    s.bias = clpt_engine::Bias::Constant { velocity: [0.2, 0.0] };
    s.duration_s = 14.0 * 3600.0;
    s
}

/// The origin of the synthetic islands, off Long Bay.
pub const ORIGIN: GeoOrigin = GeoOrigin {
    lat_deg: 33.4,
    lon_deg: -78.55,
};

/// An island 6 km wide and 10 km tall whose west coast slants (x = −11 km at y = 0), local metres.
pub const ISLAND: [Vec2; 4] = [
    Vec2::new(-12_000.0, -5_000.0),
    Vec2::new(-6_000.0, -5_000.0),
    Vec2::new(-6_000.0, 5_000.0),
    Vec2::new(-10_000.0, 5_000.0),
];
