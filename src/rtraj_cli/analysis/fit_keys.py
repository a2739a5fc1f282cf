"""The keys `rtraj fit` varies: checked against the schema, their start values and bounds.

A key is a numeric configuration key by its dotted path, as ``--set`` and ``[dispersion]``
name it (``stage1.drag_scale``, ``recovery.main_cd_area_m2``): the keys a dispersion may
name (`vehicle.dispersion.dispersible_keys`: the floating-point inputs of the flight) less
the recovery's timing keys, which the fit's misfit does not see (`TIMING_KEYS`). Its start
is the configuration's value (after ``--set``), its bounds the schema's field constraints
(ge, gt, le, lt), read as the campaign's batch screen reads them
(`campaign.batch_inputs._field_bounds_hold`). A canopy's key also brings the descent under
that canopy into the misfit (`CANOPY_KEYS`).
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass

from annotated_types import Ge, Gt, Le, Lt

from rtraj_cli.errors import InputError
from rtraj_cli.vehicle.config import SECTIONS, STAGE_PATH, Config
from rtraj_cli.vehicle.dispersion import (
    Dispersion,
    Distribution,
    _unit_variant,
    dispersible_keys,
    nominal_values,
)
from rtraj_cli.vehicle.sections import Aerodynamics

# a canopy's key -> the canopies whose descent it sets (parachute_cd: those given by diameter)
CANOPY_KEYS = {
    "recovery.drogue_diameter_m": ("drogue",),
    "recovery.drogue_cd_area_m2": ("drogue",),
    "recovery.main_diameter_m": ("main",),
    "recovery.main_cd_area_m2": ("main",),
    "recovery.parachute_cd": ("drogue", "main"),
}
# the recovery's timing: when a canopy opens and how fast it inflates. The misfit leaves each
# canopy's opening out and shifts its descent in time to match, so it does not see them.
TIMING_KEYS = ("recovery.main_deploy_altitude_m", "recovery.drogue_inflation_time_s",
               "recovery.main_inflation_time_s", "recovery.drogue_lag_s", "recovery.main_lag_s")  # fmt: skip


@dataclass(frozen=True)
class FitKey:
    """One varied key: its path, start value and the schema's bounds, in the key's unit."""

    path: str
    start: float
    low: float  # -inf where the schema sets none; a strict bound (gt) nudged inside
    high: float
    canopies: tuple[str, ...] = ()  # the canopies whose descent rate it sets
    rule: str = "none"  # the schema's constraints as written: "> 0, <= 1000"


def fittable_keys(stage_count: int) -> list[str]:
    """Return the keys `rtraj fit` may vary in a configuration of ``stage_count`` stages."""
    keys = []
    for key in dispersible_keys():
        match = STAGE_PATH.match(key.partition(".")[0])
        if key in TIMING_KEYS or (match and int(match[1]) > stage_count):
            continue
        keys.append(key)
    return keys


def _key_error(path: str, stage_count: int) -> str:
    """Return the message for a key --vary cannot take."""
    allowed = fittable_keys(stage_count)
    where = f"--vary {path}"
    section_name, _, key = path.partition(".")
    match = STAGE_PATH.fullmatch(section_name)
    if path in TIMING_KEYS:
        return (f"{where}: a canopy's timing is not fitted (each canopy's descent is compared from "
                "after its opening, shifted in time to match); fit its drag: "
                f"{', '.join(CANOPY_KEYS)}")  # fmt: skip
    if match and int(match[1]) > stage_count and path.replace(section_name, "stage1", 1) in allowed:
        return f"{where}: this configuration has {stage_count} stage{'s' * (stage_count > 1)} (stage1..stage{stage_count})"
    si_key = _unit_variant(path)
    if si_key is not None:
        return f"{where}: keys are varied in SI units; use {si_key}"
    table = SECTIONS.get(section_name)
    if table is not None and key.startswith("aerodynamics."):
        table, key = (Aerodynamics if match else None), key.removeprefix("aerodynamics.")
    if table is not None and key in table.model_fields:
        return (f"{where}: not a numeric input of the flight (--vary takes the floating-point keys "
                f"outside [solver], [display] and [range]); numeric keys: {', '.join(allowed)}")  # fmt: skip
    close = difflib.get_close_matches(path, allowed, n=1)
    hint = f" (did you mean {close[0]}?)" if close else ""
    return f"{where}: unknown key{hint}; numeric keys: {', '.join(allowed)}"


def key_bounds(path: str) -> tuple[float, float, str]:
    """Return the schema's bounds [low, high] of a key, in its unit (-inf, inf where none),
    and its constraints as written ("> 0, <= 1000", or "none").

    A strict bound (gt, lt) is moved inside by one part in 1e9 of its size (or 1e-12), so that
    the solver, which may reach a bound, never flies a value the schema refuses.
    """
    section_name, _, key = path.partition(".")
    table = SECTIONS["stage1" if STAGE_PATH.fullmatch(section_name) else section_name]
    if key.startswith("aerodynamics."):
        table, key = Aerodynamics, key.removeprefix("aerodynamics.")
    low, high, said = -math.inf, math.inf, []
    for rule in table.model_fields[key].metadata:
        if isinstance(rule, Ge):
            low = max(low, float(rule.ge))
            said.append(f">= {rule.ge:g}")
        elif isinstance(rule, Gt):
            low = max(low, float(rule.gt) + max(abs(float(rule.gt)) * 1e-9, 1e-12))
            said.append(f"> {rule.gt:g}")
        elif isinstance(rule, Le):
            high = min(high, float(rule.le))
            said.append(f"<= {rule.le:g}")
        elif isinstance(rule, Lt):
            high = min(high, float(rule.lt) - max(abs(float(rule.lt)) * 1e-9, 1e-12))
            said.append(f"< {rule.lt:g}")
    return low, high, ", ".join(said) or "none"


def _table_of(config: Config, path: str, source: str):
    """Return the validated table holding a key, or raise InputError for one the
    configuration does not have."""
    section_name, _, key = path.partition(".")
    match = STAGE_PATH.fullmatch(section_name)
    table = config.stage_tables[int(match[1]) - 1] if match else getattr(config, section_name, None)
    if table is None:
        hint = "; in the [[stages]] form, vary stageK.ignition_delay_s" if section_name == "staging" else ""
        raise InputError(f"--vary {path}: {source} has no [{section_name}] table{hint}")
    if key.startswith("aerodynamics.") and table.aerodynamics is None:
        raise InputError(f"--vary {path}: {section_name} of {source} has no [stages.aerodynamics] table")
    return table.aerodynamics if key.startswith("aerodynamics.") else table


def _canopies(config: Config, path: str, source: str) -> tuple[str, ...]:
    """Return the canopies a canopy key sets in this configuration (parachute_cd: those given
    by diameter), or raise InputError where it sets none."""
    recovery = config.recovery
    if path != "recovery.parachute_cd":
        return CANOPY_KEYS.get(path, ())
    by_diameter = tuple(c for c in ("drogue", "main") if getattr(recovery, f"{c}_diameter_m") is not None)
    if not by_diameter:
        raise InputError(f"--vary {path}: no canopy of {source} is given by its diameter, so parachute_cd "
                         "sets no drag; vary the canopy's cd_area key")  # fmt: skip
    return by_diameter


def parse_keys(text: str, config: Config, source: str) -> list[FitKey]:
    """Return the keys of ``--vary KEY[,KEY...]`` checked against the configuration, or raise
    InputError naming the first key at fault."""
    paths = [part.strip() for part in text.split(",")]
    if not text.strip() or not all(paths):
        raise InputError(f"--vary {text!r}: give one or more numeric keys separated by commas, "
                         "e.g. --vary stage1.drag_scale,stage1.thrust_scale")  # fmt: skip
    repeated = next((path for k, path in enumerate(paths) if path in paths[:k]), None)
    if repeated is not None:
        raise InputError(f"--vary {text}: {repeated} is given twice")
    count = len(config.stage_tables)
    allowed = set(fittable_keys(count))
    keys = []
    for path in paths:
        if path not in allowed:
            raise InputError(_key_error(path, count))
        if getattr(_table_of(config, path, source), path.rpartition(".")[2]) is None and path != (
            "launch_site.ground_temperature_K"
        ):
            raise InputError(f"--vary {path}: {source} gives no value of it to start from; give one "
                             f"(in the file or with --set {path}=VALUE)")  # fmt: skip
        start = nominal_values(config, Dispersion(((path, Distribution(normal=0.0)),)))[path]
        low, high, rule = key_bounds(path)
        keys.append(FitKey(path, start, low, high, _canopies(config, path, source), rule))
    return keys
