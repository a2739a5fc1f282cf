"""Write bella_lui_era5.grib2: the Bella Lui ERA5 NetCDF file, every field, as GRIB 2.

Run from the repository's root: `.venv/bin/python tests/data/weather/grib/make_bella_lui_grib2.py`
(ecCodes' Python bindings: `pip install 'rtraj[grib]'`). SOURCE.md beside this script says
what the file holds and why.

Each message starts from ecCodes' sample "regular_ll_pl_grib2" (a deterministic analysis
on a pressure level, product template 4.0: no ensemble member) and gets its field's keys
set one by one: the parameter, the level, the date and hour, the grid, and the values
unpacked from the NetCDF file's int16. The grid is written south to north
(jScansPositively = 1, as DWD's ICON files are), the reverse of the NetCDF file's, so a
reader must place the points by their latitudes and not by their order. The values are
packed again with simple packing at 24 bits per value.
"""

from __future__ import annotations

from datetime import datetime, timedelta
from pathlib import Path

import eccodes
import numpy as np
from scipy.io import netcdf_file

HERE = Path(__file__).resolve().parent
SOURCE = HERE.parent / "bella_lui_weather_data_ERA5.nc"
TARGET = HERE / "bella_lui_era5.grib2"
PARAM_IDS = {"z": 129, "t": 130, "u": 131, "v": 132}  # ecCodes' parameter database (ECMWF's)
BITS_PER_VALUE = 24
EPOCH = datetime(1900, 1, 1)  # the source's time units: hours since 1900-01-01 00:00:00.0


def unpacked(variable) -> np.ndarray:
    return variable.data.astype(float) * float(variable.scale_factor) + float(variable.add_offset)


def main(target_path: Path = TARGET) -> None:
    """Write the file (to ``target_path``)."""
    with netcdf_file(SOURCE, "r", mmap=False) as source:
        variables = source.variables
        lat = variables["latitude"].data.astype(float)
        lon = variables["longitude"].data.astype(float)
        levels = variables["level"].data.astype(int)
        hours = variables["time"].data.astype(int)
        fields = {name: unpacked(variables[name]) for name in PARAM_IDS}
    south_to_north = np.argsort(lat)
    west_to_east = np.argsort(lon)
    with open(target_path, "wb") as out:
        for k, hour in enumerate(hours):
            moment = EPOCH + timedelta(hours=int(hour))
            for m, level in enumerate(levels):
                for name, param_id in PARAM_IDS.items():
                    handle = eccodes.codes_grib_new_from_samples("regular_ll_pl_grib2")
                    for key, value in (
                        ("paramId", param_id),
                        ("typeOfLevel", "isobaricInhPa"),
                        ("level", int(level)),
                        ("dataDate", int(moment.strftime("%Y%m%d"))),
                        ("dataTime", moment.hour * 100),
                        ("step", 0),
                        ("Ni", lon.size),
                        ("Nj", lat.size),
                        ("iScansNegatively", 0),
                        ("jScansPositively", 1),
                        ("latitudeOfFirstGridPointInDegrees", float(lat.min())),
                        ("latitudeOfLastGridPointInDegrees", float(lat.max())),
                        ("longitudeOfFirstGridPointInDegrees", float(lon.min())),
                        ("longitudeOfLastGridPointInDegrees", float(lon.max())),
                        ("iDirectionIncrementInDegrees", float(np.diff(np.sort(lon))[0])),
                        ("jDirectionIncrementInDegrees", float(np.diff(np.sort(lat))[0])),
                        ("packingType", "grid_simple"),
                        ("bitsPerValue", BITS_PER_VALUE),
                    ):
                        eccodes.codes_set(handle, key, value)
                    grid = fields[name][k, m][south_to_north][:, west_to_east]  # rows south to north
                    eccodes.codes_set_values(handle, grid.reshape(-1))
                    eccodes.codes_write(handle, out)
                    eccodes.codes_release(handle)


if __name__ == "__main__":
    main()
