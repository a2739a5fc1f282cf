"""The reference segment engine: scipy's solve_ivp (LSODA by default) with dense output and events.

One solver call per segment (or per piece of the rail between stops), ended by the
events of `rtraj_cli.flight.events`; output points are the solver's steps with
``refine - 1`` dense-output points inside each (the seed's oderefine), never a fixed grid
that could step over an event. The chain driver (`rtraj_cli.flight.driver`) runs as
Python with this engine's functions bound into it.
"""

from __future__ import annotations

from collections.abc import Callable
from itertools import chain

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from rtraj_cli.flight import driver
from rtraj_cli.flight.events import (
    DIRECTION,
    OK,
    OUT_OF_MODEL,
    STEP_FAILED,
    STEP_LIMIT,
    event_value,
    settle,
)
from rtraj_cli.flight.parameters import segment_parameters
from rtraj_cli.flight.plan import FlightInputs, Plan
from rtraj_cli.flight.record import FlightRecord, accumulate_points
from rtraj_cli.physics.forces import PointState, accelerations_and_forces
from rtraj_cli.vehicle.sections import MAX_SOLVER_STEPS

FIELDS = len(PointState._fields)


class ReferenceOutput:
    """The reference engine's collector: every output point, by segment, in flight order."""

    def __init__(self, inputs: FlightInputs, names: tuple[str, ...], method: str,
                 progress: Callable[[int, str, float], None] | None = None):  # fmt: skip
        c = inputs.constants
        self.names = names
        self.method = method
        self.settings = (c.relative_tolerance, c.absolute_tolerance, c.max_step, c.refine)
        self.numbers = [int(n) for n in inputs.segments["number"]]
        self.progress = progress
        self.message = ""  # the solver's own words when it fails
        self.steps = 0  # solver steps taken so far, against MAX_SOLVER_STEPS
        # (segment, times (n,), states (n, 6), PointState rows (n, 25)) in flight order
        self.pieces: list[tuple[int, np.ndarray, np.ndarray, np.ndarray]] = []

    def add(self, k: int, t: np.ndarray, states: np.ndarray, points: list[PointState]) -> None:
        rows = np.fromiter(chain.from_iterable(points), dtype=float, count=len(points) * FIELDS)
        self.pieces.append((k, t, states, rows.reshape(len(points), FIELDS)))

    def segment_points(self, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return segment k's times, states and PointState rows, its pieces joined."""
        pieces = [p for p in self.pieces if p[0] == k]
        return tuple(np.concatenate([p[i] for p in pieces]) for i in (1, 2, 3))


class _Event:
    """An event of rtraj_cli.flight.events as solve_ivp takes it."""

    def __init__(self, kind: int, terminal: bool, constants):
        self.kind, self.terminal, self.constants = kind, terminal, constants
        self.direction = DIRECTION[kind]

    def __call__(self, t: float, s) -> float:
        return event_value(self.kind, s, self.constants)


class _StepLimit(Exception):
    """The flight reached MAX_SOLVER_STEPS."""


class _StepCounter:
    """A non-terminal event that never fires: solve_ivp evaluates it once per step, so it
    counts the steps, and stops the solve (raising _StepLimit) past the flight's budget."""

    terminal = False
    direction = 0.0

    def __init__(self, budget: int):
        self.calls, self.budget = 0, budget

    def __call__(self, t: float, s) -> float:
        self.calls += 1
        if self.calls > self.budget:
            raise _StepLimit
        return 1.0


def _output_times(solution, refine: int) -> np.ndarray:
    """Return the solver's step times with refine - 1 dense-output points inside each step."""
    steps = solution.t
    if refine <= 1 or len(steps) < 2:
        return steps
    fractions = np.arange(1, refine) / refine
    inner = steps[:-1, None] + np.diff(steps)[:, None] * fractions[None, :]
    return np.concatenate([np.column_stack([steps[:-1, None], inner]).ravel(), steps[-1:]])


def fly_segment(k, t0, y0, t_end, params, kinds, terminal, constants, record: FlightRecord, out: ReferenceOutput):
    """Integrate segment k with solve_ivp; see rtraj_cli.flight.driver for the contract."""
    c = params

    last = [float(t0)]  # the latest time the force law was evaluated at, for messages

    def rhs(t, s):
        last[0] = t
        a = accelerations_and_forces(t, s, c)
        return [s[3], s[4], s[5], a.ax, a.ay, a.az]

    if out.progress is not None:
        plain, progress, number, name = rhs, out.progress, out.numbers[k], out.names[k]

        def rhs(t, s):  # only when a progress display is asked for: it costs a call per evaluation
            progress(number, name, t)
            return plain(t, s)

    events = [_Event(int(kind), bool(stop), constants) for kind, stop in zip(kinds, terminal)]
    counter = _StepCounter(MAX_SOLVER_STEPS - out.steps + 1)  # + 1: it is also called at the start
    rtol, atol, max_step, refine = out.settings
    y0 = np.asarray(y0, dtype=float)
    try:
        solution = solve_ivp(
            rhs, (float(t0), float(t_end)), y0, method=out.method, rtol=rtol, atol=atol,
            max_step=max_step, events=[*events, counter], dense_output=True,
        )  # fmt: skip
    except _StepLimit:
        out.message = f"more than {MAX_SOLVER_STEPS} solver steps"
        return last[0], y0, -1, STEP_LIMIT, np.nan, None
    except (ValueError, ArithmeticError) as error:
        # the force law raised (an altitude outside the atmosphere model, an overflow) or
        # the solver met values it cannot use (an event root finder given NaN)
        out.message = str(error)
        return last[0], y0, -1, OUT_OF_MODEL, np.nan, None
    out.steps += len(solution.t) - 1
    if solution.status == -1:
        out.message = solution.message
        return float(solution.t[-1]), np.asarray(solution.y[:, -1]), -1, STEP_FAILED, np.nan, None
    fired, watched = -1, np.nan
    if events:
        for event, times in zip(events, solution.t_events):
            if event.terminal and len(times) and fired < 0 and solution.status == 1:
                fired = event.kind  # the terminal event that ended the segment
            elif not event.terminal and len(times) and watched != watched:
                watched = float(times[0])
    t = _output_times(solution, refine)
    states = solution.sol(t).T if len(t) > 1 else solution.y.T
    # the event state is the solver's own, not the interpolant's
    states[0], states[-1] = solution.y[:, 0], solution.y[:, -1]
    points = [accelerations_and_forces(ti, si, c) for ti, si in zip(t.tolist(), states.tolist())]
    if fired >= 0:
        settle(fired, states[-1], constants)
    out.add(k, t, states, points)
    result = record.segments[k]
    result["steps"] += len(solution.t) - 1
    result["nfev"] += solution.nfev
    result["njev"] += solution.njev
    result["nlu"] += solution.nlu
    return float(t[-1]), states[-1].copy(), fired, OK, watched, points[-1]


def record_point(k, t, y, params, record: FlightRecord, out: ReferenceOutput) -> PointState:
    """Record one output point of segment k where no time passes; return its PointState."""
    state = np.array(y, dtype=float)
    point = accelerations_and_forces(float(t), state.tolist(), params)
    out.add(k, np.array([float(t)]), state[None, :], [point])
    return point


def liftoff_time(inputs: FlightInputs, motor, mass, mass_rate, mass_time, g, after) -> float:
    """Return the first time [s] >= after that the motor's thrust exceeds the along-rail weight, or -1.

    The first point of the union of a 2001-point grid on [after, burnout] and the thrust
    curve's breaks there where thrust exceeds the weight, refined by Brent's method.
    """
    row = inputs.motors[motor]
    curve = inputs.curves[int(row["thrust_curve"])]
    ignition, burnout = float(row["ignition_time"]), float(row["ignition_time"] + row["burn_time"])
    mass, mass_rate, mass_time = float(mass), float(mass_rate), float(mass_time)
    g, cos_inclination = float(g), inputs.constants.rail_z
    after = float(after)

    def excess(t: float) -> float:
        return curve(t - ignition) - (mass + mass_rate * (t - mass_time)) * g * cos_inclination

    times = np.asarray(curve.x) + ignition
    grid = np.union1d(np.linspace(after, burnout, 2001), times[(times > after) & (times <= burnout)])
    values = np.array([excess(t) for t in grid.tolist()])
    above = np.flatnonzero(values > 0.0)
    if len(above) == 0:
        return -1.0
    first = int(above[0])
    if first == 0:
        return after
    return float(brentq(excess, grid[first - 1], grid[first], xtol=1e-12)) + inputs.constants.liftoff_nudge


_fly_plan = driver.bind(
    segment_parameters=segment_parameters,
    fly_segment=fly_segment,
    record_point=record_point,
    liftoff_time=liftoff_time,
)


def fly(plan: Plan, record: FlightRecord, method: str,
        progress: Callable[[int, str, float], None] | None = None) -> ReferenceOutput:  # fmt: skip
    """Fly a plan on this engine, filling the record; return the output points.

    method : a solve_ivp method (LSODA, RK45, ...); progress : called as progress(sequence,
    name, t [s]) at every right-hand-side evaluation (the seed's ODEsTime display).
    """
    inputs = plan.inputs
    out = ReferenceOutput(inputs, plan.names, method, progress)
    _fly_plan(inputs, record, out)
    for k in sorted({piece[0] for piece in out.pieces}):
        accumulate_points(record.segments, k, *out.segment_points(k))
    return out
