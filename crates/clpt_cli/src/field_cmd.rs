//! `clpt field`: the synthetic field case of `clpt_engine::field`, for one
//! seed (every series) or as a distribution over many seeds (`--seeds N`:
//! median and quartiles of each prediction's RMS).

use clpt_engine::Vec2;
use clpt_engine::field::{self, field_case, field_statistics};
use serde_json::{Value, json};

/// Most seeds `--seeds` accepts.
pub const MAX_SEEDS: u64 = 1000;

fn paper() -> Value {
    json!({"rms_constant_m": 760.0, "rms_forecast_m": 1300.0})
}

fn setup() -> Value {
    json!({
        "history_h": field::HISTORY_S / 3600.0,
        "window_h": field::WINDOW_S / 3600.0,
        "dive_h": field::DIVE_S / 3600.0,
        "flow_error_noise_m_s": field::FLOW_ERROR_NOISE_M_S,
        "subtidal_std_m_s": field::SUBTIDAL_STD_M_S,
        "subtidal_tau_h": field::SUBTIDAL_TAU_S / 3600.0,
        "gps_noise_m": field::GPS_NOISE_M,
        "truth_constituents": field::truth_constituents().iter().map(|c| c.name.clone()).collect::<Vec<_>>(),
    })
}

/// The field case for one seed, as pretty JSON.
pub fn one_seed(seed: u64) -> Result<String, String> {
    let fc = field_case(seed).map_err(|e| e.to_string())?;
    let pts = |v: &[Vec2]| v.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>();
    let out = json!({
        "seed": seed,
        "history_h": fc.history.record_length_s() / 3600.0,
        "fit": fc.fit,
        "phase_reference": clpt_engine::harmonics::PHASE_REFERENCE,
        "window_mean_m_s": [fc.window_mean_m_s.x, fc.window_mean_m_s.y],
        "fix_times_s": fc.fix_times_s,
        "distance_to_goal_m": fc.distance_to_goal_m,
        "observed_error_m": pts(&fc.observed_m),
        "predicted_constant_m": pts(&fc.predicted_constant_m),
        "predicted_forecast_m": pts(&fc.predicted_forecast_m),
        "predicted_dive_m": pts(&fc.predicted_dive_m),
        "predicted_truth_m": pts(&fc.predicted_truth_m),
        "rms_constant_m": fc.rms_constant_m,
        "rms_forecast_m": fc.rms_forecast_m,
        "rms_dive_m": fc.rms_dive_m,
        "rms_truth_m": fc.rms_truth_m,
        "setup": setup(),
        "paper": paper(),
    });
    serde_json::to_string_pretty(&out)
        .map(|s| s + "\n")
        .map_err(|e| e.to_string())
}

/// The field case over seeds `1..=n`, as pretty JSON.
pub fn many_seeds(n: u64) -> Result<String, String> {
    if !(1..=MAX_SEEDS).contains(&n) {
        return Err(format!("--seeds must be in [1, {MAX_SEEDS}], got {n}"));
    }
    let st = field_statistics(1..=n).map_err(|e| e.to_string())?;
    let mut out = serde_json::to_value(&st).map_err(|e| e.to_string())?;
    out["setup"] = setup();
    out["paper"] = paper();
    serde_json::to_string_pretty(&out)
        .map(|s| s + "\n")
        .map_err(|e| e.to_string())
}
