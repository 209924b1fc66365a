//! The paper's field case, reproduced on synthetic data, with the
//! comparison made the way the paper made it.
//!
//! - **Truth.** The flow error `f(t)` (spatially uniform) is the paper's mean
//!   bias, plus a tidal residual of five constituents — M2, S2, N2, K1, O1, of
//!   which 7 days can separate only M2 and K1 (Rayleigh: S2 from M2 needs
//!   14.8 days, O1 from K1 13.7, N2 from M2 27.6) — plus a subtidal
//!   Gauss–Markov part ([`SUBTIDAL_STD_M_S`], τ = [`SUBTIDAL_TAU_S`]) and a
//!   weak fast one; sampled every [`RECORD_STEP_S`] and linear between.
//! - **Observations of the flow error** are per dive, as a glider gives them
//!   (its depth-averaged current minus the model): the mean of `f` over each
//!   3.5 h dive plus measurement noise ([`FLOW_ERROR_NOISE_M_S`] per component).
//!   The 7 days before the run give 48 of them, the 28 h window 8.
//! - **The glider** starts 23 km east-north-east of the presets' origin and
//!   steers toward a goal 46 km away on the other side of it, against the mean
//!   model flow, surfacing every 3.5 h (GPS noise 10 m): in seeds 1–60 it stays
//!   more than 13 km from its goal for the whole window (and within 23.2 km of
//!   the origin; the goal is 23.4 km from it), so the comparison measures
//!   the bias model, not the arrival.
//! - **Predictions** of the error at the 8 fixes after the start, each the
//!   linearized error of a bias: (a) the constant mean of the window's
//!   flow-error samples — the paper's hindcast "constant f"; (b) the harmonic
//!   forecast of the 7 days before (constituents by the Rayleigh criterion
//!   and below the dives' Nyquist frequency); (c) the dive-by-dive estimates of
//!   the run's own fixes (linear between dive midpoints: a hindcast from the
//!   very fixes it is scored on, so a consistency check, not a forecast); and,
//!   as the floor, (d) the true `f(t)`: what remains is linearization error and
//!   GPS noise.
//! - **Figures** are RMS of predicted − observed error over the fixes, as a
//!   distribution over seeds ([`field_statistics`]: median and quartiles).

use crate::base::error::EngineError;
use crate::base::geom::Vec2;
use crate::estimation::dive::dive_by_dive;
use crate::estimation::estimate::{rms_difference, rms_norm_difference};
use crate::estimation::harmonics::{self, HarmonicFit, Series};
use crate::flows::bias::{Bias, gauss_markov_series};
use crate::flows::tide::{Constituent, HarmonicSeries, speed_deg_per_h};
use crate::scenario::Scenario;
use crate::scenario::paper::{self, PAPER_BIAS_M_S};
use crate::simulation::simulate::{Run, simulate};
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};

/// Length of the fitted history, s (7 days).
pub const HISTORY_S: f64 = 7.0 * 86_400.0;
/// Length of the predicted window, s (28 h).
pub const WINDOW_S: f64 = 28.0 * 3600.0;
/// One dive, surfacing to surfacing, s (3.5 h).
pub const DIVE_S: f64 = 3.5 * 3600.0;
/// Sampling of the true flow-error record, s (linear between samples).
pub const RECORD_STEP_S: f64 = 1800.0;
/// Measurement noise of a dive's flow-error sample, per component, m/s.
pub const FLOW_ERROR_NOISE_M_S: f64 = 0.01;
/// Standard deviation of the subtidal part of the truth, per component, m/s:
/// an assumption (the paper does not give it) that sets how far the harmonic
/// forecast (b) can see; [`field_case_with`] takes another.
pub const SUBTIDAL_STD_M_S: f64 = 0.05;
/// The subtidal standard deviations `clpt field --subtidal-sigma` accepts, m/s.
pub const SUBTIDAL_STD_RANGE: crate::base::validate::Range = crate::base::validate::Range::closed(0.0, 0.5, "m/s");
/// Seeds the field case is reported over by default (median and quartiles).
pub const DEFAULT_SEEDS: u64 = 20;
/// Correlation time of the subtidal part, s (3 days).
pub const SUBTIDAL_TAU_S: f64 = 3.0 * 86_400.0;
/// Standard deviation of the fast part (internal waves, mixing), per component, m/s.
pub const FAST_STD_M_S: f64 = 0.012;
/// Correlation time of the fast part, s (8 h).
pub const FAST_TAU_S: f64 = 8.0 * 3600.0;
/// GPS noise of the fixes, per component, m.
pub const GPS_NOISE_M: f64 = 10.0;

/// Everything the field case computes for one seed.
#[derive(Debug, Clone)]
pub struct FieldCase {
    /// The seed of the synthetic truth and noise.
    pub seed: u64,
    /// The flow-error samples of the 48 dives before the run (mid-dive times, negative; t = 0 at the run's start).
    pub history: Series,
    /// The flow-error samples of the 8 dives of the window.
    pub window_samples: Series,
    /// The harmonic fit of the history.
    pub fit: HarmonicFit,
    /// (a) The window's mean flow error, m/s: the hindcast constant bias.
    pub window_mean_m_s: Vec2,
    /// The scenario: sampled control, the true bias as a series.
    pub scenario: Scenario,
    /// Its simulation (fixes are the observations).
    pub run: Run,
    /// Surfacing times after the start, s.
    pub fix_times_s: Vec<f64>,
    /// Observed errors at the fixes, `fix − z`, m.
    pub observed_m: Vec<Vec2>,
    /// (a) Predicted errors from the window-mean bias, m.
    pub predicted_constant_m: Vec<Vec2>,
    /// (b) Predicted errors from the harmonic forecast, m.
    pub predicted_forecast_m: Vec<Vec2>,
    /// (c) Predicted errors from the dive-by-dive estimates, m.
    pub predicted_dive_m: Vec<Vec2>,
    /// (d) Predicted errors from the true `f(t)` (the floor), m.
    pub predicted_truth_m: Vec<Vec2>,
    /// RMS of predicted − observed, (a), m.
    pub rms_constant_m: Option<f64>,
    /// RMS of predicted − observed, (b), m.
    pub rms_forecast_m: Option<f64>,
    /// RMS of predicted − observed, (c), m.
    pub rms_dive_m: Option<f64>,
    /// RMS of predicted − observed, (d), m.
    pub rms_truth_m: Option<f64>,
    /// RMS of |predicted| − |observed|, (a), m (the paper's metric read on norms).
    pub rms_norm_constant_m: Option<f64>,
    /// RMS of |predicted| − |observed|, (b), m.
    pub rms_norm_forecast_m: Option<f64>,
    /// The subtidal standard deviation of the truth, m/s.
    pub subtidal_std_m_s: f64,
    /// Distance of the real glider from its goal at each fix, m.
    pub distance_to_goal_m: Vec<f64>,
}

/// The tidal residual of the truth (the model's tidal error): M2, S2, N2, K1, O1.
pub fn truth_constituents() -> Vec<Constituent> {
    let c = paper::constituent;
    vec![
        c("M2", 0.035, 0.012, 20.0, 40.0),
        c("S2", 0.014, 0.004, 35.0, 100.0),
        c("N2", 0.008, 0.002, 10.0, 300.0),
        c("K1", 0.012, -0.004, 110.0, 200.0),
        c("O1", 0.009, -0.003, 95.0, 60.0),
    ]
}

/// The true flow error, every [`RECORD_STEP_S`] from `−HISTORY_S` to `WINDOW_S`.
fn truth_record(seed: u64, subtidal_std_m_s: f64) -> Series {
    let hs = HarmonicSeries::from_constituents(&truth_constituents(), "field").unwrap_or_default();
    let n = ((HISTORY_S + WINDOW_S) / RECORD_STEP_S).round() as usize + 1;
    let mix = |k: u64| seed.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(k);
    let slow = gauss_markov_series(
        Vec2::zeros(),
        subtidal_std_m_s,
        SUBTIDAL_TAU_S,
        RECORD_STEP_S,
        n,
        mix(1),
    );
    let fast = gauss_markov_series(Vec2::zeros(), FAST_STD_M_S, FAST_TAU_S, RECORD_STEP_S, n, mix(2));
    let mean = Vec2::new(PAPER_BIAS_M_S[0], PAPER_BIAS_M_S[1]);
    let mut s = Series::default();
    for k in 0..n {
        let t = -HISTORY_S + k as f64 * RECORD_STEP_S;
        let f = mean + hs.value(t) + slow[k] + fast[k];
        s.t_s.push(t);
        s.u.push(f.x);
        s.v.push(f.y);
    }
    s
}

/// The mean of the piecewise-linear record over `[t0, t1]` (both on its grid): trapezoid, exact.
fn record_mean(r: &Series, t0: f64, t1: f64) -> Vec2 {
    let (i0, i1) = (
        r.t_s.partition_point(|&t| t < t0 - 1e-6),
        r.t_s.partition_point(|&t| t <= t1 + 1e-6),
    );
    let mut acc = Vec2::zeros();
    for k in i0..i1.saturating_sub(1) {
        let h = r.t_s[k + 1] - r.t_s[k];
        acc += Vec2::new(r.u[k] + r.u[k + 1], r.v[k] + r.v[k + 1]) * (0.5 * h);
    }
    acc / (t1 - t0)
}

/// Per-dive flow-error samples over `[t0, t1)`: dive means plus measurement noise, at mid-dive.
fn dive_samples(r: &Series, t0: f64, t1: f64, rng: &mut rand_pcg::Pcg64) -> Series {
    let mut s = Series::default();
    let dives = ((t1 - t0) / DIVE_S).round() as usize;
    for k in 0..dives {
        let (a, b) = (t0 + k as f64 * DIVE_S, t0 + (k + 1) as f64 * DIVE_S);
        let m = record_mean(r, a, b);
        let (nu, nv): (f64, f64) = (StandardNormal.sample(rng), StandardNormal.sample(rng));
        s.t_s.push(0.5 * (a + b));
        s.u.push(m.x + FLOW_ERROR_NOISE_M_S * nu);
        s.v.push(m.y + FLOW_ERROR_NOISE_M_S * nv);
    }
    s
}

/// The field case's name.
pub const TITLE: &str = "Field case";

/// The field case's scenario without its bias (the tidal model flow of `simulation-2`).
pub fn base_scenario() -> Scenario {
    let mut s = Scenario {
        model_flow: paper::simulation_2_flow(),
        ..paper::base()
    };
    s.name = Some(TITLE.into());
    s.description = Some(
        "A glider 46 km from its goal, steering against the mean model flow and surfacing every 3.5 h for a GPS fix \
         (10 m noise); it stays more than 13 km from the goal for the 28 h. The real ocean's bias is the paper's mean \
         plus a five-constituent tidal residual (7 days resolve only M2 and K1) and a subtidal part of days; the \
         predictions use the window's mean flow error, the harmonic forecast of the 7 days before, or the \
         dive-by-dive estimates."
            .into(),
    );
    s.start = [22_000.0, 6_000.0];
    s.goal = [-22_000.0, -8_000.0];
    s.duration_s = WINDOW_S;
    s.surfacing_period_s = Some(DIVE_S);
    s.gps_noise_m = GPS_NOISE_M;
    s.gps_seed = 7;
    s
}

/// The truth record (from `−HISTORY_S` to `WINDOW_S`), the history's per-dive
/// samples and the scenario whose bias is the truth over the window.
fn truth_parts(seed: u64, subtidal_std_m_s: f64) -> (Series, Series, Scenario) {
    let record = truth_record(seed, subtidal_std_m_s);
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed.wrapping_mul(0x2545_F491_4F6C_DD1D).wrapping_add(3));
    let history = dive_samples(&record, -HISTORY_S, 0.0, &mut rng);
    let split = record.t_s.partition_point(|&t| t < -1e-6);
    let mut scenario = base_scenario();
    scenario.bias = Bias::Series {
        t_s: record.t_s[split..].to_vec(),
        u: record.u[split..].to_vec(),
        v: record.v[split..].to_vec(),
    };
    scenario.gps_seed = seed.wrapping_add(7);
    (record, history, scenario)
}

/// The history's flow-error samples (before t = 0) and the scenario whose bias is the truth after t = 0.
pub fn truth_scenario(seed: u64) -> (Series, Scenario) {
    let (_, history, scenario) = truth_parts(seed, SUBTIDAL_STD_M_S);
    (history, scenario)
}

/// The constituents fitted to the history: the Rayleigh criterion's choice for
/// its length, without those faster than the dives' Nyquist frequency.
pub fn fitted_constituents(history: &Series) -> Vec<String> {
    let nyquist_period_h = 2.0 * DIVE_S / 3600.0;
    history
        .auto_constituents()
        .into_iter()
        .filter(|n| speed_deg_per_h(n).is_some_and(|w| 360.0 / w > nyquist_period_h))
        .collect()
}

/// Computes the field case for a seed of the synthetic truth and noise.
pub fn field_case(seed: u64) -> Result<FieldCase, EngineError> {
    field_case_with(seed, SUBTIDAL_STD_M_S)
}

/// [`field_case`] with another subtidal standard deviation of the truth, m/s
/// (in [`SUBTIDAL_STD_RANGE`]).
pub fn field_case_with(seed: u64, subtidal_std_m_s: f64) -> Result<FieldCase, EngineError> {
    SUBTIDAL_STD_RANGE.check(subtidal_std_m_s, "subtidal_std_m_s")?;
    let (record, history, scenario) = truth_parts(seed, subtidal_std_m_s);
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed.wrapping_mul(0x2545_F491_4F6C_DD1D).wrapping_add(4));
    let window_samples = dive_samples(&record, 0.0, WINDOW_S, &mut rng);
    let n_w = window_samples.t_s.len().max(1) as f64;
    let window_mean_m_s = Vec2::new(
        window_samples.u.iter().sum::<f64>() / n_w,
        window_samples.v.iter().sum::<f64>() / n_w,
    );
    let fit = harmonics::fit(&history, &fitted_constituents(&history))?;
    let prepared = scenario.prepare()?;
    let run = simulate(&scenario)?;

    let with_bias = |bias: Bias| {
        let mut s = scenario.clone();
        s.bias = bias;
        simulate(&s)
    };
    let forecast_run = with_bias(fit.as_bias(0.0))?;
    let constant_run = with_bias(Bias::Constant {
        velocity: [window_mean_m_s.x, window_mean_m_s.y],
    })?;
    let dives = dive_by_dive(&prepared, &run)?;
    let dive_run = if dives.is_empty() {
        None
    } else {
        let mid: Vec<f64> = dives.iter().map(|d| 0.5 * (d.t0_s + d.t1_s)).collect();
        Some(with_bias(Bias::Series {
            t_s: mid,
            u: dives.iter().map(|d| d.bias_m_s.x).collect(),
            v: dives.iter().map(|d| d.bias_m_s.y).collect(),
        })?)
    };

    let mut out = FieldCase {
        seed,
        history,
        window_samples,
        fit,
        window_mean_m_s,
        scenario,
        fix_times_s: Vec::new(),
        observed_m: Vec::new(),
        predicted_constant_m: Vec::new(),
        predicted_forecast_m: Vec::new(),
        predicted_dive_m: Vec::new(),
        predicted_truth_m: Vec::new(),
        rms_constant_m: None,
        rms_forecast_m: None,
        rms_dive_m: None,
        rms_truth_m: None,
        rms_norm_constant_m: None,
        rms_norm_forecast_m: None,
        subtidal_std_m_s,
        distance_to_goal_m: Vec::new(),
        run,
    };
    let goal = Vec2::new(out.scenario.goal[0], out.scenario.goal[1]);
    for f in &out.run.fixes {
        if f.t_s == 0.0 {
            continue;
        }
        let k = f.index;
        let lin = |r: &Run| r.err_lin_m.get(k).copied().flatten();
        let (Some(truth), Some(constant), Some(forecast)) = (lin(&out.run), lin(&constant_run), lin(&forecast_run))
        else {
            continue;
        };
        out.fix_times_s.push(f.t_s);
        out.observed_m.push(f.observed_error(&out.run));
        out.predicted_truth_m.push(truth);
        out.predicted_constant_m.push(constant);
        out.predicted_forecast_m.push(forecast);
        if let Some(e) = dive_run.as_ref().and_then(lin) {
            out.predicted_dive_m.push(e);
        }
        out.distance_to_goal_m.push((goal - out.run.real_m[k]).norm());
    }
    out.rms_constant_m = rms_difference(&out.predicted_constant_m, &out.observed_m);
    out.rms_forecast_m = rms_difference(&out.predicted_forecast_m, &out.observed_m);
    out.rms_truth_m = rms_difference(&out.predicted_truth_m, &out.observed_m);
    out.rms_norm_constant_m = rms_norm_difference(&out.predicted_constant_m, &out.observed_m);
    out.rms_norm_forecast_m = rms_norm_difference(&out.predicted_forecast_m, &out.observed_m);
    if out.predicted_dive_m.len() == out.observed_m.len() {
        out.rms_dive_m = rms_difference(&out.predicted_dive_m, &out.observed_m);
    }
    Ok(out)
}

/// Median and quartiles of a sample (linear between order statistics, as
/// numpy's default `percentile`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Quartiles {
    /// First quartile.
    pub q1: f64,
    /// Median.
    pub median: f64,
    /// Third quartile.
    pub q3: f64,
}

impl Quartiles {
    /// The quartiles of `values` (`None` when empty or when a value is not finite).
    pub fn of(values: &[f64]) -> Option<Self> {
        if values.is_empty() || values.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        let at = |p: f64| {
            let x = p * (v.len() - 1) as f64;
            let (i, w) = (x.floor() as usize, x - x.floor());
            v[i] * (1.0 - w) + v[(i + 1).min(v.len() - 1)] * w
        };
        Some(Self {
            q1: at(0.25),
            median: at(0.5),
            q3: at(0.75),
        })
    }
}

/// The RMS figures of one seed, m.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SeedRms {
    /// The seed.
    pub seed: u64,
    /// (a) window-mean bias.
    pub constant_m: f64,
    /// (b) harmonic forecast.
    pub forecast_m: f64,
    /// (c) dive-by-dive estimates.
    pub dive_m: f64,
    /// (d) true `f(t)`: the floor.
    pub truth_m: f64,
    /// (a) on norms: RMS of |predicted| − |observed|.
    pub constant_norm_m: f64,
    /// (b) on norms.
    pub forecast_norm_m: f64,
}

/// The field case over many seeds.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FieldStatistics {
    /// Each seed's figures, in seed order.
    pub seeds: Vec<SeedRms>,
    /// (a) window-mean bias, m.
    pub constant_m: Quartiles,
    /// (b) harmonic forecast, m.
    pub forecast_m: Quartiles,
    /// (c) dive-by-dive estimates, m.
    pub dive_m: Quartiles,
    /// (d) true `f(t)`, m.
    pub truth_m: Quartiles,
    /// (a) on norms, m.
    pub constant_norm_m: Quartiles,
    /// (b) on norms, m.
    pub forecast_norm_m: Quartiles,
    /// The subtidal standard deviation of the truth, m/s.
    pub subtidal_std_m_s: f64,
    /// Share of seeds where the forecast's RMS is below the window mean's.
    pub forecast_beats_constant: f64,
}

/// The field case for each of `seeds`, and the distribution of its RMS figures.
pub fn field_statistics(seeds: impl IntoIterator<Item = u64>) -> Result<FieldStatistics, EngineError> {
    field_statistics_with(seeds, SUBTIDAL_STD_M_S)
}

/// [`field_statistics`] with another subtidal standard deviation of the truth, m/s.
pub fn field_statistics_with(
    seeds: impl IntoIterator<Item = u64>,
    subtidal_std_m_s: f64,
) -> Result<FieldStatistics, EngineError> {
    let mut rows = Vec::new();
    for seed in seeds {
        let fc = field_case_with(seed, subtidal_std_m_s)?;
        let missing = || EngineError::Input {
            source_name: "field case".into(),
            line: 0,
            message: format!("seed {seed}: no fix after the start to compare predictions with"),
        };
        rows.push(SeedRms {
            seed,
            constant_m: fc.rms_constant_m.ok_or_else(missing)?,
            forecast_m: fc.rms_forecast_m.ok_or_else(missing)?,
            dive_m: fc.rms_dive_m.ok_or_else(missing)?,
            truth_m: fc.rms_truth_m.ok_or_else(missing)?,
            constant_norm_m: fc.rms_norm_constant_m.ok_or_else(missing)?,
            forecast_norm_m: fc.rms_norm_forecast_m.ok_or_else(missing)?,
        });
    }
    let q = |f: fn(&SeedRms) -> f64| Quartiles::of(&rows.iter().map(f).collect::<Vec<_>>());
    let none = || EngineError::Input {
        source_name: "field case".into(),
        line: 0,
        message: "no seeds".into(),
    };
    let beats = rows.iter().filter(|r| r.forecast_m < r.constant_m).count() as f64 / rows.len().max(1) as f64;
    Ok(FieldStatistics {
        constant_m: q(|r| r.constant_m).ok_or_else(none)?,
        forecast_m: q(|r| r.forecast_m).ok_or_else(none)?,
        dive_m: q(|r| r.dive_m).ok_or_else(none)?,
        truth_m: q(|r| r.truth_m).ok_or_else(none)?,
        constant_norm_m: q(|r| r.constant_norm_m).ok_or_else(none)?,
        forecast_norm_m: q(|r| r.forecast_norm_m).ok_or_else(none)?,
        subtidal_std_m_s,
        forecast_beats_constant: beats,
        seeds: rows,
    })
}
