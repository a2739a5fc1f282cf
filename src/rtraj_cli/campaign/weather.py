"""A campaign's weather draws: the [wind] file's members or hours, resolved and read once.

`resolve_weather` settles ``"wind.member"`` and ``"wind.time"`` of [dispersion]
(`rtraj_cli.vehicle.weather_draws`) against the file, when the campaign is prepared: their
candidates, and, for an ensemble whose nominal flight names no member, the first member
drawn as the nominal one. `campaign_profiles` reads the site's profile of every candidate
(time and member) in one go (`io.reanalysis_series`), once per process; both of the
campaign's paths fly each sample in the profile of its drawn candidate: the per-sample path
hands it to the model (`sample_profile`), the batch path sets its wind and air tables from it
(`campaign.batch_weather`).
"""

from __future__ import annotations

import itertools

import numpy as np

from rtraj_cli.errors import InputError
from rtraj_cli.io.reanalysis_series import Key, file_members_and_times, series_profiles
from rtraj_cli.vehicle.config import Config
from rtraj_cli.vehicle.dispersion import Dispersion
from rtraj_cli.vehicle.sections import parse_utc
from rtraj_cli.vehicle.weather_draws import WeatherDraw, iso_time

# with these dispersed, a sample's site (the grid point) is its own: it reads its file itself
SITE_KEYS = ("launch_site.latitude_deg", "launch_site.longitude_deg")


def resolve_weather(config: Config, dispersion: Dispersion, source: str) -> tuple[Config, Dispersion]:
    """Return the configuration (its nominal member set if it names none) and the dispersion
    with its weather draws' candidates, or raise InputError naming the key and the file."""
    draws = dispersion.weather
    if not draws:
        return config, dispersion
    wind = config.wind
    if wind.model != "reanalysis":
        path = next(iter(draws))
        raise InputError(f'{source}: [dispersion] "{path}": draws from the [wind] file of model "reanalysis" '
                         f"(a reanalysis or forecast file); this configuration's wind model is {wind.model!r}")  # fmt: skip
    members, times = file_members_and_times(wind.file)
    resolved = {path: draw.resolve(members, times, str(wind.file)) for path, draw in draws.items()}
    entries = tuple((path, resolved.get(path, d)) for path, d in dispersion.entries)
    drawn = resolved.get("wind.member")
    if drawn is not None and wind.member is None:
        config = config.model_copy(update={"wind": wind.model_copy(update={"member": drawn.choices[0]})})
    return config, Dispersion(entries)


def candidate_keys(dispersion: Dispersion, raw: dict) -> tuple[Key, ...]:
    """Return each candidate (valid time, member) of a campaign, times first then members:
    the drawn ones' product, the nominal's where a key is not drawn."""
    draws = dispersion.weather
    wind = raw["wind"]
    times = [parse_utc(iso_time(t)) for t in draws["wind.time"].choices] if "wind.time" in draws else [
        parse_utc(wind["time"])]  # fmt: skip
    members = list(draws["wind.member"].choices) if "wind.member" in draws else [wind.get("member")]
    return tuple(itertools.product(times, members))


def campaign_profiles(dispersion: Dispersion, raw: dict) -> dict[Key, object]:
    """Return the site's WeatherProfile of each candidate, read once per process."""
    site = raw["launch_site"]
    digest = "+".join(draw.digest for draw in dispersion.weather.values())
    nominal = (raw["wind"].get("time"), raw["wind"].get("member"))
    return series_profiles(str(raw["wind"]["file"]), candidate_keys(dispersion, raw), float(site["latitude_deg"]),
                           float(site["longitude_deg"]), f"{digest}|{nominal}")  # fmt: skip


def sample_profile(campaign, config: Config):
    """Return the WeatherProfile of a sample's configuration (its member and hour set) from the
    campaign's candidates, or None for a campaign without weather draws or a sample whose
    site is dispersed (its model reads its file itself)."""
    if not campaign.dispersion.weather or any(path in campaign.dispersion.paths for path in SITE_KEYS):
        return None
    profiles = campaign_profiles(campaign.dispersion, campaign.raw)
    return profiles[(parse_utc(config.wind.time), config.wind.member)]


def candidate_index(dispersion: Dispersion, raw: dict, values: np.ndarray) -> np.ndarray:
    """Return each sample's candidate (its index in `candidate_keys`) from a chunk's draws
    (values: one row per sample, the keys in dispersion.paths order)."""
    draws = dispersion.weather
    paths = dispersion.paths
    index = np.zeros(len(values), dtype=np.int64)
    count = 1
    for path in ("wind.member", "wind.time"):  # the product's inner axis first
        if path in draws:
            choices = np.asarray(draws[path].choices, dtype=float)
            index += count * np.searchsorted(choices, values[:, paths.index(path)])
            count *= len(choices)
    return index


def weather_column(draw: WeatherDraw | None, column: list[float]) -> list:
    """Return a chunk's column of draws as samples.parquet holds it (members, ISO times)."""
    return column if draw is None else [draw.value(v) for v in column]


def weather_inputs(draw: WeatherDraw, nominal, column: list) -> dict:
    """Return dispersion.json's entry of a weather key: its draw, nominal and what was drawn
    (a member's count, or a time's first, last and distinct hours)."""
    drawn = [value for value in column if value is not None]
    entry = {"distribution": draw.describe(), "nominal": nominal}
    if draw.path == "wind.member":
        entry["counts"] = {str(m): drawn.count(m) for m in sorted(set(drawn))}
    else:
        entry.update(first=min(drawn, default=None), last=max(drawn, default=None), distinct=len(set(drawn)))
    return entry

