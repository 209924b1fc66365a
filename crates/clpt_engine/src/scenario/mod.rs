//! The scenario file: the contract between the CLI, the app and the user
//! (JSON, SI units, local east/north metres). Parsing names the offending JSON
//! path; validation names the field and its allowed range.

use crate::base::error::ScenarioError;
use crate::base::geom::{GeoOrigin, Vec2};
use crate::base::validate::{self, check_coord};
use crate::control::controller::StationKeeping;
use crate::flows::bias::{Bias, BiasField};
use crate::flows::flow::{ModelFlow, ModelFlowField};
use crate::land::LocalLand;
pub use crate::scenario::resources::Resources;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

pub mod paper;
pub mod resources;

/// Default arrival radius, m: inside it a vehicle holds station at the goal.
pub const DEFAULT_ARRIVAL_RADIUS_M: f64 = 100.0;
pub use crate::base::validate::{MAX_COORD_M, MAX_DURATION_S, MAX_STEPS};

fn default_arrival_radius() -> f64 {
    DEFAULT_ARRIVAL_RADIUS_M
}

/// One CLPT experiment: vehicle, goal, flows, and the time span.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// A short name (shown in the app and the CLI).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// A sentence or two on what the scenario shows.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// Through-water speed of the glider, m/s.
    pub speed: f64,
    /// Station-keeping goal `[east, north]`, m.
    pub goal: [f64; 2],
    /// Start of both vehicles `[east, north]`, m.
    pub start: [f64; 2],
    /// The other end of a transect `[east, north]`, m. When set, each vehicle
    /// switches its station-keeping goal between `goal` and this point every
    /// time it arrives at the current one (the paper's transect-following
    /// glider) instead of holding station. Absent: station keeping at `goal`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transect_end: Option<[f64; 2]>,
    /// The modeled flow `F_M` that the controller and the virtual vehicle trust.
    pub model_flow: ModelFlow,
    /// The bias `f`: real flow = `F_M + f`.
    pub bias: Bias,
    /// Length of the run, s.
    pub duration_s: f64,
    /// Integration step (RK4), s; one output sample per step.
    pub dt_s: f64,
    /// Inside this distance from the goal a vehicle holds station, m.
    #[serde(default = "default_arrival_radius")]
    pub arrival_radius_m: f64,
    /// Geographic origin of the local frame (for latitude/longitude labels).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub origin: Option<GeoOrigin>,
    /// Sampled control: the vehicles surface every this many seconds, get a
    /// fix and a new heading, and hold it underwater. Absent: continuous control.
    /// Must be a multiple of `dt_s`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub surfacing_period_s: Option<f64>,
    /// Sampled control at these times after `t = 0`, s — a deployment's own
    /// surfacings — each at its nearest step (two at one step count once).
    /// The run also surfaces at `t = 0`. Exclusive with `surfacing_period_s`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub surfacing_times_s: Option<Vec<f64>>,
    /// Standard deviation of each component of a GPS fix, m (sampled control).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub gps_noise_m: f64,
    /// What current the real glider steers against at a surfacing (sampled
    /// control): `model` (F_M at its fix, like the virtual glider) or
    /// `previous_dive_current` (its own depth-averaged current of the dive
    /// that just ended). Absent: `model`.
    #[serde(default, skip_serializing_if = "RealSteering::is_model")]
    pub real_steering: RealSteering,
    /// Seed of the GPS noise.
    #[serde(default = "default_gps_seed", skip_serializing_if = "is_default_gps_seed")]
    pub gps_seed: u64,
    /// The date and time of the run's `t = 0`, ISO 8601 / RFC 3339 with a UTC
    /// offset (`2026-06-01T12:00:00Z`; other offsets are converted to UTC).
    /// Used by the GIS exports for absolute timestamps; absent: relative times only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_time: Option<String>,
    /// Whether the coastline (Natural Earth land, when loaded) counts as land:
    /// it strands the vehicles and refuses a start or goal on it. `false`:
    /// only a model file's own land mask does — for a coast the two draw
    /// differently (a fjord the 1:10m coastline fills). Absent: `true`.
    #[serde(default = "yes", skip_serializing_if = "is_yes")]
    pub coastline: bool,
}

/// What current the real glider's controller cancels at a surfacing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RealSteering {
    /// The model flow `F_M` at its fix, as the virtual glider does (the paper's controller).
    #[default]
    Model,
    /// The depth-averaged current of the dive that just ended, as a glider
    /// estimates it: the fix-to-fix displacement minus the through-water
    /// velocity held times the dive's duration, over that duration (with the
    /// fixes' GPS noise); `F_M` at the first surfacing, before any dive.
    PreviousDiveCurrent,
}

impl RealSteering {
    /// True for the default, [`RealSteering::Model`].
    pub fn is_model(&self) -> bool {
        *self == RealSteering::Model
    }
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

fn yes() -> bool {
    true
}

fn is_yes(v: &bool) -> bool {
    *v
}

fn default_gps_seed() -> u64 {
    1
}

fn is_default_gps_seed(v: &u64) -> bool {
    *v == 1
}

/// Half-size added around the start, goal and transect end to make the
/// window where land is indexed: the distance the vehicle could cover at its
/// speed plus 1 m/s over the run, within these bounds, m.
const LAND_REACH_MIN_M: f64 = 20_000.0;
const LAND_REACH_MAX_M: f64 = 300_000.0;

/// The window `[x_min, y_min, x_max, y_max]` (m) that holds every point of
/// `points` with `reach_m` around it: where land is indexed for a run.
pub(crate) fn land_window(points: impl IntoIterator<Item = Vec2>, reach_m: f64) -> crate::land::Window {
    points.into_iter().fold(
        [f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY],
        |w, p| {
            [
                w[0].min(p.x - reach_m),
                w[1].min(p.y - reach_m),
                w[2].max(p.x + reach_m),
                w[3].max(p.y + reach_m),
            ]
        },
    )
}

/// How far around the start, goal and transect end land is indexed for a run
/// of `duration_s` at `speed_m_s`, m.
pub(crate) fn land_reach_m(duration_s: f64, speed_m_s: f64) -> f64 {
    (duration_s * (speed_m_s + 1.0)).clamp(LAND_REACH_MIN_M, LAND_REACH_MAX_M)
}

/// A validated scenario in the form the integrators use.
#[derive(Debug, Clone, PartialEq)]
pub struct Prepared {
    /// The controller (speed, goal).
    pub controller: StationKeeping,
    /// Start, m.
    pub start_m: Vec2,
    /// The other end of the transect, m (`None`: station keeping at the goal).
    pub transect_end_m: Option<Vec2>,
    /// The model flow.
    pub flow: ModelFlowField,
    /// The realised bias.
    pub bias: BiasField,
    /// Sample times from 0 to the duration inclusive, s.
    pub times_s: Vec<f64>,
    /// Arrival radius, m.
    pub arrival_radius_m: f64,
    /// Sampled control: the steps of the surfacings (`None`: continuous control).
    pub surfacings: Option<Surfacings>,
    /// GPS noise per component, m.
    pub gps_noise_m: f64,
    /// Seed of the GPS noise.
    pub gps_seed: u64,
    /// What current the real glider steers against at a surfacing.
    pub real_steering: RealSteering,
    /// Land near the origin (`None`: no land, or a scenario without `origin`).
    pub land: Option<Arc<LocalLand>>,
}

impl Scenario {
    /// Parses and validates a scenario from JSON text.
    pub fn from_json(text: &str) -> Result<Self, ScenarioError> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let s: Scenario = serde_path_to_error::deserialize(de).map_err(|e| {
            let path = e.path().to_string();
            ScenarioError::Parse {
                path,
                message: e.into_inner().to_string(),
            }
        })?;
        // Files (netcdf kinds) are read later: check everything that needs none.
        s.prepare_inner(None)?;
        Ok(s)
    }

    /// Checks every field that needs no file (a NetCDF reference's file is
    /// read later, by `clpt_ocean`): what [`Scenario::from_json`] checks.
    pub fn check_without_files(&self) -> Result<(), ScenarioError> {
        self.prepare_inner(None).map(|_| ())
    }

    /// True under sampled control (a surfacing period or surfacing times).
    pub fn is_sampled(&self) -> bool {
        self.surfacing_period_s.is_some() || self.surfacing_times_s.is_some()
    }

    /// Pretty JSON of the scenario (the same form [`Scenario::from_json`] reads).
    pub fn to_json_pretty(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }

    /// The run's `t = 0` as a UTC date-time (`None` without `start_time`).
    pub fn start_time_utc(&self) -> Result<Option<time::OffsetDateTime>, ScenarioError> {
        let Some(text) = &self.start_time else {
            return Ok(None);
        };
        let t =
            time::OffsetDateTime::parse(text.trim(), &time::format_description::well_known::Rfc3339).map_err(|e| {
                ScenarioError::invalid(
                    "start_time",
                    format!(
                        "{text:?} is not an ISO 8601 date-time with a UTC offset such as 2026-06-01T12:00:00Z ({e})"
                    ),
                )
            })?;
        let t = t.to_offset(time::UtcOffset::UTC);
        let end = t.checked_add(time::Duration::seconds_f64(self.duration_s.clamp(0.0, MAX_DURATION_S)));
        if t.year() < 1900 || end.is_none_or(|e| e.year() > 9999) {
            return Err(ScenarioError::invalid(
                "start_time",
                format!("must be between the years 1900 and 9999, got {text:?}"),
            ));
        }
        Ok(Some(t))
    }

    /// Checks every field and builds the integrators' form, without land. A
    /// scenario that references a NetCDF file is refused here: use
    /// [`Scenario::prepare_with`].
    pub fn prepare(&self) -> Result<Prepared, ScenarioError> {
        self.prepare_inner(Some(&Resources::default()))
    }

    /// Checks every field and builds the integrators' form with `resources`:
    /// the grids loaded for the scenario's NetCDF references (by `clpt_ocean`,
    /// in the CLI or the app), and land — with land (and an `origin`), the
    /// start, goal and transect end must be in the water.
    pub fn prepare_with(&self, resources: &Resources) -> Result<Prepared, ScenarioError> {
        self.prepare_inner(Some(resources))
    }

    /// The validation; `None` checks NetCDF references without their files (and no land).
    fn prepare_inner(&self, resources: Option<&Resources>) -> Result<Prepared, ScenarioError> {
        let speed = validate::SPEED.check(self.speed, "speed")?;
        let goal = check_coord(self.goal, "goal")?;
        let start = check_coord(self.start, "start")?;
        let d = validate::DURATION.check(self.duration_s, "duration_s")?;
        let dt = self.dt_s;
        if !(dt.is_finite() && dt > 0.0 && dt <= d) {
            return Err(ScenarioError::invalid(
                "dt_s",
                format!("must be in (0, duration_s = {d}] s, got {dt}"),
            ));
        }
        let steps = (d / dt - 1e-9).ceil();
        if steps > MAX_STEPS as f64 {
            return Err(ScenarioError::invalid(
                "dt_s",
                format!(
                    "duration_s / dt_s = {steps:.0} steps; at most {MAX_STEPS} are allowed (use dt_s ≥ {:.3} s)",
                    d / MAX_STEPS as f64
                ),
            ));
        }
        let ar = validate::ARRIVAL_RADIUS.check(self.arrival_radius_m, "arrival_radius_m")?;
        let r0 = (goal - start).norm();
        if r0 <= ar {
            return Err(ScenarioError::invalid(
                "start",
                format!("start is on the goal: it is {r0:.1} m from the goal, inside the arrival radius of {ar} m"),
            ));
        }
        let transect_end_m = match self.transect_end {
            None => None,
            Some(v) => {
                let end = check_coord(v, "transect_end")?;
                let len = (end - goal).norm();
                if len <= 2.0 * ar {
                    return Err(ScenarioError::invalid(
                        "transect_end",
                        format!(
                            "the transect must be longer than twice the arrival radius ({} m), got {len:.1} m",
                            2.0 * ar
                        ),
                    ));
                }
                Some(end)
            }
        };
        if let Some(o) = &self.origin {
            validate::ORIGIN_LAT.check(o.lat_deg, "origin.lat_deg")?;
            validate::ORIGIN_LON.check(o.lon_deg, "origin.lon_deg")?;
        }
        let surfacings = match (self.surfacing_period_s, &self.surfacing_times_s) {
            (None, None) => None,
            (Some(_), Some(_)) => {
                return Err(ScenarioError::invalid(
                    "surfacing_times_s",
                    "give either surfacing_period_s or surfacing_times_s, not both",
                ));
            }
            (Some(period), None) => {
                let ratio = period / dt;
                if !(period.is_finite() && period >= dt && period <= d) {
                    return Err(ScenarioError::invalid(
                        "surfacing_period_s",
                        format!("must be in [dt_s, duration_s] = [{dt}, {d}] s, got {period}"),
                    ));
                }
                if (ratio - ratio.round()).abs() > 1e-6 {
                    return Err(ScenarioError::invalid(
                        "surfacing_period_s",
                        format!("must be a multiple of dt_s = {dt} s, got {period} s ({ratio:.3} steps)"),
                    ));
                }
                Some(Surfacings::Every(ratio.round() as usize))
            }
            (None, Some(times)) => {
                let mut steps = vec![0usize];
                for (i, &t) in times.iter().enumerate() {
                    if !(t.is_finite() && (0.0..=d).contains(&t)) {
                        return Err(ScenarioError::invalid(
                            format!("surfacing_times_s[{i}]"),
                            format!("must be in [0, duration_s] = [0, {d}] s, got {t}"),
                        ));
                    }
                    let k = (t / dt).round() as usize;
                    if k < *steps.last().unwrap_or(&0) {
                        return Err(ScenarioError::invalid(
                            format!("surfacing_times_s[{i}]"),
                            format!("the times must increase, got {t} s after {} s", times[i - 1]),
                        ));
                    }
                    if Some(&k) != steps.last() {
                        steps.push(k);
                    }
                }
                Some(Surfacings::AtSteps(steps))
            }
        };
        if !self.real_steering.is_model() && surfacings.is_none() {
            return Err(ScenarioError::invalid(
                "real_steering",
                "previous_dive_current needs sampled control: set surfacing_period_s or surfacing_times_s (a glider measures its dive's current between two surfacings)",
            ));
        }
        let gps = validate::GPS_NOISE.check(self.gps_noise_m, "gps_noise_m")?;
        self.start_time_utc()?;
        let flow = self
            .model_flow
            .field_with("model_flow", d, resources.map(|r| &r.flows))?;
        let points = [("start", start), ("goal", goal)]
            .into_iter()
            .chain(transect_end_m.map(|e| ("transect_end", e)));
        for (field, p) in points {
            if flow.is_land(p) {
                return Err(ScenarioError::invalid(
                    field,
                    format!(
                        "[{:.0}, {:.0}] m is on land in the model flow's land mask; it must be in the water",
                        p.x, p.y
                    ),
                ));
            }
        }
        let bias = self
            .bias
            .field_with("bias", d, dt, &flow, resources.map(|r| &r.flows))?;
        let n = steps as usize;
        let mut times_s: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
        times_s.push(d);
        let coastline = resources
            .filter(|_| self.coastline)
            .and_then(|r| r.land.as_ref().map(|l| (r, l)));
        let land = match (coastline, self.origin) {
            (Some((resources, land)), Some(origin)) => {
                let mut pts = vec![("start", start), ("goal", goal)];
                pts.extend(transect_end_m.map(|e| ("transect_end", e)));
                let window = land_window(pts.iter().map(|(_, p)| *p), land_reach_m(d, speed));
                let local = resources.land_indexes.local(land, origin, window);
                for (field, p) in pts {
                    if local.contains(p) {
                        let (lat, lon) = origin.lat_lon_from_local(p);
                        return Err(ScenarioError::invalid(
                            field,
                            format!(
                                "[{:.0}, {:.0}] m = {} is on land (Natural Earth {} land); it must be in the water",
                                p.x,
                                p.y,
                                format_lat_lon(lat, lon),
                                land.scale_name()
                            ),
                        ));
                    }
                }
                Some(local)
            }
            _ => None,
        };
        Ok(Prepared {
            controller: StationKeeping::new(speed, goal),
            start_m: start,
            transect_end_m,
            flow,
            bias,
            times_s,
            arrival_radius_m: ar,
            surfacings,
            gps_noise_m: gps,
            gps_seed: self.gps_seed,
            real_steering: self.real_steering,
            land,
        })
    }
}

/// When the vehicles surface under sampled control, as steps of the run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Surfacings {
    /// At every this many steps, from step 0.
    Every(usize),
    /// At these steps: increasing, the first 0.
    AtSteps(Vec<usize>),
}

impl Surfacings {
    /// True when the vehicles surface at step `k`.
    pub fn at(&self, k: usize) -> bool {
        match self {
            Surfacings::Every(e) => k.is_multiple_of(*e),
            Surfacings::AtSteps(steps) => steps.binary_search(&k).is_ok(),
        }
    }

    /// The surfacing before step `k`, if any.
    pub fn previous(&self, k: usize) -> Option<usize> {
        match self {
            Surfacings::Every(e) => (k > 0).then(|| (k - 1) / e * e),
            Surfacings::AtSteps(steps) => steps[..steps.partition_point(|&s| s < k)].last().copied(),
        }
    }

    /// The surfacings at steps `0..=last`.
    pub fn through(&self, last: usize) -> Vec<usize> {
        match self {
            Surfacings::Every(e) => (0..=last).step_by(*e).collect(),
            Surfacings::AtSteps(steps) => steps.iter().copied().take_while(|&s| s <= last).collect(),
        }
    }

    /// The steps between surfacings when they are regular.
    pub fn every(&self) -> Option<usize> {
        match self {
            Surfacings::Every(e) => Some(*e),
            Surfacings::AtSteps(_) => None,
        }
    }
}

/// `33.6720° N, 78.9150° W`: a latitude/longitude for messages.
pub fn format_lat_lon(lat_deg: f64, lon_deg: f64) -> String {
    format!(
        "{:.4}° {}, {:.4}° {}",
        lat_deg.abs(),
        if lat_deg < 0.0 { 'S' } else { 'N' },
        lon_deg.abs(),
        if lon_deg < 0.0 { 'W' } else { 'E' }
    )
}
