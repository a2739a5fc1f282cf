"""The chain driver: walks a flight plan with a segment engine; written once for both engines.

This is the only code that knows what follows what: the rail (held until thrust lifts
the vehicle, stopped again when thrust falls below the along-rail weight), segments
ended by a time, by an event or by a landing, zero-length segments whose end has come
before they start, an apogee before the coast, and every spent body flown from where
it left the vehicle. It writes what happened into the flight record as numbers
(`rtraj_cli.flight.record`); `rtraj_cli.flight.summary` words the warnings and errors.

The driver is plain Python that numba can compile. It calls four functions of the
segment engine by name, and each engine binds its own into a copy of the driver
(`bind`): the reference engine (scipy's solve_ivp) runs that copy as Python, the
compiled engine compiles it with numba.

- ``segment_parameters(inputs, k, deploy_times)``: the force law's parameters of
  segment k (`rtraj_cli.physics.forces.ForceParameters`);
- ``fly_segment(k, t0, y0, t_end, params, kinds, terminal, constants, record, out)``:
  integrate from (t0, y0) until t_end or the first terminal event among ``kinds``, and
  record the output points; returns (t, y, fired kind or -1, status, time of the first
  non-terminal root or NaN, the PointState at the end);
- ``record_point(k, t, y, params, record, out)``: record one output point where no
  time passes (launch, liftoff, a zero-length segment) and return its PointState;
- ``liftoff_time(inputs, motor, mass, mass_rate, mass_time, burn_per_impulse, g, after)``: the first time
  >= after that the motor's thrust exceeds the along-rail weight, or -1.
"""

from __future__ import annotations

import types

import numpy as np

from rtraj_cli.flight.events import (
    ALTITUDE,
    APOGEE,
    NO_EVENT,
    NO_LIFTOFF,
    OK,
    RAIL_EXIT,
    RAIL_STALL,
    RAIL_STALLS,
    STILL_ON_RAIL,
    TIME,
    TOUCHDOWN,
    EventConstants,
    ground_level,
)
from rtraj_cli.physics.gravity import gravity

MAX_RAIL_STALLS = 50
"""Stops on the rail after which the flight is given up (thrust hovers at the weight)."""

# The engine's functions, bound by `bind`.
segment_parameters = fly_segment = record_point = liftoff_time = None


def _record_event(record, index, t, y, point) -> None:
    row = record.events[index]
    row["t"] = t
    row["x"], row["y"], row["z"] = y[0], y[1], y[2]
    row["vx"], row["vy"], row["vz"] = y[3], y[4], y[5]
    row["v"] = np.sqrt(y[3] * y[3] + y[4] * y[4] + y[5] * y[5])
    row["Ma"] = point.Ma
    row["m"] = point.m


def _fail(record, status, k, t) -> int:
    outcome = record.outcome[0]
    outcome["status"] = status
    outcome["segment"] = k
    outcome["time"] = t
    return status


def _event_constants(inputs, k) -> EventConstants:
    c = inputs.constants
    return EventConstants(
        c.x0, c.y0, c.z0, c.rail_x, c.rail_y, c.rail_z, c.rail_length,
        inputs.segments[k]["end_level"], c.initial_speed, c.elevation, inputs.terrain,
    )  # fmt: skip


def _fly_rail(inputs, k, y, params, record, out):
    """Fly the rail segment k from t = 0: returns (status, t, y, point at its end).

    Before liftoff, and whenever thrust falls below the along-rail weight and the vehicle
    stops again, it sits still (the rail holds it) until thrust lifts it once more;
    integrating those holds would only chatter at the no-slide limit.
    """
    c = inputs.constants
    segment = inputs.segments[k]
    burnout = segment["end_time"]
    constants = _event_constants(inputs, k)
    kinds = np.array([RAIL_EXIT, RAIL_STALL], dtype=np.int64)
    terminal = np.array([True, True])
    t = 0.0
    point = record_point(k, t, y, params, record, out)
    _record_event(record, 0, t, y, point)  # the launch
    for _ in range(MAX_RAIL_STALLS):
        g = gravity(c.elevation + y[2], c.radius, c.sea_level_gravity)
        liftoff = liftoff_time(
            inputs, segment["motor"], segment["mass"], segment["mass_rate"], segment["mass_time"],
            segment["burn_per_impulse"], g, t,
        )  # fmt: skip
        if liftoff < 0.0 or liftoff >= burnout:
            travelled = (y[0] - c.x0) * c.rail_x + (y[1] - c.y0) * c.rail_y + (y[2] - c.z0) * c.rail_z
            record.outcome[0]["travelled"] = travelled
            return _fail(record, NO_LIFTOFF if travelled <= 1e-6 else STILL_ON_RAIL, k, burnout), t, y, point
        if liftoff > t:
            point = record_point(k, liftoff, y, params, record, out)
        t, y, fired, status, _, point = fly_segment(
            k, liftoff, y, burnout, params, kinds, terminal, constants, record, out
        )
        if status != OK:
            return _fail(record, status, k, t), t, y, point
        if fired == RAIL_EXIT:
            return OK, t, y, point
        # fired RAIL_STALL: the engine set the state at rest on the rail; or burnout on the
        # rail (nothing fired), and the next search finds no liftoff
    return _fail(record, RAIL_STALLS, k, t), t, y, point


def _ended_before_start(segment, t, y, ground) -> bool:
    """Return whether a segment's end has come before it starts (it then has zero length).

    ground : the ground's z [m] under the body (0, or the terrain's)."""
    end = segment["end"]
    if end == TIME:
        return segment["end_time"] <= t
    if end == APOGEE:
        return y[5] <= 0.0
    if end == ALTITUDE:
        return y[2] <= segment["end_level"]
    if end == TOUCHDOWN:
        # on the ground already (a main deployed at 0 m): integrating from z = 0 falling
        # would only find the touchdown at its start, or miss it
        return y[2] <= ground and y[5] <= 0.0
    return False


def _fly_line(inputs, line, t, y, deploy_times, record, out) -> int:
    """Fly the segments of one line of the plan from (t, y); return the outcome status."""
    first = inputs.lines[line]["first"]
    count = inputs.lines[line]["count"]
    for k in range(first, first + count):
        segment = inputs.segments[k]
        for c in range(len(inputs.canopies)):
            if segment["deploys"] & (1 << c):
                deploy_times[c] = t + inputs.canopies[c]["lag"]
        params = segment_parameters(inputs, k, deploy_times)
        result = record.segments[k]
        result["occurred"] = True
        result["start"] = t
        fired = -1
        if segment["on_rail"]:
            status, t, y, point = _fly_rail(inputs, k, y, params, record, out)
            if status != OK:
                result["end"] = t
                return status
        elif _ended_before_start(segment, t, y, ground_level(y, _event_constants(inputs, k))):
            point = record_point(k, t, y, params, record, out)
            result["zero_length"] = True
        else:
            end = segment["end"]
            if end == TIME:
                t_end = segment["end_time"]
                kinds = np.array([TOUCHDOWN, APOGEE], dtype=np.int64)
                terminal = np.array([True, False])
                if not segment["watch_apogee"]:
                    kinds = kinds[:1]
                    terminal = terminal[:1]
            else:
                t_end = t + inputs.constants.horizon
                if end == TOUCHDOWN:
                    kinds = np.array([TOUCHDOWN], dtype=np.int64)
                    terminal = np.array([True])
                else:
                    kinds = np.array([end, TOUCHDOWN], dtype=np.int64)
                    terminal = np.array([True, True])
            constants = _event_constants(inputs, k)
            t, y, fired, status, watched, point = fly_segment(
                k, t, y, t_end, params, kinds, terminal, constants, record, out
            )
            outcome = record.outcome[0]
            if watched == watched and outcome["early_apogee_segment"] < 0:
                outcome["early_apogee_segment"] = k
                outcome["early_apogee_time"] = watched
            if status != OK:
                result["end"] = t
                return _fail(record, status, k, t)
            if fired < 0 and end != TIME:
                result["end"] = t
                return _fail(record, NO_EVENT, k, t)
        result["end"] = t
        _record_event(record, k + 1, t, y, point)
        if fired == TOUCHDOWN and segment["end"] != TOUCHDOWN:
            result["landed"] = True
            return OK  # landed early: the rest of the line does not occur
    return OK


def fly_plan(inputs, record, out) -> int:
    """Fly every line of a plan, the main line first; return the outcome status.

    inputs : `rtraj_cli.flight.plan.FlightInputs`; record : an empty
    `rtraj_cli.flight.record.FlightRecord` for the plan; out : the engine's collector of
    output points, passed through to it.
    """
    c = inputs.constants
    deploy_times = np.zeros(max(1, len(inputs.canopies)))
    for line in range(len(inputs.lines)):
        origin = inputs.lines[line]["origin"]
        y = np.zeros(c.state_size)
        if origin < 0:  # the main line: from the launch state on the rail
            t = 0.0
            v0 = c.initial_speed
            y[0], y[1], y[2] = c.x0, c.y0, c.z0
            y[3], y[4], y[5] = v0 * c.rail_x, v0 * c.rail_y, v0 * c.rail_z
            if c.state_size > 6:  # the body axis along the rail, at rest
                y[6], y[7], y[8] = c.rail_x, c.rail_y, c.rail_z
        else:  # a body that leaves the vehicle at the start of segment `origin`
            if not record.segments[origin]["occurred"]:
                continue  # the vehicle landed before
            event = record.events[origin]
            t = event["t"]
            y[0], y[1], y[2] = event["x"], event["y"], event["z"]
            y[3], y[4], y[5] = event["vx"], event["vy"], event["vz"]
            if c.state_size > 6:  # a spent body flies as a point: its axis along its velocity
                speed = np.sqrt(y[3] * y[3] + y[4] * y[4] + y[5] * y[5])
                y[8] = 1.0
                if speed > 0.0:
                    y[6], y[7], y[8] = y[3] / speed, y[4] / speed, y[5] / speed
        status = _fly_line(inputs, line, t, y, deploy_times, record, out)
        if status != OK:
            return status
    return OK


DRIVER_FUNCTIONS = ("_record_event", "_fail", "_event_constants", "_fly_rail", "_ended_before_start",
                    "_fly_line", "fly_plan")  # fmt: skip
ENGINE_FUNCTIONS = ("segment_parameters", "fly_segment", "record_point", "liftoff_time")


def bind(compile=None, suffix: str = "", **bindings):
    """Return a copy of `fly_plan` that calls the engine's functions given in `bindings`.

    bindings : the four ENGINE_FUNCTIONS, and any other global name of this module to
    replace (the compiled engine gives compiled `gravity`); compile : applied to each
    copied driver function (numba.njit for the compiled engine), none by default; suffix :
    added to each copy's qualified name (numba's disk cache tells copies apart by it).
    """
    missing = set(ENGINE_FUNCTIONS) - set(bindings)
    if missing:
        raise TypeError(f"the engine lacks {', '.join(sorted(missing))}")
    namespace = {**globals(), **bindings}
    for name in DRIVER_FUNCTIONS:
        function = globals()[name]
        copy = types.FunctionType(
            function.__code__, namespace, function.__name__, function.__defaults__, function.__closure__
        )
        copy.__qualname__ = function.__qualname__ + suffix
        copy.__module__ = function.__module__
        namespace[name] = copy if compile is None else compile(copy)
    return namespace["fly_plan"]
