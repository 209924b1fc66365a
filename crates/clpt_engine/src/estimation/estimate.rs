//! Bias estimation from GPS fixes (docs/model.md §5): for a constant, spatially
//! uniform bias the error at a fix is `e_k ≈ M(t_k) f`, so the fixes give a
//! least-squares `f̂` with a covariance, and re-predicting with `f̂` corrects
//! the forecast of where the glider is.

use crate::base::error::EngineError;
use crate::base::geom::{Mat2, Vec2};
use crate::flows::bias::Bias;
use crate::scenario::Scenario;
use crate::simulation::simulate::{Fix, Run, simulate};
use nalgebra::{DMatrix, DVector};

/// A least-squares estimate of a constant bias.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BiasEstimate {
    /// Estimated bias `f̂`, m/s.
    pub bias_m_s: Vec2,
    /// Covariance of `f̂`, (m/s)².
    pub covariance: Mat2,
    /// Fixes used (those with a sensitivity matrix; the one at t = 0 carries no information).
    pub fixes_used: usize,
    /// RMS of the residuals `|e_k − M(t_k) f̂|`, m.
    pub residual_rms_m: f64,
}

/// Estimates a constant bias from fixes (a prefix of `run.fixes`, in order)
/// by least squares on `e_k = M(t_k) f + noise`.
///
/// With GPS noise `σ > 0` the noise model includes the feedback of sampled
/// control — the real vehicle steered from each noisy fix, so fix `j`'s
/// noise reaches later fixes through [`Fix::noise_gain`] — and the estimate
/// is generalized least squares with covariance `σ² (H_wᵀ H_w)⁻¹` (whitened).
/// With `σ = 0` it is ordinary least squares with the residual variance.
/// `None` without an informative fix or with a singular normal matrix.
pub fn estimate_constant_bias(run: &Run, fixes: &[Fix], gps_noise_m: f64) -> Option<BiasEstimate> {
    let rows: Vec<(Mat2, Vec2)> = fixes
        .iter()
        .map_while(|f| {
            run.sensitivity_s
                .get(f.index)
                .copied()
                .flatten()
                .map(|m| (m, f.observed_error(run)))
        })
        .collect();
    let fixes_used = rows.iter().filter(|(m, _)| m.norm() > 0.0).count();
    if fixes_used == 0 {
        return None;
    }
    let n = rows.len();
    let gains_ok = fixes[..n].iter().enumerate().all(|(k, f)| f.noise_gain.len() == k);
    if gps_noise_m > 0.0 && gains_ok {
        // Whiten with B = I + G (block lower triangular): y = H f + B n.
        let mut b = DMatrix::<f64>::identity(2 * n, 2 * n);
        for (k, f) in fixes[..n].iter().enumerate() {
            for (j, g) in f.noise_gain.iter().enumerate() {
                b.view_mut((2 * k, 2 * j), (2, 2)).copy_from(g);
            }
        }
        let mut h = DMatrix::<f64>::zeros(2 * n, 2);
        let mut y = DVector::<f64>::zeros(2 * n);
        for (k, (m, e)) in rows.iter().enumerate() {
            h.view_mut((2 * k, 0), (2, 2)).copy_from(m);
            y.rows_mut(2 * k, 2).copy_from(e);
        }
        let hw = b.solve_lower_triangular(&h)?;
        let yw = b.solve_lower_triangular(&y)?;
        let normal: Mat2 = (hw.transpose() * &hw).fixed_view::<2, 2>(0, 0).into_owned();
        let inv = normal.try_inverse()?;
        let rhs: Vec2 = (hw.transpose() * &yw).fixed_rows::<2>(0).into_owned();
        let f_hat = inv * rhs;
        let ss: f64 = rows.iter().map(|(m, e)| (e - m * f_hat).norm_squared()).sum();
        return Some(BiasEstimate {
            bias_m_s: f_hat,
            covariance: inv * (gps_noise_m * gps_noise_m),
            fixes_used,
            residual_rms_m: (ss / n as f64).sqrt(),
        });
    }
    let (mut normal, mut rhs) = (Mat2::zeros(), Vec2::zeros());
    for (m, e) in &rows {
        normal += m.transpose() * m;
        rhs += m.transpose() * e;
    }
    let inv = normal.try_inverse()?;
    let f_hat = inv * rhs;
    let ss: f64 = rows.iter().map(|(m, e)| (e - m * f_hat).norm_squared()).sum();
    let dof = (2 * fixes_used).saturating_sub(2);
    let sigma2 = if gps_noise_m > 0.0 {
        gps_noise_m * gps_noise_m
    } else if dof > 0 {
        ss / dof as f64
    } else {
        0.0
    };
    Some(BiasEstimate {
        bias_m_s: f_hat,
        covariance: inv * sigma2,
        fixes_used,
        residual_rms_m: (ss / n as f64).sqrt(),
    })
}

/// A chord iteration (Newton with the Jacobian frozen at `f = 0`): each
/// iteration re-predicts the fixes with `f̂` (no GPS noise) and corrects `f̂`
/// by the least-squares fit of the residuals through the run's `M` (the
/// sensitivity at `f = 0`). It converges linearly and leaves the covariance
/// as it was; [`crate::estimation::gauss_newton::refine_constant_bias`] is the Gauss–Newton. Kept to compare.
pub fn chord_refine_constant_bias(
    scenario: &Scenario,
    run: &Run,
    fixes: &[Fix],
    start: &BiasEstimate,
    iterations: usize,
) -> Result<BiasEstimate, EngineError> {
    let mut est = *start;
    for _ in 0..iterations {
        let mut s = scenario.clone();
        s.bias = Bias::Constant {
            velocity: [est.bias_m_s.x, est.bias_m_s.y],
        };
        s.gps_noise_m = 0.0;
        let pred = simulate(&s)?;
        let mut normal = Mat2::zeros();
        let mut rhs = Vec2::zeros();
        let mut ss = 0.0;
        let mut used = 0;
        for f in fixes {
            let Some(m) = run.sensitivity_s.get(f.index).copied().flatten() else {
                continue;
            };
            if m.norm() == 0.0 {
                continue;
            }
            let r = f.observed_error(run) - (pred.real_m[f.index] - pred.virtual_m[f.index]);
            normal += m.transpose() * m;
            rhs += m.transpose() * r;
            ss += r.norm_squared();
            used += 1;
        }
        let Some(inv) = normal.try_inverse() else { break };
        est.bias_m_s += inv * rhs;
        est.residual_rms_m = (ss / used.max(1) as f64).sqrt();
    }
    Ok(est)
}

/// The estimate after each fix, and how well it predicts the fixes still to come.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProgressiveEstimate {
    /// Time of the last fix used, s.
    pub t_s: f64,
    /// The estimate from the fixes up to `t_s`.
    pub estimate: BiasEstimate,
    /// RMS of `|M(t_j) f̂ − e_j|` over the later fixes `j`, m (`None` after the last).
    pub future_rms_m: Option<f64>,
}

/// Estimates from the first 1, 2, … informative fixes, each scored on the later fixes.
pub fn progressive_estimates(run: &Run, gps_noise_m: f64) -> Vec<ProgressiveEstimate> {
    let fixes = &run.fixes;
    let mut out = Vec::new();
    for n in 1..=fixes.len() {
        let Some(est) = estimate_constant_bias(run, &fixes[..n], gps_noise_m) else {
            continue;
        };
        let later: Vec<f64> = fixes[n..]
            .iter()
            .filter_map(|f| {
                let m = run.sensitivity_s.get(f.index).copied().flatten()?;
                Some((m * est.bias_m_s - f.observed_error(run)).norm_squared())
            })
            .collect();
        let future_rms_m = (!later.is_empty()).then(|| (later.iter().sum::<f64>() / later.len() as f64).sqrt());
        out.push(ProgressiveEstimate {
            t_s: fixes[n - 1].t_s,
            estimate: est,
            future_rms_m,
        });
    }
    out
}

/// RMS of the vector differences between predicted and observed errors, m
/// (the paper's field metric, on vectors rather than norms).
pub fn rms_difference(predicted: &[Vec2], observed: &[Vec2]) -> Option<f64> {
    rms_of(predicted, observed, |p, o| (p - o).norm_squared())
}

/// RMS of the differences of the norms, `|predicted| − |observed|`, m: the
/// paper's other possible reading of its field metric (it does not say which).
pub fn rms_norm_difference(predicted: &[Vec2], observed: &[Vec2]) -> Option<f64> {
    rms_of(predicted, observed, |p, o| (p.norm() - o.norm()).powi(2))
}

/// The square root of the mean of `sq(p, o)` over the pairs (`None` without one).
fn rms_of(predicted: &[Vec2], observed: &[Vec2], sq: impl Fn(&Vec2, &Vec2) -> f64) -> Option<f64> {
    let n = predicted.len().min(observed.len());
    (n > 0).then(|| (predicted.iter().zip(observed).map(|(p, o)| sq(p, o)).sum::<f64>() / n as f64).sqrt())
}
