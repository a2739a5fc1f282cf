"""Write bella_lui_ensemble.grib2: a 5-member ensemble made from the Bella Lui ERA5 GRIB 2.

Run from the repository's root: `.venv/bin/python tests/data/weather/grib/make_ensemble_grib2.py`
(ecCodes' Python bindings: `pip install 'rtraj[grib]'`). SOURCE.md beside this script says
what the file holds and why.

Not a forecast: an ensemble of the right shape made from one analysis. Every message of
bella_lui_era5.grib2 valid at 12:00 and 13:00 UTC is written once per member k = 0 ... 4,
as an ensemble member (product template 4.1, perturbationNumber k, 5 forecasts in the
ensemble), with member k's wind (u, v) the analysis's times WIND_FACTORS[k] and its
temperature the analysis's plus TEMPERATURE_STEPS[k] K; the geopotential is the analysis's.
"""

from __future__ import annotations

from pathlib import Path

import eccodes

HERE = Path(__file__).resolve().parent
SOURCE = HERE / "bella_lui_era5.grib2"
TARGET = HERE / "bella_lui_ensemble.grib2"
HOURS = (1200, 1300)  # validityTime of the messages kept
WIND_FACTORS = (0.5, 0.8, 1.0, 1.3, 1.7)  # member k's wind, times the analysis's
TEMPERATURE_STEPS = (-1.0, -0.5, 0.0, 0.5, 1.0)  # member k's temperature, plus the analysis's [K]


def main(target_path: Path = TARGET) -> None:
    """Write the file (to ``target_path``)."""
    members = len(WIND_FACTORS)
    with open(SOURCE, "rb") as stream, open(target_path, "wb") as out:
        while (handle := eccodes.codes_grib_new_from_file(stream)) is not None:
            if eccodes.codes_get(handle, "validityTime") in HOURS:
                name = eccodes.codes_get(handle, "shortName")
                values = eccodes.codes_get_values(handle)
                for k in range(members):
                    clone = eccodes.codes_clone(handle)
                    eccodes.codes_set(clone, "productDefinitionTemplateNumber", 1)
                    eccodes.codes_set(clone, "perturbationNumber", k)
                    eccodes.codes_set(clone, "numberOfForecastsInEnsemble", members)
                    if name in ("u", "v"):
                        eccodes.codes_set_values(clone, values * WIND_FACTORS[k])
                    elif name == "t":
                        eccodes.codes_set_values(clone, values + TEMPERATURE_STEPS[k])
                    eccodes.codes_write(clone, out)
                    eccodes.codes_release(clone)
            eccodes.codes_release(handle)


if __name__ == "__main__":
    main()
