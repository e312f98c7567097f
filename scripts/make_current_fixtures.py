#!/usr/bin/env python3
"""Writes the NetCDF current fixtures of `crates/environment/tests/data/` (and the mission
forecast of `configs/netcdf/`) in the layouts of the ocean-model products the planner reads.

No download is possible on the build machines, so these files stand in for real subsets: they
copy the dimension order, coordinate attributes, packing and fill values of

- CMEMS GLOBAL_ANALYSISFORECAST_PHY_001_024 as the Copernicus Marine toolbox's `subset`
  writes it (NetCDF-4, deflate, float32 `uo`/`vo` with `_FillValue` NaN, `time` in
  `seconds since 1970-01-01 00:00:00`, `depth` positive down);
- HYCOM GLBy0.08 as THREDDS NCSS serves it (NetCDF-3 64-bit offset, `water_u`/`water_v` as
  `short` with `scale_factor = 0.001`, `add_offset = 0`, `_FillValue = missing_value = -30000`,
  `time` in `hours since 2000-01-01 00:00:00`, 0–360 longitudes);
- an unusual but valid CF layout (NetCDF-3 classic: dimensions ordered (time, lat, lon, z),
  latitude descending, longitudes below -180, a height axis positive up, velocities in cm/s
  packed as `short` with an offset), to show that axes are found by attributes.

Every field is an analytic one whose coefficients are stored in the file's global attributes
(`analytic_u`, `analytic_v`, `analytic_origin`, `analytic_start`), so that a test can compare
what it reads with the formula without sharing constants with this script:

    q = c0 + c1*dlon + c2*dlat + c3*depth_m + c4*hours + c5*dlon*dlat

with `dlon`, `dlat` in degrees from `analytic_origin` and `hours` since `analytic_start`: a
field multilinear in the four coordinates, which bilinear/linear interpolation reproduces
exactly, so the read-back error anywhere is the storage's (half the packing step).

The mission forecast (`configs/netcdf/hook-passage-forecast.nc`) and its "analysis"
(`…-analysis.nc`, the truth of `configs/netcdf-mission.toml`) are a tidal stream through the
Hook Passage chart: not an ocean model's output, a field of the same shape and size.

Run: `pip install netCDF4 numpy && python3 scripts/make_current_fixtures.py` (from the
repository root). The files are committed; rerunning rewrites them identically except for the
NetCDF-4 file's HDF5 timestamps.
"""

import os

import numpy as np
from netCDF4 import Dataset

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATA = os.path.join(ROOT, "crates", "environment", "tests", "data")
CONFIGS = os.path.join(ROOT, "configs", "netcdf")

# The built-in Hook Passage chart's corners (its sidecar).
SW = (-20.225422206252244, 148.9297243312091)
NE = (-20.13559108875314, 149.02543082776089)
START = "2026-03-01T00:00:00Z"
# Seconds from 1970-01-01 and hours from 2000-01-01 to START.
START_UNIX = 1772323200.0
START_H2000 = (START_UNIX - 946684800.0) / 3600.0

U_COEF = [0.25, 1.5, -2.0, 0.002, 0.03, 40.0]
V_COEF = [-0.15, 0.8, 1.2, -0.0015, -0.02, -25.0]
ORIGIN = (148.9, -20.26)  # lon, lat


def analytic(coef, lon, lat, depth, hours):
    dlon, dlat = lon - ORIGIN[0], lat - ORIGIN[1]
    c = coef
    return c[0] + c[1] * dlon + c[2] * dlat + c[3] * depth + c[4] * hours + c[5] * dlon * dlat


def grid_values(coef, lons, lats, depths, hours):
    """Array (time, depth, lat, lon) of the analytic field."""
    t, z, y, x = np.meshgrid(hours, depths, lats, lons, indexing="ij")
    return analytic(coef, x, y, z, t)


def tag(ds, title):
    ds.Conventions = "CF-1.6"
    ds.title = title
    ds.source = "ARMSP-rs scripts/make_current_fixtures.py (analytic field, not model output)"
    ds.analytic_u = np.array(U_COEF)
    ds.analytic_v = np.array(V_COEF)
    ds.analytic_origin = np.array(ORIGIN)
    ds.analytic_start = START
    ds.analytic_formula = "c0 + c1*dlon + c2*dlat + c3*depth_m + c4*hours + c5*dlon*dlat"


def coord(ds, name, dim, values, dtype="f8", **attrs):
    v = ds.createVariable(name, dtype, (dim,))
    for k, a in attrs.items():
        setattr(v, k, a)
    v[:] = values
    return v


LONS = np.round(np.arange(148.90, 149.0601, 1.0 / 48.0), 6)  # 1/48 degree
LATS = np.round(np.arange(-20.26, -20.0999, 1.0 / 48.0), 6)
CMEMS_DEPTHS = np.array(
    [0.494025, 1.541375, 2.645669, 3.819495, 5.078224, 6.440614, 7.92956, 9.572997,
     11.405, 13.46714, 15.81007, 18.49556, 21.59882, 25.21141, 29.44473, 34.43415,
     40.34405, 47.37369, 55.76429, 65.80727, 77.85385, 92.32607, 109.7293])
HYCOM_DEPTHS = np.array(
    [0.0, 2.0, 4.0, 6.0, 8.0, 10.0, 12.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0, 50.0,
     60.0, 70.0, 80.0, 90.0, 100.0, 125.0])
HOURS = np.arange(-2.0, 5.0, 1.0)  # hourly, 2 h before to 4 h after the start


def cmems(path):
    ds = Dataset(path, "w", format="NETCDF4")
    tag(ds, "CMEMS GLOBAL_ANALYSISFORECAST_PHY_001_024 layout (hourly uo/vo)")
    for n, size in (("time", len(HOURS)), ("depth", len(CMEMS_DEPTHS)),
                    ("latitude", len(LATS)), ("longitude", len(LONS))):
        ds.createDimension(n, size)
    coord(ds, "time", "time", START_UNIX + HOURS * 3600.0, standard_name="time",
          long_name="Time", units="seconds since 1970-01-01 00:00:00", calendar="gregorian",
          axis="T")
    coord(ds, "depth", "depth", CMEMS_DEPTHS, "f4", standard_name="depth", long_name="Depth",
          units="m", positive="down", axis="Z")
    coord(ds, "latitude", "latitude", LATS, "f4", standard_name="latitude",
          long_name="Latitude", units="degrees_north", axis="Y")
    coord(ds, "longitude", "longitude", LONS, "f4", standard_name="longitude",
          long_name="Longitude", units="degrees_east", axis="X")
    # The coordinates as stored (float32), so that the analytic field is evaluated where the
    # reader will place the nodes.
    lons = np.float32(LONS).astype("f8")
    lats = np.float32(LATS).astype("f8")
    depths = np.float32(CMEMS_DEPTHS).astype("f8")
    for name, sn, coef in (("uo", "eastward_sea_water_velocity", U_COEF),
                           ("vo", "northward_sea_water_velocity", V_COEF)):
        v = ds.createVariable(name, "f4", ("time", "depth", "latitude", "longitude"),
                              zlib=True, complevel=1, fill_value=np.float32(np.nan))
        v.standard_name = sn
        v.units = "m s-1"
        v.long_name = sn.replace("_", " ").capitalize()
        v.valid_min = np.float32(-10.0)
        v.valid_max = np.float32(10.0)
        v[:] = grid_values(coef, lons, lats, depths, HOURS).astype("f4")
    ds.close()


def hycom(path):
    ds = Dataset(path, "w", format="NETCDF3_64BIT_OFFSET")
    tag(ds, "HYCOM GLBy0.08 THREDDS NCSS layout (water_u/water_v)")
    for n, size in (("time", len(HOURS)), ("depth", len(HYCOM_DEPTHS)), ("lat", len(LATS)),
                    ("lon", len(LONS))):
        ds.createDimension(n, size)
    coord(ds, "time", "time", START_H2000 + HOURS, long_name="Valid Time",
          units="hours since 2000-01-01 00:00:00", time_origin="2000-01-01 00:00:00",
          calendar="gregorian", axis="T")
    coord(ds, "depth", "depth", HYCOM_DEPTHS, long_name="Depth", standard_name="depth",
          units="m", positive="down", axis="Z")
    coord(ds, "lat", "lat", LATS, long_name="Latitude", standard_name="latitude",
          units="degrees_north", axis="Y")
    coord(ds, "lon", "lon", LONS % 360.0, long_name="Longitude", standard_name="longitude",
          units="degrees_east", modulo="360 degrees", axis="X")
    for name, sn, coef in (("water_u", "eastward_sea_water_velocity", U_COEF),
                           ("water_v", "northward_sea_water_velocity", V_COEF)):
        v = ds.createVariable(name, "i2", ("time", "depth", "lat", "lon"),
                              fill_value=np.int16(-30000))
        v.long_name = f"{sn.split('_')[0].capitalize()} Water Velocity"
        v.standard_name = sn
        v.units = "m/s"
        v.scale_factor = np.float32(0.001)
        v.add_offset = np.float32(0.0)
        v.missing_value = np.int16(-30000)
        v.NAVO_code = np.int8(17 if name == "water_u" else 18)
        v.set_auto_maskandscale(True)
        v[:] = grid_values(coef, LONS, LATS, HYCOM_DEPTHS, HOURS)
    ds.close()


def odd(path):
    """Axes by attributes only: (time, lat, lon, z) order, descending latitude, longitudes
    shifted by -360, heights positive up, cm/s packed as short with an offset."""
    ds = Dataset(path, "w", format="NETCDF3_CLASSIC")
    tag(ds, "unusual CF layout")
    lats_desc = LATS[::-1]
    heights = -np.array([0.0, 10.0, 40.0, 120.0])
    for n, size in (("t", len(HOURS)), ("y", len(LATS)), ("x", len(LONS)), ("z", 4)):
        ds.createDimension(n, size)
    coord(ds, "t", "t", HOURS * 60.0, units="minutes since 2026-03-01 10:00:00 +10:00",
          calendar="proleptic_gregorian")
    coord(ds, "y", "y", lats_desc, units="degrees_north")
    coord(ds, "x", "x", LONS - 360.0, units="degree_east")
    coord(ds, "z", "z", heights, units="m", positive="up")
    for name, sn, coef in (("east", "eastward_sea_water_velocity", U_COEF),
                           ("north", "northward_sea_water_velocity", V_COEF)):
        v = ds.createVariable(name, "i2", ("t", "y", "x", "z"), fill_value=np.int16(-32767))
        v.standard_name = sn
        v.units = "cm s-1"
        v.scale_factor = np.float32(0.01)
        v.add_offset = np.float32(5.0)
        v.set_auto_maskandscale(True)
        t, y, x, z = np.meshgrid(HOURS, lats_desc, LONS, -heights, indexing="ij")
        v[:] = 100.0 * analytic(coef, x, y, z, t)
    ds.close()


def holes(path):
    """The CMEMS layout with land (NaN) at the nodes inside a disc over water of the chart."""
    cmems(path)
    ds = Dataset(path, "a")
    lon, lat = np.meshgrid(np.float32(LONS).astype("f8"), np.float32(LATS).astype("f8"))
    land = (lon - 148.985) ** 2 + ((lat + 20.17) * 1.0) ** 2 < 0.012 ** 2
    for name in ("uo", "vo"):
        a = ds[name][:]
        a[:, :, land] = np.nan
        ds[name][:] = a
    ds.close()


def small(path):
    """The HYCOM layout over a box that misses the chart's east part."""
    ds = Dataset(path, "w", format="NETCDF3_64BIT_OFFSET")
    tag(ds, "HYCOM layout over part of the chart")
    lons = LONS[LONS <= 148.99]
    for n, size in (("time", len(HOURS)), ("depth", 3), ("lat", len(LATS)), ("lon", len(lons))):
        ds.createDimension(n, size)
    coord(ds, "time", "time", START_H2000 + HOURS, units="hours since 2000-01-01 00:00:00",
          calendar="gregorian", axis="T")
    coord(ds, "depth", "depth", [0.0, 50.0, 150.0], units="m", positive="down", axis="Z")
    coord(ds, "lat", "lat", LATS, units="degrees_north", axis="Y")
    coord(ds, "lon", "lon", lons, units="degrees_east", axis="X")
    for name, coef in (("water_u", U_COEF), ("water_v", V_COEF)):
        v = ds.createVariable(name, "i2", ("time", "depth", "lat", "lon"),
                              fill_value=np.int16(-30000))
        v.units = "m/s"
        v.scale_factor = np.float32(0.001)
        v.add_offset = np.float32(0.0)
        v.set_auto_maskandscale(True)
        v[:] = grid_values(coef, lons, LATS, [0.0, 50.0, 150.0], HOURS)
    ds.close()


def tidal(path, phase_h, gain, title):
    """A semi-diurnal tidal stream along the Hook Passage (north-west to south-east), strongest
    mid-passage, decaying with depth; hourly from 2 h before the start to 6 h after."""
    ds = Dataset(path, "w", format="NETCDF4")
    ds.Conventions = "CF-1.6"
    ds.title = title
    ds.source = "ARMSP-rs scripts/make_current_fixtures.py (analytic tidal stream, not model output)"
    lons = np.round(np.arange(148.92, 149.0401, 0.01), 6)
    lats = np.round(np.arange(-20.235, -20.1249, 0.01), 6)
    depths = CMEMS_DEPTHS
    hours = np.arange(-2.0, 7.0, 1.0)
    for n, size in (("time", len(hours)), ("depth", len(depths)), ("latitude", len(lats)),
                    ("longitude", len(lons))):
        ds.createDimension(n, size)
    coord(ds, "time", "time", START_UNIX + hours * 3600.0, standard_name="time",
          units="seconds since 1970-01-01 00:00:00", calendar="gregorian", axis="T")
    coord(ds, "depth", "depth", depths, "f4", standard_name="depth", units="m",
          positive="down", axis="Z")
    coord(ds, "latitude", "latitude", lats, "f4", standard_name="latitude",
          units="degrees_north", axis="Y")
    coord(ds, "longitude", "longitude", lons, "f4", standard_name="longitude",
          units="degrees_east", axis="X")
    t, z, y, x = np.meshgrid(hours, depths, lats, lons, indexing="ij")
    # Along-passage unit vector (towards the south-east) and a cross-passage profile.
    ax, ay = np.cos(np.radians(-35.0)), np.sin(np.radians(-35.0))
    cx, cy = 148.975, -20.18
    across = (-(x - cx) * ay + (y - cy) * ax) / 0.04
    strength = gain * (0.75 * np.sin(2 * np.pi * (t - phase_h) / 12.42) + 0.1)
    profile = np.exp(-across ** 2) * np.exp(-z / 80.0) + 0.2
    speed = strength * profile
    u = speed * ax - 0.05 * np.sin(2 * np.pi * (x - cx) / 0.08)
    v = speed * ay + 0.05 * np.cos(2 * np.pi * (y - cy) / 0.08)
    for name, sn, val in (("uo", "eastward_sea_water_velocity", u),
                          ("vo", "northward_sea_water_velocity", v)):
        var = ds.createVariable(name, "f4", ("time", "depth", "latitude", "longitude"),
                                zlib=True, complevel=4, fill_value=np.float32(np.nan))
        var.standard_name = sn
        var.units = "m s-1"
        var[:] = val.astype("f4")
    ds.close()


def main():
    os.makedirs(DATA, exist_ok=True)
    os.makedirs(CONFIGS, exist_ok=True)
    cmems(os.path.join(DATA, "cmems-analytic.nc"))
    hycom(os.path.join(DATA, "hycom-analytic.nc"))
    odd(os.path.join(DATA, "odd-layout.nc"))
    holes(os.path.join(DATA, "cmems-land.nc"))
    small(os.path.join(DATA, "hycom-partial.nc"))
    tidal(os.path.join(CONFIGS, "hook-passage-forecast.nc"), 0.0, 1.0,
          "Hook Passage tidal stream: forecast")
    tidal(os.path.join(CONFIGS, "hook-passage-analysis.nc"), 0.4, 1.15,
          "Hook Passage tidal stream: analysis (24 min later, 15 % stronger)")
    for d in (DATA, CONFIGS):
        for f in sorted(os.listdir(d)):
            if f.endswith(".nc"):
                print(f"{os.path.join(d, f)}: {os.path.getsize(os.path.join(d, f))} bytes")


if __name__ == "__main__":
    main()
