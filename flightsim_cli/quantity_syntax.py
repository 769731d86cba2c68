"""The grammar of quantity strings (``'95 kt'``, ``'2 kt / (1000 ft)'``), read before anything reaches pint.

A quantity string is a number and a unit expression::

    quantity := [sign] number [unit]
    unit     := ["/"] product                            "/deg" is 1/deg, as is "1/deg" ('5.7 1/rad')
    product  := power {("*" | "/" | "·" | nothing) power}   left to right; a space multiplies (not a number)
    power    := primary [("^" | "**") integer | superscript]
    primary  := name | number | "(" unit ")"
    number   := digits ["." [digits]] | "." digits, then [("e" | "E") [sign] digits]
    name     := an ASCII letter, "_", "µ", "Ω", "Å" or "°", then those or digits; or "%"
    integer  := [sign] digits, at most MAX_EXPONENT in size ("²", "³", "⁻¹" ... as superscripts)

The string is at most :data:`MAX_QUANTITY_CHARS` long and nests at most :data:`MAX_PARENTHESES` parentheses.
Nothing is evaluated but the products, quotients and small integer powers of the numbers written in the
unit expression (the 1000 of ``(1000 ft)``): no arithmetic of pint's parser ever sees user input, so
``'10**10**10 s'`` is refused at its first ``**`` instead of computed. The unit names are returned as
written, for pint to resolve (:mod:`flightsim_cli.units`). This module imports neither pint nor yaml.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

MAX_QUANTITY_CHARS = 64  # the longest quantity string read: '0.0023769 slug/ft**3' is 20; beyond is not a quantity
MAX_EXPONENT = 4  # the largest |n| of a unit power: ft^2, slug/ft**3 and m/s^2 need at most 3
MAX_PARENTHESES = 3  # nesting of parentheses: '2 kt / (1000 ft)' needs 1; powers of groups compound (4^3)

_SUPERSCRIPTS = str.maketrans("⁰¹²³⁴⁵⁶⁷⁸⁹⁻⁺", "0123456789-+")
_TOKEN = re.compile(
    r"""
    (?P<space>\s+)
    | (?P<number>(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?)
    | (?P<name>[A-Za-z_µμΩÅ°][A-Za-z0-9_µμΩÅ]*|%)
    | (?P<superscript>[⁻⁺]?[⁰¹²³⁴⁵⁶⁷⁸⁹]+)
    | (?P<op>\*\*|[*/^()·+-])
    """,
    re.VERBOSE,
)


class QuantitySyntaxError(ValueError):
    """A string that is not a quantity by :mod:`this grammar <flightsim_cli.quantity_syntax>`; ``str()`` says why."""


class MissingNumberError(QuantitySyntaxError):
    """A unit expression without its number (``'kt'``, ``'/s'``): ``names`` are the unit names it holds."""

    def __init__(self, names: tuple[str, ...]) -> None:
        super().__init__("no number before the unit")
        self.names = names


@dataclass(frozen=True)
class ParsedQuantity:
    """A quantity string taken apart: ``number`` times ``factor`` times the product of ``units``.

    ``number`` is the leading number with its sign; ``factor`` the product of the numbers inside the unit
    expression (1000 in ``'2 kt / (1000 ft)'``, as 1/1000); ``units`` each unit name with its total power, in
    the order written (a name that cancels, as in ``ft/ft``, keeps power 0 so that pint still checks it).
    """

    number: float
    factor: float
    units: tuple[tuple[str, int], ...]

    @property
    def has_unit(self) -> bool:
        """Whether a unit is written at all (``'64'`` has none, ``'64 deg'`` has one)."""
        return bool(self.units)


@dataclass(frozen=True)
class _Token:
    kind: str  # number, name, superscript, op, end
    text: str
    position: int  # 1-based character of the string, for messages


def parse_quantity_text(text: str) -> ParsedQuantity:
    """``text`` as a number and a unit expression; raises :class:`QuantitySyntaxError` saying what is wrong."""
    text = text.strip()
    if not text:
        raise QuantitySyntaxError("it is empty")
    if len(text) > MAX_QUANTITY_CHARS:
        raise QuantitySyntaxError(f"longer than {MAX_QUANTITY_CHARS} characters")
    return _Parser(_tokens(text)).quantity()


def number_and_unit(text: str) -> tuple[float, str] | None:
    """The number a quantity string starts with (its sign included) and the unit written after it (maybe '').

    None if ``text`` does not start as a quantity does. For messages that give a figure in the unit a value
    was written in (:mod:`flightsim_cli.yaml_source`).
    """
    text = text.strip()
    try:
        tokens = _tokens(text)
    except QuantitySyntaxError:
        return None
    signed = tokens[0].text in ("+", "-")
    number = tokens[1] if signed else tokens[0]
    if number.kind != "number":
        return None
    value = -float(number.text) if tokens[0].text == "-" else float(number.text)
    return value, text[number.position - 1 + len(number.text) :].strip()


def _tokens(text: str) -> list[_Token]:
    """The tokens of ``text``, spaces dropped; two numbers in a row are refused (no thousands separators)."""
    tokens: list[_Token] = []
    position = 0
    while position < len(text):
        match = _TOKEN.match(text, position)
        if match is None:
            raise QuantitySyntaxError(f"unexpected {text[position]!r} at character {position + 1}")
        kind = match.lastgroup or ""
        if kind == "number" and tokens and tokens[-1].kind == "number" and not _reciprocal(text, match):
            # '1 000 ft' is not 0 ft, '1..5' not 0.5
            raise QuantitySyntaxError(f"two numbers in a row at character {position + 1}: write one number")
        if kind != "space":
            tokens.append(_Token(kind, match.group(), position + 1))
        position = match.end()
    tokens.append(_Token("end", "", len(text) + 1))
    return tokens


def _reciprocal(text: str, number: re.Match[str]) -> bool:
    """Whether the number token ``number`` is the 1 of a reciprocal unit after the leading number: '5.7 1/rad'."""
    return (
        number.group() == "1"
        and text[number.start() - 1 : number.start()].isspace()
        and text[number.end() :][:1] == "/"
    )


class _Parser:
    """Recursive descent over the tokens, building the numbers' product and the units' powers as it goes."""

    def __init__(self, tokens: list[_Token]) -> None:
        self.tokens = tokens
        self.index = 0
        self.depth = 0

    @property
    def token(self) -> _Token:
        return self.tokens[self.index]

    def advance(self) -> _Token:
        token = self.token
        self.index += 1
        return token

    def fail(self, what: str = "") -> QuantitySyntaxError:
        token = self.token
        if token.kind == "end":
            return QuantitySyntaxError(what or "it ends too early")
        return QuantitySyntaxError(what or f"unexpected {token.text!r} at character {token.position}")

    def quantity(self) -> ParsedQuantity:
        sign = 1.0
        if self.token.text in ("+", "-"):
            sign = -1.0 if self.advance().text == "-" else 1.0
        if self.token.kind != "number":
            raise self._missing_number()
        number = sign * _number(self.advance().text)
        factor, powers = (1.0, {}) if self.token.kind == "end" else self.unit()
        if self.token.kind != "end":
            raise self.fail()
        return ParsedQuantity(number, factor, tuple(powers.items()))

    def _missing_number(self) -> QuantitySyntaxError:
        """Why a string without its leading number fails: a bare unit, or not a quantity at all."""
        start = self.index
        try:
            _, powers = self.unit()
        except QuantitySyntaxError:
            powers = {}
        if powers and self.token.kind == "end":
            return MissingNumberError(tuple(powers))
        self.index = start
        return self.fail("no number at the start")

    def unit(self) -> tuple[float, dict[str, int]]:
        """``["/"] product``: the numbers' product and the unit names' powers."""
        if self.token.text == "/":
            self.advance()
            factor, powers = self.product()
            return _power(factor, powers, -1)
        return self.product()

    def product(self) -> tuple[float, dict[str, int]]:
        factor, powers = self.power()
        while True:
            token = self.token
            if token.text in ("*", "·", "/"):
                self.advance()
                other_factor, other_powers = self.power()
                if token.text == "/":
                    other_factor, other_powers = _power(other_factor, other_powers, -1)
            elif token.kind == "number":  # '3000 ft 2' read as 6000 ft
                raise self.fail(
                    f"a number after a unit at character {token.position}: write one number, before the unit"
                )
            elif token.kind == "name" or token.text == "(":
                other_factor, other_powers = self.power()  # a space (or nothing) multiplies
            else:
                return factor, powers
            factor = _checked(factor * other_factor)
            for name, exponent in other_powers.items():
                powers[name] = powers.get(name, 0) + exponent

    def power(self) -> tuple[float, dict[str, int]]:
        factor, powers = self.primary()
        if self.token.text in ("^", "**"):
            self.advance()
            return _power(factor, powers, self.integer())
        if self.token.kind == "superscript":
            return _power(factor, powers, _exponent(self.advance().text.translate(_SUPERSCRIPTS)))
        return factor, powers

    def integer(self) -> int:
        sign = ""
        if self.token.text in ("+", "-"):
            sign = self.advance().text
        if self.token.kind != "number" or not self.token.text.isdigit():
            raise self.fail("a power must be a whole number, e.g. ft^2" if self.token.kind != "end" else "")
        return _exponent(sign + self.advance().text)

    def primary(self) -> tuple[float, dict[str, int]]:
        token = self.token
        if token.kind == "name":
            self.advance()
            return 1.0, {token.text: 1}
        if token.kind == "number":  # a number inside the unit: a factor of it, as 1000 in '2 kt / (1000 ft)'
            self.advance()
            return _checked(_number(token.text)), {}
        if token.text == "(":
            return self.group()
        raise self.fail()

    def group(self) -> tuple[float, dict[str, int]]:
        opening = self.advance()
        self.depth += 1
        if self.depth > MAX_PARENTHESES:
            raise QuantitySyntaxError(f"more than {MAX_PARENTHESES} parentheses inside each other")
        result = self.unit()
        if self.token.text != ")":
            raise self.fail(f"the '(' at character {opening.position} is not closed")
        self.advance()
        self.depth -= 1
        return result


def _number(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise QuantitySyntaxError(f"the number {text} is too large")
    return value


def _exponent(text: str) -> int:
    value = int(text)
    if abs(value) > MAX_EXPONENT:
        raise QuantitySyntaxError(f"the power {value} is beyond +-{MAX_EXPONENT}")
    return value


def _checked(value: float) -> float:
    if not math.isfinite(value) or value == 0.0:
        raise QuantitySyntaxError("its numbers multiply to zero or beyond the largest float")
    return value


def _power(factor: float, powers: dict[str, int], exponent: int) -> tuple[float, dict[str, int]]:
    """``(factor * units) ** exponent`` with a check that the numbers stay finite and non-zero."""
    try:
        raised = _checked(factor**exponent)
    except (OverflowError, ZeroDivisionError):
        raise QuantitySyntaxError("its numbers multiply to zero or beyond the largest float") from None
    return raised, {name: power * exponent for name, power in powers.items()}
