"""A campaign drawing its weather (ensemble members, climatology hours) against one of a single profile.

Run:  python benchmarks/bench_weather_draws.py [-n 10000] [--rounds 2] [--workers 1]

Three campaigns of the Bella Lui flight (tests/data/flights/bella_lui), each with the same
dispersed thrust and rail azimuth, on the batch path, in the same run, alternated round by
round:

- single: the 5-member GRIB 2 ensemble (tests/data/weather/grib/bella_lui_ensemble.grib2)
  flown on one member (`[wind] member = 2`): one profile for every sample;
- members: the same file, `"wind.member" = { members = "all" }`;
- single-nc: the six-hour NetCDF (tests/data/weather/window/bella_lui_era5_hourly.nc) at
  its 13:00 UTC;
- hours: the same file, `"wind.time" = { uniform_hours = [...], hours_of_day = [10, 15] }`.

Each is `rtraj montecarlo -n N` as a function (`prepare_campaign`, `run_campaign` into a
temporary directory, the kernel compiled beforehand, the weather file's caches emptied),
timed from preparing (the file read) to the written result set; the best round of each is reported with its ratio to the
single profile of its file. Target (issue 26): a ratio within 1.5.
"""

from __future__ import annotations

import argparse
import tempfile
import time
import tomllib
from pathlib import Path

import tomli_w

from rtraj_cli.campaign import batch
from rtraj_cli.campaign.prepare import prepare_campaign
from rtraj_cli.campaign.run import run_campaign
from rtraj_cli.io.file_cache import _read_once
from rtraj_cli.io.reanalysis_series import _PROFILES

ROOT = Path(__file__).resolve().parents[1]
BELLA_LUI = ROOT / "tests" / "data" / "flights" / "bella_lui"
ENSEMBLE = ROOT / "tests" / "data" / "weather" / "grib" / "bella_lui_ensemble.grib2"
HOURLY = ROOT / "tests" / "data" / "weather" / "window" / "bella_lui_era5_hourly.nc"
OTHERS = {"stage1.thrust_scale": {"normal": 0.02}, "initial_conditions.rail_azimuth_deg": {"normal": 3.0}}
CASES = {
    "single": (ENSEMBLE, {"member": 2}, {}),
    "members": (ENSEMBLE, {}, {"wind.member": {"members": "all"}}),
    "single-nc": (HOURLY, {}, {}),
    "hours": (HOURLY, {}, {"wind.time": {"uniform_hours": ["2020-02-22T00:00Z", "2020-02-22T23:00Z"],
                                         "hours_of_day": [10, 15]}}),
}  # fmt: skip
BASELINE = {"single": "single", "members": "single", "single-nc": "single-nc", "hours": "single-nc"}


def configuration(directory: Path, name: str) -> Path:
    """Write the case's configuration and return its path."""
    wind_file, wind, draws = CASES[name]
    raw = tomllib.loads((BELLA_LUI / "bella_lui.toml").read_text())
    stage = raw["stages"][0]
    for key in ("thrust_curve", "drag_curve"):
        stage[key] = str((BELLA_LUI / stage[key]).resolve())
    raw["wind"].update(file=str(wind_file), **wind)
    raw["dispersion"] = {**OTHERS, **draws}
    path = directory / f"{name}.toml"
    path.write_text(tomli_w.dumps(raw))
    return path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-n", type=int, default=10_000)
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--workers", type=int, default=1)
    args = parser.parse_args()
    best = {name: float("inf") for name in CASES}
    with tempfile.TemporaryDirectory() as temporary:
        directory = Path(temporary)
        prepare_campaign(configuration(directory, "single"), solver="compiled")  # the kernel, compiled once
        for round_ in range(args.rounds):
            for name in CASES:
                _PROFILES.clear()  # each campaign reads its file afresh: its reading is in its time
                _read_once.cache_clear()
                start = time.perf_counter()
                campaign = prepare_campaign(configuration(directory, name), seed=26, solver="compiled")
                prepared = time.perf_counter() - start
                why = batch.batch_unsupported(campaign)
                if why is not None:
                    raise SystemExit(f"{name}: not on the batch path ({why})")
                outcome = run_campaign(campaign, directory / f"{name}-{round_}", args.n, workers=args.workers)
                elapsed = time.perf_counter() - start
                ok = outcome.statistics["counts"]["ok"]
                print(f"round {round_ + 1} {name:8s} {elapsed:7.2f} s, of which preparing {prepared:5.2f} s "
                      f"({ok} ok of {args.n})")  # fmt: skip
                best[name] = min(best[name], elapsed)
    print(f"\n{args.n} flights, {args.workers} worker(s), best of {args.rounds} rounds:")
    for name, seconds in best.items():
        print(f"  {name:8s} {seconds:7.2f} s  {1e3 * seconds / args.n:6.3f} ms a flight  "
              f"x{seconds / best[BASELINE[name]]:.3f} of the single profile ({BASELINE[name]})")  # fmt: skip


if __name__ == "__main__":
    main()
