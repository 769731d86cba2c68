"""flightsim sweep: sweep files, their expansion, the table against closed forms and single runs, bad input."""

from __future__ import annotations

import contextlib
import csv
import io
import json
import logging
import math
import os
import signal
import socket
import subprocess
import sys
import textwrap
import threading
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow.parquet as pq
import pytest
from conftest import SCENARIOS, describe, foxglove_check, invoke

from flightsim_cli import limits, sweep_run
from flightsim_cli import sweep as sweep_module
from flightsim_cli.core import simulation
from flightsim_cli.limits import DEFAULT_LIMITS
from flightsim_cli.sweep import CHUNK_RUNS, FIGURES, SweepTable, build_all, built_scenarios, raise_failures
from flightsim_cli.sweep_file import expand, load_sweep, parse_field_path, si_value
from flightsim_cli.sweep_logs import chosen_runs, parse_logs

# Thrust on a body without lift, drag or gravity: V(t) = V0 + T t / m along the heading (Newton's second law).
FREE_FLIGHT = """\
name: free
duration: 10 s
dt: 0.01 s
world: {gravity: 0 m/s^2, atmosphere: constant}
aircraft: {mass: 1000 kg, wing_area: 16 m^2, lift_coefficient: 0, drag_coefficient: 0, frontal_area: 16 m^2}
initial: {altitude: 1000 m, speed: 50 m/s, thrust: 2000 N}
"""

CLIMB = """\
name: base
duration: 20 s
dt: 0.01 s
aircraft: {mass: 850 kg, wing_area: 16 m^2, lift_coefficient: 0.4, drag_coefficient: 0.03, frontal_area: 16 m^2}
initial: {altitude: 1000 m, speed: 50 m/s, thrust: 1500 N}
controls:
  script:
    - {at: 5 s, pitch_rate: 1 deg/s}
    - {at: 10 s, pitch_rate: 0 deg/s}
"""


def write_sweep(folder: Path, sweep: str, base: str = CLIMB, name: str = "sweep") -> Path:
    """The base scenario ``base.yaml`` and the sweep file ``NAME.yaml`` in ``folder``."""
    (folder / "base.yaml").write_text(base, encoding="utf-8")
    path = folder / f"{name}.yaml"
    path.write_text("scenario: base.yaml\n" + textwrap.dedent(sweep), encoding="utf-8")
    return path


def read_csv(path: Path) -> list[dict[str, str]]:
    with path.open(encoding="utf-8", newline="") as stream:
        return list(csv.DictReader(stream))


# --- the file and its expansion ---


@pytest.mark.parametrize(
    ("text", "path"),
    [
        ("aircraft.mass", ("aircraft", "mass")),
        ("controls.script[2].at", ("controls", "script", 2, "at")),
        ("world.wind.turbulence.seed", ("world", "wind", "turbulence", "seed")),
        ("a[0][1]", ("a", 0, 1)),
    ],
)
def test_field_paths_are_read_as_the_scenario_writes_them(text: str, path: tuple[object, ...]) -> None:
    assert parse_field_path(text) == path


@pytest.mark.parametrize("text", ["", "a..b", ".a", "a.", "[0].a", "a[x]", "a b", "a[-1]", "a.0", "a[\uff11]"])
def test_what_is_not_a_field_path(text: str) -> None:
    assert parse_field_path(text) is None


@pytest.mark.parametrize(
    ("value", "path", "si"),
    [
        ("840 kg", ("aircraft", "mass"), 840.0),
        ("100 kt", ("initial", "speed"), 100 * 1852 / 3600),
        ("10 deg", ("initial", "heading"), math.radians(10)),
        ("3000 ft", ("initial", "altitude"), 3000 * 0.3048),
        (64.5, ("world", "origin", "latitude_deg"), 64.5),
        ("1.5 rad", ("world", "origin", "latitude_deg"), math.degrees(1.5)),
        ("isa", ("world", "atmosphere"), "isa"),
        (7, ("world", "wind", "turbulence", "seed"), 7),
    ],
)
def test_a_table_holds_si_values(value: object, path: tuple[str, ...], si: object) -> None:
    result = si_value(value, path)
    assert result == pytest.approx(si, rel=1e-15) if isinstance(si, float) else result == si


def test_grid_axes_form_a_product_first_axis_slowest(tmp_path: Path) -> None:
    path = write_sweep(tmp_path, "vary:\n  aircraft.mass: [800 kg, 900 kg]\n  initial.thrust: [1000 N, 1500 N, 2 kN]\n")
    runs = expand(load_sweep(path))
    assert runs.columns == ((800.0,) * 3 + (900.0,) * 3, (1000.0, 1500.0, 2000.0) * 2)
    assert runs.inserted[4] == ("900 kg", "1500 N")


def test_draws_are_within_their_distributions_and_repeat_with_the_seed(tmp_path: Path) -> None:
    sweep = """\
        samples: 400
        seed: 7
        vary:
          initial.speed: [45 m/s, 47 m/s]
          aircraft.mass: {uniform: [840 kg, 866 kg]}
          controls.script[1].at: {normal: {mean: 10 s, sd: 0.5 s}}
          world.atmosphere: {choice: [isa, constant]}
          integrator: {choice: [rk4, semi-implicit-euler]}
          dt: {integers: [1, 3]}
    """
    runs = expand(load_sweep(write_sweep(tmp_path, sweep)))
    speed, mass, at, atmosphere, _, dt = (np.array(column, dtype=object) for column in runs.columns)
    assert len(speed) == 800
    assert set(speed[:400]) == {45.0}  # a grid point's draws are together
    assert set(speed[400:]) == {47.0}
    assert min(mass) >= 840.0
    assert max(mass) <= 866.0
    assert abs(np.mean(at.astype(float)) - 10.0) < 4 * 0.5 / math.sqrt(800)  # within 4 standard errors
    assert abs(np.std(at.astype(float)) - 0.5) < 0.05
    assert set(atmosphere) == {"isa", "constant"}
    assert set(dt) == {1, 2, 3}  # both ends included
    again = expand(load_sweep(write_sweep(tmp_path, sweep)))
    assert again.columns == runs.columns
    other = expand(load_sweep(write_sweep(tmp_path, sweep.replace("seed: 7", "seed: 8"))))
    assert other.columns[1] != runs.columns[1]


def test_a_run_changes_only_its_copy_of_the_base(tmp_path: Path) -> None:
    runs = expand(load_sweep(write_sweep(tmp_path, "vary:\n  controls.script[1].at: [8 s, 9 s]\n")))
    base = runs.plan.base.data
    assert runs.document(1).data["controls"]["script"][1]["at"] == "9 s"
    assert base["controls"]["script"][1]["at"] == "10 s"
    assert runs.document(1).data["aircraft"] is base["aircraft"]  # what does not change is shared


# --- the table: closed forms, single runs, files read back ---


def test_a_mass_grid_gives_the_closed_form_speed_of_free_thrust(tmp_path: Path) -> None:
    masses = [500.0, 800.0, 1000.0, 2500.0]
    path = write_sweep(tmp_path, f"vary:\n  aircraft.mass: {[f'{m} kg' for m in masses]}\n", FREE_FLIGHT)
    result = invoke("sweep", path, "-o", tmp_path / "out", "--no-plot")
    assert result.exit_code == 0, describe(result)
    rows = read_csv(tmp_path / "out" / "sweep.csv")
    assert [float(row["aircraft.mass"]) for row in rows] == masses
    for row, mass in zip(rows, masses, strict=True):
        assert float(row["final_speed_mps"]) == pytest.approx(50.0 + 2000.0 * 10.0 / mass, rel=1e-12)
        assert row["termination"] == "duration"


def test_a_row_is_the_summary_of_the_single_run_of_its_scenario(tmp_path: Path) -> None:
    sweep = (
        "samples: 5\nseed: 3\nvary:\n  aircraft.mass: {uniform: [840 kg, 866 kg]}\n  initial.speed: [45 m/s, 48 m/s]\n"
    )
    path = write_sweep(tmp_path, sweep)
    row = row_of_single_run(tmp_path, path, 7)
    assert float(row["initial.speed"]) == 48.0
    foxglove_check(tmp_path / "out" / "sweep-runs" / "sweep-7.mcap")


def row_of_single_run(tmp_path: Path, path: Path, run: int) -> dict[str, str]:
    """Sweep ``path`` into ``tmp_path/out`` with run ``run``'s log; check that its row is what ``flightsim run``
    of that run's own file says (figures to 1e-9, the log to the byte), and return the row."""
    out = tmp_path / "out"
    result = invoke("sweep", path, "-o", out, "--logs", str(run), "--no-plot")
    assert result.exit_code == 0, describe(result)
    row = read_csv(out / "sweep.csv")[run]
    single = out / "sweep-runs" / f"sweep-{run}.yaml"
    summary = tmp_path / "single.json"
    result = invoke("run", single, "-o", tmp_path / "single", "--summary-json", summary, "-q")
    assert result.exit_code == 0, describe(result)
    figures = json.loads(summary.read_text())["runs"][0]
    for name in FIGURES:
        expected = figures[name]
        if isinstance(expected, float):
            assert float(row[name]) == pytest.approx(expected, rel=1e-9), name
        else:
            assert row[name] == ("" if expected is None else str(expected)), name
    log = f"sweep-{run}.mcap"
    assert (tmp_path / "single" / log).read_bytes() == (out / "sweep-runs" / log).read_bytes()
    return row


JSBSIM_BASE = """\
name: base
duration: 10 s
dt: 0.01 s
model: jsbsim
world: {atmosphere: isa}
aircraft: {preset: c172p}
initial: {altitude: 3000 ft, speed: 95 kt, heading: 0 deg, trim: level}
controls:
  script:
    - {at: 2 s, thrust: 1200 N}
"""


def test_a_sweep_of_a_jsbsim_base_flies_each_run_with_jsbsim_as_run_does(tmp_path: Path) -> None:
    path = write_sweep(tmp_path, "vary:\n  aircraft.mass: [900 kg, 1100 kg]\n", JSBSIM_BASE)
    row = row_of_single_run(tmp_path, path, 1)
    rows = read_csv(tmp_path / "out" / "sweep.csv")
    assert [r["model"] for r in rows] == ["jsbsim", "jsbsim"]
    assert rows[1] == row
    # the same thrust lifts the lighter aircraft more: (T - D) V / W, W 20% less
    assert float(rows[0]["max_climb_rate_mps"]) > float(rows[1]["max_climb_rate_mps"]) > 0.0


@pytest.mark.parametrize(
    ("vary", "start", "end"),
    [
        (
            "initial.speed: [95 kt, 150 kt]",
            "vary.initial.speed: run 1 (initial.speed = '150 kt'): ",
            "base.yaml:7: initial.trim: model jsbsim: JSBSim's straight and level trim failed "
            "(JSBSim: udot doesn't appear to be trimmable)",
        ),
        (
            "aircraft.mass: [1 kg, 900 kg]",
            "vary.aircraft.mass: run 0 (aircraft.mass = '1 kg'): ",
            "base.yaml:6: aircraft.mass: model jsbsim: JSBSim cannot load 1.0 kg by payload: the aircraft weighs "
            "852.8 kg as loaded and payload cannot be negative",
        ),
    ],
    ids=["a speed JSBSim cannot trim at", "a mass JSBSim cannot load"],
)
def test_a_run_jsbsim_refuses_is_refused_at_its_vary_line(tmp_path: Path, vary: str, start: str, end: str) -> None:
    path = write_sweep(tmp_path, f"vary:\n  {vary}\n", JSBSIM_BASE)
    result = invoke("sweep", path, "-o", tmp_path / "out")
    assert result.exit_code == 2, describe(result)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith(f"{path}:3: {start}")
    assert lines[0].endswith(end)
    assert not (tmp_path / "out").exists()


HEADING_HELD = CLIMB.replace(
    "    - {at: 10 s, pitch_rate: 0 deg/s}\n", "    - {at: 10 s, hold: {bank: {heading: 90 deg}}}\n"
)


def test_a_heading_hold_refused_to_the_paper_model_of_a_varied_model_advises_the_sweep_file(tmp_path: Path) -> None:
    # it advised "use model: point-mass", which the base scenario already said: the sweep's entry chose paper
    point_mass = HEADING_HELD.replace("aircraft: {mass", "model: {name: point-mass}\naircraft: {preset: c172p, mass")
    path = write_sweep(tmp_path, "vary:\n  model.name: [point-mass, paper]\n", point_mass)
    result = invoke("sweep", path, "-o", tmp_path / "out")
    assert result.exit_code == 2, describe(result)
    assert result.stderr == (
        f"{path}:3: vary.model.name: run 1 (model.name = 'paper'): {tmp_path / 'base.yaml'}:10: "
        "controls.script[1].hold.bank.heading: the paper's model cannot hold a heading: it has no yaw (vary "
        "model.name to point-mass only, or remove the heading hold)\n"
    )
    assert not (tmp_path / "out").exists()
    paper = write_sweep(tmp_path, "vary:\n  aircraft.mass: [800 kg, 900 kg]\n", HEADING_HELD)
    result = invoke("sweep", paper, "-o", tmp_path / "out")  # the base's own model: the base's own problem
    assert result.exit_code == 2, describe(result)
    assert result.stderr.endswith("it has no yaw (use model: point-mass)\n"), result.stderr


def test_csv_and_parquet_hold_the_same_table_and_repeat_to_the_byte(tmp_path: Path) -> None:
    sweep = (
        "samples: 6\nvary:\n  aircraft.mass: {normal: {mean: 850 kg, sd: 10 kg}}\n  world.atmosphere: [isa, constant]\n"
    )
    path = write_sweep(tmp_path, sweep)
    outputs = []
    for folder in ("a", "b"):
        result = invoke("sweep", path, "-o", tmp_path / folder)
        assert result.exit_code == 0, describe(result)
        outputs.append([(tmp_path / folder / f"sweep.{suffix}").read_bytes() for suffix in ("csv", "parquet", "png")])
    assert outputs[0] == outputs[1]
    rows = read_csv(tmp_path / "a" / "sweep.csv")
    table = pq.read_table(tmp_path / "a" / "sweep.parquet").to_pydict()
    assert table["run"] == list(range(12))
    assert table["world.atmosphere"] == [row["world.atmosphere"] for row in rows] == ["isa"] * 6 + ["constant"] * 6
    assert table["final_altitude_m"] == [float(row["final_altitude_m"]) for row in rows]
    assert table["aircraft.mass"] == [float(row["aircraft.mass"]) for row in rows]
    assert table["ground_contact_time_s"] == [None] * 12


def test_a_diverging_run_is_a_row_and_the_sweep_goes_on(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    flown = sweep_module.flown_summary

    def diverge_heavy(scenario: object) -> object:
        if scenario.aircraft.mass_kg > 850.0:  # type: ignore[attr-defined]
            raise sweep_module.SimulationDivergedError(1.0, {"altitude_m": math.inf})
        return flown(scenario)  # type: ignore[arg-type]

    monkeypatch.setattr(sweep_module, "flown_summary", diverge_heavy)
    path = write_sweep(tmp_path, "vary:\n  aircraft.mass: [800 kg, 900 kg]\n")
    result = invoke("sweep", path, "-o", tmp_path / "out", "--no-plot")
    assert result.exit_code == 0, describe(result)
    rows = read_csv(tmp_path / "out" / "sweep.csv")
    assert [row["termination"] for row in rows] == ["duration", "diverged"]
    assert [row["model"] for row in rows] == ["paper", "paper"]  # a diverged row still says which model flew
    assert rows[1]["final_altitude_m"] == ""
    assert f"{path}: 2 runs (1 diverged, 1 flew the duration)\n" in result.stdout


def test_the_progress_bar_on_a_terminal_ends_its_line_and_shows_the_cursor_again(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """It hid the terminal's cursor and never showed it again, and the summary followed the bar on its line."""

    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True

    terminal = Terminal()
    monkeypatch.setattr(sweep_run.sys, "stderr", terminal)
    with sweep_run._progress(3, quiet=False) as update:
        assert update is not None
        update(3)
    assert terminal.getvalue().endswith("runs  [####################################]  100%\x1b[?25h\n")
    with sweep_run._progress(3, quiet=True) as update:
        assert update is None


def test_a_sweep_of_one_run_says_1_run(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def diverge(_scenario: object) -> object:
        raise sweep_module.SimulationDivergedError(1.0, {"altitude_m": math.inf})

    monkeypatch.setattr(sweep_module, "flown_summary", diverge)
    path = write_sweep(tmp_path, "vary:\n  aircraft.mass: [900 kg]\n")
    result = invoke("sweep", path, "-o", tmp_path / "out", "--no-plot")
    assert result.exit_code == 0, describe(result)
    assert result.stdout.splitlines()[0] == f"{path}: 1 run (1 diverged)"  # it read '1 runs'


def test_runs_fly_without_logs_and_only_logged_runs_are_checked_with_theirs(tmp_path: Path) -> None:
    base = FREE_FLIGHT.replace("duration: 10 s", "duration: 3000 s") + "outputs: {log_rate: 100 Hz}\n"
    (tmp_path / "alone.yaml").write_text(base, encoding="utf-8")
    alone = invoke("check", tmp_path / "alone.yaml")
    assert alone.exit_code == 2, describe(alone)  # its log of 300,001 samples is past the memory limit
    assert "outputs.log_rate: the run would need about" in alone.stderr
    path = write_sweep(tmp_path, "vary:\n  aircraft.mass: [1000 kg, 2000 kg]\n", base)
    result = invoke("sweep", path, "-o", tmp_path / "out", "--no-plot")
    assert result.exit_code == 0, describe(result)
    speeds = [float(row["final_speed_mps"]) for row in read_csv(tmp_path / "out" / "sweep.csv")]
    assert speeds == pytest.approx([50.0 + 2000.0 * 3000.0 / m for m in (1000.0, 2000.0)], rel=1e-12)
    logged = invoke("sweep", path, "-o", tmp_path / "logged", "--logs", "1")
    assert logged.exit_code == 2, describe(logged)
    assert logged.stderr.startswith(f"{path}:3: vary.aircraft.mass: run 1 (aircraft.mass = '2000 kg'): ")
    assert "outputs.log_rate: the run would need about" in logged.stderr
    assert not (tmp_path / "logged").exists()


def interrupted_in_second_chunk() -> Callable[[object], object]:
    """The sweep's ``fly``, raising Ctrl-C's ``KeyboardInterrupt`` at the second chunk's fourth run."""
    flown = sweep_module.fly
    calls = []

    def fly(scenario: object) -> object:
        calls.append(1)
        if len(calls) == CHUNK_RUNS + 3:
            raise KeyboardInterrupt
        return flown(scenario)  # type: ignore[arg-type]

    return fly


def test_ctrl_c_keeps_the_finished_chunks(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(sweep_module, "fly", interrupted_in_second_chunk())
    sweep_stopped_in_second_chunk(tmp_path)


def test_ctrl_c_before_any_run_finished_writes_no_tables(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """It wrote NAME.partial.csv and .parquet of a header alone, saying they kept the finished runs (fuzzing)."""

    def interrupt(_scenario: object) -> object:
        raise KeyboardInterrupt

    monkeypatch.setattr(sweep_module, "fly", interrupt)
    base = FREE_FLIGHT.replace("duration: 10 s", "duration: 0.2 s")
    path = write_sweep(tmp_path, "samples: 3\nvary:\n  aircraft.mass: {uniform: [800 kg, 900 kg]}\n", base)
    out = tmp_path / "out"
    result = invoke("sweep", path, "-o", out)
    assert result.exit_code == 130, describe(result)
    assert result.stderr == f"error: {path}: interrupted before any of the 3 runs finished; nothing written\n"
    assert not out.exists() or list(out.iterdir()) == []


def test_ctrl_c_while_the_runs_are_built_says_nothing_was_written(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Building a large sweep's runs takes seconds: a Ctrl-C then said only 'error: interrupted' (fuzzing)."""

    def interrupt(*_: object, **__: object) -> object:
        raise KeyboardInterrupt

    monkeypatch.setattr(sweep_module, "build_chunk", interrupt)
    path = write_sweep(tmp_path, "samples: 3\nvary:\n  aircraft.mass: {uniform: [800 kg, 900 kg]}\n", FREE_FLIGHT)
    result = invoke("sweep", path, "-o", tmp_path / "out")
    assert result.exit_code == 130, describe(result)
    assert result.stderr == f"error: {path}: interrupted before any of the 3 runs finished; nothing written\n"
    assert not (tmp_path / "out").exists()


def test_ctrl_c_inside_a_flight_stops_the_sweep_not_the_flight_alone(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # A Ctrl-C that lands in the compiled loop ends that flight as "interrupted" (a partial run's summary); the
    # sweep once took it as the run's row and flew on to exit 0. It must stop the sweep as any Ctrl-C does.
    flights = []
    fly_steps = simulation._Flight.fly

    def interrupted_in_second_chunk(flight: object, first: int, last: int) -> int:
        flights.append(1)
        if len(flights) == CHUNK_RUNS + 3:
            raise KeyboardInterrupt
        return fly_steps(flight, first, last)  # type: ignore[arg-type]

    monkeypatch.setattr(simulation._Flight, "fly", interrupted_in_second_chunk)
    sweep_stopped_in_second_chunk(tmp_path)


def test_logs_asked_of_runs_whose_scenario_writes_none_are_noted(tmp_path: Path) -> None:
    """``--logs`` of a base with ``outputs.log: false`` wrote the runs' scenario files and no log, saying nothing."""
    base = FREE_FLIGHT.replace("duration: 10 s", "duration: 0.2 s") + "outputs: {log: false}\n"
    path = write_sweep(tmp_path, "vary:\n  aircraft.mass: [800 kg, 900 kg]\n", base)
    out = tmp_path / "out"
    result = invoke("sweep", path, "-o", out, "--logs", "0,1", "--no-plot")
    assert result.exit_code == 0, describe(result)
    assert result.stderr == (
        f"note: {path}: --logs run 0, 1: the scenario says outputs.log: false, so only its scenario file is written\n"
    )
    assert sorted(p.name for p in (out / "sweep-runs").iterdir()) == ["sweep-0.yaml", "sweep-1.yaml"]


def test_a_complete_sweep_removes_the_partial_tables_a_stopped_one_of_its_name_left(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """They stayed beside the complete tables, outdated (a helper's fuzzing); ``run`` removes its partial log alike."""
    with monkeypatch.context() as patched:
        patched.setattr(sweep_module, "fly", interrupted_in_second_chunk())
        sweep_stopped_in_second_chunk(tmp_path)
    out = tmp_path / "out"
    (out / "other.partial.csv").write_text("another sweep's\n", encoding="utf-8")
    result = invoke("sweep", tmp_path / "sweep.yaml", "-o", out, "--no-plot")
    assert result.exit_code == 0, describe(result)
    assert sorted(p.name for p in out.iterdir()) == ["other.partial.csv", "sweep.csv", "sweep.parquet"]
    assert len(read_csv(out / "sweep.csv")) == 100


def sweep_stopped_in_second_chunk(tmp_path: Path) -> None:
    """Sweep 100 short runs, whose Ctrl-C (patched in by the caller) comes in the second chunk's fourth run.

    It must exit 130 with one line, keep the first chunk's rows (whole flights) in the partial tables, and write
    no complete table.
    """
    base = FREE_FLIGHT.replace("duration: 10 s", "duration: 0.2 s")
    path = write_sweep(tmp_path, "samples: 100\nvary:\n  aircraft.mass: {uniform: [800 kg, 900 kg]}\n", base)
    out = tmp_path / "out"
    result = invoke("sweep", path, "-o", out)
    assert result.exit_code == 130, describe(result)
    assert f"after {CHUNK_RUNS} of 100 runs" in result.stderr
    rows = read_csv(out / "sweep.partial.csv")
    assert [int(row["run"]) for row in rows] == list(range(CHUNK_RUNS))
    assert {row["termination"] for row in rows} == {"duration"}
    assert pq.read_table(out / "sweep.partial.parquet").num_rows == CHUNK_RUNS
    assert not (out / "sweep.csv").exists()


# --- bad input: one line at the sweep file's line, exit 2, nothing written ---

BAD_SWEEPS = [
    (
        "a field the base lacks",
        "vary:\n  aircraft.mas: [1 kg]\n",
        3,
        "aircraft.mas: unknown field; did you mean 'mass'?",
    ),
    ("a misspelt section", "vary:\n  aircraf.mass: [1 kg]\n", 3, "aircraf: unknown field; did you mean 'aircraft'?"),
    (
        "a misspelt section beside another entry",  # the section only that entry writes: its line, not vary:'s
        "vary:\n  initial.speed: [50 m/s]\n  aircraf.mass: [1 kg]\n",
        4,
        "vary.aircraf.mass: run 0 (initial.speed = '50 m/s', aircraf.mass = '1 kg'): ",
    ),
    (
        "a value on the way",
        "vary:\n  initial.speed.x: [1 kg]\n",
        3,
        "initial.speed is a value ('50 m/s'), not a mapping",
    ),
    ("a list item beyond the list", "vary:\n  controls.script[5].at: [1 s]\n", 3, "controls.script has 2 items"),
    ("not a path", "vary:\n  a..b: [1]\n", 3, "not a field path"),
    ("a value of the wrong kind", "vary:\n  initial.speed: [45 m/s, 50 kg]\n", 3, "'50 kg' is not a speed"),
    ("uniform across kinds", "samples: 2\nvary:\n  aircraft.mass: {uniform: [1 kg, 2 m]}\n", 4, "one kind of quantity"),
    ("uniform reversed", "samples: 2\nvary:\n  aircraft.mass: {uniform: [2 kg, 1 kg]}\n", 4, "needs low < high"),
    (
        "uniform wider than the largest float",
        "samples: 2\nvary:\n  initial.thrust: {uniform: [-1e308 N, 1e308 N]}\n",
        4,
        "uniform's range from '-1e308 N' to '1e308 N' is wider than the largest float",
    ),
    ("normal without sd", "samples: 2\nvary:\n  aircraft.mass: {normal: {mean: 1 kg}}\n", 4, "normal takes {mean"),
    ("a negative sd", "samples: 2\nvary:\n  aircraft.mass: {normal: {mean: 1 kg, sd: -1 kg}}\n", 4, "not be negative"),
    (  # its draws of inf were refused as runs: "cannot read 'inf kg' as a quantity: write a number and a unit"
        "normal past the largest float",
        "samples: 2\nvary:\n  aircraft.mass: {normal: {mean: 1.7e308 kg, sd: 1e307 kg}}\n",
        4,
        "normal of mean '1.7e308 kg' and sd '1e307 kg' draws past the largest float (within 10 sd of the mean)",
    ),
    ("integers of floats", "samples: 2\nvary:\n  dt: {integers: [1, 2.5]}\n", 4, "whole numbers"),
    ("an unknown distribution", "samples: 2\nvary:\n  aircraft.mass: {gauss: 1}\n", 4, "one distribution: uniform"),
    ("samples without draws", "samples: 3\nvary:\n  aircraft.mass: [1 kg]\n", 2, "samples has nothing to count"),
    ("draws without samples", "vary:\n  aircraft.mass: {uniform: [1 kg, 2 kg]}\n", 2, "samples: N"),
    ("no vary", "samples: 3\n", 1, "vary: is required"),
    ("an unknown key", "vari:\n  aircraft.mass: [1 kg]\n", 2, "vari: unknown field; did you mean 'vary'?"),
    ("a bad name", "name: ../x\nvary:\n  aircraft.mass: [1 kg]\n", 2, "name:"),
    (
        "an item of a section the base lacks",
        "vary:\n  world.wind.layers[0].speed: [1 m/s]\n",
        3,
        "there is no world.wind.layers list to take item 0 of in base.yaml",
    ),
    (
        "integers past int64",
        "samples: 2\nvary:\n  world.wind.turbulence.seed: {integers: [0, 100000000000000000000]}\n",
        4,
        "integers draws 64-bit integers: [low, high] within +-9.22e+18",
    ),
    (
        "a speed drawn in kilograms",
        "samples: 2\nvary:\n  initial.speed: {uniform: [45 kg, 50 kg]}\n",
        4,
        " kg' is not a speed (expected a unit convertible to m/s",
    ),
    (
        "a duration drawn in kilometres",
        "samples: 2\nvary:\n  duration: {normal: {mean: 30 km, sd: 1 km}}\n",
        4,
        " m' is not a time (expected a unit convertible to s",
    ),
    (
        "a section, then a field inside it",  # was a traceback
        "vary:\n  initial: [{altitude: 1 m}]\n  initial.speed: [1 m/s]\n",
        4,
        "vary.initial.speed: overlaps 'initial': one is inside the other, and one would undo the other",
    ),
    (
        "a field, then the section around it",  # undid the field silently, its column kept
        "vary:\n  initial.speed: [1 m/s]\n  initial: [{altitude: 1 m}]\n",
        4,
        "vary.initial: overlaps 'initial.speed'",
    ),
    (
        "the model, whose column is the table's figure",  # the CSV had two model columns, the Parquet one
        "vary:\n  model: [paper, point-mass]\n",
        3,
        "vary.model: its column would have the name of the table's figure 'model': vary model.name",
    ),
    ("an empty name", "name: ''\nvary:\n  aircraft.mass: [1 kg]\n", 2, "name: '' must not be empty"),  # wrote .csv
    (
        "a heading grid in degrees without a unit",  # flew 180 rad
        "vary:\n  initial.heading: [90 deg, 180]\n",
        3,
        "run 1 (initial.heading = 180): ",
    ),
    (
        "a heading drawn in degrees without a unit",
        "samples: 3\nvary:\n  initial.heading: {uniform: [0, 360]}\n",
        4,
        " rad is more than a turn (6.28319 rad either way): write the unit, e.g. '",
    ),
    (
        "a temperature deviation drawn in degC",  # read "expected a number or a quantity with a unit, got the string"
        "samples: 2\nvary:\n  world.temperature_deviation: {uniform: [-5 degC, 5 degC]}\n",
        4,
        "vary.world.temperature_deviation.uniform[0]: '-5 degC' is not a temperature difference "
        "(expected a unit convertible to K, e.g. '15 K')",
    ),
    (
        "a latitude in degrees drawn in metres",
        "samples: 2\nvary:\n  world.origin.latitude_deg: {uniform: [5 m, 6 m]}\n",
        4,
        "vary.world.origin.latitude_deg.uniform[0]: '5 m' is not an angle "
        "(expected a unit convertible to rad, e.g. '10 deg')",
    ),
    (
        "a choice of null",  # the run read "(initial.speed = None)"
        "samples: 1\nvary:\n  initial.speed: {choice: [null]}\n",
        4,
        "vary.initial.speed: run 0 (initial.speed = null): ",
    ),
    (
        "a grid of mappings",  # no value for its column
        "vary:\n  world.wind: [{speed: 5 m/s}, {speed: 10 m/s}]\n",
        3,
        "vary.world.wind[0]: a grid value must be one value, got a mapping",
    ),
    (
        "a choice of mappings",  # was taken, and its column held Python's repr of the mapping
        "samples: 2\nvary:\n  world.wind: {choice: [{speed: 5 m/s}, {speed: 10 m/s}]}\n",
        4,
        "vary.world.wind.choice[0]: a choice's value must be one value, got a mapping",
    ),
    (
        "a mass drawn negative",
        "samples: 20\nvary:\n  aircraft.mass: {normal: {mean: 10 kg, sd: 100 kg}}\n",
        4,
        "base.yaml:4: aircraft.mass: must be greater than 0 kg",
    ),
]


def test_headings_drawn_with_a_unit_fly_beyond_a_turn(tmp_path: Path) -> None:
    """A draw goes in as its SI text ('12.3 rad'): a unit, so it is any angle, as the values written with one."""
    path = write_sweep(tmp_path, "samples: 2\nvary:\n  initial.heading: {uniform: [400 deg, 720 deg]}\n")
    result = invoke("sweep", path, "-o", tmp_path / "out")
    assert result.exit_code == 0, describe(result)


@pytest.mark.parametrize(("sweep", "line", "message"), [row[1:] for row in BAD_SWEEPS], ids=[r[0] for r in BAD_SWEEPS])
def test_bad_sweeps_are_refused_at_their_line(tmp_path: Path, sweep: str, line: int, message: str) -> None:
    path = write_sweep(tmp_path, sweep)
    result = invoke("sweep", path, "-o", tmp_path / "out")
    assert result.exit_code == 2, describe(result)
    assert any(row.startswith(f"{path}:{line}: ") and message in row for row in result.stderr.splitlines()), (
        result.stderr
    )
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("file_name", "text", "message"),
    [
        ("sweep.yaml", "scenario: ''\nvary: {aircraft.mass: [1 kg]}\n", "sweep.yaml:1: scenario: must name the base"),
        ("con.yaml", "scenario: base.yaml\nvary: {aircraft.mass: [1 kg]}\n", "con.yaml:1: 'con' (the sweep file's"),
        (".hidden.yaml", "scenario: base.yaml\nvary: {aircraft.mass: [1 kg]}\n", "must not start with '.'"),
        ("sweep.yaml", "scenario: long.txt\nvary: {aircraft.mass: [1 kg]}\n", "the file is a value ('xxxxxxxxx"),
    ],
)
def test_a_sweep_file_of_its_own_kind_of_wrong_is_one_line(
    tmp_path: Path, file_name: str, text: str, message: str
) -> None:
    (tmp_path / "base.yaml").write_text(CLIMB, encoding="utf-8")
    (tmp_path / "long.txt").write_text("x" * 5000, encoding="utf-8")  # a YAML scalar, not a scenario
    path = tmp_path / file_name
    path.write_text(text, encoding="utf-8")
    result = invoke("sweep", path, "-o", tmp_path / "out")
    assert result.exit_code == 2, describe(result)
    assert message in result.stderr
    assert len(result.stderr) < 300  # the long base is cut in the message
    assert "Traceback" not in result.stderr
    assert not (tmp_path / "out").exists()


def test_whole_numbers_past_int64_are_text_in_the_parquet_table_as_in_the_csv(tmp_path: Path) -> None:
    huge = 10**23  # a mass the loader takes; its column cannot be int64
    path = write_sweep(tmp_path, f"vary:\n  aircraft.mass: [{huge}, 1000]\n", FREE_FLIGHT)
    result = invoke("sweep", path, "-o", tmp_path / "out", "--no-plot")
    assert result.exit_code == 0, describe(result)
    assert [row["aircraft.mass"] for row in read_csv(tmp_path / "out" / "sweep.csv")] == [str(huge), "1000"]
    table = pq.read_table(tmp_path / "out" / "sweep.parquet")
    assert table.column("aircraft.mass").to_pylist() == [str(huge), "1000"]
    assert table.column("final_speed_mps").to_pylist()[1] == pytest.approx(50.0 + 2000.0 * 10.0 / 1000.0)


def test_seeds_beyond_the_largest_float_are_drawn_chosen_and_matched(tmp_path: Path) -> None:
    """A grid of whole numbers past any float (seeds): the figure passes them over, --logs compares them exactly."""
    huge = 10**400
    base = FREE_FLIGHT.replace("world: {", "world: {wind: {turbulence: {severity: light}}, ")
    path = write_sweep(tmp_path, f"vary:\n  world.wind.turbulence.seed: [1, {huge}]\n", base)
    logs = f"max:world.wind.turbulence.seed,world.wind.turbulence.seed={huge},min:world.wind.turbulence.seed"
    result = invoke("sweep", path, "-o", tmp_path / "out", "--logs", logs)
    assert result.exit_code == 0, describe(result)
    assert [row["world.wind.turbulence.seed"] for row in read_csv(tmp_path / "out" / "sweep.csv")] == ["1", str(huge)]
    assert (tmp_path / "out" / "sweep.png").is_file()
    assert logged_runs(tmp_path / "out" / "sweep-runs") == [0, 1]
    assert f"sweep-1.mcap\n  {tmp_path / 'out' / 'sweep-runs' / 'sweep-0.mcap'}" in result.stdout  # max first


def flights_forbidden(monkeypatch: pytest.MonkeyPatch) -> None:
    """Make any flight of a sweep fail the test: what is refused must be refused before the runs fly."""

    def never(*_: object) -> None:
        raise AssertionError("a run flew")

    monkeypatch.setattr(sweep_module, "fly", never)


@pytest.mark.parametrize(
    ("sweep_name", "base", "options", "replaced"),
    [
        ("x.csv", "base.yaml", [], "{dir}/x.csv"),  # the table over the sweep file
        ("x.yaml", "x-runs/x-0.yaml", ["--logs", "0"], "{dir}/x-runs/x-0.yaml"),  # run 0's file over the base
        ("x.yaml", "base.yaml", ["--logs", "max:final_altitude_m"], "{dir}/x-runs/x-0.yaml"),  # over the sweep file
    ],
    ids=["table-over-sweep-file", "run-file-over-base", "chosen-run-file-over-sweep-file"],
)
def test_an_output_over_the_sweeps_own_input_is_refused(
    tmp_path: Path, sweep_name: str, base: str, options: list[str], replaced: str
) -> None:
    """Each was replaced, exit 0: a table named as the sweep file, a run's scenario file over the base or the sweep."""
    (tmp_path / "x-runs").mkdir()
    (tmp_path / base).write_text(CLIMB, encoding="utf-8")
    sweep = tmp_path / (sweep_name if "x-runs" in base or options == [] else "x-runs/x-0.yaml")
    grid = "vary:\n  controls.script[1].at: [11 s, 12 s]\n"  # run 0 climbs longest: max:final_altitude_m
    sweep.write_text(f"name: x\nscenario: {'../' if sweep.parent.name == 'x-runs' else ''}{base}\n{grid}", "utf-8")
    inputs = {path: path.read_bytes() for path in tmp_path.rglob("*") if path.is_file()}
    result = invoke("sweep", sweep, "-o", tmp_path, "--no-plot", "-q", *options)
    assert result.exit_code == 2, describe(result)
    assert f"{replaced.format(dir=tmp_path)}: is an input of this command" in result.stderr, result.stderr
    assert all(path.read_bytes() == text for path, text in inputs.items())


@pytest.mark.parametrize(
    ("setup", "args", "message"),
    [
        (lambda d: (d / "f").write_text(""), ["-o", "{d}/f/sub"], "{d}/f/sub: is inside {d}/f, which is not a folder"),
        (lambda _: None, ["-o", "/dev/null"], "/dev/null: is not a folder"),
        (
            lambda d: (
                (d / "out" / "sweep-runs").mkdir(parents=True) or (d / "out" / "sweep-runs" / "sweep-1.mcap").mkdir()
            ),
            ["-o", "{d}/out", "--logs", "1"],
            "--logs '1': {d}/out/sweep-runs/sweep-1.mcap: is a folder",
        ),
        (
            lambda d: (d / "out").mkdir() or (d / "out" / "sweep-runs").write_text(""),
            ["-o", "{d}/out", "--logs", "1"],
            "--logs '1': {d}/out/sweep-runs is not a folder",
        ),
    ],
    ids=["under a file", "a device", "a log that is a folder", "runs folder that is a file"],
)
def test_outputs_that_cannot_be_written_are_refused_before_the_runs_fly(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, setup: object, args: list[str], message: str
) -> None:
    flights_forbidden(monkeypatch)
    path = write_sweep(tmp_path, "vary:\n  aircraft.mass: [800 kg, 900 kg]\n")
    setup(tmp_path)  # type: ignore[operator]
    result = invoke("sweep", path, *(arg.format(d=tmp_path) for arg in args))
    assert result.exit_code == 2, describe(result)
    assert message.format(d=tmp_path) in result.stderr
    assert len(result.stderr.splitlines()) == 1


def test_a_grid_of_text_alone_draws_the_outcome_by_run(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A grid with no numeric field (world.atmosphere: [isa, constant]) drew empty axes of 0 to 1 (fuzzing)."""
    from flightsim_cli import plotting

    drawn: list[object] = []
    monkeypatch.setattr(plotting, "sweep_figure", lambda _path, outcome, varied, **_: drawn.append((outcome, varied)))
    path = write_sweep(tmp_path, "vary:\n  world.atmosphere: [isa, constant]\n", FREE_FLIGHT)
    result = invoke("sweep", path, "-o", tmp_path / "out")
    assert result.exit_code == 0, describe(result)
    altitudes = [float(row["final_altitude_m"]) for row in read_csv(tmp_path / "out" / "sweep.csv")]
    assert drawn == [(("final_altitude_m", altitudes), [("run", [0.0, 1.0])])]


def drawn_figures(monkeypatch: pytest.MonkeyPatch) -> list[Any]:
    """The matplotlib figures the plotting module renders from now on, kept to be read back."""
    from flightsim_cli import plotting

    figures: list[Any] = []
    render = plotting._render
    monkeypatch.setattr(
        plotting, "_render", lambda path, build: render(path, lambda: figures.append(build()) or figures[-1])
    )
    return figures


@pytest.mark.parametrize(
    ("vary", "series"),
    [
        (
            "  world.atmosphere: [isa, constant]\n  aircraft.mass: [800 kg, 900 kg, 1000 kg]\n",
            {"world.atmosphere = isa": "isa", "world.atmosphere = constant": "constant"},
        ),
        ("  aircraft.mass: [900 kg, 800 kg, 1000 kg]\n", {None: None}),  # one line, in the axis's order
    ],
    ids=["a text axis and a numeric one", "a numeric axis out of order"],
)
def test_a_grid_figure_draws_a_line_per_text_value_along_its_numeric_axis(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, vary: str, series: dict[str | None, str | None]
) -> None:
    """One line went through all the runs in their order: 800, 900, 1000 kg, back to 800 kg (a zigzag)."""
    figures = drawn_figures(monkeypatch)
    path = write_sweep(tmp_path, "vary:\n" + vary)
    result = invoke("sweep", path, "-o", tmp_path / "out")
    assert result.exit_code == 0, describe(result)
    rows = read_csv(tmp_path / "out" / "sweep.csv")
    (axis,) = figures[0].axes
    lines = axis.get_lines()
    assert [line.get_label() if line.get_label() in series else None for line in lines] == list(series)
    for line, atmosphere in zip(lines, series.values(), strict=True):  # each its runs, by mass
        runs = [row for row in rows if atmosphere is None or row["world.atmosphere"] == atmosphere]
        points = sorted((float(row["aircraft.mass"]), float(row["final_altitude_m"])) for row in runs)
        assert list(zip(line.get_xdata(), line.get_ydata(), strict=True)) == points
    legend = axis.get_legend()
    shown = [text.get_text() for text in legend.get_texts()] if legend is not None else []
    assert shown == [label for label in series if label is not None]
    assert axis.get_xlabel() == "aircraft.mass (kg)"


@pytest.mark.parametrize(
    ("vary", "label"),
    [
        ("vary:\n  world.wind.shear.east: [0 1/s, 0.002 1/s]\n", "world.wind.shear.east (1/s)"),  # was (Hz)
        ('vary:\n  world.wind.shear.north: [0 1/s, "2 kt / (1000 ft)"]\n', "world.wind.shear.north (1/s)"),
        ("samples: 3\nvary:\n  world.wind.shear.east: {uniform: [0 1/s, 0.002 1/s]}\n", "world.wind.shear.east (1/s)"),
        ("vary:\n  aircraft.mass: [800, 900]\n", "aircraft.mass (kg)"),  # a bare number is SI: it had no unit
        ("vary:\n  aircraft.lift_coefficient: [0.4, 0.5]\n", "aircraft.lift_coefficient"),  # dimensionless
    ],
    ids=["shear", "shear in kt per ft", "drawn shear", "bare mass", "a coefficient"],
)
def test_a_varied_field_is_labelled_with_its_own_unit(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, vary: str, label: str
) -> None:
    """A shear (1/s per the scenario reference) was labelled Hz: the first unit of its dimension."""
    figures = drawn_figures(monkeypatch)
    path = write_sweep(tmp_path, vary)
    result = invoke("sweep", path, "-o", tmp_path / "out")
    assert result.exit_code == 0, describe(result)
    axis = figures[0].axes[-1]  # a grid's one panel; a Monte Carlo sweep's outcome against the field
    assert axis.get_xlabel() == label


def test_a_figure_path_that_is_a_folder_is_no_matter_without_the_figure(tmp_path: Path) -> None:
    path = write_sweep(tmp_path, "vary:\n  aircraft.mass: [800 kg, 900 kg]\n")
    (tmp_path / "out" / "sweep.png").mkdir(parents=True)
    assert invoke("sweep", path, "-o", tmp_path / "out", "--no-plot").exit_code == 0
    refused = invoke("sweep", path, "-o", tmp_path / "out")
    assert refused.exit_code == 2, describe(refused)
    assert "sweep.png: is a folder" in refused.stderr


def test_a_logged_run_that_cannot_fly_from_its_own_file_is_refused_before_the_runs_fly(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    flights_forbidden(monkeypatch)
    (tmp_path / "aircraft").mkdir()
    preset = {"name": "mine", "mass": "850 kg", "wing_area": "16 m^2", "frontal_area": "16 m^2"}
    preset |= {"lift_coefficient": 0.4, "drag_coefficient": 0.03}
    (tmp_path / "aircraft" / "mine.yaml").write_text(json.dumps(preset), encoding="utf-8")  # JSON is YAML
    base = "\n".join("aircraft: {preset: mine}" if line.startswith("aircraft:") else line for line in CLIMB.split("\n"))
    path = write_sweep(tmp_path, "vary:\n  initial.speed: [45 m/s, 50 m/s]\n", base)
    runs = expand(load_sweep(path))
    raise_failures(runs, build_all(runs, DEFAULT_LIMITS, keep=False)[1])  # as runs of the sweep, beside the preset
    result = invoke("sweep", path, "-o", tmp_path / "out", "--logs", "1")
    assert result.exit_code == 2, describe(result)
    assert result.stderr.startswith(f"error: {path}: --logs '1': run 1 cannot be flown from a file of its own in ")
    assert "aircraft.preset: no aircraft preset 'mine'" in result.stderr
    assert not (tmp_path / "out").exists()


def test_a_logged_runs_file_says_in_one_comment_line_which_sweep_it_is_of(tmp_path: Path) -> None:
    """A sweep file's name may hold a newline (its name: names the outputs): the run's file keeps it in its comment."""
    path = write_sweep(tmp_path, "name: nl\nvary:\n  aircraft.mass: [800 kg, 900 kg]\n", name="a\nb: 1")
    result = invoke("sweep", path, "-o", tmp_path / "out", "--no-plot", "--logs", "1")
    assert result.exit_code == 0, describe(result)
    assert result.stdout.splitlines()[0] == f"{tmp_path}/a\\nb: 1.yaml: 2 runs (2 flew the duration)"  # one line
    text = (tmp_path / "out" / "nl-runs" / "nl-1.yaml").read_text(encoding="utf-8")
    assert text.startswith("# run 1 of the sweep a\\nb: 1.yaml: aircraft.mass = '900 kg'\nname: nl-1\n")
    assert (tmp_path / "out" / "nl-runs" / "nl-1.mcap").is_file()


def test_a_logged_runs_file_name_is_checked_before_the_runs_fly(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    flights_forbidden(monkeypatch)
    name = "x" * 128  # a sweep's name may be 128 characters; its run 1's file, NAME-1, may not
    path = write_sweep(tmp_path, f"name: {name}\nvary:\n  aircraft.mass: [800 kg, 900 kg]\n")
    result = invoke("sweep", path, "-o", tmp_path / "out", "--logs", "1")
    assert result.exit_code == 2, describe(result)
    assert "--logs '1': run 1's file name " in result.stderr
    assert "is too long (130 characters)" in result.stderr
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("written", "fifo", "problem"),
    [
        ("nowhere.yaml", False, "{tmp}/nowhere.yaml: no such file"),
        # it was read as its own base: every sweep key an unknown field of a scenario, every required one missing
        ("./sweep.yaml", False, "'./sweep.yaml' is this sweep file: name the base scenario file, e.g. base.yaml"),
        # a traceback: "ValueError: embedded null byte"
        ('"base.yaml\\x00"', False, "'base.yaml\\x00' holds a NUL character ('\\x00'), which no path can"),
        # opening it waited for a writer: the sweep hung
        ("base.yaml", True, "{tmp}/base.yaml: is not a regular file (a device, a FIFO): the base scenario is a file"),
    ],
    ids=["missing", "the sweep file itself", "a NUL in its name", "a FIFO"],
)
def test_a_base_scenario_that_cannot_be_read_is_refused_at_its_line(
    tmp_path: Path, written: str, fifo: bool, problem: str
) -> None:
    if fifo:
        os.mkfifo(tmp_path / "base.yaml")
    path = tmp_path / "sweep.yaml"
    path.write_text(f"scenario: {written}\nvary:\n  aircraft.mass: [1 kg]\n", encoding="utf-8")
    result = invoke("sweep", path, "-o", tmp_path / "out")
    assert result.exit_code == 2, describe(result)
    assert result.stderr == f"{path}:1: scenario: {problem.format(tmp=tmp_path)}\n"  # at its line
    assert not (tmp_path / "out").exists()


TRIMMED = """\
name: trimmed
duration: 2 s
dt: 0.01 s
model: point-mass
aircraft: {preset: c172p}
initial:
  altitude: 3000 ft
  speed: 95 kt
  trim: level
"""


def test_a_problem_of_a_field_not_varied_is_put_at_vary_not_at_its_first_entry(tmp_path: Path) -> None:
    # The trim fails at the base's line 9 because of the varied speed: the run's values together are to blame,
    # so the line is vary:'s (it was the first entry's, vary.initial.altitude, which is no cause of it).
    sweep = "vary:\n  initial.altitude: [3000 ft, 3100 ft]\n  initial.speed: [95 kt, 20 kt]\n"
    path = write_sweep(tmp_path, sweep, base=TRIMMED)
    result = invoke("sweep", path, "-o", tmp_path / "out")
    assert result.exit_code == 2, describe(result)
    assert not (tmp_path / "out").exists()
    lines = result.stderr.splitlines()
    base = tmp_path / "base.yaml"
    expected = [
        f"{path}:2: vary: run {run} (initial.altitude = '{altitude}', initial.speed = '20 kt'): {base}:9: "
        "initial.trim: no trim: no steady flight at 10.2889 m/s"
        for run, altitude in ((1, "3000 ft"), (3, "3100 ft"))
    ]
    assert [line[: len(start)] for line, start in zip(lines, expected, strict=True)] == expected
    for line, altitude in zip(lines, ("3000 ft", "3100 ft"), strict=True):  # in SI, then as written
        height = float(altitude.split()[0]) * 0.3048
        assert line.endswith(
            f"(stall) (initial.speed '20 kt' is 10.2889 m/s, initial.altitude '{altitude}' is {height:g} m "
            "above the ground)"
        ), line


def test_a_problem_of_a_varied_field_is_put_at_its_entry(tmp_path: Path) -> None:
    sweep = "vary:\n  initial.altitude: [3000 ft, 3100 ft]\n  aircraft.mass: [850 kg, -1 kg]\n"
    path = write_sweep(tmp_path, sweep)
    result = invoke("sweep", path, "-o", tmp_path / "out")
    assert result.exit_code == 2, describe(result)
    lines = result.stderr.splitlines()
    assert [line.split(": ", 1)[0] for line in lines] == [f"{path}:4"] * 2, lines
    assert lines[0].startswith(f"{path}:4: vary.aircraft.mass: run 1 (initial.altitude = '3000 ft', aircraft.mass")
    assert f"{tmp_path / 'base.yaml'}:4: aircraft.mass: must be greater than 0 kg" in lines[0]


@pytest.mark.parametrize("jobs", [[], ["-j", "2"]], ids=["serial", "dask"])
def test_many_failing_runs_are_counted_not_listed(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, jobs: list[str]
) -> None:
    """On Dask the workers build and check the runs (two per chunk here): the same lines, in run order."""
    monkeypatch.setattr(sweep_module, "CHUNK_RUNS", 2)
    monkeypatch.setattr(sweep_module, "DASK_CHUNK_RUNS", 2)
    path = write_sweep(tmp_path, "vary:\n  aircraft.mass: [-1 kg, -2 kg, -3 kg, -4 kg, -5 kg, 800 kg]\n")
    result = invoke("sweep", path, "-o", tmp_path / "out", *jobs)
    assert result.exit_code == 2, describe(result)
    assert not (tmp_path / "out").exists()
    lines = result.stderr.splitlines()
    assert [line.split(" (")[0] for line in lines[:3]] == [f"{path}:3: vary.aircraft.mass: run {k}" for k in range(3)]
    assert lines[3] == f"{path}:2: vary: 2 more of the 6 runs fail too"  # at vary: (it said line 1)


def test_the_step_limit_counts_the_runs_a_dask_cluster_built(tmp_path: Path) -> None:
    # the duration varies, so the steps are counted as the workers build the runs: 2 x (1900 + 2000 + 2100)
    path = write_sweep(tmp_path, "vary:\n  duration: [19 s, 20 s, 21 s]\n  aircraft.mass: [800 kg, 810 kg]\n")
    result = invoke("sweep", path, "-o", tmp_path / "out", "-j", "2", "--max-steps", "1e4")
    assert result.exit_code == 2, describe(result)
    limit = "its 6 runs would take 12,000 integration steps, more than the limit 10,000 (--max-steps)"
    assert result.stderr == f"error: {path}: {limit}\n"
    assert not (tmp_path / "out").exists()


def test_a_sweep_past_the_step_limit_is_refused_before_its_runs_are_built(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = write_sweep(tmp_path, "samples: 3\nvary:\n  aircraft.mass: {uniform: [800 kg, 900 kg]}\n")
    at_the_limit = invoke("sweep", path, "-o", tmp_path / "ok", "--no-plot", "--max-steps", "6000")  # 3 x 2,000
    assert at_the_limit.exit_code == 0, describe(at_the_limit)

    def never(*_: object) -> None:
        raise AssertionError("a run was built")

    monkeypatch.setattr(sweep_module, "build_chunk", never)
    result = invoke("sweep", path, "-o", tmp_path / "out", "--max-steps", "5999")
    assert result.exit_code == 2, describe(result)
    limit = "its 3 runs would take 6,000 integration steps, more than the limit 5,999 (--max-steps)"
    assert result.stderr == f"error: {path}: {limit}\n"
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ["--max-steps", "1e4"],
            "its 6 runs would take 12,000 integration steps, more than the limit 10,000 (--max-steps)",
        ),
        (["--logs", "6"], "--logs '6': '6' is not a run of this sweep (0 to 5)"),
        (["--logs", "1,x"], "--logs '1,x': 'x' is not a run of this sweep (0 to 5)"),
        (["--logs", ""], "--logs '': names no run: give run numbers, min:COLUMN, max:COLUMN or COLUMN=VALUE"),
        (["--logs", " , "], "--logs ' , ': names no run"),
        (["--outcome", "final_hight_m"], "--outcome 'final_hight_m': not a figure of a run; one of simulated_time_s"),
    ],
)
def test_work_and_options_are_checked_before_anything_flies(tmp_path: Path, args: list[str], message: str) -> None:
    path = write_sweep(tmp_path, "vary:\n  aircraft.mass: [800 kg, 810 kg, 820 kg, 830 kg, 840 kg, 850 kg]\n")
    result = invoke("sweep", path, "-o", tmp_path / "out", *args)
    assert result.exit_code == 2, describe(result)
    assert result.stderr.startswith(f"error: {path}: {message}")
    assert len(result.stderr.splitlines()) == 1
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("sweep", "args", "message"),
    [
        (
            "samples: 100000\nvary:\n  aircraft.mass: {uniform: [800 kg, 900 kg]}\n",
            ["--max-runs", "99999"],
            "{path}:2: samples: the sweep has 100,000 runs, more than the limit 99,999 (--max-runs)",
        ),
        (
            "vary:\n  aircraft.mass: [800 kg, 810 kg, 820 kg, 830 kg, 840 kg]\n",
            ["--max-steps", "9999"],  # 5 runs of 2,000 steps
            "error: {path}: its 5 runs would take 10,000 integration steps, more than the limit 9,999 (--max-steps)",
        ),
    ],
    ids=["runs", "steps"],
)
def test_a_limit_is_written_exactly(tmp_path: Path, sweep: str, args: list[str], message: str) -> None:
    """They read '100,000 runs, more than the limit 1e+05' and '1e+04 steps, more than the limit 1e+04'."""
    path = write_sweep(tmp_path, sweep)
    result = invoke("sweep", path, "-o", tmp_path / "out", *args)
    assert result.exit_code == 2, describe(result)
    assert result.stderr == message.format(path=path) + "\n"
    assert not (tmp_path / "out").exists()


def test_a_sweep_of_more_runs_than_a_float_holds_is_refused_by_its_limits(tmp_path: Path) -> None:
    """samples: 10**400 was a traceback (OverflowError) in the message of --max-runs, or of the memory without it."""
    path = write_sweep(tmp_path, f"samples: {10**400}\nvary:\n  aircraft.mass: {{uniform: [800 kg, 900 kg]}}\n")
    result = invoke("sweep", path, "-o", tmp_path / "out")
    assert result.exit_code == 2, describe(result)
    assert result.stderr == f"{path}:2: samples: the sweep has 1e+400 runs, more than the limit 100,000 (--max-runs)\n"
    unlimited = invoke("sweep", path, "-o", tmp_path / "out", "--max-runs", "inf")
    assert unlimited.exit_code == 2, describe(unlimited)
    assert unlimited.stderr == (
        f"error: {path}: the sweep would need about 3e+391 TB of memory, more than the limit 500 MB (--max-memory): "
        "380 MB for the process and its figure, then 1e+400 runs at 3 kB\n"
    )
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("sweep", "line"),
    [
        ("vary:\n  aircraft.mass: [800 kg, 810 kg, 820 kg, 830 kg, 840 kg, 850 kg]\n", "2: vary"),
        ("samples: 6\nvary:\n  aircraft.mass: {uniform: [800 kg, 900 kg]}\n", "2: samples"),
    ],
    ids=["a grid", "draws"],
)
def test_a_sweep_past_max_runs_is_refused_at_its_line(tmp_path: Path, sweep: str, line: str) -> None:
    """It named the sweep file alone, without the line of the samples or the grid to blame."""
    path = write_sweep(tmp_path, sweep)
    result = invoke("sweep", path, "-o", tmp_path / "out", "--max-runs", "5")
    assert result.exit_code == 2, describe(result)
    assert result.stderr == f"{path}:{line}: the sweep has 6 runs, more than the limit 5 (--max-runs)\n"
    assert not (tmp_path / "out").exists()


def test_the_shipped_sweep_builds_every_run() -> None:
    """scenarios/sweeps/climb-dispersion.yaml: every run's scenario is valid, each column in its SI unit."""
    runs = expand(load_sweep(SCENARIOS / "sweeps" / "climb-dispersion.yaml"))
    built, reports = build_all(runs, DEFAULT_LIMITS, keep=True)
    raise_failures(runs, reports)  # none: it returns
    scenarios = [scenario for chunk in built for scenario in built_scenarios(chunk, runs)]
    assert len(scenarios) == 150
    assert all(scenario is not None for scenario in scenarios)
    assert [v.unit for v in runs.plan.variations] == ["N", "rad/s", "s"]
    assert scenarios[149].commands[1].rate_radps == runs.columns[1][149]  # type: ignore[union-attr]
    assert 0.8 <= math.degrees(min(runs.columns[1])) < math.degrees(max(runs.columns[1])) <= 1.2


def test_a_sweep_too_large_to_keep_its_built_runs_builds_each_chunk_again_for_the_same_table(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # Kept: 2 chunks of runs of 2 commands, each run estimated at KEPT_RUN_BYTES + 2 KEPT_COMMAND_BYTES.
    path = write_sweep(tmp_path, "samples: 70\nseed: 5\nvary:\n  aircraft.mass: {uniform: [800 kg, 900 kg]}\n")
    plan = load_sweep(path)
    runs = expand(plan)
    need = 70 * (limits.KEPT_RUN_BYTES + 2 * limits.KEPT_COMMAND_BYTES)
    built = {}
    for label, most in (("kept", need), ("built again", need - 1)):  # just inside, just outside
        monkeypatch.setattr(sweep_module, "MAX_KEPT_BYTES", most)
        keep = sweep_module.keeps_scenarios(plan, DEFAULT_LIMITS, figure=False)
        built[label] = [chunk.scenarios for chunk in build_all(runs, DEFAULT_LIMITS, keep=keep)[0]]
        result = invoke("sweep", path, "-o", tmp_path / label, "--no-plot")
        assert result.exit_code == 0, describe(result)
    assert all(scenarios is not None and len(scenarios) for scenarios in built["kept"])
    assert built["built again"] == [None, None]  # CHUNK_RUNS 64: two chunks, neither kept
    kept, again = ((tmp_path / label / "sweep.csv").read_bytes() for label in ("kept", "built again"))
    assert again == kept


@pytest.mark.parametrize("figure", [False, True], ids=["no figure", "figure"])
def test_a_sweep_whose_memory_is_past_the_limit_is_refused_before_its_runs_are_expanded(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, figure: bool
) -> None:
    # 70 runs of a 2-command script: past --max-memory with their scenarios kept, they are built again; past it
    # even then, the sweep is refused before expand() holds every run's values.
    path = write_sweep(tmp_path, "samples: 70\nseed: 5\nvary:\n  aircraft.mass: {uniform: [800 kg, 900 kg]}\n")
    fixed = limits.SWEEP_BASE_BYTES + (limits.FIGURE_BYTES if figure else 0)
    table = 70 * limits.SWEEP_RUN_BYTES
    kept = 70 * (limits.KEPT_RUN_BYTES + 2 * limits.KEPT_COMMAND_BYTES)
    plan = load_sweep(path)
    for most, keeps in ((fixed + table + kept, True), (fixed + table + kept - 1, False), (fixed + table, False)):
        assert sweep_module.keeps_scenarios(plan, limits.Limits(max_memory_bytes=most), figure=figure) is keeps
    expanded = []
    monkeypatch.setattr(sweep_run, "expand", lambda plan: expanded.append(plan) or expand(plan))
    plot = [] if figure else ["--no-plot"]
    fits = invoke("sweep", path, "-o", tmp_path / "fits", *plot, "--max-memory", str(fixed + table))
    assert fits.exit_code == 0, describe(fits)
    assert len(expanded) == 1
    refused = invoke("sweep", path, "-o", tmp_path / "out", *plot, "--max-memory", str(fixed + table - 1))
    assert refused.exit_code == 2, describe(refused)
    assert refused.stderr.startswith(f"error: {path}: the sweep would need about ")
    process = f"{limits.format_bytes(fixed)} for the process{' and its figure' if figure else ''}"
    assert refused.stderr.endswith(f"(--max-memory): {process}, then 70 runs at 3 kB\n")
    assert len(expanded) == 1  # not expanded again
    assert not (tmp_path / "out").exists()


# --- on Dask: the same table whatever the workers and the chunks ---

MC_SWEEP = (
    "samples: 9\nseed: 5\nvary:\n  aircraft.mass: {uniform: [840 kg, 866 kg]}\n  initial.speed: [45 m/s, 47 m/s]\n"
)


def test_a_local_dask_cluster_gives_the_serial_table_to_the_byte(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = write_sweep(tmp_path, MC_SWEEP, FREE_FLIGHT.replace("duration: 10 s", "duration: 2 s"))
    serial = invoke("sweep", path, "-o", tmp_path / "serial", "--no-plot")
    assert serial.exit_code == 0, describe(serial)
    monkeypatch.setattr(sweep_module, "DASK_CHUNK_RUNS", 4)  # 18 runs in 5 tasks, finishing in any order
    parallel = invoke("sweep", path, "-o", tmp_path / "dask", "--no-plot", "-j", "2")
    assert parallel.exit_code == 0, describe(parallel)
    for suffix in ("csv", "parquet"):
        assert (tmp_path / "dask" / f"sweep.{suffix}").read_bytes() == (
            tmp_path / "serial" / f"sweep.{suffix}"
        ).read_bytes()
    assert len(read_csv(tmp_path / "dask" / "sweep.csv")) == 18
    assert parallel.stderr == ""  # Dask's own log lines stay off the terminal


def test_a_sweep_on_a_local_cluster_leaves_nothing_in_the_temporary_folder(tmp_path: Path) -> None:
    """The command, once ended: the workers' space (it left dask-scratch-space/global.lock and purge.lock) and
    the fork server's socket folder (pymp-*, which multiprocessing removes at the end of the process) are gone.
    """
    path = write_sweep(tmp_path, MC_SWEEP, FREE_FLIGHT.replace("duration: 10 s", "duration: 2 s"))
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    command = [sys.executable, "-m", "flightsim_cli", "sweep", str(path), "-o", str(tmp_path / "out"), "-j", "2"]
    command += ["--no-plot", "-q"]
    environment = {**os.environ, "TMPDIR": str(scratch)}
    ran = subprocess.run(command, env=environment, capture_output=True, text=True, timeout=300, check=False)
    assert (ran.returncode, ran.stderr) == (0, "")
    assert len(read_csv(tmp_path / "out" / "sweep.csv")) == 18
    assert list(scratch.iterdir()) == []


DASK_HTTP_PORT = 8787  # Dask's default port of a scheduler's HTTP server (its dashboard)


def test_a_local_cluster_is_silent_when_the_dashboard_port_is_taken(tmp_path: Path) -> None:
    # -j 2 printed Dask's UserWarning "Port 8787 is already in use. Perhaps you already have a cluster running?
    # Hosting the HTTP server on port ... instead" (four lines) where another program held the port; with the
    # warnings that pytest makes errors, the cluster did not start at all. The port is held only for the sweep.
    path = write_sweep(tmp_path, "vary:\n  aircraft.mass: [800 kg, 810 kg]\n")
    with socket.socket() as holder:
        with contextlib.suppress(OSError):  # held already by another program: the same case
            holder.bind(("127.0.0.1", DASK_HTTP_PORT))
            holder.listen()
        with socket.socket() as probe:
            assert probe.connect_ex(("127.0.0.1", DASK_HTTP_PORT)) == 0  # something listens there
        result = invoke("sweep", path, "-o", tmp_path / "out", "--no-plot", "-j", "2")
    assert result.exit_code == 0, describe(result)
    assert result.stderr == ""
    assert len(read_csv(tmp_path / "out" / "sweep.csv")) == 2


def test_an_existing_dask_scheduler_flies_the_runs(tmp_path: Path) -> None:
    from distributed import LocalCluster

    path = write_sweep(tmp_path, MC_SWEEP, FREE_FLIGHT.replace("duration: 10 s", "duration: 1 s"))
    # in this process, reached over TCP as a cluster of its own would be (an inproc:// address is refused); its
    # HTTP server on a port of its own, not 8787, which another cluster on this machine may hold
    no_dashboard = {"dashboard_address": ":0"}
    cluster_options = {"dashboard_address": None, "scheduler_kwargs": no_dashboard}
    with LocalCluster(n_workers=1, processes=False, protocol="tcp", **cluster_options) as cluster:
        assert cluster.scheduler_address.startswith("tcp://")
        result = invoke("sweep", path, "-o", tmp_path / "out", "--no-plot", "--scheduler", cluster.scheduler_address)
    assert result.exit_code == 0, describe(result)
    rows = read_csv(tmp_path / "out" / "sweep.csv")
    assert len(rows) == 18
    for row in rows:
        expected = float(row["initial.speed"]) + 2000.0 * 1.0 / float(row["aircraft.mass"])
        assert float(row["final_speed_mps"]) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("answer", [b"", b"HTTP/1.0 400 Bad request\r\n\r\n" * 4], ids=["silent", "a web server"])
def test_a_server_that_is_not_a_dask_scheduler_is_one_line_within_the_timeout(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, answer: bytes
) -> None:
    from flightsim_cli import sweep_run

    monkeypatch.setattr(sweep_run, "SCHEDULER_TIMEOUT_S", 1)
    server = socket.create_server(("127.0.0.1", 0))
    accepted: list[socket.socket] = []

    def serve() -> None:
        with contextlib.suppress(OSError):
            while True:
                connection, _ = server.accept()
                accepted.append(connection)
                connection.sendall(answer)  # then never a word more (the connection is held open)

    threading.Thread(target=serve, daemon=True).start()
    address = f"tcp://127.0.0.1:{server.getsockname()[1]}"
    try:
        path = write_sweep(tmp_path, MC_SWEEP)
        result = invoke("sweep", path, "-o", tmp_path / "out", "--scheduler", address)
    finally:
        server.close()
        for connection in accepted:
            connection.close()
    assert result.exit_code == 2, describe(result)
    assert result.stderr.startswith(f"error: --scheduler {address}: cannot reach the Dask scheduler: ")
    assert len(result.stderr.splitlines()) == 1
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("address", "problem"),
    [
        ("inproc://x", "is not a Dask scheduler's address: write tcp://HOST:PORT, e.g. tcp://10.0.0.5:8786"),
        ("127.0.0.1:8786", "is not a Dask scheduler's address: write tcp://HOST:PORT"),
        ("tcp://host", "is not a Dask scheduler's address: write tcp://HOST:PORT"),
        ("tcp://127.0.0.1:99999", "the port must be from 1 to 65,535, got 99999"),
        ("tcp://127.0.0.1:0", "the port must be from 1 to 65,535, got 0"),
    ],
)
def test_a_scheduler_address_that_is_not_one_is_a_usage_error(tmp_path: Path, address: str, problem: str) -> None:
    # inproc://x said "cannot reach the Dask scheduler: not enough values to unpack (expected 3, got 1)", after
    # the sweep was read; a port out of range "Connection refused"
    path = write_sweep(tmp_path, "vary:\n  aircraft.mass: [800 kg]\n")
    result = invoke("sweep", path, "-o", tmp_path / "out", "--scheduler", address)
    assert result.exit_code == 2, describe(result)
    joined = f" {problem}" if problem.startswith("is ") else f": {problem}"
    assert result.stderr.count("\n") == 1
    assert result.stderr.startswith(f"error: flightsim sweep: Invalid value for '--scheduler': {address!r}{joined}")
    assert "unpack" not in result.stderr
    assert "Traceback" not in result.stderr
    assert not (tmp_path / "out").exists()


def test_a_scheduler_out_of_reach_is_one_line(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from flightsim_cli import sweep_run

    monkeypatch.setattr(sweep_run, "SCHEDULER_TIMEOUT_S", 1)
    path = write_sweep(tmp_path, MC_SWEEP)
    result = invoke("sweep", path, "-o", tmp_path / "out", "--scheduler", "tcp://127.0.0.1:1")
    assert result.exit_code == 2, describe(result)
    # refused at once, as the system says: it was Dask's "no answer in 10 s", after retrying for as long
    assert (
        result.stderr == "error: --scheduler tcp://127.0.0.1:1: cannot reach the Dask scheduler: Connection refused\n"
    )
    assert not (tmp_path / "out").exists()


# --- --logs by figure: min:COLUMN, max:COLUMN, COLUMN=VALUE ---

MASS_GRID = (
    "vary:\n  aircraft.mass: [800 kg, 810 kg, 820 kg, 830 kg, 840 kg, 850 kg]\n  initial.speed: [40 m/s, 50 m/s]\n"
)


def logged_runs(folder: Path) -> list[int]:
    """The runs whose logs a sweep wrote into ``folder``, in run order."""
    return sorted(int(path.stem.rsplit("-", 1)[1]) for path in folder.glob("sweep-*.mcap"))


def test_logs_by_figure_are_the_runs_the_table_says(tmp_path: Path) -> None:
    path = write_sweep(tmp_path, MASS_GRID)
    items = "min:final_altitude_m,max:max_climb_rate_mps,initial.speed=40,3"
    result = invoke("sweep", path, "-o", tmp_path / "out", "--no-plot", "--logs", items)
    assert result.exit_code == 0, describe(result)
    rows = read_csv(tmp_path / "out" / "sweep.csv")
    altitude = [float(row["final_altitude_m"]) for row in rows]
    climb = [float(row["max_climb_rate_mps"]) for row in rows]
    expected = {
        altitude.index(min(altitude)),
        climb.index(max(climb)),
        *(int(row["run"]) for row in rows if float(row["initial.speed"]) == 40.0),
        3,
    }
    assert len(expected) < len(rows)  # the items choose some runs, not all
    assert logged_runs(tmp_path / "out" / "sweep-runs") == sorted(expected)
    shown = [line.strip() for line in result.stdout.splitlines() if line.strip().endswith(".mcap")]
    first = altitude.index(min(altitude))
    assert shown[0] == str(tmp_path / "out" / "sweep-runs" / f"sweep-{first}.mcap")  # in the items' order
    for run in expected:
        foxglove_check(tmp_path / "out" / "sweep-runs" / f"sweep-{run}.mcap")


@pytest.mark.parametrize(("limit", "code"), [("4", 0), ("3", 2)])
def test_logs_by_figure_stop_at_max_logs(tmp_path: Path, limit: str, code: int) -> None:
    path = write_sweep(tmp_path, MASS_GRID.replace("[40 m/s, 50 m/s]", "[50 m/s]").replace(", 840 kg, 850 kg", ""))
    result = invoke(
        "sweep", path, "-o", tmp_path / "out", "--no-plot", "--logs", "termination=duration", "--max-logs", limit
    )
    assert result.exit_code == code, describe(result)
    out = tmp_path / "out"
    if code:  # four runs flew the duration: past the limit, once the tables are written and before any log
        limit_text = "--logs 'termination=duration' names 4 runs, more than the limit 3 (--max-logs)"
        kept = f"{out / 'sweep.csv'} and {out / 'sweep.parquet'} hold every run, no log is written"
        assert result.stderr == f"error: {path}: {limit_text}; {kept}\n"
        assert len(read_csv(out / "sweep.csv")) == 4
        assert pq.read_table(out / "sweep.parquet").num_rows == 4
        assert not (out / "sweep-runs").exists()
    else:
        assert logged_runs(tmp_path / "out" / "sweep-runs") == [0, 1, 2, 3]


def test_logs_by_number_past_max_logs_are_refused_before_anything_flies(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    def never(*_: object) -> None:
        raise AssertionError("a run flew")

    monkeypatch.setattr(sweep_module, "fly", never)
    path = write_sweep(tmp_path, MASS_GRID)
    result = invoke("sweep", path, "-o", tmp_path / "out", "--logs", "0,1,2", "--max-logs", "2")
    assert result.exit_code == 2, describe(result)
    assert result.stderr == f"error: {path}: --logs '0,1,2' names 3 runs, more than the limit 2 (--max-logs)\n"


def test_a_run_chosen_by_figure_is_checked_with_its_log_before_any_log_is_written(tmp_path: Path) -> None:
    base = FREE_FLIGHT.replace("duration: 10 s", "duration: 3000 s") + "outputs: {log_rate: 100 Hz}\n"
    path = write_sweep(tmp_path, "vary:\n  aircraft.mass: [1000 kg, 2000 kg]\n", base)
    out = tmp_path / "out"
    result = invoke("sweep", path, "-o", out, "--no-plot", "--logs", "max:aircraft.mass")
    assert result.exit_code == 2, describe(result)
    assert result.stderr.startswith(f"{path}:3: vary.aircraft.mass: run 1 (aircraft.mass = '2000 kg'): ")
    assert "outputs.log_rate: the run would need about" in result.stderr
    kept = f"{out / 'sweep.csv'} and {out / 'sweep.parquet'} hold every run, no log is written"
    chosen = "--logs 'max:aircraft.mass': a run it chooses fails with its log (above)"
    assert result.stderr.endswith(f"error: {path}: {chosen}; {kept}\n")
    assert [row["aircraft.mass"] for row in read_csv(out / "sweep.csv")] == ["1000.0", "2000.0"]
    assert not (out / "sweep-runs").exists()


def test_a_logged_run_that_diverges_keeps_its_scenario_and_the_other_logs(tmp_path: Path) -> None:
    path = write_sweep(tmp_path, "vary:\n  aircraft.mass: [1e-300 kg, 850 kg]\n")
    result = invoke("sweep", path, "-o", tmp_path / "out", "--no-plot", "--logs", "termination=diverged,1")
    assert result.exit_code == 1, describe(result)
    runs = tmp_path / "out" / "sweep-runs"
    assert result.stderr.startswith(
        f"error: {path}: no log of run 0 ({runs / 'sweep-0.yaml'}): the simulation diverged"
    )
    assert "Traceback" not in result.stderr
    assert logged_runs(runs) == [1]
    again = invoke("run", runs / "sweep-0.yaml", "-o", tmp_path / "again")  # the kept file flies it again
    assert again.exit_code == 1, describe(again)
    assert "the simulation diverged at t = 0.01 s" in again.stderr


@pytest.mark.parametrize(
    ("logs", "message"),
    [
        ("min:termination", "'termination' holds text, not numbers, for min: to choose by it, write termination=VALUE"),
        ("1,max:final_altitud_m", "'final_altitud_m' is not a column of the table; did you mean 'final_altitude_m'?"),
        ("mni:x", "'mni:x' is not a run of this sweep (0 to 5), nor min:COLUMN, max:COLUMN or COLUMN=VALUE"),
        ("=3", "'' is not a column of the table; the columns are run, aircraft.mass, model, termination, "),
        ("\u00b2", "'\u00b2' is not a run of this sweep (0 to 5), nor min:COLUMN"),  # a digit to str.isdigit only
    ],
)
def test_logs_by_figure_are_checked_before_anything_flies(tmp_path: Path, logs: str, message: str) -> None:
    path = write_sweep(tmp_path, "vary:\n  aircraft.mass: [800 kg, 810 kg, 820 kg, 830 kg, 840 kg, 850 kg]\n")
    result = invoke("sweep", path, "-o", tmp_path / "out", "--logs", logs)
    assert result.exit_code == 2, describe(result)
    assert result.stderr.startswith(f"error: {path}: --logs {logs!r}: {message}")
    assert not (tmp_path / "out").exists()


def test_a_pick_chooses_from_numbers_and_text_as_the_table_holds_them() -> None:
    table = SweepTable(
        ("run", "aircraft.mass", "termination", "final_altitude_m"),
        (
            (0, 800.0, "diverged", None),
            (1, 810.0, "duration", 5.0),
            (2, 820.0, "ground_contact", 0.0),
            (3, 830.0, "duration", math.nan),
            (4, 840.0, "ground_contact", 0.0),
        ),
    )
    columns, numeric = table.columns, ("run", "aircraft.mass", "final_altitude_m")
    items = parse_logs("min:final_altitude_m,termination=duration,aircraft.mass=8.2e2,max:run,4", columns, numeric, 5)
    assert chosen_runs(items, table) == [2, 1, 3, 4]  # the first of a tie; each run once, in the items' order
    assert chosen_runs(parse_logs("max:final_altitude_m", columns, numeric, 5), table) == [1]  # NaN and None passed
    assert chosen_runs(parse_logs("final_altitude_m=", columns, numeric, 5), table) == [0]  # an empty figure
    assert chosen_runs(parse_logs("termination=landed", columns, numeric, 5), table) == []


def test_a_pick_matches_a_boolean_as_the_sweep_file_and_the_csv_write_it() -> None:
    table = SweepTable(("run", "outputs.log"), ((0, True), (1, False), (2, True)))
    for written, runs in [("true", [0, 2]), ("True", [0, 2]), ("FALSE", [1]), ("1", []), ("yes", [])]:
        assert chosen_runs(parse_logs(f"outputs.log={written}", table.columns, ["run"], 3), table) == runs, written


def test_a_uniform_range_just_within_the_largest_float_is_drawn(tmp_path: Path) -> None:
    """[-8e307, 8e307] spans 1.6e308, within the largest float (1.8e308): drawn, not refused."""
    path = write_sweep(tmp_path, "samples: 2\nseed: 1\nvary:\n  initial.thrust: {uniform: [-8e307 N, 8e307 N]}\n")
    runs = expand(load_sweep(path))
    assert all(-8e307 <= value <= 8e307 for value in runs.columns[0])


def test_a_local_cluster_of_more_workers_than_the_machine_allows_is_refused_before_any_work(tmp_path: Path) -> None:
    """-j 1000000 was a process growing by 20 MB a second while it started workers; -j 1e20 ran out of memory."""
    path = write_sweep(tmp_path, "vary:\n  aircraft.mass: [900 kg, 1000 kg]\n")
    most = sweep_run.max_local_workers()
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
    assert most == sweep_run.WORKERS_PER_CPU * usable
    for jobs in (most + 1, 10**20):
        refused = invoke("sweep", path, "-o", tmp_path / "out", "-j", str(jobs))
        assert refused.exit_code == 2, describe(refused)
        assert refused.stderr == (
            f"error: -j {jobs}: a local cluster has at most {most} workers here, {sweep_run.WORKERS_PER_CPU} for "
            "each of this machine's usable CPUs (each worker is a process that loads flightsim and numba)\n"
        )
        assert not (tmp_path / "out").exists()


@pytest.fixture
def dask_logger_levels() -> Iterator[None]:
    """Dask's loggers' levels as they were after the test."""
    levels = {name: logging.getLogger(name).level for name in (*sweep_run.DASK_LOGGERS, sweep_run.CALLBACK_LOGGER)}
    yield
    for name, level in levels.items():
        logging.getLogger(name).setLevel(level)


@pytest.mark.usefixtures("dask_logger_levels")
def test_dasks_loggers_are_silenced_once_a_sweep_on_it_is_stopped() -> None:
    """Closing a cluster whose tasks were cancelled printed Dask's tracebacks by the dozen after the one line."""
    before = {name: logging.getLogger(name).level for name in sweep_run.DASK_LOGGERS}
    with sweep_run._silent_when_stopped():
        pass
    assert {name: logging.getLogger(name).level for name in sweep_run.DASK_LOGGERS} == before
    with pytest.raises(KeyboardInterrupt), sweep_run._silent_when_stopped():
        raise KeyboardInterrupt
    for name in sweep_run.DASK_LOGGERS:
        assert not logging.getLogger(name).isEnabledFor(logging.CRITICAL)


@pytest.mark.usefixtures("dask_logger_levels")
def test_the_event_loops_callback_errors_are_silenced_before_the_cluster_starts() -> None:
    """A Ctrl-C while the client waited in Dask's sync() made tornado log Dask's own NameError, a traceback
    before the sweep's one line (a race: CI's run of the Ctrl-C test once found it). Silenced from the start."""
    callbacks = logging.getLogger(sweep_run.CALLBACK_LOGGER)
    callbacks.setLevel(logging.NOTSET)  # its own level (a parent's may be silenced by an earlier test's stop)
    with pytest.raises(SystemExit), sweep_run.dask_client(2, "tcp://127.0.0.1:1"):  # refused: exit 2
        pass
    assert callbacks.level > logging.CRITICAL


def _worker_state() -> tuple[bool, int, bool]:
    """In a worker: whether flightsim's sweep was imported before any task, Dask's log level, SIGINT ignored."""
    level = logging.getLogger("distributed").getEffectiveLevel()
    return "flightsim_cli.sweep" in sys.modules, level, signal.getsignal(signal.SIGINT) is signal.SIG_IGN


_worker_state.__module__ = "__main__"  # pickled by value: a worker does not import this test module for it


def test_a_local_clusters_workers_are_forks_of_a_server_that_imported_dask_and_the_sweep() -> None:
    """Forked from the server (sweep_run._start_fork_server): the sweep imported before any task, Dask's loggers
    quiet as the workers' environment says (Dask reads it when imported, in the server), SIGINT ignored."""
    with sweep_run.dask_client(2, None) as client:
        states = client.run(_worker_state)
    assert len(states) == 2
    assert set(states.values()) == {(True, logging.CRITICAL, True)}


@pytest.mark.parametrize(
    "failure",
    [TimeoutError("No valid workers found"), RuntimeError("fly_built-1 cancelled for reason: unknown.")],
    ids=["no workers", "a worker lost"],
)
def test_a_dask_cluster_that_fails_is_one_line_exit_1_and_writes_nothing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, failure: Exception
) -> None:
    """A scheduler with no workers blamed the standard output (its TimeoutError is an OSError); a lost worker
    was a traceback of Dask's. Both are what the cluster gives, raised here where the sweep meets it."""

    @contextlib.contextmanager
    def failing(_jobs: int, _scheduler: str | None) -> Iterator[None]:
        raise failure
        yield

    monkeypatch.setattr(sweep_run, "dask_client", failing)
    path = write_sweep(tmp_path, "vary:\n  aircraft.mass: [800 kg, 900 kg]\n")
    result = invoke("sweep", path, "-o", tmp_path / "out", "--scheduler", "tcp://127.0.0.1:8786", "-q")
    assert result.exit_code == 1, describe(result)
    expected = f"error: {path}: the Dask cluster failed, no output written: {type(failure).__name__}: {failure}\n"
    assert result.stderr == expected
    assert not (tmp_path / "out").exists()


def test_a_figure_that_cannot_be_drawn_beside_new_tables_says_which_files_are_this_sweeps(tmp_path: Path) -> None:
    """The figure of an earlier sweep was left beside this one's tables, and the message said nothing of them."""
    vary = "vary:\n  controls.limits.max_thrust: [{}]\n  initial.thrust: [900 N, {}]\n"
    sweep = write_sweep(tmp_path, vary.format("1e4 N", "1000 N"))
    out = tmp_path / "out"
    assert invoke("sweep", sweep, "-o", out, "-q").exit_code == 0
    figure = (out / "sweep.png").read_bytes()
    sweep.write_text("scenario: base.yaml\n" + vary.format("1e308 N", "1e308 N"), encoding="utf-8")
    result = invoke("sweep", sweep, "-o", out, "-q")
    assert result.exit_code == 1, describe(result)
    assert result.stderr.startswith(f"error: {sweep}: cannot write the figure {out / 'sweep.png'}: "), result.stderr
    assert result.stderr.endswith(
        f"; {out / 'sweep.csv'} and {out / 'sweep.parquet'} are this run's; {out / 'sweep.png'} was not written "
        "(an earlier file, if any, is kept)\n"
    )
    assert [row["initial.thrust"] for row in read_csv(out / "sweep.csv")] == ["900.0", "1e+308"]
    assert (out / "sweep.png").read_bytes() == figure
