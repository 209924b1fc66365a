//! The scenario file: the contract between the CLI, the app and the user
//! (JSON, SI units, local east/north metres). Parsing names the offending JSON
//! path; validation names the field and its allowed range.

use crate::bias::{Bias, BiasField};
use crate::controller::StationKeeping;
use crate::error::ScenarioError;
use crate::flow::{ModelFlow, ModelFlowField};
use crate::geom::{GeoOrigin, Vec2};
use crate::resources::Resources;
use crate::tide::check_finite_vec;
use serde::{Deserialize, Serialize};

/// Default arrival radius, m: inside it a vehicle holds station at the goal.
pub const DEFAULT_ARRIVAL_RADIUS_M: f64 = 100.0;
/// Largest number of integration steps a scenario may ask for.
pub const MAX_STEPS: usize = 2_000_000;
/// Largest duration, s (60 days).
pub const MAX_DURATION_S: f64 = 60.0 * 86_400.0;
/// Largest |coordinate| of the start and the goal, m.
pub const MAX_COORD_M: f64 = 1.0e7;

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
    /// Standard deviation of each component of a GPS fix, m (sampled control).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub gps_noise_m: f64,
    /// Seed of the GPS noise.
    #[serde(default = "default_gps_seed", skip_serializing_if = "is_default_gps_seed")]
    pub gps_seed: u64,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

fn default_gps_seed() -> u64 {
    1
}

fn is_default_gps_seed(v: &u64) -> bool {
    *v == 1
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
    /// Sampled control: steps between surfacings (`None`: continuous control).
    pub surfacing_every_steps: Option<usize>,
    /// GPS noise per component, m.
    pub gps_noise_m: f64,
    /// Seed of the GPS noise.
    pub gps_seed: u64,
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

    /// Pretty JSON of the scenario (the same form [`Scenario::from_json`] reads).
    pub fn to_json_pretty(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }

    /// Checks every field and builds the integrators' form. A scenario that
    /// references a NetCDF file is refused here: use [`Scenario::prepare_with`].
    pub fn prepare(&self) -> Result<Prepared, ScenarioError> {
        self.prepare_inner(Some(&Resources::default()))
    }

    /// As [`Scenario::prepare`], with the grids loaded for the scenario's
    /// NetCDF references (by `clpt_ocean`, in the CLI or the app).
    pub fn prepare_with(&self, resources: &Resources) -> Result<Prepared, ScenarioError> {
        self.prepare_inner(Some(resources))
    }

    /// The validation; `None` checks NetCDF references without their files.
    fn prepare_inner(&self, resources: Option<&Resources>) -> Result<Prepared, ScenarioError> {
        let speed = self.speed;
        if !(speed.is_finite() && speed > 0.0 && speed <= 10.0) {
            return Err(ScenarioError::invalid(
                "speed",
                format!("through-water speed must be in (0, 10] m/s, got {speed}"),
            ));
        }
        let goal = check_coord(self.goal, "goal")?;
        let start = check_coord(self.start, "start")?;
        let d = self.duration_s;
        if !(d.is_finite() && d > 0.0 && d <= MAX_DURATION_S) {
            return Err(ScenarioError::invalid(
                "duration_s",
                format!("must be in (0, {MAX_DURATION_S}] s (60 days), got {d}"),
            ));
        }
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
        let ar = self.arrival_radius_m;
        if !(ar.is_finite() && ar > 0.0 && ar <= 1.0e5) {
            return Err(ScenarioError::invalid(
                "arrival_radius_m",
                format!("must be in (0, 100000] m, got {ar}"),
            ));
        }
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
            if !(o.lat_deg.is_finite() && o.lat_deg.abs() <= 85.0) {
                return Err(ScenarioError::invalid(
                    "origin.lat_deg",
                    format!("must be in [-85, 85] degrees, got {}", o.lat_deg),
                ));
            }
            if !(o.lon_deg.is_finite() && o.lon_deg.abs() <= 180.0) {
                return Err(ScenarioError::invalid(
                    "origin.lon_deg",
                    format!("must be in [-180, 180] degrees, got {}", o.lon_deg),
                ));
            }
        }
        let surfacing_every_steps = match self.surfacing_period_s {
            None => None,
            Some(period) => {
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
                Some(ratio.round() as usize)
            }
        };
        let gps = self.gps_noise_m;
        if !(gps.is_finite() && (0.0..=10_000.0).contains(&gps)) {
            return Err(ScenarioError::invalid(
                "gps_noise_m",
                format!("must be in [0, 10000] m, got {gps}"),
            ));
        }
        let flow = self.model_flow.field_with("model_flow", d, resources)?;
        let bias = self.bias.field_with("bias", d, dt, &flow, resources)?;
        let n = steps as usize;
        let mut times_s: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
        times_s.push(d);
        Ok(Prepared {
            controller: StationKeeping::new(speed, goal),
            start_m: start,
            transect_end_m,
            flow,
            bias,
            times_s,
            arrival_radius_m: ar,
            surfacing_every_steps,
            gps_noise_m: gps,
            gps_seed: self.gps_seed,
        })
    }
}

fn check_coord(v: [f64; 2], field: &str) -> Result<Vec2, ScenarioError> {
    let p = check_finite_vec(v, field)?;
    if p.x.abs() > MAX_COORD_M || p.y.abs() > MAX_COORD_M {
        return Err(ScenarioError::invalid(
            field,
            format!("coordinates must be within ±{MAX_COORD_M} m, got [{}, {}]", p.x, p.y),
        ));
    }
    Ok(p)
}
