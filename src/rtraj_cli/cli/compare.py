"""``rtraj compare``: an rtraj result against another program's solution (seed §3.4), or
against the flight log of the altimeter it carried (issue 25).

The command reads both, has them compared (``rtraj_cli.analysis.compare``; a log by
``rtraj_cli.analysis.compare_log``), writes comparison.parquet
(``rtraj_cli.analysis.comparison_file``) and the plots, and prints the tables
(``rtraj_cli.present.compare_views``) or the JSON.
"""

from __future__ import annotations

import json
import tomllib
from pathlib import Path
from typing import Annotated

import typer

from rtraj_cli.analysis.choices import COMPARABLE, FORMATS, TAU_CHOICES
from rtraj_cli.cli.console import reports_errors, say, stdout, warn
from rtraj_cli.errors import InputError

# The most points of an even --points grid: each compared quantity holds some ten arrays of
# them, a million points some 80 MB per quantity; finer grids than the solutions' own
# sample times add no information.
MAX_POINTS = 1_000_000


def _check_options(units: str | None, body: int | None, points: int, tau: str) -> None:
    """Raise InputError for an option value the command does not take."""
    if units is not None and units not in ("ft", "m"):
        raise InputError(f"--units {units!r}: allowed: ft, m")
    if body is not None and body < 0:
        raise InputError(f"--body {body}: must be 0 (the vehicle) or a spent stage's number")
    if not (points == 0 or 2 <= points <= MAX_POINTS):
        raise InputError(
            f"--points {points}: must be 0 (the union of both files' times) or 2..{MAX_POINTS:,}"
        )
    if tau not in TAU_CHOICES:
        raise InputError(f"--tau {tau!r}: allowed: {', '.join(TAU_CHOICES)}")


def _rail_length(config_toml: str) -> float | None:
    try:
        value = tomllib.loads(config_toml)["launch_site"]["rail_length_m"]
    except (tomllib.TOMLDecodeError, KeyError, TypeError):
        return None
    return float(value) if isinstance(value, int | float) else None


def _quantity_list(text: str | None) -> list[str] | None:
    if text is None or text.strip().lower() in ("", "all"):
        return None
    return [item.strip() for item in text.split(",") if item.strip()]


@reports_errors
def compare(
    results: Annotated[Path, typer.Argument(help="An `rtraj run` result directory.")],
    reference: Annotated[
        Path,
        typer.Argument(
            help="The other solution: a RASAero II, OpenRocket or RocketPy export, rtraj results, "
            "or an altimeter's flight log."
        ),
    ],
    format: Annotated[
        str,
        typer.Option(
            "--format",
            help=f"Format of REFERENCE: {', '.join(FORMATS)}, or a flight log's (those of `rtraj log "
            "--format`, docs/flight-logs.md).",
        ),
    ] = "auto",
    quantities: Annotated[
        str | None,
        typer.Option(
            "--quantities",
            help=f"Comma-separated series to compare, from {', '.join(COMPARABLE)} (default: all both have).",
        ),
    ] = None,
    tau: Annotated[
        str,
        typer.Option("--tau", help="Reference time of the reported varsigma(t1; tau): 1, t or t1."),
    ] = "t1",
    points: Annotated[
        int,
        typer.Option(
            "--points", help="Evenly spaced grid of N times (2 to 1,000,000); 0 = union of both files' times."
        ),
    ] = 0,
    outdir: Annotated[
        Path | None,
        typer.Option("-o", "--outdir", help="Output directory (default: RESULTS/compare)."),
    ] = None,
    as_json: Annotated[
        bool, typer.Option("--json", help="Print the metrics as JSON on stdout, nothing else.")
    ] = False,
    units: Annotated[
        str | None,
        typer.Option("--units", help="A flight log's units where it does not say them: ft or m."),
    ] = None,
    body: Annotated[
        int | None,
        typer.Option("--body", help="Against a flight log: compare spent stage K (0: the vehicle, the default)."),
    ] = None,
):
    """Compare a result with another program's solution: the seed's §3.4 metrics, table, Parquet, plots."""
    from rtraj_cli import __version__
    from rtraj_cli.analysis.compare import compare_solutions, comparison_json
    from rtraj_cli.analysis.comparison_file import COMPARISON_FILE, write_comparison_parquet
    from rtraj_cli.analysis.reference_scalars import with_rail_exit, with_series_scalars
    from rtraj_cli.io.output_paths import check_output_dir
    from rtraj_cli.io.reference_rtraj import solution_from_results
    from rtraj_cli.io.references import read_reference, reference_format
    from rtraj_cli.io.result_sets import ResultSet
    from rtraj_cli.io.results import COMPARE_SET, read_results
    from rtraj_cli.present.compare_views import comparison_tables, write_comparison_plots

    _check_options(units, body, points, tau)
    target = outdir if outdir is not None else results / "compare"
    check_output_dir(target, "-o" if outdir is not None else "the comparison directory", COMPARE_SET,
                     COMPARE_SET.files[:1])  # fmt: skip
    kind, format = reference_format(reference, format)
    if kind == "log":
        stored = read_results(results)
        return _against_log(stored, reference, format, units, body or 0, quantities, points, tau, target, as_json)
    for option, value in (("--units", units), ("--body", body)):
        if value is not None:
            raise InputError(f"{option}: only with a flight log as REFERENCE; {reference} is a {format} solution")
    stored = read_results(results)
    rtraj = solution_from_results(stored)
    ref = with_series_scalars(read_reference(reference, format))
    rail_length = _rail_length(stored.config_toml)
    if rail_length is not None:
        with_rail_exit(ref, rail_length)
    comparison = compare_solutions(rtraj, ref, _quantity_list(quantities), points)
    if ref.unknown_columns:
        warn(f"{reference}: {len(ref.unknown_columns)} column(s) with no rtraj equivalent, not "
             f"compared: {', '.join(ref.unknown_columns)}")  # fmt: skip
    metadata = {"rtraj_version": __version__, "results": str(results), "reference": str(reference),
                "reference_format": ref.format, "tau": tau}  # fmt: skip
    with ResultSet(target, COMPARE_SET) as result_set:  # no figure of another comparison stays
        write_comparison_parquet(result_set.staging, comparison, metadata)
        write_comparison_plots(result_set.staging, comparison, metadata)
        result_set.commit()
    if as_json:
        print(json.dumps(comparison_json(comparison, tau)))
        return
    say(f"Reference: {reference} ({ref.format})")
    for table in comparison_tables(comparison):
        stdout.print(table)
    say(f"Time grid: {comparison.grid}; linear interpolation.")
    for note in comparison.notes:
        say(f"Note: {note}")
    say(f"Comparison in {target}/ ({COMPARISON_FILE}, compare_<quantity>.png)")


def _against_log(stored, reference: Path, format: str, units, body: int, quantities, points: int, tau: str,
                 target: Path, as_json: bool) -> None:  # fmt: skip
    """Compare a result with a flight log: write, then print the tables or the JSON."""
    from rtraj_cli import __version__
    from rtraj_cli.analysis.compare_log import compare_with_log, log_comparison_json
    from rtraj_cli.analysis.comparison_file import COMPARISON_FILE, write_comparison_parquet
    from rtraj_cli.io.flight_logs import read_flight_log
    from rtraj_cli.io.result_sets import ResultSet
    from rtraj_cli.io.results import COMPARE_SET
    from rtraj_cli.present.compare_views import (
        OVERLAY_FILE,
        log_comparison_tables,
        write_comparison_plots,
        write_overlay_plot,
    )

    log = read_flight_log(reference, format, units)
    comparison = compare_with_log(stored, log, body, _quantity_list(quantities), points)
    for line in log.warnings:
        warn(line if line.startswith(log.source) else f"{reference}: {line}")
    document = log_comparison_json(comparison, tau)
    metadata = {
        "rtraj_version": __version__, "results": str(stored.directory), "reference": str(reference),
        "reference_format": log.format, "tau": tau, "body": str(body), "log_device": log.device,
        "liftoff_s": repr(comparison.liftoff_s), "phases": json.dumps(document["phases"]),
    }  # fmt: skip
    with ResultSet(target, COMPARE_SET) as result_set:
        write_comparison_parquet(result_set.staging, comparison, metadata)
        write_comparison_plots(result_set.staging, comparison, metadata)
        write_overlay_plot(result_set.staging, comparison, metadata)
        result_set.commit()
    if as_json:
        print(json.dumps(document))
        return
    say(f"Log: {reference} ({log.device}, --format {log.format}); against "
        f"{'the vehicle' if body == 0 else f'spent stage {body}'}")  # fmt: skip
    for table in log_comparison_tables(comparison):
        stdout.print(table)
    say(f"Time grid: {comparison.grid}; linear interpolation; times from liftoff.")
    for note in comparison.notes:
        say(f"Note: {note}")
    say(f"Comparison in {target}/ ({COMPARISON_FILE}, {OVERLAY_FILE}, compare_<quantity>.png)")


def register(app: typer.Typer) -> None:
    """Add the ``compare`` command to the ``rtraj`` app (once; a second call does nothing)."""
    for command in app.registered_commands:
        if (command.name or getattr(command.callback, "__name__", "")) == "compare":
            return
    app.command(name="compare")(compare)
