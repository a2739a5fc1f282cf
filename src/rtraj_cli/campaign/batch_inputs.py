"""A chunk's samples drawn, screened and turned into their flights' numbers (the batch path).

`prepare_chunk` draws a chunk's samples as the per-sample path draws them, checks them
against the schema's bounds and rules (a sample that might be invalid goes through the
per-sample path, which words it) and works out every number of their flights with the
model's and the plan's own functions: `plan_numbers`, `site_numbers`, `wind_parameters`,
`recovery_model`, `spent_length`, the schema's `Wind`, `Recovery` and `Stage`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from annotated_types import Ge, Gt, Le, Lt

from rtraj_cli.campaign.batch_base import (
    CANOPY_KEYS,
    CONFIGURATION_KEYS,
    DIMENSION_KEYS,
    SITE_AIR_KEYS,
    SITE_KEYS,
    WIND_KEYS,
    BatchBase,
)
from rtraj_cli.campaign.batch_weather import chunk_air, chunk_candidates
from rtraj_cli.campaign.schema import Campaign
from rtraj_cli.errors import InputError
from rtraj_cli.flight.chunk import (
    CONFIGURATION_NUMBERS,
    CONSTANTS,
    CURVE_SCALES,
    MOTOR_NUMBERS,
    SEGMENT_NUMBERS,
    VARIED_CONSTANTS,
    WIND_NUMBERS,
)
from rtraj_cli.flight.plan import Plan, plan_numbers
from rtraj_cli.physics.atmosphere import MAX_ALTITUDE
from rtraj_cli.vehicle.config import SECTIONS, STAGE_PATH
from rtraj_cli.vehicle.dispersion import draw_samples
from rtraj_cli.vehicle.model import (
    initial_position,
    rail_axis,
    recovery_model,
    site_numbers,
    spent_length,
)
from rtraj_cli.vehicle.sections import MAX_SOLVER_STEPS, Aerodynamics, Recovery, Wind
from rtraj_cli.vehicle.weather import wind_parameters


def _field_bounds_hold(section: str, key: str, values: np.ndarray) -> np.ndarray:
    """Return where values satisfy the schema's field constraints of a key (and are finite)."""
    table = SECTIONS["stage1" if STAGE_PATH.fullmatch(section) else section]
    if key.startswith("aerodynamics."):
        table, key = Aerodynamics, key.removeprefix("aerodynamics.")
    ok = np.isfinite(values)
    for rule in table.model_fields[key].metadata:
        if isinstance(rule, Gt):
            ok &= values > rule.gt
        elif isinstance(rule, Ge):
            ok &= values >= rule.ge
        elif isinstance(rule, Lt):
            ok &= values < rule.lt
        elif isinstance(rule, Le):
            ok &= values <= rule.le
        else:  # a constraint this screen does not know: the per-sample path decides
            ok &= False
    return ok


@dataclass
class ChunkInputs:
    """A chunk's samples: their draws and every number of their flights."""

    indices: list[int]
    seeds: list[int]
    values: np.ndarray  # (n, keys)
    valid: np.ndarray  # (n,) bool: passed the screen
    constants: np.ndarray  # (n,) chunk.CONSTANTS
    segment_numbers: np.ndarray  # (n, segments) chunk.SEGMENT_NUMBERS
    motor_numbers: np.ndarray  # (n, motors) chunk.MOTOR_NUMBERS
    curve_scales: np.ndarray  # (n, curves) chunk.CURVE_SCALES
    configuration_numbers: np.ndarray  # (n, configurations) chunk.CONFIGURATION_NUMBERS
    wind_tables: np.ndarray  # (n, levels, 3): each sample's WindParameters.table
    wind_numbers: np.ndarray  # (n,) chunk.WIND_NUMBERS: each sample's power law
    air_tables: np.ndarray  # (n, levels, 3): each sample's AtmosphereParameters.table
    air_numbers: np.ndarray  # (n,) chunk.AIR_NUMBERS: each sample's air above its table's top
    canopies: np.ndarray  # (n, canopies) plan.CANOPY: each sample's canopy rows


def prepare_chunk(campaign: Campaign, base: BatchBase, indices: list[int]) -> ChunkInputs:
    """Return a chunk's samples drawn, screened and turned into their flights' numbers."""
    seeds, values = draw_samples(campaign.dispersion, campaign.nominal, campaign.seed, indices)
    n = len(indices)
    chosen = chunk_candidates(campaign, base, values)  # each sample's drawn member or hour, or None
    config, model, plan = base.config, base.model, base.plan
    tables = config.stage_tables
    count = len(tables)
    seed_form = config.stages is None
    valid = np.ones(n, dtype=bool)
    dispersed = {}
    for j, path in enumerate(campaign.dispersion.paths):
        section, _, key = path.partition(".")
        if path not in campaign.dispersion.weather:  # a drawn member or hour is the file's, not a number
            valid &= _field_bounds_hold(section, key, values[:, j])
        dispersed[path] = values[:, j]

    def value(section: str, key: str, nominal) -> np.ndarray:
        given = dispersed.get(f"{section}.{key}")
        return np.full(n, nominal, dtype=float) if given is None else given

    stage = {key: [value(f"stage{k + 1}", key, getattr(tables[k], key)) for k in range(count)]
             for key in ("thrust_scale", "burn_time_scale", "drag_scale", "initial_mass_kg",
                         "propellant_mass_kg")}  # fmt: skip
    delays = [np.zeros(n)]
    for k in range(1, count):
        if seed_form:
            delays.append(value("staging", "delay_s", config.staging.delay_s))
        else:
            delays.append(value(f"stage{k + 1}", "ignition_delay_s", tables[k].ignition_delay_s or 0.0))
    initial, propellant = stage["initial_mass_kg"], stage["propellant_mass_kg"]
    for k in range(count):  # Stage._check_masses and Config._check_stack
        valid &= propellant[k] < initial[k]
        if k + 1 < count:
            valid &= initial[k + 1] < initial[k] - propellant[k]
    stretch = stage["burn_time_scale"]
    # ThrustCurve.scaled: the burn time x the stretch; the thrust x thrust_scale / stretch
    burn = [base.file_burn_times[k] * stretch[k] for k in range(count)]
    recovery = config.recovery
    deploy = None
    if recovery.main_deploy_altitude_m is not None or "recovery.main_deploy_altitude_m" in dispersed:
        deploy = value("recovery", "main_deploy_altitude_m", recovery.main_deploy_altitude_m)
        if not recovery.has("main"):
            valid &= deploy <= 0.0  # Recovery._check_canopies
    # a motor's impulse where its propellant burns with the thrust: Pchip.scaled's, as the
    # flight's own model scales it (the file's impulse x y_factor x_factor)
    impulse = [None] * count
    for k in range(count):
        if tables[k].propellant_burn == "thrust":
            y_factor = stage["thrust_scale"][k] / stretch[k]
            impulse[k] = base.file_impulses[k] * (y_factor * stretch[k])
            scaled = (stage["thrust_scale"][k] != 1.0) | (stretch[k] != 1.0)
            impulse[k] = np.where(scaled, impulse[k], base.file_impulses[k])  # build_model leaves it
    numbers = plan_numbers(initial, propellant, burn, delays, deploy, impulse)
    for rate in numbers["mass_rate"]:
        valid &= np.isfinite(rate)
    segment_numbers = _numbers(plan, SEGMENT_NUMBERS, plan.inputs.segments, numbers, n)
    motor_numbers = _numbers(plan, MOTOR_NUMBERS, plan.inputs.motors, numbers, n)
    powered = sum(delays[k] + burn[k] for k in range(count))  # build_model's step bound
    valid &= powered / model.max_step <= MAX_SOLVER_STEPS * (1.0 - 1e-9)

    constants, site_valid = _constants(campaign, base, value, n, chosen)
    valid &= site_valid

    scales = np.empty((n, len(base.curve_roles)), dtype=CURVE_SCALES)
    for j, (role, k) in enumerate(base.curve_roles):
        if role == "thrust":
            x_factor, y_factor = stretch[k], stage["thrust_scale"][k] / stretch[k]
        elif role == "drag":
            x_factor, y_factor = np.ones(n), stage["drag_scale"][k]
        elif role == "normal":
            x_factor = np.ones(n)
            y_factor = value(f"stage{k + 1}", "aerodynamics.cn_alpha_scale", tables[k].aerodynamics.cn_alpha_scale)
        else:  # the centre of pressure
            x_factor, y_factor = np.ones(n), np.ones(n)
        scales["x_factor"][:, j], scales["y_factor"][:, j] = x_factor, y_factor
        # Pchip.scaled's powers, worked out as there (Python floats: libm's pow)
        for i, (kx, f) in enumerate(zip(x_factor.tolist(), y_factor.tolist())):
            scales[i, j]["cubic"], scales[i, j]["quadratic"], scales[i, j]["linear"] = f / kx**3, f / kx**2, f / kx
    # the mass properties of each configuration with aerodynamics (aerodynamics_model's rule:
    # the centres of mass inside the body)
    configurations = plan.inputs.configurations
    numbers = np.empty((n, len(configurations)), dtype=CONFIGURATION_NUMBERS)
    for j, row in enumerate(configurations):
        for field in ("reference_area", "length"):
            numbers[field][:, j] = row[field]
        for field, key in CONFIGURATION_KEYS:
            numbers[field][:, j] = row[field]
            if j < count and row["cn_alpha_curve"] >= 0:
                numbers[field][:, j] = value(f"stage{j + 1}", f"aerodynamics.{key}",
                                             getattr(tables[j].aerodynamics, key))  # fmt: skip
        if j < count and row["cn_alpha_curve"] >= 0:
            for field in ("center_of_mass_loaded", "center_of_mass_dry"):
                valid &= (numbers[field][:, j] > 0.0) & (numbers[field][:, j] < tables[j].length_m)
    valid &= _dimensions(campaign, base, value, numbers, n)
    wind_tables, wind_numbers, wind_valid = _winds(campaign, base, value, n, chosen)
    canopies, canopies_valid = _canopies(campaign, base, value, n)
    valid &= wind_valid & canopies_valid
    return ChunkInputs(list(indices), seeds, values, valid, constants, segment_numbers, motor_numbers, scales, numbers,
                  wind_tables, wind_numbers, *chunk_air(base, n, chosen), canopies)  # fmt: skip


def _winds(campaign: Campaign, base: BatchBase, value, n: int, chosen) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return each sample's wind (its WindParameters' table and power law) and where the
    schema takes its [wind] table.

    Where a wind key or the frame's heading (launch_site.x_heading_deg, the bearing the
    wind's components are taken against) is dispersed, each sample's [wind] table is
    validated by the schema's own model (`Wind`: its bounds, from_deg taken modulo 360)
    and its wind made by the flight's own function (`vehicle.weather.wind_parameters`), from
    the profile of its drawn member or hour where the campaign draws them (chosen: each
    sample's candidate, campaign.batch_weather; None: the nominal profile).
    """
    wind = base.plan.inputs.wind
    if chosen is None:
        tables = np.repeat(np.asarray(wind.table, dtype=float)[None], n, axis=0)
    else:
        tables = base.weather.wind_tables[chosen]
    numbers = np.empty(n, dtype=WIND_NUMBERS)
    for name in WIND_NUMBERS.names:
        numbers[name] = getattr(wind, name)
    valid = np.ones(n, dtype=bool)
    dispersed = [key for key in WIND_KEYS if f"wind.{key}" in campaign.dispersion.paths]
    if not dispersed and "launch_site.x_heading_deg" not in campaign.dispersion.paths:
        return tables, numbers, valid
    nominal = base.config.wind.model_dump()
    site = base.config.launch_site
    headings = value("launch_site", "x_heading_deg", site.x_heading_deg).tolist()
    columns = [value("wind", key, None).tolist() for key in dispersed]
    for i, drawn in enumerate(zip(*columns) if dispersed else [()] * n):
        try:
            sample = Wind.model_validate({**nominal, **dict(zip(dispersed, drawn))}) if drawn else base.config.wind
        except ValueError:
            valid[i] = False  # the per-sample path words it
            continue
        profile = base.weather_profile if chosen is None else base.weather.profiles[chosen[i]]
        parameters = wind_parameters(sample, math.radians(headings[i]), site.elevation_m, profile)
        tables[i] = parameters.table
        for name in WIND_NUMBERS.names:
            numbers[i][name] = getattr(parameters, name)
    return tables, numbers, valid


def _dimensions(campaign: Campaign, base: BatchBase, value, numbers: np.ndarray, n: int) -> np.ndarray:
    """Set each sample's configurations' reference areas and lengths in numbers, where a
    stage's dimensions are dispersed; return where the schema takes its stage tables.

    Each sample's stage table is validated by the schema's own `Stage` (its bounds and
    rules), and its configuration's numbers are the model's: the stage's
    `reference_area_m2` and `length_m`, and alone, once spent, `vehicle.model.spent_length`
    (only stages without aerodynamics: batch_unsupported).
    """
    valid = np.ones(n, dtype=bool)
    tables = base.config.stage_tables
    count = len(tables)
    dispersed = {k: [key for key in DIMENSION_KEYS if f"stage{k + 1}.{key}" in campaign.dispersion.paths]
                 for k in range(count)}  # fmt: skip
    if not any(dispersed.values()):
        return valid
    drawn = {k: {key: value(f"stage{k + 1}", key, None).tolist() for key in keys} for k, keys in dispersed.items()}
    for i in range(n):
        stages = []
        for k, table in enumerate(tables):
            if not dispersed[k]:
                stages.append(table)
                continue
            update = {key: column[i] for key, column in drawn[k].items()}
            try:
                stages.append(type(table).model_validate({**table.model_dump(exclude_none=True), **update}))
            except ValueError:
                stages.append(None)  # the per-sample path words it
        if any(stage is None for stage in stages):
            valid[i] = False
            continue
        for k, stage in enumerate(stages):
            area = stage.reference_area_m2
            valid[i] &= math.isfinite(area)  # build_model's check of the reference area
            numbers[i, k]["reference_area"], numbers[i, k]["length"] = area, stage.length_m
            if k + 1 < count:  # its spent configuration, after the stages'
                numbers[i, count + k]["reference_area"] = area
                numbers[i, count + k]["length"] = spent_length(stage.length_m, stages[k + 1].length_m)
    return valid


def _canopies(campaign: Campaign, base: BatchBase, value, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Return each sample's canopy rows and where the schema takes its [recovery] table.

    Where a canopy's key is dispersed, each sample's [recovery] table is validated by the
    schema's own model (`Recovery`: its bounds and rules between keys) and its canopies
    made by the flight's own function (`vehicle.model.recovery_model`); the spent stages'
    canopies are the nominal flight's.
    """
    plan = base.plan
    canopies = np.repeat(plan.inputs.canopies[None], n, axis=0)
    valid = np.ones(n, dtype=bool)
    paths = campaign.dispersion.paths
    if not any(f"recovery.{key}" in paths for key in CANOPY_KEYS):
        return canopies, valid
    dispersed = [key for key in SITE_KEYS["recovery"] if f"recovery.{key}" in paths]
    nominal = base.config.recovery.model_dump()
    vehicle = [j for j, body in enumerate(plan.canopy_bodies) if body == 0]
    columns = [value("recovery", key, None).tolist() for key in dispersed]
    for i, drawn in enumerate(zip(*columns)):
        try:
            sample = recovery_model(Recovery.model_validate({**nominal, **dict(zip(dispersed, drawn))}))
        except ValueError:
            valid[i] = False  # the per-sample path words it
            continue
        for j in vehicle:
            canopy = getattr(sample, plan.canopy_names[j])
            canopies[i, j] = (canopy.area, canopy.cd, canopy.inflation_time, canopy.lag)
            valid[i] &= math.isfinite(canopy.area)  # build_model's check of a canopy's area
    return canopies, valid


def _numbers(plan: Plan, dtype: np.dtype, rows: np.ndarray, numbers: dict, n: int) -> np.ndarray:
    """Return (n, len(rows)) records of dtype: each row's fields, from numbers where the plan took them."""
    out = np.empty((n, len(rows)), dtype=dtype)
    for field in dtype.names:
        for k, source in enumerate(plan.number_sources[field]):
            out[field][:, k] = rows[field][k] if source is None else numbers[source.name][source.index]
    return out


def _constants(campaign: Campaign, base: BatchBase, value, n: int, chosen) -> tuple[np.ndarray, np.ndarray]:
    """Return each sample's VARIED_CONSTANTS and where the flight model can be built from them
    (chosen: each sample's drawn member or hour, whose air sets the site's, or None)."""
    c = base.plan.inputs.constants
    nominal = [getattr(c, name) for name in VARIED_CONSTANTS]
    constants = np.empty(n, dtype=CONSTANTS)
    for name, number in zip(VARIED_CONSTANTS, nominal):
        constants[name] = number
    valid = np.ones(n, dtype=bool)
    paths = set(campaign.dispersion.paths)
    site = base.config.launch_site
    model = base.model
    if "launch_site.rail_length_m" in paths:
        constants["rail_length"] = value("launch_site", "rail_length_m", None)
    init = base.config.initial_conditions
    angles = {"mass_center_height_m", "rail_offset_m", "rail_inclination_deg", "rail_azimuth_deg"}
    if any(f"initial_conditions.{key}" in paths for key in angles):
        columns = [value("initial_conditions", key, getattr(init, key)).tolist()
                   for key in ("mass_center_height_m", "rail_offset_m", "rail_inclination_deg", "rail_azimuth_deg")]  # fmt: skip
        for i, (height, offset, inclination_deg, azimuth_deg) in enumerate(zip(*columns)):
            # build_model's conversions and functions, per sample
            inclination, azimuth = math.radians(inclination_deg), math.radians(azimuth_deg)
            constants[i]["rail_x"], constants[i]["rail_y"], constants[i]["rail_z"] = rail_axis(inclination, azimuth)
            position = initial_position(height, offset, inclination, azimuth)
            constants[i]["x0"], constants[i]["y0"], constants[i]["z0"] = position
            valid[i] &= all(math.isfinite(v) for v in position) and position[2] >= 0.0
    if paths & {f"launch_site.{key}" for key in SITE_AIR_KEYS}:
        # the model's own site_numbers, per sample (a measured atmosphere with a ground
        # temperature is refused by build_model: the per-sample path words it)
        measured = len(model.weather.atmosphere.table) > 0
        columns = [value("launch_site", key, None).tolist() if f"launch_site.{key}" in paths
                   else [getattr(site, key)] * n for key in SITE_AIR_KEYS]  # fmt: skip
        for i, (latitude, elevation, temperature) in enumerate(zip(*columns)):
            if measured and temperature is not None:
                valid[i] = False
                continue
            try:
                radius, gravity_0, offset, density = site_numbers(latitude, elevation, temperature,
                                                                  model.weather.atmosphere)  # fmt: skip
            except (InputError, ArithmeticError, ValueError):
                valid[i] = False
                continue
            row = constants[i]
            row["elevation"], row["radius"], row["sea_level_gravity"] = elevation, radius, gravity_0
            row["temperature_offset"], row["ground_density"] = offset, density
            valid[i] &= math.isfinite(density)
    elif chosen is not None:  # the drawn member's or hour's measured air at the site
        constants["temperature_offset"] = base.weather.temperature_offset[chosen]
        constants["ground_density"] = base.weather.ground_density[chosen]
    valid &= constants["elevation"] + constants["z0"] <= MAX_ALTITUDE  # build_model's start below the top
    if "initial_conditions.initial_speed_m_s" in paths:
        constants["initial_speed"] = value("initial_conditions", "initial_speed_m_s", None)
    return constants, valid
