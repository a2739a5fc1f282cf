"""The reader of ECMWF ERA5 pressure-level NetCDF files, as the Copernicus CDS delivers them.

Three layouts are read:

- the classic one (NetCDF 3, ``grib_to_netcdf``): dimensions ``time`` (``hours since
  1900-01-01 00:00:00.0``), ``level`` (millibars), ``latitude``, ``longitude``; variables
  ``z`` (geopotential [m^2/s^2]), ``t`` [K], ``u``, ``v`` [m/s] packed as int16 with
  ``scale_factor``, ``add_offset`` and ``_FillValue``/``missing_value``;
- the newer one (NetCDF 4, HDF5 inside): ``valid_time`` (``seconds since 1970-01-01``) and
  ``pressure_level`` (hPa) instead of ``time`` and ``level``, variables packed or not;
- cfgrib's conversion of a GRIB file (NetCDF 4): ``valid_time`` a coordinate on the
  ``time`` dimension, ``isobaricInhPa`` (hPa), and for an ensemble a dimension ``number``
  (the members), of which ``[wind] member`` picks one.

The time units are read from the file, latitude may run either way, and longitude may be
given from -180 or from 0 deg. NetCDF 3 is read with scipy.io, NetCDF 4 with h5py (the
``weather`` extra), both imported only when a file of theirs is read. A GRIB file (by its
signature, whatever its name) goes to :mod:`rtraj_cli.io.weather_grib`; both readers end in
:mod:`rtraj_cli.io.reanalysis_site`, which makes the profile.
"""

from __future__ import annotations

import math
import re
from datetime import UTC, datetime, timedelta
from pathlib import Path

import numpy as np

from rtraj_cli.errors import InputError
from rtraj_cli.io import weather_checks as checks
from rtraj_cli.io.reanalysis_site import (
    HECTOPASCAL,
    SiteColumns,
    choose_member,
    choose_time,
    grid_words,
    shown_member,
    site_cells,
    site_profile,
)
from rtraj_cli.io.textfiles import NETCDF_FILE_LIMIT, read_bytes
from rtraj_cli.vehicle.weather_profile import WeatherProfile

_DIMENSIONS = {
    "time": ("valid_time", "time"),
    "level": ("pressure_level", "level", "isobaricInhPa"),
    "latitude": ("latitude", "lat"),
    "longitude": ("longitude", "lon"),
}
# unit spellings with everything but letters and digits removed: 'm**2 s**-2' is 'm2s2'
_UNITS = {"z": ("m2s2",), "t": ("k",), "u": ("ms1", "ms"), "v": ("ms1", "ms")}
_LEVEL_UNITS = {"millibars": HECTOPASCAL, "millibar": HECTOPASCAL, "mbar": HECTOPASCAL,
                "mb": HECTOPASCAL, "hpa": HECTOPASCAL, "pa": 1.0}  # fmt: skip
_TIME_UNITS = {"second": 1.0, "minute": 60.0, "hour": 3600.0, "day": 86400.0}
_EXPECTED = "expected an ERA5 pressure-level NetCDF file (variables z, t, u, v) from the CDS"


# ---------------------------------------------------------------- the two backends


def _text(value: object) -> str:
    """Return an attribute as text (scipy gives bytes, h5py bytes, str or 1-element arrays)."""
    if isinstance(value, np.ndarray):
        value = value.reshape(-1)[0] if value.size == 1 else value.tolist()
    if isinstance(value, bytes | np.bytes_):
        return bytes(value).decode("utf-8", "replace")
    return str(value)


def _attr_text(nc: _File, name: str, key: str, default: str) -> str:
    value = nc.attr(name, key)
    return default if value is None else _text(value)


def _number(value: object) -> float:
    return float(np.asarray(value).reshape(-1)[0])


class _NetCDF3:
    """The variables of a NetCDF 3 file, read by scipy.io."""

    def __init__(self, path: Path) -> None:
        from scipy.io import netcdf_file

        self._file = netcdf_file(path, "r", mmap=False)
        self.names = set(self._file.variables)

    def dims(self, name: str) -> tuple[str, ...]:
        return tuple(self._file.variables[name].dimensions)

    def attr(self, name: str, key: str) -> object | None:
        return getattr(self._file.variables[name], key, None)

    def shape(self, name: str) -> tuple[int, ...]:
        return tuple(self._file.variables[name].shape)

    def read(self, name: str, index: tuple = ()) -> np.ndarray:
        return np.array(self._file.variables[name].data[index])

    def close(self) -> None:
        self._file.close()


class _NetCDF4:
    """The variables of a NetCDF 4 (HDF5) file, read by h5py."""

    def __init__(self, path: Path, h5py) -> None:
        self._file = h5py.File(path, "r")
        self.names = {k for k, v in self._file.items() if isinstance(v, h5py.Dataset)}

    def dims(self, name: str) -> tuple[str, ...]:
        # netCDF 4 records a variable's dimensions as HDF5 dimension scales attached to it
        dataset = self._file[name]
        if any(len(axis) == 0 for axis in dataset.dims):
            return ()
        return tuple(axis[0].name.rsplit("/", 1)[-1] for axis in dataset.dims)

    def attr(self, name: str, key: str) -> object | None:
        return self._file[name].attrs.get(key)

    def shape(self, name: str) -> tuple[int, ...]:
        return tuple(self._file[name].shape)

    def read(self, name: str, index: tuple = ()) -> np.ndarray:
        return np.array(self._file[name][index])

    def close(self) -> None:
        self._file.close()


_File = _NetCDF3 | _NetCDF4


def _signature(path: Path) -> bytes:
    """Return a file's first bytes, which tell its format (the file checked as a reanalysis file)."""
    return read_bytes(path, "reanalysis file", NETCDF_FILE_LIMIT, head=8)


def _open(path: Path, magic: bytes) -> _File:
    """Return the NetCDF file opened by the backend its signature calls for."""
    if magic[:4] in (b"CDF\x01", b"CDF\x02"):
        opener, kind = _NetCDF3, "NetCDF 3"
    elif magic == b"\x89HDF\r\n\x1a\n":
        try:
            import h5py
        except ImportError:
            raise InputError(
                f"{path}: is NetCDF 4 (HDF5): pip install 'rtraj[weather]' to read it"
            ) from None
        opener, kind = (lambda p: _NetCDF4(p, h5py)), "NetCDF 4"
    elif magic[:4] == b"CDF\x05":
        raise InputError(f"{path}: is NetCDF 3 with 64-bit data (CDF-5), not read; {_EXPECTED}")
    else:
        raise InputError(f"{path}: not a NetCDF file; {_EXPECTED}, or a GRIB file")
    try:
        return opener(path)
    except Exception as exc:  # the libraries raise many types for a corrupt file
        raise InputError(f"{path}: cannot read the {kind} file ({exc})") from None


# ---------------------------------------------------------------- reading the file


def _find(nc: _File, source: str, role: str) -> str:
    name = next((n for n in _DIMENSIONS[role] if n in nc.names), None)
    if name is None:
        raise InputError(
            f"{source}: no {' or '.join(map(repr, _DIMENSIONS[role]))} variable "
            f"(the file has {', '.join(sorted(nc.names)) or 'no variables'}); {_EXPECTED}"
        )
    return name


def _decoded(nc: _File, name: str, index: tuple = ()) -> np.ndarray:
    """Return a variable's values as float64, unpacked, its fill values NaN."""
    raw = nc.read(name, index)
    values = raw.astype(float)
    for key in ("_FillValue", "missing_value"):
        fill = nc.attr(name, key)
        if fill is not None:
            values[raw == np.asarray(fill).reshape(-1)[0]] = math.nan
    scale, offset = nc.attr(name, "scale_factor"), nc.attr(name, "add_offset")
    if scale is not None:
        values *= _number(scale)
    if offset is not None:
        values += _number(offset)
    return values


def _times(nc: _File, name: str, source: str) -> list[datetime]:
    """Return the file's times as UTC datetimes, from the units and calendar it states."""
    units = _attr_text(nc, name, "units", "")
    match = re.fullmatch(
        r"\s*(second|minute|hour|day)s?\s+since\s+(\d{1,4})-(\d{1,2})-(\d{1,2})"
        r"(?:[ T](\d{1,2}):(\d{1,2})(?::(\d{1,2})(?:\.\d*)?)?)?\s*(?:Z|UTC|[+-]00:?00)?\s*",
        units,
        re.IGNORECASE,
    )
    if match is None:
        raise InputError(
            f"{source}: variable {name!r} has units {units!r}; expected e.g. "
            "'hours since 1900-01-01 00:00:00.0' or 'seconds since 1970-01-01'"
        )
    calendar = _attr_text(nc, name, "calendar", "standard").lower()
    if calendar not in ("standard", "gregorian", "proleptic_gregorian"):
        raise InputError(f"{source}: variable {name!r} has calendar {calendar!r}; expected standard")
    step = _TIME_UNITS[match[1].lower()]
    y, mo, d, h, mi, s = (int(g) if g else 0 for g in match.groups()[1:7])
    try:
        epoch = datetime(y, mo, d, h, mi, s, tzinfo=UTC)
    except ValueError as exc:  # 'hours since 1900-13-01'
        raise InputError(f"{source}: variable {name!r} has units {units!r}: not a date ({exc})") from None
    values = np.asarray(nc.read(name), dtype=float).reshape(-1)
    times = []
    for k, value in enumerate(values):
        try:
            times.append(epoch + timedelta(seconds=round(float(value) * step)))
        except (ValueError, OverflowError):  # NaN, or beyond the years datetime holds
            raise InputError(f"{source}: variable {name!r} holds {value:g} at index {k}; every "
                             f"time must be a finite number of {units!r} within years 1 to 9999") from None
    return times


def _column(
    nc: _File,
    name: str,
    dims: dict[str, str],
    picked: dict[str, int | slice],
    cells: tuple[tuple[int, int, float], tuple[int, int, float]],
    source: str,
) -> np.ndarray:
    """Return a variable's values on the levels, interpolated bilinearly to the site.

    dims : the level, latitude and longitude dimensions' names; picked : the index taken
    of other dimensions (the time's, the members' 'number'), or a slice of them (their axes
    then come first, in picked's order: a campaign's weather draws read every time at once);
    cells : (i0, i1, weight of i1) in latitude, then the same in longitude.
    """
    var_dims = nc.dims(name)
    expected = [*picked, dims["level"], dims["latitude"], dims["longitude"]]
    if set(expected) - set(var_dims):
        raise InputError(f"{source}: variable {name!r} has dimensions {var_dims}; expected ({', '.join(expected)})")
    (i0, i1, wi), (j0, j1, wj) = cells
    index: list[int | slice] = []
    for dim, size in zip(var_dims, nc.shape(name)):
        if dim in picked:
            index.append(picked[dim])
        elif dim == dims["latitude"]:
            index.append(slice(min(i0, i1), max(i0, i1) + 1))
        elif dim == dims["longitude"]:
            index.append(slice(min(j0, j1), max(j0, j1) + 1))
        elif dim == dims["level"]:
            index.append(slice(None))
        elif size == 1:
            index.append(0)  # e.g. a one-element 'expver' dimension
        else:
            # ERA5 mixed with ERA5T has 'expver' of 2, each hour in one of them: which one
            # holds the launch hour is the user's to settle, not a guess of the reader's
            raise InputError(
                f"{source}: variable {name!r} has a dimension {dim!r} of {size}; expected "
                f"only ({', '.join(expected)}); keep one {dim} in the download"
            )
    block = _decoded(nc, name, tuple(index))
    axes = [d for d in picked if isinstance(picked[d], slice)] + [dims[k] for k in ("level", "latitude", "longitude")]
    kept = [d for d in var_dims if d in axes]
    block = np.transpose(block, [kept.index(d) for d in axes])
    a0, a1 = i0 - min(i0, i1), i1 - min(i0, i1)
    b0, b1 = j0 - min(j0, j1), j1 - min(j0, j1)
    return (
        (1 - wi) * (1 - wj) * block[..., a0, b0]
        + (1 - wi) * wj * block[..., a0, b1]
        + wi * (1 - wj) * block[..., a1, b0]
        + wi * wj * block[..., a1, b1]
    )


def _check_units(nc: _File, name: str, source: str) -> None:
    units = nc.attr(name, "units")
    if units is not None and re.sub(r"[^a-z0-9]", "", _text(units).lower()) not in _UNITS[name]:
        raise InputError(
            f"{source}: variable {name!r} has units {_text(units)!r}; ERA5's {name} is in "
            + {"z": "m**2 s**-2 (geopotential)", "t": "K"}.get(name, "m s**-1")
        )




def _time_dimension(nc: _File, name: str, source: str) -> str | None:
    """Return the dimension the time variable runs along (None for a scalar time).

    It is the variable's own name for a coordinate variable (``time``, ``valid_time`` of the
    CDS) and another for cfgrib's ``valid_time``, a coordinate on the ``time`` dimension.
    """
    own, shape = nc.dims(name), nc.shape(name)
    if len(shape) > 1:
        raise InputError(f"{source}: variable {name!r} has dimensions {own}; expected one time dimension")
    return (own[0] if own else name) if shape else None


def _members(nc: _File, source: str) -> tuple[str | None, list[int] | None]:
    """Return the ensemble members' dimension (None if there is none) and the members, or
    (None, None) for a file without members: a ``number`` dimension or scalar variable."""
    dimension = "number" in nc.dims("z")
    if "number" not in nc.names:
        return ("number", list(range(nc.shape("z")[nc.dims("z").index("number")]))) if dimension else (None, None)
    values = np.asarray(nc.read("number"), dtype=float).reshape(-1)
    if not (np.isfinite(values).all() and np.all(values == np.round(values))):
        raise InputError(f"{source}: variable 'number' (the ensemble members) must hold whole numbers")
    return ("number" if dimension else None), [int(v) for v in values]


def _layout(nc: _File, source: str, winds: bool) -> tuple[dict[str, str], list[str], np.ndarray, np.ndarray, np.ndarray]:
    """Return a NetCDF file's dimensions by role, its fields (of z, t, u, v), its latitudes
    and longitudes [deg] and its levels' pressures [Pa], each checked."""
    dims = {role: _find(nc, source, role) for role in _DIMENSIONS}
    for name in ("z", "u", "v") if winds else ("z",):
        if name not in nc.names:
            raise InputError(
                f"{source}: no variable {name!r} (the file has "
                f"{', '.join(sorted(nc.names))}); {_EXPECTED}"
            )
    names = [n for n in ("z", "t", "u", "v") if n in nc.names]
    for name in names:
        _check_units(nc, name, source)
    lat = np.asarray(nc.read(dims["latitude"]), dtype=float).reshape(-1)
    lon = np.asarray(nc.read(dims["longitude"]), dtype=float).reshape(-1)
    if not (np.isfinite(lat).all() and np.isfinite(lon).all()):
        raise InputError(f"{source}: {dims['latitude']!r} and {dims['longitude']!r} must hold finite numbers of degrees")
    level = np.asarray(nc.read(dims["level"]), dtype=float).reshape(-1)
    level_units = _attr_text(nc, dims["level"], "units", "hPa").strip().lower()
    if level_units not in _LEVEL_UNITS:
        raise InputError(
            f"{source}: variable {dims['level']!r} has units {level_units!r}; expected "
            "millibars, hPa or Pa"
        )
    pressure = level * _LEVEL_UNITS[level_units]
    bad = next((k for k, value in enumerate(pressure) if checks.pressure_problem(value)), None)
    if bad is not None:
        raise InputError(f"{source}: variable {dims['level']!r} holds {level[bad]:g} {level_units} at index {bad}: "
                         f"a pressure level {checks.pressure_problem(pressure[bad])}")  # fmt: skip
    return dims, names, lat, lon, pressure


def _profile(
    nc: _File, source: str, time: datetime, latitude: float, longitude: float, member: int | None, winds: bool
) -> SiteColumns:
    """Return the columns of a NetCDF file at the site, at one time and member."""
    dims, names, lat, lon, pressure = _layout(nc, source, winds)
    wanted = time.astimezone(UTC)
    at_time = choose_time(_times(nc, dims["time"], source), wanted, source)
    member_dimension, members = _members(nc, source)
    at_member = choose_member(members, member, source)
    picked = {}
    if (time_dimension := _time_dimension(nc, dims["time"], source)) is not None:
        picked[time_dimension] = at_time
    if member_dimension is not None:
        picked[member_dimension] = at_member
    cells = site_cells(lat, lon, latitude, longitude, source)
    columns = {n: _column(nc, n, dims, picked, cells, source) for n in names}
    return SiteColumns("ERA5", wanted, shown_member(members, at_member, member), pressure, columns,
                       grid_words(lat, lon, cells))


def read_columns(
    path: str | Path, time: datetime, latitude: float, longitude: float, member: int | None = None,
    winds: bool = True,
) -> SiteColumns:
    """Return the columns at the site of a NetCDF or GRIB file (by its signature), one valid time.

    winds : whether the file must hold u and v (False reads a file of the air only, z and t).
    The arguments are :func:`read_reanalysis`'s.
    """
    if time.tzinfo is None or time.utcoffset() is None:
        raise ValueError(f"time must be timezone-aware (UTC), got {time!r}")
    path = Path(path)
    magic = _signature(path)
    if magic[:4] == b"GRIB":
        from rtraj_cli.io.weather_grib import read_grib_columns

        return read_grib_columns(path, time, latitude, longitude, member, winds)
    nc = _open(path, magic)
    try:
        return _profile(nc, str(path), time, latitude, longitude, member, winds)
    finally:
        nc.close()


def read_reanalysis(
    path: str | Path, time: datetime, latitude: float, longitude: float, member: int | None = None
) -> WeatherProfile:
    """Return the wind, temperature and pressure above a site at one time of a gridded file.

    Parameters
    ----------
    path : str or Path
        An ERA5 pressure-level NetCDF file (NetCDF 3, or NetCDF 4 with h5py installed) with
        geopotential ``z`` [m^2/s^2], wind ``u``, ``v`` [m/s] and optionally temperature
        ``t`` [K] on (time, level, latitude, longitude); or a GRIB 1 or 2 file of the same
        fields on pressure levels (:mod:`rtraj_cli.io.weather_grib`, ecCodes installed).
    time : datetime
        The (valid) time to read, timezone-aware; it must be one of the file's times (no
        interpolation in time).
    latitude : float
        Geodetic latitude of the site, [deg]
    longitude : float
        Longitude of the site, east positive, [deg]
    member : int or None
        The ensemble member to read (``number``); needed when the file holds several,
        refused when it holds none.

    The columns of the four grid points around the site are interpolated bilinearly in
    latitude and longitude; the geopotential becomes geometric altitude above mean sea
    level (:func:`rtraj_cli.io.reanalysis_site.level_altitudes`). Levels are sorted by
    altitude; a level with a missing value at the site is left out (the description says so).
    """
    columns = read_columns(path, time, latitude, longitude, member)
    return site_profile(columns, str(path), latitude, longitude)
