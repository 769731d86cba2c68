"""Shared test fixtures: paths of the repository and the shipped scenarios, a scenario writer, the CLI runner,
and for the tests of comparison verdicts: logs written from made-up trajectories and the tolerance rule recomputed
from the figures a comparison reports."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import textwrap
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
import pytest
from click.testing import CliRunner, Result

from flightsim_cli.cli import main
from flightsim_cli.core.trajectory import COLUMN_NAMES, Event, Trajectory
from flightsim_cli.mcap_log import write_log

if TYPE_CHECKING:
    from flightsim_cli.validation.jsbsim_calibration import AircraftCalibration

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


def foxglove_check(path: Path) -> dict[str, Any]:
    """Read ``path`` with Foxglove's own MCAP reader (``shared/tools/mcap-check``) and return its report.

    Fails on any error it reports. Skips (with the reason) where the tool or node is not on this machine:
    CI lays shared/ beside the clone and has node, so there it always runs.
    """
    if not MCAP_CHECK.exists():
        pytest.skip(f"Foxglove's reader {MCAP_CHECK} is not beside this checkout")
    if shutil.which("node") is None:
        pytest.skip("mcap-check needs node and npm (Foxglove's TypeScript MCAP reader), which are not installed")
    result = _mcap_check(path)
    assert result.returncode == 0, f"mcap-check rejects {path}:\nstdout: {result.stdout}\nstderr: {result.stderr}"
    return json.loads(result.stdout.strip().splitlines()[-1])


MCAP_CHECK_ATTEMPTS = 3
# s: a read takes about a second, so a hang costs this much; the first call installs the reader with npm (600 s)
MCAP_CHECK_TIMEOUT_S = 30


def _mcap_check(path: Path) -> subprocess.CompletedProcess[str]:
    """One mcap-check of ``path``, tried again where node hangs.

    node has been seen to hang now and then after a good read, asleep in a futex with the file closed (the
    same file read again at once passes). A hang is retried; a report that the file is bad is not.
    """
    installed = (
        Path(os.environ.get("MCAP_CHECK_CACHE", "/tmp/mcapcheck")) / "node_modules" / "@mcap" / "core"
    ).is_dir()
    timeout = MCAP_CHECK_TIMEOUT_S if installed else 600
    command = [str(MCAP_CHECK), str(path)]
    for _ in range(MCAP_CHECK_ATTEMPTS - 1):
        try:
            return subprocess.run(command, capture_output=True, text=True, timeout=timeout, check=False)
        except subprocess.TimeoutExpired:
            continue
    return subprocess.run(command, capture_output=True, text=True, timeout=timeout, check=False)


def foxglove_decode(path: Path) -> dict[str, list[dict[str, Any]]]:
    """Every message of ``path`` decoded as Foxglove decodes it (protobufjs from the schemas; JSON), by topic.

    Runs ``tests/foxglove_decode.js`` with the node packages that ``mcap-check`` installs (run first here).
    """
    foxglove_check(path)
    modules = Path(os.environ.get("MCAP_CHECK_CACHE", "/tmp/mcapcheck")) / "node_modules"
    script = Path(__file__).with_name("foxglove_decode.js")
    env = {**os.environ, "NODE_PATH": str(modules)}
    result = subprocess.run(
        ["node", str(script), str(path)], capture_output=True, text=True, timeout=600, check=False, env=env
    )
    assert result.returncode == 0, f"Foxglove's decoders reject {path}:\n{result.stderr}"
    return json.loads(result.stdout)


def invoke(*args: str | Path) -> Result:
    """Run ``flightsim ARGS`` in-process with click's runner; asserts that no traceback came out."""
    result = CliRunner().invoke(main, [str(a) for a in args], prog_name="flightsim")
    assert "Traceback" not in result.output + result.stderr, result.output + result.stderr
    return result


def describe(result: Result) -> str:
    """Everything a command printed, for a failed assertion's message."""
    return (
        f"exit {result.exit_code}\nstdout:\n{result.stdout}\nstderr:\n{result.stderr}\nexception: {result.exception!r}"
    )


# --- verdicts of comparisons, recomputed from the figures and the limits ---
#
# The project's rule for tests of a verdict: recompute it from the figures and the limits instead of reading the
# code's own pass flag, and put a value just inside and just outside each band. These helpers hold the rule
# (|candidate - baseline| <= abs + rel * |baseline|, numpy.isclose's) and the documented default limits, written
# out here independently of flightsim_cli.tolerances.


class Limit(NamedTuple):
    """A tolerance as a test states it: ``abs_tol`` in the field's unit, ``rel_tol`` a fraction of |baseline|."""

    abs_tol: float
    rel_tol: float = 0.0

    def band(self, baseline: float) -> float:
        """The largest |candidate - baseline| that passes at ``baseline``: abs + rel * |baseline|."""
        return self.abs_tol + self.rel_tol * abs(baseline)


# The defaults as README.md ("Regression comparisons") documents them, per quantity (the kinds of units.py).
DOCUMENTED_LIMITS: dict[str, Limit] = {
    "time": Limit(1e-3),  # s: span ends and event times
    "length": Limit(0.01, 1e-6),  # m
    "speed": Limit(1e-3, 1e-6),  # m/s
    "angle": Limit(1e-3),  # deg, no relative part
    "angular_rate": Limit(1e-3, 1e-6),  # deg/s
    "force": Limit(0.1, 1e-6),  # N
    "acceleration": Limit(1e-4, 1e-6),  # m/s^2
    "dimensionless": Limit(1e-5, 1e-6),  # load factor, C_L, C_D
    "density": Limit(1e-6, 1e-6),  # kg/m^3
}


def within(difference: float | None, baselines: Iterable[float], limit: Limit) -> bool:
    """Whether a difference of size ``difference`` is within ``limit`` at every one of ``baselines``.

    ``None`` is how the JSON writes an infinite difference (a number against a null): beyond any band.
    """
    if difference is None:
        return False
    return all(abs(difference) <= limit.band(b) for b in baselines)


def check_field_verdict(entry: dict[str, Any], baselines: Sequence[float], limit: Limit) -> bool:
    """The verdict of one field of a compare JSON report, recomputed from its largest difference and ``limit``.

    ``entry`` is one of the report's ``fields``; ``baselines`` the baseline's values at the compared times, over
    which the test made the difference the same size. Asserts that the report applied ``limit`` and that its own
    pass flag agrees with the recomputed verdict, which it returns.
    """
    name = entry["field"]
    assert (entry["abs_tolerance"], entry["rel_tolerance"]) == pytest.approx(tuple(limit), rel=1e-12), name
    verdict = within(entry["max_abs_difference"], baselines, limit)
    assert entry["passed"] is verdict, f"{name}: the report says passed={entry['passed']}, recomputed {verdict}"
    return verdict


def check_final_verdict(entry: dict[str, Any], limit: Limit) -> bool:
    """The verdict of one field of a report's ``final`` state, recomputed from its difference and baseline value.

    A null baseline and candidate (both not finite) are the same; a null against a number is infinitely apart.
    Asserts that the report's flag agrees; returns the recomputed verdict.
    """
    baseline, candidate = entry["baseline"], entry["candidate"]
    if baseline is None or candidate is None:
        verdict = baseline is None and candidate is None
    else:
        verdict = within(entry["difference"], [baseline], limit)
    assert entry["passed"] is verdict, f"final {entry['field']}: passed={entry['passed']}, recomputed {verdict}"
    return verdict


# --- logs of made-up flights ---


def flat_trajectory(time_s: Sequence[float], events: Sequence[Event] = (), **columns: Sequence[float]) -> Trajectory:
    """A trajectory at ``time_s`` (s) with every column 0 but those given (SI units, radians)."""
    time = np.asarray(time_s, dtype=float)
    data = {name: np.zeros_like(time) for name in COLUMN_NAMES}
    data.update({name: np.asarray(values, dtype=float) for name, values in columns.items()})
    return Trajectory({**data, "time_s": time}, tuple(events))


def write_trajectory_log(path: Path, trajectory: Trajectory) -> Path:
    """Write ``trajectory`` as a flightsim log at ``path`` (origin on the equator, no scenario attached)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    write_log(path, trajectory, origin_latitude_deg=0.0, origin_longitude_deg=0.0, origin_altitude_m=0.0, metadata={})
    return path


@pytest.fixture(scope="session")
def c172p_calibration() -> AircraftCalibration:
    """``flightsim calibrate c172p``'s result over its default envelope (once a session: about 5 s)."""
    from flightsim_cli.validation.jsbsim_calibration import ENVELOPES, calibrate_aircraft

    return calibrate_aircraft("c172p", ENVELOPES["c172p"])
