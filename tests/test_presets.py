"""The shipped aircraft presets (scenarios/aircraft/): they load, the c172p's is what the command computes, and
the shipped scenarios start trimmed for it.

Every preset is written by ``flightsim calibrate AIRCRAFT -o scenarios/aircraft/NAME.yaml``. The c172p's is
recomputed here and compared value by value (a regenerated preset after a change of the calibration, the
thrust table or JSBSim is then a visible step, not a silent drift). The values are compared to 1e-9 and the
thrust to 0.02 N rather than as text, so that a platform whose floating point differs in the last bits
(JSBSim's, numpy's) does not fail it. The scenarios' initial speed, pitch and thrust (9 digits in the files)
are the paper model's L = W, T = D and the point-mass model's trim for the preset, so that regenerating the
preset cannot leave them off trim unnoticed.
"""

from __future__ import annotations

import math
import shlex
from pathlib import Path
from typing import Any

import pytest
import yaml

from flightsim_cli.core.point_mass_model import PointMassModel, trim
from flightsim_cli.scenario import load_aircraft_preset, load_scenario
from flightsim_cli.validation.calibration_report import preset_yaml
from flightsim_cli.validation.jsbsim_calibration import AircraftCalibration
from flightsim_cli.yaml_source import InputFileError
from tests.conftest import SCENARIOS, describe, invoke
from tests.test_envelope_calibration import header_command

PRESETS = sorted(p.stem for p in (SCENARIOS / "aircraft").glob("*.yaml"))


def same(committed: Any, computed: Any, path: str = "") -> None:
    """Assert two YAML documents are the same: numbers to 1e-9 relative (thrusts to 0.02 N), the rest equal."""
    if isinstance(computed, dict):
        assert set(committed) == set(computed), path
        for key in computed:
            same(committed[key], computed[key], f"{path}.{key}")
    elif isinstance(computed, list):
        assert len(committed) == len(computed), path
        for i, (a, b) in enumerate(zip(committed, computed, strict=True)):
            same(a, b, f"{path}[{i}]")
    elif isinstance(computed, float):
        tolerance = {"abs": 0.02} if path.startswith(".engine.thrust") else {"rel": 1e-9, "abs": 1e-12}
        assert committed == pytest.approx(computed, **tolerance), path
    elif isinstance(computed, str) and computed.split()[0].replace(".", "").lstrip("-").isdigit():
        number, unit = computed.split(maxsplit=1)  # "852.75 kg"
        assert committed.split(maxsplit=1)[1] == unit, path
        assert float(committed.split()[0]) == pytest.approx(float(number), rel=1e-9), path
    else:
        assert committed == computed, path


@pytest.mark.parametrize("preset", PRESETS)
def test_every_shipped_preset_loads_with_its_engine(preset: str, tmp_path: Path) -> None:
    scenario = tmp_path / "s.yaml"
    scenario.write_text(
        f'duration: 1 s\nmodel: point-mass\naircraft: "{preset}"\ninitial: {{altitude: 1000 m, speed: 60 m/s}}\n',
        encoding="utf-8",
    )
    aircraft = load_scenario(scenario).aircraft
    document = yaml.safe_load((SCENARIOS / "aircraft" / f"{preset}.yaml").read_text(encoding="utf-8"))
    assert document["jsbsim"] == preset  # calibrated from the JSBSim aircraft of its name
    assert aircraft.polar is not None
    assert aircraft.engine is not None
    assert (aircraft.engine.throttle[0], aircraft.engine.throttle[-1]) == (0.0, 1.0)
    assert aircraft.frontal_area_m2 == aircraft.wing_area_m2  # C_D referred to S


def test_a_field_null_in_an_override_is_the_presets(tmp_path: Path) -> None:
    # null is "not given" (README: Editor schema, which accepts it): it read 'aircraft.mass: is required', and
    # 'engine: null' dropped the preset's engine ('initial.throttle: needs an aircraft with an engine')
    scenario = tmp_path / "s.yaml"
    scenario.write_text(
        "duration: 1 s\nmodel: point-mass\naircraft: {preset: c172p, mass: null, engine: null, jsbsim: null, "
        "lift_slope: null}\ninitial: {altitude: 1000 m, speed: 50 m/s, throttle: 0.5}\n",
        encoding="utf-8",
    )
    loaded = load_scenario(scenario)
    assert (loaded.aircraft, loaded.jsbsim_aircraft) == load_aircraft_preset(SCENARIOS / "aircraft" / "c172p.yaml")


@pytest.mark.parametrize("preset", PRESETS)
def test_every_shipped_preset_loads_by_its_path(preset: str) -> None:
    """``flightsim validate`` reads a preset by its path (load_aircraft_preset), not by a name looked up."""
    aircraft, jsbsim = load_aircraft_preset(SCENARIOS / "aircraft" / f"{preset}.yaml")
    assert jsbsim == preset
    assert aircraft.polar is not None
    assert aircraft.engine is not None


def test_the_committed_c172p_preset_is_what_the_command_computes(c172p_calibration: AircraftCalibration) -> None:
    """scenarios/aircraft/c172p.yaml is ``flightsim calibrate c172p -o scenarios/aircraft/c172p.yaml``'s output."""
    committed = yaml.safe_load((SCENARIOS / "aircraft" / "c172p.yaml").read_text(encoding="utf-8"))
    same(committed, yaml.safe_load(preset_yaml(c172p_calibration, "Cessna 172P")))


def test_the_c172p_keeps_the_paper_models_coefficients() -> None:
    """The paper model's scenarios fly the c172p's 95 KTAS, 3000 ft, 1880 lb trim (jsbsim-notes.md)."""
    aircraft = load_scenario(SCENARIOS / "level.yaml").aircraft
    assert aircraft.lift_coefficient == pytest.approx(0.384, abs=5e-4)
    assert aircraft.drag_coefficient == pytest.approx(0.0414, abs=5e-5)
    assert aircraft.mass_kg == pytest.approx(1880 * 0.45359237, rel=3e-8)  # JSBSim's slug: 32.174049 lb
    assert aircraft.wing_area_m2 == pytest.approx(174 * 0.3048**2, rel=1e-12)


def _paper_level_trim(name: str) -> tuple[float, float]:
    """Speed (m/s) and thrust (N) where the paper model's L = W and T = D, in the scenario's constant density."""
    scenario = load_scenario(SCENARIOS / f"{name}.yaml")
    a, world = scenario.aircraft, scenario.world
    rho = float(world.atmosphere.density_kgpm3(0.0))
    g = float(world.gravity.gravity_mps2(world.ground_altitude_m))  # the scenarios fly a constant g
    speed = math.sqrt(2.0 * a.mass_kg * g / (rho * a.wing_area_m2 * a.lift_coefficient))
    return speed, 0.5 * rho * speed**2 * a.frontal_area_m2 * a.drag_coefficient


@pytest.mark.parametrize("name", ["climb", "turn", "keyboard", "level"])
def test_the_paper_scenarios_start_trimmed_for_the_shipped_c172p(name: str) -> None:
    scenario = load_scenario(SCENARIOS / f"{name}.yaml")
    speed, thrust = _paper_level_trim(name)
    assert scenario.initial.speed_mps == pytest.approx(speed, rel=1e-8)  # the files give 9 digits
    assert scenario.initial_thrust_n == pytest.approx(thrust, rel=1e-8)


@pytest.mark.parametrize("name", ["turn-point-mass", "gusty-point-mass"])
def test_the_point_mass_scenarios_start_trimmed_for_the_shipped_c172p(name: str) -> None:
    """Their pitch and thrust are point_mass_model.trim's for the preset at their speed and height."""
    scenario = load_scenario(SCENARIOS / f"{name}.yaml")
    level = trim(
        PointMassModel(scenario.aircraft, scenario.world), scenario.initial.speed_mps, scenario.initial.height_m
    )
    assert scenario.initial.pitch_rad == pytest.approx(level.pitch_rad, rel=1e-8)
    assert scenario.initial_thrust_n == pytest.approx(level.thrust_n, rel=1e-8)


def test_the_point_mass_turn_takes_up_the_turns_trim() -> None:
    """turn-point-mass.yaml: at 5 s, pitch and thrust go to the 30-degree turn's trim in 3 s."""
    scenario = load_scenario(SCENARIOS / "turn-point-mass.yaml")
    model = PointMassModel(scenario.aircraft, scenario.world)
    turn = trim(model, scenario.initial.speed_mps, scenario.initial.height_m, 0.0, math.radians(30.0))
    at_five = {type(c).__name__: c for c in scenario.commands if c.time_s == 5.0}
    pitch = scenario.initial.pitch_rad + 3.0 * at_five["SetPitchRate"].rate_radps  # type: ignore[attr-defined]
    assert pitch == pytest.approx(turn.pitch_rad, rel=1e-8)
    assert at_five["RampThrust"].target_n == pytest.approx(turn.thrust_n, rel=1e-8)  # type: ignore[attr-defined]


# --- an aircraft read once for the scenarios that write it the same way (a sweep's runs) ---

PRESET = "name: little\nmass: {mass}\nwing_area: 16 m^2\nlift_coefficient: 0.4\ndrag_coefficient: 0.04\n" + (
    "frontal_area: 16 m^2\n"
)
SCENARIO = "name: s\nduration: 1 s\ndt: 0.01 s\naircraft: little\ninitial: {altitude: 1000 m, speed: 50 m/s}\n"


def test_an_aircraft_written_the_same_way_is_read_once(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from flightsim_cli import scenario as scenario_module

    (tmp_path / "aircraft").mkdir()
    (tmp_path / "aircraft" / "little.yaml").write_text(PRESET.format(mass="901 kg"), encoding="utf-8")
    (tmp_path / "s.yaml").write_text(SCENARIO, encoding="utf-8")
    reads = []
    read = scenario_module._read_aircraft
    monkeypatch.setattr(scenario_module, "_read_aircraft", lambda *args: reads.append(args) or read(*args))
    monkeypatch.setattr(scenario_module, "_AIRCRAFT_READS", {})
    masses = [load_scenario(tmp_path / "s.yaml").aircraft.mass_kg for _ in range(3)]
    assert masses == [901.0] * 3
    assert len(reads) == 1
    (tmp_path / "aircraft" / "little.yaml").write_text(PRESET.format(mass="9020 kg"), encoding="utf-8")  # edited
    assert load_scenario(tmp_path / "s.yaml").aircraft.mass_kg == 9020.0
    assert len(reads) == 2
    overridden = SCENARIO.replace("aircraft: little", "aircraft: {preset: little, mass: 800 kg}")
    (tmp_path / "s.yaml").write_text(overridden, encoding="utf-8")
    assert load_scenario(tmp_path / "s.yaml").aircraft.mass_kg == 800.0  # another section: read, not the kept one
    assert len(reads) == 3


def test_an_aircraft_read_with_a_problem_is_not_kept(tmp_path: Path) -> None:
    (tmp_path / "aircraft").mkdir()
    (tmp_path / "aircraft" / "little.yaml").write_text(PRESET.format(mass="-1 kg"), encoding="utf-8")
    (tmp_path / "s.yaml").write_text(SCENARIO, encoding="utf-8")
    for _ in range(2):  # the same message each time, naming the preset's line
        with pytest.raises(InputFileError, match=r"little\.yaml:2: mass: must be greater than 0 kg"):
            load_scenario(tmp_path / "s.yaml")


def test_an_aircraft_read_in_a_document_with_another_problem_is_not_kept(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from flightsim_cli import scenario as scenario_module

    monkeypatch.setattr(scenario_module, "_AIRCRAFT_READS", {})
    good = "name: s\nduration: 1 s\ndt: 0.01 s\naircraft: c172p\ninitial: {altitude: 1000 m, speed: 50 m/s}\n"
    (tmp_path / "bad.yaml").write_text(good.replace("duration: 1 s", "duration: -1 s"), encoding="utf-8")
    (tmp_path / "good.yaml").write_text(good, encoding="utf-8")
    with pytest.raises(InputFileError, match="duration"):  # its engine table is not built: the file has a problem
        load_scenario(tmp_path / "bad.yaml")
    assert load_scenario(tmp_path / "good.yaml").aircraft.engine is not None  # read again, with its engine


@pytest.mark.parametrize("preset", ["J3Cub", "A4", "T37", "t6texan2"])  # the quickest to calibrate
def test_a_shipped_preset_is_what_its_header_command_calibrates(preset: str, tmp_path: Path) -> None:
    """The header's command gives back the preset and itself (it omitted the thrust table's altitudes, and the
    default altitudes had changed since: ten of the twelve presets got other tables).

    Its values as the c172p's test compares them (:func:`same`): the fits' sums round differently in the last
    bit on another Python (3.12's ``sum`` of floats is compensated), so the bytes are the same only on 3.11.
    """
    committed = (SCENARIOS / "aircraft" / f"{preset}.yaml").read_text(encoding="utf-8")
    command = shlex.split(header_command(committed))
    assert command[:2] == ["flightsim", "calibrate"]
    assert "--table-altitude" in command
    assert "--table-speed-step" in command
    result = invoke(*command[1:], "-o", tmp_path / "again.yaml")
    assert result.exit_code == 0, describe(result)
    again = (tmp_path / "again.yaml").read_text(encoding="utf-8")
    assert shlex.split(header_command(again)) == command
    same(yaml.safe_load(committed), yaml.safe_load(again))
    assert again.count("\n") == committed.count("\n")
