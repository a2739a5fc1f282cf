"""The statistics of a campaign (dispersion.json): moments, percentiles, landing ellipses.

Computed from the samples.parquet table alone; :func:`running_statistics` gives the running
mean and standard deviation of the convergence figure.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import pyarrow as pa

from rtraj_cli import __version__
from rtraj_cli.analysis.containment import containment, range_areas
from rtraj_cli.io.arrow_arrays import numpy_column

if TYPE_CHECKING:
    from rtraj_cli.campaign.schema import Campaign

# The quantities dispersion.json describes.
STATISTICS_QUANTITIES = (
    "apogee_m", "apogee_time_s", "landing_x_m", "landing_y_m", "landing_range_m", "max_mach",
    "max_speed_m_s", "max_q_pa", "rail_exit_speed_m_s", "drogue_descent_rate_m_s",
    "main_descent_rate_m_s", "flight_time_s",
)  # fmt: skip
# and of each spent stage, prefixed with its name
BODY_QUANTITIES = ("apogee_m", "impact_x_m", "impact_y_m", "impact_range_m", "impact_speed_m_s",
                   "impact_time_s")  # fmt: skip
PERCENTILES = (1, 5, 25, 50, 75, 95, 99)
ELLIPSE_SIGMAS = (1, 2, 3)
ELLIPSE_CONVENTION = (
    "k-sigma ellipse of the landing points: centre at their mean; semi-axes k*sqrt(eigenvalue) "
    "of their 2x2 sample covariance; orientation: angle of the major axis from +x toward +y "
    "[deg], in (-90, 90]; probability: the content 1 - exp(-k^2/2) of a bivariate normal"
)
STATUSES = ("ok", "invalid", "failed")


def describe(values: np.ndarray) -> dict:
    """Return count, mean, standard deviation (ddof 1), extremes and percentiles of values."""
    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    n = len(values)
    stats = {"n": n, "mean": None, "std": None, "min": None, "max": None}
    stats.update({f"p{q}": None for q in PERCENTILES})
    if n == 0:
        return stats
    stats.update(mean=float(values.mean()), min=float(values.min()), max=float(values.max()))
    if n > 1:
        stats["std"] = float(values.std(ddof=1))
    stats.update(
        {f"p{q}": float(p) for q, p in zip(PERCENTILES, np.percentile(values, PERCENTILES))}
    )
    return stats


def landing_ellipses(x: np.ndarray, y: np.ndarray, sigmas=ELLIPSE_SIGMAS) -> dict:
    """Return the landing points' centre, covariance and k-sigma ellipses (see ELLIPSE_CONVENTION).

    x, y : landing coordinates [m]. With fewer than two points the covariance and the
    ellipses are None.
    """
    points = np.column_stack([np.asarray(x, dtype=float), np.asarray(y, dtype=float)])
    points = points[np.isfinite(points).all(axis=1)]
    result = {"n": len(points), "convention": ELLIPSE_CONVENTION, "centre_m": None,
              "covariance_m2": None, "ellipses": None}  # fmt: skip
    if len(points) == 0:
        return result
    centre = points.mean(axis=0)
    result["centre_m"] = centre.tolist()
    if len(points) < 2:
        return result
    covariance = np.cov(points, rowvar=False)
    eigenvalues, eigenvectors = np.linalg.eigh(covariance)  # ascending
    minor, major = np.sqrt(np.clip(eigenvalues, 0.0, None))
    axis = eigenvectors[:, 1]
    orientation = math.degrees(math.atan2(axis[1], axis[0]))
    if orientation <= -90.0:
        orientation += 180.0
    elif orientation > 90.0:
        orientation -= 180.0
    result["covariance_m2"] = covariance.tolist()
    result["ellipses"] = [
        {
            "sigma": k,
            "probability": 1.0 - math.exp(-(k**2) / 2.0),
            "centre_m": centre.tolist(),
            "semi_major_m": float(k * major),
            "semi_minor_m": float(k * minor),
            "orientation_deg": orientation,
        }
        for k in sigmas
    ]
    return result


def running_statistics(values: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return (N, mean of the first N, standard deviation of the first N) for N = 1..len.

    Values that are not finite (failed samples) are left out; the standard deviation
    (ddof 1) is NaN at N = 1.
    """
    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    count = np.arange(1, len(values) + 1)
    mean = np.cumsum(values) / count
    # Welford's update: the cumulative sum of squares loses digits on large means
    m2 = np.zeros(len(values))
    running_mean = 0.0
    running_m2 = 0.0
    for k, value in enumerate(values.tolist()):
        delta = value - running_mean
        running_mean += delta / (k + 1)
        running_m2 += delta * (value - running_mean)
        m2[k] = running_m2
    with np.errstate(invalid="ignore", divide="ignore"):
        std = np.where(count > 1, np.sqrt(m2 / np.maximum(count - 1, 1)), np.nan)
    return count, mean, std


def _column(table: pa.Table, name: str, rows: np.ndarray | None = None) -> np.ndarray:
    """Return a column as floats (NaN for null), of the rows selected by a mask if given."""
    values = numpy_column(table.column(name)).astype(float, copy=False)
    return values if rows is None else values[rows]


def status_codes(column: pa.ChunkedArray) -> np.ndarray:
    """Return each sample's status as its index in STATUSES, one byte a sample (-1 for a
    status not among them, which a file written by another program may hold).

    Chunk by chunk, without pyarrow.compute (whose import is 40-55 ms of a campaign): a
    Python string a sample, as a list, was 70 bytes a sample while it lived.
    """
    code = {name: i for i, name in enumerate(STATUSES)}
    codes = np.empty(len(column), dtype=np.int8)
    start = 0
    for chunk in column.chunks:
        codes[start : start + len(chunk)] = [code.get(name, -1) for name in chunk.to_pylist()]
        start += len(chunk)
    return codes


def campaign_statistics(table: pa.Table, campaign: Campaign) -> dict:
    """Return the dispersion.json content: counts, failures, statistics, the landing ellipses.

    The ok flights are picked column by column (a mask), not copied into a table of their
    own: a campaign's memory is its result table, once.
    """
    status = status_codes(table.column("status"))
    is_ok = status == STATUSES.index("ok")
    failed = np.flatnonzero(~is_ok)
    failures = []
    if len(failed):
        samples, errors = numpy_column(table.column("sample")), table.column("error").to_pylist()
        names = table.column("status").to_pylist()  # as written, whatever they are
        failures = [{"sample": int(samples[i]), "status": names[i], "error": errors[i]} for i in failed.tolist()]

    def ok_column(name: str) -> np.ndarray:
        return _column(table, name, is_ok)

    inputs = {}
    for path, distribution in campaign.dispersion.entries:
        if path in campaign.dispersion.weather:  # a member or an hour: what was drawn
            from rtraj_cli.campaign.weather import weather_inputs

            inputs[path] = weather_inputs(distribution, campaign.nominal[path], table.column(path).to_pylist())
            continue
        sampled = describe(_column(table, path))
        inputs[path] = {
            "distribution": distribution.describe(),
            "nominal": campaign.nominal[path],
            "mean": sampled["mean"],
            "std": sampled["std"],
            "min": sampled["min"],
            "max": sampled["max"],
        }
    statistics = {
        "rtraj_version": __version__,
        "seed": campaign.seed,
        "samples": table.num_rows,
        "counts": {name: int((status == code).sum()) for code, name in enumerate(STATUSES)},
        "failures": failures,
        "percentiles": list(PERCENTILES),
        "statistics": {
            **{name: describe(ok_column(name)) for name in STATISTICS_QUANTITIES},
            **{
                f"{body}_{name}": describe(ok_column(f"{body}_{name}"))
                for body in campaign.bodies
                for name in BODY_QUANTITIES
            },
        },
        "landing": landing_ellipses(ok_column("landing_x_m"), ok_column("landing_y_m")),
        # each spent stage's impact points, the same statistics as the vehicle's landing
        "impacts": {
            body: landing_ellipses(ok_column(f"{body}_impact_x_m"), ok_column(f"{body}_impact_y_m"))
            for body in campaign.bodies
        },
        "inputs": inputs,
    }
    if any(probability > 0.0 for probability in campaign.failures.values()):
        statistics["failure_modes"] = failure_mode_statistics(table, campaign, is_ok)
    areas = campaign_areas(campaign)
    if areas is not None:
        samples = numpy_column(table.column("sample"))
        bodies = {"vehicle": ("landing_x_m", "landing_y_m")}
        bodies.update({body: (f"{body}_impact_x_m", f"{body}_impact_y_m") for body in campaign.bodies})
        points = {}
        for name, (x_name, y_name) in bodies.items():
            x, y = ok_column(x_name), ok_column(y_name)
            finite = np.isfinite(x) & np.isfinite(y)
            points[name] = (samples[is_ok][finite], x[finite], y[finite])
        statistics["containment"] = containment(areas, points)
    return statistics


def campaign_areas(campaign: Campaign):
    """Return a campaign's range areas in its frame ([range] boundary, keep_out), None if none."""
    range_table = campaign.raw.get("range") or {}
    if not range_table.get("boundary") and not range_table.get("keep_out"):
        return None
    from rtraj_cli.vehicle.config_files import validate_config

    return range_areas(validate_config(campaign.raw, "the campaign's configuration"))


def failure_mode_statistics(table: pa.Table, campaign: Campaign, is_ok: np.ndarray) -> dict:
    """Return dispersion.json's failure modes: each mode's probability, the samples that flew
    it and their share; and the statistics and ellipses of the nominal samples alone (those
    that flew no mode; the top-level ones are of every sample)."""
    labels = table.column("failure").to_pylist() if "failure" in table.column_names else [""] * table.num_rows
    flown = [set(label.split("+")) if label else set() for label in labels]
    samples = max(table.num_rows, 1)
    modes = {}
    for mode, probability in campaign.failures.items():
        count = sum(mode in modes_of for modes_of in flown)
        modes[mode] = {"probability": probability, "samples": count, "share": count / samples}
    nominal = is_ok & np.array([not modes_of for modes_of in flown], dtype=bool)

    def column(name: str) -> np.ndarray:
        return _column(table, name, nominal)

    return {
        "modes": modes,
        "samples_with_a_failure": int(sum(bool(modes_of) for modes_of in flown)),
        "nominal": {
            "samples": int(nominal.sum()),
            "statistics": {
                **{name: describe(column(name)) for name in STATISTICS_QUANTITIES},
                **{f"{body}_{name}": describe(column(f"{body}_{name}"))
                   for body in campaign.bodies for name in BODY_QUANTITIES},
            },
            "landing": landing_ellipses(column("landing_x_m"), column("landing_y_m")),
            "impacts": {body: landing_ellipses(column(f"{body}_impact_x_m"), column(f"{body}_impact_y_m"))
                        for body in campaign.bodies},
        },
    }
