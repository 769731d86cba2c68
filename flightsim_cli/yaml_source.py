"""YAML input files with line numbers, and typed field reading that reports every error it finds.

Scenarios and validation cases are read the same way: :func:`load_document` parses the YAML (safe loader
only) and remembers the line of every field; :class:`Section` reads typed fields from one mapping and
collects problems as ``FILE:LINE: field.path: what is wrong``. The caller raises :class:`InputFileError` when
any were found, so a user sees all of them at once.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

import yaml

from flightsim_cli.units import Kind, UnitError, describe_value, parse_quantity, si_unit

FieldPath = tuple[str | int, ...]
T = TypeVar("T")


@dataclass(frozen=True)
class ConfigError:
    """One problem in an input file, with its line (1-based) and field path (``controls[2].thrust``)."""

    file: str
    line: int
    field: str
    message: str

    def __str__(self) -> str:
        where = f"{self.field}: " if self.field else ""
        return f"{self.file}:{self.line}: {where}{self.message}"


class InputFileError(Exception):
    """All the problems found in one input file; ``str()`` is one line per problem."""

    def __init__(self, errors: list[ConfigError]) -> None:
        super().__init__("\n".join(str(error) for error in errors))
        self.errors = errors


def format_path(path: FieldPath) -> str:
    """``("controls", 2, "thrust")`` as ``controls[2].thrust``."""
    text = ""
    for part in path:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else part)
    return text


@dataclass
class Document:
    """A parsed YAML file: its data as plain Python values and the line where each field is written."""

    path: Path
    text: str
    data: Any
    lines: dict[FieldPath, int] = field(default_factory=dict)
    errors: list[ConfigError] = field(default_factory=list)

    def line(self, path: FieldPath) -> int:
        """The line of ``path``, or of its nearest enclosing field that has one."""
        while path and path not in self.lines:
            path = path[:-1]
        return self.lines.get(path, 1)

    def error(self, path: FieldPath, message: str) -> None:
        """Record a problem at ``path``."""
        self.errors.append(ConfigError(str(self.path), self.line(path), format_path(path), message))

    def raise_if_errors(self) -> None:
        """Raise :class:`InputFileError` if any problem was recorded."""
        if self.errors:
            raise InputFileError(sorted(self.errors, key=lambda e: e.line))

    def root(self, what: str) -> Section:
        """The top-level mapping as a :class:`Section` (an error if the file is not a mapping)."""
        if not isinstance(self.data, dict):
            self.error((), f"a {what} file must be a YAML mapping of fields, not {describe_value(self.data)}")
            self.raise_if_errors()
        return Section(self, (), self.data)


def load_document(path: Path) -> Document:
    """Read and parse ``path``; an unreadable file or bad YAML raises :class:`InputFileError` with the line."""
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputFileError([ConfigError(str(path), 0, "", "no such file")]) from None
    except IsADirectoryError:
        raise InputFileError([ConfigError(str(path), 0, "", "is a directory, not a file")]) from None
    except (OSError, UnicodeDecodeError) as error:
        raise InputFileError([ConfigError(str(path), 0, "", f"cannot read: {error}")]) from None
    document = Document(path, text, None)
    try:
        loader = yaml.SafeLoader(text)
        try:
            node = loader.get_single_node()
            document.data = _construct(loader, node, (), document) if node is not None else None
        finally:
            loader.dispose()
    except yaml.MarkedYAMLError as error:
        mark = error.problem_mark or error.context_mark
        line = mark.line + 1 if mark is not None else 1
        problem = error.problem or error.context or "invalid YAML"
        raise InputFileError([ConfigError(str(path), line, "", f"invalid YAML: {problem}")]) from None
    except yaml.YAMLError as error:
        raise InputFileError([ConfigError(str(path), 1, "", f"invalid YAML: {error}")]) from None
    document.raise_if_errors()
    return document


def _construct(loader: yaml.SafeLoader, node: yaml.Node, path: FieldPath, document: Document) -> Any:
    """Plain Python values from a composed node, recording the line of every field and duplicate keys."""
    document.lines.setdefault(path, node.start_mark.line + 1)
    if isinstance(node, yaml.MappingNode):
        loader.flatten_mapping(node)
        mapping: dict[Any, Any] = {}
        for key_node, value_node in node.value:
            key = loader.construct_object(key_node, deep=True)
            if not isinstance(key, str):
                key = str(key)
            child = (*path, key)
            if key in mapping:
                document.lines[child] = key_node.start_mark.line + 1
                document.error(child, "duplicate key (it is already given above)")
                continue
            document.lines[child] = key_node.start_mark.line + 1
            mapping[key] = _construct(loader, value_node, child, document)
        return mapping
    if isinstance(node, yaml.SequenceNode):
        return [_construct(loader, item, (*path, i), document) for i, item in enumerate(node.value)]
    return loader.construct_object(node, deep=True)


MISSING: Any = object()  # marks a required field


class Section:
    """Typed reading of one YAML mapping; problems go to the document, reads return a safe placeholder."""

    def __init__(self, document: Document, path: FieldPath, data: dict[str, Any]) -> None:
        self.document = document
        self.path = path
        self.data = data

    def error(self, key: str | int | None, message: str) -> None:
        """Record a problem at this section's field ``key`` (or the section itself)."""
        self.document.error(self.path if key is None else (*self.path, key), message)

    def has(self, key: str) -> bool:
        """Whether ``key`` is given (and not null)."""
        return self.data.get(key) is not None

    def check_keys(self, allowed: Iterable[str]) -> None:
        """Report every key not in ``allowed``, with a "did you mean" suggestion when one is close."""
        allowed = list(allowed)
        for key in self.data:
            if key not in allowed:
                close = difflib.get_close_matches(key, allowed, n=1, cutoff=0.6)
                hint = f"; did you mean '{close[0]}'?" if close else f"; expected one of: {', '.join(allowed)}"
                self.error(key, f"unknown field{hint}")

    def _value(self, key: str, default: Any) -> Any:
        value = self.data.get(key)
        if value is None:
            if default is MISSING:
                self.error(key, "is required" if key not in self.data else "is required (it is empty here)")
            return MISSING
        return value

    def quantity(
        self,
        key: str,
        kind: Kind,
        default: float | None = MISSING,
        *,
        minimum: float | None = None,
        maximum: float | None = None,
        exclusive_minimum: float | None = None,
        shown_unit: str | None = None,
    ) -> float:
        """A number in the SI unit of ``kind`` (strings with units accepted), checked against the bounds.

        Returns NaN after reporting a problem, so that reading can go on and collect the rest.
        """
        value = self._value(key, default)
        if value is MISSING:
            return math.nan if default is MISSING or default is None else default
        try:
            number = parse_quantity(value, kind)
        except UnitError as error:
            self.error(key, str(error))
            return math.nan
        unit = shown_unit or si_unit(kind)
        unit = "" if unit == "1" else f" {unit}"  # a dimensionless number is shown bare
        shown = f"{value!r}" if isinstance(value, str) else f"{number:g}{unit}"
        if exclusive_minimum is not None and not number > exclusive_minimum:
            self.error(key, f"must be greater than {exclusive_minimum:g}{unit}, got {shown}")
        elif minimum is not None and number < minimum:
            self.error(key, f"must be at least {minimum:g}{unit}, got {shown}")
        elif maximum is not None and number > maximum:
            self.error(key, f"must be at most {maximum:g}{unit}, got {shown}")
        return number

    def string(self, key: str, default: str | None = MISSING, choices: Iterable[str] | None = None) -> str:
        """A string; with ``choices`` it must be one of them (with a suggestion when it is close)."""
        value = self._value(key, default)
        if value is MISSING:
            return "" if default is MISSING or default is None else default
        if not isinstance(value, str):
            self.error(key, f"must be a string, got {describe_value(value)}")
            return ""
        if choices is not None:
            options = list(choices)
            if value not in options:
                close = difflib.get_close_matches(value, options, n=1, cutoff=0.6)
                hint = f"; did you mean '{close[0]}'?" if close else ""
                self.error(key, f"must be one of {', '.join(options)}, got {value!r}{hint}")
        return value

    def integer(self, key: str, default: int | None = MISSING, *, minimum: int | None = None) -> int:
        """An integer (a YAML int, not a float or a boolean), at least ``minimum``."""
        value = self._value(key, default)
        if value is MISSING:
            return 0 if default is MISSING or default is None else default
        if isinstance(value, bool) or not isinstance(value, int):
            self.error(key, f"must be an integer, got {describe_value(value)}")
            return 0
        if minimum is not None and value < minimum:
            self.error(key, f"must be at least {minimum}, got {value}")
        return value

    def boolean(self, key: str, default: bool | None = MISSING) -> bool:
        """A YAML boolean (true/false)."""
        value = self._value(key, default)
        if value is MISSING:
            return False if default is MISSING or default is None else default
        if not isinstance(value, bool):
            self.error(key, f"must be true or false, got {describe_value(value)}")
            return False
        return value

    def section(self, key: str, *, required: bool = False) -> Section:
        """The mapping at ``key`` (an empty one if absent and not required)."""
        value = self.data.get(key)
        if value is None:
            if required:
                self.error(key, "is required")
            return Section(self.document, (*self.path, key), {})
        if not isinstance(value, dict):
            self.error(key, f"must be a mapping of fields, got {describe_value(value)}")
            return Section(self.document, (*self.path, key), {})
        return Section(self.document, (*self.path, key), value)

    def items(self, key: str) -> list[tuple[FieldPath, Any]]:
        """The entries of the list at ``key`` with their paths (empty if absent)."""
        value = self.data.get(key)
        if value is None:
            return []
        if not isinstance(value, list):
            self.error(key, f"must be a list, got {describe_value(value)}")
            return []
        return [((*self.path, key, i), item) for i, item in enumerate(value)]

    def child(self, path: FieldPath, value: Any, what: str) -> Section | None:
        """A list entry as a :class:`Section`; reports and returns None if it is not a mapping."""
        if not isinstance(value, dict):
            self.document.error(path, f"each {what} must be a mapping of fields, got {describe_value(value)}")
            return None
        return Section(self.document, path, value)

    def custom(self, key: str, parse: Callable[[Any], T], default: T) -> T:
        """Parse ``key`` with ``parse``; a ``ValueError`` it raises becomes this field's message."""
        value = self.data.get(key)
        if value is None:
            return default
        try:
            return parse(value)
        except ValueError as error:
            self.error(key, str(error))
            return default
