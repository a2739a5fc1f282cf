"""Tests of the GRIB reader (rtraj_cli.io.weather_grib) against NetCDF and ecCodes itself.

The files (tests/data/weather/grib/SOURCE.md):

- cfgrib's sample era5-levels-members.grib (ERA5's ensemble of data assimilations: z and t,
  10 members, 4 times, 850 and 500 hPa, a global 3 deg grid) and its NetCDF conversion by
  cfgrib, era5-levels-members.nc: the same air from both, every member and time;
- bella_lui_era5.grib2: the Bella Lui ERA5 NetCDF file written as GRIB 2 by
  make_bella_lui_grib2.py, south to north (the NetCDF runs north to south), packed at 24
  bits: the whole profile, wind and air, against the NetCDF file's;
- cfgrib's damaged and unsupported-grid samples.

Expected values at grid points are read here with ecCodes directly, message by message.
"""

from __future__ import annotations

import shutil
import sys
from datetime import UTC, datetime, timedelta
from pathlib import Path

import numpy as np
import pytest

eccodes = pytest.importorskip("eccodes")

from rtraj_cli.errors import InputError  # noqa: E402
from rtraj_cli.io.reanalysis_site import STANDARD_GRAVITY, level_altitudes  # noqa: E402
from rtraj_cli.io.reanalysis_times import reanalysis_times  # noqa: E402
from rtraj_cli.io.weather_reanalysis import read_columns, read_reanalysis  # noqa: E402

WEATHER = Path(__file__).parents[1] / "data" / "weather"
GRIB = WEATHER / "grib"
MEMBERS_GRIB, MEMBERS_NC = GRIB / "era5-levels-members.grib", GRIB / "era5-levels-members.nc"
BELLA_GRIB, BELLA_NC = GRIB / "bella_lui_era5.grib2", WEATHER / "bella_lui_weather_data_ERA5.nc"
MEMBER_TIMES = [datetime(2017, 1, 1, tzinfo=UTC) + timedelta(hours=12 * k) for k in range(4)]
BELLA_TIMES = [datetime(2020, 2, 22, h, tzinfo=UTC) for h in (0, 6, 12, 13, 18)]
PAD = (47.213476, 9.003336)  # the Bella Lui pad [deg]


def _error(path, time=MEMBER_TIMES[0], site=PAD, member=None, winds=True) -> str:
    with pytest.raises(InputError) as info:
        read_columns(path, time, *site, member, winds)
    message = str(info.value)
    assert message.startswith(str(path)) and "\n" not in message
    assert info.value.exit_code == 2
    return message


def _messages(path):
    """Yield (keys, latitudes, longitudes, values) of every message, read with ecCodes."""
    with open(path, "rb") as stream:
        while (handle := eccodes.codes_grib_new_from_file(stream)) is not None:
            keys = {k: eccodes.codes_get(handle, k) for k in
                    ("shortName", "level", "validityDate", "validityTime", "binaryScaleFactor", "decimalScaleFactor")}  # fmt: skip
            keys["number"] = eccodes.codes_get(handle, "number") if eccodes.codes_is_defined(handle, "number") else None
            yield (keys, eccodes.codes_get_array(handle, "latitudes"), eccodes.codes_get_array(handle, "longitudes"),
                   eccodes.codes_get_values(handle))  # fmt: skip
            eccodes.codes_release(handle)


def _at_point(path, name, level, time, number, latitude, longitude) -> float:
    """Return one field's value at one grid point, found by ecCodes' keys and coordinates."""
    for keys, lats, lons, values in _messages(path):
        if (keys["shortName"], keys["level"], keys["number"]) == (name, level, number) and (
            keys["validityDate"], keys["validityTime"]) == (int(f"{time:%Y%m%d}"), time.hour * 100):  # fmt: skip
            (k,) = np.flatnonzero((lats == latitude) & (np.mod(lons, 360.0) == longitude % 360.0))
            return float(values[k])
    raise AssertionError(f"no {name} at {level} hPa, member {number}")


# ---------------------------------------------------------------- the cfgrib pair: the air


@pytest.mark.parametrize("site", [PAD, (-33.5, -70.7)], ids=["Kaltbrunn", "Santiago"])
def test_the_same_air_from_grib_and_its_netcdf_conversion(site):
    # The NetCDF holds cfgrib's float32 of the GRIB's decoded values: they agree to float32's
    # rounding, 6e-8 relative, well inside the 1e-6 the issue asks. Every member, every time.
    assert reanalysis_times(MEMBERS_GRIB) == reanalysis_times(MEMBERS_NC) == MEMBER_TIMES
    for time in MEMBER_TIMES:
        for member in range(10):
            grib = read_columns(MEMBERS_GRIB, time, *site, member, winds=False)
            netcdf = read_columns(MEMBERS_NC, time, *site, member, winds=False)
            assert grib.time == netcdf.time == time and grib.member == netcdf.member == member
            np.testing.assert_array_equal(grib.pressure, [85000.0, 50000.0])
            np.testing.assert_array_equal(grib.pressure, netcdf.pressure)
            for name in ("z", "t"):
                np.testing.assert_allclose(grib.columns[name], netcdf.columns[name], rtol=1e-6)
            altitudes = [level_altitudes("f", site[0], c.pressure, c.columns)[0] for c in (grib, netcdf)]
            np.testing.assert_allclose(*altitudes, rtol=1e-6)
            assert grib.grid == netcdf.grid


def test_the_air_lies_where_the_levels_put_it():
    columns = read_columns(MEMBERS_GRIB, MEMBER_TIMES[1], *PAD, 0, winds=False)
    altitude, _ = level_altitudes("f", PAD[0], columns.pressure, columns.columns)
    # US 1976: 850 hPa at 1457 m, 500 hPa at 5574 m (215 K colder in winter by some 20 K)
    assert 1000.0 < altitude[0] < 1800.0 and 5000.0 < altitude[1] < 6000.0
    assert 240.0 < columns.columns["t"][1] < columns.columns["t"][0] < 290.0


# ---------------------------------------------------------------- members


def test_a_member_is_that_members_own_field():
    # on a grid point the column is the member's field there, read here with ecCodes
    site = (45.0, 9.0)
    time = MEMBER_TIMES[2]
    read = {m: read_columns(MEMBERS_GRIB, time, *site, m, winds=False) for m in (2, 7)}
    for member, columns in read.items():
        for name in ("z", "t"):
            for k, level in enumerate((850, 500)):
                assert columns.columns[name][k] == _at_point(MEMBERS_GRIB, name, level, time, member, *site)
    assert not np.allclose(read[2].columns["t"], read[7].columns["t"], rtol=1e-6, atol=0.0)
    assert not np.allclose(read[2].columns["z"], read[7].columns["z"], rtol=1e-6, atol=0.0)


def test_between_grid_points_the_column_is_bilinear():
    # the pad lies in the cell 45-48 N, 9-12 E of the 3 deg grid; member 4's t at 850 hPa
    time = MEMBER_TIMES[3]
    corners = {(a, b): _at_point(MEMBERS_GRIB, "t", 850, time, 4, a, b) for a in (45.0, 48.0) for b in (9.0, 12.0)}
    north, east = (PAD[0] - 45.0) / 3.0, (PAD[1] - 9.0) / 3.0
    expected = ((1 - north) * (1 - east) * corners[45.0, 9.0] + (1 - north) * east * corners[45.0, 12.0]
                + north * (1 - east) * corners[48.0, 9.0] + north * east * corners[48.0, 12.0])  # fmt: skip
    columns = read_columns(MEMBERS_GRIB, time, *PAD, 4, winds=False)
    assert columns.columns["t"][0] == pytest.approx(expected, rel=1e-12)
    assert columns.grid == "grid points at latitude 45 and 48 deg, longitude 9 and 12 deg"


def test_a_global_grid_wraps_at_360_deg():
    # the grid's last longitude is 357 deg; 1.5 deg west lies between it and 0 (360)
    time = MEMBER_TIMES[0]
    columns = read_columns(MEMBERS_GRIB, time, 45.0, -1.5, 1, winds=False)
    ends = [_at_point(MEMBERS_GRIB, "z", 850, time, 1, 45.0, lon) for lon in (357.0, 0.0)]
    assert columns.columns["z"][0] == pytest.approx(0.5 * sum(ends), rel=1e-12)


@pytest.mark.parametrize("path", [MEMBERS_GRIB, MEMBERS_NC], ids=["grib", "netcdf"])
def test_members_must_be_chosen_and_exist(path):
    message = _error(path, winds=False)
    assert "holds 10 ensemble members, 0 to 9; give wind.member = one of them" in message
    assert "wind.member = 10 is not in the file, whose ensemble members are 0 to 9" in _error(
        path, member=10, winds=False
    )


@pytest.mark.parametrize("path", [BELLA_GRIB, BELLA_NC], ids=["grib", "netcdf"])
def test_a_member_of_a_file_without_members_is_refused(path):
    message = _error(path, time=BELLA_TIMES[3], member=0)
    assert "wind.member = 0 is given, but the file holds no ensemble members" in message


# ---------------------------------------------------------------- the Bella Lui GRIB 2: wind and air


def _half_steps(time) -> dict[str, float]:
    """Return half the largest packing step (2^E 10^-D) of each field's messages at a time."""
    steps: dict[str, float] = {}
    for keys, *_ in _messages(BELLA_GRIB):
        if keys["validityTime"] == time.hour * 100:
            step = 2.0 ** keys["binaryScaleFactor"] * 10.0 ** -keys["decimalScaleFactor"]
            steps[keys["shortName"]] = max(steps.get(keys["shortName"], 0.0), step / 2.0)
    return steps


@pytest.mark.parametrize("time", BELLA_TIMES, ids=lambda t: f"{t:%H}Z")
def test_the_bella_lui_profile_from_grib2_is_the_netcdf_one(time):
    # Simple packing at 24 bits rounds each value to half a step of its message (2^E 10^-D,
    # read from the file: some 1e-7 m/s, 1e-7 K, 1e-5 m^2/s^2); the bilinear column, a mean
    # with weights summing to 1, keeps that bound; the altitude moves by dz / g0 (R/(R-H))^2.
    grib = read_reanalysis(BELLA_GRIB, time, *PAD)
    netcdf = read_reanalysis(BELLA_NC, time, *PAD)
    half = _half_steps(time)
    slack = 1.0 + 1e-9
    np.testing.assert_array_equal(grib.pressure, netcdf.pressure)
    np.testing.assert_allclose(grib.wind_east, netcdf.wind_east, rtol=0, atol=half["u"] * slack)
    np.testing.assert_allclose(grib.wind_north, netcdf.wind_north, rtol=0, atol=half["v"] * slack)
    np.testing.assert_allclose(grib.temperature, netcdf.temperature, rtol=0, atol=half["t"] * slack)
    np.testing.assert_allclose(grib.altitude, netcdf.altitude, rtol=0, atol=half["z"] / STANDARD_GRAVITY * 1.01)
    for array in (grib.altitude, grib.temperature):  # and so to 1e-6 relative, as the issue asks
        np.testing.assert_allclose(array, getattr(netcdf, "altitude" if array is grib.altitude else "temperature"),
                                   rtol=1e-6)  # fmt: skip
    assert grib.description.startswith(f"GRIB2 {time:%Y-%m-%d %H:%M} UTC at 47.2135 N 9.0033 E")
    assert grib.description.split(" at ", 1)[1] == netcdf.description.split(" at ", 1)[1]


def test_the_script_makes_the_shipped_grib2(tmp_path):
    import importlib.util

    spec = importlib.util.spec_from_file_location("make_bella_lui_grib2", GRIB / "make_bella_lui_grib2.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    module.main(tmp_path / "again.grib2")
    shipped, again = list(_messages(BELLA_GRIB)), list(_messages(tmp_path / "again.grib2"))
    assert len(shipped) == len(again) == 5 * 14 * 4
    for (keys, lats, lons, values), (keys2, lats2, lons2, values2) in zip(shipped, again):
        np.testing.assert_array_equal(lons, lons2)
        assert keys == keys2
        np.testing.assert_array_equal(values, values2)
        np.testing.assert_array_equal(lats, lats2)
    assert lats[0] == 46.0 and lats[-1] == 48.0  # written south to north


def _rewrite(path, target, change):
    """Write target: every message of path passed through change(handle) (None drops it)."""
    with open(path, "rb") as stream, open(target, "wb") as out:
        while (handle := eccodes.codes_grib_new_from_file(stream)) is not None:
            if change(handle) is not False:
                eccodes.codes_write(handle, out)
            eccodes.codes_release(handle)


def test_geopotential_height_and_a_forecast_step(tmp_path):
    # gh [gpm] as GFS gives it, in a forecast run at 00 UTC: the 13 h step is the 13:00 field
    launch = BELLA_TIMES[3]
    target = tmp_path / "gfs_like.grib2"

    def change(handle):
        if eccodes.codes_get(handle, "validityTime") != 1300:
            return False
        if eccodes.codes_get(handle, "shortName") == "z":
            values = eccodes.codes_get_values(handle) / STANDARD_GRAVITY
            eccodes.codes_set(handle, "paramId", 156)
            eccodes.codes_set_values(handle, values)
        eccodes.codes_set(handle, "dataTime", 0)
        eccodes.codes_set(handle, "step", 13)
        return True

    _rewrite(BELLA_GRIB, target, change)
    profile = read_reanalysis(target, launch, *PAD)
    netcdf = read_reanalysis(BELLA_NC, launch, *PAD)
    assert profile.description.startswith("GRIB2 forecast (run 2020-02-22 00:00 UTC + 13 h) 2020-02-22 13:00 UTC")
    np.testing.assert_allclose(profile.altitude, netcdf.altitude, rtol=1e-6)
    np.testing.assert_allclose(profile.wind_east, netcdf.wind_east, rtol=0, atol=1e-5)
    assert reanalysis_times(target) == [launch]


def test_a_grid_across_the_prime_meridian(tmp_path):
    # the Bella Lui grid moved 9 deg west, to -1..1 deg (written 359 to 1 deg): the site moved
    # with it meets the same weather, given east of 0 or as 360 deg less
    target = tmp_path / "across.grib2"

    def change(handle):
        eccodes.codes_set(handle, "longitudeOfFirstGridPointInDegrees", 359.0)
        eccodes.codes_set(handle, "longitudeOfLastGridPointInDegrees", 1.0)
        return True

    _rewrite(BELLA_GRIB, target, change)
    original = read_reanalysis(BELLA_GRIB, BELLA_TIMES[3], *PAD)
    for longitude in (PAD[1] - 9.0, PAD[1] - 9.0 + 360.0):
        moved = read_reanalysis(target, BELLA_TIMES[3], PAD[0], longitude)
        np.testing.assert_allclose(moved.wind_east, original.wind_east, rtol=1e-12)
        np.testing.assert_allclose(moved.altitude, original.altitude, rtol=1e-12)


# ---------------------------------------------------------------- files rtraj does not read


@pytest.mark.parametrize(("name", "grid"), [("lambert_grid.grib", "lambert"), ("reduced_gg.grib", "reduced_gg")])
def test_a_field_on_an_unsupported_grid(name, grid):
    message = _error(GRIB / name)
    assert f"is on a grid of gridType {grid!r}; rtraj reads regular latitude-longitude grids only" in message


def test_damaged_files(tmp_path):
    assert "cannot read the GRIB file, corrupted or truncated" in _error(GRIB / "era5-levels-corrupted.grib")
    cut = tmp_path / "cut.grib2"
    cut.write_bytes(BELLA_GRIB.read_bytes()[: BELLA_GRIB.stat().st_size // 2 + 77])
    assert "cannot read the GRIB file, corrupted or truncated" in _error(cut, time=BELLA_TIMES[3])
    named = tmp_path / "weather.nc"  # a GRIB file is read as GRIB whatever its name
    shutil.copy(BELLA_GRIB, named)
    assert read_reanalysis(named, BELLA_TIMES[3], *PAD).description.startswith("GRIB2")


def test_fields_and_times_the_file_lacks():
    assert "no wind u on pressure levels" in _error(MEMBERS_GRIB, member=0)
    message = _error(BELLA_GRIB, time=datetime(2020, 2, 22, 14, tzinfo=UTC))
    assert "2020-02-22 14:00 UTC is not in the file, whose 5 times run from 2020-02-22 00:00 to 2020-02-22 18:00 UTC" in message
    message = _error(BELLA_GRIB, time=BELLA_TIMES[3], site=(40.0, 9.0))
    assert "outside the grid, which spans latitude 46 to 48 deg and longitude 8 to 10 deg" in message


def test_without_eccodes_the_message_says_what_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "eccodes", None)  # import eccodes raises ImportError
    message = _error(BELLA_GRIB, time=BELLA_TIMES[3])
    assert "is GRIB: pip install 'rtraj[grib]'" in message


def test_a_file_without_geopotential(tmp_path):
    target = tmp_path / "no_z.grib2"
    _rewrite(BELLA_GRIB, target, lambda handle: eccodes.codes_get(handle, "shortName") != "z")
    message = _error(target, time=BELLA_TIMES[3])
    assert "no geopotential z (or height gh) on pressure levels" in message
    assert "the file holds t on isobaricInhPa, u on isobaricInhPa, v on isobaricInhPa" in message
