"""The ``rtraj hazard`` command: the figures of a waiver application (issue 24, range safety).

The computation is `rtraj_cli.analysis.hazard`; this module reads the options, prints a
table per body and the findings (or the JSON), writes hazard.json into ``-o DIR``, and
warns of each limit exceeded (docs/range-safety.md, "rtraj hazard").
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Annotated

import typer
from rich.table import Table

from rtraj_cli.cli.console import reports_errors, say, warm_up_kernel, warn
from rtraj_cli.errors import InputError

BODY_HELP = "Give the figures of this body only: 0 the vehicle, K spent stage K [default: every body]."
SOLVER_HELP = "compiled (the numba kernel, the default where numba is installed) or reference (scipy)."
OUTPUT_HELP = "Also write the figures as DIR/hazard.json (the report of DIR shows them)."


def solver_of(solver: str | None) -> str:
    """Return the engine: the one asked for, else compiled where numba is installed."""
    if solver is not None and solver not in ("reference", "compiled"):
        raise InputError(f"--solver: must be reference or compiled, got {solver!r}")
    from rtraj_cli.flight import kernel

    if solver == "compiled" and kernel.numba is None:
        raise InputError(kernel.NUMBA_MISSING)
    if solver is None:
        return "compiled" if kernel.numba is not None else "reference"
    return solver


def _check_output(output: Path | None) -> Path | None:
    """Return the hazard.json to write, checked before any flight, or None."""
    from rtraj_cli.io.output_paths import check_output_dir
    from rtraj_cli.io.result_sets import HAZARD_FILE, is_hazard_file

    if output is None:
        return None
    check_output_dir(output, "-o")
    path = output / HAZARD_FILE
    if (path.exists() or path.is_symlink()) and not is_hazard_file(path):
        raise InputError(f"-o {output}: {path} is not a hazard.json of rtraj hazard; rtraj does not write over it: "
                         "move it, or give another directory")  # fmt: skip
    return path


def _check_body(body: int | None, cfg, config: Path) -> list[int] | None:
    if body is None:
        return None
    spent = len(cfg.stage_tables) - 1
    if not 0 <= body <= spent:
        what = f"spent stages 1 to {spent}" if spent > 1 else ("spent stage 1" if spent else "no spent stage")
        raise InputError(f"--body {body}: {config} flies the vehicle (0) and {what}")
    return [body]


@reports_errors
def hazard(
    config: Annotated[Path, typer.Argument(help="TOML configuration file.")],
    overrides: Annotated[list[str] | None, typer.Option("--set", help="Override a key, KEY=VALUE.")] = None,
    body: Annotated[int | None, typer.Option("--body", "-b", help=BODY_HELP)] = None,
    solver: Annotated[str | None, typer.Option("--solver", help=SOLVER_HELP)] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print the figures as JSON on stdout, nothing else.")] = False,
    output: Annotated[Path | None, typer.Option("-o", "--output", help=OUTPUT_HELP)] = None,
):
    """The figures of a waiver application per body: the maximum possible range (no recovery, the worst rail
    inclination, in calm air and with the wind behind it), the FAA separation distance, and the range's limits.

    See docs/range-safety.md.
    """
    from rtraj_cli.analysis.hazard import hazard as hazard_of
    from rtraj_cli.io.model_inputs import load_model
    from rtraj_cli.vehicle.config_files import load_config

    engine = solver_of(solver)
    path = _check_output(output)
    cfg = load_config(config, list(overrides or []))
    bodies = _check_body(body, cfg, config)
    model = load_model(cfg)
    if engine == "compiled":
        warm_up_kernel(model)
    started = time.perf_counter()
    result = hazard_of(cfg, model, engine, bodies, str(config))
    seconds = time.perf_counter() - started
    data = {**result.as_dict(), "config": str(config), "overrides": list(overrides or []), "solver": engine,
            "seconds": seconds}  # fmt: skip
    if path is not None:
        from rtraj_cli.io.results import write_atomic

        text = json.dumps(data, indent=2) + "\n"
        write_atomic(path, lambda temporary: temporary.write_text(text, encoding="utf-8"))
    if as_json:
        print(json.dumps(data))
    else:
        _show(data, config)
        if path is not None:
            say(f"Figures written to {path}")
    for line in result.warnings():
        warn(line)


def _show(data: dict, config: Path) -> None:
    """Print a table per body, the findings and the notes."""
    from rtraj_cli.cli.display import print_table
    from rtraj_cli.present.hazard_tables import body_rows, body_title, finding_rows

    setting = data["configured"]
    say(f"Hazard figures of {config}: no recovery on any body, the rail at azimuth {setting['rail_azimuth_deg']:g} deg "
        f"(heading {setting['rail_heading_deg']:g} deg), its inclination searched from 0 to "
        f"{data['search_limit_deg']:.2f} deg")  # fmt: skip
    wind_column = "calm air (no wind configured)" if data["calm_wind"] else "configured wind behind it"
    for body in data["bodies"]:
        table = Table(title=body_title(body), title_justify="left")
        for label in ("quantity", "calm air", wind_column, "unit"):
            table.add_column(label, justify="left" if label in ("quantity", "unit") else "right")
        for row in body_rows(body, data["calm_wind"]):
            table.add_row(*row)
        print_table(table)
    findings = Table(title="Findings", title_justify="left")
    for label in ("check", "figure", "limit", "status"):
        findings.add_column(label, justify="right" if label in ("figure", "limit") else "left")
    for row in finding_rows(data):
        findings.add_row(*row)
    print_table(findings)
    for note in data["notes"]:
        say(f"  note: {note}")
    say(f"{data['flights']} flights in {data['seconds']:.2f} s ({data['solver']} engine)")


def register(app: typer.Typer) -> None:
    """Add the hazard command to the application."""
    app.command(name="hazard")(hazard)
