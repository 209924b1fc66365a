//! Gridded model flows in the vectorised kernel: bilinear in space, linear in
//! time, exactly the interpolant of [`GriddedFlow::sample`] (and its clamping
//! at the edges).
//!
//! The velocities are stored by pairs of adjacent time slices, each node as
//! `[u(tₖ), v(tₖ), u(tₖ₊₁), v(tₖ₊₁)]` (one 32-byte load gives both times), so
//! a cell's four corners are four loads and the bilinear sums of both slices
//! run side by side; the time weighting follows, in the same order of
//! operations as the one-slice-at-a-time formula. This doubles the kernel's
//! copy of the velocities (`4 (nt − 1)` values per node instead of `2 nt`).
//! The time weights of each RK4 stage time are computed once for all
//! vehicles. On uniform axes (the usual model grid) the cell indices, the
//! node offsets (as integers in an f64's mantissa: no saturating conversion
//! per lane) and the weights are computed in the vectors, the corner values
//! are gathered lane by lane in scalar code (there is no gather in `simd128`,
//! and AVX2's is no faster than scalar loads on the CPUs measured), and the
//! result goes back into the vectors; other axes go lane by lane through the
//! scalar interpolant.
//!
//! Leaving the grid: at the start of every step (the sample positions, as in
//! `simulate`) a vehicle outside the grid is recorded; with
//! [`OutsidePolicy::Error`] the ensemble then fails with the first such time
//! and position. Land (the mask, a coastline) strands vehicles through
//! [`crate::fleet::shore`], as for every flow kind.

use crate::fleet::axis::Axis;
use crate::fleet::kernel::{CHUNK, Flow, Scratch};
use crate::fleet::lanes::{Lanes, Scalar};
use crate::flows::flow::{GriddedFlow, OutsidePolicy};
use std::sync::Mutex;

/// A uniform axis in the form the vector path needs.
#[derive(Debug, Clone, Copy, PartialEq)]
struct UniformAxis {
    a0: f64,
    inv_d: f64,
    last: f64,
    /// `n − 1` and `n − 2`, as f64.
    n1: f64,
    n2: f64,
}

/// `1.5 × 2⁵²`: adding and subtracting it rounds an f64 below 2⁵¹ in magnitude to an integer.
const ROUND: f64 = 6_755_399_441_055_744.0;

/// `2⁵²`: an integer `0 ≤ r < 2⁵²` plus this is exact, with `r` in its mantissa bits.
const TWO_52: f64 = 4_503_599_627_370_496.0;
const MANTISSA: u64 = (1 << 52) - 1;

impl UniformAxis {
    fn of(axis: &Axis) -> Option<Self> {
        let (a0, inv_d) = axis.uniform?;
        let n = axis.a.len();
        Some(Self {
            a0,
            inv_d,
            last: axis.a[n - 1],
            n1: (n - 1) as f64,
            n2: (n - 2) as f64,
        })
    }

    /// The cell index `i` (as f64, in `0 ..= n−2`) and the fraction `w ∈ [0, 1]`
    /// of the coordinates `x`, clamped to the axis. At a node the index may be
    /// the cell on either side (with `w` 1 or 0): the interpolant is the same.
    #[inline(always)]
    fn cells<V: Lanes>(&self, x: V) -> (V, V) {
        let f = x
            .sub(V::splat(self.a0))
            .mul(V::splat(self.inv_d))
            .max(V::splat(0.0))
            .min(V::splat(self.n1));
        let round = V::splat(ROUND);
        let i = f
            .sub(V::splat(0.5))
            .add(round)
            .sub(round)
            .max(V::splat(0.0))
            .min(V::splat(self.n2));
        (i, f.sub(i))
    }

    /// Bit `l` set where lane `l` of `x` is inside the axis (NaN is not).
    #[inline(always)]
    fn inside_bits<V: Lanes>(&self, x: V) -> u32 {
        V::splat(self.a0).le_bits(x) & x.le_bits(V::splat(self.last))
    }
}

/// The time slices and weights of one stage time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct GridStage {
    /// Offset of the stage's pair of slices in the node array (nodes, not values).
    pair: usize,
    /// The weights of the pair's two slices.
    w: [f64; 2],
    /// The stage is a step's start: check for vehicles outside the grid.
    check: bool,
    /// The stage time, s (for the outside report).
    t_s: f64,
}

/// A gridded flow ready for the kernel.
pub(crate) struct GridFlow {
    x: Axis,
    y: Axis,
    t: Axis,
    /// Both space axes when both are uniform (the vector path).
    uniform: Option<(UniformAxis, UniformAxis)>,
    nx: usize,
    ny: usize,
    nt: usize,
    /// `[u, v]` at node `(iy, ix)` of slices `ip` and `ip + 1` (one slice
    /// twice when there is one): index `(ip ny + iy) nx + ix`.
    uv: Vec<[f64; 4]>,
    policy: OutsidePolicy,
    /// The earliest step start with a vehicle outside the grid: `(t, x, y)`.
    outside: Mutex<Option<(f64, f64, f64)>>,
}

impl GridFlow {
    /// The kernel's form of `g` (validated by `ModelFlow::field`).
    pub fn new(g: &GriddedFlow) -> Self {
        let (nx, ny, nt) = (g.x_m.len(), g.y_m.len(), g.t_s.len());
        let pairs = nt.saturating_sub(1).max(1);
        let mut uv = Vec::with_capacity(nx * ny * pairs);
        for ip in 0..pairs {
            let next = (ip + 1).min(nt - 1);
            for iy in 0..ny {
                for ix in 0..nx {
                    uv.push([g.u[ip][iy][ix], g.v[ip][iy][ix], g.u[next][iy][ix], g.v[next][iy][ix]]);
                }
            }
        }
        let (x, y) = (Axis::new(&g.x_m), Axis::new(&g.y_m));
        let uniform = UniformAxis::of(&x).zip(UniformAxis::of(&y));
        Self {
            x,
            y,
            t: Axis::new(&g.t_s),
            uniform,
            nx,
            ny,
            nt,
            uv,
            policy: g.outside,
            outside: Mutex::new(None),
        }
    }

    /// The stage data at time `t_s`; `check` marks a step's start.
    pub fn stage(&self, t_s: f64, check: bool) -> GridStage {
        let (ip, w) = if self.nt == 1 {
            (0, [1.0, 0.0])
        } else {
            let (it, wt, _) = self.t.locate(t_s);
            (it, [1.0 - wt, wt])
        };
        GridStage {
            pair: ip * self.nx * self.ny,
            w,
            check,
            t_s,
        }
    }

    /// Whether a vehicle leaving the grid fails the run (the policy `error`).
    pub fn fails_outside(&self) -> bool {
        self.policy == OutsidePolicy::Error
    }

    /// With [`OutsidePolicy::Error`]: the first `(t, x, y)` at which a vehicle
    /// was outside the grid at the start of a step.
    pub fn outside_error(&self) -> Option<(f64, f64, f64)> {
        if self.policy != OutsidePolicy::Error {
            return None;
        }
        *self.outside.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// True when `(x, y)` is outside the grid.
    pub fn is_outside(&self, x: f64, y: f64) -> bool {
        self.x.locate(x).2 || self.y.locate(y).2
    }

    /// Records a vehicle outside the grid at a step start.
    #[cold]
    pub fn note_outside(&self, t: f64, x: f64, y: f64) {
        let mut o = self.outside.lock().unwrap_or_else(|e| e.into_inner());
        if o.is_none_or(|(t0, _, _)| t < t0) {
            *o = Some((t, x, y));
        }
    }

    /// `F_M` at one position for stage `s`, and whether it was outside the grid.
    #[inline(always)]
    fn value(&self, s: &GridStage, x: f64, y: f64) -> (f64, f64, bool) {
        let (ix, wx, ox) = self.x.locate(x);
        let (iy, wy, oy) = self.y.locate(y);
        let row = iy * self.nx + ix;
        let weights = [(1.0 - wx) * (1.0 - wy), wx * (1.0 - wy), (1.0 - wx) * wy, wx * wy];
        let (fu, fv) = self.interpolate::<Scalar>(self.pair_slices(s), s, row, weights);
        (fu, fv, ox || oy)
    }

    /// The nodes of stage `s`'s pair of slices.
    #[inline(always)]
    fn pair_slices(&self, s: &GridStage) -> &[[f64; 4]] {
        self.uv.get(s.pair..s.pair + self.nx * self.ny).unwrap_or(&[])
    }

    /// `F_M` in the cell whose first node is `row` of `slices` (stage `s`'s
    /// pair), with the bilinear `weights` of its corners `[00, 10, 01, 11]`:
    /// each slice's bilinear sum, then the time weighting.
    #[inline(always)]
    fn interpolate<V: Lanes>(&self, slices: &[[f64; 4]], s: &GridStage, row: usize, weights: [f64; 4]) -> (f64, f64) {
        // The cell's corners are nodes [0], [1], [nx], [nx + 1] from `row`.
        let corners = slices.get(row..).and_then(|c| {
            let [a, b] = c.first_chunk::<2>()?;
            let [d, e] = c.get(self.nx..)?.first_chunk::<2>()?;
            Some([a, b, d, e])
        });
        // A `match`, not a closure: a closure would not take the kernel's target features.
        match corners {
            Some(c) => V::bilinear(c, weights, s.w),
            None => (0.0, 0.0),
        }
    }

    /// The vector part of the path on uniform axes (see the module comment):
    /// records the lanes outside the grid at a step's start and returns each
    /// lane's cell `iy nx + ix + 2⁵²` (its first node in the mantissa) and the
    /// bilinear weights of its corners `[00, 10, 01, 11]`.
    #[inline(always)]
    fn cell_weights<V: Lanes>(&self, ax: &(UniformAxis, UniformAxis), s: &GridStage, x: V, y: V) -> [V; 5] {
        let (ix, wx) = ax.0.cells(x);
        let (iy, wy) = ax.1.cells(y);
        if s.check {
            let all = (1u32 << V::N) - 1;
            let inside = ax.0.inside_bits(x) & ax.1.inside_bits(y);
            if inside & all != all {
                self.note_outside_lanes(s, x, y, inside);
            }
        }
        let one = V::splat(1.0);
        let (ex, ey) = (one.sub(wx), one.sub(wy));
        // The cell's first node, an integer below 2⁵² (any grid that fits in memory).
        let row = iy.mul_add(V::splat(self.nx as f64), ix).add(V::splat(TWO_52));
        [row, ex.mul(ey), wx.mul(ey), ex.mul(wy), wx.mul(wy)]
    }

    /// `F_M` in the cell of `cell_weights`'s output `row` (as stored), with its weights.
    #[inline(always)]
    fn gather<V: Lanes>(&self, slices: &[[f64; 4]], s: &GridStage, row: f64, weights: [f64; 4]) -> (f64, f64) {
        self.interpolate::<V>(slices, s, (row.to_bits() & MANTISSA) as usize, weights)
    }

    /// The path on uniform axes for one vector of lanes.
    #[inline(always)]
    fn eval_uniform<V: Lanes>(&self, ax: &(UniformAxis, UniformAxis), s: &GridStage, x: V, y: V) -> (V, V) {
        let mut lanes = [[0.0; 16]; 5];
        for (dst, v) in lanes.iter_mut().zip(self.cell_weights(ax, s, x, y)) {
            v.store(dst);
        }
        let [rows, c00, c10, c01, c11] = &lanes;
        let slices = self.pair_slices(s);
        let (mut us, mut vs) = ([0.0; 16], [0.0; 16]);
        for l in 0..V::N {
            (us[l], vs[l]) = self.gather::<V>(slices, s, rows[l], [c00[l], c10[l], c01[l], c11[l]]);
        }
        (V::load(&us), V::load(&vs))
    }

    /// Records the lanes not in `inside` (bits) as outside the grid at stage `s`.
    #[cold]
    fn note_outside_lanes<V: Lanes>(&self, s: &GridStage, x: V, y: V, inside: u32) {
        let (mut xs, mut ys) = ([0.0; 16], [0.0; 16]);
        x.store(&mut xs);
        y.store(&mut ys);
        for l in 0..V::N {
            if inside & (1 << l) == 0 {
                self.note_outside(s.t_s, xs[l], ys[l]);
            }
        }
    }
}

impl Flow for GridFlow {
    type Stage = GridStage;
    #[inline(always)]
    fn eval<V: Lanes>(&self, s: &GridStage, x: V, y: V) -> (V, V) {
        if let Some(ax) = &self.uniform {
            return self.eval_uniform(ax, s, x, y);
        }
        let (mut xs, mut ys) = ([0.0; 16], [0.0; 16]);
        x.store(&mut xs);
        y.store(&mut ys);
        let (mut us, mut vs) = ([0.0; 16], [0.0; 16]);
        for l in 0..V::N {
            let (u, v, out) = self.value(s, xs[l], ys[l]);
            if out && s.check {
                self.note_outside(s.t_s, xs[l], ys[l]);
            }
            (us[l], vs[l]) = (u, v);
        }
        (V::load(&us), V::load(&vs))
    }

    const BATCH: bool = true;

    /// In passes over the chunk (cells and weights in the vectors, then the
    /// gathers, lane by lane), each loop iteration short and independent of the
    /// others, so the processor overlaps many vehicles' loads and sums; one
    /// vector's whole evaluation in one iteration is a long dependent chain.
    #[inline(always)]
    fn eval_chunk<V: Lanes>(
        &self,
        s: &GridStage,
        qx: &[f64],
        qy: &[f64],
        fx: &mut [f64],
        fy: &mut [f64],
        scratch: &mut Scratch,
    ) {
        let n = qx.len().min(qy.len()).min(fx.len()).min(fy.len()).min(CHUNK);
        let slices = self.pair_slices(s);
        let Some(ax) = &self.uniform else {
            for i in 0..n {
                let (u, v, out) = self.value(s, qx[i], qy[i]);
                if out && s.check {
                    self.note_outside(s.t_s, qx[i], qy[i]);
                }
                (fx[i], fy[i]) = (u, v);
            }
            return;
        };
        let n = n / V::N * V::N;
        let mut i = 0;
        while i < n {
            let (x, y) = (V::load(&qx[i..]), V::load(&qy[i..]));
            for (dst, v) in scratch.iter_mut().zip(self.cell_weights(ax, s, x, y)) {
                v.store(&mut dst[i..]);
            }
            i += V::N;
        }
        let [rows, c00, c10, c01, c11] = scratch;
        for i in 0..n {
            (fx[i], fy[i]) = self.gather::<V>(slices, s, rows[i], [c00[i], c10[i], c01[i], c11[i]]);
        }
    }

    fn at(&self, t_s: f64, x: f64, y: f64) -> (f64, f64) {
        let (u, v, _) = self.value(&self.stage(t_s, false), x, y);
        (u, v)
    }
}

#[cfg(test)]
mod tests {
    use super::Axis;
    use rand::{Rng, SeedableRng};

    /// The lookup table finds exactly the interval and fraction of the
    /// general search (`flow::locate`), on axes that are uniform only to f32
    /// precision, on irregular ones and on one with a very narrow interval.
    #[test]
    fn table_lookup_equals_the_binary_search() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
        let f32_like: Vec<f64> = (0..97)
            .map(|i| f64::from((-78.9 + i as f64 / 12.0) as f32) * 92_000.0)
            .collect();
        let mut irregular = vec![0.0];
        for _ in 0..60 {
            let last = *irregular.last().unwrap();
            irregular.push(last + rng.random_range(10.0..5000.0));
        }
        let narrow = vec![0.0, 1000.0, 1000.001, 2000.0, 5000.0];
        for axis in [f32_like, irregular, narrow] {
            let table = Axis::new(&axis);
            assert!(table.uniform.is_none() && !table.bins.is_empty());
            let (lo, hi) = (axis[0], axis[axis.len() - 1]);
            let mut xs: Vec<f64> = (0..20_000).map(|_| rng.random_range(lo - 100.0..hi + 100.0)).collect();
            xs.extend_from_slice(&axis); // every node exactly
            for x in xs {
                assert_eq!(table.locate(x), crate::flows::flow::locate(&axis, x), "x = {x}");
            }
        }
    }
}
