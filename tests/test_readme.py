"""The README documents what the code does: its scenario reference and command list are kept in step."""

from __future__ import annotations

import math
import re
from pathlib import Path

import click
import pytest

from flightsim_cli.cli import main
from flightsim_cli.readme_blocks import block_parts
from flightsim_cli.scenario_schema import scenario_reference_markdown
from flightsim_cli.validation.readme_tables import TABLES, Table
from flightsim_cli.validation.report import _percent, table_number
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


@pytest.mark.parametrize("table", TABLES, ids=[table.name for table in TABLES])
def test_each_validation_table_is_what_the_code_renders_from_the_committed_references(table: Table) -> None:
    """README.md's fidelity table (what `flightsim validate --table` writes) and validation/README.md's tables."""
    written = table.written(table.readme.read_text(encoding="utf-8"))
    assert written == table.text(), "regenerate them: python -m flightsim_cli.validation.readme_tables --update"


def test_a_drifted_table_is_rewritten_and_one_without_markers_is_refused() -> None:
    table = next(t for t in TABLES if t.name == "replay-fidelity-table")
    text = table.readme.read_text(encoding="utf-8")
    drifted = text.replace(table.written(text), "| case | figure |\n|---|---|\n")
    assert drifted != text
    assert table.updated(drifted) == text
    refused = r"validation/README.md: needs one <!-- replay-fidelity-table:start --> and after it one <!-- replay-"
    for broken in (text.replace(table.end, ""), text.replace(table.start, "") + table.start, text + table.end):
        with pytest.raises(SystemExit, match=refused):
            table.updated(broken)


BLOCK_START, BLOCK_END = "<!-- block:start -->\n", "<!-- block:end -->"
BLOCK_TEXT = f"intro\n{BLOCK_START}old\n{BLOCK_END}\noutro\n"


def test_the_text_between_a_readmes_markers_is_replaced() -> None:
    before, block, after = block_parts(BLOCK_TEXT, BLOCK_START, BLOCK_END, "docs/X.md")
    assert (before, block, after) == ("intro\n", "old\n", "\noutro\n")
    assert before + BLOCK_START + "new\n" + BLOCK_END + after == f"intro\n{BLOCK_START}new\n{BLOCK_END}\noutro\n"


@pytest.mark.parametrize(
    "broken",
    [
        "intro\noutro\n",
        BLOCK_TEXT.replace(BLOCK_START, ""),
        BLOCK_TEXT.replace(BLOCK_END, ""),
        BLOCK_TEXT + BLOCK_START,
        BLOCK_TEXT + BLOCK_END,
        f"intro\n{BLOCK_END}\n{BLOCK_START}outro\n",
    ],
    ids=["no marker", "no start", "no end", "start twice", "end twice", "end before start"],
)
def test_a_block_without_one_start_and_after_it_one_end_is_refused(broken: str) -> None:
    refused = "docs/X.md: needs one <!-- block:start --> and after it one <!-- block:end -->"
    with pytest.raises(SystemExit, match=f"^{re.escape(refused)}$"):
        block_parts(broken, BLOCK_START, BLOCK_END, "docs/X.md")


@pytest.mark.parametrize(
    ("value", "signed", "text"),
    [
        (9999.4, False, "9999"),
        (9999.7, False, "10,000"),  # 4 figures round it to 10,000
        (10_000.0, False, "10,000"),
        (10_049.0, False, "10,050"),
        (20_912.0, False, "20,910"),
        (99_999.0, False, "100,000"),
        (1e5, False, "100,000"),
        (123_456.0, False, "123,500"),
        (1e6, False, "1,000,000"),
        (1.234e20, False, "123,400,000,000,000,000,000"),
        (-9999.4, False, "-9999"),
        (-20_912.0, False, "-20,910"),
        (-1_234_567.0, True, "-1,235,000"),
        (20_912.0, True, "+20,910"),
        (885.14, True, "+885.1"),
        (0.0001234, False, "0.0001234"),
        (math.nan, False, "nan"),
    ],
)
def test_a_table_number_of_10000_or_more_is_written_in_digits_with_separators(
    value: float, signed: bool, text: str
) -> None:
    """At 4 significant figures, as the README's tables write a value (``2.09e+04`` would be ``g``'s)."""
    assert table_number(value, 4, signed=signed) == text


def test_a_percentage_of_10000_or_more_is_written_in_digits_with_separators() -> None:
    assert [_percent(f) for f in (0.1234, 99.96, 123.4, -1e4, math.inf)] == [
        "+12.3%",
        "+10,000%",
        "+12,300%",
        "-1,000,000%",
        "-",
    ]


def test_the_jsbsim_version_the_validation_readme_names_is_the_references() -> None:
    """validation/README.md names the JSBSim version every committed reference was recorded with (1.3.3)."""
    cases = [case for path in shipped_case_paths() for case in load_validation_file(path).cases]
    recorded = {ref.jsbsim_version for mode in ("prediction", "replay") for ref in load_references(cases, mode) if ref}
    named = set(re.findall(r"JSBSim (\d+\.\d+\.\d+)", (REPO / "validation" / "README.md").read_text(encoding="utf-8")))
    assert named == recorded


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
