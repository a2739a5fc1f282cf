"""Tests of the ERA5 pressure-level reader (rtraj_cli.io.weather_reanalysis).

The NetCDF 3 file is the real ERA5 download of the Bella Lui launch day (tests/data/weather/,
SOURCES.md): the expected values are read here from the file with scipy directly, unpacked
and interpolated by hand. The NetCDF 4 files, in the newer CDS layout (valid_time,
pressure_level), are written by the tests with h5py, from fields linear in latitude and
longitude, which bilinear interpolation reproduces exactly.
"""

import math
import sys
from datetime import UTC, datetime, timedelta, timezone
from pathlib import Path

import numpy as np
import pytest
from scipy.io import netcdf_file

from rtraj_cli.errors import InputError
from rtraj_cli.io.weather_files import read_reanalysis as read_reanalysis_from_weather_files
from rtraj_cli.io.weather_reanalysis import read_reanalysis
from rtraj_cli.physics.gravity import earth_radius, geopotential_altitude

ERA5 = Path(__file__).parents[1] / "data" / "weather" / "bella_lui_weather_data_ERA5.nc"
LAUNCH = datetime(2020, 2, 22, 13, tzinfo=UTC)
LATITUDE, LONGITUDE = 47.213476, 9.003336  # the Bella Lui pad [deg]
G0 = 9.80665  # [m/s^2]


def _error(path, time=LAUNCH, latitude=LATITUDE, longitude=LONGITUDE):
    with pytest.raises(InputError) as info:
        read_reanalysis(path, time, latitude, longitude)
    message = str(info.value)
    assert message.startswith(str(path)) and "\n" not in message
    assert info.value.exit_code == 2
    return message


# ---------------------------------------------------------------- the real file (NetCDF 3)


def _by_hand(name, level_hpa):
    """Return a variable at the pad, 13:00 UTC, one level: read, unpacked, interpolated here."""
    with netcdf_file(ERA5, "r", mmap=False) as f:
        hours = (LAUNCH.replace(tzinfo=None) - datetime(1900, 1, 1)) / timedelta(hours=1)
        k = list(f.variables["time"].data).index(hours)
        m = list(f.variables["level"].data).index(level_hpa)
        lat, lon = list(f.variables["latitude"].data), list(f.variables["longitude"].data)
        var = f.variables[name]
        cell = {
            (a, b): var.data[k, m, lat.index(a), lon.index(b)] * var.scale_factor + var.add_offset
            for a in (47.0, 47.25)
            for b in (9.0, 9.25)
        }
    north, east = (LATITUDE - 47.0) / 0.25, (LONGITUDE - 9.0) / 0.25
    return (
        (1 - north) * (1 - east) * cell[47.0, 9.0]
        + (1 - north) * east * cell[47.0, 9.25]
        + north * (1 - east) * cell[47.25, 9.0]
        + north * east * cell[47.25, 9.25]
    )


@pytest.fixture(scope="module")
def bella_lui():
    return read_reanalysis(ERA5, LAUNCH, LATITUDE, LONGITUDE)


def test_the_launch_hour_at_the_pad(bella_lui):
    profile = bella_lui
    assert profile.altitude.size == 14
    assert np.all(np.diff(profile.altitude) > 0)
    # sorted by altitude, the pressures fall from 1000 to 600 hPa
    assert profile.pressure[0] == 100000.0 and profile.pressure[-1] == 60000.0
    assert np.all(np.diff(profile.pressure) < 0)
    assert profile.description == ("ERA5 2020-02-22 13:00 UTC at 47.2135 N 9.0033 E (grid points at latitude 47 "
                                   "and 47.25 deg, longitude 9 and 9.25 deg), 14 pressure levels")
    assert profile.source == str(ERA5)


@pytest.mark.parametrize("level_hpa", [1000, 850, 600])
def test_values_against_the_file_read_by_hand(bella_lui, level_hpa):
    (i,) = np.flatnonzero(bella_lui.pressure == level_hpa * 100.0)
    assert bella_lui.wind_east[i] == pytest.approx(_by_hand("u", level_hpa), abs=1e-9)
    assert bella_lui.wind_north[i] == pytest.approx(_by_hand("v", level_hpa), abs=1e-9)
    assert bella_lui.temperature[i] == pytest.approx(_by_hand("t", level_hpa), abs=1e-9)
    height = _by_hand("z", level_hpa) / G0  # geopotential height [m]
    radius = earth_radius(math.radians(LATITUDE))
    assert bella_lui.altitude[i] == pytest.approx(radius * height / (radius - height), abs=1e-6)
    # rtraj's convention: the altitude is the one whose geopotential altitude is H
    assert geopotential_altitude(bella_lui.altitude[i], radius) == pytest.approx(height, abs=1e-6)


def test_the_levels_lie_where_the_air_puts_them(bella_lui):
    altitude = dict(zip(bella_lui.pressure / 100.0, bella_lui.altitude))
    # US 1976: 1000 hPa at 111 m, 600 hPa at 4206 m; a winter day moves them a few hundred m
    assert -150.0 < altitude[1000.0] < 450.0
    assert 3900.0 < altitude[600.0] < 4600.0
    assert np.all((bella_lui.temperature > 240.0) & (bella_lui.temperature < 300.0))
    assert np.all(np.hypot(bella_lui.wind_east, bella_lui.wind_north) < 60.0)


def test_the_hour_is_picked_not_interpolated(bella_lui):
    noon = read_reanalysis(ERA5, LAUNCH - timedelta(hours=1), LATITUDE, LONGITUDE)
    assert not np.allclose(noon.wind_east, bella_lui.wind_east)
    assert noon.description.startswith("ERA5 2020-02-22 12:00 UTC")
    # the same instant given in another time zone reads the same hour
    swiss = read_reanalysis(
        ERA5, datetime(2020, 2, 22, 14, tzinfo=timezone(timedelta(hours=1))), LATITUDE, LONGITUDE
    )
    np.testing.assert_array_equal(swiss.wind_east, bella_lui.wind_east)


def test_the_readers_are_importable_from_weather_files():
    assert read_reanalysis_from_weather_files is read_reanalysis


def test_a_time_not_in_the_file():
    message = _error(ERA5, time=datetime(2020, 2, 22, 14, tzinfo=UTC))
    assert "2020-02-22 14:00 UTC is not in the file" in message
    assert "from 2020-02-22 00:00 to 2020-02-22 18:00 UTC" in message


def test_a_naive_time_is_a_programming_error():
    with pytest.raises(ValueError, match="timezone-aware"):
        read_reanalysis(ERA5, datetime(2020, 2, 22, 13), LATITUDE, LONGITUDE)


@pytest.mark.parametrize(("latitude", "longitude"), [(48.5, 9.0), (47.0, 10.5), (45.0, 7.0)])
def test_a_site_outside_the_grid(latitude, longitude):
    message = _error(ERA5, latitude=latitude, longitude=longitude)
    assert "is outside the grid, which spans latitude 46 to 48 deg and longitude 8 to 10 deg" in (
        message
    )


def test_the_grid_edge_is_inside():
    profile = read_reanalysis(ERA5, LAUNCH, 48.0, 10.0)
    assert profile.altitude.size == 14


def test_files_that_are_not_netcdf(tmp_path):
    text = tmp_path / "weather.nc"
    text.write_text("time,u,v\n")
    assert "not a NetCDF file; expected an ERA5 pressure-level NetCDF file" in _error(text)
    grib = tmp_path / "weather.grib"
    grib.write_bytes(b"GRIB\x00\x00\x00\x02" + bytes(100))
    assert "cannot read the GRIB file, corrupted or truncated" in _error(grib)
    broken = tmp_path / "broken.nc"
    broken.write_bytes(b"CDF\x01" + b"\xff" * 20)
    assert "cannot read the NetCDF 3 file" in _error(broken)
    assert "reanalysis file not found" in _error(tmp_path / "none.nc")


def _netcdf3(path, variables, expver=0):
    """Write a small NetCDF 3 file on the Bella Lui grid holding the variables named.

    expver : the size of an 'expver' dimension between time and level (0: none).
    """
    extra = ("expver",) if expver else ()
    with netcdf_file(path, "w") as f:
        for name, size in (("time", 1), ("level", 2), ("latitude", 2), ("longitude", 2)):
            f.createDimension(name, size)
        if expver:
            f.createDimension("expver", expver)
        f.createVariable("time", "i", ("time",))[:] = [1053157]
        f.variables["time"].units = "hours since 1900-01-01 00:00:00.0"
        f.createVariable("level", "i", ("level",))[:] = [1000, 850]
        f.variables["level"].units = "millibars"
        f.createVariable("latitude", "f", ("latitude",))[:] = [47.25, 47.0]
        f.createVariable("longitude", "f", ("longitude",))[:] = [9.0, 9.25]
        for name in variables:
            var = f.createVariable(name, "f", ("time", *extra, "level", "latitude", "longitude"))
            # z of 100 m at 1000 hPa, 1500 m at 850 hPa; the wind 1 m/s
            var[:] = np.array([G0 * 100.0, G0 * 1500.0])[:, None, None] if name == "z" else 1.0
            var.units = "m**2 s**-2" if name == "z" else "m s**-1"


def test_a_netcdf_file_without_the_variables(tmp_path):
    path = tmp_path / "z_only.nc"
    _netcdf3(path, ["z"])
    message = _error(path)
    assert "no variable 'u' (the file has latitude, level, longitude, time, z)" in message
    with netcdf_file(path, "w") as f:  # a NetCDF file of something else entirely
        f.createDimension("x", 1)
        f.createVariable("foo", "f", ("x",))[:] = [1.0]
    assert "no 'valid_time' or 'time' variable (the file has foo)" in _error(path)


def test_a_file_without_temperature_gives_wind_and_pressure(tmp_path):
    path = tmp_path / "no_t.nc"
    _netcdf3(path, ["z", "u", "v"])
    profile = read_reanalysis(path, LAUNCH, LATITUDE, LONGITUDE)
    assert profile.temperature is None
    np.testing.assert_array_equal(profile.pressure, [100000.0, 85000.0])
    assert profile.description.endswith("; no temperature in the file")


def test_an_extra_dimension_of_one_is_read_and_of_two_refused(tmp_path):
    path = tmp_path / "expver.nc"
    _netcdf3(path, ["z", "u", "v"], expver=1)
    assert read_reanalysis(path, LAUNCH, LATITUDE, LONGITUDE).altitude.size == 2
    _netcdf3(path, ["z", "u", "v"], expver=2)
    assert "variable 'z' has a dimension 'expver' of 2; expected only (time, level, " in (
        _error(path)
    )


# ---------------------------------------------------------------- NetCDF 4, the newer CDS layout

SITE = (47.3, 9.1)
NEW_TIMES = [LAUNCH, LAUNCH + timedelta(hours=1)]
LEVELS = np.array([1000.0, 850.0, 500.0])  # [hPa], from high pressure to low as the CDS gives
HEIGHTS = np.array([150.0, 1500.0, 5600.0])  # geopotential heights at lat 0, lon 0 [m]


def _fields(latitude, longitude, hour):
    """Return z, t, u, v on (level, latitude, longitude), linear in latitude and longitude."""
    lat, lon = np.meshgrid(latitude, longitude, indexing="ij")
    z = G0 * (HEIGHTS[:, None, None] + 10.0 * lat + 5.0 * lon)
    t = 300.0 - 0.0065 * HEIGHTS[:, None, None] - 0.2 * lat + 0.1 * lon + hour
    u = 2.0 + np.arange(3)[:, None, None] + 0.5 * lat - 0.25 * lon + hour
    v = -1.0 + 0.0 * HEIGHTS[:, None, None] + 0.1 * lat + 0.3 * lon - hour
    return z, t, u, v


def _netcdf4(path, latitude=(46.0, 47.0, 48.0), longitude=(8.0, 9.0, 10.0), fill_u_at=None):
    """Write an ERA5 file in the newer CDS layout; z packed as int16, t, u, v as float32."""
    h5py = pytest.importorskip("h5py")
    latitude, longitude = np.array(latitude), np.array(longitude)
    with h5py.File(path, "w") as f:
        seconds = [int(t.timestamp()) for t in NEW_TIMES]
        coordinates = {
            "valid_time": (np.array(seconds, dtype="int64"), "seconds since 1970-01-01"),
            "pressure_level": (LEVELS, "hPa"),
            "latitude": (latitude, "degrees_north"),
            "longitude": (longitude, "degrees_east"),
        }
        scales = []
        for name, (values, units) in coordinates.items():
            scale = f.create_dataset(name, data=values)
            scale.attrs["units"] = units
            scale.make_scale(name)
            scales.append(scale)
        f["valid_time"].attrs["calendar"] = "proleptic_gregorian"
        fields = [_fields(latitude, longitude, hour) for hour in range(len(NEW_TIMES))]
        for k, (name, units) in enumerate(
            (("z", "m**2 s**-2"), ("t", "K"), ("u", "m s**-1"), ("v", "m s**-1"))
        ):
            values = np.stack([fields[hour][k] for hour in range(len(NEW_TIMES))])
            if name == "z":
                offset = (values.max() + values.min()) / 2
                scale_factor = (values.max() - values.min()) / 60000.0
                packed = np.round((values - offset) / scale_factor).astype("int16")
                data = f.create_dataset(name, data=packed)
                data.attrs["scale_factor"] = scale_factor
                data.attrs["add_offset"] = offset
                data.attrs["_FillValue"] = np.int16(-32767)
            else:
                values = values.astype("float32")
                if name == "u" and fill_u_at is not None:
                    values[fill_u_at] = np.nan
                data = f.create_dataset(name, data=values)
                data.attrs["_FillValue"] = np.float32(np.nan)
            data.attrs["units"] = units
            for axis, scale in enumerate(scales):
                data.dims[axis].attach_scale(scale)
    return path, scale_factor


def _expected(latitude, longitude, hour=0):
    z, t, u, v = _fields(np.array([latitude]), np.array([longitude]), hour)
    return z[:, 0, 0], t[:, 0, 0], u[:, 0, 0], v[:, 0, 0]


@pytest.mark.parametrize(
    ("latitude", "longitude", "site_longitude", "grid_longitude"),
    [
        ((46.0, 47.0, 48.0), (8.0, 9.0, 10.0), 9.1, 9.1),  # latitude ascending
        ((48.0, 47.0, 46.0), (8.0, 9.0, 10.0), 9.1, 9.1),  # descending, as the old layout
        ((46.0, 47.0, 48.0), (261.0, 262.0, 263.0), -98.5, 261.5),  # longitude from 0 deg
    ],
)
def test_the_newer_cds_layout_in_netcdf4(
    tmp_path, latitude, longitude, site_longitude, grid_longitude
):
    path, z_step = _netcdf4(tmp_path / "era5.nc", latitude, longitude)
    profile = read_reanalysis(path, LAUNCH + timedelta(hours=1), SITE[0], site_longitude)
    z, t, u, v = _expected(SITE[0], grid_longitude, hour=1)
    np.testing.assert_array_equal(profile.pressure, LEVELS * 100.0)  # already by altitude
    np.testing.assert_allclose(profile.wind_east, u, rtol=1e-6)
    np.testing.assert_allclose(profile.wind_north, v, rtol=1e-6)
    np.testing.assert_allclose(profile.temperature, t, rtol=1e-6)
    radius = earth_radius(math.radians(SITE[0]))
    height = z / G0
    # int16 packing rounds z to within half its step
    expected = radius * height / (radius - height)
    np.testing.assert_allclose(profile.altitude, expected, rtol=0, atol=z_step / G0)
    assert profile.description.startswith("ERA5 2020-02-22 14:00 UTC at 47.3000 N")
    assert profile.description.endswith(", 3 pressure levels")


def test_a_missing_value_at_the_site_leaves_its_level_out(tmp_path):
    # u missing at 14:00, 850 hPa, at the grid point (47, 9) next to the site
    path, _ = _netcdf4(tmp_path / "era5.nc", fill_u_at=(1, 1, 1, 1))
    profile = read_reanalysis(path, LAUNCH + timedelta(hours=1), *SITE)
    np.testing.assert_array_equal(profile.pressure, [100000.0, 50000.0])
    assert profile.description.endswith("2 pressure levels; 1 level with missing values left out")
    # at 13:00 nothing is missing
    assert read_reanalysis(path, LAUNCH, *SITE).altitude.size == 3


def test_netcdf4_without_h5py(tmp_path, monkeypatch):
    path, _ = _netcdf4(tmp_path / "era5.nc")
    monkeypatch.setitem(sys.modules, "h5py", None)  # import h5py now raises ImportError
    assert _error(path).endswith("is NetCDF 4 (HDF5): pip install 'rtraj[weather]' to read it")


def test_netcdf4_with_wrong_units(tmp_path):
    h5py = pytest.importorskip("h5py")
    path, _ = _netcdf4(tmp_path / "era5.nc")
    with h5py.File(path, "a") as f:
        f["z"].attrs["units"] = "m"  # geopotential height, not geopotential
    assert "variable 'z' has units 'm'; ERA5's z is in m**2 s**-2" in _error(path, LAUNCH, *SITE)
