//! A deployment as a run: it starts at one of the glider's fixes (the origin
//! of the local frame and `t = 0`), steers to the waypoint the glider steered
//! to, at the through-water speed of its dives, and surfaces when the glider
//! did. `clpt field --glider` and the app both start from this.

use crate::record::{Deployment, Position};
use clpt_engine::base::geom::{GeoOrigin, Vec2};
use clpt_engine::scenario::RealSteering;
use clpt_engine::{Bias, ModelFlow, Scenario};

/// The time step of a deployment's run, s.
pub const RUN_DT_S: f64 = 30.0;

/// Fixes further apart than this belong to different surfacings (a Slocum
/// glider logs a fix every few seconds at the surface), s: the readers' rule.
pub use crate::dba::SURFACING_GAP_S;

/// Where a run's goal comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GoalFrom {
    /// Given by the user (`--goal`; typed or dragged in the app).
    Given,
    /// The files' waypoint (`c_wpt_lat`/`c_wpt_lon`) in effect at the start
    /// fix, first shown at `shown_unix_s` (after the start fix when the files
    /// show none before it).
    Waypoint {
        /// When the files first show it, s since 1970.
        shown_unix_s: f64,
    },
}

/// The goal of a deployment's run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunGoal {
    /// Latitude, degrees north.
    pub lat_deg: f64,
    /// Longitude, degrees east.
    pub lon_deg: f64,
    /// Where it comes from.
    pub from: GoalFrom,
}

/// The glider's through-water speed, estimated from its dives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiveSpeed {
    /// The median over the dives of |fix-to-fix velocity − depth-averaged current|, m/s.
    pub speed_m_s: f64,
    /// How many dives it is the median of.
    pub dives: usize,
}

/// A deployment's run over a window from one of its fixes.
#[derive(Debug, Clone, PartialEq)]
pub struct DeploymentRun {
    /// The start fix's index in [`Deployment::fixes`].
    pub start_fix: usize,
    /// The start fix: the run's origin and `t = 0`.
    pub start: Position,
    /// The window, s.
    pub window_s: f64,
    /// The goal (`None`: the files hold no waypoint and none was given).
    pub goal: Option<RunGoal>,
    /// Waypoints the glider switched to inside the window; the run keeps the
    /// goal of the start, so its error after a switch measures the switch.
    pub switches: Vec<Position>,
    /// The speed from the dives (`None`: no current lies between two fixes).
    pub dive_speed: Option<DiveSpeed>,
    /// The glider's surfacings after the start inside the window, s after the
    /// start: the first fix of each (fixes at most [`SURFACING_GAP_S`] apart are one).
    pub surfacing_times_s: Vec<f64>,
}

impl DeploymentRun {
    /// The run of `d` from its fix `start_fix` over `window_s`, steering to
    /// `goal` (latitude, longitude) when given, else to the files' waypoint.
    pub fn new(d: &Deployment, start_fix: usize, window_s: f64, goal: Option<(f64, f64)>) -> Result<Self, String> {
        let n = d.fixes.len();
        let start = *d
            .fixes
            .get(start_fix)
            .ok_or_else(|| format!("start fix {}: the deployment has fixes 1 to {n}", start_fix + 1))?;
        if !(window_s.is_finite() && window_s > 0.0) {
            return Err(format!(
                "the window must be a positive number of seconds, got {window_s}"
            ));
        }
        let t0 = start.t_unix_s;
        let goal = match goal {
            Some((lat_deg, lon_deg)) => Some(RunGoal {
                lat_deg,
                lon_deg,
                from: GoalFrom::Given,
            }),
            None => d.waypoint_at(t0).map(|w| RunGoal {
                lat_deg: w.lat_deg,
                lon_deg: w.lon_deg,
                from: GoalFrom::Waypoint {
                    shown_unix_s: w.t_unix_s,
                },
            }),
        };
        let switches = d
            .waypoints
            .iter()
            .filter(|w| w.t_unix_s > t0 && w.t_unix_s <= t0 + window_s)
            .filter(|w| goal.is_none_or(|g| (w.lat_deg, w.lon_deg) != (g.lat_deg, g.lon_deg)))
            .copied()
            .collect();
        let origin = GeoOrigin {
            lat_deg: start.lat_deg,
            lon_deg: start.lon_deg,
        };
        Ok(Self {
            start_fix,
            start,
            window_s,
            goal,
            switches,
            dive_speed: dive_speed(d, origin),
            surfacing_times_s: surfacing_times_s(&d.fixes[start_fix..], t0, window_s),
        })
    }

    /// Puts `s` on this run, as `clpt field --glider` and the app both do: the
    /// origin and `t = 0` at the start fix (NetCDF flows and biases timed from
    /// it), the goal at `goal_m` in that frame, the window in steps of
    /// [`RUN_DT_S`], the glider's own surfacings with no GPS noise added (the
    /// fixes are the data) and `steering`. The speed, the flows, the bias and a
    /// transect end stay the caller's.
    pub fn place(&self, s: &mut Scenario, goal_m: Vec2, steering: RealSteering) {
        let when = crate::times::iso8601_from_unix(self.start.t_unix_s);
        s.origin = Some(self.origin());
        s.start = [0.0, 0.0];
        s.goal = [goal_m.x, goal_m.y];
        s.duration_s = self.window_s;
        s.dt_s = RUN_DT_S;
        s.arrival_radius_m = clpt_engine::scenario::DEFAULT_ARRIVAL_RADIUS_M;
        s.surfacing_period_s = None;
        s.surfacing_times_s = Some(self.surfacing_times_s.clone());
        s.gps_noise_m = 0.0;
        s.real_steering = steering;
        s.start_time = Some(when.clone());
        if let ModelFlow::Netcdf(src) = &mut s.model_flow {
            src.start_time = Some(when.clone());
        }
        if let Bias::Netcdf(src) = &mut s.bias {
            src.start_time = Some(when);
        }
    }

    /// The local frame's origin: the start fix.
    pub fn origin(&self) -> GeoOrigin {
        GeoOrigin {
            lat_deg: self.start.lat_deg,
            lon_deg: self.start.lon_deg,
        }
    }

    /// Where the goal comes from, as a phrase (`None` without a goal).
    pub fn goal_from(&self) -> Option<String> {
        let g = self.goal?;
        Some(match g.from {
            GoalFrom::Given => "given".to_string(),
            GoalFrom::Waypoint { shown_unix_s } => {
                let when = crate::times::iso8601_from_unix(shown_unix_s);
                let t0 = self.start.t_unix_s;
                let from = if shown_unix_s <= t0 {
                    format!("in effect at the start fix (shown from {when})")
                } else {
                    format!(
                        "the first they show, at {when}, {:.0} s after the start fix",
                        shown_unix_s - t0
                    )
                };
                format!("the files' waypoint (c_wpt_lat/c_wpt_lon): {from}")
            }
        })
    }

    /// One warning per waypoint switch inside the window.
    pub fn switch_warnings(&self) -> Vec<String> {
        self.switches
            .iter()
            .map(|w| {
                format!(
                    "the glider switched waypoint at {} to {:.4}° N, {:.4}° E; the run keeps steering to the goal at the start, \
                     so the error after the switch measures the switch, not the model",
                    crate::times::iso8601_from_unix(w.t_unix_s),
                    w.lat_deg,
                    w.lon_deg
                )
            })
            .collect()
    }
}

/// The through-water speed of the dives of `d`: for each current between two
/// fixes, |fix-to-fix ground velocity − current| (positions about `origin`),
/// and their median.
pub fn dive_speed(d: &Deployment, origin: GeoOrigin) -> Option<DiveSpeed> {
    let local = |p: &Position| origin.local_from_lat_lon(p.lat_deg, p.lon_deg);
    let mut speeds: Vec<f64> = d
        .currents
        .iter()
        .filter_map(|c| {
            let before = d.fixes.iter().rev().find(|f| f.t_unix_s < c.t_unix_s)?;
            let after = d.fixes.iter().find(|f| f.t_unix_s > c.t_unix_s)?;
            let ground = (local(after) - local(before)) / (after.t_unix_s - before.t_unix_s);
            Some((ground - Vec2::new(c.u_m_s, c.v_m_s)).norm())
        })
        .filter(|s| s.is_finite())
        .collect();
    speeds.sort_by(f64::total_cmp);
    let n = speeds.len();
    let median = match n {
        0 => return None,
        _ if n % 2 == 1 => speeds[n / 2],
        _ => 0.5 * (speeds[n / 2 - 1] + speeds[n / 2]),
    };
    Some(DiveSpeed {
        speed_m_s: median,
        dives: n,
    })
}

/// The surfacings in `fixes` (by time) after `t0_unix_s` and within
/// `window_s` of it, s after `t0_unix_s`: the first fix of each, a surfacing
/// being fixes at most [`SURFACING_GAP_S`] apart. The surfacing at `t0_unix_s`
/// itself is not listed.
pub fn surfacing_times_s(fixes: &[Position], t0_unix_s: f64, window_s: f64) -> Vec<f64> {
    let mut out = Vec::new();
    let mut previous = t0_unix_s;
    for f in fixes.iter().filter(|f| f.t_unix_s >= t0_unix_s) {
        let gap = f.t_unix_s - previous;
        previous = f.t_unix_s;
        let t = f.t_unix_s - t0_unix_s;
        if gap > SURFACING_GAP_S && t <= window_s {
            out.push(t);
        }
    }
    out
}
