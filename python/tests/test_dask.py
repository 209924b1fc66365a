"""clpt.dask on a LocalCluster of 2 single-threaded worker processes: the
map equals the single-process map value for value; a sweep equals simulate()."""

import json

import numpy as np
import pytest

import clpt

distributed = pytest.importorskip("distributed")
import clpt.dask as cd  # noqa: E402

EXTENT = (-20000.0, 20000.0, -15000.0, 15000.0)


@pytest.fixture(scope="module")
def client():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as c:
            yield c


@pytest.mark.parametrize("metric", ["error-at-arrival", "linear-2sigma"])
def test_map_on_the_cluster_equals_the_local_map(client, metric):
    s = clpt.preset("simulation-1")
    cells = (40, 30)
    local = clpt.predictability_map(s, cells=cells, extent_m=EXTENT, metric=metric)
    arr, label = cd.predictability_map_graph(s, cells=cells, extent_m=EXTENT, metric=metric, tile_rows=7)
    assert arr.numblocks[0] == 5  # 30 rows in tiles of 7: 7, 7, 7, 7, 2
    on_dask = cd.predictability_map(s, cells=cells, extent_m=EXTENT, metric=metric, tile_rows=7, client=client)
    assert np.array_equal(on_dask.values, local.values, equal_nan=True)
    assert on_dask.attrs["long_name"] == local.attrs["long_name"] == label
    assert np.array_equal(on_dask.x_m.values, local.x_m.values)


def test_sweep_equals_simulate(client):
    base = clpt.preset("simulation-1")
    scenarios = [base.replace(bias={"velocity": [b, -0.0083]}) for b in (-0.08, -0.04, 0.0, 0.04)]
    out = cd.sweep(scenarios, client=client)
    assert out.sizes["member"] == 4
    for i, s in enumerate(scenarios):
        summary = json.loads(clpt.simulate(s).attrs["summary"])
        assert out.final_err_obs_m.values[i] == summary["final_err_obs_m"]
        want = summary["arrival_virtual_s"]
        got = out.arrival_virtual_s.values[i]
        assert (np.isnan(got) and want is None) or got == want
    # More bias, more error at the end (the bias is along the glider's path).
    assert out.final_err_obs_m.values[2] < out.final_err_obs_m.values[0]


def test_bad_tiles_and_open_models_are_refused():
    s = clpt.preset("simulation-1")
    with pytest.raises(clpt.ClptError, match="tile_rows"):
        cd.predictability_map_graph(s, cells=(4, 4), extent_m=EXTENT, tile_rows=0)
    with pytest.raises(clpt.ClptError, match="models"):
        cd.predictability_map_graph(s, cells=(4, 4), extent_m=EXTENT, models={"m": object()})
