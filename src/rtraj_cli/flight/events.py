"""The events that end flight segments, and the outcome codes of a flight.

Each event is a kind (an integer, so that the compiled engine can read it), a scalar
function of the state whose zero is the event, the direction in which that zero must be
crossed, and a rule that sets the located state exactly on the event (a root is found to
round-off, possibly a hair past it). Both segment engines locate the same events through
`event_value` and settle them through `settle`; they are written once, here.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from rtraj_cli.limits import MAX_SOLVER_STEPS  # noqa: F401 - the step limit the kernel compiles in
from rtraj_cli.physics.terrain import Terrain, ground_height

# Event kinds. TIME is the end of a segment at a time known in advance (a burnout, an
# ignition): no root to find.
TIME = 0
RAIL_EXIT = 1  # the vehicle has moved the rail length along the rail axis
APOGEE = 2  # vertical velocity crosses zero going down
ALTITUDE = 3  # altitude falls through the segment's level (a parachute deployment)
TOUCHDOWN = 4  # the mass centre reaches the ground (z = 0, or the terrain under it) falling
RAIL_STALL = 5  # on the rail, the along-rail speed falls to zero

# The direction of the zero crossing each kind looks for, indexed by kind.
DIRECTION = (0.0, 1.0, -1.0, -1.0, -1.0, -1.0)

# Outcome codes of a flight, written by the driver, worded by rtraj_cli.flight.summary.
OK = 0
STEP_FAILED = 1  # the solver could not take a step
NO_EVENT = 2  # the event that ends a segment did not come within the segment horizon
NO_LIFTOFF = 3  # thrust never exceeds the along-rail weight before burnout
STILL_ON_RAIL = 4  # the vehicle moved but is still on the rail at burnout
RAIL_STALLS = 5  # the vehicle stopped on the rail too many times
OUT_OF_MODEL = 6  # the force law could not be evaluated there (above the atmosphere's top, ...)
STEP_LIMIT = 7  # the flight took more than MAX_SOLVER_STEPS steps

class EventConstants(NamedTuple):
    """What the event functions need besides the state, in SI units."""

    rail_x0: float  # the mass centre at the start of the rail [m]
    rail_y0: float
    rail_z0: float
    rail_x: float  # the rail's unit axis u []
    rail_y: float
    rail_z: float
    rail_length: float  # Ltower [m]
    level: float  # the altitude of an ALTITUDE event [m]
    rest_speed: float  # veps [m/s]: the speed along the rail of a vehicle held on it
    elevation: float  # h [m] of the site above sea level
    terrain: Terrain  # the ground's heights (rtraj_cli.physics.terrain); no rows: z = 0


def ground_level(y, constants: EventConstants) -> float:
    """Return the ground's z [m] under the state y's mass centre: 0 without a terrain."""
    c = constants
    if c.terrain.heights.shape[0] == 0:
        return 0.0
    return ground_height(c.terrain, y[0], y[1]) - c.elevation


def event_value(kind: int, y, constants: EventConstants) -> float:
    """Return the event function of `kind` at state y [m, m/s]; its zero is the event."""
    c = constants
    if kind == RAIL_EXIT:
        return (
            (y[0] - c.rail_x0) * c.rail_x
            + (y[1] - c.rail_y0) * c.rail_y
            + (y[2] - c.rail_z0) * c.rail_z
            - c.rail_length
        )
    if kind == APOGEE:
        return y[5]
    if kind == ALTITUDE:
        return y[2] - c.level
    if kind == TOUCHDOWN:
        if c.terrain.heights.shape[0] == 0:
            return y[2]  # the flat ground at the site's level, as before a terrain existed
        return y[2] - ground_level(y, c)
    if kind == RAIL_STALL:
        return y[3] * c.rail_x + y[4] * c.rail_y + y[5] * c.rail_z
    return math.nan


def settle(kind: int, y, constants: EventConstants) -> None:
    """Set the located state y exactly on the event of `kind`, in place.

    An apogee has vz = 0 exactly, a deployment altitude z = level, a touchdown z = 0 or
    the terrain's z under it (a touchdown at -1e-13 m is still a touchdown at 0), and a vehicle that stopped on
    the rail rests on it at the rest speed until thrust lifts it again.
    """
    c = constants
    if kind == APOGEE:
        y[5] = 0.0
    elif kind == ALTITUDE:
        y[2] = c.level
    elif kind == TOUCHDOWN:
        y[2] = ground_level(y, c)
    elif kind == RAIL_STALL:
        y[3] = c.rest_speed * c.rail_x
        y[4] = c.rest_speed * c.rail_y
        y[5] = c.rest_speed * c.rail_z
