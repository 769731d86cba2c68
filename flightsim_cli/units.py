"""Physical quantities at the user's edge: numbers are SI, strings may carry aviation units.

``parse_quantity(95, "speed")`` is 95 m/s; ``parse_quantity("95 kt", "speed")`` is 48.87 m/s. Strings are
parsed by `pint <https://pint.readthedocs.io>`_ (loaded on first use: it costs a few tenths of a second),
so every unit pint knows works: ``kt``, ``ft``, ``lb``, ``lbf``, ``deg``, ``ft/min``, ``slug/ft**3``, ...
Inside flightsim everything is SI: m, s, kg, N, rad.
"""

from __future__ import annotations

import functools
import math
from typing import Any, Literal

Kind = Literal[
    "length",
    "speed",
    "mass",
    "force",
    "angle",
    "angular_rate",
    "time",
    "area",
    "density",
    "acceleration",
    "force_rate",
    "frequency",
    "dimensionless",
    "lift_slope",
    "shear",
]

# kind: (SI unit as pint spells it, how the README and messages name it, an example string)
SI_UNITS: dict[str, tuple[str, str, str]] = {
    "length": ("meter", "m", "3000 ft"),
    "speed": ("meter / second", "m/s", "95 kt"),
    "mass": ("kilogram", "kg", "2400 lb"),
    "force": ("newton", "N", "500 lbf"),
    "angle": ("radian", "rad", "10 deg"),
    "angular_rate": ("radian / second", "rad/s", "3 deg/s"),
    "time": ("second", "s", "2 min"),
    "area": ("meter ** 2", "m^2", "174 ft^2"),
    "density": ("kilogram / meter ** 3", "kg/m^3", "0.0023769 slug/ft^3"),
    "acceleration": ("meter / second ** 2", "m/s^2", "32.174 ft/s^2"),
    "force_rate": ("newton / second", "N/s", "100 lbf/s"),
    "frequency": ("hertz", "Hz", "20 Hz"),
    "dimensionless": ("dimensionless", "1", "0.4"),
    "lift_slope": ("1 / radian", "1/rad", "0.1 /deg"),  # dC_L/dalpha
    "shear": ("1 / second", "1/s", "2 kt / (1000 ft)"),  # wind change per metre of height, (m/s)/m
}


class UnitError(ValueError):
    """A value that is not a quantity of the expected kind; the message says what was expected."""


@functools.lru_cache(maxsize=1)
def _registry() -> Any:
    import pint  # noqa: PLC0415 - lazily: only files with unit strings pay for importing pint

    # pint caches its parsed unit definitions in the user's cache folder: 0.02 s instead of 0.15 s a start.
    return pint.UnitRegistry(autoconvert_offset_to_baseunit=True, cache_folder=":auto:")


def si_unit(kind: Kind) -> str:
    """The SI unit of ``kind`` as written in messages and the README (``"m/s"``)."""
    return SI_UNITS[kind][1]


def parse_quantity(value: object, kind: Kind) -> float:
    """``value`` in the SI unit of ``kind``: a number is taken as SI, a string is parsed with its unit.

    Raises :class:`UnitError` for a boolean, a non-number, an unparsable string, a unit of the wrong kind
    or a non-finite result.
    """
    if isinstance(value, bool) or not isinstance(value, int | float | str):
        raise UnitError(f"expected a number or a string with a unit, got {describe_value(value)}")
    result = _parse_string(value, kind) if isinstance(value, str) else float(value)
    if not math.isfinite(result):
        raise UnitError(f"{value!r} is not a finite number")
    return result


def _parse_string(text: str, kind: Kind) -> float:
    import pint  # noqa: PLC0415 - see _registry

    unit, name, example = SI_UNITS[kind]
    registry = _registry()
    try:
        quantity = registry.Quantity(text.strip())
    except (pint.errors.PintError, ValueError, AttributeError, TypeError, SyntaxError) as error:
        raise UnitError(f"cannot read {text!r} as a quantity ({_first_line(error)}); write e.g. '{example}'") from None
    if kind == "dimensionless" and quantity.dimensionless:
        return float(quantity.to(unit).magnitude)
    try:
        return float(quantity.to(unit).magnitude)
    except pint.errors.DimensionalityError:
        raise UnitError(
            f"{text!r} is not a {kind.replace('_', ' ')} (expected a unit convertible to {name}, e.g. '{example}')"
        ) from None


def _first_line(error: Exception) -> str:
    return str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__


def describe_value(value: object) -> str:
    """How a YAML value is named in messages: ``a boolean (true)``, ``the string 'x'``, ``a list``."""
    if isinstance(value, bool):
        return f"a boolean ({str(value).lower()})"
    if value is None:
        return "nothing (null)"
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, str):
        return f"the string {value!r}"
    return f"the number {value!r}"
