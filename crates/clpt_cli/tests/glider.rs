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
    assert_eq!(keys(&v), ["currents", "fixes", "warnings"]);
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
    assert_eq!(keys(&v), ["currents", "fixes", "positions", "warnings"]);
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
    one_line_error(&["glider", "read", &sbd], "dbd2asc");
    let out = clpt(&["glider", "read"]);
    assert!(!out.status.success(), "FILES is required");
}
