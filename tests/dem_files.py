"""Digital elevation model files written for the terrain tests: an SRTM .hgt tile and a NetCDF 3 grid.

The .hgt layout is SRTM's (the USGS SRTM documentation, "SRTM Topography", 2009): big-endian
signed 16-bit heights [m], `side` x `side` samples, the north row first, each row west to
east, the file named by the tile's south-west corner. The NetCDF is COARDS/CF: 1-D lat
(degrees_north) and lon (degrees_east), elevation [m] over (lat, lon), written by scipy.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np


def tile_name(south: int, west: int) -> str:
    """Return the SRTM name of the 1-degree tile whose south-west corner is (south, west) [deg]."""
    return f"{'N' if south >= 0 else 'S'}{abs(south):02d}{'E' if west >= 0 else 'W'}{abs(west):03d}.hgt"


def write_hgt(directory: Path, south: int, west: int, heights: np.ndarray) -> Path:
    """Write heights (side x side, row 0 the southern one) as an SRTM tile; return its path."""
    path = Path(directory) / tile_name(south, west)
    path.write_bytes(np.asarray(heights)[::-1].astype(">i2").tobytes())
    return path


def write_netcdf(path: Path, latitude, longitude, heights, descending: bool = False) -> Path:
    """Write elevation [m] over (lat, lon) as NetCDF 3; descending: the rows north first."""
    from scipy.io import netcdf_file

    latitude, heights = np.asarray(latitude, dtype=float), np.asarray(heights, dtype=float)
    if descending:
        latitude, heights = latitude[::-1], heights[::-1]
    with netcdf_file(path, "w") as handle:
        handle.createDimension("lat", len(latitude))
        handle.createDimension("lon", len(longitude))
        lat = handle.createVariable("lat", "d", ("lat",))
        lat[:] = latitude
        lat.units = b"degrees_north"
        lon = handle.createVariable("lon", "d", ("lon",))
        lon[:] = np.asarray(longitude, dtype=float)
        lon.units = b"degrees_east"
        elevation = handle.createVariable("elevation", "f", ("lat", "lon"))
        elevation[:] = heights
        elevation.units = b"m"
    return path


def grid(site_lat: float, site_lon: float, half_width_deg: float, step_deg: float):
    """Return (latitude, longitude) node vectors [deg] about a site, `step_deg` apart."""
    count = round(2 * half_width_deg / step_deg) + 1
    return (site_lat - half_width_deg + step_deg * np.arange(count),
            site_lon - half_width_deg + step_deg * np.arange(count))  # fmt: skip
