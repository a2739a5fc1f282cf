"""What ``rtraj compare`` shows: the rich tables of the metrics and one figure per quantity;
against a flight log also the phases' table and the overlay of both altitudes."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from rich.table import Table

from rtraj_cli.io.reference_solution import SCALARS

if TYPE_CHECKING:
    from rtraj_cli.analysis.compare import Comparison, QuantityComparison
    from rtraj_cli.analysis.compare_log import LogComparison


def write_comparison_plots(
    outdir: Path, comparison: Comparison, metadata: dict[str, str]
) -> list[Path]:
    """Write one PNG per quantity into outdir, ``compare_<quantity>.png``; return their paths."""
    from rtraj_cli.io.results import write_atomic
    from rtraj_cli.present.plot_axes import drawing

    paths = []
    for name, q in comparison.quantities.items():
        path = outdir / f"compare_{name}.png"
        label = f"{metadata.get('reference_format', '')} {Path(metadata.get('reference', '')).name}"
        with drawing():
            figure = comparison_figure(comparison.t, q, label.strip() or "reference")
            write_atomic(path, lambda p, f=figure: f.savefig(p, format="png", dpi=120))
        paths.append(path)
    return paths


def comparison_figure(t: np.ndarray, q: QuantityComparison, reference_label: str):
    """Return the figure of one quantity: both solutions, the deltas, the cumulative norms."""
    from matplotlib.figure import Figure

    figure = Figure(figsize=(8, 9), layout="constrained")
    top, middle, bottom = figure.subplots(3, 1, sharex=True)
    unit = f" [{q.unit}]" if q.unit else " []"
    top.plot(t, q.reference[0], label=f"reference: {reference_label}", color="tab:orange")
    top.plot(t, q.rtraj[0], label="rtraj", color="tab:blue", linestyle="--")
    top.set_ylabel(q.name + unit)
    top.set_title(f"{q.name}: both solutions")
    top.legend(loc="best")
    for order, label in enumerate((q.name, f"d{q.name}/dt", f"d²{q.name}/dt²")):
        middle.plot(t, q.delta[order], label=f"δ of {label}")
    middle.set_ylabel("δ(ξ, η; t) []")
    middle.set_title("pointwise relative difference (eq. 3.4.2)")
    middle.legend(loc="best")
    for tau, label in (("1", "τ = 1 s"), ("t", "τ = t"), ("t1", "τ = t1")):
        bottom.plot(t, q.varsigma[tau], label=label)
    bottom.set_ylabel("ς(t; τ) []")
    bottom.set_xlabel("t [s]")
    bottom.set_title("cumulative norm (eqs. 3.4.3-3.4.4)")
    bottom.legend(loc="best")
    for axes in (top, middle, bottom):
        axes.grid(True, alpha=0.3)
    return figure


def _fmt(value: float, digits: int = 6) -> str:
    return f"{value:.{digits}g}" if math.isfinite(value) else "-"


def comparison_tables(comparison: Comparison) -> list[Table]:
    """Return the table of the scalar metrics and the table of the time series' norms."""
    scalars = Table(
        title="Scalar metrics, d(x, y) = |x - y| / max(x, y) (seed eq. 3.4.1)", title_justify="left"
    )
    for name, justify in (("quantity", "left"), ("rtraj", "right"), ("reference", "right"),
                          ("unit", "left"), ("d", "right")):  # fmt: skip
        scalars.add_column(name, justify=justify)
    for name, (y, x, d) in comparison.scalars.items():
        label, unit = SCALARS[name]
        scalars.add_row(label, _fmt(y), _fmt(x), unit, _fmt(d, 3))
    norms = Table(
        title="Time series: max δ and the final cumulative norm ς(t1; τ) (seed eqs. 3.4.2-3.4.4)",
        title_justify="left",
    )
    for name in ("quantity", "unit", "max δ", "max δ (d/dt)", "max δ (d²/dt²)", "ς, τ = 1 s",
                 "ς, τ = t1 (= τ = t)"):  # fmt: skip
        norms.add_column(name, justify="left" if name in ("quantity", "unit") else "right")
    for name, q in comparison.quantities.items():
        norms.add_row(
            name, q.unit, *(_fmt(float(np.max(d)), 3) for d in q.delta), _fmt(q.final("1"), 3),
            _fmt(q.final("t1"), 3),
        )  # fmt: skip
    return [scalars, norms]


OVERLAY_FILE = "compare_overlay.png"


def write_overlay_plot(outdir: Path, comparison: LogComparison, metadata: dict[str, str]) -> Path:
    """Write ``compare_overlay.png`` into outdir: the log's altitude and the flight's against
    time from liftoff, the log's events (solid) and rtraj's (dashed) marked; return its path."""
    from rtraj_cli.io.results import write_atomic
    from rtraj_cli.present.plot_axes import drawing

    path = outdir / OVERLAY_FILE
    with drawing():
        figure = overlay_figure(comparison, Path(metadata.get("reference", "log")).name)
        write_atomic(path, lambda p: figure.savefig(p, format="png", dpi=120))
    return path


def overlay_figure(comparison: LogComparison, log_label: str):
    """Return the overlay figure of a log comparison (reads the comparison only)."""
    from matplotlib.figure import Figure

    overlay = comparison.overlay
    figure = Figure(figsize=(9, 5.5), layout="constrained")
    axes = figure.subplots()
    axes.plot(overlay["log_t"], overlay["log_z"], color="tab:orange", lw=1.2, label=f"log: {log_label}")
    body = "the vehicle" if comparison.body == 0 else f"spent stage {comparison.body}"
    axes.plot(overlay["rtraj_t"], overlay["rtraj_z"], color="tab:blue", ls="--", lw=1.2, label=f"rtraj: {body}")
    named: dict[float, list[str]] = {}  # events at the same time share one line and label
    for name, log_t, rtraj_t in comparison.events:
        if math.isfinite(log_t):
            named.setdefault(log_t, []).append(name)
        if math.isfinite(rtraj_t) and name != "liftoff":
            axes.axvline(rtraj_t, color="tab:blue", lw=0.8, ls="--", alpha=0.7)
    for log_t, names in named.items():
        axes.axvline(log_t, color="tab:orange", lw=0.8, alpha=0.7)
        axes.annotate(" / ".join(names), (log_t, 1.0), xycoords=("data", "axes fraction"), rotation=90,
                      va="top", ha="right", fontsize=8, color="tab:orange")  # fmt: skip
    axes.set_xlabel("t from liftoff [s]")
    axes.set_ylabel("altitude above the pad [m]")
    apogee = comparison.errors.get("apogee_m")
    shown = f"; apogee {apogee:+.2%}" if apogee is not None and math.isfinite(apogee) else ""
    axes.set_title(f"The flight against its log (events: log solid, rtraj dashed){shown}")
    axes.grid(True, alpha=0.3)
    axes.legend(loc="best")
    return figure


def log_comparison_tables(comparison: LogComparison) -> list[Table]:
    """Return the scalars' table (with the signed error) and the phases' time-series table."""
    from rtraj_cli.analysis.compare_log import LOG_SCALARS

    scalars = Table(title="Against the log: d(x, y) = |x - y| / max(x, y) (seed eq. 3.4.1) and the "
                    "error (rtraj - log) / log", title_justify="left")  # fmt: skip
    for name, justify in (("quantity", "left"), ("rtraj", "right"), ("log", "right"), ("unit", "left"),
                          ("d", "right"), ("error", "right")):  # fmt: skip
        scalars.add_column(name, justify=justify)
    for name, (y, x, d) in comparison.scalars.items():
        label, unit = LOG_SCALARS[name]
        error = comparison.errors.get(name, math.nan)
        scalars.add_row(label, _fmt(y), _fmt(x), unit, _fmt(d, 3), f"{error:+.2%}" if math.isfinite(error) else "-")
    norms = Table(title="Time series by phase: max δ of the function and its two derivatives (δ', δ''), "
                  "ς(t1; τ) (seed eqs. 3.4.2-3.4.4)",
                  title_justify="left")  # fmt: skip
    for name in ("phase [s]", "quantity", "unit", "max δ", "max δ'", "max δ''", "ς τ=1 s", "ς τ=t1"):
        norms.add_column(name, justify="left" if name in ("phase [s]", "quantity", "unit") else "right",
                         no_wrap=name == "phase [s]")  # fmt: skip
    for phase, metrics in comparison.phases.items():
        start, end = comparison.spans[phase]
        for name, m in metrics.items():
            norms.add_row(f"{phase} {start:.4g}-{end:.4g}", name, comparison.quantities[name].unit,
                          *(_fmt(v, 3) for v in m.max_delta), _fmt(m.varsigma["1"], 3),
                          _fmt(m.varsigma["t1"], 3))  # fmt: skip
    return [scalars, norms]
