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
