//! The field comparison on real data: a run from a glider's fix, the observed
//! error at its later fixes, and the linear predictions of that error from the
//! flow error the glider measured (each dive's depth-averaged current minus
//! `F_M`): (a) its mean over the window — the paper's constant f, a hindcast;
//! (b) the harmonic fit of the record before the start — a forecast; (c) the
//! samples of the window as a series — a hindcast dive by dive. Each is the
//! linearized error of the run with that bias, at the run's sample nearest
//! each fix; its figure is the RMS of predicted − observed over the fixes it
//! predicts (until the virtual glider arrives).

use crate::base::error::EngineError;
use crate::base::geom::Vec2;
use crate::estimation::estimate::rms_difference;
use crate::estimation::harmonics;
use crate::estimation::track::{TrackFix, compare_track};
use crate::flows::bias::Bias;
use crate::scenario::{Resources, Scenario};
use crate::simulation::simulate::simulate_prepared;
use serde::Serialize;

/// The three predictions, by name: `window_mean`, `harmonic_forecast`, `dive_series`.
pub const PREDICTIONS: [&str; 3] = ["window_mean", "harmonic_forecast", "dive_series"];

/// One prediction of the error at the fixes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Prediction {
    /// Its name ([`PREDICTIONS`]).
    pub name: &'static str,
    /// The bias it predicts with (`None`: it could not be made, see `error`).
    pub bias: Option<Bias>,
    /// Why it could not be made.
    pub error: Option<String>,
    /// The predicted error at each compared fix, m (`None` past the virtual glider's arrival).
    pub predicted_error_m: Vec<Option<[f64; 2]>>,
    /// RMS of predicted − observed over the fixes it predicts, m.
    pub rms_m: Option<f64>,
    /// How many fixes that RMS is over.
    pub fixes_used: usize,
}

/// The comparison at the fixes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FixComparison {
    /// Times of the compared fixes from the run's start, s.
    pub fix_times_s: Vec<f64>,
    /// Observed error `fix − z` at each, m.
    pub observed_error_m: Vec<[f64; 2]>,
    /// The virtual glider's distance to the goal at each, m.
    pub virtual_distance_to_goal_m: Vec<f64>,
    /// Flow-error samples before the start and inside the window.
    pub samples_before_start: usize,
    /// See `samples_before_start`.
    pub samples_in_window: usize,
    /// (a), (b), (c).
    pub predictions: Vec<Prediction>,
}

/// Compares `scenario` (its bias ignored) with the glider's `fixes` (times from
/// its start; those after the start inside its duration are compared), given
/// the flow error `(t_s, f)` the glider measured (times from the start; before
/// it is the forecast's record).
pub fn compare_at_fixes(
    scenario: &Scenario,
    resources: &Resources,
    fixes: &[TrackFix],
    flow_error: &[(f64, Vec2)],
) -> Result<FixComparison, EngineError> {
    let window_s = scenario.duration_s;
    let fixes: Vec<TrackFix> = fixes
        .iter()
        .copied()
        .filter(|f| f.t_s > 0.0 && f.t_s <= window_s)
        .collect();
    let in_window: Vec<(f64, Vec2)> = flow_error
        .iter()
        .copied()
        .filter(|s| (0.0..=window_s).contains(&s.0))
        .collect();
    let before: Vec<(f64, Vec2)> = flow_error.iter().copied().filter(|s| s.0 < 0.0).collect();
    let none_in_window = || "no flow-error sample inside the window".to_string();
    let biases: [Result<Bias, String>; 3] = [
        (!in_window.is_empty())
            .then(|| {
                let m = in_window.iter().map(|s| s.1).sum::<Vec2>() / in_window.len() as f64;
                Bias::Constant { velocity: [m.x, m.y] }
            })
            .ok_or_else(none_in_window),
        forecast(&before),
        (!in_window.is_empty())
            .then(|| Bias::Series {
                t_s: in_window.iter().map(|s| s.0).collect(),
                u: in_window.iter().map(|s| s.1.x).collect(),
                v: in_window.iter().map(|s| s.1.y).collect(),
            })
            .ok_or_else(none_in_window),
    ];
    let run_with = |bias: Bias| -> Result<_, EngineError> {
        let mut s = scenario.clone();
        s.bias = bias;
        let run = simulate_prepared(&s.prepare_with(resources)?)?;
        Ok(compare_track(&run, &fixes, 0.0))
    };
    let base = {
        let mut s = scenario.clone();
        s.bias = Bias::Constant { velocity: [0.0, 0.0] };
        simulate_prepared(&s.prepare_with(resources)?)?
    };
    let observed = compare_track(&base, &fixes, 0.0);
    let goal = Vec2::new(scenario.goal[0], scenario.goal[1]);
    let mut predictions = Vec::new();
    for (name, bias) in PREDICTIONS.into_iter().zip(biases) {
        predictions.push(match bias {
            Err(why) => Prediction {
                name,
                bias: None,
                error: Some(why),
                predicted_error_m: Vec::new(),
                rms_m: None,
                fixes_used: 0,
            },
            Ok(bias) => {
                let c = run_with(bias.clone())?;
                let (pred, obs): (Vec<Vec2>, Vec<Vec2>) = c
                    .predicted_m
                    .iter()
                    .zip(&observed.observed_m)
                    .filter_map(|(p, o)| p.map(|p| (p, *o)))
                    .unzip();
                Prediction {
                    name,
                    bias: Some(bias),
                    error: None,
                    predicted_error_m: c.predicted_m.iter().map(|p| p.map(|p| [p.x, p.y])).collect(),
                    rms_m: rms_difference(&pred, &obs),
                    fixes_used: pred.len(),
                }
            }
        });
    }
    Ok(FixComparison {
        fix_times_s: observed.fixes.iter().map(|f| f.t_s).collect(),
        observed_error_m: observed.observed_m.iter().map(|e| [e.x, e.y]).collect(),
        virtual_distance_to_goal_m: observed
            .fixes
            .iter()
            .map(|f| (goal - base.virtual_m[f.index]).norm())
            .collect(),
        samples_before_start: before.len(),
        samples_in_window: in_window.len(),
        predictions,
    })
}

/// The harmonic forecast from the record before the start (its phases referred to the start).
fn forecast(before: &[(f64, Vec2)]) -> Result<Bias, String> {
    if before.is_empty() {
        return Err(
            "no flow-error sample before the start: the forecast needs a record before it (M2 needs 12.4 h)".into(),
        );
    }
    let csv: String = std::iter::once("t_s,u,v\n".to_string())
        .chain(before.iter().map(|(t, f)| format!("{t},{},{}\n", f.x, f.y)))
        .collect();
    let series = harmonics::Series::from_csv(&csv, "the flow error before the start").map_err(|e| e.to_string())?;
    let names = series.auto_constituents();
    if names.is_empty() {
        return Err(format!(
            "the flow error before the start spans {:.1} h: no constituent can be resolved (M2 needs 12.4 h)",
            series.record_length_s() / 3600.0
        ));
    }
    harmonics::fit(&series, &names)
        .map(|fit| fit.as_bias(0.0))
        .map_err(|e| e.to_string())
}
