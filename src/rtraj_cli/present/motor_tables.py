"""What ``rtraj motor`` shows: what was read from a motor file, as a table or a JSON record.

Presentation only reads the :class:`~rtraj_cli.vehicle.curves.ThrustCurve` (its table, the
motor data the file gives, its derived burn time, impulse and class); nothing is computed
here but unit conversions for display (mm, g).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from rich.table import Table

if TYPE_CHECKING:
    from rtraj_cli.io.curve_files import MotorEntry
    from rtraj_cli.vehicle.curves import ThrustCurve


def motor_record(curve: ThrustCurve, path: str) -> dict:
    """Return what was read from a motor file as a JSON-ready dict, SI units in the keys.

    Values the file does not give are None (``null``).
    """
    return {
        "file": path,
        "designation": curve.designation,
        "manufacturer": curve.manufacturer,
        "diameter_m": curve.diameter,
        "length_m": curve.length,
        "delays": curve.delays,
        "propellant_mass_kg": curve.propellant_mass,
        "total_mass_kg": curve.total_mass,
        "burn_time_s": curve.burn_time,
        "total_impulse_n_s": curve.total_impulse,
        "stated_total_impulse_n_s": curve.stated_total_impulse,
        "impulse_class": curve.impulse_class,
        "average_thrust_n": curve.average_thrust,
        "peak_thrust_n": curve.peak_thrust,
        "points": len(curve.time),
    }


def _number(value: float | None, scale: float = 1.0, digits: int = 6) -> str:
    return "-" if value is None else f"{value * scale:.{digits}g}"


def motor_table(curve: ThrustCurve, path: str) -> Table:
    """Return the table of one motor: what the file says, then what rtraj derives."""
    name = curve.designation or "(unnamed thrust curve)"
    table = Table(title=f"Motor {name}", title_justify="left")
    for column in ("quantity", "value", "unit"):
        table.add_column(column)
    impulse = _number(curve.total_impulse, digits=7)
    if curve.stated_total_impulse is not None:
        impulse += f" (file: {_number(curve.stated_total_impulse, digits=7)})"
    rows = [
        ("file", path, ""),
        ("designation", curve.designation or "-", ""),
        ("manufacturer", curve.manufacturer or "-", ""),
        ("diameter", _number(curve.diameter, 1000.0), "mm"),
        ("length", _number(curve.length, 1000.0), "mm"),
        ("delays (as written)", curve.delays or "-", "s"),
        ("propellant mass", _number(curve.propellant_mass, 1000.0), "g"),
        ("total mass", _number(curve.total_mass, 1000.0), "g"),
        ("burn time", _number(curve.burn_time, digits=7), "s"),
        ("total impulse", impulse, "N s"),
        ("impulse class", curve.impulse_class, ""),
        ("average thrust", _number(curve.average_thrust), "N"),
        ("peak thrust", _number(curve.peak_thrust), "N"),
        ("points", str(len(curve.time)), ""),
    ]
    for row in rows:
        table.add_row(*row)
    table.caption = "Average thrust: total impulse / burn time; impulse by the trapezoid rule."
    table.caption_justify = "left"
    return table


def motors_table(motors: Sequence[MotorEntry]) -> Table:
    """Return the table of the motors a file holds: designation, manufacturer, where."""
    table = Table(title=f"The {len(motors)} motors in the file", title_justify="left")
    for column in ("designation", "manufacturer", "starts at"):
        table.add_column(column)
    for motor in motors:
        table.add_row(motor.designation, motor.manufacturer or "-", motor.where)
    return table
