//! Many real vehicles at once: the throughput path (docs/benchmark.md).
//!
//! The single-vehicle integrator in [`crate::simulation::simulate`](mod@crate::simulation::simulate) is written for
//! clarity with nalgebra types. This module's entry points run the vectorised
//! kernel of `crate::fleet::kernel` (docs/kernel.md) and are checked against it to 1e-6 m: positions
//! and biases are kept as a structure of arrays, every time-only term of the
//! model flow is evaluated once per RK4 stage time for all vehicles (not once
//! per vehicle), and nothing allocates inside the loop.
//!
//! It handles the flows of the form `F_M(p, t) = mean + (1 + g·p) h(t)`:
//! constant flows (`h = 0`) and every tidal flow, with one constant bias per
//! vehicle. Arrival follows the benchmark's rule: a vehicle within the arrival
//! radius at the start of a step does not move in that step. Scenario-level
//! ensembles (transects, gridded flows, sampled control) go through
//! [`crate::fleet::plan`].

use crate::base::geom::Vec2;
use crate::fleet::kernel::{self, Analytic, Buf, Consts, Flow, Mode, StepInfo, run_chunk};
use crate::fleet::lanes::Scalar;
use crate::flows::flow::ModelFlowField;
use crate::flows::tide::{Constituent, HarmonicSeries};
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};

pub use crate::fleet::kernel::{CHUNK, Simd, active_kernel};

/// Parameters shared by every vehicle of an ensemble.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnsembleParams {
    /// Goal, m.
    pub goal: [f64; 2],
    /// Through-water speed, m/s.
    pub speed_m_s: f64,
    /// Cross-flow clipping fraction of the speed (≤ 1).
    pub max_cross_fraction: f64,
    /// Arrival radius, m.
    pub arrival_radius_m: f64,
    /// Mean flow, m/s.
    pub mean: [f64; 2],
    /// Relative amplitude gradient `g`, 1/m.
    pub gradient_per_m: [f64; 2],
    /// Step, s.
    pub dt_s: f64,
    /// Number of steps.
    pub steps: usize,
}

/// Positions and biases of an ensemble, one entry per vehicle (structure of arrays).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct EnsembleState {
    /// East positions, m.
    pub x: Vec<f64>,
    /// North positions, m.
    pub y: Vec<f64>,
    /// East bias of each vehicle, m/s.
    pub bias_x: Vec<f64>,
    /// North bias of each vehicle, m/s.
    pub bias_y: Vec<f64>,
}

impl EnsembleState {
    /// Number of vehicles.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// True when there are no vehicles.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }
}

/// The time-only term `h(t)` at each step's three RK4 stage times
/// (`t`, `t + dt/2`, `t + dt`), flattened `[hx0, hy0, hx½, hy½, hx1, hy1]` per step.
pub fn stage_table(series: &HarmonicSeries, dt_s: f64, steps: usize) -> Vec<[f64; 6]> {
    (0..steps)
        .map(|k| {
            let t = k as f64 * dt_s;
            let (a, b, c) = (series.value(t), series.value(t + 0.5 * dt_s), series.value(t + dt_s));
            [a.x, a.y, b.x, b.y, c.x, c.y]
        })
        .collect()
}

/// The mean, gradient and harmonic series of a model flow this module can run,
/// or `None` for a gridded flow.
pub fn flow_parts(flow: &ModelFlowField) -> Option<([f64; 2], [f64; 2], HarmonicSeries)> {
    match flow {
        ModelFlowField::Constant(v) => Some(([v.x, v.y], [0.0, 0.0], HarmonicSeries::default())),
        ModelFlowField::Tidal {
            mean,
            gradient_per_m,
            series,
        } => Some(([mean.x, mean.y], [gradient_per_m.x, gradient_per_m.y], series.clone())),
        ModelFlowField::Gridded(_) => None,
    }
}

fn consts(p: &EnsembleParams) -> Consts {
    Consts::new(p.goal, None, p.speed_m_s, p.max_cross_fraction, p.arrival_radius_m)
}

fn analytic(p: &EnsembleParams) -> Analytic<'static> {
    Analytic {
        mean: p.mean,
        gradient_per_m: p.gradient_per_m,
        series: None,
        one: 1.0,
    }
}

/// The kernel's steps for a stage table (step `k` starts at `k dt`).
fn steps_of(table: &[[f64; 6]], dt_s: f64) -> Vec<StepInfo<[f64; 2]>> {
    table
        .iter()
        .enumerate()
        .map(|(k, r)| StepInfo {
            t_s: k as f64 * dt_s,
            h_s: dt_s,
            stages: [[r[0], r[1]], [r[2], r[3]], [r[4], r[5]]],
        })
        .collect()
}

/// Runs the chunks of `x, y, bx, by` (and held commands `vx, vy` when given)
/// through `steps` on the calling thread.
#[allow(clippy::too_many_arguments)]
fn run_serial(
    simd: Simd,
    held: Option<(&[f64], &[f64])>,
    k: &Consts,
    flow: &Analytic<'_>,
    steps: &[StepInfo<[f64; 2]>],
    x: &mut [f64],
    y: &mut [f64],
    bx: &[f64],
    by: &[f64],
) {
    let mut buf = Buf::new();
    let n = x.len().min(y.len()).min(bx.len()).min(by.len());
    let mode = Mode {
        held: held.is_some(),
        freeze: true,
        switch: false,
        own_goals: false,
    };
    for start in (0..n).step_by(CHUNK) {
        let m = CHUNK.min(n - start);
        let r = start..start + m;
        buf.n = m;
        buf.x[..m].copy_from_slice(&x[r.clone()]);
        buf.y[..m].copy_from_slice(&y[r.clone()]);
        buf.bx[..m].copy_from_slice(&bx[r.clone()]);
        buf.by[..m].copy_from_slice(&by[r.clone()]);
        if let Some((vx, vy)) = held {
            for i in 0..m {
                buf.vx[i] = vx.get(start + i).copied().unwrap_or(0.0);
                buf.vy[i] = vy.get(start + i).copied().unwrap_or(0.0);
            }
        }
        run_chunk(simd, mode, k, flow, None, steps, &mut buf);
        x[r.clone()].copy_from_slice(&buf.x[..m]);
        y[r].copy_from_slice(&buf.y[..m]);
    }
}

/// Integrates the ensemble on the calling thread. `table` is [`stage_table`]'s output.
pub fn integrate(params: &EnsembleParams, table: &[[f64; 6]], state: &mut EnsembleState) {
    integrate_with(Simd::detect(), params, table, state)
}

/// [`integrate`] with a chosen instruction set; one the CPU lacks falls back to the baseline.
pub fn integrate_with(simd: Simd, params: &EnsembleParams, table: &[[f64; 6]], state: &mut EnsembleState) {
    let steps = steps_of(&table[..params.steps.min(table.len())], params.dt_s);
    let EnsembleState { x, y, bias_x, bias_y } = state;
    run_serial(
        simd,
        None,
        &consts(params),
        &analytic(params),
        &steps,
        x,
        y,
        bias_x,
        bias_y,
    );
}

/// Integrates with held through-water commands `(vx, vy)` per vehicle (one
/// underwater leg of sampled control).
pub fn integrate_held(params: &EnsembleParams, table: &[[f64; 6]], state: &mut EnsembleState, vx: &[f64], vy: &[f64]) {
    let steps = steps_of(&table[..params.steps.min(table.len())], params.dt_s);
    let EnsembleState { x, y, bias_x, bias_y } = state;
    run_serial(
        Simd::detect(),
        Some((vx, vy)),
        &consts(params),
        &analytic(params),
        &steps,
        x,
        y,
        bias_x,
        bias_y,
    );
}

/// The controller's through-water commands for every vehicle at one instant
/// (`h` is the flow's time-only term then), written into `vx`, `vy`.
pub fn commands(params: &EnsembleParams, h: [f64; 2], state: &EnsembleState, vx: &mut Vec<f64>, vy: &mut Vec<f64>) {
    let k = consts(params);
    let flow = analytic(params);
    vx.clear();
    vy.clear();
    for i in 0..state.len() {
        let (px, py) = (state.x[i], state.y[i]);
        let f = flow.eval(&h, Scalar(px), Scalar(py));
        let (a, b) = kernel::command(&k, params.goal, (f.0.0, f.1.0), px, py);
        vx.push(a);
        vy.push(b);
    }
}

/// Integrates the ensemble on the current rayon pool, one task per chunk.
#[cfg(feature = "parallel")]
pub fn integrate_parallel(params: &EnsembleParams, table: &[[f64; 6]], state: &mut EnsembleState) {
    use rayon::prelude::*;
    let k = consts(params);
    let flow = analytic(params);
    let simd = Simd::detect();
    let steps = steps_of(&table[..params.steps.min(table.len())], params.dt_s);
    let EnsembleState { x, y, bias_x, bias_y } = state;
    x.par_chunks_mut(CHUNK)
        .zip(y.par_chunks_mut(CHUNK))
        .zip(bias_x.par_chunks(CHUNK))
        .zip(bias_y.par_chunks(CHUNK))
        .for_each(|(((x, y), bx), by)| run_serial(simd, None, &k, &flow, &steps, x, y, bx, by));
}

/// The benchmark workload of docs/benchmark.md.
pub mod benchmark {
    use super::*;

    /// Step, s.
    pub const DT_S: f64 = 60.0;
    /// Steps (24 h).
    pub const STEPS: usize = 1440;
    /// Radius of the starting ring, m.
    pub const RING_RADIUS_M: f64 = 20_000.0;
    /// Mean of the per-vehicle biases, m/s.
    pub const BIAS_MEAN_M_S: [f64; 2] = [-0.0764, -0.0083];
    /// Standard deviation of each bias component, m/s.
    pub const BIAS_STD_M_S: f64 = 0.02;

    /// The benchmark's tidal model flow: `(0.15, 0.03) + 0.10 (1 + x/100 km) cos(ωt) (cos 30°, sin 30°)`,
    /// ω = 2π / 12.4206 h.
    pub fn model_flow() -> crate::flows::flow::ModelFlow {
        crate::flows::flow::ModelFlow::Tidal {
            mean: [0.15, 0.03],
            amplitude_gradient_per_m: [1.0e-5, 0.0],
            constituents: vec![Constituent {
                name: "M2-like".into(),
                major: 0.10,
                minor: 0.0,
                inclination_deg: 30.0,
                phase_deg: 0.0,
                period_h: Some(12.4206),
            }],
        }
    }

    /// The shared parameters.
    pub fn params() -> EnsembleParams {
        EnsembleParams {
            goal: [0.0, 0.0],
            speed_m_s: 0.24,
            max_cross_fraction: 0.999,
            arrival_radius_m: 200.0,
            mean: [0.15, 0.03],
            gradient_per_m: [1.0e-5, 0.0],
            dt_s: DT_S,
            steps: STEPS,
        }
    }

    /// The harmonic part `h(t)` of [`model_flow`].
    pub fn series() -> HarmonicSeries {
        match model_flow() {
            crate::flows::flow::ModelFlow::Tidal { constituents, .. } => {
                HarmonicSeries::from_constituents(&constituents, "benchmark").unwrap_or_default()
            }
            _ => HarmonicSeries::default(),
        }
    }

    /// `n` vehicles evenly on the ring (vehicle 0 due east), each with a bias
    /// drawn from `N(BIAS_MEAN, BIAS_STD² I)` by a PCG64 seeded with `seed`.
    pub fn initial_state(n: usize, seed: u64) -> EnsembleState {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
        let mut s = EnsembleState::default();
        for i in 0..n {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            s.x.push(RING_RADIUS_M * a.cos());
            s.y.push(RING_RADIUS_M * a.sin());
            let (u, v): (f64, f64) = (StandardNormal.sample(&mut rng), StandardNormal.sample(&mut rng));
            s.bias_x.push(BIAS_MEAN_M_S[0] + BIAS_STD_M_S * u);
            s.bias_y.push(BIAS_MEAN_M_S[1] + BIAS_STD_M_S * v);
        }
        s
    }

    /// Final position of vehicle 0, m.
    pub fn position(state: &EnsembleState, i: usize) -> Option<Vec2> {
        Some(Vec2::new(*state.x.get(i)?, *state.y.get(i)?))
    }
}
