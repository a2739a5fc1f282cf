"""Wall time of `rtraj plot` on the spaceport flight, this tree against a baseline revision.

Run:  python benchmarks/bench_plot.py [--repeat N] [--baseline REV | --baseline-src DIR]

The flight is run once (this tree) into a temporary directory. The baseline is a
temporary ``git worktree add --detach`` of REV (default a44f365, main before the plots
were laid out once and drawn once), removed at the end; both trees run on this
interpreter, each with PYTHONPATH=<tree>/src. The command is timed as a user meets it (a
fresh interpreter each time, imports included), the two trees alternately in the same
rounds, because this machine's speed varies up to 1.7x from minute to minute; medians
are printed. Then each figure (built, laid out, drawn and encoded) and the imports and
the results read, in-process in a fresh interpreter of each tree, after a warm-up figure.
The PNGs of the two trees are compared pixel by pixel (decoded).
Target (issue 14): `rtraj plot` of the spaceport flight <= 1.5 s.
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

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "configs" / "spaceport.toml"
TARGET_S = 1.5
BASELINE = "a44f365"

# Run in a fresh interpreter of one tree: the imports, the read, and each figure's cost.
# A tree without write_png (the baseline) saves through savefig, as its write_plots did.
IN_PROCESS = """
import io, json, sys, time
started = time.perf_counter()
from rtraj_cli.io.results import read_results
from rtraj_cli.present import plot_axes
from rtraj_cli.present.plots import FIGURES
imported = time.perf_counter()
stored = read_results(sys.argv[1])
read = time.perf_counter()
vehicle = stored.for_body(0)
selection = plot_axes.select(vehicle, vehicle.clip((1, 999)))
selection.spent = [stored.for_body(body) for body in stored.bodies if body]
save = getattr(plot_axes, "write_png", None) or (
    lambda figure, out: figure.savefig(out, format="png", dpi=plot_axes.DPI))
each = {name: [] for name in FIGURES}
with plot_axes.drawing():
    save(FIGURES["altitude"][0](selection), io.BytesIO())  # warm-up: the fonts
    for _ in range(int(sys.argv[2])):
        for name, (make, _) in FIGURES.items():
            begin = time.perf_counter()
            save(make(selection), io.BytesIO())
            each[name].append(time.perf_counter() - begin)
print(json.dumps({"imports": imported - started, "read": read - imported, "each": each}))
"""


def tree_env(src: Path) -> dict[str, str]:
    """Return the environment that runs rtraj from the tree whose sources are ``src``."""
    env = dict(os.environ, PYTHONPATH=str(src))
    env.pop("RTRAJ_PLOT_PROCESSES", None)
    found = subprocess.run(
        [sys.executable, "-c", "import rtraj_cli; print(rtraj_cli.__file__)"],
        env=env, check=True, capture_output=True, text=True,
    ).stdout.strip()  # fmt: skip
    if not Path(found).resolve().is_relative_to(src.resolve()):
        raise SystemExit(f"PYTHONPATH={src} runs rtraj from {found}, not from that tree")
    return env


def time_command(env: dict[str, str], results: Path, out: Path) -> float:
    """Return the wall time [s] of one `rtraj plot RESULTS -o OUT` in a fresh interpreter."""
    started = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "rtraj_cli", "plot", str(results), "-o", str(out)],
        env=env, check=True, capture_output=True,
    )  # fmt: skip
    return time.perf_counter() - started


def in_process(env: dict[str, str], results: Path, repeat: int) -> dict:
    """Return the imports', the read's and each figure's times [s] in one tree."""
    out = subprocess.run(
        [sys.executable, "-c", IN_PROCESS, str(results), str(repeat)],
        env=env, check=True, capture_output=True, text=True,
    ).stdout  # fmt: skip
    return json.loads(out.splitlines()[-1])


def same_pixels(ours: Path, theirs: Path) -> list[str]:
    """Return the names of the PNGs in ``ours`` whose decoded pixels differ from ``theirs``."""
    import numpy as np
    from matplotlib.image import imread

    differ = []
    for path in sorted(ours.glob("*.png")):
        mine, other = imread(path), imread(theirs / path.name)
        if mine.shape != other.shape or not np.array_equal(mine, other):
            differ.append(path.stem)
    return differ


def ms(values: list[float]) -> str:
    return f"{statistics.median(values) * 1000:8.1f} ms"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7, help="rounds of the two trees")
    parser.add_argument("--baseline", default=BASELINE, help="revision to compare with")
    parser.add_argument("--baseline-src", type=Path, help="an existing baseline tree's src/")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as scratch:
        scratch = Path(scratch)
        if args.baseline_src is None:
            baseline = scratch / "baseline"
            subprocess.run(
                ["git", "-C", str(ROOT), "worktree", "add", "--detach", str(baseline), args.baseline],
                check=True, capture_output=True,
            )  # fmt: skip
            baseline_src = baseline / "src"
        else:
            baseline, baseline_src = None, args.baseline_src
        try:
            return compare(scratch, tree_env(baseline_src), tree_env(ROOT / "src"), args)
        finally:
            if baseline is not None:
                subprocess.run(
                    ["git", "-C", str(ROOT), "worktree", "remove", "--force", str(baseline)],
                    check=False, capture_output=True,
                )  # fmt: skip


def compare(scratch: Path, baseline: dict[str, str], ours: dict[str, str], args) -> int:
    results = scratch / "results"
    subprocess.run(
        [sys.executable, "-m", "rtraj_cli", "run", str(CONFIG), "-o", str(results), "-q"],
        env=ours, check=True,
    )  # fmt: skip
    trees = {"baseline": baseline, "this tree": ours}
    command: dict[str, list[float]] = {name: [] for name in trees}
    for _ in range(args.repeat):
        for name, env in trees.items():
            command[name].append(time_command(env, results, scratch / name))
    differ = same_pixels(scratch / "this tree", scratch / "baseline")
    figures: dict[str, dict] = {}
    for _ in range(2):  # alternately too, each round a fresh interpreter of each tree
        for name, env in trees.items():
            found = in_process(env, results, max(2, args.repeat // 3))
            if name not in figures:
                figures[name] = {"imports": [], "read": [], "each": {k: [] for k in found["each"]}}
            figures[name]["imports"].append(found["imports"])
            figures[name]["read"].append(found["read"])
            for figure, times in found["each"].items():
                figures[name]["each"][figure] += times

    print(f"rtraj plot of the spaceport flight; baseline {args.baseline_src or args.baseline}, "
          f"{args.repeat} rounds, medians")  # fmt: skip
    print(f"{'':<40}{'baseline':>12}{'this tree':>12}")
    rows = [("rtraj plot (fresh interpreter)", command["baseline"], command["this tree"])]
    rows.append(("imports (in-process)", figures["baseline"]["imports"], figures["this tree"]["imports"]))
    rows.append(("read the results", figures["baseline"]["read"], figures["this tree"]["read"]))
    for name in figures["this tree"]["each"]:
        rows.append((f"figure {name}", figures["baseline"]["each"][name], figures["this tree"]["each"][name]))
    sums = [sum(statistics.median(v) for v in figures[t]["each"].values()) for t in trees]
    for label, theirs, mine in rows:
        print(f"{label:<40}{ms(theirs):>12}{ms(mine):>12}")
    print(f"{'all figures, one process (sum)':<40}{sums[0] * 1000:9.1f} ms{sums[1] * 1000:9.1f} ms")
    print("rounds [s]: " + "; ".join(
        f"{name} " + " ".join(f"{v:.2f}" for v in values) for name, values in command.items()))  # fmt: skip
    print("pixels: " + (f"DIFFER in {', '.join(differ)}" if differ else "every figure identical to the baseline's"))
    median = statistics.median(command["this tree"])
    verdict = "within" if median <= TARGET_S else "OVER"
    print(f"rtraj plot median {median:.2f} s (baseline {statistics.median(command['baseline']):.2f} s): "
          f"{verdict} the {TARGET_S:g} s target")  # fmt: skip
    return 0 if median <= TARGET_S and not differ else 1


if __name__ == "__main__":
    sys.exit(main())
