"""What a configuration's files hold, as objects: the model is built from these, not from files.

`rtraj_cli.io.model_inputs.read_inputs` reads them from the configuration's files (the edge
where files are read, before the model); a library user can make them from arrays
(`ThrustCurve`, `DragCurve`, `AeroTable`, `WeatherProfile`) and hand them to
`rtraj_cli.vehicle.model.build_model` without a file on disk.
"""

from __future__ import annotations

from dataclasses import dataclass

from rtraj_cli.physics.terrain import Terrain
from rtraj_cli.vehicle.curves import AeroTable, DragCurve, ThrustCurve
from rtraj_cli.vehicle.weather_profile import WeatherProfile


@dataclass(frozen=True)
class StageInputs:
    """One stage's curves, unscaled (the stage's scale factors apply in the model)."""

    thrust: ThrustCurve  # its thrust_curve (and motor)
    drag: DragCurve  # its drag_curve
    spent_drag: DragCurve | None = None  # its spent_drag_curve; None: not given
    drag_power_on: DragCurve | None = None  # its drag_curve_power_on; None: not given
    aero: AeroTable | None = None  # its aerodynamics.aero_curve; None: not given


@dataclass(frozen=True)
class ModelInputs:
    """Every stage's curves (bottom first), the weather profile of a [wind] file (or None)
    and the ground's heights in the frame of a [launch_site] terrain file (or None)."""

    stages: tuple[StageInputs, ...]
    weather: WeatherProfile | None = None
    terrain: Terrain | None = None
