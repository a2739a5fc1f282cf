"""The batch path of a campaign: a chunk of samples drawn, screened and flown in one compiled loop.

The per-sample path (`rtraj_cli.campaign.samples.run_sample`) builds every sample as a whole
configuration: it validates it, builds its model and plan, flies it, and words its summary,
some 0.5 ms of Python beside each flight. A chunk on the batch path shares the nominal
flight's plan and sets only the numbers the dispersed keys change:

1. the samples are drawn as `run_sample` draws them (`draw_samples`: the same streams);
2. each dispersed value is checked against its key's bounds in the schema (the pydantic
   field constraints, read from the models: one source of truth), and the rules between keys
   and of the flight model that these keys enter (masses of a stage and of the stack, the
   start above the ground) are checked for the whole chunk at once; the tables whose keys
   are dispersed one by one ([wind], [recovery], a stage's dimensions) are validated per
   sample by the schema's own models. A sample that might be invalid goes through the
   per-sample path, which words the validation message;
3. the plan's numbers of every sample come from `plan_numbers` (the arithmetic `build_plan`
   does, on arrays), its constants, wind, canopies and dimensions from the model's own
   functions (`site_numbers`, `wind_parameters`, `recovery_model`, `spent_length`), its
   curves' scale factors from `Pchip.scaled`'s (`campaign.batch_inputs`); the compiled
   loop (`rtraj_cli.flight.chunk`) flies them;
4. the summary rows come from the records, for the whole chunk at once
   (`rtraj_cli.campaign.batch_rows`). A flight that failed, or whose summary is unusual
   (a zero-length sequence, an early landing), goes through the per-sample path again,
   which words it.

Every row is the one the per-sample path gives, bit for bit (tested, a test per
dispersible key). Campaigns the batch path does not cover fly on the per-sample path, and
`rtraj montecarlo` says why: the reference solver, --trajectories, the stochastic force,
the dimensions of a stage with aerodynamics, the site's position with a [wind] file's
profile, a --flight-timeout under MIN_BATCH_TIMEOUT_S.
"""

from __future__ import annotations

import numpy as np
import pyarrow as pa

from rtraj_cli.campaign.batch_base import (  # noqa: F401 - re-exported: the batch path's keys
    BATCH_KEYS,
    CONFIGURATION_KEYS,
    DIMENSION_KEYS,
    MIN_BATCH_TIMEOUT_S,
    BatchBase,
    base_of,
    batch_key,
)
from rtraj_cli.campaign.batch_inputs import ChunkInputs, _field_bounds_hold, prepare_chunk  # noqa: F401
from rtraj_cli.campaign.samples import run_sample
from rtraj_cli.campaign.schema import Campaign, SampleResult
from rtraj_cli.campaign.weather import weather_column
from rtraj_cli.flight.events import OK
from rtraj_cli.vehicle.failures import failure_label


def batch_unsupported(campaign: Campaign) -> str | None:
    """Return why a campaign flies sample by sample, or None when the batch path flies it."""
    if campaign.solver != "compiled":
        return "the reference solver"
    if campaign.trajectories:
        return "--trajectories"
    if campaign.flight_timeout and campaign.flight_timeout < MIN_BATCH_TIMEOUT_S:
        return f"a --flight-timeout under {MIN_BATCH_TIMEOUT_S:g} s"
    outside = [path for path in campaign.dispersion.paths if not batch_key(path)]
    if outside:
        return f"the dispersed key {outside[0]}"
    base = base_of(campaign)
    if base.weather is not None and base.weather.unsupported:
        return base.weather.unsupported
    stochastic_keys = any(path.startswith("stochastics.") for path in campaign.dispersion.paths)
    if base.plan.inputs.factors is not None or (stochastic_keys and base.config.stochastics.enabled):
        return "the stochastic force"
    wind = base.config.wind.model
    measured = len(base.model.weather.atmosphere.table) > 0
    site_keys = {"elevation_m": wind in ("table", "sounding", "reanalysis"),  # the profile's altitudes
                 "latitude_deg": wind == "reanalysis" or measured,  # the grid point, the air's top
                 "longitude_deg": wind == "reanalysis"}  # fmt: skip
    for key, with_file in site_keys.items():
        if with_file and f"launch_site.{key}" in campaign.dispersion.paths:
            return f"the dispersed key launch_site.{key} with the [wind] file's profile"
    for path in campaign.dispersion.paths:  # a stage's aerodynamics come from its dimensions
        section, _, key = path.partition(".")
        if key in DIMENSION_KEYS and base.config.stage_tables[int(section[5:]) - 1].aerodynamics is not None:
            return f"the dispersed key {path} of a stage with aerodynamics"
    return None


# --------------------------------------------------------------------------------------
# Flying a chunk


def warm_up(campaign: Campaign) -> None:
    """Load the batch path's compiled loop here (compiling it once per installation), so that
    forked workers inherit it, and the nominal flight's plan; nothing for campaigns it does
    not cover."""
    if batch_unsupported(campaign) is not None:
        return
    _fly(base_of(campaign), prepare_chunk(campaign, base_of(campaign), [0]), np.zeros(0, dtype=np.int64))


def _fly(base: BatchBase, chunk: ChunkInputs, todo: np.ndarray):
    """Return the records (events, segments, outcome) and statuses of a chunk's samples `todo`."""
    from rtraj_cli.flight import kernel
    from rtraj_cli.flight.record import new_record

    n = len(chunk.indices)
    template = new_record(len(base.plan.inputs.segments))
    events = np.repeat(template.events[None, :], n, axis=0)
    segments = np.repeat(template.segments[None, :], n, axis=0)
    outcome = np.repeat(template.outcome[None, :], n, axis=0)
    status = np.full(n, -1, dtype=np.int64)
    kernel.fly_chunk(base.inputs, todo, chunk.constants, chunk.segment_numbers, chunk.motor_numbers,
                     chunk.curve_scales, chunk.configuration_numbers, chunk.wind_tables, chunk.wind_numbers,
                     chunk.air_tables, chunk.air_numbers, chunk.canopies, events, segments, outcome, status)  # fmt: skip
    return events, segments, outcome, status


def _flown(campaign: Campaign, indices: list[int]):
    """Return a chunk flown on the batch path: (its ChunkInputs, the rows' columns from
    batch_rows, each sample's position in those columns or -1, the per-sample path's
    results of the others by position)."""
    from rtraj_cli.campaign.batch_rows import summary_columns

    base = base_of(campaign)
    chunk = prepare_chunk(campaign, base, indices)
    events, segments, outcome, status = _fly(base, chunk, np.flatnonzero(chunk.valid))
    rows_of = np.flatnonzero(status == OK)
    columns, fallback = summary_columns(
        base.plan, events[rows_of], segments[rows_of], outcome[rows_of, 0], campaign.result_columns,
        chunk.segment_numbers["end_time"][rows_of], chunk.segment_numbers["end_level"][rows_of],
    )  # fmt: skip
    if base.weather is not None:  # above a drawn profile's top: its own warning, the per-sample path's
        fallback = fallback | (segments["apogee"][rows_of].max(axis=1, initial=-np.inf) > base.weather.lowest_top)
    position = np.full(len(indices), -1, dtype=np.int64)
    position[rows_of] = np.where(fallback, -1, np.arange(len(rows_of)))
    # invalid, failed or unusual: the per-sample path words it
    others = {i: run_sample(campaign, indices[i]) for i in np.flatnonzero(position < 0).tolist()}
    return chunk, columns, position.tolist(), others


def run_chunk(campaign: Campaign, indices: list[int]) -> list[SampleResult]:
    """Return the samples of one chunk, flown on the batch path (see the module's docstring)."""
    chunk, columns, position, others = _flown(campaign, indices)
    paths = campaign.dispersion.paths
    drawn = [weather_column(campaign.dispersion.weather.get(path), chunk.values[:, k].tolist())
             for k, path in enumerate(paths)]  # fmt: skip
    results = []
    for i, index in enumerate(indices):
        j = position[i]
        if j < 0:
            results.append(others[i])
            continue
        row = {"sample": index, "status": "ok", "error": None, "stochastic_seed": chunk.seeds[i],
               "failure": failure_label(campaign.flown), **{path: drawn[k][i] for k, path in enumerate(paths)}}  # fmt: skip
        row.update({name: column[j] for name, column in columns.items()})
        results.append(SampleResult(row))
    return results


def chunk_table(campaign: Campaign, indices: list[int], schema: pa.Schema) -> pa.Table:
    """Return the samples.parquet rows of one chunk flown on the batch path: `run_chunk`'s
    rows, made column by column (no row dicts)."""
    chunk, columns, position, others = _flown(campaign, indices)
    values = {"sample": list(indices), "status": ["ok"] * len(indices), "error": [None] * len(indices),
              "stochastic_seed": list(chunk.seeds), "failure": [failure_label(campaign.flown)] * len(indices)}  # fmt: skip
    values.update({path: weather_column(campaign.dispersion.weather.get(path), chunk.values[:, k].tolist())
                   for k, path in enumerate(campaign.dispersion.paths)})  # fmt: skip
    for name, column in columns.items():
        # a sample the per-sample path flies has no entry (none at all when no flight of the
        # chunk succeeded): its row is set from that path's below
        values[name] = [column[j] if j >= 0 else None for j in position] if others else column
    for i, result in others.items():
        for name in schema.names:
            values[name][i] = result.row.get(name)
    return pa.Table.from_pydict({name: values[name] for name in schema.names}, schema=schema)
