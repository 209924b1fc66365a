//! The app's model, with no egui in it: the scenario, its validated form
//! (`Prepared`), its `Run`, everything derived from them (bias estimate,
//! imported track and fit, field-case figures, Monte Carlo job), where the
//! scenario came from, the time cursor and the messages. It is the only
//! caller of the engine, and it keeps the rule that a refused input leaves
//! the last good scenario in place. It changes only through
//! [`Model::apply`](update) and the per-frame [`Model::step_map`] and
//! [`Model::step_ensemble`]. Every `impl Model` is in this folder: `files`
//! (ocean-model and glider files), `lessons`, `import`, `persist` (the stored
//! state) and `update` (the actions); [`StageRuns`] counts its stages.

pub mod action;
mod files;
mod import;
mod lessons;
pub mod persist;
pub mod update;

use crate::state::jobs::{bias_mean, next_run_ms, next_slice_cells, work_budget_ms};
use clpt_engine::estimation::harmonics::HarmonicFit;
use clpt_engine::estimation::shown::ShownEstimate;
use clpt_engine::estimation::track::{TrackComparison, TrackFix};
use clpt_engine::land::Land;
use clpt_engine::presets::{FIELD_CASE_SEED, PresetId};
use clpt_engine::scenario::Prepared;
use clpt_engine::{Mat2, Resources, Run, Scenario};
use std::sync::Arc;

/// A draggable marker on the map.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// The station-keeping goal.
    Goal,
    /// The common start of both vehicles.
    Start,
    /// The other end of a transect.
    TransectEnd,
}

/// Where the scenario came from; *Reset* goes back to it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Source {
    /// A built-in scenario.
    Preset(PresetId),
    /// A link (URL fragment) the app was opened with or given.
    Link,
    /// A scenario file the user opened.
    File {
        /// The file's name as the user gave it.
        name: String,
    },
    /// The state kept from the last session, whose source was not a preset.
    Restored,
    /// A lesson (its id).
    Lesson {
        /// The lesson's id.
        id: String,
    },
}

impl Source {
    /// The name stored with the state (a preset's kebab-case name, or a word).
    pub fn stored_name(&self) -> String {
        match self {
            Self::Preset(id) => id.name().to_string(),
            Self::Link => "link".into(),
            Self::File { name } => name.clone(),
            Self::Restored => "restored".into(),
            Self::Lesson { id } => format!("lesson/{id}"),
        }
    }

    /// What the preset picker shows for this source.
    pub fn label(&self) -> String {
        match self {
            Self::Preset(id) => id.title().to_string(),
            other => other.stored_name(),
        }
    }
}

/// The last refusal and the last informational message.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Messages {
    /// Why the last input was refused (cleared by the next accepted scenario).
    pub error: Option<String>,
    /// A short informational message (not an error).
    pub notice: Option<String>,
}

/// The time cursor and the animation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clock {
    /// The time cursor, s from the start of the run.
    pub time_s: f64,
    /// Whether the cursor advances by itself.
    pub playing: bool,
    /// Simulated hours per second of wall time while playing.
    pub rate_h_per_s: f64,
}

/// How the uncertainty of the bias is shown.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Uncertainty {
    /// Standard deviation of each bias component for the ellipse and the ensemble, m/s.
    pub bias_std_m_s: f64,
    /// Draw the linear 2σ error ellipse around the predicted real position.
    pub show_ellipse: bool,
    /// Members of the Monte Carlo ensemble (0: none).
    pub ensemble_members: usize,
    /// The bias model the estimate from the fixes assumes.
    pub estimator: clpt_engine::estimation::shown::Estimator,
}

/// Allowed standard deviation of each bias component in the app, m/s.
pub const BIAS_STD_RANGE: clpt_engine::base::validate::Range =
    clpt_engine::base::validate::Range::closed(0.0, 1.0, "m/s");
/// Allowed number of Monte Carlo members in the app.
pub const MAX_ENSEMBLE_MEMBERS: usize = 100_000;
/// Allowed play rate, simulated hours per wall-clock second.
pub const PLAY_RATE_H_PER_S: std::ops::RangeInclusive<f64> = 0.25..=12.0;

/// The field case's RMS of predicted − observed error at the fixes: the
/// preset's seed (the run shown), and the distribution over seeds 1..=20, m.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldRms {
    /// Predicted with the mean of the window's flow error (the paper's constant f).
    pub window_mean_m: f64,
    /// Predicted with the harmonic forecast of the 7 days before.
    pub forecast_m: f64,
    /// Predicted with the true f(t): the floor (linearization and GPS noise).
    pub truth_m: f64,
    /// Over seeds 1..=[`clpt_engine::studies::field::DEFAULT_SEEDS`]: quartiles of each, of the vectors and of the norms.
    pub over_seeds: clpt_engine::studies::field::FieldStatistics,
}

/// A glider track the user imported and its comparison with the run.
#[derive(Debug, Clone)]
pub struct ImportedTrack {
    /// The track's fixes.
    pub fixes: Vec<TrackFix>,
    /// The comparison with the current run (redone when the run changes).
    pub comparison: TrackComparison,
}

/// A harmonic fit of a flow-error series the user imported.
#[derive(Debug, Clone)]
pub struct ImportedFit {
    /// The file's name.
    pub name: String,
    /// The fit.
    pub fit: HarmonicFit,
}

/// A Monte Carlo ensemble computed a batch per frame, so the UI never freezes.
#[derive(Debug, Clone)]
pub struct EnsembleJob {
    /// Members asked for.
    pub total: usize,
    /// Members computed so far.
    pub done: usize,
    /// Sample indices of the snapshots.
    pub snapshots: Vec<usize>,
    /// Member positions (east, north, m) at each snapshot.
    pub positions: Vec<(Vec<f64>, Vec<f64>)>,
    /// Why the ensemble cannot run, if it cannot.
    pub error: Option<String>,
    batch: usize,
    seed: u64,
}

impl EnsembleJob {
    /// Index of the snapshot closest to `t_s` (`times_s` are the run's sample times).
    pub fn nearest_snapshot(&self, times_s: &[f64], t_s: f64) -> Option<usize> {
        (0..self.snapshots.len()).min_by(|&a, &b| {
            let da = (times_s[self.snapshots[a]] - t_s).abs();
            let db = (times_s[self.snapshots[b]] - t_s).abs();
            da.total_cmp(&db)
        })
    }

    /// True while members remain to be computed.
    pub fn pending(&self) -> bool {
        self.error.is_none() && self.done < self.total
    }
}

/// Kernel vehicle-steps of the first frame's batch (Monte Carlo members, map
/// cells on the kernel): a few milliseconds of work at the measured speed
/// (native 80–140 M/s, the browser ~28 M/s: README's figures); the next
/// batches are sized from the clock ([`next_slice_cells`]).
#[cfg(target_arch = "wasm32")]
const ENSEMBLE_STEPS_PER_FRAME: usize = 60_000;
#[cfg(not(target_arch = "wasm32"))]
const ENSEMBLE_STEPS_PER_FRAME: usize = 400_000;

/// How many times each stage of the model's pipeline has run: a stage runs
/// again only when its own inputs change (tests count them; none is timed).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StageRuns {
    /// Ocean-model files read and projected onto the scenario's frame
    /// (`clpt_ocean::resolve`): once per file, origin, duration and load window.
    pub resolves: u64,
    /// Scenarios prepared (validated, flows realised, land indexed).
    pub prepares: u64,
    /// Runs simulated.
    pub simulations: u64,
    /// What depends on a run derived again (bias estimate, track comparison, jobs restarted).
    pub derives: u64,
    /// Bias estimates by the chosen estimator (Gauss–Newton or Kalman).
    pub estimates: u64,
    /// A track's bias refined by Gauss–Newton from its linear fit.
    pub track_refinements: u64,
    /// Actions applied (`Model::apply`, the one writer): what the user, a
    /// file or the clock changed.
    pub updates: u64,
}

/// Where the Gauss–Newton of the shown estimate is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Refine {
    /// Nothing to do.
    Done,
    /// The run changed this frame.
    Changed,
    /// A frame passed: it runs at the next step.
    Settling,
}

/// The scenario, its run and everything derived from them.
pub struct Model {
    scenario: Scenario,
    prepared: Prepared,
    run: Run,
    /// What scenarios are prepared with: land (once the coastline is loaded) and model grids.
    pub(crate) resources: Resources,
    source: Source,
    source_scenario: Scenario,
    revision: u64,
    loads: u64,
    /// The last refusal and notice.
    pub(crate) messages: Messages,
    pub(crate) clock: Clock,
    pub(crate) uncertainty: Uncertainty,
    bias_estimate: Option<ShownEstimate>,
    /// Gauss–Newton still to run on the shown linear fit: it waits for a frame
    /// without a change (a drag shows the linear fit; the estimate settles when it stops).
    estimate_refine: Refine,
    /// Why the estimate could not be computed, when it could not.
    estimate_error: Option<String>,
    track: Option<ImportedTrack>,
    imported_fit: Option<ImportedFit>,
    field_rms_m: Option<FieldRms>,
    ensemble: Option<EnsembleJob>,
    dirty: bool,
    /// Ocean-model files the user opened, by name (scenarios refer to them by it).
    pub(crate) files: std::collections::BTreeMap<String, Arc<Vec<u8>>>,
    /// What the resolved model grids were resolved for.
    pub(crate) flows_key: Option<crate::state::ocean::FlowsKey>,
    /// The last ocean-model file opened, for its panel.
    pub(crate) ocean: Option<crate::state::ocean::OceanModelFile>,
    /// A scenario waiting for model files the user has not opened yet.
    pub(crate) pending: Option<(Source, Scenario)>,
    /// The sample files asked for already (each is asked for once).
    pub(crate) samples_requested: Vec<String>,
    /// The glider files opened so far (read together as one deployment).
    pub(crate) glider_files: Vec<(String, Vec<u8>)>,
    /// The Slocum sensor-list caches opened this session, by crc (kept when the deployment is cleared).
    pub(crate) sensor_caches: clpt_glider::SensorCache,
    /// Slocum binary files waiting for the sensor-list cache they name (read when it is opened).
    pub(crate) waiting_for_cache: Vec<(String, Vec<u8>)>,
    /// The glider deployment read from them.
    pub(crate) glider: Option<crate::state::ocean::GliderDeployment>,
    /// The run made from the deployment (the run's while the scenario keeps its origin and start time).
    pub(crate) deployment_run: Option<crate::state::ocean::DeploymentRunInfo>,
    /// The deployment's goal the user gave (latitude, longitude, degrees), kept when the start fix changes.
    pub(crate) deployment_goal: Option<(f64, f64)>,
    /// The flow error at the glider against a model file's layer, by what it was read for.
    pub(crate) glider_fe_from_file: Option<(String, crate::state::ocean::GliderFlowError)>,
    /// The predictions at the glider's fixes, once asked for (dropped when the run changes).
    pub(crate) fix_comparison: Option<Result<clpt_engine::studies::field_data::FixComparison, String>>,
    /// The predictability map being computed (by the map worker, or a slice of cells per frame) or done.
    map: Option<clpt_engine::studies::predictability::Map>,
    /// Why the last map request was refused.
    map_error: Option<String>,
    /// Runs (cells not on land) of the map's next slice, adapted to the time the last one took.
    map_slice_runs: usize,
    /// The time the map's last slice took, ms (none before the first).
    map_slice_ms: Option<f64>,
    /// The time a run of the map is expected to take, ms ([`next_run_ms`]).
    map_run_ms: Option<f64>,
    /// The map worker ([`Model::use_map_worker`]); without one the map
    /// computes in the frames' slices.
    map_worker: MapWorkerSlot,
    /// The last request sent to the worker, and the map's and the ensemble's.
    worker_generation: u64,
    map_generation: u64,
    ensemble_generation: u64,
    /// Whether the worker computes the current ensemble (else the frames' batches do).
    ensemble_in_worker: bool,
    /// Whether the worker computes the current map (else the frames' slices do).
    map_in_worker: bool,
    /// Why the map worker stopped or could not start, if it did.
    map_worker_error: Option<String>,
    /// The coastline's bytes and model files the worker was sent (by identity).
    worker_land: Option<Arc<Vec<u8>>>,
    worker_files: std::collections::BTreeMap<String, Arc<Vec<u8>>>,
    /// The coastline asset's bytes (for the map worker).
    land_bytes: Option<Arc<Vec<u8>>>,
    /// How often each stage ran.
    pub(crate) stage_runs: StageRuns,
    /// The lessons (built in or opened).
    pub(crate) lessons: Arc<crate::state::lessons::LessonBook>,
    /// The open lesson and those solved.
    pub(crate) progress: crate::state::lessons::LessonProgress,
    /// The "find the bias" challenge being played.
    pub(crate) challenge: Option<crate::state::lessons::Challenge>,
}

/// Where the predictability map computes.
enum MapWorkerSlot {
    /// In the frames' slices.
    Off,
    /// In a worker, started with the first map, that wakes the app on each answer.
    Spawn(crate::state::map_worker::SpawnMapWorker, crate::state::map_worker::Wake),
    /// In this worker.
    Running(Box<dyn crate::state::map_worker::MapWorker>),
}

/// Vehicle-steps of map cells per frame when each cell is one run of the
/// scenario (maps off the kernel): a few milliseconds of work at the measured
/// single-run speed.
#[cfg(target_arch = "wasm32")]
const MAP_STEPS_PER_FRAME: usize = 4_000;
#[cfg(not(target_arch = "wasm32"))]
const MAP_STEPS_PER_FRAME: usize = 12_000;

impl Default for Model {
    fn default() -> Self {
        Self::new()
    }
}

impl Model {
    /// The first built-in scenario, with the time cursor at mid-run.
    pub fn new() -> Self {
        let id = PresetId::ALL[0];
        let scenario = id.scenario();
        // The built-in scenarios are valid (tests/app.rs and the engine's tests check each).
        let prepared = scenario
            .prepare()
            .unwrap_or_else(|e| unreachable!("built-in scenario {id} is refused: {e}"));
        let run = clpt_engine::simulation::simulate::simulate_prepared(&prepared)
            .unwrap_or_else(|e| unreachable!("built-in scenario {id} does not simulate: {e}"));
        let mut model = Self {
            source_scenario: scenario.clone(),
            scenario,
            prepared,
            run,
            resources: Resources::default(),
            source: Source::Preset(id),
            revision: next_revision(),
            loads: 0,
            messages: Messages::default(),
            clock: Clock {
                time_s: 0.0,
                playing: false,
                rate_h_per_s: 2.0,
            },
            uncertainty: Uncertainty {
                bias_std_m_s: 0.02,
                show_ellipse: true,
                ensemble_members: 0,
                estimator: Default::default(),
            },
            bias_estimate: None,
            estimate_refine: Refine::Done,
            estimate_error: None,
            track: None,
            imported_fit: None,
            field_rms_m: None,
            ensemble: None,
            dirty: false,
            files: Default::default(),
            flows_key: None,
            ocean: None,
            pending: None,
            samples_requested: Vec::new(),
            glider_files: Vec::new(),
            sensor_caches: clpt_glider::SensorCache::new(),
            waiting_for_cache: Vec::new(),
            glider: None,
            deployment_run: None,
            deployment_goal: None,
            glider_fe_from_file: None,
            fix_comparison: None,
            map: None,
            map_error: None,
            map_slice_runs: 1,
            map_slice_ms: None,
            map_run_ms: None,
            map_worker: MapWorkerSlot::Off,
            worker_generation: 0,
            map_generation: 0,
            ensemble_generation: 0,
            ensemble_in_worker: false,
            map_in_worker: false,
            map_worker_error: None,
            worker_land: None,
            worker_files: Default::default(),
            land_bytes: None,
            stage_runs: StageRuns::default(),
            lessons: Arc::new(crate::state::lessons::LessonBook::built_in()),
            progress: Default::default(),
            challenge: None,
        };
        model.derive();
        model.clock.time_s = model.scenario.duration_s * 0.5;
        model
    }

    /// How many times each stage of the pipeline has run.
    pub fn stage_runs(&self) -> StageRuns {
        self.stage_runs
    }

    /// The scenario being shown (always a valid one).
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The scenario in the integrators' form.
    pub fn prepared(&self) -> &Prepared {
        &self.prepared
    }

    /// The scenario's simulation.
    pub fn run(&self) -> &Run {
        &self.run
    }

    /// The land scenarios are checked against and vehicles strand on (once loaded).
    pub fn land(&self) -> Option<&Arc<Land>> {
        self.resources.land.as_ref()
    }

    /// Where the scenario came from.
    pub fn source(&self) -> &Source {
        &self.source
    }

    /// Changes with every accepted scenario change, and differs between
    /// models (so a view or the hook can tell that the scenario changed).
    pub fn revision(&self) -> u64 {
        self.revision
    }

    /// Counts scenarios loaded from a source (preset, link, file, reset,
    /// restored state): views drop their edit buffers and refit when it changes.
    pub fn loads(&self) -> u64 {
        self.loads
    }

    /// The last refusal and notice.
    pub fn messages(&self) -> &Messages {
        &self.messages
    }

    /// The time cursor and the animation.
    pub fn clock(&self) -> Clock {
        self.clock
    }

    /// How the uncertainty of the bias is shown.
    pub fn uncertainty(&self) -> Uncertainty {
        self.uncertainty
    }

    /// The bias estimated from the fixes (sampled control), by the chosen estimator.
    pub fn bias_estimate(&self) -> Option<&ShownEstimate> {
        self.bias_estimate.as_ref()
    }

    /// Why the bias estimate failed, when it did.
    pub fn estimate_error(&self) -> Option<&str> {
        self.estimate_error.as_deref()
    }

    /// Whether the shown estimate is the linear fit waiting for Gauss–Newton.
    pub fn estimate_refining(&self) -> bool {
        self.estimate_refine != Refine::Done
    }

    /// Runs the estimate's Gauss–Newton once a frame has passed without a
    /// change; returns whether another frame is needed for it.
    pub fn step_estimate(&mut self) -> bool {
        match self.estimate_refine {
            Refine::Done => false,
            Refine::Changed => {
                self.estimate_refine = Refine::Settling;
                true
            }
            Refine::Settling => {
                self.estimate_refine = Refine::Done;
                // The Kalman estimate is already the best; only a linear fit waits for Gauss–Newton.
                if self
                    .bias_estimate
                    .as_ref()
                    .is_some_and(|e| e.method == clpt_engine::estimation::shown::Method::LinearFit)
                {
                    self.refine_estimate();
                }
                self.refine_track_bias();
                false
            }
        }
    }

    /// The shown estimate by the chosen estimator, now.
    pub fn refine_estimate(&mut self) {
        self.stage_runs.estimates += 1;
        match clpt_engine::estimation::shown::estimate_bias(&self.prepared, &self.run, self.uncertainty.estimator) {
            Ok(est) => {
                self.bias_estimate = est;
                self.estimate_error = None;
            }
            Err(e) => {
                // The linear fit (if any) stays, and says it is one.
                self.estimate_error = Some(format!("the bias estimate: {e}"));
            }
        }
    }

    /// The track's bias by Gauss–Newton from its linear fit (a settled frame's work).
    fn refine_track_bias(&mut self) {
        let Some(t) = self.track.as_mut().filter(|t| t.comparison.bias.is_some()) else {
            return;
        };
        self.stage_runs.track_refinements += 1;
        if let Err(e) = t
            .comparison
            .refine_bias(&self.prepared, &self.run, self.scenario.gps_noise_m)
        {
            self.estimate_error
                .get_or_insert_with(|| format!("the track's bias (the linear fit is shown): {e}"));
        }
    }

    /// The imported glider track, if any.
    pub fn track(&self) -> Option<&ImportedTrack> {
        self.track.as_ref()
    }

    /// The harmonic fit of an imported flow-error series, if any.
    pub fn imported_fit(&self) -> Option<&ImportedFit> {
        self.imported_fit.as_ref()
    }

    /// The field case's RMS figures while the field-case preset is shown unchanged.
    pub fn field_rms_m(&self) -> Option<&FieldRms> {
        self.field_rms_m.as_ref()
    }

    /// The Monte Carlo ensemble being computed or done.
    pub fn ensemble(&self) -> Option<&EnsembleJob> {
        self.ensemble.as_ref()
    }

    /// The last ocean-model file opened, and what it holds.
    pub fn ocean_file(&self) -> Option<&crate::state::ocean::OceanModelFile> {
        self.ocean.as_ref()
    }

    /// The glider deployment opened, if any.
    pub fn glider(&self) -> Option<&crate::state::ocean::GliderDeployment> {
        self.glider.as_ref()
    }

    /// The predictability map being computed or done.
    pub fn map(&self) -> Option<&clpt_engine::studies::predictability::Map> {
        self.map.as_ref()
    }

    /// The time the map's last slice took on this thread, ms (none before the
    /// map's first slice): the merge of the worker's values when it computes the map.
    pub fn map_slice_ms(&self) -> Option<f64> {
        self.map.as_ref().and(self.map_slice_ms)
    }

    /// Why the last map request was refused, if it was.
    pub fn map_error(&self) -> Option<&str> {
        self.map_error.as_deref()
    }

    /// Computes maps in a worker that `spawn` starts with the first map (the
    /// app: a Web Worker in the browser, a thread on the desktop) and that
    /// calls `wake` when values arrive; if it cannot start or stops working,
    /// maps compute in the frames' slices.
    pub fn use_map_worker(
        &mut self,
        spawn: crate::state::map_worker::SpawnMapWorker,
        wake: crate::state::map_worker::Wake,
    ) {
        self.map_worker = MapWorkerSlot::Spawn(spawn, wake);
    }

    /// Whether the map worker computes the current map.
    pub fn map_in_worker(&self) -> bool {
        self.map.is_some() && self.map_in_worker
    }

    /// Whether the map worker computes the current Monte Carlo ensemble.
    pub fn ensemble_in_worker(&self) -> bool {
        self.ensemble.is_some() && self.ensemble_in_worker
    }

    /// Why the map worker stopped or could not start, if it did.
    pub fn map_worker_error(&self) -> Option<&str> {
        self.map_worker_error.as_deref()
    }

    /// Sends the current map's request to the map worker; returns whether the
    /// worker computes the map.
    fn send_map_to_worker(&mut self) -> bool {
        let Some((scenario, spec)) = self.map.as_ref().map(|m| (m.scenario.clone(), m.spec)) else {
            return false;
        };
        let sent = self.post_to_worker(&scenario, |generation, with_land| {
            crate::state::map_worker::ToWorker::Start {
                generation,
                scenario: Box::new(scenario.clone()),
                spec,
                with_land,
            }
        });
        sent.inspect(|&g| self.map_generation = g).is_some()
    }

    /// Sends the current ensemble's request to the map worker; returns whether
    /// the worker computes it.
    fn send_ensemble_to_worker(&mut self) -> bool {
        let Some(job) = self.ensemble.as_ref().filter(|_| bias_mean(&self.scenario).is_some()) else {
            return false;
        };
        let spec = crate::state::map_worker::EnsembleSpec {
            members: job.total,
            bias_std_m_s: self.uncertainty.bias_std_m_s,
            seed: job.seed,
            snapshots: job.snapshots.clone(),
        };
        let scenario = self.scenario.clone();
        let sent = self.post_to_worker(&scenario, |generation, with_land| {
            crate::state::map_worker::ToWorker::StartEnsemble {
                generation,
                scenario: Box::new(scenario.clone()),
                with_land,
                spec,
            }
        });
        sent.inspect(|&g| self.ensemble_generation = g).is_some()
    }

    /// Posts the request `make` builds (from its generation and whether the
    /// coastline applies) to the map worker, starting it if it is not yet,
    /// after the coastline and the model files `scenario` needs if they were
    /// not sent before. Returns the request's generation, or none when there
    /// is no worker (or it failed: the work then stays on this thread).
    fn post_to_worker(
        &mut self,
        scenario: &Scenario,
        make: impl FnOnce(u64, bool) -> crate::state::map_worker::ToWorker,
    ) -> Option<u64> {
        use crate::state::map_worker::ToWorker;
        let with_land = self.resources.land.is_some();
        if with_land && self.land_bytes.is_none() {
            return None;
        }
        let mut worker = match std::mem::replace(&mut self.map_worker, MapWorkerSlot::Off) {
            MapWorkerSlot::Off => return None,
            MapWorkerSlot::Running(w) => w,
            MapWorkerSlot::Spawn(spawn, wake) => match spawn(wake) {
                Ok(w) => w,
                Err(e) => {
                    log::warn!("{e}; maps compute in the frames");
                    self.map_worker_error = Some(e);
                    return None;
                }
            },
        };
        let send = || -> Result<u64, String> {
            if let Some(bytes) = self.land_bytes.as_ref().filter(|_| with_land)
                && !self.worker_land.as_ref().is_some_and(|sent| Arc::ptr_eq(sent, bytes))
            {
                worker.post(ToWorker::Land(bytes.clone()))?;
                self.worker_land = Some(bytes.clone());
            }
            for source in crate::state::ocean::netcdf_sources(scenario) {
                if let Some(bytes) = self.files.get(&source.path)
                    && !self
                        .worker_files
                        .get(&source.path)
                        .is_some_and(|sent| Arc::ptr_eq(sent, bytes))
                {
                    worker.post(ToWorker::File {
                        name: source.path.clone(),
                        bytes: bytes.clone(),
                    })?;
                    self.worker_files.insert(source.path, bytes.clone());
                }
            }
            self.worker_generation += 1;
            worker.post(make(self.worker_generation, with_land))?;
            Ok(self.worker_generation)
        };
        match send() {
            Ok(generation) => {
                self.map_worker = MapWorkerSlot::Running(worker);
                self.map_worker_error = None;
                Some(generation)
            }
            Err(e) => {
                log::warn!("{e}; maps compute in the frames");
                self.map_worker_error = Some(e);
                self.map_in_worker = false;
                self.ensemble_in_worker = false;
                None
            }
        }
    }

    /// Merges what the map worker sent for the current map and ensemble;
    /// leaves either to this thread if the worker failed on it, and both if
    /// the worker stopped.
    fn merge_from_worker(&mut self) {
        use crate::state::map_worker::FromWorker;
        let MapWorkerSlot::Running(worker) = &mut self.map_worker else {
            self.map_in_worker = false;
            self.ensemble_in_worker = false;
            return;
        };
        let answers = worker.take();
        let mut broken = worker.broken();
        for answer in answers {
            match answer {
                FromWorker::Values {
                    generation,
                    first,
                    values,
                } if self.map_in_worker && generation == self.map_generation => {
                    let Some(map) = self.map.as_mut() else { continue };
                    if first == map.values.len() && values.len() <= map.cells() - first {
                        map.values.extend(values);
                    } else {
                        self.map_worker_error = Some(format!(
                            "the map worker sent cells {first}..{} after {} of {}",
                            first + values.len(),
                            map.values.len(),
                            map.cells()
                        ));
                        self.map_in_worker = false;
                    }
                }
                FromWorker::Members {
                    generation,
                    first,
                    positions,
                } if self.ensemble_in_worker && generation == self.ensemble_generation => {
                    let Some(job) = self.ensemble.as_mut() else { continue };
                    let n = positions.first().map_or(0, |p| p.0.len());
                    let fits = first == job.done
                        && n > 0
                        && n <= job.total - job.done
                        && positions.len() == job.positions.len()
                        && positions.iter().all(|p| p.0.len() == n && p.1.len() == n);
                    if fits {
                        for (dst, src) in job.positions.iter_mut().zip(positions) {
                            dst.0.extend(src.0);
                            dst.1.extend(src.1);
                        }
                        job.done += n;
                    } else {
                        self.map_worker_error = Some(format!(
                            "the map worker sent {n} members from {first} after {}",
                            job.done
                        ));
                        self.ensemble_in_worker = false;
                    }
                }
                FromWorker::Failed { generation, error } if self.map_in_worker && generation == self.map_generation => {
                    log::warn!("the map worker: {error}; the map computes in the frames");
                    self.map_worker_error = Some(error);
                    self.map_in_worker = false;
                }
                FromWorker::EnsembleFailed { generation, error }
                    if self.ensemble_in_worker && generation == self.ensemble_generation =>
                {
                    log::warn!("the map worker: {error}; the Monte Carlo computes in the frames");
                    self.map_worker_error = Some(error);
                    self.ensemble_in_worker = false;
                }
                FromWorker::Broken { error } => broken = broken.or(Some(error)),
                // An answer to an earlier request.
                FromWorker::Values { .. }
                | FromWorker::Members { .. }
                | FromWorker::Failed { .. }
                | FromWorker::EnsembleFailed { .. } => {}
            }
        }
        if let Some(error) = broken {
            log::warn!("{error}; maps and the Monte Carlo compute in the frames");
            self.map_worker_error = Some(error);
            self.map_in_worker = false;
            self.ensemble_in_worker = false;
            self.map_worker = MapWorkerSlot::Off;
        }
    }

    /// Starts a predictability map of the current scenario over `spec`
    /// (replacing one being computed); a refused spec is named.
    pub(crate) fn start_map(&mut self, spec: clpt_engine::studies::predictability::MapSpec) {
        match clpt_engine::studies::predictability::Map::with_resources(&self.scenario, spec, self.resources.clone()) {
            Ok(map) => {
                // The first slice from the speeds README measured; the next ones from the clock.
                let steps = self.run.len().max(1);
                self.map_slice_runs = if map.on_kernel() {
                    ENSEMBLE_STEPS_PER_FRAME / (2 * steps * self.kernel_step_cost())
                } else {
                    MAP_STEPS_PER_FRAME / steps
                }
                .max(1);
                self.map = Some(map);
                self.map_slice_ms = None;
                self.map_run_ms = None;
                self.map_error = None;
                self.map_in_worker = self.send_map_to_worker();
            }
            Err(e) => {
                self.cancel_map();
                self.map_error = Some(e.to_string());
            }
        }
    }

    /// Drops the map.
    pub(crate) fn cancel_map(&mut self) {
        if let (true, MapWorkerSlot::Running(worker)) = (self.map_in_worker, &mut self.map_worker) {
            // A worker that is gone computes nothing either.
            let _ = worker.post(crate::state::map_worker::ToWorker::Cancel);
        }
        self.map = None;
        self.map_error = None;
        self.map_in_worker = false;
    }

    /// How many analytic-flow kernel vehicle-steps one vehicle-step of this
    /// scenario costs: a gridded flow's bilinear gathers, and less so the land
    /// screen, make it dearer (natively, README's figures: a transect 125 M/s,
    /// with the coastline 106 M/s; a gridded flow 27 M/s; 100 members on a
    /// model file with land 10 M/s).
    fn kernel_step_cost(&self) -> usize {
        let gridded = matches!(&self.prepared.flow, clpt_engine::ModelFlowField::Gridded(_));
        match (gridded, self.prepared.land.is_some()) {
            (true, _) => 12,
            (false, true) => 2,
            (false, false) => 1,
        }
    }

    /// Advances the map by a frame: merges what the map worker sent or, without
    /// one, computes a slice of cells. Returns whether another frame is needed
    /// now: to draw new values, or to compute the next slice. A map in the
    /// worker needs none until its next answer wakes the app. A slice's size
    /// follows the clock: each aims at [`MAP_SLICE_BUDGET_MS`] (half of it
    /// while the Monte Carlo also computes).
    pub fn step_map(&mut self) -> bool {
        let Some(before) = self.map.as_ref().filter(|m| !m.is_done()).map(|m| m.values.len()) else {
            return false;
        };
        if self.map_in_worker {
            let started = web_time::Instant::now();
            self.merge_from_worker();
            if self.map_in_worker {
                self.map_slice_ms = Some(started.elapsed().as_secs_f64() * 1000.0);
                return self.map.as_ref().is_some_and(|m| m.values.len() > before);
            }
        }
        let Some(map) = self.map.as_mut().filter(|m| !m.is_done()) else {
            return true;
        };
        let runs = self.map_slice_runs.max(1);
        let budget_ms =
            work_budget_ms(self.ensemble.as_ref().is_some_and(EnsembleJob::pending) && !self.ensemble_in_worker);
        let started = web_time::Instant::now();
        let done = map.compute_runs(runs);
        let took_ms = started.elapsed().as_secs_f64() * 1000.0;
        self.map_slice_ms = Some(took_ms);
        // Sized by the runs (cells on land cost nothing: a slice over land would
        // otherwise double the next one over water) at the cost per run estimated.
        self.map_run_ms = next_run_ms(self.map_run_ms, done, took_ms);
        if let Some(run_ms) = self.map_run_ms {
            self.map_slice_runs = (budget_ms / run_ms).clamp(1.0, 1e9) as usize;
        }
        // A slice computes at least one cell: there is something new to draw.
        true
    }

    /// The names of the model files a waiting scenario needs, if one waits.
    pub fn waiting_for(&self) -> Vec<String> {
        self.pending.as_ref().map_or(Vec::new(), |(_, s)| {
            crate::state::ocean::netcdf_sources(s)
                .into_iter()
                .map(|src| src.path)
                .filter(|p| !self.files.contains_key(p))
                .collect()
        })
    }

    /// Whether something worth saving changed since [`Model::mark_saved`].
    pub fn is_dirty(&self) -> bool {
        self.dirty
    }

    /// Records that something worth saving changed.
    pub(crate) fn mark_changed(&mut self) {
        self.dirty = true;
    }

    /// Records that the state was saved.
    pub fn mark_saved(&mut self) {
        self.dirty = false;
    }

    /// The sample index at or before the time cursor.
    pub fn sample_now(&self) -> usize {
        sample_index(&self.run.times_s, self.clock.time_s)
    }

    /// The RMS of linearized − observed error at the fixes after the first, m.
    pub fn fix_rms_m(&self) -> Option<f64> {
        let run = &self.run;
        let (pred, obs): (Vec<_>, Vec<_>) = run
            .fixes
            .iter()
            .filter(|f| f.t_s > 0.0)
            .filter_map(|f| run.err_lin_m[f.index].map(|e| (e, f.observed_error(run))))
            .unzip();
        clpt_engine::estimation::estimate::rms_difference(&pred, &obs)
    }

    /// The ensemble's member positions at the snapshot nearest the time cursor,
    /// as CSV (`member,t_s,x_m,y_m`).
    pub fn ensemble_csv(&self) -> Option<String> {
        let job = self.ensemble.as_ref()?;
        let j = job.nearest_snapshot(&self.run.times_s, self.clock.time_s)?;
        let (xs, ys) = job.positions.get(j)?;
        let t = self.run.times_s[job.snapshots[j]];
        let mut out = String::from("member,t_s,x_m,y_m\n");
        for (i, (x, y)) in xs.iter().zip(ys).enumerate() {
            out += &format!("{i},{t},{x},{y}\n");
        }
        Some(out)
    }

    /// Replaces the scenario if it is valid and simulates; otherwise keeps the
    /// last good one and records why. Returns whether it was accepted.
    pub(crate) fn set_scenario(&mut self, candidate: Scenario) -> bool {
        if let Err(e) = self.resolve_flows(&candidate) {
            self.messages.error = Some(e);
            return false;
        }
        self.stage_runs.prepares += 1;
        let computed = candidate
            .prepare_with(&self.resources)
            .map_err(clpt_engine::EngineError::from)
            .and_then(|p| {
                self.stage_runs.simulations += 1;
                clpt_engine::simulation::simulate::simulate_prepared(&p).map(|run| (p, run))
            });
        match computed {
            Ok((prepared, run)) => {
                self.scenario = candidate;
                self.prepared = prepared;
                self.run = run;
                self.messages.error = None;
                self.field_rms_m = None;
                self.revision = next_revision();
                self.dirty = true;
                self.derive();
                true
            }
            Err(e) => {
                self.messages.error = Some(e.to_string());
                false
            }
        }
    }

    /// Loads a scenario from a source: on success the source is remembered
    /// for *Reset*, the cursor goes to mid-run and views refit.
    pub(crate) fn load(&mut self, source: Source, scenario: Scenario) -> bool {
        if !self.set_scenario(scenario) {
            return false;
        }
        self.source_scenario = self.scenario.clone();
        self.source = source;
        self.loads += 1;
        // What was loaded replaces a scenario that was waiting for its files.
        self.pending = None;
        // A new scenario ends a challenge (its fixes belong to the old one).
        if self.challenge.take().is_some() {
            self.clear_track();
        }
        self.clock.time_s = self.scenario.duration_s * 0.5;
        if matches!(self.source, Source::Lesson { .. }) {
            // A lesson starts at t = 0: its tasks are about what happens as it plays.
            self.clock.time_s = 0.0;
            self.clock.playing = false;
        }
        if self.source == Source::Preset(PresetId::FieldCase) && self.scenario == PresetId::FieldCase.scenario() {
            use clpt_engine::studies::field::{DEFAULT_SEEDS, field_statistics};
            // The preset's seed is one of the distribution's: its row is the run shown, computed once.
            self.field_rms_m = field_statistics(1..=DEFAULT_SEEDS).ok().and_then(|over_seeds| {
                let row = *over_seeds.seeds.iter().find(|r| r.seed == FIELD_CASE_SEED)?;
                Some(FieldRms {
                    window_mean_m: row.constant_m,
                    forecast_m: row.forecast_m,
                    truth_m: row.truth_m,
                    over_seeds,
                })
            });
        }
        true
    }

    /// Whether the scenario is the one its source gave (not edited since).
    pub fn is_as_loaded(&self) -> bool {
        self.scenario == self.source_scenario
    }

    /// Goes back to the scenario as its source gave it.
    pub(crate) fn reset(&mut self) -> bool {
        let scenario = match &self.source {
            Source::Preset(id) => id.scenario(),
            _ => self.source_scenario.clone(),
        };
        self.load_or_wait(self.source.clone(), scenario)
    }

    /// Restores a session's source and time after its scenario was accepted.
    pub(crate) fn restored(&mut self, source: Source, source_scenario: Scenario, time_s: f64) {
        self.source = source;
        self.source_scenario = source_scenario;
        self.clock.time_s = time_s.clamp(0.0, self.scenario.duration_s);
        self.dirty = false;
    }

    /// Takes the coastline into use: the scenario is prepared again with it
    /// (its start, goal and transect end must be in the water; vehicles
    /// strand at the coast). If it is refused the scenario stays as it was,
    /// without land, until an edit puts it in the water, and a notice says so.
    pub(crate) fn set_land(&mut self, asset: crate::state::land_asset::LandAsset) {
        self.resources.land = Some(asset.land);
        self.land_bytes = Some(asset.bytes);
        let scale = self.resources.land.as_ref().map_or(String::new(), |l| l.scale_name());
        // Land arriving is not a new input: an earlier refusal stays on screen,
        // and the scenario (unchanged) need not be saved again.
        let (earlier, was_dirty) = (self.messages.error.take(), self.dirty);
        if self.set_scenario(self.scenario.clone()) {
            self.messages.error = earlier;
            self.dirty = was_dirty;
            return;
        }
        let why = std::mem::replace(&mut self.messages.error, earlier).unwrap_or_default();
        self.messages.notice = Some(format!(
            "Natural Earth {scale} land loaded, but {why}; the scenario runs without land until it is in the water."
        ));
    }

    /// Forgets the imported track.
    pub(crate) fn clear_track(&mut self) {
        self.track = None;
    }

    /// Imports a glider track's fixes and compares them with the run.
    pub(crate) fn set_track(&mut self, fixes: Vec<TrackFix>) -> &ImportedTrack {
        let comparison = self.compare_with_run(&fixes);
        self.refine_track_bias_later(comparison.bias.is_some());
        self.track.insert(ImportedTrack { fixes, comparison })
    }

    /// A track's linear bias fit (when it has one) is refined by Gauss–Newton
    /// once a frame passes without a change, with the shown estimate
    /// ([`Self::step_estimate`]).
    fn refine_track_bias_later(&mut self, has_fit: bool) {
        if has_fit && self.estimate_refine == Refine::Done {
            self.estimate_refine = Refine::Changed;
        }
    }

    /// A track's fixes compared with the run — none of them when the run is a
    /// deployment's whose goal is not known yet.
    fn compare_with_run(&self, fixes: &[TrackFix]) -> clpt_engine::estimation::track::TrackComparison {
        use clpt_engine::estimation::track::{NotThisRun, TrackComparison, compare_track};
        if self.deployment_run().is_some_and(|d| d.goal_from.is_none()) {
            return TrackComparison::refused(NotThisRun::GoalUnknown, fixes.len());
        }
        compare_track(&self.run, fixes, self.scenario.gps_noise_m)
    }

    /// Keeps a harmonic fit of an imported series.
    pub(crate) fn set_imported_fit(&mut self, name: String, fit: HarmonicFit) {
        self.imported_fit = Some(ImportedFit { name, fit });
    }

    /// What depends on the run: the bias estimate, the track comparison, the
    /// time cursor's range and the ensemble.
    fn derive(&mut self) {
        self.stage_runs.derives += 1;
        self.fix_comparison = None;
        self.start_estimate();
        if let Some(comparison) = self.track.as_ref().map(|t| self.compare_with_run(&t.fixes))
            && let Some(t) = &mut self.track
        {
            t.comparison = comparison;
        }
        self.refine_track_bias_later(self.track.as_ref().is_some_and(|t| t.comparison.bias.is_some()));
        self.refresh_glider_flow_error();
        self.clock.time_s = self.clock.time_s.clamp(0.0, self.scenario.duration_s);
        self.restart_ensemble();
        // A map of the old scenario would be stale: start it again for this one.
        if let Some(spec) = self.map.as_ref().map(|m| m.spec) {
            self.start_map(spec);
        }
    }

    /// The bias estimate for a new run or estimator (either steering: the
    /// linear fit's `M` and Gauss–Newton's noise feedback follow the glider's
    /// own; the Kalman filter's dives take whatever it held). Gauss–Newton waits for a settled frame
    /// ([`Self::step_estimate`]); until then the linear fit shows.
    pub(crate) fn start_estimate(&mut self) {
        use clpt_engine::estimation::shown::{Estimator, linear_estimate};
        self.estimate_error = None;
        self.estimate_refine = Refine::Done;
        self.bias_estimate = None;
        if self.scenario.surfacing_period_s.is_none() {
            return;
        }
        match self.uncertainty.estimator {
            Estimator::Constant => {
                self.bias_estimate = linear_estimate(&self.run, self.scenario.gps_noise_m);
                if self.bias_estimate.is_some() {
                    self.estimate_refine = Refine::Changed;
                }
            }
            Estimator::GaussMarkov { .. } => self.refine_estimate(),
        }
    }

    /// Starts the Monte Carlo ensemble again for the current scenario (or drops it).
    pub(crate) fn restart_ensemble(&mut self) {
        if let (true, MapWorkerSlot::Running(worker)) = (self.ensemble_in_worker, &mut self.map_worker) {
            // A newer request replaces it anyway; a worker that is gone computes nothing either.
            let _ = worker.post(crate::state::map_worker::ToWorker::CancelEnsemble);
        }
        self.ensemble_in_worker = false;
        if self.uncertainty.ensemble_members == 0 {
            self.ensemble = None;
            return;
        }
        let steps = self.run.len().saturating_sub(1).max(1);
        let cost = self.kernel_step_cost();
        let mut snapshots: Vec<usize> = (0..=48).map(|i| i * steps / 48).collect();
        // Short runs repeat indices; the ensemble reports each index once.
        snapshots.dedup();
        // The first batch from the speeds README measured; the next ones from the clock. Each member's
        // bias comes from the seed and its index alone, so the cloud does not depend on the batches.
        self.ensemble = Some(EnsembleJob {
            total: self.uncertainty.ensemble_members,
            done: 0,
            positions: vec![(Vec::new(), Vec::new()); snapshots.len()],
            snapshots,
            error: None,
            batch: (ENSEMBLE_STEPS_PER_FRAME / steps / cost).clamp(1, 20_000),
            seed: 1,
        });
        self.ensemble_in_worker = self.send_ensemble_to_worker();
    }

    /// Advances the ensemble by a frame: merges the members the map worker
    /// sent or, without one, computes a batch. Returns whether another frame
    /// is needed now: to draw new members or an error, or to compute the next
    /// batch (a worker's next answer wakes the app itself).
    pub fn step_ensemble(&mut self) -> bool {
        let Some(before) = self.ensemble.as_ref().filter(|j| j.pending()).map(|j| j.done) else {
            return false;
        };
        if self.ensemble_in_worker {
            self.merge_from_worker();
            if self.ensemble_in_worker {
                // New members to draw; else the worker's next answer wakes the app.
                return self.ensemble.as_ref().is_some_and(|j| j.done > before);
            }
        }
        let Some(job) = self.ensemble.as_mut() else {
            return false;
        };
        let n = job.batch.min(job.total - job.done);
        let std = self.uncertainty.bias_std_m_s;
        let cov = Mat2::identity() * std * std;
        let Some(mean) = bias_mean(&self.scenario) else {
            job.error = Some(
                "the Monte Carlo draws constant biases around the scenario's mean bias; a truth − model \
                 (netcdf) bias varies in space and has none"
                    .into(),
            );
            return true;
        };
        let budget_ms = work_budget_ms(self.map.as_ref().is_some_and(|m| !m.is_done()) && !self.map_in_worker);
        let started = web_time::Instant::now();
        let result = clpt_engine::estimation::uncertainty::monte_carlo_members(
            &self.prepared,
            &self.run,
            job.done..job.done + n,
            mean,
            &cov,
            job.seed,
            &job.snapshots,
        );
        job.batch = next_slice_cells(n, started.elapsed().as_secs_f64() * 1000.0, budget_ms);
        match result {
            Ok(mc) => {
                for (dst, src) in job.positions.iter_mut().zip(mc.snapshot_positions_m) {
                    dst.0.extend(src.0);
                    dst.1.extend(src.1);
                }
                job.done += n;
            }
            Err(e) => job.error = Some(e.to_string()),
        }
        // New members (or an error) to draw.
        true
    }
}

/// A revision number no model has used yet.
fn next_revision() -> u64 {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

/// Index of the sample at or before `t_s` in increasing `times_s`.
pub fn sample_index(times_s: &[f64], t_s: f64) -> usize {
    times_s.partition_point(|&t| t <= t_s).saturating_sub(1)
}

/// What a track's comparison with the run came to, in one clause: how many
/// fixes are compared, or why none is (they are not this run's).
pub(crate) fn track_summary(cmp: &clpt_engine::estimation::track::TrackComparison) -> String {
    match cmp.not_this_run {
        Some(why) => format!("its {} fixes are not compared with this run: {why}", cmp.outside),
        None => format!(
            "{} fixes compared with the prediction ({} outside the run)",
            cmp.fixes.len(),
            cmp.outside
        ),
    }
}
