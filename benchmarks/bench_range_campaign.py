"""A campaign with failure modes and range areas against the same campaign without (issue 24).

Run:  python benchmarks/bench_range_campaign.py [-n 10000] [--workers 2] [--rounds 3]

Both campaigns are bench_montecarlo's: configs/spaceport.toml with the docs' 13-key
dispersion, compiled, on the batch path. The second adds the issue's `[failures]` table
(drogue 0.02, main 0.03, stage-2 ignition 0.01, separation 0.005) and a `[range]` boundary
(a square of some 110 km by 110 km about the pad) with a keep-out strip, as GeoJSON files. Each campaign runs in
an interpreter of its own (bench_montecarlo's child: pool start-up, part files, merge and
statistics included), the two alternately, `--rounds` times; the report gives each one's
median and the ratio (the target: within 1.2x).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path

import tomli_w

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_montecarlo import ROOT, write_campaign_config

FAILURES = {"recovery.drogue": 0.02, "recovery.main": 0.03, "stage2.ignition": 0.01, "staging.separation": 0.005}
LAT, LON = 32.9903, -106.9750


def _square(half_deg_lon: float, half_deg_lat: float, lon0: float = LON, lat0: float = LAT) -> list:
    return [[lon0 - half_deg_lon, lat0 - half_deg_lat], [lon0 + half_deg_lon, lat0 - half_deg_lat],
            [lon0 + half_deg_lon, lat0 + half_deg_lat], [lon0 - half_deg_lon, lat0 + half_deg_lat],
            [lon0 - half_deg_lon, lat0 - half_deg_lat]]  # fmt: skip


def write_configs(directory: Path) -> tuple[Path, Path]:
    plain = write_campaign_config(directory, stochastic=False)
    raw = tomllib.loads(plain.read_text())
    boundary, road = directory / "boundary.geojson", directory / "road.geojson"
    boundary.write_text(json.dumps({"type": "Polygon", "coordinates": [_square(0.6, 0.5)]}))
    road.write_text(json.dumps({"type": "Polygon", "coordinates": [_square(0.01, 0.2, LON + 0.3)]}))
    raw["failures"] = FAILURES
    raw["range"] = {"boundary": str(boundary), "keep_out": [str(road)]}
    with_range = directory / "range.toml"
    with_range.write_text(tomli_w.dumps(raw))
    return plain, with_range


def _child(config: Path, out: Path, count: int, workers: int) -> dict:
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src"), "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    script = Path(__file__).resolve().parent / "bench_montecarlo.py"
    child = subprocess.run([sys.executable, str(script), "--child", str(config), str(out), str(workers), "-n", str(count)],
                           env=env, capture_output=True, text=True)  # fmt: skip
    if child.returncode:
        raise RuntimeError(f"the benchmark's child failed:\n{child.stderr[-2000:]}")
    return json.loads(child.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-n", type=int, default=10_000)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--rounds", type=int, default=3)
    options = parser.parse_args()
    print(f"load average before: {os.getloadavg()[0]:.2f}")
    times: dict[str, list[float]] = {"plain": [], "failures and range": []}
    with tempfile.TemporaryDirectory() as tmp:
        plain, with_range = write_configs(Path(tmp))
        for round_ in range(options.rounds):
            for name, config in (("plain", plain), ("failures and range", with_range)):
                out = Path(tmp) / f"{name.replace(' ', '_')}-{round_}"
                times[name].append(_child(config, out, options.n, options.workers)["elapsed_s"])
        stats = json.loads((Path(tmp) / "failures_and_range-0" / "dispersion.json").read_text())
    for name, values in times.items():
        print(f"{name:>20}: median {statistics.median(values):.2f} s of {options.n} flights "
              f"({', '.join(f'{v:.2f}' for v in values)})")  # fmt: skip
    ratio = statistics.median(times["failures and range"]) / statistics.median(times["plain"])
    shares = {mode: entry["share"] for mode, entry in stats["failure_modes"]["modes"].items()}
    print(f"ratio: {ratio:.3f} (target <= 1.2); failure shares {shares}; "
          f"{stats['containment']['samples_total']} points against the range")
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
