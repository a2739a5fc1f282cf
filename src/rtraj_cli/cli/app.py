"""The ``rtraj`` command line (spec notes §3)."""

from __future__ import annotations

import contextlib
import json
import math
import sys
import time
from pathlib import Path
from typing import Annotated

import typer
from rich.markup import escape
from rich.table import Table

from rtraj_cli import __version__
from rtraj_cli.cli.compare import register as register_compare_command
from rtraj_cli.cli.console import DEBUG, reports_errors, say, stderr, warn
from rtraj_cli.cli.display import print_table, show_after_run
from rtraj_cli.cli.display import register as register_display_commands
from rtraj_cli.cli.montecarlo import register as register_montecarlo_command
from rtraj_cli.cli.motor import register as register_motor_command
from rtraj_cli.cli.wind import register as register_wind_command
from rtraj_cli.errors import FlightError, InputError

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    help="Two-stage rocket trajectory simulation (3-DOF, seven flight sequences) from TOML configurations.",
)
def _version(value: bool):
    if value:
        print(f"rtraj {__version__}")
        raise typer.Exit()


@app.callback()
def _options(
    debug: Annotated[bool, typer.Option("--debug", help="Show tracebacks instead of one-line errors.")] = False,
    version: Annotated[
        bool | None, typer.Option("--version", callback=_version, is_eager=True, help="Print the version.")
    ] = None,
):
    DEBUG["enabled"] = debug


@contextlib.contextmanager
def integration_progress(enabled: bool):
    """Yield a progress(sequence, name, t) callback showing the integration time live (ODEsTime)."""
    if not enabled:
        yield None
        return
    last = [0.0]
    with stderr.status("integrating") as status:

        def progress(sequence: int, name: str, t: float) -> None:
            now = time.perf_counter()
            if now - last[0] > 0.05:
                last[0] = now
                status.update(f"sequence {sequence} ({name}): t = {t:9.3f} s", markup=False)

        yield progress


@app.command()
@reports_errors
def run(
    config: Annotated[Path, typer.Argument(help="TOML configuration file.")],
    outdir: Annotated[
        Path | None, typer.Option("-o", "--outdir", help="Output directory \\[default: results/<config stem>].")
    ] = None,
    overrides: Annotated[
        list[str] | None,
        typer.Option("--set", help="Override a configuration key by its dotted path, KEY=VALUE (repeatable)."),
    ] = None,
    seed: Annotated[int | None, typer.Option("--seed", help="Seed of the stochastic force.")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print the summary as JSON on stdout, nothing else.")] = False,
    quiet: Annotated[bool, typer.Option("-q", "--quiet", help="Print nothing but errors.")] = False,
    table: Annotated[
        bool | None, typer.Option("--table/--no-table", help="Show the sample table (display.sample_table).")
    ] = None,
    plots: Annotated[
        bool | None, typer.Option("--plots/--no-plots", help="Write the plots (display.plots).")
    ] = None,
    solver: Annotated[
        str,
        typer.Option(
            "--solver",
            help="reference: scipy solve_ivp with solver.method (LSODA); compiled: the numba kernel "
            "(pip install 'rtraj\\[fast]').",
        ),
    ] = "reference",
):
    """Simulate one flight and write trajectory.parquet, events.parquet, summary.json, config.toml."""
    from rtraj_cli.flight.simulate import simulate
    from rtraj_cli.io.results import write_results
    from rtraj_cli.present.run_tables import summary_tables
    from rtraj_cli.vehicle.config_files import config_to_dict, load_config
    from rtraj_cli.vehicle.model import build_model

    started = time.perf_counter()
    settings = list(overrides or [])
    if seed is not None:
        if seed < 0:
            raise InputError(f"--seed: must be an integer >= 0, got {seed}")
        settings.append(f"stochastics.seed={seed}")
    cfg = load_config(config, settings)
    model = build_model(cfg)
    if solver not in ("reference", "compiled"):
        raise InputError(f"--solver: must be reference or compiled, got {solver!r}")
    solve_started = time.perf_counter()
    if solver == "compiled":
        from rtraj_cli.flight.kernel import ensure_compiled

        if "method" in cfg.solver.model_fields_set and not quiet:
            warn(
                f"{config}: solver.method = {cfg.solver.method!r} is not used by --solver compiled, "
                "which integrates with its own Dormand-Prince 5(4)"
            )
        ensure_compiled()
        with contextlib.suppress(FlightError):  # numba compiles or loads its cache: not solve time
            simulate(model, "compiled", trajectory=False)
        solve_started = time.perf_counter()
        results = simulate(model, "compiled")
    else:
        from rtraj_cli.flight import scipy_engine  # noqa: F401  (scipy's import: not solve time)

        solve_started = time.perf_counter()
        show_progress = cfg.display.progress and not (quiet or as_json) and stderr.is_terminal
        with integration_progress(show_progress) as progress:
            results = simulate(model, progress=progress)
    solve_time = time.perf_counter() - solve_started
    results.summary["solver"]["wall_time_s"] = solve_time
    target = outdir if outdir is not None else Path("results") / config.stem
    write_results(target, results, config_to_dict(cfg))
    switches = {key: value for key, value in (("sample_table", table), ("plots", plots)) if value is not None}
    display = cfg.display.model_copy(update=switches)
    if as_json:
        print(json.dumps(results.summary))
    if not quiet:
        for warning in results.summary["warnings"]:
            warn(warning)
    if as_json or quiet:
        show_after_run(target, display, quiet=True)  # plots still written when switched on
        return
    for summary_table in summary_tables(results.summary, results.events):
        print_table(summary_table)
    show_after_run(target, display, quiet=False)
    if cfg.display.runtime:
        say(
            f"Results in {target}/ (solve {solve_time * 1000:.0f} ms, total {time.perf_counter() - started:.2f} s)",
        )


@app.command()
@reports_errors
def check(
    config: Annotated[Path, typer.Argument(help="TOML configuration file.")],
    overrides: Annotated[list[str] | None, typer.Option("--set", help="Override a key, KEY=VALUE.")] = None,
):
    """Validate a configuration, its curve files and its [dispersion] table without flying."""
    from rtraj_cli.vehicle.config_files import load_config
    from rtraj_cli.vehicle.dispersion import parse_dispersion
    from rtraj_cli.vehicle.model import build_model

    cfg = load_config(config, list(overrides or []))
    model = build_model(cfg)
    dispersion = parse_dispersion(cfg.dispersion, str(config))
    say(f"{config}: valid")
    if dispersion.entries:
        say(f"  [dispersion]: {len(dispersion.entries)} dispersed inputs")
    weather = model.weather
    if weather.source != "calm":
        say(f"  wind: {weather.source}" + (f" ({weather.description})" if weather.description else ""))
    for stage in model.stages:
        say(
            f"  {stage.name}: burn time {stage.burn_time:.3f} s, total impulse "
            f"{stage.thrust.total_impulse:.0f} N s, mass {stage.initial_mass:g} kg, "
            f"A {stage.reference_area:.5g} m^2",
        )


def _altitudes(at: str | None, start: float, stop: float, step: float) -> list[float]:
    if at is not None:
        try:
            return [float(item) for item in at.split(",") if item.strip()]
        except ValueError:
            raise InputError(f"--at {at!r}: expected comma-separated altitudes in metres, e.g. --at 0,1000,86000") from None
    if step <= 0:
        raise InputError(f"--step: must be > 0 m, got {step:g}")
    if stop < start:
        raise InputError(f"--to ({stop:g} m) must not be below --from ({start:g} m)")
    count = math.floor((stop - start) / step + 1e-9) + 1
    return [start + i * step for i in range(count)]


@app.command()
@reports_errors
def atmosphere(
    at: Annotated[str | None, typer.Option("--at", help="Comma-separated altitudes above sea level [m].")] = None,
    start: Annotated[float, typer.Option("--from", help="First altitude above sea level [m].")] = 0.0,
    stop: Annotated[float, typer.Option("--to", help="Last altitude above sea level [m].")] = 100_000.0,
    step: Annotated[float, typer.Option("--step", help="Altitude step [m].")] = 5_000.0,
    latitude: Annotated[float, typer.Option("--latitude", help="Geodetic latitude [deg].")] = 45.0,
    offset: Annotated[float, typer.Option("--offset", help="Temperature offset delT [K].")] = 0.0,
    csv: Annotated[Path | None, typer.Option("--csv", help="Write a CSV file instead of a table.")] = None,
):
    """The model atmosphere and gravity (the seed's atmos) at geometric altitudes above sea level."""
    from rtraj_cli.io.results import write_atomic
    from rtraj_cli.physics.atmosphere import air_properties
    from rtraj_cli.physics.gravity import earth_radius, gravity, sea_level_gravity

    if not -90.0 <= latitude <= 90.0:
        raise InputError(f"--latitude: must be within -90..90 deg, got {latitude:g}")
    lat = math.radians(latitude)
    radius, g_sea = earth_radius(lat), sea_level_gravity(lat)
    rows = []
    for z in _altitudes(at, start, stop, step):
        try:
            air = air_properties(z, radius, offset)
        except ValueError as error:
            raise InputError(f"altitude {z:g} m: {error}") from None
        if air.T <= 0:
            raise InputError(f"--offset {offset:g} K: gives a temperature <= 0 K at {z:g} m")
        rows.append((z, air.T, air.p, air.rho, air.c, air.mu, air.nu, gravity(z, radius, g_sea)))
    header = ["z_m", "T_K", "p_Pa", "rho_kg_m3", "c_m_s", "mu_Pa_s", "nu_m2_s", "g_m_s2"]
    if csv is not None:
        text = ",".join(header) + "\n" + "".join(",".join(f"{v:.10g}" for v in row) + "\n" for row in rows)
        write_atomic(csv, lambda p: p.write_text(text))
        say(f"{len(rows)} altitudes written to {csv}")
        return
    table = Table(title=f"US 1976 atmosphere, latitude {latitude:g} deg, offset {offset:g} K", title_justify="left")
    for name in ("z [m]", "T [K]", "p [Pa]", "rho [kg/m^3]", "c [m/s]", "mu [Pa s]", "nu [m^2/s]", "g [m/s^2]"):
        table.add_column(escape(name), justify="right")
    for row in rows:
        table.add_row(*(f"{v:.6g}" for v in row))
    print_table(table)


register_display_commands(app)
register_compare_command(app)
register_montecarlo_command(app)
register_motor_command(app)
register_wind_command(app)


def main() -> None:
    """Entry point of the ``rtraj`` console script."""
    app()


if __name__ == "__main__":
    sys.exit(main())
