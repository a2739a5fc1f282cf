"""The misfit `rtraj fit` minimises: a flight's altitude against a log's, row by row [m].

`log_target` picks the log's rows once, before the fit (so that every flight is measured on
the same rows); the log's time is taken from its liftoff event (`flight_log_events`: the
device's flag, else the record's time 0):

- the ascent: every row from liftoff to the log's apogee, within the start flight's time
  (a flight that lands before the log's apogee has no altitude to compare past its
  touchdown);
- for each canopy a varied key sets (`fit_keys.CANOPY_KEYS`), the rows of the log's
  descent under it (`flight_log_events`' span of that canopy) whose filtered altitude is
  within the start flight's settled descent under it: below its altitude SETTLE_EXTRA_S
  after the canopy has opened (its lag and twice its inflation time, erf(2) = 0.995) and
  above its altitude END_MARGIN_S before the next deployment or the touchdown. The band is
  of altitudes, not of times, so that a deployment the log places a few seconds off (a
  main found from the change of the descent rate) does not bring the opening's transient
  into the rows.

Rows whose altitude is more than SPIKE_SIGMAS robust standard deviations (and at least
SPIKE_FLOOR_M) off the log's filtered altitude are left out, and counted: a transonic
pressure dip, a charge's pulse, a lost decimal, which would pull a least-squares fit.

`residuals` measures a flight on those rows. The flight's liftoff is its launch (t = 0,
the seed's start), its altitude above the pad z - z(0) (the mass centre's rise, as the
altimeter it carries reads it), interpolated between the flight's output points by a cubic
Hermite spline of z and vz. An ascent row's residual is the log's altitude less the
flight's at its time. A canopy's rows are compared with the flight under that canopy
shifted in time by the shift that fits them best (the log's deployment and the flight's
differ by the descent above it, and by how the log found it): what remains is the shape
and slope of the descent under the canopy, its rate, in metres, with the same noise as the
ascent's rows (the shift is one degree of freedom of the fit, per canopy).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicHermiteSpline

from rtraj_cli.analysis.flight_log_events import LogFlight
from rtraj_cli.errors import FlightError, InputError
from rtraj_cli.flight.characteristics import FlightResults
from rtraj_cli.io.flight_logs.record import FlightLog
from rtraj_cli.vehicle.config import Config

SETTLE_EXTRA_S = 1.0  # [s] after a canopy's lag and twice its inflation time: the speed settles
END_MARGIN_S = 1.0  # [s] left out before the next deployment or the landing
SPIKE_SIGMAS = 6.0  # a row this many robust standard deviations off the filtered altitude is a spike
SPIKE_FLOOR_M = 3.0  # [m] and at least this far off
MIN_CANOPY_ROWS = 3
ALIGN_STEPS = 12  # the most Gauss-Newton steps of a canopy's time shift
ALIGN_TOLERANCE_S = 1e-9  # [s] a step below this: the shift found


@dataclass(frozen=True)
class CanopyRows:
    """The log's rows of the descent under one canopy, and where the flight has it."""

    canopy: str  # the configuration's canopy: "drogue" or "main"
    log_canopy: str  # the log's name for it (a lone canopy opened at apogee is its "drogue")
    segment: int  # the flight plan's segment of the descent under it
    time_s: np.ndarray  # [s] from liftoff
    altitude_m: np.ndarray  # [m] above the pad
    align_m: float  # [m] the log's filtered altitude at the first row: where the flight is aligned


@dataclass(frozen=True)
class LogTarget:
    """The log's rows a fit measures every flight on."""

    ascent_time_s: np.ndarray  # [s] from liftoff
    ascent_altitude_m: np.ndarray  # [m] above the pad
    canopies: tuple[CanopyRows, ...]
    apogee_s: float  # [s] the log's apogee (flight_log_events)
    apogee_m: float  # [m] above the pad
    left_out: int  # rows left out as spikes

    @property
    def rows(self) -> int:
        return len(self.ascent_time_s) + sum(len(c.time_s) for c in self.canopies)

    def parts(self) -> list[tuple[str, slice]]:
        """Return each part's name ("ascent", "drogue descent", ...) and its rows' slice of
        the residual vector."""
        parts, start = [("ascent", slice(0, len(self.ascent_time_s)))], len(self.ascent_time_s)
        for canopy in self.canopies:
            parts.append((f"{canopy.canopy} descent", slice(start, start + len(canopy.time_s))))
            start += len(canopy.time_s)
        return parts


class FlightCurve:
    """A flight's altitude above the pad [m] against time from launch [s], and its phases."""

    def __init__(self, results: FlightResults):
        trajectory = results.trajectory
        vehicle = trajectory["body"] == 0
        t, z, vz = (np.asarray(trajectory[name][vehicle], dtype=float) for name in ("t", "z", "vz"))
        keep = np.append(np.diff(t) > 0.0, True)  # an event's time is the end of one sequence and the start of the next
        self.t, self.pad = t[keep], float(z[0])
        self.end_s = float(self.t[-1])
        self.spline = CubicHermiteSpline(self.t, z[keep] - self.pad, vz[keep])
        self._speed = self.spline.derivative()
        self.segments = results.record.segments
        self.apogee_m = float(results.summary["apogee_m"]) - self.pad
        self.apogee_s = float(results.summary["apogee_time_s"])

    def altitude(self, time_s: np.ndarray) -> np.ndarray:
        """Return the altitude above the pad [m] at times from launch [s]; past the touchdown
        the touchdown's."""
        return self.spline(np.clip(time_s, 0.0, self.end_s))

    def speed(self, time_s: np.ndarray) -> np.ndarray:
        """Return the vertical speed [m/s] at times from launch [s]; 0 past the touchdown."""
        inside = (time_s >= 0.0) & (time_s <= self.end_s)
        return np.where(inside, self._speed(np.clip(time_s, 0.0, self.end_s)), 0.0)

    def time_at(self, altitude_m: float, start_s: float, end_s: float) -> float:
        """Return the first time [s] in start_s..end_s the altitude is altitude_m [m] (a
        descent: the start above it, the end below), the start or end where it is not."""
        roots = self.spline.solve(altitude_m, extrapolate=False)
        roots = roots[(roots >= start_s) & (roots <= end_s)]
        if roots.size:
            return float(roots[0])
        return start_s if altitude_m > float(self.spline(start_s)) else end_s

    def phase(self, segment: int) -> tuple[float, float] | None:
        """Return the start and end [s] of a segment the flight flew, or None."""
        if segment < 0 or not self.segments["occurred"][segment] or self.segments["zero_length"][segment]:
            return None
        return float(self.segments["start"][segment]), float(self.segments["end"][segment])


def _spikes(log: FlightLog, flight: LogFlight) -> np.ndarray:
    """Return where a log row's altitude is a spike off its filtered altitude."""
    off = np.asarray(log.altitude_m, dtype=float) - flight.filtered_altitude_m
    # where the altitude climbs or falls faster than its noise, the median is the row itself
    # (off exactly 0): the noise is measured on the other rows
    measured = off[np.isfinite(off) & (off != 0.0)]
    deviation = np.median(np.abs(measured - np.median(measured))) if measured.size else 0.0
    finite = np.isfinite(off)
    return ~finite | (np.abs(off) > max(SPIKE_SIGMAS * 1.4826 * deviation, SPIKE_FLOOR_M))


def _log_rate(flight: LogFlight, canopy: str, lone: bool):
    """Return the log's descent under a canopy (a lone canopy: the log's only one), or None."""
    rates = {rate.canopy: rate for rate in flight.descent_rates}
    if canopy in rates:
        return rates[canopy]
    if lone and len(rates) == 1:
        return next(iter(rates.values()))
    return None


def _canopy_rows(config: Config, log: FlightLog, flight: LogFlight, start: FlightCurve, plan, canopy: str,
                 t: np.ndarray, liftoff_s: float, clean: np.ndarray) -> CanopyRows:  # fmt: skip
    """Return the rows of the log's descent under a canopy, or raise InputError.

    t : the log's time from its liftoff event [s]; liftoff_s : that event in the record's
    time [s]; clean : the rows that are not spikes.
    """
    recovery = config.recovery
    segment = plan.main_descent if canopy == "main" else plan.drogue_descent
    phase = start.phase(segment)
    if phase is None:
        raise InputError(f"{log.source}: the configuration's flight has no descent under its {canopy}, "
                         "so its drag cannot be fitted to the log")  # fmt: skip
    rate = _log_rate(flight, canopy, lone=not (recovery.has("drogue") and recovery.has("main")))
    if rate is None:
        said = ", ".join(r.canopy for r in flight.descent_rates) or "none"
        raise InputError(f"{log.source}: the log shows no descent under a {canopy} (its descents: {said}), "
                         f"so the {canopy}'s drag cannot be fitted to it")  # fmt: skip
    settle = getattr(recovery, f"{canopy}_lag_s") + 2.0 * getattr(recovery, f"{canopy}_inflation_time_s")
    top = float(start.altitude(np.array([phase[0] + settle + SETTLE_EXTRA_S]))[0])
    bottom = float(start.altitude(np.array([phase[1] - END_MARGIN_S]))[0])
    filtered = flight.filtered_altitude_m
    start_s, end_s = rate.start_s - liftoff_s, rate.end_s - liftoff_s - END_MARGIN_S
    rows = np.flatnonzero(clean & (t >= start_s) & (t <= end_s) & (filtered <= top) & (filtered >= bottom))
    if len(rows) < MIN_CANOPY_ROWS:
        raise InputError(f"{log.source}: {len(rows)} rows of the descent under the {rate.canopy} between "
                         f"{top:.0f} and {bottom:.0f} m, where the flight's {canopy} is open and its descent "
                         f"settled: too few to fit the {canopy}'s drag (at least {MIN_CANOPY_ROWS})")  # fmt: skip
    return CanopyRows(canopy, rate.canopy, segment, t[rows], np.asarray(log.altitude_m, float)[rows],
                      float(filtered[rows[0]]))  # fmt: skip


def log_target(config: Config, log: FlightLog, flight: LogFlight, start: FlightResults,
               canopies: tuple[str, ...], keys: int) -> LogTarget:  # fmt: skip
    """Return the rows of a log a fit of ``keys`` keys measures its flights on.

    start : the flight at the start values (its time span bounds the rows); canopies : the
    canopies whose descent the varied keys set. Raises InputError for a log with too few
    ascent rows within the flight, or no descent under a canopy fitted.
    """
    curve = FlightCurve(start)
    liftoff_s = next(e.time_s for e in flight.events if e.name == "liftoff")  # 0, or the device's flag
    t = np.asarray(log.time_s, dtype=float) - liftoff_s
    spikes = _spikes(log, flight)
    apogee = next(e for e in flight.events if e.name == "apogee")
    apogee_s = apogee.time_s - liftoff_s
    ascent = np.flatnonzero(~spikes & (t >= 0.0) & (t <= apogee_s) & (t <= curve.end_s))
    if len(ascent) < keys + 1:
        raise InputError(f"{log.source}: {len(ascent)} rows of ascent (liftoff to the log's apogee at "
                         f"{apogee_s:.2f} s) within the flight's {curve.end_s:.1f} s: fitting {keys} "
                         f"key{'s' * (keys > 1)} needs at least {keys + 1}")  # fmt: skip
    rows = tuple(_canopy_rows(config, log, flight, curve, start.plan, canopy, t, liftoff_s, ~spikes)
                 for canopy in canopies)  # fmt: skip
    used = (t >= 0.0) & (t <= max([apogee_s, *(c.time_s[-1] for c in rows)]))
    return LogTarget(t[ascent], np.asarray(log.altitude_m, float)[ascent], rows, apogee_s, apogee.altitude_m,
                     int(np.count_nonzero(spikes & used)))  # fmt: skip


def residuals(target: LogTarget, results: FlightResults) -> np.ndarray:
    """Return the log's altitude less the flight's on the target's rows [m] (module docstring),
    or raise FlightError where the flight has no descent under a canopy fitted."""
    curve = FlightCurve(results)
    parts = [target.ascent_altitude_m - curve.altitude(target.ascent_time_s)]
    for canopy in target.canopies:
        phase = curve.phase(canopy.segment)
        if phase is None:
            raise FlightError(f"the flight has no descent under its {canopy.canopy}")
        parts.append(_descent_misfit(curve, canopy, phase))
    return np.concatenate(parts)


def _descent_misfit(curve: FlightCurve, canopy: CanopyRows, phase: tuple[float, float]) -> np.ndarray:
    """Return the log's altitude less the flight's [m] on a canopy's rows, the flight shifted in
    time by the shift that minimises their sum of squares.

    The shift starts where the flight passes the log's altitude at the first row and is
    refined by Gauss-Newton steps (the misfit's derivative in the shift is minus the
    flight's vertical speed); the descent being nearly straight, a few steps reach it to
    1e-9 s. A shift taken from one row alone would carry that row's noise into the whole
    span as a slope (the descent rate changes with the air's density): a bias the fit of a
    canopy's drag, fixed by thousands of rows, would see.
    """
    shift = curve.time_at(canopy.align_m, *phase) - canopy.time_s[0]
    for _ in range(ALIGN_STEPS):
        times = canopy.time_s + shift
        difference = canopy.altitude_m - curve.altitude(times)
        speed = curve.speed(times)
        size = float(np.dot(speed, speed))
        if size == 0.0:
            break
        step = float(np.dot(difference, speed)) / size
        shift += step
        if abs(step) < ALIGN_TOLERANCE_S:
            break
    return canopy.altitude_m - curve.altitude(canopy.time_s + shift)
