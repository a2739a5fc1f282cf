"""The batch path's weather draws: each candidate's wind and air, made once, picked per sample.

A campaign drawing the [wind] file's member or hour (`campaign.weather`) flies each sample
in its candidate's profile. The per-sample path builds the sample's model from that profile;
here each candidate's wind and measured air are made once per process by the flight's own
functions (`vehicle.weather.build_weather`, `vehicle.model.site_numbers`, with the nominal
wind keys and heading), and a chunk's samples take their candidate's tables: wind, air and
the site's temperature offset and ground density. The dispersed wind keys (wind.scale, the
heading) still make each sample's wind from its candidate's profile (`batch_inputs._winds`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rtraj_cli.campaign.weather import campaign_profiles, candidate_index, candidate_keys
from rtraj_cli.flight.chunk import AIR_NUMBERS
from rtraj_cli.vehicle.model import site_numbers
from rtraj_cli.vehicle.weather import build_weather


@dataclass(frozen=True)
class WeatherChoices:
    """Each candidate's profile, wind and air (`campaign.weather.candidate_keys` order)."""

    profiles: tuple  # WeatherProfile of each candidate
    wind_tables: np.ndarray  # (candidates, levels, 3): WindParameters.table, nominal wind keys and heading
    air_tables: np.ndarray  # (candidates, levels, 3): AtmosphereParameters.table
    air_numbers: np.ndarray  # (candidates,) chunk.AIR_NUMBERS: the top's offset and ratio
    temperature_offset: np.ndarray  # (candidates,) [K] site_numbers'
    ground_density: np.ndarray  # (candidates,) [kg/m^3] site_numbers'
    lowest_top: float  # [m] above the site: the lowest wind or air top of any candidate (inf: none)
    unsupported: str | None  # why the batch path cannot fly them, or None


def weather_choices(campaign, config, model) -> WeatherChoices | None:
    """Return the candidates' wind and air of a campaign drawing weather, else None."""
    if not campaign.dispersion.weather:
        return None
    profiles = campaign_profiles(campaign.dispersion, campaign.raw)
    site = config.launch_site
    weathers = []
    for key in candidate_keys(campaign.dispersion, campaign.raw):
        weathers.append(build_weather(config.wind, site.elevation_m, site.latitude_deg, site.longitude_deg,
                                      site.x_heading_deg, model.site.radius, profile=profiles[key]))  # fmt: skip
    shapes = {(np.shape(w.wind.table), np.shape(w.atmosphere.table)) for w in weathers}
    if len(shapes) > 1:
        unsupported = "the [wind] file's drawn profiles, of different numbers of levels (missing values)"
        return WeatherChoices(tuple(profiles.values()), None, None, None, None, None, 0.0, unsupported)
    numbers = [site_numbers(site.latitude_deg, site.elevation_m, site.ground_temperature_K, w.atmosphere)
               for w in weathers]  # fmt: skip
    air_numbers = np.empty(len(weathers), dtype=AIR_NUMBERS)
    air_numbers["top_offset"] = [w.atmosphere.top_offset for w in weathers]
    air_numbers["top_ratio"] = [w.atmosphere.top_ratio for w in weathers]
    tops = [w.top for w in weathers if w.top is not None]
    tops += [float(w.atmosphere.table[-1, 0]) - site.elevation_m for w in weathers if len(w.atmosphere.table)]
    return WeatherChoices(
        profiles=tuple(profiles[key] for key in candidate_keys(campaign.dispersion, campaign.raw)),
        wind_tables=np.array([np.asarray(w.wind.table, dtype=float) for w in weathers]),
        air_tables=np.array([np.asarray(w.atmosphere.table, dtype=float).reshape(-1, 3) for w in weathers]),
        air_numbers=air_numbers,
        temperature_offset=np.array([number[2] for number in numbers]),
        ground_density=np.array([number[3] for number in numbers]),
        lowest_top=min(tops, default=math.inf),
        unsupported=None,
    )


def chunk_candidates(campaign, base, values: np.ndarray) -> np.ndarray | None:
    """Return each of a chunk's samples' candidate (an index), or None without weather draws."""
    if base.weather is None:
        return None
    return candidate_index(campaign.dispersion, campaign.raw, values)


def chunk_air(base, n: int, chosen: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """Return each sample's measured air: its AtmosphereParameters' table (n, levels, 3) and
    its top's numbers (n,) chunk.AIR_NUMBERS; the nominal flight's without weather draws."""
    if chosen is not None:
        return base.weather.air_tables[chosen], base.weather.air_numbers[chosen]
    air = base.plan.inputs.atmosphere
    tables = np.repeat(np.asarray(air.table, dtype=float).reshape(1, -1, 3), n, axis=0)
    numbers = np.empty(n, dtype=AIR_NUMBERS)
    numbers["top_offset"], numbers["top_ratio"] = air.top_offset, air.top_ratio
    return tables, numbers
