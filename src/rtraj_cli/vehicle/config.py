"""The TOML configuration: the seed's ``args`` struct as a pydantic schema (seed §1.2).

Every quantity carries its unit in its key (``rail_length_in = 360``); the accepted
unit suffixes of each quantity are listed in ``docs/configuration.md``. Validation
converts every value to SI once, so the resolved configuration holds only SI keys
(plus angles in degrees, converted to radians where the model is built). The tables
are `rtraj_cli.vehicle.sections`.

The stages come in one of two forms: an array of ``[[stages]]`` tables, bottom stage
first (1 to 5 stages), or the seed's ``[stage1]``, ``[stage2]`` and ``[staging]``, which
means the same two-stage flight. Reading files and ``--set`` overrides are in
`rtraj_cli.vehicle.config_files`.

The rail's direction has compass forms besides the seed's angles (``ALTERNATIVE_KEYS``):
``rail_heading_deg`` (the bearing, clockwise from true north) for ``rail_azimuth_deg``
(counter-clockwise from the frame's x axis) and ``rail_elevation_deg`` (from the horizon)
for ``rail_inclination_deg`` (from the vertical). Each is converted here, at validation,
to the seed's key, so that nothing after validation sees it; `Config.warnings` holds what a
valid configuration may still mean otherwise than its author meant (an inclination of 85).
"""

# No `from __future__ import annotations` here: pydantic would evaluate every field's
# annotation from its text again (1 ms of every start).

import math
import re
from typing import Any

from pydantic import ConfigDict, Field, PrivateAttr, model_validator

from rtraj_cli.vehicle.failures import check_failures
from rtraj_cli.vehicle.range_section import RangeSettings
from rtraj_cli.vehicle.sections import (
    DisplaySettings,
    InitialConditions,
    LaunchSite,
    Recovery,
    Section,
    SolverSettings,
    Stage,
    Staging,
    StochasticSettings,
    Wind,
)

MAX_STAGES = 5

# The compass forms of the rail's angles, each the alternative of one seed key:
# table -> {alternative key: the seed key it is converted to}. Give one of each pair.
ALTERNATIVE_KEYS = {
    "initial_conditions": {"rail_heading_deg": "rail_azimuth_deg", "rail_elevation_deg": "rail_inclination_deg"},
}
# Alternative key -> the range it is given in [deg], as the seed key's range.
ALTERNATIVE_RANGES = {"rail_heading_deg": (0.0, 360.0), "rail_elevation_deg": (0.0, 90.0)}
STEEP_INCLINATION_DEG = 45.0
"""An inclination above this [deg] (from the vertical) is warned of: a rail within 45 deg
of the horizon is rare, and an angle from the horizon typed as an inclination (85 for a
rail 5 deg off the vertical) is not."""
DEFAULT_X_HEADING_DEG = 90.0  # LaunchSite.x_heading_deg's default: x east


def _angle(table: dict, key: str) -> float:
    """Return an alternative angle key's value [deg], or raise ValueError naming it."""
    value = table[key]
    low, high = ALTERNATIVE_RANGES[key]
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        shown = str(value).lower() if isinstance(value, bool) else repr(value)
        raise ValueError(f"initial_conditions.{key}: must be a finite number of degrees, got {shown}")
    if not low <= value <= high:
        raise ValueError(f"initial_conditions.{key}: must be in [{low:g}, {high:g}] deg, got {value!r}")
    return float(value)


def rail_seed_angles(data: dict) -> dict:
    """Return the raw configuration with the rail's compass keys converted to the seed's.

    ``rail_heading_deg`` h (clockwise from true north) becomes ``rail_azimuth_deg`` =
    (x_heading - h) mod 360, counter-clockwise from the frame's x axis, whose bearing is
    ``launch_site.x_heading_deg`` (90 when left out: x east); ``rail_elevation_deg`` e
    (from the horizon) becomes ``rail_inclination_deg`` = 90 - e (from the vertical).
    Raises ValueError naming both keys of a pair given together.

    >>> rail_seed_angles({"initial_conditions": {"rail_heading_deg": 90, "rail_elevation_deg": 85}})
    {'initial_conditions': {'rail_azimuth_deg': 0.0, 'rail_inclination_deg': 5.0}}
    """
    table = data.get("initial_conditions")
    if not isinstance(table, dict) or not any(key in table for key in ALTERNATIVE_KEYS["initial_conditions"]):
        return data
    table = dict(table)
    for alternative, seed_key in ALTERNATIVE_KEYS["initial_conditions"].items():
        if alternative not in table:
            continue
        if seed_key in table:
            raise ValueError(
                f"initial_conditions: give {seed_key} or {alternative}, not both (the same angle "
                f"in two conventions; docs/configuration.md, Angles)"
            )
        angle = _angle(table, alternative)
        del table[alternative]
        if alternative == "rail_heading_deg":
            site = data.get("launch_site")
            x_heading = site.get("x_heading_deg", DEFAULT_X_HEADING_DEG) if isinstance(site, dict) else None
            if isinstance(x_heading, bool) or not isinstance(x_heading, int | float) or not math.isfinite(x_heading):
                x_heading = DEFAULT_X_HEADING_DEG  # an invalid one is [launch_site]'s error, reported by it
            table[seed_key] = (x_heading - angle) % 360.0
        else:
            table[seed_key] = 90.0 - angle
    return {**data, "initial_conditions": table}


def _steep_rail_warnings(data: dict) -> tuple[str, ...]:
    """Return the warning for an inclination over STEEP_INCLINATION_DEG given as such."""
    table = data.get("initial_conditions")
    inclination = table.get("rail_inclination_deg") if isinstance(table, dict) else None
    if isinstance(inclination, bool) or not isinstance(inclination, int | float):
        return ()
    if not inclination > STEEP_INCLINATION_DEG:
        return ()
    return (
        f"initial_conditions.rail_inclination_deg = {inclination:g} is from the vertical: the rail "
        f"points {90 - inclination:g} deg above the horizon; give rail_elevation_deg for an angle "
        "from the horizon",
    )


def _dropped_air_warnings(data: dict) -> tuple[str, ...]:
    """Return the warning for a wind switched off (model = "none") whose file gave the air.

    `--set wind.model=none` on a reanalysis (or a sounding flown with its atmosphere) drops
    the file's measured air with its wind: the flight is calm in the US 1976 atmosphere.
    `wind.scale = 0` is the switch that keeps the air without the wind.
    """
    wind = data.get("wind")
    if not isinstance(wind, dict) or wind.get("model") != "none" or not wind.get("file"):
        return ()
    if wind.get("time") is None and wind.get("use_sounding_atmosphere") is not True:
        return ()  # a wind table, or a sounding flown without its air: nothing else is dropped
    return (
        f"wind.model = none drops {wind['file']}'s measured air with its wind: the flight is calm in "
        "the US 1976 standard atmosphere; wind.scale = 0 keeps the file's air without its wind",
    )


class Config(Section):
    """A whole rtraj configuration: the seed's args struct."""

    model_config = ConfigDict(defer_build=False)  # made at import: every command validates one

    title: str = ""
    # A table left out is its defaults, made without validating them (they are valid), so
    # that the tables' own validators are not made (Section's defer_build).
    solver: SolverSettings = Field(default_factory=SolverSettings.model_construct)
    display: DisplaySettings = Field(default_factory=DisplaySettings.model_construct)
    stochastics: StochasticSettings = Field(default_factory=StochasticSettings.model_construct)
    launch_site: LaunchSite
    stages: list[Stage] | None = None  # [[stages]], bottom stage first
    stage1: Stage | None = None  # or the seed's form: [stage1], [stage2], [staging]
    stage2: Stage | None = None
    staging: Staging | None = None
    recovery: Recovery
    initial_conditions: InitialConditions
    wind: Wind = Field(default_factory=Wind.model_construct)
    range: RangeSettings = Field(default_factory=RangeSettings.model_construct)  # rtraj aim's limits
    # `rtraj montecarlo`'s [dispersion] table, validated by rtraj_cli.vehicle.dispersion; a
    # single flight ignores it.
    dispersion: dict[str, Any] = Field(default_factory=dict)
    # failure modes and their probabilities (rtraj_cli.vehicle.failures): a campaign draws
    # them per sample; a single flight flies those of probability 1
    failures: dict[str, Any] = Field(default_factory=dict)
    # what a valid configuration may mean otherwise than meant, one line each (`warnings`)
    _warnings: tuple[str, ...] = PrivateAttr(default=())

    @model_validator(mode="wrap")
    @classmethod
    def _rail_angles(cls, data: Any, handler) -> "Config":
        if not isinstance(data, dict):
            return handler(data)
        # the steep rail is warned of only where the user typed an inclination, not an elevation
        warnings = _steep_rail_warnings(data) + _dropped_air_warnings(data)
        config = handler(rail_seed_angles(data))
        config._warnings = warnings
        return config

    @property
    def warnings(self) -> tuple[str, ...]:
        """Return the warnings of the configuration as given, one line each (rtraj run adds
        them to the flight's warnings, rtraj check prints them)."""
        return self._warnings

    @model_validator(mode="before")
    @classmethod
    def _one_form(cls, data: Any) -> Any:
        if not isinstance(data, dict):
            return data
        seed = [name for name in SEED_STAGE_TABLES if name in data]
        if "stages" in data and seed:
            raise ValueError(
                "give the stages once: an array of [[stages]] tables, or the seed's [stage1], "
                f"[stage2] and [staging]; found [[stages]] and [{seed[0]}]"
            )
        if "stages" not in data:
            missing = [name for name in SEED_STAGE_TABLES if name not in data]
            if missing:
                raise ValueError(
                    f"missing required table [{missing[0]}] (or give the stages as [[stages]] tables)"
                )
        elif not isinstance(data["stages"], list) or not 1 <= len(data["stages"]) <= MAX_STAGES:
            count = len(data["stages"]) if isinstance(data["stages"], list) else "not an array"
            raise ValueError(f"[[stages]]: 1 to {MAX_STAGES} stage tables, got {count}")
        return data

    @model_validator(mode="after")
    def _check_stack(self) -> "Config":
        stages = self.stage_tables
        seed_form = self.stages is None
        for k, stage in enumerate(stages):
            if stage.ignition_delay_s is not None and (seed_form or k == 0):
                where = "the delay is [staging] delay_s" if seed_form else "the first stage ignites at launch"
                raise ValueError(f"{stage_key(k, seed_form, 'ignition_delay_s')}: {where}; leave it out")
            if stage.recovery is not None and k == len(stages) - 1:
                raise ValueError(
                    f"{stage_key(k, seed_form, 'recovery')}: the last stage's recovery is the [recovery] table"
                )
        for k in range(len(stages) - 1):
            below, above = stages[k], stages[k + 1]
            stack_after_burn = below.initial_mass_kg - below.propellant_mass_kg
            if above.initial_mass_kg >= stack_after_burn:
                raise ValueError(
                    f"{stage_key(k + 1, seed_form, 'initial_mass')} ({above.initial_mass_kg:g} kg) must be "
                    f"less than the stack after stage-{k + 1} burnout, "
                    f"{stage_key(k, seed_form, 'initial_mass')} - {stage_key(k, seed_form, 'propellant_mass')} "
                    f"({stack_after_burn:g} kg)"
                )
        check_failures(self.failures, self)
        return self

    @property
    def stage_tables(self) -> tuple[Stage, ...]:
        """Return the stages, bottom first, whichever form the configuration gives them in."""
        if self.stages is not None:
            return tuple(self.stages)
        return (self.stage1, self.stage2)

    @property
    def ignition_delays(self) -> tuple[float, ...]:
        """Return each stage's ignition delay [s] after the burnout below (0 for the first)."""
        if self.stages is None:
            return (0.0, self.staging.delay_s)
        return (0.0, *(stage.ignition_delay_s or 0.0 for stage in self.stages[1:]))


SEED_STAGE_TABLES = ("stage1", "stage2", "staging")
# A stage in a dotted key path (--set, [dispersion]): stageK, K = 1 for the bottom stage,
# in either form; in the [[stages]] form stageK is the K-th [[stages]] table.
STAGE_PATH = re.compile(r"stage([1-9])")


def stage_key(index: int, seed_form: bool, key: str) -> str:
    """Return how the user names a key of stage `index` (0-based) in messages.

    >>> stage_key(1, True, "initial_mass"), stage_key(1, False, "initial_mass")
    ('stage2.initial_mass', '[[stages]] 2 initial_mass')
    """
    return f"stage{index + 1}.{key}" if seed_form else f"[[stages]] {index + 1} {key}"


CURVE_KEYS = ("thrust_curve", "drag_curve", "spent_drag_curve", "drag_curve_power_on", "aero_curve")
FILE_KEYS = {"wind": ("file",), "range": ("boundary", "keep_out"), "launch_site": ("terrain",)}  # other tables' file paths (or lists of them), relative to the configuration
# The tables of a configuration by name; stage1 .. stage5 stand for the stages in either form.
SECTIONS: dict[str, type[Section]] = {
    **{
        name: field.annotation
        for name, field in Config.model_fields.items()
        if isinstance(field.annotation, type) and issubclass(field.annotation, Section)
    },
    **{f"stage{k}": Stage for k in range(1, MAX_STAGES + 1)},
    "staging": Staging,
}
