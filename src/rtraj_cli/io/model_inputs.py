"""The configuration's files read into the objects the model is built from: the edge.

`read_inputs` reads every curve file of the stages and the [wind] file (each file once per
process and content, `io.file_cache.read_once`) into `vehicle.inputs.ModelInputs`;
`load_model` builds the flight model from a configuration and what its files hold. The
model itself (`vehicle.model.build_model`) reads no file.
"""

from __future__ import annotations

from rtraj_cli.errors import InputError
from rtraj_cli.io import terrain as terrain_files
from rtraj_cli.io import weather_files
from rtraj_cli.io.aero_files import read_aero_curve
from rtraj_cli.io.curve_files import read_drag_curve, read_thrust_curve
from rtraj_cli.io.file_cache import read_once
from rtraj_cli.physics.terrain import Terrain
from rtraj_cli.vehicle.config import Config
from rtraj_cli.vehicle.geography import SiteFrame
from rtraj_cli.vehicle.inputs import ModelInputs, StageInputs
from rtraj_cli.vehicle.model import FlightModel, build_model
from rtraj_cli.vehicle.sections import Stage, parse_utc
from rtraj_cli.vehicle.weather_profile import WeatherProfile

STAGE_CURVES = ("thrust", "drag", "spent_drag", "drag_power_on", "aero")
"""The curves of a stage (`StageInputs`' fields), each read from one of its keys' files."""


def read_stage(stage: Stage, given: dict | None = None) -> StageInputs:
    """Return what a stage's curve files hold, unscaled; a curve in ``given`` (by its
    STAGE_CURVES name, an object) is taken as it is and its file not read."""
    given = given or {}
    aero = stage.aerodynamics
    readers = {
        "thrust": lambda: read_once(read_thrust_curve, stage.thrust_curve, stage.motor),
        "drag": lambda: read_once(read_drag_curve, stage.drag_curve),
        "spent_drag": lambda: read_once(read_drag_curve, stage.spent_drag_curve) if stage.spent_drag_curve else None,
        "drag_power_on": lambda: (read_once(read_drag_curve, stage.drag_curve_power_on)
                                  if stage.drag_curve_power_on else None),
        "aero": lambda: read_once(read_aero_curve, aero.aero_curve) if aero is not None and aero.aero_curve else None,
    }
    return StageInputs(**{name: given[name] if name in given else read() for name, read in readers.items()})


def read_weather(config: Config, source: str = "configuration") -> WeatherProfile | None:
    """Return the weather profile of the [wind] table's file, or None for a model without one."""
    wind, site = config.wind, config.launch_site
    if wind.model == "table":
        return read_once(weather_files.read_wind_table, wind.file, site.elevation_m)
    if wind.model == "sounding":
        return read_once(weather_files.read_sounding, wind.file)
    if wind.model == "reanalysis":
        if site.longitude_deg is None:
            raise InputError(f"{source}: [wind] model 'reanalysis' needs launch_site.longitude_deg to find the site in {wind.file}")
        return read_once(weather_files.read_reanalysis, wind.file, parse_utc(wind.time), site.latitude_deg,
                         site.longitude_deg, wind.member)  # fmt: skip
    return None


def read_terrain(config: Config) -> Terrain | None:
    """Return the ground of the [launch_site] terrain file in the flight's frame, or None."""
    site = config.launch_site
    if site.terrain is None:
        return None
    if site.longitude_deg is None:
        raise InputError(f"launch_site.terrain: needs launch_site.longitude_deg to place the site in {site.terrain}")
    frame = SiteFrame(site.latitude_deg, site.longitude_deg, site.elevation_m, site.x_heading_deg)
    return read_once(terrain_files.read_terrain, site.terrain, frame)


def read_inputs(config: Config, given: dict | None = None, weather: WeatherProfile | None = None) -> ModelInputs:
    """Return what a configuration's files hold: each stage's curves and the weather profile.

    given : curves given as objects instead of their files, {"stage1": {"thrust": ...}};
    weather : the profile of a [wind] model read from a file, given instead of its file.
    """
    given = given or {}
    stages = tuple(read_stage(stage, given.get(f"stage{k + 1}")) for k, stage in enumerate(config.stage_tables))
    return ModelInputs(stages, read_weather(config) if weather is None else weather, read_terrain(config))


def load_model(config: Config) -> FlightModel:
    """Return the flight model of a validated configuration, its files read (`read_inputs`)."""
    return build_model(config, read_inputs(config))
