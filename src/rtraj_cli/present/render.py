"""Figures rendered to PNG files on every core: the plots of `rtraj plot` and `rtraj run`.

Rendering is matplotlib's text layout and Agg drawing, single-threaded Python that holds
the GIL (a flight's nine figures take about 2 s on one core). The figures are independent, so
the work is shared with a forked copy of this process, which has matplotlib, the fonts and
the results already loaded (a fork costs a few milliseconds; a spawned process would
import everything again). Each process takes the next figure not yet claimed, most costly
first, and writes it atomically; the pictures are the same as those of one process. If the
forked process fails or is killed, this one draws what it did not finish; where there is
no fork (Windows, macOS's default) or one core, everything is drawn here.
"""

from __future__ import annotations

import gc
import multiprocessing
import os
import signal
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from rtraj_cli.io.results import write_atomic

MAX_PROCESSES = 2
"""Processes that draw at once: this one and one forked copy (more gave nothing for nine figures)."""


def _processes(count: int) -> int:
    if count < 2 or sys.platform != "linux" or os.environ.get("RTRAJ_PLOT_PROCESSES") == "1":
        return 1
    try:
        cores = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        cores = os.cpu_count() or 1
    return max(1, min(MAX_PROCESSES, cores, count))


def render_files(jobs: Sequence[tuple[Path, Callable[[Path], None]]]) -> None:
    """Run write(path) into each path atomically, the jobs in their order of priority.

    jobs : (path, write) pairs, the costliest first; write renders one file at the given
    (temporary) path.
    """
    if _processes(len(jobs)) == 1:
        for path, write in jobs:
            write_atomic(path, write)
        return
    context = multiprocessing.get_context("fork")
    claimed = context.Value("i", 0)  # the next job to take, shared by both processes
    done = context.Array("b", len(jobs))  # 1 where a job's file is written

    def take() -> int:
        with claimed.get_lock():
            index = claimed.value
            claimed.value += 1
        return index

    def work() -> None:
        while (index := take()) < len(jobs):
            path, write = jobs[index]
            write_atomic(path, write)
            done[index] = 1

    def helper_work() -> None:
        # terminated: unwind, so that write_atomic removes its temporary file
        signal.signal(signal.SIGTERM, lambda signum, frame: sys.exit(1))
        try:
            work()
        except BaseException:  # drawn again, and reported, by this process
            os._exit(1)  # no traceback from the copy: this process reports the error once

    helper = context.Process(target=helper_work, daemon=True)
    # What is loaded so far (matplotlib, the results) lives until the end: out of the
    # collector's sight, its collections in either process neither walk those objects nor
    # write to their pages, which the fork shares until one of the two writes there
    gc.freeze()
    helper.start()
    try:
        work()
    except BaseException:
        helper.terminate()  # interrupted or failed here: the copy's work is not wanted
        raise
    finally:
        helper.join()
        gc.unfreeze()
    for index, (path, write) in enumerate(jobs):
        if not done[index]:  # the helper failed on it (its error is its own): draw it here
            write_atomic(path, write)
