"""The samples.parquet columns of a chunk of flights, from their stacked flight records at once.

The per-sample path words each flight's record with `rtraj_cli.flight.summary`
(`build_summary`, `flight_warnings`) and flattens it (`campaign.schema.flatten_summary`),
some 40-200 us of Python per sample. A chunk flown in one compiled loop leaves its records
stacked in arrays, and :func:`summary_columns` turns them into the same columns with numpy
over the whole chunk: the same values bit for bit, the same None and the same strings.

Exactness is kept by doing what the per-sample code does, not something close to it:

- the same float operations in the same order (the delta-v vectors added segment by
  segment starting from 0.0, then ``sqrt(x*x + y*y + z*z)``; IEEE addition, multiplication
  and square root are correctly rounded in numpy as in Python);
- Python's own functions where numpy's may differ: ``math.hypot`` (numpy's may differ by an
  ulp) and the builtin ``sum`` of the ideal delta-v (compensated since Python 3.12), per
  sample;
- ``max``'s and ``min``'s choice on ties (the first of equal values, which decides between
  0.0 and -0.0, and ``max(..., key=(apogee, -k))``'s segment) is ``argmax``'s and
  ``argmin``'s: the first index of the extreme;
- the warnings' words are `flight.summary`'s own functions, called per sample that has one.

A flight out of the ordinary (a zero-length segment, an early apogee, a landing before a
line's end, a segment that did not occur, NaN in a segment's extremes, a failed flight)
is left to the per-sample path: it comes back marked in ``fallback``. The warnings a whole
campaign can have (a drag table's Mach range, the wind profile's top, the measured
atmosphere's top) and the spent stages' columns are computed here.
"""

from __future__ import annotations

import math

import numpy as np

from rtraj_cli.campaign.schema import BODY_COLUMNS
from rtraj_cli.flight.events import OK
from rtraj_cli.flight.plan import Plan
from rtraj_cli.flight.summary import (
    air_top_warning,
    mach_range_warning,
    terrain_height,
    wind_top_warning,
)
from rtraj_cli.physics.terrain import inside

# The columns flatten_summary adds after the summary's scalars.
EXTRA_COLUMNS = ("solver_steps", "solver_nfev", "skipped_sequences", "warnings")
# Segment figures whose extremes the summary takes: a NaN among them would make Python's
# max and min depend on the order of the values, which argmax does not follow.
_EXTREMES = ("apogee", "max_speed", "max_mach", "min_mach", "max_q", "max_acceleration")


def summary_columns(
    plan: Plan,
    events: np.ndarray,
    segments: np.ndarray,
    outcome: np.ndarray,
    columns: tuple[str, ...],
    end_time: np.ndarray,
    end_level: np.ndarray,
) -> tuple[dict[str, list], np.ndarray]:
    """Return a chunk's samples.parquet columns (name -> n Python values) and its fallback mask.

    plan : the nominal flight's plan (the samples' plans have its structure; their numbers
    differ); events (n, S + 1) EVENT, segments (n, S) SEGMENT_RESULT, outcome (n,) OUTCOME :
    the samples' flight records, stacked; columns : the campaign's result columns
    (`campaign.schema.result_columns` of the plan); end_time [s], end_level [m] (n, S) :
    each sample's segment end times and levels, which only the warnings of zero-length
    segments quote (those samples fall back).

    The values are those of ``flatten_summary(summary, columns)`` for every column and for solver_steps,
    solver_nfev, skipped_sequences and warnings, in that order; the entries of a sample marked in
    fallback (n,) bool are meaningless: fly it again on the per-sample path.
    """
    n = len(segments)
    _check_shapes(plan, events, segments, outcome, end_time, end_level)
    fallback = _fallback(segments, outcome) | _off_terrain(plan, events)
    if n == 0:
        return {name: [] for name in (*columns, *EXTRA_COLUMNS)}, fallback
    # From here every sample is taken to have flown every segment in full: the values of
    # the samples that did not are discarded by the caller.
    rows = np.arange(n)
    event = {name: events[name] for name in ("t", "x", "y", "z", "vz", "v")}
    main = plan.line_segments(0)
    last = main.stop - 1  # the vehicle's last segment: it ends at the touchdown

    def at_event(name: str, k: int) -> np.ndarray:
        """Return the event field at the end of segment k, per sample."""
        return event[name][:, k + 1]

    def highest(name: str, segments_of: range) -> np.ndarray:
        """Return a figure's maximum over a run of segments: the first of equal maxima."""
        values = segments[name][:, segments_of.start : segments_of.stop]
        return values[rows, np.argmax(values, axis=1)]

    def top_segment(segments_of: range) -> np.ndarray:
        """Return the segment of the highest apogee, the first of equal ones (key (apogee, -k))."""
        return segments_of.start + np.argmax(segments["apogee"][:, segments_of.start : segments_of.stop], axis=1)

    # The columns in flatten_summary's order: the spent stages', then summary.json's scalars,
    # per-stage lists flattened to _1, _2 (the seed's two stages) and tables to _<name>.
    flat: dict[str, list] = {}
    for body in plan.bodies:
        line = plan.line_segments(body.line)
        impact_x, impact_y = at_event("x", line.stop - 1).tolist(), at_event("y", line.stop - 1).tolist()
        top = top_segment(line)
        entry = {
            "separation_time_s": segments["start"][:, line.start].tolist(),
            "apogee_m": segments["apogee"][rows, top].tolist(),
            "impact_time_s": at_event("t", line.stop - 1).tolist(),
            "impact_x_m": impact_x,
            "impact_y_m": impact_y,
            "impact_range_m": [math.hypot(x, y) for x, y in zip(impact_x, impact_y)],
            "impact_speed_m_s": at_event("v", line.stop - 1).tolist(),
        }
        flat.update({f"{body.name}_{key}": entry[key] for key in BODY_COLUMNS if key in entry})  # terrain: below
    top = top_segment(main)
    flat["apogee_m"] = segments["apogee"][rows, top].tolist()
    flat["apogee_time_s"] = segments["apogee_time"][rows, top].tolist()
    flat["rail_exit_speed_m_s"] = _numbers(at_event("v", plan.rail))
    flat["rail_exit_time_s"] = _numbers(at_event("t", plan.rail))
    stages = ["1", "2"] if len(plan.burnouts) == 2 else plan.stage_names
    for key, name in (("burnout_altitude_m", "z"), ("burnout_time_s", "t"), ("burnout_speed_m_s", "v")):
        for stage, k in zip(stages, plan.burnouts):  # k < 0: the stage did not fire (vehicle.failures)
            flat[f"{key}_{stage}"] = _numbers(at_event(name, k)) if k >= 0 else [None] * n
    delta_v = segments["delta_v"]
    for name, group in plan.delta_v:
        flat[f"delta_v_m_s_{name}"] = _delta_v(delta_v, group)
    ideal = segments["ideal_delta_v"]
    for name, group in plan.ideal_delta_v:
        # the builtin sum per sample: from Python 3.12 it compensates, which numpy does not
        flat[f"ideal_delta_v_m_s_{name}"] = [float(sum(values)) for values in ideal[:, list(group)].tolist()]
    for key, name in (("max_speed_m_s", "max_speed"), ("max_mach", "max_mach"), ("max_q_pa", "max_q"),
                      ("max_acceleration_m_s2", "max_acceleration")):  # fmt: skip
        flat[key] = highest(name, main).tolist()
    for key, k in (("drogue_descent_rate_m_s", plan.drogue_descent),
                   ("main_descent_rate_m_s", plan.main_descent)):  # fmt: skip
        flat[key] = [None] * n if k < 0 else _numbers(-at_event("vz", k))
    landing_x, landing_y = at_event("x", last).tolist(), at_event("y", last).tolist()
    flat["landing_x_m"] = landing_x
    flat["landing_y_m"] = landing_y
    flat["landing_range_m"] = [math.hypot(x, y) for x, y in zip(landing_x, landing_y)]
    flat["flight_time_s"] = at_event("t", last).tolist()
    values = {name: flat.pop(name, [None] * n) for name in columns}  # the terrain's heights None ...
    values.update(_terrain_columns(plan, values))  # ... but with a terrain
    if flat:
        raise RuntimeError(f"summary entries without a samples.parquet column: {', '.join(flat)}")
    values["solver_steps"] = segments["steps"].sum(axis=1).tolist()
    values["solver_nfev"] = segments["nfev"].sum(axis=1).tolist()
    values["skipped_sequences"] = [""] * n  # every segment occurred
    values["warnings"] = ["; ".join(warnings) for warnings in _warnings(plan, segments, rows)]
    return values, fallback


def _check_shapes(plan: Plan, events, segments, outcome, end_time, end_level) -> None:
    """Raise ValueError unless a chunk's stacked records and segment ends fit the plan."""
    n, count = segments.shape
    if events.shape != (n, count + 1) or outcome.shape != (n,) or count != len(plan.segments):
        raise ValueError(
            f"a chunk's records must be events (n, {len(plan.segments) + 1}), segments "
            f"(n, {len(plan.segments)}) and outcome (n,); got {events.shape}, {segments.shape}, "
            f"{outcome.shape}"
        )
    if np.shape(end_time) != (n, count) or np.shape(end_level) != (n, count):
        raise ValueError(f"end_time and end_level must be ({n}, {count})")


def _off_terrain(plan: Plan, events: np.ndarray) -> np.ndarray:
    """Return which samples land a body off the terrain model (the per-sample path refuses them)."""
    off = np.zeros(len(events), dtype=bool)
    for line in plan.line_ranges if plan.terrain_source else ():
        ends = events[:, line.stop]  # the end of the line's last segment: its touchdown
        off |= [not inside(plan.inputs.terrain, x, y) for x, y in zip(ends["x"].tolist(), ends["y"].tolist())]
    return off


def _terrain_columns(plan: Plan, values: dict[str, list]) -> dict[str, list]:
    """Return the terrain's heights [m] at the landing and the spent stages' impacts (none without one)."""
    if not plan.terrain_source:
        return {}
    points = {"landing_terrain_m": ("landing_x_m", "landing_y_m")}
    points.update({f"{body.name}_impact_terrain_m": (f"{body.name}_impact_x_m", f"{body.name}_impact_y_m")
                   for body in plan.bodies})  # fmt: skip
    return {name: [terrain_height(plan, x, y) for x, y in zip(values[xs], values[ys])]
            for name, (xs, ys) in points.items()}  # fmt: skip


def _fallback(segments: np.ndarray, outcome: np.ndarray) -> np.ndarray:
    """Return which samples the per-sample path must word: any flight out of the ordinary."""
    fallback = outcome["status"] != OK
    fallback |= outcome["early_apogee_segment"] >= 0
    fallback |= ~segments["occurred"].all(axis=1)
    fallback |= segments["zero_length"].any(axis=1)
    fallback |= segments["landed"].any(axis=1)
    for name in _EXTREMES:
        fallback |= np.isnan(segments[name]).any(axis=1)
    return fallback


def _numbers(values: np.ndarray) -> list[float | None]:
    """Return the values as Python floats, NaN as None (flight.summary's `_number`)."""
    return [None if value != value else value for value in values.tolist()]


def _delta_v(delta_v: np.ndarray, group: tuple[int, ...]) -> list[float]:
    """Return the magnitude [m/s] of the segments' delta-v vectors added in segment order."""
    x = y = z = 0.0
    for k in group:
        x, y, z = x + delta_v[:, k, 0], y + delta_v[:, k, 1], z + delta_v[:, k, 2]
    return np.sqrt(x * x + y * y + z * z).tolist() if group else [0.0] * len(delta_v)


def _warnings(plan: Plan, segments: np.ndarray, rows: np.ndarray) -> list[list[str]]:
    """Return each sample's warnings (the segments' own: none; the weather's; the drag tables')."""
    warnings: list[list[str]] = [[] for _ in rows]

    def add(mask: np.ndarray, word, *figures: np.ndarray) -> None:
        # the mask only preselects the samples: `word` (flight.summary's) decides and words,
        # from the samples' figures as Python floats, as the per-sample path gives them
        chosen = np.flatnonzero(mask)
        for i, *values in zip(chosen.tolist(), *(figure[chosen].tolist() for figure in figures)):
            warning = word(*values)
            if warning:
                warnings[i].append(warning)

    apogee = segments["apogee"]
    highest = apogee[rows, np.argmax(apogee, axis=1)]  # over every segment, all occurred
    if plan.wind_top is not None:
        add(highest > plan.wind_top, lambda top: wind_top_warning(plan, top), highest)
    if plan.air_top is not None:
        add(highest > plan.air_top, lambda top: air_top_warning(plan, top), highest)
    configuration = np.asarray(plan.columns["configuration"])
    for c, drag in enumerate(plan.drag_curves):
        flown = np.flatnonzero(configuration == c)
        if not len(flown):
            continue
        min_mach, max_mach = segments["min_mach"][:, flown], segments["max_mach"][:, flown]
        low = min_mach[rows, np.argmin(min_mach, axis=1)]
        high = max_mach[rows, np.argmax(max_mach, axis=1)]
        outside = (high > float(drag.mach[-1])) | (low < float(drag.mach[0]))
        add(outside, lambda low, high, drag=drag: mach_range_warning(drag, low, high), low, high)
    return warnings
