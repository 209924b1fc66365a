//! Predictability maps: for one scenario, a grid of cells over a region of
//! the local frame; each cell is a start position (or, switched, a goal
//! position for the scenario's start) and its value is one named metric of
//! that cell's run, in metres:
//!
//! - `error-at-arrival`: |x − z| when the virtual glider arrives (no value
//!   where it does not arrive within the run);
//! - `error-at` a time: |x − z| then;
//! - `linear-2sigma` at a time or at arrival: the semi-major axis of the 2σ
//!   ellipse of `M Σ Mᵀ` for a bias of covariance `Σ = σ² I`;
//! - `mc-p95` at a time: the 95th percentile over a seeded Monte Carlo
//!   ensemble (biases `N(f, σ² I)` about the scenario's constant bias `f`) of
//!   the distance from each member to the predicted real position `z + M f`.
//!
//! A cell whose scenario is invalid there (e.g. the start inside the arrival
//! radius) or whose run fails has no value. [`Map::compute`] works a slice of
//! cells per call (for the app: progress, cancel by dropping, restart with a
//! new map); `compute_parallel` (feature `parallel`) runs all cells on the rayon pool (the CLI).
//!
//! The `error-at-arrival` and `error-at` maps with a constant bias (and, under
//! sampled control, no GPS noise and the model-trusting controller) run on
//! the vectorised kernel — maps of starts for every scenario, maps of goals
//! for station keeping: each cell is two vehicles of one fleet, the virtual
//! one without the bias and the real one with it, heading for the cell's goal
//! ([`Map::on_kernel`]); the tests check those cells against the cell-by-cell
//! runs. Other maps run cell by cell.

use std::ops::ControlFlow;

use crate::base::error::{EngineError, ScenarioError};
use crate::base::geom::{Mat2, Vec2};
use crate::estimation::uncertainty::{CovEllipse, monte_carlo};
use crate::fleet::plan::{Fleet, FleetPlan};
use crate::flows::bias::BiasField;
use crate::scenario::resources::Resources;
use crate::scenario::{Prepared, Scenario};
use crate::simulation::simulate::{Run, simulate_prepared};

/// Largest number of cells of a map (side lengths up to 2048 × 2048 fit).
pub const MAX_CELLS: usize = 4_194_304;

/// What each cell varies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Vary {
    /// The cell is the start; the goal stays.
    Start,
    /// The cell is the goal; the start stays.
    Goal,
}

/// The value of a cell.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Metric {
    /// |x − z| when the virtual glider arrives, m.
    ErrorAtArrival,
    /// |x − z| at `t_s` (the nearest sample), m.
    ErrorAt {
        /// Time, s.
        t_s: f64,
    },
    /// Semi-major axis of the 2σ ellipse of `M Σ Mᵀ`, `Σ = σ² I`, at `t_s` or
    /// (`None`) at the virtual glider's arrival, m.
    Linear2Sigma {
        /// Time, s, or `None` for the arrival.
        t_s: Option<f64>,
        /// σ of each bias component, m/s.
        bias_std_m_s: f64,
    },
    /// 95th percentile of |x_i − (z + M f)| over a Monte Carlo ensemble at `t_s`, m.
    MonteCarloP95 {
        /// Time, s.
        t_s: f64,
        /// σ of each bias component, m/s.
        bias_std_m_s: f64,
        /// Members per cell.
        members: usize,
        /// Seed of the bias draws (the same draws in every cell).
        seed: u64,
    },
}

impl Metric {
    /// The metric's name and unit, for legends and CSV headers.
    pub fn label(&self) -> String {
        match self {
            Self::ErrorAtArrival => "|x - z| at the virtual glider's arrival (m)".into(),
            Self::ErrorAt { t_s } => format!("|x - z| at t = {:.2} h (m)", t_s / 3600.0),
            Self::Linear2Sigma { t_s, bias_std_m_s } => match t_s {
                Some(t) => format!(
                    "linear 2-sigma ellipse semi-major axis at t = {:.2} h, bias std {bias_std_m_s} m/s (m)",
                    t / 3600.0
                ),
                None => format!("linear 2-sigma ellipse semi-major axis at arrival, bias std {bias_std_m_s} m/s (m)"),
            },
            Self::MonteCarloP95 {
                t_s,
                bias_std_m_s,
                members,
                ..
            } => format!(
                "Monte Carlo 95th percentile of |x - (z + M f)| at t = {:.2} h, {members} members, bias std {bias_std_m_s} m/s (m)",
                t_s / 3600.0
            ),
        }
    }
}

/// The region and resolution of a map (serialisable: the app sends it to its map worker).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MapSpec {
    /// Cells east–west.
    pub nx: usize,
    /// Cells south–north.
    pub ny: usize,
    /// `[x_min, x_max, y_min, y_max]`, m (cell centres are inside).
    pub extent_m: [f64; 4],
    /// What each cell varies.
    pub vary: Vary,
    /// The value of each cell.
    pub metric: Metric,
}

impl MapSpec {
    /// Checks the spec; the errors name the field (`cells`, `extent`, `metric`).
    pub fn validate(&self, duration_s: f64) -> Result<(), ScenarioError> {
        if self.nx == 0 || self.ny == 0 || self.nx.saturating_mul(self.ny) > MAX_CELLS {
            return Err(ScenarioError::invalid(
                "cells",
                format!(
                    "needs 1 to {MAX_CELLS} cells (e.g. 128x128), got {}x{}",
                    self.nx, self.ny
                ),
            ));
        }
        let [x0, x1, y0, y1] = self.extent_m;
        let lim = crate::scenario::MAX_COORD_M;
        if !(self.extent_m.iter().all(|v| v.is_finite() && v.abs() <= lim) && x0 < x1 && y0 < y1) {
            return Err(ScenarioError::invalid(
                "extent",
                format!(
                    "must be x_min < x_max, y_min < y_max within ±{lim} m, got {:?}",
                    self.extent_m
                ),
            ));
        }
        let check_t = |t: f64| {
            if t.is_finite() && (0.0..=duration_s).contains(&t) {
                Ok(())
            } else {
                Err(ScenarioError::invalid(
                    "metric",
                    format!(
                        "the time must be in [0, {:.2}] h (the run), got {:.2} h",
                        duration_s / 3600.0,
                        t / 3600.0
                    ),
                ))
            }
        };
        let check_std = |s: f64| {
            if s.is_finite() && s > 0.0 && s <= 1.0 {
                Ok(())
            } else {
                Err(ScenarioError::invalid(
                    "metric",
                    format!("the bias std must be in (0, 1] m/s, got {s}"),
                ))
            }
        };
        match self.metric {
            Metric::ErrorAtArrival => Ok(()),
            Metric::ErrorAt { t_s } => check_t(t_s),
            Metric::Linear2Sigma { t_s, bias_std_m_s } => {
                t_s.map_or(Ok(()), check_t)?;
                check_std(bias_std_m_s)
            }
            Metric::MonteCarloP95 {
                t_s,
                bias_std_m_s,
                members,
                ..
            } => {
                check_t(t_s)?;
                check_std(bias_std_m_s)?;
                if !(2..=100_000).contains(&members) {
                    return Err(ScenarioError::invalid(
                        "metric",
                        format!("Monte Carlo members must be in [2, 100000], got {members}"),
                    ));
                }
                Ok(())
            }
        }
    }

    /// Centre of cell `(ix, iy)`, m.
    pub fn centre(&self, ix: usize, iy: usize) -> Vec2 {
        let [x0, x1, y0, y1] = self.extent_m;
        Vec2::new(
            x0 + (ix as f64 + 0.5) * (x1 - x0) / self.nx as f64,
            y0 + (iy as f64 + 0.5) * (y1 - y0) / self.ny as f64,
        )
    }
}

/// The value of one cell: its scenario, run and metric (`None`: no value there).
pub fn cell_value(base: &Scenario, spec: &MapSpec, ix: usize, iy: usize) -> Option<f64> {
    cell_value_with(base, spec, ix, iy, &Resources::default())
}

/// As [`cell_value`], the cell's scenario prepared with `resources` (land: a
/// cell on land has no value and gliders strand; model grids).
pub fn cell_value_with(base: &Scenario, spec: &MapSpec, ix: usize, iy: usize, resources: &Resources) -> Option<f64> {
    let c = spec.centre(ix, iy);
    let mut s = base.clone();
    match spec.vary {
        Vary::Start => s.start = [c.x, c.y],
        Vary::Goal => s.goal = [c.x, c.y],
    }
    let p = s.prepare_with(resources).ok()?;
    let run = simulate_prepared(&p).ok()?;
    let nearest = |t: f64| crate::simulation::simulate::nearest_sample(&run.times_s, t);
    let arrival = || run.arrival_virtual_s.map(nearest);
    match spec.metric {
        Metric::ErrorAtArrival => arrival().map(|k| run.err_obs(k).norm()),
        Metric::ErrorAt { t_s } => Some(run.err_obs(nearest(t_s)).norm()),
        Metric::Linear2Sigma { t_s, bias_std_m_s } => {
            let k = t_s.map(nearest).or_else(arrival)?;
            let m = run.sensitivity_s[k]?;
            Some(two_sigma(&m, bias_std_m_s))
        }
        Metric::MonteCarloP95 {
            t_s,
            bias_std_m_s,
            members,
            seed,
        } => mc_p95(&p, &run, nearest(t_s), bias_std_m_s, members, seed).ok()?,
    }
}

/// A map's cells on the vectorised kernel.
#[derive(Debug, Clone)]
struct KernelCells {
    /// The scenario; its land indexed over the reach of every cell's run
    /// once `land_window` is taken.
    p: Prepared,
    /// Where the land is still to be indexed before cells are computed (an
    /// index is exact anywhere, the window only makes it fast there): left
    /// to the first computation, a map whose cells are computed elsewhere
    /// (the app's map worker) never builds it.
    land_window: Option<crate::land::Window>,
    /// The constant bias, m/s.
    bias: Vec2,
    /// The sample of `error-at`, or `None` for the arrival.
    sample: Option<usize>,
}

/// The kernel's form of a map, when it can run on it: an error metric, a
/// constant bias, starts varied or goals of a station-keeping scenario, and
/// under sampled control no GPS noise (the kernel's virtual and real vehicles
/// then steer as `simulate`'s do, with `F_M` or with their previous dive's current).
fn kernel_form(p: Prepared, scenario: &Scenario, spec: &MapSpec) -> Option<KernelCells> {
    let sample = match spec.metric {
        Metric::ErrorAtArrival => None,
        Metric::ErrorAt { t_s } => Some(crate::simulation::simulate::nearest_sample(&p.times_s, t_s)),
        _ => return None,
    };
    let BiasField::Constant(bias) = p.bias else { return None };
    let sampled_as_simulate = p.surfacings.is_none() || p.gps_noise_m == 0.0;
    let goals_on_kernel = spec.vary == Vary::Goal && p.transect_end_m.is_none();
    if !(spec.vary == Vary::Start || goals_on_kernel) || !sampled_as_simulate {
        return None;
    }
    let land_window = p.land.as_ref().map(|_| {
        let [x0, x1, y0, y1] = spec.extent_m;
        let corners = [Vec2::new(x0, y0), Vec2::new(x1, y1)];
        let reach = crate::scenario::land_reach_m(scenario.duration_s, p.controller.speed_m_s);
        crate::scenario::land_window(
            corners
                .into_iter()
                .chain([p.controller.goal_m, p.start_m])
                .chain(p.transect_end_m),
            reach,
        )
    });
    Some(KernelCells {
        p,
        land_window,
        bias,
        sample,
    })
}

impl KernelCells {
    /// Indexes the land over every cell's reach, if not done yet.
    fn index_land(&mut self, resources: &Resources) {
        if let (Some(w), Some(local)) = (self.land_window.take(), &self.p.land) {
            self.p.land = Some(resources.land_indexes.local(local.land(), local.origin(), w));
        }
    }

    /// The position every cell shares: the goal of a map of starts, the start of a map of goals.
    fn fixed(&self, spec: &MapSpec) -> Vec2 {
        match spec.vary {
            Vary::Start => self.p.controller.goal_m,
            Vary::Goal => self.p.start_m,
        }
    }

    /// Whether cell `i` is run (a virtual and a real vehicle): its start (or
    /// goal) is farther from the fixed one than the arrival radius and not on
    /// land. A transect's arrival is never run (the virtual glider switches
    /// goals instead of arriving).
    fn runs(&self, spec: &MapSpec, i: usize) -> bool {
        let p = &self.p;
        let c = spec.centre(i % spec.nx, i / spec.nx);
        (self.sample.is_some() || p.transect_end_m.is_none())
            && (self.fixed(spec) - c).norm() > p.arrival_radius_m
            && !p.flow.is_land(c)
            && !p.land.as_ref().is_some_and(|l| l.contains(c))
    }

    /// The values of cells `first..end`: the cells whose start (or goal)
    /// `prepare` accepts (start and goal farther apart than the arrival
    /// radius, not on land) become a virtual vehicle (no bias) and a real one
    /// (the bias) each.
    fn values(&self, spec: &MapSpec, first: usize, end: usize) -> Result<Vec<Option<f64>>, EngineError> {
        let p = &self.p;
        let fixed = self.fixed(spec);
        let cells: Vec<(usize, Vec2)> = (first..end)
            .filter(|&i| self.runs(spec, i))
            .map(|i| (i - first, spec.centre(i % spec.nx, i / spec.nx)))
            .collect();
        let mut values = vec![None; end - first];
        if cells.is_empty() {
            return Ok(values);
        }
        let biases: Vec<Vec2> = cells.iter().flat_map(|_| [Vec2::zeros(), self.bias]).collect();
        let pairs: Vec<Vec2> = cells.iter().flat_map(|&(_, c)| [c, c]).collect();
        let goal_of = |j: usize| match spec.vary {
            Vary::Start => fixed,
            Vary::Goal => cells[j].1,
        };
        let mut fleet = match spec.vary {
            Vary::Start => Fleet::new(&pairs, &biases),
            Vary::Goal => Fleet::with_goals(&vec![fixed; pairs.len()], &biases, &pairs),
        };
        let error = |f: &Fleet, j: usize| {
            f.position(2 * j + 1)
                .zip(f.position(2 * j))
                .map(|(x, z)| (x - z).norm())
        };
        // Each run stops once every cell has its value (or will have none).
        let plan = FleetPlan::new(p)?;
        match self.sample {
            Some(k) => plan.run_while(&mut fleet, &[k], |_, f| {
                for (j, &(cell, _)) in cells.iter().enumerate() {
                    values[cell] = error(f, j);
                }
                ControlFlow::Break(())
            })?,
            None => {
                // The virtual glider arrives at the first sample it is within the arrival radius
                // (and not stranded: a stranded one never arrives).
                let all: Vec<usize> = (0..p.times_s.len()).collect();
                let mut arrived = vec![false; cells.len()];
                // A cell with its value needs its two vehicles no more: stopped, they cost no steps
                // (unless a vehicle leaving the grid later must still fail the run).
                let stop_done = plan.may_stop_early();
                plan.run_while_mut(&mut fleet, &all, |_, f| {
                    let mut open = false;
                    for (j, &(cell, _)) in cells.iter().enumerate() {
                        if arrived[j] || f.moving[2 * j] == 0.0 {
                            continue;
                        }
                        match f.position(2 * j) {
                            Some(z) if (goal_of(j) - z).norm() <= p.arrival_radius_m => {
                                arrived[j] = true;
                                values[cell] = error(f, j);
                                if stop_done {
                                    f.moving[2 * j] = 0.0;
                                    f.moving[2 * j + 1] = 0.0;
                                }
                            }
                            _ => open = true,
                        }
                    }
                    if open {
                        ControlFlow::Continue(())
                    } else {
                        ControlFlow::Break(())
                    }
                })?
            }
        }
        Ok(values)
    }
}

/// The semi-major axis of the 2σ ellipse of `M (σ² I) Mᵀ`, m.
pub fn two_sigma(m: &Mat2, bias_std_m_s: f64) -> f64 {
    let cov = m * m.transpose() * (bias_std_m_s * bias_std_m_s);
    CovEllipse::from_cov(&cov, 2.0).semi_major_m
}

fn mc_p95(
    p: &crate::scenario::Prepared,
    run: &Run,
    k: usize,
    std: f64,
    members: usize,
    seed: u64,
) -> Result<Option<f64>, EngineError> {
    let mean = p.bias.as_constant().unwrap_or_else(|| p.bias.velocity(p.start_m, 0.0));
    let Some(m) = run.sensitivity_s[k] else {
        return Ok(None);
    };
    let predicted = run.virtual_m[k] + m * mean;
    let cov = Mat2::identity() * std * std;
    let mc = monte_carlo(p, run, members, mean, &cov, seed, &[k])?;
    let Some((xs, ys)) = mc.snapshot_positions_m.first() else {
        return Ok(None);
    };
    let mut d: Vec<f64> = xs
        .iter()
        .zip(ys)
        .map(|(x, y)| (Vec2::new(*x, *y) - predicted).norm())
        .collect();
    d.sort_by(f64::total_cmp);
    // The nearest-rank 95th percentile.
    let rank = ((0.95 * d.len() as f64).ceil() as usize).clamp(1, d.len());
    Ok(Some(d[rank - 1]))
}

/// A map being computed: cells in row order (south to north, west to east).
#[derive(Debug, Clone)]
pub struct Map {
    /// The scenario the cells vary.
    pub scenario: Scenario,
    /// Region, resolution, metric.
    pub spec: MapSpec,
    /// Values of the cells computed so far, index `iy · nx + ix`.
    pub values: Vec<Option<f64>>,
    /// What each cell's scenario is prepared with (land, model grids).
    pub resources: Resources,
    /// What the kernel needs, when the map runs on it.
    kernel: Option<Box<KernelCells>>,
}

impl Map {
    /// An empty map of `scenario` (validated) over `spec` (validated).
    pub fn new(scenario: &Scenario, spec: MapSpec) -> Result<Self, EngineError> {
        Self::with_resources(scenario, spec, Resources::default())
    }

    /// As [`Map::new`], each cell prepared with `resources`.
    pub fn with_resources(scenario: &Scenario, spec: MapSpec, resources: Resources) -> Result<Self, EngineError> {
        let p = scenario.prepare_with(&resources)?;
        spec.validate(scenario.duration_s)?;
        Ok(Self {
            scenario: scenario.clone(),
            spec,
            values: Vec::with_capacity(spec.nx * spec.ny),
            kernel: kernel_form(p, scenario, &spec).map(Box::new),
            resources,
        })
    }

    /// Indexes the kernel's land before the first cells are computed.
    fn index_land(&mut self) {
        if let Some(k) = self.kernel.as_mut() {
            k.index_land(&self.resources);
        }
    }

    /// True when the cells run on the vectorised kernel (see the module comment).
    pub fn on_kernel(&self) -> bool {
        self.kernel.is_some()
    }

    /// The values of cells `first..end`, on the kernel where the map runs on it.
    fn values_of(&self, first: usize, end: usize) -> Vec<Option<f64>> {
        let one_by_one = || {
            (first..end)
                .map(|i| {
                    cell_value_with(
                        &self.scenario,
                        &self.spec,
                        i % self.spec.nx,
                        i / self.spec.nx,
                        &self.resources,
                    )
                })
                .collect()
        };
        match &self.kernel {
            // A run that fails (a vehicle leaving a grid whose policy is `error`) fails every
            // cell of the fleet: those cells are then run one by one.
            Some(k) => k.values(&self.spec, first, end).unwrap_or_else(|_| one_by_one()),
            None => one_by_one(),
        }
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.spec.nx * self.spec.ny
    }

    /// Fraction of the cells computed, in [0, 1].
    pub fn progress(&self) -> f64 {
        self.values.len() as f64 / self.cells() as f64
    }

    /// True when every cell is computed.
    pub fn is_done(&self) -> bool {
        self.values.len() >= self.cells()
    }

    /// Computes the next cells through the one that makes `runs` cells that
    /// need a run; returns the runs done (fewer only at the map's end). On the
    /// kernel a cell without a run (on land, or the fixed start or goal within
    /// the arrival radius) costs next to nothing and does not count, so the
    /// time of a call follows `runs` whatever the share of land; off it every
    /// cell counts.
    pub fn compute_runs(&mut self, runs: usize) -> usize {
        self.index_land();
        let (first, cells) = (self.values.len(), self.cells());
        let (end, done) = match &self.kernel {
            Some(k) => {
                let (mut end, mut done) = (first, 0);
                while end < cells && done < runs {
                    done += usize::from(k.runs(&self.spec, end));
                    end += 1;
                }
                (end, done)
            }
            None => {
                let end = first.saturating_add(runs).min(cells);
                (end, end - first)
            }
        };
        let values = self.values_of(first, end);
        self.values.extend(values);
        done
    }

    /// The values of cells `first..end` (row order, clamped to the map),
    /// computed as the whole map computes them: a map cut into tiles of
    /// consecutive cells (the Python package's Dask tiles) equals the map
    /// computed at once, value for value. `values` is left as it is.
    pub fn values_range(&mut self, first: usize, end: usize) -> Vec<Option<f64>> {
        self.index_land();
        let end = end.min(self.cells());
        let first = first.min(end);
        let batch = if self.on_kernel() { 2048 } else { 1 };
        (first..end)
            .step_by(batch)
            .flat_map(|b| self.values_of(b, (b + batch).min(end)))
            .collect()
    }

    /// [`Map::values_range`] on rayon's threads (the current pool): batches
    /// of cells in parallel, each as the whole map computes it.
    #[cfg(feature = "parallel")]
    pub fn values_range_parallel(&mut self, first: usize, end: usize) -> Vec<Option<f64>> {
        use rayon::prelude::*;
        self.index_land();
        let end = end.min(self.cells());
        let first = first.min(end);
        // Fleets of a few thousand cells keep the kernel's vectors full and both cores busy.
        let batch = if self.on_kernel() { 2048 } else { 1 };
        let map = &*self;
        let parts: Vec<Vec<Option<f64>>> = (first..end)
            .step_by(batch)
            .collect::<Vec<_>>()
            .into_par_iter()
            .map(|b| map.values_of(b, (b + batch).min(end)))
            .collect();
        parts.concat()
    }

    /// Computes up to `max_cells` more cells; returns the progress.
    pub fn compute(&mut self, max_cells: usize) -> f64 {
        self.index_land();
        let end = self.values.len().saturating_add(max_cells).min(self.cells());
        let values = self.values_of(self.values.len(), end);
        self.values.extend(values);
        self.progress()
    }

    /// Smallest and largest value, if any cell has one.
    pub fn range(&self) -> Option<(f64, f64)> {
        let mut it = self.values.iter().flatten().copied();
        let first = it.next()?;
        Some(it.fold((first, first), |(lo, hi), v| (lo.min(v), hi.max(v))))
    }

    /// CSV `x_m,y_m,value` (empty value where a cell has none), with the metric in a comment line.
    pub fn to_csv(&self) -> String {
        let mut out = format!("# {}\n", self.spec.metric.label());
        let what = match self.spec.vary {
            Vary::Start => "start",
            Vary::Goal => "goal",
        };
        out += &format!("{what}_x_m,{what}_y_m,value_m\n");
        for (i, v) in self.values.iter().enumerate() {
            let c = self.spec.centre(i % self.spec.nx, i / self.spec.nx);
            match v {
                Some(v) => out += &format!("{},{},{v}\n", c.x, c.y),
                None => out += &format!("{},{},\n", c.x, c.y),
            }
        }
        out
    }
}

/// Every cell of a map on the current rayon pool.
#[cfg(feature = "parallel")]
pub fn compute_parallel(scenario: &Scenario, spec: MapSpec) -> Result<Map, EngineError> {
    compute_parallel_with(scenario, spec, Resources::default())
}

/// As [`compute_parallel`], each cell prepared with `resources`.
#[cfg(feature = "parallel")]
pub fn compute_parallel_with(scenario: &Scenario, spec: MapSpec, resources: Resources) -> Result<Map, EngineError> {
    let mut map = Map::with_resources(scenario, spec, resources)?;
    map.values = map.values_range_parallel(0, map.cells());
    Ok(map)
}

/// The colour of `t` in [0, 1] on the maps' perceptually ordered ramp (dark
/// blue → teal → yellow, after viridis), as RGB; `t` outside is clamped. The
/// CLI's PNG and the app's heat map share it.
pub fn colour_rgb(t: f64) -> [u8; 3] {
    const STOPS: [[f64; 3]; 5] = [
        [68.0, 1.0, 84.0],
        [59.0, 82.0, 139.0],
        [33.0, 145.0, 140.0],
        [94.0, 201.0, 98.0],
        [253.0, 231.0, 37.0],
    ];
    let x = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) } * (STOPS.len() - 1) as f64;
    let i = (x.floor() as usize).min(STOPS.len() - 2);
    let w = x - i as f64;
    std::array::from_fn(|k| (STOPS[i][k] * (1.0 - w) + STOPS[i + 1][k] * w).round() as u8)
}
