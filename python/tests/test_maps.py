"""predictability_map() and ensemble(): `clpt map`'s values; the Monte Carlo members behind mc-p95."""

import numpy as np
import pytest

import clpt
from conftest import clpt_cli, close

EXTENT = (-20000.0, 20000.0, -15000.0, 15000.0)


def cli_map(tmp_path, s, cells, extent, *extra):
    p = tmp_path / "s.json"
    p.write_text(s.to_json())
    text = clpt_cli("map", p, "--cells", f"{cells[0]}x{cells[1]}", "--extent", ",".join(map(str, extent)),
                    "--threads", "1", *extra)
    rows = [line.split(",") for line in text.splitlines()[2:]]
    xs = np.array([float(r[0]) for r in rows])
    ys = np.array([float(r[1]) for r in rows])
    vs = np.array([float(r[2]) if r[2] else np.nan for r in rows])
    return xs, ys, vs


@pytest.mark.parametrize(
    "name, metric, extra",
    [
        ("simulation-1", "error-at-arrival", []),
        ("simulation-2", "error-at:10", ["--metric", "error-at:10"]),
        ("simulation-1", "linear-2sigma", ["--metric", "linear-2sigma", "--bias-std-m-s", "0.03"]),
    ],
)
def test_equals_clpt_map(tmp_path, name, metric, extra):
    s = clpt.preset(name)
    cells = (9, 7)
    xs, ys, vs = cli_map(tmp_path, s, cells, EXTENT, *extra)
    std = 0.03 if "0.03" in extra else 0.02
    m = clpt.predictability_map(s, cells=cells, extent_m=EXTENT, metric=metric, bias_std_m_s=std)
    assert m.dims == ("y_m", "x_m") and m.shape == (7, 9)
    close(m.values.ravel(), vs, rel=1e-9)
    close(np.broadcast_to(m.x_m.values, (7, 9)).ravel(), xs, rel=1e-12)
    close(np.broadcast_to(m.y_m.values[:, None], (7, 9)).ravel(), ys, rel=1e-12)
    assert m.attrs["units"] == "m"
    assert "lat_deg" in m.coords  # the presets have an origin


def test_threads_do_not_change_values():
    s = clpt.preset("simulation-1")
    one = clpt.predictability_map(s, cells=(64, 40), extent_m=EXTENT)
    two = clpt.predictability_map(s, cells=(64, 40), extent_m=EXTENT, threads=2)
    assert np.array_equal(one.values, two.values, equal_nan=True)


def test_goal_maps_and_bad_input():
    s = clpt.preset("simulation-1")
    g = clpt.predictability_map(s, cells=(5, 4), extent_m=EXTENT, vary="goal")
    assert np.isfinite(g.values).any()
    with pytest.raises(clpt.ClptError, match="metric"):
        clpt.predictability_map(s, cells=(5, 4), extent_m=EXTENT, metric="nope")
    with pytest.raises(clpt.ClptError, match="at_h"):
        clpt.predictability_map(s, cells=(5, 4), extent_m=EXTENT, metric="mc-p95")
    with pytest.raises(clpt.ClptError, match="cells"):
        clpt.predictability_map(s, cells=(0, 4), extent_m=EXTENT)
    with pytest.raises(clpt.ClptError, match="vary"):
        clpt.predictability_map(s, cells=(5, 4), extent_m=EXTENT, vary="sideways")


def test_ensemble_is_the_mc_p95_metric(tmp_path):
    """The 95th percentile over the ensemble's members of |x_i − (z + M f)|,
    computed here from the members, equals the mc-p95 map cell at the start."""
    s = clpt.preset("simulation-1")
    sx, sy = s.to_dict()["start"]
    at_h = 10.0
    ens = clpt.ensemble(s, members=300, bias_std_m_s=0.02, seed=7, at_h=at_h)
    run = clpt.simulate(s)
    k = int(np.argmin(np.abs(run.time.values - at_h * 3600)))
    assert ens.time.values[0] == run.time.values[k]
    px, py = run.predicted_x_m.values[k], run.predicted_y_m.values[k]
    d = np.sort(np.hypot(ens.x_m.values[0] - px, ens.y_m.values[0] - py))
    p95 = d[int(np.ceil(0.95 * d.size)) - 1]
    cell = clpt.predictability_map(s, cells=(1, 1), extent_m=(sx - 1, sx + 1, sy - 1, sy + 1),
                                   metric="mc-p95", at_h=at_h, members=300, seed=7, bias_std_m_s=0.02)
    close(cell.values.ravel(), [p95], rel=1e-9)
    _, _, cli = cli_map(tmp_path, s, (1, 1), (sx - 1, sx + 1, sy - 1, sy + 1), "--metric", "mc-p95:10",
                        "--members", "300", "--seed", "7", "--bias-std-m-s", "0.02")
    close(cli, [p95], rel=1e-9)
    # The draws are N(f, σ² I) about the scenario's bias.
    f = s.to_dict()["bias"]["velocity"]
    assert abs(ens.bias_east_m_s.mean() - f[0]) < 4 * 0.02 / np.sqrt(300)
    assert abs(ens.bias_north_m_s.std() - 0.02) < 0.004
    close(ens.virtual_x_m.values, [run.virtual_x_m.values[k]])


def test_with_the_coastline_equals_clpt_map_land(tmp_path):
    """Cells on land have no value, in the package as in `clpt map --land`."""
    from conftest import ROOT

    land = ROOT / "assets" / "coast" / "land-10m.bin"
    s = clpt.preset("simulation-1")
    extent = (-70000.0, -20000.0, 0.0, 50000.0)  # reaches the coast north-west of Long Bay
    _, _, want = cli_map(tmp_path, s, (12, 12), extent, "--metric", "error-at:5", "--land", land)
    m = clpt.predictability_map(s, cells=(12, 12), extent_m=extent, metric="error-at:5", land=land)
    close(m.values.ravel(), want, rel=1e-9)
    without = clpt.predictability_map(s, cells=(12, 12), extent_m=extent, metric="error-at:5")
    assert np.isfinite(without.values).all(), "every start has an error at 5 h without land"
    assert 0 < np.isnan(m.values).sum() < m.size, "some starts are on land, some in the water"
