//! The paper's field case, reproduced on synthetic data: a 7-day history of
//! flow error (a tidal residual around the mean bias, plus Gauss–Markov
//! noise) is fitted; the next 28 h are simulated with sampled control; the
//! error observed at the surfacings is compared with the error predicted from
//! (a) the constant mean bias and (b) the harmonic forecast of the fit.

use crate::bias::{Bias, gauss_markov_series};
use crate::error::EngineError;
use crate::estimate::rms_difference;
use crate::geom::Vec2;
use crate::harmonics::{self, HarmonicFit, Series};
use crate::presets::{self, PAPER_BIAS_M_S};
use crate::scenario::Scenario;
use crate::simulate::{Run, simulate};
use crate::tide::{Constituent, HarmonicSeries};

/// Length of the fitted history, s (7 days).
pub const HISTORY_S: f64 = 7.0 * 86_400.0;
/// Length of the predicted window, s (28 h).
pub const WINDOW_S: f64 = 28.0 * 3600.0;
/// Sampling of the flow-error record, s (hourly).
pub const RECORD_STEP_S: f64 = 3600.0;

/// Everything the field case computes.
#[derive(Debug, Clone)]
pub struct FieldCase {
    /// The flow-error record before the run (times negative, t = 0 at the run's start).
    pub history: Series,
    /// The harmonic fit of the history (constituents by the Rayleigh criterion).
    pub fit: HarmonicFit,
    /// The scenario: sampled control, the true bias as a series.
    pub scenario: Scenario,
    /// Its simulation (fixes are the observations).
    pub run: Run,
    /// Surfacing times, s.
    pub fix_times_s: Vec<f64>,
    /// Observed errors at the fixes, `fix − z`, m.
    pub observed_m: Vec<Vec2>,
    /// Predicted errors from the constant mean bias of the history, m.
    pub predicted_constant_m: Vec<Vec2>,
    /// Predicted errors from the harmonic forecast, m.
    pub predicted_forecast_m: Vec<Vec2>,
    /// RMS of predicted − observed, constant mean bias, m.
    pub rms_constant_m: Option<f64>,
    /// RMS of predicted − observed, harmonic forecast, m.
    pub rms_forecast_m: Option<f64>,
}

/// The synthetic truth: mean bias + M2 and K1 residual + Gauss–Markov noise,
/// hourly from `−HISTORY_S` to `WINDOW_S`.
fn truth_record(seed: u64) -> Series {
    let tides = [
        Constituent {
            name: "M2".into(),
            major: 0.035,
            minor: 0.012,
            inclination_deg: 20.0,
            phase_deg: 40.0,
            period_h: None,
        },
        Constituent {
            name: "K1".into(),
            major: 0.012,
            minor: -0.004,
            inclination_deg: 110.0,
            phase_deg: 200.0,
            period_h: None,
        },
    ];
    let hs = HarmonicSeries::from_constituents(&tides, "field").unwrap_or_default();
    let n = ((HISTORY_S + WINDOW_S) / RECORD_STEP_S) as usize + 1;
    let noise = gauss_markov_series(Vec2::zeros(), 0.012, 8.0 * 3600.0, RECORD_STEP_S, n, seed);
    let mut s = Series::default();
    for (k, dn) in noise.iter().enumerate() {
        let t = -HISTORY_S + k as f64 * RECORD_STEP_S;
        let f = Vec2::new(PAPER_BIAS_M_S[0], PAPER_BIAS_M_S[1]) + hs.value(t) + dn;
        s.t_s.push(t);
        s.u.push(f.x);
        s.v.push(f.y);
    }
    s
}

/// The field case's scenario without its bias (tidal model flow, sampled control every 3.5 h).
pub fn base_scenario() -> Scenario {
    let mut s = presets::PresetId::Simulation2.scenario();
    s.name = Some(presets::PresetId::FieldCase.title().into());
    s.description = Some(
        "A glider far from its goal, surfacing every 3.5 h for a GPS fix (10 m noise) and holding its heading underwater. \
         The real ocean's bias is a tidal residual around the mean bias plus noise; the prediction uses the mean bias \
         or the harmonic forecast fitted on the 7 days before."
            .into(),
    );
    s.start = [-30_000.0, 12_000.0];
    s.duration_s = WINDOW_S;
    s.surfacing_period_s = Some(3.5 * 3600.0);
    s.gps_noise_m = 10.0;
    s.gps_seed = 7;
    s
}

/// The history (before t = 0) and the scenario whose bias is the truth after t = 0.
pub fn truth_scenario(seed: u64) -> (Series, Scenario) {
    let record = truth_record(seed);
    let split = record.t_s.partition_point(|&t| t < 0.0);
    let history = Series {
        t_s: record.t_s[..split].to_vec(),
        u: record.u[..split].to_vec(),
        v: record.v[..split].to_vec(),
    };
    let mut scenario = base_scenario();
    scenario.bias = Bias::Series {
        t_s: record.t_s[split..].to_vec(),
        u: record.u[split..].to_vec(),
        v: record.v[split..].to_vec(),
    };
    (history, scenario)
}

/// Computes the field case for a seed of the synthetic noise.
pub fn field_case(seed: u64) -> Result<FieldCase, EngineError> {
    let (history, scenario) = truth_scenario(seed);
    let names = harmonics::auto_constituents(history.record_length_s());
    let fit = harmonics::fit(&history, &names)?;
    let run = simulate(&scenario)?;

    // (b) The forecast: the fit continued past t = 0, as the run's bias.
    let mut forecast = scenario.clone();
    forecast.bias = fit.as_bias(0.0);
    let forecast_run = simulate(&forecast)?;

    let mut out = FieldCase {
        history,
        scenario,
        fix_times_s: Vec::new(),
        observed_m: Vec::new(),
        predicted_constant_m: Vec::new(),
        predicted_forecast_m: Vec::new(),
        rms_constant_m: None,
        rms_forecast_m: None,
        fit,
        run,
    };
    let mean = Vec2::new(out.fit.mean[0], out.fit.mean[1]);
    for f in &out.run.fixes {
        let (Some(m), Some(e_fc)) = (out.run.sensitivity_s[f.index], forecast_run.err_lin_m[f.index]) else {
            continue;
        };
        if f.t_s == 0.0 {
            continue;
        }
        out.fix_times_s.push(f.t_s);
        out.observed_m.push(f.observed_error(&out.run));
        // (a) e = M(t) f for the constant mean bias.
        out.predicted_constant_m.push(m * mean);
        out.predicted_forecast_m.push(e_fc);
    }
    out.rms_constant_m = rms_difference(&out.predicted_constant_m, &out.observed_m);
    out.rms_forecast_m = rms_difference(&out.predicted_forecast_m, &out.observed_m);
    Ok(out)
}
