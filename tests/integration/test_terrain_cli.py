"""`[launch_site] terrain`: rtraj run lands on an SRTM tile's ground; a landing off the tile exits 2."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tests.conftest import invoke, one_stage_raw, write_config
from tests.dem_files import write_hgt

# Spaceport America (configs/one_stage.toml) lies in tile N32W107, some 1.1 km south of its
# northern edge (33 deg N): the point mass turns into a wind from the north and lands some
# 1.3 km north of the pad in 12 m/s of it, off the tile
SOUTH, WEST = 32, -107


@pytest.fixture(scope="module")
def flat_tile(tmp_path_factory):
    """A 3 arc-second tile, flat at the pad's elevation (1401 m)."""
    return write_hgt(tmp_path_factory.mktemp("dem"), SOUTH, WEST, np.full((1201, 1201), 1401))


def _run(tmp_path, raw, name):
    out = tmp_path / name
    return invoke("run", write_config(tmp_path, raw, f"{name}.toml"), "-o", out, "-q"), out


def test_flat_tile_at_the_pad_changes_no_summary_number(tmp_path, flat_tile):
    raw = one_stage_raw(model="constant", speed_m_s=4.0, from_deg=300.0)
    plain, plain_dir = _run(tmp_path, raw, "plain")
    raw["launch_site"]["terrain"] = str(flat_tile)
    flat, flat_dir = _run(tmp_path, raw, "flat")
    assert plain.exit_code == 0 and flat.exit_code == 0, plain.output + flat.output
    before = json.loads((plain_dir / "summary.json").read_text())
    after = json.loads((flat_dir / "summary.json").read_text())
    assert before["landing_terrain_m"] is None and after["landing_terrain_m"] == 1401.0
    for key, value in before.items():
        if isinstance(value, float):
            assert after[key] == pytest.approx(value, rel=1e-9, abs=1e-9), key
    resolved = (flat_dir / "resolved_config.toml").read_text()
    assert str(flat_tile) in resolved  # the terrain file is part of the flight's record


def test_landing_off_the_tile_exits_2_naming_the_file_and_the_point(tmp_path, flat_tile):
    raw = one_stage_raw(model="constant", speed_m_s=12.0, from_deg=0.0)
    raw["launch_site"]["terrain"] = str(flat_tile)
    result, out = _run(tmp_path, raw, "off")
    assert result.exit_code == 2, result.output
    assert "N32W107.hgt: the vehicle lands at x = " in result.output
    assert "outside the terrain model's extent" in result.output
    assert "Traceback" not in result.output and not (out / "summary.json").exists()


def test_terrain_without_longitude_or_missing_file_exits_2(tmp_path, flat_tile):
    raw = one_stage_raw()
    raw["launch_site"]["terrain"] = str(flat_tile)
    del raw["launch_site"]["longitude_deg"]
    result, _ = _run(tmp_path, raw, "nolon")
    assert result.exit_code == 2 and "launch_site.terrain: needs launch_site.longitude_deg" in result.output
    raw = one_stage_raw()
    raw["launch_site"]["terrain"] = str(tmp_path / "N32W107.hgt")
    result, _ = _run(tmp_path, raw, "missing")
    assert result.exit_code == 2 and "N32W107.hgt" in result.output, result.output


def test_campaign_lands_its_samples_on_the_terrain(tmp_path):
    """The batch path's rows (campaign/batch_rows.py) carry the terrain's height at each
    landing and spent-stage impact, and the landing points of a flat tile at the pad are the
    flat ground's, to 1e-9 (spaceport's two stages: stage1 lands on it too)."""
    import rtraj
    from tests.conftest import spaceport_raw
    from tests.dem_files import grid, write_netcdf

    lat, lon = grid(32.9903, -106.975, 1.0, 0.02)  # the tile lands spaceport's vehicle off its edge
    dem = write_netcdf(tmp_path / "flat.nc", lat, lon, np.full((len(lat), len(lon)), 1401.0))

    raw = spaceport_raw()
    raw["dispersion"] = {"stage1.drag_scale": {"normal": 0.02}}
    plain = rtraj.campaign(rtraj.load_config(raw), 3, solver="compiled").samples
    raw["launch_site"]["terrain"] = str(dem)
    flat = rtraj.campaign(rtraj.load_config(raw), 3, solver="compiled").samples
    assert list(flat["status"]) == ["ok"] * 3
    assert plain["landing_terrain_m"].isna().all() and (flat["landing_terrain_m"] == 1401.0).all()
    assert (flat["stage1_impact_terrain_m"] == 1401.0).all()
    for column in ("landing_x_m", "landing_y_m", "flight_time_s", "stage1_impact_x_m", "stage1_impact_time_s"):
        np.testing.assert_allclose(flat[column], plain[column], rtol=1e-9, err_msg=column)


def test_a_campaigns_map_puts_each_landing_on_the_terrain(tmp_path):
    """rtraj export of a campaign over a DEM: each sample's landing mark is at the terrain's
    height there (samples.parquet's landing_terrain_m), not at the pad's."""
    import json

    import pyarrow.parquet as pq

    from tests.conftest import invoke, spaceport_raw, write_config
    from tests.dem_files import grid, write_netcdf

    lat, lon = grid(32.9903, -106.975, 1.0, 0.02)
    raw = spaceport_raw()
    tilted = np.broadcast_to(1401.0 + 800.0 * (lon - lon.min()), (len(lat), len(lon)))  # 800 m a degree east
    raw["launch_site"]["terrain"] = str(write_netcdf(tmp_path / "tilted.nc", lat, lon, tilted))
    raw["dispersion"] = {"stage1.drag_scale": {"normal": 0.02}}
    out = tmp_path / "mc"
    assert invoke("montecarlo", write_config(tmp_path, raw), "-n", 4, "--solver", "compiled", "--workers", 1, "-q",
                  "-o", out).exit_code == 0
    assert invoke("export", out, "-f", "geojson", "-o", tmp_path / "map.geojson").exit_code == 0
    terrain = dict(zip(*(pq.read_table(out / "samples.parquet").column(c).to_pylist()
                         for c in ("sample", "landing_terrain_m"))))
    marks = [f for f in json.loads((tmp_path / "map.geojson").read_text())["features"]
             if f["properties"]["kind"] == "sample landing"]
    assert len(marks) == 4 and len(set(terrain.values())) > 1  # a tilted ground: the heights differ
    for mark in marks:
        assert mark["geometry"]["coordinates"][2] == pytest.approx(terrain[mark["properties"]["sample"]], abs=1e-3)
