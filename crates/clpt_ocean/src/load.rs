//! Opening a file and loading the part of its velocity that is used: the
//! nodes of a lon/lat box and the times of a window, read as hyperslabs (a
//! large file is never decoded whole), destaggered (C-grids), reduced to the
//! layer, rotated to east/north, and masked.

use crate::describe::{self, GridKind, Layer, Layout, Pair, Relative, Vertical, unwrap_lon};
use crate::error::OceanError;
use crate::field::{Horizontal, OceanField};
use crate::locate::Locator;
use crate::nc::Nc;

/// A longitude/latitude box, degrees (longitudes in any convention; `lon_min ≤ lon_max` after unwrapping).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LonLatBox {
    /// Western edge, degrees east.
    pub lon_min_deg: f64,
    /// Eastern edge, degrees east.
    pub lon_max_deg: f64,
    /// Southern edge, degrees north.
    pub lat_min_deg: f64,
    /// Northern edge, degrees north.
    pub lat_max_deg: f64,
}

/// What to load.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadOptions {
    /// The vertical layer.
    pub layer: Layer,
    /// The velocity variables, overriding the discovery (both or neither).
    pub u: Option<String>,
    /// See `u`.
    pub v: Option<String>,
    /// Only the nodes of this box (plus one node around it); `None`: the whole grid.
    pub region: Option<LonLatBox>,
    /// Only the times of `[start, end]` s since 1970 (plus the bracketing ones); `None`: all.
    pub time_window_unix_s: Option<(f64, f64)>,
}

impl Default for LoadOptions {
    fn default() -> Self {
        Self {
            layer: Layer::Surface,
            u: None,
            v: None,
            region: None,
            time_window_unix_s: None,
        }
    }
}

/// An open ocean-model file: its metadata is read, its data not yet.
pub struct OceanFile {
    pub(crate) nc: Nc,
    pub(crate) candidates: Vec<Pair>,
}

impl OceanFile {
    /// Opens a NetCDF file from its bytes (the browser has no file system).
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, OceanError> {
        let nc = Nc::from_bytes(bytes)?;
        let candidates = describe::candidate_pairs(&nc);
        Ok(Self { nc, candidates })
    }

    /// Opens a NetCDF file through an outside reader ([`crate::outside`]):
    /// what a build without the `reader` feature does with the reader it was
    /// given, whatever reader is passed here.
    pub fn from_outside_with(
        bytes: &[u8],
        opener: impl Fn(&[u8]) -> Result<crate::outside::OutsideDataset, String>,
    ) -> Result<Self, OceanError> {
        let nc = Nc::from_outside_with(bytes, opener)?;
        let candidates = describe::candidate_pairs(&nc);
        Ok(Self { nc, candidates })
    }

    /// Opens a model given as arrays (e.g. an xarray Dataset), with the same
    /// discovery and decoding rules as a file.
    pub fn from_arrays(ds: crate::arrays::ArrayDataset) -> Result<Self, OceanError> {
        let nc = Nc::from_arrays(ds)?;
        let candidates = describe::candidate_pairs(&nc);
        Ok(Self { nc, candidates })
    }

    /// The file's format, in words.
    pub fn format_name(&self) -> &'static str {
        self.nc.format_name()
    }

    /// The velocity pairs found, in order of preference.
    pub fn candidates(&self) -> &[Pair] {
        &self.candidates
    }

    /// The pair a layer uses: the user's, else a barotropic pair for
    /// `depth-average` when there is one, else the first non-barotropic pair.
    pub(crate) fn choose_pair(&self, layer: Layer, u: Option<&str>, v: Option<&str>) -> Result<Pair, OceanError> {
        match (u, v) {
            (Some(u), Some(v)) => return describe::user_pair(&self.nc, u, v),
            (Some(_), None) => return Err(OceanError::option("v", "give v together with u")),
            (None, Some(_)) => return Err(OceanError::option("u", "give u together with v")),
            (None, None) => {}
        }
        let first = |baro: bool| self.candidates.iter().find(|p| p.barotropic == baro).cloned();
        let pick = match layer {
            Layer::DepthAverage => first(true).or_else(|| first(false)),
            _ => first(false).or_else(|| first(true)),
        };
        pick.ok_or_else(|| {
            OceanError::Content(
                "no horizontal velocity found: no variables with standard_name eastward_/northward_sea_water_velocity, barotropic_…, sea_water_x/y_velocity, x_/y_sea_water_velocity, nor named uo/vo, water_u/water_v, u/v, ubar/vbar, u_eastward/v_northward (name them with u and v)".into(),
            )
        })
    }

    /// The layout of the pair a layer would use.
    pub(crate) fn layout_for(&self, layer: Layer, u: Option<&str>, v: Option<&str>) -> Result<Layout, OceanError> {
        describe::layout(&self.nc, self.choose_pair(layer, u, v)?)
    }

    /// Reads the velocity of the chosen layer over the region and time window.
    pub fn load(&self, opts: &LoadOptions) -> Result<OceanField, OceanError> {
        let layout = self.layout_for(opts.layer, opts.u.as_deref(), opts.v.as_deref())?;
        load_layout(&self.nc, layout, opts)
    }

    /// The layer's velocity (east, north), m/s, at each point `(t_unix_s,
    /// lat_deg, lon_deg)` — `None` on land, outside the grid or its times —
    /// reading only the points' box and times. `u`, `v` name the velocity
    /// variables as in [`LoadOptions`].
    pub fn velocities_at(
        &self,
        layer: Layer,
        u: Option<String>,
        v: Option<String>,
        points: &[(f64, f64, f64)],
    ) -> Result<Vec<Option<(f64, f64)>>, OceanError> {
        let fold = |f: fn(&(f64, f64, f64)) -> f64| {
            points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(f(p)), b.max(f(p)))
            })
        };
        let ((t0, t1), (la0, la1)) = (fold(|p| p.0), fold(|p| p.1));
        let lons: Vec<f64> = points.iter().map(|p| p.2).collect();
        let Some((lo0, lo1)) = lon_span(&lons) else {
            return Ok(Vec::new());
        };
        let opts = LoadOptions {
            layer,
            u,
            v,
            region: Some(LonLatBox {
                lon_min_deg: lo0,
                lon_max_deg: lo1,
                lat_min_deg: la0,
                lat_max_deg: la1,
            }),
            time_window_unix_s: Some((t0, t1)),
        };
        match self.load(&opts) {
            Ok(field) => Ok(points.iter().map(|&(t, la, lo)| field.velocity(t, la, lo)).collect()),
            // Points entirely outside the grid or the times: none has a value.
            Err(OceanError::Option { option, .. }) if option == "region" || option == "time window" => {
                Ok(vec![None; points.len()])
            }
            Err(e) => Err(e),
        }
    }
}

/// The smallest longitude interval holding every point (longitudes in any
/// convention), as (west, east) with east − west < 360; `None` for no points.
pub fn lon_span(lons: &[f64]) -> Option<(f64, f64)> {
    let mut l: Vec<f64> = lons.iter().map(|x| x.rem_euclid(360.0)).collect();
    l.sort_by(f64::total_cmp);
    let n = l.len();
    if n == 0 {
        return None;
    }
    // The widest gap between neighbours (cyclically) is left out of the span.
    let (mut gap, mut at) = (l[0] + 360.0 - l[n - 1], 0usize);
    for k in 1..n {
        if l[k] - l[k - 1] > gap {
            (gap, at) = (l[k] - l[k - 1], k);
        }
    }
    let west = l[at];
    let east = if at == 0 { l[n - 1] } else { l[at - 1] + 360.0 };
    Some((west, east))
}

/// The inclusive node ranges `(j0, j1, i0, i1)` covering a box, one node beyond it.
fn node_ranges(layout: &Layout, region: Option<LonLatBox>) -> Result<(usize, usize, usize, usize), OceanError> {
    let (vj0, vj1, vi0, vi1) = layout.valid_nodes();
    let Some(b) = region else {
        return Ok((vj0, vj1, vi0, vi1));
    };
    let bad = |m: String| OceanError::option("region", m);
    if !(b.lat_min_deg <= b.lat_max_deg && b.lon_min_deg <= b.lon_max_deg)
        || [b.lat_min_deg, b.lat_max_deg, b.lon_min_deg, b.lon_max_deg]
            .iter()
            .any(|v| !v.is_finite())
    {
        return Err(bad(format!("{b:?} is not a box (min ≤ max, finite)")));
    }
    let g = &layout.grid;
    let (mut j0, mut j1, mut i0, mut i1) = (usize::MAX, 0usize, usize::MAX, 0usize);
    match g.kind {
        GridKind::Rectilinear => {
            let lon = continuous_lons(&g.lon);
            let mid = 0.5 * (lon[0] + lon[lon.len() - 1]);
            let c = unwrap_lon(0.5 * (b.lon_min_deg + b.lon_max_deg), mid);
            let half = 0.5 * (b.lon_max_deg - b.lon_min_deg);
            let (lo, hi) = (c - half, c + half);
            let span = |axis: &[f64], lo: f64, hi: f64| -> Option<(usize, usize)> {
                // Indices whose coordinate is in [lo, hi], widened by one node each side;
                // a box inside one cell gives that cell.
                let n = axis.len();
                let inside: Vec<usize> = (0..n).filter(|&k| axis[k] >= lo && axis[k] <= hi).collect();
                let (a, z) = match (inside.first(), inside.last()) {
                    (Some(&a), Some(&z)) => (a, z),
                    _ => {
                        let k = (0..n.saturating_sub(1)).find(|&k| {
                            let (p, q) = (axis[k].min(axis[k + 1]), axis[k].max(axis[k + 1]));
                            p <= lo && hi <= q
                        })?;
                        (k, k + 1)
                    }
                };
                Some((a.saturating_sub(1), (z + 1).min(n - 1)))
            };
            let (a, z) = span(&g.lat, b.lat_min_deg, b.lat_max_deg)
                .ok_or_else(|| bad(format!("{b:?} does not overlap the file's latitudes")))?;
            let (c0, c1) =
                span(&lon, lo, hi).ok_or_else(|| bad(format!("{b:?} does not overlap the file's longitudes")))?;
            (j0, j1, i0, i1) = (a, z, c0, c1);
        }
        _ => {
            let reference = g.lon.first().copied().unwrap_or(0.0);
            let c = unwrap_lon(0.5 * (b.lon_min_deg + b.lon_max_deg), reference);
            let half = 0.5 * (b.lon_max_deg - b.lon_min_deg);
            for j in vj0..=vj1 {
                for i in vi0..=vi1 {
                    let k = j * g.nx + i;
                    let (lo, la) = (g.lon[k], g.lat[k]);
                    if (lo - c).abs() <= half && la >= b.lat_min_deg && la <= b.lat_max_deg {
                        (j0, j1, i0, i1) = (j0.min(j), j1.max(j), i0.min(i), i1.max(i));
                    }
                }
            }
            if j0 == usize::MAX {
                return Err(bad(format!("{b:?} holds no node of the file's grid")));
            }
            (j0, j1, i0, i1) = (j0.saturating_sub(1), j1 + 1, i0.saturating_sub(1), i1 + 1);
        }
    }
    Ok((j0.max(vj0), j1.min(vj1), i0.max(vi0), i1.min(vi1)))
}

/// Longitudes made continuous along a 1-D axis.
fn continuous_lons(lon: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(lon.len());
    let mut prev = unwrap_lon(lon.first().copied().unwrap_or(0.0), 0.0);
    for &l in lon {
        prev = unwrap_lon(l, prev);
        out.push(prev);
    }
    out
}

/// Which levels to read (first, count) and how to reduce them at each node.
enum Reduce {
    /// One level (the read has one level).
    One,
    /// Mean over the levels that have data.
    Mean,
    /// The level nearest a depth, chosen per node from the sigma depths.
    NearestPerNode(f64),
}

fn argmin(v: impl Iterator<Item = f64>) -> usize {
    v.enumerate()
        .fold(
            (0, f64::INFINITY),
            |(bi, bv), (i, x)| if x < bv { (i, x) } else { (bi, bv) },
        )
        .0
}

fn levels(layout: &Layout, layer: Layer, notes: &mut Vec<String>) -> Result<(u64, u64, Reduce), OceanError> {
    let what = &layout.pair.u;
    Ok(match (&layout.vertical, layer) {
        (Vertical::Single, _) => {
            if layout.pair.barotropic {
                if layer != Layer::DepthAverage {
                    notes.push(format!(
                        "{}/{} is the model's depth-averaged velocity (the file has no level-by-level one)",
                        layout.pair.u, layout.pair.v
                    ));
                } else {
                    notes.push(format!(
                        "depth-average: {}/{}, the model's own barotropic velocity",
                        layout.pair.u, layout.pair.v
                    ));
                }
            }
            (0, 1, Reduce::One)
        }
        (v, Layer::DepthAverage) => {
            let n = match v {
                Vertical::Depth(d) => d.len(),
                Vertical::Sigma { s, .. } => s.len(),
                Vertical::Index(n) => *n,
                Vertical::Single => 1,
            };
            notes.push(format!(
                "depth-average: no barotropic velocity in the file, so the mean of {n} levels of {}/{} (equal weights, not thickness-weighted; levels without data at a node are left out)",
                layout.pair.u, layout.pair.v
            ));
            (0, n as u64, Reduce::Mean)
        }
        (Vertical::Depth(d), Layer::Surface) => {
            let k = argmin(d.iter().copied());
            notes.push(format!("surface: level {k} at {:.3} m", d[k]));
            (k as u64, 1, Reduce::One)
        }
        (Vertical::Depth(d), Layer::Depth(m)) => {
            let k = argmin(d.iter().map(|x| (x - m).abs()));
            notes.push(format!("depth:{m}: level {k} at {:.3} m", d[k]));
            (k as u64, 1, Reduce::One)
        }
        (Vertical::Sigma { s, .. }, Layer::Surface) => {
            let k = argmin(s.iter().map(|x| -x));
            notes.push(format!(
                "surface: sigma level {k} (s = {:.4}), the topmost in the file",
                s[k]
            ));
            (k as u64, 1, Reduce::One)
        }
        (Vertical::Sigma { s, c, h, hc_m, .. }, Layer::Depth(m)) => {
            if h.is_none() || (c.is_none() && hc_m.is_none()) {
                return Err(OceanError::option(
                    "layer",
                    format!(
                        "depth:{m} needs the depths of the sigma levels of {what}, but the file lacks the bathymetry h or the stretching Cs/hc"
                    ),
                ));
            }
            notes.push(format!(
                "depth:{m}: per node, the nearest of {} sigma levels (depths from the bathymetry at zero free surface)",
                s.len()
            ));
            (0, s.len() as u64, Reduce::NearestPerNode(m))
        }
        (Vertical::Index(_), Layer::Surface) => (0, 1, Reduce::One),
        (Vertical::Index(_), Layer::Depth(m)) => {
            return Err(OceanError::option(
                "layer",
                format!("depth:{m}: the levels of {what} have no depths in the file; use surface or depth-average"),
            ));
        }
    })
}

/// Depth (m, positive down) of sigma level `k` at a node of bathymetry `h_m`.
fn sigma_depth(vertical: &Vertical, k: usize, h_m: f64) -> f64 {
    let Vertical::Sigma {
        s, c, hc_m, vtransform, ..
    } = vertical
    else {
        return 0.0;
    };
    let sk = s.get(k).copied().unwrap_or(0.0);
    let ck = c.as_ref().and_then(|c| c.get(k).copied()).unwrap_or(sk);
    let hc = hc_m.unwrap_or(0.0);
    let z = match vtransform {
        0 => sk * h_m,
        2 => h_m * (hc * sk + h_m * ck) / (hc + h_m),
        _ => hc * sk + (h_m - hc) * ck,
    };
    -z
}

fn load_layout(nc: &Nc, layout: Layout, opts: &LoadOptions) -> Result<OceanField, OceanError> {
    let mut notes = Vec::new();
    let (j0, j1, i0, i1) = node_ranges(&layout, opts.region)?;
    let (nj, ni) = (j1 + 1 - j0, i1 + 1 - i0);
    if nj < 2 || ni < 2 {
        return Err(OceanError::option(
            "region",
            format!("holds {nj}×{ni} nodes of the grid; at least 2×2 are needed"),
        ));
    }
    // Times.
    let times = &layout.times_unix_s;
    let (k0, nk) = match (opts.time_window_unix_s, times.len()) {
        (_, 0) => (0usize, 1usize),
        (None, n) => (0, n),
        (Some((a, b)), n) => {
            if !(a.is_finite() && b.is_finite() && a <= b) {
                return Err(OceanError::option(
                    "time window",
                    format!("[{a}, {b}] is not a time interval"),
                ));
            }
            if n > 1 && (b < times[0] || a > times[n - 1]) {
                return Err(OceanError::option(
                    "time window",
                    format!(
                        "{} to {} does not overlap the file's times {} to {}",
                        crate::cftime::iso8601(a),
                        crate::cftime::iso8601(b),
                        crate::cftime::iso8601(times[0]),
                        crate::cftime::iso8601(times[n - 1])
                    ),
                ));
            }
            let first = times.partition_point(|&t| t <= a).saturating_sub(1);
            let last = times.partition_point(|&t| t < b).min(n - 1);
            (first, last + 1 - first)
        }
    };
    let (l0, nl, reduce) = levels(&layout, opts.layer, &mut notes)?;
    let nl = nl as usize;
    let cgrid = layout.grid.kind == GridKind::CGrid;
    // Hyperslab of each component: (y0, ny, x0, nx) in its own dims.
    let (uy, ux) = if cgrid {
        ((j0, nj), (i0 - 1, ni + 1))
    } else {
        ((j0, nj), (i0, ni))
    };
    let (vy, vx) = if cgrid {
        ((j0 - 1, nj + 1), (i0, ni))
    } else {
        ((j0, nj), (i0, ni))
    };
    let read = |name: &str, y: (usize, usize), x: (usize, usize)| -> Result<Vec<f64>, OceanError> {
        let mut start = vec![0u64; layout.leading + 2];
        let mut count = vec![1u64; layout.leading + 2];
        if let Some(a) = layout.time_axis {
            (start[a], count[a]) = (k0 as u64, nk as u64);
        }
        if let Some(a) = layout.level_axis {
            (start[a], count[a]) = (l0, nl as u64);
        }
        let n = layout.leading;
        (start[n], count[n]) = (y.0 as u64, y.1 as u64);
        (start[n + 1], count[n + 1]) = (x.0 as u64, x.1 as u64);
        nc.read_slice(name, &start, &count)
    };
    let u_raw = read(&layout.pair.u, uy, ux)?;
    let v_raw = read(&layout.pair.v, vy, vx)?;
    // The read's leading order may be (level, time); index it as [time][level].
    let time_first = match (layout.time_axis, layout.level_axis) {
        (Some(t), Some(l)) => t < l,
        _ => true,
    };
    let at = |raw: &[f64], w: (usize, usize), k: usize, l: usize, y: usize, x: usize| -> f64 {
        let outer = if time_first { k * nl + l } else { l * nk + k };
        let v = raw[(outer * w.0 + y) * w.1 + x];
        // Anything a velocity cannot be is a fill value the attributes missed.
        if v.abs() > 100.0 { f64::NAN } else { v }
    };
    let (uw, vw) = ((uy.1, ux.1), (vy.1, vx.1));
    // Node values per time and level, destaggered on a C-grid.
    let node_uv = |k: usize, l: usize, y: usize, x: usize| -> (f64, f64) {
        if cgrid {
            (
                0.5 * (at(&u_raw, uw, k, l, y, x) + at(&u_raw, uw, k, l, y, x + 1)),
                0.5 * (at(&v_raw, vw, k, l, y, x) + at(&v_raw, vw, k, l, y + 1, x)),
            )
        } else {
            (at(&u_raw, uw, k, l, y, x), at(&v_raw, vw, k, l, y, x))
        }
    };
    // Per-node level choice for depth:<m> on sigma levels.
    let node_level: Option<Vec<usize>> = match reduce {
        Reduce::NearestPerNode(m) => {
            let h_name = match &layout.vertical {
                Vertical::Sigma { h: Some(h), .. } => h.clone(),
                _ => return Err(OceanError::option("layer", "no bathymetry for sigma depths")),
            };
            let h = read_node_2d(nc, &h_name, &layout, (j0, nj), (i0, ni))?;
            Some(
                h.iter()
                    .map(|&hm| argmin((0..nl).map(|k| (sigma_depth(&layout.vertical, k, hm) - m).abs())))
                    .collect(),
            )
        }
        _ => None,
    };
    let plane = nj * ni;
    let mut u = vec![0.0; nk * plane];
    let mut v = vec![0.0; nk * plane];
    let mut land = vec![false; plane];
    for k in 0..nk {
        for y in 0..nj {
            for x in 0..ni {
                let n = y * ni + x;
                let (a, b) = match (&reduce, &node_level) {
                    (Reduce::Mean, _) => {
                        let (mut su, mut sv, mut c) = (0.0, 0.0, 0usize);
                        for l in 0..nl {
                            let (a, b) = node_uv(k, l, y, x);
                            if a.is_finite() && b.is_finite() {
                                (su, sv, c) = (su + a, sv + b, c + 1);
                            }
                        }
                        if c == 0 {
                            (f64::NAN, f64::NAN)
                        } else {
                            (su / c as f64, sv / c as f64)
                        }
                    }
                    (_, Some(levels)) => node_uv(k, levels[n], y, x),
                    _ => node_uv(k, 0, y, x),
                };
                if a.is_finite() && b.is_finite() {
                    u[k * plane + n] = a;
                    v[k * plane + n] = b;
                } else {
                    land[n] = true;
                }
            }
        }
    }
    // The model's own mask.
    if let Some(m) = &layout.mask {
        let mask = read_node_2d(nc, &m.name, &layout, (j0, nj), (i0, ni))?;
        for (n, &x) in mask.iter().enumerate() {
            let is_land = if m.zero_is_land {
                x.is_nan() || x < 0.5
            } else {
                x.is_nan() || x >= 0.5
            };
            land[n] |= is_land;
        }
        notes.push(format!("land mask {}", m.why));
    }
    // Node coordinates.
    let g = &layout.grid;
    let (lon_nodes, lat_nodes): (Vec<f64>, Vec<f64>) = match g.kind {
        GridKind::Rectilinear => (continuous_lons(&g.lon)[i0..=i1].to_vec(), g.lat[j0..=j1].to_vec()),
        _ => {
            let mut lo = Vec::with_capacity(plane);
            let mut la = Vec::with_capacity(plane);
            for j in j0..=j1 {
                for i in i0..=i1 {
                    lo.push(g.lon[j * g.nx + i]);
                    la.push(g.lat[j * g.nx + i]);
                }
            }
            (lo, la)
        }
    };
    // Rotation of grid-relative components to east/north.
    if layout.pair.relative == Relative::Grid && g.kind != GridKind::Rectilinear {
        let angle: Vec<f64> = match &layout.angle {
            Some((name, degrees)) => {
                notes.push(format!(
                    "{}/{} are grid-relative: rotated to east/north by the variable {name}",
                    layout.pair.u, layout.pair.v
                ));
                read_node_2d(nc, name, &layout, (j0, nj), (i0, ni))?
                    .into_iter()
                    .map(|a| if *degrees { a.to_radians() } else { a })
                    .collect()
            }
            None => {
                notes.push(format!(
                    "{}/{} are grid-relative: rotated to east/north by the direction of the grid's x axis from its longitudes/latitudes",
                    layout.pair.u, layout.pair.v
                ));
                grid_angles(g, j0, nj, i0, ni)
            }
        };
        for (n, &a) in angle.iter().enumerate() {
            if !a.is_finite() {
                land[n] = true;
                continue;
            }
            let (s, c) = a.sin_cos();
            for k in 0..nk {
                let (x, y) = (u[k * plane + n], v[k * plane + n]);
                u[k * plane + n] = x * c - y * s;
                v[k * plane + n] = x * s + y * c;
            }
        }
    }
    for n in 0..plane {
        if land[n] {
            for k in 0..nk {
                u[k * plane + n] = 0.0;
                v[k * plane + n] = 0.0;
            }
        }
    }
    let times_unix_s = if times.is_empty() {
        Vec::new()
    } else {
        times[k0..k0 + nk].to_vec()
    };
    let (ny, nx) = (nj, ni);
    let (horizontal, u, v, land) = match g.kind {
        GridKind::Rectilinear => {
            // Reorder to increasing longitude and latitude.
            let flip_x = lon_nodes[ni - 1] < lon_nodes[0];
            let flip_y = lat_nodes[nj - 1] < lat_nodes[0];
            let src = |y: usize, x: usize| {
                let yy = if flip_y { nj - 1 - y } else { y };
                let xx = if flip_x { ni - 1 - x } else { x };
                yy * ni + xx
            };
            let mut uu = vec![0.0; nk * plane];
            let mut vv = vec![0.0; nk * plane];
            let mut ll = vec![false; plane];
            for y in 0..nj {
                for x in 0..ni {
                    let (d, s) = (y * ni + x, src(y, x));
                    ll[d] = land[s];
                    for k in 0..nk {
                        uu[k * plane + d] = u[k * plane + s];
                        vv[k * plane + d] = v[k * plane + s];
                    }
                }
            }
            let mut lon = lon_nodes;
            let mut lat = lat_nodes;
            if flip_x {
                lon.reverse();
            }
            if flip_y {
                lat.reverse();
            }
            for (name, axis) in [(&g.lon_name, &lon), (&g.lat_name, &lat)] {
                if axis.windows(2).any(|w| w[1] <= w[0]) {
                    return Err(OceanError::variable(name, "must be strictly monotonic"));
                }
            }
            (
                Horizontal::Rectilinear {
                    lon_deg: lon,
                    lat_deg: lat,
                },
                uu,
                vv,
                ll,
            )
        }
        _ => {
            let locator = Box::new(Locator::new(nj, ni, &lon_nodes, &lat_nodes));
            (
                Horizontal::Curvilinear {
                    lon_deg: lon_nodes,
                    lat_deg: lat_nodes,
                    locator,
                },
                u,
                v,
                land,
            )
        }
    };
    Ok(OceanField {
        pair: layout.pair.clone(),
        layer: opts.layer,
        kind: g.kind,
        ny,
        nx,
        horizontal,
        times_unix_s,
        u_east_m_s: u,
        v_north_m_s: v,
        land,
        warnings: layout.warnings.clone(),
        notes,
    })
}

/// Reads a 2-D variable on the node dims over the node ranges (a leading
/// time dimension, as some masks have, is read at its first index).
fn read_node_2d(
    nc: &Nc,
    name: &str,
    layout: &Layout,
    y: (usize, usize),
    x: (usize, usize),
) -> Result<Vec<f64>, OceanError> {
    let var = nc
        .variable(name)
        .ok_or_else(|| OceanError::variable(name, "is not in the file"))?;
    let nd = var.ndim();
    if nd < 2 {
        return Err(OceanError::variable(name, "needs 2 dimensions (y, x)"));
    }
    let g = &layout.grid;
    let shape = var.shape();
    if shape[nd - 2] as usize != g.ny || shape[nd - 1] as usize != g.nx {
        return Err(OceanError::variable(
            name,
            format!(
                "is {}×{}, not on the {}×{} grid",
                shape[nd - 2],
                shape[nd - 1],
                g.ny,
                g.nx
            ),
        ));
    }
    let mut start = vec![0u64; nd];
    let mut count = vec![1u64; nd];
    (start[nd - 2], count[nd - 2]) = (y.0 as u64, y.1 as u64);
    (start[nd - 1], count[nd - 1]) = (x.0 as u64, x.1 as u64);
    nc.read_slice(name, &start, &count)
}

/// Direction of the grid's x (i) axis from east, radians, at each node of the
/// ranges: central differences of the node coordinates (one-sided at the
/// grid's edges), longitude scaled by the cosine of latitude.
fn grid_angles(g: &describe::NodeGrid, j0: usize, nj: usize, i0: usize, ni: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(nj * ni);
    for j in j0..j0 + nj {
        for i in i0..i0 + ni {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(g.nx - 1));
            let (p, q) = (j * g.nx + a, j * g.nx + b);
            let lat = g.lat[j * g.nx + i].to_radians();
            let dx = unwrap_lon(g.lon[q], g.lon[p]) - g.lon[p];
            let dy = g.lat[q] - g.lat[p];
            out.push((dy).atan2(dx * lat.cos()));
        }
    }
    out
}
