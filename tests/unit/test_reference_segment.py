"""The reference engine's own stepping loop against scipy's solve_ivp, which it replaces.

`scipy_engine.solve_segment` steps scipy's solvers as ``solve_ivp(dense_output=True,
events=...)`` does; the reference is solve_ivp itself, on a problem with a terminal and a
non-terminal event, for every method rtraj offers. The tolerance is none: the step times,
the end states, the event times and the dense-output states must be solve_ivp's to the bit.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from rtraj_cli.flight import scipy_engine
from rtraj_cli.vehicle.sections import SOLVER_METHODS


def projectile(t, s):
    # a point mass under gravity and quadratic drag: x, z, vx, vz
    speed = (s[2] ** 2 + s[3] ** 2) ** 0.5
    return [s[2], s[3], -0.01 * speed * s[2], -9.81 - 0.01 * speed * s[3]]


class Event:
    def __init__(self, function, terminal, direction):
        self.function, self.terminal, self.direction = function, terminal, direction

    def __call__(self, t, s):
        return self.function(t, s)


def events():
    apex = Event(lambda t, s: s[3], False, -1.0)  # the vertical speed falls through zero
    ground = Event(lambda t, s: s[1], True, -1.0)  # the altitude falls through zero
    return [apex, ground]


@pytest.mark.parametrize("method", SOLVER_METHODS)
def test_solve_segment_is_solve_ivp_to_the_bit(method):
    y0 = np.array([0.0, 0.0, 30.0, 60.0])
    expected = solve_ivp(projectile, (0.0, 100.0), y0, method=method, rtol=1e-8, atol=1e-6,
                         max_step=np.inf, events=events(), dense_output=True)  # fmt: skip
    got = scipy_engine.solve_segment(projectile, 0.0, 100.0, y0, method, 1e-8, 1e-6, np.inf, events(), 10**6)
    assert expected.status == got.status == 1  # ended by the ground event
    np.testing.assert_array_equal(got.t, expected.t)
    np.testing.assert_array_equal(got.y_first, expected.y[:, 0])
    np.testing.assert_array_equal(got.y_last, expected.y[:, -1])
    for ours, theirs in zip(got.t_events, expected.t_events, strict=True):
        np.testing.assert_array_equal(ours, theirs)
    assert len(got.t_events[0]) == 1 and len(got.t_events[1]) == 1
    # the step times and three points inside each step, as the output points are taken
    times = scipy_engine._output_times(got, 4)
    np.testing.assert_array_equal(got.states(times), expected.sol(times).T)
    assert (got.nfev, got.njev, got.nlu) == (expected.nfev, expected.njev, expected.nlu)


def test_solve_segment_reaches_the_end_time_without_an_event():
    y0 = np.array([0.0, 0.0, 30.0, 60.0])
    expected = solve_ivp(projectile, (0.0, 2.0), y0, method="LSODA", dense_output=True, events=events())
    got = scipy_engine.solve_segment(projectile, 0.0, 2.0, y0, "LSODA", 1e-3, 1e-6, np.inf, events(), 10**6)
    assert expected.status == got.status == 0
    np.testing.assert_array_equal(got.t, expected.t)
    np.testing.assert_array_equal(got.y_last, expected.y[:, -1])
    assert got.t[-1] == 2.0


def test_solve_segment_stops_past_its_step_budget():
    y0 = np.array([0.0, 0.0, 30.0, 60.0])
    steps = len(solve_ivp(projectile, (0.0, 100.0), y0, method="LSODA", events=events()).t) - 1
    scipy_engine.solve_segment(projectile, 0.0, 100.0, y0, "LSODA", 1e-3, 1e-6, np.inf, events(), steps)
    with pytest.raises(scipy_engine._StepLimit):
        scipy_engine.solve_segment(projectile, 0.0, 100.0, y0, "LSODA", 1e-3, 1e-6, np.inf, events(), steps - 1)
