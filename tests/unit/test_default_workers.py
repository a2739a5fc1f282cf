"""The default worker count of `rtraj montecarlo`: the cores, unless starting them cannot pay.

The rule (executors.default_workers): parallel when the time saved, N x flight time x
(1 - 1/cores), exceeds the pool's start-up. With the figures of docs/montecarlo.md (0.45 ms
a compiled flight on the batch path, 0.1 s a reference one; 0.05 s to start and stop forked
workers, 1.2 s spawned ones) the break-even on two cores is N = 222 compiled flights and
N = 1 reference flight forked, N = 5333 and N = 24 spawned.
"""

from __future__ import annotations

import pytest

from rtraj_cli.campaign import executors
from rtraj_cli.campaign.executors import FLIGHT_COST_S, default_workers


@pytest.mark.parametrize(
    ("solver", "samples", "expected"),
    [
        ("compiled", 50, 1),
        ("compiled", 1000, 2),  # measured (forked, batch path): 0.55 s in one process, 0.35 s on two
        ("compiled", 10_000, 2),  # measured (forked, batch path): 4.4 s in one process, 2.8 s on two
        ("reference", 1, 1),
        ("reference", 20, 2),
    ],
)
def test_two_cores_forked(solver, samples, expected, monkeypatch):
    monkeypatch.setattr(executors, "POOL_START_S", 0.05)  # forked workers (Linux)
    assert default_workers(solver, samples, cores=2) == expected


@pytest.mark.parametrize(
    ("solver", "samples", "expected"),
    [
        ("compiled", 1000, 1),  # spawned workers take about 1.2 s to start and stop
        ("compiled", 5300, 1),
        ("compiled", 5400, 2),
        ("compiled", 10_000, 2),
        ("reference", 20, 1),
        ("reference", 30, 2),
        ("reference", 1000, 2),  # measured: 1.7-1.95x faster on two
    ],
)
def test_two_cores_spawned(solver, samples, expected, monkeypatch):
    monkeypatch.setattr(executors, "POOL_START_S", 1.2)  # spawned workers (macOS, Windows)
    assert default_workers(solver, samples, cores=2) == expected


def test_the_start_up_is_that_of_the_start_method():
    assert executors.POOL_START_S == {"fork": 0.05, "spawn": 1.2}[executors.START_METHOD]


def test_the_break_even_follows_the_stated_costs():
    n = executors.POOL_START_S / (FLIGHT_COST_S["compiled"] * (1 - 1 / 2))  # 222 forked, 5333 spawned
    assert default_workers("compiled", int(n), cores=2) == 1
    assert default_workers("compiled", int(n) + 1, cores=2) == 2


def test_one_core_never_starts_a_pool():
    assert default_workers("reference", 1_000_000, cores=1) == 1
    assert default_workers("compiled", 1_000_000, cores=1) == 1


def test_more_cores_pay_sooner(monkeypatch):
    monkeypatch.setattr(executors, "POOL_START_S", 1.2)  # spawned
    assert default_workers("compiled", 4000, cores=2) == 1  # 4000 x 0.45 ms x 1/2 = 0.9 s saved
    assert default_workers("compiled", 4000, cores=8) == 8  # 4000 x 0.45 ms x 7/8 = 1.58 s saved
