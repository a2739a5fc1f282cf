"""A gridded weather file's columns at the launch site, whichever format held them.

The NetCDF reader (`weather_reanalysis`) and the GRIB reader (`weather_grib`) each find the
fields, the valid time, the ensemble member and the four grid points around the site in
their own way, and hand back the same :class:`SiteColumns`: the pressure levels and, per
level, the geopotential, temperature and wind interpolated bilinearly to the site. What
follows is shared, so the two formats make the same profile of the same weather: the
choice of the time and the member with their messages, the grid cell, the altitudes of
the levels and the :class:`WeatherProfile`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from datetime import UTC, datetime

import numpy as np

from rtraj_cli.errors import InputError
from rtraj_cli.io import weather_checks as checks
from rtraj_cli.physics.gravity import earth_radius
from rtraj_cli.vehicle.weather_draws import members_text
from rtraj_cli.vehicle.weather_profile import WeatherProfile

STANDARD_GRAVITY = 9.80665
"""Standard gravity g0 [m/s^2], by which geopotential becomes geopotential height."""

HECTOPASCAL = 100.0
"""One hectopascal (millibar) [Pa]."""

Cell = tuple[int, int, float]
"""The indices i0, i1 of the grid points around a coordinate and the weight of i1."""


@dataclass(frozen=True)
class SiteColumns:
    """The levels of one valid time (and member) of a file, at the site."""

    label: str  # what the file is, for the description: "ERA5", "GRIB2"
    time: datetime  # the valid time read, UTC
    member: int | None  # the ensemble member read, or None for a file without members
    pressure: np.ndarray  # the levels' pressures [Pa]
    columns: dict[str, np.ndarray]  # per level at the site: "z" geopotential [m^2/s^2],
    # "t" temperature [K], "u", "v" wind components [m/s]; NaN where the file has no value
    grid: str  # the grid points around the site, in words


def bracket(grid: np.ndarray, x: float) -> Cell | None:
    """Return the indices i0, i1 of the grid points around x and the weight of i1, or None."""
    order = np.argsort(grid)
    ascending = grid[order]
    if not ascending[0] <= x <= ascending[-1]:
        return None
    if ascending.size == 1:
        return int(order[0]), int(order[0]), 0.0
    k = min(int(np.searchsorted(ascending, x, side="right")) - 1, ascending.size - 2)
    spacing = ascending[k + 1] - ascending[k]
    weight = (x - ascending[k]) / spacing if spacing > 0.0 else 0.0
    return int(order[k]), int(order[k + 1]), float(weight)


def site_cells(
    lat: np.ndarray, lon: np.ndarray, latitude: float, longitude: float, source: str
) -> tuple[Cell, Cell]:
    """Return the site's cell in latitude and in longitude of a grid's coordinates [deg].

    Raises InputError naming the file and the grid's extent when the site is outside it.
    """
    at_lat = bracket(lat, latitude)
    # the grid may count longitude from -180 or from 0 deg
    at_lon = next(
        (b for x in (longitude, longitude + 360.0, longitude - 360.0) if (b := bracket(lon, x))),
        None,
    )
    if at_lat is None or at_lon is None:
        raise InputError(
            f"{source}: the site at {latitude:g} deg latitude, {longitude:g} deg longitude is "
            f"outside the grid, which spans latitude {lat.min():g} to {lat.max():g} deg and "
            f"longitude {lon.min():g} to {lon.max():g} deg"
        )
    return at_lat, at_lon


def grid_words(lat: np.ndarray, lon: np.ndarray, cells: tuple[Cell, Cell]) -> str:
    """Return the grid points a site's column is interpolated between, in words."""
    (i0, i1, _), (j0, j1, _) = cells
    lats = sorted({float(lat[i0]), float(lat[i1])})
    lons = sorted({float(lon[j0]), float(lon[j1])})
    return (f"grid points at latitude {' and '.join(f'{v:g}' for v in lats)} deg, "
            f"longitude {' and '.join(f'{v:g}' for v in lons)} deg")  # fmt: skip


def choose_time(times: list[datetime], wanted: datetime, source: str) -> int:
    """Return the index of the wanted instant among a file's (valid) times, or raise InputError."""
    matches = [k for k, t in enumerate(times) if abs((t - wanted).total_seconds()) < 0.5]
    if not matches:
        raise InputError(
            f"{source}: {wanted:%Y-%m-%d %H:%M} UTC is not in the file, whose {len(times)} "
            f"times run from {min(times):%Y-%m-%d %H:%M} to {max(times):%Y-%m-%d %H:%M} UTC "
            "(no interpolation in time: give one of its hours)"
        )
    return matches[0]


def choose_member(members: list[int] | None, member: int | None, source: str) -> int | None:
    """Return the index of the member to read among the file's, or None for a file without members.

    members : the file's ensemble members (GRIB key ``number``, NetCDF ``number``), or None
    when it has none; member : ``[wind] member``, or None. A file of one member is read
    without ``member``; a file of more needs it.
    """
    if members is None:
        if member is not None:
            raise InputError(f"{source}: wind.member = {member} is given, but the file holds no ensemble "
                             "members (no 'number'); leave wind.member out for this file")  # fmt: skip
        return None
    if member is None:
        if len(members) == 1:
            return 0
        raise InputError(f"{source}: the file holds {len(members)} ensemble members, "
                         f"{members_text(members)}; give wind.member = one of them")  # fmt: skip
    if member not in members:
        raise InputError(f"{source}: wind.member = {member} is not in the file, whose ensemble "
                         f"member{'s are' if len(members) > 1 else ' is'} {members_text(members)}")  # fmt: skip
    return members.index(member)


def shown_member(members: list[int] | None, index: int | None, member: int | None) -> int | None:
    """Return the member to name in the description: the one read, unless the file holds
    only one and ``wind.member`` was not given (ERA5's deterministic number 0)."""
    if index is None or (member is None and len(members) == 1):
        return None
    return members[index]


def level_altitudes(
    source: str, latitude: float, pressure: np.ndarray, columns: dict[str, np.ndarray]
) -> tuple[np.ndarray, np.ndarray]:
    """Return the levels' altitudes [m] above mean sea level and their order by altitude, from
    pressure [Pa] and columns (z [m^2/s^2], and where given u, v [m/s], t [K]) of the
    complete levels at the site.

    The geopotential z becomes the geopotential height H = z / g0 and then the geometric
    altitude h = R H / (R - H), with R the Earth radius at the site's latitude (the inverse
    of :func:`rtraj_cli.physics.gravity.geopotential_altitude`).

    Raises InputError naming the variable and level at a value out of the configuration's
    bounds (:mod:`rtraj_cli.io.weather_checks`) or a level no higher than one of higher pressure.
    """
    radius = earth_radius(math.radians(latitude))
    height = columns["z"] / STANDARD_GRAVITY
    with np.errstate(all="ignore"):  # a height at or beyond the radius is refused below
        altitude = np.where(height < radius, radius * height / (radius - height), math.inf)
    speed = np.hypot(columns["u"], columns["v"]) if "u" in columns else None
    for k, level in enumerate(pressure / HECTOPASCAL):
        at = f"the {level:g} hPa level at the site"
        problems = [(f"variable 'z' puts {at} at {altitude[k]:g} m, which", checks.altitude_problem(altitude[k]))]
        if speed is not None:
            problems.append((f"variables 'u' and 'v' give a wind of {speed[k]:g} m/s at {at}; the wind speed",
                             checks.wind_speed_problem(speed[k])))  # fmt: skip
        if "t" in columns:
            problems.append((f"variable 't' is {columns['t'][k]:g} K at {at}; the air temperature",
                             checks.temperature_problem(columns["t"][k])))  # fmt: skip
        for what, problem in problems:
            if problem:
                raise InputError(f"{source}: {what} {problem}")
    order = np.argsort(altitude)
    if np.any(np.diff(altitude[order]) <= 0.0):
        raise InputError(f"{source}: two pressure levels at the same altitude at the site")
    rise = checks.first_rise(pressure[order])
    if rise is not None:
        low, high = order[rise - 1], order[rise]
        raise InputError(
            f"{source}: variable 'z' puts the {pressure[high] / HECTOPASCAL:g} hPa level at the "
            f"site at {altitude[high]:g} m, not above the {pressure[low] / HECTOPASCAL:g} hPa "
            f"level at {altitude[low]:g} m; heights must rise as the pressure falls"
        )
    return altitude, order


def site_profile(site: SiteColumns, source: str, latitude: float, longitude: float) -> WeatherProfile:
    """Return the weather profile of a site's columns: the complete levels sorted by altitude.

    A level with a missing value at the site is left out (the description says so).
    """
    columns = site.columns
    missing = [name for name in ("u", "v") if name not in columns]
    if missing:
        raise InputError(f"{source}: no wind {' or '.join(map(repr, missing))} in the file (it holds "
                         f"{', '.join(sorted(columns))}); the wind needs both u and v")  # fmt: skip
    complete = np.all([np.isfinite(c) for c in columns.values()], axis=0)
    if not complete.any():
        raise InputError(f"{source}: every level has missing values at the site at that time")
    at_site = {name: column[complete] for name, column in columns.items()}
    pressure = site.pressure[complete]
    altitude, order = level_altitudes(source, latitude, pressure, at_site)
    notes = []
    if (~complete).any():
        dropped = int((~complete).sum())
        notes.append(f"{dropped} level{'s' * (dropped != 1)} with missing values left out")
    if "t" not in columns:
        notes.append("no temperature in the file")
    member = "" if site.member is None else f", member {site.member}"
    description = (
        f"{site.label} {site.time.astimezone(UTC):%Y-%m-%d %H:%M} UTC{member} at "
        f"{abs(latitude):.4f} {'N' if latitude >= 0 else 'S'} {abs(longitude):.4f} "
        f"{'E' if longitude >= 0 else 'W'} ({site.grid}), {int(complete.sum())} pressure levels"
        + "".join(f"; {note}" for note in notes)
    )
    return WeatherProfile(
        source=source,
        altitude=altitude[order],
        wind_east=at_site["u"][order],
        wind_north=at_site["v"][order],
        temperature=at_site["t"][order] if "t" in at_site else None,
        pressure=pressure[order],
        description=description,
    )
