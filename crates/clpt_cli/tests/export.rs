//! `clpt export` and `--land` end to end: each format parses, the times say
//! what they are, land refuses a start on the shore and strands a glider
//! driven ashore, and a bad asset is a one-line error.

use std::io::Write;
use std::process::{Command, Output, Stdio};

const LAND: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/coast/land-10m.bin");

fn clpt(args: &[&str], stdin: Option<&str>) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_clpt"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn clpt");
    if let Some(text) = stdin {
        // clpt may refuse its arguments before reading its input: a closed pipe is fine.
        let _ = child.stdin.take().unwrap().write_all(text.as_bytes());
    } else {
        drop(child.stdin.take());
    }
    child.wait_with_output().unwrap()
}

fn ok(out: &Output) -> String {
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout.clone()).unwrap()
}

fn one_line_error(out: &Output, needle: &str) {
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains(needle), "{needle:?} not in {err}");
}

fn preset(name: &str) -> serde_json::Value {
    serde_json::from_str(&ok(&clpt(&["preset", name], None))).unwrap()
}

#[test]
fn every_format_is_written_and_says_how_times_are_given() {
    let mut s = preset("transect");
    s["duration_s"] = 36_000.into();
    let text = s.to_string();
    let gj: serde_json::Value =
        serde_json::from_str(&ok(&clpt(&["export", "-", "--format", "geojson"], Some(&text)))).unwrap();
    assert_eq!(gj["type"], "FeatureCollection");
    assert!(gj["time_reference"].as_str().unwrap().contains("no start_time"));
    let lines = gj["features"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| f["geometry"]["type"] == "LineString");
    assert_eq!(lines.count(), 3);
    s["start_time"] = "2026-06-01T12:00:00Z".into();
    let text = s.to_string();
    let gj: serde_json::Value =
        serde_json::from_str(&ok(&clpt(&["export", "-", "--format", "geojson"], Some(&text)))).unwrap();
    assert_eq!(gj["features"][0]["properties"]["coordTimes"][0], "2026-06-01T12:00:00Z");
    let kml = ok(&clpt(&["export", "-", "--format", "kml"], Some(&text)));
    assert!(kml.contains("<gx:Track>") && kml.contains("<when>2026-06-01T12:00:30Z</when>"));
    let gpx = ok(&clpt(&["export", "-", "--format", "gpx"], Some(&text)));
    assert!(gpx.contains("<gpx version=\"1.1\"") && gpx.contains("<time>2026-06-01T12:00:00Z</time>"));
    let ma = ok(&clpt(&["export", "-", "--format", "slocum"], Some(&text)));
    assert!(ma.starts_with("behavior_name=goto_list\n") && ma.contains("b_arg: num_waypoints(nodim) 2"));
    // Refusals: a bad start_time, no origin.
    s["start_time"] = "2026-06-01 noon".into();
    one_line_error(
        &clpt(&["export", "-", "--format", "gpx"], Some(&s.to_string())),
        "start_time",
    );
    let mut s = preset("simulation-1");
    s.as_object_mut().unwrap().remove("origin");
    one_line_error(
        &clpt(&["export", "-", "--format", "kml"], Some(&s.to_string())),
        "origin",
    );
}

#[test]
fn land_refuses_a_start_ashore_and_strands_a_glider_driven_ashore() {
    // Myrtle Beach, 31.3 km west and 32.1 km north of the presets' origin.
    let mut s = preset("simulation-1");
    s["start"] = serde_json::json!([-31_284.0, 32_135.0]);
    let out = clpt(&["run", "-", "--land", LAND], Some(&s.to_string()));
    one_line_error(&out, "start: [-31284, 32135] m = 33.6890° N, 78.8870° W is on land");
    // Without --land the same file runs.
    ok(&clpt(&["run", "-"], Some(&s.to_string())));
    // A bias of 0.49 m/s toward the coast (north-west), more than the glider's 0.24 m/s.
    let mut s = preset("simulation-1");
    s["bias"] = serde_json::json!({"kind": "constant", "velocity": [-0.35, 0.35]});
    s["duration_s"] = 172_800.into();
    let v: serde_json::Value =
        serde_json::from_str(&ok(&clpt(&["validate", "-", "--land", LAND], Some(&s.to_string())))).unwrap();
    let t = v["stranded_real"]["t_s"].as_f64().expect("the real glider strands");
    assert!(t > 0.0 && t < 172_800.0);
    assert!(
        v["stranded_virtual"].is_null(),
        "the virtual glider (model flow only) reaches its goal"
    );
    let csv = ok(&clpt(&["run", "-", "--land", LAND], Some(&s.to_string())));
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "stranded_real").unwrap();
    let last: Vec<&str> = csv.lines().last().unwrap().split(',').collect();
    assert_eq!(last[col], "1");
}

#[test]
fn a_bad_asset_is_a_one_line_error() {
    let s = preset("simulation-1").to_string();
    let manifest = concat!(env!("CARGO_MANIFEST_DIR"), "/Cargo.toml");
    one_line_error(
        &clpt(&["run", "-", "--land", manifest], Some(&s)),
        "not a CLPT land file",
    );
    one_line_error(
        &clpt(&["run", "-", "--land", "/nonexistent/land.bin"], Some(&s)),
        "--land /nonexistent/land.bin",
    );
}
