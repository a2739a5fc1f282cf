"""The flight model: the validated configuration turned into SI numbers and curves.

This is the edge where degrees become radians and curves become interpolants; everything
downstream (the solver, the flight characteristics) sees SI floats only. The curves and the
weather come in as objects (`rtraj_cli.vehicle.inputs`): the files are read before, at the
edge (`rtraj_cli.io.model_inputs`), so that a model can be built without any file.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from rtraj_cli.errors import InputError
from rtraj_cli.physics.atmosphere import MAX_ALTITUDE, temperature_offset
from rtraj_cli.physics.gravity import earth_radius, sea_level_gravity
from rtraj_cli.physics.parachutes import canopy_area
from rtraj_cli.physics.terrain import Terrain
from rtraj_cli.physics.weather import local_air
from rtraj_cli.vehicle.aerodynamics_model import (  # noqa: F401 - re-exported: the model's names
    AERO_MACH,
    AerodynamicsModel,
    aerodynamics_model,
    geometry_of,
)
from rtraj_cli.vehicle.config import Config, stage_key
from rtraj_cli.vehicle.curves import DragCurve, ThrustCurve
from rtraj_cli.vehicle.failures import flown_modes
from rtraj_cli.vehicle.inputs import ModelInputs, StageInputs
from rtraj_cli.vehicle.sections import MAX_SOLVER_STEPS, Recovery, Stage
from rtraj_cli.vehicle.weather import Weather, build_weather


@dataclass(frozen=True)
class Site:
    """The launch site and its atmosphere (seed launchSiteParams)."""

    latitude: float  # [rad] geodetic
    longitude: float | None  # [rad], east positive; None: not given
    x_heading: float  # [rad] the bearing of the frame's x axis from true north
    elevation: float  # h [m] above sea level
    radius: float  # R [m] Earth radius at the latitude, eq. 2.4.1
    sea_level_gravity: float  # g_phi [m/s^2], eq. 2.4.2
    temperature_offset: float  # delT [K]
    ground_density: float  # rho0 [kg/m^3] with the offset applied
    rail_length: float  # Ltower [m]


@dataclass(frozen=True)
class Canopy:
    """A parachute: inflated area Ap [m^2], Cd,p [] and inflation time tau_p [s]."""

    name: str
    area: float
    cd: float
    inflation_time: float
    lag: float = 0.0  # [s] from its deployment event to the start of its inflation


@dataclass(frozen=True)
class RecoveryModel:
    """A body's recovery: drogue at its apogee, main at an altitude, the drogue staying on.

    Either canopy may be missing (None): a drogue alone comes down under it; a main alone
    deploys at apogee, or at `main_deploy_altitude` after a ballistic fall when that is
    given; neither is a ballistic descent.
    """

    drogue: Canopy | None
    main: Canopy | None
    main_deploy_altitude: float | None  # zm [m] above the site; None: at apogee (a main alone)


@dataclass(frozen=True)
class StageModel:
    """One stage's vehicle: the configuration that flies while it is the lowest stage.

    Once spent (at the next stage's ignition) it flies on alone: `spent_drag` (the
    stage's drag curve when none is given), `spent_length`, `spent_recovery` (None:
    ballistic).
    """

    name: str
    length: float  # L [m], the Reynolds-number length of the stack from this stage up
    reference_area: float  # A [m^2]
    initial_mass: float  # m0 [kg], the stack from this stage up
    propellant_mass: float  # mf [kg]
    thrust: ThrustCurve
    drag: DragCurve
    ignition_delay: float = 0.0  # [s] from the burnout of the stage below (0 for the first)
    spent_drag: DragCurve | None = None
    spent_drag_given: bool = False  # spent_drag is the file's spent_drag_curve, not its drag_curve
    spent_length: float = 0.0  # [m] the stage alone
    spent_recovery: RecoveryModel | None = None
    drag_power_on: DragCurve | None = None  # flown while its motor fires
    propellant_burn: str = "linear"  # or "thrust": the mass flow follows the thrust
    aerodynamics: AerodynamicsModel | None = None

    @property
    def burn_time(self) -> float:
        """Return tb [s], the thrust curve's last time after trailing zeros are removed."""
        return self.thrust.burn_time

    @property
    def mass_rate(self) -> float:
        """Return dm/dt = -mf/tb [kg/s] (seed eq. 2.3.1: constant flow while firing)."""
        return -self.propellant_mass / self.thrust.burn_time


@dataclass(frozen=True)
class FlightModel:
    """Everything the solver needs, in SI."""

    site: Site
    stages: tuple[StageModel, ...]  # bottom stage first; the last carries the recovery
    recovery: RecoveryModel  # the vehicle's (the last stage's)
    weather: Weather  # the wind and the air (calm and standard: "none")
    rail_axis: tuple[float, float, float]  # unit vector u along the rail
    initial_position: tuple[float, float, float]  # eq. 2.3.11 [m]
    initial_speed: float  # veps [m/s]
    drag_model: str
    method: str
    relative_tolerance: float
    absolute_tolerance: float
    max_step: float  # [s]
    refine: int
    max_sequence_time: float  # [s]
    stochastic_enabled: bool
    stochastic_bound: float
    stochastic_max_bound: float
    stochastic_random_bound: bool
    stochastic_seed: int
    stochastic_interval: float  # [s]
    attitude_model: str = "auto"  # [solver] attitude: "point_mass" flies every body as a point
    # the failure modes flown ([failures] at probability 1, rtraj_cli.vehicle.failures): the
    # canopies that fail are left out of `recovery` and the stages' `spent_recovery`
    failures: tuple[str, ...] = ()
    unlit_stage: int = -1  # the first stage (0-based) that does not ignite; -1: every one does
    separates: bool = True  # False: no stage separates, the stack flies as one body
    terrain: Terrain | None = None  # the ground's heights in the frame ([launch_site] terrain); None: flat
    terrain_source: str = ""  # its file, for messages


def _canopy(recovery: Recovery, name: str) -> Canopy | None:
    """Return a [recovery] table's drogue or main in SI, or None if it has none.

    Given by its drag area Cd*S, the canopy keeps the table's parachute_cd and has the
    area that makes the product Cd*S (the same drag in either drag model).
    """
    if not recovery.has(name):
        return None
    cd = recovery.parachute_cd
    diameter, cd_area = getattr(recovery, f"{name}_diameter_m"), getattr(recovery, f"{name}_cd_area_m2")
    area = canopy_area(diameter) if diameter is not None else cd_area / cd
    return Canopy(
        name, area, cd, getattr(recovery, f"{name}_inflation_time_s"), getattr(recovery, f"{name}_lag_s")
    )


def recovery_model(recovery: Recovery) -> RecoveryModel:
    """Return the SI canopies of a [recovery] table."""
    return RecoveryModel(_canopy(recovery, "drogue"), _canopy(recovery, "main"), recovery.main_deploy_altitude_m)


def spent_length(length: float, above: float | None) -> float:
    """Return a spent stage's length alone [m]: the stack's from it up (length) less the
    stack above it (above; None: none), where that is shorter."""
    alone = length - above if above is not None else length
    return alone if alone > 0.0 else length


def _stage(name: str, stage: Stage, ignition_delay: float, above: Stage | None, read: StageInputs) -> StageModel:
    thrust, drag = read.thrust, read.drag
    power_on = read.drag_power_on if stage.drag_curve_power_on else None
    spent = read.spent_drag if stage.spent_drag_curve else drag
    if stage.thrust_scale != 1.0 or stage.burn_time_scale != 1.0:
        stretch = stage.burn_time_scale  # at constant impulse: thrust divided by the stretch
        thrust = thrust.scaled(stage.thrust_scale / stretch, stretch)
    if stage.drag_scale != 1.0:
        drag = drag.scaled(stage.drag_scale)
        spent = spent.scaled(stage.drag_scale) if stage.spent_drag_curve else drag
        power_on = power_on.scaled(stage.drag_scale) if power_on is not None else None
    return StageModel(
        name=name,
        length=stage.length_m,
        reference_area=stage.reference_area_m2,
        initial_mass=stage.initial_mass_kg,
        propellant_mass=stage.propellant_mass_kg,
        thrust=thrust,
        drag=drag,
        ignition_delay=ignition_delay,
        spent_drag=spent if above is not None else None,
        spent_drag_given=bool(stage.spent_drag_curve),
        spent_length=spent_length(stage.length_m, above.length_m if above is not None else None),
        spent_recovery=recovery_model(stage.recovery) if stage.recovery is not None else None,
        drag_power_on=power_on,
        propellant_burn=stage.propellant_burn,
        aerodynamics=aerodynamics_model(name, stage, read.aero) if stage.aerodynamics is not None else None,
    )


def rail_axis(inclination: float, azimuth: float) -> tuple[float, float, float]:
    """Return the rail's unit axis u for inclination delphi [rad] and azimuth deltheta [rad]."""
    return (
        math.sin(inclination) * math.cos(azimuth),
        math.sin(inclination) * math.sin(azimuth),
        math.cos(inclination),
    )


def initial_position(
    mass_center_height: float, rail_offset: float, inclination: float, azimuth: float
) -> tuple[float, float, float]:
    """Return the mass centre at t = 0 [m], seed eq. 2.3.11.

    mass_center_height : Lcm [m]; rail_offset : delr [m]; inclination : delphi [rad];
    azimuth : deltheta [rad].
    """
    horizontal = mass_center_height * math.sin(inclination) + rail_offset * math.cos(inclination)
    return (
        horizontal * math.cos(azimuth),
        horizontal * math.sin(azimuth),
        mass_center_height * math.cos(inclination) - rail_offset * math.sin(inclination),
    )


def _weather(config: Config, radius: float, profile) -> Weather:
    site = config.launch_site
    return build_weather(
        config.wind, site.elevation_m, site.latitude_deg, site.longitude_deg, site.x_heading_deg, radius,
        profile=profile,
    )


def _finite(value: float, what: str) -> float:
    """Return a derived value, or raise InputError naming the keys it comes from if it is not finite."""
    if not math.isfinite(value):
        raise InputError(f"{what} overflows to {value!r}: give smaller values")
    return value


def _check_model(config: Config, model: FlightModel) -> None:
    """Raise InputError where a valid configuration gives a model no flight can use.

    Each key is finite (the schema's rule), but products of them may overflow (a 1e308 m
    diameter squared), and the rail offset can put the mass centre below the ground.
    """
    seed_form = config.stages is None
    for k, stage in enumerate(model.stages):
        key = stage_key(k, seed_form, "")
        _finite(stage.reference_area, f"{key}reference area pi/4 outer_diameter^2 + fin_width fin_thickness fin_count")
        _finite(stage.mass_rate, f"{key}mass flow propellant_mass / burn time")
    for where, recovery in [("recovery.", model.recovery)] + [
        (stage_key(k, seed_form, "recovery."), stage.spent_recovery)
        for k, stage in enumerate(model.stages) if stage.spent_recovery is not None
    ]:  # fmt: skip
        for canopy in (recovery.drogue, recovery.main):
            if canopy is not None:
                _finite(canopy.area, f"{where}{canopy.name} canopy area")
    init = config.initial_conditions
    for value in model.initial_position:
        _finite(value, "initial_conditions: the initial position (seed eq. 2.3.11)")
    z0 = model.initial_position[2]
    if z0 < 0.0:
        raise InputError(
            "initial_conditions: the mass centre starts below the ground: z0 = mass_center_height "
            "cos(rail_inclination) - rail_offset sin(rail_inclination) = "
            f"{init.mass_center_height_m:g} cos({init.rail_inclination_deg:g} deg) - "
            f"{init.rail_offset_m:g} sin({init.rail_inclination_deg:g} deg) = {z0:.6g} m (seed eq. 2.3.11); "
            "it must be >= 0: raise mass_center_height_m, or lower rail_offset_m or rail_inclination_deg"
        )
    start = model.site.elevation + z0
    if start > MAX_ALTITUDE:
        raise InputError(
            f"initial_conditions: the mass centre starts {start / 1000:.6g} km above sea level "
            f"(launch_site.elevation_m + z0, z0 from mass_center_height_m = {init.mass_center_height_m:g} m), "
            f"above the atmosphere model's top, {MAX_ALTITUDE / 1000:g} km"
        )
    _finite(model.site.ground_density, "launch_site: the ground air density")
    powered = sum(stage.ignition_delay + stage.burn_time for stage in model.stages)
    if powered / model.max_step > MAX_SOLVER_STEPS:
        raise InputError(
            f"solver.max_step_s = {model.max_step:g} s: the powered flight alone ({powered:.3g} s) would take "
            f"more than {MAX_SOLVER_STEPS} solver steps, the most a flight may take (and a whole flight "
            "takes many more): give a larger max_step_s, or leave it out (unlimited)"
        )


def build_model(config: Config, inputs: ModelInputs) -> FlightModel:
    """Return the SI flight model of a validated configuration and what its files hold
    (`rtraj_cli.io.model_inputs.read_inputs` reads them; `load_model` does both).

    Raises InputError for a configuration whose derived values cannot be flown (see
    `_check_model`).
    """
    if len(inputs.stages) != len(config.stage_tables):
        raise ValueError(f"the inputs give {len(inputs.stages)} stages' curves for {len(config.stage_tables)} stages")
    # an overflow in the curves' arithmetic is an input the flight cannot use, not a
    # RuntimeWarning on stderr
    with np.errstate(over="raise"):
        try:
            model = _build_model(config, inputs)
        except (FloatingPointError, OverflowError, ZeroDivisionError) as error:
            raise InputError(f"the configuration's values overflow when the flight model is built ({error})") from None
    _check_model(config, model)
    return _failed(model, flown_modes(config.failures))


def _failed(model: FlightModel, modes: tuple[str, ...]) -> FlightModel:
    """Return the model with failure modes applied (rtraj_cli.vehicle.failures)."""
    if not modes:
        return model

    def without(recovery: RecoveryModel | None, prefix: str) -> RecoveryModel | None:
        if recovery is None:
            return None
        failed = {name for name in ("drogue", "main") if f"{prefix}recovery.{name}" in modes}
        return dataclasses.replace(recovery, **dict.fromkeys(failed))

    stages = tuple(dataclasses.replace(stage, spent_recovery=without(stage.spent_recovery, f"stage{k + 1}."))
                   for k, stage in enumerate(model.stages))  # fmt: skip
    unlit = [k for k in range(1, len(stages)) if f"stage{k + 1}.ignition" in modes]
    return dataclasses.replace(model, stages=stages, recovery=without(model.recovery, ""), failures=modes,
                               unlit_stage=min(unlit, default=-1), separates="staging.separation" not in modes)  # fmt: skip


def site_numbers(latitude_deg: float, elevation: float, ground_temperature: float | None,
                 atmosphere) -> tuple[float, float, float, float]:  # fmt: skip
    """Return a site's Earth radius R [m] (eq. 2.4.1), sea-level gravity g_phi [m/s^2]
    (eq. 2.4.2), temperature offset delT [K] and ground density rho0 [kg/m^3].

    The one function these come from, for one flight (`build_model`) and for each sample of a
    campaign's chunk (campaign/batch.py, the site's dispersed keys). atmosphere : the
    flight's measured atmosphere (AtmosphereParameters; no levels: the standard one).
    """
    latitude = math.radians(latitude_deg)
    radius = earth_radius(latitude)
    offset = 0.0 if ground_temperature is None else temperature_offset(ground_temperature, elevation, radius)
    return radius, sea_level_gravity(latitude), offset, local_air(atmosphere, elevation, radius, offset).rho


def _build_model(config: Config, inputs: ModelInputs) -> FlightModel:
    site_cfg = config.launch_site
    latitude = math.radians(site_cfg.latitude_deg)
    weather = _weather(config, earth_radius(latitude), inputs.weather)
    if len(weather.atmosphere.table) and site_cfg.ground_temperature_K is not None:
        raise InputError(
            "launch_site.ground_temperature: the [wind] file's measured atmosphere gives the "
            "temperature; leave ground_temperature out (or, for a sounding, set use_sounding_atmosphere = false)"
        )
    radius, gravity_0, offset, density = site_numbers(site_cfg.latitude_deg, site_cfg.elevation_m,
                                                      site_cfg.ground_temperature_K, weather.atmosphere)  # fmt: skip
    site = Site(
        latitude=latitude,
        longitude=None if site_cfg.longitude_deg is None else math.radians(site_cfg.longitude_deg),
        x_heading=math.radians(site_cfg.x_heading_deg),
        elevation=site_cfg.elevation_m,
        radius=radius,
        sea_level_gravity=gravity_0,
        temperature_offset=offset,
        ground_density=density,
        rail_length=site_cfg.rail_length_m,
    )
    init = config.initial_conditions
    inclination = math.radians(init.rail_inclination_deg)
    azimuth = math.radians(init.rail_azimuth_deg)
    recovery = recovery_model(config.recovery)
    tables = config.stage_tables
    solver = config.solver
    stochastics = config.stochastics
    return FlightModel(
        site=site,
        stages=tuple(
            _stage(f"stage{k + 1}", stage, delay, tables[k + 1] if k + 1 < len(tables) else None, inputs.stages[k])
            for k, (stage, delay) in enumerate(zip(tables, config.ignition_delays))
        ),
        recovery=recovery,
        weather=weather,
        rail_axis=rail_axis(inclination, azimuth),
        initial_position=initial_position(
            init.mass_center_height_m, init.rail_offset_m, inclination, azimuth
        ),
        initial_speed=init.initial_speed_m_s,
        drag_model=solver.drag_model,
        method=solver.method,
        relative_tolerance=solver.relative_tolerance,
        absolute_tolerance=solver.absolute_tolerance,
        max_step=solver.max_step_s,
        refine=solver.refine,
        max_sequence_time=solver.max_sequence_time_s,
        stochastic_enabled=stochastics.enabled,
        stochastic_bound=stochastics.bound,
        stochastic_max_bound=stochastics.max_bound,
        stochastic_random_bound=stochastics.random_bound,
        stochastic_seed=stochastics.seed,
        stochastic_interval=stochastics.interval_s,
        attitude_model=solver.attitude,
        terrain=inputs.terrain,
        terrain_source=site_cfg.terrain or "",
    )
