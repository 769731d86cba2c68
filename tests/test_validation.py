"""flightsim validate end to end: the shipped suite against live JSBSim and the committed reference results.

The shipped suite is predicted once per module (its JSON, JUnit and table kept), the six single cases are
replayed once, and three cases are run once with the report; the tests read what they wrote. Everything goes
through the click command with CliRunner, as a user or CI runs it. Every fidelity verdict is recomputed from
the figures in the JSON and the limits in the case files, and each limit of the shipped cases (issue 8's, for
the point-mass model's predictions) is its own test, case x figure.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
import shutil
import textwrap
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from click.testing import CliRunner, Result

from flightsim_cli.core.conversions import DEG_TO_RAD, FPM_TO_MPS, LB_TO_KG
from flightsim_cli.core.trajectory import Trajectory
from flightsim_cli.mcap_log import read_log
from flightsim_cli.validation import models, prediction, runner
from flightsim_cli.validation.calibration import CalibrationError
from flightsim_cli.validation.cases import Case, Tolerance
from flightsim_cli.validation.cli import validate
from flightsim_cli.validation.jsbsim_flight import fly
from flightsim_cli.validation.readme_tables import TABLES
from flightsim_cli.validation.runner import load_validation_file, run_case, shipped_case_paths
from tests.conftest import foxglove_check
from tests.reports import junit_root, valid_output

CASE_FILES = {path.stem: path for path in shipped_case_paths()}
CASES: dict[str, Case] = {case.name: case for path in CASE_FILES.values() for case in load_validation_file(path).cases}
SINGLE = ("c172p-climb", "c172p-turn-30", "c172p-turn-45", "c172p-turn-60", "737-climb", "737-turn")
REPORTED = ("c172p-turn-30", "737-level-turns", "c172p-climb")  # the case files run with --report
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"

# Issue 8's limits on the point-mass model's predictions, as the issue states them, and issue 5's on the replay.
# The case files must hold exactly these: a limit is never widened to pass; one not met stays failing, below.
_C172P_CLIMB = {"climb_rate": Tolerance(relative=0.05), "flight_path_angle": Tolerance(absolute=0.5 * DEG_TO_RAD)}
_C172P_TURN = {"turn_rate": Tolerance(relative=0.02), "turn_radius": Tolerance(relative=0.03)}
_737_CLIMB = {"climb_rate": Tolerance(relative=0.10), "flight_path_angle": Tolerance(relative=0.10)}
_737_TURN = {"turn_rate": Tolerance(relative=0.10), "turn_radius": Tolerance(relative=0.10)}


def issue_limits(case: Case) -> dict[str, Tolerance]:
    """Issue 8's limits for the point-mass model's prediction of ``case``."""
    climb = case.manoeuvre.kind == "climb"
    if case.aircraft == "c172p":
        return _C172P_CLIMB if climb else _C172P_TURN
    return _737_CLIMB if climb else _737_TURN


# Limits measured not to be met: (case, model, figure) -> "measured: X against Y; cause". Each is a strict xfail,
# so the day the model meets the limit the test fails and says to take the entry out (validation/README.md).
_THIN_AIR = (
    "at 8000 ft the c172p's engine at full rich mixture has little power to spare (it loses 72% of its thrust from "
    "7000 to 9000 ft and has none from 9204 ft), so the climb rate is a small difference of two large forces: the "
    "thrust table, linear in density between its 1000-ft rows, gives {thrust} less in the window than JSBSim flies, "
    "and the envelope polar {drag} more drag at the trim, which together take {climb} off the climb rate (make "
    "measurements prints the engine's, the thrust's and the drag's figures)"
)
KNOWN_MISSES: dict[tuple[str, str, str], str] = {
    ("c172p-climbs[weight=2000 lb, altitude=8000 ft]", "point_mass", "climb_rate"): "measured 122.4 ft/min against "
    "JSBSim's 201.5 (-39.3%, limit 5%): " + _THIN_AIR.format(thrust="4.7%", drag="3.4%", climb="39%"),
    ("c172p-climbs[weight=2000 lb, altitude=8000 ft]", "point_mass", "flight_path_angle"): "measured 0.837 deg "
    "against JSBSim's 1.342 (-0.506 deg, limit 0.5 deg): " + _THIN_AIR.format(thrust="4.7%", drag="3.4%", climb="39%"),
    ("c172p-climbs[weight=2400 lb, altitude=8000 ft]", "point_mass", "climb_rate"): "measured 61.1 ft/min against "
    "JSBSim's 98.5 (-38.0%, limit 5%): " + _THIN_AIR.format(thrust="2.4%", drag="1.4%", climb="38%"),
}
MISSING_CASES = {case for case, _, _ in KNOWN_MISSES}


def fidelity_params() -> list[object]:
    """Every (case, model, figure) prediction limit of the shipped cases, strict xfails for the known misses."""
    params = []
    for case in CASES.values():
        for model, table in case.fidelity.items():
            for figure in table:
                key = (case.name, model, figure)
                marks = [pytest.mark.xfail(strict=True, reason=KNOWN_MISSES[key])] if key in KNOWN_MISSES else []
                params.append(pytest.param(*key, marks=marks, id="-".join(key)))
    return params


def invoke(*args: str | Path) -> Result:
    """Run ``flightsim validate ARGS``; the result keeps stdout and stderr apart."""
    return CliRunner().invoke(validate, [str(arg) for arg in args], catch_exceptions=False)


def explain(result: Result) -> str:
    """What a failing assertion shows: exit code, stdout and stderr."""
    return f"exit {result.exit_code}\n--- stdout\n{result.stdout[-6000:]}\n--- stderr\n{result.stderr}"


@dataclass(frozen=True)
class Run:
    """One run of flightsim validate: the CLI result and its JSON (and where the other outputs are)."""

    result: Result
    folder: Path

    @property
    def data(self) -> dict[str, Any]:
        """The JSON output."""
        return json.loads((self.folder / "results.json").read_text(encoding="utf-8"))

    def case(self, name: str) -> dict[str, Any]:
        """One case of the JSON output."""
        return next(case for case in self.data["cases"] if case["name"] == name)

    def figures(self) -> dict[str, dict[str, dict[str, float | None]]]:
        """case -> flight -> figure -> value (SI), from the JSON output."""
        return {c["name"]: {n: f["figures"] for n, f in c["flights"].items()} for c in self.data["cases"]}


def run(folder: Path, *args: str | Path) -> Run:
    folder.mkdir(parents=True, exist_ok=True)
    return Run(invoke("--json", folder / "results.json", "--junit", folder / "results.xml", *args), folder)


@pytest.fixture(scope="module")
def suite(tmp_path_factory: pytest.TempPathFactory) -> Run:
    """Every shipped case, predicted."""
    folder = tmp_path_factory.mktemp("prediction")
    return run(folder, "--table", folder / "table.md")


@pytest.fixture(scope="module")
def replay(tmp_path_factory: pytest.TempPathFactory) -> Run:
    """Issue 5's six single cases, replayed (with the table)."""
    folder = tmp_path_factory.mktemp("replay")
    return run(folder, "--replay", "--table", folder / "table.md", *(CASE_FILES[name] for name in SINGLE))


@pytest.fixture(scope="module")
def reported(tmp_path_factory: pytest.TempPathFactory) -> Run:
    """Three case files (a grid among them) predicted with the report."""
    folder = tmp_path_factory.mktemp("report")
    return run(folder, "--report", folder / "report", *(CASE_FILES[name] for name in REPORTED))


def recomputed_verdict(check: dict[str, Any]) -> bool:
    """A check's verdict from its value, target and limit alone: |value - target| <= abs + rel |target|."""
    value, target = check["value"], check["target"]
    if value is None or target is None:
        return check["kind"] == "regression" and value is None and target is None and not check["note"]
    band = check["absolute_tolerance"] + check["relative_tolerance"] * abs(target)
    return abs(value - target) <= band


# --- the shipped suite, predicted ----------------------------------------------------------------------------


def test_the_required_cases_are_shipped_with_references_in_both_modes() -> None:
    for name in SINGLE:
        assert name in CASE_FILES
        assert runner.reference_path(CASES[name], "replay").is_file(), name
    for case in CASES.values():
        assert runner.reference_path(case, "prediction").is_file(), case.name
    envelope = {name for name, case in CASES.items() if case.grid_point}
    assert len(envelope) >= 30


def test_every_verdict_recomputed_from_the_figures_and_limits_agrees(suite: Run) -> None:
    """Each check of each case against |value - target| <= abs + rel |target|; the statuses and the exit follow."""
    data = suite.data
    assert {case["name"] for case in data["cases"]} == set(CASES)
    failed_cases = set()
    for case in data["cases"]:
        verdicts = [recomputed_verdict(check) for check in case["checks"]]
        assert [check["passed"] for check in case["checks"]] == verdicts, case["name"]
        assert case["status"] in ("pass", "fail"), (case["name"], case["problem"])
        assert (case["status"] == "pass") == all(verdicts), case["name"]
        if not all(verdicts):
            failed_cases.add(case["name"])
    assert failed_cases == MISSING_CASES
    assert suite.result.exit_code == (1 if failed_cases else 0), explain(suite.result)
    assert data["passed"] == (not failed_cases)


def test_the_fidelity_checks_are_the_case_files_limits_on_jsbsims_figures(suite: Run) -> None:
    for name, case in CASES.items():
        figures = suite.figures()[name]
        checks = [c for c in suite.case(name)["checks"] if c["kind"] == "fidelity"]
        expected = {(model, figure) for model, table in case.fidelity.items() for figure in table}
        assert {(c["flight"], c["figure"]) for c in checks} == expected
        for check in checks:
            assert check["value"] == figures[check["flight"]][check["figure"]]
            assert check["target"] == figures["jsbsim"][check["figure"]]
            tolerance = case.fidelity[check["flight"]][check["figure"]]
            assert (check["absolute_tolerance"], check["relative_tolerance"]) == (
                tolerance.absolute,
                tolerance.relative,
            )


def test_the_case_files_hold_the_issues_limits_unwidened() -> None:
    for name, case in CASES.items():
        assert dict(case.fidelity) == {"point_mass": issue_limits(case)}, name
        if name in SINGLE:
            assert dict(case.replay_fidelity) == {"point_mass": issue_limits(case)}, name
    for key in KNOWN_MISSES:
        assert key[0] in CASES, key  # an expected failure names a limit that exists


@pytest.mark.parametrize(("case", "model", "figure"), fidelity_params())
def test_fidelity_limit(suite: Run, case: str, model: str, figure: str) -> None:
    """One prediction limit of one case, recomputed from the figures flightsim validate measured."""
    figures = suite.figures()[case]
    value, target = figures[model][figure], figures["jsbsim"][figure]
    tolerance = CASES[case].fidelity[model][figure]
    assert value is not None, f"{case}: {model} has no {figure}"
    band = tolerance.absolute + tolerance.relative * abs(target)
    assert abs(value - target) <= band, (
        f"{case}: {model} {figure} = {value:.6g} against JSBSim's {target:.6g} (SI), difference "
        f"{value - target:+.6g} ({100 * (value - target) / abs(target):+.3f}%), allowed {band:.6g}"
    )


def test_the_table_is_the_one_validate_prints(suite: Run) -> None:
    table = (suite.folder / "table.md").read_text(encoding="utf-8").splitlines()
    assert table[0] == "| case file | model | figure | JSBSim | largest error | limit | within |"
    rows = {tuple(cell.strip() for cell in line.strip("|").split("|")[:3]) for line in table[2:]}
    for path, case_file in ((p, load_validation_file(p)) for p in CASE_FILES.values()):
        for figure in case_file.cases[0].fidelity["point_mass"]:
            label = runner.FIGURES[figure].label
            assert (path.stem, "point_mass", label) in rows, (path.stem, figure)


def test_prediction_is_said_in_every_output(suite: Run) -> None:
    assert suite.result.stdout.startswith("mode: prediction: our models trim themselves at the case's start")
    assert "nothing of JSBSim's flight enters them" in suite.result.stdout.splitlines()[0]
    data = suite.data
    assert data["mode"] == "prediction"
    for case in data["cases"]:
        assert case["mode"] == "prediction"
        assert {flight["mode"] for flight in case["flights"].values()} == {"prediction"}
        flown = set(case["flights"])
        assert {"jsbsim", "point_mass"} <= flown <= {"jsbsim", "paper", "point_mass"}, case["name"]  # no paper_gamma
        if "paper" not in flown:  # a paper flight that was lost (its undamped climb leaves the atmosphere) says so
            assert any(note.startswith("paper: its flight was lost") for note in case["notes"]), case["name"]
    assert "paper_gamma: a replay pairing only" in suite.result.stdout


def test_the_predictions_report_their_trims_and_the_new_figures(suite: Run) -> None:
    figures = suite.figures()
    climb, turn = figures["c172p-climb"], figures["c172p-turn-30"]
    for flight in ("jsbsim", "point_mass"):
        for name in ("trim_alpha", "trim_pitch", "trim_thrust", "trim_throttle", "mean_thrust", "mean_throttle"):
            assert climb[flight][name] is not None, (flight, name)
        assert climb[flight]["time_to_climb"] is None  # 60 s at about 880 ft/min do not gain 1000 ft
        assert climb[flight]["mean_throttle"] == pytest.approx(1.0)  # the climb is at full throttle
        assert turn[flight]["held_speed"] == pytest.approx(95.0 * 0.514444, rel=1e-3)  # 95 KCAS held
    long_climb = figures["c172p-climbs[weight=2400 lb, altitude=500 ft]"]
    assert 60.0 < long_climb["jsbsim"]["time_to_climb"] < 80.0  # 1000 ft at about 880 ft/min
    assert long_climb["point_mass"]["time_to_climb"] == pytest.approx(long_climb["jsbsim"]["time_to_climb"], rel=0.1)
    assert turn["paper"]["trim_alpha"] == pytest.approx(0.0, abs=1e-6)  # the paper's design point: alpha = 0
    assert re.search(r"^  point_mass: predicted from c172p\.yaml at 1088\.62 kg", suite.result.stdout, re.MULTILINE)


def test_jsbsim_sanity_figures(suite: Run) -> None:
    """jsbsim-notes.md: c172p climb ~880 fpm (30-60 s), 30-degree turn ~6.27 deg/s; else the set-up is wrong."""
    figures = suite.figures()
    climb = figures["c172p-climb"]["jsbsim"]
    assert climb["climb_rate"] == pytest.approx(880.0 * FPM_TO_MPS, rel=0.10)
    assert climb["flight_path_angle"] == pytest.approx(6.5 * DEG_TO_RAD, rel=0.10)
    turn = figures["c172p-turn-30"]["jsbsim"]
    assert turn["turn_rate"] == pytest.approx(6.27 * DEG_TO_RAD, rel=0.03)
    assert turn["turn_rate"] < turn["turn_rate_coordinated"]  # JSBSim turns a little slower than g tan(phi)/V


def test_turn_figures_follow_the_bank_and_the_paper_model_cannot_yaw(suite: Run) -> None:
    figures = suite.figures()
    rates = [figures[f"c172p-turn-{bank}"]["jsbsim"]["turn_rate"] for bank in (30, 45, 60)]
    assert rates == sorted(rates)
    for bank in (30, 45, 60):
        flights = figures[f"c172p-turn-{bank}"]
        jsbsim, point_mass = flights["jsbsim"], flights["point_mass"]
        assert jsbsim["load_factor"] == pytest.approx(1.0 / math.cos(bank * DEG_TO_RAD), rel=0.02)
        assert abs(jsbsim["altitude_change"]) < 1.0  # m: the autopilot held the altitude
        assert abs(point_mass["altitude_change"]) < 1.0  # and so did the point mass's own altitude hold
        assert flights["paper"]["heading_change"] == 0.0  # the paper's model cannot yaw
        assert point_mass["turn_rate"] == pytest.approx(point_mass["turn_rate_coordinated"], rel=0.002)
        assert point_mass["heading_change"] == pytest.approx(jsbsim["heading_change"], rel=0.03)


def _altered(trajectory: Trajectory) -> Trajectory:
    """JSBSim's trajectory changed everywhere after t = 0: thrust doubled, attitude and position moved."""
    later = trajectory.time_s > 0.0
    columns = dict(trajectory.columns)
    for name, change in (("thrust_n", 2.0), ("pitch_rad", 0.1), ("bank_rad", 0.2), ("altitude_m", 100.0)):
        values = columns[name].copy()
        values[later] = values[later] * change if name == "thrust_n" else values[later] + change
        columns[name] = values
    return Trajectory(columns, trajectory.events)


def test_nothing_of_jsbsims_flight_enters_a_prediction(monkeypatch: pytest.MonkeyPatch) -> None:
    """JSBSim's flight altered after t = 0 (and its trim ignored): our models fly exactly the same."""
    case = CASES["c172p-turn-30"]
    honest = run_case(case, None, update_reference=True)

    def altered_fly(flown: Case) -> Any:
        flight = fly(flown)
        return dataclasses.replace(
            flight,
            trajectory=_altered(flight.trajectory),
            trim=dataclasses.replace(flight.trim, alpha_rad=1.0, pitch_rad=1.0, thrust_n=1.0, throttle=0.1),
        )

    monkeypatch.setattr(runner, "fly", altered_fly)
    tampered = run_case(case, None, update_reference=True)
    for name in ("paper", "point_mass"):
        ours, again = honest.flight(name).trajectory, tampered.flight(name).trajectory
        assert all(np.array_equal(ours[column], again[column]) for column in ours.columns), name
    assert tampered.flight("jsbsim").figures["trim_alpha"] == 1.0  # the tampering did reach JSBSim's side


# --- the replay, a kinematic check ---------------------------------------------------------------------------


def test_the_replay_is_labelled_a_kinematic_check_and_meets_issue_5s_limits(replay: Run) -> None:
    assert replay.result.stdout.startswith("mode: replay, a kinematic check: our models are fed JSBSim's")
    data = replay.data
    assert data["mode"] == "replay"
    for case in data["cases"]:
        assert {flight["mode"] for flight in case["flights"].values()} == {"replay"}
        assert set(case["flights"]) == {"jsbsim", "paper", "paper_gamma", "point_mass"}
        verdicts = [recomputed_verdict(check) for check in case["checks"]]
        assert [check["passed"] for check in case["checks"]] == verdicts, case["name"]
        assert all(verdicts), case["name"]
        calibrated = case["flights"]["point_mass"]["parameters"]
        assert 4.0 < calibrated["lift_slope_per_rad"] < 6.5, case["name"]
    assert replay.result.exit_code == 0, explain(replay.result)
    out = replay.result.stdout
    assert len(re.findall(r"^  point_mass: calibrated from 5 straight trims at [\d.]+ KTAS", out, re.MULTILINE)) == 6
    assert "our models' parameters from JSBSim's trim: m = 1088.62 kg" in out  # c172p at 2400 lb
    assert "paper: reached the ground at t = " in out  # fed JSBSim's pitch, the paper's model cannot climb


def test_the_replay_table_is_the_one_the_validation_readme_shows(replay: Run) -> None:
    """`validate --replay --table` writes validation/README.md's replay table: its rows, limits and verdicts.

    Its values are compared with the committed references' in tests/test_readme.py (a run agrees with them
    within the regression bands, and so to the last digit shown only where the references were recorded).
    """
    table = next(table for table in TABLES if table.name == "replay-fidelity-table")
    shown = table.written(table.readme.read_text(encoding="utf-8")).splitlines()
    written = (replay.folder / "table.md").read_text(encoding="utf-8").splitlines()

    def frame(lines: list[str]) -> list[list[str]]:
        """Every line's cells but the values (JSBSim's and the largest error)."""
        return [[cell for i, cell in enumerate(line.strip("|").split("|")) if i not in {3, 4}] for line in lines]

    assert written[:2] == shown[:2]
    assert sorted(frame(written[2:])) == sorted(frame(shown[2:]))  # the run's rows in the order of its cases


# --- outputs ---------------------------------------------------------------------------------------------------


def test_the_report_shows_every_case_with_its_figures_logs_and_fidelity_map(reported: Run) -> None:
    folder = reported.folder / "report"
    text = (folder / "report.md").read_text(encoding="utf-8")
    names = [case["name"] for case in reported.data["cases"]]
    assert len(names) == 4  # two single cases and a grid of two
    for case in reported.data["cases"]:
        status = case["status"].upper()
        assert f"## {case['name']}: {status}" in text
        slug = CASES[case["name"]].slug
        for kind in ("overlay", "difference", "point_mass-overlay", "point_mass-difference"):
            figure = f"{slug}-{kind}.png"
            assert f"]({figure})" in text
            assert (folder / figure).read_bytes().startswith(PNG_MAGIC), figure
        for flight in ("jsbsim", "paper", "point_mass"):
            assert (folder / f"{slug}-{flight}.mcap").is_file(), (slug, flight)
    fidelity_map = folder / "737-level-turns-point_mass-fidelity-map.png"
    assert fidelity_map.read_bytes().startswith(PNG_MAGIC)
    assert "](737-level-turns-point_mass-fidelity-map.png)" in text


def test_junit_has_a_testsuite_per_case_and_a_testcase_per_check(suite: Run) -> None:
    root = junit_root(suite.folder / "results.xml")  # valid against Jenkins' JUnit XSD
    testsuites = {testsuite.get("name"): testsuite for testsuite in root.findall("testsuite")}
    assert sorted(testsuites) == sorted(CASES)
    for case in suite.data["cases"]:
        testsuite = testsuites[case["name"]]
        testcases = testsuite.findall("testcase")
        checks = case["checks"]
        assert [t.get("name") for t in testcases] == [f"{c['kind']} {c['flight']} {c['figure']}" for c in checks]
        failed = [check for check in checks if not check["passed"]]
        assert (testsuite.get("tests"), testsuite.get("failures")) == (str(len(checks)), str(len(failed)))
        assert float(testsuite.get("time") or "nan") == pytest.approx(case["wall_time_s"], abs=5e-4)
        for check, testcase in zip(checks, testcases, strict=True):
            failure = testcase.find("failure")
            assert (failure is None) == check["passed"], testcase.get("name")
            if failure is not None:  # the figure, its value, JSBSim's and the limit
                message = failure.get("message") or ""
                assert message.startswith(f"{check['kind']} {check['flight']} {check['figure']}: "), message
                assert " against " in message
                assert ", allowed " in message
                assert message.endswith("-> OUTSIDE")
    failing = {name for name, testsuite in testsuites.items() if testsuite.get("failures") != "0"}
    assert failing == MISSING_CASES
    assert (root.get("tests"), root.get("errors")) == (str(sum(len(c["checks"]) for c in suite.data["cases"])), "0")


def test_the_json_carries_its_format_and_validates_against_its_schema(suite: Run, replay: Run) -> None:
    for done in (suite, replay):
        data = valid_output(done.folder / "results.json", "validate")
        assert data["format"] == 3
    junit_root(replay.folder / "results.xml")


def test_the_logs_read_back_say_their_mode_and_pass_foxglove_reader(reported: Run) -> None:
    folder = reported.folder / "report"
    jsbsim = read_log(folder / "c172p-turn-30-jsbsim.mcap")
    predicted = read_log(folder / "c172p-turn-30-point_mass.mcap")
    assert set(jsbsim.trajectory.columns) == set(predicted.trajectory.columns)
    assert jsbsim.metadata["flightsim"]["validation_case"] == "c172p-turn-30"
    assert predicted.metadata["flightsim"]["mode"] == "prediction"
    assert "predicting the case on its own" in predicted.metadata["flightsim"]["source"]
    assert "c172p-turn-30.yaml" in jsbsim.attachments
    assert jsbsim.trajectory["bank_rad"][-1] == pytest.approx(30.0 * DEG_TO_RAD, abs=0.01)
    for path in (folder / "c172p-climb-jsbsim.mcap", folder / "c172p-climb-point_mass.mcap"):
        report = foxglove_check(path)
        assert report["stream"]["counts"]["/aircraft/state"] == len(read_log(path).trajectory)


def test_jsbsim_forces_over_mass_are_its_accelerations(reported: Run) -> None:
    """The resultant (aero + propulsion rotated to local axes, plus the weight) against d(velocity)/dt.

    They may differ by JSBSim's Coriolis acceleration 2 Omega x v: at the equator, flying level, it is vertical
    and at most 2 Omega V = 0.0075 m/s^2 for the c172p.
    """
    flight = read_log(reported.folder / "report" / "c172p-turn-30-jsbsim.mcap").trajectory
    steady = flight.time_s > 5.0
    mass = 1880.0 * LB_TO_KG  # the case's weight
    psi = flight["heading_rad"]
    a_side = flight["accel_east_mps2"] * np.cos(psi) - flight["accel_north_mps2"] * np.sin(psi)
    a_forward = flight["accel_east_mps2"] * np.sin(psi) + flight["accel_north_mps2"] * np.cos(psi)
    assert np.abs(flight["f_side_n"] / mass - a_side)[steady].max() < 0.01
    assert np.abs(flight["f_forward_n"] / mass - a_forward)[steady].max() < 0.01
    assert np.abs(flight["f_vertical_n"] / mass - flight["accel_up_mps2"])[steady].max() < 0.02
    assert np.median(a_side[steady]) == pytest.approx(9.777 * math.tan(30 * DEG_TO_RAD), rel=0.02)  # g tan(phi)


def test_two_runs_give_identical_figures(suite: Run, tmp_path: Path) -> None:
    again = run(tmp_path, "-q", CASE_FILES["c172p-turn-30"], CASE_FILES["737-level-turns"])
    for name, flights in again.figures().items():
        assert flights == suite.figures()[name], name


def test_update_reference_regenerates_the_committed_reference(tmp_path: Path) -> None:
    """A shipped case file copied with its folder layout: --update-reference writes what is committed."""
    shipped = CASE_FILES["737-level-turns"]
    (tmp_path / "cases").mkdir()
    copy = tmp_path / "cases" / shipped.name
    shutil.copy(shipped, copy)
    update = invoke("-q", "--update-reference", copy)
    assert update.exit_code == 0, explain(update)
    written = json.loads((tmp_path / "reference" / shipped.name.replace(".yaml", ".json")).read_text("utf-8"))
    committed = json.loads(
        runner.reference_path(CASES["737-level-turns[altitude=30000 ft]"], "prediction").read_text("utf-8")
    )
    assert written["cases"].keys() == committed["cases"].keys()
    for name, case in committed["cases"].items():
        for flight, figures in case["flights"].items():
            for figure, value in figures.items():
                got = written["cases"][name]["flights"][flight][figure]
                assert (got is None) == (value is None), (name, flight, figure)
                if value is not None:
                    assert got == pytest.approx(value, rel=1e-4, abs=1e-9), (name, flight, figure)
    rerun = invoke("-q", copy)
    assert rerun.exit_code == 0, explain(rerun)


def test_jsbsim_prints_nothing_on_stdout(capfd: pytest.CaptureFixture[str]) -> None:
    """JSBSim's banner and trim messages go to file descriptor 1; none of it may reach the user."""
    result = invoke("-q", CASE_FILES["c172p-turn-60"])
    assert result.exit_code == 0, explain(result)
    words = [line.split()[0] for line in result.stdout.splitlines() if line]
    assert words == ["mode:", "PASS", "validation:"], explain(result)
    captured = capfd.readouterr()
    assert captured.out == ""
    assert captured.err == ""


# --- user cases: missing references, updates, regressions, fidelity, errors --------------------------------

CLIMB_CASE = """\
description: a short c172p climb for tests
aircraft: c172p
start:
  altitude: 2000 ft
  calibrated_airspeed: 80 kt
  weight: 2000 lb
manoeuvre: {kind: climb, throttle: 1.0}
duration: 40 s
window: {start: 30 s, end: 40 s}
models: [point_mass]
"""


def write_case(folder: Path, name: str, text: str) -> Path:
    path = folder / f"{name}.yaml"
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return path


def test_a_new_case_has_no_reference_until_update_reference_writes_it(tmp_path: Path) -> None:
    case = write_case(tmp_path, "mine", CLIMB_CASE)
    first = invoke(case)
    assert first.exit_code == 1, explain(first)
    assert "FAIL: no reference results for this case in" in first.stdout
    assert "--update-reference" in first.stdout

    update = invoke("--update-reference", case)
    assert update.exit_code == 0, explain(update)
    reference = tmp_path / "mine.reference.json"
    assert f"reference written: {reference}" in update.stdout
    stored = json.loads(reference.read_text(encoding="utf-8"))
    assert set(stored["cases"]["mine"]["flights"]) == {"jsbsim", "point_mass"}
    assert stored["mode"] == "prediction"

    again = invoke(case)
    assert again.exit_code == 0, explain(again)
    assert re.search(r"regression: (\d+) of \1 within", again.stdout)

    rewritten = reference.read_bytes()
    assert invoke("--update-reference", "-q", case).exit_code == 0
    assert reference.read_bytes() == rewritten  # a regenerated reference that did not change is identical
    assert not (tmp_path / "replay").exists()  # the replay's reference is a file of its own, not written here


def test_a_changed_figure_fails_the_regression_band_and_says_which(tmp_path: Path) -> None:
    case = write_case(tmp_path, "mine", CLIMB_CASE)
    assert invoke("--update-reference", "-q", case).exit_code == 0
    reference = tmp_path / "mine.reference.json"
    stored = json.loads(reference.read_text(encoding="utf-8"))
    stored["cases"]["mine"]["flights"]["jsbsim"]["climb_rate"] *= 1.001  # 0.1%, outside the default 0.01% band
    reference.write_text(json.dumps(stored), encoding="utf-8")
    result = invoke(case, "--junit", tmp_path / "j.xml")
    assert result.exit_code == 1, explain(result)
    assert "regression jsbsim climb_rate:" in result.stdout
    assert "-> OUTSIDE" in result.stdout
    failure = ET.parse(tmp_path / "j.xml").getroot().find("testsuite/testcase/failure")
    assert failure is not None
    assert "climb_rate" in (failure.text or "")


def test_fidelity_limits_are_checked_per_model_and_figure(tmp_path: Path) -> None:
    met = CLIMB_CASE + "fidelity:\n  point_mass: {held_speed: 1%}\n"
    missed = CLIMB_CASE + "fidelity:\n  point_mass: {trim_throttle: 0.0001%, climb_rate: 50%}\n"
    good, bad = write_case(tmp_path, "met", met), write_case(tmp_path, "missed", missed)
    assert invoke("--update-reference", "-q", good, bad).exit_code == 1  # references written; fidelity still fails
    result = invoke(good, bad)
    assert result.exit_code == 1, explain(result)
    assert re.search(r"^PASS +met ", result.stdout, re.MULTILINE), explain(result)
    assert re.search(r"^FAIL +missed .*fidelity", result.stdout, re.MULTILINE), explain(result)
    assert "fidelity point_mass trim_throttle:" in result.stdout
    assert "fidelity: 1 of 2 within" in result.stdout


def test_a_trim_failure_is_reported_as_such(tmp_path: Path) -> None:
    fast = CLIMB_CASE.replace("calibrated_airspeed: 80 kt", "calibrated_airspeed: 300 kt")
    case = write_case(tmp_path, "too-fast", fast)
    result = invoke(case, "--junit", tmp_path / "j.xml")
    assert result.exit_code == 1, explain(result)
    line = next(line for line in result.stdout.splitlines() if line.startswith("ERROR too-fast"))
    assert "JSBSim's straight and level trim failed" in line
    assert "trimmable" in line  # JSBSim's own reason, captured from its stdout
    assert "Traceback" not in result.stdout + result.stderr
    error = ET.parse(tmp_path / "j.xml").getroot().find("testsuite/testcase/error")
    assert error is not None
    assert "trim failed" in (error.get("message") or "")


def test_a_loop_that_does_not_settle_is_reported_as_such(tmp_path: Path) -> None:
    strict = CLIMB_CASE + "autopilot:\n  settle: {airspeed: 0.0001 kt}\n"
    result = invoke(write_case(tmp_path, "strict", strict))
    assert result.exit_code == 1, explain(result)
    assert re.search(
        r"^ERROR +strict .*did not settle in the window 30-40 s: airspeed off by up to", result.stdout, re.MULTILINE
    ), explain(result)


def test_a_replay_calibration_failure_is_reported_as_such(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A replayed point-mass model whose JSBSim trims do not give a fit: the case is an error, in one line."""

    def too_few(*_: object) -> None:
        raise CalibrationError("c172p: only 2 of the speeds trimmed; a fit needs three")

    monkeypatch.setattr(models, "calibrate_for_case", too_few)
    result = invoke("--replay", write_case(tmp_path, "uncalibrated", CLIMB_CASE))
    assert result.exit_code == 1, explain(result)
    assert re.search(
        r"^ERROR +uncalibrated .*: a model could not be calibrated: c172p: only 2 of the speeds trimmed",
        result.stdout,
        re.MULTILINE,
    ), explain(result)


def test_an_aircraft_without_a_preset_cannot_be_predicted(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(prediction, "preset_path", lambda aircraft: tmp_path / f"{aircraft}.yaml")
    result = invoke(write_case(tmp_path, "bare", CLIMB_CASE))
    assert result.exit_code == 1, explain(result)
    assert "Traceback" not in result.stdout + result.stderr
    assert re.search(
        rf"^ERROR +bare .*: no prediction: no preset {re.escape(str(tmp_path))}/c172p\.yaml for the JSBSim aircraft "
        r"'c172p': write it with `flightsim calibrate c172p -o ",
        result.stdout,
        re.MULTILINE,
    ), explain(result)


@pytest.mark.parametrize(
    ("added", "where", "message"),
    [
        (  # was found by the flight: an ERROR row, exit 1, no line; fcs/mixture-cmd-norm, which it has, is taken
            (
                "models: [point_mass]\n",
                "models: [point_mass]\njsbsim_properties: {fcs/mixture-cmd-norm: 1.0,\n  fcs/no-such-thing: 1}\n",
            ),
            "12: jsbsim_properties.fcs/no-such-thing",
            "JSBSim's c172p has no property 'fcs/no-such-thing' (JSBSim would create it, and ignore it)",
        ),
        (  # a name JSBSim refuses was a traceback of JSBSim's (RuntimeError: name may contain only ._- and ...)
            ("models: [point_mass]\n", "models: [point_mass]\njsbsim_properties: {a b: 1}\n"),
            "11: jsbsim_properties.a b",
            "JSBSim's c172p has no property 'a b' (JSBSim would create it, and ignore it)",
        ),
        (  # '' and 'fcs/' name nodes of JSBSim's property tree (the root, fcs): set, and ignored
            ("models: [point_mass]\n", "models: [point_mass]\njsbsim_properties: {fcs/: 1}\n"),
            "11: jsbsim_properties.fcs/",
            "is not a property's name: names joined by '/', none of them empty, e.g. fcs/advance-cmd-norm",
        ),
        (  # was found only by a flight that needed payload; stations 1 and 2, which it has, are taken
            ("  weight: 2000 lb\n", "  weight: 2000 lb\n  payload_stations: [1, 2, 17]\n"),
            "7: start.payload_stations[2]",
            "JSBSim's c172p has no point mass 17 (no property inertia/pointmass-weight-lbs[17])",
        ),
    ],
    ids=["property", "bad-name", "empty-name", "payload-station"],
)
def test_what_the_jsbsim_aircraft_lacks_is_bad_input_at_its_line_before_anything_flies(
    tmp_path: Path, added: tuple[str, str], where: str, message: str
) -> None:
    path = write_case(tmp_path, "odd", CLIMB_CASE.replace(*added))
    result = invoke(path)
    assert result.exit_code == 2, explain(result)
    assert result.stderr.splitlines() == [f"{path}:{where}: {message}"]
    assert result.stdout == ""


def test_weight_out_of_reach_is_reported(tmp_path: Path) -> None:
    light = CLIMB_CASE.replace("weight: 2000 lb", "weight: 1000 lb")
    result = invoke(write_case(tmp_path, "light", light))
    assert result.exit_code == 1, explain(result)
    assert "ERROR light" in result.stdout
    assert "payload cannot be negative" in result.stdout


def test_bad_case_files_exit_2_with_every_problem(tmp_path: Path) -> None:
    bad = write_case(tmp_path, "bad", CLIMB_CASE.replace("duration: 40 s", "duration: -40 s") + "colour: red\n")
    result = invoke(bad, write_case(tmp_path, "good", CLIMB_CASE))
    assert result.exit_code == 2, explain(result)
    lines = result.stderr.strip().splitlines()
    assert f"{bad}:8: duration: must be greater than 0 s, got '-40 s'" in lines
    assert any(line.startswith(f"{bad}:11: colour: unknown field") for line in lines)
    assert result.stdout == ""  # nothing is flown when an input is bad


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (("default: 0.01%", "default: nan%"), "21: regression.default: nan is not a finite number"),
        (("default: 0.01%", "default: inf%"), "21: regression.default: inf is not a finite number"),
        (
            ("default: 0.01%", "default: {relative: nan%}"),
            "21: regression.default.relative: nan is not a finite number",
        ),
        (
            ("{climb_rate: 5%, flight", "{climb_rate: nan%, flight"),
            "24: fidelity.point_mass.climb_rate: nan is not a finite number",
        ),
    ],
)
def test_a_tolerance_that_is_not_finite_is_bad_input(tmp_path: Path, edit: tuple[str, str], message: str) -> None:
    # Before: nan% as the default was replaced by the built-in 0.01% (exit 0), a nan% limit was dropped (the case
    # passed with a limit missing), {relative: nan%} made every check OUTSIDE (exit 1), and inf% passed everything.
    text = CASE_FILES["c172p-climb"].read_text(encoding="utf-8")
    assert edit[0] in text
    case = write_case(tmp_path, "c172p-climb", text.replace(edit[0], edit[1], 1))
    result = invoke(case)
    assert result.exit_code == 2, explain(result)
    assert result.stderr.strip().splitlines() == [f"{case}:{message}"]
    assert result.stdout == ""  # refused before anything flies


def test_a_corrupt_reference_is_bad_input(tmp_path: Path) -> None:
    case = write_case(tmp_path, "mine", CLIMB_CASE)
    (tmp_path / "mine.reference.json").write_text("{not json", encoding="utf-8")
    result = invoke(case)
    assert result.exit_code == 2, explain(result)
    assert result.stderr.startswith(f"error: {tmp_path / 'mine.reference.json'}:1: not valid JSON")
    assert len(result.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--report", "{file}"], "exists and is not a folder"),
        (["--json", "{folder}"], "is a folder; give a file name"),
        (["--table", "{folder}"], "is a folder; give a file name"),
        (["--junit", "{file}/x.xml"], "is not a folder"),
        (["{folder}/missing.yaml"], "missing.yaml: no such file"),
        (["{empty}"], "no validation cases to run"),
    ],
)
def test_bad_paths_exit_2_with_one_line(tmp_path: Path, args: list[str], message: str) -> None:
    afile = tmp_path / "a-file"
    afile.write_text("x", encoding="utf-8")
    empty = tmp_path / "empty"
    empty.mkdir()
    filled = [arg.format(file=afile, folder=tmp_path, empty=empty) for arg in args]
    case = [] if any(arg.endswith(".yaml") or arg == str(empty) for arg in filled) else [str(CASE_FILES["c172p-climb"])]
    result = invoke(*filled, *case)
    assert result.exit_code == 2, explain(result)
    assert message in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    assert "Traceback" not in result.stderr


def test_a_folder_argument_runs_its_cases(tmp_path: Path) -> None:
    write_case(tmp_path, "one", CLIMB_CASE)
    write_case(tmp_path, "two", CLIMB_CASE)
    result = invoke("-q", "--update-reference", tmp_path)
    assert result.exit_code == 0, explain(result)
    assert "2 case(s): 2 passed" in result.stdout
