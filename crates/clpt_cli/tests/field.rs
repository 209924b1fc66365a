//! `clpt field --seeds N`: the field case's RMS figures as a distribution over seeds.

use std::process::Command;

fn clpt(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_clpt"))
        .args(args)
        .output()
        .expect("spawn clpt")
}

#[test]
fn seeds_give_quartiles_of_each_prediction() {
    let out = clpt(&["field", "--seeds", "5"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rows = v["seeds"].as_array().unwrap();
    assert_eq!(rows.len(), 5);
    for key in ["constant_m", "forecast_m", "dive_m", "truth_m"] {
        let mut x: Vec<f64> = rows.iter().map(|r| r[key].as_f64().unwrap()).collect();
        x.sort_by(f64::total_cmp);
        // Five values: the quartiles are the 2nd, 3rd and 4th order statistics.
        assert_eq!(v[key]["q1"].as_f64().unwrap(), x[1], "{key}");
        assert_eq!(v[key]["median"].as_f64().unwrap(), x[2], "{key}");
        assert_eq!(v[key]["q3"].as_f64().unwrap(), x[3], "{key}");
    }
    // Seed 3 of the distribution is `clpt field --seed 3`.
    let one: serde_json::Value = serde_json::from_slice(&clpt(&["field", "--seed", "3"]).stdout).unwrap();
    assert_eq!(rows[2]["seed"], 3);
    assert_eq!(rows[2]["constant_m"], one["rms_constant_m"]);
    assert_eq!(rows[2]["forecast_m"], one["rms_forecast_m"]);
    assert_eq!(v["paper"]["rms_constant_m"], 760.0);
}

#[test]
fn by_default_twenty_seeds_of_vectors_and_norms_and_a_sweep_of_the_subtidal_sigma() {
    let out = clpt(&["field"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rows = v["seeds"].as_array().unwrap();
    assert_eq!(rows.len(), 20, "the default is seeds 1..=20");
    assert_eq!(v["subtidal_std_m_s"], 0.05);
    assert!(v["setup"]["assumption"].as_str().unwrap().contains("assumed"));
    for r in rows {
        // | |p| − |o| | ≤ |p − o| at every fix, so the norms' RMS is at most the vectors'.
        for (norm, vec) in [("constant_norm_m", "constant_m"), ("forecast_norm_m", "forecast_m")] {
            assert!(r[norm].as_f64().unwrap() <= r[vec].as_f64().unwrap() + 1e-9, "{r}");
        }
    }
    // One seed's norm figure is the distribution's row.
    let one: serde_json::Value = serde_json::from_slice(&clpt(&["field", "--seed", "4"]).stdout).unwrap();
    assert_eq!(rows[3]["forecast_norm_m"], one["rms_norm_forecast_m"]);
    // The sweep: without a subtidal part the 7 days before forecast the window far better.
    let out = clpt(&["field", "--seeds", "5", "--subtidal-sigma", "0,0.05"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let sweep = v["sweep"].as_array().unwrap();
    assert_eq!(sweep.len(), 2);
    let median = |k: usize| sweep[k]["forecast_m"]["median"].as_f64().unwrap();
    assert_eq!(
        sweep[1]["forecast_m"],
        serde_json::from_slice::<serde_json::Value>(&clpt(&["field", "--seeds", "5"]).stdout).unwrap()["forecast_m"]
    );
    assert!(
        median(0) < 0.5 * median(1),
        "σ 0: {} m, σ 0.05: {} m",
        median(0),
        median(1)
    );
    let bad = clpt(&["field", "--subtidal-sigma", "0.9"]);
    assert!(!bad.status.success());
    let err = String::from_utf8_lossy(&bad.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("--subtidal-sigma must be in [0, 0.5] m/s"), "{err}");
}

#[test]
fn bad_seed_counts_are_one_line_errors() {
    for args in [&["field", "--seeds", "0"][..], &["field", "--seeds", "1001"]] {
        let out = clpt(args);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.contains("--seeds must be in [1, 1000]"), "{err}");
    }
    let out = clpt(&["field", "--seed", "2", "--seeds", "3"]);
    assert!(!out.status.success(), "--seed and --seeds exclude each other");
}

// ---- clpt field --glider: a real deployment against a model ------------------

const NGDAC: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../clpt_glider/tests/data/ngdac");
const CMEMS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../clpt_ocean/tests/data/cmems-like-uovo.nc"
);

fn json_of(args: &[&str]) -> serde_json::Value {
    let out = clpt(args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

fn vec2s(v: &serde_json::Value) -> Vec<[f64; 2]> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|p| [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()])
        .collect()
}

#[test]
fn a_real_deployment_is_compared_with_the_predictions_of_each_bias() {
    let args = [
        "field",
        "--glider",
        NGDAC,
        "--model",
        CMEMS,
        "--layer",
        "surface",
        "--start",
        "2026-12-01T09:00:00Z",
        "--hours",
        "14",
        "--goal",
        "33.6,-78.6",
    ];
    let v = json_of(&args);
    // The start is the first fix at or after --start; the fixes compared are the later ones inside the window.
    assert_eq!(v["start_time"], "2026-12-01T09:24:00Z");
    let times: Vec<f64> = v["fix_times_s"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t.as_f64().unwrap())
        .collect();
    assert!(
        !times.is_empty() && times.iter().all(|&t| t > 0.0 && t <= 14.0 * 3600.0),
        "{times:?}"
    );

    // (a) is the mean of the flow error measured in the window — computed here by `clpt glider flow-error`.
    let fe = json_of(&[
        "glider",
        "flow-error",
        NGDAC,
        "--model",
        CMEMS,
        "--layer",
        "surface",
        "--start",
        "2026-12-01T09:24:00Z",
        "--format",
        "json",
    ]);
    let t0 = 1_796_117_040.0;
    let window: Vec<&serde_json::Value> = fe["samples"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| (0.0..=14.0 * 3600.0).contains(&(s["t_unix_s"].as_f64().unwrap() - t0)))
        .collect();
    assert_eq!(v["flow_error"]["samples_in_window"], window.len());
    let mean_u = window.iter().map(|s| s["u_m_s"].as_f64().unwrap()).sum::<f64>() / window.len() as f64;
    let bias = &v["predictions"]["window_mean"]["bias"];
    assert_eq!(bias["kind"], "constant");
    assert!((bias["velocity"][0].as_f64().unwrap() - mean_u).abs() < 1e-12);
    // (c) is those samples as a series, timed from the start fix.
    let series = &v["predictions"]["dive_series"]["bias"];
    assert_eq!(series["t_s"].as_array().unwrap().len(), window.len());
    assert_eq!(
        series["t_s"][0].as_f64().unwrap(),
        window[0]["t_unix_s"].as_f64().unwrap() - t0
    );
    // (b) needs 12.4 h of record before the start: here there is one sample, so it says why not.
    let why = v["predictions"]["harmonic_forecast"]["error"].as_str().unwrap();
    assert!(why.contains("M2 needs 12.4 h"), "{why}");

    // The observed error is fix − z: z from `clpt run` on the scenario the command reports.
    let dir = std::env::temp_dir().join(format!("clpt-field-real-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(CMEMS, dir.join("cmems-like-uovo.nc")).unwrap();
    let scenario = dir.join("scenario.json");
    std::fs::write(&scenario, v["scenario"].to_string()).unwrap();
    let run = json_of(&["run", scenario.to_str().unwrap(), "--format", "json"]);
    let column = |name: &str| -> Vec<f64> {
        run["series"][name]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let (run_t, run_zx, run_zy) = (column("t_s"), column("virtual_x_m"), column("virtual_y_m"));
    let (glider, observed) = (
        json_of(&["glider", "read", NGDAC, "--format", "json"]),
        vec2s(&v["observed_error_m"]),
    );
    let origin = &v["scenario"]["origin"];
    let (lat0, lon0) = (origin["lat_deg"].as_f64().unwrap(), origin["lon_deg"].as_f64().unwrap());
    let later: Vec<&serde_json::Value> = glider["fixes"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| f["t_unix_s"].as_f64().unwrap() > t0 && f["t_unix_s"].as_f64().unwrap() - t0 <= 14.0 * 3600.0)
        .collect();
    assert_eq!(later.len(), observed.len());
    for (f, obs) in later.iter().zip(&observed) {
        let t = f["t_unix_s"].as_f64().unwrap() - t0;
        let k = (0..run_t.len())
            .min_by(|&a, &b| (run_t[a] - t).abs().total_cmp(&(run_t[b] - t).abs()))
            .unwrap();
        // The same local frame as the engine's (an equirectangular projection about the origin, within 1 m here).
        let r = 6_371_000.0f64;
        let x = (f["lon_deg"].as_f64().unwrap() - lon0).to_radians() * r * lat0.to_radians().cos();
        let y = (f["lat_deg"].as_f64().unwrap() - lat0).to_radians() * r;
        let z = [run_zx[k], run_zy[k]];
        assert!(
            (obs[0] - (x - z[0])).abs() < 1.0 && (obs[1] - (y - z[1])).abs() < 1.0,
            "{obs:?} vs {:?}",
            [x - z[0], y - z[1]]
        );
    }
    // Each RMS is that of predicted − observed over the fixes it predicts.
    for name in ["window_mean", "dive_series"] {
        let p = &v["predictions"][name];
        let pred = vec2s(&p["predicted_error_m"]);
        let sq: f64 = pred
            .iter()
            .zip(&observed)
            .map(|(a, b)| (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2))
            .sum();
        let rms = (sq / pred.len() as f64).sqrt();
        assert!((p["rms_m"].as_f64().unwrap() - rms).abs() < 1e-6, "{name}");
    }
    let _ = std::fs::remove_dir_all(&dir);

    // The gliders steer as a Slocum does, against the previous dive's current, unless told F_M.
    assert_eq!(v["scenario"]["real_steering"], "previous_dive_current");
    assert!(
        v["control"]
            .as_str()
            .unwrap()
            .contains("previous dive's depth-averaged current")
    );
    let mut with_model = args.to_vec();
    with_model.extend(["--steering", "model"]);
    let m = json_of(&with_model);
    assert!(
        m["scenario"].get("real_steering").is_none(),
        "the default law is not written"
    );
    assert!(m["control"].as_str().unwrap().contains("against F_M at the fix"));
    let (own, fm) = (
        vec2s(&v["predictions"]["window_mean"]["predicted_error_m"]),
        vec2s(&m["predictions"]["window_mean"]["predicted_error_m"]),
    );
    let apart = own
        .iter()
        .zip(&fm)
        .map(|(a, b)| (a[0] - b[0]).hypot(a[1] - b[1]))
        .fold(0.0, f64::max);
    assert!(apart > 1.0, "the two laws predict {apart} m apart at most");
    // A transect's other end: the run shuttles, and the reported scenario has it in the local frame.
    let mut shuttle = args.to_vec();
    shuttle.extend(["--transect-end", "33.48,-78.88"]);
    let t = json_of(&shuttle);
    let end = t["scenario"]["transect_end"].as_array().expect("a transect end");
    let (lat0, lon0) = (
        t["scenario"]["origin"]["lat_deg"].as_f64().unwrap(),
        t["scenario"]["origin"]["lon_deg"].as_f64().unwrap(),
    );
    let r = 6_371_000.0f64;
    let x = (-78.88 - lon0).to_radians() * r * lat0.to_radians().cos();
    let y = (33.48 - lat0).to_radians() * r;
    assert!(
        (end[0].as_f64().unwrap() - x).abs() < 1.0 && (end[1].as_f64().unwrap() - y).abs() < 1.0,
        "{end:?}"
    );
    assert_eq!(t["fix_times_s"], v["fix_times_s"]);
    let out = clpt(&[&shuttle[..shuttle.len() - 1], &["north"]].concat());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("--transect-end must be LAT,LON"),
        "{err}"
    );

    // Refusals name the option.
    for (bad, needle) in [
        (["--goal", "north"], "--goal must be LAT,LON"),
        (["--start", "2027-01-01T00:00:00Z"], "--start: no fix at or after"),
        (["--hours", "0"], "--hours must be in"),
    ] {
        let mut a: Vec<&str> = args.to_vec();
        let i = a.iter().position(|x| *x == bad[0]).unwrap();
        a[i + 1] = bad[1];
        let out = clpt(&a);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle) && !err.contains("panicked"), "{err}");
    }
}

#[test]
fn a_slocum_deployment_gives_its_own_goal() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../clpt_glider/tests/data/slocum");
    let files: Vec<String> = ["000", "001", "002"]
        .iter()
        .flat_map(|n| ["sbd", "tbd"].map(|e| format!("{dir}/amadeus-2014-204-05-{n}.{e}")))
        .collect();
    let model = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/scenario-simulation-1.json");
    let mut args = vec!["field", "--glider"];
    args.extend(files.iter().map(String::as_str));
    args.extend(["--model", model, "--start", "2014-07-24T17:00:00Z", "--hours", "2"]);
    let v = json_of(&args);
    // The files' c_wpt_lat/c_wpt_lon: 54.28° N 7.575° E, then a switch to 54.288° N 7.467° E at 18:14 UTC.
    assert_eq!(
        (v["goal"]["lat_deg"].as_f64(), v["goal"]["lon_deg"].as_f64()),
        (Some(54.28), Some(7.575))
    );
    assert!(
        v["goal_from"].as_str().unwrap().contains("c_wpt_lat/c_wpt_lon"),
        "{}",
        v["goal_from"]
    );
    let sw = v["waypoint_switches_in_window"].as_array().unwrap();
    assert_eq!(sw.len(), 1);
    assert!(
        sw[0]["time"].as_str().unwrap().starts_with("2014-07-24T18:14"),
        "{sw:?}"
    );
    assert!(
        v["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().contains("switched waypoint"))
    );
    // --goal overrides, and says so.
    args.extend(["--goal", "54.3,7.5"]);
    let v = json_of(&args);
    assert_eq!(v["goal_from"], "--goal");
    assert_eq!(v["goal"]["lat_deg"].as_f64(), Some(54.3));
}
