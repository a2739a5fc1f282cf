"""Result sets replaced as a whole: written aside, then swapped in, never seen mixed.

A result set is what one command writes into one directory: ``rtraj run``'s four files
and its ``plots/``, a campaign's samples.parquet, dispersion.json, ``trajectories/`` and
``plots/``, the figures of ``rtraj plot``, the comparison of ``rtraj compare``. Its new
files are written into a fresh hidden staging directory beside the target (or inside it
when the parent is not writable), then put in place with Ctrl-C and SIGTERM held back:

- the target does not exist, or holds nothing but rtraj's set: the staging directory
  and the target are exchanged in one step (Linux ``renameat2(RENAME_EXCHANGE)``; else
  two renames), and the old set, now in the staging directory, is removed;
- the target holds other files too (the user's): each entry of the old set is moved
  aside and the new one moved in, entry by entry; the user's files stay where they are.

A reader therefore sees the old set or the new one, never a mix; an interruption while
writing leaves the old set and removes the staging directory; one during the swap is
held until the swap is done. What a killed process (SIGKILL) leaves behind, hidden
``.NAME.rtraj-new-PID-*`` directories and ``.FILE.PID.*.tmp`` files, is removed by the next
command writing there once process PID is gone (see docs/outputs.md).

The names of the result files are here (the sets themselves in ``rtraj_cli.io.results``
and ``rtraj_cli.campaign.store``), and how an earlier flight or campaign is told from a
user's files of the same names (``is_flight_set``, ``is_campaign_set``); no pyarrow here,
since every command that writes checks its outputs against them first.
"""

from __future__ import annotations

import contextlib
import ctypes
import errno
import fnmatch
import json
import os
import re
import secrets
import shutil
import signal
import stat
import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

NEW, OLD = "rtraj-new", "rtraj-old"
# .NAME.rtraj-new-PID-TOKEN beside the target, .rtraj-old-PID-TOKEN inside it
_STAGING = re.compile(r"^\.(?:(?P<name>.+)\.)?(?P<kind>rtraj-new|rtraj-old)-(?P<pid>\d+)-\w+$")
# write_atomic's temporaries: .FILE.PID.RANDOM.tmp (.FILE.RANDOM.tmp before rtraj 0.1.1)
_TEMPORARY = re.compile(r"^\.(?P<name>.+?)\.(?:(?P<pid>\d+)\.)?[\w-]+\.tmp$")


@dataclass(frozen=True)
class SetSpec:
    """The entries of a result set: file names and directories (each a set), as patterns.

    recognise : whether a directory holds an earlier set of this kind, for a set whose
    names a user's own files may bear (a summary.json, a flight.csv): a directory that is
    not one may hold no entry of the set's names (``io.output_paths.check_output_dir``).
    None: an entry of the set's name and type is taken for rtraj's (a plots/ of figures).
    what : the set, as messages name it.
    """

    files: tuple[str, ...] = ()
    dirs: dict[str, SetSpec] = field(default_factory=dict)
    recognise: Callable[[Path], bool] | None = None
    what: str = "an rtraj result set"

    def entry(self, name: str) -> str | SetSpec | None:
        """Return "file", the SetSpec of a directory, or None for a name not in the set."""
        if any(fnmatch.fnmatchcase(name, pattern) for pattern in self.files):
            return "file"
        for pattern, spec in self.dirs.items():
            if fnmatch.fnmatchcase(name, pattern):
                return spec
        return None


def is_temporary(name: str, spec: SetSpec | None = None) -> bool:
    """Return whether an entry's name is one of rtraj's temporaries in a directory of ``spec``.

    A staging directory, or write_atomic's ``.FILE.PID.XXXX.tmp`` of a file of the set
    (a user's own ``.notes.tmp`` is not rtraj's).
    """
    if _STAGING.match(name):
        return True
    temporary = _TEMPORARY.match(name)
    return bool(temporary and spec is not None and spec.entry(temporary["name"]) == "file")


def foreign_entries(path: Path, kind: str | SetSpec | None) -> list[str]:
    """Return what at ``path`` is not rtraj's for an entry of that kind ([] if all is)."""
    if kind is None:
        return [f"{path.name} is not part of rtraj's results"]
    if path.is_symlink():
        return [f"{path} is a symbolic link"]
    if kind == "file":
        return [] if path.is_file() else [f"{path} is a directory" if path.is_dir() else f"{path} is not a file"]
    if not path.is_dir():
        return [f"{path} is a file"]
    found = []
    for child in sorted(path.iterdir()):
        if is_temporary(child.name, kind):
            continue
        child_kind = kind.entry(child.name)
        found += foreign_entries(child, child_kind) if child_kind else [f"{child} is not rtraj's"]
    return found


def named_entries(directory: Path, spec: SetSpec) -> list[str]:
    """Return the names of a directory's entries that are names of the set (temporaries aside)."""
    return sorted(child.name for child in directory.iterdir()
                  if spec.entry(child.name) is not None and not is_temporary(child.name, spec))  # fmt: skip


def only_ours(directory: Path, spec: SetSpec) -> bool:
    """Return whether a directory holds nothing but entries of the set (and temporaries)."""
    return not foreign_entries(directory, spec)


# ---------------------------------------------------------------------------- the sets

TRAJECTORY_FILE = "trajectory.parquet"
EVENTS_FILE = "events.parquet"
SUMMARY_FILE = "summary.json"
# the resolved configuration: a name no one gives a configuration of their own, so that
# `rtraj run config.toml -o .` writes beside it (docs/outputs.md)
CONFIG_FILE = "resolved_config.toml"
# its name in the result sets of earlier versions: read there, never written nor replaced
# (it may be the configuration a user flies, so it is no entry of RUN_SET)
LEGACY_CONFIG_FILE = "config.toml"
REPORT_FILE = "report.html"  # rtraj report's (run --report, montecarlo --report)
HAZARD_FILE = "hazard.json"  # rtraj hazard -o DIR's, shown by the report of DIR
# rtraj montecarlo's (rtraj_cli.campaign.store, rtraj_cli.campaign.run)
SAMPLES_FILE = "samples.parquet"
DISPERSION_FILE = "dispersion.json"
TRAJECTORIES_DIR = "trajectories"  # a campaign's per-sample trajectories (campaign.store)
PLOTS_DIR = "plots"
COMPARE_DIR = "compare"
# The files the commands read back: no command writes over one of an earlier set
DATA_FILES = (TRAJECTORY_FILE, EVENTS_FILE, SUMMARY_FILE, CONFIG_FILE, LEGACY_CONFIG_FILE, SAMPLES_FILE,
              DISPERSION_FILE)  # fmt: skip
# rtraj's summary.json and dispersion.json are kilobytes: a larger file is not read to tell
RECOGNISED_JSON_BYTES = 2**24


def _version_in(path: Path, key: str) -> bool:
    """Return whether ``path`` is a small JSON object with rtraj's version, a text, at ``key``."""
    try:
        if not path.is_file() or path.stat().st_size > RECOGNISED_JSON_BYTES:
            return False
        content = json.loads(path.read_bytes())
    except (OSError, ValueError, RecursionError):  # UnicodeDecodeError is a ValueError
        return False
    return isinstance(content, dict) and isinstance(content.get(key), str)


def is_hazard_file(path: Path) -> bool:
    """Return whether ``path`` is a hazard.json that `rtraj hazard` wrote (its "kind" and "version")."""
    try:
        if not _version_in(path, "version"):
            return False
        return json.loads(path.read_bytes()).get("kind") == "rtraj hazard"
    except (OSError, ValueError, RecursionError):
        return False


def is_flight_set(directory: Path) -> bool:
    """Return whether a directory holds an `rtraj run` result set: a trajectory.parquet
    beside a summary.json with rtraj's "version" (as every version wrote them)."""
    try:
        return (directory / TRAJECTORY_FILE).is_file() and _version_in(directory / SUMMARY_FILE, "version")
    except OSError:
        return False


def is_campaign_set(directory: Path) -> bool:
    """Return whether a directory holds an `rtraj montecarlo` result set: a samples.parquet
    beside a dispersion.json with rtraj's "rtraj_version"."""
    try:
        return (directory / SAMPLES_FILE).is_file() and _version_in(directory / DISPERSION_FILE, "rtraj_version")
    except OSError:
        return False


def result_paths(directory: Path) -> list[Path]:
    """Return the paths of the result files (and directory) a flight or campaign in
    ``directory`` has or may have: those the commands read back."""
    return [directory / name for name in (*DATA_FILES, TRAJECTORIES_DIR)]


def result_files(directory: Path) -> list[Path]:
    """Return result_paths of ``directory`` if it holds a flight or a campaign, else []."""
    return result_paths(directory) if is_flight_set(directory) or is_campaign_set(directory) else []


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def remove_stale(target: Path, spec: SetSpec) -> None:
    """Remove what killed rtraj processes left at ``target``: staging directories, temporaries.

    Only names of rtraj's own patterns, of processes no longer running. An old set moved
    aside by a process killed between its two renames is put back when the target is
    missing.
    """
    places = [(target.parent, target.name)]
    if target.is_dir() and not target.is_symlink():
        places.append((target, None))
    for directory, name in places:
        try:
            children = list(directory.iterdir())
        except OSError:
            continue
        for child in children:
            match = _STAGING.match(child.name)
            if match and match["name"] == name and not _alive(int(match["pid"])):
                if match["kind"] == OLD and name is not None and not target.exists():
                    with contextlib.suppress(OSError):
                        os.rename(child, target)
                        continue
                shutil.rmtree(child, ignore_errors=True)
                continue
            temporary = _TEMPORARY.match(child.name)
            if (
                name is None
                and temporary
                and spec.entry(temporary["name"]) == "file"
                and not (temporary["pid"] and _alive(int(temporary["pid"])))
            ):
                with contextlib.suppress(OSError):
                    child.unlink()


@contextlib.contextmanager
def held_signals():
    """Yield with SIGINT and SIGTERM held back; deliver one that came after the block.

    The swap of a set is a few renames: stopping between two of them would leave a mix.
    Only the main thread can set handlers; elsewhere the block runs unguarded.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []
    previous = {}
    for number in (signal.SIGINT, signal.SIGTERM):
        previous[number] = signal.signal(number, lambda signum, frame: caught.append(signum))
    try:
        yield
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler)
        if caught:
            handler = previous[caught[0]]
            if callable(handler):
                handler(caught[0], None)
            elif handler == signal.SIG_DFL:
                os.kill(os.getpid(), caught[0])


def _exchange(a: Path, b: Path) -> bool:
    """Swap two paths in one step (Linux renameat2 RENAME_EXCHANGE); False where unsupported."""
    try:
        function = ctypes.CDLL(None, use_errno=True).renameat2
    except (AttributeError, OSError):
        return False
    at_fdcwd, rename_exchange = -100, 2
    if function(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0:
        return True
    code = ctypes.get_errno()
    if code in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP, errno.EOPNOTSUPP, errno.EPERM):
        return False
    raise OSError(code, os.strerror(code), str(b))


def _token() -> str:
    return f"{os.getpid()}-{secrets.token_hex(4)}"


class ResultSet:
    """A result set being written: ``staging`` to write into, ``commit`` to put it in place.

    Used as a context manager; leaving it without ``commit`` (an error, Ctrl-C) removes
    the staging directory and leaves the target as it was.

    merge : names of directories whose entries are added to the target's (a resumed
    campaign's trajectories/, which keeps those of its earlier samples) instead of the
    directory being replaced.
    """

    def __init__(self, target: str | Path, spec: SetSpec, merge: tuple[str, ...] = ()):
        self.target = Path(target)
        self.spec = spec
        self.merge = merge
        self.staging: Path | None = None
        self.committed = False

    def __enter__(self) -> ResultSet:
        remove_stale(self.target, self.spec)
        parent = self.target.parent
        parent.mkdir(parents=True, exist_ok=True)
        if os.access(parent, os.W_OK | os.X_OK) or not self.target.is_dir():
            self.staging = parent / f".{self.target.name}.{NEW}-{_token()}"
        else:  # a writable directory in a read-only one: stage inside it
            self.staging = self.target / f".{NEW}-{_token()}"
        self.staging.mkdir()
        return self

    def __exit__(self, *exc) -> None:
        if self.staging is not None and self.staging.exists():
            shutil.rmtree(self.staging, ignore_errors=True)

    def commit(self) -> None:
        """Put the staged set in place of the target's set (see the module's docstring)."""
        assert self.staging is not None, "commit() inside the with block"
        old = None
        try:
            with held_signals():  # a signal that came meanwhile is delivered at its end
                if not self.target.exists():
                    os.rename(self.staging, self.target)
                elif (
                    self.staging.parent == self.target.parent
                    and not self.merge
                    and only_ours(self.target, self.spec)
                ):
                    # the directory itself is replaced: keep its permissions
                    os.chmod(self.staging, stat.S_IMODE(self.target.stat().st_mode))
                    if _exchange(self.staging, self.target):
                        old = self.staging  # the exchange left the old set there
                    else:
                        old = self.target.parent / f".{self.target.name}.{OLD}-{_token()}"
                        os.rename(self.target, old)
                        try:
                            os.rename(self.staging, self.target)
                        except BaseException:
                            os.rename(old, self.target)
                            old = None
                            raise
                else:
                    old = self._swap_entries()
                self.committed = True
        finally:
            if self.committed and old is not None:
                shutil.rmtree(old, ignore_errors=True)

    def _swap_entries(self) -> Path:
        """Move the old set's entries aside and the new ones in; undo all on an error."""
        old = self.target / f".{OLD}-{_token()}"
        old.mkdir()
        moves: list[tuple[Path, Path]] = []

        def move(source: Path, destination: Path) -> None:
            os.rename(source, destination)
            moves.append((source, destination))

        try:
            new_names = {child.name for child in self.staging.iterdir()}
            for entry in sorted(self.target.iterdir()):
                kind = self.spec.entry(entry.name)
                if kind is None or is_temporary(entry.name, self.spec):
                    continue
                if entry.name in self.merge and entry.name in new_names:
                    continue
                if foreign_entries(entry, kind):
                    if entry.name in new_names:
                        raise FileExistsError(errno.EEXIST, "not rtraj's, in the way of its results", str(entry))
                    continue  # the user's, of a name the new set does not write: it stays
                move(entry, old / entry.name)
            for name in sorted(new_names):
                source, destination = self.staging / name, self.target / name
                if name in self.merge and destination.is_dir():
                    (old / name).mkdir(exist_ok=True)
                    for child in sorted(source.iterdir()):
                        if (destination / child.name).exists():
                            move(destination / child.name, old / name / child.name)
                        move(child, destination / child.name)
                    continue
                move(source, destination)
        except BaseException:
            for source, destination in reversed(moves):
                with contextlib.suppress(OSError):
                    os.rename(destination, source)
            # rmdir, not rmtree: should an entry fail to move back, it stays in `old`
            for directory in [*sorted(old.iterdir(), reverse=True), old] if old.is_dir() else []:
                with contextlib.suppress(OSError):
                    directory.rmdir()
            raise
        return old
