#!/usr/bin/env python3
"""Writes the small synthetic NetCDF files of tests/ (netCDF4-python + numpy):

    python3 scripts/make_test_files.py tests/data

- projected.nc: a projected grid (x/y in km, rotated 30 degrees from east)
  with 2-D latitude/longitude, grid-relative x_/y_sea_water_velocity of the
  analytic field of tests/analytic.rs at z = 0, one time (a steady field), no
  `angle` variable, and a grid_mapping whose attributes are wrong on purpose.
- packed_mask.nc: int16 packed u/v whose missing_value (1e37) the packed type
  cannot hold, land cells holding 0, land known only from `mask`
  (flag_meanings "land sea").
- zstd.nc: uo/vo compressed with the Zstandard filter (HDF5 id 32015), which
  the reader does not have.
- empty_time.nc: uo/vo with an unlimited time dimension of 0 records.
- cgrid_exact.nc, cgrid_rho_sized.nc: ROMS-like C-grids (rho grid rotated
  0.3 rad from east, `angle`, `mask_rho`) with staggered lon_u/lat_u/lon_v/
  lat_v all zero, grid-relative u at u-points and v at v-points of a field
  linear in lon/lat; u one column and v one row short of the rho grid
  (exact), or as large as the rho grid with dimensions named xi_u/eta_v
  (rho-sized, the last column/row unused).
"""
import os
import sys

import netCDF4
import numpy as np

out = sys.argv[1] if len(sys.argv) > 1 else "tests/data"
T = 12.4206012 * 3600.0
T0 = 1_796_083_200.0  # 2026-12-01T00:00:00Z


def analytic(t, lat, lon):
    w, s = np.cos(2 * np.pi * t / T), np.sin(2 * np.pi * t / T)
    u = 0.10 + 0.05 * np.sin(np.radians(60.0 * (lon + 79.5))) + 0.12 * w
    v = -0.03 + 0.04 * np.cos(np.radians(90.0 * (lat - 33.0))) + 0.05 * s
    return u, v


def land(lat, lon):
    return lat - (33.5 + (lon + 79.2) * 0.45 / 0.8) > 0.0


# --- projected.nc
R = 6_371_000.0
lat0, lon0, theta = 33.5, -78.75, np.radians(30.0)
x = np.arange(-30.0, 30.01, 3.0)  # km
y = np.arange(-24.0, 24.01, 3.0)
X, Y = np.meshgrid(x * 1000.0, y * 1000.0)
east = X * np.cos(theta) - Y * np.sin(theta)
north = X * np.sin(theta) + Y * np.cos(theta)
lat = lat0 + np.degrees(north / R)
lon = lon0 + np.degrees(east / (R * np.cos(np.radians(lat0))))
# Direction of the x axis from east at each node (lat/lon are linear in x):
# d(east)/dx on the sphere at the node is cos(theta) * cos(lat) / cos(lat0).
alpha = np.arctan2(np.sin(theta), np.cos(theta) * np.cos(np.radians(lat)) / np.cos(np.radians(lat0)))
ue, vn = analytic(T0, lat, lon)
ux = ue * np.cos(alpha) + vn * np.sin(alpha)
vy = -ue * np.sin(alpha) + vn * np.cos(alpha)
d = netCDF4.Dataset(os.path.join(out, "projected.nc"), "w", format="NETCDF3_CLASSIC")
d.createDimension("time", None)
d.createDimension("y", len(y))
d.createDimension("x", len(x))
t = d.createVariable("time", "f8", ("time",))
t.units, t.calendar = "days since 2026-12-01 00:00:00", "proleptic_gregorian"
t[0] = 0.0
xv = d.createVariable("x", "f8", ("x",))
xv.units, xv.standard_name = "km", "projection_x_coordinate"
xv[:] = x
yv = d.createVariable("y", "f8", ("y",))
yv.units, yv.standard_name = "km", "projection_y_coordinate"
yv[:] = y
la = d.createVariable("latitude", "f8", ("y", "x"))
la.units, la.standard_name = "degrees_north", "latitude"
la[:] = lat
lo = d.createVariable("longitude", "f8", ("y", "x"))
lo.units, lo.standard_name = "degrees_east", "longitude"
lo[:] = lon
gm = d.createVariable("stereographic", "i4", ())
gm.grid_mapping_name = "polar_stereographic"
gm.straight_vertical_longitude_from_pole = 45.0  # contradicts the lat/lon on purpose
for name, sn, data in [("u", "x_sea_water_velocity", ux), ("v", "y_sea_water_velocity", vy)]:
    var = d.createVariable(name, "f4", ("time", "y", "x"), fill_value=np.float32(-9999.0))
    var.standard_name, var.units, var.grid_mapping = sn, "m s-1", "stereographic"
    var.coordinates = "latitude longitude"
    var[0] = np.where(land(lat, lon), -9999.0, data)
d.close()

# --- packed_mask.nc
lats = np.arange(33.0, 34.001, 0.1)
lons = np.arange(-79.5, -77.999, 0.1)
LON, LAT = np.meshgrid(lons, lats)
d = netCDF4.Dataset(os.path.join(out, "packed_mask.nc"), "w", format="NETCDF3_CLASSIC")
d.createDimension("time", 2)
d.createDimension("lat", len(lats))
d.createDimension("lon", len(lons))
t = d.createVariable("time", "f8", ("time",))
t.units = "seconds since 2026-12-01T00:00:00Z"
t[:] = [0.0, 3600.0]
d.createVariable("lat", "f8", ("lat",))[:] = lats
d["lat"].units = "degrees_north"
d.createVariable("lon", "f8", ("lon",))[:] = lons
d["lon"].units = "degrees_east"
m = d.createVariable("mask", "i1", ("lat", "lon"))
m.flag_values = np.array([0, 1], dtype="i1")
m.flag_meanings = "land sea"
m[:] = np.where(land(LAT, LON), 0, 1)
scale = 0.0005
for k, (name, comp) in enumerate([("u", 0), ("v", 1)]):
    var = d.createVariable(name, "i2", ("time", "lat", "lon"))
    var.set_auto_scale(False)
    var.set_auto_mask(False)
    var.scale_factor = np.float32(scale)
    var.add_offset = np.float32(0.0)
    var.missing_value = np.float32(1e37)  # cannot be held by int16: masks nothing
    for i, tt in enumerate([0.0, 3600.0]):
        vals = analytic(T0 + tt, LAT, LON)[comp]
        packed = np.round(vals / scale).astype("i2")
        var[i] = np.where(land(LAT, LON), 0, packed)
d.close()

# --- zstd.nc and empty_time.nc
for fname, n_times, comp in [("zstd.nc", 2, dict(compression="zstd")), ("empty_time.nc", 0, {})]:
    d = netCDF4.Dataset(os.path.join(out, fname), "w", format="NETCDF4")
    d.createDimension("time", None)
    d.createDimension("latitude", 4)
    d.createDimension("longitude", 5)
    t = d.createVariable("time", "f8", ("time",))
    t.units = "hours since 1950-01-01"
    d.createVariable("latitude", "f4", ("latitude",))[:] = np.arange(4) * 0.1 + 33.0
    d["latitude"].units = "degrees_north"
    d.createVariable("longitude", "f4", ("longitude",))[:] = np.arange(5) * 0.1 - 79.0
    d["longitude"].units = "degrees_east"
    for name, sn in [("uo", "eastward_sea_water_velocity"), ("vo", "northward_sea_water_velocity")]:
        var = d.createVariable(name, "f4", ("time", "latitude", "longitude"), **comp)
        var.standard_name = sn
        for i in range(n_times):
            var[i] = np.full((4, 5), 0.1 * (i + 1), dtype="f4")
    for i in range(n_times):
        t[i] = 672_000.0 + i
    d.close()

# --- cgrid_exact.nc and cgrid_rho_sized.nc
A = 0.3  # the grid's x axis, radians counter-clockwise from east
NY, NX = 12, 14
DX_M = 2000.0


def node_lonlat(j, i):
    east = (i * np.cos(A) - j * np.sin(A)) * DX_M
    north = (i * np.sin(A) + j * np.cos(A)) * DX_M
    return lon0 + np.degrees(east / (R * np.cos(np.radians(lat0)))), lat0 + np.degrees(north / R)


def linear_field(lon, lat):
    return 0.1 + 0.5 * (lon - lon0), -0.05 + 0.3 * (lat - lat0)


for fname, rho_sized in [("cgrid_exact.nc", False), ("cgrid_rho_sized.nc", True)]:
    d = netCDF4.Dataset(os.path.join(out, fname), "w", format="NETCDF3_64BIT_OFFSET")
    nxu = NX if rho_sized else NX - 1
    nyv = NY if rho_sized else NY - 1
    d.createDimension("time", 1)
    d.createDimension("eta_rho", NY)
    d.createDimension("xi_rho", NX)
    d.createDimension("xi_u", nxu)
    d.createDimension("eta_v", nyv)
    t = d.createVariable("ocean_time", "f8", ("time",))
    t.units = "seconds since 2026-12-01 00:00:00"
    t[0] = 0.0
    J, I = np.mgrid[0:NY, 0:NX].astype(float)
    lo, la = node_lonlat(J, I)
    for name, data in [("lon_rho", lo), ("lat_rho", la)]:
        v = d.createVariable(name, "f8", ("eta_rho", "xi_rho"))
        v.units = "degree_east" if name.startswith("lon") else "degree_north"
        v[:] = data
    for name, dims in [("lon_u", ("eta_rho", "xi_u")), ("lat_u", ("eta_rho", "xi_u")),
                       ("lon_v", ("eta_v", "xi_rho")), ("lat_v", ("eta_v", "xi_rho"))]:
        d.createVariable(name, "f8", dims)[:] = 0.0  # all zero, as some subsetting tools leave them
    ang = d.createVariable("angle", "f8", ("eta_rho", "xi_rho"))
    ang.units = "radians"
    ang[:] = A
    m = d.createVariable("mask_rho", "f8", ("eta_rho", "xi_rho"))
    m.option_0, m.option_1 = "land", "water"
    mask = np.ones((NY, NX))
    mask[NY - 3:, :3] = 0.0
    m[:] = mask
    # u at (j, i + 1/2), v at (j + 1/2, i): grid-relative components of the linear field.
    Ju, Iu = np.mgrid[0:NY, 0:nxu].astype(float)
    ue, vn = linear_field(*node_lonlat(Ju, Iu + 0.5))
    Jv, Iv = np.mgrid[0:nyv, 0:NX].astype(float)
    ve, vv = linear_field(*node_lonlat(Jv + 0.5, Iv))
    u = d.createVariable("u", "f4", ("time", "eta_rho", "xi_u"))
    u.standard_name = "sea_water_x_velocity_at_u_location"
    u[0] = ue * np.cos(A) + vn * np.sin(A)
    v = d.createVariable("v", "f4", ("time", "eta_v", "xi_rho"))
    v.standard_name = "sea_water_y_velocity_at_v_location"
    v[0] = -ve * np.sin(A) + vv * np.cos(A)
    d.close()

# two_pairs.nc: two velocity pairs on one 1-D lon/lat grid over Long Bay, so a
# user can choose between them: uo/vo (standard names, the discovered pair)
# = (0.10, 0.00) m/s everywhere, and water_u/water_v (by name) = (0.00, 0.20)
# m/s; one time, 2026-12-01T00:00Z; no land.
d = netCDF4.Dataset(f"{out}/two_pairs.nc", "w", format="NETCDF3_CLASSIC")
d.createDimension("time", 1)
d.createDimension("lat", 12)
d.createDimension("lon", 14)
t = d.createVariable("time", "f8", ("time",))
t.units = "seconds since 2026-12-01 00:00:00"
t[:] = [0.0]
la = d.createVariable("lat", "f8", ("lat",))
la.units = "degrees_north"
la[:] = 33.0 + 0.05 * np.arange(12)
lo = d.createVariable("lon", "f8", ("lon",))
lo.units = "degrees_east"
lo[:] = -78.9 + 0.05 * np.arange(14)
for name, sn, value in [("uo", "eastward_sea_water_velocity", 0.10), ("vo", "northward_sea_water_velocity", 0.0),
                        ("water_u", None, 0.0), ("water_v", None, 0.20)]:
    v = d.createVariable(name, "f4", ("time", "lat", "lon"))
    v.units = "m s-1"
    if sn:
        v.standard_name = sn
    v[:] = np.full((1, 12, 14), value)
d.close()

# lake_tahoe.nc: a lake model's surface current over Lake Tahoe (California/
# Nevada), whose water Natural Earth's 1:10m land covers (its land polygons
# do not cut out lakes): so the app finds no start that is water by both
# sources, and the user can take the model's mask alone. Synthetic: a
# uniform (0.05, 0.02) m/s inside an ellipse about the lake (centre 39.09 N,
# 120.04 W, semi-axes 0.15 deg of latitude and 0.09 deg of longitude), land
# (the fill value) outside; 0.01 deg grid; two times 6 h apart from
# 2026-12-01T00:00Z.
lats = 38.90 + 0.01 * np.arange(39)
lons = -120.16 + 0.01 * np.arange(25)
LON, LAT = np.meshgrid(lons, lats)
inside = ((LAT - 39.09) / 0.15) ** 2 + ((LON + 120.04) / 0.09) ** 2 <= 1.0
d = netCDF4.Dataset(f"{out}/lake_tahoe.nc", "w", format="NETCDF3_CLASSIC")
d.createDimension("time", 2)
d.createDimension("lat", len(lats))
d.createDimension("lon", len(lons))
t = d.createVariable("time", "f8", ("time",))
t.units = "hours since 2026-12-01 00:00:00"
t[:] = [0.0, 6.0]
la = d.createVariable("lat", "f8", ("lat",))
la.units = "degrees_north"
la[:] = lats
lo = d.createVariable("lon", "f8", ("lon",))
lo.units = "degrees_east"
lo[:] = lons
for name, sn, value in [("u", "eastward_sea_water_velocity", 0.05), ("v", "northward_sea_water_velocity", 0.02)]:
    v = d.createVariable(name, "f4", ("time", "lat", "lon"), fill_value=np.float32(-9999.0))
    v.units = "m s-1"
    v.standard_name = sn
    v[:] = np.where(inside, np.float32(value), np.float32(-9999.0))[None].repeat(2, axis=0)
d.close()
