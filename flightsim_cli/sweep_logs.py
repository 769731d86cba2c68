"""``flightsim sweep --logs``: the runs that get a scenario file and a log of their own, by number or by figure.

``--logs`` is a comma-separated list of items, each one of:

* a run number: ``17``;
* ``min:COLUMN`` or ``max:COLUMN``: the run with the smallest or the largest value of a numeric column of the
  table (``run``, a varied field as the sweep file writes it, or a figure such as ``final_altitude_m``), the first
  in run order on a tie. A run without that value (a diverged run's empty figures) is passed over;
* ``COLUMN=VALUE``: every run whose column holds VALUE (``termination=ground_contact``); a number matches when
  it is the same float (``initial.speed=46`` matches 46.0), text when it is the same text.

The items are checked before anything flies. The runs they name are known once the table is complete (a
number at once): taken in the order the items are written, each run once, at most ``--max-logs`` of them.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

from flightsim_cli.sweep import SweepTable

PickKind = Literal["min", "max", "equals"]


class LogsError(ValueError):
    """An item of ``--logs`` that names no run or column; the message says which and why."""


@dataclass(frozen=True)
class Pick:
    """An item that chooses runs from the table: ``min:COLUMN``, ``max:COLUMN`` or ``COLUMN=VALUE``."""

    text: str  # as written
    kind: PickKind
    column: str
    value: str = ""  # what COLUMN=VALUE compares with


LogItem = int | Pick


def parse_logs(text: str, columns: Sequence[str], numeric: Sequence[str], run_count: int) -> list[LogItem]:
    """The items of ``--logs`` ``text``, checked against the table's ``columns`` (``numeric``: those of numbers).

    Raises :class:`LogsError` naming the first item that is not a run of the sweep's ``run_count``, not a
    column, or asks for the extreme of a column of text, and for a ``text`` of no item at all (``''``, ``','``:
    it would write no log, silently). An empty item between commas is passed over.
    """
    items: list[LogItem] = []
    for item in filter(None, (part.strip() for part in text.split(","))):
        parsed = _item(item, columns, numeric, run_count)
        if parsed not in items:
            items.append(parsed)
    if not items:
        raise LogsError("names no run: give run numbers, min:COLUMN, max:COLUMN or COLUMN=VALUE (e.g. 0,17)")
    return items


def _item(item: str, columns: Sequence[str], numeric: Sequence[str], run_count: int) -> LogItem:
    if item.isascii() and item.isdigit():  # not "²": a digit to str.isdigit, not to int()
        if int(item) >= run_count:
            raise LogsError(f"{item!r} is not a run of this sweep (0 to {run_count - 1})")
        return int(item)
    kind, column, value = _split(item)
    if kind is None:
        raise LogsError(
            f"{item!r} is not a run of this sweep (0 to {run_count - 1}), nor min:COLUMN, max:COLUMN or COLUMN=VALUE"
        )
    if column not in columns:
        close = difflib.get_close_matches(column, columns, n=1, cutoff=0.6)
        hint = f"; did you mean {close[0]!r}?" if close else f"; the columns are {', '.join(columns)}"
        raise LogsError(f"{column!r} is not a column of the table{hint}")
    if kind != "equals" and column not in numeric:
        raise LogsError(f"{column!r} holds text, not numbers, for {kind}: to choose by it, write {column}=VALUE")
    return Pick(item, kind, column, value)


def _split(item: str) -> tuple[PickKind | None, str, str]:
    """(kind, column, value) of an item that picks runs; kind None for anything else."""
    for kind in ("min", "max"):
        if item.startswith(f"{kind}:"):
            return kind, item[len(kind) + 1 :].strip(), ""
    if "=" in item:
        column, value = item.split("=", 1)
        return "equals", column.strip(), value.strip()
    return None, "", ""


def numbered_runs(items: Sequence[LogItem]) -> list[int]:
    """The runs the items name by number, known before anything flies."""
    return [item for item in items if isinstance(item, int)]


def chosen_runs(items: Sequence[LogItem], table: SweepTable) -> list[int]:
    """Every run the items name, in their order, each once: the numbers, and the picks' runs in ``table``."""
    runs: list[int] = []
    for item in items:
        for run in [item] if isinstance(item, int) else picked(item, table):
            if run not in runs:
                runs.append(run)
    return runs


def unmatched(items: Sequence[LogItem], table: SweepTable) -> list[str]:
    """Why each pick of ``items`` chooses no run of ``table`` (a phrase after the pick), for a note to the user.

    Not an error: ``termination=diverged`` choosing nothing is good news.
    """
    notes = []
    for item in items:
        if isinstance(item, Pick) and not picked(item, table):
            if item.kind == "equals":
                notes.append(f"{item.text!r}: no run has {item.column} = {item.value}")
            else:
                notes.append(f"{item.text!r}: no run has a number in {item.column}")
    return notes


def picked(pick: Pick, table: SweepTable) -> list[int]:
    """The runs of ``table`` that ``pick`` chooses (none if no run has a number in its column)."""
    pairs = list(zip(table.column("run"), table.column(pick.column), strict=True))
    if pick.kind == "equals":
        return [run for run, value in pairs if matches(value, pick.value)]
    numbers = [(run, value) for run, value in pairs if _is_number(value) and not _is_nan(value)]
    if not numbers:  # (compared as they are: an int beyond the largest float has no float)
        return []
    best = (min if pick.kind == "min" else max)(value for _, value in numbers)
    return [next(run for run, value in numbers if value == best)]


def matches(value: Any, written: str) -> bool:
    """Whether a table's ``value`` is what ``written`` says: the same float for a number, else the same text.

    A boolean (``outputs.log: [true, false]``) is ``true`` or ``false`` in any case: the sweep file writes
    ``true``, the CSV ``True``.
    """
    if isinstance(value, bool):
        return written.lower() == str(value).lower()
    if _is_number(value):
        return _number(written) == value  # Python compares an int and a float exactly, whatever their size
    return ("" if value is None else str(value)) == written


def _number(written: str) -> int | float | None:
    """``written`` as a whole number (``46``, of any size) or a float (``46.0``, ``1e3``); None if it is neither."""
    for kind in (int, float):
        try:
            return kind(written)
        except ValueError:
            continue
    return None


def _is_nan(value: int | float) -> bool:
    """Whether a number of the table is NaN (an int never is, however large: math.isnan cannot take it)."""
    return isinstance(value, float) and math.isnan(value)


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)
