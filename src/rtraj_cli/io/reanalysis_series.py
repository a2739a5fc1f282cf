"""A gridded weather file's profiles at the site for many valid times and members at once.

A campaign that draws the ensemble member or the launch hour (`vehicle.weather_draws`)
needs the site's profile of each candidate. Reading them one by one, as
`weather_reanalysis.read_reanalysis` reads one hour, opens the file for each (and scipy
reads a NetCDF 3 file whole at each opening): a file of years, once per sample. Here the
four grid columns around the site are read for every time and member wanted in one go (a
NetCDF variable's block of the times' span, a GRIB file's messages of those times in one
pass), and each (time, member) becomes the :class:`SiteColumns` `read_reanalysis` makes of
it: the same numbers, so that a sample's profile is the one ``rtraj run --set
wind.time=...`` (or ``wind.member=...``) reads, bit for bit.
"""

from __future__ import annotations

import os
from datetime import UTC, datetime
from pathlib import Path

from rtraj_cli.io.reanalysis_site import (
    SiteColumns,
    choose_member,
    choose_time,
    grid_words,
    shown_member,
    site_cells,
    site_profile,
)
from rtraj_cli.io.weather_reanalysis import (
    _column,
    _layout,
    _members,
    _open,
    _signature,
    _time_dimension,
    _times,
)
from rtraj_cli.vehicle.weather_profile import WeatherProfile

Key = tuple[datetime, int | None]
"""A valid time (UTC) and an ensemble member (None: the file's only one, or none)."""


def file_members_and_times(path: str | Path) -> tuple[list[int] | None, list[datetime]]:
    """Return a file's ensemble members (None: it has none) and its valid times (UTC, ascending)."""
    path = Path(path)
    source = str(path)
    magic = _signature(path)
    if magic[:4] == b"GRIB":
        from rtraj_cli.io.weather_grib import _headers

        messages, _ = _headers(path, source)
        members = sorted({m.member for m in messages if m.member is not None}) or None
        return members, sorted({m.valid for m in messages})
    nc = _open(path, magic)
    try:
        dims, *_ = _layout(nc, source, winds=True)
        return _members(nc, source)[1], sorted(_times(nc, dims["time"], source))
    finally:
        nc.close()


def read_site_series(path: str | Path, keys: list[Key], latitude: float, longitude: float) -> list[SiteColumns]:
    """Return the site's columns of a NetCDF or GRIB file at each (valid time, member) of keys.

    Raises InputError as `read_reanalysis` does (a time or a member the file lacks, the site
    outside the grid, a field missing).
    """
    path = Path(path)
    source = str(path)
    magic = _signature(path)
    if magic[:4] == b"GRIB":
        from rtraj_cli.io.weather_grib import read_grib_series

        return read_grib_series(path, list(keys), latitude, longitude)
    nc = _open(path, magic)
    try:
        dims, names, lat, lon, pressure = _layout(nc, source, winds=True)
        times = _times(nc, dims["time"], source)
        member_dimension, members = _members(nc, source)
        wanted = [(time.astimezone(UTC), member) for time, member in keys]
        at_time = [choose_time(times, time, source) for time, _ in wanted]
        at_member = [choose_member(members, member, source) for _, member in wanted]
        picked, offsets = {}, []  # each sliced dimension and where its slice starts
        if (time_dimension := _time_dimension(nc, dims["time"], source)) is not None:
            picked[time_dimension] = slice(min(at_time), max(at_time) + 1)
            offsets.append((at_time, min(at_time)))
        if member_dimension is not None:
            picked[member_dimension] = slice(min(at_member), max(at_member) + 1)
            offsets.append((at_member, min(at_member)))
        cells = site_cells(lat, lon, latitude, longitude, source)
        blocks = {n: _column(nc, n, dims, picked, cells, source) for n in names}
        grid = grid_words(lat, lon, cells)
        series = []
        for k, (time, member) in enumerate(wanted):
            index = tuple(positions[k] - first for positions, first in offsets)
            columns = {n: block[index] for n, block in blocks.items()}
            series.append(SiteColumns("ERA5", time, shown_member(members, at_member[k], member), pressure, columns,
                                      grid))  # fmt: skip
        return series
    finally:
        nc.close()


_PROFILES: dict[tuple, dict[Key, WeatherProfile]] = {}


def series_profiles(path: str, keys: tuple[Key, ...], latitude: float, longitude: float,
                    digest: str) -> dict[Key, WeatherProfile]:  # fmt: skip
    """Return the site's weather profile at each (valid time, member) of keys, read once per
    process, file version and digest (a name of the keys, cheaper to compare than them)."""
    try:
        info = os.stat(path)
        stamp = (info.st_mtime_ns, info.st_size)
    except OSError:
        stamp = None  # the reader says what is wrong with the file
    cache_key = (path, stamp, latitude, longitude, digest)
    profiles = _PROFILES.get(cache_key)
    if profiles is None:
        columns = read_site_series(path, list(keys), latitude, longitude)
        profiles = {key: site_profile(c, path, latitude, longitude) for key, c in zip(keys, columns)}
        if len(_PROFILES) >= 4:
            _PROFILES.clear()
        _PROFILES[cache_key] = profiles
    return profiles
