"""Physical quantities at the user's edge: numbers are SI, strings may carry aviation units.

``parse_quantity(95, "speed")`` is 95 m/s; ``parse_quantity("95 kt", "speed")`` is 48.87 m/s. A string is
read first by flightsim's own grammar (:mod:`flightsim_cli.quantity_syntax`: a number, then a unit expression
of names, ``*``, ``/``, small integer powers and parentheses, at most 64 characters), so nothing a user writes
is ever evaluated by pint's parser; `pint <https://pint.readthedocs.io>`_ (loaded on first use: it costs a few
tenths of a second) then only resolves the unit names and converts their product, and each factor it gives (or
that the units are of another kind) is kept on disk (:mod:`flightsim_cli.unit_cache`), so a later process reading
the same units does not load pint at all. Every unit pint knows works:
``kt``, ``kts``, ``ft``, ``lb``, ``lbf``, ``deg``, ``ft/min``, ``slug/ft**3``, ``2 kt / (1000 ft)``, ...; and
the aviation spellings of :data:`AVIATION_UNITS` (``NM``, ``fpm``). ``nm`` is refused: a nanometre to pint, a
nautical mile to a pilot (:data:`AMBIGUOUS_UNITS`).
An angle must be an angle: pint takes the radian as dimensionless, flightsim does not (``'10 deg'`` is not a
lift coefficient, ``'20 Hz'`` not a roll rate). Inside flightsim everything is SI: m, s, kg, N, rad.
"""

from __future__ import annotations

import functools
import math
from typing import Any, Literal

from flightsim_cli import unit_cache
from flightsim_cli.quantity_syntax import MissingNumberError, QuantitySyntaxError, parse_quantity_text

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
    "temperature_difference",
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
    "temperature_difference": ("kelvin", "K", "15 K"),  # a difference: 15 K or 15 delta_degC, never 15 degC
}


# Aviation spellings pint does not know (it knows kt, kts, knot, nmi, ft, lbf, ...), as pint definitions.
AVIATION_UNITS = ("NM = nautical_mile", "fpm = foot / minute")
# Names refused though pint knows them, because a pilot means something else: name -> what to write instead.
AMBIGUOUS_UNITS = {
    "nm": "nm is a nanometre to pint and a nautical mile to pilots: write NM or nmi for nautical miles "
    "(nanometer for nanometres)",
}


class UnitError(ValueError):
    """A value that is not a quantity of the expected kind; the message says what was expected."""


@functools.lru_cache(maxsize=1)
def _registry() -> Any:
    import pint  # noqa: PLC0415 - lazily: only files with unit strings pay for importing pint

    # pint caches its parsed unit definitions in the user's cache folder: 0.02 s instead of 0.15 s a start.
    # Where that folder cannot be made (XDG_CACHE_HOME a file, a read-only home), pint parses them each time.
    # pint writes that cache in place, not atomically: a full disk, or two processes that start at once on an
    # empty cache, leave a truncated file, which pint then reads as a registry without most units ("'s' is not
    # defined") in every later process. A registry that lacks one of the units every scenario uses is such a
    # one: the definitions are parsed again, without the cache.
    try:
        registry = pint.UnitRegistry(autoconvert_offset_to_baseunit=True, cache_folder=":auto:")
    except Exception:  # an OSError, or what the truncated file gives (pickle's UnpicklingError, an EOFError)
        registry = None
    if registry is None or not _whole(registry):
        registry = pint.UnitRegistry(autoconvert_offset_to_baseunit=True, cache_folder=None)
    for definition in AVIATION_UNITS:
        registry.define(definition)
    return registry


REGISTRY_CHECK_UNITS = ("second", "metre", "kilogram", "newton", "kelvin", "radian", "degree", "foot", "knot")


def _whole(registry: Any) -> bool:
    """Whether pint's ``registry`` defines the units every scenario uses (a cache read back whole)."""
    try:
        for name in REGISTRY_CHECK_UNITS:
            registry.parse_units(name)
    except Exception:  # pint's UndefinedUnitError, or whatever a half-read registry raises
        return False
    return True


def si_unit(kind: Kind) -> str:
    """The SI unit of ``kind`` as written in messages and the README (``"m/s"``)."""
    return SI_UNITS[kind][1]


def parse_quantity(value: object, kind: Kind) -> float:
    """``value`` in the SI unit of ``kind``: a number is taken as SI, a string is parsed with its unit.

    Raises :class:`UnitError` for a boolean, a non-number, an unparsable string, a unit of the wrong kind
    or a non-finite result.
    """
    return _parse(value, kind, SI_UNITS[kind][0])


def has_unit(value: object) -> bool:
    """Whether ``value`` is a string with a unit (``'90 deg'``): not a number, nor a number written as text."""
    if not isinstance(value, str):
        return False
    try:
        return parse_quantity_text(value).has_unit
    except QuantitySyntaxError:
        return False


def dimension_kind(text: str) -> Kind | None:
    """The kind whose SI unit has the dimension of ``text``'s unit, by pint, if it fits no kind's conversion.

    So that a message can say what such a quantity is not: ``'-5 degC'`` has a temperature's dimension but an
    offset unit, which converts to no kind, and is read as a temperature difference (K) to say so. None for
    text without a unit pint knows, or of a dimension no kind has.
    """
    try:
        units = parse_quantity_text(text).units
    except QuantitySyntaxError:
        return None
    if not units or not all(_known_unit(name) for name, _ in units):
        return None
    registry = _registry()

    def dimension_of(name: str) -> Any:
        return registry.parse_units(name).dimensionality

    dimension = dimension_of("dimensionless")
    for name, power in units:
        dimension = dimension * dimension_of(name) ** power
    return next((kind for kind, (unit, _, _) in SI_UNITS.items() if dimension_of(unit) == dimension), None)


def parse_degrees(value: object) -> float:
    """An angle in degrees, as a ``_deg`` key takes it.

    A number (or a string without a unit) is degrees; a string with a unit is converted from any angle unit
    (``'64 deg'`` is 64, ``'1.117 rad'`` is 64.0). Raises :class:`UnitError` as :func:`parse_quantity` does
    (``'64 m'`` is not an angle).
    """
    return _parse(value, "angle", "degree")


def _parse(value: object, kind: Kind, unit: str) -> float:
    """``value`` in ``unit`` (a number is in it already), checked to be finite."""
    if isinstance(value, bool) or not isinstance(value, int | float | str):
        raise UnitError(f"expected a number or a string with a unit, got {describe_value(value)}")
    try:
        result = _parse_string(value, kind, unit) if isinstance(value, str) else float(value)
    except OverflowError:  # an integer beyond the largest float (YAML reads 1 followed by 400 zeros as an int)
        raise UnitError(f"{_shown(value)} is not a finite number") from None
    if not math.isfinite(result):
        raise UnitError(f"{_shown(value)} is not a finite number")
    return result


@functools.lru_cache(maxsize=65536)
def _parse_string(text: str, kind: Kind, unit: str) -> float:
    """``text`` by the grammar of :mod:`flightsim_cli.quantity_syntax`, its unit converted by pint to ``unit``.

    Kept for the next time the same text is read (a sweep reads its base scenario's every field again for
    each run); a text that is refused raises again each time.
    """
    example = SI_UNITS[kind][2]
    try:
        parsed = parse_quantity_text(text)
    except MissingNumberError as error:
        if all(_known_unit(name) for name in error.names):
            raise UnitError(
                f"a quantity needs a number: {_shown(text)} is only a unit; write e.g. '{example}'"
            ) from None
        raise UnitError(
            f"cannot read {_shown(text)} as a quantity: write a number and a unit, e.g. '{example}'"
        ) from None
    except QuantitySyntaxError as error:
        raise UnitError(
            f"cannot read {_shown(text)} as a quantity ({error}): write a number and a unit, e.g. '{example}'"
        ) from None
    if not parsed.has_unit:
        return parsed.number * parsed.factor  # a number written as a string: in ``unit`` already
    for name, _ in parsed.units:
        if name in AMBIGUOUS_UNITS:
            raise UnitError(f"{_shown(text)} is ambiguous: {AMBIGUOUS_UNITS[name]}")
    for name, _ in parsed.units:
        if not _known_unit(name):
            raise UnitError(
                f"cannot read {_shown(text)} as a quantity ({name!r} is not defined in the unit registry); "
                f"write e.g. '{example}'"
            )
    return parsed.number * parsed.factor * _conversion_factor(parsed.units, kind, unit, text)


@functools.lru_cache(maxsize=4096)
def _known_unit(name: str) -> bool:
    """Whether pint knows the unit ``name`` (one name, as the grammar let it through: no arithmetic).

    A name of a factor pint gave before (:mod:`flightsim_cli.unit_cache`) is known without asking pint again.
    """
    if name in unit_cache.known_names():
        return True
    try:
        _registry().parse_units(name)
    except Exception:  # pint's parser can fail in any way on a name it does not know (an AssertionError for '¼')
        return False
    return True


def _conversion_factor(units: tuple[tuple[str, int], ...], kind: Kind, unit: str, text: str) -> float:
    """The factor from ``units`` (names and powers) to ``unit``; :class:`UnitError` if they do not convert."""
    try:
        return _cached_factor(units, unit)
    except _WrongDimensionError:
        name, example = SI_UNITS[kind][1:]
        if kind == "dimensionless":
            raise UnitError(
                f"{_shown(text)} is not a plain number (expected no unit, or %, e.g. '{example}')"
            ) from None
        what = kind.replace("_", " ")
        article = "an" if what[0] in "aeiou" else "a"
        raise UnitError(
            f"{_shown(text)} is not {article} {what} (expected a unit convertible to {name}, e.g. '{example}')"
        ) from None


class _WrongDimensionError(Exception):
    """Units that do not convert to the asked unit."""


@functools.lru_cache(maxsize=4096)
def _cached_factor(units: tuple[tuple[str, int], ...], unit: str) -> float:
    """The factor from the product of ``units`` to ``unit``: pint's, kept by :mod:`flightsim_cli.unit_cache`.

    Raises :class:`_WrongDimensionError` as :func:`_pint_factor` does; that answer is kept too (as None).
    """
    key = (units, unit)
    stored = unit_cache.stored_factors()
    if key in stored:
        factor = stored[key]
        if factor is None:
            raise _WrongDimensionError
        return factor
    try:
        factor = _pint_factor(units, unit)
    except _WrongDimensionError:
        unit_cache.remember(key, None)  # flightsim's own message says so: kept, so that pint is not asked again
        raise
    unit_cache.remember(key, factor)
    return factor


def _pint_factor(units: tuple[tuple[str, int], ...], unit: str) -> float:
    """The factor from the product of ``units`` to ``unit``, by pint; raises :class:`_WrongDimensionError`.

    pint takes angles as dimensionless (1 rad = 1), so it would read '64 deg' as the number 1.117: an angle is
    also required to be an angle to the same power on both sides (deg/s for rad/s, not Hz; a plain number for
    C_L, not deg). A temperature difference is not a temperature: an offset unit (degC, degF), whose 2 degrees
    are not twice 1, is refused (write K or delta_degC).
    """
    import pint  # noqa: PLC0415 - see _registry

    registry = _registry()
    target = registry.parse_units(unit)
    try:
        product = registry.Quantity(1.0)
        for name, _ in units:  # an offset unit (degC: 2 degC is not twice 1 degC in kelvin) is no factor
            one, two = (float(registry.Quantity(n, name).to_base_units().magnitude) for n in (1.0, 2.0))
            if two != 2.0 * one:
                raise _WrongDimensionError
        for name, power in units:
            product = product * registry.Quantity(1.0, registry.parse_units(name)) ** power
        if _angle_power(product.units) != _angle_power(target):
            raise _WrongDimensionError
        return float(product.to(target).magnitude)
    except pint.errors.PintError:  # a wrong dimension, or arithmetic with an offset unit (degC^2)
        raise _WrongDimensionError from None


def _angle_power(unit: Any) -> float:
    """The power of the radian in ``unit``'s base units (1 for deg, -1 for 1/deg, 0 for Hz)."""
    return float(_registry().get_base_units(unit)[1]._units.get("radian", 0))  # pint has no public getter


def _shown(value: object) -> str:
    """``value`` as a message shows it: its repr, a long string cut to its first 32 characters."""
    if isinstance(value, str) and len(value) > 32:
        return repr(value[:32] + "...")
    text = repr(value)
    if len(text) <= 40:
        return text
    return f"{text[:32]}... ({len(text)} {'digits' if isinstance(value, int) else 'characters'})"


def describe_value(value: object) -> str:
    """How a YAML value is named in messages: ``a boolean (true)``, ``the string 'x'``, ``a list``."""
    named = {dict: "a mapping", list: "a list", type(None): "nothing (null)"}
    if isinstance(value, bool):
        return f"a boolean ({str(value).lower()})"
    if type(value) in named:
        return named[type(value)]
    if isinstance(value, str):
        return f"the string {_shown(value)}"
    if isinstance(value, int | float):
        return f"the number {_shown(value)}"
    return f"a YAML {type(value).__name__} ({_shown(value)})"  # a date, a set, bytes (!!binary)
