"""Console streams and the error reporting shared by every command."""

from __future__ import annotations

import contextlib
import functools
import gc
import math
import warnings

import typer
from rich.console import Console

from rtraj_cli import interrupts
from rtraj_cli.errors import RtrajError

# No markup: rtraj prints units ("z [m]"), paths and file contents, in which rich would read
# "[m]" or "[dispersion]" as a style and drop it; nothing rtraj prints is meant as markup.
# No emoji codes either: a path such as "runs/:x:/a.toml" is a path, not a red cross.
stdout = Console(markup=False, emoji=False)
stderr = Console(stderr=True, markup=False, emoji=False)
# An error line is one line a user reads: a message quoting 10 MB of a file is cut here.
MAX_ERROR_CHARACTERS = 2_000
# Number options that take inf for "no limit" (each command checks its own ranges).
INFINITE_ALLOWED = frozenset({"flight_timeout"})
DEBUG = {"enabled": False}  # set by the --debug option
# set by cli.app.main: the process is rtraj's and ends with the command (see quick_imports)
OWN_PROCESS = {"enabled": False}


def pause_collector() -> None:
    """Pause the cyclic garbage collector until the command starts (cli.app.main).

    Parsing the command line imports pydantic (typer validates options with it): objects
    that live as long as the process, see quick_imports. The command resumes it, frozen.
    """
    OWN_PROCESS["enabled"] = True
    gc.disable()


def resume_collector() -> None:
    """Switch the collector back on, with what exists frozen, if pause_collector paused it."""
    if OWN_PROCESS["enabled"] and not gc.isenabled():
        gc.freeze()
        gc.enable()


@contextlib.contextmanager
def quick_imports():
    """Yield with the cyclic garbage collector paused, for a command's imports of its libraries.

    Importing numpy, scipy, pyarrow and the configuration's schema makes some 70,000 objects
    that live as long as the process, none of them garbage; the collector went over them
    some 200 times meanwhile, and again at each later pass: 50-70 ms of `rtraj run`. In a
    process of rtraj's own (cli.app.main) they are then frozen (``gc.freeze``: left out of
    every later pass; the process ends with the command); anywhere else, as in a test
    calling the app, the collector is only switched back on.
    """
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            if OWN_PROCESS["enabled"]:
                gc.freeze()
            gc.enable()


_PYTHON_SHOW_WARNING = warnings.showwarning


def reports_errors(command):
    """Turn rtraj's errors into one line on stderr and the exit status (1 flight, 2 input)."""

    @functools.wraps(command)
    def wrapper(*args, **kwargs):
        resume_collector()  # every command runs with the collector (a campaign makes garbage)
        try:
            _check_finite(kwargs, command)
            with warnings.catch_warnings():
                # a file read after setting something right in it (io.textfiles.InputWarning):
                # "rtraj: warning: ..." as every other warning, not Python's two lines
                warnings.showwarning = _show_warning
                result = command(*args, **kwargs)
            interrupts.check()  # one that code swallowed on the way (rtraj_cli.interrupts): status 130
            return result
        except RtrajError as error:
            if DEBUG["enabled"]:
                raise
            stderr.print(f"rtraj: error: {one_line(str(error))}", markup=False, highlight=False, soft_wrap=True)
            raise typer.Exit(error.exit_code) from None
        except KeyboardInterrupt:
            # Ctrl-C or SIGTERM outside a campaign's own handling; typer would end with
            # status 130 and not a word
            interrupts.clear()
            if DEBUG["enabled"]:
                raise
            stderr.print("rtraj: error: interrupted", markup=False, highlight=False, soft_wrap=True)
            interrupts.SAID[0] = True
            raise typer.Exit(130) from None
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


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """Print an input file's warning as rtraj's one line; any other as Python would."""
    if category.__name__ == "InputWarning":  # by name: io.textfiles is not imported at start
        warn(one_line(str(message)))
    else:
        _PYTHON_SHOW_WARNING(message, category, filename, lineno, file, line)


def one_line(message: str) -> str:
    """Return an error message as one line of at most MAX_ERROR_CHARACTERS characters."""
    line = " ".join(message.split("\n"))
    if len(line) <= MAX_ERROR_CHARACTERS:
        return line
    return f"{line[: MAX_ERROR_CHARACTERS - 40]}... ({len(line):,} characters in all)"


def option_name(command, parameter: str) -> str:
    """Return a command's parameter as the command line names it (``offset`` -> ``--offset``)."""
    import typing

    hint = typing.get_type_hints(command, include_extras=True).get(parameter)
    declared = []
    for info in getattr(hint, "__metadata__", ()):
        # under Annotated, typer takes a string first argument of Option for a name
        first = getattr(info, "default", None)
        declared += [*([first] if isinstance(first, str) and first.startswith("-") else []),
                     *(getattr(info, "param_decls", ()) or ())]  # fmt: skip
    return max(declared, key=len, default=parameter.upper())


def _check_finite(values: dict, command) -> None:
    """Raise InputError for a number option that is inf or NaN: the configuration's keys
    are held to the same. An option where inf means no limit (INFINITE_ALLOWED) is left to
    its command, whose message says what it allows ("0 or inf for no limit")."""
    from rtraj_cli.errors import InputError

    for name, value in values.items():
        if not isinstance(value, float) or math.isfinite(value) or name in INFINITE_ALLOWED:
            continue
        raise InputError(f"{option_name(command, name)}: must be a finite number, got {value:g}")


def say(message: str) -> None:
    """Print one line of plain text on stdout: no markup, no highlighting, never wrapped.

    Paths may hold brackets that rich would take for markup, and a line wrapped at the
    terminal width is no longer one line for ``grep`` in a batch script.
    """
    stdout.print(message, markup=False, highlight=False, soft_wrap=True)


def warn(message: str) -> None:
    """Print one warning line on stderr."""
    stderr.print(f"rtraj: warning: {message}", markup=False, highlight=False, soft_wrap=True)


def warm_up_kernel(model) -> None:
    """Compile the flight kernel (or load numba's cache) by flying `model` once, before a
    command's clock starts: its figures then time the work, not the loading (aim, hazard, window)."""
    from rtraj_cli.errors import FlightError
    from rtraj_cli.flight.kernel import ensure_compiled
    from rtraj_cli.flight.simulate import simulate

    ensure_compiled()
    with contextlib.suppress(FlightError):  # the flight's failure is the command's business
        simulate(model, "compiled", trajectory=False)


def solver_choice(solver: str, quiet: bool, what: str) -> str:
    """Return the engine of `--solver auto|compiled|reference`: auto is compiled where numba is
    installed, else reference with a warning naming `what` flies there (montecarlo, fit)."""
    from rtraj_cli.errors import InputError

    if solver not in ("auto", "compiled", "reference"):
        raise InputError(f"--solver: must be auto, compiled or reference, got {solver!r}")
    if solver == "reference":
        return solver
    from rtraj_cli.flight import kernel

    if kernel.numba is None:
        if solver == "compiled":
            raise InputError(kernel.NUMBA_MISSING)
        if not quiet:
            warn(f"numba is not installed: {what} flies on the reference solver (pip install 'rtraj[fast]')")
        return "reference"
    return "compiled"
