"""The wind and the measured air of a flight, from its [wind] table, in the frame O.

The configuration's wind (a constant, a power law, a table, a radiosonde sounding or an
ERA5 reanalysis, docs/wind.md) becomes the force law's `WindParameters` (components in the
frame O, against the altitude above the site) and, from a sounding that asks for it or a
reanalysis, its `AtmosphereParameters`. This is the edge where bearings become frame
components and files become profiles: the physics (`rtraj_cli.physics.weather`) sees SI
numbers only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rtraj_cli.errors import InputError
from rtraj_cli.physics.atmosphere import air_properties
from rtraj_cli.physics.weather import CALM, POWER_LAW, PROFILE, AtmosphereParameters, WindParameters
from rtraj_cli.vehicle.sections import Wind
from rtraj_cli.vehicle.weather_profile import WeatherProfile

DEFAULT_REFERENCE_HEIGHT = 10.0  # [m] of a power law: the anemometer height of a weather station
DEFAULT_EXPONENT = 1.0 / 7.0  # [] of a power law: the classic open-terrain value
NO_ROWS = np.zeros((0, 3))  # shared: nothing writes it
CALM_WIND = WindParameters(CALM, NO_ROWS, 1.0, 0.0, 0.0, 0.0)
STANDARD_AIR = AtmosphereParameters(NO_ROWS, 0.0, 1.0)


@dataclass(frozen=True)
class Weather:
    """A flight's wind and air, and what the run says about them."""

    wind: WindParameters
    atmosphere: AtmosphereParameters
    top: float | None  # [m] above the site where a profile's wind ends (held above it); None: none
    source: str  # the file or the model, for messages
    description: str = ""  # one line: what was read


def frame_components(east: float, north: float, x_heading: float) -> tuple[float, float]:
    """Return a horizontal vector's (x, y) in the frame O from its east and north components.

    x_heading : the bearing of the x axis from true north [rad]; y is 90 deg to its left.

    >>> [round(c, 12) for c in frame_components(3.0, 4.0, math.radians(90))]
    [3.0, 4.0]
    """
    return (
        east * math.sin(x_heading) + north * math.cos(x_heading),
        -east * math.cos(x_heading) + north * math.sin(x_heading),
    )


def from_bearing(speed: float, from_deg: float) -> tuple[float, float]:
    """Return the east and north components [m/s] of a wind of `speed` blowing from `from_deg`.

    >>> [round(c, 12) for c in from_bearing(5.0, 270.0)]  # a west wind blows toward the east
    [5.0, 0.0]
    """
    bearing = math.radians(from_deg)
    return -speed * math.sin(bearing), -speed * math.cos(bearing)


def _air_of(profile, radius: float) -> AtmosphereParameters:
    """Return a measured atmosphere from a weather profile's levels (finite: WeatherProfile
    checks them)."""
    table = np.column_stack([profile.altitude, profile.temperature, np.log(profile.pressure)]).astype(float)
    top, temperature, log_pressure = (float(v) for v in table[-1])
    standard = air_properties(top, radius, 0.0)
    return AtmosphereParameters(table, temperature - standard.T, math.exp(log_pressure) / standard.p)


def build_weather(wind: Wind, site_elevation: float, latitude_deg: float, longitude_deg: float | None,
                  x_heading_deg: float, radius: float, source: str = "configuration",
                  profile: WeatherProfile | None = None) -> Weather:  # fmt: skip
    """Return a flight's wind and air from its [wind] table and, for a model read from a file
    (table, sounding, reanalysis), the profile read from it (`io.model_inputs.read_weather`).

    Raises InputError naming the file and what is wrong with what it holds.
    """
    heading = math.radians(x_heading_deg)
    scale = wind.scale
    if wind.model == "none":
        return Weather(CALM_WIND, STANDARD_AIR, None, "calm")
    parameters = wind_parameters(wind, heading, site_elevation, profile)
    if wind.model == "constant":
        what = f"a constant {wind.speed_m_s * scale:g} m/s from {wind.from_deg:g} deg"
        return Weather(parameters, STANDARD_AIR, None, what)
    if wind.model == "power_law":
        height, exponent = parameters.reference_height, parameters.exponent
        what = f"a power law: {wind.speed_m_s * scale:g} m/s at {height:g} m, exponent {exponent:.4g}, from {wind.from_deg:g} deg"
        return Weather(parameters, STANDARD_AIR, None, what)
    if wind.model == "table":
        use_air = False
    elif wind.model == "sounding":
        use_air = bool(wind.use_sounding_atmosphere)
        if use_air and (profile.temperature is None or profile.pressure is None):
            raise InputError(f"{wind.file}: use_sounding_atmosphere: the sounding gives no temperature and pressure to use")
    else:
        use_air = profile.temperature is not None  # a file without t: its wind, the standard air
    air = _air_of(profile, radius) if use_air else STANDARD_AIR
    return Weather(parameters, air, float(parameters.table[-1, 0]), str(wind.file), profile.description)


def wind_parameters(wind: Wind, heading: float, site_elevation: float,
                    profile: WeatherProfile | None = None) -> WindParameters:  # fmt: skip
    """Return the force law's wind of a [wind] table: components in the frame O (x axis at
    bearing ``heading`` [rad]) against the altitude above the site [m].

    The one function a flight's wind comes from, for one flight (`build_weather`) and for
    each sample of a campaign's chunk (campaign/batch.py, the wind's dispersed keys).
    profile : the weather profile read from the file of a table, sounding or reanalysis.
    """
    scale = wind.scale
    if wind.model == "none":
        return CALM_WIND
    if wind.model in ("constant", "power_law"):
        x, y = frame_components(*from_bearing(wind.speed_m_s * scale, wind.from_deg), heading)
        if wind.model == "constant":
            return WindParameters(PROFILE, np.array([[0.0, x, y]]), 1.0, 0.0, 0.0, 0.0)
        height = wind.reference_height_m or DEFAULT_REFERENCE_HEIGHT
        exponent = DEFAULT_EXPONENT if wind.exponent is None else wind.exponent
        return WindParameters(POWER_LAW, NO_ROWS, height, exponent, x, y)
    if profile is None:
        raise ValueError(f"[wind] model {wind.model!r}: the profile read from its file is needed")
    above_site = [float(h) - site_elevation for h in profile.altitude]
    components = [frame_components(e * scale, n * scale, heading) for e, n in zip(profile.wind_east, profile.wind_north)]
    table = np.array([(z, x, y) for z, (x, y) in zip(above_site, components)])
    return WindParameters(PROFILE, table, 1.0, 0.0, 0.0, 0.0)


def east_north(x: float, y: float, x_heading: float) -> tuple[float, float]:
    """Return the east and north components of a horizontal vector given in the frame O.

    >>> [round(c, 12) for c in east_north(*frame_components(3.0, 4.0, 0.7), 0.7)]
    [3.0, 4.0]
    """
    return x * math.sin(x_heading) - y * math.cos(x_heading), x * math.cos(x_heading) + y * math.sin(x_heading)


def blowing_from(east: float, north: float) -> float:
    """Return the meteorological direction [deg, 0..360) a wind of these components blows from.

    >>> blowing_from(*from_bearing(7.0, 225.0))
    225.0
    """
    if east == 0.0 and north == 0.0:
        return 0.0
    return round(math.degrees(math.atan2(-east, -north)), 10) % 360.0


DEFAULT_ALTITUDES = (0.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1000.0, 2000.0, 5000.0, 10000.0)
PROFILE_COLUMNS = (
    ("z_m", "altitude above the site [m]"), ("altitude_msl_m", "above sea level [m]"),
    ("wind_x_m_s", "wx [m/s]"), ("wind_y_m_s", "wy [m/s]"), ("wind_east_m_s", "east [m/s]"),
    ("wind_north_m_s", "north [m/s]"), ("speed_m_s", "speed [m/s]"), ("from_deg", "from [deg]"),
    ("T_K", "T [K]"), ("p_Pa", "p [Pa]"), ("rho_kg_m3", "rho [kg/m^3]"), ("c_m_s", "c [m/s]"),
)  # fmt: skip


def profile_altitudes(weather: Weather) -> list[float]:
    """Return the altitudes above the site a profile is shown at: its levels at and above the
    ground (and the ground), or a fixed ladder for a model without levels."""
    if weather.top is None:
        return list(DEFAULT_ALTITUDES)
    levels = sorted({0.0, *(float(z) for z in weather.wind.table[:, 0] if z >= 0.0)})
    return levels


def _snap(value: float) -> float:
    """Return a wind component with the round-off of a bearing's sine and cosine removed."""
    return 0.0 if abs(value) < 1e-9 else value


def profile_rows(weather: Weather, altitudes, elevation: float, radius: float, temperature_offset: float,
                 x_heading: float) -> list[tuple[float, ...]]:  # fmt: skip
    """Return the wind and the air the flight meets at altitudes above the site, PROFILE_COLUMNS."""
    from rtraj_cli.physics.weather import local_air, wind_at

    rows = []
    for z in altitudes:
        wx, wy = (_snap(c) for c in wind_at(weather.wind, z))
        east, north = (_snap(c) for c in east_north(wx, wy, x_heading))
        air = local_air(weather.atmosphere, elevation + z, radius, temperature_offset)
        rows.append((z, elevation + z, wx, wy, east, north, math.hypot(wx, wy), blowing_from(east, north),
                     air.T, air.p, air.rho, air.c))  # fmt: skip
    return rows


SPREAD_COLUMNS = (
    ("z_m", "altitude above the site [m]"), ("east_mean_m_s", "east mean [m/s]"),
    ("east_min_m_s", "east min"), ("east_max_m_s", "east max"), ("north_mean_m_s", "north mean [m/s]"),
    ("north_min_m_s", "north min"), ("north_max_m_s", "north max"), ("speed_min_m_s", "speed min [m/s]"),
    ("speed_max_m_s", "speed max"),
)  # fmt: skip


def ensemble_spread(weathers: list[Weather], altitudes, elevation: float, radius: float, temperature_offset: float,
                    x_heading: float) -> list[tuple[float, ...]]:  # fmt: skip
    """Return an ensemble's wind at altitudes above the site, SPREAD_COLUMNS: the members'
    mean and extremes of the east and north components, and the extremes of the speed
    (each member's wind as its flight meets it, `profile_rows`)."""
    members = np.array([profile_rows(w, altitudes, elevation, radius, temperature_offset, x_heading)
                        for w in weathers])  # fmt: skip
    east, north, speed = members[:, :, 4], members[:, :, 5], members[:, :, 6]
    return [(float(z), float(east[:, k].mean()), float(east[:, k].min()), float(east[:, k].max()),
             float(north[:, k].mean()), float(north[:, k].min()), float(north[:, k].max()),
             float(speed[:, k].min()), float(speed[:, k].max())) for k, z in enumerate(altitudes)]  # fmt: skip
