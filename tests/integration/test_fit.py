"""`rtraj fit` (issue 25): calibration of a configuration's keys to a flight log.

Each log here is made from an rtraj flight with known values of the keys (a drag scale of
1.1, a thrust scale of 0.95, a main canopy's drag area 1.1 times the configured one): its
vehicle's height above the pad against time, from launch to touchdown, written as a plain
CSV log (`time_s,altitude_m`) at the flight's own output points (thinned to 20 ms apart, as
an altimeter samples) with Gaussian noise of NOISE_M from a fixed seed. The pad's row (time
0) carries no noise: it is the zero the altitudes are measured from, and the reader
subtracts its altitude from every row (a noisy zero would shift the whole log).

The fit is then asked for the known values from the configured ones. Where the residuals
are the log's noise, least squares is unbiased and its standard errors are sigma (J^T J)^-1/2:
the tests check the values within 2 standard errors and, independently of the command's
own code, the errors against (J^T J)^-1 from a Jacobian made here by finite differences of
two flights at the known values, with the known noise (within 15 %: the fit estimates sigma
from its residuals, m of some 300 rows, and takes J at its solution).
"""

from __future__ import annotations

import json
import tomllib

import numpy as np
import pytest
from scipy.interpolate import CubicHermiteSpline

from rtraj_cli.flight.simulate import simulate
from rtraj_cli.io.model_inputs import load_model
from rtraj_cli.vehicle.config_files import load_config
from tests.conftest import CONFIGS, invoke, one_stage_raw, write_config

MINIMAL = CONFIGS / "minimal.toml"  # a point mass on the example M motor: 50 ms a reference flight
NOISE_M = 1.0  # [m] the log's noise (one standard deviation)
SEED = 25
MIN_INTERVAL_S = 0.02  # [s] the log's rows at least this far apart


def vehicle_curve(config, overrides, solver="compiled"):
    """Return the vehicle's times [s], height above the pad [m] and vertical speed of a flight."""
    flown = simulate(load_model(load_config(config, overrides)), solver)
    vehicle = flown.trajectory["body"] == 0
    t, z, vz = (np.asarray(flown.trajectory[name][vehicle]) for name in ("t", "z", "vz"))
    keep = np.append(np.diff(t) > 0.0, True)
    return t[keep], z[keep] - z[0], vz[keep], flown


def write_log(path, config, overrides, solver="compiled"):
    """Write the flight's log (module docstring); return its times and the flight."""
    t, height, _, flown = vehicle_curve(config, overrides, solver)
    rows, last = [], -1.0
    for i, when in enumerate(t):
        if i == 0 or when - last >= MIN_INTERVAL_S:
            rows.append(i)
            last = when
    t, height = t[rows], height[rows]
    noisy = height + np.random.default_rng(SEED).normal(0.0, NOISE_M, len(t))
    noisy[0] = 0.0
    path.write_text("time_s,altitude_m\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(t, noisy)))
    return t, flown


def expected_covariance(config, truth: dict[str, float], times) -> np.ndarray:
    """Return sigma^2 (J^T J)^-1 of the keys at their known values over the ascent rows, J by
    one-sided differences of 1e-4 of each value (flights made here, not by the fit)."""
    base = [f"{key}={value!r}" for key, value in truth.items()]
    t, height, vz, _ = vehicle_curve(config, base)
    rows = times
    columns = []
    for key, value in truth.items():
        step = 1e-4 * value
        moved = [item for item in base if not item.startswith(f"{key}=")] + [f"{key}={value + step!r}"]
        t2, height2, vz2, _ = vehicle_curve(config, moved)
        here = CubicHermiteSpline(t, height, vz)(rows)
        there = CubicHermiteSpline(t2, height2, vz2)(rows)
        columns.append((there - here) / step)
    jacobian = np.column_stack(columns)
    return NOISE_M**2 * np.linalg.inv(jacobian.T @ jacobian)


def fit_json(*args):
    result = invoke("fit", *args, "--json")
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


def one_line_error(result, status=2) -> str:
    lines = result.output.strip().splitlines()
    assert result.exit_code == status and len(lines) == 1, result.output
    assert lines[0].startswith("rtraj: error: ") and "Traceback" not in result.output
    return lines[0]


@pytest.fixture(scope="module")
def drag_log(tmp_path_factory):
    """The minimal configuration's flight with stage1.drag_scale = 1.1, as a log."""
    path = tmp_path_factory.mktemp("fit") / "drag_1.1.csv"
    times, flown = write_log(path, MINIMAL, ["stage1.drag_scale=1.1"])
    return path, times[times <= flown.summary["apogee_time_s"]]


@pytest.mark.parametrize("solver", ["compiled", "reference"])
def test_fit_recovers_a_known_drag_scale_within_its_standard_error(drag_log, solver):
    path, ascent = drag_log
    found = fit_json(MINIMAL, path, "--vary", "stage1.drag_scale", "--solver", solver)
    (key,) = found["keys"]
    assert key["key"] == "stage1.drag_scale" and key["start"] == 1.0
    assert key["standard_error"] < 0.01
    assert abs(key["fitted"] - 1.1) <= 2.0 * key["standard_error"], key
    expected = np.sqrt(expected_covariance(MINIMAL, {"stage1.drag_scale": 1.1}, ascent)[0, 0])
    assert key["standard_error"] == pytest.approx(expected, rel=0.15)
    # at the solution the misfit is the log's noise; at the start it is the drag's 10 %
    assert 0.85 * NOISE_M < found["misfit_rms_m"]["after"] < 1.15 * NOISE_M
    assert found["misfit_rms_m"]["before"] > 20.0 * NOISE_M
    assert found["solver"] == solver and found["flights"] >= 3
    assert abs(found["apogee_m"]["after"] - found["apogee_m"]["log"]) < 2.0


def test_two_keys_fitted_together_recover_both_with_their_covariance(tmp_path):
    log = tmp_path / "drag_thrust.csv"
    truth = {"stage1.drag_scale": 1.1, "stage1.thrust_scale": 0.95}
    times, flown = write_log(log, MINIMAL, [f"{k}={v}" for k, v in truth.items()])
    found = fit_json(MINIMAL, log, "--vary", "stage1.drag_scale,stage1.thrust_scale")
    keys = {key["key"]: key for key in found["keys"]}
    for name, value in truth.items():
        assert abs(keys[name]["fitted"] - value) <= 2.0 * keys[name]["standard_error"], keys[name]
    covariance = np.array(found["covariance"])
    expected = expected_covariance(MINIMAL, truth, times[times <= flown.summary["apogee_time_s"]])
    spread = np.sqrt(np.outer(np.diag(expected), np.diag(expected)))
    assert np.all(np.abs(covariance - expected) <= 0.15 * spread), (covariance, expected)
    # more thrust and more drag fly the same ascent: the two are correlated, positively
    correlation = found["correlation"][0][1]
    assert 0.3 < correlation < 0.999
    assert correlation == pytest.approx(expected[0, 1] / np.sqrt(expected[0, 0] * expected[1, 1]), abs=0.05)


def canopy_config(tmp_path):
    """The one-stage rocket (a point mass) with its canopies given by their drag areas."""
    raw = one_stage_raw()
    raw["recovery"] = {"drogue_cd_area_m2": 0.32, "main_cd_area_m2": 2.3, "main_deploy_altitude_m": 300.0}
    return write_config(tmp_path, raw, "canopies.toml")


@pytest.mark.parametrize("solver", ["compiled", "reference"])
def test_a_canopy_drag_area_is_fitted_from_the_descent_under_it(tmp_path, solver):
    config = canopy_config(tmp_path)
    log = tmp_path / "main_2.53.csv"
    write_log(log, config, ["recovery.main_cd_area_m2=2.53"])
    found = fit_json(config, log, "--vary", "recovery.main_cd_area_m2", "--solver", solver)
    (key,) = found["keys"]
    assert abs(key["fitted"] - 2.53) <= 2.0 * key["standard_error"], key
    assert key["standard_error"] < 0.01 * 2.53
    parts = found["parts"]
    assert set(parts) == {"ascent", "main descent"}
    # the main's drag does not change the ascent; under the main the misfit falls to the noise
    assert parts["ascent"]["rms_after_m"] == pytest.approx(parts["ascent"]["rms_before_m"], abs=1e-9)
    assert parts["main descent"]["rms_before_m"] > 2.0 * NOISE_M
    assert parts["main descent"]["rms_after_m"] < 1.2 * NOISE_M
    assert parts["main descent"]["rows"] > 20


def test_the_fitted_configuration_is_written_and_never_over_the_configuration(tmp_path, drag_log):
    path, _ = drag_log
    out = tmp_path / "fitted.toml"
    found = fit_json(MINIMAL, path, "--vary", "stage1.drag_scale", "--write", out)
    written = tomllib.loads(out.read_text())
    assert written["stages"][0]["drag_scale"] == pytest.approx(found["keys"][0]["fitted"], rel=1e-12)
    assert "rtraj fit" in out.read_text().splitlines()[0]
    assert invoke("check", out).exit_code == 0
    before = out.read_text()
    message = one_line_error(invoke("fit", MINIMAL, path, "--vary", "stage1.drag_scale", "--write", out))
    assert "--force" in message and out.read_text() == before
    replaced = invoke("fit", MINIMAL, path, "--vary", "stage1.thrust_scale", "--write", out, "--force")
    assert replaced.exit_code == 0, replaced.output
    assert "thrust_scale" in out.read_text()
    config = write_config(tmp_path, tomllib.loads(MINIMAL.read_text().replace('"../motors/', f'"{CONFIGS.parent}/motors/')))
    original = config.read_text()
    message = one_line_error(invoke("fit", config, path, "--vary", "stage1.drag_scale", "--write", config, "--force"))
    assert "configuration" in message and config.read_text() == original


def test_the_table_names_the_keys_errors_and_misfits(drag_log):
    path, _ = drag_log
    result = invoke("fit", MINIMAL, path, "--vary", "stage1.drag_scale")
    assert result.exit_code == 0, result.output
    for words in ("Fitted keys", "stage1.drag_scale", "standard error", "Misfit", "ascent", "flights in"):
        assert words in result.output


@pytest.mark.parametrize(
    ("vary", "words"),
    [
        ("stage1.drag_scal", "unknown key (did you mean stage1.drag_scale?)"),
        ("stage1.thrust_curve", "not a numeric input"),
        ("solver.relative_tolerance", "not a numeric input"),
        ("", "give one or more numeric keys"),
        ("stage1.drag_scale,", "give one or more numeric keys"),
        ("stage1.drag_scale,stage1.drag_scale", "given twice"),
        ("stage2.drag_scale", "has 1 stage"),
        ("stage1.length_in", "use stage1.length_m"),
        ("recovery.main_lag_s", "timing is not fitted"),
        ("recovery.main_cd_area_m2", "no value of it to start from"),
    ],
)
def test_a_key_fit_cannot_vary_is_one_line_and_exit_2(drag_log, vary, words):
    path, _ = drag_log
    message = one_line_error(invoke("fit", MINIMAL, path, "--vary", vary))
    assert words in message and "--vary" in message


def test_a_log_with_no_ascent_the_flight_reaches_is_exit_2(tmp_path):
    late = tmp_path / "late.csv"  # an ascent 100 s after liftoff: the flight lands at some 63 s
    rows = [(0.0, 0.0)] + [(100.0 + k, 10.0 * k) for k in range(1, 60)] + [(160.0 + k, 590.0 - 10.0 * k) for k in range(50)]
    late.write_text("time_s,altitude_m\n" + "".join(f"{a},{b}\n" for a, b in rows))
    message = one_line_error(invoke("fit", MINIMAL, late, "--vary", "stage1.drag_scale"))
    assert str(late) in message and "rows of ascent" in message
    falling = tmp_path / "falling.csv"  # a log that only falls after its liftoff (its time 0)
    rows = [(-5.0 + 0.5 * k, 5.0 * k) for k in range(10)] + [(0.5 * k, 50.0 - 2.0 * k) for k in range(25)]
    falling.write_text("time_s,altitude_m\n" + "".join(f"{a},{b}\n" for a, b in rows))
    message = one_line_error(invoke("fit", MINIMAL, falling, "--vary", "stage1.drag_scale"))
    assert "no ascent" in message


def test_a_canopy_the_log_does_not_show_is_exit_2(tmp_path, drag_log):
    path, _ = drag_log  # the minimal flight falls without a canopy: its log has no descent under one
    config = canopy_config(tmp_path)
    message = one_line_error(invoke("fit", config, path, "--vary", "recovery.main_cd_area_m2"))
    assert "main" in message


def test_a_fit_that_does_not_converge_or_cannot_determine_a_key_is_exit_1(drag_log):
    path, _ = drag_log
    message = one_line_error(invoke("fit", MINIMAL, path, "--vary", "stage1.drag_scale", "--max-flights", "2"), 1)
    assert "did not converge within 2 flights" in message
    # a vertical rail: its azimuth changes nothing the log measures
    message = one_line_error(invoke("fit", MINIMAL, path, "--vary", "initial_conditions.rail_azimuth_deg",
                                    "--set", "initial_conditions.rail_azimuth_deg=10"), 1)  # fmt: skip
    assert "does not change with initial_conditions.rail_azimuth_deg" in message


def test_bad_options_are_exit_2_before_any_flight(tmp_path, drag_log):
    path, _ = drag_log
    assert "--units" in one_line_error(invoke("fit", MINIMAL, path, "--vary", "stage1.drag_scale", "--units", "yd"))
    assert "--solver" in one_line_error(invoke("fit", MINIMAL, path, "--vary", "stage1.drag_scale", "--solver", "x"))
    assert "--vary" in one_line_error(invoke("fit", MINIMAL, path))
    assert "--max-flights" in one_line_error(invoke("fit", MINIMAL, path, "--vary", "stage1.drag_scale",
                                                    "--max-flights", "1"))  # fmt: skip
    assert "--write" in one_line_error(invoke("fit", MINIMAL, path, "--vary", "stage1.drag_scale", "--write", tmp_path))
    assert "--write" in one_line_error(invoke("fit", MINIMAL, path, "--vary", "stage1.drag_scale", "--write", path))
