"""Validation case files: the shipped ones load to SI, and bad ones are reported as FILE:LINE: field: message."""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import pytest

from flightsim_cli.core.conversions import DEG_TO_RAD, FT_TO_M, KT_TO_MPS, LB_TO_KG
from flightsim_cli.validation.cases import Case, Tolerance
from flightsim_cli.validation.figures import FIGURES
from flightsim_cli.validation.runner import load_validation_file, reference_path, shipped_case_paths
from flightsim_cli.yaml_source import InputFileError

GOOD = """\
aircraft: c172p
start:
  altitude: 500 ft
  calibrated_airspeed: 76 kt
  weight: 2400 lb
manoeuvre:
  kind: climb
  throttle: 1.0
duration: 60 s
window: {start: 30 s, end: 60 s}
models: [paper]
"""

TURN = """\
aircraft: c172p
start:
  altitude: 3000 ft
  true_airspeed: 100 kt
  weight: 1880 lb
manoeuvre:
  kind: level_turn
  bank: -30 deg
duration: 60 s
window: {start: 30 s, end: 60 s}
models: [paper, paper_gamma]
"""


def write(tmp_path: Path, text: str, name: str = "case") -> Path:
    path = tmp_path / f"{name}.yaml"
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return path


def load_case(path: Path) -> Case:
    """The one case of a case file without a grid."""
    (case,) = load_validation_file(path).cases
    return case


def problems(tmp_path: Path, text: str) -> list[str]:
    """The lines of the InputFileError that loading ``text`` raises, with the file name stripped."""
    path = write(tmp_path, text)
    with pytest.raises(InputFileError) as raised:
        load_case(path)
    return [line.removeprefix(f"{path}:") for line in str(raised.value).splitlines()]


def test_every_shipped_case_loads() -> None:
    paths = shipped_case_paths()
    assert len(paths) >= 6
    for path in paths:
        for case in load_validation_file(path).cases:
            references = path.parent.parent / "reference"
            assert reference_path(case, "prediction") == references / f"{path.stem}.json"
            assert reference_path(case, "replay") == references / "replay" / f"{path.stem}.json"
            assert "point_mass" in case.models
            assert case.regression.default == Tolerance(relative=1e-4)
            assert set(case.fidelity) == {"point_mass"}


def test_a_bad_grid_value_is_reported_once_at_its_line(tmp_path: Path) -> None:
    text = GOOD + "grid:\n  start.altitude: [1000 ft, -5 ft]\n  start.weight: [2000 lb, 2400 lb]\n"
    assert problems(tmp_path, text) == ["13: grid.start.altitude[1]: must be greater than 0 m, got '-5 ft'"]


def test_a_grid_names_its_own_bad_value_and_a_field_keeps_its_name(tmp_path: Path) -> None:
    """The grid's value is named by its place in the grid; a bad field the grid does not vary, by its path."""
    text = GOOD.replace("throttle: 1.0", "throttle: 2.0") + "grid:\n  start.weight: [2000 lb, 2400 lb, 9 m]\n"
    assert problems(tmp_path, text) == [
        "8: manoeuvre.throttle: must be from 0 to 1 (JSBSim's normalised command), got 2",
        "13: grid.start.weight[2]: '9 m' is not a mass (expected a unit convertible to kg, e.g. '2400 lb')",
    ]


def test_a_grid_duration_shorter_than_the_window_is_blamed_at_its_value(tmp_path: Path) -> None:
    """It was reported at window.end's line (10), which every other point of the grid flies."""
    text = GOOD + "grid:\n  start.weight: [2000 lb, 2400 lb]\n  duration: [60 s, 20 s]\n"
    assert problems(tmp_path, text) == [
        "14: grid.duration[1]: the flight (20 s) ends before the window does (window.end: 60 s)"
    ]
    longer = GOOD + "grid:\n  duration: [60 s, 90 s]\n"  # just inside: the window ends with the shortest flight
    assert len(load_validation_file(write(tmp_path, longer)).cases) == 2


@pytest.mark.parametrize(
    ("bank", "message"),
    [
        ("30", "got 1718.87 deg (a number without a unit is in rad: write the unit, e.g. '30 deg')"),
        ("'30 rad'", "got 1718.87 deg"),  # the unit written: no hint
    ],
)
def test_a_bank_without_a_unit_is_said_to_be_read_in_radians(tmp_path: Path, bank: str, message: str) -> None:
    (line,) = problems(tmp_path, TURN.replace("bank: -30 deg", f"bank: {bank}"))
    assert line.startswith("8: manoeuvre.bank: a level turn's bank must be ")
    assert line.endswith(message)


def test_an_empty_grid_exclusion_is_refused_at_its_line(tmp_path: Path) -> None:
    """It matched, and excluded, every point: reported at the grid's line as "excludes every one of its points"."""
    grid = "grid:\n  start.weight: [2000 lb, 2400 lb]\n"
    text = GOOD + grid + "grid_exclude:\n  - {start.weight: 2400 lb}\n  - {}\n"
    assert problems(tmp_path, text) == [
        "16: grid_exclude[1]: an exclusion names at least one grid field and its value, got {}"
    ]
    one = GOOD + grid + "grid_exclude:\n  - {start.weight: 2400 lb}\n"  # just inside: one field excludes one point
    assert len(load_validation_file(write(tmp_path, one)).cases) == 1


def test_a_case_is_read_in_si(tmp_path: Path) -> None:
    case = load_case(write(tmp_path, GOOD, "climb"))
    assert case.name == "climb"
    assert case.description == "climb"
    assert case.start.altitude_m == pytest.approx(500 * FT_TO_M)
    assert case.start.airspeed_mps == pytest.approx(76 * KT_TO_MPS)
    assert case.start.airspeed_kind == "calibrated"
    assert case.start.weight_kg == pytest.approx(2400 * LB_TO_KG)
    assert case.start.loading == "payload"
    assert case.start.payload_stations is None
    assert case.manoeuvre.kind == "climb"
    assert case.manoeuvre.throttle == 1.0
    assert case.manoeuvre.mixture == 1.0
    assert (case.window.start_s, case.window.end_s, case.duration_s) == (30.0, 60.0, 60.0)
    assert case.reference_path == tmp_path / "climb.reference.json"
    assert case.flights == ("jsbsim", "paper")


def test_a_turn_case_and_its_tolerances(tmp_path: Path) -> None:
    text = TURN + textwrap.dedent("""\
        autopilot:
          sideslip_p: 0.1
          settle: {bank: 1 deg}
        regression:
          default: 0.1%
          paper: {default: 1%, turn_rate: {absolute: 0.01 deg/s, relative: 2%}}
        fidelity:
          paper: {turn_radius: 3%}
        replay_fidelity:
          paper_gamma: {turn_radius: 3%, load_factor: 0.01}
        jsbsim_properties: {fcs/advance-cmd-norm: 0}
        """)
    case = load_case(write(tmp_path, text))
    assert case.start.airspeed_kind == "true"
    assert case.manoeuvre.bank_rad == pytest.approx(-30 * DEG_TO_RAD)
    assert case.gains.sideslip_p == 0.1
    assert case.gains.bank_p == 0.05  # the others keep their defaults
    assert case.settle.bank_rad == pytest.approx(DEG_TO_RAD)
    bands = case.regression
    assert bands.band_for("jsbsim", "turn_rate") == Tolerance(relative=1e-3)
    assert bands.band_for("paper", "load_factor") == Tolerance(relative=1e-2)
    assert bands.band_for("paper", "turn_rate") == Tolerance(absolute=pytest.approx(0.01 * DEG_TO_RAD), relative=0.02)
    assert case.fidelity == {"paper": {"turn_radius": Tolerance(relative=0.03)}}
    assert case.replay_fidelity == {
        "paper_gamma": {"turn_radius": Tolerance(relative=0.03), "load_factor": Tolerance(0.01)}
    }
    assert case.jsbsim_properties == {"fcs/advance-cmd-norm": 0.0}


def test_a_grid_is_one_case_per_point_less_the_excluded(tmp_path: Path) -> None:
    text = TURN + textwrap.dedent("""        grid:
          manoeuvre.bank: [15 deg, 30 deg]
          start.calibrated_airspeed: [80 kt, 100 kt, 120 kt]
        grid_exclude:
          - {manoeuvre.bank: 30 deg, start.calibrated_airspeed: 80 kt}
        """)
    case_file = load_validation_file(write(tmp_path, text, "turns"))
    names = [case.name for case in case_file.cases]
    assert names == [
        "turns[bank=15 deg, calibrated_airspeed=80 kt]",
        "turns[bank=15 deg, calibrated_airspeed=100 kt]",
        "turns[bank=15 deg, calibrated_airspeed=120 kt]",
        "turns[bank=30 deg, calibrated_airspeed=100 kt]",
        "turns[bank=30 deg, calibrated_airspeed=120 kt]",
    ]
    last = case_file.cases[-1]
    assert last.manoeuvre.bank_rad == pytest.approx(30 * DEG_TO_RAD)
    assert (last.start.airspeed_kind, last.start.airspeed_mps) == ("calibrated", pytest.approx(120 * KT_TO_MPS))
    assert last.slug == "turns_bank-30deg_calibrated_airspeed-120kt"
    assert last.grid_point == (("manoeuvre.bank", "30 deg"), ("start.calibrated_airspeed", "120 kt"))
    assert {reference_path(case, "prediction") for case in case_file.cases} == {tmp_path / "turns.reference.json"}
    assert case_file.grid == (
        ("manoeuvre.bank", ("15 deg", "30 deg")),
        ("start.calibrated_airspeed", ("80 kt", "100 kt", "120 kt")),
    )


def test_tolerance_bands_and_their_description() -> None:
    spec = FIGURES["flight_path_angle"]
    both = Tolerance(absolute=0.5 * DEG_TO_RAD, relative=0.05)
    assert both.band(0.1) == pytest.approx(0.5 * DEG_TO_RAD + 0.005)
    assert both.band(-0.1) == both.band(0.1)
    assert Tolerance(absolute=1.0).band(math.nan) == 1.0
    assert both.describe(spec) == "0.5 deg + 5%"
    assert Tolerance(relative=0.05).describe(spec) == "5%"


BAD_CASES = [
    # (what is changed, the text, an expected "LINE: field: message" of the error)
    ("unknown field", GOOD + "durration: 60 s\n", "12: durration: unknown field; did you mean 'duration'?"),
    ("unknown aircraft", GOOD.replace("c172p", "c127p"), "1: aircraft: JSBSim has no aircraft 'c127p'; did you mean"),
    (
        "two airspeeds",
        GOOD.replace("  weight:", "  true_airspeed: 80 kt\n  weight:"),
        "5: start.true_airspeed: give exactly one of calibrated_airspeed and true_airspeed (both are given)",
    ),
    (
        "no airspeed",
        GOOD.replace("  calibrated_airspeed: 76 kt\n", ""),
        "2: start: give exactly one of calibrated_airspeed and true_airspeed (neither is given)",
    ),
    ("wrong unit", GOOD.replace("500 ft", "500 kt"), "3: start.altitude: '500 kt' is not a length"),
    (
        "wrong type",
        GOOD.replace("2400 lb", "true"),
        "5: start.weight: expected a number or a string with a unit, got a boolean (true)",
    ),
    ("zero weight", GOOD.replace("2400 lb", "0 lb"), "5: start.weight: must be greater than 0 kg, got '0 lb'"),
    ("missing field", GOOD.replace("duration: 60 s\n", ""), "duration: is required"),
    ("missing section", GOOD.replace("  altitude", "  xaltitude").split("start:")[0] + "x: 1\n", "start: is required"),
    (
        "window beyond the flight",
        GOOD.replace("end: 60 s", "end: 90 s"),
        "10: window.end: the window ends at 90 s, after the flight (60 s)",
    ),
    (
        "empty window",
        GOOD.replace("start: 30 s, end: 60 s", "start: 30 s, end: 30.5 s"),
        "10: window.end: the window must last at least 1 s",
    ),
    ("throttle above 1", GOOD.replace("throttle: 1.0", "throttle: 1.5"), "8: manoeuvre.throttle: must be from 0 to 1"),
    ("unknown manoeuvre", GOOD.replace("kind: climb", "kind: loop"), "7: manoeuvre.kind: must be one of climb"),
    (
        "turn field in a climb",
        GOOD.replace("throttle: 1.0", "throttle: 1.0\n  bank: 30 deg"),
        "9: manoeuvre.bank: unknown field; expected one of: kind, throttle, mixture",
    ),
    ("bank too steep", TURN.replace("-30 deg", "85 deg"), "8: manoeuvre.bank: a level turn's bank must be 5 to 75 deg"),
    ("unknown model", GOOD.replace("[paper]", "[papr]"), "11: models[0]: no model 'papr' is registered; did you mean"),
    ("model twice", GOOD.replace("[paper]", "[paper, paper]"), "11: models[1]: model 'paper' is listed twice"),
    ("no models", GOOD.replace("[paper]", "[]"), "11: models: must list at least one model"),
    ("latitude", GOOD.replace("  weight", "  latitude: 95 deg\n  weight"), "start.latitude: must be within +-89 deg"),
    (  # 45 rad: it said only "got 2578.31 deg", of a latitude written 45
        "latitude without a unit",
        GOOD.replace("  weight", "  latitude: 45\n  weight"),
        "5: start.latitude: must be within +-89 deg, got 2578.31 deg (a number without a unit is in rad: write the "
        "unit, e.g. '45 deg')",
    ),
    (  # flown as 7 rad (41 deg), where a scenario's initial.heading: 7 is refused so
        "heading without a unit",
        GOOD.replace("  weight", "  heading: 7\n  weight"),
        "5: start.heading: a number without a unit is in rad, and 7 rad is more than a turn (6.28319 rad either way): "
        "write the unit, e.g. '7 deg'",
    ),
    (
        "stations with fuel",
        GOOD.replace("  weight: 2400 lb", "  weight: 2400 lb\n  loading: fuel\n  payload_stations: [1]"),
        "start.payload_stations: applies only to loading: payload",
    ),
    (
        "figure not in a climb",
        GOOD + "regression:\n  jsbsim: {turn_rate: 1%}\n",
        "13: regression.jsbsim.turn_rate: is not measured in a climb",
    ),
    (
        "comparison figure for JSBSim",
        GOOD + "regression:\n  jsbsim: {altitude_rms_difference: 1 ft}\n",
        "regression.jsbsim.altitude_rms_difference: compares a model with JSBSim",
    ),
    (
        "unknown figure",
        GOOD + "regression:\n  paper: {climb_rat: 1%}\n",
        "13: regression.paper.climb_rat: no figure 'climb_rat'; did you mean 'climb_rate'?",
    ),
    (
        "absolute default",
        GOOD + "regression:\n  default: 1 ft\n",
        "13: regression.default: a default applies to figures of different units: give it as a percentage",
    ),
    # Tolerances are read as compare reads its own (flightsim_cli.tolerances), with the same words: a NaN or an
    # infinite one is refused, not dropped (a limit missing) nor kept (every check OUTSIDE, or none).
    *[
        (f"{written} {where}", GOOD + text.format(written), f"13: {field}: {shown} is not a finite number")
        for written, shown in [
            ("nan%", "nan"),
            ("inf%", "inf"),
            ("-inf %", "-inf"),
            ("1e400%", "'1e400%'"),
            (".nan", "nan"),
        ]
        for where, text, field in [
            ("regression default", "regression:\n  default: {{relative: {}}}\n", "regression.default.relative"),
            (
                "fidelity limit",
                "fidelity:\n  paper: {{climb_rate: {{relative: {}}}}}\n",
                "fidelity.paper.climb_rate.relative",
            ),
        ]
    ],
    # a typo of a percentage is refused, not read as percent squared (a band 100x tighter: 'allowed 0.05%')
    *[
        (f"{written} {where}", GOOD + text.format(written), f"13: {field}: '{written}' is not a relative tolerance")
        for written in ("5 %%", "5%%", "5 % %")
        for where, text, field in [
            ("limit", "fidelity:\n  paper: {{climb_rate: {}}}\n", "fidelity.paper.climb_rate"),
            ("regression default", "regression:\n  default: {}\n", "regression.default"),
            (
                "relative part",
                "fidelity:\n  paper: {{climb_rate: {{relative: {}}}}}\n",
                "fidelity.paper.climb_rate.relative",
            ),
        ]
    ],
    ("nan% default", GOOD + "regression:\n  default: nan%\n", "13: regression.default: nan is not a finite number"),
    ("inf% default", GOOD + "regression:\n  default: inf%\n", "13: regression.default: inf is not a finite number"),
    ("nan% limit", GOOD + "fidelity:\n  paper: {climb_rate: nan%}\n", "13: fidelity.paper.climb_rate: nan is not a"),
    (
        "infinite absolute",
        GOOD + "fidelity:\n  paper: {altitude_gain: .inf}\n",
        "13: fidelity.paper.altitude_gain: inf is not a finite number",
    ),
    (
        "infinite absolute in a mapping",
        GOOD + "fidelity:\n  paper: {altitude_gain: {absolute: .inf}}\n",
        "13: fidelity.paper.altitude_gain.absolute: inf is not a finite number",
    ),
    (
        "negative tolerance",
        GOOD + "regression:\n  default: -1%\n",
        "13: regression.default: a tolerance must not be negative, got '-1%'",
    ),
    (
        "negative relative",
        GOOD + "regression:\n  default: {relative: -0.01}\n",
        "13: regression.default.relative: a tolerance must not be negative, got -0.01",
    ),
    (
        "negative absolute",
        GOOD + "fidelity:\n  paper: {altitude_gain: -1 ft}\n",
        "13: fidelity.paper.altitude_gain: a tolerance must not be negative, got '-1 ft'",
    ),
    (
        "tolerance of the wrong kind",
        GOOD + "fidelity:\n  paper: {climb_rate: 5 deg}\n",
        "13: fidelity.paper.climb_rate: '5 deg' is not a speed",
    ),
    (
        "fidelity for a model not flown",
        GOOD + "fidelity:\n  paper_gamma: {climb_rate: 5%}\n",
        "13: fidelity.paper_gamma: model 'paper_gamma' is not flown in this case: add it to models",
    ),
    (
        "flight not in the case",
        GOOD + "regression:\n  point_mass: {climb_rate: 5%}\n",
        "13: regression.point_mass: no flight 'point_mass' in this case",
    ),
    (
        "relative limit on a difference",
        GOOD + "fidelity:\n  paper: {altitude_rms_difference: 5%}\n",
        "13: fidelity.paper.altitude_rms_difference: is a difference from JSBSim (0 when equal): give an absolute",
    ),
    (
        "unknown gain",
        GOOD + "autopilot:\n  bank_pp: 0.1\n",
        "13: autopilot.bank_pp: unknown field; did you mean 'bank_p'?",
    ),
    ("negative gain", GOOD + "autopilot:\n  bank_p: -0.1\n", "13: autopilot.bank_p: a gain must not be negative"),
    (
        "empty reference",
        GOOD + "reference: ''\n",
        "12: reference: is empty: give the file's name, e.g. case.reference.json",
    ),
    ("reference a folder", GOOD + "reference: refs/\n", "12: reference: 'refs/' names a folder: give the file's name"),
    ("reference ..", GOOD + "reference: ../..\n", "12: reference: '../..' names a folder: give the file's name"),
    ("replay reference a folder", GOOD + "replay_reference: r/.\n", "12: replay_reference: 'r/.' names a folder"),
    (  # it read "a grid varies one of start.altitude, ...; expected one of: start.altitude, ...": the list twice
        "grid of an unknown field",
        GOOD + "grid:\n  nosuch: [1, 2]\n",
        "13: grid.nosuch: is not a field a grid varies; expected one of: start.altitude, start.calibrated_airspeed,",
    ),
    (
        "grid axis empty",
        GOOD + "grid:\n  duration: []\n",
        "13: grid.duration: must be a non-empty list of values, got an empty list",
    ),
    (  # validate's traceback: "ValueError: embedded null byte"
        "reference with a NUL",
        GOOD + 'reference: "r\\x00.json"\n',
        "12: reference: 'r\\x00.json' holds a NUL character ('\\x00'), which no path can",
    ),
    (  # --update-reference --replay replaced the prediction's references with the replay's, and the other way
        "one file for both modes",
        GOOD + "reference: r.json\nreplay_reference: ./r.json\n",
        "13: replay_reference: is the file of reference too, './r.json': give each mode a file of its own",
    ),
    ("bad YAML", GOOD + "window: [\n", "invalid YAML"),
    ("duplicate key", GOOD + "duration: 30 s\n", "12: duration: duplicate key"),
    ("not a mapping", "- a\n- b\n", "1: a validation case file must be a YAML mapping of fields, not a list"),
]


@pytest.mark.parametrize(
    ("text", "expected"), [(text, expected) for _, text, expected in BAD_CASES], ids=[name for name, *_ in BAD_CASES]
)
def test_bad_case_files_are_reported_by_line_and_field(tmp_path: Path, text: str, expected: str) -> None:
    lines = problems(tmp_path, text)
    assert any(expected in line for line in lines), lines


def test_a_grid_value_given_twice_is_one_problem_at_its_line(tmp_path: Path) -> None:
    # each point of the repeated value was a line "... and ... give their outputs one name": 10 x 2 of them here
    weights = ", ".join(f"{2000 + 10 * k} lb" for k in range(10))
    grid = (
        f"grid:\n  start.altitude: [500 ft, 1000 ft, 500 ft]\n  start.weight: [{weights}]\n  duration: [60 s, 90 s]\n"
    )
    assert problems(tmp_path, GOOD + grid) == [
        "13: grid.start.altitude[2]: '500 ft' is given twice: give each value once"
    ]


def test_all_problems_of_a_file_are_reported_at_once(tmp_path: Path) -> None:
    text = GOOD.replace("500 ft", "-5 ft").replace("throttle: 1.0", "throttle: 2").replace("[paper]", "[x]")
    lines = problems(tmp_path, text)
    assert [line.split(":")[0] for line in lines] == ["3", "8", "11"], lines


def test_an_aircraft_written_as_a_number_is_one_line(tmp_path: Path) -> None:
    """``aircraft: 737`` also said "JSBSim has no aircraft ''" (fuzzing)."""
    lines = problems(tmp_path, GOOD.replace("aircraft: c172p", "aircraft: 737"))
    assert lines == ["1: aircraft: must be a string, got the number 737 (quote it for a name: '737')"]
