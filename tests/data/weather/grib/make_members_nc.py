"""Write era5-levels-members.nc: cfgrib's NetCDF conversion of era5-levels-members.grib.

cfgrib's repository publishes this conversion beside the GRIB file
(tests/sample-data/era5-levels-members.nc), but the copy of the repository this project
took its samples from lacks files of 4 MiB and more, and that one is larger. So it is made
again here, as cfgrib makes it: ``xarray.open_dataset(..., engine="cfgrib").to_netcdf(...)``
(NetCDF 4), the variables compressed with zlib to keep the file small (compression changes
no value). Needs xarray and cfgrib, which rtraj does not: run it where both are installed,
from the repository's root, e.g.

    pip install --target /tmp/xr --no-deps xarray   # cfgrib and pandas already installed
    PYTHONPATH=/tmp/xr .venv/bin/python tests/data/weather/grib/make_members_nc.py

SOURCE.md beside this script says what the file holds.
"""

from __future__ import annotations

from pathlib import Path

import xarray

HERE = Path(__file__).resolve().parent
SOURCE = HERE / "era5-levels-members.grib"
TARGET = HERE / "era5-levels-members.nc"


def main(target_path: Path = TARGET) -> None:
    """Write the file (to ``target_path``)."""
    dataset = xarray.open_dataset(SOURCE, engine="cfgrib", backend_kwargs={"indexpath": ""})
    encoding = {name: {"zlib": True, "complevel": 4} for name in dataset.data_vars}
    dataset.to_netcdf(target_path, encoding=encoding)
    dataset.close()


if __name__ == "__main__":
    main()
