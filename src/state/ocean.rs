//! Real files in the model, no egui: ocean-model NetCDF files (kept by name,
//! inspected, and resolved into the gridded flows the engine runs on) and
//! glider deployments (their fixes compared with the run like a track, their
//! depth-averaged currents kept for the map). A scenario that references a
//! model file the user has not given yet waits, with a message naming it.

use clpt_engine::base::geom::GeoOrigin;
use clpt_engine::flows::flow::ModelFlow;
use clpt_engine::{Bias, NetcdfSource, Scenario, Vec2};

/// The sample model files the app carries beside it (`assets/samples/`,
/// never inside the wasm): a scenario that needs one by this name gets it
/// without the user.
pub const SAMPLE_FILES: [&str; 1] = ["cmems-like-uovo.nc"];

/// An ocean-model file the user opened, and what it holds.
#[derive(Debug, Clone)]
pub struct OceanModelFile {
    /// Its name (what a scenario's `path` refers to).
    pub name: String,
    /// What was found in it.
    pub inspection: clpt_ocean::Inspection,
}

/// A glider deployment the user opened: its fixes (compared with the run as
/// a track) and its depth-averaged currents, in the scenario's frame.
#[derive(Debug, Clone)]
pub struct GliderDeployment {
    /// The files' names.
    pub names: Vec<String>,
    /// Seconds since 1970 of the run's `t = 0` used for the fixes' times.
    pub t0_unix_s: f64,
    /// Depth-averaged currents: time from `t0` (s), place (m) and velocity (m/s).
    pub currents: Vec<(f64, Vec2, Vec2)>,
    /// The times of all its fixes (before `t0` too), s since 1970.
    pub fix_times_unix_s: Vec<f64>,
    /// What the readers skipped or resolved.
    pub warnings: Vec<String>,
    /// The currents as read (latitude/longitude, s since 1970), where a
    /// model file's flow is read for the flow error.
    pub currents_read: Vec<clpt_glider::Current>,
}

/// The run made from a deployment: the fix it starts at, and where its goal,
/// speed and surfacings come from. It is the run's while the scenario keeps
/// its origin and start time.
#[derive(Debug, Clone, PartialEq)]
pub struct DeploymentRunInfo {
    /// The start fix (its position is the origin).
    pub origin: GeoOrigin,
    /// Its time, the run's `t = 0` (ISO 8601).
    pub start_time: String,
    /// Its index among the deployment's fixes, and how many there are.
    pub start_fix: usize,
    /// See `start_fix`.
    pub fixes: usize,
    /// Where the goal comes from (`None`: not set — the files do not say).
    pub goal_from: Option<String>,
    /// Where the speed comes from.
    pub speed_from: String,
    /// The glider's surfacings the run surfaces at (after the start).
    pub surfacings: usize,
    /// The run's length, s (to the last fix, within the model file's times).
    pub window_s: f64,
    /// Waypoint switches inside the window, one line each.
    pub warnings: Vec<String>,
}

/// The flow error at the glider against the scenario's `F_M`: each
/// depth-averaged current minus `F_M` where and when it is referred to.
#[derive(Debug, Clone, PartialEq)]
pub struct GliderFlowError {
    /// Time from the run's t = 0 (s) and the flow error `DAC − F_M` (m/s), by time.
    pub samples: Vec<(f64, Vec2)>,
    /// Currents where `F_M` has no value (its land, outside its grid or times).
    pub skipped: usize,
    /// The mean flow error, m/s (`None` without samples).
    pub mean_m_s: Option<Vec2>,
    /// The RMS of |f|, m/s (`None` without samples).
    pub rms_m_s: Option<f64>,
}

impl GliderFlowError {
    /// The flow error of `samples` (time from `t = 0`, s; `DAC − F_M`, m/s)
    /// out of `currents` currents (the others where `F_M` has no value).
    pub fn from_samples(samples: Vec<(f64, Vec2)>, currents: usize) -> Self {
        let n = samples.len() as f64;
        let mean_m_s = (n > 0.0).then(|| samples.iter().map(|s| s.1).sum::<Vec2>() / n);
        let rms_m_s = (n > 0.0).then(|| (samples.iter().map(|s| s.1.norm_squared()).sum::<f64>() / n).sqrt());
        Self {
            skipped: currents.saturating_sub(samples.len()),
            samples,
            mean_m_s,
            rms_m_s,
        }
    }

    /// The flow-error CSV `t_s,u,v` (t_s from the run's t = 0), as the harmonic analysis reads it.
    pub fn to_csv(&self) -> String {
        let mut out = String::from("t_s,u,v\n");
        for (t, f) in &self.samples {
            out += &format!("{t},{},{}\n", f.x, f.y);
        }
        out
    }
}

/// The NetCDF sources a scenario references (model flow, bias).
pub fn netcdf_sources(s: &Scenario) -> Vec<NetcdfSource> {
    let mut out = Vec::new();
    if let ModelFlow::Netcdf(src) = &s.model_flow {
        out.push(src.clone());
    }
    if let Bias::Netcdf(src) = &s.bias {
        out.push(src.clone());
    }
    out
}

/// The key of the grids resolved for a scenario: what `clpt_ocean::resolve`
/// depends on — the origin, the duration, the sources, and the window the
/// grids are loaded over ([`clpt_ocean::load_window_m`], which stays the same
/// while the start or the goal moves inside it).
pub(crate) type FlowsKey = (Option<GeoOrigin>, u64, Vec<NetcdfSource>, [u64; 4]);

pub(crate) fn flows_key(s: &Scenario) -> FlowsKey {
    (
        s.origin,
        s.duration_s.to_bits(),
        netcdf_sources(s),
        clpt_ocean::load_window_m(s).map(f64::to_bits),
    )
}

/// Where a scenario on a model file goes: its origin, a start and goal in
/// the water, and the span of the file's times.
pub(crate) struct Placement {
    pub(crate) origin: GeoOrigin,
    pub(crate) start_m: [f64; 2],
    pub(crate) goal_m: [f64; 2],
    pub(crate) span_s: f64,
}

/// The middle of the file's grid as the origin, and water points near it for
/// the start and the goal: water in the layer at the run's first time (the
/// model's own land mask) and, with `coast`, off the coastline too — the two
/// sources of land compose, so the scenario placed is one the engine accepts.
pub(crate) fn place_in_water(
    bytes: &[u8],
    layer: &str,
    start_time: Option<&str>,
    velocity: Option<&(String, String)>,
    inspection: &clpt_ocean::Inspection,
    coast: Option<&clpt_engine::land::Land>,
) -> Result<Placement, String> {
    let times = &inspection.times;
    let t0 = match start_time {
        Some(t) => clpt_ocean::cftime::parse_iso8601(t)?,
        None => times.first_unix_s.unwrap_or(0.0),
    };
    let file = clpt_ocean::OceanFile::from_bytes(bytes).map_err(|e| e.to_string())?;
    let layer_parsed: clpt_ocean::Layer = layer.parse().map_err(|e: clpt_ocean::OceanError| e.to_string())?;
    // Water is looked for at the start time only: the times around it are read, not the whole file.
    let field = file
        .load(&clpt_ocean::LoadOptions {
            layer: layer_parsed,
            u: velocity.map(|p| p.0.clone()),
            v: velocity.map(|p| p.1.clone()),
            region: None,
            time_window_unix_s: Some((t0, t0)),
        })
        .map_err(|e| e.to_string())?;
    let span_s = match (times.steady, times.last_unix_s) {
        (false, Some(last)) => last - t0,
        _ => clpt_engine::base::validate::MAX_DURATION_S,
    };
    if span_s <= 0.0 {
        return Err(format!(
            "the start time is at or after the file's last time ({:?})",
            times.last
        ));
    }
    let g = &inspection.grid;
    let origin = GeoOrigin {
        lat_deg: 0.5 * (g.lat_min_deg + g.lat_max_deg),
        lon_deg: 0.5 * (g.lon_min_deg + g.lon_max_deg),
    };
    // Water points on rings around the middle, nearest first.
    // Water by the model's own mask (a velocity there) and, when the coastline is loaded, by it too.
    let in_mask = |p: Vec2| {
        let (lat, lon) = origin.lat_lon_from_local(p);
        field.velocity(t0, lat, lon).is_some()
    };
    let off_coast = |p: Vec2| {
        coast.is_none_or(|land| {
            let (lat, lon) = origin.lat_lon_from_local(p);
            !land.contains_lat_lon(lat, lon)
        })
    };
    let half_x = (g.lon_max_deg - g.lon_min_deg).to_radians()
        * clpt_engine::base::geom::EARTH_RADIUS_M
        * origin.lat_deg.to_radians().cos()
        / 2.0;
    let half_y = (g.lat_max_deg - g.lat_min_deg).to_radians() * clpt_engine::base::geom::EARTH_RADIUS_M / 2.0;
    let reach = half_x.min(half_y);
    let candidates = (0..=40).flat_map(|ring| {
        let r = reach * 0.9 * f64::from(ring) / 40.0;
        (0..16).map(move |k| {
            let a = std::f64::consts::TAU * f64::from(k) / 16.0;
            Vec2::new(r * a.cos(), r * a.sin())
        })
    });
    let candidates: Vec<Vec2> = candidates.collect();
    let mask_water: Vec<Vec2> = candidates.iter().copied().filter(|&p| in_mask(p)).collect();
    let water_points: Vec<Vec2> = mask_water.iter().copied().filter(|&p| off_coast(p)).collect();
    let coast_name = coast.map_or(String::new(), |l| format!("Natural Earth {} coastline", l.scale_name()));
    let goal = match (water_points.first(), mask_water.len()) {
        (Some(&p), _) => p,
        (None, 0) => return Err("no water found in the grid at the start time".into()),
        (None, n) => {
            return Err(format!(
                "no water found for the goal by both sources: the model's land mask has water at {n} of the {} \
                 points tried about the grid's middle, and the {coast_name} puts every one of them on land; \
                 tick \"land from the model's mask alone\" to leave the coastline out",
                candidates.len()
            ));
        }
    };
    let apart = 15_000.0_f64.min(reach);
    let start = water_points
        .iter()
        .copied()
        .filter(|p| (p - goal).norm() >= 0.5 * apart)
        .min_by(|a, b| {
            ((a - goal).norm() - apart)
                .abs()
                .total_cmp(&((b - goal).norm() - apart).abs())
        })
        .ok_or_else(|| {
            if coast.is_some() {
                format!(
                    "no second point found for the start that is water by both the model's land mask and the {coast_name}; \
                     tick \"land from the model's mask alone\" to leave the coastline out"
                )
            } else {
                "no second water point found in the grid for the start".to_string()
            }
        })?;
    Ok(Placement {
        origin,
        start_m: [start.x, start.y],
        goal_m: [goal.x, goal.y],
        span_s,
    })
}
