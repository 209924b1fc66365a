//! One seed of the field case against an independent computation: the numpy
//! script `tests/data/field_seed_1/reference.py` (its own RK4, controller,
//! harmonic least squares and first-order predictions by central differences
//! of its own simulation) reads the seed's random draws from `inputs.json` —
//! the true flow-error record, the dives' flow-error samples and the GPS
//! noise of each fix — and wrote `reference.json`. Every deterministic step
//! after the draws is computed twice, here and there, and must agree.
//!
//! `CLPT_WRITE_FIELD_INPUTS=1 cargo test -p clpt_engine --test field_reference`
//! writes `inputs.json` again; then run the script (see its header).

use clpt_engine::Vec2;
use clpt_engine::estimation::harmonics::Series;
use clpt_engine::studies::field::{FieldCase, field_case, fitted_constituents};
use serde_json::{Value, json};

const SEED: u64 = 1;
const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/field_seed_1");

fn series_json(s: &Series) -> Value {
    json!({"t_s": s.t_s, "u": s.u, "v": s.v})
}

fn pairs(v: &[Vec2]) -> Value {
    json!(v.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>())
}

/// The seed's draws and the scenario they enter, as the script reads them.
fn inputs(case: &FieldCase) -> Value {
    let s = &case.scenario;
    let clpt_engine::Bias::Series { t_s, u, v } = &s.bias else {
        panic!("the field case's truth is a series")
    };
    let noise: Vec<Vec2> = case
        .run
        .fixes
        .iter()
        .map(|f| f.position_m - case.run.real_m[f.index])
        .collect();
    json!({
        "seed": case.seed,
        "speed_m_s": s.speed,
        "dt_s": s.dt_s,
        "duration_s": s.duration_s,
        "surfacing_period_s": s.surfacing_period_s,
        "start_m": s.start,
        "goal_m": s.goal,
        "model_flow": serde_json::to_value(&s.model_flow).unwrap(),
        "truth": {"t_s": t_s, "u": u, "v": v},
        "history": series_json(&case.history),
        "window_samples": series_json(&case.window_samples),
        "fitted_constituents": fitted_constituents(&case.history),
        "fix_times_s": case.run.fixes.iter().map(|f| f.t_s).collect::<Vec<_>>(),
        "gps_noise_m": pairs(&noise),
    })
}

fn read_json(name: &str) -> Value {
    let path = format!("{DIR}/{name}");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn vec2s(v: &Value) -> Vec<Vec2> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|p| Vec2::new(p[0].as_f64().unwrap(), p[1].as_f64().unwrap()))
        .collect()
}

fn assert_close(ours: &[Vec2], theirs: &[Vec2], tol_m: f64, what: &str) {
    assert_eq!(ours.len(), theirs.len(), "{what}: number of fixes");
    for (k, (a, b)) in ours.iter().zip(theirs).enumerate() {
        assert!((a - b).norm() <= tol_m, "{what} at fix {k}: ours {a:?}, numpy's {b:?}");
    }
}

#[test]
fn the_committed_inputs_are_seed_1s_draws() {
    let case = field_case(SEED).unwrap();
    let ours = inputs(&case);
    if std::env::var_os("CLPT_WRITE_FIELD_INPUTS").is_some() {
        std::fs::create_dir_all(DIR).unwrap();
        std::fs::write(
            format!("{DIR}/inputs.json"),
            serde_json::to_string_pretty(&ours).unwrap() + "\n",
        )
        .unwrap();
    }
    // serde_json writes the shortest string that reads back as the same f64: equal values, equal JSON.
    assert_eq!(
        read_json("inputs.json"),
        ours,
        "inputs.json is no longer the program's seed 1"
    );
}

#[test]
fn seed_1_matches_the_independent_numpy_computation() {
    let case = field_case(SEED).unwrap();
    let r = read_json("reference.json");
    // The fixes: the same draws through two simulators (RK4 at 30 s both).
    assert_close(&case.observed_m, &vec2s(&r["observed_m"]), 1e-6, "observed error");
    // The predictions: our tangent-linear model against numpy's central
    // differences of its own simulation (second-order error ~1e-5 m).
    for (ours, key) in [
        (&case.predicted_constant_m, "predicted_constant_m"),
        (&case.predicted_forecast_m, "predicted_forecast_m"),
        (&case.predicted_truth_m, "predicted_truth_m"),
    ] {
        assert_close(ours, &vec2s(&r[key]), 1e-3, key);
    }
    let mean = vec2s(&json!([r["window_mean_m_s"]]))[0];
    assert!((case.window_mean_m_s - mean).norm() < 1e-15, "window mean");
    for (ours, key) in [
        (case.rms_constant_m, "rms_constant_m"),
        (case.rms_forecast_m, "rms_forecast_m"),
        (case.rms_truth_m, "rms_truth_m"),
        (case.rms_norm_constant_m, "rms_norm_constant_m"),
        (case.rms_norm_forecast_m, "rms_norm_forecast_m"),
    ] {
        let theirs = r[key].as_f64().unwrap();
        let ours = ours.unwrap();
        assert!(
            (ours - theirs).abs() <= 1e-3,
            "{key}: ours {ours} m, numpy's {theirs} m"
        );
    }
}
