"""The tables of a configuration: one pydantic Section per TOML table (seed §1.2).

Every quantity carries its unit in its key (``rail_length_in = 360``); `Section`
(`rtraj_cli.vehicle.section_base`) converts it to SI once, at validation. The whole
configuration, which holds these tables, is `rtraj_cli.vehicle.config.Config`.
"""

# No `from __future__ import annotations` here: pydantic would evaluate every field's
# annotation from its text again (1 ms of every start).

import math
from typing import ClassVar, Literal

from pydantic import Field, field_validator, model_validator

# re-exported: the sequence ranges are the display settings' too
from rtraj_cli.columns import SEQUENCE_RANGE_HELP, parse_sequence_range  # noqa: F401
from rtraj_cli.limits import MAX_SOLVER_STEPS  # noqa: F401 - re-exported beside the other limits
from rtraj_cli.physics.parachutes import DROGUE_INFLATION_TIME, MAIN_INFLATION_TIME, PARACHUTE_CD
from rtraj_cli.vehicle import units
from rtraj_cli.vehicle.section_base import Section

SOLVER_METHODS = ("LSODA", "RK45", "RK23", "DOP853", "Radau", "BDF")
DRAG_MODELS = ("drag-area-sum", "seed")
NOSE_SHAPES = ("conical", "ogive", "tangent_ogive", "von_karman", "parabolic", "elliptical")
PROPELLANT_BURNS = ("linear", "thrust")
ATTITUDE_MODELS = ("auto", "point_mass")


MIN_TOLERANCE = 1e-13
"""The smallest relative and absolute tolerance of the solver."""


class SolverSettings(Section):
    """Seed switches odereltol, odeabstol, odemaxdt, oderefine and the solver choice."""

    quantities: ClassVar = {"max_step": units.TIME, "max_sequence_time": units.TIME}

    method: Literal[SOLVER_METHODS] = "LSODA"
    # Below 1e-13 a tolerance asks more than double precision gives (scipy raises a
    # relative one below 100 eps with a warning; the compiled engine's step control divides by zero)
    relative_tolerance: float = Field(1e-8, ge=MIN_TOLERANCE, lt=1)
    absolute_tolerance: float = Field(1e-6, ge=MIN_TOLERANCE, lt=1)
    max_step_s: float = Field(math.inf, gt=0, allow_inf_nan=True)  # inf: unlimited
    refine: int = Field(4, ge=1, le=100)
    max_sequence_time_s: float = Field(36000.0, gt=0)
    drag_model: Literal[DRAG_MODELS] = "drag-area-sum"
    # "auto": a stage with an [stages.aerodynamics] table flies with a body axis and its
    # pitch rate; "point_mass": every body points along its air-relative velocity
    attitude: Literal[ATTITUDE_MODELS] = "auto"


class DisplaySettings(Section):
    """Seed switches SampleTable, FullTable, DispTable, tableseqs, Plots, plotseqs, angleu..."""

    sample_table: bool = False
    full_table: bool = False
    table: bool = False
    table_sequences: str = "all"
    plots: bool = False
    plot_sequences: str = "all"
    angle_unit: Literal["deg", "rad"] = "deg"
    solver_stats: bool = False
    runtime: bool = True
    progress: bool = False

    @model_validator(mode="after")
    def _check_ranges(self) -> "DisplaySettings":
        for key in ("table_sequences", "plot_sequences"):
            try:
                parse_sequence_range(getattr(self, key))
            except ValueError as error:
                raise ValueError(f"{key}: {error}") from None
        return self


class StochasticSettings(Section):
    """Seed switches Stochastics and StochasticN and the bounds n and nMax (eq. 2.3.5)."""

    quantities: ClassVar = {"interval": units.TIME}

    enabled: bool = False
    random_bound: bool = False
    bound: float = Field(0.0, gt=-1, lt=1)
    max_bound: float = Field(0.0, gt=-1, lt=1)
    seed: int = Field(0, ge=0)
    # the noise is drawn for the whole flight on this grid: a finer one costs memory, no accuracy
    interval_s: float = Field(0.05, ge=1e-3)


class LaunchSite(Section):
    """Seed launchSiteParams: lat, elev, T0, Ltower; and where the frame O lies on the Earth.

    The frame's x axis points along the bearing ``x_heading_deg`` from true north
    (90 by default: x east, y north, z up); ``longitude_deg`` places the site, for weather
    files and maps.
    """

    quantities: ClassVar = {
        "elevation": units.LENGTH,
        "ground_temperature": units.TEMPERATURE,
        "rail_length": units.LENGTH,
    }

    name: str = ""
    latitude_deg: float = Field(ge=-90, le=90)
    elevation_m: float = Field(gt=-86, lt=6200)
    # -100 degC .. 100 degC: beyond any air at the ground, and above the lower bound the
    # offset air stays above 0 K up to 1000 km from any allowed elevation
    ground_temperature_K: float | None = Field(None, gt=173.15, lt=373.15)
    rail_length_m: float = Field(gt=0)
    longitude_deg: float | None = Field(None, ge=-180, le=180)
    x_heading_deg: float = Field(
        90.0, ge=0, lt=360, description="the bearing of the frame's x axis, clockwise from true north [deg]"
    )
    terrain: str | None = Field(
        None, description="a digital elevation model (SRTM/NASADEM .hgt or NetCDF): each body lands on its "
        "ground, not at the site's level (docs/terrain.md)"
    )


class Recovery(Section):
    """Seed diamp and zm, with the parachute constants of seed §2.5; as real vehicles fly it.

    Each canopy is given by its flattened diameter (the seed's diamp: Ap = pi/8 d^2, with
    ``parachute_cd``) or by its drag area ``cd_area_m2`` (Cd*S, as RocketPy and OpenRocket
    give it), and may open after a deployment lag. The drogue deploys at apogee, the main
    at ``main_deploy_altitude_m``: with a drogue and a main the seed's descent; a drogue
    alone comes down under it; a main alone deploys at apogee, or at its altitude after a
    ballistic fall when one is given; an empty [recovery] table is a ballistic descent.
    """

    quantities: ClassVar = {
        "drogue_diameter": units.LENGTH,
        "main_diameter": units.LENGTH,
        "drogue_cd_area": units.AREA,
        "main_cd_area": units.AREA,
        "main_deploy_altitude": units.LENGTH,
        "drogue_inflation_time": units.TIME,
        "main_inflation_time": units.TIME,
        "drogue_lag": units.TIME,
        "main_lag": units.TIME,
    }

    drogue_diameter_m: float | None = Field(None, ge=0)
    drogue_cd_area_m2: float | None = Field(None, ge=0)
    main_diameter_m: float | None = Field(None, ge=0)
    main_cd_area_m2: float | None = Field(None, ge=0)
    main_deploy_altitude_m: float | None = Field(None, ge=0)
    parachute_cd: float = Field(PARACHUTE_CD, gt=0)
    drogue_inflation_time_s: float = Field(DROGUE_INFLATION_TIME, gt=0)
    main_inflation_time_s: float = Field(MAIN_INFLATION_TIME, gt=0)
    drogue_lag_s: float = Field(0.0, ge=0)
    main_lag_s: float = Field(0.0, ge=0)

    @model_validator(mode="after")
    def _check_canopies(self) -> "Recovery":
        for canopy in ("drogue", "main"):
            if getattr(self, f"{canopy}_diameter_m") is not None and getattr(self, f"{canopy}_cd_area_m2") is not None:
                raise ValueError(f"give the {canopy} by {canopy}_diameter or by {canopy}_cd_area, not both")
        if self.has("main") and self.has("drogue") and self.main_deploy_altitude_m is None:
            raise ValueError("a main with a drogue deploys at main_deploy_altitude: give main_deploy_altitude_m")
        if not self.has("main") and self.main_deploy_altitude_m is not None and self.main_deploy_altitude_m > 0:
            raise ValueError("main_deploy_altitude is given but there is no main: give main_diameter or main_cd_area")
        return self

    def has(self, canopy: str) -> bool:
        """Return whether the canopy ("drogue" or "main") is given."""
        return getattr(self, f"{canopy}_diameter_m") is not None or getattr(self, f"{canopy}_cd_area_m2") is not None


WIND_MODELS = ("none", "constant", "power_law", "table", "sounding", "reanalysis")
# Bounds of a wind that can be: above the strongest winds measured (jet streams of some
# 120 m/s, a surface gust of 113 m/s) with room for what-ifs; a wind of 5 m/s x 1e300
# overflowed the state into NaN (issue 23, item 11).
MAX_WIND_SPEED_M_S = 300.0
MAX_WIND_SCALE = 10.0
# the keys each wind model uses, besides model and scale; the others must be left out
WIND_KEYS = {
    "none": (),
    "constant": ("speed_m_s", "from_deg"),
    "power_law": ("speed_m_s", "from_deg", "reference_height_m", "exponent"),
    "table": ("file",),
    "sounding": ("file", "use_sounding_atmosphere"),
    "reanalysis": ("file", "time", "member"),
}


class Wind(Section):
    """The wind (and, from a sounding or a reanalysis, the air): docs/wind.md.

    ``from_deg`` is meteorological: the bearing the wind blows from, clockwise from true
    north. ``scale`` multiplies every wind speed (a dispersion of a profile's strength).
    """

    quantities: ClassVar = {"speed": units.SPEED, "reference_height": units.LENGTH}

    model: Literal[WIND_MODELS] = "none"
    speed_m_s: float | None = Field(None, ge=0, le=MAX_WIND_SPEED_M_S)
    from_deg: float | None = Field(  # any angle, taken modulo 360
        None, description="a compass bearing [deg]: where the wind blows from, clockwise from true north"
    )
    reference_height_m: float | None = Field(None, gt=0)
    exponent: float | None = Field(None, ge=0, le=1)
    file: str | None = None
    time: str | None = None  # ISO 8601, UTC: "2020-02-22T13:00:00Z"
    member: int | None = Field(
        None, ge=0, description="the ensemble member of a reanalysis or forecast file (its 'number'): "
        "needed when the file holds several members, refused when it holds none"
    )
    use_sounding_atmosphere: bool | None = None
    scale: float = Field(1.0, ge=0, le=MAX_WIND_SCALE)

    @field_validator("time", mode="before")
    @classmethod
    def _time_text(cls, value):
        # a TOML date-time written without quotes arrives as a datetime
        return value.isoformat() if hasattr(value, "isoformat") else value

    @field_validator("from_deg")
    @classmethod
    def _wrap_bearing(cls, value: float | None) -> float | None:
        # a dispersed direction may leave 0..360: it is the same bearing
        if value is not None and not math.isfinite(value):
            raise ValueError("must be a finite angle in degrees")
        return None if value is None else value % 360.0

    @model_validator(mode="after")
    def _check_model(self) -> "Wind":
        if self.model == "none":
            return self  # the other keys are ignored: --set wind.model=none switches a wind off
        used = WIND_KEYS[self.model]
        for key in ("speed_m_s", "from_deg", "reference_height_m", "exponent", "file", "time", "member",
                    "use_sounding_atmosphere"):
            if getattr(self, key) is not None and key not in used:
                allowed = ", ".join(used) if used else "none"
                raise ValueError(f"{key} is not used by model {self.model!r} (its keys: {allowed})")
        required = {"constant": ("speed_m_s", "from_deg"), "power_law": ("speed_m_s", "from_deg"),
                    "table": ("file",), "sounding": ("file",), "reanalysis": ("file", "time")}  # fmt: skip
        for key in required.get(self.model, ()):
            if getattr(self, key) is None:
                raise ValueError(f"model {self.model!r} needs {key}")
        if self.time is not None:
            parse_utc(self.time)
        return self


def parse_utc(text: str):
    """Return a timezone-aware UTC datetime from ISO 8601 text, or raise ValueError.

    >>> parse_utc("2020-02-22T13:00Z").isoformat()
    '2020-02-22T13:00:00+00:00'
    """
    import datetime as dt

    try:
        moment = dt.datetime.fromisoformat(str(text).replace("Z", "+00:00"))
    except ValueError:
        raise ValueError(f"time {text!r} is not an ISO 8601 date and time, e.g. 2020-02-22T13:00Z") from None
    if moment.tzinfo is None:
        moment = moment.replace(tzinfo=dt.UTC)
    return moment.astimezone(dt.UTC)


MAX_SCALE = 1000.0
"""The largest factor of a stage's thrust_scale, drag_scale and burn_time_scale (and
1 / MAX_SCALE the smallest burn_time_scale)."""


class Aerodynamics(Section):
    """A stage configuration's aerodynamics and mass properties: what its attitude needs.

    Lengths from the tip of the nose toward the tail. The normal force comes from the
    geometry by the Barrowman method (nose, fins, boattail; rtraj_cli.physics.aerodynamics)
    or is given as ``cn_alpha_per_rad`` and ``center_of_pressure_m``, both referred to the
    body's cross-section pi/4 outer_diameter^2. The centre of mass and the pitch inertia
    (about the centre of mass) go linearly in the propellant mass from their loaded to
    their dry values. See docs/attitude.md.
    """

    quantities: ClassVar = {
        name: units.LENGTH
        for name in ("nose_length", "fin_root_chord", "fin_tip_chord", "fin_sweep", "fin_position",
                     "boattail_length", "boattail_aft_diameter", "boattail_position",
                     "center_of_pressure", "center_of_mass", "center_of_mass_dry")
    }  # fmt: skip

    nose_shape: Literal[NOSE_SHAPES] = "ogive"
    nose_length_m: float | None = Field(None, gt=0)
    fin_root_chord_m: float = Field(0.0, ge=0)
    fin_tip_chord_m: float = Field(0.0, ge=0)
    fin_sweep_m: float = Field(0.0, ge=0)
    fin_position_m: float | None = Field(None, ge=0)
    boattail_length_m: float = Field(0.0, ge=0)
    boattail_aft_diameter_m: float | None = Field(None, gt=0)
    boattail_position_m: float | None = Field(None, ge=0)
    cn_alpha_per_rad: float | None = Field(None, gt=0, le=1000)
    center_of_pressure_m: float | None = Field(None, ge=0)
    # or a table against Mach: RASAero II's aerodynamic export, or a plain CSV (io/aero_files.py)
    aero_curve: str | None = None
    # the normal force (CN_alpha and its damping) x cn_alpha_scale, for what-ifs and dispersions
    cn_alpha_scale: float = Field(1.0, gt=0, le=1000.0)
    center_of_mass_m: float = Field(ge=0)
    center_of_mass_dry_m: float = Field(ge=0)
    pitch_inertia_kg_m2: float = Field(gt=0)
    pitch_inertia_dry_kg_m2: float = Field(gt=0)

    @model_validator(mode="after")
    def _check_given_or_geometry(self) -> "Aerodynamics":
        given = (self.cn_alpha_per_rad is not None, self.center_of_pressure_m is not None)
        if given[0] != given[1]:
            raise ValueError("give cn_alpha_per_rad and center_of_pressure_m together, or neither (the geometry)")
        if given[0] and self.aero_curve is not None:
            raise ValueError("give aero_curve or cn_alpha_per_rad with center_of_pressure_m, not both")
        if not given[0] and self.aero_curve is None and self.nose_length_m is None:
            raise ValueError(
                "give the geometry (nose_length_m, and fin_position_m with the fin chords for fins), "
                "cn_alpha_per_rad with center_of_pressure_m, or an aero_curve file"
            )
        if self.fin_root_chord_m > 0 and self.fin_position_m is None and not given[0] and self.aero_curve is None:
            raise ValueError("fin_position_m: required with fin_root_chord_m (the root's leading edge from the nose tip)")
        return self


class Stage(Section):
    """Seed rocketParams for one stage: L, fn, fw, fz, od, mf, m0, tbFT, MaCd.

    The configuration that flies while this is the lowest stage: ``length_m``, the areas
    and ``initial_mass_kg`` are the stack's from this stage up. Once spent, the stage
    flies on by itself with ``spent_drag_curve`` (its ``drag_curve`` when not given) and
    its ``[stages.recovery]`` if it has one.
    """

    quantities: ClassVar = {
        "length": units.LENGTH,
        "fin_width": units.LENGTH,
        "fin_thickness": units.LENGTH,
        "outer_diameter": units.LENGTH,
        "propellant_mass": units.MASS,
        "initial_mass": units.MASS,
        "ignition_delay": units.TIME,
    }

    length_m: float = Field(gt=0)
    fin_count: int = Field(ge=0)
    fin_width_m: float = Field(ge=0, description="a fin's span, from the body to its tip [m]")
    fin_thickness_m: float = Field(ge=0)
    outer_diameter_m: float = Field(gt=0)
    propellant_mass_kg: float = Field(gt=0)
    initial_mass_kg: float = Field(gt=0)
    thrust_curve: str
    motor: str | None = None  # which motor of a thrust file holding several (its designation)
    drag_curve: str
    # Scale factors for what-ifs and dispersions: thrust x thrust_scale; the curve
    # stretched in time by burn_time_scale at constant impulse; Cd x drag_scale. Bounded
    # at a factor of 1000 either way: beyond that it is another motor or body, and the
    # curves' arithmetic overflows (a 1e-300 stretch divides the thrust by it).
    thrust_scale: float = Field(1.0, gt=0, le=MAX_SCALE)
    burn_time_scale: float = Field(1.0, ge=1 / MAX_SCALE, le=MAX_SCALE)
    drag_scale: float = Field(1.0, gt=0, le=MAX_SCALE)
    # [[stages]] only: from the burnout of the stage below to this stage's ignition
    ignition_delay_s: float | None = Field(None, ge=0)
    spent_drag_curve: str | None = None
    # flown while this stage's motor burns (RocketPy's and RASAero II's power-on curve);
    # without it drag_curve serves throughout
    drag_curve_power_on: str | None = None
    # "linear": the seed's constant mass flow mf/tb; "thrust": the mass flow proportional
    # to the thrust, as OpenRocket and RocketPy burn it
    propellant_burn: Literal[PROPELLANT_BURNS] = "linear"
    recovery: Recovery | None = None
    aerodynamics: Aerodynamics | None = None

    @model_validator(mode="after")
    def _check_masses(self) -> "Stage":
        if self.propellant_mass_kg >= self.initial_mass_kg:
            raise ValueError(
                f"propellant_mass ({self.propellant_mass_kg:g} kg) must be less than "
                f"initial_mass ({self.initial_mass_kg:g} kg)"
            )
        return self

    @property
    def reference_area_m2(self) -> float:
        """Characteristic area A = pi/4 od^2 + fw fz fn [m^2] (seed §1.2.2)."""
        # products, not powers: a huge diameter gives inf (caught by build_model), not OverflowError
        diameter = self.outer_diameter_m
        return math.pi / 4 * (diameter * diameter) + self.fin_width_m * self.fin_thickness_m * self.fin_count


class Staging(Section):
    """Seed delay: coast time between stage-1 burnout and stage-2 ignition."""

    quantities: ClassVar = {"delay": units.TIME}

    delay_s: float = Field(ge=0)


class InitialConditions(Section):
    """Seed initParams: Lcm, delr, delphi, deltheta, veps."""

    quantities: ClassVar = {
        "mass_center_height": units.LENGTH,
        "rail_offset": units.LENGTH,
        "initial_speed": units.SPEED,
    }

    mass_center_height_m: float = Field(ge=0)
    rail_offset_m: float = Field(0.0, ge=0)
    # the compass forms rail_elevation_deg and rail_heading_deg are converted to these two
    # by the configuration (rtraj_cli.vehicle.config.rail_seed_angles)
    rail_inclination_deg: float = Field(
        0.0, ge=0, le=90,
        description="the rail's angle from the vertical [deg] (0: straight up); or rail_elevation_deg, "
        "from the horizon",
    )
    rail_azimuth_deg: float = Field(
        0.0, ge=0, le=360,
        description="the rail's direction counter-clockwise from the frame's x axis [deg] (0: along x, "
        "east by default; 90: north); or rail_heading_deg, the compass bearing",
    )
    initial_speed_m_s: float = Field(2.220446049250313e-16, gt=0)
