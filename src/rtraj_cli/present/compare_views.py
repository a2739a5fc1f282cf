"""What ``rtraj compare`` shows: the rich tables of the metrics and one figure per quantity."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from rich.table import Table

from rtraj_cli.io.reference_solution import SCALARS

if TYPE_CHECKING:
    from rtraj_cli.analysis.compare import Comparison, QuantityComparison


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
