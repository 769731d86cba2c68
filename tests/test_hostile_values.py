"""Extreme but finite values and odd text flowing into figures, tables and reports (a fuzzing from outside).

Each was a traceback, a multi-line warning or a broken file: a ``$`` in a name (matplotlib read it as TeX),
characters the font lacks, equal outcomes of 1e17 in a sweep's histogram, a wind of 1e155 m/s (the speed's
squares overflowed), tolerances of 1e-320 and 1e308, control characters in event texts (JUnit that was not
XML, ACMI with raw NULs), a sweep's Parquet types that followed its values, an RMS that underflowed to 0.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import textwrap
import warnings
import xml.etree.ElementTree as ET
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
from conftest import MINIMAL_SCENARIO, describe, flat_trajectory, invoke, write_trajectory_log
from matplotlib.figure import Figure

from flightsim_cli import plotting
from flightsim_cli.compare import root_mean_square
from flightsim_cli.core.trajectory import Event
from flightsim_cli.file_names import utf8_text
from flightsim_cli.mcap_log import read_log
from flightsim_cli.xml_text import xml_safe


def scenario(folder: Path, name: str, extra: str = "") -> Path:
    """MINIMAL_SCENARIO (1 s) named ``name``, with ``extra`` YAML appended."""
    quoted = json.dumps(name, ensure_ascii=False)  # YAML reads a JSON string; \ud83d would be a lone surrogate
    text = MINIMAL_SCENARIO.replace("name: minimal", f"name: {quoted}").replace("duration: 10 s", "duration: 1 s")
    path = folder / "scenario.yaml"
    path.write_text(text + textwrap.dedent(extra), encoding="utf-8")
    return path


def quietly(*args: str | Path) -> object:
    """``invoke`` with every warning an error: a command must print none (numpy's, matplotlib's)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return invoke(*args)


# --- text in figures ---


def test_a_dollar_in_a_name_or_description_is_drawn_as_the_text_it_is(tmp_path: Path) -> None:
    path = scenario(tmp_path, "a$^$b", extra='description: "x $\\\\frac{1}{0$ y"\n')
    result = quietly("run", path, "-o", tmp_path / "out", "-q", "--plot-format", "svg")
    assert result.exit_code == 0, describe(result)  # was matplotlib's TeX parser's traceback
    drawn = (tmp_path / "out" / "a$^$b.svg").read_text(encoding="utf-8")  # SVG text stays text
    assert "a$^$b: " in drawn
    assert "x $\\frac{1}{0$ y" in drawn
    log = tmp_path / "out" / "a$^$b.mcap"
    assert quietly("plot", log, "-o", tmp_path / "x$^$y.png").exit_code == 0
    assert (tmp_path / "x$^$y.png").read_bytes().startswith(b"\x89PNG")


def test_characters_the_font_lacks_are_drawn_without_a_warning_each(tmp_path: Path) -> None:
    path = scenario(tmp_path, "Überflug ✈ 東京 🚀")
    result = quietly("run", path, "-o", tmp_path / "out", "-q")
    assert result.exit_code == 0, describe(result)
    assert result.stderr == ""
    assert (tmp_path / "out" / "Überflug ✈ 東京 🚀.png").read_bytes().startswith(b"\x89PNG")


# --- numbers near the ends of the floats ---


def test_a_wind_of_1e155_gives_a_finite_speed_not_an_overflow(tmp_path: Path) -> None:
    path = scenario(tmp_path, "gale", extra="world: {wind: {east: 1e155 m/s}}\n")
    summary = tmp_path / "summary.json"
    result = quietly("run", path, "-o", tmp_path / "out", "-q", "--no-plot", "--summary-json", summary)
    assert result.exit_code == 0, describe(result)  # was a warning, then a traceback writing inf into JSON
    final = json.loads(summary.read_text(encoding="utf-8"))["runs"][0]["final_speed_mps"]
    trajectory = read_log(tmp_path / "out" / "gale.mcap").trajectory
    ground = np.hypot(trajectory["velocity_east_mps"], trajectory["velocity_north_mps"])
    assert final == pytest.approx(1e155, rel=1e-12)  # the ground speed is the wind's
    assert trajectory["speed_mps"] == pytest.approx(np.hypot(ground, trajectory["velocity_up_mps"]), rel=1e-15)


@pytest.mark.parametrize(("duration", "refused"), [("9.2e9 s", False), ("1e10 s", True), ("400 year", True)])
def test_a_run_longer_than_a_log_can_stamp_is_refused_before_it_flies(
    tmp_path: Path, duration: str, refused: bool
) -> None:
    # MCAP stamps times in int64 nanoseconds (292 years): 1e10 s in 10 steps flew, then its log was a traceback
    drifting = "world: {gravity: 0, density: 1e-300 kg/m^3}\n"  # 10 steps of a flight that stays finite
    text = MINIMAL_SCENARIO.replace("duration: 10 s", f"duration: {duration}").replace(
        "speed: 50 m/s", "speed: 1e-9 m/s"
    )
    path = tmp_path / "long.yaml"
    path.write_text(text.replace("dt: 0.01 s", "dt: 9.2e8 s") + drifting, encoding="utf-8")
    result = quietly("run", path, "-o", tmp_path / "out", "-q", "--no-plot")
    if refused:
        assert result.exit_code == 2, describe(result)
        assert result.stderr.startswith(f"{path}:2: duration: the run would last "), result.stderr
        assert result.stderr.endswith(
            " s, longer than a log's times reach: 9.2e+09 s (292 years of nanoseconds in 64 bits)\n"
        )
        assert not (tmp_path / "out").exists()
    else:
        assert result.exit_code == 0, describe(result)
        assert read_log(tmp_path / "out" / "minimal.mcap").trajectory.time_s[-1] == 9.2e9


@pytest.mark.parametrize(("values", "degenerate"), [([1e17, 1e17, 1e17], True), ([1e140], True), ([0.0, 1.0], False)])
def test_a_histogram_of_values_too_close_for_its_bins_gets_a_range_that_holds_them(
    values: list[float], degenerate: bool
) -> None:
    data = np.array(values)
    span = plotting.histogram_range(data, 5)
    assert (span is not None) == degenerate
    if span is not None:
        counts, edges = np.histogram(data, bins=5, range=span)
        assert counts.sum() == len(values)
        assert np.all(np.diff(edges) > 0)  # five bins of finite width


def test_the_histogram_range_band_is_just_its_bins_spacings() -> None:
    value = 1e17
    ulp = float(np.spacing(value))
    bins = 5
    inside = np.array([value, value + 8 * bins * ulp])  # just inside the degenerate band: ours
    outside = np.array([value, value + 8 * bins * ulp + 16 * ulp])  # just outside: numpy's
    assert plotting.histogram_range(inside, bins) is not None
    assert plotting.histogram_range(outside, bins) is None
    with pytest.raises(ValueError, match="Too many bins"):  # what numpy does with equal values of 1e17
        np.histogram(np.array([value, value]), bins=bins)


def test_a_monte_carlo_sweep_of_equal_outcomes_at_1e17_draws_its_histogram(tmp_path: Path) -> None:
    base = MINIMAL_SCENARIO.replace("altitude: 1000 m", "altitude: 1e17 m").replace("duration: 10 s", "duration: 1 s")
    (tmp_path / "base.yaml").write_text(base, encoding="utf-8")
    sweep = tmp_path / "high.yaml"
    sweep.write_text("scenario: base.yaml\nsamples: 3\nseed: 1\nvary: {aircraft.name: {choice: [a, b]}}\n")
    result = quietly("sweep", sweep, "-o", tmp_path / "out", "-q")
    assert result.exit_code == 0, describe(result)  # was numpy's "Too many bins for data range"
    assert (tmp_path / "out" / "high.png").read_bytes().startswith(b"\x89PNG")


@pytest.mark.parametrize("tolerance", ["speed_mps=0,1e-320", "altitude_m=0,1e308"])
def test_extreme_tolerances_give_their_verdict_without_numpy_warnings(tmp_path: Path, tolerance: str) -> None:
    base = write_trajectory_log(tmp_path / "a.mcap", flat_trajectory([0.0, 1.0], altitude_m=[10.0, 10.0]))
    other = write_trajectory_log(tmp_path / "b.mcap", flat_trajectory([0.0, 1.0], altitude_m=[10.0, 11.0]))
    result = quietly("compare", base, other, "-t", tolerance)
    passes = tolerance.startswith("altitude_m")  # 1e308 of 10 m is infinite: the 1 m passes; speed is equal
    assert result.exit_code == (0 if passes else 1), describe(result)


def test_the_rms_of_differences_whose_squares_underflow_is_their_rms_not_0() -> None:
    assert root_mean_square(np.array([3e-200, 4e-200])) == pytest.approx(math.sqrt(12.5) * 1e-200, rel=1e-15)
    assert root_mean_square(np.zeros(3)) == 0.0


# --- control characters in reports and exports ---

CONTROL = "a\x01b\x1b[31mred\x00z"


def test_control_characters_in_event_texts_leave_the_terminal_junit_xml_and_acmi_text(tmp_path: Path) -> None:
    events = (Event(0.5, "control", CONTROL),)
    base = write_trajectory_log(tmp_path / "a.mcap", flat_trajectory([0.0, 1.0], events, altitude_m=[1.0, 2.0]))
    other = write_trajectory_log(tmp_path / "b.mcap", flat_trajectory([0.0, 1.0], altitude_m=[1.0, 2.0]))
    result = invoke("compare", base, other, "--junit", tmp_path / "r.xml")
    assert result.exit_code == 1, describe(result)  # the events differ
    assert "\x1b" not in result.stdout  # a log's text cannot drive the terminal
    assert "(a\\x01b\\x1b[31mred\\x00z)" in result.stdout
    report = ET.parse(tmp_path / "r.xml").getroot()  # XML: was "not well-formed (invalid token)"
    assert any(xml_safe(CONTROL) in (element.get("message") or "") for element in report.iter())
    assert invoke("export", base, "--to", "acmi").exit_code == 0
    acmi = (tmp_path / "a.acmi").read_text(encoding="utf-8")
    assert "\x00" not in acmi
    assert "\x1b" not in acmi
    assert xml_safe(CONTROL).replace("\\", "\\\\") in acmi  # as Python writes them, each backslash doubled


@pytest.mark.parametrize(
    ("text", "written"),
    [("Überflug 東.yaml", "Überflug 東.yaml"), ("bad\udcff.yaml", "bad\\xff.yaml"), ("lone\ud800", "lone\\ud800")],
    ids=["utf-8", "a-byte-not-utf-8", "a-lone-surrogate"],
)
def test_utf8_text_writes_a_file_names_byte_that_is_not_utf8_as_an_escape(text: str, written: str) -> None:
    assert utf8_text(text) == written
    written.encode("utf-8")  # raises if it is not UTF-8


NOT_UTF8 = os.fsdecode(b"bad\xff")  # a file name of a byte that is not UTF-8, as Python reads it


def test_a_scenario_file_named_with_a_byte_not_utf8_runs_and_is_attached(tmp_path: Path) -> None:
    """Its log's attachment name was a traceback (MCAP strings are UTF-8); now the byte is written as an escape."""
    path = scenario(tmp_path, "x")
    named = path.with_name(f"{NOT_UTF8}.yaml")
    path.rename(named)
    result = invoke("run", named, "-o", tmp_path / "out", "-q")
    assert result.exit_code == 0, describe(result)
    assert "bad\\xff.yaml" in read_log(tmp_path / "out" / "x.mcap").attachments


def test_a_junit_report_of_paths_with_a_byte_not_utf8_is_xml(tmp_path: Path) -> None:
    folder = tmp_path / NOT_UTF8
    log = write_trajectory_log(folder / "a.mcap", flat_trajectory([0.0, 1.0]))
    command = [sys.executable, "-m", "flightsim_cli", "compare", log, log, "--junit", folder / "j.xml"]
    compared = subprocess.run(command, capture_output=True, check=False, timeout=300)  # the program's own streams
    assert compared.returncode == 0, compared.stderr
    values = [element.get("value") for element in ET.parse(folder / "j.xml").iter("property")]
    assert f"{tmp_path}/bad\\xff/a.mcap" in values


def test_xml_safe_writes_only_what_xml_forbids_as_escapes() -> None:
    assert xml_safe("tab\tline\ncr\r ok é 東") == "tab\tline\ncr\r ok é 東"
    assert xml_safe("\x00\x08\x0b\x1f\ufffe") == "\\x00\\x08\\x0b\\x1f\\ufffe"


# --- a sweep's table ---


def test_a_sweep_tables_parquet_types_are_its_figures_whatever_their_values(tmp_path: Path) -> None:
    (tmp_path / "base.yaml").write_text(MINIMAL_SCENARIO.replace("duration: 10 s", "duration: 1 s"), encoding="utf-8")
    sweep = tmp_path / "s.yaml"
    sweep.write_text("scenario: base.yaml\nvary: {aircraft.mass: [900 kg, 1000 kg]}\n", encoding="utf-8")
    result = invoke("sweep", sweep, "-o", tmp_path / "out", "-q", "--no-plot")
    assert result.exit_code == 0, describe(result)
    schema = pq.read_schema(tmp_path / "out" / "s.parquet")
    types = {name: str(schema.field(name).type) for name in schema.names}
    assert types["ground_contact_time_s"] == "double"  # no run touched the ground: all null, still a number
    assert types["steps"] == "int64"
    assert types["run"] == "int64"
    assert types["termination"] == "string"
    assert types["final_altitude_m"] == "double"


def test_an_outcome_no_run_has_is_said_on_the_figure(tmp_path: Path) -> None:
    path = tmp_path / "empty.svg"
    plotting.sweep_figure(path, ("ground_contact_time_s", [math.nan] * 3), [], drawn=True, title="t")
    assert "no run has a value of ground_contact_time_s" in path.read_text(encoding="utf-8")


@pytest.mark.parametrize(
    ("spread", "offset"), [(50 * np.spacing(1000.0), True), (40.0, False)], ids=["ulps-apart", "ordinary"]
)
def test_a_sweeps_scatter_labels_stay_off_the_panel_to_their_left(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, spread: float, offset: bool
) -> None:
    """Outcomes a few units in the last place apart got tick labels as long as 999.99999999925; now an offset.

    An ordinary spread keeps its plain labels (matplotlib uses an offset only where it saves four digits).
    """
    figures = []
    render = plotting._render

    def kept(path: Path, build: Callable[[], Figure]) -> None:
        render(path, lambda: figures.append(build()) or figures[-1])

    monkeypatch.setattr(plotting, "_render", kept)
    outcome = 1000.0 + np.linspace(0.0, spread, 50)
    varied = [("a", np.linspace(0.0, 1.0, 50)), ("b", np.linspace(5.0, 6.0, 50))]
    plotting.sweep_figure(tmp_path / "s.png", ("final_altitude_m", outcome), varied, drawn=True, title="t")
    figure = figures[0]
    renderer = figure.canvas.get_renderer()
    for left, axis in zip(figure.axes, figure.axes[1:], strict=False):
        labels = [label.get_window_extent(renderer) for label in axis.get_yticklabels() if label.get_text()]
        assert labels
        assert min(box.x0 for box in labels) > left.get_window_extent(renderer).x1
        assert bool(axis.yaxis.get_major_formatter().get_offset()) is offset


def _sweep_figure_of(monkeypatch: pytest.MonkeyPatch, tmp_path: Path, outcome: Sequence[float]) -> Figure:
    """The figure a Monte Carlo sweep of ``outcome`` draws (against one varied field), kept to be measured."""
    figures: list[Figure] = []
    render = plotting._render
    monkeypatch.setattr(
        plotting, "_render", lambda path, build: render(path, lambda: figures.append(build()) or figures[-1])
    )
    varied = [("a", np.linspace(0.0, 1.0, len(outcome)))]
    plotting.sweep_figure(tmp_path / "s.png", ("final_altitude_m", outcome), varied, drawn=True, title="t")
    return figures[0]


@pytest.mark.parametrize(
    ("outcome", "labels"),
    [
        ([959.3], ["P5 = P50 = P95"]),  # one run: the three were drawn on each other
        ([1.0] * 9 + [2.0], ["P5 = P50", "P95"]),
        (list(np.linspace(0.0, 1.0, 101)), ["P5", "P50", "P95"]),  # far apart: each its own, on one row
        ([0.0] * 10 + [0.01] + [1.0] * 9, ["P5", "P50", "P95"]),  # P5 and P50 close: one above the other
    ],
    ids=["one-run", "equal", "apart", "close"],
)
def test_a_histograms_percentile_labels_do_not_cover_one_another(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path, outcome: list[float], labels: list[str]
) -> None:
    figure = _sweep_figure_of(monkeypatch, tmp_path, outcome)
    renderer = figure.canvas.get_renderer()
    texts = [t for t in figure.axes[0].texts if t.get_text().startswith("P")]
    assert [t.get_text() for t in texts] == labels
    boxes = [t.get_window_extent(renderer) for t in texts]
    for n, box in enumerate(boxes):
        assert not any(box.overlaps(other) for other in boxes[n + 1 :]), [t.get_text() for t in texts]


def test_the_panels_of_an_outcome_no_run_has_show_no_scale(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    """They showed matplotlib's -0.04..0.04 of no data."""
    figure = _sweep_figure_of(monkeypatch, tmp_path, [math.nan] * 3)
    assert [(len(a.get_xticks()), len(a.get_yticks())) for a in figure.axes] == [(0, 0), (0, 0)]


# --- messages that named the wrong thing, or nothing ---

BASE = MINIMAL_SCENARIO.replace("duration: 10 s", "duration: 1 s")


def test_a_logs_pick_that_chooses_no_run_says_so_and_is_not_an_error(tmp_path: Path) -> None:
    (tmp_path / "base.yaml").write_text(BASE, encoding="utf-8")
    sweep = tmp_path / "s.yaml"
    sweep.write_text("scenario: base.yaml\nvary: {aircraft.mass: [900 kg, 1000 kg]}\n", encoding="utf-8")
    result = invoke("sweep", sweep, "-o", tmp_path / "out", "--no-plot", "--logs", "min:ground_contact_time_s,0")
    assert result.exit_code == 0, describe(result)  # no run touched the ground: nothing to log, which is no error
    assert result.stderr == (
        f"note: {sweep}: --logs 'min:ground_contact_time_s': no run has a number in ground_contact_time_s, "
        "so it writes no log\n"
    )
    assert sorted(p.name for p in (tmp_path / "out" / "s-runs").iterdir()) == ["s-0.mcap", "s-0.yaml"]
    quiet = invoke("sweep", sweep, "-o", tmp_path / "out", "--no-plot", "-q", "--logs", "termination=diverged")
    assert quiet.exit_code == 0, describe(quiet)
    assert quiet.stderr == ""  # -q: errors only


def test_a_sweep_whose_base_is_invalid_by_itself_names_the_base_line_once(tmp_path: Path) -> None:
    late = "controls:\n  script:\n    - {at: 5 s, thrust: 100 N}\n"
    (tmp_path / "base.yaml").write_text(BASE + late, encoding="utf-8")
    sweep = tmp_path / "s.yaml"
    sweep.write_text("scenario: base.yaml\nvary: {aircraft.mass: [900 kg, 1000 kg]}\n", encoding="utf-8")
    result = invoke("sweep", sweep, "-o", tmp_path / "out")
    assert result.exit_code == 2, describe(result)
    line = BASE.count("\n") + 3  # the script's command
    expected = f"{tmp_path / 'base.yaml'}:{line}: controls.script[0].at: is after the end of the run (1 s)"
    assert result.stderr.splitlines() == [expected]  # as `check base.yaml` says it, not at the vary entry twice
    assert invoke("check", tmp_path / "base.yaml").stderr.splitlines() == [expected]
    assert not (tmp_path / "out").exists()


def test_a_log_rate_just_past_1_over_dt_shows_the_digits_that_differ(tmp_path: Path) -> None:
    path = scenario(tmp_path, "rate", extra="outputs: {log_rate: 100.0001 Hz}\n")
    result = invoke("check", path)
    assert result.exit_code == 2, describe(result)
    assert "outputs.log_rate: must be at most 1/dt = 100 Hz, got 100.0001 Hz" in result.stderr


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (
            "world: {origin: {latitude_deg: 90.0000001}}",
            "world.origin.latitude_deg: must be at most 90 deg, got 90.0000001 deg",
        ),
        ("world: {origin: {latitude_deg: 90.0}}", None),
        (
            "controls: {limits: {pitch: 1.5707964}}",
            "controls.limits.pitch: must be at most 1.5707963 rad, got 1.5707964 rad (a number without a unit is "
            "in rad: write the unit, e.g. '1.5708 deg')",
        ),
        ("controls: {limits: {pitch: 1.5707963}}", None),
        (
            "world: {atmosphere: isa}\ncontrols: {hold: {pitch: {mach: 0.9900000001}}}",
            "controls.hold.pitch.mach: must be at most 0.99, got 0.9900000001",
        ),
        ("world: {density: -1.0e-7}", "world.density: must be greater than 0 kg/m^3, got -1e-07 kg/m^3"),
    ],
)
def test_a_bare_number_just_past_its_bound_shows_the_digits_that_differ(
    tmp_path: Path, extra: str, message: str | None
) -> None:
    path = scenario(tmp_path, "bound", extra=extra + "\n")
    result = invoke("check", path)
    if message is None:  # just inside the bound
        assert result.exit_code == 0, describe(result)
        return
    assert result.exit_code == 2, describe(result)
    line = path.read_text(encoding="utf-8").count("\n")  # the last line, the bounded field's
    assert result.stderr.splitlines() == [f"{path}:{line}: {message}"]  # was 'at most 90 deg, got 90 deg'


@pytest.mark.parametrize(("dt", "exit_code"), [("1 s", 0), ("1.000000001 s", 2)])
def test_a_dt_just_past_the_duration_shows_the_digits_that_differ(tmp_path: Path, dt: str, exit_code: int) -> None:
    path = scenario(tmp_path, "step", extra=f"dt: {dt}\n")
    path.write_text(path.read_text(encoding="utf-8").replace("dt: 0.01 s\n", ""), encoding="utf-8")
    result = invoke("check", path)
    assert result.exit_code == exit_code, describe(result)
    if exit_code:
        expected = f"{path}:12: dt: must not exceed the duration (1 s), got 1.000000001 s"  # was 'got 1 s'
        assert result.stderr.splitlines() == [expected]


def test_a_map_export_of_a_log_whose_origin_has_no_latitude_blames_the_origin(tmp_path: Path) -> None:
    from flightsim_cli.mcap_log import write_log

    log = tmp_path / "far.mcap"
    write_log(log, flat_trajectory([0.0, 1.0]), origin_latitude_deg=0.0, origin_longitude_deg=0.0,
              origin_altitude_m=1e200, metadata={})  # fmt: skip
    result = invoke("export", log, "--to", "kml")
    assert result.exit_code == 2, describe(result)
    assert result.stderr == (
        f"error: {log}: its world origin (altitude 1e+200 m) is too far from the ellipsoid to have a latitude and "
        "longitude, which a map export needs\n"
    )


def test_a_file_that_is_not_utf8_is_refused_at_the_line_of_its_first_bad_byte(tmp_path: Path) -> None:
    path = tmp_path / "latin1.yaml"
    path.write_bytes(b"name: x\nduration: 1 s\ndescription: caf\xe9\n")
    result = invoke("check", path)
    assert result.exit_code == 2, describe(result)
    assert result.stderr == f"{path}:3: is not UTF-8 text: byte 0xe9 (invalid continuation byte)\n"


def _summary_line(label: str, **figures: float) -> str:
    """The line ``label`` of the summary table of a run whose figures are 0 but ``figures``."""
    from flightsim_cli.summary import RunSummary, format_table

    zero = dict.fromkeys(RunSummary.__dataclass_fields__, 0.0)
    given = {"scenario": "s", "model": "paper", "termination": "duration", "steps": 1, "ground_contact_time_s": None}
    summary = RunSummary(**{**zero, **given, **figures})
    return next(row for row in format_table(summary).splitlines() if label in row)


@pytest.mark.parametrize(
    ("speed_mps", "shown"),
    [(999_999_999_999_999.0, "999999999999999.00 m/s"), (1e15, "1e+15 m/s"), (1e200, "1e+200 m/s")],
    ids=["just inside", "at the line", "a diverging flight's"],
)
def test_the_summary_writes_huge_figures_with_an_exponent(speed_mps: float, shown: str) -> None:
    """1e200 m/s was printed as two hundred digits."""
    line = _summary_line("final speed", final_speed_mps=speed_mps)
    assert line.split()[2:4] == shown.split(), line


@pytest.mark.parametrize(
    ("rate_mps", "shown"),
    [(-3e-12, "0.00 m/s (0 ft/min)"), (-0.0, "0.00 m/s (0 ft/min)"), (-0.006, "-0.01 m/s (-1 ft/min)")],
    ids=["rounding to zero", "negative zero", "rounding away from zero"],
)
def test_the_summary_writes_a_figure_that_rounds_to_zero_without_a_sign(rate_mps: float, shown: str) -> None:
    """A level flight's least climb rate read ``-0.00 m/s (-0 ft/min)``."""
    line = _summary_line("min climb rate", min_climb_rate_mps=rate_mps)
    assert line.split(maxsplit=3)[3] == shown, line
