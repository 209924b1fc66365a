"""CLPT Lab on Dask: predictability maps and scenario sweeps as Dask graphs
whose tasks run the engine on the workers of whatever
``dask.distributed.Client`` is current (a ``LocalCluster``, dask-jobqueue on
an HPC scheduler, Dask Kubernetes, Coiled …; docs/python.md says how).

A map is cut into tiles of whole rows (``tile_rows`` rows of the full
width, consecutive cells in the engine's row order); each tile is computed
by the engine exactly as the whole map computes those cells, so the
assembled map equals :func:`clpt.predictability_map` value for value.
Scenarios whose NetCDF models are local files are read by each worker from
the same path (a shared file system); models given as open objects cannot be
shipped and are refused.
"""

import numpy as np

from . import _cells, _clpt, _land, _scenario, map_array, map_request, simulate
from .errors import ClptError

try:
    import dask
    import dask.array as da
except ImportError as e:  # pragma: no cover - the optional dependency
    raise ImportError("clpt.dask needs dask: pip install 'clpt[dask]'") from e


#: Cells of a default tile: on 2 workers a 256 x 256 map took 2.26–2.51 s in
#: tiles of 4096–16384 cells and 2.56–2.57 s in tiles of 1024 (two runs of
#: python/bench/dask_map.py; README, Figures).
TILE_CELLS = 8192


def _tile(req, base_dir, land, first, end):
    """One tile's values (cells first..end), on a worker."""
    values, _ = _clpt.predictability_map(*req, first, end, 1, None, base_dir, land)
    return values


def predictability_map_graph(
    scenario,
    cells=(256, 256),
    extent_m=None,
    metric="error-at-arrival",
    at_h=None,
    vary="start",
    bias_std_m_s=0.02,
    members=200,
    seed=1,
    tile_rows=None,
    land=None,
    models=None,
):
    """The map as a lazy ``dask.array`` of shape (ny, nx), one task per tile
    of ``tile_rows`` rows (default: about 8192 cells a tile, see
    :data:`TILE_CELLS`), and the metric's label."""
    if models:
        raise ClptError(
            "models: open models cannot be shipped to Dask workers; name the model file by its path in "
            "the scenario (on a file system the workers share)"
        )
    s, req = map_request(scenario, cells, extent_m, metric, at_h, vary, bias_std_m_s, members, seed)
    nx, ny = req[1], req[2]
    if tile_rows is None:
        tile_rows = max(1, TILE_CELLS // nx)
    if not (isinstance(tile_rows, int) and 1 <= tile_rows):
        raise ClptError(f"tile_rows must be a whole number ≥ 1, got {tile_rows!r}")
    # The label, and the scenario and spec checked once here rather than on every worker.
    _, label = _clpt.predictability_map(*req, 0, 0, 1, None, s.base_dir, _land(land))
    args = (req, s.base_dir, _land(land))
    blocks = []
    for iy0 in range(0, ny, tile_rows):
        rows = min(tile_rows, ny - iy0)
        task = dask.delayed(_tile, pure=True)(*args, iy0 * nx, (iy0 + rows) * nx)
        blocks.append(da.from_delayed(task, shape=(rows * nx,), dtype=np.float64).reshape(rows, nx))
    return da.concatenate(blocks, axis=0), label


def predictability_map(scenario, cells=(256, 256), extent_m=None, tile_rows=None, client=None, **kw):
    """:func:`clpt.predictability_map` computed on Dask (the current client,
    or ``client``): an ``xarray.DataArray`` over (y_m, x_m), equal to the
    single-process map value for value."""
    arr, label = predictability_map_graph(scenario, cells, extent_m, tile_rows=tile_rows, **kw)
    values = client.compute(arr).result() if client is not None else arr.compute()
    s = _scenario(scenario)
    return map_array(np.asarray(values).ravel(), label, s, _cells(cells), extent_m, kw.get("vary", "start"))


def _summary(text, base_dir, land):
    """One scenario's run summary, on a worker."""
    import json

    from . import Scenario

    return json.loads(simulate(Scenario(text, base_dir), land=land).attrs["summary"])


def sweep(scenarios, client=None, land=None):
    """Runs many scenarios (e.g. :meth:`clpt.Scenario.replace` over start
    times, biases, seeds) as one task each on Dask; returns an
    ``xarray.Dataset`` over ``member`` of each run's summary figures
    (arrival times, final error, samples) in the order given."""
    import xarray as xr

    scs = [_scenario(s) for s in scenarios]
    if not scs:
        raise ClptError("scenarios: give at least one")
    tasks = [dask.delayed(_summary, pure=True)(s.to_json(), s.base_dir, _land(land)) for s in scs]
    results = client.compute(tasks, sync=True) if client is not None else dask.compute(*tasks)
    nan = float("nan")
    col = lambda k: np.array([nan if r.get(k) is None else float(r[k]) for r in results])  # noqa: E731
    return xr.Dataset(
        {
            "arrival_virtual_s": ("member", col("arrival_virtual_s"), {"units": "s"}),
            "arrival_real_s": ("member", col("arrival_real_s"), {"units": "s"}),
            "final_err_obs_m": ("member", col("final_err_obs_m"), {"units": "m", "long_name": "|x - z| at the end"}),
            "samples": ("member", col("samples"), {"units": "1"}),
            "fixes": ("member", col("fixes"), {"units": "1"}),
        },
        coords={"member": np.arange(len(scs)), "scenario": ("member", [s.to_json() for s in scs])},
    )
