"""The compiled loop of a campaign's chunk: each sample's inputs set, its plan flown, its record kept.

Plain Python that numba compiles (`rtraj_cli.flight.kernel.fly_chunk`), around the compiled
chain driver. A campaign's samples share the nominal flight's plan and differ only in its
numbers, so the caller (`rtraj_cli.campaign.batch`) gives, per sample, the numbers that
differ: the segments' and motors' (`rtraj_cli.flight.plan.plan_numbers`), the constants the
dispersed keys change, and the factors each curve is scaled by (`Pchip.scaled`'s
arithmetic), each as a record read by name. The loop writes each flight's record into the
chunk's arrays; nothing comes back to Python between the flights.
"""

from __future__ import annotations

import numpy as np

from rtraj_cli.flight.compiled_engine import CurveSet, new_output
from rtraj_cli.flight.plan import FlightConstants, FlightInputs
from rtraj_cli.flight.record import FlightRecord
from rtraj_cli.physics.weather import AtmosphereParameters, WindParameters

# Each sample's constants that dispersed keys change (the other constants are the nominal
# flight's), its segments' numbers (rtraj_cli.flight.plan.NUMBER_FIELDS' first six), its
# motors', its configurations' mass properties and its curves' scale factors: one record
# per sample (and segment, motor, configuration, curve), read by name.
VARIED_CONSTANTS = ("elevation", "radius", "sea_level_gravity", "temperature_offset", "ground_density",
                    "rail_length", "rail_x", "rail_y", "rail_z", "x0", "y0", "z0", "initial_speed")  # fmt: skip
SEGMENT_FIELDS = ("mass", "mass_rate", "mass_time", "end_time", "end_level", "burn_per_impulse")
MOTOR_FIELDS = ("ignition_time", "burn_time")
CONFIGURATION_FIELDS = ("reference_area", "length", "center_of_mass_loaded", "center_of_mass_dry", "inertia_loaded",
                        "inertia_dry")  # fmt: skip
# Pchip.scaled(x_factor k, y_factor f): the coefficients scale by f/k^3, f/k^2, f/k, f
SCALE_FIELDS = ("x_factor", "y_factor", "cubic", "quadratic", "linear")
CONSTANTS = np.dtype([(name, np.float64) for name in VARIED_CONSTANTS])
SEGMENT_NUMBERS = np.dtype([(name, np.float64) for name in SEGMENT_FIELDS])
MOTOR_NUMBERS = np.dtype([(name, np.float64) for name in MOTOR_FIELDS])
CONFIGURATION_NUMBERS = np.dtype([(name, np.float64) for name in CONFIGURATION_FIELDS])
CURVE_SCALES = np.dtype([(name, np.float64) for name in SCALE_FIELDS])
# a sample's power law (WindParameters' numbers); its table comes as an array of its own
WIND_NUMBERS = np.dtype([(name, np.float64) for name in ("reference_height", "exponent", "reference_x", "reference_y")])
# a sample's measured air beyond its table (AtmosphereParameters' numbers): the campaign's
# drawn member or hour gives each sample its own (campaign.batch_weather)
AIR_NUMBERS = np.dtype([(name, np.float64) for name in ("top_offset", "top_ratio")])

fly_plan = None  # the compiled chain driver, bound by the kernel


def _constants(c, row):
    return FlightConstants(
        row["elevation"], row["radius"], row["sea_level_gravity"], row["temperature_offset"], row["ground_density"],
        row["rail_length"], row["rail_x"], row["rail_y"], row["rail_z"], row["x0"], row["y0"], row["z0"],
        row["initial_speed"], c.liftoff_nudge, c.seed_drag, c.stochastic, c.horizon, c.relative_tolerance,
        c.absolute_tolerance, c.max_step, c.refine, c.state_size,
    )  # fmt: skip


def _scaled_curves(base, curves, scales):
    """Return the curve data with curve j scaled as Pchip.scaled(x_factor, y_factor) does.

    scales[j] : a CURVE_SCALES record, (k, f, f / k**3, f / k**2, f / k): the powers are
    the caller's, worked out as Pchip.scaled works them out.
    """
    data = base.copy()
    for j in range(curves.shape[0]):
        first, count = curves[j, 0], curves[j, 1]
        scale = scales[j]
        k, f = scale["x_factor"], scale["y_factor"]
        for r in range(first, first + count - 1):
            data[r, 0] = base[r, 0] * k
            data[r, 1] = base[r, 1] * scale["cubic"]
            data[r, 2] = base[r, 2] * scale["quadratic"]
            data[r, 3] = base[r, 3] * scale["linear"]
            data[r, 4] = base[r, 4] * f
            data[r, 5] = base[r, 5] * (f * k)
        last = first + count - 1
        data[last, 0] = base[last, 0] * k
        data[last, 4] = base[last, 4] * f  # the last value
        data[last, 5] = base[last, 5] * (f * k)
    return data


def fly_chunk(inputs, todo, constants, segment_numbers, motor_numbers, curve_scales, configuration_numbers,
              wind_tables, wind_numbers, air_tables, air_numbers, canopies, events, segments, outcome,
              status) -> None:  # fmt: skip
    """Fly the samples `todo` of a chunk; write their records and each one's outcome status.

    inputs : the nominal flight's FlightInputs (compiled form, the curves unscaled);
    constants (n,) CONSTANTS; segment_numbers (n, segments) SEGMENT_NUMBERS; motor_numbers
    (n, motors) MOTOR_NUMBERS, ignition and burn times [s]; curve_scales (n, curves)
    CURVE_SCALES, see _scaled_curves; configuration_numbers (n, configurations)
    CONFIGURATION_NUMBERS, the reference area and length and the attitude model's centres
    of mass and inertias, loaded and dry; wind_tables (n, levels, 3) and wind_numbers (n,) WIND_NUMBERS, each sample's
    wind (its WindParameters' table and power law; the kind is the nominal flight's); air_tables
    (n, levels, 3) and air_numbers (n,) AIR_NUMBERS, each sample's measured air (its
    AtmosphereParameters; no levels: the standard air); canopies (n, canopies) plan.CANOPY, each sample's
    canopy rows; events (n, segments + 1), segments (n, segments),
    outcome (n, 1): the chunk's records, empty; status (n,).
    """
    wind = inputs.wind
    c = inputs.constants
    base = inputs.curves.data
    for j in range(todo.shape[0]):
        i = todo[j]
        plan_segments = inputs.segments.copy()
        for k in range(plan_segments.shape[0]):
            row, given = plan_segments[k], segment_numbers[i, k]
            row["mass"] = given["mass"]
            row["mass_rate"] = given["mass_rate"]
            row["mass_time"] = given["mass_time"]
            row["end_time"] = given["end_time"]
            row["end_level"] = given["end_level"]
            row["burn_per_impulse"] = given["burn_per_impulse"]
        motors = inputs.motors.copy()
        for m in range(motors.shape[0]):
            motors[m]["ignition_time"] = motor_numbers[i, m]["ignition_time"]
            motors[m]["burn_time"] = motor_numbers[i, m]["burn_time"]
        configurations = inputs.configurations.copy()
        for m in range(configurations.shape[0]):
            configuration, properties = configurations[m], configuration_numbers[i, m]
            configuration["reference_area"] = properties["reference_area"]
            configuration["length"] = properties["length"]
            configuration["center_of_mass_loaded"] = properties["center_of_mass_loaded"]
            configuration["center_of_mass_dry"] = properties["center_of_mass_dry"]
            configuration["inertia_loaded"] = properties["inertia_loaded"]
            configuration["inertia_dry"] = properties["inertia_dry"]
        sample = FlightInputs(
            _constants(c, constants[i]), plan_segments, inputs.lines, configurations, motors,
            canopies[i], CurveSet(_scaled_curves(base, inputs.curves.index, curve_scales[i]), inputs.curves.index,
                                      inputs.curves.hint),
            inputs.factors,
            WindParameters(wind.kind, wind_tables[i], wind_numbers[i]["reference_height"], wind_numbers[i]["exponent"],
                           wind_numbers[i]["reference_x"], wind_numbers[i]["reference_y"]),
            AtmosphereParameters(air_tables[i], air_numbers[i]["top_offset"], air_numbers[i]["top_ratio"]),
            inputs.terrain,
        )  # fmt: skip
        out = new_output(0, c.relative_tolerance, c.absolute_tolerance, c.max_step, c.refine)
        status[i] = fly_plan(sample, FlightRecord(events[i], segments[i], outcome[i]), out)
