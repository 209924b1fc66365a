//! What a file holds, found from its metadata alone (no velocity data read):
//! the velocity pair (by `standard_name`, then by the usual names, or the
//! user's choice), the role of each dimension, the horizontal grid (1-D
//! lon/lat, 2-D curvilinear, ROMS/CROCO C-grid, projected x/y with 2-D
//! lat/lon), the vertical levels, the times, the land mask and the rotation
//! of grid-relative velocities. docs/netcdf.md describes every rule.

use crate::cftime::TimeDecoder;
use crate::error::OceanError;
use crate::nc::{Nc, attr_f64, attr_str};
use netcdf_reader::NcVariable;
use serde::Serialize;

/// Whether a velocity pair is eastward/northward or along the grid's axes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Relative {
    /// Eastward and northward components.
    EastNorth,
    /// Components along the grid's x (ξ) and y (η) axes: rotated to east/north on load.
    Grid,
}

/// A velocity pair and why it was chosen.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Pair {
    /// The x/eastward component's variable.
    pub u: String,
    /// The y/northward component's variable.
    pub v: String,
    /// How it was found, e.g. `standard_name eastward_sea_water_velocity/northward_sea_water_velocity`.
    pub found_by: String,
    /// East/north or grid-relative.
    pub relative: Relative,
    /// A depth-averaged (barotropic) velocity.
    pub barotropic: bool,
}

/// The vertical layer to read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Layer {
    /// The level nearest the sea surface.
    Surface,
    /// The model's barotropic velocity where present, else the mean over the levels.
    DepthAverage,
    /// The level nearest this depth, m (positive down).
    Depth(f64),
}

impl std::str::FromStr for Layer {
    type Err = OceanError;
    fn from_str(s: &str) -> Result<Self, OceanError> {
        let t = s.trim();
        match t {
            "surface" => Ok(Self::Surface),
            "depth-average" => Ok(Self::DepthAverage),
            _ => {
                let d = t
                    .strip_prefix("depth:")
                    .and_then(|d| d.trim().trim_end_matches('m').trim().parse::<f64>().ok())
                    .filter(|d| d.is_finite() && (0.0..=11_000.0).contains(d));
                d.map(Self::Depth).ok_or_else(|| {
                    OceanError::option(
                        "layer",
                        format!("{t:?} is not surface, depth-average or depth:<m> with <m> in [0, 11000]"),
                    )
                })
            }
        }
    }
}

impl std::fmt::Display for Layer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Surface => write!(f, "surface"),
            Self::DepthAverage => write!(f, "depth-average"),
            Self::Depth(d) => write!(f, "depth:{d}"),
        }
    }
}

/// The kind of horizontal grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GridKind {
    /// 1-D longitude and latitude axes.
    Rectilinear,
    /// 2-D longitude/latitude, u and v at the same nodes.
    Curvilinear,
    /// ROMS/CROCO Arakawa C-grid: u and v staggered about 2-D rho points.
    CGrid,
    /// Projected 1-D x/y axes (metres, km) with 2-D latitude/longitude.
    Projected,
}

impl GridKind {
    /// The kind in words.
    pub fn describe(self) -> &'static str {
        match self {
            Self::Rectilinear => "rectilinear (1-D longitude/latitude)",
            Self::Curvilinear => "curvilinear (2-D longitude/latitude)",
            Self::CGrid => "ROMS/CROCO C-grid (2-D rho-point longitude/latitude)",
            Self::Projected => "projected x/y with 2-D latitude/longitude",
        }
    }
}

/// The nodes the loaded field lives on, with their coordinates.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct NodeGrid {
    pub kind: GridKind,
    /// Node rows and columns in the file (rho dimensions for a C-grid).
    pub ny: usize,
    pub nx: usize,
    /// Rectilinear: `lon` has `nx` values, `lat` `ny`, in file order. Else 2-D `[ny][nx]` flattened.
    pub lon: Vec<f64>,
    pub lat: Vec<f64>,
    pub lon_name: String,
    pub lat_name: String,
    /// The horizontal dimension names of the nodes (rho dims for a C-grid).
    pub dims: (String, String),
}

/// Vertical coordinate of the velocity's level dimension.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Vertical {
    /// No level dimension.
    Single,
    /// Depths of the levels, m, positive down.
    Depth(Vec<f64>),
    /// Terrain-following levels: `s` in [−1, 0] and the stretching `C` and depth variables.
    Sigma {
        s: Vec<f64>,
        c: Option<Vec<f64>>,
        h: Option<String>,
        hc_m: Option<f64>,
        /// 1 or 2 (ROMS Vtransform); 0 for a plain sigma coordinate (`z = s·h`).
        vtransform: u8,
    },
    /// Levels without a coordinate: index 0 is taken as the surface.
    Index(usize),
}

/// How the land mask variable is read.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct MaskSource {
    pub name: String,
    /// True when 0 means land (ROMS `mask_rho`, `sea_binary_mask`), false when 1 does.
    pub zero_is_land: bool,
    pub why: String,
}

/// Everything needed to read one velocity pair.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Layout {
    pub pair: Pair,
    /// Position of the time and level dimensions in the velocity's dimensions.
    pub time_axis: Option<usize>,
    pub level_axis: Option<usize>,
    /// Number of leading dimensions (before y, x).
    pub leading: usize,
    pub grid: NodeGrid,
    pub vertical: Vertical,
    /// Decoded times, s since 1970-01-01T00:00:00Z (empty when there is no time dimension).
    pub times_unix_s: Vec<f64>,
    pub time_units: Option<String>,
    pub calendar: String,
    pub mask: Option<MaskSource>,
    /// The `angle` variable (and whether it is in degrees) for grid-relative pairs.
    pub angle: Option<(String, bool)>,
    pub warnings: Vec<String>,
}

impl Layout {
    /// The index range of valid field nodes in the file's node dims, inclusive: `(j0, j1, i0, i1)`.
    pub fn valid_nodes(&self) -> (usize, usize, usize, usize) {
        match self.grid.kind {
            GridKind::CGrid => (1, self.grid.ny - 2, 1, self.grid.nx - 2),
            _ => (0, self.grid.ny - 1, 0, self.grid.nx - 1),
        }
    }
}

struct Known {
    u: &'static str,
    v: &'static str,
    relative: Relative,
    barotropic: bool,
}

const STANDARD_NAMES: &[Known] = &[
    Known {
        u: "eastward_sea_water_velocity",
        v: "northward_sea_water_velocity",
        relative: Relative::EastNorth,
        barotropic: false,
    },
    Known {
        u: "surface_eastward_sea_water_velocity",
        v: "surface_northward_sea_water_velocity",
        relative: Relative::EastNorth,
        barotropic: false,
    },
    Known {
        u: "barotropic_eastward_sea_water_velocity",
        v: "barotropic_northward_sea_water_velocity",
        relative: Relative::EastNorth,
        barotropic: true,
    },
    Known {
        u: "sea_water_x_velocity",
        v: "sea_water_y_velocity",
        relative: Relative::Grid,
        barotropic: false,
    },
    Known {
        u: "barotropic_sea_water_x_velocity",
        v: "barotropic_sea_water_y_velocity",
        relative: Relative::Grid,
        barotropic: true,
    },
    Known {
        u: "x_sea_water_velocity",
        v: "y_sea_water_velocity",
        relative: Relative::Grid,
        barotropic: false,
    },
];

const NAMES: &[Known] = &[
    Known {
        u: "uo",
        v: "vo",
        relative: Relative::EastNorth,
        barotropic: false,
    },
    Known {
        u: "water_u",
        v: "water_v",
        relative: Relative::EastNorth,
        barotropic: false,
    },
    Known {
        u: "u_eastward",
        v: "v_northward",
        relative: Relative::EastNorth,
        barotropic: false,
    },
    Known {
        u: "u",
        v: "v",
        relative: Relative::Grid,
        barotropic: false,
    },
    Known {
        u: "ubar",
        v: "vbar",
        relative: Relative::Grid,
        barotropic: true,
    },
];

/// `standard_name` without the C-grid location suffix.
fn base_standard_name(v: &NcVariable) -> Option<String> {
    let s = attr_str(v, "standard_name")?;
    let s = s.trim_end_matches("_at_u_location").trim_end_matches("_at_v_location");
    Some(s.to_string())
}

/// The velocity pairs of a file, by standard_name first, then by name, in table order.
pub(crate) fn candidate_pairs(nc: &Nc) -> Vec<Pair> {
    let vars = nc.variables();
    let mut out: Vec<Pair> = Vec::new();
    for k in STANDARD_NAMES {
        let find = |sn: &str| {
            vars.iter()
                .find(|v| v.ndim() >= 2 && base_standard_name(v).as_deref() == Some(sn))
        };
        if let (Some(u), Some(v)) = (find(k.u), find(k.v)) {
            out.push(Pair {
                u: u.name.clone(),
                v: v.name.clone(),
                found_by: format!("standard_name {}/{}", k.u, k.v),
                relative: k.relative,
                barotropic: k.barotropic,
            });
        }
    }
    for k in NAMES {
        let find = |n: &str| vars.iter().find(|v| v.ndim() >= 2 && v.name == n);
        if let (Some(u), Some(v)) = (find(k.u), find(k.v)) {
            if out.iter().any(|p| p.u == u.name && p.v == v.name) {
                continue;
            }
            out.push(Pair {
                u: u.name.clone(),
                v: v.name.clone(),
                found_by: format!("name {}/{}", k.u, k.v),
                relative: k.relative,
                barotropic: k.barotropic,
            });
        }
    }
    out
}

/// The pair the user named with `--u`/`--v` (or the scenario's `u`/`v`).
pub(crate) fn user_pair(nc: &Nc, u: &str, v: &str) -> Result<Pair, OceanError> {
    let get = |name: &str, opt: &str| {
        nc.variable(name).ok_or_else(|| {
            let names: Vec<&str> = nc
                .variables()
                .iter()
                .filter(|v| v.ndim() >= 2)
                .map(|v| v.name.as_str())
                .collect();
            OceanError::option(
                opt,
                format!(
                    "no variable {name:?} in the file (variables with 2 or more dimensions: {})",
                    names.join(", ")
                ),
            )
        })
    };
    let (uv, vv) = (get(u, "u")?, get(v, "v")?);
    let sn = |x: &NcVariable| base_standard_name(x).unwrap_or_default();
    let known = STANDARD_NAMES
        .iter()
        .find(|k| k.u == sn(uv) && k.v == sn(vv))
        .or_else(|| NAMES.iter().find(|k| k.u == u && k.v == v));
    let (relative, barotropic, why) = match known {
        Some(k) => (k.relative, k.barotropic, "user choice"),
        None => {
            let text = format!("{u} {} {v} {}", sn(uv), sn(vv)).to_ascii_lowercase();
            let grid = text.contains("x_velocity") || text.contains("x_sea_water") || text.contains("_x_");
            (
                if grid { Relative::Grid } else { Relative::EastNorth },
                text.contains("bar") || text.contains("barotropic"),
                "user choice (components assumed eastward/northward unless their standard_name says x/y)",
            )
        }
    };
    Ok(Pair {
        u: u.to_string(),
        v: v.to_string(),
        found_by: why.into(),
        relative,
        barotropic,
    })
}

fn lower(s: Option<String>) -> String {
    s.unwrap_or_default().to_ascii_lowercase()
}

fn is_lon(v: &NcVariable) -> bool {
    let units = lower(attr_str(v, "units"));
    let sn = lower(attr_str(v, "standard_name"));
    sn == "longitude"
        || matches!(
            units.as_str(),
            "degrees_east" | "degree_east" | "degree_e" | "degrees_e" | "degreee" | "degreese"
        )
        || matches!(
            v.name.as_str(),
            "lon" | "longitude" | "lon_rho" | "nav_lon" | "glamt" | "x_lon"
        )
}

fn is_lat(v: &NcVariable) -> bool {
    let units = lower(attr_str(v, "units"));
    let sn = lower(attr_str(v, "standard_name"));
    sn == "latitude"
        || matches!(
            units.as_str(),
            "degrees_north" | "degree_north" | "degree_n" | "degrees_n" | "degreen" | "degreesn"
        )
        || matches!(
            v.name.as_str(),
            "lat" | "latitude" | "lat_rho" | "nav_lat" | "gphit" | "y_lat"
        )
}

/// A 1-D variable on dimension `dim` (the coordinate variable first).
fn coord_1d<'a>(nc: &'a Nc, dim: &str, pred: impl Fn(&NcVariable) -> bool) -> Option<&'a NcVariable> {
    let on_dim = |v: &&NcVariable| v.ndim() == 1 && v.dimensions[0].name == dim;
    nc.variables()
        .iter()
        .filter(on_dim)
        .find(|v| v.name == dim && pred(v))
        .or_else(|| nc.variables().iter().filter(on_dim).find(|v| pred(v)))
}

fn is_time_var(v: &NcVariable) -> bool {
    let units = lower(attr_str(v, "units"));
    lower(attr_str(v, "standard_name")) == "time"
        || lower(attr_str(v, "axis")) == "t"
        || units.contains(" since ")
        || matches!(v.name.as_str(), "time" | "t" | "ocean_time" | "time_counter" | "mt")
}

fn is_level_var(v: &NcVariable) -> bool {
    let sn = lower(attr_str(v, "standard_name"));
    lower(attr_str(v, "axis")) == "z"
        || attr_str(v, "positive").is_some()
        || sn == "depth"
        || sn.starts_with("ocean_s_coordinate")
        || sn.starts_with("ocean_sigma")
        || matches!(
            v.name.as_str(),
            "depth" | "z" | "lev" | "level" | "s_rho" | "deptht" | "depthu" | "depthv" | "sigma"
        )
}

fn is_time_dim_name(n: &str) -> bool {
    matches!(
        n.to_ascii_lowercase().as_str(),
        "time" | "t" | "ocean_time" | "time_counter" | "mt"
    )
}

fn is_level_dim_name(n: &str) -> bool {
    matches!(
        n.to_ascii_lowercase().as_str(),
        "depth" | "z" | "lev" | "level" | "s_rho" | "deptht" | "depthu" | "depthv" | "sigma" | "nz"
    )
}

/// Reads the description of one velocity pair.
pub(crate) fn layout(nc: &Nc, pair: Pair) -> Result<Layout, OceanError> {
    let mut warnings = Vec::new();
    let uvar = nc
        .variable(&pair.u)
        .ok_or_else(|| OceanError::variable(&pair.u, "is not in the file"))?;
    let vvar = nc
        .variable(&pair.v)
        .ok_or_else(|| OceanError::variable(&pair.v, "is not in the file"))?;
    for var in [uvar, vvar] {
        if var.ndim() < 2 || var.ndim() > 5 {
            return Err(OceanError::variable(
                &var.name,
                format!("has {} dimensions; a velocity needs 2 to 5 (…, y, x)", var.ndim()),
            ));
        }
        if let Some(d) = var.dimensions.iter().find(|d| d.size == 0) {
            return Err(OceanError::variable(
                &var.name,
                format!("dimension {} has length 0 (no data)", d.name),
            ));
        }
        if !var.dtype.is_primitive() || matches!(var.dtype, netcdf_reader::NcType::Char | netcdf_reader::NcType::String)
        {
            return Err(OceanError::variable(&var.name, "is not numeric"));
        }
    }
    let leading = uvar.ndim() - 2;
    if vvar.ndim() != uvar.ndim() {
        return Err(OceanError::variable(
            &pair.v,
            format!("has {} dimensions but {} has {}", vvar.ndim(), pair.u, uvar.ndim()),
        ));
    }
    for k in 0..leading {
        let (a, b) = (&uvar.dimensions[k], &vvar.dimensions[k]);
        if a.name != b.name || a.size != b.size {
            return Err(OceanError::variable(
                &pair.v,
                format!(
                    "dimension {k} is {}({}) but {} has {}({})",
                    b.name, b.size, pair.u, a.name, a.size
                ),
            ));
        }
    }
    // Roles of the leading dimensions.
    let (mut time_axis, mut level_axis) = (None, None);
    for (k, d) in uvar.dimensions[..leading].iter().enumerate() {
        let time_like = coord_1d(nc, &d.name, is_time_var).is_some() || is_time_dim_name(&d.name);
        let level_like = coord_1d(nc, &d.name, is_level_var).is_some() || is_level_dim_name(&d.name);
        if time_like && time_axis.is_none() && !(level_like && coord_1d(nc, &d.name, is_time_var).is_none()) {
            time_axis = Some(k);
        } else if level_like && level_axis.is_none() {
            level_axis = Some(k);
        } else if d.size != 1 {
            return Err(OceanError::variable(
                &pair.u,
                format!(
                    "dimension {} ({}) is neither time nor a vertical level; only such dimensions of length 1 are allowed",
                    d.name, d.size
                ),
            ));
        }
    }
    let grid = horizontal(nc, uvar, vvar, &mut warnings)?;
    let vertical = match level_axis {
        None => Vertical::Single,
        Some(k) => vertical(
            nc,
            &uvar.dimensions[k].name,
            uvar.dimensions[k].size as usize,
            &mut warnings,
        )?,
    };
    // Times.
    let (mut times_unix_s, mut time_units, mut calendar) = (Vec::new(), None, "standard".to_string());
    if let Some(k) = time_axis {
        let dim = &uvar.dimensions[k].name;
        match coord_1d(nc, dim, is_time_var) {
            None => {
                warnings.push(format!(
                    "time dimension {dim} has no time variable: its indices are read as hours since 1970-01-01T00:00:00Z"
                ));
                times_unix_s = (0..uvar.dimensions[k].size).map(|i| i as f64 * 3600.0).collect();
            }
            Some(tv) => {
                let units = attr_str(tv, "units");
                let cal = attr_str(tv, "calendar");
                let (dec, warn) = TimeDecoder::from_attributes(units.as_deref(), cal.as_deref())
                    .map_err(|e| OceanError::variable(&tv.name, e))?;
                warnings.extend(warn.map(|w| format!("{}: {w}", tv.name)));
                calendar = dec.calendar.name().to_string();
                time_units = units;
                let raw = nc.read_all(&tv.name)?;
                for (i, r) in raw.iter().enumerate() {
                    let t = dec.to_unix_s(*r).ok_or_else(|| {
                        OceanError::variable(
                            &tv.name,
                            format!("value {i} ({r}) is not a time in years −9999 to 9999"),
                        )
                    })?;
                    times_unix_s.push(t);
                }
                if let Some(i) = (1..times_unix_s.len()).find(|&i| times_unix_s[i] <= times_unix_s[i - 1]) {
                    return Err(OceanError::variable(
                        &tv.name,
                        format!(
                            "times must increase strictly, but value {i} is not after value {}",
                            i - 1
                        ),
                    ));
                }
                if times_unix_s.len() as u64 != uvar.dimensions[k].size {
                    return Err(OceanError::variable(
                        &tv.name,
                        format!(
                            "has {} values for a time dimension of {}",
                            times_unix_s.len(),
                            uvar.dimensions[k].size
                        ),
                    ));
                }
            }
        }
    } else {
        warnings.push("no time dimension: the field is steady".into());
    }
    let mask = find_mask(nc, &grid, &mut warnings);
    let angle = if pair.relative == Relative::Grid && grid.kind != GridKind::Rectilinear {
        nc.variable("angle")
            .filter(|a| a.ndim() == 2 && a.dimensions[0].name == grid.dims.0 && a.dimensions[1].name == grid.dims.1)
            .map(|a| (a.name.clone(), lower(attr_str(a, "units")).starts_with("deg")))
    } else {
        None
    };
    Ok(Layout {
        pair,
        time_axis,
        level_axis,
        leading,
        grid,
        vertical,
        times_unix_s,
        time_units,
        calendar,
        mask,
        angle,
        warnings,
    })
}

/// Continuous longitudes: each within 180° of `reference`.
pub(crate) fn unwrap_lon(lon: f64, reference: f64) -> f64 {
    reference + (lon - reference + 180.0).rem_euclid(360.0) - 180.0
}

fn check_lat(name: &str, lat: &[f64]) -> Result<(), OceanError> {
    if let Some(i) = lat.iter().position(|l| !(l.is_finite() && l.abs() <= 90.0)) {
        return Err(OceanError::variable(
            name,
            format!("latitude {i} is {} (must be in [-90, 90])", lat[i]),
        ));
    }
    Ok(())
}

/// Finds the horizontal grid of a pair.
fn horizontal(nc: &Nc, u: &NcVariable, v: &NcVariable, warnings: &mut Vec<String>) -> Result<NodeGrid, OceanError> {
    let n = u.ndim();
    let (uy, ux) = (&u.dimensions[n - 2], &u.dimensions[n - 1]);
    let (vy, vx) = (&v.dimensions[n - 2], &v.dimensions[n - 1]);
    let named_stagger = ux.name.ends_with("_u") && vy.name.ends_with("_v");
    let collocated = uy.name == vy.name && ux.name == vx.name && !named_stagger;
    let vars = nc.variables();
    if collocated {
        if let (Some(lon), Some(lat)) = (coord_1d(nc, &ux.name, is_lon), coord_1d(nc, &uy.name, is_lat)) {
            let lon_v = nc.read_all(&lon.name)?;
            let lat_v = nc.read_all(&lat.name)?;
            check_lat(&lat.name, &lat_v)?;
            if let Some(i) = lon_v.iter().position(|l| !l.is_finite()) {
                return Err(OceanError::variable(&lon.name, format!("longitude {i} is not finite")));
            }
            return Ok(NodeGrid {
                kind: GridKind::Rectilinear,
                ny: lat_v.len(),
                nx: lon_v.len(),
                lon: lon_v,
                lat: lat_v,
                lon_name: lon.name.clone(),
                lat_name: lat.name.clone(),
                dims: (uy.name.clone(), ux.name.clone()),
            });
        }
        let on_dims =
            |x: &&NcVariable| x.ndim() == 2 && x.dimensions[0].name == uy.name && x.dimensions[1].name == ux.name;
        let hinted: Vec<String> = attr_str(u, "coordinates")
            .map(|c| c.split_whitespace().map(String::from).collect())
            .unwrap_or_default();
        let pick = |pred: fn(&NcVariable) -> bool| {
            vars.iter()
                .filter(on_dims)
                .find(|x| hinted.contains(&x.name) && pred(x))
                .or_else(|| vars.iter().filter(on_dims).find(|x| pred(x)))
        };
        let (Some(lon), Some(lat)) = (pick(is_lon), pick(is_lat)) else {
            return Err(OceanError::variable(
                &u.name,
                format!(
                    "no longitude/latitude found for its grid ({}, {}): neither 1-D coordinate variables nor 2-D longitude/latitude variables on these dimensions",
                    uy.name, ux.name
                ),
            ));
        };
        let projected = coord_1d(nc, &ux.name, |x| {
            let sn = lower(attr_str(x, "standard_name"));
            let units = lower(attr_str(x, "units"));
            sn.starts_with("projection_x") || units == "m" || units == "km" || units == "meter" || units == "metre"
        })
        .is_some();
        return curvilinear(
            nc,
            lon,
            lat,
            if projected {
                GridKind::Projected
            } else {
                GridKind::Curvilinear
            },
        );
    }
    // A C-grid: 2-D rho coordinates of which u is one column and v one row short
    // (or, for subsets that left the staggered dims rho-sized, the same size).
    let fits = |x: &NcVariable| {
        if x.ndim() != 2 {
            return false;
        }
        let (ny, nx) = (x.dimensions[0].size, x.dimensions[1].size);
        let exact = uy.size == ny && ux.size + 1 == nx && vy.size + 1 == ny && vx.size == nx;
        let rho_sized = named_stagger && uy.size == ny && ux.size == nx && vy.size == ny && vx.size == nx;
        exact || rho_sized
    };
    let pick = |pred: fn(&NcVariable) -> bool| {
        vars.iter()
            .filter(|x| fits(x) && pred(x))
            .find(|x| x.name.ends_with("_rho"))
            .or_else(|| vars.iter().find(|x| fits(x) && pred(x)))
    };
    let (Some(lon), Some(lat)) = (pick(is_lon), pick(is_lat)) else {
        return Err(OceanError::variable(
            &u.name,
            format!(
                "{} is on ({}, {}) and {} on ({}, {}): staggered, but no 2-D rho-point longitude/latitude of a matching C-grid was found",
                u.name, uy.name, ux.name, v.name, vy.name, vx.name
            ),
        ));
    };
    if lon.dimensions != lat.dimensions {
        return Err(OceanError::variable(
            &lat.name,
            format!("is not on the dimensions of {}", lon.name),
        ));
    }
    warnings.push(format!(
        "C-grid: {} at u-points, between rho points i and i+1 by index; {} at v-points, between rho rows j and j+1; both averaged to the interior rho points of {}/{} (staggered coordinates such as lon_u are not used)",
        u.name, v.name, lon.name, lat.name
    ));
    let g = curvilinear(nc, lon, lat, GridKind::CGrid)?;
    if g.ny < 3 || g.nx < 3 {
        return Err(OceanError::variable(
            &lon.name,
            format!("a C-grid needs at least 3×3 rho points, got {}×{}", g.ny, g.nx),
        ));
    }
    Ok(g)
}

fn curvilinear(nc: &Nc, lon: &NcVariable, lat: &NcVariable, kind: GridKind) -> Result<NodeGrid, OceanError> {
    let (ny, nx) = (lon.dimensions[0].size as usize, lon.dimensions[1].size as usize);
    let mut lon_v = nc.read_all(&lon.name)?;
    let lat_v = nc.read_all(&lat.name)?;
    if lon_v.len() != ny * nx || lat_v.len() != ny * nx {
        return Err(OceanError::variable(&lon.name, "longitude and latitude sizes differ"));
    }
    if let Some(i) = lat_v.iter().position(|l| !(l.is_finite() && l.abs() <= 90.0)) {
        return Err(OceanError::variable(
            &lat.name,
            format!("value {i} is {} (latitudes must be finite, in [-90, 90])", lat_v[i]),
        ));
    }
    let reference = lon_v.iter().copied().find(|l| l.is_finite()).unwrap_or(0.0);
    let reference = unwrap_lon(reference, 0.0);
    for l in &mut lon_v {
        if !l.is_finite() {
            return Err(OceanError::variable(&lon.name, "has non-finite longitudes"));
        }
        *l = unwrap_lon(*l, reference);
    }
    Ok(NodeGrid {
        kind,
        ny,
        nx,
        lon: lon_v,
        lat: lat_v,
        lon_name: lon.name.clone(),
        lat_name: lat.name.clone(),
        dims: (lon.dimensions[0].name.clone(), lon.dimensions[1].name.clone()),
    })
}

/// Parses `formula_terms` (`"s: s_rho C: Cs_rho depth: h depth_c: hc"`).
fn formula_term(terms: &str, key: &str) -> Option<String> {
    let toks: Vec<&str> = terms.split_whitespace().collect();
    toks.windows(2)
        .find(|w| w[0].trim_end_matches(':') == key && w[0].ends_with(':'))
        .map(|w| w[1].to_string())
}

fn vertical(nc: &Nc, dim: &str, n: usize, warnings: &mut Vec<String>) -> Result<Vertical, OceanError> {
    let Some(zv) = coord_1d(nc, dim, is_level_var).or_else(|| coord_1d(nc, dim, |_| true)) else {
        warnings.push(format!(
            "level dimension {dim} has no coordinate variable: level 0 is taken as the surface"
        ));
        return Ok(Vertical::Index(n));
    };
    let vals = nc.read_all(&zv.name)?;
    if vals.len() != n || vals.iter().any(|v| !v.is_finite()) {
        return Err(OceanError::variable(&zv.name, format!("needs {n} finite level values")));
    }
    let sn = lower(attr_str(zv, "standard_name"));
    if sn.starts_with("ocean_s_coordinate") || sn.starts_with("ocean_sigma") || zv.name.starts_with("s_rho") {
        let terms = attr_str(zv, "formula_terms").unwrap_or_default();
        let c_name = formula_term(&terms, "C").or_else(|| nc.variable("Cs_rho").map(|v| v.name.clone()));
        let c = match c_name.as_deref().and_then(|c| nc.variable(c)) {
            Some(cv) if cv.ndim() == 1 && cv.dimensions[0].size as usize == n => Some(nc.read_all(&cv.name)?),
            _ => None,
        };
        let h = formula_term(&terms, "depth").or_else(|| nc.variable("h").map(|v| v.name.clone()));
        let hc_m = formula_term(&terms, "depth_c")
            .and_then(|name| nc.read_all(&name).ok())
            .and_then(|v| v.first().copied())
            .or_else(|| {
                nc.variable("hc")
                    .and_then(|v| nc.read_all(&v.name).ok())
                    .and_then(|v| v.first().copied())
            });
        let vt = attr_str(zv, "Vtransform")
            .and_then(|s| s.parse::<f64>().ok())
            .or_else(|| attr_f64(zv, "Vtransform"))
            .or_else(|| {
                nc.variable("Vtransform")
                    .and_then(|v| nc.read_all(&v.name).ok())
                    .and_then(|v| v.first().copied())
            });
        let vtransform = if sn.starts_with("ocean_sigma") {
            0
        } else if sn.ends_with("g2") || vt == Some(2.0) {
            2
        } else {
            1
        };
        let top = vals.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if top < -0.2 {
            warnings.push(format!(
                "the file's levels do not reach the surface: the topmost {} is {top:.3} (−1 is the bottom, 0 the surface); \"surface\" reads that level",
                zv.name
            ));
        }
        return Ok(Vertical::Sigma {
            s: vals,
            c,
            h,
            hc_m,
            vtransform,
        });
    }
    let up = lower(attr_str(zv, "positive")) == "up";
    let depths: Vec<f64> = vals.iter().map(|&z| if up { -z } else { z }).collect();
    let top = depths.iter().copied().fold(f64::INFINITY, f64::min);
    if top > 20.0 {
        warnings.push(format!(
            "the shallowest level is at {top:.1} m: \"surface\" reads that level"
        ));
    }
    Ok(Vertical::Depth(depths))
}

/// Finds the land mask on the node grid and how to read it.
fn find_mask(nc: &Nc, grid: &NodeGrid, warnings: &mut Vec<String>) -> Option<MaskSource> {
    const NAMES: [&str; 8] = [
        "mask_rho",
        "mask",
        "land_mask",
        "landmask",
        "lsm",
        "tmask",
        "sea_mask",
        "land_binary_mask",
    ];
    let on_nodes = |v: &&NcVariable| {
        v.ndim() == 2
            && (v.dimensions[0].name == grid.dims.0 && v.dimensions[1].name == grid.dims.1
                || (v.dimensions[0].size as usize == grid.ny && v.dimensions[1].size as usize == grid.nx))
    };
    let vars = nc.variables();
    let by_name = NAMES
        .iter()
        .find_map(|n| vars.iter().filter(on_nodes).find(|v| v.name == *n));
    let by_sn = || {
        vars.iter().filter(on_nodes).find(|v| {
            matches!(
                lower(attr_str(v, "standard_name")).as_str(),
                "land_binary_mask" | "sea_binary_mask"
            )
        })
    };
    let var = by_name.or_else(by_sn)?;
    let sn = lower(attr_str(var, "standard_name"));
    let opt0 = lower(attr_str(var, "option_0"));
    let meanings = lower(attr_str(var, "flag_meanings"));
    let flags = var.attribute("flag_values").and_then(|a| a.value.as_f64_vec());
    let (zero_is_land, why) = if opt0.contains("land") {
        (true, format!("{}: option_0 = land", var.name))
    } else if opt0.contains("water") || opt0.contains("sea") {
        (false, format!("{}: option_0 = {opt0}", var.name))
    } else if let (Some(f), false) = (flags, meanings.is_empty()) {
        let words: Vec<&str> = meanings.split_whitespace().collect();
        let flag_of = |pred: &dyn Fn(&str) -> bool| words.iter().position(|w| pred(w)).and_then(|i| f.get(i).copied());
        let why = format!("{}: flag_values/flag_meanings {meanings:?}", var.name);
        if let Some(x) = flag_of(&|w| w.contains("land")) {
            (x == 0.0, why)
        } else if let Some(x) = flag_of(&|w| w.contains("sea") || w.contains("water") || w.contains("ocean")) {
            (x != 0.0, why)
        } else {
            (true, format!("{why}: no land/sea meaning, 0 taken as land"))
        }
    } else if sn == "sea_binary_mask" {
        (true, format!("{}: standard_name sea_binary_mask (0 is land)", var.name))
    } else if sn == "land_binary_mask" && !var.name.starts_with("mask") {
        (
            false,
            format!("{}: standard_name land_binary_mask (1 is land)", var.name),
        )
    } else if matches!(var.name.as_str(), "lsm" | "land_mask" | "landmask" | "land_binary_mask") {
        (false, format!("{}: by its name, 1 is land", var.name))
    } else {
        warnings.push(format!(
            "{}: no attribute says which value is land; 0 is taken as land (the ROMS/NEMO convention)",
            var.name
        ));
        (true, format!("{}: 0 is land (ROMS/NEMO convention)", var.name))
    };
    Some(MaskSource {
        name: var.name.clone(),
        zero_is_land,
        why,
    })
}
