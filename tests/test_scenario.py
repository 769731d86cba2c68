"""Scenario files: the shipped ones load, units convert, presets merge, and bad files say where and why."""

from __future__ import annotations

import math
import os
import re
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from flightsim_cli.core.controls import KeyPress, KeyRelease, RampThrust, SetPitchRate, SetRollRate, SetThrust
from flightsim_cli.core.gravity import ConstantGravity, NormalGravity
from flightsim_cli.scenario import load_scenario
from flightsim_cli.yaml_source import InputFileError
from tests.conftest import MINIMAL_SCENARIO, SCENARIOS, describe, invoke

WriteScenario = Callable[..., Path]
POINT_MASS_SCENARIO = MINIMAL_SCENARIO.replace(
    "  frontal_area: 16 m^2\n",
    "  frontal_area: 16 m^2\n  lift_slope: 5 /rad\n  zero_lift_angle: -3 deg\n  max_lift_coefficient: 1.5\n"
    "  zero_lift_drag_coefficient: 0.03\n  induced_drag_factor: 0.05\n",
).replace("aircraft:", "model: point-mass\naircraft:")
FT = 0.3048  # m
KT = 1852.0 / 3600.0  # m/s
LB = 0.45359237  # kg


@pytest.mark.parametrize("name", ["climb", "turn", "level", "keyboard", "turn-point-mass", "gusty-point-mass"])
def test_shipped_scenarios_load(name: str) -> None:
    scenario = load_scenario(SCENARIOS / f"{name}.yaml")
    assert scenario.name == name
    assert scenario.aircraft.name == "Cessna 172P"
    assert scenario.aircraft.mass_kg == pytest.approx(1880 * LB)


def test_aviation_units_are_converted_to_si(write_scenario: WriteScenario) -> None:
    path = write_scenario(
        """\
        duration: 2 min
        dt: 10 ms
        aircraft:
          mass: 2400 lb
          wing_area: 174 ft^2
          lift_coefficient: 0.4
          drag_coefficient: 0.04
          frontal_area: 10 ft^2
        initial:
          altitude: 3000 ft
          speed: 95 kt
          heading: 90 deg
          pitch: 2 deg
          thrust: 500 lbf
        controls:
          limits: {bank: 60 deg}
          keyboard: {thrust_rate: 100 lbf/s, roll_rate: 10 deg/s}
        outputs: {log_rate: 50 Hz}
        """
    )
    s = load_scenario(path)
    assert s.duration_s == 120.0
    assert s.dt_s == pytest.approx(0.01)
    assert s.aircraft.mass_kg == pytest.approx(2400 * LB)
    assert s.aircraft.wing_area_m2 == pytest.approx(174 * FT**2)
    assert s.initial.height_m == pytest.approx(3000 * FT)
    assert s.initial.speed_mps == pytest.approx(95 * KT)
    assert s.initial.heading_rad == pytest.approx(math.pi / 2)
    assert s.initial.pitch_rad == pytest.approx(math.radians(2))
    assert s.initial_thrust_n == pytest.approx(500 * 4.4482216152605)
    assert s.limits.bank_limit_rad == pytest.approx(math.radians(60))
    assert s.keyboard.thrust_rate_nps == pytest.approx(444.82216152605)
    assert s.log_every_steps == 2


def test_numbers_are_si_and_defaults_apply(write_scenario: WriteScenario) -> None:
    s = load_scenario(write_scenario(MINIMAL_SCENARIO))
    assert (s.initial.height_m, s.initial.speed_mps, s.initial.heading_rad) == (1000.0, 50.0, 0.0)
    assert s.integrator == "rk4"
    assert s.model_name == "paper"
    assert dict(s.model_options) == {"forward_axis": "body"}
    assert s.world.gravity == ConstantGravity(9.80665)
    assert s.world.atmosphere.density_kgpm3(0.0) == 1.225
    assert s.outputs.log_rate_hz == 20.0
    assert s.log_every_steps == 5


def test_point_mass_model_atmosphere_and_wind(write_scenario: WriteScenario) -> None:
    path = write_scenario(
        POINT_MASS_SCENARIO
        + """\
world:
  atmosphere: isa
  origin: {altitude: 2000 ft}
  wind:
    east: 10 kt
    north: -5 m/s
    shear: {east: 2 kt / (1000 ft), reference_height: 100 m}
    turbulence: {severity: moderate, seed: 9, sigma_w: 1.5 m/s, step: 0.05 s}
"""
    )
    s = load_scenario(path)
    assert (s.model_name, dict(s.model_options)) == ("point-mass", {"aerodynamics": "polar"})
    polar = s.aircraft.polar
    assert polar is not None
    assert polar.lift_slope_per_rad == 5.0
    assert polar.zero_lift_angle_rad == pytest.approx(math.radians(-3.0))
    assert (polar.max_lift_coefficient, polar.min_lift_coefficient) == (1.5, -1.5)
    assert (polar.zero_lift_drag_coefficient, polar.induced_drag_factor) == (0.03, 0.05)
    assert s.world.atmosphere.name == "isa"
    assert s.world.ground_altitude_m == pytest.approx(2000 * FT)
    wind = s.world.wind
    assert (wind.east_mps, wind.north_mps, wind.up_mps) == pytest.approx((10 * KT, -5.0, 0.0))
    assert wind.shear_east_per_s == pytest.approx(2 * KT / (1000 * FT))
    assert wind.reference_height_m == 100.0
    assert wind.gusts is None  # described, not generated: loading (flightsim check) does no simulation work
    assert wind.turbulence is not None
    assert (wind.turbulence.step_s, wind.turbulence.seed, wind.turbulence.samples) == (0.05, 9, 202)
    gusts = s.flight_world().wind.gusts  # generated when the flight starts
    assert gusts is not None
    assert gusts.step_s == 0.05
    assert gusts.velocity_mps.shape == (3, 202)  # 10 s at 0.05 s, and a sample beyond the end
    assert np.std(gusts.velocity_mps[2]) == pytest.approx(1.5, rel=0.6)  # short: only roughly
    assert type(s.model()).__name__ == "PointMassModel"


def test_a_turbulence_seed_beyond_the_largest_float_seeds_the_gusts(write_scenario: WriteScenario) -> None:
    """A seed is a whole number of any size (PCG64 takes it): it is not tested as a float (an OverflowError)."""
    seed = 10**400
    path = write_scenario(MINIMAL_SCENARIO + f"world:\n  wind:\n    turbulence: {{severity: light, seed: {seed}}}\n")
    turbulence = load_scenario(path).world.wind.turbulence
    assert turbulence is not None
    assert turbulence.seed == seed


@pytest.mark.parametrize(
    ("value", "expected"),
    [
        ("wgs84", NormalGravity(64.13)),
        ("32.174 ft/s^2", ConstantGravity(pytest.approx(9.80665, rel=1e-5))),
        ("1 g0", ConstantGravity(9.80665)),  # pint's standard gravity
        ("3.71", ConstantGravity(3.71)),
        ("0", ConstantGravity(0.0)),
    ],
)
def test_gravity_is_a_constant_or_wgs84_at_the_origins_latitude(
    value: str, expected: object, write_scenario: WriteScenario
) -> None:
    world = f"world:\n  gravity: {value}\n  origin: {{latitude_deg: 64.13, altitude: 100 m}}\n"
    s = load_scenario(write_scenario(MINIMAL_SCENARIO + world))
    assert s.world.gravity == expected
    assert s.world.ground_altitude_m == 100.0


def test_point_mass_fixed_aerodynamics_needs_no_polar(write_scenario: WriteScenario) -> None:
    s = load_scenario(write_scenario(MINIMAL_SCENARIO + "model: {name: point-mass, aerodynamics: fixed}\n"))
    assert s.aircraft.polar is None
    assert dict(s.model_options) == {"aerodynamics": "fixed"}
    s.model().prepare(0.0)


def test_a_polar_is_optional_for_the_paper_model_and_checked_if_given(write_scenario: WriteScenario) -> None:
    s = load_scenario(write_scenario(POINT_MASS_SCENARIO.replace("model: point-mass\n", "")))
    assert s.model_name == "paper"
    assert s.aircraft.polar is not None


def test_script_commands_in_order(write_scenario: WriteScenario) -> None:
    path = write_scenario(
        MINIMAL_SCENARIO
        + """\
controls:
  keyboard: {thrust_rate: 100 N/s, roll_rate: 5 deg/s}
  script:
    - {at: 1 s, thrust: 900 N}
    - {at: 2 s, thrust: {to: 1200 N, over: 4 s}}
    - {at: 3 s, pitch_rate: 1 deg/s}
    - {at: 3 s, roll_rate: -2 deg/s}
    - {at: 4 s, press: W}
    - {at: 5 s, release: W}
"""
    )
    commands = load_scenario(path).commands
    assert commands == (
        SetThrust(1.0, 900.0),
        RampThrust(2.0, 1200.0, 4.0),
        SetPitchRate(3.0, math.radians(1)),
        SetRollRate(3.0, math.radians(-2)),
        KeyPress(4.0, "W"),
        KeyRelease(5.0, "W"),
    )


def test_preset_with_override(write_scenario: WriteScenario, tmp_path: Path) -> None:
    (tmp_path / "aircraft").mkdir()
    (tmp_path / "aircraft" / "trainer.yaml").write_text(
        "name: Trainer\nmass: 800 kg\nwing_area: 15 m^2\nlift_coefficient: 0.5\n"
        "drag_coefficient: 0.05\nfrontal_area: 2 m^2\n"
    )
    path = write_scenario(
        """\
        duration: 10 s
        aircraft: {preset: trainer, mass: 900 kg}
        initial: {altitude: 100 m, speed: 40 m/s}
        """
    )
    aircraft = load_scenario(path).aircraft
    assert (aircraft.name, aircraft.mass_kg, aircraft.wing_area_m2) == ("Trainer", 900.0, 15.0)


def test_shipped_preset_found_from_anywhere(write_scenario: WriteScenario) -> None:
    path = write_scenario("duration: 10 s\naircraft: c172p\ninitial: {altitude: 100 m, speed: 40 m/s}\n")
    assert load_scenario(path).aircraft.name == "Cessna 172P"


def test_error_in_preset_names_the_preset_file(write_scenario: WriteScenario, tmp_path: Path) -> None:
    (tmp_path / "aircraft").mkdir()
    preset = tmp_path / "aircraft" / "bad.yaml"
    preset.write_text(
        "mass: -5 kg\nwing_area: 15 m^2\nlift_coefficient: 0.5\ndrag_coefficient: 0.05\nfrontal_area: 2\n"
    )
    path = write_scenario("duration: 10 s\naircraft: bad\ninitial: {altitude: 100 m, speed: 40 m/s}\n")
    with pytest.raises(InputFileError) as caught:
        load_scenario(path)
    assert str(caught.value) == f"{preset}:1: mass: must be greater than 0 kg, got '-5 kg'"


def test_a_preset_that_is_no_mapping_is_said_in_english(write_scenario: WriteScenario, tmp_path: Path) -> None:
    """It said "a aircraft preset file must be ..." (fuzzing)."""
    (tmp_path / "aircraft").mkdir()
    preset = tmp_path / "aircraft" / "bad.yaml"
    preset.write_text("42\n", encoding="utf-8")
    path = write_scenario("duration: 10 s\naircraft: bad\ninitial: {altitude: 100 m, speed: 40 m/s}\n")
    with pytest.raises(InputFileError) as caught:
        load_scenario(path)
    said = "an aircraft preset file must be a YAML mapping of fields, not the number 42"
    assert str(caught.value) == f"{preset}:1: {said}"


SMALL_PRESET = (
    "name: tiny\nmass: 1000 kg\nwing_area: 16 m^2\nlift_coefficient: 0.4\ndrag_coefficient: 0.04\n"
    "frontal_area: 16 m^2\n"
)


def test_a_presets_unknown_fields_are_refused_at_its_own_lines(write_scenario: WriteScenario, tmp_path: Path) -> None:
    """A misspelt or unknown field of a preset file was ignored: check said ok (fuzzing)."""
    (tmp_path / "aircraft").mkdir()
    preset = tmp_path / "aircraft" / "small.yaml"
    preset.write_text(SMALL_PRESET + "mas: 5 kg\nbogus: {a: 1}\n", encoding="utf-8")
    path = write_scenario("duration: 10 s\naircraft: small\ninitial: {altitude: 1000 m, speed: 50 m/s}\n")
    result = invoke("check", path)
    assert result.exit_code == 2, describe(result)
    allowed = "name, mass, wing_area, lift_coefficient, drag_coefficient, frontal_area, lift_slope, zero_lift_angle, "
    allowed += (
        "max_lift_coefficient, min_lift_coefficient, zero_lift_drag_coefficient, induced_drag_factor, engine, jsbsim"
    )
    assert result.stderr.splitlines() == [
        f"{preset}:7: mas: unknown field; did you mean 'mass'?",
        f"{preset}:8: bogus: unknown field; expected one of: {allowed}",
    ]


def test_a_misspelt_field_of_a_copied_shipped_preset_is_refused(write_scenario: WriteScenario, tmp_path: Path) -> None:
    """``min_lift_coeficient`` appended to a copy of c172p.yaml was ignored and the default C_L,min flown."""
    (tmp_path / "aircraft").mkdir()
    shipped = (SCENARIOS / "aircraft" / "c172p.yaml").read_text(encoding="utf-8")
    preset = tmp_path / "aircraft" / "mine.yaml"
    preset.write_text(shipped + "min_lift_coeficient: -0.5\n", encoding="utf-8")
    path = write_scenario("duration: 10 s\naircraft: mine\ninitial: {altitude: 100 m, speed: 40 m/s}\n")
    result = invoke("check", path)
    assert result.exit_code == 2, describe(result)
    line = len(shipped.splitlines()) + 1
    said = "min_lift_coeficient: unknown field; did you mean 'min_lift_coefficient'?"
    assert result.stderr.strip() == f"{preset}:{line}: {said}"


PRESET_NAME_RULE = "(a preset NAME is the file aircraft/NAME.yaml beside the scenario, or a shipped one)"
SHIPPED_PRESET_NAMES = ", ".join(sorted(p.stem for p in (SCENARIOS / "aircraft").glob("*.yaml")))


def test_a_preset_named_by_a_path_to_the_scenario_itself_is_refused_at_its_line(tmp_path: Path) -> None:
    """``aircraft: ../p`` in p.yaml read p.yaml itself as its preset: a line per field of the scenario (fuzzing)."""
    (tmp_path / "aircraft").mkdir()
    path = tmp_path / "p.yaml"
    path.write_text("duration: 10 s\naircraft: ../p\ninitial: {altitude: 100 m, speed: 40 m/s}\n", encoding="utf-8")
    result = invoke("check", path)
    assert result.exit_code == 2, describe(result)
    said = "'../p' is not a preset's name: it must not contain '/': a name is a file name, not a path"
    assert result.stderr.strip() == f"{path}:2: aircraft.preset: {said} {PRESET_NAME_RULE}"


@pytest.mark.parametrize(
    ("name", "problem"),
    [
        ("../short", "must not contain '/': a name is a file name, not a path"),
        ("..", "names a folder ('.' or '..'), not a file"),
        ("a\\b", "must not contain '\\\\': a name is a file name, not a path"),
        (".hidden", "must not start with '.' (a hidden file, and how flightsim's temporary files start)"),
        ("", "must not be empty"),
    ],
    ids=["a relative path", "the parent folder", "a backslash", "hidden", "empty"],
)
def test_a_preset_name_is_a_plain_file_name(write_scenario: WriteScenario, name: str, problem: str) -> None:
    """A failed ``../short`` listed the other folder's files as the presets "available" (fuzzing)."""
    path = write_scenario(
        f"duration: 10 s\naircraft: {{preset: '{name}'}}\ninitial: {{altitude: 100 m, speed: 40 m/s}}\n"
    )
    result = invoke("check", path)
    assert result.exit_code == 2, describe(result)
    shown = repr(name)
    assert (
        result.stderr.strip()
        == f"{path}:2: aircraft.preset: {shown} is not a preset's name: it {problem} {PRESET_NAME_RULE}"
    )


def test_a_path_to_a_shipped_preset_is_no_preset_name(write_scenario: WriteScenario, tmp_path: Path) -> None:
    """``aircraft: ../../scenarios/aircraft/737`` (relative to the scenario) was flown: the README names only NAME."""
    relative = Path("..", "..", *(".." for _ in tmp_path.parts[1:]), *(SCENARIOS / "aircraft" / "737").parts[1:])
    assert (tmp_path / "aircraft" / f"{relative}.yaml").resolve() == (SCENARIOS / "aircraft" / "737.yaml").resolve()
    path = write_scenario(f'duration: 10 s\naircraft: "{relative}"\ninitial: {{altitude: 100 m, speed: 40 m/s}}\n')
    result = invoke("check", path)
    assert result.exit_code == 2, describe(result)
    assert result.stderr.startswith(f"{path}:2: aircraft.preset: "), describe(result)
    assert "is not a preset's name: it must not contain '/': a name is a file name, not a path" in result.stderr


def test_only_presets_that_can_be_read_are_available(write_scenario: WriteScenario, tmp_path: Path) -> None:
    """A FIFO and a link to /dev/zero were listed as available, while naming them said there was no such preset."""
    folder = tmp_path / "aircraft"
    folder.mkdir()
    (folder / "small.yaml").write_text(SMALL_PRESET, encoding="utf-8")
    os.mkfifo(folder / "fifo.yaml")
    (folder / "zero.yaml").symlink_to("/dev/zero")
    (folder / ".hidden.yaml").write_text(SMALL_PRESET, encoding="utf-8")
    (folder / "sub.yaml").mkdir()
    available = ", ".join(sorted([*SHIPPED_PRESET_NAMES.split(", "), "small"]))
    for name in ("zero", "fifo"):
        path = write_scenario(f"duration: 10 s\naircraft: {name}\ninitial: {{altitude: 100 m, speed: 40 m/s}}\n")
        result = invoke("check", path)
        assert result.exit_code == 2, describe(result)
        said = f"no aircraft preset {name!r} (looked in aircraft/ beside the scenario); available: {available}"
        assert result.stderr.strip() == f"{path}:2: aircraft.preset: {said}"


# Each bad scenario: (what is changed, YAML text, the exact message after "FILE:").
BAD_SCENARIOS: list[tuple[str, str, str]] = [
    (
        "unreadable YAML",
        "duration: [1, 2\n",
        "1: invalid YAML: expected ',' or ']', but got '<stream end>'",
    ),  # the last line, not past it
    ("not a mapping", "- 1\n- 2\n", "1: a scenario file must be a YAML mapping of fields, not a list"),
    (
        "unknown top-level key",
        MINIMAL_SCENARIO + "durration: 5\n",
        "13: durration: unknown field; did you mean 'duration'?",
    ),
    (
        "unknown nested key",
        MINIMAL_SCENARIO.replace("  speed: 50 m/s", "  speed: 50 m/s\n  headng: 5 deg"),
        "13: initial.headng: unknown field; did you mean 'heading'?",
    ),
    ("missing duration", MINIMAL_SCENARIO.replace("duration: 10 s\n", ""), "1: duration: is required"),
    ("missing aircraft mass", MINIMAL_SCENARIO.replace("  mass: 1000 kg\n", ""), "4: aircraft.mass: is required"),
    ("missing initial", MINIMAL_SCENARIO.split("initial:")[0], "1: initial: is required"),
    (
        "mass zero",
        MINIMAL_SCENARIO.replace("mass: 1000 kg", "mass: 0 kg"),
        "5: aircraft.mass: must be greater than 0 kg, got '0 kg'",
    ),
    (
        "negative mass as number",
        MINIMAL_SCENARIO.replace("mass: 1000 kg", "mass: -3"),
        "5: aircraft.mass: must be greater than 0 kg, got -3 kg",
    ),
    ("dt zero", MINIMAL_SCENARIO.replace("dt: 0.01 s", "dt: 0"), "3: dt: must be greater than 0 s, got 0 s"),
    (
        "dt above duration",
        MINIMAL_SCENARIO.replace("dt: 0.01 s", "dt: 20 s"),
        "3: dt: must not exceed the duration (10 s), got 20 s",
    ),
    (
        "negative wing area",
        MINIMAL_SCENARIO.replace("wing_area: 16 m^2", "wing_area: -16 m^2"),
        "6: aircraft.wing_area: must be greater than 0 m^2, got '-16 m^2'",
    ),
    (
        "negative frontal area",
        MINIMAL_SCENARIO.replace("frontal_area: 16 m^2", "frontal_area: -1"),
        "9: aircraft.frontal_area: must be at least 0 m^2, got -1 m^2",
    ),
    (
        "non-finite number",
        MINIMAL_SCENARIO.replace("speed: 50 m/s", "speed: .nan"),
        "12: initial.speed: nan is not a finite number",
    ),
    (
        "infinite number",
        MINIMAL_SCENARIO.replace("speed: 50 m/s", "speed: .inf"),
        "12: initial.speed: inf is not a finite number",
    ),
    (
        "wrong unit",
        MINIMAL_SCENARIO.replace("speed: 50 m/s", "speed: 50 kg"),
        "12: initial.speed: '50 kg' is not a speed (expected a unit convertible to m/s, e.g. '95 kt')",
    ),
    (
        "unknown unit",
        MINIMAL_SCENARIO.replace("speed: 50 m/s", "speed: 50 knotz"),
        "12: initial.speed: cannot read '50 knotz' as a quantity ('knotz' is not defined in the unit registry); "
        "write e.g. '95 kt'",
    ),
    (
        "wrong type: boolean",
        MINIMAL_SCENARIO.replace("altitude: 1000 m", "altitude: yes"),
        "11: initial.altitude: expected a number or a string with a unit, got a boolean (true)",
    ),
    (
        "wrong type: mapping for a section",
        MINIMAL_SCENARIO + "world: 5\n",
        "13: world: must be a mapping of fields, got the number 5",
    ),
    (
        "unknown integrator",
        MINIMAL_SCENARIO + "integrator: rk5\n",
        "13: integrator: must be one of rk4, semi-implicit-euler, got 'rk5'; did you mean 'rk4'?",
    ),
    (
        "unknown model",
        MINIMAL_SCENARIO + "model: papr\n",
        "13: model: must be one of paper, point-mass, jsbsim, got 'papr'; did you mean 'paper'?",
    ),
    (
        "controls out of time order",
        MINIMAL_SCENARIO + "controls:\n  script:\n    - {at: 5 s, thrust: 1 N}\n    - {at: 2 s, thrust: 2 N}\n",
        "16: controls.script[1].at: commands must be in time order: 2 s comes after 5 s",
    ),
    (
        "control after the end",
        MINIMAL_SCENARIO + "controls:\n  script:\n    - {at: 50 s, pitch_rate: 1 deg/s}\n",
        "15: controls.script[0].at: is after the end of the run (10 s)",
    ),
    (
        "command with two actions",
        MINIMAL_SCENARIO + "controls:\n  script:\n    - {at: 1 s, thrust: 1 N, pitch_rate: 0}\n",
        "15: controls.script[0]: a command needs exactly one of thrust, throttle, hold, pitch_rate, roll_rate, press, "
        "release (got thrust, pitch_rate)",
    ),
    (
        "command without a time",
        MINIMAL_SCENARIO + "controls:\n  script:\n    - {thrust: 1 N}\n",
        "15: controls.script[0].at: is required",
    ),
    (
        "key without keyboard rate",
        MINIMAL_SCENARIO + "controls:\n  script:\n    - {at: 1 s, press: W}\n",
        "15: controls.script[0].press: key W does nothing: set controls.keyboard.thrust_rate",
    ),
    (
        "release of a key not held",
        MINIMAL_SCENARIO + "controls:\n  script:\n    - {at: 1 s, release: A}\n",
        "15: controls.script[0].release: key A is not held down (press it first)",
    ),
    (
        "unknown key",
        MINIMAL_SCENARIO + "controls:\n  keyboard: {roll_rate: 1 deg/s}\n  script:\n    - {at: 1 s, press: Q}\n",
        "16: controls.script[0].press: must be one of W, S, A, D, got 'Q'",
    ),
    (
        "ramp without duration",
        MINIMAL_SCENARIO + "controls:\n  script:\n    - at: 1 s\n      thrust: {to: 5 N}\n",
        "16: controls.script[0].thrust.over: is required",
    ),
    (
        "initial bank beyond limit",
        MINIMAL_SCENARIO + "  bank: 50 deg\ncontrols:\n  limits: {bank: 30 deg}\n",
        "13: initial.bank: 50 deg is beyond controls.limits.bank (30 deg)",
    ),
    (
        "initial pitch beyond limit",
        MINIMAL_SCENARIO + "  pitch: -20 deg\ncontrols:\n  limits: {pitch: 15 deg}\n",
        "13: initial.pitch: -20 deg is beyond controls.limits.pitch (15 deg)",
    ),
    (
        "initial thrust above limit",
        MINIMAL_SCENARIO + "  thrust: 2 kN\ncontrols:\n  limits: {max_thrust: 1500 N}\n",
        "13: initial.thrust: 2000 N is above controls.limits.max_thrust (1500 N)",
    ),
    (
        "pitch number in radians out of range",
        MINIMAL_SCENARIO + "  pitch: 10\n",
        "13: initial.pitch: must be at most 1.5708 rad, got 10 rad (a number without a unit is in rad: write the "
        "unit, e.g. '10 deg')",
    ),
    (
        "a bank limit in degrees without a unit",  # said only "got 60 rad" (fuzzing)
        MINIMAL_SCENARIO + "controls: {limits: {bank: 60}}\n",
        "13: controls.limits.bank: must be at most 3.14159 rad, got 60 rad (a number without a unit is in rad: "
        "write the unit, e.g. '60 deg')",
    ),
    (
        "negative drag coefficient (dimensionless: shown bare)",
        MINIMAL_SCENARIO.replace("drag_coefficient: 0.04", "drag_coefficient: -0.1"),
        "8: aircraft.drag_coefficient: must be at least 0, got -0.1",
    ),
    (
        "altitude at the ground",
        MINIMAL_SCENARIO.replace("altitude: 1000 m", "altitude: 0 m"),
        "11: initial.altitude: must be greater than 0 m, got '0 m'",
    ),
    (
        "log rate above 1/dt",
        MINIMAL_SCENARIO + "outputs: {log_rate: 500 Hz}\n",
        "13: outputs.log_rate: must be at most 1/dt = 100 Hz, got 500 Hz",
    ),
    ("duplicate key", MINIMAL_SCENARIO + "duration: 5 s\n", "13: duration: duplicate key (it is already given above)"),
    # a null key is named as YAML writes it, null (it read outputs.None)
    (
        "a null key in a section",
        MINIMAL_SCENARIO + "outputs: {null: 1}\n",
        "13: outputs.null: unknown field; expected one of: log, plot, plot_format, log_rate",
    ),
    (
        "a null key at the top",
        MINIMAL_SCENARIO + "null: 3\n",
        "13: null: unknown field; expected one of: name, description, duration, dt, integrator, model, world, "
        "aircraft, initial, controls, outputs",
    ),
    (
        "a null key written ~",
        MINIMAL_SCENARIO + "outputs: {~: 1}\n",
        "13: outputs.null: unknown field; expected one of: log, plot, plot_format, log_rate",
    ),
    # other keys that are not text are named as written too (they read True and 31)
    (
        "a key that YAML reads as true",
        MINIMAL_SCENARIO + "outputs: {yes: 1}\n",
        "13: outputs.yes: unknown field; expected one of: log, plot, plot_format, log_rate",
    ),
    (
        "a key that YAML reads as a number",
        MINIMAL_SCENARIO + "0x1F: 1\n",
        "13: 0x1F: unknown field; expected one of: name, description, duration, dt, integrator, model, world, "
        "aircraft, initial, controls, outputs",
    ),
    ("a null key twice", MINIMAL_SCENARIO + "null: 1\n~: 2\n", "14: null: duplicate key (it is already given above)"),
    (
        "a null key twice in a mapping merged in",
        MINIMAL_SCENARIO + "outputs:\n  <<: {null: 1, ~: 2}\n",
        "14: outputs.null: duplicate key (it is already given above)",
    ),
    (
        "two merge keys in one mapping",  # the first was dropped without a word
        MINIMAL_SCENARIO
        + "controls:\n  script:\n    - &a {at: 1 s, thrust: 900 N}\n    - &b {at: 2 s, pitch_rate: 1 deg/s}\n"
        + "    - <<: *a\n      <<: *b\n      at: 3 s\n",
        "18: controls.script[2].<<: duplicate key (it is already given above)",
    ),
    (
        "a duplicate key in a mapping merged in",  # taken as written
        MINIMAL_SCENARIO + "controls:\n  script:\n    - {<<: {at: 1 s, thrust: 900 N, at: 2 s}}\n",
        "15: controls.script[0].at: duplicate key (it is already given above)",
    ),
    (
        "duplicate key beside a merge key",
        MINIMAL_SCENARIO
        + "controls:\n  script:\n    - &c {at: 1 s, thrust: 900 N}\n    - {<<: *c, at: 2 s, at: 3 s}\n",
        "16: controls.script[1].at: duplicate key (it is already given above)",
    ),
    (
        "unknown preset",
        MINIMAL_SCENARIO.replace("aircraft:\n  mass: 1000 kg", "aircraft: cessna\nxaircraft:\n  mass: 1000 kg"),
        "4: aircraft.preset: no aircraft preset 'cessna' (looked in aircraft/ beside the scenario); available: "
        + ", ".join(sorted(p.stem for p in (SCENARIOS / "aircraft").glob("*.yaml"))),  # the shipped presets
    ),
    (
        "bad plot format",
        MINIMAL_SCENARIO + "outputs: {plot_format: jpg}\n",
        "13: outputs.plot_format: must be one of png, svg, pdf, got 'jpg'; did you mean 'png'?",
    ),
    (
        "latitude out of range",
        MINIMAL_SCENARIO + "world:\n  origin: {latitude_deg: 95}\n",
        "14: world.origin.latitude_deg: must be at most 90 deg, got 95 deg",
    ),
    # the point-mass model, the atmosphere and the wind
    (
        "paper option on the point-mass model",
        MINIMAL_SCENARIO + "model: {name: point-mass, forward_axis: body, aerodynamics: fixed}\n",
        "13: model.forward_axis: is an option of model paper, not of model point-mass",
    ),
    (
        "point-mass option on the paper model",
        MINIMAL_SCENARIO + "model: {name: paper, aerodynamics: polar}\n",
        "13: model.aerodynamics: is an option of model point-mass, not of model paper",
    ),
    (
        "unknown aerodynamics",
        MINIMAL_SCENARIO + "model: {name: point-mass, aerodynamics: table}\n",
        "13: model.aerodynamics: must be one of polar, fixed, got 'table'",
    ),
    (
        "point-mass without a polar",
        MINIMAL_SCENARIO + "model: point-mass\n",
        "4: aircraft.lift_slope: is required by the point-mass model (or model.aerodynamics: fixed)",
    ),
    (
        "paper model without C_L",
        MINIMAL_SCENARIO.replace("  lift_coefficient: 0.4\n", ""),
        "4: aircraft.lift_coefficient: is required by the paper model",
    ),
    (
        "fixed aerodynamics without C_D",
        MINIMAL_SCENARIO.replace("  drag_coefficient: 0.04\n", "") + "model: {name: point-mass, aerodynamics: fixed}\n",
        "4: aircraft.drag_coefficient: is required by aerodynamics: fixed",
    ),
    (
        "negative lift slope",
        POINT_MASS_SCENARIO.replace("lift_slope: 5 /rad", "lift_slope: -5 /rad"),
        "11: aircraft.lift_slope: must be at least 0 1/rad, got '-5 /rad'",
    ),
    (
        "lift slope in the wrong unit",
        POINT_MASS_SCENARIO.replace("lift_slope: 5 /rad", "lift_slope: 5 m"),
        "11: aircraft.lift_slope: '5 m' is not a lift slope (expected a unit convertible to 1/rad, e.g. '0.1 /deg')",
    ),
    (
        "zero-lift angle out of range",
        POINT_MASS_SCENARIO.replace("zero_lift_angle: -3 deg", "zero_lift_angle: -3"),
        "12: aircraft.zero_lift_angle: must be at least -1.5708 rad, got -3 rad (a number without a unit is in rad: "
        "write the unit, e.g. '-3 deg')",
    ),
    (
        "min C_L above max C_L",
        POINT_MASS_SCENARIO.replace(
            "  induced_drag_factor: 0.05\n", "  induced_drag_factor: 0.05\n  min_lift_coefficient: 2\n"
        ),
        "16: aircraft.min_lift_coefficient: must be below max_lift_coefficient (1.5), got 2",
    ),
    (
        "unknown atmosphere",
        MINIMAL_SCENARIO + "world: {atmosphere: standard}\n",
        "13: world.atmosphere: must be one of constant, isa, got 'standard'",
    ),
    (
        "density with the standard atmosphere",
        MINIMAL_SCENARIO + "world: {atmosphere: isa, density: 1.2 kg/m^3}\n",
        "13: world.density: is for atmosphere: constant (the standard atmosphere gives the density at each altitude)",
    ),
    (
        "ground below the standard atmosphere",
        MINIMAL_SCENARIO + "world: {atmosphere: isa, origin: {altitude: -6 km}}\n",
        "13: world.origin.altitude: must be within the standard atmosphere, -5 km to 86 km above mean sea level, "
        "got -6000 m",
    ),
    (
        "start above the standard atmosphere",
        MINIMAL_SCENARIO.replace("altitude: 1000 m", "altitude: 90 km") + "world: {atmosphere: isa}\n",
        "11: initial.altitude: is above the standard atmosphere's top (86 km MSL): 90000 m MSL",
    ),
    (
        "wind in the wrong unit",
        MINIMAL_SCENARIO + "world:\n  wind: {east: 10 kg}\n",
        "14: world.wind.east: '10 kg' is not a speed (expected a unit convertible to m/s, e.g. '95 kt')",
    ),
    (
        "wind speed without its direction",
        MINIMAL_SCENARIO + "world:\n  wind: {speed: 10 kt}\n",
        "14: world.wind.from: is required with world.wind.speed",
    ),
    (
        "shear in the wrong unit",
        MINIMAL_SCENARIO + "world:\n  wind:\n    shear: {east: 5 m/s}\n",
        "15: world.wind.shear.east: '5 m/s' is not a shear (expected a unit convertible to 1/s, "
        "e.g. '2 kt / (1000 ft)')",
    ),
    (
        "turbulence without an intensity",
        MINIMAL_SCENARIO + "world:\n  wind:\n    turbulence: {seed: 3, sigma_u: 1, sigma_v: 1}\n",
        "15: world.wind.turbulence.severity: is required unless sigma_u, sigma_v and sigma_w are all given",
    ),
    (
        "unknown severity",
        MINIMAL_SCENARIO + "world:\n  wind:\n    turbulence: {severity: strong}\n",
        "15: world.wind.turbulence.severity: must be one of light, moderate, severe, got 'strong'",
    ),
    (
        "seed not an integer",
        MINIMAL_SCENARIO + "world:\n  wind:\n    turbulence: {severity: light, seed: 1.5}\n",
        "15: world.wind.turbulence.seed: must be an integer, got the number 1.5",
    ),
    (
        "negative seed",
        MINIMAL_SCENARIO + "world:\n  wind:\n    turbulence: {severity: light, seed: -1}\n",
        "15: world.wind.turbulence.seed: must be at least 0, got -1",
    ),
    (
        "negative gust intensity",
        MINIMAL_SCENARIO + "world:\n  wind:\n    turbulence: {severity: light, sigma_w: -1 m/s}\n",
        "15: world.wind.turbulence.sigma_w: must be at least 0 m/s, got '-1 m/s'",
    ),
    (
        "zero scale length",
        MINIMAL_SCENARIO + "world:\n  wind:\n    turbulence: {severity: light, scale_w: 0 m}\n",
        "15: world.wind.turbulence.scale_w: must be greater than 0 m, got '0 m'",
    ),
    (
        "turbulence series too fine",
        MINIMAL_SCENARIO + "world:\n  wind:\n    turbulence: {severity: light, step: 1 ns}\n",
        "15: world.wind.turbulence.step: the run would need about 3 TB of memory, more than the limit 500 MB "
        "(--max-memory): 1e+10 turbulence samples at 300 B",
    ),
    (
        "turbulence not a mapping",
        MINIMAL_SCENARIO + "world:\n  wind:\n    turbulence: light\n",
        "15: world.wind.turbulence: must be a mapping of fields, got the string 'light'",
    ),
    (
        "gravity model misspelt",
        MINIMAL_SCENARIO + "world:\n  gravity: WGS-84\n",
        "14: world.gravity: unknown gravity model 'WGS-84'; did you mean 'wgs84'? "
        "(models: wgs84; or an acceleration, e.g. '9.80665 m/s^2')",
    ),
    (
        "unknown gravity model",
        MINIMAL_SCENARIO + "world:\n  gravity: egm2008\n",
        "14: world.gravity: unknown gravity model 'egm2008' (models: wgs84; or an acceleration, e.g. '9.80665 m/s^2')",
    ),
    (
        "gravity in the wrong unit",
        MINIMAL_SCENARIO + "world:\n  gravity: 9.8 m/s\n",
        "14: world.gravity: '9.8 m/s' is not an acceleration (expected a unit convertible to m/s^2, "
        "e.g. '32.174 ft/s^2')",
    ),
    (
        "negative gravity",
        MINIMAL_SCENARIO + "world:\n  gravity: -9.8 m/s^2\n",
        "14: world.gravity: must be at least 0 m/s^2, got '-9.8 m/s^2'",
    ),
    (
        "gravity as a mapping",
        MINIMAL_SCENARIO + "world:\n  gravity: {model: wgs84}\n",
        "14: world.gravity: must be an acceleration (e.g. '9.80665 m/s^2') or a model (wgs84), got a mapping",
    ),
    (
        "a heading in degrees without a unit",  # flew 90 rad, normalised: 116.62 deg
        MINIMAL_SCENARIO.replace("  speed: 50 m/s", "  speed: 50 m/s\n  heading: 90"),
        "13: initial.heading: a number without a unit is in rad, and 90 rad is more than a turn (6.28319 rad "
        "either way): write the unit, e.g. '90 deg'",
    ),
    (
        "a heading with a leading zero",  # YAML 1.1's octal 37: flew 319.94 deg
        MINIMAL_SCENARIO.replace("  speed: 50 m/s", "  speed: 50 m/s\n  heading: 045"),
        "13: initial.heading: a number without a unit is in rad, and 37 rad (YAML reads 045 as an octal number) "
        "is more than a turn (6.28319 rad either way): write the unit, e.g. '45 deg'",
    ),
    (
        "a heading a rounding beyond a turn without a unit",  # said "6.28319 rad is more than ... (6.28319 rad"
        MINIMAL_SCENARIO.replace("  speed: 50 m/s", "  speed: 50 m/s\n  heading: 6.28318530718"),
        "13: initial.heading: a number without a unit is in rad, and 6.28318530718 rad is more than a turn "
        "(6.2831853071796 rad either way): write the unit, e.g. '6.28319 deg'",
    ),
    (
        "a heading just beyond a turn without a unit",
        MINIMAL_SCENARIO.replace("  speed: 50 m/s", "  speed: 50 m/s\n  heading: -6.2832"),
        "13: initial.heading: a number without a unit is in rad, and -6.2832 rad is more than a turn (6.28319 rad "
        "either way): write the unit, e.g. '-6.2832 deg'",
    ),
    (
        "a wind from in degrees without a unit",  # blew from about 350 deg
        MINIMAL_SCENARIO + "world:\n  wind: {from: 270, speed: 10 kt}\n",
        "14: world.wind.from: a number without a unit is in rad, and 270 rad is more than a turn (6.28319 rad "
        "either way): write the unit, e.g. '270 deg'",
    ),
    (
        "turbulence with no airspeed",
        MINIMAL_SCENARIO.replace("speed: 50 m/s", "speed: 0 m/s")
        + "world:\n  wind:\n    turbulence: {severity: light}\n",
        "15: world.wind.turbulence.airspeed: is required: the frozen field moves past at the airspeed, and "
        "initial.speed is not positive",
    ),
]


@pytest.mark.parametrize(("case", "text", "message"), BAD_SCENARIOS, ids=[case for case, _, _ in BAD_SCENARIOS])
def test_bad_scenario_message(case: str, text: str, message: str, write_scenario: WriteScenario) -> None:
    path = write_scenario(text)
    with pytest.raises(InputFileError) as caught:
        load_scenario(path)
    lines = str(caught.value).splitlines()
    assert f"{path}:{message}" in lines, f"{case}: got {lines}"


def test_check_names_a_null_key_null(write_scenario: WriteScenario) -> None:
    path = write_scenario(MINIMAL_SCENARIO + "outputs: {null: 1}\n")
    result = invoke("check", path)
    assert result.exit_code == 2, describe(result)
    assert result.stdout == ""
    assert result.stderr == (
        f"{path}:13: outputs.null: unknown field; expected one of: log, plot, plot_format, log_rate\n"
    )


POINT_MASS_C172 = "duration: 10 s\nmodel: point-mass\naircraft: c172p\ninitial: {altitude: 500 ft, speed: 95 kt}\n"


@pytest.mark.parametrize(
    ("written", "heading_deg"),
    [
        ("6.28", math.degrees(6.28)),  # just inside a turn: radians
        ("-6.28", 360.0 - math.degrees(6.28)),
        ("1.5708", math.degrees(1.5708)),
        ("'6.28'", math.degrees(6.28)),  # a number written as text is a number
        ("90 deg", 90.0),
        ("450 deg", 90.0),  # with a unit any angle, normalised as before
        ("-90 deg", 270.0),
        ("'045 deg'", 45.0),
        ("20 rad", math.degrees(20.0 - 6.0 * math.pi)),
    ],
)
def test_a_heading_is_radians_within_a_turn_without_a_unit_and_any_angle_with_one(
    written: str, heading_deg: float, write_scenario: WriteScenario
) -> None:
    text = POINT_MASS_C172.replace("speed: 95 kt}", f"speed: 95 kt, heading: {written}}}")
    text += f"world:\n  wind: {{from: {written}, speed: 10 kt}}\ncontrols:\n  hold: {{bank: {{heading: {written}}}}}\n"
    scenario = load_scenario(write_scenario(text))
    assert math.degrees(scenario.initial.heading_rad) == pytest.approx(heading_deg, abs=1e-9)
    assert math.degrees(math.atan2(-scenario.world.wind.east_mps, -scenario.world.wind.north_mps)) % 360.0 == (
        pytest.approx(heading_deg, abs=1e-9)
    )  # the wind blows from there


@pytest.mark.parametrize(
    ("field", "text", "line"),
    [
        ("controls.hold.bank.heading", "controls:\n  hold: {bank: {heading: 90}}\n", 6),
        (
            "controls.script[0].hold.bank.heading",
            "controls:\n  script:\n    - {at: 1 s, hold: {bank: {heading: 90}}}\n",
            7,
        ),
        ("initial.heading", "", 4),
    ],
)
def test_a_heading_beyond_a_turn_without_a_unit_is_refused_wherever_it_is(
    field: str, text: str, line: int, write_scenario: WriteScenario
) -> None:
    base = POINT_MASS_C172 if field != "initial.heading" else POINT_MASS_C172.replace("95 kt}", "95 kt, heading: '90'}")
    path = write_scenario(base + text)
    with pytest.raises(InputFileError) as caught:
        load_scenario(path)
    assert str(caught.value).splitlines() == [
        f"{path}:{line}: {field}: a number without a unit is in rad, and 90 rad is more than a turn (6.28319 rad "
        "either way): write the unit, e.g. '90 deg'"
    ]


@pytest.mark.parametrize(
    ("script", "expected"),
    [
        ("[{at: -1 s, thrust: 1000 N}]", ["14: controls.script[0].at: must be at least 0 s, got '-1 s'"]),
        (
            "[{at: -1 s, thrust: 1000 N}, {at: 0.5 s, thrust: 900 N}]",  # the refused time orders nothing after it
            ["14: controls.script[0].at: must be at least 0 s, got '-1 s'"],
        ),
        (
            "[{at: 5 s, thrust: 1 N}, {at: -1 s, thrust: 2 N}, {at: 2 s, thrust: 3 N}]",
            [
                "14: controls.script[1].at: must be at least 0 s, got '-1 s'",
                "14: controls.script[2].at: commands must be in time order: 2 s comes after 5 s",
            ],
        ),
    ],
)
def test_a_command_before_0_s_is_reported_once(script: str, expected: list[str], write_scenario: WriteScenario) -> None:
    """Not also 'commands must be in time order: -1 s comes after 0 s', which contradicted the first."""
    path = write_scenario(MINIMAL_SCENARIO + f"controls:\n  script: {script}\n")
    with pytest.raises(InputFileError) as caught:
        load_scenario(path)
    assert str(caught.value).splitlines() == [f"{path}:{line}" for line in expected]


def test_all_problems_reported_at_once(write_scenario: WriteScenario) -> None:
    text = MINIMAL_SCENARIO.replace("mass: 1000 kg", "mass: 0").replace("speed: 50 m/s", "speed: fast") + "foo: 1\n"
    with pytest.raises(InputFileError) as caught:
        load_scenario(write_scenario(text))
    assert [e.field for e in caught.value.errors] == ["aircraft.mass", "initial.speed", "foo"]


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(InputFileError, match=r"nope\.yaml: no such file"):
        load_scenario(tmp_path / "nope.yaml")


def test_a_log_rate_below_one_per_run_logs_the_first_and_last_samples(write_scenario: WriteScenario) -> None:
    scenario = load_scenario(write_scenario(MINIMAL_SCENARIO + "outputs: {log_rate: 1e-320 Hz}\n"))
    assert scenario.log_every_steps == 1000  # the run's 1000 steps (1 / (rate dt) would overflow)
    assert scenario.estimate().samples == 2


def test_a_key_written_beside_a_merge_key_overrides_the_merged_one(write_scenario: WriteScenario) -> None:
    """YAML's merge key: ``{<<: *c, at: 2 s}`` is the anchored mapping with its own ``at`` (was a duplicate key)."""
    script = "controls:\n  script:\n    - &c {at: 1 s, thrust: 900 N}\n    - {<<: *c, at: 2 s}\n"
    commands = load_scenario(write_scenario(MINIMAL_SCENARIO + script)).commands
    assert commands == (SetThrust(1.0, 900.0), SetThrust(2.0, 900.0))


@pytest.mark.parametrize(
    ("script", "line", "field"),
    [
        ("    - &c {at: 1 s, at: 2 s}\n    - {<<: *c}\n", 15, "controls.script[0].at"),  # built, then merged
        ("    - {<<: &c {at: 1 s, at: 2 s}}\n    - {<<: *c}\n", 15, "controls.script[0].at"),  # merged twice
        ("    - &c {at: 1 s, at: 2 s}\n    - *c\n", 15, "controls.script[0].at"),  # built twice
    ],
    ids=["anchored and merged", "merged where anchored, and again", "anchored and aliased"],
)
def test_a_duplicate_key_in_a_mapping_met_twice_is_reported_once(
    write_scenario: WriteScenario, script: str, line: int, field: str
) -> None:
    """The mapping is written once, with one duplicate: it was reported again at every place it lands."""
    path = write_scenario(MINIMAL_SCENARIO + "controls:\n  script:\n" + script)
    with pytest.raises(InputFileError) as caught:
        load_scenario(path)
    assert [str(error) for error in caught.value.errors] == [
        f"{path}:{line}: {field}: duplicate key (it is already given above)"
    ]


@pytest.mark.parametrize(
    ("dt", "outputs", "rate_hz"),
    [
        ("0.01 s", "", 20.0),
        ("0.05 s", "", 20.0),
        ("0.1 s", "", 10.0),
        ("0.1 s", "outputs: {log_rate: 5 Hz}\n", 5.0),
        ("0.03 s", "", 1.0 / 0.06),
        ("0.007 s", "", 1.0 / 0.049),
    ],
    ids=[
        "fine dt",
        "dt at 1/20 s",
        "coarse dt: every step",
        "written",
        "every 2 steps of 0.03 s, said as 16.7 Hz",
        "every 7 steps of 0.007 s",
    ],
)
def test_the_default_log_rate_is_20_hz_or_every_step(
    write_scenario: WriteScenario, dt: str, outputs: str, rate_hz: float
) -> None:
    """dt 0.1 s with no outputs section was refused for the default 20 Hz, a field the user never wrote."""
    scenario = load_scenario(write_scenario(MINIMAL_SCENARIO.replace("dt: 0.01 s", f"dt: {dt}") + outputs))
    assert scenario.outputs.log_rate_hz == pytest.approx(rate_hz, rel=1e-15)
    assert scenario.log_every_steps == round(1.0 / (rate_hz * scenario.dt_s))


def test_a_log_rate_written_above_1_over_dt_is_still_refused(write_scenario: WriteScenario) -> None:
    path = write_scenario(MINIMAL_SCENARIO.replace("dt: 0.01 s", "dt: 0.1 s") + "outputs: {log_rate: 20 Hz}\n")
    with pytest.raises(InputFileError, match=r"outputs.log_rate: must be at most 1/dt = 10 Hz, got 20 Hz"):
        load_scenario(path)


@pytest.mark.parametrize(("rate", "every"), [("30 Hz", "3.33333"), ("40 Hz", "2.5"), ("33.3 Hz", "3.003")])
def test_a_log_rate_that_is_no_whole_number_of_steps_is_refused(
    write_scenario: WriteScenario, rate: str, every: str
) -> None:
    """30 Hz at dt 0.01 s was logged every 3 steps, 33.3 Hz, without a word (fuzzing); compare then disagreed."""
    path = write_scenario(MINIMAL_SCENARIO + f"outputs: {{log_rate: {rate}}}\n")
    with pytest.raises(InputFileError) as raised:
        load_scenario(path)
    message = str(raised.value)
    assert (
        f":13: outputs.log_rate: {rate} is not a whole number of steps of dt = 0.01 s (every {every} steps)" in message
    )
    suggested = re.findall(r"(?:such as|or) ([\d.]+ Hz) \(every \d+\)", message)
    assert len(suggested) == 2
    for other in suggested:  # each suggestion is taken
        load_scenario(write_scenario(MINIMAL_SCENARIO + f"outputs: {{log_rate: {other}}}\n", "suggested"))


@pytest.mark.parametrize(("rate", "dt", "every"), [("25 Hz", "0.01 s", 4), ("33.33 Hz", "0.01 s", 3),
                                                   ("33.3333 Hz", "0.01 s", 3), ("100 Hz", "0.01 s", 1),
                                                   ("0.05 Hz", "0.01 s", 1000), ("0.09 Hz", "3 s", 4)])  # fmt: skip
def test_a_log_rate_of_every_nth_step_is_taken(write_scenario: WriteScenario, rate: str, dt: str, every: int) -> None:
    """Within 0.01% of 1/(n dt) is every n-th step; below 1/duration the first and last states (also where dt does
    not divide the duration: 0.09 Hz over 10 s at dt 3 s was refused, every 3.7 steps, by fuzzing)."""
    text = MINIMAL_SCENARIO.replace("dt: 0.01 s", f"dt: {dt}") + f"outputs: {{log_rate: {rate}}}\n"
    scenario = load_scenario(write_scenario(text))
    assert scenario.log_every_steps == every


@pytest.mark.parametrize(("second", "line"), [("---\nname: b\n", 13), ("...\n---\n", 14)],
                         ids=["two documents", "an empty second"])  # fmt: skip
def test_a_second_document_is_said_whole(write_scenario: WriteScenario, second: str, line: int) -> None:
    """It said only "but found another document", the second half of PyYAML's sentence (fuzzing)."""
    path = write_scenario(MINIMAL_SCENARIO + second)
    with pytest.raises(InputFileError, match=rf":{line}: invalid YAML: expected a single document in the stream, "
                       r"but found another document$"):  # fmt: skip
        load_scenario(path)


AIRCRAFT_LINE = MINIMAL_SCENARIO[MINIMAL_SCENARIO.index("aircraft:") : MINIMAL_SCENARIO.index("initial:")]


@pytest.mark.parametrize(
    ("aircraft", "said"),
    [
        ("aircraft: 737\n", "4: aircraft: must be a preset's name or a mapping of fields, got the number 737 (quote it "
         "for a preset's name: '737')"),
        ("", "1: aircraft: is required: a preset's name (such as c172p) or a mapping of fields"),
        ("aircraft: {preset: 737}\n", "4: aircraft.preset: must be a string, got the number 737 (quote it for a name: "
         "'737')"),
        ("aircraft: {preset: c172p, engine: {throttle: 1, airspeed: [0 kt, 200 kt], density: [1.2 kg/m^3], thrust: "
         "[[[0 N], [0 N]]]}}\n", "4: aircraft.engine.throttle: must be a list, got the number 1"),
        ("aircraft: {preset: c172p, engine: {throttle: [0, 1], airspeed: [0 kt], density: [1.2 kg/m^3], thrust: "
         "[[[0 N]], [[0 N, 0 N]]]}}\n", "4: aircraft.engine.thrust[1][0]: must be a list of 1 entry (the table's "
         "shape), got 2 entries"),
        ("aircraft: {preset: c172p, engine: {throttle: [0, 1], airspeed: [0 kt], density: [1.2 kg/m^3], thrust: "
         "[[[0 N]]]}}\n", "4: aircraft.engine.thrust: must be a list of 2 entries (the table's shape), got 1 entry"),
    ],
    ids=["a number", "missing", "a preset's name as a number", "a table's axis as a number", "a row too long",
         "too few rows"],
)  # fmt: skip
def test_an_aircraft_problem_is_one_line_not_one_per_field_it_lacks(
    write_scenario: WriteScenario, aircraft: str, said: str
) -> None:
    """Each gave follow-on lines (five fields "required", "no aircraft preset ''", "must not be empty"): fuzzing."""
    path = write_scenario(MINIMAL_SCENARIO.replace(AIRCRAFT_LINE, aircraft))
    with pytest.raises(InputFileError) as raised:
        load_scenario(path)
    assert [line.removeprefix(f"{path}:") for line in str(raised.value).splitlines()] == [said]


POINT_MASS_AIRCRAFT = """\
mass: 800 kg
wing_area: 16 m^2
lift_slope: 5 /rad
zero_lift_angle: -3 deg
max_lift_coefficient: 1.4
zero_lift_drag_coefficient: 0.03
induced_drag_factor: 0.08
engine:
  throttle: THROTTLES
  airspeed: [0 m/s, 100 m/s]
  density: [1.0 kg/m^3, 1.3 kg/m^3]
  thrust: [[[0 N, 0 N], [0 N, 0 N]], [[1000 N, 1000 N], [800 N, 800 N]]]
"""
FLIES_BY_THROTTLE = "model: point-mass\naircraft: pp\ninitial: {altitude: 1000 m, speed: 50 m/s, throttle: 0.5}\n"


@pytest.mark.parametrize(
    ("throttles", "said"), [("[0, 1]", None), ("[0, 1.5]", "throttle values must lie within 0..1")]
)
def test_a_presets_wrong_engine_is_told_at_the_preset_not_as_an_aircraft_without_one(
    tmp_path: Path, throttles: str, said: str | None
) -> None:
    """It was told twice: at the preset's engine, and as ``initial.throttle: needs an aircraft with an engine``."""
    (tmp_path / "aircraft").mkdir()
    preset = tmp_path / "aircraft" / "pp.yaml"
    preset.write_text(POINT_MASS_AIRCRAFT.replace("THROTTLES", throttles), encoding="utf-8")
    path = tmp_path / "s.yaml"
    path.write_text(f"duration: 2 s\n{FLIES_BY_THROTTLE}", encoding="utf-8")
    result = invoke("check", path)
    if said is None:
        assert result.exit_code == 0, describe(result)
        return
    assert result.exit_code == 2, describe(result)
    assert result.stderr.splitlines() == [f"{preset}:8: engine: {said}"]


@pytest.mark.parametrize("model", ["point-mass", "jsbsim"])
def test_an_engine_of_its_own_is_no_missing_engine_when_another_field_is_wrong(
    write_scenario: WriteScenario, model: str
) -> None:
    """A problem before the engine leaves its table unbuilt: that read as ``needs an aircraft with an engine``.

    Model jsbsim: the aircraft's JSBSim name is kept (not ``JSBSim has no aircraft ''``).
    """
    aircraft = "aircraft:\n  jsbsim: c172p\n" + "".join(f"  {line}\n" for line in POINT_MASS_AIRCRAFT.splitlines())
    text = f"duration: -2 s\n{FLIES_BY_THROTTLE.replace('aircraft: pp', aircraft.rstrip())}"
    text = text.replace("model: point-mass", f"model: {model}\nworld: {{atmosphere: isa}}")
    path = write_scenario(text.replace("THROTTLES", "[0, 1]"))
    result = invoke("check", path)
    assert result.exit_code == 2, describe(result)
    assert result.stderr.splitlines() == [f"{path}:1: duration: must be greater than 0 s, got '-2 s'"]


# U+0085, U+2028, U+2029: line breaks to YAML 1.1 (PyYAML, libyaml), not to YAML 1.2, editors or `grep -n`
UNICODE_BREAKS = [("\x85", "NEL"), ("\u2028", "LS"), ("\u2029", "PS")]


@pytest.mark.parametrize("character", [c for c, _ in UNICODE_BREAKS], ids=[n for _, n in UNICODE_BREAKS])
def test_a_unicode_line_separator_in_a_string_moves_no_later_line(
    write_scenario: WriteScenario, character: str
) -> None:
    """A misspelled field on line 3 was reported at line 4, every later line one further on (fuzzing)."""
    text = MINIMAL_SCENARIO.replace("duration: 10 s", f'description: "pasted{character}text"\ndurration: 10 s')
    path = write_scenario(text)
    result = invoke("check", path)
    assert result.exit_code == 2, describe(result)
    assert result.stderr == (
        f"{path}:1: duration: is required\n{path}:3: durration: unknown field; did you mean 'duration'?\n"
    )


@pytest.mark.parametrize("character", [c for c, _ in UNICODE_BREAKS], ids=[n for _, n in UNICODE_BREAKS])
def test_a_unicode_line_separator_in_a_comment_is_part_of_the_comment(
    write_scenario: WriteScenario, character: str
) -> None:
    """The rest of the comment was read as YAML: the file refused as invalid, or a field in it taken (fuzzing)."""
    path = write_scenario(f"# pasted from a web page:{character} see the manual\n{MINIMAL_SCENARIO}")
    result = invoke("check", path)
    assert result.exit_code == 0, describe(result)
    hidden = MINIMAL_SCENARIO.replace("duration: 10 s", f"duration: 10 s  # was{character}dt: 1 s")
    scenario = load_scenario(write_scenario(f'{hidden}description: "a{character} b"\n'))
    assert (scenario.dt_s, scenario.description) == (0.01, f"a{character} b")  # the string as written


@pytest.mark.parametrize("text", ["---\n", "---"], ids=["with a line break", "without"])
def test_an_empty_document_is_reported_at_its_only_line(write_scenario: WriteScenario, text: str) -> None:
    """``---`` and a line break was said at line 2, past the end of the file (fuzzing)."""
    path = write_scenario(text)
    result = invoke("check", path)
    assert result.exit_code == 2, describe(result)
    assert result.stderr == f"{path}:1: a scenario file must be a YAML mapping of fields, not nothing (null)\n"


def test_a_key_that_is_a_list_or_a_mapping_is_refused_at_its_line(write_scenario: WriteScenario) -> None:
    """Each was named as Python writes it: "['a', 'b']: unknown field; expected one of: ..." (fuzzing)."""
    path = write_scenario(MINIMAL_SCENARIO + "? [a, b]\n: 1\noutputs:\n  {log: x}: 2\n")
    result = invoke("check", path)
    assert result.exit_code == 2, describe(result)
    assert result.stderr == (
        f"{path}:13: a key must be a name, got a list\n{path}:16: outputs: a key must be a name, got a mapping\n"
    )
