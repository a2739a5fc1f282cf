"""Console streams and the error reporting shared by every command."""

from __future__ import annotations

import functools

import typer
from rich.console import Console

from rtraj_cli.errors import RtrajError

# No markup: rtraj prints units ("z [m]"), paths and file contents, in which rich would read
# "[m]" or "[dispersion]" as a style and drop it; nothing rtraj prints is meant as markup.
stdout = Console(markup=False)
stderr = Console(stderr=True, markup=False)
DEBUG = {"enabled": False}  # set by the --debug option


def reports_errors(command):
    """Turn rtraj's errors into one line on stderr and the exit status (1 flight, 2 input)."""

    @functools.wraps(command)
    def wrapper(*args, **kwargs):
        try:
            return command(*args, **kwargs)
        except RtrajError as error:
            if DEBUG["enabled"]:
                raise
            stderr.print(f"rtraj: error: {error}", markup=False, highlight=False, soft_wrap=True)
            raise typer.Exit(error.exit_code) from None
        except OSError as error:
            # a path the readers' own checks did not foresee (a name too long, a loop of
            # links, a full disk): still one line naming the file, exit 2
            if DEBUG["enabled"]:
                raise
            where = error.filename if error.filename is not None else "a file"
            stderr.print(f"rtraj: error: {where}: {error.strerror or error}", markup=False,
                         highlight=False, soft_wrap=True)  # fmt: skip
            raise typer.Exit(2) from None

    return wrapper


def say(message: str) -> None:
    """Print one line of plain text on stdout: no markup, no highlighting, never wrapped.

    Paths may hold brackets that rich would take for markup, and a line wrapped at the
    terminal width is no longer one line for ``grep`` in a batch script.
    """
    stdout.print(message, markup=False, highlight=False, soft_wrap=True)


def warn(message: str) -> None:
    """Print one warning line on stderr."""
    stderr.print(f"rtraj: warning: {message}", markup=False, highlight=False, soft_wrap=True)
