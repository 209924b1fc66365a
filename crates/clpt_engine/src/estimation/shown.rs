//! The bias estimate the app and the CLI show, by the engine's best method
//! for the bias model the user chooses (docs/model.md §5):
//!
//! - **Constant bias**: Gauss–Newton on the simulation
//!   ([`crate::estimation::gauss_newton`]), started from the linear fit
//!   ([`crate::estimation::estimate::estimate_constant_bias`]). Its covariance
//!   is the GPS noise's, fed back through the controller, at the final `f̂`;
//!   when the fit's residuals show more than that noise — their whitened `χ²`
//!   above the 99th percentile of `χ²` with the fit's degrees of freedom — it
//!   is scaled by `χ²/dof` (the Birge ratio), so an unmodeled variation of
//!   the bias or a wrong GPS σ widens the "±" instead of hiding behind it.
//! - **Gauss–Markov bias** (`σ`, `τ`): the Kalman filter of the dive-by-dive
//!   estimates ([`crate::estimation::kalman`]), whose covariance includes the
//!   bias's own variation in time; the estimate is of `f` at the last dive's
//!   end (the last fix before the glider arrived).

use crate::base::error::{EngineError, ScenarioError};
use crate::base::geom::{Mat2, Vec2};
use crate::base::validate::Range;
use crate::estimation::dive::dive_by_dive;
use crate::estimation::estimate::estimate_constant_bias;
use crate::estimation::gauss_newton::gauss_newton_to;
use crate::estimation::kalman::{GaussMarkovModel, filter_dives};
use crate::scenario::Prepared;
use crate::simulation::simulate::Run;

/// Default stationary standard deviation of a Gauss–Markov bias, m/s.
pub const DEFAULT_GAUSS_MARKOV_STD_M_S: f64 = 0.03;
/// Default correlation time of a Gauss–Markov bias, s (6 h).
pub const DEFAULT_GAUSS_MARKOV_TAU_S: f64 = 6.0 * 3600.0;
/// Prior standard deviation of the Gauss–Markov bias's mean (each component), m/s:
/// wide, so the fixes, not the prior, set it.
pub const KALMAN_MEAN_PRIOR_STD_M_S: f64 = 0.2;
/// Gauss–Newton iterations at most (it converges quadratically: 2–3 suffice).
pub const MAX_ITERATIONS: usize = 6;
/// Gauss–Newton stops when a step is below this, m/s (far below any GPS-noise σ of `f̂`).
pub const STEP_TOLERANCE_M_S: f64 = 1e-9;
/// The `χ²` quantile above which the residuals are taken to show more than GPS noise ([`chi2_quantile_99`]).
pub const CHI2_QUANTILE: f64 = 0.99;

/// The bias model the estimate assumes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Estimator {
    /// A constant, uniform bias (Gauss–Newton).
    #[default]
    Constant,
    /// A uniform bias varying in time as a first-order Gauss–Markov process (Kalman filter).
    GaussMarkov {
        /// Stationary standard deviation of each component, m/s.
        std_m_s: f64,
        /// Correlation time, s.
        tau_s: f64,
    },
}

/// Allowed stationary standard deviation of a Gauss–Markov bias, m/s.
pub const GAUSS_MARKOV_STD_RANGE: Range = Range::closed(0.0, 1.0, "m/s");
/// Allowed correlation time of a Gauss–Markov bias, s (6 min to 1000 h).
pub const GAUSS_MARKOV_TAU_RANGE: Range = Range::closed(360.0, 3.6e6, "s");

impl Estimator {
    /// Checks `σ` and `τ` against their ranges; the error names the field.
    pub fn check(&self) -> Result<(), ScenarioError> {
        if let Self::GaussMarkov { std_m_s, tau_s } = *self {
            GAUSS_MARKOV_STD_RANGE.check(std_m_s, "estimator.std_m_s")?;
            GAUSS_MARKOV_TAU_RANGE.check(tau_s, "estimator.tau_s")?;
        }
        Ok(())
    }

    /// The Gauss–Markov estimator with the default `σ` and `τ`.
    pub fn gauss_markov_default() -> Self {
        Self::GaussMarkov {
            std_m_s: DEFAULT_GAUSS_MARKOV_STD_M_S,
            tau_s: DEFAULT_GAUSS_MARKOV_TAU_S,
        }
    }
}

/// How the shown estimate was computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Gauss–Newton on the simulation.
    GaussNewton,
    /// The linear fit `e_k = M(t_k) f` alone (Gauss–Newton's first step).
    LinearFit,
    /// The Kalman filter of the dive-by-dive estimates.
    Kalman,
}

/// A bias estimate with what its "±" assumes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShownEstimate {
    /// The bias model assumed.
    pub estimator: Estimator,
    /// How it was computed.
    pub method: Method,
    /// `f̂`, m/s (constant: over the run; Gauss–Markov: at [`Self::at_s`]).
    pub bias_m_s: Vec2,
    /// Covariance of `f̂`, (m/s)².
    pub covariance: Mat2,
    /// The time `f̂` is the bias at, s (the last dive's end; `None` for a constant bias).
    pub at_s: Option<f64>,
    /// Informative fixes used (constant), or fixes the dives span (Gauss–Markov).
    pub fixes_used: usize,
    /// RMS of the fit's residuals at the fixes, m (constant bias).
    pub residual_rms_m: Option<f64>,
    /// `χ²/dof` of the whitened residuals against the GPS noise (constant bias with GPS noise).
    pub chi2_per_dof: Option<f64>,
    /// The factor the GPS-noise covariance was scaled by (1: not scaled).
    pub covariance_scale: f64,
    /// Gauss–Newton iterations taken (0 for the others).
    pub iterations: usize,
}

impl ShownEstimate {
    /// Standard deviation of each component, m/s.
    pub fn std_m_s(&self) -> [f64; 2] {
        [0, 1].map(|i| self.covariance[(i, i)].max(0.0).sqrt())
    }

    /// What the "±" (one standard deviation) assumes, in a sentence.
    pub fn assumption(&self, gps_noise_m: f64) -> String {
        match (self.method, self.estimator) {
            (Method::Kalman, Estimator::GaussMarkov { std_m_s, tau_s }) => format!(
                "± is 1σ of the Kalman filter of {} dive-by-dive estimates for a Gauss–Markov bias \
                 (σ {std_m_s} m/s, τ {:.1} h; GPS noise {gps_noise_m} m): f at the last dive's end, {:.2} h",
                self.fixes_used.saturating_sub(1),
                tau_s / 3600.0,
                self.at_s.unwrap_or(0.0) / 3600.0
            ),
            (method, _) => {
                let how = if method == Method::GaussNewton {
                    format!("Gauss–Newton on the simulation ({} iterations)", self.iterations)
                } else {
                    "the linear fit e = M f".to_string()
                };
                let noise = match (gps_noise_m > 0.0, self.chi2_per_dof) {
                    (true, Some(c)) if self.covariance_scale > 1.0 => format!(
                        "GPS noise {gps_noise_m} m, scaled ×{:.2} in variance: the residuals show more than that \
                         noise (χ²/dof {c:.2}, above its {:.0} % point)",
                        self.covariance_scale,
                        CHI2_QUANTILE * 100.0
                    ),
                    (true, Some(c)) => {
                        format!("GPS noise {gps_noise_m} m alone (the residuals agree with it: χ²/dof {c:.2})")
                    }
                    (true, None) => format!("GPS noise {gps_noise_m} m"),
                    (false, _) => "the fit's residual scatter (no GPS noise set)".to_string(),
                };
                format!(
                    "± is 1σ of {how} for a constant bias, from {} fixes; it counts {noise}",
                    self.fixes_used
                )
            }
        }
    }
}

/// The 99 % point of `χ²` with `k` degrees of freedom, by the Wilson–Hilferty
/// cube-root approximation (within 1 % of the exact quantile for `k ≥ 2`;
/// written here as the engine has no statistics crate).
pub fn chi2_quantile_99(k: usize) -> f64 {
    /// The standard normal's 99 % point.
    const Z_99: f64 = 2.326_347_874_040_841;
    let k = k.max(1) as f64;
    let c = 2.0 / (9.0 * k);
    k * (1.0 - c + Z_99 * c.sqrt()).powi(3)
}

/// The linear fit alone, as a [`ShownEstimate`] (what the app shows while a
/// drag is under way and Gauss–Newton would cost a frame). `None` without an
/// informative fix.
pub fn linear_estimate(run: &Run, gps_noise_m: f64) -> Option<ShownEstimate> {
    let lin = estimate_constant_bias(run, &run.fixes, gps_noise_m)?;
    Some(ShownEstimate {
        estimator: Estimator::Constant,
        method: Method::LinearFit,
        bias_m_s: lin.bias_m_s,
        covariance: lin.covariance,
        at_s: None,
        fixes_used: lin.fixes_used,
        residual_rms_m: Some(lin.residual_rms_m),
        chi2_per_dof: None,
        covariance_scale: 1.0,
        iterations: 0,
    })
}

/// The shown estimate of `run`'s bias from its fixes (`p`: the prepared
/// scenario the run is of, with its flow and land). `Ok(None)` when the fixes
/// say nothing (no informative fix, no dive).
pub fn estimate_bias(p: &Prepared, run: &Run, estimator: Estimator) -> Result<Option<ShownEstimate>, EngineError> {
    estimator.check()?;
    match estimator {
        Estimator::Constant => {
            let Some(lin) = linear_estimate(run, p.gps_noise_m) else {
                return Ok(None);
            };
            let gn = gauss_newton_to(
                p,
                run,
                &run.fixes,
                lin.bias_m_s,
                p.gps_noise_m,
                MAX_ITERATIONS,
                STEP_TOLERANCE_M_S,
            )?;
            let chi2_per_dof = gn.chi2.filter(|_| gn.dof > 0).map(|c| c / gn.dof as f64);
            let threshold = chi2_quantile_99(gn.dof) / gn.dof.max(1) as f64;
            let covariance_scale = match chi2_per_dof {
                Some(c) if c > threshold => c,
                _ => 1.0,
            };
            Ok(Some(ShownEstimate {
                method: Method::GaussNewton,
                bias_m_s: gn.estimate.bias_m_s,
                covariance: gn.estimate.covariance * covariance_scale,
                fixes_used: gn.estimate.fixes_used,
                residual_rms_m: Some(gn.estimate.residual_rms_m),
                chi2_per_dof,
                covariance_scale,
                iterations: gn.iterations.len(),
                ..lin
            }))
        }
        Estimator::GaussMarkov { std_m_s, tau_s } => {
            let dives = dive_by_dive(p, run)?;
            let model = GaussMarkovModel {
                mean_m_s: Vec2::zeros(),
                mean_std_m_s: KALMAN_MEAN_PRIOR_STD_M_S,
                std_m_s,
                tau_s,
            };
            let Some(last) = filter_dives(model, &dives, p.gps_noise_m)?.pop() else {
                return Ok(None);
            };
            Ok(Some(ShownEstimate {
                estimator,
                method: Method::Kalman,
                bias_m_s: last.bias_m_s,
                covariance: last.covariance,
                at_s: Some(last.t_s),
                fixes_used: dives.len() + 1,
                residual_rms_m: None,
                chi2_per_dof: None,
                covariance_scale: 1.0,
                iterations: 0,
            }))
        }
    }
}
