//! Land for the vectorised kernel: a cheap, conservative screen that tells
//! which steps cannot meet land, and the exact stranding test of
//! [`crate::simulation::simulate`] for the others.
//!
//! Most steps of most vehicles are far from any coast. Each vehicle carries a
//! *clearance*, a distance within which there is certainly no land (from
//! distance transforms of the coastline index and of the land mask); the
//! kernel subtracts each step's length bound `|Δx| + |Δy|` in the vectors, and
//! only when it is used up is the step screened in scalar code: cleared when
//! its chord stays inside coastline index cells that hold no coast segment
//! and (for a mask) its chord's nearest grid nodes all lie in a block of
//! water nodes, else through the exact test. So the kernel strands exactly
//! where the single-vehicle integrator does.

use crate::base::geom::Vec2;
use crate::fleet::axis::Axis;
use crate::flows::flow::{GriddedFlow, ModelFlowField};
use crate::land::{LocalLand, chebyshev_distance};
use crate::scenario::Prepared;
use crate::simulation::simulate::{Stranding, strand_on};

/// A gridded flow's land mask as each node's distance to land, so that a
/// short chord can be cleared from the grid cells of its two ends.
struct MaskScreen {
    x: Axis,
    y: Axis,
    /// Nodes per row and per column of `node_distance`.
    nodes_x: usize,
    nodes_y: usize,
    /// Chebyshev distance, in nodes, from each node to the nearest land node.
    node_distance: Vec<u32>,
    /// The narrowest node spacing of either axis, m.
    spacing_m: f64,
}

impl MaskScreen {
    fn new(g: &GriddedFlow) -> Option<Self> {
        let land = g.land.as_ref()?;
        let (nx, ny) = (g.x_m.len(), g.y_m.len());
        let is_land = |i: usize, j: usize| land.get(j).and_then(|r| r.get(i)).copied().unwrap_or(false);
        let narrowest = |a: &[f64]| a.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
        Some(Self {
            x: Axis::new(&g.x_m),
            y: Axis::new(&g.y_m),
            nodes_x: nx,
            nodes_y: ny,
            node_distance: chebyshev_distance(nx, ny, |c| is_land(c % nx.max(1), c / nx.max(1))),
            spacing_m: narrowest(&g.x_m).min(narrowest(&g.y_m)),
        })
    }

    /// A distance from `p` within which no point's nearest node is land, m
    /// (0 outside the grid). Land's region reaches half a spacing from a land
    /// node, `p` may be anywhere in its cell, and its cell index may be one
    /// off (see [`MaskScreen::may_meet`]): from the nearest land node to the
    /// cell's corners, two nodes of the Chebyshev distance are given away.
    fn clearance_m(&self, p: Vec2) -> f64 {
        let ((i, _, out_x), (j, _, out_y)) = (self.x.locate(p.x), self.y.locate(p.y));
        if out_x || out_y || !self.spacing_m.is_finite() {
            return 0.0;
        }
        let at = |i: usize, j: usize| self.node_distance.get(j * self.nodes_x + i).copied().unwrap_or(0);
        let nearest = at(i, j).min(at(i + 1, j)).min(at(i, j + 1)).min(at(i + 1, j + 1));
        match nearest {
            u32::MAX => f64::INFINITY,
            d => f64::from(d.saturating_sub(2)) * self.spacing_m,
        }
    }

    /// True when the chord `a → b` may sample a land node. Each end's cell
    /// index may differ from [`GriddedFlow::is_land`]'s by one (the uniform-axis
    /// shortcut rounds differently at a node), and a point's nearest node is its
    /// cell's or the next: with the two ends' cells at most one apart, every
    /// nearest node of the chord lies in the 5 × 5 block of nodes about (i0 + 1, j0 + 1).
    #[inline]
    fn may_meet(&self, a: Vec2, b: Vec2) -> bool {
        let (ia, ja) = (self.x.locate(a.x).0, self.y.locate(a.y).0);
        let (ib, jb) = (self.x.locate(b.x).0, self.y.locate(b.y).0);
        let (i0, j0) = (ia.min(ib), ja.min(jb));
        if ia.max(ib) - i0 > 1 || ja.max(jb) - j0 > 1 || !(a.x + a.y + b.x + b.y).is_finite() {
            return true;
        }
        // No land node in columns i0−1 ..= i0+3 and rows j0−1 ..= j0+3: the
        // node (i0+1, j0+1) is more than 2 nodes from land.
        let (ic, jc) = (
            (i0 + 1).min(self.nodes_x.saturating_sub(1)),
            (j0 + 1).min(self.nodes_y.saturating_sub(1)),
        );
        self.node_distance.get(jc * self.nodes_x + ic).is_none_or(|&d| d <= 2)
    }
}

/// What strands the vehicles of one prepared scenario.
pub(crate) struct Shore<'a> {
    p: &'a Prepared,
    coast: Option<&'a LocalLand>,
    mask: Option<MaskScreen>,
}

impl<'a> Shore<'a> {
    /// The land of `p` (its coastline, its flow's land mask), or `None` without land.
    pub fn of(p: &'a Prepared) -> Option<Self> {
        let mask = match &p.flow {
            ModelFlowField::Gridded(g) => MaskScreen::new(g),
            _ => None,
        };
        let coast = p.land.as_deref();
        (coast.is_some() || mask.is_some()).then_some(Self { p, coast, mask })
    }

    /// False only when the chord `a → b` certainly meets no land.
    #[inline]
    pub fn may_strand(&self, a: Vec2, b: Vec2) -> bool {
        self.coast.is_some_and(|c| c.chord_may_cross(a, b)) || self.mask.as_ref().is_some_and(|m| m.may_meet(a, b))
    }

    /// A distance from `p` within which there is certainly no land, m (0 when
    /// unknown): a vehicle can go that far before its steps need screening.
    pub fn clearance_m(&self, p: Vec2) -> f64 {
        let coast = self.coast.map_or(f64::INFINITY, |c| c.clearance_m(p));
        let mask = self.mask.as_ref().map_or(f64::INFINITY, |m| m.clearance_m(p));
        coast.min(mask)
    }

    /// Where and when a step from `t_s` over `h_s` along the chord `a → b`
    /// first meets land (exactly as the single-vehicle integrator decides).
    pub fn strand(&self, a: Vec2, b: Vec2, t_s: f64, h_s: f64) -> Option<Stranding> {
        strand_on(self.p, a, b, t_s, h_s)
    }
}

#[cfg(test)]
mod tests {
    use super::MaskScreen;
    use crate::base::geom::Vec2;
    use crate::flows::flow::{GriddedFlow, OutsidePolicy};
    use rand::{Rng, SeedableRng};

    /// The distance from `p` to the points whose nearest node is land (each
    /// land node's rectangle reaches halfway to its neighbours, and past the
    /// grid's edge), computed node by node.
    fn distance_to_mask(x: &[f64], y: &[f64], land: &[Vec<bool>], p: Vec2) -> f64 {
        let side = |a: &[f64], i: usize| {
            let lo = if i == 0 {
                f64::NEG_INFINITY
            } else {
                0.5 * (a[i - 1] + a[i])
            };
            let hi = if i + 1 == a.len() {
                f64::INFINITY
            } else {
                0.5 * (a[i] + a[i + 1])
            };
            (lo, hi)
        };
        let mut best = f64::INFINITY;
        for (j, row) in land.iter().enumerate() {
            for (i, &l) in row.iter().enumerate() {
                if l {
                    let ((x0, x1), (y0, y1)) = (side(x, i), side(y, j));
                    let dx = (x0 - p.x).max(p.x - x1).max(0.0);
                    let dy = (y0 - p.y).max(p.y - y1).max(0.0);
                    best = best.min(dx.hypot(dy));
                }
            }
        }
        best
    }

    #[test]
    fn the_mask_clearance_never_reaches_land_and_the_screen_never_misses_it() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
        for _ in 0..20 {
            let mut axis = |n: usize| {
                let mut a = vec![rng.random_range(-5000.0..5000.0)];
                for _ in 1..n {
                    let last = *a.last().unwrap();
                    a.push(last + rng.random_range(200.0..1500.0));
                }
                a
            };
            let (x, y) = (axis(30), axis(25));
            let land: Vec<Vec<bool>> = (0..y.len())
                .map(|_| (0..x.len()).map(|_| rng.random_bool(0.03)).collect())
                .collect();
            let g = GriddedFlow {
                x_m: x.clone(),
                y_m: y.clone(),
                t_s: vec![0.0],
                u: vec![vec![vec![0.0; x.len()]; y.len()]],
                v: vec![vec![vec![0.0; x.len()]; y.len()]],
                outside: OutsidePolicy::Clamp,
                land: Some(land.clone()),
            };
            let screen = MaskScreen::new(&g).expect("a mask");
            let (mut positive, mut cleared) = (0, 0);
            for _ in 0..2000 {
                let p = Vec2::new(
                    rng.random_range(x[0]..x[x.len() - 1]),
                    rng.random_range(y[0]..y[y.len() - 1]),
                );
                let c = screen.clearance_m(p);
                let d = distance_to_mask(&x, &y, &land, p);
                assert!(c <= d, "clearance {c} m at {p:?}, land {d} m away");
                positive += usize::from(c > 0.0);
                // A short chord the screen clears samples no land node.
                let q = p + Vec2::new(rng.random_range(-150.0..150.0), rng.random_range(-150.0..150.0));
                if !screen.may_meet(p, q) {
                    cleared += 1;
                    for k in 0..=64 {
                        let r = p + (q - p) * (f64::from(k) / 64.0);
                        assert!(!g.is_land(r), "cleared chord {p:?} → {q:?} meets land at {r:?}");
                    }
                }
            }
            assert!(
                positive > 200 && cleared > 200,
                "{positive} positive clearances, {cleared} cleared chords"
            );
        }
    }
}
