//! `clpt._clpt`: the native module of the `clpt` Python package
//! (`python/clpt`). Every number comes from the same engine, readers and
//! command functions as the `clpt` CLI; this layer only converts: scenario
//! JSON in, numpy arrays and JSON text out, errors as the package's
//! exceptions (`clpt.errors`). The GIL is released while the engine runs
//! (a model given as Python arrays takes it back for each read).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use clpt_engine::studies::predictability::{Map, MapSpec, Metric, Vary};
use clpt_engine::{Resources, Scenario, ScenarioError};
use clpt_ocean::{ArrayDataset, ArrayReader, ArrayVariable, AttrValue, Layer, OceanFile, Opened, StoredType};
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// An exception of `clpt.errors` (`ClptError`, `ScenarioError`) with its arguments.
fn raise<'py>(py: Python<'py>, class: &str, args: impl pyo3::call::PyCallArgs<'py>) -> PyErr {
    let made = py
        .import("clpt.errors")
        .and_then(|m| m.getattr(class))
        .and_then(|c| c.call1(args));
    match made {
        Ok(e) => PyErr::from_value(e),
        Err(e) => e,
    }
}

/// A `clpt.errors.ClptError` (a `ValueError`) with a one-line message.
fn clpt_err(message: impl Into<String>) -> PyErr {
    let message = message.into();
    Python::attach(|py| raise(py, "ClptError", (message,)))
}

/// A `clpt.errors.ScenarioError` naming the field at fault.
fn scenario_err(e: &ScenarioError) -> PyErr {
    Python::attach(|py| raise(py, "ScenarioError", (e.to_string(), e.field().to_string())))
}

/// A scenario from JSON text, refused with the field named.
fn parse(text: &str) -> PyResult<Scenario> {
    Scenario::from_json(text).map_err(|e| scenario_err(&e))
}

/// Checks scenario JSON and returns it in canonical form (pretty JSON).
#[pyfunction]
fn check_scenario(text: &str) -> PyResult<String> {
    Ok(parse(text)?.to_json_pretty())
}

/// A built-in scenario as JSON.
#[pyfunction]
fn preset(name: &str) -> PyResult<String> {
    let id = clpt_engine::presets::PresetId::from_name(name).map_err(|e| clpt_err(e.to_string()))?;
    Ok(id.scenario().to_json_pretty())
}

/// The built-in scenarios: (name, title, duration in hours).
#[pyfunction]
fn presets() -> Vec<(String, String, f64)> {
    clpt_engine::presets::all()
        .into_iter()
        .map(|(name, s)| {
            let title = s.name.clone().unwrap_or_else(|| name.to_string());
            (name.to_string(), title, s.duration_s / 3600.0)
        })
        .collect()
}

/// Values a model given as arrays reads through a Python callable
/// `read(name, start, count) -> numpy float64 array` (row-major, stored values).
struct PyReader(Py<PyAny>);

impl ArrayReader for PyReader {
    fn read(&self, name: &str, start: &[u64], count: &[u64]) -> Result<Vec<f64>, String> {
        Python::attach(|py| {
            let out = self
                .0
                .call1(py, (name, start.to_vec(), count.to_vec()))
                .map_err(|e| e.to_string())?;
            let arr: PyReadonlyArray1<'_, f64> = out
                .extract(py)
                .map_err(|_| "the reader must return a 1-D float64 array".to_string())?;
            Ok(arr.as_array().to_vec())
        })
    }
}

/// An ocean model: a NetCDF file, or arrays (an xarray Dataset, see
/// `clpt.ModelFlow.from_xarray`) read with the same rules.
#[pyclass(frozen, module = "clpt._clpt")]
struct OceanModel {
    file: Arc<OceanFile>,
    /// Where it came from, for messages.
    #[pyo3(get)]
    label: String,
}

/// One attribute as Python gives it: (name, value, dtype), dtype `"str"` for text.
type AttrIn<'py> = (String, Bound<'py, PyAny>, String);

/// One variable as Python gives it: (name, [(dimension, length)], dtype, attributes).
type VariableIn<'py> = (String, Vec<(String, u64)>, String, Vec<AttrIn<'py>>);

/// Two arrays of one length (east and north, or latitude and longitude).
type ArrayPair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

fn stored_type(dtype: &str, what: &str) -> PyResult<StoredType> {
    StoredType::from_numpy(dtype).ok_or_else(|| {
        clpt_err(format!(
            "{what}: dtype {dtype} is not read (int8 … uint64, float32, float64)"
        ))
    })
}

#[pymethods]
impl OceanModel {
    /// Opens a NetCDF-3 or NetCDF-4 file.
    #[staticmethod]
    fn from_file(py: Python<'_>, path: &str) -> PyResult<Self> {
        let bytes = std::fs::read(path).map_err(|e| clpt_err(format!("{path}: {e}")))?;
        let file = py
            .detach(|| OceanFile::from_bytes(&bytes))
            .map_err(|e| clpt_err(format!("{path}: {e}")))?;
        Ok(Self {
            file: Arc::new(file),
            label: path.to_string(),
        })
    }

    /// A model from its variables — (name, [(dimension, length)], dtype,
    /// [(attribute, value, dtype)]) — and a reader of their stored values.
    #[staticmethod]
    fn from_arrays(variables: Vec<VariableIn<'_>>, reader: Py<PyAny>, label: String) -> PyResult<Self> {
        let mut vars = Vec::with_capacity(variables.len());
        for (name, dims, dtype, attrs) in variables {
            let dtype = stored_type(&dtype, &format!("variable {name}"))?;
            let mut attributes = Vec::with_capacity(attrs.len());
            for (a, value, t) in attrs {
                let value = if t == "str" {
                    AttrValue::Text(value.extract::<String>()?)
                } else {
                    let st = stored_type(&t, &format!("variable {name}, attribute {a}"))?;
                    AttrValue::Numbers(value.extract::<Vec<f64>>()?, st)
                };
                attributes.push((a, value));
            }
            vars.push(ArrayVariable {
                name,
                dims,
                dtype,
                attributes,
            });
        }
        let ds = ArrayDataset {
            variables: vars,
            reader: Box::new(PyReader(reader)),
        };
        let file = OceanFile::from_arrays(ds).map_err(|e| clpt_err(format!("{label}: {e}")))?;
        Ok(Self {
            file: Arc::new(file),
            label,
        })
    }

    /// What the reader found (variables, grid, times, layers, land), as `clpt flow inspect --format json` prints it.
    #[pyo3(signature = (u=None, v=None))]
    fn inspect(&self, py: Python<'_>, u: Option<String>, v: Option<String>) -> PyResult<String> {
        let file = Arc::clone(&self.file);
        let info = py
            .detach(|| file.inspect_with(u.as_deref(), v.as_deref()))
            .map_err(|e| clpt_err(format!("{}: {e}", self.label)))?;
        serde_json::to_string(&info).map_err(|e| clpt_err(e.to_string()))
    }

    /// The velocity (east, north; m/s; NaN where none) at each point, as `clpt flow sample`.
    #[pyo3(signature = (t_unix_s, lat_deg, lon_deg, layer="surface", u=None, v=None))]
    #[allow(clippy::too_many_arguments)]
    fn sample<'py>(
        &self,
        py: Python<'py>,
        t_unix_s: PyReadonlyArray1<'py, f64>,
        lat_deg: PyReadonlyArray1<'py, f64>,
        lon_deg: PyReadonlyArray1<'py, f64>,
        layer: &str,
        u: Option<String>,
        v: Option<String>,
    ) -> PyResult<ArrayPair<'py>> {
        let layer: Layer = layer
            .parse()
            .map_err(|e: clpt_ocean::OceanError| clpt_err(e.to_string()))?;
        let (t, la, lo) = (t_unix_s.as_array(), lat_deg.as_array(), lon_deg.as_array());
        if t.len() != la.len() || t.len() != lo.len() {
            return Err(clpt_err(format!(
                "t_unix_s, lat_deg and lon_deg must have one length, got {}, {} and {}",
                t.len(),
                la.len(),
                lo.len()
            )));
        }
        if let Some(bad) = la.iter().find(|l| l.is_nan() || l.abs() > 90.0) {
            return Err(clpt_err(format!("lat_deg {bad} must be in [-90, 90]")));
        }
        let points: Vec<[f64; 3]> = (0..t.len()).map(|k| [t[k], la[k], lo[k]]).collect();
        let file = Arc::clone(&self.file);
        let vel = py
            .detach(|| clpt_cli::flow_cmd::sample_points(&file, &points, layer, u, v))
            .map_err(|e| clpt_err(format!("{}: {e}", self.label)))?;
        let east: Vec<f64> = vel.iter().map(|v| v.map_or(f64::NAN, |v| v.0)).collect();
        let north: Vec<f64> = vel.iter().map(|v| v.map_or(f64::NAN, |v| v.1)).collect();
        Ok((PyArray1::from_vec(py, east), PyArray1::from_vec(py, north)))
    }
}

/// The resources of a scenario: its NetCDF sources from `models` (by the
/// path written in the scenario) or else read from `base_dir`, and the land asset.
fn resources(
    s: &Scenario,
    models: &HashMap<String, Arc<OceanFile>>,
    base_dir: Option<&str>,
    land: Option<&str>,
) -> PyResult<Resources> {
    let base = PathBuf::from(base_dir.unwrap_or("."));
    let mut r = clpt_ocean::resolve_opened(s, &mut |p: &str| match models.get(p) {
        Some(m) => Ok(Opened::Open(m)),
        None => {
            let full = base.join(Path::new(p));
            std::fs::read(&full)
                .map(Opened::Bytes)
                .map_err(|e| format!("{}: {e} (or give it as models={{{p:?}: ModelFlow…}})", full.display()))
        }
    })
    .map_err(|e| scenario_err(&e))?;
    let with = clpt_cli::export_cmd::load_resources(land).map_err(clpt_err)?;
    r.land = with.land;
    Ok(r)
}

/// The models of a call: name → open model.
fn models_of(models: Option<HashMap<String, PyRef<'_, OceanModel>>>) -> HashMap<String, Arc<OceanFile>> {
    models
        .unwrap_or_default()
        .into_iter()
        .map(|(k, m)| (k, Arc::clone(&m.file)))
        .collect()
}

/// Simulates a scenario: (summary JSON, {column: array}) with the columns of
/// `clpt run` and, with an origin, latitude/longitude of the positions.
#[pyfunction]
#[pyo3(signature = (text, models=None, base_dir=None, land=None))]
fn simulate<'py>(
    py: Python<'py>,
    text: &str,
    models: Option<HashMap<String, PyRef<'py, OceanModel>>>,
    base_dir: Option<&str>,
    land: Option<&str>,
) -> PyResult<(String, Bound<'py, PyDict>)> {
    let s = parse(text)?;
    let models = models_of(models);
    let r = resources(&s, &models, base_dir, land)?;
    let run = py
        .detach(|| {
            let p = s.prepare_with(&r)?;
            clpt_engine::simulation::simulate::simulate_prepared(&p)
                .map_err(|e| ScenarioError::invalid("run", e.to_string()))
        })
        .map_err(|e| scenario_err(&e))?;
    let summary = clpt_engine::simulation::output::run_summary(&run).to_string();
    let cols = PyDict::new(py);
    let columns = clpt_engine::simulation::output::run_columns(&run);
    if let Some(origin) = s.origin {
        for pos in ["real", "virtual", "predicted", "fix"] {
            let find = |axis: &str| {
                columns
                    .iter()
                    .find(|(n, _)| *n == format!("{pos}_{axis}_m"))
                    .map(|c| &c.1)
            };
            if let (Some(x), Some(y)) = (find("x"), find("y")) {
                let (lat, lon): (Vec<f64>, Vec<f64>) = x
                    .iter()
                    .zip(y)
                    .map(|(&x, &y)| {
                        if x.is_finite() && y.is_finite() {
                            origin.lat_lon_from_local(clpt_engine::base::geom::Vec2::new(x, y))
                        } else {
                            (f64::NAN, f64::NAN)
                        }
                    })
                    .unzip();
                cols.set_item(format!("{pos}_lat_deg"), PyArray1::from_vec(py, lat))?;
                cols.set_item(format!("{pos}_lon_deg"), PyArray1::from_vec(py, lon))?;
            }
        }
    }
    for (name, values) in columns {
        cols.set_item(name, PyArray1::from_vec(py, values))?;
    }
    Ok((summary, cols))
}

/// The metric of a map from its name and options (the names of `clpt map --metric`).
fn metric(name: &str, at_h: Option<f64>, bias_std_m_s: f64, members: usize, seed: u64) -> PyResult<Metric> {
    let t_s = at_h.map(|h| h * 3600.0);
    let need = || clpt_err(format!("metric {name}: needs at_h, the time in hours"));
    Ok(match name {
        "error-at-arrival" => Metric::ErrorAtArrival,
        "error-at" => Metric::ErrorAt {
            t_s: t_s.ok_or_else(need)?,
        },
        "linear-2sigma" => Metric::Linear2Sigma { t_s, bias_std_m_s },
        "mc-p95" => Metric::MonteCarloP95 {
            t_s: t_s.ok_or_else(need)?,
            bias_std_m_s,
            members,
            seed,
        },
        _ => {
            return Err(clpt_err(format!(
                "metric: expected error-at-arrival, error-at, linear-2sigma or mc-p95, got {name:?}"
            )));
        }
    })
}

/// A predictability map's cells `first..end` (row order, south to north,
/// west to east; all cells by default): (values with NaN where a cell has
/// none, the metric's label). Cut into ranges it equals the whole map.
#[pyfunction]
#[pyo3(signature = (text, nx, ny, extent_m, metric_name="error-at-arrival", at_h=None, vary_goal=false,
    bias_std_m_s=0.02, members=200, seed=1, first=None, end=None, threads=None, models=None, base_dir=None, land=None))]
#[allow(clippy::too_many_arguments)]
fn predictability_map<'py>(
    py: Python<'py>,
    text: &str,
    nx: usize,
    ny: usize,
    extent_m: [f64; 4],
    metric_name: &str,
    at_h: Option<f64>,
    vary_goal: bool,
    bias_std_m_s: f64,
    members: usize,
    seed: u64,
    first: Option<usize>,
    end: Option<usize>,
    threads: Option<usize>,
    models: Option<HashMap<String, PyRef<'py, OceanModel>>>,
    base_dir: Option<&str>,
    land: Option<&str>,
) -> PyResult<(Bound<'py, PyArray1<f64>>, String)> {
    let s = parse(text)?;
    let spec = MapSpec {
        nx,
        ny,
        extent_m,
        vary: if vary_goal { Vary::Goal } else { Vary::Start },
        metric: metric(metric_name, at_h, bias_std_m_s, members, seed)?,
    };
    let models = models_of(models);
    let r = resources(&s, &models, base_dir, land)?;
    let threads = threads.unwrap_or(1);
    if !(1..=1024).contains(&threads) {
        return Err(clpt_err(format!("threads must be in [1, 1024], got {threads}")));
    }
    let values = py.detach(|| -> Result<Vec<Option<f64>>, String> {
        let mut map = Map::with_resources(&s, spec, r).map_err(|e| e.to_string())?;
        let cells = map.cells();
        let (first, end) = (first.unwrap_or(0), end.unwrap_or(cells).min(cells));
        if threads == 1 {
            return Ok(map.values_range(first, end));
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| e.to_string())?;
        Ok(pool.install(|| map.values_range_parallel(first, end)))
    });
    let values = values.map_err(clpt_err)?;
    let label = spec.metric.label();
    let flat: Vec<f64> = values.into_iter().map(|v| v.unwrap_or(f64::NAN)).collect();
    Ok((PyArray1::from_vec(py, flat), label))
}

/// A Monte Carlo ensemble of real gliders, each with a constant bias drawn
/// from `N(f, σ² I)` about the scenario's bias `f`: (member biases east and
/// north, the sample indices, member positions x and y at each as
/// `[sample][member]`, the virtual positions there).
#[pyfunction]
#[pyo3(signature = (text, members, bias_std_m_s, seed, at_s, models=None, base_dir=None, land=None))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn ensemble<'py>(
    py: Python<'py>,
    text: &str,
    members: usize,
    bias_std_m_s: f64,
    seed: u64,
    at_s: Vec<f64>,
    models: Option<HashMap<String, PyRef<'py, OceanModel>>>,
    base_dir: Option<&str>,
    land: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    use clpt_engine::base::geom::{Mat2, Vec2};
    use clpt_engine::estimation::uncertainty::{member_bias, monte_carlo};
    if !(1..=1_000_000).contains(&members) {
        return Err(clpt_err(format!("members must be in [1, 1000000], got {members}")));
    }
    if !(bias_std_m_s.is_finite() && (0.0..=1.0).contains(&bias_std_m_s)) {
        return Err(clpt_err(format!(
            "bias_std_m_s must be in [0, 1] m/s, got {bias_std_m_s}"
        )));
    }
    let s = parse(text)?;
    let models = models_of(models);
    let r = resources(&s, &models, base_dir, land)?;
    let out = py.detach(|| -> Result<_, String> {
        let p = s.prepare_with(&r).map_err(|e| e.to_string())?;
        let run = clpt_engine::simulation::simulate::simulate_prepared(&p).map_err(|e| e.to_string())?;
        let clpt_engine::flows::bias::BiasField::Constant(mean) = p.bias else {
            return Err("bias: an ensemble draws constant biases about the scenario's, which must be constant".into());
        };
        let mut snaps: Vec<usize> = at_s.iter().map(|&t| run.sample_at(t)).collect();
        snaps.sort_unstable();
        snaps.dedup();
        let cov = Mat2::identity() * (bias_std_m_s * bias_std_m_s);
        let mc = monte_carlo(&p, &run, members, mean, &cov, seed, &snaps).map_err(|e| e.to_string())?;
        let biases: Vec<Vec2> = (0..members).map(|i| member_bias(seed, i, mean, &cov)).collect();
        Ok((run, snaps, mc, biases))
    });
    let (run, snaps, mc, biases) = out.map_err(clpt_err)?;
    let d = PyDict::new(py);
    d.set_item(
        "bias_east_m_s",
        PyArray1::from_vec(py, biases.iter().map(|b| b.x).collect()),
    )?;
    d.set_item(
        "bias_north_m_s",
        PyArray1::from_vec(py, biases.iter().map(|b| b.y).collect()),
    )?;
    d.set_item(
        "t_s",
        PyArray1::from_vec(py, snaps.iter().map(|&k| run.times_s[k]).collect()),
    )?;
    let xs: Vec<Vec<f64>> = mc.snapshot_positions_m.iter().map(|s| s.0.clone()).collect();
    let ys: Vec<Vec<f64>> = mc.snapshot_positions_m.iter().map(|s| s.1.clone()).collect();
    d.set_item("x_m", xs)?;
    d.set_item("y_m", ys)?;
    d.set_item(
        "virtual_x_m",
        snaps.iter().map(|&k| run.virtual_m[k].x).collect::<Vec<_>>(),
    )?;
    d.set_item(
        "virtual_y_m",
        snaps.iter().map(|&k| run.virtual_m[k].y).collect::<Vec<_>>(),
    )?;
    Ok(d)
}

/// `clpt estimate` of a scenario, as its JSON text.
#[pyfunction]
#[pyo3(signature = (text, estimator="constant", gm_std_m_s=None, gm_tau_h=None))]
fn estimate(
    py: Python<'_>,
    text: &str,
    estimator: &str,
    gm_std_m_s: Option<f64>,
    gm_tau_h: Option<f64>,
) -> PyResult<String> {
    use clpt_engine::estimation::shown::{DEFAULT_GAUSS_MARKOV_STD_M_S, DEFAULT_GAUSS_MARKOV_TAU_S, Estimator};
    let s = parse(text)?;
    let estimator = match estimator {
        "constant" => Estimator::Constant,
        "gauss-markov" => Estimator::GaussMarkov {
            std_m_s: gm_std_m_s.unwrap_or(DEFAULT_GAUSS_MARKOV_STD_M_S),
            tau_s: gm_tau_h.map_or(DEFAULT_GAUSS_MARKOV_TAU_S, |h| h * 3600.0),
        },
        other => {
            return Err(clpt_err(format!(
                "estimator: expected constant or gauss-markov, got {other:?}"
            )));
        }
    };
    let v = py
        .detach(|| clpt_cli::reports::estimate(&s, "scenario", estimator))
        .map_err(clpt_err)?;
    Ok(v.to_string())
}

/// `clpt harmonics fit` of a `t_s,u,v` series, as its JSON text.
#[pyfunction]
#[pyo3(signature = (t_s, u_m_s, v_m_s, constituents="auto"))]
fn harmonics_fit(
    py: Python<'_>,
    t_s: PyReadonlyArray1<'_, f64>,
    u_m_s: PyReadonlyArray1<'_, f64>,
    v_m_s: PyReadonlyArray1<'_, f64>,
    constituents: &str,
) -> PyResult<String> {
    let (t, u, v) = (t_s.as_array(), u_m_s.as_array(), v_m_s.as_array());
    if t.len() != u.len() || t.len() != v.len() {
        return Err(clpt_err(format!(
            "t_s, u_m_s and v_m_s must have one length, got {}, {} and {}",
            t.len(),
            u.len(),
            v.len()
        )));
    }
    // The CLI's input, written with the shortest round-trip digits: the same numbers.
    let mut csv = String::from("t_s,u,v\n");
    for k in 0..t.len() {
        csv += &format!("{},{},{}\n", t[k], u[k], v[k]);
    }
    let v = py
        .detach(|| clpt_cli::reports::harmonics_fit(&csv, "series", constituents))
        .map_err(clpt_err)?;
    Ok(v.to_string())
}

/// `clpt glider read --format json` of files or folders, as its JSON text.
#[pyfunction]
#[pyo3(signature = (paths, cache=None, positions=false))]
fn read_glider(py: Python<'_>, paths: Vec<String>, cache: Option<String>, positions: bool) -> PyResult<String> {
    if paths.is_empty() {
        return Err(clpt_err("paths: give at least one glider file or folder"));
    }
    py.detach(|| {
        clpt_cli::glider_cmd::run(clpt_cli::glider_cmd::GliderCommand::Read {
            files: paths,
            cache,
            dba: false,
            format: clpt_cli::glider_cmd::GliderFormat::Json,
            positions,
        })
    })
    .map_err(clpt_err)
}

/// `clpt glider flow-error --format json` against a model — an open
/// `OceanModel`, or the path of a NetCDF file or scenario JSON — as its JSON text.
#[pyfunction]
#[pyo3(signature = (paths, model=None, model_path=None, layer="depth-average", u=None, v=None, start=None))]
#[allow(clippy::too_many_arguments)]
fn flow_error(
    py: Python<'_>,
    paths: Vec<String>,
    model: Option<PyRef<'_, OceanModel>>,
    model_path: Option<String>,
    layer: &str,
    u: Option<String>,
    v: Option<String>,
    start: Option<String>,
) -> PyResult<String> {
    if paths.is_empty() {
        return Err(clpt_err("paths: give at least one glider file or folder"));
    }
    let open = model.as_ref().map(|m| (Arc::clone(&m.file), m.label.clone()));
    let label = match (&open, model_path) {
        (Some((_, label)), None) => label.clone(),
        (None, Some(p)) => p,
        _ => {
            return Err(clpt_err(
                "model: give a ModelFlow or the path of a model file or scenario, one of them",
            ));
        }
    };
    py.detach(|| {
        clpt_cli::glider_cmd::flow_error_report(
            &paths,
            &label,
            open.as_ref().map(|(f, _)| f.as_ref()),
            layer,
            u,
            v,
            start.as_deref(),
            clpt_cli::glider_cmd::FlowErrorFormat::Json,
        )
    })
    .map_err(clpt_err)
}

/// Latitude and longitude (degrees) of local east/north positions (m) about
/// an origin, by the engine's equirectangular frame.
#[pyfunction]
fn lat_lon_from_local<'py>(
    py: Python<'py>,
    origin_lat_deg: f64,
    origin_lon_deg: f64,
    x_m: PyReadonlyArray1<'py, f64>,
    y_m: PyReadonlyArray1<'py, f64>,
) -> PyResult<ArrayPair<'py>> {
    let (x, y) = (x_m.as_array(), y_m.as_array());
    if x.len() != y.len() {
        return Err(clpt_err(format!(
            "x_m and y_m must have one length, got {} and {}",
            x.len(),
            y.len()
        )));
    }
    let o = clpt_engine::base::geom::GeoOrigin {
        lat_deg: origin_lat_deg,
        lon_deg: origin_lon_deg,
    };
    let (lat, lon): (Vec<f64>, Vec<f64>) = x
        .iter()
        .zip(y.iter())
        .map(|(&x, &y)| o.lat_lon_from_local(clpt_engine::base::geom::Vec2::new(x, y)))
        .unzip();
    Ok((PyArray1::from_vec(py, lat), PyArray1::from_vec(py, lon)))
}

/// The module.
#[pymodule]
fn _clpt(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<OceanModel>()?;
    m.add_function(wrap_pyfunction!(check_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(preset, m)?)?;
    m.add_function(wrap_pyfunction!(presets, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(predictability_map, m)?)?;
    m.add_function(wrap_pyfunction!(ensemble, m)?)?;
    m.add_function(wrap_pyfunction!(estimate, m)?)?;
    m.add_function(wrap_pyfunction!(harmonics_fit, m)?)?;
    m.add_function(wrap_pyfunction!(read_glider, m)?)?;
    m.add_function(wrap_pyfunction!(flow_error, m)?)?;
    m.add_function(wrap_pyfunction!(lat_lon_from_local, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
