//! Gauss–Newton for a constant bias on the nonlinear simulation.
//!
//! The fixes are `fix_k = x(t_k; f) + B n`: the real vehicle's position under
//! a constant bias `f`, plus GPS noise fed back through the controller (the
//! noise gains, recomputed along the real path at `f̂`). Each iteration
//! re-simulates at `f̂` (no GPS noise), takes the Jacobian `J_k = ∂x(t_k)/∂f`
//! **at `f̂`** by central differences of the simulation (4 more runs), and
//! solves the least squares whitened by the noise feedback at `f̂`
//! ([`noise_gains`]) for the step. The covariance is `σ² (J_wᵀ J_w)⁻¹` with
//! `J` and the feedback at the final `f̂` (without GPS noise: the residual
//! variance), so it, too, is the linearization at the estimate and not at
//! `f = 0` as in [`crate::estimation::estimate::estimate_constant_bias`].
//!
//! It still models `f` as constant: when the bias varies in time its
//! covariance counts GPS noise only — use [`crate::estimation::kalman`] for that.

use crate::base::error::EngineError;
use crate::base::geom::{Mat2, Vec2};
use crate::control::controller::StationKeeping;
use crate::estimation::dive::{Dive, path_end};
use crate::estimation::estimate::BiasEstimate;
use crate::flows::bias::BiasField;
use crate::scenario::Prepared;
use crate::scenario::Scenario;
use crate::simulation::simulate::{Fix, HeldLinearization, Run, simulate_real, simulate_real_positions};
use nalgebra::{DMatrix, DVector};

/// Step of the central differences, m/s (positions move ~1 m per 1e-5 m/s over a day).
pub const JACOBIAN_STEP_M_S: f64 = 1e-5;

/// One Gauss–Newton iteration's record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Iteration {
    /// The estimate after the iteration, m/s.
    pub bias_m_s: Vec2,
    /// Size of the step taken, m/s.
    pub step_m_s: f64,
    /// RMS of `|fix − x(t_k; f̂)|` before the step, m.
    pub residual_rms_m: f64,
}

/// The result: the estimate (covariance at the final `f̂`) and the iterations.
#[derive(Debug, Clone, PartialEq)]
pub struct GaussNewton {
    /// The final estimate.
    pub estimate: BiasEstimate,
    /// Each iteration, in order.
    pub iterations: Vec<Iteration>,
    /// The Jacobian `∂x(t_k)/∂f` at the final `f̂`, per fix used, s.
    pub jacobian_s: Vec<Mat2>,
    /// With GPS noise: `χ²`, the squared norm of the residuals at the final
    /// `f̂` whitened by the noise feedback, over `σ²` (its expectation is
    /// [`Self::dof`] when the bias is constant and the noise is as stated).
    pub chi2: Option<f64>,
    /// Degrees of freedom of `χ²`: 2 per fix used (the one at `t = 0` too) minus the 2 of `f`.
    pub dof: usize,
}

/// `p` with a constant bias `f` and no GPS noise.
fn with_bias(p: &Prepared, f: Vec2) -> Prepared {
    let mut q = p.clone();
    q.bias = BiasField::Constant(f);
    q.gps_noise_m = 0.0;
    q
}

/// The real vehicle's positions at sample `indices` under a constant bias `f`
/// (no GPS noise), and their Jacobians in `f` by central differences.
pub fn positions_and_jacobian(
    scenario: &Scenario,
    f: Vec2,
    indices: &[usize],
) -> Result<(Vec<Vec2>, Vec<Mat2>), EngineError> {
    let (pos, jac, _) = positions_jacobian_run(&scenario.prepare()?, f, indices)?;
    Ok((pos, jac))
}

/// [`positions_and_jacobian`] on a prepared scenario (its flow, land and
/// steering), and the real vehicle's run at `f` itself.
fn positions_jacobian_run(
    p: &Prepared,
    f: Vec2,
    indices: &[usize],
) -> Result<(Vec<Vec2>, Vec<Mat2>, Run), EngineError> {
    let pick = |real_m: &[Vec2]| -> Result<Vec<Vec2>, EngineError> {
        indices
            .iter()
            .map(|&k| {
                real_m.get(k).copied().ok_or_else(|| EngineError::Input {
                    source_name: "Gauss–Newton".into(),
                    line: 0,
                    message: format!("sample {k} is outside the run ({} samples)", real_m.len()),
                })
            })
            .collect()
    };
    let at = |g: Vec2| -> Result<Vec<Vec2>, EngineError> { pick(&simulate_real_positions(&with_bias(p, g))?) };
    let h = JACOBIAN_STEP_M_S;
    let base_run = simulate_real(&with_bias(p, f))?;
    let base = pick(&base_run.real_m)?;
    let (xp, xm) = (at(f + Vec2::new(h, 0.0))?, at(f - Vec2::new(h, 0.0))?);
    let (yp, ym) = (at(f + Vec2::new(0.0, h))?, at(f - Vec2::new(0.0, h))?);
    let jac = (0..indices.len())
        .map(|i| Mat2::from_columns(&[(xp[i] - xm[i]) / (2.0 * h), (yp[i] - ym[i]) / (2.0 * h)]))
        .collect();
    Ok((base, jac, base_run))
}

/// The noise feedback `Γ_kj = ∂x(t_k)/∂n_j` (`j < k`) of the real vehicle
/// under sampled control along its path at a constant bias `f`, for the fixes
/// at `indices` (fix times of `run`, the simulation at `f` without GPS noise):
/// GPS noise `n_k` on fix `k` turns the held command by `Dv(x_k) n_k`, and a
/// dive maps `(x_k, v_k)` to `x_{k+1}` with `∂/∂x = S_x`, `∂/∂v = S_f` (the
/// variational equations of [`crate::estimation::dive::path_end`]), so
/// `Γ_{k+1,j} = (S_x + S_f Dv_k) Γ_kj` and `Γ_{k+1,k} = S_f Dv_k`. Under
/// previous-dive steering the command also cancels the dive's current, which
/// the noise on both of its fixes moves: `δv_k = D_x q_k + D_c ((q_k −
/// q_{k−1})/Δt − δv_{k−1})` with `q_k = Γ_kj + δ_kj I` (as in the simulation).
/// After the real vehicle's arrival it holds station: no feedback.
pub fn noise_gains(p: &Prepared, run: &Run, f: Vec2, indices: &[usize]) -> Vec<Vec<Mat2>> {
    let step_s = match (p.times_s.first(), p.times_s.get(1)) {
        (Some(a), Some(b)) => b - a,
        _ => 1.0,
    };
    let previous_dive = p.real_steering == crate::scenario::RealSteering::PreviousDiveCurrent;
    let arrived = run.arrival_real_s.unwrap_or(f64::INFINITY);
    let mut gains: Vec<Vec<Mat2>> = vec![Vec::new()];
    // Per noise n_j: the change of the last fix (Γ_kj + δ_kj I) and of the command held from it.
    let (mut fix_prev, mut held_prev): (Vec<Mat2>, Vec<Mat2>) = (Vec::new(), Vec::new());
    for (k, w) in indices.windows(2).enumerate() {
        let (k0, k1) = (w[0], w[1]);
        let (t0, t1) = (run.times_s[k0], run.times_s[k1]);
        let prev = gains.last().cloned().unwrap_or_default();
        if t1 > arrived || t0 >= arrived {
            gains.push(vec![Mat2::zeros(); prev.len() + 1]);
            (fix_prev, held_prev) = (Vec::new(), Vec::new());
            continue;
        }
        let x0 = run.real_m[k0];
        let leg = run.switches_real_s.iter().filter(|&&s| s <= t0).count();
        let goal = match p.transect_end_m {
            Some(end) if leg % 2 == 1 => end,
            _ => p.controller.goal_m,
        };
        let ctrl = StationKeeping {
            goal_m: goal,
            ..p.controller
        };
        let fs = p.flow.sample(x0, t0);
        // The command held (the run's, when it recorded this fix) and the current it cancelled.
        let held = |i: usize| {
            run.fixes
                .get(i)
                .filter(|fx| fx.index == indices[i])
                .map(|_| run.real_commands_m_s[i])
        };
        let dive_s = (previous_dive && k >= 1 && !fix_prev.is_empty()).then(|| t0 - run.times_s[indices[k - 1]]);
        let current = match dive_s {
            Some(dt) => held(k - 1).map_or(fs.velocity, |v_before| {
                (x0 - run.real_m[indices[k - 1]]) / dt - v_before
            }),
            None => fs.velocity,
        };
        let v = held(k).unwrap_or_else(|| ctrl.command(x0, current).through_water);
        let fix: Vec<Mat2> = prev.iter().copied().chain([Mat2::identity()]).collect();
        let linear = HeldLinearization::new(p, &ctrl, x0, t0, current, dive_s);
        let zero = Mat2::zeros();
        let command: Vec<Mat2> = fix
            .iter()
            .enumerate()
            .map(|(j, q)| {
                linear.apply(
                    *q,
                    fix_prev.get(j).copied().unwrap_or(zero),
                    held_prev.get(j).copied().unwrap_or(zero),
                )
            })
            .collect();
        let dive = Dive {
            t0_s: t0,
            t1_s: t1,
            fix0_m: x0,
            fix1_m: x0,
            through_water_m_s: v,
        };
        let steps = ((t1 - t0) / step_s - 1e-9).ceil().max(1.0) as usize;
        let (_, sf, sx) = path_end(&p.flow, &dive, f, steps);
        let row: Vec<Mat2> = prev
            .iter()
            .chain([&Mat2::zeros()])
            .zip(&command)
            .map(|(g, c)| sx * g + sf * c)
            .collect();
        gains.push(row);
        (fix_prev, held_prev) = (fix, command);
    }
    gains
}

/// Normal matrix, right-hand side and `|r|²` of the (whitened, when `b` is given) least squares `J δ ≈ r`.
fn normal_equations(jac: &[Mat2], res: &[Vec2], b: Option<&DMatrix<f64>>) -> Option<(Mat2, Vec2, f64)> {
    let n = jac.len();
    let mut h = DMatrix::<f64>::zeros(2 * n, 2);
    let mut y = DVector::<f64>::zeros(2 * n);
    for k in 0..n {
        h.view_mut((2 * k, 0), (2, 2)).copy_from(&jac[k]);
        y.rows_mut(2 * k, 2).copy_from(&res[k]);
    }
    let (h, y) = match b {
        Some(b) => (b.solve_lower_triangular(&h)?, b.solve_lower_triangular(&y)?),
        None => (h, y),
    };
    let normal: Mat2 = (h.transpose() * &h).fixed_view::<2, 2>(0, 0).into_owned();
    let rhs: Vec2 = (h.transpose() * &y).fixed_rows::<2>(0).into_owned();
    Some((normal, rhs, y.norm_squared()))
}

/// Gauss–Newton from `start` for at most `max_iterations`, stopping when a
/// step is below `1e-12` m/s. Uses the same fixes as
/// [`crate::estimation::estimate::estimate_constant_bias`] (in order, while the run has `M`).
pub fn gauss_newton_constant_bias(
    scenario: &Scenario,
    run: &Run,
    fixes: &[Fix],
    start: Vec2,
    gps_noise_m: f64,
    max_iterations: usize,
) -> Result<GaussNewton, EngineError> {
    gauss_newton_to(
        &scenario.prepare()?,
        run,
        fixes,
        start,
        gps_noise_m,
        max_iterations,
        1e-12,
    )
}

/// [`gauss_newton_constant_bias`] on a prepared scenario (a model file's grids
/// and the land as the app holds them), stopping when a step is below `tolerance_m_s`.
pub fn gauss_newton_to(
    prepared: &Prepared,
    run: &Run,
    fixes: &[Fix],
    start: Vec2,
    gps_noise_m: f64,
    max_iterations: usize,
    tolerance_m_s: f64,
) -> Result<GaussNewton, EngineError> {
    // The rows of the constant-bias GLS: the fixes in order while `M` exists
    // (the fix at t = 0 is a row too: it carries no information on `f`, but its
    // noise is fed back into the later fixes).
    let used: Vec<&Fix> = fixes
        .iter()
        .take_while(|f| run.sensitivity_s.get(f.index).copied().flatten().is_some())
        .collect();
    let informative = used
        .iter()
        .filter(|f| {
            run.sensitivity_s
                .get(f.index)
                .copied()
                .flatten()
                .is_some_and(|m| m.norm() > 0.0)
        })
        .count();
    let none = || EngineError::Input {
        source_name: "Gauss–Newton".into(),
        line: 0,
        message: "no informative fix (or a singular normal matrix): the bias cannot be estimated".into(),
    };
    if informative == 0 {
        return Err(none());
    }
    let indices: Vec<usize> = used.iter().map(|f| f.index).collect();
    let n = used.len();
    // Whitening by the noise feedback B = I + Γ (block lower triangular), Γ at the current f̂.
    let whitening = |run: &Run, f: Vec2| -> Option<DMatrix<f64>> {
        (gps_noise_m > 0.0).then(|| {
            let mut b = DMatrix::<f64>::identity(2 * n, 2 * n);
            for (k, row) in noise_gains(prepared, run, f, &indices).iter().enumerate() {
                for (j, g) in row.iter().enumerate() {
                    b.view_mut((2 * k, 2 * j), (2, 2)).copy_from(g);
                }
            }
            b
        })
    };
    let mut f = start;
    let mut iterations = Vec::new();
    let residuals = |pos: &[Vec2]| -> Vec<Vec2> { used.iter().zip(pos).map(|(fx, p)| fx.position_m - p).collect() };
    let rms = |r: &[Vec2]| (r.iter().map(|v| v.norm_squared()).sum::<f64>() / r.len() as f64).sqrt();
    for _ in 0..max_iterations {
        let (pos, jac, base) = positions_jacobian_run(prepared, f, &indices)?;
        let r = residuals(&pos);
        let b = whitening(&base, f);
        let (normal, rhs, _) = normal_equations(&jac, &r, b.as_ref()).ok_or_else(none)?;
        let step = normal.try_inverse().ok_or_else(none)? * rhs;
        f += step;
        iterations.push(Iteration {
            bias_m_s: f,
            step_m_s: step.norm(),
            residual_rms_m: rms(&r),
        });
        if step.norm() < tolerance_m_s {
            break;
        }
    }
    let (pos, jac, base) = positions_jacobian_run(prepared, f, &indices)?;
    let r = residuals(&pos);
    let b = whitening(&base, f);
    let (normal, _, whitened_ss) = normal_equations(&jac, &r, b.as_ref()).ok_or_else(none)?;
    let inv = normal.try_inverse().ok_or_else(none)?;
    let ss: f64 = r.iter().map(|v| v.norm_squared()).sum();
    let dof = (2 * informative).saturating_sub(2);
    let sigma2 = if gps_noise_m > 0.0 {
        gps_noise_m * gps_noise_m
    } else if dof > 0 {
        ss / dof as f64
    } else {
        0.0
    };
    Ok(GaussNewton {
        estimate: BiasEstimate {
            bias_m_s: f,
            covariance: inv * sigma2,
            fixes_used: informative,
            residual_rms_m: rms(&r),
        },
        iterations,
        jacobian_s: jac,
        chi2: (gps_noise_m > 0.0).then(|| whitened_ss / (gps_noise_m * gps_noise_m)),
        dof: (2 * n).saturating_sub(2),
    })
}

/// Refines a constant-bias estimate by Gauss–Newton on the nonlinear
/// simulation: the Jacobian of the fixes is
/// recomputed at each `f̂` and the covariance is the linearization at the
/// final `f̂` (GPS noise `scenario.gps_noise_m`, fed back as in the GLS).
/// Removes the linearization's bias of
/// [`crate::estimation::estimate::estimate_constant_bias`].
pub fn refine_constant_bias(
    scenario: &Scenario,
    run: &Run,
    fixes: &[Fix],
    start: &BiasEstimate,
    iterations: usize,
) -> Result<BiasEstimate, EngineError> {
    gauss_newton_constant_bias(scenario, run, fixes, start.bias_m_s, scenario.gps_noise_m, iterations)
        .map(|g| g.estimate)
}
