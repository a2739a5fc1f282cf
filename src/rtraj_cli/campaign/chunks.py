"""The unit of work every executor sends to its workers: a chunk of samples, on its path.

`run_chunk` flies a chunk on the batch path (campaign/batch.py) where that covers the
campaign, else sample by sample (campaign/samples.py): the same rows either way. It stays
importable at module level, as a spawned worker process needs.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np
import pyarrow as pa

from rtraj_cli.campaign.samples import per_sample_chunk
from rtraj_cli.campaign.schema import Campaign, ChunkResult, samples_schema
from rtraj_cli.vehicle.failures import draw_chunk_failures, with_modes


def run_chunk(campaign: Campaign, indices: Sequence[int]) -> ChunkResult:
    """Return the samples of one chunk flown in order (the unit of work of every executor).

    On the batch path (`rtraj_cli.campaign.batch`) where it covers the campaign, else
    sample by sample: the same rows either way. indices : a list or an array of ints.
    Samples that draw failure modes (the [failures] table) fly as a copy of the campaign that
    flies those modes, a group per combination, each on its path; the rows come back in order.
    """
    indices = np.asarray(indices, dtype=np.int64).tolist()  # Python ints, as the seeds take them
    groups: dict[tuple[str, ...], list[int]] = {}
    for position, modes in enumerate(draw_chunk_failures(campaign.failures, campaign.seed, indices)):
        groups.setdefault(modes, []).append(position)
    if list(groups) == [()]:
        return _run_group(campaign, indices)
    parts, order = [], []
    for modes, positions in groups.items():
        flown = dataclasses.replace(campaign, raw=with_modes(campaign.raw, modes), flown=modes)
        parts.append(_run_group(flown, [indices[p] for p in positions]))
        order += positions
    table = pa.concat_tables([part.table for part in parts]).take(np.argsort(order, kind="stable"))
    trajectories = sorted((pair for part in parts for pair in part.trajectories), key=lambda pair: pair[0])
    return ChunkResult(table, trajectories)


def _run_group(campaign: Campaign, indices: list[int]) -> ChunkResult:
    """Return the samples `indices` of a campaign flown in order, on the batch path if it covers them."""
    schema = samples_schema(campaign.dispersion.paths, campaign.result_columns)
    if campaign.solver == "compiled":
        from rtraj_cli.campaign import batch

        if batch.batch_unsupported(campaign) is None:
            return ChunkResult(batch.chunk_table(campaign, indices, schema), [])
    results = per_sample_chunk(campaign, indices)
    return ChunkResult(
        pa.Table.from_pylist([result.row for result in results], schema=schema),
        [(result.row["sample"], result.trajectory) for result in results if result.trajectory is not None],
    )
