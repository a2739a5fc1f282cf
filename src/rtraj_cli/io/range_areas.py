"""The range's areas from their files: GeoJSON and KML polygons, as lon/lat rings.

``[range] boundary`` (where every body must land) and ``keep_out`` (where none may) name
files that ranges and map tools write: a GeoJSON file (RFC 7946: a FeatureCollection, a
Feature or a bare geometry; Polygon, MultiPolygon or a GeometryCollection of them) or a KML
file (Google Earth, QGIS: every ``<Polygon>`` of its placemarks, with its
``innerBoundaryIs`` holes). What this module returns is the rings as numbers, longitude
first; `rtraj_cli.analysis.containment` makes the shapes (shapely) and places them in the
frame. Anything that is not a polygon (a point, a line, a KMZ archive, no polygon at all) is
one line naming the file.
"""

from __future__ import annotations

import json
import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass

import numpy as np

from rtraj_cli.errors import InputError
from rtraj_cli.io.textfiles import read_bytes

AREA_FILE_LIMIT = 64 * 1024 * 1024  # [bytes] a county's roads in GeoJSON are a few MB
ALLOWED = "GeoJSON Polygon or MultiPolygon geometries, or KML <Polygon> elements"


@dataclass(frozen=True)
class AreaPolygon:
    """One polygon of an area file: its outer ring and its holes, each an (n, 2) array of
    longitude, latitude [deg]."""

    shell: np.ndarray
    holes: tuple[np.ndarray, ...] = ()


def read_area(path: str, key: str) -> list[AreaPolygon]:
    """Return the polygons of a GeoJSON or KML file; raise InputError naming `key` and the file."""
    try:
        data = read_bytes(path, "range area file", AREA_FILE_LIMIT)
    except InputError as error:
        raise InputError(f"{key}: {error}") from None
    where = f"{key} {path}"
    if data[:2] == b"PK":
        raise InputError(f"{where}: a zip archive (KMZ?); unzip it and give its .kml file, or give {ALLOWED}")
    text = data.decode("utf-8-sig", errors="replace").lstrip()
    if text.startswith("{"):
        polygons = _geojson(text, where)
    elif text.startswith("<"):
        polygons = _kml(text, where)
    else:
        raise InputError(f"{where}: neither GeoJSON nor KML; give {ALLOWED}")
    if not polygons:
        raise InputError(f"{where}: holds no polygon; give {ALLOWED}")
    return polygons


def _ring(points, where: str) -> np.ndarray:
    """Return a ring's (n, 2) longitudes and latitudes [deg], checked."""
    try:
        ring = np.array([[float(p[0]), float(p[1])] for p in points], dtype=float)
    except (TypeError, ValueError, IndexError):
        raise InputError(f"{where}: a polygon's ring is not a list of [longitude, latitude] positions") from None
    if len(ring) < 4 or not np.isfinite(ring).all():
        raise InputError(f"{where}: a polygon's ring needs at least 4 finite positions (the first repeated last)")
    if not ((-180.0 <= ring[:, 0]) & (ring[:, 0] <= 180.0) & (np.abs(ring[:, 1]) <= 90.0)).all():
        raise InputError(f"{where}: a position is outside longitude [-180, 180], latitude [-90, 90] deg")
    return ring


def _geojson(text: str, where: str) -> list[AreaPolygon]:
    try:
        document = json.loads(text)
    except (json.JSONDecodeError, RecursionError) as error:
        raise InputError(f"{where}: not valid JSON ({error})") from None
    polygons: list[AreaPolygon] = []

    def geometry(item, depth: int = 0) -> None:
        if not isinstance(item, dict) or depth > 32:
            raise InputError(f"{where}: a GeoJSON object must be a JSON object with a \"type\"")
        kind = item.get("type")
        if kind == "FeatureCollection":
            for feature in item.get("features") or []:
                geometry(feature, depth + 1)
        elif kind == "Feature":
            if item.get("geometry") is not None:
                geometry(item["geometry"], depth + 1)
        elif kind == "GeometryCollection":
            for part in item.get("geometries") or []:
                geometry(part, depth + 1)
        elif kind == "Polygon":
            polygons.append(_rings(item.get("coordinates"), where))
        elif kind == "MultiPolygon":
            for coordinates in item.get("coordinates") or []:
                polygons.append(_rings(coordinates, where))
        else:
            raise InputError(f"{where}: a GeoJSON {kind!r} is not a polygon; give {ALLOWED}")

    geometry(document)
    return polygons


def _rings(coordinates, where: str) -> AreaPolygon:
    if not isinstance(coordinates, list) or not coordinates:
        raise InputError(f"{where}: a Polygon's coordinates must be a list of rings")
    rings = [_ring(ring, where) for ring in coordinates]
    return AreaPolygon(rings[0], tuple(rings[1:]))


def _local(tag: str) -> str:
    return tag.rsplit("}", 1)[-1]


def _kml_ring(element, where: str) -> np.ndarray:
    text = next((child.text for child in element.iter() if _local(child.tag) == "coordinates"), None)
    if not text or not text.split():
        raise InputError(f"{where}: a <Polygon> ring has no <coordinates>")
    positions = []
    for token in text.split():  # "lon,lat[,alt]" tuples separated by white space
        parts = token.split(",")
        try:
            positions.append((float(parts[0]), float(parts[1])))
        except (ValueError, IndexError):
            raise InputError(f"{where}: a <coordinates> tuple {token!r} is not lon,lat[,alt]") from None
    return _ring(positions, where)


def _kml(text: str, where: str) -> list[AreaPolygon]:
    try:
        root = ElementTree.fromstring(text)
    except ElementTree.ParseError as error:
        raise InputError(f"{where}: not valid XML ({error})") from None
    if _local(root.tag) != "kml":
        raise InputError(f"{where}: an XML file whose root is <{_local(root.tag)}>, not <kml>; give {ALLOWED}")
    polygons = []
    for element in root.iter():
        if _local(element.tag) != "Polygon":
            continue
        outer = [child for child in element if _local(child.tag) == "outerBoundaryIs"]
        if len(outer) != 1:
            raise InputError(f"{where}: a <Polygon> must have one <outerBoundaryIs>")
        holes = tuple(_kml_ring(child, where) for child in element if _local(child.tag) == "innerBoundaryIs")
        polygons.append(AreaPolygon(_kml_ring(outer[0], where), holes))
    if not polygons:
        others = sorted({_local(e.tag) for e in root.iter()} & {"Point", "LineString", "LinearRing", "Model"})
        if others:
            raise InputError(f"{where}: its <{others[0]}> is not a polygon; give {ALLOWED}")
    return polygons

