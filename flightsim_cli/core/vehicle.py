"""What the models fly: the aircraft, the world it flies in, and its initial state (all SI)."""

from __future__ import annotations

from dataclasses import dataclass, field

from flightsim_cli.core.atmosphere import Atmosphere, ConstantAtmosphere

STANDARD_GRAVITY_MPS2 = 9.80665  # m/s^2, CGPM 1901 standard acceleration of gravity
SEA_LEVEL_DENSITY_KGPM3 = 1.225  # kg/m^3, ISA / US Standard Atmosphere 1976 at mean sea level


@dataclass(frozen=True)
class Aircraft:
    """The paper's "flyable object" (section 4.1): mass m, wing area S, fixed C_L and C_D, frontal area A."""

    name: str
    mass_kg: float
    wing_area_m2: float
    lift_coefficient: float
    drag_coefficient: float
    frontal_area_m2: float


@dataclass(frozen=True)
class World:
    """The paper's world inputs (section 4.1): gravity g and the air (here an :class:`Atmosphere`).

    ``ground_altitude_m`` is the elevation above mean sea level of the flat ground and of the world origin;
    the world frame's z is height above that ground, so the air's altitude is ``ground_altitude_m + z``.
    """

    gravity_mps2: float = STANDARD_GRAVITY_MPS2
    atmosphere: Atmosphere = field(default_factory=lambda: ConstantAtmosphere(SEA_LEVEL_DENSITY_KGPM3))
    ground_altitude_m: float = 0.0


@dataclass(frozen=True)
class InitialState:
    """Where the flight starts, in the world frame (ENU: x east, y north, z up, metres from the origin).

    The velocity is ``speed_mps`` along the horizontal heading plus ``vertical_speed_mps`` up; heading is
    clockwise from north. Pitch (nose up) and bank (right wing down) start the pitch and bank channels.
    """

    east_m: float = 0.0
    north_m: float = 0.0
    height_m: float = 1000.0
    speed_mps: float = 50.0
    vertical_speed_mps: float = 0.0
    heading_rad: float = 0.0
    pitch_rad: float = 0.0
    bank_rad: float = 0.0
