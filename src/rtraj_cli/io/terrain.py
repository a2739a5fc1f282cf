"""Digital elevation models read into the ground's height table in the flight's frame.

`read_terrain(path, site)` reads a DEM on a regular longitude-latitude grid and resamples
the part a flight can reach (`WINDOW_M` about the pad, or the whole file if smaller) once
onto a regular x-y grid of the frame O (`rtraj_cli.physics.terrain.Terrain`): heights above
sea level, bilinear in the DEM at each node, found through the frame's own conversion
(`rtraj_cli.vehicle.geography.to_geodetic`, pymap3d). Two formats (docs/terrain.md):

- SRTM / NASADEM ``.hgt`` tiles: big-endian int16, 1201 or 3601 rows square, north row
  first, the tile named by its south-west corner (N32W107.hgt); voids (-32768) refused;
- NetCDF (3 through scipy, 4 through h5py): a 2-D elevation over 1-D latitude and
  longitude variables (NASADEM's, GMRT's, GDAL's exports), in metres.

GeoTIFF is not read: no maintained GeoTIFF reader (rasterio, GDAL, tifffile) is installed
with rtraj; convert one with ``gdal_translate -of netCDF``.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import NamedTuple

import numpy as np

from rtraj_cli.errors import InputError
from rtraj_cli.io.textfiles import NETCDF_FILE_LIMIT, read_bytes
from rtraj_cli.physics.terrain import Terrain
from rtraj_cli.vehicle.geography import SiteFrame, to_frame, to_geodetic

WINDOW_M = 100e3
"""[m] The half-width of the square about the pad that is kept (a flight's reach)."""
MAX_NODES = 2**22
"""The most nodes of the x-y grid (32 MiB of heights); a finer DEM is resampled coarser."""
METRES_PER_DEGREE = 6_371_008.8 * math.pi / 180.0  # the mean Earth radius's, for the DEM's spacing
HGT_SIZES = {1201: "3 arc-second (SRTM3)", 3601: "1 arc-second (SRTM1, NASADEM)"}
HGT_VOID = -32768
_HGT_NAME = re.compile(r"^([NS])(\d{2})([EW])(\d{3})", re.IGNORECASE)
_LATITUDE_NAMES = ("lat", "latitude", "y")
_LONGITUDE_NAMES = ("lon", "longitude", "x")
_ELEVATION_NAMES = ("elevation", "NASADEM_HGT", "SRTMGL1_DEM", "SRTMGL3_DEM", "z", "Band1", "height",
                    "altitude", "elev", "topo")  # fmt: skip
_METRES = ("m", "meter", "meters", "metre", "metres")
_EXPECTED = "a DEM is an SRTM/NASADEM .hgt tile or a NetCDF file of elevation [m] over lat and lon"


class LonLatGrid(NamedTuple):
    """A DEM as read: heights on a regular longitude-latitude grid, both ascending."""

    latitude: np.ndarray  # (rows,) [deg]
    longitude: np.ndarray  # (columns,) [deg]
    heights: np.ndarray  # (rows, columns) [m above sea level]


# ---------------------------------------------------------------- the readers


def read_hgt(path: str | Path) -> LonLatGrid:
    """Return the grid of an SRTM / NASADEM .hgt tile (its corner from its name)."""
    path = Path(path)
    match = _HGT_NAME.match(path.name)
    if match is None:
        raise InputError(f"{path}: an .hgt tile is named by its south-west corner, as N32W107.hgt; "
                         f"{path.name!r} does not say where it lies")  # fmt: skip
    south = int(match.group(2)) * (1 if match.group(1).upper() == "N" else -1)
    west = int(match.group(4)) * (1 if match.group(3).upper() == "E" else -1)
    if not (-90 <= south < 90 and -180 <= west < 180):
        raise InputError(f"{path}: the corner {path.name[:7]} is not on the Earth")
    raw = read_bytes(path, "terrain file", 2 * 3601 * 3601)
    side = next((n for n in HGT_SIZES if len(raw) == 2 * n * n), None)
    if side is None:
        raise InputError(f"{path}: holds {len(raw)} bytes; an .hgt tile is 1201 x 1201 or 3601 x 3601 big-endian "
                         f"16-bit heights ({2 * 1201 * 1201} or {2 * 3601 * 3601} bytes)")  # fmt: skip
    heights = np.frombuffer(raw, dtype=">i2").reshape(side, side)[::-1]  # the north row comes first
    latitude = south + np.arange(side) / (side - 1)
    longitude = west + np.arange(side) / (side - 1)
    voids = np.argwhere(heights == HGT_VOID)
    if len(voids):
        row, column = voids[0]
        raise InputError(f"{path}: {len(voids)} void heights ({HGT_VOID}), the first at latitude "
                         f"{latitude[row]:.5f}, longitude {longitude[column]:.5f}; fill them (a void-filled "
                         "product such as NASADEM or SRTM GL1 v3) before flying on it")  # fmt: skip
    return LonLatGrid(latitude, longitude, heights.astype(float))


def _open_netcdf(path: Path):
    """Return (variables by name: (dimensions, attributes, reader)), for NetCDF 3 or 4."""
    magic = read_bytes(path, "terrain file", NETCDF_FILE_LIMIT, head=8)
    if magic[:4] in (b"CDF\x01", b"CDF\x02"):
        from scipy.io import netcdf_file

        try:
            handle = netcdf_file(path, "r", mmap=False)
        except Exception as error:  # scipy raises many types for a damaged file
            raise InputError(f"{path}: cannot read the NetCDF 3 file ({error})") from None
        return {name: (tuple(v.dimensions), dict(v._attributes), lambda v=v: np.array(v.data))
                for name, v in handle.variables.items()}  # fmt: skip
    if magic == b"\x89HDF\r\n\x1a\n":
        try:
            import h5py
        except ImportError:
            raise InputError(f"{path}: is NetCDF 4 (HDF5): pip install 'rtraj[weather]' to read it") from None
        try:
            handle = h5py.File(path, "r")
            datasets = {name: v for name, v in handle.items() if isinstance(v, h5py.Dataset)}
            return {name: (tuple(axis[0].name.rsplit("/", 1)[-1] for axis in v.dims if len(axis)),
                           dict(v.attrs), lambda v=v: np.array(v[()])) for name, v in datasets.items()}  # fmt: skip
        except Exception as error:
            raise InputError(f"{path}: cannot read the NetCDF 4 file ({error})") from None
    raise InputError(f"{path}: neither an .hgt tile nor a NetCDF file; {_EXPECTED}")


def _text(value) -> str:
    value = np.asarray(value).reshape(-1)[0] if isinstance(value, np.ndarray) else value
    return bytes(value).decode("utf-8", "replace") if isinstance(value, bytes | np.bytes_) else str(value)


def _coordinate(variables: dict, names: tuple[str, ...], units: str, path: Path, role: str) -> str:
    """Return the name of the 1-D latitude or longitude variable, by its units or its name."""
    one_d = {name: v for name, v in variables.items() if len(v[0]) == 1}
    for name, (_, attributes, _) in one_d.items():
        if _text(attributes.get("units", "")).lower().replace(" ", "_") in (units, units.replace("s_", "_")):
            return name
    for name in names:
        if name in one_d:
            return name
    raise InputError(f"{path}: no {role} variable (by units {units!r} or a name of {', '.join(names)}); {_EXPECTED}")


def read_netcdf(path: str | Path) -> LonLatGrid:
    """Return the grid of a NetCDF DEM: elevation [m] over 1-D latitude and longitude."""
    path = Path(path)
    variables = _open_netcdf(path)
    lat_name = _coordinate(variables, _LATITUDE_NAMES, "degrees_north", path, "latitude")
    lon_name = _coordinate(variables, _LONGITUDE_NAMES, "degrees_east", path, "longitude")
    grids = {name: v for name, v in variables.items() if set(v[0]) == {lat_name, lon_name} and len(v[0]) == 2}
    name = next((n for n in _ELEVATION_NAMES if n in grids), next(iter(grids), None) if len(grids) == 1 else None)
    if name is None:
        raise InputError(f"{path}: no single elevation over ({lat_name}, {lon_name}) "
                         f"(found {', '.join(grids) or 'none'}); {_EXPECTED}")  # fmt: skip
    dimensions, attributes, read = grids[name]
    unit = _text(attributes.get("units", "m")).strip().lower()
    if unit not in _METRES:
        raise InputError(f"{path}: {name} is in {unit!r}; the heights must be in metres")
    raw = read()
    heights = raw.astype(float)
    for key in ("_FillValue", "missing_value"):
        if key in attributes:
            heights[raw == np.asarray(attributes[key]).reshape(-1)[0]] = math.nan
    if "scale_factor" in attributes:
        heights *= float(np.asarray(attributes["scale_factor"]).reshape(-1)[0])
    if "add_offset" in attributes:
        heights += float(np.asarray(attributes["add_offset"]).reshape(-1)[0])
    if dimensions[0] != lat_name:
        heights = heights.T
    latitude = variables[lat_name][2]().astype(float)
    longitude = variables[lon_name][2]().astype(float)
    return _checked(path, name, latitude, longitude, heights)


def _checked(path: Path, name: str, latitude, longitude, heights) -> LonLatGrid:
    """Return the grid with both axes ascending, or raise InputError for one rtraj cannot fly on."""
    if latitude.size >= 2 and latitude[0] > latitude[-1]:
        latitude, heights = latitude[::-1], heights[::-1]
    if len(latitude) < 2 or len(longitude) < 2:
        raise InputError(f"{path}: the grid has {len(latitude)} x {len(longitude)} nodes; a DEM needs at least 2 x 2")
    for values, role in ((latitude, "latitude"), (longitude, "longitude")):
        steps = np.diff(values)
        if not (np.all(steps > 0) and np.allclose(steps, steps[0], rtol=1e-6, atol=0.0)):
            raise InputError(f"{path}: the {role}s are not a regular ascending grid (a longitude grid across "
                             "the antimeridian is not read)")  # fmt: skip
    missing = np.argwhere(~np.isfinite(heights))
    if len(missing):
        row, column = missing[0]
        raise InputError(f"{path}: {len(missing)} missing values of {name}, the first at latitude "
                         f"{latitude[row]:.5f}, longitude {longitude[column]:.5f}; fill them before flying on it")  # fmt: skip
    return LonLatGrid(latitude, longitude, np.ascontiguousarray(heights))


def read_dem(path: str | Path) -> LonLatGrid:
    """Return a DEM file's grid, its format told by its name (.hgt) or its signature (NetCDF)."""
    path = Path(path)
    return read_hgt(path) if path.suffix.lower() == ".hgt" else read_netcdf(path)


# ---------------------------------------------------------------- placed in the frame


def _axis(nodes: np.ndarray, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return each value's cell (the index of its first node) and its fraction across it."""
    index = np.clip(np.searchsorted(nodes, values, side="right") - 1, 0, len(nodes) - 2)
    return index, (values - nodes[index]) / (nodes[index + 1] - nodes[index])


def _bilinear(grid: LonLatGrid, lat: np.ndarray, lon: np.ndarray) -> np.ndarray:
    """Return the DEM's heights [m] at points inside it, bilinear in latitude and longitude.

    As a + u (b - a), so that equal nodes give their value exactly (a flat DEM stays flat).
    """
    j, v = _axis(grid.latitude, lat)
    i, u = _axis(grid.longitude, lon)
    h = grid.heights
    low = h[j, i] + u * (h[j, i + 1] - h[j, i])
    high = h[j + 1, i] + u * (h[j + 1, i + 1] - h[j + 1, i])
    return low + v * (high - low)


def _inside(grid: LonLatGrid, lat, lon) -> np.ndarray:
    return ((grid.latitude[0] <= lat) & (lat <= grid.latitude[-1])
            & (grid.longitude[0] <= lon) & (lon <= grid.longitude[-1]))  # fmt: skip


def place(grid: LonLatGrid, site: SiteFrame, source: str, window: float = WINDOW_M) -> Terrain:
    """Return the DEM resampled onto a regular x-y grid of the frame about the pad.

    The grid's cells are square, as fine as the DEM's finer spacing (at most MAX_NODES
    nodes); it covers [-window, window]^2 about the pad, cut to the rows and columns whose
    every node lies in the DEM. Raises InputError naming ``source`` when the pad is outside.
    """
    south, north = grid.latitude[[0, -1]]
    west, east = grid.longitude[[0, -1]]
    if not (south <= site.latitude_deg <= north and west <= site.longitude_deg <= east):
        raise InputError(f"{source}: the launch site (latitude {site.latitude_deg:g}, longitude "
                         f"{site.longitude_deg:g}) is outside the terrain model's extent (latitude "
                         f"{south:g}..{north:g}, longitude {west:g}..{east:g})")  # fmt: skip
    # the DEM's extent in the frame: the bounding box of its outline, within the window
    edge = np.linspace(0.0, 1.0, 201)
    outline_lat = np.concatenate((south + 0 * edge, north + 0 * edge, south + (north - south) * edge,
                                  south + (north - south) * edge))  # fmt: skip
    outline_lon = np.concatenate((west + (east - west) * edge, west + (east - west) * edge, west + 0 * edge,
                                  east + 0 * edge))  # fmt: skip
    x, y, _ = to_frame(site, outline_lat, outline_lon, np.zeros_like(outline_lat))
    x_low, x_high = max(-window, float(x.min())), min(window, float(x.max()))
    y_low, y_high = max(-window, float(y.min())), min(window, float(y.max()))
    lat_step = float(grid.latitude[1] - grid.latitude[0]) * METRES_PER_DEGREE
    lon_step = float(grid.longitude[1] - grid.longitude[0]) * METRES_PER_DEGREE * math.cos(math.radians(site.latitude_deg))
    spacing = max(min(lat_step, lon_step), math.sqrt((x_high - x_low) * (y_high - y_low) / MAX_NODES))
    # nodes on multiples of the spacing, so that the pad (x = y = 0) is a node
    columns = np.arange(math.ceil(x_low / spacing), math.floor(x_high / spacing) + 1) * spacing
    rows = np.arange(math.ceil(y_low / spacing), math.floor(y_high / spacing) + 1) * spacing
    node_x, node_y = np.meshgrid(columns, rows)
    lat, lon, _ = to_geodetic(site, node_x, node_y, np.zeros_like(node_x))
    inside = _inside(grid, lat, lon)
    top, bottom, left, right = 0, len(rows), 0, len(columns)
    while bottom - top >= 2 and right - left >= 2:  # peel the edge that leaves the DEM most
        block = inside[top:bottom, left:right]
        outside = (1.0 - block[0].mean(), 1.0 - block[-1].mean(), 1.0 - block[:, 0].mean(), 1.0 - block[:, -1].mean())
        if not any(outside):
            break
        side = int(np.argmax(outside))
        top, bottom = top + (side == 0), bottom - (side == 1)
        left, right = left + (side == 2), right - (side == 3)
    if bottom - top < 2 or right - left < 2 or not inside[top:bottom, left:right].all():
        raise InputError(f"{source}: the terrain model covers too little about the launch site for a grid "
                         f"of {spacing:.0f} m cells")  # fmt: skip
    lat, lon = lat[top:bottom, left:right], lon[top:bottom, left:right]
    heights = _bilinear(grid, lat, lon)
    return Terrain(float(columns[left]), float(rows[top]), spacing, spacing, np.ascontiguousarray(heights))


def read_terrain(path: str, site: SiteFrame) -> Terrain:
    """Return a DEM file's ground in the frame of the site (see `place`)."""
    return place(read_dem(path), site, path)
