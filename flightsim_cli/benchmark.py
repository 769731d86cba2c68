"""``make bench``: the figures of issue 10's Targets table, in CPU time, against JSBSim measured in the same run.

Every figure is CPU time (user + system), never wall time: a busy machine stretches wall time, hardly CPU
time. In this process it is ``time.process_time``; for a whole command it is the ``rusage`` of that one
child (``os.wait4``), which also gives the child's peak resident memory. JSBSim is measured in the same run,
so the ratios carry from one machine to another. The flights are the initial level trims of shipped
scenarios without their control scripts: ``scenarios/climb.yaml`` for the paper's model (500 ft, 46.9 m/s,
constant density), ``scenarios/turn-point-mass.yaml`` for the point-mass model (3000 ft, 95 KTAS, ISA),
at dt 0.01 s with RK4. Measured, in this order:

1. integration in one process, each model: :func:`flightsim_cli.runner.simulate_scenario` (what
   ``flightsim run`` calls) of a 10-minute flight, 60 000 steps, only its first and last states kept; best
   of ``--repeats`` after a warm-up (which also compiles whatever is compiled). Against JSBSim's c172p
   trimmed straight and level at 3000 ft, 95 KCAS: ``fdm.run()`` alone for 10 minutes at its dt of 1/120 s,
   72 000 steps, from a fresh trim each repeat; best of ``--repeats`` after a warm-up. JSBSim and the two
   models take turns, repeat by repeat, so that a busy spell of the machine slows them alike. Taking turns
   with them: the point-mass model's floor (:func:`floor_timer`), and each model's bare RK4 step for one
   flight alone and for four flights in turn in one loop (:func:`in_turn_timers`);
2. the paper's 10-minute flight logged every step (60 001 samples), a whole ``flightsim run`` without and
   with its PNG figure; best of ``--runs``, the two taking turns with JSBSim's 10 minutes (5.) run by run.
   Every command of the benchmark runs with caches of its own
   (``XDG_CACHE_HOME``, ``NUMBA_CACHE_DIR`` and ``PYTHONPYCACHEPREFIX`` in a temporary folder): the first run
   of each of these two is the cold run of a new user, with empty caches (pint's units, Python's compiled
   modules, numba's compiled loops, matplotlib's fonts),
   reported apart with what the caches then hold;
3. ``flightsim --help`` and ``flightsim check scenarios/climb.yaml``: best of ``--runs``;
4. ``flightsim compare`` of that 10-minute log and the log of the same flight with 1 N more thrust: best of
   ``--runs``, and the largest peak resident memory (``ru_maxrss``) of those runs;
5. JSBSim flying 10 minutes in a fresh interpreter (``python -m flightsim_cli.benchmark --jsbsim-flight
   600``: import, load, trim, fly), best of ``--runs``, in turn with 2.: beside the 10-minute figures, for scale;
6. a 6-hour flight of each model, no log, no figure, a whole ``flightsim run --no-log --no-plot``, the
   states kept once a second for its summary (at the default 20 Hz the run is past the default memory
   limit), against JSBSim flying 6 hours in a fresh interpreter; each best of ``--runs`` (JSBSim's three
   flights of 6 hours take most of the benchmark's time);
7. issue 11's sweeps: each model's sweep of 10 000 of its flights of 60 s (the initial thrust drawn within
   1% of the trim's), a whole ``flightsim sweep`` once, in aircraft-steps per CPU second against JSBSim's
   steps/s of 1., with how much of a run's CPU its steps take at the rate of 1.; the paper model's sweep again
   with ``-j 2``, in wall time against the serial one.

It is a measurement, not a test: it exits 0 whatever the numbers, unless ``--check`` is given, when a missed
target exits 1. ``--markdown`` also prints the table as the README shows it, ``--update-readme`` writes it
there. Only the standard library is imported at the top (and :mod:`flightsim_cli.readme_blocks`, which imports
nothing): ``--jsbsim-flight`` children pay for nothing else.
"""

from __future__ import annotations

import argparse
import contextlib
import datetime
import itertools
import math
import os
import platform
import shlex
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any

from flightsim_cli.readme_blocks import block_parts

REPO = Path(__file__).resolve().parent.parent
README = REPO / "README.md"
README_START = "<!-- benchmark:start: python -m flightsim_cli.benchmark --update-readme writes this block -->"
README_END = "<!-- benchmark:end -->"
SOURCES = {"paper": REPO / "scenarios" / "climb.yaml", "point-mass": REPO / "scenarios" / "turn-point-mass.yaml"}
CHECKED = REPO / "scenarios" / "climb.yaml"  # the scenario of the `flightsim check` figure

DT_S = 0.01  # s: 100 Hz
SHORT_S = 600.0  # s: the 10-minute flights
LONG_S = 6 * 3600.0  # s: the 6-hour flights
LONG_LOG_RATE_HZ = 1.0  # Hz: the states a 6-hour flight keeps for its summary (it writes no log)
CANDIDATE_EXTRA_THRUST_N = 1.0  # N: compare's candidate log is the same flight with this much more thrust
COMPARE_MEMORY_LIMIT = "4GB"  # compare's --max-memory: the memory is measured, not estimated and refused
MIB = 2**20
SWEEP_RUNS = 10_000  # flights of each model's sweep (issue 11's targets)
SWEEP_S = 60.0  # s: each of them
PAIR_RUNS = 1_000  # flights of each of two sweeps run at once: what two processes at once cost here
TINY_RUNS = 2  # flights of the sweep that measures what -j 2 costs whatever the work (dask_fixed_cost)
SWEEP_THRUST_SPREAD = 0.01  # the sweep draws the initial thrust uniformly within 1% of the trim's

JSBSIM_AIRCRAFT = "c172p"
JSBSIM_ALTITUDE_FT = 3000.0  # ft; c172p trims at 3000 ft from 50 to 125 KCAS (jsbsim-notes)
JSBSIM_SPEED_KCAS = 95.0  # kt
PACKAGES = ("numpy", "numba", "jsbsim", "mcap", "matplotlib", "pint", "PyYAML", "click")


@dataclass(frozen=True)
class Target:
    """A row of issue 10's Targets table: the figure, its bound, and the unit that says which way it goes.

    A ratio (``x``, ``x less``) must be at least ``bound``; seconds and MiB must stay below it.
    """

    figure: str
    bound: float
    unit: str  # "x", "x less", "s" or "MiB"

    @property
    def ratio(self) -> bool:
        """A ratio against JSBSim (at least the bound), not an amount (below it)."""
        return self.unit.startswith("x")

    @property
    def text(self) -> str:
        """The target as printed: ``>= 50x``, ``>= 10x less``, ``< 1 s``, ``< 150 MiB``."""
        if self.ratio:
            return f">= {self.bound:g}{self.unit}"
        return f"< {self.bound:g} {self.unit}"

    def met(self, value: float) -> bool:
        """Whether ``value`` (in this target's unit) meets it."""
        return value >= self.bound if self.ratio else value < self.bound

    def shown(self, value: float) -> str:
        """``value`` as the table prints it, in this target's unit."""
        if self.ratio:
            return f"{value:.2f}{self.unit}"
        return f"{value:.0f} MiB" if self.unit == "MiB" else f"{value:.2f} s"


INTEGRATION = {
    model: Target(f"integration in one process, {model} model: steps/s against JSBSim's c172p `run()`", 50, "x")
    for model in SOURCES
}
LONG_FLIGHT = {
    model: Target(
        f"6-hour flight, {model} model, no log, no figure, whole process: CPU against JSBSim flying 6 hours "
        "in a fresh process",
        10,
        "x less",
    )
    for model in SOURCES
}
LOGGED = Target("10-minute flight, dt 0.01 s, logged every step, no figure, whole process", 1.0, "s")
FIGURE = Target("the same with the figure", 1.5, "s")
HELP = Target("`flightsim --help`", 0.3, "s")
CHECK = Target("`flightsim check` of one scenario", 0.3, "s")
COMPARE_CPU = Target("`compare` of two 100 Hz 10-minute logs: CPU", 1.0, "s")
COMPARE_MEMORY = Target("`compare` of two 100 Hz 10-minute logs: peak memory", 150, "MiB")
SWEEP = {
    model: Target(
        f"sweep of {SWEEP_RUNS:,} {model}-model flights of {SWEEP_S:g} s at dt {DT_S:g} s, whole process: "
        "aircraft-steps per CPU second against JSBSim's c172p `run()` steps/s",
        bound,
        "x",
    )
    for model, bound in (("paper", 100), ("point-mass", 50))
}
DASK = Target("the paper model's sweep with `-j 2` (a local Dask cluster) against serial: wall time", 1.7, "x faster")
TARGETS = (
    *INTEGRATION.values(),
    *LONG_FLIGHT.values(),
    LOGGED,
    FIGURE,
    HELP,
    CHECK,
    COMPARE_CPU,
    COMPARE_MEMORY,
    *SWEEP.values(),
    DASK,
)
COLUMNS = ("figure", "measured", "target", "result", "JSBSim, same run")


@dataclass(frozen=True)
class Row:
    """A target and what was measured: the value in its unit, ours (where the value is a ratio) and JSBSim's."""

    target: Target
    value: float
    ours: str = ""
    jsbsim: str = ""

    def cells(self) -> tuple[str, str, str, str, str]:
        """The row's cells, in the order of :data:`COLUMNS`."""
        measured = self.target.shown(self.value) + (f" ({self.ours})" if self.ours else "")
        result = "PASS" if self.target.met(self.value) else "MISS"
        return self.target.figure, measured, self.target.text, result, self.jsbsim


# --- measuring ---


@dataclass(frozen=True)
class ChildCost:
    """What one child process cost: CPU seconds (user + system) and its peak resident memory (bytes)."""

    cpu_s: float
    peak_rss_bytes: int
    wall_s: float = math.nan


def child_cost(command: Sequence[str], *, cwd: Path, env: dict[str, str], ok: Sequence[int] = (0,)) -> ChildCost:
    """Run ``command``: its own CPU time and peak memory, and its wall time; raise if its exit is not ``ok``.

    The command is started by a small launcher (:func:`spawn`, this module in a fresh interpreter), which
    measures it with ``os.wait4``: a child's peak resident memory (``ru_maxrss``) counts the memory of the
    process it was forked from, and this process holds JSBSim and the compiled loops by then; the
    launcher holds a few MB.
    """
    with tempfile.TemporaryFile() as errors, tempfile.NamedTemporaryFile("r", suffix=".cost") as result:
        launcher = [sys.executable, "-m", "flightsim_cli.benchmark", "--spawn", result.name, "--", *command]
        start = time.perf_counter()
        done = subprocess.run(launcher, stdout=subprocess.DEVNULL, stderr=errors, cwd=cwd, env=env, check=False)
        wall_s = time.perf_counter() - start
        if done.returncode != 0:
            raise RuntimeError(f"the benchmark's launcher of {shlex.join(command)} exited with {done.returncode}")
        cpu_s, peak_bytes, code = result.read().split()
        if int(code) not in ok:
            errors.seek(0)
            lines = errors.read().decode("utf-8", "replace").strip().splitlines() or ["(nothing on stderr)"]
            raise RuntimeError(f"{shlex.join(command)} exited with {code}: {lines[-1]}")
    return ChildCost(float(cpu_s), int(peak_bytes), wall_s)


def spawn(result: Path, command: Sequence[str]) -> None:
    """The launcher's work: run ``command``, write its CPU seconds, peak memory (bytes) and exit code to ``result``."""
    process = subprocess.Popen(command)
    _, status, usage = os.wait4(process.pid, 0)
    kib = 1 if sys.platform == "darwin" else 1024  # ru_maxrss: bytes on macOS, KiB on Linux
    code = os.waitstatus_to_exitcode(status)
    result.write_text(f"{usage.ru_utime + usage.ru_stime!r} {usage.ru_maxrss * kib} {code}\n", encoding="utf-8")


@dataclass(frozen=True)
class Costs:
    """The costs of repeated runs of one command, in order."""

    runs: tuple[ChildCost, ...]

    @property
    def best_s(self) -> float:
        """The least CPU time (s)."""
        return min(run.cpu_s for run in self.runs)

    @property
    def median_s(self) -> float:
        """The median CPU time (s)."""
        return statistics.median(run.cpu_s for run in self.runs)

    @property
    def peak_mib(self) -> float:
        """The largest peak resident memory of the runs (MiB)."""
        return max(run.peak_rss_bytes for run in self.runs) / MIB


def costs(runs: int, command: Sequence[str], *, cwd: Path, env: dict[str, str], ok: Sequence[int] = (0,)) -> Costs:
    """``runs`` runs of ``command`` (see :func:`child_cost`)."""
    return Costs(tuple(child_cost(command, cwd=cwd, env=env, ok=ok) for _ in range(runs)))


def best_cpu(repeats: int, run: Callable[[], float]) -> float:
    """The least of the CPU times (s) that ``repeats`` calls of ``run`` return, after one call not counted."""
    run()
    return min(run() for _ in range(repeats))


# --- JSBSim ---


@contextlib.contextmanager
def stdout_silenced() -> Iterator[None]:
    """Send file descriptor 1 to /dev/null: JSBSim writes its trim report there from C++, past ``sys.stdout``."""
    sys.stdout.flush()
    saved = os.dup(1)
    with Path(os.devnull).open("w", encoding="utf-8") as null:
        os.dup2(null.fileno(), 1)
        try:
            yield
        finally:
            os.dup2(saved, 1)
            os.close(saved)


def trimmed_c172p(output_dir: Path) -> Any:  # a jsbsim.FGFDMExec: jsbsim is imported when JSBSim flies
    """A JSBSim c172p trimmed straight and level, its mass held (recipe of ``shared/docs/jsbsim-notes.md``)."""
    os.environ["JSBSIM_DEBUG"] = "0"  # before the first FGFDMExec, or the banner goes to stdout
    import jsbsim  # noqa: PLC0415 - only JSBSim's flights need it

    with stdout_silenced():
        fdm = jsbsim.FGFDMExec(None)
        fdm.set_debug_level(0)
        fdm.set_output_path(str(output_dir))
        fdm.load_model(JSBSIM_AIRCRAFT)
        fdm.disable_input()
        fdm["ic/h-sl-ft"] = JSBSIM_ALTITUDE_FT
        fdm["ic/vc-kts"] = JSBSIM_SPEED_KCAS
        fdm["ic/psi-true-deg"] = 0.0
        fdm["ic/gamma-deg"] = 0.0
        fdm.run_ic()
        fdm["propulsion/set-running"] = -1
        fdm["propulsion/fuel_freeze"] = 1
        fdm.do_trim(1)
    if fdm["simulation/trim-completed"] != 1.0:
        raise RuntimeError("JSBSim's c172p did not trim")
    return fdm


def fly_jsbsim(fdm: Any, seconds: float) -> tuple[int, float]:
    """``fdm.run()`` alone for ``seconds`` of flight: the steps and their CPU time (s); raise if it diverged."""
    steps = round(seconds / float(fdm.get_delta_t()))
    run = fdm.run
    start = time.process_time()
    for _ in range(steps):
        run()
    cpu_s = time.process_time() - start
    altitude = fdm["position/h-sl-ft"]
    if not altitude > 0.0:  # NaN after a divergence, JSBSim does not stop
        raise RuntimeError(f"JSBSim's c172p did not stay in the air ({altitude} ft)")
    return steps, cpu_s


def jsbsim_flight(seconds: float) -> None:
    """Fly the trimmed c172p for ``seconds``: what a fresh ``--jsbsim-flight`` interpreter does."""
    with tempfile.TemporaryDirectory(prefix="flightsim-bench-") as tmp:
        fly_jsbsim(trimmed_c172p(Path(tmp)), seconds)


def jsbsim_timer(folder: Path) -> Callable[[], tuple[int, float]]:
    """One timed flight of JSBSim's ``fdm.run()`` alone over 10 minutes, from a fresh trim: (steps, CPU s)."""
    return lambda: fly_jsbsim(trimmed_c172p(folder), SHORT_S)


# --- flightsim ---


def flight_scenario(folder: Path, model: str, duration_s: float, log_rate_hz: float, extra_thrust_n: float = 0) -> Path:
    """The model's shipped scenario's aircraft, world and initial level trim, flown ``duration_s`` at dt 0.01 s.

    Without the scenario's control script; a log and a PNG figure asked for (``--no-log``, ``--no-plot`` drop
    them), the states logged at ``log_rate_hz``; ``extra_thrust_n`` more initial thrust.
    """
    import yaml  # noqa: PLC0415 - the --jsbsim-flight children need none of this

    from flightsim_cli.units import parse_quantity  # noqa: PLC0415

    data = yaml.safe_load(SOURCES[model].read_text(encoding="utf-8"))
    data.pop("controls", None)
    thrust_n = parse_quantity(data["initial"]["thrust"], "force") + extra_thrust_n
    name = f"bench-{model}-{duration_s:g}s-{log_rate_hz:g}hz" + (f"-plus{extra_thrust_n:g}n" if extra_thrust_n else "")
    data.update(
        name=name,
        description=f"{SOURCES[model].name}'s level trim for {duration_s:g} s, logged at {log_rate_hz:g} Hz",
        duration=f"{duration_s:g} s",
        dt=f"{DT_S:g} s",
        outputs={"log": True, "plot": True, "plot_format": "png", "log_rate": f"{log_rate_hz:g} Hz"},
    )
    data["initial"]["thrust"] = f"{thrust_n!r} N"
    path = folder / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


def model_timer(model: str, folder: Path) -> Callable[[], tuple[int, float]]:
    """One timed :func:`~flightsim_cli.runner.simulate_scenario` of the model's 10-minute flight: (steps, CPU s).

    No states are kept but the first and the last.
    """
    from flightsim_cli.runner import simulate_scenario  # noqa: PLC0415
    from flightsim_cli.scenario import load_scenario  # noqa: PLC0415

    scenario = load_scenario(flight_scenario(folder, model, SHORT_S, 0.1 / SHORT_S))

    def run() -> tuple[int, float]:
        start = time.process_time()
        result = simulate_scenario(scenario)
        cpu_s = time.process_time() - start
        if result.termination != "duration" or len(result.trajectory) != 2:
            raise RuntimeError(f"the {model} model's benchmark flight ended early ({result.termination})")
        return result.steps, cpu_s

    return run


def interleaved_speeds(repeats: int, timers: dict[str, Callable[[], tuple[int, float]]]) -> dict[str, float]:
    """Steps/s of each timer, its best of ``repeats`` after a warm-up; the timers take turns, repeat by repeat.

    Taking turns, rather than timing one after the other, spreads a busy spell of the machine over all of them.
    """
    for timer in timers.values():
        timer()
    best = dict.fromkeys(timers, math.inf)
    steps = dict.fromkeys(timers, 0)
    for _ in range(repeats):
        for name, timer in timers.items():
            steps[name], cpu_s = timer()
            best[name] = min(best[name], cpu_s)
    return {name: steps[name] / best[name] for name in timers}


def flightsim_command() -> list[str]:
    """The ``flightsim`` command of this interpreter (its console script, else ``python -m flightsim_cli``)."""
    script = Path(sys.executable).with_name("flightsim")
    return [str(script)] if script.is_file() else [sys.executable, "-m", "flightsim_cli"]


def stages(path: Path, folder: Path) -> dict[str, float]:
    """CPU time (s) of each stage of a run of the scenario ``path``, once, in this process.

    Imports made along the way count (mcap and matplotlib are imported when first needed, as in the CLI);
    the interpreter's start-up and the modules this process had already imported do not.
    """
    from flightsim_cli.runner import simulate_scenario, write_outputs  # noqa: PLC0415
    from flightsim_cli.scenario import load_scenario  # noqa: PLC0415

    folder.mkdir(parents=True, exist_ok=True)
    marks = [time.process_time()]
    scenario = load_scenario(path)
    marks.append(time.process_time())
    result = simulate_scenario(scenario)
    marks.append(time.process_time())
    write_outputs(scenario, result, folder, log=True, plot=False)
    marks.append(time.process_time())
    write_outputs(scenario, result, folder, log=False, plot=True)
    marks.append(time.process_time())
    names = ("load", "simulate", "log", "figure")
    return {name: marks[n + 1] - marks[n] for n, name in enumerate(names)}


START_PARTS = ("flightsim's modules", "numba's import", "the first flight (the cached loops loaded)")


def start_costs(path: Path) -> None:
    """A child's work: print the CPU (s) of each of :data:`START_PARTS` for the scenario ``path``, one line.

    What every flight's process pays before its first step, with the compile cache already written.
    """
    marks = [time.process_time()]
    from flightsim_cli.runner import simulate_scenario  # noqa: PLC0415
    from flightsim_cli.scenario import load_scenario  # noqa: PLC0415

    scenario = load_scenario(path)
    marks.append(time.process_time())
    import numba  # noqa: F401, PLC0415 - the import is what is measured

    marks.append(time.process_time())
    simulate_scenario(scenario)
    marks.append(time.process_time())
    print(" ".join(f"{later - earlier:.6f}" for earlier, later in itertools.pairwise(marks)))


def start_rows(bench: Bench) -> list[str]:
    """The note on what a flight's process pays before it flies (:func:`start_costs`, best of ``--runs``)."""
    path = flight_scenario(bench.folder, "paper", 1.0, 1.0)
    command = [sys.executable, "-m", "flightsim_cli.benchmark", "--start-costs", str(path)]
    bench.costs(command, 1)  # the compile cache written, if an earlier step has not
    runs = [
        [float(part) for part in subprocess.run(command, cwd=bench.folder, env=bench.env, check=True,
                                                capture_output=True, text=True).stdout.split()]
        for _ in range(bench.runs)
    ]  # fmt: skip
    best = [min(run[k] for run in runs) for k in range(len(START_PARTS))]
    parts = ", ".join(f"{name} {seconds:.2f} s" for name, seconds in zip(START_PARTS, best, strict=True))
    return [f"What a flight's process pays before its first step, its cache written (best of {bench.runs}): {parts}."]


def floor_timer() -> Callable[[], tuple[int, float]]:
    """One timed loop of the point-mass model's library calls alone, the air's density and alpha: (steps, CPU s).

    Each of an RK4 step's four evaluations calls both once, so the loop's calls over four are the steps they
    allow at most, whatever the rest of the step costs; a compiled loop of just those calls (at the benchmark
    flight's height, 914.4 m, and a small angle). It takes turns with JSBSim as the models do.
    """
    import numba  # noqa: PLC0415

    from flightsim_cli.core.atmosphere import deviated_density  # noqa: PLC0415
    from flightsim_cli.core.jit import compiled  # noqa: PLC0415
    from flightsim_cli.core.point_mass_model import angle_of  # noqa: PLC0415

    density, angle = compiled(deviated_density), compiled(angle_of)

    @numba.njit
    def library_calls(n: int) -> float:
        total = 0.0
        for i in range(n):
            total += density(914.4 + i * 1e-9, 0.0) + angle(0.01 + i * 1e-12, 0.9999)
        return total

    calls = 4_000_000

    def run() -> tuple[int, float]:
        start = time.process_time()
        library_calls(calls)
        return calls // 4, time.process_time() - start

    return run


def math_floor_note(floor_steps_per_s: float, jsbsim_steps_per_s: float) -> str:
    """The floor's note (:func:`floor_timer`): its CPU per RK4 step and the steps/s it allows, against JSBSim's."""
    return (
        "The point-mass model's floor: its step's four calls of the 1976 atmosphere's density and of alpha's "
        f"arctangent alone cost {1e9 / floor_steps_per_s:.0f} ns of CPU per RK4 step in a compiled loop, "
        f"{floor_steps_per_s:,.0f} steps/s at most ({floor_steps_per_s / jsbsim_steps_per_s:.1f}x JSBSim's, "
        "timed in turn with it)."
    )


IN_TURN = 4  # flights stepped in turn in one compiled loop (:func:`in_turn_timers`)
IN_TURN_STEPS = 400_000  # aircraft-steps of each timed call of :func:`in_turn_timers`


def in_turn_timers(folder: Path) -> dict[str, Callable[[], tuple[int, float]]]:
    """Timers of each model's bare RK4 step: one flight alone, and :data:`IN_TURN` flights in turn in one loop.

    The benchmark flight's equations and its trim's inputs, held (no script, no checks, no log): what a batched
    engine that steps aircraft together gains from the CPU running independent flights' work side by side,
    without vector instructions. Each returns (aircraft-steps, CPU s); they take turns with JSBSim as the
    models do.
    """
    from flightsim_cli.benchmark_loops import steps_alone, steps_in_turn  # noqa: PLC0415
    from flightsim_cli.core.jit import compiled  # noqa: PLC0415
    from flightsim_cli.scenario import load_scenario  # noqa: PLC0415

    timers = {}
    for model in SOURCES:
        flight, start = held_flight(load_scenario(flight_scenario(folder, model, SHORT_S, 0.1 / SHORT_S)))
        for name, loop, flights in (("alone", steps_alone, 1), ("in turn", steps_in_turn, IN_TURN)):
            timers[f"{model} {name}"] = _in_turn_timer(compiled(loop), flight, start, flights)
    return timers


def held_flight(scenario: Any) -> tuple[tuple[Any, ...], Any]:
    """The stepping loops' flight of ``scenario`` (no script): (its constants, gusts and held inputs), its start.

    The inputs are the trim's at t = 0, as stage inputs (:mod:`flightsim_cli.core.dynamics`); the start is the
    state vector (m, m/s) as an array.
    """
    import numpy as np  # noqa: PLC0415

    from flightsim_cli.core.simulation import initial_state_vector  # noqa: PLC0415

    dynamics = scenario.model().prepare(scenario.initial.heading_rad)
    inputs = scenario.inputs()
    pitch = float(inputs.pitch_rad(0.0))
    u = (0.0, float(inputs.thrust_n(0.0)), math.sin(pitch), math.cos(pitch), 0.0, 1.0)
    start = np.array(initial_state_vector(scenario.initial), dtype=float)
    return (dynamics.constants, dynamics.gusts, u), start


def _in_turn_timer(
    loop: Callable[..., None], flight: tuple[Any, ...], start: Any, flights: int
) -> Callable[[], tuple[int, float]]:
    """A timer of ``loop`` (:mod:`flightsim_cli.benchmark_loops`) flying ``flights`` copies of ``start``."""
    import numpy as np  # noqa: PLC0415

    def run() -> tuple[int, float]:
        states = np.tile(start, (IN_TURN, 1))
        began = time.process_time()
        loop(*flight, DT_S, IN_TURN_STEPS // flights, states)
        cpu_s = time.process_time() - began
        if not np.isfinite(states).all():
            raise RuntimeError("a flight of the stepping benchmark diverged")
        return IN_TURN_STEPS, cpu_s

    return run


def in_turn_note(speeds: dict[str, float]) -> str:
    """The note of :func:`in_turn_timers`: each model's CPU per aircraft-step alone and in turn, and the ratio."""
    parts = []
    for model in SOURCES:
        alone, in_turn = speeds[f"{model} alone"], speeds[f"{model} in turn"]
        parts.append(f"{model} {1e9 / alone:.0f} ns alone, {1e9 / in_turn:.0f} ns in turn ({in_turn / alone:.2f}x)")
    return (
        f"Aircraft stepped together, without vector instructions: each model's bare RK4 step (its trim's inputs "
        f"held), one flight alone and {IN_TURN} independent flights in turn in one compiled loop, CPU per "
        f"aircraft-step: {'; '.join(parts)}."
    )


def cache_contents(cache: Path) -> str:
    """What each folder of ``cache`` holds: ``pint 1 file (0.2 MB), matplotlib 1 file (0.1 MB)``, or ``nothing``."""
    held = []
    for folder in sorted(p for p in cache.iterdir() if p.is_dir()) if cache.is_dir() else []:
        files = [p for p in folder.rglob("*") if p.is_file()]
        size = sum(p.stat().st_size for p in files)
        held.append(f"{folder.name} {len(files)} file{'s' * (len(files) != 1)} ({size / 1e6:.1f} MB)")
    return ", ".join(held) or "nothing"


# --- the run ---


@dataclass(frozen=True)
class Report:
    """The rows of the table and the notes printed under it."""

    rows: tuple[Row, ...]
    notes: tuple[str, ...]

    @property
    def missed(self) -> bool:
        """Whether a target was missed."""
        return any(not row.target.met(row.value) for row in self.rows)


@dataclass(frozen=True)
class Bench:
    """Where the commands of a benchmark run: a temporary folder, its own caches, and the commands."""

    folder: Path
    runs: int

    @property
    def cache(self) -> Path:
        """The caches of every command run (``XDG_CACHE_HOME``), empty at first."""
        return self.folder / "cache"

    @property
    def env(self) -> dict[str, str]:
        """The environment of every command run: this one's, with the caches in :attr:`cache`.

        Python's own cache of compiled modules too (``PYTHONPYCACHEPREFIX``; ``PYTHONDONTWRITEBYTECODE`` is
        dropped if this environment sets it): a first run compiles every module it imports, later runs load them.
        """
        env = {**os.environ, "XDG_CACHE_HOME": str(self.cache), "NUMBA_CACHE_DIR": str(self.cache / "numba")}
        env.pop("PYTHONDONTWRITEBYTECODE", None)  # Python's default: compiled modules kept, as a user has them
        return {**env, "PYTHONPYCACHEPREFIX": str(self.cache / "python")}

    def costs(self, command: Sequence[str], runs: int | None = None, ok: Sequence[int] = (0,)) -> Costs:
        """``runs`` (default: ``--runs``) runs of ``command`` in the folder."""
        return costs(self.runs if runs is None else runs, command, cwd=self.folder, env=self.env, ok=ok)

    def flightsim(self, *args: str | Path) -> list[str]:
        """A ``flightsim`` command line."""
        return [*flightsim_command(), *map(str, args)]

    def jsbsim(self, seconds: float) -> list[str]:
        """The command line of JSBSim flying ``seconds`` in a fresh interpreter."""
        return [sys.executable, "-m", "flightsim_cli.benchmark", "--jsbsim-flight", f"{seconds:g}"]


def integration_rows(repeats: int, folder: Path) -> tuple[list[Row], list[str], float, dict[str, float]]:
    """The integration speed of each model and of JSBSim (steps/s, also returned), in this process.

    The notes: how they were timed, and the point-mass model's floor (:func:`floor_timer`), timed in turn too.
    """
    timers = {
        "jsbsim": jsbsim_timer(folder),
        **{model: model_timer(model, folder) for model in SOURCES},
        "floor": floor_timer(),
        **in_turn_timers(folder),
    }
    speeds = interleaved_speeds(repeats, timers)
    jsbsim, floor = speeds.pop("jsbsim"), speeds.pop("floor")
    in_turn = in_turn_note({name: speeds.pop(name) for name in list(speeds) if name.endswith(("alone", "in turn"))})
    rows = [
        Row(INTEGRATION[model], ours / jsbsim, f"{ours:,.0f} steps/s", f"{jsbsim:,.0f} steps/s")
        for model, ours in speeds.items()
    ]
    note = (
        f"Integration: {SHORT_S / DT_S:,.0f} RK4 steps per call (10 minutes at dt {DT_S:g} s), best of {repeats} "
        f"after a warm-up; JSBSim {SHORT_S * 120:,.0f} steps per repeat (10 minutes at 1/120 s), the same; "
        "JSBSim and the two models take turns, repeat by repeat."
    )
    return rows, [note, math_floor_note(floor, jsbsim), in_turn], jsbsim, speeds


def logged_rows(bench: Bench, logged: Path) -> tuple[list[Row], list[str]]:
    """The 10-minute flight logged every step, without and with the figure; their cold first runs.

    After the cold runs, the two and JSBSim's 10 minutes take turns, run by run: a busy spell of the machine
    then slows all three, not the one that was being timed (the figure's row once took 1.6 s more than the
    log's, in a block whose every figure run fell in one).
    """
    run = bench.flightsim("run", logged, "-q", "-o", "out")
    commands = {"log": [*run, "--no-plot"], "figure": run, "jsbsim": bench.jsbsim(SHORT_S)}
    cold_log = bench.costs(commands["log"], 1).runs[0]
    cold_caches = cache_contents(bench.cache)
    cold_figure = bench.costs(commands["figure"], 1).runs[0]
    turns = [{name: bench.costs(command, 1).runs[0] for name, command in commands.items()} for _ in range(bench.runs)]
    log, figure, flown = (Costs(tuple(turn[name] for turn in turns)) for name in commands)
    jsbsim = f"{flown.best_s:.2f} s flying the 10 minutes"
    rows = [Row(LOGGED, log.best_s, jsbsim=jsbsim), Row(FIGURE, figure.best_s, jsbsim=jsbsim)]
    notes = [
        f"10-minute runs: best of {bench.runs}, in turn with JSBSim's (median {log.median_s:.2f} s, with the figure "
        f"{figure.median_s:.2f} s). "
        f"Their first runs, every cache empty: {cold_log.cpu_s:.2f} s (the caches then held: {cold_caches}), "
        f"with the figure {cold_figure.cpu_s:.2f} s (then: {cache_contents(bench.cache)}).",
    ]
    return rows, notes


def command_rows(bench: Bench, logged: Path) -> tuple[list[Row], list[str]]:
    """``--help``, ``check`` of one scenario, and ``compare`` of two 10-minute logs (after :func:`logged_rows`)."""
    help_costs = bench.costs(bench.flightsim("--help"))
    check = bench.costs(bench.flightsim("check", CHECKED))
    candidate = flight_scenario(bench.folder, "paper", SHORT_S, 1 / DT_S, CANDIDATE_EXTRA_THRUST_N)
    bench.costs(bench.flightsim("run", candidate, "-q", "--no-plot", "-o", "out"), 1)
    logs = [bench.folder / "out" / f"{path.stem}.mcap" for path in (logged, candidate)]
    compare_run = bench.flightsim("compare", *logs, "--max-memory", COMPARE_MEMORY_LIMIT)
    compare = bench.costs(compare_run, ok=(0, 1))  # 1: the logs differ beyond tolerance
    rows = [
        Row(HELP, help_costs.best_s),
        Row(CHECK, check.best_s),
        Row(COMPARE_CPU, compare.best_s),
        Row(COMPARE_MEMORY, compare.peak_mib),
    ]
    notes = [
        f"--help, check {CHECKED.relative_to(REPO)}, compare: best of {bench.runs} (medians {help_costs.median_s:.2f}, "
        f"{check.median_s:.2f}, {compare.median_s:.2f} s); compare's logs: the 10-minute flight and the same with "
        f"{CANDIDATE_EXTRA_THRUST_N:g} N more thrust, {sum(p.stat().st_size for p in logs) / 1e6:.1f} MB in all; "
        f"compare is run with --max-memory {COMPARE_MEMORY_LIMIT}, so that no estimate refuses them.",
    ]
    return rows, notes


def sweep_file(folder: Path, model: str, runs: int = SWEEP_RUNS) -> Path:
    """A sweep of :data:`SWEEP_RUNS` flights of the model's benchmark flight (:func:`flight_scenario`), 60 s.

    Each flight's initial thrust is drawn within :data:`SWEEP_THRUST_SPREAD` of the trim's; the flights log
    at the default 20 Hz, as a user's would, for the rows' figures (the sweep writes no log and no figure).
    """
    import yaml  # noqa: PLC0415

    from flightsim_cli.units import parse_quantity  # noqa: PLC0415

    base = flight_scenario(folder, model, SWEEP_S, 20.0)
    thrust_n = parse_quantity(yaml.safe_load(base.read_text(encoding="utf-8"))["initial"]["thrust"], "force")
    low, high = (thrust_n * (1.0 + sign * SWEEP_THRUST_SPREAD) for sign in (-1, 1))
    sweep = {
        "name": f"bench-sweep-{model}" + ("" if runs == SWEEP_RUNS else f"-{runs}"),
        "scenario": base.name,
        "samples": runs,
        "seed": 1,
        "vary": {"initial.thrust": {"uniform": [f"{low!r} N", f"{high!r} N"]}},
    }
    path = folder / f"{sweep['name']}.yaml"
    path.write_text(yaml.safe_dump(sweep, sort_keys=False), encoding="utf-8")
    return path


def sweep_rows(bench: Bench, jsbsim_steps_per_s: float, speeds: dict[str, float]) -> tuple[list[Row], list[str]]:
    """Each model's sweep of :data:`SWEEP_RUNS` flights, whole process; the paper's again with ``-j 2``.

    Each is run ``--runs`` times, and the best taken: the least CPU time of the serial sweeps, the least wall
    time of the paper model's serial and ``-j 2`` sweeps (a shared machine only ever adds to either).
    ``speeds`` (steps/s of each model's integration) say how much of a run's CPU its steps alone take.
    """
    rows, notes, serial, serial_wall_s = [], [], {}, {}
    steps = SWEEP_RUNS * round(SWEEP_S / DT_S)
    for model in SOURCES:
        command = bench.flightsim("sweep", sweep_file(bench.folder, model), "-q", "--no-plot", "-o", "sweeps")
        runs = bench.costs(command).runs
        serial[model] = cost = min(runs, key=lambda run: run.cpu_s)
        serial_wall_s[model] = min(run.wall_s for run in runs)
        rate = steps / cost.cpu_s
        rows.append(
            Row(
                SWEEP[model],
                rate / jsbsim_steps_per_s,
                f"{rate:,.0f} aircraft-steps/s",
                f"{jsbsim_steps_per_s:,.0f} steps/s",
            )
        )
    command = bench.flightsim("sweep", sweep_file(bench.folder, "paper"), "-q", "--no-plot", "-o", "sweeps", "-j", "2")
    parallel_wall_s = min(run.wall_s for run in bench.costs(command).runs)
    paper_wall_s = serial_wall_s["paper"]
    rows.append(Row(DASK, paper_wall_s / parallel_wall_s, f"{parallel_wall_s:.1f} s against {paper_wall_s:.1f} s"))
    small = [
        bench.flightsim("sweep", sweep_file(bench.folder, "paper", PAIR_RUNS), "-q", "--no-plot", "-o", o) for o in "ab"
    ]
    alone = bench.costs(small[0]).best_s
    slowdown = min(sum(run.cpu_s for run in pair(bench, *small)) / 2 for _ in range(bench.runs)) / alone
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    fixed = dask_fixed_cost(bench)
    cpu = ", ".join(f"{model} {cost.cpu_s:.1f} s" for model, cost in serial.items())
    run_steps = round(SWEEP_S / DT_S)
    per_run = ", ".join(
        f"{model} {cost.cpu_s / SWEEP_RUNS * 1e3:.2f} ms, of which its {run_steps:,} steps at the integration's "
        f"rate {run_steps / speeds[model] * 1e3:.2f} ms"
        for model, cost in serial.items()
    )
    notes.append(
        f"Sweeps: {SWEEP_RUNS:,} flights each ({steps:,} aircraft-steps), the initial thrust drawn within "
        f"{SWEEP_THRUST_SPREAD:.0%} of the trim's, best of {bench.runs} each; CPU {cpu}; a run's CPU (the whole "
        f"process over the runs): {per_run}. -j 2: the least wall time of {bench.runs} sweeps with it and of "
        f"{bench.runs} without, on this machine's {usable} usable CPUs, whatever else runs on them (the target "
        f"is for 2 idle cores). Two serial sweeps of {PAIR_RUNS:,} paper-model flights started "
        f"together each took {slowdown:.2f}x the CPU of one alone (best of {bench.runs}), so on this machine "
        f"`-j 2` can be at most {2 / slowdown:.2f}x faster than serial, before Dask's own costs. {fixed}"
    )
    return rows, notes


def dask_fixed_cost(bench: Bench) -> str:
    """What ``-j 2`` costs whatever the sweep: the wall time of a sweep of :data:`TINY_RUNS` runs, serial and on Dask.

    The difference is the local cluster's start, its workers' own (each imports Dask, flightsim and numba and
    loads the compiled loops) and its close, best of ``bench.runs``.
    """
    tiny = sweep_file(bench.folder, "paper", TINY_RUNS)
    serial = bench.costs(bench.flightsim("sweep", tiny, "-q", "--no-plot", "-o", "tiny")).runs
    on_dask = bench.costs(bench.flightsim("sweep", tiny, "-q", "--no-plot", "-o", "tiny", "-j", "2")).runs
    serial_s, dask_s = (min(run.wall_s for run in runs) for runs in (serial, on_dask))
    return (
        f"Dask's fixed cost: a sweep of {TINY_RUNS} flights took {dask_s:.2f} s of wall time with `-j 2`, "
        f"{serial_s:.2f} s serial (best of {bench.runs})."
    )


def long_rows(bench: Bench) -> tuple[list[Row], list[str]]:
    """The 6-hour flight of each model against JSBSim's, each in a fresh process, best of ``bench.runs``.

    JSBSim's flight is timed as often as ours, so that the noise of a busy machine favours neither.
    """
    jsbsim = bench.costs(bench.jsbsim(LONG_S)).best_s
    rows = []
    for model in SOURCES:
        path = flight_scenario(bench.folder, model, LONG_S, LONG_LOG_RATE_HZ)
        ours = bench.costs(bench.flightsim("run", path, "-q", "--no-log", "--no-plot")).best_s
        rows.append(Row(LONG_FLIGHT[model], jsbsim / ours, f"{ours:.2f} s", f"{jsbsim:.2f} s"))
    notes = [
        f"6-hour flights: best of {bench.runs} each, JSBSim's too, {LONG_S / DT_S:,.0f} steps, the states kept at "
        f"{LONG_LOG_RATE_HZ:g} Hz for the summary; JSBSim {LONG_S * 120:,.0f} steps.",
    ]
    return rows, notes


def pair(bench: Bench, first: Sequence[str], second: Sequence[str]) -> tuple[ChildCost, ChildCost]:
    """Two commands started together, each measured as :func:`child_cost` measures one."""
    with ThreadPoolExecutor(2) as threads:
        started = [threads.submit(bench.costs, command, 1) for command in (first, second)]
        return started[0].result().runs[0], started[1].result().runs[0]


def measure(repeats: int, runs: int) -> Report:
    """Measure everything (the module's docstring says what and how) and return the rows and notes."""
    with tempfile.TemporaryDirectory(prefix="flightsim-bench-") as tmp:
        bench = Bench(Path(tmp), runs)
        integration, (note, floor, in_turn), jsbsim, speeds = integration_rows(repeats, bench.folder)
        logged = flight_scenario(bench.folder, "paper", SHORT_S, 1 / DT_S)
        parts = [
            logged_rows(bench, logged),
            command_rows(bench, logged),
            long_rows(bench),
            sweep_rows(bench, jsbsim, speeds),
        ]
        start = start_rows(bench)
        stage_times = stages(logged, bench.folder / "stages")
    rows = {row.target: row for row in [*integration, *(row for part_rows, _ in parts for row in part_rows)]}
    where = ", ".join(f"{name} {seconds:.2f} s" for name, seconds in stage_times.items())
    notes = [note, *(n for _, part_notes in parts for n in part_notes)]
    notes.append(f"Where the logged 10-minute run goes, in one process: {where}.")
    notes.extend([*start, floor, in_turn])
    return Report(tuple(rows[target] for target in TARGETS), tuple(notes))


# --- printing ---


def cpu_name() -> str:
    """The processor's model name (Linux: /proc/cpuinfo), else what ``platform`` knows."""
    with contextlib.suppress(OSError):
        for line in Path("/proc/cpuinfo").read_text(encoding="utf-8").splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    return platform.processor() or platform.machine()


def package_version(name: str) -> str:
    """The installed version of ``name``, or ``not installed``."""
    try:
        return version(name)
    except PackageNotFoundError:
        return "not installed"


def commit() -> str:
    """The repository's commit, marked when the working tree has changes; ``unknown`` outside git."""
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=REPO, capture_output=True, check=True)
        status = subprocess.run(["git", "status", "--porcelain"], cwd=REPO, capture_output=True, check=True)
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return head.stdout.decode().strip() + (" with uncommitted changes" if status.stdout.strip() else "")


def machine() -> list[tuple[str, str]]:
    """What the numbers were measured on, and when."""
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return [
        ("date", datetime.datetime.now(datetime.UTC).date().isoformat()),
        ("commit", commit()),
        ("cpu", f"{cpu_name()}, {os.cpu_count()} logical CPUs ({usable} usable)"),
        ("system", platform.platform()),
        ("python", f"{platform.python_implementation()} {platform.python_version()}"),
        ("packages", ", ".join(f"{name} {package_version(name)}" for name in PACKAGES)),
    ]


def text_table(report: Report) -> list[str]:
    """The table in columns of fixed width, then the notes."""
    cells = [COLUMNS, *(row.cells() for row in report.rows)]
    widths = [max(len(row[n]) for row in cells) for n in range(len(COLUMNS))]
    lines = ["  ".join(cell.ljust(width) for cell, width in zip(row, widths, strict=True)).rstrip() for row in cells]
    return [*lines, "", *report.notes]


def markdown_block(report: Report, measured_on: list[tuple[str, str]]) -> list[str]:
    """The README's block: the machine and the date, the table, the notes, between the markers."""
    facts = dict(measured_on)
    heading = (
        f"`make bench` on {facts['date']} (commit {facts['commit']}): {facts['cpu']}; {facts['system']}; "
        f"{facts['python']}; {facts['packages']}. CPU time throughout."
    )
    table = [
        f"| {' | '.join(COLUMNS)} |",
        f"|{'---|' * len(COLUMNS)}",
        *(f"| {' | '.join(row.cells())} |" for row in report.rows),
    ]
    return [README_START, heading, "", *table, "", *(f"- {note}" for note in report.notes), README_END]


def update_readme(block: list[str], readme: Path = README) -> None:
    """Replace the block of ``readme``, its markers included, with ``block`` (which begins and ends with them).

    SystemExit unless ``readme`` holds each marker once, the end after the start (:func:`block_parts`).
    """
    before, _, after = block_parts(readme.read_text(encoding="utf-8"), README_START, README_END, str(readme))
    readme.write_text(before + "\n".join(block) + after, encoding="utf-8")


def main(argv: list[str] | None = None) -> int:
    """Measure, print the table; exit status 1 only with ``--check`` and a missed target."""
    parser = argparse.ArgumentParser(prog="python -m flightsim_cli.benchmark", description=__doc__.split("\n")[0])
    parser.add_argument("--repeats", type=int, default=5, help="timed repeats in this process (default 5)")
    parser.add_argument("--runs", type=int, default=3, help="timed runs of each whole command (default 3)")
    parser.add_argument("--check", action="store_true", help="exit 1 if a target is missed")
    parser.add_argument("--markdown", action="store_true", help="also print the table as the README shows it")
    parser.add_argument("--update-readme", action="store_true", help="write that table into README.md")
    parser.add_argument(
        "--jsbsim-flight", type=float, metavar="SECONDS", help="only fly JSBSim's c172p this long (a child's work)"
    )
    parser.add_argument(
        "--start-costs", type=Path, metavar="SCENARIO", help="only print what a flight's process pays to start"
    )
    parser.add_argument("--spawn", type=Path, metavar="RESULT", help="only run the command after --, measured")
    parser.add_argument("command", nargs="*", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.spawn is not None:
        spawn(args.spawn, args.command)
        return 0
    if args.start_costs is not None:
        start_costs(args.start_costs)
        return 0
    if args.jsbsim_flight is not None:
        jsbsim_flight(args.jsbsim_flight)
        return 0
    measured_on = machine()
    print("flightsim benchmark: issue 10's targets, CPU time, JSBSim measured in the same run")
    for label, value in measured_on:
        print(f"  {label:<9} {value}")
    print(flush=True)
    report = measure(max(1, args.repeats), max(1, args.runs))
    print("\n".join(text_table(report)))
    block = markdown_block(report, measured_on)
    if args.markdown:
        print("\n" + "\n".join(block))
    if args.update_readme:
        update_readme(block)
        print(f"\n{README} updated")
    return 1 if args.check and report.missed else 0


if __name__ == "__main__":
    raise SystemExit(main())
