"""The ``rtraj fit`` command: calibrate a configuration's keys to a flight log (issue 25).

The fit is `rtraj_cli.analysis.fit` (its keys `analysis.fit_keys`, its misfit
`analysis.fit_residuals`); this module reads the options, prints the fitted values, their
standard errors and the misfits (or the JSON), and writes the fitted configuration
(docs/calibration.md).
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path
from typing import Annotated

import typer

from rtraj_cli.cli.console import reports_errors, say, solver_choice, warn
from rtraj_cli.errors import InputError

VARY_HELP = ("The numeric keys to fit, KEY[,KEY...], by their dotted paths (stage1.drag_scale, "
             "stage1.thrust_scale, recovery.main_cd_area_m2, recovery.parachute_cd ...); each starts "
             "at the configuration's value.")  # fmt: skip
SOLVER_HELP = ("compiled: the numba kernel; reference: scipy; auto: compiled when numba is installed "
               "[default: auto].")  # fmt: skip
MAX_FLIGHTS_HELP = "The most flights the fit may fly before it gives up (exit status 1) [default: 200]."


def _check_write(write: Path | None, force: bool, config: Path, log: Path) -> None:
    """Refuse a --write path before any work: the configuration, the log, a directory, or an
    existing file without --force."""
    from rtraj_cli.io.output_paths import check_output_file

    if write is None:
        return
    if write.exists() and config.exists() and os.path.samefile(write, config):
        raise InputError(f"--write {write}: is the configuration fitted; give another file name")
    check_output_file(write, "--write", inputs=[config, log])
    if (write.exists() or write.is_symlink()) and not force:
        raise InputError(f"--write {write}: already exists; give --force to replace it, or another name")


def _solver(solver: str, quiet: bool) -> str:
    """Return the engine the fit flies (compiled where numba is installed for auto), its kernel loaded."""
    engine = solver_choice(solver, quiet, "the fit")
    if engine == "compiled":
        from rtraj_cli.flight import kernel

        kernel.ensure_compiled()
    return engine


@reports_errors
def fit(
    config: Annotated[Path, typer.Argument(help="TOML configuration file.")],
    log_file: Annotated[Path, typer.Argument(metavar="LOG", help="The flight's log (any format rtraj log reads).")],
    vary: Annotated[str | None, typer.Option("--vary", help=VARY_HELP)] = None,
    overrides: Annotated[list[str] | None, typer.Option("--set", help="Override a key, KEY=VALUE.")] = None,
    format: Annotated[
        str | None, typer.Option("--format", help="Read LOG as this format [default: detected]; see docs/flight-logs.md.")
    ] = None,
    units: Annotated[
        str | None, typer.Option("--units", help="ft or m: the log's units where it does not say them and they cannot be inferred.")
    ] = None,
    solver: Annotated[str, typer.Option("--solver", help=SOLVER_HELP)] = "auto",
    max_flights: Annotated[int, typer.Option("--max-flights", help=MAX_FLIGHTS_HELP)] = 200,
    as_json: Annotated[bool, typer.Option("--json", help="Print the result as JSON on stdout, nothing else.")] = False,
    write: Annotated[
        Path | None, typer.Option("--write", help="Write the configuration with the fitted values to this TOML file.")
    ] = None,
    force: Annotated[bool, typer.Option("--force", help="Let --write replace an existing file.")] = False,
):
    """Fit numeric keys of a configuration (a drag scale, a canopy's drag) to a flight log: values, standard errors, misfits."""
    from rtraj_cli.analysis.fit import fit as fit_to
    from rtraj_cli.analysis.fit_keys import parse_keys
    from rtraj_cli.io.flight_logs import read_flight_log
    from rtraj_cli.vehicle.config_files import load_config

    if vary is None:
        raise InputError("--vary: give the keys to fit, e.g. --vary stage1.drag_scale")
    if units is not None and units not in ("ft", "m"):
        raise InputError(f"--units: must be ft or m, got {units!r}")
    if not 2 <= max_flights <= 100_000:
        raise InputError(f"--max-flights {max_flights}: must be 2 to 100000")
    _check_write(write, force, config, log_file)
    cfg = load_config(config, list(overrides or []))
    keys = parse_keys(vary, cfg, str(config))
    record = read_flight_log(log_file, format, units)
    for line in record.warnings:  # on stderr, with --json too, as rtraj log says them
        warn(line if line.startswith(record.source) else f"{log_file}: {line}")
    engine = _solver(solver, as_json)
    started = time.perf_counter()
    result = fit_to(cfg, record, keys, engine, max_flights, str(config))
    seconds = time.perf_counter() - started
    if as_json:
        print(json.dumps({**result.as_dict(), "config": str(config), "log": str(log_file), "device": record.device,
                          "solver": engine, "seconds": seconds}))  # fmt: skip
    else:
        _show(result, config, log_file, record, engine, seconds)
    for line in result.warnings:
        warn(line)
    if write is not None:
        _write(write, result, config, log_file)
        if not as_json:
            say(f"Configuration with the fitted values written to {write}")


def _write(path: Path, result, config: Path, log_file: Path) -> None:
    import tomli_w

    from rtraj_cli.analysis.fit import fitted_config
    from rtraj_cli.io.results import write_atomic

    fitted = ", ".join(f"{key.path} = {value:.6g} +- {error:.2g}"
                       for key, value, error in zip(result.keys, result.values, result.errors))  # fmt: skip
    header = (f"# Written by rtraj fit from {config}: its configuration resolved (SI keys, absolute paths)\n"
              f"# with the values fitted to the flight log {log_file}: {fitted}.\n")  # fmt: skip
    text = header + tomli_w.dumps(fitted_config(result))
    write_atomic(path, lambda temporary: temporary.write_text(text, encoding="utf-8"))


def _show(result, config: Path, log_file: Path, record, solver: str, seconds: float) -> None:
    """Print the fitted values, the misfits by part and the apogees."""
    from rich.table import Table

    from rtraj_cli.cli.display import print_table

    say(f"Fitting {config} to {log_file} ({record.device})")
    values = Table(title="Fitted keys", title_justify="left", box=None, header_style="bold")
    for label in ("key", "start", "fitted", "standard error", "schema's bounds"):
        values.add_column(label, justify="left" if label == "key" else "right")
    for key, value, error in zip(result.keys, result.values, result.errors):
        values.add_row(key.path, f"{key.start:.6g}", f"{value:.6g}", f"{error:.2g}", key.rule)
    print_table(values)
    if len(result.keys) > 1:
        correlation = result.correlation
        for i in range(len(result.keys)):
            for j in range(i + 1, len(result.keys)):
                say(f"  correlation of {result.keys[i].path} and {result.keys[j].path}: {correlation[i, j]:+.3f}")
    misfits = Table(title="Misfit (log less flight, RMS)", title_justify="left", box=None, header_style="bold")
    for label in ("part", "rows", "before [m]", "after [m]"):
        misfits.add_column(label, justify="left" if label == "part" else "right")
    for name, rows in result.rows.items():
        misfits.add_row(name, str(rows), f"{result.parts_before[name]:.2f}", f"{result.parts_after[name]:.2f}")
    misfits.add_row("all", str(sum(result.rows.values())), f"{result.misfit_before:.2f}", f"{result.misfit_after:.2f}")
    print_table(misfits)
    apogee = result.apogee
    say(f"  apogee above the pad: log {apogee['log']:.1f} m, flight {apogee['before']:.1f} m before, "
        f"{apogee['after']:.1f} m after")  # fmt: skip
    if result.left_out:
        say(f"  {result.left_out} rows of the log left out as spikes (off its filtered altitude)")
    say(f"{result.flights} flights in {seconds:.2f} s ({solver} engine); {result.message}")


def register(app: typer.Typer) -> None:
    """Add the fit command to the application."""
    app.command(name="fit")(fit)
