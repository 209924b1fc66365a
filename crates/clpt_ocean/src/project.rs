//! Projection of a loaded field onto a scenario's local east/north metres
//! about its origin (the engine's equirectangular `GeoOrigin`), as the
//! engine's gridded flow with a land mask, and the resolving of a scenario's
//! NetCDF references (read file → [`OceanFile`] → [`GriddedFlow`]) into the
//! engine's [`Resources`].
//!
//! - A 1-D lon/lat grid maps exactly: the equirectangular projection is
//!   linear in longitude and in latitude separately, so each longitude is an
//!   `x_m` and each latitude a `y_m`, and the file's nodes are the grid's
//!   nodes (bilinear in lon/lat = bilinear in x/y).
//! - A curvilinear grid (C-grid, projected) is resampled onto a regular local
//!   grid over the bounding box of its loaded nodes, at the finer of the
//!   median node spacings along its two index directions (its native
//!   resolution), by the field's own bilinear-in-index interpolation. Local
//!   nodes that fall on land, or outside the model's grid, are land.
//!
//! Land nodes get zero velocity; the engine's interpolant (and its Jacobian)
//! is the bilinear one of the grid, as for any gridded flow.

use crate::cftime::{iso8601, parse_iso8601};
use crate::describe::{Layer, unwrap_lon};
use crate::error::OceanError;
use crate::field::{Horizontal, OceanField};
use crate::load::{LoadOptions, LonLatBox, OceanFile};
use clpt_engine::base::geom::{EARTH_RADIUS_M, GeoOrigin, Vec2};
use clpt_engine::flows::bias::Bias;
use clpt_engine::flows::flow::{GriddedFlow, ModelFlow, OutsidePolicy};
use clpt_engine::{NetcdfSource, Resources, Scenario, ScenarioError};

/// Most nodes of one resampled time slice (the spacing grows beyond it).
pub const MAX_RESAMPLED_NODES: usize = 1_000_000;

/// Projects a loaded field onto local metres about `origin`; `t0_unix_s` is the run's t = 0.
pub fn to_gridded(
    field: &OceanField,
    origin: &GeoOrigin,
    t0_unix_s: f64,
    outside: OutsidePolicy,
) -> Result<GriddedFlow, OceanError> {
    let t_s: Vec<f64> = if field.times_unix_s.is_empty() {
        vec![0.0]
    } else {
        field.times_unix_s.iter().map(|t| t - t0_unix_s).collect()
    };
    let nk = t_s.len();
    let (ny, nx) = (field.ny, field.nx);
    let plane = ny * nx;
    match &field.horizontal {
        Horizontal::Rectilinear { lon_deg, lat_deg } => {
            // Longitudes continuous about the origin's.
            let shift = unwrap_lon(lon_deg[0], origin.lon_deg) - lon_deg[0];
            let x_m: Vec<f64> = lon_deg
                .iter()
                .map(|&l| origin.local_from_lat_lon(origin.lat_deg, l + shift).x)
                .collect();
            let y_m: Vec<f64> = lat_deg
                .iter()
                .map(|&l| origin.local_from_lat_lon(l, origin.lon_deg).y)
                .collect();
            let grid3 = |data: &[f64]| -> Vec<Vec<Vec<f64>>> {
                (0..nk)
                    .map(|k| {
                        (0..ny)
                            .map(|j| data[k * plane + j * nx..k * plane + (j + 1) * nx].to_vec())
                            .collect()
                    })
                    .collect()
            };
            let land: Vec<Vec<bool>> = (0..ny).map(|j| field.land[j * nx..(j + 1) * nx].to_vec()).collect();
            Ok(GriddedFlow {
                x_m,
                y_m,
                t_s,
                u: grid3(&field.u_east_m_s),
                v: grid3(&field.v_north_m_s),
                outside,
                land: Some(land),
            })
        }
        Horizontal::Curvilinear { lon_deg, lat_deg, .. } => {
            let reference = lon_deg.first().copied().unwrap_or(0.0);
            let shift = unwrap_lon(reference, origin.lon_deg) - reference;
            let local: Vec<Vec2> = lon_deg
                .iter()
                .zip(lat_deg)
                .map(|(&lo, &la)| origin.local_from_lat_lon(la, lo + shift))
                .collect();
            let spacing_m = native_spacing_m(&local, ny, nx)?;
            let fold = |f: fn(&Vec2) -> f64| {
                local
                    .iter()
                    .map(f)
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)))
            };
            let ((x0, x1), (y0, y1)) = (fold(|p| p.x), fold(|p| p.y));
            let mut d = spacing_m;
            let count = |d: f64| {
                (
                    ((x1 - x0) / d).floor() as usize + 1,
                    ((y1 - y0) / d).floor() as usize + 1,
                )
            };
            while count(d).0.saturating_mul(count(d).1) > MAX_RESAMPLED_NODES {
                d *= 1.25;
            }
            let (mx, my) = count(d);
            if mx < 2 || my < 2 {
                return Err(OceanError::option(
                    "region",
                    format!(
                        "the loaded grid spans {:.0} × {:.0} m: too small to resample",
                        x1 - x0,
                        y1 - y0
                    ),
                ));
            }
            let x_m: Vec<f64> = (0..mx).map(|i| x0 + i as f64 * d).collect();
            let y_m: Vec<f64> = (0..my).map(|j| y0 + j as f64 * d).collect();
            let mut u = vec![vec![vec![0.0; mx]; my]; nk];
            let mut v = u.clone();
            let mut land = vec![vec![false; mx]; my];
            for (j, &y) in y_m.iter().enumerate() {
                for (i, &x) in x_m.iter().enumerate() {
                    let (lat, lon) = origin.lat_lon_from_local(Vec2::new(x, y));
                    let Some((fj, fi)) = field.locate(lat, lon - shift) else {
                        land[j][i] = true;
                        continue;
                    };
                    for k in 0..nk {
                        match field.velocity_at_index(fj, fi, [(k, 1.0), (k, 0.0)]) {
                            Some((a, b)) => {
                                u[k][j][i] = a;
                                v[k][j][i] = b;
                            }
                            None => land[j][i] = true,
                        }
                    }
                }
            }
            for k in 0..nk {
                for j in 0..my {
                    for i in 0..mx {
                        if land[j][i] {
                            u[k][j][i] = 0.0;
                            v[k][j][i] = 0.0;
                        }
                    }
                }
            }
            Ok(GriddedFlow {
                x_m,
                y_m,
                t_s,
                u,
                v,
                outside,
                land: Some(land),
            })
        }
    }
}

/// The finer of the median node spacings along the two index directions, m.
fn native_spacing_m(local: &[Vec2], ny: usize, nx: usize) -> Result<f64, OceanError> {
    let mut di = Vec::new();
    let mut dj = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let p = local[j * nx + i];
            if i + 1 < nx {
                di.push((local[j * nx + i + 1] - p).norm());
            }
            if j + 1 < ny {
                dj.push((local[(j + 1) * nx + i] - p).norm());
            }
        }
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
    };
    let d = median(&mut di).min(median(&mut dj));
    if !(d.is_finite() && d > 0.0) {
        return Err(OceanError::Content(
            "the grid's nodes coincide: no spacing to resample at".into(),
        ));
    }
    Ok(d)
}

/// The lon/lat box of local rectangle `[x0, x1] × [y0, y1]` m about `origin`.
pub fn box_of_local(origin: &GeoOrigin, x0: f64, x1: f64, y0: f64, y1: f64) -> LonLatBox {
    let (la0, lo0) = origin.lat_lon_from_local(Vec2::new(x0, y0));
    let (la1, lo1) = origin.lat_lon_from_local(Vec2::new(x1, y1));
    LonLatBox {
        lon_min_deg: lo0.min(lo1),
        lon_max_deg: lo0.max(lo1),
        lat_min_deg: la0.min(la1).max(-90.0),
        lat_max_deg: la0.max(la1).min(90.0),
    }
}

/// The half-width of the region loaded around a scenario's points, m: what
/// a vehicle could cover through water and drifting with up to 1 m/s of
/// current, at least 10 km, at most 2000 km.
pub fn region_margin_m(scenario: &Scenario) -> f64 {
    ((scenario.speed.abs() + 1.0) * scenario.duration_s.abs()).clamp(10_000.0, 2_000_000.0)
}

/// The local window `[x0, x1, y0, y1]` (m) a scenario's NetCDF grids are
/// loaded over: the box of its start, goal and transect end grown by
/// [`region_margin_m`] on every side, then out to the next multiples of that
/// margin (edges at odd multiples of half the margin). The snapping makes it the same window for every placement of the
/// points inside it, so the app keeps the grids it loaded while the start or
/// the goal is dragged, and the CLI loads the same grids for the same scenario.
pub fn load_window_m(scenario: &Scenario) -> [f64; 4] {
    let mut pts = vec![scenario.start, scenario.goal];
    pts.extend(scenario.transect_end);
    let m = region_margin_m(scenario);
    let (x0, x1) = pts.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
        (a.min(p[0]), b.max(p[0]))
    });
    let (y0, y1) = pts.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
        (a.min(p[1]), b.max(p[1]))
    });
    // Edges on the lattice (k + ½)·m: a point on a round coordinate (a goal at
    // the origin) sits in the middle of a cell, not on an edge.
    let down = |v: f64| (((v - m) / m - 0.5).floor() + 0.5) * m;
    let up = |v: f64| (((v + m) / m - 0.5).ceil() + 0.5) * m;
    [down(x0), up(x1), down(y0), up(y1)]
}

/// The origin a NetCDF flow needs.
fn origin_of(scenario: &Scenario) -> Result<GeoOrigin, ScenarioError> {
    scenario.origin.ok_or_else(|| {
        ScenarioError::invalid(
            "origin",
            "a netcdf flow needs the scenario's origin {\"lat_deg\", \"lon_deg\"}: it places the local frame on the file's grid",
        )
    })
}

/// Loads one NetCDF source of a scenario and projects it; `field` is its JSON path.
pub fn resolve_source(
    scenario: &Scenario,
    source: &NetcdfSource,
    field: &str,
    bytes: &[u8],
) -> Result<GriddedFlow, ScenarioError> {
    origin_of(scenario)?;
    source.check(field)?;
    let file = OceanFile::from_bytes(bytes)
        .map_err(|e| ScenarioError::invalid(format!("{field}.path"), format!("{}: {e}", source.path)))?;
    resolve_open_source(scenario, source, field, &file)
}

/// As [`resolve_source`] for a source already open (a file, or a model's
/// arrays through [`OceanFile::from_arrays`]).
pub fn resolve_open_source(
    scenario: &Scenario,
    source: &NetcdfSource,
    field: &str,
    file: &OceanFile,
) -> Result<GriddedFlow, ScenarioError> {
    let origin = origin_of(scenario)?;
    source.check(field)?;
    let err = |sub: &str, e: OceanError| {
        let sub = match &e {
            OceanError::Option { option, .. } if option == "u" || option == "v" => option.clone(),
            OceanError::Option { option, .. } if option == "layer" => "layer".into(),
            _ => sub.to_string(),
        };
        ScenarioError::invalid(format!("{field}.{sub}"), format!("{}: {e}", source.path))
    };
    let layer: Layer = source.layer.parse().map_err(|e| err("layer", e))?;
    let times = file
        .times_unix_s(layer, source.u.as_deref(), source.v.as_deref())
        .map_err(|e| err("path", e))?;
    let t0 = match &source.start_time {
        Some(s) => parse_iso8601(s).map_err(|m| ScenarioError::invalid(format!("{field}.start_time"), m))?,
        None => times.first().copied().unwrap_or(0.0),
    };
    let t1 = t0 + scenario.duration_s;
    if times.len() > 1 {
        let (first, last) = (times[0], times[times.len() - 1]);
        if t0 < first || t1 > last {
            return Err(ScenarioError::invalid(
                format!("{field}.start_time"),
                format!(
                    "the run {} to {} is not inside the file's times {} to {}",
                    iso8601(t0),
                    iso8601(t1),
                    iso8601(first),
                    iso8601(last)
                ),
            ));
        }
    }
    let [x0, x1, y0, y1] = load_window_m(scenario);
    // Past ±85° of latitude the equirectangular frame is meaningless; keep the box inside.
    let cap = (85.0 - origin.lat_deg.abs()).max(0.0).to_radians() * EARTH_RADIUS_M;
    let region = box_of_local(&origin, x0, x1, y0.max(-cap), y1.min(cap));
    let loaded = file
        .load(&LoadOptions {
            layer,
            u: source.u.clone(),
            v: source.v.clone(),
            region: Some(region),
            time_window_unix_s: Some((t0, t1)),
        })
        .map_err(|e| err("path", e))?;
    to_gridded(&loaded, &origin, t0, source.outside).map_err(|e| err("path", e))
}

/// Loads every NetCDF reference of a scenario (model flow and bias) with
/// `read`, which returns a file's bytes from its path as written (the CLI
/// joins it to the scenario's directory; the app looks it up among the files
/// the user gave).
pub fn resolve(
    scenario: &Scenario,
    read: &mut dyn FnMut(&str) -> Result<Vec<u8>, String>,
) -> Result<Resources, ScenarioError> {
    resolve_opened(scenario, &mut |path| read(path).map(Opened::Bytes))
}

/// A source as [`resolve_opened`]'s callback gives it.
pub enum Opened<'a> {
    /// A file's bytes.
    Bytes(Vec<u8>),
    /// A model already open (e.g. arrays from Python).
    Open(&'a OceanFile),
}

/// As [`resolve`], `open` giving each path as bytes or as an open model.
pub fn resolve_opened<'a>(
    scenario: &Scenario,
    open: &mut dyn FnMut(&str) -> Result<Opened<'a>, String>,
) -> Result<Resources, ScenarioError> {
    let mut res = Resources::default();
    let mut sources: Vec<(&NetcdfSource, &str)> = Vec::new();
    if let ModelFlow::Netcdf(s) = &scenario.model_flow {
        sources.push((s, "model_flow"));
    }
    if let Bias::Netcdf(s) = &scenario.bias {
        sources.push((s, "bias"));
    }
    for (source, field) in sources {
        if res.flows.contains_key(source) {
            continue;
        }
        let opened = open(&source.path).map_err(|m| ScenarioError::invalid(format!("{field}.path"), m))?;
        let grid = match opened {
            Opened::Bytes(bytes) => resolve_source(scenario, source, field, &bytes)?,
            Opened::Open(file) => resolve_open_source(scenario, source, field, file)?,
        };
        res.flows.insert(source.clone(), grid);
    }
    Ok(res)
}

impl OceanFile {
    /// The times (s since 1970) of the pair a layer would read.
    pub fn times_unix_s(&self, layer: Layer, u: Option<&str>, v: Option<&str>) -> Result<Vec<f64>, OceanError> {
        Ok(self.layout_for(layer, u, v)?.times_unix_s)
    }
}
