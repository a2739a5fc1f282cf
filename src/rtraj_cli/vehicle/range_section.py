"""The ``[range]`` table: the launch range's limits and its areas (docs/range-safety.md).

`rtraj aim` applies the rail's and the ground wind's limits, `rtraj hazard` the ceiling and
the rail-exit speed; a campaign and `rtraj run` check the landing points against the
boundary (where everything must land) and the keep-out zones (where nothing may). A table
of its own module, apart from the vehicle's tables in `sections`.
"""

# No `from __future__ import annotations` here: pydantic would evaluate every field's
# annotation from its text again (as in `sections`).

from typing import ClassVar

from pydantic import Field, model_validator

from rtraj_cli.vehicle import units
from rtraj_cli.vehicle.section_base import Section

MAX_GROUND_WIND_M_S = 300.0  # [m/s] the largest wind any [wind] model accepts (sections.MAX_WIND_SPEED_M_S)
MPH = units.MILE / 3600.0  # [m/s] a statute mile per hour
# the ground-wind limit in the codes' own unit too: the NAR and Tripoli codes say 20 mph
GROUND_WIND_UNITS = {**units.SPEED, "mph": lambda value: value * MPH}


class RangeSettings(Section):
    """The range's limits on a launch: the rail's largest tilt, the ground wind's limit, the
    waiver's ceiling, the least rail-exit speed, and the areas where bodies may and may not land."""

    quantities: ClassVar = {"max_ground_wind": GROUND_WIND_UNITS, "ceiling_agl": units.LENGTH,
                            "ceiling_msl": units.LENGTH, "min_rail_exit_speed": units.SPEED}  # fmt: skip

    max_rail_inclination_deg: float = Field(
        20.0, ge=0, le=90,
        description="the largest rail inclination from the vertical [deg] that `rtraj aim` may set "
        "(the NAR and Tripoli codes: 20)",
    )  # fmt: skip
    max_ground_wind_m_s: float = Field(
        9.0, gt=0, le=MAX_GROUND_WIND_M_S,
        description="the ground wind [m/s] above which `rtraj aim` warns of the launch-commit "
        "criterion (the codes' 20 mph is 8.94 m/s)",
    )  # fmt: skip
    min_rail_exit_speed_m_s: float = Field(
        15.0, gt=0, le=1000,
        description="the least rail-exit speed [m/s] that `rtraj hazard` accepts (a common "
        "range rule: 15 m/s, about 50 ft/s)",
    )  # fmt: skip
    ceiling_agl_m: float | None = Field(
        None, gt=0, le=1e7,
        description="the waiver's ceiling [m] above the launch site (or ceiling_msl_m above sea "
        "level; not both); the apogee is checked against it",
    )  # fmt: skip
    ceiling_msl_m: float | None = Field(
        None, gt=0, le=1e7,
        description="the waiver's ceiling [m] above mean sea level (or ceiling_agl_m above the site)",
    )  # fmt: skip
    boundary: str | None = Field(
        None,
        description="a GeoJSON or KML file of the polygon(s) where every body must land "
        "(relative to the configuration); it must contain the pad",
    )  # fmt: skip
    keep_out: list[str] = Field(
        default_factory=list,
        description="GeoJSON or KML files of the polygons where no body may land (a road, a building)",
    )  # fmt: skip

    @model_validator(mode="after")
    def _one_ceiling(self) -> "RangeSettings":
        if self.ceiling_agl_m is not None and self.ceiling_msl_m is not None:
            raise ValueError("range: give one ceiling, ceiling_agl_m (above the site) or ceiling_msl_m "
                             "(above sea level), not both")  # fmt: skip
        return self

    def ceiling_above_site(self, elevation_m: float) -> float | None:
        """Return the ceiling [m] above the site of elevation `elevation_m`, None if none is given."""
        if self.ceiling_msl_m is not None:
            return self.ceiling_msl_m - elevation_m
        return self.ceiling_agl_m
