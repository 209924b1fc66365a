//! `clpt glider read` end to end: the JSON contract on the NGDAC test files
//! (values equal to netCDF4-python's reading in clpt_glider's
//! `tests/data/ngdac/expected.json`), directories and mixed formats, and
//! one-line errors with a non-zero exit code.

use serde_json::Value;
use std::process::{Command, Output};

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../clpt_glider/tests/data");

fn clpt(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_clpt"))
        .args(args)
        .output()
        .expect("spawn clpt")
}

fn ok_json(args: &[&str]) -> Value {
    let out = clpt(args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.stderr.is_empty(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

fn one_line_error(args: &[&str], needle: &str) {
    let out = clpt(args);
    assert!(!out.status.success(), "should fail: {args:?}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "one line on stderr: {err}");
    assert!(err.contains(needle), "stderr lacks {needle:?}: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(out.stdout.is_empty());
}

fn keys(v: &Value) -> Vec<String> {
    let mut k: Vec<String> = v.as_object().unwrap().keys().cloned().collect();
    k.sort();
    k
}

#[test]
fn a_directory_of_ngdac_files_gives_the_contract() {
    let dir = format!("{DATA}/ngdac");
    let v = ok_json(&["glider", "read", &dir, "--format", "json"]);
    assert_eq!(keys(&v), ["currents", "fixes", "warnings", "waypoints"]);
    assert_eq!(
        v["waypoints"],
        serde_json::json!([]),
        "NGDAC files do not say where the glider was going"
    );
    let want: Value = serde_json::from_str(&std::fs::read_to_string(format!("{dir}/expected.json")).unwrap()).unwrap();
    assert_eq!(v["fixes"], want["fixes"]);
    assert_eq!(v["currents"], want["currents"]);
    assert_eq!(keys(&v["fixes"][0]), ["lat_deg", "lon_deg", "t_unix_s"]);
    assert_eq!(
        keys(&v["currents"][0]),
        ["lat_deg", "lon_deg", "t_unix_s", "u_m_s", "v_m_s"]
    );
    assert_eq!(v["fixes"].as_array().unwrap().len(), 12);
    assert_eq!(v["currents"].as_array().unwrap().len(), 6);
    // The directory also holds expected.py, expected.json and README.md.
    let w = v["warnings"].as_array().unwrap();
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].as_str()
            .unwrap()
            .contains("skipped 3 files that are not glider files"),
        "{w:?}"
    );
}

#[test]
fn files_in_any_order_with_repeats_and_positions() {
    let f = |n: &str| format!("{DATA}/ngdac/synthglider-20261201T{n}Z.nc");
    let (a, b) = (f("130000"), f("060000"));
    let v = ok_json(&["glider", "read", &a, &b, &a, "--format", "json", "--positions"]);
    assert_eq!(keys(&v), ["currents", "fixes", "positions", "warnings", "waypoints"]);
    let t: Vec<f64> = v["fixes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x["t_unix_s"].as_f64().unwrap())
        .collect();
    assert_eq!(t.len(), 4);
    assert!(t.windows(2).all(|w| w[0] < w[1]), "sorted: {t:?}");
    assert_eq!(v["positions"].as_array().unwrap().len(), 24);
    let w = v["warnings"].as_array().unwrap();
    assert!(
        w.iter()
            .any(|x| x.as_str().unwrap().contains("removed 12 duplicate positions")),
        "{w:?}"
    );
}

#[test]
fn mixed_formats_read_as_one_deployment() {
    let csv = format!("{DATA}/text/deployment.csv");
    let dba = format!("{DATA}/text/unit_541-2026-335-0-0.dba");
    let v = ok_json(&["glider", "read", &csv, &dba]);
    // 4 CSV fixes and 5 .dba fixes; the two files share 06:00:00Z (33.45, −78.85)
    // and 09:30:00Z (33.454, −78.838).
    assert_eq!(v["fixes"].as_array().unwrap().len(), 7);
    assert_eq!(v["currents"].as_array().unwrap().len(), 4);
    let w = v["warnings"].as_array().unwrap();
    assert!(
        w.iter()
            .any(|x| x == "removed 2 duplicate fixes found in more than one file"),
        "{w:?}"
    );
}

#[test]
fn bad_input_is_one_line_and_a_failure() {
    one_line_error(
        &["glider", "read", &format!("{DATA}/made/missing_lat.nc")],
        "missing variable lat",
    );
    one_line_error(
        &["glider", "read", &format!("{DATA}/made/unsorted_time.nc")],
        "must increase",
    );
    one_line_error(
        &["glider", "read", &format!("{DATA}/made/all_fill.nc")],
        "no valid position",
    );
    one_line_error(&["glider", "read", "/nonexistent/glider.nc"], "/nonexistent/glider.nc");
    let empty = format!("{}/empty-glider-dir", env!("CARGO_TARGET_TMPDIR"));
    std::fs::create_dir_all(&empty).unwrap();
    one_line_error(&["glider", "read", &empty], "has no glider files");
    let sbd = format!("{}/unit_541.sbd", env!("CARGO_TARGET_TMPDIR"));
    std::fs::write(&sbd, b"dbd_label:    DBD(dinkum_binary_data)file\n\x00\x01").unwrap();
    one_line_error(&["glider", "read", &sbd], "unit_541.sbd: header line 2 has no end");
    let out = clpt(&["glider", "read"]);
    assert!(!out.status.success(), "FILES is required");
}

// ---- Slocum binary files -----------------------------------------------------

const SLOCUM: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../clpt_glider/tests/data/slocum");

fn fixes(v: &Value) -> Vec<(f64, f64, f64)> {
    v["fixes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| {
            (
                f["t_unix_s"].as_f64().unwrap(),
                f["lat_deg"].as_f64().unwrap(),
                f["lon_deg"].as_f64().unwrap(),
            )
        })
        .collect()
}

#[test]
fn every_slocum_file_reads_with_the_cache_folder_beside_it() {
    let v = ok_json(&["glider", "read", SLOCUM]);
    let w: Vec<&str> = v["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_str().unwrap())
        .collect();
    assert!(
        !w.iter().any(|x| x.starts_with(&format!("skipped {SLOCUM}"))),
        "every file read: {w:?}"
    );
    // The three amadeus segments, 01600001 (plain and compressed: the same fixes once) and ammonite.
    let n = fixes(&v).len();
    let mut each = 0;
    for f in [
        "amadeus-2014-204-05-000.sbd",
        "amadeus-2014-204-05-002.sbd",
        "01600001.dbd",
        "ammonite-2008-028-01-000.mbd",
    ] {
        each += fixes(&ok_json(&["glider", "read", &format!("{SLOCUM}/{f}")])).len();
    }
    assert!(n > 0 && n <= each, "{n} fixes of {each}");
    let both = ok_json(&[
        "glider",
        "read",
        &format!("{SLOCUM}/01600001.dbd"),
        &format!("{SLOCUM}/01600001.dcd"),
    ]);
    assert_eq!(
        fixes(&both),
        fixes(&ok_json(&["glider", "read", &format!("{SLOCUM}/01600001.dcd")]))
    );
}

#[test]
fn a_cache_folder_elsewhere_is_named_with_cache() {
    let dir = format!("{}/slocum-no-cache", env!("CARGO_TARGET_TMPDIR"));
    std::fs::create_dir_all(&dir).unwrap();
    let sbd = format!("{dir}/amadeus-2014-204-05-000.sbd");
    std::fs::copy(format!("{SLOCUM}/amadeus-2014-204-05-000.sbd"), &sbd).unwrap();
    one_line_error(&["glider", "read", &sbd], "093bd5ed.cac");
    let with = ok_json(&["glider", "read", &sbd, "--cache", &format!("{SLOCUM}/cache")]);
    let beside = ok_json(&["glider", "read", &format!("{SLOCUM}/amadeus-2014-204-05-000.sbd")]);
    assert_eq!(fixes(&with), fixes(&beside));
    assert!(!fixes(&with).is_empty());
    one_line_error(&["glider", "read", &sbd, "--cache", &dir], "without sensor-list caches");
    // A dockserver's layout: from-glider/ and cache/ side by side.
    let dock = format!("{}/dockserver", env!("CARGO_TARGET_TMPDIR"));
    std::fs::create_dir_all(format!("{dock}/from-glider")).unwrap();
    std::fs::create_dir_all(format!("{dock}/cache")).unwrap();
    std::fs::copy(
        format!("{SLOCUM}/amadeus-2014-204-05-000.sbd"),
        format!("{dock}/from-glider/a.sbd"),
    )
    .unwrap();
    std::fs::copy(
        format!("{SLOCUM}/cache/093bd5ed.cac"),
        format!("{dock}/cache/093bd5ed.cac"),
    )
    .unwrap();
    let docked = ok_json(&["glider", "read", &format!("{dock}/from-glider")]);
    assert_eq!(fixes(&docked), fixes(&beside));
}

#[test]
fn dba_output_reads_back_as_the_binary_files_do() {
    let (sbd, tbd) = (
        format!("{SLOCUM}/amadeus-2014-204-05-000.sbd"),
        format!("{SLOCUM}/amadeus-2014-204-05-000.tbd"),
    );
    let out = clpt(&["glider", "read", &sbd, &tbd, "--dba"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let names = text.lines().nth(6).unwrap();
    assert!(
        names.contains("m_gps_lat") && names.contains("sci_m_present_time"),
        "flight and science merged: {names}"
    );
    let path = format!("{}/amadeus-000.dba", env!("CARGO_TARGET_TMPDIR"));
    std::fs::write(&path, &text).unwrap();
    let (a, b) = (ok_json(&["glider", "read", &path]), ok_json(&["glider", "read", &sbd]));
    assert_eq!(fixes(&a), fixes(&b));
    assert_eq!(a["currents"], b["currents"]);
}

// ---- clpt glider flow-error --------------------------------------------------

const CMEMS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../clpt_ocean/tests/data/cmems-like-uovo.nc"
);

/// The analytic field of the synthetic files (`clpt_ocean/tests/data/README.md`), m/s.
fn analytic(t_unix_s: f64, lat: f64, lon: f64, z_m: f64) -> (f64, f64) {
    let period_s = 12.420_601_2 * 3600.0;
    let phase = std::f64::consts::TAU * t_unix_s / period_s;
    let f = 1.0 - z_m / 200.0;
    (
        (0.10 + 0.05 * (60.0 * (lon + 79.5)).to_radians().sin() + 0.12 * phase.cos()) * f,
        (-0.03 + 0.04 * (90.0 * (lat - 33.0)).to_radians().cos() + 0.05 * phase.sin()) * f,
    )
}

/// What the Copernicus-like file's surface layer holds between its nodes: the
/// analytic field at its 0.05° nodes (depth 0.494 m) and 6-hourly times,
/// bilinear in space and linear in time — computed here, not by the reader.
fn cmems_surface_interpolated(t_unix_s: f64, lat: f64, lon: f64) -> (f64, f64) {
    let t0 = 1_796_083_200.0; // 2026-12-01T00:00Z, the file's first time
    let (ft, fi, fj) = ((t_unix_s - t0) / 21_600.0, (lon + 79.5) / 0.05, (lat - 33.0) / 0.05);
    let (k, i, j) = (ft.floor(), fi.floor(), fj.floor());
    let (wt, wx, wy) = (ft - k, fi - i, fj - j);
    let mut out = (0.0, 0.0);
    for (dk, w_t) in [(0.0, 1.0 - wt), (1.0, wt)] {
        for (di, w_x) in [(0.0, 1.0 - wx), (1.0, wx)] {
            for (dj, w_y) in [(0.0, 1.0 - wy), (1.0, wy)] {
                let (u, v) = analytic(
                    t0 + 21_600.0 * (k + dk),
                    33.0 + 0.05 * (j + dj),
                    -79.5 + 0.05 * (i + di),
                    0.494,
                );
                out.0 += w_t * w_x * w_y * u;
                out.1 += w_t * w_x * w_y * v;
            }
        }
    }
    out
}

#[test]
fn flow_error_against_a_model_file_is_the_dac_minus_the_files_field() {
    let dir = format!("{DATA}/ngdac");
    let v = ok_json_with_warnings(&[
        "glider",
        "flow-error",
        &dir,
        "--model",
        CMEMS,
        "--layer",
        "surface",
        "--format",
        "json",
    ]);
    assert_eq!(
        keys(&v),
        ["mean_m_s", "rms_m_s", "samples", "skipped", "start_time", "warnings"]
    );
    assert_eq!(v["start_time"], "2026-12-01T07:42:00Z", "the first current's time");
    let samples = v["samples"].as_array().unwrap();
    assert_eq!(samples.len(), 6);
    let (mut sum_u, mut sum_sq, mut noise_sq) = (0.0, 0.0, 0.0);
    for s in samples {
        let g = |k: &str| s[k].as_f64().unwrap();
        let (t, lat, lon) = (g("t_unix_s"), g("lat_deg"), g("lon_deg"));
        // The model's value: the file's field there and then, to its packing (±0.0003 m/s).
        let (mu, mv) = cmems_surface_interpolated(t, lat, lon);
        assert!((g("model_u_m_s") - mu).abs() < 4e-4, "{s}: u {mu}");
        assert!((g("model_v_m_s") - mv).abs() < 4e-4, "{s}: v {mv}");
        assert_eq!(g("u_m_s"), g("dac_u_m_s") - g("model_u_m_s"));
        assert_eq!(g("v_m_s"), g("dac_v_m_s") - g("model_v_m_s"));
        sum_u += g("u_m_s");
        sum_sq += g("u_m_s").powi(2) + g("v_m_s").powi(2);
        // The DACs are the analytic field plus the files' ~1 cm/s noise.
        let (au, av) = analytic(t, lat, lon, 0.0);
        noise_sq += (g("dac_u_m_s") - au).powi(2) + (g("dac_v_m_s") - av).powi(2);
    }
    assert!((v["mean_m_s"][0].as_f64().unwrap() - sum_u / 6.0).abs() < 1e-12);
    assert!((v["rms_m_s"].as_f64().unwrap() - (sum_sq / 6.0).sqrt()).abs() < 1e-12);
    let noise_rms = (noise_sq / 6.0).sqrt();
    assert!(noise_rms > 0.003 && noise_rms < 0.02, "{noise_rms}");

    // The CSV: t_s from the first current (or --start), the series the harmonic analysis reads.
    let out = clpt(&[
        "glider",
        "flow-error",
        &dir,
        "--model",
        CMEMS,
        "--layer",
        "surface",
        "--start",
        "2026-12-01T06:00:00Z",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let csv = String::from_utf8(out.stdout).unwrap();
    let series = clpt_engine::estimation::harmonics::Series::from_csv(&csv, "flow-error.csv")
        .expect("reads as a flow-error series");
    assert_eq!(series.t_s.len(), 6);
    for (k, s) in samples.iter().enumerate() {
        assert_eq!(series.t_s[k], s["t_unix_s"].as_f64().unwrap() - 1_796_104_800.0);
        assert_eq!(series.u[k], s["u_m_s"].as_f64().unwrap());
    }
}

#[test]
fn flow_error_against_a_scenario_uses_its_flow_origin_and_start_time() {
    let tmp = std::env::temp_dir().join(format!("clpt-flow-error-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let scenario = tmp.join("constant.json");
    std::fs::write(
        &scenario,
        r#"{"speed": 0.3, "start": [0, 0], "goal": [5000, 0],
            "model_flow": {"kind": "constant", "velocity": [0.1, -0.02]},
            "bias": {"kind": "constant", "velocity": [0, 0]},
            "duration_s": 86400, "dt_s": 60,
            "origin": {"lat_deg": 33.45, "lon_deg": -78.83},
            "start_time": "2026-12-01T06:00:00Z"}"#,
    )
    .unwrap();
    let dir = format!("{DATA}/ngdac");
    let s = scenario.to_str().unwrap();
    let v = ok_json_with_warnings(&["glider", "flow-error", &dir, "--model", s, "--format", "json"]);
    assert_eq!(v["start_time"], "2026-12-01T06:00:00Z", "the scenario's start_time");
    for x in v["samples"].as_array().unwrap() {
        assert_eq!(x["model_u_m_s"].as_f64().unwrap(), 0.1);
        assert_eq!(x["model_v_m_s"].as_f64().unwrap(), -0.02);
    }
    // Without an origin the currents cannot be placed: refused by name.
    let bare = tmp.join("bare.json");
    let text = std::fs::read_to_string(&scenario)
        .unwrap()
        .replace(r#""origin": {"lat_deg": 33.45, "lon_deg": -78.83},"#, "");
    std::fs::write(&bare, text).unwrap();
    one_line_error(
        &["glider", "flow-error", &dir, "--model", bare.to_str().unwrap()],
        "origin: the scenario needs one",
    );
    one_line_error(
        &["glider", "flow-error", &dir, "--model", CMEMS, "--start", "yesterday"],
        "--start: \"yesterday\" is not an ISO 8601 date-time",
    );
    one_line_error(
        &["glider", "flow-error", &dir, "--model", CMEMS, "--layer", "middle"],
        "--layer",
    );
    let _ = std::fs::remove_dir_all(&tmp);
}

/// Like `ok_json`, but the directory's skipped-files warning may be on stderr.
fn ok_json_with_warnings(args: &[&str]) -> Value {
    let out = clpt(args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(!String::from_utf8_lossy(&out.stderr).contains("panicked"));
    serde_json::from_slice(&out.stdout).unwrap()
}
