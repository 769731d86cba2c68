"""The benchmark's own measuring parts that print figures into the README (not the figures: they are measured)."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from flightsim_cli.benchmark import README_END, README_START, START_PARTS, flight_scenario, update_readme


def test_start_costs_prints_one_cpu_time_per_part(tmp_path: Path) -> None:
    """``--start-costs SCENARIO`` flies the scenario in a fresh interpreter and prints a CPU time per part."""
    path = flight_scenario(tmp_path, "paper", 1.0, 1.0)
    command = [sys.executable, "-m", "flightsim_cli.benchmark", "--start-costs", str(path)]
    done = subprocess.run(command, capture_output=True, text=True, check=False, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    parts = [float(word) for word in done.stdout.split()]
    assert len(parts) == len(START_PARTS)
    assert all(seconds >= 0.0 for seconds in parts)
    assert parts[2] > 0.0, "the first flight loads the compiled loops: it costs CPU"


def test_a_childs_peak_memory_is_its_own_not_the_benchmarks(tmp_path: Path) -> None:
    """ru_maxrss of a child counts the process it was forked from: the launcher keeps that small."""
    from flightsim_cli.benchmark import child_cost

    ballast = bytearray(300 * 2**20)  # this process grows as the benchmark's does (JSBSim, compiled loops)
    ballast[::4096] = b"x" * len(ballast[::4096])  # touched, so resident
    small = child_cost([sys.executable, "-c", "pass"], cwd=tmp_path, env={})
    large = child_cost([sys.executable, "-c", "b = bytearray(120 * 2**20); b[::4096] = b'x' * len(b[::4096])"],
                       cwd=tmp_path, env={})  # fmt: skip
    assert small.peak_rss_bytes < 100 * 2**20 < 120 * 2**20 < large.peak_rss_bytes < 250 * 2**20
    assert small.cpu_s > 0.0
    del ballast


def test_the_stepping_loops_fly_the_simulations_steps(tmp_path: Path) -> None:
    """The stepping note's loops fly the simulation's RK4 steps: in turn as alone, bit for bit, and as ``simulate``.

    The benchmark flight has no script, so its inputs are held, as the loops hold them (time enters only a
    wind, and it is calm). ``simulate``'s steps are the differences of its step times, ``(i + 1) dt - i dt``,
    which differ from dt in the last bits: so its state agrees to rounding, not bit for bit.
    """
    import numpy as np

    from flightsim_cli.benchmark import IN_TURN, held_flight, in_turn_timers
    from flightsim_cli.benchmark_loops import steps_alone, steps_in_turn
    from flightsim_cli.core.jit import compiled
    from flightsim_cli.runner import simulate_scenario
    from flightsim_cli.scenario import load_scenario

    scenario = load_scenario(flight_scenario(tmp_path, "point-mass", 1.0, 1.0))
    flight, start = held_flight(scenario)
    alone, in_turn = np.tile(start, (IN_TURN, 1)), np.tile(start, (IN_TURN, 1))
    compiled(steps_alone)(*flight, scenario.dt_s, 100, alone)
    compiled(steps_in_turn)(*flight, scenario.dt_s, 100, in_turn)
    flown = simulate_scenario(scenario).trajectory
    final = [flown[name][-1] for name in ("east_m", "north_m", "altitude_m")]
    final += [flown[name][-1] for name in ("velocity_east_mps", "velocity_north_mps", "velocity_up_mps")]
    assert not np.array_equal(alone[0], start)
    np.testing.assert_allclose(alone[0], final, rtol=1e-12, atol=1e-9)
    assert in_turn.tolist() == [alone[0].tolist()] * IN_TURN
    assert set(in_turn_timers(tmp_path)) == {f"{m} {w}" for m in ("paper", "point-mass") for w in ("alone", "in turn")}


def test_update_readme_replaces_the_block_markers_included_and_refuses_a_readme_without_one(tmp_path: Path) -> None:
    """``--update-readme`` writes the block (which begins and ends with the markers) in place of the old one."""
    readme = tmp_path / "README.md"
    readme.write_text(f"# x\n\n{README_START}\nold\n{README_END}\n\nmore\n", encoding="utf-8")
    update_readme([README_START, "new", README_END], readme)
    assert readme.read_text(encoding="utf-8") == f"# x\n\n{README_START}\nnew\n{README_END}\n\nmore\n"
    readme.write_text(f"# x\n\n{README_START}\nold\n", encoding="utf-8")
    refused = f"{readme}: needs one {README_START} and after it one {README_END}"
    with pytest.raises(SystemExit, match=f"^{re.escape(refused)}$"):
        update_readme([README_START, "new", README_END], readme)
    assert readme.read_text(encoding="utf-8") == f"# x\n\n{README_START}\nold\n"
