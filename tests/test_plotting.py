"""Figures: valid files in each format, the labels a reader needs, byte-identical re-renders, atomic writes.

Trajectories come from the real core (paper model, RK4) so the figures see what a run produces; the numeric
helpers (differences, wrapping, distance) are checked on synthetic trajectories with known answers.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
import xml.etree.ElementTree as ET
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import BinaryIO

import matplotlib
import matplotlib.image
import numpy as np
import pytest
from matplotlib.figure import Figure

from flightsim_cli import plotting
from flightsim_cli.core.controls import RampThrust, SetPitchRate, SetRollRate, compile_controls
from flightsim_cli.core.integrators import INTEGRATORS
from flightsim_cli.core.paper_model import PaperModel
from flightsim_cli.core.simulation import simulate
from flightsim_cli.core.trajectory import COLUMN_NAMES, Event, Trajectory
from flightsim_cli.core.vehicle import Aircraft, InitialState, World

# A light aircraft roughly trimmed for level flight at 50 m/s at sea level: L = W needs C_L = 0.435,
# and thrust 919 N balances drag (0.5 * 1.225 * 50^2 * 2.0 * 0.3).
AIRCRAFT = Aircraft("light", mass_kg=1100.0, wing_area_m2=16.2, lift_coefficient=0.435, drag_coefficient=0.3,
                    frontal_area_m2=2.0)  # fmt: skip
TRIM_THRUST_N = 919.0
PNG_SIZE_PX = (1200, 1440)  # rows, columns: 10 x 12 in at plotting.PNG_DPI = 120


def fly(duration_s: float, dt_s: float, *, height_m: float = 1000.0, heading_deg: float = 30.0,
        manoeuvre: bool = True) -> Trajectory:  # fmt: skip
    """A climb, an S-turn and a thrust change, with its control changes (and any ground contact) as events."""
    commands = [
        RampThrust(2.0, 1400.0, 3.0),
        SetPitchRate(3.0, math.radians(1.0)),
        SetPitchRate(5.0, 0.0),
        SetRollRate(8.0, math.radians(5.0)),
        SetRollRate(10.0, math.radians(-5.0)),
        SetRollRate(14.0, math.radians(5.0)),
        SetRollRate(16.0, 0.0),
    ]
    commands = [c for c in commands if manoeuvre and c.time_s < duration_s]
    inputs = compile_controls(commands, TRIM_THRUST_N, 0.0, 0.0)
    initial = InitialState(height_m=height_m, speed_mps=50.0, heading_rad=math.radians(heading_deg))
    result = simulate(PaperModel(AIRCRAFT, World()), inputs, initial, duration_s, dt_s, INTEGRATORS["rk4"], 1)
    events = [Event(c.time_s, "control", type(c).__name__) for c in commands]
    if result.termination == "ground_contact":
        events.append(Event(float(result.trajectory.time_s[-1]), "ground_contact", "ground contact"))
    return dataclasses.replace(result.trajectory, events=tuple(events))


@pytest.fixture(scope="module")
def flight() -> Trajectory:
    return fly(20.0, 0.05)


@pytest.fixture(scope="module")
def coarse_flight() -> Trajectory:
    return fly(18.0, 0.5)


@pytest.fixture(scope="module")
def crash() -> Trajectory:
    """Gliding without thrust from 60 m: drag slows it, lift falls below the weight, it lands in about 11 s."""
    inputs = compile_controls([], 0.0, 0.0, 0.0)
    result = simulate(PaperModel(AIRCRAFT, World()), inputs, InitialState(height_m=60.0), 30.0, 0.05,
                      INTEGRATORS["rk4"])  # fmt: skip
    assert result.termination == "ground_contact"
    end = float(result.trajectory.time_s[-1])
    return dataclasses.replace(result.trajectory, events=(Event(end, "ground_contact", "ground contact"),))


def synthetic(time_s: np.ndarray, **columns: np.ndarray) -> Trajectory:
    """A trajectory with the given columns and zeros everywhere else."""
    values = {name: np.zeros_like(time_s) for name in COLUMN_NAMES}
    values.update(time_s=time_s, **columns)
    return Trajectory(values)


# One way to draw each of the three figures of ``flight`` (and ``coarse_flight``) to a path.
FigureFn = Callable[[Path, Trajectory, Trajectory], None]
FIGURES: dict[str, FigureFn] = {
    "report": lambda path, a, _b: plotting.report_figure(a, path, title="Climb and S-turn", subtitle="RK4, 0.05 s"),
    "overlay": lambda path, a, b: plotting.overlay_figure([("fine", a), ("coarse", b)], path, title="Overlay"),
    "difference": lambda path, a, b: plotting.difference_figure(
        ("fine", a), [("coarse", b)], path, title="Difference", fields=["altitude_m", "heading_rad", "thrust_n"]
    ),
}
# Texts each figure must show: axis labels with units, legend entries, titles.
EXPECTED_TEXTS: dict[str, set[str]] = {
    "report": {
        "Climb and S-turn",
        "RK4, 0.05 s",
        "altitude (m)",
        "speed (m/s)",
        "angle (deg)",
        "force (N)",
        "time (s)",
        "east (m)",
        "north (m)",
        "distance flown (m)",
        "airspeed",
        "ground speed",
        "total",
        "pitch",
        "bank",
        "thrust",
        "lift",
        "drag",
        "weight",
        "F_vertical",
        "F_forward",
        "F_side",
        "control change",
        "start",
        "end",
    },
    "overlay": {
        "Overlay",
        "altitude (m)",
        "speed (m/s)",
        "angle (deg)",
        "direction (deg)",
        "heading",
        "track",
        "time (s)",
        "east (m)",
        "north (m)",
        "distance flown (m)",
        "fine",
        "coarse",
    },
    "difference": {"Difference", "Δ altitude (m)", "Δ heading (deg)", "Δ thrust (N)", "time (s)", "coarse − fine"},
}


def draw(kind: str, path: Path, flight: Trajectory, coarse_flight: Trajectory) -> bytes:
    FIGURES[kind](path, flight, coarse_flight)
    return path.read_bytes()


def svg_texts(path: Path) -> set[str]:
    """Every text element's content (the figures keep SVG text as text, ``svg.fonttype = none``)."""
    root = ET.parse(path).getroot()
    return {"".join(element.itertext()) for element in root.iter("{http://www.w3.org/2000/svg}text")}


# --- files in each format ---


@pytest.mark.parametrize("kind", FIGURES)
def test_png_is_an_image_of_the_report_size(kind: str, tmp_path: Path, flight: Trajectory, coarse_flight: Trajectory):
    path = tmp_path / "figure.png"
    data = draw(kind, path, flight, coarse_flight)
    assert data.startswith(b"\x89PNG\r\n\x1a\n")
    image = matplotlib.image.imread(path)
    if kind == "difference":  # 9 in wide, height grows with the number of fields
        assert image.shape[1] == 9 * plotting.PNG_DPI
    else:
        assert image.shape[:2] == PNG_SIZE_PX
    assert image[..., :3].std() > 0.05  # not a blank page


@pytest.mark.parametrize("kind", FIGURES)
def test_svg_is_xml_with_the_labels_and_legends(kind: str, tmp_path: Path, flight, coarse_flight):
    path = tmp_path / "figure.svg"
    draw(kind, path, flight, coarse_flight)
    missing = EXPECTED_TEXTS[kind] - svg_texts(path)
    assert not missing, f"{kind} figure lacks texts {sorted(missing)}"


@pytest.mark.parametrize("kind", FIGURES)
def test_pdf_is_a_complete_pdf(kind: str, tmp_path: Path, flight, coarse_flight):
    data = draw(kind, tmp_path / "figure.pdf", flight, coarse_flight)
    assert data.startswith(b"%PDF-")
    assert data.rstrip().endswith(b"%%EOF")


def test_suffix_is_case_insensitive_and_none_means_png(tmp_path: Path, flight: Trajectory):
    plotting.report_figure(flight, tmp_path / "upper.PDF", title="t")
    plotting.report_figure(flight, tmp_path / "bare", title="t")
    assert (tmp_path / "upper.PDF").read_bytes().startswith(b"%PDF-")
    assert (tmp_path / "bare").read_bytes().startswith(b"\x89PNG")


@pytest.mark.parametrize("kind", FIGURES)
@pytest.mark.parametrize("suffix", [".jpg", ".eps", ".png.partial"])
def test_unknown_format_is_refused_before_anything_is_written(kind: str, suffix: str, tmp_path: Path, flight,
                                                              coarse_flight):  # fmt: skip
    with pytest.raises(ValueError, match=r"use one of \.png, \.svg, \.pdf") as error:
        draw(kind, tmp_path / f"figure{suffix}", flight, coarse_flight)
    assert repr(Path(f"figure{suffix}").suffix) in str(error.value)  # names the suffix it refused
    assert list(tmp_path.iterdir()) == []


# --- deterministic output ---


@pytest.mark.parametrize("kind", FIGURES)
@pytest.mark.parametrize("suffix", [".png", ".svg", ".pdf"])
def test_the_same_flights_give_the_same_bytes(kind: str, suffix: str, tmp_path: Path, flight, coarse_flight):
    first = draw(kind, tmp_path / f"first{suffix}", flight, coarse_flight)
    # A user's own style must not leak in: the figures use matplotlib's defaults plus their own settings.
    with matplotlib.rc_context({"lines.linewidth": 4.0, "font.size": 20.0, "axes.grid": False}):
        second = draw(kind, tmp_path / f"second{suffix}", flight, coarse_flight)
    assert first == second
    # Same bytes within one second could still hide a date: check none is written at all.
    for marker in (b"CreationDate", b"ModDate", b"<dc:date>", b"Software", b"Matplotlib v", b"matplotlib.org"):
        assert marker not in first


def test_rendering_leaves_the_callers_matplotlib_settings_alone(tmp_path: Path, flight: Trajectory):
    before = dict(matplotlib.rcParams)
    plotting.report_figure(flight, tmp_path / "figure.svg", title="t")
    assert dict(matplotlib.rcParams) == before


def test_figures_drawn_from_threads_are_identical(tmp_path: Path, flight: Trajectory):
    reference = draw("report", tmp_path / "serial.svg", flight, flight)
    paths = [tmp_path / f"thread{i}.svg" for i in range(4)]
    with ThreadPoolExecutor(max_workers=4) as pool:
        list(pool.map(lambda p: plotting.report_figure(flight, p, title="Climb and S-turn", subtitle="RK4, 0.05 s"),
                      paths))  # fmt: skip
    assert all(path.read_bytes() == reference for path in paths)


# --- atomic writes ---


@pytest.fixture
def failing_savefig(monkeypatch: pytest.MonkeyPatch) -> list[Path]:
    """Make saving (``Figure.savefig``; a PNG's writer) write half a file and fail, as a crash would; the names used."""
    written: list[Path] = []

    def savefig(_figure: Figure, fname: BinaryIO, **_options: object) -> None:
        written.append(Path(fname.name))
        fname.write(b"\x89PNG half a figure")
        fname.flush()
        raise RuntimeError("disk full")

    monkeypatch.setattr(Figure, "savefig", savefig)
    monkeypatch.setattr(plotting, "_write_png", savefig)
    return written


@pytest.mark.parametrize("kind", FIGURES)
def test_a_failed_save_keeps_the_earlier_figure_and_leaves_no_temporary(
    kind: str, tmp_path: Path, flight, coarse_flight, request: pytest.FixtureRequest
):
    path = tmp_path / "figure.svg"
    earlier = draw(kind, path, flight, coarse_flight)
    written = request.getfixturevalue("failing_savefig")  # only now: the earlier figure is saved for real
    with pytest.raises(RuntimeError, match="disk full"):
        draw(kind, path, flight, coarse_flight)
    assert len(written) == 1
    assert written[0] != path  # it wrote elsewhere: a temporary beside the figure
    assert (written[0].parent, written[0].name[:12], written[0].suffix) == (tmp_path, ".figure.svg.", ".partial")
    assert path.read_bytes() == earlier
    assert list(tmp_path.iterdir()) == [path]


def test_a_failed_first_save_leaves_nothing(tmp_path: Path, flight: Trajectory, failing_savefig: list[Path]):
    with pytest.raises(RuntimeError, match="disk full"):
        plotting.report_figure(flight, tmp_path / "new" / "figure.png", title="t")
    assert len(failing_savefig) == 1
    assert list((tmp_path / "new").iterdir()) == []


# --- what the report figure shows ---


def test_event_marks_are_in_the_legend_only_when_there_are_events(tmp_path: Path, crash: Trajectory):
    plotting.report_figure(crash, tmp_path / "crash.svg", title="t")
    texts = svg_texts(tmp_path / "crash.svg")
    assert "ground contact" in texts
    assert "control change" not in texts  # the crash has no control changes
    plotting.report_figure(dataclasses.replace(crash, events=()), tmp_path / "quiet.svg", title="t")
    assert "ground contact" not in svg_texts(tmp_path / "quiet.svg")


def test_start_and_end_events_are_not_marked(tmp_path: Path, crash: Trajectory):
    ends = (Event(0.0, "start", "start"), Event(float(crash.time_s[-1]), "end", "end"))
    plotting.report_figure(dataclasses.replace(crash, events=ends), tmp_path / "ends.svg", title="t")
    plotting.report_figure(dataclasses.replace(crash, events=()), tmp_path / "none.svg", title="t")
    assert (tmp_path / "ends.svg").read_bytes() == (tmp_path / "none.svg").read_bytes()


def test_a_flight_of_one_sample_still_renders(tmp_path: Path):
    single = synthetic(np.array([0.0]), altitude_m=np.array([100.0]), weight_n=np.array([1.0e4]))
    plotting.report_figure(single, tmp_path / "single.png", title="t")
    plotting.overlay_figure([("one", single)], tmp_path / "overlay.png", title="t")
    assert matplotlib.image.imread(tmp_path / "single.png").shape[:2] == PNG_SIZE_PX


def test_overlay_and_difference_need_flights(tmp_path: Path, flight: Trajectory):
    with pytest.raises(ValueError, match="at least one flight"):
        plotting.overlay_figure([], tmp_path / "o.png", title="t")
    with pytest.raises(ValueError, match="at least one flight besides the reference"):
        plotting.difference_figure(("a", flight), [], tmp_path / "d.png", title="t", fields=["altitude_m"])
    with pytest.raises(ValueError, match="at least one field"):
        plotting.difference_figure(("a", flight), [("b", flight)], tmp_path / "d.png", title="t", fields=[])
    with pytest.raises(ValueError, match="unknown trajectory column 'altitude'"):
        plotting.difference_figure(("a", flight), [("b", flight)], tmp_path / "d.png", title="t", fields=["altitude"])
    assert list(tmp_path.iterdir()) == []


def kept_figures(monkeypatch: pytest.MonkeyPatch) -> list[Figure]:
    """The figures the plotting functions render from now on, kept (after rendering) for their layout."""
    figures: list[Figure] = []
    render = plotting._render

    def kept(path: Path, build: Callable[[], Figure]) -> None:
        render(path, lambda: figures.append(build()) or figures[-1])

    monkeypatch.setattr(plotting, "_render", kept)
    return figures


def level_flight() -> Trajectory:
    """A trimmed level flight: altitude 152.3990-152.4000 m and speed 45.874552100-45.874552120 m/s."""
    time = np.linspace(0.0, 600.0, 601)
    speed = 45.8745521 + 2.0e-8 * (1.0 - np.exp(-time / 30.0))
    return synthetic(
        time,
        altitude_m=152.4 - 1.0e-3 * (time / 600.0) ** 2,
        north_m=46.0 * time,
        airspeed_mps=speed,
        ground_speed_mps=speed,
        speed_mps=speed,
        weight_n=np.full_like(time, 8380.0),
    )


@pytest.mark.parametrize(("trajectory", "offsets"), [(level_flight, 3), (lambda: fly(20.0, 0.05), 0)],
                         ids=["level", "manoeuvring"])  # fmt: skip
def test_tick_labels_stay_on_the_figure_and_off_the_titles(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, trajectory: Callable[[], Trajectory], offsets: int
) -> None:
    """A level flight's altitude and speed ticks ran off the figure's left edge (12 characters); now an offset.

    An ordinary flight keeps its plain labels. Where an offset is written, the panel's title stays clear of it.
    """
    figures = kept_figures(monkeypatch)
    plotting.report_figure(trajectory(), tmp_path / "r.png", title="t")
    figure = figures[0]
    renderer = figure.canvas.get_renderer()
    with_offset = 0
    for axes in figure.axes:
        labels = [label for label in axes.get_yticklabels() if label.get_text()]
        assert labels
        assert all(len(label.get_text()) <= 7 for label in labels)
        boxes = [label.get_window_extent(renderer) for label in labels]
        assert min(box.x0 for box in boxes) > 0.0
        assert axes.yaxis.label.get_window_extent(renderer).x0 > 0.0
        offset = axes.yaxis.get_offset_text()
        if offset.get_text():
            with_offset += 1
            assert not offset.get_window_extent(renderer).overlaps(axes.title.get_window_extent(renderer))
    assert with_offset == offsets  # altitude, speed and the side view's altitude


def test_a_huge_description_is_drawn_as_one_line_cut_to_the_page(tmp_path: Path, flight: Trajectory) -> None:
    """A megabyte of description (fuzzing) was drawn whole: minutes and a gigabyte; its lines ran over the panels."""
    description = "first line\nsecond  line " + "word " * 200_000
    plotting.report_figure(flight, tmp_path / "r.svg", title="t", subtitle=description)
    texts = svg_texts(tmp_path / "r.svg")
    (shown,) = [text for text in texts if text.startswith("first line")]
    assert shown.startswith("first line second line word word")
    assert shown.endswith("\u2026")
    assert round(plotting._PAGE_IN[0] * plotting._SUBTITLE_CHARS_PER_IN) - 6 <= len(shown) <= 144
    assert plotting.header_text("a  b\n c", 10) == "a b c"  # short: whole, on one line
    assert plotting.header_text("x" * 10, 10) == "x" * 10
    assert plotting.header_text("x" * 11, 10) == "x" * 9 + "\u2026"


@pytest.mark.parametrize(
    ("title", "subtitle"),
    [("W" * 100, "M" * 140), ("\u6f22" * 100, "\u6f22" * 140)],  # wide letters; glyphs the font lacks (boxes)
)
def test_a_title_of_wide_characters_is_cut_to_the_pages_width_as_drawn(title: str, subtitle: str) -> None:
    """Cut by a count of characters (100 for a title), 100 W or CJK boxes still ran off the 12-inch page."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Glyph .* missing from font", category=UserWarning)
        figure = plotting._new_figure(plotting._PAGE_IN, title, subtitle)
        renderer = figure.canvas.get_renderer()
        boxes = [text.get_window_extent(renderer) for text in figure.texts]
    assert [text.get_text()[-1] for text in figure.texts] == ["\u2026", "\u2026"]
    room = figure.bbox.width - (plotting._LEFT_IN + plotting._RIGHT_IN) * figure.dpi  # the page less its margins
    for box in boxes:  # centred: within the page, as wide as the room allows and no wider
        assert 0.0 < box.x0 < box.x1 < figure.bbox.width
        assert 0.9 * room < box.x1 - box.x0 <= room


def test_a_title_that_fits_is_drawn_whole() -> None:
    figure = plotting._new_figure(plotting._PAGE_IN, "climb: paper model, rk4", "Level trim, then 5 deg nose up")
    assert [text.get_text() for text in figure.texts] == ["climb: paper model, rk4", "Level trim, then 5 deg nose up"]


# --- labels and display units ---


@pytest.mark.parametrize(
    ("column", "label"),
    [
        ("altitude_m", "altitude (m)"),
        ("time_s", "time (s)"),
        ("velocity_up_mps", "velocity up (m/s)"),
        ("pitch_rad", "pitch (deg)"),
        ("pitch_rate_radps", "pitch rate (deg/s)"),
        ("f_side_n", "F_side (N)"),
        ("accel_up_mps2", "accel up (m/s²)"),
        ("density_kgpm3", "density (kg/m³)"),
        ("load_factor", "load factor (-)"),
    ],
)
def test_column_labels_carry_the_display_unit(column: str, label: str):
    assert plotting.column_label(column) == label


@pytest.mark.parametrize("name", COLUMN_NAMES)
def test_every_column_has_a_label_without_its_unit_suffix(name: str):
    quantity = plotting.quantity_name(name)
    assert quantity
    assert "_" not in quantity or quantity.startswith("F_"), quantity
    assert plotting.column_label(name).endswith(f"({plotting.display_unit(name)})")


def test_angles_are_shown_in_degrees_and_other_columns_unchanged(flight: Trajectory):
    np.testing.assert_allclose(plotting.display_values(flight, "bank_rad"), np.degrees(flight["bank_rad"]))
    np.testing.assert_allclose(
        plotting.display_values(flight, "roll_rate_radps"), np.degrees(flight["roll_rate_radps"])
    )
    assert plotting.display_values(flight, "altitude_m") is flight["altitude_m"]
    assert math.degrees(flight["bank_rad"].max()) > 1.0  # the flight does bank, so the test can tell


def test_unknown_column_is_named():
    with pytest.raises(ValueError, match="unknown trajectory column 'speed'"):
        plotting.column_label("speed")


# --- derived quantities ---


def test_distance_flown_follows_the_track():
    t = np.linspace(0.0, 10.0, 11)
    trajectory = synthetic(t, east_m=3.0 * t, north_m=4.0 * t)
    np.testing.assert_allclose(plotting.distance_flown_m(trajectory), 5.0 * t)
    there_and_back = synthetic(t, east_m=np.minimum(t, 10.0 - t))  # out 5 m east, back 5 m
    assert plotting.distance_flown_m(there_and_back)[-1] == pytest.approx(10.0)


def test_difference_interpolates_the_other_onto_the_reference_times_in_the_common_span():
    t_ref = np.linspace(0.0, 10.0, 101)
    t_other = np.linspace(2.0, 6.0, 17)
    reference = synthetic(t_ref, altitude_m=2.0 * t_ref)
    other = synthetic(t_other, altitude_m=2.0 * t_other + 3.0)
    times, difference = plotting.field_difference(reference, other, "altitude_m")
    np.testing.assert_allclose(times, t_ref[(t_ref >= 2.0) & (t_ref <= 6.0)])
    np.testing.assert_allclose(difference, 3.0, atol=1e-12)  # m


def test_angle_differences_are_taken_the_short_way_round_in_degrees():
    t = np.array([0.0, 1.0, 2.0])
    reference = synthetic(t, heading_rad=np.radians([359.0, 359.0, 359.0]))
    other = synthetic(t, heading_rad=np.radians([1.0, 1.0, 1.0]))
    _, difference = plotting.field_difference(reference, other, "heading_rad")
    np.testing.assert_allclose(difference, 2.0, atol=1e-9)  # deg, not -358


def test_angles_crossing_north_are_interpolated_without_a_spurious_half_turn():
    reference = synthetic(np.array([0.5]), heading_rad=np.radians([0.0]))
    other = synthetic(np.array([0.0, 1.0]), heading_rad=np.radians([359.0, 1.0]))  # through north, not south
    _, difference = plotting.field_difference(reference, other, "heading_rad")
    np.testing.assert_allclose(difference, 0.0, atol=1e-9)  # deg


def test_flights_that_do_not_overlap_in_time_have_no_difference():
    early = synthetic(np.array([0.0, 1.0]))
    late = synthetic(np.array([2.0, 3.0]))
    with pytest.raises(ValueError, match="do not overlap in time"):
        plotting.field_difference(early, late, "altitude_m")


def test_directions_are_drawn_in_the_range_that_does_not_wrap():
    t = np.linspace(0.0, 4.0, 5)
    across_north = np.array([350.0, 355.0, 0.0, 5.0, 10.0])
    times, angles = plotting.break_wraps_deg(t, across_north)
    np.testing.assert_allclose(angles, [-10.0, -5.0, 0.0, 5.0, 10.0])
    np.testing.assert_array_equal(times, t)


def test_directions_that_go_round_are_broken_where_they_wrap():
    t = np.linspace(0.0, 8.0, 9)
    circling = np.linspace(0.0, 720.0, 9) + 10.0  # two full turns, 90 deg a second
    times, angles = plotting.break_wraps_deg(t, circling)
    finite = angles[np.isfinite(angles)]
    assert len(finite) == len(t)
    assert np.all(np.abs(np.diff(angles)[np.isfinite(np.diff(angles))]) < 180.0)
    assert np.isnan(angles).sum() == 2
    assert np.all(np.diff(times) > 0.0)


def test_an_error_map_is_deterministic_and_takes_missing_values_and_no_limit(tmp_path: Path) -> None:
    values = np.array([[1.5, -0.3], [math.nan, 4.2]])
    panels = [plotting.ErrorMap("turn rate", values, 2.0), plotting.ErrorMap("radius", values, math.nan)]
    options = {
        "column_label": "bank",
        "columns": ["15 deg", "30 deg"],
        "row_label": "speed",
        "rows": ["80 kt", "95 kt"],
    }
    for name in ("a.png", "b.png", "c.svg"):
        plotting.error_map_figure(tmp_path / name, title="map", panels=panels, **options)
    assert (tmp_path / "a.png").read_bytes() == (tmp_path / "b.png").read_bytes()
    svg = (tmp_path / "c.svg").read_text(encoding="utf-8")
    assert "no limit claimed" in svg
    assert "limit +-2%" in svg
    with pytest.raises(ValueError, match="at least one panel"):
        plotting.error_map_figure(tmp_path / "d.png", title="map", panels=[], **options)
