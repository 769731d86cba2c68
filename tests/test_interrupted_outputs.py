"""An interruption between a command's outputs: the message names which are this run's and which were kept.

Each output is written atomically, one after the other, so Ctrl-C between them leaves this run's first ones
beside the earlier run's others. The message said the folder kept its earlier files; it now says which.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import MINIMAL_SCENARIO, describe, invoke

from flightsim_cli import plotting, sweep_run
from flightsim_cli.atomic_files import OutputsInterrupted


def interrupt(*_args: object, **_kwargs: object) -> None:
    raise KeyboardInterrupt


def test_a_run_stopped_at_its_figure_says_its_log_is_new_and_its_figure_the_earlier(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "s.yaml"
    path.write_text(MINIMAL_SCENARIO, encoding="utf-8")
    out = tmp_path / "out"
    assert invoke("run", path, "-o", out, "-q").exit_code == 0
    name = next(out.glob("*.mcap")).stem
    earlier = {p.name: p.read_bytes() for p in out.iterdir()}
    path.write_text(MINIMAL_SCENARIO.replace("duration: 10 s", "duration: 9 s"), encoding="utf-8")
    monkeypatch.setattr(plotting, "report_figure", interrupt)
    stopped = invoke("run", path, "-o", out, "-q")
    assert stopped.exit_code == 130, describe(stopped)
    log, figure = out / f"{name}.mcap", out / f"{name}.png"
    assert stopped.stderr == (
        f"error: {path}: interrupted while writing outputs: {log} is this run's; {figure} was not written (an "
        "earlier file is kept)\n"
    )
    assert log.read_bytes() != earlier[log.name]
    assert figure.read_bytes() == earlier[figure.name]


def test_a_sweep_stopped_at_its_figure_says_its_tables_are_new(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "base.yaml").write_text(MINIMAL_SCENARIO.replace("duration: 10 s", "duration: 1 s"), encoding="utf-8")
    sweep = tmp_path / "s.yaml"
    sweep.write_text("scenario: base.yaml\nvary: {aircraft.mass: [900 kg, 1000 kg]}\n", encoding="utf-8")
    monkeypatch.setattr(sweep_run, "_figure", interrupt)
    stopped = invoke("sweep", sweep, "-o", tmp_path / "out")
    assert stopped.exit_code == 130, describe(stopped)
    csv, parquet, png = (tmp_path / "out" / f"s.{suffix}" for suffix in ("csv", "parquet", "png"))
    assert stopped.stderr.endswith(
        f"error: {sweep}: interrupted while writing outputs: {csv} and {parquet} are this run's; {png} was not "
        "written (an earlier file is kept)\n"
    )
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["s.csv", "s.parquet"]


@pytest.mark.parametrize(
    ("written", "unwritten", "said"),
    [
        ([], [Path("a"), Path("b")], "no output was replaced (an earlier file is kept)"),
        ([Path("a")], [Path("b"), Path("c")], "a is this run's; b and c were not written (an earlier file is kept)"),
        ([Path("a"), Path("b")], [], "a and b are this run's"),
    ],
)
def test_what_an_interruption_between_outputs_left(written: list[Path], unwritten: list[Path], said: str) -> None:
    assert OutputsInterrupted(written, unwritten).describe() == said
