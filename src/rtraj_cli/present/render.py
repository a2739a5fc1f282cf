"""Figures rendered to PNG files on every core: the plots of `rtraj plot` and `rtraj run`.

Rendering is matplotlib's text layout and Agg drawing, single-threaded Python that holds
the GIL (a flight's nine figures take about 2 s on one core). The figures are independent, so
the work is shared with a forked copy of the drawing process, which has matplotlib, the
fonts and the results already loaded (a fork costs a few milliseconds; a spawned process
would import everything again). The jobs' numbers wait in a pipe, one byte each, most
costly first: a process takes the next job by reading one byte (a pipe hands each byte to
one reader), and reports each file it wrote, atomically, on another pipe. The pictures are
the same as those of one process. If the forked process fails or is killed, the process
that forked it draws what it did not finish; where there is no fork (Windows, macOS's
default) or one core, everything is drawn in one process.

`rtraj plot` starts its drawing processes before it parses its command line
(present/renderer.py); they use `draw_shared` below.
"""

from __future__ import annotations

import gc
import os
import signal
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

MAX_PROCESSES = 2
"""Processes that draw at once: this one and one forked copy (more gave nothing for nine figures)."""

Jobs = Sequence[tuple[Path, Callable[[Path], None]]]


def parallel(count: int = 2) -> bool:
    """Return whether `count` jobs are drawn on two processes here (Linux, two cores, not
    RTRAJ_PLOT_PROCESSES=1)."""
    if count < 2 or sys.platform != "linux" or os.environ.get("RTRAJ_PLOT_PROCESSES") == "1":
        return False
    try:
        cores = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        cores = os.cpu_count() or 1
    return min(MAX_PROCESSES, cores) >= 2


def render_files(jobs: Jobs) -> None:
    """Run write(path) into each path atomically, the jobs in their order of priority.

    jobs : (path, write) pairs, the costliest first; write renders one file at the given
    (temporary) path.
    """
    from rtraj_cli.io.results import write_atomic  # here: the renderer imports this module first

    if not parallel(len(jobs)):
        for path, write in jobs:
            write_atomic(path, write)
        return
    claims = _claims(len(jobs))
    reports, report = os.pipe()
    done: set[int] = set()
    # What is loaded so far (matplotlib, the results) lives until the end: out of the
    # collector's sight, its collections in either process neither walk those objects nor
    # write to their pages, which the fork shares until one of the two writes there
    gc.freeze()
    try:
        helper = _fork_drawer(jobs, claims, report)
        os.close(report)
        report = -1
        try:
            _draw_claimed(jobs, claims, done.add)
        except BaseException:
            _stop(helper)  # interrupted or failed here: the copy's work is not wanted
            raise
        done.update(read_to_end(reports))  # until the copy has ended
        os.waitpid(helper, 0)
    finally:
        for fd in (claims, reports, report):
            if fd >= 0:
                os.close(fd)
        gc.unfreeze()
    for index, (path, write) in enumerate(jobs):
        if index not in done:  # the copy failed on it (its error is its own): draw it here
            write_atomic(path, write)


def draw_shared(jobs: Jobs, report: int) -> None:
    """Draw the jobs on this process and a forked copy, both writing each finished job's
    number, one byte, to the pipe ``report``; return when both are done."""
    claims = _claims(len(jobs))
    helper = _fork_drawer(jobs, claims, report)
    try:
        _draw_claimed(jobs, claims, lambda index: os.write(report, bytes([index])))
    finally:
        os.waitpid(helper, 0)
        os.close(claims)


def read_to_end(fd: int) -> bytes:
    """Return what a pipe holds until every process writing to it has closed it."""
    chunks = []
    while chunk := os.read(fd, 65536):
        chunks.append(chunk)
    return b"".join(chunks)


def _claims(count: int) -> int:
    """Return the read end of a pipe holding the job numbers 0..count-1, one byte each."""
    if count > 255:
        raise ValueError(f"{count} jobs: at most 255 fit in a byte each")
    claims, fill = os.pipe()
    os.write(fill, bytes(range(count)))  # far below a pipe's capacity
    os.close(fill)
    return claims


def _draw_claimed(jobs: Jobs, claims: int, done: Callable[[int], object]) -> None:
    from rtraj_cli.io.results import write_atomic

    while byte := os.read(claims, 1):
        path, write = jobs[byte[0]]
        write_atomic(path, write)
        done(byte[0])


def _fork_drawer(jobs: Jobs, claims: int, report: int) -> int:
    """Fork a process that draws claimed jobs and reports each on ``report``; return its pid."""
    pid = os.fork()
    if pid:
        return pid
    status = 1
    try:
        # terminated: unwind, so that write_atomic removes its temporary file
        signal.signal(signal.SIGTERM, lambda signum, frame: sys.exit(1))
        _draw_claimed(jobs, claims, lambda index: os.write(report, bytes([index])))
        status = 0
    except BaseException:  # drawn again, and reported, by the process that forked this one
        pass
    finally:
        os._exit(status)  # no traceback, and none of the forking process's own unwinding


def _stop(pid: int) -> None:
    try:
        os.kill(pid, signal.SIGTERM)
    except ProcessLookupError:
        pass
    os.waitpid(pid, 0)
