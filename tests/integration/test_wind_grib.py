"""GRIB weather files through the command line (issue 26): `rtraj run` of the Bella Lui flight
in its ERA5 weather written as GRIB 2 flies the NetCDF flight; `rtraj wind` shows the member,
time and grid points read; cfgrib's damaged and unsupported-grid samples, and an ensemble
file without `member`, are one line naming the file, exit status 2.

The files are tests/data/weather/grib/ (SOURCE.md there).
"""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
from typer.testing import CliRunner

from rtraj_cli.cli.app import app
from tests.conftest import ROOT

eccodes = pytest.importorskip("eccodes")

runner = CliRunner()
GRIB = ROOT / "tests" / "data" / "weather" / "grib"
BELLA_LUI = ROOT / "tests" / "data" / "flights" / "bella_lui" / "bella_lui.toml"
BELLA_GRIB = GRIB / "bella_lui_era5.grib2"


def _summary(tmp_path, name, *settings):
    result = runner.invoke(app, ["run", str(BELLA_LUI), "--solver", "compiled", "-o", str(tmp_path / name),
                                 "--json", "-q", *settings])  # fmt: skip
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


def test_the_flight_in_the_grib2_weather_is_the_netcdf_flight(tmp_path):
    # The GRIB 2 holds the NetCDF's values to half a 24-bit packing step (about 1e-7 m/s of
    # wind, 1e-7 K, 1e-6 m of a level's altitude: tests/unit/test_weather_grib.py); a flight
    # of 35 s in winds of some 1 to 10 m/s moves by that times its time, a few 1e-6 m. So
    # apogee and landing agree to 1e-6 of the apogee and of the landing's distance (the
    # landing's distance from the pad is some 18 m: 1e-6 of it is 1.8e-5 m).
    netcdf = _summary(tmp_path, "netcdf")
    grib = _summary(tmp_path, "grib", "--set", f"wind.file={BELLA_GRIB}")
    assert grib["apogee_m"] == pytest.approx(netcdf["apogee_m"], rel=1e-6)
    assert grib["apogee_time_s"] == pytest.approx(netcdf["apogee_time_s"], rel=1e-6)
    distance = np.hypot(netcdf["landing_x_m"], netcdf["landing_y_m"])
    shift = np.hypot(grib["landing_x_m"] - netcdf["landing_x_m"], grib["landing_y_m"] - netcdf["landing_y_m"])
    assert distance > 5.0 and shift <= 1e-6 * distance
    assert grib["flight_time_s"] == pytest.approx(netcdf["flight_time_s"], rel=1e-6)


def _ensemble(tmp_path, members=3):
    """Write a GRIB 2 ensemble of the Bella Lui launch hour: member k's wind is (1 + k/2) times
    the analysis's, its air the same (product template 4.1, perturbationNumber k)."""
    target = tmp_path / "ensemble.grib2"
    with open(BELLA_GRIB, "rb") as stream, open(target, "wb") as out:
        while (handle := eccodes.codes_grib_new_from_file(stream)) is not None:
            if eccodes.codes_get(handle, "validityTime") == 1300:
                for k in range(members):
                    clone = eccodes.codes_clone(handle)
                    eccodes.codes_set(clone, "productDefinitionTemplateNumber", 1)
                    eccodes.codes_set(clone, "perturbationNumber", k)
                    eccodes.codes_set(clone, "numberOfForecastsInEnsemble", members)
                    if eccodes.codes_get(clone, "shortName") in ("u", "v"):
                        eccodes.codes_set_values(clone, eccodes.codes_get_values(handle) * (1.0 + k / 2.0))
                    eccodes.codes_write(clone, out)
                    eccodes.codes_release(clone)
            eccodes.codes_release(handle)
    return target


def _wind(tmp_path, name, *settings):
    out = tmp_path / f"{name}.csv"
    result = runner.invoke(app, ["wind", str(BELLA_LUI), "--csv", str(out), *settings])
    assert result.exit_code == 0, result.output
    return result.output, list(csv.DictReader(out.open()))


def test_rtraj_wind_shows_the_member_time_and_grid_points(tmp_path):
    ensemble = _ensemble(tmp_path)
    shown = {}
    for member in (0, 2):
        output, rows = _wind(tmp_path, f"m{member}", "--set", f"wind.file={ensemble}", "--set", f"wind.member={member}")
        title = " ".join(output.split())  # the title wraps at the terminal's width
        assert f"GRIB2 2020-02-22 13:00 UTC, member {member} at 47.2135 N 9.0033 E" in title
        assert "grid points at latitude 47 and 47.25 deg, longitude 9 and 9.25 deg" in title
        shown[member] = rows
    for row0, row2 in zip(shown[0], shown[2], strict=True):
        # member 2's wind is twice member 0's (to the packing's step, 2e-6 m/s at most), its air the same
        for column in ("wind_east_m_s", "wind_north_m_s"):
            assert float(row2[column]) == pytest.approx(2.0 * float(row0[column]), abs=5e-6)
        assert float(row2["T_K"]) == float(row0["T_K"])
    assert any(abs(float(r["wind_east_m_s"])) > 0.5 for r in shown[0])  # the doubling is visible


def _refused(*settings) -> str:
    result = runner.invoke(app, ["wind", str(BELLA_LUI), *settings])
    lines = result.output.strip().splitlines()
    assert result.exit_code == 2 and len(lines) == 1, result.output
    assert "Traceback" not in result.output
    return lines[0]


def test_an_ensemble_without_member_names_the_key_and_the_members(tmp_path):
    line = _refused("--set", f"wind.file={_ensemble(tmp_path)}")
    assert "ensemble.grib2: the file holds 3 ensemble members, 0 to 2; give wind.member = one of them" in line
    line = _refused("--set", f"wind.file={BELLA_GRIB}", "--set", "wind.member=1")
    assert "bella_lui_era5.grib2: wind.member = 1 is given, but the file holds no ensemble members" in line


@pytest.mark.parametrize(
    ("name", "expected"),
    [
        ("era5-levels-corrupted.grib", "cannot read the GRIB file, corrupted or truncated"),
        ("lambert_grid.grib", "is on a grid of gridType 'lambert'"),
        ("reduced_gg.grib", "is on a grid of gridType 'reduced_gg'"),
        # cfgrib's ERA5 sample holds the air only (z, t): every member reads (the unit tests),
        # and a wind needs u and v
        ("era5-levels-members.grib", "no wind u on pressure levels"),
    ],
)
def test_cfgribs_samples_through_rtraj_wind(name, expected):
    line = _refused("--set", f"wind.file={GRIB / name}", "--set", "wind.time=2017-01-01T12:00Z",
                    "--set", "wind.member=3")  # fmt: skip
    assert line.startswith(f"rtraj: error: {GRIB / name}: ") and expected in line, line


def test_rtraj_run_refuses_a_damaged_grib_before_flying(tmp_path):
    out = tmp_path / "out"
    result = runner.invoke(app, ["run", str(BELLA_LUI), "-o", str(out), "--set",
                                 f"wind.file={GRIB / 'era5-levels-corrupted.grib'}"])  # fmt: skip
    assert result.exit_code == 2 and "era5-levels-corrupted.grib" in result.output
    assert not out.exists()
