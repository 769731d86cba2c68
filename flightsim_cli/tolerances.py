"""Tolerances of log comparisons: per field of the log, an absolute and a relative one, in physical units.

A difference d = candidate - baseline of a field passes where ``|d| <= abs + rel * |baseline|`` (the rule of
``numpy.isclose``, with the baseline as the reference). Fields are named as the log names them
(``altitude_m``, ``pitch_deg``, ``roll_rate_degps``), and tolerances are in the log's units: angles in
degrees. ``time_s`` is the tolerance on times: the ends of the two logs' spans and the times of their events.

Default tolerances (:data:`DEFAULT_BY_QUANTITY`) are per quantity. They are far above the round-off of a
float64 simulation (a few 1e-12 of a value, grown over thousands of steps) and far below any change of
behaviour a user could see in a plot:

=============  =========================  ===========================================================
quantity       default                    why
=============  =========================  ===========================================================
time (s)       1e-3 s                     event times are interpolated within a step; 1 ms at a sink
                                          rate of 10 m/s is 1 cm of altitude, the position tolerance
length (m)     0.01 m + 1e-6 |baseline|   1 cm is nothing to a flight; 1e-6 lets round-off grow with
                                          distance (0.1 m after 100 km)
speed (m/s)    1e-3 m/s + 1e-6 |baseline| a speed that far off moves the aircraft 1 cm in 10 s (winds too)
angle (deg)    1e-3 deg                   0.001 deg of attitude is 1 cm across 600 m; no relative part,
                                          as the size of an angle (heading 359 or -1) means nothing
rate (deg/s)   1e-3 deg/s + 1e-6 |b|      as the angles, per second
force (N)      0.1 N + 1e-6 |baseline|    0.1 N on a light aircraft (~1000 kg) is 1e-4 m/s^2, the
                                          acceleration tolerance
accel (m/s^2)  1e-4 m/s^2 + 1e-6 |b|      1e-4 m/s^2 for 10 s is the speed tolerance
number (1)     1e-5 + 1e-6 |baseline|     the load factor L/W: 0.1 N of lift out of ~10 kN of weight;
                                          C_L and C_D: 0.1 N out of the ~10 kN dynamic-pressure force qS
density        1e-6 kg/m^3 + 1e-6 |b|     1 ppm of sea-level density
=============  =========================  ===========================================================

Tolerance files (YAML, read by :mod:`flightsim_cli.yaml_source`, so errors are ``FILE:LINE: field: ...``)::

    default:                 # every field not named below
      rel: 1e-5              # the relative tolerance of every field
      abs:                   # absolute tolerances per quantity, in any unit of that quantity
        length: 0.05 m
        angle: 0.01 deg
    altitude_m: 0.5 m        # a field: its absolute tolerance ...
    pitch_deg: {abs: 0.01 deg, rel: 0}   # ... or abs and/or rel; what is left out keeps its default
    time_s: 0.01 s           # span ends and event times

Numbers without a unit are in the field's unit as its name says (``pitch_deg: 0.01`` is 0.01 deg); strings
may carry any unit of the quantity (``"0.5 ft"``, ``"0.01 rad"``); ``rel`` is a fraction (``1e-5``,
``"0.1 %"``). The command line's ``--tolerance FIELD=ABS[,REL]`` (:func:`parse_tolerance_option`) overrides
the file, which overrides the defaults.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from flightsim_cli.core.conversions import RAD_TO_DEG
from flightsim_cli.limits import as_given
from flightsim_cli.mcap_log import LOGGED_COLUMNS
from flightsim_cli.units import Kind, UnitError, describe_value, parse_quantity
from flightsim_cli.yaml_source import Section, load_document

TIME_FIELD = "time_s"  # the tolerance on times: span ends and event times

# The unit of a field in the log -> its quantity (a units.py kind) and the factor from SI to the log's unit.
_QUANTITY_OF_UNIT: dict[str, tuple[Kind, float]] = {
    "s": ("time", 1.0),
    "m": ("length", 1.0),
    "m/s": ("speed", 1.0),
    "m/s^2": ("acceleration", 1.0),
    "deg": ("angle", RAD_TO_DEG),
    "deg/s": ("angular_rate", RAD_TO_DEG),
    "N": ("force", 1.0),
    "kg/m^3": ("density", 1.0),
    "1": ("dimensionless", 1.0),
}


@dataclass(frozen=True)
class Field:
    """A field of the log's state channel: ``name`` in the log, ``column`` in the trajectory, ``unit`` in the log.

    ``quantity`` is its units.py kind; ``per_si`` converts trajectory (SI) values to the log's unit;
    ``is_angle`` marks a direction (deg), compared the short way round.
    """

    name: str
    column: str
    unit: str
    quantity: Kind
    per_si: float
    description: str

    @property
    def is_angle(self) -> bool:
        """Whether differences of this field are taken modulo 360 deg."""
        return self.quantity == "angle"


def _field(column: str, logged_name: str, unit: str, description: str) -> Field:
    quantity, per_si = _QUANTITY_OF_UNIT[unit]
    return Field(logged_name, column, unit, quantity, per_si, description)


_ALL_FIELDS = tuple(_field(c.name, c.logged_name, c.unit, c.description) for c in LOGGED_COLUMNS)
TIME = next(f for f in _ALL_FIELDS if f.name == TIME_FIELD)
# The fields compared over time, in the log's order (time_s is the axis, not one of them).
FIELDS: tuple[Field, ...] = tuple(f for f in _ALL_FIELDS if f.name != TIME_FIELD)
FIELD_NAMES: tuple[str, ...] = (TIME_FIELD, *(f.name for f in FIELDS))  # every name a tolerance can be set for
_BY_NAME: dict[str, Field] = {f.name: f for f in _ALL_FIELDS}
QUANTITIES: tuple[Kind, ...] = tuple(dict.fromkeys(f.quantity for f in _ALL_FIELDS))


def field_named(name: str) -> Field:
    """The field ``name`` (as the log names it); ``ValueError`` with a suggestion for an unknown name."""
    try:
        return _BY_NAME[name]
    except KeyError:
        raise ValueError(f"unknown field {name!r}{_suggestion(name)}") from None


def _suggestion(name: str) -> str:
    close = difflib.get_close_matches(name, FIELD_NAMES, n=1, cutoff=0.6)
    return f"; did you mean {close[0]!r}?" if close else f"; the fields are {', '.join(FIELD_NAMES)}"


@dataclass(frozen=True)
class Tolerance:
    """How far a field may differ: ``abs_tol`` in the field's unit, ``rel_tol`` a fraction of ``|baseline|``."""

    abs_tol: float
    rel_tol: float = 0.0

    def allowed(self, baseline: np.ndarray) -> np.ndarray:
        """The largest passing ``|candidate - baseline|`` at each baseline value: ``abs + rel * |baseline|``.

        Infinite where that overflows (``rel`` 1e308 of a baseline of 10): every difference passes there.
        """
        with np.errstate(over="ignore"):
            return self.abs_tol + self.rel_tol * np.abs(baseline)

    def describe(self, unit: str) -> str:
        """``0.01 m + 1e-06·|baseline|``, or ``0.001 deg`` without a relative part."""
        absolute, relative = as_given(self.abs_tol, 6), as_given(self.rel_tol, 6)  # as given: 9.999999999999, not 10
        text = f"{absolute} {unit}" if unit != "1" else absolute
        return text + (f" + {relative}·|baseline|" if self.rel_tol else "")


# Per quantity, in the log's units (angles in degrees): see the module docstring for the reasons.
DEFAULT_BY_QUANTITY: dict[Kind, Tolerance] = {
    "time": Tolerance(1e-3),  # s
    "length": Tolerance(0.01, 1e-6),  # m
    "speed": Tolerance(1e-3, 1e-6),  # m/s
    "acceleration": Tolerance(1e-4, 1e-6),  # m/s^2
    "angle": Tolerance(1e-3),  # deg
    "angular_rate": Tolerance(1e-3, 1e-6),  # deg/s
    "force": Tolerance(0.1, 1e-6),  # N
    "density": Tolerance(1e-6, 1e-6),  # kg/m^3
    "dimensionless": Tolerance(1e-5, 1e-6),  # load factor
}


@dataclass(frozen=True)
class ToleranceChange:
    """A change to one field's tolerance; a part that is None keeps the tolerance it changes."""

    abs_tol: float | None = None
    rel_tol: float | None = None

    def applied_to(self, tolerance: Tolerance) -> Tolerance:
        """``tolerance`` with this change's parts replacing its own."""
        return Tolerance(
            tolerance.abs_tol if self.abs_tol is None else self.abs_tol,
            tolerance.rel_tol if self.rel_tol is None else self.rel_tol,
        )


@dataclass(frozen=True)
class Tolerances:
    """The tolerance of every field in :data:`FIELD_NAMES`; ``tolerances["altitude_m"]``."""

    by_field: Mapping[str, Tolerance] = field(
        default_factory=lambda: {name: DEFAULT_BY_QUANTITY[_BY_NAME[name].quantity] for name in FIELD_NAMES}
    )

    def __getitem__(self, name: str) -> Tolerance:
        return self.by_field[name]

    def changed(self, changes: Mapping[str, ToleranceChange]) -> Tolerances:
        """These tolerances with ``changes`` (field name -> change) applied."""
        by_field = dict(self.by_field)
        for name, change in changes.items():
            field_named(name)
            by_field[name] = change.applied_to(by_field[name])
        return Tolerances(by_field)

    def with_quantity_defaults(self, changes: Mapping[Kind, ToleranceChange]) -> Tolerances:
        """These tolerances with ``changes`` applied to every field of each quantity named."""
        return self.changed({n: changes[_BY_NAME[n].quantity] for n in FIELD_NAMES if _BY_NAME[n].quantity in changes})


DEFAULT_TOLERANCES = Tolerances()


# --- values with units ---


def parse_absolute(value: object, target: Field) -> float:
    """An absolute tolerance of ``target`` in its log unit (deg for angles), not negative.

    A number, or a string that is just a number, is in that unit already; a string with a unit is converted
    (``"0.5 ft"`` for a length, ``"0.01 rad"`` for an angle).

    Raises ``ValueError`` (a :class:`~flightsim_cli.units.UnitError`) for anything else or a negative value.
    """
    if isinstance(value, str) and _is_number(value):
        number = float(value)
    elif isinstance(value, str):
        number = parse_quantity(value, target.quantity) * target.per_si
    elif isinstance(value, bool) or not isinstance(value, int | float):
        raise UnitError(f"expected a number or a string with a unit, got {describe_value(value)}")
    else:
        try:
            number = float(value)
        except OverflowError:  # a whole number beyond the largest float (YAML reads 1 and 400 zeros as an int)
            raise UnitError(f"{str(value)[:20]}... is not a finite number") from None
    return non_negative_tolerance(number, value, f" {target.unit}" if target.unit != "1" else "")


def parse_relative(value: object) -> float:
    """A relative tolerance: a fraction (``1e-5``) or a percentage (``"5%"``, ``"0.1 %"``), finite, not negative.

    The one reading of a relative tolerance: compare's files and ``--tolerance``, and validation case files.
    A number written before ``%`` is read as a number, so that ``"nan%"`` is refused as ``nan`` is; any other
    string with a ``%`` is refused (``'5 %%' is not a relative tolerance``), not read as percent squared.
    """
    if isinstance(value, str) and _is_number(value):
        return non_negative_tolerance(float(value), value, "")
    percentage = _percentage(value)
    if percentage is not None:
        return non_negative_tolerance(percentage, value, "%") / 100.0
    if isinstance(value, str) and "%" in value:  # '5 %%' would be read as percent squared, a band 100x tighter
        raise UnitError(f"{value!r} is not a relative tolerance: write e.g. '5%'")
    return non_negative_tolerance(parse_quantity(value, "dimensionless"), value, "")


def _percentage(value: object) -> float | None:
    """The number of a string that is a number and ``%`` (``"5%"``, ``"0.1 %"``, ``"nan%"``); None otherwise."""
    if not isinstance(value, str) or not value.strip().endswith("%"):
        return None
    number = value.strip()[:-1]
    return float(number) if _is_number(number) else None


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def non_negative_tolerance(number: float, given: object, unit: str) -> float:
    """``number``, read from ``given`` as written (``unit`` its unit as shown), if it is finite and not negative.

    Raises :class:`~flightsim_cli.units.UnitError`: ``nan is not a finite number``, ``'1e400%' is not a finite
    number``, ``a tolerance must not be negative, got -1 m`` (``got '-1%'``). Every tolerance flightsim reads
    passes here (compare's, and validation case files').
    """
    if not math.isfinite(number):
        raise UnitError(f"{_named(given, number)!r} is not a finite number")
    if number < 0.0:
        shown = repr(given) if isinstance(given, str) and not _is_number(given) else f"{number:g}{unit}"
        raise UnitError(f"a tolerance must not be negative, got {shown}")
    return number + 0.0  # -0 is 0: it was shown as '-0' in the table, the messages and the JSON


def _named(given: object, number: float) -> object:
    """What a message names a tolerance that is not finite by, read from ``given`` as ``number``.

    ``given`` where it was written with digits that overflow a float (``'1e400%'``, ``'1e400'``), else the
    number (``'nan%'`` is nan, ``'inf %'`` inf, as plain ones are).
    """
    overflowed = isinstance(given, str) and math.isinf(number) and any(c.isdigit() for c in given)
    return given if overflowed else number


# --- the command line ---


def parse_tolerance_option(text: str) -> tuple[str, ToleranceChange]:
    """``FIELD=ABS[,REL]`` from ``--tolerance``: the field and its change (an empty ABS keeps the default).

    ``altitude_m=0.5`` (m), ``"pitch_deg=0.01 deg"``, ``altitude_m=0.5,1e-4``, ``speed_mps=,1e-3``.
    Raises ``ValueError`` with a message that quotes ``text``.
    """
    name, equals, values = text.partition("=")
    name = name.strip()
    if not equals or not name or not values.strip():
        raise ValueError(f"--tolerance {text!r}: write FIELD=ABS[,REL], e.g. altitude_m=0.5 or 'pitch_deg=0.01 deg'")
    parts = values.split(",")
    if len(parts) > 2:
        raise ValueError(f"--tolerance {text!r}: at most two values, ABS and REL, separated by one comma")
    try:
        target = field_named(name)
        absolute = parse_absolute(parts[0], target) if parts[0].strip() else None
        relative = parse_relative(parts[1]) if len(parts) == 2 and parts[1].strip() else None
    except ValueError as error:
        raise ValueError(f"--tolerance {text!r}: {error}") from None
    return name, ToleranceChange(absolute, relative)


# --- tolerance files ---

_CHANGE_KEYS = ("abs", "rel")


def load_tolerances(path: Path, base: Tolerances = DEFAULT_TOLERANCES) -> Tolerances:
    """``base`` changed by the tolerance file ``path`` (see the module docstring for its format).

    Raises :class:`~flightsim_cli.yaml_source.InputFileError` listing every problem as
    ``FILE:LINE: field: message``.
    """
    document = load_document(path)
    root = document.root("tolerance")
    root.check_keys(("default", *FIELD_NAMES))
    quantity_changes = _read_default(root.section("default"))
    field_changes = {name: _read_field(root, name) for name in FIELD_NAMES if root.has(name)}
    document.raise_if_errors()
    return base.with_quantity_defaults(quantity_changes).changed(field_changes)


def _read_default(section: Section) -> dict[Kind, ToleranceChange]:
    """``default:``: ``rel`` for every field, ``abs`` as a mapping quantity -> absolute tolerance."""
    section.check_keys(_CHANGE_KEYS)
    relative = section.custom("rel", parse_relative, None)
    absolute: dict[Kind, float] = {}
    value = section.data.get("abs")
    if value is not None and not isinstance(value, dict):
        section.error(
            "abs",
            f"must be a mapping of quantity to tolerance (fields differ in unit), e.g. 'length: 0.1 m', "
            f"got {describe_value(value)}; the quantities are {', '.join(QUANTITIES)}",
        )
    elif value is not None:
        by_quantity = section.section("abs")
        by_quantity.check_keys(QUANTITIES)
        for quantity in QUANTITIES:
            example = next(f for f in _ALL_FIELDS if f.quantity == quantity)
            number = by_quantity.custom(quantity, lambda v, f=example: parse_absolute(v, f), None)
            if number is not None:
                absolute[quantity] = number
    return {q: ToleranceChange(absolute.get(q), relative) for q in QUANTITIES if q in absolute or relative is not None}


def _read_field(root: Section, name: str) -> ToleranceChange:
    """A field's entry: ``abs`` alone as a value, or a mapping of ``abs`` and/or ``rel``."""
    target = _BY_NAME[name]
    value: Any = root.data[name]
    if not isinstance(value, dict):
        return ToleranceChange(root.custom(name, lambda v: parse_absolute(v, target), None))
    section = root.section(name)
    section.check_keys(_CHANGE_KEYS)
    if not any(section.has(key) for key in _CHANGE_KEYS):
        section.error(None, "give abs, rel or both")
    return ToleranceChange(
        section.custom("abs", lambda v: parse_absolute(v, target), None),
        section.custom("rel", parse_relative, None),
    )
