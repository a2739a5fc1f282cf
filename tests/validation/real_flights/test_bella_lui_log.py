"""Bella Lui (EPFL Rocket Team, 2020-02-22) against its flight computer's log, by `rtraj compare`.

Source: tests/data/flights/bella_lui/ (SOURCE.md: RocketPy repository, MIT, commit d41dd11e):
the configuration bella_lui.toml and the log bella_lui_flight_data_filtered.csv, read by the
`epfl` log reader (io/flight_logs/epfl.py), whose first 573 rows are the flight.

The compare's apogee error is the one tests/validation/test_bella_lui.py computes, (rtraj's
summary apogee - the log's highest altitude) / the log's, to 1e-9: +0.64 % (461.9 m against
458.97 m) when this was written; RocketPy's own 6-DOF flight of the same vehicle gives
460.50 m (+0.33 %, RocketPy's acceptance test, tests/acceptance/test_bella_lui_rocket.py).
Tolerances: RocketPy's acceptance test's against this log, apogee 1.5 %, apogee time 2 %,
peak vertical speed 6 %; the descent rate under the single canopy, 10 % (the canopy's
Cd*S of the source against the log's Theil-Sen slope, 1 s after apogee to the last row).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from rtraj_cli.io.flight_logs import read_flight_log
from tests.conftest import ROOT, invoke

FLIGHT = ROOT / "tests" / "data" / "flights" / "bella_lui"
LOG = FLIGHT / "bella_lui_flight_data_filtered.csv"
LOG_ROWS = 573  # the flight's rows, as RocketPy's acceptance test and test_bella_lui.py take them
ROCKETPY_APOGEE_M = 460.50  # RocketPy's 6-DOF (tests/data/flights/bella_lui/SOURCE.md)


@pytest.fixture(scope="module")
def compared(tmp_path_factory):
    pytest.importorskip("numba")
    out = tmp_path_factory.mktemp("bella_lui")
    result = invoke("run", FLIGHT / "bella_lui.toml", "-o", out, "-q")
    assert result.exit_code == 0, result.output
    result = invoke("compare", out, LOG, "--json", "-o", out / "compare")
    assert result.exit_code == 0, result.output
    return out, json.loads(result.stdout)


def test_the_log_is_read_as_the_flight_573_rows():
    log = read_flight_log(LOG)
    assert log.format == "epfl" and len(log.time_s) == LOG_ROWS
    raw = np.loadtxt(LOG, skiprows=1, delimiter=",", usecols=(2, 3, 4))[:LOG_ROWS]
    assert np.array_equal(log.time_s, raw[:, 0]) and np.array_equal(log.altitude_m, raw[:, 1])


def test_the_apogee_error_is_the_validation_tests(compared):
    """(ours - log) / log as test_bella_lui.py computes it, from the same flight and log."""
    out, doc = compared
    summary = json.loads((out / "summary.json").read_text())
    z = np.loadtxt(LOG, skiprows=1, delimiter=",", usecols=(2, 3, 4))[:LOG_ROWS, 1]
    miss = (summary["apogee_m"] - z.max()) / z.max()
    apogee = doc["scalars"]["apogee_m"]
    print(f"apogee: rtraj {apogee['rtraj']:.2f} m, log {apogee['reference']:.2f} m, {apogee['error']:+.3%}; "
          f"RocketPy {ROCKETPY_APOGEE_M} m, {ROCKETPY_APOGEE_M / z.max() - 1:+.3%}")  # fmt: skip
    assert apogee["error"] == pytest.approx(miss, abs=1e-9)
    assert abs(apogee["error"]) <= 0.015


@pytest.mark.parametrize(
    "name, tolerance",
    [("apogee_time_s", 0.02), ("max_vertical_speed_m_s", 0.06), ("drogue_descent_rate_m_s", 0.10)],
)
def test_against_the_log(compared, name, tolerance):
    _, doc = compared
    row = doc["scalars"][name]
    print(f"{name}: rtraj {row['rtraj']:.3f}, log {row['reference']:.3f}, {row['error']:+.2%} "
          f"(tolerance {tolerance:.0%})")  # fmt: skip
    assert abs(row["error"]) <= tolerance


def test_the_altitude_follows_the_log_through_the_ascent(compared):
    """varsigma(t1; t1) of the altitude over the ascent, the seed's "sort of percentage": its
    function term alone is at most the largest delta; the derivatives of a filtered log's
    repeated samples (it writes each value twice) keep it from zero. Bounded at 0.5."""
    out, doc = compared
    assert doc["phases"]["ascent"]["varsigma"]["z"] < 0.5
    assert (out / "compare" / "compare_overlay.png").exists()
