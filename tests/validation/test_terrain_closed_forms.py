"""Terrain at impact against closed forms, on both engines (docs/terrain.md).

- A DEM flat at the pad's elevation is the flat ground the flight had without one: every
  summary number to 1e-9 relative (the vehicle's and the spent stage's), each engine.
- A 100 m plateau under the landing point: the body under its main canopy, at terminal
  speed, meets the ground 100 m higher. The time it saves is the time it took to fall those
  100 m, dt = integral_0^100 dz / |vz(z)|; with |vz| monotonic over them (the air thickens
  as it descends, so the terminal speed falls by some 0.5 % over 100 m, ~ rho^-1/2 with a
  density scale height of ~9 km), dt lies between 100 m / |vz| at the plateau's touchdown
  and 100 m / |vz| at the flat one: the closed form "100 m / descent rate" to the 0.5 % that
  the descent's deceleration allows. In a constant wind the body drifts with the wind, so
  the landing point moves back along the drift by the wind's velocity times dt (here
  5 m/s x ~10 s: 50 m), to 1e-3 relative (the body's horizontal speed relative to the air
  has decayed to nothing long before).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import rtraj
from rtraj_cli.vehicle.geography import SiteFrame, to_geodetic
from tests.conftest import one_stage_raw, spaceport_raw
from tests.dem_files import grid, write_netcdf

SITE = SiteFrame(32.9903, -106.975, 1401.0)
ENGINES = ("compiled", "reference")
WIND_SPEED, WIND_FROM = 5.0, 250.0  # [m/s], [deg]: blowing toward 70 deg (x east, y north)
PLATEAU = 100.0  # [m]


def _with_terrain(raw: dict, path) -> dict:
    return {**raw, "launch_site": {**raw["launch_site"], "terrain": str(path)}}


def _numbers(summary: dict, prefix: str = "") -> dict:
    values = {}
    for key, value in summary.items():
        if isinstance(value, float):
            values[prefix + key] = value
        elif isinstance(value, list) and key != "bodies":
            values.update({f"{prefix}{key}_{i}": v for i, v in enumerate(value) if isinstance(v, float)})
    for body in summary.get("bodies", []):
        values.update(_numbers(body, f"{body['name']}_"))
    return values


@pytest.fixture(scope="module")
def dem_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("dem")


@pytest.mark.parametrize("engine", ENGINES)
def test_flat_dem_at_the_pad_changes_nothing(dem_dir, engine):
    lat, lon = grid(SITE.latitude_deg, SITE.longitude_deg, 0.5, 0.01)
    flat = write_netcdf(dem_dir / "flat.nc", lat, lon, np.full((len(lat), len(lon)), SITE.elevation_m))
    raw = spaceport_raw()  # two stages: the spent stage lands on the terrain too
    before = rtraj.fly(rtraj.load_config(raw), solver=engine).summary
    after = rtraj.fly(rtraj.load_config(_with_terrain(raw, flat)), solver=engine).summary
    assert after["landing_terrain_m"] == SITE.elevation_m
    assert after["bodies"][0]["impact_terrain_m"] == SITE.elevation_m
    numbers, flat_numbers = _numbers(before), _numbers(after)
    # the same numbers, and the terrain's heights (None without a terrain)
    assert "stage1_impact_time_s" in numbers
    assert flat_numbers.keys() - numbers.keys() == {"landing_terrain_m", "stage1_impact_terrain_m"}
    for key, value in numbers.items():
        assert flat_numbers[key] == pytest.approx(value, rel=1e-9, abs=1e-9), key


@pytest.mark.parametrize("engine", ENGINES)
def test_plateau_under_the_landing_lands_earlier_and_nearer(dem_dir, engine):
    raw = one_stage_raw(model="constant", speed_m_s=WIND_SPEED, from_deg=WIND_FROM)
    base = rtraj.fly(rtraj.load_config(raw), solver=engine).summary
    lat, lon = grid(SITE.latitude_deg, SITE.longitude_deg, 0.5, 0.01)
    landing_lat, landing_lon, _ = to_geodetic(SITE, base["landing_x_m"], base["landing_y_m"], 0.0)
    heights = np.full((len(lat), len(lon)), SITE.elevation_m)
    # +100 m within 0.03 deg (~3 km) of the landing point: the last part of the descent is all over it
    heights[np.ix_(abs(lat - landing_lat) < 0.03, abs(lon - landing_lon) < 0.03)] += PLATEAU
    hill = rtraj.fly(rtraj.load_config(_with_terrain(raw, write_netcdf(dem_dir / "hill.nc", lat, lon, heights))),
                     solver=engine).summary  # fmt: skip
    assert hill["landing_terrain_m"] == pytest.approx(SITE.elevation_m + PLATEAU, abs=1e-9)

    saved = base["flight_time_s"] - hill["flight_time_s"]
    rate_flat, rate_hill = base["main_descent_rate_m_s"], hill["main_descent_rate_m_s"]
    assert rate_flat < rate_hill  # slower in the thicker air lower down
    assert PLATEAU / rate_hill * (1 - 1e-6) <= saved <= PLATEAU / rate_flat * (1 + 1e-6)
    assert saved == pytest.approx(PLATEAU / rate_flat, rel=5e-3)

    toward = math.radians(WIND_FROM + 180.0)
    drift = np.array([math.sin(toward), math.cos(toward)]) * WIND_SPEED  # east, north [m/s]
    moved = np.array([hill["landing_x_m"] - base["landing_x_m"], hill["landing_y_m"] - base["landing_y_m"]])
    np.testing.assert_allclose(moved, -drift * saved, rtol=1e-3, atol=1e-3 * np.linalg.norm(moved))
    assert math.hypot(hill["landing_x_m"], hill["landing_y_m"]) != base["landing_range_m"]
