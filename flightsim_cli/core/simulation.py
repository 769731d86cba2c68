"""The simulation loop: integrate a model under its inputs from an initial state, at a fixed step.

It stops at the duration, at ground contact (altitude <= 0, located by linear interpolation within the last
step) or on a non-finite state (:class:`SimulationDivergedError`). Ctrl-C ends the loop early with the samples
so far (termination ``"interrupted"``), so the caller can keep them as a partial result.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np

from flightsim_cli.core.channels import InputChannels
from flightsim_cli.core.dynamics import Dynamics, FlightModel, StageInputArrays, StageInputs
from flightsim_cli.core.integrators import State, StepFn
from flightsim_cli.core.trajectory import Trajectory
from flightsim_cli.core.vehicle import InitialState
from flightsim_cli.core.wind import CALM, Wind

Termination = Literal["duration", "ground_contact", "interrupted"]
STATE_NAMES = ("east_m", "north_m", "altitude_m", "velocity_east_mps", "velocity_north_mps", "velocity_up_mps")


class SimulationDivergedError(ArithmeticError):
    """The state became non-finite at ``time_s`` (s); ``quantities`` names the offending state components."""

    def __init__(self, time_s: float, quantities: dict[str, float]) -> None:
        self.time_s = time_s
        self.quantities = quantities
        names = ", ".join(f"{name}={value}" for name, value in quantities.items())
        super().__init__(f"the simulation diverged at t = {time_s:.6g} s: non-finite {names}")


@dataclass(frozen=True)
class SimulationResult:
    """The logged trajectory, why the run stopped, and how many integration steps it took."""

    trajectory: Trajectory
    termination: Termination
    steps: int


CHUNK_STEPS = 4096  # stage inputs are prepared this many steps at a time, so memory stays bounded


def step_count(duration_s: float, dt_s: float) -> int:
    """Number of steps of ``dt_s`` (s) to cover ``duration_s`` (s); the last one may be shorter."""
    return max(1, math.ceil(duration_s / dt_s - 1e-9))


def step_times(duration_s: float, dt_s: float, first: int = 0, last: int | None = None) -> np.ndarray:
    """Step boundaries ``first * dt ... last * dt`` (s), the final boundary of the run being ``duration_s``."""
    n_steps = step_count(duration_s, dt_s)
    last = n_steps if last is None else last
    times = np.arange(first, last + 1, dtype=float) * dt_s
    if last == n_steps:
        times[-1] = duration_s
    return times


def stage_inputs(inputs: InputChannels, time_s: np.ndarray) -> StageInputArrays:
    """Thrust (N) and the sines and cosines of pitch and bank at ``time_s``, vectorised."""
    pitch = inputs.pitch_rad(time_s)
    bank = inputs.bank_rad(time_s)
    return time_s, inputs.thrust_n(time_s), np.sin(pitch), np.cos(pitch), np.sin(bank), np.cos(bank)


def _chunk(
    inputs: InputChannels, duration_s: float, dt_s: float, first: int, last: int
) -> tuple[list[float], list[StageInputs]]:
    """Step boundaries and stage inputs (start, middle, end of each step) for steps ``first`` to ``last``.

    Returned as Python floats and tuples: numpy scalars would make every operation in the loop slow.
    """
    times = step_times(duration_s, dt_s, first, last)
    grid = np.empty(2 * len(times) - 1)
    grid[0::2] = times
    grid[1::2] = 0.5 * (times[:-1] + times[1:])
    columns = (column.tolist() for column in stage_inputs(inputs, grid))
    return times.tolist(), list(zip(*columns, strict=True))


def initial_state_vector(initial: InitialState, wind: Wind = CALM) -> State:
    """(x, y, z, vx, vy, vz) in the world frame (m, m/s) from the initial state.

    The initial speed and vertical speed are relative to the air: the ground velocity adds the ``wind`` at
    the start, so a flight trimmed in calm air is trimmed in a steady wind too (and drifts with it).
    """
    psi = initial.heading_rad
    state = (
        initial.east_m,
        initial.north_m,
        initial.height_m,
        initial.speed_mps * math.sin(psi),
        initial.speed_mps * math.cos(psi),
        initial.vertical_speed_mps,
    )
    if wind.is_calm:
        return state
    we, wn, wu = wind.function()(0.0, state[0], state[1], state[2])
    return (state[0], state[1], state[2], state[3] + we, state[4] + wn, state[5] + wu)


def model_wind(model: FlightModel) -> Wind:
    """The wind of the model's world (``model.world.wind``); calm for a model without a world (a test double)."""
    world = getattr(model, "world", None)
    return getattr(world, "wind", CALM)


def simulate(
    model: FlightModel,
    inputs: InputChannels,
    initial: InitialState,
    duration_s: float,
    dt_s: float,
    step: StepFn,
    log_every_steps: int = 1,
    progress: Callable[[float], None] | None = None,
) -> SimulationResult:
    """Integrate ``model`` from ``initial`` for ``duration_s`` (s) at step ``dt_s`` (s), keeping every n-th state.

    ``progress`` (if given) is called with the simulated time about a hundred times during the run.
    """
    dynamics = model.prepare(initial.heading_rad)
    acc = dynamics.acceleration
    n_steps = step_count(duration_s, dt_s)
    state = initial_state_vector(initial, model_wind(model))
    logged_t, logged = [0.0], [state]
    report_every = max(1, n_steps // 100)
    termination: Termination = "duration"
    t_state, steps_done = 0.0, 0
    try:
        for first in range(0, n_steps, CHUNK_STEPS):
            t, u = _chunk(inputs, duration_s, dt_s, first, min(first + CHUNK_STEPS, n_steps))
            for k in range(len(t) - 1):
                previous = state
                state = step(acc, u[2 * k], u[2 * k + 1], u[2 * k + 2], t[k + 1] - t[k], previous)
                steps_done, t_state = first + k + 1, t[k + 1]
                if not math.isfinite(sum(state)):
                    bad = {name: v for name, v in zip(STATE_NAMES, state, strict=True) if not math.isfinite(v)}
                    raise SimulationDivergedError(t_state, bad)
                if state[2] <= 0.0:
                    fraction = previous[2] / (previous[2] - state[2])
                    t_state = t[k] + fraction * (t[k + 1] - t[k])
                    state = tuple(a + fraction * (b - a) for a, b in zip(previous, state, strict=True))  # type: ignore[assignment]
                    termination = "ground_contact"
                    break
                if steps_done % log_every_steps == 0:
                    logged_t.append(t_state)
                    logged.append(state)
                if progress is not None and steps_done % report_every == 0:
                    progress(t_state)
            if termination == "ground_contact":
                break
    except KeyboardInterrupt:
        termination = "interrupted"
    if logged_t[-1] != t_state:
        logged_t.append(t_state)
        logged.append(state)
    trajectory = build_trajectory(dynamics, inputs, np.array(logged_t), np.array(logged).T)
    return SimulationResult(trajectory, termination, steps_done)


def build_trajectory(dynamics: Dynamics, inputs: InputChannels, time_s: np.ndarray, state: np.ndarray) -> Trajectory:
    """The full state record (:data:`~flightsim_cli.core.trajectory.COLUMNS`) from states of shape (6, N)."""
    position, velocity = state[:3], state[3:]
    u = stage_inputs(inputs, time_s)
    d = dynamics.diagnostics(u, position, velocity)
    ground_speed = np.hypot(velocity[0], velocity[1])
    columns = {
        "time_s": time_s,
        "east_m": position[0],
        "north_m": position[1],
        "altitude_m": position[2],
        "velocity_east_mps": velocity[0],
        "velocity_north_mps": velocity[1],
        "velocity_up_mps": velocity[2],
        "speed_mps": np.sqrt(ground_speed**2 + velocity[2] ** 2),
        "ground_speed_mps": ground_speed,
        "airspeed_mps": d.airspeed_mps,
        "pitch_rad": inputs.pitch_rad(time_s),
        "bank_rad": inputs.bank_rad(time_s),
        "heading_rad": np.mod(d.heading_rad, 2 * np.pi),
        "track_rad": np.mod(np.arctan2(velocity[0], velocity[1]), 2 * np.pi),
        "flight_path_rad": np.arctan2(velocity[2], ground_speed),
        "angle_of_attack_rad": d.angle_of_attack_rad,
        "pitch_rate_radps": inputs.pitch_rad.rate(time_s),
        "roll_rate_radps": inputs.bank_rad.rate(time_s),
        "thrust_n": u[1],
        "lift_n": d.lift_n,
        "drag_n": d.drag_n,
        "weight_n": d.weight_n,
        "f_vertical_n": d.f_vertical_n,
        "f_forward_n": d.f_forward_n,
        "f_side_n": d.f_side_n,
        "accel_east_mps2": d.acceleration_mps2[0],
        "accel_north_mps2": d.acceleration_mps2[1],
        "accel_up_mps2": d.acceleration_mps2[2],
        "load_factor": load_factor(d.lift_n, d.weight_n),
        "density_kgpm3": d.density_kgpm3,
        "wind_east_mps": d.wind_mps[0],
        "wind_north_mps": d.wind_mps[1],
        "wind_up_mps": d.wind_mps[2],
        "lift_coefficient": d.lift_coefficient,
        "drag_coefficient": d.drag_coefficient,
    }
    return Trajectory({name: np.asarray(values, dtype=float) for name, values in columns.items()})


def load_factor(lift_n: np.ndarray, weight_n: np.ndarray) -> np.ndarray:
    """Lift over weight (1); NaN where there is no weight (a world with g = 0), without numpy's divide warning."""
    return np.divide(lift_n, weight_n, out=np.full(np.shape(lift_n), np.nan), where=weight_n != 0.0)
