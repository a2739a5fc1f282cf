"""The ``rtraj`` command line (spec notes §3)."""

from __future__ import annotations

import contextlib
import importlib
import json
import os
import signal
import sys
import time
from collections.abc import Iterator, MutableMapping
from pathlib import Path
from typing import Annotated

import typer
from typer.core import TyperGroup

from rtraj_cli import __version__, interrupts
from rtraj_cli.cli.console import (
    DEBUG,
    pause_collector,
    quick_imports,
    reports_errors,
    say,
    stderr,
    warn,
)
from rtraj_cli.cli.display import print_plot_index, print_table, show_after_run, stage_run_plots
from rtraj_cli.cli.report import REPORT_HELP, report_after_run
from rtraj_cli.errors import FlightError, InputError

FAIL_HELP = ("Fly this failure mode (repeatable): recovery.drogue, recovery.main, stageK.recovery.drogue|main, "
             "stageK.ignition, staging.separation; the same as --set failures.MODE=1 (docs/range-safety.md).")

# click's exception classes, from the click that typer runs on (a vendored copy in recent typer)
_ClickException = next(c for c in typer.BadParameter.__mro__ if c.__name__ == "ClickException")

# Every command, in the order `rtraj --help` lists them, and the module whose register()
# adds it to a typer app. A command is made into a click command, and its module imported,
# only when it is looked up (run, or listed by --help): making all eleven took 13 ms of
# every start, and importing their modules 8 ms more (benchmarks/bench_run.py).
COMMANDS = {
    "run": "rtraj_cli.cli.app",
    "check": "rtraj_cli.cli.app",
    "init": "rtraj_cli.cli.init",
    "atmosphere": "rtraj_cli.cli.atmosphere",
    "table": "rtraj_cli.cli.display",
    "plot": "rtraj_cli.cli.display",
    "compare": "rtraj_cli.cli.compare",
    "montecarlo": "rtraj_cli.cli.montecarlo",
    "motor": "rtraj_cli.cli.motor",
    "wind": "rtraj_cli.cli.wind",
    "aim": "rtraj_cli.cli.aim",
    "hazard": "rtraj_cli.cli.hazard",
    "window": "rtraj_cli.cli.window",
    "export": "rtraj_cli.cli.export",
    "report": "rtraj_cli.cli.report",
    "log": "rtraj_cli.cli.log",
    "fit": "rtraj_cli.cli.fit",
}
# the settings of the rtraj app, which typer passes on to the commands it makes
_TYPER_SETTINGS = {"add_completion": False, "rich_markup_mode": None}  # markup: see `app` below


def _command_name(info) -> str:
    return info.name or info.callback.__name__.replace("_", "-")


def make_command(name: str):
    """Return the click command of one rtraj command, made from its module's register()."""
    registry = typer.Typer(**_TYPER_SETTINGS)
    importlib.import_module(COMMANDS[name]).register(registry)
    alone = typer.Typer(**_TYPER_SETTINGS)  # an app of one command: typer makes just that one
    alone.registered_commands.append(next(i for i in registry.registered_commands if _command_name(i) == name))
    return typer.main.get_command(alone)


class _LazyCommands(MutableMapping):
    """The group's commands by name, each made when first looked up (``COMMANDS``).

    Commands registered on the app itself (as some tests do) come first, in place of their
    namesakes; the names come in COMMANDS' order, then any others.
    """

    def __init__(self, made: MutableMapping):
        self._made = dict(made)
        self._removed: set[str] = set()

    def _names(self) -> list[str]:
        names = [*COMMANDS, *(name for name in self._made if name not in COMMANDS)]
        return [name for name in names if name not in self._removed]

    def __getitem__(self, name: str):
        if name in self._removed or (name not in self._made and name not in COMMANDS):
            raise KeyError(name)
        if name not in self._made:
            self._made[name] = make_command(name)
        return self._made[name]

    def __setitem__(self, name: str, command) -> None:
        self._removed.discard(name)
        self._made[name] = command

    def __delitem__(self, name: str) -> None:
        if name not in self:
            raise KeyError(name)
        self._made.pop(name, None)
        self._removed.add(name)

    def __contains__(self, name) -> bool:  # without making the command
        return name in self._names()

    def __iter__(self) -> Iterator[str]:
        return iter(self._names())

    def __len__(self) -> int:
        return len(self._names())


class _OneLineErrors(TyperGroup):
    """The rtraj group: a usage error (a missing argument, a bad option value) is one line.

    typer draws such errors in a box over several lines; scripts and the spec notes (§3)
    expect ``rtraj: error: ...`` on stderr and exit status 2, as for every other bad input.
    Its commands are made when looked up (``COMMANDS``).
    """

    def __init__(self, **attrs):
        super().__init__(**attrs)
        self.commands = _LazyCommands(self.commands)

    def list_commands(self, ctx) -> list[str]:
        return list(self.commands)  # names only: typer's own would make every command

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        try:
            code = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        except _ClickException as error:
            if not standalone_mode:
                raise
            if type(error).__name__ == "NoArgsIsHelpError":  # `rtraj` alone: the help, as asked
                typer.echo(error.ctx.get_help())
                sys.exit(0)
            context = getattr(error, "ctx", None)
            usage = f" ({context.get_usage()}; see {context.command_path} --help)" if context else ""
            message = " ".join(error.format_message().split())
            typer.echo(f"rtraj: error: {message}{usage}", err=True)
            sys.exit(error.exit_code)
        except typer.Abort:
            if not standalone_mode:
                raise
            typer.echo("rtraj: error: interrupted", err=True)
            interrupts.SAID[0] = True
            sys.exit(130)
        if not standalone_mode:
            return code
        sys.exit(code if isinstance(code, int) else 0)


app = typer.Typer(
    cls=_OneLineErrors,
    no_args_is_help=True,
    # rich_markup_mode None: help text as written, rich markup would drop "[m]" and
    # "[default: ...]" from it
    **_TYPER_SETTINGS,
    help="Rocket trajectories of one to five stages, every spent stage to its impact, and dispersion campaigns, from TOML configurations.",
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


@reports_errors
def run(
    config: Annotated[Path, typer.Argument(help="TOML configuration file.")],
    outdir: Annotated[
        Path | None, typer.Option("-o", "--outdir", help="Output directory [default: results/<config stem>].")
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
            "(pip install 'rtraj[fast]').",
        ),
    ] = "reference",
    report: Annotated[bool, typer.Option("--report", help=REPORT_HELP)] = False,
    fail: Annotated[list[str] | None, typer.Option("--fail", help=FAIL_HELP)] = None,
):
    """Simulate one flight and write trajectory.parquet, events.parquet, summary.json, resolved_config.toml."""
    with quick_imports():
        from rtraj_cli.flight.simulate import simulate
        from rtraj_cli.io.model_inputs import load_model
        from rtraj_cli.io.output_paths import check_output_dir
        from rtraj_cli.io.result_sets import ResultSet
        from rtraj_cli.io.results import PLOTS_DIR, RUN_SET, write_results
        from rtraj_cli.vehicle.config_files import config_to_dict, load_config
        from rtraj_cli.vehicle.failures import parse_fail_option

    started = time.perf_counter()
    settings = list(overrides or [])
    if seed is not None:
        if seed < 0:
            raise InputError(f"--seed: must be an integer >= 0, got {seed}")
        settings.append(f"stochastics.seed={seed}")
    settings += parse_fail_option(fail or [])
    option = "-o" if outdir is not None else "the output directory"
    target = check_output_dir(outdir if outdir is not None else Path("results") / config.stem, option)
    cfg = load_config(config, settings)
    switches = {key: value for key, value in (("sample_table", table), ("plots", plots)) if value is not None}
    display = cfg.display.model_copy(update=switches)
    writes = [*RUN_SET.files, *([PLOTS_DIR] if display.plots else [])]
    # the configuration is never written over: `rtraj run config.toml -o .` writes beside it
    check_output_dir(target, option, RUN_SET, writes, inputs=[config])
    model = load_model(cfg)
    add_range = _range_step(cfg)  # its files read and checked before the flight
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
        with quick_imports():
            from rtraj_cli.flight import scipy_engine  # noqa: F401  (scipy's import: not solve time)

        solve_started = time.perf_counter()
        show_progress = cfg.display.progress and not (quiet or as_json) and stderr.is_terminal
        with integration_progress(show_progress) as progress:
            results = simulate(model, progress=progress, helper=True)
    solve_time = time.perf_counter() - solve_started
    # the configuration's own warnings (a steep rail) are the flight's: summary.json, the report
    results.summary["warnings"][:0] = [f"{config}: {line}" for line in cfg.warnings]
    add_range(results.summary)
    interrupts.check()  # an interrupt the kernel's loading swallowed: nothing is written
    results.summary["solver"]["wall_time_s"] = solve_time
    with ResultSet(target, RUN_SET) as result_set:  # the old set stays until the new is whole
        write_results(result_set.staging, results, config_to_dict(cfg))
        plotted = stage_run_plots(result_set.staging, display, quiet=quiet or as_json)
        result_set.commit()
    if report:  # after the swap: report.html is of the set (RUN_SET), so none of an earlier run stays
        report_after_run(target, quiet=quiet or as_json)
    if as_json:
        print(json.dumps(results.summary))
    if not quiet:
        for warning in results.summary["warnings"]:
            warn(warning)
    if not (as_json or quiet):
        _show_run(target, results, display, plotted, solve_time, started)


def _range_step(cfg):
    """Return the function that adds where the bodies land against the [range] areas and the
    apogee against its ceiling to a summary (analysis.containment, imported only if needed)."""
    limits = cfg.range
    if limits.boundary is None and not limits.keep_out and limits.ceiling_above_site(0.0) is None:
        return lambda summary: None
    from rtraj_cli.analysis.containment import add_range_entry, range_areas

    areas = range_areas(cfg)
    return lambda summary: add_range_entry(summary, areas, cfg)


def _show_run(target: Path, results, display, plotted, solve_time: float, started: float) -> None:
    """Print a run's summary tables, the tables its display asks for, its plot index and times.

    plotted : the plots' paths and seconds from stage_run_plots, or None.
    solve_time : the solve's wall time [s]; started : the command's perf_counter start [s].
    """
    from rtraj_cli.io.results import PLOTS_DIR
    from rtraj_cli.present.run_tables import summary_tables  # only to show the tables

    for summary_table in summary_tables(results.summary, results.events):
        print_table(summary_table)
    show_after_run(target, display.model_copy(update={"plots": False}), quiet=False)
    if plotted:
        paths, seconds = plotted
        plots_dir = target / PLOTS_DIR
        print_plot_index([plots_dir / path.name for path in paths], plots_dir, seconds)
    if display.runtime:
        total = time.perf_counter() - started
        say(f"Results in {target}/ (solve {solve_time * 1000:.0f} ms, total {total:.2f} s)")


@reports_errors
def check(
    config: Annotated[Path, typer.Argument(help="TOML configuration file.")],
    overrides: Annotated[list[str] | None, typer.Option("--set", help="Override a key, KEY=VALUE.")] = None,
):
    """Validate a configuration, its curve files and its [dispersion] table without flying."""
    with quick_imports():
        from rtraj_cli.io.model_inputs import load_model
        from rtraj_cli.vehicle.config_files import load_config
        from rtraj_cli.vehicle.dispersion import parse_dispersion

    cfg = load_config(config, list(overrides or []))
    model = load_model(cfg)
    dispersion = parse_dispersion(cfg.dispersion, str(config), len(model.stages))
    say(f"{config}: valid")
    for line in cfg.warnings:
        warn(f"{config}: {line}")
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
        if stage.aerodynamics is not None:
            say(f"    {aerodynamics_line(stage, model.attitude_model)}")


def aerodynamics_line(stage, attitude_model: str) -> str:
    """Return what `rtraj check` says of a stage's aerodynamics: CN_alpha, CP and the static
    margin at Mach 0.3, loaded and dry."""
    aero = stage.aerodynamics
    slope, center = aero.cn_alpha(0.3), aero.center_of_pressure(0.3)
    loaded = (center - aero.center_of_mass) / aero.diameter
    dry = (center - aero.center_of_mass_dry) / aero.diameter
    flown = "" if attitude_model != "point_mass" else " (not flown: solver.attitude = point_mass)"
    return (
        f"aerodynamics ({aero.source}) at Mach 0.3: CN_alpha {slope:.4g} /rad, CP {center:.4g} m "
        f"from the nose tip; static margin {loaded:.2f} cal loaded, {dry:.2f} cal dry{flown}"
    )


def register(app: typer.Typer) -> None:
    """Add the ``run`` and ``check`` commands to a typer app (once)."""
    present = {_command_name(info) for info in app.registered_commands}
    for name, command in (("run", run), ("check", check)):
        if name not in present:
            app.command(name)(command)


# SIGINT's and SIGTERM's handler (rtraj_cli.interrupts.handle): noted too, in case the code
# interrupted swallows the exception
_terminate = interrupts.handle


def _unraisable(unraisable) -> None:
    # an interrupt raised in a ctypes callback is "unraisable": Python would print it with
    # a traceback; _terminate noted it, and interrupts.check raises it where it can be
    if isinstance(unraisable.exc_value, KeyboardInterrupt):
        return
    sys.__unraisablehook__(unraisable)


def main() -> None:
    """Entry point of the ``rtraj`` console script."""
    pause_collector()  # until the command starts (console.quick_imports says why)
    signal.signal(signal.SIGTERM, _terminate)
    signal.signal(signal.SIGINT, _terminate)
    sys.unraisablehook = _unraisable
    try:
        app()
    except SystemExit as done:
        status = done.code
    except KeyboardInterrupt:  # after the command, in click's own code
        status = 130
    else:
        status = 0
    if status == 130 and not interrupts.SAID[0]:
        # typer ends an interrupt outside the command (its parsing of the arguments) with
        # status 130 and not a word
        print("rtraj: error: interrupted", file=sys.stderr, flush=True)
    _exit(status)


def _exit(status) -> None:
    """End the process with an exit status once its output is flushed, without the
    interpreter's teardown: collecting numpy's, scipy's and matplotlib's modules took
    0.1-0.25 s after a command had finished (every file is written and closed by then)."""
    if status is None:
        status = 0
    elif not isinstance(status, int):  # SystemExit("message"): print it, as Python does
        print(status, file=sys.stderr)
        status = 1
    try:
        sys.stdout.flush()
        sys.stderr.flush()
    except (BrokenPipeError, ValueError):  # a closed pipe (rtraj ... | head): nothing to flush to
        pass
    os._exit(status)


if __name__ == "__main__":
    sys.exit(main())
