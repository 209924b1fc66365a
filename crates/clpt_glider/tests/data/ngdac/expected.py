#!/usr/bin/env python3
"""Independent reading of the NGDAC test files with netCDF4-python.

Prints (to stdout) the JSON that `tests/ngdac.rs` compares the Rust reader with:
every valid position, the surfacing fixes by the rule of docs/glider-files.md
(no lat_qc/lon_qc in these files, so: the first and the last valid position of
each file, kept when `depth` there is at most 1 m), and each file's
depth-averaged current. Run it from this directory:

    pip install netCDF4
    python3 expected.py > expected.json
"""
import glob
import json
import math

import netCDF4
import numpy

SURFACE_DEPTH_M = 1.0


def values(var):
    """A variable's values as floats, None where masked (fill value)."""
    var.set_auto_maskandscale(True)
    data = var[...]
    flat = numpy.ma.getdata(data).ravel()
    mask = numpy.ma.getmaskarray(data).ravel()
    return [None if m or not math.isfinite(float(x)) else float(x) for x, m in zip(flat, mask)]


files = []
positions, fixes, currents = [], [], []
for path in sorted(glob.glob("*.nc")):
    ds = netCDF4.Dataset(path)
    assert ds["time"].units == "seconds since 1970-01-01T00:00:00Z"
    t, lat, lon, depth = (values(ds[v]) for v in ("time", "lat", "lon", "depth"))
    valid = [i for i in range(len(t)) if None not in (t[i], lat[i], lon[i])]
    pos = [{"t_unix_s": t[i], "lat_deg": lat[i], "lon_deg": lon[i]} for i in valid]
    positions += pos
    for k in sorted({0, len(valid) - 1}):
        d = depth[valid[k]]
        if d is None or d <= SURFACE_DEPTH_M:
            fixes.append(pos[k])
    uv = [values(ds[v])[0] for v in ("time_uv", "lat_uv", "lon_uv", "u", "v")]
    if None not in uv:
        currents.append(dict(zip(["t_unix_s", "lat_deg", "lon_deg", "u_m_s", "v_m_s"], uv)))
    files.append(path)

print(json.dumps({"files": files, "positions": positions, "fixes": fixes, "currents": currents}, indent=1))
