"""How long `rtraj log` takes on a large AltosUI CSV (issue 25: a 3 MB TeleMega CSV within 1 s).

Run:  python benchmarks/bench_log.py [FILE] [--rounds 5]

FILE defaults to ../shared/data/logs/altos_telemetrum_prometheus.csv (a real TeleMetrum eeprom
export, 2.6 MB; not in the project), else the project's cut of it
(tests/data/logs/altos_telemetrum_prometheus_cut.csv). A file of at least 3 MB is made from it by
writing every row again half-way in time to the next (each number the mean of the two, text
fields repeated), until the size is reached: the same columns and quirks (two `altitude`
columns, padded fields) at a higher rate, as a TeleMega logs. Each round runs the whole command
(`python -m rtraj_cli log FILE --json`, start-up included) in a fresh interpreter, and times the
reading and the events in this process; the report gives the medians.
"""

from __future__ import annotations

import argparse
import itertools
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared" / "data" / "logs" / "altos_telemetrum_prometheus.csv"
CUT = ROOT / "tests" / "data" / "logs" / "altos_telemetrum_prometheus_cut.csv"
TARGET_BYTES = 3 * 1024 * 1024


def _mean_row(a: list[str], b: list[str]) -> list[str]:
    out = []
    for x, y in zip(a, b):
        try:
            out.append(f"{(float(x) + float(y)) / 2:.4f}")
        except ValueError:
            out.append(x)
    return out


def upsampled(source: Path, directory: Path) -> Path:
    """Return a copy of an AltosUI CSV with rows interleaved until it holds TARGET_BYTES."""
    lines = source.read_text().splitlines()
    header, rows = lines[0], [line.split(",") for line in lines[1:] if line.strip()]
    while sum(len(",".join(r)) + 1 for r in rows) + len(header) < TARGET_BYTES:
        dense = []
        for a, b in itertools.pairwise(rows):
            dense += [a, _mean_row(a, b)]
        rows = dense + rows[-1:]
    path = directory / "altos_upsampled.csv"
    path.write_text(header + "\n" + "\n".join(",".join(r) for r in rows) + "\n")
    return path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("file", nargs="?", type=Path, default=SHARED if SHARED.is_file() else CUT)
    parser.add_argument("--rounds", type=int, default=5)
    options = parser.parse_args()
    from rtraj_cli.analysis.flight_log_events import flight_from_log
    from rtraj_cli.io.flight_logs import read_flight_log

    with tempfile.TemporaryDirectory() as tmp:
        for path in (options.file, upsampled(options.file, Path(tmp))):
            command, inside = [], []
            for _ in range(options.rounds):
                started = time.perf_counter()
                subprocess.run([sys.executable, "-m", "rtraj_cli", "log", str(path), "--json"], check=True,
                               capture_output=True)  # fmt: skip
                command.append(time.perf_counter() - started)
                started = time.perf_counter()
                flight_from_log(read_flight_log(path))
                inside.append(time.perf_counter() - started)
            rows = sum(1 for _ in path.open()) - 1
            print(f"{path.name}: {path.stat().st_size / 1e6:.2f} MB, {rows} rows: command median "
                  f"{statistics.median(command):.2f} s (target 1 s), reading and events "
                  f"{statistics.median(inside):.2f} s")  # fmt: skip


if __name__ == "__main__":
    main()
