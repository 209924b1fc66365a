//! A Kalman filter for a Gauss–Markov bias observed through dive means.
//!
//! The bias is `f(t) = μ + g(t)`: an unknown constant mean `μ` (prior
//! `N(μ₀, σ_μ² I)`) plus a first-order Gauss–Markov part per component,
//! `ġ = −g/τ + noise`, stationary standard deviation `σ`. Over an interval of
//! length `Δ`, with `φ = e^{−Δ/τ}` and `G = ∫g dt` over the interval:
//!
//! - `g(t+Δ) = φ g(t) + w_g`, `Var w_g = σ²(1 − φ²)` — the process noise;
//! - `G = τ(1 − φ) g(t) + w_G`, `Var w_G = σ² τ (2Δ − τ(3 − 4φ + φ²))`,
//!   `Cov(w_g, w_G) = σ² τ (1 − φ)²` (the integrated Ornstein–Uhlenbeck process).
//!
//! A measurement is an interval mean `y = μ + G/Δ + noise`: a dive-by-dive
//! estimate ([`crate::estimation::dive`]), whose noise `A n₁ − B n₀` shares the fix `n₀`
//! with the previous dive (so the GPS noise of the latest fix is a state), or
//! a flow-error sample (a depth-averaged current minus the model) with its own
//! independent noise. The state is `[μ; g; n]` (6 components); each update is
//! the exact conditioning of the joint Gaussian of the new state and `y`.
//!
//! Unlike the constant-bias least squares of [`crate::estimation::estimate`] (whose
//! covariance counts GPS noise only), the covariance here includes the bias's
//! own variation in time: the process noise.

use crate::base::error::EngineError;
use crate::base::geom::{Mat2, Vec2};
use crate::estimation::dive::DiveEstimate;
use nalgebra::{SMatrix, SVector};

type V6 = SVector<f64, 6>;
type M6 = SMatrix<f64, 6, 6>;

/// The Gauss–Markov model of the bias, and the prior of its mean.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaussMarkovModel {
    /// Prior mean of `μ`, m/s.
    pub mean_m_s: Vec2,
    /// Prior standard deviation of each component of `μ`, m/s (large: little known).
    pub mean_std_m_s: f64,
    /// Stationary standard deviation of each component of `g`, m/s.
    pub std_m_s: f64,
    /// Correlation time `τ`, s.
    pub tau_s: f64,
}

impl GaussMarkovModel {
    fn check(&self) -> Result<(), EngineError> {
        let ok = self.mean_m_s.iter().all(|x| x.is_finite())
            && self.mean_std_m_s.is_finite()
            && self.mean_std_m_s >= 0.0
            && self.std_m_s.is_finite()
            && self.std_m_s >= 0.0
            && self.tau_s.is_finite()
            && self.tau_s > 0.0;
        if ok {
            Ok(())
        } else {
            Err(input(format!(
                "the Gauss–Markov model needs finite mean, mean_std_m_s ≥ 0, std_m_s ≥ 0 and tau_s > 0; got {self:?}"
            )))
        }
    }

    /// `(Var w_g, Cov(w_g, w_G), Var w_G)` per component over an interval `Δ` (see the module docs).
    pub fn interval_noise(&self, delta_s: f64) -> (f64, f64, f64) {
        let (s2, tau) = (self.std_m_s * self.std_m_s, self.tau_s);
        let phi = (-delta_s / tau).exp();
        let var_g = s2 * (1.0 - phi * phi);
        let cov = s2 * tau * (1.0 - phi) * (1.0 - phi);
        // 3 − 4φ + φ² loses digits for Δ ≪ τ; its series 2x − x³/3 + … (x = Δ/τ) does not.
        let x = delta_s / tau;
        let var_int = if x < 1e-3 {
            s2 * tau * tau * (x * x * x * (2.0 / 3.0) - x.powi(4) / 2.0)
        } else {
            s2 * tau * (2.0 * delta_s - tau * (3.0 - 4.0 * phi + phi * phi))
        };
        (var_g, cov, var_int.max(0.0))
    }
}

fn input(message: String) -> EngineError {
    EngineError::Input {
        source_name: "Kalman filter".into(),
        line: 0,
        message,
    }
}

fn block(m: &mut M6, r: usize, c: usize, b: &Mat2) {
    m.fixed_view_mut::<2, 2>(r, c).copy_from(b);
}

/// The filter's estimate at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KalmanEstimate {
    /// Time, s.
    pub t_s: f64,
    /// `f̂(t) = μ̂ + ĝ(t)`, m/s.
    pub bias_m_s: Vec2,
    /// Covariance of `f̂(t)`, (m/s)².
    pub covariance: Mat2,
    /// `μ̂`, m/s.
    pub mean_m_s: Vec2,
    /// Covariance of `μ̂`, (m/s)².
    pub mean_covariance: Mat2,
}

/// The filter: state `[μ; g; n]` and its covariance at time `t_s`.
#[derive(Debug, Clone, PartialEq)]
pub struct GaussMarkovKalman {
    model: GaussMarkovModel,
    t_s: f64,
    x: V6,
    p: M6,
}

impl GaussMarkovKalman {
    /// The prior at `t0_s`: `μ ~ N(μ₀, σ_μ²)`, `g` stationary, and the GPS noise of the
    /// fix at `t0_s` `~ N(0, gps_noise_m²)` (0 when no fixes are used).
    pub fn new(model: GaussMarkovModel, t0_s: f64, gps_noise_m: f64) -> Result<Self, EngineError> {
        model.check()?;
        if !(gps_noise_m.is_finite() && gps_noise_m >= 0.0) {
            return Err(input(format!("gps_noise_m must be finite and ≥ 0, got {gps_noise_m}")));
        }
        let mut x = V6::zeros();
        x.fixed_rows_mut::<2>(0).copy_from(&model.mean_m_s);
        let mut p = M6::zeros();
        block(&mut p, 0, 0, &(Mat2::identity() * model.mean_std_m_s.powi(2)));
        block(&mut p, 2, 2, &(Mat2::identity() * model.std_m_s.powi(2)));
        block(&mut p, 4, 4, &(Mat2::identity() * gps_noise_m.powi(2)));
        Ok(Self { model, t_s: t0_s, x, p })
    }

    /// The time of the state, s.
    pub fn t_s(&self) -> f64 {
        self.t_s
    }

    /// The estimate of `f` at the state's time.
    pub fn estimate(&self) -> KalmanEstimate {
        self.forecast(self.t_s)
    }

    /// The forecast of `f` at `t_s ≥` the state's time (no measurement in between):
    /// `μ̂ + e^{−(t−t₀)/τ} ĝ`, its covariance growing toward `Cov μ̂ + σ² I`.
    pub fn forecast(&self, t_s: f64) -> KalmanEstimate {
        let phi = (-(t_s - self.t_s).max(0.0) / self.model.tau_s).exp();
        let mu: Vec2 = self.x.fixed_rows::<2>(0).into();
        let g: Vec2 = self.x.fixed_rows::<2>(2).into();
        let pmm: Mat2 = self.p.fixed_view::<2, 2>(0, 0).into();
        let pmg: Mat2 = self.p.fixed_view::<2, 2>(0, 2).into();
        let pgg: Mat2 = self.p.fixed_view::<2, 2>(2, 2).into();
        let (var_g, _, _) = self.model.interval_noise((t_s - self.t_s).max(0.0));
        let cov = pmm + (pmg + pmg.transpose()) * phi + pgg * (phi * phi) + Mat2::identity() * var_g;
        KalmanEstimate {
            t_s,
            bias_m_s: mu + g * phi,
            covariance: 0.5 * (cov + cov.transpose()),
            mean_m_s: mu,
            mean_covariance: pmm,
        }
    }

    /// Moves the state to `t_s` without a measurement.
    pub fn predict_to(&mut self, t_s: f64) -> Result<(), EngineError> {
        let delta = t_s - self.t_s;
        if !(delta.is_finite() && delta >= 0.0) {
            return Err(input(format!(
                "cannot move the filter back from {} s to {t_s} s",
                self.t_s
            )));
        }
        let phi = (-delta / self.model.tau_s).exp();
        let (var_g, _, _) = self.model.interval_noise(delta);
        let mut f = M6::identity();
        block(&mut f, 2, 2, &(Mat2::identity() * phi));
        let mut q = M6::zeros();
        block(&mut q, 2, 2, &(Mat2::identity() * var_g));
        self.x = f * self.x;
        self.p = f * self.p * f.transpose() + q;
        self.t_s = t_s;
        Ok(())
    }

    /// Conditions on `y = μ + G/Δ + A n₁ − B n₀ + r` over `[state time, t1_s]`,
    /// `r ~ N(0, R)`; with `new_fix` the interval ends at a new fix whose noise
    /// `n₁ ~ N(0, gps²)` becomes the state's `n`, otherwise `n` is kept (and A, B unused).
    #[allow(clippy::too_many_arguments)]
    fn interval_update(
        &mut self,
        t1_s: f64,
        y: Vec2,
        a: &Mat2,
        b: &Mat2,
        r: &Mat2,
        new_fix: bool,
        gps_noise_m: f64,
    ) -> Result<(), EngineError> {
        let delta = t1_s - self.t_s;
        if !(delta.is_finite() && delta > 0.0) {
            return Err(input(format!(
                "an interval measurement must end after the filter's time {} s, got {t1_s} s",
                self.t_s
            )));
        }
        if !y.iter().all(|v| v.is_finite()) {
            return Err(input(format!("the measurement must be finite, got {y}")));
        }
        let phi = (-delta / self.model.tau_s).exp();
        let (var_g, cov_gi, var_i) = self.model.interval_noise(delta);
        let i2 = Mat2::identity();
        // z = [μ; g₁; n₁; y] = F u + G ε, u = [μ; g₀; n₀], ε = [w_g; w_G; n₁].
        let mut f = SMatrix::<f64, 8, 6>::zeros();
        let mut g = SMatrix::<f64, 8, 6>::zeros();
        f.fixed_view_mut::<2, 2>(0, 0).copy_from(&i2);
        f.fixed_view_mut::<2, 2>(2, 2).copy_from(&(i2 * phi));
        f.fixed_view_mut::<2, 2>(6, 0).copy_from(&i2);
        f.fixed_view_mut::<2, 2>(6, 2)
            .copy_from(&(i2 * (self.model.tau_s * (1.0 - phi) / delta)));
        g.fixed_view_mut::<2, 2>(2, 0).copy_from(&i2);
        g.fixed_view_mut::<2, 2>(6, 2).copy_from(&(i2 / delta));
        if new_fix {
            f.fixed_view_mut::<2, 2>(6, 4).copy_from(&(-b));
            g.fixed_view_mut::<2, 2>(4, 4).copy_from(&i2);
            g.fixed_view_mut::<2, 2>(6, 4).copy_from(a);
        } else {
            f.fixed_view_mut::<2, 2>(4, 4).copy_from(&i2);
        }
        let mut q = M6::zeros();
        block(&mut q, 0, 0, &(i2 * var_g));
        block(&mut q, 0, 2, &(i2 * cov_gi));
        block(&mut q, 2, 0, &(i2 * cov_gi));
        block(&mut q, 2, 2, &(i2 * var_i));
        block(&mut q, 4, 4, &(i2 * gps_noise_m.powi(2)));
        let mean = f * self.x;
        let mut c = f * self.p * f.transpose() + g * q * g.transpose();
        let cyy_r: Mat2 = c.fixed_view::<2, 2>(6, 6) + r;
        c.fixed_view_mut::<2, 2>(6, 6).copy_from(&cyy_r);
        let cxy: SMatrix<f64, 6, 2> = c.fixed_view::<6, 2>(0, 6).into();
        let cyy: Mat2 = c.fixed_view::<2, 2>(6, 6).into();
        let inv = cyy
            .try_inverse()
            .ok_or_else(|| input("the measurement's covariance is singular".into()))?;
        let gain = cxy * inv;
        let innovation = y - mean.fixed_rows::<2>(6);
        let cxx: M6 = c.fixed_view::<6, 6>(0, 0).into();
        self.x = mean.fixed_rows::<6>(0) + gain * innovation;
        let p = cxx - gain * cxy.transpose();
        self.p = 0.5 * (p + p.transpose());
        self.t_s = t1_s;
        Ok(())
    }

    /// Conditions on a dive-by-dive estimate whose dive starts at the state's
    /// time (its first fix is the state's fix) and ends at a new fix.
    pub fn update_dive(&mut self, dive: &DiveEstimate, gps_noise_m: f64) -> Result<(), EngineError> {
        if (dive.t0_s - self.t_s).abs() > 1e-6 * (1.0 + self.t_s.abs()) {
            return Err(input(format!(
                "the dive starts at {} s but the filter is at {} s: dives must follow one another",
                dive.t0_s, self.t_s
            )));
        }
        self.interval_update(
            dive.t1_s,
            dive.bias_m_s,
            &dive.gain_end,
            &dive.gain_start,
            &Mat2::zeros(),
            true,
            gps_noise_m,
        )
    }

    /// Conditions on a measured mean of `f` over `[state time, t1_s]` with independent
    /// noise covariance `noise_cov` (e.g. a depth-averaged current minus the model).
    pub fn update_mean(&mut self, t1_s: f64, mean_m_s: Vec2, noise_cov: &Mat2) -> Result<(), EngineError> {
        let z = Mat2::zeros();
        self.interval_update(t1_s, mean_m_s, &z, &z, noise_cov, false, 0.0)
    }
}

/// Filters consecutive dive-by-dive estimates; returns the estimate of `f` at
/// the end of each dive (the prior's time is the first dive's start).
pub fn filter_dives(
    model: GaussMarkovModel,
    dives: &[DiveEstimate],
    gps_noise_m: f64,
) -> Result<Vec<KalmanEstimate>, EngineError> {
    let Some(first) = dives.first() else {
        return Ok(Vec::new());
    };
    let mut kf = GaussMarkovKalman::new(model, first.t0_s, gps_noise_m)?;
    let mut out = Vec::with_capacity(dives.len());
    for d in dives {
        kf.update_dive(d, gps_noise_m)?;
        out.push(kf.estimate());
    }
    Ok(out)
}
