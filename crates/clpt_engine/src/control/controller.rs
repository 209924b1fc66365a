//! The flow-canceling station-keeping controller (docs/model.md §2) and the
//! Jacobian of the net velocity it produces (docs/model.md §3).
//!
//! With `T` the unit vector to the goal, `N = J T`, `c = F_M·N`:
//! the through-water velocity is `v = −c N + √(s² − c²) T`, so the modeled
//! cross-track flow is canceled and the rest of the speed goes toward the goal.
//!
//! **When the cross flow cannot be canceled** (`|c| ≥ k s`, `k` =
//! [`StationKeeping::max_cross_fraction`], 1 by default) the cross-flow term is
//! clipped to `±k s`: with `k = 1` the vehicle spends its full speed against
//! the cross flow (`v = −s sgn(c) N`) and makes no headway of its own toward
//! the goal. Such instants are reported as infeasible; nothing becomes NaN.

use crate::base::geom::{Mat2, Vec2, rot90};

/// Positions closer to the goal than this (m) get no command (the
/// controller is singular at the goal); the arrival radius keeps vehicles out.
const SINGULAR_RADIUS_M: f64 = 1e-6;

/// A flow-canceling station-keeping controller toward a fixed goal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StationKeeping {
    /// Through-water speed `s`, m/s.
    pub speed_m_s: f64,
    /// The station-keeping goal, m.
    pub goal_m: Vec2,
    /// The cross-flow term is clipped to `±max_cross_fraction · s` (≤ 1).
    pub max_cross_fraction: f64,
}

/// The controller's output at one place and time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// Through-water velocity `v`, m/s (`|v| = s`).
    pub through_water: Vec2,
    /// False when the modeled cross flow could not be canceled.
    pub feasible: bool,
}

/// Goal-relative frame at a position: `r`, `T`, `N`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoalFrame {
    /// Distance to the goal, m.
    pub r_m: f64,
    /// Unit vector toward the goal.
    pub t: Vec2,
    /// `J T`, the unit normal (90° to the left of `T`).
    pub n: Vec2,
}

impl StationKeeping {
    /// A controller with full-speed clipping (`max_cross_fraction = 1`).
    pub fn new(speed_m_s: f64, goal_m: Vec2) -> Self {
        Self {
            speed_m_s,
            goal_m,
            max_cross_fraction: 1.0,
        }
    }

    /// `r`, `T`, `N` at `p`, or `None` at the goal itself.
    pub fn frame(&self, p: Vec2) -> Option<GoalFrame> {
        let d = self.goal_m - p;
        let r = d.norm();
        (r > SINGULAR_RADIUS_M).then(|| {
            let t = d / r;
            GoalFrame {
                r_m: r,
                t,
                n: Vec2::new(-t.y, t.x),
            }
        })
    }

    /// The clipped cross-flow term and the along-track speed `w`.
    fn cross_and_along(&self, c: f64) -> (f64, f64, bool) {
        let lim = self.max_cross_fraction * self.speed_m_s;
        let cc = c.clamp(-lim, lim);
        let w = (self.speed_m_s * self.speed_m_s - cc * cc).max(0.0).sqrt();
        (cc, w, c.abs() < lim)
    }

    /// The heading command at `p` for a modeled flow `flow` there.
    pub fn command(&self, p: Vec2, flow: Vec2) -> Command {
        let Some(f) = self.frame(p) else {
            return Command {
                through_water: Vec2::zeros(),
                feasible: true,
            };
        };
        let (c, w, feasible) = self.cross_and_along(flow.dot(&f.n));
        Command {
            through_water: -c * f.n + w * f.t,
            feasible,
        }
    }

    /// `V = v + F_M` at `p`: the net velocity under the modeled flow.
    pub fn net_velocity(&self, p: Vec2, flow: Vec2) -> Vec2 {
        self.command(p, flow).through_water + flow
    }

    /// `DV = Dv + DF`, the Jacobian of the net velocity in position (1/s),
    /// given the flow and its Jacobian at `p` (docs/model.md §3).
    pub fn net_velocity_jacobian(&self, p: Vec2, flow: Vec2, flow_jacobian: &Mat2) -> Mat2 {
        let Some(f) = self.frame(p) else {
            return *flow_jacobian;
        };
        let j = rot90();
        let proj = Mat2::identity() - f.t * f.t.transpose();
        let dt = -proj / f.r_m;
        let dn = j * dt;
        let (c, w, feasible) = self.cross_and_along(flow.dot(&f.n));
        // Row vector Dc = Nᵀ DF + F_Mᵀ DN; zero where c is clipped.
        let dc = if feasible && w > 0.0 {
            f.n.transpose() * flow_jacobian + flow.transpose() * dn
        } else {
            nalgebra::RowVector2::zeros()
        };
        let ratio = if w > 0.0 { c / w } else { 0.0 };
        let dv = -(f.n + ratio * f.t) * dc + (c * j - w * Mat2::identity()) * proj / f.r_m;
        dv + flow_jacobian
    }

    /// The through-water command's Jacobians `(D_x, D_c)` at `p` for a current
    /// `current` taken as given: in the position (the current held fixed) and in
    /// the current. [`Self::net_velocity_jacobian`] is linear in the flow's
    /// Jacobian `DF` and equals `D_x + D_c DF + DF`, so `DF = 0` gives `D_x`
    /// and `DF = I` gives `D_x + D_c + I`.
    pub fn command_jacobians(&self, p: Vec2, current: Vec2) -> (Mat2, Mat2) {
        let d_x = self.net_velocity_jacobian(p, current, &Mat2::zeros());
        let d_c = self.net_velocity_jacobian(p, current, &Mat2::identity()) - Mat2::identity() - d_x;
        (d_x, d_c)
    }
}
