"""The range's areas (issue 24: `[range] boundary`, `keep_out`, `ceiling_*`, `--max-risk`).

What must hold: on a boundary drawn so that a known share of a campaign's landing points lies
outside (a half-plane through their mean), the reported count is the count of the points on
the far side and the interval is the Clopper-Pearson one (scipy.stats.binomtest's "exact"
interval, to 1e-12); polygons in longitude and latitude with holes, multipolygons and across
the antimeridian are shapely's (a polygon split at 180 deg is the polygon whole); GeoJSON and
KML of the same polygon give the same answer; `--max-risk` exits 3 exactly when an upper bound
is over it; `rtraj run` says where each body lands and whether the apogee stays under the
ceiling; bad input is one line and exit 2.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pyarrow.parquet as pq
import pytest
import shapely
import simplekml
from scipy.stats import binomtest

from rtraj_cli.analysis.containment import clopper_pearson, range_areas, touches
from rtraj_cli.vehicle.config_files import load_config
from rtraj_cli.vehicle.geography import SiteFrame, to_frame, to_geodetic
from tests.conftest import invoke, spaceport_raw, write_config
from tests.integration.test_batch_campaign import config_raw, dispersion_for

pytest.importorskip("numba")

SITE = SiteFrame(32.9903, -106.9750, 1401.0, 90.0)


def geojson_polygon(path, rings_lonlat, properties=None):
    feature = {"type": "Feature", "properties": properties or {"name": path.stem},
               "geometry": {"type": "Polygon", "coordinates": [np.asarray(r).tolist() for r in rings_lonlat]}}  # fmt: skip
    path.write_text(json.dumps({"type": "FeatureCollection", "features": [feature]}))
    return path


def frame_ring(points_xy, step=200.0):
    """Return a closed ring in lon/lat through frame points [m], its edges divided every `step` m
    in the frame (so that it is the frame's straight-edged polygon to well under a millimetre)."""
    points = np.asarray(points_xy, dtype=float)
    dense = []
    for a, b in zip(points, np.roll(points, -1, axis=0)):
        pieces = max(1, math.ceil(np.hypot(*(b - a)) / step))
        dense += [a + (b - a) * k / pieces for k in range(pieces)]
    dense.append(dense[0])
    dense = np.array(dense)
    lat, lon, _ = to_geodetic(SITE, dense[:, 0], dense[:, 1], np.zeros(len(dense)))
    return np.column_stack([lon, lat])


@pytest.fixture(scope="module")
def campaign_points(tmp_path_factory):
    """A 600-sample spaceport campaign in a wind, without areas: its landing points."""
    tmp = tmp_path_factory.mktemp("containment")
    raw = config_raw("spaceport.toml")
    raw = dict(raw, dispersion=dispersion_for(raw), wind={"model": "constant", "speed_m_s": 6.0, "from_deg": 250.0})
    path = write_config(tmp, raw, "campaign.toml")
    result = invoke("montecarlo", path, "-n", 600, "--solver", "compiled", "--workers", 1, "-q", "-o", tmp / "plain")
    assert result.exit_code == 0, result.output
    table = pq.read_table(tmp / "plain" / "samples.parquet").to_pydict()
    return tmp, raw, np.array(table["landing_x_m"]), np.array(table["landing_y_m"])


def test_a_half_plane_through_the_mean_counts_the_points_beyond_it(campaign_points):
    tmp, raw, x, y = campaign_points
    mean = np.array([x.mean(), y.mean()])
    u = mean / np.hypot(*mean)  # from the pad toward the mean: the pad is on the near side
    v = np.array([-u[1], u[0]])
    big = 400e3
    corners = [mean + big * v, mean - big * v, mean - big * v - big * u, mean + big * v - big * u]
    boundary = geojson_polygon(tmp / "half.geojson", [frame_ring(corners, step=500.0)])
    beyond = (np.column_stack([x, y]) - mean) @ u
    assert np.min(np.abs(beyond)) > 0.01  # no point within a centimetre of the edge: the count is unambiguous
    expected = int((beyond > 0).sum())
    assert 0.3 * len(x) < expected < 0.7 * len(x)  # a known share: about half
    path = write_config(tmp, dict(raw, range={"boundary": str(boundary)}), "half.toml")
    result = invoke("montecarlo", path, "-n", 600, "--solver", "compiled", "--workers", 1, "-q", "-o", tmp / "half")
    assert result.exit_code == 0, result.output
    section = json.loads((tmp / "half" / "dispersion.json").read_text())["containment"]
    figure = section["bodies"]["vehicle"]["outside_boundary"]
    assert (figure["count"], figure["n"]) == (expected, len(x))
    assert figure["probability"] == expected / len(x)
    interval = binomtest(expected, len(x)).proportion_ci(0.95, method="exact")
    assert figure["interval"] == pytest.approx([interval.low, interval.high], abs=1e-12)
    listed = [p for p in section["samples"] if p["body"] == "vehicle"]
    assert len(listed) == expected and all(p["where"] == "outside the boundary" for p in listed)
    assert {p["sample"] for p in listed} == set(np.flatnonzero(beyond > 0).tolist())
    # --max-risk: exit 3 just under the upper bound, 0 just over it
    high = figure["interval"][1]
    for risk, status in ((high * 0.999, 3), (high * 1.001, 0)):
        result = invoke("montecarlo", path, "-n", 600, "--solver", "compiled", "--workers", 1, "-q",
                        "-o", tmp / f"risk{status}", "--max-risk", risk)  # fmt: skip
        assert result.exit_code == status, result.output
        if status == 3:
            assert "vehicle outside the boundary" in result.stderr and len(result.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize(("count", "n"), [(0, 50), (1, 50), (25, 50), (50, 50), (7, 10_000)])
def test_the_interval_is_clopper_pearsons(count, n):
    interval = binomtest(count, n).proportion_ci(0.95, method="exact")
    assert clopper_pearson(count, n) == pytest.approx((interval.low, interval.high), abs=1e-12)


def _areas(tmp_path, boundary=None, keep_out=(), site=(32.9903, -106.9750)):
    raw = spaceport_raw()
    raw["launch_site"]["latitude_deg"], raw["launch_site"]["longitude_deg"] = site
    raw["range"] = {**({"boundary": str(boundary)} if boundary else {}), "keep_out": [str(p) for p in keep_out]}
    return range_areas(load_config(write_config(tmp_path, raw, "areas.toml")))


def test_holes_multipolygons_and_the_antimeridian(tmp_path):
    # a keep-out square with a hole: a point in the hole is not in the zone
    outer = frame_ring([(-2000, -2000), (2000, -2000), (2000, 2000), (-2000, 2000)])
    hole = frame_ring([(-500, -500), (-500, 500), (500, 500), (500, -500)])
    zone = geojson_polygon(tmp_path / "holed.geojson", [outer, hole])
    areas = _areas(tmp_path, keep_out=[zone])
    hit = touches(areas.keep_out[0], np.array([0.0, 1000.0, 3000.0]), np.array([0.0, 0.0, 0.0]))
    assert hit.tolist() == [False, True, False]
    # a MultiPolygon of two squares: both count, the gap between does not
    east = frame_ring([(3000, -500), (4000, -500), (4000, 500), (3000, 500)])
    west = frame_ring([(-4000, -500), (-3000, -500), (-3000, 500), (-4000, 500)])
    multi = tmp_path / "multi.geojson"
    multi.write_text(json.dumps({"type": "MultiPolygon", "coordinates": [[east.tolist()], [west.tolist()]]}))
    areas = _areas(tmp_path, keep_out=[multi])
    assert touches(areas.keep_out[0], np.array([3500.0, -3500.0, 0.0]), np.zeros(3)).tolist() == [True, True, False]
    # across the antimeridian: a site at 179.98 E, a boundary from 179.9 E to 179.9 W, given
    # whole (longitudes jumping from 180 to -180) and split at 180 as RFC 7946 asks: the same
    # area in the frame, the pad inside, a point beyond 180 inside too
    site = (10.0, 179.98)
    whole = [[179.9, 9.9], [-179.9, 9.9], [-179.9, 10.1], [179.9, 10.1], [179.9, 9.9]]
    split = {"type": "MultiPolygon", "coordinates": [
        [[[179.9, 9.9], [180.0, 9.9], [180.0, 10.1], [179.9, 10.1], [179.9, 9.9]]],
        [[[-180.0, 9.9], [-179.9, 9.9], [-179.9, 10.1], [-180.0, 10.1], [-180.0, 9.9]]]]}  # fmt: skip
    geojson_polygon(tmp_path / "whole.geojson", [whole])
    (tmp_path / "split.geojson").write_text(json.dumps(split))
    one = _areas(tmp_path, boundary=tmp_path / "whole.geojson", site=site).boundary.geometry
    two = _areas(tmp_path, boundary=tmp_path / "split.geojson", site=site).boundary.geometry
    assert one.geom_type == "Polygon" and two.geom_type == "Polygon"  # the halves joined
    assert two.area == pytest.approx(one.area, rel=1e-9)
    assert one.symmetric_difference(two).area < 1e-6 * one.area
    # 0.2 deg of longitude at 10 deg N by 0.2 deg of latitude: about 21.9 km by 22.1 km
    assert one.area == pytest.approx(21.92e3 * 22.12e3, rel=0.01)
    frame = SiteFrame(*site, 1401.0, 90.0)
    bx, by, _ = to_frame(frame, [10.0, 10.0], [-179.95, -179.8], [1401.0, 1401.0])  # beyond 180
    assert shapely.contains_xy(one, bx, by).tolist() == [True, False]


def test_kml_and_geojson_of_one_polygon_give_one_answer(tmp_path):
    """The KML as simplekml writes it (the library Google Earth users script with), with a hole."""
    outer = frame_ring([(-3000, -3000), (3000, -3000), (3000, 3000), (-3000, 3000)])
    hole = frame_ring([(1000, 1000), (1000, 2000), (2000, 2000), (2000, 1000)])
    kml = simplekml.Kml()
    polygon = kml.newpolygon(name="field")
    polygon.outerboundaryis = [tuple(p) for p in outer.tolist()]
    polygon.innerboundaryis = [[tuple(p) for p in hole.tolist()]]
    kml.save(str(tmp_path / "field.kml"))
    geojson_polygon(tmp_path / "field.geojson", [outer, hole])
    a = _areas(tmp_path, boundary=tmp_path / "field.kml").boundary.geometry
    b = _areas(tmp_path, boundary=tmp_path / "field.geojson").boundary.geometry
    assert a.symmetric_difference(b).area < 1e-9 * a.area
    points_x, points_y = np.array([0.0, 1500.0, 2500.0, 4000.0]), np.array([0.0, 1500.0, 2500.0, 0.0])
    assert shapely.contains_xy(a, points_x, points_y).tolist() == [True, False, True, False]


def test_run_says_where_each_body_lands_and_the_ceiling(tmp_path):
    # a boundary of 10 km about the pad: the booster (4.8 km out) inside, the vehicle (31 km) not
    square = frame_ring([(-10e3, -10e3), (10e3, -10e3), (10e3, 10e3), (-10e3, 10e3)])
    boundary = geojson_polygon(tmp_path / "field.geojson", [square])
    raw = dict(spaceport_raw(), range={"boundary": str(boundary), "ceiling_agl_m": 72000.0})
    result = invoke("run", write_config(tmp_path, raw, "run.toml"), "--solver", "compiled", "--json", "-o", tmp_path / "run")
    assert result.exit_code == 0, result.output
    summary = json.loads(result.stdout)
    entry = summary["range"]
    assert entry["bodies"]["vehicle"]["inside_boundary"] is False
    assert entry["bodies"]["stage1"]["inside_boundary"] is True
    assert entry["apogee_under_ceiling"] is (summary["apogee_m"] < 72000.0) is False
    assert any("vehicle lands outside the [range] boundary" in w for w in summary["warnings"])
    raw["range"]["ceiling_agl_m"] = summary["apogee_m"] + 1.0
    raw["range"].pop("boundary")
    result = invoke("run", write_config(tmp_path, raw, "run2.toml"), "--solver", "compiled", "--json", "-o", tmp_path / "run2")
    assert json.loads(result.stdout)["range"] == {"ceiling_m": summary["apogee_m"] + 1.0, "apogee_under_ceiling": True}


@pytest.mark.parametrize(
    ("content", "words"),
    [
        ({"type": "Point", "coordinates": [-106.97, 32.99]}, "a GeoJSON 'Point' is not a polygon"),
        ({"type": "LineString", "coordinates": [[-106.97, 32.99], [-106.9, 32.9]]}, "is not a polygon"),
        ({"type": "FeatureCollection", "features": []}, "holds no polygon"),
        ("<kml xmlns='http://www.opengis.net/kml/2.2'><Placemark><LineString><coordinates>1,2 3,4"
         "</coordinates></LineString></Placemark></kml>", "its <LineString> is not a polygon"),
        ("not a polygon", "neither GeoJSON nor KML"),
        ({"type": "Polygon", "coordinates": [[[-107, 32], [-106, 33], [-107, 33], [-106, 32], [-107, 32]]]},
         "not a valid polygon (Self-intersection"),
        ({"type": "Polygon", "coordinates": [[[73, -33], [74, -33], [74, -32], [73, -32], [73, -33]]]},
         "from the pad; the flight's frame (the plane tangent to the Earth at the site) holds areas within 2000 km"),
    ],
)
def test_a_file_that_is_not_a_polygon_is_one_line_and_exit_2(tmp_path, content, words):
    path = tmp_path / "area.geojson"
    path.write_text(content if isinstance(content, str) else json.dumps(content))
    raw = dict(spaceport_raw(), range={"keep_out": [str(path)]})
    for command in (("run", "-o", tmp_path / "r"), ("montecarlo", "-n", 2, "-o", tmp_path / "m")):
        result = invoke(command[0], write_config(tmp_path, raw, "bad.toml"), *command[1:])
        assert result.exit_code == 2 and words in result.stderr and "range.keep_out[0]" in result.stderr, result.output
        assert len(result.stderr.strip().splitlines()) == 1 and "Traceback" not in result.output


def test_a_boundary_without_the_pad_and_a_max_risk_without_areas(tmp_path):
    away = frame_ring([(20e3, -1e3), (30e3, -1e3), (30e3, 1e3), (20e3, 1e3)])
    raw = dict(spaceport_raw(), range={"boundary": str(geojson_polygon(tmp_path / "away.geojson", [away]))})
    result = invoke("run", write_config(tmp_path, raw, "away.toml"), "-o", tmp_path / "r")
    assert result.exit_code == 2 and "the pad (32.990300, -106.975000) is not inside it" in result.stderr
    raw = dict(config_raw("spaceport.toml"), dispersion={"stage1.drag_scale": {"normal": 0.01}})
    result = invoke("montecarlo", write_config(tmp_path, raw, "plain.toml"), "-n", 2, "--max-risk", 0.1, "-o", tmp_path / "m")
    assert result.exit_code == 2 and "gives no [range] boundary or keep_out" in result.stderr
    for bad in ("1.5", "-0.1", "nan"):
        result = invoke("montecarlo", write_config(tmp_path, raw, "plain.toml"), "-n", 2, "--max-risk", bad, "-o", tmp_path / "m")
        assert result.exit_code == 2 and "--max-risk" in result.stderr, result.output


def test_the_exports_and_the_landing_plot_show_the_areas(campaign_points, tmp_path):
    """The campaign's KML (valid KML 2.2) and GeoJSON hold the boundary and the holed keep-out
    zone as polygons that come back to the areas given, and mark the samples against the range;
    the landing plot draws them (its pixels differ from the plot without)."""
    from lxml import etree

    from tests.integration.test_export_cli import _kml_schema

    tmp, raw, _, _ = campaign_points
    square = frame_ring([(-15e3, -15e3), (15e3, -15e3), (15e3, 15e3), (-15e3, 15e3)])
    boundary = geojson_polygon(tmp_path / "field.geojson", [square])
    strip = frame_ring([(2e3, -20e3), (5e3, -20e3), (5e3, 20e3), (2e3, 20e3)])
    hole = frame_ring([(3e3, -1e3), (3e3, 1e3), (4e3, 1e3), (4e3, -1e3)])
    road = geojson_polygon(tmp_path / "road.geojson", [strip, hole])
    path = write_config(tmp_path, dict(raw, range={"boundary": str(boundary), "keep_out": [str(road)]}), "areas.toml")
    out = tmp_path / "mc"
    assert invoke("montecarlo", path, "-n", 600, "--solver", "compiled", "--workers", 1, "-q", "-o", out).exit_code == 0
    section = json.loads((out / "dispersion.json").read_text())["containment"]
    flagged = {(p["sample"], p["body"]) for p in section["samples"]}
    assert flagged
    assert invoke("export", out, "-f", "geojson", "-o", tmp_path / "map.geojson").exit_code == 0
    features = json.loads((tmp_path / "map.geojson").read_text())["features"]
    areas = {f["properties"]["name"]: f for f in features if f["properties"]["kind"].startswith("range")}
    assert set(areas) == {"field", "road"} and areas["road"]["properties"]["kind"] == "range keep-out"
    road_shape = shapely.geometry.shape(areas["road"]["geometry"])
    given = shapely.Polygon(strip, [hole])
    assert road_shape.symmetric_difference(given).area < 1e-6 * given.area  # in degrees squared, the hole kept
    assert len(road_shape.geoms[0].interiors) == 1
    assert shapely.Polygon(areas["field"]["geometry"]["coordinates"][0][0]).exterior.is_ccw  # RFC 7946 winding
    marked = {(f["properties"]["sample"], f["properties"]["body"]) for f in features if "against_range" in f["properties"]}
    assert marked == {(s, 0 if b == "vehicle" else int(b[5:])) for s, b in flagged}
    assert invoke("export", out, "-f", "kml", "-o", tmp_path / "map.kml").exit_code == 0
    document = etree.parse(str(tmp_path / "map.kml"))
    schema = _kml_schema()
    assert schema.validate(document), schema.error_log
    names = [e.text for e in document.iter("{http://www.opengis.net/kml/2.2}name")]
    assert "keep-out: road" in names and "boundary: field" in names
    assert len(list(document.iter("{http://www.opengis.net/kml/2.2}innerBoundaryIs"))) == 1
    # the landing plot: the same campaign's without the areas is another picture
    for directory in (out, tmp / "plain"):
        assert invoke("plot", directory, "-o", tmp_path / directory.name).exit_code == 0
    from matplotlib.image import imread

    with_areas, without = imread(tmp_path / "mc" / "landing.png"), imread(tmp_path / "plain" / "landing.png")
    def keep_out_red(image):  # the zone's edge and the marks against the range: #d62828
        return int((np.abs(image[..., :3] * 255 - [214, 40, 40]).max(axis=-1) < 12).sum())

    assert keep_out_red(with_areas) > 200 and keep_out_red(without) < 20


def test_the_shipped_worked_example_flies_with_its_areas_and_failures(tmp_path):
    """configs/spaceport_range.toml (docs/range-safety.md's example): its KML keep-out and
    GeoJSON boundary read, its failures drawn, the containment reported."""
    from tests.conftest import CONFIGS

    result = invoke("montecarlo", CONFIGS / "spaceport_range.toml", "-n", 200, "--solver", "compiled", "--workers", 1,
                    "-q", "-o", tmp_path / "mc")  # fmt: skip
    assert result.exit_code == 0, result.output
    stats = json.loads((tmp_path / "mc" / "dispersion.json").read_text())
    assert [o["name"] for o in stats["containment"]["outlines"]] == ["example_recovery_area", "example_highway"]
    assert set(stats["failure_modes"]["modes"]) == {"recovery.drogue", "recovery.main", "stage2.ignition",
                                                     "staging.separation"}  # fmt: skip
    assert stats["containment"]["bodies"]["vehicle"]["outside_boundary"]["n"] == 200
