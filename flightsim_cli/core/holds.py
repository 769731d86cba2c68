"""Holds: state-dependent control of our models' inputs inside the loop (a small autopilot).

The paper's inputs are thrust T and pitch and roll rates (section 4.1). A *hold* moves one of them so that
the flight keeps a target: on the **pitch** axis the airspeed (true, calibrated or Mach), the altitude or the
vertical speed; on the **bank** axis the bank angle or (the point-mass model, which turns) the heading; on
the **thrust** axis the airspeed. Holds are engaged at scripted times (``HoldCommand``) and, once engaged on
an axis, keep that axis to the end of the run; a later command changes the target. Axes that are not held
follow the script as before.

The controller runs once per integration step, at the step's start, like a flight-control computer
sampling at the simulation rate (JSBSim's autopilots and propulsion are evaluated once per frame, too). It
reads the state, computes each held axis's command, and moves the input toward it: the attitude with a
first-order response of time constant ``attitude_time_constant_s`` limited to a rate (pitch
``max_pitch_rate_radps``, bank ``max_roll_rate_radps``), so pitch and bank stay continuous and change at a
constant rate over each step (the paper's kind of input); thrust goes to its command within the engine's
limits. Over the step the inputs are linear from their start to their end values, so the integrator sees
continuous inputs; because the controller samples the state once a step, a held run is first order in dt
in the controller's coupling (RK4 stays fourth order on everything scripted).

Control laws (e: target minus value; I: the integral of e over time, frozen while the output it drives is
saturated in e's direction, "conditional integration"; the reference theta_0, T_0 is the input's value
when the hold engaged):

    airspeed by pitch:       theta_cmd = theta_0 - (K_p e_V + K_i I_V)        (too slow: nose down)
    vertical speed by pitch: theta_cmd = theta_0 + K_p,vs e_hdot + K_i,vs I_hdot
    altitude by pitch:       the vertical-speed hold toward hdot_cmd = clip(K_h e_h, +-hdot_max)
    bank:                    phi_cmd   = target
    heading by bank:         phi_cmd   = clip(K_psi wrap(psi_t - psi), +-phi_max,heading)
    airspeed by thrust:      T_cmd     = T_0 + m (K_p,T e_V + K_i,T I_V)     (a commanded acceleration)

The speed errors are in m/s of the held quantity (a Mach error is multiplied by the speed of sound). The
altitude hold is a cascade, as autopilots' are: the altitude error asks for a climb rate, limited to
``max_vertical_speed_mps``, which the vertical-speed law flies; a large step of altitude then climbs at a
steady rate instead of pitching to the limit. The gains (:class:`HoldGains`) are the same for every aircraft
and model: the airspeed-by-pitch gains are those of the validation's JSBSim autopilot
(``shared/docs/jsbsim-notes.md``, 1 deg/kt and 0.15 deg/(kt s)) in SI; the others were tuned on the
point-mass model for a damped response (the test suite flies each hold: ``tests/test_holds.py``), because
a point mass's attitude answers at once where JSBSim's answers through its pitch dynamics.

The laws are kernels (:mod:`flightsim_cli.core.jit`) that the simulation's compiled loop runs at every step:
a :class:`Controller` is the configuration, turned into numbers (:class:`ControlConstants`) and arrays
(:class:`ControlArrays`: the schedule, the script's channels, the engine's table), and the controller's state
(the inputs, the holds engaged, their references and integrals, the next command) is an array the loop
updates (:func:`start_state`, :func:`advance`). Floats in a fixed order: deterministic to the bit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, NamedTuple

import numpy as np

from flightsim_cli.core.atmosphere import calibrated_airspeed_mps, deviated_state
from flightsim_cli.core.channels import (
    CHANNEL_BANK,
    CHANNEL_PITCH,
    CHANNEL_THROTTLE,
    CHANNEL_THRUST,
    Channel,
    InputChannels,
    channel_table,
    segment_value,
)
from flightsim_cli.core.conversions import DEG_TO_RAD, KT_TO_MPS
from flightsim_cli.core.engine import ThrustTable, table_thrust
from flightsim_cli.core.jit import inlined_kernel, kernel
from flightsim_cli.core.vehicle import ATMOSPHERE_ISA, AirConstants, Aircraft, World, air_constants, density_at

SpeedKind = Literal["true_airspeed", "calibrated_airspeed", "mach"]
PitchQuantity = Literal["true_airspeed", "calibrated_airspeed", "mach", "altitude", "vertical_speed"]
BankQuantity = Literal["bank", "heading"]
SPEED_KINDS: tuple[SpeedKind, ...] = ("true_airspeed", "calibrated_airspeed", "mach")
PITCH_QUANTITIES: tuple[PitchQuantity, ...] = (*SPEED_KINDS, "altitude", "vertical_speed")
BANK_QUANTITIES: tuple[BankQuantity, ...] = ("bank", "heading")
NEEDS_AIR_DATA: tuple[str, ...] = ("calibrated_airspeed", "mach")  # need the standard atmosphere's p and a


@dataclass(frozen=True)
class PitchHold:
    """Hold ``quantity`` with pitch: a speed (m/s; Mach: 1), the altitude above the ground (m) or climb rate (m/s)."""

    quantity: PitchQuantity
    target: float


@dataclass(frozen=True)
class BankHold:
    """Hold the bank angle (rad) or, through the bank, the heading (rad, clockwise from north)."""

    quantity: BankQuantity
    target: float


@dataclass(frozen=True)
class ThrustHold:
    """Hold a speed with thrust: true or calibrated airspeed (m/s) or Mach (1)."""

    quantity: SpeedKind
    target: float


@dataclass(frozen=True)
class HoldCommand:
    """At ``time_s`` (s) engage or retarget the holds given (None: that axis is left as it is)."""

    time_s: float
    pitch: PitchHold | None = None
    bank: BankHold | None = None
    thrust: ThrustHold | None = None


class HoldGains(NamedTuple):
    """Gains and limits of the holds (SI; see the module docstring for the laws they enter)."""

    speed_pitch_p: float = 1.0 * DEG_TO_RAD / KT_TO_MPS  # rad per m/s: 1 deg/kt
    speed_pitch_i: float = 0.15 * DEG_TO_RAD / KT_TO_MPS  # rad per m: 0.15 deg/(kt s)
    vertical_speed_pitch_p: float = 0.01  # rad per m/s of climb-rate error
    vertical_speed_pitch_i: float = 0.004  # rad per m of integrated climb-rate error
    altitude_vertical_speed_p: float = 0.1  # (m/s) per m: the climb rate asked per metre of altitude error
    max_vertical_speed_mps: float = 5.0  # m/s (about 1000 ft/min): the altitude hold's largest climb or sink
    speed_thrust_p: float = 0.5  # 1/s: commanded acceleration (m/s^2) per m/s of speed error
    speed_thrust_i: float = 0.08  # 1/s^2: per m of integrated speed error
    heading_bank_p: float = 1.0  # rad of bank per rad of heading error
    max_heading_bank_rad: float = 25.0 * DEG_TO_RAD  # the heading hold's largest bank
    attitude_time_constant_s: float = 0.5  # s: first-order response of pitch and bank to their commands
    max_pitch_rate_radps: float = 5.0 * DEG_TO_RAD  # rad/s
    max_roll_rate_radps: float = 15.0 * DEG_TO_RAD  # rad/s


# field of HoldGains: unit, meaning (the README's table of gains is written from this)
GAIN_DESCRIPTIONS: dict[str, tuple[str, str]] = {
    "speed_pitch_p": ("rad/(m/s)", "pitch per m/s of airspeed error (1 deg/kt)"),
    "speed_pitch_i": ("rad/m", "pitch per m of integrated airspeed error (0.15 deg/(kt s))"),
    "vertical_speed_pitch_p": ("rad/(m/s)", "pitch per m/s of climb-rate error"),
    "vertical_speed_pitch_i": ("rad/m", "pitch per m of integrated climb-rate error"),
    "altitude_vertical_speed_p": ("1/s", "climb rate asked per m of altitude error (altitude hold)"),
    "max_vertical_speed_mps": ("m/s", "largest climb or sink rate the altitude hold asks for (about 1000 ft/min)"),
    "speed_thrust_p": ("1/s", "commanded acceleration per m/s of airspeed error (thrust = m x it)"),
    "speed_thrust_i": ("1/s^2", "commanded acceleration per m of integrated airspeed error"),
    "heading_bank_p": ("1", "bank per heading error"),
    "max_heading_bank_rad": ("rad", "largest bank the heading hold commands (25 deg)"),
    "attitude_time_constant_s": ("s", "time constant of pitch and bank following their commands"),
    "max_pitch_rate_radps": ("rad/s", "largest pitch rate of a pitch hold (5 deg/s)"),
    "max_roll_rate_radps": ("rad/s", "largest roll rate of a bank hold (15 deg/s)"),
}


class HoldError(ValueError):
    """A hold the flight cannot have (a heading hold in a model that cannot turn, CAS without air data)."""


class AirState(NamedTuple):
    """What the holds read at one instant (SI): altitude, climb rate, airspeeds, Mach, heading, density."""

    height_m: float
    vertical_speed_mps: float
    true_airspeed_mps: float
    calibrated_airspeed_mps: float
    mach: float
    speed_of_sound_mps: float
    heading_rad: float
    density_kgpm3: float


NO_AIR = AirState(math.nan, math.nan, math.nan, math.nan, math.nan, math.nan, math.nan, math.nan)  # not read


@kernel
def air_state(
    air: AirConstants,
    standard_air_data: bool,
    height_m: float,
    vertical_speed_mps: float,
    true_airspeed_mps: float,
    heading_rad: float,
) -> AirState:
    """What the holds read in ``air`` (a world's :class:`~flightsim_cli.core.vehicle.AirConstants`).

    The density is the world's (what the forces and the engine see). Calibrated airspeed and Mach need the
    standard atmosphere's pressure and speed of sound: in a constant density they are NaN (the scenario loader
    refuses holds on them there), unless ``standard_air_data``: then they are measured in the 1976 atmosphere
    at the altitude whatever density the model flies in, as a pitot-static system measures the real air (the
    validation's predictions of the paper's constant-density model hold a calibrated airspeed so).
    """
    sound = cas = standard_density = math.nan
    standard = air.atmosphere == ATMOSPHERE_ISA
    if standard or standard_air_data:
        _, pressure, standard_density, sound = deviated_state(
            air.ground_altitude_m + height_m, air.temperature_deviation_k
        )
        cas = calibrated_airspeed_mps(true_airspeed_mps, pressure, sound)
    density = standard_density if standard else density_at(air, height_m)
    return AirState(
        height_m, vertical_speed_mps, true_airspeed_mps, cas, true_airspeed_mps / sound, sound, heading_rad, density
    )


TRUE_AIRSPEED, CALIBRATED_AIRSPEED, MACH, ALTITUDE, VERTICAL_SPEED = range(5)  # codes of PITCH_QUANTITIES
BANK_ANGLE, HEADING = range(2)  # codes of BANK_QUANTITIES


@kernel
def speed_of(kind: int, air: AirState) -> float:
    """The held speed of ``kind`` (a code of :data:`SPEED_KINDS`: m/s; Mach: 1) in ``air``."""
    if kind == TRUE_AIRSPEED:
        return air.true_airspeed_mps
    if kind == CALIBRATED_AIRSPEED:
        return air.calibrated_airspeed_mps
    return air.mach


@kernel
def speed_error_mps(kind: int, target: float, air: AirState) -> float:
    """Target minus value, in m/s (a Mach error times the speed of sound)."""
    error = target - speed_of(kind, air)
    return error * air.speed_of_sound_mps if kind == MACH else error


@kernel
def wrap_rad(angle_rad: float) -> float:
    """``angle_rad`` wrapped to (-pi, pi]: its IEEE remainder by 2 pi, exact.

    The algorithm of CPython's ``math.remainder`` (``m_remainder``), written out for the compiled loop: the
    remainder of |x| by 2 pi (``%`` is C's exact ``fmod`` for positive operands), taken to the nearer multiple,
    halfway cases to the even one.
    """
    absolute, period = abs(angle_rad), 2.0 * math.pi
    m = absolute % period
    c = period - m
    if m < c:
        r = m
    elif m > c:
        r = -c
    else:
        r = m - 2.0 * ((0.5 * (absolute - m)) % period)
    wrapped = math.copysign(1.0, angle_rad) * r
    return math.pi if wrapped == -math.pi else wrapped


@kernel
def integrate(value: float, error: float, dt_s: float, raises_output: bool, at_high: bool, at_low: bool) -> float:
    """An error's integral ``value`` plus ``error * dt_s``, frozen while its output is saturated in its direction.

    Conditional integration: unless the output is at a limit the error would push it further beyond.
    """
    push_up = (error > 0.0) == raises_output
    if not ((push_up and at_high) or (not push_up and at_low)) or error == 0.0:
        return value + error * dt_s
    return value


@kernel
def follow(value: float, command: float, dt_s: float, time_constant_s: float, max_rate: float) -> float:
    """One step of a first-order response to ``command`` with time constant and rate limit (rad, rad/s)."""
    rate = (command - value) / time_constant_s
    rate = min(max(rate, -max_rate), max_rate)
    step = rate * dt_s
    if abs(step) > abs(command - value):  # never overshoot within a step (dt > time constant)
        step = command - value
    return value + step


class ControlConstants(NamedTuple):
    """A controller's numbers for the kernels: gains, limits (rad, N), the aircraft's mass (kg), the air."""

    gains: HoldGains
    mass_kg: float
    pitch_limit_rad: float
    bank_limit_rad: float
    max_thrust_n: float
    air: AirConstants
    standard_air_data: bool
    engine: bool  # the aircraft has an engine (ControlArrays' engine table)
    throttle: bool  # the thrust is the engine's at the scripted throttle
    active: bool  # any hold or a throttle: the loop reads the air data at every step


class ControlArrays(NamedTuple):
    """A controller's arrays: the schedule (:data:`SCHEDULE_COLUMNS`), the script's channels, the engine's table.

    The channels are :func:`~flightsim_cli.core.channels.channel_table`'s of the thrust, pitch, bank and
    throttle channels; the engine's axes and thrust are :meth:`ThrustTable.arrays` (one point of
    nothing without an engine).
    """

    schedule: np.ndarray
    channel_start_s: np.ndarray
    channel_value: np.ndarray
    channel_slope: np.ndarray
    channel_offsets: np.ndarray
    engine_throttle: np.ndarray
    engine_airspeed: np.ndarray
    engine_density: np.ndarray
    engine_thrust: np.ndarray


# The columns of ControlArrays.schedule: a command a row, an axis's code -1 where the command leaves it.
SCHEDULE_COLUMNS = ("time_s", "pitch", "pitch_target", "bank", "bank_target", "thrust", "thrust_target")
NOT_HELD = -1.0
# The controller's state, an array the compiled loop updates: the next command, each axis's hold (its code or
# NOT_HELD) and target, the pitch and thrust holds' references and integrals, and the inputs (N, rad, rad).
(
    NEXT,
    PITCH_HOLD,
    PITCH_TARGET,
    BANK_HOLD,
    BANK_TARGET,
    THRUST_HOLD,
    THRUST_TARGET,
    PITCH_REFERENCE,
    THRUST_REFERENCE,
    PITCH_INTEGRAL,
    THRUST_INTEGRAL,
    THRUST,
    PITCH,
    BANK,
) = range(14)
STATE_SIZE = 14


@inlined_kernel
def channel_at(e: ControlArrays, which: int, t_s: float) -> float:
    """The script's channel ``which`` (:data:`~flightsim_cli.core.channels.CHANNEL_THRUST`, ...) at ``t_s`` (s)."""
    lo, hi = e.channel_offsets[which], e.channel_offsets[which + 1]
    return segment_value(e.channel_start_s, e.channel_value, e.channel_slope, lo, hi, t_s)


@kernel
def engine_thrust(e: ControlArrays, throttle: float, air: AirState) -> float:
    """The engine's thrust (N) at ``throttle`` and ``air``'s true airspeed and density (:func:`table_thrust`)."""
    return table_thrust(
        e.engine_throttle,
        e.engine_airspeed,
        e.engine_density,
        e.engine_thrust,
        throttle,
        air.true_airspeed_mps,
        air.density_kgpm3,
    )


@kernel
def thrust_limits(k: ControlConstants, e: ControlArrays, air: AirState) -> tuple[float, float]:
    """(least, greatest) thrust (N): the engine's idle and full thrust at ``air``, or 0 and the maximum."""
    if not k.engine:
        return 0.0, k.max_thrust_n
    return engine_thrust(e, e.engine_throttle[0], air), engine_thrust(e, e.engine_throttle[-1], air)


@kernel
def engage(schedule: np.ndarray, h: np.ndarray, time_s: float) -> None:
    """Apply every scheduled command due at ``time_s`` to the state ``h``: new holds take the input as reference."""
    row = int(h[NEXT])
    while row < schedule.shape[0] and schedule[row, 0] <= time_s:
        pitch, bank, thrust = schedule[row, 1], schedule[row, 3], schedule[row, 5]
        if pitch != NOT_HELD:
            if h[PITCH_HOLD] != pitch:
                h[PITCH_REFERENCE], h[PITCH_INTEGRAL] = h[PITCH], 0.0
            h[PITCH_HOLD], h[PITCH_TARGET] = pitch, schedule[row, 2]
        if bank != NOT_HELD:
            h[BANK_HOLD], h[BANK_TARGET] = bank, schedule[row, 4]
        if thrust != NOT_HELD:
            if h[THRUST_HOLD] != thrust:
                h[THRUST_REFERENCE], h[THRUST_INTEGRAL] = h[THRUST], 0.0
            h[THRUST_HOLD], h[THRUST_TARGET] = thrust, schedule[row, 6]
        row += 1
    h[NEXT] = row


@kernel
def altitude_climb_rate_mps(g: HoldGains, target_m: float, height_m: float) -> float:
    """The altitude hold's climb rate (m/s): clip(K_h (h_t - h), +-hdot_max); heights in m."""
    limit = g.max_vertical_speed_mps
    return min(max(g.altitude_vertical_speed_p * (target_m - height_m), -limit), limit)


@kernel
def pitch_command(k: ControlConstants, h: np.ndarray, air: AirState, dt_s: float) -> float:
    """The pitch hold's command (rad), its integral updated in ``h``."""
    g, quantity, reference = k.gains, int(h[PITCH_HOLD]), h[PITCH_REFERENCE]
    at_high = h[PITCH] >= k.pitch_limit_rad
    at_low = h[PITCH] <= -k.pitch_limit_rad
    if quantity in (ALTITUDE, VERTICAL_SPEED):
        target = h[PITCH_TARGET]
        if quantity == ALTITUDE:
            target = altitude_climb_rate_mps(g, h[PITCH_TARGET], air.height_m)
        error = target - air.vertical_speed_mps
        i = integrate(h[PITCH_INTEGRAL], error, dt_s, True, at_high, at_low)
        h[PITCH_INTEGRAL] = i
        return reference + g.vertical_speed_pitch_p * error + g.vertical_speed_pitch_i * i
    error = speed_error_mps(quantity, h[PITCH_TARGET], air)
    i = integrate(h[PITCH_INTEGRAL], error, dt_s, False, at_high, at_low)
    h[PITCH_INTEGRAL] = i
    return reference - (g.speed_pitch_p * error + g.speed_pitch_i * i)


@kernel
def heading_bank_rad(g: HoldGains, target_rad: float, heading_rad: float) -> float:
    """The heading hold's bank (rad): clip(K_psi wrap(psi_t - psi), +-phi_max,heading); headings in rad."""
    command = g.heading_bank_p * wrap_rad(target_rad - heading_rad)
    return min(max(command, -g.max_heading_bank_rad), g.max_heading_bank_rad)


@kernel
def bank_command(k: ControlConstants, h: np.ndarray, air: AirState) -> float:
    """The bank hold's command (rad): the bank held, or the heading hold's bank."""
    if int(h[BANK_HOLD]) == BANK_ANGLE:
        return h[BANK_TARGET]
    return heading_bank_rad(k.gains, h[BANK_TARGET], air.heading_rad)


@kernel
def thrust_command(k: ControlConstants, e: ControlArrays, h: np.ndarray, air: AirState, dt_s: float) -> float:
    """The thrust hold's command (N) within the engine's limits, its integral updated in ``h``."""
    g = k.gains
    low, high = thrust_limits(k, e, air)
    error = speed_error_mps(int(h[THRUST_HOLD]), h[THRUST_TARGET], air)
    i = integrate(h[THRUST_INTEGRAL], error, dt_s, True, h[THRUST] >= high, h[THRUST] <= low)
    h[THRUST_INTEGRAL] = i
    command = h[THRUST_REFERENCE] + k.mass_kg * (g.speed_thrust_p * error + g.speed_thrust_i * i)
    return min(max(command, low), high)


Inputs = tuple[float, float, float]  # thrust N, pitch rad, bank rad


@inlined_kernel
def script_inputs(e: ControlArrays, t_mid_s: float, t1_s: float) -> tuple[Inputs, Inputs]:
    """The script's thrust, pitch and bank at the middle and the end of a step (s): its channels exactly."""
    middle = (
        channel_at(e, CHANNEL_THRUST, t_mid_s),
        channel_at(e, CHANNEL_PITCH, t_mid_s),
        channel_at(e, CHANNEL_BANK, t_mid_s),
    )
    return middle, (
        channel_at(e, CHANNEL_THRUST, t1_s),
        channel_at(e, CHANNEL_PITCH, t1_s),
        channel_at(e, CHANNEL_BANK, t1_s),
    )


@kernel
def advance(
    k: ControlConstants, e: ControlArrays, h: np.ndarray, t0_s: float, t1_s: float, air: AirState
) -> tuple[Inputs, Inputs]:
    """The inputs (thrust N, pitch rad, bank rad) at the middle and the end of the step from t0 to t1 (s).

    ``air`` is the flight at t0 (read only by the holds and the engine). The controller's own inputs move to
    the end values, which ``h`` keeps; free axes take the script's channels at the middle and the end exactly
    (:func:`script_inputs`).
    """
    engage(e.schedule, h, t0_s)
    dt, g = t1_s - t0_s, k.gains
    (thrust_mid, pitch_mid, bank_mid), (thrust1, pitch1, bank1) = script_inputs(e, 0.5 * (t0_s + t1_s), t1_s)
    thrust0, pitch0, bank0 = h[THRUST], h[PITCH], h[BANK]
    if h[PITCH_HOLD] != NOT_HELD:
        command = min(max(pitch_command(k, h, air, dt), -k.pitch_limit_rad), k.pitch_limit_rad)
        pitch1 = follow(pitch0, command, dt, g.attitude_time_constant_s, g.max_pitch_rate_radps)
        pitch_mid = 0.5 * (pitch0 + pitch1)
    if h[BANK_HOLD] != NOT_HELD:
        command = min(max(bank_command(k, h, air), -k.bank_limit_rad), k.bank_limit_rad)
        bank1 = follow(bank0, command, dt, g.attitude_time_constant_s, g.max_roll_rate_radps)
        bank_mid = 0.5 * (bank0 + bank1)
    if h[THRUST_HOLD] != NOT_HELD:
        thrust1 = thrust_command(k, e, h, air, dt)
        thrust_mid = 0.5 * (thrust0 + thrust1)
    elif k.throttle:
        thrust1 = engine_thrust(e, channel_at(e, CHANNEL_THROTTLE, t1_s), air)
        thrust_mid = 0.5 * (thrust0 + thrust1)
    h[THRUST], h[PITCH], h[BANK] = thrust1, pitch1, bank1
    return (thrust_mid, pitch_mid, bank_mid), (thrust1, pitch1, bank1)


def start_state(k: ControlConstants, e: ControlArrays, air: AirState) -> np.ndarray:
    """The controller's state at t = 0: the inputs then (the engine's thrust needs ``air``), the holds due then."""
    h = np.array([0.0, NOT_HELD, math.nan, NOT_HELD, math.nan, NOT_HELD, math.nan, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    if k.throttle:
        h[THRUST] = engine_thrust(e, channel_at(e, CHANNEL_THROTTLE, 0.0), air)
    else:
        h[THRUST] = channel_at(e, CHANNEL_THRUST, 0.0)
    h[PITCH], h[BANK] = channel_at(e, CHANNEL_PITCH, 0.0), channel_at(e, CHANNEL_BANK, 0.0)
    engage(e.schedule, h, 0.0)
    return h


def _schedule_rows(schedule: tuple[HoldCommand, ...]) -> np.ndarray:
    """The schedule as :data:`SCHEDULE_COLUMNS` rows (shape (M, 7))."""
    rows = np.full((len(schedule), len(SCHEDULE_COLUMNS)), math.nan)
    for row, command in zip(rows, schedule, strict=True):
        row[0] = command.time_s
        axes = (
            (command.pitch, PITCH_QUANTITIES),
            (command.bank, BANK_QUANTITIES),
            (command.thrust, SPEED_KINDS),
        )
        for column, (hold, quantities) in zip((1, 3, 5), axes, strict=True):
            row[column] = NOT_HELD if hold is None else quantities.index(hold.quantity)  # type: ignore[arg-type]
            row[column + 1] = math.nan if hold is None else hold.target
    return rows


def control_arrays(
    channels: InputChannels, schedule: tuple[HoldCommand, ...], engine: ThrustTable | None
) -> ControlArrays:
    """The :class:`ControlArrays` of the script's ``channels``, a hold ``schedule`` and an ``engine`` (or None)."""
    throttle = channels.throttle or Channel.constant(math.nan)
    table = channel_table((channels.thrust_n, channels.pitch_rad, channels.bank_rad, throttle))
    none = (np.zeros(1), np.zeros(1), np.zeros(1), np.zeros((1, 1, 1)))
    return ControlArrays(_schedule_rows(schedule), *table, *(none if engine is None else engine.arrays()))


def script_control(channels: InputChannels, air: AirConstants) -> tuple[ControlConstants, ControlArrays]:
    """The constants and arrays of a flight with neither holds nor a throttle: the channels alone fly it."""
    inf = math.inf
    constants = ControlConstants(HoldGains(), math.nan, inf, inf, inf, air, False, False, False, False)
    return constants, control_arrays(channels, (), None)


class Controller:
    """The inputs of one flight, step by step: the script's channels where an axis is free, holds where held.

    ``channels`` are the script's thrust, pitch and bank; their ``throttle`` (with an engine) replaces the
    thrust channel: thrust is then the engine's at the scripted throttle and the flight condition.
    ``schedule`` is the holds' commands in time order. :meth:`program` is what the compiled loop runs.
    """

    def __init__(
        self,
        channels: InputChannels,
        schedule: tuple[HoldCommand, ...],
        aircraft: Aircraft,
        world: World,
        limits: tuple[float, float, float],
        gains: HoldGains | None = None,
        *,
        standard_air_data: bool = False,
    ) -> None:
        self.channels, self.schedule, self.throttle_channel = channels, schedule, channels.throttle
        if self.throttle_channel is not None and aircraft.engine is None:
            raise HoldError("a throttle needs an aircraft with an engine (aircraft.engine)")
        pitch_limit, bank_limit, max_thrust = limits
        self.constants = ControlConstants(
            gains or HoldGains(),
            float(aircraft.mass_kg),
            float(pitch_limit),
            float(bank_limit),
            float(max_thrust),
            air_constants(world),
            standard_air_data,
            aircraft.engine is not None,
            self.throttle_channel is not None,
            self.active,
        )
        self.engine = aircraft.engine

    @property
    def turns_by_heading(self) -> bool:
        """Whether a heading is held through the bank at any time of the flight."""
        return any(c.bank is not None and c.bank.quantity == "heading" for c in self.schedule)

    @property
    def active(self) -> bool:
        """Whether any axis is held or the thrust comes from a throttle (else the channels alone fly)."""
        return bool(self.schedule) or self.throttle_channel is not None

    def program(self) -> tuple[ControlConstants, ControlArrays]:
        """The constants and arrays the compiled loop flies this controller with."""
        return self.constants, control_arrays(self.channels, self.schedule, self.engine)
