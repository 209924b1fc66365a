//! Real files in the model: ocean-model NetCDF files kept by name and
//! resolved into the grids the engine runs on, glider deployments compared
//! with the run, and a scenario that waits for the files it names.

use super::{Model, Source};
use crate::state::ocean::{
    GliderDeployment, GliderFlowError, OceanModelFile, SAMPLE_FILES, flows_key, netcdf_sources, place_in_water,
};
use clpt_engine::flows::flow::ModelFlow;
use clpt_engine::{Bias, NetcdfSource, Scenario, Vec2};
use std::sync::Arc;

impl Model {
    /// Makes sure the model grids a candidate scenario references are
    /// resolved (projected about its origin, over its load window and time).
    /// The grids are reused while the scenario's origin, duration, sources and
    /// load window ([`clpt_ocean::load_window_m`]) stay the same, so a drag
    /// inside the window reads nothing; a missing file is an error naming it.
    pub(crate) fn resolve_flows(&mut self, candidate: &Scenario) -> Result<(), String> {
        let sources = netcdf_sources(candidate);
        if sources.is_empty() {
            return Ok(());
        }
        let key = flows_key(candidate);
        if self.flows_key.as_ref() == Some(&key) {
            return Ok(());
        }
        self.stage_runs.resolves += 1;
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
        let fix = clpt_glider::read_files_with(
            files.iter().map(|(n, b)| (n.as_str(), b.as_slice())),
            &self.sensor_caches,
        )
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
        if let Some(why) = track.comparison.not_this_run {
            self.fix_comparison = Some(Err(format!(
                "the glider's fixes are not this run's: {why}; Start the run here (at a fix) puts the run on the glider"
            )));
            return;
        }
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
        let coast = self.resources.land.clone();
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
                    coast.as_deref(),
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
        let deployment = clpt_glider::read_files_with(
            files.iter().map(|(n, b)| (n.as_str(), b.as_slice())),
            &self.sensor_caches,
        )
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
            "{}: {}; {} depth-averaged currents{}",
            names.join(", "),
            super::track_summary(cmp),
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
