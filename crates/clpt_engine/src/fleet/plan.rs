//! Scenario-level ensembles on the vectorised kernel: many real vehicles of
//! one prepared scenario (each with its own start and constant bias), under
//! its flow and its control — continuous or sampled (without GPS noise),
//! station keeping or a transect — with the semantics of
//! [`crate::simulation::simulate::simulate_real_positions`], which the tests check member
//! by member to 1e-6 m.
//!
//! Continuous-control transects switch goals inside the kernel (the step is
//! split where it enters the arrival circle). With land (a coastline, a
//! gridded flow's land mask) a vehicle whose step meets it stops there for
//! good, as in `simulate` (`crate::fleet::shore` screens the steps). Under sampled control the
//! vehicles surface at the scenario's surfacing samples: a vehicle switches
//! when its dive from the previous surfacing came within the arrival radius
//! of its goal, and takes a new heading from the controller at its position.

use std::ops::ControlFlow;

use crate::base::error::EngineError;
use crate::base::geom::Vec2;
use crate::fleet::grid_kernel::{GridFlow, GridStage};
use crate::fleet::kernel::{Analytic, Buf, CHUNK, Consts, Flow, Mode, Simd, StepInfo, command, run_chunk};
use crate::fleet::shore::Shore;
use crate::flows::flow::ModelFlowField;
use crate::flows::tide::HarmonicSeries;
use crate::scenario::Prepared;
use crate::simulation::simulate::passed_goal;

/// The vehicles of a fleet (structure of arrays, one entry per vehicle).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Fleet {
    /// East positions, m.
    pub x: Vec<f64>,
    /// North positions, m.
    pub y: Vec<f64>,
    /// East bias of each vehicle, m/s.
    pub bias_x: Vec<f64>,
    /// North bias of each vehicle, m/s.
    pub bias_y: Vec<f64>,
    /// Transect leg (0: toward the goal, 1: toward the transect end, …).
    pub leg: Vec<u32>,
    /// 1 while a vehicle can move, 0 once it has stopped for good.
    pub moving: Vec<f64>,
    /// Each vehicle's own station-keeping goal, m (empty: the scenario's goal for all).
    goals: Vec<Vec2>,
    /// Held through-water commands (sampled control), m/s.
    vx: Vec<f64>,
    vy: Vec<f64>,
    /// Positions at the last surfacing (sampled transects), m.
    last_x: Vec<f64>,
    last_y: Vec<f64>,
    /// With land: how far each vehicle can still go with certainly no land
    /// about, m (0 until its first step is screened; see [`crate::fleet::shore`]).
    clearance_m: Vec<f64>,
}

impl Fleet {
    /// Vehicles at `starts` with biases `biases` (the shorter list sets the size).
    pub fn new(starts: &[Vec2], biases: &[Vec2]) -> Self {
        let n = starts.len().min(biases.len());
        let mut f = Self::default();
        for i in 0..n {
            f.x.push(starts[i].x);
            f.y.push(starts[i].y);
            f.bias_x.push(biases[i].x);
            f.bias_y.push(biases[i].y);
        }
        f.leg = vec![0; n];
        f.moving = vec![1.0; n];
        f.size_kernel_lists();
        f
    }

    /// As [`Fleet::new`], each vehicle keeping station at its own goal in
    /// `goals` instead of the scenario's (station-keeping scenarios only: a
    /// transect's plan refuses such a fleet). The shortest list sets the size.
    pub fn with_goals(starts: &[Vec2], biases: &[Vec2], goals: &[Vec2]) -> Self {
        let n = starts.len().min(biases.len()).min(goals.len());
        let mut f = Self::new(&starts[..n], &biases[..n]);
        f.goals = goals[..n].to_vec();
        f
    }

    /// Number of vehicles.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// True when there are no vehicles.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Position of vehicle `i`, m.
    pub fn position(&self, i: usize) -> Option<Vec2> {
        Some(Vec2::new(*self.x.get(i)?, *self.y.get(i)?))
    }

    /// Refuses public lists of unequal length (a fleet filled field by field)
    /// and sizes the kernel's own lists to the vehicles.
    fn fit_lengths(&mut self) -> Result<(), EngineError> {
        let n = self.x.len();
        for (name, len) in [
            ("y", self.y.len()),
            ("bias_x", self.bias_x.len()),
            ("bias_y", self.bias_y.len()),
            ("leg", self.leg.len()),
            ("moving", self.moving.len()),
        ] {
            if len != n {
                return Err(EngineError::Input {
                    source_name: "fleet".into(),
                    line: 0,
                    message: format!("fleet.{name} has {len} entries and fleet.x {n}: one per vehicle"),
                });
            }
        }
        if !self.goals.is_empty() && self.goals.len() != n {
            return Err(EngineError::Input {
                source_name: "fleet".into(),
                line: 0,
                message: format!(
                    "fleet has {} goals and {n} vehicles: one goal per vehicle",
                    self.goals.len()
                ),
            });
        }
        self.size_kernel_lists();
        Ok(())
    }

    /// The goal of vehicle `i` on its leg `leg` under the constants `k`.
    fn leg_goal(&self, k: &Consts, i: usize) -> [f64; 2] {
        let leg = self.leg[i];
        match self.goals.get(i) {
            Some(g) if leg.is_multiple_of(2) => [g.x, g.y],
            _ => k.leg_goal(leg),
        }
    }

    /// Gives the kernel's own lists one entry per vehicle where they have not:
    /// no held command, the last surfacing at the current position, no land
    /// clearance yet.
    fn size_kernel_lists(&mut self) {
        let n = self.x.len();
        if self.vx.len() != n || self.vy.len() != n {
            (self.vx, self.vy) = (vec![0.0; n], vec![0.0; n]);
        }
        if self.last_x.len() != n || self.last_y.len() != n {
            (self.last_x, self.last_y) = (self.x.clone(), self.y.clone());
        }
        if self.clearance_m.len() != n {
            self.clearance_m = vec![0.0; n];
        }
    }
}

/// The kernel's steps between the sample times `times_s`, with `stage(t, is_step_start)` at each stage time.
fn steps_of<S>(times_s: &[f64], stage: impl Fn(f64, bool) -> S) -> Vec<StepInfo<S>> {
    times_s
        .windows(2)
        .map(|w| {
            let (t, h) = (w[0], w[1] - w[0]);
            StepInfo {
                t_s: t,
                h_s: h,
                stages: [stage(t, true), stage(t + 0.5 * h, false), stage(t + h, false)],
            }
        })
        .collect()
}

/// The model flow in the kernel's form, with the kernel's steps.
enum KernelFlow<'a> {
    Analytic(Analytic<'a>, Vec<StepInfo<[f64; 2]>>),
    Gridded(Box<GridFlow>, Vec<StepInfo<GridStage>>),
}

/// A scenario ready to run fleets: the kernel's constants, flow and steps.
pub struct FleetPlan<'a> {
    p: &'a Prepared,
    k: Consts,
    flow: KernelFlow<'a>,
    shore: Option<Shore<'a>>,
    simd: Simd,
}

impl<'a> FleetPlan<'a> {
    /// The plan of a prepared scenario (every flow kind runs on the kernel).
    pub fn new(p: &'a Prepared) -> Result<Self, EngineError> {
        let c = &p.controller;
        let k = Consts::new(
            [c.goal_m.x, c.goal_m.y],
            p.transect_end_m.map(|e| [e.x, e.y]),
            c.speed_m_s,
            c.max_cross_fraction,
            p.arrival_radius_m,
        );
        let steps = |stage: &dyn Fn(f64, bool) -> [f64; 2]| steps_of(&p.times_s, stage);
        let analytic = |mean: Vec2, g: [f64; 2], series: Option<&'a HarmonicSeries>| {
            let h_at = |t: f64, _: bool| {
                series.map_or([0.0, 0.0], |s| {
                    let v = s.value(t);
                    [v.x, v.y]
                })
            };
            KernelFlow::Analytic(
                Analytic {
                    mean: [mean.x, mean.y],
                    gradient_per_m: g,
                    series,
                    one: 1.0,
                },
                steps(&h_at),
            )
        };
        let flow = match &p.flow {
            ModelFlowField::Constant(v) => analytic(*v, [0.0, 0.0], None),
            ModelFlowField::Tidal {
                mean,
                gradient_per_m,
                series,
            } => analytic(*mean, [gradient_per_m.x, gradient_per_m.y], Some(series)),
            ModelFlowField::Gridded(g) => {
                let grid = Box::new(GridFlow::new(g));
                let st = steps_of(&p.times_s, |t, check| grid.stage(t, check));
                KernelFlow::Gridded(grid, st)
            }
        };
        Ok(Self {
            p,
            k,
            flow,
            shore: Shore::of(p),
            simd: Simd::detect(),
        })
    }

    /// The same plan with another instruction set (for comparisons and tests).
    pub fn with_simd(mut self, simd: Simd) -> Self {
        self.simd = simd;
        self
    }

    /// Number of samples of the scenario (steps + 1).
    pub fn samples(&self) -> usize {
        self.p.times_s.len()
    }

    fn flow_at(&self, t: f64, x: f64, y: f64) -> (f64, f64) {
        match &self.flow {
            KernelFlow::Analytic(a, _) => a.at(t, x, y),
            KernelFlow::Gridded(g, _) => g.at(t, x, y),
        }
    }

    /// Runs `fleet` from sample 0 to the last one, calling `record(j, fleet)`
    /// at each sample index `j` of `snapshots` (sorted; others are ignored).
    /// Fails when a vehicle leaves a gridded flow whose policy is `error`
    /// (at a sample, as `simulate` checks), naming the first time and place,
    /// and when the fleet's public lists differ in length.
    pub fn run(
        &self,
        fleet: &mut Fleet,
        snapshots: &[usize],
        mut record: impl FnMut(usize, &Fleet),
    ) -> Result<(), EngineError> {
        self.run_while(fleet, snapshots, |j, f| {
            record(j, f);
            ControlFlow::Continue(())
        })
    }

    /// As [`FleetPlan::run`], but stops at the first snapshot at which
    /// `record` returns `Break` (the fleet is left at that sample): a caller
    /// that has what it needs saves the rest of the run. In a gridded flow
    /// whose policy is `error` the run still goes to the last sample, so that
    /// a vehicle leaving the grid later fails it as it fails `simulate`.
    pub fn run_while(
        &self,
        fleet: &mut Fleet,
        snapshots: &[usize],
        mut record: impl FnMut(usize, &Fleet) -> ControlFlow<()>,
    ) -> Result<(), EngineError> {
        self.run_while_mut(fleet, snapshots, |j, f| record(j, f))
    }

    /// Whether a run may end before the last sample when its caller has what
    /// it needs (not in a gridded flow whose policy is `error`: see [`FleetPlan::run_while`]).
    pub fn may_stop_early(&self) -> bool {
        !matches!(&self.flow, KernelFlow::Gridded(g, _) if g.fails_outside())
    }

    /// As [`FleetPlan::run_while`], and `record` may also stop vehicles it
    /// needs no more (`Fleet::moving` set to 0: they keep their place from
    /// then on). In station keeping the kernel skips vectors of vehicles that
    /// have all stopped or arrived, so this saves their steps.
    pub fn run_while_mut(
        &self,
        fleet: &mut Fleet,
        snapshots: &[usize],
        mut record: impl FnMut(usize, &mut Fleet) -> ControlFlow<()>,
    ) -> Result<(), EngineError> {
        fleet.fit_lengths()?;
        if !fleet.goals.is_empty() && self.p.transect_end_m.is_some() {
            return Err(EngineError::Input {
                source_name: "fleet".into(),
                line: 0,
                message: "vehicles with their own goals need a station-keeping scenario (this one is a transect)"
                    .into(),
            });
        }
        let last = self.samples() - 1;
        let surfacings = self.p.surfacings.as_ref();
        let mut stops: Vec<usize> = snapshots.iter().copied().filter(|&j| j <= last).collect();
        if let Some(s) = surfacings {
            stops.extend(s.through(last));
        }
        stops.push(last);
        stops.sort_unstable();
        stops.dedup();
        let may_stop = self.may_stop_early();
        let (mut at, mut wanted) = (0usize, true);
        let mut buf = Buf::new();
        for &stop in &stops {
            if stop > at {
                self.advance(fleet, at, stop, &mut buf);
                at = stop;
            }
            if surfacings.is_some_and(|s| s.at(at)) && at < last {
                self.surface(fleet, at);
            }
            if wanted && snapshots.binary_search(&at).is_ok() && record(at, fleet).is_break() {
                wanted = false;
                if may_stop {
                    break;
                }
            }
        }
        if let KernelFlow::Gridded(g, _) = &self.flow {
            let t_end = self.p.times_s[at];
            for i in 0..fleet.len() {
                let (x, y) = (fleet.x[i], fleet.y[i]);
                if g.is_outside(x, y) {
                    g.note_outside(t_end, x, y);
                }
            }
            if let Some((t_s, x_m, y_m)) = g.outside_error() {
                return Err(EngineError::OutsideDomain {
                    vehicle: "real",
                    t_s,
                    x_m,
                    y_m,
                });
            }
        }
        Ok(())
    }

    /// A surfacing at sample `j`: transect switches, then new held headings.
    fn surface(&self, f: &mut Fleet, j: usize) {
        let t = self.p.times_s[j];
        let transect = self.p.transect_end_m.is_some();
        for i in 0..f.len() {
            let (x, y) = (f.x[i], f.y[i]);
            if transect && j > 0 && f.moving[i] != 0.0 {
                let goal = Vec2::from(f.leg_goal(&self.k, i));
                if passed_goal(goal, Vec2::new(f.last_x[i], f.last_y[i]), Vec2::new(x, y), self.k.r_arr) {
                    f.leg[i] += 1;
                }
            }
            // The glider's own current estimate: the depth-averaged current of the dive that just ended.
            let previous = self.p.surfacings.as_ref().and_then(|s| s.previous(j));
            let current = match (self.p.real_steering, previous) {
                (crate::scenario::RealSteering::PreviousDiveCurrent, Some(before)) => {
                    let dt_dive = t - self.p.times_s[before];
                    (
                        (x - f.last_x[i]) / dt_dive - f.vx[i],
                        (y - f.last_y[i]) / dt_dive - f.vy[i],
                    )
                }
                _ => self.flow_at(t, x, y),
            };
            (f.last_x[i], f.last_y[i]) = (x, y);
            let goal = f.leg_goal(&self.k, i);
            (f.vx[i], f.vy[i]) = command(&self.k, goal, current, x, y);
        }
    }

    /// Integrates every vehicle from sample `from` to sample `to` (through `buf`, chunk by chunk).
    fn advance(&self, f: &mut Fleet, from: usize, to: usize, buf: &mut Buf) {
        let transect = self.p.transect_end_m.is_some();
        let held = self.p.surfacings.is_some();
        let mode = Mode {
            held,
            freeze: !transect,
            switch: transect && !held,
            own_goals: !f.goals.is_empty(),
        };
        let shore = self.shore.as_ref();
        for start in (0..f.len()).step_by(CHUNK) {
            let m = CHUNK.min(f.len() - start);
            let r = start..start + m;
            buf.n = m;
            buf.x[..m].copy_from_slice(&f.x[r.clone()]);
            buf.y[..m].copy_from_slice(&f.y[r.clone()]);
            buf.bx[..m].copy_from_slice(&f.bias_x[r.clone()]);
            buf.by[..m].copy_from_slice(&f.bias_y[r.clone()]);
            buf.vx[..m].copy_from_slice(&f.vx[r.clone()]);
            buf.vy[..m].copy_from_slice(&f.vy[r.clone()]);
            buf.moving[..m].copy_from_slice(&f.moving[r.clone()]);
            buf.leg[..m].copy_from_slice(&f.leg[r.clone()]);
            buf.clearance_m[..m].copy_from_slice(&f.clearance_m[r.clone()]);
            for i in 0..m {
                [buf.gx[i], buf.gy[i]] = f.leg_goal(&self.k, start + i);
            }
            match &self.flow {
                KernelFlow::Analytic(a, steps) => run_chunk(self.simd, mode, &self.k, a, shore, &steps[from..to], buf),
                KernelFlow::Gridded(g, steps) => {
                    run_chunk(self.simd, mode, &self.k, &**g, shore, &steps[from..to], buf)
                }
            }
            f.x[r.clone()].copy_from_slice(&buf.x[..m]);
            f.y[r.clone()].copy_from_slice(&buf.y[..m]);
            f.leg[r.clone()].copy_from_slice(&buf.leg[..m]);
            f.moving[r.clone()].copy_from_slice(&buf.moving[..m]);
            f.clearance_m[r].copy_from_slice(&buf.clearance_m[..m]);
        }
    }
}
