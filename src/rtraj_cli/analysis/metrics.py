"""Solution-comparison metrics of the seed's §3.4, as small pure numpy functions.

``xi`` is the accepted (reference) solution and ``eta`` rtraj's, as in the seed; every
metric here is symmetric in the two, so the order only matters for the labels.
Functions of time are 1-D arrays sampled on one common, strictly increasing time grid.

- :func:`relative_difference` d(x, y), eq. 3.4.1, for scalar quantities;
- :func:`pointwise_relative_difference` delta(xi, eta; t), eq. 3.4.2;
- :func:`accumulated_difference` Psi(t; tau), eq. 3.4.3, and
  :func:`cumulative_norm` varsigma(t; tau) = sqrt(Psi), eq. 3.4.4;
- :func:`time_derivative`, the numerical derivative used for the first and second
  derivatives in eq. 3.4.3 wherever a solution does not store them.
"""

from __future__ import annotations

import numpy as np

from rtraj_cli.analysis.choices import TAU_CHOICES  # noqa: F401 - re-exported


def relative_difference(x: float, y: float) -> float:
    """Return d(x, y) = |x - y| / max(x, y) [] (seed eq. 3.4.1).

    The seed defines it for quantities "sufficiently far away from zero": apogee,
    time to apogee, maximum Mach number, flight time. It is taken as written, with the
    plain (signed) maximum; where ``max(x, y) <= 0`` and ``x != y`` the formula has no
    meaning and NaN is returned. Equal values give 0.

    Parameters
    ----------
    x : float
        The quantity from the accepted (reference) solution, [any unit]
    y : float
        The same quantity from rtraj, [same unit as x]

    Examples
    --------
    >>> relative_difference(100.0, 90.0)
    0.1
    >>> relative_difference(5.0, 5.0)
    0.0
    """
    x, y = float(x), float(y)
    if x == y:
        return 0.0
    largest = max(x, y)
    if not largest > 0.0:
        return float("nan")
    return abs(x - y) / largest


def pointwise_relative_difference(xi: np.ndarray, eta: np.ndarray) -> np.ndarray:
    """Return delta(xi, eta; t) [] at every grid time (seed eq. 3.4.2).

    ``delta = |xi - eta| / (1 - min(0, min(min xi, min eta)) + max(xi, eta))``, where
    ``min xi`` and ``min eta`` are the minima over the whole compared interval and
    ``max(xi, eta)`` is taken pointwise. The constant shift ``1 - min(0, ...) >= 1``
    lifts both functions so that the denominator is at least 1: delta never exceeds
    ``|xi - eta|`` and stays finite where either function vanishes (the case the seed
    designs it for); it is also always below 1.

    Parameters
    ----------
    xi : array_like
        The reference function on the common grid, [any unit]
    eta : array_like
        rtraj's function on the same grid, [same unit as xi]

    Examples
    --------
    >>> pointwise_relative_difference(np.array([0.0, 1.0]), np.array([1.0, 1.0]))
    array([0.5, 0. ])
    """
    xi = np.asarray(xi, dtype=float)
    eta = np.asarray(eta, dtype=float)
    if xi.shape != eta.shape:
        raise ValueError(f"xi and eta differ in shape: {xi.shape} and {eta.shape}")
    if xi.size == 0:
        return np.zeros(0)
    shift = 1.0 - min(0.0, float(min(xi.min(), eta.min())))
    return np.abs(xi - eta) / (shift + np.maximum(xi, eta))


def cumulative_integral(t: np.ndarray, f: np.ndarray) -> np.ndarray:
    """Return the running trapezoid integral of f from the first grid time [f's unit * s].

    Parameters
    ----------
    t : array_like
        Strictly increasing times, [s]
    f : array_like
        Integrand at those times, [any unit]
    """
    t = np.asarray(t, dtype=float)
    f = np.asarray(f, dtype=float)
    out = np.zeros_like(f)
    if len(t) > 1:
        out[1:] = np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(t))
    return out


def accumulated_difference(
    t: np.ndarray,
    delta0: np.ndarray,
    delta1: np.ndarray,
    delta2: np.ndarray,
    tau: str | float = "t1",
) -> np.ndarray:
    """Return Psi(t; tau) [] at every grid time (seed eq. 3.4.3).

    ``Psi(t; tau) = (1/tau) * integral from t0 to t of (delta0^2 + delta1^2 + delta2^2) ds``
    with the trapezoid rule on the grid, where delta0, delta1, delta2 are the pointwise
    relative differences (eq. 3.4.2) of the functions and of their first and second time
    derivatives. Time is counted from the grid's first time t0 (0 when both solutions start
    at launch, as in the seed):

    - ``tau = 1`` (or any number): the unscaled integral divided by that number [s];
    - ``tau = "t"``: divided by the elapsed time t - t0, the running mean of the summed
      squares (each delta is below 1, so Psi < 3); at t0 itself the limit, the integrand;
    - ``tau = "t1"``: divided by the whole interval t1 - t0, the share accumulated so far
      of the amount the whole interval gathers at most; at t1 it equals the ``"t"`` value.

    Parameters
    ----------
    t : array_like
        The common grid, strictly increasing, [s]
    delta0, delta1, delta2 : array_like
        delta of the function, its first and its second derivative on the grid, []
    tau : {"1", "t", "t1"} or float
        The reference time, [s]
    """
    t = np.asarray(t, dtype=float)
    integrand = (
        np.asarray(delta0, dtype=float) ** 2
        + np.asarray(delta1, dtype=float) ** 2
        + np.asarray(delta2, dtype=float) ** 2
    )
    integral = cumulative_integral(t, integrand)
    if len(t) == 0:
        return integral
    elapsed = t - t[0]
    if tau == "t":
        with np.errstate(divide="ignore", invalid="ignore"):
            psi = np.where(
                elapsed > 0.0, integral / np.where(elapsed > 0.0, elapsed, 1.0), integrand
            )
        return psi
    if tau == "t1":
        span = elapsed[-1]
        return integral / span if span > 0.0 else integrand.copy()
    value = float(tau)
    if not value > 0.0:
        raise ValueError(f"tau must be > 0 s, 't' or 't1', got {tau!r}")
    return integral / value


def cumulative_norm(psi: np.ndarray) -> np.ndarray:
    """Return varsigma(t; tau) = sqrt(Psi(t; tau)) [] (seed eq. 3.4.4).

    Parameters
    ----------
    psi : array_like
        Psi(t; tau) from :func:`accumulated_difference`, []
    """
    return np.sqrt(np.asarray(psi, dtype=float))


def time_derivative(t: np.ndarray, f: np.ndarray) -> np.ndarray:
    """Return df/dt at the sample times, by second-order finite differences [f's unit / s].

    Central differences on the (possibly uneven) sample spacing inside, second-order
    one-sided differences at both ends: ``numpy.gradient(f, t, edge_order=2)``. The
    three-point formulas are exact for a quadratic, so the error is O(h^2) for a smooth f.
    A second derivative is this applied twice. The times must be strictly increasing
    (remove repeated times first); fewer than three samples fall back to first order.

    Parameters
    ----------
    t : array_like
        Strictly increasing sample times, [s]
    f : array_like
        Samples, [any unit]

    Examples
    --------
    >>> t = np.array([0.0, 0.5, 2.0, 2.5])
    >>> time_derivative(t, t**2)
    array([0., 1., 4., 5.])
    """
    t = np.asarray(t, dtype=float)
    f = np.asarray(f, dtype=float)
    if len(t) < 2:
        return np.zeros_like(f)
    if np.any(np.diff(t) <= 0.0):
        raise ValueError("times must be strictly increasing")
    return np.gradient(f, t, edge_order=2 if len(t) > 2 else 1)
