"""What the models fly: the aircraft, the world it flies in, and its initial state (all SI)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

from flightsim_cli.core.atmosphere import (
    BOTTOM_GEOMETRIC_M,
    TOP_GEOMETRIC_M,
    Atmosphere,
    ConstantAtmosphere,
    StandardAtmosphere,
    deviated_density,
)
from flightsim_cli.core.engine import ThrustTable
from flightsim_cli.core.gravity import (
    NORMAL_GRAVITY_TOP_M,
    STANDARD_GRAVITY,
    ConstantGravity,
    Gravity,
    NormalGravity,
    bounded_normal_gravity_mps2,
)
from flightsim_cli.core.jit import kernel
from flightsim_cli.core.wind import CALM, Wind

SEA_LEVEL_DENSITY_KGPM3 = 1.225  # kg/m^3, ISA / US Standard Atmosphere 1976 at mean sea level


@dataclass(frozen=True)
class LiftDragPolar:
    """Lift and drag coefficients against the angle of attack alpha (rad), referred to the wing area S.

    C_L(alpha) = clip(C_L0 + a alpha, C_L,min, C_L,max), the linear lift curve, and C_D = C_D0 + k C_L^2, the
    parabolic drag polar (Anderson, *Introduction to Flight*, ch. 5 "the lift curve" and ch. 6 "the drag
    polar", with k = 1 / (pi e AR)). ``lift_slope_per_rad`` is a = dC_L/dalpha; C_L0 = -a alpha_0 for the
    zero-lift angle alpha_0. Beyond the stall C_L holds at its limit (no post-stall break: see the README).
    With a = 0 and k = 0 it is the paper's fixed C_L and C_D (:meth:`fixed`).
    """

    lift_slope_per_rad: float
    lift_coefficient_at_zero_alpha: float
    max_lift_coefficient: float
    min_lift_coefficient: float
    zero_lift_drag_coefficient: float
    induced_drag_factor: float

    @staticmethod
    def from_zero_lift_angle(
        lift_slope_per_rad: float,
        zero_lift_angle_rad: float,
        max_lift_coefficient: float,
        zero_lift_drag_coefficient: float,
        induced_drag_factor: float,
        min_lift_coefficient: float | None = None,
    ) -> LiftDragPolar:
        """The polar of C_L = a (alpha - alpha_0); C_L,min defaults to -C_L,max."""
        return LiftDragPolar(
            lift_slope_per_rad=lift_slope_per_rad,
            lift_coefficient_at_zero_alpha=-lift_slope_per_rad * zero_lift_angle_rad,
            max_lift_coefficient=max_lift_coefficient,
            min_lift_coefficient=-max_lift_coefficient if min_lift_coefficient is None else min_lift_coefficient,
            zero_lift_drag_coefficient=zero_lift_drag_coefficient,
            induced_drag_factor=induced_drag_factor,
        )

    @staticmethod
    def fixed(lift_coefficient: float, drag_coefficient: float) -> LiftDragPolar:
        """The degenerate polar of the paper: C_L and C_D (both referred to S) whatever the angle of attack."""
        return LiftDragPolar(0.0, lift_coefficient, math.inf, -math.inf, drag_coefficient, 0.0)

    @property
    def zero_lift_angle_rad(self) -> float:
        """alpha_0 (rad), where C_L = 0 (NaN for a fixed C_L)."""
        return -self.lift_coefficient_at_zero_alpha / self.lift_slope_per_rad if self.lift_slope_per_rad else math.nan

    @property
    def stall_angle_rad(self) -> float:
        """The angle of attack (rad) at which C_L reaches C_L,max (NaN for a fixed C_L)."""
        if not self.lift_slope_per_rad:
            return math.nan
        return (self.max_lift_coefficient - self.lift_coefficient_at_zero_alpha) / self.lift_slope_per_rad

    def lift_coefficient(self, alpha_rad: float) -> float:
        """C_L at ``alpha_rad`` (rad), held at its limits beyond the stall."""
        return lift_coefficient_of(
            self.lift_coefficient_at_zero_alpha,
            self.lift_slope_per_rad,
            self.min_lift_coefficient,
            self.max_lift_coefficient,
            alpha_rad,
        )

    def drag_coefficient(self, lift_coefficient: float) -> float:
        """C_D = C_D0 + k C_L^2 at ``lift_coefficient``."""
        return drag_coefficient_of(self.zero_lift_drag_coefficient, self.induced_drag_factor, lift_coefficient)


@kernel
def lift_coefficient_of(
    at_zero_alpha: float, slope_per_rad: float, minimum: float, maximum: float, alpha_rad: float
) -> float:
    """The lift curve C_L = clip(C_L0 + a alpha, C_L,min, C_L,max) at ``alpha_rad`` (rad) (:class:`LiftDragPolar`)."""
    cl = at_zero_alpha + slope_per_rad * alpha_rad
    return maximum if cl > maximum else (minimum if cl < minimum else cl)


@kernel
def drag_coefficient_of(zero_lift: float, induced_factor: float, lift_coefficient: float) -> float:
    """The drag polar C_D = C_D0 + k C_L^2 (:class:`LiftDragPolar`)."""
    return zero_lift + induced_factor * lift_coefficient * lift_coefficient


@dataclass(frozen=True)
class Aircraft:
    """The paper's "flyable object" (section 4.1): mass m, wing area S, fixed C_L and C_D, frontal area A.

    ``polar`` is the lift and drag polar the point-mass model flies with (None: the aircraft has none, and
    only the paper's model, or the point-mass model with ``aerodynamics: fixed``, can fly it). ``engine`` is
    its thrust table (:mod:`flightsim_cli.core.engine`; None: thrust is set directly, never by a throttle).
    """

    name: str
    mass_kg: float
    wing_area_m2: float
    lift_coefficient: float
    drag_coefficient: float
    frontal_area_m2: float
    polar: LiftDragPolar | None = None
    engine: ThrustTable | None = None


@dataclass(frozen=True)
class World:
    """The paper's world inputs (section 4.1): gravity g and the air (an :class:`Atmosphere`), plus the wind.

    ``ground_altitude_m`` is the elevation above mean sea level of the flat ground and of the world origin;
    the world frame's z is height above that ground, so the altitude of the air and of gravity is
    ``ground_altitude_m + z``. ``gravity`` is a :class:`~flightsim_cli.core.gravity.Gravity`: standard gravity
    at every altitude by default. ``wind`` is the air's velocity over the ground
    (:class:`~flightsim_cli.core.wind.Wind`); calm by default.
    """

    gravity: Gravity = STANDARD_GRAVITY
    atmosphere: Atmosphere = field(default_factory=lambda: ConstantAtmosphere(SEA_LEVEL_DENSITY_KGPM3))
    ground_altitude_m: float = 0.0
    wind: Wind = CALM


@dataclass(frozen=True)
class InitialState:
    """Where the flight starts, in the world frame (ENU: x east, y north, z up, metres from the origin).

    The velocity *relative to the air* is ``speed_mps`` along the horizontal heading plus
    ``vertical_speed_mps`` up; the ground velocity adds the wind at the start (in calm air they are the same).
    Heading is clockwise from north. Pitch (nose up) and bank (right wing down) start the pitch and bank
    channels.
    """

    east_m: float = 0.0
    north_m: float = 0.0
    height_m: float = 1000.0
    speed_mps: float = 50.0
    vertical_speed_mps: float = 0.0
    heading_rad: float = 0.0
    pitch_rad: float = 0.0
    bank_rad: float = 0.0


ATMOSPHERE_CONSTANT, ATMOSPHERE_ISA = 0, 1  # AirConstants.atmosphere
GRAVITY_CONSTANT, GRAVITY_NORMAL = 0, 1  # AirConstants.gravity


class AirConstants(NamedTuple):
    """A :class:`World`'s air and gravity as numbers, for the kernels :func:`density_at` and :func:`gravity_at`."""

    atmosphere: int  # ATMOSPHERE_CONSTANT or ATMOSPHERE_ISA
    density_kgpm3: float  # the constant atmosphere's density (NaN for ISA)
    ground_altitude_m: float  # the ground's (and the origin's) altitude above mean sea level (m)
    gravity: int  # GRAVITY_CONSTANT or GRAVITY_NORMAL
    g_mps2: float  # the constant g, or normal gravity on the ellipsoid at the origin's latitude (m/s^2)
    c1_per_m: float  # normal gravity's height coefficients (0 for a constant g)
    c2_per_m2: float
    temperature_deviation_k: float  # the standard atmosphere's ISA + dT (K; 0 for a standard day or constant air)


class UnknownWorldError(TypeError):
    """An atmosphere or gravity the compiled equations do not know (they fly the ones of the core)."""


def air_constants(world: World) -> AirConstants:
    """The :class:`AirConstants` of ``world``: its atmosphere and gravity must be the core's own kinds."""
    atmosphere, gravity = world.atmosphere, world.gravity
    if isinstance(atmosphere, ConstantAtmosphere):
        air = (ATMOSPHERE_CONSTANT, float(atmosphere.density), 0.0)
    elif isinstance(atmosphere, StandardAtmosphere):
        air = (ATMOSPHERE_ISA, math.nan, float(atmosphere.temperature_deviation_k))
    else:
        raise UnknownWorldError(f"the flight equations know the constant and the 1976 atmosphere, not {atmosphere!r}")
    if isinstance(gravity, ConstantGravity):
        g = (GRAVITY_CONSTANT, float(gravity.g_mps2), 0.0, 0.0)
    elif isinstance(gravity, NormalGravity):
        g = (GRAVITY_NORMAL, *gravity.coefficients)
    else:
        raise UnknownWorldError(f"the flight equations know a constant and WGS 84 normal gravity, not {gravity!r}")
    return AirConstants(air[0], air[1], float(world.ground_altitude_m), *g, air[2])


def defined_altitudes(air: AirConstants, standard_air_data: bool = False) -> list[tuple[str, float, float]]:
    """The world's models that end at an altitude: each one's name and its lowest and highest altitude (m MSL).

    The standard atmosphere is defined from -5 km to 86 km, WGS 84 normal gravity's series up to 100 km
    (:data:`~flightsim_cli.core.gravity.NORMAL_GRAVITY_TOP_M`); beyond them the equations give NaN. With
    ``standard_air_data`` (holds of a calibrated airspeed or a Mach number, which read the standard atmosphere
    whatever the world's) the standard atmosphere ends the flight in a constant one too.
    """
    ranges = []
    if air.atmosphere == ATMOSPHERE_ISA:
        ranges.append(("the standard atmosphere", BOTTOM_GEOMETRIC_M, TOP_GEOMETRIC_M))
    elif standard_air_data:
        name = "the standard atmosphere, whose air data the holds read"
        ranges.append((name, BOTTOM_GEOMETRIC_M, TOP_GEOMETRIC_M))
    if air.gravity == GRAVITY_NORMAL:
        ranges.append(("WGS 84 normal gravity's series", -math.inf, NORMAL_GRAVITY_TOP_M))
    return ranges


@kernel
def density_at(air: AirConstants, height_m: float) -> float:
    """The air's density (kg/m^3) at ``height_m`` (m above the ground): the constant one, or the 1976 standard's."""
    if air.atmosphere == ATMOSPHERE_CONSTANT:
        return air.density_kgpm3
    return deviated_density(air.ground_altitude_m + height_m, air.temperature_deviation_k)


@kernel
def gravity_at(air: AirConstants, height_m: float) -> float:
    """The acceleration of gravity (m/s^2) at ``height_m`` (m above the ground): a constant, or normal gravity.

    Normal gravity is NaN above its top (:func:`~flightsim_cli.core.gravity.bounded_normal_gravity_mps2`).
    """
    if air.gravity == GRAVITY_CONSTANT:
        return air.g_mps2
    return bounded_normal_gravity_mps2(air.g_mps2, air.c1_per_m, air.c2_per_m2, air.ground_altitude_m + height_m)
