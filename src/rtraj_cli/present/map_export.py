"""A flight's or a campaign's results on the map: KML, GeoJSON (RFC 7946) and CSV.

One content model, :class:`MapContent` (lines, points, polygons in WGS84 longitude,
latitude and altitude above sea level), built from the result files alone by
:func:`flight_content` or :func:`campaign_content`, then written by :func:`kml_text`
(simplekml), :func:`geojson_text` or :func:`csv_text`. Where the frame O lies on the
Earth is ``rtraj_cli.present.geography``.
"""

from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from xml.sax.saxutils import escape as xml_escape

import numpy as np

from rtraj_cli.errors import InputError
from rtraj_cli.io.results import (
    campaign_config,
    check_campaign,
    is_campaign,
    read_resolved_config,
    read_results,
)
from rtraj_cli.present import map_range
from rtraj_cli.present.geography import SiteFrame, ellipse_outline, site_frame, to_geodetic
from rtraj_cli.present.tables import noise_floors

FORMATS = ("kml", "geojson", "csv")
SUFFIXES = {"kml": ".kml", "geojson": ".geojson", "csv": ".csv"}
# KML colours are aabbggrr; one per body (the vehicle, then each spent stage), as the plots
BODY_COLOURS = ("#1f4e9c", "#7f7f7f", "#8c564b", "#bcbd22", "#17becf")
SIGMA_COLOURS = {1: "#d1495b", 2: "#e09f1f", 3: "#6a4c93"}
# Enough decimals for 0.1 mm: a degree of latitude is 111 km; RFC 7946 leaves precision open.
LONLAT_DECIMALS = 9
ALTITUDE_DECIMALS = 4


@dataclass
class Line:
    """A 3-D path: a body's trajectory."""

    name: str
    body: int
    lon: np.ndarray
    lat: np.ndarray
    alt: np.ndarray  # [m] above sea level


@dataclass
class Mark:
    """A point with what it is (kind) and its figures (properties, SI with units in the names)."""

    name: str
    kind: str  # launch site, event, landing, impact, sample landing, sample impact, mean landing
    body: int
    lon: float
    lat: float
    alt: float  # [m] above sea level
    on_ground: bool
    properties: dict = field(default_factory=dict)


@dataclass
class Area:
    """A k-sigma landing or impact ellipse: a closed, counter-clockwise ring."""

    name: str
    body: int
    sigma: int
    probability: float
    lon: np.ndarray
    lat: np.ndarray
    x: np.ndarray  # [m] the ring in the frame O, for the CSV
    y: np.ndarray


@dataclass
class MapContent:
    """What a map export holds, in geodetic coordinates."""

    title: str
    site: SiteFrame
    lines: list[Line] = field(default_factory=list)
    marks: list[Mark] = field(default_factory=list)
    areas: list[Area] = field(default_factory=list)
    csv_header: tuple[str, ...] = ()
    csv_rows: list[tuple] = field(default_factory=list)
    range_areas: list = field(default_factory=list)  # map_range.RangeArea: a campaign's [range] areas


def _body_name(body: int) -> str:
    return "vehicle" if body == 0 else f"stage {body} (spent)"


def _mark(site: SiteFrame, name, kind, body, x, y, z, on_ground, properties) -> Mark:
    lat, lon, alt = to_geodetic(site, x, y, z)
    return Mark(name, kind, body, float(lon), float(lat), float(alt), on_ground, properties)


def _site_mark(site: SiteFrame) -> Mark:
    label = site.name or "launch site"
    properties = {"latitude_deg": site.latitude_deg, "longitude_deg": site.longitude_deg,
                  "elevation_m": site.elevation_m, "x_heading_deg": site.x_heading_deg}  # fmt: skip
    return Mark(label, "launch site", 0, site.longitude_deg, site.latitude_deg, site.elevation_m, True, properties)


def flight_content(directory: str | Path) -> MapContent:
    """Return the map of a flight directory: each body's path, the events, landing and impacts."""
    directory = Path(directory)
    results = read_results(directory)
    config, source = read_resolved_config(directory, results.config_toml)
    site = site_frame(config, source)
    title = str(config.get("title") or site.name or directory.name)
    content = MapContent(title, site)
    content.marks.append(_site_mark(site))
    header = ("body", "seq", "t_s", "x_m", "y_m", "z_m", "latitude_deg", "longitude_deg", "altitude_msl_m")
    content.csv_header = header
    for body in results.bodies:
        track = results.for_body(body).trajectory
        lat, lon, alt = to_geodetic(site, track["x"], track["y"], track["z"])
        content.lines.append(Line(_body_name(body), body, lon, lat, alt))
        for row in zip(track["seq"], track["t"], track["x"], track["y"], track["z"], lat, lon, alt):
            content.csv_rows.append((body, int(row[0]), *(float(v) for v in row[1:])))
    events = results.events
    bodies = events.get("body", np.zeros(len(events["seq"]), dtype=int))
    # a map's popup shows rounding as 0 (Ma 6.6e-19 on the pad), as the tables do; the
    # points' coordinates and the CSV keep every value (present.tables.noise_floors)
    floors = noise_floors(results, ("z", "v", "Ma", "x", "y"))

    def rounded(value, name: str):
        return value if value is None or (abs(value) >= floors[name] and value != 0) else 0.0

    def shown(name: str, i: int) -> float:
        return rounded(float(events[name][i]), name)

    for i in range(len(events["seq"])):
        body, z = int(bodies[i]), shown("z", i)
        properties = {
            "event": str(events["name"][i]), "seq": int(events["seq"][i]), "body": body,
            "t_s": float(events["t"][i]), "altitude_above_site_m": z,
            "altitude_msl_m": site.elevation_m + z, "speed_m_s": shown("v", i),
            "mach": shown("Ma", i), "x_m": shown("x", i), "y_m": shown("y", i),
        }  # fmt: skip
        name = str(events["name"][i]) if body == 0 else f"{events['name'][i]} (stage {body})"
        content.marks.append(_mark(site, name, "event", body, events["x"][i], events["y"][i], events["z"][i], False,
                                   properties))  # fmt: skip
    summary = results.summary
    x, y = summary.get("landing_x_m"), summary.get("landing_y_m")
    if x is not None and y is not None:
        properties = {"x_m": rounded(x, "x"), "y_m": rounded(y, "y"), "range_m": summary.get("landing_range_m"),
                      "t_s": summary.get("flight_time_s"), "body": 0}  # fmt: skip
        content.marks.append(_mark(site, "landing point", "landing", 0, x, y, 0.0, True, properties))
    for number, body in enumerate(summary.get("bodies") or [], start=1):
        if body.get("impact_x_m") is None:
            continue
        x, y = body["impact_x_m"], body["impact_y_m"]
        properties = {"x_m": rounded(x, "x"), "y_m": rounded(y, "y"), "range_m": body.get("impact_range_m"),
                      "t_s": body.get("impact_time_s"),
                      "speed_m_s": body.get("impact_speed_m_s"), "body": number}  # fmt: skip
        content.marks.append(_mark(site, f"{body['name']} impact", "impact", number, x, y, 0.0, True, properties))
    return content


def _ok_points(samples, x_name: str, y_name: str) -> list[tuple[int, float, float]]:
    """Return (sample, x, y) of the samples that flew and have the point."""
    if x_name not in samples.column_names:
        return []
    rows = zip(samples.column("sample").to_pylist(), samples.column("status").to_pylist(),
               samples.column(x_name).to_pylist(), samples.column(y_name).to_pylist())  # fmt: skip
    return [(int(s), float(x), float(y)) for s, status, x, y in rows
            if status == "ok" and x is not None and y is not None and math.isfinite(x) and math.isfinite(y)]  # fmt: skip


def no_ellipses_error(directory: Path, statistics: dict) -> InputError:
    """Return the error of a campaign whose dispersion.json has no landing ellipses."""
    ok = statistics.get("counts", {}).get("ok", 0)
    return InputError(
        f"{directory}/dispersion.json: the campaign has no landing ellipses ({ok} flight(s) succeeded; "
        "the ellipses need at least 2): fly more samples (rtraj montecarlo -n N, N >= 2)"
    )


def campaign_content(directory: str | Path) -> MapContent:
    """Return the map of a campaign: every sample's landing and impact points, the ellipses."""
    from rtraj_cli.campaign.run import read_campaign

    directory = Path(directory)
    samples, statistics = read_campaign(directory)
    statistics = check_campaign(samples, statistics, directory)
    landing = statistics["landing"]
    if not landing.get("ellipses"):
        raise no_ellipses_error(directory, statistics)
    config, source = campaign_config(samples, directory)
    site = site_frame(config, source)
    title = f"{config.get('title') or site.name or directory.name}: {statistics.get('samples')} flights"
    content = MapContent(title, site)
    content.marks.append(_site_mark(site))
    content.csv_header = ("kind", "body", "sample", "sigma", "vertex", "x_m", "y_m", "latitude_deg",
                          "longitude_deg", "altitude_msl_m")  # fmt: skip
    groups = [(0, "landing", landing, "landing_x_m", "landing_y_m")]
    for name, impacts in (statistics.get("impacts") or {}).items():
        groups.append((int(name.removeprefix("stage")), "impact", impacts, f"{name}_impact_x_m", f"{name}_impact_y_m"))
    for body, kind, found, x_name, y_name in groups:
        points = _ok_points(samples, x_name, y_name)
        if points:
            ids, x, y = (np.array(v) for v in zip(*points))
            lat, lon, alt = to_geodetic(site, x, y, map_range.ground_z(samples, x_name, ids, site.elevation_m))
            for i in range(len(ids)):
                properties = {"sample": int(ids[i]), "body": body, "x_m": float(x[i]), "y_m": float(y[i])}
                content.marks.append(Mark(f"sample {ids[i]}", f"sample {kind}", body, float(lon[i]), float(lat[i]),
                                          float(alt[i]), True, properties))  # fmt: skip
                content.csv_rows.append((f"sample {kind}", body, int(ids[i]), "", "", float(x[i]), float(y[i]),
                                         float(lat[i]), float(lon[i]), float(alt[i])))  # fmt: skip
        if found.get("centre_m"):
            cx, cy = found["centre_m"]
            properties = {"body": body, "x_m": cx, "y_m": cy, "n": found.get("n")}
            content.marks.append(_mark(site, f"mean {kind} point ({_body_name(body)})", f"mean {kind}", body,
                                       cx, cy, 0.0, True, properties))  # fmt: skip
        for ellipse in found.get("ellipses") or []:
            x, y = ellipse_outline(ellipse)
            lat, lon, alt = to_geodetic(site, x, y, np.zeros_like(x))
            lon, lat, x, y, alt = _counter_clockwise(lon, lat, x, y, alt)
            sigma = int(ellipse["sigma"])
            label = f"{sigma}-sigma {kind} ellipse, {_body_name(body)} ({ellipse['probability']:.1%})"
            content.areas.append(Area(label, body, sigma, float(ellipse["probability"]), lon, lat, x, y))
            for vertex in range(len(x)):
                content.csv_rows.append((f"{kind} ellipse", body, "", sigma, vertex, float(x[vertex]),
                                         float(y[vertex]), float(lat[vertex]), float(lon[vertex]),
                                         float(alt[vertex])))  # fmt: skip
    map_range.add_range(content, statistics)
    return content


def _counter_clockwise(lon, lat, *others):
    """Return a closed ring's arrays reversed if it turns clockwise in longitude-latitude."""
    area = 0.5 * float(np.sum(lon[:-1] * lat[1:] - lon[1:] * lat[:-1]))
    if area >= 0.0:
        return (lon, lat, *others)
    return tuple(a[::-1].copy() for a in (lon, lat, *others))


def map_content(directory: str | Path) -> MapContent:
    """Return the map of a flight or a campaign directory (one with samples.parquet)."""
    directory = Path(directory)
    if not directory.is_dir():
        raise InputError(f"{directory}: not a directory of rtraj results (`rtraj run` or `rtraj montecarlo`)")
    return campaign_content(directory) if is_campaign(directory) else flight_content(directory)


# ---------------------------------------------------------------------------- GeoJSON


def _position(lon: float, lat: float, alt: float) -> list[float]:
    return [round(float(lon), LONLAT_DECIMALS), round(float(lat), LONLAT_DECIMALS), round(float(alt), ALTITUDE_DECIMALS)]


def _clean(properties: dict) -> dict:
    """Return properties JSON can hold: no NaN (null instead)."""
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in properties.items()}


def geojson_text(content: MapContent) -> str:
    """Return an RFC 7946 FeatureCollection: positions longitude, latitude, altitude MSL [m]."""
    features = []
    for line in content.lines:
        coordinates = [_position(*p) for p in zip(line.lon, line.lat, line.alt)]
        features.append({"type": "Feature", "geometry": {"type": "LineString", "coordinates": coordinates},
                         "properties": {"name": line.name, "kind": "trajectory", "body": line.body}})  # fmt: skip
    for mark in content.marks:
        properties = {"name": mark.name, "kind": mark.kind, "body": mark.body, **_clean(mark.properties)}
        features.append({"type": "Feature", "geometry": {"type": "Point",
                         "coordinates": _position(mark.lon, mark.lat, mark.alt)}, "properties": properties})  # fmt: skip
    for area in content.areas:
        ring = [[round(float(lon), LONLAT_DECIMALS), round(float(lat), LONLAT_DECIMALS)]
                for lon, lat in zip(area.lon, area.lat)]  # fmt: skip
        ring[-1] = list(ring[0])  # closed exactly, whatever the rounding
        properties = {"name": area.name, "kind": "ellipse", "body": area.body, "sigma": area.sigma,
                      "probability": area.probability}  # fmt: skip
        features.append({"type": "Feature", "geometry": {"type": "Polygon", "coordinates": [ring]},
                         "properties": properties})  # fmt: skip
    features += map_range.geojson_features(content, LONLAT_DECIMALS)
    collection = {"type": "FeatureCollection", "name": content.title, "features": features}
    return json.dumps(collection, separators=(",", ":"), allow_nan=False) + "\n"


# ---------------------------------------------------------------------------- KML


def _kml_colour(hex_colour: str, alpha: int = 255) -> str:
    """Return a #rrggbb colour as KML's aabbggrr."""
    r, g, b = hex_colour[1:3], hex_colour[3:5], hex_colour[5:7]
    return f"{alpha:02x}{b}{g}{r}"


def _description(properties: dict) -> str:
    parts = []
    for key, value in properties.items():
        if isinstance(value, float):
            value = f"{value:.6g}"
        parts.append(f"{key}: {value}")
    return "; ".join(parts)


# KML 2.2 (ogckml22.xsd) fixes the order of a feature's children: these come before its
# styles, everything else after. simplekml writes a container's styles first, and ids that
# are bare numbers, which xs:ID does not allow; conform() moves and renames them.
_BEFORE_STYLES = {"name", "visibility", "open", "author", "link", "address", "AddressDetails", "phoneNumber",
                  "Snippet", "snippet", "description", "Camera", "LookAt", "TimeStamp", "TimeSpan", "styleUrl"}  # fmt: skip
# and a geometry's: simplekml writes them in the order they were set
_GEOMETRY_ORDER = {"extrude": 0, "tessellate": 1, "altitudeMode": 2, "coordinates": 3, "outerBoundaryIs": 3,
                   "innerBoundaryIs": 4}  # fmt: skip
_GEOMETRIES = {"Point", "LineString", "LinearRing", "Polygon"}
KML_NAMESPACE = "http://www.opengis.net/kml/2.2"


def conform(text: str) -> str:
    """Return simplekml's KML rearranged to the KML 2.2 schema's order, with xs:ID-valid ids."""
    import xml.etree.ElementTree as ElementTree

    ElementTree.register_namespace("", KML_NAMESPACE)
    ElementTree.register_namespace("gx", "http://www.google.com/kml/ext/2.2")
    root = ElementTree.fromstring(text.encode())
    style_tags = {f"{{{KML_NAMESPACE}}}Style", f"{{{KML_NAMESPACE}}}StyleMap"}
    for element in root.iter():
        if element.get("id", "").isdigit():
            element.set("id", f"rtraj-{element.get('id')}")
        if element.tag == f"{{{KML_NAMESPACE}}}styleUrl" and (element.text or "").startswith("#"):
            element.text = f"#rtraj-{element.text[1:]}"
        if element.tag.rsplit("}", 1)[-1] in _GEOMETRIES:
            children = sorted(element, key=lambda child: _GEOMETRY_ORDER.get(child.tag.rsplit("}", 1)[-1], 9))
            element[:] = children
        styles = [child for child in element if child.tag in style_tags]
        if not styles:
            continue
        for style in styles:
            element.remove(style)
        children = list(element)
        at = 0
        for index, child in enumerate(children):
            if child.tag.rsplit("}", 1)[-1] in _BEFORE_STYLES:
                at = index + 1
        for offset, style in enumerate(styles):
            element.insert(at + offset, style)
    ElementTree.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ElementTree.tostring(root, encoding="unicode") + "\n"


def kml_text(content: MapContent) -> str:
    """Return a KML 2.2 document (simplekml): trajectories, points and ellipses in folders."""
    import simplekml

    kml = simplekml.Kml(name=content.title)
    line_styles, point_styles, sample_styles = {}, {}, {}
    for body in sorted({line.body for line in content.lines} | {mark.body for mark in content.marks}):
        colour = BODY_COLOURS[body % len(BODY_COLOURS)]
        line_style = simplekml.Style()
        line_style.linestyle.color = _kml_colour(colour)
        line_style.linestyle.width = 3 if body == 0 else 2
        line_styles[body] = line_style
        point_style = simplekml.Style()
        point_style.iconstyle.color = _kml_colour(colour)
        point_style.iconstyle.scale = 0.8
        point_style.labelstyle.scale = 0.8
        point_styles[body] = point_style
        sample_style = simplekml.Style()  # a campaign's many points: small, unlabelled
        sample_style.iconstyle.color = _kml_colour(colour)
        sample_style.iconstyle.scale = 0.4
        sample_style.labelstyle.scale = 0
        sample_styles[body] = sample_style
    if content.lines:
        folder = kml.newfolder(name="Trajectories (altitude above sea level)")
        for line in content.lines:
            path = folder.newlinestring(name=line.name, coords=list(zip(line.lon.tolist(), line.lat.tolist(),
                                                                         line.alt.tolist())))  # fmt: skip
            path.altitudemode = simplekml.AltitudeMode.absolute
            path.style = line_styles[line.body]
    folders = {}
    for mark in content.marks:
        if mark.kind not in folders:
            folders[mark.kind] = kml.newfolder(name=mark.kind)
        point = folders[mark.kind].newpoint(name=mark.name, coords=[(mark.lon, mark.lat, mark.alt)])
        point.description = _description(mark.properties)
        if not mark.on_ground:  # clampToGround is KML's default
            point.altitudemode = simplekml.AltitudeMode.absolute
        for key, value in mark.properties.items():
            # simplekml escapes names and descriptions, not a Data's value
            point.extendeddata.newdata(key, "" if value is None else xml_escape(str(value)))
        point.style = (sample_styles if mark.kind.startswith("sample") else point_styles)[mark.body]
    if content.areas:
        folder = kml.newfolder(name="Ellipses")
        for area in content.areas:
            polygon = folder.newpolygon(name=area.name, outerboundaryis=list(zip(area.lon.tolist(), area.lat.tolist())))
            polygon.altitudemode = simplekml.AltitudeMode.clamptoground
            polygon.tessellate = 1
            polygon.description = f"{area.sigma}-sigma ellipse; {area.probability:.1%} of a bivariate normal inside"
            polygon.style = _area_style(simplekml, area.sigma, area.body)
    map_range.add_kml(kml, content, _kml_colour)
    return conform(kml.kml(format=False))  # unformatted: simplekml formats through minidom, slowly


def _area_style(simplekml, sigma: int, body: int):
    style = simplekml.Style()
    colour = SIGMA_COLOURS.get(sigma, "#3d3d3d")
    style.linestyle.color = _kml_colour(colour)
    style.linestyle.width = 2 if body == 0 else 1.5
    style.polystyle.color = _kml_colour(colour, 40)
    return style


# ---------------------------------------------------------------------------- CSV


def csv_text(content: MapContent) -> str:
    """Return the CSV of the content: a flight's trajectory points, or a campaign's points and
    ellipse vertices, each with its frame and geodetic coordinates."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(content.csv_header)
    for row in content.csv_rows:
        writer.writerow([f"{v:.12g}" if isinstance(v, float) else v for v in row])
    return buffer.getvalue()


WRITERS = {"kml": kml_text, "geojson": geojson_text, "csv": csv_text}
