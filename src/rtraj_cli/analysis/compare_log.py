"""The comparison of a simulated flight with a flight log (``rtraj compare RESULTS LOG``, issue 25).

Built once by :func:`compare_with_log` from an ``rtraj run`` result and a
:class:`~rtraj_cli.io.flight_logs.FlightLog`; the tables, the JSON, the Parquet file and the
plots only read it.

- **Alignment.** The log's time is from liftoff and its altitude above the pad (every reader
  gives it so). rtraj's clock starts at ignition (t = 0) and its vehicle may sit on the rail
  until the thrust lifts it; its liftoff is the last output point before its altitude first
  rises above the first one, and its "altitude above the pad" its z less z there (the
  altimeter reads its pad altitude as zero). Both series are then compared from liftoff.
- **Quantities**: what the log measures: altitude ``z``, vertical speed ``vz`` and
  acceleration ``az`` where the device logs them. A device's acceleration is taken along its
  axis with gravity removed; it is rtraj's vertical acceleration while the rocket flies near
  vertical, not under a canopy (said in a note).
- **Derivatives**: both sides alike, numerically on their own samples
  (:func:`rtraj_cli.analysis.metrics.time_derivative`), as a log has no exact derivatives:
  a flight compared with its own trajectory written as a log then gives zero everywhere.
- **Phases**: the seed's time-series metrics (eqs. 3.4.2-3.4.4) over the whole overlap, the
  ascent (liftoff to the log's apogee) and the descent (from it), each recomputed on its own
  span (the minima of eq. 3.4.2 and the integral from the phase's start).
- **Scalars**, each like for like. The apogee and its time: the log's highest sample within
  half the filter span of `flight_from_log`'s filtered apogee, against rtraj's summary. The
  burnouts (a log sees one where the vertical speed peaks), the highest vertical speed, the
  descent rate under each canopy and the flight time (landing less liftoff, where a log
  comes to rest): `flight_from_log` of the log against `flight_from_log` of rtraj's flight
  sampled at the log's times (`log_twin`), so that both go through the same estimators with
  the same biases. Each gets d (eq. 3.4.1) and the signed error (rtraj - log) / log.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rtraj_cli.analysis.compare import Comparison, compare_solutions
from rtraj_cli.analysis.flight_log_events import APOGEE_FILTER_S, flight_from_log
from rtraj_cli.analysis.metrics import (
    TAU_CHOICES,
    accumulated_difference,
    cumulative_norm,
    pointwise_relative_difference,
    relative_difference,
)
from rtraj_cli.errors import InputError
from rtraj_cli.io.flight_logs import FlightLog
from rtraj_cli.io.reference_solution import ReferenceSolution, unique_time_indices

LOG_SERIES = {"z": "altitude_m", "vz": "vertical_speed_m_s", "az": "acceleration_m_s2"}
"""The quantities a log can carry: rtraj's name -> the FlightLog series."""
PHASES = ("flight", "ascent", "descent")
LOG_SCALARS: dict[str, tuple[str, str]] = {
    "apogee_m": ("apogee (above the pad)", "m"),
    "apogee_time_s": ("apogee time", "s"),
    "burnout_time_stage1_s": ("burnout 1 time (peak vz)", "s"),
    "burnout_altitude_stage1_m": ("burnout 1 altitude", "m"),
    "burnout_time_stage2_s": ("burnout 2 time (peak vz)", "s"),
    "burnout_altitude_stage2_m": ("burnout 2 altitude", "m"),
    "max_vertical_speed_m_s": ("max vertical speed", "m/s"),
    "drogue_descent_rate_m_s": ("drogue descent rate", "m/s"),
    "main_descent_rate_m_s": ("main descent rate", "m/s"),
    "flight_time_s": ("flight time (liftoff to landing)", "s"),
}
"""The scalars of a log comparison, in the order shown: name -> (label, unit)."""


@dataclass
class PhaseMetrics:
    """The §3.4 metrics of one quantity over one phase: the largest delta of the function
    and its two derivatives, and varsigma(t1; tau) of the phase for each tau."""

    max_delta: tuple[float, float, float]
    varsigma: dict[str, float]


@dataclass
class LogComparison(Comparison):
    """A Comparison of a simulated flight with a log, with the phases, signed errors and the
    series of the overlay plot (times from liftoff [s], altitudes above the pad [m])."""

    errors: dict[str, float] = field(default_factory=dict)  # name -> (rtraj - log) / log
    spans: dict[str, tuple[float, float]] = field(default_factory=dict)  # phase -> [s]
    phases: dict[str, dict[str, PhaseMetrics]] = field(default_factory=dict)
    overlay: dict[str, np.ndarray] = field(default_factory=dict)  # log_t, log_z, rtraj_t, rtraj_z
    events: list[tuple[str, float, float]] = field(default_factory=list)  # (name, log t, rtraj t)
    liftoff_s: float = 0.0  # rtraj's liftoff on its own clock [s]
    pad_altitude_m: float = 0.0  # rtraj's z at liftoff [m]
    body: int = 0


def body_trajectory(stored, body: int) -> tuple[dict[str, np.ndarray], dict]:
    """Return (t, z, vz, az of what ``body`` flew, its summary figures) of a result.

    Body 0 is the vehicle; spent stage k flew with the stack until its separation (the
    first time of its own rows), then on its own; its summary is summary.json's
    ``bodies`` entry ``stage<k>``. A body the results lack raises InputError.
    """
    if body not in stored.bodies:
        spent = [b for b in stored.bodies if b > 0]
        raise InputError(
            f"--body {body}: {stored.directory} has no such body; it has 0 (the vehicle)"
            + (f" and spent stage(s) {', '.join(map(str, spent))}" if spent else " and no spent stage")
        )
    vehicle = stored.for_body(0).trajectory
    names = ("t", "z", "vz", "az")
    if body == 0:
        rows = {name: np.asarray(vehicle[name], dtype=float) for name in names}
        summary = dict(stored.summary)
        stages = len(summary.get("burnout_time_s") or {})
    else:
        own = stored.for_body(body).trajectory
        separation = float(own["t"][0])
        before = np.asarray(vehicle["t"]) < separation
        rows = {name: np.concatenate((np.asarray(vehicle[name])[before], own[name])).astype(float) for name in names}
        entry = next((b for b in stored.summary.get("bodies", []) or [] if b.get("name") == f"stage{body}"), {})
        summary = {"apogee_m": entry.get("apogee_m"), "apogee_time_s": entry.get("apogee_time_s"),
                   "flight_time_s": entry.get("impact_time_s"),
                   "burnout_time_s": stored.summary.get("burnout_time_s")}  # fmt: skip
        stages = body
    keep = unique_time_indices(rows["t"])
    rows = {name: values[keep] for name, values in rows.items()}
    burnouts = summary.get("burnout_time_s") or {}
    values = list(burnouts.values()) if isinstance(burnouts, dict) else list(burnouts)
    summary["burnout_times"] = [float(v) for v in values[:stages] if v is not None]
    return rows, summary


def liftoff_index(z: np.ndarray) -> int:
    """Return the row of liftoff: the last one before the altitude first rises above the first's."""
    moved = np.flatnonzero(z > z[0])
    return max(int(moved[0]) - 1, 0) if moved.size else 0


def log_solution(log: FlightLog) -> ReferenceSolution:
    """Return a log's series as a reference solution (rtraj's names, strictly increasing t)."""
    t = np.asarray(log.time_s, dtype=float)
    keep = unique_time_indices(t)
    columns = {"t": t[keep]}
    for name, series in LOG_SERIES.items():
        values = getattr(log, series)
        if values is not None:
            columns[name] = np.asarray(values, dtype=float)[keep]
    return ReferenceSolution(log.source, log.format, columns, notes=list(log.inferred))


def phase_metrics(comparison: Comparison, start: float, end: float) -> dict[str, PhaseMetrics]:
    """Return the metrics of every compared quantity over the grid's times in start..end [s]."""
    rows = (comparison.t >= start) & (comparison.t <= end)
    t = comparison.t[rows]
    found = {}
    for name, q in comparison.quantities.items():
        delta = [pointwise_relative_difference(a[rows], b[rows]) for a, b in zip(q.reference, q.rtraj)]
        varsigma = {tau: float(cumulative_norm(accumulated_difference(t, *delta, tau=tau))[-1])
                    for tau in TAU_CHOICES} if len(t) else {tau: math.nan for tau in TAU_CHOICES}  # fmt: skip
        found[name] = PhaseMetrics(tuple(float(np.max(d)) if len(d) else math.nan for d in delta), varsigma)
    return found


def _log_apogee(log: FlightLog, flight) -> tuple[float, float]:
    """Return (time [s], altitude [m]) of the log's highest sample within half the filter span
    of the filtered apogee: the peak itself on a smooth log, where the running median reads low
    by the curvature over its window, and never a spike elsewhere."""
    apogee = flight.event("apogee")
    t, z = np.asarray(log.time_s, dtype=float), np.asarray(log.altitude_m, dtype=float)
    near = np.flatnonzero((np.abs(t - apogee.time_s) <= APOGEE_FILTER_S / 2) & np.isfinite(z))
    if not near.size:
        return apogee.time_s, apogee.altitude_m
    top = near[int(np.argmax(z[near]))]
    return float(t[top]), float(z[top])


def log_twin(log: FlightLog, rtraj: dict[str, np.ndarray]) -> FlightLog:
    """Return rtraj's flight as the log's device would have logged it: its altitude (and the
    vertical speed and acceleration where the log has them) at the log's sample times, on the
    pad before liftoff and at rest after touchdown; time from liftoff, altitude above the pad."""
    t = np.asarray(log.time_s, dtype=float)
    inside = (t >= rtraj["t"][0]) & (t <= rtraj["t"][-1])
    series = {}
    for name, column in (("vertical_speed_m_s", "vz"), ("acceleration_m_s2", "az")):
        if getattr(log, name) is not None:
            series[name] = np.where(inside, np.interp(t, rtraj["t"], rtraj[column]), 0.0)
    return FlightLog(log.source, "rtraj", "rtraj", t, np.interp(t, rtraj["t"], rtraj["z"]), **series)


def _twin_figures(log: FlightLog, flight) -> dict[str, float]:
    """Return the figures both a log and its twin give through the same estimators: burnouts
    (time, altitude), the highest vertical speed, the descent rate under each canopy, the
    flight time (landing less liftoff, where the log comes to rest)."""
    found: dict[str, float] = {}
    burnouts = [e for e in flight.events if e.name.startswith("burnout")]
    for stage, event in enumerate(burnouts[:2], start=1):
        found[f"burnout_time_stage{stage}_s"] = event.time_s
        found[f"burnout_altitude_stage{stage}_m"] = event.altitude_m
    speed = log.vertical_speed_m_s if log.vertical_speed_m_s is not None else flight.vertical_speed_m_s
    found["max_vertical_speed_m_s"] = float(np.nanmax(speed))
    for rate in flight.descent_rates:
        found[f"{rate.canopy}_descent_rate_m_s"] = rate.rate_m_s
    if flight.flight_time_s is not None:
        found["flight_time_s"] = flight.flight_time_s
    return found


def _scalars(log: FlightLog, flight, rtraj: dict[str, np.ndarray], summary: dict, t_l: float, pad: float):
    """Return ({name: log value}, {name: rtraj value}, notes) of the log comparison's scalars.

    The apogee and its time are rtraj's own (summary.json, from liftoff and above the pad);
    the other figures are those the same estimators (`flight_from_log`) give
    of rtraj's flight as the log's device would have logged it (`log_twin`), like for like.
    """
    theirs = _twin_figures(log, flight)
    ours = _twin_figures(log_twin(log, rtraj), flight_from_log(log_twin(log, rtraj)))
    theirs["apogee_time_s"], theirs["apogee_m"] = _log_apogee(log, flight)
    apogee = flight.event("apogee")
    notes = [f"log apogee: its highest sample within {APOGEE_FILTER_S / 2:g} s of the filtered altitude's "
             f"peak ({apogee.altitude_m:.3f} m at {apogee.time_s:.2f} s)",
             "burnouts, max vertical speed, descent rates and flight time: the log's and rtraj's flight sampled at the "
             "log's times, through the same estimators (rtraj log's)"]  # fmt: skip
    if summary.get("apogee_m") is not None:
        ours["apogee_m"] = float(summary["apogee_m"]) - pad
        ours["apogee_time_s"] = float(summary["apogee_time_s"]) - t_l
    for stage, end in enumerate(summary["burnout_times"], start=1):
        if f"burnout_time_stage{stage}_s" in ours:
            notes.append(f"stage {stage}'s thrust ends at {end - t_l:.2f} s from liftoff; a log sees its burnout "
                         "where the vertical speed peaks")  # fmt: skip
    return theirs, ours, notes


def compare_with_log(
    stored, log: FlightLog, body: int = 0, quantities: list[str] | None = None, points: int = 0
) -> LogComparison:
    """Return the comparison of a result's flight (of ``body``) with a flight log.

    stored : rtraj_cli.io.results.StoredResults; log : the log of the altimeter that body
    carried; quantities : from LOG_SERIES' names (default: all the log has); points : the
    grid (:func:`rtraj_cli.analysis.compare.common_grid`).
    """
    flight = flight_from_log(log)
    rows, summary = body_trajectory(stored, body)
    start = liftoff_index(rows["z"])
    t_l, pad = float(rows["t"][start]), float(rows["z"][start])
    shifted = {name: values[start:] for name, values in rows.items()}
    shifted["t"] = shifted["t"] - t_l
    shifted["z"] = shifted["z"] - pad
    reference = log_solution(log)
    if quantities is not None:
        for name in quantities:
            if name not in LOG_SERIES:
                raise InputError(f"--quantities: '{name}' is not in a flight log; a log has {', '.join(LOG_SERIES)}")
    ours = ReferenceSolution(str(stored.directory), "rtraj", dict(shifted))
    base = compare_solutions(ours, reference, quantities, points)
    theirs, mine, notes = _scalars(log, flight, shifted, summary, t_l, pad)
    scalars, errors = {}, {}
    for name in LOG_SCALARS:
        if name in theirs and name in mine and math.isfinite(theirs[name]) and math.isfinite(mine[name]):
            x, y = theirs[name], mine[name]
            scalars[name] = (y, x, relative_difference(x, y))
            errors[name] = (y - x) / x if x != 0 else math.nan
    end = float(base.t[-1])
    apogee_s = min(max(theirs["apogee_time_s"], float(base.t[0])), end)
    spans = {"flight": (float(base.t[0]), end), "ascent": (float(base.t[0]), apogee_s), "descent": (apogee_s, end)}
    phases = {phase: phase_metrics(base, *span) for phase, span in spans.items() if span[1] > span[0]}
    notes += list(base.notes) + list(flight.notes)
    if "az" in base.quantities:
        notes.append("the log's acceleration is the device's (along its axis, gravity removed), compared with "
                     "rtraj's vertical acceleration: alike while the rocket flies near vertical, not under a canopy")  # fmt: skip
    notes.append(f"aligned at liftoff: rtraj's at {t_l:.4g} s after ignition, {pad:.4g} m above the site "
                 "(taken as the pad's zero); the log's at its time 0")  # fmt: skip
    events = [(e.name, e.time_s, _rtraj_event(e.name, mine)) for e in flight.events]
    overlay = {"log_t": np.asarray(log.time_s, dtype=float), "log_z": np.asarray(log.altitude_m, dtype=float),
               "rtraj_t": shifted["t"], "rtraj_z": shifted["z"]}  # fmt: skip
    return LogComparison(base.t, base.grid, base.quantities, scalars, notes, errors, spans, phases, overlay,
                         events, t_l, pad, body)  # fmt: skip


def _rtraj_event(name: str, ours: dict[str, float]) -> float:
    """Return rtraj's time [s] of a log's event where the comparison has one, else NaN."""
    key = {"liftoff": None, "apogee": "apogee_time_s", "drogue": "apogee_time_s", "landing": "flight_time_s",
           "burnout": "burnout_time_stage1_s", "burnout 2": "burnout_time_stage2_s"}.get(name)  # fmt: skip
    if name == "liftoff":
        return 0.0
    return float(ours.get(key, math.nan)) if key else math.nan


def log_comparison_json(comparison: LogComparison, tau: str) -> dict:
    """Return the ``--json`` document of a log comparison: as ``comparison_json``, each scalar
    with its signed ``error``, and ``phases``: per phase its span and varsigma(t1; tau)."""

    def number(value: float) -> float | None:
        return value if math.isfinite(value) else None

    return {
        "scalars": {
            name: {"rtraj": number(y), "reference": number(x), "d": number(d),
                   "error": number(comparison.errors.get(name, math.nan))}
            for name, (y, x, d) in comparison.scalars.items()
        },
        "varsigma": {name: number(q.final(tau)) for name, q in comparison.quantities.items()},
        "phases": {
            phase: {"start_s": comparison.spans[phase][0], "end_s": comparison.spans[phase][1],
                    "varsigma": {name: number(m.varsigma[tau]) for name, m in metrics.items()}}
            for phase, metrics in comparison.phases.items()
        },
        "body": comparison.body,
        "liftoff_s": comparison.liftoff_s,
    }
