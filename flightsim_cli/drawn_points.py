"""The points of a long line that a figure needs to draw it as the whole line draws at its resolution.

A 10-minute flight logged at 100 Hz has 60,000 samples a line, a 6-hour one 2.16 million, where a panel of
the report figure is some 640 pixels wide. matplotlib simplifies a path as it draws it, but only after it has
converted, transformed and clipped every point of it, for each of the figure's lines: most of the figure's
cost for a long flight. These functions keep, from points in the order they are drawn, only those that
decide what is drawn at a resolution finer than the figure's pixels:

* :func:`column_envelope`, for a line over an axis that grows (time, the distance flown): of each run of
  consecutive points within one of ``columns`` equal columns of its x range, the first, the lowest, the
  highest and the last point, in their order. The kept points reach the run's extremes, and the line still
  leaves one run and enters the next at the same points, so it covers what the whole line covers in each
  column;
* :func:`cell_runs`, for a path in the plane (the ground track): of each run of consecutive points within
  one cell of a grid, the first and the last. A run's segments all lie in its cell, and so does the one
  segment kept in their place.

Both keep every non-finite point (a NaN breaks a line where a heading wraps) and the points on either side of
it, and return the points as they came (the same objects) when there are too few to thin. Pure numpy, no
matplotlib: ``tests/test_drawn_points.py`` checks what they keep, and that a figure drawn from what they keep
inks the pixels the whole line's figure inks, to within one pixel (the shades of antialiasing differ).
"""

from __future__ import annotations

import math

import numpy as np


def column_envelope(x: np.ndarray, y: np.ndarray, columns: int) -> tuple[np.ndarray, np.ndarray]:
    """The points of the line (x, y) that draw it as the whole line draws, in ``columns`` columns of its x range.

    Of each run of consecutive points in one of ``columns`` equal columns of the finite x range: its first,
    lowest, highest and last point, in the line's order; every non-finite point and its neighbours are kept.
    It thins a line over a growing x (time), whose runs are long. Lines of at most 4 ``columns`` points are
    returned as they are.
    """
    if len(x) <= 4 * columns:
        return x, y
    finite = np.isfinite(x) & np.isfinite(y)
    if not finite.any():
        return x, y
    starts = _group_starts(_cell_index(x, finite, columns), finite)
    keep = _ends_and_extremes(y, finite, starts)
    return x[keep], y[keep]


def cell_runs(x: np.ndarray, y: np.ndarray, cells: int) -> tuple[np.ndarray, np.ndarray]:
    """The points of the path (x, y) that draw it as the whole path draws on a grid of ``cells`` by ``cells``.

    The grid spans the finite points' x and y ranges, each in ``cells`` equal parts (a figure that shows the
    path at equal scale gives the wider range its width, so its pixels are at least as large as these cells
    when ``cells`` is at least its width in pixels). Of each run of consecutive points in one cell, the first
    and the last are kept; every non-finite point and its neighbours too. Paths of at most 2 ``cells`` points
    are returned as they are.
    """
    if len(x) <= 2 * cells:
        return x, y
    finite = np.isfinite(x) & np.isfinite(y)
    if not finite.any():
        return x, y
    cell = _cell_index(x, finite, cells) * (cells + 1) + _cell_index(y, finite, cells)
    starts = _group_starts(cell, finite)
    keep = np.zeros(len(x), dtype=bool)
    keep[starts] = True
    keep[np.append(starts[1:], len(x)) - 1] = True
    kept = np.flatnonzero(keep)
    return x[kept], y[kept]


def _cell_index(values: np.ndarray, finite: np.ndarray, cells: int) -> np.ndarray:
    """Which of ``cells`` equal parts of the finite values' range each value is in (0 where not finite).

    A range wider than the largest float (-1e308 to 1e308) is measured in quarters, which do not overflow.
    """
    low, high = float(np.min(values[finite])), float(np.max(values[finite]))
    if high == low:
        return np.zeros(len(values), dtype=np.int64)
    scale = 1.0 if math.isfinite(high - low) else 0.25
    offset = np.where(finite, values, low) * scale - low * scale
    scaled = np.floor(offset / (high * scale - low * scale) * cells)
    return np.minimum(scaled, cells - 1).astype(np.int64)


def _group_starts(key: np.ndarray, finite: np.ndarray) -> np.ndarray:
    """Where each group of consecutive points begins: a new key, or a non-finite point or the one after it."""
    new = np.ones(len(key), dtype=bool)
    new[1:] = (key[1:] != key[:-1]) | ~finite[1:] | ~finite[:-1]
    return np.flatnonzero(new)


def _ends_and_extremes(y: np.ndarray, finite: np.ndarray, starts: np.ndarray) -> np.ndarray:
    """The indices, in order, of each group's first and last point and of its first lowest and highest one.

    A group holding a non-finite point holds only it (:func:`_group_starts`), and is kept as it is.
    """
    counts = np.diff(np.append(starts, len(y)))
    values = np.where(finite, y, 0.0)
    keep = np.zeros(len(y), dtype=bool)
    keep[starts] = True
    keep[starts + counts - 1] = True
    for extreme in (np.minimum, np.maximum):
        at = np.flatnonzero(values == np.repeat(extreme.reduceat(values, starts), counts))
        group = np.searchsorted(starts, at, side="right")  # 1 + the group of each point at its group's extreme
        keep[at[np.r_[True, group[1:] != group[:-1]]]] = True  # the first of each group's
    return np.flatnonzero(keep)
