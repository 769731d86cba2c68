"""Figures of flights: a report figure per run, overlays of several flights, and differences from a reference.

Every figure reads :class:`~flightsim_cli.core.trajectory.Trajectory` columns (SI) and converts only for
display, here and nowhere else: angles in degrees, axis labels built from the units in
:data:`~flightsim_cli.core.trajectory.COLUMNS`.

* Drawing uses matplotlib's object API on the Agg canvas (``Figure`` + ``FigureCanvasAgg``): no pyplot, no
  global current figure, no display.
* Output is deterministic: the same trajectory gives byte-identical PNG, SVG and PDF files (no dates, no
  software versions, a fixed SVG id salt, matplotlib's default style whatever the user's matplotlibrc says).
* Output is atomic: a figure is written to a temporary file and renamed over ``path`` only when complete
  (:func:`flightsim_cli.atomic_files.atomic_output`; a device or a FIFO is written in place).

matplotlib keeps its style in one process-wide ``rcParams``; the style (and the SVG salt, read when saving)
must hold while a figure is built and saved, so :data:`_STYLE_LOCK` makes figures of concurrent threads wait
for each other rather than change each other's style. Separate processes are independent.
"""

from __future__ import annotations

import contextlib
import errno
import math
import threading
import warnings
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

import numpy as np

from flightsim_cli.atomic_files import atomic_output
from flightsim_cli.core.collector import paused_collector
from flightsim_cli.core.conversions import RAD_TO_DEG
from flightsim_cli.core.trajectory import COLUMNS, Event, Trajectory, unwrap_angles
from flightsim_cli.drawn_points import cell_runs, column_envelope

with paused_collector():  # matplotlib's import makes long-lived objects only (see the collector's module)
    import matplotlib.style
    from matplotlib.axes import Axes
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.collections import LineCollection
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Rectangle
    from matplotlib.text import Text
    from matplotlib.ticker import ScalarFormatter

Flight = tuple[str, Trajectory]  # a display name and its trajectory

# Suffix -> matplotlib format. A path without a suffix is written as PNG.
FIGURE_FORMATS: dict[str, str] = {".png": "png", ".svg": "svg", ".pdf": "pdf"}
DEFAULT_FORMAT = "png"
BINARY_FIGURE_FORMATS: dict[str, str] = {"png": "PNG", "pdf": "PDF"}  # not written to a terminal (SVG is text)
PNG_DPI = 120  # dots per inch: the report figure is 1440 x 1200 px

# What savefig writes besides the drawing: nothing that changes from run to run or version to version (a PNG
# is written by _write_png, with no text of its own).
_METADATA: dict[str, dict[str, str | None]] = {
    "svg": {"Date": None, "Creator": "flightsim"},
    "pdf": {"CreationDate": None, "ModDate": None, "Creator": "flightsim", "Producer": None},
}
_LINE_WIDTH_PT = 1.3  # points: data lines of the report figure
_STYLE: dict[str, object] = {
    "svg.hashsalt": "flightsim",  # SVG element ids from a fixed salt instead of a random uuid
    "svg.fonttype": "none",  # text stays text: searchable and editable in the SVG
    "pdf.fonttype": 42,  # embedded TrueType rather than Type 3 fonts, as publishers ask
    "font.size": 9.0,
    "axes.titlesize": 10.0,
    "axes.titleweight": "bold",
    "axes.titley": 1.0,
    "axes.labelsize": 9.0,
    "legend.fontsize": 8.0,
    "legend.framealpha": 0.85,
    "axes.grid": True,
    "grid.linewidth": 0.5,
    "grid.alpha": 0.6,
    "lines.linewidth": _LINE_WIDTH_PT,
    "axes.formatter.useoffset": False,  # 1000.2 m reads as 1000.2, not "+1e3" and 0.2 (but see _fit_tick_labels)
    "text.parse_math": False,  # a $ in a scenario's name or a file name is a $, not TeX (nor an error)
}
# A character none of the fonts has (CJK, emoji) is drawn as a box; matplotlib's warning for each is not shown.
_MISSING_GLYPH = r"Glyph \d+ .* missing from font"
_STYLE_LOCK = threading.Lock()

_COLUMN_UNITS: dict[str, str] = {name: unit for name, unit, _ in COLUMNS}
# SI unit -> (unit shown on the axes, factor from SI to it); units not listed are shown as they are.
_DISPLAY_UNITS: dict[str, tuple[str, float]] = {
    "rad": ("deg", RAD_TO_DEG),
    "rad/s": ("deg/s", RAD_TO_DEG),
    "m/s^2": ("m/s²", 1.0),
    "kg/m^3": ("kg/m³", 1.0),
    "1": ("-", 1.0),
}
# The unit ending of column names (``altitude_m``), to turn a column name into words.
_NAME_SUFFIXES: dict[str, str] = {
    "s": "_s",
    "m": "_m",
    "m/s": "_mps",
    "m/s^2": "_mps2",
    "rad": "_rad",
    "rad/s": "_radps",
    "N": "_n",
    "kg/m^3": "_kgpm3",
    "1": "",
}
_QUANTITY_NAMES: dict[str, str] = {
    "f_vertical_n": "F_vertical",
    "f_forward_n": "F_forward",
    "f_side_n": "F_side",
}

# How trajectory events show on time axes: kind -> (legend label, colour, line style). Start and end are the
# ends of the axes and are not marked.
_EVENT_STYLES: dict[str, tuple[str, str, str]] = {
    "control": ("control change", "0.45", ":"),
    "ground_contact": ("ground contact", "tab:red", "--"),
    "interrupted": ("interrupted", "tab:purple", "--"),
}
_EVENT_LINE_WIDTH = 0.8  # points
_EVENT_ALPHA = 0.7


# --- units and labels: the one place that knows about display units ---


def figure_format(path: Path) -> str:
    """The matplotlib format for ``path`` from its suffix (case-insensitive; none means PNG).

    Raises ``ValueError`` naming the accepted suffixes for any other suffix, and for a name that ends in a dot
    (``fig.``: a suffix left empty, which Python reads as none).
    """
    written = "." if path.name.endswith(".") else path.suffix
    if not written:
        return DEFAULT_FORMAT
    if written.lower() not in FIGURE_FORMATS:
        accepted = ", ".join(FIGURE_FORMATS)
        raise ValueError(f"{path}: cannot write a figure as {written!r}; use one of {accepted}")
    return FIGURE_FORMATS[written.lower()]


def column_unit(column: str) -> str:
    """The SI unit of ``column`` as :data:`COLUMNS` gives it; ``ValueError`` for an unknown column."""
    try:
        return _COLUMN_UNITS[column]
    except KeyError:
        raise ValueError(f"unknown trajectory column {column!r}; known: {', '.join(_COLUMN_UNITS)}") from None


def display_unit(column: str) -> str:
    """The unit ``column`` is shown in on axes (degrees for angles, otherwise its SI unit)."""
    unit = column_unit(column)
    return _DISPLAY_UNITS.get(unit, (unit, 1.0))[0]


def to_display(column: str, values_si: np.ndarray) -> np.ndarray:
    """``values_si`` of ``column`` in :func:`display_unit` (radians become degrees)."""
    factor = _DISPLAY_UNITS.get(column_unit(column), ("", 1.0))[1]
    return values_si * factor if factor != 1.0 else values_si


def display_values(trajectory: Trajectory, column: str) -> np.ndarray:
    """A column of ``trajectory`` in its display unit."""
    return to_display(column, trajectory[column])


def quantity_name(column: str) -> str:
    """A column name in words without its unit: ``velocity_up_mps`` -> ``velocity up``."""
    if column in _QUANTITY_NAMES:
        return _QUANTITY_NAMES[column]
    suffix = _NAME_SUFFIXES.get(column_unit(column), "")
    stem = column[: -len(suffix)] if suffix and column.endswith(suffix) else column
    return stem.replace("_", " ")


def axis_label(quantity: str, unit: str) -> str:
    """An axis label, ``quantity (unit)``."""
    return f"{quantity} ({unit})"


def column_label(column: str) -> str:
    """The axis label of a column in its display unit: ``altitude_m`` -> ``altitude (m)``."""
    return axis_label(quantity_name(column), display_unit(column))


def is_angle(column: str) -> bool:
    """Whether ``column`` is an angle (rad), to be differenced and drawn modulo a full turn."""
    return column_unit(column) == "rad"


# --- derived quantities ---


def distance_flown_m(trajectory: Trajectory) -> np.ndarray:
    """Horizontal distance flown along the sampled ground track since the first sample (m)."""
    steps = np.hypot(np.diff(trajectory["east_m"]), np.diff(trajectory["north_m"]))
    return np.concatenate(([0.0], np.cumsum(steps)))


def wrap_rad(angle_rad: np.ndarray) -> np.ndarray:
    """Angles brought into [-pi, pi) (rad): the short way round for angle differences."""
    return np.mod(angle_rad + math.pi, 2.0 * math.pi) - math.pi


def field_difference(reference: Trajectory, other: Trajectory, column: str) -> tuple[np.ndarray, np.ndarray]:
    """``other - reference`` of ``column`` at the reference's times within both flights' common span.

    Returns the times (s) and the differences in the column's display unit. ``other`` is interpolated
    linearly onto the reference's times; angles are unwrapped before interpolating and their difference is
    taken the short way round, so 359 deg against 1 deg differs by 2 deg, not 358. Raises ``ValueError`` if
    the two flights do not overlap in time.
    """
    t_ref, t_other = reference.time_s, other.time_s
    start, end = max(t_ref[0], t_other[0]), min(t_ref[-1], t_other[-1])
    inside = (t_ref >= start) & (t_ref <= end)
    if not inside.any():
        raise ValueError(
            f"the flights do not overlap in time: reference {t_ref[0]:g}-{t_ref[-1]:g} s, "
            f"other {t_other[0]:g}-{t_other[-1]:g} s"
        )
    times = t_ref[inside]
    other_values = unwrap_angles(other[column], 2 * math.pi) if is_angle(column) else other[column]
    with np.errstate(invalid="ignore"):  # inf - inf, or an infinite angle wrapped: NaN, not drawn
        difference = np.interp(times, t_other, other_values) - reference[column][inside]
        if is_angle(column):
            difference = wrap_rad(difference)
    return times, to_display(column, difference)


def break_wraps_deg(time_s: np.ndarray, angle_deg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Directions (deg) in whichever of [0, 360) or [-180, 180) wraps less often, with a gap where they wrap.

    Returns times (s) and angles (deg), with a NaN angle inserted between two samples on either side of a
    wrap, so a heading that crosses north is not drawn as a line across the whole axis.
    """
    candidates = [np.mod(angle_deg, 360.0), np.mod(angle_deg + 180.0, 360.0) - 180.0]
    wraps = [np.flatnonzero(np.abs(np.diff(c)) > 180.0) for c in candidates]
    best = 0 if len(wraps[0]) <= len(wraps[1]) else 1
    angles, at = candidates[best], wraps[best]
    if len(at) == 0:
        return time_s, angles
    middle = 0.5 * (time_s[at] + time_s[at + 1])
    return np.insert(time_s, at + 1, middle), np.insert(angles, at + 1, np.nan)


# --- figure plumbing shared by the three figures ---

# Layout in inches. Fixed rather than matplotlib's constrained layout, which costs a second full draw (about
# half the render time); the margins leave room for tick labels of up to seven characters. The axes' plain
# (offset-free, non-scientific below 1e6) tick format keeps to that unless a quantity hardly changes (a
# level flight's altitude, 152.3990 to 152.4000 m): _fit_tick_labels gives those axes an offset.
_TICK_LABEL_CHARS = 7
_OFFSET_DIGITS = 2  # such an axis takes an offset that spares two digits or more (matplotlib's default: four)
_PAGE_IN = (12.0, 10.0)  # the report and overlay figures, width x height
_TITLE_FROM_TOP_IN = 0.15
_TITLE_CHARS_PER_IN = 9.0  # bold 13 pt: about what an inch of the page holds of a title
_SUBTITLE_CHARS_PER_IN = 12.0  # 10 pt
_SUBTITLE_FROM_TOP_IN = 0.5
_HEADER_IN = 1.1  # title and subtitle, or title and the flights' legend
_FOOTER_IN = 0.55  # tick labels and the x label of the lowest axes
_LEFT_IN = 0.85  # tick labels and the y label
_RIGHT_IN = 0.25
_TIME_WIDTH_IN = 5.35  # the left column: time panels
_LEGEND_IN = 1.3  # right of the time panels: their legends
_TIME_GAP_IN = 0.35  # between stacked time panels: a panel title
_MAP_GAP_IN = 0.95  # between the ground track and side view: tick labels, x label, title
_DIFFERENCE_WIDTH_IN = 9.0
_DIFFERENCE_PANEL_IN = 1.8  # height of one panel of the difference figure


@dataclass(frozen=True)
class _Box:
    """A rectangle on the figure in inches, from its bottom left corner."""

    left: float
    bottom: float
    width: float
    height: float


def _stack(left_in: float, width_in: float, top_in: float, bottom_in: float, rows: int, gap_in: float) -> list[_Box]:
    """``rows`` boxes stacked from ``top_in`` down to ``bottom_in`` (inches from the bottom), ``gap_in`` apart."""
    height = (top_in - bottom_in - gap_in * (rows - 1)) / rows
    return [_Box(left_in, top_in - (row + 1) * height - row * gap_in, width_in, height) for row in range(rows)]


_POINTS_PER_PIXEL = 4  # a long line is thinned to what draws it at four times the figure's resolution


def _axes_pixels(axis: Axes) -> int:
    """The axes' larger side in pixels of the PNG (:data:`PNG_DPI`), whatever the figure's format.

    A time panel's width; a tall panel (the side view) gets more columns than its width needs, not fewer.
    """
    figure = axis.get_figure(root=True)
    width_in, height_in = figure.get_size_inches()
    box = axis.get_position()
    return math.ceil(max(box.width * width_in, box.height * height_in) * PNG_DPI)


def _line_points(axis: Axes, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The points of a line over a growing x (time, distance) that draw it as the whole line draws.

    See :mod:`flightsim_cli.drawn_points`; the figure's resolution is its PNG's, at :data:`_POINTS_PER_PIXEL`.
    """
    return column_envelope(x, y, _POINTS_PER_PIXEL * _axes_pixels(axis))


def _path_points(axis: Axes, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The points of a path in the plane (the ground track) that draw it as the whole path."""
    return cell_runs(x, y, _POINTS_PER_PIXEL * _axes_pixels(axis))


def _add_axes(figure: Figure, box: _Box, sharex: Axes | None = None) -> Axes:
    width, height = figure.get_size_inches()
    rect = (box.left / width, box.bottom / height, box.width / width, box.height / height)
    return figure.add_axes(rect, sharex=sharex)


ELLIPSIS = "\u2026"


def header_text(text: str, limit: int) -> str:
    """``text`` as one line of at most ``limit`` characters for a figure's title or subtitle, cut with an ellipsis.

    Runs of white space (a description's line breaks) become one space. A scenario's description may be a
    megabyte: drawn whole, it took minutes and a gigabyte of memory, and a long one ran off the page anyway.
    """
    line = " ".join(text.split())
    return line if len(line) <= limit else _cut(line, limit - 1)


def _cut(line: str, keep: int) -> str:
    """The first ``keep`` characters of ``line`` (trailing space dropped) and an ellipsis."""
    return line[:keep].rstrip() + ELLIPSIS


def _fit_width(figure: Figure, text: Text, width_in: float) -> None:
    """Cut ``text`` (one line, :func:`header_text`'s) further until it is at most ``width_in`` wide as drawn.

    A count of characters is only an average: a title of wide letters (``W``) or of glyphs the font lacks
    (drawn as boxes) ran off the page within it. The width is measured as the Agg canvas draws the text; the
    longest cut that fits is found by bisection, so a line that fits costs one measurement.
    """
    renderer = figure.canvas.get_renderer()  # type: ignore[attr-defined]  # the Agg canvas of _new_figure
    font = text.get_fontproperties()
    room_px = width_in * figure.dpi

    def fits(line: str) -> bool:
        return renderer.get_text_width_height_descent(line, font, ismath=False)[0] <= room_px

    line = text.get_text()
    if fits(line):
        return
    whole = line.removesuffix(ELLIPSIS)
    low, high = 0, len(whole) - 1  # the longest kept prefix known to fit, and the longest that may
    while low < high:
        middle = (low + high + 1) // 2
        low, high = (middle, high) if fits(_cut(whole, middle)) else (low, middle - 1)
    text.set_text(_cut(whole, low))


def _new_figure(size_in: tuple[float, float], title: str, subtitle: str = "") -> Figure:
    """An empty figure on the Agg canvas (``size_in``: width and height, inches) with its title and subtitle.

    Each is one line, cut to what the page holds: by its count of characters (:func:`header_text`), then by
    its measured width (:func:`_fit_width`), within the page's side margins.
    """
    figure = Figure(figsize=size_in)
    FigureCanvasAgg(figure)
    width, height = size_in
    room_in = width - _LEFT_IN - _RIGHT_IN
    title = header_text(title, round(width * _TITLE_CHARS_PER_IN))
    shown = figure.suptitle(title, y=1.0 - _TITLE_FROM_TOP_IN / height, va="top", fontsize=13, fontweight="bold")
    _fit_width(figure, shown, room_in)
    if subtitle:
        line = header_text(subtitle, round(width * _SUBTITLE_CHARS_PER_IN))
        below = figure.text(0.5, 1.0 - _SUBTITLE_FROM_TOP_IN / height, line, ha="center", va="top", fontsize=10)
        _fit_width(figure, below, room_in)
    return figure


def _header_legend(figure: Figure, handles: Sequence[Line2D]) -> None:
    """A legend centred under the title (in place of a subtitle): which colour is which flight."""
    y = 1.0 - _SUBTITLE_FROM_TOP_IN / figure.get_size_inches()[1]
    figure.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, y), ncols=min(len(handles), 5))


@contextlib.contextmanager
def _figure_style() -> Iterator[None]:
    """Matplotlib's default style plus :data:`_STYLE`, independent of the user's matplotlibrc, for one figure."""
    with _STYLE_LOCK, matplotlib.style.context(["default", _STYLE]):
        yield


DRAWABLE_MAX = 1e300  # |value| beyond which matplotlib cannot scale an axis (its span and margins overflow)


class FigureError(OSError):
    """A figure not written, since its data cannot be drawn (values beyond :data:`DRAWABLE_MAX`).

    An ``OSError`` (``ERANGE``, naming the file): every command reports it as it reports an output it could
    not write, and nothing is written.
    """


def _check_drawable(path: Path, figure: Figure) -> None:
    """Raise :class:`FigureError` if an axes of ``figure`` holds data beyond +-:data:`DRAWABLE_MAX`.

    Near the largest float, matplotlib's axis limits, margins and ticks overflow: it raises deep inside its
    drawing, or warns and draws nonsense. Empty axes (limits +-inf) are not data.
    """
    for axis in figure.axes:
        points = axis.dataLim.get_points().ravel()
        finite = points[np.isfinite(points)]
        if finite.size and np.abs(finite).max() > DRAWABLE_MAX:
            panel = axis.get_title() or axis.get_ylabel() or "a panel"
            reason = (
                f"{panel!r} would reach {np.abs(finite).max():.3g}, beyond +-{DRAWABLE_MAX:g}, which matplotlib "
                "cannot scale an axis to"
            )
            raise FigureError(errno.ERANGE, reason, str(path))


def _fit_tick_labels(figure: Figure) -> None:
    """An offset on each axis whose plain tick labels would be longer than the margins hold (:data:`_TICK_LABEL_CHARS`).

    A quantity that hardly changes over the flight (a trimmed speed, 45.874552100 to 45.874552120 m/s) has
    ticks that differ only in their last digits; written in full, they ran off the figure's edge or into the
    panel to their left. With the offset, matplotlib writes the common part once, at the axis's end.
    """
    for axes in figure.axes:
        for axis in (axes.xaxis, axes.yaxis):
            formatter = axis.get_major_formatter()
            if not isinstance(formatter, ScalarFormatter) or formatter.get_useOffset():
                continue
            low, high = sorted(axis.get_view_interval())
            ticks = [tick for tick in axis.get_major_locator()() if low <= tick <= high]
            if max((len(label) for label in formatter.format_ticks(ticks)), default=0) > _TICK_LABEL_CHARS:
                with matplotlib.rc_context({"axes.formatter.offset_threshold": _OFFSET_DIGITS}):
                    axis.set_major_formatter(ScalarFormatter(useOffset=True))
                if axis is axes.yaxis:
                    _title_above_offset(axes)


def _title_above_offset(axes: Axes) -> None:
    """Raise the axes' title above its y axis's offset text where the two would overlap (a long title)."""
    renderer = axes.get_figure(root=True).canvas.get_renderer()
    axes.yaxis.get_tightbbox(renderer)  # places the offset text
    offset, title = axes.yaxis.get_offset_text().get_window_extent(renderer), axes.title.get_window_extent(renderer)
    if offset.overlaps(title):
        x, y = axes.title.get_position()
        axes.title.set_position((x, y + (offset.y1 - title.y0) / axes.bbox.height))


def _render(path: Path, build: Callable[[], Figure]) -> None:
    """Save the figure ``build`` makes to ``path`` atomically, in the format of its suffix (checked first).

    Raises :class:`FigureError`, before anything is written, for data it cannot draw (:func:`_check_drawable`).
    """
    fmt = figure_format(path)
    with _figure_style(), warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=_MISSING_GLYPH, category=UserWarning)
        with np.errstate(all="ignore"):  # an overflow to inf is not drawn, or refused just below
            figure = build()
        _check_drawable(path, figure)
        _fit_tick_labels(figure)
        with atomic_output(path) as stream:
            if fmt == "png":
                _write_png(figure, stream)
            else:
                figure.savefig(stream, format=fmt, dpi=PNG_DPI, metadata=_METADATA[fmt])


def _write_png(figure: Figure, stream: BinaryIO) -> None:
    """The figure as a PNG of its opaque colours (RGB) at :data:`PNG_DPI`, with no text chunk.

    matplotlib's own PNG keeps the canvas's alpha channel, a fourth byte for zlib to compress for every pixel
    of a figure whose every pixel is opaque, and a larger file. The canvas is laid over the figure's face
    colour, as matplotlib does for a JPEG.
    """
    from PIL import Image  # noqa: PLC0415 - matplotlib's own dependency, imported with its canvas

    figure.set_dpi(PNG_DPI)
    canvas = figure.canvas
    canvas.draw()
    size = canvas.get_width_height()
    drawn = Image.frombuffer("RGBA", size, canvas.buffer_rgba(), "raw", "RGBA", 0, 1)
    face = tuple(round(255 * channel) for channel in figure.get_facecolor()[:3])
    image = Image.new("RGB", size, face)
    image.paste(drawn, mask=drawn)
    image.save(stream, format="png", dpi=(PNG_DPI, PNG_DPI))


def _title_axis(axis: Axes, title: str, ylabel: str) -> None:
    axis.set_title(title)
    axis.set_ylabel(ylabel)


def _legend_beside(axis: Axes, handles: Sequence[object] | None = None) -> None:
    """The axes' legend outside on its right, top aligned, where it hides no data."""
    options: dict[str, object] = {"loc": "upper left", "bbox_to_anchor": (1.01, 1.0), "borderaxespad": 0.0}
    if handles is None:
        axis.legend(**options)
    else:
        axis.legend(handles=handles, **options)


def _mark_events(axis: Axes, events: Sequence[Event], *, in_legend: bool) -> None:
    """Thin vertical lines at the events' times, one collection per kind; ``in_legend``: labelled for a legend."""
    transform = axis.get_xaxis_transform()  # x in data (s), y in axes fraction: the line spans the axes
    for kind, (label, colour, linestyle) in _EVENT_STYLES.items():
        times = [event.time_s for event in events if event.kind == kind]
        if not times:
            continue
        segments = [((t, 0.0), (t, 1.0)) for t in times]
        lines = LineCollection(
            segments,
            transform=transform,
            colors=colour,
            linestyles=linestyle,
            linewidths=_EVENT_LINE_WIDTH,
            alpha=_EVENT_ALPHA,
            zorder=1.5,  # above the grid, below the data
            label=label if in_legend else f"_{label}",  # matplotlib leaves "_..." labels out of legends
        )
        axis.add_collection(lines, autolim=False)


@dataclass(frozen=True)
class _Look:
    """How one flight is drawn: its colour and line width (points)."""

    colour: str
    linewidth_pt: float


_FLIGHT_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown", "tab:pink")
_WIDEST_PT, _NARROWEST_PT, _NARROWING_PT = 2.4, 1.0, 0.6  # line widths of flights drawn over each other


def _flight_looks(count: int, first_colour: int = 0) -> list[_Look]:
    """A colour per flight, and widths narrowing from the first flight so that flights that coincide all show."""
    if count == 1:
        return [_Look(_FLIGHT_COLOURS[first_colour], _LINE_WIDTH_PT)]
    return [
        _Look(
            _FLIGHT_COLOURS[(first_colour + i) % len(_FLIGHT_COLOURS)],
            max(_NARROWEST_PT, _WIDEST_PT - _NARROWING_PT * i),
        )
        for i in range(count)
    ]


def _line(label: str, colour: str = "0.3", linestyle: str = "-", marker: str = "") -> Line2D:
    """A legend entry without data."""
    return Line2D([], [], color=colour, linestyle=linestyle, marker=marker, label=label)


_START_MARKER = {"marker": "o", "markersize": 6, "markerfacecolor": "white", "markeredgewidth": 1.5}
_END_MARKER = {"marker": "s", "markersize": 6, "markeredgewidth": 1.0}


def _mark_ends(axis: Axes, x: np.ndarray, y: np.ndarray, colour: str) -> None:
    """Start (open circle) and end (filled square) of a path drawn in ``colour``."""
    axis.plot(x[:1], y[:1], linestyle="none", color=colour, markeredgecolor=colour, zorder=3, **_START_MARKER)
    axis.plot(x[-1:], y[-1:], linestyle="none", color=colour, markeredgecolor=colour, zorder=3, **_END_MARKER)


def _end_legend_entries() -> list[Line2D]:
    """Legend entries for the start and end marks, in grey (the colours are the flights')."""
    start = Line2D([], [], linestyle="none", color="0.3", markeredgecolor="0.3", label="start", **_START_MARKER)
    end = Line2D([], [], linestyle="none", color="0.3", markeredgecolor="0.3", label="end", **_END_MARKER)
    return [start, end]


def _draw_ground_track(axis: Axes, flights: Sequence[tuple[Trajectory, _Look]]) -> None:
    """North against east (m) at equal scale, each flight in its look with its start and end marked."""
    for trajectory, look in flights:
        east, north = trajectory["east_m"], trajectory["north_m"]
        axis.plot(*_path_points(axis, east, north), color=look.colour, linewidth=look.linewidth_pt)
        _mark_ends(axis, east, north, look.colour)
    axis.set_aspect("equal", adjustable="datalim")
    axis.legend(handles=_end_legend_entries(), loc="best")
    axis.set_title("ground track")
    axis.set_xlabel(column_label("east_m"))
    axis.set_ylabel(column_label("north_m"))


def _draw_side_view(axis: Axes, flights: Sequence[tuple[Trajectory, _Look]]) -> None:
    """Altitude (m) against the horizontal distance flown along the track (m)."""
    for trajectory, look in flights:
        distance, altitude = distance_flown_m(trajectory), trajectory["altitude_m"]
        axis.plot(*_line_points(axis, distance, altitude), color=look.colour, linewidth=look.linewidth_pt)
        _mark_ends(axis, distance, altitude, look.colour)
    axis.set_title("side view: altitude along the track")
    axis.set_xlabel(axis_label("distance flown", column_unit("east_m")))
    axis.set_ylabel(column_label("altitude_m"))


# --- what the time panels show ---


@dataclass(frozen=True)
class _Series:
    """One line of a time panel: a column, its legend label, its line style and (report figure) its colour."""

    column: str
    label: str
    linestyle: str = "-"
    colour: str = "tab:blue"


@dataclass(frozen=True)
class _Panel:
    """A time panel: title, the quantity on its y axis and its lines (all in the same unit)."""

    title: str
    quantity: str
    series: tuple[_Series, ...]

    @property
    def ylabel(self) -> str:
        """``quantity (unit)``, the display unit its lines share."""
        units = {display_unit(s.column) for s in self.series}
        if len(units) != 1:
            raise ValueError(f"panel {self.title!r} mixes units {sorted(units)}")
        return axis_label(self.quantity, units.pop())


_ALTITUDE = _Panel("altitude", "altitude", (_Series("altitude_m", "altitude"),))
_SPEEDS = _Panel(
    "speed",
    "speed",
    (
        _Series("airspeed_mps", "airspeed", "-", "tab:blue"),
        _Series("ground_speed_mps", "ground speed", "--", "tab:orange"),
        _Series("speed_mps", "total", ":", "tab:green"),
    ),
)
_ATTITUDE = _Panel(
    "pitch and bank",
    "angle",
    (_Series("pitch_rad", "pitch", "-", "tab:blue"), _Series("bank_rad", "bank", "--", "tab:orange")),
)
_DIRECTIONS = _Panel(
    "heading and track",
    "direction",
    (_Series("heading_rad", "heading", "-"), _Series("track_rad", "track", "--")),
)
_FORCES = _Panel(
    "thrust and forces",
    "force",
    (
        _Series("thrust_n", "thrust", "-", "tab:blue"),
        _Series("lift_n", "lift", "-", "tab:orange"),
        _Series("drag_n", "drag", "-", "tab:green"),
        _Series("weight_n", "weight", "-", "tab:gray"),
        _Series("f_vertical_n", "F_vertical", "--", "tab:red"),
        _Series("f_forward_n", "F_forward", "--", "tab:purple"),
        _Series("f_side_n", "F_side", "--", "tab:brown"),
    ),
)
_REPORT_PANELS = (_ALTITUDE, _SPEEDS, _ATTITUDE, _FORCES)
_OVERLAY_PANELS = (_ALTITUDE, _SPEEDS, _ATTITUDE, _DIRECTIONS)
_DIRECTION_COLUMNS = ("heading_rad", "track_rad")  # drawn modulo 360 deg, broken where they wrap


def _series_values(trajectory: Trajectory, series: _Series) -> tuple[np.ndarray, np.ndarray]:
    """Times (s) and display values of one line; directions (heading, track) broken where they wrap."""
    time, values = trajectory.time_s, display_values(trajectory, series.column)
    if series.column in _DIRECTION_COLUMNS:
        return break_wraps_deg(time, values)
    return time, values


def _time_axes(figure: Figure, width_in: float, rows: int) -> list[Axes]:
    """``rows`` axes stacked under the header, ``width_in`` wide, sharing time (s), labelled at the bottom."""
    height = figure.get_size_inches()[1]
    boxes = _stack(_LEFT_IN, width_in, height - _HEADER_IN, _FOOTER_IN, rows, _TIME_GAP_IN)
    axes = [_add_axes(figure, boxes[0])]
    axes += [_add_axes(figure, box, sharex=axes[0]) for box in boxes[1:]]
    for axis in axes[:-1]:
        axis.tick_params(labelbottom=False)
    axes[-1].set_xlabel(axis_label("time", column_unit("time_s")))
    return axes


def _map_layout(figure: Figure) -> tuple[list[Axes], Axes, Axes]:
    """Four time axes on the left (legends beside them); the ground track and side view on the right."""
    width, height = figure.get_size_inches()
    map_left = _LEFT_IN + _TIME_WIDTH_IN + _LEGEND_IN + _LEFT_IN
    track, side = _stack(map_left, width - map_left - _RIGHT_IN, height - _HEADER_IN, _FOOTER_IN, 2, _MAP_GAP_IN)
    return _time_axes(figure, _TIME_WIDTH_IN, 4), _add_axes(figure, track), _add_axes(figure, side)


# --- the three figures ---


def report_figure(trajectory: Trajectory, path: Path, *, title: str, subtitle: str = "") -> None:
    """Write the report figure of one flight to ``path`` (.png, .svg or .pdf, from the suffix).

    Left: altitude (m), speeds (m/s), pitch and bank (deg), thrust and forces (N) against time (s), with
    control changes and ground contact marked by thin vertical lines. Right: the ground track, north against
    east (m) at equal scale, and the side view, altitude against the distance flown (m).
    """

    def build() -> Figure:
        figure = _new_figure(_PAGE_IN, title, subtitle)
        time_axes, track, side = _map_layout(figure)
        for row, (axis, panel) in enumerate(zip(time_axes, _REPORT_PANELS, strict=True)):
            for series in panel.series:
                time, values = _line_points(axis, *_series_values(trajectory, series))
                axis.plot(time, values, series.linestyle, color=series.colour, label=series.label)
            _mark_events(axis, trajectory.events, in_legend=row == 0)  # the altitude legend explains the marks
            _title_axis(axis, panel.title, panel.ylabel)
            if len(axis.get_legend_handles_labels()[0]) > 1:
                _legend_beside(axis)
        flights = [(trajectory, *_flight_looks(1))]
        _draw_ground_track(track, flights)
        _draw_side_view(side, flights)
        return figure

    _render(path, build)


def overlay_figure(flights: list[Flight], path: Path, *, title: str) -> None:
    """Write several named flights on shared axes to ``path`` (.png, .svg or .pdf), one colour per flight.

    Left: altitude (m), speeds (m/s), pitch and bank (deg), heading and track (deg) against time (s), the
    quantities told apart by line style. Right: ground tracks (m, equal scale) and side views (m). Later
    flights are drawn narrower, over the earlier ones, so that flights that coincide all stay visible.
    """
    figure_format(path)
    if not flights:
        raise ValueError("an overlay figure needs at least one flight")
    drawn = [(trajectory, look) for (_, trajectory), look in zip(flights, _flight_looks(len(flights)), strict=True)]

    def build() -> Figure:
        figure = _new_figure(_PAGE_IN, title)
        time_axes, track, side = _map_layout(figure)
        for axis, panel in zip(time_axes, _OVERLAY_PANELS, strict=True):
            for trajectory, look in drawn:
                for series in panel.series:
                    time, values = _line_points(axis, *_series_values(trajectory, series))
                    axis.plot(time, values, series.linestyle, color=look.colour, linewidth=look.linewidth_pt)
            _title_axis(axis, panel.title, panel.ylabel)
            if len(panel.series) > 1:  # which line style is which quantity
                _legend_beside(axis, [_line(s.label, linestyle=s.linestyle) for s in panel.series])
        _draw_ground_track(track, drawn)
        _draw_side_view(side, drawn)
        _header_legend(figure, [_line(name, look.colour) for (name, _), (_, look) in zip(flights, drawn, strict=True)])
        return figure

    _render(path, build)


def difference_figure(reference: Flight, others: list[Flight], path: Path, *, title: str, fields: list[str]) -> None:
    """Write ``other - reference`` of each of ``fields`` (column names) against time (s) to ``path``.

    One axis per field, in its display unit (angles in degrees, differenced the short way round), over the
    time the reference shares with each other flight; see :func:`field_difference` (its interpolation error
    shows where the other flight is sampled more coarsely than the reference).
    """
    figure_format(path)
    if not others:
        raise ValueError("a difference figure needs at least one flight besides the reference")
    if not fields:
        raise ValueError("a difference figure needs at least one field")
    reference_name, reference_trajectory = reference
    differences = [
        [field_difference(reference_trajectory, trajectory, column) for _, trajectory in others] for column in fields
    ]
    looks = _flight_looks(len(others), first_colour=1)  # colour 0 is the reference's in the overlay figure

    def build() -> Figure:
        height = _HEADER_IN + _FOOTER_IN + len(fields) * _DIFFERENCE_PANEL_IN + (len(fields) - 1) * _TIME_GAP_IN
        figure = _new_figure((_DIFFERENCE_WIDTH_IN, height), title)
        axes = _time_axes(figure, _DIFFERENCE_WIDTH_IN - _LEFT_IN - _RIGHT_IN, len(fields))
        for axis, column, per_flight in zip(axes, fields, differences, strict=True):
            axis.axhline(0.0, color="0.3", linewidth=0.8, zorder=1.5)
            for (times, difference), look in zip(per_flight, looks, strict=True):
                axis.plot(*_line_points(axis, times, difference), color=look.colour, linewidth=look.linewidth_pt)
            _title_axis(axis, quantity_name(column), "Δ " + column_label(column))
        names = [f"{name} − {reference_name}" for name, _ in others]
        _header_legend(figure, [_line(name, look.colour) for name, look in zip(names, looks, strict=True)])
        return figure

    _render(path, build)


@dataclass(frozen=True)
class ErrorMap:
    """One panel of an error map: ``values[row][column]`` (%, NaN where not measured) and its limit (%, NaN: none)."""

    title: str
    values: np.ndarray
    limit_percent: float


def error_map_figure(
    path: Path,
    *,
    title: str,
    panels: Sequence[ErrorMap],
    column_label: str,
    columns: Sequence[str],
    row_label: str,
    rows: Sequence[str],
) -> None:
    """Write grids of relative errors (%) as coloured tables to ``path``, one panel per map.

    Each cell shows its value; the colour runs from blue (below) through white (0) to red (above), on a scale
    as wide as the largest error or the panel's limit, whichever is larger; a cell beyond the limit is marked
    with a black frame, a cell without a value shows ``-``.
    """
    figure_format(path)
    if not panels:
        raise ValueError("an error map needs at least one panel")
    panel_columns = min(len(panels), 2)
    width = max(7.5, (0.9 * len(columns) + 3.2) * panel_columns)
    height = 1.4 + (0.55 * len(rows) + 1.6) * math.ceil(len(panels) / panel_columns)

    def build() -> Figure:
        figure = _new_figure((width, height), title)
        grid = figure.add_gridspec(
            math.ceil(len(panels) / panel_columns),
            panel_columns,
            top=1.0 - 1.1 / height,
            bottom=0.9 / height,
            left=1.2 / width,
            right=1.0 - 0.3 / width,
            wspace=0.6,
            hspace=0.8,
        )
        for index, panel in enumerate(panels):
            axis = figure.add_subplot(grid[index // panel_columns, index % panel_columns])
            values = np.asarray(panel.values, dtype=float)
            finite = values[np.isfinite(values)]
            limit = panel.limit_percent if math.isfinite(panel.limit_percent) else 0.0  # NaN: the model claims none
            scale = max([limit, *(np.abs(finite).tolist())]) or 1.0
            image = axis.imshow(values, cmap="coolwarm", vmin=-scale, vmax=scale, aspect="auto")
            axis.grid(False)
            for (row, column), value in np.ndenumerate(values):
                text = "-" if not math.isfinite(value) else f"{value:+.2f}"
                dark = math.isfinite(value) and abs(value) > 0.6 * scale
                axis.text(column, row, text, ha="center", va="center", fontsize=9, color="white" if dark else "black")
                if math.isfinite(value) and limit and abs(value) > limit:
                    axis.add_patch(
                        Rectangle((column - 0.5, row - 0.5), 1.0, 1.0, fill=False, edgecolor="black", linewidth=2.0)
                    )
            axis.set_xticks(range(len(columns)), list(columns))
            axis.set_yticks(range(len(rows)), list(rows))
            axis.set_xlabel(column_label)
            axis.set_ylabel(row_label)
            claim = f"limit +-{limit:g}%" if limit else "no limit claimed"
            axis.set_title(f"{panel.title}\n{claim}", fontsize=10)
            figure.colorbar(image, ax=axis, label="error, %")
        return figure

    _render(path, build)


# --- sweeps ---

SWEEP_PERCENTILES = (5.0, 50.0, 95.0)  # marked on a Monte Carlo sweep's histogram
_SWEEP_SCATTERS = 4  # varied fields a Monte Carlo sweep's figure plots its outcome against, at most


def sweep_figure(
    path: Path,
    outcome: tuple[str, Sequence[float]],
    varied: Sequence[tuple[str, Sequence[float]]],
    *,
    drawn: bool,
    title: str,
    series: Sequence[str] = (),
) -> None:
    """The figure of a sweep: its ``outcome`` (name, value per run; NaN for a diverged run) over ``varied``.

    ``varied``: the numeric varied fields (name, SI value per run). A Monte Carlo sweep (``drawn``) shows the
    outcome's histogram with its :data:`SWEEP_PERCENTILES` and the outcome against each varied field; a
    grid shows the outcome along one axis, or over the first two as coloured points. ``series``: a grid's
    label of each run's text values (``world.atmosphere = isa``), empty where none varies: along one axis, a
    line for each, with a legend.
    """
    name, values = outcome
    y = np.asarray(values, dtype=float)

    def build() -> Figure:
        panels = (1 + min(len(varied), _SWEEP_SCATTERS)) if drawn else 1
        figure = _new_figure((4.2 * panels + 1.0, 4.6), title)
        axes = [figure.add_subplot(1, panels, i + 1) for i in range(panels)]
        if drawn:
            _sweep_histogram(axes[0], name, y)
            for axis, (field, x) in zip(axes[1:], varied, strict=False):
                axis.scatter(x, y, s=6, alpha=0.5)
                axis.set_xlabel(field)
                axis.set_ylabel(name)
                # outcomes a few units in the last place apart: an offset, not labels that reach the next panel
                axis.ticklabel_format(axis="y", useOffset=True)
        elif len(varied) == 1:
            _sweep_lines(axes[0], varied[0], (name, y), series)
        elif varied:
            (x_name, x), (y_name, x2) = varied[0], varied[1]
            points = axes[0].scatter(x, x2, c=y, s=40, cmap="viridis")
            figure.colorbar(points, ax=axes[0], label=name)
            axes[0].set_xlabel(x_name)
            axes[0].set_ylabel(y_name)
        if not np.isfinite(y).any():  # every run diverged, or the outcome has no value (no ground contact)
            for axis in axes:  # their scales (matplotlib's -0.04..0.04 of no data) would mean nothing
                axis.set_xticks([])
                axis.set_yticks([])
            axes[0].text(0.5, 0.5, f"no run has a value of {name}", transform=axes[0].transAxes, ha="center")
        width_in = figure.get_size_inches()[0]
        figure.subplots_adjust(left=_LEFT_IN / width_in, right=0.97, bottom=0.14, top=0.84, wspace=0.3)
        return figure

    _render(path, build)


def _sweep_series(series: Sequence[str], runs: int) -> dict[str, np.ndarray]:
    """The runs (indices) of each label of ``series``, in the order the labels first come.

    One unnamed series of all ``runs`` where there are no labels.
    """
    if not series:
        return {"": np.arange(runs)}
    labels = np.asarray(series, dtype=object)
    return {label: np.flatnonzero(labels == label) for label in dict.fromkeys(series)}


def _sweep_lines(
    axis: Axes, field: tuple[str, Sequence[float]], outcome: tuple[str, np.ndarray], series: Sequence[str]
) -> None:
    """The outcome along one numeric field: a line for each series, its runs in the field's order.

    In the runs' order the line went back and forth wherever the grid varies a text field too, or lists its
    values out of order (800 kg, 900 kg, 1000 kg, then 800 kg again for the other atmosphere).
    """
    (x_name, x_values), (name, y) = field, outcome
    x = np.asarray(x_values, dtype=float)
    for label, runs in _sweep_series(series, len(y)).items():
        order = runs[np.argsort(x[runs], kind="stable")]
        axis.plot(x[order], y[order], marker="o", label=label or None)
    if series:
        axis.legend(fontsize=8)
    axis.set_xlabel(x_name)
    axis.set_ylabel(name)


def histogram_range(values: np.ndarray, bins: int) -> tuple[float, float] | None:
    """The range of a histogram of ``values`` (finite) in ``bins`` bins; None for numpy's, from the values.

    Unless they are too close together for ``bins`` bins of finite width, such as equal values of 1e17: numpy
    widens equal values to value +- 0.5, which is no width at all beyond about 1e16. The range is then the
    values' centre +- 1e-9 of it (at least +- 0.5), in which every value lies.
    """
    if not len(values):
        return None
    low, high = float(np.min(values)), float(np.max(values))
    if high - low > 8 * bins * float(np.spacing(max(abs(low), abs(high)))):
        return None
    centre = 0.5 * low + 0.5 * high
    half = max(0.5, 1e-9 * abs(centre), high - centre, centre - low)
    return centre - half, centre + half


def _sweep_histogram(axis: Axes, name: str, values: np.ndarray) -> None:
    finite = values[np.isfinite(values)]
    bins = max(5, min(50, int(math.sqrt(max(len(finite), 1)))))
    span = histogram_range(finite, bins)
    axis.hist(finite, bins=bins, range=span)
    if span is not None:  # ticks a few units apart at 1e17: an offset, or their labels would run into each other
        axis.ticklabel_format(axis="x", useOffset=True)
    axis.set_xlabel(name)
    axis.set_ylabel("runs")
    if len(finite):
        _percentile_marks(axis, np.percentile(finite, SWEEP_PERCENTILES))


_LABEL_GAP = 0.08  # of the x-axis's width: percentile labels nearer than this to one another go a row higher
_LABEL_ROW_PT = 8  # points between those rows


def _percentile_marks(axis: Axes, values: np.ndarray) -> None:
    """A dashed line and a label at each of :data:`SWEEP_PERCENTILES` (``values``), the labels not on each other.

    Equal percentiles (one run, or runs of one value) share a line and a label, ``P5 = P50 = P95``; labels
    nearer than :data:`_LABEL_GAP` of the axis to one already placed go a row higher.
    """
    marks: list[tuple[float, list[str]]] = []
    for percent, value in zip(SWEEP_PERCENTILES, values.tolist(), strict=True):
        if marks and value == marks[-1][0]:
            marks[-1][1].append(f"P{percent:g}")
        else:
            marks.append((value, [f"P{percent:g}"]))
    low, high = axis.get_xlim()
    placed: list[tuple[float, int]] = []
    for value, names in marks:
        row = 0
        while any(r == row and abs(value - x) < _LABEL_GAP * (high - low) for x, r in placed):
            row += 1
        placed.append((value, row))
        axis.axvline(value, color="0.2", linestyle="--", linewidth=0.8)
        axis.annotate(
            " = ".join(names),
            (value, 1.0),
            xycoords=("data", "axes fraction"),
            xytext=(0, _LABEL_ROW_PT * row),
            textcoords="offset points",
            fontsize=7,
            va="bottom",
        )
