"""The compiled segment engine: the chain driver's engine functions, for numba.

Plain Python that `rtraj_cli.flight.kernel` compiles with numba; these are the functions
the chain driver (`rtraj_cli.flight.driver`) calls: the force law's parameters of a
segment, the output points, the liftoff search and `fly_segment`, a segment integrated as
solve_ivp(RK45, dense_output, events) does it with the pieces of `rtraj_cli.flight.dopri`.
The force law is `rtraj_cli.physics.forces.accelerations_and_forces`, compiled as it is;
the names `_point`, `_step_point`, `_derivative` and `_called_derivative` below are bound
to its compiled forms by the kernel.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from rtraj_cli.flight.dopri import (
    EPS,
    ERROR_EXPONENT,
    MAX_FACTOR,
    MIN_FACTOR,
    SAFETY,
    A,
    B,
    C,
    E,
    P,
    Root,
    brent,
    dense_value,
    initial_step,
    pchip_integral,
    pchip_value,
)
from rtraj_cli.flight.events import (
    DIRECTION,
    MAX_SOLVER_STEPS,
    OK,
    STEP_FAILED,
    STEP_LIMIT,
    EventConstants,
    event_value,
    settle,
)
from rtraj_cli.flight.record import accumulate_point
from rtraj_cli.physics.attitude import BodyAerodynamics
from rtraj_cli.physics.forces import ForceParameters, PointState

RECORD_COLUMNS = ("t", "seq", "x", "y", "z", "vx", "vy", "vz", *PointState._fields)
# where an output row keeps the time, the segment, the state and the PointState fields
ROW_T, ROW_SEGMENT, ROW_STATE = RECORD_COLUMNS.index("t"), RECORD_COLUMNS.index("seq"), RECORD_COLUMNS.index("x")
ROW_POINT = ROW_STATE + 6


class CurveSet(NamedTuple):
    """A flight's PCHIP curves in two arrays, for the compiled engine.

    Curve i is rows index[i, 0] to index[i, 0] + index[i, 1] of data. Each row is a break
    and the cubic of the interval that starts there, highest power first (as
    `Pchip.coefficients`): (x, c3, c2, c1, c0, integral); the last row of a curve holds its last
    break and, as c0, its last value. Few arrays rather than one per part: every array a
    compiled call passes costs a reference count each way. hint is written by the lookups.
    """

    data: np.ndarray  # (rows, 6) float; column 5: the integral from the first break to this one
    index: np.ndarray  # (curves, 2) int: first row, rows
    hint: np.ndarray  # (curves,) int: the row of each curve's last lookup (see pchip_value)


class KernelOutput(NamedTuple):
    """The compiled engine's collector: the output rows, if asked for, and its settings.

    The rows' seq column holds the segment index; the caller turns it into the number.
    """

    rows: np.ndarray  # (n, len(RECORD_COLUMNS)); shape (0, ...) for none
    state: np.ndarray  # STATE_* below: the points written, the overflow flag, the trapezoid
    relative_tolerance: float
    absolute_tolerance: float
    max_step: float
    refine: int


DIMENSION = 6
"""The flight's state size the step loop is compiled for: 6 (position, velocity); the kernel
compiles a second engine with 12 (the attitude model's axis and rate) when a flight needs it."""
# KernelOutput.state: its slots
STATE_POINTS, STATE_OVERFLOW, STATE_TRAPEZOID = 0, 1, 2  # the trapezoid takes 6 slots
STATE_SIZE = STATE_TRAPEZOID + 6


def new_output(rows: int, relative_tolerance: float, absolute_tolerance: float, max_step: float,
               refine: int) -> KernelOutput:  # fmt: skip
    """Return an empty collector with room for `rows` output rows (0: summary only)."""
    state = np.zeros(STATE_SIZE)
    state[STATE_TRAPEZOID] = -1.0  # no segment yet
    return KernelOutput(np.zeros((rows, len(RECORD_COLUMNS))), state, relative_tolerance,
                        absolute_tolerance, max_step, refine)  # fmt: skip


# the compiled force law, bound by the kernel: called, inlined at the output points of a
# step, and inlined into the right-hand side
_point = _step_point = _derivative = _called_derivative = None


def factor_value(factors, t):
    """Return `StochasticFactors.__call__` on a table drawn in advance; NaN past its end."""
    table, interval = factors
    k = max(0, math.floor(t / interval))
    if k >= table.shape[0]:
        return math.nan, math.nan, math.nan
    return table[k, 0], table[k, 1], table[k, 2]


def derivative(t, y, params, f):
    """Write dy/dt of the force law at (t, y) into f (6 or, with the attitude model, 12)."""
    point = _point(t, y, params)
    f[0], f[1], f[2] = y[3], y[4], y[5]
    f[3], f[4], f[5] = point.ax, point.ay, point.az
    if len(f) > 6:
        f[6], f[7], f[8] = point.dbx, point.dby, point.dbz
        f[9], f[10], f[11] = point.dwx, point.dwy, point.dwz


# --------------------------------------------------------------------------------------
# The engine's functions for the chain driver


def segment_parameters(inputs, k, deploy_times):
    """Return the force law's parameters of segment k (the canopy rows as an array)."""
    c = inputs.constants
    segment = inputs.segments[k]
    configuration = inputs.configurations[segment["configuration"]]
    motor = segment["motor"]
    thrust_curve, burn_time, ignition = -1, 0.0, 0.0
    if motor >= 0:
        row = inputs.motors[motor]
        thrust_curve, burn_time, ignition = row["thrust_curve"], row["burn_time"], row["ignition_time"]
    open_canopies = segment["open_canopies"]
    count = 0
    for i in range(len(inputs.canopies)):
        if open_canopies & (1 << i):
            count += 1
    canopies = np.empty((count, 4))
    j = 0
    for i in range(len(inputs.canopies)):
        if open_canopies & (1 << i):
            canopy = inputs.canopies[i]
            canopies[j, 0], canopies[j, 1] = canopy["area"], canopy["cd"]
            canopies[j, 2], canopies[j, 3] = canopy["inflation_time"], deploy_times[i]
            j += 1
    # no control flow among the arguments: numba cannot compile a call of 30 or more
    # arguments that has any (CPython passes those as one tuple)
    stochastic = c.stochastic and segment["body"] == 0
    aero = BodyAerodynamics(
        configuration["cn_alpha_curve"], configuration["center_of_pressure_curve"],
        configuration["slope_moment_curve"], configuration["slope_square_curve"],
        configuration["aero_area"], configuration["aero_diameter"], configuration["center_of_mass_loaded"],
        configuration["center_of_mass_dry"], configuration["inertia_loaded"], configuration["inertia_dry"],
        configuration["nozzle"],
    )  # fmt: skip
    return ForceParameters(
        c.elevation, c.radius, c.sea_level_gravity, c.temperature_offset, c.ground_density,
        configuration["reference_area"], configuration["length"], configuration["drag_curve"],
        thrust_curve, burn_time, ignition, segment["mass"], segment["mass_rate"],
        segment["mass_time"], canopies, c.seed_drag, segment["on_rail"], c.rail_x, c.rail_y,
        c.rail_z, stochastic, inputs.factors, inputs.curves, inputs.wind,
        inputs.atmosphere, configuration["drag_curve_power_on"], segment["burn_per_impulse"],
        segment["attitude"], aero,
    )  # fmt: skip


def _point_row(k, t, y, point, record, out):
    # One output point: the segment's running figures and, if rows are kept, its row.
    state = out.state
    accumulate_point(record.segments, k, t, y, point, state[STATE_TRAPEZOID:])
    n = int(state[STATE_POINTS])
    rows = out.rows
    if rows.shape[0] > 0:
        if n < rows.shape[0]:
            rows[n, ROW_T], rows[n, ROW_SEGMENT] = t, k
            for j in range(6):
                rows[n, ROW_STATE + j] = y[j]
            for j in range(len(point)):
                rows[n, ROW_POINT + j] = point[j]
        else:
            state[STATE_OVERFLOW] = 1.0  # the caller retries with more room
    state[STATE_POINTS] = n + 1


def record_point(k, t, y, params, record, out):
    """Record one output point of segment k where no time passes; return its PointState."""
    point = _point(t, y, params)
    _point_row(k, t, y, point, record, out)
    return point


def liftoff_time(inputs, motor, mass, mass_rate, mass_time, burn_per_impulse, g, after):
    """Return the first time >= after that the motor's thrust exceeds the along-rail weight, or -1.

    As the reference engine's: the first point of the union of a 2001-point grid on
    [after, burnout] and the curve's breaks in (after, burnout] where thrust exceeds the
    weight, then brentq (xtol 1e-12, scipy's default rtol) on the interval before it. The
    union is walked as a merge of the two sorted sequences (sorting it took 55 us, a tenth
    of a flight).
    """
    row = inputs.motors[motor]
    curves = inputs.curves
    curve = row["thrust_curve"]
    ignition = row["ignition_time"]
    burnout = ignition + row["burn_time"]
    cos_inclination = inputs.constants.rail_z
    no_event = EventConstants(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, inputs.terrain)
    root = Root(True, 0, no_event, 0.0, 1.0, np.zeros(6), np.zeros((6, 4)), np.zeros(6), curves,
                 curve, ignition, mass, mass_rate, mass_time, burn_per_impulse, g, cos_inclination)  # fmt: skip
    grid = np.linspace(after, burnout, 2001)
    start = curves.index[curve, 0]
    end = start + curves.index[curve, 1]
    i, j = 0, start
    first = True
    t_previous = previous = 0.0
    while i < len(grid):
        b = curves.data[j, 0] + ignition if j < end else math.inf
        if j < end and (b <= after or b > burnout):
            j += 1
            continue
        if j < end and b < grid[i]:
            t = b
            j += 1
        else:
            t = grid[i]
            i += 1
            if j < end and b == t:
                j += 1  # in both: once in the union
        mass_now = mass + mass_rate * (t - mass_time)
        if burn_per_impulse > 0.0:
            mass_now -= burn_per_impulse * pchip_integral(curves, curve, t - ignition)
        value = pchip_value(curves, curve, t - ignition) - mass_now * g * cos_inclination
        if value > 0.0:
            if first:
                return after
            return brent(t_previous, t, previous, value, 1e-12, 4 * EPS, 100, root) + inputs.constants.liftoff_nudge
        first = False
        t_previous, previous = t, value
    return -1.0


def fly_segment(k, t0, y0, t_end, params, kinds, terminal, constants, record, out):
    """Integrate segment k as solve_ivp(RK45, dense_output, events); see the driver for the contract."""
    y = y0.copy()
    n = DIMENSION
    f = np.empty(n)
    _called_derivative(t0, y, params, f)  # once a segment: not worth an inlined copy
    h_abs = initial_step(t0, y, t_end, out.max_step, f, out.relative_tolerance, out.absolute_tolerance, params)
    workspace = (f, np.empty((7, n)), np.empty(n), np.empty(n), np.empty(n), np.empty((n, 4)),
                 np.empty(len(kinds)))  # fmt: skip
    t, fired, status, watched, point = integrate(k, t0, y, h_abs, t_end, params, kinds, terminal,
                                                 constants, record, out, workspace)  # fmt: skip
    return t, y, fired, status, watched, point


def integrate(k, t0, y, h_abs, t_end, params, kinds, terminal, constants, record, out, workspace):
    """Integrate segment k from (t0, y) with a first step h_abs [s], y in place; return
    (t, fired, status, watched, point).

    Allocates nothing and calls nothing that does, so that the kernel compiles it without
    numba's reference counting (see kernel.UNCOUNTED): the step loop reads the parameters'
    arrays at every evaluation, and counting the references to them took 40 % of a flight.
    workspace : the arrays f (n, the derivative at t0), K (7, n), y_new (n), work (n),
    stage (n), Q (n, 4), g (events); n the state's size, 6 or 12 (the attitude model).
    """
    rtol, atol, max_step, refine = out.relative_tolerance, out.absolute_tolerance, out.max_step, out.refine
    n_events = len(kinds)
    n = DIMENSION  # a constant of each compiled copy: its loops over the state are unrolled
    attitude = n > 6
    t = t0
    f, K, y_new, work, stage, Q, g = workspace
    nfev = 2  # the derivative at t0 and the initial step's
    step_budget = MAX_SOLVER_STEPS  # of the whole flight: less what its segments took so far
    for j in range(len(record.segments)):
        step_budget -= record.segments[j]["steps"]
    for e in range(n_events):
        g[e] = event_value(kinds[e], y, constants)
    point = record_point(k, t, y, params, record, out)
    fsal_point = point  # the force law at the new state (the FSAL stage), once a step
    t_fsal = t
    fired = -1
    watched = math.nan
    status = OK
    steps = 0
    while True:
        # one step of RungeKutta._step_impl
        min_step = 10 * abs(np.nextafter(t, np.inf) - t)
        if h_abs > max_step:
            h_abs = max_step
        elif h_abs < min_step:
            h_abs = min_step
        accepted = rejected = False
        while not accepted:
            if not h_abs >= min_step:  # a NaN step size fails too, rather than loop for ever
                status = STEP_FAILED
                break
            t_new = t + h_abs
            if t_new - t_end > 0:
                t_new = t_end
            h = t_new - t
            h_abs = abs(h)
            for i in range(n):
                K[0, i] = f[i]
            # the five stages and the new state's derivative (the FSAL stage). The stages
            # call the right-hand side at one call site: each inlined copy of the force law
            # adds seconds to the first compilation (this one 8 s). The FSAL stage keeps the
            # whole PointState: it is the output point at the step's end, when no event cuts
            # the step (a sixth of a flight's evaluations of the force law, saved)
            for s in range(1, 7):
                if s < 6:
                    for i in range(n):
                        total = 0.0
                        for j in range(s):
                            total += K[j, i] * A[s, j]
                        stage[i] = y[i] + total * h
                    t_stage = t + C[s] * h
                else:
                    for i in range(n):
                        total = 0.0
                        for j in range(6):
                            total += K[j, i] * B[j]
                        y_new[i] = y[i] + h * total
                        stage[i] = y_new[i]
                    t_stage = t + h
                if s < 6:
                    _derivative(t_stage, stage, params, work)
                    for i in range(n):
                        K[s, i] = work[i]
                else:
                    fsal_point = _step_point(t_stage, stage, params)
                    t_fsal = t_stage
                    K[6, 0], K[6, 1], K[6, 2] = stage[3], stage[4], stage[5]
                    K[6, 3], K[6, 4], K[6, 5] = fsal_point.ax, fsal_point.ay, fsal_point.az
                    if attitude:
                        K[6, 6], K[6, 7], K[6, 8] = fsal_point.dbx, fsal_point.dby, fsal_point.dbz
                        K[6, 9], K[6, 10], K[6, 11] = fsal_point.dwx, fsal_point.dwy, fsal_point.dwz
            nfev += 6
            error = 0.0
            for i in range(n):
                total = 0.0
                for j in range(7):
                    total += K[j, i] * E[j]
                scale = atol + max(abs(y[i]), abs(y_new[i])) * rtol
                ratio = total * h / scale
                error += ratio * ratio
            error_norm = math.sqrt(error) / math.sqrt(float(n))
            if error_norm < 1:
                if error_norm == 0:
                    factor = MAX_FACTOR
                else:
                    factor = min(MAX_FACTOR, SAFETY * error_norm**ERROR_EXPONENT)
                if rejected:
                    factor = min(1.0, factor)
                h_abs *= factor
                accepted = True
            else:
                h_abs *= max(MIN_FACTOR, SAFETY * error_norm**ERROR_EXPONENT)
                rejected = True
        if status != OK:
            break
        steps += 1
        if steps > step_budget:
            status = STEP_LIMIT
            break
        t_old = t
        for i in range(n):
            for j in range(4):
                total = 0.0
                for m in range(7):
                    total += K[m, i] * P[m, j]
                Q[i, j] = total
        # events, as solve_ivp's find_active_events and handle_events
        t_stop = t_new
        root_kind = -1
        for e in range(n_events):
            g_new = event_value(kinds[e], y_new, constants)
            direction = DIRECTION[kinds[e]]
            up = g[e] <= 0 and g_new >= 0
            down = g[e] >= 0 and g_new <= 0
            if (up and direction > 0) or (down and direction < 0):
                dense_value(t_old, t_old, h, y, Q, work)
                f_old = event_value(kinds[e], work, constants)
                dense_value(t_new, t_old, h, y, Q, work)
                f_new = event_value(kinds[e], work, constants)
                root = brent(t_old, t_new, f_old, f_new, 4 * EPS, 4 * EPS, 100,
                              Root(False, kinds[e], constants, t_old, h, y, Q, work, params.curves,
                                    -1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0))  # fmt: skip
                if terminal[e]:
                    if root_kind < 0 or root < t_stop:
                        t_stop, root_kind = root, kinds[e]
                elif watched != watched:
                    watched = root  # a non-terminal event: its first root is reported
            g[e] = g_new
        if root_kind >= 0:
            dense_value(t_stop, t_old, h, y, Q, y_new)
            fired = root_kind
        # output points: refine - 1 inside the step from the dense output, then its end (the
        # FSAL stage's point, where that stage was at the same time and state); one call site
        # of the force law, which the kernel inlines (see kernel._physics)
        for i in range(1, refine + 1):
            if i < refine:
                t_out = t_old + (t_stop - t_old) * (i / refine)
                dense_value(t_out, t_old, h, y, Q, work)
            else:
                t_out = t_stop
                for j in range(n):
                    work[j] = y_new[j]
            if i == refine and root_kind < 0 and t_out == t_fsal:
                point = fsal_point
            else:
                point = _step_point(t_out, work, params)
            if i == refine and fired >= 0:
                settle(fired, work, constants)  # after its point, as the reference engine
                for j in range(n):
                    y_new[j] = work[j]
            _point_row(k, t_out, work, point, record, out)
        t = t_stop
        for i in range(n):
            y[i] = y_new[i]
            f[i] = K[6, i]
        if fired >= 0 or t >= t_end:
            break
    result = record.segments[k]
    result["steps"] += steps
    result["nfev"] += nfev
    return t, fired, status, watched, point
