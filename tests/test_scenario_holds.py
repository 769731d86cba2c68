"""Scenario files with holds, a throttle and a trim: they load to the core's objects, fly as asked, and every
misuse is reported as FILE:LINE: field: message."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from flightsim_cli.core.atmosphere import calibrated_airspeed_mps
from flightsim_cli.core.holds import BankHold, HoldCommand, PitchHold, ThrustHold
from flightsim_cli.runner import simulate_scenario
from flightsim_cli.scenario import load_scenario
from flightsim_cli.yaml_source import InputFileError
from tests.conftest import MINIMAL_SCENARIO, describe, invoke

WriteScenario = Callable[..., Path]
KT = 1852.0 / 3600.0  # m/s
ENGINE = (
    "  engine: {throttle: [0, 1], airspeed: [0, 100 m/s], density: [0.5, 1.3],\n"
    "           thrust: [[[0, 0], [0, 0]], [[2000 N, 3000 N], [1500 N, 2500 N]]]}\n"
)
POLAR = (
    "  lift_slope: 5 /rad\n  zero_lift_angle: -3 deg\n  max_lift_coefficient: 1.5\n"
    "  zero_lift_drag_coefficient: 0.03\n  induced_drag_factor: 0.05\n"
)
# MINIMAL_SCENARIO's 12 lines, model and world, a polar (5 lines), an engine (2): text added starts at line 22.
POINT_MASS = MINIMAL_SCENARIO.replace("  frontal_area: 16 m^2\n", "  frontal_area: 16 m^2\n" + POLAR + ENGINE).replace(
    "aircraft:", "model: point-mass\nworld: {atmosphere: isa}\naircraft:"
)
PAPER = MINIMAL_SCENARIO  # no engine, constant density; text added starts at line 13


def test_holds_throttle_and_trim_load_to_the_core(write_scenario: WriteScenario) -> None:
    text = POINT_MASS.replace("  speed: 50 m/s\n", "  speed: 50 m/s\n  trim: {throttle: 1}\n") + (
        "controls:\n"
        "  hold: {pitch: {calibrated_airspeed: 95 kt}, bank: 0 deg}\n"
        "  script:\n"
        "    - {at: 2 s, hold: {bank: {heading: 90 deg}, thrust: {mach: 0.15}}}\n"
    )
    scenario = load_scenario(write_scenario(text))
    assert scenario.holds == (
        HoldCommand(0.0, pitch=PitchHold("calibrated_airspeed", 95 * KT), bank=BankHold("bank", 0.0)),
        HoldCommand(2.0, bank=BankHold("heading", math.pi / 2), thrust=ThrustHold("mach", 0.15)),
    )
    assert scenario.trim is not None
    assert scenario.initial_throttle == pytest.approx(1.0)
    assert scenario.initial.vertical_speed_mps == pytest.approx(50.0 * math.sin(scenario.trim.flight_path_rad))
    assert scenario.initial.pitch_rad == scenario.trim.pitch_rad


def test_a_held_climb_keeps_its_calibrated_airspeed_and_logs_its_holds(write_scenario: WriteScenario) -> None:
    text = POINT_MASS.replace("duration: 10 s", "duration: 60 s").replace(
        "  speed: 50 m/s\n", "  speed: 50 m/s\n  trim: level\n"
    ) + ("controls:\n  hold: {pitch: {calibrated_airspeed: 46 m/s}}\n  script:\n    - {at: 0 s, throttle: 1}\n")
    scenario = load_scenario(write_scenario(text))
    flight = simulate_scenario(scenario).trajectory
    late = flight.time_s > 40.0
    state = scenario.world.atmosphere.state(flight["altitude_m"][late])  # type: ignore[attr-defined]
    cas = calibrated_airspeed_mps(flight["airspeed_mps"][late], state.pressure_pa, state.speed_of_sound_mps)
    assert np.abs(cas - 46.0).max() < 0.05
    assert flight["velocity_up_mps"][late].min() > 1.0
    texts = [event.text for event in flight.events if event.kind == "control"]
    assert texts == ["throttle set to 1", "pitch holds calibrated airspeed 46 m/s"]


def test_the_paper_models_level_trim_is_its_closed_form(write_scenario: WriteScenario) -> None:
    # L = 1/2 rho V^2 S C_L = 0.5 * 1.225 * 45^2 * 16 * 0.4 = 7938 N < W = 9806.65 N: cos(alpha) = L / W.
    scenario = load_scenario(write_scenario(PAPER.replace("speed: 50 m/s", "speed: 45 m/s\n  trim: level")))
    lift = 0.5 * 1.225 * 45.0**2 * 16.0 * 0.4
    assert math.cos(scenario.initial.pitch_rad) == pytest.approx(lift / (1000.0 * 9.80665), rel=1e-12)
    assert scenario.initial_thrust_n == pytest.approx(
        0.5 * 1.225 * 45.0**2 * 16.0 * 0.04 + lift * math.tan(scenario.initial.pitch_rad)
    )
    flight = simulate_scenario(scenario).trajectory
    assert np.abs(flight["altitude_m"] - 1000.0).max() < 1e-6  # the forces balance: it stays level


BAD: list[tuple[str, str, str]] = [
    (
        "hold without an axis",
        PAPER + "controls:\n  hold: {}\n",
        "14: controls.hold: give at least one of pitch, bank, thrust",
    ),
    (
        "pitch holds two things",
        PAPER + "controls:\n  hold: {pitch: {true_airspeed: 50 m/s, altitude: 100 m}}\n",
        "14: controls.hold.pitch: give exactly one of true_airspeed, calibrated_airspeed, mach, altitude, "
        "vertical_speed (got true_airspeed, altitude)",
    ),
    (
        "calibrated airspeed without the standard atmosphere",
        PAPER + "controls:\n  hold: {pitch: {calibrated_airspeed: 90 kt}}\n",
        "14: controls.hold.pitch.calibrated_airspeed: needs world.atmosphere: isa (the standard atmosphere's pressure "
        "and temperature)",
    ),
    (
        "a heading in the paper model",
        PAPER + "controls:\n  hold: {bank: {heading: 90 deg}}\n",
        "14: controls.hold.bank.heading: the paper's model cannot hold a heading: it has no yaw "
        "(use model: point-mass)",
    ),
    (
        "a bank beyond the limit",
        PAPER + "controls:\n  limits: {bank: 30 deg}\n  hold: {bank: 45 deg}\n",
        "15: controls.hold.bank: is beyond controls.limits.bank (30 deg)",
    ),
    (
        "a Mach number beyond the pitot relation",
        POINT_MASS + "controls:\n  hold: {thrust: {mach: 1.2}}\n",
        "23: controls.hold.thrust.mach: must be at most 0.99, got 1.2",
    ),
    (
        "a script command on a held axis",
        PAPER + "controls:\n  hold: {pitch: {altitude: 1000 m}}\n  script:\n    - {at: 1 s, pitch_rate: 1 deg/s}\n",
        "16: controls.script[0].pitch_rate: the pitch is held from t = 0 s (controls.hold): a hold keeps its axis "
        "to the end of the run (change its target with another hold)",
    ),
    (
        "a key on a held bank",
        PAPER + "controls:\n  keyboard: {roll_rate: 10 deg/s}\n  script:\n    - {at: 1 s, hold: {bank: 10 deg}}\n"
        "    - {at: 2 s, press: D}\n",
        "17: controls.script[1].press: the bank is held from t = 1 s (controls.script[0]): a hold keeps its axis "
        "to the end of the run (change its target with another hold)",
    ),
    (
        "a throttle without an engine",
        PAPER + "controls:\n  script:\n    - {at: 1 s, throttle: 0.5}\n",
        "15: controls.script[0].throttle: needs an aircraft with an engine (aircraft.engine, e.g. a preset written by "
        "flightsim calibrate)",
    ),
    (
        "thrust and throttle both",
        POINT_MASS + "controls:\n  script:\n    - {at: 1 s, throttle: 0.5}\n    - {at: 2 s, thrust: 100 N}\n",
        "25: controls.script[1].thrust: this scenario sets the throttle (controls.script[0].throttle): it flies by "
        "thrust or by the engine's throttle, not both",
    ),
    (
        "initial thrust and throttle",
        POINT_MASS.replace("  speed: 50 m/s\n", "  speed: 50 m/s\n  thrust: 10 N\n  throttle: 0.5\n"),
        "23: initial.throttle: give initial.thrust or initial.throttle, not both",
    ),
    (
        "a throttle out of range",
        POINT_MASS + "controls:\n  script:\n    - {at: 1 s, throttle: {to: 1.5, over: 2 s}}\n",
        "24: controls.script[0].throttle.to: must be at most 1, got 1.5",
    ),
    (
        "trim and pitch",
        PAPER.replace("  speed: 50 m/s\n", "  speed: 45 m/s\n  pitch: 2 deg\n  trim: level\n"),
        "13: initial.pitch: is set by initial.trim: give one or the other",
    ),
    (
        "a trim that does not exist: the paper's lift exceeds the weight",
        PAPER.replace("speed: 50 m/s", "speed: 60 m/s\n  trim: level"),
        "13: initial.trim: no trim: the paper's model cannot fly level at 60 m/s and bank 0 deg: its fixed-C_L "
        "lift's vertical part, 14112.0 N, exceeds the weight 9806.6 N",
    ),
    (
        "a trim below the stall",
        POINT_MASS.replace("speed: 50 m/s", "speed: 15 m/s\n  trim: level"),
        "22: initial.trim: no trim: no steady flight at 15 m/s, gamma 0 deg, bank 0 deg: the lift needed is outside "
        "the aircraft's C_L range (stall)",
    ),
    (
        "a trim below the stall, in knots: the SI figures are named as written",
        POINT_MASS.replace("speed: 50 m/s", "speed: 30 kt\n  trim: level"),
        "22: initial.trim: no trim: no steady flight at 15.4333 m/s, gamma 0 deg, bank 0 deg: the lift needed is "
        "outside the aircraft's C_L range (stall) (initial.speed '30 kt' is 15.4333 m/s)",
    ),
    (
        "a trim beyond the engine",
        POINT_MASS.replace("speed: 50 m/s", "speed: 50 m/s\n  trim: {flight_path: 30 deg}"),
        "22: initial.trim: no trim: not enough thrust: the trim at 50 m/s, 1000 m needs 5729.1 N, the engine gives at "
        "most 2514.6 N at full throttle",
    ),
    (
        "the paper model has no steady climb",
        PAPER.replace("speed: 50 m/s", "speed: 45 m/s\n  trim: {flight_path: 3 deg}"),
        "13: initial.trim: no trim: the paper's model has no steady climb: its forces do not depend on the vertical "
        "speed, so any vertical speed persists at the level trim's inputs; trim it level (and give "
        "initial.vertical_speed)",
    ),
    (
        "trim is not level or a mapping",
        PAPER.replace("speed: 50 m/s", "speed: 45 m/s\n  trim: steady"),
        "13: initial.trim: must be 'level' or a mapping of flight_path, throttle, bank, got 'steady'",
    ),
]


@pytest.mark.parametrize(("case", "text", "message"), BAD, ids=[case for case, _, _ in BAD])
def test_bad_hold_throttle_or_trim_message(case: str, text: str, message: str, write_scenario: WriteScenario) -> None:
    path = write_scenario(text)
    with pytest.raises(InputFileError) as caught:
        load_scenario(path)
    lines = str(caught.value).splitlines()
    assert f"{path}:{message}" in lines, f"{case}: got {lines}"


def test_a_heading_refused_to_the_paper_model_of_model_option_advises_the_option(
    write_scenario: WriteScenario, tmp_path: Path
) -> None:
    path = write_scenario(POINT_MASS + "controls:\n  hold: {bank: {heading: 90 deg}}\n")
    out = tmp_path / "out"
    for command in (["run", path, "-o", out], ["check", path]):  # the commands with --model
        result = invoke(*command, "--model", "paper")
        assert result.exit_code == 2, describe(result)
        assert result.stderr == (
            f"{path}:23: controls.hold.bank.heading: the paper's model cannot hold a heading: it has no yaw "
            "(use --model point-mass)\n"
        )
    assert not out.exists()
