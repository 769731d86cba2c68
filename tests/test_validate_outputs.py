"""``validate``'s outputs and inputs under hostile paths and files (a fuzzing from outside found each).

``--json``, ``--junit``, ``--table`` or ``--update-reference`` aimed at a case or reference file replaced it;
two outputs on one path kept one; a reference that is ``/dev/zero`` took 24 GB, a FIFO hung, one nested
100,000 deep was a traceback; a start latitude of 1e307 rad and any longitude were flown; ``aircraft: ''`` was
exit 1; every command was a traceback with its standard output on ``/dev/full``; ``calibrate`` with a thrust
table step of 0.001 kt ran for hours. All are refused before anything flies (exit 2), or one line.
"""

from __future__ import annotations

import errno
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import describe, invoke

REPO = Path(__file__).resolve().parents[1]
CASE = REPO / "validation" / "cases" / "c172p-turn-30.yaml"
REFERENCE = REPO / "validation" / "reference" / "c172p-turn-30.json"


def copied_case(folder: Path, reference: str = "c172p-turn-30.json") -> Path:
    """The shipped 30-degree turn case in ``folder``, its reference beside it (or at ``reference``)."""
    shutil.copy(REFERENCE, folder / "c172p-turn-30.json")
    shipped = "reference: ../reference/c172p-turn-30.json"
    text = CASE.read_text(encoding="utf-8").replace(shipped, f"reference: {reference}")
    path = folder / "c172p-turn-30.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def unchanged(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.is_file()}


@pytest.mark.parametrize(
    ("options", "message"),
    [
        (["--json", "{case}"], "{case}: is an input of this command: writing it would replace it"),
        (["--junit", "{reference}"], "{reference}: is an input of this command: writing it would replace it"),
        (["--table", "{case}"], "{case}: is an input of this command"),
        (["--json", "{dir}/r.out", "--junit", "{dir}/r.out"], "{dir}/r.out: is given for two outputs"),
        (["--report", "{dir}/rr", "--json", "{dir}/rr/report.md"], "{dir}/rr/report.md: is given for two outputs"),
        (["--table", "{preset}"], "{preset}: is an input of this command"),  # the preset the prediction flies
    ],
    ids=["json-over-case", "junit-over-reference", "table-over-case", "two-on-one", "json-over-report", "over-preset"],
)
def test_an_output_on_an_input_or_on_another_output_is_refused_before_flying(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, options: list[str], message: str
) -> None:
    from flightsim_cli.validation import prediction

    presets = tmp_path / "aircraft"  # the shipped presets, copied: a failing test must not write over them
    shutil.copytree(prediction.SHIPPED_PRESETS, presets)
    monkeypatch.setattr(prediction, "SHIPPED_PRESETS", presets)
    case = copied_case(tmp_path)
    names = {"case": case, "reference": tmp_path / "c172p-turn-30.json", "dir": tmp_path}
    names["preset"] = presets / "c172p.yaml"
    before = unchanged(tmp_path)
    result = invoke("validate", "-q", case, *(option.format(**names) for option in options))
    assert result.exit_code == 2, describe(result)
    assert result.stderr.startswith("error: " + message.format(**names)), result.stderr
    assert "mode:" not in result.stdout  # nothing flew
    assert unchanged(tmp_path) == before
    assert unchanged(presets) == unchanged(REPO / "scenarios" / "aircraft")


@pytest.mark.parametrize(
    ("reference", "message"),
    [
        ("c172p-turn-30.yaml", "c172p-turn-30.yaml: is an input of this command"),  # the case file itself
        ("adir", "adir: is a folder; give a file name"),
        ("afile/x.json", "afile/x.json: cannot be written: its folder {dir}/afile is not a folder"),
    ],
    ids=["the-case-itself", "a-folder", "inside-a-file"],
)
def test_update_reference_to_a_path_it_cannot_write_is_refused_before_flying(
    tmp_path: Path, reference: str, message: str
) -> None:
    (tmp_path / "adir").mkdir()
    (tmp_path / "afile").write_text("a file", encoding="utf-8")
    case = copied_case(tmp_path, reference)
    before = unchanged(tmp_path)
    result = invoke("validate", "-q", case, "--update-reference")
    assert result.exit_code == 2, describe(result)
    assert message.format(dir=tmp_path) in result.stderr
    assert "mode:" not in result.stdout
    assert unchanged(tmp_path) == before


def test_update_reference_that_fails_to_write_is_one_line_exit_1(tmp_path: Path) -> None:
    case = copied_case(tmp_path, "/dev/full")
    result = invoke("validate", "-q", case, "--update-reference")  # flies the case (a second or two)
    assert result.exit_code == 1, describe(result)
    assert result.stderr == "error: cannot write the reference results /dev/full: No space left on device\n"


@pytest.mark.parametrize("stop", ["full", "interrupted"])
def test_update_reference_stopped_between_its_files_says_which_are_new(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, stop: str
) -> None:
    """A full disk or a Ctrl-C at the second reference file did not say the first was written (it said none was)."""
    from flightsim_cli.validation import runner

    first = copied_case(tmp_path)
    second = tmp_path / "second.yaml"
    second.write_text(first.read_text(encoding="utf-8").replace("c172p-turn-30.json", "second.json"), encoding="utf-8")
    written = runner.write_json

    def second_fails(path: Path, document: object) -> None:
        if path.name == "second.json":
            if stop == "full":
                raise OSError(errno.ENOSPC, "No space left on device", str(path))
            raise KeyboardInterrupt
        written(path, document)  # type: ignore[arg-type]

    monkeypatch.setattr(runner, "write_json", second_fails)
    result = invoke("validate", "-q", first, second, "--update-reference")  # flies both (a few seconds)
    kept = f"{tmp_path / 'c172p-turn-30.json'} is this run's; {tmp_path / 'second.json'} was not written (an earlier"
    expected = {
        "full": f"error: cannot write the reference results {tmp_path / 'second.json'}: No space left on device; "
        f"{kept} file, if any, is kept)\n",
        "interrupted": f"error: interrupted while writing the reference results: {kept} file, if any, is kept); no "
        "report or other output written\n",
    }
    assert result.exit_code == (1 if stop == "full" else 130), describe(result)
    assert result.stderr == expected[stop]
    assert not (tmp_path / "second.json").exists()


@pytest.mark.parametrize("kind", ["device", "fifo", "deep"])
def test_a_reference_that_is_not_a_file_of_json_is_one_line_before_flying(tmp_path: Path, kind: str) -> None:
    if kind == "device":
        reference = "/dev/zero"  # was read until 24 GB
        expected = "/dev/zero: is not a regular file (a device, a FIFO, a folder): a reference is a file"
    elif kind == "fifo":
        os.mkfifo(tmp_path / "fifo")  # was a hang: opening it waits for a writer
        reference = "fifo"
        expected = "fifo: is not a regular file"
    else:
        (tmp_path / "deep.json").write_text("[" * 100_000, encoding="utf-8")  # was a RecursionError
        reference = "deep.json"
        expected = "deep.json: JSON nested too deep to read: not a reference file"
    case = copied_case(tmp_path, reference)
    result = invoke("validate", "-q", case)
    assert result.exit_code == 2, describe(result)
    assert expected in result.stderr
    assert result.stderr.count("\n") == 1


def test_a_reference_larger_than_the_input_limit_is_refused(tmp_path: Path) -> None:
    from flightsim_cli.validation.reference import MAX_REFERENCE_BYTES, ReferenceError, read_references

    (tmp_path / "big.json").write_text(" " * MAX_REFERENCE_BYTES + "{}", encoding="utf-8")  # just past it
    with pytest.raises(ReferenceError, match="is larger than 4 MB"):
        read_references(tmp_path / "big.json")
    (tmp_path / "fits.json").write_text(" " * (MAX_REFERENCE_BYTES - 2) + "{}", encoding="utf-8")  # just inside
    with pytest.raises(ReferenceError, match="not a reference file \\(its format"):  # read, and judged
        read_references(tmp_path / "fits.json")


@pytest.mark.parametrize(
    ("line", "message"),
    [
        ("  latitude: 1e307", "start.latitude: must be within +-89 deg, got 1e+307 rad"),  # inf in degrees
        ("  longitude: 1e20 deg", "start.longitude: must be within +-360 deg, got 1e+20 deg"),
        ("  longitude: 360.1 deg", "start.longitude: must be within +-360 deg, got 360.1 deg"),
    ],
)
def test_a_start_position_off_the_earth_is_refused_at_its_line(tmp_path: Path, line: str, message: str) -> None:
    case = copied_case(tmp_path)
    case.write_text(case.read_text(encoding="utf-8").replace("start:\n", f"start:\n{line}\n"), encoding="utf-8")
    result = invoke("validate", "-q", case)
    assert result.exit_code == 2, describe(result)
    assert f"{case}:7: {message}" in result.stderr


def test_a_longitude_of_360_deg_is_a_place(tmp_path: Path) -> None:
    from flightsim_cli.validation.cases import load_case

    case = copied_case(tmp_path)
    case.write_text(case.read_text(encoding="utf-8").replace("start:\n", "start:\n  longitude: 360 deg\n"))
    assert load_case(case, models=["paper", "paper_gamma", "point_mass"], aircraft=["c172p"]).start.longitude_deg == 360


def test_an_empty_aircraft_name_is_bad_input_at_its_line(tmp_path: Path) -> None:
    case = copied_case(tmp_path)
    case.write_text(case.read_text(encoding="utf-8").replace("aircraft: c172p", 'aircraft: ""'), encoding="utf-8")
    result = invoke("validate", "-q", case)
    assert result.exit_code == 2, describe(result)
    assert f"{case}:5: aircraft: JSBSim has no aircraft ''" in result.stderr


@pytest.mark.parametrize("args", [["--help"], ["--version"], ["layout"], ["schema"], ["check", "-h"]])
def test_a_standard_output_that_cannot_be_written_is_one_line_exit_1(args: list[str]) -> None:
    with Path("/dev/full").open("w") as full:
        done = subprocess.run(
            [sys.executable, "-m", "flightsim_cli", *args], stdout=full, stderr=subprocess.PIPE, text=True, check=False
        )
    assert done.returncode == 1
    assert done.stderr == "error: cannot write to the standard output: No space left on device\n"


@pytest.mark.parametrize(("step", "refused"), [("0.99 kt", True), ("1 kt", False), ("0.001 kt", True)])
def test_a_thrust_table_step_below_1_kt_is_refused(step: str, refused: bool) -> None:
    from click.exceptions import Exit

    from flightsim_cli.calibrate_cli import _table_speed_step
    from flightsim_cli.core.conversions import KT_TO_MPS

    if refused:
        with pytest.raises((SystemExit, Exit)):
            _table_speed_step(step)
    else:
        assert _table_speed_step(step) == pytest.approx(KT_TO_MPS)


def test_a_grid_whose_every_point_is_excluded_is_refused_at_its_line(tmp_path: Path) -> None:
    shipped = (REPO / "validation" / "cases" / "c172p-climbs.yaml").read_text(encoding="utf-8")
    text = shipped.replace("reference: ../reference/", "reference: ") + "grid_exclude:\n  - {start.weight: 2000 lb}\n"
    text += "  - {start.weight: 2400 lb}\n"
    case = tmp_path / "c172p-climbs.yaml"
    case.write_text(text, encoding="utf-8")
    result = invoke("validate", "-q", case)
    assert result.exit_code == 2, describe(result)  # was exit 0: "0 case(s)"
    grid_line = text.splitlines().index("grid:") + 1
    assert f"{case}:{grid_line}: grid: grid_exclude excludes every one of its 6 points" in result.stderr


def test_a_reference_of_the_other_mode_is_refused(tmp_path: Path) -> None:
    replay = REPO / "validation" / "reference" / "replay" / "c172p-turn-30.json"
    shutil.copy(replay, tmp_path / "replayed.json")
    case = copied_case(tmp_path, "replayed.json")  # a prediction run given the replay's references
    result = invoke("validate", "-q", case)
    assert result.exit_code == 2, describe(result)
    assert "replayed.json: holds the results of mode 'replay', not of 'prediction'" in result.stderr


def test_two_case_files_naming_one_reference_file_are_refused_before_flying(tmp_path: Path) -> None:
    case = copied_case(tmp_path)
    other = tmp_path / "other.yaml"
    other.write_text(case.read_text(encoding="utf-8"), encoding="utf-8")  # the same reference: line
    before = unchanged(tmp_path)
    for options in ([], ["--update-reference"]):
        result = invoke("validate", "-q", case, other, *options)
        assert result.exit_code == 2, describe(result)
        reference = tmp_path / "c172p-turn-30.json"
        assert (
            result.stderr
            == f"error: {other}: its reference file {reference} is also {case}'s: give each case file its own\n"
        )
        assert "mode:" not in result.stdout
    assert unchanged(tmp_path) == before


def test_update_reference_over_another_case_files_references_is_refused_before_flying(tmp_path: Path) -> None:
    case = copied_case(tmp_path)  # its reference holds the cases of case file c172p-turn-30
    renamed = tmp_path / "mine.yaml"
    case.rename(renamed)
    before = unchanged(tmp_path)
    result = invoke("validate", "-q", renamed, "--update-reference")
    assert result.exit_code == 2, describe(result)
    assert result.stderr == (
        f"error: {renamed}: --update-reference would replace {tmp_path / 'c172p-turn-30.json'}, which holds the "
        "references of case file 'c172p-turn-30': give mine.yaml a reference file of its own\n"
    )
    assert unchanged(tmp_path) == before


def test_update_reference_leaves_out_a_case_that_ended_in_error(tmp_path: Path) -> None:
    from types import SimpleNamespace

    from flightsim_cli.validation.runner import write_references

    case = SimpleNamespace(path=tmp_path / "c.yaml", name="c", reference_path=tmp_path / "c.json")
    flights = (SimpleNamespace(name="jsbsim", figures={}, parameters={}),)
    unsettled = SimpleNamespace(case=case, status="error", parameters=object(), flights=flights)
    assert write_references([unsettled], "prediction") == []  # its figures are no reference
    assert not (tmp_path / "c.json").exists()


@pytest.mark.parametrize(
    ("stopped_in", "said"),
    [("load_cases", "before any case flew"), ("committed_references", "before any case flew")],
)
def test_validate_stopped_before_its_first_flight_says_so_and_writes_nothing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, stopped_in: str, said: str
) -> None:
    """A signal while the cases loaded (JSBSim's aircraft is read for them) printed only "interrupted"."""
    from flightsim_cli.validation import cli as validation_cli

    def interrupted(*_args: object, **_options: object) -> None:
        raise KeyboardInterrupt

    case = copied_case(tmp_path)
    monkeypatch.setattr(validation_cli, stopped_in, interrupted)
    before = unchanged(tmp_path)
    result = invoke("validate", "-q", case, "--update-reference", "--json", tmp_path / "r.json")
    assert result.exit_code == 130, describe(result)
    assert result.stderr == f"error: interrupted {said}; no reference, report or other output written\n"
    assert "mode:" not in result.stdout
    assert unchanged(tmp_path) == before


def test_validate_stopped_while_writing_its_report_says_what_the_folder_holds(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """It said only "terminated" where the report folder held this run's figures beside earlier logs."""
    from flightsim_cli.validation import report as report_module

    def interrupted(*_args: object) -> None:
        raise KeyboardInterrupt

    case = copied_case(tmp_path)
    monkeypatch.setattr(report_module, "write_logs", interrupted)  # the figures are written, then the logs
    folder, results = tmp_path / "rep", tmp_path / "r.json"
    result = invoke("validate", "-q", case, "--report", folder, "--json", results)  # flies the case
    assert result.exit_code == 130, describe(result)
    assert result.stderr == (
        f"error: interrupted while writing outputs: {folder} may hold some of this run's figures and logs beside "
        f"earlier ones (report.md is not this run's); {results} was not written (an earlier file, if any, is kept)\n"
    )
    assert list(folder.glob("*.png"))
    assert not (folder / "report.md").exists()
    assert not results.exists()


def test_validate_whose_report_cannot_be_written_says_which_outputs_are_this_runs(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A full disk at the report said only 'cannot write PATH: REASON' where the table before it was new."""
    from flightsim_cli.validation import report as report_module

    folder = tmp_path / "rep"

    def full(*_args: object) -> None:
        raise OSError(errno.ENOSPC, "No space left on device", str(folder / "c172p-turn-30-jsbsim.mcap"))

    case = copied_case(tmp_path)
    monkeypatch.setattr(report_module, "write_logs", full)  # the figures are written, then the logs
    table, results = tmp_path / "t.md", tmp_path / "r.json"
    result = invoke("validate", "-q", case, "--table", table, "--report", folder, "--json", results)  # flies
    assert result.exit_code == 1, describe(result)
    assert result.stderr == (
        f"error: cannot write {folder / 'c172p-turn-30-jsbsim.mcap'}: No space left on device; {folder} may hold "
        f"some of this run's figures and logs beside earlier ones (report.md is not this run's); {table} is this "
        f"run's; {results} was not written (an earlier file, if any, is kept)\n"
    )
    assert table.exists()
    assert not results.exists()


def test_update_reference_over_a_file_that_is_not_a_reference_is_refused_before_flying(tmp_path: Path) -> None:
    """reference: b.yaml (another case file) was replaced by JSON, exit 0."""
    case = copied_case(tmp_path, "other.yaml")
    other = tmp_path / "other.yaml"
    other.write_text(CASE.read_text(encoding="utf-8"), encoding="utf-8")
    before = unchanged(tmp_path)
    result = invoke("validate", "-q", case, "--update-reference")
    assert result.exit_code == 2, describe(result)
    assert result.stderr.startswith(
        f"error: {case}: --update-reference would replace {other}, which is not a reference file ("
    ), result.stderr
    assert unchanged(tmp_path) == before


def test_update_reference_repairs_a_damaged_json_reference(tmp_path: Path) -> None:
    case = copied_case(tmp_path, "broken.json")
    (tmp_path / "broken.json").write_text('{"format": ', encoding="utf-8")
    assert invoke("validate", "-q", case).exit_code == 2  # unusable: it says --update-reference rewrites it
    result = invoke("validate", "-q", case, "--update-reference")  # flies the case
    assert result.exit_code == 0, describe(result)
    assert json.loads((tmp_path / "broken.json").read_text(encoding="utf-8"))["case_file"] == "c172p-turn-30"


def test_validate_on_a_pipe_its_reader_closed_says_nothing_of_reference_results() -> None:
    """``validate ... | head`` said 'cannot write the reference results: Broken pipe' where none was written."""
    reader, writer = os.pipe()
    os.close(reader)
    try:
        done = subprocess.run(
            [sys.executable, "-m", "flightsim_cli", "validate", "-q", str(CASE)],
            stdout=writer, stderr=subprocess.PIPE, text=True, check=False, timeout=600,
        )  # fmt: skip
    finally:
        os.close(writer)
    assert done.stderr == ""
