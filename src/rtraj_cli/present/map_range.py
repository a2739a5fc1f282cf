"""The range's areas on the maps (`rtraj export` of a campaign): the boundary and the keep-out
zones as polygons (holes kept), and the sample points that count against the range marked.

From dispersion.json's ``containment`` section alone (present/ reads stored results): its
``outlines`` are the areas as the campaign placed them in the frame, turned back into
longitude and latitude here; its ``samples`` are the points outside the boundary or in a zone.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtraj_cli.present.geography import to_geodetic

RANGE_COLOURS = {"boundary": "#1d3557", "keep_out": "#d62828"}


@dataclass
class RangeArea:
    """A [range] area in longitude and latitude: its polygons, each [exterior, *holes] of (n, 2) rings."""

    name: str
    kind: str  # "boundary" or "keep_out"
    path: str
    polygons: list[list[np.ndarray]]


def add_range(content, statistics: dict) -> None:
    """Add a campaign's range areas to a map's content and mark its sample points against the range."""
    section = statistics.get("containment")
    if not section:
        return
    for outline in section["outlines"]:
        polygons = []
        for polygon in outline["polygons"]:
            rings = []
            for ring in (polygon["exterior"], *polygon["interiors"]):
                xy = np.asarray(ring, dtype=float)
                lat, lon, _ = to_geodetic(content.site, xy[:, 0], xy[:, 1], np.zeros(len(xy)))
                rings.append(np.column_stack([lon, lat]))
            polygons.append(rings)
        content.range_areas.append(RangeArea(outline["name"], outline["kind"], outline["path"], polygons))
    against: dict[tuple[int, int], list[str]] = {}
    for point in section["samples"]:
        body = 0 if point["body"] == "vehicle" else int(point["body"].removeprefix("stage"))
        against.setdefault((point["sample"], body), []).append(point["where"])
    for mark in content.marks:
        if mark.kind.startswith("sample") and (mark.properties.get("sample"), mark.body) in against:
            mark.properties["against_range"] = "; ".join(against[mark.properties["sample"], mark.body])


def _ring(ring: np.ndarray, decimals: int) -> list[list[float]]:
    coordinates = np.round(ring, decimals).tolist()
    coordinates[-1] = list(coordinates[0])  # closed exactly, whatever the rounding
    return coordinates


def geojson_features(content, decimals: int) -> list[dict]:
    """Return the range areas as GeoJSON MultiPolygon features (RFC 7946: exteriors counter-clockwise)."""
    import shapely
    from shapely.geometry import mapping

    features = []
    for area in content.range_areas:
        shape = shapely.MultiPolygon([shapely.Polygon(rings[0], rings[1:]) for rings in area.polygons])
        shape = shapely.orient_polygons(shape) if hasattr(shapely, "orient_polygons") else _oriented(shape)
        geometry = mapping(shape)
        geometry["coordinates"] = [[_ring(np.asarray(r), decimals) for r in polygon] for polygon in geometry["coordinates"]]
        features.append({"type": "Feature", "geometry": {"type": "MultiPolygon", "coordinates": geometry["coordinates"]},
                         "properties": {"name": area.name, "kind": f"range {area.kind.replace('_', '-')}",
                                        "file": area.path}})  # fmt: skip
    return features


def _oriented(shape):
    """Return a MultiPolygon with counter-clockwise exteriors and clockwise holes (shapely < 2.1)."""
    import shapely

    return shapely.MultiPolygon([shapely.geometry.polygon.orient(p, 1.0) for p in shape.geoms])


def add_kml(kml, content, colour_of) -> None:
    """Add the range areas to a simplekml document, a folder of polygons (holes kept)."""
    import simplekml

    if not content.range_areas:
        return
    folder = kml.newfolder(name="Range areas")
    for area in content.range_areas:
        style = simplekml.Style()
        colour = RANGE_COLOURS[area.kind]
        style.linestyle.color = colour_of(colour)
        style.linestyle.width = 2
        style.polystyle.color = colour_of(colour, 0 if area.kind == "boundary" else 70)
        for rings in area.polygons:
            polygon = folder.newpolygon(name=f"{area.kind.replace('_', '-')}: {area.name}",
                                        outerboundaryis=[tuple(p) for p in rings[0].tolist()],
                                        innerboundaryis=[[tuple(p) for p in hole.tolist()] for hole in rings[1:]])  # fmt: skip
            polygon.altitudemode = simplekml.AltitudeMode.clamptoground
            polygon.tessellate = 1
            polygon.description = f"[range] {area.kind.replace('_', ' ')} from {area.path}"
            polygon.style = style


def ground_z(samples, x_name: str, ids: np.ndarray, elevation_m: float) -> np.ndarray:
    """Return the height [m above the site] of each sample's landing or impact point: the terrain's
    (samples.parquet's `landing_terrain_m`, `stageK_impact_terrain_m`) where the campaign flew one,
    else the pad's level (0)."""
    name = x_name.replace("_x_m", "_terrain_m")
    if name not in samples.column_names:
        return np.zeros(len(ids))
    height = dict(zip(samples.column("sample").to_pylist(), samples.column(name).to_pylist()))
    return np.array([0.0 if height.get(int(i)) is None else height[int(i)] - elevation_m for i in ids])
