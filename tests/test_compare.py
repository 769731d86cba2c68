"""``flightsim compare`` and its comparison: perturbed scenarios caught by the right field, tolerances (files,
options, units), alignment of different rates and lengths, wrap-safe angles, outputs read back, bad logs.

The perturbed runs are copies of the shipped scenarios with one parameter changed; what each test expects is
worked out from the model's equations in its comment, not read off the output.
"""

from __future__ import annotations

import io
import json
import math
import re
import tracemalloc
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np
import pytest
from click.testing import Result
from mcap.writer import Writer

from flightsim_cli import compare_cli
from flightsim_cli.compare import (
    Comparison,
    EventDifference,
    compare_events,
    compare_trajectories,
    rank_fields,
)
from flightsim_cli.core.trajectory import COLUMN_NAMES, Event
from flightsim_cli.mcap_log import read_log
from flightsim_cli.scenario import load_scenario
from flightsim_cli.tolerances import (
    DEFAULT_TOLERANCES,
    FIELDS,
    Tolerance,
    ToleranceChange,
    field_named,
    parse_absolute,
    parse_tolerance_option,
)
from tests.conftest import (
    DOCUMENTED_LIMITS,
    SCENARIOS,
    Limit,
    check_field_verdict,
    check_final_verdict,
    describe,
    flat_trajectory,
    invoke,
    within,
    write_trajectory_log,
)

G0 = 9.80665  # m/s^2, the shipped scenarios' gravity
LEVEL_DURATION_S = 120.0  # scenarios/level.yaml
LEVEL = load_scenario(SCENARIOS / "level.yaml")  # the c172p preset's mass and C_D, its trim thrust (= drag)


def edited_scenario(folder: Path, name: str, old: str, new: str) -> Path:
    """A copy of the shipped scenario ``name`` in ``folder`` with ``old`` replaced by ``new`` (exactly once)."""
    text = (SCENARIOS / f"{name}.yaml").read_text(encoding="utf-8")
    assert text.count(old) == 1, f"{old!r} is not in {name}.yaml exactly once"
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{name}.yaml"
    path.write_text(text.replace(old, new), encoding="utf-8")
    return path


def run_log(scenario: Path, folder: Path) -> Path:
    """Run ``scenario`` with ``flightsim run`` into ``folder``; the log's path."""
    result = invoke("run", scenario, "-o", folder, "--no-plot", "-q")
    assert result.exit_code == 0, describe(result)
    return folder / f"{scenario.stem}.mcap"


@pytest.fixture(scope="module")
def shipped_logs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """Logs of the shipped level, climb and turn scenarios, run once for the module."""
    folder = tmp_path_factory.mktemp("shipped")
    return {name: run_log(SCENARIOS / f"{name}.yaml", folder) for name in ("level", "climb", "turn")}


def compare_json(tmp_path: Path, baseline: Path, candidate: Path, *options: str | Path) -> tuple[Result, dict]:
    """``flightsim compare`` with ``--json``: the result and the JSON read back."""
    report = tmp_path / "report.json"
    result = invoke("compare", baseline, candidate, "--json", report, *options)
    assert result.exit_code in (0, 1), describe(result)
    return result, json.loads(report.read_text(encoding="utf-8"))


def by_field(report: dict) -> dict[str, dict]:
    return {f["field"]: f for f in report["fields"]}


# The documented default limit of a field by its unit in the log.
LIMIT_OF_UNIT = {
    unit: DOCUMENTED_LIMITS[quantity]
    for unit, quantity in {
        "m": "length",
        "m/s": "speed",
        "deg": "angle",
        "deg/s": "angular_rate",
        "N": "force",
        "m/s^2": "acceleration",
        "1": "dimensionless",
        "kg/m^3": "density",
    }.items()
}


def failing(report: dict, limits: dict[str, Limit] | None = None) -> list[str]:
    """The fields beyond tolerance in a compare JSON report, in its order (the first to go beyond first).

    Each field's verdict is recomputed from the report's two logs with ``numpy.isclose`` (``|a - b| <= atol + rtol
    |b|``, the documented rule, by another implementation than compare's) at the sample times both logs have, which
    must be the times compared (logs of one rate, or of rates in a whole ratio), against ``limits`` by field (the
    documented defaults for the others). The report's own flags must agree.
    """
    baseline, candidate = (read_log(Path(report[key])).trajectory for key in ("baseline", "candidate"))
    shared, in_baseline, in_candidate = np.intersect1d(baseline.time_s, candidate.time_s, return_indices=True)
    assert len(shared) == report["span"]["compared_times"], "the oracle needs the compared times to be shared"
    beyond = []
    for entry in report["fields"]:
        name, unit = entry["field"], entry["unit"]
        column = field_named(name).column
        b, c = baseline[column][in_baseline], candidate[column][in_candidate]
        if unit in ("deg", "deg/s"):
            b, c = np.degrees(b), np.degrees(c)
        if unit == "deg":
            c = b + (np.mod(c - b + 180.0, 360.0) - 180.0)  # the short way round
        limit = (limits or {}).get(name, LIMIT_OF_UNIT[unit])
        passed = bool(np.isclose(c, b, rtol=limit.rel_tol, atol=limit.abs_tol, equal_nan=True).all())
        assert entry["passed"] is passed, f"{name}: the report says passed={entry['passed']}, recomputed {passed}"
        if not passed:
            beyond.append(name)
    return beyond


def final_by_field(report: dict) -> dict[str, dict]:
    return {f["field"]: f for f in report["final"]}


def check_span_verdict(span: dict, limit: Limit) -> bool:
    """The span's verdict recomputed from its ends and ``limit`` (each end against the baseline's)."""
    assert (span["abs_tolerance_s"], span["rel_tolerance"]) == pytest.approx(tuple(limit), rel=1e-12)
    ends = zip(span["baseline_s"], span["candidate_s"], strict=True)
    verdict = all(within(candidate - baseline, [baseline], limit) for baseline, candidate in ends)
    assert span["passed"] is verdict, f"span: passed={span['passed']}, recomputed {verdict}"
    return verdict


def check_the_rest_is_the_same(report: dict, *differing: str) -> None:
    """Every field but ``differing`` has no difference (so within any band), and neither have the final states."""
    for entry in report["fields"]:
        if entry["field"] not in differing:
            assert (entry["max_abs_difference"], entry["passed"]) == (0.0, True), entry["field"]
    for entry in report["final"]:
        if entry["field"] not in differing:
            assert (entry["difference"], entry["passed"]) == (0.0, True), entry["field"]


def check_overall(result: Result, report: dict, verdict: bool) -> None:
    """The report's overall flag and the exit code agree with the recomputed overall ``verdict``."""
    assert report["passed"] is verdict
    assert result.exit_code == (0 if verdict else 1), describe(result)


# --- identical and perturbed runs ---


def test_identical_logs_pass(shipped_logs: dict[str, Path], tmp_path: Path) -> None:
    again = run_log(SCENARIOS / "climb.yaml", tmp_path)  # a second run: the same bytes, so no differences
    assert again.read_bytes() == shipped_logs["climb"].read_bytes()
    result, report = compare_json(tmp_path, shipped_logs["climb"], again)
    assert result.exit_code == 0, describe(result)
    assert f"result  PASS: all {len(FIELDS)} fields within tolerance (no differences)" in result.stdout
    assert all(f["max_abs_difference"] == 0.0 and f["first_beyond_s"] is None for f in report["fields"])
    assert failing(report) == []
    check_the_rest_is_the_same(report)
    assert check_span_verdict(report["span"], DOCUMENTED_LIMITS["time"])
    assert report["span"]["compared_times"] == 1201  # 60 s at 20 Hz
    assert report["events"] == {"passed": True, "compared": 5, "differences": []}
    check_overall(result, report, True)
    assert result.stderr == ""


def test_mass_plus_one_percent_shows_first_in_weight(shipped_logs: dict[str, Path], tmp_path: Path) -> None:
    # level.yaml trims L = W at t = 0. Mass +1% makes W = m g 1% larger from the first sample, while lift,
    # drag and thrust depend on the speed only and stay as they were: weight_n is the first field beyond
    # tolerance (t = 0), ahead of what follows from it at that sample (resultant, acceleration). The
    # unbalanced force dW = 0.01 m g then sinks the aircraft at a = dW / (1.01 m) = 0.01 g / 1.01, undamped,
    # so the altitude ends furthest beyond its tolerance: a t^2 / 2 = 699.1 m after 120 s.
    heavier = edited_scenario(
        tmp_path / "heavier",
        "level",
        "aircraft: c172p",
        f"aircraft: {{preset: c172p, mass: {1.01 * LEVEL.aircraft.mass_kg!r} kg}}",
    )
    result, report = compare_json(tmp_path, shipped_logs["level"], run_log(heavier, tmp_path))
    assert result.exit_code == 1, describe(result)
    fields = by_field(report)
    beyond = failing(report)
    assert beyond[0] == "weight_n"
    assert fields["weight_n"]["first_beyond_s"] == 0.0
    assert fields["weight_n"]["max_rel_difference"] == pytest.approx(0.01, rel=1e-9)
    sink = 0.5 * (0.01 * G0 / 1.01) * LEVEL_DURATION_S**2
    assert fields["altitude_m"]["max_abs_difference"] == pytest.approx(sink, rel=1e-6)
    assert max(report["fields"], key=lambda f: f["worst_ratio"])["field"] == "altitude_m"
    assert set(beyond) >= {"f_vertical_n", "accel_up_mps2", "velocity_up_mps", "altitude_m"}
    assert "drag_n" not in beyond  # the horizontal motion is untouched
    table_fields = [line.split()[0] for line in result.stdout.splitlines() if line.endswith("FAIL")]
    assert table_fields == beyond  # the table and the JSON list the fields in the same order
    assert "first weight_n" in result.stdout
    assert "largest altitude_m" in result.stdout


def test_drag_coefficient_plus_one_percent_shows_first_in_drag(shipped_logs: dict[str, Path], tmp_path: Path) -> None:
    # D = 1/2 rho V^2 A C_D: C_D +1% adds 1% (9.0 N of 900.0 N) to the drag at the first sample, before the
    # speed has changed, so drag_n leads (then the forward resultant and the deceleration it causes). The
    # aircraft then slows: the airspeed ends lower than the baseline's, and with it the lift, so it sinks.
    draggier = edited_scenario(
        tmp_path / "draggier",
        "level",
        "aircraft: c172p",
        f"aircraft: {{preset: c172p, drag_coefficient: {1.01 * LEVEL.aircraft.drag_coefficient!r}}}",
    )
    result, report = compare_json(tmp_path, shipped_logs["level"], run_log(draggier, tmp_path))
    assert result.exit_code == 1, describe(result)
    fields = by_field(report)
    # a log that records the drag coefficient itself shows the change there first, at the same sample
    first = ["drag_coefficient"] if "drag_coefficient" in COLUMN_NAMES else []
    beyond = failing(report)
    assert beyond[: len(first) + 3] == [*first, "drag_n", "f_forward_n", "accel_east_mps2"]  # heading east
    assert fields["drag_n"]["first_beyond_s"] == 0.0
    assert fields["drag_n"]["max_abs_difference"] == pytest.approx(0.01 * LEVEL.initial_thrust_n, rel=1e-6)
    assert "weight_n" not in beyond
    final = {f["field"]: f for f in report["final"]}
    assert final["airspeed_mps"]["difference"] < -0.1
    assert final["altitude_m"]["difference"] < -1.0
    assert "airspeed_mps" in beyond


def test_control_moved_half_a_second_shows_first_in_that_control(shipped_logs: dict[str, Path], tmp_path: Path) -> None:
    # climb.yaml pitches up at 1 deg/s from 10 s to 15 s. Moving the start to 10.5 s: at the 10 s sample the
    # baseline's pitch rate is already 1 deg/s and the candidate's still 0, so pitch_rate_degps departs first;
    # the pitch follows one sample later, and since the stop at 15 s is not moved it ends 0.5 s x 1 deg/s =
    # 0.5 deg lower. The control event itself is reported 0.5 s late.
    later = edited_scenario(
        tmp_path / "later", "climb", "- at: 10 s\n      pitch_rate", "- at: 10.5 s\n      pitch_rate"
    )
    result, report = compare_json(tmp_path, shipped_logs["climb"], run_log(later, tmp_path))
    assert result.exit_code == 1, describe(result)
    fields = by_field(report)
    beyond = failing(report)
    assert beyond[:2] == ["pitch_rate_degps", "pitch_deg"]
    assert fields["pitch_rate_degps"]["first_beyond_s"] == pytest.approx(10.0)
    assert fields["pitch_deg"]["first_beyond_s"] == pytest.approx(10.05)
    assert fields["pitch_deg"]["max_abs_difference"] == pytest.approx(0.5, rel=1e-9)
    assert "bank_deg" not in beyond
    assert report["events"]["differences"] == [
        {"kind": "control", "baseline_time_s": 10.0, "candidate_time_s": 10.5, "text": "pitch rate 1 deg/s"}
    ]
    assert "events  DIFFER: control at 10 s in the baseline, 10.5 s in the candidate (+0.5 s)" in result.stdout


def test_ground_contact_time_and_span_differences_are_reported(shipped_logs: dict[str, Path], tmp_path: Path) -> None:
    # turn.yaml rolls at 10 deg/s for 3 s to 30 deg of bank; rolling for 2.5 s leaves 25 deg: more lift stays
    # vertical (L cos(phi)), so the aircraft sinks more slowly and reaches the ground later.
    shallower = edited_scenario(tmp_path / "shallower", "turn", "at: 13 s", "at: 12.5 s")
    result, report = compare_json(tmp_path, shipped_logs["turn"], run_log(shallower, tmp_path))
    assert result.exit_code == 1, describe(result)
    contact = [d for d in report["events"]["differences"] if d["kind"] == "ground_contact"]
    assert len(contact) == 1
    assert contact[0]["candidate_time_s"] > contact[0]["baseline_time_s"]
    assert check_span_verdict(report["span"], DOCUMENTED_LIMITS["time"]) is False
    assert report["span"]["candidate_s"][1] == pytest.approx(contact[0]["candidate_time_s"])
    assert report["span"]["compared_s"][1] == pytest.approx(contact[0]["baseline_time_s"], abs=0.05)
    assert "span    DIFFERS: the baseline spans 0 to " in result.stdout
    assert re.search(r"events  DIFFER: ground_contact at [\d.]+ s in the baseline, [\d.]+ s in the", result.stdout)
    # the roll input departs first (0 instead of 10 deg/s from 12.5 s), the bank one sample later
    assert failing(report)[:2] == ["roll_rate_degps", "bank_deg"]
    assert by_field(report)["roll_rate_degps"]["first_beyond_s"] == pytest.approx(12.5)
    assert by_field(report)["bank_deg"]["max_abs_difference"] == pytest.approx(5.0, rel=1e-9)


# --- alignment ---


def test_different_rates_align(shipped_logs: dict[str, Path], tmp_path: Path) -> None:
    # The same flight logged at 10 Hz instead of 20 Hz: compared at the 10 Hz sample times, which are every
    # other 20 Hz sample, so there is nothing to interpolate and every field agrees to the last bit.
    slower = edited_scenario(tmp_path / "slow", "climb", "log_rate: 20 Hz", "log_rate: 10 Hz")
    result, report = compare_json(tmp_path, shipped_logs["climb"], run_log(slower, tmp_path))
    assert result.exit_code == 0, describe(result)
    assert report["span"]["baseline_samples"] == 1201
    assert report["span"]["candidate_samples"] == 601
    assert report["span"]["compared_times"] == 601
    assert report["span"]["compared_at"] == "candidate"
    assert all(f["max_abs_difference"] == 0.0 for f in report["fields"])
    # and the other way round: the coarser log is the baseline
    result, report = compare_json(tmp_path, run_log(slower, tmp_path), shipped_logs["climb"])
    assert result.exit_code == 0, describe(result)
    assert report["span"]["compared_at"] == "baseline"


def test_a_shorter_log_is_compared_over_the_common_span(shipped_logs: dict[str, Path], tmp_path: Path) -> None:
    # The same flight stopped at 30 s: the first 30 s are the same samples, but the span and the end event
    # differ, which fails the comparison, and the final states (at 30 s and at 60 s) differ.
    shorter = edited_scenario(tmp_path / "short", "climb", "duration: 60 s", "duration: 30 s")
    result, report = compare_json(tmp_path, shipped_logs["climb"], run_log(shorter, tmp_path))
    assert result.exit_code == 1, describe(result)
    assert failing(report) == []
    assert report["span"] | {"compared_s": [0.0, 30.0], "compared_times": 601} == report["span"]
    assert check_span_verdict(report["span"], DOCUMENTED_LIMITS["time"]) is False  # 30 s against 60 s
    assert [f["field"] for f in report["final"] if not check_final_verdict(f, LIMIT_OF_UNIT[f["unit"]])]
    assert report["events"]["differences"] == [
        {"kind": "end", "baseline_time_s": 60.0, "candidate_time_s": 30.0, "text": "end of the run at t = 30.000 s"}
    ]
    assert "result  FAIL: the spans differ; 1 event difference; the final state differs in" in result.stdout


def test_angles_are_compared_the_short_way_round() -> None:
    time = np.linspace(0.0, 1.0, 11)
    baseline = flat_trajectory(time, heading_rad=np.full(11, math.radians(359.0)))
    candidate = flat_trajectory(time, heading_rad=np.full(11, math.radians(1.0)))
    heading = next(
        f for f in compare_trajectories(baseline, candidate, DEFAULT_TOLERANCES).fields if f.field == "heading_deg"
    )
    assert heading.max_abs == pytest.approx(2.0)  # not 358
    # a track that crosses north (350 -> 10 deg) sampled at half the rate: interpolated through 0, not 180
    track = np.radians(np.mod(np.linspace(350.0, 370.0, 11), 360.0))
    fine = flat_trajectory(time, track_rad=track)
    coarse = flat_trajectory(time[::2], track_rad=track[::2])
    tolerances = DEFAULT_TOLERANCES.changed({"track_deg": ToleranceChange(1e-9)})
    comparison = compare_trajectories(coarse, fine, tolerances)
    assert next(f for f in comparison.fields if f.field == "track_deg").max_abs < 1e-9


def test_an_extra_event_is_one_difference_not_a_shift_of_all() -> None:
    baseline = [
        Event(0.0, "start", "s"),
        Event(5.0, "control", "a"),
        Event(9.0, "control", "b"),
        Event(20.0, "end", "e"),
    ]
    candidate = [*baseline[:2], Event(7.0, "control", "new"), *baseline[2:]]
    assert compare_events(baseline, candidate, Tolerance(1e-3)) == (EventDifference("control", None, 7.0, "new"),)
    assert compare_events(candidate, baseline, Tolerance(1e-3)) == (EventDifference("control", 7.0, None, "new"),)
    moved = [Event(10.5, "control", "a")]
    assert compare_events([Event(10.0, "control", "a")], moved, Tolerance(0.0, 0.1)) == ()  # 0.5 s < 10% of 10 s
    assert compare_events([Event(10.0, "control", "a")], moved, Tolerance(0.0, 0.01)) == (
        EventDifference("control", 10.0, 10.5, "a"),
    )


def test_thousands_of_events_that_differ_are_aligned_without_the_product_of_their_counts() -> None:
    # 2000 control events each, every one moved by 1 s: the edit distance over every pair of them held 4 million
    # cells (about 150 MB; two logs of a script of 10,000 commands took 2 min and 3.9 GB to compare)
    baseline = [Event(10.0 * k, "control", f"c{k}") for k in range(2000)]
    moved = [Event(10.0 * k + 1.0, "control", f"c{k}") for k in range(2000)]
    extra = [*baseline[:1000], Event(10005.0, "control", "new"), *baseline[1000:]]  # one more, between agreeing ones
    tracemalloc.start()
    try:
        differences = compare_events(baseline, moved, Tolerance(1e-3)), compare_events(baseline, extra, Tolerance(1e-3))
        peak_bytes = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert differences[0] == tuple(EventDifference("control", 10.0 * k, 10.0 * k + 1.0, f"c{k}") for k in range(2000))
    assert differences[1] == (EventDifference("control", None, 10005.0, "new"),)
    assert peak_bytes < 20_000_000


def test_ranking_earliest_first_then_cause_before_effect_then_ratio() -> None:
    time = np.linspace(0.0, 10.0, 101)
    step = np.where(time >= 2.0, 1.0, 0.0)
    baseline = flat_trajectory(time)
    # at 2 s the altitude is off by 1 m (100x its tolerance), the drag by 1 N (10x), the thrust by 0.5 N
    # (5x); the east position goes off later (1 s after) but by far more
    candidate = flat_trajectory(
        time, altitude_m=step, drag_n=step, thrust_n=0.5 * step, east_m=1000.0 * np.where(time >= 3.0, 1.0, 0.0)
    )
    comparison = compare_trajectories(baseline, candidate, DEFAULT_TOLERANCES)
    assert [f.field for f in comparison.failed_fields] == ["thrust_n", "drag_n", "altitude_m", "east_m"]
    assert comparison.largest.field == "east_m"
    assert rank_fields(comparison.fields[::-1]) == comparison.fields  # independent of the input order


# --- bands: a difference just inside, just outside and exactly at each band compare applies ---
#
# Each test writes two small logs whose differences are chosen multiples of bands, runs the command, and
# recomputes each verdict from the figures of its JSON report (the largest difference, the baseline values) and
# the limit the test states (README's defaults, DOCUMENTED_LIMITS, or an override); the report's own flags and the
# exit code must agree with it. Just inside is 0.99 of the band, just outside 1.01: each part of every limit
# below is more than 1% of its band, so a part left out or applied twice is caught. The logs are a few samples
# long, every other field 0, so that the whole section runs in a few seconds.

INSIDE, OUTSIDE = 0.99, 1.01
FACTORS = pytest.mark.parametrize("factor", [INSIDE, OUTSIDE], ids=["inside", "outside"])
# for the tests of every field at once: all just inside, all just outside, or alternately (mixed)
FIELD_FACTORS = pytest.mark.parametrize(
    "factors", [[INSIDE], [OUTSIDE], [INSIDE, OUTSIDE]], ids=["inside", "outside", "mixed"]
)
SECONDS = (0.0, 1.0, 2.0, 3.0, 4.0)  # sample times (s) of the logs of one field


@dataclass(frozen=True)
class FieldCase:
    """A field of one kind of quantity and its baseline values (in the log's unit) at SECONDS.

    The candidate is the baseline + ``sign`` x the difference; ``wrap`` marks an angle logged within [0, 360),
    whose candidate is wrapped the same way (359.9995 + 0.001 is logged as 0.0005).
    """

    field: str
    quantity: str
    baseline: tuple[float, ...]
    sign: float
    wrap: bool = False

    def candidate(self, difference: float, baseline: Sequence[float] | None = None) -> list[float]:
        """The candidate's values: ``baseline`` (default the case's) moved by ``sign`` x ``difference``."""
        moved = [b + self.sign * difference for b in (self.baseline if baseline is None else baseline)]
        return [v % 360.0 for v in moved] if self.wrap else moved


def _constant(value: float) -> tuple[float, ...]:
    return (value,) * len(SECONDS)


FIELD_CASES = [
    FieldCase("altitude_m", "length", _constant(1500.0), +1),
    FieldCase("airspeed_mps", "speed", _constant(60.0), -1),
    FieldCase("pitch_deg", "angle", _constant(5.0), +1),
    # 359.9995 deg against 0.00049 deg is 0.00099 deg, the short way round past north
    FieldCase("heading_deg", "angle", _constant(359.9995), +1, wrap=True),
    # a track crossing north, logged as 356, 358, 0, 2, 4 deg: the relative part is of |baseline| as logged
    FieldCase("track_deg", "angle", (356.0, 358.0, 0.0, 2.0, 4.0), -1, wrap=True),
    FieldCase("pitch_rate_degps", "angular_rate", _constant(50.0), -1),
    FieldCase("lift_n", "force", _constant(12000.0), +1),
    FieldCase("accel_up_mps2", "acceleration", _constant(-9.5), -1),  # |baseline| of a negative one
    FieldCase("load_factor", "dimensionless", _constant(2.5), +1),
    FieldCase("density_kgpm3", "density", _constant(0.4135), -1),  # ISA at 10 km
]
FIELD_CASE_IDS = [c.field for c in FIELD_CASES]

# Overrides unlike the defaults: abs per quantity, one rel for all (a file's default section has one). Each part
# of every limit they make is more than 1% of its band at the baselines above and at the times of the time_s tests
# below (test_every_part_of_every_limit_is_more_than_1_percent_of_its_band).
OVERRIDE_ABS = {
    "time": 0.01,  # s
    "length": 0.05,  # m
    "speed": 0.003,  # m/s
    "angle": 0.01,  # deg
    "angular_rate": 0.002,  # deg/s
    "force": 0.5,  # N
    "acceleration": 4e-4,  # m/s^2
    "dimensionless": 1e-4,
    "density": 1e-5,  # kg/m^3
}
OVERRIDE_REL = 1e-4

# Where a limit comes from: the defaults, --tolerance, a tolerance file's entry for the field, or its default
# section (abs per quantity, rel for every field); "abs", "rel", "both": which parts are overridden.
SOURCES = (
    "default",
    "option-abs",
    "option-rel",
    "option-both",
    "file-abs",
    "file-rel",
    "file-both",
    "file-default-abs",
    "file-default-rel",
)


def tolerance_source(source: str, fields: dict[str, str], folder: Path) -> tuple[list[str | Path], dict[str, Limit]]:
    """The compare options that set the tolerances of ``fields`` (name -> quantity) from ``source``, and the
    limits they should give them and ``time_s`` (a default ``rel`` in a file is every field's, times' too)."""
    limits = {name: DOCUMENTED_LIMITS[quantity] for name, quantity in {"time_s": "time", **fields}.items()}
    if source == "default":
        return [], limits
    where, part = source.rsplit("-", 1)
    for name, quantity in fields.items():
        limits[name] = Limit(
            OVERRIDE_ABS[quantity] if part in ("abs", "both") else limits[name].abs_tol,
            OVERRIDE_REL if part in ("rel", "both") else limits[name].rel_tol,
        )
    rel = repr(OVERRIDE_REL)
    if where == "option":
        value = {"abs": "{a}", "rel": ",{r}", "both": "{a},{r}"}[part]
        texts = [f"{name}={value.format(a=repr(OVERRIDE_ABS[q]), r=rel)}" for name, q in fields.items()]
        return [item for text in texts for item in ("--tolerance", text)], limits
    if where == "file":
        value = {"abs": "{a}", "rel": "{{rel: {r}}}", "both": "{{abs: {a}, rel: {r}}}"}[part]
        text = "".join(f"{name}: {value.format(a=repr(OVERRIDE_ABS[q]), r=rel)}\n" for name, q in fields.items())
    elif part == "abs":
        text = "default:\n  abs:\n" + "".join(f"    {q}: {OVERRIDE_ABS[q]!r}\n" for q in dict.fromkeys(fields.values()))
    else:
        text = f"default:\n  rel: {rel}\n"
        limits["time_s"] = Limit(limits["time_s"].abs_tol, OVERRIDE_REL)
    path = folder / "tolerances.yaml"
    path.write_text(text, encoding="utf-8")
    return ["--tolerances", path], limits


def _si(name: str, values: Sequence[float]) -> np.ndarray:
    """Values of the field ``name`` in its log unit as the trajectory holds them (deg -> rad)."""
    item = field_named(name)
    return np.radians(values) if item.unit in ("deg", "deg/s") else np.asarray(values, dtype=float)


def test_every_part_of_every_limit_is_more_than_1_percent_of_its_band(tmp_path: Path) -> None:
    # What makes 0.99 and 1.01 of a band discriminating: a part of a limit left out (or counted twice) moves the
    # band by that part, which must be more than 1% of it where the band is narrowest, or the tests below miss it.
    for source in SOURCES:
        _, limits = tolerance_source(source, {c.field: c.quantity for c in FIELD_CASES}, tmp_path)
        narrowest = {c.field: min(c.baseline, key=limits[c.field].band) for c in FIELD_CASES}
        _, time_limits = tolerance_source(source, {"time_s": "time"}, tmp_path)
        cases = [
            *((limits[f], b) for f, b in narrowest.items()),
            *((time_limits["time_s"], t) for t in TIME_REFERENCES.values()),
        ]
        for limit, baseline in cases:
            for part in (limit.abs_tol, limit.rel_tol * abs(baseline)):
                assert part == 0.0 or part > 0.015 * limit.band(baseline), (source, limit, baseline)


def fields_logs(
    folder: Path,
    baseline: dict[str, Sequence[float]],
    candidate: dict[str, Sequence[float]],
    *,
    baseline_s: Sequence[float] = SECONDS,
    candidate_s: Sequence[float] = SECONDS,
) -> tuple[Path, Path]:
    """Logs of the given fields' values (name -> values in its log unit), every other field 0."""

    def columns(values: dict[str, Sequence[float]]) -> dict[str, np.ndarray]:
        return {field_named(name).column: _si(name, v) for name, v in values.items()}

    return (
        write_trajectory_log(folder / "baseline.mcap", flat_trajectory(baseline_s, **columns(baseline))),
        write_trajectory_log(folder / "candidate.mcap", flat_trajectory(candidate_s, **columns(candidate))),
    )


def field_logs(
    folder: Path, name: str, baseline: Sequence[float], candidate: Sequence[float], **times: Sequence[float]
) -> tuple[Path, Path]:
    """Logs that differ in the field ``name`` alone (values in its log unit), every other field 0."""
    return fields_logs(folder, {name: baseline}, {name: candidate}, **times)


def factor_of_each(factors: list[float]) -> dict[str, float]:
    """The factor of each field of FIELD_CASES: ``factors`` repeated in turn."""
    return dict(zip(FIELD_CASE_IDS, factors * len(FIELD_CASES), strict=False))


@FIELD_FACTORS
@pytest.mark.parametrize("source", SOURCES)
def test_field_bands(source: str, factors: list[float], tmp_path: Path) -> None:
    # Every field of FIELD_CASES differs in one pair of logs, each by its own factor x its own band (mixed: the
    # fields alternately just inside and just outside): each field's verdict is its own. (Each field alone just
    # beyond its band, deciding the exit code by itself, is test_a_difference_exactly_at_the_band_passes.)
    options, limits = tolerance_source(source, {c.field: c.quantity for c in FIELD_CASES}, tmp_path)
    factor = factor_of_each(factors)
    differences = {c.field: factor[c.field] * min(limits[c.field].band(b) for b in c.baseline) for c in FIELD_CASES}
    baseline, candidate = fields_logs(
        tmp_path,
        {c.field: c.baseline for c in FIELD_CASES},
        {c.field: c.candidate(differences[c.field]) for c in FIELD_CASES},
    )
    result, report = compare_json(tmp_path, baseline, candidate, *options)
    verdicts = []
    for case in FIELD_CASES:
        name, limit = case.field, limits[case.field]
        entry = by_field(report)[name]
        assert entry["max_abs_difference"] == pytest.approx(differences[name], rel=1e-9), name
        passed = check_field_verdict(entry, case.baseline, limit)
        assert passed is (factor[name] < 1.0), name
        final = final_by_field(report)[name]
        assert final["baseline"] == pytest.approx(case.baseline[-1], rel=1e-15), name
        verdicts += [passed, check_final_verdict(final, limit)]
    check_the_rest_is_the_same(report, *FIELD_CASE_IDS)
    assert check_span_verdict(report["span"], limits["time_s"])
    assert report["events"] == {"passed": True, "compared": 0, "differences": []}
    check_overall(result, report, all(verdicts))


@pytest.mark.parametrize("beyond", [False, True], ids=["at", "next-float-beyond"])
@pytest.mark.parametrize(
    ("name", "baseline", "override"),
    [
        # the defaults: at a baseline of 0 the band is the absolute tolerance alone, and candidate - 0 is exact
        *((c.field, 0.0, None) for c in FIELD_CASES),
        # numbers whose sums are exact in binary: 1024 m + 0.5 m + 2^-10 x 1024 m; 64 deg + 0.25 + 2^-7 x 64 deg
        ("altitude_m", 1024.0, Limit(0.5, 2.0**-10)),
        ("pitch_deg", 64.0, Limit(0.25, 2.0**-7)),
    ],
)
def test_a_difference_exactly_at_the_band_passes(
    name: str, baseline: float, override: Limit | None, beyond: bool, tmp_path: Path
) -> None:
    limit = override or DOCUMENTED_LIMITS[next(c.quantity for c in FIELD_CASES if c.field == name)]
    options = [] if override is None else ["--tolerance", f"{name}={limit.abs_tol!r},{limit.rel_tol!r}"]
    candidate = baseline + limit.band(baseline)
    if beyond:
        candidate = float(np.nextafter(candidate, math.inf))
    base_log, candidate_log = field_logs(tmp_path, name, _constant(baseline), _constant(candidate))
    result, report = compare_json(tmp_path, base_log, candidate_log, *options)
    entry = by_field(report)[name]
    assert entry["max_abs_difference"] == candidate - baseline  # exactly: nothing lost in the log or the difference
    assert check_field_verdict(entry, [baseline], limit) is not beyond
    assert check_final_verdict(final_by_field(report)[name], limit) is not beyond
    check_the_rest_is_the_same(report, name)
    check_overall(result, report, not beyond)


# time_s: the ends of the spans and the times of events, each against the baseline's (|baseline| = its time)
BASELINE_S = tuple(float(t) for t in range(2, 11))  # 2 to 10 s at 1 Hz
EVENT_S = 4.0  # s, a control event in the baseline
TIME_REFERENCES = {"start": BASELINE_S[0], "end": BASELINE_S[-1], "event": EVENT_S}  # s: the baseline's times


def as_logged_s(time_s: float) -> float:
    """A time (s) as a log holds it, in whole nanoseconds."""
    return round(time_s * 1_000_000_000) / 1_000_000_000


# Each part with the limit from each kind of source (abs alone, rel alone, both, from an option or a file); the
# sign of the shift (earlier or later) with the defaults.
TIME_SOURCES = (
    "default",
    "option-abs",
    "option-rel",
    "option-both",
    "file-both",
    "file-default-abs",
    "file-default-rel",
)
TIME_CASES = [
    *((part, sign, source) for part, sign in (("start", +1), ("end", -1), ("event", +1)) for source in TIME_SOURCES),
    ("end", +1, "default"),
    ("event", -1, "default"),
]


@FACTORS
@pytest.mark.parametrize(
    ("part", "sign", "source"), TIME_CASES, ids=[f"{p}{'+' if s > 0 else '-'}-{o}" for p, s, o in TIME_CASES]
)
def test_time_bands(part: str, sign: float, source: str, factor: float, tmp_path: Path) -> None:
    options, limits = tolerance_source(source, {"time_s": "time"}, tmp_path)
    limit = limits["time_s"]
    reference = TIME_REFERENCES[part]
    moved = as_logged_s(reference + sign * factor * limit.band(reference))
    result, report = compare_json(tmp_path, *time_logs(tmp_path, part, moved), *options)
    assert check_time_verdict(result, report, part, moved, limit) is (factor < 1.0)


@pytest.mark.parametrize("beyond", [False, True], ids=["at", "a-nanosecond-beyond"])
@pytest.mark.parametrize("part", ["start", "end", "event"])
def test_a_time_difference_exactly_at_the_band_passes(part: str, beyond: bool, tmp_path: Path) -> None:
    # 0.25 s + 2^-5 x (2, 10 or 4 s) and the times moved by it are exact in binary and in whole nanoseconds
    limit = Limit(0.25, 2.0**-5)
    reference = TIME_REFERENCES[part]
    moved = as_logged_s(reference + limit.band(reference) + (1e-9 if beyond else 0.0))  # logs hold whole ns
    options = ["--tolerance", f"time_s={limit.abs_tol!r},{limit.rel_tol!r}"]
    result, report = compare_json(tmp_path, *time_logs(tmp_path, part, moved), *options)
    assert check_time_verdict(result, report, part, moved, limit) is not beyond


def time_logs(folder: Path, part: str, moved: float) -> tuple[Path, Path]:
    """Logs at BASELINE_S, the candidate's ``part`` (its first or last sample or a control event) at ``moved``."""
    times = list(BASELINE_S)
    if part != "event":
        times[0 if part == "start" else -1] = moved
    control = [Event(EVENT_S, "control", "pitch rate 1 deg/s")] if part == "event" else []
    moved_control = [replace(e, time_s=moved) for e in control]
    return (
        write_trajectory_log(folder / "baseline.mcap", flat_trajectory(BASELINE_S, control)),
        write_trajectory_log(folder / "candidate.mcap", flat_trajectory(times, moved_control)),
    )


def check_time_verdict(result: Result, report: dict, part: str, moved: float, limit: Limit) -> bool:
    """The verdict on logs of :func:`time_logs`: the span's and the event's recomputed, the rest the same."""
    span = check_span_verdict(report["span"], limit)
    event = within(moved - EVENT_S, [EVENT_S], limit) if part == "event" else True
    differences = [] if event else [("control", EVENT_S, moved)]
    reported = [(d["kind"], d["baseline_time_s"], d["candidate_time_s"]) for d in report["events"]["differences"]]
    assert reported == differences
    assert report["events"]["passed"] is event
    check_the_rest_is_the_same(report)
    check_overall(result, report, span and event)
    return span and event


@pytest.mark.parametrize(
    ("candidate", "differences"),
    [
        ([(0.0, "start"), (EVENT_S, "control"), (10.0, "end")], []),
        (
            [(0.0, "start"), (EVENT_S, "ground_contact"), (10.0, "end")],  # another kind at the same time
            [("control", EVENT_S, None), ("ground_contact", None, EVENT_S)],
        ),
        ([(0.0, "start"), (EVENT_S, "control"), (6.0, "control"), (10.0, "end")], [("control", None, 6.0)]),
        ([(0.0, "start"), (10.0, "end")], [("control", EVENT_S, None)]),
    ],
    ids=["same", "another-kind", "one-more", "one-less"],
)
def test_event_kinds(candidate: list[tuple[float, str]], differences: list[tuple], tmp_path: Path) -> None:
    times = [0.0, 5.0, 10.0]
    kinds = [(0.0, "start"), (EVENT_S, "control"), (10.0, "end")]
    logs = [
        write_trajectory_log(tmp_path / f"{name}.mcap", flat_trajectory(times, [Event(t, k, k) for t, k in events]))
        for name, events in (("baseline", kinds), ("candidate", candidate))
    ]
    result, report = compare_json(tmp_path, *logs)
    reported = [(d["kind"], d["baseline_time_s"], d["candidate_time_s"]) for d in report["events"]["differences"]]
    assert reported == differences
    assert report["events"]["passed"] is (not differences)
    check_the_rest_is_the_same(report)
    check_overall(result, report, not differences)


@FIELD_FACTORS
def test_final_state_bands(factors: list[float], tmp_path: Path) -> None:
    # The candidate has one more sample, 0.5 s after the baseline's last (within --tolerance time_s=1): over the
    # common span the logs are the same, and only the final states (each log's last sample) differ, each field's
    # by its factor x the default band at its last baseline value.
    factor = factor_of_each(factors)
    limits = {c.field: DOCUMENTED_LIMITS[c.quantity] for c in FIELD_CASES}
    differences = {c.field: factor[c.field] * limits[c.field].band(c.baseline[-1]) for c in FIELD_CASES}
    baseline, candidate = fields_logs(
        tmp_path,
        {c.field: c.baseline for c in FIELD_CASES},
        {c.field: [*c.baseline, *c.candidate(differences[c.field], c.baseline[-1:])] for c in FIELD_CASES},
        candidate_s=[*SECONDS, SECONDS[-1] + 0.5],
    )
    result, report = compare_json(tmp_path, baseline, candidate, "--tolerance", "time_s=1")
    assert check_span_verdict(report["span"], Limit(1.0))
    verdicts = []
    for case in FIELD_CASES:
        name = case.field
        entry = by_field(report)[name]
        assert entry["max_abs_difference"] == 0.0, name
        assert check_field_verdict(entry, case.baseline, limits[name])
        final = final_by_field(report)[name]
        assert abs(final["difference"]) == pytest.approx(differences[name], rel=1e-9), name
        passed = check_final_verdict(final, limits[name])
        assert passed is (factor[name] < 1.0), name
        verdicts.append(passed)
    check_the_rest_is_the_same(report, *FIELD_CASE_IDS)
    check_overall(result, report, all(verdicts))


# Logs of different rates and lengths: compared over the common span at the coarser log's sample times, the
# finer interpolated. The altitude falls linearly (exact to interpolate) from 1000 m at 50 m/s, the candidate
# the same + a constant difference, so the band is narrowest (the relative part least) where the altitude is.
ALTITUDE_LAW = (1000.0, -50.0)  # m, m/s


def _altitude(time_s: Sequence[float]) -> list[float]:
    return [ALTITUDE_LAW[0] + ALTITUDE_LAW[1] * t for t in time_s]


def _rate(hz: int, end_s: float = 10.0) -> list[float]:
    return [i / hz for i in range(round(end_s * hz) + 1)]


@FACTORS
@pytest.mark.parametrize("source", ["default", "option-both"])
@pytest.mark.parametrize(
    ("baseline_s", "candidate_s", "compared_at"),
    [(_rate(10), _rate(4), "candidate"), (_rate(4), _rate(10), "baseline"), (_rate(10), _rate(4, 9.5), "candidate")],
    ids=["candidate-coarser", "baseline-coarser", "candidate-coarser-and-shorter"],
)
def test_interpolated_bands(
    baseline_s: list[float], candidate_s: list[float], compared_at: str, source: str, factor: float, tmp_path: Path
) -> None:
    options, limits = tolerance_source(source, {"altitude_m": "length"}, tmp_path)
    limit, time_limit = limits["altitude_m"], limits["time_s"]
    end = min(baseline_s[-1], candidate_s[-1])
    compared = [t for t in (candidate_s if compared_at == "candidate" else baseline_s) if t <= end]
    at_compared = _altitude(compared)  # the baseline's values at the compared times
    offset = factor * min(limit.band(b) for b in at_compared)
    baseline, candidate = field_logs(
        tmp_path,
        "altitude_m",
        _altitude(baseline_s),
        [a + offset for a in _altitude(candidate_s)],
        baseline_s=baseline_s,
        candidate_s=candidate_s,
    )
    result, report = compare_json(tmp_path, baseline, candidate, *options)
    assert (report["span"]["compared_at"], report["span"]["compared_times"]) == (compared_at, len(compared))
    entry = by_field(report)["altitude_m"]
    assert entry["max_abs_difference"] == pytest.approx(offset, rel=1e-9)
    passed = check_field_verdict(entry, at_compared, limit)
    assert passed is (factor < 1.0)
    beyond = [t for t, b in zip(compared, at_compared, strict=True) if not within(offset, [b], limit)]
    assert entry["first_beyond_s"] == (beyond[0] if beyond else None)
    span = check_span_verdict(report["span"], time_limit)
    final = check_final_verdict(final_by_field(report)["altitude_m"], limit)
    assert span is (candidate_s[-1] == baseline_s[-1])  # the shorter log ends 0.5 s early
    check_overall(result, report, passed and span and final)


# Values that are not finite (null in a log): one equals a non-finite value in the other log and differs
# infinitely (null in the JSON) from a finite one; interpolating next to one gives a non-finite value.
@pytest.mark.parametrize(
    ("baseline_nulls", "candidate_nulls", "first_beyond_s", "final_passed"),
    [
        ([1.0], [1.0], None, True),
        ([], [2.0], 2.0, True),
        ([2.0], [], 2.0, True),
        ([4.0], [4.0], None, True),
        ([], [4.0], 4.0, False),
    ],
    ids=["both-at-one-time", "candidate", "baseline", "both-at-the-end", "candidate-at-the-end"],
)
def test_values_that_are_not_finite(
    baseline_nulls: list[float],
    candidate_nulls: list[float],
    first_beyond_s: float | None,
    final_passed: bool,
    tmp_path: Path,
) -> None:
    lift = 1000.0  # N, wherever it is finite
    base_log, candidate_log = field_logs(
        tmp_path,
        "lift_n",
        [math.nan if t in baseline_nulls else lift for t in SECONDS],
        [math.nan if t in candidate_nulls else lift for t in SECONDS],
    )
    result, report = compare_json(tmp_path, base_log, candidate_log)
    entry = by_field(report)["lift_n"]
    assert (entry["max_abs_difference"], entry["first_beyond_s"]) == (
        0.0 if first_beyond_s is None else None,
        first_beyond_s,
    )
    passed = check_field_verdict(entry, [lift], DOCUMENTED_LIMITS["force"])
    assert passed is (first_beyond_s is None)
    final = final_by_field(report)["lift_n"]
    assert check_final_verdict(final, DOCUMENTED_LIMITS["force"]) is final_passed
    check_the_rest_is_the_same(report, "lift_n")
    check_overall(result, report, passed and final_passed)


def test_a_value_interpolated_next_to_a_null_is_not_finite(tmp_path: Path) -> None:
    # The candidate at 10 Hz has a null at 0.3 s; compared at the baseline's 4 Hz times, 0.25 s is interpolated
    # between 0.2 and 0.3 s (so null), while 0.5 s is a sample of both and is compared as it is.
    candidate_s = _rate(10, 1.0)
    base_log, candidate_log = field_logs(
        tmp_path,
        "lift_n",
        [1000.0] * 5,
        [math.nan if t == 0.3 else 1000.0 for t in candidate_s],
        baseline_s=_rate(4, 1.0),
        candidate_s=candidate_s,
    )
    result, report = compare_json(tmp_path, base_log, candidate_log)
    entry = by_field(report)["lift_n"]
    assert (entry["max_abs_difference"], entry["first_beyond_s"]) == (None, 0.25)
    assert check_field_verdict(entry, [1000.0], DOCUMENTED_LIMITS["force"]) is False
    check_overall(result, report, False)


def junit_failures(path: Path) -> dict[str, str]:
    """The failure message of each failed testcase of a JUnit report, by testcase name."""
    cases = ET.parse(path).getroot().iter("testcase")
    return {c.get("name", ""): c.find("failure").get("message", "") for c in cases if c.find("failure") is not None}


def table_row(stdout: str, name: str) -> list[str]:
    """The cells of field ``name``'s row of compare's table (split at spaces)."""
    return next(line.split() for line in stdout.splitlines() if line.startswith(f"{name} "))


@pytest.mark.parametrize("time_s", [2.0, 4.0], ids=["inside", "last-sample"])
@pytest.mark.parametrize("where", ["candidate", "baseline"])
def test_a_value_that_is_nan_is_named_so_not_infinity(where: str, time_s: float, tmp_path: Path) -> None:
    # Before: "altitude_m: max |Δ| inf m, infx its tolerance" in the verdict, the table and JUnit, and the final
    # state "(Δ +inf)"; the JSON's null and the verdict FAIL were right, and still are.
    with_nan = [math.nan if t == time_s else 1000.0 for t in SECONDS]
    steady = list(_constant(1000.0))
    logs = (steady, with_nan) if where == "candidate" else (with_nan, steady)
    base_log, candidate_log = field_logs(tmp_path, "altitude_m", *logs)
    junit = tmp_path / "c.xml"
    result, report = compare_json(tmp_path, base_log, candidate_log, "--junit", junit)
    entry = by_field(report)["altitude_m"]
    assert (entry["max_abs_difference"], entry["worst_ratio"], entry["first_beyond_s"]) == (None, None, time_s)
    assert check_field_verdict(entry, [1000.0], DOCUMENTED_LIMITS["length"]) is False
    check_overall(result, report, False)
    expected = f"altitude_m: the {where} is NaN at t = {time_s:g} s, first beyond at t = {time_s:g} s"
    assert f"result  FAIL: 1 of {len(report['fields'])} fields beyond tolerance, first {expected}" in result.stdout
    assert table_row(result.stdout, "altitude_m") == [
        *("altitude_m", "m", "nan", "nan", "nan", "0.01", "1e-06", "nan", f"{time_s:g}", "s", "FAIL")
    ]
    failures = junit_failures(junit)
    assert failures.pop("altitude_m") == f"{expected} (tolerance 0.01 m + 1e-06·|baseline|)"
    shown = {"candidate": "1000 -> nan", "baseline": "nan -> 1000"}[where]
    if time_s == SECONDS[-1]:  # each log's last sample: the final state differs, by no number either
        assert f"final   DIFFERS in 1 fields: altitude_m {shown} m (Δ nan)" in result.stdout
        assert "(Δ nan), tolerance 0.01 m" in failures.pop("final_state.altitude_m")
    assert failures == {}
    assert "inf" not in result.stdout


@pytest.mark.parametrize(
    ("factor", "beyond"),
    [(0.99996, False), (1.0, False), ("next float", True), (1.00004, True), (1.01, True)],
    ids=["just-inside", "at", "next-float-beyond", "1.00004-of-it", "1.01-of-it"],
)
def test_a_field_beyond_its_band_never_reads_as_within(factor: float | str, beyond: bool, tmp_path: Path) -> None:
    # Before: a difference one float beyond the band read "max |Δ| 0.01 m, 1x its tolerance ... FAIL" (4
    # significant digits). A ratio beyond the band now takes the fewest digits from 4 up that read above 1.
    baseline, limit = 1024.0, Limit(0.5, 2.0**-10)  # the band, 1.5 m, and its sums are exact in binary
    band = limit.band(baseline)
    at = baseline + band
    candidate = float(np.nextafter(at, math.inf)) if factor == "next float" else baseline + float(factor) * band
    options = ["--tolerance", f"altitude_m={limit.abs_tol!r},{limit.rel_tol!r}"]
    junit = tmp_path / "c.xml"
    base_log, candidate_log = field_logs(tmp_path, "altitude_m", _constant(baseline), _constant(candidate))
    result, report = compare_json(tmp_path, base_log, candidate_log, *options, "--junit", junit)
    entry = by_field(report)["altitude_m"]
    passed = check_field_verdict(entry, [baseline], limit)  # recomputed from the largest difference and the limit
    assert passed is not beyond
    found = re.search(r"altitude_m: max \|Δ\| \S+ m, (\S+)x its tolerance", result.stdout)
    assert found is not None, result.stdout
    shown = found.group(1)
    ratio = entry["max_abs_difference"] / band
    assert (float(shown) > 1.0) is beyond  # a field beyond its band never reads 1 or less, one within never more
    assert float(shown) == pytest.approx(ratio, rel=5e-5)
    digits = len(shown.replace(".", "").lstrip("0"))
    assert digits <= 4 or (beyond and float(f"{ratio:.{digits - 1}g}") <= 1.0), shown  # no more digits than needed
    assert table_row(result.stdout, "altitude_m")[7:] == [shown, *(("-", "ok") if passed else ("0", "s", "FAIL"))]
    if beyond:
        assert f"{shown}x its tolerance" in junit_failures(junit)["altitude_m"]


# --- tolerances ---


def test_a_tolerance_file_loosens_exactly_what_it_names(shipped_logs: dict[str, Path], tmp_path: Path) -> None:
    heavier = edited_scenario(
        tmp_path / "heavier",
        "level",
        "aircraft: c172p",
        f"aircraft: {{preset: c172p, mass: {1.01 * LEVEL.aircraft.mass_kg!r} kg}}",
    )
    candidate = run_log(heavier, tmp_path)
    _, strict = compare_json(tmp_path, shipped_logs["level"], candidate)
    loose = tmp_path / "loose.yaml"
    loose.write_text("weight_n: 100 N   # the mass change is intended\n", encoding="utf-8")
    _, loosened = compare_json(tmp_path, shipped_logs["level"], candidate, "--tolerances", loose)
    loose_limit = Limit(100.0, 1e-6)  # the file's abs; the rel not given keeps its default
    beyond = failing(strict)
    assert "weight_n" in beyond
    assert failing(loosened, {"weight_n": loose_limit}) == [name for name in beyond if name != "weight_n"]
    # The weight is m g at every sample: 1% more is 84.5 N, beyond 0.1 N + 1e-6 x 8446 N, within 100 N + ...
    weight = final_by_field(strict)["weight_n"]["baseline"]
    assert (read_log(shipped_logs["level"]).trajectory["weight_n"] == weight).all()
    assert check_field_verdict(by_field(strict)["weight_n"], [weight], DOCUMENTED_LIMITS["force"]) is False
    assert check_field_verdict(by_field(loosened)["weight_n"], [weight], loose_limit) is True
    assert check_final_verdict(final_by_field(strict)["weight_n"], DOCUMENTED_LIMITS["force"]) is False
    assert check_final_verdict(final_by_field(loosened)["weight_n"], loose_limit) is True
    for name, entry in by_field(strict).items():
        if name != "weight_n":
            assert by_field(loosened)[name] == entry, name
    assert loosened["span"] == strict["span"]
    assert loosened["final"] == [f | {"passed": True} if f["field"] == "weight_n" else f for f in strict["final"]]


def test_tolerances_from_the_command_line_override_the_file(tmp_path: Path) -> None:
    path = tmp_path / "tolerances.yaml"
    path.write_text(
        "default:\n  rel: 1e-4\n  abs: {length: 1 ft, angle: 0.01 rad}\n"
        "altitude_m: {abs: 0.5, rel: 0}\npitch_deg: 0.1\ntime_s: 0.01 s\n",
        encoding="utf-8",
    )
    tolerances = compare_cli.build_tolerances(path, ["pitch_deg=0.2 deg", "altitude_m=,1e-3", "thrust_n=5"])
    assert tolerances["altitude_m"] == Tolerance(0.5, 1e-3)  # the file's abs, the option's rel
    assert tolerances["pitch_deg"] == Tolerance(pytest.approx(0.2), 1e-4)  # the option's abs, default's rel
    assert tolerances["east_m"] == Tolerance(pytest.approx(0.3048), 1e-4)  # the default's length
    assert tolerances["bank_deg"] == Tolerance(pytest.approx(math.degrees(0.01)), 1e-4)  # rad given, deg kept
    assert tolerances["thrust_n"] == Tolerance(5.0, 1e-4)
    assert tolerances["time_s"] == Tolerance(0.01, 1e-4)
    assert tolerances["speed_mps"] == Tolerance(1e-3, 1e-4)  # no speed in default.abs: the built-in abs


def test_tolerance_values_and_units() -> None:
    assert parse_absolute(0.5, field_named("altitude_m")) == 0.5
    assert parse_absolute("0.5", field_named("pitch_deg")) == 0.5  # a bare number is in degrees, as named
    assert parse_absolute("0.5 deg", field_named("pitch_deg")) == pytest.approx(0.5)
    assert parse_absolute("1 deg/s", field_named("roll_rate_degps")) == pytest.approx(1.0)
    assert parse_absolute("10 ft", field_named("altitude_m")) == pytest.approx(3.048)
    assert parse_absolute("2 kt", field_named("speed_mps")) == pytest.approx(1.0289, rel=1e-4)
    assert parse_absolute("1 lbf", field_named("lift_n")) == pytest.approx(4.44822, rel=1e-5)
    assert parse_tolerance_option("speed_mps=0.01,0.1 %") == ("speed_mps", ToleranceChange(0.01, pytest.approx(1e-3)))
    assert parse_tolerance_option("speed_mps=,5%") == ("speed_mps", ToleranceChange(None, 0.05))
    assert parse_tolerance_option("speed_mps=,5 percent") == ("speed_mps", ToleranceChange(None, pytest.approx(0.05)))
    assert parse_tolerance_option(" time_s = 1 ms ") == ("time_s", ToleranceChange(pytest.approx(1e-3), None))
    assert [f.name for f in FIELDS][:3] == ["east_m", "north_m", "altitude_m"]


def test_a_tolerance_of_minus_zero_is_zero(tmp_path: Path, shipped_logs: dict[str, Path]) -> None:
    result, report = compare_json(tmp_path, shipped_logs["climb"], shipped_logs["climb"], "-t", "altitude_m=-0,-0")
    assert result.exit_code == 0, describe(result)
    altitude = next(f for f in report["fields"] if f["field"] == "altitude_m")
    assert [math.copysign(1.0, altitude[key]) for key in ("abs_tolerance", "rel_tolerance")] == [1.0, 1.0]
    row = next(line for line in result.stdout.splitlines() if line.startswith("altitude_m "))
    assert "-0" not in row, row  # it read 'abs tol -0, rel tol -0'


@pytest.mark.parametrize(
    ("option", "message"),
    [
        ("altitude_m", "--tolerance 'altitude_m': write FIELD=ABS[,REL], e.g. altitude_m=0.5 or 'pitch_deg=0.01 deg'"),
        ("altitud_m=1", "--tolerance 'altitud_m=1': unknown field 'altitud_m'; did you mean 'altitude_m'?"),
        ("pitch_rad=1", "--tolerance 'pitch_rad=1': unknown field 'pitch_rad'; did you mean 'pitch_deg'?"),
        ("altitude_m=1,2,3", "--tolerance 'altitude_m=1,2,3': at most two values, ABS and REL, separated by one comma"),
        ("altitude_m=-1", "--tolerance 'altitude_m=-1': a tolerance must not be negative, got -1 m"),
        ("altitude_m=5 kg", "--tolerance 'altitude_m=5 kg': '5 kg' is not a length (expected a unit convertible to m"),
        ("altitude_m=1,-0.1", "--tolerance 'altitude_m=1,-0.1': a tolerance must not be negative, got -0.1"),
        # a number past the largest float is named as written, not as the inf it became
        ("altitude_m=,1e400%", "--tolerance 'altitude_m=,1e400%': '1e400%' is not a finite number\n"),
        ("altitude_m=,1e400", "--tolerance 'altitude_m=,1e400': '1e400' is not a finite number\n"),
        ("altitude_m=1e400", "--tolerance 'altitude_m=1e400': '1e400' is not a finite number\n"),
        ("altitude_m=,inf%", "--tolerance 'altitude_m=,inf%': inf is not a finite number\n"),
        # a typo of a percentage, refused: pint read '5 %%' as percent squared, a band 100x tighter (rel 0.0005)
        ("thrust_n=1,5 %%", "--tolerance 'thrust_n=1,5 %%': '5 %%' is not a relative tolerance: write e.g. '5%'\n"),
        ("thrust_n=1,%", "--tolerance 'thrust_n=1,%': '%' is not a relative tolerance: write e.g. '5%'\n"),
    ],
)
def test_bad_tolerance_options(shipped_logs: dict[str, Path], option: str, message: str) -> None:
    result = invoke("compare", shipped_logs["climb"], shipped_logs["climb"], "--tolerance", option)
    assert result.exit_code == 2, describe(result)
    assert result.stderr.startswith(f"error: {message}"), result.stderr
    assert result.stdout == ""


@pytest.mark.parametrize(
    ("text", "messages"),
    [
        ("altitude: 1 m\n", ["1: altitude: unknown field; did you mean 'altitude_m'?"]),
        ("altitude_m: -1\n", ["1: altitude_m: a tolerance must not be negative, got -1 m"]),
        ("pitch_deg: 5 kg\n", ["1: pitch_deg: '5 kg' is not an angle (expected a unit convertible to rad"]),
        ("lift_n: {abs: 1 N, rell: 0.1}\n", ["1: lift_n.rell: unknown field; did you mean 'rel'?"]),
        ("lift_n: {}\n", ["1: lift_n: give abs, rel or both"]),
        ("lift_n: [1, 2]\n", ["1: lift_n: expected a number or a string with a unit, got a list"]),
        ("default:\n  abs: 5\n", ["2: default.abs: must be a mapping of quantity to tolerance (fields differ in"]),
        ("default:\n  abs: {lenght: 1 m}\n", ["2: default.abs.lenght: unknown field; did you mean 'length'?"]),
        ("default:\n  rel: -1\n", ["2: default.rel: a tolerance must not be negative, got -1"]),
        ("default:\n  rel: nan\n", ["2: default.rel: nan is not a finite number"]),
        ("default:\n  rel: nan%\n", ["2: default.rel: nan is not a finite number"]),  # as a validation case says
        ("default:\n  rel: inf %\n", ["2: default.rel: inf is not a finite number"]),
        ("default:\n  rel: 1e400%\n", ["2: default.rel: '1e400%' is not a finite number"]),
        ("altitude_m: 1e400\n", ["1: altitude_m: '1e400' is not a finite number"]),
        ("default:\n  rel: -1%\n", ["2: default.rel: a tolerance must not be negative, got '-1%'"]),
        ("default:\n  rel: 5 %%\n", ["2: default.rel: '5 %%' is not a relative tolerance: write e.g. '5%'"]),
        ("lift_n: {rel: 5%%}\n", ["1: lift_n.rel: '5%%' is not a relative tolerance: write e.g. '5%'"]),
        ("- altitude_m\n", ["1: a tolerance file must be a YAML mapping of fields, not a list"]),
        ("altitude_m: [\n", [":1: invalid YAML"]),
        (
            "time_s: 1 m\nspeed_mps: 1 kg\n",
            ["1: time_s: '1 m' is not a time", "2: speed_mps: '1 kg' is not a speed"],  # every problem, at once
        ),
    ],
)
def test_bad_tolerance_files_are_reported_by_file_line_and_field(
    shipped_logs: dict[str, Path], tmp_path: Path, text: str, messages: list[str]
) -> None:
    path = tmp_path / "tolerances.yaml"
    path.write_text(text, encoding="utf-8")
    result = invoke("compare", shipped_logs["climb"], shipped_logs["climb"], "--tolerances", path)
    assert result.exit_code == 2, describe(result)
    lines = result.stderr.splitlines()
    assert len(lines) == len(messages), result.stderr
    for line, message in zip(lines, messages, strict=True):
        assert line.startswith(f"{path}:{message}") or line.startswith(f"{path}{message}"), (line, message)


def test_a_missing_tolerance_file(shipped_logs: dict[str, Path], tmp_path: Path) -> None:
    result = invoke("compare", shipped_logs["climb"], shipped_logs["climb"], "--tolerances", tmp_path / "none.yaml")
    assert result.exit_code == 2, describe(result)
    assert result.stderr.strip() == f"{tmp_path / 'none.yaml'}: no such file"


# --- outputs ---


def test_json_junit_and_plot_outputs(shipped_logs: dict[str, Path], tmp_path: Path) -> None:
    later = edited_scenario(
        tmp_path / "later", "climb", "- at: 10 s\n      pitch_rate", "- at: 10.5 s\n      pitch_rate"
    )
    candidate = run_log(later, tmp_path)
    json_path, junit_path, plot_path = tmp_path / "c.json", tmp_path / "c.xml", tmp_path / "figures" / "c.png"
    result = invoke(
        "compare", shipped_logs["climb"], candidate, "--json", json_path, "--junit", junit_path, "--plot", plot_path
    )
    assert result.exit_code == 1, describe(result)
    report = json.loads(json_path.read_text(encoding="utf-8"))
    assert report["baseline"] == str(shipped_logs["climb"])
    beyond = failing(report)
    assert beyond[:2] == ["pitch_rate_degps", "pitch_deg"]
    check_overall(result, report, False)
    assert report["rule"] == "|candidate - baseline| <= abs + rel * |baseline|"
    assert len(report["fields"]) == len(FIELDS)
    assert {f["field"] for f in report["fields"]} == {f.name for f in FIELDS}

    suite = ET.parse(junit_path).getroot().find("testsuite")
    assert suite is not None
    cases = suite.findall("testcase")
    finals = [f"final_state.{f.name}" for f in FIELDS]
    assert [c.get("name") for c in cases] == [f.name for f in FIELDS] + ["span", "events", *finals]
    failed = [c.get("name") for c in cases if c.find("failure") is not None]
    failed_finals = [f"final_state.{f['field']}" for f in report["final"] if not f["passed"]]
    assert failed_finals  # the later pitch-up ends elsewhere
    assert failed == [f.name for f in FIELDS if f.name in beyond] + ["events", *failed_finals]
    assert suite.get("tests") == str(len(report["fields"]) + 2 + len(report["final"]))
    assert suite.get("failures") == str(len(failed))
    pitch_failure = next(c for c in cases if c.get("name") == "pitch_deg").find("failure")
    assert pitch_failure is not None
    assert "pitch_deg: max |Δ| 0.5 deg" in (pitch_failure.get("message") or "")
    assert "(tolerance 0.001 deg)" in (pitch_failure.get("message") or "")

    overlay, difference = plot_path, tmp_path / "figures" / "c-difference.png"
    for figure in (overlay, difference):
        assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert f"figure     {figure}" in result.stdout
    assert compare_cli.plotted_fields(_comparison(shipped_logs["climb"], candidate))[:2] == [
        "pitch_rate_degps",
        "pitch_deg",
    ]


def _comparison(baseline: Path, candidate: Path) -> Comparison:
    return compare_trajectories(read_log(baseline).trajectory, read_log(candidate).trajectory, DEFAULT_TOLERANCES)


def test_a_bad_figure_suffix_is_refused_before_comparing(shipped_logs: dict[str, Path], tmp_path: Path) -> None:
    result = invoke("compare", shipped_logs["climb"], shipped_logs["climb"], "--plot", tmp_path / "c.txt")
    assert result.exit_code == 2, describe(result)
    assert "cannot write a figure as '.txt'; use one of .png, .svg, .pdf" in result.stderr
    assert result.stdout == ""


@pytest.mark.parametrize("name", ["fig.", "noext.", "fig.png."])
def test_a_figure_name_ending_in_a_dot_is_refused_before_any_output(name: str, tmp_path: Path) -> None:
    # 'fig.' has no suffix to Python, but its difference figure 'fig.-difference' had one ('.-difference'):
    # the overlay and the JSON were written before that figure failed with a traceback
    baseline, candidate = field_logs(tmp_path / "logs", "altitude_m", [0.0] * len(SECONDS), [1.0] * len(SECONDS))
    outputs = tmp_path / "outputs"
    result = invoke("compare", baseline, candidate, "--plot", outputs / name, "--json", outputs / "r.json")
    assert result.exit_code == 2, describe(result)
    assert result.stderr == f"error: {outputs / name}: cannot write a figure as '.'; use one of .png, .svg, .pdf\n"
    assert result.stdout == ""
    assert not outputs.exists()


@pytest.mark.parametrize(("name", "difference"), [("same", "same-difference"), ("fig..png", "fig.-difference.png")])
def test_a_figure_name_without_a_suffix_is_a_png_as_plot_writes_it(name: str, difference: str, tmp_path: Path) -> None:
    baseline, candidate = field_logs(tmp_path / "logs", "altitude_m", [0.0] * len(SECONDS), [1.0] * len(SECONDS))
    result = invoke("compare", baseline, candidate, "--plot", tmp_path / name)
    assert result.exit_code == 1, describe(result)
    for figure in (tmp_path / name, tmp_path / difference):
        assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert f"figure     {figure}" in result.stdout
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["logs", name, difference])


# --- bad input ---


def _mcap_without_state(path: Path) -> None:
    stream = io.BytesIO()
    writer = Writer(stream)
    writer.start()
    schema = writer.register_schema("other", "jsonschema", b"{}")
    channel = writer.register_channel("/other", "json", schema)
    writer.add_message(channel, log_time=0, data=b"{}", publish_time=0)
    writer.finish()
    path.write_bytes(stream.getvalue())


def _damaged_log(kind: str, good: Path, bad: Path) -> None:
    """Write a bad log of ``kind`` at ``bad`` (from the good log ``good`` where it needs one)."""
    if kind == "empty":
        bad.write_bytes(b"")
    elif kind == "not-mcap":
        bad.write_text("time,altitude\n0,1000\n", encoding="utf-8")
    elif kind == "truncated":
        bad.write_bytes(good.read_bytes()[:100_000])
    elif kind == "corrupt":
        bad.write_bytes(_flip(good.read_bytes(), 150_000))
    elif kind == "no-state-channel":
        _mcap_without_state(bad)


@pytest.mark.parametrize(
    ("kind", "message"),
    [
        ("empty", "empty file (0 bytes), not an MCAP log"),
        ("not-mcap", "not an MCAP file (it does not start with the MCAP magic bytes)"),
        ("truncated", "truncated MCAP file: it does not end with the MCAP footer and magic bytes"),
        ("corrupt", "corrupt MCAP file: "),
        ("no-state-channel", "no /aircraft/state channel: not a flightsim log (its topics: /other)"),
        ("missing", "no such file"),
    ],
)
def test_bad_logs_exit_2_with_a_clear_message(
    shipped_logs: dict[str, Path], tmp_path: Path, kind: str, message: str
) -> None:
    bad = tmp_path / "bad.mcap"
    _damaged_log(kind, shipped_logs["climb"], bad)
    for args in ((shipped_logs["climb"], bad), (bad, shipped_logs["climb"])):
        result = invoke("compare", *args)
        assert result.exit_code == 2, describe(result)
        assert result.stderr.startswith(f"error: {bad}: {message}"), result.stderr
        assert len(result.stderr.splitlines()) == 1
        assert result.stdout == ""


def _flip(data: bytes, index: int) -> bytes:
    damaged = bytearray(data)
    damaged[index] ^= 0xFF
    return bytes(damaged)


def test_a_directory_is_refused_by_the_reader_in_one_line(shipped_logs: dict[str, Path], tmp_path: Path) -> None:
    result = invoke("compare", shipped_logs["climb"], tmp_path)
    assert result.exit_code == 2, describe(result)
    assert result.stderr == f"error: {tmp_path}: is a directory, not a log file\n"


def test_both_logs_bad_both_reported(tmp_path: Path) -> None:
    empty, text = tmp_path / "empty.mcap", tmp_path / "text.mcap"
    empty.write_bytes(b"")
    text.write_text("hello")
    result = invoke("compare", empty, text)
    assert result.exit_code == 2, describe(result)
    assert result.stderr.splitlines() == [
        f"error: {empty}: empty file (0 bytes), not an MCAP log",
        f"error: {text}: not an MCAP file (it does not start with the MCAP magic bytes)",
    ]


def test_logs_that_share_no_time(shipped_logs: dict[str, Path]) -> None:
    trajectory = read_log(shipped_logs["climb"]).trajectory
    later = replace(trajectory, columns={**trajectory.columns, "time_s": trajectory.time_s + 100.0})
    with pytest.raises(ValueError, match="the logs share no time: the baseline spans 0 to 60 s, the candidate 100"):
        compare_trajectories(trajectory, later, DEFAULT_TOLERANCES)


def test_help() -> None:
    result = invoke("compare", "-h")
    assert result.exit_code == 0, describe(result)
    assert "|candidate - baseline| <= abs + rel * |baseline|" in result.stdout
    assert "--tolerance FIELD=ABS[,REL]" in result.stdout


THRUST_APART = re.compile(  # the final thrust's JUnit failure: its difference and its tolerance, as written
    r"^final thrust_n: baseline 1500, candidate 1510 N \(Δ \+(?P<difference>[0-9.e+-]+)\), "
    r"tolerance (?P<band>[0-9.e+-]+) N$"
)


@pytest.mark.parametrize("tolerance", [9.999999999999, 10.000000000001, 9.99, 10.5])
def test_a_difference_and_its_tolerance_read_apart_when_they_differ(tolerance: float, tmp_path: Path) -> None:
    # The thrust differs by 10 N all along, to the end: the verdict recomputed is |10| <= tolerance, rel 0.
    baseline, candidate = field_logs(tmp_path, "thrust_n", _constant(1500.0), _constant(1510.0))
    junit = tmp_path / "c.xml"
    result = invoke("compare", baseline, candidate, "-t", f"thrust_n={tolerance!r},0", "--junit", junit)
    within = abs(1510.0 - 1500.0) <= tolerance + 0.0 * 1500.0  # |d| <= abs + rel * |baseline|
    assert result.exit_code == (0 if within else 1), describe(result)
    cases = {case.get("name"): case for case in ET.parse(junit).getroot().iter("testcase")}
    final = cases["final_state.thrust_n"]
    failure = final.find("failure")
    assert (failure is None) == within
    message = final.findtext("system-out") if within else failure.get("message")
    shown = THRUST_APART.match(message or "")
    assert shown is not None, message
    difference, band = float(shown["difference"]), float(shown["band"])
    row = next(line.split() for line in result.output.splitlines() if line.startswith("thrust_n "))
    largest, abs_tol = float(row[2]), float(row[5])  # the table's max |Δ| and abs tol
    for figure, limit in ((difference, band), (largest, abs_tol), (difference, tolerance), (10.0, band)):
        assert (figure > limit) == (not within), (message, row)
        assert figure != limit, (message, row)
    assert band == tolerance == abs_tol  # the tolerance as given, each of its figures


@pytest.mark.parametrize(
    ("tolerance", "ratio", "said"),
    [
        ((0.0, 0.0), math.inf, "max |Δ| 3 m, beyond its tolerance of 0, first beyond at t = 1 s"),
        ((0.0, 1e-6), math.inf, "max |Δ| 3 m, more than 1.8e+308x its tolerance, first beyond at t = 1 s"),
        ((0.01, 0.0), 300.0, "max |Δ| 3 m, 300x its tolerance, first beyond at t = 1 s"),
    ],
    ids=["a tolerance of 0", "a relative tolerance of a baseline of 0", "a ratio"],
)
def test_a_difference_beyond_a_tolerance_of_0_is_said_without_a_ratio(
    tolerance: tuple[float, float], ratio: float, said: str
) -> None:
    """It read ``infx its tolerance`` (a helper's fuzzing)."""
    from flightsim_cli.compare import FieldComparison, describe_worst
    from flightsim_cli.tolerances import Tolerance

    field = FieldComparison("altitude_m", "m", Tolerance(*tolerance), 3.0, math.inf, 1.0, ratio, 1.0, 1.0)
    assert describe_worst(field) == f"altitude_m: {said}"


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs Linux's /dev/full")
def test_an_output_not_written_says_which_outputs_were(shipped_logs: dict[str, Path], tmp_path: Path) -> None:
    # the JSON was written before the JUnit report failed, and the line said only "cannot write /dev/full: ..."
    json_path, plot_path = tmp_path / "c.json", tmp_path / "c.png"
    level = shipped_logs["level"]
    result = invoke("compare", level, level, "--json", json_path, "--junit", "/dev/full", "--plot", plot_path)
    assert result.exit_code == 1, describe(result)
    assert result.stderr == (
        f"error: cannot write /dev/full: No space left on device; {json_path} is this run's; /dev/full and "
        f"{plot_path} and {tmp_path / 'c-difference.png'} were not written (an earlier file, if any, is kept)\n"
    )
    assert json.loads(json_path.read_text(encoding="utf-8"))["passed"] is True
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.json"]
