"""The simulation loop: integrate a model under its inputs from an initial state, at a fixed step.

It stops at the duration, at ground contact (altitude <= 0, located by linear interpolation within the last
step) or on a non-finite state (:class:`SimulationDivergedError`). Ctrl-C ends the loop early with the samples
so far (termination ``"interrupted"``), so the caller can keep them as a partial result.

The steps run in a compiled loop (:func:`_run_steps`, numba; :mod:`flightsim_cli.core.jit`) over chunks of at
most :data:`CHUNK_STEPS` steps; between chunks the loop is back in Python, so a signal (Ctrl-C, SIGTERM) stops
it within a chunk and ``progress`` is called. The loop evaluates the inputs at every stage itself: the script's
channels, or the controller's laws (holds, a throttle: :func:`flightsim_cli.core.holds.advance`) once per step,
their state kept in an array the loop updates.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np

from flightsim_cli.core.channels import InputChannels
from flightsim_cli.core.dynamics import Dynamics, FlightConstants, FlightModel, StageInputArrays
from flightsim_cli.core.flight_equations import air_data
from flightsim_cli.core.holds import (
    BANK,
    NO_AIR,
    PITCH,
    THRUST,
    AirState,
    ControlArrays,
    ControlConstants,
    Controller,
    HoldError,
    advance,
    air_state,
    script_control,
    script_inputs,
    start_state,
)
from flightsim_cli.core.integrators import State, StepFn, integrator_code, step
from flightsim_cli.core.jit import compiled, inlined_kernel, kernel
from flightsim_cli.core.trajectory import Trajectory
from flightsim_cli.core.vehicle import AirConstants, InitialState, defined_altitudes
from flightsim_cli.core.wind import CALM, Wind

Termination = Literal["duration", "ground_contact", "interrupted"]
STATE_NAMES = ("east_m", "north_m", "altitude_m", "velocity_east_mps", "velocity_north_mps", "velocity_up_mps")


class SimulationDivergedError(ArithmeticError):
    """The state became non-finite at ``time_s`` (s); ``quantities`` names the offending state components.

    ``cause``, where known, says why (the step began at the edge of a model's altitudes: :func:`edge_note`).
    """

    def __init__(self, time_s: float, quantities: dict[str, float], cause: str = "") -> None:
        self.time_s = time_s
        self.quantities = quantities
        names = ", ".join(f"{name}={value}" for name, value in quantities.items())
        message = f"the simulation diverged at t = {time_s:.6g} s: non-finite {names}"
        super().__init__(f"{message}; {cause}" if cause else message)


@dataclass(frozen=True)
class SimulationResult:
    """The logged trajectory, why the run stopped, and how many integration steps it took."""

    trajectory: Trajectory
    termination: Termination
    steps: int


CHUNK_STEPS = 16384  # the compiled loop returns to Python at least this often (a signal, Ctrl-C, stops it then)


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
    step_fn: StepFn,
    log_every_steps: int = 1,
    progress: Callable[[float], None] | None = None,
    controller: Controller | None = None,
) -> SimulationResult:
    """Integrate ``model`` from ``initial`` for ``duration_s`` (s) at step ``dt_s`` (s), keeping every n-th state.

    ``step_fn`` is one of :data:`~flightsim_cli.core.integrators.INTEGRATORS`. The inputs are the script's
    ``inputs`` channels, evaluated exactly at every stage; or, with an active ``controller`` (holds, an engine
    at a throttle: :mod:`flightsim_cli.core.holds`), what the controller sets once per step (its free axes still
    follow ``inputs``), linear over the step. ``progress`` (if given) is called with the simulated time about a
    hundred times during the run.
    """
    flight = _prepare(model, inputs, initial, (duration_s, dt_s), step_fn, log_every_steps, controller, keep_log=True)
    termination, steps = _integrate(flight, flight.span, progress)
    record = flight.record
    time_s, states = record.samples()
    samples = record.input_samples() if flight.controlled else sample_inputs(inputs, time_s)
    trajectory = build_trajectory(flight.dynamics, samples, time_s, states)
    return SimulationResult(trajectory, termination, steps)


@dataclass(frozen=True)
class FlightOutcome:
    """What a flight ended with, without its log.

    Its last sample (all the trajectory's columns, one row), the extremes of the climb rate over the samples a
    log would hold (m/s), why it stopped and its steps.
    """

    final: Trajectory
    max_climb_rate_mps: float
    min_climb_rate_mps: float
    termination: Termination
    steps: int


def simulate_outcome(
    model: FlightModel,
    inputs: InputChannels,
    initial: InitialState,
    duration_s: float,
    dt_s: float,
    step_fn: StepFn,
    log_every_steps: int = 1,
    controller: Controller | None = None,
) -> FlightOutcome:
    """:func:`simulate` keeping no log: the same compiled loop and steps, its memory independent of the duration.

    The loop keeps the climb rate's extremes over the samples it would log (every ``log_every_steps``-th step,
    the start and the end), and the last sample is built as :func:`simulate` builds every sample, so a summary of
    the outcome equals the summary of the whole trajectory exactly. For many flights: a sweep's runs.
    """
    flight = _prepare(model, inputs, initial, (duration_s, dt_s), step_fn, log_every_steps, controller, keep_log=False)
    termination, steps = _integrate(flight, flight.span, None)
    record = flight.record
    time_s, states = record.final_sample()
    samples = record.final_inputs() if flight.controlled else sample_inputs(inputs, time_s)
    final = build_trajectory(flight.dynamics, samples, time_s, states)
    high, low = record.climb_extremes()
    return FlightOutcome(final, high, low, termination, steps)


def _prepare(
    model: FlightModel,
    inputs: InputChannels,
    initial: InitialState,
    span: tuple[float, float],
    step_fn: StepFn,
    log_every_steps: int,
    controller: Controller | None,
    *,
    keep_log: bool,
) -> _Flight:
    """The flight the compiled loop flies: its dynamics, start, inputs and record.

    The record is a log of every n-th step, or without ``keep_log`` only the climb rate's extremes and the
    last sample.
    """
    active = controller if controller is not None and controller.active else None
    if active is not None and model.name == "paper" and active.turns_by_heading:
        raise HoldError("the paper's model cannot hold a heading: it has no yaw, its heading never changes")
    dynamics = model.prepare(initial.heading_rad)
    state = initial_state_vector(initial, model_wind(model))
    control = script_control(inputs, dynamics.constants.air) if active is None else active.program()
    air = _air(dynamics, control[0], 0.0, state) if active is not None else NO_AIR
    controls = start_state(*control, air)
    capacity = step_count(*span) // log_every_steps + 2 if keep_log else 1
    record = _Record(capacity, state, controls, keep_log=keep_log)
    return _Flight(dynamics, integrator_code(step_fn), log_every_steps, record, control, span, active is not None)


def _air(dynamics: Dynamics, k: ControlConstants, t_s: float, state: State) -> AirState:
    """What the holds read at ``state`` (:func:`flightsim_cli.core.holds.air_state`), from Python."""
    speed, heading = dynamics.air_data(t_s, *state)
    return air_state(k.air, k.standard_air_data, state[2], state[5], speed, heading)


RUNNING, GROUND_CONTACT, DIVERGED = 0, 1, 2  # _Record.status[STATUS]
STEPS, LOGGED, TIME, STATUS, FRACTION, RATES = range(6)  # the fields of _Record.status
LOG_ROWS = 12  # _Record.log: time, the state (6), the inputs (thrust, pitch, bank) and the pitch and roll rates


class _Record:
    """The flight so far, written by the compiled loop: logged samples, the state, and where the loop stands.

    ``log`` holds the logged samples' times (s), states (rows 1-6), the inputs there (thrust N, pitch and bank
    rad: rows 7-9) and the pitch and bank rates (rad/s) of the steps that start there (rows 10, 11; ``status``
    counts them); ``status`` the steps done, the samples logged, the simulated time (s) of ``state``, the loop's
    status (:data:`RUNNING`, ...), at a ground contact the fraction of the last step, and the rates logged.
    ``controls`` is the controller's state (:data:`flightsim_cli.core.holds.STATE_SIZE`), the inputs with it;
    ``climb`` the largest and the smallest climb rate (m/s) of the samples logged; ``diverged_from``, at a
    divergence, the state the diverging step began from. Without ``keep_log`` the log holds the start only (one
    column): the loop counts the samples and keeps ``climb`` but writes no column.
    All are updated in place, so a signal that stops the loop between two chunks finds them consistent.
    """

    def __init__(self, capacity: int, state: State, controls: np.ndarray, *, keep_log: bool = True) -> None:
        self.log = np.empty((LOG_ROWS, capacity))
        self.log[:10, 0] = (0.0, *state, *self._inputs(controls))
        self.state = np.array(state, dtype=float)
        self.status = np.array([0.0, 1.0, 0.0, RUNNING, 0.0, 0.0])
        self.controls = controls
        self.climb = np.array([state[5], state[5]], dtype=float)
        self.diverged_from = np.array(state, dtype=float)
        self.keep_log = keep_log

    @staticmethod
    def _inputs(controls: np.ndarray) -> tuple[float, float, float]:
        return float(controls[THRUST]), float(controls[PITCH]), float(controls[BANK])

    @property
    def logged(self) -> int:
        """How many samples are logged."""
        return int(self.status[LOGGED])

    def add_final(self) -> None:
        """Log the current state unless it is the last logged sample (the end, a contact, an interruption)."""
        n, t_state = self.logged, float(self.status[TIME])
        if self.keep_log and self.log[0, n - 1] != t_state:
            self.log[:10, n] = (t_state, *self.state, *self._inputs(self.controls))
            self.status[LOGGED] = n + 1
        self.climb[0], self.climb[1] = max(self.climb[0], self.state[5]), min(self.climb[1], self.state[5])

    def samples(self) -> tuple[np.ndarray, np.ndarray]:
        """The logged times (s) and states, shape (6, N)."""
        n = self.logged
        return self.log[0, :n].copy(), self.log[1:7, :n].copy()

    def final_sample(self) -> tuple[np.ndarray, np.ndarray]:
        """The time (s) and the state, shape (6, 1), of the last sample (once :meth:`add_final` is done)."""
        return np.array([self.status[TIME]]), self.state.reshape(6, 1).copy()

    def climb_extremes(self) -> tuple[float, float]:
        """The largest and the smallest climb rate (m/s) of the samples (once :meth:`add_final` is done)."""
        return float(self.climb[0]), float(self.climb[1])

    def input_samples(self) -> InputSamples:
        """The controller's inputs at the samples; the last sample has the rate of the step that ended there."""
        n, rates = self.logged, int(self.status[RATES])
        self.log[10:12, rates:n] = self.log[10:12, rates - 1 : rates] if rates else 0.0
        u = self.log[7:12, :n].copy()
        return InputSamples(u[0], u[1], u[2], u[3], u[4])

    def final_inputs(self) -> InputSamples:
        """The controller's inputs at the last sample, rates NaN (a record without its log keeps no rates)."""
        thrust, pitch, bank = (np.array([v]) for v in self._inputs(self.controls))
        return InputSamples(thrust, pitch, bank, np.array([math.nan]), np.array([math.nan]))


@dataclass(frozen=True)
class _Flight:
    """What the compiled loop flies: the dynamics, the integrator's code, the log's decimation, the inputs."""

    dynamics: Dynamics
    integrator: int
    log_every_steps: int
    record: _Record
    control: tuple[ControlConstants, ControlArrays]
    span: tuple[float, float]  # duration, dt (s)
    controlled: bool  # an active controller sets the inputs (else the script's channels)

    def fly(self, first: int, last: int) -> int:
        """Steps ``first`` to ``last`` in one compiled call; returns the loop's status."""
        d, r = self.dynamics, self.record
        n_steps = step_count(*self.span)
        timing = (n_steps, *self.span, first, last, self.log_every_steps)
        compiled(_run_steps)(
            self.integrator,
            d.constants,
            d.gusts,
            *self.control,
            r.controls,
            *timing,
            r.state,
            r.log,
            r.status,
            r.climb,
            r.diverged_from,
            r.keep_log,
        )
        return int(r.status[STATUS])


def _integrate(
    flight: _Flight, span: tuple[float, float], progress: Callable[[float], None] | None
) -> tuple[Termination, int]:
    """The loop of :func:`simulate`: steps the flight over ``span`` = (duration, dt) (s), chunk by chunk.

    Returns why it stopped and how many steps it took; raises :class:`SimulationDivergedError`.
    """
    n_steps = step_count(*span)
    report_every = max(1, n_steps // 100) if progress is not None else n_steps
    record = flight.record
    termination: Termination = "duration"
    try:
        for first, last in _chunks(n_steps, report_every):
            status = flight.fly(first, last)
            if status == DIVERGED:
                start = tuple(record.diverged_from.tolist())
                cause = edge_note(flight.dynamics.constants.air, start, span[1], flight.control[0].standard_air_data)
                raise diverged(float(record.status[TIME]), tuple(record.state.tolist()), cause)
            if status == GROUND_CONTACT:
                termination = "ground_contact"
                break
            if progress is not None and last % report_every == 0:
                progress(float(record.status[TIME]))
    except KeyboardInterrupt:
        termination = "interrupted"
    record.add_final()
    return termination, int(record.status[STEPS])


def diverged(time_s: float, state: tuple[float, ...], cause: str = "") -> SimulationDivergedError:
    """The error of a state (x, y, z, vx, vy, vz) found non-finite at ``time_s`` (s), naming what is not finite."""
    bad = {name: v for name, v in zip(STATE_NAMES, state, strict=True) if not math.isfinite(v)}
    return SimulationDivergedError(time_s, bad, cause)


def edge_note(air: AirConstants, start: State, dt_s: float, standard_air_data: bool = False) -> str:
    """Where the diverging step from ``start`` began, if a model's top or bottom altitude was within its reach.

    The step's stages reach at most about dt |v| from the start (m, m/s); twice that, and a metre, is taken
    as its reach. Above the standard atmosphere's top, or normal gravity's, the equations give NaN
    (:func:`~flightsim_cli.core.vehicle.defined_altitudes`; ``standard_air_data``: holds read the standard
    atmosphere). "" where no such edge was in reach.
    """
    altitude_msl_m = air.ground_altitude_m + start[2]
    reach_m = 2.0 * dt_s * math.sqrt(start[3] ** 2 + start[4] ** 2 + start[5] ** 2) + 1.0
    for name, bottom_m, top_m in defined_altitudes(air, standard_air_data):
        for edge, edge_m, distance_m in (
            ("top", top_m, top_m - altitude_msl_m),
            ("bottom", bottom_m, altitude_msl_m - bottom_m),
        ):
            if distance_m < reach_m:
                return (
                    f"the step began at {altitude_msl_m:.6g} m above mean sea level, {distance_m:.3g} m from the "
                    f"{edge} of {name} ({edge_m / 1000:g} km MSL), beyond which it is not defined"
                )
    return ""


def _chunks(n_steps: int, report_every: int) -> list[tuple[int, int]]:
    """(first, last) step of each chunk: at most CHUNK_STEPS steps, ending at every multiple of ``report_every``."""
    ends = sorted({*range(CHUNK_STEPS, n_steps, CHUNK_STEPS), *range(report_every, n_steps, report_every), n_steps})
    return list(zip([0, *ends[:-1]], ends, strict=True))


@kernel
def lerp(a: float, b: float, fraction: float) -> float:
    """The linear interpolation a + fraction (b - a)."""
    return a + fraction * (b - a)


@kernel
def step_time(i: int, n_steps: int, duration_s: float, dt_s: float) -> float:
    """The time (s) of step boundary ``i`` of ``n_steps``: i dt, the last one the duration (:func:`step_times`)."""
    return duration_s if i == n_steps else float(i) * dt_s


@inlined_kernel
def sin_cos(angle: float, known: float, known_sin: float, known_cos: float) -> tuple[float, float]:
    """The sine and cosine of ``angle`` (rad): ``known``'s when it is the same float (a held attitude)."""
    if angle == known and math.copysign(1.0, angle) == math.copysign(1.0, known):
        return known_sin, known_cos
    return math.sin(angle), math.cos(angle)


def _run_steps(
    integrator: int,
    c: FlightConstants,
    gusts: np.ndarray,
    k: ControlConstants,
    e: ControlArrays,
    controls: np.ndarray,
    n_steps: int,
    duration_s: float,
    dt_s: float,
    first: int,
    last: int,
    log_every_steps: int,
    state: np.ndarray,
    log: np.ndarray,
    status: np.ndarray,
    climb: np.ndarray,
    diverged_from: np.ndarray,
    keep_log: bool,
) -> None:
    """The compiled loop: steps ``first`` to ``last`` of ``n_steps`` from ``state``, logging every n-th into ``log``.

    The inputs of each step come from :func:`~flightsim_cli.core.holds.advance` (the script's channels, or the
    controller's laws reading the air at the step's start), the controller's state in ``controls``. ``state``,
    ``log``, ``status`` and ``climb`` (the logged climb rates' extremes) are a :class:`_Record`'s, updated in
    place; without ``keep_log`` the samples are counted and ``climb`` kept, but ``log`` is not written. Stops
    at a non-finite state (status :data:`DIVERGED`, the state as it came out, the one before in
    ``diverged_from``) or at a ground contact (:data:`GROUND_CONTACT`: the state, the time and the inputs
    interpolated linearly to altitude 0 within the step, and the fraction of the step).
    """
    n, rates = int(status[LOGGED]), int(status[RATES])
    thrust0, pitch0, bank0 = controls[THRUST], controls[PITCH], controls[BANK]
    sp0, cp0, sb0, cb0 = math.sin(pitch0), math.cos(pitch0), math.sin(bank0), math.cos(bank0)
    for i in range(first, last):
        t0, t1 = step_time(i, n_steps, duration_s, dt_s), step_time(i + 1, n_steps, duration_s, dt_s)
        previous = (state[0], state[1], state[2], state[3], state[4], state[5])
        if k.active:
            speed, heading = air_data(c, gusts, t0, *previous)
            air = air_state(k.air, k.standard_air_data, previous[2], previous[5], speed, heading)
            middle, end = advance(k, e, controls, t0, t1, air)
        else:
            middle, end = script_inputs(e, 0.5 * (t0 + t1), t1)
        if keep_log and rates < n:
            log[10, rates], log[11, rates] = (end[1] - pitch0) / (t1 - t0), (end[2] - bank0) / (t1 - t0)
            rates += 1
            status[RATES] = rates
        sp_mid, cp_mid = sin_cos(middle[1], pitch0, sp0, cp0)
        sb_mid, cb_mid = sin_cos(middle[2], bank0, sb0, cb0)
        sp1, cp1 = sin_cos(end[1], middle[1], sp_mid, cp_mid)
        sb1, cb1 = sin_cos(end[2], middle[2], sb_mid, cb_mid)
        u0 = (t0, thrust0, sp0, cp0, sb0, cb0)
        u_mid = (0.5 * (t0 + t1), middle[0], sp_mid, cp_mid, sb_mid, cb_mid)
        u1 = (t1, end[0], sp1, cp1, sb1, cb1)
        s = step(integrator, c, gusts, u0, u_mid, u1, t1 - t0, previous)
        status[STEPS], status[TIME] = i + 1, t1
        for j in range(6):
            state[j] = s[j]
        if not math.isfinite(0.0 + s[0] + s[1] + s[2] + s[3] + s[4] + s[5]):
            for j in range(6):
                diverged_from[j] = previous[j]
            status[STATUS] = DIVERGED
            return
        if s[2] <= 0.0:
            fraction = previous[2] / (previous[2] - s[2])
            for j in range(6):
                state[j] = lerp(previous[j], s[j], fraction)
            controls[THRUST] = lerp(thrust0, end[0], fraction)
            controls[PITCH] = lerp(pitch0, end[1], fraction)
            controls[BANK] = lerp(bank0, end[2], fraction)
            status[TIME], status[STATUS], status[FRACTION] = lerp(t0, t1, fraction), GROUND_CONTACT, fraction
            return
        thrust0, pitch0, bank0 = end
        controls[THRUST], controls[PITCH], controls[BANK] = end
        sp0, cp0, sb0, cb0 = sp1, cp1, sb1, cb1
        if (i + 1) % log_every_steps == 0:
            climb[0], climb[1] = max(climb[0], s[5]), min(climb[1], s[5])
            if keep_log:
                log[0, n] = t1
                for j in range(6):
                    log[j + 1, n] = s[j]
                log[7, n], log[8, n], log[9, n] = end
            n += 1
            status[LOGGED] = n


@dataclass(frozen=True)
class InputSamples:
    """The inputs at the logged samples (arrays): thrust (N), pitch and bank (rad) and their rates (rad/s)."""

    thrust_n: np.ndarray
    pitch_rad: np.ndarray
    bank_rad: np.ndarray
    pitch_rate_radps: np.ndarray
    roll_rate_radps: np.ndarray

    def stage(self, time_s: np.ndarray) -> StageInputArrays:
        """The stage-input arrays of :mod:`flightsim_cli.core.dynamics` at these samples."""
        pitch, bank = self.pitch_rad, self.bank_rad
        return time_s, self.thrust_n, np.sin(pitch), np.cos(pitch), np.sin(bank), np.cos(bank)


def sample_inputs(inputs: InputChannels, time_s: np.ndarray) -> InputSamples:
    """The script's channels at ``time_s``; rates right-continuous, like the channels."""
    return InputSamples(
        inputs.thrust_n(time_s),
        inputs.pitch_rad(time_s),
        inputs.bank_rad(time_s),
        inputs.pitch_rad.rate(time_s),
        inputs.bank_rad.rate(time_s),
    )


def build_trajectory(dynamics: Dynamics, inputs: InputSamples, time_s: np.ndarray, state: np.ndarray) -> Trajectory:
    """The full state record (:data:`~flightsim_cli.core.trajectory.COLUMNS`) from states of shape (6, N)."""
    position, velocity = state[:3], state[3:]
    u = inputs.stage(time_s)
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
        "speed_mps": np.hypot(ground_speed, velocity[2]),  # no overflow of the squares (a 1e155 m/s wind)
        "ground_speed_mps": ground_speed,
        "airspeed_mps": d.airspeed_mps,
        "pitch_rad": inputs.pitch_rad,
        "bank_rad": inputs.bank_rad,
        "heading_rad": np.mod(d.heading_rad, 2 * np.pi),
        "track_rad": np.mod(np.arctan2(velocity[0], velocity[1]), 2 * np.pi),
        "flight_path_rad": np.arctan2(velocity[2], ground_speed),
        "angle_of_attack_rad": d.angle_of_attack_rad,
        "pitch_rate_radps": inputs.pitch_rate_radps,
        "roll_rate_radps": inputs.roll_rate_radps,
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
