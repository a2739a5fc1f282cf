"""Where the bodies land against the range: the boundary, the keep-out zones, the ceiling.

`range_areas(config)` reads `[range] boundary` and `keep_out` (rtraj_cli.io.range_areas) and
places each polygon in the frame O: its longitudes unwrapped about the site's (a polygon across
the antimeridian is one piece, and the two halves of a split one join), its edges divided into
pieces of at most ``SEGMENT_DEG`` so that an edge straight in longitude and latitude stays so
in the frame to well under a metre, each vertex placed with the frame's own conversion
(`vehicle.geography.to_frame`, pymap3d's ENU), the pieces of a file joined (shapely's union).
Holes and multipolygons are shapely's.

A landing point counts against the range where it is not strictly inside the boundary or
where it touches a keep-out zone: a point on an edge is outside the boundary and inside the
zone. `containment` gives per body the count and share of the points outside the boundary
and inside each zone, with the Clopper-Pearson interval of the probability (the exact
binomial interval at CONFIDENCE, from the beta distribution's quantiles), and lists the
samples that do (docs/range-safety.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rtraj_cli.errors import InputError
from rtraj_cli.io.range_areas import AreaPolygon, read_area
from rtraj_cli.vehicle.geography import SiteFrame, to_frame, to_geodetic

SEGMENT_DEG = 0.005  # [deg] the longest edge piece placed in the frame (about 500 m)
CONFIDENCE = 0.95
MAX_LISTED = 10_000  # the samples dispersion.json lists by name, at most
# [m] the farthest a polygon's vertex may lie from the pad: beyond, the tangent plane departs
# from the ground by more than 300 km (d^2 / 2R), and the flight's flat frame means nothing there
MAX_AREA_REACH_M = 2_000e3


@dataclass(frozen=True)
class Area:
    """A range area placed in the frame: its file, its name, its shapely geometry [m]."""

    path: str
    name: str
    geometry: object  # a shapely Polygon or MultiPolygon in the frame's x, y [m]


@dataclass(frozen=True)
class RangeAreas:
    """The range's boundary (None: none given) and keep-out zones, in the frame of `site`."""

    site: SiteFrame
    boundary: Area | None
    keep_out: tuple[Area, ...]


def site_of(config) -> SiteFrame | None:
    """Return a validated configuration's site frame, None without a longitude."""
    site = config.launch_site
    if site.longitude_deg is None:
        return None
    return SiteFrame(site.latitude_deg, site.longitude_deg, site.elevation_m, site.x_heading_deg, site.name)


def range_areas(config) -> RangeAreas | None:
    """Return a configuration's range areas in the frame, None where it gives none.

    Raises InputError naming the key and the file: a file that holds no valid polygon, a
    site without a longitude, a boundary that does not contain the pad."""
    settings = config.range
    if settings.boundary is None and not settings.keep_out:
        return None
    site = site_of(config)
    if site is None:
        key = "range.boundary" if settings.boundary is not None else "range.keep_out"
        raise InputError(f"{key}: placing an area on the map needs launch_site.longitude_deg "
                         "[deg, east positive]; add it to the configuration")  # fmt: skip
    boundary = None
    if settings.boundary is not None:
        boundary = _area(settings.boundary, "range.boundary", site)
        if not boundary.geometry.contains(_point(0.0, 0.0)):
            raise InputError(
                f"range.boundary {settings.boundary}: the pad ({site.latitude_deg:.6f}, {site.longitude_deg:.6f}) "
                "is not inside it; a boundary is where every body must land, around the pad"
            )
    zones = tuple(_area(path, f"range.keep_out[{k}]", site) for k, path in enumerate(settings.keep_out))
    return RangeAreas(site, boundary, zones)


def _point(x: float, y: float):
    import shapely

    return shapely.Point(x, y)


def _area(path: str, key: str, site: SiteFrame) -> Area:
    import shapely

    pieces = [_placed(polygon, key, path, site) for polygon in read_area(path, key)]
    geometry = shapely.union_all(pieces)
    shapely.prepare(geometry)
    return Area(path, Path(path).stem, geometry)


def _placed(polygon: AreaPolygon, key: str, path: str, site: SiteFrame):
    """Return one polygon in the frame, checked valid in unwrapped longitude and latitude."""
    import shapely

    def unwrapped(ring: np.ndarray) -> np.ndarray:
        lon = site.longitude_deg + (ring[:, 0] - site.longitude_deg + 180.0) % 360.0 - 180.0
        return np.column_stack([lon, ring[:, 1]])

    shape = shapely.Polygon(unwrapped(polygon.shell), [unwrapped(hole) for hole in polygon.holes])
    if not shape.is_valid:
        raise InputError(f"{key} {path}: not a valid polygon ({shapely.is_valid_reason(shape)})")
    shape = shapely.segmentize(shape, SEGMENT_DEG)

    def placed(coordinates: np.ndarray) -> np.ndarray:
        x, y, _ = to_frame(site, coordinates[:, 1], coordinates[:, 0], np.full(len(coordinates), site.elevation_m))
        return np.column_stack([x, y])

    placed_shape = shapely.transform(shape, placed)
    reach = np.abs(shapely.get_coordinates(placed_shape)).max(initial=0.0)
    if not np.isfinite(reach) or reach > MAX_AREA_REACH_M:
        far = f"{reach / 1000:.0f} km" if reach < 2.1e7 else "beyond the Earth's far side (a polygon round the globe?)"
        raise InputError(
            f"{key} {path}: the polygon reaches {far} from the pad; the flight's frame (the plane "
            f"tangent to the Earth at the site) holds areas within {MAX_AREA_REACH_M / 1000:.0f} km of it: clip the area"
        )
    return placed_shape


def outside(area: Area, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Return where points [m] are not strictly inside an area (an edge is outside)."""
    import shapely

    return ~shapely.contains_xy(area.geometry, x, y)


def touches(area: Area, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Return where points [m] are inside an area or on its edge."""
    import shapely

    return shapely.intersects_xy(area.geometry, x, y)


def clopper_pearson(count: int, n: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Return the exact (Clopper-Pearson) interval of a binomial probability from `count` of `n`:
    the beta distribution's quantiles, as scipy.special's inverse regularised incomplete beta
    function (scipy.stats, which computes the same, takes a third of a second to import)."""
    from scipy.special import betaincinv

    if n == 0:
        return 0.0, 1.0
    tail = (1.0 - confidence) / 2.0
    low = 0.0 if count == 0 else float(betaincinv(count, n - count + 1, tail))
    high = 1.0 if count == n else float(betaincinv(count + 1, n - count, 1.0 - tail))
    return low, high


def _figure(hit: np.ndarray) -> dict:
    count, n = int(hit.sum()), len(hit)
    low, high = clopper_pearson(count, n)
    return {"count": count, "n": n, "probability": count / n if n else None, "interval": [low, high]}


def containment(areas: RangeAreas, bodies: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]) -> dict:
    """Return dispersion.json's containment: per body, the points outside the boundary and
    inside each keep-out zone, counted, with their probability's interval; the samples listed.

    bodies : name -> (sample indices, x [m], y [m]) of its landing points (finite ones only).
    """
    result = {
        "boundary": areas.boundary.path if areas.boundary else None,
        "keep_out": [zone.path for zone in areas.keep_out],
        "confidence": CONFIDENCE,
        "rule": "a point on an edge counts as outside the boundary and inside a keep-out zone",
        "bodies": {},
        "samples": [],
    }
    listed: list[dict] = []
    for name, (samples, x, y) in bodies.items():
        entry = {}
        hits = []
        if areas.boundary is not None:
            hit = outside(areas.boundary, x, y)
            entry["outside_boundary"] = _figure(hit)
            hits.append(("outside the boundary", hit))
        entry["keep_out"] = {}
        for zone in areas.keep_out:
            hit = touches(zone, x, y)
            entry["keep_out"][zone.name] = _figure(hit)
            hits.append((f"in keep-out {zone.name}", hit))
        result["bodies"][name] = entry
        for where, hit in hits:
            for i in np.flatnonzero(hit).tolist():
                listed.append({"sample": int(samples[i]), "body": name, "where": where,
                               "x_m": float(x[i]), "y_m": float(y[i])})  # fmt: skip
    listed.sort(key=lambda item: (item["sample"], item["body"], item["where"]))
    if listed:
        lat, lon, _ = to_geodetic(areas.site, [p["x_m"] for p in listed], [p["y_m"] for p in listed],
                                  np.zeros(len(listed)))  # fmt: skip
        for item, a, b in zip(listed, lat.tolist(), lon.tolist()):
            item.update(latitude_deg=a, longitude_deg=b)
    result["outlines"] = [outline(area, "boundary") for area in ([areas.boundary] if areas.boundary else [])]
    result["outlines"] += [outline(zone, "keep_out") for zone in areas.keep_out]
    result["samples"] = listed[:MAX_LISTED]
    result["samples_listed"] = min(len(listed), MAX_LISTED)
    result["samples_total"] = len(listed)
    return result


def outline(area: Area, kind: str) -> dict:
    """Return an area's polygons in the frame [m, to the centimetre], for the plots and maps."""
    geometry = area.geometry
    polygons = list(geometry.geoms) if hasattr(geometry, "geoms") else [geometry]

    def ring(coordinates) -> list[list[float]]:
        return np.round(np.asarray(coordinates)[:, :2], 2).tolist()

    return {"name": area.name, "kind": kind, "path": area.path,
            "polygons": [{"exterior": ring(p.exterior.coords), "interiors": [ring(r.coords) for r in p.interiors]}
                         for p in polygons]}  # fmt: skip


def highest_risk(section: dict) -> tuple[float, str] | None:
    """Return the largest upper bound of a containment section and what it is of, None if none."""
    worst = None
    for body, entry in section["bodies"].items():
        figures = ([("outside the boundary", entry["outside_boundary"])] if "outside_boundary" in entry else [])
        figures += [(f"in keep-out {zone}", figure) for zone, figure in entry["keep_out"].items()]
        for where, figure in figures:
            if worst is None or figure["interval"][1] > worst[0]:
                worst = (figure["interval"][1], f"{body} {where}: {figure['count']} of {figure['n']}")
    return worst


def single_flight(areas: RangeAreas | None, summary: dict, ceiling: float | None) -> dict | None:
    """Return summary.json's range entry of one flight: each body inside the boundary or not,
    the keep-out zones it lands in, the apogee against the ceiling [m above the site]."""
    if areas is None and ceiling is None:
        return None
    entry: dict = {}
    if ceiling is not None:
        entry["ceiling_m"] = ceiling
        entry["apogee_under_ceiling"] = bool(summary["apogee_m"] < ceiling)
    if areas is not None:
        points = {"vehicle": (summary["landing_x_m"], summary["landing_y_m"])}
        points.update({body["name"]: (body["impact_x_m"], body["impact_y_m"]) for body in summary.get("bodies", [])})
        entry["bodies"] = {}
        for name, (x, y) in points.items():
            if x is None or y is None or not (math.isfinite(x) and math.isfinite(y)):
                continue
            xs, ys = np.array([x]), np.array([y])
            body = {}
            if areas.boundary is not None:
                body["inside_boundary"] = not bool(outside(areas.boundary, xs, ys)[0])
            body["keep_out"] = [zone.name for zone in areas.keep_out if touches(zone, xs, ys)[0]]
            entry["bodies"][name] = body
    return entry


def range_warnings(entry: dict | None, areas: RangeAreas | None) -> list[str]:
    """Return the warnings of a single flight's range entry: a body outside the boundary or in
    a keep-out zone, an apogee at or above the ceiling."""
    if entry is None:
        return []
    warnings = []
    if entry.get("apogee_under_ceiling") is False:
        warnings.append(f"the apogee is at or above the [range] ceiling, {entry['ceiling_m']:.1f} m above the site")
    for name, body in entry.get("bodies", {}).items():
        if body.get("inside_boundary") is False:
            warnings.append(f"{name} lands outside the [range] boundary ({areas.boundary.path})")
        for zone in body["keep_out"]:
            warnings.append(f"{name} lands in the [range] keep-out zone {zone}")
    return warnings


def add_range_entry(summary: dict, areas: RangeAreas | None, config) -> None:
    """Add a single flight's range entry (`single_flight`) and its warnings to its summary."""
    entry = single_flight(areas, summary, config.range.ceiling_above_site(config.launch_site.elevation_m))
    if entry is not None:
        summary["range"] = entry
        summary["warnings"] += range_warnings(entry, areas)
