"""The per-sample path of a Monte Carlo campaign: the flight of sample i and its row.

Each sample is a complete ``rtraj run`` flight whose dispersed inputs and stochastic-force
seed come from ``numpy.random.default_rng([S, i])`` (see ``rtraj_cli.vehicle.dispersion``), so
sample i is the same whichever worker flies it, and whenever. The campaign and its rows'
schema are campaign/schema.py's (re-exported here); campaign/chunks.py sends a chunk here
or to the batch path (campaign/batch.py), which words its unusual samples here.
"""

from __future__ import annotations

import signal
import threading
from contextlib import contextmanager

from rtraj_cli.campaign.schema import (  # noqa: F401 - re-exported: the names campaigns are read by
    BODY_COLUMNS,
    FLIGHT_TIMEOUT_S,
    MAX_FLIGHT_TIMEOUT_S,
    MAX_SAMPLES,
    RESULT_COLUMNS,
    SUMMARY_NOT_FLATTENED,
    UNIQUE_COLUMNS,
    Campaign,
    ChunkResult,
    SampleResult,
    flatten_summary,
    max_workers,
    result_columns,
    samples_schema,
)
from rtraj_cli.campaign.weather import sample_profile
from rtraj_cli.errors import FlightError, InputError
from rtraj_cli.flight.simulate import simulate
from rtraj_cli.io.model_inputs import load_model, read_inputs
from rtraj_cli.vehicle.config_files import validate_config
from rtraj_cli.vehicle.dispersion import apply_sample, draw_sample
from rtraj_cli.vehicle.failures import failure_label
from rtraj_cli.vehicle.model import build_model


def compile_kernel(config) -> None:
    """Compile the kernel (or load its cache) here, by flying the nominal flight once, so
    that the workers load the cache instead of compiling side by side."""
    from rtraj_cli.flight import kernel

    kernel.ensure_compiled()
    try:
        simulate(load_model(config), "compiled", trajectory=False)
    except FlightError:
        pass  # the nominal flight failing is the samples' business; the kernel is compiled


class FlightTimeout(Exception):
    """A flight took longer than the campaign's computing-time limit."""


_ALARM = {"fired": False, "message": ""}  # this process's flight alarm, see _time_limit


@contextmanager
def _time_limit(seconds: float | None):
    """Raise FlightTimeout in the block after ``seconds`` of wall time (main thread only).

    A solver that stalls (steps shrinking without end) would otherwise hold a worker for
    ever. The alarm is a signal, so it works in this process's main thread: in the serial
    and process-pool paths, not in Dask's worker threads, which get no limit.
    """
    _ALARM["fired"] = False
    if (
        not seconds
        or not hasattr(signal, "setitimer")
        or threading.current_thread() is not threading.main_thread()
    ):
        yield
        return

    def expire(signum, frame):
        _ALARM["fired"] = True
        raise FlightTimeout(_ALARM["message"])

    _ALARM["message"] = (
        f"the flight was stopped after {seconds:g} s of computing time (a stalled solver?); "
        "--flight-timeout sets the limit"
    )

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def run_sample(campaign: Campaign, index: int) -> SampleResult:
    """Return sample ``index`` flown; a sample that fails is returned with its error, not raised."""
    stochastic_seed, values = draw_sample(
        campaign.dispersion, campaign.nominal, campaign.seed, index
    )
    row = {
        "sample": index,
        "status": "ok",
        "error": None,
        "stochastic_seed": stochastic_seed,
        "failure": failure_label(campaign.flown),
        **values,
    }
    try:
        config = validate_config(
            apply_sample(campaign.raw, values, stochastic_seed), "sampled configuration"
        )
        # a drawn member or hour: its profile, of the campaign's read once (campaign.weather)
        model = build_model(config, read_inputs(config, weather=sample_profile(campaign, config)))
        with _time_limit(campaign.flight_timeout):
            results = _fly(model, campaign)
    except InputError as error:
        return SampleResult({**row, "status": "invalid", "error": str(error)})
    except Exception as error:  # a failed flight is a result of the campaign, which goes on
        if _ALARM["fired"] and not isinstance(error, FlightTimeout):
            # the alarm fired inside compiled code, which reports it as a SystemError
            error = FlightTimeout(_ALARM["message"])
        known = isinstance(error, FlightError | FlightTimeout)
        message = str(error) if known else f"{type(error).__name__}: {error}"
        return SampleResult({**row, "status": "failed", "error": message})
    row.update(flatten_summary(results.summary, campaign.result_columns))
    return SampleResult(row, results.trajectory if campaign.trajectories else None)


def _fly(model, campaign: Campaign):
    """Return the FlightResults of one sample on the campaign's solver path.

    The compiled path without --trajectories builds no trajectory: only the summary.
    """
    if campaign.solver == "compiled":
        return simulate(model, "compiled", trajectory=campaign.trajectories)
    return simulate(model)


def per_sample_chunk(campaign: Campaign, indices: list[int]) -> list[SampleResult]:
    """Return the samples of one chunk flown one by one, in order (the per-sample path)."""
    return [run_sample(campaign, index) for index in indices]
