"""`rtraj hazard` (issue 24, range safety) on the command line, on the compiled engine.

What must hold: the separation distance is a quarter of each body's nominal apogee; the
maximum range of the no-recovery flight exceeds the configured setting's ballistic range
for every body; each limit (the ceiling above the site or above sea level, the least
rail-exit speed, the ground wind) is reported exceeded exactly when its figure crosses it,
with a warning line and exit status 0; hazard.json in ``-o DIR`` holds the JSON and the
report of DIR shows it (in headless Chromium); bad input is one line and exit 2.

The angle of the largest range: a projectile in dense air finds it below 45 deg of
elevation (tests/validation/test_hazard_closed_forms.py). The spaceport vehicle does not:
its two burns carry it out of the dense air and gravity turns its path over while it
climbs, so that its largest range needs a steep rail (some 66 deg of elevation, an
inclination of 24 deg from the vertical); that is tested here as what the physics gives.
"""

from __future__ import annotations

import json
import os

import pytest

from tests.conftest import SPACEPORT, invoke, one_stage_raw, spaceport_raw, write_config
from tests.integration import test_report_browser
from tests.integration.test_report_browser import Page, _loads_cleanly

pytest.importorskip("numba")

browser = test_report_browser.browser  # the headless Chromium fixture, shared
CONSTANT_WIND = ["--set", "wind.model=constant", "--set", "wind.speed_m_s=5", "--set", "wind.from_deg=250"]


def hazard_json(*args):
    result = invoke("hazard", *args, "--solver", "compiled", "--json")
    return result, (json.loads(result.stdout) if result.exit_code == 0 else None)


@pytest.fixture(scope="module")
def spaceport():
    result, data = hazard_json(SPACEPORT)
    assert result.exit_code == 0, result.output
    return data


@pytest.fixture(scope="module")
def one_stage(tmp_path_factory):
    return write_config(tmp_path_factory.mktemp("hazard"), one_stage_raw())


def test_spaceport_figures_per_body(spaceport):
    bodies = spaceport["bodies"]
    assert [body["name"] for body in bodies] == ["vehicle", "stage1"]
    for body in bodies:
        assert body["separation_distance_m"] == pytest.approx(body["nominal_apogee_m"] / 4.0, rel=1e-15)
        calm = body["max_range_calm"]
        assert calm["range_m"] > 2.0 * body["ballistic_range_m"]  # a steep nominal setting: far short of the worst
        assert 0.0 < calm["inclination_deg"] < spaceport["search_limit_deg"] and not calm["on_search_limit"]
        assert calm["impact_speed_m_s"] > 0.0 and calm["impact_time_s"] > 0.0 and calm["apogee_m"] > 0.0
        # no wind configured: the wind's figures are the calm ones
        assert body["max_range_wind"] == calm
    # the vehicle leaves the dense air: its worst setting is steep (see the module docstring)
    assert bodies[0]["max_range_calm"]["elevation_deg"] > 45.0
    # the rail's start goes below the ground beyond atan(Lcm / delr) = atan(2.2 / 0.184)
    assert spaceport["search_limit_deg"] == pytest.approx(85.215, abs=1e-3) and spaceport["notes"]
    assert spaceport["calm_wind"] and spaceport["exceeded"] == [] and spaceport["warnings"] == []
    assert [f["status"] for f in spaceport["findings"]] == ["no ceiling given", "ok", "ok"]
    assert spaceport["flights"] <= 60


def test_nominal_apogee_is_rtraj_runs(spaceport, tmp_path):
    result = invoke("run", SPACEPORT, "-o", tmp_path / "run", "--json", "--solver", "compiled")
    assert result.exit_code == 0, result.output
    summary = json.loads(result.stdout)
    assert spaceport["bodies"][0]["nominal_apogee_m"] == pytest.approx(summary["apogee_m"], rel=1e-12)
    assert spaceport["bodies"][1]["nominal_apogee_m"] == pytest.approx(summary["bodies"][0]["apogee_m"], rel=1e-12)
    assert spaceport["findings"][1]["value"] == pytest.approx(summary["rail_exit_speed_m_s"], rel=1e-12)


def test_one_stage_maximum_range_beyond_its_ballistic_nominal(one_stage):
    result, data = hazard_json(one_stage)
    assert result.exit_code == 0, result.output
    (body,) = data["bodies"]
    assert body["max_range_calm"]["range_m"] > body["ballistic_range_m"]


def test_a_wind_behind_carries_every_body_farther(tmp_path):
    result, data = hazard_json(SPACEPORT, *CONSTANT_WIND)
    assert result.exit_code == 0, result.output
    assert not data["calm_wind"]
    for body in data["bodies"]:
        assert body["max_range_wind"]["range_m"] > body["max_range_calm"]["range_m"]
        assert body["wind_turn_deg"] is not None


def _limits(config, *overrides):
    result, data = hazard_json(config, *(item for key in overrides for item in ("--set", key)))
    assert result.exit_code == 0, result.output  # an exceeded limit is a finding, not an error
    return result, {finding["check"]: finding for finding in data["findings"]}, data


@pytest.mark.parametrize("key", ["ceiling_agl_m", "ceiling_msl_m"])
def test_the_ceiling_is_exceeded_exactly_above_the_apogee(one_stage, key):
    _, _, data = _limits(one_stage)
    apogee = data["bodies"][0]["nominal_apogee_m"]
    above = apogee + (1401.0 if key == "ceiling_msl_m" else 0.0)  # the one-stage site's elevation
    for ceiling, exceeded in ((above + 0.01, False), (above - 0.01, True)):
        result, findings, _ = _limits(one_stage, f"range.{key}={ceiling!r}")
        assert findings["ceiling"]["exceeded"] is exceeded
        assert findings["ceiling"]["limit"] == pytest.approx(ceiling - (above - apogee), abs=1e-9)
        assert ("limit exceeded: apogee" in result.stderr) is exceeded


def test_the_rail_exit_speed_is_exceeded_exactly_below_the_least(one_stage):
    _, findings, _ = _limits(one_stage)
    speed = findings["rail_exit_speed"]["value"]
    for least, exceeded in ((speed - 0.01, False), (speed + 0.01, True)):
        result, findings, data = _limits(one_stage, f"range.min_rail_exit_speed_m_s={least!r}")
        assert findings["rail_exit_speed"]["exceeded"] is exceeded and findings["rail_exit_speed"]["limit"] == least
        assert (data["exceeded"] == ["rail_exit_speed"]) is exceeded
        assert ("limit exceeded: rail-exit speed" in result.stderr) is exceeded


def test_the_ground_wind_is_exceeded_exactly_above_the_limit(one_stage):
    wind = ["wind.model=constant", "wind.speed_m_s=5", "wind.from_deg=250"]
    for limit, exceeded in ((5.01, False), (4.99, True)):
        result, findings, _ = _limits(one_stage, *wind, f"range.max_ground_wind_m_s={limit}")
        assert findings["ground_wind"]["value"] == pytest.approx(5.0, abs=1e-12)
        assert findings["ground_wind"]["exceeded"] is exceeded
        assert ("limit exceeded: ground wind" in result.stderr) is exceeded


def test_one_body_and_the_table(one_stage):
    result, data = hazard_json(SPACEPORT, "--body", "1")
    assert result.exit_code == 0 and [body["body"] for body in data["bodies"]] == [1]
    table = invoke("hazard", one_stage, "--solver", "compiled")
    assert table.exit_code == 0, table.output
    for words in ("Vehicle (body 0)", "maximum range", "FAA minimum separation distance", "Findings",
                  "no ceiling given"):  # fmt: skip
        assert words in table.stdout


def test_output_directory_holds_the_json(one_stage, tmp_path):
    out = tmp_path / "figures"
    result = invoke("hazard", one_stage, "--solver", "compiled", "--json", "-o", out)
    assert result.exit_code == 0, result.output
    printed, written = json.loads(result.stdout), json.loads((out / "hazard.json").read_text())
    assert written == printed and written["kind"] == "rtraj hazard"
    assert sorted(os.listdir(out)) == ["hazard.json"]  # no temporary left
    again = invoke("hazard", one_stage, "--solver", "compiled", "-o", out)  # its own file: replaced
    assert again.exit_code == 0 and f"Figures written to {out / 'hazard.json'}" in again.stdout


def test_hazard_json_stays_when_the_flight_is_run_again(one_stage, tmp_path):
    out = tmp_path / "flight"
    assert invoke("run", one_stage, "-o", out, "-q", "--no-table", "--solver", "compiled").exit_code == 0
    assert invoke("hazard", one_stage, "-o", out, "--solver", "compiled", "--json").exit_code == 0
    written = (out / "hazard.json").read_text()
    again = invoke("run", one_stage, "-o", out, "-q", "--no-table", "--solver", "compiled")
    assert again.exit_code == 0, again.output
    assert (out / "hazard.json").read_text() == written and (out / "summary.json").exists()


def _one_line_error(result, *words):
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.output, result.output
    for word in words:
        assert word in lines[0]


def test_bad_input_is_one_line_and_exit_2(one_stage, tmp_path):
    _one_line_error(invoke("hazard", SPACEPORT, "--body", "2"), "--body 2", "spent stage 1")
    _one_line_error(invoke("hazard", one_stage, "--body", "-1"), "--body -1", "no spent stage")
    _one_line_error(invoke("hazard", one_stage, "--set", "range.min_rail_exit_speed_m_s=nan"),
                    "min_rail_exit_speed_m_s")  # fmt: skip
    _one_line_error(invoke("hazard", one_stage, "--set", "range.ceiling_agl_m=inf"), "ceiling_agl_m")
    _one_line_error(invoke("hazard", one_stage, "--solver", "fast"), "--solver")
    (tmp_path / "file").write_text("x")
    _one_line_error(invoke("hazard", one_stage, "-o", tmp_path / "file"), "-o", "not a directory")
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "hazard.json").write_text('{"my": "notes"}')
    _one_line_error(invoke("hazard", one_stage, "-o", tmp_path / "mine"), "is not a hazard.json of rtraj hazard")
    assert (tmp_path / "mine" / "hazard.json").read_text() == '{"my": "notes"}'


@pytest.fixture(scope="module")
def flight_with_hazard(tmp_path_factory):
    directory = tmp_path_factory.mktemp("hazard-report")
    config = write_config(directory, spaceport_raw())
    out = directory / "flight"
    assert invoke("run", config, "-o", out, "-q", "--no-table", "--solver", "compiled").exit_code == 0
    result = invoke("hazard", config, "-o", out, "--solver", "compiled", "--set", "range.ceiling_agl_m=60000")
    assert result.exit_code == 0, result.output
    assert invoke("report", out).exit_code == 0
    return out


def test_the_report_has_a_hazard_section(flight_with_hazard, tmp_path):
    html = (flight_with_hazard / "report.html").read_text()
    assert '<section id="hazard">' in html and "Spent stage 1 (body 1)" in html
    # a flight without hazard.json has none
    bare = tmp_path / "bare"
    assert invoke("run", SPACEPORT, "-o", bare, "-q", "--no-table", "--report", "--solver", "compiled").exit_code == 0
    assert 'id="hazard"' not in (bare / "report.html").read_text()


def test_the_hazard_section_in_the_browser(browser, flight_with_hazard, tmp_path):
    page = Page(browser, flight_with_hazard / "report.html")
    _loads_cleanly(page)
    data = json.loads((flight_with_hazard / "hazard.json").read_text())
    for k, body in enumerate(data["bodies"]):
        rows = {row[0]: row for row in page.rows(f"#hazard-body-{k}")}
        assert float(rows["maximum range"][1]) == pytest.approx(body["max_range_calm"]["range_m"], abs=0.05)
        assert float(rows["FAA minimum separation distance (apogee / 4)"][1]) == pytest.approx(
            body["separation_distance_m"], rel=1e-5)  # fmt: skip
    findings = page.rows("#hazard-findings")
    assert [row[3] for row in findings] == ["exceeded", "ok", "ok"]
    assert page.page.is_visible("#hazard") and page.page.locator("#hazard .warnings li").count() == 1
    page.page.locator("#hazard").screenshot(path=str(tmp_path / "hazard.png"))
    assert (tmp_path / "hazard.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    page.page.close()

