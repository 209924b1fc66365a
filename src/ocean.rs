//! Real files in the model, no egui: ocean-model NetCDF files (kept by name,
//! inspected, and resolved into the gridded flows the engine runs on) and
//! glider deployments (their fixes compared with the run like a track, their
//! depth-averaged currents kept for the map). A scenario that references a
//! model file the user has not given yet waits, with a message naming it.

use crate::model::{Model, Source};
use clpt_engine::base::geom::GeoOrigin;
use clpt_engine::flows::flow::ModelFlow;
use clpt_engine::{Bias, NetcdfSource, Scenario, Vec2};
use std::sync::Arc;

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

/// True when the bytes begin like a NetCDF file (classic, 64-bit offset,
/// CDF-5, or NetCDF-4/HDF5).
pub fn looks_like_netcdf(bytes: &[u8]) -> bool {
    bytes.starts_with(b"CDF\x01")
        || bytes.starts_with(b"CDF\x02")
        || bytes.starts_with(b"CDF\x05")
        || bytes.starts_with(b"\x89HDF\r\n\x1a\n")
}

/// The key of the grids resolved for a scenario: what `clpt_ocean::resolve` depends on.
pub(crate) type FlowsKey = (Option<GeoOrigin>, u64, Vec<NetcdfSource>, Vec<[u64; 2]>);

pub(crate) fn flows_key(s: &Scenario) -> FlowsKey {
    let mut pts = vec![s.start, s.goal];
    pts.extend(s.transect_end);
    (
        s.origin,
        s.duration_s.to_bits(),
        netcdf_sources(s),
        pts.iter().map(|p| [p[0].to_bits(), p[1].to_bits()]).collect(),
    )
}

impl Model {
    /// Makes sure the model grids a candidate scenario references are
    /// resolved (projected about its origin, over its region and time). The
    /// grids are reused while the scenario's origin, duration, sources and
    /// points stay the same; a missing file is an error naming it.
    pub(crate) fn resolve_flows(&mut self, candidate: &Scenario) -> Result<(), String> {
        let sources = netcdf_sources(candidate);
        if sources.is_empty() {
            return Ok(());
        }
        let key = flows_key(candidate);
        if self.flows_key.as_ref() == Some(&key) {
            return Ok(());
        }
        let files = &self.files;
        let resolved = clpt_ocean::resolve(candidate, &mut |path: &str| {
            files.get(path).map(|b| b.to_vec()).ok_or_else(|| {
                format!("the ocean-model file {path:?} is not open: open it (Open file… or drop it on the window)")
            })
        })
        .map_err(|e| e.to_string())?;
        self.resources.flows = resolved.flows;
        self.flows_key = Some(key);
        Ok(())
    }

    /// The flow error at the glider opened, against the scenario's `F_M` (as
    /// prepared: a model file's layer over the scenario's region and times).
    pub fn glider_flow_error(&self) -> Option<GliderFlowError> {
        let g = self.glider.as_ref()?;
        let flow = &self.prepared().flow;
        let mut samples = Vec::with_capacity(g.currents.len());
        for &(t_s, place_m, dac) in &g.currents {
            if let Ok(model) = flow.velocity_where_known(place_m, t_s) {
                samples.push((t_s, dac - model));
            }
        }
        let n = samples.len() as f64;
        let mean_m_s = (n > 0.0).then(|| samples.iter().map(|s| s.1).sum::<Vec2>() / n);
        let rms_m_s = (n > 0.0).then(|| (samples.iter().map(|s| s.1.norm_squared()).sum::<f64>() / n).sqrt());
        Some(GliderFlowError {
            skipped: g.currents.len() - samples.len(),
            samples,
            mean_m_s,
            rms_m_s,
        })
    }

    /// Starts the run at the glider's fix `k` (of all its fixes, by time):
    /// the start there, `t = 0` its time (the model file's too), the
    /// deployment compared again from then on.
    pub(crate) fn start_at_glider_fix(&mut self, k: usize) {
        let files = self.glider_files.clone();
        let fix = clpt_glider::read_files(files.iter().map(|(n, b)| (n.as_str(), b.as_slice())))
            .map_err(|e| e.to_string())
            .and_then(|d| {
                let n = d.fixes.len();
                d.fixes
                    .get(k)
                    .copied()
                    .ok_or_else(|| format!("fix {}: the deployment has fixes 1 to {n}", k + 1))
            });
        let (fix, Some(origin)) = (fix, self.scenario().origin) else {
            self.messages.error = Some("a glider deployment needs a scenario with an origin".into());
            return;
        };
        let fix = match fix {
            Ok(f) => f,
            Err(e) => {
                self.messages.error = Some(e);
                return;
            }
        };
        let when = clpt_glider::times::iso8601_from_unix(fix.t_unix_s);
        let mut s = self.scenario().clone();
        let p = origin.local_from_lat_lon(fix.lat_deg, fix.lon_deg);
        s.start = [p.x, p.y];
        s.start_time = Some(when.clone());
        if let ModelFlow::Netcdf(src) = &mut s.model_flow {
            src.start_time = Some(when.clone());
        }
        if let Bias::Netcdf(src) = &mut s.bias {
            src.start_time = Some(when.clone());
        }
        if self.set_scenario(s)
            && let Err(e) = self.import_glider(&files)
        {
            self.messages.error = Some(e);
        }
    }

    /// The predictions at the glider's fixes, if computed for this run.
    pub fn fix_comparison(&self) -> Option<&Result<clpt_engine::studies::field_data::FixComparison, String>> {
        self.fix_comparison.as_ref()
    }

    /// Compares the run with the glider's fixes after its start: the observed
    /// error against the predictions from the flow error at the glider
    /// (`clpt_engine::field_data`).
    pub(crate) fn compare_at_fixes(&mut self) {
        let (Some(track), Some(fe)) = (self.track(), self.glider_flow_error()) else {
            self.messages.error = Some("no glider fixes and currents to compare with: open glider files".into());
            return;
        };
        let resources = self.resources.clone();
        let result =
            clpt_engine::studies::field_data::compare_at_fixes(self.scenario(), &resources, &track.fixes, &fe.samples)
                .map_err(|e| e.to_string())
                .and_then(|c| {
                    if c.fix_times_s.is_empty() {
                        Err("no glider fix after the run's start inside its duration".into())
                    } else {
                        Ok(c)
                    }
                });
        self.fix_comparison = Some(result);
    }

    /// Fits the harmonic analysis to the flow error at the glider; the fit is
    /// shown with the imported ones and can become the bias.
    pub(crate) fn fit_glider_flow_error(&mut self) {
        let Some(fe) = self.glider_flow_error() else {
            self.messages.error = Some("no flow error at the glider: open glider files with currents".into());
            return;
        };
        // Through the CSV reader: its checks (times strictly increasing, values finite) apply.
        let fitted = clpt_engine::estimation::harmonics::Series::from_csv(&fe.to_csv(), "the flow error at the glider")
            .map_err(|e| e.to_string())
            .and_then(|s| {
                let names = clpt_engine::estimation::harmonics::auto_constituents(s.record_length_s());
                clpt_engine::estimation::harmonics::fit(&s, &names).map_err(|e| e.to_string())
            });
        match fitted {
            Ok(fit) => {
                self.messages.notice = Some(format!(
                    "flow error at the glider: harmonic fit of {} samples ({:.1} h)",
                    fit.samples, fit.record_length_h
                ));
                self.set_imported_fit("flow error at the glider".into(), fit);
            }
            Err(e) => self.messages.error = Some(format!("flow error at the glider: {e}")),
        }
    }

    /// The sample files a waiting scenario needs that were not asked for
    /// yet; the app fetches them and imports them (each is asked for once).
    pub fn take_sample_requests(&mut self) -> Vec<String> {
        let wanted: Vec<String> = self
            .waiting_for()
            .into_iter()
            .filter(|n| SAMPLE_FILES.contains(&n.as_str()) && !self.samples_requested.contains(n))
            .collect();
        self.samples_requested.extend(wanted.iter().cloned());
        wanted
    }

    /// The missing model files of a scenario, if any.
    fn missing_files(&self, s: &Scenario) -> Vec<String> {
        netcdf_sources(s)
            .into_iter()
            .map(|src| src.path)
            .filter(|p| !self.files.contains_key(p))
            .collect()
    }

    /// Loads a scenario from a source — or, when it references model files
    /// not yet open, keeps it waiting for them with a notice naming them.
    pub(crate) fn load_or_wait(&mut self, source: Source, scenario: Scenario) -> bool {
        let missing = self.missing_files(&scenario);
        if missing.is_empty() {
            return self.load(source, scenario);
        }
        self.messages.notice = Some(format!(
            "This scenario needs the ocean-model file{} {}: open {} (Open file… or drop it on the window) and it loads.",
            if missing.len() > 1 { "s" } else { "" },
            missing.join(", "),
            if missing.len() > 1 { "them" } else { "it" },
        ));
        self.pending = Some((source, scenario));
        false
    }

    /// Imports an ocean-model file: keeps its bytes, inspects it, and loads a
    /// scenario that was waiting for it.
    pub(crate) fn import_ocean(&mut self, name: &str, bytes: &[u8]) -> Result<(), String> {
        let file = clpt_ocean::OceanFile::from_bytes(bytes).map_err(|e| format!("{name}: {e}"))?;
        let inspection = file.inspect().map_err(|e| format!("{name}: {e}"))?;
        let g = &inspection.grid;
        self.messages.notice = Some(format!(
            "{name}: {} {} × {} grid, {} times{}; choose its layer and press \"Use as the model flow\"",
            g.kind.describe(),
            g.nx,
            g.ny,
            inspection.times.count,
            inspection
                .times
                .first
                .as_ref()
                .map_or(String::new(), |t| format!(" from {t}")),
        ));
        self.files.insert(name.to_string(), Arc::new(bytes.to_vec()));
        self.flows_key = None;
        self.ocean = Some(OceanModelFile {
            name: name.to_string(),
            inspection,
        });
        if let Some((source, scenario)) = self.pending.take() {
            // Another file may still be missing: it then waits again.
            if self.load_or_wait(source, scenario) {
                self.messages.notice = Some(format!("{name} opened; the scenario that needed it is shown."));
            }
        }
        Ok(())
    }

    /// Makes the open ocean-model file the scenario's model flow: the origin
    /// at the middle of its grid, the start and goal in its water about 15 km
    /// apart, the run within its times; the bias is kept.
    pub(crate) fn use_ocean_model(
        &mut self,
        layer: &str,
        start_time: Option<String>,
        velocity: Option<(String, String)>,
    ) -> bool {
        let Some(ocean) = &self.ocean else {
            self.messages.error = Some("no ocean-model file is open".into());
            return false;
        };
        let name = ocean.name.clone();
        let placed = self
            .files
            .get(&name)
            .ok_or_else(|| format!("{name} is no longer open"))
            .and_then(|bytes| {
                place_in_water(
                    bytes,
                    layer,
                    start_time.as_deref(),
                    velocity.as_ref(),
                    &ocean.inspection,
                )
            });
        let placement = match placed {
            Ok(p) => p,
            Err(e) => {
                self.messages.error = Some(format!("{name}: {e}"));
                return false;
            }
        };
        let mut s = self.scenario().clone();
        s.name = Some(format!("Model flow from {name}"));
        s.description = Some(format!(
            "The model flow F_M is the {layer} layer of {name}; the bias f is added to it for the real glider."
        ));
        s.origin = Some(placement.origin);
        s.start = placement.start_m;
        s.goal = placement.goal_m;
        s.transect_end = None;
        s.duration_s = s.duration_s.min(placement.span_s).max(s.dt_s);
        s.model_flow = ModelFlow::Netcdf(NetcdfSource {
            path: name.clone(),
            layer: layer.to_string(),
            u: velocity.as_ref().map(|p| p.0.clone()),
            v: velocity.map(|p| p.1),
            start_time,
            outside: clpt_engine::flows::flow::OutsidePolicy::Error,
        });
        self.load(Source::File { name }, s)
    }

    /// Imports glider files as a deployment: its fixes become the track
    /// compared with the run (times from the scenario's `start_time`, or the
    /// first fix), its currents are kept for the map.
    pub(crate) fn import_glider(&mut self, files: &[(String, Vec<u8>)]) -> Result<(), String> {
        let origin = self
            .scenario()
            .origin
            .ok_or("a glider deployment (latitude/longitude) needs a scenario with an origin")?;
        let deployment = clpt_glider::read_files(files.iter().map(|(n, b)| (n.as_str(), b.as_slice())))
            .map_err(|e| e.to_string())?;
        let first = deployment
            .fixes
            .first()
            .ok_or("the deployment has no surfacing fixes")?;
        let t0 = match self.scenario().start_time_utc() {
            Ok(Some(t)) => t.unix_timestamp_nanos() as f64 * 1e-9,
            _ => first.t_unix_s,
        };
        let fixes = deployment
            .fixes
            .iter()
            .filter(|f| f.t_unix_s >= t0)
            .map(|f| clpt_engine::estimation::track::TrackFix {
                t_s: f.t_unix_s - t0,
                position_m: origin.local_from_lat_lon(f.lat_deg, f.lon_deg),
            })
            .collect::<Vec<_>>();
        let currents = deployment
            .currents
            .iter()
            .map(|c| {
                (
                    c.t_unix_s - t0,
                    origin.local_from_lat_lon(c.lat_deg, c.lon_deg),
                    Vec2::new(c.u_m_s, c.v_m_s),
                )
            })
            .collect();
        let names: Vec<String> = files.iter().map(|(n, _)| n.clone()).collect();
        let cmp = &self.set_track(fixes).comparison;
        self.messages.notice = Some(format!(
            "{}: {} fixes compared with the prediction ({} outside the run), {} depth-averaged currents{}",
            names.join(", "),
            cmp.fixes.len(),
            cmp.outside,
            deployment.currents.len(),
            if deployment.warnings.is_empty() {
                String::new()
            } else {
                format!("; {} warnings", deployment.warnings.len())
            }
        ));
        self.glider = Some(GliderDeployment {
            names,
            t0_unix_s: t0,
            currents,
            fix_times_unix_s: deployment.fixes.iter().map(|f| f.t_unix_s).collect(),
            warnings: deployment.warnings,
        });
        Ok(())
    }
}

/// Where a scenario on a model file goes: its origin, a start and goal in
/// the water, and the span of the file's times.
struct Placement {
    origin: GeoOrigin,
    start_m: [f64; 2],
    goal_m: [f64; 2],
    span_s: f64,
}

/// The middle of the file's grid as the origin, and water points near it
/// (sampled from the layer at the run's first time) for the start and the goal.
fn place_in_water(
    bytes: &[u8],
    layer: &str,
    start_time: Option<&str>,
    velocity: Option<&(String, String)>,
    inspection: &clpt_ocean::Inspection,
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
    let water = |p: Vec2| {
        let (lat, lon) = origin.lat_lon_from_local(p);
        field.velocity(t0, lat, lon).is_some()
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
    let water_points: Vec<Vec2> = candidates.filter(|&p| water(p)).collect();
    let goal = *water_points
        .first()
        .ok_or("no water found in the grid at the start time")?;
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
        .ok_or("no second water point found in the grid for the start")?;
    Ok(Placement {
        origin,
        start_m: [start.x, start.y],
        goal_m: [goal.x, goal.y],
        span_s,
    })
}
