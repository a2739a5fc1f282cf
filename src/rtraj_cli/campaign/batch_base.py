"""The batch path's keys and its nominal flight: what a chunk's samples share.

`BATCH_KEYS` are the dispersed keys the batch path sets (campaign/batch.py, docs/montecarlo.md);
`base_of` is the nominal flight of a campaign, built once per process: its model, plan and
compiled inputs, with the curves as read from their files.
"""

from __future__ import annotations

from dataclasses import dataclass

from rtraj_cli.campaign.schema import Campaign
from rtraj_cli.flight.plan import Plan, build_plan
from rtraj_cli.io.model_inputs import read_inputs
from rtraj_cli.vehicle.config import STAGE_PATH
from rtraj_cli.vehicle.config_files import validate_config
from rtraj_cli.vehicle.dispersion import AERODYNAMICS_KEYS
from rtraj_cli.vehicle.model import aerodynamics_model, build_model
from rtraj_cli.vehicle.weather_draws import WEATHER_KEYS

# a stage's dimensions: its configurations' reference area and length
DIMENSION_KEYS = ("length_m", "outer_diameter_m", "fin_width_m", "fin_thickness_m")
STAGE_KEYS = ("thrust_scale", "burn_time_scale", "drag_scale", "initial_mass_kg", "propellant_mass_kg",
              "ignition_delay_s", *DIMENSION_KEYS)  # fmt: skip
SITE_KEYS = {
    "launch_site": ("ground_temperature_K", "rail_length_m", "x_heading_deg", "elevation_m", "latitude_deg",
                    "longitude_deg"),
    "initial_conditions": ("mass_center_height_m", "rail_offset_m", "rail_inclination_deg",
                           "rail_azimuth_deg", "initial_speed_m_s"),
    "staging": ("delay_s",),
    "recovery": ("main_deploy_altitude_m", "drogue_diameter_m", "drogue_cd_area_m2", "main_diameter_m",
                 "main_cd_area_m2", "parachute_cd", "drogue_inflation_time_s", "main_inflation_time_s",
                 "drogue_lag_s", "main_lag_s"),
    "wind": ("speed_m_s", "from_deg", "scale", "reference_height_m", "exponent"),
    # the stochastic force's, with the force switched off: they change no flight
    "stochastics": ("bound", "max_bound", "interval_s"),
}
CANOPY_KEYS = SITE_KEYS["recovery"][1:]  # the keys the vehicle's canopy rows come from
SITE_AIR_KEYS = ("latitude_deg", "elevation_m", "ground_temperature_K")  # site_numbers' arguments
WIND_KEYS = SITE_KEYS["wind"]
# The dispersed keys the batch path sets (stageK.KEY for any stage K); the [wind] file's drawn
# member and hour (vehicle.weather_draws) set each sample's wind and air (campaign.batch_weather).
BATCH_KEYS = (tuple(f"stageK.{key}" for key in STAGE_KEYS)
              + tuple(f"stageK.aerodynamics.{key}" for key in AERODYNAMICS_KEYS)
              + tuple(f"{section}.{key}" for section, keys in SITE_KEYS.items() for key in keys)
              + WEATHER_KEYS)  # fmt: skip
# The CONFIGURATION fields a sample's aerodynamics keys set, in fly_chunk's order
CONFIGURATION_KEYS = (("center_of_mass_loaded", "center_of_mass_m"), ("center_of_mass_dry", "center_of_mass_dry_m"),
                      ("inertia_loaded", "pitch_inertia_kg_m2"), ("inertia_dry", "pitch_inertia_dry_kg_m2"))  # fmt: skip
# Below this --flight-timeout, a compiled flight could reach it (one stops at the step limit
# within about a second): such campaigns fly sample by sample, each under its alarm.
MIN_BATCH_TIMEOUT_S = 10.0


def batch_key(path: str) -> bool:
    """Return whether the batch path sets a dispersed key (a dotted path)."""
    section, _, key = path.partition(".")
    if path in WEATHER_KEYS:
        return True
    if STAGE_PATH.fullmatch(section):
        return key in STAGE_KEYS or key.removeprefix("aerodynamics.") in AERODYNAMICS_KEYS
    return key in SITE_KEYS.get(section, ())


# --------------------------------------------------------------------------------------
# The nominal flight, once per process and campaign


@dataclass(frozen=True)
class BatchBase:
    config: object  # the nominal Config
    model: object  # its FlightModel
    plan: Plan
    inputs: object  # the plan's compiled inputs, with the curves as read from their files
    file_burn_times: tuple[float, ...]  # each stage's thrust curve's, unscaled [s]
    file_impulses: tuple[float, ...]  # each stage's thrust curve's PCHIP impulse, unscaled [N s]
    curve_roles: tuple[tuple[str, int], ...]  # each curve: ("drag" | "thrust", stage)
    weather_profile: object  # the [wind] file's WeatherProfile, or None
    weather: object = None  # the drawn members' or hours' WeatherChoices (campaign.batch_weather), or None


_BASES: dict[tuple, BatchBase] = {}
MAX_BASES = 32  # a campaign's nominal flight and its failure combinations' (campaign.chunks)


def base_of(campaign: Campaign) -> BatchBase:
    key = (campaign.config_toml, campaign.solver, campaign.flown)
    base = _BASES.get(key)
    if base is None:
        if len(_BASES) >= MAX_BASES or not any(k[:2] == key[:2] for k in _BASES):
            _BASES.clear()  # another campaign's, or too many failure combinations
        base = _BASES[key] = _buildbase_of(campaign)
    return base


def _buildbase_of(campaign: Campaign) -> BatchBase:
    from rtraj_cli.campaign.batch_weather import weather_choices
    from rtraj_cli.flight import kernel

    config = validate_config(campaign.raw, "the campaign's configuration")
    read = read_inputs(config)
    model = build_model(config, read)
    plan = build_plan(model)
    tables = config.stage_tables
    count = len(tables)
    thrust = [stage.thrust for stage in read.stages]
    drag = [stage.drag for stage in read.stages]
    spent = [stage.spent_drag or stage.drag for stage in read.stages]
    # the plan's curves (build_plan): each configuration's drag curve, each motor's thrust;
    # configurations past the stages are the spent stages, flying their own drag curve
    # (the power-on drag scales with its stage's drag; the aerodynamic tables do not scale)
    pchips, roles = list(plan.inputs.curves), [("fixed", -1)] * len(plan.inputs.curves)
    for j, row in enumerate(plan.inputs.configurations):
        stage = j if j < count else j - count
        pchips[row["drag_curve"]] = (drag[stage] if j < count else spent[stage]).pchip
        roles[row["drag_curve"]] = ("drag", stage)
        if j < count and tables[stage].drag_curve_power_on:
            pchips[row["drag_curve_power_on"]] = read.stages[stage].drag_power_on.pchip
            roles[row["drag_curve_power_on"]] = ("drag", stage)
    for k, row in enumerate(plan.inputs.motors):
        pchips[row["thrust_curve"]] = thrust[k].pchip
        roles[row["thrust_curve"]] = ("thrust", k)
    # the aerodynamic tables at cn_alpha_scale 1; the normal force's three scale with it
    for k, row in enumerate(plan.inputs.configurations[:count]):
        if row["cn_alpha_curve"] >= 0:
            unscaled = tables[k].model_copy(
                update={"aerodynamics": tables[k].aerodynamics.model_copy(update={"cn_alpha_scale": 1.0})}
            )
            aero = aerodynamics_model(f"stage{k + 1}", unscaled, read.stages[k].aero)
            for field, curve in (("cn_alpha_curve", aero.cn_alpha), ("slope_moment_curve", aero.slope_moment),
                                 ("slope_square_curve", aero.slope_square)):  # fmt: skip
                pchips[row[field]], roles[row[field]] = curve, ("normal", k)
    inputs = kernel.compiled_inputs(plan)
    inputs = inputs._replace(curves=kernel.curve_set(pchips))
    return BatchBase(config, model, plan, inputs, tuple(curve.burn_time for curve in thrust),
                 tuple(curve.pchip.integrals[-1] for curve in thrust), tuple(roles), read.weather,
                 weather_choices(campaign, config, model))  # fmt: skip
