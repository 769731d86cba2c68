"""Shared test fixtures: paths of the repository and the shipped scenarios, and a scenario writer."""

from __future__ import annotations

import textwrap
from collections.abc import Callable
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SCENARIOS = REPO / "scenarios"
MCAP_CHECK = REPO.parent / "shared" / "tools" / "mcap-check"

MINIMAL_SCENARIO = """\
name: minimal
duration: 10 s
dt: 0.01 s
aircraft:
  mass: 1000 kg
  wing_area: 16 m^2
  lift_coefficient: 0.4
  drag_coefficient: 0.04
  frontal_area: 16 m^2
initial:
  altitude: 1000 m
  speed: 50 m/s
"""


@pytest.fixture
def write_scenario(tmp_path: Path) -> Callable[[str, str], Path]:
    """Write YAML text (dedented) to ``tmp_path/NAME.yaml`` and return its path."""

    def write(text: str, name: str = "scenario") -> Path:
        path = tmp_path / f"{name}.yaml"
        path.write_text(textwrap.dedent(text), encoding="utf-8")
        return path

    return write
