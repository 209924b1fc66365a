//! A loaded velocity field: eastward/northward m/s at the grid's nodes for
//! the times of a window, a static land mask, and sampling at
//! `(t_unix_s, lat_deg, lon_deg)`.
//!
//! Interpolation (docs/netcdf.md, "Sampling"): bilinear in the grid's index
//! space (for a 1-D lon/lat grid that is bilinear in longitude and latitude;
//! for a curvilinear grid the cell is found by inverting each cell's bilinear
//! map), then linear in time between the two bracketing times. A point is
//! land (`None`) when any of the four nodes of its cell is land: no value is
//! made up from the land side of a coast. Outside the grid or outside the
//! file's first..last time is `None` as well; a file with a single time is a
//! steady field, valid at every time.

use crate::describe::{GridKind, Layer, Pair, unwrap_lon};
use crate::locate::Locator;

/// The horizontal coordinates of the loaded nodes.
#[derive(Debug, Clone, PartialEq)]
pub enum Horizontal {
    /// Strictly increasing longitude and latitude axes, degrees (longitudes continuous, may pass 180).
    Rectilinear {
        /// Longitudes of the columns, degrees east.
        lon_deg: Vec<f64>,
        /// Latitudes of the rows, degrees north.
        lat_deg: Vec<f64>,
    },
    /// 2-D longitude/latitude of each node, `[j * nx + i]`, degrees.
    Curvilinear {
        /// Longitudes, degrees east (continuous about the grid's first node).
        lon_deg: Vec<f64>,
        /// Latitudes, degrees north.
        lat_deg: Vec<f64>,
        /// The point locator of these nodes.
        locator: Box<Locator>,
    },
}

/// A velocity field read from a file: values `[t][j][i]` at `ny × nx` nodes.
#[derive(Debug, Clone, PartialEq)]
pub struct OceanField {
    /// The pair of variables read.
    pub pair: Pair,
    /// The layer read.
    pub layer: Layer,
    /// The file's grid kind.
    pub kind: GridKind,
    /// Node rows.
    pub ny: usize,
    /// Node columns.
    pub nx: usize,
    /// The nodes' coordinates.
    pub horizontal: Horizontal,
    /// Times of the slices, s since 1970-01-01T00:00:00Z (one or none: steady).
    pub times_unix_s: Vec<f64>,
    /// Eastward velocity `[t][j][i]` flattened, m/s; 0 at land nodes.
    pub u_east_m_s: Vec<f64>,
    /// Northward velocity, as `u_east_m_s`.
    pub v_north_m_s: Vec<f64>,
    /// Land nodes `[j][i]` flattened: the mask, a fill value, NaN, or missing at any loaded time.
    pub land: Vec<bool>,
    /// What the file lacks or was assumed about it (no reference date, levels not reaching the surface, …).
    pub warnings: Vec<String>,
    /// What the loading did (level chosen, averages, rotations, mask).
    pub notes: Vec<String>,
}

impl OceanField {
    /// Number of time slices (at least 1).
    pub fn slices(&self) -> usize {
        self.times_unix_s.len().max(1)
    }

    /// Longitude and latitude of node `(j, i)`, degrees.
    pub fn node_lon_lat(&self, j: usize, i: usize) -> (f64, f64) {
        match &self.horizontal {
            Horizontal::Rectilinear { lon_deg, lat_deg } => (lon_deg[i], lat_deg[j]),
            Horizontal::Curvilinear { lon_deg, lat_deg, .. } => (lon_deg[j * self.nx + i], lat_deg[j * self.nx + i]),
        }
    }

    /// Bounds `(lon_min, lon_max, lat_min, lat_max)` of the nodes, degrees.
    pub fn bounds_deg(&self) -> (f64, f64, f64, f64) {
        let (lon, lat): (&[f64], &[f64]) = match &self.horizontal {
            Horizontal::Rectilinear { lon_deg, lat_deg } => (lon_deg, lat_deg),
            Horizontal::Curvilinear { lon_deg, lat_deg, .. } => (lon_deg, lat_deg),
        };
        let mm = |v: &[f64]| {
            v.iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)))
        };
        let ((a, b), (c, d)) = (mm(lon), mm(lat));
        (a, b, c, d)
    }

    /// The fraction of nodes that are land.
    pub fn land_fraction(&self) -> f64 {
        self.land.iter().filter(|&&l| l).count() as f64 / self.land.len().max(1) as f64
    }

    /// Fractional node indices `(j, i)` of a position, `None` outside the grid.
    pub fn locate(&self, lat_deg: f64, lon_deg: f64) -> Option<(f64, f64)> {
        if !(lat_deg.is_finite() && lon_deg.is_finite()) {
            return None;
        }
        match &self.horizontal {
            Horizontal::Rectilinear {
                lon_deg: xs,
                lat_deg: ys,
            } => {
                let mid = 0.5 * (xs[0] + xs[xs.len() - 1]);
                let lon = unwrap_lon(lon_deg, mid);
                Some((axis_fraction(ys, lat_deg)?, axis_fraction(xs, lon)?))
            }
            Horizontal::Curvilinear {
                lon_deg: xs, locator, ..
            } => {
                let reference = xs.first().copied().unwrap_or(0.0);
                locator.locate(lat_deg, unwrap_lon(lon_deg, reference))
            }
        }
    }

    /// The velocity (east, north), m/s, at a time (s since 1970-01-01T00:00:00Z)
    /// and position; `None` on land, outside the grid or outside the file's times.
    pub fn velocity(&self, t_unix_s: f64, lat_deg: f64, lon_deg: f64) -> Option<(f64, f64)> {
        let (fj, fi) = self.locate(lat_deg, lon_deg)?;
        let slices = self.time_weights(t_unix_s)?;
        self.velocity_at_index(fj, fi, slices)
    }

    /// The two slices and weights of a time, `None` outside the file's times.
    pub fn time_weights(&self, t_unix_s: f64) -> Option<[(usize, f64); 2]> {
        let ts = &self.times_unix_s;
        if ts.len() <= 1 {
            return t_unix_s.is_finite().then_some([(0, 1.0), (0, 0.0)]);
        }
        let (first, last) = (ts[0], ts[ts.len() - 1]);
        if !(t_unix_s >= first && t_unix_s <= last) {
            return None;
        }
        let k = ts.partition_point(|&x| x <= t_unix_s).clamp(1, ts.len() - 1) - 1;
        let w = (t_unix_s - ts[k]) / (ts[k + 1] - ts[k]);
        Some([(k, 1.0 - w), (k + 1, w)])
    }

    /// Bilinear value at fractional indices, time-weighted; `None` if any corner is land.
    pub fn velocity_at_index(&self, fj: f64, fi: f64, slices: [(usize, f64); 2]) -> Option<(f64, f64)> {
        let (ny, nx) = (self.ny, self.nx);
        if ny < 2 || nx < 2 || !(fj >= 0.0 && fi >= 0.0 && fj <= (ny - 1) as f64 && fi <= (nx - 1) as f64) {
            return None;
        }
        let j = (fj.floor() as usize).min(ny - 2);
        let i = (fi.floor() as usize).min(nx - 2);
        let (b, a) = (fj - j as f64, fi - i as f64);
        let idx = [j * nx + i, j * nx + i + 1, (j + 1) * nx + i, (j + 1) * nx + i + 1];
        if idx.iter().any(|&k| self.land[k]) {
            return None;
        }
        let w = [(1.0 - a) * (1.0 - b), a * (1.0 - b), (1.0 - a) * b, a * b];
        let (mut u, mut v) = (0.0, 0.0);
        let plane = ny * nx;
        for (k, wt) in slices {
            if wt == 0.0 {
                continue;
            }
            for (c, &n) in idx.iter().enumerate() {
                u += wt * w[c] * self.u_east_m_s[k * plane + n];
                v += wt * w[c] * self.v_north_m_s[k * plane + n];
            }
        }
        Some((u, v))
    }
}

/// Fractional index of `x` in a strictly increasing axis, `None` outside it.
fn axis_fraction(axis: &[f64], x: f64) -> Option<f64> {
    let n = axis.len();
    if n < 2 || !(x >= axis[0] && x <= axis[n - 1]) {
        return None;
    }
    let i = axis.partition_point(|&a| a <= x).clamp(1, n - 1) - 1;
    Some(i as f64 + (x - axis[i]) / (axis[i + 1] - axis[i]))
}
