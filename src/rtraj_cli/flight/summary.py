"""The words of a flight: summary.json, the warnings and the errors, from its plan and record.

One builder for both engines: whichever engine flew, the record holds the same numbers
(`rtraj_cli.flight.record`) and this module turns them into the summary the command line
writes, the warnings it prints and the `FlightError` it reports (spec notes §3).
"""

from __future__ import annotations

import math
import re

from rtraj_cli import __version__
from rtraj_cli.errors import FlightError, InputError
from rtraj_cli.flight.driver import MAX_RAIL_STALLS
from rtraj_cli.flight.events import (
    ALTITUDE,
    APOGEE,
    NO_EVENT,
    NO_LIFTOFF,
    OK,
    OUT_OF_MODEL,
    RAIL_STALLS,
    STEP_FAILED,
    STEP_LIMIT,
    STILL_ON_RAIL,
    TIME,
    TOUCHDOWN,
)
from rtraj_cli.flight.plan import Plan
from rtraj_cli.flight.record import FlightRecord, as_columns
from rtraj_cli.physics.atmosphere import MAX_ALTITUDE
from rtraj_cli.physics.terrain import ground_height, has_terrain, inside
from rtraj_cli.vehicle.sections import MAX_SOLVER_STEPS


def _label(plan: Plan, k: int) -> str:
    return f"sequence {int(plan.segments[k]['number'])} ({plan.names[k]})"


# a model's range error on a value that is not a number: the state overflowed
NOT_FINITE = re.compile(r"\b(?:nan|-?inf) m\b")


def check_outcome(plan: Plan, record: FlightRecord, solver_message: str = "") -> None:
    """Raise FlightError, naming the sequence and the time, if the flight could not be flown."""
    outcome = record.outcome[0]
    status = int(outcome["status"])
    if status == OK:
        check_terrain(plan, record)
        return
    k = int(outcome["segment"])
    t = float(outcome["time"])
    label = _label(plan, k)
    segment = plan.segments[k]
    horizon = plan.inputs.constants.horizon
    if status == NO_LIFTOFF:
        message = (
            "the vehicle never leaves the rail: stage-1 thrust never exceeds the along-rail "
            f"weight before burnout at t = {t:.3f} s"
        )
    elif status == STILL_ON_RAIL:
        message = (
            f"the vehicle is still on the rail at stage-1 burnout (t = {t:.3f} s, "
            f"{float(outcome['travelled']):.2f} m of {plan.inputs.constants.rail_length:.2f} m travelled)"
        )
    elif status == RAIL_STALLS:
        message = (
            f"the vehicle stopped on the rail {MAX_RAIL_STALLS} times before t = {t:.3f} s "
            "(thrust hovers at the along-rail weight)"
        )
    elif status == STEP_FAILED and _near_model_top(plan, record, k):
        # the compiled engine's atmosphere gives NaN above its top: its steps shrink there until they fail
        message = _left_model(t)
    elif status == STEP_FAILED:
        message = f"the solver failed at t = {t:.4f} s: {solver_message or 'the step size fell below the spacing of numbers'}"
    elif status == OUT_OF_MODEL and NOT_FINITE.search(solver_message or ""):
        # an overflow: "altitude nan m is outside the atmosphere's range" blamed the atmosphere
        message = (
            f"the flight's state overflowed at t = {t:.4f} s (its numbers grew beyond floating point, "
            "then NaN): an input far out of scale, such as a wind's speed or scale, a thrust or a mass"
        )
    elif status == OUT_OF_MODEL:
        message = f"the flight left the model's range at t = {t:.4f} s: {solver_message}"
        rtol = plan.inputs.constants.relative_tolerance
        if rtol > 1e-3:
            message += f" (with solver.relative_tolerance = {rtol:g} the solver's steps are not to be trusted)"
    elif status == STEP_LIMIT:
        message = (
            f"the flight took more than {MAX_SOLVER_STEPS} solver steps by t = {t:.4f} s; raise "
            "solver.max_step_s or loosen solver.relative_tolerance and absolute_tolerance"
        )
    elif status == NO_EVENT:
        end = int(segment["end"])
        previous = _previous_event(plan, k)
        if end == APOGEE:
            message = f"no apogee within {horizon:g} s of {previous}"
        elif end == ALTITUDE:
            message = f"the {plan.event_names[k]} altitude is not reached within {horizon:g} s"
        else:
            message = f"no touchdown within {horizon:g} s of {previous}"
    else:  # pragma: no cover - every status the driver writes is worded above
        message = f"the flight failed (status {status}) at t = {t:.4f} s"
    raise FlightError(f"{label}: {message}")


def _left_model(t: float) -> str:
    return (
        f"the flight left the atmosphere model's range (up to {MAX_ALTITUDE / 1000:g} km above sea "
        f"level) at t = {t:.4f} s; rtraj does not fly above it"
    )


def _near_model_top(plan: Plan, record: FlightRecord, k: int) -> bool:
    """Return whether segment k's highest output point is within 1 km of the atmosphere's top."""
    highest = float(record.segments[k]["apogee"]) + plan.inputs.constants.elevation
    return highest > MAX_ALTITUDE - 1000.0


def _previous_event(plan: Plan, k: int) -> str:
    """Return the name of the event before segment k: the end of the segment before it, or,
    for the first segment of a spent stage's line, the event it separated at."""
    for line, segments in enumerate(plan.line_ranges):
        if k == segments.start:
            origin = int(plan.lines[line]["origin"])
            return "launch" if origin <= 0 else plan.event_names[origin - 1]
    return plan.event_names[k - 1]


def _body_of(plan: Plan, k: int) -> str:
    """Return what flies in segment k, for messages: the vehicle, or the spent stage."""
    body = plan.columns["body"][k]
    return "the vehicle" if body == 0 else f"spent stage {body}"


def _deployed_next(plan: Plan, k: int) -> str:
    """Return what deploys at the start of the segment after k: "; the drogue deploys then"."""
    deploys = plan.columns["deploys"]
    body = plan.columns["body"]
    if k + 1 >= len(deploys) or body[k + 1] != body[k]:
        return ""
    names = [name for c, name in enumerate(plan.canopy_names) if deploys[k + 1] & (1 << c)]
    return f"; the {' and '.join(names)} deploys then" if names else ""


def _mach_text(mach: float) -> str:
    """Return a Mach number as the warning prints it: the launch's 6.6e-19 (the rail's first
    step of rounding) is 0."""
    return "0" if abs(mach) < 1e-6 else f"{mach:.3g}"


def mach_range_warning(drag, low: float, high: float) -> str | None:
    """Return the warning for a drag curve flown from Mach `low` to `high`, if the flight left it."""
    first, last = float(drag.mach[0]), float(drag.mach[-1])
    # only the part of the flight outside the table: "Mach 0.0037..0.254 flown outside
    # the table's 0.01..0.49" read as if the whole flight were outside it
    parts = [*([f"below its first Mach {first:g} (down to {_mach_text(low)})"] if low < first else []),
             *([f"above its last Mach {last:g} (up to {_mach_text(high)})"] if high > last else [])]  # fmt: skip
    if parts:
        return (
            f"{drag.source}: the flight went {' and '.join(parts)} of the drag table's "
            f"{first:g}..{last:g}; Cd was held at the table's end value there"
        )
    return None


def wind_top_warning(plan: Plan, highest: float) -> str | None:
    """Return the warning for a flight that rose to `highest` [m] above the site, if that is
    above the wind profile's top."""
    if plan.wind_top is not None and highest > plan.wind_top:
        return (
            f"{plan.weather_source}: the flight rose to {highest:.0f} m above the site, above the wind "
            f"profile's top ({plan.wind_top:.0f} m); the wind there was held at its last value"
        )
    return None


def air_top_warning(plan: Plan, highest: float) -> str | None:
    """Return the warning for a flight that rose to `highest` [m] above the site, if that is
    above the measured atmosphere's top."""
    if plan.air_top is not None and highest > plan.air_top:
        return (
            f"{plan.weather_source}: above the measured atmosphere's top ({plan.air_top:.0f} m above the "
            "site) the air was the US 1976 model, matched to the measured air at the top"
        )
    return None


def flight_warnings(plan: Plan, record: FlightRecord, results: dict[str, list] | None = None) -> list[str]:
    """Return the warnings of a flown flight, in the order of its segments, then the drag tables'.

    results : the record's segment results as columns (`as_columns`), if already made.
    """
    warnings = []
    segments = plan.columns
    results = as_columns(record.segments) if results is None else results
    outcome = record.outcome[0]
    early = int(outcome["early_apogee_segment"])
    occurred = results["occurred"]
    for line in range(len(plan.lines)):
        for k in plan.line_segments(line):
            if not occurred[k]:
                continue
            previous = _previous_event(plan, k)
            if results["zero_length"][k]:
                label = _label(plan, k)
                t = results["start"][k]
                end = segments["end"][k]
                if end == TIME:
                    warnings.append(
                        f"{label} has zero length: it ends at t = {segments['end_time'][k]:.3f} s, "
                        f"before it starts at t = {t:.3f} s"
                    )
                elif end == APOGEE:
                    warnings.append(
                        f"{label} has zero length: {_body_of(plan, k)} is already descending at {previous} "
                        f"(t = {t:.3f} s){_deployed_next(plan, k)}"
                    )
                elif end == TOUCHDOWN:
                    warnings.append(
                        f"{label} has zero length: {_body_of(plan, k)} is already on the ground at "
                        f"{previous} (t = {t:.3f} s)"
                    )
                elif end == ALTITUDE:
                    deploying = _deployed_next(plan, k).removeprefix("; ").removesuffix(" deploys then")
                    warnings.append(
                        f"{previous} ({float(record.events[k + 1]['z']):.1f} m) is at or below the "
                        f"{plan.event_names[k]} altitude ({segments['end_level'][k]:.1f} m): "
                        f"{deploying or 'nothing'} deploys at {previous} and sequence "
                        f"{segments['number'][k]} has zero length"
                    )
            if k == early:
                label = _label(plan, k)
                last_burnout = plan.event_names[[k for k in plan.burnouts if k >= 0][-1]]
                warnings.append(
                    f"apogee reached during {label} at t = {float(outcome['early_apogee_time']):.3f} s, "
                    f"before {last_burnout}"
                )
            if results["landed"][k]:
                label = _label(plan, k)
                skipped = [str(segments["number"][j]) for j in plan.line_segments(line) if j > k]
                warnings.append(
                    f"touchdown during {label} at t = {results['end'][k]:.3f} s; "
                    f"sequences {', '.join(skipped)} did not occur"
                )
    highest = max((results["apogee"][k] for k in range(len(occurred)) if occurred[k]), default=0.0)
    for warning in (wind_top_warning(plan, highest), air_top_warning(plan, highest)):
        if warning:
            warnings.append(warning)
    for configuration, drag in enumerate(plan.drag_curves):
        flown = [
            k for k in range(len(occurred)) if occurred[k] and segments["configuration"][k] == configuration
        ]  # fmt: skip
        if flown:
            low = min(results["min_mach"][k] for k in flown)
            high = max(results["max_mach"][k] for k in flown)
            warning = mach_range_warning(drag, low, high)
            if warning:
                warnings.append(warning)
    return warnings


def terrain_height(plan: Plan, x: float, y: float) -> float | None:
    """Return the terrain's height above sea level [m] at the frame point (x, y); None without one."""
    terrain = plan.inputs.terrain
    return float(ground_height(terrain, x, y)) if has_terrain(terrain) else None


def check_terrain(plan: Plan, record: FlightRecord) -> None:
    """Raise InputError, naming the terrain file and the point, for a body landing outside its grid."""
    terrain = plan.inputs.terrain
    if not has_terrain(terrain):
        return
    occurred, events = record.segments["occurred"], record.events
    for line, segments in enumerate(plan.line_ranges):
        flown = [k for k in segments if occurred[k]]
        if not flown:
            continue
        x, y = float(events[flown[-1] + 1]["x"]), float(events[flown[-1] + 1]["y"])
        if not inside(terrain, x, y):
            rows, columns = terrain.heights.shape
            body = "the vehicle" if line == 0 else plan.bodies[line - 1].name
            raise InputError(
                f"{plan.terrain_source}: {body} lands at x = {x:.0f} m, y = {y:.0f} m, outside the terrain "
                f"model's extent about the site (x {terrain.x0:.0f}..{terrain.x0 + (columns - 1) * terrain.dx:.0f} m, "
                f"y {terrain.y0:.0f}..{terrain.y0 + (rows - 1) * terrain.dy:.0f} m; docs/terrain.md)"
            )


def _number(value: float) -> float | None:
    return None if value != value else value


def build_summary(plan: Plan, record: FlightRecord, solver: dict, warnings: list[str],
                  results: dict[str, list] | None = None, events: dict[str, list] | None = None) -> dict:  # fmt: skip
    """Return summary.json's content, keys in order, for the vehicle's flight (body 0).

    solver : the engine's settings (method, tolerances, max_step_s, refine); the step
    counts are added from the record. warnings : `flight_warnings` of the flight.
    results, events : the record's segment results and events as columns (`as_columns`),
    if already made.
    """
    numbers = plan.columns["number"]
    results = as_columns(record.segments) if results is None else results
    events = as_columns(record.events) if events is None else events
    occurred = results["occurred"]
    main = plan.line_segments(0)
    flown = [k for k in main if occurred[k]]
    every = [k for k in range(len(occurred)) if occurred[k]]

    def event(k: int, column: str) -> float | None:
        return _number(events[column][k + 1]) if occurred[k] else None

    def descent_rate(k: int) -> float | None:
        # None where the descent did not happen (no canopy, not reached, zero length)
        if k < 0 or not occurred[k] or results["zero_length"][k]:
            return None
        return _number(-events["vz"][k + 1])

    def delta_v(group: tuple[int, ...]) -> float:
        x = y = z = 0.0
        for k in group:
            if occurred[k]:
                dx, dy, dz = results["delta_v"][k]
                x, y, z = x + dx, y + dy, z + dz
        return math.sqrt(x * x + y * y + z * z)

    def ideal(group: tuple[int, ...]) -> float:
        return float(sum(results["ideal_delta_v"][k] for k in group if occurred[k]))

    def highest(name: str) -> float:
        return max(results[name][k] for k in flown)

    top = max(flown, key=lambda k: (results["apogee"][k], -k))
    last = flown[-1]
    landing_x, landing_y = events["x"][last + 1], events["y"][last + 1]
    solver = _solver_summary(solver, numbers, results, every)

    def per_stage(column: str) -> list | dict:
        # a boost ended by a touchdown has no burnout: its end event is the landing
        # a stage that did not fire (vehicle.failures) has none either
        values = [None if k < 0 or results["landed"][k] else event(k, column) for k in plan.burnouts]
        if len(values) == 2:  # the seed's two stages: a list, as summary.json always had
            return values
        return dict(zip(plan.stage_names, values))

    failures = {"failures": list(plan.failures)} if plan.failures else {}  # only where some are flown
    return {
        "version": __version__,
        **failures,
        "apogee_m": results["apogee"][top],
        "apogee_time_s": results["apogee_time"][top],
        "rail_exit_speed_m_s": event(plan.rail, "v"),
        "rail_exit_time_s": event(plan.rail, "t"),
        "burnout_altitude_m": per_stage("z"),
        "burnout_time_s": per_stage("t"),
        "burnout_speed_m_s": per_stage("v"),
        "delta_v_m_s": {name: delta_v(group) for name, group in plan.delta_v},
        "ideal_delta_v_m_s": {name: ideal(group) for name, group in plan.ideal_delta_v},
        "max_speed_m_s": highest("max_speed"),
        "max_mach": highest("max_mach"),
        "max_q_pa": highest("max_q"),
        "max_acceleration_m_s2": highest("max_acceleration"),
        "drogue_descent_rate_m_s": descent_rate(plan.drogue_descent),
        "main_descent_rate_m_s": descent_rate(plan.main_descent),
        "landing_x_m": landing_x,
        "landing_y_m": landing_y,
        "landing_range_m": math.hypot(landing_x, landing_y),
        "landing_terrain_m": terrain_height(plan, landing_x, landing_y),
        "flight_time_s": events["t"][last + 1],
        "sequences": _sequences(plan, results, main),
        "skipped_sequences": [numbers[k] for k in main if not occurred[k]],
        "bodies": [_body_summary(plan, body, results, events) for body in plan.bodies],
        "warnings": list(warnings),
        "solver": solver,
    }


def _solver_summary(solver: dict, numbers: list, results: dict[str, list],
                    every: list[int]) -> dict:  # fmt: skip
    """Return summary.json's solver entry: the engine's settings, then the step counts of
    the segments flown (`every`), in total and per sequence (`numbers`: their ids)."""
    method = solver["method"]
    per_sequence = [
        {"sequence": numbers[k], "method": method, "steps": results["steps"][k],
         "nfev": results["nfev"][k], "njev": results["njev"][k], "nlu": results["nlu"][k]}
        for k in every
    ]  # fmt: skip
    return {
        **solver,
        "steps": sum(results["steps"][k] for k in every),
        "nfev": sum(results["nfev"][k] for k in every),
        "per_sequence": per_sequence,
    }


def _sequences(plan: Plan, results: dict[str, list], segments) -> list[dict]:
    """Return the sequences entry of summary.json (or of a body's) for those segments."""
    numbers = plan.columns["number"]
    occurred = results["occurred"]
    return [
        {
            "id": numbers[k],
            "name": plan.names[k],
            "start_s": _number(results["start"][k]) if occurred[k] else None,
            "end_s": _number(results["end"][k]) if occurred[k] else None,
            "occurred": occurred[k],
        }
        for k in segments
    ]


def _body_summary(plan: Plan, body, results: dict[str, list], events: dict[str, list]) -> dict:
    """Return a spent stage's entry of summary.json: its separation, apogee and impact."""
    segments = plan.line_segments(body.line)
    flown = [k for k in segments if results["occurred"][k]]
    entry = {"name": body.name, "flown": bool(flown), "separation_time_s": None, "apogee_m": None,
             "apogee_time_s": None, "impact_time_s": None, "impact_x_m": None, "impact_y_m": None,
             "impact_range_m": None, "impact_speed_m_s": None, "impact_terrain_m": None}  # fmt: skip
    if flown:
        top = max(flown, key=lambda k: (results["apogee"][k], -k))
        last = flown[-1] + 1
        x, y = events["x"][last], events["y"][last]
        entry.update(
            separation_time_s=results["start"][flown[0]],
            apogee_m=results["apogee"][top],
            apogee_time_s=results["apogee_time"][top],
            impact_time_s=events["t"][last],
            impact_x_m=x,
            impact_y_m=y,
            impact_range_m=math.hypot(x, y),
            impact_speed_m_s=events["v"][last],
            impact_terrain_m=terrain_height(plan, x, y),
        )
    entry.update(
        mass_kg=body.mass,
        drag_curve=body.drag_source,
        spent_drag_curve=body.spent_drag_given,  # False: it flies its stage's drag_curve
        sequences=_sequences(plan, results, segments),
    )
    return entry
