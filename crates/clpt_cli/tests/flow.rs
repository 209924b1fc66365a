//! `clpt flow inspect|sample` end to end on the committed NetCDF test files of
//! clpt_ocean: the report, the sampled analytic field (within the derived
//! interpolation bound of crates/clpt_ocean/tests/analytic.rs), empty cells
//! on land, outside the grid and outside the times, and one-line errors.

use std::f64::consts::PI;
use std::process::{Command, Output};

fn data(name: &str) -> String {
    format!("{}/../clpt_ocean/tests/data/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn clpt(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_clpt"))
        .args(args)
        .output()
        .expect("runs")
}

fn assert_one_line_error(out: &Output, needle: &str) {
    assert!(!out.status.success(), "should fail");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "one line on stderr: {err}");
    assert!(err.contains(needle), "stderr lacks {needle:?}: {err}");
}

const T_M2_S: f64 = 12.420_601_2 * 3600.0;
const T0_UNIX_S: f64 = 1_796_083_200.0;

fn analytic(t: f64, lat: f64, lon: f64, z: f64) -> (f64, f64) {
    let (s, c) = (2.0 * PI * t / T_M2_S).sin_cos();
    let f = 1.0 - z / 200.0;
    (
        (0.10 + 0.05 * (60.0 * (lon + 79.5)).to_radians().sin() + 0.12 * c) * f,
        (-0.03 + 0.04 * (90.0 * (lat - 33.0)).to_radians().cos() + 0.05 * s) * f,
    )
}

fn is_land(lat: f64, lon: f64) -> bool {
    lat - (33.5 + (lon + 79.2) * 0.45 / 0.8) > 0.0
}

#[test]
fn inspect_json_reports_what_was_found() {
    let out = clpt(&["flow", "inspect", &data("cmems-like-uovo.nc"), "--format", "json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["velocity"]["u"], "uo");
    assert_eq!(v["velocity"]["v"], "vo");
    assert!(v["velocity"]["found_by"].as_str().unwrap().contains("standard_name"));
    assert_eq!(v["grid"]["kind"], "rectilinear");
    assert_eq!(
        (v["grid"]["ny"].as_u64(), v["grid"]["nx"].as_u64()),
        (Some(21), Some(31))
    );
    assert_eq!(v["grid"]["lon_min_deg"], -79.5);
    assert_eq!(v["grid"]["lat_max_deg"], 34.0);
    assert_eq!(v["times"]["first"], "2026-12-01T00:00:00Z");
    assert_eq!(v["times"]["last"], "2026-12-03T00:00:00Z");
    assert_eq!(v["times"]["count"], 9);
    assert_eq!(v["times"]["step"], "PT6H");
    let layers: Vec<&str> = v["layers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["name"].as_str().unwrap())
        .collect();
    assert_eq!(layers, ["surface", "depth-average", "depth:<m>"]);
    let land = (0..21)
        .flat_map(|j| (0..31).map(move |k| (j, k)))
        .filter(|&(j, k)| is_land(33.0 + 0.05 * j as f64, -79.5 + 0.05 * k as f64))
        .count() as f64
        / 651.0;
    assert!((v["land"]["fraction"].as_f64().unwrap() - land).abs() < 1e-12);
    assert!(v["warnings"].is_array());
}

#[test]
fn inspect_text_names_the_variables_and_warns() {
    let out = clpt(&["flow", "inspect", &data("croco_his.nc")]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("velocity: u/v (found by standard_name sea_water_x_velocity"),
        "{text}"
    );
    assert!(text.contains("C-grid"), "{text}");
    assert!(
        text.contains("times: 2 from 1970-01-01T00:00:00Z to 1970-01-04T00:00:00Z"),
        "{text}"
    );
    assert!(
        text.contains("warning:") && text.contains("no reference date"),
        "{text}"
    );
    let hycom = clpt(&["flow", "inspect", &data("hycom-like-water-uv.nc")]);
    let text = String::from_utf8(hycom.stdout).unwrap();
    assert!(
        text.contains("velocity: water_u/water_v (found by name water_u/water_v"),
        "{text}"
    );
    assert!(text.contains("lon -79.5 to -78 °E"), "{text}");
}

#[test]
fn sample_recovers_the_analytic_field_and_leaves_empty_cells() {
    // HYCOM-like file: 0.1° grid, 3-hourly, depths 0 and 10 m, longitudes 280.5–282.
    let dir = std::env::temp_dir().join(format!("clpt-flow-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let points = dir.join("points.csv");
    let mut csv = String::from("t_unix_s,lat_deg,lon_deg\n");
    let mut expect = Vec::new();
    let mut x = 0.123_456_789f64;
    let mut next = || {
        x = (x * 3.987_654_321 + 0.314_159).fract();
        x
    };
    for k in 0..300 {
        let lat = 33.0 + next();
        let lon = -79.5 + 1.5 * next();
        let lon_q = if k % 2 == 0 { lon } else { lon + 360.0 };
        let t = T0_UNIX_S + next() * 36.0 * 3600.0;
        csv += &format!("{t},{lat},{lon_q}\n");
        expect.push((t, lat, lon));
    }
    // Outside the times, outside the grid, on land far from the coast.
    for (t, lat, lon) in [
        (T0_UNIX_S - 60.0, 33.2, -78.6),
        (T0_UNIX_S + 3600.0, 32.5, -78.6),
        (T0_UNIX_S + 3600.0, 33.2, -77.0),
        (T0_UNIX_S + 3600.0, 33.95, -79.45),
    ] {
        csv += &format!("{t},{lat},{lon}\n");
        expect.push((t, lat, f64::NAN));
    }
    std::fs::write(&points, &csv).unwrap();
    let out = clpt(&[
        "flow",
        "sample",
        &data("hycom-like-water-uv.nc"),
        "--points",
        points.to_str().unwrap(),
        "--layer",
        "depth:10",
        "--format",
        "csv",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t_unix_s,lat_deg,lon_deg,u_m_s,v_m_s"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), expect.len());
    // Bound: 1e-6 rounding + h²/8·|f''| in space (h = 0.1°) + Δt²/8·|f_tt| (Δt = 3 h), depth factor 0.95.
    let om = 2.0 * PI / T_M2_S;
    let dt2 = (3.0f64 * 3600.0).powi(2) / 8.0;
    let tol_u = 1e-6 + 0.95 * (0.01 / 8.0 * 0.05 * 60f64.to_radians().powi(2) + dt2 * 0.12 * om * om);
    let tol_v = 1e-6 + 0.95 * (0.01 / 8.0 * 0.04 * 90f64.to_radians().powi(2) + dt2 * 0.05 * om * om);
    let (mut water, mut empty) = (0, 0);
    for (r, &(t, lat, lon)) in rows.iter().zip(&expect) {
        assert_eq!(r.len(), 5);
        assert_eq!(r[0].parse::<f64>().unwrap(), t);
        assert_eq!(r[1].parse::<f64>().unwrap(), lat);
        if lon.is_nan() {
            assert_eq!((r[3], r[4]), ("", ""), "{r:?}");
            continue;
        }
        // A cell with a land node is empty. The cell's nodes from the 0.1° grid; a
        // node within 1e-9° of the coast line may be either (float rounding of the file).
        let (i, j) = (((lon + 79.5) / 0.1).floor(), ((lat - 33.0) / 0.1).floor());
        let past_coast = |eps: f64| {
            [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)].iter().any(|(a, b)| {
                let (la, lo) = (33.0 + (j + b) * 0.1, -79.5 + (i + a) * 0.1);
                la - (33.5 + (lo + 79.2) * 0.45 / 0.8) > eps
            })
        };
        if r[3].is_empty() {
            assert!(past_coast(-1e-9), "empty in open water: {r:?}");
            empty += 1;
            continue;
        }
        assert!(!past_coast(1e-9), "a value in a cell with a land node: {r:?}");
        let (u, v): (f64, f64) = (r[3].parse().unwrap(), r[4].parse().unwrap());
        let (eu, ev) = analytic(t, lat, lon, 10.0);
        assert!(
            (u - eu).abs() <= tol_u && (v - ev).abs() <= tol_v,
            "{r:?}: want ({eu}, {ev})"
        );
        water += 1;
    }
    assert!(water > 150 && empty > 30, "water {water}, empty {empty}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn flow_errors_are_one_line() {
    assert_one_line_error(
        &clpt(&["flow", "inspect", "/nonexistent/file.nc"]),
        "/nonexistent/file.nc",
    );
    let readme = format!("{}/Cargo.toml", env!("CARGO_MANIFEST_DIR"));
    assert_one_line_error(&clpt(&["flow", "inspect", &readme]), "not a readable NetCDF file");
    let dir = std::env::temp_dir().join(format!("clpt-flow-err-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, "t_s,lat,lon\n1,2,3\n").unwrap();
    let nc = data("cmems-like-uovo.nc");
    let b = bad.to_str().unwrap();
    assert_one_line_error(
        &clpt(&["flow", "sample", &nc, "--points", b]),
        "t_unix_s,lat_deg,lon_deg",
    );
    std::fs::write(
        &bad,
        "t_unix_s,lat_deg,lon_deg\n1796083200,33.2,-78.6\n1796083200,north,-78.6\n",
    )
    .unwrap();
    assert_one_line_error(&clpt(&["flow", "sample", &nc, "--points", b]), "line 3");
    std::fs::write(&bad, "t_unix_s,lat_deg,lon_deg\n1796083200,33.2,-78.6\n").unwrap();
    assert_one_line_error(
        &clpt(&["flow", "sample", &nc, "--points", b, "--layer", "bottom"]),
        "layer",
    );
    assert_one_line_error(&clpt(&["flow", "sample", &nc, "--points", b, "--u", "uo"]), "v");
    assert_one_line_error(
        &clpt(&["flow", "sample", &nc, "--points", b, "--u", "nope", "--v", "vo"]),
        "no variable \"nope\"",
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// A scenario in `dir/scenarios/` whose files are in `dir/data/` (paths relative to the scenario file).
fn scenario_dir(tag: &str, bias: &str, origin: bool) -> (std::path::PathBuf, String) {
    let dir = std::env::temp_dir().join(format!("clpt-flow-run-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("data")).unwrap();
    std::fs::create_dir_all(dir.join("scenarios")).unwrap();
    for f in ["cmems-like-uovo.nc", "hycom-like-water-uv.nc"] {
        std::fs::copy(data(f), dir.join("data").join(f)).unwrap();
    }
    let origin = if origin {
        r#""origin": {"lat_deg": 33.3, "lon_deg": -78.6},"#
    } else {
        ""
    };
    let text = format!(
        r#"{{"speed": 0.3, "start": [-8000, -6000], "goal": [8000, 4000], {origin}
        "model_flow": {{"kind": "netcdf", "path": "../data/cmems-like-uovo.nc", "layer": "surface", "start_time": "2026-12-01T06:00:00Z"}},
        "bias": {bias}, "duration_s": 86400, "dt_s": 30}}"#
    );
    let path = dir.join("scenarios").join("s.json");
    std::fs::write(&path, text).unwrap();
    (dir, path.to_str().unwrap().to_string())
}

#[test]
fn run_with_a_netcdf_flow_and_a_netcdf_truth() {
    // Truth = the model's own file: truth − model is zero, so is every error.
    let same = r#"{"kind": "netcdf", "path": "../data/cmems-like-uovo.nc", "start_time": "2026-12-01T06:00:00Z"}"#;
    let (dir, path) = scenario_dir("same", same, true);
    let out = clpt(&["validate", &path]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["final_err_obs_m"], 0.0);
    assert!(v["closed_form"].is_null());
    assert!(v["arrival_virtual_s"].as_f64().is_some());
    std::fs::remove_dir_all(&dir).ok();

    // Truth = the HYCOM-like file of the same analytic field at 0.1° and 3 h:
    // a small, spatially varying bias; the closed form does not apply.
    let other = r#"{"kind": "netcdf", "path": "../data/hycom-like-water-uv.nc", "start_time": "2026-12-01T06:00:00Z"}"#;
    let (dir, path) = scenario_dir("other", other, true);
    let out = clpt(&["run", &path, "--format", "json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let obs = v["series"]["err_obs_m"].as_array().unwrap();
    let last = obs.last().unwrap().as_f64().unwrap();
    assert!(last > 0.0 && last < 500.0, "{last}");
    assert!(
        v["series"]["err_analytic_m"]
            .as_array()
            .unwrap()
            .iter()
            .all(|x| x.is_null())
    );
    assert_eq!(v["scenario"]["bias"]["kind"], "netcdf");
    let csv = clpt(&["run", &path]);
    assert!(csv.status.success());
    assert_eq!(String::from_utf8(csv.stdout).unwrap().lines().count(), 86_400 / 30 + 2);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn run_refusals_name_the_field() {
    let missing = r#"{"kind": "netcdf", "path": "../data/nowhere.nc"}"#;
    let (dir, path) = scenario_dir("missing", missing, true);
    assert_one_line_error(&clpt(&["run", &path]), "bias.path");
    std::fs::remove_dir_all(&dir).ok();
    let (dir, path) = scenario_dir("origin", r#"{"kind": "constant", "velocity": [0.01, 0]}"#, false);
    assert_one_line_error(&clpt(&["validate", &path]), "origin");
    std::fs::remove_dir_all(&dir).ok();
}

/// `clpt map` prepares its cells with the scenario's model file and the
/// `--land` coastline, as `clpt run` does: a cell is the run from its start.
#[test]
fn map_cells_run_on_the_model_file_and_the_coast() {
    let (_dir, path) = scenario_dir("map", r#"{"kind": "constant", "velocity": [0.02, -0.01]}"#, true);
    let extent = "--extent=-9000,-7000,-7000,-5000";
    let out = clpt(&[
        "map",
        &path,
        "--cells",
        "2x2",
        extent,
        "--metric",
        "error-at:5",
        "--threads",
        "1",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let first: Vec<f64> = text
        .lines()
        .nth(2)
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    // The first cell (south-west) against the run from its centre.
    let mut s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    s["start"] = serde_json::json!([first[0], first[1]]);
    let cell_path = std::path::Path::new(&path).with_file_name("cell.json");
    std::fs::write(&cell_path, s.to_string()).unwrap();
    let run = clpt(&["run", cell_path.to_str().unwrap(), "--format", "json"]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let v: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let t: Vec<f64> = serde_json::from_value(v["series"]["t_s"].clone()).unwrap();
    let k = t.iter().position(|&t| t >= 18_000.0).unwrap();
    let e = v["series"]["err_obs_m"][k].as_f64().unwrap();
    assert!(
        (first[2] - e).abs() <= 1e-6 * e.max(1.0),
        "map {} m, run {e} m",
        first[2]
    );
    // With the coast, starts on land have no value (the Simulation I preset's region reaches it).
    let preset = clpt(&["preset", "simulation-1"]);
    let p = std::env::temp_dir().join(format!("clpt-map-land-{}.json", std::process::id()));
    std::fs::write(&p, &preset.stdout).unwrap();
    let land = format!("{}/../../assets/coast/land-10m.bin", env!("CARGO_MANIFEST_DIR"));
    let args = |with_land: bool| {
        let mut a = vec![
            "map".to_string(),
            p.to_str().unwrap().to_string(),
            "--cells".into(),
            "4x4".into(),
            "--extent=-70000,-20000,0,50000".into(),
            "--metric".into(),
            "error-at:5".into(),
        ];
        if with_land {
            a.extend(["--land".to_string(), land.clone()]);
        }
        a
    };
    let empty = |with_land: bool| {
        let a = args(with_land);
        let out = clpt(&a.iter().map(String::as_str).collect::<Vec<_>>());
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8(out.stdout)
            .unwrap()
            .lines()
            .skip(2)
            .filter(|l| l.ends_with(','))
            .count()
    };
    assert_eq!(empty(false), 0);
    let on_land = empty(true);
    assert!((1..16).contains(&on_land), "{on_land} of 16 cells on land");
    let _ = std::fs::remove_file(p);
}
