//! The vectorised RK4 kernel behind every ensemble: many real vehicles at
//! once, a structure of arrays in chunks of [`CHUNK`] that stay in L1 cache
//! while all steps run, written once over [`Lanes`] and instantiated for each
//! instruction set (chosen at run time on x86-64; `simd128` in the browser).
//!
//! What it integrates is the real vehicle of [`crate::simulation::simulate`]: the
//! flow-canceling controller (cross-flow term clipped to `±k s`) or a held
//! through-water command (sampled control), in the model flow plus a constant
//! bias per vehicle. The flow is a [`Flow`]: analytic (`mean + (1 + g·p) h(t)`,
//! `h` evaluated once per RK4 stage time for all vehicles) or gridded
//! (bilinear gathers, linear in time; see [`crate::fleet::grid_kernel`]).
//!
//! Per vehicle it keeps, besides position and bias, a *moving* factor (1 or 0:
//! a stopped vehicle, e.g. stranded on land, never moves again) and its
//! current goal (its own, or its transect leg's). Arrival follows the single-vehicle rule: a
//! station-keeping vehicle within the arrival radius at the start of a step
//! does not move in that step. On a continuous-control transect a step that
//! enters the arrival circle of the current goal (the straight line from its
//! start to its end, as in `simulate`) is redone in two parts, split where it
//! enters, the second toward the other end; a cheap vector test finds the few
//! candidate vehicles, and those steps are redone in scalar code.
//!
//! A held command's step in a flow affine in the position (the analytic
//! flows) is one affine map of the position, composed once per step for the
//! chunk ([`HeldStep`]).
//!
//! The controller's `1/r` and `w = √(s² − c²)` are computed as `1/√(r²)` and
//! `√(s² r² − (F×d)²) / r` (with the clipped value where `|c| > k s`), so the
//! two roots are independent and run side by side.

use crate::base::geom::{Mat2, Vec2};
#[cfg(target_arch = "x86_64")]
use crate::fleet::lanes::Pair;
use crate::fleet::lanes::{Lanes, Scalar};
use crate::fleet::shore::Shore;
use crate::flows::tide::HarmonicSeries;
use crate::simulation::simulate::entry_fraction;

/// Vehicles per chunk: a chunk's arrays (9 × 8 B × 256) stay in L1 while all steps run.
pub const CHUNK: usize = 256;

/// The vector instruction set the ensemble kernel runs with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Simd {
    /// Plain f64, one vehicle at a time (for comparisons; every target but
    /// the browser build, which runs its `simd128` kernel instead).
    Scalar,
    /// The build's baseline vector set: SSE2 on x86-64 (2 lanes), `simd128`
    /// on wasm32 built with it (2 lanes), plain f64 elsewhere.
    Baseline,
    /// AVX2 with FMA, 4 lanes of f64.
    Avx2,
    /// AVX-512F, 8 lanes of f64.
    Avx512,
}

impl Simd {
    /// The widest set this CPU has, unless `CLPT_SIMD=scalar|baseline|avx2`
    /// asks for less (for comparisons; an unknown or unsupported value is ignored).
    pub fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            let want = std::env::var("CLPT_SIMD").unwrap_or_default();
            let avx512 = Self::Avx512.is_supported();
            let avx2 = Self::Avx2.is_supported();
            match want.as_str() {
                "scalar" => Self::Scalar,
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
            // The browser build keeps only its simd128 kernel (wasm size).
            Self::Scalar => cfg!(not(all(target_arch = "wasm32", target_feature = "simd128"))),
            Self::Baseline => true,
            #[cfg(target_arch = "x86_64")]
            Self::Avx2 => std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma"),
            #[cfg(target_arch = "x86_64")]
            Self::Avx512 => std::arch::is_x86_feature_detected!("avx512f"),
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// A short name for reports (`scalar`, `sse2`, `simd128`, `avx2`, `avx512`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Scalar => "scalar",
            #[cfg(target_arch = "x86_64")]
            Self::Baseline => "sse2",
            #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
            Self::Baseline => "simd128",
            #[cfg(not(any(target_arch = "x86_64", all(target_arch = "wasm32", target_feature = "simd128"))))]
            Self::Baseline => "scalar",
            Self::Avx2 => "avx2",
            Self::Avx512 => "avx512",
        }
    }

    /// What the kernel runs with, in words (for an "about" box): the
    /// instruction set, its lanes, and how many vectors run side by side.
    pub fn describe(self) -> String {
        // (instruction set, lanes per vector, vectors interleaved per iteration)
        let (what, lanes, vectors) = match self {
            Self::Scalar => (Scalar::NAME, 1, 1),
            #[cfg(target_arch = "x86_64")]
            Self::Baseline => (crate::fleet::lanes::Sse2::NAME, 2, 2),
            #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
            Self::Baseline => (crate::fleet::lanes::Simd128::NAME, 2, 1),
            #[cfg(not(any(target_arch = "x86_64", all(target_arch = "wasm32", target_feature = "simd128"))))]
            Self::Baseline => (Scalar::NAME, 1, 1),
            #[cfg(target_arch = "x86_64")]
            Self::Avx2 => (crate::fleet::lanes::Avx2::NAME, 4, 2),
            #[cfg(target_arch = "x86_64")]
            Self::Avx512 => (crate::fleet::lanes::Avx512::NAME, 8, 2),
            #[cfg(not(target_arch = "x86_64"))]
            _ => ("unavailable on this target", 1, 1),
        };
        if vectors == 1 {
            format!("{} ({what})", self.name())
        } else {
            format!(
                "{} ({what}, {vectors} vectors interleaved: {} vehicles per iteration)",
                self.name(),
                vectors * lanes
            )
        }
    }
}

/// The kernel the ensembles of this build and CPU run with, in words (see [`Simd::describe`]).
pub fn active_kernel() -> String {
    Simd::detect().describe()
}

/// Controller and arrival constants shared by every vehicle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Consts {
    /// Station-keeping goal (transects: the end of even legs), m.
    pub goal: [f64; 2],
    /// The other end of a transect (odd legs), m; the goal when there is none.
    pub other_end: [f64; 2],
    /// `s²`, m²/s².
    pub s2: f64,
    /// Cross-flow clip `k s`, m/s.
    pub lim: f64,
    /// `max(s² − (k s)², 0)`: `w²` when the cross flow is clipped.
    pub s2_clipped: f64,
    /// Arrival radius, m.
    pub r_arr: f64,
    /// 1, read at run time: a constant in the loop would be rematerialised by
    /// V8 at every use (three 128-bit constants per stage in the wasm kernel);
    /// a value read once stays in a register (docs/kernel.md, "Browser").
    pub one: f64,
    /// The least `r²` the controller divides by, m².
    pub r2_min_m2: f64,
}

impl Consts {
    /// The constants of a controller of speed `speed_m_s`, clip fraction `k`, arrival radius `r_arr_m`.
    pub fn new(goal: [f64; 2], other_end: Option<[f64; 2]>, speed_m_s: f64, k: f64, r_arr_m: f64) -> Self {
        let s2 = speed_m_s * speed_m_s;
        let lim = k * speed_m_s;
        Self {
            goal,
            other_end: other_end.unwrap_or(goal),
            s2,
            lim,
            s2_clipped: (s2 - lim * lim).max(0.0),
            r_arr: r_arr_m,
            one: 1.0,
            r2_min_m2: 1e-12,
        }
    }

    /// The goal of leg `leg` (legs alternate between the goal and the other end).
    pub fn leg_goal(&self, leg: u32) -> [f64; 2] {
        if leg % 2 == 1 { self.other_end } else { self.goal }
    }
}

/// A model flow the kernel can evaluate for many vehicles at one RK4 stage time.
pub(crate) trait Flow: Sync {
    /// What one stage time needs, computed once for all vehicles.
    type Stage: Copy + Send + Sync;
    /// `F_M` at the lanes' positions for stage `s`.
    fn eval<V: Lanes>(&self, s: &Self::Stage, x: V, y: V) -> (V, V);
    /// `F_M` at one position and any time (the split steps of goal switches).
    fn at(&self, t_s: f64, x: f64, y: f64) -> (f64, f64);
    /// `F_M = A p + c` at stage `s`, where the flow is affine in the position
    /// `p` (`None` where it is not): then a held command's RK4 step is one
    /// affine map of the position ([`HeldStep`]).
    #[inline(always)]
    fn affine(&self, _s: &Self::Stage) -> Option<(Mat2, Vec2)> {
        None
    }
    /// The stage-major kernels evaluate this flow for the whole chunk with
    /// [`Flow::eval_chunk`] before the velocities (for a flow whose
    /// evaluation is long; the values are the same as `eval`'s).
    const BATCH: bool = false;
    /// `F_M` for stage `s` at the positions `qx, qy` (their number a multiple
    /// of `V::N`) into `fx, fy`; `scratch` is the flow's to use.
    #[inline(always)]
    fn eval_chunk<V: Lanes>(
        &self,
        s: &Self::Stage,
        qx: &[f64],
        qy: &[f64],
        fx: &mut [f64],
        fy: &mut [f64],
        _scratch: &mut Scratch,
    ) {
        let n = qx.len().min(qy.len()).min(fx.len()).min(fy.len()) / V::N * V::N;
        let mut i = 0;
        while i < n {
            let (u, v) = self.eval(s, V::load(&qx[i..]), V::load(&qy[i..]));
            u.store(&mut fx[i..]);
            v.store(&mut fy[i..]);
            i += V::N;
        }
    }
}

/// Working space of [`Flow::eval_chunk`]: five values per vehicle of a chunk.
pub(crate) type Scratch = [[f64; CHUNK]; 5];

/// One step: its start time, length, and the three RK4 stage times' data
/// (`t`, `t + h/2`, `t + h`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct StepInfo<S> {
    /// Start of the step, s.
    pub t_s: f64,
    /// Length of the step, s.
    pub h_s: f64,
    /// Stage data at `t`, `t + h/2`, `t + h`.
    pub stages: [S; 3],
}

/// `mean + (1 + g·p) h(t)`: constant flows (`h = 0`) and every tidal flow.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Analytic<'a> {
    /// Mean flow, m/s.
    pub mean: [f64; 2],
    /// Relative amplitude gradient `g`, 1/m.
    pub gradient_per_m: [f64; 2],
    /// The time-only term, for times off the stage table (transect switches).
    pub series: Option<&'a HarmonicSeries>,
    /// 1, read at run time (see [`Consts::one`]).
    pub one: f64,
}

impl Flow for Analytic<'_> {
    type Stage = [f64; 2];
    /// `mean + h + h gᵀ p`.
    #[inline(always)]
    fn affine(&self, h: &[f64; 2]) -> Option<(Mat2, Vec2)> {
        let h = Vec2::from(*h);
        let g = Vec2::from(self.gradient_per_m);
        Some((h * g.transpose(), Vec2::from(self.mean) + h))
    }
    #[inline(always)]
    fn eval<V: Lanes>(&self, h: &[f64; 2], x: V, y: V) -> (V, V) {
        let one = V::splat(self.one);
        let scale = V::splat(self.gradient_per_m[0]).mul_add(x, V::splat(self.gradient_per_m[1]).mul_add(y, one));
        (
            scale.mul_add(V::splat(h[0]), V::splat(self.mean[0])),
            scale.mul_add(V::splat(h[1]), V::splat(self.mean[1])),
        )
    }
    fn at(&self, t_s: f64, x: f64, y: f64) -> (f64, f64) {
        let h = self.series.map_or([0.0, 0.0], |s| {
            let v = s.value(t_s);
            [v.x, v.y]
        });
        let (fx, fy) = self.eval(&h, Scalar(x), Scalar(y));
        (fx.0, fy.0)
    }
}

/// Net velocity of a real vehicle (docs/model.md §2): controller toward `(gx, gy)`
/// trusting the model flow `(fx, fy)`, plus the model flow and the bias.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn velocity<V: Lanes>(k: &Consts, fx: V, fy: V, x: V, y: V, gx: V, gy: V, bx: V, by: V) -> (V, V) {
    let dx = gx.sub(x);
    let dy = gy.sub(y);
    let r2 = dx.mul_add(dx, dy.mul(dy)).max(V::splat(k.r2_min_m2));
    // cross = (F·N) r with N = (−T_y, T_x); w² r² = s² r² − cross², or its clipped value.
    let cross = fy.mul(dx).sub(fx.mul(dy));
    let wr2 = cross
        .neg_mul_add(cross, V::splat(k.s2).mul(r2))
        .max(V::splat(k.s2_clipped).mul(r2));
    let (inv_r, wr) = V::inv_sqrt_and_sqrt(r2, wr2, V::splat(k.one));
    let tx = dx.mul(inv_r);
    let ty = dy.mul(inv_r);
    let c = cross.mul(inv_r).min(V::splat(k.lim)).max(V::splat(-k.lim));
    let w = wr.mul(inv_r);
    // V = −c N + w T + F + b
    (
        c.mul_add(ty, w.mul_add(tx, fx.add(bx))),
        c.neg_mul_add(tx, w.mul_add(ty, fy.add(by))),
    )
}

/// The controller's through-water command at one position (sampled control:
/// the heading a vehicle holds until its next surfacing).
pub(crate) fn command(k: &Consts, goal: [f64; 2], flow: (f64, f64), x: f64, y: f64) -> (f64, f64) {
    let s = Scalar;
    let (vx, vy) = velocity(
        k,
        s(flow.0),
        s(flow.1),
        s(x),
        s(y),
        s(goal[0]),
        s(goal[1]),
        s(0.0),
        s(0.0),
    );
    (vx.0 - flow.0, vy.0 - flow.1)
}

/// One chunk of vehicles, padded to whole vectors (the padding repeats the
/// last vehicle and is thrown away).
pub(crate) struct Buf {
    /// Vehicles in use.
    pub n: usize,
    pub x: [f64; CHUNK],
    pub y: [f64; CHUNK],
    pub bx: [f64; CHUNK],
    pub by: [f64; CHUNK],
    /// Held through-water commands (sampled control).
    pub vx: [f64; CHUNK],
    pub vy: [f64; CHUNK],
    /// Each vehicle's current goal (its leg's on a transect).
    pub gx: [f64; CHUNK],
    pub gy: [f64; CHUNK],
    /// 1 for a vehicle that moves, 0 for a stopped one.
    pub moving: [f64; CHUNK],
    /// Station keeping: false at the first index of a vector whose vehicles
    /// have all stopped or arrived (they move no more: the kernel skips them).
    live: [bool; CHUNK],
    /// Transect leg of each vehicle.
    pub leg: [u32; CHUNK],
    /// Positions at the start of the current step (with land only).
    from_x: [f64; CHUNK],
    from_y: [f64; CHUNK],
    /// The step may enter the arrival circle (with land: decided after the step).
    may_switch: [bool; CHUNK],
    /// With land: how far each vehicle can still go with certainly no land
    /// about, m (see [`crate::fleet::shore`]); the step is screened once it is used up.
    pub clearance_m: [f64; CHUNK],
    /// Stage-major kernels: the last RK4 stage's velocity and the running sum
    /// `k1 + 2 k2 + 2 k3`, m/s.
    stage_vx: [f64; CHUNK],
    stage_vy: [f64; CHUNK],
    sum_vx: [f64; CHUNK],
    sum_vy: [f64; CHUNK],
    /// Batched flows ([`Flow::BATCH`]): a stage's positions and `F_M` there, m and m/s.
    qx: [f64; CHUNK],
    qy: [f64; CHUNK],
    fx: [f64; CHUNK],
    fy: [f64; CHUNK],
    scratch: Scratch,
}

impl Buf {
    /// An empty chunk.
    pub fn new() -> Box<Self> {
        Box::new(Self {
            n: 0,
            x: [0.0; CHUNK],
            y: [0.0; CHUNK],
            bx: [0.0; CHUNK],
            by: [0.0; CHUNK],
            vx: [0.0; CHUNK],
            vy: [0.0; CHUNK],
            gx: [0.0; CHUNK],
            gy: [0.0; CHUNK],
            moving: [1.0; CHUNK],
            live: [true; CHUNK],
            leg: [0; CHUNK],
            from_x: [0.0; CHUNK],
            from_y: [0.0; CHUNK],
            may_switch: [false; CHUNK],
            clearance_m: [0.0; CHUNK],
            stage_vx: [0.0; CHUNK],
            stage_vy: [0.0; CHUNK],
            sum_vx: [0.0; CHUNK],
            sum_vy: [0.0; CHUNK],
            qx: [0.0; CHUNK],
            qy: [0.0; CHUNK],
            fx: [0.0; CHUNK],
            fy: [0.0; CHUNK],
            scratch: [[0.0; CHUNK]; 5],
        })
    }

    /// Repeats the last vehicle into the padding up to the next whole vector
    /// of the widest kernel (16 lanes), so a small fleet pays for no more.
    pub fn pad(&mut self) {
        let Some(last) = self.n.checked_sub(1) else { return };
        for i in self.n..(self.n.div_ceil(16) * 16).min(CHUNK) {
            self.x[i] = self.x[last];
            self.y[i] = self.y[last];
            self.bx[i] = self.bx[last];
            self.by[i] = self.by[last];
            self.vx[i] = self.vx[last];
            self.vy[i] = self.vy[last];
            self.gx[i] = self.gx[last];
            self.gy[i] = self.gy[last];
            self.moving[i] = self.moving[last];
            self.leg[i] = self.leg[last];
        }
    }
}

/// How the vehicles of a kernel call steer and stop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Mode {
    /// Hold the through-water commands `vx, vy` (sampled control).
    pub held: bool,
    /// Station keeping: a vehicle within the arrival radius does not move.
    pub freeze: bool,
    /// Continuous-control transect: per-vehicle goals, switched inside the step.
    pub switch: bool,
    /// Station keeping at each vehicle's own goal (`Buf::gx, gy`) rather than
    /// at the one goal of the constants.
    pub own_goals: bool,
}

/// What the velocity of a vector of vehicles needs besides its position.
#[derive(Clone, Copy)]
struct LaneData<V> {
    gx: V,
    gy: V,
    bx: V,
    by: V,
    hvx: V,
    hvy: V,
}

/// The velocity at one RK4 stage (a function, not a closure: closures do not
/// take the `#[target_feature]` of the function they are inlined into).
#[inline(always)]
fn stage_velocity<V: Lanes, F: Flow, const HELD: bool>(
    k: &Consts,
    flow: &F,
    s: &F::Stage,
    qx: V,
    qy: V,
    l: &LaneData<V>,
) -> (V, V) {
    let (fx, fy) = flow.eval(s, qx, qy);
    velocity_in::<V, HELD>(k, fx, fy, qx, qy, l)
}

/// The velocity at one RK4 stage where the model flow is `(fx, fy)`.
#[inline(always)]
fn velocity_in<V: Lanes, const HELD: bool>(k: &Consts, fx: V, fy: V, qx: V, qy: V, l: &LaneData<V>) -> (V, V) {
    if HELD {
        (l.hvx.add(fx).add(l.bx), l.hvy.add(fy).add(l.by))
    } else {
        velocity(k, fx, fy, qx, qy, l.gx, l.gy, l.bx, l.by)
    }
}

/// The per-vehicle data of vehicles `i..i + V::N` that the velocity needs besides the position.
#[inline(always)]
fn lane_data<V: Lanes, const HELD: bool, const GOALS: bool>(k: &Consts, b: &Buf, i: usize) -> LaneData<V> {
    let (gx, gy) = if GOALS {
        (V::load(&b.gx[i..]), V::load(&b.gy[i..]))
    } else {
        (V::splat(k.goal[0]), V::splat(k.goal[1]))
    };
    let (hvx, hvy) = if HELD {
        (V::load(&b.vx[i..]), V::load(&b.vy[i..]))
    } else {
        (V::splat(0.0), V::splat(0.0))
    };
    LaneData {
        gx,
        gy,
        bx: V::load(&b.bx[i..]),
        by: V::load(&b.by[i..]),
        hvx,
        hvy,
    }
}

/// Integrates one chunk through `steps`. `STAGED`: each of the first three RK4
/// stages runs over the whole chunk before the next (their velocities kept in
/// `b`), so a loop iteration is one stage and the processor overlaps the
/// square-root/division chains of several vehicles; otherwise a vehicle's four
/// stages run in one iteration (fewer loads and stores). The two give the same
/// numbers bit for bit: each vehicle's operations are the same, in the same order.
/// `HELD`: sampled control; `FREEZE`: station keeping; `GOALS`: each vehicle's
/// goal read from `b` (a transect's legs without `FREEZE`, each one's own
/// station-keeping goal with it), else the goal of `k`.
#[inline(always)]
fn chunk<V: Lanes, F: Flow, const HELD: bool, const FREEZE: bool, const GOALS: bool, const STAGED: bool>(
    k: &Consts,
    flow: &F,
    shore: Option<&Shore>,
    steps: &[StepInfo<F::Stage>],
    b: &mut Buf,
) {
    let n = b.n.div_ceil(V::N) * V::N;
    let zero = V::splat(0.0);
    let two = V::splat(k.one + k.one);
    let r2_arr = V::splat(k.r_arr * k.r_arr);
    // Station keeping: a vehicle that has arrived, or stopped, keeps its
    // position for good, so a vector of such vehicles is skipped (a map stops
    // the vehicles of the cells it has the values of; the tuned loop of
    // docs/benchmark.md skips arrived vehicles too). Not with held commands,
    // whose step is cheap, nor with batched flows, evaluated for the whole chunk.
    let skip_done = FREEZE && !HELD && !F::BATCH;
    let all_lanes = (1u32 << V::N) - 1;
    if skip_done {
        let mut i = 0;
        while i < n {
            b.live[i] = lanes_move::<V, GOALS>(k, b, i, V::load(&b.x[i..]), V::load(&b.y[i..]), all_lanes);
            i += V::N;
        }
    }
    for st in steps {
        let h = V::splat(st.h_s);
        let h2 = V::splat(0.5 * st.h_s);
        let h6 = V::splat(st.h_s / 6.0);
        let [s0, s1, s2] = &st.stages;
        if shore.is_some() {
            b.from_x[..n].copy_from_slice(&b.x[..n]);
            b.from_y[..n].copy_from_slice(&b.y[..n]);
        }
        if HELD && let Some(step) = HeldStep::of(flow, st) {
            held_step::<V, FREEZE, GOALS>(k, &step, shore.is_some(), b, n);
            if let Some(shore) = shore {
                strand_chunk(k, flow, shore, st, b);
            }
            continue;
        }
        if STAGED {
            // Stages 1–3 over the chunk; the sum k1 + 2 k2 + 2 k3 as below.
            for (stage, half) in [(s0, None), (s1, Some(h2)), (s1, Some(h2))] {
                if F::BATCH {
                    match half {
                        None => flow.eval_chunk::<V>(
                            stage,
                            &b.x[..n],
                            &b.y[..n],
                            &mut b.fx[..n],
                            &mut b.fy[..n],
                            &mut b.scratch,
                        ),
                        Some(a) => batch_flow::<V, F>(flow, stage, a, b, n),
                    }
                }
                // Each kind of stage in a loop of its own, without branches inside.
                match half {
                    None => stage_pass::<V, F, HELD, GOALS, true>(k, flow, stage, h2, skip_done, b, n),
                    Some(h2) => stage_pass::<V, F, HELD, GOALS, false>(k, flow, stage, h2, skip_done, b, n),
                }
            }
            if F::BATCH {
                batch_flow::<V, F>(flow, s2, h, b, n);
            }
        }
        let mut i = 0;
        while i < n {
            if skip_done && !b.live[i] {
                i += V::N;
                continue;
            }
            let px = V::load(&b.x[i..]);
            let py = V::load(&b.y[i..]);
            let lane = lane_data::<V, HELD, GOALS>(k, b, i);
            let (gx, gy) = (lane.gx, lane.gy);
            let moving = V::load(&b.moving[i..]);
            let mut act = h6.mul(moving);
            if FREEZE {
                act = unless_arrived(act, gx, gy, px, py, r2_arr);
            }
            if skip_done {
                // Vehicles that do not move in this step never move again.
                b.live[i] = act.le_bits(zero) != all_lanes;
            }
            // The RK4 sum k1 + 2 k2 + 2 k3 + k4 accumulates as the stages go (fewer live registers).
            let (k3x, k3y, sx, sy) = if STAGED {
                (
                    V::load(&b.stage_vx[i..]),
                    V::load(&b.stage_vy[i..]),
                    V::load(&b.sum_vx[i..]),
                    V::load(&b.sum_vy[i..]),
                )
            } else {
                let (k1x, k1y) = stage_velocity::<V, F, HELD>(k, flow, s0, px, py, &lane);
                let (k2x, k2y) =
                    stage_velocity::<V, F, HELD>(k, flow, s1, h2.mul_add(k1x, px), h2.mul_add(k1y, py), &lane);
                let (sx, sy) = (k2x.mul_add(two, k1x), k2y.mul_add(two, k1y));
                let (k3x, k3y) =
                    stage_velocity::<V, F, HELD>(k, flow, s1, h2.mul_add(k2x, px), h2.mul_add(k2y, py), &lane);
                (k3x, k3y, k3x.mul_add(two, sx), k3y.mul_add(two, sy))
            };
            let (q4x, q4y) = (h.mul_add(k3x, px), h.mul_add(k3y, py));
            let (k4x, k4y) = if STAGED && F::BATCH {
                let (fx, fy) = (V::load(&b.fx[i..]), V::load(&b.fy[i..]));
                velocity_in::<V, HELD>(k, fx, fy, q4x, q4y, &lane)
            } else {
                stage_velocity::<V, F, HELD>(k, flow, s2, q4x, q4y, &lane)
            };
            let (sx, sy) = (sx.add(k4x), sy.add(k4y));
            let nx = act.mul_add(sx, px);
            let ny = act.mul_add(sy, py);
            nx.store(&mut b.x[i..]);
            ny.store(&mut b.y[i..]);
            if shore.is_some() {
                use_clearance(b, i, (px, py), (nx, ny));
            }
            if GOALS && !FREEZE {
                // A transect: a step can enter the circle of radius r about the goal only if
                // |a − g| ≤ r + |b − a|: with e = |a−g|² − r² − |b−a|², only if
                // e ≤ 0 or e² ≤ 4 r² |b−a|² (no square root).
                let (ux, uy) = (nx.sub(px), ny.sub(py));
                let (dx, dy) = (px.sub(gx), py.sub(gy));
                let uu = ux.mul_add(ux, uy.mul(uy));
                let e = dx.mul_add(dx, dy.mul(dy)).sub(r2_arr).sub(uu);
                let test = e.min(e.mul(e).sub(V::splat(4.0).mul(r2_arr).mul(uu)));
                let bits = test.le_bits(zero);
                if bits != 0 {
                    let mut ax = [0.0; 16];
                    let mut ay = [0.0; 16];
                    px.store(&mut ax);
                    py.store(&mut ay);
                    for lane in 0..V::N {
                        if bits & (1 << lane) != 0 && i + lane < b.n {
                            if shore.is_some() {
                                b.may_switch[i + lane] = true;
                            } else {
                                split_at_switch(k, flow, st, b, i + lane, ax[lane], ay[lane]);
                            }
                        }
                    }
                }
            }
            i += V::N;
        }
        if let Some(shore) = shore {
            strand_chunk(k, flow, shore, st, b);
        }
    }
}

/// One of the first three RK4 stages of a stage-major step over the chunk's
/// first `n` vehicles: the velocity at `p` (`FIRST`) or at `p + h2 k`, where
/// `k` is the last stage's velocity, and the running sum `k1 + 2 k2 + 2 k3`;
/// with `skip_done`, not for the vectors `Buf::live` marks done.
#[inline(always)]
fn stage_pass<V: Lanes, F: Flow, const HELD: bool, const GOALS: bool, const FIRST: bool>(
    k: &Consts,
    flow: &F,
    stage: &F::Stage,
    h2: V,
    skip_done: bool,
    b: &mut Buf,
    n: usize,
) {
    // 2 from a run-time value (see `Consts::one`).
    let two = V::splat(k.one + k.one);
    let mut i = 0;
    while i < n {
        if skip_done && !b.live[i] {
            i += V::N;
            continue;
        }
        let px = V::load(&b.x[i..]);
        let py = V::load(&b.y[i..]);
        let lane = lane_data::<V, HELD, GOALS>(k, b, i);
        let (qx, qy) = if FIRST {
            (px, py)
        } else {
            (
                h2.mul_add(V::load(&b.stage_vx[i..]), px),
                h2.mul_add(V::load(&b.stage_vy[i..]), py),
            )
        };
        let (vx, vy) = if F::BATCH {
            let (fx, fy) = (V::load(&b.fx[i..]), V::load(&b.fy[i..]));
            velocity_in::<V, HELD>(k, fx, fy, qx, qy, &lane)
        } else {
            stage_velocity::<V, F, HELD>(k, flow, stage, qx, qy, &lane)
        };
        let (sx, sy) = if FIRST {
            (vx, vy)
        } else {
            (
                vx.mul_add(two, V::load(&b.sum_vx[i..])),
                vy.mul_add(two, V::load(&b.sum_vy[i..])),
            )
        };
        vx.store(&mut b.stage_vx[i..]);
        vy.store(&mut b.stage_vy[i..]);
        sx.store(&mut b.sum_vx[i..]);
        sy.store(&mut b.sum_vy[i..]);
        i += V::N;
    }
}

/// One RK4 step of a held through-water command `v` with bias `b` in a flow
/// affine in the position, `F_M = A(t) p + c(t)`: every stage is affine in
/// the position and in `u = v + b`, so the step is `p + (P p + Q u + r)`
/// (the RK4 weights `h/6` included) for every vehicle; the same RK4 in exact
/// arithmetic, a few operations per vehicle instead of four flow evaluations.
#[derive(Debug, Clone, Copy, PartialEq)]
struct HeldStep {
    p: Mat2,
    q: Mat2,
    r: Vec2,
}

/// An affine function of the position and of `u`: `x p + u u + c`.
#[derive(Debug, Clone, Copy)]
struct Affine {
    x: Mat2,
    u: Mat2,
    c: Vec2,
}

impl Affine {
    /// `p + s f`.
    fn position_plus(s: f64, f: &Self) -> Self {
        Self {
            x: Mat2::identity() + f.x * s,
            u: f.u * s,
            c: f.c * s,
        }
    }

    /// The stage velocity `A q + c + u` at the position `q = self`.
    fn velocity(&self, (a, c): (Mat2, Vec2)) -> Self {
        Self {
            x: a * self.x,
            u: a * self.u + Mat2::identity(),
            c: a * self.c + c,
        }
    }
}

impl HeldStep {
    /// The step `st` of `flow`, if the flow is affine in the position.
    #[inline(always)]
    fn of<F: Flow>(flow: &F, st: &StepInfo<F::Stage>) -> Option<Self> {
        let [s0, s1, s2] = &st.stages;
        let (a0, a1, a2) = (flow.affine(s0)?, flow.affine(s1)?, flow.affine(s2)?);
        let h = st.h_s;
        let start = Affine {
            x: Mat2::identity(),
            u: Mat2::zeros(),
            c: Vec2::zeros(),
        };
        let k1 = start.velocity(a0);
        let k2 = Affine::position_plus(0.5 * h, &k1).velocity(a1);
        let k3 = Affine::position_plus(0.5 * h, &k2).velocity(a1);
        let k4 = Affine::position_plus(h, &k3).velocity(a2);
        let w = h / 6.0;
        Some(Self {
            p: (k1.x + (k2.x + k3.x) * 2.0 + k4.x) * w,
            q: (k1.u + (k2.u + k3.u) * 2.0 + k4.u) * w,
            r: (k1.c + (k2.c + k3.c) * 2.0 + k4.c) * w,
        })
    }
}

/// Moves the first `n` vehicles of `b` (held commands) by one [`HeldStep`];
/// a stopped vehicle, or (`FREEZE`) one within the arrival radius of its goal,
/// stays. With `land`, what the step used of each vehicle's clearance.
#[inline(always)]
fn held_step<V: Lanes, const FREEZE: bool, const GOALS: bool>(
    k: &Consts,
    step: &HeldStep,
    land: bool,
    b: &mut Buf,
    n: usize,
) {
    let r2_arr = V::splat(k.r_arr * k.r_arr);
    let m = |v: f64| V::splat(v);
    let (p, q, r) = (&step.p, &step.q, &step.r);
    let (p00, p01, p10, p11) = (m(p[(0, 0)]), m(p[(0, 1)]), m(p[(1, 0)]), m(p[(1, 1)]));
    let (q00, q01, q10, q11) = (m(q[(0, 0)]), m(q[(0, 1)]), m(q[(1, 0)]), m(q[(1, 1)]));
    let (r0, r1) = (m(r.x), m(r.y));
    let mut i = 0;
    while i < n {
        let px = V::load(&b.x[i..]);
        let py = V::load(&b.y[i..]);
        let lane = lane_data::<V, true, GOALS>(k, b, i);
        let ux = lane.hvx.add(lane.bx);
        let uy = lane.hvy.add(lane.by);
        let mut act = V::load(&b.moving[i..]);
        if FREEZE {
            act = unless_arrived(act, lane.gx, lane.gy, px, py, r2_arr);
        }
        let sx = p00.mul_add(px, p01.mul_add(py, q00.mul_add(ux, q01.mul_add(uy, r0))));
        let sy = p10.mul_add(px, p11.mul_add(py, q10.mul_add(ux, q11.mul_add(uy, r1))));
        let nx = act.mul_add(sx, px);
        let ny = act.mul_add(sy, py);
        nx.store(&mut b.x[i..]);
        ny.store(&mut b.y[i..]);
        if land {
            use_clearance(b, i, (px, py), (nx, ny));
        }
        i += V::N;
    }
}

/// `act` for the vehicles at `(px, py)` outside the arrival radius (`r2_arr`
/// its square) of their goals `(gx, gy)`, 0 for those inside (station keeping).
#[inline(always)]
fn unless_arrived<V: Lanes>(act: V, gx: V, gy: V, px: V, py: V, r2_arr: V) -> V {
    let dx = gx.sub(px);
    let dy = gy.sub(py);
    dx.mul_add(dx, dy.mul(dy)).gt_select(r2_arr, act, V::splat(0.0))
}

/// Station keeping: whether any of vehicles `i..i + V::N`, at `(x, y)`, moves
/// in the next step (it moves and is outside its goal's arrival radius).
#[inline(always)]
fn lanes_move<V: Lanes, const GOALS: bool>(k: &Consts, b: &Buf, i: usize, x: V, y: V, all_lanes: u32) -> bool {
    let (gx, gy) = if GOALS {
        (V::load(&b.gx[i..]), V::load(&b.gy[i..]))
    } else {
        (V::splat(k.goal[0]), V::splat(k.goal[1]))
    };
    let r2_arr = V::splat(k.r_arr * k.r_arr);
    let next = unless_arrived(V::load(&b.moving[i..]), gx, gy, x, y, r2_arr);
    next.le_bits(V::splat(0.0)) != all_lanes
}

/// Takes from the land clearance of vehicles `i..i + V::N` what their step
/// from `p` to `n` used: |Δx| + |Δy|, which bounds the step's length.
#[inline(always)]
fn use_clearance<V: Lanes>(b: &mut Buf, i: usize, (px, py): (V, V), (nx, ny): (V, V)) {
    let zero = V::splat(0.0);
    let (dx, dy) = (nx.sub(px), ny.sub(py));
    let used = dx.max(zero.sub(dx)).add(dy.max(zero.sub(dy)));
    V::load(&b.clearance_m[i..]).sub(used).store(&mut b.clearance_m[i..]);
}

/// A batched flow's values at stage `s` at the positions `p + a k` of the
/// first `n` vehicles (`k` the last stage's velocity), into `b.fx, b.fy`.
#[inline(always)]
fn batch_flow<V: Lanes, F: Flow>(flow: &F, s: &F::Stage, a: V, b: &mut Buf, n: usize) {
    let mut i = 0;
    while i < n {
        a.mul_add(V::load(&b.stage_vx[i..]), V::load(&b.x[i..]))
            .store(&mut b.qx[i..]);
        a.mul_add(V::load(&b.stage_vy[i..]), V::load(&b.y[i..]))
            .store(&mut b.qy[i..]);
        i += V::N;
    }
    flow.eval_chunk::<V>(
        s,
        &b.qx[..n],
        &b.qy[..n],
        &mut b.fx[..n],
        &mut b.fy[..n],
        &mut b.scratch,
    );
}

/// After a step with land: strands the vehicles whose step met it, and makes
/// the goal switches of the steps that may have entered the arrival circle,
/// with `simulate`'s rule when a step does both (the first event wins).
#[inline(never)]
fn strand_chunk<F: Flow>(k: &Consts, flow: &F, shore: &Shore, st: &StepInfo<F::Stage>, b: &mut Buf) {
    for i in 0..b.n {
        let may_switch = std::mem::take(&mut b.may_switch[i]);
        // Inside its clearance (strictly) a step meets no land.
        if (b.clearance_m[i] > 0.0 && !may_switch) || b.moving[i] == 0.0 {
            continue;
        }
        let (a, end) = (Vec2::new(b.from_x[i], b.from_y[i]), Vec2::new(b.x[i], b.y[i]));
        let entry = if may_switch {
            entry_fraction(a, end, Vec2::new(b.gx[i], b.gy[i]), k.r_arr)
        } else {
            None
        };
        let mut strand = None;
        if entry.is_some() || (a != end && shore.may_strand(a, end)) {
            strand = shore.strand(a, end, st.t_s, st.h_s);
            // A switch happens unless the coast comes first; then the rest of the step is checked.
            let switch = match (entry, strand) {
                (Some(tau), Some(s)) => s.t_s > st.t_s + tau * st.h_s,
                (entry, _) => entry.is_some(),
            };
            if switch {
                strand = split_at_switch(k, flow, st, b, i, a.x, a.y)
                    .and_then(|(at, h1)| shore.strand(at, Vec2::new(b.x[i], b.y[i]), st.t_s + h1, st.h_s - h1));
            }
        }
        match strand {
            Some(s) => {
                (b.x[i], b.y[i]) = (s.position_m.x, s.position_m.y);
                b.moving[i] = 0.0;
            }
            None => b.clearance_m[i] = shore.clearance_m(Vec2::new(b.x[i], b.y[i])),
        }
    }
}

/// One RK4 step of one vehicle toward `goal` (the scalar form of [`chunk`]'s step).
#[allow(clippy::too_many_arguments)]
fn rk4_one<F: Flow>(k: &Consts, flow: &F, goal: [f64; 2], b: (f64, f64), t: f64, h: f64, x: f64, y: f64) -> (f64, f64) {
    let s = Scalar;
    let vel = |t: f64, x: f64, y: f64| {
        let (fx, fy) = flow.at(t, x, y);
        let (vx, vy) = velocity(k, s(fx), s(fy), s(x), s(y), s(goal[0]), s(goal[1]), s(b.0), s(b.1));
        (vx.0, vy.0)
    };
    let th = t + 0.5 * h;
    let k1 = vel(t, x, y);
    let k2 = vel(th, x + 0.5 * h * k1.0, y + 0.5 * h * k1.1);
    let k3 = vel(th, x + 0.5 * h * k2.0, y + 0.5 * h * k2.1);
    let k4 = vel(t + h, x + h * k3.0, y + h * k3.1);
    (
        x + h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0),
        y + h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1),
    )
}

/// Redoes vehicle `i`'s step from `(ax, ay)` when it enters its goal's arrival
/// circle: to the entry point toward the old goal, the rest toward the new one
/// (as `simulate` does). Returns where and how far into the step it switched.
#[cold]
fn split_at_switch<F: Flow>(
    k: &Consts,
    flow: &F,
    st: &StepInfo<F::Stage>,
    b: &mut Buf,
    i: usize,
    ax: f64,
    ay: f64,
) -> Option<(Vec2, f64)> {
    let goal = [b.gx[i], b.gy[i]];
    let tau = entry_fraction(Vec2::new(ax, ay), Vec2::new(b.x[i], b.y[i]), Vec2::from(goal), k.r_arr)?;
    let bias = (b.bx[i], b.by[i]);
    let h1 = tau * st.h_s;
    let (sx, sy) = rk4_one(k, flow, goal, bias, st.t_s, h1, ax, ay);
    b.leg[i] += 1;
    let next = k.leg_goal(b.leg[i]);
    (b.gx[i], b.gy[i]) = (next[0], next[1]);
    (b.x[i], b.y[i]) = rk4_one(k, flow, next, bias, st.t_s + h1, st.h_s - h1, sx, sy);
    Some((Vec2::new(sx, sy), h1))
}

// Never inlined: in the browser a kernel function that is called once per
// chunk is moved by V8 from its baseline compiler to its optimising one after
// the first chunks; inlined into a caller that runs once, it would stay in
// the baseline tier (half the speed) for the whole ensemble. (wasm-opt
// inlines functions with one caller whatever their size, so the wasm kernel
// is also called through a function pointer: see `dispatch`.)
// `$staged`: the stage-major loop for every flow; `$batched`: a batched
// gridded flow (`Flow::BATCH`) evaluated for the whole chunk, in the
// stage-major loop even where `$staged` is false (docs/kernel.md).
macro_rules! instantiate {
    ($name:ident, $lanes:ty, $staged:literal, $batched:literal, $($feature:literal)?) => {
        #[inline(never)]
        $(#[target_feature(enable = $feature)])?
        fn $name<F: Flow, const HELD: bool, const FREEZE: bool, const GOALS: bool>(
            k: &Consts,
            flow: &F,
            shore: Option<&Shore>,
            steps: &[StepInfo<F::Stage>],
            b: &mut Buf,
        ) {
            // A batched flow needs the stage-major loop.
            if F::BATCH && $batched {
                chunk::<$lanes, F, HELD, FREEZE, GOALS, true>(k, flow, shore, steps, b)
            } else {
                chunk::<$lanes, F, HELD, FREEZE, GOALS, $staged>(k, flow, shore, steps, b)
            }
        }
    };
}

#[cfg(not(all(target_arch = "wasm32", target_feature = "simd128")))]
instantiate!(chunk_scalar, Scalar, false, true,);
#[cfg(target_arch = "x86_64")]
instantiate!(chunk_sse2, Pair<crate::fleet::lanes::Sse2>, true, true,);
#[cfg(target_arch = "x86_64")]
instantiate!(chunk_avx2, Pair<crate::fleet::lanes::Avx2>, true, true, "avx2,fma");
#[cfg(target_arch = "x86_64")]
instantiate!(chunk_avx512, Pair<crate::fleet::lanes::Avx512>, false, false, "avx512f");
#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
instantiate!(chunk_simd128, crate::fleet::lanes::Simd128, true, true,);

/// A kernel instantiation.
#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
type ChunkFn<F> = fn(&Consts, &F, Option<&Shore>, &[StepInfo<<F as Flow>::Stage>], &mut Buf);

/// Runs one chunk with `simd` (which must be supported: see [`Simd::is_supported`]).
fn dispatch<F: Flow, const HELD: bool, const FREEZE: bool, const GOALS: bool>(
    simd: Simd,
    k: &Consts,
    flow: &F,
    shore: Option<&Shore>,
    steps: &[StepInfo<F::Stage>],
    b: &mut Buf,
) {
    match simd {
        // SAFETY: `run_chunk` passes only sets that `Simd::is_supported` confirmed on this CPU.
        #[cfg(target_arch = "x86_64")]
        Simd::Avx512 => unsafe { chunk_avx512::<F, HELD, FREEZE, GOALS>(k, flow, shore, steps, b) },
        #[cfg(target_arch = "x86_64")]
        Simd::Avx2 => unsafe { chunk_avx2::<F, HELD, FREEZE, GOALS>(k, flow, shore, steps, b) },
        #[cfg(target_arch = "x86_64")]
        Simd::Baseline => chunk_sse2::<F, HELD, FREEZE, GOALS>(k, flow, shore, steps, b),
        // The browser build has only the simd128 kernel (the scalar one is not supported there: size).
        #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
        _ => {
            // Through an opaque function pointer, which neither LLVM nor wasm-opt inlines.
            let kernel: ChunkFn<F> = chunk_simd128::<F, HELD, FREEZE, GOALS>;
            std::hint::black_box(kernel)(k, flow, shore, steps, b)
        }
        #[cfg(not(all(target_arch = "wasm32", target_feature = "simd128")))]
        _ => chunk_scalar::<F, HELD, FREEZE, GOALS>(k, flow, shore, steps, b),
    }
}

/// Integrates one chunk `b` through `steps` in `mode` with `simd` (an
/// unsupported set falls back to the baseline), stranding vehicles on `shore`.
pub(crate) fn run_chunk<F: Flow>(
    simd: Simd,
    mode: Mode,
    k: &Consts,
    flow: &F,
    shore: Option<&Shore>,
    steps: &[StepInfo<F::Stage>],
    b: &mut Buf,
) {
    let simd = if simd.is_supported() { simd } else { Simd::Baseline };
    b.pad();
    // GOALS: every vehicle's goal is read from the chunk (a transect's legs, or each one's own goal);
    // with FREEZE it is station keeping there, without it a continuous-control transect.
    match (mode.held, mode.freeze, mode.switch, mode.own_goals) {
        (false, true, _, false) => dispatch::<F, false, true, false>(simd, k, flow, shore, steps, b),
        (false, true, _, true) => dispatch::<F, false, true, true>(simd, k, flow, shore, steps, b),
        (false, false, true, _) => dispatch::<F, false, false, true>(simd, k, flow, shore, steps, b),
        (false, false, false, _) => dispatch::<F, false, false, false>(simd, k, flow, shore, steps, b),
        (true, true, _, false) => dispatch::<F, true, true, false>(simd, k, flow, shore, steps, b),
        (true, true, _, true) => dispatch::<F, true, true, true>(simd, k, flow, shore, steps, b),
        (true, false, _, _) => dispatch::<F, true, false, false>(simd, k, flow, shore, steps, b),
    }
}
