"""The ``[failures]`` table: failure modes and their probabilities (issue 24, docs/range-safety.md).

A mode names what fails on a flight:

==========================  ===================================================================
``recovery.drogue``         the vehicle's drogue does not open (a ballistic fall to the main's
                            altitude, or to the ground)
``recovery.main``           the vehicle's main does not open (the drogue to the ground)
``stageK.recovery.drogue``  spent stage K's drogue (K below the top stage)
``stageK.recovery.main``    spent stage K's main
``stageK.ignition``         stage K (K >= 2) does not ignite: the stage below separates at its
                            time, the stack from K up coasts on unburnt and comes down under the
                            vehicle's [recovery]; no stage above fires
``staging.separation``      no stage separates: the stack flies on as one body (the bottom
                            stage's aerodynamics, every spent stage's mass carried), the upper
                            motors firing at their times, down under the vehicle's [recovery]
==========================  ===================================================================

A campaign draws each sample's modes from its own generator, ``default_rng([S, i, STREAM])``:
a stream apart from the dispersions' ``default_rng([S, i])``, so that adding the table (or a
probability of 0) changes no dispersed value, and the draws do not depend on which worker flies
the sample, or when. A single flight (``rtraj run``) flies the modes whose probability is 1
(``rtraj run --fail MODE`` sets it).
"""

from __future__ import annotations

import re

import numpy as np

from rtraj_cli.errors import InputError

STREAM = 0x6661696C  # "fail": the failure draws' stream, beside the dispersions' [S, i]
_MODE = re.compile(r"(?:stage([1-9])\.)?recovery\.(drogue|main)|stage([1-9])\.ignition|staging\.separation")
MODES_HELP = ("recovery.drogue, recovery.main, stageK.recovery.drogue, stageK.recovery.main (a spent stage K), "
              "stageK.ignition (K >= 2), staging.separation")  # fmt: skip


def check_failures(table: dict, config) -> dict[str, float]:
    """Return a [failures] table checked against a configuration: each key a mode of this
    vehicle, each value a probability in [0, 1]; raise ValueError naming the first that is not."""
    stages = config.stage_tables
    count = len(stages)
    checked = {}
    for key, value in table.items():
        where = f"failures.{key}"
        if isinstance(value, bool) or not isinstance(value, int | float) or not 0.0 <= float(value) <= 1.0:
            raise ValueError(f"{where} = {value!r}: a failure's probability must be a number in [0, 1]")
        match = _MODE.fullmatch(key)
        if match is None:
            raise ValueError(f"{where}: no such failure mode; the modes are {MODES_HELP}")
        spent, canopy, ignition = match.group(1), match.group(2), match.group(3)
        if canopy is not None and spent is None and not config.recovery.has(canopy):
            raise ValueError(f"{where}: the vehicle's [recovery] table has no {canopy}")
        if spent is not None:
            k = int(spent)
            if k >= count:
                raise ValueError(f"{where}: stage{k} is not a spent stage of this {count}-stage vehicle "
                                 f"(its recovery is recovery.{canopy})")  # fmt: skip
            recovery = stages[k - 1].recovery
            if recovery is None or not recovery.has(canopy):
                raise ValueError(f"{where}: stage{k} has no {canopy} (its recovery table gives none)")
        if ignition is not None and not 2 <= int(ignition) <= count:
            raise ValueError(f"{where}: the stages that ignite in flight are stage2 to stage{count}"
                             if count > 1 else f"{where}: a one-stage vehicle has no stage that ignites in flight")  # fmt: skip
        if key == "staging.separation" and count == 1:
            raise ValueError(f"{where}: a one-stage vehicle has no separation")
        checked[key] = float(value)
    return checked


def flown_modes(failures: dict[str, float]) -> tuple[str, ...]:
    """Return the modes a single flight flies: those of probability 1, in the table's order."""
    return tuple(mode for mode, probability in failures.items() if probability == 1.0)


def draw_failures(failures: dict[str, float], seed: int, index: int) -> tuple[str, ...]:
    """Return the modes sample `index` of campaign `seed` flies (none where every probability is 0).

    One uniform draw per mode with a probability above 0, in the table's sorted order; the
    mode fails where the draw is below its probability."""
    modes = sorted(mode for mode, probability in failures.items() if probability > 0.0)
    if not modes:
        return ()
    draws = np.random.default_rng([seed, index, STREAM]).random(len(modes))
    return tuple(mode for mode, u in zip(modes, draws.tolist()) if u < failures[mode])


def draw_chunk_failures(failures: dict[str, float], seed: int, indices: list[int]) -> list[tuple[str, ...]]:
    """Return `draw_failures` of each of a chunk's samples: the same draws from the same
    streams, each sample's generator state worked out for the chunk at once (as the
    dispersions' are, `dispersion.draw_samples`)."""
    from rtraj_cli.vehicle.seeding import pcg64_states

    modes = sorted(mode for mode, probability in failures.items() if probability > 0.0)
    if not modes:
        return [()] * len(indices)
    limits = np.array([failures[mode] for mode in modes])
    bit_generator = np.random.PCG64()
    shared = np.random.Generator(bit_generator)
    drawn = []
    for index, state in zip(indices, pcg64_states(seed, list(indices), (STREAM,))):
        if state is None:
            rng = np.random.default_rng([seed, index, STREAM])
        else:
            bit_generator.state = state
            rng = shared
        failed = rng.random(len(modes)) < limits
        drawn.append(tuple(mode for mode, hit in zip(modes, failed.tolist()) if hit) if failed.any() else ())
    return drawn


def with_modes(raw: dict, modes: tuple[str, ...]) -> dict:
    """Return a raw configuration whose [failures] table flies exactly `modes` (each at 1)."""
    flown = dict(raw)
    if modes:
        flown["failures"] = dict.fromkeys(modes, 1.0)
    else:
        flown.pop("failures", None)
    return flown


def failure_label(modes: tuple[str, ...]) -> str:
    """Return samples.parquet's `failure` entry: the modes joined by ``+``, "" for none."""
    return "+".join(sorted(modes))


def parse_fail_option(values: list[str]) -> list[str]:
    """Return `rtraj run --fail MODE`'s overrides (``failures.MODE=1``), the modes checked by name."""
    overrides = []
    for mode in values:
        if _MODE.fullmatch(mode) is None:
            raise InputError(f"--fail {mode!r}: no such failure mode; the modes are {MODES_HELP}")
        overrides.append(f"failures.{mode}=1.0")
    return overrides
