"""Errors that the command line turns into exit statuses and one-line messages."""


class RtrajError(Exception):
    """Base of the errors rtraj reports to the user without a traceback."""

    exit_code = 1


class InputError(RtrajError):
    """Bad input: a configuration, curve or result file the user must fix (exit status 2).

    The message names the file, the key or line, and what is allowed.
    """

    exit_code = 2


class FlightError(RtrajError):
    """The flight could not be simulated (exit status 1); the message names sequence and time."""

    exit_code = 1


class RiskExceeded(RtrajError):
    """A campaign's risk is over `--max-risk` (exit status 3): the results are written."""

    exit_code = 3
