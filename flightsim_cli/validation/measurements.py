"""The READMEs' measured figures, measured again: ``python -m flightsim_cli.validation.measurements``.

``make measurements`` runs it. Each figure the READMEs quote from a measurement (one that no other command
prints) is measured here with the project's own code: JSBSim flown and trimmed as the validation flies and trims
it (:mod:`flightsim_cli.validation.jsbsim_flight`), the shipped cases (``validation/cases/``), their replays
(:func:`flightsim_cli.validation.runner.run_case`), the point-mass model built as the replay builds it
(:mod:`flightsim_cli.validation.models`), the committed presets (:mod:`flightsim_cli.validation.prediction`) and
JSBSim's steady-state thrust (:mod:`flightsim_cli.validation.jsbsim_calibration`). It prints one line per
figure, ``LABEL: VALUE``, in display units (named in the label); the READMEs cite the labels
(``tests/test_measurements.py`` checks that each cited label is one of :data:`MEASUREMENTS`').

Every measurement takes a second or two (JSBSim's flights of the shipped cases, a few trims, a replay); the
whole command about half a minute on a 2-core machine. JSBSim's runs are bit-identical, so the figures repeat.
"""

from __future__ import annotations

import contextlib
import math
import sys
import tempfile
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, replace
from functools import cache, partial
from pathlib import Path
from xml.etree import ElementTree

import jsbsim
import numpy as np

from flightsim_cli.aviation_conventions import true_airspeed_mps
from flightsim_cli.core.atmosphere import ConstantAtmosphere, state_scalar
from flightsim_cli.core.channels import Channel, InputChannels
from flightsim_cli.core.conversions import DEG_TO_RAD, FT_TO_M, KT_TO_MPS, LB_TO_KG
from flightsim_cli.core.integrators import INTEGRATORS
from flightsim_cli.core.point_mass_model import PointMassModel
from flightsim_cli.core.simulation import simulate
from flightsim_cli.core.trajectory import Trajectory
from flightsim_cli.validation.calibration import (
    CalibrationError,
    fit_lift_curve,
    start_trim_function,
    straight_equivalent_airspeed_mps,
)
from flightsim_cli.validation.cases import Case, Start
from flightsim_cli.validation.envelope import calibrate_envelope, largest_residuals
from flightsim_cli.validation.figures import Window, circle_fit, flight_figures, window_mask
from flightsim_cli.validation.jsbsim_calibration import ENVELOPES, JsbsimThrust, condition_trim_function, reference_trim
from flightsim_cli.validation.jsbsim_flight import (
    TRIM_STRAIGHT,
    JsbsimError,
    JsbsimFlight,
    MessageLog,
    TrimPoint,
    apply_settings,
    body_to_local,
    fly,
    jsbsim_version,
    load_weight,
    new_fdm,
    prepare,
    quiet_jsbsim,
    set_start,
    start_engines,
    trim,
    trim_at,
)
from flightsim_cli.validation.models import (
    MODELS,
    DerivedParameters,
    ModelContext,
    build_model,
    case_bank_rad,
    jsbsim_initial_state,
    wind_axis_angles,
)
from flightsim_cli.validation.prediction import PredictionError, case_aircraft
from flightsim_cli.validation.runner import (
    SHIPPED_CASES,
    CaseResult,
    FlightResult,
    load_validation_file,
    predict_models,
    run_case,
)

PERCENT = 100.0


class MeasurementError(Exception):
    """A measurement that could not be made (a case that did not fly, a trim that failed): one line."""


@dataclass(frozen=True)
class Figure:
    """One printed figure: its label (what, where, in which unit) and its format (a ``format()`` spec)."""

    label: str
    spec: str


@dataclass(frozen=True)
class Measurement:
    """Figures measured together: ``measure()`` returns their values (display units), in ``figures``' order."""

    figures: tuple[Figure, ...]
    measure: Callable[[], Sequence[float]]


# --- what is measured: the shipped cases, JSBSim instances -------------------------------------------------


@cache
def shipped_case(stem: str, point: tuple[tuple[str, str], ...] = ()) -> Case:
    """The shipped case ``validation/cases/STEM.yaml`` (of a grid: the case at ``point``, its grid values)."""
    cases = load_validation_file(SHIPPED_CASES / f"{stem}.yaml").cases
    found = [case for case in cases if set(point) <= set(case.grid_point)]
    if len(found) != 1:
        raise MeasurementError(f"{stem}: {len(found)} cases at {point}, not one")
    return found[0]


@dataclass(frozen=True)
class Replay:
    """The replay of a shipped case: its result, with JSBSim's flight and the parameters derived from its trim."""

    result: CaseResult
    jsbsim: JsbsimFlight
    parameters: DerivedParameters

    @property
    def case(self) -> Case:
        """The case replayed."""
        return self.result.case

    def flight(self, name: str) -> FlightResult:
        """The flight called ``name`` (``jsbsim``, ``point_mass``, ...)."""
        return self.result.flight(name)


@cache
def replayed(stem: str) -> Replay:
    """The replay of the shipped single case ``STEM`` (JSBSim's flight and our models', no reference checked)."""
    result = run_case(shipped_case(stem), None, "replay")
    if result.status == "error" or result.jsbsim is None or result.parameters is None:
        raise MeasurementError(f"{stem}: the replay could not be compared: {result.problem}")
    return Replay(result, result.jsbsim, result.parameters)


@cache
def jsbsim_flight(stem: str, point: tuple[tuple[str, str], ...] = ()) -> JsbsimFlight:
    """JSBSim's flight of a shipped case (:func:`shipped_case`'s arguments)."""
    return fly(shipped_case(stem, point))


@contextlib.contextmanager
def jsbsim_instance(aircraft: str) -> Iterator[tuple[jsbsim.FGFDMExec, MessageLog]]:
    """A fresh, quiet JSBSim of ``aircraft`` (:func:`~flightsim_cli.validation.jsbsim_flight.new_fdm`) and its log."""
    with tempfile.TemporaryDirectory(prefix="flightsim-jsbsim-") as folder, quiet_jsbsim() as log:
        yield new_fdm(aircraft, Path(folder)), log


def window_mean(trajectory: Trajectory, window: Window, values: np.ndarray) -> float:
    """Mean of ``values`` (one per sample of ``trajectory``) over ``window``."""
    return float(np.mean(values[window_mask(trajectory.time_s, window.start_s, window.end_s)]))


def relative_percent(value: float, reference: float) -> float:
    """(value - reference) / |reference|, in percent."""
    return PERCENT * (value - reference) / abs(reference)


# --- JSBSim's start condition ------------------------------------------------------------------------------


def kcas_with_latitude_last(start: Start) -> float:
    """JSBSim's calibrated airspeed (kt) when the latitude is set *after* ``ic/vc-kts`` (then ``run_ic``).

    ``start`` gives the altitude, calibrated airspeed and latitude; the project sets the latitude first
    (:func:`~flightsim_cli.validation.jsbsim_flight.set_start`).
    """
    with jsbsim_instance("c172p") as (fdm, _):
        fdm["ic/h-sl-ft"] = start.altitude_m / FT_TO_M
        fdm["ic/vc-kts"] = start.airspeed_mps / KT_TO_MPS
        fdm["ic/lat-geod-deg"] = start.latitude_deg
        fdm["ic/long-gc-deg"] = start.longitude_deg
        fdm.run_ic()
        return float(fdm["velocities/vc-kts"])


def kcas_with_latitude_first(start: Start) -> float:
    """JSBSim's calibrated airspeed (kt) after the project's :func:`set_start` (latitude first) and ``run_ic``."""
    with jsbsim_instance("c172p") as (fdm, _):
        set_start(fdm, start, 0.0)
        fdm.run_ic()
        return float(fdm["velocities/vc-kts"])


def start_order() -> tuple[float, float]:
    """KCAS with the latitude set last and first, at the 30-degree turn's start (95 KCAS, 3000 ft)."""
    start = shipped_case("c172p-turn-30").start
    return kcas_with_latitude_last(start), kcas_with_latitude_first(start)


def crosswind_trim_sideslip_deg(wind_fps: float = 30.0) -> float:
    """|Sideslip| (deg) of JSBSim's straight trim with a crosswind given to its initial condition.

    The c172p at 95 KTAS, 3000 ft, heading north at latitude 0, its initial condition given a wind of
    ``wind_fps`` (ft/s) across it (``ic/vw-mag-fps``, ``ic/vw-dir-deg`` = 90: the air moving east).
    """
    start = Start(3000.0 * FT_TO_M, 95.0 * KT_TO_MPS, "true", None, "payload", None, 0.0, 0.0, 0.0)
    with jsbsim_instance("c172p") as (fdm, log):
        set_start(fdm, start, 0.0)
        fdm["ic/vw-mag-fps"] = wind_fps
        fdm["ic/vw-dir-deg"] = 90.0
        fdm.run_ic()
        start_engines(fdm)
        trim(fdm, TRIM_STRAIGHT, log)
        return abs(float(fdm["aero/beta-deg"]))


# --- gravity, density and the climbs -----------------------------------------------------------------------


def climb_gain_and_gravity(stem: str) -> tuple[float, float, float]:
    """JSBSim's altitude gain (ft) in a climb case and the fall of its effective g over it (m/s^2, percent)."""
    flight = replayed(stem).jsbsim
    trajectory = flight.trajectory
    gravity = trajectory["weight_n"] / flight.trim.mass_kg
    drop = float(gravity[0] - gravity[-1])
    gain = float(trajectory["altitude_m"][-1] - trajectory["altitude_m"][0])
    return gain / FT_TO_M, drop, PERCENT * drop / float(gravity[0])


def constant_density_overlift(start_altitude_m: float, end_altitude_m: float) -> float:
    """How much more lift (fraction) the start's density gives than the 1976 atmosphere's at ``end_altitude_m``."""
    return state_scalar(start_altitude_m)[2] / state_scalar(end_altitude_m)[2] - 1.0


def case_trim_at(case: Case) -> Callable[[Start, float], TrimPoint]:
    """JSBSim trims of the case's aircraft and properties at another start and bank, as the replay makes them."""
    return lambda start, bank: trim_at(case.aircraft, start, bank, case.jsbsim_properties)


def replay_point_mass(
    result: Replay, trim_function: Callable[[Start, float], TrimPoint] | None = None
) -> PointMassModel:
    """The point-mass model the replay of ``result`` flies, built again (optionally calibrated by other trims)."""
    context = ModelContext(result.case, result.parameters, trim_function or case_trim_at(result.case))
    model = build_model(MODELS["point_mass"], context).model
    if not isinstance(model, PointMassModel):
        raise MeasurementError(f"the replay's point_mass model is a {type(model).__name__}")
    return model


def fly_point_mass(result: Replay, model: PointMassModel, inputs: InputChannels, duration_s: float) -> Trajectory:
    """``model`` flown from JSBSim's state at t = 0 of the replay ``result`` with ``inputs``, for ``duration_s`` (s)."""
    flight = result.jsbsim
    spec = MODELS["point_mass"]
    initial = jsbsim_initial_state(flight.trajectory)
    return simulate(model, inputs, initial, duration_s, flight.dt_s, INTEGRATORS[spec.integrator]).trajectory


def replay_inputs(result: Replay) -> InputChannels:
    """What the replay feeds the point-mass model from JSBSim's flight (gamma + alpha, mu, thrust)."""
    return MODELS["point_mass"].inputs(result.jsbsim.trajectory)


def inputs_with(trajectory: Trajectory, pitch_rad: np.ndarray, bank_rad: np.ndarray) -> InputChannels:
    """JSBSim's thrust with the given pitch and bank histories (rad, one per sample) as input channels."""
    time = trajectory.time_s
    return InputChannels(
        thrust_n=Channel.from_samples(time, trajectory["thrust_n"]),
        pitch_rad=Channel.from_samples(time, pitch_rad),
        bank_rad=Channel.from_samples(time, np.unwrap(bank_rad)),
    )


def figures_of(result: Replay, trajectory: Trajectory) -> dict[str, float]:
    """The case's figures (SI) of one of our flights in the replay ``result``."""
    case = result.case
    return flight_figures(case.manoeuvre.kind, trajectory, case.window, result.parameters.gravity_mps2)


def constant_density_climb(stem: str) -> tuple[float, float, float]:
    """A climb replayed in constant density: the over-lift at its end and the climb against the ISA's.

    The over-lift (%), the climb rate against the ISA's (%) and the flight-path angle less the ISA's (deg). The
    point-mass model of the replay, its atmosphere replaced by the start's density held constant.
    """
    result = replayed(stem)
    standard = result.flight("point_mass")
    altitude = standard.trajectory["altitude_m"]
    overlift = constant_density_overlift(float(altitude[0]), float(altitude[-1]))
    model = replay_point_mass(result)
    constant = replace(model.world, atmosphere=ConstantAtmosphere(state_scalar(float(altitude[0]))[2]))
    duration = result.case.duration_s
    trajectory = fly_point_mass(result, replace(model, world=constant), replay_inputs(result), duration)
    figures = figures_of(result, trajectory)
    return (
        PERCENT * overlift,
        relative_percent(figures["climb_rate"], standard.figures["climb_rate"]),
        (figures["flight_path_angle"] - standard.figures["flight_path_angle"]) / DEG_TO_RAD,
    )


def climb_polar(stem: str) -> tuple[float, float]:
    """C_D0 and k of the point-mass polar the replay calibrates for a case."""
    parameters = replayed(stem).flight("point_mass").parameters
    return parameters["zero_lift_drag_coefficient"], parameters["induced_drag_factor"]


# --- JSBSim's lift table and local fits --------------------------------------------------------------------


def lift_table(aircraft: str = "c172p", name: str = "aero/coefficient/CLwbh") -> tuple[np.ndarray, np.ndarray]:
    """The alpha (rad) rows and the first column (C_L) of a lift table in JSBSim's aircraft file."""
    path = Path(jsbsim.get_default_root_dir()) / "aircraft" / aircraft / f"{aircraft}.xml"
    function = next((f for f in ElementTree.parse(path).getroot().iter("function") if f.get("name") == name), None)
    data = None if function is None else function.find(".//tableData")
    if data is None or data.text is None:
        raise MeasurementError(f"{path}: {name} has no table")
    rows = np.array([[float(x) for x in line.split()] for line in data.text.strip().splitlines()[1:]])
    return rows[:, 0], rows[:, 1]


def lift_table_slopes(from_alpha_rad: Sequence[float] = (0.0, 0.09, 0.10)) -> tuple[float, ...]:
    """The c172p lift table's slope (per rad) on the segments starting at each of ``from_alpha_rad``."""
    alpha, lift = lift_table()
    slopes = np.diff(lift) / np.diff(alpha)
    return tuple(float(slopes[int(np.argmin(np.abs(alpha[:-1] - a)))]) for a in from_alpha_rad)


def lift_line_miss(case: Case, kind: str, speeds_mps: Sequence[float]) -> float:
    """Largest |C_L - line| of a lift line fitted to straight trims at the case's condition (``kind`` speeds)."""
    trim = start_trim_function(case_trim_at(case), replace(case.start, airspeed_kind=kind))
    samples = [trim(speed) for speed in speeds_mps]
    alpha = np.array([s.alpha_rad for s in samples])
    return fit_lift_curve(alpha, np.array([s.lift_coefficient for s in samples]))[2]


def lift_line_misses(stem: str) -> tuple[float, float, float]:
    """A lift line's largest miss over 60-125 KCAS, over +-10% and over the replay's +-2% of the case's C_L speed."""
    result = replayed(stem)
    case = result.case
    centre = straight_equivalent_airspeed_mps(result.parameters.trim.true_airspeed_mps, case_bank_rad(case))
    wide = [v * KT_TO_MPS for v in range(60, 126, 5)]
    near = [factor * centre for factor in (0.9, 0.95, 1.0, 1.05, 1.1)]
    local = result.flight("point_mass").parameters["lift_residual"]
    return lift_line_miss(case, "calibrated", wide), lift_line_miss(case, "true", near), local


def largest_local_lift_miss(stems: Sequence[str]) -> float:
    """The largest lift residual of the replays' +-2% calibrations over the cases ``stems``."""
    return max(replayed(stem).flight("point_mass").parameters["lift_residual"] for stem in stems)


# --- the point-mass model's pitch and bank in a turn -------------------------------------------------------


def turn_attitude(stem: str) -> tuple[float, float, float, float]:
    """JSBSim's window means in a turn (deg): theta, alpha, asin(sin(alpha) cos(phi)) at their means, phi - mu."""
    result = replayed(stem)
    trajectory, window = result.jsbsim.trajectory, result.case.window
    _, mu = wind_axis_angles(trajectory)
    theta = window_mean(trajectory, window, trajectory["pitch_rad"])
    alpha = window_mean(trajectory, window, trajectory["angle_of_attack_rad"])
    phi = window_mean(trajectory, window, trajectory["bank_rad"])
    below = window_mean(trajectory, window, trajectory["bank_rad"] - mu)
    closed = math.asin(math.sin(alpha) * math.cos(phi))
    return theta / DEG_TO_RAD, alpha / DEG_TO_RAD, closed / DEG_TO_RAD, below / DEG_TO_RAD


def fed_theta_turn_rate(stem: str) -> float:
    """The point mass's turn rate against JSBSim's (percent) when fed JSBSim's theta as its pitch (and mu)."""
    result = replayed(stem)
    trajectory = result.jsbsim.trajectory
    inputs = inputs_with(trajectory, trajectory["pitch_rad"], wind_axis_angles(trajectory)[1])
    flown = fly_point_mass(result, replay_point_mass(result), inputs, result.case.duration_s)
    return relative_percent(figures_of(result, flown)["turn_rate"], result.flight("jsbsim").figures["turn_rate"])


def fed_phi_turn(stem: str) -> tuple[float, float]:
    """The point mass's turn rate and radius against JSBSim's (percent) when fed phi instead of mu."""
    result = replayed(stem)
    trajectory = result.jsbsim.trajectory
    gamma, _ = wind_axis_angles(trajectory)
    inputs = inputs_with(trajectory, gamma + trajectory["angle_of_attack_rad"], trajectory["bank_rad"])
    flown = figures_of(result, fly_point_mass(result, replay_point_mass(result), inputs, result.case.duration_s))
    jsbsim_figures = result.flight("jsbsim").figures
    return (
        relative_percent(flown["turn_rate"], jsbsim_figures["turn_rate"]),
        relative_percent(flown["turn_radius"], jsbsim_figures["turn_radius"]),
    )


# --- the c172p's engine at altitude and the 8000-ft climbs -------------------------------------------------

CLIMB_KCAS = 76.0  # the c172p climbs' held airspeed (kt)


def full_throttle_thrust_n(source: JsbsimThrust, altitude_ft: float) -> float:
    """JSBSim's steady-state thrust (N) at full throttle, full rich, 76 KCAS (as a true airspeed) at ``altitude_ft``."""
    altitude = altitude_ft * FT_TO_M
    return source.thrust_n(1.0, true_airspeed_mps("calibrated_airspeed", CLIMB_KCAS * KT_TO_MPS, altitude), altitude)


def engine_stop_altitude_ft(source: JsbsimThrust, low_ft: float, high_ft: float, resolution_ft: float = 1.0) -> float:
    """The lowest altitude (ft, to ``resolution_ft``) between the two without thrust at full throttle, by bisection."""
    while high_ft - low_ft > resolution_ft:
        middle = 0.5 * (low_ft + high_ft)
        if full_throttle_thrust_n(source, middle) > 0.0:
            low_ft = middle
        else:
            high_ft = middle
    return high_ft


def engine_at_altitude() -> tuple[float, float, float, float]:
    """The c172p at full throttle and 76 KCAS: its thrust and power at altitude.

    The thrust lost from 7000 to 9000 ft (%), the lowest altitude without thrust (ft), the power at 9000 and at
    10000 ft (hp, ``propulsion/engine[0]/power-hp``).
    """
    with JsbsimThrust("c172p", {}) as source:
        low = full_throttle_thrust_n(source, 7000.0)
        high = full_throttle_thrust_n(source, 9000.0)
        power_9000 = float(source.fdm["propulsion/engine[0]/power-hp"])
        full_throttle_thrust_n(source, 10000.0)
        power_10000 = float(source.fdm["propulsion/engine[0]/power-hp"])
        stop = engine_stop_altitude_ft(source, 9000.0, 10000.0)
    return PERCENT * (1.0 - high / low), stop, power_9000, power_10000


def high_climb_thrust_and_drag(weight: str) -> tuple[float, float]:
    """An 8000-ft c172p climb: the predicted thrust and the preset polar's C_D against JSBSim's (%).

    The point mass's mean thrust in the window against JSBSim's, and the preset polar's C_D at JSBSim's trimmed
    C_L against JSBSim's trimmed C_D. The prediction is :func:`~flightsim_cli.validation.runner.predict_models`'
    (the preset's thrust table at full throttle along the point mass's own flight).
    """
    point = (("start.weight", weight), ("start.altitude", "8000 ft"))
    case, flight = shipped_case("c172p-climbs", point), jsbsim_flight("c172p-climbs", point)
    predicted = next(result for result in predict_models(case, flight)[0] if result.name == "point_mass")
    polar = case_aircraft(case).polar
    if polar is None:
        raise MeasurementError("the c172p preset has no polar")
    thrust = window_mean(flight.trajectory, case.window, flight.trajectory["thrust_n"])
    return (
        relative_percent(predicted.figures["mean_thrust"], thrust),
        relative_percent(polar.drag_coefficient(flight.trim.lift_coefficient), flight.trim.drag_coefficient),
    )


class RunIcThrust(JsbsimThrust):
    """:class:`JsbsimThrust` with each point started by ``run_ic`` alone, without the reset (what it did before).

    The engine then keeps the state the point before left.
    """

    def _initial(self, airspeed_mps: float, altitude_m: float) -> None:
        self.fdm["ic/h-sl-ft"] = altitude_m / FT_TO_M
        self.fdm["ic/vt-kts"] = airspeed_mps / KT_TO_MPS
        self.fdm.run_ic()
        apply_settings(self.fdm, self.settings)


def thrust_after(source_type: type[JsbsimThrust], before_kt: float | None) -> float:
    """Full-throttle c172p thrust (N) at 140 KTAS, 1000 ft from a fresh ``source_type``, after a point at ``before_kt``.

    ``before_kt``: a true airspeed (kt) flown first at full throttle and 1000 ft (None: none).
    """
    altitude = 1000.0 * FT_TO_M
    with source_type("c172p", {}) as source:
        if before_kt is not None:
            source.thrust_n(1.0, before_kt * KT_TO_MPS, altitude)
        return source.thrust_n(1.0, 140.0 * KT_TO_MPS, altitude)


def propeller_second_solution() -> tuple[float, float, float]:
    """140 KTAS, 1000 ft, full throttle (N): fresh; after 150 KTAS with run_ic alone; after it with the reset."""
    return thrust_after(JsbsimThrust, None), thrust_after(RunIcThrust, 150.0), thrust_after(JsbsimThrust, 150.0)


def shuffled_thrust_points() -> list[tuple[float, float, float]]:
    """144 (throttle, true airspeed m/s, altitude m) points over the c172p's table, in a shuffled order (seed 0).

    Throttle 0.25 to 1, 0 to 150 KTAS, sea level to 10000 ft.
    """
    points = [
        (throttle, speed_kt * KT_TO_MPS, altitude_ft * FT_TO_M)
        for throttle in (0.25, 0.5, 0.75, 1.0)
        for speed_kt in (0.0, 30.0, 60.0, 90.0, 120.0, 150.0)
        for altitude_ft in (0.0, 2000.0, 4000.0, 6000.0, 8000.0, 10000.0)
    ]
    return [points[i] for i in np.random.default_rng(0).permutation(len(points))]


def largest_difference_from_fresh_n(aircraft: str, source_type: type[JsbsimThrust]) -> float:
    """The largest |difference| (N) from a fresh JSBSim's thrust of :func:`shuffled_thrust_points` flown in turn.

    The points are flown one after the other by one ``source_type``; each fresh one by its own instance.
    """
    points = shuffled_thrust_points()
    with source_type(aircraft, {}) as source:
        in_turn = [source.thrust_n(*point) for point in points]
    fresh = []
    for point in points:
        with JsbsimThrust(aircraft, {}) as source:
            fresh.append(source.thrust_n(*point))
    return max(abs(a - b) for a, b in zip(in_turn, fresh, strict=True))


def thrust_order_dependence() -> tuple[float, float, float]:
    """The largest differences (N) from a fresh JSBSim's: c172p and 737 with the reset, c172p with run_ic alone."""
    return (
        largest_difference_from_fresh_n("c172p", JsbsimThrust),
        largest_difference_from_fresh_n("737", JsbsimThrust),
        largest_difference_from_fresh_n("c172p", RunIcThrust),
    )


def envelope_fit_with_slow_speeds() -> tuple[float, float]:
    """The c172p envelope fit of ``flightsim calibrate c172p`` with 50 and 55 KCAS in: slope (/rad), largest miss."""
    envelope = ENVELOPES["c172p"]
    speeds = tuple(v * KT_TO_MPS for v in (50.0, 55.0)) + envelope.speeds_mps
    fit = calibrate_envelope(
        "c172p",
        lambda condition: condition_trim_function("c172p", condition, envelope.loading, envelope.settings),
        envelope.conditions,
        speeds,
        reference_trim("c172p", envelope),
        envelope.reference.condition,
    )
    return fit.lift_slope_per_rad, largest_residuals(fit)[0]


def centre_of_gravity_in(aircraft: str, start: Start) -> float:
    """JSBSim's centre of gravity ``inertia/cg-x-in`` (in) with the start's weight loaded as the validation loads it."""
    settings = ENVELOPES[aircraft].settings
    with jsbsim_instance(aircraft) as (fdm, _):
        apply_settings(fdm, settings)
        set_start(fdm, start, 0.0)
        fdm.run_ic()
        load_weight(fdm, start)
        fdm.run_ic()
        return float(fdm["inertia/cg-x-in"])


def centres_of_gravity() -> tuple[float, float, float, float]:
    """The centre of gravity (in): the c172p at 1880 and 2400 lb (payload), the 737 at 90000 and 118000 lb (fuel)."""
    c172p = Start(3000.0 * FT_TO_M, 95.0 * KT_TO_MPS, "true", None, "payload", None, 0.0, 0.0, 0.0)
    boeing = Start(30000.0 * FT_TO_M, 250.0 * KT_TO_MPS, "calibrated", None, "fuel", None, 0.0, 0.0, 0.0)
    weights = (("c172p", c172p, 1880.0), ("c172p", c172p, 2400.0), ("737", boeing, 90000.0), ("737", boeing, 118000.0))
    return tuple(  # type: ignore[return-value]
        centre_of_gravity_in(aircraft, replace(start, weight_kg=pounds * LB_TO_KG))
        for aircraft, start, pounds in weights
    )


# --- the c172p turns' differences --------------------------------------------------------------------------


def rows(east: np.ndarray, north: np.ndarray, up: np.ndarray) -> np.ndarray:
    """Vectors from their east, north and up components: an (n, 3) array."""
    return np.column_stack((east, north, up))


def unit(vectors: np.ndarray) -> np.ndarray:
    """Each row of ``vectors`` divided by its length."""
    return vectors / np.linalg.norm(vectors, axis=1)[:, None]


def dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise dot products."""
    return np.sum(a * b, axis=1)


def side_force_out_of_turn(stem: str) -> tuple[float, float]:
    """JSBSim's side force in a turn (N, out of the turn) and its horizontal part's share of the turning force (%).

    The side force is what is left of the recorded resultant (aero and propulsion, body axes rotated with the
    Euler angles, :func:`~flightsim_cli.validation.jsbsim_flight.build_trajectory`) less the lift (along minus
    the wind z-axis), the drag (against the air-relative velocity) and the thrust (along the body x-axis): it
    lies along the wind y-axis. The turning force is the lift's horizontal part toward the centre. Window means.
    """
    result = replayed(stem)
    t, window = result.jsbsim.trajectory, result.case.window
    phi, theta, psi, alpha = t["bank_rad"], t["pitch_rad"], t["heading_rad"], t["angle_of_attack_rad"]
    zero, one = np.zeros_like(alpha), np.ones_like(alpha)
    lift = t["lift_n"][:, None] * rows(*body_to_local(phi, theta, psi, np.sin(alpha), zero, -np.cos(alpha)))
    thrust = t["thrust_n"][:, None] * rows(*body_to_local(phi, theta, psi, one, zero, zero))
    velocity = unit(
        rows(
            t["velocity_east_mps"] - t["wind_east_mps"],
            t["velocity_north_mps"] - t["wind_north_mps"],
            t["velocity_up_mps"] - t["wind_up_mps"],
        )
    )
    s, c = np.sin(psi), np.cos(psi)
    total = rows(
        t["f_forward_n"] * s + t["f_side_n"] * c,
        t["f_forward_n"] * c - t["f_side_n"] * s,
        t["f_vertical_n"] + t["weight_n"],
    )
    side = total - lift + t["drag_n"][:, None] * velocity - thrust
    outward = -np.sign(phi)[:, None] * unit(rows(velocity[:, 1], -velocity[:, 0], zero))  # horizontal, from the centre
    across = unit(np.cross(velocity, lift))
    across = np.sign(dot(across, outward))[:, None] * across  # the wind y-axis, pointing out of the turn
    share = dot(side, outward) / -dot(lift, outward)
    return window_mean(t, window, dot(side, across)), PERCENT * window_mean(t, window, share)


def trim_lift_terms(case: Case, start: Start, bank_rad: float) -> tuple[float, float, float]:
    """JSBSim's trim of the case's aircraft at ``start`` and ``bank_rad`` (rad): C_L of CLq and CLDe, beta (deg)."""
    with jsbsim_instance(case.aircraft) as (fdm, log):
        apply_settings(fdm, case.jsbsim_properties)
        prepare(fdm, start, bank_rad, log)
        q_s = fdm["aero/qbar-psf"] * fdm["metrics/Sw-sqft"]
        return (
            float(fdm["aero/coefficient/CLq"] / q_s),
            float(fdm["aero/coefficient/CLDe"] / q_s),
            float(fdm["aero/beta-deg"]),
        )


def turn_trim_lift_terms(stem: str) -> tuple[float, float, float]:
    """A turn's steady-turn trim (``do_trim(5)``) against the straight trim at the same C_L (at V sqrt(cos(phi))).

    The differences in the C_L of ``CLq`` (pitch rate) and ``CLDe`` (elevator), and the turn trim's |sideslip| (deg).
    """
    result = replayed(stem)
    case, bank = result.case, case_bank_rad(result.case)
    turn = trim_lift_terms(case, case.start, bank)
    speed = straight_equivalent_airspeed_mps(result.parameters.trim.true_airspeed_mps, bank)
    straight = trim_lift_terms(case, replace(case.start, airspeed_mps=speed, airspeed_kind="true"), 0.0)
    return turn[0] - straight[0], turn[1] - straight[1], abs(turn[2])


def drag_against_straight_polar(stem: str) -> float:
    """JSBSim's mean C_D in a turn's window against the replay's straight-trim polar at its mean C_L (%)."""
    result = replayed(stem)
    t, window = result.jsbsim.trajectory, result.case.window
    parameters = result.flight("point_mass").parameters
    lift = window_mean(t, window, t["lift_coefficient"])
    polar = parameters["zero_lift_drag_coefficient"] + parameters["induced_drag_factor"] * lift * lift
    return relative_percent(window_mean(t, window, t["drag_coefficient"]), polar)


def turn_trims_as_straight(case: Case) -> Callable[[Start, float], TrimPoint]:
    """A replay's trim function that gives JSBSim's steady-turn trims at the case's bank instead of straight ones.

    The replay's calibration asks for straight trims at V sqrt(cos(phi)) (the case's C_L); the turn trim
    with that C_L is at V: each asked speed is divided by sqrt(cos(phi)).
    """
    bank = case_bank_rad(case)
    scale = 1.0 / math.sqrt(math.cos(bank))
    return lambda start, _: trim_at(
        case.aircraft, replace(start, airspeed_mps=start.airspeed_mps * scale), bank, case.jsbsim_properties
    )


def turn_trim_calibration(stem: str) -> tuple[float, float]:
    """The replay's point mass calibrated from JSBSim's steady-turn trims: turn rate and radius against JSBSim's (%)."""
    result = replayed(stem)
    model = replay_point_mass(result, turn_trims_as_straight(result.case))
    flown = figures_of(result, fly_point_mass(result, model, replay_inputs(result), result.case.duration_s))
    jsbsim_figures = result.flight("jsbsim").figures
    return (
        relative_percent(flown["turn_rate"], jsbsim_figures["turn_rate"]),
        relative_percent(flown["turn_radius"], jsbsim_figures["turn_radius"]),
    )


HELD_SPANS_S = ((60.0, 120.0), (200.0, 300.0))  # after the cases' 60 s, JSBSim's last attitude and thrust held


def radius_held_beyond(stem: str) -> tuple[float, ...]:
    """The replayed point mass flown on with JSBSim's last inputs held: its radius against JSBSim's (%).

    Over each of :data:`HELD_SPANS_S`, against JSBSim's radius in the case's window.
    """
    result = replayed(stem)
    duration = max(end for _, end in HELD_SPANS_S)
    flown = fly_point_mass(result, replay_point_mass(result), replay_inputs(result), duration)
    jsbsim_radius = result.flight("jsbsim").figures["turn_radius"]
    radii = []
    for start, end in HELD_SPANS_S:
        mask = window_mask(flown.time_s, start, end)
        radii.append(relative_percent(circle_fit(flown["east_m"][mask], flown["north_m"][mask])[2], jsbsim_radius))
    return tuple(radii)


def replay_altitude_change_ft(stem: str) -> float:
    """The replayed point mass's altitude change over the case (ft)."""
    return replayed(stem).flight("point_mass").figures["altitude_change"] / FT_TO_M


def back_side_of_drag_curve(stem: str) -> tuple[float, float]:
    """The replayed point mass's mean C_L in a turn's window and the minimum-drag C_L sqrt(C_D0/k) of its polar."""
    result = replayed(stem)
    flight = result.flight("point_mass")
    t, parameters = flight.trajectory, flight.parameters
    minimum_drag = math.sqrt(parameters["zero_lift_drag_coefficient"] / parameters["induced_drag_factor"])
    return window_mean(t, result.case.window, t["lift_coefficient"]), minimum_drag


# --- the list the READMEs cite -----------------------------------------------------------------------------

TURNS = ("c172p-turn-30", "c172p-turn-45", "c172p-turn-60")
C172P_SINGLE_CASES = ("c172p-climb", *TURNS)
THRUST_POINT = "c172p thrust at full throttle, 140 KTAS, 1000 ft"
ENGINE = "c172p engine at full throttle, full rich, 76 KCAS"


def measured(measure: Callable[[], Sequence[float]], *figures: tuple[str, str]) -> Measurement:
    """A :class:`Measurement` of ``figures``, each (label, format spec)."""
    return Measurement(tuple(Figure(label, spec) for label, spec in figures), measure)


def climb_measurements(stem: str) -> tuple[Measurement, ...]:
    """A climb case's altitude gain and fall of g."""
    return (
        measured(
            partial(climb_gain_and_gravity, stem),
            (f"{stem}: JSBSim's altitude gain, ft", ".0f"),
            (f"{stem}: fall of JSBSim's effective g over the climb, m/s^2", ".4f"),
            (f"{stem}: fall of JSBSim's effective g over the climb, %", ".2f"),
        ),
    )


def lift_line_measurements(stem: str) -> tuple[Measurement, ...]:
    """How far lift lines through wider and narrower sweeps miss JSBSim's trims at a case's condition."""
    return (
        measured(
            partial(lift_line_misses, stem),
            (f"{stem}: largest C_L miss of a lift line through straight trims at 60-125 KCAS", ".3f"),
            (f"{stem}: largest C_L miss of a lift line through +-10% of the case's speed", ".3f"),
            (f"{stem}: largest C_L miss of the replay's lift line (+-2%)", ".4f"),
        ),
    )


def attitude_measurements(stem: str) -> tuple[Measurement, ...]:
    """JSBSim's attitude in a turn's window, and the point mass fed JSBSim's theta instead of gamma + alpha."""
    return (
        measured(
            partial(turn_attitude, stem),
            (f"{stem}: JSBSim's pitch theta, deg", ".1f"),
            (f"{stem}: JSBSim's angle of attack, deg", ".1f"),
            (f"{stem}: asin(sin(alpha) cos(phi)) at JSBSim's means, deg", ".1f"),
            (f"{stem}: JSBSim's bank phi less its wind-axis bank mu, deg", ".2f"),
        ),
        measured(
            lambda: (fed_theta_turn_rate(stem),),
            (f"{stem}: point mass fed theta, turn rate against JSBSim's, %", "+.0f"),
        ),
    )


def turn_measurements(stem: str) -> tuple[Measurement, ...]:
    """Where a c172p turn's differences come from (validation/README.md)."""
    return (
        measured(
            partial(side_force_out_of_turn, stem),
            (f"{stem}: JSBSim's side force out of the turn, N", ".0f"),
            (f"{stem}: its horizontal part, % of the turning force", ".1f"),
        ),
        measured(
            partial(turn_trim_lift_terms, stem),
            (f"{stem}: C_L of CLq, steady-turn trim less straight trim at its C_L", "+.3f"),
            (f"{stem}: C_L of CLDe, steady-turn trim less straight trim at its C_L", "+.3f"),
            (f"{stem}: sideslip of JSBSim's steady-turn trim, deg", ".1f"),
        ),
        measured(
            lambda: (drag_against_straight_polar(stem),),
            (f"{stem}: JSBSim's C_D in the window against the replay's straight-trim polar, %", "+.1f"),
        ),
    )


def drift_measurements(stem: str) -> tuple[Measurement, ...]:
    """The replayed point mass flown on beyond the case with JSBSim's last inputs held, and its altitude change."""
    return (
        measured(
            partial(radius_held_beyond, stem),
            *(
                (f"{stem}: radius with JSBSim's last inputs held, {a:g}-{b:g} s, against JSBSim's, %", "+.1f")
                for a, b in HELD_SPANS_S
            ),
        ),
        measured(
            lambda: (replay_altitude_change_ft(stem),), (f"{stem}: replayed point mass's altitude change, ft", "+.0f")
        ),
    )


def high_climb_measurements(weight: str) -> tuple[Measurement, ...]:
    """An 8000-ft c172p climb's thrust and drag against JSBSim's."""
    where = f"c172p-climbs 8000 ft, {weight}"
    return (
        measured(
            partial(high_climb_thrust_and_drag, weight),
            (f"{where}: point mass's predicted thrust against JSBSim's (window), %", "+.1f"),
            (f"{where}: preset polar's C_D at JSBSim's trimmed C_L against JSBSim's C_D, %", "+.1f"),
        ),
    )


MEASUREMENTS: tuple[Measurement, ...] = (
    measured(
        start_order,
        ("c172p 95 KCAS at 3000 ft, latitude set after ic/vc-kts: JSBSim's KCAS", ".1f"),
        ("c172p 95 KCAS at 3000 ft, latitude set first: JSBSim's KCAS", ".1f"),
    ),
    measured(
        lambda: (crosswind_trim_sideslip_deg(),),
        ("c172p straight trim at 95 KTAS, 3000 ft, 30 ft/s crosswind in the initial condition: sideslip, deg", ".1f"),
    ),
    *climb_measurements("c172p-climb"),
    *climb_measurements("737-climb"),
    measured(
        partial(constant_density_climb, "737-climb"),
        ("737-climb: over-lift of the start's density at the end of the climb, %", ".0f"),
        ("737-climb: replayed point mass in constant density, climb rate against the ISA's, %", "+.1f"),
        ("737-climb: replayed point mass in constant density, flight-path angle less the ISA's, deg", "+.2f"),
    ),
    measured(
        lift_table_slopes,
        ("c172p lift table CLwbh: slope from alpha = 0 to 0.09 rad, /rad", ".1f"),
        ("c172p lift table CLwbh: slope from alpha = 0.09 to 0.10 rad, /rad", ".1f"),
        ("c172p lift table CLwbh: slope from alpha = 0.10 to 0.12 rad, /rad", ".1f"),
    ),
    *lift_line_measurements("c172p-climb"),
    *lift_line_measurements("c172p-turn-60"),
    measured(
        lambda: (largest_local_lift_miss(C172P_SINGLE_CASES),),
        ("c172p single cases: largest C_L miss of the replays' lift lines (+-2%)", ".4f"),
    ),
    measured(
        partial(climb_polar, "c172p-climb"),
        ("c172p-climb: replay's polar C_D0", ".4f"),
        ("c172p-climb: replay's polar k", ".3f"),
    ),
    *(m for stem in TURNS for m in attitude_measurements(stem)),
    measured(
        partial(fed_phi_turn, "c172p-turn-60"),
        ("c172p-turn-60: point mass fed phi instead of mu, turn rate against JSBSim's, %", "+.1f"),
        ("c172p-turn-60: point mass fed phi instead of mu, turn radius against JSBSim's, %", "+.1f"),
    ),
    measured(
        engine_at_altitude,
        (f"{ENGINE}: thrust lost from 7000 to 9000 ft, %", ".0f"),
        (f"{ENGINE}: lowest altitude without thrust, ft", ".0f"),
        (f"{ENGINE}: power at 9000 ft, hp", ".1f"),
        (f"{ENGINE}: power at 10000 ft, hp", ".1f"),
    ),
    *high_climb_measurements("2000 lb"),
    *high_climb_measurements("2400 lb"),
    *(m for stem in TURNS for m in turn_measurements(stem)),
    measured(
        partial(turn_trim_calibration, "c172p-turn-60"),
        ("c172p-turn-60: point mass calibrated from steady-turn trims, turn rate against JSBSim's, %", "+.1f"),
        ("c172p-turn-60: point mass calibrated from steady-turn trims, turn radius against JSBSim's, %", "+.1f"),
    ),
    *(m for stem in ("c172p-turn-45", "c172p-turn-60") for m in drift_measurements(stem)),
    measured(
        partial(back_side_of_drag_curve, "c172p-turn-60"),
        ("c172p-turn-60: replayed point mass's C_L in the window", ".2f"),
        ("c172p-turn-60: minimum-drag C_L sqrt(C_D0/k) of the replay's polar", ".2f"),
    ),
    measured(
        envelope_fit_with_slow_speeds,
        ("c172p envelope fit with 50 and 55 KCAS in: lift slope, /rad", ".2f"),
        ("c172p envelope fit with 50 and 55 KCAS in: largest C_L residual", ".2f"),
    ),
    measured(
        centres_of_gravity,
        ("c172p centre of gravity at 1880 lb, in", ".1f"),
        ("c172p centre of gravity at 2400 lb, in", ".1f"),
        ("737 centre of gravity at 90000 lb, in", ".0f"),
        ("737 centre of gravity at 118000 lb, in", ".0f"),
    ),
    measured(
        thrust_order_dependence,
        ("c172p thrust at 144 shuffled points, with the reset: largest difference from a fresh JSBSim's, N", ".0e"),
        ("737 thrust at 144 shuffled points, with the reset: largest difference from a fresh JSBSim's, N", ".0e"),
        ("c172p thrust at 144 shuffled points, run_ic alone: largest difference from a fresh JSBSim's, N", ".0f"),
    ),
    measured(
        propeller_second_solution,
        (f"{THRUST_POINT}: a fresh JSBSim, N", ".0f"),
        (f"{THRUST_POINT}: after a point at 150 KTAS, run_ic alone, N", ".0f"),
        (f"{THRUST_POINT}: after a point at 150 KTAS, with the reset, N", ".0f"),
    ),
)


def labels() -> list[str]:
    """Every figure's label, in the order printed."""
    return [figure.label for measurement in MEASUREMENTS for figure in measurement.figures]


def main() -> int:
    """Print every figure of :data:`MEASUREMENTS`, ``LABEL: VALUE``; exit 1 with one line where one cannot be made.

    The first line names the JSBSim version measured.
    """
    print(f"jsbsim version: {jsbsim_version()}", flush=True)
    for measurement in MEASUREMENTS:
        try:
            values = measurement.measure()
        except (MeasurementError, JsbsimError, CalibrationError, PredictionError) as error:
            print(f"error: {measurement.figures[0].label}: {error}", file=sys.stderr)
            return 1
        for figure, value in zip(measurement.figures, values, strict=True):
            print(f"{figure.label}: {value:{figure.spec}}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
