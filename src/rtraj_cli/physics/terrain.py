"""The ground under a body: a height table on a regular x-y grid of the frame, bilinear.

A digital elevation model is read (`rtraj_cli.io.terrain`) and resampled once into the
frame O as heights above sea level on a regular grid of x and y; the touchdown event
(`rtraj_cli.flight.events`) meets the ground where z = ground_height(x, y) - elevation.
Both engines call these functions, the compiled one compiled by numba: they take floats
and a 2-D array and allocate nothing.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np


class Terrain(NamedTuple):
    """Heights above sea level on a regular grid of the frame O; no rows: no terrain."""

    x0: float  # [m] the x of column 0
    y0: float  # [m] the y of row 0
    dx: float  # [m] between columns (> 0)
    dy: float  # [m] between rows (> 0)
    heights: np.ndarray  # (rows along y, columns along x) [m above sea level]


NO_TERRAIN = Terrain(0.0, 0.0, 1.0, 1.0, np.zeros((0, 0)))
"""A flight without a terrain file: the ground is the site's level (z = 0)."""


def has_terrain(terrain: Terrain) -> bool:
    """Return whether a terrain holds a height table."""
    return terrain.heights.shape[0] > 0


def _cell(position, origin, spacing, nodes):
    """Return (index of the cell's first node, fraction [0, 1] across it), held at the edges."""
    s = (position - origin) / spacing
    if not s > 0.0:  # also NaN: the first node
        return 0, 0.0
    if s >= nodes - 1:
        return nodes - 2, 1.0
    i = math.floor(s)
    return i, s - i


def ground_height(terrain: Terrain, x: float, y: float) -> float:
    """Return the ground's height above sea level [m] under the frame point (x, y) [m].

    Bilinear in the grid's four nodes around the point; outside the grid the nearest edge's
    value (a body's impact there is refused afterwards: `inside`).

    >>> t = Terrain(0.0, 0.0, 10.0, 10.0, np.array([[0.0, 10.0], [20.0, 30.0]]))
    >>> [float(ground_height(t, x, y)) for x, y in ((5.0, 5.0), (10.0, 0.0), (99.0, -5.0))]
    [15.0, 10.0, 10.0]
    """
    heights = terrain.heights
    i, u = _cell(x, terrain.x0, terrain.dx, heights.shape[1])
    j, v = _cell(y, terrain.y0, terrain.dy, heights.shape[0])
    low = heights[j, i] + u * (heights[j, i + 1] - heights[j, i])
    high = heights[j + 1, i] + u * (heights[j + 1, i + 1] - heights[j + 1, i])
    return low + v * (high - low)


def inside(terrain: Terrain, x: float, y: float) -> bool:
    """Return whether the frame point (x, y) [m] lies within the grid (its edges included)."""
    rows, columns = terrain.heights.shape
    x_end = terrain.x0 + (columns - 1) * terrain.dx
    y_end = terrain.y0 + (rows - 1) * terrain.dy
    return terrain.x0 <= x <= x_end and terrain.y0 <= y <= y_end
