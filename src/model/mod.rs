//! The app's model, with no egui in it: the scenario, its validated form
//! (`Prepared`), its `Run`, everything derived from them (bias estimate,
//! imported track and fit, field-case figures, Monte Carlo job), where the
//! scenario came from, the time cursor and the messages. It is the only
//! caller of the engine, and it keeps the rule that a refused input leaves
//! the last good scenario in place. It changes only through
//! [`Model::apply`](update) and the per-frame [`Model::step_map`] and
//! [`Model::step_ensemble`]. Every `impl Model` is in this folder: `files`
//! (ocean-model and glider files), `lessons`, `import`, `persist` (the stored
//! state) and `update` (the actions); [`StageRuns`] counts its stages. The
//! last stage, the map and the Monte Carlo cloud, is its own value
//! ([`jobs::Jobs`]), given the earlier stages as plain values.

pub mod action;
mod files;
pub mod import;
pub mod jobs;
mod lessons;
pub mod persist;
pub mod update;

use clpt_engine::estimation::harmonics::HarmonicFit;
use clpt_engine::estimation::shown::ShownEstimate;
use clpt_engine::estimation::track::{TrackComparison, TrackFix};
use clpt_engine::land::Land;
use clpt_engine::presets::{FIELD_CASE_SEED, PresetId};
use clpt_engine::scenario::Prepared;
use clpt_engine::{Resources, Run, Scenario};
pub use jobs::EnsembleJob;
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
    /// Glider files decoded: each once, however often the deployment is read again.
    pub glider_decodes: u64,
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

/// The jobs' inputs ([`jobs::JobInputs`]) from a model's fields, borrowed
/// apart from its jobs.
macro_rules! job_inputs {
    ($m:expr) => {
        jobs::JobInputs {
            scenario: &$m.doc.scenario,
            prepared: &$m.prepared,
            run: &$m.run,
            resources: &$m.inputs.resources,
            files: &$m.inputs.files,
            land_bytes: $m.inputs.land_bytes.as_ref(),
            ensemble_members: $m.uncertainty.ensemble_members,
            bias_std_m_s: $m.uncertainty.bias_std_m_s,
        }
    };
}

/// The document: the scenario and where it came from.
struct Document {
    scenario: Scenario,
    source: Source,
    /// The scenario as its source gave it (*Reset* goes back to it).
    source_scenario: Scenario,
    revision: u64,
    loads: u64,
    /// Markers placed at typed coordinates (the map refits to show them).
    typed_places: u64,
    /// A scenario waiting for model files the user has not opened yet.
    pending: Option<(Source, Scenario)>,
    /// Whether something worth saving changed since the last save.
    dirty: bool,
}

/// The resolved inputs scenarios are prepared with, and the files they come from.
#[derive(Default)]
pub(crate) struct Inputs {
    /// Land (once the coastline is loaded) and model grids.
    pub(crate) resources: Resources,
    /// Ocean-model files the user opened, by name (scenarios refer to them by it).
    pub(crate) files: std::collections::BTreeMap<String, Arc<Vec<u8>>>,
    /// What the resolved model grids were resolved for.
    pub(crate) flows_key: Option<crate::state::ocean::FlowsKey>,
    /// The last ocean-model file opened, for its panel.
    pub(crate) ocean: Option<crate::state::ocean::OceanModelFile>,
    /// The coastline asset's bytes (for the map worker).
    land_bytes: Option<Arc<Vec<u8>>>,
    /// The sample files asked for already (each is asked for once).
    pub(crate) samples_requested: Vec<String>,
}

/// What is derived from the run: the bias estimate, the imported track's
/// comparison and fit, the field case's figures, the predictions at a
/// deployment's fixes.
struct Derived {
    bias_estimate: Option<ShownEstimate>,
    /// Gauss–Newton still to run on the shown linear fit: it waits for a frame
    /// without a change (a drag shows the linear fit; the estimate settles when it stops).
    estimate_refine: Refine,
    /// Why the estimate could not be computed, when it could not.
    estimate_error: Option<String>,
    track: Option<ImportedTrack>,
    imported_fit: Option<ImportedFit>,
    field_rms_m: Option<FieldRms>,
    /// The predictions at the glider's fixes, once asked for (dropped when the run changes).
    fix_comparison: Option<Result<clpt_engine::studies::field_data::FixComparison, String>>,
}

/// A glider deployment: its files, what was read from them and the run made from it.
#[derive(Default)]
pub(crate) struct Deployment {
    /// The glider files opened so far, each decoded once when opened (read
    /// together as one deployment: every file added, every new start fix).
    pub(crate) glider_files: Vec<clpt_glider::DecodedFile>,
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
}

/// The lessons, the one open and those solved, and the challenge.
pub(crate) struct Teaching {
    /// The lessons (built in or opened).
    pub(crate) lessons: Arc<crate::state::lessons::LessonBook>,
    /// The open lesson and those solved.
    pub(crate) progress: crate::state::lessons::LessonProgress,
    /// The "find the bias" challenge being played.
    pub(crate) challenge: Option<crate::state::lessons::Challenge>,
}

/// The scenario, its run and everything derived from them, in the order of
/// the pipeline: the document → the resolved inputs → prepared → run →
/// derived → jobs (a deployment feeds the document and the derived values).
pub struct Model {
    doc: Document,
    pub(crate) inputs: Inputs,
    prepared: Prepared,
    run: Run,
    derived: Derived,
    pub(crate) deployment: Deployment,
    /// The map and the Monte Carlo cloud (the pipeline's last stage).
    jobs: jobs::Jobs,
    pub(crate) teaching: Teaching,
    /// The last refusal and notice.
    pub(crate) messages: Messages,
    pub(crate) clock: Clock,
    pub(crate) uncertainty: Uncertainty,
    /// How often each stage ran.
    pub(crate) stage_runs: StageRuns,
}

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
            doc: Document {
                source_scenario: scenario.clone(),
                scenario,
                source: Source::Preset(id),
                revision: next_revision(),
                loads: 0,
                typed_places: 0,
                pending: None,
                dirty: false,
            },
            inputs: Inputs::default(),
            prepared,
            run,
            derived: Derived {
                bias_estimate: None,
                estimate_refine: Refine::Done,
                estimate_error: None,
                track: None,
                imported_fit: None,
                field_rms_m: None,
                fix_comparison: None,
            },
            deployment: Deployment::default(),
            jobs: jobs::Jobs::default(),
            teaching: Teaching {
                lessons: Arc::new(crate::state::lessons::LessonBook::built_in()),
                progress: Default::default(),
                challenge: None,
            },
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
            stage_runs: StageRuns::default(),
        };
        model.derive();
        model.clock.time_s = model.doc.scenario.duration_s * 0.5;
        model
    }

    /// How many times each stage of the pipeline has run.
    pub fn stage_runs(&self) -> StageRuns {
        self.stage_runs
    }

    /// The scenario being shown (always a valid one).
    pub fn scenario(&self) -> &Scenario {
        &self.doc.scenario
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
        self.inputs.resources.land.as_ref()
    }

    /// Where the scenario came from.
    pub fn source(&self) -> &Source {
        &self.doc.source
    }

    /// Changes with every accepted scenario change, and differs between
    /// models (so a view or the hook can tell that the scenario changed).
    pub fn revision(&self) -> u64 {
        self.doc.revision
    }

    /// Counts scenarios loaded from a source (preset, link, file, reset,
    /// restored state): views drop their edit buffers and refit when it changes.
    pub fn loads(&self) -> u64 {
        self.doc.loads
    }

    /// Counts markers placed at coordinates the user typed (a deployment's
    /// goal): the map refits when it changes, so what was typed is in view.
    pub fn typed_places(&self) -> u64 {
        self.doc.typed_places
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
        self.derived.bias_estimate.as_ref()
    }

    /// Why the bias estimate failed, when it did.
    pub fn estimate_error(&self) -> Option<&str> {
        self.derived.estimate_error.as_deref()
    }

    /// Whether the shown estimate is the linear fit waiting for Gauss–Newton.
    pub fn estimate_refining(&self) -> bool {
        self.derived.estimate_refine != Refine::Done
    }

    /// Runs the estimate's Gauss–Newton once a frame has passed without a
    /// change; returns whether another frame is needed for it.
    pub fn step_estimate(&mut self) -> bool {
        match self.derived.estimate_refine {
            Refine::Done => false,
            Refine::Changed => {
                self.derived.estimate_refine = Refine::Settling;
                true
            }
            Refine::Settling => {
                self.derived.estimate_refine = Refine::Done;
                // The Kalman estimate is already the best; only a linear fit waits for Gauss–Newton.
                if self
                    .derived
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
                self.derived.bias_estimate = est;
                self.derived.estimate_error = None;
            }
            Err(e) => {
                // The linear fit (if any) stays, and says it is one.
                self.derived.estimate_error = Some(format!("the bias estimate: {e}"));
            }
        }
    }

    /// The track's bias by Gauss–Newton from its linear fit (a settled frame's work).
    fn refine_track_bias(&mut self) {
        let Some(t) = self.derived.track.as_mut().filter(|t| t.comparison.bias.is_some()) else {
            return;
        };
        self.stage_runs.track_refinements += 1;
        if let Err(e) = t
            .comparison
            .refine_bias(&self.prepared, &self.run, self.doc.scenario.gps_noise_m)
        {
            self.derived
                .estimate_error
                .get_or_insert_with(|| format!("the track's bias (the linear fit is shown): {e}"));
        }
    }

    /// The imported glider track, if any.
    pub fn track(&self) -> Option<&ImportedTrack> {
        self.derived.track.as_ref()
    }

    /// The harmonic fit of an imported flow-error series, if any.
    pub fn imported_fit(&self) -> Option<&ImportedFit> {
        self.derived.imported_fit.as_ref()
    }

    /// The field case's RMS figures while the field-case preset is shown unchanged.
    pub fn field_rms_m(&self) -> Option<&FieldRms> {
        self.derived.field_rms_m.as_ref()
    }

    /// The last ocean-model file opened, and what it holds.
    pub fn ocean_file(&self) -> Option<&crate::state::ocean::OceanModelFile> {
        self.inputs.ocean.as_ref()
    }

    /// The glider deployment opened, if any.
    pub fn glider(&self) -> Option<&crate::state::ocean::GliderDeployment> {
        self.deployment.glider.as_ref()
    }

    /// The Monte Carlo ensemble being computed or done.
    pub fn ensemble(&self) -> Option<&EnsembleJob> {
        self.jobs.ensemble()
    }

    /// The predictability map being computed or done.
    pub fn map(&self) -> Option<&clpt_engine::studies::predictability::Map> {
        self.jobs.map()
    }

    /// The time the map's last slice took on this thread, ms ([`jobs::Jobs::map_slice_ms`]).
    pub fn map_slice_ms(&self) -> Option<f64> {
        self.jobs.map_slice_ms()
    }

    /// Why the last map request was refused, if it was.
    pub fn map_error(&self) -> Option<&str> {
        self.jobs.map_error()
    }

    /// Whether the map worker computes the current map.
    pub fn map_in_worker(&self) -> bool {
        self.jobs.map_in_worker()
    }

    /// Whether the map worker computes the current Monte Carlo ensemble.
    pub fn ensemble_in_worker(&self) -> bool {
        self.jobs.ensemble_in_worker()
    }

    /// Why the map worker stopped or could not start, if it did.
    pub fn map_worker_error(&self) -> Option<&str> {
        self.jobs.map_worker_error()
    }

    /// Computes maps and the Monte Carlo in a worker ([`jobs::Jobs::use_map_worker`]).
    pub fn use_map_worker(
        &mut self,
        spawn: crate::state::map_worker::SpawnMapWorker,
        wake: crate::state::map_worker::Wake,
    ) {
        self.jobs.use_map_worker(spawn, wake);
    }

    /// Advances the map by a frame ([`jobs::Jobs::step_map`]); returns whether another frame is needed now.
    pub fn step_map(&mut self) -> bool {
        self.jobs.step_map()
    }

    /// Advances the ensemble by a frame ([`jobs::Jobs::step_ensemble`]); returns whether another frame is needed now.
    pub fn step_ensemble(&mut self) -> bool {
        let inputs = job_inputs!(self);
        self.jobs.step_ensemble(&inputs)
    }

    /// Starts a predictability map of the current scenario over `spec`
    /// (replacing one being computed); a refused spec is named.
    pub(crate) fn start_map(&mut self, spec: clpt_engine::studies::predictability::MapSpec) {
        let inputs = job_inputs!(self);
        self.jobs.start_map(&inputs, spec);
    }

    /// Drops the map.
    pub(crate) fn cancel_map(&mut self) {
        self.jobs.cancel_map();
    }

    /// Starts the Monte Carlo ensemble again for the current scenario (or drops it).
    pub(crate) fn restart_ensemble(&mut self) {
        let inputs = job_inputs!(self);
        self.jobs.restart_ensemble(&inputs);
    }

    /// The ensemble's member positions at the snapshot nearest the time cursor,
    /// as CSV (`member,t_s,x_m,y_m`).
    pub fn ensemble_csv(&self) -> Option<String> {
        self.jobs.ensemble_csv(&self.run, self.clock.time_s)
    }

    /// The names of the model files a waiting scenario needs, if one waits.
    pub fn waiting_for(&self) -> Vec<String> {
        self.doc.pending.as_ref().map_or(Vec::new(), |(_, s)| {
            crate::state::ocean::netcdf_sources(s)
                .into_iter()
                .map(|src| src.path)
                .filter(|p| !self.inputs.files.contains_key(p))
                .collect()
        })
    }

    /// Whether something worth saving changed since [`Model::mark_saved`].
    pub fn is_dirty(&self) -> bool {
        self.doc.dirty
    }

    /// Records that something worth saving changed.
    pub(crate) fn mark_changed(&mut self) {
        self.doc.dirty = true;
    }

    /// Records that the state was saved.
    pub fn mark_saved(&mut self) {
        self.doc.dirty = false;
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

    /// Replaces the scenario if it is valid and simulates; otherwise keeps the
    /// last good one and records why. Returns whether it was accepted.
    pub(crate) fn set_scenario(&mut self, mut candidate: Scenario) -> bool {
        self.keep_deployment_description_true(&mut candidate);
        if let Err(e) = self.resolve_flows(&candidate) {
            self.messages.error = Some(e);
            return false;
        }
        self.stage_runs.prepares += 1;
        let computed = candidate
            .prepare_with(&self.inputs.resources)
            .map_err(clpt_engine::EngineError::from)
            .and_then(|p| {
                self.stage_runs.simulations += 1;
                clpt_engine::simulation::simulate::simulate_prepared(&p).map(|run| (p, run))
            });
        match computed {
            Ok((prepared, run)) => {
                self.doc.scenario = candidate;
                self.prepared = prepared;
                self.run = run;
                self.messages.error = None;
                self.derived.field_rms_m = None;
                self.doc.revision = next_revision();
                self.doc.dirty = true;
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
        self.doc.source_scenario = self.doc.scenario.clone();
        self.doc.source = source;
        self.doc.loads += 1;
        // What was loaded replaces a scenario that was waiting for its files.
        self.doc.pending = None;
        // A new scenario ends a challenge (its fixes belong to the old one).
        if self.teaching.challenge.take().is_some() {
            self.clear_track();
        }
        self.clock.time_s = self.doc.scenario.duration_s * 0.5;
        if matches!(self.doc.source, Source::Lesson { .. }) {
            // A lesson starts at t = 0: its tasks are about what happens as it plays.
            self.clock.time_s = 0.0;
            self.clock.playing = false;
        }
        if self.doc.source == Source::Preset(PresetId::FieldCase) && self.doc.scenario == PresetId::FieldCase.scenario()
        {
            use clpt_engine::studies::field::{DEFAULT_SEEDS, field_statistics};
            // The preset's seed is one of the distribution's: its row is the run shown, computed once.
            self.derived.field_rms_m = field_statistics(1..=DEFAULT_SEEDS).ok().and_then(|over_seeds| {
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
        self.doc.scenario == self.doc.source_scenario
    }

    /// Goes back to the scenario as its source gave it.
    pub(crate) fn reset(&mut self) -> bool {
        let scenario = match &self.doc.source {
            Source::Preset(id) => id.scenario(),
            _ => self.doc.source_scenario.clone(),
        };
        self.load_or_wait(self.doc.source.clone(), scenario)
    }

    /// Restores a session's source and time after its scenario was accepted.
    pub(crate) fn restored(&mut self, source: Source, source_scenario: Scenario, time_s: f64) {
        self.doc.source = source;
        self.doc.source_scenario = source_scenario;
        self.clock.time_s = time_s.clamp(0.0, self.doc.scenario.duration_s);
        self.doc.dirty = false;
    }

    /// Takes the coastline into use: the scenario is prepared again with it
    /// (its start, goal and transect end must be in the water; vehicles
    /// strand at the coast). If it is refused the scenario stays as it was,
    /// without land, until an edit puts it in the water, and a notice says so.
    pub(crate) fn set_land(&mut self, asset: crate::state::land_asset::LandAsset) {
        self.inputs.resources.land = Some(asset.land);
        self.inputs.land_bytes = Some(asset.bytes);
        let scale = self
            .inputs
            .resources
            .land
            .as_ref()
            .map_or(String::new(), |l| l.scale_name());
        // Land arriving is not a new input: an earlier refusal stays on screen,
        // and the scenario (unchanged) need not be saved again.
        let (earlier, was_dirty) = (self.messages.error.take(), self.doc.dirty);
        if self.set_scenario(self.doc.scenario.clone()) {
            self.messages.error = earlier;
            self.doc.dirty = was_dirty;
            return;
        }
        let why = std::mem::replace(&mut self.messages.error, earlier).unwrap_or_default();
        self.messages.notice = Some(format!(
            "Natural Earth {scale} land loaded, but {why}; the scenario runs without land until it is in the water."
        ));
    }

    /// Forgets the imported track.
    pub(crate) fn clear_track(&mut self) {
        self.derived.track = None;
    }

    /// Imports a glider track's fixes and compares them with the run.
    pub(crate) fn set_track(&mut self, fixes: Vec<TrackFix>) -> &ImportedTrack {
        let comparison = self.compare_with_run(&fixes);
        self.refine_track_bias_later(comparison.bias.is_some());
        self.derived.track.insert(ImportedTrack { fixes, comparison })
    }

    /// A track's linear bias fit (when it has one) is refined by Gauss–Newton
    /// once a frame passes without a change, with the shown estimate
    /// ([`Self::step_estimate`]).
    fn refine_track_bias_later(&mut self, has_fit: bool) {
        if has_fit && self.derived.estimate_refine == Refine::Done {
            self.derived.estimate_refine = Refine::Changed;
        }
    }

    /// A track's fixes compared with the run — none of them when the run is a
    /// deployment's whose goal is not known yet.
    fn compare_with_run(&self, fixes: &[TrackFix]) -> clpt_engine::estimation::track::TrackComparison {
        use clpt_engine::estimation::track::{NotThisRun, TrackComparison, compare_track};
        if self.deployment_run().is_some_and(|d| d.goal_from.is_none()) {
            return TrackComparison::refused(NotThisRun::GoalUnknown, fixes.len());
        }
        compare_track(&self.run, fixes, self.doc.scenario.gps_noise_m)
    }

    /// Keeps a harmonic fit of an imported series.
    pub(crate) fn set_imported_fit(&mut self, name: String, fit: HarmonicFit) {
        self.derived.imported_fit = Some(ImportedFit { name, fit });
    }

    /// What depends on the run: the bias estimate, the track comparison, the
    /// time cursor's range and the ensemble.
    fn derive(&mut self) {
        self.stage_runs.derives += 1;
        self.derived.fix_comparison = None;
        self.start_estimate();
        if let Some(comparison) = self.derived.track.as_ref().map(|t| self.compare_with_run(&t.fixes))
            && let Some(t) = &mut self.derived.track
        {
            t.comparison = comparison;
        }
        self.refine_track_bias_later(self.derived.track.as_ref().is_some_and(|t| t.comparison.bias.is_some()));
        self.refresh_glider_flow_error();
        self.clock.time_s = self.clock.time_s.clamp(0.0, self.doc.scenario.duration_s);
        let inputs = job_inputs!(self);
        self.jobs.restart(&inputs);
    }

    /// The bias estimate for a new run or estimator (either steering: the
    /// linear fit's `M` and Gauss–Newton's noise feedback follow the glider's
    /// own; the Kalman filter's dives take whatever it held). Gauss–Newton waits for a settled frame
    /// ([`Self::step_estimate`]); until then the linear fit shows.
    pub(crate) fn start_estimate(&mut self) {
        use clpt_engine::estimation::shown::{Estimator, linear_estimate};
        self.derived.estimate_error = None;
        self.derived.estimate_refine = Refine::Done;
        self.derived.bias_estimate = None;
        if self.doc.scenario.surfacing_period_s.is_none() {
            return;
        }
        match self.uncertainty.estimator {
            Estimator::Constant => {
                self.derived.bias_estimate = linear_estimate(&self.run, self.doc.scenario.gps_noise_m);
                if self.derived.bias_estimate.is_some() {
                    self.derived.estimate_refine = Refine::Changed;
                }
            }
            Estimator::GaussMarkov { .. } => self.refine_estimate(),
        }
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
