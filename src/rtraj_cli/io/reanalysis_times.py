"""The times an ERA5 reanalysis file holds, as `rtraj window` needs them before it flies.

The reader of the file's columns (`weather_reanalysis.read_reanalysis`) reads one hour; a
launch window asks first which hours there are. The same backends, the same time
variable (``valid_time`` or ``time``) and the same decoding of its units are used, so a
time listed here is one `read_reanalysis` finds.
"""

from __future__ import annotations

from datetime import datetime
from pathlib import Path

from rtraj_cli.io.weather_reanalysis import _find, _open, _times


def reanalysis_times(path: str | Path) -> list[datetime]:
    """Return the times of an ERA5 pressure-level NetCDF file, UTC, in the file's order.

    Raises InputError naming the file when it is not one (`weather_reanalysis`'s messages).
    """
    source = str(path)
    nc = _open(Path(path))
    try:
        return _times(nc, _find(nc, source, "time"), source)
    finally:
        nc.close()
