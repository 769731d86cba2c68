"""The parts of the validation module, each against hand-computed or independently measured values."""

from __future__ import annotations

import json
import math
import os
import re
from pathlib import Path

import numpy as np
import pytest

from flightsim_cli.core.conversions import (
    DEG_TO_RAD,
    EARTH_ROTATION_RADPS,
    FT_TO_M,
    KT_TO_MPS,
    LB_TO_KG,
    LBF_TO_N,
    SLUG_PER_FT3_TO_KG_PER_M3,
    SLUG_TO_KG,
)
from flightsim_cli.core.trajectory import COLUMN_NAMES, Trajectory
from flightsim_cli.validation.autopilot import Autopilot, Gains, Sensors, Targets, Trim
from flightsim_cli.validation.cases import Start, Tolerance
from flightsim_cli.validation.figures import (
    Window,
    circle_fit,
    coordinated_turn_radius_m,
    coordinated_turn_rate_radps,
    difference_figures,
    linear_slope,
    turn_figures,
)
from flightsim_cli.validation.jsbsim_flight import (
    TrimFailedError,
    body_to_local,
    captured_stdout,
    effective_gravity_mps2,
    trim_at,
)
from flightsim_cli.validation.models import derive_parameters, jsbsim_wind_axis_inputs, wind_axis_angles
from flightsim_cli.validation.reference import (
    CaseReference,
    ReferenceError,
    read_references,
    reference_document,
    write_json,
)
from flightsim_cli.validation.runner import Check

# --- conversions ---------------------------------------------------------------------------------------------


def test_conversion_factors_against_their_definitions() -> None:
    assert math.isclose(LBF_TO_N, 4.4482216152605, rel_tol=1e-15)  # NIST SP 811, B.8
    assert math.isclose(SLUG_TO_KG, 14.593902937, rel_tol=1e-10)  # NIST SP 811, B.8
    assert math.isclose(SLUG_PER_FT3_TO_KG_PER_M3, 515.3788184, rel_tol=1e-9)  # NIST SP 811, B.8
    assert math.isclose(KT_TO_MPS, 0.5144444444, rel_tol=1e-9)


# --- figures --------------------------------------------------------------------------------------------------


def test_linear_slope_of_a_line_and_of_too_few_samples() -> None:
    t = np.linspace(0.0, 10.0, 11)
    assert linear_slope(t, 3.0 * t + 7.0) == pytest.approx(3.0)
    assert math.isnan(linear_slope(t[:1], t[:1]))


def test_circle_fit_recovers_an_arc() -> None:
    angle = np.linspace(0.2, 1.8, 200)  # a 92-degree arc
    centre, radius = (120.0, -45.0), 466.0
    x, y = centre[0] + radius * np.cos(angle), centre[1] + radius * np.sin(angle)
    fitted = circle_fit(x, y)
    assert fitted == pytest.approx((*centre, radius), abs=1e-8)
    noisy = circle_fit(x + np.sin(37 * angle), y + np.cos(53 * angle))  # 1 m of wiggle
    assert noisy[2] == pytest.approx(radius, rel=0.01)


def test_circle_fit_of_a_straight_track_has_no_radius() -> None:
    x = np.linspace(0.0, 100.0, 50)
    assert all(math.isnan(v) for v in circle_fit(x, 2.0 * x))
    assert all(math.isnan(v) for v in circle_fit(x[:2], x[:2]))


def test_coordinated_turn_relations() -> None:
    """Anderson sec. 6.17: at 30 deg and 50 m/s, omega = g tan(phi)/V and R = V/omega."""
    g, phi, v = 9.80665, 30.0 * DEG_TO_RAD, 50.0
    omega = coordinated_turn_rate_radps(g, phi, v)
    assert omega == pytest.approx(9.80665 * 0.5773503 / 50.0, rel=1e-7)
    assert coordinated_turn_radius_m(g, phi, v) == pytest.approx(v / omega)
    # a left turn: the rate turns the other way, the radius is the same (it was -R, '+200%' from the circle fit)
    assert coordinated_turn_rate_radps(g, -phi, v) == -omega
    assert coordinated_turn_radius_m(g, -phi, v) == coordinated_turn_radius_m(g, phi, v)


def trajectory(time_s: np.ndarray, **columns: np.ndarray) -> Trajectory:
    """A trajectory with the given columns and zeros elsewhere."""
    zeros = np.zeros_like(time_s)
    return Trajectory({name: columns.get(name, zeros) for name in COLUMN_NAMES} | {"time_s": time_s})


def circling(radius_m: float, speed_mps: float, bank_rad: float, duration_s: float = 60.0) -> Trajectory:
    """Uniform circular flight to the right (clockwise seen from above), starting north-bound at the origin."""
    t = np.linspace(0.0, duration_s, 6001)
    omega = speed_mps / radius_m
    track = omega * t
    return trajectory(
        t,
        east_m=radius_m * (1.0 - np.cos(track)),
        north_m=radius_m * np.sin(track),
        altitude_m=np.full_like(t, 900.0),
        velocity_east_mps=speed_mps * np.sin(track),
        velocity_north_mps=speed_mps * np.cos(track),
        speed_mps=np.full_like(t, speed_mps),
        track_rad=np.mod(track, 2 * np.pi),
        heading_rad=np.mod(track, 2 * np.pi),
        bank_rad=np.full_like(t, bank_rad),
        load_factor=np.full_like(t, 1.0 / math.cos(bank_rad)),
    )


def test_turn_figures_of_a_circle() -> None:
    radius, speed, bank, g = 460.0, 51.0, 30.0 * DEG_TO_RAD, 9.78
    figures = turn_figures(circling(radius, speed, bank), Window(30.0, 60.0), g)
    assert figures["turn_rate"] == pytest.approx(speed / radius, rel=1e-9)
    assert figures["turn_radius"] == pytest.approx(radius, rel=1e-9)
    assert figures["heading_change"] == pytest.approx(60.0 * speed / radius, rel=1e-9)  # unwrapped: > 2 pi
    assert figures["heading_change"] > 2 * math.pi
    assert figures["altitude_change"] == 0.0
    assert figures["mean_bank"] == pytest.approx(bank)
    assert figures["turn_rate_coordinated"] == pytest.approx(g * math.tan(bank) / speed)
    assert figures["load_factor"] == pytest.approx(1.0 / math.cos(bank))


def test_a_flight_that_ends_before_the_window_has_no_steady_figures() -> None:
    short = circling(460.0, 51.0, 0.5, duration_s=40.0)
    figures = turn_figures(short, Window(30.0, 60.0), 9.8)
    assert math.isnan(figures["turn_rate"])
    assert math.isnan(figures["turn_radius"])
    assert not math.isnan(figures["heading_change"])  # a change over the flight it did fly


def test_differences_between_two_flights() -> None:
    reference = circling(460.0, 51.0, 0.5)
    t = reference.time_s
    higher = trajectory(
        t,
        **{name: reference[name] for name in ("east_m", "north_m", "speed_mps")},
        altitude_m=reference["altitude_m"] + 10.0 * t / t[-1],
    )
    d = difference_figures(reference, higher)
    assert d["altitude_final_difference"] == pytest.approx(10.0)
    assert d["altitude_rms_difference"] == pytest.approx(10.0 / math.sqrt(3.0), rel=1e-3)  # RMS of a ramp
    assert d["position_final_difference"] == pytest.approx(10.0)
    assert d["speed_rms_difference"] == 0.0

    ends_early = Trajectory({name: values[t <= 20.0] for name, values in higher.columns.items()})
    d = difference_figures(reference, ends_early)
    assert d["altitude_final_difference"] == pytest.approx(10.0 * 20.0 / 60.0)


# --- the point-mass model's inputs from JSBSim's attitude ----------------------------------------------------


def _r1(x: float) -> np.ndarray:
    c, s = math.cos(x), math.sin(x)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]])


def _r2(x: float) -> np.ndarray:
    c, s = math.cos(x), math.sin(x)
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])


def _r3(x: float) -> np.ndarray:
    c, s = math.cos(x), math.sin(x)
    return np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])


def attitude_from_wind_axes(chi: float, gamma: float, mu: float, alpha: float) -> tuple[float, float, float]:
    """Euler angles (phi, theta, psi) of a body at alpha in wind axes (chi, gamma, mu), no sideslip.

    Stevens, Lewis & Johnson, sec. 1.3 and 2.3: C_b/n = R_y(alpha) R_x(mu) R_y(gamma) R_z(chi) (NED); the Euler
    angles are read back from C_b/n: theta = -asin(C13), phi = atan2(C23, C33), psi = atan2(C12, C11).
    """
    c = _r2(alpha) @ _r1(mu) @ _r2(gamma) @ _r3(chi)
    return math.atan2(c[1, 2], c[2, 2]), -math.asin(c[0, 2]), math.atan2(c[0, 1], c[0, 0])


WIND_AXIS_STATES = [  # chi, gamma, mu, alpha (deg)
    (0.0, 0.0, 60.0, 4.9),  # the c172p's 60-degree turn
    (30.0, 5.0, 45.0, 3.0),  # a climbing turn
    (200.0, -3.0, -30.0, 2.0),  # a descending left turn, heading south-west
    (90.0, 6.5, 0.0, 4.7),  # a wings-level climb: pitch = theta
]


def test_wind_axis_bank_and_pitch_are_recovered_from_euler_angles() -> None:
    chi, gamma, mu, alpha = (np.radians([state[i] for state in WIND_AXIS_STATES]) for i in range(4))
    euler = np.array([attitude_from_wind_axes(*state) for state in zip(chi, gamma, mu, alpha, strict=True)])
    speed = 50.0
    flight = trajectory(
        np.arange(len(chi), dtype=float),
        velocity_east_mps=speed * np.cos(gamma) * np.sin(chi),
        velocity_north_mps=speed * np.cos(gamma) * np.cos(chi),
        velocity_up_mps=speed * np.sin(gamma),
        bank_rad=euler[:, 0],
        pitch_rad=euler[:, 1],
        heading_rad=np.mod(euler[:, 2], 2 * np.pi),
        angle_of_attack_rad=alpha,
        thrust_n=np.full_like(chi, 500.0),
    )
    found_gamma, found_mu = wind_axis_angles(flight)
    np.testing.assert_allclose(found_gamma, gamma, atol=1e-12)
    np.testing.assert_allclose(found_mu, mu, atol=1e-12)
    inputs = jsbsim_wind_axis_inputs(flight)
    np.testing.assert_allclose(inputs.pitch_rad(flight.time_s), gamma + alpha, atol=1e-12)  # alpha = pitch - gamma
    np.testing.assert_allclose(inputs.bank_rad(flight.time_s), mu, atol=1e-12)
    # the textbook relations the Euler angles obey (beta = 0): sin(mu) cos(gamma) = sin(phi) cos(theta), and in
    # a level turn theta = asin(sin(alpha) cos(mu)): 2.45 deg at 60 deg of bank where alpha is 4.9 deg
    np.testing.assert_allclose(np.sin(mu) * np.cos(gamma), np.sin(euler[:, 0]) * np.cos(euler[:, 1]), atol=1e-12)
    assert euler[0, 1] == pytest.approx(math.asin(math.sin(alpha[0]) * math.cos(mu[0])), abs=1e-12)
    assert math.degrees(euler[0, 1]) == pytest.approx(2.448, abs=0.001)
    assert euler[3, 1] == pytest.approx(gamma[3] + alpha[3], abs=1e-12)  # wings level, the Euler pitch is it


def test_the_wind_axes_are_the_air_relative_velocitys() -> None:
    """In a wind, gamma and chi are those of v - w (what the point-mass model's forces use)."""
    chi, gamma, mu, alpha = (math.radians(x) for x in (0.0, 0.0, 30.0, 2.0))
    phi, theta, psi = attitude_from_wind_axes(chi, gamma, mu, alpha)
    one = np.ones(1)
    flight = trajectory(
        np.zeros(1),
        velocity_east_mps=5.0 * one,  # a 5 m/s wind from the west: the ground velocity has it, the air's not
        velocity_north_mps=50.0 * one,
        wind_east_mps=5.0 * one,
        bank_rad=phi * one,
        pitch_rad=theta * one,
        heading_rad=psi * one,
        angle_of_attack_rad=alpha * one,
    )
    found_gamma, found_mu = wind_axis_angles(flight)
    assert found_gamma[0] == pytest.approx(0.0, abs=1e-12)
    assert found_mu[0] == pytest.approx(mu, abs=1e-12)


# --- autopilot ------------------------------------------------------------------------------------------------

TRIM = Trim(pitch_deg=2.0, aileron=0.03, rudder=-0.004, throttle=0.7)


def sensed(**changes: float) -> Sensors:
    values = {
        "bank_deg": 0.0,
        "pitch_deg": 2.0,
        "roll_rate_degps": 0.0,
        "pitch_rate_degps": 0.0,
        "sideslip_deg": 0.0,
        "airspeed_kt": 95.0,
        "altitude_ft": 3000.0,
        "vertical_speed_fps": 0.0,
    }
    return Sensors(**(values | changes))


def test_on_target_the_autopilot_holds_the_trim() -> None:
    pilot = Autopilot(Targets(0.0, 95.0, 3000.0, 0.7, throttle_airspeed_kt=95.0), TRIM)
    commands = pilot.step(sensed(), 1 / 120)
    assert (commands.elevator, commands.aileron, commands.rudder, commands.throttle) == pytest.approx(
        (0.0, TRIM.aileron, TRIM.rudder, TRIM.throttle)
    )


def test_the_loops_push_the_right_way() -> None:
    """JSBSim's conventions: + aileron rolls right, + elevator pitches down, + rudder yaws left."""
    dt = 1 / 120
    turn = Targets(bank_deg=30.0, airspeed_kt=95.0, altitude_ft=3000.0, throttle=0.7, throttle_airspeed_kt=95.0)
    assert Autopilot(turn, TRIM).step(sensed(), dt).aileron > TRIM.aileron  # roll right into the bank
    assert Autopilot(turn, TRIM).step(sensed(bank_deg=30.0, altitude_ft=2900.0), dt).elevator < 0.0  # climb back
    assert Autopilot(turn, TRIM).step(sensed(bank_deg=30.0, airspeed_kt=90.0), dt).throttle > TRIM.throttle
    assert Autopilot(turn, TRIM).step(sensed(bank_deg=30.0, sideslip_deg=1.0), dt).rudder < TRIM.rudder
    climb = Targets(bank_deg=0.0, airspeed_kt=76.0, altitude_ft=None, throttle=1.0)
    slow = Autopilot(climb, TRIM).step(sensed(airspeed_kt=70.0), dt)
    assert slow.elevator > 0.0  # too slow in a climb: nose down
    assert slow.throttle == 1.0  # the climb's throttle is fixed
    attitude = Targets(bank_deg=0.0, airspeed_kt=76.0, altitude_ft=3000.0, throttle=1.0, pitch_deg=5.0)
    assert Autopilot(attitude, TRIM).step(sensed(pitch_deg=2.0, altitude_ft=3500.0), dt).elevator < 0.0  # nose up


def test_a_saturated_throttle_does_not_wind_up() -> None:
    turn = Targets(bank_deg=0.0, airspeed_kt=95.0, altitude_ft=3000.0, throttle=0.7, throttle_airspeed_kt=95.0)
    pilot = Autopilot(turn, TRIM, Gains(speed_throttle_p=0.05, speed_throttle_i=0.02))
    for _ in range(1200):  # 10 s at 20 kt too slow: the throttle is at 1 all the time
        assert pilot.step(sensed(airspeed_kt=75.0), 1 / 120).throttle == 1.0
    # Back on speed, the throttle returns to within the proportional share, not held up by a wound integral.
    recovered = pilot.step(sensed(airspeed_kt=95.0), 1 / 120).throttle
    assert recovered < 1.0
    assert recovered == pytest.approx(TRIM.throttle + 0.02 * 20.0 / 120, abs=1e-12)  # one step integrated


def test_the_vertical_speed_loop_is_our_holds_law_in_degrees_and_feet() -> None:
    """theta_cmd = theta_ref + K_p e + K_i I with our holds' gains: 0.01 rad/(m/s) is 0.1746 deg/(ft/s)."""
    gains = Gains()
    assert gains.vertical_speed_pitch_p == pytest.approx(0.01 * 180 / math.pi * 0.3048, rel=1e-12)
    assert gains.vertical_speed_pitch_i == pytest.approx(0.004 * 180 / math.pi * 0.3048, rel=1e-12)
    dt = 0.01
    climb = Targets(bank_deg=0.0, airspeed_kt=95.0, altitude_ft=None, throttle=0.7, vertical_speed_fps=10.0)
    pilot = Autopilot(climb, TRIM)
    first = pilot.pitch_command_deg(sensed(vertical_speed_fps=4.0), dt)
    # the trim's pitch (the first mode's reference) + K_p 6 ft/s + K_i 6 ft/s x 0.01 s
    expected = TRIM.pitch_deg + gains.vertical_speed_pitch_p * 6.0 + gains.vertical_speed_pitch_i * 0.06
    assert first == pytest.approx(expected, rel=1e-12)
    assert Autopilot(climb, TRIM).step(sensed(vertical_speed_fps=4.0), dt).elevator < 0.0  # too slow a climb: nose up


def test_a_change_of_pitch_mode_is_bumpless_and_the_outer_loops_keep_to_the_pitch_limit() -> None:
    dt = 0.01
    attitude = Targets(bank_deg=0.0, airspeed_kt=95.0, altitude_ft=None, throttle=0.7, pitch_deg=6.5)
    pilot = Autopilot(attitude, TRIM)
    assert pilot.pitch_command_deg(sensed(), dt) == 6.5
    # A climb-rate hold engaged on target starts from the attitude flown, not from the trim's pitch:
    pilot.targets = Targets(bank_deg=0.0, airspeed_kt=95.0, altitude_ft=None, throttle=0.7, vertical_speed_fps=5.0)
    assert pilot.pitch_command_deg(sensed(vertical_speed_fps=5.0), dt) == 6.5
    # An airspeed hold after it starts from the last command too, its integral from 0 (not the climb's):
    pilot.targets = Targets(bank_deg=0.0, airspeed_kt=80.0, altitude_ft=None, throttle=0.7)
    assert pilot.pitch_command_deg(sensed(airspeed_kt=80.0, vertical_speed_fps=5.0), dt) == 6.5
    # Far too slow a climb asks beyond the limit: the command stops at it, and the integral with it.
    limited = Targets(
        bank_deg=0.0, airspeed_kt=95.0, altitude_ft=None, throttle=0.7, vertical_speed_fps=50.0, pitch_limit_deg=15.0
    )
    pilot = Autopilot(limited, TRIM)
    commands = [pilot.pitch_command_deg(sensed(vertical_speed_fps=0.0), dt) for _ in range(500)]
    assert commands[0] < 15.0  # 2 + 0.1746 x 50 = 10.7 deg at first
    assert commands[-1] == 15.0
    # Once on target the command leaves the limit at once: the integral did not wind up while it was there.
    assert pilot.pitch_command_deg(sensed(vertical_speed_fps=50.0), dt) < 15.0


def test_the_throttle_loop_reads_its_own_airspeed_when_given() -> None:
    """A scenario whose pitch holds a calibrated airspeed and thrust a true one: each loop reads its kind."""
    dt = 1 / 120
    both = Targets(bank_deg=0.0, airspeed_kt=76.0, altitude_ft=None, throttle=0.7, throttle_airspeed_kt=95.0)
    on_true = Autopilot(both, TRIM).step(sensed(airspeed_kt=76.0, throttle_airspeed_kt=95.0), dt).throttle
    assert on_true == pytest.approx(TRIM.throttle, abs=1e-12)  # the true airspeed is on its target
    assert Autopilot(both, TRIM).step(sensed(airspeed_kt=76.0), dt).throttle > TRIM.throttle  # reads 76 kt: too slow


# --- JSBSim side ----------------------------------------------------------------------------------------------


def rotated(phi_deg: float, theta_deg: float, psi_deg: float, body: tuple[float, float, float]) -> np.ndarray:
    """A body-axis vector in local (east, north, up)."""

    def a(value: float) -> np.ndarray:
        return np.array([value])

    angles = (a(phi_deg * DEG_TO_RAD), a(theta_deg * DEG_TO_RAD), a(psi_deg * DEG_TO_RAD))
    return np.concatenate(body_to_local(*angles, a(body[0]), a(body[1]), a(body[2])))


@pytest.mark.parametrize(
    ("angles", "body", "local"),
    [
        ((0, 0, 0), (1, 0, 0), (0, 1, 0)),  # the nose points north
        ((0, 0, 90), (1, 0, 0), (1, 0, 0)),  # heading east
        ((0, 90, 0), (1, 0, 0), (0, 0, 1)),  # nose straight up
        ((0, 0, 0), (0, 0, 1), (0, 0, -1)),  # body z is down
        ((0, 0, 0), (0, 1, 0), (1, 0, 0)),  # body y is the right wing: east when heading north
        ((90, 0, 0), (0, 1, 0), (0, 0, -1)),  # banked 90 deg right: the right wing points down
        ((30, 0, 0), (0, 0, -1), (0.5, 0, math.sqrt(3) / 2)),  # banked right, lift tilts right: east, heading north
    ],
)
def test_body_to_local_rotations(
    angles: tuple[float, float, float], body: tuple[float, float, float], local: tuple[float, float, float]
) -> None:
    assert rotated(*angles, body) == pytest.approx(np.array(local), abs=1e-12)


def test_captured_stdout_keeps_c_level_output_off_the_terminal(capfd: pytest.CaptureFixture[str]) -> None:
    with captured_stdout() as text:
        os.write(1, b"Destroyed:    FGModel\n")  # what JSBSim at debug level 2 prints past its logger
    assert text == ["Destroyed:    FGModel\n"]
    assert capfd.readouterr().out == ""


def test_effective_gravity() -> None:
    r = 6.4e6
    assert effective_gravity_mps2(9.81, r, 0.0) == pytest.approx(9.81 - EARTH_ROTATION_RADPS**2 * r)
    assert effective_gravity_mps2(9.81, r, math.pi / 2) == pytest.approx(9.81)
    assert 9.81 - effective_gravity_mps2(9.81, r, 0.0) == pytest.approx(0.034, abs=0.001)  # 0.35% of g


def c172p_start(true_airspeed_kt: float) -> Start:
    return Start(3000 * FT_TO_M, true_airspeed_kt * KT_TO_MPS, "true", 1880 * LB_TO_KG, "payload", None, 0.0, 0.0, 0.0)


@pytest.mark.parametrize(
    ("ktas", "alpha_deg", "lift_coefficient", "drag_coefficient", "thrust_lbf"),
    [(90, 1.72, 0.428, 0.0439, 192), (95, 1.19, 0.384, 0.0414, 201), (100, 0.74, 0.347, 0.0396, 214)],
)
def test_derived_coefficients_match_the_measured_table(
    ktas: float, alpha_deg: float, lift_coefficient: float, drag_coefficient: float, thrust_lbf: float
) -> None:
    """jsbsim-notes.md, "Equivalent fixed coefficients, c172p level trim at 3000 ft" (measured independently)."""
    parameters = derive_parameters("c172p", trim_at("c172p", c172p_start(ktas)))
    assert parameters.lift_coefficient == pytest.approx(lift_coefficient, abs=0.0006)
    assert parameters.drag_coefficient == pytest.approx(drag_coefficient, abs=0.00006)
    assert parameters.trim.alpha_rad == pytest.approx(alpha_deg * DEG_TO_RAD, abs=0.006 * DEG_TO_RAD)
    assert parameters.trim.thrust_n == pytest.approx(thrust_lbf * LBF_TO_N, abs=0.6 * LBF_TO_N)
    assert parameters.frontal_area_m2 == parameters.wing_area_m2
    assert parameters.mass_kg == pytest.approx(1880 * LB_TO_KG, rel=1e-4)


def test_trim_failure_says_what_jsbsim_said() -> None:
    with pytest.raises(TrimFailedError, match=r"straight and level trim failed \(JSBSim: .* trimmable\)"):
        trim_at("c172p", c172p_start(300.0))


# --- references and checks ------------------------------------------------------------------------------------


def test_reference_files_round_trip_exactly(tmp_path: Path) -> None:
    flights = {"jsbsim": {"climb_rate": 4.4966133, "turn_rate": math.nan}, "paper": {"climb_rate": 1 / 3}}
    path = tmp_path / "r.json"
    cases = {"c[x=1]": CaseReference("c172p", flights, {"mass_kg": 1088.6}, {})}
    write_json(path, reference_document("c", "prediction", "1.3.3", cases))
    text = path.read_text(encoding="utf-8")
    assert '"turn_rate": null' in text
    assert text.endswith("}\n")
    references = read_references(path)
    assert references is not None
    reference = references["c[x=1]"]
    assert reference.flights["paper"]["climb_rate"] == 1 / 3
    assert math.isnan(reference.flights["jsbsim"]["turn_rate"])
    document = json.loads(text)
    assert document["units"] == {"climb_rate": "m/s", "turn_rate": "rad/s"}
    assert (document["mode"], document["case_file"]) == ("prediction", "c")


def test_unusable_references(tmp_path: Path) -> None:
    assert read_references(tmp_path / "absent.json") is None
    path = tmp_path / "r.json"
    header = '{"format": "flightsim validation reference 2", '
    for text, message in [
        ("[1, 2", "not valid JSON"),
        ('{"format": "flightsim validation reference 1", "flights": {}}', "not a reference file"),
        (header + '"cases": []}', "'cases' must map"),
        (header + '"cases": {"c": {"flights": []}}}', "cases.c.flights must map"),
        (
            header + '"cases": {"c": {"flights": {"jsbsim": {"climb_rate": "x"}}}}}',
            "cases.c.flights.jsbsim.climb_rate must be a finite number or null, got the string 'x'",
        ),
        *(
            (
                header + f'"cases": {{"c": {{"flights": {{"jsbsim": {{"climb_rate": {number}}}}}}}}}}}',
                f"cases.c.flights.jsbsim.climb_rate must be a finite number or null, got the number {shown}",
            )
            for number, shown in [
                ("NaN", "nan"),
                ("-Infinity", "-inf"),
                ("1e400", "inf"),
                ("1" + "0" * 400, "10000000000000000000000000000000... (401 digits)"),
            ]
        ),
    ]:
        path.write_text(text, encoding="utf-8")
        with pytest.raises(ReferenceError, match=re.escape(message)):
            read_references(path)


def test_a_check_describes_itself_in_display_units() -> None:
    check = Check("fidelity", "point_mass", "climb_rate", 4.0, 4.5, Tolerance(relative=0.05), False)
    text = check.describe()
    assert text.startswith("fidelity point_mass climb_rate: 787.402 ft/min against JSBSim 885.827 ft/min")
    assert "difference -98.4252 ft/min (-11.1%), allowed 5%" in text
    assert text.endswith("-> OUTSIDE")
