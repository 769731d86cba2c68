"""Names that would escape the output folder: every one refused by the loader, before anything runs or is written.

A scenario's ``name`` (or the file's stem, its default) and a validation case's file name (with its grid point)
become file names; each hostile one is one line ``FILE:LINE: field: ...``, exit 2, and leaves every folder as
it was. The rule itself is flightsim_cli/file_names.py's; these tables are written out independently.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from tests.conftest import MINIMAL_SCENARIO, REPO, describe, invoke
from tests.hostile import one_line_error, snapshot

# (name, a fragment of the message). The name goes into the YAML as a JSON string (valid YAML, escapes and all).
HOSTILE_NAMES = [
    ("a/b", "must not contain '/'"),
    ("../escape", "must not contain '/'"),
    ("../../../../../../tmp/escape", "must not contain '/'"),
    ("{tmp}/elsewhere/run", "must not contain '/'"),  # an absolute path (into the test's own folder)
    ("a\\b", "must not contain '\\\\'"),
    ("..\\..\\escape", "must not contain '\\\\'"),
    (".", "names a folder"),
    ("..", "names a folder"),
    ("", "must not be empty"),
    ("a\x00b", "control character U+0000"),
    ("line\nbreak", "control character U+000A"),
    ("tab\there", "control character U+0009"),
    ("del\x7f", "control character U+007F"),
    ("c1\x85", "control character U+0085"),
    ("\u202eevil", "invisible formatting character U+202E"),
    ("zero\u200bwidth", "invisible formatting character U+200B"),
    ("para\u2029graph", "paragraph separator U+2029"),
    ("x" * 300, "is too long (300 characters)"),
    ("x" * 129, "is too long (129 characters)"),
    ("é" * 65, "is too long (65 characters, 130 bytes in UTF-8)"),
    ("a:b", "must not contain ':'"),
    ("C:evil", "must not contain ':'"),
    ("what?", "must not contain '?'"),
    ("star*", "must not contain '*'"),
    ("pipe|", "must not contain '|'"),
    ("<angle>", "must not contain '<'"),
    ('quote"', "must not contain '\"'"),
    ("CON", "reserved by Windows for a device ('CON'"),
    ("nul", "reserved by Windows for a device ('nul'"),
    ("com1.log", "reserved by Windows for a device ('com1'"),
    ("LPT9", "reserved by Windows for a device"),
    (".hidden", "must not start with '.'"),
    (".climb.mcap.0a1b2c3d-1-0a1b2c3d", "must not start with '.'"),  # would look like a temporary
    ("-rf", "must not start with '-'"),
    (" padded", "must not start or end with a space"),
    ("padded ", "must not start or end with a space"),
    # an interrupted run of 'long' writes long.partial.mcap: the outputs of a run named so (found by fuzzing)
    ("long.partial", "must not end in '.partial': an interrupted run of 'long' writes its outputs as 'long.partial'"),
    (
        "long.PARTIAL",
        "must not end in '.PARTIAL': an interrupted run of 'long' writes its outputs as 'long.partial', "
        "which would replace the outputs of this name",
    ),  # not 'long.PARTIAL': the case of what it writes (fuzzing)
]
GOOD_NAMES = ["a b", "Überflug", "c172p-climb_2000lb", "x" * 128, "é" * 64, "v1.2 (final) [b]", "100%", "a.partial.b",
              "partial"]  # fmt: skip


def scenario_named(name: str) -> str:
    """The minimal scenario with ``name`` written as a double-quoted YAML string."""
    return MINIMAL_SCENARIO.replace("name: minimal", f"name: {json.dumps(name)}")


def test_the_tables_hold_enough_hostile_names() -> None:
    assert len(HOSTILE_NAMES) >= 30


@pytest.mark.parametrize(("name", "fragment"), HOSTILE_NAMES, ids=[repr(n)[:30] for n, _ in HOSTILE_NAMES])
def test_a_hostile_name_is_refused_before_anything_runs(tmp_path: Path, name: str, fragment: str) -> None:
    name = name.replace("{tmp}", str(tmp_path))
    scenario = tmp_path / "scenarios" / "hostile.yaml"
    scenario.parent.mkdir()
    scenario.write_text(scenario_named(name), encoding="utf-8")
    before = snapshot(tmp_path)
    for command in (["run", scenario, "-o", tmp_path / "out"], ["check", scenario]):
        line = one_line_error(invoke(*command), 2, f"{scenario}:1: name: ", fragment)
        assert line.isprintable()  # the name's control and invisible characters are shown escaped
    assert snapshot(tmp_path) == before  # no out/, nothing beside it, above it or at an absolute path


def test_a_hostile_name_stops_a_regression_before_it_runs(tmp_path: Path) -> None:
    suite = tmp_path / "suite"
    suite.mkdir()
    (suite / "a.yaml").write_text(scenario_named("../../baselines/a"), encoding="utf-8")
    before = snapshot(tmp_path)
    result = invoke("regress", suite, "--baselines", tmp_path / "baselines", "--update", "-o", tmp_path / "out")
    one_line_error(result, 2, f"{suite / 'a.yaml'}:1: name: ", "must not contain '/'")
    assert snapshot(tmp_path) == before


@pytest.mark.parametrize("name", GOOD_NAMES)
def test_a_plain_name_is_a_file_name_in_the_output_folder(tmp_path: Path, name: str) -> None:
    scenario = tmp_path / "s.yaml"
    scenario.write_text(scenario_named(name), encoding="utf-8")
    result = invoke("run", scenario, "-o", tmp_path / "out", "-q", "--no-plot")
    assert result.exit_code == 0, describe(result)
    assert [p.name for p in (tmp_path / "out").iterdir()] == [f"{name}.mcap"]


# (file name, a fragment): the default name is the file's name without .yaml, and must pass the same rule.
HOSTILE_STEMS = [
    (".yaml.yaml", "must not start with '.'"),
    (".hidden.yaml", "must not start with '.'"),
    ("con.yaml", "reserved by Windows for a device ('con'"),
    ("Aux.yml", "reserved by Windows for a device ('Aux'"),
    ("-x.yaml", "must not start with '-'"),
    ("a:b.yaml", "must not contain ':'"),
    ("a|b.yaml", "must not contain '|'"),
    ("tab\tstem.yaml", "control character U+0009"),
    ("x" * 200 + ".yaml", "is too long (200 characters)"),
]


@pytest.mark.parametrize(("file_name", "fragment"), HOSTILE_STEMS, ids=[n[:20] for n, _ in HOSTILE_STEMS])
def test_a_default_name_that_breaks_the_rule_asks_for_a_name(tmp_path: Path, file_name: str, fragment: str) -> None:
    scenario = tmp_path / file_name
    scenario.write_text(MINIMAL_SCENARIO.replace("name: minimal\n", ""), encoding="utf-8")
    before = snapshot(tmp_path)
    result = invoke("run", scenario, "-o", tmp_path / "out")
    shown = str(scenario).replace("\t", "\\t")  # the path in the message, its tab escaped to keep one line
    one_line_error(result, 2, f"{shown}:1: name: the default name ", fragment, "rename the file or give a 'name'")
    assert snapshot(tmp_path) == before
    scenario.write_text(MINIMAL_SCENARIO, encoding="utf-8")  # with a name of its own it runs
    assert invoke("check", scenario).exit_code == 0


def test_a_file_called_a_b_is_fine(tmp_path: Path) -> None:
    scenario = tmp_path / "a b.yaml"
    scenario.write_text(MINIMAL_SCENARIO.replace("name: minimal\n", ""), encoding="utf-8")
    result = invoke("run", scenario, "-o", tmp_path / "out", "-q")
    assert result.exit_code == 0, describe(result)
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["a b.mcap", "a b.png"]


def test_names_that_differ_only_in_case_are_refused(tmp_path: Path) -> None:
    paths = []
    for file_name, name in (("one.yaml", "Climb"), ("two.yaml", "climb")):
        paths.append(tmp_path / file_name)
        paths[-1].write_text(scenario_named(name), encoding="utf-8")
    result = invoke("run", *paths, "-o", tmp_path / "out")
    one_line_error(result, 2, f"{paths[1]}: name 'climb' differs only in case from 'Climb'", "overwrite each other")
    assert not (tmp_path / "out").exists()


# --- validation cases: their outputs are named after the case file and its grid point (Case.slug) ---

CASE = REPO / "validation" / "cases" / "c172p-climb.yaml"


def case_file(folder: Path, file_name: str, grid: str = "") -> Path:
    """The shipped c172p climb case, copied to ``folder/file_name`` with a ``grid`` section added."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / file_name
    text = CASE.read_text(encoding="utf-8").replace("reference: ../reference/", f"reference: {CASE.parent.parent}/")
    path.write_text(text + (f"grid:\n{grid}" if grid else ""), encoding="utf-8")
    return path


# Three grid values of 58 characters each (a quantity string is at most 64): their slug passes 128 bytes.
LONG_GRID = "".join(
    f"  {key}: [{number}.{'0' * 50} {unit}]\n"
    for key, number, unit in (("start.altitude", "500", "ft"), ("start.weight", "2400", "lb"), ("duration", "60", "s"))
)
HOSTILE_CASES = [
    ("c.yaml", "  start.altitude: [3000 ft*s/s]\n", "grid: c[altitude=3000 ft*s/s] gives its outputs the name", "'*'"),
    ("c.yaml", LONG_GRID, "grid: c[altitude=500.000", "is too long"),
    ("c.yaml", "  start.altitude: [3000 ft, 3000ft]\n", "grid.start.altitude[1]: '3000ft' names its cases as", ""),
    ("C.yaml", "  start.altitude: [1e3 ft, 1E3 ft]\n", "'1E3 ft' names its cases as '1e3 ft' does: give each", ""),
    ("con.yaml", "", ": the file's name without its suffix, 'con', names its outputs", "reserved by Windows"),
    (".hidden.yaml", "", ": the file's name without its suffix, '.hidden'", "must not start with '.'"),
    ("-x.yaml", "  start.altitude: [3000 ft]\n", ": the file's name without its suffix, '-x'", "'-'"),
]


@pytest.mark.parametrize(("file_name", "grid", "fragment", "detail"), HOSTILE_CASES)
def test_a_case_whose_outputs_would_have_a_bad_name_is_refused(
    tmp_path: Path, file_name: str, grid: str, fragment: str, detail: str
) -> None:
    path = case_file(tmp_path / "cases", file_name, grid)
    before = snapshot(tmp_path)
    result = invoke("validate", path, "--report", tmp_path / "report", "--json", tmp_path / "v.json")
    one_line_error(result, 2, f"{path}:", fragment, detail)
    assert snapshot(tmp_path) == before


def test_two_case_files_whose_outputs_would_have_one_name_are_refused(tmp_path: Path) -> None:
    grid = case_file(tmp_path / "cases", "x.yaml", "  start.altitude: [3000 ft]\n")
    single = case_file(tmp_path / "cases", "x_altitude-3000ft.yaml")
    result = invoke("validate", grid, single, "--report", tmp_path / "report")
    one_line_error(result, 2, f"{single}: case file name 'x_altitude-3000ft' is also the case file name of {grid}")
    assert not (tmp_path / "report").exists()


def test_two_case_files_of_one_name_are_told_to_rename_one_not_to_give_a_name(tmp_path: Path) -> None:
    # a case file has no 'name' field (one is an unknown field): the advice was "give one a different 'name'"
    first, second = case_file(tmp_path / "d1", "same.yaml"), case_file(tmp_path / "d2", "same.yaml")
    before = snapshot(tmp_path)
    result = invoke("validate", first, second, "--report", tmp_path / "report")
    line = one_line_error(result, 2)
    assert line == (
        f"error: {second}: case file name 'same' is also the case file name of {first}: "
        "their outputs would overwrite each other (rename one of the files)"
    )
    assert snapshot(tmp_path) == before


def test_three_case_files_of_one_name_are_told_to_rename_all_but_one(tmp_path: Path) -> None:
    # "rename one of the files" of three left two of one name
    paths = [case_file(tmp_path / folder, "same.yaml") for folder in ("d1", "d2", "d3")]
    before = snapshot(tmp_path)
    result = invoke("validate", *paths, "--report", tmp_path / "report")
    assert one_line_error(result, 2) == (
        f"error: {', '.join(map(str, paths))}: case file name 'same' is the case file name of each of these 3: "
        "their outputs would overwrite each other (rename all but one of the files)"
    )
    assert snapshot(tmp_path) == before


@pytest.mark.parametrize("command", ["validate", "run"])
def test_a_file_given_twice_is_said_to_be_given_twice(command: str, tmp_path: Path) -> None:
    # it read "name 'mine' is also the name of mine.yaml: ... (give one a different 'name')"
    if command == "validate":
        path = case_file(tmp_path / "in", "mine.yaml")
    else:
        (tmp_path / "in").mkdir()
        path = tmp_path / "in" / "mine.yaml"
        path.write_text(MINIMAL_SCENARIO, encoding="utf-8")
    link = tmp_path / "in" / "link.yaml"
    link.symlink_to(path.name)
    before = snapshot(tmp_path)
    for again, shown in ((path, ""), (link, f" (as {path})")):
        result = invoke(command, path, again, "--report" if command == "validate" else "-o", tmp_path / "out")
        line = one_line_error(result, 2)
        assert line == f"error: {again}: is given twice{shown}: give each file once"
        assert snapshot(tmp_path) == before


def test_the_shipped_cases_and_scenarios_pass_the_rule(tmp_path: Path) -> None:
    cases = sorted((REPO / "validation" / "cases").glob("*.yaml"))
    shutil.copytree(REPO / "scenarios", tmp_path / "scenarios")
    assert invoke("check", *sorted((tmp_path / "scenarios").glob("*.yaml"))).exit_code == 0
    from flightsim_cli.validation.cli import load_cases

    assert len(load_cases(cases)) > len(cases)  # the grids' points too, every one a file name


@pytest.mark.parametrize("command", ["run", "check"])
def test_a_path_with_a_newline_is_named_on_one_line(tmp_path: Path, command: str) -> None:
    """A file name may hold a newline (POSIX allows every byte but / and NUL): the message stays one line."""
    missing = tmp_path / "a\nb.yaml"
    line = one_line_error(invoke(command, missing), 2, "no such file")
    assert "a\\nb.yaml" in line
    bad = tmp_path / "c\td.yaml"  # a tab, too
    bad.write_text(MINIMAL_SCENARIO.replace("duration: 10 s", "duration: -10 s"), encoding="utf-8")
    outputs = ["-o", tmp_path / "out"] if command == "run" else []
    line = one_line_error(invoke(command, bad, *outputs), 2, "duration")
    assert line.startswith(f"{tmp_path!s}/c\\td.yaml:2: duration: must be greater than 0 s")
    assert not (tmp_path / "out").exists()


def test_check_names_a_good_file_with_a_newline_on_one_line(tmp_path: Path) -> None:
    good = tmp_path / "e\nf.yaml"
    good.write_text(MINIMAL_SCENARIO, encoding="utf-8")
    result = invoke("check", good)
    assert result.exit_code == 0, describe(result)
    assert result.stdout.splitlines() == [result.stdout.rstrip("\n")]
    assert result.stdout.startswith(f"{tmp_path!s}/e\\nf.yaml: ok (minimal: ")
