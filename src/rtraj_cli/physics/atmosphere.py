"""US 1976 standard atmosphere to 1000 km, with a ground-temperature offset (seed §2.4).

Below 86 km geometric altitude the model is the seven-layer table of geopotential altitude
(seed Tab. 2.4.1); from 86 km to 1000 km it is the seed's fits in geometric altitude
(Tabs. 2.4.2-2.4.4), with the printing errors of Tabs. 2.4.3-2.4.4 corrected. The core is
plain functions of SI floats using only :mod:`math`: `air_properties` runs in the ODE
right-hand side. `air_properties_array` is a thin wrapper for output tables.
See docs/atmosphere.md for the corrections, the 86 km seam and the validation.
"""

import math
from bisect import bisect_right
from typing import NamedTuple

import numpy as np

from rtraj_cli.physics.gravity import geopotential_altitude

R_AIR = 287.057
"""Gas constant of dry air [J/(kg K)] (seed eqs. 2.4.5, 3.3.4)."""

GAMMA_AIR = 1.4
"""Ratio of specific heats of air []."""

SUTHERLAND_MU_REF = 1.716e-5
"""Sutherland reference viscosity [Pa s] (spec errata 1: the seed prints 1.1716e-5)."""

SUTHERLAND_T_REF = 273.15
"""Sutherland reference temperature [K]."""

SUTHERLAND_S = 110.4
"""Sutherland constant [K]."""

US1976_EARTH_RADIUS = 6356766.0
"""Earth radius r0 [m] of the US 1976 standard; with it 86 km geometric is Zg = 84.852 km."""

MIN_ALTITUDE = -5000.0
"""Lowest altitude above sea level [m] the model accepts (lowest layer extrapolated)."""

SEAM_ALTITUDE = 86000.0
"""Geometric altitude [m] where the layer model hands over to the high-altitude fits."""

MAX_ALTITUDE = 1_000_000.0
"""Highest altitude above sea level [m] of the model."""

_G0 = 9.80665  # [m/s^2]
_M0 = 28.9644  # sea-level molar mass of air [kg/kmol]
_R_STAR = 8314.32  # universal gas constant of US 1976 [J/(kmol K)]
# g0 M0 / R* = 34.1632 K/km, the seed's exponent constant. Not g0 / R_AIR: R_AIR is rounded
# and would shift the pressure by 2.5e-4 at 84 km.
_GMR = _G0 * _M0 / _R_STAR  # [K/m]

# Tab. 2.4.1 (US 1976 Table 4): base geopotential altitude [m], base temperature [K] and
# lapse rate [K/m] of each layer.
_LAYER_BASES = (0.0, 11000.0, 20000.0, 32000.0, 47000.0, 51000.0, 71000.0)
_BASE_TEMPERATURES = (288.15, 216.65, 216.65, 228.65, 270.65, 270.65, 214.65)
_LAPSE_RATES = (-6.5e-3, 0.0, 1.0e-3, 2.8e-3, 0.0, -2.8e-3, -2.0e-3)


def _layer_state(layer: tuple[float, float, float, float], zg: float) -> tuple[float, float]:
    base, base_temperature, lapse, base_pressure = layer
    if lapse == 0.0:
        return base_temperature, base_pressure * math.exp(-_GMR * (zg - base) / base_temperature)
    temperature = base_temperature + lapse * (zg - base)
    return temperature, base_pressure * (base_temperature / temperature) ** (_GMR / lapse)


def _chain_layers() -> tuple[tuple[float, float, float, float], ...]:
    # Each base pressure is the layer below evaluated at its top, which keeps p exactly
    # continuous and reproduces Tab. 2.4.1's printed base pressures (22632.06 ... 3.956420 Pa)
    # to all their digits.
    layers = [(_LAYER_BASES[0], _BASE_TEMPERATURES[0], _LAPSE_RATES[0], 101325.0)]
    for layer in zip(_LAYER_BASES[1:], _BASE_TEMPERATURES[1:], _LAPSE_RATES[1:]):
        layers.append((*layer, _layer_state(layers[-1], layer[0])[1]))
    return tuple(layers)


_LAYERS = _chain_layers()
# Index = number of layer tops at or below Zg: negative altitudes fall in the first layer
# and the 71 km layer runs on past 84.852 km when the local radius exceeds r0.
_LAYER_TOPS = _LAYER_BASES[1:]

# Tabs. 2.4.3 and 2.4.4: ln p [Pa] and ln rho [kg/m^3] = A z^4 + B z^3 + C z^2 + D z + E with
# z the geometric altitude in km, coefficients (A, B, C, D, E) per band, unscaled. The
# seed's rows are R. A. Braeunig's fits to the US 1976 tables (as also tabulated in
# poliastro's coesa76_p.dat and coesa76_rho.dat, which every other seed entry matches digit
# for digit); the seed lost decimal points in three entries (spec errata 5):
#   pressure 100-110 km  B = 6.693926e-5   (seed printed 10^7 B = 0.6693926, read 669.3926)
#   pressure 110-120 km  B = -6.539316e-5  (seed printed 10^7 B = -0.6539316, read -653.9316)
#   density  86-91 km    B = -3.322622e-6  (seed printed 10^9 B = -3322622, read -3322.622)
# With these, every band meets its neighbours within 0.07 % and the published US 1976
# table (NASA-TM-X-74335) within 0.12 % in p and 0.07 % in rho (tests/validation).
_BAND_TOPS = (91.0, 100.0, 110.0, 120.0, 150.0, 200.0, 300.0, 500.0, 750.0)
_PRESSURE_FITS = (
    (0.0, 2.159582e-06, -4.836957e-04, -0.1425192, 13.47530),  # 86-91 km
    (0.0, 3.304895e-05, -9.062730e-03, 0.6516698, -11.03037),  # 91-100 km
    (0.0, 6.693926e-05, -1.945388e-02, 1.719080, -47.75030),  # 100-110 km (corrected B)
    (0.0, -6.539316e-05, 2.485568e-02, -3.223620, 135.9355),  # 110-120 km (corrected B)
    (2.283506e-07, -1.343221e-04, 2.999016e-02, -3.055446, 113.5764),  # 120-150 km
    (1.209434e-08, -9.692458e-06, 3.002041e-03, -0.4523015, 19.19151),  # 150-200 km
    (8.113942e-10, -9.822568e-07, 4.687616e-04, -0.1231710, 3.067409),  # 200-300 km
    (9.814674e-11, -1.654439e-07, 1.148115e-04, -0.05431334, -2.011365),  # 300-500 km
    (-7.835161e-11, 1.964589e-07, -1.657213e-04, 0.04305869, -14.77132),  # 500-750 km
    (2.813255e-11, -1.120689e-07, 1.695568e-04, -0.1188941, 14.56718),  # 750-1000 km
)
_DENSITY_FITS = (
    (0.0, -3.322622e-06, 9.111460e-04, -0.2609971, 5.944694),  # 86-91 km (corrected B)
    (0.0, 2.873405e-05, -8.492037e-03, 0.6541179, -23.62010),  # 91-100 km
    (-1.240774e-05, 5.162063e-03, -8.048342e-01, 55.55996, -1443.338),  # 100-110 km
    (0.0, -8.854164e-05, 3.373254e-02, -4.390837, 176.5294),  # 110-120 km
    (3.661771e-07, -2.154344e-04, 4.809214e-02, -4.884744, 172.3597),  # 120-150 km
    (1.906032e-08, -1.527799e-05, 4.724294e-03, -0.6992340, 20.50921),  # 150-200 km
    (1.199282e-09, -1.451051e-06, 6.910474e-04, -0.1736220, -5.321644),  # 200-300 km
    (1.140564e-10, -2.130756e-07, 1.570762e-04, -0.07029296, -12.89844),  # 300-500 km
    (8.105631e-12, -2.358417e-09, -2.635110e-06, -0.01562608, -20.02246),  # 500-750 km
    (-3.701195e-12, -8.608611e-09, 5.118829e-05, -0.06600998, -6.137674),  # 750-1000 km
)


class AirProperties(NamedTuple):
    """Air at one altitude (floats) or at many (arrays of one shape)."""

    T: float
    """Temperature, offset included [K]"""
    p: float
    """Pressure [Pa]"""
    rho: float
    """Density [kg/m^3]"""
    c: float
    """Speed of sound [m/s]"""
    mu: float
    """Dynamic viscosity [Pa s]"""
    nu: float
    """Kinematic viscosity [m^2/s]"""


def _high_altitude_temperature(z_km: float) -> float:
    # Tab. 2.4.2, with the 91-110 km ellipse as sqrt(1 - ...) (spec errata 4).
    if z_km < 91.0:
        return 186.8673
    if z_km < 110.0:
        x = (z_km - 91.0) / 19.9429
        return 263.1905 - 76.3232 * math.sqrt(1.0 - x * x)
    if z_km < 120.0:
        return 240.0 + 12.0 * (z_km - 110.0)
    # 6356.766 km is the US 1976 r0 of the standard's own formula, not the local radius.
    return 1000.0 - 640.0 * math.exp(-0.01875 * (z_km - 120.0) * 6476.766 / (6356.766 + z_km))


def _exp_quartic(coefficients: tuple[float, float, float, float, float], z_km: float) -> float:
    a, b, c, d, e = coefficients
    return math.exp((((a * z_km + b) * z_km + c) * z_km + d) * z_km + e)


def _out_of_range(altitude_msl: float) -> ValueError:
    return ValueError(
        f"altitude {altitude_msl} m above sea level is outside the atmosphere model's range "
        f"[{MIN_ALTITUDE:g} m, {MAX_ALTITUDE:g} m]"
    )


def standard_atmosphere(altitude_msl: float, radius: float) -> tuple[float, float, float]:
    """Model temperature T [K], pressure p [Pa] and density rho [kg/m^3], without offset.

    Below 86 km the layers of Tab. 2.4.1 in geopotential altitude Zg = R z / (R + z); from
    86 km up the fits of Tabs. 2.4.2-2.4.4 in geometric altitude.

    Parameters
    ----------
    altitude_msl : float
        Geometric altitude above sea level, [m]; from -5000 to 1e6
    radius : float
        Earth radius R used for the geopotential altitude, [m]

    Raises
    ------
    ValueError
        If the altitude is outside [-5 km, 1000 km] or not a number.

    Examples
    --------
    >>> T, p, rho = standard_atmosphere(0.0, US1976_EARTH_RADIUS)
    >>> T, p, round(rho, 4)
    (288.15, 101325.0, 1.225)
    >>> T, p, rho = standard_atmosphere(1e6, US1976_EARTH_RADIUS)
    >>> round(T, 2), round(p / 7.5138e-9, 3), round(rho / 3.561e-15, 3)  # US 1976 table
    (1000.0, 1.0, 1.0)
    """
    if not MIN_ALTITUDE <= altitude_msl <= MAX_ALTITUDE:
        raise _out_of_range(altitude_msl)
    return _model_state(altitude_msl, radius)


def _model_state(altitude_msl: float, radius: float) -> tuple[float, float, float]:
    # The unchecked core of standard_atmosphere; the compiled kernel (kernel.py) compiles
    # this same function, so it must stay free of Python-only constructs besides bisect_right.
    if altitude_msl < SEAM_ALTITUDE:
        zg = geopotential_altitude(altitude_msl, radius)
        temperature, pressure = _layer_state(_LAYERS[bisect_right(_LAYER_TOPS, zg)], zg)
        return temperature, pressure, pressure / (R_AIR * temperature)
    z_km = altitude_msl * 1e-3
    band = bisect_right(_BAND_TOPS, z_km)
    return (
        _high_altitude_temperature(z_km),
        _exp_quartic(_PRESSURE_FITS[band], z_km),
        _exp_quartic(_DENSITY_FITS[band], z_km),
    )


def temperature_offset(ground_temperature: float, site_elevation: float, radius: float) -> float:
    """Temperature offset dT = T0 - T00 [K] of the measured ground temperature from the model.

    Parameters
    ----------
    ground_temperature : float
        Measured air temperature T0 at the launch site, [K]
    site_elevation : float
        Launch site elevation h above sea level, [m]
    radius : float
        Earth radius R at the site's latitude, [m]
    """
    return ground_temperature - standard_atmosphere(site_elevation, radius)[0]


def speed_of_sound(T: float) -> float:
    """Speed of sound c [m/s] in air (eq. 3.3.4); works on floats and numpy arrays.

    Parameters
    ----------
    T : float
        Air temperature, [K]

    Examples
    --------
    >>> round(speed_of_sound(288.15), 1)
    340.3
    """
    return (GAMMA_AIR * R_AIR * T) ** 0.5


def dynamic_viscosity(T: float) -> float:
    """Dynamic viscosity mu [Pa s] of air by Sutherland's law (eq. 3.3.5, errata 1 applied).

    Works on floats and numpy arrays.

    Parameters
    ----------
    T : float
        Air temperature, [K]
    """
    ratio = T / SUTHERLAND_T_REF
    # ratio^1.5 as ratio * sqrt(ratio), not a power (which costs several times a square root)
    return SUTHERLAND_MU_REF * ratio * ratio**0.5 * (SUTHERLAND_T_REF + SUTHERLAND_S) / (T + SUTHERLAND_S)


def air_properties(
    altitude_msl: float, radius: float, temperature_offset: float = 0.0
) -> AirProperties:
    """Air temperature, pressure, density, speed of sound and viscosities at an altitude.

    The temperature is the model's plus the offset (eq. 2.4.8); the pressure is the model's.
    The density is the model's scaled by T_model / T: below 86 km that is p / (R_air T)
    (eq. 2.4.9), and above it the offset acts on the fitted density the same way.

    Parameters
    ----------
    altitude_msl : float
        Geometric altitude above sea level h + z, [m]; from -5000 to 1e6
    radius : float
        Earth radius R at the launch site's latitude, [m]
    temperature_offset : float
        Offset dT of the ground temperature from the model (see `temperature_offset`), [K]

    Raises
    ------
    ValueError
        If the altitude is outside the model's range, or the offset makes T <= 0 K.

    Examples
    --------
    >>> air = air_properties(0.0, US1976_EARTH_RADIUS, 10.0)
    >>> air.T, air.p, round(air.rho, 4)
    (298.15, 101325.0, 1.1839)
    """
    model_temperature, pressure, model_density = standard_atmosphere(altitude_msl, radius)
    temperature = model_temperature + temperature_offset
    if not temperature > 0.0:
        raise ValueError(
            f"temperature offset {temperature_offset} K gives T = {temperature} K "
            f"at {altitude_msl} m; the temperature must stay above 0 K"
        )
    return _offset_air(model_temperature, pressure, model_density, temperature)


def _offset_air(
    model_temperature: float, pressure: float, model_density: float, temperature: float
) -> AirProperties:
    # The unchecked core of air_properties, compiled as it is by kernel.py.
    density = model_density * model_temperature / temperature
    mu = dynamic_viscosity(temperature)
    return AirProperties(
        temperature, pressure, density, speed_of_sound(temperature), mu, mu / density
    )


def air_properties_array(
    altitudes_msl: np.ndarray, radius: float, temperature_offset: float = 0.0
) -> AirProperties:
    """`air_properties` at each altitude, as an AirProperties of arrays of the input's shape.

    For output tables; the solver calls the scalar function.

    Parameters
    ----------
    altitudes_msl : numpy.ndarray
        Geometric altitudes above sea level, [m]
    radius : float
        Earth radius R at the launch site's latitude, [m]
    temperature_offset : float
        Offset dT of the ground temperature from the model, [K]
    """
    altitudes = np.asarray(altitudes_msl, dtype=float)
    rows = [air_properties(float(h), radius, temperature_offset) for h in altitudes.ravel()]
    columns = np.array(rows, dtype=float).reshape((*altitudes.shape, len(AirProperties._fields)))
    return AirProperties(*np.moveaxis(columns, -1, 0))
