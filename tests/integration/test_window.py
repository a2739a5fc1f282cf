"""`rtraj window` (issue 24, launch windows) on the command line, on the compiled engine.

What must hold: each hour of a window has the numbers of `rtraj run --set wind.time=HOUR`
of that hour (the same engine; equal to 1e-9 relative, as the two are the same flight), on
the shipped Bella Lui ERA5 file (every one of its five times) and on a six-hour file made
from it (tests/data/weather/window/SOURCE.md), whose hours differ; `--aim` gives each hour
`rtraj aim`'s setting of that hour, and `-n N` each hour `rtraj montecarlo`'s campaign of
that hour's (aimed) configuration; `-o` writes window.json, the GeoJSON and KML of the
landing points, and the plot of the landing shift; bad input is one line and exit 2.
"""

from __future__ import annotations

import hashlib
import importlib.util
import itertools
import json
import math
import tomllib
import xml.etree.ElementTree as ElementTree
from datetime import UTC, datetime
from pathlib import Path

import pytest
import tomli_w

from tests.conftest import ROOT, invoke

pytest.importorskip("numba")

BELLA_LUI = ROOT / "tests/data/flights/bella_lui/bella_lui.toml"
ERA5 = ROOT / "tests/data/weather/bella_lui_weather_data_ERA5.nc"
HOURLY = ROOT / "tests/data/weather/window/bella_lui_era5_hourly.nc"
# Bella Lui in that file, with a [dispersion] table: docs/range-safety.md's launch window
WINDOW_CONFIG = ROOT / "tests/data/weather/window/bella_lui_window.toml"
HOURLY_SHA256 = "8d25fd1f41dcd85eb2f0f6f42f4424ea378e80e09d60c17fa22c11e68deba87f"  # SOURCE.md's
SITE = (47.213476, 9.003336)  # [deg] Bella Lui's launch site
# the flight's figures a window row holds and summary.json holds too, by name
SAME_KEYS = ("apogee_m", "apogee_time_s", "flight_time_s", "rail_exit_speed_m_s", "max_mach")
# the same flight flown twice: equal but for what the JSON's shortest repr could lose (nothing)
REL, ABS = 1e-9, 1e-9


def window_json(*args):
    result = invoke("window", *args, "--solver", "compiled", "--json")
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


def run_summary(config, moment: str, tmp_path, *overrides):
    result = invoke("run", config, *overrides, "--set", f"wind.time={moment}", "--solver", "compiled", "--json", "-q",
                    "-o", tmp_path / f"run-{moment.replace(':', '')}")  # fmt: skip
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


def assert_hour_is_run(row: dict, summary: dict) -> None:
    """An hour's row has its `rtraj run` flight's figures: apogee, times, every body's landing point."""
    for key in SAME_KEYS:
        assert row[key] == pytest.approx(summary[key], rel=REL, abs=ABS), key
    vehicle = row["bodies"][0]
    for key, name in (("x_m", "landing_x_m"), ("y_m", "landing_y_m"), ("range_m", "landing_range_m")):
        assert vehicle[key] == pytest.approx(summary[name], rel=REL, abs=ABS), name
    spent = [body for body in summary["bodies"] if body.get("flown") and body.get("impact_x_m") is not None]
    assert [point["name"] for point in row["bodies"][1:]] == [body["name"] for body in spent]
    for point, body in zip(row["bodies"][1:], spent):
        assert (point["x_m"], point["y_m"]) == pytest.approx((body["impact_x_m"], body["impact_y_m"]), rel=REL, abs=ABS)


def hourly_config(tmp_path: Path, **tables) -> Path:
    """Return the worked example's configuration (WINDOW_CONFIG) with its paths absolute and
    tables added, written to tmp_path."""
    raw = tomllib.loads(WINDOW_CONFIG.read_text())
    for key in ("thrust_curve", "drag_curve"):
        raw["stages"][0][key] = str((WINDOW_CONFIG.parent / raw["stages"][0][key]).resolve())
    raw["wind"]["file"] = str(HOURLY)
    raw.update(tables)
    path = tmp_path / "hourly.toml"
    path.write_text(tomli_w.dumps(raw))
    return path


@pytest.mark.parametrize(("start", "end", "step"), [("2020-02-22T00:00Z", "2020-02-22T18:00Z", "6h"),
                                                    ("2020-02-22T12:00Z", "2020-02-22T13:00Z", "1h")])  # fmt: skip
def test_every_hour_of_the_bella_lui_file_is_its_run(tmp_path, start, end, step):
    """The shipped ERA5 file's five times (00, 06, 12, 18 every 6 h; 12 and 13 every hour)."""
    window = window_json(BELLA_LUI, "--from", start, "--to", end, "--step", step)
    expected = {"6h": ["00", "06", "12", "18"], "1h": ["12", "13"]}[step]
    assert [row["time_utc"] for row in window["hours"]] == [f"2020-02-22T{h}:00:00Z" for h in expected]
    assert window["wind_file"] == str(ERA5.resolve())
    for row in window["hours"]:
        assert_hour_is_run(row, run_summary(BELLA_LUI, row["time_utc"], tmp_path))
        vehicle = row["bodies"][0]
        assert (vehicle["latitude_deg"], vehicle["longitude_deg"]) == pytest.approx(SITE, abs=1e-3)  # tens of metres


def test_the_hourly_file_is_what_its_source_note_says(tmp_path):
    """make_hourly.py writes the shipped bytes again; its 15:00 wind is 13:00's x 4, turned 50 deg
    (SOURCE.md), read back through rtraj's own reader within the int16 packing (5e-4 m/s)."""
    spec = importlib.util.spec_from_file_location("make_hourly", HOURLY.parent / "make_hourly.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    module.main(tmp_path / "again.nc")
    assert hashlib.sha256((tmp_path / "again.nc").read_bytes()).hexdigest() == HOURLY_SHA256
    assert hashlib.sha256(HOURLY.read_bytes()).hexdigest() == HOURLY_SHA256
    from rtraj_cli.io.weather_reanalysis import read_reanalysis

    base = read_reanalysis(ERA5, datetime(2020, 2, 22, 13, tzinfo=UTC), *SITE)
    late = read_reanalysis(HOURLY, datetime(2020, 2, 22, 15, tzinfo=UTC), *SITE)
    turn = math.radians(50.0)
    east = 4.0 * (base.wind_east * math.cos(turn) - base.wind_north * math.sin(turn))
    north = 4.0 * (base.wind_east * math.sin(turn) + base.wind_north * math.cos(turn))
    assert late.wind_east == pytest.approx(east, abs=5e-4) and late.wind_north == pytest.approx(north, abs=5e-4)
    assert late.temperature == pytest.approx(base.temperature + 0.8, abs=5e-4)


def test_every_hour_of_a_six_hour_file_is_its_run_and_the_hours_differ(tmp_path):
    config = WINDOW_CONFIG
    window = window_json(config, "--from", "2020-02-22T10:00Z", "--to", "2020-02-22T15:00Z")
    hours = window["hours"]
    assert [row["time_utc"][11:13] for row in hours] == ["10", "11", "12", "13", "14", "15"]
    for row in hours:
        assert_hour_is_run(row, run_summary(config, row["time_utc"], tmp_path))
    points = [(row["bodies"][0]["x_m"], row["bodies"][0]["y_m"]) for row in hours]
    # the wind doubles every hour: each hour lands elsewhere (by more than a metre), and the
    # ground wind grows with it
    assert min(math.dist(a, b) for i, a in enumerate(points) for b in points[i + 1 :]) > 1.0
    winds = [row["ground_wind_m_s"] for row in hours]
    # (2e-3 m/s: the int16 packing's steps)
    assert all(later == pytest.approx(2.0 * earlier, abs=2e-3) for earlier, later in itertools.pairwise(winds))


def test_a_spent_stage_lands_each_hour_as_in_its_run(tmp_path):
    """The two-stage spaceport vehicle at Bella Lui's site: the booster's impact is a body of the row."""
    settings = ["--set", f"launch_site.latitude_deg={SITE[0]}", "--set", f"launch_site.longitude_deg={SITE[1]}",
                "--set", "wind.model=reanalysis", "--set", f"wind.file={HOURLY}",
                "--set", "wind.time=2020-02-22T13:00Z"]  # fmt: skip
    spaceport = ROOT / "configs/spaceport.toml"
    window = window_json(spaceport, *settings, "--from", "2020-02-22T14:00Z", "--to", "2020-02-22T15:00Z")
    for row in window["hours"]:
        assert [point["name"] for point in row["bodies"]] == ["vehicle", "stage1"]
        assert_hour_is_run(row, run_summary(spaceport, row["time_utc"], tmp_path, *settings))


@pytest.fixture(scope="module")
def aimed_window(tmp_path_factory):
    """Three hours of the six-hour file, aimed, with a campaign of 20 flights an hour, written to -o."""
    tmp_path = tmp_path_factory.mktemp("window")
    config = WINDOW_CONFIG
    out = tmp_path / "out"
    result = invoke("window", config, "--from", "2020-02-22T13:00Z", "--to", "2020-02-22T15:00Z", "--aim", "-n", "20",
                    "--solver", "compiled", "--json", "-o", out)  # fmt: skip
    assert result.exit_code == 0, result.output
    return config, out, json.loads(result.stdout), tmp_path


def test_each_hour_is_aimed_as_rtraj_aim_aims_it(aimed_window):
    config, _, window, _ = aimed_window
    for row in window["hours"]:
        result = invoke("aim", config, "--set", f"wind.time={row['time_utc']}", "--solver", "compiled", "--json")
        assert result.exit_code == 0, result.output
        alone = json.loads(result.stdout)
        for key in ("rail_inclination_deg", "rail_azimuth_deg", "rail_heading_deg"):
            assert row["aim"][key] == pytest.approx(alone["corrected"][key], rel=REL, abs=ABS), key
        assert row["aim"]["miss_without_correction_m"] == pytest.approx(alone["miss_without_correction_m"], rel=REL)
        target = (row["aim"]["target_x_m"], row["aim"]["target_y_m"])
        tolerance = max(1.0, 1e-4 * math.hypot(*target))  # issue 24's: 1 m or 1e-4 of the range
        assert row["aim"]["reached"] and math.dist(row["aim"]["landing_aimed_m"], target) <= tolerance
    # the stronger the wind, the farther the unaimed flight lands from the calm one
    misses = [row["aim"]["miss_without_correction_m"] for row in window["hours"]]
    assert misses == sorted(misses) and misses[-1] > 3.0 * misses[0]


def test_each_hour_campaign_is_rtraj_montecarlo_of_the_aimed_configuration(aimed_window):
    """The 15:00 campaign: `rtraj aim --write` of that hour, then `rtraj montecarlo` of the file written."""
    config, out, window, tmp_path = aimed_window
    row = window["hours"][-1]
    campaign = row["campaign"]
    assert campaign["samples"] == 20 and campaign["ok"] == 20 and campaign["rail_setting"] == "aimed"
    stored = json.loads((out / campaign["directory"] / "dispersion.json").read_text())
    aimed = tmp_path / "aimed.toml"
    result = invoke("aim", config, "--set", f"wind.time={row['time_utc']}", "--solver", "compiled", "--write", aimed)
    assert result.exit_code == 0, result.output
    result = invoke("montecarlo", aimed, "-n", "20", "--solver", "compiled", "-q", "-o", tmp_path / "mc")
    assert result.exit_code == 0, result.output
    alone = json.loads((tmp_path / "mc" / "dispersion.json").read_text())
    for statistics in (stored, alone):
        assert campaign["apogee_mean_m"] == pytest.approx(statistics["statistics"]["apogee_m"]["mean"], rel=REL)
        assert campaign["apogee_std_m"] == pytest.approx(statistics["statistics"]["apogee_m"]["std"], rel=REL)
        ellipse = next(e for e in statistics["landing"]["ellipses"] if e["sigma"] == 3)
        vehicle = campaign["bodies"][0]
        assert vehicle["semi_major_3sigma_m"] == pytest.approx(ellipse["semi_major_m"], rel=REL)
        assert vehicle["semi_minor_3sigma_m"] == pytest.approx(ellipse["semi_minor_m"], rel=REL)
        assert (vehicle["mean_x_m"], vehicle["mean_y_m"]) == pytest.approx(statistics["landing"]["centre_m"], rel=REL)
    assert campaign["containment"] is None  # no [range] boundary: the column stays empty


def test_the_files_hold_the_hours(aimed_window):
    _, out, window, _ = aimed_window
    assert json.loads((out / "window.json").read_text())["hours"] == window["hours"]
    geojson = json.loads((out / "window.geojson").read_text())
    landings = [f for f in geojson["features"] if f["properties"]["kind"] == "landing"]
    assert [f["properties"]["time_utc"] for f in landings] == [row["time_utc"] for row in window["hours"]]
    for feature, row in zip(landings, window["hours"]):
        vehicle = row["bodies"][0]
        lon, lat, _ = feature["geometry"]["coordinates"]
        assert (lat, lon) == pytest.approx((vehicle["latitude_deg"], vehicle["longitude_deg"]), abs=1e-8)
    ellipses = [f for f in geojson["features"] if f["properties"]["kind"] == "ellipse"]
    assert len(ellipses) == 3 and all(f["properties"]["sigma"] == 3 for f in ellipses)
    kml = ElementTree.parse(out / "window.kml").getroot()
    placemarks = kml.findall(".//{http://www.opengis.net/kml/2.2}Placemark")
    assert len(placemarks) == len(geojson["features"])
    assert (out / "landing_shift.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(path.name for path in (out / "campaigns").iterdir()) == ["20200222T1300Z", "20200222T1400Z",
                                                                            "20200222T1500Z"]  # fmt: skip


def test_the_plot_draws_each_hour_landing_point(aimed_window):
    from rtraj_cli.present.window_outputs import landing_shift_figure

    _, _, window, _ = aimed_window
    figure = landing_shift_figure(window)
    x_panel, y_panel, aim_panel = figure.axes[:3]
    for axes, key in ((x_panel, "x_m"), (y_panel, "y_m")):
        label = "vehicle landing, configured setting"
        configured = next(line for line in axes.get_lines() if line.get_label() == label)
        assert list(configured.get_ydata()) == [row["bodies"][0][key] for row in window["hours"]]
    inclination = aim_panel.get_lines()[0]
    assert list(inclination.get_ydata()) == [row["aim"]["rail_inclination_deg"] for row in window["hours"]]


def test_a_containment_entry_fills_its_column():
    """The place left for the campaigns' containment figures (another part of issue 24)."""
    from rtraj_cli.present.window_views import campaign_figures, containment_text, window_tables

    ellipse = {"sigma": 3, "semi_major_m": 30.0, "semi_minor_m": 10.0, "orientation_deg": 5.0, "centre_m": [1.0, 2.0]}
    statistics = {"samples": 100, "seed": 1, "counts": {"ok": 100},
                  "statistics": {"apogee_m": {"mean": 450.0, "std": 3.0}},
                  "landing": {"n": 100, "centre_m": [1.0, 2.0], "covariance_m2": [[100.0, 0.0], [0.0, 25.0]],
                              "ellipses": [ellipse]},
                  # the shape analysis.containment gives dispersion.json (its keep-out zone's figures the larger)
                  "containment": {"boundary": "field.geojson", "keep_out": ["road.kml"], "confidence": 0.95,
                                  "bodies": {"vehicle": {
                                      "outside_boundary": {"count": 1, "n": 100, "probability": 0.01,
                                                           "interval": [0.0003, 0.0545]},
                                      "keep_out": {"road": {"count": 2, "n": 100, "probability": 0.02,
                                                            "interval": [0.0024, 0.0704]}}}},
                                  "samples": [{"sample": 7, "body": "vehicle", "where": "in keep-out road",
                                               "x_m": 12.0, "y_m": 800.0}]}}  # fmt: skip
    figures = campaign_figures(statistics)
    assert figures["containment"] == statistics["containment"]
    assert figures["bodies"][0]["std_x_m"] == 10.0 and figures["bodies"][0]["std_y_m"] == 5.0
    assert containment_text(figures["containment"]) == "P 0.02 (<= 0.0704)"
    vehicle = {"body": 0, "name": "vehicle", "x_m": 1.0, "y_m": 2.0, "range_m": 2.2}
    row = {"time_utc": "2020-02-22T13:00:00Z", "apogee_m": 450.0, "bodies": [vehicle], "ground_wind_m_s": 1.0,
           "ground_wind_from_deg": 270.0, "ground_wind_exceeded": False, "aim": None, "campaign": figures}  # fmt: skip
    table = window_tables({"hours": [row], "aim": False, "samples": 100, "site": {"longitude_deg": None},
                           "max_ground_wind_m_s": 9.0, "title": ""})[-1]  # fmt: skip
    assert table.columns[-1].header == "containment" and list(table.columns[-1].cells) == ["P 0.02 (<= 0.0704)"]


@pytest.mark.parametrize(("args", "words"), [
    (["--from", "2020-02-22T12:00Z", "--to", "2020-02-22T20:00Z"],
     ["is not within", "bella_lui_weather_data_ERA5.nc", "2020-02-22 00:00Z", "2020-02-22 18:00Z"]),
    (["--from", "2020-02-21T23:00Z", "--to", "2020-02-22T06:00Z"], ["is not within", "2020-02-22 00:00Z"]),
    (["--from", "2020-02-22T12:00Z", "--to", "2020-02-22T13:00Z", "--step", "0"], ["--step '0'", "positive"]),
    (["--from", "2020-02-22T12:00Z", "--to", "2020-02-22T13:00Z", "--step", "-1h"], ["--step '-1h'", "positive"]),
    (["--from", "2020-02-22T12:00Z", "--to", "2020-02-22T13:00Z", "--step", "1 fortnight"], ["--step", "duration"]),
    (["--from", "2020-02-22T13:00Z", "--to", "2020-02-22T12:00Z"], ["--from 2020-02-22 13:00Z is after --to"]),
    (["--from", "2020-02-22T06:00Z", "--to", "2020-02-22T12:00Z"], ["holds no 2020-02-22 07:00Z", "06:00Z"]),
    (["--from", "noon", "--to", "2020-02-22T12:00Z"], ["--from 'noon'", "ISO 8601"]),
    (["--from", "2020-02-22T12:00Z", "--to", "2020-02-22T13:00Z", "--set", "wind.model=none"], ["wind.model = 'none'"]),
    (["--from", "2020-02-22T12:00Z", "--to", "2020-02-22T13:00Z", "--target-xy", "1,2"], ["--aim"]),
])  # fmt: skip
def test_bad_input_is_one_line_and_exit_2(args, words):
    result = invoke("window", BELLA_LUI, *args, "--solver", "compiled")
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("rtraj: error: ") and "Traceback" not in result.output
    for word in words:
        assert word in lines[0]


@pytest.mark.parametrize(("text", "seconds"), [("30min", 1800), ("1h", 3600), ("3h", 10800), ("1h30min", 5400),
                                               ("PT1H", 3600), ("PT30M", 1800), ("P1D", 86400),
                                               ("90s", 90)])  # fmt: skip
def test_steps(text, seconds):
    from rtraj_cli.analysis.window import parse_step

    assert parse_step(text).total_seconds() == seconds


def test_a_range_boundary_fills_the_containment_column(tmp_path):
    """With [range] boundary the hours' campaigns hold containment figures (dispersion.json's,
    another part of issue 24): the window carries each hour's as its campaign wrote it."""
    boundary = tmp_path / "field.geojson"
    west, east, south, north = SITE[1] - 0.003, SITE[1] + 0.00025, SITE[0] - 0.003, SITE[0] + 0.003  # east edge ~19 m
    ring = [[west, south], [east, south], [east, north], [west, north], [west, south]]
    boundary.write_text(json.dumps({"type": "Polygon", "coordinates": [ring]}))
    config = hourly_config(tmp_path, range={"boundary": str(boundary)})
    out = tmp_path / "out"
    window = window_json(config, "--from", "2020-02-22T14:00Z", "--to", "2020-02-22T15:00Z", "-n", "10", "-o", out)
    for row in window["hours"]:
        stored = json.loads((out / row["campaign"]["directory"] / "dispersion.json").read_text())
        assert row["campaign"]["containment"] == stored["containment"]
        assert stored["containment"]["bodies"]["vehicle"]["outside_boundary"]["n"] == 10
    result = invoke("window", config, "--from", "2020-02-22T14:00Z", "--to", "2020-02-22T15:00Z", "-n", "10",
                    "--solver", "compiled")  # fmt: skip
    assert result.exit_code == 0, result.output
    assert "containment" in result.stdout and "P " in result.stdout.split("containment", 1)[1]
