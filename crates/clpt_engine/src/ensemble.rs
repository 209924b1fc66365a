//! Many real vehicles at once: the throughput path (docs/benchmark.md).
//!
//! The single-vehicle integrator in [`crate::simulate`] is written for
//! clarity with nalgebra types. This module is written for speed and is
//! checked against it to 1e-6 m: positions and biases are kept as a structure
//! of arrays, every time-only term of the model flow is evaluated once per RK4
//! stage time for all vehicles (not once per vehicle), the step is branch-free
//! so the compiler vectorises it, and nothing allocates inside the loop.
//!
//! It handles the flows of the form `F_M(p, t) = mean + (1 + g·p) h(t)`:
//! constant flows (`h = 0`) and every tidal flow, with one constant bias per
//! vehicle. Arrival follows the benchmark's rule: a vehicle within the arrival
//! radius at the start of a step does not move in that step.

use crate::flow::ModelFlowField;
use crate::geom::Vec2;
use crate::tide::{Constituent, HarmonicSeries};
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};

/// Vehicles per chunk: a chunk's arrays (4 × 8 B × 256) stay in L1 while all steps run.
pub const CHUNK: usize = 256;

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

#[derive(Clone, Copy)]
struct Consts {
    gx0: f64,
    gy0: f64,
    mx: f64,
    my: f64,
    grx: f64,
    gry: f64,
    s2: f64,
    lim: f64,
    r2_arr: f64,
}

impl Consts {
    fn new(p: &EnsembleParams) -> Self {
        Self {
            gx0: p.goal[0],
            gy0: p.goal[1],
            mx: p.mean[0],
            my: p.mean[1],
            grx: p.gradient_per_m[0],
            gry: p.gradient_per_m[1],
            s2: p.speed_m_s * p.speed_m_s,
            lim: p.max_cross_fraction * p.speed_m_s,
            r2_arr: p.arrival_radius_m * p.arrival_radius_m,
        }
    }

    /// Net velocity of a real vehicle (docs/model.md §2) with bias `(bx, by)`.
    #[inline(always)]
    fn velocity(&self, x: f64, y: f64, bx: f64, by: f64, hx: f64, hy: f64) -> (f64, f64) {
        let scale = 1.0 + self.grx * x + self.gry * y;
        let fx = self.mx + scale * hx;
        let fy = self.my + scale * hy;
        let dx = self.gx0 - x;
        let dy = self.gy0 - y;
        let r2 = dx * dx + dy * dy;
        let r2 = if r2 > 1e-12 { r2 } else { 1e-12 };
        let inv_r = 1.0 / r2.sqrt();
        let tx = dx * inv_r;
        let ty = dy * inv_r;
        // c = F·N with N = (−T_y, T_x), clipped to ±lim without a branch.
        let c = fy * tx - fx * ty;
        let c = if c > self.lim { self.lim } else { c };
        let c = if c < -self.lim { -self.lim } else { c };
        let w = (self.s2 - c * c).sqrt();
        // V = −c N + w T + F + b
        (c * ty + w * tx + fx + bx, -c * tx + w * ty + fy + by)
    }

    /// Net velocity with a held through-water command `(vx, vy)` (sampled control).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn velocity_held(&self, x: f64, y: f64, bx: f64, by: f64, vx: f64, vy: f64, hx: f64, hy: f64) -> (f64, f64) {
        let scale = 1.0 + self.grx * x + self.gry * y;
        (vx + self.mx + scale * hx + bx, vy + self.my + scale * hy + by)
    }

    /// The controller's through-water command at `(x, y)` for the model flow with `h(t) = (hx, hy)`.
    fn command(&self, x: f64, y: f64, hx: f64, hy: f64) -> (f64, f64) {
        let (vx, vy) = self.velocity(x, y, 0.0, 0.0, hx, hy);
        let scale = 1.0 + self.grx * x + self.gry * y;
        (vx - (self.mx + scale * hx), vy - (self.my + scale * hy))
    }
}

/// Slices of one chunk: positions, biases and (sampled control) held commands.
struct Chunk<'a> {
    x: &'a mut [f64],
    y: &'a mut [f64],
    bx: &'a [f64],
    by: &'a [f64],
    vx: &'a [f64],
    vy: &'a [f64],
}

impl<'a> Chunk<'a> {
    /// A chunk under continuous control (no held commands).
    fn continuous(x: &'a mut [f64], y: &'a mut [f64], bx: &'a [f64], by: &'a [f64]) -> Self {
        Self {
            x,
            y,
            bx,
            by,
            vx: &[],
            vy: &[],
        }
    }
}

/// Integrates one chunk of vehicles through all steps of `table`; with
/// `HELD`, each vehicle keeps its through-water command `(vx, vy)`.
#[inline(always)]
fn chunk_generic<const HELD: bool>(k: &Consts, table: &[[f64; 6]], dt: f64, c: Chunk<'_>) {
    let mut n = c.x.len().min(c.y.len()).min(c.bx.len()).min(c.by.len());
    if HELD {
        n = n.min(c.vx.len()).min(c.vy.len());
    }
    let (x, y, bx, by) = (&mut c.x[..n], &mut c.y[..n], &c.bx[..n], &c.by[..n]);
    let (vx, vy) = if HELD {
        (&c.vx[..n], &c.vy[..n])
    } else {
        (&c.vx[..0], &c.vy[..0])
    };
    let h2 = 0.5 * dt;
    let h6 = dt / 6.0;
    for row in table {
        let [h0x, h0y, h1x, h1y, h2x, h2y] = *row;
        for i in 0..n {
            let (px, py, bxi, byi) = (x[i], y[i], bx[i], by[i]);
            let dx = k.gx0 - px;
            let dy = k.gy0 - py;
            let active = if dx * dx + dy * dy > k.r2_arr { h6 } else { 0.0 };
            let vel = |qx: f64, qy: f64, hx: f64, hy: f64| {
                if HELD {
                    k.velocity_held(qx, qy, bxi, byi, vx[i], vy[i], hx, hy)
                } else {
                    k.velocity(qx, qy, bxi, byi, hx, hy)
                }
            };
            let (k1x, k1y) = vel(px, py, h0x, h0y);
            let (k2x, k2y) = vel(px + h2 * k1x, py + h2 * k1y, h1x, h1y);
            let (k3x, k3y) = vel(px + h2 * k2x, py + h2 * k2y, h1x, h1y);
            let (k4x, k4y) = vel(px + dt * k3x, py + dt * k3y, h2x, h2y);
            x[i] = px + active * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
            y[i] = py + active * (k1y + 2.0 * k2y + 2.0 * k3y + k4y);
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn chunk_avx2<const HELD: bool>(k: &Consts, table: &[[f64; 6]], dt: f64, c: Chunk<'_>) {
    chunk_generic::<HELD>(k, table, dt, c)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2")]
fn chunk_avx512<const HELD: bool>(k: &Consts, table: &[[f64; 6]], dt: f64, c: Chunk<'_>) {
    chunk_generic::<HELD>(k, table, dt, c)
}

/// The vector instruction set the ensemble kernel runs with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Simd {
    /// The build's baseline (SSE2 on x86-64, scalar or simd128 on wasm32).
    Baseline,
    /// AVX2, 4 lanes of f64.
    Avx2,
    /// AVX-512F, 8 lanes of f64.
    Avx512,
}

impl Simd {
    /// The widest set this CPU has, unless `CLPT_SIMD=baseline|avx2` asks for less
    /// (for comparisons; an unknown or unsupported value is ignored).
    pub fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            let want = std::env::var("CLPT_SIMD").unwrap_or_default();
            let avx512 = std::arch::is_x86_feature_detected!("avx512f");
            let avx2 = std::arch::is_x86_feature_detected!("avx2");
            match want.as_str() {
                "baseline" => Self::Baseline,
                "avx2" if avx2 => Self::Avx2,
                _ if avx512 => Self::Avx512,
                _ if avx2 => Self::Avx2,
                _ => Self::Baseline,
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        Self::Baseline
    }

    /// True when this CPU can run `self`.
    pub fn is_supported(self) -> bool {
        match self {
            Self::Baseline => true,
            #[cfg(target_arch = "x86_64")]
            Self::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(target_arch = "x86_64")]
            Self::Avx512 => {
                std::arch::is_x86_feature_detected!("avx512f") && std::arch::is_x86_feature_detected!("avx2")
            }
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// A short name for reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::Baseline => "baseline",
            Self::Avx2 => "avx2",
            Self::Avx512 => "avx512",
        }
    }
}

/// Runs one chunk with the instruction set `simd` (which [`Simd::detect`] checked).
fn run_chunk<const HELD: bool>(simd: Simd, k: &Consts, table: &[[f64; 6]], dt: f64, c: Chunk<'_>) {
    match simd {
        // SAFETY: `Simd::detect` / `is_supported` returned these only when the CPU supports them.
        #[cfg(target_arch = "x86_64")]
        Simd::Avx512 => unsafe { chunk_avx512::<HELD>(k, table, dt, c) },
        #[cfg(target_arch = "x86_64")]
        Simd::Avx2 => unsafe { chunk_avx2::<HELD>(k, table, dt, c) },
        _ => chunk_generic::<HELD>(k, table, dt, c),
    }
}

/// Integrates the ensemble on the calling thread. `table` is [`stage_table`]'s output.
pub fn integrate(params: &EnsembleParams, table: &[[f64; 6]], state: &mut EnsembleState) {
    integrate_with(Simd::detect(), params, table, state)
}

/// [`integrate`] with a chosen instruction set; one the CPU lacks falls back to the baseline.
pub fn integrate_with(simd: Simd, params: &EnsembleParams, table: &[[f64; 6]], state: &mut EnsembleState) {
    let simd = if simd.is_supported() { simd } else { Simd::Baseline };
    let k = Consts::new(params);
    let table = &table[..params.steps.min(table.len())];
    let EnsembleState { x, y, bias_x, bias_y } = state;
    for (((x, y), bx), by) in x
        .chunks_mut(CHUNK)
        .zip(y.chunks_mut(CHUNK))
        .zip(bias_x.chunks(CHUNK))
        .zip(bias_y.chunks(CHUNK))
    {
        run_chunk::<false>(simd, &k, table, params.dt_s, Chunk::continuous(x, y, bx, by));
    }
}

/// Integrates with held through-water commands `(vx, vy)` per vehicle (one
/// underwater leg of sampled control).
pub fn integrate_held(params: &EnsembleParams, table: &[[f64; 6]], state: &mut EnsembleState, vx: &[f64], vy: &[f64]) {
    let simd = Simd::detect();
    let k = Consts::new(params);
    let table = &table[..params.steps.min(table.len())];
    let EnsembleState { x, y, bias_x, bias_y } = state;
    for (((((x, y), bx), by), vx), vy) in x
        .chunks_mut(CHUNK)
        .zip(y.chunks_mut(CHUNK))
        .zip(bias_x.chunks(CHUNK))
        .zip(bias_y.chunks(CHUNK))
        .zip(vx.chunks(CHUNK))
        .zip(vy.chunks(CHUNK))
    {
        run_chunk::<true>(simd, &k, table, params.dt_s, Chunk { x, y, bx, by, vx, vy });
    }
}

/// The controller's through-water commands for every vehicle at one instant
/// (`h` is the flow's time-only term then), written into `vx`, `vy`.
pub fn commands(params: &EnsembleParams, h: [f64; 2], state: &EnsembleState, vx: &mut Vec<f64>, vy: &mut Vec<f64>) {
    let k = Consts::new(params);
    vx.clear();
    vy.clear();
    for i in 0..state.len() {
        let (a, b) = k.command(state.x[i], state.y[i], h[0], h[1]);
        vx.push(a);
        vy.push(b);
    }
}

/// Integrates the ensemble on the current rayon pool, one task per chunk.
#[cfg(feature = "parallel")]
pub fn integrate_parallel(params: &EnsembleParams, table: &[[f64; 6]], state: &mut EnsembleState) {
    use rayon::prelude::*;
    let k = Consts::new(params);
    let simd = Simd::detect();
    let table = &table[..params.steps.min(table.len())];
    let EnsembleState { x, y, bias_x, bias_y } = state;
    x.par_chunks_mut(CHUNK)
        .zip(y.par_chunks_mut(CHUNK))
        .zip(bias_x.par_chunks(CHUNK))
        .zip(bias_y.par_chunks(CHUNK))
        .for_each(|(((x, y), bx), by)| {
            run_chunk::<false>(simd, &k, table, params.dt_s, Chunk::continuous(x, y, bx, by))
        });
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
    pub fn model_flow() -> crate::flow::ModelFlow {
        crate::flow::ModelFlow::Tidal {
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
            crate::flow::ModelFlow::Tidal { constituents, .. } => {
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
