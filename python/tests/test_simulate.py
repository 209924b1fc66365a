"""simulate(): the columns of `clpt run` as an xarray Dataset, with CF attributes."""

import json

import numpy as np
import pytest

import clpt
from conftest import OCEAN, clpt_json, close


@pytest.mark.parametrize("name", ["simulation-1", "simulation-2", "transect", "field-case"])
def test_equals_clpt_run(tmp_path, name):
    s = clpt.preset(name)
    p = tmp_path / "s.json"
    p.write_text(s.to_json())
    cli = clpt_json("run", p, "--format", "json")
    ds = clpt.simulate(s)
    assert list(ds["time"].values) == cli["series"]["t_s"]
    for col in cli["columns"]:
        if col == "t_s":
            continue
        want = np.array([np.nan if v is None else float(v) for v in cli["series"][col]])
        close(ds[col].values.astype(float), want, rel=1e-9)
    assert json.loads(ds.attrs["summary"]) == cli["summary"]


def test_invariants_and_units():
    ds = clpt.simulate(clpt.preset("simulation-1"))
    # The observed error is the distance between the real and the virtual glider.
    d = np.hypot(ds.real_x_m - ds.virtual_x_m, ds.real_y_m - ds.virtual_y_m)
    close(ds.err_obs_m.values, d.values, rel=1e-12, abs_=1e-9)
    # Its T/N components make up its norm.
    close(np.hypot(ds.err_obs_t_m, ds.err_obs_n_m).values, ds.err_obs_m.values, rel=1e-9, abs_=1e-9)
    assert ds.err_obs_m.attrs["units"] == "m"
    assert ds.time.attrs["units"] == "s"
    assert ds.real_lat_deg.attrs["units"] == "degree_north"
    assert ds.stranded_real.dtype == bool


def test_lat_lon_follow_the_origin():
    s = clpt.preset("simulation-1")
    o = s.to_dict()["origin"]
    ds = clpt.simulate(s)
    r = 6_371_000.0
    lat = o["lat_deg"] + np.degrees(ds.real_y_m.values / r)
    lon = o["lon_deg"] + np.degrees(ds.real_x_m.values / (r * np.cos(np.radians(o["lat_deg"]))))
    close(ds.real_lat_deg.values, lat, rel=1e-12)
    close(ds.real_lon_deg.values, lon, rel=1e-12)


def test_netcdf_model_from_file_xarray_and_cli(tmp_path):
    """A scenario on a NetCDF model: read from its path, given as a ModelFlow
    from the file, and from an xarray Dataset — the CLI's numbers every time."""
    xr = pytest.importorskip("xarray")
    (tmp_path / "data").mkdir()
    (tmp_path / "scenarios").mkdir()
    nc = tmp_path / "data" / "cmems-like-uovo.nc"
    nc.write_bytes((OCEAN / "cmems-like-uovo.nc").read_bytes())
    d = {
        "speed": 0.3,
        "start": [-8000, -6000],
        "goal": [8000, 4000],
        "origin": {"lat_deg": 33.3, "lon_deg": -78.6},
        "model_flow": {"kind": "netcdf", "path": "../data/cmems-like-uovo.nc", "layer": "surface",
                       "start_time": "2026-12-01T06:00:00Z"},
        "bias": {"kind": "constant", "velocity": [0.02, -0.01]},
        "duration_s": 86400,
        "dt_s": 30,
    }
    p = tmp_path / "scenarios" / "s.json"
    p.write_text(json.dumps(d))
    cli = clpt_json("run", p, "--format", "json")
    want = np.array(cli["series"]["err_obs_m"], dtype=float)

    from_path = clpt.simulate(clpt.Scenario.from_file(p))
    close(from_path.err_obs_m.values, want)

    s = clpt.Scenario.from_dict(d)
    name = "../data/cmems-like-uovo.nc"
    from_file = clpt.simulate(s, models={name: clpt.ModelFlow.from_file(nc)})
    close(from_file.err_obs_m.values, want)

    raw = xr.open_dataset(nc, mask_and_scale=False, decode_times=False)
    from_raw = clpt.simulate(s, models={name: clpt.ModelFlow.from_xarray(raw)})
    close(from_raw.err_obs_m.values, want)

    # Decoded by xarray (float32 values): the same to float32's precision.
    decoded = xr.open_dataset(nc)
    from_decoded = clpt.simulate(s, models={name: decoded})
    close(from_decoded.real_x_m.values, from_file.real_x_m.values, rel=0, abs_=0.05)


def test_missing_model_is_named():
    d = clpt.preset("simulation-1").to_dict()
    d["model_flow"] = {"kind": "netcdf", "path": "nowhere.nc"}
    with pytest.raises(clpt.ScenarioError) as e:
        clpt.simulate(clpt.Scenario.from_dict(d))
    assert e.value.field == "model_flow.path"


def test_with_the_coastline_equals_clpt_run_land(tmp_path):
    """A glider driven ashore strands, in the package as in `clpt run --land`."""
    from conftest import ROOT

    land = ROOT / "assets" / "coast" / "land-10m.bin"
    # Simulation I with a strong onshore bias: the real glider reaches the coast.
    s = clpt.preset("simulation-1").replace(bias={"kind": "constant", "velocity": [-0.35, 0.35]}, duration_s=172800.0)
    p = tmp_path / "s.json"
    p.write_text(s.to_json())
    cli = clpt_json("run", p, "--format", "json", "--land", land)
    ds = clpt.simulate(s, land=land)
    assert ds.stranded_real.values.any(), "the real glider should strand"
    assert list(ds.stranded_real.values) == cli["series"]["stranded_real"]
    close(ds.real_x_m.values, np.array(cli["series"]["real_x_m"], dtype=float))
    assert json.loads(ds.attrs["summary"])["stranded_real"] == cli["summary"]["stranded_real"]
    # Without the coast it does not strand.
    assert not clpt.simulate(s).stranded_real.values.any()
