"""Calibration (`rtraj fit`): the configuration's keys that make its flight fly the log.

`fit(config, log, keys, ...)` varies the keys (`fit_keys`) to minimise the sum of squares
of the altitude misfit between the flight and the log (`fit_residuals`: the ascent, and
for a canopy's keys the descent under it), every evaluation a real flight of either
engine, with scipy's `least_squares` (trust-region reflective, within the schema's
bounds). The keys are solved for scaled by their start values (x = u * |start|, or 1 for
a start of 0), so that the finite-difference step (DIFF_STEP, relative) is a thousandth of
each key's value whatever its unit; the compiled engine is deterministic, so the
differences are clean.

The standard errors are the fit's own: the covariance s^2 (J^T J)^-1 from the Jacobian J
at the solution, s^2 = RSS / (m - n - c) (m rows, n keys, c canopies each with its time shift),
taken by the singular value decomposition so that a key the log does not determine is
named instead of given an infinite error. They say how well the log's rows fix the keys
if the model is right and the rows' errors independent; a model error (a drag curve of
the wrong shape) is not in them, and the misfit after the fit shows its size.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rtraj_cli.analysis.fit_keys import FitKey
from rtraj_cli.analysis.fit_residuals import FlightCurve, LogTarget, log_target, residuals
from rtraj_cli.analysis.flight_log_events import flight_from_log
from rtraj_cli.errors import FlightError, InputError, RtrajError
from rtraj_cli.flight.characteristics import FlightResults
from rtraj_cli.flight.simulate import simulate
from rtraj_cli.io.flight_logs.record import FlightLog
from rtraj_cli.io.model_inputs import load_model
from rtraj_cli.vehicle.config import Config
from rtraj_cli.vehicle.config_files import config_to_dict, validate_config
from rtraj_cli.vehicle.dispersion import apply_sample

DIFF_STEP = 1e-3  # the finite differences' step, relative to each key's start value
MAX_FLIGHTS = 200  # the default budget of flights of a fit
RANK_TOLERANCE = 1e-8  # a singular value below this share of the largest: a direction not determined
CORRELATION_WARNING = 0.99  # keys correlated beyond this are hardly told apart: said
CORRELATED_ROWS = 0.5  # residuals correlated row to row beyond this: a model error, said


class FitFailed(RtrajError):
    """The fit did not converge, ran into a bound or cannot determine a key (exit status 1)."""

    exit_code = 1


class _OutOfFlights(Exception):
    """The fit used up its budget of flights."""


@dataclass(frozen=True)
class FitResult:
    """What `rtraj fit` finds: the fitted values, their errors and the misfits [m]."""

    keys: tuple[FitKey, ...]
    values: tuple[float, ...]  # fitted, in each key's unit
    errors: tuple[float, ...]  # standard errors
    covariance: np.ndarray  # (n, n)
    misfit_before: float  # [m] RMS of the residuals at the start values
    misfit_after: float  # [m] at the fitted values
    parts_before: dict[str, float]  # [m] RMS of each part (ascent, drogue descent ...)
    parts_after: dict[str, float]
    rows: dict[str, int]  # each part's rows
    left_out: int  # rows left out as spikes
    degrees_of_freedom: int
    flights: int
    message: str  # why the solver stopped
    apogee: dict[str, float]  # [m] above the pad: the log's, the flight's before and after
    config: Config  # the configuration with the fitted values
    warnings: tuple[str, ...] = ()

    @property
    def correlation(self) -> np.ndarray:
        deviation = np.sqrt(np.diag(self.covariance))
        with np.errstate(invalid="ignore", divide="ignore"):
            return self.covariance / np.outer(deviation, deviation)

    def as_dict(self) -> dict:
        """Return the result as `rtraj fit --json` prints it (SI units in the names)."""
        return {
            "keys": [{"key": key.path, "start": key.start, "fitted": value, "standard_error": error,
                      "bounds": [_finite(key.low), _finite(key.high)], "schema_bounds": key.rule}
                     for key, value, error in zip(self.keys, self.values, self.errors)],
            "covariance": self.covariance.tolist(),
            "correlation": self.correlation.tolist(),
            "misfit_rms_m": {"before": self.misfit_before, "after": self.misfit_after},
            "parts": {name: {"rows": self.rows[name], "rms_before_m": self.parts_before[name],
                             "rms_after_m": self.parts_after[name]} for name in self.rows},
            "rows": sum(self.rows.values()), "rows_left_out": self.left_out,
            "degrees_of_freedom": self.degrees_of_freedom,
            "apogee_m": self.apogee,
            "flights": self.flights,
            "solver_message": self.message,
            "warnings": list(self.warnings),
        }  # fmt: skip


def _finite(value: float) -> float | None:
    return value if math.isfinite(value) else None


def values_text(keys, values) -> str:
    """Return ``key = value`` pairs for messages."""
    return ", ".join(f"{key.path} = {value:.6g}" for key, value in zip(keys, values))


class FitFlights:
    """Flies the configuration at values of the keys; counts the flights and keeps the last."""

    def __init__(self, config: Config, keys: list[FitKey], solver: str, source: str, max_flights: int):
        self.raw, self.keys, self.solver, self.source = config_to_dict(config), keys, solver, source
        self.seed, self.max_flights = config.stochastics.seed, max_flights
        self.count = 0
        self._kept: dict[tuple[float, ...], FlightResults] = {}

    def configuration(self, values) -> Config:
        """Return the configuration with the keys at ``values``, or raise FitFailed where the
        schema refuses it (a rule across keys: the propellant heavier than the stage)."""
        sample = apply_sample(self.raw, {key.path: float(v) for key, v in zip(self.keys, values)}, self.seed)
        try:
            return validate_config(sample, self.source)
        except InputError as error:
            raise FitFailed(f"the fit reached {values_text(self.keys, values)}, which the configuration's "
                            f"rules refuse: {error}") from None  # fmt: skip

    def results(self, values) -> FlightResults:
        """Return the flight at ``values`` (a trajectory), or raise FlightError naming them."""
        key = tuple(float(v) for v in values)
        if key in self._kept:
            return self._kept[key]
        if self.count >= self.max_flights:
            raise _OutOfFlights
        model = load_model(self.configuration(key))
        self.count += 1
        try:
            flown = simulate(model, self.solver)
        except FlightError as error:
            raise FlightError(f"the flight at {values_text(self.keys, key)} failed: {error}") from None
        if len(self._kept) > len(self.keys) + 2:  # the point and its differences
            self._kept.pop(next(iter(self._kept)))
        self._kept[key] = flown
        return flown


def _rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean(values**2))) if len(values) else 0.0


def _covariance(jacobian: np.ndarray, scale: np.ndarray, rss: float, dof: int, keys) -> np.ndarray:
    """Return the keys' covariance s^2 (J^T J)^-1 (J by the scaled keys), or raise FitFailed
    naming the keys the log does not determine."""
    _, singular, directions = np.linalg.svd(jacobian, full_matrices=False)
    if singular[0] == 0.0 or singular[-1] <= RANK_TOLERANCE * singular[0]:
        weak = directions[-1]
        named = [key.path for key, w in zip(keys, weak) if abs(w) >= 0.2 * np.abs(weak).max()]
        what = (f"the misfit does not change with {named[0]}" if len(named) == 1 else
                f"the log does not tell {' and '.join(named)} apart: a combination of them leaves the misfit unchanged")  # fmt: skip
        raise FitFailed(f"{what}, so the fit cannot determine it; vary other keys, or fix this one")
    inverse = (directions.T / singular**2) @ directions
    return rss / dof * inverse * np.outer(scale, scale)


def fit(config: Config, log: FlightLog, keys: list[FitKey], solver: str = "compiled",
        max_flights: int = MAX_FLIGHTS, source: str = "configuration") -> FitResult:  # fmt: skip
    """Return the keys' values that fit the configuration's flight to the log, with their
    standard errors.

    Raises InputError for a log the flight cannot be measured on (too few ascent rows, no
    descent under a fitted canopy), FitFailed where the fit does not converge within
    ``max_flights`` flights, runs into a bound or cannot determine a key, FlightError for
    a flight that fails.
    """
    from scipy.optimize import least_squares

    flight = flight_from_log(log)
    flights = FitFlights(config, keys, solver, source, max_flights)
    start_values = np.array([key.start for key in keys])
    start = flights.results(start_values)
    canopies = tuple(dict.fromkeys(canopy for key in keys for canopy in key.canopies))
    target = log_target(config, log, flight, start, canopies, len(keys))
    dof = target.rows - len(keys) - len(canopies)
    if dof < 1:
        raise InputError(f"{log.source}: {target.rows} rows to fit {len(keys)} keys: too few")
    scale = np.array([abs(v) if v != 0.0 else 1.0 for v in start_values])
    low = np.array([min(key.low, key.start) for key in keys]) / scale
    high = np.array([max(key.high, key.start) for key in keys]) / scale
    before = residuals(target, start)
    try:
        solved = least_squares(lambda u: residuals(target, flights.results(u * scale)), start_values / scale,
                               jac="2-point", bounds=(low, high), x_scale=1.0, diff_step=DIFF_STEP,
                               method="trf", max_nfev=max_flights)  # fmt: skip
    except _OutOfFlights:
        raise FitFailed(f"the fit did not converge within {max_flights} flights (--max-flights)") from None
    values = solved.x * scale
    if solved.status <= 0:
        raise FitFailed(f"the fit did not converge ({solved.message}); it stopped at {values_text(keys, values)}")
    after = solved.fun
    covariance = _covariance(solved.jac, scale, float(np.sum(after**2)), dof, keys)
    for key, active in zip(keys, solved.active_mask):
        if active:
            bound = f"{key.low:.6g}" if active < 0 else f"{key.high:.6g}"
            raise FitFailed(f"the fit ran into the schema's bound of {key.path} at {bound} ({key.rule}): the log asks for a "
                            f"value beyond it, which varying {', '.join(k.path for k in keys)} cannot give; "
                            f"it stopped at {values_text(keys, values)}")  # fmt: skip
    return _result(target, keys, values, covariance, before, after, dof, flights, solved.message, start)


def _result(target: LogTarget, keys, values, covariance, before, after, dof, flights: FitFlights, message: str,
            start: FlightResults) -> FitResult:  # fmt: skip
    """Return the FitResult of a converged fit (its flight at the fitted values flown again if
    not kept)."""
    flights.max_flights += 1  # the fitted flight, where it is no longer kept
    fitted = FlightCurve(flights.results(values))
    parts = target.parts()
    errors = tuple(float(e) for e in np.sqrt(np.diag(covariance)))
    warnings = []
    correlation = covariance / np.outer(errors, errors)
    for i in range(len(keys)):
        for j in range(i + 1, len(keys)):
            if abs(correlation[i, j]) > CORRELATION_WARNING:
                warnings.append(f"{keys[i].path} and {keys[j].path} are correlated {correlation[i, j]:+.4f}: the log "
                                "hardly tells them apart, their errors are large together")  # fmt: skip
    warnings += _correlated_rows(after, parts)
    return FitResult(
        keys=tuple(keys), values=tuple(float(v) for v in values), errors=errors, covariance=covariance,
        misfit_before=_rms(before), misfit_after=_rms(after),
        parts_before={name: _rms(before[rows]) for name, rows in parts},
        parts_after={name: _rms(after[rows]) for name, rows in parts},
        rows={name: rows.stop - rows.start for name, rows in parts}, left_out=target.left_out,
        degrees_of_freedom=dof, flights=flights.count, message=message,
        apogee={"log": target.apogee_m, "before": FlightCurve(start).apogee_m, "after": fitted.apogee_m},
        config=flights.configuration(values), warnings=tuple(warnings),
    )  # fmt: skip


def _correlated_rows(after: np.ndarray, parts) -> list[str]:
    """Return a warning for each part whose residuals at the solution are correlated row to
    row beyond CORRELATED_ROWS: a model error, not noise, under which the standard errors
    (rows taken as independent) are too small."""
    found = []
    for name, rows in parts:
        residual = after[rows]
        if len(residual) < 3 or not np.any(residual):
            continue
        lag = float(np.sum(residual[:-1] * residual[1:]) / np.sum(residual**2))
        if lag > CORRELATED_ROWS:
            factor = math.sqrt((1.0 + lag) / max(1.0 - lag, 1e-12))
            found.append(f"the misfit over the {name} is correlated row to row (lag-1 autocorrelation {lag:.2f}): "
                         "the flight does not follow the log within its noise, and the standard errors, which "
                         f"take the rows as independent, understate the uncertainty (some {factor:.0f} times)")  # fmt: skip
    return found


def fitted_config(result: FitResult) -> dict:
    """Return the resolved configuration (SI keys, absolute paths: `config_to_dict`) with the
    fitted values, as `rtraj fit --write` writes it."""
    return config_to_dict(result.config)
