"""Launch windows (`rtraj window`): the hours of a reanalysis file, and one configuration flown at each.

`window_times` turns ``--from``, ``--to`` and ``--step`` into the hours flown, each one of
the file's own times (the reader does not interpolate in time); `fly_hour` flies the
configuration of one hour, as `rtraj run --set wind.time=...` flies it (the same model,
the same engine, the same summary), and, asked, aims it (`analysis.aim.aim`). The
campaign of each hour is the command's (cli/window.py): campaigns are a layer above this.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from datetime import UTC, datetime, timedelta

from rtraj_cli.analysis.aim import aim
from rtraj_cli.analysis.aim_flights import ANEMOMETER_HEIGHT, ground_wind
from rtraj_cli.errors import InputError
from rtraj_cli.flight.simulate import simulate
from rtraj_cli.physics.weather import wind_at
from rtraj_cli.vehicle.config import Config
from rtraj_cli.vehicle.model import FlightModel
from rtraj_cli.vehicle.weather import blowing_from, east_north

STEP_UNITS = {"d": 86400, "day": 86400, "days": 86400, "h": 3600, "hr": 3600, "hour": 3600, "hours": 3600,
              "min": 60, "m": 60, "minute": 60, "minutes": 60, "s": 1, "sec": 1, "second": 1, "seconds": 1}  # fmt: skip
_COMPACT = re.compile(r"(\d+(?:\.\d*)?|\.\d+)\s*([a-z]+)")
_ISO = re.compile(r"P(?:(\d+(?:\.\d+)?)D)?(?:T(?:(\d+(?:\.\d+)?)H)?(?:(\d+(?:\.\d+)?)M)?(?:(\d+(?:\.\d+)?)S)?)?")
STEP_EXAMPLES = "e.g. 30min, 1h, 3h, 1h30min or PT1H"
SHOWN_TIMES = 8  # the file's times a message lists at most


def parse_step(text: str) -> timedelta:
    """Return the duration of ``--step``: ``30min``, ``1h``, ``3h``, ``1h30min``, ``90s``, ``PT1H``.

    A whole number of seconds, at least one; raises InputError otherwise.

    >>> parse_step("1h30min"), parse_step("PT3H"), parse_step("2 hours")
    (datetime.timedelta(seconds=5400), datetime.timedelta(seconds=10800), datetime.timedelta(seconds=7200))
    """
    words = str(text).strip().lower()
    seconds = None
    iso = _ISO.fullmatch(words.upper())
    if iso and words.upper() not in ("P", "PT") and any(iso.groups()):
        seconds = sum(float(value) * unit for value, unit in zip(iso.groups(), (86400, 3600, 60, 1)) if value)
    elif words and _COMPACT.sub("", words).strip() == "":
        parts = _COMPACT.findall(words)
        if all(unit in STEP_UNITS for _, unit in parts):
            seconds = sum(float(value) * STEP_UNITS[unit] for value, unit in parts)
    if seconds is None:
        try:
            bare = float(words)
        except ValueError:
            bare = None
        if words.startswith("-") or bare == 0.0:
            raise InputError(f"--step {text!r}: the step must be a positive duration, {STEP_EXAMPLES}")
        if bare is not None and math.isfinite(bare):
            raise InputError(f"--step {text!r}: give the step's unit, {STEP_EXAMPLES}")
        raise InputError(f"--step {text!r}: not a duration; give one {STEP_EXAMPLES}")
    if seconds <= 0.0 or seconds != round(seconds):
        raise InputError(f"--step {text!r}: must be a positive whole number of seconds, {STEP_EXAMPLES}")
    return timedelta(seconds=int(seconds))


def label(moment: datetime) -> str:
    """Return a time as the tables and messages show it: ``2020-02-22 13:00Z`` (seconds if any)."""
    return moment.strftime("%Y-%m-%d %H:%M:%SZ" if moment.second else "%Y-%m-%d %H:%MZ")


def iso(moment: datetime) -> str:
    """Return a UTC time in ISO 8601 as the JSON and ``wind.time`` take it: ``2020-02-22T13:00:00Z``."""
    return moment.astimezone(UTC).strftime("%Y-%m-%dT%H:%M:%SZ")


def window_times(start: datetime, end: datetime, step: timedelta, file_times: list[datetime],
                 source: str) -> list[datetime]:  # fmt: skip
    """Return start, start + step, ... up to end: each one of the file's times.

    Raises InputError for start after end, a window reaching outside the file's first and
    last time, or a time of the window that the file does not hold (naming its times).
    """
    if start > end:
        raise InputError(f"--from {label(start)} is after --to {label(end)}: give the window's start first")
    if not file_times:
        raise InputError(f"{source}: holds no time")
    first, last = min(file_times), max(file_times)
    if start < first or end > last:
        raise InputError(
            f"the window {label(start)} to {label(end)} is not within {source}, whose {len(file_times)} times "
            f"run from {label(first)} to {label(last)}: give --from and --to between them"
        )
    held = {moment.astimezone(UTC) for moment in file_times}
    times, moment = [], start
    while moment <= end:
        if moment not in held:
            listed = sorted(held)
            shown = ", ".join(label(t) for t in listed[:SHOWN_TIMES])
            more = f" and {len(listed) - SHOWN_TIMES} more" if len(listed) > SHOWN_TIMES else ""
            raise InputError(
                f"{source}: holds no {label(moment)} (hour {len(times) + 1} of the window; rtraj does not interpolate "
                f"in time); its times are {shown}{more}: choose --from and --step to land on them"
            )
        times.append(moment)
        moment += step
    return times


@dataclass(frozen=True)
class HourOptions:
    """What each hour of a window flies: the engine, and whether and where it is aimed."""

    solver: str = "reference"
    aim: bool = False
    target: tuple[float, float] | None = None  # [m] in the frame; None: the nominal impact point


def fly_hour(config: Config, model: FlightModel, moment: datetime, options: HourOptions,
             source: str = "configuration") -> dict:  # fmt: skip
    """Return one hour's row of window.json: the flight's figures, its ground wind, its aim.

    config, model : the configuration of that hour (``wind.time`` set to it) and its model.
    The figures are those of the flight's summary.json, unrounded. Raises FlightError for
    a flight that fails, InputError for a configuration `aim` refuses.
    """
    summary = simulate(model, options.solver, trajectory=False).summary
    wind = model.weather.wind
    levels = wind.table[:, 0] if len(wind.table) else ()
    speed = ground_wind(wind, levels)
    east, north = east_north(*wind_at(wind, ANEMOMETER_HEIGHT), model.site.x_heading)
    row = {
        "time_utc": iso(moment),
        "apogee_m": summary["apogee_m"],
        "apogee_time_s": summary["apogee_time_s"],
        "flight_time_s": summary["flight_time_s"],
        "rail_exit_speed_m_s": summary["rail_exit_speed_m_s"],
        "max_mach": summary["max_mach"],
        "bodies": body_points(summary),
        "ground_wind_m_s": speed,
        "ground_wind_from_deg": blowing_from(east, north) if math.hypot(east, north) > 0.0 else None,
        "ground_wind_exceeded": speed > config.range.max_ground_wind_m_s,
        "warnings": list(summary["warnings"]),
        "aim": None,
        "campaign": None,
    }
    if options.aim:
        row["aim"] = aimed_figures(aim(config, model, options.solver, 0, options.target, None, source))
    return row


def body_points(summary: dict) -> list[dict]:
    """Return each body's landing (the vehicle) or impact (a spent stage) point [m] of a summary."""
    points = [{"body": 0, "name": "vehicle", "x_m": summary["landing_x_m"], "y_m": summary["landing_y_m"],
               "range_m": summary["landing_range_m"], "time_s": summary["flight_time_s"]}]  # fmt: skip
    for number, body in enumerate(summary.get("bodies") or [], start=1):
        if not body.get("flown") or body.get("impact_x_m") is None:
            continue
        points.append({"body": number, "name": body["name"], "x_m": body["impact_x_m"], "y_m": body["impact_y_m"],
                       "range_m": body["impact_range_m"], "time_s": body.get("impact_time_s")})  # fmt: skip
    return points


def aimed_figures(result) -> dict:
    """Return an hour's aim (an `analysis.aim.AimResult`): the corrected setting and the misses."""
    figures = result.as_dict()
    weighting = figures["wind_weighting"]
    return {
        **figures["corrected"],
        "target_x_m": figures["target_x_m"], "target_y_m": figures["target_y_m"],
        "miss_without_correction_m": figures["miss_without_correction_m"],
        "miss_with_correction_m": figures["miss_with_correction_m"],
        "landing_aimed_m": figures["landing_aimed_m"],
        "reached": figures["reached"], "on_limit": figures["on_limit"], "tolerance_m": figures["tolerance_m"],
        "ballistic_wind_speed_m_s": weighting["ballistic_wind_speed_m_s"],
        "ballistic_wind_from_deg": weighting["ballistic_wind_from_deg"],
        "flights": figures["flights"],
    }  # fmt: skip
