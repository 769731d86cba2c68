"""A scenario flown by JSBSim (``model: jsbsim``, ``flightsim run --model jsbsim``), recorded as our models' runs are.

The set-up, the autopilot and the recorder are the validation's (:mod:`flightsim_cli.validation.jsbsim_flight`,
:class:`~flightsim_cli.validation.autopilot.Autopilot`); this module turns the scenario into their inputs:

* **Start**: the scenario's altitude, true airspeed, heading, origin (latitude, longitude) and the aircraft's
  mass (payload on JSBSim's point masses) are JSBSim's initial condition; JSBSim trims at the flight-path
  angle and bank of the scenario's ``initial.trim`` (found by the loader's trim of the aircraft's polar), or
  of its initial state without one: straight (``do_trim(1)``, a climb at ``ic/gamma-deg``) or a steady turn.
* **Script**: the scenario's commands are compiled into channels (:meth:`Scenario.inputs`) that start from
  JSBSim's trim: its pitch, bank and thrust (or throttle). Pitch and roll rates become attitude targets
  integrated in time (within ``controls.limits``) that the autopilot holds; from the first thrust command on,
  the commanded thrust (N) is turned into JSBSim's throttle through the aircraft's thrust table
  (:meth:`~flightsim_cli.core.engine.ThrustTable.throttle_for`, JSBSim's own steady-state thrust sampled by
  ``flightsim calibrate``) at the current true airspeed and density; throttle commands are JSBSim's throttle.
  Before the first thrust command the throttle stays at the trim's.
* **Holds** are the autopilot's modes: pitch holding an airspeed (true, calibrated; Mach as the true airspeed
  of that Mach) or a climb rate; the altitude as our holds fly it, by the climb rate
  :func:`~flightsim_cli.core.holds.altitude_climb_rate_mps` asks for (a distant altitude is climbed to at the
  hold's largest climb rate); thrust holding an airspeed by throttle; bank holding an angle, or a heading
  through :func:`~flightsim_cli.core.holds.heading_bank_rad` (our holds' law). Each loop reads its own kind of
  airspeed. The pitch the holds ask for is limited by ``controls.limits.pitch``, as in our models.
* **Wind**: the scenario's (mean, shear, the same turbulence series as our models) is JSBSim's wind, set before
  every step from the wind at the step's start (:func:`~flightsim_cli.validation.jsbsim_flight.set_wind`);
  JSBSim is trimmed in still air and moved into the wind at t = 0 through the same air
  (:func:`~flightsim_cli.validation.jsbsim_flight.start_in_wind`).
* **Not flown, and said so**: an attitude the aircraft does not follow (pitch more than
  :data:`PITCH_WARNING_DEG` or bank more than :data:`BANK_WARNING_DEG` off its target for
  :data:`WARNING_AFTER_S`); a thrust beyond the engine's; a held climb rate JSBSim stays more than
  :data:`CLIMB_RATE_WARNING_MPS` from for :data:`CLIMB_RATE_WARNING_AFTER_S` (a climb beyond the aircraft's,
  the pitch at its limit; an altitude hold only while it asks for its largest climb rate, not while it
  captures); an initial pitch, thrust or throttle given without ``initial.trim`` that JSBSim's trim replaces
  (:func:`start_not_flown`). Each is a ``warning`` event in the log (``/events``) and a line under the run's
  summary.

JSBSim steps at the scenario's ``dt`` (``fdm.set_dt``); every ``log_every_steps``-th step is recorded.
"""

from __future__ import annotations

import math
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TypeVar

import jsbsim
import numpy as np

from flightsim_cli.core.channels import InputChannels
from flightsim_cli.core.controls import KeyPress, RampThrottle, RampThrust, SetThrottle, SetThrust
from flightsim_cli.core.conversions import (
    DEG_TO_RAD,
    FPS_TO_MPS,
    FT_TO_M,
    KT_TO_MPS,
    LB_TO_KG,
    SLUG_PER_FT3_TO_KG_PER_M3,
)
from flightsim_cli.core.holds import (
    BankHold,
    HoldGains,
    PitchHold,
    ThrustHold,
    altitude_climb_rate_mps,
    heading_bank_rad,
)
from flightsim_cli.core.simulation import SimulationDivergedError, SimulationResult, step_count
from flightsim_cli.core.trajectory import Event
from flightsim_cli.core.wind import WindFn
from flightsim_cli.scenario import Scenario
from flightsim_cli.validation.autopilot import Autopilot, Sensors, Targets, Trim
from flightsim_cli.validation.cases import Start
from flightsim_cli.validation.jsbsim_flight import (
    FlightLostError,
    JsbsimError,
    MessageLog,
    TrimFailedError,
    TrimPoint,
    WeightError,
    apply,
    build_trajectory,
    check_flying,
    engine_count,
    new_fdm,
    prepare,
    quiet_jsbsim,
    record_row,
    sensors,
    set_wind,
    start_in_wind,
)
from flightsim_cli.yaml_source import ConfigError, Document, FieldPath, format_path

PITCH_WARNING_DEG = 3.0  # deg: a pitch attitude this far from its target for WARNING_AFTER_S is not flown
BANK_WARNING_DEG = 5.0  # deg: likewise for the bank (a roll rate beyond the aircraft's)
WARNING_AFTER_S = 1.0  # s: how long an attitude may lag its target before it is reported
THRUST_WARNING_FRACTION = 0.01  # a thrust more than 1% above the engine's full thrust here is reported
CLIMB_RATE_WARNING_MPS = 1.0  # m/s (about 200 ft/min): a held climb rate missed by more than this ...
CLIMB_RATE_WARNING_AFTER_S = 20.0  # s: ... for this long is reported (a climb or a capture takes seconds)
START_PITCH_DEG = 0.5  # deg: an initial pitch this far from JSBSim's trim is reported as not flown
START_THRUST_FRACTION = 0.05  # likewise an initial thrust 5% off the trim's
START_THROTTLE = 0.05  # and an initial throttle 0.05 off
STRAIGHT_BANK_RAD = 1e-9  # rad: a bank below this trims straight (do_trim(1)), above it a steady turn

T = TypeVar("T")


class ScenarioRefusedError(JsbsimError):
    """The scenario cannot be flown by JSBSim as it is (bad input: exit 2); ``str()`` is one line.

    ``field``: the scenario's field to blame (its line is where the problem is reported).
    """

    def __init__(self, field: FieldPath, message: str) -> None:
        super().__init__(message)
        self.field = field


@dataclass(frozen=True)
class JsbsimRun:
    """A scenario flown by JSBSim: the result (as our models' runs), its warnings and JSBSim's trim."""

    result: SimulationResult
    warnings: tuple[Event, ...]
    trim: TrimPoint


def start_of(scenario: Scenario) -> Start:
    """JSBSim's start condition of ``scenario`` (SI): MSL altitude, true airspeed, the mass as payload.

    An aircraft without a mass (``aircraft: {jsbsim: NAME}``) flies at JSBSim's weight as loaded.
    """
    initial = scenario.initial
    return Start(
        altitude_m=scenario.origin.altitude_m + initial.height_m,
        airspeed_mps=math.hypot(initial.speed_mps, initial.vertical_speed_mps),
        airspeed_kind="true",
        weight_kg=mass if math.isfinite(mass := scenario.aircraft.mass_kg) else None,  # None: JSBSim's as loaded
        loading="payload",
        payload_stations=None,
        heading_rad=initial.heading_rad,
        latitude_deg=scenario.origin.latitude_deg,
        longitude_deg=scenario.origin.longitude_deg,
    )


def trim_angles(scenario: Scenario) -> tuple[float, float]:
    """The flight-path angle and bank (rad) JSBSim trims at: the loader's trim's, else the initial state's."""
    if scenario.trim is not None:
        return scenario.trim.flight_path_rad, scenario.trim.bank_rad
    initial = scenario.initial
    return math.atan2(initial.vertical_speed_mps, initial.speed_mps), initial.bank_rad


def refused_problem(error: ScenarioRefusedError, document: Document) -> ConfigError:
    """``error`` as a problem of the scenario's file ``document``: ``FILE:LINE: FIELD: model jsbsim: ...``."""
    field = error.field
    return ConfigError(str(document.path), document.line(field), format_path(field), f"model jsbsim: {error}")


def check_scenario(scenario: Scenario) -> None:
    """Set JSBSim up and trim it as :func:`fly_scenario` will (milliseconds); :class:`ScenarioRefusedError` if not."""
    _with_jsbsim(scenario, lambda _fdm, _point, _wind: None)


def _with_jsbsim(scenario: Scenario, body: Callable[[jsbsim.FGFDMExec, TrimPoint, WindFn | None], T]) -> T:
    """``body(fdm, trim, wind)`` on a JSBSim set up and trimmed for ``scenario``, quiet, in a temporary folder.

    ``wind``: the scenario's wind (:func:`wind_function`; None in still air), its turbulence generated once.
    """
    with tempfile.TemporaryDirectory(prefix="flightsim-jsbsim-") as folder, quiet_jsbsim() as log:
        try:
            fdm = new_fdm(scenario.jsbsim_aircraft, Path(folder))
        except JsbsimError as error:  # the loader checks the name against the shipped ones: a broken aircraft
            raise ScenarioRefusedError(("aircraft", "jsbsim"), str(error)) from error
        wind = wind_function(scenario)
        result = body(fdm, _prepare(fdm, scenario, log, wind), wind)
        del fdm  # JSBSim's destructors may print too: inside the quiet block
    return result


def _prepare(fdm: jsbsim.FGFDMExec, scenario: Scenario, log: MessageLog, wind: WindFn | None) -> TrimPoint:
    """JSBSim set up, trimmed in still air and, in a wind, moved into the wind at t = 0 (:func:`start_in_wind`)."""
    fdm.set_dt(scenario.dt_s)
    fdm["ic/terrain-elevation-ft"] = scenario.origin.altitude_m / FT_TO_M  # the ground, for contact
    flight_path, bank = trim_angles(scenario)
    try:
        point = prepare(fdm, start_of(scenario), bank if abs(bank) > STRAIGHT_BANK_RAD else 0.0, log, flight_path)
        if wind is not None:
            start_in_wind(fdm, *wind(0.0, 0.0, 0.0, scenario.initial.height_m))
    except TrimFailedError as error:
        raise ScenarioRefusedError(
            ("initial", "trim") if scenario.trim is not None else ("initial",), str(error)
        ) from error
    except WeightError as error:  # the mass given: JSBSim's weight as loaded is known once it is loaded
        raise ScenarioRefusedError(("aircraft", "mass"), f"JSBSim {error.in_unit('kg', LB_TO_KG)}") from error
    except JsbsimError as error:
        raise ScenarioRefusedError(("initial",), f"the start condition: {error}") from error
    return point


def wind_function(scenario: Scenario) -> WindFn | None:
    """The scenario's wind w(t, x, y, z) (m/s, ENU; its turbulence series generated), None in still air."""
    wind = scenario.world.wind
    return None if wind.is_calm else wind.with_gusts().function()


def fly_scenario(scenario: Scenario) -> JsbsimRun:
    """Fly ``scenario`` with JSBSim; raises :class:`ScenarioRefusedError` (bad input) or ``SimulationDivergedError``."""

    def flown(
        fdm: jsbsim.FGFDMExec, point: TrimPoint, wind: WindFn | None
    ) -> tuple[np.ndarray, str, int, tuple[Event, ...], TrimPoint]:
        flight = _Flight(fdm, scenario, point, wind)
        rows, termination, steps = flight.fly()
        return rows, termination, steps, tuple(flight.warnings), point

    rows, termination, steps, warnings, point = _with_jsbsim(scenario, flown)
    origin = scenario.origin
    trajectory = build_trajectory(rows, origin.latitude_deg, origin.longitude_deg, origin.altitude_m)
    return JsbsimRun(SimulationResult(trajectory, termination, steps), warnings, point)  # type: ignore[arg-type]


def start_not_flown(scenario: Scenario, point: TrimPoint) -> str | None:
    """A warning's text if the scenario's own start (no ``initial.trim``) is not JSBSim's trim, else None.

    JSBSim always starts trimmed (a six-degree-of-freedom aircraft at an arbitrary attitude and thrust has no
    control positions to start from): an initial pitch, thrust or throttle the scenario gives is our models'
    start, and is said to be replaced where it is off JSBSim's trim by more than :data:`START_PITCH_DEG`,
    :data:`START_THRUST_FRACTION` or :data:`START_THROTTLE`.
    """
    initial = scenario.initial
    given = initial.pitch_rad != 0.0 or scenario.initial_thrust_n != 0.0 or scenario.initial_throttle is not None
    if scenario.trim is not None or not given:
        return None
    pitch_off = abs(initial.pitch_rad - point.pitch_rad) > START_PITCH_DEG * DEG_TO_RAD
    if scenario.initial_throttle is not None:
        power_off = abs(scenario.initial_throttle - point.throttle) > START_THROTTLE
        ours, jsbsim = f"throttle {scenario.initial_throttle:.2f}", f"throttle {point.throttle:.2f}"
    else:
        power_off = abs(scenario.initial_thrust_n - point.thrust_n) > START_THRUST_FRACTION * point.thrust_n
        ours, jsbsim = f"thrust {scenario.initial_thrust_n:.0f} N", f"thrust {point.thrust_n:.0f} N"
    if not (pitch_off or power_off):
        return None
    return (
        f"initial pitch {initial.pitch_rad / DEG_TO_RAD:.2f} deg, {ours} not flown: JSBSim starts from its trim, "
        f"pitch {point.pitch_rad / DEG_TO_RAD:.2f} deg, {jsbsim}"
    )


def first_thrust_command_s(scenario: Scenario) -> float:
    """When the script first commands thrust or throttle (s; infinity if never): the trim's throttle until then."""
    times = [
        c.time_s
        for c in scenario.commands
        if isinstance(c, SetThrust | RampThrust | SetThrottle | RampThrottle)
        or (isinstance(c, KeyPress) and c.key in "WS")
    ]
    return min(times, default=math.inf)


def _airspeed_property(hold: PitchHold | ThrustHold | None) -> str:
    """The JSBSim airspeed a loop holding ``hold`` reads: calibrated for a calibrated airspeed, else true."""
    held = hold is not None and hold.quantity == "calibrated_airspeed"
    return "velocities/vc-kts" if held else "velocities/vtrue-kts"


class _Warnings:
    """Warning events, one when a condition starts (after it lasted ``after_s``), again only after it ended."""

    def __init__(self) -> None:
        self.events: list[Event] = []
        self._since: dict[str, float] = {}
        self._said: set[str] = set()

    def note(self, key: str, time_s: float, condition: bool, text: str, after_s: float = 0.0) -> None:
        """Record that ``condition`` holds (or not) at ``time_s``; warn with ``text`` once it lasted ``after_s``."""
        if not condition:
            self._since.pop(key, None)
            self._said.discard(key)
            return
        since = self._since.setdefault(key, time_s)
        if key not in self._said and time_s - since >= after_s:
            self._said.add(key)
            self.events.append(Event(time_s, "warning", text))


class _Flight:
    """The closed loop of one scenario: targets from the script and the holds, the autopilot, JSBSim, the record."""

    def __init__(self, fdm: jsbsim.FGFDMExec, scenario: Scenario, point: TrimPoint, wind: WindFn | None) -> None:
        self.fdm, self.scenario, self.point = fdm, scenario, point
        self.engines = engine_count(fdm)
        by_throttle = scenario.initial_throttle is not None
        flown = replace(
            scenario,
            initial_thrust_n=point.thrust_n,
            initial_throttle=point.throttle if by_throttle else None,
            initial=replace(scenario.initial, pitch_rad=point.pitch_rad, bank_rad=point.bank_rad),
        )
        self.inputs: InputChannels = flown.inputs()
        self.thrust_from_s = first_thrust_command_s(scenario)
        trim = Trim(
            point.pitch_rad / DEG_TO_RAD, fdm["fcs/aileron-cmd-norm"], fdm["fcs/rudder-cmd-norm"], point.throttle
        )
        self.alerts = _Warnings()
        start = start_not_flown(scenario, point)
        if start is not None:
            self.alerts.events.append(Event(0.0, "warning", start))
        self.gains = HoldGains()  # our holds' laws, where the autopilot flies them (heading, altitude)
        self.holds = sorted(scenario.holds, key=lambda h: h.time_s)
        self.pilot = Autopilot(self._targets(0.0, None), trim)
        self.wind = wind

    @property
    def warnings(self) -> list[Event]:
        """The warning events so far, in time order."""
        return self.alerts.events

    def held(self, time_s: float) -> tuple[PitchHold | None, BankHold | None, ThrustHold | None]:
        """The hold engaged on each axis at ``time_s`` (the latest command that set it; None: the script flies it)."""
        pitch = bank = thrust = None
        for hold in self.holds:
            if hold.time_s > time_s:
                break
            pitch, bank, thrust = hold.pitch or pitch, hold.bank or bank, hold.thrust or thrust
        return pitch, bank, thrust

    def _speed_kt(self, kind: str, target: float) -> float:
        """A held speed's target in knots of the autopilot's airspeed: Mach as the true airspeed of that Mach."""
        if kind == "mach":
            return target * self.fdm["atmosphere/a-fps"] * FPS_TO_MPS / KT_TO_MPS
        return target / KT_TO_MPS

    def sense(self, time_s: float) -> Sensors:
        """The autopilot's inputs: each airspeed loop reads the kind it holds (calibrated or true)."""
        pitch, _, thrust = self.held(time_s)
        sensed = sensors(self.fdm, _airspeed_property(pitch))
        if thrust is None or _airspeed_property(thrust) == _airspeed_property(pitch):
            return sensed
        return replace(sensed, throttle_airspeed_kt=self.fdm[_airspeed_property(thrust)])

    def _targets(self, time_s: float, sensed: Sensors | None) -> Targets:
        """The autopilot's targets at ``time_s``: the script's attitudes and thrust, or the holds engaged."""
        pitch_hold, bank_hold, thrust_hold = self.held(time_s)
        pitch_deg: float | None = float(self.inputs.pitch_rad(time_s)) / DEG_TO_RAD
        airspeed_kt = self.point.true_airspeed_mps / KT_TO_MPS
        climb_fps = None
        if pitch_hold is not None and pitch_hold.quantity in ("altitude", "vertical_speed"):
            pitch_deg, climb_fps = None, self._climb_rate_mps(pitch_hold) / FPS_TO_MPS
        elif pitch_hold is not None:
            pitch_deg, airspeed_kt = None, self._speed_kt(pitch_hold.quantity, pitch_hold.target)
        bank_deg = float(self.inputs.bank_rad(time_s)) / DEG_TO_RAD
        if bank_hold is not None and bank_hold.quantity == "bank":
            bank_deg = bank_hold.target / DEG_TO_RAD
        elif bank_hold is not None:
            heading = self.fdm["attitude/psi-rad"]
            bank_deg = heading_bank_rad(self.gains, bank_hold.target, heading) / DEG_TO_RAD
        throttle_speed = None
        if thrust_hold is not None:
            throttle_speed = self._speed_kt(thrust_hold.quantity, thrust_hold.target)
        return Targets(
            bank_deg=bank_deg,
            airspeed_kt=airspeed_kt,
            altitude_ft=None,  # an altitude hold is flown as the climb rate our holds' law asks for
            throttle=self._throttle(time_s, sensed),
            pitch_deg=pitch_deg,
            throttle_airspeed_kt=throttle_speed,
            vertical_speed_fps=climb_fps,
            pitch_limit_deg=self.scenario.limits.pitch_limit_rad / DEG_TO_RAD,
        )

    def _steady_climb_rate(self, time_s: float, asked_mps: float) -> bool:
        """Whether the pitch holds a steady climb rate: a vertical-speed hold, or an altitude hold at its largest.

        (An altitude hold capturing its altitude asks for a climb rate that falls as it nears; JSBSim, as our
        models, lags it there by design, which is not a climb the aircraft cannot fly.)
        """
        pitch, _, _ = self.held(time_s)
        return pitch is None or pitch.quantity != "altitude" or abs(asked_mps) >= self.gains.max_vertical_speed_mps

    def _climb_rate_mps(self, hold: PitchHold) -> float:
        """The climb rate (m/s) a vertical-speed hold holds, or an altitude hold asks for (our holds' law)."""
        if hold.quantity == "vertical_speed":
            return hold.target
        return altitude_climb_rate_mps(self.gains, hold.target, self.height_m())

    def height_m(self) -> float:
        """JSBSim's height above the scenario's ground (m): what our models' altitude and holds mean."""
        return self.fdm["position/h-sl-ft"] * FT_TO_M - self.scenario.origin.altitude_m

    def _throttle(self, time_s: float, sensed: Sensors | None) -> float:
        """The scripted throttle: the trim's before the first thrust command, then the command's (or the thrust's)."""
        if time_s < self.thrust_from_s or sensed is None:
            return self.point.throttle
        if self.inputs.throttle is not None:
            return float(self.inputs.throttle(time_s))
        engine = self.scenario.aircraft.engine
        assert engine is not None  # the loader refuses thrust commands without an engine for model jsbsim
        thrust_n = float(self.inputs.thrust_n(time_s))
        airspeed = self.fdm["velocities/vtrue-fps"] * FPS_TO_MPS
        density = self.fdm["atmosphere/rho-slugs_ft3"] * SLUG_PER_FT3_TO_KG_PER_M3
        full = engine.thrust(engine.max_throttle, airspeed, density)
        self.alerts.note(
            "thrust",
            time_s,
            thrust_n > full * (1.0 + THRUST_WARNING_FRACTION),
            f"thrust {thrust_n:.0f} N not flown: the engine gives at most {full:.0f} N here (full throttle)",
        )
        return engine.throttle_for(thrust_n, airspeed, density)

    def _check(self, time_s: float, targets: Targets, sensed: Sensors) -> None:
        """Warn about what the autopilot is not flying (see the module docstring)."""
        if targets.vertical_speed_fps is not None:
            asked_mps = targets.vertical_speed_fps * FPS_TO_MPS
            error_mps = asked_mps - sensed.vertical_speed_fps * FPS_TO_MPS
            self.alerts.note(
                "climb_rate",
                time_s,
                abs(error_mps) > CLIMB_RATE_WARNING_MPS and self._steady_climb_rate(time_s, asked_mps),
                f"climb rate {asked_mps:.1f} m/s not held: JSBSim's is "
                f"{sensed.vertical_speed_fps * FPS_TO_MPS:.1f} m/s (pitch {sensed.pitch_deg:.1f} deg)",
                CLIMB_RATE_WARNING_AFTER_S,
            )
        if targets.pitch_deg is not None:
            error = targets.pitch_deg - sensed.pitch_deg
            self.alerts.note(
                "pitch",
                time_s,
                abs(error) > PITCH_WARNING_DEG,
                f"pitch {targets.pitch_deg:.1f} deg not held: JSBSim's is {sensed.pitch_deg:.1f} deg",
                WARNING_AFTER_S,
            )
        error = targets.bank_deg - sensed.bank_deg
        self.alerts.note(
            "bank",
            time_s,
            abs(error) > BANK_WARNING_DEG,
            f"bank {targets.bank_deg:.1f} deg not reached: JSBSim's is {sensed.bank_deg:.1f} deg (a roll rate beyond "
            "what the autopilot flies)",
            WARNING_AFTER_S,
        )

    def fly(self) -> tuple[np.ndarray, str, int]:
        """The raw record (every logged step, the first and the last), why it ended, and the steps flown."""
        scenario, fdm = self.scenario, self.fdm
        dt = scenario.dt_s
        steps = step_count(scenario.duration_s, dt)
        every = scenario.log_every_steps
        rows = [record_row(fdm, self.engines)]
        termination = "duration"
        n = 0
        while n < steps:
            time_s = n * dt
            sensed = self.sense(time_s)
            targets = self._targets(time_s, sensed)
            self._check(time_s, targets, sensed)
            self.pilot.targets = targets
            apply(fdm, self.pilot.step(sensed, dt), self.engines, throttle=True)
            if self.wind is not None:  # the scenario's wind where the aircraft is, held over the step
                set_wind(fdm, *self.wind(time_s, 0.0, 0.0, self.height_m()))
            fdm.run()
            n += 1
            row = record_row(fdm, self.engines)
            try:
                check_flying(fdm, np.asarray(row), rows[-1][0])
            except FlightLostError as error:
                if not np.isfinite(row).all():
                    raise SimulationDivergedError(time_s, {"JSBSim": math.nan}) from error
                rows.append(row)
                termination = "ground_contact"
                break
            if n % every == 0 or n == steps:
                rows.append(row)
        return np.array(rows), termination, n
