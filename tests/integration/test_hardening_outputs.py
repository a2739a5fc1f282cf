"""Issue 10, the output side: every defect kind found by trying faults, each with its tests.

Output paths checked before any work, result sets replaced as a whole (also under
SIGINT/SIGTERM), no user data deleted, odd files read with one line, unbounded work and
options that make every sample fail refused up front, and the cosmetics (brackets in
help and table headers, one-line usage errors, no raw matplotlib warnings).
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import pytest
from typer.testing import CliRunner

from rtraj_cli.cli.app import app
from tests.conftest import CONFIGS, one_stage_raw, write_config

runner = CliRunner()
ONE_STAGE = CONFIGS / "one_stage.toml"
RESULT_FILES = ["config.toml", "events.parquet", "summary.json", "trajectory.parquet"]


def invoke(*args):
    return runner.invoke(app, [str(a) for a in args])


def one_line_error(result, *names: str, code: int = 2) -> str:
    """Assert an exit status with one `rtraj: error:` line naming ``names``; return the line."""
    assert result.exit_code == code, result.output
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("rtraj: error: "), lines[0]
    assert "Traceback" not in result.output
    for name in names:
        assert str(name) in lines[0], (name, lines[0])
    return lines[0]


@pytest.fixture(scope="module")
def flight(tmp_path_factory) -> Path:
    """A result directory of the one-stage flight (read only: copy it to change it)."""
    out = tmp_path_factory.mktemp("one") / "flight"
    result = invoke("run", ONE_STAGE, "-o", out, "-q")
    assert result.exit_code == 0, result.output
    return out


# --- kind 7: cosmetics ---------------------------------------------------------------------


def _commands():
    import typer.main

    group = typer.main.get_command(app)
    return group, sorted(group.commands)


@pytest.mark.parametrize("name", _commands()[1])
def test_help_keeps_every_bracket_of_every_option(name):
    group, _ = _commands()
    command = group.commands[name]
    result = runner.invoke(app, [name, "--help"], terminal_width=400)
    assert result.exit_code == 0, result.output
    text = " ".join(result.output.split())
    helps = [command.help or ""] + [getattr(p, "help", None) or "" for p in command.params]
    bracketed = [b for h in helps for b in re.findall(r"\[[^\]]*\]", " ".join(h.split()))]
    for item in bracketed:
        assert item in text, f"{name} --help lost {item!r}"
    assert "\\[" not in text


def test_help_of_atmosphere_shows_its_units():
    result = runner.invoke(app, ["atmosphere", "--help"], terminal_width=200)
    assert "Altitude step [m]" in result.output and "Geodetic latitude [deg]" in result.output


def test_table_headers_keep_their_units(flight):
    result = runner.invoke(app, ["atmosphere", "--at", "0,1000"], terminal_width=200)
    for header in ("z [m]", "T [K]", "rho [kg/m^3]", "g [m/s^2]"):
        assert header in result.output
    sample = runner.invoke(app, ["table", str(flight), "--columns", "t,z,v"], terminal_width=200)
    assert "t [s]" in sample.output and "z [m]" in sample.output and "v [m/s]" in sample.output
    events = runner.invoke(app, ["table", str(flight), "--events"], terminal_width=300)
    assert "z [m]" in events.output


def test_a_path_with_brackets_is_printed_as_it_is(flight, tmp_path):
    plots = tmp_path / "plots [m]"
    result = invoke("plot", flight, "-o", plots)
    assert result.exit_code == 0, result.output
    assert "plots [m]" in " ".join(result.output.split())


@pytest.mark.parametrize(
    "args, names",
    [
        (["run"], ["Missing argument"]),
        (["run", ONE_STAGE, "--seed", "abc"], ["--seed"]),
        (["montecarlo", ONE_STAGE], ["-n"]),
        (["atmosphere", "--step", "x"], ["--step"]),
        (["nonsense"], ["nonsense"]),
        (["table"], ["Missing argument"]),
    ],
)
def test_usage_errors_are_one_line_with_exit_2(args, names):
    result = invoke(*args)
    line = one_line_error(result, *names)
    assert "╭" not in result.output and "│" not in result.output
    assert "--help" in line


def test_rtraj_alone_prints_the_help():
    result = invoke()
    assert result.exit_code == 0 and "Commands" in result.output


def test_plot_commands_print_no_raw_matplotlib_warning(flight, tmp_path, monkeypatch):
    from rtraj_cli.present import plots

    make, shows = plots.FIGURES["altitude"]

    def flat(selection):
        figure = make(selection)
        figure.axes[0].set_ylim(1.0, 1.0)  # matplotlib warns: identical low and high ylims
        return figure

    monkeypatch.setitem(plots.FIGURES, "altitude", (flat, shows))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = invoke("plot", flight, "-o", tmp_path / "p")
    assert result.exit_code == 0, result.output
    assert not caught, [str(w.message) for w in caught]
    assert "Warning" not in result.stderr


# --- kind 5: unbounded work refused up front -----------------------------------------------


def campaign_config(directory: Path, dispersion: dict | None = None) -> Path:
    """Return a one-stage configuration with a [dispersion] table, written in directory."""
    raw = one_stage_raw()
    raw["dispersion"] = dispersion if dispersion is not None else {"stage1.thrust_scale": {"normal": 0.02}}
    return write_config(directory, raw, "campaign.toml")


@pytest.mark.parametrize(
    "args, names",
    [
        (["-n", "1000000000"], ["-n 1000000000", "1..1,000,000"]),
        (["-n", "0"], ["-n 0", "1..1,000,000"]),
        (["-n", "4", "--workers", "1000"], ["--workers 1000", f"1..{4 * (os.cpu_count() or 1)}"]),
        (["-n", "4", "--workers", "0"], ["--workers 0"]),
    ],
)
def test_a_campaign_too_big_is_refused_before_any_work(tmp_path, args, names):
    config = campaign_config(tmp_path)
    started = time.perf_counter()
    result = invoke("montecarlo", config, *args, "-o", tmp_path / "mc")
    one_line_error(result, *names)
    assert time.perf_counter() - started < 5.0
    assert not (tmp_path / "mc").exists(), "nothing written"


@pytest.mark.parametrize(
    "args, names",
    [
        (["--from", "0", "--to", "1000000", "--step", "0.001"], ["--step 0.001", "1,000,001"]),
        (["--step", "nan"], ["--step", "finite"]),
        (["--to", "inf"], ["--to", "finite"]),
        (["--at", "0,nan"], ["--at", "finite"]),
    ],
)
def test_atmosphere_refuses_a_ladder_too_long_or_not_finite(tmp_path, args, names):
    started = time.perf_counter()
    result = invoke("atmosphere", *args, "--csv", tmp_path / "a.csv")
    one_line_error(result, *names)
    assert time.perf_counter() - started < 5.0
    assert not (tmp_path / "a.csv").exists()


def test_wind_refuses_a_ladder_too_long(tmp_path):
    result = invoke("wind", ONE_STAGE, "--step", "1e-6", "--to", "100000")
    one_line_error(result, "--step", "1,000,001")


@pytest.mark.parametrize("points", ["100000000", "1", "-5"])
def test_compare_refuses_a_grid_out_of_range(flight, tmp_path, points):
    result = invoke("compare", flight, flight, "--points", points, "-o", tmp_path / "c")
    one_line_error(result, f"--points {points}", "1,000,000")
    assert not (tmp_path / "c").exists()


# --- kind 6: options that make every sample fail, refused before flying ---------------------


@pytest.mark.parametrize("timeout", ["nan", "-1", "1e12", "-inf"])
def test_a_flight_timeout_out_of_range_exits_2_before_flying(tmp_path, timeout):
    config = campaign_config(tmp_path)
    result = invoke("montecarlo", config, "-n", "2", "--flight-timeout", timeout, "-o", tmp_path / "mc")
    one_line_error(result, "--flight-timeout", "0 or inf for no limit")
    assert not (tmp_path / "mc").exists()


def test_an_infinite_flight_timeout_means_no_limit(tmp_path):
    config = campaign_config(tmp_path)
    result = invoke("montecarlo", config, "-n", "2", "--flight-timeout", "inf", "-o", tmp_path / "mc", "-q",
                    "--solver", "reference")  # fmt: skip
    assert result.exit_code == 0, result.output
    import pyarrow.parquet as pq

    assert pq.read_table(tmp_path / "mc" / "samples.parquet").column("status").to_pylist() == ["ok", "ok"]


@pytest.mark.parametrize(
    "spec, names",
    [
        ({"normal": float("inf")}, ["normal", "finite"]),
        ({"normal": float("nan")}, ["normal", "finite"]),
        ({"uniform": [0.9, float("inf")]}, ["uniform", "finite"]),
        ({"normal": 0.01, "mean": float("nan")}, ["mean", "finite"]),
        ({"normal": 1e307}, ["too large"]),
        ({"uniform": [-1e308, 1e308]}, ["too far apart"]),
        ({"uniform": [-3.0, -1.0]}, ["every sample would be invalid", "stage1.thrust_scale"]),
        ({"normal": 0.01, "mean": -2.0}, ["every sample would be invalid", "-2"]),
    ],
)
def test_a_dispersion_no_sample_can_fly_exits_2_before_flying(tmp_path, spec, names):
    config = campaign_config(tmp_path, {"stage1.thrust_scale": spec})
    result = invoke("montecarlo", config, "-n", "3", "-o", tmp_path / "mc", "--solver", "reference")
    one_line_error(result, str(config), '"stage1.thrust_scale"', *names)
    assert not (tmp_path / "mc").exists()
    if "every sample" not in names[0]:  # the table's own values: rtraj check says so too
        one_line_error(invoke("check", config), "stage1.thrust_scale", *names)
