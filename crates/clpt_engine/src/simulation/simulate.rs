//! The single-scenario simulation: the real vehicle in `F_M + f`, the virtual
//! one in `F_M`, and along the virtual path the linearized error and the error
//! sensitivity matrix (docs/model.md §3, §5), all by classic RK4 at the scenario's
//! `dt_s`. The linearized error and `M` are integrated in the same RK4 as the
//! virtual position (an augmented state), so they are exactly as accurate as
//! the trajectory they linearize about.
//!
//! Sampled control (a scenario with `surfacing_period_s`): at each surfacing
//! both vehicles get a fix — the real one with GPS noise — and a new heading
//! from the controller at the fixed position, then hold that through-water
//! velocity until the next surfacing. Linearized about the virtual path, the
//! held command adds a constant forcing `Dv(z_k) e(t_k)` over the interval:
//! `ė = DF e + Dv_k e(t_k) + f` and `Ṁ = DF M + Dv_k M(t_k) + I`.
//!
//! Previous-dive steering (`real_steering: previous_dive_current`): from the
//! second surfacing on, both gliders cancel their own last dive's
//! depth-averaged current instead of `F_M` at the fix — the real one from its
//! fixes, the virtual one from its path in `F_M` — so with `f = 0` they fly
//! the same path. The held command's change is then `δv_k = D_x e(t_k) +
//! D_c δc_k` with `δc_k = (e(t_k) − e(t_{k−1}))/Δt − δv_{k−1}`, `D_x` and `D_c`
//! the command's Jacobians in the position and in the current.
//!
//! These forcings make `(e, M)` the tangent-linear model of the simulation:
//! RK4 of the augmented state is the derivative of the RK4 map of the real
//! vehicle in `f` at `f = 0` (explicit Runge–Kutta steps commute with
//! linearization), so `M = ∂x/∂f` for a uniform bias, for continuous and
//! sampled control and either steering, up to the discrete events below.
//!
//! Arrival: a vehicle within the arrival radius of the goal at the start of a
//! step holds station there (it stops) for the rest of the run. The series
//! still covers the whole duration. The linearization does not describe
//! station holding, so the linearized error and `M` are reported only up to
//! the virtual vehicle's arrival.
//!
//! Transects (a scenario with `transect_end`): instead of holding station, a
//! vehicle that reaches its goal switches to the other end. Under continuous
//! control the crossing of the arrival circle is located inside the step and
//! the step is split there; the linearized error and `M` jump by the
//! saltation matrix `S = I + (V⁺ − V⁻) ∇gᵀ / (∇g·V⁻)` (`g = |x − goal| − r`,
//! `V∓` the net velocity toward the old and the new goal), which accounts to
//! first order for the real vehicle switching earlier or later than the
//! virtual one. Under sampled control a vehicle switches at a surfacing when
//! the straight line from its previous surfacing position (for the real one:
//! fix to fix) came within the arrival radius of the goal; the switch is a
//! discrete decision and the linearization carries on with the virtual
//! vehicle's goal.
//!
//! Land (a prepared scenario with land, docs/coast.md): a vehicle whose step
//! meets the coast stops at the first crossing of the step's straight chord
//! with the coast (time interpolated linearly within the step) and stays
//! there, *stranded*, for the rest of the run. The linearized error and `M`
//! end at the first stranding of either vehicle.
//!
//! Headway: the controller can cancel the cross flow and still lose ground
//! when the along-track net speed `β = F_M·T + w` is ≤ 0 (docs/model.md §2); those
//! samples are flagged (`no_headway_*`), as the infeasible ones are.

use crate::base::error::EngineError;
use crate::base::geom::{Mat2, Vec2};
use crate::control::closed_form::ClosedForm;
use crate::control::controller::StationKeeping;
use crate::flows::flow::ModelFlowField;
use crate::flows::flow::OutsidePolicy;
use crate::scenario::{Prepared, Resources, Scenario};
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};

/// The time series of one simulated scenario; index `k` is the sample at `times_s[k]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// Sample times, s (0 to the duration inclusive).
    pub times_s: Vec<f64>,
    /// Real vehicle position `x`, m.
    pub real_m: Vec<Vec2>,
    /// Virtual vehicle position `z`, m.
    pub virtual_m: Vec<Vec2>,
    /// Linearized error `e`, m (until the virtual vehicle arrives).
    pub err_lin_m: Vec<Option<Vec2>>,
    /// Error sensitivity matrix `M(t)`, s (until the virtual vehicle arrives).
    pub sensitivity_s: Vec<Option<Mat2>>,
    /// Closed-form error (eq. 27), m, where it applies and before its horizon.
    pub err_analytic_m: Vec<Option<Vec2>>,
    /// Unit vector toward the goal from the virtual vehicle (kept at its last value after arrival).
    pub tangent: Vec<Vec2>,
    /// The virtual vehicle's controller could not cancel the cross flow.
    pub infeasible_virtual: Vec<bool>,
    /// The real vehicle's controller could not cancel the modeled cross flow.
    pub infeasible_real: Vec<bool>,
    /// A vehicle was outside a gridded flow's domain (edge values used).
    pub outside_domain: Vec<bool>,
    /// Time at which the virtual vehicle reached the arrival radius, s.
    pub arrival_virtual_s: Option<f64>,
    /// Time at which the real vehicle reached the arrival radius, s.
    pub arrival_real_s: Option<f64>,
    /// The closed form's constants, when the scenario has constant flow and
    /// bias and continuous control.
    pub closed_form: Option<ClosedForm>,
    /// GPS fixes of the real vehicle at the surfacings (sampled control only).
    pub fixes: Vec<Fix>,
    /// The through-water velocity the real vehicle held from each fix (one per
    /// entry of `fixes`), m/s: what its controller commanded there.
    pub real_commands_m_s: Vec<Vec2>,
    /// Times at which the virtual vehicle switched to the other end of the transect, s.
    pub switches_virtual_s: Vec<f64>,
    /// Times at which the real vehicle switched to the other end of the transect, s.
    pub switches_real_s: Vec<f64>,
    /// The virtual vehicle cancels the cross flow but its along-track net speed `β` is ≤ 0.
    pub no_headway_virtual: Vec<bool>,
    /// The real vehicle's controller cancels the modeled cross flow but `β` (under `F_M`) is ≤ 0.
    pub no_headway_real: Vec<bool>,
    /// Where and when the virtual vehicle reached the coast (scenarios with land).
    pub stranded_virtual: Option<Stranding>,
    /// Where and when the real vehicle reached the coast (scenarios with land).
    pub stranded_real: Option<Stranding>,
}

/// A vehicle stopped by the coast.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stranding {
    /// Time of the crossing, s.
    pub t_s: f64,
    /// Place of the crossing, m.
    pub position_m: Vec2,
}

/// The index of the sample of `times_s` (increasing) nearest to `t_s`: the
/// later one on a tie, the first or last outside them (0 for none).
pub fn nearest_sample(times_s: &[f64], t_s: f64) -> usize {
    let k = times_s
        .partition_point(|&t| t < t_s)
        .min(times_s.len().saturating_sub(1));
    if k > 0 && times_s[k] - t_s > t_s - times_s[k - 1] {
        k - 1
    } else {
        k
    }
}

/// Most surfacings for which the noise gains of [`Fix::noise_gain`] are tracked.
pub const MAX_GAIN_FIXES: usize = 400;

/// One surfacing of the real vehicle under sampled control.
#[derive(Debug, Clone, PartialEq)]
pub struct Fix {
    /// Sample index of the surfacing.
    pub index: usize,
    /// Time of the surfacing, s.
    pub t_s: f64,
    /// The GPS fix (true position plus noise), m.
    pub position_m: Vec2,
    /// Linearized gain of each earlier fix's GPS noise on this fix's error:
    /// entry `j` is `∂(x − z)(t_k)/∂n_j` (the real vehicle steered from the
    /// noisy fix `j`). Lets the bias estimate account for that feedback.
    pub noise_gain: Vec<Mat2>,
}

impl Fix {
    /// The observed error at this fix, `fix − z(t)`, m.
    pub fn observed_error(&self, run: &Run) -> Vec2 {
        self.position_m - run.virtual_m[self.index]
    }
}

/// How the vehicles steer during a step.
#[derive(Debug, Clone, Copy)]
enum Steering {
    /// The controller acts at every instant.
    Continuous,
    /// Commands held since the last surfacing, with the linearization's forcing.
    Held {
        virtual_v: Vec2,
        real_v: Vec2,
        forcing_e: Vec2,
        forcing_m: Mat2,
    },
}

impl Run {
    /// Observed error `x − z` at sample `k`, m.
    pub fn err_obs(&self, k: usize) -> Vec2 {
        self.real_m[k] - self.virtual_m[k]
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.times_s.len()
    }

    /// The sample nearest to `t_s` ([`nearest_sample`]).
    pub fn sample_at(&self, t_s: f64) -> usize {
        nearest_sample(&self.times_s, t_s)
    }

    /// True when the run has no samples (never for a validated scenario).
    pub fn is_empty(&self) -> bool {
        self.times_s.is_empty()
    }

    /// Is the virtual vehicle stranded at sample `k`?
    pub fn is_stranded_virtual(&self, k: usize) -> bool {
        self.stranded_virtual.is_some_and(|s| self.times_s[k] >= s.t_s)
    }

    /// Is the real vehicle stranded at sample `k`?
    pub fn is_stranded_real(&self, k: usize) -> bool {
        self.stranded_real.is_some_and(|s| self.times_s[k] >= s.t_s)
    }

    /// Components of a vector along `T` and `N` at sample `k`.
    pub fn along_tn(&self, k: usize, v: Vec2) -> (f64, f64) {
        let t = self.tangent[k];
        (v.dot(&t), v.x * -t.y + v.y * t.x)
    }
}

/// Parses nothing: simulates an already validated scenario (without land).
pub fn simulate(scenario: &Scenario) -> Result<Run, EngineError> {
    let p = scenario.prepare()?;
    simulate_prepared(&p)
}

/// Simulates a scenario with `resources` (land).
pub fn simulate_with_resources(scenario: &Scenario, resources: &Resources) -> Result<Run, EngineError> {
    let p = scenario.prepare_with(resources)?;
    simulate_prepared(&p)
}

/// The place and time where the chord `a → b` of a step from `t` over `h`
/// first meets land: the coastline, or a gridded model flow's land mask.
pub(crate) fn strand_on(p: &Prepared, a: Vec2, b: Vec2, t: f64, h: f64) -> Option<Stranding> {
    let coast = p.land.as_ref().and_then(|l| l.first_crossing(a, b));
    let tau = [coast, mask_crossing(&p.flow, a, b)]
        .into_iter()
        .flatten()
        .min_by(f64::total_cmp)?;
    Some(Stranding {
        t_s: t + tau * h,
        position_m: a + tau * (b - a),
    })
}

/// Where the chord `a → b` first enters a gridded flow's land mask, as a
/// fraction of the chord. The mask's coast lies halfway between a land and a
/// water node: the chord is sampled at a quarter of the grid spacing about
/// its ends (the smaller of the cells they are in) and the first land sample
/// bisected to 1e-9 of the chord.
fn mask_crossing(flow: &ModelFlowField, a: Vec2, b: Vec2) -> Option<f64> {
    let ModelFlowField::Gridded(g) = flow else { return None };
    g.land.as_ref()?;
    if g.is_land(a) {
        return Some(0.0);
    }
    let spacing = |axis: &[f64], x: f64| {
        let (i, _, _) = crate::flows::flow::locate(axis, x);
        axis.get(i + 1).map_or(f64::INFINITY, |next| next - axis[i])
    };
    let cell = [
        spacing(&g.x_m, a.x),
        spacing(&g.x_m, b.x),
        spacing(&g.y_m, a.y),
        spacing(&g.y_m, b.y),
    ]
    .into_iter()
    .fold(f64::INFINITY, f64::min);
    let n = ((b - a).norm() / (0.25 * cell)).ceil().clamp(1.0, 4096.0) as usize;
    let at = |f: f64| a + f * (b - a);
    let i = (1..=n).find(|&i| g.is_land(at(i as f64 / n as f64)))?;
    let (mut lo, mut hi) = ((i - 1) as f64 / n as f64, i as f64 / n as f64);
    while hi - lo > 1e-9 {
        let mid = 0.5 * (lo + hi);
        if g.is_land(at(mid)) { hi = mid } else { lo = mid }
    }
    Some(hi)
}

/// `β`, the along-track net speed under the modeled flow, for a command at `p`.
fn headway(ctrl: &StationKeeping, p: Vec2, through_water: Vec2, flow: Vec2) -> Option<f64> {
    ctrl.frame(p).map(|f| (through_water + flow).dot(&f.t))
}

/// Derivatives of the augmented virtual state `(z, e, M)`.
#[allow(clippy::too_many_arguments)]
fn virtual_rhs(
    p: &Prepared,
    ctrl: &StationKeeping,
    steer: Steering,
    t: f64,
    z: Vec2,
    e: Vec2,
    m: &Mat2,
    at: Option<crate::flows::flow::FlowSample>,
) -> (Vec2, Vec2, Mat2) {
    let s = at.unwrap_or_else(|| p.flow.sample(z, t));
    let f = p.bias.velocity(z, t);
    match steer {
        Steering::Continuous => {
            let v = ctrl.net_velocity(z, s.velocity);
            let dv = ctrl.net_velocity_jacobian(z, s.velocity, &s.jacobian);
            (v, dv * e + f, dv * m + Mat2::identity())
        }
        Steering::Held {
            virtual_v,
            forcing_e,
            forcing_m,
            ..
        } => (
            virtual_v + s.velocity,
            s.jacobian * e + forcing_e + f,
            s.jacobian * m + forcing_m + Mat2::identity(),
        ),
    }
}

/// Velocity of the real vehicle: its controller trusts `F_M`, the ocean adds `f`.
fn real_rhs(p: &Prepared, ctrl: &StationKeeping, steer: Steering, t: f64, x: Vec2, at: Option<Vec2>) -> Vec2 {
    let fm = at.unwrap_or_else(|| p.flow.velocity(x, t));
    let v = match steer {
        Steering::Continuous => ctrl.command(x, fm).through_water,
        Steering::Held { real_v, .. } => real_v,
    };
    v + fm + p.bias.velocity(x, t)
}

/// `Dv`, the Jacobian of the through-water command alone, at `z`.
fn command_jacobian(p: &Prepared, ctrl: &StationKeeping, z: Vec2, t: f64) -> Mat2 {
    let s = p.flow.sample(z, t);
    ctrl.net_velocity_jacobian(z, s.velocity, &s.jacobian) - s.jacobian
}

/// The first-order change of a command held from a surfacing, `δv = D_x δq + D_c δc`:
/// `D_x` the command's Jacobian in the position at a fixed current, `D_c` in the
/// current. Steering with `F_M` at the fix, `δc = DF δq`; with the previous
/// dive's current, `δc = (δq − δq_prev)/Δt − δv_prev` (the fix-to-fix
/// displacement over the dive, minus the command held during it).
pub(crate) struct HeldLinearization {
    /// `D_x + D_c DF` (F_M steering) or `D_x` (previous-dive steering).
    d_fix: Mat2,
    /// `D_c` and the dive's duration, s, under previous-dive steering.
    dive: Option<(Mat2, f64)>,
}

impl HeldLinearization {
    /// At the fix `z` (time `t`) for the current the command cancels there; `dive_s`: the dive's
    /// duration under previous-dive steering (`None`: `F_M` at the fix).
    pub(crate) fn new(
        p: &Prepared,
        ctrl: &StationKeeping,
        z: Vec2,
        t: f64,
        current: Vec2,
        dive_s: Option<f64>,
    ) -> Self {
        match dive_s {
            None => Self {
                d_fix: command_jacobian(p, ctrl, z, t),
                dive: None,
            },
            Some(dt) => {
                let (d_x, d_c) = ctrl.command_jacobians(z, current);
                Self {
                    d_fix: d_x,
                    dive: Some((d_c, dt)),
                }
            }
        }
    }

    /// `δv` for the changes `q` of this fix, `q_prev` of the previous one and
    /// `c_prev` of the command before: vectors (an error) or 2×2 matrices
    /// (a sensitivity, a noise gain), column by column alike.
    pub(crate) fn apply<T>(&self, q: T, q_prev: T, c_prev: T) -> T
    where
        T: Copy + std::ops::Add<Output = T> + std::ops::Sub<Output = T> + std::ops::Div<f64, Output = T>,
        Mat2: std::ops::Mul<T, Output = T>,
    {
        match self.dive {
            None => self.d_fix * q,
            Some((d_c, dt)) => self.d_fix * q + d_c * ((q - q_prev) / dt - c_prev),
        }
    }
}

/// One RK4 step of `(z, e, M)` over `h`; also returns the positions of the four stages.
#[allow(clippy::too_many_arguments)]
fn step_virtual(
    p: &Prepared,
    ctrl: &StationKeeping,
    steer: Steering,
    t: f64,
    h: f64,
    z: Vec2,
    e: Vec2,
    m: &Mat2,
    at: Option<crate::flows::flow::FlowSample>,
) -> (Vec2, Vec2, Mat2, [Vec2; 4]) {
    let th = t + 0.5 * h;
    let (k1z, k1e, k1m) = virtual_rhs(p, ctrl, steer, t, z, e, m, at);
    let z2 = z + 0.5 * h * k1z;
    let (k2z, k2e, k2m) = virtual_rhs(p, ctrl, steer, th, z2, e + 0.5 * h * k1e, &(m + 0.5 * h * k1m), None);
    let z3 = z + 0.5 * h * k2z;
    let (k3z, k3e, k3m) = virtual_rhs(p, ctrl, steer, th, z3, e + 0.5 * h * k2e, &(m + 0.5 * h * k2m), None);
    let z4 = z + h * k3z;
    let (k4z, k4e, k4m) = virtual_rhs(p, ctrl, steer, t + h, z4, e + h * k3e, &(m + h * k3m), None);
    (
        z + h / 6.0 * (k1z + 2.0 * k2z + 2.0 * k3z + k4z),
        e + h / 6.0 * (k1e + 2.0 * k2e + 2.0 * k3e + k4e),
        m + h / 6.0 * (k1m + 2.0 * k2m + 2.0 * k3m + k4m),
        [z, z2, z3, z4],
    )
}

/// One RK4 step of the real vehicle over `h`.
fn step_real(p: &Prepared, ctrl: &StationKeeping, steer: Steering, t: f64, h: f64, x: Vec2, at: Option<Vec2>) -> Vec2 {
    let th = t + 0.5 * h;
    let k1 = real_rhs(p, ctrl, steer, t, x, at);
    let k2 = real_rhs(p, ctrl, steer, th, x + 0.5 * h * k1, None);
    let k3 = real_rhs(p, ctrl, steer, th, x + 0.5 * h * k2, None);
    let k4 = real_rhs(p, ctrl, steer, t + h, x + h * k3, None);
    x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
}

/// Fraction of the step `a → b` (straight line) at which the path enters the
/// circle of radius `r` about `goal`, if it does within the step — also when a
/// long step crosses the circle and ends outside it again.
pub(crate) fn entry_fraction(a: Vec2, b: Vec2, goal: Vec2, r: f64) -> Option<f64> {
    let (d, u) = (a - goal, b - a);
    if d.norm_squared() <= r * r {
        return Some(0.0);
    }
    let uu = u.norm_squared();
    let du = d.dot(&u);
    let disc = du * du - uu * (d.norm_squared() - r * r);
    if uu == 0.0 || disc < 0.0 {
        return None;
    }
    let tau = (-du - disc.sqrt()) / uu;
    (0.0..=1.0).contains(&tau).then_some(tau)
}

/// The saltation matrix of a goal switch from `old` to `new` at `z` (time `t`):
/// how a small error just before the switch maps to just after it.
pub fn saltation(p: &Prepared, old: &StationKeeping, new: &StationKeeping, z: Vec2, t: f64) -> Mat2 {
    let fm = p.flow.velocity(z, t);
    let (v_minus, v_plus) = (old.net_velocity(z, fm), new.net_velocity(z, fm));
    let Some(frame) = old.frame(z) else {
        return Mat2::identity();
    };
    let grad = -frame.t;
    let denom = grad.dot(&v_minus);
    if denom.abs() < 1e-12 {
        return Mat2::identity();
    }
    Mat2::identity() + (v_plus - v_minus) * grad.transpose() / denom
}

/// The goal of leg `leg`: legs alternate between the goal and the transect end.
fn leg_goal(p: &Prepared, leg: usize) -> Vec2 {
    match p.transect_end_m {
        Some(end) if leg % 2 == 1 => end,
        _ => p.controller.goal_m,
    }
}

/// The controller of leg `leg`.
fn leg_controller(p: &Prepared, leg: usize) -> StationKeeping {
    StationKeeping {
        goal_m: leg_goal(p, leg),
        ..p.controller
    }
}

/// Sampled-control switching rule: at a surfacing, switch when the dive from
/// the previous surfacing position `q_prev` to this one `q` (as a straight
/// line, all a glider knows of it) came within the arrival radius of the goal.
pub(crate) fn passed_goal(goal: Vec2, q_prev: Vec2, q: Vec2, r: f64) -> bool {
    entry_fraction(q_prev, q, goal, r).is_some() || (goal - q).norm() <= r
}

/// Simulates a prepared scenario.
pub fn simulate_prepared(p: &Prepared) -> Result<Run, EngineError> {
    integrate(p, true)
}

/// The real vehicle's positions at every sample, without the virtual vehicle,
/// its linearization or `M` (a Monte Carlo member; about a quarter of the work).
pub fn simulate_real_positions(p: &Prepared) -> Result<Vec<Vec2>, EngineError> {
    Ok(integrate(p, false)?.real_m)
}

/// The real vehicle alone: its positions, arrival, switches and commands
/// (the virtual vehicle's series, the linearization and `M` are left empty or
/// meaningless). What Gauss–Newton needs of each re-simulation.
pub fn simulate_real(p: &Prepared) -> Result<Run, EngineError> {
    integrate(p, false)
}

/// The simulation; with `with_virtual` false the virtual vehicle stays at the
/// start (its series are then meaningless) and only the real one is integrated.
fn integrate(p: &Prepared, with_virtual: bool) -> Result<Run, EngineError> {
    let n = p.times_s.len();
    let goal = p.controller.goal_m;
    let r_arr = p.arrival_radius_m;
    let transect = p.transect_end_m.is_some();
    let (mut leg_v, mut leg_r) = (0usize, 0usize);
    let (mut ctrl_v, mut ctrl_r) = (p.controller, p.controller);
    let closed_form = match (p.flow.as_constant(), p.bias.as_constant(), &p.surfacings) {
        (Some(fm), Some(_), None) if with_virtual => ClosedForm::new(p.controller.speed_m_s, fm, goal, p.start_m),
        _ => None,
    };
    let mut gps_rng = rand_pcg::Pcg64::seed_from_u64(p.gps_seed);
    let mut gps_noise = || -> Vec2 {
        let (a, b): (f64, f64) = (StandardNormal.sample(&mut gps_rng), StandardNormal.sample(&mut gps_rng));
        Vec2::new(a, b) * p.gps_noise_m
    };
    let mut steer = Steering::Continuous;
    // The noise gains cost O(fixes²); beyond MAX_GAIN_FIXES surfacings (or
    // without GPS noise) they are not tracked and estimation falls back to OLS.
    let surfacings = p
        .surfacings
        .as_ref()
        .map_or(0, |s| s.through(n.saturating_sub(1)).len());
    let track_gains = with_virtual && p.gps_noise_m > 0.0 && surfacings <= MAX_GAIN_FIXES;
    // G_j(t) = ∂(x − z)/∂n_j for every fix j so far, and their held forcing Dv_k (G_j(t_k) + δ_jk I).
    let mut gains: Vec<Mat2> = Vec::new();
    let mut gain_forcing: Vec<Mat2> = Vec::new();
    // Each G_j + δ_jk I at the last fix: the change of that fix (previous-dive steering needs it).
    let mut gain_fix: Vec<Mat2> = Vec::new();
    let bias0 = p.bias.as_constant();
    let clamp_ok = match &p.flow {
        ModelFlowField::Gridded(g) => g.outside == OutsidePolicy::Clamp,
        _ => true,
    };

    let mut run = Run {
        times_s: p.times_s.clone(),
        real_m: Vec::with_capacity(n),
        virtual_m: Vec::with_capacity(n),
        err_lin_m: Vec::with_capacity(n),
        sensitivity_s: Vec::with_capacity(n),
        err_analytic_m: Vec::with_capacity(n),
        tangent: Vec::with_capacity(n),
        infeasible_virtual: Vec::with_capacity(n),
        infeasible_real: Vec::with_capacity(n),
        outside_domain: Vec::with_capacity(n),
        arrival_virtual_s: None,
        arrival_real_s: None,
        closed_form,
        fixes: Vec::new(),
        real_commands_m_s: Vec::new(),
        switches_virtual_s: Vec::new(),
        switches_real_s: Vec::new(),
        no_headway_virtual: Vec::with_capacity(n),
        no_headway_real: Vec::with_capacity(n),
        stranded_virtual: None,
        stranded_real: None,
    };

    let (mut z, mut x) = (p.start_m, p.start_m);
    let mut e = Vec2::zeros();
    let mut m = Mat2::zeros();
    // `e` and `M` at the last surfacing.
    let (mut e_fix, mut m_fix) = (Vec2::zeros(), Mat2::zeros());
    let mut tangent = (goal - z).normalize();
    // Each vehicle's position at its last surfacing, as it knew it (sampled transects).
    let (mut last_v, mut last_r) = (p.start_m, p.start_m);
    for k in 0..n {
        let t = p.times_s[k];
        // Record the sample at t.
        let sz = p.flow.sample(z, t);
        let sx = p.flow.sample(x, t);
        let outside = sz.outside_domain || sx.outside_domain;
        if outside && !clamp_ok {
            let (vehicle, pos) = if sz.outside_domain { ("virtual", z) } else { ("real", x) };
            return Err(EngineError::OutsideDomain {
                vehicle,
                t_s: t,
                x_m: pos.x,
                y_m: pos.y,
            });
        }
        if !transect && run.arrival_virtual_s.is_none() && run.stranded_virtual.is_none() && (goal - z).norm() <= r_arr
        {
            run.arrival_virtual_s = Some(t);
        }
        if !transect && run.arrival_real_s.is_none() && run.stranded_real.is_none() && (goal - x).norm() <= r_arr {
            run.arrival_real_s = Some(t);
        }
        let virtual_moving = run.arrival_virtual_s.is_none() && run.stranded_virtual.is_none();
        let real_moving = run.arrival_real_s.is_none() && run.stranded_real.is_none();
        if let (Some(f), true) = (ctrl_v.frame(z), virtual_moving) {
            tangent = f.t;
        }
        run.real_m.push(x);
        run.virtual_m.push(z);
        let lin_end_s = [run.stranded_virtual, run.stranded_real]
            .iter()
            .flatten()
            .fold(f64::INFINITY, |a, s| a.min(s.t_s));
        let lin_valid = run.arrival_virtual_s.is_none_or(|ta| ta == t) && t <= lin_end_s;
        run.err_lin_m.push(lin_valid.then_some(e));
        run.sensitivity_s.push(lin_valid.then_some(m));
        run.err_analytic_m.push(match (&run.closed_form, bias0) {
            // The formula is of a travelling virtual glider: it ends where the run's stops, on the arrival circle.
            (Some(cf), Some(f))
                if run.switches_virtual_s.is_empty() && run.arrival_virtual_s.is_none_or(|ta| ta == t) =>
            {
                cf.error(t, f)
            }
            _ => None,
        });
        run.tangent.push(tangent);
        let (cmd_v, cmd_r) = (ctrl_v.command(z, sz.velocity), ctrl_r.command(x, sx.velocity));
        run.infeasible_virtual.push(virtual_moving && !cmd_v.feasible);
        run.infeasible_real.push(real_moving && !cmd_r.feasible);
        let losing =
            |moving: bool, ctrl: &StationKeeping, at: Vec2, cmd: crate::control::controller::Command, flow: Vec2| {
                moving && cmd.feasible && headway(ctrl, at, cmd.through_water, flow).is_some_and(|b| b <= 0.0)
            };
        run.no_headway_virtual
            .push(losing(virtual_moving, &ctrl_v, z, cmd_v, sz.velocity));
        run.no_headway_real
            .push(losing(real_moving, &ctrl_r, x, cmd_r, sx.velocity));
        run.outside_domain.push(outside);

        if p.surfacings.as_ref().is_some_and(|s| s.at(k)) {
            let fix = x + gps_noise();
            run.fixes.push(Fix {
                index: k,
                t_s: t,
                position_m: fix,
                noise_gain: if track_gains { gains.clone() } else { Vec::new() },
            });
            if transect && k > 0 {
                if virtual_moving && passed_goal(ctrl_v.goal_m, last_v, z, r_arr) {
                    leg_v += 1;
                    ctrl_v = leg_controller(p, leg_v);
                    run.switches_virtual_s.push(t);
                }
                if real_moving && passed_goal(ctrl_r.goal_m, last_r, fix, r_arr) {
                    leg_r += 1;
                    ctrl_r = leg_controller(p, leg_r);
                    run.switches_real_s.push(t);
                }
            }
            // Under previous-dive steering each glider's estimate of the current is its last dive's
            // depth-averaged current (the virtual one's in F_M); F_M before its first dive.
            let dive = match (p.real_steering, steer, run.fixes.len()) {
                (crate::scenario::RealSteering::PreviousDiveCurrent, Steering::Held { .. }, n) if n >= 2 => {
                    Some(t - run.fixes[n - 2].t_s)
                }
                _ => None,
            };
            let (held_v, held_r, held_e, held_m) = match steer {
                Steering::Held {
                    virtual_v,
                    real_v,
                    forcing_e,
                    forcing_m,
                } => (virtual_v, real_v, forcing_e, forcing_m),
                Steering::Continuous => (Vec2::zeros(), Vec2::zeros(), Vec2::zeros(), Mat2::zeros()),
            };
            let current_r = dive.map_or_else(|| p.flow.velocity(fix, t), |dt| (fix - last_r) / dt - held_r);
            let current_v = dive.map_or(sz.velocity, |dt| (z - last_v) / dt - held_v);
            (last_v, last_r) = (z, fix);
            // The held command's first-order change for a change `q` of this fix, `q_prev` of the
            // previous one and `c_prev` of the command held since it: through F_M at the fix, or
            // through the dive's current `(q − q_prev)/Δt − c_prev`.
            let linear = HeldLinearization::new(p, &ctrl_v, z, t, current_v, dive);
            if track_gains {
                gains.push(Mat2::zeros());
                gain_fix.push(Mat2::zeros());
                gain_forcing.push(Mat2::zeros());
            }
            let last = gains.len().checked_sub(1);
            for (j, g) in gains.iter().enumerate() {
                let q = g + if Some(j) == last {
                    Mat2::identity()
                } else {
                    Mat2::zeros()
                };
                gain_forcing[j] = linear.apply(q, gain_fix[j], gain_forcing[j]);
                gain_fix[j] = q;
            }
            let real_v = ctrl_r.command(fix, current_r).through_water;
            run.real_commands_m_s.push(real_v);
            let forcing_e = linear.apply(e, e_fix, held_e);
            let forcing_m = linear.apply(m, m_fix, held_m);
            (e_fix, m_fix) = (e, m);
            steer = Steering::Held {
                virtual_v: ctrl_v.command(z, current_v).through_water,
                real_v,
                forcing_e,
                forcing_m,
            };
        }

        let Some(&t_next) = p.times_s.get(k + 1) else { break };
        let h = t_next - t;
        // Goal switches are located inside the step only on continuous-control transects.
        let locate_switch = transect && matches!(steer, Steering::Continuous);
        if virtual_moving && with_virtual {
            let (mut z1, mut e1, mut m1, stages) = step_virtual(p, &ctrl_v, steer, t, h, z, e, &m, Some(sz));
            let mut entry = locate_switch
                .then(|| entry_fraction(z, z1, ctrl_v.goal_m, r_arr))
                .flatten();
            let mut strand = strand_on(p, z, z1, t, h);
            if let (Some(tau), Some(st)) = (entry, strand) {
                // The coast comes first: no switch. Otherwise the chord after the switch is checked below.
                if st.t_s <= t + tau * h {
                    entry = None;
                } else {
                    strand = None;
                }
            }
            if let Some(tau) = entry {
                // Split the step where the arrival circle is entered and switch goals there.
                let h1 = tau * h;
                let (zs, es, ms, _) = step_virtual(p, &ctrl_v, steer, t, h1, z, e, &m, Some(sz));
                leg_v += 1;
                let next = leg_controller(p, leg_v);
                let jump = saltation(p, &ctrl_v, &next, zs, t + h1);
                ctrl_v = next;
                run.switches_virtual_s.push(t + h1);
                (z1, e1, m1, _) = step_virtual(p, &ctrl_v, steer, t + h1, h - h1, zs, jump * es, &(jump * ms), None);
                strand = strand_on(p, zs, z1, t + h1, h - h1);
            }
            if let Some(st) = strand {
                z1 = st.position_m;
                run.stranded_virtual = Some(st);
            }
            if !gains.is_empty() {
                let th = t + 0.5 * h;
                let stage_t = [t, th, th, t_next];
                let df: [Mat2; 4] = std::array::from_fn(|i| p.flow.sample(stages[i], stage_t[i]).jacobian);
                for (g, fc) in gains.iter_mut().zip(&gain_forcing) {
                    let l1 = df[0] * *g + fc;
                    let l2 = df[1] * (*g + 0.5 * h * l1) + fc;
                    let l3 = df[2] * (*g + 0.5 * h * l2) + fc;
                    let l4 = df[3] * (*g + h * l3) + fc;
                    *g += h / 6.0 * (l1 + 2.0 * l2 + 2.0 * l3 + l4);
                }
            }
            (z, e, m) = (z1, e1, m1);
        }
        if real_moving {
            let mut x1 = step_real(p, &ctrl_r, steer, t, h, x, Some(sx.velocity));
            let mut entry = locate_switch
                .then(|| entry_fraction(x, x1, ctrl_r.goal_m, r_arr))
                .flatten();
            let mut strand = strand_on(p, x, x1, t, h);
            if let (Some(tau), Some(st)) = (entry, strand) {
                if st.t_s <= t + tau * h {
                    entry = None;
                } else {
                    strand = None;
                }
            }
            if let Some(tau) = entry {
                let h1 = tau * h;
                let xs = step_real(p, &ctrl_r, steer, t, h1, x, Some(sx.velocity));
                leg_r += 1;
                ctrl_r = leg_controller(p, leg_r);
                run.switches_real_s.push(t + h1);
                x1 = step_real(p, &ctrl_r, steer, t + h1, h - h1, xs, None);
                strand = strand_on(p, xs, x1, t + h1, h - h1);
            }
            if let Some(st) = strand {
                x1 = st.position_m;
                run.stranded_real = Some(st);
            }
            x = x1;
        }
    }
    Ok(run)
}
