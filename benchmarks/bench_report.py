"""Size of the spaceport flight's HTML report, and how fast headless Chromium renders it.

Run:  python benchmarks/bench_report.py [--repeat N]

The flight is run once into a temporary directory and `rtraj report` writes its page
(timed as a user meets it: a fresh interpreter, imports included). The page is then opened
N times in the system's Chromium (/usr/bin/chromium, driven by Playwright, a new page each
time): the render time is from `goto` to the load event with every image decoded
(`img.decode()` resolved). Targets (issue 13): under 3 MB, under 2 s.

With ``--screenshot PATH`` it also writes the top of the page as a PNG, as the one in
docs/images/report.png (``--screenshot docs/images/report.png``).
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "configs" / "spaceport.toml"
SIZE_TARGET_MB = 3.0
RENDER_TARGET_S = 2.0
CHROMIUM = "/usr/bin/chromium"
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]  # fmt: skip


def rtraj(*args: str) -> float:
    """Run an rtraj command in a fresh interpreter; return its wall time [s]."""
    started = time.perf_counter()
    subprocess.run([sys.executable, "-m", "rtraj_cli", *args], check=True, capture_output=True)
    return time.perf_counter() - started


def render_times(page_path: Path, repeat: int, screenshot: Path | None = None) -> list[float]:
    """Return the times [s] from goto to the load event with all images decoded."""
    from playwright.sync_api import sync_playwright

    times = []
    with tempfile.TemporaryDirectory() as profile, sync_playwright() as playwright:
        context = playwright.chromium.launch_persistent_context(
            profile, executable_path=CHROMIUM, headless=True, args=ARGS
        )
        for _ in range(repeat):
            page = context.new_page()
            started = time.perf_counter()
            page.goto(page_path.as_uri(), wait_until="load")
            page.evaluate("() => Promise.all(Array.from(document.images, image => image.decode()))")
            times.append(time.perf_counter() - started)
            if screenshot is not None:
                page.set_viewport_size({"width": 1000, "height": 1500})
                page.screenshot(path=str(screenshot))
                screenshot = None
            page.close()
        context.close()
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--screenshot", type=Path, help="also write the top of the page as a PNG here")
    options = parser.parse_args()
    with tempfile.TemporaryDirectory() as work:
        results = Path(work) / "spaceport"
        rtraj("run", str(CONFIG), "-o", str(results), "-q")
        page = results / "report.html"
        command = rtraj("report", str(results), "-o", str(page))
        size_mb = page.stat().st_size / 1e6
        times = render_times(page, options.repeat, options.screenshot)
    print(f"rtraj report (command, fresh interpreter): {command:.2f} s")
    print(f"report size: {size_mb:.2f} MB (target < {SIZE_TARGET_MB:g} MB): {'ok' if size_mb < SIZE_TARGET_MB else 'OVER'}")
    print(
        f"render in Chromium, goto to load + images decoded, {len(times)} runs: "
        f"median {statistics.median(times):.3f} s, min {min(times):.3f} s, max {max(times):.3f} s "
        f"(target < {RENDER_TARGET_S:g} s): {'ok' if max(times) < RENDER_TARGET_S else 'OVER'}"
    )


if __name__ == "__main__":
    main()
