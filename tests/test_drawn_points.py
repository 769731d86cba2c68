"""Thinning long lines for figures: what is kept, and that the figure of what is kept is the whole line's figure.

The figures are compared by their ink: the pixels darker than mid-grey. Agg's antialiasing of thousands of
overlapping segments differs from that of the few that replace them, in shade, so equal bytes are not the
test; a pixel inked in one figure and more than one pixel away from any ink in the other would be.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from PIL import Image
from test_plotting import fly

from flightsim_cli import plotting
from flightsim_cli.drawn_points import cell_runs, column_envelope


def random_walk(n: int, seed: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """A noisy line over time: the worst case for thinning, a new extreme almost every sample."""
    rng = np.random.default_rng(seed)
    time_s = np.linspace(0.0, 600.0, n)
    return time_s, np.cumsum(rng.normal(size=n)) + 30.0 * np.sin(time_s / 20.0) + 5.0 * rng.normal(size=n)


def columns_of(x: np.ndarray, low: float, high: float, columns: int) -> np.ndarray:
    return np.minimum(np.floor((x - low) / (high - low) * columns), columns - 1).astype(int)


def test_a_lines_envelope_keeps_each_columns_first_last_lowest_and_highest_point_in_order() -> None:
    time_s, y = random_walk(200_000)
    columns = 700
    x_kept, y_kept = column_envelope(time_s, y, columns)
    index = np.searchsorted(time_s, x_kept)
    assert np.array_equal(time_s[index], x_kept)  # points of the line, in its order (time grows strictly)
    assert np.array_equal(y[index], y_kept)
    assert np.all(np.diff(index) > 0)
    assert len(x_kept) <= 4 * columns
    whole, kept = columns_of(time_s, 0.0, 600.0, columns), columns_of(x_kept, 0.0, 600.0, columns)
    for column in (0, 1, 350, 698, 699):
        in_column = np.flatnonzero(whole == column)
        assert set(index[kept == column]) >= {in_column[0], in_column[-1]}
        assert y_kept[kept == column].min() == y[in_column].min()
        assert y_kept[kept == column].max() == y[in_column].max()
    assert index[0] == 0
    assert index[-1] == len(time_s) - 1


def test_a_line_of_few_points_for_its_columns_is_returned_as_it_is() -> None:
    time_s, y = random_walk(400)
    assert all(a is b for a, b in zip(column_envelope(time_s, y, 100), (time_s, y), strict=True))
    assert all(a is b for a, b in zip(cell_runs(time_s, y, 200), (time_s, y), strict=True))
    thinned, _ = column_envelope(time_s, y, 99)  # 400 points are more than 4 points in each of 99 columns
    assert len(thinned) < 400


def test_a_non_finite_point_is_kept_with_its_neighbours_and_breaks_the_line() -> None:
    time_s, y = random_walk(50_000)
    y[[1000, 1001, 30_000]] = np.nan
    y[20_000] = np.inf
    x_kept, y_kept = column_envelope(time_s, y, 50)
    index = np.searchsorted(time_s, x_kept)
    assert {999, 1000, 1001, 1002, 19_999, 20_000, 20_001, 29_999, 30_000, 30_001} <= set(index)
    assert np.isnan(y_kept).sum() == 3
    assert np.isinf(y_kept).sum() == 1
    nothing = np.full(50_000, np.nan)
    assert column_envelope(time_s, nothing, 50)[1] is nothing


def test_a_line_at_one_time_keeps_its_ends_and_extremes() -> None:
    x = np.full(1000, 5.0)
    y = np.sin(np.arange(1000.0))
    x_kept, y_kept = column_envelope(x, y, 10)
    assert list(y_kept) == [y[i] for i in sorted({0, 999, int(np.argmin(y)), int(np.argmax(y))})]
    assert np.all(x_kept == 5.0)


def test_a_paths_runs_in_one_cell_are_kept_as_their_ends() -> None:
    angle = np.linspace(0.0, 6.0 * np.pi, 300_000)  # three laps of a circle, slowly across the cells
    east, north = 1000.0 * np.cos(angle), 1000.0 * np.sin(angle)
    cells = 500
    east_kept, north_kept = cell_runs(east, north, cells)
    assert len(east_kept) < len(east) / 20
    cell = columns_of(east, east.min(), east.max(), cells) * (cells + 1) + columns_of(
        north, north.min(), north.max(), cells
    )
    runs = np.flatnonzero(np.r_[True, cell[1:] != cell[:-1]])
    ends = np.sort(np.r_[runs, np.r_[runs[1:], len(cell)] - 1])
    assert np.array_equal(east_kept, east[np.unique(ends)])
    assert np.array_equal(north_kept, north[np.unique(ends)])
    jumpy_east, jumpy_north = random_walk(10_000)[1], random_walk(10_000, seed=2)[1]
    assert len(cell_runs(jumpy_east, jumpy_north, 4000)[0]) == 10_000  # each point in a new cell: all kept


def ink(png: bytes) -> np.ndarray:
    """The pixels darker than mid-grey in any channel."""
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).min(axis=2) < 128


def near(mask: np.ndarray) -> np.ndarray:
    """The pixels of ``mask`` and those next to them (the 8 neighbours)."""
    grown = mask.copy()
    for shift in ((0, 1), (0, -1), (1, 0), (-1, 0), (1, 1), (1, -1), (-1, 1), (-1, -1)):
        grown |= np.roll(mask, shift, axis=(0, 1))
    return grown


def assert_same_ink(thinned: bytes, whole: bytes) -> None:
    a, b = ink(thinned), ink(whole)
    assert a.sum() > 1000
    assert not (a & ~near(b)).any(), "the thinned line inks a pixel away from the whole line's ink"
    assert not (b & ~near(a)).any(), "the whole line inks a pixel away from the thinned line's ink"


@pytest.mark.parametrize("thin", [column_envelope, cell_runs])
def test_a_noisy_line_thinned_inks_what_the_whole_line_inks(thin: object) -> None:
    time_s, y = random_walk(200_000)

    def png(points: tuple[np.ndarray, np.ndarray]) -> bytes:
        figure = Figure(figsize=(6.0, 3.0))
        FigureCanvasAgg(figure)
        figure.add_axes((0.1, 0.1, 0.85, 0.85)).plot(*points, linewidth=1.3)
        stream = io.BytesIO()
        figure.savefig(stream, format="png", dpi=plotting.PNG_DPI)
        return stream.getvalue()

    points = (time_s, y) if thin is column_envelope else (y[:100_000], y[100_000:])
    thinned = thin(*points, 4 * 720)  # four columns, or cells, a pixel of the 720-pixel-wide figure
    if thin is column_envelope:
        assert len(thinned[0]) < len(time_s) / 10
    assert_same_ink(png(thinned), png(points))


def test_the_report_figure_of_a_long_flight_is_that_of_its_every_sample(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    flight = fly(60.0, 0.002)  # 30,001 samples: more than four a column of each panel
    plotting.report_figure(flight, tmp_path / "thinned.png", title="a long flight")
    monkeypatch.setattr(plotting, "_POINTS_PER_PIXEL", 10**6)  # no panel has that many columns: nothing thinned
    plotting.report_figure(flight, tmp_path / "whole.png", title="a long flight")
    assert_same_ink((tmp_path / "thinned.png").read_bytes(), (tmp_path / "whole.png").read_bytes())


def test_a_range_wider_than_the_largest_float_is_thinned_without_overflow() -> None:
    """-1.7e308 to 1.7e308 spans more than the largest float; the columns are still found (no overflow warning)."""
    x = 1.7e308 * np.linspace(-1.0, 1.0, 10_000)
    y = np.sin(np.arange(10_000.0))
    x_kept, y_kept = column_envelope(x, y, 10)
    assert 4 <= len(x_kept) <= 40
    assert (x_kept[0], x_kept[-1]) == (x[0], x[-1])
    assert y_kept.min() == y.min()
    assert y_kept.max() == y.max()
    east, north = cell_runs(x, x[::-1].copy(), 10)
    assert len(east) == 20  # a diagonal across ten cells: each cell's run kept as its two ends
    assert (east[0], north[-1]) == (x[0], x[0])
