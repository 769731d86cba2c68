"""The README documents what the code does: its scenario reference and command list are kept in step."""

from __future__ import annotations

import click

from flightsim_cli.cli import main
from flightsim_cli.scenario_schema import scenario_reference_markdown
from tests.conftest import REPO

README = (REPO / "README.md").read_text(encoding="utf-8")


def test_scenario_reference_is_current() -> None:
    assert scenario_reference_markdown() in README, "regenerate the table with scenario_reference_markdown()"


def test_every_command_is_in_the_command_reference() -> None:
    for name in main.list_commands(click.Context(main)):
        assert f"`flightsim {name}" in README, name


def test_the_two_commands_are_there() -> None:
    assert "make demo" in README
    assert "make test" in README
