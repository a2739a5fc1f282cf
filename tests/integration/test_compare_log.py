"""`rtraj compare RESULTS LOG` (issue 25): a flight against the log of the altimeter it carried.

- A flight against its own trajectory written as a plain CSV log (t, z, vz from liftoff, each
  number written with repr, which reads back to the same float) gives zero: every scalar's d
  and error, every varsigma of every phase. The CSV's digits are exact, so the tolerance is
  1e-12 (rounding in the shifts to liftoff), not the digits'.
- Against a spent stage's own trajectory (--body 1), the same.
- The Bella Lui log: tests/validation/real_flights/test_bella_lui_log.py.
- Bad input: one line, exit 2.
"""

from __future__ import annotations

import json

import numpy as np
import pyarrow.parquet as pq
import pytest

from rtraj_cli.analysis.comparison_file import COMPARISON_FILE
from rtraj_cli.io.references import reference_format
from rtraj_cli.io.results import read_results
from tests.conftest import CONFIGS, ROOT, SPACEPORT, invoke

ZERO = 1e-12
LOGS = ROOT / "tests" / "data" / "logs"


def write_log(results_dir, path, body: int = 0) -> tuple[float, float]:
    """Write a body's flight as a plain CSV log from its liftoff; return rtraj's liftoff time
    [s] and its altitude then [m] (the log's zero, as an altimeter zeroes on the pad).

    Liftoff: the last output point before the altitude first rises above its first value (the
    vehicle waits on the rail until its thrust exceeds its weight); a spent stage's log is the
    stack's rows before its separation, then its own."""
    stored = read_results(results_dir)
    vehicle = stored.for_body(0).trajectory
    t, z, vz = (np.asarray(vehicle[c], dtype=float) for c in ("t", "z", "vz"))
    if body:
        own = stored.for_body(body).trajectory
        before = t < own["t"][0]
        t, z, vz = (np.concatenate((a[before], own[c])) for a, c in ((t, "t"), (z, "z"), (vz, "vz")))
    last = np.r_[np.diff(t) != 0, True]  # a repeated time (a sequence boundary): its last row
    t, z, vz = t[last], z[last], vz[last]
    start = int(np.flatnonzero(z > z[0])[0]) - 1
    lines = ["time_s,altitude_m,vertical_speed_m_s"]
    lines += [f"{float(ti - t[start])!r},{float(zi)!r},{float(vi)!r}" for ti, zi, vi in zip(t[start:], z[start:], vz[start:])]
    path.write_text("\n".join(lines) + "\n")
    return float(t[start]), float(z[start])


@pytest.fixture(scope="module")
def one_stage(tmp_path_factory):
    out = tmp_path_factory.mktemp("one_stage")
    result = invoke("run", CONFIGS / "one_stage.toml", "-o", out, "-q")
    assert result.exit_code == 0, result.output
    return out


@pytest.fixture(scope="module")
def spaceport(tmp_path_factory):
    out = tmp_path_factory.mktemp("spaceport")
    result = invoke("run", SPACEPORT, "-o", out, "-q")
    assert result.exit_code == 0, result.output
    return out


def assert_all_zero(doc):
    assert doc["scalars"], "no scalar compared"
    for name, row in doc["scalars"].items():
        assert abs(row["d"]) < ZERO and abs(row["error"]) < ZERO, (name, row)
    for phase, entry in doc["phases"].items():
        for name, value in entry["varsigma"].items():
            assert value < ZERO, (phase, name, value)
    assert set(doc["phases"]) == {"flight", "ascent", "descent"}


def test_a_flight_against_itself_as_a_plain_csv_log_gives_zero(one_stage, tmp_path):
    log = tmp_path / "self.csv"
    liftoff, _ = write_log(one_stage, log)
    assert reference_format(log) == ("log", "csv")  # detected by the plain CSV reader's signature
    result = invoke("compare", one_stage, log, "--json", "-o", tmp_path / "out")
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert_all_zero(doc)
    assert set(doc["varsigma"]) == {"z", "vz"}  # what the log measures
    assert {"apogee_m", "apogee_time_s", "burnout_time_stage1_s", "max_vertical_speed_m_s",
            "drogue_descent_rate_m_s", "main_descent_rate_m_s"} <= set(doc["scalars"])  # fmt: skip
    assert doc["liftoff_s"] == pytest.approx(liftoff, abs=0.0)
    table = pq.read_table(tmp_path / "out" / COMPARISON_FILE)
    assert np.max(np.abs(table.column("z_delta").to_numpy())) < ZERO
    assert (tmp_path / "out" / "compare_overlay.png").read_bytes()[:4] == b"\x89PNG"


def test_the_summary_apogee_is_the_logs_highest_sample(one_stage, tmp_path):
    """Not zero by construction: rtraj's apogee is summary.json's, the log's its highest row
    (above the pad: this vehicle's mass centre starts above the site)."""
    log = tmp_path / "self.csv"
    _, pad = write_log(one_stage, log)
    assert pad > 0.5
    result = invoke("compare", one_stage, log, "--json", "-o", tmp_path / "out")
    summary = json.loads((one_stage / "summary.json").read_text())
    row = json.loads(result.stdout)["scalars"]["apogee_m"]
    assert row["reference"] == pytest.approx(summary["apogee_m"] - pad, rel=1e-12)
    assert row["rtraj"] == pytest.approx(summary["apogee_m"] - pad, rel=1e-12)


def test_a_log_shifted_in_altitude_shows_the_shift(one_stage, tmp_path):
    log = tmp_path / "self.csv"
    write_log(one_stage, log)
    lines = log.read_text().splitlines()
    rows = [line.split(",") for line in lines[1:]]
    raised = [f"{t},{float(z) * 1.05!r},{v}" for t, z, v in rows]  # a log reading 5 % high
    log.write_text("\n".join([lines[0], *raised]) + "\n")
    result = invoke("compare", one_stage, log, "--json", "-o", tmp_path / "out")
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert doc["scalars"]["apogee_m"]["error"] == pytest.approx(1 / 1.05 - 1, rel=1e-9)
    assert doc["phases"]["ascent"]["varsigma"]["z"] > 1e-3


def test_a_spent_stage_against_its_own_log(spaceport, tmp_path):
    log = tmp_path / "booster.csv"
    _, pad = write_log(spaceport, log, body=1)
    result = invoke("compare", spaceport, log, "--body", 1, "--json", "-o", tmp_path / "out")
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert doc["body"] == 1
    assert_all_zero(doc)
    booster = json.loads((spaceport / "summary.json").read_text())["bodies"][0]
    assert doc["scalars"]["apogee_m"]["rtraj"] == pytest.approx(booster["apogee_m"] - pad, rel=1e-12)
    # the vehicle against the booster's log differs
    result = invoke("compare", spaceport, log, "--json", "-o", tmp_path / "out2")
    assert json.loads(result.stdout)["scalars"]["apogee_m"]["d"] > 0.5


def test_the_table_and_notes(one_stage, tmp_path):
    log = tmp_path / "self.csv"
    write_log(one_stage, log)
    result = invoke("compare", one_stage, log, "-o", tmp_path / "out")
    assert result.exit_code == 0, result.output
    for text in ("plain CSV", "apogee (above the pad)", "ascent", "descent", "aligned at liftoff"):
        assert text in result.stdout, text


@pytest.mark.parametrize("name", ["rrc3_juno3_metres.csv", "altos_telemetrum_prometheus_cut.csv",
                                  "eggtimer_fixture.csv", "stratologger_fixture.txt"])  # fmt: skip
def test_every_shipped_log_is_detected_as_a_log_and_compared(one_stage, tmp_path, name):
    """Not the same flight: the command reads it, aligns it and reports what it measures."""
    result = invoke("compare", one_stage, LOGS / name, "--json", "-o", tmp_path / "out")
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert "z" in doc["varsigma"] and "apogee_m" in doc["scalars"]


def test_the_simulation_exports_are_still_detected_as_such():
    data = ROOT / "tests" / "data" / "references"
    for name, fmt in (("rasaero_two_stage.csv", "rasaero"), ("rocketpy_flight.csv", "rocketpy"),
                      ("openrocket_export_comma.csv", "openrocket")):  # fmt: skip
        assert reference_format(data / name) == ("solution", fmt)


def test_bad_input_exits_2_with_one_line(one_stage, spaceport, tmp_path):
    pad = tmp_path / "pad.csv"  # on the pad the whole time: no liftoff to align at
    pad.write_text("time_s,altitude_m\n" + "".join(f"{t},{0.1 * (t % 2)}\n" for t in range(1, 30)))
    log = tmp_path / "self.csv"
    write_log(one_stage, log)
    cases = [
        ((one_stage, pad), "no liftoff"),
        ((one_stage, log, "--body", 1), "--body 1"),
        ((spaceport, log, "--body", 2), "--body 2"),
        ((one_stage, log, "--format", "stratologgr"), "--format 'stratologgr'"),
        ((one_stage, log, "--units", "yd"), "--units"),
        ((one_stage, ROOT / "tests" / "data" / "references" / "rocketpy_flight.csv", "--body", 1), "--body"),
    ]
    for args, pattern in cases:
        result = invoke("compare", *args, "-o", tmp_path / "out")
        assert result.exit_code == 2, (args, result.output)
        assert pattern in result.stderr and len(result.stderr.strip().splitlines()) == 1, result.stderr
        assert "Traceback" not in result.output
