"""`rtraj plot`'s drawing processes, started with the command itself.

Half a second of `rtraj plot` goes by before it can draw: the command line's imports
(typer, rich, pydantic) and parsing, then numpy, pyarrow and matplotlib. The drawing needs
only the second part. So when the command is ``plot``, the console script
(``rtraj_cli.cli.start``) first forks a renderer, which imports matplotlib and the
figures on the other core while the command line is parsed, and waits for its job. The
command checks its arguments, reads the flight, opens the plot set (io.result_sets) and
sends the job: the results, the staging directory, the sequences and the angle unit. The
renderer reads the results itself and draws the figures with a forked copy of itself
(render.draw_shared), each reporting the figures it wrote; the command waits for both,
draws itself whatever they did not write (so that an error is reported as its own), then
puts the set in place. Anything else (a campaign, an error, --help) closes the job pipe,
and the renderer ends.

The renderer is a process group of its own, with nothing on the terminal (its output goes
to /dev/null): Ctrl-C is the command's, which then stops the group and waits until both
drawers are gone before the staging directory is removed. About 0.1 s of a 1.5 s
`rtraj plot` on two cores (docs/tables-and-plots.md, Speed).
"""

from __future__ import annotations

import gc
import json
import os
import signal
import sys
from pathlib import Path

_STARTED: dict[str, int] = {}  # pid, job (the write end of its job pipe), reports


def start() -> None:
    """Fork the renderer, where two processes can draw (render.parallel); else do nothing."""
    from rtraj_cli.present import render

    if _STARTED or not render.parallel():
        return
    job_read, job = os.pipe()
    reports, report = os.pipe()
    pid = os.fork()
    if pid == 0:
        os.close(job)
        os.close(reports)
        _serve(job_read, report)
    os.close(job_read)
    os.close(report)
    try:
        os.setpgid(pid, pid)  # here too: whichever of the two runs first
    except OSError:  # it has already set it, or ended
        pass
    _STARTED.update(pid=pid, job=job, reports=reports)


def dismiss() -> None:
    """Tell the renderer there is no job (it ends); nothing if none was started."""
    if _STARTED:
        os.close(_STARTED.pop("job"))
        os.close(_STARTED.pop("reports"))
        _STARTED.clear()


def draw(results: Path, staging: Path, sequences: tuple[int, int], angle_unit: str) -> tuple[int, set[int]] | None:
    """Have the renderer draw a flight's figures into ``staging`` (present.plots.plot_jobs);
    return how many figures there are and the numbers of those it wrote, in
    figure_index.DRAWING_ORDER, or None when no renderer was started or it failed first."""
    if not _STARTED:
        return None
    pid, job, reports = _STARTED.pop("pid"), _STARTED.pop("job"), _STARTED.pop("reports")
    from rtraj_cli.present.render import read_to_end

    spec = {"results": str(results), "staging": str(staging), "sequences": list(sequences),
            "angle_unit": angle_unit}  # fmt: skip
    try:
        try:
            os.write(job, json.dumps(spec).encode())  # far below a pipe's capacity: no wait
        finally:
            os.close(job)
        written = read_to_end(reports)  # until both drawers have ended
        os.waitpid(pid, 0)
    except BaseException:  # interrupted: stop the drawers, and wait until they are gone
        try:
            os.killpg(pid, signal.SIGTERM)
        except ProcessLookupError:
            pass
        read_to_end(reports)
        os.waitpid(pid, 0)
        raise
    finally:
        os.close(reports)
    if not written:
        return None
    return written[0], set(written[1:])


def _serve(job: int, report: int) -> None:
    """The renderer: import, wait for the job, draw it, end (never returns)."""
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # the command's, see the module's docstring
        os.setpgid(0, 0)
        null = os.open(os.devnull, os.O_RDWR)
        for fd in (0, 1, 2):  # nor holds the command's output pipes open after it has ended
            os.dup2(null, fd)
        gc.disable()  # the imports make objects that live until the end (cli.console.quick_imports)
        from rtraj_cli.io.results import read_results
        from rtraj_cli.present import plots, render

        given = render.read_to_end(job)
        if not given:
            return
        spec = json.loads(given)
        sequences = (int(spec["sequences"][0]), int(spec["sequences"][1]))
        jobs = plots.plot_jobs(read_results(spec["results"]), Path(spec["staging"]), sequences, spec["angle_unit"])
        os.write(report, bytes([len(jobs)]))
        gc.freeze()
        gc.enable()
        # terminated: unwind, so that write_atomic removes its temporary file
        signal.signal(signal.SIGTERM, lambda signum, frame: sys.exit(1))
        if jobs:
            with plots.drawing():
                render.draw_shared(jobs, report)
    except BaseException:  # the command draws what is missing, and reports its error itself
        pass
    finally:
        os._exit(0)
