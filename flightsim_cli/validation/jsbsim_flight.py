"""Flying a validation case with JSBSim's six-degree-of-freedom model, recorded as a flightsim Trajectory.

Set-up, in this order (``shared/docs/jsbsim-notes.md`` has the measured facts behind each step):

1. ``FGFDMExec(None)`` with the aircraft shipped in the jsbsim package, debug level 0, output files into a
   temporary folder, input sockets disabled (the 737 would open TCP/UDP ports otherwise).
2. The start condition: latitude and longitude *first*, then altitude, airspeed, heading and bank. (Measured
   here: setting ``ic/lat-geod-deg`` after ``ic/vc-kts`` silently turns 95 KCAS into 99.3 KCAS.)
3. The weight (payload on point masses, or fuel), checked against the case's to 0.5 lb after ``run_ic``.
4. Engines running, fuel frozen (our models have a constant mass), then trim: ``do_trim(1)`` straight and
   level for a climb, ``do_trim(5)`` a steady turn at the bank for a level turn. JSBSim prints its trim
   messages on the C stdout, so file descriptor 1 is redirected around the trim and the text kept for the
   error message when it fails.
5. The manoeuvre, closed loop, with :class:`flightsim_cli.validation.autopilot.Autopilot`, one autopilot step per JSBSim
   step; every step is recorded. A non-finite state or ground contact ends the flight with an error.

The recording becomes a :class:`~flightsim_cli.core.trajectory.Trajectory` with flightsim's columns, SI:

* position: east and north (m) of the start in the local ENU frame of the WGS 84 point below the start at
  sea level (``pymap3d.geodetic2enu`` of ``position/lat-geod-deg``, ``position/long-gc-deg``,
  ``position/geod-alt-ft``); ``altitude_m`` is ``position/h-sl-ft``: the height above the (sea-level)
  ground, which is what our flat-world altitude means (the tangent plane's "up" would fall below it by
  d^2/(2 R), 8 m after 10 km);
* velocity: ``velocities/v-east-fps``, ``v-north-fps``, ``-v-down-fps`` (Earth-relative, local frame);
* attitude: pitch ``attitude/theta-rad``, bank ``attitude/phi-rad``, heading ``attitude/psi-rad``; track from
  the velocity; flight path ``flight-path/gamma-rad``; angle of attack ``aero/alpha-rad``; pitch and roll
  rates are the Euler-angle rates ``velocities/thetadot-rad_sec`` and ``velocities/phidot-rad_sec``
  (what our columns mean: the rate of change of pitch and bank), not the body rates q and p;
* forces: thrust = sum of ``propulsion/engine[i]/thrust-lbs``; lift ``forces/fwz-aero-lbs`` and drag
  ``forces/fwx-aero-lbs`` (wind axes); weight = mass x effective gravity (:func:`effective_gravity_mps2`);
  ``f_vertical``/``f_forward``/``f_side`` are the resultant force (aero + propulsion
  ``forces/fb[xyz]-total-lbs`` rotated from body to local axes with the Euler angles, plus the weight)
  along world up, the horizontal heading and the right-hand horizontal; ``load_factor`` = lift / weight;
* accelerations: the recorded velocities differentiated in time (``numpy.gradient``, second order). They
  differ from the resultant / mass by the Coriolis acceleration 2 Omega x v (at most 2 Omega V, 0.1% of g
  at 70 m/s), which our flat-world models do not have;
* density ``atmosphere/rho-slugs_ft3``.
"""

from __future__ import annotations

import contextlib
import ctypes
import math
import os
import sys
import tempfile
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from types import MappingProxyType

os.environ["JSBSIM_DEBUG"] = "0"  # before the first FGFDMExec, or JSBSim prints its banner on stdout

import jsbsim
import numpy as np
import pymap3d

from flightsim_cli.core.conversions import (
    DEG_TO_RAD,
    EARTH_ROTATION_RADPS,
    FPS_TO_MPS,
    FT_TO_M,
    KT_TO_MPS,
    LB_TO_KG,
    LBF_TO_N,
    SLUG_PER_FT3_TO_KG_PER_M3,
    SLUG_TO_KG,
    SQFT_TO_M2,
)
from flightsim_cli.core.trajectory import COLUMN_NAMES, Trajectory
from flightsim_cli.scenario import shipped_jsbsim_aircraft
from flightsim_cli.validation.autopilot import Autopilot, Commands, Sensors, Targets, Trim
from flightsim_cli.validation.cases import POINT_MASS_PROPERTY, Case, Manoeuvre, Start
from flightsim_cli.validation.figures import window_mask

TRIM_STRAIGHT = 1  # do_trim mode: full longitudinal + lateral trim, straight flight (FGTrim tFull)
TRIM_TURN = 5  # do_trim mode: steady turn at ic/phi-deg (FGTrim tTurn)
WEIGHT_TOLERANCE_LB = 0.5  # lb: how closely JSBSim's inertia/weight-lbs must reach the case's weight
START_TOLERANCE = 1e-6  # relative: how closely JSBSim must take the start altitude and airspeed
MAX_NEGATIVE_FUEL_LB = 1e-6  # lb: rounding allowance when fuel is scaled to zero


class JsbsimError(Exception):
    """A JSBSim flight that could not be flown; ``str()`` is one line saying what went wrong and where."""


class SetupError(JsbsimError):
    """JSBSim could not be set up as the case asks (weight out of reach, start condition not taken...)."""


class WeightError(SetupError):
    """The case's weight cannot be loaded on the aircraft; ``str()`` in lb, :meth:`in_unit` in another unit.

    ``template`` names the weights (lb) of ``weights_lb`` as ``{name}`` fields, each written with its unit.
    """

    def __init__(self, template: str, **weights_lb: float) -> None:
        self.template, self.weights_lb = template, weights_lb
        super().__init__(self.in_unit("lb", 1.0))

    def in_unit(self, unit: str, per_lb: float) -> str:
        """The message with each weight in ``unit``, ``per_lb`` of them a pound (kg: :data:`LB_TO_KG`)."""
        return self.template.format(**{k: f"{v * per_lb:.1f} {unit}" for k, v in self.weights_lb.items()})


class TrimFailedError(JsbsimError):
    """JSBSim's trim did not converge at the case's start condition."""


class FlightLostError(JsbsimError):
    """JSBSim's state became non-finite or the aircraft reached the ground during the manoeuvre."""


def jsbsim_version() -> str:
    """The version of the jsbsim package (``1.3.3``)."""
    return str(getattr(jsbsim, "__version__", "unknown"))


@lru_cache(maxsize=1)
def aircraft_names() -> list[str]:
    """The aircraft shipped in the jsbsim package (folders ``aircraft/NAME/NAME.xml``), sorted."""
    return shipped_jsbsim_aircraft(Path(jsbsim.get_default_root_dir()) / "aircraft")


# --- quiet JSBSim ------------------------------------------------------------------------------------------


class MessageLog(jsbsim.FGLogger):
    """A JSBSim logger that keeps every message (JSBSim 1.3 routes its console messages through one).

    JSBSim's default logger prints to Python's ``sys.stdout`` (measured: the steady-turn trim prints
    "1.1547, 0.11143", a failed trim "Sorry, udot doesn't appear to be trimmable"). This one collects
    them instead, so that none reaches the user and a failed trim can say what JSBSim said.
    """

    def __init__(self) -> None:
        super().__init__()
        self.messages: list[str] = []
        self._parts: list[str] = []

    def set_level(self, level: jsbsim.LogLevel) -> None:  # noqa: ARG002 - JSBSim's interface
        """A new message starts."""
        self._parts = []

    def file_location(self, filename: str, line: int) -> None:
        """Where in an XML file the message is about (not kept)."""

    def message(self, message: str) -> None:
        """Part of the current message's text."""
        self._parts.append(message)

    def format(self, format: jsbsim.LogFormat) -> None:
        """A formatting hint (colours; ignored)."""

    def flush(self) -> None:
        """The current message is complete."""
        text = "".join(self._parts).strip()
        if text:
            self.messages.append(text)
        self._parts = []


@contextlib.contextmanager
def captured_stdout() -> Iterator[list[str]]:
    """Send file descriptor 1 (C and C++ stdout) to a temporary file for the block.

    For anything JSBSim writes past its logger (measured: nothing at debug level 0, but at JSBSIM_DEBUG=2
    its constructors and destructors print straight to std::cout). Yields a list that receives the
    captured text when the block ends. Python's ``sys.stdout`` is flushed first and C's stdio buffers
    after, so nothing printed before or inside the block is misplaced.
    """
    captured: list[str] = []
    sys.stdout.flush()
    libc = ctypes.CDLL(None)
    saved = os.dup(1)
    with tempfile.TemporaryFile(mode="w+b") as sink:
        os.dup2(sink.fileno(), 1)
        try:
            yield captured
        finally:
            libc.fflush(None)
            os.dup2(saved, 1)
            os.close(saved)
            sink.seek(0)
            captured.append(sink.read().decode("utf-8", errors="replace"))


@contextlib.contextmanager
def quiet_jsbsim() -> Iterator[MessageLog]:
    """JSBSim's messages into a :class:`MessageLog` and its stray output off stdout, for the block."""
    log = MessageLog()
    previous = jsbsim.get_logger()
    jsbsim.set_logger(log)
    try:
        with captured_stdout() as stray:
            yield log
    finally:
        jsbsim.set_logger(previous)
    log.messages += [text.strip() for text in stray if text.strip()]


def new_fdm(aircraft: str, output_dir: Path) -> jsbsim.FGFDMExec:
    """A JSBSim instance with ``aircraft`` loaded from the package, writing only into ``output_dir``.

    Call it inside :func:`quiet_jsbsim`.
    """
    fdm = jsbsim.FGFDMExec(None)
    fdm.set_debug_level(0)
    fdm.set_output_path(str(output_dir))
    if not fdm.load_model(aircraft):
        raise SetupError(f"JSBSim could not load the aircraft {aircraft!r}")
    fdm.disable_input()
    return fdm


# --- set-up ------------------------------------------------------------------------------------------------


def engine_count(fdm: jsbsim.FGFDMExec) -> int:
    """Number of engines of the loaded aircraft."""
    return int(fdm.get_propulsion().get_num_engines())


def _indices(fdm: jsbsim.FGFDMExec, pattern: str) -> list[int]:
    """The indices i for which the property ``pattern.format(i)`` exists (point masses, tanks)."""
    indices = []
    for i in range(1000):
        if not fdm.get_property_manager().hasNode(pattern.format(i)):
            break
        indices.append(i)
    return indices


def set_start(fdm: jsbsim.FGFDMExec, start: Start, bank_rad: float, flight_path_rad: float = 0.0) -> None:
    """Write the start condition to JSBSim's ``ic/`` properties, latitude and longitude first (angles in rad)."""
    fdm["ic/lat-geod-deg"] = start.latitude_deg
    fdm["ic/long-gc-deg"] = start.longitude_deg
    fdm["ic/h-sl-ft"] = start.altitude_m / FT_TO_M
    airspeed_kt = start.airspeed_mps / KT_TO_MPS
    fdm["ic/vc-kts" if start.airspeed_kind == "calibrated" else "ic/vt-kts"] = airspeed_kt
    fdm["ic/psi-true-deg"] = start.heading_rad / DEG_TO_RAD
    fdm["ic/phi-deg"] = bank_rad / DEG_TO_RAD
    fdm["ic/gamma-deg"] = flight_path_rad / DEG_TO_RAD


def _run_ic(fdm: jsbsim.FGFDMExec) -> None:
    if not fdm.run_ic():
        raise SetupError("JSBSim rejected the initial conditions (run_ic failed)")


def load_weight(fdm: jsbsim.FGFDMExec, start: Start) -> None:
    """Bring JSBSim's gross weight to the case's: payload on point masses, or all tanks scaled alike.

    Needs one ``run_ic`` before (fuel is counted from then on) and one after. Raises :class:`SetupError`
    when the weight cannot be reached that way. A start without a weight keeps the aircraft's as loaded.
    """
    if start.weight_kg is None:
        return
    target_lb = start.weight_kg / LB_TO_KG
    loaded_lb = fdm["inertia/weight-lbs"]
    extra_lb = target_lb - loaded_lb
    if abs(extra_lb) <= WEIGHT_TOLERANCE_LB:
        return
    if start.loading == "payload":
        _add_payload(fdm, start, extra_lb, loaded_lb, target_lb)
    else:
        _scale_fuel(fdm, extra_lb, loaded_lb, target_lb)


def _add_payload(fdm: jsbsim.FGFDMExec, start: Start, extra_lb: float, loaded_lb: float, target_lb: float) -> None:
    pattern = POINT_MASS_PROPERTY
    available = _indices(fdm, pattern)
    stations = list(start.payload_stations) if start.payload_stations is not None else None
    if stations is None:
        stations = [i for i in available if fdm[pattern.format(i)] == 0.0]
    missing = [i for i in stations if i not in available]
    if missing or not stations:
        have = ", ".join(str(i) for i in available) or "none"
        raise WeightError(
            f"cannot load {{target}} by payload: point mass(es) {missing or 'to load'} not found "
            f"(this aircraft has point masses: {have}; as loaded it weighs {{loaded}}); try loading: fuel",
            target=target_lb,
            loaded=loaded_lb,
        )
    share = extra_lb / len(stations)
    for i in stations:
        new = fdm[pattern.format(i)] + share
        if new < 0.0:
            raise WeightError(
                "cannot load {target} by payload: the aircraft weighs {loaded} as loaded and payload cannot be "
                "negative",
                target=target_lb,
                loaded=loaded_lb,
            )
        fdm[pattern.format(i)] = new


def _scale_fuel(fdm: jsbsim.FGFDMExec, extra_lb: float, loaded_lb: float, target_lb: float) -> None:
    pattern = "propulsion/tank[{}]/contents-lbs"
    tanks = _indices(fdm, pattern)
    fuel_lb = sum(fdm[pattern.format(i)] for i in tanks)
    if fuel_lb <= 0.0 or fuel_lb + extra_lb < -MAX_NEGATIVE_FUEL_LB:
        raise WeightError(
            "cannot load {target} by fuel: the aircraft weighs {loaded} as loaded with {fuel} of fuel",
            target=target_lb,
            loaded=loaded_lb,
            fuel=fuel_lb,
        )
    factor = max(0.0, (fuel_lb + extra_lb) / fuel_lb)
    for i in tanks:
        fdm[pattern.format(i)] = fdm[pattern.format(i)] * factor


def check_start(fdm: jsbsim.FGFDMExec, start: Start) -> None:
    """Raise :class:`SetupError` unless JSBSim took the altitude, airspeed and weight the case asks for."""
    altitude_ft = start.altitude_m / FT_TO_M
    airspeed_kt = start.airspeed_mps / KT_TO_MPS
    speed_property = "velocities/vc-kts" if start.airspeed_kind == "calibrated" else "velocities/vtrue-kts"
    checks = [
        ("altitude", fdm["position/h-sl-ft"], altitude_ft, START_TOLERANCE * altitude_ft, "ft"),
        ("airspeed", fdm[speed_property], airspeed_kt, START_TOLERANCE * airspeed_kt, "kt"),
    ]
    if start.weight_kg is not None:
        checks.append(("weight", fdm["inertia/weight-lbs"], start.weight_kg / LB_TO_KG, WEIGHT_TOLERANCE_LB, "lb"))
    for what, got, wanted, tolerance, unit in checks:
        if not abs(got - wanted) <= tolerance:
            raise SetupError(f"JSBSim did not take the start {what}: {got:.6g} {unit} instead of {wanted:.6g} {unit}")


def start_engines(fdm: jsbsim.FGFDMExec) -> None:
    """All engines running, fuel frozen (constant mass, as in our models)."""
    fdm["propulsion/set-running"] = -1
    fdm["propulsion/fuel_freeze"] = 1


def trim(fdm: jsbsim.FGFDMExec, mode: int, log: MessageLog) -> None:
    """``fdm.do_trim(mode)``; :class:`TrimFailedError` with JSBSim's own words if it fails."""
    name = {TRIM_STRAIGHT: "straight and level", TRIM_TURN: "steady turn"}.get(mode, str(mode))
    first = len(log.messages)
    with contextlib.suppress(jsbsim.TrimFailureError):  # judged by trim-completed below, which covers both
        fdm.do_trim(mode)
    if fdm["simulation/trim-completed"] != 1.0:
        said = "; ".join(m.removeprefix("Sorry, ") for m in log.messages[first:] if "trimmable" in m)
        raise TrimFailedError(f"JSBSim's {name} trim failed" + (f" (JSBSim: {said})" if said else ""))


def effective_gravity_mps2(gravitation_mps2: float, radius_m: float, latitude_rad: float) -> float:
    """Effective ("apparent") gravity g (m/s^2): gravitation less the centrifugal part of Earth's rotation.

    g = g_grav - Omega^2 r cos^2(latitude), the vertical component of gravitation + centrifugal acceleration
    (the horizontal part, below 0.2% of g, is left out). This is the g a body at rest on the rotating Earth
    feels, and what JSBSim's trimmed lift balances: measured here at 3000 ft, latitude 0, the c172p's
    trimmed vertical force is 1874.4 lb = mass x (32.190 - 0.111) ft/s^2 (``accelerations/gravity-ft_sec2``
    is gravitation alone). Omega: :data:`~flightsim_cli.validation.conversions.EARTH_ROTATION_RADPS`.
    """
    return gravitation_mps2 - EARTH_ROTATION_RADPS**2 * radius_m * math.cos(latitude_rad) ** 2


@dataclass(frozen=True)
class TrimPoint:
    """JSBSim's trimmed state, SI: what our models' parameters are derived from (each named by its property)."""

    mass_kg: float  # inertia/mass-slugs
    weight_lb: float  # inertia/weight-lbs (mass at standard gravity, as JSBSim reports it)
    wing_area_m2: float  # metrics/Sw-sqft
    true_airspeed_mps: float  # velocities/vtrue-fps
    calibrated_airspeed_mps: float  # velocities/vc-kts
    dynamic_pressure_pa: float  # aero/qbar-psf
    density_kgpm3: float  # atmosphere/rho-slugs_ft3
    gravity_mps2: float  # effective gravity at the start (effective_gravity_mps2)
    lift_n: float  # forces/fwz-aero-lbs
    drag_n: float  # forces/fwx-aero-lbs
    thrust_n: float  # sum of propulsion/engine[i]/thrust-lbs
    alpha_rad: float  # aero/alpha-rad
    pitch_rad: float  # attitude/theta-rad
    bank_rad: float  # attitude/phi-rad
    heading_rad: float  # attitude/psi-rad
    throttle: float  # fcs/throttle-cmd-norm[0]
    altitude_m: float  # position/h-sl-ft

    @property
    def lift_coefficient(self) -> float:
        """C_L = L / (q S), from JSBSim's wind-axis lift."""
        return self.lift_n / (self.dynamic_pressure_pa * self.wing_area_m2)

    @property
    def drag_coefficient(self) -> float:
        """C_D = D / (q S), from JSBSim's wind-axis drag."""
        return self.drag_n / (self.dynamic_pressure_pa * self.wing_area_m2)


def thrust_lbf(fdm: jsbsim.FGFDMExec, engines: int) -> float:
    """Total thrust (lbf): the sum of ``propulsion/engine[i]/thrust-lbs``."""
    return sum(fdm[f"propulsion/engine[{i}]/thrust-lbs"] for i in range(engines))


def gravity_here_mps2(fdm: jsbsim.FGFDMExec) -> float:
    """Effective gravity (m/s^2) at JSBSim's current position."""
    return effective_gravity_mps2(
        fdm["accelerations/gravity-ft_sec2"] * FT_TO_M,
        fdm["position/radius-to-vehicle-ft"] * FT_TO_M,
        fdm["position/lat-gc-rad"],
    )


def trim_point(fdm: jsbsim.FGFDMExec) -> TrimPoint:
    """The trimmed state of ``fdm`` (after :func:`trim`), SI."""
    return TrimPoint(
        mass_kg=fdm["inertia/mass-slugs"] * SLUG_TO_KG,
        weight_lb=fdm["inertia/weight-lbs"],
        wing_area_m2=fdm["metrics/Sw-sqft"] * SQFT_TO_M2,
        true_airspeed_mps=fdm["velocities/vtrue-fps"] * FPS_TO_MPS,
        calibrated_airspeed_mps=fdm["velocities/vc-kts"] * KT_TO_MPS,
        dynamic_pressure_pa=fdm["aero/qbar-psf"] * LBF_TO_N / SQFT_TO_M2,
        density_kgpm3=fdm["atmosphere/rho-slugs_ft3"] * SLUG_PER_FT3_TO_KG_PER_M3,
        gravity_mps2=gravity_here_mps2(fdm),
        lift_n=fdm["forces/fwz-aero-lbs"] * LBF_TO_N,
        drag_n=fdm["forces/fwx-aero-lbs"] * LBF_TO_N,
        thrust_n=thrust_lbf(fdm, engine_count(fdm)) * LBF_TO_N,
        alpha_rad=fdm["aero/alpha-rad"],
        pitch_rad=fdm["attitude/theta-rad"],
        bank_rad=fdm["attitude/phi-rad"],
        heading_rad=fdm["attitude/psi-rad"],
        throttle=fdm["fcs/throttle-cmd-norm[0]"],
        altitude_m=fdm["position/h-sl-ft"] * FT_TO_M,
    )


def prepare(
    fdm: jsbsim.FGFDMExec, start: Start, bank_rad: float, log: MessageLog, flight_path_rad: float = 0.0
) -> TrimPoint:
    """Start condition, weight, engines and trim (straight if ``bank_rad`` is 0, else a steady turn; rad).

    ``flight_path_rad``: the trim's flight-path angle (JSBSim's ``ic/gamma-deg``; 0: level).
    """
    set_start(fdm, start, bank_rad, flight_path_rad)
    _run_ic(fdm)
    load_weight(fdm, start)
    set_start(fdm, start, bank_rad, flight_path_rad)
    _run_ic(fdm)
    check_start(fdm, start)
    start_engines(fdm)
    trim(fdm, TRIM_TURN if bank_rad else TRIM_STRAIGHT, log)
    return trim_point(fdm)


def set_wind(fdm: jsbsim.FGFDMExec, east_mps: float, north_mps: float, up_mps: float) -> None:
    """JSBSim's wind (``atmosphere/wind-*-fps``): the velocity of the air over the ground, ENU in m/s.

    JSBSim's own turbulence stays off, so its ``atmosphere/total-wind-*`` (what the recorder logs) is this.
    """
    fdm["atmosphere/wind-east-fps"] = east_mps / FPS_TO_MPS
    fdm["atmosphere/wind-north-fps"] = north_mps / FPS_TO_MPS
    fdm["atmosphere/wind-down-fps"] = -up_mps / FPS_TO_MPS


def start_in_wind(fdm: jsbsim.FGFDMExec, east_mps: float, north_mps: float, up_mps: float) -> None:
    """Move a JSBSim trimmed in still air into a steady wind (ENU, m/s) without changing its flight through the air.

    JSBSim's trim starts each of its iterations from the initial condition, which resets the wind, and a wind given
    to the initial condition keeps the ground velocity (so the air's velocity turns: measured, a 30 ft/s crosswind
    trimmed straight with 10.8 deg of sideslip). Here the trim is done in still air; then the initial condition is
    set again from the trimmed state (attitude, body rates, position) with the ground velocity plus the wind, and
    the wind is set after ``run_ic`` (then the models run once without integrating, so that the airspeed and the
    wind read at t = 0 are those in the wind). The airspeed, angle of attack and sideslip are the trim's, as in our
    models, whose initial speed is relative to the air. The controls and the engine keep their trimmed state
    (``run_ic`` does not reset them: measured, the c172p then holds its altitude within 0.2 ft for 10 s in a 32 ft/s
    wind, as in still air).
    """
    for name, initial in _RESTART.items():
        fdm["ic/" + initial] = fdm[name]
    fdm["ic/ve-fps"] = fdm["velocities/v-east-fps"] + east_mps / FPS_TO_MPS
    fdm["ic/vn-fps"] = fdm["velocities/v-north-fps"] + north_mps / FPS_TO_MPS
    fdm["ic/vd-fps"] = fdm["velocities/v-down-fps"] - up_mps / FPS_TO_MPS
    _run_ic(fdm)
    set_wind(fdm, east_mps, north_mps, up_mps)
    fdm.suspend_integration()  # one pass of the models at dt = 0: what is read at t = 0 (airspeed) sees the wind
    fdm.run()
    fdm.resume_integration()


# the trimmed state a restart in the wind keeps: JSBSim's property -> its initial-condition property (ic/...)
_RESTART = {
    "position/lat-geod-deg": "lat-geod-deg",
    "position/long-gc-deg": "long-gc-deg",
    "position/h-sl-ft": "h-sl-ft",
    "attitude/phi-deg": "phi-deg",
    "attitude/theta-deg": "theta-deg",
    "attitude/psi-deg": "psi-true-deg",
    "velocities/p-rad_sec": "p-rad_sec",
    "velocities/q-rad_sec": "q-rad_sec",
    "velocities/r-rad_sec": "r-rad_sec",
}


def apply_settings(fdm: jsbsim.FGFDMExec, settings: Mapping[str, float]) -> None:
    """Set JSBSim properties (``{"fcs/advance-cmd-norm": 0.0}``); :class:`SetupError` for one that does not exist.

    JSBSim would create a property that its aircraft does not have and ignore it, so a misspelt name is refused.
    """
    manager = fdm.get_property_manager()
    for name, value in settings.items():
        if not has_property(manager, name):
            raise SetupError(f"JSBSim's {fdm.get_model_name()} has no property {name!r}")
        fdm[name] = value


def has_property(manager: jsbsim.FGPropertyManager, name: str) -> bool:
    """Whether JSBSim's property ``manager`` has the property ``name``; a name JSBSim refuses (``a b``) it has not.

    JSBSim raises a ``RuntimeError`` for such a name ("name may contain only ._- and alphanumeric characters").
    """
    try:
        return bool(manager.hasNode(name))
    except RuntimeError:
        return False


@lru_cache(maxsize=16)
def missing_properties(aircraft: str, names: tuple[str, ...]) -> tuple[str, ...]:
    """Those of the property ``names`` that JSBSim's ``aircraft`` does not have, as :func:`apply_settings` finds them.

    The aircraft is loaded once for each aircraft and set of names; one it cannot load has none missing here
    (its flight says what is wrong with it).
    """
    with tempfile.TemporaryDirectory(prefix="flightsim-jsbsim-") as folder, quiet_jsbsim():
        try:
            fdm = new_fdm(aircraft, Path(folder))
        except JsbsimError:
            return ()
        manager = fdm.get_property_manager()
        missing = tuple(name for name in names if not has_property(manager, name))
        del fdm  # JSBSim's destructors may print too: inside the quiet block
    return missing


def trim_at(
    aircraft: str, start: Start, bank_rad: float = 0.0, settings: Mapping[str, float] = MappingProxyType({})
) -> TrimPoint:
    """A fresh JSBSim trim of ``aircraft`` at ``start`` (and a steady turn at ``bank_rad``): for calibrating.

    Models that are calibrated from several JSBSim trims (a drag polar over speeds) call this through
    :class:`flightsim_cli.validation.models.ModelContext`. ``settings`` are JSBSim properties set after the
    aircraft is loaded, before anything else (:func:`apply_settings`; ``flightsim calibrate --set``).
    Raises :class:`JsbsimError` subclasses like :func:`fly`.
    """
    with tempfile.TemporaryDirectory(prefix="flightsim-jsbsim-") as folder, quiet_jsbsim() as log:
        fdm = new_fdm(aircraft, Path(folder))
        apply_settings(fdm, settings)
        point = prepare(fdm, start, bank_rad, log)
        del fdm  # JSBSim's destructors may print too: inside the quiet block
    return point


# --- flying ------------------------------------------------------------------------------------------------

# The properties recorded every step, in this order (the columns of the raw record).
RECORDED: tuple[str, ...] = (
    "simulation/sim-time-sec",
    "position/lat-geod-deg",
    "position/long-gc-deg",
    "position/geod-alt-ft",
    "position/h-sl-ft",
    "position/lat-gc-rad",
    "position/radius-to-vehicle-ft",
    "accelerations/gravity-ft_sec2",
    "velocities/v-east-fps",
    "velocities/v-north-fps",
    "velocities/v-down-fps",
    "velocities/vtrue-fps",
    "velocities/vc-kts",
    "attitude/theta-rad",
    "attitude/phi-rad",
    "attitude/psi-rad",
    "flight-path/gamma-rad",
    "aero/alpha-rad",
    "aero/beta-rad",
    "velocities/thetadot-rad_sec",
    "velocities/phidot-rad_sec",
    "forces/fwx-aero-lbs",
    "forces/fwz-aero-lbs",
    "forces/fbx-total-lbs",
    "forces/fby-total-lbs",
    "forces/fbz-total-lbs",
    "inertia/mass-slugs",
    "atmosphere/rho-slugs_ft3",
    "aero/qbar-psf",
    "metrics/Sw-sqft",
    "atmosphere/total-wind-east-fps",
    "atmosphere/total-wind-north-fps",
    "atmosphere/total-wind-down-fps",
    "fcs/throttle-cmd-norm[0]",
)
_COLUMN = {name: i for i, name in enumerate(RECORDED)}


@dataclass(frozen=True)
class JsbsimFlight:
    """JSBSim's flight of a case: the trajectory (flightsim's columns), the trim, and how well it settled.

    ``settle_errors`` are the largest errors of the held quantities over the window (SI, keyed like
    :class:`~flightsim_cli.validation.autopilot.SettleLimits`); ``unsettled`` says, one line each, which exceeded their
    limits (empty when the flight settled). ``sideslip_rad`` and ``held_airspeed_mps`` are recorded besides
    the trajectory for that check.
    """

    trajectory: Trajectory
    trim: TrimPoint
    settle_errors: dict[str, float]
    unsettled: tuple[str, ...]
    sideslip_rad: np.ndarray
    held_airspeed_mps: np.ndarray
    dt_s: float
    steps: int
    throttle: np.ndarray


def sensors(fdm: jsbsim.FGFDMExec, airspeed_property: str) -> Sensors:
    """The autopilot's inputs from JSBSim (degrees, knots, feet)."""
    return Sensors(
        bank_deg=fdm["attitude/phi-deg"],
        pitch_deg=fdm["attitude/theta-deg"],
        roll_rate_degps=fdm["velocities/p-rad_sec"] / DEG_TO_RAD,
        pitch_rate_degps=fdm["velocities/q-rad_sec"] / DEG_TO_RAD,
        sideslip_deg=fdm["aero/beta-deg"],
        airspeed_kt=fdm[airspeed_property],
        altitude_ft=fdm["position/h-sl-ft"],
        vertical_speed_fps=fdm["velocities/h-dot-fps"],
    )


def apply(fdm: jsbsim.FGFDMExec, commands: Commands, engines: int, *, throttle: bool) -> None:
    """Write the commands to ``fcs/*-cmd-norm`` (throttle to every engine when ``throttle``)."""
    fdm["fcs/elevator-cmd-norm"] = commands.elevator
    fdm["fcs/aileron-cmd-norm"] = commands.aileron
    fdm["fcs/rudder-cmd-norm"] = commands.rudder
    if throttle:
        for i in range(engines):
            fdm[f"fcs/throttle-cmd-norm[{i}]"] = commands.throttle


def autopilot_for(case: Case, point: TrimPoint, fdm: jsbsim.FGFDMExec) -> Autopilot:
    """The autopilot of the case's manoeuvre, starting from the trimmed controls."""
    manoeuvre = case.manoeuvre
    turn = manoeuvre.kind == "level_turn"
    targets = Targets(
        bank_deg=manoeuvre.bank_rad / DEG_TO_RAD,
        airspeed_kt=case.start.airspeed_mps / KT_TO_MPS,
        altitude_ft=case.start.altitude_m / FT_TO_M if turn else None,
        throttle=point.throttle if turn else manoeuvre.throttle,
        throttle_airspeed_kt=case.start.airspeed_mps / KT_TO_MPS if turn else None,
    )
    trimmed = Trim(
        pitch_deg=point.pitch_rad / DEG_TO_RAD,
        aileron=fdm["fcs/aileron-cmd-norm"],
        rudder=fdm["fcs/rudder-cmd-norm"],
        throttle=point.throttle,
    )
    return Autopilot(targets, trimmed, case.gains)


def _set_climb_power(fdm: jsbsim.FGFDMExec, manoeuvre: Manoeuvre, engines: int) -> None:
    for i in range(engines):
        fdm[f"fcs/throttle-cmd-norm[{i}]"] = manoeuvre.throttle
        fdm[f"fcs/mixture-cmd-norm[{i}]"] = manoeuvre.mixture


def fly(case: Case) -> JsbsimFlight:
    """Fly ``case`` with JSBSim: set up, trim, the manoeuvre under the autopilot, recorded every step.

    Raises :class:`SetupError`, :class:`TrimFailedError` or :class:`FlightLostError`; a flight that does
    not settle is returned, with ``unsettled`` saying how.
    """
    bank = case.manoeuvre.bank_rad if case.manoeuvre.kind == "level_turn" else 0.0
    with tempfile.TemporaryDirectory(prefix="flightsim-jsbsim-") as folder, quiet_jsbsim() as log:
        fdm = new_fdm(case.aircraft, Path(folder))
        apply_settings(fdm, case.jsbsim_properties)
        point = prepare(fdm, case.start, bank, log)
        records = _fly_loop(fdm, case, point)
        del fdm  # JSBSim's destructors may print too: inside the quiet block
    dt = float(np.median(np.diff(records[:, _COLUMN["simulation/sim-time-sec"]])))
    trajectory = build_trajectory(records, case.start.latitude_deg, case.start.longitude_deg)
    held = records[:, _COLUMN["velocities/vc-kts"]] * KT_TO_MPS
    if case.start.airspeed_kind == "true":
        held = records[:, _COLUMN["velocities/vtrue-fps"]] * FPS_TO_MPS
    sideslip = records[:, _COLUMN["aero/beta-rad"]]
    errors, unsettled = settle_check(case, trajectory, sideslip, held)
    throttle = records[:, _COLUMN["fcs/throttle-cmd-norm[0]"]]
    return JsbsimFlight(trajectory, point, errors, unsettled, sideslip, held, dt, len(records) - 1, throttle)


def _fly_loop(fdm: jsbsim.FGFDMExec, case: Case, point: TrimPoint) -> np.ndarray:
    """Run the manoeuvre for the case's duration; the raw record, one row per step (the trimmed state first)."""
    engines = engine_count(fdm)
    turn = case.manoeuvre.kind == "level_turn"
    pilot = autopilot_for(case, point, fdm)
    if not turn:
        _set_climb_power(fdm, case.manoeuvre, engines)
    airspeed_property = "velocities/vc-kts" if case.start.airspeed_kind == "calibrated" else "velocities/vtrue-kts"
    dt = fdm.get_delta_t()
    steps = max(1, round(case.duration_s / dt))
    rows = np.empty((steps + 1, len(RECORDED) + 1))
    rows[0] = record_row(fdm, engines)
    for n in range(1, steps + 1):
        apply(fdm, pilot.step(sensors(fdm, airspeed_property), dt), engines, throttle=turn)
        fdm.run()
        rows[n] = record_row(fdm, engines)
        check_flying(fdm, rows[n], rows[n - 1, 0])
    return rows


def record_row(fdm: jsbsim.FGFDMExec, engines: int) -> list[float]:
    """One row of the raw record: the :data:`RECORDED` properties, then the total thrust (lbf)."""
    return [*(fdm[name] for name in RECORDED), thrust_lbf(fdm, engines)]


def check_flying(fdm: jsbsim.FGFDMExec, row: np.ndarray, previous_time_s: float) -> None:
    """:class:`FlightLostError` if the state just recorded in ``row`` is non-finite or on the ground.

    On the ground: a wheel touches it (``gear/wow``: JSBSim's landing gear would otherwise carry the aircraft
    along the ground, its centre of gravity a metre above it, measured with the c172p), or the centre of
    gravity is at or below the terrain.
    """
    if not np.isfinite(row).all():
        raise FlightLostError(f"JSBSim's state became non-finite at t = {previous_time_s:.3f} s")
    touched = fdm["gear/wow"] != 0.0
    if touched or row[_COLUMN["position/h-sl-ft"]] - fdm["position/terrain-elevation-asl-ft"] <= 0.0:
        raise FlightLostError(f"JSBSim's aircraft reached the ground at t = {row[0]:.3f} s")


def body_to_local(
    phi: np.ndarray, theta: np.ndarray, psi: np.ndarray, fx: np.ndarray, fy: np.ndarray, fz: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Body-axis vector (x forward, y right, z down) in local east, north, up, from Euler angles (rad).

    The z-y-x (yaw-pitch-roll) rotation, Stevens, Lewis & Johnson, *Aircraft Control and Simulation*,
    3rd ed., eq. (1.3-20): the body-to-NED matrix is the transpose of C_b/n(phi, theta, psi).
    """
    sf, cf, st, ct, ss, cs = np.sin(phi), np.cos(phi), np.sin(theta), np.cos(theta), np.sin(psi), np.cos(psi)
    north = ct * cs * fx + (sf * st * cs - cf * ss) * fy + (cf * st * cs + sf * ss) * fz
    east = ct * ss * fx + (sf * st * ss + cf * cs) * fy + (cf * st * ss - sf * cs) * fz
    down = -st * fx + sf * ct * fy + cf * ct * fz
    return east, north, -down


def build_trajectory(
    records: np.ndarray, origin_latitude_deg: float, origin_longitude_deg: float, ground_altitude_m: float = 0.0
) -> Trajectory:
    """The flightsim columns (SI) from the raw record of :func:`fly` (see the module docstring for each).

    ``ground_altitude_m``: the ground's altitude above mean sea level (m); ``altitude_m`` is the height above it.
    """

    def col(name: str) -> np.ndarray:
        return records[:, _COLUMN[name]]

    time = col("simulation/sim-time-sec") - records[0, _COLUMN["simulation/sim-time-sec"]]
    east, north, _ = pymap3d.geodetic2enu(
        col("position/lat-geod-deg"),
        col("position/long-gc-deg"),
        col("position/geod-alt-ft") * FT_TO_M,
        origin_latitude_deg,
        origin_longitude_deg,
        ground_altitude_m,
    )
    v_east, v_north = col("velocities/v-east-fps") * FPS_TO_MPS, col("velocities/v-north-fps") * FPS_TO_MPS
    v_up = -col("velocities/v-down-fps") * FPS_TO_MPS
    ground_speed = np.hypot(v_east, v_north)
    phi, theta, psi = col("attitude/phi-rad"), col("attitude/theta-rad"), col("attitude/psi-rad")
    mass = col("inertia/mass-slugs") * SLUG_TO_KG
    gravity = np.array(
        [
            effective_gravity_mps2(g * FT_TO_M, r * FT_TO_M, lat)
            for g, r, lat in zip(
                col("accelerations/gravity-ft_sec2"),
                col("position/radius-to-vehicle-ft"),
                col("position/lat-gc-rad"),
                strict=True,
            )
        ]
    )
    weight = mass * gravity
    lift = col("forces/fwz-aero-lbs") * LBF_TO_N
    drag = col("forces/fwx-aero-lbs") * LBF_TO_N
    q_times_s = col("aero/qbar-psf") * col("metrics/Sw-sqft") * LBF_TO_N  # psf x ft^2 = lbf
    f_east, f_north, f_up = body_to_local(
        phi,
        theta,
        psi,
        col("forces/fbx-total-lbs") * LBF_TO_N,
        col("forces/fby-total-lbs") * LBF_TO_N,
        col("forces/fbz-total-lbs") * LBF_TO_N,
    )
    f_up = f_up - weight
    columns = {
        "time_s": time,
        "east_m": np.asarray(east, dtype=float),
        "north_m": np.asarray(north, dtype=float),
        "altitude_m": col("position/h-sl-ft") * FT_TO_M - ground_altitude_m,
        "velocity_east_mps": v_east,
        "velocity_north_mps": v_north,
        "velocity_up_mps": v_up,
        "speed_mps": np.sqrt(ground_speed**2 + v_up**2),
        "ground_speed_mps": ground_speed,
        "airspeed_mps": col("velocities/vtrue-fps") * FPS_TO_MPS,
        "pitch_rad": theta,
        "bank_rad": phi,
        "heading_rad": np.mod(psi, 2.0 * np.pi),
        "track_rad": np.mod(np.arctan2(v_east, v_north), 2.0 * np.pi),
        "flight_path_rad": col("flight-path/gamma-rad"),
        "angle_of_attack_rad": col("aero/alpha-rad"),
        "pitch_rate_radps": col("velocities/thetadot-rad_sec"),
        "roll_rate_radps": col("velocities/phidot-rad_sec"),
        "thrust_n": records[:, -1] * LBF_TO_N,
        "lift_n": lift,
        "drag_n": drag,
        "weight_n": weight,
        "f_vertical_n": f_up,
        "f_forward_n": f_east * np.sin(psi) + f_north * np.cos(psi),
        "f_side_n": f_east * np.cos(psi) - f_north * np.sin(psi),
        "accel_east_mps2": np.gradient(v_east, time),
        "accel_north_mps2": np.gradient(v_north, time),
        "accel_up_mps2": np.gradient(v_up, time),
        "wind_east_mps": col("atmosphere/total-wind-east-fps") * FPS_TO_MPS,
        "wind_north_mps": col("atmosphere/total-wind-north-fps") * FPS_TO_MPS,
        "wind_up_mps": -col("atmosphere/total-wind-down-fps") * FPS_TO_MPS,
        "lift_coefficient": lift / q_times_s,
        "drag_coefficient": drag / q_times_s,
        "load_factor": lift / weight,
        "density_kgpm3": col("atmosphere/rho-slugs_ft3") * SLUG_PER_FT3_TO_KG_PER_M3,
    }
    missing = [name for name in COLUMN_NAMES if name not in columns]
    if missing:
        raise ValueError(f"JSBSim's record has no value for the trajectory column(s) {', '.join(missing)}")
    return Trajectory({name: np.asarray(columns[name], dtype=float) for name in COLUMN_NAMES})


def settle_check(
    case: Case, trajectory: Trajectory, sideslip_rad: np.ndarray, held_airspeed_mps: np.ndarray
) -> tuple[dict[str, float], tuple[str, ...]]:
    """Largest errors of the held quantities over the window (SI), and a line for each beyond its limit."""
    mask = window_mask(trajectory.time_s, case.window.start_s, case.window.end_s)
    limits = case.settle
    errors = {
        "bank_rad": float(np.max(np.abs(trajectory["bank_rad"][mask] - case.manoeuvre.bank_rad))),
        "airspeed_mps": float(np.max(np.abs(held_airspeed_mps[mask] - case.start.airspeed_mps))),
        "sideslip_rad": float(np.max(np.abs(sideslip_rad[mask]))),
    }
    if case.manoeuvre.kind == "level_turn":
        errors["altitude_m"] = float(np.max(np.abs(trajectory["altitude_m"][mask] - case.start.altitude_m)))
    shown = {
        "bank_rad": ("bank", DEG_TO_RAD, "deg"),
        "airspeed_mps": ("airspeed", KT_TO_MPS, "kt"),
        "altitude_m": ("altitude", FT_TO_M, "ft"),
        "sideslip_rad": ("sideslip", DEG_TO_RAD, "deg"),
    }
    unsettled = []
    for key, error in errors.items():
        limit = getattr(limits, key)
        if not error <= limit:
            label, factor, unit = shown[key]
            unsettled.append(f"{label} off by up to {error / factor:.3g} {unit} (limit {limit / factor:.3g} {unit})")
    return errors, tuple(unsettled)
