"""CLPT Lab from Python: how ocean-model error becomes glider position error.

The same engine, readers and reports as the ``clpt`` command line and the
app (a Rust extension, ``clpt._clpt``), with results as xarray objects:

- :class:`Scenario`, :func:`preset`, :func:`presets`;
- :func:`simulate` → ``xarray.Dataset`` over ``time``;
- :func:`predictability_map` → ``xarray.DataArray`` over ``(y_m, x_m)``;
- :func:`ensemble`, :func:`estimate`, :func:`harmonics_fit`;
- :func:`read_glider`, :func:`flow_error` (real deployments);
- :class:`ModelFlow` (a NetCDF file or an ``xarray.Dataset``, possibly lazy);
- :mod:`clpt.dask`: maps and sweeps as Dask graphs on any ``distributed.Client``.

Units are in the names (``_m``, ``_s``, ``_m_s``, ``_deg``) and in each
variable's ``units`` attribute. docs/python.md in the repository is the guide.
"""

import copy
import json
import os

import numpy as np
import xarray as xr

from . import _clpt
from ._model import ModelFlow, native_models
from .errors import ClptError, ScenarioError

__all__ = [
    "ClptError",
    "ModelFlow",
    "Scenario",
    "ScenarioError",
    "ensemble",
    "estimate",
    "flow_error",
    "harmonics_fit",
    "predictability_map",
    "preset",
    "presets",
    "read_glider",
    "simulate",
]

__version__ = _clpt.__version__


def _merge(base, changes):
    out = copy.deepcopy(base)
    for k, v in changes.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


class Scenario:
    """A checked scenario (the JSON the app, the CLI and links share).

    ``base_dir`` is where the NetCDF paths it names are read from (the
    scenario file's folder for :meth:`from_file`, else the working directory)."""

    __slots__ = ("_json", "base_dir")

    def __init__(self, text, base_dir=None):
        self._json = _clpt.check_scenario(text)
        self.base_dir = None if base_dir is None else str(base_dir)

    @classmethod
    def from_json(cls, text, base_dir=None):
        """From JSON text; a refused value raises :class:`ScenarioError` naming its field."""
        if not isinstance(text, str):
            raise ClptError(f"scenario JSON must be text, got {type(text).__name__}")
        return cls(text, base_dir)

    @classmethod
    def from_dict(cls, d, base_dir=None):
        """From a dict of the JSON's shape."""
        return cls(json.dumps(d), base_dir)

    @classmethod
    def from_file(cls, path):
        """From a scenario file; its NetCDF paths are read beside it."""
        path = os.fspath(path)
        with open(path, encoding="utf-8") as f:
            return cls(f.read(), os.path.dirname(os.path.abspath(path)))

    def to_json(self):
        """The scenario as pretty JSON (canonical: every field, defaults filled)."""
        return self._json

    def to_dict(self):
        """The scenario as a dict."""
        return json.loads(self._json)

    def replace(self, **changes):
        """A new scenario with fields changed (nested dicts merged), checked again."""
        return Scenario.from_dict(_merge(self.to_dict(), changes), self.base_dir)

    @property
    def name(self):
        """The scenario's name, if it has one."""
        return self.to_dict().get("name")

    def __getstate__(self):
        return (self._json, self.base_dir)

    def __setstate__(self, state):
        self._json, self.base_dir = state

    def __eq__(self, other):
        return isinstance(other, Scenario) and self._json == other._json

    def __hash__(self):
        return hash(self._json)

    def __repr__(self):
        return f"Scenario({self.name!r})"


def _scenario(s):
    if isinstance(s, Scenario):
        return s
    if isinstance(s, str):
        return Scenario.from_json(s)
    if isinstance(s, dict):
        return Scenario.from_dict(s)
    raise ClptError(f"scenario: expected a Scenario, JSON text or a dict, got {type(s).__name__}")


def preset(name):
    """A built-in scenario by name (see :func:`presets`)."""
    return Scenario(_clpt.preset(name))


def presets():
    """The built-in scenarios: {name: (title, duration_h)}."""
    return {n: (title, hours) for n, title, hours in _clpt.presets()}


def _land(land):
    return None if land is None else os.fspath(land)


_UNITS = {"_m": "m", "_s": "s", "_m_s": "m s-1", "_deg": "degree"}

_LONG = {
    "real": "real glider (in F_M + f)",
    "virtual": "virtual glider (in F_M)",
    "predicted": "predicted real position z + M f",
    "fix": "GPS fix at a surfacing",
}


def _units(name):
    if name.endswith("_lat_deg"):
        return "degree_north"
    if name.endswith("_lon_deg"):
        return "degree_east"
    for suffix in ("_m_s", "_deg", "_m", "_s"):
        if name.endswith(suffix):
            return _UNITS[suffix]
    return "1"


def _long_name(name):
    if name.startswith(("infeasible_", "no_headway_", "stranded_", "outside_")):
        return name.replace("_", " ") + " (flag)"
    if name.startswith("err_"):
        kind = {"obs": "observed |x - z|", "lin": "linearized", "analytic": "closed-form", "fix": "|fix - z|"}
        part = name[4:].rsplit("_m", 1)[0]
        base, _, comp = part.partition("_")
        what = kind.get(base, base)
        comp = {"t": ", along T (toward the goal)", "n": ", along N"}.get(comp, "")
        return f"CLPT error, {what}{comp}"
    for key, text in _LONG.items():
        if name.startswith(key + "_"):
            axis = name[len(key) + 1 :]
            return f"{text}, {axis.replace('_', ' ')}"
    return name


def simulate(scenario, models=None, land=None):
    """Simulates a scenario: an ``xarray.Dataset`` over ``time`` (s from the
    start) with the real, virtual and predicted positions, the observed,
    linearized and closed-form error and their T/N components, the fixes,
    the flags, and latitude/longitude where the scenario has an origin —
    the columns of ``clpt run``. The run's summary is ``ds.attrs["summary"]``."""
    s = _scenario(scenario)
    summary, cols = _clpt.simulate(s.to_json(), native_models(models), s.base_dir, _land(land))
    t = cols.pop("t_s")
    data = {}
    for name, values in cols.items():
        attrs = {"units": _units(name), "long_name": _long_name(name)}
        if name.startswith(("infeasible_", "no_headway_", "stranded_", "outside_")):
            values = values.astype(bool)
            attrs = {"long_name": _long_name(name)}
        if name.endswith("_lat_deg"):
            attrs["standard_name"] = "latitude"
        if name.endswith("_lon_deg"):
            attrs["standard_name"] = "longitude"
        data[name] = ("time", values, attrs)
    ds = xr.Dataset(data, coords={"time": ("time", t, {"units": "s", "long_name": "time since the start"})})
    ds.attrs["summary"] = summary
    ds.attrs["scenario"] = s.to_json()
    ds.attrs["source"] = f"CLPT Lab {__version__} (clpt Python package)"
    return ds


def _metric_args(metric, at_h):
    if ":" in metric:
        metric, _, h = metric.partition(":")
        try:
            at_h = float(h)
        except ValueError:
            raise ClptError(f"metric: the time after ':' must be hours, got {h!r}") from None
    return metric, at_h


def map_axes(cells, extent_m):
    """Cell centres (x_m, y_m) of a map, as the engine places them."""
    nx, ny = _cells(cells)
    x0, x1, y0, y1 = (float(v) for v in extent_m)
    x = x0 + (np.arange(nx) + 0.5) * (x1 - x0) / nx
    y = y0 + (np.arange(ny) + 0.5) * (y1 - y0) / ny
    return x, y


def _cells(cells):
    try:
        nx, ny = (int(c) for c in cells)
    except (TypeError, ValueError):
        raise ClptError(f"cells: expected (nx, ny), e.g. (64, 64), got {cells!r}") from None
    if nx < 1 or ny < 1:
        raise ClptError(f"cells: needs at least one cell each way, got {nx}x{ny}")
    return nx, ny


def map_array(values, label, scenario, cells, extent_m, vary):
    """A map's values as a DataArray over (y_m, x_m), with lat/lon where the scenario has an origin."""
    nx, ny = _cells(cells)
    x, y = map_axes(cells, extent_m)
    da = xr.DataArray(
        np.asarray(values, dtype=np.float64).reshape(ny, nx),
        dims=("y_m", "x_m"),
        coords={
            "x_m": ("x_m", x, {"units": "m", "long_name": f"{vary} east of the origin"}),
            "y_m": ("y_m", y, {"units": "m", "long_name": f"{vary} north of the origin"}),
        },
        name="value_m",
        attrs={"units": "m", "long_name": label, "vary": vary},
    )
    origin = scenario.to_dict().get("origin")
    if origin:
        lat, _ = _clpt.lat_lon_from_local(origin["lat_deg"], origin["lon_deg"], np.zeros_like(y), y)
        _, lon = _clpt.lat_lon_from_local(origin["lat_deg"], origin["lon_deg"], x, np.zeros_like(x))
        da = da.assign_coords(
            lat_deg=("y_m", lat, {"units": "degree_north", "standard_name": "latitude"}),
            lon_deg=("x_m", lon, {"units": "degree_east", "standard_name": "longitude"}),
        )
    return da


def map_request(scenario, cells, extent_m, metric, at_h, vary, bias_std_m_s, members, seed):
    """The scenario and the native map call's leading arguments, checked:
    (JSON, nx, ny, extent, metric, at_h, vary_goal, bias_std_m_s, members, seed)."""
    s = _scenario(scenario)
    if extent_m is None:
        raise ClptError("extent_m: give the region (x_min, x_max, y_min, y_max) in metres")
    if vary not in ("start", "goal"):
        raise ClptError(f"vary: expected 'start' or 'goal', got {vary!r}")
    nx, ny = _cells(cells)
    metric, at_h = _metric_args(metric, at_h)
    extent = [float(v) for v in extent_m]
    return s, (s.to_json(), nx, ny, extent, metric, at_h, vary == "goal", float(bias_std_m_s), int(members), int(seed))


def predictability_map(
    scenario,
    cells=(64, 64),
    extent_m=None,
    metric="error-at-arrival",
    at_h=None,
    vary="start",
    bias_std_m_s=0.02,
    members=200,
    seed=1,
    threads=None,
    models=None,
    land=None,
):
    """A predictability map, as ``clpt map``: the metric for every start (or
    goal, ``vary="goal"``) on a grid of cells over ``extent_m = (x_min,
    x_max, y_min, y_max)`` m. Metrics: ``error-at-arrival``, ``error-at``
    (``at_h``), ``linear-2sigma`` (``at_h`` or arrival), ``mc-p95`` (``at_h``);
    ``"error-at:10"`` is ``at_h=10``. NaN where a cell has no value.
    ``threads`` (default 1) runs it on that many threads in this process."""
    s, req = map_request(scenario, cells, extent_m, metric, at_h, vary, bias_std_m_s, members, seed)
    values, label = _clpt.predictability_map(*req, None, None, threads, native_models(models), s.base_dir, _land(land))
    nx, ny = req[1], req[2]
    return map_array(values, label, s, (nx, ny), extent_m, vary)


def ensemble(scenario, members=200, bias_std_m_s=0.02, seed=1, at_h=None, models=None, land=None):
    """A seeded Monte Carlo ensemble of real gliders whose constant biases are
    drawn from ``N(f, σ² I)`` about the scenario's bias ``f`` (the members of
    the map's ``mc-p95``): a Dataset over ``member`` and ``time`` (the samples
    nearest ``at_h``, default the end) with each member's bias and position
    and the virtual glider's position."""
    s = _scenario(scenario)
    if at_h is None:
        at_h = [s.to_dict()["duration_s"] / 3600.0]
    at_s = [float(h) * 3600.0 for h in np.atleast_1d(at_h)]
    d = _clpt.ensemble(s.to_json(), int(members), float(bias_std_m_s), int(seed), at_s, native_models(models), s.base_dir, _land(land))
    m = {"units": "m"}
    return xr.Dataset(
        {
            "bias_east_m_s": ("member", d["bias_east_m_s"], {"units": "m s-1", "long_name": "member's bias, east"}),
            "bias_north_m_s": ("member", d["bias_north_m_s"], {"units": "m s-1", "long_name": "member's bias, north"}),
            "x_m": (("time", "member"), np.asarray(d["x_m"]), {**m, "long_name": "member's real position, east"}),
            "y_m": (("time", "member"), np.asarray(d["y_m"]), {**m, "long_name": "member's real position, north"}),
            "virtual_x_m": ("time", np.asarray(d["virtual_x_m"]), {**m, "long_name": "virtual glider, east"}),
            "virtual_y_m": ("time", np.asarray(d["virtual_y_m"]), {**m, "long_name": "virtual glider, north"}),
        },
        coords={
            "time": ("time", d["t_s"], {"units": "s", "long_name": "time since the start"}),
            "member": ("member", np.arange(int(members))),
        },
        attrs={"seed": int(seed), "bias_std_m_s": float(bias_std_m_s)},
    )


def estimate(scenario, estimator="constant", gm_std_m_s=None, gm_tau_h=None):
    """The bias estimated from the fixes of a sampled-control scenario, as
    ``clpt estimate`` reports it (a dict): Gauss–Newton for a constant bias,
    or the Kalman filter for a Gauss–Markov one (``estimator="gauss-markov"``)."""
    s = _scenario(scenario)
    return json.loads(_clpt.estimate(s.to_json(), estimator, gm_std_m_s, gm_tau_h))


def harmonics_fit(t_s, u_m_s=None, v_m_s=None, constituents="auto"):
    """A mean and tidal constituents fitted to a flow-error series, as ``clpt
    harmonics fit`` (a dict; ``bias`` is ready to put in a scenario). Give the
    arrays, or a Dataset with ``t_s``, ``u_m_s`` and ``v_m_s`` (as :func:`flow_error` returns)."""
    if isinstance(t_s, xr.Dataset):
        ds = t_s
        t_s, u_m_s, v_m_s = ds["t_s"].values, ds["u_m_s"].values, ds["v_m_s"].values
    if u_m_s is None or v_m_s is None:
        raise ClptError("harmonics_fit: give t_s, u_m_s and v_m_s, or a Dataset holding them")
    if isinstance(constituents, (list, tuple)):
        constituents = ",".join(constituents)
    f = lambda a: np.ascontiguousarray(a, dtype=np.float64).ravel()  # noqa: E731
    return json.loads(_clpt.harmonics_fit(f(t_s), f(u_m_s), f(v_m_s), constituents))


def _paths(paths):
    if isinstance(paths, (str, bytes)) or hasattr(paths, "__fspath__"):
        paths = [paths]
    return [os.fspath(p) for p in paths]


def _table(rows, dim, units):
    if not rows:
        return xr.Dataset(coords={dim: np.arange(0)})
    keys = list(rows[0].keys())
    data = {}
    for k in keys:
        vals = np.array([np.nan if r.get(k) is None else r.get(k) for r in rows], dtype=np.float64)
        data[k] = (dim, vals, {"units": units.get(k, _units(k))})
    return xr.Dataset(data)


def read_glider(paths, cache=None, positions=False):
    """A glider deployment from files or folders (NGDAC NetCDF, ERDDAP CSV,
    Slocum .dba and binary files), as ``clpt glider read``: a Dataset with
    the fixes over ``fix``, the depth-averaged currents over ``current``, the
    waypoints over ``waypoint``; ``attrs["warnings"]`` lists what was skipped."""
    d = json.loads(_clpt.read_glider(_paths(paths), None if cache is None else os.fspath(cache), bool(positions)))
    units = {"t_unix_s": "s since 1970-01-01T00:00:00Z", "lat_deg": "degree_north", "lon_deg": "degree_east"}
    parts = []
    for key, dim in (("fixes", "fix"), ("currents", "current"), ("waypoints", "waypoint"), ("positions", "position")):
        if key in d:
            t = _table(d[key], dim, units)
            parts.append(t.rename({k: f"{dim}_{k}" for k in t.data_vars}))
    ds = xr.merge(parts) if parts else xr.Dataset()
    ds.attrs["warnings"] = json.dumps(d.get("warnings", []))
    return ds


def flow_error(paths, model, layer="depth-average", u=None, v=None, start=None):
    """The flow error at the glider, as ``clpt glider flow-error``: each
    depth-averaged current minus the model's current there and then
    (``DAC − F_M``), over ``sample``, with ``t_s`` from ``start`` (ISO 8601;
    default the first current). ``model``: a :class:`ModelFlow`, an
    ``xarray.Dataset``, or the path of a NetCDF file or scenario JSON."""
    kw = dict(layer=layer, u=u, v=v, start=start)
    if isinstance(model, ModelFlow):
        text = _clpt.flow_error(_paths(paths), model=model._native, **kw)
    elif hasattr(model, "variables") and hasattr(model, "dims"):
        text = _clpt.flow_error(_paths(paths), model=ModelFlow.from_xarray(model)._native, **kw)
    else:
        text = _clpt.flow_error(_paths(paths), model_path=os.fspath(model), **kw)
    d = json.loads(text)
    ds = _table(d["samples"], "sample", {"t_unix_s": "s since 1970-01-01T00:00:00Z", "lat_deg": "degree_north", "lon_deg": "degree_east"})
    t0 = np.datetime64(d["start_time"].replace("Z", ""), "ns")
    if "t_unix_s" in ds:
        start_unix = (t0 - np.datetime64("1970-01-01T00:00:00", "ns")) / np.timedelta64(1, "s")
        ds["t_s"] = ("sample", ds["t_unix_s"].values - start_unix, {"units": "s", "long_name": "time since start_time"})
    ds.attrs.update(
        start_time=d["start_time"],
        mean_m_s=json.dumps(d["mean_m_s"]),
        rms_m_s=float("nan") if d["rms_m_s"] is None else d["rms_m_s"],
        skipped=json.dumps(d["skipped"]),
        warnings=json.dumps(d["warnings"]),
    )
    return ds
