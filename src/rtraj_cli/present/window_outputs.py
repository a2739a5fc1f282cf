"""The files of `rtraj window -o DIR`, made from window.json's content alone.

- ``window.json``: the document the command prints with ``--json``;
- ``window.geojson``, ``window.kml``: each hour's landing point of every body (and the
  aimed landing point, and the 3-sigma ellipse of an hour's campaign), by
  `present.map_export`'s writers, placed on WGS84 by `present.geography`;
- ``landing_shift.png``: each body's landing point x and y against the hour, the 3-sigma
  spread of an hour's campaign as bars, and with ``--aim`` the aimed rail setting;
- ``campaigns/<hour>/``: each hour's campaign (samples.parquet, dispersion.json), with ``-n``.

The set is written aside and swapped in whole (`io.result_sets.ResultSet`).
"""

from __future__ import annotations

import json
import math
from datetime import datetime
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from rtraj_cli.campaign.store import CAMPAIGN_SET
from rtraj_cli.io.result_sets import SetSpec
from rtraj_cli.io.results import write_atomic
from rtraj_cli.present.geography import SiteFrame, ellipse_outline, to_geodetic
from rtraj_cli.present.map_export import Area, MapContent, Mark, geojson_text, kml_text
from rtraj_cli.present.plot_axes import DPI, KM_ABOVE_M, SPENT_COLOURS, drawing, write_png

WINDOW_FILE = "window.json"
GEOJSON_FILE = "window.geojson"
KML_FILE = "window.kml"
SHIFT_PLOT = "landing_shift.png"
CAMPAIGNS_DIR = "campaigns"
VEHICLE_COLOUR = "#1f4e9c"
AIMED_COLOUR = "#d1495b"
RECOGNISED_BYTES = 2**26
THREE_SIGMA_CONTENT = 1.0 - math.exp(-(3**2) / 2.0)  # of a bivariate normal, as dispersion.json gives it


def is_window_set(directory: Path) -> bool:
    """Return whether a directory holds an `rtraj window` result set: a window.json with rtraj's version."""
    path = Path(directory) / WINDOW_FILE
    try:
        if not path.is_file() or path.stat().st_size > RECOGNISED_BYTES:
            return False
        content = json.loads(path.read_bytes())
    except (OSError, ValueError, RecursionError):
        return False
    return isinstance(content, dict) and isinstance(content.get("rtraj_version"), str)


WINDOW_SET = SetSpec(
    files=(WINDOW_FILE, GEOJSON_FILE, KML_FILE, SHIFT_PLOT),
    dirs={CAMPAIGNS_DIR: SetSpec(dirs={"*": CAMPAIGN_SET})},
    recognise=is_window_set,
    what="an `rtraj window` result directory",
)


def hour_directory_name(time_utc: str) -> str:
    """Return the name of an hour's campaign directory: ``20200222T1300Z`` of ``2020-02-22T13:00:00Z``."""
    compact = time_utc.replace("-", "").replace(":", "")
    return compact[:-3] + "Z" if compact.endswith("00Z") else compact


def site_of(document: dict) -> SiteFrame | None:
    """Return the site of a window on the map, or None when it has no longitude."""
    site = document["site"]
    if site["longitude_deg"] is None:
        return None
    return SiteFrame(site["latitude_deg"], site["longitude_deg"], site["elevation_m"], site["x_heading_deg"],
                     site.get("name") or "")  # fmt: skip


def window_map(document: dict, site: SiteFrame) -> MapContent:
    """Return the map of a window: the site, each hour's landing points, aimed points and 3-sigma ellipses."""
    content = MapContent(f"{document['title']}: launch window", site)
    content.marks.append(Mark(site.name or "launch site", "launch site", 0, site.longitude_deg, site.latitude_deg,
                              site.elevation_m, True, {"elevation_m": site.elevation_m}))  # fmt: skip
    for row in document["hours"]:
        when = row["time_utc"]
        for point in row["bodies"]:
            kind = "landing" if point["body"] == 0 else "impact"
            properties = {"time_utc": when, "body": point["body"], "x_m": point["x_m"], "y_m": point["y_m"],
                          "range_m": point["range_m"], "apogee_m": row["apogee_m"],
                          "ground_wind_m_s": row["ground_wind_m_s"]}  # fmt: skip
            content.marks.append(_mark(site, f"{point['name']} {kind} {when}", kind, point["body"], point["x_m"],
                                       point["y_m"], properties))  # fmt: skip
        aimed = row["aim"]
        if aimed is not None:
            x, y = aimed["landing_aimed_m"]
            properties = {"time_utc": when, "body": 0, "x_m": x, "y_m": y,
                          "rail_inclination_deg": aimed["rail_inclination_deg"],
                          "rail_azimuth_deg": aimed["rail_azimuth_deg"], "rail_heading_deg": aimed["rail_heading_deg"],
                          "reached": aimed["reached"]}  # fmt: skip
            content.marks.append(_mark(site, f"aimed landing {when}", "aimed landing", 0, x, y, properties))
        for body in (row["campaign"] or {}).get("bodies", []):
            if body["semi_major_3sigma_m"] is None:
                continue
            ellipse = {"centre_m": [body["mean_x_m"], body["mean_y_m"]], "orientation_deg": body["orientation_deg"],
                       "semi_major_m": body["semi_major_3sigma_m"], "semi_minor_m": body["semi_minor_3sigma_m"]}
            x, y = ellipse_outline(ellipse)
            lat, lon, _ = to_geodetic(site, x, y, np.zeros_like(x))
            if 0.5 * float(np.sum(lon[:-1] * lat[1:] - lon[1:] * lat[:-1])) < 0.0:  # counter-clockwise (RFC 7946)
                lon, lat, x, y = lon[::-1], lat[::-1], x[::-1], y[::-1]
            content.areas.append(Area(f"3-sigma {body['name']} ellipse {when}", body["body"], 3, THREE_SIGMA_CONTENT,
                                      lon, lat, x, y))  # fmt: skip
    return content


def _mark(site: SiteFrame, name: str, kind: str, body: int, x: float, y: float, properties: dict) -> Mark:
    lat, lon, alt = to_geodetic(site, x, y, 0.0)
    return Mark(name, kind, body, float(lon), float(lat), float(alt), True, properties)


def _hours(document: dict) -> list[datetime]:
    return [datetime.fromisoformat(row["time_utc"].replace("Z", "+00:00")) for row in document["hours"]]


def landing_shift_figure(document: dict) -> Figure:
    """Return each body's landing x and y [m] against the hour (UTC), the aimed setting below with --aim.

    Lines: the configured setting's landing points (rtraj run's of each hour) and, with
    --aim, the aimed setting's; bars: an hour's campaign mean and 3-sigma spread along
    the axis, flown at the aimed setting with --aim.
    """
    hours, rows = _hours(document), document["hours"]
    aimed = document["aim"]
    figure = Figure(figsize=(7.4, 7.6 if aimed else 5.6), layout="constrained")
    panels = figure.subplots(3 if aimed else 2, 1, sharex=True)
    names = [point["name"] for point in rows[0]["bodies"]]
    setting = "aimed setting" if aimed else "configured setting"
    reach = [abs(point[key]) for row in rows for point in row["bodies"] for key in ("x_m", "y_m")]
    factor, unit = (1000.0, "km") if max(reach, default=0.0) > KM_ABOVE_M else (1.0, "m")
    for index, name in enumerate(names):
        colour = VEHICLE_COLOUR if index == 0 else SPENT_COLOURS[(index - 1) % len(SPENT_COLOURS)]
        label = "vehicle landing" if index == 0 else f"{name.replace('stage', 'stage ')} impact"
        for axis, (axes, key) in enumerate(((panels[0], "x_m"), (panels[1], "y_m"))):
            values = [_point(row, name, key) / factor for row in rows]
            axes.plot(hours, values, "o-", color=colour, label=f"{label}, configured setting", markersize=4,
                      linewidth=1.3)  # fmt: skip
            if aimed and index == 0:
                aimed_points = [row["aim"]["landing_aimed_m"][axis] / factor for row in rows]
                axes.plot(hours, aimed_points, "^--", color=AIMED_COLOUR, label="vehicle landing, aimed setting",
                          markersize=4, linewidth=1.1)  # fmt: skip
            bars = [_spread(row, name, "std_" + key) for row in rows]
            if any(bar is not None for bar in bars):
                centres = [_spread(row, name, "mean_" + key) for row in rows]
                axes.errorbar(hours, [np.nan if c is None else c / factor for c in centres],
                              yerr=[0.0 if b is None else 3.0 * b / factor for b in bars], fmt="_", color=colour,
                              alpha=0.6, capsize=3, label=f"{label}: campaign mean, 3 sigma ({setting})")  # fmt: skip
    panels[0].set_ylabel(f"landing x [{unit}]")
    panels[1].set_ylabel(f"landing y [{unit}]")
    for axes in panels[:2]:
        axes.axhline(0.0, color="#2a9d55", linewidth=0.8, linestyle=":")
        axes.grid(alpha=0.3)
    panels[0].legend(fontsize=7, loc="best")
    if aimed:
        _aim_panel(panels[2], hours, rows)
    _time_axis(panels[-1], hours)
    heading = document["site"]["x_heading_deg"]
    figure.suptitle(f"{document['title']}\nlanding points by hour (the frame's x toward {heading:g} deg from north, "
                    "y 90 deg left of it)", fontsize=10)  # fmt: skip
    return figure


def _aim_panel(axes, hours: list[datetime], rows: list[dict]) -> None:
    axes.plot(hours, [row["aim"]["rail_inclination_deg"] for row in rows], "s-", color="#6a4c93", markersize=4,
              label="inclination from the vertical")  # fmt: skip
    axes.set_ylabel("aimed inclination [deg]")
    twin = axes.twinx()
    twin.plot(hours, [row["aim"]["rail_heading_deg"] for row in rows], "d--", color="#e09f1f", markersize=4,
              label="heading from north")  # fmt: skip
    twin.set_ylabel("aimed heading [deg]")
    axes.grid(alpha=0.3)
    axes.legend(handles=[*axes.get_lines(), *twin.get_lines()], fontsize=7, loc="center left")


def _time_axis(axes, hours: list[datetime]) -> None:
    """Label the hours as HH:MM, the date in the axis label (and on the ticks if the window spans days)."""
    from matplotlib.dates import DateFormatter

    one_day = hours[0].date() == hours[-1].date()
    axes.xaxis.set_major_formatter(DateFormatter("%H:%M" if one_day else "%m-%d %H:%M"))
    axes.set_xlabel(f"time [UTC], {hours[0]:%Y-%m-%d}" if one_day else "time [UTC]")
    for label in axes.get_xticklabels():
        label.set_rotation(0 if one_day else 30)


def _point(row: dict, name: str, key: str) -> float:
    point = next((p for p in row["bodies"] if p["name"] == name), None)
    return np.nan if point is None else point[key]


def _spread(row: dict, name: str, key: str):
    campaign = row["campaign"]
    if campaign is None:
        return None
    body = next((b for b in campaign["bodies"] if b["name"] == name), None)
    return None if body is None else body.get(key)


def write_window(directory: Path, document: dict) -> list[Path]:
    """Write window.json, the maps (where the site has a longitude) and the plot into ``directory``."""
    directory = Path(directory)
    text = json.dumps(document, indent=2, allow_nan=False) + "\n"
    paths = [directory / WINDOW_FILE]
    write_atomic(paths[0], lambda path: path.write_text(text, encoding="utf-8"))
    site = site_of(document)
    if site is not None:
        content = window_map(document, site)
        for name, writer in ((GEOJSON_FILE, geojson_text), (KML_FILE, kml_text)):
            paths.append(directory / name)
            written = writer(content)
            write_atomic(paths[-1], lambda path, t=written: path.write_text(t, encoding="utf-8"))
    with drawing():
        figure = landing_shift_figure(document)
        paths.append(directory / SHIFT_PLOT)
        write_atomic(paths[-1], lambda path: write_png(figure, path, DPI))
    return paths
