"""The terrain's readers, its placement in the frame and the ground lookup (io/terrain.py, physics/terrain.py)."""

from __future__ import annotations

import numpy as np
import pytest

from rtraj_cli.errors import InputError
from rtraj_cli.flight.events import TOUCHDOWN, EventConstants, event_value, settle
from rtraj_cli.io.terrain import place, read_dem, read_hgt, read_netcdf, read_terrain
from rtraj_cli.physics.terrain import NO_TERRAIN, Terrain, ground_height, inside
from rtraj_cli.vehicle.geography import SiteFrame, to_frame, to_geodetic
from tests.dem_files import grid, write_hgt, write_netcdf

SITE = SiteFrame(32.9903, -106.975, 1401.0)


def _plane(lat, lon):
    """A tilted plane in latitude and longitude [m]: bilinear interpolation reproduces it exactly."""
    return 1000.0 + 2000.0 * (lat - 32.0) - 3000.0 * (lon + 107.0)


def test_ground_height_is_bilinear_and_held_at_the_edges():
    # nodes (x, y) = (0, 0) 1, (10, 0) 2, (0, 20) 3, (10, 20) 5: at the centre their mean
    terrain = Terrain(0.0, 0.0, 10.0, 20.0, np.array([[1.0, 2.0], [3.0, 5.0]]))
    assert ground_height(terrain, 5.0, 10.0) == pytest.approx(2.75, abs=1e-15)
    assert ground_height(terrain, 10.0, 20.0) == 5.0
    assert ground_height(terrain, 2.5, 0.0) == pytest.approx(1.25, abs=1e-15)
    assert ground_height(terrain, -50.0, 99.0) == 3.0  # held at the nearest node
    assert inside(terrain, 10.0, 20.0) and not inside(terrain, 10.001, 5.0) and not inside(terrain, 5.0, -0.1)


def test_touchdown_event_meets_the_terrain_and_is_unchanged_without_one():
    y = np.array([3.0, 4.0, 12.5, 0.0, 0.0, -5.0])
    flat = EventConstants(0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 5.0, 0.0, 0.0, 1401.0, NO_TERRAIN)
    assert event_value(TOUCHDOWN, y, flat) == 12.5  # z itself, as before a terrain existed
    hill = Terrain(-100.0, -100.0, 200.0, 200.0, np.full((2, 2), 1411.0))  # 10 m above the site
    raised = flat._replace(terrain=hill)
    assert event_value(TOUCHDOWN, y, raised) == 2.5
    settle(TOUCHDOWN, y, raised)
    assert y[2] == 10.0


def test_hgt_tile_read_in_the_srtm_layout(tmp_path):
    side = 1201
    rows = np.arange(side)[:, None] * np.ones((1, side))  # height = the row from the south [m]
    grid_ = read_hgt(write_hgt(tmp_path, 32, -107, rows))
    assert grid_.latitude[0] == 32.0 and grid_.latitude[-1] == 33.0
    assert grid_.longitude[0] == -107.0 and grid_.longitude[-1] == -106.0
    assert grid_.heights[0, 0] == 0.0 and grid_.heights[-1, 0] == side - 1  # the south row first once read


def test_hgt_voids_and_bad_sizes_are_refused(tmp_path):
    heights = np.full((1201, 1201), 1400)
    heights[600, 30] = -32768
    with pytest.raises(InputError, match=r"N32W107\.hgt: 1 void heights .* latitude 32\.50000, longitude -106\.97500"):
        read_hgt(write_hgt(tmp_path, 32, -107, heights))
    short = tmp_path / "N10E020.hgt"
    short.write_bytes(b"\x00" * 1000)
    with pytest.raises(InputError, match=r"N10E020\.hgt: holds 1000 bytes"):
        read_hgt(short)
    unnamed = tmp_path / "tile.hgt"
    unnamed.write_bytes(b"\x00" * 2 * 1201 * 1201)
    with pytest.raises(InputError, match="named by its south-west corner"):
        read_dem(unnamed)


@pytest.mark.parametrize("descending", [False, True])
def test_netcdf_read_either_row_order(tmp_path, descending):
    lat, lon = grid(32.99, -106.97, 0.2, 0.01)
    heights = _plane(lat[:, None], lon[None, :])
    dem = read_netcdf(write_netcdf(tmp_path / "dem.nc", lat, lon, heights, descending=descending))
    assert np.all(np.diff(dem.latitude) > 0)
    np.testing.assert_allclose(dem.heights, heights, rtol=1e-6)  # stored as float32


def test_netcdf_in_feet_or_not_a_dem_is_refused(tmp_path):
    from scipy.io import netcdf_file

    path = tmp_path / "feet.nc"
    with netcdf_file(path, "w") as handle:
        handle.createDimension("lat", 2)
        handle.createDimension("lon", 2)
        handle.createVariable("lat", "d", ("lat",))[:] = [0.0, 1.0]
        handle.createVariable("lon", "d", ("lon",))[:] = [0.0, 1.0]
        z = handle.createVariable("elevation", "d", ("lat", "lon"))
        z[:] = np.zeros((2, 2))
        z.units = b"ft"
    with pytest.raises(InputError, match=r"feet\.nc: elevation is in 'ft'"):
        read_netcdf(path)
    other = tmp_path / "other.nc"
    other.write_text("lat,lon,z\n")
    with pytest.raises(InputError, match=r"other\.nc: neither an \.hgt tile nor a NetCDF file"):
        read_netcdf(other)


def test_placed_grid_reproduces_a_plane_at_its_nodes(tmp_path):
    """The x-y nodes' heights are the DEM's bilinear surface at the nodes' latitude and longitude
    (vehicle.geography.to_geodetic): for a DEM that is a plane in latitude and longitude, that
    plane itself, to float32 storage (1e-6 relative)."""
    lat, lon = grid(32.99, -106.97, 0.3, 0.01)
    path = write_netcdf(tmp_path / "plane.nc", lat, lon, _plane(lat[:, None], lon[None, :]))
    terrain = read_terrain(str(path), SITE)
    rows, columns = terrain.heights.shape
    x = terrain.x0 + terrain.dx * np.arange(columns)
    y = terrain.y0 + terrain.dy * np.arange(rows)
    node_x, node_y = np.meshgrid(x, y)
    node_lat, node_lon, _ = to_geodetic(SITE, node_x, node_y, 0 * node_x)
    np.testing.assert_allclose(terrain.heights, _plane(node_lat, node_lon), rtol=1e-6)
    # square cells as fine as the DEM's finer spacing (0.01 deg of longitude, ~933 m here)
    assert terrain.dx == terrain.dy and 900.0 < terrain.dx < 940.0
    # the grid stays inside the DEM and loses at most a few cells at each edge
    corners_x, corners_y, _ = to_frame(SITE, [lat[0], lat[-1]], [lon[0], lon[-1]], [0.0, 0.0])
    assert corners_x[0] <= x[0] <= corners_x[0] + 3 * terrain.dx and corners_x[1] - 3 * terrain.dx <= x[-1]
    assert corners_y[0] <= y[0] <= corners_y[0] + 3 * terrain.dy and corners_y[1] - 3 * terrain.dy <= y[-1]


def test_window_about_the_pad_and_a_pad_outside_refused(tmp_path):
    lat, lon = grid(32.99, -106.97, 1.5, 0.02)  # some 300 km across: more than the window
    dem = read_netcdf(write_netcdf(tmp_path / "wide.nc", lat, lon, np.full((len(lat), len(lon)), 1400.0)))
    terrain = place(dem, SITE, "wide.nc", window=50e3)
    columns = terrain.heights.shape[1]
    assert -50e3 <= terrain.x0 < -50e3 + terrain.dx and terrain.x0 + (columns - 1) * terrain.dx <= 50e3
    assert ground_height(terrain, 0.0, 0.0) == 1400.0
    far = SiteFrame(40.0, -106.97, 1400.0)
    with pytest.raises(InputError, match=r"wide\.nc: the launch site \(latitude 40, longitude -106\.97\) is outside"):
        place(dem, far, "wide.nc")
