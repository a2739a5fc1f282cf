"""`rtraj fit` of one key (a drag scale) on the compiled engine (issue 25).

Run:  python benchmarks/bench_fit.py [--rounds 5] [--reference]

Target (issue 25): a fit of one key within 30 s on the compiled engine. The log is made
here once, as tests/integration/test_fit.py makes its logs: the one-stage example rocket
(configs/one_stage.toml, flown with its body axis: the attitude model) with
stage1.drag_scale = 1.1, its height above the pad at its output points 20 ms apart or
more, from launch to touchdown, with 1 m of Gaussian noise. Each round runs the command
line as a user does, in a fresh process (``rtraj fit configs/one_stage.toml LOG --vary
stage1.drag_scale --solver compiled --json``), timed from the outside: Python's start, the
imports, loading the numba cache, reading the log and the fit. The JSON gives the flights
flown and the fit's own time (`seconds`). ``--reference`` also times one run on the
reference engine (scipy) and one fit of two keys (drag and thrust scales) on the compiled.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "configs" / "one_stage.toml"
TARGET_S = 30.0


def write_log(path: Path) -> None:
    """Write the one-stage flight with stage1.drag_scale = 1.1 as a plain CSV log."""
    from rtraj_cli.flight.simulate import simulate
    from rtraj_cli.io.model_inputs import load_model
    from rtraj_cli.vehicle.config_files import load_config

    flown = simulate(load_model(load_config(CONFIG, ["stage1.drag_scale=1.1"])), "compiled")
    vehicle = flown.trajectory["body"] == 0
    t, z = flown.trajectory["t"][vehicle], flown.trajectory["z"][vehicle]
    rows, last = [0], 0.0
    for i in range(1, len(t)):
        if t[i] - last >= 0.02:
            rows.append(i)
            last = t[i]
    height = z[rows] - z[0] + np.random.default_rng(25).normal(0.0, 1.0, len(rows))
    height[0] = 0.0
    path.write_text("time_s,altitude_m\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(t[rows], height)))


def _run(log: Path, solver: str, vary: str = "stage1.drag_scale") -> tuple[float, dict]:
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    started = time.perf_counter()
    out = subprocess.run([sys.executable, "-m", "rtraj_cli", "fit", str(CONFIG), str(log), "--vary", vary,
                          "--solver", solver, "--json"], env=env, capture_output=True, text=True, check=True)  # fmt: skip
    return time.perf_counter() - started, json.loads(out.stdout)


def _keys(result: dict) -> str:
    return ", ".join(f"{k['key']} {k['fitted']:.5f} +- {k['standard_error']:.2g}" for k in result["keys"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--reference", action="store_true", help="also time the reference engine and two keys")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as directory:
        log = Path(directory) / "one_stage_drag_1.1.csv"
        write_log(log)
        _run(log, "compiled")  # numba's cache made or loaded once, not timed
        walls, fits = [], []
        for round_ in range(args.rounds):
            wall, result = _run(log, "compiled")
            walls.append(wall)
            fits.append(result["seconds"])
            print(f"round {round_ + 1}: command {wall:.2f} s, fit {result['seconds']:.2f} s, {result['flights']} flights")
        wall, fitted = statistics.median(walls), statistics.median(fits)
        print(f"rtraj fit, one_stage, one key, compiled: command {wall:.2f} s (rounds {min(walls):.2f}-{max(walls):.2f} s; "
              f"target {TARGET_S:g} s), of it the fit {fitted:.2f} s for {result['flights']} flights "
              f"({fitted / result['flights'] * 1e3:.1f} ms a flight); {_keys(result)}; misfit "
              f"{result['misfit_rms_m']['before']:.1f} -> {result['misfit_rms_m']['after']:.2f} m")  # fmt: skip
        if args.reference:
            wall, result = _run(log, "reference")
            print(f"the same, reference engine: command {wall:.2f} s, fit {result['seconds']:.2f} s for "
                  f"{result['flights']} flights; {_keys(result)}")  # fmt: skip
            wall, result = _run(log, "compiled", "stage1.drag_scale,stage1.thrust_scale")
            print(f"two keys, compiled: command {wall:.2f} s, fit {result['seconds']:.2f} s for "
                  f"{result['flights']} flights; {_keys(result)}")  # fmt: skip


if __name__ == "__main__":
    main()
