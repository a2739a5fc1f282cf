"""The compiled engine: the chain driver, the Dormand-Prince integrator and the force law in numba.

Nothing is rewritten here. The chain driver (`rtraj_cli.flight.driver`), the integrator
(`rtraj_cli.flight.dopri`), the force law (`rtraj_cli.physics.forces`), the atmosphere,
gravity and parachute functions are compiled as they are, with the few names they call
that numba cannot compile (``bisect_right``, Pchip objects, the stochastic generator)
bound to compiled equivalents that read the same numbers as arrays.

numba is optional (``pip install 'rtraj[fast]'``). Compiled code is cached on disk
(``cache=True``): the first use after installation compiles (about 20-30 s, announced on
stderr), later runs load it. `rtraj_cli.flight.compile_cache` keeps the cache consistent
with every source it was compiled from.
"""

from __future__ import annotations

import math
import sys
import time
import types
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from rtraj_cli import interrupts, limits
from rtraj_cli.errors import InputError
from rtraj_cli.flight import chunk, compile_cache, compiled_engine, dopri, driver, events, record
from rtraj_cli.flight.characteristics import FlightResults, columns_from_points
from rtraj_cli.flight.compiled_engine import (
    RECORD_COLUMNS,
    ROW_STATE,
    STATE_OVERFLOW,
    STATE_POINTS,
    KernelOutput,
    new_output,
)
from rtraj_cli.flight.events import STEP_FAILED
from rtraj_cli.flight.kernel_inputs import compiled_inputs, curve_set, factor_table  # noqa: F401 - re-exported
from rtraj_cli.flight.plan import Plan, build_plan
from rtraj_cli.flight.record import FlightRecord, new_record
from rtraj_cli.flight.results import results_of
from rtraj_cli.flight.summary import check_outcome
from rtraj_cli.physics import atmosphere, attitude, forces, gravity, lookups, parachutes, weather
from rtraj_cli.physics import terrain as terrain_model
from rtraj_cli.physics.forces import PointState
from rtraj_cli.vehicle.model import FlightModel

try:
    import numba
except ImportError:  # pragma: no cover - exercised only without the optional dependency
    numba = None

NUMBA_MISSING = "solver 'compiled' needs numba: pip install 'rtraj[fast]'"
METHOD = "DOPRI5 (compiled)"
STEP_FAILED_MESSAGE = "required step size is less than spacing between numbers"

# Every module the kernel compiles code from (see rtraj_cli.flight.compile_cache).
_COMPILED_MODULES = (atmosphere, attitude, forces, gravity, lookups, parachutes, terrain_model, weather, limits, events,
                     record, driver, dopri, compiled_engine, chunk, sys.modules[__name__])  # fmt: skip
ENGINE_MODULES = (dopri, compiled_engine)  # the compiled engine's plain-Python sources
_KERNEL_INDEX = "driver.fly_plan-*.nbi"

_FLY = None  # the compiled chain driver, once built (a state of 6: the point mass)
_FLIERS: dict = {}  # the compiled chain drivers by state size, each built when first needed
_CHUNKS: dict = {}  # the compiled loops of a campaign's chunk by state size
_POINT_BINDINGS: dict = {}  # what the force law calls, compiled (see _physics)
_ENGINE: dict = {}  # the compiled engine's functions by name, once built
_PHYSICS: dict = {}  # the compiled physics they call


def _require_numba() -> None:
    if numba is None:
        raise InputError(NUMBA_MISSING)


# Every kernel function divides as IEEE does (numba's "numpy" error model): inf or NaN for a
# division by zero, rather than Python's ZeroDivisionError, which costs a test before every
# division (4.5 % of a flight). A flight's numbers are the same; a division by zero, which
# the force law's guards leave to broken inputs, makes the state NaN and fails the step.
ERROR_MODEL = "numpy"


def _compile(func, cache=True, inline=False, **bindings):
    """Return func compiled by numba, its global names in `bindings` rebound first.

    The compiled code is the function's own code object: the physics stays written once.
    Rebound copies other than the kernel's own must not share its disk cache (cache=False).
    With inline, numba inlines the function's IR at every call site instead of calling it.
    """
    if bindings:
        func = _rebound(func, {**func.__globals__, **bindings})
    option = "always" if inline else "never"
    return numba.njit(cache=cache, nogil=True, inline=option, error_model=ERROR_MODEL)(func)


def _rebound(func, namespace: dict):
    copy = types.FunctionType(func.__code__, namespace, func.__name__, func.__defaults__, func.__closure__)
    copy.__qualname__ = func.__qualname__
    copy.__module__ = func.__module__
    return copy


def _compile_all(modules, names: Iterable[str], cache=True, inline=(), uncounted=(), suffix="", **bindings) -> dict:
    """Return one namespace of `modules` in which `names` are compiled and call each other compiled.

    inline : the names among them that numba inlines at their call sites; uncounted : the
    names compiled without numba's reference counting (functions that allocate nothing and
    return no array: the arrays they see belong to their callers); suffix : added to each
    copy's qualified name, so that copies compiled with other bindings cache apart.
    """
    namespace = {}
    for module in modules:
        namespace.update(vars(module))
    namespace.update(bindings)
    originals = dict(namespace)
    for name in names:
        option = "always" if name in inline else "never"
        compiled = numba.njit(cache=cache, nogil=True, inline=option, _nrt=name not in uncounted,
                              error_model=ERROR_MODEL)  # fmt: skip
        copy = _rebound(originals[name], namespace)
        copy.__qualname__ += suffix
        namespace[name] = compiled(copy)
    return namespace


# --------------------------------------------------------------------------------------
# Compiled stand-ins for the physics' Python-only calls. Plain Python here; `_build`
# compiles them, so that importing this module never needs numba.


def _scan_right(values, x):
    # bisect_right on a short sorted table, x not NaN (the atmosphere's layers: _air checks
    # the altitude first): the same index, the first whose value exceeds x, found from the
    # bottom, where a flight spends its time, with predictable branches
    i = 0
    while i < len(values) and values[i] <= x:
        i += 1
    return i


def _air(altitude_msl, radius, temperature_offset):
    # air_properties with its range checks turned into NaN (the solver then fails the step).
    nan = math.nan
    if not atmosphere.MIN_ALTITUDE <= altitude_msl <= atmosphere.MAX_ALTITUDE:
        return atmosphere.AirProperties(nan, nan, nan, nan, nan, nan)
    model_temperature, pressure, model_density = _model_state(altitude_msl, radius)
    temperature = model_temperature + temperature_offset
    if not temperature > 0.0:
        return atmosphere.AirProperties(nan, nan, nan, nan, nan, nan)
    return _offset_air(model_temperature, pressure, model_density, temperature)


_model_state = _offset_air = None  # compiled by _build


# --------------------------------------------------------------------------------------
# The cache


def _cache_dirs() -> list[Path]:
    """Return the directories numba caches the kernel's functions in (see compile_cache)."""
    # rtraj_cli.limits holds numbers only: a source of the stamp, no cache of its own
    return compile_cache.cache_dirs(tuple(module for module in _COMPILED_MODULES if module is not limits))


def _drop_stale_cache() -> None:
    compile_cache.drop_stale(_COMPILED_MODULES, _cache_dirs())


def _cache_present(size: int = 6) -> bool:
    index = _KERNEL_INDEX if size == 6 else _KERNEL_INDEX.replace("fly_plan-", f"fly_plan_state{size}-")
    return compile_cache.cache_present(_COMPILED_MODULES, index, _cache_dirs())


# --------------------------------------------------------------------------------------
# Building


def _physics() -> dict:
    """Compile the force law and what it calls; return the bindings the engine needs."""
    global _model_state, _offset_air
    _model_state = _compile(
        atmosphere._model_state,
        bisect_right=_compile(_scan_right),
        geopotential_altitude=_compile(gravity.geopotential_altitude),
        _layer_state=_compile(atmosphere._layer_state),
        _high_altitude_temperature=_compile(atmosphere._high_altitude_temperature),
        _exp_quartic=_compile(atmosphere._exp_quartic),
    )
    # inlined, down to the force law: the right-hand side needs no viscosity (only the
    # output points' Reynolds number does), and inlined, the compiler drops its arithmetic
    viscosity = _compile(atmosphere.dynamic_viscosity, inline=True)
    sound = _compile(atmosphere.speed_of_sound, inline=True)
    _offset_air = _compile(atmosphere._offset_air, inline=True, dynamic_viscosity=viscosity, speed_of_sound=sound)
    lower = _compile(weather._lower)
    curves = ("interval", "pchip_value", "pchip_integral", "factor_value")
    # the impulse only where the propellant burns with the thrust: called, not inlined, so
    # that the force law's inlined copies stay small (each adds to the first compilation)
    curve_functions = _compile_all(ENGINE_MODULES, curves, inline=("interval", "pchip_value", "factor_value"))
    gravity_c = _compile(gravity.gravity)
    point_bindings = dict(
        # inlined: called with the weather's arrays, a call would reference-count each of
        # them at every evaluation (a calm flight took 1.9x as long)
        local_air=_compile(
            weather.local_air,
            inline=True,
            air_properties=_compile(_air, inline=True, _model_state=_model_state, _offset_air=_offset_air),
            _air=_compile(weather._air, inline=True, dynamic_viscosity=viscosity, speed_of_sound=sound),
            _lower=lower,
        ),
        wind_at=_compile(weather.wind_at, inline=True, _lower=lower),
        gravity=gravity_c,
        curve_value=curve_functions["pchip_value"],
        impulse_value=curve_functions["pchip_integral"],
        factor_at=curve_functions["factor_value"],
        # the force law's own helpers, inlined: the same operations as written in its body
        canopy_drag=_compile(forces.canopy_drag, inline=True, inflation=_compile(parachutes.inflation)),
        propellant_aboard=_compile(forces.propellant_aboard, inline=True,
                                   impulse_value=curve_functions["pchip_integral"]),
        wind_angle=_compile(forces.wind_angle, inline=True),
        # the attitude model's part of the force law: called, not inlined, so that the force
        # law's inlined copies stay small (each adds to the first compilation); only attitude
        # flights call it
        body_state=_compile(
            attitude.body_state,
            curve_value=curve_functions["pchip_value"],
            angle_of_attack=_compile(attitude.angle_of_attack, inline=True),
            attitude_rates=_compile(attitude.attitude_rates, inline=True),
        ),
    )
    _POINT_BINDINGS.update(point_bindings)
    point = _compile(forces.accelerations_and_forces, **point_bindings)
    # The right-hand side, with a copy of the force law of its own, is inlined into the
    # integrator, and so is the force law at the one call site of a step's output points.
    # Called across a function boundary, every evaluation increfs and decrefs each array of
    # the parameters (atomic operations, most of a flight's time); inlined, numba prunes
    # those pairs: a flight is about 2.5x faster. Only there: each inlined copy of the force
    # law adds about 3 s to the first compilation.
    inline_point = _compile(forces.accelerations_and_forces, cache=False, inline=True, **point_bindings)
    derivative = _compile(compiled_engine.derivative, inline=True, _point=inline_point)
    # where a segment starts (its first derivative, the initial step): called, for each
    # inlined copy of the force law adds about 3 s to the first compilation
    called_derivative = _compile(compiled_engine.derivative, _point=point)
    # the ground under a body (the touchdown event): called only where a terrain is given
    ground = _compile(events.ground_level, ground_height=_compile(terrain_model.ground_height,
                                                                 _cell=_compile(terrain_model._cell)))
    return dict(
        _point=point,
        _step_point=inline_point,
        _derivative=derivative,
        _called_derivative=called_derivative,
        pchip_value=curve_functions["pchip_value"],
        pchip_integral=curve_functions["pchip_integral"],
        factor_value=curve_functions["factor_value"],
        gravity=gravity_c,
        ground_level=ground,
        event_value=_compile(events.event_value, inline=True, ground_level=ground),
        settle=_compile(events.settle, inline=True, ground_level=ground),
        accumulate_point=_compile(record.accumulate_point, inline=True),
    )


ENGINE_FUNCTIONS = ("segment_parameters", "_point_row", "record_point", "rms_norm", "initial_step",
                    "dense_value", "root_value", "brent", "liftoff_time", "integrate", "fly_segment")  # fmt: skip
# Called at every output point: inlined, so that the arrays they pass are not reference
# counted at each call (see _physics)
INLINED = ("_point_row", "record_point", "dense_value")
# The step loop, with the force law inlined into it: compiled without reference counting,
# which took 40 % of a flight there (numba prunes few of the counts across its branches).
UNCOUNTED = ("integrate",)


def _build() -> None:
    """Compile (or load from the on-disk cache) every function of the kernel, once per process."""
    global _FLY
    if _FLY is not None:
        return
    _require_numba()
    _drop_stale_cache()
    physics = _physics()
    _PHYSICS.update(physics)
    _FLY = _engine(compiled_engine.DIMENSION)


def _engine(size: int):
    """Return the compiled chain driver for a state of `size` (6, or 12: the attitude model).

    Each size is a whole copy of the engine (its step loop's loops over the state unrolled),
    compiled or loaded from the cache when a flight first needs it; the force law is shared.
    """
    if size not in _FLIERS:
        suffix = "" if size == compiled_engine.DIMENSION else f"_state{size}"
        if suffix and not _cache_present(size):
            print(
                "rtraj: compiling the attitude model's flight kernel (numba), once per installation; "
                "this takes about a minute ...",
                file=sys.stderr,
                flush=True,
            )
        engine = _compile_all(ENGINE_MODULES, ENGINE_FUNCTIONS, inline=INLINED, uncounted=UNCOUNTED,
                              suffix=suffix, DIMENSION=size, **{**_PHYSICS, **_step_physics(size)})  # fmt: skip
        if not suffix:
            _ENGINE.update(engine)
        _FLIERS[size] = driver.bind(
            compile=lambda function: numba.njit(cache=True, nogil=True, error_model=ERROR_MODEL)(function),
            suffix=suffix,
            segment_parameters=engine["segment_parameters"],
            fly_segment=engine["fly_segment"],
            record_point=engine["record_point"],
            liftoff_time=engine["liftoff_time"],
            gravity=_PHYSICS["gravity"],
            ground_level=_PHYSICS["ground_level"],
        )
    return _FLIERS[size]


def _step_physics(size: int) -> dict:
    """Return the step loop's force law and right-hand side for a state of `size`.

    The point mass's are _physics' own, which call the attitude model's body_state (a call
    an attitude flight makes at every evaluation, reference counting the curves' arrays);
    the attitude model's copy inlines it, in the step loop of its own engine only, so that
    the point mass's compiles and runs as before.
    """
    if size == compiled_engine.DIMENSION:
        return {}
    bindings = dict(_POINT_BINDINGS)
    bindings["body_state"] = _compile(
        attitude.body_state, cache=False, inline=True, curve_value=bindings["curve_value"],
        angle_of_attack=_compile(attitude.angle_of_attack, inline=True),
        attitude_rates=_compile(attitude.attitude_rates, inline=True),
    )  # fmt: skip
    point = _compile(forces.accelerations_and_forces, cache=False, inline=True, **bindings)
    return {"_step_point": point, "_derivative": _compile(compiled_engine.derivative, inline=True, _point=point)}


def ensure_chunk_compiled(size: int = 6) -> None:
    """Compile the loop of a campaign's chunk (`rtraj_cli.flight.chunk`) for a state of
    `size`, or load it from the cache."""
    if size not in _CHUNKS:
        _build()
        _CHUNKS[size] = _compile_all(
            (chunk,), ("_constants", "_scaled_curves", "fly_chunk"), fly_plan=_engine(size),
            suffix="" if size == compiled_engine.DIMENSION else f"_state{size}",
            new_output=numba.njit(cache=True, nogil=True)(compiled_engine.new_output),
        )["fly_chunk"]  # fmt: skip
        interrupts.check()


def fly_chunk(inputs, *arguments) -> None:
    """Run `rtraj_cli.flight.chunk.fly_chunk` compiled (see there for the arguments)."""
    size = inputs.constants.state_size
    ensure_chunk_compiled(size)
    _CHUNKS[size](inputs, *arguments)


def integrator(derivative, point):
    """Return the engine's `fly_segment` compiled around another right-hand side.

    For testing the solver on closed-form problems: derivative(t, y, params, f) writes
    dy/dt into f; point(t, y, params) returns a PointState of the output point (its ax, ay,
    az and m enter the segment's figures). The state is positions then velocities, as the
    force law's: at a step's end (the FSAL stage) the engine takes dy/dt as (y[3:6],
    point.ax, point.ay, point.az), and the point as the output point. Both must be
    numba-compiled and allocate nothing (the step loop that calls them counts no references,
    see UNCOUNTED), and params must carry `curves` (a CurveSet: the event roots' search reads
    it). The returned function has `fly_segment`'s signature (rtraj_cli.flight.driver).
    """
    _build()
    names = ("initial_step", "_point_row", "record_point", "dense_value", "root_value", "brent", "integrate",
             "fly_segment")  # fmt: skip
    compiled = {name: function for name, function in _ENGINE.items() if name in ENGINE_FUNCTIONS and name not in names}
    bindings = {**_PHYSICS, **compiled, "_derivative": derivative, "_called_derivative": derivative,
                "_point": point, "_step_point": point, "literally": numba.literally}  # fmt: skip
    return _compile_all(ENGINE_MODULES, names, cache=False, inline=INLINED, uncounted=UNCOUNTED,
                        **bindings)["fly_segment"]  # fmt: skip


# --------------------------------------------------------------------------------------
# Flying


def ensure_compiled(announce: bool = True) -> float:
    """Compile the kernel (or load it from the cache); return the seconds taken.

    With announce, says on stderr what it is doing when that takes more than a moment.
    """
    if _FLY is not None:
        return 0.0
    _require_numba()
    started = time.perf_counter()
    if announce and not _cache_present():
        print(
            "rtraj: compiling the flight kernel (numba), once per installation; this takes "
            "about a minute ...",
            file=sys.stderr,
            flush=True,
        )
    _build()
    interrupts.check()  # one that llvmlite's cache callbacks swallowed (rtraj_cli.interrupts)
    return time.perf_counter() - started


def _fly(plan: Plan, rows: int) -> tuple[FlightRecord, KernelOutput]:
    """Fly a plan on the compiled engine; return its record and output (retried as needed)."""
    _build()
    inputs = compiled_inputs(plan)
    c = inputs.constants
    segment_count = len(inputs.segments)
    while True:
        flown = new_record(segment_count)
        out = new_output(rows, c.relative_tolerance, c.absolute_tolerance, c.max_step, c.refine)
        status = _engine(c.state_size)(inputs, flown, out)
        table, interval = inputs.factors
        factor_end = len(table) * interval
        if status == STEP_FAILED and c.stochastic and flown.outcome[0]["time"] >= 0.9 * factor_end:
            # the flight outran the drawn factors: draw more
            inputs = compiled_inputs(plan, 2.0 * factor_end)
            continue
        if rows and out.state[STATE_OVERFLOW]:
            rows = int(out.state[STATE_POINTS]) + 16
            continue
        return flown, out


def fly_compiled(model: FlightModel, plan: Plan | None = None, trajectory: bool = True) -> FlightResults:
    """Return the FlightResults of a model's flight on the compiled engine.

    The same files and columns as the reference engine; without trajectory, only the
    events and the summary (what a campaign keeps). Raises InputError without numba and
    FlightError for a flight that could not be flown.
    """
    ensure_compiled()
    plan = build_plan(model) if plan is None else plan
    flown, out = _fly(plan, 4096 if trajectory else 0)
    check_outcome(plan, flown, STEP_FAILED_MESSAGE)
    columns = None
    if trajectory:
        rows = out.rows[: int(out.state[STATE_POINTS])]
        values = {name: rows[:, i] for i, name in enumerate(RECORD_COLUMNS)}
        states = rows[:, ROW_STATE : ROW_STATE + 6].copy()
        diag = {name: values[name].copy() for name in PointState._fields}
        segment = values["seq"].astype(np.int64)  # the kernel writes the segment's index
        seq = plan.segments["number"][segment].astype(np.int8)
        body = plan.segments["body"][segment].astype(np.int8)
        columns = columns_from_points(values["t"].copy(), seq, body, states, diag)
    return results_of(plan, flown, model, METHOD, columns)
