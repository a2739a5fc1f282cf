"""The times a reanalysis (or forecast) file holds, as `rtraj window` needs them before it flies.

The reader of the file's columns (`weather_reanalysis.read_reanalysis`) reads one hour; a
launch window asks first which hours there are. The same backends, the same time
variable (``valid_time`` or ``time``) and the same decoding of its units are used, so a
time listed here is one `read_reanalysis` finds; a GRIB file's are its fields' valid times.
"""

from __future__ import annotations

from datetime import datetime
from pathlib import Path

from rtraj_cli.io.weather_reanalysis import _find, _open, _signature, _times


def reanalysis_times(path: str | Path) -> list[datetime]:
    """Return the times of an ERA5 pressure-level NetCDF file, UTC, in the file's order, or the
    valid times of a GRIB file's pressure-level fields, in order.

    Raises InputError naming the file when it is not one (`weather_reanalysis`'s messages).
    """
    source = str(path)
    magic = _signature(Path(path))
    if magic[:4] == b"GRIB":
        from rtraj_cli.io.weather_grib import read_grib_times

        return read_grib_times(path)
    nc = _open(Path(path), magic)
    try:
        return _times(nc, _find(nc, source, "time"), source)
    finally:
        nc.close()
