"""Hostile input (issue 9, items 1, 2 and 7): each is one clear line naming file and line, exit 2, no traceback,
nothing written, and an answer at once.

Three tables, each run through the real command line (``flightsim check`` and ``flightsim run -o DIR``):
YAML that expands or nests without bound, quantity strings that pint's own parser chokes on or evaluates, and
values that used to be read silently wrong. The worst of them also run in a subprocess under a timeout, so a
regression that hangs fails instead of stalling the suite (the timeout is a bound, not a measurement).
"""

from __future__ import annotations

import math
import re
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

from flightsim_cli.limits import DEFAULT_LIMITS, format_count
from flightsim_cli.quantity_syntax import MAX_QUANTITY_CHARS
from flightsim_cli.runner import simulate_scenario
from flightsim_cli.scenario import load_scenario
from flightsim_cli.yaml_source import MAX_ALIASES, MAX_DEPTH, MAX_FILE_BYTES
from tests.conftest import MINIMAL_SCENARIO, REPO, SCENARIOS, describe, invoke

WriteScenario = Callable[..., Path]
SCENARIO_VALUES = format_count(DEFAULT_LIMITS.max_input_values)  # a scenario's limit: MAX_NODES and its script's
HANG_BOUND_S = 120  # a subprocess still running after this is a hang: far above the fraction of a second it takes


def billion_laughs(levels: int = 9, width: int = 9) -> str:
    """The classic: each of ``levels`` lines holds ``width`` aliases of the line above (9^9 values)."""
    lines = ['a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for level in range(1, levels):
        lines.append(f"a{level}: &a{level} [{', '.join([f'*a{level - 1}'] * width)}]")
    return MINIMAL_SCENARIO + "\n".join(lines) + "\n"


def mapping_laughs(levels: int = 12) -> str:
    """Billion laughs in mappings: each holds the one above three times, under new keys."""
    lines = ["m0: &m0 {x: [1, 2, 3, 4, 5, 6, 7, 8]}"]
    for level in range(1, levels):
        lines.append(f"m{level}: &m{level} {{p: *m{level - 1}, q: *m{level - 1}, r: *m{level - 1}}}")
    return MINIMAL_SCENARIO + "\n".join(lines) + "\n"


def deep_alias(depth: int) -> str:
    """A node ``depth`` deep, then an alias of it placed ``depth`` deep: each is allowed, together too deep."""
    nested = "[" * depth + "1" + "]" * depth
    alias = "[" * depth + "*deep" + "]" * depth
    return f"{MINIMAL_SCENARIO}x: &deep {nested}\ny: {alias}\n"


# (what, YAML text, what the message says, its line)
BAD_YAML: list[tuple[str, str, str, int]] = [
    ("billion laughs", billion_laughs(), f"expands to more than {SCENARIO_VALUES} values", 18),
    ("billion laughs, wide", billion_laughs(levels=4, width=60), f"more than {MAX_ALIASES} aliases", 15),
    ("laughs in mappings", mapping_laughs(), f"expands to more than {SCENARIO_VALUES} values", 22),
    ("many aliases of a scalar", MINIMAL_SCENARIO + "a: &a 1\nb: [" + "*a, " * 200 + "1]\n", "aliases", 14),
    ("recursive list", MINIMAL_SCENARIO + "loop: &l [1, *l]\n", "*l is inside the node it names", 13),
    ("recursive mapping", MINIMAL_SCENARIO + "loop: &l {a: {b: *l}}\n", "*l is inside the node it names", 13),
    ("recursive merge", MINIMAL_SCENARIO + "loop: &l {<<: *l}\n", "*l is inside the node it names", 13),
    (
        "5000 nested brackets",
        MINIMAL_SCENARIO + "x: " + "[" * 5000 + "]" * 5000 + "\n",
        f"nested more than {MAX_DEPTH}",
        13,
    ),
    (
        "3000 nested flow mappings",
        MINIMAL_SCENARIO + "x: " + "{a: " * 3000 + "1" + "}" * 3000 + "\n",
        f"nested more than {MAX_DEPTH}",
        13,
    ),
    (
        "1000 nested block mappings",
        MINIMAL_SCENARIO + "".join("  " * i + f"k{i}:\n" for i in range(1000)),
        f"nested more than {MAX_DEPTH}",
        13 + MAX_DEPTH,
    ),
    ("an alias nests a deep node deeper", deep_alias(30), f"nested more than {MAX_DEPTH}", 14),
    (
        "more values than the limit, without aliases",
        MINIMAL_SCENARIO + "x: [" + "0," * int(DEFAULT_LIMITS.max_input_values) + "0]\n",
        f"expands to more than {SCENARIO_VALUES} values (an alias counts as a copy of what it names; the limit grows "
        "with --max-commands)",
        13,
    ),
    ("an integer of 5000 digits", MINIMAL_SCENARIO + "x: 1" + "0" * 5000 + "\n", "more than 4300 digits", 13),
    (
        "an integer of 5000 digits as a quantity",
        MINIMAL_SCENARIO.replace("mass: 1000 kg", "mass: 1" + "0" * 5000),
        "more than 4300 digits",
        5,
    ),
    ("a date that does not exist", MINIMAL_SCENARIO + "x: 2001-13-45\n", "month must be in 1..12", 13),
    ("!!float of a word", MINIMAL_SCENARIO.replace("speed: 50 m/s", "speed: !!float fast"), "as a YAML float", 12),
    ("!!int of a word", MINIMAL_SCENARIO + "x: !!int many\n", "as a YAML int", 13),
    ("a python tag", MINIMAL_SCENARIO + "x: !!python/name:os.system\n", "invalid YAML: could not determine", 13),
    (
        "a python tag on a list",
        MINIMAL_SCENARIO + "x: !!python/object/apply:os.system [ls]\n",
        "x: invalid YAML: could not determine a constructor for the tag",
        13,
    ),
    ("a set", MINIMAL_SCENARIO.replace("speed: 50 m/s", "speed: !!set {50: null}"), "initial.speed: invalid YAML", 12),
    ("an undefined alias", MINIMAL_SCENARIO + "x: *nowhere\n", "undefined alias", 13),
    ("a key with a line break", MINIMAL_SCENARIO + '"dura\\ntion": 5 s\n', "['dura\\ntion']: unknown field", 13),
    ("a second document", MINIMAL_SCENARIO + "---\nduration: 5 s\n", "invalid YAML", 13),
    ("a control character", MINIMAL_SCENARIO + "x: \x1b[2J\n", "the character #x001b is not allowed", 13),
    (
        "a file beyond the scenario size limit",
        MINIMAL_SCENARIO + "#" * MAX_FILE_BYTES,
        "more than a scenario of at most 10,000 script commands needs; it is not read",
        0,
    ),
]


def _outcome(args: list[str | Path]) -> tuple[int, str]:
    result = invoke(*args)  # asserts that no traceback came out
    return result.exit_code, result.stderr + result.stdout


def check_refused(path: Path, out: Path, message: str, line: int | None = None) -> None:
    """``check`` and ``run -o out`` refuse ``path``: exit 2, the message at FILE:LINE, one line each, no output."""
    for args in (["check", path], ["run", path, "-o", out]):
        code, output = _outcome(args)
        assert code == 2, output
        lines = output.splitlines()
        assert lines, output
        assert all(row.startswith(f"{path}:") for row in lines), output
        where = f"{path}:" if line is None else f"{path}: " if line == 0 else f"{path}:{line}: "  # 0: the whole file
        assert any(row.startswith(where) and message in row for row in lines), output
        assert not out.exists() or not any(out.iterdir()), list(out.iterdir())


@pytest.mark.parametrize(("text", "message", "line"), [row[1:] for row in BAD_YAML], ids=[row[0] for row in BAD_YAML])
def test_hostile_yaml_is_refused_at_its_line(text: str, message: str, line: int, tmp_path: Path) -> None:
    path = tmp_path / "hostile.yaml"
    path.write_text(text, encoding="utf-8")
    check_refused(path, tmp_path / "out", message, line)


@pytest.mark.parametrize(
    ("what", "text"),
    [
        ("billion laughs", billion_laughs()),
        ("nested brackets", "x: " + "[" * 100_000 + "]" * 100_000 + "\n"),
        ("10**10**10", MINIMAL_SCENARIO.replace("duration: 10 s", "duration: '10**10**10 s'")),
    ],
)
def test_the_worst_answer_at_once_in_a_subprocess(what: str, text: str, tmp_path: Path) -> None:
    """In a process of its own, under a timeout: a hang fails the test instead of stalling the suite."""
    path = tmp_path / "hostile.yaml"
    path.write_text(text, encoding="utf-8")
    command = [sys.executable, "-m", "flightsim_cli", "check", str(path)]
    result = subprocess.run(command, capture_output=True, text=True, timeout=HANG_BOUND_S, check=False, cwd=REPO)
    assert result.returncode == 2, (what, result.stderr)
    assert "Traceback" not in result.stderr, result.stderr
    assert result.stderr.startswith(f"{path}:"), result.stderr
    assert len(result.stderr.splitlines()) == 1, result.stderr


def test_the_limits_reach_presets_validation_cases_and_tolerance_files(tmp_path: Path) -> None:
    """Every file read by load_document has the limits: a preset, a validation case and a tolerance file."""
    laughs = billion_laughs().replace(MINIMAL_SCENARIO, "")
    (tmp_path / "aircraft").mkdir()
    preset = tmp_path / "aircraft" / "bomb.yaml"
    preset.write_text("mass: 1000 kg\n" + laughs, encoding="utf-8")
    scenario = tmp_path / "scenario.yaml"
    scenario.write_text("duration: 10 s\naircraft: bomb\ninitial: {altitude: 100 m, speed: 40 m/s}\n")
    code, output = _outcome(["check", scenario])
    assert code == 2, output
    assert output.startswith(f"{preset}:7: the file expands to more than"), output

    case = tmp_path / "case.yaml"
    case.write_text("aircraft: c172p\n" + laughs, encoding="utf-8")
    code, output = _outcome(["validate", case, "--report", tmp_path / "out"])
    assert code == 2, output
    assert output.startswith(f"{case}:7: the file expands to more than"), output

    tolerances = tmp_path / "tolerances.yaml"
    tolerances.write_text("x: " + "[" * 1000 + "]" * 1000 + "\n", encoding="utf-8")
    log = SCENARIOS / "baselines" / "level.mcap"
    code, output = _outcome(["compare", log, log, "--tolerances", tolerances])
    assert code == 2, output
    assert output.startswith(f"{tolerances}:1: lists and mappings nested more than {MAX_DEPTH} deep"), output
    assert not (tmp_path / "out").exists()


@pytest.mark.skipif(not Path("/dev/zero").exists(), reason="no /dev/zero on this system")
def test_an_endless_input_is_read_no_further_than_the_size_limit() -> None:
    code, output = _outcome(["check", "/dev/zero"])
    assert code == 2, output
    assert output == "/dev/zero: is larger than 4 MB, the most flightsim reads from an input file\n"


def test_the_4_mb_cap_holds_when_the_scenario_size_limit_is_raised(tmp_path: Path) -> None:
    """``--max-commands 1e6`` lets a 100 MB scenario through its own limit; the YAML reader still stops at 4 MB."""
    path = tmp_path / "hostile.yaml"
    path.write_text(MINIMAL_SCENARIO + "#" * MAX_FILE_BYTES, encoding="utf-8")
    for args in (
        ["check", path, "--max-commands", "1e6"],
        ["run", path, "-o", tmp_path / "out", "--max-commands", "1e6"],
    ):
        code, output = _outcome(args)
        assert code == 2, output
        assert output == f"{path}: is larger than 4 MB, the most flightsim reads from an input file\n"
    assert not (tmp_path / "out").exists()


def test_anchors_and_aliases_within_the_limits_still_work(write_scenario: WriteScenario) -> None:
    path = write_scenario(
        MINIMAL_SCENARIO.replace("  speed: 50 m/s\n", "  speed: &cruise 50 m/s\n")
        + "controls:\n  hold:\n    thrust: {true_airspeed: *cruise}\n"
    )
    assert load_scenario(path).initial.speed_mps == 50.0


# Quantity strings, in a field of a valid scenario: (what, field, value, what the message says).
NEEDS = "write a number and a unit, e.g."
BAD_QUANTITIES: list[tuple[str, str, str, str]] = [
    ("an unclosed parenthesis", "duration", "( s", NEEDS),
    ("an operator with nothing after it", "duration", "1 +", "(unexpected '+' at character 3)"),
    ("a tower of powers", "duration", "10**10**10 s", "(unexpected '**' at character 3)"),
    ("a tower of carets", "duration", "10^10^10 s", "(unexpected '^' at character 3)"),
    ("a power of the number", "duration", "2**1000 s", "(unexpected '**'"),
    ("a power beyond 4", "duration", "1 s^5", "(the power 5 is beyond +-4)"),
    ("a negative power beyond 4", "initial.speed", "1 m s**-9", "(the power -9 is beyond +-4)"),
    ("a fractional power", "duration", "1 s^0.5", "a power must be a whole number"),
    ("a power of a power", "duration", "1 s^2^2", "(unexpected '^'"),
    ("parentheses four deep", "duration", "1 ((((s))))", "more than 3 parentheses inside each other"),
    ("a closing parenthesis too many", "duration", "1 s)", "(unexpected ')' at character 4)"),
    ("an unclosed group after the number", "duration", "1 (s", "the '(' at character 3 is not closed"),
    ("longer than the limit", "duration", "1" + " " * MAX_QUANTITY_CHARS + "s", f"longer than {MAX_QUANTITY_CHARS}"),
    ("a megabyte of digits", "duration", "9" * 1_000_000, f"longer than {MAX_QUANTITY_CHARS}"),
    ("a number beyond the largest float", "duration", "1e999 s", "the number 1e999 is too large"),
    ("a unit that divides by zero", "world.wind.shear.east", "2 kt / (0 ft)", "multiply to zero"),
    ("a number in two parts", "initial.altitude", "1 000 ft", "two numbers in a row"),
    ("a number in two parts before a slash", "world.wind.shear.east", "1 500 kt/ft", "two numbers in a row"),
    ("a reciprocal's 1 spaced from its slash", "world.wind.shear.east", "2 1 /s", "two numbers in a row"),
    ("a number after the unit", "initial.altitude", "3000 ft 2", "a number after a unit at character 9"),
    ("a number after a group", "world.wind.shear.east", "2 kt/(1000 ft) 3", "a number after a unit at character 16"),
    ("two decimal points", "duration", "1..5 s", "two numbers in a row at character 3"),
    ("hexadecimal", "duration", "0x10 s", "'x10' is not defined"),
    ("two decimal points, spaced", "initial.altitude", "1. .5 ft", "two numbers in a row"),
    ("a semicolon", "duration", "1 s; import os", "(unexpected ';' at character 4)"),
    ("an attribute", "duration", "1 s.__class__", "(unexpected '.' at character 4)"),
    ("a dunder name", "duration", "1 __import__", "'__import__' is not defined"),
    ("a call", "duration", "1 exp(700)", "'exp' is not defined"),
    ("a lambda", "duration", "lambda: 1", NEEDS),
    ("only a sign", "duration", "-", NEEDS),
    ("empty", "duration", "''", "(it is empty)"),
    ("blank", "duration", "'   '", "(it is empty)"),
    ("an at sign", "duration", "1 @ s", "(unexpected '@' at character 3)"),
    ("a double slash", "duration", "1 s // s", "(unexpected '/' at character 6)"),
    ("an unknown unit", "initial.speed", "50 knotz", "'knotz' is not defined in the unit registry"),
    ("the wrong unit", "initial.speed", "50 kg", "is not a speed (expected a unit convertible to m/s"),
    ("a temperature for a time", "duration", "10 degC", "is not a time"),
    ("an infinity sign", "duration", "∞ s", NEEDS),
]


def _set_field(field: str, value: str) -> str:
    """The minimal scenario with ``field`` (dotted) set to ``value`` (YAML text): replaced where the minimal
    scenario has it, added under ``aircraft`` or ``initial``, or appended as a section of its own."""
    *sections, key = field.split(".")
    indent = "  " * len(sections)
    written = re.compile(rf"^{indent}{key}: .*$", re.MULTILINE)
    if sections in ([], ["aircraft"], ["initial"]) and written.search(MINIMAL_SCENARIO):
        return written.sub(lambda _: f"{indent}{key}: {value}", MINIMAL_SCENARIO, count=1)
    if sections in (["aircraft"], ["initial"]):
        return MINIMAL_SCENARIO.replace(f"{sections[0]}:\n", f"{sections[0]}:\n  {key}: {value}\n", 1)
    nested = "".join("  " * i + f"{name}:\n" for i, name in enumerate(sections))
    return f"{MINIMAL_SCENARIO}{nested}{indent}{key}: {value}\n"


def _quoted(value: str) -> str:
    """``value`` as a YAML scalar that reads back as that string (already quoted values kept)."""
    if value.startswith("'"):
        return value
    return "'" + value.replace("'", "''") + "'"


@pytest.mark.parametrize(
    ("field", "value", "message"), [row[1:] for row in BAD_QUANTITIES], ids=[row[0] for row in BAD_QUANTITIES]
)
def test_bad_quantity_strings_are_refused_with_what_a_quantity_looks_like(
    field: str, value: str, message: str, tmp_path: Path
) -> None:
    path = tmp_path / "scenario.yaml"
    path.write_text(_set_field(field, _quoted(value)), encoding="utf-8")
    check_refused(path, tmp_path / "out", f"{field}: ", None)
    _, output = _outcome(["check", path])
    assert message in output, output
    assert len(output.splitlines()) == 1, output


# Values that used to be read silently wrong: (what, field, YAML value, what the message says).
MISREADINGS: list[tuple[str, str, str, str]] = [
    ("a bare unit: duration", "duration", "s", "a quantity needs a number: 's' is only a unit; write e.g. '2 min'"),
    ("a bare unit: speed", "initial.speed", "kt", "a quantity needs a number: 'kt' is only a unit"),
    ("a bare unit: altitude", "initial.altitude", "ft", "a quantity needs a number: 'ft' is only a unit"),
    ("a bare unit: wing area", "aircraft.wing_area", "ft^2", "a quantity needs a number: 'ft^2' is only a unit"),
    ("a bare unit: heading", "initial.heading", "deg", "a quantity needs a number: 'deg' is only a unit"),
    ("a bare reciprocal unit", "outputs.log_rate", "/s", "a quantity needs a number: '/s' is only a unit"),
    ("a bare unit: gravity", "world.gravity", "g0", "unknown gravity model 'g0'"),
    ("a word", "initial.speed", "fast", "cannot read 'fast' as a quantity: write a number and a unit, e.g. '95 kt'"),
    ("a latitude in metres", "world.origin.latitude_deg", "64 m", "'64 m' is not an angle"),
    ("a latitude in percent", "world.origin.latitude_deg", "64 %", "'64 %' is not an angle"),
    (
        "a latitude beyond 90 deg",
        "world.origin.latitude_deg",
        "1.6 rad",
        "must be at most 90 deg (1.5708 rad), got '1.6 rad'",
    ),
    ("a pitch beyond 90 deg, in deg", "initial.pitch", "91 deg", "must be at most 1.5708 rad (90 deg), got '91 deg'"),
    ("a longitude beyond 180 deg", "world.origin.longitude_deg", "200 deg", "must be at most 180 deg"),
    ("a lift coefficient in degrees", "aircraft.lift_coefficient", "0.4 deg", "is not a plain number"),
    ("a drag coefficient in radians", "aircraft.drag_coefficient", "0.04 rad", "is not a plain number"),
    ("a pitch in percent", "initial.pitch", "10 %", "'10 %' is not an angle"),
    ("a roll rate in hertz", "controls.keyboard.roll_rate", "2 Hz", "'2 Hz' is not an angular rate"),
    ("a lift slope in hertz", "aircraft.lift_slope", "5 Hz", "'5 Hz' is not a lift slope"),
    ("a log rate in radians per second", "outputs.log_rate", "20 rad/s", "'20 rad/s' is not a frequency"),
    ("a paper-model start at rest", "initial.speed", "0", "must be greater than 0 m/s in the paper model, got 0 m/s"),
    (
        "a paper-model start backwards",
        "initial.speed",
        "-50 m/s",
        "got '-50 m/s': its V is the speed through the air along the heading",
    ),
    ("a paper-model start at -0", "initial.speed", "-0.0", "must be greater than 0 m/s in the paper model"),
    ("a paper-model start backwards in knots", "initial.speed", "-10 kt", "to fly the other way, turn the heading"),
]


@pytest.mark.parametrize(
    ("field", "value", "message"), [row[1:] for row in MISREADINGS], ids=[row[0] for row in MISREADINGS]
)
def test_silent_misreadings_are_refused(field: str, value: str, message: str, tmp_path: Path) -> None:
    path = tmp_path / "scenario.yaml"
    path.write_text(_set_field(field, value), encoding="utf-8")
    check_refused(path, tmp_path / "out", message)


def test_a_paper_model_start_in_a_tailwind_faster_than_its_airspeed_flies_at_that_airspeed(tmp_path: Path) -> None:
    """``initial.speed`` is relative to the air: V = (v - w) . i starts at it whatever the wind.

    The loader took V at t = 0 as the speed less the wind along the heading and refused this start, with a V that
    the flight never has.
    """
    path = tmp_path / "scenario.yaml"
    path.write_text(_set_field("world.wind.north", "60 m/s"), encoding="utf-8")  # heading 0: a tailwind
    scenario = load_scenario(path)
    trajectory = simulate_scenario(scenario).trajectory
    assert scenario.initial.speed_mps == 50.0
    assert trajectory["airspeed_mps"][0] == 50.0  # V = (v - w) . i, exactly
    assert trajectory["velocity_north_mps"][0] == 110.0  # the ground velocity: the airspeed plus the wind


@pytest.mark.parametrize(
    ("value", "degrees"),
    [
        ("64.13", 64.13),
        ("64.13 deg", 64.13),
        ("'64.13'", 64.13),
        ("1.12 rad", math.degrees(1.12)),
        ("-21.94 °", -21.94),
    ],
)
def test_a_deg_key_takes_degrees_and_converts_an_angle_unit(value: str, degrees: float, tmp_path: Path) -> None:
    path = tmp_path / "scenario.yaml"
    path.write_text(MINIMAL_SCENARIO + f"world:\n  origin: {{latitude_deg: {value}}}\n", encoding="utf-8")
    assert load_scenario(path).origin.latitude_deg == pytest.approx(degrees, rel=1e-12)


def test_the_paper_model_rule_leaves_the_point_mass_model_alone(tmp_path: Path) -> None:
    """Only the paper model's V is along the heading with drag from V^2 alone; the check is not the point-mass's."""
    path = tmp_path / "scenario.yaml"
    path.write_text(MINIMAL_SCENARIO.replace("speed: 50 m/s", "speed: 0 m/s") + "model: paper\n", encoding="utf-8")
    code, output = _outcome(["check", path])
    assert code == 2, output
    point_mass = MINIMAL_SCENARIO.replace("speed: 50 m/s", "speed: 0 m/s") + (
        "model: {name: point-mass, aerodynamics: fixed}\n"
    )
    path.write_text(point_mass, encoding="utf-8")
    result = invoke("check", path)
    assert "in the paper model" not in result.output + result.stderr, describe(result)


def test_the_tables_hold_well_over_thirty_hostile_inputs() -> None:
    assert len(BAD_YAML) + len(BAD_QUANTITIES) + len(MISREADINGS) > 60
