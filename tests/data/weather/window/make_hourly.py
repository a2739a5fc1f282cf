"""Write bella_lui_era5_hourly.nc: six hours of ERA5-like weather made from the Bella Lui file.

Run from the repository's root: `.venv/bin/python tests/data/weather/window/make_hourly.py`.
SOURCE.md beside this script says what the file holds and why.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from scipy.io import netcdf_file

HERE = Path(__file__).resolve().parent
SOURCE = HERE.parent / "bella_lui_weather_data_ERA5.nc"
TARGET = HERE / "bella_lui_era5_hourly.nc"
BASE_HOUR = 1053157  # 2020-02-22 13:00 UTC in hours since 1900-01-01, the launch hour
HOURS = range(-3, 3)  # 10:00 to 15:00 UTC
LATITUDES, LONGITUDES = (47.5, 47.25, 47.0), (8.75, 9.0, 9.25)  # the 3 x 3 cells around the site
WIND_GROWTH_PER_HOUR = 2.0  # the wind's speed is 2**k times the launch hour's, k hours from it
WIND_TURN_PER_HOUR_DEG = 25.0  # and turned by 25 k deg (counter-clockwise, seen from above)
WARMING_PER_HOUR_K = 0.4  # the air warms by 0.4 K an hour at every level
FILL = -32767


def unpacked(variable) -> np.ndarray:
    return variable.data.astype(float) * float(variable.scale_factor) + float(variable.add_offset)


def pack(values: np.ndarray) -> tuple[np.ndarray, float, float]:
    """Return int16 values, scale_factor and add_offset as grib_to_netcdf packs a field."""
    low, high = float(values.min()), float(values.max())
    offset = (high + low) / 2.0
    scale = max(high - low, 1e-12) / (2.0 * 32766.0)
    return np.round((values - offset) / scale).astype(np.int16), scale, offset


def main(target_path: Path = TARGET) -> None:
    """Write the file (to ``target_path``; tests/integration/test_window.py writes it again and compares)."""
    source = netcdf_file(SOURCE, "r", mmap=False)
    variables = source.variables
    hour = list(variables["time"].data).index(BASE_HOUR)
    lat = [list(variables["latitude"].data).index(value) for value in LATITUDES]
    lon = [list(variables["longitude"].data).index(value) for value in LONGITUDES]
    fields = {name: unpacked(variables[name])[hour][:, lat][:, :, lon] for name in ("z", "t", "u", "v")}
    series = {name: [] for name in fields}
    for k in HOURS:
        turn, scale = math.radians(WIND_TURN_PER_HOUR_DEG * k), WIND_GROWTH_PER_HOUR**k
        u, v = fields["u"], fields["v"]
        series["u"].append(scale * (u * math.cos(turn) - v * math.sin(turn)))
        series["v"].append(scale * (u * math.sin(turn) + v * math.cos(turn)))
        series["t"].append(fields["t"] + WARMING_PER_HOUR_K * k)
        series["z"].append(fields["z"])
    target = netcdf_file(target_path, "w", version=2)  # 64-bit offsets, as the source
    target.Conventions = "CF-1.6"
    target.history = (f"made by tests/data/weather/window/make_hourly.py from {SOURCE.name} (2020-02-22 13:00 UTC): "
                      "six hours, the wind scaled by 2**k and turned by 25 k deg, the air warmed by 0.4 k K, "
                      "k hours from 13:00")  # fmt: skip
    for name, size in (("longitude", len(LONGITUDES)), ("latitude", len(LATITUDES)),
                       ("level", variables["level"].shape[0]), ("time", len(HOURS))):  # fmt: skip
        target.createDimension(name, size)
    for name, values, typecode in (("longitude", np.array(LONGITUDES), "f"), ("latitude", np.array(LATITUDES), "f"),
                                   ("level", variables["level"].data, "i"),
                                   ("time", np.array([BASE_HOUR + k for k in HOURS]), "i")):  # fmt: skip
        out = target.createVariable(name, typecode, (name,))
        out[:] = values
        for key, value in variables[name]._attributes.items():
            setattr(out, key, value)
    for name, values in series.items():
        packed, scale, offset = pack(np.array(values))
        out = target.createVariable(name, "h", ("time", "level", "latitude", "longitude"))
        out[:] = packed
        for key, value in variables[name]._attributes.items():
            setattr(out, key, value)
        out.scale_factor, out.add_offset = np.float64(scale), np.float64(offset)
        out._FillValue, out.missing_value = np.int16(FILL), np.int16(FILL)
    target.close()
    source.close()


if __name__ == "__main__":
    main()
