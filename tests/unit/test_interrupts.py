"""Ctrl-C and SIGTERM are never lost, and always end in one line and exit status 130.

An interrupt raised in a ctypes callback (llvmlite's, while numba loads the kernel from
its cache) is swallowed by ctypes: before rtraj_cli.interrupts the command then ran to its
end and exited 0, with a traceback on stderr. Here the callback is a real ctypes one.
"""

from __future__ import annotations

import ctypes
import signal
import sys

import pytest

from rtraj_cli import interrupts
from rtraj_cli.cli import app as app_module
from tests.conftest import SPACEPORT, invoke


def test_an_interrupt_a_ctypes_callback_swallows_is_raised_again(monkeypatch, capsys):
    monkeypatch.setattr(sys, "unraisablehook", app_module._unraisable)
    reached = []

    def body():
        app_module._terminate(signal.SIGTERM, None)  # the handler, as the signal runs it here
        reached.append("after")  # not reached: the handler raised

    callback = ctypes.CFUNCTYPE(None)(body)
    callback()  # ctypes swallows the KeyboardInterrupt and returns
    assert reached == []
    with pytest.raises(KeyboardInterrupt):
        interrupts.check()
    interrupts.check()  # raised once: nothing is pending any more
    assert capsys.readouterr().err == ""  # no "Exception ignored" and no traceback


def test_other_unraisable_errors_are_still_reported(monkeypatch, capsys):
    monkeypatch.setattr(sys, "unraisablehook", app_module._unraisable)

    def body():
        raise ValueError("a real bug in a callback")

    ctypes.CFUNCTYPE(None)(body)()
    assert "a real bug in a callback" in capsys.readouterr().err


def test_an_interrupted_run_says_so_in_one_line_with_status_130(monkeypatch):
    from rtraj_cli.flight import simulate as simulate_module

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(simulate_module, "simulate", interrupted)
    result = invoke("run", SPACEPORT, "-q", "-o", "/nonexistent-never-written")
    assert result.exit_code == 130
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert lines == ["rtraj: error: interrupted"]


def test_a_run_whose_interrupt_was_swallowed_writes_nothing(tmp_path):
    interrupts.note()  # as if the kernel's loading had swallowed one
    try:
        result = invoke("run", SPACEPORT, "-q", "-o", tmp_path / "out")
    finally:
        interrupts._PENDING[0] = False
    assert result.exit_code == 130
    assert "rtraj: error: interrupted" in result.output
    assert not (tmp_path / "out" / "trajectory.parquet").exists()
