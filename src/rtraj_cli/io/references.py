"""Reading other programs' trajectory outputs, for ``rtraj compare`` (seed §3.4): the entry point.

Each reader maps a file's columns and units to rtraj's output names in SI (spec notes §3;
the names are listed in ``rtraj_cli.io.reference_solution``), so that the comparison sees
one kind of solution whatever wrote it. This module tells the formats apart and calls the
reader of each.

Formats (the ``--format`` names), each with where its layout comes from:

- ``rasaero``: RASAero II's flight-simulation CSV export (View Data, Export to CSV): one
  header row ``Time (sec),Stage,Stage Time (sec),Mach Number,...,Altitude (ft),Distance (ft)``,
  imperial units (ft, ft/sec, ft/sec^2, lb), the ``Stage`` column a letter (``B`` booster,
  ``S`` sustainer).
- ``openrocket``: OpenRocket's "Export data" CSV (``core/.../file/CSVExport.java``): comment
  lines (``#``, ``%`` or ``;``) with the simulation name and ``N data points written for M
  variables.``, a commented header ``# Time (s),Altitude (m),...`` with the unit the user chose
  in parentheses (a zero-width space for none), event comments ``# Event APOGEE occurred at
  t=12.3 seconds`` between the rows, a field separator the user chose (comma, semicolon, tab
  or space), and field names in the language of the user's OpenRocket (``Zeit (s),Höhe
  (m),...``).
- ``rocketpy``: RocketPy's ``Flight.export_data`` / ``FlightDataExporter.export_data``: a
  ``numpy.savetxt`` CSV whose first line is ``# Time (s),Z (m),Vz (m/s),...`` (the variables'
  names and units), values written ``%.6f``. Called without variables it writes the raw
  solution ``t x y z vx vy vz e0 e1 e2 e3 w1 w2 w3`` under an 11-name header that leaves the
  velocities out; the reader recognises that layout by its 14 fields and reads it as such.
- ``rtraj``: another ``rtraj run`` result directory.
- a flight log's format (those of ``rtraj log --format``, rtraj_cli.io.flight_logs): the log of
  an altimeter, compared with the flight by rtraj_cli.analysis.compare_log.
  `reference_format` tells a log from a solution: ``auto`` tries the exports' headers first
  and the log readers' signatures only on a file that is no simulation export.

Each format's reader is a module of its own: ``reference_rasaero``, ``reference_openrocket``,
``reference_rocketpy`` and ``reference_rtraj``. The scalar events a file does not state are
derived from its time series (``rtraj_cli.analysis.reference_scalars``).
Columns a reader does not map are listed in ``unknown_columns`` for the caller to report.
Every problem with a file raises :class:`~rtraj_cli.errors.InputError` with one line that
names the file, the line where there is one, and the problem.
"""

from __future__ import annotations

import re
from pathlib import Path

from rtraj_cli.errors import InputError
from rtraj_cli.io.reference_choices import FORMATS
from rtraj_cli.io.reference_openrocket import (
    EVENT_COMMENT,
    OPENROCKET_NAMES,
    TIME_NAMES,
    openrocket_header,
    parse_openrocket,
)
from rtraj_cli.io.reference_rasaero import parse_rasaero
from rtraj_cli.io.reference_rocketpy import parse_rocketpy
from rtraj_cli.io.reference_rtraj import solution_from_results
from rtraj_cli.io.reference_solution import COMMENT, ReferenceSolution, name_and_unit, visible
from rtraj_cli.io.textfiles import read_text

# Names that only one format writes, for telling them apart by the header
_SIGNATURES = {
    "rasaero": {"stage", "stage time", "accel-v", "vel-v", "vel-h", "accel-h", "weight",
                "pitch attitude", "flight path angle", "stability margin", "cg", "cp"},
    "openrocket": {"altitude", "vertical velocity", "vertical acceleration", "total velocity",
                   "total acceleration", "lateral distance", "lateral direction",
                   "drag force", "drag coefficient", "stability margin calibers",
                   "position east of launch", "position north of launch", "propellant mass",
                   "gravitational acceleration", "reynolds number", "air temperature"}
                  | {name for names in OPENROCKET_NAMES.values() for name in names[1:]},
    "rocketpy": {"x", "y", "z", "vx", "vy", "vz", "e0", "e1", "e2", "e3", "w1", "w2", "w3",
                 "ω1", "ω2", "ω3", "ax", "ay", "az", "altitude agl",
                 "speed - velocity magnitude", "net thrust", "aerodynamic drag force",
                 "acceleration magnitude", "dynamic pressure", "angle of attack"},
}  # fmt: skip


def detect_format(text: str, source: str = "<string>") -> str:
    """Return the format of an export from its header: rasaero, openrocket or rocketpy."""
    lines = [line for line in text.splitlines() if line.strip()]
    if not lines:
        raise InputError(f"{source}: empty file")
    first = lines[0]
    if name_and_unit(first.split(",")[0])[0] == "time" and not COMMENT.match(first):
        names = {name_and_unit(c)[0] for c in first.split(",")}
        if "stage" in names or names & _SIGNATURES["rasaero"]:
            return "rasaero"
    header = None
    for line in lines[:200]:
        if EVENT_COMMENT.search(line) or "data points written for" in line:
            return "openrocket"
        body = COMMENT.sub("", line, count=1).strip()
        opening = re.match(r"([^(]*)\(", body)
        # OpenRocket's header may come without its comment character (a user's choice)
        if opening and visible(opening[1]).lower() in TIME_NAMES:
            header = body
            break
    if header is not None:
        cells = openrocket_header("# " + header)[0]
        names = {name_and_unit(c)[0] for c in cells}
        scores = {fmt: len(names & _SIGNATURES[fmt]) for fmt in ("openrocket", "rocketpy")}
        best = max(scores, key=scores.get)
        if scores[best] > 0 and list(scores.values()).count(scores[best]) == 1:
            return best
    raise InputError(
        f"{source}: cannot tell the format from its header ('{first[:60]}'); give "
        "--format rasaero, openrocket, rocketpy or rtraj"
    )


def reference_format(path: str | Path, format: str = "auto") -> tuple[str, str]:
    """Return ("solution" or "log", the format's name) of a REFERENCE, or raise InputError.

    format : one of FORMATS or a flight log's format name; ``auto`` takes a directory as
    rtraj results, a file a simulation export recognises by its header as that export, and
    otherwise a file a log reader recognises by its signature as that log.
    """
    from rtraj_cli.io.flight_logs import DETECT_CHARACTERS, formats

    logs = formats()
    if format in logs:
        return "log", format
    if format not in FORMATS:
        raise InputError(f"--format {format!r}: allowed: {', '.join(FORMATS)}, or a flight log's: {', '.join(logs)}")
    path = Path(path)
    if format != "auto":
        return "solution", format
    if path.is_dir():
        return "solution", "rtraj"
    text = read_text(path, "reference file")
    if not text.strip():
        raise InputError(f"{path}: empty file")
    try:
        return "solution", detect_format(text, str(path))
    except InputError as no_export:
        head = text[:DETECT_CHARACTERS]
        found = next((name for name, log in logs.items() if log.detect(path.name, head)), None)
        if found is None:
            raise InputError(f"{no_export}, or a flight log's: {', '.join(logs)}") from None
        return "log", found


_PARSERS = {"rasaero": parse_rasaero, "openrocket": parse_openrocket, "rocketpy": parse_rocketpy}


def read_reference(path: str | Path, format: str = "auto") -> ReferenceSolution:
    """Return the solution in another program's output file (or an rtraj result directory).

    Parameters
    ----------
    path : str or Path
        The export file, or an ``rtraj run`` output directory.
    format : {"auto", "rtraj", "rasaero", "openrocket", "rocketpy"}
        ``auto`` takes a directory as rtraj results and recognises a file by its header.
    """
    path = Path(path)
    if format not in FORMATS:
        raise InputError(f"--format {format!r}: allowed: {', '.join(FORMATS)}")
    if format == "rtraj" or (format == "auto" and path.is_dir()):
        from rtraj_cli.io.results import read_results

        return solution_from_results(read_results(path))
    text = read_text(path, "reference file")
    fmt = detect_format(text, str(path)) if format == "auto" else format
    return _PARSERS[fmt](text, str(path))
