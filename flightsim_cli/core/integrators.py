"""Fixed-step integrators for x'' = a(u, x, x') with x, x' in the world frame (m, m/s).

Each step function takes a flight's constants and gust samples (the equations of
:func:`flightsim_cli.core.flight_equations.acceleration`), the stage inputs at the start, middle and end of the
step, the step dt (s) and the state (x, y, z, vx, vy, vz); it returns the state one step later. They are kernels
(:mod:`flightsim_cli.core.jit`): the simulation's compiled loop inlines them.

* classical Runge-Kutta (RK4): 4th order, four evaluations per step (Hairer, Norsett & Wanner,
  *Solving Ordinary Differential Equations I*, section II.1, table 1.2);
* semi-implicit (symplectic) Euler: velocity first, then position with the new velocity, one evaluation
  per step, 1st order; what game engines' physics ticks do (Hairer, Lubich & Wanner, *Geometric Numerical
  Integration*, section I.1.2).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from flightsim_cli.core.dynamics import FlightConstants, StageInputs
from flightsim_cli.core.flight_equations import acceleration
from flightsim_cli.core.jit import inlined_kernel

State = tuple[float, float, float, float, float, float]
StepFn = Callable[[FlightConstants, np.ndarray, StageInputs, StageInputs, StageInputs, float, State], State]


@inlined_kernel
def rk4_step(
    c: FlightConstants, gusts: np.ndarray, u0: StageInputs, u_mid: StageInputs, u1: StageInputs, dt: float, state: State
) -> State:
    """One classical RK4 step of the first-order system (x, v)' = (v, a)."""
    x, y, z, vx, vy, vz = state
    h = 0.5 * dt
    a1x, a1y, a1z = acceleration(c, gusts, u0, x, y, z, vx, vy, vz)
    v2x, v2y, v2z = vx + h * a1x, vy + h * a1y, vz + h * a1z
    a2x, a2y, a2z = acceleration(c, gusts, u_mid, x + h * vx, y + h * vy, z + h * vz, v2x, v2y, v2z)
    v3x, v3y, v3z = vx + h * a2x, vy + h * a2y, vz + h * a2z
    a3x, a3y, a3z = acceleration(c, gusts, u_mid, x + h * v2x, y + h * v2y, z + h * v2z, v3x, v3y, v3z)
    v4x, v4y, v4z = vx + dt * a3x, vy + dt * a3y, vz + dt * a3z
    a4x, a4y, a4z = acceleration(c, gusts, u1, x + dt * v3x, y + dt * v3y, z + dt * v3z, v4x, v4y, v4z)
    s = dt / 6.0
    return (
        x + s * (vx + 2.0 * v2x + 2.0 * v3x + v4x),
        y + s * (vy + 2.0 * v2y + 2.0 * v3y + v4y),
        z + s * (vz + 2.0 * v2z + 2.0 * v3z + v4z),
        vx + s * (a1x + 2.0 * a2x + 2.0 * a3x + a4x),
        vy + s * (a1y + 2.0 * a2y + 2.0 * a3y + a4y),
        vz + s * (a1z + 2.0 * a2z + 2.0 * a3z + a4z),
    )


@inlined_kernel
def semi_implicit_euler_step(
    c: FlightConstants,
    gusts: np.ndarray,
    u0: StageInputs,
    u_mid: StageInputs,  # noqa: ARG001 - the common step signature; Euler needs only the start
    u1: StageInputs,  # noqa: ARG001
    dt: float,
    state: State,
) -> State:
    """One semi-implicit Euler step: v1 = v0 + dt a(u0, x0, v0), then x1 = x0 + dt v1."""
    x, y, z, vx, vy, vz = state
    ax, ay, az = acceleration(c, gusts, u0, x, y, z, vx, vy, vz)
    vx, vy, vz = vx + dt * ax, vy + dt * ay, vz + dt * az
    return x + dt * vx, y + dt * vy, z + dt * vz, vx, vy, vz


INTEGRATORS: dict[str, StepFn] = {"rk4": rk4_step, "semi-implicit-euler": semi_implicit_euler_step}
RK4, SEMI_IMPLICIT_EULER = 0, 1  # the compiled loop's codes of the step functions, in INTEGRATORS' order


@inlined_kernel
def step(
    integrator: int,
    c: FlightConstants,
    gusts: np.ndarray,
    u0: StageInputs,
    u_mid: StageInputs,
    u1: StageInputs,
    dt: float,
    state: State,
) -> State:
    """One step of the integrator of code ``integrator`` (:data:`RK4` or :data:`SEMI_IMPLICIT_EULER`)."""
    if integrator == RK4:
        return rk4_step(c, gusts, u0, u_mid, u1, dt, state)
    return semi_implicit_euler_step(c, gusts, u0, u_mid, u1, dt, state)


def integrator_code(step_fn: StepFn) -> int:
    """The code of a step function of :data:`INTEGRATORS` (a ValueError for any other)."""
    return list(INTEGRATORS.values()).index(step_fn)
