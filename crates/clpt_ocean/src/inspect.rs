//! The report of `clpt flow inspect` (and the app's file panel): what was
//! found and why, the grid, the times, the layers, the land and the warnings.

use crate::cftime::{iso8601, iso8601_duration};
use crate::describe::{GridKind, Layer, Layout, Pair, Vertical, unwrap_lon};
use crate::error::OceanError;
use crate::load::{LoadOptions, OceanFile};
use serde::Serialize;

/// What a file holds, as reported to a user.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Inspection {
    /// File format.
    pub format: String,
    /// The pair used for `surface` and `depth:<m>`.
    pub velocity: Pair,
    /// The barotropic pair used for `depth-average`, when the file has one.
    pub barotropic: Option<Pair>,
    /// Every pair found, in order of preference.
    pub candidates: Vec<Pair>,
    /// The horizontal grid.
    pub grid: GridReport,
    /// The times.
    pub times: TimesReport,
    /// The layers that can be read, with what each reads.
    pub layers: Vec<LayerReport>,
    /// Land at the surface at the first time.
    pub land: LandReport,
    /// What the file lacks or what was assumed about it.
    pub warnings: Vec<String>,
    /// What reading the surface layer does (level, rotation, mask).
    pub notes: Vec<String>,
}

/// The horizontal grid of the velocity.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GridReport {
    /// Rectilinear, curvilinear, C-grid or projected.
    pub kind: GridKind,
    /// Rows of velocity nodes (for a C-grid: interior rho points).
    pub ny: usize,
    /// Columns of velocity nodes.
    pub nx: usize,
    /// The longitude variable.
    pub lon_variable: String,
    /// The latitude variable.
    pub lat_variable: String,
    /// Westernmost node, degrees east in [-180, 180).
    pub lon_min_deg: f64,
    /// Easternmost node, degrees east in [-180, 180) (less than `lon_min_deg` across 180°).
    pub lon_max_deg: f64,
    /// Southernmost node, degrees north.
    pub lat_min_deg: f64,
    /// Northernmost node, degrees north.
    pub lat_max_deg: f64,
}

/// The time axis.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TimesReport {
    /// Number of times (0: no time dimension).
    pub count: usize,
    /// First time, ISO 8601 UTC.
    pub first: Option<String>,
    /// Last time, ISO 8601 UTC.
    pub last: Option<String>,
    /// Step as an ISO 8601 duration, or `irregular (…)`.
    pub step: Option<String>,
    /// First time, s since 1970-01-01T00:00:00Z.
    pub first_unix_s: Option<f64>,
    /// Last time, s since 1970-01-01T00:00:00Z.
    pub last_unix_s: Option<f64>,
    /// The `units` attribute.
    pub units: Option<String>,
    /// The calendar.
    pub calendar: String,
    /// One time or none: a steady field.
    pub steady: bool,
}

/// A readable layer.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LayerReport {
    /// `surface`, `depth-average` or `depth:<m>`.
    pub name: String,
    /// What it reads.
    pub detail: String,
}

/// Land of the surface layer at the first time.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LandReport {
    /// Fraction of velocity nodes that are land.
    pub fraction: f64,
    /// Where land came from.
    pub from: String,
}

fn layer_reports(layout: &Layout, baro: Option<&Pair>) -> Vec<LayerReport> {
    let p = &layout.pair;
    let r = |name: &str, detail: String| LayerReport {
        name: name.into(),
        detail,
    };
    let avg = match baro {
        Some(b) => format!("{}/{}, the model's barotropic velocity", b.u, b.v),
        None => match &layout.vertical {
            Vertical::Single => format!("{}/{} (one level)", p.u, p.v),
            _ => format!(
                "the mean over the levels of {}/{} (no barotropic velocity in the file)",
                p.u, p.v
            ),
        },
    };
    match &layout.vertical {
        Vertical::Single => vec![
            r("surface", format!("{}/{} (no level dimension)", p.u, p.v)),
            r("depth-average", avg),
        ],
        Vertical::Depth(d) => {
            let k = d
                .iter()
                .enumerate()
                .fold((0, f64::INFINITY), |a, (i, &x)| if x < a.1 { (i, x) } else { a })
                .0;
            let list: Vec<String> = d.iter().map(|x| format!("{x:.3}")).collect();
            vec![
                r("surface", format!("level {k} at {:.3} m", d[k])),
                r("depth-average", avg),
                r(
                    "depth:<m>",
                    format!("the nearest of the levels at {} m", list.join(", ")),
                ),
            ]
        }
        Vertical::Sigma { s, h, .. } => {
            let top = s.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let mut out = vec![
                r("surface", format!("the topmost sigma level, s = {top:.4}")),
                r("depth-average", avg),
            ];
            if h.is_some() {
                out.push(r(
                    "depth:<m>",
                    format!(
                        "per node, the nearest of {} sigma levels (depths from the bathymetry)",
                        s.len()
                    ),
                ));
            }
            out
        }
        Vertical::Index(n) => vec![
            r("surface", format!("level 0 of {n} (no level coordinate)")),
            r("depth-average", avg),
        ],
    }
}

impl OceanFile {
    /// Describes the file, reading its coordinates and one surface slice for the land fraction.
    pub fn inspect(&self) -> Result<Inspection, OceanError> {
        self.inspect_with(None, None)
    }

    /// As [`OceanFile::inspect`], with the velocity variables named by the user.
    pub fn inspect_with(&self, u: Option<&str>, v: Option<&str>) -> Result<Inspection, OceanError> {
        let layout = self.layout_for(Layer::Surface, u, v)?;
        let baro = if u.is_some() {
            None
        } else {
            self.candidates
                .iter()
                .find(|p| p.barotropic && **p != layout.pair)
                .cloned()
        };
        let (j0, j1, i0, i1) = layout.valid_nodes();
        let g = &layout.grid;
        let (mut lo0, mut lo1, mut la0, mut la1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
        let mut prev = g.lon.first().copied().unwrap_or(0.0);
        for j in j0..=j1 {
            for i in i0..=i1 {
                let (lo, la) = match g.kind {
                    GridKind::Rectilinear => {
                        prev = unwrap_lon(g.lon[i], prev);
                        (prev, g.lat[j])
                    }
                    _ => (g.lon[j * g.nx + i], g.lat[j * g.nx + i]),
                };
                (lo0, lo1, la0, la1) = (lo0.min(lo), lo1.max(lo), la0.min(la), la1.max(la));
            }
        }
        let norm = |x: f64| {
            let y = unwrap_lon(x, 0.0);
            if y >= 180.0 { y - 360.0 } else { y }
        };
        let grid = GridReport {
            kind: g.kind,
            ny: j1 + 1 - j0,
            nx: i1 + 1 - i0,
            lon_variable: g.lon_name.clone(),
            lat_variable: g.lat_name.clone(),
            lon_min_deg: norm(lo0),
            lon_max_deg: norm(lo1),
            lat_min_deg: la0,
            lat_max_deg: la1,
        };
        let ts = &layout.times_unix_s;
        let step = match ts.len() {
            0 | 1 => None,
            _ => {
                let d: Vec<f64> = ts.windows(2).map(|w| w[1] - w[0]).collect();
                let (a, b) = d
                    .iter()
                    .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
                Some(if b - a <= 1e-6 * b.max(1.0) {
                    iso8601_duration(a)
                } else {
                    format!("irregular ({} to {})", iso8601_duration(a), iso8601_duration(b))
                })
            }
        };
        let times = TimesReport {
            count: ts.len(),
            first: ts.first().map(|&t| iso8601(t)),
            last: ts.last().map(|&t| iso8601(t)),
            step,
            first_unix_s: ts.first().copied(),
            last_unix_s: ts.last().copied(),
            units: layout.time_units.clone(),
            calendar: layout.calendar.clone(),
            steady: ts.len() <= 1,
        };
        let layers = layer_reports(&layout, baro.as_ref());
        let field = self.load(&LoadOptions {
            layer: Layer::Surface,
            u: u.map(String::from),
            v: v.map(String::from),
            region: None,
            time_window_unix_s: ts.first().map(|&t| (t, t)),
        })?;
        let from = match &layout.mask {
            Some(m) => format!("{} and missing values of {}/{}", m.why, layout.pair.u, layout.pair.v),
            None => format!("fill values and NaN of {}/{}", layout.pair.u, layout.pair.v),
        };
        Ok(Inspection {
            format: self.format_name().into(),
            velocity: layout.pair.clone(),
            barotropic: baro,
            candidates: self.candidates.clone(),
            grid,
            times,
            layers,
            land: LandReport {
                fraction: field.land_fraction(),
                from,
            },
            warnings: field.warnings,
            notes: field.notes,
        })
    }
}
