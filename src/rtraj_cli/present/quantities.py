"""The words and units of the quantities the reports show: `apogee (above the site)` and
`m`, not `apogee_m`; a wind as a forecast says it, not the configuration's keys.

The keys are summary.json's and dispersion.json's (docs/outputs.md); a spent stage's carry
its name first (`stage1_impact_range_m`).
"""

from __future__ import annotations

import re

# summary key (without its stage prefix) -> words; the unit comes from the key's suffix
WORDS = {
    "apogee_m": "apogee (above the site)",
    "apogee_time_s": "time to apogee",
    "landing_x_m": "landing x",
    "landing_y_m": "landing y",
    "landing_range_m": "landing range",
    "max_mach": "max Mach",
    "max_speed_m_s": "max speed",
    "max_q_pa": "max dynamic pressure",
    "max_acceleration_m_s2": "max acceleration",
    "rail_exit_speed_m_s": "rail exit speed",
    "rail_exit_time_s": "rail exit time",
    "drogue_descent_rate_m_s": "drogue descent rate",
    "main_descent_rate_m_s": "main descent rate",
    "flight_time_s": "flight time",
    "impact_x_m": "impact x",
    "impact_y_m": "impact y",
    "impact_range_m": "impact range",
    "impact_speed_m_s": "impact speed",
    "impact_time_s": "impact time",
    "separation_time_s": "separation time",
}
# key suffix -> unit, longest first
UNITS = (("_m_s2", "m/s^2"), ("_m_s", "m/s"), ("_pa", "Pa"), ("_deg", "deg"), ("_kg", "kg"), ("_m", "m"),
         ("_s", "s"))  # fmt: skip
STAGE_PREFIX = re.compile(r"^(stage[1-9])_(.+)$")


def unit_of(key: str) -> str:
    """Return the unit a summary key's suffix names ("" for a number without one, Mach)."""
    return next((unit for suffix, unit in UNITS if key.endswith(suffix)), "")


def label_of(key: str) -> str:
    """Return the words of a summary key: `stage1_impact_range_m` -> "stage 1 impact range".

    >>> label_of("apogee_m"), label_of("stage1_impact_range_m"), label_of("some_new_key_m_s")
    ('apogee (above the site)', 'stage 1 impact range', 'some new key')
    """
    match = STAGE_PREFIX.match(key)
    if match:
        stage, rest = match.groups()
        return f"{stage.replace('stage', 'stage ')} {label_of(rest).replace(' (above the site)', '')}"
    if key in WORDS:
        return WORDS[key]
    suffix = next((suffix for suffix, _ in UNITS if key.endswith(suffix)), "")
    return key[: len(key) - len(suffix)].replace("_", " ")


def _number(value) -> str:
    return f"{value:g}" if isinstance(value, (int, float)) else str(value)


def wind_words(wind: dict) -> str:
    """Return a configuration's [wind] table as a forecast says it.

    >>> wind_words({"model": "constant", "speed_m_s": 5.0, "from_deg": 270.0, "scale": 1.0})
    '5 m/s from 270 deg (constant with height)'
    >>> wind_words({"model": "power_law", "speed_m_s": 4.0, "from_deg": 90.0, "reference_height_m": 10.0,
    ...             "exponent": 0.14, "scale": 2.0})
    '4 m/s at 10 m from 90 deg, growing with height to the power 0.14, x 2'
    >>> wind_words({"model": "reanalysis", "file": "/data/era5.nc", "time": "2020-02-22T13:00:00Z"})
    'the reanalysis or forecast file era5.nc at 2020-02-22T13:00:00Z (its wind; its air where the file has it)'
    >>> wind_words({"model": "reanalysis", "file": "gefs.grib2", "time": "2024-06-01T12:00:00Z", "member": 3})
    'the reanalysis or forecast file gefs.grib2 at 2024-06-01T12:00:00Z, member 3 (its wind; its air where the file has it)'
    """
    model = wind.get("model", "none")
    scale = wind.get("scale", 1.0)
    times = "" if scale in (None, 1, 1.0) else f", x {_number(scale)}"
    file = str(wind.get("file") or "").replace("\\", "/").rsplit("/", 1)[-1]
    if model == "none":
        return "calm"
    if model == "constant":
        return f"{_number(wind.get('speed_m_s'))} m/s from {_number(wind.get('from_deg'))} deg (constant with height){times}"
    if model == "power_law":
        return (f"{_number(wind.get('speed_m_s'))} m/s at {_number(wind.get('reference_height_m', 10.0))} m from "
                f"{_number(wind.get('from_deg'))} deg, growing with height to the power "
                f"{_number(wind.get('exponent', 1 / 7))}{times}")  # fmt: skip
    if model == "table":
        return f"the table {file}{times}"
    if model == "sounding":
        air = ", and its air" if wind.get("use_sounding_atmosphere", False) else ""
        return f"the sounding {file} (its wind{air}){times}"
    if model == "reanalysis":
        member = f", member {wind['member']}" if wind.get("member") is not None else ""
        return (f"the reanalysis or forecast file {file} at {wind.get('time')}{member} (its wind; its air where "
                f"the file has it){times}")  # fmt: skip
    return model
