"""Limits on the work of a command (flightsim_cli/limits.py): hostile inputs are refused before anything runs.

Each hostile input must exit 2 with one line naming the file, line and field where one is to blame, the figure
(steps, memory, commands, cases) and the limit with the option that changes it; no traceback; nothing written.
How fast they are refused is measured by hand (README, "Limits on the work of a command"), not here: a test
does not assert wall-clock time. The options change the limits both ways, and a run's peak memory stays
within its estimate.
"""

from __future__ import annotations

import math
import os
import re
import subprocess
import sys
import textwrap
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple
from xml.etree import ElementTree as ET

import numpy as np
import pytest

from flightsim_cli import limits
from flightsim_cli.core.trajectory import Event
from flightsim_cli.limits import (
    DEFAULT_LIMITS,
    Limits,
    RunEstimate,
    cases_message,
    commands_message,
    figures_apart,
    format_bytes,
    format_count,
    logged_samples,
    read_message,
    steps_message,
)
from flightsim_cli.mcap_log import read_log
from flightsim_cli.scenario import load_scenario
from tests.conftest import (
    MINIMAL_SCENARIO,
    REPO,
    SCENARIOS,
    describe,
    flat_trajectory,
    invoke,
    write_trajectory_log,
)

WriteScenario = Callable[..., Path]
MB = 1_000_000  # bytes
STEPS = "more than the limit 100,000,000 (--max-steps)"
MEMORY = "more than the limit 500 MB (--max-memory)"
COMMANDS = "more than the limit 10,000 (--max-commands)"
CASES = "more than the limit 1,000 (--max-cases)"
LEVEL = MINIMAL_SCENARIO.replace("speed: 50 m/s", "speed: 50.0169614088 m/s\n  thrust: 980.665 N")  # L = W, T = D
HELD = "controls:\n  hold: {bank: 0 deg}\n"  # a bank hold: the controller flies, its inputs are kept per sample
TURBULENCE = "world:\n  wind:\n    turbulence: {severity: light, seed: 3%s}\n"


def scenario(duration: str = "10 s", dt: str = "0.01 s", extra: str = "") -> str:
    """MINIMAL_SCENARIO (duration at line 2, dt at line 3) with another duration and dt, and more fields."""
    return (
        MINIMAL_SCENARIO.replace("duration: 10 s", f"duration: {duration}").replace("dt: 0.01 s", f"dt: {dt}") + extra
    )


def script(commands: int) -> str:
    """A script of ``commands`` pitch-rate commands, one every millisecond (``controls.script`` at line 14)."""
    return "controls:\n  script:\n" + "".join(f"    - {{at: {k / 1000:g} s, pitch_rate: 0}}\n" for k in range(commands))


class Hostile(NamedTuple):
    """A scenario that must be refused: its text, and the message's parts: where (``LINE: field``) and what."""

    text: str
    where: str
    what: tuple[str, ...]


HOSTILE_SCENARIOS: dict[str, Hostile] = {
    "huge duration": Hostile(
        scenario("1e9 s"), "2: duration", ("the run would take 100,000,000,000 steps of dt = 0.01 s", STEPS)
    ),
    "a century of flight": Hostile(scenario("100 years"), "2: duration", ("315,576,000,000 steps", STEPS)),
    "tiny dt": Hostile(scenario(dt="1e-9 s"), "2: duration", ("10,000,000,000 steps of dt = 1e-09 s", STEPS)),
    "tiny dt over a long duration": Hostile(
        scenario("1e9 h", "1e-5 s"), "2: duration", ("3.6e+17 steps of dt = 1e-05 s", STEPS)
    ),
    "a step count beyond floating point": Hostile(
        scenario("1e308 s", "1e-308 s"), "2: duration", ("inf steps of dt = 1e-308 s", STEPS)
    ),
    "log rate 1/dt for a day": Hostile(
        scenario("1 day", extra="outputs: {log_rate: 100 Hz}\n"),
        "13: outputs.log_rate",
        ("the run would need about", "GB of memory", MEMORY, "8.64e+06 logged samples at", "GB on disk"),
    ),
    "the default log rate for four days": Hostile(
        scenario("4 day"), "2: duration", ("GB of memory", MEMORY, "6.91e+06 logged samples")
    ),
    "1 kHz for an hour at dt 1 ms": Hostile(
        scenario("1 h", "1 ms", "outputs: {log_rate: 1 kHz}\n"), "13: outputs.log_rate", ("3.6e+06 logged samples",)
    ),
    "held every step for two hours": Hostile(
        scenario("2 h", extra=HELD + "outputs: {log_rate: 100 Hz}\n"),
        "15: outputs.log_rate",
        ("GB of memory", MEMORY, "7.2e+05 logged samples"),
    ),
    "turbulence at the old sample limit": Hostile(
        scenario("2e5 s", extra=TURBULENCE % "" + "outputs: {log_rate: 0.01 Hz}\n"),
        "15: world.wind.turbulence",
        ("about 3.35 GB of memory", MEMORY, "1e+07 turbulence samples at 300 B"),
    ),
    "turbulence sampled every microsecond": Hostile(
        scenario(extra=TURBULENCE % ", step: 1 us"),
        "15: world.wind.turbulence.step",
        ("about 3.35 GB of memory", "1e+07 turbulence samples", MEMORY),
    ),
    "turbulence sampled every nanosecond": Hostile(
        scenario(extra=TURBULENCE % ", step: 1 ns"), "15: world.wind.turbulence.step", ("about 3 TB", MEMORY)
    ),
    "a script one command too long": Hostile(
        scenario(extra=script(10_001)), "14: controls.script", ("the script holds 10,001 commands", COMMANDS)
    ),
    "a script of 200,000 commands, not even read": Hostile(
        scenario(extra=script(200_000)),
        "",
        (
            "the file is 7.27 MB",
            "more than a scenario of at most 10,000 script commands needs; it is not read",
            "(the limit 1.26 MB: --max-commands)",
        ),
    ),
    "a file of megabytes of comments": Hostile(
        scenario() + "# padding\n" * 200_000, "", ("the file is 2 MB", "(the limit 1.26 MB: --max-commands)")
    ),
}


def message_line(stderr: str, path: Path, where: str) -> str:
    """The one line of ``stderr`` that starts ``PATH:WHERE: `` (``PATH: `` for the whole file, ``where`` "")."""
    prefix = f"{path}:{where}: " if where else f"{path}: "
    lines = [line for line in stderr.splitlines() if line.startswith(prefix)]
    assert len(lines) == 1, stderr
    return lines[0]


@pytest.mark.parametrize(
    ("count", "limit", "expected"),
    [
        (100_000, 99_999, ("100,000", "99,999")),  # it read "100,000 runs, more than the limit 1e+05"
        (10_000, 9_999, ("10,000", "9,999")),  # it read "1e+04 integration steps, more than the limit 1e+04"
        (10_000, 9_999.5, ("10,000", "9,999.5")),  # --max-steps 9999.5
        (3.6e17, 1e8, ("3.6e+17", "100,000,000")),  # past 2**53 a float holds no exact count: 3 figures
        (1.0004e16, 1e16, ("1.0004e+16", "1e+16")),  # ... or as many as it takes to tell them apart
        (math.inf, 1e8, ("inf", "100,000,000")),
        (10**400, 1e5, ("1e+400", "100,000")),  # a sweep of samples: 10**400, past the largest float
    ],
)
def test_a_count_and_its_limit_never_read_the_same(count: float, limit: float, expected: tuple[str, str]) -> None:
    assert count > limit  # a refusal's premise
    assert figures_apart(count, limit, format_count) == expected


def test_every_limit_message_writes_the_limit_exactly() -> None:
    limits = Limits(max_steps=9_999, max_commands=10_000, max_cases=999)
    assert steps_message(10_000, 0.01, limits) == (
        "the run would take 10,000 steps of dt = 0.01 s, more than the limit 9,999 (--max-steps)"
    )
    assert steps_message(9_999, 0.01, limits) is None  # at the limit
    assert (
        commands_message(10_001, limits)
        == "the script holds 10,001 commands, more than the limit 10,000 (--max-commands)"
    )
    assert commands_message(10_000, limits) is None
    assert cases_message("the grid holds", 1_000, limits) == (
        "the grid holds 1,000 cases, more than the limit 999 (--max-cases)"
    )
    assert cases_message("the grid holds", 999, limits) is None
    # memory: an estimate one byte past the limit is written with the figures that tell them apart
    need = 80 * MB + 1_200 * 1_000 + 1_200 * 400  # BASE_BYTES, the larger log read, the other held: 81.68 MB
    assert read_message([1_200, 1_200], Limits(max_memory_bytes=need)) is None
    assert read_message([1_200, 1_200], Limits(max_memory_bytes=need - 1)) == (
        "reading 1.2e+03 and 1.2e+03 logged samples would need about 81.68 MB of memory, more than the limit "
        "81.679999 MB (--max-memory)"
    )
    assert figures_apart(500.4 * MB, 500 * MB, format_bytes) == ("500.4 MB", "500 MB")


def test_a_memory_limit_is_written_with_all_its_figures() -> None:
    # it read "about 417 MB of memory, more than the limit 352 MB": the limit given was 352.5 MB
    assert read_message([337_000], Limits(max_memory_bytes=352.5 * MB)) == (
        "reading 3.37e+05 logged samples would need about 417 MB of memory, more than the limit 352.5 MB (--max-memory)"
    )
    # 1.5 GiB in full; the estimate as many figures, so that the two read on the sides they are
    assert read_message([2_000_000], Limits(max_memory_bytes=1.5 * 2**30)) == (
        "reading 2e+06 logged samples would need about 2.08 GB of memory, more than the limit 1.610612736 GB "
        "(--max-memory)"
    )


def test_max_memory_given_with_a_fraction_of_a_megabyte_is_named_so() -> None:
    result = invoke("check", SCENARIOS / "climb.yaml", "--max-memory", "350.5MB")
    assert result.exit_code == 2, describe(result)
    assert "of memory, more than the limit 350.5 MB (--max-memory)" in result.stderr
    assert "Traceback" not in result.stderr


@pytest.mark.parametrize("size", ["1e400MB", "1e300TB", "1e309"])
def test_an_infinite_max_memory_is_refused_as_a_nan_one_is(size: str) -> None:
    result = invoke("check", SCENARIOS / "climb.yaml", "--max-memory", size)
    assert result.exit_code == 2, describe(result)
    assert result.stdout == ""
    assert result.stderr.endswith(
        f" check: Invalid value for '--max-memory': '{size}' is not a finite size (e.g. 400MB, 2GB, 1.5GiB)\n"
    )
    assert result.stderr.startswith("error: ")
    assert result.stderr.count("\n") == 1


@pytest.mark.parametrize(
    ("option", "value", "message"),
    [
        ("--max-steps", "1.5", "'1.5' is not a whole number: a count of steps, commands, cases, runs or logs"),
        ("--max-commands", "2.5e0", "'2.5e0' is not a whole number"),
        ("--max-memory", "0.5", "'0.5' is less than a byte: give the unit (e.g. 0.5GB)"),
        ("--max-memory", "0.999B", "'0.999B' is less than a byte"),
    ],
)
def test_a_limit_that_is_no_count_or_under_a_byte_is_refused(option: str, value: str, message: str) -> None:
    result = invoke("check", SCENARIOS / "climb.yaml", option, value)
    assert result.exit_code == 2, describe(result)
    assert result.stdout == ""
    assert result.stderr.startswith("error: ")
    assert f" check: Invalid value for '{option}': {message}" in result.stderr
    assert result.stderr.count("\n") == 1


@pytest.mark.parametrize(("option", "value"), [("--max-steps", "1e9"), ("--max-steps", "6000"), ("--max-memory", "1")])
def test_a_whole_count_and_a_byte_are_limits(option: str, value: str) -> None:
    """Just inside: 6000 steps is the climb's own count, 1e9 a whole number; one byte is a size (refused later)."""
    result = invoke("check", SCENARIOS / "climb.yaml", option, value)
    assert "Invalid value" not in result.stderr, describe(result)
    assert result.exit_code == (2 if option == "--max-memory" else 0), describe(result)


@pytest.mark.parametrize("command", ["run", "check"])
@pytest.mark.parametrize("name", list(HOSTILE_SCENARIOS))
def test_a_hostile_scenario_is_refused_naming_the_figure_and_the_limit(
    name: str, command: str, write_scenario: WriteScenario, tmp_path: Path
) -> None:
    hostile = HOSTILE_SCENARIOS[name]
    path = write_scenario(hostile.text)
    out, summary = tmp_path / "out", tmp_path / "summary.json"
    options = ["-o", out, "--summary-json", summary] if command == "run" else []
    result = invoke(command, path, *options)  # asserts no traceback
    assert result.exit_code == 2, describe(result)
    assert result.stdout == ""
    line = message_line(result.stderr, path, hostile.where)
    for part in hostile.what:
        assert part in line, f"{part!r} not in {line!r}"
    assert not out.exists()
    assert not summary.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scenario.yaml"]


def test_every_problem_is_reported_with_the_limits(write_scenario: WriteScenario) -> None:
    text = scenario("1e9 s").replace("mass: 1000 kg", "mass: -1 kg")
    result = invoke("check", write_scenario(text))
    assert result.exit_code == 2, describe(result)
    assert [line.split(": ", 2)[1] for line in result.stderr.splitlines()] == ["duration", "aircraft.mass"]


# --- regress, validate, compare, plot -----------------------------------------------------------------------


def write_suite(folder: Path, texts: dict[str, str]) -> Path:
    """A folder of scenarios NAME.yaml, each named NAME."""
    folder.mkdir(parents=True)
    for name, text in texts.items():
        (folder / f"{name}.yaml").write_text(text.replace("name: minimal", f"name: {name}"), encoding="utf-8")
    return folder


@pytest.mark.parametrize(
    ("text", "where", "parts", "runs_alone"),
    [
        (scenario("1e9 s"), "2: duration", ("100,000,000,000 steps", STEPS), False),
        # 360,001 samples at 1 kB each, written and read back: 440 MB
        (
            scenario("3600 s", extra="outputs: {log_rate: 100 Hz}\n"),
            "13: outputs.log_rate",
            ("3.6e+05 logged samples at 1 kB", MEMORY),
            False,
        ),
    ],
    ids=["too many steps", "a log too large to write and read back"],
)
def test_regress_refuses_before_running_or_writing(
    tmp_path: Path, text: str, where: str, parts: tuple[str, ...], runs_alone: bool
) -> None:
    suite = write_suite(tmp_path / "scenarios", {"level": (SCENARIOS / "level.yaml").read_text(), "big": text})
    baselines, out = tmp_path / "baselines", tmp_path / "out"
    result = invoke("regress", suite, "--baselines", baselines, "--update", "-o", out, "-j", "1")
    assert result.exit_code == 2, describe(result)
    line = message_line(result.stderr, suite / "big.yaml", where)
    assert all(part in line for part in parts), line
    assert result.stdout == ""
    assert not baselines.exists()
    assert not out.exists()
    assert (invoke("check", suite / "big.yaml").exit_code == 0) is runs_alone  # flightsim run takes it, or not


def test_regress_counts_the_events_of_the_baseline_and_estimates_the_new_logs(tmp_path: Path) -> None:
    # it wrote "reading 1.2e+03 and 1.2e+03 logged samples (1.2e+05 events)": the baseline's events, as if of both
    suite = write_suite(tmp_path / "scenarios", {"climb": (SCENARIOS / "climb.yaml").read_text()})
    time_s = np.linspace(0.0, 60.0, 1201)
    many = [Event(float(t), "control", "throttle set to 0.5") for t in np.repeat(time_s, 100)]  # 120,100 events
    baseline = write_trajectory_log(tmp_path / "baselines" / "climb.mcap", flat_trajectory(time_s, many))
    scenario = load_scenario(suite / "climb.yaml")
    new_events = len(scenario.commands) + 2  # the start, each command, the end
    assert scenario.estimate(figure=False, compared=True).memory_bytes < 310 * MB  # the run fits, the reading not
    out = tmp_path / "out"
    result = invoke("regress", suite, "--baselines", baseline.parent, "-o", out, "--max-memory", "310MB")
    assert result.exit_code == 2, describe(result)
    need = 80 * MB + 1201 * 400 + 1201 * 1_000 + new_events * 400 + 120_100 * 2_000  # the baseline read, the new held
    assert result.stderr == (
        f"error: {baseline}, {out / 'climb.mcap'} (not written yet: estimated from its scenario): reading 1.2e+03 "
        f"and 1.2e+03 logged samples (1.2e+05 and {new_events} events) would need about {format_bytes(need)} of "
        "memory, more than the limit 310 MB (--max-memory)\n"
    )
    assert result.stdout == ""
    assert not out.exists()


def case_file(tmp_path: Path, replace: dict[str, str], source: str = "c172p-level-turns") -> Path:
    """The shipped case file ``source``, changed, as ``tmp_path/case.yaml`` (its reference where it was)."""
    text = (REPO / "validation" / "cases" / f"{source}.yaml").read_text()
    text = text.replace("reference: ../reference/", f"reference: {REPO / 'validation' / 'reference'}/")
    for old, new in replace.items():
        assert old in text, old
        text = text.replace(old, new)
    path = tmp_path / "case.yaml"
    path.write_text(text, encoding="utf-8")
    return path


ALTITUDES = "  start.altitude: [3000 ft, 7000 ft]\n"
EXCLUDED = "  - {manoeuvre.bank: 60 deg, start.altitude: 7000 ft}   # no steady turn trims: not enough power\n"
BANKS = ", ".join(f"{15 + k * 0.04:.2f} deg" for k in range(1000))
MILLION = {  # 1000 x 3 x 1000 combinations, in a file of 20 kB
    "  manoeuvre.bank: [15 deg, 30 deg, 45 deg, 60 deg]\n": f"  manoeuvre.bank: [{BANKS}]\n",
    ALTITUDES: f"  start.altitude: [{', '.join(f'{1000 + k} ft' for k in range(1000))}]\n",
}
HOSTILE_CASES = {
    "a grid of three million points": (
        "c172p-level-turns",
        MILLION,
        "17: grid",
        ("the grid holds 3,000,000 cases (every combination", CASES),
    ),
    "a grid of 1,200 points less its exclusions": (
        "c172p-level-turns",
        {ALTITUDES: f"  start.altitude: [{', '.join(f'{1000 + 100 * k} ft' for k in range(100))}]\n"},
        "17: grid",
        ("the grid holds 1,098 cases (1,200 combinations less grid_exclude)", CASES),
    ),
    "a grid of 1,200 points all excluded": (
        "c172p-level-turns",
        {
            ALTITUDES: f"  start.altitude: [{', '.join(f'{1000 + 100 * k} ft' for k in range(100))}]\n",
            EXCLUDED: "".join(f"  - {{manoeuvre.bank: {bank} deg}}\n" for bank in (15, 30, 45, 60)),
        },
        "17: grid",
        ("grid_exclude excludes every one of its 1,200 points: no case is left to run",),
    ),
    "a case of three hours": (
        "c172p-turn-30",
        {"duration: 60 s": "duration: 3 h"},
        "14: duration",
        ("the case would need about", "GB of memory", "5.18e+06 flight steps", MEMORY),
    ),
    "a grid of hour-long flights": (
        "c172p-level-turns",
        {ALTITUDES: "  duration: [1 h, 2 h]\n", EXCLUDED: ""},
        "17: grid",
        ("the grid's 22 cases would need about 6.16 GB of memory", MEMORY),
    ),
}


@pytest.mark.parametrize("name", list(HOSTILE_CASES))
def test_validate_refuses_before_flying_or_writing(tmp_path: Path, name: str) -> None:
    source, replace, where, parts = HOSTILE_CASES[name]
    path = case_file(tmp_path, replace, source)
    outputs = {"--json": tmp_path / "v.json", "--junit": tmp_path / "v.xml", "--report": tmp_path / "report"}
    result = invoke("validate", path, *(item for pair in outputs.items() for item in pair))
    assert result.exit_code == 2, describe(result)
    line = message_line(result.stderr, path, where)
    assert all(part in line for part in parts), line
    assert result.stdout == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == ["case.yaml", "v.xml"]  # nothing flown: only the report
    error = ET.parse(tmp_path / "v.xml").getroot().find("testsuite/testcase/error")  # of the bad input
    assert error is not None
    assert line in (error.text or "").splitlines()  # every problem printed is in the report


def test_validate_refuses_too_many_cases_in_all(tmp_path: Path) -> None:
    result = invoke("validate", "--max-cases", "30", "--json", tmp_path / "v.json")
    assert result.exit_code == 2, describe(result)
    assert result.stderr == "error: the case files hold 39 cases in all, more than the limit 30 (--max-cases)\n"
    assert not (tmp_path / "v.json").exists()


def test_validate_writes_the_count_of_all_the_files_cases_with_separators(tmp_path: Path) -> None:
    # it read "the 1200 cases of the 2 case files would fly ...": the other counts have their separators
    banks = ", ".join(f"{15 + k * 0.05:.2f} deg" for k in range(600))
    replace = {
        "  manoeuvre.bank: [30 deg, 45 deg, 60 deg]\n": f"  manoeuvre.bank: [{banks}]\n",
        "duration: 180 s\nwindow: {start: 30 s, end: 180 s}": "duration: 2 s\nwindow: {start: 1 s, end: 2 s}",
    }  # 600 cases of 720 steps (three flights of 240) in each file
    paths = [case_file(tmp_path, replace, "c172p-long-turns").rename(tmp_path / name) for name in ("a.yaml", "b.yaml")]
    result = invoke("validate", *paths, "--max-steps", "500000", "--json", tmp_path / "v.json")
    assert result.exit_code == 2, describe(result)
    assert result.stderr == (
        "error: the case files hold 1,200 cases in all, more than the limit 1,000 (--max-cases)\n"
        "error: the 1,200 cases of the 2 case files would fly 864,000 steps (JSBSim's and our models' flights, "
        "at 0.008333 s), more than the limit 500,000 (--max-steps)\n"
    )
    assert list(tmp_path.glob("*.json")) == []


def test_compare_and_plot_refuse_logs_too_large_to_read(tmp_path: Path) -> None:
    log = SCENARIOS / "baselines" / "climb.mcap"  # 1201 samples: reading two needs about 81.7 MB
    result = invoke("compare", log, log, "--max-memory", "50MB", "--json", tmp_path / "c.json")
    assert result.exit_code == 2, describe(result)
    assert result.stderr == (
        f"error: {log}, {log}: reading 1.2e+03 and 1.2e+03 logged samples (5 and 5 events) would need about 81.7 MB "
        "of memory, more than the limit 50 MB (--max-memory)\n"
    )
    result = invoke("plot", log, "-o", tmp_path / "climb.png", "--max-memory", "50MB")
    assert result.exit_code == 2, describe(result)
    assert "reading 1.2e+03 logged samples (5 events) would need about 131 MB of memory" in result.stderr
    assert list(tmp_path.iterdir()) == []


def test_compare_and_plot_count_the_events_of_the_logs_they_read(tmp_path: Path) -> None:
    # the estimate counted the samples only: a log of few samples and 50,000 events (100 MB read) passed 150 MB
    time_s = np.linspace(0.0, 100.0, 1001)
    many = [Event(float(t), "control", "throttle set to 0.5") for t in np.repeat(time_s, 50)]  # 50,050 events
    crowded = write_trajectory_log(tmp_path / "logs" / "crowded.mcap", flat_trajectory(time_s, many))
    plain = write_trajectory_log(tmp_path / "logs" / "plain.mcap", flat_trajectory(time_s))
    assert limits.read_memory_bytes([1001, 1001], figure=True) < 150 * MB  # its samples alone pass, drawn or not
    out = tmp_path / "out"
    result = invoke(
        "compare", crowded, plain, "--max-memory", "150MB", "--json", out / "c.json", "--plot", out / "c.png"
    )
    assert result.exit_code == 2, describe(result)
    need = 80 * MB + 50 * MB + 2 * 1001 * 120 + 1001 * 1_000 + 1001 * 400 + 50_050 * 2_000  # figure; crowded read
    assert result.stderr == (
        f"error: {crowded}, {plain}: reading 1e+03 and 1e+03 logged samples (5e+04 and 0 events) would need about "
        f"{format_bytes(need)} of memory, more than the limit 150 MB (--max-memory)\n"
    )
    result = invoke("plot", crowded, "-o", out / "crowded.png", "--max-memory", "150MB")
    assert result.exit_code == 2, describe(result)
    need = 80 * MB + 50 * MB + 1001 * 120 + 1001 * 1_000 + 50_050 * 2_000
    assert result.stderr == (
        f"error: {crowded}: reading 1e+03 logged samples (5e+04 events) would need about {format_bytes(need)} of "
        "memory, more than the limit 150 MB (--max-memory)\n"
    )
    assert not out.exists()
    assert invoke("plot", plain, "-o", out / "plain.png", "--max-memory", "150MB").exit_code == 0


def test_a_large_file_without_statistics_is_sized_by_its_bytes(tmp_path: Path) -> None:
    big = tmp_path / "big.mcap"
    with big.open("wb") as stream:
        stream.truncate(60_000_000)  # 60 MB of zeros, sparse: at the best compression 6e5 samples
    result = invoke("compare", big, SCENARIOS / "baselines" / "climb.mcap")
    assert result.exit_code == 2, describe(result)
    assert (
        "reading 6e+05 and 1.2e+03 logged samples (0 and 5 events) would need about 680 MB of memory" in result.stderr
    )
    assert MEMORY in result.stderr


# --- the options -------------------------------------------------------------------------------------------


def test_the_options_change_the_limits_both_ways(write_scenario: WriteScenario, tmp_path: Path) -> None:
    climb = SCENARIOS / "climb.yaml"  # 6000 steps
    refused = invoke("run", climb, "--max-steps", "1000", "-o", tmp_path / "out")
    assert refused.exit_code == 2, describe(refused)
    assert "duration: the run would take 6,000 steps of dt = 0.01 s, more than the limit 1,000 (--max-steps)" in (
        refused.stderr
    )
    assert not (tmp_path / "out").exists()
    huge = write_scenario(scenario("1e9 s"))
    allowed = invoke("check", huge, "--max-steps", "1e12", "--max-memory", "30TB")
    assert allowed.exit_code == 0, describe(allowed)
    assert "100,000,000,000 steps, 20,000,000,001 logged samples, about" in allowed.stdout
    # past 2**53 in three figures, as the refusals write it: check printed every one of 303 digits
    tiny = write_scenario(scenario("120 s", "1e-300 s", "outputs: {log_rate: 1 Hz}\n"))
    allowed = invoke("check", tiny, "--max-steps", "1e400", "--max-memory", "30TB")
    assert allowed.exit_code == 0, describe(allowed)
    assert "1.2e+302 steps, 122 logged samples, about" in allowed.stdout
    endless = write_scenario(scenario("120 s", "1e-320 s"))  # steps: inf, which 1e400 allows; a sample read "nan B"
    refused = invoke("check", endless, "--max-steps", "1e400", "--max-memory", "30TB")
    assert refused.exit_code == 2, describe(refused)
    assert "more than the limit 30 TB (--max-memory): inf logged samples at 1.12 kB (its log:" in refused.stderr
    for option, value in (("--max-steps", "many"), ("--max-memory", "400 parsecs"), ("--max-commands", "0")):
        bad = invoke("check", huge, option, value)
        assert bad.exit_code == 2, describe(bad)
        assert f"Invalid value for '{option}'" in bad.stderr


def test_a_moderately_large_script_runs_with_its_option(write_scenario: WriteScenario, tmp_path: Path) -> None:
    path = write_scenario(scenario(extra=script(10_001)))
    refused = invoke("run", path, "-o", tmp_path / "out", "--no-plot")
    assert refused.exit_code == 2, describe(refused)
    result = invoke("run", path, "-o", tmp_path / "out", "--no-plot", "--max-commands", "20000")
    assert result.exit_code == 0, describe(result)
    assert (tmp_path / "out" / "minimal.mcap").is_file()


HELD_SCRIPT = "controls:\n  script:\n" + "".join(
    f"    - {{at: {k / 1000:g} s, hold: {{pitch: {{altitude: 1000 m}}, bank: 0 deg}}}}\n" for k in range(10_000)
)


@pytest.mark.parametrize(
    ("extra", "options"),
    [(HELD_SCRIPT, ()), (script(20_001), ("--max-commands", "20001"))],
    ids=["10,000 holds", "20,001 pitch rates, limit raised"],
)
def test_a_script_within_its_limit_is_within_the_values_a_file_may_hold(
    write_scenario: WriteScenario, extra: str, options: tuple[str, ...]
) -> None:
    # Each of the 10,000 holds is 11 values of YAML: the script passed the 100,000 values any file may hold, and was
    # refused whatever --max-commands said, as if it held aliases ('an alias counts as a copy of what it names')
    result = invoke("check", write_scenario(scenario("30 s", extra=extra)), *options)
    assert result.exit_code == 0, describe(result)
    assert f"30 s at dt 0.01 s, {extra.count('at:')} script commands" in result.stdout


def test_a_grid_runs_within_a_raised_limit_only(tmp_path: Path) -> None:
    path = case_file(tmp_path, {})  # the 20 shipped cases, refused when the limit is 10; not flown here
    result = invoke("validate", path, "--max-cases", "10")
    assert result.exit_code == 2, describe(result)
    assert "17: grid: the grid holds 20 cases (24 combinations less grid_exclude), more than the limit 10" in (
        result.stderr
    )


TRILLION = {  # 1000 x 3 x 1000 x 1000 x 1000 points, 4,000 values in a file of 50 kB: no machine builds its cases
    **MILLION,
    "  start.altitude: [": (
        f"  start.weight: [{', '.join(f'{1500 + k} lb' for k in range(1000))}]\n"
        f"  duration: [{', '.join(f'{40 + k} s' for k in range(1000))}]\n  start.altitude: ["
    ),
}


@pytest.mark.parametrize("excluded", [False, True], ids=["every point", "less grid_exclude"])
def test_a_grid_past_the_steps_and_memory_is_refused_from_its_sizes_whatever_max_cases(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, excluded: bool
) -> None:
    # --max-cases inf built every case of the grid (a minute per 100,000) before its flights were estimated
    from flightsim_cli.validation import cases

    replace = {**TRILLION, **({} if excluded else {"grid_exclude:": "not_excluded:", EXCLUDED: ""})}
    path = case_file(tmp_path, replace)
    if not excluded:  # the other exclusion names a bank not in the grid: drop it with its key
        path.write_text(re.sub(r"not_excluded:\n.*\n", "", path.read_text()), encoding="utf-8")
    built: list[object] = []
    monkeypatch.setattr(cases, "_case_at", lambda *args: built.append(args) or pytest.fail("a case was built"))
    result = invoke("validate", path, "--max-cases", "inf", "--json", tmp_path / "v.json")
    assert result.exit_code == 2, describe(result)
    every = " (every combination of its values)" if excluded else ""
    lines = [line for line in result.stderr.splitlines() if line.startswith(f"{path}:17: grid: ")]
    assert lines == [
        f"{path}:17: grid: the grid's 3,000,000,000,000 cases{every} would fly 5.83e+17 steps (JSBSim's and our "
        f"models' flights, at 0.008333 s), {STEPS}",
        f"{path}:17: grid: the grid's 3,000,000,000,000 cases{every} would need about 4.66e+07 TB of memory (the "
        f"longest case's 3.74e+05 flight steps at 1 kB, 5.83e+17 in all kept at 80 B), {MEMORY}",
    ], result.stderr
    assert built == []
    assert not (tmp_path / "v.json").exists()


def test_a_grid_within_the_steps_and_memory_is_estimated_less_grid_exclude(tmp_path: Path) -> None:
    # 20 cases (24 less grid_exclude) of 20 minutes, three flights each at JSBSim's 1/120 s: 8,640,000 steps (the
    # 24 combinations would fly 10,368,000)
    path = case_file(tmp_path, {"duration: 60 s": "duration: 20 min"})
    result = invoke("validate", path, "--max-memory", "100GB", "--max-steps", "8639999")
    assert result.exit_code == 2, describe(result)
    assert message_line(result.stderr, path, "17: grid") == (
        f"{path}:17: grid: the grid's 20 cases would fly 8,640,000 steps (JSBSim's and our models' flights, at "
        "0.008333 s), more than the limit 8,639,999 (--max-steps)"
    )


def test_an_excluded_duration_that_is_nearly_all_of_the_grids_cost_is_not_counted(tmp_path: Path) -> None:
    # the grid was counted less grid_exclude only within 100 times each limit, by every combination: its 48
    # points with the days-long duration, "the grid's 48 cases (every combination of its values)", though that
    # duration is excluded; 20 cases of 60 s, three flights each at JSBSim's 1/120 s, are 432,000 steps
    grid = f"{ALTITUDES}  duration: [60 s, 1e6 s]\n"
    path = case_file(tmp_path, {ALTITUDES: grid, EXCLUDED: f"{EXCLUDED}  - {{duration: 1e6 s}}\n"})
    result = invoke("validate", path, "--max-memory", "100GB", "--max-steps", "431999")
    assert result.exit_code == 2, describe(result)
    assert message_line(result.stderr, path, "17: grid") == (
        f"{path}:17: grid: the grid's 20 cases would fly 432,000 steps (JSBSim's and our models' flights, at "
        "0.008333 s), more than the limit 431,999 (--max-steps)"
    )


def test_the_limits_options_are_shown_with_their_defaults() -> None:
    for command, options in (
        ("run", ("--max-steps", "--max-memory", "--max-commands")),
        ("check", ("--max-steps", "--max-memory", "--max-commands")),
        ("regress", ("--max-steps", "--max-memory", "--max-commands")),
        ("validate", ("--max-steps", "--max-memory", "--max-cases")),
        ("calibrate", ("--max-trims", "--max-memory")),
        ("compare", ("--max-memory",)),
        ("plot", ("--max-memory",)),
    ):
        text = " ".join(invoke(command, "--help").stdout.split())
        for option in options:
            assert re.search(rf"{option} (N|SIZE)\s", text), (command, option)
        assert "[default: 500 MB]" in text or "--max-memory" not in options


# --- the estimate ----------------------------------------------------------------------------------------------


def test_the_estimate_counts_what_a_run_logs() -> None:
    for name in ("climb", "keyboard", "held-climb-turn", "gusty-point-mass"):
        estimate = load_scenario(SCENARIOS / f"{name}.yaml").estimate()
        assert estimate.samples == len(read_log(SCENARIOS / "baselines" / f"{name}.mcap").trajectory), name
    gusty = load_scenario(SCENARIOS / "gusty-point-mass.yaml").estimate()
    assert gusty.gust_samples == 6002  # 120 s every 0.02 s, and one past the end
    assert logged_samples(6000.0, 20.0, 0.01) == 1201  # every 5th step and the first
    assert logged_samples(6001.0, 20.0, 0.01) == 1202  # and the last, unaligned


def test_the_estimate_adds_its_parts() -> None:
    estimate = RunEstimate(steps=1e6, samples=2e5, gust_samples=1e5, commands=100, controlled=True, figure=False)
    parts = 2e5 * limits.CONTROLLED_SAMPLE_BYTES + 1e5 * limits.GUST_SAMPLE_BYTES + 100 * limits.COMMAND_BYTES
    assert estimate.memory_bytes == limits.BASE_BYTES + limits.COMPILER_BYTES + parts
    compared = RunEstimate(1e6, 2e5, compared=True, figure=False)
    assert compared.memory_parts()["samples"] == 2e5 * limits.READ_SAMPLE_BYTES  # reading back costs the most
    drawn = RunEstimate(1e6, 2e5)
    assert drawn.memory_bytes == limits.BASE_BYTES + limits.COMPILER_BYTES + limits.FIGURE_BYTES + 2e5 * (
        limits.SAMPLE_BYTES + limits.FIGURE_SAMPLE_BYTES
    )
    assert format_bytes(412_345_678) == "412 MB"
    assert format_bytes(850) == "850 B"
    assert format_bytes(3 * 10**400) == "3e+388 TB"  # a whole number past the largest float (a sweep's 10**397 runs)
    assert Limits(1e8, 500e6, 1e4, 1e3) == DEFAULT_LIMITS


# The run's own peak (VmHWM, kB): ru_maxrss of a child also counts the parent it was forked from (Linux keeps
# the high-water mark across exec), and the test process is large after the validation tests.
PEAK_MEMORY = """
import re, sys
from pathlib import Path
from xml.etree import ElementTree as ET
from flightsim_cli.cli import main
try:
    main(sys.argv[1:])
finally:
    print(int(re.search(r"VmHWM:\\s+(\\d+) kB", Path("/proc/self/status").read_text())[1]) * 1024, file=sys.stderr)
"""


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="needs Linux /proc for the peak memory")
@pytest.mark.parametrize(
    ("text", "figure"),
    [
        (LEVEL.replace("duration: 10 s", "duration: 1200 s") + "outputs: {log_rate: 100 Hz}\n", True),
        (
            (SCENARIOS / "gusty-point-mass.yaml")
            .read_text()
            .replace("duration: 120 s", "duration: 600 s")
            .replace("log_rate: 20 Hz", "log_rate: 100 Hz")
            + textwrap.dedent(HELD).replace("bank: 0 deg", "bank: 0 deg, pitch: {altitude: 800 ft}"),
            False,
        ),  # 60,001 samples in turbulence under holds, 30,002 turbulence samples
    ],
    ids=["scripted, logged every step", "held in turbulence, logged every step"],
)
def test_a_long_run_logging_every_step_stays_within_its_estimate(
    write_scenario: WriteScenario, tmp_path: Path, text: str, figure: bool
) -> None:
    path = write_scenario(text)
    estimate = load_scenario(path, Limits(max_memory_bytes=1e9)).estimate(figure=figure)
    options = ["--max-memory", "1GB"] + ([] if figure else ["--no-plot"])
    command = [sys.executable, "-c", PEAK_MEMORY, "run", str(path), "-o", str(tmp_path / "out"), "-q", *options]
    cold = {
        **os.environ,
        "XDG_CACHE_HOME": str(tmp_path / "cache"),
        "NUMBA_CACHE_DIR": "",
    }  # the loop compiled: the worst
    result = subprocess.run(command, capture_output=True, text=True, check=False, timeout=600, env=cold)
    assert result.returncode == 0, result.stdout + result.stderr
    peak = int(result.stderr.strip().splitlines()[-1])
    assert peak <= estimate.memory_bytes, f"peak {format_bytes(peak)}, estimate {format_bytes(estimate.memory_bytes)}"
    assert peak >= estimate.memory_bytes / 3, "the estimate is far too high"
