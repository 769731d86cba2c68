"""``flightsim regress``: the shipped scenarios against their committed baselines (what ``make test`` checks),
``--update`` rewriting only what changed, a parallel run equal to a serial one, determinism, exit codes.

Most tests use small variants of the 10 s minimal scenario so that a whole regression takes a fraction of a
second; the first runs the real thing. Verdicts are recomputed from the figures of the JSON report and the limits
(tests/conftest.py), with a baseline just inside and just outside the band.
"""

from __future__ import annotations

import json
import math
import os
import re
import signal
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import Any
from xml.etree import ElementTree as ET

import numpy as np
import pytest
from click.testing import Result

from flightsim_cli import regress
from flightsim_cli.compare import compare_trajectories
from flightsim_cli.mcap_log import read_log
from flightsim_cli.regress import failure_line, special_file_problem
from flightsim_cli.tolerances import DEFAULT_TOLERANCES, FIELDS
from tests.conftest import (
    DOCUMENTED_LIMITS,
    MINIMAL_SCENARIO,
    SCENARIOS,
    Limit,
    check_field_verdict,
    check_final_verdict,
    describe,
    flat_trajectory,
    invoke,
    write_trajectory_log,
)

BASELINES = SCENARIOS / "baselines"


def scenario_text(name: str, old: str = "", new: str = "") -> str:
    """The minimal scenario named ``name``, with ``old`` replaced by ``new`` (exactly once) if given."""
    text = MINIMAL_SCENARIO.replace("name: minimal", f"name: {name}")
    if old:
        assert text.count(old) == 1, old
        text = text.replace(old, new)
    return text


def write_suite(folder: Path, scenarios: dict[str, str]) -> Path:
    """A folder of scenario files NAME.yaml with the given texts."""
    folder.mkdir(parents=True, exist_ok=True)
    for name, text in scenarios.items():
        (folder / f"{name}.yaml").write_text(text, encoding="utf-8")
    return folder


def lines_by_name(result: Result) -> dict[str, tuple[str, str]]:
    """The per-scenario lines of a regress run: name -> (label, detail)."""
    found = {}
    for line in result.stdout.splitlines()[:-1]:
        name, label, detail = line.split(maxsplit=2)
        found[name] = (label, detail)
    return found


HEAVIER = ("mass: 1000 kg", "mass: 1010 kg")  # +1%: the weight is beyond tolerance from t = 0
DESCRIBED = ("name: ", "description: the same flight, described\nname: ")  # other bytes, the same flight


def test_the_shipped_scenarios_match_their_committed_baselines(tmp_path: Path) -> None:
    # This is the regression make test runs: every shipped scenario against scenarios/baselines/NAME.mcap.
    # A change of behaviour fails here; if it is intended, regenerate the baselines with
    #   flightsim regress scenarios --baselines scenarios/baselines --update
    # and commit them.
    result = invoke("regress", SCENARIOS, "--baselines", BASELINES, "-o", tmp_path, "-j", "1")
    assert result.exit_code == 0, describe(result)
    names = sorted(path.stem for path in SCENARIOS.glob("*.yaml"))
    assert sorted(lines_by_name(result)) == names
    assert all(label == "ok" for label, _ in lines_by_name(result).values()), result.stdout
    assert result.stdout.splitlines()[-1].startswith(f"{len(names)} scenarios: {len(names)} passed")
    assert sorted(path.stem for path in BASELINES.glob("*.mcap")) == names  # no baseline without a scenario
    assert result.stderr == ""


def test_update_rewrites_only_what_changed(tmp_path: Path) -> None:
    suite, baselines, out = tmp_path / "scenarios", tmp_path / "baselines", tmp_path / "out"
    names = ("same", "heavier", "described", "deleted", "damaged")
    write_suite(suite, {name: scenario_text(name) for name in names})
    created = invoke("regress", suite, "--baselines", baselines, "-o", out, "--update", "-j", "1")
    assert created.exit_code == 0, describe(created)
    assert {name: label for name, (label, _) in lines_by_name(created).items()} == dict.fromkeys(names, "created")
    assert created.stdout.splitlines()[-1] == "5 scenarios: 5 created"
    before = {name: (baselines / f"{name}.mcap").stat() for name in names}
    old_bytes = {name: (baselines / f"{name}.mcap").read_bytes() for name in names}

    write_suite(
        suite, {"heavier": scenario_text("heavier", *HEAVIER), "described": scenario_text("described", *DESCRIBED)}
    )
    (baselines / "deleted.mcap").unlink()
    (baselines / "damaged.mcap").write_bytes(old_bytes["damaged"][:1000])
    result = invoke("regress", suite, "--baselines", baselines, "-o", out, "--update", "-j", "1")
    assert result.exit_code == 0, describe(result)
    lines = lines_by_name(result)
    assert {name: label for name, (label, _) in lines.items()} == {
        "same": "unchanged",
        "heavier": "updated",
        "described": "kept",
        "deleted": "created",
        "damaged": "replaced",
    }
    assert lines["heavier"][1].startswith(f"{baselines / 'heavier.mcap'} (it was beyond: ")
    assert "first weight_n at t = 0 s" in lines["heavier"][1]
    assert "truncated MCAP file" in lines["damaged"][1]
    assert lines["described"][1].endswith(": not rewritten")
    assert result.stdout.splitlines()[-1] == "5 scenarios: 1 created, 1 replaced, 1 updated, 1 kept, 1 unchanged"
    for name in ("same", "described"):  # not rewritten at all: the same file, untouched
        after = (baselines / f"{name}.mcap").stat()
        assert (after.st_ino, after.st_mtime_ns) == (before[name].st_ino, before[name].st_mtime_ns), name
        assert (baselines / f"{name}.mcap").read_bytes() == old_bytes[name]
    for name in ("heavier", "deleted", "damaged"):  # rewritten: now the new run's log
        assert (baselines / f"{name}.mcap").read_bytes() == (out / f"{name}.mcap").read_bytes(), name
    assert (baselines / "heavier.mcap").read_bytes() != old_bytes["heavier"]
    assert sorted(p.name for p in baselines.iterdir()) == sorted(f"{n}.mcap" for n in names)  # no temporary files

    check = invoke("regress", suite, "--baselines", baselines, "-o", out, "-j", "1")
    assert check.exit_code == 0, describe(check)
    described = lines_by_name(check)["described"]
    assert described[0] == "ok"
    assert described[1].startswith("within tolerance, closest ")
    assert described[1].endswith("(the bytes differ: metadata description, the scenario file)")
    assert check.stdout.splitlines()[-1] == "5 scenarios: 5 passed (4 identical, 1 within tolerance)"


def test_exit_codes_failures_and_errors(tmp_path: Path) -> None:
    suite, baselines, out = tmp_path / "scenarios", tmp_path / "baselines", tmp_path / "out"
    write_suite(suite, {"good": scenario_text("good"), "heavier": scenario_text("heavier")})
    assert invoke("regress", suite, "--baselines", baselines, "-o", out, "--update", "-j", "1").exit_code == 0

    write_suite(suite, {"heavier": scenario_text("heavier", *HEAVIER)})
    failed = invoke("regress", suite, "--baselines", baselines, "-o", out, "-j", "1")
    assert failed.exit_code == 1, describe(failed)
    label, detail = lines_by_name(failed)["heavier"]
    assert label == "FAIL"
    pattern = r"\d+ of \d+ fields beyond tolerance, first weight_n at t = 0 s \([\d.]+x its tolerance\); largest .+"
    assert re.fullmatch(pattern, detail), detail
    assert lines_by_name(failed)["good"] == ("ok", "identical to the baseline (the same bytes)")
    assert failed.stdout.splitlines()[-1] == "2 scenarios: 1 passed (1 identical), 1 beyond tolerance"

    write_suite(suite, {"new": scenario_text("new")})  # no baseline: bad input, as for compare
    missing = invoke("regress", suite, "--baselines", baselines, "-o", out, "-j", "1")
    assert missing.exit_code == 2, describe(missing)
    assert lines_by_name(missing)["new"] == (
        "ERROR",
        f"no baseline {baselines / 'new.mcap'} (run with --update to create it)",
    )

    (suite / "new.yaml").unlink()
    diverging = scenario_text("diverging", "speed: 50 m/s", "speed: 50 m/s\n  thrust: 1e300 N")
    write_suite(suite, {"heavier": scenario_text("heavier"), "diverging": diverging})
    (baselines / "diverging.mcap").write_bytes((baselines / "good.mcap").read_bytes())
    diverged = invoke("regress", suite, "--baselines", baselines, "-o", out, "-j", "1")
    assert diverged.exit_code == 1, describe(diverged)
    label, detail = lines_by_name(diverged)["diverging"]
    assert label == "ERROR"
    assert detail.startswith("the simulation diverged at t = ")
    assert detail.endswith("; no log written")


def diverging_text(name: str) -> str:
    """The minimal scenario named ``name`` with a thrust of 1e300 N: its simulation diverges."""
    return scenario_text(name, "speed: 50 m/s", "speed: 50 m/s\n  thrust: 1e300 N")


@pytest.mark.parametrize(
    ("count", "checked", "updated"),
    [
        (1, "1 scenario: 0 passed, 1 diverged (1 without a baseline)", "1 scenario: no baseline written, 1 diverged"),
        (2, "2 scenarios: 0 passed, 2 diverged (2 without a baseline)", "2 scenarios: no baseline written, 2 diverged"),
    ],
)
def test_the_summary_of_scenarios_that_all_diverge_is_well_formed_with_and_without_update(
    tmp_path: Path, count: int, checked: str, updated: str
) -> None:
    suite, baselines, out = tmp_path / "scenarios", tmp_path / "baselines", tmp_path / "out"
    write_suite(suite, {f"diverging{i}": diverging_text(f"diverging{i}") for i in range(count)})
    baselines.mkdir()  # none in it: a run that diverges has no log to compare or to write as one
    for options, summary, code in (((), checked, 2), (("--update",), updated, 1)):  # a missing baseline: exit 2
        report = tmp_path / "report.json"
        result = invoke("regress", suite, "--baselines", baselines, "-o", out, "-j", "1", "--json", report, *options)
        assert result.exit_code == code, describe(result)
        assert result.stdout.splitlines()[-1] == summary
        assert json.loads(report.read_text(encoding="utf-8"))["summary"] == summary


def test_a_diverged_scenario_without_a_baseline_says_both_and_exits_2(tmp_path: Path) -> None:
    # it said only "diverged", exit 1: the missing baseline (exit 2 alone) was never mentioned
    suite, baselines, out = tmp_path / "scenarios", tmp_path / "baselines", tmp_path / "out"
    write_suite(suite, {"diverging": diverging_text("diverging")})
    baselines.mkdir()
    result = invoke("regress", suite, "--baselines", baselines, "-o", out, "-j", "1")
    assert result.exit_code == 2, describe(result)
    label, detail = lines_by_name(result)["diverging"]
    assert label == "ERROR"
    assert detail.startswith("the simulation diverged at t = ")
    missing = f"; no log written; and no baseline {baselines / 'diverging.mcap'} (run with --update to create it)"
    assert detail.endswith(missing), detail
    assert result.stdout.splitlines()[-1] == "1 scenario: 0 passed, 1 diverged (1 without a baseline)"
    assert list(baselines.iterdir()) == []


def test_the_update_summary_counts_the_failures_as_a_check_does(tmp_path: Path) -> None:
    suite, baselines, out = tmp_path / "scenarios", tmp_path / "baselines", tmp_path / "out"
    write_suite(suite, {"good": scenario_text("good"), "diverging": diverging_text("diverging")})
    result = invoke("regress", suite, "--baselines", baselines, "-o", out, "-j", "1", "--update")
    assert result.exit_code == 1, describe(result)
    assert result.stdout.splitlines()[-1] == "2 scenarios: 1 created, 1 diverged"
    result = invoke("regress", suite, "--baselines", baselines, "-o", out, "-j", "1")
    assert result.exit_code == 2, describe(result)  # the diverging scenario has no baseline: bad input too
    assert result.stdout.splitlines()[-1] == "2 scenarios: 1 passed (1 identical), 1 diverged (1 without a baseline)"


@pytest.fixture(scope="module")
def weight_log(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The log regress writes of the minimal scenario named ``weight``."""
    folder = tmp_path_factory.mktemp("weight")
    suite = write_suite(folder / "scenarios", {"weight": scenario_text("weight")})
    result = invoke("regress", suite, "--baselines", folder / "baselines", "-o", folder / "out", "--update", "-j", "1")
    assert result.exit_code == 0, describe(result)
    return folder / "out" / "weight.mcap"


def _by_field(entries: list[dict]) -> dict[str, dict]:
    return {entry["field"]: entry for entry in entries}


@pytest.mark.parametrize(
    ("altitude_m", "expected"),
    [
        # one float beyond the default band at a baseline of 0 (0.01 m): it read "(1x its tolerance)"
        (float(np.nextafter(0.01, 1.0)), "first altitude_m at t = 1 s (1.0000000000000002x its tolerance)"),
        (0.0100004, "first altitude_m at t = 1 s (1.00004x its tolerance)"),
        (math.nan, "first altitude_m at t = 1 s (the candidate is NaN at t = 1 s)"),  # it read "infx"
    ],
)
def test_a_failure_line_never_reads_as_within(altitude_m: float, expected: str) -> None:
    time = [0.0, 1.0, 2.0]
    baseline = flat_trajectory(time)
    candidate = flat_trajectory(time, altitude_m=[0.0, altitude_m, 0.0])
    comparison = compare_trajectories(baseline, candidate, DEFAULT_TOLERANCES)
    (failed,) = comparison.failed_fields
    assert failed.field == "altitude_m"
    assert (abs(altitude_m) <= DOCUMENTED_LIMITS["length"].abs_tol) is False  # recomputed: beyond 0.01 m at 0
    assert failure_line(comparison) == f"1 of {len(FIELDS)} fields beyond tolerance, {expected}"


@pytest.mark.parametrize("update", [False, True], ids=["check", "update"])
@pytest.mark.parametrize("factor", [0.99, 1.01], ids=["inside", "outside"])
@pytest.mark.parametrize(
    ("options", "tolerances", "limit"),
    [
        ([], None, DOCUMENTED_LIMITS["force"]),
        (["--tolerance", "weight_n=0.5,1e-5"], None, Limit(0.5, 1e-5)),
        (["--tolerances"], "weight_n: {abs: 0.5 N, rel: 1e-5}\n", Limit(0.5, 1e-5)),
    ],
    ids=["default", "option", "file"],
)
def test_the_comparisons_apply_the_bands_and_the_options(
    weight_log: Path,
    options: list[str | Path],
    tolerances: str | None,
    limit: Limit,
    factor: float,
    update: bool,
    tmp_path: Path,
) -> None:
    # The baseline is the scenario's own log with a lighter weight (m g at every sample), so that the new run's
    # weight is factor x the band above it: regress judges it as compare does, with the same options, and
    # --update rewrites the baseline exactly when it is beyond the band.
    flight = read_log(weight_log).trajectory
    weight = float(flight["weight_n"][0])
    assert (flight["weight_n"] == weight).all()
    lighter = (weight - factor * limit.abs_tol) / (1.0 + factor * limit.rel_tol)  # weight - lighter = factor x band
    baseline = tmp_path / "baselines" / "weight.mcap"
    columns = {**flight.columns, "weight_n": np.full_like(flight["weight_n"], lighter)}
    write_trajectory_log(baseline, replace(flight, columns=columns))
    old_bytes = baseline.read_bytes()
    if tolerances is not None:
        options = [*options, tmp_path / "tolerances.yaml"]
        (tmp_path / "tolerances.yaml").write_text(tolerances, encoding="utf-8")
    suite = write_suite(tmp_path / "scenarios", {"weight": scenario_text("weight")})
    report, out = tmp_path / "regress.json", tmp_path / "out"
    updating = ["--update"] if update else []
    result = invoke(
        "regress", suite, "--baselines", baseline.parent, "-o", out, "-j", "1", "--json", report, *options, *updating
    )
    scenario = json.loads(report.read_text(encoding="utf-8"))["scenarios"][0]
    comparison = scenario["comparison"]
    entry = _by_field(comparison["fields"])["weight_n"]
    assert entry["max_abs_difference"] == pytest.approx(weight - lighter, rel=1e-9)
    passed = check_field_verdict(entry, [lighter], limit)
    assert passed is (factor < 1.0)
    assert check_final_verdict(_by_field(comparison["final"])["weight_n"], limit) is passed
    for other in comparison["fields"]:  # the rest of the baseline is the log as it was read back
        if other["field"] != "weight_n":
            assert (other["max_abs_difference"], other["passed"]) == (0.0, True), other["field"]
    assert comparison["passed"] is passed
    assert scenario["status"] == ("within" if passed else "beyond")
    label, _ = lines_by_name(result)["weight"]
    if update:  # a baseline within tolerance is kept, one beyond it replaced by the new log; exit 0 either way
        action = "kept" if passed else "updated"
        assert (result.exit_code, label, scenario["action"]) == (0, action, action), describe(result)
        assert baseline.read_bytes() == (old_bytes if passed else (out / "weight.mcap").read_bytes())
    else:
        assert (result.exit_code, label) == ((0, "ok") if passed else (1, "FAIL")), describe(result)
        assert baseline.read_bytes() == old_bytes


def test_a_parallel_run_equals_a_serial_one(tmp_path: Path) -> None:
    suite, baselines = tmp_path / "scenarios", tmp_path / "baselines"
    names = ("alpha", "bravo", "charlie", "delta", "echo")
    write_suite(suite, {name: scenario_text(name) for name in names})
    assert (
        invoke("regress", suite, "--baselines", baselines, "-o", tmp_path / "o", "--update", "-j", "1").exit_code == 0
    )
    write_suite(suite, {"bravo": scenario_text("bravo", *HEAVIER), "delta": scenario_text("delta", *DESCRIBED)})
    (baselines / "echo.mcap").unlink()
    serial = invoke("regress", suite, "--baselines", baselines, "-o", tmp_path / "serial", "-j", "1")
    parallel = invoke("regress", suite, "--baselines", baselines, "-o", tmp_path / "parallel", "-j", "3")
    assert serial.exit_code == parallel.exit_code == 2, describe(parallel)
    assert parallel.stdout == serial.stdout
    assert parallel.stderr == serial.stderr
    assert [label for label, _ in lines_by_name(serial).values()] == ["ok", "FAIL", "ok", "ok", "ERROR"]
    for name in names:  # a log written by a worker process is the same bytes as one written in this process
        assert (tmp_path / "parallel" / f"{name}.mcap").read_bytes() == (
            tmp_path / "serial" / f"{name}.mcap"
        ).read_bytes()


def test_logs_are_the_same_bytes_wherever_the_scenario_is_and_whoever_runs_it(tmp_path: Path) -> None:
    # The determinism the regression relies on: the log depends on the scenario's text and file name, the
    # platform and the versions (recorded in its metadata), not on the folder, the process or the clock.
    text = scenario_text("where")
    first = write_suite(tmp_path / "one" / "deep" / "folder", {"where": text})
    second = write_suite(tmp_path / "two", {"where": text})
    for folder, out in ((first, tmp_path / "out1"), (second, tmp_path / "out2")):
        result = invoke("regress", folder, "--baselines", tmp_path / "b" / folder.name, "-o", out, "--update")
        assert result.exit_code == 0, describe(result)
    data = (tmp_path / "out1" / "where.mcap").read_bytes()
    assert data == (tmp_path / "out2" / "where.mcap").read_bytes()
    assert str(tmp_path).encode() not in data
    metadata = read_log(tmp_path / "out1" / "where.mcap").metadata["flightsim"]
    for key in ("flightsim_version", "python_version", "numpy_version", "foxglove_sdk_version"):
        assert metadata[key], key


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs Linux's /dev/full")
def test_a_report_not_written_says_that_the_json_was(tmp_path: Path) -> None:
    # the JSON was written before the JUnit report failed, and the line said only "cannot write /dev/full: ..."
    suite, baselines, out = (
        write_suite(tmp_path / "scenarios", {"one": scenario_text("one")}),
        tmp_path / "b",
        tmp_path / "o",
    )
    assert invoke("regress", suite, "--baselines", baselines, "-o", out, "--update", "-j", "1").exit_code == 0
    report = tmp_path / "regress.json"
    result = invoke(
        "regress", suite, "--baselines", baselines, "-o", out, "-j", "1", "--json", report, "--junit", "/dev/full"
    )
    assert result.exit_code == 1, describe(result)
    assert result.stderr == (
        f"error: cannot write /dev/full: No space left on device; {report} is this run's; /dev/full was not written "
        "(an earlier file, if any, is kept)\n"
    )
    assert json.loads(report.read_text(encoding="utf-8"))["passed"] is True


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs Linux's /dev/full")
def test_no_report_written_after_the_baselines_does_not_say_that_no_output_was_replaced(tmp_path: Path) -> None:
    # it said "no output was replaced (an earlier file, if any, is kept)" as it had just created the baseline
    suite = write_suite(tmp_path / "scenarios", {"one": scenario_text("one")})
    baselines, out = tmp_path / "b", tmp_path / "o"
    junit = tmp_path / "regress.xml"
    junit.write_text("an earlier report\n", encoding="utf-8")
    result = invoke(
        "regress", suite, "--baselines", baselines, "-o", out, "--update", "-j", "1", "--json", "/dev/full",
        "--junit", junit,
    )  # fmt: skip
    assert result.exit_code == 1, describe(result)
    assert result.stderr == (
        f"error: cannot write /dev/full: No space left on device; /dev/full and {junit} were not written (an earlier "
        "file, if any, is kept)\n"
    )
    assert (baselines / "one.mcap").is_file()
    assert junit.read_text(encoding="utf-8") == "an earlier report\n"


def test_junit_and_json_reports(tmp_path: Path) -> None:
    suite, baselines, out = tmp_path / "scenarios", tmp_path / "baselines", tmp_path / "out"
    write_suite(
        suite, {"good": scenario_text("good"), "heavier": scenario_text("heavier"), "new": scenario_text("new")}
    )
    assert invoke("regress", suite, "--baselines", baselines, "-o", out, "--update", "-j", "1").exit_code == 0
    write_suite(suite, {"heavier": scenario_text("heavier", *HEAVIER)})
    (baselines / "new.mcap").unlink()
    junit, report = tmp_path / "regress.xml", tmp_path / "regress.json"
    result = invoke(
        "regress", suite, "--baselines", baselines, "-o", out, "-j", "1", "--junit", junit, "--json", report
    )
    assert result.exit_code == 2, describe(result)

    root = ET.parse(junit).getroot()
    suites = {suite.get("name"): suite for suite in root.findall("testsuite")}
    assert list(suites) == ["good", "heavier", "new"]  # a testsuite per scenario, in file-name order
    good = suites["good"].findall("testcase")  # the same bytes: nothing compared, one testcase
    assert [(c.get("name"), c.find("failure"), c.find("error")) for c in good] == [("identical", None, None)]
    heavier = suites["heavier"].findall("testcase")  # a testcase per compared figure, as flightsim compare's
    assert len(heavier) == len(FIELDS) + 2 + len(FIELDS)
    weight = next(c for c in heavier if c.get("name") == "weight_n").find("failure")
    assert weight is not None
    assert "weight_n: max |Δ| 98.07 N" in (weight.get("message") or "")
    assert "(tolerance 0.1 N + 1e-06·|baseline|)" in (weight.get("message") or "")
    failures = sum(c.find("failure") is not None for c in heavier)
    assert suites["heavier"].get("failures") == str(failures)
    [new] = suites["new"].findall("testcase")
    error = new.find("error")
    assert error is not None
    assert error.get("type") == "no_baseline"
    assert f"no baseline {baselines / 'new.mcap'}" in (error.get("message") or "")
    totals = (root.get("tests"), root.get("failures"), root.get("errors"))
    assert totals == (str(1 + len(heavier) + 1), str(failures), "1")

    data = json.loads(report.read_text(encoding="utf-8"))
    assert data["passed"] is False
    assert [(s["name"], s["status"]) for s in data["scenarios"]] == [
        ("good", "identical"),
        ("heavier", "beyond"),
        ("new", "no_baseline"),
    ]
    heavier = data["scenarios"][1]["comparison"]
    # 1% heavier: 98 N more weight at every sample, beyond 0.1 N + 1e-6 x 9807 N, and the first field beyond
    weight = _by_field(heavier["final"])["weight_n"]
    assert check_field_verdict(heavier["fields"][0], [weight["baseline"]], DOCUMENTED_LIMITS["force"]) is False
    assert heavier["fields"][0]["field"] == "weight_n"
    assert check_final_verdict(weight, DOCUMENTED_LIMITS["force"]) is False
    assert heavier["passed"] is False


def test_a_baseline_without_a_scenario_is_noted(tmp_path: Path) -> None:
    suite, baselines, out = tmp_path / "scenarios", tmp_path / "baselines", tmp_path / "out"
    write_suite(suite, {"kept": scenario_text("kept"), "removed": scenario_text("removed")})
    assert invoke("regress", suite, "--baselines", baselines, "-o", out, "--update", "-j", "1").exit_code == 0
    (suite / "removed.yaml").unlink()
    result = invoke("regress", suite, "--baselines", baselines, "-o", out, "-j", "1")
    assert result.exit_code == 0, describe(result)
    assert result.stderr == "note: baselines of no scenario (removed or renamed?): removed.mcap\n"


def test_bad_scenario_stops_everything_before_running(tmp_path: Path) -> None:
    suite = write_suite(
        tmp_path / "scenarios",
        {"good": scenario_text("good"), "bad": scenario_text("bad", "mass: 1000 kg", "mass: -1 kg")},
    )
    out = tmp_path / "out"
    result = invoke("regress", suite, "--baselines", tmp_path / "baselines", "-o", out, "--update")
    assert result.exit_code == 2, describe(result)
    assert result.stderr.splitlines() == [
        f"{suite / 'bad.yaml'}:5: aircraft.mass: must be greater than 0 kg, got '-1 kg'"
    ]
    assert result.stdout == ""
    assert not out.exists()
    assert not (tmp_path / "baselines").exists()


def test_every_group_of_scenarios_of_one_name_is_reported_once_in_file_order(tmp_path: Path) -> None:
    # only the first clash was reported (c.yaml against a.yaml): the others came one by one, a run at a time
    names = {"a": "x", "b": "y", "c": "x", "d": "y", "e": "X", "f": "z", "g": "w", "h": "w", "i": "w"}
    suite = write_suite(tmp_path / "scenarios", {file: scenario_text(name) for file, name in names.items()})
    out, baselines = tmp_path / "out", tmp_path / "baselines"
    result = invoke("regress", suite, "--baselines", baselines, "-o", out, "--update")
    assert result.exit_code == 2, describe(result)
    overwrite = "their outputs would overwrite each other (give {} a different 'name')"  # "one" of three was wrong
    assert result.stderr.splitlines() == [
        f"error: {suite / 'a.yaml'}, {suite / 'c.yaml'}, {suite / 'e.yaml'}: their names 'x', 'x', 'X' are one name "
        f"but for case: {overwrite.format('all but one')}",
        f"error: {suite / 'd.yaml'}: name 'y' is also the name of {suite / 'b.yaml'}: {overwrite.format('one')}",
        f"error: {suite / 'g.yaml'}, {suite / 'h.yaml'}, {suite / 'i.yaml'}: name 'w' is the name of each of these 3: "
        f"{overwrite.format('all but one')}",
    ]
    assert result.stdout == ""
    assert not out.exists()
    assert not baselines.exists()


@pytest.mark.parametrize(
    ("setup", "message"),
    [
        ("no-folder", "error: {suite}: no such folder of scenarios"),
        ("empty-folder", "error: {suite}: no scenario files (*.yaml) in it"),
        ("no-baselines", "error: {baselines}: no such folder of baselines (create them with --update)"),
        ("same-names", "error: {suite}/two.yaml: name 'one' is also the name of {suite}/one.yaml: their outputs"),
        ("output-is-baselines", "error: --output-dir {baselines} is the baselines folder: the new logs would"),
        ("bad-tolerance", "error: --tolerance 'speed=1': unknown field 'speed'; did you mean 'speed_mps'?"),
    ],
)
def test_bad_invocations_exit_2(tmp_path: Path, setup: str, message: str) -> None:
    suite, baselines = tmp_path / "scenarios", tmp_path / "baselines"
    options: list[str | Path] = ["-o", tmp_path / "out"]
    if setup != "no-folder":
        suite.mkdir()
    if setup not in ("no-folder", "empty-folder"):
        write_suite(suite, {"one": scenario_text("one")})
    if setup != "no-baselines":
        baselines.mkdir()
    if setup == "same-names":
        (suite / "two.yaml").write_text(scenario_text("one"), encoding="utf-8")
    if setup == "output-is-baselines":
        options = ["-o", baselines]
    if setup == "bad-tolerance":
        options += ["--tolerance", "speed=1"]
    result = invoke("regress", suite, "--baselines", baselines, *options)
    assert result.exit_code == 2, describe(result)
    assert result.stderr.startswith(message.format(suite=suite, baselines=baselines)), result.stderr
    assert result.stdout == ""


def test_jobs_must_be_positive(tmp_path: Path) -> None:
    result = invoke("regress", tmp_path, "--baselines", tmp_path, "-j", "0")
    assert result.exit_code == 2, describe(result)
    assert "Invalid value for '-j' / '--jobs': 0 is not in the range x>=1\n" in result.stderr


def test_help_names_the_rule_and_the_update_policy() -> None:
    result = invoke("regress", "-h")
    assert result.exit_code == 0, describe(result)
    assert "|candidate - baseline| <= abs + rel *" in result.stdout
    assert "a baseline within tolerance is kept" in " ".join(result.stdout.split())


def _cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _workers(pid: int) -> list[int]:
    """The pool's worker processes among the children of ``pid`` (not multiprocessing's resource tracker)."""
    children = [int(p) for p in Path(f"/proc/{pid}/task/{pid}/children").read_text().split()]
    return [c for c in children if b"spawn_main" in Path(f"/proc/{c}/cmdline").read_bytes()]


def _gone(pid: int) -> bool:
    status = Path(f"/proc/{pid}/status")
    return not status.exists() or "zombie" in status.read_text()


def start_regress_update(suite: Path, baselines: Path, out: Path, *options: str) -> subprocess.Popen[str]:
    """``flightsim regress SUITE --baselines DIR --update -j 2`` started in its own process group, as a shell would."""
    command = [sys.executable, "-m", "flightsim_cli", "regress", str(suite), "--baselines", str(baselines)]
    return subprocess.Popen(
        [*command, "--update", "-j", "2", "-o", str(out), *options],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )


# Flights that must still fly when the test interrupts them: 2500 hours (900 million steps, over a minute on an
# idle machine), so that one worker's start delayed by a busy machine cannot let the other's flight end first (a
# run of 250-hour flights, 7 s each, under load on Python 3.12 once said "after 1 of 2 scenarios"). The test
# interrupts them as soon as they fly, whatever their length; the steps' limit is raised for them.
LONG_HOURS = 2500
LONG_OPTIONS = ("--max-steps", "1e10")


def long_flight(hours: int) -> str:
    """MINIMAL_SCENARIO in level flight (L = W, T = D) for ``hours``, logged every 100 s (36 samples an hour)."""
    level = "speed: 50.0169614088 m/s\n  thrust: 980.665 N"
    text = MINIMAL_SCENARIO.replace("duration: 10 s", f"duration: {hours} h").replace("speed: 50 m/s", level)
    return text + "outputs: {log_rate: 0.01 Hz}\n"


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/task").exists(), reason="needs Linux /proc to find the worker processes")
@pytest.mark.parametrize("whom", ["the main process", "the process group"])
def test_ctrl_c_stops_the_workers_and_leaves_the_baselines_whole(tmp_path: Path, whom: str) -> None:
    # Two long flights (LONG_HOURS) in two workers: interrupted while both are flying. Ctrl-C at a terminal
    # reaches every process of the group; a kill of the main process alone must stop the workers too, not leave
    # them flying for hours.
    long_text = long_flight(hours=LONG_HOURS)
    suite = write_suite(tmp_path / "scenarios", {n: long_text.replace("name: minimal", f"name: {n}") for n in "ab"})
    baselines = tmp_path / "baselines"
    process = start_regress_update(suite, baselines, tmp_path / "out", *LONG_OPTIONS)
    for _ in range(1200):  # up to a minute of polling, until both workers have started and are flying
        workers = _workers(process.pid)
        if len(workers) == 2 and all(_cpu_seconds(w) > 1.0 for w in workers):
            break
        time.sleep(0.05)
    if whom == "the main process":
        process.send_signal(signal.SIGINT)
    else:
        os.killpg(process.pid, signal.SIGINT)
    stdout, stderr = process.communicate(timeout=60)
    assert process.returncode == 130, stdout + stderr
    assert stderr == "error: interrupted after 0 of 2 scenarios; every baseline is whole\n"
    assert stdout == ""
    assert not baselines.exists() or list(baselines.iterdir()) == []
    assert len(workers) == 2
    assert all(_gone(pid) for pid in workers)


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/task").exists(), reason="needs Linux /proc to find the worker processes")
def test_ctrl_c_with_one_worker_idle_stops_the_other_and_ends(tmp_path: Path) -> None:
    # Scenario a (10 s) is done and its worker idle while b (LONG_HOURS) still flies: Ctrl-C of the main process
    # then once hung for good (the idle worker ended holding the pool's task queue, which b's worker needed).
    short = MINIMAL_SCENARIO.replace("name: minimal", "name: a")
    long_text = long_flight(hours=LONG_HOURS).replace("minimal", "b")
    suite = write_suite(tmp_path / "scenarios", {"a": short, "b": long_text})
    baselines = tmp_path / "baselines"
    process = start_regress_update(suite, baselines, tmp_path / "out", *LONG_OPTIONS)
    for _ in range(1200):  # up to a minute of polling, until a's baseline is written and b flies
        workers = _workers(process.pid)
        if (baselines / "a.mcap").exists() and len(workers) == 2 and max(map(_cpu_seconds, workers)) > 2.0:
            break
        time.sleep(0.05)
    process.send_signal(signal.SIGINT)
    stdout, stderr = process.communicate(timeout=60)
    assert process.returncode == 130, stdout + stderr
    assert stderr == "error: interrupted after 1 of 2 scenarios; every baseline is whole\n"
    assert sorted(p.name for p in baselines.iterdir()) == ["a.mcap"]
    assert all(_gone(pid) for pid in workers)


def test_logs_within_tolerance_say_which_values_differ_and_by_how_much() -> None:
    from flightsim_cli.regress import bytes_differ_because

    base = read_log(SCENARIOS / "baselines" / "climb.mcap")
    assert bytes_differ_because(base, base) == "only the file's encoding (the same metadata, scenario and values)"
    columns = {name: values.copy() for name, values in base.trajectory.columns.items()}
    columns["altitude_m"][7] += 2e-9
    columns["drag_n"][3] -= 5e-7
    candidate = replace(base, trajectory=replace(base.trajectory, columns=columns))
    assert bytes_differ_because(base, candidate) == (
        "values within tolerance (altitude_m by up to 2e-09, drag_n by up to 5e-07)"
    )
    for name in ("lift_n", "thrust_n", "weight_n"):
        columns[name] = columns[name] + 1e-6
    assert bytes_differ_because(base, candidate) == (  # in the log's column order
        "values within tolerance (altitude_m by up to 2e-09, thrust_n by up to 1e-06, lift_n by up to 1e-06, "
        "and 2 more columns)"
    )


def test_a_scenario_name_that_is_no_file_is_refused_not_silently_skipped(tmp_path: Path) -> None:
    folder = tmp_path / "scenarios"
    folder.mkdir()
    (folder / "level.yaml").write_text((SCENARIOS / "level.yaml").read_text(encoding="utf-8"), encoding="utf-8")
    (folder / "dir.yaml").mkdir()
    (folder / "dangling.yaml").symlink_to(tmp_path / "nowhere.yaml")
    result = invoke("regress", folder, "--baselines", SCENARIOS / "baselines", "-o", tmp_path / "out")
    assert result.exit_code == 2, describe(result)
    assert result.stderr.splitlines() == [
        f"{folder / 'dangling.yaml'}: no such file",
        f"{folder / 'dir.yaml'}: is a directory, not a file",
    ]
    assert not (tmp_path / "out").exists()


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="this platform has no mkfifo")
def test_a_fifo_in_the_scenario_folder_is_refused_without_being_read(tmp_path: Path) -> None:
    """Read, a FIFO would wait for a writer; passed over, a CI run would never test what it was meant to hold."""
    folder = tmp_path / "scenarios"
    folder.mkdir()
    (folder / "level.yaml").write_text((SCENARIOS / "level.yaml").read_text(encoding="utf-8"), encoding="utf-8")
    os.mkfifo(folder / "fifo.yaml")
    result = invoke("regress", folder, "--baselines", SCENARIOS / "baselines", "-o", tmp_path / "out")
    assert result.exit_code == 2, describe(result)
    assert result.stderr.splitlines() == [
        f"{folder / 'fifo.yaml'}: is a FIFO, not a scenario file: regress reads the regular files of its folder"
    ]
    assert not (tmp_path / "out").exists()


def test_a_device_in_the_scenario_folder_is_named_for_what_it_is(tmp_path: Path) -> None:
    link = tmp_path / "null.yaml"
    link.symlink_to(os.devnull)
    assert special_file_problem(link) == (
        f"{link}: is a character device, not a scenario file: regress reads the regular files of its folder"
    )
    for ordinary in (SCENARIOS / "level.yaml", SCENARIOS, tmp_path / "missing.yaml"):
        assert special_file_problem(ordinary) is None


def test_a_stopped_regression_keeps_no_partial_log_and_the_earlier_logs_whole(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A SIGTERM while b flew left out/b.partial.mcap, which the stop line did not name: regress compares whole runs.

    Serial (-j 1), the real handler raises where the flight is; README: the run is stopped, "every baseline is whole".
    """
    from flightsim_cli import runner

    suite = write_suite(tmp_path / "scenarios", {name: scenario_text(name) for name in "ab"})
    baselines, out = tmp_path / "baselines", tmp_path / "out"
    done = invoke("regress", suite, "--baselines", baselines, "--update", "-j", "1", "-o", out)
    assert done.exit_code == 0, describe(done)
    earlier = {path.name: path.read_bytes() for path in (*out.iterdir(), *baselines.iterdir())}
    flown = runner.simulate_scenario

    def b_terminated(scenario: Any, progress: Any = None) -> Any:
        if scenario.name != "b":
            return flown(scenario, progress)
        return flown(scenario, lambda _time_s: os.kill(os.getpid(), signal.SIGTERM))  # within the loop, as a kill

    monkeypatch.setattr(runner, "simulate_scenario", b_terminated)
    stopped = invoke("regress", suite, "--baselines", baselines, "-j", "1", "-o", out)
    assert stopped.exit_code == 143, describe(stopped)
    assert stopped.stderr == "error: terminated (SIGTERM) after 1 of 2 scenarios; every baseline is whole\n"
    assert stopped.stdout.startswith("a  ok")
    assert sorted(path.name for path in out.iterdir()) == ["a.mcap", "b.mcap"]
    assert {path.name: path.read_bytes() for path in (*out.iterdir(), *baselines.iterdir())} == earlier


def test_a_task_that_ends_after_its_worker_was_interrupted_is_stopped(monkeypatch: pytest.MonkeyPatch) -> None:
    """An interrupt swallowed on its way (numba's compile) or turned into another failure: not an outcome."""

    def interrupted_meanwhile(task: object) -> str:
        regress._interrupted = True  # what the worker's handler notes, its KeyboardInterrupt then lost
        return f"an outcome of {task}"

    monkeypatch.setattr(regress, "run_task", interrupted_meanwhile)
    monkeypatch.setattr(regress, "_interrupted", False)
    with pytest.raises(KeyboardInterrupt):
        regress._run_in_worker("a task")  # type: ignore[arg-type]
    monkeypatch.setattr(regress, "run_task", lambda task: f"an outcome of {task}")
    monkeypatch.setattr(regress, "_interrupted", False)
    assert regress._run_in_worker("a task") == "an outcome of a task"  # type: ignore[arg-type]
