"""The readers of weather files: wind tables, radiosonde soundings and the ERA5 reanalysis.

Each reader returns a :class:`WeatherProfile`: the wind, and where the file gives them the air
temperature and pressure, against geometric altitude above mean sea level, in SI units.

- :func:`read_wind_table` (here): a CSV of altitude above the launch site and the wind, as speed
  and from-direction or as u/v components, the units named in the header.
- :func:`read_sounding` (:mod:`rtraj_cli.io.weather_sounding`): a University of Wyoming
  "Text: List" radiosonde sounding, the saved HTML page or the text copied from it.
- :func:`read_reanalysis` (:mod:`rtraj_cli.io.weather_reanalysis`): an ECMWF ERA5
  pressure-level NetCDF file (NetCDF 3 with scipy, NetCDF 4 with the optional h5py), or a
  GRIB 1/2 file of pressure-level fields (:mod:`rtraj_cli.io.weather_grib`, the optional ecCodes).

Every problem with a file raises :class:`~rtraj_cli.errors.InputError` with one line that names
the file, the line or variable, and what is allowed.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from rtraj_cli.errors import InputError
from rtraj_cli.io.textfiles import read_text
from rtraj_cli.io.weather_checks import altitude_problem, wind_speed_problem
from rtraj_cli.vehicle.weather_profile import FOOT, KNOT, MILE, WeatherProfile, wind_components

if TYPE_CHECKING:
    from rtraj_cli.io.weather_reanalysis import read_reanalysis
    from rtraj_cli.io.weather_sounding import read_sounding

__all__ = [
    "FOOT",
    "KNOT",
    "WeatherProfile",
    "parse_wind_table",
    "read_reanalysis",
    "read_sounding",
    "read_wind_table",
    "wind_components",
]

# ---------------------------------------------------------------- wind table (CSV)

_LENGTH_UNITS = {
    "m": 1.0, "meter": 1.0, "meters": 1.0, "metre": 1.0, "metres": 1.0,
    "ft": FOOT, "feet": FOOT, "foot": FOOT, "km": 1000.0,
}  # fmt: skip
_SPEED_UNITS = {
    "m_s": 1.0, "mps": 1.0,
    "kt": KNOT, "kts": KNOT, "kn": KNOT, "knot": KNOT, "knots": KNOT,
    "km_h": 1.0 / 3.6, "kmh": 1.0 / 3.6, "kph": 1.0 / 3.6,
    "mph": MILE / 3600.0, "ft_s": FOOT, "fps": FOOT,
}  # fmt: skip
_ANGLE_UNITS = {"deg": 1.0, "degree": 1.0, "degrees": 1.0, "°": 1.0}
_ALL_UNITS = {**_LENGTH_UNITS, **_SPEED_UNITS, **_ANGLE_UNITS}

# Column names (lower case, separators as single spaces) by role.
_ROLES = {
    "altitude": {
        "altitude", "alt", "height", "z", "h", "agl", "altitude agl", "height agl",
        "altitude above site", "height above site", "altitude above ground",
        "height above ground",
    },
    "speed": {"speed", "wind speed", "windspeed", "wspd", "ws", "spd"},
    "from": {
        "from", "direction", "dir", "wind direction", "wind dir", "wdir", "from direction",
        "wind from", "drct", "bearing from",
    },
    "u": {"u", "wind u", "u wind", "east", "eastward", "wind east", "eastward wind"},
    "v": {"v", "wind v", "v wind", "north", "northward", "wind north", "northward wind"},
}  # fmt: skip
_LABELS = {"altitude": "altitude", "speed": "speed", "from": "from-direction", "u": "u", "v": "v"}
_TOWARD_NAMES = {"to", "toward", "towards", "direction to", "to direction", "wind to"}
_ROLE_UNITS = {
    "altitude": (_LENGTH_UNITS, "m, ft or km"),
    "speed": (_SPEED_UNITS, "m/s, kt, km/h, mph or ft/s"),
    "from": (_ANGLE_UNITS, "deg"),
    "u": (_SPEED_UNITS, "m/s, kt, km/h, mph or ft/s"),
    "v": (_SPEED_UNITS, "m/s, kt, km/h, mph or ft/s"),
}
_TABLE_HINT = (
    "e.g. 'altitude_m,speed_m_s,from_deg', 'height (ft),wind speed (kt),direction (deg)' "
    "or 'z_m,u_m_s,v_m_s'"
)


def _unit_key(text: str) -> str:
    return re.sub(r"\s+", "", text.strip().lower()).replace("/", "_")


def _column_name(text: str) -> str:
    return re.sub(r"[\s_\-]+", " ", text).strip()


def _header_cell(cell: str) -> tuple[str, str | None]:
    """Return the (name, unit key) of a header cell: ``speed_m_s``, ``Speed (kt)``, ``z [m]``."""
    text = cell.strip().lower()
    bracketed = re.fullmatch(r"(.*?)\s*[(\[]\s*(.*?)\s*[)\]]", text)
    if bracketed:
        return _column_name(bracketed[1]), _unit_key(bracketed[2])
    tokens = text.split("_")
    for k in (2, 1):  # two tokens first, so that 'speed_m_s' is m/s and not 'speed m' in s
        if len(tokens) > k and _unit_key("_".join(tokens[-k:])) in _ALL_UNITS:
            return _column_name(" ".join(tokens[:-k])), _unit_key("_".join(tokens[-k:]))
    if len(tokens) > 1 and any(_column_name(" ".join(tokens[:-1])) in n for n in _ROLES.values()):
        return _column_name(" ".join(tokens[:-1])), tokens[-1]  # a known name, an unknown unit
    return _column_name(text), None


def _csv_rows(text: str) -> list[tuple[int, list[str]]]:
    """Return (line number, cells) of the lines that are neither blank nor ``#`` comments."""
    rows = []
    for number, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        cells = [c.strip().strip("\"'").strip() for c in stripped.split(",")]
        while cells and cells[-1] == "":  # spreadsheets pad rows with commas
            cells.pop()
        if cells:  # a row of commas only is a spreadsheet's empty row
            rows.append((number, cells))
    return rows


def _table_columns(header: list[str], where: str) -> dict[str, tuple[int, float]]:
    """Return {role: (column index, factor to SI)} of a wind table's header row."""
    columns: dict[str, tuple[int, float]] = {}
    for index, cell in enumerate(header):
        name, unit = _header_cell(cell)
        if name in _TOWARD_NAMES:
            raise InputError(
                f"{where}: column {cell!r}: give the direction the wind blows FROM "
                "(meteorological, e.g. 'from_deg'), not the one it blows toward"
            )
        role = next((r for r, names in _ROLES.items() if name in names), None)
        if role is None:
            raise InputError(
                f"{where}: column {cell!r} is not altitude, speed, from-direction, u or v; "
                f"{_TABLE_HINT}"
            )
        if role in columns:
            raise InputError(f"{where}: two {_LABELS[role]} columns; {_TABLE_HINT}")
        units, allowed = _ROLE_UNITS[role]
        if unit is None:
            raise InputError(
                f"{where}: column {cell!r} must name its unit ({allowed}), {_TABLE_HINT}"
            )
        if unit not in units:
            raise InputError(
                f"{where}: column {cell!r}: the {_LABELS[role]} unit must be {allowed}, got {unit!r}"
            )
        columns[role] = (index, units[unit])
    has_polar = "speed" in columns or "from" in columns
    has_cartesian = "u" in columns or "v" in columns
    if "altitude" not in columns:
        raise InputError(f"{where}: no altitude column; {_TABLE_HINT}")
    if has_polar and has_cartesian:
        raise InputError(
            f"{where}: give the wind either as speed and from-direction or as u and v, not both"
        )
    if not (has_polar or has_cartesian):
        raise InputError(f"{where}: no wind columns; {_TABLE_HINT}")
    needed = ("speed", "from") if has_polar else ("u", "v")
    missing = [_LABELS[r] for r in needed if r not in columns]
    if missing:
        raise InputError(f"{where}: the {' and '.join(missing)} column is missing; {_TABLE_HINT}")
    return columns


def _table_number(cell: str, where: str, what: str) -> float:
    try:
        value = float(cell)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        got = repr(cell) if cell else "nothing"
        raise InputError(f"{where}: {what} must be a finite number, got {got}")
    return value


def parse_wind_table(text: str, site_elevation: float, source: str = "<string>") -> WeatherProfile:
    """Return the wind profile of a wind-table CSV text, altitudes above mean sea level.

    Parameters
    ----------
    text : str
        The file's contents: a header row naming the columns and their units, then one row per
        altitude. The altitude is above the launch site (m, ft or km); the wind is either a
        speed (m/s, kt, km/h, mph or ft/s) and the bearing it blows from (deg clockwise from
        true north), or its eastward u and northward v components. Units go in a suffix or in
        brackets, names are case-insensitive: ``altitude_m,speed_m_s,from_deg``,
        ``height (ft),wind speed (kt),direction (deg)``, ``z_m,u_m_s,v_m_s``. ``#`` lines,
        blank lines and trailing empty cells are ignored. Altitudes must increase strictly.
    site_elevation : float
        Elevation of the launch site above mean sea level, [m]; added to the file's altitudes.
    source : str
        The file name, for messages.
    """
    if not math.isfinite(site_elevation):
        raise ValueError(f"site_elevation must be finite, got {site_elevation!r}")
    rows = _csv_rows(text)
    if not rows:
        raise InputError(f"{source}: no header and no rows; expected a header row, {_TABLE_HINT}")
    header_line, header = rows[0]
    try:
        float(header[0])
    except ValueError:
        pass
    else:
        raise InputError(
            f"{source} line {header_line}: no header; the first row must name the columns and "
            f"their units, {_TABLE_HINT}"
        )
    columns = _table_columns(header, f"{source} line {header_line}")
    if len(rows) < 2:
        raise InputError(f"{source}: a header but no rows; at least one altitude is needed")
    values: dict[str, list[float]] = {role: [] for role in columns}
    for number, cells in rows[1:]:
        where = f"{source} line {number}"
        if len(cells) != len(header):
            raise InputError(f"{where}: expected {len(header)} values, got {len(cells)}")
        for role, (index, _) in columns.items():
            values[role].append(_table_number(cells[index], where, _LABELS[role]))
        if "speed" in values and values["speed"][-1] < 0.0:
            raise InputError(f"{where}: speed must be >= 0, got {cells[columns['speed'][0]]}")
        if "from" in values and not 0.0 <= values["from"][-1] <= 360.0:
            raise InputError(
                f"{where}: from-direction must be 0 to 360 deg, got {cells[columns['from'][0]]}"
            )
        if "speed" in values:
            speed, given = values["speed"][-1] * columns["speed"][1], f"speed {cells[columns['speed'][0]]}"
        else:
            speed = math.hypot(values["u"][-1] * columns["u"][1], values["v"][-1] * columns["v"][1])
            given = f"u {cells[columns['u'][0]]}, v {cells[columns['v'][0]]}"
        problem = wind_speed_problem(speed)
        if problem:
            raise InputError(f"{where}: the wind ({given}: {speed:g} m/s) {problem}")
        above_sea = site_elevation + values["altitude"][-1] * columns["altitude"][1]
        problem = altitude_problem(above_sea)
        if problem:
            raise InputError(
                f"{where}: altitude {cells[columns['altitude'][0]]} ({above_sea:g} m above sea "
                f"level, the site at {site_elevation:g} m) {problem}"
            )
        if len(values["altitude"]) > 1 and values["altitude"][-1] <= values["altitude"][-2]:
            raise InputError(
                f"{where}: altitude must increase, got {values['altitude'][-1]:g} "
                f"after {values['altitude'][-2]:g}"
            )
    si = {role: np.array(values[role]) * columns[role][1] for role in columns}
    if "speed" in si:
        east, north = wind_components(si["speed"], values["from"])
        form = "speed and from-direction"
    else:
        east, north = si["u"], si["v"]
        form = "u and v"
    above_site = si["altitude"]
    return WeatherProfile(
        source=source,
        altitude=site_elevation + above_site,
        wind_east=east,
        wind_north=north,
        temperature=None,
        pressure=None,
        description=(
            f"wind table, {above_site.size} rows from {above_site[0]:g} to {above_site[-1]:g} m "
            f"above the site at {site_elevation:g} m, {form}"
        ),
    )


def read_wind_table(path: str | Path, site_elevation: float) -> WeatherProfile:
    """Return the wind profile of a wind-table CSV file, altitudes above mean sea level.

    Parameters
    ----------
    path : str or Path
        The CSV file; its layout is that of :func:`parse_wind_table`.
    site_elevation : float
        Elevation of the launch site above mean sea level, [m]
    """
    return parse_wind_table(read_text(Path(path), "wind table"), site_elevation, source=str(path))


def __getattr__(name: str):
    # The sounding and reanalysis readers live in modules of their own (importing
    # WeatherProfile from rtraj_cli.vehicle.weather_profile, as this module does); importing
    # them lazily gives callers one import place for the three readers.
    if name == "read_sounding":
        from rtraj_cli.io.weather_sounding import read_sounding

        return read_sounding
    if name == "read_reanalysis":
        from rtraj_cli.io.weather_reanalysis import read_reanalysis

        return read_reanalysis
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
