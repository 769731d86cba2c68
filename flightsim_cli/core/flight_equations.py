"""The equations of motion of one flight, as kernels: what the compiled loop integrates and the log reports.

:func:`acceleration` evaluates the wind at the instant and the model's forces of the air-relative velocity
(:func:`~flightsim_cli.core.paper_model.paper_forces` or
:func:`~flightsim_cli.core.point_mass_model.point_mass_forces`); :func:`diagnose` the same kernels' forces,
coefficients and angles at a logged sample, so the log shows what was integrated. :class:`FlightDynamics` is
the :class:`~flightsim_cli.core.dynamics.Dynamics` of both models: their constants and the wind's gust samples,
with the kernels callable from Python (plain, not compiled) and the diagnostics of many samples compiled.
"""

from __future__ import annotations

import math

import numpy as np

from flightsim_cli.core.dynamics import (
    MODEL_PAPER,
    MODEL_POINT_MASS,
    AircraftConstants,
    Diagnostics,
    FlightConstants,
    FlightModel,
    StageInputArrays,
    StageInputs,
)
from flightsim_cli.core.jit import compiled, inlined_kernel, kernel
from flightsim_cli.core.paper_model import along_heading, paper_forces, weight_n
from flightsim_cli.core.point_mass_model import point_mass_air_data, point_mass_forces
from flightsim_cli.core.vehicle import LiftDragPolar, air_constants, gravity_at
from flightsim_cli.core.wind import wind_mps


@inlined_kernel
def acceleration(
    c: FlightConstants,
    gusts: np.ndarray,
    u: StageInputs,
    x: float,  # noqa: ARG001
    y: float,  # noqa: ARG001
    z: float,
    vx: float,
    vy: float,
    vz: float,
) -> tuple[float, float, float]:
    """World-frame acceleration (m/s^2) at stage inputs ``u``, position (m) and ground velocity (m/s).

    The model's forces see the air-relative velocity v - w, w the wind at the time ``u[0]`` and height ``z``.
    (``x`` and ``y`` are part of the signature: no wind or model of the core depends on them.)
    """
    we, wn, wu = wind_mps(c.wind, gusts, u[0], z)
    if c.aircraft.model == MODEL_PAPER:
        return paper_forces(c.aircraft, c.air, u, z, vx - we, vy - wn)[0]
    return point_mass_forces(c.aircraft, c.air, u, z, vx - we, vy - wn, vz - wu)[0]


@kernel
def air_data(
    c: FlightConstants,
    gusts: np.ndarray,
    t_s: float,
    x: float,  # noqa: ARG001 - the state's, though no wind or model depends on it
    y: float,  # noqa: ARG001
    z: float,
    vx: float,
    vy: float,
    vz: float,
) -> tuple[float, float]:
    """The airspeed (m/s) the model's forces use and the nose's heading (rad) at one state: what holds read.

    The paper's V = (v - w) . i and its fixed heading; the point-mass model's |v - w| and its chi.
    """
    we, wn, wu = wind_mps(c.wind, gusts, t_s, z)
    a = c.aircraft
    if a.model == MODEL_PAPER:
        return along_heading(vx - we, vy - wn, a.sin_heading, a.cos_heading), a.heading_rad
    return point_mass_air_data(a.heading_rad, vx - we, vy - wn, vz - wu)


# The rows of diagnose's output, in order: the fields of Diagnostics (vectors as three rows each).
DIAGNOSTIC_ROWS = (
    "airspeed_mps",
    "density_kgpm3",
    "heading_rad",
    "angle_of_attack_rad",
    "lift_n",
    "drag_n",
    "weight_n",
    "f_vertical_n",
    "f_forward_n",
    "f_side_n",
    "accel_east_mps2",
    "accel_north_mps2",
    "accel_up_mps2",
    "wind_east_mps",
    "wind_north_mps",
    "wind_up_mps",
    "lift_coefficient",
    "drag_coefficient",
)


@kernel
def diagnose(
    c: FlightConstants, gusts: np.ndarray, u: StageInputs, state: tuple[float, ...], out: np.ndarray, i: int
) -> None:
    """The model's forces and derived quantities at one sample, into column ``i`` of ``out`` (:data:`DIAGNOSTIC_ROWS`).

    ``state`` is (x, y, z, vx, vy, vz) (m, m/s). The paper's model reports its eqs. (15)-(17) resultants, its
    alpha (the pitch) and its fixed C_L and A C_D / S; the point-mass model its resultant's up component and
    horizontal components along and to the right of chi, and L/(qS), D/(qS).
    """
    z, vx, vy, vz = state[2], state[3], state[4], state[5]
    we, wn, wu = wind_mps(c.wind, gusts, u[0], z)
    a = c.aircraft
    if a.model == MODEL_PAPER:
        acc, speed, density, lift, drag, weight, vertical, forward, side = paper_forces(
            a, c.air, u, z, vx - we, vy - wn
        )
        heading, alpha = a.heading_rad, math.atan2(u[2], u[3])
        cl, cd = a.lift_coefficient, a.drag_coefficient * a.frontal_area_m2 / a.wing_area_m2
    else:
        acc, speed, sx, cx, alpha, cl, cd, lift, drag, density = point_mass_forces(
            a, c.air, u, z, vx - we, vy - wn, vz - wu
        )
        horizontal = vx - we != 0.0 or vy - wn != 0.0
        heading = math.atan2(vx - we, vy - wn) if horizontal else a.heading_rad
        weight = weight_n(a.mass_kg, gravity_at(c.air, z))
        fe, fn, vertical = acc[0] * a.mass_kg, acc[1] * a.mass_kg, acc[2] * a.mass_kg
        forward, side = fe * sx + fn * cx, fe * cx - fn * sx
    row = (speed, density, heading, alpha, lift, drag, weight, vertical, forward, side)
    for k in range(10):
        out[k, i] = row[k]
    out[10, i], out[11, i], out[12, i] = acc
    out[13, i], out[14, i], out[15, i] = we, wn, wu
    out[16, i], out[17, i] = cl, cd


def _diagnostic_columns(
    c: FlightConstants, gusts: np.ndarray, u: np.ndarray, state: np.ndarray, out: np.ndarray
) -> None:
    """:func:`diagnose` at every sample into ``out``: inputs ``u`` (6, N), states (6, N), :data:`DIAGNOSTIC_ROWS`."""
    for i in range(u.shape[1]):
        sample = (u[0, i], u[1, i], u[2, i], u[3, i], u[4, i], u[5, i])
        s = (state[0, i], state[1, i], state[2, i], state[3, i], state[4, i], state[5, i])
        diagnose(c, gusts, sample, s, out, i)


class FlightDynamics:
    """The :class:`~flightsim_cli.core.dynamics.Dynamics` of both models: constants, gusts and the kernels."""

    def __init__(self, constants: FlightConstants, gusts: np.ndarray, heading_rad: float) -> None:
        self.constants, self.gusts, self.heading_rad = constants, gusts, heading_rad

    def acceleration(
        self, u: StageInputs, x: float, y: float, z: float, vx: float, vy: float, vz: float
    ) -> tuple[float, float, float]:
        """World-frame acceleration (m/s^2) at stage inputs ``u``, position (m) and velocity (m/s): the kernel."""
        return acceleration(self.constants, self.gusts, u, x, y, z, vx, vy, vz)

    def air_data(
        self, t_s: float, x: float, y: float, z: float, vx: float, vy: float, vz: float
    ) -> tuple[float, float]:
        """The airspeed (m/s) and heading (rad) the holds read: :func:`air_data`."""
        return air_data(self.constants, self.gusts, t_s, x, y, z, vx, vy, vz)

    def diagnostics(self, u: StageInputArrays, position: np.ndarray, velocity: np.ndarray) -> Diagnostics:
        """The model's forces and derived quantities along a trajectory (:func:`diagnose`, compiled over samples)."""
        stage = np.array(np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in u)), dtype=float)
        state = np.ascontiguousarray(np.concatenate([position, velocity]), dtype=float)
        stage6, state6 = stage.reshape(6, -1), state.reshape(6, -1)
        rows = np.empty((len(DIAGNOSTIC_ROWS), stage6.shape[1]))  # see :func:`~flightsim_cli.core.jit.compiled`
        compiled(_diagnostic_columns)(self.constants, self.gusts, stage6, state6, rows)
        named = dict(zip(DIAGNOSTIC_ROWS, rows, strict=True))
        return Diagnostics(
            airspeed_mps=named["airspeed_mps"],
            density_kgpm3=named["density_kgpm3"],
            heading_rad=named["heading_rad"],
            angle_of_attack_rad=named["angle_of_attack_rad"],
            lift_n=named["lift_n"],
            drag_n=named["drag_n"],
            weight_n=named["weight_n"],
            f_vertical_n=named["f_vertical_n"],
            f_forward_n=named["f_forward_n"],
            f_side_n=named["f_side_n"],
            acceleration_mps2=rows[10:13],
            wind_mps=rows[13:16],
            lift_coefficient=named["lift_coefficient"],
            drag_coefficient=named["drag_coefficient"],
        )


def flight_dynamics(
    model: FlightModel, heading_rad: float, *, along_body: bool = False, polar: LiftDragPolar | None = None
) -> FlightDynamics:
    """The dynamics of ``model`` (a paper model, or with a ``polar`` the point-mass model) from ``heading_rad``.

    ``model`` has the ``aircraft`` and ``world`` of :class:`~flightsim_cli.core.paper_model.PaperModel`; the
    wind's turbulence must be generated (:meth:`~flightsim_cli.core.wind.Wind.with_gusts`).
    """
    aircraft, world = model.aircraft, model.world  # type: ignore[attr-defined]
    nan = math.nan
    p = polar or LiftDragPolar(nan, nan, nan, nan, nan, nan)
    constants = AircraftConstants(
        model=MODEL_PAPER if polar is None else MODEL_POINT_MASS,
        along_body=along_body,
        heading_rad=float(heading_rad),
        sin_heading=math.sin(heading_rad),
        cos_heading=math.cos(heading_rad),
        mass_kg=float(aircraft.mass_kg),
        inv_mass_per_kg=1.0 / aircraft.mass_kg,
        wing_area_m2=float(aircraft.wing_area_m2),
        frontal_area_m2=float(aircraft.frontal_area_m2),
        lift_coefficient=float(aircraft.lift_coefficient),
        drag_coefficient=float(aircraft.drag_coefficient),
        lift_coefficient_at_zero_alpha=float(p.lift_coefficient_at_zero_alpha),
        lift_slope_per_rad=float(p.lift_slope_per_rad),
        max_lift_coefficient=float(p.max_lift_coefficient),
        min_lift_coefficient=float(p.min_lift_coefficient),
        zero_lift_drag_coefficient=float(p.zero_lift_drag_coefficient),
        induced_drag_factor=float(p.induced_drag_factor),
    )
    wind, gusts = world.wind.constants()
    return FlightDynamics(FlightConstants(constants, air_constants(world), wind), gusts, heading_rad)
