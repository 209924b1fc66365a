//! The closed-form linearized error for constant flow and constant bias
//! (docs/model.md §4; the paper's Prop. 3.1 and eq. 27, with the paper's sign typos
//! corrected).

use crate::base::geom::{Mat2, Vec2, rot90};

/// The constants of eq. 27 for one start, goal, speed and model flow.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosedForm {
    /// Initial distance to the goal `r₀`, m.
    pub r0_m: f64,
    /// Unit vector toward the goal (fixed along the straight virtual path).
    pub t: Vec2,
    /// `N = J T`.
    pub n: Vec2,
    /// `α = F_M·N / √(s² − (F_M·N)²)`.
    pub alpha: f64,
    /// `β = F_M·T + √(s² − (F_M·N)²)`, the virtual vehicle's speed toward the goal, m/s.
    pub beta_m_s: f64,
    /// `A = (T F_Mᵀ − α T F_Mᵀ J + β I) P`, m/s.
    pub a: Mat2,
    /// The model flow, m/s.
    pub flow: Vec2,
}

impl ClosedForm {
    /// The closed form's constants, or `None` where it does not apply: the
    /// cross flow cannot be canceled (`|F_M·N| ≥ s`), the start is on the goal,
    /// or `β = 0` (the virtual vehicle never moves).
    pub fn new(speed_m_s: f64, flow: Vec2, goal: Vec2, start: Vec2) -> Option<Self> {
        let d = goal - start;
        let r0 = d.norm();
        if r0 <= 0.0 {
            return None;
        }
        let t = d / r0;
        let j = rot90();
        let n = j * t;
        let fn_ = flow.dot(&n);
        if fn_.abs() >= speed_m_s {
            return None;
        }
        let root = (speed_m_s * speed_m_s - fn_ * fn_).sqrt();
        let alpha = fn_ / root;
        let beta = flow.dot(&t) + root;
        if beta.abs() < 1e-12 {
            return None;
        }
        let p = Mat2::identity() - t * t.transpose();
        let tf = t * flow.transpose();
        let a = (tf - alpha * tf * j + beta * Mat2::identity()) * p;
        Some(Self {
            r0_m: r0,
            t,
            n,
            alpha,
            beta_m_s: beta,
            a,
            flow,
        })
    }

    /// The time at which the virtual vehicle would reach the goal, `r₀/β`, s
    /// (`None` when `β < 0`: it never does, and the formula holds for all t).
    pub fn horizon_s(&self) -> Option<f64> {
        (self.beta_m_s > 0.0).then(|| self.r0_m / self.beta_m_s)
    }

    /// The error sensitivity matrix `M(t) = t (I − A/β) − (ρ L / β²) A` with
    /// `ρ = r₀ − βt`, `L = ln(ρ/r₀)`, so that `e(t) = M(t) f`. `None` at or
    /// past the horizon.
    pub fn sensitivity(&self, t_s: f64) -> Option<Mat2> {
        let rho = self.r0_m - self.beta_m_s * t_s;
        if t_s < 0.0 || rho <= 0.0 {
            return None;
        }
        let b = self.beta_m_s;
        let l = (rho / self.r0_m).ln();
        Some(t_s * (Mat2::identity() - self.a / b) - (rho * l / (b * b)) * self.a)
    }

    /// The linearized error `e(t)` for a constant bias `f`, m; `None` at or past the horizon.
    pub fn error(&self, t_s: f64, bias: Vec2) -> Option<Vec2> {
        self.sensitivity(t_s).map(|m| m * bias)
    }

    /// Components of `e(t)` along `T` and `N` from the component formulas of
    /// docs/model.md §4 (independent of [`Self::error`]; the tests compare them).
    pub fn error_components(&self, t_s: f64, bias: Vec2) -> Option<(f64, f64)> {
        let rho = self.r0_m - self.beta_m_s * t_s;
        if t_s < 0.0 || rho <= 0.0 {
            return None;
        }
        let b = self.beta_m_s;
        let l = (rho / self.r0_m).ln();
        let (f_t, f_n) = (bias.dot(&self.t), bias.dot(&self.n));
        let (fm_t, fm_n) = (self.flow.dot(&self.t), self.flow.dot(&self.n));
        let e_n = -(rho * l / b) * f_n;
        let e_t = t_s * f_t - (fm_n + self.alpha * fm_t) * f_n * (t_s / b + rho * l / (b * b));
        Some((e_t, e_n))
    }

    /// The limit of `e(t)` as `t → r₀/β`: `(r₀/β)(I − A/β) f`, m.
    pub fn error_at_horizon(&self, bias: Vec2) -> Vec2 {
        let b = self.beta_m_s;
        (self.r0_m / b) * (Mat2::identity() - self.a / b) * bias
    }
}
