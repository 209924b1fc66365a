//! Real files in the model: ocean-model NetCDF files kept by name and
//! resolved into the grids the engine runs on, glider deployments compared
//! with the run, and a scenario that waits for the files it names.

use super::{Model, Source};
use crate::state::ocean::{
    DeploymentRunInfo, GliderDeployment, GliderFlowError, OceanModelFile, SAMPLE_FILES, flows_key, netcdf_sources,
    place_in_water,
};
use clpt_engine::flows::flow::ModelFlow;
use clpt_engine::{NetcdfSource, Scenario, Vec2};
use std::sync::Arc;

/// A deployment's run lasts at least this long, s (a start at its last fix still runs).
const MIN_DEPLOYMENT_WINDOW_S: f64 = 3600.0;
/// … and at most this long, s (what `clpt field --glider --hours` allows).
const MAX_DEPLOYMENT_WINDOW_S: f64 = 30.0 * 86_400.0;

/// What a deployment's run is, for the scenario's description.
fn deployment_description(d: &DeploymentRunInfo, speed_m_s: f64) -> String {
    format!(
        "The run starts at the glider's fix {} of {}, at {}, and steers at {speed_m_s:.3} m/s to {}; it surfaces when the glider did ({} surfacings in {:.1} h).",
        d.start_fix + 1,
        d.fixes,
        d.start_time,
        match &d.goal_from {
            Some(from) => format!("the goal {from}"),
            None => "a goal not set yet (the files do not say where the glider was going)".to_string(),
        },
        d.surfacings,
        d.window_s / 3600.0
    )
}

/// What an edit changed of the run a deployment's description describes
/// (`now` the scenario it was written for, `next` the edited one), one clause
/// each; empty when the description still holds.
fn deployment_edits(d: &DeploymentRunInfo, now: &Scenario, next: &Scenario) -> Vec<String> {
    let mut edits = Vec::new();
    if next.origin != Some(d.origin) || next.start_time.as_deref() != Some(d.start_time.as_str()) {
        edits.push("its place and time moved".to_string());
    } else if next.start != [0.0, 0.0] {
        edits.push("the start moved off the fix".to_string());
    }
    if next.speed != now.speed {
        edits.push(format!("the speed is {:.3} m/s", next.speed));
    }
    if next.duration_s != now.duration_s {
        edits.push(format!("the run lasts {:.1} h", next.duration_s / 3600.0));
    }
    if next.surfacing_times_s != now.surfacing_times_s || next.surfacing_period_s != now.surfacing_period_s {
        edits.push("it surfaces at other times".to_string());
    }
    edits
}

impl Model {
    /// The open glider files read as one deployment (as
    /// `clpt_glider::read_files_with` reads them), from their decoded forms.
    pub(crate) fn read_deployment(&self) -> Result<clpt_glider::Deployment, String> {
        clpt_glider::merge_decoded(self.deployment.glider_files.clone(), Vec::new()).map_err(|e| e.to_string())
    }

    /// Keeps a deployment's description true: when an edit changes what it
    /// says of the run (its start, speed, length or surfacings), the edited
    /// scenario says it was made from that run and what was changed.
    pub(crate) fn keep_deployment_description_true(&self, next: &mut Scenario) {
        let (Some(d), now) = (self.deployment.deployment_run.as_ref(), self.scenario()) else {
            return;
        };
        if next.description != now.description
            || now.description.as_deref() != Some(&deployment_description(d, now.speed))
        {
            return;
        }
        let edits = deployment_edits(d, now, next);
        if !edits.is_empty() {
            next.description = Some(format!(
                "Made from the glider's run from its fix {} of {} at {}, then edited, so it is no longer that run \
                 (the first edit: {}).",
                d.start_fix + 1,
                d.fixes,
                d.start_time,
                edits.join(", ")
            ));
        }
    }
}

/// A model file's layer at each point `(t_unix_s, lat_deg, lon_deg)` (`None`
/// where it has no value), read over the points' box and times only.
fn velocities_at(
    bytes: &[u8],
    src: &NetcdfSource,
    points: &[(f64, f64, f64)],
) -> Result<Vec<Option<(f64, f64)>>, String> {
    let layer: clpt_ocean::Layer = src.layer.parse().map_err(|e: clpt_ocean::OceanError| e.to_string())?;
    clpt_ocean::OceanFile::from_bytes(bytes)
        .and_then(|f| f.velocities_at(layer, src.u.clone(), src.v.clone(), points))
        .map_err(|e| format!("{}: {e}", src.path))
}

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
        if self.inputs.flows_key.as_ref() == Some(&key) {
            return Ok(());
        }
        self.stage_runs.resolves += 1;
        let files = &self.inputs.files;
        let resolved = clpt_ocean::resolve(candidate, &mut |path: &str| {
            files.get(path).map(|b| b.to_vec()).ok_or_else(|| {
                format!("the ocean-model file {path:?} is not open: open it (Open file… or drop it on the window)")
            })
        })
        .map_err(|e| e.to_string())?;
        self.inputs.resources.flows = resolved.flows;
        self.inputs.flows_key = Some(key);
        Ok(())
    }

    /// The flow error at the glider opened, against the scenario's `F_M`:
    /// a model file's layer read at each current's place and time (the whole
    /// file, before the run's start too: the harmonic forecast's record), or
    /// the prepared flow.
    pub fn glider_flow_error(&self) -> Option<GliderFlowError> {
        let g = self.deployment.glider.as_ref()?;
        if let Some((key, fe)) = &self.deployment.glider_fe_from_file
            && Some(key) == self.glider_fe_key().as_ref()
        {
            return Some(fe.clone());
        }
        let flow = &self.prepared().flow;
        let samples = g
            .currents
            .iter()
            .filter_map(|&(t_s, place_m, dac)| flow.velocity_where_known(place_m, t_s).ok().map(|m| (t_s, dac - m)))
            .collect();
        Some(GliderFlowError::from_samples(samples, g.currents.len()))
    }

    /// What the flow error from a model file is read for: the file, its layer
    /// and variables, the deployment's files and its `t = 0`.
    fn glider_fe_key(&self) -> Option<String> {
        let (ModelFlow::Netcdf(src), Some(g)) = (&self.scenario().model_flow, &self.deployment.glider) else {
            return None;
        };
        Some(format!(
            "{}|{}|{:?}|{:?}|{:?}|{}",
            src.path, src.layer, src.u, src.v, g.names, g.t0_unix_s
        ))
    }

    /// Reads the flow error at the glider from the model file again when what
    /// it is read for changed (a drag changes none of it: nothing is read).
    pub(crate) fn refresh_glider_flow_error(&mut self) {
        let Some(key) = self.glider_fe_key() else {
            self.deployment.glider_fe_from_file = None;
            return;
        };
        if self
            .deployment
            .glider_fe_from_file
            .as_ref()
            .is_some_and(|(k, _)| *k == key)
        {
            return;
        }
        let (ModelFlow::Netcdf(src), Some(g)) = (&self.scenario().model_flow, &self.deployment.glider) else {
            return;
        };
        let read = self
            .inputs
            .files
            .get(&src.path)
            .ok_or_else(|| format!("{} is not open", src.path))
            .and_then(|bytes| {
                let points: Vec<(f64, f64, f64)> = g
                    .currents_read
                    .iter()
                    .map(|c| (c.t_unix_s, c.lat_deg, c.lon_deg))
                    .collect();
                velocities_at(bytes, src, &points)
            });
        match read {
            Ok(values) => {
                let samples = g
                    .currents_read
                    .iter()
                    .zip(values)
                    .filter_map(|(c, m)| {
                        m.map(|(mu, mv)| (c.t_unix_s - g.t0_unix_s, Vec2::new(c.u_m_s - mu, c.v_m_s - mv)))
                    })
                    .collect();
                let fe = GliderFlowError::from_samples(samples, g.currents_read.len());
                self.deployment.glider_fe_from_file = Some((key, fe));
            }
            Err(e) => {
                self.deployment.glider_fe_from_file = None;
                self.messages.error = Some(format!("flow error at the glider: {e}"));
            }
        }
    }

    /// The run made from the open deployment, while it is the run's (the
    /// scenario keeps the origin, start time and start it was made with).
    pub fn deployment_run(&self) -> Option<&DeploymentRunInfo> {
        let s = self.scenario();
        self.deployment.deployment_run.as_ref().filter(|d| {
            s.origin == Some(d.origin)
                && s.start_time.as_deref() == Some(d.start_time.as_str())
                && s.start == [0.0, 0.0]
        })
    }

    /// Makes the run the open deployment's, from its fix `start_fix` (`None`:
    /// the first where the model has a value); the deployment is compared again.
    pub(crate) fn run_on_deployment(&mut self, start_fix: Option<usize>) -> Result<(), String> {
        let (s, info) = self.deployment_scenario(start_fix)?;
        let before = self.deployment.deployment_run.replace(info);
        if !self.set_scenario(s) {
            self.deployment.deployment_run = before;
            return Err(self
                .messages
                .error
                .take()
                .unwrap_or_else(|| "the deployment's run was refused".into()));
        }
        self.import_glider()
    }

    /// The scenario of the open deployment's run from fix `start_fix` (see
    /// [`Self::run_on_deployment`]): the origin and `t = 0` at the fix, the
    /// goal from the files' waypoint (or the one given), the speed from the
    /// dives, sampled control at the glider's surfacings, the run to its last
    /// fix within the model file's times; the flows and the bias kept.
    fn deployment_scenario(&self, start_fix: Option<usize>) -> Result<(Scenario, DeploymentRunInfo), String> {
        use clpt_glider::times::iso8601_from_unix;
        let d = self.read_deployment()?;
        let n = d.fixes.len();
        let last = d.fixes.last().ok_or("the deployment has no surfacing fixes")?.t_unix_s;
        let mut s = self.scenario().clone();
        let model_file = match &s.model_flow {
            ModelFlow::Netcdf(src) => Some((
                src.clone(),
                self.inputs
                    .files
                    .get(&src.path)
                    .ok_or_else(|| format!("{} is not open", src.path))?
                    .clone(),
            )),
            _ => None,
        };
        let k = match (start_fix, &model_file) {
            (Some(k), _) => k,
            (None, None) => 0,
            (None, Some((src, bytes))) => {
                let points: Vec<(f64, f64, f64)> = d.fixes.iter().map(|f| (f.t_unix_s, f.lat_deg, f.lon_deg)).collect();
                velocities_at(bytes, src, &points)?
                    .iter()
                    .position(Option::is_some)
                    .ok_or_else(|| {
                        format!(
                            "none of the deployment's {n} fixes is where {} has a value (its land, outside its grid or its times)",
                            src.path
                        )
                    })?
            }
        };
        let t0 = d
            .fixes
            .get(k)
            .ok_or_else(|| format!("fix {}: the deployment has fixes 1 to {n}", k + 1))?
            .t_unix_s;
        let mut window_s = (last - t0).max(MIN_DEPLOYMENT_WINDOW_S);
        if let Some((src, _)) = &model_file
            && let Some(end) = self
                .inputs
                .ocean
                .as_ref()
                .filter(|o| o.name == src.path)
                .and_then(|o| o.inspection.times.last_unix_s)
        {
            if end <= t0 {
                return Err(format!(
                    "{}'s times end at {}, before the start fix at {}",
                    src.path,
                    iso8601_from_unix(end),
                    iso8601_from_unix(t0)
                ));
            }
            window_s = window_s.min(end - t0);
        }
        window_s = window_s.min(MAX_DEPLOYMENT_WINDOW_S);
        let run = clpt_glider::run::DeploymentRun::new(&d, k, window_s, self.deployment.deployment_goal)?;
        let origin = run.origin();
        let when = iso8601_from_unix(t0);
        let local = |lat: f64, lon: f64| origin.local_from_lat_lon(lat, lon);
        let goal_m = match run.goal {
            Some(g) => local(g.lat_deg, g.lon_deg),
            // Not known: shown at the last fix of the window until the user sets it.
            None => d
                .fixes
                .iter()
                .rev()
                .find(|f| f.t_unix_s <= t0 + window_s)
                .map(|f| local(f.lat_deg, f.lon_deg))
                .filter(|g| g.norm() > 2.0 * clpt_engine::scenario::DEFAULT_ARRIVAL_RADIUS_M)
                .unwrap_or(Vec2::new(0.0, 5_000.0)),
        };
        let (speed, speed_from) = match run.dive_speed {
            Some(ds) if clpt_engine::base::validate::SPEED.contains(ds.speed_m_s) => (
                ds.speed_m_s,
                format!(
                    "the median over {} dives of |fix-to-fix velocity − depth-averaged current|",
                    ds.dives
                ),
            ),
            _ => (
                s.speed,
                "kept: no depth-averaged current lies between two fixes".to_string(),
            ),
        };
        let goal_from = match run.goal.map(|g| g.from) {
            Some(clpt_glider::run::GoalFrom::Given) => Some("given by you".to_string()),
            Some(_) => run.goal_from(),
            None => None,
        };
        let name = self
            .deployment
            .glider_files
            .first()
            .map_or("the glider files", |d| d.name());
        s.name = Some(format!("Deployment from {name}"));
        s.transect_end = None;
        s.speed = speed;
        // A glider steers against its last dive's current; a run that is already the deployment's keeps the user's choice.
        let steering = match self.deployment_run() {
            Some(_) => s.real_steering,
            None => clpt_engine::scenario::RealSteering::PreviousDiveCurrent,
        };
        run.place(&mut s, goal_m, steering);
        let info = DeploymentRunInfo {
            origin,
            start_time: when,
            start_fix: k,
            fixes: n,
            goal_from,
            speed_from,
            surfacings: run.surfacing_times_s.len(),
            window_s,
            warnings: run.switch_warnings(),
        };
        s.description = Some(deployment_description(&info, s.speed));
        Ok((s, info))
    }

    /// Sets the deployment's goal to where the user says the glider was going
    /// (latitude, longitude, degrees); the run steers there and is compared.
    pub(crate) fn set_deployment_goal(&mut self, lat_deg: f64, lon_deg: f64) -> Result<(), String> {
        if !((-90.0..=90.0).contains(&lat_deg) && (-180.0..=180.0).contains(&lon_deg)) {
            return Err(format!(
                "goal: latitude must be in [-90, 90] and longitude in [-180, 180] degrees, got {lat_deg}, {lon_deg}"
            ));
        }
        let Some(origin) = self.deployment_run().map(|d| d.origin) else {
            return Err("goal: open a glider deployment first (its run takes the goal)".into());
        };
        let p = origin.local_from_lat_lon(lat_deg, lon_deg);
        self.set_deployment_goal_at([p.x, p.y])
    }

    /// Puts the deployment's goal at `goal_m` (east/north, m), where the user
    /// dragged it or typed it: the run steers there and is compared.
    pub(crate) fn set_deployment_goal_at(&mut self, goal_m: [f64; 2]) -> Result<(), String> {
        let Some(origin) = self.deployment_run().map(|d| d.origin) else {
            return Err("goal: open a glider deployment first (its run takes the goal)".into());
        };
        let mut s = self.scenario().clone();
        s.goal = goal_m;
        let (before_goal, before_info) = (self.deployment.deployment_goal, self.deployment.deployment_run.clone());
        self.deployment.deployment_goal = Some(origin.lat_lon_from_local(Vec2::new(goal_m[0], goal_m[1])));
        if let Some(d) = &mut self.deployment.deployment_run {
            d.goal_from = Some("given by you".to_string());
            s.description = Some(deployment_description(d, s.speed));
        }
        if self.set_scenario(s) {
            Ok(())
        } else {
            self.deployment.deployment_goal = before_goal;
            self.deployment.deployment_run = before_info;
            Err(self.messages.error.take().unwrap_or_default())
        }
    }

    /// The predictions at the glider's fixes, if computed for this run.
    pub fn fix_comparison(&self) -> Option<&Result<clpt_engine::studies::field_data::FixComparison, String>> {
        self.derived.fix_comparison.as_ref()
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
            let offer = match why {
                clpt_engine::estimation::track::NotThisRun::GoalUnknown => "set the goal (drag it or type it)",
                _ => "Start the run here (at a fix) puts the run on the glider",
            };
            self.derived.fix_comparison = Some(Err(format!("the glider's fixes are not this run's: {why}; {offer}")));
            return;
        }
        let resources = self.inputs.resources.clone();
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
        self.derived.fix_comparison = Some(result);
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
                let names = s.auto_constituents();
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
            .filter(|n| SAMPLE_FILES.contains(&n.as_str()) && !self.inputs.samples_requested.contains(n))
            .collect();
        self.inputs.samples_requested.extend(wanted.iter().cloned());
        wanted
    }

    /// The missing model files of a scenario, if any.
    fn missing_files(&self, s: &Scenario) -> Vec<String> {
        netcdf_sources(s)
            .into_iter()
            .map(|src| src.path)
            .filter(|p| !self.inputs.files.contains_key(p))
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
        self.doc.pending = Some((source, scenario));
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
        self.inputs.files.insert(name.to_string(), Arc::new(bytes.to_vec()));
        self.inputs.flows_key = None;
        self.inputs.ocean = Some(OceanModelFile {
            name: name.to_string(),
            inspection,
        });
        if let Some((source, scenario)) = self.doc.pending.take() {
            // Another file may still be missing: it then waits again.
            if self.load_or_wait(source, scenario) {
                self.messages.notice = Some(format!("{name} opened; the scenario that needed it is shown."));
            }
        }
        Ok(())
    }

    /// Makes the open ocean-model file the scenario's model flow: the origin
    /// at the middle of its grid, the start and goal in its water about 15 km
    /// apart, the run within its times; the bias is kept. `coastline: false`
    /// leaves the coastline out of the scenario's land (the model's mask alone).
    pub(crate) fn use_ocean_model(
        &mut self,
        layer: &str,
        start_time: Option<String>,
        velocity: Option<(String, String)>,
        coastline: bool,
    ) -> bool {
        let Some(ocean) = &self.inputs.ocean else {
            self.messages.error = Some("no ocean-model file is open".into());
            return false;
        };
        let name = ocean.name.clone();
        let coast = self.inputs.resources.land.clone().filter(|_| coastline);
        let placed = self
            .inputs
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
        s.coastline = coastline;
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
        if !self.load(Source::File { name: name.clone() }, s) {
            return false;
        }
        // With a deployment open, the run stays the deployment's, in this model.
        if self.deployment.glider.is_some()
            && let Err(e) = self.run_on_deployment(None)
        {
            self.messages.error = Some(format!(
                "{name} is the model flow, but the run is not the deployment's: {e}"
            ));
        }
        true
    }

    /// Imports glider files as a deployment: its fixes become the track
    /// compared with the run (times from the scenario's `start_time`, or the
    /// first fix), its currents are kept for the map.
    pub(crate) fn import_glider(&mut self) -> Result<(), String> {
        let origin = self
            .scenario()
            .origin
            .ok_or("a glider deployment (latitude/longitude) needs a scenario with an origin")?;
        let deployment = self.read_deployment()?;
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
        let names: Vec<String> = self
            .deployment
            .glider_files
            .iter()
            .map(|d| d.name().to_string())
            .collect();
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
        self.deployment.glider = Some(GliderDeployment {
            names,
            t0_unix_s: t0,
            currents,
            fix_times_unix_s: deployment.fixes.iter().map(|f| f.t_unix_s).collect(),
            warnings: deployment.warnings,
            currents_read: deployment.currents,
        });
        self.refresh_glider_flow_error();
        Ok(())
    }
}
