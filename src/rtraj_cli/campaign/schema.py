"""What a campaign is and what its samples.parquet holds: below both of its paths.

A campaign (`Campaign`) is what every sample needs, sent to the workers; its rows are the
flattened summaries of its flights (`flatten_summary`, `result_columns`), in the schema of
`samples_schema`. The per-sample path (campaign/samples.py) and the batch path
(campaign/batch.py) both import this module, and neither imports the other's caller
(campaign/chunks.py chooses the path of a chunk).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np
import pyarrow as pa

from rtraj_cli.vehicle.dispersion import Dispersion

# The scalars of summary.json for the seed's two stages, per-stage lists flattened to _1/_2
# and tables to _<name>; `result_columns` gives them for any plan.
RESULT_COLUMNS = (
    "apogee_m", "apogee_time_s", "rail_exit_speed_m_s", "rail_exit_time_s",
    "burnout_altitude_m_1", "burnout_altitude_m_2", "burnout_time_s_1", "burnout_time_s_2",
    "burnout_speed_m_s_1", "burnout_speed_m_s_2",
    "delta_v_m_s_stage1", "delta_v_m_s_staging_delay", "delta_v_m_s_stage2",
    "ideal_delta_v_m_s_stage1", "ideal_delta_v_m_s_stage2",
    "max_speed_m_s", "max_mach", "max_q_pa", "max_acceleration_m_s2",
    "drogue_descent_rate_m_s", "main_descent_rate_m_s",
    "landing_x_m", "landing_y_m", "landing_range_m", "landing_terrain_m", "flight_time_s",
)  # fmt: skip
# A spent stage's columns, each prefixed with its name: stage1_impact_x_m ...
BODY_COLUMNS = ("separation_time_s", "apogee_m", "impact_time_s", "impact_x_m", "impact_y_m",
                "impact_range_m", "impact_speed_m_s", "impact_terrain_m")  # fmt: skip
# summary.json entries that are not per-flight scalars; the solver's step counts and the
# warnings and skipped sequences are kept in columns of their own.
# the attitude model's figures come from a flight's trajectory, which a campaign's batch path
# does not make: no sample has them, whichever path flew it (docs/attitude.md)
SUMMARY_NOT_FLATTENED = ("version", "failures", "range", "sequences", "skipped_sequences", "warnings", "solver", "bodies",
                         "static_margin_rail_exit_cal", "min_static_margin_cal", "max_angle_of_attack_deg")  # fmt: skip


def result_columns(plan) -> tuple[str, ...]:
    """Return the samples.parquet columns of a plan's summaries (the nominal flight's plan).

    Two stages give RESULT_COLUMNS; for other counts the per-stage values are keyed by
    stage name (``burnout_altitude_m_stage3``) and the coasts are ``delta_v_m_s_coastK``.
    Each spent stage adds BODY_COLUMNS prefixed with its name.
    """
    names = plan.stage_names
    per_stage = ["1", "2"] if len(names) == 2 else list(names)
    columns = ["apogee_m", "apogee_time_s", "rail_exit_speed_m_s", "rail_exit_time_s"]
    for key in ("burnout_altitude_m", "burnout_time_s", "burnout_speed_m_s"):
        columns += [f"{key}_{name}" for name in per_stage]
    columns += [f"delta_v_m_s_{name}" for name, _ in plan.delta_v]
    columns += [f"ideal_delta_v_m_s_{name}" for name, _ in plan.ideal_delta_v]
    columns += [
        "max_speed_m_s", "max_mach", "max_q_pa", "max_acceleration_m_s2",
        "drogue_descent_rate_m_s", "main_descent_rate_m_s",
        "landing_x_m", "landing_y_m", "landing_range_m", "landing_terrain_m", "flight_time_s",
    ]  # fmt: skip
    for body in plan.bodies:
        columns += [f"{body.name}_{key}" for key in BODY_COLUMNS]
    return tuple(columns)
FLIGHT_TIMEOUT_S = 120.0  # default computing-time limit of one flight (a flight takes 0.1-3 s)
# The longest limit the alarm takes [s] (longer ones overflow setitimer's time_t); inf: none.
MAX_FLIGHT_TIMEOUT_S = 1e6
# The most flights of one campaign: samples.parquet is merged and sorted in memory, some
# 0.5-1 kB a flight with its copies, so a million is about 1 GB; a million compiled
# flights take some 10-20 minutes on two cores. More: several campaigns, other --seed.
MAX_SAMPLES = 1_000_000
# Worker processes per core, at most: each holds a Python with rtraj and its kernel
# (some 150 MB); more than a few per core only share the cores, slower.
MAX_WORKERS_PER_CORE = 4


def max_workers(cores: int | None = None) -> int:
    """Return the most worker processes --workers allows on this machine (4 per core)."""
    return MAX_WORKERS_PER_CORE * (cores or os.cpu_count() or 1)


@dataclass(frozen=True)
class Campaign:
    """What every sample needs, sent to the workers: the nominal flight and its dispersion."""

    raw: dict  # the resolved nominal configuration (SI keys, absolute curve paths)
    dispersion: Dispersion
    nominal: dict[str, float]  # nominal value of each dispersed key
    seed: int  # S
    trajectories: bool
    config_toml: str  # the resolved configuration with its [dispersion] table
    flight_timeout: float | None = FLIGHT_TIMEOUT_S  # [s] of computing time; None: no limit
    solver: str = "reference"  # "reference" (scipy, flight.py) or "compiled" (kernel.py)
    result_columns: tuple[str, ...] = RESULT_COLUMNS  # of the nominal flight's plan
    bodies: tuple[str, ...] = ()  # the spent stages' names
    # {path: SHA-256} of every file the configuration names, as it was read (campaign.inputs)
    inputs: dict[str, str] = field(default_factory=dict)
    # the [failures] table's probabilities (rtraj_cli.vehicle.failures); each sample draws its modes
    failures: dict[str, float] = field(default_factory=dict)
    # the modes this campaign's `raw` flies: () for the campaign itself; a chunk's samples that
    # drew modes fly as a copy with those (campaign.chunks)
    flown: tuple[str, ...] = ()


@dataclass
class SampleResult:
    """One flown sample: its samples.parquet row and, if asked for, its trajectory columns."""

    row: dict
    trajectory: dict[str, np.ndarray] | None = None


@dataclass
class ChunkResult:
    """A flown chunk, as a worker sends it back: its samples.parquet rows as a table (made
    in the worker, which has the time to spare) and, if asked for, each sample's trajectory."""

    table: pa.Table
    trajectories: list[tuple[int, dict[str, np.ndarray]]]


# the columns of the [wind] file's drawn member (an integer) and hour (ISO 8601 text, UTC):
# rtraj_cli.vehicle.weather_draws; every other dispersed key's column holds floats
WEATHER_FIELDS = {"wind.member": pa.int64(), "wind.time": pa.string()}

UNIQUE_COLUMNS = ("sample", "stochastic_seed")
"""The columns of samples.parquet whose values do not repeat (stored without a dictionary)."""


def samples_schema(paths: list[str], result_columns: tuple[str, ...] = RESULT_COLUMNS) -> pa.Schema:
    """Return the schema of samples.parquet for a campaign dispersing ``paths``."""
    fields = [
        pa.field("sample", pa.int64()),
        pa.field("status", pa.string()),
        pa.field("error", pa.string()),
        pa.field("stochastic_seed", pa.int64()),
        pa.field("failure", pa.string()),  # the failure modes flown, joined by "+"; "" for none
    ]
    fields += [pa.field(path, WEATHER_FIELDS.get(path, pa.float64())) for path in paths]
    fields += [pa.field(name, pa.float64()) for name in result_columns]
    fields += [
        pa.field("solver_steps", pa.int64()),
        pa.field("solver_nfev", pa.int64()),
        pa.field("skipped_sequences", pa.string()),
        pa.field("warnings", pa.string()),
    ]
    return pa.schema(fields)


def flatten_summary(summary: dict, columns: tuple[str, ...] | None = None) -> dict:
    """Return the per-flight columns of samples.parquet from a summary.json dict.

    columns : the campaign's (`result_columns` of its plan); by default every scalar of
    this summary, in its order.
    """
    flat = {}
    for body in summary.get("bodies", []):
        flat.update({f"{body['name']}_{key}": body[key] for key in BODY_COLUMNS})
    for key, value in summary.items():
        if key in SUMMARY_NOT_FLATTENED:
            continue
        if isinstance(value, list):
            flat.update({f"{key}_{k}": item for k, item in enumerate(value, start=1)})
        elif isinstance(value, dict):
            flat.update({f"{key}_{name}": item for name, item in value.items()})
        else:
            flat[key] = value
    row = {name: flat.pop(name, None) for name in (list(flat) if columns is None else columns)}
    if flat:
        raise RuntimeError(f"summary entries without a samples.parquet column: {', '.join(flat)}")
    row["solver_steps"] = summary["solver"]["steps"]
    row["solver_nfev"] = summary["solver"]["nfev"]
    row["skipped_sequences"] = ",".join(map(str, summary["skipped_sequences"]))
    row["warnings"] = "; ".join(summary["warnings"])
    return row
