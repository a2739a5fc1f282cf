"""Flight logs of the altimeters teams fly, read into one record (`FlightLog`).

One module per format, each with a ``FORMAT`` (`LogFormat`): its ``--format`` name, the
device and export it reads, a ``detect`` of its signature on the file's first lines, and a
``read`` of the whole text into a `FlightLog`. `read_flight_log` detects the format (the
modules in READER_MODULES' order: the most specific signatures first, the plain CSV with
units in its header last) or takes the one forced by ``--format``. Every file is read
through io.textfiles (a bounded regular file, UTF-8 or Latin-1). docs/flight-logs.md.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from rtraj_cli.errors import InputError
from rtraj_cli.io.flight_logs.record import EVENT_NAMES, FlightLog
from rtraj_cli.io.textfiles import read_text

__all__ = ["EVENT_NAMES", "FlightLog", "LogFormat", "formats", "read_flight_log"]

# the reader modules, in the order their signatures are tried
READER_MODULES = (
    "altos",  # Altus Metrum AltosUI CSV: eeprom exports and received telemetry
    "blue_raven",  # Featherweight Blue Raven: the USB download's @ LOG_LOW/@ LOG_HIGH lines, the app's CSV
    "raven",  # Featherweight Raven: the FIP CSV, a time column per channel
    "eggtimer",  # Eggtimer: T in ms, Alt, Veloc, Filt_Alt, flags
    "cats_vega",  # CATS Vega: its exported CSVs
    "rrc3",  # Missile Works RRC3 (mDACS): time, altitude, pressure, velocity, temperature, events
    "stratologger",  # PerfectFlite StratoLogger / StratoLoggerCF: text and CSV exports
    "epfl",  # the EPFL Rocket Team's filtered export (Bella Lui): time aprox (s), z (m), v (m/s)
    "plain_csv",  # a CSV with units in its header (time_s, altitude_ft, ...)
)
# the first characters a signature is detected on
DETECT_CHARACTERS = 8192


@dataclass(frozen=True)
class LogFormat:
    """A flight-log format: name (``--format``), the device and export as users name them,
    detect(file name, the file's first DETECT_CHARACTERS characters) -> bool, and
    read(text, source, units) -> FlightLog, where units is ``--units`` ("ft", "m" or None)
    for a file that does not say its units; read raises InputError naming the file, the
    line and what is wrong."""

    name: str
    device: str
    detect: Callable[[str, str], bool]
    read: Callable[[str, str, str | None], FlightLog]


def formats() -> dict[str, LogFormat]:
    """Return the formats by name, in detection order."""
    found = {}
    for module in READER_MODULES:
        log_format = importlib.import_module(f"rtraj_cli.io.flight_logs.{module}").FORMAT
        found[log_format.name] = log_format
    return found


def read_flight_log(path: str | Path, format: str | None = None, units: str | None = None) -> FlightLog:
    """Return the flight log in a file, its format detected or given, or raise InputError.

    format : a name of `formats()` (``--format``), or None to detect it; units : "ft" or
    "m" for a file that does not say its units and whose units cannot be inferred.
    """
    if units is not None and units not in ("ft", "m"):
        raise InputError(f"--units: must be ft or m, got {units!r}")
    known = formats()
    if format is not None and format not in known:
        raise InputError(f"--format: must be one of {', '.join(known)}, got {format!r}")
    text = read_text(path, "flight log")
    if format is None:
        head = text[:DETECT_CHARACTERS]
        found = next((f for f in known.values() if f.detect(Path(path).name, head)), None)
        if found is None:
            raise InputError(
                f"{path}: not a flight log of a format rtraj reads ({', '.join(known)}); give --format "
                "to read it as one, or a CSV with units in its header (time_s, altitude_m)"
            )
    else:
        found = known[format]
    return found.read(text, str(path), units)
