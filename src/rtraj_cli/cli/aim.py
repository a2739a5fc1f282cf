"""The ``rtraj aim`` command: the rail setting that corrects for the wind (issue 24, wind weighting).

The computation is `rtraj_cli.analysis.aim`; this module reads the options (the target in
the frame or on the map, the body, the layers), prints the setting, the misses and the
wind-weighting table (or the JSON), and writes the aimed configuration (docs/range-safety.md).
"""

from __future__ import annotations

import json
import math
import os
import time
from pathlib import Path
from typing import Annotated

import typer
from rich.table import Table

from rtraj_cli.cli.console import reports_errors, say, warm_up_kernel, warn
from rtraj_cli.errors import InputError

TARGET_HELP = "Aim at this point on the map, LAT,LON [deg, north and east positive] (needs launch_site.longitude_deg)."
TARGET_XY_HELP = "Aim at this point of the frame, X,Y [m] (x along launch_site.x_heading_deg, y 90 deg left of it)."
BODY_HELP = "The body aimed: 0 the vehicle's landing (default), K spent stage K's impact."
LAYERS_HELP = ("The wind-weighting layers' boundaries, Z1,Z2,... [m above the site] "
               "[default: 8 layers to the powered flight's top, 4 to apogee].")  # fmt: skip


def _pair(text: str, option: str, example: str) -> tuple[float, float]:
    """Return the two finite numbers of ``A,B``, or raise InputError naming the option."""
    parts = text.split(",")
    try:
        values = [float(part) for part in parts]
    except ValueError:
        values = []
    if len(values) != 2 or not all(math.isfinite(v) for v in values):
        raise InputError(f"{option} {text!r}: give two numbers separated by a comma, e.g. {option} {example}")
    return values[0], values[1]


def target_point(cfg, target: str | None, target_xy: str | None, source: str):
    """Return the target (x, y) [m] in the frame from the options, None for the nominal impact point."""
    if target is not None and target_xy is not None:
        raise InputError("give the target once: --target LAT,LON or --target-xy X,Y, not both")
    if target_xy is not None:
        return _pair(target_xy, "--target-xy", "1500,-200")
    if target is None:
        return None
    lat, lon = _pair(target, "--target", "32.99,-106.95")
    if not (-90.0 <= lat <= 90.0 and -180.0 <= lon <= 180.0):
        raise InputError(f"--target {target!r}: the latitude must be in [-90, 90] and the longitude in [-180, 180] deg")
    site = _site(cfg)
    if site is None:
        raise InputError(f"--target: {source} gives no launch_site.longitude_deg to place a point on the map; "
                         "give it, or the target in the frame with --target-xy X,Y")  # fmt: skip
    from rtraj_cli.present.geography import to_frame

    x, y, _ = to_frame(site, lat, lon, site.elevation_m)
    return float(x), float(y)


def _site(cfg):
    """Return the site's frame on the map, or None without a longitude."""
    from rtraj_cli.present.geography import SiteFrame

    site = cfg.launch_site
    if site.longitude_deg is None:
        return None
    return SiteFrame(site.latitude_deg, site.longitude_deg, site.elevation_m, site.x_heading_deg, site.name)


def _check_write(write: Path | None, force: bool, config: Path) -> None:
    from rtraj_cli.io.output_paths import check_output_file

    if write is None:
        return
    check_output_file(write, "--write")
    if write.exists() and config.exists() and os.path.samefile(write, config):
        raise InputError(f"--write {write}: is the configuration aimed; give another file name")
    if (write.exists() or write.is_symlink()) and not force:
        raise InputError(f"--write {write}: already exists; give --force to replace it, or another name")


@reports_errors
def aim(
    config: Annotated[Path, typer.Argument(help="TOML configuration file.")],
    overrides: Annotated[list[str] | None, typer.Option("--set", help="Override a key, KEY=VALUE.")] = None,
    target: Annotated[str | None, typer.Option("--target", help=TARGET_HELP)] = None,
    target_xy: Annotated[str | None, typer.Option("--target-xy", help=TARGET_XY_HELP)] = None,
    body: Annotated[int, typer.Option("--body", "-b", help=BODY_HELP)] = 0,
    layers: Annotated[str | None, typer.Option("--layers", help=LAYERS_HELP)] = None,
    solver: Annotated[
        str, typer.Option("--solver", help="reference (scipy, default) or compiled (the numba kernel).")
    ] = "reference",
    as_json: Annotated[bool, typer.Option("--json", help="Print the result as JSON on stdout, nothing else.")] = False,
    write: Annotated[
        Path | None, typer.Option("--write", help="Write the configuration with the corrected setting to this TOML file.")
    ] = None,
    force: Annotated[bool, typer.Option("--force", help="Let --write replace an existing file.")] = False,
):
    """Solve the rail setting whose landing point in the configured wind is on the target, and the wind-weighting table."""
    from rtraj_cli.analysis.aim import OutOfReach
    from rtraj_cli.analysis.aim import aim as aim_at
    from rtraj_cli.analysis.wind_weighting import given_bounds
    from rtraj_cli.io.model_inputs import load_model
    from rtraj_cli.vehicle.config_files import load_config

    if solver not in ("reference", "compiled"):
        raise InputError(f"--solver: must be reference or compiled, got {solver!r}")
    if body < 0:
        raise InputError(f"--body {body}: 0 (the vehicle) or K >= 1 (spent stage K)")
    bounds = given_bounds(layers) if layers is not None else None
    _check_write(write, force, config)
    cfg = load_config(config, list(overrides or []))
    point = target_point(cfg, target, target_xy, str(config))
    if body >= len(cfg.stage_tables):
        spent = len(cfg.stage_tables) - 1
        what = f"spent stages 1 to {spent}" if spent > 1 else ("spent stage 1" if spent else "no spent stage")
        raise InputError(f"--body {body}: {config} flies the vehicle (0) and {what}")
    model = load_model(cfg)
    if solver == "compiled":
        warm_up_kernel(model)
    started = time.perf_counter()
    result = aim_at(cfg, model, solver, body, point, bounds, str(config))
    seconds = time.perf_counter() - started
    site = _site(cfg)
    if as_json:
        print(json.dumps({**result.as_dict(), **_map_points(result, site), "solver": solver, "seconds": seconds}))
    else:
        _show(result, config, point is None, site, solver, seconds)
    for line in result.warnings():
        warn(line)
    if not result.reached:
        raise OutOfReach(_out_of_reach(result))
    if write is not None:
        _write(write, cfg, result, config)
        if not as_json:
            say(f"Configuration with the corrected setting written to {write}")


def _out_of_reach(result) -> str:
    corrected = result.corrected
    where = "at the limit" if result.on_limit else "inside the limit, where the search stopped"
    return (f"no rail setting within range.max_rail_inclination_deg = {result.max_inclination_deg:g} deg lands "
            f"{_body_name(result.body)} on the target: the best, inclination {corrected.inclination_deg:.3f} deg and "
            f"azimuth {corrected.azimuth_deg:.3f} deg ({where}), misses it by {result.miss_with:.1f} m")  # fmt: skip


def _write(path: Path, cfg, result, config: Path) -> None:
    import tomli_w

    from rtraj_cli.analysis.aim import aimed_config
    from rtraj_cli.io.results import write_atomic

    raw = aimed_config(cfg, result.corrected, str(config))
    header = (f"# Written by rtraj aim from {config}: its configuration resolved (SI keys, absolute paths)\n"
              f"# with the rail setting that lands {_body_name(result.body)} on the target in its wind.\n")  # fmt: skip
    text = header + tomli_w.dumps(raw)
    write_atomic(path, lambda temporary: temporary.write_text(text, encoding="utf-8"))


def _body_name(body: int) -> str:
    return "the vehicle" if body == 0 else f"spent stage {body}"


def _map_points(result, site) -> dict:
    """Return the target's and the aimed landing point's latitude and longitude, where the
    site has a longitude."""
    if site is None:
        return {}
    from rtraj_cli.present.geography import to_geodetic

    points = {}
    for name, (x, y) in (("target", result.target), ("landing_aimed", result.aimed_landing)):
        lat, lon, _ = to_geodetic(site, x, y, 0.0)
        points[f"{name}_latitude_deg"], points[f"{name}_longitude_deg"] = float(lat), float(lon)
    return points


def _show(result, config: Path, nominal: bool, site, solver: str, seconds: float) -> None:
    """Print the target, the settings and misses, and the wind-weighting table."""
    from rtraj_cli.cli.display import print_table

    where = "the nominal impact point (calm air, the configured setting)" if nominal else "the target"
    mapped = _map_points(result, site)
    on_map = f" ({mapped['target_latitude_deg']:.5f}, {mapped['target_longitude_deg']:.5f})" if mapped else ""
    say(f"Aiming {_body_name(result.body)} of {config} at {where}: x {result.target[0]:.1f} m, "
        f"y {result.target[1]:.1f} m{on_map}")  # fmt: skip
    settings = Table(title="Rail setting", title_justify="left")
    for label in ("", "inclination [deg]", "azimuth [deg]", "elevation [deg]", "heading [deg]",
                  "landing x [m]", "landing y [m]", "miss [m]"):  # fmt: skip
        settings.add_column(label, justify="right" if label else "left")
    heading = result.x_heading_deg
    for label, setting, landing, miss in (
        ("configured", result.configured, result.wind_landing, result.miss_without),
        ("corrected", result.corrected, result.aimed_landing, result.miss_with),
    ):
        settings.add_row(label, f"{setting.inclination_deg:.3f}", f"{setting.azimuth_deg:.3f}",
                         f"{setting.elevation_deg:.3f}", f"{setting.heading_deg(heading):.3f}",
                         f"{landing[0]:.1f}", f"{landing[1]:.1f}", f"{miss:.2f}")  # fmt: skip
    print_table(settings)
    say("  inclination from the vertical and azimuth counter-clockwise from the frame's x axis (the seed's keys); "
        "elevation from the horizon and heading clockwise from north (compass form)")  # fmt: skip
    if result.on_limit:
        say(f"  the corrected setting is at range.max_rail_inclination_deg = {result.max_inclination_deg:g} deg")
    _show_weighting(result)
    say(f"{result.flights} flights in {seconds:.2f} s ({solver} engine)")


def _show_weighting(result) -> None:
    from rtraj_cli.cli.display import print_table
    from rtraj_cli.vehicle.weather import blowing_from, east_north

    data = result.as_dict()["wind_weighting"]
    table = Table(title=f"Wind weighting: unit winds from {data['unit_wind_from_deg']:.0f} deg", title_justify="left")
    for label in ("layer [m]", "factor", "cumulative", "unit-wind effect [m per m/s]", "mean wind [m/s]", "from [deg]"):
        table.add_column(label, justify="right")
    heading = math.radians(result.x_heading_deg)
    for layer in result.weighting.layers:
        speed = math.hypot(*layer.mean_wind)
        bearing = f"{blowing_from(*east_north(*layer.mean_wind, heading)):.0f}" if speed > 0.05 else ""
        table.add_row(f"{layer.bottom:.0f} - {layer.top:.0f}", _fixed(layer.factor, 4), _fixed(layer.cumulative, 4),
                      _fixed(layer.effect, 1), f"{speed:.1f}", bearing)  # fmt: skip
    print_table(table)
    if not data["weighted"]:
        say("  no layer's wind moves the landing point: the factors are 0")
    say(f"  ballistic wind: {data['ballistic_wind_speed_m_s']:.2f} m/s from {data['ballistic_wind_from_deg']:.0f} deg; "
        f"total unit-wind effect {data['total_unit_effect_m_per_m_s']:.1f} m per m/s "
        f"(a uniform 1 m/s wind, flown: {data['uniform_unit_effect_m_per_m_s']:.1f})")  # fmt: skip
    say(f"  ground wind {result.ground_wind:.1f} m/s (limit {result.max_ground_wind:g} m/s)")


def _fixed(value: float, digits: int) -> str:
    """Return a number with ``digits`` decimals, a rounded zero without its sign."""
    return f"{round(value, digits) + 0.0:.{digits}f}"


def register(app: typer.Typer) -> None:
    """Add the aim command to the application."""
    app.command(name="aim")(aim)
