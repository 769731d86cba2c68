"""The benchmark's own measuring parts that print figures into the README (not the figures: they are measured)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from flightsim_cli.benchmark import START_PARTS, flight_scenario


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
