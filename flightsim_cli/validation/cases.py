"""Validation case files: YAML in, a frozen, checked, SI :class:`Case` out.

A case says which JSBSim aircraft flies what: the start condition, the manoeuvre, how long, the window over
which steady figures are measured, which of our models fly the same flight, and the tolerances. It is read
like a scenario (:mod:`flightsim_cli.yaml_source`): numbers are SI, strings may carry units (``76 kt``), and
every problem is reported as ``FILE:LINE: field.path: what is wrong``, all at once, by raising
:class:`~flightsim_cli.yaml_source.InputFileError`. The format is described in ``validation/README.md``.

Tolerances come in two kinds, kept apart:

* ``regression``: a band around the committed reference results, for JSBSim's flight and each model's,
  per figure. It catches any unintended change in our code or in JSBSim.
* ``fidelity``: limits on ``|model - JSBSim|`` of the *prediction* (our models flying the case on their own,
  :mod:`flightsim_cli.validation.prediction`), per model and figure; ``replay_fidelity`` the same for the
  replay (our models fed JSBSim's flight, a kinematic check).

A ``grid`` makes one file a family of cases: every combination of the values it lists for some fields
(``manoeuvre.bank: [15 deg, 30 deg]``, ``start.altitude: [3000 ft, 7000 ft]``) is a case of its own, named
``FILE[bank=15 deg, altitude=3000 ft]``; the report maps the prediction's error over the grid.

A tolerance is ``"5%"`` (relative), a quantity (``0.5 deg``, absolute, in the figure's kind) or a mapping
``{absolute: ..., relative: ...}``: the band is ``absolute + relative * |target|``.
"""

from __future__ import annotations

import collections
import copy
import difflib
import itertools
import math
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, fields
from pathlib import Path
from types import MappingProxyType
from typing import Any, Literal

from flightsim_cli.core.conversions import DEG_TO_RAD, FT_TO_M
from flightsim_cli.file_names import folder_ending, name_problem, path_problem, same_file, same_file_key, shown_name
from flightsim_cli.limits import (
    DEFAULT_LIMITS,
    MAX_CASES,
    Limits,
    ValidationEstimate,
    as_given,
    cases_message,
    format_count,
    validation_messages,
)
from flightsim_cli.scenario_fields import ONE_TURN_RAD
from flightsim_cli.tolerances import non_negative_tolerance, parse_relative
from flightsim_cli.units import Kind, UnitError, describe_value, parse_quantity, si_unit
from flightsim_cli.validation.autopilot import GAIN_UNITS, SETTLE_FIELDS, Gains, SettleLimits
from flightsim_cli.validation.figures import FIGURES, MANOEUVRE_KINDS, FigureSpec, ManoeuvreKind, Window, figures_for
from flightsim_cli.yaml_source import (
    MISSING,
    ConfigError,
    Document,
    InputFileError,
    Section,
    load_document,
    unitless_angle_hint,
)

AirspeedKind = Literal["calibrated", "true"]
Loading = Literal["payload", "fuel"]
LOADINGS: tuple[Loading, ...] = ("payload", "fuel")
JSBSIM_FLIGHT = "jsbsim"  # the name of JSBSim's flight among the flights of a case
DEFAULT_KEY = "default"

TOP_KEYS = (
    "description",
    "aircraft",
    "start",
    "manoeuvre",
    "duration",
    "window",
    "models",
    "autopilot",
    "jsbsim_properties",
    "regression",
    "fidelity",
    "replay_fidelity",
    "grid",
    "grid_exclude",
    "reference",
    "replay_reference",
)
GRID_KEYS = (  # the fields a grid may vary (dotted paths)
    "start.altitude",
    "start.calibrated_airspeed",
    "start.true_airspeed",
    "start.weight",
    "manoeuvre.bank",
    "manoeuvre.throttle",
    "duration",
)
START_KEYS = (
    "altitude",
    "calibrated_airspeed",
    "true_airspeed",
    "weight",
    "loading",
    "payload_stations",
    "heading",
    "latitude",
    "longitude",
)
MANOEUVRE_KEYS: dict[str, tuple[str, ...]] = {"climb": ("kind", "throttle", "mixture"), "level_turn": ("kind", "bank")}
WINDOW_KEYS = ("start", "end")
TOLERANCE_KEYS = ("absolute", "relative")

MAX_ALTITUDE_M = 100_000.0 * FT_TO_M  # above any aircraft JSBSim ships that these cases can trim
GRID_ENUMERATION = 100  # a grid costing at most this many times each limit is counted less grid_exclude
GRID_ALWAYS_COUNTED = GRID_ENUMERATION * MAX_CASES  # a grid of at most this many points, within --max-cases, is
#   counted less grid_exclude whatever its cost (well under a second): one excluded value may be nearly all of it
MIN_WINDOW_S = 1.0  # s: a slope or a circle needs some samples
MAX_LATITUDE_DEG = 89.0  # deg: the local east-north frame degenerates at the poles
MAX_LONGITUDE_DEG = 360.0  # deg: east of Greenwich, 0 to 360 or -180 to 180; beyond is no place JSBSim flies
MIN_BANK_DEG, MAX_BANK_DEG = 5.0, 75.0  # deg: a level turn that is a turn, and that an aircraft can hold
DEFAULT_REGRESSION_RELATIVE = 1e-4  # 0.01 %, when a case gives no regression default (runs are bit-identical)


@dataclass(frozen=True)
class Start:
    """The start condition (SI): altitude above mean sea level (the ground), airspeed, gross weight, heading.

    ``weight_kg`` is the gross weight as a mass (JSBSim's ``inertia/weight-lbs`` in lb; None: the aircraft's
    as loaded, which a scenario flown by JSBSim without a mass takes); ``loading`` says how it is reached from
    the aircraft's as-loaded weight: ``payload`` puts the difference on the point masses ``payload_stations``
    (default: every point mass that is empty as loaded) in equal shares, ``fuel`` scales every tank's contents
    by the same factor.
    """

    altitude_m: float
    airspeed_mps: float
    airspeed_kind: AirspeedKind
    weight_kg: float | None
    loading: Loading
    payload_stations: tuple[int, ...] | None
    heading_rad: float
    latitude_deg: float
    longitude_deg: float


@dataclass(frozen=True)
class Manoeuvre:
    """What is flown: a climb or a level turn.

    ``climb``: a fixed ``throttle`` (and ``mixture``), the start airspeed held by pitch, wings level.
    ``level_turn``: ``bank_rad`` held (positive right), altitude held by pitch and airspeed by throttle.
    """

    kind: ManoeuvreKind
    throttle: float = math.nan  # climb: throttle command, 0..1
    mixture: float = 1.0  # climb: mixture command, 0..1 (piston engines)
    bank_rad: float = 0.0  # level turn: bank angle, right wing down positive


@dataclass(frozen=True)
class Tolerance:
    """A band ``absolute + relative * |target|`` (absolute in the figure's SI unit, relative a fraction)."""

    absolute: float = 0.0
    relative: float = 0.0

    def band(self, target: float) -> float:
        """The allowed |difference| around ``target`` (SI)."""
        return self.absolute + self.relative * abs(target) if math.isfinite(target) else self.absolute

    def describe(self, spec: FigureSpec) -> str:
        """``0.5 deg``, ``5%`` or ``171.7488 ft/min + 0.01%``, in the figure's display unit.

        Each part as it was given (:func:`as_given`): the fewest figures that read back as it, to the rounding
        of a unit's conversion (:func:`~flightsim_cli.limits.as_given`).
        """
        parts = []
        if self.absolute or not self.relative:
            parts.append(f"{as_given(spec.to_display(self.absolute))} {spec.display_unit}")
        if self.relative:
            parts.append(f"{as_given(100.0 * self.relative)}%")
        return " + ".join(parts)


@dataclass(frozen=True)
class RegressionBands:
    """Regression bands: a default for every figure, per flight, per figure of a flight (most specific wins)."""

    default: Tolerance
    per_flight: Mapping[str, Mapping[str, Tolerance]] = field(default_factory=dict)

    def band_for(self, flight: str, figure: str) -> Tolerance:
        """The tolerance of ``figure`` of ``flight`` (``jsbsim`` or a model's name)."""
        bands = self.per_flight.get(flight, {})
        return bands.get(figure) or bands.get(DEFAULT_KEY) or self.default


@dataclass(frozen=True)
class Case:
    """A validated case, SI. ``name`` is the file's stem (with its grid point); ``text`` the file's contents.

    ``fidelity`` holds the prediction's limits, ``replay_fidelity`` the replay's. ``jsbsim_properties`` are
    set on JSBSim before it trims (e.g. ``fcs/advance-cmd-norm`` for a constant-speed propeller). The
    references are one file per case file and mode; ``grid_point`` is this case's values of the file's grid
    (field, value as written), empty for a file without a grid.
    """

    path: Path
    text: str
    name: str
    description: str
    aircraft: str
    start: Start
    manoeuvre: Manoeuvre
    duration_s: float
    window: Window
    models: tuple[str, ...]
    gains: Gains
    settle: SettleLimits
    regression: RegressionBands
    fidelity: Mapping[str, Mapping[str, Tolerance]]
    reference_path: Path
    replay_fidelity: Mapping[str, Mapping[str, Tolerance]] = field(default_factory=dict)
    replay_reference_path: Path | None = None
    jsbsim_properties: Mapping[str, float] = field(default_factory=dict)
    grid_point: tuple[tuple[str, str], ...] = ()

    @property
    def flights(self) -> tuple[str, ...]:
        """``jsbsim`` and then each model, in the order the case lists them."""
        return (JSBSIM_FLIGHT, *self.models)

    @property
    def slug(self) -> str:
        """The case's name as a file name: its grid point without spaces or brackets."""
        if not self.grid_point:
            return self.name
        point = "_".join(f"{key.rsplit('.', 1)[-1]}-{value_slug(value)}" for key, value in self.grid_point)
        return f"{self.path.stem}_{point}"


def value_slug(text: str) -> str:
    """A grid value as its cases' names write it: without spaces, ``/`` as ``per`` (``1 ft/s``: ``1ftpers``)."""
    return text.replace(" ", "").replace("/", "per")


@dataclass(frozen=True)
class CaseFile:
    """A case file and the cases it holds: one, or one per point of its grid (``grid``: field, values)."""

    path: Path
    cases: tuple[Case, ...]
    grid: tuple[tuple[str, tuple[str, ...]], ...] = ()

    @property
    def name(self) -> str:
        """The file's stem (what its outputs and references are named after)."""
        return self.path.stem


# --- reading -----------------------------------------------------------------------------------------------


POINT_MASS_PROPERTY = "inertia/pointmass-weight-lbs[{}]"  # JSBSim's weight (lb) of point mass {index}
MissingProperties = Callable[[str, tuple[str, ...]], tuple[str, ...]]  # (aircraft, names) -> those it lacks


def load_case_file(
    path: Path,
    *,
    models: Sequence[str],
    aircraft: Sequence[str],
    limits: Limits = DEFAULT_LIMITS,
    missing_properties: MissingProperties | None = None,
) -> CaseFile:
    """Read and check the case file ``path``; raises :class:`InputFileError` listing every problem.

    ``models`` are the registered model names and ``aircraft`` JSBSim's aircraft, ``missing_properties`` which
    of the ``jsbsim_properties`` JSBSim's aircraft does not have (the caller's: this module imports neither the
    registry nor JSBSim; None: not checked). A grid is expanded into one case per combination, in the order
    the grid lists its fields and values; a problem that every point shares is reported once. A grid of more
    cases than ``limits`` allow, or whose flights would take more steps or memory, is refused from its sizes
    before any case is built (:func:`_grid_points`).
    """
    document = load_document(path)
    root = document.root("validation case")
    root.check_keys(TOP_KEYS)
    grid = _grid(root.section("grid"))
    excluded = _excluded(root, grid)
    points = _grid_points(root, grid, excluded, _flights_per_case(root, models), limits)
    if points is None:  # a grid too large to expand, or to fly
        document.raise_if_errors()
    cases = [_case_at(document, grid, point, models, aircraft) for point in points or []]
    _check_file_names(document, cases)
    _check_properties(root, cases, missing_properties)
    document.errors = list(dict.fromkeys(document.errors))  # the same problem at every grid point, once
    document.raise_if_errors()
    shown = tuple((key, tuple(text for text, _, _ in values)) for key, values in grid)
    return CaseFile(path, tuple(cases), shown)


def _check_file_names(document: Document, cases: Sequence[Case]) -> None:
    """Each case's outputs are named after its slug: a plain file name (:mod:`flightsim_cli.file_names`), one each.

    A file without a grid is named after the file (its stem); a grid point's values join it (``Case.slug``).
    """
    stem_problem = name_problem(document.path.stem)
    if stem_problem is not None:
        shown = shown_name(document.path.stem)
        document.error((), f"the file's name without its suffix, {shown}, names its outputs and {stem_problem}")
        return
    seen: dict[str, Case] = {}
    for case in cases:
        problem = name_problem(case.slug)
        if problem is not None:
            shown = shown_name(case.slug)
            document.error(("grid",), f"{case.name} gives its outputs the name {shown}, which {problem}")
        key = same_file_key(case.slug)
        if key in seen:
            other = seen[key]
            document.error(("grid",), f"{other.name} and {case.name} give their outputs one name, {case.slug!r}")
        seen.setdefault(key, case)


def _check_properties(root: Section, cases: Sequence[Case], missing: MissingProperties | None) -> None:
    """Refuse a JSBSim property, or a payload station, the aircraft does not have, at its line.

    JSBSim would create a property it lacks and ignore it; a station it lacks would be found only by a flight
    that needs payload. The file's aircraft, properties and stations are its every case's (no grid varies them);
    checked only once the file has no other problem (its aircraft is then one JSBSim has).
    """
    if missing is None or not cases or root.document.errors:
        return
    aircraft, properties, stations = cases[0].aircraft, cases[0].jsbsim_properties, cases[0].start.payload_stations
    section = root.section("jsbsim_properties")
    for name in missing(aircraft, tuple(properties)) if properties else ():
        section.error(name, f"JSBSim's {aircraft} has no property {name!r} (JSBSim would create it, and ignore it)")
    masses = tuple(POINT_MASS_PROPERTY.format(i) for i in stations or ())
    lacking = set(missing(aircraft, masses)) if masses else set()
    for path, value in root.section("start").items("payload_stations"):
        name = POINT_MASS_PROPERTY.format(value)
        if name in lacking:
            root.document.error(path, f"JSBSim's {aircraft} has no point mass {value} (no property {name})")


def load_case(path: Path, *, models: Sequence[str], aircraft: Sequence[str]) -> Case:
    """The one case of a case file without a grid (:func:`load_case_file`)."""
    case_file = load_case_file(path, models=models, aircraft=aircraft)
    if len(case_file.cases) != 1:
        raise InputFileError([ConfigError(str(path), 1, "grid", "holds several cases: load it with load_case_file")])
    return case_file.cases[0]


GridValue = tuple[str, Any, int]  # as written, the YAML value, its line


def _grid_points(
    root: Section,
    grid: list[tuple[str, list[GridValue]]],
    excluded: list[dict[str, str]],
    flights: int,
    limits: Limits,
) -> list[tuple[GridValue, ...]] | None:
    """The grid's points less ``grid_exclude``; None (reported at ``grid``) when their cases pass ``limits``.

    The cases' count, and then their steps and memory (each flown by ``flights`` flights), are estimated from
    the grid's sizes and durations before any case is built, whatever the limits: a grid past one is refused.
    The points are enumerated, to count them less ``grid_exclude``, only where :func:`_enumerable`; past that,
    by every combination. A file
    without a grid is its one case, refused at ``duration`` and still read (its other problems reported too).
    """
    combinations = math.prod(len(values) for _, values in grid)
    estimate = _grid_estimate(root, grid, None, flights)
    points: list[tuple[GridValue, ...]] | None = None
    detail = " (every combination of its values)"
    if excluded and _enumerable(combinations, estimate, limits):
        product = itertools.product(*[values for _, values in grid])
        points = [point for point in product if not _matches_any(grid, point, excluded)]
        estimate = _grid_estimate(root, grid, points, flights)
        detail = (
            f" ({format_count(combinations)} combinations less grid_exclude)" if len(points) < combinations else detail
        )
    if not grid:
        for message in validation_messages("the case", estimate, limits):
            root.error("duration", message)
        return [()]
    subject = f"the grid's {format_count(estimate.cases)} cases" + (detail if points is None and excluded else "")
    counted = cases_message("the grid holds", estimate.cases, limits, detail)
    messages = [counted] if counted is not None else validation_messages(subject, estimate, limits)
    if estimate.cases == 0:
        messages.append(
            f"grid_exclude excludes every one of its {format_count(combinations)} points: no case is left to run"
        )
    for message in messages:
        root.error("grid", message)
    if messages:
        return None
    return points if points is not None else list(itertools.product(*[values for _, values in grid]))


def _enumerable(combinations: int, estimate: ValidationEstimate, limits: Limits) -> bool:
    """Whether the grid of ``combinations`` points, ``estimate`` of every one, is counted less ``grid_exclude``.

    Within :data:`GRID_ENUMERATION` times ``--max-cases``: at most :data:`GRID_ALWAYS_COUNTED` points always (a
    cheap count, and an excluded ``duration`` of days may be nearly all of the grid's cost); a larger grid (one
    ``--max-cases`` lets through) only where it is within that many times the steps and memory limits too.
    """
    if combinations > GRID_ENUMERATION * limits.max_cases:
        return False
    return combinations <= GRID_ALWAYS_COUNTED or (
        estimate.steps <= GRID_ENUMERATION * limits.max_steps
        and estimate.memory_bytes <= GRID_ENUMERATION * limits.max_memory_bytes
    )


def _grid_estimate(
    root: Section,
    grid: list[tuple[str, list[GridValue]]],
    points: list[tuple[GridValue, ...]] | None,
    flights: int,
) -> ValidationEstimate:
    """The flights of the grid's ``points`` (None: of its every combination), from its durations alone.

    A grid that varies ``duration`` flies each of its values as often as the points hold it; otherwise every
    point flies the file's ``duration``.
    """
    keys = [key for key, _ in grid]
    if "duration" not in keys:
        count = len(points) if points is not None else math.prod(len(values) for _, values in grid)
        return ValidationEstimate.of_grid([_duration_s(root.data.get("duration"))], [count], flights)
    index = keys.index("duration")
    durations = grid[index][1]
    if points is None:
        others = math.prod(len(values) for key, values in grid if key != "duration")
        counts = [others] * len(durations)
    else:
        held = collections.Counter(id(point[index]) for point in points)
        counts = [held[id(entry)] for entry in durations]
    return ValidationEstimate.of_grid([_duration_s(value) for _, value, _ in durations], counts, flights)


def _duration_s(value: Any) -> float:
    """A case's duration as written (s), or 0 where it is none: its case reports why, when it is read."""
    try:
        return max(parse_quantity(value, "time"), 0.0)
    except UnitError:
        return 0.0


def _flights_per_case(root: Section, registered: Sequence[str]) -> int:
    """JSBSim's flight and one for each registered model the file lists (once each): what every case flies."""
    listed = root.data.get("models")
    if not isinstance(listed, list):
        return 1
    return 1 + len({name for name in listed if isinstance(name, str) and name in registered})


def _grid(section: Section) -> list[tuple[str, list[GridValue]]]:
    """The grid's fields and their values (as written, the value, its line)."""
    grid = []
    for key, values in section.data.items():
        if key not in GRID_KEYS:
            section.error(key, f"is not a field a grid varies{_suggest(key, list(GRID_KEYS))}")  # the list once
        elif not isinstance(values, list) or not values:
            given = "an empty list" if values == [] else describe_value(values)  # not "a list"
            section.error(key, f"must be a non-empty list of values, got {given}")
        else:
            grid.append((key, _axis_values(section, key, values)))
    return grid


def _axis_values(section: Section, key: str, values: list[Any]) -> list[GridValue]:
    """The values of the grid's axis ``key`` (as written, the value, its line), each once.

    A value that names its cases as an earlier one does (``3000 ft`` and ``3000ft``, ``1E3 ft`` and ``1e3 ft``)
    is reported at its line and left out: every point of it was a line of cases of one name, a thousand for
    a grid of a thousand points in its other axes.
    """
    seen: dict[str, str] = {}
    axis = []
    for index, value in enumerate(values):
        text = str(value)
        named = same_file_key(value_slug(text))
        if named in seen:
            earlier = "is given twice" if seen[named] == text else f"names its cases as {seen[named]!r} does"
            section.document.error((*section.path, key, index), f"{text!r} {earlier}: give each value once")
            continue
        seen[named] = text
        axis.append((text, value, section.document.line((*section.path, key, index))))
    return axis


def _excluded(root: Section, grid: list[tuple[str, list[GridValue]]]) -> list[dict[str, str]]:
    """``grid_exclude``: points outside the aircraft's envelope, each a mapping of grid field: value as written."""
    values = {key: [text for text, _, _ in entries] for key, entries in grid}
    excluded = []
    for path, entry in root.items("grid_exclude"):
        item = root.child(path, entry, "grid exclusion")
        if item is None:
            continue
        if not item.data:  # it would match, and exclude, every point
            root.document.error(path, "an exclusion names at least one grid field and its value, got {}")
            continue
        for key, value in item.data.items():
            if key not in values:
                item.error(key, f"is not a field of the grid{_suggest(key, list(values))}")
            elif str(value) not in values[key]:
                item.error(key, f"{value!r} is not one of the grid's values ({', '.join(values[key])})")
        excluded.append({key: str(value) for key, value in item.data.items()})
    return excluded


def _matches_any(
    grid: list[tuple[str, list[GridValue]]], point: tuple[GridValue, ...], excluded: list[dict[str, str]]
) -> bool:
    """Whether the grid ``point`` matches every field of one of the ``excluded`` entries."""
    texts = {key: value[0] for (key, _), value in zip(grid, point, strict=True)}
    return any(all(texts.get(key) == value for key, value in entry.items()) for entry in excluded)


def _case_at(
    document: Document,
    grid: list[tuple[str, list[GridValue]]],
    point: tuple[GridValue, ...],
    models: Sequence[str],
    aircraft: Sequence[str],
) -> Case:
    """The case at one grid point: the file's fields with the point's values put in (and their lines).

    A problem with a value of the point is reported at its line as the grid's, ``grid.start.altitude[1]``.
    """
    data = copy.deepcopy(document.data)
    data.pop("grid", None)
    lines = dict(document.lines)
    names: dict[tuple[str, ...], str] = {}
    for (key, values), entry in zip(grid, point, strict=True):
        _, value, line = entry
        index = next(i for i, candidate in enumerate(values) if candidate is entry)
        target = data
        parts = key.split(".")
        for part in parts[:-1]:
            target = target.setdefault(part, {}) if isinstance(target.get(part, {}), dict) else {}
        if parts[-1] in ("calibrated_airspeed", "true_airspeed") and parts[0] == "start":
            for other in ("calibrated_airspeed", "true_airspeed"):
                target.pop(other, None)  # a grid of one airspeed kind replaces the other
        target[parts[-1]] = value
        lines[tuple(parts)] = line
        names[tuple(parts)] = f"grid.{key}[{index}]"
    view = Document(document.path, document.text, data, lines, document.errors, names)
    name = document.path.stem
    if point:
        name += (
            "["
            + ", ".join(f"{key.rsplit('.', 1)[-1]}={text}" for (key, _), (text, _, _) in zip(grid, point, strict=True))
            + "]"
        )
    grid_point = tuple((key, text) for (key, _), (text, _, _) in zip(grid, point, strict=True))
    return _read_case(view, name, grid_point, models, aircraft)


def _read_case(
    document: Document,
    name: str,
    grid_point: tuple[tuple[str, str], ...],
    models: Sequence[str],
    aircraft: Sequence[str],
) -> Case:
    """One case from the (grid point's) data of a case file."""
    path = document.path
    root = Section(document, (), document.data)
    description = root.string("description", "")
    aircraft_name = _aircraft(root, list(aircraft))
    start = _start(root.section("start", required=True))
    manoeuvre = _manoeuvre(root.section("manoeuvre", required=True))
    duration = root.quantity("duration", "time", exclusive_minimum=0.0)  # its flights' cost: _grid_points
    window = _window(root.section("window", required=True), duration)
    flown = _models(root, list(models))
    gains, settle = _autopilot(root.section("autopilot"))
    regression = _regression(root.section("regression"), manoeuvre.kind, flown)
    fidelity = _fidelity(root.section("fidelity"), manoeuvre.kind, flown, list(models))
    replay_fidelity = _fidelity(root.section("replay_fidelity"), manoeuvre.kind, flown, list(models))
    properties = _jsbsim_properties(root.section("jsbsim_properties"))
    reference = Path(os.path.normpath(path.parent / _file_name(root, "reference", f"{path.stem}.reference.json")))
    replay = _file_name(root, "replay_reference", "")
    replay_path = (
        Path(os.path.normpath(path.parent / replay)) if replay else reference.parent / "replay" / reference.name
    )
    if replay and same_file(replay_path, reference):  # each mode's update would replace the other's references
        root.error("replay_reference", f"is the file of reference too, {replay!r}: give each mode a file of its own")
    point_text = ", ".join(f"{key.rsplit('.', 1)[-1]} {value}" for key, value in grid_point)
    return Case(
        path=path,
        text=document.text,
        name=name,
        description=(description or path.stem) + (f" ({point_text})" if point_text else ""),
        aircraft=aircraft_name,
        start=start,
        manoeuvre=manoeuvre,
        duration_s=duration,
        window=window,
        models=flown,
        gains=gains,
        settle=settle,
        regression=regression,
        fidelity=_frozen(fidelity),
        reference_path=reference,
        replay_fidelity=_frozen(replay_fidelity),
        replay_reference_path=replay_path,
        jsbsim_properties=MappingProxyType(properties),
        grid_point=grid_point,
    )


def _file_name(root: Section, key: str, default: str) -> str:
    """The reference file that ``key`` names, relative to the case file (``default`` when it is not given).

    A name that is a folder by its form (``''``, ``.``, ``..``, ``refs/``) is refused at its line, ``default``
    returned: a Path drops the ``/``, so ``--update-reference`` wrote a file ``refs``, and a folder was read
    as the reference and named alone in the message.
    """
    written = root.string(key, default)
    if not isinstance(root.data.get(key), str):  # not given (or not a string: root.string said so)
        return written
    if written == "" and not default:  # replay_reference: '' is its default, beside the reference
        return written
    if (problem := path_problem(written)) is not None:
        root.error(key, f"{written!r} {problem}")
        return default
    if Path(os.path.normpath(written)).name in ("", "..") or folder_ending(written):
        what = "is empty" if not written else f"{written!r} names a folder"
        root.error(key, f"{what}: give the file's name, e.g. {root.document.path.stem}.reference.json")
        return default
    return written


def _jsbsim_properties(section: Section) -> dict[str, float]:
    """``property: number`` pairs to set on JSBSim before it trims (numbers in JSBSim's own units)."""
    properties = {}
    for key, value in section.data.items():
        if (problem := property_name_problem(str(key))) is not None:
            section.error(key, problem)
        elif isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
            section.error(key, f"must be a number (in the property's own unit), got {describe_value(value)}")
        else:
            properties[key] = float(value)
    return properties


def property_name_problem(name: str) -> str | None:
    """Why ``name`` names no JSBSim property (``''``, ``/``, ``fcs/``: a name in it is empty), or None.

    JSBSim takes such a name as a node of its property tree (the root, ``fcs``), sets it and ignores it.
    """
    if all(name.split("/")):
        return None
    return "is not a property's name: names joined by '/', none of them empty, e.g. fcs/advance-cmd-norm"


def _frozen(tables: dict[str, dict[str, Tolerance]]) -> Mapping[str, Mapping[str, Tolerance]]:
    """Read-only views of nested tolerance tables, so that a loaded case cannot be changed."""
    return MappingProxyType({key: MappingProxyType(dict(table)) for key, table in tables.items()})


def _suggest(value: str, options: list[str]) -> str:
    if not options:
        return ""
    close = difflib.get_close_matches(value, options, n=1, cutoff=0.6)
    return f"; did you mean '{close[0]}'?" if close else f"; expected one of: {', '.join(options)}"


def _aircraft(root: Section, available: list[str]) -> str:
    name = root.string("aircraft")
    written = root.data.get("aircraft")
    if name not in available and (name or isinstance(written, str)):  # '' is no aircraft either; 737 is said
        root.error("aircraft", f"JSBSim has no aircraft {name!r}{_suggest(name, available)}")
    return name


def _start(section: Section) -> Start:
    section.check_keys(START_KEYS)
    altitude = section.quantity("altitude", "length", exclusive_minimum=0.0, maximum=MAX_ALTITUDE_M)
    given = [key for key in ("calibrated_airspeed", "true_airspeed") if section.has(key)]
    kind: AirspeedKind = "calibrated"
    airspeed = math.nan
    if len(given) != 1:
        which = "both are given" if given else "neither is given"
        section.error(
            given[-1] if given else None, f"give exactly one of calibrated_airspeed and true_airspeed ({which})"
        )
    else:
        kind = "calibrated" if given[0] == "calibrated_airspeed" else "true"
        airspeed = section.quantity(given[0], "speed", exclusive_minimum=0.0)
    weight = section.quantity("weight", "mass", exclusive_minimum=0.0)
    loading: Loading = section.string("loading", "payload", choices=LOADINGS)  # type: ignore[assignment]
    stations = _stations(section, loading)
    heading = section.quantity("heading", "angle", 0.0, unitless_limit=ONE_TURN_RAD)  # 7 is 7 rad: as a scenario
    latitude = _degrees(section, "latitude", limit=MAX_LATITUDE_DEG)
    longitude = _degrees(section, "longitude", limit=MAX_LONGITUDE_DEG)
    return Start(
        altitude_m=altitude,
        airspeed_mps=airspeed,
        airspeed_kind=kind,
        weight_kg=weight,
        loading=loading,
        payload_stations=stations,
        heading_rad=math.fmod(heading, 2.0 * math.pi) % (2.0 * math.pi) if math.isfinite(heading) else heading,
        latitude_deg=latitude,
        longitude_deg=longitude,
    )


def _stations(section: Section, loading: str) -> tuple[int, ...] | None:
    if not section.has("payload_stations"):
        return None
    if loading != "payload":
        section.error("payload_stations", "applies only to loading: payload")
        return None
    if section.data["payload_stations"] == []:
        section.error("payload_stations", "must list at least one point mass")
        return ()
    stations: list[int] = []
    for path, value in section.items("payload_stations"):
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            section.document.error(path, f"must be a point-mass index (an integer >= 0), got {describe_value(value)}")
        elif value in stations:
            section.document.error(path, f"point mass {value} is listed twice")
        else:
            stations.append(value)
    return tuple(stations)


def _degrees(section: Section, key: str, *, limit: float) -> float:
    """An angle field returned in degrees (JSBSim's ``ic/lat-geod-deg`` etc.), within +-``limit`` deg."""
    radians = section.quantity(key, "angle", 0.0)
    degrees = radians / DEG_TO_RAD
    hint = unitless_angle_hint(section.data.get(key), "rad")  # latitude: 45 is 45 rad, 2578 deg
    if math.isfinite(radians) and not math.isfinite(degrees):  # 1e307 (a number is radians): inf in degrees
        section.error(key, f"must be within +-{limit:g} deg, got {radians:g} rad{hint}")
    elif math.isfinite(degrees) and abs(degrees) > limit:
        section.error(key, f"must be within +-{limit:g} deg, got {degrees:g} deg{hint}")
    return degrees


def _fraction(section: Section, key: str, default: float | None = None) -> float:
    """A number from 0 to 1 (a JSBSim normalised command)."""
    value = section.quantity(key, "dimensionless", MISSING if default is None else default)
    if math.isfinite(value) and not 0.0 <= value <= 1.0:
        section.error(key, f"must be from 0 to 1 (JSBSim's normalised command), got {value:g}")
    return value


def _manoeuvre(section: Section) -> Manoeuvre:
    kind = section.string("kind", choices=MANOEUVRE_KINDS)
    if kind not in MANOEUVRE_KINDS:
        return Manoeuvre("climb")
    section.check_keys(MANOEUVRE_KEYS[kind])
    if kind == "climb":
        return Manoeuvre("climb", throttle=_fraction(section, "throttle"), mixture=_fraction(section, "mixture", 1.0))
    bank = section.quantity("bank", "angle")
    bank_deg = bank / DEG_TO_RAD
    if math.isfinite(bank_deg) and not MIN_BANK_DEG <= abs(bank_deg) <= MAX_BANK_DEG:
        hint = unitless_angle_hint(section.data.get("bank"), "rad")  # 30 is 1718.87 deg
        section.error(
            "bank",
            f"a level turn's bank must be {MIN_BANK_DEG:g} to {MAX_BANK_DEG:g} deg, got {bank_deg:g} deg{hint}",
        )
    return Manoeuvre("level_turn", bank_rad=bank)


def _window(section: Section, duration_s: float) -> Window:
    section.check_keys(WINDOW_KEYS)
    start = section.quantity("start", "time", minimum=0.0)
    end = section.quantity("end", "time", exclusive_minimum=0.0)
    if math.isfinite(start) and math.isfinite(end):
        if end - start < MIN_WINDOW_S:
            section.error("end", f"the window must last at least {MIN_WINDOW_S:g} s (start {start:g} s, end {end:g} s)")
        elif math.isfinite(duration_s) and end > duration_s * (1.0 + 1e-12):
            _window_after_flight(section, end, duration_s)
    return Window(start, end)


def _window_after_flight(section: Section, end_s: float, duration_s: float) -> None:
    """Report a window that ends after the flight: at ``window.end``, or at the grid's duration that is shorter.

    A grid that varies ``duration`` (and not the window) makes the flight too short at one of its values: that
    value is to blame, at its line, not the window's end that every other point flies.
    """
    names = section.document.names
    if ("duration",) in names and (*section.path, "end") not in names:
        message = f"the flight ({duration_s:g} s) ends before the window does (window.end: {end_s:g} s)"
        section.document.error(("duration",), message)
    else:
        section.error("end", f"the window ends at {end_s:g} s, after the flight ({duration_s:g} s)")


def _models(root: Section, registered: list[str]) -> tuple[str, ...]:
    if not root.has("models"):
        root.error("models", f"is required: the models of ours to compare (registered: {', '.join(registered)})")
        return ()
    names: list[str] = []
    for path, value in root.items("models"):
        if not isinstance(value, str):
            root.document.error(path, f"must be a model name, got {describe_value(value)}")
        elif value not in registered:
            root.document.error(path, f"no model {value!r} is registered{_suggest(value, registered)}")
        elif value in names:
            root.document.error(path, f"model {value!r} is listed twice")
        else:
            names.append(value)
    if not names and not root.document.errors:
        root.error("models", "must list at least one model")
    return tuple(names)


def _autopilot(section: Section) -> tuple[Gains, SettleLimits]:
    section.check_keys([*GAIN_UNITS, "settle"])
    defaults = Gains()
    gains = {}
    for name, (unit, _) in GAIN_UNITS.items():
        if section.has(name):
            gains[name] = section.quantity(name, "dimensionless")
            if gains[name] < 0.0:
                section.error(name, f"a gain must not be negative (it is in {unit}), got {gains[name]:g}")
    settle_section = section.section("settle")
    settle_section.check_keys([key for _, key, _, _ in SETTLE_FIELDS])
    settle_defaults = SettleLimits()
    settle = {
        name: settle_section.quantity(key, kind, getattr(settle_defaults, name), exclusive_minimum=0.0)  # type: ignore[arg-type]
        for name, key, kind, _ in SETTLE_FIELDS
    }
    values = {f.name: gains.get(f.name, getattr(defaults, f.name)) for f in fields(Gains)}
    return Gains(**values), SettleLimits(**settle)


# --- tolerances ----------------------------------------------------------------------------------------------


def _relative(value: Any) -> float:
    """``"5%"`` -> 0.05; a plain number is a fraction already. Raises ValueError with the message to show.

    Read as compare reads a relative tolerance (:func:`~flightsim_cli.tolerances.parse_relative`): finite and
    not negative, with the same words (``nan is not a finite number``).
    """
    if isinstance(value, bool) or not isinstance(value, int | float | str):
        raise ValueError(
            f"a relative tolerance is a percentage ('5%') or a fraction (0.05), got {describe_value(value)}"
        )
    return parse_relative(value)


def _absolute(value: Any, kind: Kind) -> float:
    """A quantity of ``kind`` in SI (a plain number is SI), finite and not negative; raises UnitError."""
    try:
        number = parse_quantity(value, kind)
    except UnitError as error:
        raise UnitError(f"{error}; or give a percentage ('1%')") from None
    return non_negative_tolerance(number, value, f" {si_unit(kind)}")


def _tolerance(section: Section, key: str, kind: Kind | None) -> Tolerance | None:
    """The tolerance at ``key``; ``kind`` None means only a relative one makes sense (a default for all figures).

    None (or a band of NaN) after reporting a problem; a tolerance that is not finite or is negative is one.
    """
    value = section.data[key]
    if isinstance(value, dict):
        inner = section.section(key)
        inner.check_keys(TOLERANCE_KEYS)
        if not inner.data:
            inner.error(None, "give absolute, relative or both")
            return None
        absolute = 0.0
        if inner.has("absolute"):
            if kind is None:
                inner.error("absolute", "a default applies to figures of different units: give it as a percentage")
            else:
                absolute = inner.quantity("absolute", kind, minimum=0.0)  # finite, as parse_quantity reads it
        return Tolerance(absolute, inner.custom("relative", _relative, 0.0))
    if isinstance(value, str) and value.strip().endswith("%"):
        relative = section.custom(key, _relative, math.nan)
        return Tolerance(relative=relative) if math.isfinite(relative) else None
    if kind is None:
        section.error(key, f"a default applies to figures of different units: give it as a percentage, got {value!r}")
        return None
    try:
        absolute = _absolute(value, kind)
    except UnitError as error:
        section.error(key, str(error))
        return None
    return Tolerance(absolute=absolute)


def _figure_tolerances(section: Section, manoeuvre: ManoeuvreKind, *, flight: str) -> dict[str, Tolerance]:
    """``figure: tolerance`` entries of one flight (or model), each figure checked against the manoeuvre."""
    measured = [spec.name for spec in figures_for(manoeuvre) if not (flight == JSBSIM_FLIGHT and spec.comparison)]
    result: dict[str, Tolerance] = {}
    for key in section.data:
        if key == DEFAULT_KEY:
            tolerance = _tolerance(section, key, None)
        elif key not in FIGURES:
            section.error(key, f"no figure {key!r}{_suggest(key, measured)}")
            continue
        elif key not in measured:
            spec = FIGURES[key]
            why = (
                "compares a model with JSBSim, so JSBSim's flight has no value of it"
                if spec.comparison
                else f"is not measured in a {manoeuvre.replace('_', ' ')}"
            )
            section.error(key, why)
            continue
        else:
            tolerance = _tolerance(section, key, FIGURES[key].kind)
        if tolerance is not None:
            result[key] = tolerance
    return result


def _regression(section: Section, manoeuvre: ManoeuvreKind, models: tuple[str, ...]) -> RegressionBands:
    flights = [JSBSIM_FLIGHT, *models]
    default = Tolerance(relative=DEFAULT_REGRESSION_RELATIVE)
    per_flight: dict[str, dict[str, Tolerance]] = {}
    for key, value in section.data.items():
        if key == DEFAULT_KEY:
            default = _tolerance(section, key, None) or default
        elif key not in flights:
            section.error(key, f"no flight {key!r} in this case{_suggest(key, [DEFAULT_KEY, *flights])}")
        elif not isinstance(value, dict):
            section.error(key, f"must be a mapping of figure: tolerance, got {describe_value(value)}")
        else:
            per_flight[key] = _figure_tolerances(section.section(key), manoeuvre, flight=key)
    return RegressionBands(default, _frozen(per_flight))


def _fidelity(
    section: Section, manoeuvre: ManoeuvreKind, models: tuple[str, ...], registered: list[str]
) -> dict[str, dict[str, Tolerance]]:
    limits: dict[str, dict[str, Tolerance]] = {}
    for key, value in section.data.items():
        if key not in models:
            if key in registered:
                section.error(key, f"model {key!r} is not flown in this case: add it to models")
            else:
                section.error(key, f"no model {key!r} in this case{_suggest(key, list(models))}")
        elif not isinstance(value, dict):
            section.error(key, f"must be a mapping of figure: limit, got {describe_value(value)}")
        else:
            inner = section.section(key)
            if DEFAULT_KEY in inner.data:
                inner.error(DEFAULT_KEY, "fidelity limits are per figure: name each figure the model must meet")
                inner.data = {k: v for k, v in inner.data.items() if k != DEFAULT_KEY}
            limits[key] = _figure_tolerances(inner, manoeuvre, flight=key)
            for figure, tolerance in limits[key].items():
                if FIGURES[figure].comparison and tolerance.absolute == 0.0:
                    unit = FIGURES[figure].display_unit
                    inner.error(
                        figure, f"is a difference from JSBSim (0 when equal): give an absolute limit, in {unit}"
                    )
    return limits
