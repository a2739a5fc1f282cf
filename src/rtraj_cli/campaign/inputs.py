"""What a campaign read: the SHA-256 of every file its configuration names.

A campaign is a function of its configuration and of the files that configuration names
(thrust curves, drag curves, aerodynamics, the [wind] file): the configuration's text
holds only their paths. `input_digests` is the one place those files are digested; the
campaign records the digests when it is prepared, right after its model read the files
(`campaign.prepare`), and ``--resume`` refuses a campaign whose files hold other bytes
under the same paths (`campaign.store`).
"""

from __future__ import annotations

import hashlib
import os
import stat

from rtraj_cli.errors import InputError
from rtraj_cli.vehicle.config import CURVE_KEYS, FILE_KEYS, Config

_DIGEST_BLOCK = 1 << 20  # [bytes] read at a time


def input_files(config: Config) -> list[str]:
    """Return the paths of the files a configuration names, sorted, each once.

    The keys the model's files are read from (`io.model_inputs.read_inputs`): the
    `vehicle.config.CURVE_KEYS` of every stage and of its [aerodynamics], the `FILE_KEYS`
    of the other tables (the [wind] file).
    """
    tables = [table for stage in config.stage_tables for table in (stage, stage.aerodynamics) if table is not None]
    paths = {getattr(table, key, None) for table in tables for key in CURVE_KEYS}
    for name, keys in FILE_KEYS.items():
        for key in keys:
            value = getattr(getattr(config, name), key, None)
            paths |= set(value) if isinstance(value, list) else {value}  # a list: [range] keep_out
    return sorted(path for path in paths if isinstance(path, str))


def file_digest(path: str) -> str:
    """Return the SHA-256 of a regular file's bytes (hex), or raise InputError naming it."""
    try:
        # not blocking: a FIFO is refused here instead of waiting for a writer
        with os.fdopen(os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0)), "rb") as handle:
            if not stat.S_ISREG(os.fstat(handle.fileno()).st_mode):
                raise InputError(f"{path}: not a regular file; a campaign reads its inputs from regular files")
            digest = hashlib.sha256()
            while block := handle.read(_DIGEST_BLOCK):
                digest.update(block)
    except OSError as error:
        raise InputError(f"{path}: cannot read the file ({error.strerror or error})") from None
    return digest.hexdigest()


def input_digests(config: Config) -> dict[str, str]:
    """Return {path: SHA-256 of its bytes} of every file a configuration names (`input_files`)."""
    return {path: file_digest(path) for path in input_files(config)}
