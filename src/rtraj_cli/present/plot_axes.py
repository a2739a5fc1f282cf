"""What every flight figure is drawn on: the selected sequences, the plot style, the time axes.

:func:`select` picks the rows, sequence spans and boundary events of sequences i..j of a
stored flight. Every time plot marks the sequence boundaries (the event times of
events.parquet) with dashed vertical lines whose gid is ``seq-boundary-<k>``, k the event's
sequence number (0 launch, 5 apogee, 7 touchdown), and numbers the sequences along its top
edge; :func:`time_plots` and :func:`boundary_times` find them again.
"""

from __future__ import annotations

import tomllib
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import FuncFormatter, NullLocator

from rtraj_cli.columns import ANGLE_COLUMNS, LAST_SEQUENCE
from rtraj_cli.io.results import StoredResults

# Files only, no display. Figures are drawn through matplotlib.figure.Figure, never pyplot,
# so nothing here needs a GUI; the backend is set for any pyplot imported later.
matplotlib.use("Agg")

DPI = 110
BOUNDARY_GID = "seq-boundary-{}"  # a boundary line, by the number of the event drawn
SEQUENCE_LABEL_GID = "seq-label-{}"  # a sequence number along the top of a time plot
TIME_PLOT_GID = "time-plot"  # every axes with time along x
# Lengths above this many metres are plotted in km.
KM_ABOVE_M = 10_000.0
# Spent stages: each its own dashed style, in these colours by stage number.
SPENT_COLOURS = ("#7f7f7f", "#8c564b", "#bcbd22", "#17becf")
SPENT_STYLE = {"ls": (0, (5, 2)), "lw": 1.2}
# zlib's fastest level: the same pixels as matplotlib's default (6) in two thirds of the
# time, for files about 5 % larger
PNG_COMPRESS_LEVEL = 1


@contextmanager
def drawing() -> Iterator[None]:
    """Yield a context that draws in rtraj's style, matplotlib's and numpy's warnings silenced.

    Their warnings (identical axis limits, a log axis of zeros, NaN in a column) are about
    how a figure looks, printed raw on stderr among rtraj's one-line messages; a figure
    with an empty or flat panel is still the right figure of the results.
    """
    with matplotlib.rc_context(STYLE), warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        yield


def write_png(figure: Figure, path, dpi: float | None = None) -> None:
    """Write a figure as a PNG file at ``dpi`` [1/in] (default: its own), laid out and drawn once.

    The pixels are those of ``figure.savefig(path, format="png", dpi=dpi)`` (tested).
    savefig with a layout engine draws the figure twice: once with drawing switched off,
    only for the constrained layout to run, then for real. Here the layout runs by itself,
    is then fixed (the engine set to "none"), and the canvas is drawn and encoded once:
    13 % less drawing time for a flight's figures, and with PNG_COMPRESS_LEVEL another
    10 % (docs/tables-and-plots.md, Speed).
    """
    if dpi is not None:
        figure.dpi = dpi  # before the layout, as savefig sets it
    canvas = FigureCanvasAgg(figure)
    engine = figure.get_layout_engine()
    if engine is not None:
        if figure.axes:  # as Figure.draw: a figure without axes is not laid out
            engine.execute(figure)  # on the canvas's renderer, which the draw reuses
        figure.set_layout_engine("none")
    canvas.print_png(path, pil_kwargs={"compress_level": PNG_COMPRESS_LEVEL})


def spent_colour(body: int) -> str:
    """Return the colour of spent stage `body` (1, 2, ...) in the plots."""
    return SPENT_COLOURS[(body - 1) % len(SPENT_COLOURS)]


# One colour per sequence (the 3-D path), matplotlib's tab10 order from sequence 1.
SEQUENCE_COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
                    "#7f7f7f", "#bcbd22", "#17becf")  # fmt: skip


def sequence_colour(number: int) -> str:
    """Return the colour of sequence `number` (1, 2, ...) in the 3-D trajectory."""
    return SEQUENCE_COLOURS[(number - 1) % len(SEQUENCE_COLOURS)]
LINE_COLOURS = ("#1f4e9c", "#d1495b", "#2a9d55", "#e09f1f", "#6a4c93", "#3d3d3d")
STYLE = {
    "font.size": 9,
    "axes.titlesize": 9.5,
    "axes.labelsize": 9,
    "axes.grid": True,
    "grid.alpha": 0.35,
    "grid.linewidth": 0.6,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "lines.linewidth": 1.3,
    "legend.fontsize": 8,
    "legend.framealpha": 0.85,
    "xtick.labelsize": 8,
    "ytick.labelsize": 8,
    "axes.prop_cycle": matplotlib.cycler(color=LINE_COLOURS),
}


@dataclass
class Selection:
    """The part of a stored flight one set of figures shows: sequences i..j."""

    results: StoredResults
    sequences: tuple[int, int]
    angle_unit: str
    rows: np.ndarray  # indices into the trajectory columns
    boundaries: list[tuple[int, float, str]]  # (event seq, t [s], event name)
    spans: list[tuple[int, float, float]]  # (seq, start [s], end [s]) of the sequences present
    title: str
    spent: list[StoredResults] = field(default_factory=list)  # spent stages, drawn beside the vehicle

    def __getitem__(self, name: str) -> np.ndarray:
        """Return a trajectory column over the selected rows, angles in the chosen unit."""
        values = self.results.trajectory[name][self.rows]
        if name in ANGLE_COLUMNS and self.angle_unit == "deg":
            return np.degrees(values)
        return values

    @property
    def t(self) -> np.ndarray:
        return self["t"]

    @property
    def empty(self) -> bool:
        return len(self.rows) == 0


def select(
    results: StoredResults, sequences: tuple[int, int] = (1, LAST_SEQUENCE), angle_unit: str = "deg"
) -> Selection:
    """Return the rows, sequence spans and boundary events of sequences i..j."""
    first, last = sequences
    seq = results.trajectory["seq"]
    t = results.trajectory["t"]
    rows = np.flatnonzero((seq >= first) & (seq <= last))
    spans = []
    for number in range(first, last + 1):
        index = np.flatnonzero(seq == number)
        if len(index):
            spans.append((number, float(t[index[0]]), float(t[index[-1]])))
    events = results.events
    boundaries = [
        (int(s), float(time), str(name))
        for s, time, name in zip(events["seq"], events["t"], events["name"], strict=True)
        if first - 1 <= int(s) <= last and spans
    ]
    try:
        title = (
            str(tomllib.loads(results.config_toml).get("title", "")) if results.config_toml else ""
        )
    except tomllib.TOMLDecodeError:
        title = ""
    return Selection(results, sequences, angle_unit, rows, boundaries, spans, title)


def time_plots(figure: Figure) -> list:
    """Return the axes of a figure that have time along x (and so the sequence boundaries)."""
    return [axes for axes in figure.axes if axes.get_gid() == TIME_PLOT_GID]


def boundary_times(axes) -> dict[int, float]:
    """Return {event seq: t [s]} of the sequence boundaries drawn on one time plot."""
    found = {}
    for line in axes.lines:
        gid = line.get_gid() or ""
        if gid.startswith(BOUNDARY_GID.format("")):
            found[int(gid.rsplit("-", 1)[1])] = float(line.get_xdata()[0])
    return found


def scaled_length(
    values: np.ndarray, scale_like: np.ndarray | None = None
) -> tuple[np.ndarray, str]:
    """Return lengths in km if they reach KM_ABOVE_M, else in m, and the unit."""
    reference = values if scale_like is None else scale_like
    if len(reference) and np.nanmax(np.abs(reference)) > KM_ABOVE_M:
        return values / 1000.0, "km"
    return values, "m"


def new_figure(
    selection: Selection, what: str, rows: int, cols: int, size: tuple[float, float], **kw
):
    """Return a titled figure and its grid of axes (rows x cols, always 2-D)."""
    figure = Figure(figsize=size, dpi=DPI, layout="constrained")
    axes = figure.subplots(rows, cols, squeeze=False, **kw)
    figure.suptitle(figure_title(selection, what), fontsize=10)
    return figure, axes


def figure_title(selection: Selection, what: str) -> str:
    """Return a figure's title: what it shows, the flight's title and the sequences."""
    first, last = selection.sequences
    span = f"sequence {first}" if first == last else f"sequences {first}-{last}"
    return f"{what}\n{selection.title + ', ' if selection.title else ''}{span}"


def draw_time_axis(axes, selection: Selection, label_top: bool) -> None:
    """Set the time axis and draw and label the sequence boundaries on one plot."""
    start = min(s[1] for s in selection.spans)
    end = max(s[2] for s in selection.spans)
    if end <= start:
        start, end = start - 0.5, end + 0.5
    pad = 0.01 * (end - start)  # so that the first and last boundaries show, off the spines
    axes.set_xlim(start - pad, end + pad)
    axes.set_gid(TIME_PLOT_GID)
    for number, (_, begin, finish) in enumerate(selection.spans):
        if number % 2:
            axes.axvspan(begin, finish, color="0.5", alpha=0.07, lw=0, zorder=0)
    for seq, time, name in selection.boundaries:
        axes.axvline(
            time, color="0.35", lw=0.8, ls=(0, (4, 3)), zorder=1.5,
            gid=BOUNDARY_GID.format(seq), label=f"_{name}",
        )  # fmt: skip
    if not label_top:
        return
    # Sequence numbers along the top edge, stacked where neighbours would overlap.
    rows: list[float] = []
    gap = 0.03
    for seq, begin, finish in selection.spans:
        centre = (max(begin, start) + min(finish, end)) / 2
        fraction = (centre - start) / (end - start)
        row = next((i for i, last in enumerate(rows) if fraction - last >= gap), len(rows))
        if row == len(rows):
            rows.append(fraction)
        else:
            rows[row] = fraction
        axes.annotate(
            str(seq), xy=(centre, 1.0), xycoords=("data", "axes fraction"),
            xytext=(0, 2 + 9 * row), textcoords="offset points", ha="center", va="bottom",
            fontsize=7.5, color="0.25", fontweight="bold", gid=SEQUENCE_LABEL_GID.format(seq),
        )  # fmt: skip


def add_sequence_key(figure: Figure, selection: Selection) -> None:
    """Add the key of the sequence numbers below the plots."""
    handles = [Line2D([], [], lw=0, marker="") for _ in selection.spans]
    names = selection.results.sequence_names
    labels = [f"{seq} {names.get(seq, '')}" for seq, _, _ in selection.spans]
    handles.append(Line2D([], [], color="0.35", lw=0.8, ls=(0, (4, 3))))
    labels.append("sequence boundary (event)")
    figure.legend(
        handles, labels, loc="outside lower center", ncols=min(len(labels), 4), frameon=False,
        handlelength=1.2, handletextpad=0.3, columnspacing=1.4, fontsize=7.5,
    )  # fmt: skip


def time_figure(selection: Selection, what: str, rows: int, cols: int, size: tuple[float, float]):
    """Return a figure of time plots sharing the time axis, with boundaries and sequence key."""
    figure, axes = new_figure(selection, what, rows, cols, size, sharex=True)
    for r in range(rows):
        for c in range(cols):
            draw_time_axis(axes[r, c], selection, label_top=r == 0)
    for c in range(cols):
        axes[rows - 1, c].set_xlabel("t [s]")
    add_sequence_key(figure, selection)
    return figure, axes


def log_scale(axes, values: np.ndarray) -> None:
    """Use a log axis for a quantity spanning decades, ignoring its near-zero start."""
    positive = values[np.isfinite(values) & (values > 0)]
    if len(positive) == 0:
        return
    top = positive.max()
    bottom = max(positive.min(), top * 1e-6)
    axes.set_yscale("log")
    axes.set_ylim(bottom / 1.5, top * 1.5)
    axes.yaxis.set_minor_locator(NullLocator())  # dozens of minor ticks cost time, add little
    axes.yaxis.set_major_formatter(FuncFormatter(_decade))


_SUPERSCRIPT = str.maketrans(
    "-0123456789", "\u207b\u2070\u00b9\u00b2\u00b3\u2074\u2075\u2076\u2077\u2078\u2079"
)


def _decade(value: float, _position) -> str:
    """Return a log-axis tick label, 10 with a Unicode superscript exponent.

    Plain text, not mathtext: matplotlib's default log labels load and parse TeX-like
    math, the largest single cost of the plots.
    """
    if value <= 0:
        return ""
    exponent = np.log10(value)
    if abs(exponent - round(exponent)) > 1e-9:
        return f"{value:g}"
    return "10" + str(round(exponent)).translate(_SUPERSCRIPT)


def plot_column(axes, selection: Selection, name: str, label: str | None = None, **kw) -> None:
    """Plot one trajectory column of the selection against time."""
    axes.plot(selection.t, selection[name], label=label or name, **kw)
