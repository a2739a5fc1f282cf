"""The figures of a waiver application (`rtraj hazard`, issue 24): per body, the maximum
possible range and the FAA separation distance, and the range's limits checked.

`hazard(config, model, ...)` flies, at the configuration's air and solver settings:

1. the nominal flight: the configured setting in the configured wind, recovery as
   configured; its apogees are the maximum expected altitudes (the separation distance
   is a quarter of each body's, 14 CFR 101.25(g) as issue 24 states it; the highest is
   checked against ``[range]``'s ceiling), its rail-exit speed against
   ``[range] min_rail_exit_speed_m_s``;
2. the no-recovery configuration (`hazard_search.ballistic_config`) at the configured
   setting in calm air: the ballistic nominal range each maximum is compared with;
3. the searches of the no-recovery flight at the configured azimuth: over the rail
   inclination in calm air (`hazard_search.RangeSearch`), and, for each body, over the
   inclination and the direction of the configured wind, turned as a whole
   (`hazard_search.WorstWind`): the wind behind the flight, in the direction that carries
   the body farthest.

The ground wind (the strongest up to 10 m, as `rtraj aim` takes it) is checked against
``[range] max_ground_wind_m_s``. Exceeded limits are findings, not errors.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from rtraj_cli import __version__
from rtraj_cli.analysis.aim_flights import (
    ANEMOMETER_HEIGHT,
    AimFlights,
    RailSetting,
    body_entry,
    ground_wind,
)
from rtraj_cli.analysis.hazard_search import (
    Found,
    RangeSearch,
    WorstWind,
    ballistic_config,
    max_search_inclination,
    turned,
)
from rtraj_cli.io.model_inputs import load_model
from rtraj_cli.physics.weather import CALM, wind_at
from rtraj_cli.vehicle.config import Config
from rtraj_cli.vehicle.model import FlightModel
from rtraj_cli.vehicle.weather import CALM_WIND, blowing_from, east_north

SEPARATION_SHARE = 0.25  # the separation distance: a quarter of the maximum expected altitude


@dataclass(frozen=True)
class Finding:
    """One limit of the range checked: the figure, the limit and whether it is exceeded."""

    check: str  # "ceiling", "rail_exit_speed", "ground_wind"
    value: float  # the figure [unit]
    limit: float | None  # None: no limit given
    unit: str
    exceeded: bool
    text: str  # one line, as printed

    @property
    def status(self) -> str:
        if self.limit is None:
            return "no ceiling given" if self.check == "ceiling" else "no limit given"
        return "exceeded" if self.exceeded else "ok"

    def as_dict(self) -> dict:
        return {"check": self.check, "value": self.value, "limit": self.limit, "unit": self.unit,
                "status": self.status, "exceeded": self.exceeded, "text": self.text}  # fmt: skip


def check_ceiling(apogee: float, ceiling: float | None, key: str) -> Finding:
    """Return the ceiling's finding: exceeded when the apogee [m above the site] is over it.

    ceiling : [m] above the site; key : where it came from, as the message names it.
    """
    if ceiling is None:
        return Finding("ceiling", apogee, None, "m", False,
                       f"apogee {apogee:.1f} m above the site: no ceiling given ([range] ceiling_agl_m or ceiling_msl_m)")  # fmt: skip
    exceeded = apogee > ceiling
    words = "over" if exceeded else "within"
    return Finding("ceiling", apogee, ceiling, "m", exceeded,
                   f"apogee {apogee:.1f} m above the site is {words} the ceiling of {ceiling:.1f} m above the site "
                   f"({key})")  # fmt: skip


def check_rail_exit(speed: float, least: float) -> Finding:
    """Return the rail-exit speed's finding: exceeded when the speed [m/s] is below the least."""
    exceeded = speed < least
    words = "below" if exceeded else "at or above"
    return Finding("rail_exit_speed", speed, least, "m/s", exceeded,
                   f"rail-exit speed {speed:.2f} m/s is {words} range.min_rail_exit_speed_m_s = {least:g} m/s")  # fmt: skip


def check_ground_wind(speed: float, limit: float) -> Finding:
    """Return the ground wind's finding: exceeded when the wind [m/s] is over the limit."""
    exceeded = speed > limit
    words = "over" if exceeded else "within"
    return Finding("ground_wind", speed, limit, "m/s", exceeded,
                   f"ground wind (up to 10 m above the site) {speed:.2f} m/s is {words} "
                   f"range.max_ground_wind_m_s = {limit:g} m/s")  # fmt: skip


@dataclass(frozen=True)
class BodyHazard:
    """One body's figures."""

    body: int  # 0 the vehicle, K spent stage K
    nominal_apogee: float | None  # [m] above the site, the nominal flight's (None: not flown)
    ballistic_range: float | None  # [m] no recovery, the configured setting, calm air
    calm: Found
    wind: Found
    wind_turn_deg: float | None = None  # [deg] the configured wind's turn, counter-clockwise; None: calm
    ground_wind: tuple[float, float] | None = None  # [m/s] (x, y) the turned wind at 10 m above the site

    @property
    def separation_distance(self) -> float | None:
        """Return the FAA minimum separation distance [m]: a quarter of the maximum expected altitude."""
        return None if self.nominal_apogee is None else SEPARATION_SHARE * self.nominal_apogee

    def as_dict(self, x_heading_deg: float, azimuth_deg: float) -> dict:
        return {
            "body": self.body, "name": "vehicle" if self.body == 0 else f"stage{self.body}",
            "nominal_apogee_m": self.nominal_apogee, "separation_distance_m": self.separation_distance,
            "ballistic_range_m": self.ballistic_range,
            "max_range_calm": _found_dict(self.calm, x_heading_deg, azimuth_deg),
            "max_range_wind": _found_dict(self.wind, x_heading_deg, azimuth_deg),
            "wind_turn_deg": self.wind_turn_deg,
            "turned_ground_wind_from_deg": None if self.ground_wind is None else blowing_from(
                *east_north(*self.ground_wind, math.radians(x_heading_deg))),
        }  # fmt: skip


def _found_dict(found: Found, x_heading_deg: float, azimuth_deg: float) -> dict:
    impact = found.impact
    if impact is None:
        return {"range_m": None, "inclination_deg": None, "elevation_deg": None, "rail_azimuth_deg": azimuth_deg,
                "rail_heading_deg": RailSetting(0.0, azimuth_deg).heading_deg(x_heading_deg), "landing_x_m": None,
                "landing_y_m": None, "apogee_m": None, "impact_speed_m_s": None, "impact_time_s": None,
                "on_search_limit": False}  # fmt: skip
    setting = RailSetting(found.inclination_deg, azimuth_deg)
    return {"range_m": impact.range_m, "inclination_deg": setting.inclination_deg,
            "elevation_deg": setting.elevation_deg, "rail_azimuth_deg": azimuth_deg,
            "rail_heading_deg": setting.heading_deg(x_heading_deg), "landing_x_m": impact.x_m,
            "landing_y_m": impact.y_m, "apogee_m": impact.apogee_m, "impact_speed_m_s": impact.speed_m_s,
            "impact_time_s": impact.time_s, "on_search_limit": found.on_limit}  # fmt: skip


@dataclass(frozen=True)
class HazardResult:
    """What `rtraj hazard` finds."""

    configured: RailSetting
    x_heading_deg: float
    search_limit_deg: float  # [deg] the largest inclination searched
    bodies: tuple[BodyHazard, ...]
    findings: tuple[Finding, ...]
    calm_wind: bool  # the configured wind is calm: the wind's figures are the calm ones
    flights: int
    notes: tuple[str, ...] = field(default=())

    def warnings(self) -> list[str]:
        """Return one line per exceeded limit."""
        return [f"limit exceeded: {finding.text}" for finding in self.findings if finding.exceeded]

    def as_dict(self) -> dict:
        """Return the result as `rtraj hazard --json` prints it and hazard.json holds it."""
        heading, azimuth = self.x_heading_deg, self.configured.azimuth_deg
        return {
            "kind": "rtraj hazard", "version": __version__,
            "configured": self.configured.as_dict(heading), "x_heading_deg": heading,
            "search_limit_deg": self.search_limit_deg, "calm_wind": self.calm_wind,
            "bodies": [body.as_dict(heading, azimuth) for body in self.bodies],
            "findings": [finding.as_dict() for finding in self.findings],
            "exceeded": [finding.check for finding in self.findings if finding.exceeded],
            "flights": self.flights, "notes": list(self.notes), "warnings": self.warnings(),
        }  # fmt: skip


def hazard(config: Config, model: FlightModel, solver: str = "compiled", bodies: list[int] | None = None,
           source: str = "configuration") -> HazardResult:  # fmt: skip
    """Return the hazard figures of the bodies (None: every body the nominal flight flies).

    Raises InputError for a configuration that cannot be made ballistic, FlightError for a
    nominal flight that fails.
    """
    init, limits, site = config.initial_conditions, config.range, config.launch_site
    configured = RailSetting(init.rail_inclination_deg, init.rail_azimuth_deg)
    nominal_flights = AimFlights(model, solver, 0, init.mass_center_height_m, init.rail_offset_m)
    nominal = nominal_flights.results(configured).summary
    count = 1 + len(nominal.get("bodies") or [])
    bodies = list(range(count)) if bodies is None else list(bodies)
    ballistic = load_model(ballistic_config(config, source))
    flights = AimFlights(ballistic, solver, 0, init.mass_center_height_m, init.rail_offset_m)
    limit = max_search_inclination(init.mass_center_height_m, init.rail_offset_m)
    calm = RangeSearch(flights, configured.azimuth_deg, CALM_WIND, limit)
    ballistic_impacts = calm.impacts(min(configured.inclination_deg, limit)) or ()
    apogees = [_apogee(nominal, body) for body in range(count)]
    wind, searches, found = model.weather.wind, [calm], []
    for body in bodies:
        best_calm, turn, ground = calm.best(body), None, None
        best_wind = best_calm
        if wind.kind != CALM and best_calm.impact is not None:
            searches.append(WorstWind(flights, configured.azimuth_deg, wind, limit, body))
            best_wind, turn = searches[-1].best(best_calm.inclination_deg)
            ground = None if turn is None else wind_at(turned(wind, turn), ANEMOMETER_HEIGHT)
        impact = ballistic_impacts[body] if body < len(ballistic_impacts) else None
        found.append(BodyHazard(body, apogees[body] if body < count else None,
                                None if impact is None else impact.range_m, best_calm, best_wind, turn, ground))  # fmt: skip
    ceiling_key = ("range.ceiling_agl_m" if limits.ceiling_msl_m is None else
                   f"range.ceiling_msl_m = {limits.ceiling_msl_m:g} m above sea level")  # fmt: skip
    levels = model.weather.wind.table[:, 0] if len(model.weather.wind.table) else ()
    findings = (
        check_ceiling(max(a for a in apogees if a is not None), limits.ceiling_above_site(site.elevation_m), ceiling_key),
        check_rail_exit(float(nominal["rail_exit_speed_m_s"]), limits.min_rail_exit_speed_m_s),
        check_ground_wind(ground_wind(model.weather.wind, levels), limits.max_ground_wind_m_s),
    )  # fmt: skip
    notes = _notes(limit, searches, found)
    return HazardResult(configured, math.degrees(model.site.x_heading), limit, tuple(found), findings,
                        wind.kind == CALM, nominal_flights.count + flights.count, notes)  # fmt: skip


def _apogee(summary: dict, body: int) -> float | None:
    if body == 0:
        return float(summary["apogee_m"])
    entry = body_entry(summary, body)
    return float(entry["apogee_m"]) if entry is not None and entry.get("flown") else None


def _notes(limit: float, searches: list, found: list[BodyHazard]) -> tuple[str, ...]:
    """Return what the reader of the figures should know about the search, one line each."""
    notes = []
    if limit < 90.0:
        notes.append(f"the search stops at an inclination of {limit:.2f} deg: beyond it the rail's start is below "
                     "the ground (seed eq. 2.3.11, mass_center_height_m and rail_offset_m)")  # fmt: skip
    failures = [failure for search in searches for failure in search.failures]
    if failures:
        notes.append(f"{len(failures)} setting(s) of the search could not be flown and were left out; the first: "
                     f"{failures[0]}")  # fmt: skip
    for body in found:
        if body.calm.impact is None:
            notes.append(f"{_name(body.body)} has no impact of its own at any setting searched")
    return tuple(notes)


def _name(body: int) -> str:
    return "the vehicle" if body == 0 else f"spent stage {body}"

