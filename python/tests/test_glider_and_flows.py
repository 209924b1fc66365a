"""read_glider(), flow_error(), harmonics_fit(), estimate() against the CLI;
ModelFlow.from_xarray() against the NetCDF reader on the test files."""

import json

import numpy as np
import pytest
import xarray as xr

import clpt
from conftest import GLIDER, OCEAN, clpt_cli, clpt_json, close

NGDAC = GLIDER / "ngdac"
CMEMS = OCEAN / "cmems-like-uovo.nc"


def test_read_glider_equals_the_cli():
    cli = clpt_json("glider", "read", NGDAC)
    ds = clpt.read_glider(NGDAC)
    for key, dim in (("fixes", "fix"), ("currents", "current")):
        for field in cli[key][0]:
            close(ds[f"{dim}_{field}"].values, [r[field] for r in cli[key]], rel=1e-12)
    assert ds.fix_lat_deg.attrs["units"] == "degree_north"
    assert json.loads(ds.attrs["warnings"]) == cli["warnings"]


def test_read_glider_slocum_waypoints():
    slocum = sorted((GLIDER / "slocum").glob("*.sbd"))
    if not slocum:
        pytest.skip("no Slocum .sbd test file")
    cli = clpt_json("glider", "read", *slocum)
    ds = clpt.read_glider(slocum)
    if cli["waypoints"]:
        close(ds.waypoint_lat_deg.values, [w["lat_deg"] for w in cli["waypoints"]], rel=1e-12)


def test_flow_error_equals_the_cli_for_file_model_and_xarray():
    cli = clpt_json("glider", "flow-error", NGDAC, "--model", CMEMS, "--format", "json")
    want_u = [s["u_m_s"] for s in cli["samples"]]
    by_path = clpt.flow_error(NGDAC, CMEMS)
    close(by_path.u_m_s.values, want_u, rel=1e-12)
    close(by_path.v_m_s.values, [s["v_m_s"] for s in cli["samples"]], rel=1e-12)
    assert by_path.attrs["rms_m_s"] == pytest.approx(cli["rms_m_s"], rel=1e-12)
    # The CSV's t_s (from the first current) is the Dataset's.
    csv = clpt_cli("glider", "flow-error", NGDAC, "--model", CMEMS).splitlines()
    close(by_path.t_s.values, [float(line.split(",")[0]) for line in csv[1:]], rel=1e-12)
    by_model = clpt.flow_error(NGDAC, clpt.ModelFlow.from_file(CMEMS))
    close(by_model.u_m_s.values, want_u, rel=1e-12)
    raw = xr.open_dataset(CMEMS, mask_and_scale=False, decode_times=False)
    close(clpt.flow_error(NGDAC, raw).u_m_s.values, want_u, rel=1e-12)


def test_harmonics_fit_equals_the_cli_and_recovers_a_tide(tmp_path):
    t = np.arange(0, 7 * 86400, 1800.0)
    w = 2 * np.pi / (12.4206012 * 3600)
    u = 0.03 + 0.08 * np.cos(w * t - 0.4)
    v = -0.01 + 0.05 * np.sin(w * t)
    p = tmp_path / "series.csv"
    p.write_text("t_s,u,v\n" + "".join(f"{float(a)!r},{float(b)!r},{float(c)!r}\n" for a, b, c in zip(t, u, v)))
    cli = clpt_json("harmonics", "fit", p, "--constituents", "M2")
    fit = clpt.harmonics_fit(t, u, v, constituents=["M2"])
    assert fit == cli
    assert fit["mean"] == pytest.approx([0.03, -0.01], abs=1e-8)
    # The tidal ellipse, traced densely over one period: its longest and shortest radii.
    phase = np.linspace(0, 2 * np.pi, 200001)
    r = np.hypot(0.08 * np.cos(phase - 0.4), 0.05 * np.sin(phase))
    m2 = fit["constituents"][0]
    assert m2["major"] == pytest.approx(r.max(), rel=1e-6)
    assert m2["minor"] == pytest.approx(r.min(), rel=1e-6)
    ds = xr.Dataset({"t_s": ("k", t), "u_m_s": ("k", u), "v_m_s": ("k", v)})
    assert clpt.harmonics_fit(ds, constituents="M2") == cli
    with pytest.raises(clpt.ClptError):
        clpt.harmonics_fit(t, u[:-1], v)


def test_estimate_equals_the_cli(tmp_path):
    s = clpt.preset("simulation-1").replace(surfacing_period_s=10800.0, gps_noise_m=10.0, gps_seed=3)
    p = tmp_path / "s.json"
    p.write_text(s.to_json())
    for args, kw in (([], {}), (["--estimator", "gauss-markov"], {"estimator": "gauss-markov"})):
        assert clpt.estimate(s, **kw) == clpt_json("estimate", p, *args)
    with pytest.raises(clpt.ClptError, match="estimator"):
        clpt.estimate(s, estimator="magic")
    with pytest.raises(clpt.ClptError, match="surfacing_period_s"):
        clpt.estimate(clpt.preset("simulation-1"))


FILES = [
    ("cmems-like-uovo.nc", {}, "surface"),
    ("cmems-like-uovo.nc", {}, "depth-average"),
    ("hycom-like-water-uv.nc", {}, "surface"),
    ("croco_his.nc", {"decode_times": False}, "surface"),
]


@pytest.mark.parametrize("name, opts, layer", FILES)
def test_xarray_flow_equals_the_netcdf_reader(name, opts, layer):
    path = OCEAN / name
    by_file = clpt.ModelFlow.from_file(path)
    info = by_file.inspect()
    lon0, lon1 = info["grid"]["lon_min_deg"], info["grid"]["lon_max_deg"]
    lat0, lat1 = info["grid"]["lat_min_deg"], info["grid"]["lat_max_deg"]
    rng = np.random.default_rng(3)
    n = 200
    times = info["times"]
    t0 = times.get("first_unix_s") or 0.0
    t1 = times.get("last_unix_s") or t0
    t = rng.uniform(t0, t1, n)
    lat = rng.uniform(lat0, lat1, n)
    lon = rng.uniform(lon0, lon1, n)
    want = by_file.sample(t, lat, lon, layer=layer)
    assert np.isfinite(want[0]).sum() > n // 4, "the test points should mostly be in the water"
    raw = xr.open_dataset(path, mask_and_scale=False, decode_times=False)
    got = clpt.ModelFlow.from_xarray(raw).sample(t, lat, lon, layer=layer)
    close(got[0], want[0], rel=1e-12, abs_=1e-15)
    close(got[1], want[1], rel=1e-12, abs_=1e-15)
    # Opened as users open it (CF decoded by xarray; lazily through Dask with chunks={}).
    for kw in ({}, {"chunks": {}}):
        ds = xr.open_dataset(path, **opts, **kw)
        got = clpt.ModelFlow.from_xarray(ds).sample(t, lat, lon, layer=layer)
        close(got[0], want[0], rel=1e-5, abs_=1e-6)
        close(got[1], want[1], rel=1e-5, abs_=1e-6)
    assert clpt.ModelFlow.from_xarray(raw).inspect()["velocity"] == info["velocity"]


def test_a_lazy_dataset_is_read_only_where_and_when_asked():
    """Points in a small box at one time: the velocity is read over that box
    (one node around it) and the two bracketing times, not the whole file."""
    ds = xr.open_dataset(CMEMS, chunks={"time": 1})
    full = dict(ds["uo"].sizes)
    m = clpt.ModelFlow.from_xarray(ds)
    t = np.full(3, 1796083200.0 + 7 * 3600.0)  # between the 06 h and 12 h slices
    u, v = m.sample(t, [33.50, 33.52, 33.55], [-78.70, -78.66, -78.65], layer="surface")
    assert np.isfinite(u).all()
    uo = [r for r in m.reads if r[0] == "uo"]
    assert uo, m.reads
    for _, start, count in uo:
        sizes = dict(zip(ds["uo"].dims, count))
        assert sizes["time"] <= 2 and sizes["depth"] == 1
        assert sizes["latitude"] < full["latitude"] // 2 and sizes["longitude"] < full["longitude"] // 2, sizes
    assert clpt.ModelFlow.from_file(CMEMS).sample(t, [33.50, 33.52, 33.55], [-78.70, -78.66, -78.65])[0] == \
        pytest.approx(u, rel=1e-5, abs=1e-6)


def test_the_reads_kept_are_the_last_ones(monkeypatch):
    """A long session does not grow the list of hyperslabs read without bound:
    with room for 3, the reads kept are the last 3 of those an unbounded list holds."""
    ds = xr.open_dataset(CMEMS, chunks={"time": 1})

    def reads_of_a_session():
        m = clpt.ModelFlow.from_xarray(ds)
        for h in (1, 7, 13, 19):
            m.sample([1796083200.0 + h * 3600.0], [33.5], [-78.7], layer="surface")
        return list(m.reads)

    every = reads_of_a_session()
    assert len(every) > 3, every
    monkeypatch.setattr(clpt._model, "READS_KEPT", 3)
    assert reads_of_a_session() == every[-3:]


def test_xarray_flow_refusals():
    ds = xr.Dataset({"u": (("y", "x"), np.zeros((2, 2)))})
    m = clpt.ModelFlow.from_xarray(ds)
    with pytest.raises(clpt.ClptError, match="velocity"):
        m.inspect()
    bad = xr.Dataset({"a": ("x", np.zeros(3)), "b": ("x", np.zeros(3))})
    with pytest.raises(clpt.ClptError):
        clpt.ModelFlow.from_xarray(bad).sample([0.0], [95.0], [0.0])
