//! The `clpt` binary end to end: series output, presets, the benchmark
//! report, and one-line errors with a non-zero exit code.

use std::io::Write;
use std::process::{Command, Output, Stdio};

/// The minimal scenario of docs/scenario.md (the shipped example file).
const MINIMAL: &str = include_str!("../../../assets/scenario-simulation-1.json");

fn clpt(args: &[&str], stdin: Option<&str>) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_clpt"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn clpt");
    if let Some(text) = stdin {
        child.stdin.take().unwrap().write_all(text.as_bytes()).unwrap();
    } else {
        drop(child.stdin.take());
    }
    child.wait_with_output().unwrap()
}

fn assert_one_line_error(out: &Output, needle: &str) {
    assert!(!out.status.success(), "should fail");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "one line on stderr: {err}");
    assert!(err.contains(needle), "stderr lacks {needle:?}: {err}");
    assert!(!err.contains("panicked") && !err.contains("backtrace"), "{err}");
}

#[test]
fn run_prints_the_series_as_csv() {
    let out = clpt(&["run", "-", "--format", "csv"], Some(MINIMAL));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    for col in [
        "t_s",
        "real_x_m",
        "real_y_m",
        "virtual_x_m",
        "virtual_y_m",
        "err_obs_m",
        "err_lin_m",
        "err_analytic_m",
    ] {
        assert!(header.contains(&col), "missing column {col}");
    }
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 50400 / 30 + 1);
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let at = rows.iter().find(|r| r[col("t_s")] == "39600").unwrap();
    let obs: f64 = at[col("err_obs_m")].parse().unwrap();
    let ana: f64 = at[col("err_analytic_m")].parse().unwrap();
    assert!(
        (obs - 2654.0).abs() < 2.0 && (ana - 2586.4).abs() < 1.0,
        "obs {obs}, analytic {ana}"
    );
    // Real minus virtual in the position columns is the observed error.
    let dx: f64 = at[col("real_x_m")].parse::<f64>().unwrap() - at[col("virtual_x_m")].parse::<f64>().unwrap();
    let dy: f64 = at[col("real_y_m")].parse::<f64>().unwrap() - at[col("virtual_y_m")].parse::<f64>().unwrap();
    assert!((dx.hypot(dy) - obs).abs() < 1e-6);
    // Every column is the engine's writer's (whose columns tests/output.rs checks one by one).
    let s = clpt_engine::Scenario::from_json(MINIMAL).unwrap();
    assert_eq!(
        text,
        clpt_engine::simulation::output::run_to_csv(&clpt_engine::simulate(&s).unwrap())
    );
    assert_eq!(header, clpt_engine::simulation::output::CSV_COLUMNS);
}

#[test]
fn run_prints_json_with_nulls_past_the_horizon() {
    let long = MINIMAL.replace("50400", "72000");
    let out = clpt(&["run", "-", "--format", "json"], Some(&long));
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let ana = v["series"]["err_analytic_m"].as_array().unwrap();
    assert!(ana[10].is_number());
    assert!(ana.last().unwrap().is_null(), "72000 s is past r0/beta ≈ 61000 s");
    let horizon = v["summary"]["closed_form"]["horizon_s"].as_f64().unwrap();
    assert!((horizon - 61_003.0).abs() < 5.0, "{horizon}");
    assert_eq!(v["scenario"]["speed"], 0.24);
}

#[test]
fn presets_list_and_print_valid_scenarios() {
    let out = clpt(&["presets"], None);
    assert!(out.status.success());
    let list = String::from_utf8(out.stdout).unwrap();
    for name in ["simulation-1", "simulation-2"] {
        assert!(list.contains(name), "{list}");
        let out = clpt(&["preset", name], None);
        assert!(out.status.success());
        let text = String::from_utf8(out.stdout).unwrap();
        let back = clpt(&["run", "-"], Some(&text));
        assert!(
            back.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&back.stderr)
        );
    }
    assert_one_line_error(&clpt(&["preset", "nope"], None), "no preset");
}

#[test]
fn validate_reports_the_goal_switches_of_a_transect() {
    let text = String::from_utf8(clpt(&["preset", "transect"], None).stdout).unwrap();
    let out = clpt(&["validate", "-"], Some(&text));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8(out.stdout).unwrap();
    let json_start = stdout.find('{').expect("a JSON summary");
    let summary: serde_json::Value = serde_json::from_str(&stdout[json_start..]).expect("JSON");
    let switches = summary["switches_virtual_s"].as_array().expect("switch times");
    assert!(switches.len() >= 2, "{summary}");
    let times: Vec<f64> = switches.iter().map(|v| v.as_f64().unwrap()).collect();
    assert!(times.windows(2).all(|w| w[1] > w[0] + 3600.0), "{times:?}");
    assert!(summary["arrival_virtual_s"].is_null());
    // A transect end on the goal is refused by name.
    let mut s: serde_json::Value = serde_json::from_str(&text).unwrap();
    s["transect_end"] = serde_json::json!([10.0, 0.0]);
    assert_one_line_error(&clpt(&["validate", "-"], Some(&s.to_string())), "transect_end");
}

#[test]
fn bench_reports_the_figures() {
    let out = clpt(&["bench", "ensemble", "--vehicles", "500", "--threads", "2"], None);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "vehicle_steps_per_s",
        "wall_s",
        "vehicles",
        "threads",
        "final_position_0",
    ] {
        assert!(v.get(key).is_some(), "missing {key}: {v}");
    }
    assert_eq!(v["vehicles"], 500);
    assert_eq!(v["threads"], 2);
    let rate = v["vehicle_steps_per_s"].as_f64().unwrap();
    let wall = v["wall_s"].as_f64().unwrap();
    assert!(
        (rate * wall - 500.0 * 1440.0).abs() < 1.0,
        "rate × wall = vehicle-steps"
    );
    // Same seed, same vehicle 0, whatever the thread count.
    let one = clpt(&["bench", "ensemble", "--vehicles", "500", "--threads", "1"], None);
    let w: serde_json::Value = serde_json::from_slice(&one.stdout).unwrap();
    assert_eq!(v["final_position_0"], w["final_position_0"]);
}

#[test]
fn errors_are_one_line_and_nonzero() {
    assert_one_line_error(&clpt(&["run", "/no/such/file.json"], None), "/no/such/file.json");
    assert_one_line_error(&clpt(&["run", "-"], Some("{not json")), "scenario JSON");
    assert_one_line_error(&clpt(&["run", "-"], Some(&MINIMAL.replace("0.24", "-1"))), "speed");
    assert_one_line_error(
        &clpt(&["run", "-"], Some(&MINIMAL.replace("\"dt_s\": 30", "\"dt_s\": 0"))),
        "dt_s",
    );
    assert_one_line_error(&clpt(&["bench", "ensemble", "--vehicles", "0"], None), "--vehicles");
    let bad_arg = clpt(&["run"], None);
    assert!(!bad_arg.status.success());
}

#[test]
fn harmonics_fit_prints_ellipses_and_a_pasteable_bias() {
    // 7 days, hourly: M2 + K1 around the paper's mean bias.
    let mut csv = String::from("t_s,u,v\n");
    for k in 0..=168 {
        let t = k as f64 * 3600.0;
        let (wm2, wk1) = (
            28.984_104_2f64.to_radians() / 3600.0,
            15.041_068_6f64.to_radians() / 3600.0,
        );
        let u = -0.0764 + 0.03 * (wm2 * t - 0.5).cos() + 0.01 * (wk1 * t).cos();
        let v = -0.0083 + 0.01 * (wm2 * t - 0.5).sin();
        csv += &format!("{t},{u},{v}\n");
    }
    let out = clpt(
        &["harmonics", "fit", "-", "--constituents", "M2,K1", "--format", "json"],
        Some(&csv),
    );
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!((v["mean"][0].as_f64().unwrap() + 0.0764).abs() < 1e-9);
    let m2 = &v["constituents"][0];
    assert_eq!(m2["name"], "M2");
    assert!((m2["major"].as_f64().unwrap() - 0.03).abs() < 1e-9 && (m2["minor"].as_f64().unwrap() - 0.01).abs() < 1e-9);
    assert!((m2["phase_deg"].as_f64().unwrap() - 0.5f64.to_degrees()).abs() < 1e-6);
    // Phases say what they are referred to.
    let reference = v["phase_reference"].as_str().unwrap();
    assert!(
        reference.contains("t = 0") && reference.contains("not Greenwich"),
        "{reference}"
    );
    // The bias pastes into a scenario as is.
    let mut scenario: serde_json::Value = serde_json::from_str(MINIMAL).unwrap();
    scenario["bias"] = v["bias"].clone();
    let run = clpt(&["run", "-"], Some(&scenario.to_string()));
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    // auto picks M2 and K1 for 7 days; M2 with S2 is refused with the length needed.
    let auto = clpt(&["harmonics", "fit", "-"], Some(&csv));
    let a: serde_json::Value = serde_json::from_slice(&auto.stdout).unwrap();
    let names: Vec<&str> = a["constituents"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["name"].as_str().unwrap())
        .collect();
    assert!(
        names.contains(&"M2") && names.contains(&"K1") && !names.contains(&"S2"),
        "{names:?}"
    );
    assert_one_line_error(
        &clpt(&["harmonics", "fit", "-", "--constituents", "M2,S2"], Some(&csv)),
        "S2",
    );
    assert_one_line_error(&clpt(&["harmonics", "fit", "-"], Some("t_s,u,v\n0,1,x\n")), "line 2");
}

#[test]
fn field_and_estimate_report_their_figures() {
    let out = clpt(&["field", "--seed", "1"], None);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let (a, b) = (
        v["rms_constant_m"].as_f64().unwrap(),
        v["rms_forecast_m"].as_f64().unwrap(),
    );
    assert!(a > 0.0 && b > 0.0);
    assert_eq!(v["fix_times_s"].as_array().unwrap().len(), 8);
    assert!(v["rms_truth_m"].as_f64().unwrap() < a, "the true f(t) is the floor");

    let mut s: serde_json::Value = serde_json::from_str(MINIMAL).unwrap();
    s["surfacing_period_s"] = serde_json::json!(10800);
    s["gps_noise_m"] = serde_json::json!(15);
    let out = clpt(&["estimate", "-"], Some(&s.to_string()));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let est = v["linear_fit_after_each_fix"].as_array().unwrap();
    let last = &est[est.len() - 1]["bias_m_s"];
    assert!((last[0].as_f64().unwrap() + 0.0764).abs() < 0.01, "{last}");
    // The shown estimate is Gauss–Newton's, and says what its ± assumes.
    assert_eq!(v["estimate"]["method"], "gauss_newton");
    assert!(
        v["estimate"]["assumes"].as_str().unwrap().contains("GPS noise 15 m"),
        "{v}"
    );
    assert_one_line_error(&clpt(&["estimate", "-"], Some(MINIMAL)), "surfacing_period_s");
}

#[test]
fn link_prints_a_fragment_that_decodes_to_the_scenario() {
    let out = clpt(&["link", "-"], Some(MINIMAL));
    assert!(out.status.success());
    let frag = String::from_utf8(out.stdout).unwrap();
    let s = clpt_engine::export::share::scenario_from_fragment(frag.trim()).unwrap();
    assert_eq!(s, clpt_engine::Scenario::from_json(MINIMAL).unwrap());
}

#[test]
fn map_prints_one_row_per_cell_and_a_png_with_a_colour_bar() {
    let scenario = String::from_utf8(clpt(&["preset", "simulation-1"], None).stdout).unwrap();
    let args = [
        "map",
        "-",
        "--cells",
        "4x3",
        "--extent=-30000,-10000,-5000,15000",
        "--metric",
        "error-at:10",
        "--threads",
        "2",
    ];
    let out = clpt(&args, Some(&scenario));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert!(lines[0].starts_with("# |x - z| at t = 10.00 h (m)"), "{}", lines[0]);
    assert_eq!(lines[1], "start_x_m,start_y_m,value_m");
    assert_eq!(lines.len(), 2 + 12);
    // The first cell's centre, and a positive error there.
    let first: Vec<f64> = lines[2].split(',').map(|v| v.parse().unwrap()).collect();
    assert_eq!(&first[..2], &[-27_500.0, -5000.0 + 20_000.0 / 6.0]);
    assert!(first[2] > 0.0);
    let dir = std::env::temp_dir().join(format!("clpt-map-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let png = dir.join("map.png");
    let png_s = png.to_str().unwrap();
    let mut png_args = args.to_vec();
    png_args.extend(["--format", "png", "--output", png_s]);
    let out = clpt(&png_args, Some(&scenario));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    // 4 cells of 128 px, an 8 px gap and a 24 px colour bar.
    let width = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    assert_eq!(width, 4 * 128 + 8 + 24);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn map_refuses_bad_arguments_in_one_line() {
    let scenario = String::from_utf8(clpt(&["preset", "simulation-1"], None).stdout).unwrap();
    for (extra, needle) in [
        (vec!["--cells", "0x3", "--extent=0,1,0,1"], "cells"),
        (vec!["--extent=0,1,0"], "--extent"),
        (vec!["--extent=0,1,0,1", "--metric", "mc-p95"], "--metric mc-p95"),
        (vec!["--extent=0,1,0,1", "--metric", "speed"], "--metric"),
        (vec!["--extent=0,1,0,1", "--format", "png"], "--output"),
    ] {
        let mut args = vec!["map", "-"];
        args.extend(extra);
        assert_one_line_error(&clpt(&args, Some(&scenario)), needle);
    }
}

#[test]
fn estimate_is_gauss_newton_or_kalman_and_refuses_a_bad_model() {
    // Without GPS noise Gauss–Newton recovers the scenario's constant bias to round-off,
    // where the linear fit it starts from is off by its linearization.
    let mut s: serde_json::Value = serde_json::from_str(MINIMAL).unwrap();
    s["surfacing_period_s"] = serde_json::json!(10800);
    let truth = s["bias"]["velocity"].clone();
    let out = clpt(&["estimate", "-"], Some(&s.to_string()));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let est = &v["estimate"];
    let lin = v["linear_fit_after_each_fix"].as_array().unwrap().last().unwrap()["bias_m_s"].clone();
    for c in 0..2 {
        let t = truth[c].as_f64().unwrap();
        assert!(
            (est["bias_m_s"][c].as_f64().unwrap() - t).abs() < 1e-8,
            "{est} vs {truth}"
        );
        assert!(
            (lin[c].as_f64().unwrap() - t).abs() > 1e-7,
            "the linear fit is not exact: {lin}"
        );
    }
    assert!(est["assumes"].as_str().unwrap().contains("no GPS noise set"), "{est}");
    // The Kalman filter for a time-varying bias: f at the last dive's end.
    s["gps_noise_m"] = serde_json::json!(10);
    let out = clpt(
        &[
            "estimate",
            "-",
            "--estimator",
            "gauss-markov",
            "--gm-std-m-s",
            "0.02",
            "--gm-tau-h",
            "12",
        ],
        Some(&s.to_string()),
    );
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["estimate"]["method"], "kalman");
    assert!(v["estimate"]["at_s"].as_f64().unwrap() > 0.0);
    assert!(
        v["estimate"]["assumes"]
            .as_str()
            .unwrap()
            .contains("σ 0.02 m/s, τ 12.0 h"),
        "{v}"
    );
    let bad = clpt(
        &["estimate", "-", "--estimator", "gauss-markov", "--gm-tau-h", "0"],
        Some(&s.to_string()),
    );
    assert_one_line_error(&bad, "estimator.tau_s");
}
