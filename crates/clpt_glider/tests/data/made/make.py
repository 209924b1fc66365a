#!/usr/bin/env python3
"""Makes the small NetCDF files of tests/ngdac.rs that exercise the reader's
edge cases and refusals, from the first synthetic profile in ../ngdac/.
Run from this directory (pip install netCDF4): python3 make.py

- nc4_copy.nc: the same profile written as NetCDF-4 (HDF5), time in hours
  since 2026-12-01T00:00:00Z;
- qc_flags.nc: lat_qc/lon_qc mark interior points interpolated (8), index 3
  bad (4), the ends good (1): fixes are the two ends, index 3 is skipped;
- deep_ends.nc: depth 5 m at both ends: no fix;
- uv_fill.nc: u and v are fill values: positions, no current, a warning;
- missing_lat.nc, partial_uv.nc (no v), unsorted_time.nc (times 4 and 5
  swapped), duplicate_time.nc (time 5 = time 4), all_fill.nc (lat and lon all
  fill values), lat_out_of_range.nc (lat[2] = 95 with no valid_max): refused.
"""
import netCDF4
import numpy

SRC = "../ngdac/synthglider-20261201T060000Z.nc"
src = netCDF4.Dataset(SRC)
src.set_auto_mask(False)
base = {name: numpy.array(src[name][...]) for name in src.variables}
attrs = {name: {k: src[name].getncattr(k) for k in src[name].ncattrs()} for name in src.variables}


def write(path, skip=(), change=None, extra=None, fmt="NETCDF3_CLASSIC", time_hours=False):
    data = {k: v.copy() for k, v in base.items()}
    if change:
        change(data)
    ds = netCDF4.Dataset(path, "w", format=fmt)
    ds.createDimension("time", len(data["time"]))
    ds.createDimension("traj_strlen", len(data["trajectory"]))
    for name, values in data.items():
        if name in skip:
            continue
        a = dict(attrs[name])
        fill = a.pop("_FillValue", None)
        dims = src[name].dimensions
        var = ds.createVariable(name, src[name].dtype, dims, fill_value=fill)
        if name == "time" and time_hours:
            a["units"] = "hours since 2026-12-01T00:00:00Z"
            values = (values - 1796083200.0) / 3600.0
        var.setncatts(a)
        var[...] = values
    for name, (dtype, values, a) in (extra or {}).items():
        var = ds.createVariable(name, dtype, ("time",), fill_value=a.pop("_FillValue", None))
        var.setncatts(a)
        var[...] = values
    ds.close()


qc_attrs = lambda: {"_FillValue": numpy.int8(-127), "flag_values": numpy.arange(10, dtype="i1")}
qc = numpy.full(12, 8, dtype="i1")
qc[0] = qc[-1] = 1
qc[3] = 4
write("nc4_copy.nc", fmt="NETCDF4", time_hours=True)
write("qc_flags.nc", extra={"lat_qc": ("i1", qc, qc_attrs()), "lon_qc": ("i1", qc, qc_attrs())})
write("deep_ends.nc", change=lambda d: d["depth"].__setitem__([0, -1], 5.0))
write("uv_fill.nc", change=lambda d: (d["u"].fill(-999.0), d["v"].fill(-999.0)))
write("missing_lat.nc", skip=("lat",))
write("partial_uv.nc", skip=("v",))


def swap(d):
    d["time"][[4, 5]] = d["time"][[5, 4]]


def dup(d):
    d["time"][5] = d["time"][4]


def no_valid_max(d):
    d["lat"][2] = 95.0


write("unsorted_time.nc", change=swap)
write("duplicate_time.nc", change=dup)
write("all_fill.nc", change=lambda d: (d["lat"].fill(-999.0), d["lon"].fill(-999.0)))
write("lat_out_of_range.nc", change=no_valid_max)
