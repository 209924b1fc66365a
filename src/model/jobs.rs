//! The pipeline's last stage: the predictability map and the Monte Carlo
//! cloud, computed a slice per frame or in the map worker. It is given the
//! earlier stages as plain values ([`JobInputs`]), never the model, and the
//! worker is sent scenarios, the coastline's bytes and model files.

use crate::state::jobs::{bias_mean, next_run_ms, next_slice_cells, work_budget_ms};
use clpt_engine::scenario::Prepared;
use clpt_engine::{Mat2, Resources, Run, Scenario};
use std::collections::BTreeMap;
use std::sync::Arc;

/// What the jobs are computed from: the earlier stages of the pipeline.
pub(crate) struct JobInputs<'a> {
    /// The scenario (what the worker is sent).
    pub scenario: &'a Scenario,
    /// Its prepared form.
    pub prepared: &'a Prepared,
    /// Its run.
    pub run: &'a Run,
    /// The resolved inputs it was prepared with (coastline, model grids).
    pub resources: &'a Resources,
    /// The model files opened, by name (the worker resolves its own copy).
    pub files: &'a BTreeMap<String, Arc<Vec<u8>>>,
    /// The coastline asset's bytes (for the worker), once loaded.
    pub land_bytes: Option<&'a Arc<Vec<u8>>>,
    /// Members of the Monte Carlo cloud asked for (0: none).
    pub ensemble_members: usize,
    /// Standard deviation of each bias component the cloud draws, m/s.
    pub bias_std_m_s: f64,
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

/// Vehicle-steps of map cells per frame when each cell is one run of the
/// scenario (maps off the kernel): a few milliseconds of work at the measured
/// single-run speed.
#[cfg(target_arch = "wasm32")]
const MAP_STEPS_PER_FRAME: usize = 4_000;
#[cfg(not(target_arch = "wasm32"))]
const MAP_STEPS_PER_FRAME: usize = 12_000;

/// Where the predictability map computes.
enum MapWorkerSlot {
    /// In the frames' slices.
    Off,
    /// In a worker, started with the first map, that wakes the app on each answer.
    Spawn(crate::state::map_worker::SpawnMapWorker, crate::state::map_worker::Wake),
    /// In this worker.
    Running(Box<dyn crate::state::map_worker::MapWorker>),
}

/// The map and the Monte Carlo cloud, where each computes, and what the map
/// worker was sent.
pub struct Jobs {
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
    /// The Monte Carlo ensemble being computed or done.
    ensemble: Option<EnsembleJob>,
    /// The map worker ([`Jobs::use_map_worker`]); without one the map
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
    worker_files: BTreeMap<String, Arc<Vec<u8>>>,
}

impl Default for Jobs {
    fn default() -> Self {
        Self {
            map: None,
            map_error: None,
            map_slice_runs: 1,
            map_slice_ms: None,
            map_run_ms: None,
            ensemble: None,
            map_worker: MapWorkerSlot::Off,
            worker_generation: 0,
            map_generation: 0,
            ensemble_generation: 0,
            ensemble_in_worker: false,
            map_in_worker: false,
            map_worker_error: None,
            worker_land: None,
            worker_files: BTreeMap::new(),
        }
    }
}

impl Jobs {
    /// Restarts what runs for a new run: the ensemble, and a map of the old
    /// scenario (it would be stale) for this one.
    pub(crate) fn restart(&mut self, inp: &JobInputs) {
        self.restart_ensemble(inp);
        if let Some(spec) = self.map.as_ref().map(|m| m.spec) {
            self.start_map(inp, spec);
        }
    }

    /// The Monte Carlo ensemble being computed or done.
    pub fn ensemble(&self) -> Option<&EnsembleJob> {
        self.ensemble.as_ref()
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
    pub(crate) fn use_map_worker(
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
    fn send_map_to_worker(&mut self, inp: &JobInputs) -> bool {
        let Some((scenario, spec)) = self.map.as_ref().map(|m| (m.scenario.clone(), m.spec)) else {
            return false;
        };
        let sent = self.post_to_worker(inp, &scenario, |generation, with_land| {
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
    fn send_ensemble_to_worker(&mut self, inp: &JobInputs) -> bool {
        let Some(job) = self.ensemble.as_ref().filter(|_| bias_mean(inp.scenario).is_some()) else {
            return false;
        };
        let spec = crate::state::map_worker::EnsembleSpec {
            members: job.total,
            bias_std_m_s: inp.bias_std_m_s,
            seed: job.seed,
            snapshots: job.snapshots.clone(),
        };
        let scenario = inp.scenario.clone();
        let sent = self.post_to_worker(inp, &scenario, |generation, with_land| {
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
        inp: &JobInputs,
        scenario: &Scenario,
        make: impl FnOnce(u64, bool) -> crate::state::map_worker::ToWorker,
    ) -> Option<u64> {
        use crate::state::map_worker::ToWorker;
        let with_land = inp.resources.land.is_some();
        if with_land && inp.land_bytes.is_none() {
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
            if let Some(bytes) = inp.land_bytes.filter(|_| with_land)
                && !self.worker_land.as_ref().is_some_and(|sent| Arc::ptr_eq(sent, bytes))
            {
                worker.post(ToWorker::Land(bytes.clone()))?;
                self.worker_land = Some(bytes.clone());
            }
            for source in crate::state::ocean::netcdf_sources(scenario) {
                if let Some(bytes) = inp.files.get(&source.path)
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
    pub(crate) fn start_map(&mut self, inp: &JobInputs, spec: clpt_engine::studies::predictability::MapSpec) {
        match clpt_engine::studies::predictability::Map::with_resources(inp.scenario, spec, inp.resources.clone()) {
            Ok(map) => {
                // The first slice from the speeds README measured; the next ones from the clock.
                let steps = inp.run.len().max(1);
                self.map_slice_runs = if map.on_kernel() {
                    ENSEMBLE_STEPS_PER_FRAME / (2 * steps * kernel_step_cost(inp.prepared))
                } else {
                    MAP_STEPS_PER_FRAME / steps
                }
                .max(1);
                self.map = Some(map);
                self.map_slice_ms = None;
                self.map_run_ms = None;
                self.map_error = None;
                self.map_in_worker = self.send_map_to_worker(inp);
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

    /// Advances the map by a frame: merges what the map worker sent or, without
    /// one, computes a slice of cells. Returns whether another frame is needed
    /// now: to draw new values, or to compute the next slice. A map in the
    /// worker needs none until its next answer wakes the app. A slice's size
    /// follows the clock: each aims at [`MAP_SLICE_BUDGET_MS`] (half of it
    /// while the Monte Carlo also computes).
    pub(crate) fn step_map(&mut self) -> bool {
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

    /// The ensemble's member positions at the snapshot nearest the time cursor,
    /// as CSV (`member,t_s,x_m,y_m`).
    pub(crate) fn ensemble_csv(&self, run: &Run, time_s: f64) -> Option<String> {
        let job = self.ensemble.as_ref()?;
        let j = job.nearest_snapshot(&run.times_s, time_s)?;
        let (xs, ys) = job.positions.get(j)?;
        let t = run.times_s[job.snapshots[j]];
        let mut out = String::from("member,t_s,x_m,y_m\n");
        for (i, (x, y)) in xs.iter().zip(ys).enumerate() {
            out += &format!("{i},{t},{x},{y}\n");
        }
        Some(out)
    }

    /// Starts the Monte Carlo ensemble again for the current scenario (or drops it).
    pub(crate) fn restart_ensemble(&mut self, inp: &JobInputs) {
        if let (true, MapWorkerSlot::Running(worker)) = (self.ensemble_in_worker, &mut self.map_worker) {
            // A newer request replaces it anyway; a worker that is gone computes nothing either.
            let _ = worker.post(crate::state::map_worker::ToWorker::CancelEnsemble);
        }
        self.ensemble_in_worker = false;
        if inp.ensemble_members == 0 {
            self.ensemble = None;
            return;
        }
        let steps = inp.run.len().saturating_sub(1).max(1);
        let cost = kernel_step_cost(inp.prepared);
        let mut snapshots: Vec<usize> = (0..=48).map(|i| i * steps / 48).collect();
        // Short runs repeat indices; the ensemble reports each index once.
        snapshots.dedup();
        // The first batch from the speeds README measured; the next ones from the clock. Each member's
        // bias comes from the seed and its index alone, so the cloud does not depend on the batches.
        self.ensemble = Some(EnsembleJob {
            total: inp.ensemble_members,
            done: 0,
            positions: vec![(Vec::new(), Vec::new()); snapshots.len()],
            snapshots,
            error: None,
            batch: (ENSEMBLE_STEPS_PER_FRAME / steps / cost).clamp(1, 20_000),
            seed: 1,
        });
        self.ensemble_in_worker = self.send_ensemble_to_worker(inp);
    }

    /// Advances the ensemble by a frame: merges the members the map worker
    /// sent or, without one, computes a batch. Returns whether another frame
    /// is needed now: to draw new members or an error, or to compute the next
    /// batch (a worker's next answer wakes the app itself).
    pub(crate) fn step_ensemble(&mut self, inp: &JobInputs) -> bool {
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
        let std = inp.bias_std_m_s;
        let cov = Mat2::identity() * std * std;
        let Some(mean) = bias_mean(inp.scenario) else {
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
            inp.prepared,
            inp.run,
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

/// How many analytic-flow kernel vehicle-steps one vehicle-step of this
/// scenario costs: a gridded flow's bilinear gathers, and less so the land
/// screen, make it dearer (natively, README's figures: a transect 125 M/s,
/// with the coastline 106 M/s; a gridded flow 27 M/s; 100 members on a
/// model file with land 10 M/s).
fn kernel_step_cost(p: &Prepared) -> usize {
    let gridded = matches!(&p.flow, clpt_engine::ModelFlowField::Gridded(_));
    match (gridded, p.land.is_some()) {
        (true, _) => 12,
        (false, true) => 2,
        (false, false) => 1,
    }
}
