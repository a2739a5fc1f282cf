"""Output locations checked before any work: one line naming the path and what is wrong.

Every command that writes (run, montecarlo, plot, compare, table --csv, atmosphere
--csv, wind --csv) checks its output paths here first, so that a flight or a campaign is
never computed only to end at a path it cannot write: an existing file given as a
directory, a path under a regular file, a directory given as a file, a directory without
write permission, or an entry of the result set that is not rtraj's (a directory named
summary.json, a user's folder named plots/).
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path

from rtraj_cli.errors import InputError
from rtraj_cli.io.result_sets import SetSpec, foreign_entries


def writable(directory: Path) -> bool:
    """Return whether this process may create and rename entries in ``directory``."""
    return os.access(directory, os.W_OK | os.X_OK)


def _nearest_existing(path: Path) -> Path:
    """Return the path itself or its nearest ancestor that exists (or is a symbolic link)."""
    for candidate in (path, *path.parents):
        if candidate.is_symlink() or candidate.exists():
            return candidate
    return Path(".")


def _check_creatable(path: Path, option: str) -> None:
    """Raise InputError unless ``path`` (absent) can be created: its ancestors allow it."""
    existing = _nearest_existing(path.parent)
    if not existing.is_dir():
        what = "a broken symbolic link" if existing.is_symlink() and not existing.exists() else "a file"
        raise InputError(f"{option} {path}: cannot be created: {existing} is {what}, not a directory")
    if not writable(existing):
        raise InputError(f"{option} {path}: cannot be created: {existing} is not writable")


def check_output_file(path: str | Path, option: str) -> Path:
    """Return ``path`` as a Path once it can be written as a file, or raise InputError.

    An existing file is replaced (atomically, through a temporary in its directory).
    """
    path = Path(path)
    try:
        if path.is_dir():
            raise InputError(f"{option} {path}: is a directory; give a file name")
        if path.is_symlink() and not path.exists():
            raise InputError(f"{option} {path}: is a broken symbolic link")
        if path.exists() and not writable(path.parent):
            raise InputError(f"{option} {path}: its directory {path.parent} is not writable")
        if not path.exists():
            _check_creatable(path, option)
    except OSError as error:  # a name too long, a loop of symbolic links
        raise InputError(f"{option} {path}: {error.strerror or error}") from None
    return path


def check_output_dir(
    path: str | Path, option: str, spec: SetSpec | None = None, writes: Iterable[str] = ()
) -> Path:
    """Return ``path`` as a Path once it can take a result set, or raise InputError.

    spec : the result set written there (rtraj_cli.io.result_sets); writes : the names of
    its entries this command writes. Each of those already in the directory must be
    rtraj's own (a file where rtraj writes a file, a directory of rtraj's files where it
    writes a directory): the set replaces them. Other entries are the user's and stay.
    """
    path = Path(path)
    try:
        if path.exists() and not path.is_dir():
            raise InputError(f"{option} {path}: exists and is not a directory; give a directory")
        if path.is_symlink() and not path.exists():
            raise InputError(f"{option} {path}: is a broken symbolic link")
        if not path.exists():
            _check_creatable(path, option)
            return path
        if not writable(path):
            raise InputError(f"{option} {path}: the directory is not writable")
        if spec is not None:
            for name in writes:
                entry = path / name
                if not (entry.exists() or entry.is_symlink()):
                    continue
                problem = foreign_entries(entry, spec.entry(name))
                if problem:
                    kind = spec.entry(name)
                    what = "a file" if kind == "file" else "a directory of its own files"
                    raise InputError(
                        f"{option} {path}: {entry} is not rtraj's ({problem[0]}); rtraj writes "
                        f"{what} there: move it, or give another directory"
                    )
    except OSError as error:
        raise InputError(f"{option} {path}: {error.strerror or error}") from None
    return path
