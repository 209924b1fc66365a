//! Gridded model flows in the vectorised kernel: bilinear in space, linear in
//! time, exactly the interpolant of [`GriddedFlow::sample`] (and its clamping
//! at the edges).
//!
//! The velocities are stored node-interleaved (`[u, v]` per node, slices one
//! after another) so a cell's four corners are two pairs of adjacent 16-byte
//! loads. The time weights of each RK4 stage time are computed once for all
//! vehicles. The gathers run lane by lane in scalar code (there is no gather in
//! `simd128`, and AVX2's is no faster than scalar loads on the CPUs measured);
//! the controller around them stays vectorised.
//!
//! Leaving the grid: at the start of every step (the sample positions, as in
//! `simulate`) a vehicle outside the grid is recorded; with
//! [`OutsidePolicy::Error`] the ensemble then fails with the first such time
//! and position. A land mask stops vehicles through [`Flow::keep_moving`].

use crate::flow::{GriddedFlow, OutsidePolicy};
use crate::kernel::Flow;
use crate::lanes::Lanes;
use std::sync::Mutex;

/// One axis with the data to find a coordinate's interval quickly.
struct Axis {
    a: Vec<f64>,
    /// `(a₀, 1/Δ)` when the spacing is uniform to 1e-9 relative (then the
    /// fraction within an interval is computed without a division, and may
    /// differ from the general formula by a few units in the last place).
    uniform: Option<(f64, f64)>,
}

impl Axis {
    fn new(a: &[f64]) -> Self {
        let n = a.len();
        let uniform = (n >= 2).then(|| (a[n - 1] - a[0]) / (n - 1) as f64).and_then(|d| {
            let ok = a.windows(2).all(|w| ((w[1] - w[0]) - d).abs() <= 1e-9 * d.abs());
            (ok && d > 0.0).then_some((a[0], 1.0 / d))
        });
        Self { a: a.to_vec(), uniform }
    }

    /// Index `i` and fraction `w` of `x`, clamped, and whether `x` was outside
    /// (the same as `flow::locate`).
    #[inline(always)]
    fn locate(&self, x: f64) -> (usize, f64, bool) {
        let a = &self.a;
        let n = a.len();
        if n < 2 {
            return (0, 0.0, false);
        }
        if x < a[0] {
            return (0, 0.0, true);
        }
        if x > a[n - 1] {
            return (n - 2, 1.0, true);
        }
        match self.uniform {
            // No division on a uniform axis: the fraction is the scaled coordinate's remainder.
            Some((a0, inv_d)) => {
                let f = (x - a0) * inv_d;
                let i = (f as usize).min(n - 2);
                (i, f - i as f64, false)
            }
            None => {
                let i = a.partition_point(|&v| v <= x).clamp(1, n - 1) - 1;
                (i, (x - a[i]) / (a[i + 1] - a[i]), false)
            }
        }
    }
}

/// The time slices and weights of one stage time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct GridStage {
    /// Offsets of the two slices in the node array (nodes, not values).
    k: [usize; 2],
    /// Their weights.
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
    nx: usize,
    ny: usize,
    nt: usize,
    /// `[u, v]` at node `(it, iy, ix)`: index `(it ny + iy) nx + ix`.
    uv: Vec<[f64; 2]>,
    policy: OutsidePolicy,
    /// The earliest step start with a vehicle outside the grid: `(t, x, y)`.
    outside: Mutex<Option<(f64, f64, f64)>>,
}

impl GridFlow {
    /// The kernel's form of `g` (validated by `ModelFlow::field`).
    pub fn new(g: &GriddedFlow) -> Self {
        let (nx, ny, nt) = (g.x_m.len(), g.y_m.len(), g.t_s.len());
        let mut uv = Vec::with_capacity(nx * ny * nt);
        for it in 0..nt {
            for iy in 0..ny {
                for ix in 0..nx {
                    uv.push([g.u[it][iy][ix], g.v[it][iy][ix]]);
                }
            }
        }
        Self {
            x: Axis::new(&g.x_m),
            y: Axis::new(&g.y_m),
            t: Axis::new(&g.t_s),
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
        let (k, w) = if self.nt == 1 {
            ([0, 0], [1.0, 0.0])
        } else {
            let (it, wt, _) = self.t.locate(t_s);
            ([it, it + 1], [1.0 - wt, wt])
        };
        let slice = self.nx * self.ny;
        GridStage {
            k: [k[0] * slice, k[1] * slice],
            w,
            check,
            t_s,
        }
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
        let (c00, c10, c01, c11) = ((1.0 - wx) * (1.0 - wy), wx * (1.0 - wy), (1.0 - wx) * wy, wx * wy);
        let nx = self.nx;
        // One bounds check per slice: the cell's corners are [0], [1], [nx], [nx + 1].
        let corner = |k: usize| -> (f64, f64) {
            let Some(c) = self.uv.get(k + row..k + row + nx + 2) else {
                return (0.0, 0.0);
            };
            let (a, b, d, e) = (c[0], c[1], c[nx], c[nx + 1]);
            (
                a[0] * c00 + b[0] * c10 + d[0] * c01 + e[0] * c11,
                a[1] * c00 + b[1] * c10 + d[1] * c01 + e[1] * c11,
            )
        };
        let (u0, v0) = corner(s.k[0]);
        let (mut fu, mut fv) = (s.w[0] * u0, s.w[0] * v0);
        if s.w[1] != 0.0 {
            let (u1, v1) = corner(s.k[1]);
            fu += s.w[1] * u1;
            fv += s.w[1] * v1;
        }
        (fu, fv, ox || oy)
    }
}

impl Flow for GridFlow {
    type Stage = GridStage;
    #[inline(always)]
    fn eval<V: Lanes>(&self, s: &GridStage, x: V, y: V) -> (V, V) {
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

    fn at(&self, t_s: f64, x: f64, y: f64) -> (f64, f64) {
        let (u, v, _) = self.value(&self.stage(t_s, false), x, y);
        (u, v)
    }
}
