"""The ``rtraj wind`` command: the wind and the air a configuration's flight will meet.

So that a user can check that a wind file was read as intended (its levels, units and
directions) before flying it: the profile at its own levels, or on a regular ladder of
altitudes, as a table or as a CSV file.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import typer
from rich.table import Table

from rtraj_cli.cli.console import reports_errors, say, warn
from rtraj_cli.errors import InputError


@reports_errors
def wind(
    config: Annotated[Path, typer.Argument(help="TOML configuration file.")],
    overrides: Annotated[list[str] | None, typer.Option("--set", help="Override a key, KEY=VALUE.")] = None,
    step: Annotated[
        float | None,
        typer.Option("--step", help="Show a regular ladder of altitudes above the site this far apart [m] "
                     "[default: the profile's own levels]."),
    ] = None,
    top: Annotated[
        float | None,
        typer.Option("--to", help="Highest altitude above the site of the ladder [m] [default: the profile's top, or 10 km]."),
    ] = None,
    csv: Annotated[Path | None, typer.Option("--csv", help="Also write the profile as a CSV file.")] = None,
    members: Annotated[
        bool,
        typer.Option("--members", help="Show an ensemble file's spread at the [wind] time: the members' mean and "
                     "min-max of the east and north wind, and of the speed, per altitude."),
    ] = False,
):
    """The wind and atmosphere profile the flight will use (after reading its [wind] file)."""
    from rtraj_cli.cli.atmosphere import ladder, show_table
    from rtraj_cli.io.model_inputs import load_model
    from rtraj_cli.io.output_paths import check_output_file
    from rtraj_cli.io.results import write_atomic
    from rtraj_cli.physics.atmosphere import MAX_ALTITUDE
    from rtraj_cli.vehicle.config_files import load_config
    from rtraj_cli.vehicle.weather import PROFILE_COLUMNS, profile_altitudes, profile_rows

    if csv is not None:
        check_output_file(csv, "--csv")
    cfg = load_config(config, list(overrides or []))
    for line in cfg.warnings:  # the profile shown is what the warning says (wind.model = none)
        warn(f"{config}: {line}")
    model = load_model(cfg)
    site, weather = model.site, model.weather
    if step is not None or top is not None:
        step = 100.0 if step is None else step
        last = top if top is not None else (weather.top if weather.top is not None else 10_000.0)
        top_of_model = MAX_ALTITUDE - site.elevation
        if not 0 <= last <= top_of_model:
            raise InputError(
                f"--to: must be 0..{top_of_model:g} m above the site (the atmosphere model ends "
                f"{MAX_ALTITUDE:g} m above sea level), got {last:g}"
            )
        altitudes = ladder(0.0, last, step, ("the site", "--to", "--step"))
    else:
        altitudes = profile_altitudes(weather)
    columns = PROFILE_COLUMNS
    if members:
        rows, columns, spread_of = _spread(cfg, model, altitudes)
    else:
        rows = profile_rows(weather, altitudes, site.elevation, site.radius, site.temperature_offset, site.x_heading)
    if csv is not None:
        header = ",".join(name for name, _ in columns)
        text = header + "\n" + "".join(",".join(repr(float(v)) for v in row) + "\n" for row in rows)
        write_atomic(csv, lambda p: p.write_text(text))
    heading = math.degrees(site.x_heading)
    title = f"Wind: {weather.source}" + (f" ({weather.description})" if weather.description else "")
    if members:
        title = f"Wind: {weather.source}, the spread of {spread_of}"
    table = Table(title=title, title_justify="left")
    for _, label in columns:
        table.add_column(label, justify="right")
    for row in rows:
        table.add_row(*(f"{v:.6g}" for v in row))
    show_table(table, len(rows))
    notes = [f"frame x axis at {heading:g} deg from true north; 'from' is where the wind blows from"]
    if weather.top is not None:
        notes.append(f"above {weather.top:.0f} m the wind is held at its last value")
    if len(weather.atmosphere.table):
        air_top = float(weather.atmosphere.table[-1, 0]) - site.elevation
        notes.append(f"measured air up to {air_top:.0f} m above the site, the US 1976 model (matched) above")
    else:
        notes.append("air: the US 1976 model" + (f", offset {site.temperature_offset:+.2f} K" if site.temperature_offset else ""))
    for note in notes:
        say(f"  {note}")
    if csv is not None:
        say(f"{len(rows)} altitudes written to {csv}")


def _spread(cfg, model, altitudes):
    """Return the ensemble's spread rows at altitudes (SPREAD_COLUMNS), the columns and the
    members in words; exit 2 for a wind without an ensemble file."""
    from rtraj_cli.io.reanalysis_series import file_members_and_times, series_profiles
    from rtraj_cli.vehicle.sections import parse_utc
    from rtraj_cli.vehicle.weather import SPREAD_COLUMNS, build_weather, ensemble_spread
    from rtraj_cli.vehicle.weather_draws import members_text

    wind, site_cfg, site = cfg.wind, cfg.launch_site, model.site
    if wind.model != "reanalysis":
        raise InputError(f"--members: shows an ensemble file's members; the wind model is {wind.model!r}, not 'reanalysis'")
    numbers, _ = file_members_and_times(wind.file)
    if numbers is None:
        raise InputError(f"--members: {wind.file} holds no ensemble members (no 'number')")
    keys = tuple((parse_utc(wind.time), member) for member in numbers)
    profiles = series_profiles(str(wind.file), keys, site_cfg.latitude_deg, site_cfg.longitude_deg,
                               f"members {members_text(numbers)} at {wind.time}")  # fmt: skip
    weathers = [build_weather(wind, site.elevation, site_cfg.latitude_deg, site_cfg.longitude_deg,
                              site_cfg.x_heading_deg, site.radius, profile=profiles[key]) for key in keys]  # fmt: skip
    rows = ensemble_spread(weathers, altitudes, site.elevation, site.radius, site.temperature_offset, site.x_heading)
    return rows, SPREAD_COLUMNS, f"{len(numbers)} members ({members_text(numbers)}) at {parse_utc(wind.time):%Y-%m-%d %H:%M} UTC"


def register(app: typer.Typer) -> None:
    """Add the wind command to the application."""
    app.command(name="wind")(wind)
