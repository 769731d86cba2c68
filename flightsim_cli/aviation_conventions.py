"""Aviation conventions at the scenario's edge: flight levels, winds "from", airspeeds by kind, headings.

Each turns what a pilot writes into the SI values the core flies, in one place:

* a **flight level** ``FL100`` is 100 x 100 ft of *pressure altitude*: the altitude at which the 1976 standard
  atmosphere's pressure is the air's, on the standard's geopotential scale (an altimeter set to 1013.25 hPa
  shows it). In the standard atmosphere that is the geometric altitude :func:`flight_level_altitude_m`
  gives (FL100: 3048 m' geopotential, 3049.46 m geometric, above mean sea level); flightsim takes it as that
  altitude in any of its atmospheres, which have the standard's pressure or none;
* a **wind from** a direction at a speed blows *towards* the opposite direction: ``{from: 270 deg, speed: 10
  m/s}`` is an east component of +10 m/s (:func:`wind_components_mps`);
* an **airspeed** may be true, calibrated or a Mach number (:func:`true_airspeed_mps`): calibrated airspeed and
  Mach go through the standard atmosphere at the altitude (Anderson, *Introduction to Flight*, sec. 4.12);
* a **heading** (or a wind's direction) is any angle, normalised to 0 <= psi < 360 deg
  (:func:`normalised_heading_rad`): -90 deg is 270 deg, 360 deg is 0 deg.
"""

from __future__ import annotations

import math
import re
from typing import TYPE_CHECKING, Literal

from flightsim_cli.core.atmosphere import (
    deviated_state,
    geometric_altitude_m,
    true_airspeed_from_calibrated_mps,
)
from flightsim_cli.core.conversions import FT_TO_M

if TYPE_CHECKING:  # the schema imports this module for its flight level's pattern: it reads no YAML
    from flightsim_cli.scenario_fields import FieldSpec
    from flightsim_cli.yaml_source import Section

AirspeedKind = Literal["true_airspeed", "calibrated_airspeed", "mach"]
FLIGHT_LEVEL_FT = 100.0  # ft of pressure altitude per flight level
FLIGHT_LEVEL_DIGITS = "[0-9]{1,3}"  # a flight level's number (ASCII digits: the schema's pattern uses the same)
_FLIGHT_LEVEL = re.compile(f"FL({FLIGHT_LEVEL_DIGITS})")


class FlightLevelError(ValueError):
    """A value that starts like a flight level (``FL``) and is not one."""


def is_flight_level(value: object) -> bool:
    """Whether ``value`` is written as a flight level (a string starting with ``FL``), well or badly."""
    return isinstance(value, str) and value.strip().startswith("FL")


def flight_level_altitude_m(text: str) -> float:
    """The geometric altitude (m above mean sea level) of the flight level ``text`` (``FL100``: 3049.46 m).

    Raises :class:`FlightLevelError` unless ``text`` is ``FL`` and one to three digits.
    """
    match = _FLIGHT_LEVEL.fullmatch(text.strip())
    if match is None:
        raise FlightLevelError(
            f"{text!r} is not a flight level: write FL and up to three digits, e.g. 'FL100' (10,000 ft of pressure "
            "altitude)"
        )
    pressure_altitude_m = int(match.group(1)) * FLIGHT_LEVEL_FT * FT_TO_M
    return float(geometric_altitude_m(pressure_altitude_m))


def wind_components_mps(from_rad: float, speed_mps: float) -> tuple[float, float]:
    """The (east, north) components (m/s) of a wind of ``speed_mps`` blowing from ``from_rad`` (clockwise from N)."""
    return -speed_mps * math.sin(from_rad), -speed_mps * math.cos(from_rad)


def true_airspeed_mps(
    kind: AirspeedKind, value: float, altitude_msl_m: float, temperature_deviation_k: float = 0.0
) -> float:
    """The true airspeed (m/s) of an airspeed of ``kind`` (m/s, or a Mach number) at ``altitude_msl_m`` (m).

    Calibrated airspeed and Mach are converted through the 1976 standard atmosphere there, ISA + dT
    (``temperature_deviation_k``, K: its pressure and speed of sound); a true airspeed is returned as it is.
    """
    if kind == "true_airspeed":
        return value
    _, pressure_pa, _, speed_of_sound_mps = deviated_state(altitude_msl_m, temperature_deviation_k)
    if kind == "mach":
        return value * speed_of_sound_mps
    return float(true_airspeed_from_calibrated_mps(value, pressure_pa, speed_of_sound_mps))


def normalised_heading_rad(angle_rad: float) -> float:
    """``angle_rad`` as a heading in [0, 2 pi) (rad); NaN stays NaN."""
    heading = angle_rad % (2.0 * math.pi)
    return 0.0 if heading == 2.0 * math.pi else heading


def read_height(section: Section, spec: FieldSpec, ground_altitude_m: float) -> float:
    """The field of ``spec`` in ``section`` as a height above the ground (m): a length, or a flight level.

    A length is read within the spec's bounds. A flight level (:func:`flight_level_altitude_m`) is above mean
    sea level: the ground's altitude (``world.origin.altitude``, m) is taken off, and the height must be above
    the ground. A problem is reported at the field, and NaN returned.
    """
    key = spec.key
    value = section.data.get(key)
    if not is_flight_level(value):
        return section.quantity(key, spec.kind, **spec.bounds)  # type: ignore[arg-type]
    try:
        height = flight_level_altitude_m(value) - ground_altitude_m
    except FlightLevelError as error:
        section.error(key, str(error))
        return math.nan
    if not height > 0.0:
        section.error(
            key, f"{value.strip()} is {height:.6g} m above the ground (world.origin.altitude): must be above it"
        )
        return math.nan
    return height
