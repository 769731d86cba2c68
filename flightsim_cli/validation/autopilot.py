"""A small autopilot that flies JSBSim's aircraft through a validation manoeuvre: PID loops on its controls.

Loops (from ``shared/docs/jsbsim-notes.md``, "Closed-loop recipes that held steady"; e = target - value):

* bank hold:  aileron = trim + k_p e_phi + k_i int(e_phi) - k_d p
* pitch hold: elevator = -(k_p e_theta + k_i int(e_theta)) + k_d q      (JSBSim: + elevator = nose down)
* airspeed by pitch (climb): theta_cmd = theta_trim - (k_p e_V + k_i int(e_V))   (too fast: nose up)
* altitude by pitch (turn):  theta_cmd = theta_trim + k_p e_h + k_i int(e_h) - k_d hdot
* vertical speed by pitch:   theta_cmd = theta_ref + k_p e_hdot + k_i int(e_hdot)   (scenarios' vertical-speed
  and altitude holds: :mod:`flightsim_cli.validation.jsbsim_scenario` asks for the climb rate our holds' altitude
  law asks for, :func:`flightsim_cli.core.holds.altitude_climb_rate_mps`)
* airspeed by throttle (turn): throttle = trim + k_p e_V + k_i int(e_V)
* rudder for coordination: rudder = trim - (k_p beta + k_i int(beta))   (JSBSim: + rudder = nose left)

Units. This module is the one place in flightsim that is not SI: the loops work in the units the gains were
tuned and measured in (degrees, deg/s, knots, feet, ft/s; commands are JSBSim's normalised -1..1 or 0..1),
because they steer JSBSim, whose controls are set in those terms, and the gains are only meaningful in them.
:mod:`flightsim_cli.validation.jsbsim_flight` converts at the boundary.

When the pitch loop changes mode (a scenario's hold engaged after the script's attitude, an airspeed hold after
a climb), its integral restarts and the new mode's reference theta_ref is the pitch command of the step before:
the change is bumpless. (A validation manoeuvre keeps one mode, so theta_ref is the trim's pitch.)

The integrators stop integrating while their output is saturated and the error would drive it further
(conditional integration), so a saturated throttle does not wind up. Pure Python, no JSBSim: testable alone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from flightsim_cli.core.conversions import DEG_TO_RAD, FT_TO_M, KT_TO_MPS
from flightsim_cli.core.holds import HoldGains

# our holds' vertical-speed gains (rad per m/s, rad per m) in the autopilot's degrees and feet
VERTICAL_SPEED_PITCH_P = HoldGains().vertical_speed_pitch_p / DEG_TO_RAD * FT_TO_M  # deg/(ft/s)
VERTICAL_SPEED_PITCH_I = HoldGains().vertical_speed_pitch_i / DEG_TO_RAD * FT_TO_M  # deg/ft

# The unit and meaning of each gain of :class:`Gains` (case files may override any of them by name).
GAIN_UNITS: dict[str, tuple[str, str]] = {
    "bank_p": ("1/deg", "aileron per degree of bank error"),
    "bank_i": ("1/(deg s)", "aileron per degree-second of integrated bank error"),
    "bank_d": ("1/(deg/s)", "aileron per deg/s of roll rate p (damping)"),
    "pitch_p": ("1/deg", "elevator per degree of pitch error"),
    "pitch_i": ("1/(deg s)", "elevator per degree-second of integrated pitch error"),
    "pitch_d": ("1/(deg/s)", "elevator per deg/s of pitch rate q (damping)"),
    "speed_pitch_p": ("deg/kt", "pitch command per knot of airspeed error (climb)"),
    "speed_pitch_i": ("deg/(kt s)", "pitch command per knot-second of integrated airspeed error (climb)"),
    "altitude_pitch_p": ("deg/ft", "pitch command per foot of altitude error (level turn)"),
    "altitude_pitch_i": ("deg/(ft s)", "pitch command per foot-second of integrated altitude error (level turn)"),
    "altitude_pitch_d": ("deg/(ft/s)", "pitch command per ft/s of vertical speed (damping, level turn)"),
    "vertical_speed_pitch_p": ("deg/(ft/s)", "pitch command per ft/s of climb-rate error (scenarios' holds)"),
    "vertical_speed_pitch_i": ("deg/ft", "pitch command per foot of integrated climb-rate error (scenarios' holds)"),
    "speed_throttle_p": ("1/kt", "throttle per knot of airspeed error (level turn)"),
    "speed_throttle_i": ("1/(kt s)", "throttle per knot-second of integrated airspeed error (level turn)"),
    "sideslip_p": ("1/deg", "rudder per degree of sideslip"),
    "sideslip_i": ("1/(deg s)", "rudder per degree-second of integrated sideslip"),
}


@dataclass(frozen=True)
class Gains:
    """The loop gains, in the units of :data:`GAIN_UNITS`; defaults are jsbsim-notes.md's but for the rudder.

    The notes have no vertical-speed loop: its gains are our holds' (:class:`~flightsim_cli.core.holds.HoldGains`)
    in degrees and feet, so a scenario's vertical-speed or altitude hold asks JSBSim's pitch what it asks ours.

    The notes give 0.5 and 0.5 for the rudder loop. On the 737 at 30000 ft that drove a growing Dutch roll
    (measured here: beta +-0.5 deg and a turn rate swinging 0.9..4.7 deg/s after 80 s); 0.2 and 0.2 hold beta
    at 0 within 0.001 deg on the c172p (30, 45 and 60 deg of bank) and on the 737 (10000 and 30000 ft).
    """

    bank_p: float = 0.05
    bank_i: float = 0.01
    bank_d: float = 0.01
    pitch_p: float = 0.08
    pitch_i: float = 0.04
    pitch_d: float = 0.02
    speed_pitch_p: float = 1.0
    speed_pitch_i: float = 0.15
    altitude_pitch_p: float = 0.05
    altitude_pitch_i: float = 0.01
    altitude_pitch_d: float = 0.05
    vertical_speed_pitch_p: float = VERTICAL_SPEED_PITCH_P
    vertical_speed_pitch_i: float = VERTICAL_SPEED_PITCH_I
    speed_throttle_p: float = 0.05
    speed_throttle_i: float = 0.02
    sideslip_p: float = 0.2
    sideslip_i: float = 0.2


@dataclass(frozen=True)
class Sensors:
    """What the autopilot reads each step: JSBSim's state in degrees, knots and feet."""

    bank_deg: float  # attitude/phi-deg
    pitch_deg: float  # attitude/theta-deg
    roll_rate_degps: float  # velocities/p-rad_sec, in deg/s
    pitch_rate_degps: float  # velocities/q-rad_sec, in deg/s
    sideslip_deg: float  # aero/beta-deg
    airspeed_kt: float  # velocities/vc-kts (calibrated) or velocities/vtrue-kts, as the case holds
    altitude_ft: float  # position/h-sl-ft
    vertical_speed_fps: float  # velocities/h-dot-fps
    throttle_airspeed_kt: float | None = None  # the throttle loop's airspeed, if of another kind than airspeed_kt


@dataclass(frozen=True)
class Trim:
    """The trimmed controls and attitude the loops start from (jsbsim-notes: never overwrite them with 0)."""

    pitch_deg: float
    aileron: float
    rudder: float
    throttle: float


@dataclass(frozen=True)
class Commands:
    """Control commands for one step: JSBSim's normalised elevator, aileron, rudder (-1..1), throttle (0..1)."""

    elevator: float
    aileron: float
    rudder: float
    throttle: float


@dataclass(frozen=True)
class Targets:
    """What the autopilot holds: bank (deg), airspeed (kt), altitude (ft; ``None`` in a climb), throttle.

    Pitch: with ``pitch_deg`` given it holds that attitude; else with ``vertical_speed_fps`` that climb rate
    (ft/s); else with ``altitude_ft`` the altitude; else the airspeed ``airspeed_kt``. The pitch command of the
    outer loops is limited to +-``pitch_limit_deg``. Throttle: with ``throttle_airspeed_kt`` given it holds that
    airspeed (kt), else it is ``throttle``. A climb: pitch holds the airspeed at a fixed ``throttle``; a level
    turn: pitch holds the altitude and the throttle the airspeed. (Scenarios flown by JSBSim,
    :mod:`flightsim_cli.validation.jsbsim_scenario`, change the targets from step to step; a change of the
    pitch loop's mode is bumpless, see the module docstring.)
    """

    bank_deg: float
    airspeed_kt: float
    altitude_ft: float | None
    throttle: float
    pitch_deg: float | None = None
    throttle_airspeed_kt: float | None = None
    vertical_speed_fps: float | None = None
    pitch_limit_deg: float = 90.0


def clamp(value: float, low: float, high: float) -> float:
    """``value`` limited to [low, high]."""
    return min(max(value, low), high)


class _Integrator:
    """The integral of an error over time, frozen while its output is at a limit the error pushes against."""

    def __init__(self, direction: float = 1.0, low: float = -math.inf, high: float = math.inf) -> None:
        self.direction = direction  # +1 if a positive error raises the output, -1 if it lowers it
        self.low, self.high = low, high
        self.value = 0.0

    def update(self, error: float, dt_s: float, output: float = 0.0) -> float:
        """Add ``error * dt_s`` unless ``output`` (the last command) is saturated in the error's direction."""
        push = self.direction * error
        if not ((push > 0.0 and output >= self.high) or (push < 0.0 and output <= self.low)):
            self.value += error * dt_s
        return self.value


class Autopilot:
    """The loops of one flight, with their integrators; call :meth:`step` once per JSBSim step."""

    def __init__(self, targets: Targets, trim: Trim, gains: Gains | None = None) -> None:
        self.targets = targets
        self.trim = trim
        self.gains = gains or Gains()
        self._outer = self._outer_integrator()  # the outer loop (airspeed, altitude, climb rate) into the pitch
        self._mode = self._pitch_mode()
        self._reference_deg = trim.pitch_deg  # theta_ref of the pitch loop's current mode
        self._pitch_command_deg = trim.pitch_deg  # the last pitch command
        self._pitch = _Integrator(-1.0, -1.0, 1.0)  # a pitch error drives the elevator down (nose up)
        self._bank = _Integrator(1.0, -1.0, 1.0)
        self._sideslip = _Integrator(-1.0, -1.0, 1.0)
        self._throttle = _Integrator(1.0, 0.0, 1.0)
        self._last = Commands(0.0, trim.aileron, trim.rudder, trim.throttle)

    def _pitch_mode(self) -> str:
        """What the pitch loop holds with the current targets: attitude, vertical_speed, altitude or airspeed."""
        t = self.targets
        if t.pitch_deg is not None:
            return "attitude"
        if t.vertical_speed_fps is not None:
            return "vertical_speed"
        return "airspeed" if t.altitude_ft is None else "altitude"

    def pitch_command_deg(self, sensors: Sensors, dt_s: float) -> float:
        """The pitch attitude (deg) the outer loop asks for (see the module docstring), within the pitch limit."""
        mode = self._pitch_mode()
        if mode != self._mode:  # bumpless: the new mode starts from the last command, its integral from 0
            self._mode, self._reference_deg, self._outer = mode, self._pitch_command_deg, self._outer_integrator()
        command = self._outer_command_deg(mode, sensors, dt_s)
        limit = self.targets.pitch_limit_deg
        self._pitch_command_deg = clamp(command, -limit, limit)
        return self._pitch_command_deg

    def _outer_integrator(self) -> _Integrator:
        """A new outer-loop integral, to be frozen where the pitch command is at the pitch limit (climb rate)."""
        limit = self.targets.pitch_limit_deg
        return _Integrator(1.0, -limit, limit)

    def _outer_command_deg(self, mode: str, sensors: Sensors, dt_s: float) -> float:
        """The outer loop's pitch command (deg) in ``mode``, its integral updated.

        The climb-rate loop's integral stops while the command is at the pitch limit; the airspeed and altitude
        loops' (the validation's, tuned so) never stop.
        """
        g, t, reference = self.gains, self.targets, self._reference_deg
        if mode == "attitude":
            assert t.pitch_deg is not None
            return t.pitch_deg
        if mode == "vertical_speed":
            assert t.vertical_speed_fps is not None
            error = t.vertical_speed_fps - sensors.vertical_speed_fps  # too slow a climb: nose up
            integral = self._outer.update(error, dt_s, self._pitch_command_deg)
            return reference + g.vertical_speed_pitch_p * error + g.vertical_speed_pitch_i * integral
        if mode == "airspeed":
            error = t.airspeed_kt - sensors.airspeed_kt  # too slow: a positive error, nose down
            integral = self._outer.update(error, dt_s)
            return reference - (g.speed_pitch_p * error + g.speed_pitch_i * integral)
        assert t.altitude_ft is not None
        error = t.altitude_ft - sensors.altitude_ft
        integral = self._outer.update(error, dt_s)
        return (
            reference
            + g.altitude_pitch_p * error
            + g.altitude_pitch_i * integral
            - g.altitude_pitch_d * sensors.vertical_speed_fps
        )

    def step(self, sensors: Sensors, dt_s: float) -> Commands:
        """Commands for the next step of ``dt_s`` (s) from the sensed state."""
        g, t, trim, last = self.gains, self.targets, self.trim, self._last
        pitch_error = self.pitch_command_deg(sensors, dt_s) - sensors.pitch_deg
        pitch_integral = self._pitch.update(pitch_error, dt_s, last.elevator)
        elevator = -(g.pitch_p * pitch_error + g.pitch_i * pitch_integral) + g.pitch_d * sensors.pitch_rate_degps

        bank_error = t.bank_deg - sensors.bank_deg
        bank_integral = self._bank.update(bank_error, dt_s, last.aileron)
        aileron = trim.aileron + g.bank_p * bank_error + g.bank_i * bank_integral - g.bank_d * sensors.roll_rate_degps

        beta = sensors.sideslip_deg
        beta_integral = self._sideslip.update(beta, dt_s, last.rudder)
        rudder = trim.rudder - (g.sideslip_p * beta + g.sideslip_i * beta_integral)

        throttle = t.throttle
        if t.throttle_airspeed_kt is not None:
            sensed = sensors.airspeed_kt if sensors.throttle_airspeed_kt is None else sensors.throttle_airspeed_kt
            speed_error = t.throttle_airspeed_kt - sensed
            speed_integral = self._throttle.update(speed_error, dt_s, last.throttle)
            throttle = trim.throttle + g.speed_throttle_p * speed_error + g.speed_throttle_i * speed_integral

        self._last = Commands(
            elevator=clamp(elevator, -1.0, 1.0),
            aileron=clamp(aileron, -1.0, 1.0),
            rudder=clamp(rudder, -1.0, 1.0),
            throttle=clamp(throttle, 0.0, 1.0),
        )
        return self._last


@dataclass(frozen=True)
class SettleLimits:
    """How closely the held quantities must stay on target over the whole window for a flight to count (SI).

    A case whose JSBSim flight leaves these bands is reported as "did not settle" instead of being compared.
    Bank (rad), held airspeed (m/s), altitude (m; level turns only) and sideslip (rad) are checked.
    Defaults: 0.5 deg, 1 kt, 30 ft, 0.2 deg.
    """

    bank_rad: float = 0.5 * DEG_TO_RAD
    airspeed_mps: float = 1.0 * KT_TO_MPS
    altitude_m: float = 30.0 * FT_TO_M
    sideslip_rad: float = 0.2 * DEG_TO_RAD


# field of SettleLimits, its key in a case file's ``autopilot.settle``, the kind of quantity, its meaning
SETTLE_FIELDS: tuple[tuple[str, str, str, str], ...] = (
    ("bank_rad", "bank", "angle", "largest bank-angle error in the window"),
    ("airspeed_mps", "airspeed", "speed", "largest error of the held airspeed in the window"),
    ("altitude_m", "altitude", "length", "largest altitude error in the window (level turns)"),
    ("sideslip_rad", "sideslip", "angle", "largest sideslip angle in the window"),
)
