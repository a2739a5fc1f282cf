"""The EPFL Rocket Team's filtered flight-computer export (Bella Lui, 2020) read into a `FlightLog`.

The file RocketPy ships as ``data/rockets/EPFL_Bella_Lui/bella_lui_flight_data_filtered.csv``
(MIT; tests/data/flights/bella_lui/SOURCE.md) has one header line and five columns::

    useless,time(not s),time aprox (s),z (m),v (m/s)
    410290,14368,0.00,0.201,5.028

Read: ``time aprox (s)`` [s], from liftoff as the flight computer gives it (its time 0 is
its own launch detection: the rocket is 0.2 m up at 5 m/s there); ``z (m)`` [m], the
filtered altitude above the ground, as given (not zeroed again: its first row is already
above the pad); ``v (m/s)`` [m/s], the filtered vertical speed. The first two columns (a
counter and the computer's clock in unstated units) are not read.

The export goes on after touchdown: the filter's altitude falls below the pad (to -15.6 m)
and settles there. The flight ends at the last row before the altitude first goes below the
pad after the highest altitude; the rows after it are dropped (said in ``inferred``). On
Bella Lui's file that keeps the first 573 rows, the ones RocketPy's acceptance test compares.
"""

from __future__ import annotations

import numpy as np

from rtraj_cli.errors import InputError
from rtraj_cli.io.flight_logs import FlightLog, LogFormat
from rtraj_cli.io.flight_logs.liftoff import detect_liftoff, implausible
from rtraj_cli.io.flight_logs.table import parse_table

DEVICE = "EPFL Rocket Team flight computer (filtered export: time, z, v)"
COLUMNS = {"time": "time aprox (s)", "altitude": "z (m)", "vertical_speed": "v (m/s)"}


def _columns(names) -> dict[str, int] | None:
    """Return where each of COLUMNS is in a header's names, or None if one is missing."""
    names = [name.strip().strip('"').lower() for name in names]
    found = {key: names.index(name) for key, name in COLUMNS.items() if name in names}
    return found if len(found) == len(COLUMNS) else None


def detect(name: str, head: str) -> bool:
    """Return whether a file's first line names the export's time, z and v columns."""
    first = next((line for line in head.splitlines() if line.strip()), "")
    return _columns(first.split(",")) is not None


def read(text: str, source: str, units: str | None) -> FlightLog:
    """Return the FlightLog of the EPFL filtered export (SI: ``units`` not used)."""
    table = parse_table(text, source)
    columns = _columns(table.header)
    if columns is None:
        raise InputError(f"{source}: line 1: no {', '.join(COLUMNS.values())} columns (EPFL filtered export)")
    time_s = table.numbers(columns["time"])
    altitude = table.numbers(columns["altitude"])
    speed = table.numbers(columns["vertical_speed"])
    lines = table.line_numbers
    if len(time_s) < 3 or not np.all(np.isfinite(time_s)) or np.any(np.diff(time_s) < 0):
        raise InputError(f"{source}: the time column {COLUMNS['time']!r} must be numbers in increasing order")
    detect_liftoff(time_s, altitude, source)  # a log of no flight is refused
    inferred = ["liftoff at the file's time 0 (the flight computer's launch detection): time as given",
                "altitude as given: the filtered altitude above the ground (not zeroed again)"]  # fmt: skip
    top = int(np.nanargmax(altitude))
    below = np.flatnonzero(altitude[top:] < 0.0)
    if below.size:
        end = top + int(below[0])
        inferred.append(
            f"rows from line {lines[end]} ({time_s[end]:.2f} s) on dropped: the altitude below the "
            f"pad after the descent, the filter after touchdown; {end} rows of flight kept"
        )
        time_s, altitude, speed, lines = time_s[:end], altitude[:end], speed[:end], lines[:end]
    return FlightLog(
        source=source,
        device=DEVICE,
        format="epfl",
        time_s=time_s,
        altitude_m=altitude,
        vertical_speed_m_s=speed,
        inferred=tuple(inferred),
        warnings=implausible(time_s, altitude, speed, lines, source),
    )


FORMAT = LogFormat("epfl", DEVICE, detect, read)
