//! A grid axis with what finds a coordinate's interval quickly (shared by
//! the gridded kernel and the shore's mask lookups).

/// One axis with the data to find a coordinate's interval quickly.
pub(crate) struct Axis {
    pub(crate) a: Vec<f64>,
    /// `(a₀, 1/Δ)` when the spacing is uniform to 1e-9 relative (then the
    /// fraction within an interval is computed without a division, and may
    /// differ from the general formula by a few units in the last place).
    pub(crate) uniform: Option<(f64, f64)>,
    /// Other axes (a model file's coordinates, stored as f32, are uniform only
    /// to ~1e-7): equal bins over the axis, each with the last node at or
    /// before its start, so a coordinate's interval is a lookup and a step or
    /// two instead of a binary search.
    pub(crate) bins: Vec<u32>,
    /// Bins per metre.
    pub(crate) inv_bin: f64,
}

/// Most bins of an axis's lookup table (per node, and in all).
const BINS_PER_NODE: usize = 4;
const MAX_BINS: usize = 1 << 16;

impl Axis {
    /// The axis of the strictly increasing coordinates `a`.
    pub(crate) fn new(a: &[f64]) -> Self {
        let n = a.len();
        let uniform = (n >= 2).then(|| (a[n - 1] - a[0]) / (n - 1) as f64).and_then(|d| {
            let ok = a.windows(2).all(|w| ((w[1] - w[0]) - d).abs() <= 1e-9 * d.abs());
            (ok && d > 0.0).then_some((a[0], 1.0 / d))
        });
        let (mut bins, mut inv_bin) = (Vec::new(), 0.0);
        if uniform.is_none() && n >= 2 && a[n - 1] > a[0] {
            // Bins no wider than the narrowest interval where the table stays small.
            let span = a[n - 1] - a[0];
            let narrowest = a.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
            let count = ((span / narrowest).ceil() as usize + 1).clamp(1, (BINS_PER_NODE * n).min(MAX_BINS));
            inv_bin = count as f64 / span;
            let mut i = 0;
            bins = (0..count)
                .map(|b| {
                    let start = a[0] + b as f64 / inv_bin;
                    while i + 2 < n && a[i + 1] <= start {
                        i += 1;
                    }
                    i as u32
                })
                .collect();
        }
        Self {
            a: a.to_vec(),
            uniform,
            bins,
            inv_bin,
        }
    }

    /// Index `i` and fraction `w` of `x`, clamped, and whether `x` was outside
    /// (the same as `flow::locate`).
    #[inline(always)]
    pub(crate) fn locate(&self, x: f64) -> (usize, f64, bool) {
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
            // The last node at or before x (at most n − 2): from the bin's, a step or two either way.
            None => {
                let b = (((x - a[0]) * self.inv_bin) as usize).min(self.bins.len().saturating_sub(1));
                let mut i = self.bins.get(b).map_or(0, |&i| i as usize);
                while i > 0 && a[i] > x {
                    i -= 1;
                }
                while i + 2 < n && a[i + 1] <= x {
                    i += 1;
                }
                (i, (x - a[i]) / (a[i + 1] - a[i]), false)
            }
        }
    }
}
