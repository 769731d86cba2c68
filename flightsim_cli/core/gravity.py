"""Gravity: the acceleration g (m/s^2) that pulls a body down, at an altitude above mean sea level.

A gravity model is any object with a ``gravity_mps2(altitude_msl_m)`` that works on floats and on numpy arrays
(altitude above mean sea level, m) and a ``name``, as an atmosphere is (:mod:`flightsim_cli.core.atmosphere`),
so a model never needs to know which one it flies with.

* :class:`ConstantGravity`: g independent of altitude, the paper's W = m g (eq. 3); by default the standard
  acceleration of gravity g_n = 9.80665 m/s^2 (3rd CGPM, 1901).
* :class:`NormalGravity`: WGS 84 normal gravity (NIMA TR8350.2, *Department of Defense World Geodetic System
  1984*, 3rd ed., 2000, ch. 4): Somigliana's closed formula on the ellipsoid at the geodetic latitude
  (eq. 4-1) and its decrease with the height above the ellipsoid (the second-order series, eq. 4-3), up to
  :data:`NORMAL_GRAVITY_TOP_M` (100 km above mean sea level) and NaN above it.

Normal gravity is the gravity of the level ellipsoid, which rotates with the Earth: the gravitation of its mass
*plus the centrifugal acceleration of Earth's rotation*. It is therefore the effective g a body at rest on the
Earth feels (a plumb line, a scale): about 0.35% below the gravitation alone at the equator, equal to it at
the poles, and the g that an aircraft's lift balances in level flight. It is what JSBSim's trimmed lift balances
too: JSBSim computes the gravitation (WGS 84 with J2) and integrates in the rotating Earth's frame, where the
centrifugal part appears; its effective g at 3000 ft on the equator is 9.77746 m/s^2 (32.08 ft/s^2,
``shared/docs/jsbsim-notes.md``), normal gravity there 9.77750 m/s^2 (``tests/test_gravity.py`` compares them).

Our world is flat and does not rotate, by choice: g acts along -z (the ellipsoid's normal at the origin), at the
origin's latitude wherever the aircraft flies (1 km north changes it by at most 8e-6 m/s^2), and there is no
Coriolis acceleration -2 Omega x v (up to 2 Omega V = 0.007 m/s^2 at 50 m/s, 0.034 m/s^2 at 230 m/s: 0.07%
and 0.34% of g). The centrifugal part is inside g. The altitude above mean sea level is taken as the height
above the ellipsoid: the geoid lies within about -107 m to +86 m of the ellipsoid, which changes g by at most
3.3e-4 m/s^2 (0.0034%); the log's map position makes the same choice for the ground.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Protocol, TypeVar

import numpy as np

from flightsim_cli.core.conversions import STANDARD_GRAVITY_MPS2
from flightsim_cli.core.jit import kernel

ArrayOrFloat = TypeVar("ArrayOrFloat", float, np.ndarray)


class Gravity(Protocol):
    """The acceleration of gravity g (m/s^2), down, at an altitude above mean sea level (m)."""

    name: str

    def gravity_mps2(self, altitude_msl_m: ArrayOrFloat) -> ArrayOrFloat:
        """The acceleration of gravity (m/s^2) at ``altitude_msl_m`` (m); floats and numpy arrays alike."""
        ...


@dataclass(frozen=True)
class ConstantGravity:
    """g independent of altitude: the paper's world (section 4.1 takes g as a given constant)."""

    g_mps2: float = STANDARD_GRAVITY_MPS2
    name: str = "constant"

    def gravity_mps2(self, altitude_msl_m: ArrayOrFloat) -> ArrayOrFloat:
        """``g_mps2`` (m/s^2) at every altitude; keeps the shape of an array argument."""
        return altitude_msl_m * 0.0 + self.g_mps2


STANDARD_GRAVITY = ConstantGravity(STANDARD_GRAVITY_MPS2)  # today's world: g_n at every altitude


@dataclass(frozen=True)
class LevelEllipsoid:
    """The constants of a level ellipsoid's normal gravity field (a geodetic reference system).

    ``semi_major_axis_m`` a and ``flattening`` f give the figure; ``equatorial_gravity_mps2`` gamma_e and
    ``polar_gravity_mps2`` gamma_p the normal gravity on it; ``m`` = omega^2 a^2 b / GM (1) the ratio of the
    centrifugal acceleration to gravitation at the equator, which enters the height formula (eq. 4-3).
    """

    name: str
    semi_major_axis_m: float
    flattening: float
    equatorial_gravity_mps2: float
    polar_gravity_mps2: float
    m: float

    @property
    def semi_minor_axis_m(self) -> float:
        """The semi-minor axis b = a (1 - f) (m), TR8350.2 table 3.3."""
        return self.semi_major_axis_m * (1.0 - self.flattening)

    @property
    def eccentricity_squared(self) -> float:
        """First eccentricity squared e^2 = f (2 - f) = (a^2 - b^2) / a^2 (1), TR8350.2 table 3.3."""
        return self.flattening * (2.0 - self.flattening)

    @property
    def somigliana_k(self) -> float:
        """Somigliana's constant k = b gamma_p / (a gamma_e) - 1 (1), TR8350.2 eq. (4-2)."""
        a, b = self.semi_major_axis_m, self.semi_minor_axis_m
        return b * self.polar_gravity_mps2 / (a * self.equatorial_gravity_mps2) - 1.0


WGS84 = LevelEllipsoid(
    name="wgs84",
    semi_major_axis_m=6378137.0,  # m, a: WGS 84 defining parameter (NIMA TR8350.2, 3rd ed., table 3.1)
    flattening=1.0 / 298.257223563,  # 1, f: defining parameter, 1/f = 298.257223563 (TR8350.2, table 3.1)
    equatorial_gravity_mps2=9.7803253359,  # m/s^2, gamma_e: normal gravity at the equator (TR8350.2, table 3.4)
    polar_gravity_mps2=9.8321849378,  # m/s^2, gamma_p: normal gravity at the poles (TR8350.2, table 3.4)
    m=0.00344978650684,  # 1, m = omega^2 a^2 b / GM (TR8350.2, table 3.4)
)


def surface_normal_gravity_mps2(latitude_rad: ArrayOrFloat, ellipsoid: LevelEllipsoid = WGS84) -> ArrayOrFloat:
    """Normal gravity on the ellipsoid (m/s^2) at geodetic latitude phi (rad): Somigliana's closed formula.

    gamma = gamma_e (1 + k sin^2 phi) / sqrt(1 - e^2 sin^2 phi), NIMA TR8350.2, 3rd ed., eq. (4-1), with
    k from eq. (4-2). Exact for the level ellipsoid at every latitude.
    """
    sin2 = np.sin(latitude_rad) ** 2
    return (
        ellipsoid.equatorial_gravity_mps2
        * (1.0 + ellipsoid.somigliana_k * sin2)
        / np.sqrt(1.0 - ellipsoid.eccentricity_squared * sin2)
    )


def height_coefficients_per_m(latitude_rad: float, ellipsoid: LevelEllipsoid = WGS84) -> tuple[float, float]:
    """c1 (1/m) and c2 (1/m^2) of gamma_h = gamma (1 - c1 h + c2 h^2), NIMA TR8350.2, 3rd ed., eq. (4-3).

    c1 = 2/a (1 + f + m - 2 f sin^2 phi), c2 = 3/a^2: the Taylor series of normal gravity in the height h above
    the ellipsoid, to second order. gamma c1 is the free-air gradient, about 3.086e-6 s^-2 (0.3086 mGal/m);
    the neglected third-order term is about 4 gamma (h/a)^3: 1e-5 m/s^2 at 40 km.
    """
    a, f = ellipsoid.semi_major_axis_m, ellipsoid.flattening
    sin2 = math.sin(latitude_rad) ** 2
    return 2.0 / a * (1.0 + f + ellipsoid.m - 2.0 * f * sin2), 3.0 / (a * a)


@dataclass(frozen=True)
class NormalGravity:
    """WGS 84 normal gravity at a fixed geodetic latitude (deg), falling with the altitude: ``world.gravity: wgs84``.

    The flat world's latitude is its origin's; the altitude above mean sea level stands for the height above
    the ellipsoid (see the module docstring for both choices, and for what normal gravity includes).
    """

    latitude_deg: float
    ellipsoid: LevelEllipsoid = WGS84
    name: str = "wgs84"

    @cached_property
    def _coefficients(self) -> tuple[float, float, float]:
        """Normal gravity gamma (m/s^2) on the ellipsoid at the latitude, and c1 (1/m), c2 (1/m^2) of eq. (4-3)."""
        latitude = math.radians(self.latitude_deg)
        c1, c2 = height_coefficients_per_m(latitude, self.ellipsoid)
        return float(surface_normal_gravity_mps2(latitude, self.ellipsoid)), c1, c2

    def gravity_mps2(self, altitude_msl_m: ArrayOrFloat) -> ArrayOrFloat:
        """Normal gravity (m/s^2) at ``altitude_msl_m`` (m): eq. (4-3) at the latitude; floats or arrays.

        NaN above :data:`NORMAL_GRAVITY_TOP_M` (:func:`bounded_normal_gravity_mps2`).
        """
        if isinstance(altitude_msl_m, np.ndarray):
            values = [self.gravity_mps2(float(h)) for h in altitude_msl_m.ravel()]
            return np.array(values, dtype=float).reshape(altitude_msl_m.shape)
        return bounded_normal_gravity_mps2(*self._coefficients, altitude_msl_m)

    @property
    def coefficients(self) -> tuple[float, float, float]:
        """The ellipsoid's gamma (m/s^2) at the latitude, c1 (1/m) and c2 (1/m^2), for :func:`normal_gravity_mps2`."""
        return self._coefficients


NORMAL_GRAVITY_TOP_M = 100_000.0  # m above mean sea level: the highest altitude flightsim uses the series (4-3) at


@kernel
def bounded_normal_gravity_mps2(gamma_mps2: float, c1_per_m: float, c2_per_m2: float, altitude_msl_m: float) -> float:
    """:func:`normal_gravity_mps2` (m/s^2) up to :data:`NORMAL_GRAVITY_TOP_M`, NaN above it (a float).

    The series is of second order in h / a: its neglected term, about 4 gamma (h/a)^3, is 1.5e-4 m/s^2 at
    100 km, the Karman line, where flightsim's aircraft end. It is not gravity far above that: at about a/3
    (2,100 km) it stops falling and grows again. Above the top a flight gets NaN, as the standard atmosphere
    gives above its own top: the flight stops as diverged, its message naming the top.
    """
    if altitude_msl_m > NORMAL_GRAVITY_TOP_M:
        return math.nan
    return normal_gravity_mps2(gamma_mps2, c1_per_m, c2_per_m2, altitude_msl_m)


@kernel
def normal_gravity_mps2(
    gamma_mps2: float, c1_per_m: float, c2_per_m2: float, altitude_msl_m: ArrayOrFloat
) -> ArrayOrFloat:
    """Normal gravity gamma_h = gamma (1 - c1 h + c2 h^2) (m/s^2) at height h (m), NIMA TR8350.2 eq. (4-3).

    ``gamma_mps2`` is the surface normal gravity at the latitude (eq. 4-1), ``c1_per_m`` and ``c2_per_m2`` the
    coefficients of :func:`height_coefficients_per_m`. Plain arithmetic: floats and arrays; a kernel
    (:mod:`flightsim_cli.core.jit`), so the compiled loops inline it.
    """
    return gamma_mps2 * (1.0 - c1_per_m * altitude_msl_m + c2_per_m2 * altitude_msl_m * altitude_msl_m)
