"""The tables ``rtraj run`` prints after a flight: the event states and the flight summary."""

from __future__ import annotations

import math

from rich.table import Table


def format_cell(value, digits: int = 6) -> str:
    """Return a number for a table cell: 6 significant digits, '-' for a missing one."""
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.{digits}g}" if math.isfinite(value) else str(value)
    return str(value)


def fixed(value: float, decimals: int = 1) -> str:
    """Return a value to ``decimals`` places, a rounded zero without its sign: a landing
    point at y = -1e-13 m is "0.0", not "-0.0"."""
    text = f"{value:.{decimals}f}"
    return text[1:] if text.startswith("-") and float(text) == 0 else text


def _per_stage(values) -> list[tuple[str, object]]:
    """Return (stage label, value) of a per-stage entry: a list (two stages) or keyed by stage."""
    if isinstance(values, dict):
        return [(name.replace("stage", "stage "), value) for name, value in values.items()]
    return [(f"stage {k}", value) for k, value in enumerate(values, start=1)]


def _delta_v_label(name: str) -> str:
    # a coast's delta-v (seed eq. 3.3.10: the magnitude of the velocity's change) is what
    # drag and gravity took: printed as "delta-v staging delay" it read as a gain
    if name == "staging_delay":
        return "staging coast (lost to drag, gravity)"
    if name.startswith("coast"):
        return f"coast after stage {name[len('coast'):]} (lost to drag, gravity)"
    return name.replace("stage", "stage ")


def summary_rows(summary: dict) -> list[tuple[str, object, str]]:
    """Return the flight summary's rows (quantity, value, unit) from summary.json, vehicle only."""
    failures = [("failure modes flown", ", ".join(summary["failures"]), "")] if summary.get("failures") else []
    return [
        *failures,
        ("apogee (above the site)", summary["apogee_m"], "m"),
        ("time to apogee", summary["apogee_time_s"], "s"),
        ("rail exit speed", summary["rail_exit_speed_m_s"], "m/s"),
        ("rail exit time", summary["rail_exit_time_s"], "s"),
        *((f"{stage} burnout altitude", value, "m") for stage, value in _per_stage(summary["burnout_altitude_m"])),
        *((f"delta-v {_delta_v_label(name)}", value, "m/s") for name, value in summary["delta_v_m_s"].items()),
        ("max speed", summary["max_speed_m_s"], "m/s"),
        ("max Mach", summary["max_mach"], ""),
        ("max dynamic pressure", summary["max_q_pa"], "Pa"),
        ("max acceleration", summary["max_acceleration_m_s2"], "m/s^2"),
        ("drogue descent rate", summary["drogue_descent_rate_m_s"], "m/s"),
        ("main descent rate", summary["main_descent_rate_m_s"], "m/s"),
        ("landing point x, y", f"{fixed(summary['landing_x_m'])}, {fixed(summary['landing_y_m'])}", "m"),
        ("landing range", summary["landing_range_m"], "m"),
        ("flight time", summary["flight_time_s"], "s"),
    ]


def summary_tables(summary: dict, events: dict) -> list[Table]:
    """Return the vehicle's event states (events.parquet), the flight summary (summary.json)
    and, for a multi-stage flight, the spent stages' separations and impacts."""
    # no box: the eight columns fit an 80-column terminal without truncating a number
    table = Table(title="Event states", title_justify="left", box=None, header_style="bold")
    table.add_column("seq", justify="right")
    table.add_column("event", no_wrap=True)
    for name in ("t [s]", "z [m]", "range [m]", "v [m/s]", "Ma", "m [kg]"):
        table.add_column(name, justify="right")
    bodies = events.get("body", [0] * len(events["seq"]))
    for i in range(len(events["seq"])):
        if bodies[i]:
            continue
        downrange = math.hypot(events["x"][i], events["y"][i])
        table.add_row(
            str(events["seq"][i]), str(events["name"][i]),
            fixed(events["t"][i], 3), fixed(events["z"][i]), fixed(downrange), fixed(events["v"][i], 2),
            fixed(events["Ma"][i], 3), fixed(events["m"][i], 2),
        )  # fmt: skip
    figures = Table(title="Flight summary", title_justify="left", box=None, header_style="bold")
    figures.add_column("quantity")
    figures.add_column("value", justify="right")
    figures.add_column("unit")
    rows = summary_rows(summary)
    for name, value, unit in rows:
        figures.add_row(name, format_cell(value), unit)
    tables = [table, figures]
    if summary.get("bodies"):
        spent = Table(title="Spent stages", title_justify="left", box=None, header_style="bold")
        # an 80-column terminal: the impact columns are the event's t, x, y, range and speed
        for name in ("stage", "separated [s]", "apogee [m]", "impact [s]", "x, y [m]", "range [m]", "v [m/s]"):
            spent.add_column(name, justify="left" if name == "stage" else "right")
        for body in summary["bodies"]:
            impact = "-" if body["impact_x_m"] is None else f"{fixed(body['impact_x_m'], 0)}, {fixed(body['impact_y_m'], 0)}"
            spent.add_row(
                body["name"], format_cell(body["separation_time_s"], 5), format_cell(body["apogee_m"], 6),
                format_cell(body["impact_time_s"], 5), impact, format_cell(body["impact_range_m"], 5),
                format_cell(body["impact_speed_m_s"], 4),
            )  # fmt: skip
        tables.append(spent)
    return tables
