//! The NGDAC reader on the six synthetic profile files: every value equal to
//! an independent reading (netCDF4-python, `data/ngdac/expected.py` →
//! `expected.json`), the depth-averaged currents equal to the analytic field
//! of `data/ngdac/README.md` to the files' 1 cm/s noise, and the edge cases
//! of the format (QC flags, deep ends, fill values, NetCDF-4, CF time units).

use clpt_glider::{Current, Deployment, Position, read_file, read_files};
use serde_json::Value;

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/ngdac");
const MADE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/made");

fn expected() -> Value {
    serde_json::from_str(include_str!("data/ngdac/expected.json")).unwrap()
}

fn files() -> Vec<(String, Vec<u8>)> {
    expected()["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| {
            let name = f.as_str().unwrap().to_string();
            let bytes = std::fs::read(format!("{DIR}/{name}")).unwrap();
            (name, bytes)
        })
        .collect()
}

fn read_all(files: &[(String, Vec<u8>)]) -> Deployment {
    read_files(files.iter().map(|(n, b)| (n.as_str(), b.as_slice()))).unwrap()
}

fn positions(v: &Value) -> Vec<Position> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|p| Position {
            t_unix_s: p["t_unix_s"].as_f64().unwrap(),
            lat_deg: p["lat_deg"].as_f64().unwrap(),
            lon_deg: p["lon_deg"].as_f64().unwrap(),
        })
        .collect()
}

fn currents(v: &Value) -> Vec<Current> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|c| Current {
            t_unix_s: c["t_unix_s"].as_f64().unwrap(),
            lat_deg: c["lat_deg"].as_f64().unwrap(),
            lon_deg: c["lon_deg"].as_f64().unwrap(),
            u_m_s: c["u_m_s"].as_f64().unwrap(),
            v_m_s: c["v_m_s"].as_f64().unwrap(),
        })
        .collect()
}

#[test]
fn six_files_read_exactly_as_netcdf4_python_reads_them() {
    let want = expected();
    let d = read_all(&files());
    // Bit for bit: both readers return the stored doubles.
    assert_eq!(d.positions, positions(&want["positions"]));
    assert_eq!(d.fixes, positions(&want["fixes"]));
    assert_eq!(d.currents, currents(&want["currents"]));
    assert_eq!(d.positions.len(), 72);
    assert_eq!(d.fixes.len(), 12, "the first and last point of each of the 6 profiles");
    assert_eq!(d.currents.len(), 6);
    assert!(d.warnings.is_empty(), "{:?}", d.warnings);
}

#[test]
fn order_of_the_files_and_repeated_files_do_not_matter() {
    let fs = files();
    let want = read_all(&fs);
    let mut shuffled: Vec<(String, Vec<u8>)> = fs.iter().rev().cloned().collect();
    // The same profile delivered twice (e.g. a real-time and a delayed copy).
    shuffled.push(fs[2].clone());
    shuffled.insert(0, fs[4].clone());
    let d = read_all(&shuffled);
    assert_eq!(d.positions, want.positions);
    assert_eq!(d.fixes, want.fixes);
    assert_eq!(d.currents, want.currents);
    assert!(
        d.warnings.iter().any(|w| w.contains("removed 24 duplicate positions")),
        "{:?}",
        d.warnings
    );
    assert!(
        d.warnings
            .iter()
            .any(|w| w.contains("removed 2 duplicate depth-averaged currents"))
    );
    assert!(d.positions.windows(2).all(|w| w[0].t_unix_s < w[1].t_unix_s));
}

/// The analytic field of `data/ngdac/README.md` at z = 0.
fn analytic(c: &Current) -> (f64, f64) {
    let period_s = 12.420_601_2 * 3600.0;
    let phase = std::f64::consts::TAU * c.t_unix_s / period_s;
    let u = 0.10 + 0.05 * (60.0 * (c.lon_deg + 79.5)).to_radians().sin() + 0.12 * phase.cos();
    let v = -0.03 + 0.04 * (90.0 * (c.lat_deg - 33.0)).to_radians().cos() + 0.05 * phase.sin();
    (u, v)
}

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|a| a * a).sum::<f64>() / x.len() as f64).sqrt()
}

#[test]
fn depth_averaged_currents_are_the_analytic_field_to_the_noise() {
    let d = read_all(&files());
    let (mut ru, mut rv, mut swapped, mut flipped) = (vec![], vec![], vec![], vec![]);
    for c in &d.currents {
        let (u, v) = analytic(c);
        ru.push(c.u_m_s - u);
        rv.push(c.v_m_s - v);
        swapped.push(c.v_m_s - u);
        flipped.push(-c.u_m_s - u);
    }
    let (su, sv) = (rms(&ru), rms(&rv));
    // The files' noise is ~1 cm/s per component: 6 samples give 0.36 and 0.83 cm/s here.
    assert!(su < 0.02 && sv < 0.02, "residual RMS u {su}, v {sv} m/s");
    let vector = su.hypot(sv);
    assert!((0.002..0.02).contains(&vector), "vector residual RMS {vector} m/s");
    // What a reader that swapped u and v, or flipped a sign, would see instead.
    assert!(rms(&swapped) > 0.1 && rms(&flipped) > 0.1);
}

#[test]
fn netcdf4_copy_with_time_in_hours_reads_the_same_profile() {
    let classic = read_file("a.nc", &files()[0].1).unwrap();
    let nc4 = read_file("nc4_copy.nc", &std::fs::read(format!("{MADE}/nc4_copy.nc")).unwrap()).unwrap();
    assert_eq!(nc4.positions.len(), classic.positions.len());
    for (a, b) in nc4.positions.iter().zip(&classic.positions) {
        // Hours since 2026-12-01 in a double: a few microseconds of rounding.
        assert!(
            (a.t_unix_s - b.t_unix_s).abs() < 1e-3,
            "{} vs {}",
            a.t_unix_s,
            b.t_unix_s
        );
        assert_eq!((a.lat_deg, a.lon_deg), (b.lat_deg, b.lon_deg));
    }
    assert_eq!(nc4.currents, classic.currents);
    assert_eq!(nc4.fixes.len(), 2);
}

#[test]
fn qc_flags_choose_the_fixes_and_drop_bad_positions() {
    let d = read_file("qc_flags.nc", &std::fs::read(format!("{MADE}/qc_flags.nc")).unwrap()).unwrap();
    let all = read_file("a.nc", &files()[0].1).unwrap();
    // Index 3 is flagged bad (4): skipped; the rest are positions.
    assert_eq!(d.positions.len(), 11);
    assert!(!d.positions.contains(&all.positions[3]));
    // Only the points not flagged interpolated (8) are fixes: the two ends.
    assert_eq!(d.fixes, vec![all.positions[0], all.positions[11]]);
    assert!(
        d.warnings.iter().any(|w| w.contains("skipped 1 positions flagged bad")),
        "{:?}",
        d.warnings
    );
}

#[test]
fn ends_below_the_surface_are_not_fixes() {
    let d = read_file("deep_ends.nc", &std::fs::read(format!("{MADE}/deep_ends.nc")).unwrap()).unwrap();
    assert_eq!(d.positions.len(), 12);
    assert!(d.fixes.is_empty(), "depth 5 m at both ends: {:?}", d.fixes);
}

#[test]
fn a_profile_without_a_current_is_read_with_a_warning() {
    let d = read_file("uv_fill.nc", &std::fs::read(format!("{MADE}/uv_fill.nc")).unwrap()).unwrap();
    assert_eq!(d.positions.len(), 12);
    assert!(d.currents.is_empty());
    assert_eq!(d.warnings.len(), 1, "{:?}", d.warnings);
    assert!(d.warnings[0].contains("no depth-averaged current") && d.warnings[0].contains("uv_fill.nc"));
}
