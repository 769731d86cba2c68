"""Sweep files: a base scenario and the fields to vary, expanded into one scenario per run.

A sweep file (``flightsim sweep SWEEP.yaml``) names a base scenario and, under ``vary``, fields of it by
their dotted paths (``aircraft.mass``, ``controls.script[2].at``) with what each takes:

* a list: a grid axis; the axes form a Cartesian product, the first written varying slowest;
* ``{uniform: [low, high]}``, ``{normal: {mean: m, sd: s}}``, ``{choice: [a, b, ...]}`` or
  ``{integers: [low, high]}`` (both ends included): a distribution, drawn ``samples`` times per grid point.

Values take units as the scenario's fields do. A draw is made on the SI scale (degrees for a ``_deg`` key)
and put into the scenario as that SI number; a grid value or a choice goes in as written. Every draw comes
from one generator (numpy's PCG64 seeded with ``seed``), each distribution's draws for all runs at once in
the order the file writes them: run ``k`` gets the same values whatever the chunking or the worker count.

Run ``k`` is grid point ``k // samples``, its draw ``k % samples``. Every run's scenario is validated as a
scenario file is (:func:`~flightsim_cli.scenario.scenario_from_document`) before anything flies; a problem
is reported at the line of the sweep file's ``vary`` entry to blame, with the run and its values.
"""

from __future__ import annotations

import itertools
import math
import re
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from flightsim_cli.file_names import name_problem, path_problem, same_file, shown_name
from flightsim_cli.limits import OPTION_NAMES, too_many
from flightsim_cli.quantity_syntax import QuantitySyntaxError, parse_quantity_text
from flightsim_cli.scenario_fields import field_spec
from flightsim_cli.summary import RunSummary
from flightsim_cli.units import (
    SI_UNITS,
    UnitError,
    describe_value,
    dimension_kind,
    has_unit,
    parse_degrees,
    parse_quantity,
    si_unit,
)
from flightsim_cli.yaml_source import ConfigError, Document, FieldPath, InputFileError, Section, load_document

DISTRIBUTIONS = ("uniform", "normal", "choice", "integers")  # in the order the messages list them
INT64_MIN, INT64_MAX = -(2**63), 2**63 - 1  # what integers draws (numpy's generator, in int64)
SWEEP_KEYS = ("name", "description", "scenario", "samples", "seed", "vary")
NORMAL_REACH_SD = 10.0  # sd: how far from its mean a normal's draws must stay finite (beyond: 1.5e-23 of them)
MAX_GRID_VALUES = 100_000  # values of one grid axis or choice: beyond any sweep's need, bounds what is read
_PATH = re.compile(r"(?:^|\.)([A-Za-z_][A-Za-z0-9_]*)|\[([0-9]+)\]")  # ASCII digits: not [１]

Value = float | int | str | bool


@dataclass(frozen=True)
class Variation:
    """One ``vary`` entry: the scenario field ``path`` (written ``written``, at ``line`` of the sweep file).

    A grid axis has ``values``; a distribution has ``distribution`` and its ``parameters`` (SI numbers, or
    the items of a choice as written).
    """

    written: str
    path: FieldPath
    line: int
    values: tuple[Any, ...] = ()
    distribution: str = ""
    parameters: tuple[Any, ...] = ()
    unit: str = ""  # the SI unit of the table's column ("m/s"; "deg" for a _deg key; "" for a bare number)

    @property
    def shown_unit(self) -> str:
        """The unit of the table's column as its label shows it: the scenario field's own SI unit.

        The values' (:attr:`unit`) for a field the scenario reference does not declare as a quantity. Not the
        unit that the values' dimension fits first: a shear's 1/s is a frequency's dimension, and was labelled Hz.
        A bare number is in the field's SI unit too; a dimensionless field has none.
        """
        spec = field_spec(self.path)
        if spec is None or not spec.is_quantity:
            return self.unit
        return "" if spec.kind == "dimensionless" else si_unit(spec.kind)  # type: ignore[arg-type]

    @property
    def is_axis(self) -> bool:
        """Whether this is a grid axis (else a distribution)."""
        return not self.distribution

    def put_in(self, value: Any) -> Any:
        """``value`` as the run's scenario gets it: a draw of a quantity as text in its SI unit (``'851.2 kg'``).

        So the loader checks it is a quantity of the field's own kind, as it checks a grid's values: a speed
        drawn in kg is refused, not flown as m/s. It reads back as the same float (the factor is 1). Anything
        else (a grid's value or a choice as written, a number, degrees, an integer) goes in as it is.
        """
        if self.distribution not in ("uniform", "normal") or self.unit in ("", "deg", "1"):
            return value
        unit = self.unit[1:] if self.unit.startswith("1/") else self.unit  # '/rad': the grammar's 1/rad
        return f"{value!r} {unit}"


@dataclass(frozen=True)
class SweepPlan:
    """A sweep file read and checked: the base scenario's document and what varies in it."""

    path: Path
    name: str
    description: str
    base: Document
    samples: int
    seed: int
    variations: tuple[Variation, ...]
    vary_line: int = 1  # the line of ``vary:`` in the sweep file, where a run's problem of no one entry is put

    @property
    def axes(self) -> tuple[Variation, ...]:
        """The grid axes, in the order written."""
        return tuple(v for v in self.variations if v.is_axis)

    @property
    def draws(self) -> tuple[Variation, ...]:
        """The distributions, in the order written."""
        return tuple(v for v in self.variations if not v.is_axis)

    @property
    def draws_per_point(self) -> int:
        """Runs per grid point: ``samples`` if anything is drawn, else 1."""
        return self.samples if self.draws else 1

    @property
    def model_entry(self) -> str:
        """The ``vary`` entry that sets the runs' model (``model.name``, as written), or ``""``.

        (``model`` itself cannot be varied: its column would be named as the table's figure ``model`` is.)
        """
        return next((v.written for v in self.variations if v.path == ("model", "name")), "")

    @property
    def run_count(self) -> int:
        """How many runs the sweep has."""
        return math.prod(len(axis.values) for axis in self.axes) * self.draws_per_point


@dataclass(frozen=True)
class SweepRuns:
    """The value of every variation in every run: ``inserted[k][i]`` goes into the scenario of run ``k``.

    ``columns[i]`` holds variation ``i``'s SI value of every run (a number; the text where it is none).
    """

    plan: SweepPlan
    inserted: tuple[tuple[Any, ...], ...]
    columns: tuple[tuple[Value, ...], ...]

    def document(self, run: int) -> Document:
        """The base scenario's document with run ``run``'s values put in (the base is not changed)."""
        data = self.plan.base.data
        for variation, value in zip(self.plan.variations, self.inserted[run], strict=True):
            data = _with_value(data, variation.path, variation.put_in(value))
        base = self.plan.base
        return Document(base.path, base.text, data, base.lines)

    def describe(self, run: int) -> str:
        """``aircraft.mass = 851.2 kg, ...``: what run ``run`` sets, for messages."""
        pairs = zip(self.plan.variations, self.inserted[run], strict=True)
        return ", ".join(f"{v.written} = {_shown(value)}" for v, value in pairs)


def parse_field_path(text: str) -> FieldPath | None:
    """``controls.script[2].at`` as ``("controls", "script", 2, "at")``; None if it is not such a path."""
    if text.startswith("."):
        return None
    parts: list[str | int] = []
    position = 0
    for match in _PATH.finditer(text):
        if match.start() != position:
            return None
        parts.append(match.group(1) if match.group(1) else int(match.group(2)))
        position = match.end()
    if position != len(text) or not parts or not isinstance(parts[0], str):
        return None
    return tuple(parts)


def load_sweep(path: Path, max_runs: float = math.inf) -> SweepPlan:
    """Read and check the sweep file ``path`` and its base scenario's YAML; raises :class:`InputFileError`.

    A sweep of more than ``max_runs`` runs is refused at its ``samples`` (or its ``vary``, for a grid).
    """
    document = load_document(path)
    root = document.root("sweep")
    root.check_keys(SWEEP_KEYS)
    name = root.string("name") if root.has("name") else path.stem
    if (problem := name_problem(name)) is not None:  # the file's own name too: it names the outputs
        where = "name" if root.has("name") else None
        named = "" if root.has("name") else " (the sweep file's name, as no name: is given)"
        root.error(where, f"{shown_name(name)}{named} {problem}")
    description = root.string("description") if root.has("description") else ""
    samples = _count(root, "samples", 1) if root.has("samples") else 0
    seed = _count(root, "seed", 0) if root.has("seed") else 0
    base = _base_document(root, path)
    variations = _read_variations(root, base) if base is not None else []
    entries = root.data.get("vary")
    whole = isinstance(entries, dict) and len(variations) == len(entries)  # else an entry's error says enough
    if whole and all(v.is_axis for v in variations) and root.has("samples"):
        root.error("samples", "nothing under vary is drawn from a distribution: samples has nothing to count")
    if any(not v.is_axis for v in variations) and not root.has("samples"):
        root.error("vary", "a distribution is given: say how many draws per grid point with samples: N")
    document.raise_if_errors()
    assert base is not None  # an error was recorded otherwise
    plan = SweepPlan(path, name, description, base, samples, seed, tuple(variations), document.line(("vary",)))
    if plan.run_count > max_runs:
        what = too_many(lambda n: f"the sweep has {n} runs", plan.run_count, max_runs, OPTION_NAMES["max_runs"])
        root.error("samples" if samples > 1 else "vary", what)
        document.raise_if_errors()
    return plan


def _count(root: Section, key: str, minimum: int) -> int:
    value = root.data.get(key)
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        root.error(key, f"must be a whole number of at least {minimum}, got {describe_value(value)}")
        return minimum
    return value


def _base_document(root: Section, sweep_path: Path) -> Document | None:
    """The base scenario's parsed YAML (its problems as a scenario are found when the runs are built)."""
    if not root.has("scenario"):
        root.error(None, "missing required field 'scenario': the base scenario file, relative to the sweep file")
        return None
    written = root.string("scenario")
    if not written:
        if isinstance(root.data.get("scenario"), str):  # else root.string said what it is
            root.error("scenario", "must name the base scenario file, relative to the sweep file, e.g. base.yaml")
        return None
    base = sweep_path.parent / written
    if (problem := _base_problem(written, base, sweep_path)) is not None:
        root.error("scenario", problem)
        return None
    try:
        return load_document(base)
    except InputFileError as error:
        if all(problem.line == 0 for problem in error.errors):  # the file itself (missing, a folder): at scenario:
            root.error("scenario", "; ".join(f"{base}: {problem.message}" for problem in error.errors))
        else:
            root.document.errors.extend(error.errors)
        return None


def _base_problem(written: str, base: Path, sweep_path: Path) -> str | None:
    """Why the base scenario ``written`` (``base`` beside the sweep file) is not to be opened, or None.

    A NUL in its name (opening it was a traceback); the sweep file itself (each sweep key was then an unknown
    field of a scenario, and each required one missing); a FIFO or a device, which would wait for a writer
    (a folder: :func:`load_document` says so).
    """
    if (problem := path_problem(written)) is not None:
        return f"{written!r} {problem}"
    if same_file(base, sweep_path):
        return f"{written!r} is this sweep file: name the base scenario file, e.g. base.yaml"
    if base.exists() and not (base.is_file() or base.is_dir()):
        return f"{base}: is not a regular file (a device, a FIFO): the base scenario is a file"
    return None


def _read_variations(root: Section, base: Document) -> list[Variation]:
    vary = root.section("vary", required=True)
    entries = vary.data
    if root.has("vary") and not entries:
        vary.error(None, "name at least one field to vary, e.g. 'aircraft.mass: [800 kg, 900 kg]'")
    variations = []
    seen: dict[FieldPath, str] = {}
    for written, spec in entries.items():
        key_path = (*vary.path, written)
        line = root.document.line(key_path)
        field_path = parse_field_path(str(written))
        if field_path is None:
            root.document.error(key_path, "not a field path: write the scenario's fields with dots and [index]")
            continue
        if field_path in seen:
            root.document.error(key_path, f"the same field as {seen[field_path]!r}")
            continue
        if (around := _overlapping(field_path, seen)) is not None:
            root.document.error(key_path, f"overlaps {around!r}: one is inside the other, and one would undo the other")
            continue
        seen[field_path] = str(written)
        problem = _path_problem(base.data, field_path)
        if problem is not None:
            root.document.error(key_path, f"{problem} in {base.path.name}")
            continue
        if str(written) in RunSummary.__dataclass_fields__:  # `model`: the table has that figure's column
            instead = f": vary model.name (model a mapping in {base.path.name})" if written == "model" else ""
            root.document.error(key_path, f"its column would have the name of the table's figure {written!r}{instead}")
            continue
        variation = _read_spec(Section(root.document, key_path, spec), str(written), field_path, line)
        if variation is not None:
            variations.append(variation)
    return variations


def _overlapping(path: FieldPath, seen: dict[FieldPath, str]) -> str | None:
    """The path written before that ``path`` lies inside, or that lies inside ``path``, as written; or None."""
    for other, written in seen.items():
        shorter = min(len(other), len(path))
        if other[:shorter] == path[:shorter]:
            return written
    return None


def _path_problem(data: Any, path: FieldPath) -> str | None:
    """Why ``path`` has no place in the base scenario, or None.

    A list item must exist; a mapping may lack the key (a field left at its default, or a section not
    written: it is created, and the loader checks every name put in). Nothing else may be on the way.
    """
    node: Any = data
    for depth, part in enumerate(path):
        if node is None:  # a section the base does not write: created for the run, but with no list items
            index = next((i for i in range(depth, len(path)) if isinstance(path[i], int)), None)
            if index is None:
                return None
            return f"there is no {_join(path[:index])} list to take item {path[index]} of"
        if isinstance(part, int):
            if not isinstance(node, list):
                return f"{_join(path[:depth])} is not a list"
            if part >= len(node):
                return f"{_join(path[:depth])} has {len(node)} items, so no {_join(path[: depth + 1])}"
            node = node[part]
        elif isinstance(node, dict):
            node = node.get(part)
        else:
            return f"{_join(path[:depth]) or 'the file'} is a value ({_short(node)}), not a mapping of fields"
    return None


def _short(value: Any, limit: int = 60) -> str:
    """``repr(value)``, cut after ``limit`` characters for a message (a base that is one long text)."""
    text = repr(value)
    return text if len(text) <= limit else f"{text[:limit]}..."


def _join(path: Sequence[str | int]) -> str:
    return "".join(f"[{p}]" if isinstance(p, int) else (f".{p}" if i else p) for i, p in enumerate(path))


def _read_spec(spec: Section, written: str, path: FieldPath, line: int) -> Variation | None:
    if isinstance(spec.data, list):
        values = tuple(spec.data)
        if not values or len(values) > MAX_GRID_VALUES:
            spec.error(None, f"a grid axis needs 1 to {MAX_GRID_VALUES} values, got {len(values)}")
            return None
        for index, value in enumerate(values):
            if isinstance(value, dict | list):
                spec.document.error((*spec.path, index), f"a grid value must be one value, got {describe_value(value)}")
        return Variation(written, path, line, values=values, unit=column_unit(values, path))
    if not isinstance(spec.data, dict) or len(spec.data) != 1 or next(iter(spec.data)) not in DISTRIBUTIONS:
        spec.error(
            None,
            f"give a list of values (a grid axis) or one distribution: {', '.join(DISTRIBUTIONS)}; "
            f"got {describe_value(spec.data)}",
        )
        return None
    kind = next(iter(spec.data))
    given = spec.data[kind]
    parameters = _distribution_parameters(Section(spec.document, (*spec.path, kind), given), kind, path)
    if not parameters:
        return None
    unit = column_unit(list(given.values()) if isinstance(given, dict) else given, path)
    return Variation(written, path, line, distribution=kind, parameters=parameters, unit=unit)


def column_unit(values: Sequence[Any], path: FieldPath) -> str:
    """The SI unit of the values written for ``path`` (by the first with a unit), as the table holds them."""
    if _is_degrees(path):
        return "deg"
    kinds = [quantity_kind(value) for value in values]
    kind = next((k for k in kinds if k), "")
    return si_unit(kind) if kind else ""  # type: ignore[arg-type]


class _SpecError(ValueError):
    """A distribution's parameters that cannot be used: ``key`` (None: the whole entry) and why."""

    def __init__(self, key: str | int | None, message: str) -> None:
        super().__init__(message)
        self.key = key


def _distribution_parameters(section: Section, kind: str, path: FieldPath) -> tuple[Any, ...]:
    """The parameters of distribution ``kind`` (SI numbers; a choice's items as written); () after an error."""
    try:
        return _PARAMETER_READERS[kind](section.data, path)
    except _SpecError as problem:
        section.error(problem.key, str(problem))
        return ()


def _normal(data: Any, path: FieldPath) -> tuple[Any, ...]:
    if not isinstance(data, dict) or set(data) != {"mean", "sd"}:
        raise _SpecError(None, "normal takes {mean: VALUE, sd: VALUE}")
    mean, sd = (_si_number(key, data[key], path) for key in ("mean", "sd"))
    if quantity_kind(data["mean"]) != quantity_kind(data["sd"]) and sd != 0.0:
        raise _SpecError(
            None, f"mean and sd must be one kind of quantity, got {_shown(data['mean'])} and {_shown(data['sd'])}"
        )
    if sd < 0.0:
        raise _SpecError("sd", f"a standard deviation must not be negative, got {_shown(data['sd'])}")
    if not math.isfinite(abs(mean) + NORMAL_REACH_SD * sd):  # a draw of inf was refused as "cannot read 'inf kg'"
        raise _SpecError(
            None,
            f"normal of mean {_shown(data['mean'])} and sd {_shown(data['sd'])} draws past the largest float "
            f"(within {NORMAL_REACH_SD:g} sd of the mean)",
        )
    return mean, sd


def _choice(data: Any, _path: FieldPath) -> tuple[Any, ...]:
    """A choice's items as written: single values, as a grid's are (a mapping has no value for its column)."""
    if not isinstance(data, list) or not data or len(data) > MAX_GRID_VALUES:
        raise _SpecError(None, f"a choice takes a list of 1 to {MAX_GRID_VALUES} values, e.g. [isa, constant]")
    for index, value in enumerate(data):
        if isinstance(value, dict | list):
            raise _SpecError(index, f"a choice's value must be one value, got {describe_value(value)}")
    return tuple(data)


def _pair(data: Any, kind: str) -> list[Any]:
    if not isinstance(data, list) or len(data) != 2:
        raise _SpecError(None, f"{kind} takes [low, high], got {describe_value(data)}")
    return data


def _integers(data: Any, _path: FieldPath) -> tuple[Any, ...]:
    low, high = _pair(data, "integers")
    if any(isinstance(v, bool) or not isinstance(v, int) for v in (low, high)) or low > high:
        raise _SpecError(None, f"integers takes [low, high], whole numbers with low <= high, got {data}")
    if not INT64_MIN <= low <= high <= INT64_MAX:
        raise _SpecError(None, f"integers draws 64-bit integers: [low, high] within +-{INT64_MAX:.3g}, got {data}")
    return int(low), int(high)


def _uniform(data: Any, path: FieldPath) -> tuple[Any, ...]:
    pair = _pair(data, "uniform")
    low, high = (_si_number(index, value, path) for index, value in enumerate(pair))
    if quantity_kind(pair[0]) != quantity_kind(pair[1]):
        raise _SpecError(
            None, f"uniform needs two values of one kind of quantity, got {_shown(pair[0])} and {_shown(pair[1])}"
        )
    if not low < high:
        raise _SpecError(None, f"uniform needs low < high, got {_shown(pair[0])} and {_shown(pair[1])}")
    if not math.isfinite(high - low):  # numpy's generator draws low + (high - low) u
        raise _SpecError(
            None, f"uniform's range from {_shown(pair[0])} to {_shown(pair[1])} is wider than the largest float"
        )
    return low, high


_PARAMETER_READERS = {"uniform": _uniform, "normal": _normal, "choice": _choice, "integers": _integers}


def _si_number(key: str | int, value: Any, path: FieldPath) -> float:
    number = si_value(value, path)
    if isinstance(number, bool) or not isinstance(number, int | float) or not math.isfinite(number):
        raise _SpecError(key, _no_number_reason(value, path))
    return float(number)


def _no_number_reason(value: Any, path: FieldPath) -> str:
    """Why a distribution's parameter ``value`` (for ``path``) gives no SI number, for its message.

    A quantity of a unit that converts to no kind is refused as the scenario loader refuses it in a grid
    (``'-5 degC' is not a temperature difference (...)``; ``'5 m' is not an angle`` for a ``_deg`` key).
    """
    if _is_degrees(path):
        kind: str | None = "angle"
    else:
        kind = dimension_kind(value) if has_unit(value) else None
    if kind is not None:
        try:
            parse_degrees(value) if _is_degrees(path) else parse_quantity(value, kind)  # type: ignore[arg-type]
        except UnitError as error:
            return str(error)
    return f"expected a number or a quantity with a unit, got {describe_value(value)}"


def _is_degrees(path: FieldPath) -> bool:
    """Whether ``path`` is a ``_deg`` key's: degrees, whatever the unit a value is written in."""
    return isinstance(path[-1], str) and path[-1].endswith("_deg")


def si_value(value: Any, path: FieldPath) -> Any:
    """``value`` as the run table holds it: a quantity in SI (degrees for a ``_deg`` key), else as written.

    A string with a unit is read in the one unit kind its dimension fits (the field's own kind is checked
    when the scenario is loaded); a string that is no quantity (``isa``) is kept as text.
    """
    degrees = _is_degrees(path)
    if not isinstance(value, str) or isinstance(value, bool):
        return float(parse_degrees(value)) if degrees and isinstance(value, int | float) else value
    try:
        parsed = parse_quantity_text(value)
    except QuantitySyntaxError:
        return value
    if degrees:
        return _parsed_or_text(value, lambda: parse_degrees(value))
    if not parsed.has_unit:
        return parsed.number * parsed.factor
    kind = quantity_kind(value)
    return parse_quantity(value, kind) if kind else value  # type: ignore[arg-type]


def quantity_kind(value: Any) -> str | None:
    """The unit kind a quantity string's unit fits (``'2 kt'``: speed), ``""`` for a bare number, else None."""
    if isinstance(value, int | float) and not isinstance(value, bool):
        return ""
    if not isinstance(value, str):
        return None
    try:
        if not parse_quantity_text(value).has_unit:
            return ""
    except QuantitySyntaxError:
        return None
    for kind in SI_UNITS:
        try:
            parse_quantity(value, kind)  # type: ignore[arg-type]
        except UnitError:
            continue
        return kind
    return None


def _parsed_or_text(value: str, parse: Any) -> Any:
    try:
        return parse()
    except UnitError:
        return value


def expand(plan: SweepPlan) -> SweepRuns:
    """Every run's values: the grid's product times the draws, numbered as the module says."""
    points = list(itertools.product(*(axis.values for axis in plan.axes))) or [()]
    per_point = plan.draws_per_point
    n_runs = len(points) * per_point
    rng = np.random.Generator(np.random.PCG64(plan.seed))
    drawn = {id(v): _draw(rng, v, n_runs) for v in plan.draws}
    axis_index = {id(axis): i for i, axis in enumerate(plan.axes)}
    inserted = []
    for run in range(n_runs):
        point = points[run // per_point]
        inserted.append(tuple(point[axis_index[id(v)]] if v.is_axis else drawn[id(v)][run] for v in plan.variations))
    columns = tuple(tuple(si_value(row[i], v.path) for row in inserted) for i, v in enumerate(plan.variations))
    return SweepRuns(plan, tuple(inserted), columns)


def _draw(rng: np.random.Generator, variation: Variation, n: int) -> list[Any]:
    """``n`` draws of ``variation``'s distribution (Python values: floats on the SI scale, ints, choices)."""
    p = variation.parameters
    if variation.distribution == "uniform":
        return rng.uniform(p[0], p[1], n).tolist()
    if variation.distribution == "normal":
        return rng.normal(p[0], p[1], n).tolist()
    if variation.distribution == "integers":
        return rng.integers(p[0], p[1], n, endpoint=True).tolist()
    return [p[i] for i in rng.integers(0, len(p), n).tolist()]


def _with_value(data: Any, path: FieldPath, value: Any) -> Any:
    """A copy of ``data`` with ``value`` at ``path``: only the containers on the way are copied."""
    if not path:
        return value
    head, rest = path[0], path[1:]
    if isinstance(head, int):
        items = list(data)
        items[head] = _with_value(items[head], rest, value)
        return items
    mapping = dict(data or {})  # a section the base does not write is created
    mapping[head] = _with_value(mapping.get(head), rest, value)
    return mapping


def _shown(value: Any) -> str:
    """A value as a message shows it: a string quoted, a float to 6 digits, null and booleans as YAML writes them."""
    if value is None or isinstance(value, bool):
        return "null" if value is None else str(value).lower()
    return repr(value) if isinstance(value, str) else f"{value:.6g}" if isinstance(value, float) else str(value)


def run_errors(
    runs: SweepRuns, run: int, error: InputFileError, base: frozenset[ConfigError] = frozenset()
) -> Iterator[ConfigError]:
    """The problems of run ``run``'s scenario as problems of the sweep file, at the ``vary`` entry to blame.

    A problem of ``base`` (the base scenario's own, as it is written) stays the base file's, since no varied
    value causes it. Any other is put at the entry :func:`blamed_entry` names (in a sweep of one entry, at
    that entry), or else at ``vary:`` itself:
    a problem of a field no entry varies (a trim that a varied speed makes impossible, at ``initial.trim``)
    is the run's combination of values, not its first entry. Each says the run, all its values and the base
    file's own message (its file, line and field).
    """
    plan = runs.plan
    for problem in error.errors:
        blamed = blamed_entry(plan.variations, problem.field)
        if blamed is None and problem in base:
            yield problem
            continue
        if blamed is None and len(plan.variations) == 1:  # the only change the run makes to its base
            blamed = plan.variations[0]
        line, field = (blamed.line, f"vary.{blamed.written}") if blamed is not None else (plan.vary_line, "vary")
        yield ConfigError(str(plan.path), line, field, f"run {run} ({runs.describe(run)}): {problem}")


def blamed_entry(variations: Sequence[Variation], field: str) -> Variation | None:
    """The ``vary`` entry that a problem at ``field`` (as a message names it) is about, or None.

    The entry that varies ``field`` or a field around it; else the one entry inside ``field`` (a misspelt
    section that only the entry writes). (:func:`run_errors` then blames a sweep's one entry, if the problem
    is not the base's own.)
    """
    around = next((v for v in variations if _inside(field, v.written)), None)
    inside = [v for v in variations if _inside(v.written, field)]
    if around is not None:
        return around
    return inside[0] if len(inside) == 1 else None


def _inside(field: str, outer: str) -> bool:
    """Whether the field ``field`` is ``outer`` or lies inside it (both dotted, as messages name them)."""
    return not outer or field == outer or field.startswith((f"{outer}.", f"{outer}["))
