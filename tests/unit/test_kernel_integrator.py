"""The compiled kernel's Dormand-Prince 5(4) integrator on closed-form problems.

As scipy's own tests of solve_ivp (scipy/integrate/_ivp/tests/test_ivp.py): errors are
scaled by the tolerances, ``|y - y_exact| / (atol + rtol |y|max)`` with |y|max each
component's amplitude (an oscillator's relative error near its zeros means nothing), and
must stay below a small multiple (global error accumulates over the steps; 20 here). The step
sequence is compared with scipy's RK45, whose controller the kernel reproduces. Events
are located against analytic roots.
"""

import math
from typing import NamedTuple

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from rtraj_cli.errors import InputError
from rtraj_cli.flight import events, kernel
from rtraj_cli.flight.compiled_engine import STATE_POINTS, CurveSet, new_output
from rtraj_cli.flight.events import EventConstants
from rtraj_cli.flight.record import new_record
from rtraj_cli.physics.forces import PointState
from rtraj_cli.physics.terrain import NO_TERRAIN
from rtraj_cli.vehicle.pchip import Pchip

numba = pytest.importorskip("numba", reason=kernel.NUMBA_MISSING)

OMEGA = 2.0  # [rad/s] of the oscillators
RATES = (0.5, 1.0)  # [1/s]; the second is the decay's


def _rhs(t, y, params, f):
    # y0 = cos wt, y2 = sin wt (oscillators, their rates y3, y5); y4 decays, y1 is its
    # integral. Positions then velocities, as the force law's state: the engine takes the
    # derivative at a step's end from the output point's accelerations (integrator's contract)
    w = params[0]
    f[0], f[3] = y[3], -w * w * y[0]
    f[2], f[5] = y[5], -w * w * y[2]
    f[1], f[4] = y[4], -params[2] * y[4]


def _exact(t):
    w = OMEGA
    return np.array(
        [
            math.cos(w * t),
            1.0 + 2.0 / RATES[1] * (1.0 - math.exp(-RATES[1] * t)),
            math.sin(w * t),
            -w * math.sin(w * t),
            2.0 * math.exp(-RATES[1] * t),
            w * math.cos(w * t),
        ]
    )


AMPLITUDE = np.array([1.0, 1.0 + 2.0 / RATES[1], 1.0, OMEGA, 2.0, OMEGA])


class _Parameters(NamedTuple):
    omega: float
    rate1: float
    rate2: float
    curves: CurveSet  # read by the event roots' search; unused here


_rhs_compiled = numba.njit(_rhs)  # params: (omega, rate1, rate2, ...), a tuple or _Parameters


@numba.njit
def _point(t, y, params):
    # the output point: the state's rates (those of _rhs) as accelerations, unit mass, the
    # rest zero; allocating nothing, as the engine's step loop requires (kernel.UNCOUNTED)
    w = params[0]
    z = 0.0
    return PointState(-w * w * y[0], -params[2] * y[4], -w * w * y[2], z, z, z, z, z, z, z, z, z, 1.0,
                      z, z, z, z, z, z, z, z, z, z, z, z, z, z, z, z,
                      z, z, z, z, z, z, z, z, z, z, z, z)  # fmt: skip (the attitude fields)


@pytest.fixture(scope="module")
def integrate():
    segment = kernel.integrator(_rhs_compiled, _point)
    params = _Parameters(OMEGA, *RATES, kernel.curve_set([Pchip([0.0, 1.0], [0.0, 1.0])]))

    def run(t_end, rtol, atol, kinds=(), terminal=(), level=0.0, refine=4):
        constants = EventConstants(0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, level, 0.0, 0.0, NO_TERRAIN)
        record = new_record(1)
        out = new_output(200000, rtol, atol, math.inf, refine)
        t, y, fired, status, watched, _ = segment(
            0, 0.0, _exact(0.0), t_end, params, np.array(kinds, dtype=np.int64),
            np.array(terminal, dtype=np.bool_), constants, record, out,
        )  # fmt: skip
        rows = out.rows[: int(out.state[STATE_POINTS])]
        return t, y, fired, status, watched, rows, record.segments[0]

    return run


def _scipy_rk45(t_end, rtol, atol):
    def f(t, y):
        out = np.empty(6)
        _rhs(t, y, (OMEGA, *RATES), out)
        return out

    return solve_ivp(f, (0.0, t_end), _exact(0.0), method="RK45", rtol=rtol, atol=atol)


@pytest.mark.parametrize("rtol", [1e-5, 1e-7, 1e-9, 1e-11])
def test_errors_scaled_by_the_tolerance(integrate, rtol):
    atol = rtol * 1e-2
    t, _, fired, status, _, rows, _ = integrate(10.0, rtol, atol)
    assert status == events.OK and fired < 0 and t == 10.0
    for row in rows:
        exact = _exact(row[0])
        scaled = np.abs(row[2:8] - exact) / (atol + rtol * AMPLITUDE)
        assert scaled.max() < 20.0, (row[0], scaled)


@pytest.mark.parametrize("rtol", [1e-6, 1e-9])
def test_step_sequence_is_scipys_rk45(integrate, rtol):
    atol = rtol * 1e-2
    _, y, _, _, _, _, segment = integrate(10.0, rtol, atol, refine=1)
    reference = _scipy_rk45(10.0, rtol, atol)
    assert int(segment["steps"]) == len(reference.t) - 1
    assert int(segment["nfev"]) == reference.nfev
    np.testing.assert_allclose(y, reference.y[:, -1], rtol=1e3 * rtol, atol=1e3 * atol)


def test_dense_output_points_are_accurate(integrate):
    rtol, atol = 1e-9, 1e-11
    _, _, _, _, _, rows, _ = integrate(3.0, rtol, atol, refine=7)
    assert len(rows) > 50
    for row in rows:
        exact = _exact(row[0])
        assert (np.abs(row[2:8] - exact) / (atol + rtol * AMPLITUDE)).max() < 20.0


def test_terminal_event_at_the_analytic_root(integrate):
    # Apogee kind: y5 = w cos wt falls through zero at t = pi / (2 w)
    t, y, fired, status, _, rows, _ = integrate(10.0, 1e-10, 1e-12, kinds=(events.APOGEE,), terminal=(True,))
    assert status == events.OK and fired == events.APOGEE
    assert t == pytest.approx(math.pi / (2 * OMEGA), abs=1e-9)
    assert y[5] == 0.0  # settled exactly, as events.settle
    assert rows[-1, 7] == 0.0  # and so is the recorded state
    assert rows[-1, 0] == t


def test_level_event_and_direction(integrate):
    # MainDeploy kind: y2 = sin wt falls through 0.5 at t = (pi - asin 0.5) / w; the rising
    # crossing at asin(0.5) / w is ignored (direction -1)
    t, y, fired, _, _, _, _ = integrate(10.0, 1e-10, 1e-12, kinds=(events.ALTITUDE,), terminal=(True,), level=0.5)
    assert fired == events.ALTITUDE
    assert t == pytest.approx((math.pi - math.asin(0.5)) / OMEGA, abs=1e-9)
    assert y[2] == 0.5


def test_earliest_terminal_event_wins(integrate):
    # Touchdown kind (y2 = sin wt through 0 falling, t = pi / w) listed first, apogee second
    t, _, fired, _, _, _, _ = integrate(
        10.0,
        1e-10,
        1e-12,
        kinds=(events.TOUCHDOWN, events.APOGEE),
        terminal=(True, True),
    )
    assert fired == events.APOGEE
    assert t == pytest.approx(math.pi / (2 * OMEGA), abs=1e-9)


def test_non_terminal_event_is_recorded_and_integration_goes_on(integrate):
    t, _, fired, _, watched, _, _ = integrate(2.0, 1e-10, 1e-12, kinds=(events.APOGEE,), terminal=(False,))
    assert fired < 0 and t == 2.0
    assert watched == pytest.approx(math.pi / (2 * OMEGA), abs=1e-9)


def test_without_numba_the_compiled_path_says_how_to_get_it(monkeypatch):
    monkeypatch.setattr(kernel, "numba", None)
    monkeypatch.setattr(kernel, "_FLY", None)
    with pytest.raises(InputError, match=r"pip install 'rtraj\[fast\]'"):
        kernel.fly_compiled(None)
