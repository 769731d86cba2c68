"""Atmospheres: the air's density (and for ISA its temperature, pressure, speed of sound) at an altitude.

An atmosphere is any object with a ``density_kgpm3(altitude_msl_m)`` that works on floats and on numpy arrays
(geometric altitude above mean sea level, m), so a model never needs to know which one it flies in.

* :class:`ConstantAtmosphere`: the paper's assumption (section 4.1), density independent of altitude.
* :class:`StandardAtmosphere`: the U.S. Standard Atmosphere, 1976 (NOAA/NASA/USAF, NOAA-S/T 76-1562,
  Washington 1976), identical to the ICAO/ISO standard atmosphere below 32 km: seven layers of linear
  temperature in geopotential altitude from the surface to 84.852 km geopotential (86 km geometric).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol, TypeVar

import numpy as np

from flightsim_cli.core.jit import compiled, kernel

ArrayOrFloat = TypeVar("ArrayOrFloat", float, np.ndarray)


class Atmosphere(Protocol):
    """Density of the air (kg/m^3) at a geometric altitude above mean sea level (m)."""

    name: str

    def density_kgpm3(self, altitude_msl_m: ArrayOrFloat) -> ArrayOrFloat:
        """Density (kg/m^3) at ``altitude_msl_m`` (m); floats and numpy arrays alike."""
        ...


@dataclass(frozen=True)
class ConstantAtmosphere:
    """Density independent of altitude: the paper's assumption "density of fluid remains constant"."""

    density: float
    name: str = "constant"

    def density_kgpm3(self, altitude_msl_m: ArrayOrFloat) -> ArrayOrFloat:
        """``density`` (kg/m^3) at every altitude; keeps the shape of an array argument."""
        return altitude_msl_m * 0.0 + self.density


# U.S. Standard Atmosphere 1976 constants (NOAA-S/T 76-1562, section 1.2 and table 4).
G0_MPS2 = 9.80665  # m/s^2, sea-level gravity g0 of the standard (also its geopotential metre's unit)
R_STAR_J_PER_KMOL_K = 8.31432e3  # J/(kmol K), the gas constant R* as the 1976 standard gives it
M0_KG_PER_KMOL = 28.9644  # kg/kmol, mean molecular weight of sea-level air
GAMMA_AIR = 1.4  # ratio of specific heats of air (the standard's speed-of-sound equation)
EARTH_RADIUS_M = 6356766.0  # m, the effective Earth radius r0 for geopotential altitude
SEA_LEVEL_TEMPERATURE_K = 288.15  # K
SEA_LEVEL_PRESSURE_PA = 101325.0  # Pa
R_AIR_J_PER_KG_K = R_STAR_J_PER_KMOL_K / M0_KG_PER_KMOL  # J/(kg K), 287.053

# Layer bases: geopotential altitude H_b (m') and temperature lapse rate L_b (K/m'), table 4 of the standard.
LAYER_BASE_M = (0.0, 11000.0, 20000.0, 32000.0, 47000.0, 51000.0, 71000.0)
LAYER_LAPSE_K_PER_M = (-0.0065, 0.0, 0.0010, 0.0028, 0.0, -0.0028, -0.0020)
TOP_GEOPOTENTIAL_M = 84852.0  # m', the top of the seven layers (86 km geometric)
BOTTOM_GEOMETRIC_M = -5000.0  # m, the bottom of the standard's tables
TOP_GEOMETRIC_M = 86000.0  # m


def _layer_bases() -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Temperature (K) and pressure (Pa) at each layer base, by the standard's eqs. (23) and (33a, 33b)."""
    temperatures, pressures = [SEA_LEVEL_TEMPERATURE_K], [SEA_LEVEL_PRESSURE_PA]
    for i in range(len(LAYER_BASE_M) - 1):
        t_b, p_b, lapse = temperatures[-1], pressures[-1], LAYER_LAPSE_K_PER_M[i]
        dh = LAYER_BASE_M[i + 1] - LAYER_BASE_M[i]
        temperatures.append(t_b + lapse * dh)
        pressures.append(_layer_pressure(p_b, t_b, lapse, dh))
    return tuple(temperatures), tuple(pressures)


@kernel
def _layer_pressure(p_b: float, t_b: float, lapse: float, dh: float) -> float:
    """Pressure (Pa) ``dh`` (m') above a layer base at ``p_b`` (Pa), ``t_b`` (K) with lapse rate ``lapse`` (K/m')."""
    if lapse == 0.0:
        return p_b * math.exp(-G0_MPS2 * M0_KG_PER_KMOL * dh / (R_STAR_J_PER_KMOL_K * t_b))  # eq. (33b)
    return p_b * (t_b / (t_b + lapse * dh)) ** (G0_MPS2 * M0_KG_PER_KMOL / (R_STAR_J_PER_KMOL_K * lapse))  # (33a)


LAYER_TEMPERATURE_K, LAYER_PRESSURE_PA = _layer_bases()


@kernel
def geopotential_altitude_m(geometric_m: ArrayOrFloat) -> ArrayOrFloat:
    """Geopotential altitude H = r0 Z / (r0 + Z) (m') of geometric altitude Z (m), the standard's eq. (18)."""
    return EARTH_RADIUS_M * geometric_m / (EARTH_RADIUS_M + geometric_m)


def geometric_altitude_m(geopotential_m: ArrayOrFloat) -> ArrayOrFloat:
    """Geometric altitude Z = r0 H / (r0 - H) (m) of geopotential altitude H (m'): the standard's eq. (18) for Z."""
    return EARTH_RADIUS_M * geopotential_m / (EARTH_RADIUS_M - geopotential_m)


@dataclass(frozen=True)
class AtmosphereState:
    """Temperature T (K), pressure p (Pa), density rho (kg/m^3) and speed of sound a (m/s), arrays or floats."""

    temperature_k: np.ndarray
    pressure_pa: np.ndarray
    density_kgpm3: np.ndarray
    speed_of_sound_mps: np.ndarray


@dataclass(frozen=True)
class StandardAtmosphere:
    """The U.S. Standard Atmosphere 1976 (= ISA below 32 km), from -5 km to 86 km geometric altitude.

    Temperature is linear in geopotential altitude H within each layer, T = T_b + L_b (H - H_b) (eq. 23);
    pressure follows hydrostatic equilibrium, eqs. (33a) (L_b != 0) and (33b) (L_b = 0); density from the
    perfect gas law rho = p M0 / (R* T) (eq. 42); speed of sound a = sqrt(gamma R* T / M0) (eq. 50).
    Below 86 km the molecular weight is M0, so the molecular-scale temperature is the kinetic one. Outside
    -5 km..86 km every property is NaN: a flight there is not in this model's atmosphere, and the
    simulation stops with a non-finite state instead of flying on extrapolated air.
    """

    name: str = "isa"
    temperature_deviation_k: float = 0.0  # ISA + dT: a day this much warmer (K) at every altitude (deviated_state)

    def density_kgpm3(self, altitude_msl_m: ArrayOrFloat) -> ArrayOrFloat:
        """Density (kg/m^3) at geometric altitude ``altitude_msl_m`` (m): a float, or an array (:meth:`state`)."""
        if isinstance(altitude_msl_m, float | int):
            return deviated_state(float(altitude_msl_m), self.temperature_deviation_k)[2]  # type: ignore[return-value]
        return self.state(altitude_msl_m).density_kgpm3  # type: ignore[return-value]

    def state(self, altitude_msl_m: ArrayOrFloat) -> AtmosphereState:
        """Temperature, pressure, density and speed of sound at geometric altitude ``altitude_msl_m`` (m).

        :func:`state_scalar` at every altitude of an array, in a compiled loop (the same equations).
        """
        z = np.asarray(altitude_msl_m, dtype=float)
        columns = np.empty((4, z.size))  # allocated here: see :func:`~flightsim_cli.core.jit.compiled`
        compiled(_state_columns)(np.ascontiguousarray(z.reshape(-1)), float(self.temperature_deviation_k), columns)
        temperature, pressure, density, speed_of_sound = (column.reshape(z.shape) for column in columns)
        return AtmosphereState(temperature, pressure, density, speed_of_sound)


def _state_columns(altitude_msl_m: np.ndarray, temperature_deviation_k: float, out: np.ndarray) -> None:
    """Rows T (K), p (Pa), rho (kg/m^3), a (m/s) of :func:`deviated_state` at each altitude (m) into ``out`` (4, N)."""
    for i in range(altitude_msl_m.size):
        out[0, i], out[1, i], out[2, i], out[3, i] = deviated_state(altitude_msl_m[i], temperature_deviation_k)


@kernel
def standard_temperature_pressure(altitude_msl_m: float) -> tuple[float, float]:
    """Temperature (K) and pressure (Pa) of the standard at one altitude (m): eqs. (18), (23), (33a), (33b).

    NaN outside -5 km..86 km. What :func:`state_scalar`, :func:`deviated_state` and :func:`deviated_density` share.
    """
    if not BOTTOM_GEOMETRIC_M <= altitude_msl_m <= TOP_GEOMETRIC_M:
        return math.nan, math.nan
    h = geopotential_altitude_m(altitude_msl_m)
    i = 0
    while i < 6 and h >= LAYER_BASE_M[i + 1]:
        i += 1
    t_b, p_b, lapse = LAYER_TEMPERATURE_K[i], LAYER_PRESSURE_PA[i], LAYER_LAPSE_K_PER_M[i]
    dh = h - LAYER_BASE_M[i]
    return t_b + lapse * dh, _layer_pressure(p_b, t_b, lapse, dh)


@kernel
def state_scalar(altitude_msl_m: float) -> tuple[float, float, float, float]:
    """Temperature (K), pressure (Pa), density (kg/m^3) and speed of sound (m/s) at one altitude (m), floats.

    The standard's eqs. (18), (23), (33a), (33b), (42) and (50) (see :class:`StandardAtmosphere`); NaN outside
    -5 km..86 km. A kernel (:mod:`flightsim_cli.core.jit`): the loops and :meth:`StandardAtmosphere.state` compile it.
    """
    temperature, pressure = standard_temperature_pressure(altitude_msl_m)
    return gas_state(temperature, pressure)


@kernel
def gas_density(temperature_k: float, pressure_pa: float) -> float:
    """Density rho = p / (R T) (kg/m^3) of air at ``temperature_k`` (K) and ``pressure_pa`` (Pa): eq. (42)."""
    return pressure_pa / (R_AIR_J_PER_KG_K * temperature_k)


@kernel
def gas_state(temperature_k: float, pressure_pa: float) -> tuple[float, float, float, float]:
    """Temperature (K), pressure (Pa), density rho = p / (R T) (eq. 42) and speed of sound sqrt(gamma R T) (eq. 50)."""
    return (
        temperature_k,
        pressure_pa,
        gas_density(temperature_k, pressure_pa),
        math.sqrt(GAMMA_AIR * R_AIR_J_PER_KG_K * temperature_k),
    )


@kernel
def deviated_state(altitude_msl_m: float, temperature_deviation_k: float) -> tuple[float, float, float, float]:
    """:func:`state_scalar` of a non-standard day, ISA + dT: the temperature dT (K) warmer at every altitude (m).

    The convention of aircraft performance: the altitude is the pressure altitude, the pressure the standard's
    there, the temperature T_std + dT, so the density p / (R T) and the speed of sound change (eqs. 42, 50).
    The true height of a pressure level in warm air (higher by about dT / T) is not modelled: flightsim's
    altitudes are the standard's. With dT = 0 it is :func:`state_scalar`, bit for bit.
    """
    temperature, pressure = standard_temperature_pressure(altitude_msl_m)
    return gas_state(temperature + temperature_deviation_k, pressure)


@kernel
def deviated_density(altitude_msl_m: float, temperature_deviation_k: float) -> float:
    """The density (kg/m^3) of :func:`deviated_state`, bit for bit, and nothing else: what the models' forces read.

    Four times in each RK4 step: without the speed of sound's square root and the standard day's density,
    which :func:`deviated_state` computes and the forces do not use.
    """
    temperature, pressure = standard_temperature_pressure(altitude_msl_m)
    return gas_density(temperature + temperature_deviation_k, pressure)


# --- air data: true, calibrated airspeed and Mach number ----------------------------------------------------

SEA_LEVEL_SPEED_OF_SOUND_MPS = math.sqrt(GAMMA_AIR * R_AIR_J_PER_KG_K * SEA_LEVEL_TEMPERATURE_K)  # 340.294 m/s
_PITOT_EXPONENT = GAMMA_AIR / (GAMMA_AIR - 1.0)  # 3.5 for air


@kernel
def impact_pressure_pa(mach: ArrayOrFloat, pressure_pa: ArrayOrFloat) -> ArrayOrFloat:
    """Impact pressure q_c = p [(1 + (gamma - 1)/2 M^2)^(gamma/(gamma - 1)) - 1] (Pa), subsonic flow.

    The isentropic (Saint-Venant) pitot relation: Anderson, *Introduction to Flight*, 8th ed., sec. 4.12,
    eq. (4.77). Valid below Mach 1 (above it a normal shock stands before the pitot tube); flightsim's
    aircraft fly subsonic.
    """
    return pressure_pa * ((1.0 + 0.5 * (GAMMA_AIR - 1.0) * mach * mach) ** _PITOT_EXPONENT - 1.0)


@kernel
def calibrated_airspeed_mps(
    true_airspeed_mps: ArrayOrFloat, pressure_pa: ArrayOrFloat, speed_of_sound_mps: ArrayOrFloat
) -> ArrayOrFloat:
    """Calibrated airspeed (m/s): the sea-level speed with the same impact pressure (Anderson, eq. 4.80).

    V_c = a0 sqrt(2/(gamma - 1) [(q_c/p0 + 1)^((gamma - 1)/gamma) - 1]), q_c from the true airspeed's Mach
    number at pressure p (:func:`impact_pressure_pa`); a0 and p0 are the standard's sea-level values.
    """
    qc = impact_pressure_pa(true_airspeed_mps / speed_of_sound_mps, pressure_pa)
    ratio = (qc / SEA_LEVEL_PRESSURE_PA + 1.0) ** (1.0 / _PITOT_EXPONENT) - 1.0
    return SEA_LEVEL_SPEED_OF_SOUND_MPS * (2.0 / (GAMMA_AIR - 1.0) * ratio) ** 0.5


def true_airspeed_from_calibrated_mps(
    calibrated_mps: ArrayOrFloat, pressure_pa: ArrayOrFloat, speed_of_sound_mps: ArrayOrFloat
) -> ArrayOrFloat:
    """True airspeed (m/s) of a calibrated airspeed at pressure p and speed of sound a.

    The inverse of :func:`calibrated_airspeed_mps`: the same relation solved for the Mach number (subsonic).
    """
    qc = impact_pressure_pa(calibrated_mps / SEA_LEVEL_SPEED_OF_SOUND_MPS, SEA_LEVEL_PRESSURE_PA)
    mach = (2.0 / (GAMMA_AIR - 1.0) * ((qc / pressure_pa + 1.0) ** (1.0 / _PITOT_EXPONENT) - 1.0)) ** 0.5
    return mach * speed_of_sound_mps
