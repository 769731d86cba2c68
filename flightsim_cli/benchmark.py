"""``make bench``: how fast the paper's model integrates, against JSBSim, and how long a whole run takes.

Measured, in this order, and printed as a table with the targets:

1. the model's integration speed (steps/s): :func:`flightsim_cli.core.simulation.simulate` on
   ``scenarios/climb.yaml`` as shipped (RK4, dt = 0.01 s, 6000 steps), logging off (``log_every_steps``
   larger than the run: only the first and last states are kept, nothing is written); the whole call is
   timed, stage-input preparation included; best of ``--repeats``;
2. JSBSim's speed (steps/s): the c172p trimmed straight and level at 3000 ft, 95 KCAS, then ``fdm.run()``
   alone in a loop for 60 s of flight at JSBSim's own dt (1/120 s), in the same process; best of ``--repeats``
   (``shared/docs/jsbsim-notes.md``, "Speed": ~180k steps/s on this kind of machine, noisy +-30%);
3. their ratio (target: >= 1);
4. the wall time of a whole ``flightsim run`` in a fresh interpreter (``python -m flightsim_cli run``,
   start-up included) of a 10-minute flight at 100 Hz: climb.yaml's aircraft and initial level trim with
   duration 600 s, dt 0.01 s (60 000 RK4 steps), writing the MCAP log and the PNG figure; median of ``--runs``
   after an untimed warm-up (target: < 2 s). The log is written at 20 Hz (climb.yaml's rate and the format's
   default); the same run logging every step (100 Hz) is reported too, outside ``--check``;
5. where the time of that run goes: loading, simulating, the log and the figure, once, in this process.

It is a measurement, not a test: it exits 0 whatever the numbers, unless ``--check`` is given, when a
missed target exits 1.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from flightsim_cli.core.simulation import simulate
from flightsim_cli.scenario import load_scenario

REPO = Path(__file__).resolve().parent.parent
CLIMB = REPO / "scenarios" / "climb.yaml"
NO_LOGGING = 10**12  # log_every_steps beyond any run: only the first and the last state are kept

RATIO_TARGET = 1.0  # model steps/s over JSBSim steps/s, at least (the target)
WHOLE_RUN_TARGET_S = 2.0  # s, a whole 10-minute run with log and figure, at most (the target)
WHOLE_RUN_DURATION_S = 600.0  # s: 10 minutes
WHOLE_RUN_DT_S = 0.01  # s: 100 Hz
WHOLE_RUN_LOG_RATE_HZ = 100.0  # Hz: every step logged (the stricter reading, reported but not in --check)
DEFAULT_LOG_RATE_HZ = 20.0  # Hz: climb.yaml's log rate, and the scenario format's default

JSBSIM_AIRCRAFT = "c172p"
JSBSIM_ALTITUDE_FT = 3000.0  # ft; c172p trims at 3000 ft from 50 to 125 KCAS (jsbsim-notes)
JSBSIM_SPEED_KCAS = 95.0  # kt
JSBSIM_FLIGHT_S = 60.0  # s of flight per timed repeat


@dataclass(frozen=True)
class Speed:
    """Best-of-N integration speed: ``steps`` per repeat, the best wall time (s) and the step dt (s)."""

    steps: int
    best_s: float
    dt_s: float

    @property
    def steps_per_s(self) -> float:
        """Integration steps per second of wall time (best repeat)."""
        return self.steps / self.best_s


def best_of(repeats: int, run: Callable[[], int]) -> tuple[int, float]:
    """Call ``run`` (which returns its step count) ``repeats`` times; steps and the shortest wall time (s)."""
    times, steps = [], 0
    for _ in range(repeats):
        start = time.perf_counter()
        steps = run()
        times.append(time.perf_counter() - start)
    return steps, min(times)


def model_speed(repeats: int, integrator: str | None = None) -> Speed:
    """Steps/s of :func:`simulate` on climb.yaml (its integrator unless ``integrator`` is given), no logging."""
    from flightsim_cli.core.integrators import INTEGRATORS  # noqa: PLC0415

    scenario = load_scenario(CLIMB)
    step = scenario.step if integrator is None else INTEGRATORS[integrator]
    model, inputs = scenario.model(), scenario.inputs()

    def run() -> int:
        result = simulate(model, inputs, scenario.initial, scenario.duration_s, scenario.dt_s, step, NO_LOGGING)
        if result.termination != "duration" or len(result.trajectory) != 2:
            raise RuntimeError(f"the benchmark flight ended early ({result.termination})")
        return result.steps

    run()  # warm-up
    steps, best = best_of(repeats, run)
    return Speed(steps, best, scenario.dt_s)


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


def trimmed_c172p(output_dir: Path) -> Any:  # a jsbsim.FGFDMExec: jsbsim is imported lazily
    """A JSBSim c172p trimmed straight and level (recipe of ``shared/docs/jsbsim-notes.md``)."""
    os.environ["JSBSIM_DEBUG"] = "0"  # before the first FGFDMExec, or the banner goes to stdout
    import jsbsim  # noqa: PLC0415 - only the benchmark and validation need it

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
        fdm.do_trim(1)
    if fdm["simulation/trim-completed"] != 1.0:
        raise RuntimeError("JSBSim's c172p did not trim")
    return fdm


def jsbsim_speed(repeats: int) -> Speed:
    """Steps/s of JSBSim's ``fdm.run()`` alone, c172p from a fresh trim each repeat."""
    times, steps, dt_s = [], 0, math.nan
    with tempfile.TemporaryDirectory(prefix="flightsim-bench-") as tmp:
        for _ in range(repeats + 1):  # the first is a warm-up
            fdm = trimmed_c172p(Path(tmp))
            dt_s = float(fdm.get_delta_t())
            steps = round(JSBSIM_FLIGHT_S / dt_s)
            run = fdm.run
            start = time.perf_counter()
            for _ in range(steps):
                run()
            times.append(time.perf_counter() - start)
            if not math.isfinite(fdm["position/h-sl-ft"]):
                raise RuntimeError("JSBSim's c172p diverged during the benchmark")
    return Speed(steps, min(times[1:]), dt_s)


def ten_minute_scenario(folder: Path, log_rate_hz: float) -> Path:
    """climb.yaml's world, model, aircraft and initial state (its level trim), flown for 10 minutes at 100 Hz.

    Without climb.yaml's control script: held for 10 minutes, its 5 deg nose-up at 1500 N sinks the paper's
    model into the ground within them (the vertical motion is undamped, and there L / cos(alpha) < W).
    """
    data = yaml.safe_load(CLIMB.read_text(encoding="utf-8"))
    data.pop("controls", None)
    data["name"] = name = f"bench-10min-log{log_rate_hz:g}hz"
    data["description"] = f"climb.yaml's level trim flown for 10 minutes at 100 Hz, logged at {log_rate_hz:g} Hz"
    data["duration"] = f"{WHOLE_RUN_DURATION_S:g} s"
    data["dt"] = f"{WHOLE_RUN_DT_S:g} s"
    data["outputs"] = {"log": True, "plot": True, "plot_format": "png", "log_rate": f"{log_rate_hz:g} Hz"}
    path = folder / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


@dataclass(frozen=True)
class WholeRun:
    """Wall times (s) of the timed ``flightsim run`` calls, and what the last one did and wrote."""

    log_rate_hz: float
    times_s: tuple[float, ...]
    steps: int
    samples_logged: int
    log_bytes: int
    figure_bytes: int

    @property
    def median_s(self) -> float:
        """Median wall time (s)."""
        return statistics.median(self.times_s)


def whole_run(log_rate_hz: float, repeats: int, *, warm_up: bool) -> WholeRun:
    """Time ``python -m flightsim_cli run`` on the 10-minute scenario: interpreter start-up, log and figure."""
    with tempfile.TemporaryDirectory(prefix="flightsim-bench-") as tmp:
        folder = Path(tmp)
        path = ten_minute_scenario(folder, log_rate_hz)
        out, summary = folder / "out", folder / "summary.json"
        command = [sys.executable, "-m", "flightsim_cli", "run", str(path), "--output-dir", str(out)]
        command += ["--summary-json", str(summary), "--quiet"]
        times = []
        for n in range(repeats + int(warm_up)):  # a warm-up: disk cache, matplotlib's font cache
            start = time.perf_counter()
            done = subprocess.run(command, capture_output=True, text=True, check=False, cwd=folder)
            elapsed = time.perf_counter() - start
            if done.returncode != 0:
                raise RuntimeError(f"flightsim run failed ({done.returncode}): {done.stderr.strip()}")
            if n or not warm_up:
                times.append(elapsed)
        run = json.loads(summary.read_text(encoding="utf-8"))["runs"][0]
        if run["termination"] != "duration":
            raise RuntimeError(f"the 10-minute benchmark flight ended early ({run['termination']})")
        scenario = load_scenario(path)
        steps, every = int(run["steps"]), scenario.log_every_steps
        samples = steps // every + 1 + int(steps % every != 0)  # every n-th state, the first and the last
        log, figure = out / f"{scenario.name}.mcap", out / f"{scenario.name}.png"
        return WholeRun(log_rate_hz, tuple(times), steps, samples, log.stat().st_size, figure.stat().st_size)


def stages(log_rate_hz: float) -> dict[str, float]:
    """Wall time (s) of each stage of the 10-minute run, once, in this process.

    Imports made along the way count (mcap and matplotlib are imported when first needed, as in the CLI);
    the interpreter start-up and the modules this benchmark had already imported do not.
    """
    from flightsim_cli.runner import simulate_scenario, write_outputs  # noqa: PLC0415

    with tempfile.TemporaryDirectory(prefix="flightsim-bench-") as tmp:
        folder = Path(tmp)
        path = ten_minute_scenario(folder, log_rate_hz)
        marks = [time.perf_counter()]
        scenario = load_scenario(path)
        marks.append(time.perf_counter())
        result = simulate_scenario(scenario)
        marks.append(time.perf_counter())
        write_outputs(scenario, result, folder, log=True, plot=False)
        marks.append(time.perf_counter())
        write_outputs(scenario, result, folder, log=False, plot=True)
        marks.append(time.perf_counter())
    return dict(zip(("load", "simulate", "log", "figure"), np.diff(marks).tolist(), strict=True))


def cpu_name() -> str:
    """The processor's model name (Linux: /proc/cpuinfo), else what ``platform`` knows."""
    with contextlib.suppress(OSError):
        for line in Path("/proc/cpuinfo").read_text(encoding="utf-8").splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    return platform.processor() or platform.machine()


def machine() -> list[tuple[str, str]]:
    """What the numbers were measured on."""
    import jsbsim  # noqa: PLC0415

    affinity = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return [
        ("platform", platform.platform()),
        ("cpu", f"{cpu_name()}; {os.cpu_count()} logical CPUs, {affinity} usable"),
        ("python", f"{platform.python_implementation()} {platform.python_version()}"),
        ("numpy", np.__version__),
        ("jsbsim", jsbsim.__version__),
    ]


def verdict(ok: bool) -> str:
    """PASS or MISS."""
    return "PASS" if ok else "MISS"


def main(argv: list[str] | None = None) -> int:
    """Measure, print the table; exit status 1 only with ``--check`` and a missed target."""
    parser = argparse.ArgumentParser(prog="python -m flightsim_cli.benchmark", description=__doc__.split("\n")[0])
    parser.add_argument("--repeats", type=int, default=7, help="timed repeats of the speed measurements (default 7)")
    parser.add_argument("--runs", type=int, default=3, help="timed repeats of each whole run (default 3)")
    parser.add_argument("--check", action="store_true", help="exit 1 if a target is missed")
    args = parser.parse_args(argv)
    repeats, runs = max(1, args.repeats), max(1, args.runs)

    print("flightsim benchmark")
    for label, value in machine():
        print(f"  {label:<9} {value}")
    print(flush=True)

    model = model_speed(repeats)
    euler = model_speed(repeats, "semi-implicit-euler")
    jsb = jsbsim_speed(repeats)
    ratio = model.steps_per_s / jsb.steps_per_s
    default_log = whole_run(DEFAULT_LOG_RATE_HZ, runs, warm_up=True)
    full_log = whole_run(WHOLE_RUN_LOG_RATE_HZ, runs, warm_up=False)
    parts = stages(DEFAULT_LOG_RATE_HZ)

    ratio_ok = ratio >= RATIO_TARGET
    run_ok = default_log.median_s < WHOLE_RUN_TARGET_S
    rows = [
        (
            f"model: simulate(), climb.yaml, RK4, dt {model.dt_s:g} s, no log",
            f"{model.steps_per_s:,.0f} steps/s",
            "",
            "",
        ),
        ("  same, semi-implicit Euler (for information)", f"{euler.steps_per_s:,.0f} steps/s", "", ""),
        (f"JSBSim {JSBSIM_AIRCRAFT} fdm.run(), dt 1/{1 / jsb.dt_s:.0f} s", f"{jsb.steps_per_s:,.0f} steps/s", "", ""),
        ("ratio model / JSBSim", f"{ratio:.2f}", f">= {RATIO_TARGET:g}", verdict(ratio_ok)),
        (
            f"flightsim run: 10 min at 100 Hz, log at {DEFAULT_LOG_RATE_HZ:g} Hz + figure",
            f"{default_log.median_s:.2f} s",
            f"< {WHOLE_RUN_TARGET_S:g} s",
            verdict(run_ok),
        ),
        (
            f"  same, log at {WHOLE_RUN_LOG_RATE_HZ:g} Hz (every step; not in --check)",
            f"{full_log.median_s:.2f} s",
            f"< {WHOLE_RUN_TARGET_S:g} s",
            verdict(full_log.median_s < WHOLE_RUN_TARGET_S),
        ),
    ]
    width = max(len(r[0]) for r in rows)
    print(f"{'measurement':<{width}}  {'value':>16}  {'target':>7}  result")
    for label, value, target, result in rows:
        print(f"{label:<{width}}  {value:>16}  {target:>7}  {result}")
    print()
    print(f"model: {model.steps} steps per call, best of {repeats} after a warm-up")
    print(
        f"JSBSim: {jsb.steps} steps ({JSBSIM_FLIGHT_S:g} s) of level flight trimmed at {JSBSIM_SPEED_KCAS:g} KCAS, "
        f"{JSBSIM_ALTITUDE_FT:g} ft; best of {repeats} after a warm-up"
    )
    for run in (default_log, full_log):
        times = ", ".join(f"{t:.2f}" for t in run.times_s)
        print(
            f"whole run, log at {run.log_rate_hz:g} Hz: median of {len(run.times_s)} fresh interpreters ({times} s); "
            f"{run.steps} steps, log {run.samples_logged} samples {run.log_bytes / 1e6:.1f} MB, "
            f"figure {run.figure_bytes / 1e3:.0f} kB"
        )
    breakdown = ", ".join(f"{name} {seconds:.2f} s" for name, seconds in parts.items())
    print(f"stages of the {DEFAULT_LOG_RATE_HZ:g} Hz-log run, once, in this process: {breakdown}")
    rest = default_log.median_s - sum(parts.values())
    print(f"  the rest of the whole run (interpreter start-up, imports, the scenario's units): ~{rest:.2f} s")
    missed = not (ratio_ok and run_ok)
    return 1 if args.check and missed else 0


if __name__ == "__main__":
    raise SystemExit(main())
