"""What `rtraj window` prints: a row per hour, from window.json's content (the command's result).

The tables read the document the command writes (docs/range-safety.md, Launch windows):
the flights by hour, each spent stage's impact by hour, the aimed setting by hour, and the
dispersion by hour. `campaign_figures` reads an hour's campaign statistics (its
dispersion.json) into the document; `containment_text` words the containment entry a
campaign's dispersion.json may hold (issue 24's range files, another part of the issue).
"""

from __future__ import annotations

import math

from rich.table import Table

from rtraj_cli.present.run_tables import fixed

SIGMA = 3  # the ellipse the dispersion table and window.json give per hour
NOT_GIVEN = "-"


def _number(value, digits: int = 1) -> str:
    return NOT_GIVEN if value is None else f"{round(value, digits) + 0.0:.{digits}f}"


def _time(row: dict) -> str:
    text = row["time_utc"]  # 2020-02-22T13:00:00Z
    return f"{text[:10]} {text[11:16]}{text[16:19] if text[17:19] != '00' else ''}Z"


def campaign_figures(statistics: dict, directory: str | None = None) -> dict:
    """Return an hour's campaign in window.json: counts, the apogee's mean and standard deviation,
    and each body's mean landing point, spread and 3-sigma ellipse (dispersion.json's)."""
    counts = statistics["counts"]
    apogee = statistics["statistics"]["apogee_m"]
    bodies = [(0, "vehicle", statistics["landing"])]
    impacts = statistics.get("impacts") or {}
    bodies += [(int(name.removeprefix("stage")), name, found) for name, found in impacts.items()]
    spread = []
    for number, name, found in bodies:
        covariance = found.get("covariance_m2")
        ellipse = next((e for e in found.get("ellipses") or [] if e["sigma"] == SIGMA), None)
        centre = found.get("centre_m") or [None, None]
        spread.append({
            "body": number, "name": name, "n": found.get("n"), "mean_x_m": centre[0], "mean_y_m": centre[1],
            "std_x_m": math.sqrt(covariance[0][0]) if covariance else None,
            "std_y_m": math.sqrt(covariance[1][1]) if covariance else None,
            "semi_major_3sigma_m": ellipse["semi_major_m"] if ellipse else None,
            "semi_minor_3sigma_m": ellipse["semi_minor_m"] if ellipse else None,
            "orientation_deg": ellipse["orientation_deg"] if ellipse else None,
        })  # fmt: skip
    return {
        "samples": statistics["samples"], "ok": counts["ok"], "failed": statistics["samples"] - counts["ok"],
        "seed": statistics["seed"], "apogee_mean_m": apogee["mean"], "apogee_std_m": apogee["std"],
        "bodies": spread, "containment": statistics.get("containment"), "directory": directory,
    }  # fmt: skip


def _walk(entry, key: str = ""):
    """Yield (key, value) of every number in a nested entry, a list's items under its key."""
    if isinstance(entry, dict):
        for name, value in entry.items():
            yield from _walk(value, str(name))
    elif isinstance(entry, list | tuple):
        for index, value in enumerate(entry):
            yield from _walk(value, f"{key}[{index}]")
    elif isinstance(entry, int | float) and not isinstance(entry, bool) and math.isfinite(entry):
        yield key, float(entry)


def containment_text(entry) -> str:
    """Return a campaign's containment entry in a table cell: the largest probability of landing
    where nothing may, and the largest upper bound of its interval, wherever the entry gives them.

    The entry is another part of issue 24's (`[range] boundary`, `keep_out`): read by its key
    names only, so that this cell fills whichever way it nests them.

    >>> containment_text({"stage1": {"outside_boundary": {"probability": 0.01, "interval": [0.002, 0.03]}}})
    'P 0.01 (<= 0.03)'
    >>> containment_text(None)
    '-'
    """
    if entry is None:
        return NOT_GIVEN
    numbers = list(_walk(entry))
    probabilities = [value for key, value in numbers if "probability" in key.lower()]
    uppers = [value for key, value in numbers if "upper" in key.lower() or key.lower().endswith("interval[1]")]
    if not probabilities and not uppers:
        return "given (see window.json)"
    text = f"P {max(probabilities):.3g}" if probabilities else ""
    if uppers:
        text += f"{' ' if text else ''}(<= {max(uppers):.3g})"
    return text


def window_tables(document: dict) -> list[Table]:
    """Return the tables of a window: flights, spent stages' impacts, aims and campaigns by hour."""
    hours = document["hours"]
    tables = [_flights(document)]
    if any(len(row["bodies"]) > 1 for row in hours):
        tables.append(_impacts(hours))
    if document["aim"]:
        tables.append(_aims(hours))
    if document["samples"]:
        tables.append(_campaigns(hours, document["samples"]))
    return tables


def _flights(document: dict) -> Table:
    mapped = document["site"]["longitude_deg"] is not None
    table = Table(title="Flights by hour (the configured rail setting)", title_justify="left")
    columns = ["time UTC", "apogee [m]", "landing x [m]", "y [m]", "range [m]"]
    columns += ["latitude [deg]", "longitude [deg]"] if mapped else []
    columns += ["ground wind [m/s]", "from [deg]"]
    for name in columns:
        table.add_column(name, justify="left" if name == "time UTC" else "right")
    for row in document["hours"]:
        vehicle = row["bodies"][0]
        cells = [_time(row), _number(row["apogee_m"]), fixed(vehicle["x_m"]), fixed(vehicle["y_m"]),
                 _number(vehicle["range_m"])]  # fmt: skip
        if mapped:
            cells += [_number(vehicle["latitude_deg"], 6), _number(vehicle["longitude_deg"], 6)]
        wind = _number(row["ground_wind_m_s"]) + (" !" if row["ground_wind_exceeded"] else "")
        cells += [wind, _number(row["ground_wind_from_deg"], 0)]
        table.add_row(*cells)
    table.caption = (f"ground wind: the strongest up to 10 m above the site; ! over range.max_ground_wind_m_s = "
                     f"{document['max_ground_wind_m_s']:g} m/s")  # fmt: skip
    return table


def _impacts(hours: list[dict]) -> Table:
    names = [point["name"] for point in hours[0]["bodies"][1:]]
    table = Table(title="Spent stages' impacts by hour", title_justify="left")
    table.add_column("time UTC")
    for name in names:
        for what in ("x [m]", "y [m]", "range [m]"):
            table.add_column(f"{name} {what}", justify="right")
    for row in hours:
        points = {point["name"]: point for point in row["bodies"][1:]}
        cells = [_time(row)]
        for name in names:
            point = points.get(name)
            cells += [fixed(point["x_m"]), fixed(point["y_m"]), _number(point["range_m"])] if point else [NOT_GIVEN] * 3
        table.add_row(*cells)
    return table


def _aims(hours: list[dict]) -> Table:
    table = Table(title="Aimed rail setting by hour", title_justify="left")
    for name in ("time UTC", "inclination [deg]", "azimuth [deg]", "elevation [deg]", "heading [deg]",
                 "miss without [m]", "miss aimed [m]", "ballistic wind [m/s]", "from [deg]"):  # fmt: skip
        table.add_column(name, justify="left" if name == "time UTC" else "right")
    for row in hours:
        aimed = row["aim"]
        miss = _number(aimed["miss_with_correction_m"], 2) + ("" if aimed["reached"] else " (out of reach)")
        table.add_row(_time(row), _number(aimed["rail_inclination_deg"], 3), _number(aimed["rail_azimuth_deg"], 3),
                      _number(aimed["rail_elevation_deg"], 3), _number(aimed["rail_heading_deg"], 3),
                      _number(aimed["miss_without_correction_m"], 1), miss,
                      _number(aimed["ballistic_wind_speed_m_s"], 2), _number(aimed["ballistic_wind_from_deg"], 0))
    table.caption = ("inclination from the vertical, azimuth counter-clockwise from x (the seed's keys); elevation "
                     "from the horizon, heading clockwise from north; misses from the target (calm air's landing "
                     "point unless --target)")  # fmt: skip
    return table


def _campaigns(hours: list[dict], samples: int) -> Table:
    names = [point["name"] for point in hours[0]["campaign"]["bodies"]]
    table = Table(title=f"Dispersion by hour ({samples} flights an hour)", title_justify="left")
    for name in ("time UTC", "flown", "apogee mean [m]", "std [m]"):
        table.add_column(name, justify="left" if name == "time UTC" else "right")
    for name in names:
        table.add_column(f"{name} mean x, y [m]", justify="right")
        table.add_column(f"{name} {SIGMA}-sigma a x b [m]", justify="right")
    table.add_column("containment", justify="right")
    for row in hours:
        campaign = row["campaign"]
        cells = [_time(row), f"{campaign['ok']}/{campaign['samples']}", _number(campaign["apogee_mean_m"]),
                 _number(campaign["apogee_std_m"])]  # fmt: skip
        bodies = {body["name"]: body for body in campaign["bodies"]}
        for name in names:
            body = bodies.get(name) or {}
            mean = (f"{fixed(body['mean_x_m'])}, {fixed(body['mean_y_m'])}"
                    if body.get("mean_x_m") is not None else NOT_GIVEN)  # fmt: skip
            axes = (f"{_number(body['semi_major_3sigma_m'])} x {_number(body['semi_minor_3sigma_m'])}"
                    if body.get("semi_major_3sigma_m") is not None else NOT_GIVEN)  # fmt: skip
            cells += [mean, axes]
        cells.append(containment_text(campaign["containment"]))
        table.add_row(*cells)
    table.caption = ("a x b: the semi-axes of the 3-sigma landing ellipse; containment: the campaign's probability of "
                     "landing outside [range] boundary or in a keep_out zone, where its dispersion.json gives it")
    return table
