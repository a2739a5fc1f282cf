"""PNG plots of a Monte Carlo campaign directory (samples.parquet and dispersion.json).

The figures only read the campaign's files: the landing points and apogees of the
flights that succeeded, and the ellipses and statistics of dispersion.json. The running
mean and standard deviation of the convergence figure come from
``rtraj_cli.campaign.statistics.running_statistics``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pyarrow as pa
from matplotlib.figure import Figure
from matplotlib.patches import Ellipse
from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar

from rtraj_cli.campaign.run import read_campaign
from rtraj_cli.campaign.statistics import running_statistics
from rtraj_cli.io.arrow_arrays import numpy_column
from rtraj_cli.io.results import write_atomic
from rtraj_cli.present.plot_axes import DPI, KM_ABOVE_M, drawing, write_png

ELLIPSE_COLOURS = ("#d1495b", "#e09f1f", "#6a4c93")
# the vehicle's landing points, then each spent stage's impact points
POINT_COLOURS = ("#1f4e9c", "#7f7f7f", "#8c564b", "#bcbd22", "#17becf")
POINT_MARKERS = ("o", "s", "D", "v", "P")


def _ok(samples: pa.Table, name: str) -> np.ndarray:
    """Return a result column over the samples that flew, without missing values."""
    status = np.array(samples.column("status").to_pylist(), dtype=object)
    values = numpy_column(samples.column(name)).astype(float)[status == "ok"]
    return values[np.isfinite(values)]


def _scale(extent: float) -> tuple[float, str]:
    """Return (metres per plotted unit, unit) for lengths spanning ``extent`` metres."""
    return (1000.0, "km") if extent > KM_ABOVE_M else (1.0, "m")


def _nice_length(span: float) -> float:
    """Return a round length (1, 2 or 5 x 10^k) of about a fifth of ``span``."""
    target = max(span / 5.0, 1e-9)
    power = 10.0 ** math.floor(math.log10(target))
    return next(step * power for step in (5.0, 2.0, 1.0) if step * power <= target)


def _groups(samples: pa.Table, statistics: dict) -> list[tuple[str, np.ndarray, np.ndarray, dict]]:
    """Return (label, x, y, ellipses) of the vehicle's landing and each spent stage's impact."""
    groups = [("vehicle, landing", _ok(samples, "landing_x_m"), _ok(samples, "landing_y_m"), statistics["landing"])]
    for body, impacts in (statistics.get("impacts") or {}).items():
        x, y = _ok(samples, f"{body}_impact_x_m"), _ok(samples, f"{body}_impact_y_m")
        groups.append((f"{body.replace('stage', 'stage ')}, impact", x, y, impacts))
    return groups


def landing_figure(samples: pa.Table, statistics: dict) -> Figure:
    """Return the landing points with their 1-, 2- and 3-sigma ellipses, the site and a scale.

    The vehicle's landing points, and each spent stage's impact points with its own
    ellipses, in a marker and colour of its own.
    """
    groups = _groups(samples, statistics)
    reach = [1.0]
    for _, x, y, found in groups:
        reach += [abs(v) for v in (*x, *y)]
        reach += [e["semi_major_m"] + max(map(abs, e["centre_m"])) for e in found.get("ellipses") or []]
    factor, unit = _scale(max(reach))
    figure = Figure(figsize=(8.6, 6.0), layout="constrained")
    axes = figure.add_subplot()
    for index, (label, x, y, found) in enumerate(groups):
        points, marker = POINT_COLOURS[index % len(POINT_COLOURS)], POINT_MARKERS[index % len(POINT_MARKERS)]
        axes.scatter(x / factor, y / factor, s=9, color=points, alpha=0.55, linewidths=0, marker=marker,
                     label=f"{label} points ({len(x)})", gid=f"points-{index}")  # fmt: skip
        style = "-" if index == 0 else (0, (4, 2))
        for ellipse, colour in zip(found.get("ellipses") or [], ELLIPSE_COLOURS):
            cx, cy = ellipse["centre_m"]
            axes.add_patch(
                Ellipse(
                    (cx / factor, cy / factor),
                    width=2 * ellipse["semi_major_m"] / factor,
                    height=2 * ellipse["semi_minor_m"] / factor,
                    angle=ellipse["orientation_deg"],
                    fill=False,
                    color=colour,
                    linewidth=1.4,
                    linestyle=style,
                    label=f"{ellipse['sigma']}-sigma ellipse ({ellipse['probability']:.1%})" if index == 0 else None,
                )
            )
        if found.get("centre_m"):
            cx, cy = found["centre_m"]
            axes.plot(cx / factor, cy / factor, "+", color="#3d3d3d", markersize=10,
                      label="mean landing point" if index == 0 else None)  # fmt: skip
    axes.plot(0.0, 0.0, "^", color="#2a9d55", markersize=9, label="launch site")
    if "containment" in statistics:
        _range_areas(axes, statistics["containment"], factor)
    axes.set_aspect("equal", adjustable="datalim")
    axes.autoscale_view()
    axes.set_xlabel(f"x [{unit}]")
    axes.set_ylabel(f"y [{unit}]")
    flights = len(groups[0][1])
    what = "Landing points" if len(groups) == 1 else "Landing and impact points"
    axes.set_title(f"{what} of {flights} flights (seed {statistics['seed']})")
    axes.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8, borderaxespad=0.0)  # beside: the points fill the axes
    left, right = axes.get_xlim()
    length = _nice_length(right - left)
    label = f"{length:g} {unit}"
    axes.add_artist(
        AnchoredSizeBar(
            axes.transData, length, label, "lower right", frameon=False, size_vertical=0
        )
    )
    return figure


def _range_areas(axes, section: dict, factor: float) -> None:
    """Draw the [range] areas (the boundary's edge, the keep-out zones filled) and mark the
    points that count against the range, the view kept on the points (an area may be large)."""
    from matplotlib.patches import Polygon

    limits = axes.dataLim.frozen()
    for area in section["outlines"]:
        boundary = area["kind"] == "boundary"
        for polygon in area["polygons"]:
            for r, ring in enumerate([polygon["exterior"], *polygon["interiors"]]):
                label = (f"boundary ({area['name']})" if boundary else f"keep-out ({area['name']})") if r == 0 else None
                axes.add_patch(Polygon(np.asarray(ring) / factor, closed=True, fill=not boundary and r == 0,
                                       facecolor="#d62828" if not boundary else "none", alpha=0.25 if not boundary else 1.0,
                                       edgecolor="#1d3557" if boundary else "#d62828", linestyle="--" if boundary else "-",
                                       linewidth=1.3, label=label if r == 0 and polygon is area["polygons"][0] else None,
                                       zorder=0.5))  # fmt: skip
    flagged = section["samples"]
    if flagged:
        axes.scatter([p["x_m"] / factor for p in flagged], [p["y_m"] / factor for p in flagged], s=22, marker="x",
                     color="#d62828", linewidths=1.0, label=f"against the range ({section['samples_total']})")  # fmt: skip
    axes.dataLim.set(limits)  # the view is the points' and the ellipses', not the areas'


def apogee_figure(samples: pa.Table, statistics: dict) -> Figure:
    """Return the histogram of the apogee with its mean and 5th and 95th percentiles."""
    apogee = _ok(samples, "apogee_m")
    stats = statistics["statistics"]["apogee_m"]
    factor, unit = _scale(max(apogee, default=1.0))
    figure = Figure(figsize=(6.4, 4.2), layout="constrained")
    axes = figure.add_subplot()
    if len(apogee):
        axes.hist(apogee / factor, bins="auto", color="#1f4e9c", alpha=0.75)
    if stats["mean"] is not None:
        axes.axvline(
            stats["mean"] / factor,
            color="#d1495b",
            label=f"mean {stats['mean'] / factor:.4g} {unit}",
        )
    if stats["p5"] is not None:
        for key, style in (("p5", "--"), ("p95", ":")):
            axes.axvline(stats[key] / factor, color="#3d3d3d", linestyle=style,
                         label=f"{key} {stats[key] / factor:.4g} {unit}")  # fmt: skip
    spread = f", std {stats['std'] / factor:.3g} {unit}" if stats["std"] is not None else ""
    axes.set_title(f"Apogee above the site, {len(apogee)} flights{spread}")
    axes.set_xlabel(f"apogee [{unit}]")
    axes.set_ylabel("flights")
    axes.legend(loc="best")
    return figure


def convergence_figure(samples: pa.Table, statistics: dict) -> Figure:
    """Return the running mean (with its standard error) and standard deviation against N."""
    quantities = (("apogee_m", "apogee"), ("landing_range_m", "landing range"))
    figure = Figure(figsize=(8.0, 5.6), layout="constrained")
    grid = figure.subplots(2, 2, sharex=True, squeeze=False)
    for column, (name, label) in enumerate(quantities):
        values = _ok(samples, name)
        factor, unit = _scale(max(np.abs(values), default=1.0))
        count, mean, std = running_statistics(values / factor)
        top, bottom = grid[0, column], grid[1, column]
        top.plot(count, mean)
        with np.errstate(invalid="ignore"):
            error = std / np.sqrt(count)
        top.fill_between(
            count, mean - error, mean + error, alpha=0.25, linewidth=0, label="mean +- std/sqrt(N)"
        )
        bottom.plot(count, std)
        if len(values):
            top.axhline(mean[-1], color="#3d3d3d", linestyle="--", linewidth=0.8)
            bottom.axhline(std[-1], color="#3d3d3d", linestyle="--", linewidth=0.8)
        top.set_title(f"{label}: running mean")
        top.set_ylabel(f"mean [{unit}]")
        top.legend(loc="best")
        bottom.set_title(f"{label}: running standard deviation")
        bottom.set_ylabel(f"std [{unit}]")
        bottom.set_xlabel("flights N")
    return figure


FIGURES: dict[str, tuple[Callable[[pa.Table, dict], Figure], str]] = {
    "landing": (landing_figure, "landing points, 1-, 2- and 3-sigma ellipses, launch site, scale"),
    "apogee_histogram": (apogee_figure, "apogee histogram with mean and 5th/95th percentiles"),
    "convergence": (convergence_figure, "running mean and standard deviation against N"),
}


def write_campaign_plots(directory: str | Path, outdir: str | Path | None = None) -> list[Path]:
    """Write every figure of FIGURES as ``<outdir>/<name>.png``; return the paths written.

    outdir defaults to ``<directory>/plots``, as for a flight. Raises InputError when the
    directory is not a readable campaign.
    """
    samples, statistics = read_campaign(directory)
    outdir = Path(directory) / "plots" if outdir is None else Path(outdir)
    return write_figures(samples, statistics, outdir)


def write_figures(samples: pa.Table, statistics: dict, outdir: Path) -> list[Path]:
    """Write every figure of FIGURES of a campaign's samples into ``outdir``; return the paths."""
    paths = []
    with drawing():
        for name, (make, _) in FIGURES.items():
            drawn = make(samples, statistics)
            path = Path(outdir) / f"{name}.png"
            write_atomic(path, lambda p, f=drawn: write_png(f, p, DPI))
            paths.append(path)
    return paths
