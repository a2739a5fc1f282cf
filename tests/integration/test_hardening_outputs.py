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
