//! Model flows `F_M(p, t)`: each gives its value and its analytic spatial
//! Jacobian, which the linearized error (docs/model.md §3) needs.
//!
//! [`ModelFlow`] is the scenario file's form (serde); [`ModelFlowField`] is the
//! validated, ready-to-evaluate form the integrators call.

use crate::base::error::ScenarioError;
use crate::base::geom::{Mat2, Vec2};
use crate::base::validate::{MAX_AMPLITUDE_GRADIENT_PER_M, MAX_FLOW_SPEED_M_S, check_finite_vec, check_velocity};
use crate::flows::tide::{Constituent, HarmonicSeries};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::Arc;

/// A model flow as written in a scenario file (`"kind"` selects the variant).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ModelFlow {
    /// Uniform and steady flow.
    Constant {
        /// Flow velocity `[east, north]`, m/s.
        velocity: [f64; 2],
    },
    /// `mean + (1 + g·p) Σ_k R(θ_k)[a_k cos(ω_k t − φ_k), b_k sin(ω_k t − φ_k)]`.
    Tidal {
        /// Mean flow, m/s.
        mean: [f64; 2],
        /// Relative amplitude gradient `g`, 1/m.
        #[serde(default)]
        amplitude_gradient_per_m: [f64; 2],
        /// Tidal constituents (ellipses).
        constituents: Vec<Constituent>,
    },
    /// Regular grid, bilinear in space and linear in time.
    Gridded(GriddedFlow),
    /// An ocean-model NetCDF file, projected onto the local frame by whoever
    /// loads it (see [`crate::scenario::resources`]) into a gridded flow with land.
    Netcdf(NetcdfSource),
}

/// What a gridded flow does at positions outside its grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OutsidePolicy {
    /// The simulation stops with an error naming the time and position.
    #[default]
    Error,
    /// The value at the nearest grid edge is used (its Jacobian is zero there);
    /// the samples are flagged `outside_domain`.
    Clamp,
}

/// A regular-grid model flow: axes in metres and seconds, velocities indexed
/// `[time][y][x]` in m/s.
///
/// JSON layout:
/// `{"kind": "gridded", "x_m": [..], "y_m": [..], "t_s": [..], "u": [[[..]]], "v": [[[..]]], "outside": "error"}`.
/// The time axis must cover the run; a single time slice means a steady flow.
///
/// An optional `"land": [[false, true, …], …]` (`[y][x]`) marks land nodes:
/// their velocity is taken as zero (whatever the grid holds there), so the
/// interpolant next to a coast stays finite and decays to no flow at the
/// land node; [`GriddedFlow::is_land`] tells where land is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GriddedFlow {
    /// East grid coordinates, strictly increasing, m.
    pub x_m: Vec<f64>,
    /// North grid coordinates, strictly increasing, m.
    pub y_m: Vec<f64>,
    /// Slice times from the start of the run, strictly increasing, s.
    pub t_s: Vec<f64>,
    /// East velocity `u[t][y][x]`, m/s.
    pub u: Vec<Vec<Vec<f64>>>,
    /// North velocity `v[t][y][x]`, m/s.
    pub v: Vec<Vec<Vec<f64>>>,
    /// What happens outside the grid.
    #[serde(default)]
    pub outside: OutsidePolicy,
    /// Land nodes `land[y][x]` (absent: no land).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub land: Option<Vec<Vec<bool>>>,
}

impl GriddedFlow {
    /// Reads the CSV layout: a header `t_s,x_m,y_m,u,v` and one row per grid
    /// node and time (any order); the node set must be a full regular grid.
    pub fn from_csv(text: &str, source_name: &str) -> Result<Self, crate::EngineError> {
        let err = |line: usize, message: String| crate::EngineError::Input {
            source_name: source_name.to_string(),
            line,
            message,
        };
        let rows =
            crate::base::table::read_numeric(text, source_name, &["t_s", "x_m", "y_m", "u", "v"], "t_s,x_m,y_m,u,v")?;
        let axis = |j: usize| {
            let mut a: Vec<f64> = rows.iter().map(|r| r.1[j]).collect();
            a.sort_by(f64::total_cmp);
            a.dedup();
            a
        };
        let (ts, xs, ys) = (axis(0), axis(1), axis(2));
        let n = ts.len() * xs.len() * ys.len();
        if n != rows.len() {
            return Err(err(
                0,
                format!(
                    "{} rows do not form a full grid of {} times × {} y × {} x = {n} nodes",
                    rows.len(),
                    ts.len(),
                    ys.len(),
                    xs.len()
                ),
            ));
        }
        let mut u = vec![vec![vec![f64::NAN; xs.len()]; ys.len()]; ts.len()];
        let mut v = u.clone();
        let find = |a: &[f64], x: f64| a.binary_search_by(|p| p.total_cmp(&x)).unwrap_or(0);
        for (line, r) in &rows {
            let (it, ix, iy) = (find(&ts, r[0]), find(&xs, r[1]), find(&ys, r[2]));
            if !u[it][iy][ix].is_nan() {
                return Err(err(
                    *line,
                    format!("duplicate node t_s={}, x_m={}, y_m={}", r[0], r[1], r[2]),
                ));
            }
            u[it][iy][ix] = r[3];
            v[it][iy][ix] = r[4];
        }
        Ok(Self {
            x_m: xs,
            y_m: ys,
            t_s: ts,
            u,
            v,
            outside: OutsidePolicy::Error,
            land: None,
        })
    }

    /// Checks the grid for a run of `duration_s`; `field` is its JSON path.
    fn validate(&self, field: &str, duration_s: f64) -> Result<(), ScenarioError> {
        self.check_axes(field)?;
        self.check_cover(field, duration_s)?;
        self.check_data(field)
    }

    /// The axes: at least two nodes in x and y, a time, finite and strictly increasing.
    fn check_axes(&self, field: &str) -> Result<(), ScenarioError> {
        for (name, axis) in [("x_m", &self.x_m), ("y_m", &self.y_m)] {
            if axis.len() < 2 {
                return Err(ScenarioError::invalid(
                    format!("{field}.{name}"),
                    "needs at least 2 grid coordinates",
                ));
            }
        }
        if self.t_s.is_empty() {
            return Err(ScenarioError::invalid(
                format!("{field}.t_s"),
                "needs at least 1 time slice",
            ));
        }
        for (name, axis) in [("x_m", &self.x_m), ("y_m", &self.y_m), ("t_s", &self.t_s)] {
            if axis.iter().any(|v| !v.is_finite()) || axis.windows(2).any(|w| w[1] <= w[0]) {
                return Err(ScenarioError::invalid(
                    format!("{field}.{name}"),
                    "must be finite and strictly increasing",
                ));
            }
        }
        Ok(())
    }

    /// The times cover the run (a steady grid, one time, covers any).
    fn check_cover(&self, field: &str, duration_s: f64) -> Result<(), ScenarioError> {
        if self.t_s.len() > 1 && (self.t_s[0] > 0.0 || *self.t_s.last().unwrap_or(&0.0) < duration_s) {
            return Err(ScenarioError::invalid(
                format!("{field}.t_s"),
                format!(
                    "must cover the run [0, {duration_s}] s, got [{}, {}] s",
                    self.t_s[0],
                    self.t_s[self.t_s.len() - 1]
                ),
            ));
        }
        Ok(())
    }

    /// The velocities and the land mask have the axes' shape; every velocity is finite and in range.
    fn check_data(&self, field: &str) -> Result<(), ScenarioError> {
        let (nt, ny, nx) = (self.t_s.len(), self.y_m.len(), self.x_m.len());
        for (name, data) in [("u", &self.u), ("v", &self.v)] {
            if data.len() != nt {
                return Err(ScenarioError::invalid(
                    format!("{field}.{name}"),
                    format!("needs {nt} time slices (one per t_s), got {}", data.len()),
                ));
            }
            for (it, slice) in data.iter().enumerate() {
                if slice.len() != ny {
                    return Err(ScenarioError::invalid(
                        format!("{field}.{name}[{it}]"),
                        format!("needs {ny} rows (one per y_m), got {}", slice.len()),
                    ));
                }
                for (iy, row) in slice.iter().enumerate() {
                    if row.len() != nx {
                        return Err(ScenarioError::invalid(
                            format!("{field}.{name}[{it}][{iy}]"),
                            format!("needs {nx} values (one per x_m), got {}", row.len()),
                        ));
                    }
                    if let Some(ix) = row.iter().position(|v| !v.is_finite() || v.abs() > MAX_FLOW_SPEED_M_S) {
                        return Err(ScenarioError::invalid(
                            format!("{field}.{name}[{it}][{iy}][{ix}]"),
                            "must be a finite velocity in [-10, 10] m/s",
                        ));
                    }
                }
            }
        }
        if let Some(land) = &self.land {
            if land.len() != ny {
                return Err(ScenarioError::invalid(
                    format!("{field}.land"),
                    format!("needs {ny} rows (one per y_m), got {}", land.len()),
                ));
            }
            if let Some(iy) = land.iter().position(|row| row.len() != nx) {
                return Err(ScenarioError::invalid(
                    format!("{field}.land[{iy}]"),
                    format!("needs {nx} values (one per x_m), got {}", land[iy].len()),
                ));
            }
        }
        Ok(())
    }

    /// The grid with zero velocity at its land nodes (the documented meaning of land).
    fn with_land_zeroed(&self) -> Self {
        self.clone().into_land_zeroed()
    }

    /// As [`GriddedFlow::with_land_zeroed`], in place.
    fn into_land_zeroed(self) -> Self {
        let mut g = self;
        if let Some(land) = g.land.take() {
            for data in [&mut g.u, &mut g.v] {
                for slice in data.iter_mut() {
                    for (row, land_row) in slice.iter_mut().zip(&land) {
                        for (value, &is_land) in row.iter_mut().zip(land_row) {
                            if is_land {
                                *value = 0.0;
                            }
                        }
                    }
                }
            }
            g.land = Some(land);
        }
        g
    }

    /// True when the grid node nearest `p` (per axis, clamped to the grid) is
    /// land: the coast lies halfway between a land node and a water node.
    pub fn is_land(&self, p: Vec2) -> bool {
        let Some(land) = &self.land else { return false };
        let nearest = |axis: &[f64], x: f64| {
            let (i, w, _) = locate(axis, x);
            if w > 0.5 { i + 1 } else { i }
        };
        let (ix, iy) = (nearest(&self.x_m, p.x), nearest(&self.y_m, p.y));
        land.get(iy).and_then(|row| row.get(ix)).copied().unwrap_or(false)
    }
}

/// A model-flow value and its spatial Jacobian at one place and time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlowSample {
    /// `F_M(p, t)`, m/s.
    pub velocity: Vec2,
    /// `∂F_M/∂p`, 1/s.
    pub jacobian: Mat2,
    /// The position was outside a gridded flow's domain (value clamped).
    pub outside_domain: bool,
}

/// Validated model flow, ready to evaluate.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelFlowField {
    /// Uniform and steady.
    Constant(Vec2),
    /// Mean plus harmonic terms scaled by `1 + g·p`.
    Tidal {
        /// Mean, m/s.
        mean: Vec2,
        /// Relative amplitude gradient, 1/m.
        gradient_per_m: Vec2,
        /// The tidal terms.
        series: HarmonicSeries,
    },
    /// Gridded, bilinear × linear, with zero velocity at its land nodes
    /// (shared: a model file's grid is not copied for each scenario prepared on it).
    Gridded(Arc<GriddedFlow>),
}

impl ModelFlow {
    /// Validates the flow for a run of `duration_s`; `field` is its JSON path.
    /// A NetCDF flow is refused: its file must be loaded ([`ModelFlow::field_with`]).
    pub fn field(&self, field: &str, duration_s: f64) -> Result<ModelFlowField, ScenarioError> {
        self.field_with(field, duration_s, Some(&FlowGrids::new()))
    }

    /// As [`ModelFlow::field`], with the grids loaded for NetCDF sources. With
    /// `None`, a NetCDF source is only checked for what needs no file and
    /// stands in as a zero flow (for validating a scenario file before its
    /// files are read).
    pub fn field_with(
        &self,
        field: &str,
        duration_s: f64,
        grids: Option<&FlowGrids>,
    ) -> Result<ModelFlowField, ScenarioError> {
        match self {
            Self::Constant { velocity } => {
                let v = check_velocity(*velocity, MAX_FLOW_SPEED_M_S, &format!("{field}.velocity"), "speed")?;
                Ok(ModelFlowField::Constant(v))
            }
            Self::Tidal {
                mean,
                amplitude_gradient_per_m,
                constituents,
            } => {
                let mean = check_velocity(*mean, MAX_FLOW_SPEED_M_S, &format!("{field}.mean"), "speed")?;
                let g = check_finite_vec(*amplitude_gradient_per_m, &format!("{field}.amplitude_gradient_per_m"))?;
                if g.norm() > MAX_AMPLITUDE_GRADIENT_PER_M {
                    return Err(ScenarioError::invalid(
                        format!("{field}.amplitude_gradient_per_m"),
                        format!(
                            "|g| must be at most 1e-3 per m (1 per km: amplitude doubling within 1 km), got {:.3e} per m",
                            g.norm()
                        ),
                    ));
                }
                let series = HarmonicSeries::from_constituents(constituents, &format!("{field}.constituents"))?;
                Ok(ModelFlowField::Tidal {
                    mean,
                    gradient_per_m: g,
                    series,
                })
            }
            Self::Gridded(g) => {
                g.validate(field, duration_s)?;
                Ok(ModelFlowField::Gridded(Arc::new(g.with_land_zeroed())))
            }
            Self::Netcdf(source) => {
                source.check(field)?;
                let Some(grids) = grids else {
                    return Ok(ModelFlowField::Constant(Vec2::zeros()));
                };
                grids.checked(source, field, duration_s).map(ModelFlowField::Gridded)
            }
        }
    }
}

impl ModelFlowField {
    /// `F_M(p, t)` and its Jacobian.
    pub fn sample(&self, p: Vec2, t_s: f64) -> FlowSample {
        match self {
            Self::Constant(v) => FlowSample {
                velocity: *v,
                jacobian: Mat2::zeros(),
                outside_domain: false,
            },
            Self::Tidal {
                mean,
                gradient_per_m,
                series,
            } => {
                let h = series.value(t_s);
                let scale = 1.0 + gradient_per_m.dot(&p);
                FlowSample {
                    velocity: mean + h * scale,
                    jacobian: h * gradient_per_m.transpose(),
                    outside_domain: false,
                }
            }
            Self::Gridded(g) => g.sample(p, t_s),
        }
    }

    /// `F_M(p, t)` alone.
    pub fn velocity(&self, p: Vec2, t_s: f64) -> Vec2 {
        match self {
            Self::Constant(v) => *v,
            Self::Tidal {
                mean,
                gradient_per_m,
                series,
            } => mean + series.value(t_s) * (1.0 + gradient_per_m.dot(&p)),
            Self::Gridded(g) => g.velocity(p, t_s),
        }
    }

    /// True for a uniform, steady flow (the closed form's condition).
    pub fn as_constant(&self) -> Option<Vec2> {
        match self {
            Self::Constant(v) => Some(*v),
            _ => None,
        }
    }

    /// `F_M(p, t)` where the model has a value: not on a gridded flow's land,
    /// outside its grid or outside its times (where [`Self::velocity`] holds
    /// the edge value); the analytic kinds have one everywhere.
    pub fn velocity_where_known(&self, p: Vec2, t_s: f64) -> Result<Vec2, &'static str> {
        if let Self::Gridded(g) = self {
            if g.is_land(p) {
                return Err("on the model's land");
            }
            if let (Some(first), Some(last)) = (g.t_s.first(), g.t_s.last())
                && g.t_s.len() > 1
                && !(*first..=*last).contains(&t_s)
            {
                return Err("outside the model's times");
            }
            let sample = g.sample(p, t_s);
            if sample.outside_domain {
                return Err("outside the model's grid");
            }
            return Ok(sample.velocity);
        }
        Ok(self.velocity(p, t_s))
    }

    /// True where a gridded flow marks land ([`GriddedFlow::is_land`]); never for the analytic kinds.
    pub fn is_land(&self, p: Vec2) -> bool {
        match self {
            Self::Gridded(g) => g.is_land(p),
            _ => false,
        }
    }
}

/// Index `i` and fraction `w` of `x` in a strictly increasing axis, clamped;
/// the bool is true when `x` was outside.
///
/// Model grids are nearly always evenly spaced: the index is first guessed
/// from the first spacing and kept when `axis[i] ≤ x < axis[i + 1]` (one
/// division instead of a bisection: on a model file this was the
/// simulation's hottest call); otherwise it is bisected. Both give the same
/// `i`: the last node at or below `x`.
#[inline]
pub(crate) fn locate(axis: &[f64], x: f64) -> (usize, f64, bool) {
    let n = axis.len();
    if n == 1 {
        return (0, 0.0, false);
    }
    if x < axis[0] {
        return (0, 0.0, true);
    }
    if x > axis[n - 1] {
        return (n - 2, 1.0, true);
    }
    let guess = ((x - axis[0]) / (axis[1] - axis[0])) as usize;
    let i = match guess.min(n - 2) {
        g if axis[g] <= x && (x < axis[g + 1] || g == n - 2) => g,
        _ => axis.partition_point(|&a| a <= x).clamp(1, n - 1) - 1,
    };
    (i, (x - axis[i]) / (axis[i + 1] - axis[i]), false)
}

impl GriddedFlow {
    /// The bilinear-in-space, linear-in-time value alone ([`Self::sample`]'s velocity).
    pub fn velocity(&self, p: Vec2, t_s: f64) -> Vec2 {
        let (ix, wx, _) = locate(&self.x_m, p.x);
        let (iy, wy, _) = locate(&self.y_m, p.y);
        let (it, wt, _) = locate(&self.t_s, t_s);
        let slices: &[(usize, f64)] = if self.t_s.len() == 1 {
            &[(0, 1.0)]
        } else {
            &[(it, 1.0 - wt), (it + 1, wt)]
        };
        let mut vel = Vec2::zeros();
        for &(k, wk) in slices {
            for (comp, data) in [(0, &self.u), (1, &self.v)] {
                let (r0, r1) = (&data[k][iy], &data[k][iy + 1]);
                let (f00, f10, f01, f11) = (r0[ix], r0[ix + 1], r1[ix], r1[ix + 1]);
                vel[comp] += wk
                    * (f00 * (1.0 - wx) * (1.0 - wy) + f10 * wx * (1.0 - wy) + f01 * (1.0 - wx) * wy + f11 * wx * wy);
            }
        }
        vel
    }

    /// Bilinear-in-space, linear-in-time value and the Jacobian of the bilinear interpolant.
    pub fn sample(&self, p: Vec2, t_s: f64) -> FlowSample {
        let (ix, wx, ox) = locate(&self.x_m, p.x);
        let (iy, wy, oy) = locate(&self.y_m, p.y);
        let (it, wt, _) = locate(&self.t_s, t_s);
        let dx = self.x_m[ix + 1] - self.x_m[ix];
        let dy = self.y_m[iy + 1] - self.y_m[iy];
        let mut vel = Vec2::zeros();
        let mut jac = Mat2::zeros();
        let slices: &[(usize, f64)] = if self.t_s.len() == 1 {
            &[(0, 1.0)]
        } else {
            &[(it, 1.0 - wt), (it + 1, wt)]
        };
        for &(k, wk) in slices {
            for (comp, data) in [(0, &self.u), (1, &self.v)] {
                let (r0, r1) = (&data[k][iy], &data[k][iy + 1]);
                let (f00, f10, f01, f11) = (r0[ix], r0[ix + 1], r1[ix], r1[ix + 1]);
                let val = f00 * (1.0 - wx) * (1.0 - wy) + f10 * wx * (1.0 - wy) + f01 * (1.0 - wx) * wy + f11 * wx * wy;
                let dfdx = ((f10 - f00) * (1.0 - wy) + (f11 - f01) * wy) / dx;
                let dfdy = ((f01 - f00) * (1.0 - wx) + (f11 - f10) * wx) / dy;
                vel[comp] += wk * val;
                jac[(comp, 0)] += wk * if ox { 0.0 } else { dfdx };
                jac[(comp, 1)] += wk * if oy { 0.0 } else { dfdy };
            }
        }
        FlowSample {
            velocity: vel,
            jacobian: jac,
            outside_domain: ox || oy,
        }
    }
}

/// The tidal flow of the given parts (a convenience for presets and tests).
pub fn tidal(mean: [f64; 2], gradient_per_m: [f64; 2], constituents: Vec<Constituent>) -> ModelFlow {
    ModelFlow::Tidal {
        mean,
        amplitude_gradient_per_m: gradient_per_m,
        constituents,
    }
}

/// A uniform, steady model flow of `v` m/s.
pub fn constant(v: [f64; 2]) -> ModelFlow {
    ModelFlow::Constant { velocity: v }
}

fn default_layer() -> String {
    "surface".into()
}

/// A reference to an ocean-model NetCDF file, as written in a scenario
/// (`{"kind": "netcdf", "path": "…", "layer": "surface", "u": "…", "v": "…", "start_time": "…"}`).
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NetcdfSource {
    /// The file, relative to the scenario file (or a name the app resolves).
    pub path: String,
    /// `surface`, `depth-average` or `depth:<m>`.
    #[serde(default = "default_layer")]
    pub layer: String,
    /// The eastward (or grid x) velocity variable; absent: found in the file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub u: Option<String>,
    /// The northward (or grid y) velocity variable; absent: found in the file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub v: Option<String>,
    /// The file time that is t = 0 of the run, ISO 8601 (`2026-12-01T06:00:00Z`); absent: the file's first time.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_time: Option<String>,
    /// What happens when a vehicle leaves the loaded grid.
    #[serde(default, skip_serializing_if = "is_default_outside")]
    pub outside: OutsidePolicy,
}

fn is_default_outside(o: &OutsidePolicy) -> bool {
    *o == OutsidePolicy::default()
}

impl NetcdfSource {
    /// The checks that need no file: a path, a layer of the allowed forms, u and v together.
    pub fn check(&self, field: &str) -> Result<(), ScenarioError> {
        if self.path.trim().is_empty() {
            return Err(ScenarioError::invalid(
                format!("{field}.path"),
                "must name a NetCDF file",
            ));
        }
        let layer_ok = match self.layer.as_str() {
            "surface" | "depth-average" => true,
            l => l
                .strip_prefix("depth:")
                .and_then(|d| d.trim().parse::<f64>().ok())
                .is_some_and(|d| d.is_finite() && (0.0..=11_000.0).contains(&d)),
        };
        if !layer_ok {
            return Err(ScenarioError::invalid(
                format!("{field}.layer"),
                format!(
                    "must be surface, depth-average or depth:<m> with <m> in [0, 11000], got {:?}",
                    self.layer
                ),
            ));
        }
        if self.u.is_some() != self.v.is_some() {
            let missing = if self.u.is_none() { "u" } else { "v" };
            return Err(ScenarioError::invalid(
                format!("{field}.{missing}"),
                "u and v name the velocity variables together: give both or neither",
            ));
        }
        Ok(())
    }
}

/// The projected grid of each NetCDF source a scenario names, keyed by the
/// source as written (what [`crate::scenario::resources::Resources`] holds).
/// A grid is kept with zero velocity at its land nodes and checked once when
/// it is inserted, so a scenario prepared on it shares it (an `Arc`) and only
/// its times are checked against the run: preparing the scenario again after
/// a drag neither copies nor re-reads the grid.
#[derive(Debug, Clone, Default)]
pub struct FlowGrids(BTreeMap<NetcdfSource, KeptGrid>);

/// A grid as [`FlowGrids`] keeps it.
#[derive(Debug, Clone)]
struct KeptGrid {
    /// The grid, land nodes zeroed.
    grid: Arc<GriddedFlow>,
    /// Whether its axes and data passed the checks that do not depend on the run.
    well_formed: bool,
}

impl FlowGrids {
    /// No grids.
    pub fn new() -> Self {
        Self::default()
    }

    /// Keeps `grid` for `source` (its land nodes zeroed, its shape checked once).
    pub fn insert(&mut self, source: NetcdfSource, grid: GriddedFlow) {
        let well_formed = grid.check_axes("").is_ok() && grid.check_data("").is_ok();
        let grid = Arc::new(grid.into_land_zeroed());
        self.0.insert(source, KeptGrid { grid, well_formed });
    }

    /// The grid kept for `source`.
    pub fn get(&self, source: &NetcdfSource) -> Option<&Arc<GriddedFlow>> {
        self.0.get(source).map(|k| &k.grid)
    }

    /// Whether a grid is kept for `source`.
    pub fn contains_key(&self, source: &NetcdfSource) -> bool {
        self.0.contains_key(source)
    }

    /// The grids, by source.
    pub fn values(&self) -> impl Iterator<Item = &Arc<GriddedFlow>> {
        self.0.values().map(|k| &k.grid)
    }

    /// The grids, by source, taken.
    pub fn into_values(self) -> impl Iterator<Item = Arc<GriddedFlow>> {
        self.0.into_values().map(|k| k.grid)
    }

    /// How many grids are kept.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Whether no grid is kept.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The grid of `source` checked for a run of `duration_s` (the refusal
    /// names `field`, as for an inline grid): shared, not copied.
    fn checked(&self, source: &NetcdfSource, field: &str, duration_s: f64) -> Result<Arc<GriddedFlow>, ScenarioError> {
        let kept = self.0.get(source).ok_or_else(|| not_loaded(source, field))?;
        if kept.well_formed {
            kept.grid.check_cover(field, duration_s)?;
        } else {
            kept.grid.validate(field, duration_s)?;
        }
        Ok(Arc::clone(&kept.grid))
    }
}

/// The grid of `source` in `grids`, or the refusal naming `field` when it was not loaded.
pub fn grid<'a>(grids: &'a FlowGrids, source: &NetcdfSource, field: &str) -> Result<&'a GriddedFlow, ScenarioError> {
    grids.get(source).map(|g| &**g).ok_or_else(|| not_loaded(source, field))
}

fn not_loaded(source: &NetcdfSource, field: &str) -> ScenarioError {
    ScenarioError::invalid(
        field,
        format!(
            "the NetCDF file {:?} must be loaded first (the CLI and the app read it and pass its grid to the engine)",
            source.path
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::locate;
    use rand::{Rng as _, SeedableRng as _};

    /// `locate` by bisection alone: the last node at or below `x`, clamped.
    fn bisected(axis: &[f64], x: f64) -> (usize, f64, bool) {
        let n = axis.len();
        if x < axis[0] {
            return (0, 0.0, true);
        }
        if x > axis[n - 1] {
            return (n - 2, 1.0, true);
        }
        let i = axis.partition_point(|&a| a <= x).clamp(1, n - 1) - 1;
        (i, (x - axis[i]) / (axis[i + 1] - axis[i]), false)
    }

    #[test]
    fn the_guessed_index_is_the_bisected_one_on_even_and_uneven_axes() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
        let even: Vec<f64> = (0..361).map(|i| -20_000.0 + 1_000.0 * i as f64).collect();
        // Degrees through f32 and projected: evenly spaced to within rounding.
        let rounded: Vec<f64> = (0..260)
            .map(|i| f64::from((-79.9 + 0.01 * i as f64) as f32) * 92_600.0)
            .collect();
        let mut uneven = vec![0.0];
        for _ in 0..50 {
            let last = *uneven.last().unwrap();
            uneven.push(last + rng.random_range(10.0..5000.0));
        }
        for axis in [even, rounded, uneven, vec![0.0, 3600.0]] {
            let (lo, hi) = (axis[0], axis[axis.len() - 1]);
            let mut xs: Vec<f64> = (0..20_000).map(|_| rng.random_range(lo - 100.0..hi + 100.0)).collect();
            xs.extend_from_slice(&axis);
            for x in xs {
                assert_eq!(locate(&axis, x), bisected(&axis, x), "x = {x}");
            }
        }
    }
}
