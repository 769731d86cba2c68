"""The blocks a command writes into a README between two marker lines (the benchmark's, the validation tables).

Only the standard library: ``python -m flightsim_cli.benchmark`` imports this at its top.
"""

from __future__ import annotations


def block_parts(text: str, start: str, end: str, where: str) -> tuple[str, str, str]:
    """``text`` in three: what comes before ``start``, what lies between ``start`` and ``end``, what follows ``end``.

    The markers are matched as given (a newline one ends with is part of it) and are in none of the three parts:
    ``before + start + block + end + after`` is ``text`` again, with ``block`` in place of the old. Checks that
    ``text`` holds ``start`` exactly once and ``end`` exactly once, after it; raises :class:`SystemExit` otherwise:
    ``WHERE: needs one START and after it one END`` (``where`` names the README, the markers are stripped).
    """
    first, last = text.find(start), text.find(end)
    if text.count(start) != 1 or text.count(end) != 1 or last < first + len(start):
        raise SystemExit(f"{where}: needs one {start.strip()} and after it one {end.strip()}")
    return text[:first], text[first + len(start) : last], text[last + len(end) :]
