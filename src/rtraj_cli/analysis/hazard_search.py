"""The maximum possible range of `rtraj hazard`: the no-recovery flight at the worst rail inclination.

Three pieces, each used once by `rtraj_cli.analysis.hazard`:

- `ballistic_config`: the validated configuration with every canopy removed (an empty
  ``[recovery]`` and no ``stageK.recovery``): the flight plan then flies "ballistic
  descent" to the ground for every body;
- `WorstWind`: the configured wind turned as a whole (`turned`) to the direction, and the
  rail to the inclination, that carry a body farthest: the wind "behind" the flight, for a
  profile whose direction changes with height too (docs/range-safety.md, "rtraj hazard");
- `RangeSearch`: a coarse scan of the rail inclination from 0 to the search's limit, then a
  bounded scalar refinement (scipy's `minimize_scalar`, method "bounded") about each
  body's best scan point. One flight gives every body's impact, so the bodies share the
  flights (a cache by inclination); every figure reported is that of a flight flown.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rtraj_cli.analysis.aim_flights import AimFlights, RailSetting, body_entry
from rtraj_cli.errors import FlightError
from rtraj_cli.physics.weather import POWER_LAW, PROFILE, WindParameters
from rtraj_cli.vehicle.config import Config
from rtraj_cli.vehicle.config_files import config_to_dict, stage_tables, validate_config

SCAN_STEP_DEG = 7.5  # [deg] the coarse scan's spacing: 13 flights over 0..90
REFINE_TOLERANCE_DEG = 0.01  # [deg] the refinement's xatol
REFINE_FLIGHTS = 16  # at most, per body and wind
TURNS = 8  # the directions of the wind's scan, 45 deg apart
TURN_BRACKET_DEG = 15.0  # [deg] each direction's inclination searched this far about the calm one's
TURN_INCLINATION_FLIGHTS = 10  # at most, per direction
WORST_FLIGHTS = 40  # at most, in the final 2-D refinement (Nelder-Mead)


def ballistic_config(config: Config, source: str = "configuration") -> Config:
    """Return the configuration with no canopy on any body (an empty [recovery], no stageK.recovery)."""
    raw = config_to_dict(config)
    raw["recovery"] = {}
    for table in stage_tables(raw):
        table.pop("recovery", None)
    initial = raw["initial_conditions"]
    for key in ("rail_heading_deg", "rail_elevation_deg"):  # the seed's keys are there: no second form
        initial.pop(key, None)
    return validate_config(raw, source)


def max_search_inclination(mass_center_height: float, rail_offset: float) -> float:
    """Return the largest inclination [deg] at which the rail's start stays on or above the ground.

    Seed eq. 2.3.11: the mass centre starts at z0 = Lcm cos(delphi) - delr sin(delphi),
    which is negative beyond atan(Lcm / delr); 90 without an offset.
    """
    return min(90.0, math.degrees(math.atan2(mass_center_height, rail_offset)))


def turned(wind: WindParameters, degrees: float) -> WindParameters:
    """Return the wind turned as a whole by ``degrees`` [deg, counter-clockwise in the frame]:
    every level by the same angle, so that its speeds and its shear are kept; a calm wind as it is."""
    cos, sin = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    if wind.kind == PROFILE:
        table = np.array(wind.table, dtype=float)
        x, y = table[:, 1].copy(), table[:, 2].copy()
        table[:, 1], table[:, 2] = cos * x - sin * y, sin * x + cos * y
        return wind._replace(table=table)
    if wind.kind == POWER_LAW:
        x, y = wind.reference_x, wind.reference_y
        return wind._replace(reference_x=cos * x - sin * y, reference_y=sin * x + cos * y)
    return wind


@dataclass(frozen=True)
class Impact:
    """Where and how one body comes down in one flight."""

    range_m: float  # [m] horizontal distance from the pad
    x_m: float  # [m] in the frame
    y_m: float
    apogee_m: float  # [m] above the site
    speed_m_s: float | None  # [m/s] at impact
    time_s: float  # [s] from launch


def impact_of(results, body: int) -> Impact | None:
    """Return a body's impact in a flight's results, None if it has none (a spent stage that
    did not separate: the stack came down first, carrying it)."""
    summary = results.summary
    if body:
        entry = body_entry(summary, body)
        if entry is None or not entry.get("flown") or entry.get("impact_x_m") is None:
            return None
        return Impact(float(entry["impact_range_m"]), float(entry["impact_x_m"]), float(entry["impact_y_m"]),
                      float(entry["apogee_m"]), entry.get("impact_speed_m_s"), float(entry["impact_time_s"]))  # fmt: skip
    events = results.events
    rows = [i for i, owner in enumerate(events.get("body", [0] * len(events["seq"]))) if int(owner) == 0]
    last = max(rows, key=lambda i: events["t"][i]) if rows else None
    speed = None if last is None else float(events["v"][last])
    return Impact(float(summary["landing_range_m"]), float(summary["landing_x_m"]), float(summary["landing_y_m"]),
                  float(summary["apogee_m"]), speed, float(summary["flight_time_s"]))  # fmt: skip


@dataclass(frozen=True)
class Found:
    """A body's largest range in one wind, at the inclination where it was found."""

    impact: Impact | None  # None: no setting searched gave the body an impact
    inclination_deg: float | None
    on_limit: bool  # the largest range is at an end of the search (0 or its limit)


class RangeSearch:
    """Searches the rail inclination for each body's largest range, at one azimuth, in one wind.

    flights : the no-recovery configuration's flights; wind : None for the configured one.
    """

    def __init__(self, flights: AimFlights, azimuth_deg: float, wind: WindParameters | None, limit_deg: float):
        self.flights, self.azimuth_deg, self.wind, self.limit_deg = flights, azimuth_deg, wind, limit_deg
        self.flown: dict[float, tuple | None] = {}  # inclination -> (Impact | None per body), None: failed
        self.failures: list[str] = []

    def impacts(self, inclination: float) -> tuple | None:
        """Return the flight's impacts at an inclination [deg], body by body (flown once)."""
        inclination = float(min(max(inclination, 0.0), self.limit_deg))
        if inclination not in self.flown:
            try:
                results = self.flights.results(RailSetting(inclination, self.azimuth_deg), self.wind)
            except FlightError as error:  # a setting that cannot be flown is no candidate
                self.failures.append(f"inclination {inclination:.3f} deg: {error}")
                self.flown[inclination] = None
            else:
                bodies = 1 + len(results.summary.get("bodies") or [])
                self.flown[inclination] = tuple(impact_of(results, body) for body in range(bodies))
        return self.flown[inclination]

    def range_of(self, inclination: float, body: int) -> float | None:
        impacts = self.impacts(inclination)
        impact = impacts[body] if impacts is not None and body < len(impacts) else None
        return None if impact is None else impact.range_m

    def scan(self) -> np.ndarray:
        """Fly the coarse scan; return its inclinations [deg]."""
        count = max(2, math.ceil(self.limit_deg / SCAN_STEP_DEG) + 1)
        grid = np.linspace(0.0, self.limit_deg, count)
        for inclination in grid:
            self.impacts(float(inclination))
        return grid

    def best(self, body: int) -> Found:
        """Return a body's largest range over the scan and a refinement about its best point."""
        from scipy.optimize import minimize_scalar

        grid = self.scan()
        ranges = [self.range_of(float(i), body) for i in grid]
        if all(r is None for r in ranges):
            return Found(None, None, False)
        k = max((j for j, r in enumerate(ranges) if r is not None), key=lambda j: ranges[j])
        low, high = float(grid[max(k - 1, 0)]), float(grid[min(k + 1, len(grid) - 1)])
        if high > low:

            def negative(inclination: float) -> float:
                found = self.range_of(inclination, body)
                return math.inf if found is None else -found

            minimize_scalar(negative, bounds=(low, high), method="bounded",
                            options={"xatol": REFINE_TOLERANCE_DEG, "maxiter": REFINE_FLIGHTS})  # fmt: skip
        # the best flight flown (the scan's points included: the refinement never flies its bounds)
        candidates = [(r, i) for i in self.flown if (r := self.range_of(i, body)) is not None]
        _, inclination = max(candidates)
        impact = self.impacts(inclination)[body]
        on_limit = inclination <= 0.0 or inclination >= self.limit_deg
        return Found(impact, inclination, on_limit)


class WorstWind:
    """Searches the wind's turn and the rail's inclination together for a body's largest range.

    The turn [deg, counter-clockwise] is applied to the whole configured profile
    (`turned`). A scan of TURNS directions, each with a bounded search of the inclination
    about the calm search's (the best inclination moves with the wind), then a Nelder-Mead
    refinement of both from the best point. A setting whose flight fails, or gives the body
    no impact, is no candidate.
    """

    def __init__(self, flights: AimFlights, azimuth_deg: float, wind: WindParameters, limit_deg: float, body: int):
        self.flights, self.azimuth_deg, self.wind, self.limit_deg, self.body = flights, azimuth_deg, wind, limit_deg, body
        self.flown: dict[tuple[float, float], Impact | None] = {}
        self.failures: list[str] = []

    def impact(self, inclination: float, turn: float) -> Impact | None:
        """Return the body's impact at an inclination [deg] in the wind turned by ``turn`` [deg]."""
        key = (float(min(max(inclination, 0.0), self.limit_deg)), float(turn) % 360.0)
        if key not in self.flown:
            try:
                results = self.flights.results(RailSetting(key[0], self.azimuth_deg), turned(self.wind, key[1]))
            except FlightError as error:
                self.failures.append(f"inclination {key[0]:.3f} deg, wind turned by {key[1]:.1f} deg: {error}")
                self.flown[key] = None
            else:
                self.flown[key] = impact_of(results, self.body)
        return self.flown[key]

    def _negative(self, inclination: float, turn: float) -> float:
        impact = self.impact(inclination, turn)
        return math.inf if impact is None else -impact.range_m

    def best(self, calm_inclination: float) -> tuple[Found, float | None]:
        """Return the largest range found and the wind's turn [deg] where it is (None: no impact)."""
        from scipy.optimize import minimize, minimize_scalar

        low = max(0.0, calm_inclination - TURN_BRACKET_DEG)
        high = min(self.limit_deg, calm_inclination + TURN_BRACKET_DEG)
        for turn in np.arange(TURNS) * (360.0 / TURNS):
            self.impact(calm_inclination, turn)
            if high > low:
                minimize_scalar(lambda i, turn=turn: self._negative(i, turn), bounds=(low, high), method="bounded",
                                options={"xatol": 0.1, "maxiter": TURN_INCLINATION_FLIGHTS})  # fmt: skip
        start = self._best_key()
        if start is None:
            return Found(None, None, False), None
        step = min(3.0, self.limit_deg / 2.0)
        simplex = [start, (start[0] + step if start[0] + step <= self.limit_deg else start[0] - step, start[1]),
                   (start[0], start[1] + 360.0 / TURNS / 3.0)]  # fmt: skip
        minimize(lambda p: self._negative(p[0], p[1]), np.array(start), method="Nelder-Mead",
                 options={"initial_simplex": np.array(simplex), "xatol": REFINE_TOLERANCE_DEG, "fatol": 0.01,
                          "maxfev": WORST_FLIGHTS})  # fmt: skip
        inclination, turn = self._best_key()
        on_limit = inclination <= 0.0 or inclination >= self.limit_deg
        return Found(self.flown[(inclination, turn)], inclination, on_limit), (turn + 180.0) % 360.0 - 180.0

    def _best_key(self) -> tuple[float, float] | None:
        candidates = [(impact.range_m, key) for key, impact in self.flown.items() if impact is not None]
        return max(candidates)[1] if candidates else None
