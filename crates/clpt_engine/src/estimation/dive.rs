//! Dive-by-dive bias: the standard glider depth-averaged-current method. A
//! glider surfaces, gets a GPS fix and a heading, holds the through-water
//! velocity `v` underwater and surfaces again. The fix-to-fix displacement
//! minus the dead reckoning `v Δt` minus the modeled drift `∫F_M` is the
//! unmodeled drift `∫f`: divided by `Δt`, the dive's mean bias.
//!
//! Here `∫F_M` is taken along the path, not along a straight line: the
//! estimate is the constant `f̂` for which `ẋ = v + F_M(x, t) + f̂`, started at
//! the first fix, ends at the second (Newton on the RK4 path, with its
//! variational equations `Ṡ_f = DF S_f + I`, `Ṡ_x = DF S_x`). For a spatially
//! uniform bias it is the dive's time-mean `f̄ = (1/Δt)∫f dt`, up to the
//! coupling of `f`'s variation within the dive with `DF` (second order: for the
//! presets' flows, `|DF| Δt` ≈ 1 %).
//!
//! GPS noise `n₀`, `n₁` on the two fixes gives `f̂ − f̄ ≈ A n₁ − B n₀` with
//! `A = S_f⁻¹`, `B = S_f⁻¹ S_x` (≈ `I/Δt` each): covariance
//! `σ² (A Aᵀ + B Bᵀ)`, and consecutive dives share a fix (the Kalman filter of
//! [`crate::estimation::kalman`] models that).

use crate::base::error::EngineError;
use crate::base::geom::{Mat2, Vec2};
use crate::flows::flow::ModelFlowField;
use crate::scenario::Prepared;
use crate::simulation::simulate::Run;

/// One dive: from a fix to the next, with the through-water velocity held between.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dive {
    /// Time of the first fix, s.
    pub t0_s: f64,
    /// Time of the second fix, s.
    pub t1_s: f64,
    /// The first fix, m.
    pub fix0_m: Vec2,
    /// The second fix, m.
    pub fix1_m: Vec2,
    /// The held through-water velocity (commanded heading × speed), m/s.
    pub through_water_m_s: Vec2,
}

/// The bias estimate of one dive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiveEstimate {
    /// Start of the dive, s.
    pub t0_s: f64,
    /// End of the dive, s.
    pub t1_s: f64,
    /// The dive's mean bias `f̂`, m/s.
    pub bias_m_s: Vec2,
    /// Covariance of `f̂` from the GPS noise of the two fixes, (m/s)².
    pub covariance: Mat2,
    /// `A = ∂f̂/∂n₁` (the second fix's noise), 1/s.
    pub gain_end: Mat2,
    /// `B`, with `−B = ∂f̂/∂n₀` (the first fix's noise), 1/s.
    pub gain_start: Mat2,
}

/// Newton iterations at most; the path is nearly linear in `f`, 3 suffice.
const MAX_NEWTON: usize = 20;

/// The end of the path `ẋ = v + F_M(x, t) + f` from the dive's first fix over
/// the dive in `steps` RK4 steps, and `∂end/∂f` (= `∂end/∂v`) and `∂end/∂x₀`.
pub fn path_end(flow: &ModelFlowField, dive: &Dive, f: Vec2, steps: usize) -> (Vec2, Mat2, Mat2) {
    let h = (dive.t1_s - dive.t0_s) / steps as f64;
    let v = dive.through_water_m_s;
    let rhs = |t: f64, x: Vec2, sf: &Mat2, sx: &Mat2| {
        let s = flow.sample(x, t);
        (v + s.velocity + f, s.jacobian * sf + Mat2::identity(), s.jacobian * sx)
    };
    let (mut x, mut sf, mut sx) = (dive.fix0_m, Mat2::zeros(), Mat2::identity());
    for k in 0..steps {
        let t = dive.t0_s + k as f64 * h;
        let (a1, b1, c1) = rhs(t, x, &sf, &sx);
        let (a2, b2, c2) = rhs(
            t + 0.5 * h,
            x + 0.5 * h * a1,
            &(sf + 0.5 * h * b1),
            &(sx + 0.5 * h * c1),
        );
        let (a3, b3, c3) = rhs(
            t + 0.5 * h,
            x + 0.5 * h * a2,
            &(sf + 0.5 * h * b2),
            &(sx + 0.5 * h * c2),
        );
        let (a4, b4, c4) = rhs(t + h, x + h * a3, &(sf + h * b3), &(sx + h * c3));
        x += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
        sf += h / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4);
        sx += h / 6.0 * (c1 + 2.0 * c2 + 2.0 * c3 + c4);
    }
    (x, sf, sx)
}

/// The dive's mean bias from its two fixes, integrating the path in steps of at
/// most `step_s` (use the scenario's `dt_s`); `gps_noise_m` is the standard
/// deviation of each fix component, m.
pub fn dive_bias(
    flow: &ModelFlowField,
    dive: &Dive,
    gps_noise_m: f64,
    step_s: f64,
) -> Result<DiveEstimate, EngineError> {
    let dt = dive.t1_s - dive.t0_s;
    let input = |message: String| EngineError::Input {
        source_name: "dive".into(),
        line: 0,
        message,
    };
    if !(dt.is_finite() && dt > 0.0) {
        return Err(input(format!("a dive must end after it starts, got {dt} s")));
    }
    if !(step_s.is_finite() && step_s > 0.0) {
        return Err(input(format!("the integration step must be positive, got {step_s} s")));
    }
    let steps = (dt / step_s - 1e-9).ceil().max(1.0);
    if steps > 1.0e6 {
        return Err(input(format!(
            "{steps} integration steps for a {dt} s dive; at most 1e6"
        )));
    }
    let steps = steps as usize;
    // Straight-line first guess: F_M at the first fix.
    let fm0 = flow.velocity(dive.fix0_m, dive.t0_s);
    let mut f = (dive.fix1_m - dive.fix0_m) / dt - dive.through_water_m_s - fm0;
    let (mut sf, mut sx) = (Mat2::identity() * dt, Mat2::identity());
    for _ in 0..MAX_NEWTON {
        let (end, jf, jx) = path_end(flow, dive, f, steps);
        (sf, sx) = (jf, jx);
        let inv = jf
            .try_inverse()
            .ok_or_else(|| input("the path's sensitivity to the bias is singular".into()))?;
        let step = inv * (dive.fix1_m - end);
        f += step;
        if step.norm() <= 1e-13 * (1.0 + f.norm()) {
            break;
        }
    }
    let a = sf
        .try_inverse()
        .ok_or_else(|| input("the path's sensitivity to the bias is singular".into()))?;
    let b = a * sx;
    let s2 = gps_noise_m * gps_noise_m;
    Ok(DiveEstimate {
        t0_s: dive.t0_s,
        t1_s: dive.t1_s,
        bias_m_s: f,
        covariance: (a * a.transpose() + b * b.transpose()) * s2,
        gain_end: a,
        gain_start: b,
    })
}

/// The dives of a sampled-control run, fix to fix, with the through-water
/// velocity the real glider held (its controller's command at each noisy fix,
/// as the run recorded it), up to the real vehicle's arrival.
pub fn dives_from_run(run: &Run) -> Vec<Dive> {
    let arrived = run.arrival_real_s.unwrap_or(f64::INFINITY);
    run.fixes
        .windows(2)
        .zip(&run.real_commands_m_s)
        .filter(|(w, _)| w[1].t_s <= arrived)
        .map(|(w, &held)| Dive {
            t0_s: w[0].t_s,
            t1_s: w[1].t_s,
            fix0_m: w[0].position_m,
            fix1_m: w[1].position_m,
            through_water_m_s: held,
        })
        .collect()
}

/// Dive-by-dive bias estimates of a sampled-control run (integration step: the scenario's).
pub fn dive_by_dive(p: &Prepared, run: &Run) -> Result<Vec<DiveEstimate>, EngineError> {
    let step_s = match (p.times_s.first(), p.times_s.get(1)) {
        (Some(a), Some(b)) => b - a,
        _ => 1.0,
    };
    dives_from_run(run)
        .iter()
        .map(|d| dive_bias(&p.flow, d, p.gps_noise_m, step_s))
        .collect()
}
