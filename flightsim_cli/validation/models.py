"""Our models, built from JSBSim's trimmed aircraft and flown through JSBSim's flight.

A model is registered by name with :func:`register_model`: a function that builds a
:class:`~flightsim_cli.core.dynamics.FlightModel` (or a :class:`BuiltModel`: the model with the parameters it
was given, to print) from a :class:`ModelContext` (the case, the parameters derived from JSBSim's trim, and
a way to ask JSBSim for more trims, for models that are calibrated), and a function that gives its inputs
from JSBSim's recorded flight. A case lists the models it compares by name.

Derived parameters (:func:`derive_parameters`), all at the case's start, after JSBSim's trim:

* mass m: ``inertia/mass-slugs``; wing area S: ``metrics/Sw-sqft``;
* C_L = L / (q S) and C_D = D / (q S) from JSBSim's wind-axis lift ``forces/fwz-aero-lbs``, drag
  ``forces/fwx-aero-lbs`` and dynamic pressure ``aero/qbar-psf``. In a level turn the trim is JSBSim's
  steady turn at the case's bank, so C_L carries the turn's load factor;
* frontal area A = S, by convention: the paper's drag is D = 1/2 rho V^2 A C_D (eq. 2) with A the frontal
  area, and with A = S that D equals JSBSim's trimmed drag, which is what matters. (A true frontal area
  would need a C_D referred to it; JSBSim's coefficients are referred to S.);
* gravity g: the effective gravity at the start (gravitation less the centrifugal part of Earth's rotation,
  :func:`flightsim_cli.validation.jsbsim_flight.effective_gravity_mps2`), about 0.35% below standard gravity: the weight
  JSBSim's trimmed lift balances, so that our model's trim is JSBSim's trim;
* density: ``atmosphere/rho-slugs_ft3`` at the start, held constant (the paper's assumption; the
  point-mass model flies in the standard atmosphere instead, below);
* the ground at mean sea level (JSBSim's terrain elevation 0), so altitudes compare directly.

Inputs (:func:`jsbsim_inputs`): JSBSim's thrust history, and its pitch (theta) and bank (phi) histories as
the paper's alpha and phi, sampled every JSBSim step and interpolated linearly. The model flies the same
attitudes at the same thrust as JSBSim's aircraft, so any difference is the model's, not the pilot's. (The
paper's alpha is both the pitch and the angle of attack; feeding theta keeps its thrust direction right and
shows its lift-direction error, which is the model's.) The initial state is JSBSim's at t = 0: position,
horizontal speed, vertical speed, and the heading of the velocity (JSBSim's track; its nose is within the
trimmed sideslip of it), because the paper's model flies with the air coming from straight ahead.

The point-mass model (``point_mass``, :func:`build_point_mass`) is fed the same quantities *in its own
definitions* (:func:`jsbsim_wind_axis_inputs`): its pitch is the nose's angle above the horizon in the plane
of symmetry, so alpha = pitch - gamma, and its bank is the bank of the lift about the air-relative velocity
(the wind-axis bank mu). From JSBSim's flight that is pitch = gamma + alpha (``aero/alpha-rad``) and mu from
the direction of JSBSim's lift (:func:`wind_axis_angles`). JSBSim's Euler angles are not those: in a level
turn theta = asin(sin(alpha) cos(phi)) (2.4 deg for alpha = 4.9 deg at 60 deg of bank), and mu = phi - 0.09
deg there. (A replay of theta as the pitch under-lifts the model, which then turns 17% slower than JSBSim at
60 deg and 2% slower at 45 deg: ``make measurements``.) Open loop, like the paper's models: the model holds the
attitude and thrust JSBSim flew, and finds its own speed and flight path, so a difference in its lift or
drag shows as a difference in the figures. (Closing a loop on our model instead, holding JSBSim's speed and
altitude with its own pitch and thrust, would move those differences into the inputs, where no limit looks.)
It flies in the standard atmosphere (JSBSim's is the 1976 standard, which ours matches at every case's start
within 0.001%): the climbs gain 872 ft (c172p) and 4763 ft (737), and a constant density would over-lift the
737 by 16% at the end (+3.7% climb rate, +0.34 deg flight-path angle; ``make measurements`` prints these).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING

import numpy as np

from flightsim_cli.core.atmosphere import ConstantAtmosphere, StandardAtmosphere
from flightsim_cli.core.channels import Channel, InputChannels
from flightsim_cli.core.dynamics import FlightModel
from flightsim_cli.core.gravity import ConstantGravity
from flightsim_cli.core.integrators import INTEGRATORS
from flightsim_cli.core.paper_model import PaperModel
from flightsim_cli.core.point_mass_model import PointMassModel
from flightsim_cli.core.simulation import SimulationResult, simulate
from flightsim_cli.core.trajectory import Trajectory
from flightsim_cli.core.vehicle import Aircraft, InitialState, LiftDragPolar, World
from flightsim_cli.validation.calibration import calibrate_for_case, calibration_values, describe_calibration
from flightsim_cli.validation.jsbsim_flight import body_to_local
from flightsim_cli.validation.prediction import constant_density_world, paper_prediction_aircraft, standard_world

if TYPE_CHECKING:
    from flightsim_cli.validation.cases import Case, Start
    from flightsim_cli.validation.jsbsim_flight import TrimPoint


@dataclass(frozen=True)
class DerivedParameters:
    """Our models' parameters from JSBSim's trimmed aircraft at the case's start (SI; see the module doc)."""

    aircraft: str
    mass_kg: float
    wing_area_m2: float
    lift_coefficient: float
    drag_coefficient: float
    frontal_area_m2: float
    gravity_mps2: float
    density_kgpm3: float
    ground_altitude_m: float
    trim: TrimPoint


def derive_parameters(aircraft: str, trim: TrimPoint) -> DerivedParameters:
    """Mass, S, C_L, C_D, A = S, g and rho from JSBSim's trim (see the module docstring)."""
    return DerivedParameters(
        aircraft=aircraft,
        mass_kg=trim.mass_kg,
        wing_area_m2=trim.wing_area_m2,
        lift_coefficient=trim.lift_coefficient,
        drag_coefficient=trim.drag_coefficient,
        frontal_area_m2=trim.wing_area_m2,  # the convention A = S: D = q S C_D is JSBSim's trimmed drag
        gravity_mps2=trim.gravity_mps2,
        density_kgpm3=trim.density_kgpm3,
        ground_altitude_m=0.0,  # JSBSim's terrain is at sea level; altitude_m is height above it
        trim=trim,
    )


@dataclass(frozen=True)
class ModelContext:
    """What a model builder gets: the case, the derived parameters, and JSBSim trims on demand.

    ``trim_at(start, bank_rad)`` trims a fresh JSBSim instance of the case's aircraft at another start
    condition (e.g. other speeds, for a drag polar) and returns its :class:`TrimPoint`; it raises
    :class:`flightsim_cli.validation.jsbsim_flight.JsbsimError` when JSBSim cannot trim there.
    """

    case: Case
    parameters: DerivedParameters
    trim_at: Callable[[Start, float], TrimPoint]


@dataclass(frozen=True)
class BuiltModel:
    """A model as built for a case, with what it was given beyond the derived parameters (to print and keep).

    ``parameters`` are named SI numbers (units in the names; the reference file and the JSON keep them);
    ``description`` says in one line where they came from (the terminal and the report print it).
    """

    model: FlightModel
    parameters: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))
    description: str = ""


ModelBuilder = Callable[[ModelContext], FlightModel | BuiltModel]
InputsBuilder = Callable[[Trajectory], InputChannels]
InitialBuilder = Callable[[Trajectory], InitialState]
PredictionBuilder = Callable[[Aircraft, "Case"], PaperModel | PointMassModel]


def jsbsim_inputs(jsbsim: Trajectory) -> InputChannels:
    """JSBSim's thrust (N), pitch theta and bank phi (rad) histories as input channels, linear between samples."""
    time = jsbsim.time_s
    return InputChannels(
        thrust_n=Channel.from_samples(time, jsbsim["thrust_n"]),
        pitch_rad=Channel.from_samples(time, jsbsim["pitch_rad"]),
        bank_rad=Channel.from_samples(time, np.unwrap(jsbsim["bank_rad"])),
    )


def jsbsim_flight_path_inputs(jsbsim: Trajectory) -> InputChannels:
    """JSBSim's thrust (N), flight-path angle gamma (as the paper's alpha) and bank phi (rad) histories."""
    time = jsbsim.time_s
    return InputChannels(
        thrust_n=Channel.from_samples(time, jsbsim["thrust_n"]),
        pitch_rad=Channel.from_samples(time, jsbsim["flight_path_rad"]),
        bank_rad=Channel.from_samples(time, np.unwrap(jsbsim["bank_rad"])),
    )


def wind_axis_angles(jsbsim: Trajectory) -> tuple[np.ndarray, np.ndarray]:
    """The air-relative flight-path angle gamma and the wind-axis bank mu (rad) of a recorded JSBSim flight.

    gamma is the climb of the air-relative velocity v - w; mu is the angle of JSBSim's lift direction about
    that velocity, from the vertical plane through it (positive right): mu = atan2(e_L . r, e_L . n) with
    n = (-sin(gamma) sin(chi), -sin(gamma) cos(chi), cos(gamma)) and r = (cos(chi), -sin(chi), 0), the axes
    in which the point-mass model rolls its lift (:mod:`flightsim_cli.core.point_mass_model`). JSBSim's lift
    acts along minus the wind z-axis, which is (-sin(alpha), 0, cos(alpha)) in body axes whatever the
    sideslip (Stevens, Lewis & Johnson, *Aircraft Control and Simulation*, 3rd ed., sec. 2.3: the wind axes
    are the stability axes turned by beta about their z-axis); it is rotated to local axes with the Euler
    angles. For beta = 0 this is the textbook relation sin(mu) cos(gamma) = sin(phi) cos(theta).
    """
    east = jsbsim["velocity_east_mps"] - jsbsim["wind_east_mps"]
    north = jsbsim["velocity_north_mps"] - jsbsim["wind_north_mps"]
    up = jsbsim["velocity_up_mps"] - jsbsim["wind_up_mps"]
    gamma = np.arctan2(up, np.hypot(east, north))
    chi = np.arctan2(east, north)
    alpha = jsbsim["angle_of_attack_rad"]
    lift_east, lift_north, lift_up = body_to_local(
        jsbsim["bank_rad"],
        jsbsim["pitch_rad"],
        jsbsim["heading_rad"],
        np.sin(alpha),
        np.zeros_like(alpha),
        -np.cos(alpha),
    )
    sg, cg, sx, cx = np.sin(gamma), np.cos(gamma), np.sin(chi), np.cos(chi)
    along_n = -sg * sx * lift_east - sg * cx * lift_north + cg * lift_up
    along_r = cx * lift_east - sx * lift_north
    return gamma, np.arctan2(along_r, along_n)


def jsbsim_wind_axis_inputs(jsbsim: Trajectory) -> InputChannels:
    """JSBSim's thrust (N), pitch gamma + alpha and wind-axis bank mu (rad): the point-mass model's inputs."""
    time = jsbsim.time_s
    gamma, mu = wind_axis_angles(jsbsim)
    return InputChannels(
        thrust_n=Channel.from_samples(time, jsbsim["thrust_n"]),
        pitch_rad=Channel.from_samples(time, gamma + jsbsim["angle_of_attack_rad"]),
        bank_rad=Channel.from_samples(time, np.unwrap(mu)),
    )


def jsbsim_initial_state(jsbsim: Trajectory) -> InitialState:
    """JSBSim's state at t = 0: position, horizontal and vertical speed, heading of the velocity, attitude."""
    return InitialState(
        east_m=float(jsbsim["east_m"][0]),
        north_m=float(jsbsim["north_m"][0]),
        height_m=float(jsbsim["altitude_m"][0]),
        speed_mps=float(jsbsim["ground_speed_mps"][0]),
        vertical_speed_mps=float(jsbsim["velocity_up_mps"][0]),
        heading_rad=float(jsbsim["track_rad"][0]),
        pitch_rad=float(jsbsim["pitch_rad"][0]),
        bank_rad=float(jsbsim["bank_rad"][0]),
    )


@dataclass(frozen=True)
class ModelSpec:
    """A registered model: how to build it for a replay and for a prediction.

    For a replay: the builder, what it is fed, where it starts and which integrator flies it. For a
    prediction, ``predict`` builds it from the preset aircraft and the case (None: the model exists only as
    a replay pairing, as ``paper_gamma``).
    """

    name: str
    description: str
    build: ModelBuilder
    inputs: InputsBuilder = jsbsim_inputs
    initial: InitialBuilder = jsbsim_initial_state
    integrator: str = "rk4"
    predict: PredictionBuilder | None = None


MODELS: dict[str, ModelSpec] = {}


def register_model(
    name: str,
    description: str,
    *,
    inputs: InputsBuilder = jsbsim_inputs,
    initial: InitialBuilder = jsbsim_initial_state,
    integrator: str = "rk4",
    predict: PredictionBuilder | None = None,
) -> Callable[[ModelBuilder], ModelBuilder]:
    """Register the decorated builder as model ``name`` (what case files list under ``models``).

    The builder makes the replay's model; ``predict`` the prediction's (see :class:`ModelSpec`).
    """
    if integrator not in INTEGRATORS:
        raise ValueError(f"unknown integrator {integrator!r}; known: {', '.join(INTEGRATORS)}")

    def decorate(build: ModelBuilder) -> ModelBuilder:
        if name in MODELS:
            raise ValueError(f"a model named {name!r} is registered already")
        MODELS[name] = ModelSpec(name, description, build, inputs, initial, integrator, predict)
        return build

    return decorate


def paper_aircraft(parameters: DerivedParameters) -> Aircraft:
    """The paper's "flyable object" with the derived m, S, C_L, C_D and A."""
    return Aircraft(
        name=parameters.aircraft,
        mass_kg=parameters.mass_kg,
        wing_area_m2=parameters.wing_area_m2,
        lift_coefficient=parameters.lift_coefficient,
        drag_coefficient=parameters.drag_coefficient,
        frontal_area_m2=parameters.frontal_area_m2,
    )


def constant_world(parameters: DerivedParameters) -> World:
    """The paper's world: the derived g, the start's density held constant, the ground at sea level."""
    return World(
        gravity=ConstantGravity(parameters.gravity_mps2),
        atmosphere=ConstantAtmosphere(parameters.density_kgpm3),
        ground_altitude_m=parameters.ground_altitude_m,
    )


def case_bank_rad(case: Case) -> float:
    """The case's bank (rad): a level turn's, 0 for a climb."""
    return case.manoeuvre.bank_rad if case.manoeuvre.kind == "level_turn" else 0.0


@register_model(
    "paper",
    "the seed paper's model (Folfas, Kwok & Toh), F_forward along the body (sec. 4.2)",
    predict=lambda aircraft, case: PaperModel(paper_prediction_aircraft(aircraft, case), constant_density_world(case)),
)
def build_paper(context: ModelContext) -> FlightModel:
    """:class:`~flightsim_cli.core.paper_model.PaperModel` as flightsim runs it by default."""
    return PaperModel(paper_aircraft(context.parameters), constant_world(context.parameters))


# The same model as "paper"; only the pitch it is fed differs.
register_model(
    "paper_gamma",
    "the paper's model fed JSBSim's flight-path angle as its pitch: lift and drag where JSBSim's act",
    inputs=jsbsim_flight_path_inputs,
)(build_paper)


@register_model(
    "point_mass",
    "the point-mass model (wind axes, lift curve, drag polar), calibrated from JSBSim's straight trims near the case",
    inputs=jsbsim_wind_axis_inputs,
    predict=lambda aircraft, case: PointMassModel(aircraft, standard_world(case)),
)
def build_point_mass(context: ModelContext) -> BuiltModel:
    """:class:`~flightsim_cli.core.point_mass_model.PointMassModel` calibrated for the case, in the ISA.

    The lift curve, drag polar and stall limit come from JSBSim's straight trims at the case's altitude,
    weight and loading, near the lift coefficient the case flies
    (:func:`flightsim_cli.validation.calibration.calibrate_for_case`); mass, wing area and g are the derived
    parameters'.
    The fixed C_L and C_D (unused by the polar) are the case trim's, as for the paper's models.
    """
    p = context.parameters
    calibration = calibrate_for_case(
        p.aircraft, context.trim_at, context.case.start, p.trim.true_airspeed_mps, case_bank_rad(context.case)
    )
    polar = LiftDragPolar.from_zero_lift_angle(
        calibration.lift_slope_per_rad,
        calibration.zero_lift_angle_rad,
        calibration.max_lift_coefficient,
        calibration.zero_lift_drag_coefficient,
        calibration.induced_drag_factor,
    )
    aircraft = Aircraft(
        name=p.aircraft,
        mass_kg=p.mass_kg,
        wing_area_m2=p.wing_area_m2,
        lift_coefficient=p.lift_coefficient,
        drag_coefficient=p.drag_coefficient,
        frontal_area_m2=p.frontal_area_m2,
        polar=polar,
    )
    world = World(
        gravity=ConstantGravity(p.gravity_mps2), atmosphere=StandardAtmosphere(), ground_altitude_m=p.ground_altitude_m
    )
    return BuiltModel(
        PointMassModel(aircraft, world),
        MappingProxyType(calibration_values(calibration)),
        f"calibrated from {describe_calibration(calibration)}; density from the ISA (1976 standard atmosphere)",
    )


def build_model(spec: ModelSpec, context: ModelContext) -> BuiltModel:
    """Model ``spec`` built for the case, as a :class:`BuiltModel` whatever its builder returns."""
    built = spec.build(context)
    return built if isinstance(built, BuiltModel) else BuiltModel(built)


def fly_model(
    spec: ModelSpec, context: ModelContext, jsbsim: Trajectory, dt_s: float
) -> tuple[BuiltModel, SimulationResult]:
    """Build model ``spec`` and fly it from JSBSim's initial state with its inputs, at JSBSim's step ``dt_s`` (s).

    Every step is logged, so the model's samples fall on JSBSim's sample times.
    """
    built = build_model(spec, context)
    duration = float(jsbsim.time_s[-1] - jsbsim.time_s[0])
    simulation = simulate(
        built.model, spec.inputs(jsbsim), spec.initial(jsbsim), duration, dt_s, INTEGRATORS[spec.integrator]
    )
    if simulation.termination == "interrupted":
        raise KeyboardInterrupt  # Ctrl-C or SIGTERM while it flew: the suite stops (a cut flight is no replay)
    return built, simulation
