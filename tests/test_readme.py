"""The README documents what the code does: its scenario reference and command list are kept in step."""

from __future__ import annotations

from pathlib import Path

import click
import pytest

from flightsim_cli.cli import main
from flightsim_cli.scenario_schema import scenario_reference_markdown
from flightsim_cli.validation.report import fidelity_summary_markdown, reference_fidelity_entries
from flightsim_cli.validation.runner import load_references, load_validation_file, shipped_case_paths
from tests.conftest import REPO, invoke

README = (REPO / "README.md").read_text(encoding="utf-8")


def test_scenario_reference_is_current() -> None:
    assert scenario_reference_markdown() in README, "regenerate the table with scenario_reference_markdown()"


def test_every_command_is_in_the_command_reference() -> None:
    for name in main.list_commands(click.Context(main)):
        assert f"`flightsim {name}" in README, name


def test_every_shipped_scenario_sweep_and_preset_is_named() -> None:
    folder = REPO / "scenarios"
    for path in [*folder.glob("*.yaml"), *folder.glob("sweeps/*.yaml")]:
        assert f"`{path.name}`" in README or f"{path.relative_to(REPO)}" in README, path.name
    for preset in (folder / "aircraft").glob("*.yaml"):
        assert preset.stem in README, preset.name


def test_the_two_commands_are_there() -> None:
    assert "make demo" in README
    assert "make test" in README


def test_the_validation_table_is_what_validate_table_prints_from_the_committed_references() -> None:
    """The README's fidelity table: rebuilt from validation/reference/ as `flightsim validate --table` writes it."""
    cases = [case for path in shipped_case_paths() for case in load_validation_file(path).cases]
    lines = fidelity_summary_markdown(
        reference_fidelity_entries(cases, load_references(cases, "prediction"), "prediction")
    )
    block = README.split("<!-- fidelity-table:start -->\n", 1)[1].split("<!-- fidelity-table:end -->", 1)[0]
    assert block == "\n".join(lines) + "\n", "regenerate it: flightsim validate --table FILE, and paste FILE"


def test_the_performance_table_has_the_rows_the_benchmark_prints() -> None:
    """The README's benchmark block: the figures and targets of `make bench`, in its order (not its values)."""
    from flightsim_cli.benchmark import COLUMNS, README_END, README_START, TARGETS

    assert README.count(README_START) == 1, "python -m flightsim_cli.benchmark --update-readme writes the block"
    block = README.split(README_START, 1)[1].split(README_END, 1)[0]
    header, rule, *rows = [line for line in block.splitlines() if line.startswith("|")]
    assert header == f"| {' | '.join(COLUMNS)} |"
    assert rule == "|" + "---|" * len(COLUMNS)
    cells = [[cell.strip() for cell in row.strip("|").split(" | ")] for row in rows]
    assert [(row[0], row[2]) for row in cells] == [(target.figure, target.text) for target in TARGETS]
    assert all(len(row) == len(COLUMNS) and row[3] in {"PASS", "MISS"} for row in cells)
    assert "`make bench` on " in block  # the date and the machine


def test_the_figures_are_what_make_figures_draws_today(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """docs/figures/: the scenario of the three models flown and compared as the Makefile's `figures` does."""
    monkeypatch.chdir(tmp_path)
    scenario = REPO / "scenarios" / "jsbsim-climb.yaml"
    for model in ("jsbsim", "point-mass", "paper"):
        assert invoke("run", scenario, "--model", model, "-o", f"out/{model}", "--no-plot", "-q").exit_code == 0
    for model in ("paper", "point-mass"):
        name = f"{model}-vs-jsbsim.png"
        logs = (f"out/{model}/jsbsim-climb.mcap", "out/jsbsim/jsbsim-climb.mcap")
        assert invoke("compare", *logs, "--plot", f"out/{name}").exit_code == 1  # the models differ
        assert f"](docs/figures/{name})" in README
        assert (tmp_path / "out" / name).read_bytes() == (REPO / "docs" / "figures" / name).read_bytes(), (
            f"docs/figures/{name} is not what the code draws: make figures, and commit it"
        )
