"""Comparison of two flights, a baseline and a candidate, field by field over time: the core of ``compare``.

Pure functions of two :class:`~flightsim_cli.core.trajectory.Trajectory` objects and a
:class:`~flightsim_cli.tolerances.Tolerances`, giving a :class:`Comparison`; the renderers at the end turn it
into the terminal table, a JSON-ready mapping and JUnit testcases. Fields are the log's (``altitude_m``,
``pitch_deg``), in the log's units (angles in degrees).

How two flights are lined up: only their common time span is compared, at the sample times of whichever log
has fewer samples in it (the baseline's on a tie), the other log interpolated linearly onto them. A log at an
integer multiple of the other's rate therefore compares exactly at shared sample times, with no
interpolation error. Angles are unwrapped before interpolating and differenced the short way round (heading
359 deg against 1 deg differs by 2 deg); the ``|baseline|`` of a relative tolerance is the angle as logged (a
heading logged as 10 deg after turning through north is 10, not the 370 it was unwrapped to). A value that is
not finite (``null`` in the log) equals a non-finite value in the other log and differs infinitely from a finite
one.

A field passes where ``|candidate - baseline| <= abs + rel * |baseline|`` at every compared time (the rule of
``numpy.isclose``). The comparison passes when every field passes, the two spans end within the time
tolerance of each other, the events match (same kinds in the same order, times within the time tolerance)
and the final states (each log's last sample) agree within tolerance.
"""

from __future__ import annotations

import itertools
import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from flightsim_cli.core.trajectory import Event, Trajectory, unwrap_angles
from flightsim_cli.file_names import one_line
from flightsim_cli.junit_report import JunitCase
from flightsim_cli.limits import as_given, digits_beside, side_of
from flightsim_cli.tolerances import FIELDS, TIME_FIELD, Field, Tolerance, Tolerances

TOLERANCE_RULE = "|candidate - baseline| <= abs + rel * |baseline|"  # numpy.isclose's rule


class ComparisonError(ValueError):
    """Two flights that cannot be compared at all (they share no time)."""


# --- results ---


@dataclass(frozen=True)
class FieldComparison:
    """One field over the compared times, in the field's unit (``unit``).

    ``max_abs`` is the largest ``|candidate - baseline|``; ``max_rel`` the largest ``|d| / |baseline|``
    (infinite where the baseline is 0 and d is not); ``rms`` the root mean square of d; ``worst_ratio`` the
    largest ``|d| / (abs + rel |baseline|)`` (beyond tolerance when > 1) at ``worst_time_s`` (s);
    ``first_beyond_s`` the first time (s) the tolerance is exceeded, None if never. ``nan_time_s`` is the first
    time (s) one log's value is NaN (a null in the log) and the other's is not, and ``nan_in`` that log
    (``"baseline"`` or ``"candidate"``); the statistics count such a difference as infinite, and it is shown
    as NaN (:func:`describe_worst`).
    """

    field: str
    unit: str
    tolerance: Tolerance
    max_abs: float
    max_rel: float
    rms: float
    worst_ratio: float
    worst_time_s: float
    first_beyond_s: float | None
    nan_time_s: float | None = None
    nan_in: str = ""

    @property
    def passed(self) -> bool:
        """Whether the field is within tolerance at every compared time."""
        return self.first_beyond_s is None


@dataclass(frozen=True)
class FinalValue:
    """A field's value at each log's last sample (its own final state), the difference and whether it passes."""

    field: str
    unit: str
    baseline: float
    candidate: float
    difference: float
    passed: bool


@dataclass(frozen=True)
class Span:
    """The time spans (s) of the two logs, the span compared and how many times in it were compared."""

    baseline_start_s: float
    baseline_end_s: float
    candidate_start_s: float
    candidate_end_s: float
    baseline_samples: int
    candidate_samples: int
    compared_times: int
    grid: str  # "baseline" or "candidate": whose sample times were compared
    time_tolerance: Tolerance  # s

    @property
    def start_s(self) -> float:
        """Start of the common span (s)."""
        return max(self.baseline_start_s, self.candidate_start_s)

    @property
    def end_s(self) -> float:
        """End of the common span (s)."""
        return min(self.baseline_end_s, self.candidate_end_s)

    @property
    def passed(self) -> bool:
        """Whether both ends of the spans agree within the time tolerance."""
        start = times_agree(self.baseline_start_s, self.candidate_start_s, self.time_tolerance)
        return start and times_agree(self.baseline_end_s, self.candidate_end_s, self.time_tolerance)


@dataclass(frozen=True)
class EventDifference:
    """An event of one log without its match in the other (a time of None), or matched at a different time."""

    kind: str
    baseline_time_s: float | None
    candidate_time_s: float | None
    text: str

    def describe(self) -> str:
        """One line: ``ground_contact at 49.293 s in the baseline, 47.102 s in the candidate (-2.191 s)``."""
        if self.candidate_time_s is None:
            return f"{self.kind} at {self.baseline_time_s:.6g} s only in the baseline ({self.text})"
        if self.baseline_time_s is None:
            return f"{self.kind} at {self.candidate_time_s:.6g} s only in the candidate ({self.text})"
        shift = self.candidate_time_s - self.baseline_time_s
        return (
            f"{self.kind} at {self.baseline_time_s:.6g} s in the baseline, {self.candidate_time_s:.6g} s in the "
            f"candidate ({shift:+.6g} s)"
        )


@dataclass(frozen=True)
class Comparison:
    """Everything compared: ``fields`` worst first (:func:`rank_fields`), spans, event differences, final states."""

    fields: tuple[FieldComparison, ...]
    span: Span
    event_differences: tuple[EventDifference, ...]
    events_compared: int
    final: tuple[FinalValue, ...]

    @property
    def failed_fields(self) -> tuple[FieldComparison, ...]:
        """The fields beyond tolerance, worst first."""
        return tuple(f for f in self.fields if not f.passed)

    @property
    def largest(self) -> FieldComparison:
        """The field with the largest ratio of its difference to its tolerance (the first on a tie)."""
        return max(self.fields, key=lambda f: f.worst_ratio)

    @property
    def failed_final(self) -> tuple[FinalValue, ...]:
        """The final values beyond tolerance, in field order."""
        return tuple(f for f in self.final if not f.passed)

    @property
    def passed(self) -> bool:
        """Within tolerance everywhere: fields, span, events and final state."""
        return not (self.failed_fields or self.failed_final or self.event_differences) and self.span.passed


# --- the comparison ---


def compare_trajectories(baseline: Trajectory, candidate: Trajectory, tolerances: Tolerances) -> Comparison:
    """Compare ``candidate`` with ``baseline`` (see the module docstring).

    Raises :class:`ComparisonError` if they share no time.
    """
    times, grid = comparison_times(baseline.time_s, candidate.time_s)
    time_tolerance = tolerances[TIME_FIELD]
    span = Span(
        float(baseline.time_s[0]),
        float(baseline.time_s[-1]),
        float(candidate.time_s[0]),
        float(candidate.time_s[-1]),
        len(baseline),
        len(candidate),
        len(times),
        grid,
        time_tolerance,
    )
    fields = []
    for item in FIELDS:
        base_values = aligned_values(baseline, item, times)
        candidate_values = aligned_values(candidate, item, times)
        reference = as_logged(baseline, item, times, base_values)
        fields.append(compare_field(item, times, base_values, candidate_values, tolerances[item.name], reference))
    differences = compare_events(baseline.events, candidate.events, time_tolerance)
    final = tuple(final_value(item, baseline, candidate, tolerances[item.name]) for item in FIELDS)
    events = max(len(baseline.events), len(candidate.events))
    return Comparison(rank_fields(fields), span, differences, events, final)


def comparison_times(baseline_s: np.ndarray, candidate_s: np.ndarray) -> tuple[np.ndarray, str]:
    """The times (s) to compare at, and whose they are (``"baseline"`` or ``"candidate"``).

    The sample times within the common span of the log that has fewer of them there (the baseline's on a
    tie): the finer log is then interpolated, which errs less than interpolating the coarser one.
    """
    start, end = max(baseline_s[0], candidate_s[0]), min(baseline_s[-1], candidate_s[-1])
    if start > end:
        raise ComparisonError(
            f"the logs share no time: the baseline spans {baseline_s[0]:g} to {baseline_s[-1]:g} s, "
            f"the candidate {candidate_s[0]:g} to {candidate_s[-1]:g} s"
        )
    base = baseline_s[(baseline_s >= start) & (baseline_s <= end)]
    other = candidate_s[(candidate_s >= start) & (candidate_s <= end)]
    return (other, "candidate") if len(other) < len(base) else (base, "baseline")


def aligned_values(trajectory: Trajectory, item: Field, times: np.ndarray) -> np.ndarray:
    """``item`` of ``trajectory`` in its log unit at ``times`` (s), interpolated linearly between samples.

    Angles are unwrapped first, so that interpolating across 359 -> 1 deg goes through 0, not 180. A sample
    that is not finite makes the interpolated values next to it non-finite too.
    """
    values = trajectory[item.column] * item.per_si
    if item.is_angle:
        values = unwrap_angles(values)
    source = trajectory.time_s
    if len(source) == len(times) and np.array_equal(source, times):
        return values
    return np.interp(times, source, values)


def as_logged(trajectory: Trajectory, item: Field, times: np.ndarray, aligned: np.ndarray) -> np.ndarray:
    """``aligned`` (:func:`aligned_values` of ``item`` at ``times``) as the log holds it.

    For an angle, the whole turns that unwrapping added are taken off: at a sample time this is the logged value
    itself, between samples the turns of the sample before are taken off. It is the ``|baseline|`` of the rule: a
    heading logged as 10 deg after turning through north scales a relative tolerance by 10 deg, as in the final
    state, not by the 370 deg it was unwrapped to.
    """
    if not item.is_angle:
        return aligned
    logged = trajectory[item.column] * item.per_si
    before = np.clip(np.searchsorted(trajectory.time_s, times, side="right") - 1, 0, len(logged) - 1)
    with np.errstate(invalid="ignore"):  # inf - inf: a value that is not finite has no turns to take off
        turns = aligned - unwrap_angles(logged)[before]
    return np.where(np.isfinite(turns), logged[before] + turns, aligned)


def difference(baseline: np.ndarray, candidate: np.ndarray, *, angle: bool) -> np.ndarray:
    """``candidate - baseline``; angles (deg) wrapped into [-180, 180), the short way round.

    0 where both are non-finite and the same (nan and nan, inf and inf), infinite where only one is finite (or
    they are opposite infinities). An angle's difference is wrapped by whole turns only, so one already within
    [-180, 180) is kept to the last bit (``(d + 180) mod 360 - 180`` rounds 0.001 to 0.0010000000000047748 and
    would fail a difference exactly at a tolerance of 0.001 deg).
    """
    both_finite = np.isfinite(baseline) & np.isfinite(candidate)
    d = np.full(np.shape(baseline), np.inf)
    d[both_finite] = candidate[both_finite] - baseline[both_finite]
    if angle:
        turns = np.floor((d[both_finite] + 180.0) / 360.0)
        d[both_finite] -= 360.0 * turns
    same_non_finite = ~both_finite & ((np.isnan(baseline) & np.isnan(candidate)) | (baseline == candidate))
    d[same_non_finite] = 0.0
    return d


def compare_field(
    item: Field,
    times: np.ndarray,
    baseline: np.ndarray,
    candidate: np.ndarray,
    tolerance: Tolerance,
    logged_baseline: np.ndarray | None = None,
) -> FieldComparison:
    """Statistics of ``candidate - baseline`` of one field at ``times`` (s), against ``tolerance``.

    ``logged_baseline`` is the baseline as logged (:func:`as_logged`; by default ``baseline``), whose size scales
    the relative tolerance.
    """
    size = np.abs(difference(baseline, candidate, angle=item.is_angle))
    logged = baseline if logged_baseline is None else logged_baseline
    reference = np.where(np.isfinite(baseline) & np.isfinite(logged), np.abs(logged), 0.0)
    relative = _ratio(size, reference)
    allowed = np.where(np.isfinite(baseline), tolerance.allowed(reference), tolerance.abs_tol)
    ratio = _ratio(size, allowed)
    worst = int(np.argmax(ratio))
    beyond = np.flatnonzero(size > allowed)
    one_nan = np.flatnonzero(np.isnan(baseline) != np.isnan(candidate))
    nan_in = "" if not len(one_nan) else "candidate" if np.isnan(candidate[one_nan[0]]) else "baseline"
    return FieldComparison(
        field=item.name,
        unit=item.unit,
        tolerance=tolerance,
        max_abs=float(np.max(size)),
        max_rel=float(np.max(relative)),
        rms=root_mean_square(size),
        worst_ratio=float(ratio[worst]),
        worst_time_s=float(times[worst]),
        first_beyond_s=float(times[beyond[0]]) if len(beyond) else None,
        nan_time_s=float(times[one_nan[0]]) if len(one_nan) else None,
        nan_in=nan_in,
    )


def root_mean_square(values: np.ndarray) -> float:
    """sqrt(mean(values^2)); the same scaled by the largest where the squares overflow or underflow.

    Beyond about 1e154 the squares overflow to inf, below about 1e-162 they underflow to 0: the plain formula
    would report an RMS of inf or 0 for differences that are neither.
    """
    with np.errstate(over="ignore", under="ignore"):
        rms = float(np.sqrt(np.mean(np.square(values))))
    scale = float(np.max(np.abs(values))) if len(values) else 0.0
    if (math.isinf(rms) or rms == 0.0) and math.isfinite(scale) and scale > 0.0:
        rms = scale * float(np.sqrt(np.mean(np.square(values / scale))))
    return rms


def _ratio(numerator: np.ndarray, denominator: np.ndarray) -> np.ndarray:
    """``numerator / denominator`` (both >= 0), with x / 0 infinite for x > 0 and 0 / 0 = 0."""
    out = np.where(numerator > 0.0, np.inf, 0.0)
    with np.errstate(over="ignore"):  # 1 / 1e-320 is infinite, as it should be
        np.divide(numerator, denominator, out=out, where=denominator > 0.0)
    return out


# Where each field sits in the model's chain of cause and effect: an input or a parameter changes a force,
# forces sum to resultants, resultants divided by the mass are accelerations, integrated once velocities,
# twice positions. Fields that go beyond tolerance at the same sample are listed in this order, cause first.
_STAGES: dict[str, int] = {
    **dict.fromkeys(("thrust_n", "pitch_rate_degps", "roll_rate_degps", "pitch_deg", "bank_deg"), 0),
    **dict.fromkeys(("heading_deg", "angle_of_attack_deg", "density_kgpm3", "lift_coefficient", "drag_coefficient"), 0),
    **dict.fromkeys(("wind_east_mps", "wind_north_mps", "wind_up_mps"), 0),
    **dict.fromkeys(("lift_n", "drag_n", "weight_n"), 1),
    **dict.fromkeys(("f_vertical_n", "f_forward_n", "f_side_n", "load_factor"), 2),
    **dict.fromkeys(("accel_east_mps2", "accel_north_mps2", "accel_up_mps2"), 3),
    **dict.fromkeys(("velocity_east_mps", "velocity_north_mps", "velocity_up_mps", "speed_mps"), 4),
    **dict.fromkeys(("ground_speed_mps", "airspeed_mps", "track_deg", "flight_path_deg"), 4),
    **dict.fromkeys(("east_m", "north_m", "altitude_m"), 5),
}
UNSTAGED = 6  # a field not in the table above (a column added later) comes after all the others
_FIELD_ORDER = {f.name: i for i, f in enumerate(FIELDS)}  # the last tie-break: the log's order


def field_stage(name: str) -> int:
    """The field's place in the chain input -> force -> resultant -> acceleration -> velocity -> position."""
    return _STAGES.get(name, UNSTAGED)


def rank_fields(fields: Sequence[FieldComparison]) -> tuple[FieldComparison, ...]:
    """Fields worst first: those beyond tolerance in the order they went beyond it, then those within it.

    Beyond tolerance: earliest ``first_beyond_s`` first; at the same time, cause before effect
    (:func:`field_stage`), then the larger ``worst_ratio``. Within tolerance: the larger ``worst_ratio`` first.

    Why not simply the largest ratio first: in this model every change ends up in the altitude (its vertical
    motion is undamped, so an unbalanced force of 1 N grows into metres), and the integrated fields
    (positions, then velocities) always have the largest ratios. The field that departs first is the one
    nearest the cause: a heavier aircraft shows first in ``weight_n``, more drag in ``drag_n``, a moved
    control in that control's input. The largest ratio is kept as :attr:`Comparison.largest`.
    """

    def key(f: FieldComparison) -> tuple[bool, float, int, float, int]:
        onset = math.inf if f.first_beyond_s is None else f.first_beyond_s
        stage = field_stage(f.field) if not f.passed else 0
        return (f.passed, onset, stage, -f.worst_ratio, _FIELD_ORDER.get(f.field, len(_FIELD_ORDER)))

    return tuple(sorted(fields, key=key))


def final_value(item: Field, baseline: Trajectory, candidate: Trajectory, tolerance: Tolerance) -> FinalValue:
    """``item`` at each log's last sample (its own final state, even if the spans differ) and whether they agree."""
    base = np.array([baseline[item.column][-1] * item.per_si])
    other = np.array([candidate[item.column][-1] * item.per_si])
    d = difference(base, other, angle=item.is_angle)
    allowed = tolerance.allowed(base) if np.isfinite(base[0]) else np.array([tolerance.abs_tol])
    return FinalValue(item.name, item.unit, float(base[0]), float(other[0]), float(d[0]), bool(abs(d[0]) <= allowed[0]))


def compare_events(
    baseline: Sequence[Event], candidate: Sequence[Event], tolerance: Tolerance
) -> tuple[EventDifference, ...]:
    """The events that differ, in time order.

    The events of each kind are aligned in time order (:func:`align_events`), so an event more or less shows
    as that one event, not as a shift of all that follow, and an event at another time (beyond ``tolerance``,
    s) as moved. Texts are not compared: they quote rounded values (a contact speed) that may differ within tolerance.
    """
    found: list[EventDifference] = []
    for kind in dict.fromkeys(e.kind for e in (*baseline, *candidate)):
        ours = [e for e in baseline if e.kind == kind]
        theirs = [e for e in candidate if e.kind == kind]
        for b, c in align_events(ours, theirs, tolerance):
            if b is None and c is not None:
                found.append(EventDifference(kind, None, c.time_s, c.text))
            elif c is None and b is not None:
                found.append(EventDifference(kind, b.time_s, None, b.text))
            elif b is not None and c is not None and not times_agree(b.time_s, c.time_s, tolerance):
                found.append(EventDifference(kind, b.time_s, c.time_s, c.text))
    return tuple(sorted(found, key=_event_time))


Pair = tuple[Event | None, Event | None]

# Cells of the exact alignment of two event lists (the product of their lengths): each costs about 1.4 us and 40 B
# in Python, so 250,000 are 0.4 s and 10 MB; 10,000 differing events each (a script of 10,000 commands) took 2 min
# and 3.9 GB, past any --max-memory, before events were aligned in time order beyond this.
MAX_ALIGNED_CELLS = 250_000


def align_events(baseline: Sequence[Event], candidate: Sequence[Event], tolerance: Tolerance) -> list[Pair]:
    """Pairs of events (of one kind) matched in order, None for an event without a match in the other log.

    The alignment with the fewest differences (an edit distance: an event missing, extra or at a time more
    beyond ``tolerance`` (s) counts one), preferring to pair events over leaving them unmatched. Its cost is the
    product of the two counts: beyond :data:`MAX_ALIGNED_CELLS`, the events that agree at the start and at the end
    are paired first (an alignment with the fewest differences pairs them), and what is left between them, if it
    is still beyond, is paired in time order (:func:`_aligned_in_order`).
    """
    n, m = len(baseline), len(candidate)
    if n * m <= MAX_ALIGNED_CELLS:
        return _fewest_differences(baseline, candidate, tolerance)
    start = 0
    while start < min(n, m) and times_agree(baseline[start].time_s, candidate[start].time_s, tolerance):
        start += 1
    end = 0
    while end < min(n, m) - start and times_agree(baseline[-1 - end].time_s, candidate[-1 - end].time_s, tolerance):
        end += 1
    ours, theirs = baseline[start : n - end], candidate[start : m - end]
    align = _fewest_differences if len(ours) * len(theirs) <= MAX_ALIGNED_CELLS else _aligned_in_order
    head = zip(baseline[:start], candidate[:start], strict=True)
    tail = zip(baseline[n - end :], candidate[m - end :], strict=True)
    return [*head, *align(ours, theirs, tolerance), *tail]


def _fewest_differences(baseline: Sequence[Event], candidate: Sequence[Event], tolerance: Tolerance) -> list[Pair]:
    """:func:`align_events` by the edit distance, over every pair of the two lists (their product of steps)."""
    n, m = len(baseline), len(candidate)
    cost = [[i + j if i == 0 or j == 0 else 0 for j in range(m + 1)] for i in range(n + 1)]
    for i in range(1, n + 1):
        for j in range(1, m + 1):
            moved = 0 if times_agree(baseline[i - 1].time_s, candidate[j - 1].time_s, tolerance) else 1
            cost[i][j] = min(cost[i - 1][j - 1] + moved, cost[i - 1][j] + 1, cost[i][j - 1] + 1)
    pairs: list[Pair] = []
    i, j = n, m
    while i or j:
        moved = 1
        if i and j:
            moved = 0 if times_agree(baseline[i - 1].time_s, candidate[j - 1].time_s, tolerance) else 1
        if i and j and cost[i][j] == cost[i - 1][j - 1] + moved:
            pairs.append((baseline[i - 1], candidate[j - 1]))
            i, j = i - 1, j - 1
        elif i and cost[i][j] == cost[i - 1][j] + 1:
            pairs.append((baseline[i - 1], None))
            i -= 1
        else:
            pairs.append((None, candidate[j - 1]))
            j -= 1
    return pairs[::-1]


def _aligned_in_order(baseline: Sequence[Event], candidate: Sequence[Event], tolerance: Tolerance) -> list[Pair]:
    """:func:`align_events` in one pass in time order (steps: the sum of the two counts).

    An event pairs with the other log's next one where their times agree; the events between two such pairs are
    paired in order, as moved, and those left over are unmatched.
    """
    pairs: list[Pair] = []
    ours: list[Event] = []
    theirs: list[Event] = []
    i = j = 0
    while i < len(baseline) and j < len(candidate):
        if times_agree(baseline[i].time_s, candidate[j].time_s, tolerance):
            pairs += [*itertools.zip_longest(ours, theirs), (baseline[i], candidate[j])]
            ours, theirs = [], []
            i, j = i + 1, j + 1
        elif baseline[i].time_s < candidate[j].time_s:
            ours.append(baseline[i])
            i += 1
        else:
            theirs.append(candidate[j])
            j += 1
    return pairs + list(itertools.zip_longest([*ours, *baseline[i:]], [*theirs, *candidate[j:]]))


def times_agree(baseline_s: float, candidate_s: float, tolerance: Tolerance) -> bool:
    """Whether two times (s) agree: ``|candidate - baseline| <= abs + rel * |baseline|``."""
    return abs(candidate_s - baseline_s) <= tolerance.abs_tol + tolerance.rel_tol * abs(baseline_s)


def _event_time(item: EventDifference) -> float:
    times = [t for t in (item.baseline_time_s, item.candidate_time_s) if t is not None]
    return min(times)


# --- rendering: the table, JSON and JUnit testcases ---


def _number(value: float) -> str:
    """A statistic for the table: 4 significant digits, ``inf`` for infinity."""
    return f"{value:.4g}"


def _statistic(f: FieldComparison, value: float) -> str:
    """A statistic of ``f`` for the table: ``nan`` where a value of one log is NaN (the difference is none)."""
    return "nan" if f.nan_time_s is not None else _number(value)


def ratio_text(f: FieldComparison) -> str:
    """``f``'s worst ratio to its tolerance: 4 significant digits, more where a field beyond it would read 1.

    A field beyond its tolerance has a ratio above 1 (the rounded division of a larger number by a smaller one
    is at least the float after 1), so it is given the fewest digits, from 4 to 17 (every float's own), that
    read above 1: ``1.00004``, ``1.0000000000000002``. A field within reads at most 1. ``nan`` where a value of
    one log is NaN.
    """
    if f.nan_time_s is not None:
        return "nan"
    for digits in range(4, 17):
        text = f"{f.worst_ratio:.{digits}g}"
        if f.passed or float(text) > 1.0:
            return text
    return f"{f.worst_ratio:.17g}"


def describe_nan(f: FieldComparison) -> str:
    """``the candidate is NaN at t = 5 s`` (a null in the log, or interpolated next to one)."""
    return f"the {f.nan_in} is NaN at t = {f.nan_time_s:.6g} s"


_HEADER = ("field", "unit", "max |Δ|", "max |Δ|/|b|", "RMS Δ", "abs tol", "rel tol", "worst Δ/tol", "first beyond", "")


def format_table(comparison: Comparison) -> str:
    """The fields worst first as an aligned table, then lines for the span, events, final state and verdict."""
    rows = [_HEADER]
    for f in comparison.fields:
        first = "-" if f.first_beyond_s is None else f"{f.first_beyond_s:.6g} s"
        max_abs, abs_tol = _largest_and_tolerance(f)
        rows.append(
            (
                f.field,
                f.unit,
                max_abs,
                _statistic(f, f.max_rel),
                _statistic(f, f.rms),
                abs_tol,
                as_given(f.tolerance.rel_tol, 6),
                ratio_text(f),
                first,
                "ok" if f.passed else "FAIL",
            )
        )
    widths = [max(len(row[i]) for row in rows) for i in range(len(_HEADER))]
    left = {0, 1}
    lines = [_table_row(row, widths, left) for row in rows]
    lines += ["", f"span    {describe_span(comparison.span)}"]
    lines += [f"events  {line}" for line in describe_events(comparison)]
    lines += [f"final   {describe_final(comparison)}"]
    lines += [f"result  {verdict(comparison)}"]
    return "\n".join(lines)


def _largest_and_tolerance(f: FieldComparison) -> tuple[str, str]:
    """The table's ``max |Δ|`` (4 significant figures) and ``abs tol`` (as given) of ``f``.

    Without a relative part the largest difference is what is checked against the absolute tolerance: both are
    then given the figures that put each on its side of the other (:func:`~flightsim_cli.limits.digits_beside`),
    so that a field beyond ``9.999999999999`` by a difference of 10 never reads ``10`` beside ``10``.
    """
    tolerance = f.tolerance
    if tolerance.rel_tol or f.nan_time_s is not None or not math.isfinite(f.max_abs):
        return _statistic(f, f.max_abs), as_given(tolerance.abs_tol, 6)
    side = 1 if not f.passed else side_of(f.max_abs, tolerance.abs_tol)
    digits, band_digits = digits_beside(f.max_abs, tolerance.abs_tol, 4, 6, side)
    return f"{f.max_abs:.{digits}g}", as_given(tolerance.abs_tol, band_digits)


def _table_row(cells: Sequence[str], widths: Sequence[int], left: set[int]) -> str:
    """Cells padded to ``widths``: the columns in ``left`` left-aligned, the others (numbers) right-aligned."""
    padded = (c.ljust(w) if i in left else c.rjust(w) for i, (c, w) in enumerate(zip(cells, widths, strict=True)))
    return "  ".join(padded).rstrip()


def describe_span(span: Span) -> str:
    """The spans, and which times were compared."""
    compared = (
        f"compared at {span.compared_times} times from {span.start_s:.6g} to {span.end_s:.6g} s "
        f"(the {span.grid}'s samples)"
    )
    if span.passed:
        return f"same: {span.baseline_start_s:.6g} to {span.baseline_end_s:.6g} s; {compared}"
    tolerance = span.time_tolerance.describe("s")
    return (
        f"DIFFERS: the baseline spans {span.baseline_start_s:.6g} to {span.baseline_end_s:.6g} s, the candidate "
        f"{span.candidate_start_s:.6g} to {span.candidate_end_s:.6g} s (tolerance {tolerance}); {compared}"
    )


def describe_events(comparison: Comparison) -> list[str]:
    """One line if the events match, else a line per difference."""
    if not comparison.event_differences:
        within = comparison.span.time_tolerance.describe("s")
        return [f"same: {comparison.events_compared} events, times within {within}"]
    return [f"DIFFER: {one_line(d.describe())}" for d in comparison.event_differences]  # a log's text: no ESC


def describe_final(comparison: Comparison) -> str:
    """Whether the final states agree; if not, the first few fields that differ."""
    failed = comparison.failed_final
    if not failed:
        return "same: every field within tolerance at each log's last sample"
    tolerances = {f.field: f.tolerance for f in comparison.fields}
    shown = "; ".join(
        f"{f.field} {f.baseline:.6g} -> {f.candidate:.6g} {f.unit} (Δ {difference_text(f, tolerances[f.field])})"
        for f in failed[:3]
    )
    more = f"; and {len(failed) - 3} more" if len(failed) > 3 else ""
    return f"DIFFERS in {len(failed)} fields: {shown}{more}"


def verdict(comparison: Comparison) -> str:
    """``PASS: ...`` or ``FAIL: ...`` with what failed: the first field beyond tolerance and the largest."""
    if comparison.passed:
        closest = comparison.fields[0]
        detail = "no differences" if closest.worst_ratio == 0.0 else f"closest {describe_worst(closest)}"
        return f"PASS: all {len(comparison.fields)} fields within tolerance ({detail})"
    parts = []
    failed = comparison.failed_fields
    if failed:
        count = f"{len(failed)} of {len(comparison.fields)} fields"
        parts.append(f"{count} beyond tolerance, first {describe_worst(failed[0])}")
        if comparison.largest is not failed[0]:
            parts.append(f"largest {describe_worst(comparison.largest)}")
    if not comparison.span.passed:
        parts.append("the spans differ")
    if comparison.event_differences:
        count = len(comparison.event_differences)
        parts.append(f"{count} event difference{'s' if count > 1 else ''}")
    if comparison.failed_final:
        parts.append(f"the final state differs in {len(comparison.failed_final)} fields")
    return "FAIL: " + "; ".join(parts)


def describe_worst(f: FieldComparison) -> str:
    """``altitude_m: max |Δ| 3.2 m, 290x its tolerance, first beyond at t = 12.35 s``.

    Where a value of one log is NaN: ``altitude_m: the candidate is NaN at t = 5 s, first beyond at t = 5 s``.
    """
    if f.nan_time_s is not None:
        text = f"{f.field}: {describe_nan(f)}"
    else:
        text = f"{f.field}: max |Δ| {_number(f.max_abs)} {f.unit}, {_times_tolerance(f)}"
    return text + (f", first beyond at t = {f.first_beyond_s:.6g} s" if f.first_beyond_s is not None else "")


def _times_tolerance(f: FieldComparison) -> str:
    """``290x its tolerance``; for a tolerance of 0 (or one the difference is beyond any float's ratio to) no ratio.

    It read ``infx its tolerance``.
    """
    if not math.isinf(f.worst_ratio):
        return f"{ratio_text(f)}x its tolerance"
    if f.tolerance.abs_tol == 0.0 and f.tolerance.rel_tol == 0.0:
        return "beyond its tolerance of 0"
    return f"more than {sys.float_info.max:.3g}x its tolerance"


def difference_text(final: FinalValue, tolerance: Tolerance) -> str:
    """The final values' difference as the table shows it: ``+0.5``, ``nan`` where one of them is NaN.

    4 significant figures, or those that set it apart from its ``tolerance`` (:func:`final_band`).
    """
    if math.isnan(final.baseline) != math.isnan(final.candidate):
        return "nan"
    return f"{final.difference:+.{_final_digits(final, tolerance)[0]}g}"


def _final_band(final: FinalValue, tolerance: Tolerance) -> float:
    """The largest final difference that passes: ``abs + rel * |baseline|`` (abs alone for a baseline not finite)."""
    if not math.isfinite(final.baseline):
        return tolerance.abs_tol
    return float(tolerance.allowed(np.array([final.baseline]))[0])


def _final_digits(final: FinalValue, tolerance: Tolerance) -> tuple[int, int]:
    """The figures of a final difference (4) and of its band (6), more where they would not read apart."""
    band = _final_band(final, tolerance)
    side = 1 if not final.passed else side_of(abs(final.difference), band)
    return digits_beside(final.difference, band, 4, 6, side)


def final_band(final: FinalValue, tolerance: Tolerance) -> str:
    """The tolerance of a final value as given; with a relative part, its total at this baseline beside it.

    ``10 N``, ``9.999999999999 N`` beside a difference of 10, ``0.1 N + 1e-06·|baseline| (0.1015 N)``.
    """
    band = _final_band(final, tolerance)
    band_digits = _final_digits(final, tolerance)[1]
    unit = f" {final.unit}" if final.unit != "1" else ""
    if tolerance.rel_tol and math.isfinite(final.baseline):
        return f"{tolerance.describe(final.unit)} ({band:.{band_digits}g}{unit})"
    return f"{as_given(band, band_digits)}{unit}"


def _json_number(value: float | None) -> float | None:
    """JSON has no infinity or NaN: those are written as null."""
    return value if value is not None and math.isfinite(value) else None


def comparison_dict(comparison: Comparison) -> dict[str, Any]:
    """The comparison as JSON-ready data (fields worst first; non-finite numbers as null)."""
    span = comparison.span
    return {
        "passed": comparison.passed,
        "rule": TOLERANCE_RULE,
        "span": {
            "passed": span.passed,
            "baseline_s": [span.baseline_start_s, span.baseline_end_s],
            "candidate_s": [span.candidate_start_s, span.candidate_end_s],
            "compared_s": [span.start_s, span.end_s],
            "baseline_samples": span.baseline_samples,
            "candidate_samples": span.candidate_samples,
            "compared_times": span.compared_times,
            "compared_at": span.grid,
            "abs_tolerance_s": span.time_tolerance.abs_tol,
            "rel_tolerance": span.time_tolerance.rel_tol,
        },
        "events": {
            "passed": not comparison.event_differences,
            "compared": comparison.events_compared,
            "differences": [
                {
                    "kind": d.kind,
                    "baseline_time_s": d.baseline_time_s,
                    "candidate_time_s": d.candidate_time_s,
                    "text": d.text,
                }
                for d in comparison.event_differences
            ],
        },
        "fields": [
            {
                "field": f.field,
                "unit": f.unit,
                "passed": f.passed,
                "abs_tolerance": f.tolerance.abs_tol,
                "rel_tolerance": f.tolerance.rel_tol,
                "max_abs_difference": _json_number(f.max_abs),
                "max_rel_difference": _json_number(f.max_rel),
                "rms_difference": _json_number(f.rms),
                "worst_ratio": _json_number(f.worst_ratio),
                "worst_time_s": f.worst_time_s,
                "first_beyond_s": f.first_beyond_s,
            }
            for f in comparison.fields
        ],
        "final": [
            {
                "field": f.field,
                "unit": f.unit,
                "passed": f.passed,
                "baseline": _json_number(f.baseline),
                "candidate": _json_number(f.candidate),
                "difference": _json_number(f.difference),
            }
            for f in comparison.final
        ],
    }


def junit_cases(comparison: Comparison, classname: str) -> list[JunitCase]:
    """A JUnit testcase per compared figure: each field (in log order), the span, the events, each final value.

    A testcase beyond tolerance is a failure whose one-line message names the figure, its difference and the
    tolerance it exceeds; its text (or a passing testcase's ``system-out``) gives the statistics.
    """
    by_field = {f.field: f for f in comparison.fields}
    cases = []
    for item in FIELDS:
        f = by_field[item.name]
        text = (
            f"{describe_nan(f)}; tolerance {f.tolerance.describe(f.unit)}"
            if f.nan_time_s is not None
            else f"max |Δ| {f.max_abs:.6g} {f.unit}, max rel {f.max_rel:.6g}, RMS {f.rms:.6g} {f.unit}; tolerance "
            f"{f.tolerance.describe(f.unit)}; worst {ratio_text(f)}x at t = {f.worst_time_s:.6g} s"
        )
        failure = None if f.passed else f"{describe_worst(f)} (tolerance {f.tolerance.describe(f.unit)})"
        cases.append(_case(item.name, classname, failure, text))
    span = comparison.span
    cases.append(_case("span", classname, None if span.passed else describe_span(span), describe_span(span)))
    events = describe_events(comparison)
    tolerance = span.time_tolerance.describe("s")
    first_event = f"{events[0]} (time tolerance {tolerance})" if comparison.event_differences else None
    cases.append(_case("events", classname, first_event, "\n".join(events)))
    for final in comparison.final:
        tolerance = by_field[final.field].tolerance
        text = (
            f"final {final.field}: baseline {final.baseline:.6g}, candidate {final.candidate:.6g} {final.unit} "
            f"(Δ {difference_text(final, tolerance)}), tolerance {final_band(final, tolerance)}"
        )
        cases.append(_case(f"final_state.{final.field}", classname, None if final.passed else text, text))
    return cases


def _case(name: str, classname: str, failure: str | None, text: str) -> JunitCase:
    """A testcase that passed (``failure`` None) or failed beyond tolerance with that one-line message."""
    if failure is None:
        return JunitCase(name, classname, text=text)
    return JunitCase(name, classname, "failure", failure, text, "beyond_tolerance")
