"""The reader of GRIB 1 and GRIB 2 files of pressure-level fields, through ecCodes.

Forecasts (ECMWF open data, GFS and GEFS from NOMADS, ICON from DWD) and reanalyses (ERA5
from the CDS) come as GRIB: one message per field, level, time and ensemble member. A
field is found by its GRIB keys, not by the file's name: ``shortName`` z (geopotential
[m^2/s^2]) or gh (geopotential height [gpm]), t [K], u, v [m/s], or else its ``paramId``
(129, 156, 130, 131, 132), on ``typeOfLevel`` isobaricInhPa (or isobaricInPa, the levels
below 1 hPa). The valid time is ``validityDate``/``validityTime`` (the run's
``dataDate``/``dataTime`` plus the ``step``), so a forecast's step is chosen by the
launch's time; the member is ``number``. Only regular latitude-longitude grids are read
(``gridType`` regular_ll); ecCodes' ``latitudes`` and ``longitudes`` keys give each point's
place, so every scanning mode is read alike.

The file is read twice: once for the messages' headers (ecCodes skips their data), then
each message of the chosen time and member again, for the values at the four grid points
around the site. ecCodes (``pip install 'rtraj[grib]'``) is imported only here, when a GRIB
file is read.
"""

from __future__ import annotations

import contextlib
import math
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from rtraj_cli.errors import InputError
from rtraj_cli.io import weather_checks as checks
from rtraj_cli.io.file_cache import read_once
from rtraj_cli.io.reanalysis_site import (
    STANDARD_GRAVITY,
    SiteColumns,
    choose_member,
    choose_time,
    grid_words,
    shown_member,
    site_cells,
)

_BY_SHORT_NAME = {"z": "z", "gh": "gh", "t": "t", "u": "u", "v": "v"}
_BY_PARAM_ID = {129: "z", 156: "gh", 130: "t", 131: "u", 132: "v"}
# the units each field may state, and the factor to the reader's: geopotential [m^2/s^2], K, m/s
_UNITS = {"z": {"m**2 s**-2": 1.0}, "gh": {"gpm": STANDARD_GRAVITY, "m": STANDARD_GRAVITY},
          "t": {"K": 1.0}, "u": {"m s**-1": 1.0}, "v": {"m s**-1": 1.0}}  # fmt: skip
_LEVEL_TYPES = {"isobaricInhPa": 100.0, "isobaricInPa": 1.0}  # the level's unit [Pa]
_GRID_KEYS = ("Ni", "Nj", "latitudeOfFirstGridPointInDegrees", "longitudeOfFirstGridPointInDegrees",
              "latitudeOfLastGridPointInDegrees", "longitudeOfLastGridPointInDegrees",
              "iScansNegatively", "jScansPositively", "jPointsAreConsecutive")  # fmt: skip
_INSTALL = "pip install 'rtraj[grib]' to read it (ecCodes' Python bindings)"


@dataclass(frozen=True)
class _Message:
    """What a message's header says, of a field the reader uses."""

    offset: int  # where the message starts in the file [bytes]
    field: str  # z, gh, t, u or v
    pressure: float  # the level [Pa]
    valid: datetime  # the valid time, UTC
    run: datetime  # the analysis or forecast's start, UTC
    member: int | None  # the ensemble member, or None where the message has none
    edition: int


@contextlib.contextmanager
def _damaged(source: str):
    """Turn what ecCodes raises on a damaged file (many types) into one line naming the file."""
    try:
        yield
    except InputError:
        raise
    except Exception as exc:
        raise InputError(f"{source}: cannot read the GRIB file, corrupted or truncated ({exc})") from None


def _eccodes(source: str):
    try:
        import eccodes
    except (ImportError, RuntimeError, OSError):  # no bindings, or no library under them
        raise InputError(f"{source}: is GRIB: {_INSTALL}") from None
    return eccodes


def _key(eccodes, handle, name: str, default=None):
    return eccodes.codes_get(handle, name) if eccodes.codes_is_defined(handle, name) else default


def _date_time(date: int, hhmm: int, what: str, source: str, k: int) -> datetime:
    try:
        return datetime(date // 10000, date // 100 % 100, date % 100, hhmm // 100, hhmm % 100, tzinfo=UTC)
    except ValueError:
        raise InputError(f"{source}: message {k + 1} has {what} {date} {hhmm:04d}, not a date and time") from None


def _header(eccodes, handle, k: int, source: str, names: set[str], units_seen: dict) -> _Message | None:
    """Return a message's header if it is a field the reader uses, None if not, or raise
    InputError for a message on a grid it does not read.

    names : the file's fields seen, 'shortName on typeOfLevel', added to; units_seen : the
    units checked already, by field (ecCodes derives a field's units from its parameter,
    and each lookup costs about a millisecond, so each field's are checked once).
    """
    grid = _key(eccodes, handle, "gridType", "unknown")
    short_name = str(_key(eccodes, handle, "shortName", "unknown"))
    if grid != "regular_ll":
        raise InputError(f"{source}: message {k + 1} ({short_name}) is on a grid of gridType {grid!r}; "
                         "rtraj reads regular latitude-longitude grids only (gridType 'regular_ll')")  # fmt: skip
    level_type = _key(eccodes, handle, "typeOfLevel")
    names.add(f"{short_name} on {level_type}")
    if level_type not in _LEVEL_TYPES:
        return None
    field = _BY_SHORT_NAME.get(short_name) or _BY_PARAM_ID.get(int(_key(eccodes, handle, "paramId", 0)))
    if field is None:
        return None
    if units_seen.get(field) is None:
        units = str(_key(eccodes, handle, "units", ""))
        if units not in _UNITS[field]:
            raise InputError(f"{source}: message {k + 1} ({short_name}) has units {units!r}; expected "
                             f"{' or '.join(map(repr, _UNITS[field]))}")  # fmt: skip
        units_seen[field] = units
    pressure = float(_key(eccodes, handle, "level")) * _LEVEL_TYPES[level_type]
    problem = checks.pressure_problem(pressure)
    if problem:
        raise InputError(f"{source}: message {k + 1} ({short_name}) is on the level {pressure:g} Pa: "
                         f"a pressure level {problem}")  # fmt: skip
    valid = _date_time(int(_key(eccodes, handle, "validityDate")), int(_key(eccodes, handle, "validityTime")),
                       "validityDate and validityTime", source, k)  # fmt: skip
    run = _date_time(int(_key(eccodes, handle, "dataDate")), int(_key(eccodes, handle, "dataTime")),
                     "dataDate and dataTime", source, k)  # fmt: skip
    member = _key(eccodes, handle, "number")
    return _Message(int(_key(eccodes, handle, "offset")), field, pressure, valid, run,
                    None if member is None else int(member), int(_key(eccodes, handle, "edition")))  # fmt: skip


def _headers(path: Path, source: str) -> tuple[list[_Message], set[str]]:
    """Return the headers of the messages the reader uses and the names of all the file's fields,
    read once per file version (a campaign asks for its members, then their columns, then
    the nominal flight's: about a millisecond a message each time)."""
    return read_once(_read_headers, str(path), source)


def _read_headers(path: str, source: str) -> tuple[list[_Message], set[str]]:
    eccodes = _eccodes(source)
    messages, names, units_seen = [], set(), {}
    with _damaged(source):
        with open(path, "rb") as stream:
            for k in range(10**7):
                handle = eccodes.codes_grib_new_from_file(stream, headers_only=True)
                if handle is None:
                    break
                try:
                    if (message := _header(eccodes, handle, k, source, names, units_seen)) is not None:
                        messages.append(message)
                finally:
                    eccodes.codes_release(handle)
    if not names:
        raise InputError(f"{source}: holds no GRIB message")
    return messages, names


def read_grib_times(path: str | Path) -> list[datetime]:
    """Return the valid times of a GRIB file's pressure-level fields, UTC, in order."""
    messages, _ = _headers(Path(path), str(path))
    return sorted({m.valid for m in messages})


def _grid(eccodes, handle, source: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return a regular grid's distinct latitudes and longitudes [deg] and the index of each
    (latitude, longitude) pair among the message's values; a global grid's first longitude
    is repeated at +360 deg, so a site east of its last one is inside."""
    lats, lons = eccodes.codes_get_array(handle, "latitudes"), eccodes.codes_get_array(handle, "longitudes")
    lat, lon = np.unique(lats), np.unique(lons)
    point = np.full((lat.size, lon.size), -1)
    point[np.searchsorted(lat, lats), np.searchsorted(lon, lons)] = np.arange(lats.size)
    if lats.size != lat.size * lon.size or (point < 0).any():
        raise InputError(f"{source}: the grid's {lats.size} points are not a regular latitude-longitude grid")
    if lon.size > 1 and math.isclose(lon[-1] - lon[0] + (lon[1] - lon[0]), 360.0, rel_tol=1e-6):
        lon, point = np.append(lon, lon[0] + 360.0), np.hstack([point, point[:, :1]])
    return lat, lon, point


def _values(eccodes, handle) -> np.ndarray:
    values = np.array(eccodes.codes_get_values(handle), dtype=float)
    if _key(eccodes, handle, "bitmapPresent", 0):
        values[values == float(eccodes.codes_get(handle, "missingValue"))] = math.nan
    return values


def _site_values(path: Path, source: str, chosen: list[_Message], latitude: float, longitude: float):
    """Return each chosen message's value at the site (bilinear) and the grid's words."""
    eccodes = _eccodes(source)
    values, geometry, cells, corners = [], None, None, None
    with _damaged(source):
        with open(path, "rb") as stream:
            for message in chosen:
                stream.seek(message.offset)
                handle = eccodes.codes_grib_new_from_file(stream)
                try:
                    keys = tuple(_key(eccodes, handle, name) for name in _GRID_KEYS)
                    if geometry is None:
                        geometry, (lat, lon, point) = keys, _grid(eccodes, handle, source)
                        cells = site_cells(lat, lon, latitude, longitude, source)
                        (i0, i1, wi), (j0, j1, wj) = cells
                        corners = (point[[i0, i0, i1, i1], [j0, j1, j0, j1]],
                                   np.array([(1 - wi) * (1 - wj), (1 - wi) * wj, wi * (1 - wj), wi * wj]))  # fmt: skip
                    elif keys != geometry:
                        raise InputError(f"{source}: the fields are on different grids ({message.field} at "
                                         f"{message.pressure / 100:g} hPa); rtraj reads one grid for all")  # fmt: skip
                    values.append(float(np.dot(_values(eccodes, handle)[corners[0]], corners[1])))
                finally:
                    eccodes.codes_release(handle)
    return values, grid_words(lat, lon, cells)


def read_grib_columns(
    path: Path, time: datetime, latitude: float, longitude: float, member: int | None, winds: bool = True
) -> SiteColumns:
    """Return the columns at the site of a GRIB file's pressure levels, at one valid time and member.

    The arguments are `weather_reanalysis.read_reanalysis`'s; winds : whether u and v must be there.
    """
    return read_grib_series(path, ((time, member),), latitude, longitude, winds)[0]


def read_grib_series(path: Path, keys, latitude: float, longitude: float, winds: bool = True) -> list[SiteColumns]:
    """Return the columns at the site of a GRIB file at each (valid time, member) of keys:
    the headers read once, then every message of those times and members in one pass."""
    source = str(path)
    messages, names = _headers(path, source)
    held = {m.field for m in messages}
    for field, what in (("z", "geopotential z (or height gh)"), ("u", "wind u"), ("v", "wind v")):
        if (winds or field == "z") and field not in held and not (field == "z" and "gh" in held):
            raise InputError(f"{source}: no {what} on pressure levels (typeOfLevel isobaricInhPa); "
                             f"the file holds {', '.join(sorted(names))}")  # fmt: skip
    by_time: dict[datetime, list[_Message]] = {}
    for m in messages:
        by_time.setdefault(m.valid, []).append(m)
    selections = [_chosen(by_time, held, time.astimezone(UTC), member, source) for time, member in keys]
    values, grid = _site_values(path, source, [m for chosen, *_ in selections for m in chosen], latitude, longitude)
    columns, start = [], 0
    for (chosen, numbers, index), (time, member) in zip(selections, keys):
        columns.append(_site_columns(chosen, values[start : start + len(chosen)], time.astimezone(UTC), numbers,
                                     index, member, grid))  # fmt: skip
        start += len(chosen)
    return columns


def _chosen(by_time: dict[datetime, list[_Message]], held: set[str], wanted: datetime, member: int | None,
            source: str):  # fmt: skip
    """Return the messages of one valid time and member, the file's members (None: none)
    and the index of the one chosen; by_time : the messages by valid time."""
    at_time = by_time.get(wanted)
    if at_time is None:
        times = sorted(by_time)
        at_time = by_time[times[choose_time(times, wanted, source)]]
    numbers = sorted({m.member for m in at_time if m.member is not None}) or None
    index = choose_member(numbers, member, source)
    chosen = [m for m in at_time if index is None or m.member == numbers[index]]
    if "z" in held and "gh" in held:
        chosen = [m for m in chosen if m.field != "gh"]  # the geopotential itself, not its height too
    seen: set[tuple[str, float]] = set()
    for m in chosen:
        if (m.field, m.pressure) in seen:
            raise InputError(f"{source}: holds two {m.field} fields at {m.pressure / 100:g} hPa valid at "
                             f"{wanted:%Y-%m-%d %H:%M} UTC (from different runs or steps); keep one")  # fmt: skip
        seen.add((m.field, m.pressure))
    return chosen, numbers, index


def _site_columns(chosen: list[_Message], values: list[float], wanted: datetime, numbers, index, member, grid: str):
    """Return the SiteColumns of one valid time and member's messages and their values at the site."""
    pressure = np.array(sorted({m.pressure for m in chosen if m.field in ("z", "gh")}, reverse=True))
    columns = {}
    for m, value in zip(chosen, values):
        name, factor = ("z", STANDARD_GRAVITY) if m.field == "gh" else (m.field, 1.0)
        column = columns.setdefault(name, np.full(pressure.size, math.nan))
        at = np.flatnonzero(pressure == m.pressure)
        column[at] = value * factor  # a level without geopotential has no altitude: left out
    first = chosen[0]
    label = f"GRIB{first.edition}"
    if first.run != first.valid:
        label += f" forecast (run {first.run:%Y-%m-%d %H:%M} UTC + {(first.valid - first.run).total_seconds() / 3600:g} h)"
    return SiteColumns(label, wanted, shown_member(numbers, index, member), pressure, columns, grid)
