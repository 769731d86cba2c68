"""CI reports (issue 12, item 5): JUnit XML of compare and regress, JSON formats and their schemas, bad input.

Each report is read back: the JUnit files are validated against Jenkins' JUnit XSD (tests/data) and their
testcases counted against the figures the command's JSON output reports; each JSON output is validated against
the schema ``flightsim schema --output NAME`` prints, which lists every field and allows no other. validate's
reports are checked in tests/test_validation.py, on the suite that module flies once.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import jsonschema
import pytest

from flightsim_cli.output_schemas import FORMATS, SCHEMA_NAMES
from flightsim_cli.scenario_schema import scenario_json_schema
from flightsim_cli.tolerances import FIELDS
from tests.conftest import MINIMAL_SCENARIO, SCENARIOS, describe, invoke
from tests.reports import junit_root, printed_schema, valid_output, without_times

LATER_PITCH = ("- at: 10 s\n      pitch_rate", "- at: 10.5 s\n      pitch_rate")  # climb.yaml pitches up later


def scenario(folder: Path, name: str, text: str) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{name}.yaml"
    path.write_text(text, encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def logs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """climb.yaml's log, and the log of the same flight pitching up half a second later (both by flightsim run)."""
    folder = tmp_path_factory.mktemp("logs")
    text = (SCENARIOS / "climb.yaml").read_text(encoding="utf-8")
    assert text.count(LATER_PITCH[0]) == 1
    later = scenario(folder / "later", "later", text.replace(*LATER_PITCH).replace("name: climb", "name: later"))
    result = invoke("run", SCENARIOS / "climb.yaml", later, "-o", folder, "--no-plot", "-q")
    assert result.exit_code == 0, describe(result)
    return {"climb": folder / "climb.mcap", "later": folder / "later.mcap"}


def figure_counts(comparison: dict[str, Any]) -> tuple[int, int]:
    """(figures compared, figures beyond tolerance) of a comparison's JSON: fields, span, events, final values."""
    fields, final = comparison["fields"], comparison["final"]
    checked = [f["passed"] for f in fields] + [comparison["span"]["passed"], comparison["events"]["passed"]]
    checked += [f["passed"] for f in final]
    return len(checked), checked.count(False)


# --- compare ---


def test_compare_writes_a_testcase_per_figure_the_json_reports(logs: dict[str, Path], tmp_path: Path) -> None:
    junit, json_path = tmp_path / "c.xml", tmp_path / "c.json"
    result = invoke("compare", logs["climb"], logs["later"], "--junit", junit, "--json", json_path)
    assert result.exit_code == 1, describe(result)
    data = valid_output(json_path, "compare")
    assert data["format"] == FORMATS["compare"] == 1
    root = junit_root(junit)
    [suite] = root.findall("testsuite")
    cases = suite.findall("testcase")
    compared, beyond = figure_counts(data)
    assert compared == len(FIELDS) + 2 + len(FIELDS)
    assert (len(cases), sum(c.find("failure") is not None for c in cases)) == (compared, beyond)
    assert (suite.get("tests"), suite.get("failures"), suite.get("errors")) == (str(compared), str(beyond), "0")
    assert (root.get("tests"), root.get("failures"), root.get("errors")) == (str(compared), str(beyond), "0")
    # each failure names its figure, its value and its limit, as the JSON has them
    by_name = {c.get("name"): c for c in cases}
    for field in data["fields"]:
        failure = by_name[field["field"]].find("failure")
        assert (failure is None) == field["passed"], field["field"]
        if failure is not None:
            message = failure.get("message") or ""
            assert message.startswith(f"{field['field']}: max |Δ| {field['max_abs_difference']:.4g} {field['unit']}")
            assert f"(tolerance {field['abs_tolerance']:g} {field['unit']}" in message or field["unit"] == "1"
    for final in data["final"]:
        failure = by_name[f"final_state.{final['field']}"].find("failure")
        assert (failure is None) == final["passed"], final["field"]
        if failure is not None:
            assert f"baseline {final['baseline']:.6g}, candidate {final['candidate']:.6g}" in (failure.text or "")
    # time: where compare measured it (reading and comparing the logs), on the testsuite only
    assert float(suite.get("time") or "nan") > 0
    assert all(case.get("time") is None for case in cases)


def test_two_compare_reports_differ_only_in_their_times(logs: dict[str, Path], tmp_path: Path) -> None:
    first, second = tmp_path / "1.xml", tmp_path / "2.xml"
    for report in (first, second):
        assert invoke("compare", logs["climb"], logs["later"], "--junit", report).exit_code == 1
    assert without_times(first) == without_times(second)


def test_a_comparison_within_tolerance_is_all_passed_testcases(logs: dict[str, Path], tmp_path: Path) -> None:
    junit = tmp_path / "same.xml"
    result = invoke("compare", logs["climb"], logs["climb"], "--junit", junit)
    assert result.exit_code == 0, describe(result)
    [suite] = junit_root(junit).findall("testsuite")
    cases = suite.findall("testcase")
    assert len(cases) == 2 * len(FIELDS) + 2
    assert all(c.find("failure") is None and c.find("error") is None for c in cases)
    assert "max |Δ| 0 m" in (next(c for c in cases if c.get("name") == "altitude_m").findtext("system-out") or "")


# --- regress ---


def test_regress_writes_a_testsuite_per_scenario_and_its_json_validates(tmp_path: Path) -> None:
    folder, baselines, out = tmp_path / "scenarios", tmp_path / "baselines", tmp_path / "out"
    for name in ("good", "heavier", "new"):
        scenario(folder, name, MINIMAL_SCENARIO.replace("name: minimal", f"name: {name}"))
    update_junit, update_json = tmp_path / "update.xml", tmp_path / "update.json"
    made = invoke("regress", folder, "--baselines", baselines, "-o", out, "-j", "1", "--update", "--junit",
                  update_junit, "--json", update_json)  # fmt: skip
    assert made.exit_code == 0, describe(made)
    written = junit_root(update_junit)
    assert [s.get("name") for s in written.findall("testsuite")] == ["good", "heavier", "new"]
    assert [c.get("name") for c in written.iter("testcase")] == ["baseline"] * 3
    assert [c.findtext("system-out") for c in written.iter("testcase")] == [
        f"created: no baseline {baselines / name}.mcap" for name in ("good", "heavier", "new")
    ]
    assert valid_output(update_json, "regress")["format"] == FORMATS["regress"] == 1

    scenario(
        folder, "heavier", MINIMAL_SCENARIO.replace("name: minimal", "name: heavier").replace("1000 kg", "1010 kg")
    )
    (baselines / "new.mcap").unlink()
    junit, json_path = tmp_path / "r.xml", tmp_path / "r.json"
    result = invoke("regress", folder, "--baselines", baselines, "-o", out, "-j", "1", "--junit", junit,
                    "--json", json_path)  # fmt: skip
    assert result.exit_code == 2, describe(result)  # a missing baseline is bad input, as for compare
    data = valid_output(json_path, "regress")
    root = junit_root(junit)
    suites = {s.get("name"): s for s in root.findall("testsuite")}
    assert list(suites) == [s["name"] for s in data["scenarios"]]
    for entry in data["scenarios"]:
        suite = suites[entry["name"]]
        cases = suite.findall("testcase")
        if entry["comparison"] is not None:
            compared, beyond = figure_counts(entry["comparison"])
            assert (len(cases), suite.get("failures")) == (compared, str(beyond)), entry["name"]
        assert float(suite.get("time") or "nan") > 0  # the scenario's run and comparison
        assert {p.get("name"): p.get("value") for p in suite.iter("property")}["status"] == entry["status"]
    assert data["scenarios"][1]["status"] == "beyond"
    assert [c.get("name") for c in suites["good"].iter("testcase")] == ["identical"]
    assert [c.get("name") for c in suites["new"].iter("testcase")] == ["baseline"]
    [error] = suites["new"].iter("error")
    assert (error.get("type"), error.get("message")) == ("no_baseline", f"no baseline {baselines / 'new.mcap'}")
    assert root.get("errors") == "1"


def test_a_diverged_run_is_an_error_testcase_run(tmp_path: Path) -> None:
    folder, baselines = tmp_path / "scenarios", tmp_path / "baselines"
    text = MINIMAL_SCENARIO.replace("name: minimal", "name: diverging")
    scenario(folder, "diverging", text.replace("speed: 50 m/s", "speed: 50 m/s\n  thrust: 1e300 N"))
    baselines.mkdir()
    (baselines / "diverging.mcap").write_bytes((SCENARIOS / "baselines" / "level.mcap").read_bytes())
    junit = tmp_path / "r.xml"
    result = invoke("regress", folder, "--baselines", baselines, "-o", tmp_path / "out", "-j", "1", "--junit", junit)
    assert result.exit_code == 1, describe(result)
    [case] = junit_root(junit).iter("testcase")
    [error] = case.findall("error")
    assert (case.get("name"), error.get("type")) == ("run", "diverged")
    assert (error.get("message") or "").startswith("the simulation diverged at t = ")


# --- run ---


def test_the_run_summary_json_carries_its_format_and_validates(tmp_path: Path) -> None:
    summary = tmp_path / "s.json"
    minimal = scenario(tmp_path, "minimal", MINIMAL_SCENARIO)
    result = invoke("run", minimal, SCENARIOS / "level.yaml", "-o", tmp_path, "--no-plot", "--no-log", "-q",
                    "--summary-json", summary)  # fmt: skip
    assert result.exit_code == 0, describe(result)
    data = valid_output(summary, "run-summary")
    assert data["format"] == FORMATS["run-summary"] == 1
    assert [run["scenario"] for run in data["runs"]] == ["minimal", "level"]


# --- bad input still writes a JUnit report ---


def error_case(path: Path, command: str) -> tuple[str, str]:
    """The one error testcase of a bad-input report: its message and text."""
    root = junit_root(path)
    assert (root.get("tests"), root.get("failures"), root.get("errors")) == ("1", "0", "1")
    [suite] = root.findall("testsuite")
    assert suite.get("name") == f"flightsim {command}"
    assert suite.get("time") is not None
    [case] = suite.findall("testcase")
    [error] = case.findall("error")
    assert (case.get("name"), case.get("classname"), error.get("type")) == ("input", command, "bad_input")
    return error.get("message") or "", error.text or ""


def test_compare_of_a_missing_log_writes_an_error_testcase(logs: dict[str, Path], tmp_path: Path) -> None:
    junit = tmp_path / "report.xml"
    junit.write_text("<?xml version='1.0'?>\n<testsuites name='an earlier report'/>\n", encoding="utf-8")
    result = invoke("compare", logs["climb"], tmp_path / "none.mcap", "--junit", junit, "--json", tmp_path / "c.json")
    assert result.exit_code == 2, describe(result)
    line = result.stderr.strip()
    assert line == f"error: {tmp_path / 'none.mcap'}: no such file"
    message, text = error_case(junit, "compare")
    assert message == text == line.removeprefix("error: ")
    assert not (tmp_path / "c.json").exists()  # only the JUnit report is written on bad input
    assert not list(tmp_path.glob(".*.partial"))  # written atomically: no temporary left


def test_regress_of_malformed_scenarios_writes_one_error_testcase_with_every_problem(tmp_path: Path) -> None:
    folder = tmp_path / "scenarios"
    scenario(folder, "a", MINIMAL_SCENARIO.replace("duration: 10 s", "durration: 10 s"))
    scenario(folder, "b", MINIMAL_SCENARIO.replace("speed: 50 m/s", "speed: 50 kg"))
    junit = tmp_path / "r.xml"
    result = invoke("regress", folder, "--baselines", tmp_path / "baselines", "--junit", junit)
    assert result.exit_code == 2, describe(result)
    problems = result.stderr.strip().splitlines()
    assert len(problems) == 3  # a: duration missing, durration unknown; b: a mass for a speed
    message, text = error_case(junit, "regress")
    assert message == f"{problems[0]} (and 2 more problems)"
    assert text.splitlines() == problems


def test_validate_of_a_malformed_case_file_writes_an_error_testcase(tmp_path: Path) -> None:
    case = tmp_path / "bad.yaml"
    case.write_text("description: no aircraft\nmanoeuvre: {kind: loop}\n", encoding="utf-8")
    junit = tmp_path / "v.xml"
    result = invoke("validate", case, "--junit", junit)
    assert result.exit_code == 2, describe(result)
    problems = result.stderr.strip().splitlines()
    assert problems
    assert all(line.startswith(f"{case}:") for line in problems)
    message, text = error_case(junit, "validate")
    more = len(problems) - 1
    assert message == problems[0] + (f" (and {more} more problem{'s' if more > 1 else ''})" if more else "")
    assert text.splitlines() == problems


def test_no_report_is_written_where_the_report_path_is_what_was_refused(tmp_path: Path) -> None:
    afile = tmp_path / "a-file"
    afile.write_text("x", encoding="utf-8")
    for junit, why in ((tmp_path, "is a folder; give a file name"), (afile / "v.xml", "is not a folder")):
        result = invoke("validate", SCENARIOS.parent / "validation" / "cases", "--junit", junit)
        assert result.exit_code == 2, describe(result)
        [line] = result.stderr.splitlines()  # one line: no second one about the report
        assert line.startswith(f"error: {junit}"), line
        assert line.endswith(why), line
    assert afile.read_text(encoding="utf-8") == "x"


@pytest.mark.parametrize("over", ["a scenario", "a baseline"])
def test_a_bad_input_report_is_not_written_over_a_file_that_is_not_a_junit_report(tmp_path: Path, over: str) -> None:
    """The check of outputs against inputs comes after the inputs are read: with one of them bad, the report
    replaced the scenario or the baseline given as its path."""
    folder = tmp_path / "scenarios"
    scenario(folder, "a", MINIMAL_SCENARIO)
    baselines = tmp_path / "baselines"
    assert invoke("regress", folder, "--baselines", baselines, "--update", "-o", tmp_path / "out").exit_code == 0
    scenario(folder, "z", "bogus: [\n")
    target = folder / "a.yaml" if over == "a scenario" else baselines / "minimal.mcap"
    before = target.read_bytes()
    result = invoke("regress", folder, "--baselines", baselines, "--junit", target)
    assert result.exit_code == 2, describe(result)
    assert f"error: {target}: not a JUnit report, so the bad-input report is not written over it" in result.stderr
    assert target.read_bytes() == before


def test_a_usage_error_of_click_writes_no_report(logs: dict[str, Path], tmp_path: Path) -> None:
    junit = tmp_path / "r.xml"
    result = invoke("compare", logs["climb"], logs["climb"], "--junit", junit, "--max-memory", "lots")
    assert result.exit_code == 2, describe(result)
    assert not junit.exists()  # the options are not read: the command never ran


# --- the schemas ---


def test_schema_prints_the_scenario_schema_by_default() -> None:
    result = invoke("schema")
    assert result.exit_code == 0, describe(result)
    assert json.loads(result.stdout) == scenario_json_schema()
    assert json.loads(invoke("schema", "--output", "scenario").stdout) == scenario_json_schema()


def objects(node: Any, where: str = "$") -> Iterator[tuple[str, dict[str, Any]]]:
    """Every mapping in the schema ``node``, with where it is (``$.properties.runs.items``)."""
    if isinstance(node, dict):
        yield where, node
        for key, value in node.items():
            yield from objects(value, f"{where}.{key}")
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from objects(value, f"{where}[{i}]")


@pytest.mark.parametrize("name", [name for name in SCHEMA_NAMES if name != "scenario"])
def test_each_output_schema_is_closed_described_and_versioned(name: str) -> None:
    schema = printed_schema(name)
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    assert schema["properties"]["format"]["const"] == FORMATS[name]
    records = [(where, node) for where, node in objects(schema) if "properties" in node]
    assert records
    for where, node in records:  # every field listed, required and described; no other allowed
        assert node["additionalProperties"] is False, where
        assert node["required"] == list(node["properties"]), where
        assert all("description" in field for field in node["properties"].values()), where


def test_a_field_the_schema_does_not_list_is_refused(logs: dict[str, Path], tmp_path: Path) -> None:
    json_path = tmp_path / "c.json"
    assert invoke("compare", logs["climb"], logs["climb"], "--json", json_path).exit_code == 0
    data = valid_output(json_path, "compare")
    data["fields"][0]["extra"] = 1
    with pytest.raises(jsonschema.ValidationError, match="'extra' was unexpected"):
        jsonschema.validate(data, printed_schema("compare"), cls=jsonschema.Draft202012Validator)
