"""A campaign's weather drawn per sample (issue 26): ensemble members and climatology hours.

`"wind.member" = { members = ... }` and `"wind.time" = { uniform_hours = ... }` of
[dispersion] draw each sample's [wind] member or launch hour from the file. What must hold:
a campaign whose every sample is on member K is the campaign of `member = K`; the draws do
not depend on the chunks or the workers; the batch path gives the per-sample path's rows,
bit for bit; a drawn hour passes the filters and its flight is `rtraj run --set
wind.time=<hour>`; bad input is one line, exit 2. The files: the 5-member GRIB 2 made from
the Bella Lui ERA5 (tests/data/weather/grib/SOURCE.md) and the six-hour NetCDF of the
launch window (tests/data/weather/window/SOURCE.md).
"""

from __future__ import annotations

import copy
import csv
import json
import tomllib
from datetime import UTC, datetime

import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from typer.testing import CliRunner

from rtraj_cli.campaign import batch
from rtraj_cli.campaign.chunks import run_chunk
from rtraj_cli.campaign.prepare import prepare_campaign
from rtraj_cli.campaign.run import run_campaign
from rtraj_cli.campaign.samples import per_sample_chunk
from rtraj_cli.cli.app import app
from rtraj_cli.vehicle.dispersion import draw_sample, draw_samples
from tests.conftest import ROOT, write_config
from tests.integration.test_batch_campaign import assert_same_rows

pytest.importorskip("numba")
pytest.importorskip("eccodes")

runner = CliRunner()
BELLA_LUI = ROOT / "tests" / "data" / "flights" / "bella_lui"
ENSEMBLE = ROOT / "tests" / "data" / "weather" / "grib" / "bella_lui_ensemble.grib2"
HOURLY = ROOT / "tests" / "data" / "weather" / "window" / "bella_lui_era5_hourly.nc"
BELLA_GRIB = ROOT / "tests" / "data" / "weather" / "grib" / "bella_lui_era5.grib2"
OTHERS = {"stage1.thrust_scale": {"normal": 0.02}, "initial_conditions.rail_azimuth_deg": {"normal": 3.0}}
DAY = ["2020-02-22T00:00Z", "2020-02-22T23:00Z"]


def bella_lui(wind_file, dispersion, **wind) -> dict:
    """Return the Bella Lui configuration in a [wind] file, its curve paths absolute."""
    raw = tomllib.loads((BELLA_LUI / "bella_lui.toml").read_text())
    stage = raw["stages"][0]
    for key in ("thrust_curve", "drag_curve"):
        stage[key] = str((BELLA_LUI / stage[key]).resolve())
    raw["wind"].update(file=str(wind_file), **wind)
    raw["dispersion"] = dispersion
    return raw


def campaign_of(tmp_path, raw, name="campaign.toml", seed=5):
    return prepare_campaign(write_config(tmp_path, raw, name), seed=seed, solver="compiled")


def table_of(campaign, indices) -> pa.Table:
    return run_chunk(campaign, indices).table


def test_every_sample_on_member_k_is_the_campaign_of_member_k(tmp_path):
    indices = list(range(40))
    drawn = campaign_of(tmp_path, bella_lui(ENSEMBLE, {**OTHERS, "wind.member": {"members": [3]}}), "drawn.toml")
    fixed = campaign_of(tmp_path, bella_lui(ENSEMBLE, dict(OTHERS), member=3), "fixed.toml")
    assert batch.batch_unsupported(drawn) is None
    one, other = table_of(drawn, indices), table_of(fixed, indices)
    assert one.column("wind.member").to_pylist() == [3] * len(indices)
    assert one.drop_columns(["wind.member"]).equals(other)
    assert set(one.column("status").to_pylist()) == {"ok"}
    # and member 3 is not member 0: the member changes the flight
    zero = table_of(campaign_of(tmp_path, bella_lui(ENSEMBLE, dict(OTHERS), member=0), "zero.toml"), indices)
    assert zero.column("landing_x_m").to_pylist() != other.column("landing_x_m").to_pylist()


def test_a_nominal_flight_without_member_is_the_first_drawn(tmp_path):
    # an ensemble file needs [wind] member for one flight; drawing members, the nominal is the first drawn
    campaign = campaign_of(tmp_path, bella_lui(ENSEMBLE, {"wind.member": {"members": [4, 2]}}))
    assert campaign.raw["wind"]["member"] == 2
    assert campaign.dispersion.weather["wind.member"].choices == (2, 4)


@pytest.mark.parametrize("draw", ["member", "time", "both"])
def test_the_batch_path_gives_the_per_sample_rows(tmp_path, draw, count_per_sample):
    weather = {
        "member": {"wind.member": {"members": "all"}},
        "time": {"wind.time": {"uniform_hours": DAY, "hours_of_day": [11, 14]}},
        "both": {"wind.member": {"members": [0, 2, 4]}, "wind.time": {"uniform_hours": DAY}},
    }[draw]
    wind_file = HOURLY if draw == "time" else ENSEMBLE
    dispersion = {**OTHERS, **weather, "wind.scale": {"uniform": [0.8, 1.2]},
                  "launch_site.x_heading_deg": {"uniform": [0.0, 30.0]}}  # fmt: skip
    campaign = campaign_of(tmp_path, bella_lui(wind_file, dispersion, time="2020-02-22T13:00Z"))
    assert batch.batch_unsupported(campaign) is None
    indices = list(range(3, 33))
    rows = batch.run_chunk(campaign, indices)
    assert count_per_sample == []  # every sample the batch path's own
    assert_same_rows(rows, per_sample_chunk(campaign, indices))
    for path in weather:  # several candidates drawn, each a candidate
        values = {row.row[path] for row in rows}
        assert len(values) > 1
    if "wind.member" in weather:
        assert all(isinstance(row.row["wind.member"], int) for row in rows)


def test_drawing_members_is_independent_of_the_chunks_and_the_workers(tmp_path):
    campaign = campaign_of(tmp_path, bella_lui(ENSEMBLE, {**OTHERS, "wind.member": {"members": "all"}}))
    whole = table_of(campaign, list(range(60)))
    pieces = pa.concat_tables([table_of(campaign, list(range(a, b))) for a, b in ((0, 7), (7, 31), (31, 60))])
    assert whole.equals(pieces)
    _, values = draw_samples(campaign.dispersion, campaign.nominal, campaign.seed, [5, 50, 2**33])
    members = [draw_sample(campaign.dispersion, campaign.nominal, campaign.seed, i)[1]["wind.member"]
               for i in (5, 50, 2**33)]  # an index past 32 bits takes numpy's own seeding: the same draw
    assert values[:, campaign.dispersion.paths.index("wind.member")].tolist() == members
    assert set(whole.column("wind.member").to_pylist()) == {0, 1, 2, 3, 4}
    serial = run_campaign(campaign, tmp_path / "serial", 60, workers=1)
    pooled = run_campaign(campaign, tmp_path / "pooled", 60, workers=2)
    assert serial.samples.equals(pooled.samples)
    assert pq.read_table(tmp_path / "serial" / "samples.parquet").column("wind.member").equals(
        whole.column("wind.member"))  # fmt: skip
    statistics = json.loads((tmp_path / "serial" / "dispersion.json").read_text())
    entry = statistics["inputs"]["wind.member"]
    assert entry["distribution"] == {"members": "all", "candidates": 5}
    assert sum(entry["counts"].values()) == 60


def test_a_drawn_hour_passes_the_filters_and_flies_rtraj_run_of_it(tmp_path):
    dispersion = {"wind.time": {"uniform_hours": ["2020-02-22T10:30Z", DAY[1]], "hours_of_day": [12, 14]}}
    raw = bella_lui(HOURLY, dispersion)
    config = write_config(tmp_path, raw, "climatology.toml")
    campaign = prepare_campaign(config, seed=9, solver="compiled")
    # 10:00 is before the window, 11:00 and 15:00 outside hours_of_day
    assert [datetime.fromtimestamp(t, UTC).hour for t in campaign.dispersion.weather["wind.time"].choices] == [12, 13, 14]
    table = table_of(campaign, list(range(24)))
    hours = table.column("wind.time").to_pylist()
    assert set(hours) == {"2020-02-22T12:00:00Z", "2020-02-22T13:00:00Z", "2020-02-22T14:00:00Z"}
    for k in (hours.index("2020-02-22T12:00:00Z"), hours.index("2020-02-22T14:00:00Z")):
        plain = copy.deepcopy(raw)
        plain.pop("dispersion")
        result = runner.invoke(app, ["run", str(write_config(tmp_path, plain, f"run{k}.toml")), "--solver", "compiled",
                                     "-o", str(tmp_path / f"run{k}"), "--json", "-q", "--set", f"wind.time={hours[k]}"])  # fmt: skip
        assert result.exit_code == 0, result.output
        summary = json.loads(result.stdout)
        for name in ("apogee_m", "apogee_time_s", "landing_x_m", "landing_y_m", "flight_time_s"):
            assert table.column(name)[k].as_py() == summary[name], (hours[k], name)


def test_months_and_a_window_past_midnight(tmp_path):
    raw = bella_lui(HOURLY, {"wind.time": {"uniform_hours": DAY, "hours_of_day": [14, 10], "months": [2]}})
    campaign = campaign_of(tmp_path, raw)
    # wrapping past midnight: 14:00 to 10:00 takes 10, 14 and 15 of the file's 10 to 15
    assert [datetime.fromtimestamp(t, UTC).hour for t in campaign.dispersion.weather["wind.time"].choices] == [10, 14, 15]


def _refused(tmp_path, raw) -> str:
    config = write_config(tmp_path, raw, "bad.toml")
    result = runner.invoke(app, ["montecarlo", str(config), "-n", "2", "-o", str(tmp_path / "out"), "-q"])
    assert result.exit_code == 2, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.output
    return lines[0]


@pytest.mark.parametrize(
    ("wind_file", "draw", "expected"),
    [
        (ENSEMBLE, {"wind.member": {"members": [1, 7]}}, "member 7 is not in the file, whose members are 0 to 4"),
        (BELLA_GRIB, {"wind.member": {"members": "all"}}, "the file holds no ensemble members"),
        (HOURLY, {"wind.member": {"members": "all"}}, "the file holds no ensemble members"),
        (HOURLY, {"wind.time": {"uniform_hours": ["2021-06-01T00Z", "2021-06-30T23Z"]}},
         "is outside the file, whose 6 valid times run from 2020-02-22 10:00 to 2020-02-22 15:00 UTC"),
        (HOURLY, {"wind.time": {"uniform_hours": DAY, "hours_of_day": [17, 20]}},
         "no valid time of the file (from 2020-02-22 10:00 to 2020-02-22 15:00 UTC) is in uniform_hours"),
        (HOURLY, {"wind.time": {"uniform_hours": DAY, "months": [6, 7]}}, "no valid time of the file"),
        (HOURLY, {"wind.time": {"uniform_hours": [DAY[1], DAY[0]]}}, "FROM <= TO"),
        (HOURLY, {"wind.time": {"uniform_hours": DAY, "hours_of_day": [9, 25]}}, "UTC hours 0 to 23"),
        (HOURLY, {"wind.member": {"members": []}}, "name at least one member"),
        (HOURLY, {"wind.time": {"hours": DAY}}, "unknown field 'hours'; allowed: uniform_hours"),
    ],
    ids=["missing-member", "grib-without-members", "netcdf-without-members", "window-outside", "no-hour-of-day",
         "no-month", "reversed", "hour-25", "no-member", "unknown-field"],
)
def test_bad_weather_draws_are_one_line_exit_2(tmp_path, wind_file, draw, expected):
    line = _refused(tmp_path, bella_lui(wind_file, draw))
    assert expected in line, line
    assert next(iter(draw)) in line  # the key at fault is named


def test_a_weather_draw_needs_a_reanalysis_wind(tmp_path):
    raw = bella_lui(HOURLY, {"wind.member": {"members": "all"}})
    raw["wind"] = {"model": "constant", "speed_m_s": 3.0, "from_deg": 200.0}
    assert "this configuration's wind model is 'constant'" in _refused(tmp_path, raw)


def test_rtraj_wind_members_shows_the_ensemble_spread(tmp_path):
    out = tmp_path / "spread.csv"
    result = runner.invoke(app, ["wind", str(BELLA_LUI / "bella_lui.toml"), "--members", "--csv", str(out),
                                 "--set", f"wind.file={ENSEMBLE}", "--set", "wind.member=0"])  # fmt: skip
    assert result.exit_code == 0, result.output
    assert "the spread of 5 members (0 to 4) at 2020-02-22 13:00 UTC" in result.output
    rows = list(csv.DictReader(out.open()))
    assert len(rows) > 5
    for row in rows:
        values = {key: float(value) for key, value in row.items()}
        for axis in ("east", "north"):
            assert values[f"{axis}_min_m_s"] <= values[f"{axis}_mean_m_s"] <= values[f"{axis}_max_m_s"]
        # member k's wind is the analysis's times 0.5, 0.8, 1, 1.3, 1.7 (SOURCE.md): the
        # strongest over the weakest is 1.7 / 0.5 where the wind is not calm, to the GRIB
        # packing's step (about 1e-6 m/s) over the speed
        if values["speed_min_m_s"] > 0.1:
            assert values["speed_max_m_s"] / values["speed_min_m_s"] == pytest.approx(3.4, rel=1e-4)
    line = runner.invoke(app, ["wind", str(BELLA_LUI / "bella_lui.toml"), "--members"])
    assert line.exit_code == 2 and "holds no ensemble members" in line.output


@pytest.mark.slow  # some 10 s: the slow tier
def test_an_ensemble_campaign_killed_and_resumed_gives_one_runs_files(tmp_path):
    """kill -9 after two part files on one worker, then --resume on two: samples.parquet and
    dispersion.json byte for byte those of an uninterrupted run (the members drawn per sample)."""
    from tests.integration.test_batch_campaign import kill_resume_and_compare

    raw = bella_lui(ENSEMBLE, {**OTHERS, "wind.member": {"members": "all"}}, time="2020-02-22T13:00:00Z")
    kill_resume_and_compare(write_config(tmp_path, raw, "ensemble.toml"), tmp_path)
