"""The ``rtraj`` console script: for ``rtraj plot``, the drawing processes first, then the
command line (cli.app).

Nothing heavy is imported here before the renderer is forked (present/renderer.py says why):
the command's name is the first argument that is not an option.
"""

from __future__ import annotations

import gc
import sys


def command_name(argv: list[str]) -> str | None:
    """Return the subcommand of an ``rtraj`` argument list, or None if it names none."""
    return next((arg for arg in argv if not arg.startswith("-")), None)


def main() -> None:
    """Entry point of the ``rtraj`` console script and of ``python -m rtraj_cli``."""
    # the collector paused from the first import on (cli.console.pause_collector says why):
    # typer's and rich's imports alone made some 30 passes of it, 5-8 ms of every command
    gc.disable()
    if command_name(sys.argv[1:]) == "plot":
        from rtraj_cli.present import renderer

        renderer.start()
    from rtraj_cli.cli.app import main as run_command_line

    run_command_line()
