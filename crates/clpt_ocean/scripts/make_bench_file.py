#!/usr/bin/env python3
"""Writes the ~20 MB NetCDF-4 file of benches/ocean.rs (not committed):

    python3 scripts/make_bench_file.py OUT.nc [HOURS]

HOURS (default 72) is the number of hourly times: 360 gives a ~100 MB file
(the browser timing of README's figures table).

A Copernicus-like layout (uo/vo int16 packed, scale 0.00061037, _FillValue
-32767, chunked (1, 1, 80, 100), deflate level 1 + shuffle) of the analytic
field of tests/analytic.rs plus seeded noise (so that it does not compress
away), hourly for 72 h (or HOURS) from 2026-12-01T00:00Z, 6 depths, a 0.01 degree grid of
220 x 260 nodes over Long Bay, with the same straight coast as land.
"""
import sys

import netCDF4
import numpy as np

out = sys.argv[1]
T = 12.4206012 * 3600.0
t0_h = 674_232.0  # 2026-12-01T00:00Z in hours since 1950-01-01
lats = 33.0 + 0.01 * np.arange(220)
lons = -79.9 + 0.01 * np.arange(260)
depths = np.array([0.494, 1.541, 2.646, 3.819, 5.078, 6.441])
times_h = t0_h + np.arange(int(sys.argv[2]) if len(sys.argv) > 2 else 72)
LON, LAT = np.meshgrid(lons, lats)
land = LAT - (33.5 + (LON + 79.2) * 0.45 / 0.8) > 0.0
rng = np.random.default_rng(2026)
scale = 0.0006103702

d = netCDF4.Dataset(out, "w", format="NETCDF4")
d.createDimension("time", None)
d.createDimension("depth", len(depths))
d.createDimension("latitude", len(lats))
d.createDimension("longitude", len(lons))
t = d.createVariable("time", "f8", ("time",))
t.units, t.calendar, t.standard_name = "hours since 1950-01-01 00:00:00", "gregorian", "time"
t[:] = times_h
z = d.createVariable("depth", "f4", ("depth",))
z.units, z.positive, z.standard_name = "m", "down", "depth"
z[:] = depths
la = d.createVariable("latitude", "f4", ("latitude",))
la.units, la.standard_name = "degrees_north", "latitude"
la[:] = lats
lo = d.createVariable("longitude", "f4", ("longitude",))
lo.units, lo.standard_name = "degrees_east", "longitude"
lo[:] = lons
vars_ = {}
for name, sn in [("uo", "eastward_sea_water_velocity"), ("vo", "northward_sea_water_velocity")]:
    v = d.createVariable(name, "i2", ("time", "depth", "latitude", "longitude"), zlib=True, complevel=1,
                         shuffle=True, chunksizes=(1, 1, 80, 100), fill_value=np.int16(-32767))
    v.scale_factor, v.add_offset, v.standard_name, v.units = np.float32(scale), np.float32(0.0), sn, "m s-1"
    v.set_auto_maskandscale(False)
    vars_[name] = v
for k, th in enumerate(times_h):
    ts = (th - t0_h) * 3600.0 + 1_796_083_200.0
    w, s = np.cos(2 * np.pi * ts / T), np.sin(2 * np.pi * ts / T)
    for iz, dz in enumerate(depths):
        f = 1.0 - dz / 200.0
        u = (0.10 + 0.05 * np.sin(np.radians(60.0 * (LON + 79.5))) + 0.12 * w) * f
        v = (-0.03 + 0.04 * np.cos(np.radians(90.0 * (LAT - 33.0))) + 0.05 * s) * f
        for name, val in [("uo", u), ("vo", v)]:
            packed = np.round(val / scale + rng.normal(0.0, 20.0, val.shape)).astype(np.int16)
            vars_[name][k, iz] = np.where(land, np.int16(-32767), packed)
d.close()
