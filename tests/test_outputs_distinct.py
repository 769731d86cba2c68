"""An output that is also an input, or two outputs that are one file, is refused before any work: nothing is replaced.

Found by fuzzing from outside: ``compare a.mcap b.mcap --json a.mcap`` turned the baseline into JSON, ``regress
--json`` replaced a baseline, ``run --summary-json`` its own scenario or log, ``plot a.png -o a.png`` the log.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import pytest
from conftest import SCENARIOS, describe, flat_trajectory, invoke, write_trajectory_log


def digest(folder: Path) -> dict[str, str]:
    """Every file below ``folder`` and a hash of its bytes."""
    return {
        str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest() for p in folder.rglob("*") if p.is_file()
    }


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    """Two short logs (a.mcap, b.mcap, and the same log named a.png), a tolerance file and a scenario."""
    for name, climb in (("a.mcap", 0.0), ("b.mcap", 0.1), ("a.png", 0.0)):
        trajectory = flat_trajectory([0.0, 1.0, 2.0], altitude_m=[100.0, 100.0 + climb, 100.0 + 2 * climb])
        write_trajectory_log(tmp_path / name, trajectory)
    (tmp_path / "t.yaml").write_text("altitude_m: 1 m\n", encoding="utf-8")
    (tmp_path / "level.yaml").write_text((SCENARIOS / "level.yaml").read_text(encoding="utf-8"), encoding="utf-8")
    (tmp_path / "aircraft").symlink_to(SCENARIOS / "aircraft")
    return tmp_path


CASES = [
    (["compare", "a.mcap", "b.mcap", "--json", "a.mcap"], "a.mcap: is an input of this command"),
    (["compare", "a.mcap", "b.mcap", "--junit", "b.mcap"], "b.mcap: is an input of this command"),
    (["compare", "a.mcap", "missing.mcap", "--junit", "a.mcap"], "a.mcap: is an input of this command"),
    (["compare", "a.mcap", "b.mcap", "--tolerances", "t.yaml", "--json", "t.yaml"], "t.yaml: is an input"),
    (["compare", "a.mcap", "b.mcap", "--json", "o.json", "--junit", "o.json"], "o.json: is given for two outputs"),
    (["compare", "a.mcap", "b.mcap", "--json", "p-difference.png", "--plot", "p.png"], "is given for two outputs"),
    (["plot", "a.png", "-o", "a.png"], "a.png: is an input of this command"),
    (["plot", "a.png"], "a.png: is an input of this command"),  # its default name is the log's with .png
    (["run", "level.yaml", "-o", "out", "--summary-json", "level.yaml"], "level.yaml: is an input"),
    (["run", "level.yaml", "-o", "out", "--summary-json", "out/level.mcap"], "is given for two outputs"),
    (["run", "level.yaml", "-o", "out", "--summary-json", "out/level.png"], "is given for two outputs"),
    (["regress", "sc", "--baselines", "bl", "--json", "bl/level.mcap"], "bl/level.mcap: is an input"),
    (["regress", "sc", "--baselines", "bl", "--junit", "sc/level.yaml"], "sc/level.yaml: is an input"),
    (["regress", "sc", "--baselines", "bl", "--json", "r.out", "--junit", "r.out"], "r.out: is given for two"),
    (["regress", "sc", "--baselines", "bl", "-o", "new", "--json", "new/level.mcap"], "is given for two outputs"),
]


@pytest.mark.parametrize(("args", "message"), CASES, ids=[" ".join(args) for args, _ in CASES])
def test_an_output_that_would_replace_an_input_or_another_output_is_refused(
    folder: Path, monkeypatch: pytest.MonkeyPatch, args: list[str], message: str
) -> None:
    monkeypatch.chdir(folder)
    if args[0] == "regress":
        (folder / "sc").mkdir()
        (folder / "sc" / "level.yaml").write_text((folder / "level.yaml").read_text(encoding="utf-8"), encoding="utf-8")
        (folder / "sc" / "aircraft").symlink_to(SCENARIOS / "aircraft")
        (folder / "bl").mkdir()
        (folder / "bl" / "level.mcap").write_bytes((folder / "a.mcap").read_bytes())
    before = digest(folder)
    result = invoke(*args)
    assert result.exit_code == 2, describe(result)
    assert message in result.stderr
    assert len(result.stderr.splitlines()) == 1
    assert digest(folder) == before  # nothing replaced, nothing written


def test_distinct_outputs_beside_the_inputs_are_written(folder: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(folder)
    result = invoke("compare", "a.mcap", "b.mcap", "--json", "o.json", "--junit", "o.xml")
    assert result.exit_code == 1, describe(result)  # the logs differ by 0.2 m: beyond the default tolerance
    assert (folder / "o.json").is_file()
    assert (folder / "o.xml").is_file()


@pytest.mark.parametrize(
    "args",
    [
        ["run", "sc/level.yaml", "-o", "out", "--summary-json", "sc/aircraft/c172p.yaml"],
        ["regress", "sc", "--baselines", "bl", "--update", "--json", "sc/aircraft/c172p.yaml"],
        ["regress", "sc", "--baselines", "bl", "--update", "--junit", "sc/aircraft/c172p.yaml"],
    ],
    ids=["run --summary-json", "regress --json", "regress --junit"],
)
def test_an_output_that_would_replace_the_aircraft_preset_read_is_refused(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, args: list[str]
) -> None:
    """``run --summary-json`` over the preset the scenario reads replaced it with JSON, exit 0 (a helper's fuzzing)."""
    (tmp_path / "sc" / "aircraft").mkdir(parents=True)
    (tmp_path / "sc" / "level.yaml").write_text(
        (SCENARIOS / "level.yaml").read_text(encoding="utf-8"), encoding="utf-8"
    )
    preset = SCENARIOS / "aircraft" / "c172p.yaml"  # a copy: a failure must not replace the committed preset
    (tmp_path / "sc" / "aircraft" / "c172p.yaml").write_bytes(preset.read_bytes())
    monkeypatch.chdir(tmp_path)
    before = digest(tmp_path)
    result = invoke(*args)
    assert result.exit_code == 2, describe(result)
    assert result.stderr.splitlines() == [
        "error: sc/aircraft/c172p.yaml: is an input of this command: writing it would replace it; give another path"
    ]
    assert digest(tmp_path) == before
