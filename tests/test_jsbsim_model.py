"""model: jsbsim (issue 13): a scenario flown by JSBSim, logged as our models' runs are.

Short flights (20-60 s of flight at dt 0.01 s, a fraction of a second each). Bands are physical: a trimmed
level flight holds altitude within 0.3 m and true airspeed within 0.02 m/s for 20 s (measured: 0.003 m and
0.0001 m/s); a thrust step's steady climb is JSBSim's own energy balance (T - D) V / W within 2%, and within 10%
of the point-mass model's closed form from the c172p preset's polar (they differ by JSBSim's drag, 888 N
against the polar's 911 N, and by the thrust the engine table gives).
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable
from pathlib import Path

import matplotlib.image
import numpy as np
import pytest

from flightsim_cli.core.atmosphere import calibrated_airspeed_mps, state_scalar
from flightsim_cli.core.conversions import KT_TO_MPS
from flightsim_cli.core.holds import HoldGains
from flightsim_cli.core.trajectory import Trajectory
from flightsim_cli.mcap_log import read_log
from flightsim_cli.scenario import load_aircraft_preset, load_scenario
from flightsim_cli.validation.jsbsim_flight import jsbsim_version
from tests.conftest import describe, foxglove_check, invoke

REPO = Path(__file__).resolve().parents[1]
CLIMB = REPO / "scenarios" / "jsbsim-climb.yaml"

LEVEL = """\
    name: level
    duration: 20 s
    dt: 0.01 s
    model: jsbsim
    world: {atmosphere: isa, origin: {latitude_deg: 64.13, longitude_deg: -21.94}}
    aircraft: c172p
    initial: {altitude: 3000 ft, speed: 95 kt, heading: 30 deg, trim: level}
    outputs: {log_rate: 20 Hz, plot: false}
"""


def fly(scenario: Path, out: Path, *options: str) -> Path:
    """``flightsim run`` the scenario into ``out``; the log's path."""
    result = invoke("run", scenario, "-o", out, "--no-plot", *options)
    assert result.exit_code == 0, describe(result)
    return out / f"{scenario.stem}.mcap"  # the scenarios here are named as their files


def test_a_level_trimmed_flight_holds_altitude_and_speed(
    tmp_path: Path, write_scenario: Callable[[str, str], Path]
) -> None:
    log = fly(write_scenario(LEVEL, "level"), tmp_path)
    trajectory = read_log(log).trajectory
    assert trajectory.time_s[-1] == pytest.approx(20.0)
    assert np.max(np.abs(trajectory["altitude_m"] - 3000 * 0.3048)) < 0.3
    assert np.max(np.abs(trajectory["airspeed_mps"] - 95 * KT_TO_MPS)) < 0.02
    assert np.max(np.abs(np.degrees(trajectory["heading_rad"]) - 30.0)) < 0.5
    assert np.max(np.abs(trajectory["bank_rad"])) < math.radians(0.5)


def test_a_thrust_step_climbs_as_jsbsims_energy_balance_and_the_point_mass_model_say(tmp_path: Path) -> None:
    trajectory = read_log(fly(CLIMB, tmp_path)).trajectory
    steady = trajectory.time_s >= 30.0  # the step is at 5-7 s; pitch has caught the airspeed by 30 s
    climb = float(np.mean(trajectory["velocity_up_mps"][steady]))
    thrust, drag, weight, speed = (
        float(np.mean(trajectory[c][steady])) for c in ("thrust_n", "drag_n", "weight_n", "airspeed_mps")
    )
    assert thrust == pytest.approx(1500.0, rel=0.02)  # 1500 N through the engine table into JSBSim's throttle
    assert climb > 2.0
    assert climb == pytest.approx((thrust - drag) * speed / weight, rel=0.02)
    aircraft, _ = load_aircraft_preset(REPO / "scenarios" / "aircraft" / "c172p.yaml")
    assert aircraft.polar is not None
    density = float(np.mean(trajectory["density_kgpm3"][steady]))
    q_s = 0.5 * density * speed**2 * aircraft.wing_area_m2
    mass_weight = aircraft.mass_kg * 9.80665
    lift_coefficient = mass_weight / q_s
    point_mass_drag = q_s * aircraft.polar.drag_coefficient(lift_coefficient)
    assert climb == pytest.approx((1500.0 - point_mass_drag) * speed / mass_weight, rel=0.10)


def test_same_input_same_log_bytes_and_the_log_reads_back(tmp_path: Path) -> None:
    first, second = fly(CLIMB, tmp_path / "a"), fly(CLIMB, tmp_path / "b")
    assert first.read_bytes() == second.read_bytes()
    flight = read_log(first)
    meta = flight.metadata["flightsim"]
    assert meta["model"] == "jsbsim"
    assert meta["jsbsim_aircraft"] == "c172p"
    assert meta["jsbsim_version"] == jsbsim_version()
    assert flight.attachments["jsbsim-climb.yaml"] == CLIMB.read_bytes()
    kinds = [e.kind for e in flight.trajectory.events]
    assert (kinds[0], kinds[-1], "control" in kinds) == ("start", "end", True)
    foxglove_check(first)


def test_plot_export_and_compare_read_a_jsbsim_log_as_they_read_ours(tmp_path: Path) -> None:
    """The commands of a log, unchanged, on JSBSim's: the figure, the CSV read back, compare's names of the models."""
    log = fly(CLIMB, tmp_path / "jsbsim")
    flight = read_log(log, logged=True)
    assert flight.logged is not None
    figure = tmp_path / "climb.png"
    result = invoke("plot", log, "-o", figure)
    assert result.exit_code == 0, describe(result)
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert matplotlib.image.imread(figure).shape[:2] == (1200, 1440)  # the report figure's page at its dpi
    table = tmp_path / "climb.csv"
    result = invoke("export", log, "--to", "csv", "-o", table)
    assert result.exit_code == 0, describe(result)
    with table.open(newline="") as stream:
        rows = list(csv.DictReader(stream))
    assert len(rows) == len(flight.trajectory.time_s)
    for name in ("time_s", "altitude_m", "thrust_n", "pitch_deg"):
        assert [float(row[name]) for row in rows] == flight.logged[name].tolist()
    paper = fly(CLIMB, tmp_path / "paper", "--model", "paper")
    overlay = tmp_path / "paper-vs-jsbsim.svg"
    result = invoke("compare", paper, log, "--plot", overlay)
    assert result.exit_code == 1, describe(result)  # the models differ, beyond a regression's tolerances
    text = overlay.read_text()
    assert ">baseline: paper<" in text
    assert ">candidate: jsbsim<" in text


def test_the_same_file_is_flown_by_the_other_models_with_model(tmp_path: Path) -> None:
    log = fly(CLIMB, tmp_path, "--model", "paper")
    meta = read_log(log).metadata["flightsim"]
    assert (meta["model"], "jsbsim_version" in meta) == ("paper", False)


def test_a_roll_rate_beyond_the_aircraft_is_a_warning_in_the_log_and_the_summary(
    tmp_path: Path, write_scenario: Callable[[str, str], Path]
) -> None:
    text = LEVEL.replace("duration: 20 s", "duration: 6 s") + (
        "    controls:\n"
        "      limits: {bank: 80 deg}\n"
        "      script:\n"
        "        - {at: 1 s, roll_rate: 90 deg/s}\n"
        "        - {at: 1.5 s, roll_rate: 0 deg/s}\n"
    )
    scenario = write_scenario(text, "level")
    result = invoke("run", scenario, "-o", tmp_path, "--no-plot")
    assert result.exit_code == 0, describe(result)
    warnings = [e for e in read_log(tmp_path / "level.mcap").trajectory.events if e.kind == "warning"]
    assert warnings, "a 45 deg bank commanded in 0.5 s is beyond the c172p's roll rate"
    assert "bank 45.0 deg not reached" in warnings[0].text
    assert f"warning at {warnings[0].time_s:.2f} s: bank 45.0 deg not reached" in result.stdout


def held(script: str, duration_s: float) -> str:
    """LEVEL flying ``script`` (YAML list items, one per line) for ``duration_s``."""
    items = "".join(f"        - {item}\n" for item in script.splitlines())
    return LEVEL.replace("duration: 20 s", f"duration: {duration_s} s") + f"    controls:\n      script:\n{items}"


def calibrated_airspeeds(trajectory: Trajectory) -> np.ndarray:
    """The calibrated airspeed (m/s) of every sample: the true airspeed at the 1976 standard's pressure there."""
    return np.array(
        [
            calibrated_airspeed_mps(v, state_scalar(h)[1], state_scalar(h)[3])
            for v, h in zip(trajectory["airspeed_mps"], trajectory["altitude_m"], strict=True)
        ]
    )


def test_a_distant_altitude_is_climbed_to_at_the_holds_largest_climb_rate_and_held(
    tmp_path: Path, write_scenario: Callable[[str, str], Path]
) -> None:
    """Our holds' cascade: hdot_cmd = clip(0.1/s (h_t - h), +-5 m/s); 1000 ft (305 m) takes 61 s at 5 m/s."""
    gains = HoldGains()
    script = "{at: 2 s, hold: {pitch: {altitude: 4000 ft}, thrust: {true_airspeed: 85 kt}}}"
    scenario = write_scenario(held(script, 130.0), "level")
    trajectory = read_log(fly(scenario, tmp_path)).trajectory
    point_mass = read_log(fly(scenario, tmp_path / "point-mass", "--model", "point-mass")).trajectory
    time, altitude = trajectory.time_s, trajectory["altitude_m"]
    target = 4000 * 0.3048
    climbing = (time > 25.0) & (altitude < target - 2 * gains.max_vertical_speed_mps / gains.altitude_vertical_speed_p)
    assert np.count_nonzero(climbing) > 20 * 20  # at least 20 s of the climb at its largest rate, at 20 Hz
    climb = trajectory["velocity_up_mps"][climbing]
    assert np.mean(climb) == pytest.approx(gains.max_vertical_speed_mps, abs=0.1)
    assert np.max(np.abs(climb - gains.max_vertical_speed_mps)) < 0.5
    # The capture overshoots by the law's own few metres (the point-mass model flying it: 5.0 m; JSBSim: 4.8 m)
    assert np.max(altitude) < target + 0.02 * (target - 3000 * 0.3048)
    assert np.max(altitude) == pytest.approx(np.max(point_mass["altitude_m"]), abs=1.0)
    assert np.max(np.abs(altitude[time >= 110.0] - target)) < 1.0
    assert np.max(np.abs(trajectory["airspeed_mps"][time >= 60.0] - 85 * KT_TO_MPS)) < 0.5
    assert [e.text for e in trajectory.events if e.kind == "warning"] == []


def test_a_climb_rate_is_held_while_the_throttle_holds_the_calibrated_airspeed(
    tmp_path: Path, write_scenario: Callable[[str, str], Path]
) -> None:
    """Pitch on 500 ft/min (2.54 m/s), the throttle on 80 KCAS: JSBSim's calibrated airspeed, not its true one."""
    script = "{at: 2 s, hold: {pitch: {vertical_speed: 500 ft/min}, thrust: {calibrated_airspeed: 80 kt}}}"
    trajectory = read_log(fly(write_scenario(held(script, 70.0), "level"), tmp_path)).trajectory
    steady = trajectory.time_s >= 45.0  # the throttle has slowed the aircraft from 95 KTAS to 80 KCAS by then
    climb = trajectory["velocity_up_mps"][steady]
    assert np.max(np.abs(climb - 500 * 0.3048 / 60)) < 0.1
    assert np.max(np.abs(calibrated_airspeeds(trajectory)[steady] - 80 * KT_TO_MPS)) < 0.3
    assert np.min(trajectory["airspeed_mps"][steady]) > 80 * KT_TO_MPS + 1.0  # the true airspeed is above it at 3000 ft


def test_the_shipped_held_climb_turn_is_flown_by_jsbsim_to_its_targets(tmp_path: Path) -> None:
    """scenarios/held-climb-turn.yaml: a 76-KCAS climb, then 2000 ft, 090 and 95 KCAS held, by JSBSim's autopilot."""
    log = fly(REPO / "scenarios" / "held-climb-turn.yaml", tmp_path, "--model", "jsbsim")
    trajectory = read_log(log).trajectory
    time, altitude = trajectory.time_s, trajectory["altitude_m"]
    climb = (time > 30.0) & (time < 90.0)
    calibrated = calibrated_airspeeds(trajectory)
    assert np.max(np.abs(calibrated[climb] - 76 * KT_TO_MPS)) < 0.3  # pitch on the calibrated airspeed
    end = time >= 200.0
    assert np.max(np.abs(altitude[end] - 2000 * 0.3048)) < 1.0
    assert np.max(np.abs(np.degrees(trajectory["heading_rad"][end]) - 90.0)) < 0.5
    assert np.max(np.abs(calibrated[end] - 95 * KT_TO_MPS)) < 0.3  # the throttle on the calibrated airspeed
    assert [e.text for e in trajectory.events if e.kind == "warning"] == []


def test_a_climb_rate_beyond_the_aircraft_is_a_warning_in_the_log_and_the_summary(
    tmp_path: Path, write_scenario: Callable[[str, str], Path]
) -> None:
    """2500 ft/min is about three times what the c172p climbs at full throttle."""
    script = "{at: 1 s, hold: {pitch: {vertical_speed: 2500 ft/min}, thrust: {calibrated_airspeed: 80 kt}}}"
    result = invoke("run", write_scenario(held(script, 30.0), "level"), "-o", tmp_path, "--no-plot")
    assert result.exit_code == 0, describe(result)
    warnings = [e for e in read_log(tmp_path / "level.mcap").trajectory.events if e.kind == "warning"]
    assert len(warnings) == 1
    assert warnings[0].time_s == pytest.approx(21.0)  # missed by more than 1 m/s from the start, for 20 s
    assert "climb rate 12.7 m/s not held" in warnings[0].text
    assert "warning at 21.00 s: climb rate 12.7 m/s not held" in result.stdout


def test_a_steady_wind_carries_the_jsbsim_flight_by_w_t_through_the_same_air(
    tmp_path: Path, write_scenario: Callable[[str, str], Path]
) -> None:
    """Trimmed in still air, moved into a 10.4 m/s wind at t = 0: the flight through the air is the calm one.

    The wind carries it by w t to within 0.5% of w t. The rest is the Earth's rotation, which JSBSim has and our
    models do not: the wind's ground velocity adds a Coriolis acceleration 2 Omega sin(latitude) |w| = 1.4e-3
    m/s^2 at 64 deg (measured: 0.13% of w t after 3 s, 0.24% after 60 s, 1.5 m).
    """
    calm = LEVEL.replace("duration: 20 s", "duration: 60 s")
    windy = calm.replace("longitude_deg: -21.94}", "longitude_deg: -21.94}, wind: {east: 10 m/s, north: -3 m/s}")
    still = read_log(fly(write_scenario(calm, "level"), tmp_path / "calm")).trajectory
    carried = read_log(fly(write_scenario(windy, "level"), tmp_path / "wind")).trajectory
    time = still.time_s
    assert np.array_equal(time, carried.time_s)
    east = carried["east_m"] - still["east_m"]
    north = carried["north_m"] - still["north_m"]
    assert np.all(np.hypot(east - 10.0 * time, north + 3.0 * time) <= 0.005 * math.hypot(10.0, 3.0) * time + 1e-6)
    assert np.max(np.abs(carried["airspeed_mps"] - still["airspeed_mps"])) < 0.05
    assert np.max(np.abs(carried["altitude_m"] - still["altitude_m"])) < 0.5
    assert (carried["wind_east_mps"][0], carried["wind_north_mps"][0]) == pytest.approx((10.0, -3.0), abs=1e-12)


def test_turbulence_is_the_same_dryden_series_as_our_models_fly(
    tmp_path: Path, write_scenario: Callable[[str, str], Path]
) -> None:
    """JSBSim holds the wind of each step's start over the step: its log's wind at t is our series at t - dt."""
    text = LEVEL.replace("duration: 20 s", "duration: 10 s").replace("log_rate: 20 Hz", "log_rate: 100 Hz")
    text = text.replace(
        "longitude_deg: -21.94}", "longitude_deg: -21.94}, wind: {turbulence: {severity: light, seed: 3}}"
    )
    scenario = write_scenario(text, "level")
    jsbsim_run = read_log(fly(scenario, tmp_path / "jsbsim")).trajectory
    ours = read_log(fly(scenario, tmp_path / "point-mass", "--model", "point-mass")).trajectory
    series = load_scenario(scenario).world.wind.with_gusts()
    time = jsbsim_run.time_s
    held = series.velocity_mps(np.maximum(time - 0.01, 0.0), jsbsim_run["altitude_m"])  # no shear: time alone
    logged = np.array([jsbsim_run[f"wind_{axis}_mps"] for axis in ("east", "north", "up")])
    assert np.max(np.abs(logged - held)) < 1e-9
    assert np.max(np.abs(logged)) > 0.3  # there is turbulence to see
    same = np.array([ours[f"wind_{axis}_mps"] for axis in ("east", "north", "up")])
    assert np.max(np.abs(same - series.velocity_mps(ours.time_s, ours["altitude_m"]))) < 1e-9


def test_over_high_ground_jsbsim_flies_the_air_above_it_and_its_altitudes_are_heights(
    tmp_path: Path, write_scenario: Callable[[str, str], Path]
) -> None:
    """Ground at 2000 ft, 200 ft above it, pitched down: the air of 2200 ft, ground contact at the ground's height."""
    text = held("{at: 1 s, pitch_rate: -2 deg/s}\n{at: 4 s, pitch_rate: 0 deg/s}", 60.0)
    text = text.replace("longitude_deg: -21.94}", "longitude_deg: -21.94, altitude: 2000 ft}")
    text = text.replace("altitude: 3000 ft", "altitude: 200 ft")
    result = invoke("run", write_scenario(text, "level"), "-o", tmp_path, "--no-plot")
    assert result.exit_code == 0, describe(result)
    flight = read_log(tmp_path / "level.mcap")
    trajectory = flight.trajectory
    assert trajectory["altitude_m"][0] == pytest.approx(200 * 0.3048, abs=1e-6)
    assert trajectory["density_kgpm3"][0] == pytest.approx(state_scalar(2200 * 0.3048)[2], rel=1e-4)  # JSBSim's 1976
    assert flight.metadata["flightsim"]["termination"] == "ground_contact"
    assert trajectory.time_s[-1] < 40.0
    # the step a wheel touched the ground at 2000 ft: the centre of gravity is then about its height above the wheels
    assert 0.3 < trajectory["altitude_m"][-1] < 3.0


def test_an_aircraft_named_by_jsbsim_alone_flies_at_jsbsims_weight_as_loaded(
    tmp_path: Path, write_scenario: Callable[[str, str], Path]
) -> None:
    """``aircraft: {jsbsim: c172p}``: no mass, no wing area; JSBSim's c172p as loaded is 1880 lb (jsbsim-notes)."""
    text = LEVEL.replace("    aircraft: c172p", "    aircraft: {jsbsim: c172p}").replace(", trim: level", "")
    trajectory = read_log(fly(write_scenario(text, "level"), tmp_path)).trajectory
    assert trajectory["weight_n"][0] == pytest.approx(1880 * 0.45359237 * 9.80665, rel=0.005)  # JSBSim's g: -0.3%
    assert np.max(np.abs(trajectory["altitude_m"] - 3000 * 0.3048)) < 0.3  # JSBSim trims it straight and level
    result = invoke("run", write_scenario(text, "level"), "--model", "paper", "-o", tmp_path / "paper")
    assert result.exit_code == 2, describe(result)
    assert "aircraft.mass: is required" in result.stderr  # our models need what JSBSim knows by itself


def test_jsbsim_alone_trims_an_aircraft_without_a_polar_at_the_requested_bank(
    tmp_path: Path, write_scenario: Callable[[str, str], Path]
) -> None:
    """``trim: {bank: 30 deg}`` of ``{jsbsim: c172p}``: JSBSim's steady turn, g tan(phi) / V within JSBSim's 1.3%.

    jsbsim-notes: 6.27 deg/s against 6.35 at 95 KCAS and 3000 ft (JSBSim's effective g and its rudder's side force).
    """
    text = LEVEL.replace("    aircraft: c172p", "    aircraft: {jsbsim: c172p}")
    text = text.replace("trim: level", "trim: {bank: 30 deg}") + (
        "    controls:\n      hold: {bank: 30 deg, pitch: {altitude: 3000 ft}, thrust: {true_airspeed: 95 kt}}\n"
    )
    trajectory = read_log(fly(write_scenario(text, "level"), tmp_path)).trajectory
    assert math.degrees(trajectory["bank_rad"][0]) == pytest.approx(30.0, abs=0.05)
    heading = np.unwrap(trajectory["heading_rad"])
    rate = (heading[-1] - heading[0]) / (trajectory.time_s[-1] - trajectory.time_s[0])
    speed = float(np.mean(trajectory["airspeed_mps"]))
    assert rate == pytest.approx(9.80665 * math.tan(math.radians(30)) / speed, rel=0.02)
    assert np.max(np.abs(trajectory["altitude_m"] - 3000 * 0.3048)) < 1.0
    climb = text.replace("trim: {bank: 30 deg}", "trim: {throttle: 1}")
    result = invoke("run", write_scenario(climb, "level"), "-o", tmp_path / "climb")
    assert result.exit_code == 2, describe(result)
    assert ":7: initial.trim.throttle: model jsbsim trims at a throttle through the aircraft's polar" in result.stderr
    assert not (tmp_path / "climb").exists()


def test_a_start_jsbsims_trim_replaces_is_a_warning_naming_both(
    tmp_path: Path, write_scenario: Callable[[str, str], Path]
) -> None:
    """No initial.trim, pitch 5 deg and 2000 N given: JSBSim starts trimmed, and says what it started from."""
    text = LEVEL.replace(", trim: level", ", pitch: 5 deg, thrust: 2000 N").replace("duration: 20 s", "duration: 2 s")
    result = invoke("run", write_scenario(text, "level"), "-o", tmp_path, "--no-plot")
    assert result.exit_code == 0, describe(result)
    trajectory = read_log(tmp_path / "level.mcap").trajectory
    warnings = [e for e in trajectory.events if e.kind == "warning"]
    assert [e.time_s for e in warnings] == [0.0]
    pitch, thrust = math.degrees(trajectory["pitch_rad"][0]), trajectory["thrust_n"][0]
    said = f"initial pitch 5.00 deg, thrust 2000 N not flown: JSBSim starts from its trim, pitch {pitch:.2f} deg"
    assert warnings[0].text == f"{said}, thrust {thrust:.0f} N"
    assert f"warning at 0.00 s: {said}" in result.stdout
    # the shipped scenarios' starts are our models' trims, within 0.5 deg and 5% of JSBSim's: nothing to say
    shipped = read_log(fly(REPO / "scenarios" / "turn-point-mass.yaml", tmp_path / "turn", "--model", "jsbsim"))
    assert [e for e in shipped.trajectory.events if e.kind == "warning" and e.time_s == 0.0] == []


BAD = {
    "no JSBSim name": (
        "aircraft: {name: box, mass: 800 kg, wing_area: 16 m^2, lift_coefficient: 0.4, drag_coefficient: 0.04, "
        "frontal_area: 16 m^2}",
        ":4: model: model jsbsim needs an aircraft that JSBSim has",
    ),
    "JSBSim does not have it": (
        "aircraft: {preset: c172p, jsbsim: c999}",
        ":6: aircraft.jsbsim: JSBSim has no aircraft 'c999'",
    ),
    "an empty name": ("aircraft: {jsbsim: ''}", ":6: aircraft.jsbsim: JSBSim has no aircraft ''"),
    "a path, not a name": (
        "aircraft: {jsbsim: 'c172p/../c172p'}",
        ":6: aircraft.jsbsim: JSBSim has no aircraft 'c172p/../c172p'",
    ),
    "a shipped folder JSBSim cannot load": (
        "aircraft: {jsbsim: blank}",
        ":6: aircraft.jsbsim: model jsbsim: JSBSim could not load the aircraft 'blank'",
    ),
    "a name YAML reads as a number": (
        "aircraft: {jsbsim: 737}",
        ":6: aircraft.jsbsim: must be a string, got the number 737 (quote it for a name: '737')",
    ),
}


@pytest.mark.parametrize("case", list(BAD))
def test_an_aircraft_jsbsim_does_not_fly_is_one_line_exit_2_no_output(
    tmp_path: Path, write_scenario: Callable[[str, str], Path], case: str
) -> None:
    aircraft, message = BAD[case]
    text = LEVEL.replace("    aircraft: c172p", f"    {aircraft}").replace(", trim: level", "")  # no polar to trim
    scenario = write_scenario(text, "level")
    result = invoke("run", scenario, "-o", tmp_path / "out")
    assert result.exit_code == 2, describe(result)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, describe(result)
    assert message in lines[0]
    assert not (tmp_path / "out").exists()


def test_a_trim_jsbsim_cannot_find_is_one_line_exit_2_no_output(
    tmp_path: Path, write_scenario: Callable[[str, str], Path]
) -> None:
    # 150 KTAS: the point-mass model trims it (the loader's check, thrust unlimited), JSBSim's c172p does not
    text = LEVEL.replace("speed: 95 kt", "speed: 150 kt") + "    controls:\n      script: [{at: 1 s, thrust: 1000 N}]\n"
    scenario = write_scenario(text, "level")
    result = invoke("run", scenario, "-o", tmp_path / "out")
    assert result.exit_code == 2, describe(result)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, describe(result)
    assert f"{scenario}:7: initial.trim: model jsbsim: JSBSim's straight and level trim failed" in lines[0]
    assert lines[0].endswith("no output written")
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("world", "message"),
    [
        (
            "atmosphere: isa, temperature_deviation: 15 K",
            "world.temperature_deviation: model jsbsim flies a standard day",
        ),
        ("atmosphere: constant", "world.atmosphere: model jsbsim flies in JSBSim's standard atmosphere"),
    ],
)
def test_what_jsbsim_is_not_given_yet_is_refused_not_flown_otherwise(
    tmp_path: Path, write_scenario: Callable[[str, str], Path], world: str, message: str
) -> None:
    text = LEVEL.replace("world: {atmosphere: isa,", f"world: {{{world},")
    scenario = write_scenario(text, "level")
    checked = invoke("check", scenario)  # known before JSBSim starts: check refuses it as run does, at its line
    assert checked.exit_code == 2, describe(checked)
    assert checked.stderr.startswith(f"{scenario}:5: {message}"), describe(checked)
    result = invoke("run", scenario, "-o", tmp_path / "out")
    assert result.exit_code == 2, describe(result)
    assert result.stderr == checked.stderr
    assert not (tmp_path / "out").exists()


ENGINE_TABLE_NEEDED = (
    "model jsbsim turns thrust into throttle through the aircraft's engine table: it has none (give aircraft.engine, "
    "e.g. a preset written by flightsim calibrate, or command the throttle)"
)


@pytest.mark.parametrize(
    ("controls", "where"),
    [
        ("controls:\n      script: [{at: 1 s, thrust: 1000 N}]\n", "10: controls.script[0].thrust"),
        (
            "controls:\n      keyboard: {thrust_rate: 200 N/s}\n      script: [{at: 1 s, press: W}]\n",
            "11: controls.script[0].press",
        ),
    ],
)
def test_thrust_without_an_engine_table_is_refused_at_its_command_by_check_and_run(
    tmp_path: Path, write_scenario: Callable[[str, str], Path], controls: str, where: str
) -> None:
    # aircraft.jsbsim alone has no engine table to turn thrust into JSBSim's throttle: known before JSBSim starts
    text = LEVEL.replace("    aircraft: c172p", "    aircraft: {jsbsim: c172p}") + "    " + controls
    scenario = write_scenario(text, "level")
    checked = invoke("check", scenario)
    assert checked.exit_code == 2, describe(checked)
    assert checked.stderr.splitlines() == [f"{scenario}:{where}: {ENGINE_TABLE_NEEDED}"]
    result = invoke("run", scenario, "-o", tmp_path / "out")
    assert result.exit_code == 2, describe(result)
    assert result.stderr.splitlines() == [f"{scenario}:{where}: {ENGINE_TABLE_NEEDED}"]
    assert not (tmp_path / "out").exists()


def test_a_mass_jsbsim_cannot_load_is_refused_at_aircraft_mass_in_kg(
    tmp_path: Path, write_scenario: Callable[[str, str], Path]
) -> None:
    # JSBSim's c172p weighs 1880 lb (852.8 kg) as loaded: 1 kg would need a negative payload (known once loaded)
    text = LEVEL.replace("    aircraft: c172p", "    aircraft: {preset: c172p, mass: 1 kg}")
    scenario = write_scenario(text, "level")
    result = invoke("run", scenario, "-o", tmp_path / "out")
    assert result.exit_code == 2, describe(result)
    assert result.stderr.splitlines() == [
        f"error: {scenario}:6: aircraft.mass: model jsbsim: JSBSim cannot load 1.0 kg by payload: the aircraft "
        "weighs 852.8 kg as loaded and payload cannot be negative; no output written"
    ]
    assert not (tmp_path / "out").exists()
