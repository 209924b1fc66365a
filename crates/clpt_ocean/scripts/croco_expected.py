#!/usr/bin/env python3
"""Expected values for tests/croco.rs, computed from tests/data/croco_his.nc
with netCDF4-python and numpy, independently of clpt_ocean.

    python3 scripts/croco_expected.py > tests/data/croco_expected.json

For chosen interior rho points (j, i) whose 3x3 neighbourhood is water, at
both times, for the topmost level (s_rho index 2) and the mean of the three
levels: u and v averaged from their C-grid points to the rho point
(u[j, i-1], u[j, i]; v[j-1, i], v[j, i]), rotated by angle[j, i] to
east/north. Also the same at cell centres (the mean of the four corner
values at the last time, at the mean of the four corners' lon/lat, which is where the
bilinear map of the cell puts index (j+0.5, i+0.5)), and the land fraction
of the interior rho points (mask_rho == 0).
"""
import json
import sys

import netCDF4
import numpy as np

path = sys.argv[1] if len(sys.argv) > 1 else "tests/data/croco_his.nc"
d = netCDF4.Dataset(path)
d.set_auto_mask(False)
u = d["u"][:].astype(np.float64)  # (time, s_rho, eta_rho, xi_u)
v = d["v"][:].astype(np.float64)  # (time, s_rho, eta_v, xi_rho)
mask = d["mask_rho"][:].astype(np.float64)
angle = d["angle"][:].astype(np.float64)
lon = d["lon_rho"][:].astype(np.float64)
lat = d["lat_rho"][:].astype(np.float64)
times = d["time"][:].astype(np.float64)  # seconds, no reference date: since 1970
ny, nx = mask.shape


def east_north(k, level, j, i):
    """East/north at rho point (j, i); level is an index or 'mean'."""
    def comp(lv):
        ur = 0.5 * (u[k, lv, j, i - 1] + u[k, lv, j, i])
        vr = 0.5 * (v[k, lv, j - 1, i] + v[k, lv, j, i])
        return ur, vr
    if level == "mean":
        pairs = [comp(lv) for lv in range(u.shape[1])]
        ur = sum(p[0] for p in pairs) / len(pairs)
        vr = sum(p[1] for p in pairs) / len(pairs)
    else:
        ur, vr = comp(level)
    a = angle[j, i]
    return ur * np.cos(a) - vr * np.sin(a), ur * np.sin(a) + vr * np.cos(a), ur, vr


rng = np.random.default_rng(13)
nodes = []
while len(nodes) < 12:
    j = int(rng.integers(2, ny - 3))
    i = int(rng.integers(2, nx - 3))
    if mask[j - 1:j + 3, i - 1:i + 3].min() == 1 and (j, i) not in nodes:
        nodes.append((j, i))

out = {"node_values": [], "cell_centres": []}
for (j, i) in nodes:
    for k in range(len(times)):
        for level, layer in [(2, "surface"), ("mean", "depth-average")]:
            e, n, ug, vg = east_north(k, level, j, i)
            out["node_values"].append({
                "j": j, "i": i, "t_unix_s": float(times[k]), "layer": layer,
                "lat_deg": float(lat[j, i]), "lon_deg": float(lon[j, i]),
                "u_east_m_s": float(e), "v_north_m_s": float(n),
                "grid_speed_m_s": float(np.hypot(ug, vg)),
            })
    # Cell centre of the cell (j, i)-(j+1, i+1), surface level, last time (the first is all zero).
    corners = [(j, i), (j, i + 1), (j + 1, i), (j + 1, i + 1)]
    vals = [east_north(len(times) - 1, 2, jj, ii) for (jj, ii) in corners]
    out["cell_centres"].append({
        "j": j + 0.5, "i": i + 0.5, "t_unix_s": float(times[-1]),
        "lat_deg": float(np.mean([lat[c] for c in corners])),
        "lon_deg": float(np.mean([lon[c] for c in corners])),
        "u_east_m_s": float(np.mean([x[0] for x in vals])),
        "v_north_m_s": float(np.mean([x[1] for x in vals])),
    })
interior = mask[1:-1, 1:-1]
out["interior_land_fraction"] = float((interior < 0.5).mean())
out["interior_shape"] = list(interior.shape)
json.dump(out, sys.stdout, indent=1)
print()
