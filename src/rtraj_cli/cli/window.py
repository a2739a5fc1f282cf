"""The ``rtraj window`` command: a configuration flown at each hour of a reanalysis file (issue 24, launch windows).

Each hour's flight is `rtraj run CONFIG --set wind.time=HOUR`'s (`analysis.window.fly_hour`),
optionally aimed (`analysis.aim`) and with a small campaign (the `montecarlo` command's
library, `campaign.prepare` and `campaign.run`); the tables, the JSON and the files are
`present.window_views` and `present.window_outputs` (docs/range-safety.md, Launch windows).
"""

from __future__ import annotations

import contextlib
import json
import tempfile
import time
from pathlib import Path
from typing import Annotated

import typer

from rtraj_cli.cli.aim import TARGET_HELP, TARGET_XY_HELP, target_point
from rtraj_cli.cli.console import reports_errors, say, stderr, warm_up_kernel, warn
from rtraj_cli.errors import FlightError, InputError

FROM_HELP = "The window's first hour, UTC, as [wind] time takes it: 2020-02-22T10:00Z."
TO_HELP = "The window's last hour (included when the steps land on it), UTC."
STEP_HELP = "The time between the hours flown: 30min, 1h, 3h, 1h30min, PT1H [default: 1h]."
SAMPLES_HELP = "Fly a campaign of N dispersed flights at each hour (the configuration's [dispersion] table)."
AIM_HELP = "Aim each hour: the rail setting whose landing point in that hour's wind is on the target (rtraj aim)."
SOLVER_HELP = "reference (scipy, default, as rtraj run) or compiled (the numba kernel) for every flight."
TIME_KEY = "wind.time"


def _moment(text: str, option: str):
    from rtraj_cli.vehicle.sections import parse_utc

    try:
        return parse_utc(text)
    except ValueError as error:
        raise InputError(f"{option} {text!r}: {error}") from None


def _check_options(samples: int | None, seed: int | None, solver: str) -> None:
    if solver not in ("reference", "compiled"):
        raise InputError(f"--solver: must be reference or compiled, got {solver!r}")
    if samples is not None:
        from rtraj_cli.cli.montecarlo import check_campaign_options

        check_campaign_options(samples, seed, None, None)
    elif seed is not None:
        raise InputError("--seed: seeds the campaign of each hour; give -n N with it")


def _wind_file(cfg, config: Path) -> str:
    """Return the configuration's time-varying wind file, or raise InputError naming wind.model."""
    if cfg.wind.model != "reanalysis":
        raise InputError(
            f"{config}: wind.model = {cfg.wind.model!r} is not a time-varying wind file; rtraj window flies the "
            "hours of a reanalysis file: wind.model = \"reanalysis\" with wind.file and wind.time (docs/wind.md)"
        )
    return cfg.wind.file


@reports_errors
def window(
    config: Annotated[Path, typer.Argument(help="TOML configuration file with a [wind] reanalysis file.")],
    start: Annotated[str, typer.Option("--from", help=FROM_HELP)],
    end: Annotated[str, typer.Option("--to", help=TO_HELP)],
    step: Annotated[str, typer.Option("--step", help=STEP_HELP)] = "1h",
    overrides: Annotated[list[str] | None, typer.Option("--set", help="Override a key, KEY=VALUE.")] = None,
    aim: Annotated[bool, typer.Option("--aim", help=AIM_HELP)] = False,
    target: Annotated[str | None, typer.Option("--target", help=f"With --aim: {TARGET_HELP}")] = None,
    target_xy: Annotated[str | None, typer.Option("--target-xy", help=f"With --aim: {TARGET_XY_HELP}")] = None,
    samples: Annotated[int | None, typer.Option("-n", "--samples", help=SAMPLES_HELP)] = None,
    seed: Annotated[int | None, typer.Option("--seed", help="The campaigns' seed [default: stochastics.seed].")] = None,
    solver: Annotated[str, typer.Option("--solver", help=SOLVER_HELP)] = "reference",
    as_json: Annotated[bool, typer.Option("--json", help="Print the window as JSON on stdout, nothing else.")] = False,
    outdir: Annotated[
        Path | None,
        typer.Option("-o", "--outdir", help="Write window.json, window.geojson, window.kml, landing_shift.png here."),
    ] = None,
):
    """Fly the configuration at each hour of its reanalysis file, --from to --to: apogee, landings, aim, dispersion."""
    from rtraj_cli.analysis.window import HourOptions, parse_step, window_times
    from rtraj_cli.io.reanalysis_times import reanalysis_times
    from rtraj_cli.vehicle.config_files import load_config

    settings = list(overrides or [])
    _check_options(samples, seed, solver)
    interval = parse_step(step)
    first, last = _moment(start, "--from"), _moment(end, "--to")
    if (target is not None or target_xy is not None) and not aim:
        raise InputError("--target and --target-xy are the aim's target: give --aim with them")
    cfg = load_config(config, settings)
    if samples is not None and "wind.time" in cfg.dispersion:  # each hour's campaign flies that hour
        raise InputError(f'{config}: [dispersion] "wind.time" draws the launch hour; rtraj window flies each '
                         "hour of the window in turn: leave it out of the window's campaigns (-n)")  # fmt: skip
    wind_file = _wind_file(cfg, config)
    hours = window_times(first, last, interval, reanalysis_times(wind_file), wind_file)
    point = target_point(cfg, target, target_xy, str(config)) if aim else None
    if outdir is not None:
        _check_outdir(outdir, config, wind_file)
    path = _campaign_solver(solver) if samples is not None else None
    if solver == "compiled":
        _warm_up(cfg)
    started = time.perf_counter()
    options = HourOptions(solver, aim, point)
    with _campaign_space(outdir) as (staging, scratch):
        document = _fly_window(config, settings, cfg, hours, options, samples, seed, path, scratch)
        document["step_s"] = interval.total_seconds()
        document["seconds"] = time.perf_counter() - started
        if staging is not None:
            from rtraj_cli.present.window_outputs import write_window

            write_window(staging.staging, document)
            staging.commit()
    _report(document, config, as_json, outdir)


def _check_outdir(outdir: Path, config: Path, wind_file: str) -> None:
    from rtraj_cli.io.output_paths import check_output_dir
    from rtraj_cli.present.window_outputs import CAMPAIGNS_DIR, WINDOW_SET

    check_output_dir(outdir, "-o", WINDOW_SET, [*WINDOW_SET.files, CAMPAIGNS_DIR], inputs=[config, Path(wind_file)])


@contextlib.contextmanager
def _campaign_space(outdir: Path | None):
    """Yield (the result set being written, or None; the directory the hours' campaigns go in).

    With -o the campaigns are part of the set (OUTDIR/campaigns/HOUR/); without, they go
    in a temporary directory, removed at the end.
    """
    if outdir is None:
        with tempfile.TemporaryDirectory(prefix="rtraj-window-") as scratch:
            yield None, Path(scratch)
        return
    from rtraj_cli.io.result_sets import ResultSet
    from rtraj_cli.present.window_outputs import CAMPAIGNS_DIR, WINDOW_SET

    with ResultSet(outdir, WINDOW_SET) as result_set:
        yield result_set, result_set.staging / CAMPAIGNS_DIR


def _campaign_solver(solver: str) -> str:
    from rtraj_cli.flight import kernel

    if solver == "compiled" and kernel.numba is None:
        raise InputError(kernel.NUMBA_MISSING)
    return solver


def _warm_up(cfg) -> None:
    """Compile the kernel (or load its cache) before the clock starts, as `rtraj run` and `rtraj aim` do."""
    from rtraj_cli.io.model_inputs import load_model

    warm_up_kernel(load_model(cfg))


def _fly_window(config: Path, settings: list[str], cfg, hours, options, samples, seed, path, scratch: Path) -> dict:
    """Return window.json's content: every hour flown (and aimed, and its campaign flown)."""
    from rtraj_cli import __version__
    from rtraj_cli.analysis.window import fly_hour, iso, label
    from rtraj_cli.io.model_inputs import load_model
    from rtraj_cli.vehicle.config_files import load_config

    site = cfg.launch_site
    rows = []
    with _progress(len(hours)) as step:
        for index, moment in enumerate(hours):
            step(index, label(moment))
            hour_cfg = load_config(config, [*settings, f'{TIME_KEY}="{iso(moment)}"'])
            try:
                row = fly_hour(hour_cfg, load_model(hour_cfg), moment, options, str(config))
                if samples is not None:
                    row["campaign"] = _hour_campaign(hour_cfg, row, samples, seed, path, scratch, str(config))
            except FlightError as error:
                raise FlightError(f"{label(moment)}: {error}") from None
            _place(row, site)
            rows.append(row)
    return {
        "rtraj_version": __version__,
        "config": str(config), "title": cfg.title or site.name or config.stem, "wind_file": cfg.wind.file,
        "from_utc": iso(hours[0]), "to_utc": iso(hours[-1]), "hour_count": len(hours),
        "solver": options.solver, "aim": options.aim, "samples": samples or 0,
        "site": {"name": site.name, "latitude_deg": site.latitude_deg, "longitude_deg": site.longitude_deg,
                 "elevation_m": site.elevation_m, "x_heading_deg": site.x_heading_deg},
        "max_ground_wind_m_s": cfg.range.max_ground_wind_m_s,
        "hours": rows,
    }  # fmt: skip


def _hour_campaign(cfg, row: dict, samples: int, seed: int | None, path: str, scratch: Path, source: str) -> dict:
    """Return an hour's campaign figures: its flights at the hour's setting (the aimed one with --aim)."""
    from rtraj_cli.campaign.prepare import prepare_campaign
    from rtraj_cli.campaign.run import run_campaign
    from rtraj_cli.present.window_outputs import CAMPAIGNS_DIR, hour_directory_name
    from rtraj_cli.present.window_views import campaign_figures

    if row["aim"] is not None:
        from rtraj_cli.analysis.aim import aimed_config
        from rtraj_cli.analysis.aim_flights import RailSetting
        from rtraj_cli.vehicle.config_files import validate_config

        setting = RailSetting(row["aim"]["rail_inclination_deg"], row["aim"]["rail_azimuth_deg"])
        cfg = validate_config(aimed_config(cfg, setting, source), source)
    directory = scratch / hour_directory_name(row["time_utc"])
    campaign = prepare_campaign(cfg, seed, False, solver=path)
    outcome = run_campaign(campaign, directory, samples)
    if outcome.statistics["counts"]["ok"] == 0:
        first = outcome.statistics["failures"][0]
        raise FlightError(f"no flight of the hour's campaign could be flown; sample {first['sample']}: "
                          f"{first['error']}")  # fmt: skip
    kept = f"{CAMPAIGNS_DIR}/{directory.name}" if scratch.name == CAMPAIGNS_DIR else None
    figures = campaign_figures(outcome.statistics, kept)
    figures["rail_setting"] = "aimed" if row["aim"] is not None else "configured"
    return figures


def _place(row: dict, site) -> None:
    """Add the latitude and longitude of each landing point of an hour, where the site has a longitude."""
    from rtraj_cli.present.geography import SiteFrame, to_geodetic

    frame = None
    if site.longitude_deg is not None:
        frame = SiteFrame(site.latitude_deg, site.longitude_deg, site.elevation_m, site.x_heading_deg, site.name)
    points = list(row["bodies"])
    for point in points:
        lat, lon = (None, None)
        if frame is not None:
            lat, lon, _ = (float(v) for v in to_geodetic(frame, point["x_m"], point["y_m"], 0.0))
        point["latitude_deg"], point["longitude_deg"] = lat, lon


@contextlib.contextmanager
def _progress(count: int):
    """Yield step(index, label): the hour in progress on stderr, in a terminal only."""
    if not stderr.is_terminal:
        yield lambda index, text: None
        return
    with stderr.status("flying") as status:
        yield lambda index, text: status.update(f"hour {index + 1} of {count}: {text}")


def _report(document: dict, config: Path, as_json: bool, outdir: Path | None) -> None:
    from rtraj_cli.analysis.window import label

    if as_json:
        print(json.dumps(document, allow_nan=False))
    else:
        from rtraj_cli.cli.display import print_table
        from rtraj_cli.present.window_views import window_tables

        say(f"Launch window of {config}: {document['hour_count']} hours of {document['wind_file']}, "
            f"{label_of(document['from_utc'], label)} to {label_of(document['to_utc'], label)} "
            f"every {_duration(document['step_s'])}")  # fmt: skip
        for table in window_tables(document):
            print_table(table)
        say(f"{document['hour_count']} hours in {document['seconds']:.2f} s ({document['solver']} engine)"
            + (f"; results in {outdir}/" if outdir is not None else ""))  # fmt: skip
    _warn_once(document)
    for row in document["hours"]:
        when = label_of(row["time_utc"], label)
        if row["ground_wind_exceeded"]:
            warn(f"{when}: launch-commit criterion: the ground wind is {row['ground_wind_m_s']:.3g} m/s, over "
                 f"range.max_ground_wind_m_s = {document['max_ground_wind_m_s']:g} m/s")  # fmt: skip
        if row["aim"] is not None and not row["aim"]["reached"]:
            warn(f"{when}: no rail setting within range.max_rail_inclination_deg lands the vehicle on the target; "
                 f"the best misses it by {row['aim']['miss_with_correction_m']:.1f} m")  # fmt: skip
        if row["campaign"] is not None and row["campaign"]["failed"]:
            warn(f"{when}: {row['campaign']['failed']} of {row['campaign']['samples']} campaign flights failed")


def _warn_once(document: dict) -> None:
    """Print each of the flights' warnings once, with the hours it came in (a drag table's
    Mach range left at every hour is one warning, not one an hour)."""
    import re

    from rtraj_cli.analysis.window import label

    seen: dict[str, tuple[list[str], list[str]]] = {}
    for row in document["hours"]:
        for line in row["warnings"]:
            lines, when = seen.setdefault(re.sub(r"\d+(?:\.\d*)?(?:e[-+]?\d+)?", "#", line), ([], []))
            lines.append(line)
            when.append(label_of(row["time_utc"], label))
    for lines, when in seen.values():
        if len(when) == 1:
            warn(f"{when[0]}: {lines[0]}")
            continue
        at = "every hour" if len(when) == document["hour_count"] else f"{len(when)} hours from {when[0]}"
        figures = "" if len(set(lines)) == 1 else f"; its figures those of {when[0]}"
        warn(f"{at}{figures}: {lines[0]}")


def label_of(text: str, label) -> str:
    """Return window.json's time (ISO 8601) as the tables show it."""
    from datetime import datetime

    return label(datetime.fromisoformat(text.replace("Z", "+00:00")))


def _duration(seconds: float) -> str:
    seconds = int(seconds)
    hours, rest = divmod(seconds, 3600)
    minutes, seconds = divmod(rest, 60)
    return "".join(f"{value}{unit}" for value, unit in ((hours, "h"), (minutes, "min"), (seconds, "s")) if value)


def register(app: typer.Typer) -> None:
    """Add the window command to the application."""
    app.command(name="window")(window)
