"""Where the frame O lies on the Earth: local x, y, z of a result <-> WGS84 latitude, longitude (vehicle layer: the range areas, the maps).

The frame O has its origin at the launch site, z up, and its x axis along the bearing
``launch_site.x_heading_deg`` from true north (90, the default: x east, y north); y is
90 deg to the left of x (vehicle/sections.py LaunchSite). The conversion uses pymap3d's
``enu2geodetic`` / ``geodetic2enu``:

- x, y are turned into east, north and placed in the tangent plane of the WGS84 ellipsoid
  at the site (its east-north-up frame, the site at ``elevation_m``); the map position
  (latitude, longitude) is that of the plane's point, i.e. of the ground below it along
  the ellipsoid's normal;
- the altitude is the flight's own: z is above the site (docs/outputs.md), so the altitude
  above sea level is ``elevation_m + z``, as the atmosphere and gravity of the flight
  take it. Taking ENU's "up" literally instead would lift a point d away by the plane's
  rise over the ellipsoid, about d^2 / (2 R): 78 m for a landing 31 km out, which would
  put a landed vehicle in the air.

Sea level is taken as the ellipsoid: the geoid's undulation (tens of metres) is left out,
as the flight model leaves it out. The mapping is exactly invertible (:func:`to_frame`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rtraj_cli.errors import InputError


@dataclass(frozen=True)
class SiteFrame:
    """The launch site and the orientation of the frame O (from the configuration)."""

    latitude_deg: float  # [deg] geodetic, north positive
    longitude_deg: float  # [deg] east positive
    elevation_m: float  # [m] above mean sea level
    x_heading_deg: float = 90.0  # [deg] bearing of the x axis from true north
    name: str = ""


def site_frame(config: dict, source: str) -> SiteFrame:
    """Return the site frame of a resolved configuration (resolved_config.toml as a dict).

    Raises InputError naming ``source`` when the site has no longitude: a map needs it.
    """
    from rtraj_cli.vehicle.config_files import validate_config

    site = validate_config(config, source).launch_site
    if site.longitude_deg is None:
        raise InputError(
            f"{source}: launch_site.longitude_deg is not set; a map export needs the site's "
            "longitude [deg, east positive, -180..180] (add it to the configuration and run again)"
        )
    return SiteFrame(site.latitude_deg, site.longitude_deg, site.elevation_m, site.x_heading_deg, site.name)


def frame_to_east_north(x, y, x_heading_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """Return the east and north components [m] of horizontal frame coordinates x, y [m].

    The same rotation as vehicle.weather.east_north, on arrays.

    >>> [float(round(c, 9)) for c in frame_to_east_north(3.0, 4.0, 0.0)]  # x north, y west
    [-4.0, 3.0]
    """
    heading = math.radians(x_heading_deg)
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    return x * math.sin(heading) - y * math.cos(heading), x * math.cos(heading) + y * math.sin(heading)


def east_north_to_frame(east, north, x_heading_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """Return frame coordinates x, y [m] of east and north components [m] (inverse rotation)."""
    heading = math.radians(x_heading_deg)
    east, north = np.asarray(east, dtype=float), np.asarray(north, dtype=float)
    return east * math.sin(heading) + north * math.cos(heading), -east * math.cos(heading) + north * math.sin(heading)


def to_geodetic(site: SiteFrame, x, y, z) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return latitude [deg], longitude [deg] and altitude above sea level [m] of frame points.

    x, y, z : positions in the frame O [m], z above the site.
    """
    import pymap3d

    east, north = frame_to_east_north(x, y, site.x_heading_deg)
    lat, lon, _ = pymap3d.enu2geodetic(
        east, north, np.zeros_like(east), site.latitude_deg, site.longitude_deg, site.elevation_m
    )
    altitude = site.elevation_m + np.asarray(z, dtype=float)
    return np.asarray(lat, dtype=float), np.asarray(lon, dtype=float), altitude


def to_frame(site: SiteFrame, lat, lon, alt) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return frame coordinates x, y, z [m] of geodetic points (the inverse of to_geodetic).

    lat, lon : [deg]; alt : above sea level [m].
    """
    import pymap3d

    lat, lon = np.asarray(lat, dtype=float), np.asarray(lon, dtype=float)
    origin = (site.latitude_deg, site.longitude_deg, site.elevation_m)
    # ENU coordinates are affine in the height along the point's normal: find the height
    # at which the normal meets the tangent plane (up = 0), where to_geodetic placed it.
    e0, n0, u0 = pymap3d.geodetic2enu(lat, lon, np.zeros_like(lat), *origin)
    e1, n1, u1 = pymap3d.geodetic2enu(lat, lon, np.ones_like(lat), *origin)
    s = -np.asarray(u0) / (np.asarray(u1) - np.asarray(u0))
    east, north = e0 + s * (e1 - e0), n0 + s * (n1 - n0)
    x, y = east_north_to_frame(east, north, site.x_heading_deg)
    return x, y, np.asarray(alt, dtype=float) - site.elevation_m


def ellipse_outline(ellipse: dict, vertices: int = 72) -> tuple[np.ndarray, np.ndarray]:
    """Return the x, y [m] of a dispersion.json ellipse's outline, counter-clockwise, closed.

    ellipse : {centre_m: [x, y], semi_major_m, semi_minor_m, orientation_deg} (the angle of
    the major axis from +x toward +y). The last vertex repeats the first.
    """
    angle = np.linspace(0.0, 2.0 * math.pi, vertices + 1)
    angle[-1] = 0.0  # exactly closed, not closed to rounding
    a, b = float(ellipse["semi_major_m"]), float(ellipse["semi_minor_m"])
    turn = math.radians(float(ellipse["orientation_deg"]))
    u, v = a * np.cos(angle), b * np.sin(angle)
    cx, cy = (float(c) for c in ellipse["centre_m"])
    return cx + u * math.cos(turn) - v * math.sin(turn), cy + u * math.sin(turn) + v * math.cos(turn)
