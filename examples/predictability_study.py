"""A predictability study from Python, start to finish — the script a
researcher would start from (docs/python.md walks through it):

1. open an ocean-model file with xarray (lazily, through Dask);
2. read a glider deployment (NGDAC profile files);
3. compute the flow error at the glider (its depth-averaged currents minus
   the model's) and fit its tide;
4. run the deployment's first leg in the model, with the fitted flow error
   as the bias, and the coastline;
5. map the predictability of the region (error at the virtual glider's
   arrival for every start) on a local Dask cluster, and check it equals the
   single-process map.

Run from the repository: ``python examples/predictability_study.py``
(the test command runs it with ``--cells 48x48``). It writes the map as
NetCDF to ``--out``.
"""

import argparse
import json
import time
from pathlib import Path

import numpy as np
import xarray as xr

import clpt

ROOT = Path(__file__).resolve().parents[1]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default=ROOT / "crates/clpt_ocean/tests/data/cmems-like-uovo.nc", type=Path)
    ap.add_argument("--glider", default=ROOT / "crates/clpt_glider/tests/data/ngdac", type=Path)
    ap.add_argument("--land", default=ROOT / "assets/coast/land-10m.bin", type=Path)
    ap.add_argument("--cells", default="96x96", help="map cells, NXxNY")
    ap.add_argument("--workers", default=2, type=int)
    ap.add_argument("--out", default=ROOT / "target/example", type=Path)
    a = ap.parse_args()
    nx, ny = (int(c) for c in a.cells.lower().split("x"))

    # 1. The model, as a researcher opens it: lazily, in Dask chunks.
    model = xr.open_dataset(a.model, chunks={})
    flow = clpt.ModelFlow.from_xarray(model, label=a.model.name)
    info = flow.inspect()
    print(f"model: {info['velocity']['u']}/{info['velocity']['v']} on a {info['grid']['ny']} x {info['grid']['nx']} grid, "
          f"{info['times']['count']} times from {info['times']['first']}")

    # 2. The deployment.
    dep = clpt.read_glider(a.glider)
    print(f"glider: {dep.sizes['fix']} fixes, {dep.sizes['current']} depth-averaged currents")

    # 3. The flow error at the glider, and its tide. The test deployment has 6
    # currents in 17.5 h: a mean and M2 (3 numbers per component) is all they
    # can carry; a real study fits a week or more (`constituents="auto"` picks
    # what the record length resolves).
    fe = clpt.flow_error(a.glider, model)
    fit = clpt.harmonics_fit(fe, constituents="M2")
    m2 = fit["constituents"][0]
    print(f"flow error: RMS {fe.attrs['rms_m_s']:.4f} m/s over {fe.sizes['sample']} currents; fitted mean "
          f"({fit['mean'][0]:+.4f}, {fit['mean'][1]:+.4f}) m/s and M2 of major axis {m2['major']:.4f} m/s, "
          f"residual RMS {fit['residual_rms_m_s']:.4f} m/s")

    # 4. The first leg: from the first fix toward a goal 12 km east, in the model, the fitted error as bias.
    lat0, lon0 = float(dep.fix_lat_deg[0]), float(dep.fix_lon_deg[0])
    t0 = np.datetime64(int(dep.fix_t_unix_s[0]), "s")
    scenario = clpt.Scenario.from_dict({
        "name": "First leg of the test deployment",
        "speed": 0.3,
        "origin": {"lat_deg": lat0, "lon_deg": lon0},
        "start": [0.0, 0.0],
        "goal": [12000.0, 0.0],
        "model_flow": {"kind": "netcdf", "path": str(a.model), "layer": "depth-average",
                       "start_time": f"{t0}Z"},
        "bias": fit["bias"],
        "duration_s": 18 * 3600.0,
        "dt_s": 60.0,
    })
    run = clpt.simulate(scenario, land=a.land)
    summary = json.loads(run.attrs["summary"])
    arrival = summary["arrival_virtual_s"]
    print(f"run: virtual arrival {arrival / 3600:.2f} h; |x - z| there "
          f"{float(run.err_obs_m.sel(time=arrival)):.0f} m" if arrival else "run: the virtual glider does not arrive")

    # 5. The region's predictability on a local Dask cluster, against one process.
    extent = (-15000.0, 15000.0, -15000.0, 15000.0)
    t = time.perf_counter()
    local = clpt.predictability_map(scenario, cells=(nx, ny), extent_m=extent, land=a.land)
    local_s = time.perf_counter() - t
    import distributed

    import clpt.dask as cd

    with distributed.LocalCluster(n_workers=a.workers, threads_per_worker=1, dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        t = time.perf_counter()
        dmap = cd.predictability_map(scenario, cells=(nx, ny), extent_m=extent, land=a.land, client=client)
        dask_s = time.perf_counter() - t
    same = np.array_equal(dmap.values, local.values, equal_nan=True)
    v = dmap.values[np.isfinite(dmap.values)]
    print(f"map: {nx} x {ny} cells, {v.size} with a value, {np.median(v):.0f} m median "
          f"({v.min():.0f} to {v.max():.0f} m); one process {local_s:.2f} s, Dask {dask_s:.2f} s "
          f"on {a.workers} workers; equal: {same}")
    if not same:
        raise SystemExit("the Dask map differs from the single-process map")
    a.out.mkdir(parents=True, exist_ok=True)
    path = a.out / "predictability_map.nc"
    dmap.to_dataset().to_netcdf(path)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
