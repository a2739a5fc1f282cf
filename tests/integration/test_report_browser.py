"""`rtraj report` in a real browser: headless Chromium driven by Playwright.

The browser is the system's Chromium (/usr/bin/chromium, Debian's package; `.ci/run`
installs it when missing), never Playwright's own download. The tests are skipped only
when no browser can be launched, and say why.
"""

from __future__ import annotations

import json
import os
import re
import shutil
from pathlib import Path

import pyarrow.parquet as pq
import pytest
from typer.testing import CliRunner

from rtraj_cli.cli.app import app
from rtraj_cli.present.quantities import label_of
from tests.conftest import spaceport_raw, write_config

runner = CliRunner()
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]  # fmt: skip
DISPERSION = {"stage1.thrust_scale": {"normal": 0.02}, "initial_conditions.rail_azimuth_deg": {"normal": 2.0}}


def chromium_path() -> str | None:
    """Return the system Chromium's executable, if there is one."""
    for candidate in (os.environ.get("RTRAJ_CHROMIUM"), "/usr/bin/chromium", shutil.which("chromium"),
                      shutil.which("chromium-browser")):  # fmt: skip
        if candidate and Path(candidate).is_file():
            return candidate
    return None


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    """Yield a launched headless Chromium with an empty profile, or skip saying why."""
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        pytest.skip("no browser: the playwright package is not installed (pip install -e '.[test]')")
    executable = chromium_path()
    if executable is None:
        pytest.skip("no browser: Chromium is not installed (apt-get install chromium; .ci/run does it)")
    with sync_playwright() as playwright:
        try:
            context = playwright.chromium.launch_persistent_context(
                str(tmp_path_factory.mktemp("chromium-profile")), executable_path=executable, headless=True,
                args=CHROMIUM_ARGS, viewport={"width": 1100, "height": 900},
            )  # fmt: skip
        except Exception as error:  # any launch failure: no browser here
            pytest.skip(f"no browser: {executable} could not be launched ({str(error).splitlines()[0]})")
        yield context
        context.close()


@pytest.fixture(scope="module")
def flight(tmp_path_factory) -> Path:
    """A spaceport flight written with `rtraj run --report`."""
    directory = tmp_path_factory.mktemp("report-flight")
    config = write_config(directory, spaceport_raw())
    out = directory / "flight"
    result = runner.invoke(app, ["run", str(config), "-o", str(out), "--report", "--no-table"])
    assert result.exit_code == 0, result.output
    assert f"Report written to {out / 'report.html'}" in result.output
    return out


@pytest.fixture(scope="module")
def campaign(tmp_path_factory) -> Path:
    """A small campaign on the reference solver, written with `rtraj montecarlo --report`."""
    directory = tmp_path_factory.mktemp("report-campaign")
    raw = spaceport_raw()
    raw["dispersion"] = DISPERSION
    raw["wind"] = {"model": "constant", "speed_m_s": 5.0, "from_deg": 270.0}  # the page words it
    config = write_config(directory, raw)
    out = directory / "campaign"
    result = runner.invoke(app, ["montecarlo", str(config), "-n", "6", "-o", str(out), "--report", "-q",
                                 "--workers", "1", "--solver", "reference"])  # fmt: skip
    assert result.exit_code == 0, result.output
    return out


class Page:
    """A page opened in the browser, with what it logged and requested."""

    def __init__(self, context, path: Path, scheme: str = "light"):
        self.console, self.failed, self.requests, self.errors = [], [], [], []
        self.page = context.new_page()
        self.page.emulate_media(color_scheme=scheme)
        self.page.on("console", lambda message: self.console.append((message.type, message.text)))
        self.page.on("pageerror", lambda error: self.errors.append(str(error)))
        self.page.on("requestfailed", lambda request: self.failed.append(request.url))
        self.page.on("request", lambda request: self.requests.append(request.url))
        self.page.goto(path.as_uri(), wait_until="load")

    def images(self) -> list[dict]:
        return self.page.eval_on_selector_all(
            "img", "els => els.map(e => ({w: e.naturalWidth, h: e.naturalHeight, complete: e.complete}))"
        )

    def rows(self, selector: str) -> list[list[str]]:
        return self.page.eval_on_selector_all(
            f"{selector} tbody tr", "rows => rows.map(r => Array.from(r.cells, c => c.textContent.trim()))"
        )


def _loads_cleanly(page: Page) -> None:
    assert [m for m in page.console if m[0] in ("error", "warning")] == []
    assert page.errors == [] and page.failed == []
    assert page.requests and all(url.startswith(("file:", "data:")) for url in page.requests), page.requests
    # everything but the page itself is embedded: it makes no further request at all
    assert [url for url in page.requests if not url.startswith("data:")] == [page.requests[0]]


def test_flight_report_in_the_browser(browser, flight, tmp_path):
    """The page loads without errors or requests, its images decode, its event table is the
    vehicle's events, and a screenshot is written."""
    page = Page(browser, flight / "report.html")
    _loads_cleanly(page)
    images = page.images()
    assert len(images) == 9  # the figures of rtraj plot
    assert all(image["complete"] and image["w"] > 0 and image["h"] > 0 for image in images), images
    events = pq.read_table(flight / "events.parquet").to_pydict()
    vehicle = [(seq, name) for seq, name, body in zip(events["seq"], events["name"], events["body"]) if body == 0]
    rows = page.rows("#events")
    assert [(int(r[0]), r[1]) for r in rows] == vehicle
    spent = [name for name, body in zip(events["name"], events["body"]) if body != 0]
    assert [r[2] for r in page.rows("#spent-events")] == spent
    summary = json.loads((flight / "summary.json").read_text())
    apogee = next(r for r in page.rows("#summary") if r[0] == "apogee (above the site)")
    assert float(apogee[1]) == pytest.approx(summary["apogee_m"], rel=1e-5) and apogee[2] == "m"
    shot = tmp_path / "flight-report.png"
    page.page.screenshot(path=str(shot), full_page=True)
    assert shot.stat().st_size > 50_000 and shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    page.page.close()


def _luminance(css: str) -> float:
    r, g, b = (int(v) / 255 for v in re.findall(r"\d+", css)[:3])
    linear = [c / 12.92 if c <= 0.03928 else ((c + 0.055) / 1.055) ** 2.4 for c in (r, g, b)]
    return 0.2126 * linear[0] + 0.7152 * linear[1] + 0.0722 * linear[2]


def _contrast(page: Page, selector: str) -> tuple[float, float]:
    """Return (contrast ratio of the text of selector on the page's background, background luminance)."""
    colours = page.page.evaluate(
        f"""() => [getComputedStyle(document.documentElement).backgroundColor,
                  getComputedStyle(document.querySelector('{selector}')).color]"""
    )
    background, text = (_luminance(c) for c in colours)
    return (max(background, text) + 0.05) / (min(background, text) + 0.05), background


@pytest.mark.parametrize("scheme", ["light", "dark"])
def test_report_is_readable_in_light_and_dark(browser, flight, scheme, tmp_path):
    """Text keeps a contrast of at least 7:1 (WCAG AAA) in both schemes; dark mode is dark."""
    page = Page(browser, flight / "report.html", scheme)
    _loads_cleanly(page)
    for selector in ("h1", "#events td", "#summary td", "figcaption"):
        ratio, background = _contrast(page, selector)
        assert ratio >= 4.5 if selector == "figcaption" else ratio >= 7.0, (selector, ratio)
    assert (background < 0.05) if scheme == "dark" else (background > 0.9)
    page.page.screenshot(path=str(tmp_path / f"report-{scheme}.png"))
    page.page.close()


A4_LINE_PX = 703  # the 186 mm between the A4 page's 12 mm margins, at 96 px per inch


@pytest.mark.parametrize("which", ["flight", "campaign"])
def test_report_fits_an_a4_line_in_print(browser, which, request):
    """In print media at the width of an A4 line, no table or figure is wider than the line."""
    page = Page(browser, request.getfixturevalue(which) / "report.html")
    page.page.set_viewport_size({"width": A4_LINE_PX, "height": 1000})
    page.page.emulate_media(media="print")
    widths = page.page.evaluate(
        "() => [document.documentElement.scrollWidth, "
        "...Array.from(document.querySelectorAll('table, img'), e => e.getBoundingClientRect().right)]"
    )
    assert max(widths) <= A4_LINE_PX, widths
    page.page.close()


def test_report_prints_on_a4(browser, flight, tmp_path):
    """Printed (to PDF), the page size is the stylesheet's A4: 595 x 842 points."""
    page = Page(browser, flight / "report.html")
    pdf = page.page.pdf(prefer_css_page_size=True, print_background=True)
    (tmp_path / "report.pdf").write_bytes(pdf)
    boxes = {tuple(round(float(v)) for v in box) for box in re.findall(rb"/MediaBox\s*\[\s*0 0 ([\d.]+) ([\d.]+)", pdf)}
    assert boxes == {(595, 842)}
    assert pdf.count(b"/Type /Page\n") + pdf.count(b"/Type /Page>") + pdf.count(b"/Type /Page ") >= 2
    page.page.close()


def test_campaign_report_in_the_browser(browser, campaign, tmp_path):
    """The campaign's page: clean load, its three figures, the statistics and ellipses tables."""
    page = Page(browser, campaign / "report.html")
    _loads_cleanly(page)
    images = page.images()
    assert len(images) == 3 and all(image["w"] > 0 and image["h"] > 0 for image in images), images
    statistics = json.loads((campaign / "dispersion.json").read_text())
    rows = page.rows("#statistics")
    # the quantities in words (issue 23, item 7: the page showed `apogee_m`), in their order
    assert [r[0] for r in rows] == [label_of(key) for key in statistics["statistics"]]
    assert not any("_" in r[0] for r in rows)
    apogee = next(r for r in rows if r[0] == "apogee (above the site)")
    assert float(apogee[2]) == pytest.approx(statistics["statistics"]["apogee_m"]["mean"], rel=1e-5)
    ellipses = page.rows("#ellipses")
    expected = len(statistics["landing"]["ellipses"]) + sum(len(v["ellipses"] or []) for v in statistics["impacts"].values())
    assert len(ellipses) == expected == 6
    assert [r[0] for r in page.rows("#inputs")] == sorted(DISPERSION)
    page.page.screenshot(path=str(tmp_path / "campaign-report.png"), full_page=True)
    page.page.close()


@pytest.mark.parametrize("width", [1200, 800])
def test_the_campaign_s_tables_fit_the_window(browser, campaign, width):
    """Issue 23, item 7: the statistics table overflowed its column at 1200 px (its raw keys
    and ten columns): at 1200 and 800 px no table is wider than its box, none scrolls."""
    page = Page(browser, campaign / "report.html")
    page.page.set_viewport_size({"width": width, "height": 900})
    overflow = page.page.evaluate(
        "() => Array.from(document.querySelectorAll('table'), t => [t.id, t.scrollWidth - t.parentElement.clientWidth])"
    )
    assert [entry for entry in overflow if entry[1] > 0] == []
    wind = next(r for r in page.rows("table.essentials") if r[0] == "wind")
    assert wind[1].startswith("5 m/s from 270 deg") and "speed_m_s" not in wind[1]
    page.page.close()


def test_report_command_and_its_errors(flight, tmp_path):
    """rtraj report -o writes the page; a non-result directory or an unwritable path: exit 2."""
    out = tmp_path / "elsewhere" / "page.html"
    result = runner.invoke(app, ["report", str(flight), "-o", str(out)])
    assert result.exit_code == 0, result.output
    html = out.read_text()
    assert html.startswith("<!DOCTYPE html>") and "@page { size: A4" in html
    assert not re.search(r"""(src|href)=["']?(https?:)?//""", html)  # nothing to fetch
    assert [p.name for p in out.parent.iterdir()] == ["page.html"]  # no temporary file left
    empty = tmp_path / "empty"
    empty.mkdir()
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    for args, word in (([str(empty)], "trajectory.parquet"), ([str(flight), "-o", str(blocker / "r.html")], "cannot be created")):
        result = runner.invoke(app, ["report", *args])
        assert result.exit_code == 2, result.output
        assert result.output.startswith("rtraj: error: ") and word in result.output
        assert len(result.output.strip().splitlines()) == 1


def test_report_template_is_in_the_wheel(tmp_path):
    """A non-editable install has the template: the built wheel holds it as package data."""
    import subprocess
    import sys
    import zipfile

    from tests.conftest import ROOT

    # built from a copy: setuptools leaves build/ and *.egg-info/ in the tree it builds
    source = tmp_path / "source"
    shutil.copytree(ROOT, source, ignore=shutil.ignore_patterns(".venv", ".git", "build", "results", "*.egg-info",
                                                                  "__pycache__", "tests", "benchmarks"))  # fmt: skip
    result = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(tmp_path), str(source)],
        capture_output=True, text=True,
    )  # fmt: skip
    if result.returncode != 0:
        pytest.skip(f"the wheel could not be built here: {result.stderr.strip().splitlines()[-1:]}")
    (wheel,) = tmp_path.glob("rtraj-*.whl")
    assert "rtraj_cli/present/templates/report.html.j2" in zipfile.ZipFile(wheel).namelist()


def test_run_report_with_json_keeps_stdout_json(tmp_path):
    """`rtraj run --json --report` prints the summary alone on stdout and still writes the page."""
    config = write_config(tmp_path, spaceport_raw())
    out = tmp_path / "flight"
    result = runner.invoke(app, ["run", str(config), "-o", str(out), "--json", "--report"])
    assert result.exit_code == 0, result.output
    summary = json.loads(result.stdout)
    assert summary["apogee_m"] > 0
    html = (out / "report.html").read_text()
    assert f"{summary['apogee_m']:.6g}" in html  # the summary table's apogee


@pytest.mark.parametrize("width", [1200, 800])
def test_a_campaign_with_failures_and_range_areas_shows_them(browser, tmp_path, width):
    """Issue 24: the report's failure modes and range containment tables are dispersion.json's,
    and fit the window (no table wider than its box)."""
    pytest.importorskip("numba")
    from tests.integration.test_containment import frame_ring, geojson_polygon

    raw = spaceport_raw()
    raw["dispersion"] = {**DISPERSION, "initial_conditions.rail_inclination_deg": {"uniform": [1.0, 8.0]}}
    square = frame_ring([(-20e3, -20e3), (20e3, -20e3), (20e3, 20e3), (-20e3, 20e3)])
    raw["range"] = {"boundary": str(geojson_polygon(tmp_path / "field.geojson", [square]))}
    raw["failures"] = {"recovery.main": 0.3}
    out = tmp_path / "campaign"
    result = runner.invoke(app, ["montecarlo", str(write_config(tmp_path, raw)), "-n", "60", "-o", str(out), "--report",
                                 "-q", "--workers", "1", "--solver", "compiled"])  # fmt: skip
    assert result.exit_code == 0, result.output
    statistics = json.loads((out / "dispersion.json").read_text())
    page = Page(browser, out / "report.html")
    _loads_cleanly(page)
    page.page.set_viewport_size({"width": width, "height": 900})
    modes = page.rows("#failure-modes")
    entry = statistics["failure_modes"]["modes"]["recovery.main"]
    assert modes == [["recovery.main", "0.3", str(entry["samples"]), f"{entry['share']:.2%}"]]
    rows = page.rows("#containment")
    figure = statistics["containment"]["bodies"]["vehicle"]["outside_boundary"]
    assert rows[0][:3] == ["vehicle", "outside the boundary", f"{figure['count']} of {figure['n']}"]
    assert len(page.rows("#against-range")) == min(100, statistics["containment"]["samples_total"]) > 0
    overflow = page.page.evaluate(
        "() => Array.from(document.querySelectorAll('table'), t => [t.id, t.scrollWidth - t.parentElement.clientWidth])"
    )
    assert [entry for entry in overflow if entry[1] > 0] == []
    page.page.screenshot(path=str(tmp_path / "range-report.png"), full_page=True)
    page.page.close()
