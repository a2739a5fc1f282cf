"""The ``rtraj montecarlo`` command (spec notes §3): a dispersion campaign from a configuration."""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Annotated

import typer
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

from rtraj_cli.cli.console import reports_errors, say, solver_choice, stderr, stdout, warn
from rtraj_cli.cli.report import REPORT_HELP, report_after_run
from rtraj_cli.errors import FlightError, InputError

COMMAND_NAME = "montecarlo"
FAILURES_SHOWN = 3


@reports_errors
def montecarlo(
    config: Annotated[
        Path, typer.Argument(help="TOML configuration file with a [dispersion] table.")
    ],
    samples: Annotated[int, typer.Option("-n", "--samples", help="Number of flights N (1 to 1,000,000).")],
    seed: Annotated[
        int | None,
        typer.Option(
            "--seed", help="Campaign seed S [default: the configuration's stochastics.seed]."
        ),
    ] = None,
    workers: Annotated[
        int | None,
        typer.Option(
            "--workers",
            "-w",
            help="Worker processes, at most 4 per core [default: the machine's cores, or 1 when the campaign is too "
            "short for starting them to pay].",
        ),
    ] = None,
    resume: Annotated[
        bool,
        typer.Option(
            "--resume", help="Complete an interrupted campaign in OUTDIR, keeping its samples."
        ),
    ] = False,
    outdir: Annotated[
        Path | None,
        typer.Option(
            "-o", "--outdir", help="Output directory [default: results/<config stem>-montecarlo]."
        ),
    ] = None,
    trajectories: Annotated[
        bool,
        typer.Option(
            "--trajectories",
            help="Also write each flight's trajectory (OUTDIR/trajectories/sample=I/).",
        ),
    ] = False,
    scheduler: Annotated[
        str | None,
        typer.Option(
            "--scheduler",
            help="Run on a Dask cluster: the scheduler's address, e.g. tcp://host:8786.",
        ),
    ] = None,
    flight_timeout: Annotated[
        float | None,
        typer.Option(
            "--flight-timeout",
            help="Stop a flight after this many seconds of computing time and record it as failed "
            "(0 or inf: no limit; at most 1e6) [default: 120].",
        ),
    ] = None,
    quiet: Annotated[bool, typer.Option("-q", "--quiet", help="Print nothing but errors.")] = False,
    solver: Annotated[
        str,
        typer.Option(
            "--solver",
            help="compiled: the numba kernel, about 50x faster; reference: scipy (flight.py); "
            "auto: compiled when numba is installed [default: auto].",
        ),
    ] = "auto",
    report: Annotated[bool, typer.Option("--report", help=REPORT_HELP)] = False,
    max_risk: Annotated[float | None, typer.Option("--max-risk", help=MAX_RISK_HELP)] = None,
):
    """Fly N dispersed flights; write samples.parquet and dispersion.json."""
    from rtraj_cli.campaign.executors import default_workers
    from rtraj_cli.campaign.prepare import prepare_campaign

    check_campaign_options(samples, seed, workers, flight_timeout)
    _check_parallel(workers, scheduler)
    target = _campaign_dir(config, outdir, trajectories)
    limit = _flight_time_limit(flight_timeout)
    path = _solver_path(solver, quiet)
    campaign = _check_max_risk(max_risk, config, lambda: prepare_campaign(config, seed, trajectories, limit, path))
    identical = _nothing_varies(campaign)
    if not quiet:
        if identical:
            warn(_identical_words(config, "the samples"))
        _warn_if_sample_by_sample(campaign, config)
    if workers is None and scheduler is None:
        workers = default_workers(path, samples)
    outcome = _fly_campaign(campaign, target, samples, workers, scheduler, resume, quiet)
    statistics = outcome.statistics
    if statistics["counts"]["ok"] == 0:
        raise _no_flight(statistics, target)
    if report:
        report_after_run(target, quiet)
    if not quiet:
        _show_outcome(outcome, samples, target)
        if identical:  # again under the tables, where it is read: their spread is rounding
            warn(_identical_words(config, f"the {samples} flights") + "; their spread above is rounding, "
                 "not dispersion (configs/spaceport_campaign.toml has a [dispersion] table)")
    if max_risk is not None:
        _check_risk(statistics, max_risk, target)


def _check_parallel(workers: int | None, scheduler: str | None) -> None:
    """Raise InputError for --workers with --scheduler, or a malformed --scheduler address."""
    if workers is not None and scheduler is not None:
        raise InputError("--workers and --scheduler: give one; on a Dask cluster its workers fly the samples")
    if scheduler is not None:
        from rtraj_cli.campaign.executors import check_scheduler_address

        check_scheduler_address(scheduler)


def _check_max_risk(max_risk: float | None, config: Path, prepare):
    """Return the campaign `prepare()` makes, --max-risk checked before and against it (exit 2)."""
    if max_risk is not None and not 0.0 <= max_risk <= 1.0:
        raise InputError(f"--max-risk {max_risk:g}: a probability in [0, 1]")
    campaign = prepare()
    range_table = campaign.raw.get("range") or {}
    if max_risk is not None and not (range_table.get("boundary") or range_table.get("keep_out")):
        raise InputError(f"--max-risk: {config} gives no [range] boundary or keep_out to take the risk of")
    return campaign


def _check_risk(statistics: dict, max_risk: float, target: Path) -> None:
    """Raise RiskExceeded (exit 3) where a containment probability's upper bound exceeds max_risk."""
    from rtraj_cli.analysis.containment import highest_risk
    from rtraj_cli.errors import RiskExceeded

    worst = highest_risk(statistics["containment"])
    if worst is not None and worst[0] > max_risk:
        raise RiskExceeded(
            f"--max-risk {max_risk:g}: the risk's 95 % upper bound is {worst[0]:.3g} ({worst[1]}); "
            f"the results are in {target}/ (dispersion.json, containment)"
        )


MAX_RISK_HELP = ("Exit 3 when the 95 % upper bound of any body's probability of landing outside the [range] boundary "
                 "or in a keep-out zone exceeds P (for CI and launch-day scripts).")


def _campaign_dir(config: Path, outdir: Path | None, trajectories: bool) -> Path:
    """Return the campaign's output directory, checked before any work (-o or the default)."""
    from rtraj_cli.campaign.store import CAMPAIGN_SET, TRAJECTORIES_DIR
    from rtraj_cli.io.output_paths import check_output_dir
    from rtraj_cli.io.results import DISPERSION_FILE, SAMPLES_FILE

    target = outdir if outdir is not None else Path("results") / f"{config.stem}-montecarlo"
    check_output_dir(
        target,
        "-o" if outdir is not None else "the output directory",
        CAMPAIGN_SET,
        [SAMPLES_FILE, DISPERSION_FILE, *([TRAJECTORIES_DIR] if trajectories else [])],
    )
    return target


def _flight_time_limit(flight_timeout: float | None) -> float | None:
    """Return a flight's computing-time limit [s] of --flight-timeout, or None for no limit."""
    from rtraj_cli.campaign.samples import FLIGHT_TIMEOUT_S

    limit = FLIGHT_TIMEOUT_S if flight_timeout is None else flight_timeout
    return None if limit == 0 or math.isinf(limit) else limit


def _nothing_varies(campaign) -> bool:
    """Return whether neither the [dispersion] table nor the stochastic force varies the samples."""
    stochastics = campaign.raw["stochastics"]
    stochastic_on = stochastics["enabled"] and (stochastics["bound"] or stochastics["max_bound"])
    return not campaign.dispersion.entries and not stochastic_on


def _identical_words(config: Path, what: str) -> str:
    return (f"{config}: nothing varies between {what}: the [dispersion] table is empty "
            "and the stochastic force is off ([stochastics] enabled, bound)")  # fmt: skip


def _warn_if_sample_by_sample(campaign, config: Path) -> None:
    """Say once why a compiled campaign flies sample by sample instead of on the batch path."""
    if campaign.solver != "compiled":
        return
    from rtraj_cli.campaign.batch import batch_unsupported

    reason = batch_unsupported(campaign)
    if reason is not None:
        warn(
            f"{config}: this campaign flies sample by sample, about 2-3x slower than the batch "
            f"path, because of {reason} (docs/montecarlo.md, the batch path)"
        )


def _fly_campaign(
    campaign,
    target: Path,
    samples: int,
    workers: int | None,
    scheduler: str | None,
    resume: bool,
    quiet: bool,
):
    """Return the outcome of run_campaign, its progress shown on stderr (unless quiet)."""
    from rtraj_cli.campaign.run import run_campaign

    if scheduler:
        where = f"on {scheduler}"
    else:
        where = "in this process" if workers == 1 else f"on {workers} workers"
    bar = Progress(
        TextColumn("[progress.description]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("{task.fields[failed]} failed"),
        TimeElapsedColumn(),
        TextColumn("ETA"),
        TimeRemainingColumn(),
        console=stderr,
        disable=quiet,
    )
    with bar:
        task = bar.add_task(f"flights {where}", total=samples, failed=0)
        return run_campaign(
            campaign,
            target,
            samples,
            workers=workers or 1,
            scheduler=scheduler,
            resume=resume,
            progress=lambda done, failed: bar.update(task, completed=done, failed=failed),
        )


def _show_outcome(outcome, samples: int, target: Path) -> None:
    """Print the failed samples (the first few), the statistics tables and the flight rate."""
    from rtraj_cli.present.campaign_tables import statistics_tables

    statistics = outcome.statistics
    failed = statistics["failures"]
    if failed:
        warn(f"{len(failed)} of {samples} samples failed (status and error in samples.parquet):")
        for failure in failed[:FAILURES_SHOWN]:
            warn(f"  sample {failure['sample']} ({failure['status']}): {failure['error']}")
        if len(failed) > FAILURES_SHOWN:
            warn(f"  ... and {len(failed) - FAILURES_SHOWN} more")
    for table in statistics_tables(statistics):
        stdout.print(table)
    rate = outcome.flown / outcome.wall_time_s if outcome.wall_time_s > 0 else float("nan")
    flown = f"{outcome.flown} flights in {outcome.wall_time_s:.1f} s, {rate:.2f} flights/s"
    say(f"Results in {target}/ ({flown})")


def check_campaign_options(
    samples: int, seed: int | None, workers: int | None, flight_timeout: float | None
) -> None:
    """Raise InputError for an option out of its range, before anything is read or flown."""
    from rtraj_cli.campaign.samples import MAX_FLIGHT_TIMEOUT_S, MAX_SAMPLES, max_workers

    if not 1 <= samples <= MAX_SAMPLES:
        raise InputError(
            f"-n {samples}: the number of flights must be 1..{MAX_SAMPLES:,} (samples.parquet is "
            f"merged in memory); for more, run several campaigns with other --seed values"
        )
    if seed is not None and seed < 0:
        raise InputError(f"--seed: must be an integer >= 0, got {seed}")
    if workers is not None and not 1 <= workers <= max_workers():
        raise InputError(
            f"--workers {workers}: must be 1..{max_workers()} (4 per core of the "
            f"{os.cpu_count() or 1} here; more processes only share the cores)"
        )
    if flight_timeout is not None and not (
        0 <= flight_timeout <= MAX_FLIGHT_TIMEOUT_S or flight_timeout == math.inf
    ):
        raise InputError(
            f"--flight-timeout {flight_timeout:g}: must be 0..{MAX_FLIGHT_TIMEOUT_S:g} s of "
            "computing time per flight, or 0 or inf for no limit"
        )


def _solver_path(solver: str, quiet: bool) -> str:
    """Return the solver path of a campaign (its kernel is compiled later, once, before any worker starts)."""
    return solver_choice(solver, quiet, "the campaign")


def _no_flight(statistics: dict, target: Path) -> FlightError:
    first = statistics["failures"][0]
    return FlightError(
        f"no sample of the campaign could be flown (results in {target}/); "
        f"sample {first['sample']}: {first['error']}"
    )


def register(app: typer.Typer) -> None:
    """Add the ``montecarlo`` command to a typer app (once; a second call does nothing)."""
    if any(info.name == COMMAND_NAME for info in app.registered_commands):
        return
    app.command(COMMAND_NAME)(montecarlo)
