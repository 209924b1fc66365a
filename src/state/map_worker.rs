//! The predictability map and the Monte Carlo cloud off the main thread. A
//! worker — a Web Worker that runs this app's own wasm in the browser
//! (`web/map_worker.js`), a thread on the desktop — computes the map and the
//! ensemble the model asked for and sends their values back in order; the
//! model merges them each frame, so the frames only pay for the merge and the
//! work runs at the kernel's speed instead of a few milliseconds of it per frame.
//!
//! Requests and answers cross as JSON (plus the bytes of the coastline and of
//! the model files), so both workers run the same code, [`WorkerState`], and
//! the native tests check it: values computed by a worker are the values the
//! main thread computes. A newer request replaces the one being worked on
//! (answers carry its generation; the model drops stale ones), and a worker
//! that fails leaves the map to the main thread's slices.

use std::collections::BTreeMap;
use std::sync::Arc;

use clpt_engine::Resources;
use clpt_engine::land::Land;
use clpt_engine::scenario::Scenario;
use clpt_engine::studies::predictability::{Map, MapSpec};

/// The time a worker computes before it reports the values and looks for a
/// newer request, ms.
pub const WORKER_TICK_MS: f64 = 25.0;

/// What the model asks of its map worker.
#[derive(Debug, Clone)]
pub enum ToWorker {
    /// The coastline asset's bytes (`assets/coast/land-*.bin`).
    Land(Arc<Vec<u8>>),
    /// A model file's bytes, by the name scenarios refer to it by.
    File {
        /// The file's name (a scenario's `netcdf.path`).
        name: String,
        /// The file's bytes.
        bytes: Arc<Vec<u8>>,
    },
    /// Compute the map of `scenario` over `spec`, as generation `generation`;
    /// with the coastline last sent when `with_land`.
    Start {
        /// Which request this is (answers carry it).
        generation: u64,
        /// The scenario the cells vary.
        scenario: Box<Scenario>,
        /// Region, resolution, metric.
        spec: MapSpec,
        /// Whether the cells are prepared with the coastline.
        with_land: bool,
    },
    /// Stop computing the map.
    Cancel,
    /// Compute the Monte Carlo ensemble `spec` of `scenario`, as generation `generation`.
    StartEnsemble {
        /// Which request this is (answers carry it).
        generation: u64,
        /// The scenario.
        scenario: Box<Scenario>,
        /// Whether it is prepared with the coastline.
        with_land: bool,
        /// Members, bias spread, seed, snapshots.
        spec: EnsembleSpec,
    },
    /// Stop computing the ensemble.
    CancelEnsemble,
}

/// A Monte Carlo ensemble: `members` members whose biases are drawn from
/// `N(mean, σ² I)` about the scenario's mean bias (member `i`'s from `seed`
/// and `i` alone), their positions kept at the run's samples `snapshots`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EnsembleSpec {
    /// Members.
    pub members: usize,
    /// σ of each bias component, m/s.
    pub bias_std_m_s: f64,
    /// Seed of the members' biases.
    pub seed: u64,
    /// Sample indices of the snapshots.
    pub snapshots: Vec<usize>,
}

/// A request's JSON part as it crosses to a Web Worker (the bytes go beside it).
#[derive(Debug, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
enum Header {
    Land,
    File {
        name: String,
    },
    Start {
        generation: u64,
        scenario: serde_json::Value,
        spec: MapSpec,
        with_land: bool,
    },
    Cancel,
    StartEnsemble {
        generation: u64,
        scenario: serde_json::Value,
        with_land: bool,
        spec: EnsembleSpec,
    },
    CancelEnsemble,
}

impl ToWorker {
    /// The request as JSON and, for the coastline and model files, its bytes.
    pub fn encode(&self) -> (String, Option<Arc<Vec<u8>>>) {
        let (header, bytes) = match self {
            Self::Land(bytes) => (Header::Land, Some(bytes.clone())),
            Self::File { name, bytes } => (Header::File { name: name.clone() }, Some(bytes.clone())),
            Self::Start {
                generation,
                scenario,
                spec,
                with_land,
            } => (
                Header::Start {
                    generation: *generation,
                    scenario: serde_json::to_value(scenario.as_ref()).unwrap_or_default(),
                    spec: *spec,
                    with_land: *with_land,
                },
                None,
            ),
            Self::Cancel => (Header::Cancel, None),
            Self::StartEnsemble {
                generation,
                scenario,
                with_land,
                spec,
            } => (
                Header::StartEnsemble {
                    generation: *generation,
                    scenario: serde_json::to_value(scenario.as_ref()).unwrap_or_default(),
                    with_land: *with_land,
                    spec: spec.clone(),
                },
                None,
            ),
            Self::CancelEnsemble => (Header::CancelEnsemble, None),
        };
        (serde_json::to_string(&header).unwrap_or_default(), bytes)
    }

    /// The request [`ToWorker::encode`] wrote; an unreadable one is named.
    pub fn decode(json: &str, bytes: Option<Vec<u8>>) -> Result<Self, String> {
        let header: Header = serde_json::from_str(json).map_err(|e| format!("map worker request: {e}"))?;
        let bytes = || bytes.map(Arc::new).ok_or("map worker request: the bytes are missing");
        let scenario = |v: serde_json::Value| {
            Scenario::from_json(&v.to_string())
                .map(Box::new)
                .map_err(|e| e.to_string())
        };
        Ok(match header {
            Header::Land => Self::Land(bytes()?),
            Header::File { name } => Self::File { name, bytes: bytes()? },
            Header::Start {
                generation,
                scenario: scenario_json,
                spec,
                with_land,
            } => Self::Start {
                generation,
                scenario: scenario(scenario_json)?,
                spec,
                with_land,
            },
            Header::Cancel => Self::Cancel,
            Header::StartEnsemble {
                generation,
                scenario: scenario_json,
                with_land,
                spec,
            } => Self::StartEnsemble {
                generation,
                scenario: scenario(scenario_json)?,
                with_land,
                spec,
            },
            Header::CancelEnsemble => Self::CancelEnsemble,
        })
    }
}

/// What a map worker answers.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum FromWorker {
    /// The values of cells `first..first + values.len()` of request `generation`.
    Values {
        /// The request.
        generation: u64,
        /// The first cell's index (`iy · nx + ix`).
        first: usize,
        /// The cells' values, m (none where a cell has no value).
        values: Vec<Option<f64>>,
    },
    /// Request `generation` could not be computed: why.
    Failed {
        /// The request.
        generation: u64,
        /// Why, naming the field where one is at fault.
        error: String,
    },
    /// Members `first..first + n` of ensemble request `generation`: their
    /// positions (east, north, m) at each snapshot.
    Members {
        /// The request.
        generation: u64,
        /// The first member's index.
        first: usize,
        /// Per snapshot, the members' east and north positions, m.
        positions: Vec<(Vec<f64>, Vec<f64>)>,
    },
    /// Ensemble request `generation` could not be computed: why.
    EnsembleFailed {
        /// The request.
        generation: u64,
        /// Why.
        error: String,
    },
    /// The worker cannot compute anything (it did not start, or stopped on an internal error).
    Broken {
        /// Why.
        error: String,
    },
}

impl FromWorker {
    /// The answer as JSON.
    pub fn encode(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }

    /// The answer [`FromWorker::encode`] wrote; an unreadable one is named.
    pub fn decode(json: &str) -> Result<Self, String> {
        serde_json::from_str(json).map_err(|e| format!("map worker answer: {e}"))
    }
}

/// The resolved model grids of a worker and the scenario they were resolved for.
type Flows = (crate::state::ocean::FlowsKey, clpt_engine::flows::flow::FlowGrids);

/// A Monte Carlo ensemble being computed by a worker.
struct EnsembleWork {
    generation: u64,
    prepared: clpt_engine::scenario::Prepared,
    run: clpt_engine::Run,
    mean: clpt_engine::Vec2,
    cov: clpt_engine::Mat2,
    seed: u64,
    snapshots: Vec<usize>,
    total: usize,
    done: usize,
    /// Members of the next batch, sized from the clock.
    batch: usize,
}

/// A map worker's state: what it was sent, the map and the ensemble it computes.
#[derive(Default)]
pub struct WorkerState {
    land: Option<Result<Arc<Land>, String>>,
    /// The coastline indexed for the maps so far (a map restarted over the same
    /// region indexes nothing again).
    land_indexes: clpt_engine::LandIndexes,
    files: BTreeMap<String, Arc<Vec<u8>>>,
    flows: Option<Flows>,
    /// The latest request, not yet begun.
    pending: Option<(u64, Box<Scenario>, MapSpec, bool)>,
    /// The map being computed.
    job: Option<(u64, Map)>,
    /// The time a run is expected to take, ms (the slices' [`crate::state::jobs::next_run_ms`]).
    run_ms: Option<f64>,
    /// The latest ensemble request, not yet begun, and the ensemble being computed.
    ensemble_pending: Option<(u64, Box<Scenario>, bool, EnsembleSpec)>,
    ensemble: Option<EnsembleWork>,
    /// Whether the next tick goes to the ensemble when both compute.
    ensemble_turn: bool,
}

impl WorkerState {
    /// Takes a request: the coastline and files are kept for later maps; a
    /// map request replaces the one being computed.
    pub fn receive(&mut self, msg: ToWorker) {
        match msg {
            ToWorker::Land(bytes) => {
                self.land = Some(Land::from_bytes(&bytes).map(Arc::new).map_err(|e| e.to_string()));
            }
            ToWorker::File { name, bytes } => {
                self.files.insert(name, bytes);
                self.flows = None;
            }
            ToWorker::Start {
                generation,
                scenario,
                spec,
                with_land,
            } => {
                self.job = None;
                self.pending = Some((generation, scenario, spec, with_land));
            }
            ToWorker::Cancel => {
                self.job = None;
                self.pending = None;
            }
            ToWorker::StartEnsemble {
                generation,
                scenario,
                with_land,
                spec,
            } => {
                self.ensemble = None;
                self.ensemble_pending = Some((generation, scenario, with_land, spec));
            }
            ToWorker::CancelEnsemble => {
                self.ensemble = None;
                self.ensemble_pending = None;
            }
        }
    }

    /// Takes a request as it crossed ([`ToWorker::encode`]'s JSON and bytes);
    /// the answer to send at once for one it cannot read. A map or Monte Carlo
    /// request whose scenario it cannot read is refused for that request alone
    /// (`Failed`, `EnsembleFailed`: the model computes that one in its frames
    /// and sends the next ones here again), after dropping the work it replaces;
    /// anything else unreadable answers `Broken`.
    pub fn receive_encoded(&mut self, json: &str, bytes: Option<Vec<u8>>) -> Option<FromWorker> {
        let error = match ToWorker::decode(json, bytes) {
            Ok(msg) => {
                self.receive(msg);
                return None;
            }
            Err(error) => error,
        };
        Some(match serde_json::from_str::<Header>(json) {
            Ok(Header::Start { generation, .. }) => {
                self.receive(ToWorker::Cancel);
                FromWorker::Failed {
                    generation,
                    error: format!("the map worker could not read the scenario: {error}"),
                }
            }
            Ok(Header::StartEnsemble { generation, .. }) => {
                self.receive(ToWorker::CancelEnsemble);
                FromWorker::EnsembleFailed {
                    generation,
                    error: format!("the map worker could not read the scenario: {error}"),
                }
            }
            _ => FromWorker::Broken { error },
        })
    }

    /// True when there is nothing to compute.
    pub fn is_idle(&self) -> bool {
        self.job.is_none() && self.pending.is_none() && self.ensemble.is_none() && self.ensemble_pending.is_none()
    }

    /// Computes about `budget_ms` of the map or the ensemble (taking turns
    /// when both compute) and returns the new values (or why they cannot be
    /// computed); nothing when idle.
    pub fn tick(&mut self, budget_ms: f64) -> Option<FromWorker> {
        let map_waits = self.job.is_some() || self.pending.is_some();
        let ensemble_waits = self.ensemble.is_some() || self.ensemble_pending.is_some();
        self.ensemble_turn = !self.ensemble_turn;
        if ensemble_waits && (self.ensemble_turn || !map_waits) {
            return self.tick_ensemble(budget_ms);
        }
        self.tick_map(budget_ms)
    }

    /// A tick of the ensemble.
    fn tick_ensemble(&mut self, budget_ms: f64) -> Option<FromWorker> {
        if let Some((generation, scenario, with_land, spec)) = self.ensemble_pending.take() {
            match self.begin_ensemble(generation, &scenario, with_land, spec) {
                Ok(work) => self.ensemble = Some(work),
                Err(error) => return Some(FromWorker::EnsembleFailed { generation, error }),
            }
        }
        let work = self.ensemble.as_mut()?;
        let (first, n) = (work.done, work.batch.min(work.total - work.done));
        let started = web_time::Instant::now();
        let result = clpt_engine::estimation::uncertainty::monte_carlo_members(
            &work.prepared,
            &work.run,
            first..first + n,
            work.mean,
            &work.cov,
            work.seed,
            &work.snapshots,
        );
        work.batch = crate::state::jobs::next_slice_cells(n, started.elapsed().as_secs_f64() * 1000.0, budget_ms);
        let generation = work.generation;
        let answer = match result {
            Ok(mc) => {
                work.done += n;
                FromWorker::Members {
                    generation,
                    first,
                    positions: mc.snapshot_positions_m,
                }
            }
            Err(e) => {
                self.ensemble = None;
                return Some(FromWorker::EnsembleFailed {
                    generation,
                    error: e.to_string(),
                });
            }
        };
        if work.done >= work.total {
            self.ensemble = None;
        }
        Some(answer)
    }

    /// The ensemble of a request, prepared with what was sent, its virtual run simulated.
    fn begin_ensemble(
        &mut self,
        generation: u64,
        scenario: &Scenario,
        with_land: bool,
        spec: EnsembleSpec,
    ) -> Result<EnsembleWork, String> {
        if spec.members == 0 {
            return Err("an ensemble of 0 members".into());
        }
        let mean = crate::state::jobs::bias_mean(scenario).ok_or("the scenario's bias has no mean")?;
        let resources = self.resources(scenario, with_land)?;
        let prepared = scenario.prepare_with(&resources).map_err(|e| e.to_string())?;
        let run = clpt_engine::simulation::simulate::simulate_prepared(&prepared).map_err(|e| e.to_string())?;
        let steps = run.len().max(1);
        Ok(EnsembleWork {
            generation,
            prepared,
            run,
            mean,
            cov: clpt_engine::Mat2::identity() * spec.bias_std_m_s * spec.bias_std_m_s,
            seed: spec.seed,
            snapshots: spec.snapshots,
            total: spec.members,
            done: 0,
            // About a millisecond of work at ~50 M vehicle-steps/s; then from the clock.
            batch: (50_000 / steps).max(1),
        })
    }

    /// A tick of the map.
    fn tick_map(&mut self, budget_ms: f64) -> Option<FromWorker> {
        if let Some((generation, scenario, spec, with_land)) = self.pending.take() {
            match self.begin(&scenario, spec, with_land) {
                Ok(map) => self.job = Some((generation, map)),
                Err(error) => return Some(FromWorker::Failed { generation, error }),
            }
        }
        let (generation, map) = self.job.as_mut()?;
        let first = map.values.len();
        let started = web_time::Instant::now();
        loop {
            // A slice at a time, so the estimate follows the runs' cost.
            let runs = self.run_ms.map_or(1.0, |ms| (0.2 * budget_ms / ms).clamp(1.0, 1e9)) as usize;
            let t0 = web_time::Instant::now();
            let done = map.compute_runs(runs);
            self.run_ms = crate::state::jobs::next_run_ms(self.run_ms, done, t0.elapsed().as_secs_f64() * 1000.0);
            if map.is_done() || started.elapsed().as_secs_f64() * 1000.0 >= budget_ms {
                break;
            }
        }
        let answer = FromWorker::Values {
            generation: *generation,
            first,
            values: map.values[first..].to_vec(),
        };
        if map.is_done() {
            self.job = None;
        }
        Some(answer)
    }

    /// The map of a request, prepared with what was sent.
    fn begin(&mut self, scenario: &Scenario, spec: MapSpec, with_land: bool) -> Result<Map, String> {
        let resources = self.resources(scenario, with_land)?;
        Map::with_resources(scenario, spec, resources).map_err(|e| e.to_string())
    }

    /// What `scenario` is prepared with: the coastline sent (when `with_land`)
    /// and its model files' grids (resolved again only when it needs others).
    fn resources(&mut self, scenario: &Scenario, with_land: bool) -> Result<Resources, String> {
        let land = match (&self.land, with_land) {
            (_, false) => None,
            (Some(Ok(land)), true) => Some(land.clone()),
            (Some(Err(e)), true) => return Err(format!("the coastline: {e}")),
            (None, true) => return Err("the coastline was not sent to the map worker".into()),
        };
        let key = crate::state::ocean::flows_key(scenario);
        let flows = match self.flows.take() {
            Some((k, flows)) if k == key => flows,
            _ if crate::state::ocean::netcdf_sources(scenario).is_empty() => Default::default(),
            _ => {
                let files = &self.files;
                clpt_ocean::resolve(scenario, &mut |path: &str| {
                    files
                        .get(path)
                        .map(|b| b.to_vec())
                        .ok_or_else(|| format!("the ocean-model file {path:?} was not sent to the map worker"))
                })
                .map_err(|e| e.to_string())?
                .flows
            }
        };
        self.flows = Some((key, flows.clone()));
        Ok(Resources {
            flows,
            land,
            land_indexes: self.land_indexes.clone(),
        })
    }
}

/// The model's side of a map worker.
pub trait MapWorker {
    /// Sends a request; an error means the worker is gone.
    fn post(&mut self, msg: ToWorker) -> Result<(), String>;
    /// The answers that arrived since the last call, in order.
    fn take(&mut self) -> Vec<FromWorker>;
    /// Why the worker stopped working, once it has.
    fn broken(&self) -> Option<String>;
}

/// What a map worker calls when an answer arrives (the app: ask egui for a frame).
pub type Wake = Arc<dyn Fn() + Send + Sync>;

/// Starts a map worker that calls the [`Wake`] on each answer, or says why there is none.
pub type SpawnMapWorker = fn(Wake) -> Result<Box<dyn MapWorker>, String>;

/// A map worker on a thread of its own (the desktop app and the native tests;
/// on wasm32 without threads it does not start, and says so).
pub struct ThreadWorker {
    to: std::sync::mpsc::Sender<(String, Option<Vec<u8>>)>,
    from: std::sync::mpsc::Receiver<String>,
    broken: Option<String>,
}

impl ThreadWorker {
    /// Starts the thread. Requests and answers cross encoded, as they cross to a Web Worker.
    pub fn spawn(wake: Wake) -> Result<Box<dyn MapWorker>, String> {
        use std::sync::mpsc::{TryRecvError, channel};
        let (to, requests) = channel::<(String, Option<Vec<u8>>)>();
        let (answers, from) = channel::<String>();
        std::thread::Builder::new()
            .name("clpt-map-worker".into())
            .spawn(move || {
                let mut state = WorkerState::default();
                loop {
                    let next = if state.is_idle() {
                        requests.recv().map_err(|_| TryRecvError::Disconnected)
                    } else {
                        requests.try_recv()
                    };
                    match next {
                        Ok((json, bytes)) => {
                            // As the Web Worker does: the model then leaves that work to its frames.
                            if let Some(refusal) = state.receive_encoded(&json, bytes) {
                                if answers.send(refusal.encode()).is_err() {
                                    return;
                                }
                                wake();
                            }
                        }
                        Err(TryRecvError::Disconnected) => return,
                        Err(TryRecvError::Empty) => {
                            if let Some(answer) = state.tick(WORKER_TICK_MS) {
                                if answers.send(answer.encode()).is_err() {
                                    return;
                                }
                                wake();
                            }
                        }
                    }
                }
            })
            .map_err(|e| format!("the map worker thread could not start: {e}"))?;
        Ok(Box::new(Self { to, from, broken: None }))
    }
}

impl MapWorker for ThreadWorker {
    fn post(&mut self, msg: ToWorker) -> Result<(), String> {
        let (json, bytes) = msg.encode();
        self.to
            .send((json, bytes.map(|b| b.to_vec())))
            .map_err(|_| "the map worker thread stopped".to_string())
            .inspect_err(|e| self.broken = Some(e.clone()))
    }

    fn take(&mut self) -> Vec<FromWorker> {
        let mut out = Vec::new();
        loop {
            match self.from.try_recv() {
                Ok(json) => match FromWorker::decode(&json) {
                    Ok(answer) => out.push(answer),
                    Err(e) => self.broken = Some(e),
                },
                Err(std::sync::mpsc::TryRecvError::Empty) => return out,
                Err(std::sync::mpsc::TryRecvError::Disconnected) => {
                    self.broken
                        .get_or_insert_with(|| "the map worker thread stopped".into());
                    return out;
                }
            }
        }
    }

    fn broken(&self) -> Option<String> {
        self.broken.clone()
    }
}

/// The browser's map worker: `web/map_worker.js`, a module Web Worker that
/// loads this app's wasm and calls [`web::worker_receive`] and
/// [`web::worker_tick`] (exported by the app's binary).
#[cfg(target_arch = "wasm32")]
pub mod web {
    use std::cell::RefCell;
    use std::rc::Rc;

    use wasm_bindgen::JsCast as _;
    use wasm_bindgen::prelude::*;

    use super::{FromWorker, MapWorker, ToWorker, WORKER_TICK_MS, WorkerState};

    /// The worker's script, beside the page (Trunk copies it from `web/`).
    const SCRIPT: &str = "map_worker.js";

    /// The page's side of the Web Worker.
    pub struct WebWorker {
        worker: web_sys::Worker,
        inbox: Rc<RefCell<Vec<String>>>,
        broken: Rc<RefCell<Option<String>>>,
        _on_message: Closure<dyn FnMut(web_sys::MessageEvent)>,
        _on_error: Closure<dyn FnMut(web_sys::Event)>,
    }

    impl WebWorker {
        /// Starts the worker (it loads the wasm while the page goes on).
        pub fn spawn(wake: super::Wake) -> Result<Box<dyn MapWorker>, String> {
            let options = web_sys::WorkerOptions::new();
            options.set_type(web_sys::WorkerType::Module);
            let worker = web_sys::Worker::new_with_options(SCRIPT, &options)
                .map_err(|e| format!("the map worker {SCRIPT} could not start: {e:?}"))?;
            let inbox: Rc<RefCell<Vec<String>>> = Rc::default();
            let broken: Rc<RefCell<Option<String>>> = Rc::default();
            let on_message = {
                let (inbox, wake) = (inbox.clone(), wake.clone());
                Closure::<dyn FnMut(web_sys::MessageEvent)>::new(move |e: web_sys::MessageEvent| {
                    if let Some(json) = e.data().as_string() {
                        inbox.borrow_mut().push(json);
                    }
                    wake();
                })
            };
            let on_error = {
                let broken = broken.clone();
                Closure::<dyn FnMut(web_sys::Event)>::new(move |e: web_sys::Event| {
                    let what = e
                        .dyn_ref::<web_sys::ErrorEvent>()
                        .map_or_else(|| "it could not load".to_string(), |e| e.message());
                    broken
                        .borrow_mut()
                        .get_or_insert(format!("the map worker {SCRIPT} failed: {what}"));
                    wake();
                })
            };
            worker.set_onmessage(Some(on_message.as_ref().unchecked_ref()));
            worker.set_onerror(Some(on_error.as_ref().unchecked_ref()));
            // The page's compiled wasm module: the worker instantiates it
            // instead of fetching and compiling the file again.
            let first = js_sys::Object::new();
            js_sys::Reflect::set(&first, &"module".into(), &wasm_bindgen::module())
                .and_then(|_| worker.post_message(&first))
                .map_err(|e| format!("the map worker {SCRIPT} could not be sent the wasm: {e:?}"))?;
            Ok(Box::new(Self {
                worker,
                inbox,
                broken,
                _on_message: on_message,
                _on_error: on_error,
            }))
        }
    }

    impl Drop for WebWorker {
        fn drop(&mut self) {
            self.worker.set_onmessage(None);
            self.worker.set_onerror(None);
            self.worker.terminate();
        }
    }

    impl MapWorker for WebWorker {
        fn post(&mut self, msg: ToWorker) -> Result<(), String> {
            let (json, bytes) = msg.encode();
            let message = js_sys::Object::new();
            let set = |key: &str, value: &JsValue| js_sys::Reflect::set(&message, &key.into(), value).map(|_| ());
            let posted = set("json", &json.into()).and_then(|()| match bytes {
                Some(bytes) => {
                    // The copy's buffer is handed over to the worker, not copied again.
                    let array = js_sys::Uint8Array::from(bytes.as_slice());
                    set("bytes", &array)?;
                    self.worker
                        .post_message_with_transfer(&message, &js_sys::Array::of1(&array.buffer()))
                }
                None => self.worker.post_message(&message),
            });
            posted.map_err(|e| {
                let error = format!("the map worker refused a request: {e:?}");
                *self.broken.borrow_mut() = Some(error.clone());
                error
            })
        }

        fn take(&mut self) -> Vec<FromWorker> {
            let answers: Vec<String> = std::mem::take(&mut *self.inbox.borrow_mut());
            answers
                .iter()
                .filter_map(|json| {
                    FromWorker::decode(json)
                        .inspect_err(|e| {
                            self.broken.borrow_mut().get_or_insert(e.clone());
                        })
                        .ok()
                })
                .collect()
        }

        fn broken(&self) -> Option<String> {
            self.broken.borrow().clone()
        }
    }

    thread_local! {
        /// The worker's state, in the worker's instance of the wasm.
        static STATE: RefCell<WorkerState> = RefCell::default();
    }

    /// In the worker: takes a request ([`ToWorker::encode`]'s JSON and bytes);
    /// the refusal of an unreadable one as JSON ([`WorkerState::receive_encoded`]).
    pub fn worker_receive(json: &str, bytes: Option<Vec<u8>>) -> Option<String> {
        STATE
            .with_borrow_mut(|s| s.receive_encoded(json, bytes))
            .map(|a| a.encode())
    }

    /// In the worker: computes about [`WORKER_TICK_MS`] of the map; the answer
    /// to post as JSON, or none when there is nothing to compute.
    pub fn worker_tick() -> Option<String> {
        STATE.with_borrow_mut(|s| s.tick(WORKER_TICK_MS)).map(|a| a.encode())
    }
}
