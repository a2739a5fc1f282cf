"""The flights `rtraj aim` makes: one model flown at other rail settings and in other winds.

A rail setting is the seed's pair (`RailSetting`): the inclination from the vertical and
the azimuth counter-clockwise from the frame's x axis, in degrees, as the configuration
holds them; its compass form (heading from true north, elevation from the horizon) is
derived. `AimFlights` flies variants of one flight model, each a real flight of either
engine, and returns one body's landing point: the model's rail and wind are replaced
(`dataclasses.replace`, as the campaign's batch path sets a sample's rail), everything
else (the vehicle, the air, the solver settings) is the configuration's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from rtraj_cli.errors import FlightError, InputError
from rtraj_cli.flight.characteristics import FlightResults
from rtraj_cli.flight.simulate import simulate
from rtraj_cli.physics.weather import PROFILE, WindParameters, wind_at
from rtraj_cli.vehicle.model import FlightModel, initial_position, rail_axis
from rtraj_cli.vehicle.weather import CALM_WIND

ANEMOMETER_HEIGHT = 10.0  # [m] the WMO's standard height of a surface wind measurement


@dataclass(frozen=True)
class RailSetting:
    """A rail setting in the seed's convention (initial_conditions' keys)."""

    inclination_deg: float  # [deg] from the vertical (delphi), 0..90
    azimuth_deg: float  # [deg] counter-clockwise from the frame's x axis (deltheta), 0..360

    def tilt(self) -> np.ndarray:
        """Return the horizontal components (x, y) [] of the rail's unit axis: the solver's
        variables, smooth through the vertical, where the azimuth is not."""
        inclination, azimuth = math.radians(self.inclination_deg), math.radians(self.azimuth_deg)
        return np.array([math.sin(inclination) * math.cos(azimuth), math.sin(inclination) * math.sin(azimuth)])

    @classmethod
    def from_tilt(cls, tilt, azimuth_deg: float = 0.0) -> RailSetting:
        """Return the setting of a rail axis' horizontal components []; a vertical rail keeps
        ``azimuth_deg`` [deg] (it has no direction of its own)."""
        size = math.hypot(float(tilt[0]), float(tilt[1]))
        if size == 0.0:
            return cls(0.0, azimuth_deg)
        inclination = math.degrees(math.asin(min(size, 1.0)))
        return cls(inclination, math.degrees(math.atan2(float(tilt[1]), float(tilt[0]))) % 360.0)

    def heading_deg(self, x_heading_deg: float) -> float:
        """Return the rail's compass bearing [deg], clockwise from true north (rail_heading_deg).

        >>> RailSetting(5.0, 10.0).heading_deg(90.0)
        80.0
        """
        return (x_heading_deg - self.azimuth_deg) % 360.0

    @property
    def elevation_deg(self) -> float:
        """Return the rail's angle above the horizon [deg] (rail_elevation_deg)."""
        return 90.0 - self.inclination_deg

    def as_dict(self, x_heading_deg: float) -> dict:
        """Return the setting in both conventions, by the configuration's key names."""
        return {
            "rail_inclination_deg": self.inclination_deg,
            "rail_azimuth_deg": self.azimuth_deg,
            "rail_elevation_deg": self.elevation_deg,
            "rail_heading_deg": self.heading_deg(x_heading_deg),
        }


def uniform_wind(x: float, y: float) -> WindParameters:
    """Return a wind of the same components (x, y) [m/s] in the frame at every altitude."""
    return WindParameters(PROFILE, np.array([[0.0, float(x), float(y)]]), 1.0, 0.0, 0.0, 0.0)


def ground_wind(wind: WindParameters, levels=()) -> float:
    """Return the strongest wind [m/s] from the ground to ANEMOMETER_HEIGHT above it.

    levels : the profile's own altitudes [m above the site], so that a peak between two
    samples is not missed (the profile is linear between its levels).
    """
    heights = {*np.linspace(0.0, ANEMOMETER_HEIGHT, 41), *(z for z in levels if 0.0 <= z <= ANEMOMETER_HEIGHT)}
    return max(math.hypot(*wind_at(wind, float(z))) for z in heights)


class AimFlights:
    """Flies one model at rail settings and in winds; returns a body's landing point [m].

    body : 0 the vehicle (its touchdown), K the spent stage K (its impact), as
    ``rtraj table --body``; solver : "reference" or "compiled".
    """

    def __init__(self, model: FlightModel, solver: str, body: int, mass_center_height: float, rail_offset: float):
        self.model, self.solver, self.body = model, solver, body
        self.mass_center_height, self.rail_offset = mass_center_height, rail_offset
        self.count = 0  # flights flown

    def check_limit(self, max_inclination_deg: float, source: str) -> None:
        """Raise InputError if the rail's start is below the ground at the largest inclination."""
        inclination = math.radians(max_inclination_deg)
        _, _, z0 = initial_position(self.mass_center_height, self.rail_offset, inclination, 0.0)
        if z0 < 0.0:
            raise InputError(
                f"{source}: range.max_rail_inclination_deg = {max_inclination_deg:g} would start the vehicle "
                f"below the ground (mass centre height z0 = {z0:.3g} m at that inclination, seed eq. 2.3.11); "
                "lower it"
            )

    def fly(self, setting: RailSetting, wind: WindParameters | None = None) -> dict:
        """Return the summary of the flight at a rail setting in a wind (None: the configured one)."""
        return self.results(setting, wind).summary

    def results(self, setting: RailSetting, wind: WindParameters | None = None) -> FlightResults:
        """Return the results (summary and events, no trajectory) of the flight at a rail
        setting in a wind (None: the configured one)."""
        inclination, azimuth = math.radians(setting.inclination_deg), math.radians(setting.azimuth_deg)
        weather = self.model.weather
        if wind is not None:
            # the air stays the configuration's (a measured atmosphere included); only the wind changes
            weather = replace(weather, wind=wind, top=None)
        model = replace(
            self.model,
            weather=weather,
            rail_axis=rail_axis(inclination, azimuth),
            initial_position=initial_position(self.mass_center_height, self.rail_offset, inclination, azimuth),
        )
        self.count += 1
        return simulate(model, self.solver, trajectory=False)

    def landing(self, setting: RailSetting, wind: WindParameters | None = None) -> np.ndarray:
        """Return the body's landing point (x, y) [m] in the frame."""
        return landing_point(self.fly(setting, wind), self.body)

    def calm(self, setting: RailSetting) -> dict:
        """Return the summary of the flight at a setting in calm air (the configuration's air)."""
        return self.fly(setting, CALM_WIND)


def body_entry(summary: dict, body: int) -> dict | None:
    """Return summary.json's entry of spent stage `body` (K >= 1), or None if it has none."""
    return next((entry for entry in summary["bodies"] if entry["name"] == f"stage{body}"), None)


def landing_point(summary: dict, body: int) -> np.ndarray:
    """Return a body's landing (the vehicle) or impact (a spent stage) point (x, y) [m]."""
    if body == 0:
        return np.array([summary["landing_x_m"], summary["landing_y_m"]], dtype=float)
    entry = body_entry(summary, body)
    if entry is None or not entry.get("flown") or entry.get("impact_x_m") is None:
        raise FlightError(f"spent stage {body} has no impact point in this flight")
    return np.array([entry["impact_x_m"], entry["impact_y_m"]], dtype=float)


def body_altitudes(summary: dict, body: int) -> tuple[float, float]:
    """Return (the top of the powered flight, the apogee) [m above the site] of a body.

    The vehicle's powered flight ends at the last stage's burnout; a spent stage's at its
    own (it coasts on with the stack until it separates).
    """
    burnouts = summary["burnout_altitude_m"]  # a list in the seed's form, by stage name otherwise
    burnouts = list(burnouts.values()) if isinstance(burnouts, dict) else list(burnouts)
    apogee = float(summary["apogee_m"] if body == 0 else body_entry(summary, body)["apogee_m"])
    burnout = burnouts[-1] if body == 0 else burnouts[body - 1]
    return (apogee if burnout is None else float(burnout)), apogee
