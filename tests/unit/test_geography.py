"""The frame O on the Earth (present/geography.py): the heading rotation, the inverse, ellipses."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rtraj_cli.present.geography import (
    SiteFrame,
    east_north_to_frame,
    ellipse_outline,
    frame_to_east_north,
    to_frame,
    to_geodetic,
)
from rtraj_cli.vehicle.weather import east_north


@pytest.mark.parametrize("heading", [0.0, 37.0, 90.0, 180.0, 271.5])
def test_rotation_is_the_wind_s(heading):
    """The map's east, north of a frame vector are vehicle.weather.east_north's, and invert."""
    x, y = np.array([3.0, -120.5, 0.0]), np.array([4.0, 17.25, -9.0])
    east, north = frame_to_east_north(x, y, heading)
    for i in range(len(x)):
        assert (east[i], north[i]) == pytest.approx(east_north(x[i], y[i], math.radians(heading)), abs=1e-12)
    back = east_north_to_frame(east, north, heading)
    assert np.allclose(back, (x, y), atol=1e-12)


def test_x_axis_bearing_and_altitude():
    """With x at bearing 0 (north) a point on +x is due north; altitude is elevation + z."""
    site = SiteFrame(40.9107, -119.06, 1191.0, 0.0)
    lat, lon, alt = to_geodetic(site, 5000.0, 0.0, 250.0)
    assert float(lat) > site.latitude_deg and float(lon) == pytest.approx(site.longitude_deg, abs=1e-12)
    assert float(alt) == 1191.0 + 250.0
    # a degree of latitude at 41 N is about 111.05 km (the meridian arc)
    assert (float(lat) - site.latitude_deg) * 111_050 == pytest.approx(5000.0 * (1 - 1191.0 / 6.37e6), rel=2e-3)


def test_round_trip_within_a_micrometre_far_out():
    """to_frame inverts to_geodetic to well below 1 mm, out to 200 km and 100 km up."""
    rng = np.random.default_rng(13)
    site = SiteFrame(-33.5, 150.2, 35.0, 123.0)
    x, y = rng.uniform(-200e3, 200e3, 500), rng.uniform(-200e3, 200e3, 500)
    z = rng.uniform(0.0, 100e3, 500)
    back = to_frame(site, *to_geodetic(site, x, y, z))
    assert np.max(np.abs(np.array(back) - np.array([x, y, z]))) < 1e-5


def test_ellipse_outline_is_closed_counter_clockwise_and_on_the_ellipse():
    ellipse = {"centre_m": [100.0, -50.0], "semi_major_m": 300.0, "semi_minor_m": 120.0, "orientation_deg": 30.0}
    x, y = ellipse_outline(ellipse)
    assert (x[0], y[0]) == (x[-1], y[-1])
    area = 0.5 * np.sum(x[:-1] * y[1:] - x[1:] * y[:-1])
    assert area == pytest.approx(math.pi * 300.0 * 120.0, rel=2e-3)  # positive: counter-clockwise
    turn = math.radians(30.0)
    u = (x - 100.0) * math.cos(turn) + (y + 50.0) * math.sin(turn)
    v = -(x - 100.0) * math.sin(turn) + (y + 50.0) * math.cos(turn)
    assert np.allclose((u / 300.0) ** 2 + (v / 120.0) ** 2, 1.0)
