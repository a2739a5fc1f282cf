"""The rows of `rtraj hazard`'s tables, from its JSON (hazard.json) alone: the terminal's
tables and the report's Hazard section show the same rows. Nothing here recomputes a figure."""

from __future__ import annotations

from rtraj_cli.present.run_tables import fixed, format_cell

# (label, key of a maximum-range entry, unit, digits)
RANGE_ROWS = (
    ("maximum range", "range_m", "m", 1),
    ("at rail inclination (from the vertical)", "inclination_deg", "deg", 2),
    ("at rail elevation (from the horizon)", "elevation_deg", "deg", 2),
    ("landing x", "landing_x_m", "m", 1),
    ("landing y", "landing_y_m", "m", 1),
    ("apogee of that flight", "apogee_m", "m", 1),
    ("impact speed", "impact_speed_m_s", "m/s", 1),
    ("impact time", "impact_time_s", "s", 1),
)


def body_title(body: dict) -> str:
    """Return a body's name as the tables give it."""
    return "Vehicle (body 0)" if body["body"] == 0 else f"Spent stage {body['body']} (body {body['body']})"


def _cell(value, digits: int) -> str:
    return "-" if value is None else fixed(value, digits)


def body_rows(body: dict, calm_wind: bool) -> list[list[str]]:
    """Return a body's rows: [quantity, calm air, wind behind, unit]."""
    calm, wind = body["max_range_calm"], body["max_range_wind"]
    windy = "(calm)" if calm_wind else None
    rows = []
    for label, key, unit, digits in RANGE_ROWS:
        rows.append([label, _cell(calm[key], digits), windy or _cell(wind[key], digits), unit])
    if not calm_wind:
        rows.append(["configured wind turned by (counter-clockwise)", "", _cell(body.get("wind_turn_deg"), 1), "deg"])
        rows.append(["  its ground wind (10 m) then blows from", "", _cell(body.get("turned_ground_wind_from_deg"), 0),
                     "deg"])  # fmt: skip
    rows.append(["ballistic range, configured setting", _cell(body["ballistic_range_m"], 1), "", "m"])
    rows.append(["nominal apogee (maximum expected altitude)", format_cell(body["nominal_apogee_m"]), "", "m"])
    rows.append(["FAA minimum separation distance (apogee / 4)", format_cell(body["separation_distance_m"]), "", "m"])
    return rows


def finding_rows(data: dict) -> list[list[str]]:
    """Return the findings' rows: [check, figure, limit, status]."""
    names = {"ceiling": "apogee against the ceiling", "rail_exit_speed": "rail-exit speed against its least",
             "ground_wind": "ground wind against its limit"}  # fmt: skip
    rows = []
    for finding in data["findings"]:
        unit = finding["unit"]
        limit = "-" if finding["limit"] is None else f"{format_cell(finding['limit'])} {unit}"
        rows.append([names.get(finding["check"], finding["check"]), f"{format_cell(finding['value'])} {unit}", limit,
                     finding["status"]])  # fmt: skip
    return rows
