"""Scenario files: YAML in, a frozen, validated, SI :class:`Scenario` out.

The format is declared in :mod:`flightsim_cli.scenario_fields`. Every problem is reported as
``FILE:LINE: field.path: what is wrong`` (all of them at once) by raising
:class:`~flightsim_cli.yaml_source.InputFileError`.
"""

from __future__ import annotations

import difflib
import functools
import importlib.util
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from flightsim_cli.aviation_conventions import (
    normalised_heading_rad,
    read_height,
    true_airspeed_mps,
    wind_components_mps,
)
from flightsim_cli.core.atmosphere import (
    BOTTOM_GEOMETRIC_M,
    TOP_GEOMETRIC_M,
    Atmosphere,
    ConstantAtmosphere,
    StandardAtmosphere,
)
from flightsim_cli.core.channels import InputChannels
from flightsim_cli.core.controls import (
    Command,
    ControlLimits,
    Keyboard,
    KeyPress,
    KeyRelease,
    RampThrust,
    SetPitchRate,
    SetRollRate,
    SetThrust,
    compile_controls,
)
from flightsim_cli.core.dynamics import FlightModel
from flightsim_cli.core.engine import EngineTableError, ThrustTable, thrust_table
from flightsim_cli.core.gravity import NORMAL_GRAVITY_TOP_M, ConstantGravity, Gravity, NormalGravity
from flightsim_cli.core.holds import Controller, HoldCommand
from flightsim_cli.core.integrators import INTEGRATORS, StepFn
from flightsim_cli.core.paper_model import PaperModel
from flightsim_cli.core.point_mass_model import PointMassModel, TrimError
from flightsim_cli.core.simulation import step_count
from flightsim_cli.core.trim import TrimCondition, TrimmedFlight, trim
from flightsim_cli.core.vehicle import Aircraft, InitialState, LiftDragPolar, World
from flightsim_cli.core.wind import DrydenParameters, DrydenTurbulence, Wind, mil_f_8785c_parameters
from flightsim_cli.file_names import name_problem, shown_name
from flightsim_cli.limits import (
    DEFAULT_LIMITS,
    MAX_LOGGED_DURATION_S,
    OPTION_NAMES,
    Limits,
    RunEstimate,
    commands_message,
    figures_apart,
    flight_steps,
    input_size_message,
    logged_samples,
    memory_message,
    significant_figures,
    steps_message,
)
from flightsim_cli.scenario_fields import (
    AERODYNAMICS,
    AIRCRAFT,
    COMMAND,
    COMMAND_ACTIONS,
    CONTROLS,
    ENGINE,
    INITIAL,
    INITIAL_SPEEDS,
    KEYBOARD,
    LIMITS,
    MODEL,
    MODEL_NAMES,
    MODEL_OPTIONS,
    ORIGIN,
    OUR_MODEL_FIELDS,
    OUTPUTS,
    PAPER_FIELDS,
    POLAR_FIELDS,
    RAMP,
    SHEAR,
    TOP,
    TRIM,
    TRIM_SETS,
    TURBULENCE,
    WIND,
    WORLD,
    FieldSpec,
)
from flightsim_cli.scenario_holds import (
    NEEDS_STANDARD_AIR,
    AxisUse,
    ChosenModel,
    command_axes,
    engage,
    read_hold,
    read_throttle_command,
)
from flightsim_cli.units import Kind, UnitError, describe_value, has_unit, parse_quantity
from flightsim_cli.yaml_source import (
    MISSING,
    ConfigError,
    Document,
    InputFileError,
    Section,
    format_path,
    load_document,
)

PRESET_FOLDER = "aircraft"
SHIPPED_PRESETS = Path(__file__).resolve().parent.parent / "scenarios" / PRESET_FOLDER


@dataclass(frozen=True)
class Origin:
    """The world origin on the map: geodetic latitude and longitude (deg), altitude above MSL (m)."""

    latitude_deg: float = 0.0
    longitude_deg: float = 0.0
    altitude_m: float = 0.0


@dataclass(frozen=True)
class Outputs:
    """What a run writes: the MCAP log (at ``log_rate_hz``) and the report figure (in ``plot_format``)."""

    log: bool = True
    plot: bool = True
    plot_format: str = "png"
    log_rate_hz: float = 20.0


@dataclass(frozen=True)
class Scenario:
    """A validated scenario in SI units, ready to fly."""

    path: Path
    text: str
    name: str
    description: str
    duration_s: float
    dt_s: float
    integrator: str
    model_name: str
    model_options: tuple[tuple[str, str], ...]
    world: World
    origin: Origin
    aircraft: Aircraft
    initial: InitialState
    initial_thrust_n: float
    commands: tuple[Command, ...]
    limits: ControlLimits
    keyboard: Keyboard
    outputs: Outputs
    initial_throttle: float | None = None  # None: the scenario flies by thrust; else by the engine's throttle
    holds: tuple[HoldCommand, ...] = ()
    script_commands: int = 0  # the entries of controls.script, holds included: what --max-commands counts
    trim: TrimmedFlight | None = None  # the trim of initial.trim, if the scenario asks for one
    jsbsim_aircraft: str = ""  # the JSBSim aircraft of the preset or aircraft.jsbsim ('' when none is named)
    preset_name: str | None = None  # the aircraft preset it names (None: its aircraft is its own); see preset_path

    def preset_path(self) -> Path | None:
        """The file of the aircraft preset the scenario names, where the scenario's folder leads (None if none).

        Looked up when asked (a sweep builds thousands of scenarios, and needs none of them).
        """
        return None if self.preset_name is None else _found_preset(self.preset_name, self.path)

    def flight_world(self) -> World:
        """The world to fly in: :attr:`world` with its turbulence series generated (the loader only describes it).

        Generating costs about 2.4 us and, at its peak, 280 B per sample (:mod:`flightsim_cli.limits`); it is
        done once per call, so call it once per flight.
        """
        return replace(self.world, wind=self.world.wind.with_gusts())

    def model(self) -> FlightModel:
        """The flight model the scenario names, with its options, in :meth:`flight_world` (turbulence generated)."""
        return build_model(self.model_name, self.model_options, self.aircraft, self.flight_world())

    def inputs(self) -> InputChannels:
        """The control script compiled into thrust, pitch and bank channels (and the throttle's)."""
        return compile_controls(
            list(self.commands),
            self.initial_thrust_n,
            self.initial.pitch_rad,
            self.initial.bank_rad,
            self.limits,
            self.keyboard,
            self.initial_throttle,
        )

    def controller(self, inputs: InputChannels) -> Controller:
        """The controller of the holds and the throttle, over ``inputs`` (inactive when there are none)."""
        limits = (self.limits.pitch_limit_rad, self.limits.bank_limit_rad, self.limits.max_thrust_n)
        return Controller(inputs, self.holds, self.aircraft, self.world, limits)

    @property
    def step(self) -> StepFn:
        """The integrator's step function."""
        return INTEGRATORS[self.integrator]

    def estimate(self, *, figure: bool = True, compared: bool = False, logged: bool = True) -> RunEstimate:
        """What flying it will cost (:mod:`flightsim_cli.limits`): steps, logged samples, turbulence, script.

        ``figure``: the report figure may be drawn (and the scenario asks for it); ``compared``: the log is
        read back and compared with a baseline (``flightsim regress``); ``logged`` False: flown without its
        log, as a sweep flies a run (no samples kept).
        """
        steps = flight_steps(self.duration_s, self.dt_s)
        turbulence = self.world.wind.turbulence
        return RunEstimate(
            steps=steps,
            samples=logged_samples(steps, self.outputs.log_rate_hz, self.dt_s) if logged else 0,
            gust_samples=0 if turbulence is None else turbulence.samples,
            commands=len(self.commands) + len(self.holds),
            controlled=bool(self.holds) or self.initial_throttle is not None,
            figure=figure and self.outputs.plot,
            compared=compared,
        )

    @property
    def log_every_steps(self) -> int:
        """How many integration steps between logged samples (at least 1, at most the run's steps).

        A log rate below 1/duration logs the first and the last sample only (and does not overflow).
        """
        steps = step_count(self.duration_s, self.dt_s)
        return max(1, round(min(1.0 / (self.outputs.log_rate_hz * self.dt_s), steps)))


def build_model(
    name: str, options: tuple[tuple[str, str], ...], aircraft: Aircraft, world: World
) -> PaperModel | PointMassModel:
    """The flight model ``name`` with its options (``model.*``), flying ``aircraft`` in ``world``.

    For ``jsbsim`` (flown by :mod:`flightsim_cli.validation.jsbsim_scenario`, not by this loop) it is the
    point-mass model with the aircraft's polar: the loader trims it to check ``initial.trim`` and to find the
    trim's flight-path angle and bank, at which JSBSim then trims itself.
    """
    settings = dict(options)
    if name == "jsbsim":
        return PointMassModel(aircraft, world, aerodynamics="polar")
    if name == "point-mass":
        return PointMassModel(aircraft, world, aerodynamics=settings["aerodynamics"])  # type: ignore[arg-type]
    return PaperModel(aircraft, world, forward_axis=settings["forward_axis"])  # type: ignore[arg-type]


def read(section: Section, specs: dict[str, FieldSpec], key: str, **bounds: float) -> Any:
    """Read field ``key`` of ``section`` as its :class:`FieldSpec` says (unit, default, choices, bounds).

    ``bounds`` narrow the spec's own where they depend on another field (a trim's bank within the bank limit).
    """
    spec = specs[key]
    default = MISSING if spec.required else spec.default
    bounds = spec.bounds | bounds
    if spec.is_quantity:
        return section.quantity(key, spec.kind, default, **bounds)  # type: ignore[arg-type]
    if spec.kind == "degrees":
        return section.degrees(key, default, **bounds)
    if spec.kind == "choice":
        return section.string(key, default, spec.choices)
    if spec.kind == "boolean":
        return section.boolean(key, default)
    if spec.kind == "integer":
        return section.integer(key, default, minimum=None if spec.minimum is None else int(spec.minimum))
    return section.string(key, default)


def load_scenario(
    path: Path,
    work_limits: Limits = DEFAULT_LIMITS,
    *,
    plot: bool = True,
    compared: bool = False,
    model: str | None = None,
) -> Scenario:
    """Read, validate and convert a scenario file; raises :class:`InputFileError` listing every problem.

    The run it describes is estimated too (:meth:`Scenario.estimate`) and refused past ``work_limits``: its
    integration steps, its memory (with the figure if ``plot``; with its log read back if ``compared``), its
    script's length, and the file's size before it is read. Nothing is simulated: the turbulence series is
    described, not generated. The trim of ``initial.trim`` is computed (milliseconds): a trim that does not
    exist is bad input. ``model``: fly it with this model instead of the file's (``flightsim run --model``).
    """
    _check_file_size(path, work_limits)
    document = load_document(path, work_limits.max_input_values, OPTION_NAMES["max_commands"])
    return scenario_from_document(document, work_limits, plot=plot, compared=compared, model=model)


def scenario_from_document(
    document: Document,
    work_limits: Limits = DEFAULT_LIMITS,
    *,
    plot: bool = True,
    compared: bool = False,
    model: str | None = None,
    logged: bool = True,
    model_varied_by: str = "",
) -> Scenario:
    """The scenario of a parsed file, validated and converted as :func:`load_scenario` does (its size aside).

    A sweep (:mod:`flightsim_cli.sweep_file`) passes the base scenario's document with its values changed;
    problems are reported at the lines of ``document`` (the base file's). ``logged`` False: its memory is
    checked as a flight without its log (a sweep's run). ``model_varied_by``: the sweep's ``vary`` entry that
    sets the model (``model.name``), if one does: the advice of a refusal by the model names it.
    """
    path = document.path
    root = document.root("scenario")
    root.check_keys(TOP)
    duration = read(root, TOP, "duration")
    dt = read(root, TOP, "dt")
    if math.isfinite(duration) and math.isfinite(dt) and dt > duration > 0:
        duration_text, dt_text = figures_apart(duration, dt, significant_figures, least=6)
        root.error("dt", f"must not exceed the duration ({duration_text} s), got {dt_text} s")
    _check_steps(root, duration, dt, work_limits)
    name = read(root, TOP, "name") if root.has("name") else path.stem
    _check_name(root, name)
    model_name, model_options = _read_model(root, model)
    world_section = root.section("world")
    world, origin = _read_world(world_section)
    aircraft, jsbsim_name = _read_aircraft_once(root, document, model_name, dict(model_options).get("aerodynamics", ""))
    if model_name == "jsbsim":
        _check_jsbsim_aircraft(root, jsbsim_name)
    initial_section = root.section("initial", required=True)
    initial, thrust, throttle = _read_initial(initial_section, world)
    _check_paper_speed(initial_section, model_name, initial)
    _check_altitude_in_models(root, world, initial)
    controls = root.section("controls")
    controls.check_keys(CONTROLS)
    limits = _read_limits(controls.section("limits"))
    keyboard = _read_keyboard(controls.section("keyboard"))
    use = AxisUse()
    chosen = ChosenModel(model_name, by_option=model is not None, varied_by=model_varied_by)
    holds = _read_controls_hold(controls, world, chosen, limits, use)
    flight = (world, chosen, limits)
    fits = _script_fits(controls, work_limits)
    commands, script_holds = _read_script(controls, duration, keyboard, use, flight) if fits else ([], [])
    holds += script_holds
    throttle = _thrust_mode(initial_section, aircraft, use, throttle)
    if model_name == "jsbsim":
        _check_jsbsim_flight(world_section, world, aircraft, use, throttle)
    trimmed = None
    if initial_section.has("trim") and not document.errors:
        by_jsbsim = model_name == "jsbsim" and aircraft.polar is None  # no polar to check the trim with: JSBSim's
        model = None if by_jsbsim else build_model(model_name, model_options, aircraft, world)
        trimmed, initial, thrust, throttle = _apply_trim(initial_section, model, initial, limits, use)
    world = _with_turbulence(world, world_section.section("wind"), initial, duration)
    outputs = _read_outputs(root.section("outputs"), duration, dt)
    _check_initial_against_limits(root, initial, thrust, limits)
    description = read(root, TOP, "description")
    integrator = read(root, TOP, "integrator")
    document.raise_if_errors()
    scenario = Scenario(
        path=path,
        text=document.text,
        name=name,
        description=description,
        duration_s=duration,
        dt_s=dt,
        integrator=integrator,
        model_name=model_name,
        model_options=model_options,
        world=world,
        origin=origin,
        aircraft=aircraft,
        initial=initial,
        initial_thrust_n=thrust,
        commands=tuple(commands),
        limits=limits,
        keyboard=keyboard,
        outputs=outputs,
        initial_throttle=throttle,
        holds=tuple(holds),
        script_commands=len(script) if isinstance(script := controls.data.get("script"), list) else 0,
        trim=trimmed,
        jsbsim_aircraft=jsbsim_name,
        preset_name=_preset_of(root.data.get("aircraft")),
    )
    _check_memory(root, scenario.estimate(figure=plot, compared=compared, logged=logged), work_limits)
    document.raise_if_errors()
    return scenario


def _check_file_size(path: Path, limits: Limits) -> None:
    """Refuse a file too large to be a scenario within ``limits`` before reading it (YAML is slow to read)."""
    try:
        size = path.stat().st_size
    except OSError:
        return  # load_document says why it cannot be read
    message = input_size_message(size, limits)
    if message is not None:
        raise InputFileError([ConfigError(str(path), 0, "", message)])


def _check_steps(root: Section, duration_s: float, dt_s: float, limits: Limits) -> None:
    """Refuse a run of more steps than ``limits`` allow, or longer than a log's times reach, at ``duration``.

    A run past :data:`~flightsim_cli.limits.MAX_LOGGED_DURATION_S` in few steps (1e10 s at dt 1e9 s) flew to its end
    and then failed writing its log.
    """
    if math.isfinite(duration_s) and math.isfinite(dt_s) and duration_s > 0.0 and dt_s > 0.0:
        message = steps_message(flight_steps(duration_s, dt_s), dt_s, limits)
        if message is None and duration_s > MAX_LOGGED_DURATION_S:
            message = (
                f"the run would last {duration_s:.6g} s, longer than a log's times reach: {MAX_LOGGED_DURATION_S:g} s "
                "(292 years of nanoseconds in 64 bits)"
            )
        if message is not None:
            root.error("duration", message)


def _script_fits(controls: Section, limits: Limits) -> bool:
    """Whether the script is short enough to be read; reports it at ``controls.script`` if not."""
    script = controls.data.get("script")
    message = commands_message(len(script), limits) if isinstance(script, list) else None
    if message is not None:
        controls.error("script", message)
    return message is None


def _check_memory(root: Section, estimate: RunEstimate, limits: Limits) -> None:
    """Refuse a run whose estimated memory exceeds ``limits``, at the field of its largest part."""
    message = memory_message(estimate, limits)
    if message is None:
        return
    part = estimate.largest_part()
    if part == "gust_samples":
        wind = root.section("world").section("wind")
        turbulence = wind.section("turbulence")
        section, key = (turbulence, "step") if turbulence.has("step") else (wind, "turbulence")
    elif part == "commands":
        section, key = root.section("controls"), "script"
    else:
        outputs = root.section("outputs")
        section, key = (outputs, "log_rate") if outputs.has("log_rate") else (root, "duration")
    section.error(key, message)


LOG_STEP_TOLERANCE = 1e-4  # relative: 1 / (rate dt) this close to a whole number n is every n-th step (33.33 Hz)


def _default_log_rate_hz(rate_hz: float, duration_s: float, dt_s: float) -> float:
    """The default log rate, 20 Hz, as every n-th step: 1/(n dt) for the nearest whole n where 20 Hz is none.

    Every step where dt is longer than 0.05 s. dt 0.03 s logs every 2 steps, 16.6667 Hz, and the log says so.
    """
    if rate_hz * dt_s > 1.0:
        return 1.0 / dt_s
    every = 1.0 / (rate_hz * dt_s)
    if not math.isfinite(every) or rate_hz * duration_s <= 1.0 or _whole(every):
        return rate_hz  # 20 Hz itself (dt 0.01 s): the same float as ever; or the first and last states only
    return 1.0 / (max(1, round(every)) * dt_s)


def _whole(every: float) -> bool:
    """Whether ``every`` (steps between logged states) is a whole number within :data:`LOG_STEP_TOLERANCE`."""
    return abs(every - round(every)) <= LOG_STEP_TOLERANCE * every


def _log_rate_problem(rate_hz: float, duration_s: float, dt_s: float) -> str | None:
    """Why a given log rate is not every n-th step of ``dt_s`` (n whole), or None (also for one below 1/duration).

    The log records every n-th state: 30 Hz at dt 0.01 s was logged every 3 steps, 33.3 Hz, without a word.
    """
    if not (math.isfinite(rate_hz) and rate_hz > 0.0 and math.isfinite(dt_s) and dt_s > 0.0):
        return None  # reported where it is read
    every = 1.0 / (rate_hz * dt_s)
    if not math.isfinite(duration_s / dt_s):
        return None  # a run of more steps than a float counts: refused by the step limit
    if rate_hz * duration_s <= 1.0 or every >= step_count(duration_s, dt_s):
        return None  # the first and the last state only
    if every < 1.0 or _whole(every):
        return None  # every n-th step; or more than every step, refused where it is read
    low, high = math.floor(every), math.ceil(every)
    choices = " or ".join(f"{1.0 / (n * dt_s):.6g} Hz (every {n})" for n in (low, high) if n >= 1)
    return (
        f"{rate_hz:.6g} Hz is not a whole number of steps of dt = {dt_s:.6g} s (every {every:.6g} steps): the log "
        f"records every n-th step; give 1/(n dt), such as {choices}"
    )


def _check_name(root: Section, name: str) -> None:
    """The run's name names its output files: it must be a plain file name (:mod:`flightsim_cli.file_names`).

    The default, the file's name without its suffix, must be one too; a ``name`` not a string was reported.
    """
    value = root.data.get("name")
    problem = name_problem(name) if value is None or isinstance(value, str) else None
    if problem is None:
        return
    if value is not None:
        root.error("name", f"{shown_name(name)} {problem}")
    else:
        default = f"the default name {shown_name(name)} (the file's name without its suffix)"
        root.error("name", f"{default} {problem}: rename the file or give a 'name'")


def _read_model(root: Section, override: str | None = None) -> tuple[str, tuple[tuple[str, str], ...]]:
    """The model's name and its options (each model has its own: ``MODEL_OPTIONS``).

    ``override``: a model named on the command line, in place of the file's (with its options' defaults).
    """
    value = override or root.data.get("model")
    if isinstance(value, str):  # the short form, model: NAME, reported as "model"
        section = Section(root.document, (), {"model": value})
        name = read(section, {"model": MODEL["name"]}, "model")
        return name, tuple((key, MODEL[key].default) for key in MODEL_OPTIONS.get(name, ()))
    section = root.section("model")
    section.check_keys(MODEL)
    name = read(section, MODEL, "name")
    for model, keys in MODEL_OPTIONS.items():
        for key in keys:
            if section.has(key) and name != model and name in MODEL_NAMES:
                section.error(key, f"is an option of model {model}, not of model {name}")
    return name, tuple((key, read(section, MODEL, key)) for key in MODEL_OPTIONS.get(name, ()))


def _read_world(section: Section) -> tuple[World, Origin]:
    """Gravity, the atmosphere, the origin and the mean wind (the turbulence is added once the flight is known)."""
    section.check_keys(WORLD)
    atmosphere_name = read(section, WORLD, "atmosphere")
    if atmosphere_name == "isa" and section.has("density"):
        section.error(
            "density", "is for atmosphere: constant (the standard atmosphere gives the density at each altitude)"
        )
    density = read(section, WORLD, "density")
    deviation = read(section, WORLD, "temperature_deviation")
    if atmosphere_name != "isa" and section.has("temperature_deviation"):
        section.error("temperature_deviation", "is for atmosphere: isa (a constant density has no temperature)")
    origin_section = section.section("origin")
    origin_section.check_keys(ORIGIN)
    origin = Origin(
        latitude_deg=read(origin_section, ORIGIN, "latitude_deg"),
        longitude_deg=read(origin_section, ORIGIN, "longitude_deg"),
        altitude_m=read(origin_section, ORIGIN, "altitude"),
    )
    gravity = _read_gravity(section, origin.latitude_deg)
    atmosphere: Atmosphere = (
        StandardAtmosphere(temperature_deviation_k=deviation)
        if atmosphere_name == "isa"
        else ConstantAtmosphere(density)
    )
    world = World(gravity, atmosphere, ground_altitude_m=origin.altitude_m, wind=_read_wind(section.section("wind")))
    return world, origin


def _read_gravity(section: Section, latitude_deg: float) -> Gravity:
    """``world.gravity``: a constant acceleration (m/s^2, at least 0), or ``wgs84`` at the origin's latitude (deg).

    A word is a model's name unless it reads as an acceleration (pint's ``g0`` is standard gravity); a word
    that is neither is reported as an unknown model, with a suggestion when one is close.
    """
    spec = WORLD["gravity"]
    value = section.data.get("gravity")
    models = ", ".join(spec.choices)
    expected = f"models: {models}; or an acceleration, e.g. '9.80665 m/s^2'"
    if value is not None and (isinstance(value, bool) or not isinstance(value, int | float | str)):
        shown = describe_value(value)
        section.error("gravity", f"must be an acceleration (e.g. '9.80665 m/s^2') or a model ({models}), got {shown}")
        return ConstantGravity(math.nan)
    word = value.strip() if isinstance(value, str) else ""
    if word in spec.choices:
        return NormalGravity(latitude_deg)  # wgs84, the only model so far
    if word[:1].isalpha():
        try:
            parse_quantity(word, "acceleration")
        except UnitError:
            close = difflib.get_close_matches(word.lower(), spec.choices, n=1, cutoff=0.6)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            section.error("gravity", f"unknown gravity model {word!r}{hint} ({expected})")
            return ConstantGravity(math.nan)
    return ConstantGravity(read(section, WORLD, "gravity"))


def _read_wind(section: Section) -> Wind:
    """The mean wind and its shear (m/s, 1/s); ``turbulence`` is read by :func:`_with_turbulence`."""
    section.check_keys(WIND)
    shear = section.section("shear")
    shear.check_keys(SHEAR)
    east, north = _read_mean_wind(section)
    return Wind(
        east_mps=east,
        north_mps=north,
        up_mps=read(section, WIND, "up"),
        shear_east_per_s=read(shear, SHEAR, "east"),
        shear_north_per_s=read(shear, SHEAR, "north"),
        reference_height_m=read(shear, SHEAR, "reference_height"),
    )


def _read_mean_wind(section: Section) -> tuple[float, float]:
    """The mean wind's east and north components (m/s): as given, or of ``from`` (a direction) and ``speed``."""
    if not (section.has("from") or section.has("speed")):
        return read(section, WIND, "east"), read(section, WIND, "north")
    for key in ("east", "north"):
        if section.has(key):
            section.error(key, "give the wind as east and north, or as from and speed, not both")
    for key in ("from", "speed"):
        if not section.has(key):
            section.error(key, "is required with world.wind." + ("speed" if key == "from" else "from"))
    direction = normalised_heading_rad(read(section, WIND, "from"))
    return wind_components_mps(direction, read(section, WIND, "speed"))


def _check_altitude_in_models(root: Section, world: World, initial: InitialState) -> None:
    """The flight starts where the world's atmosphere and gravity are defined (the standard's, WGS 84's)."""
    _check_altitude_in_atmosphere(root, world, initial)
    _check_altitude_in_gravity(root, world, initial)


def _check_altitude_in_atmosphere(root: Section, world: World, initial: InitialState) -> None:
    """The standard atmosphere is defined from -5 km to 86 km above mean sea level: the flight must start there."""
    if not isinstance(world.atmosphere, StandardAtmosphere):
        return
    ground = world.ground_altitude_m
    if not BOTTOM_GEOMETRIC_M <= ground <= TOP_GEOMETRIC_M:
        root.section("world").section("origin").error(
            "altitude", f"must be within the standard atmosphere, -5 km to 86 km above mean sea level, got {ground:g} m"
        )
    elif ground + initial.height_m > TOP_GEOMETRIC_M:
        root.section("initial").error(
            "altitude", f"is above the standard atmosphere's top (86 km MSL): {ground + initial.height_m:g} m MSL"
        )


def _check_altitude_in_gravity(root: Section, world: World, initial: InitialState) -> None:
    """WGS 84 normal gravity's series is used up to 100 km above mean sea level: the flight must start below."""
    if not isinstance(world.gravity, NormalGravity):
        return
    top = f"the top of WGS 84 normal gravity's series ({NORMAL_GRAVITY_TOP_M / 1000:g} km MSL)"
    ground = world.ground_altitude_m
    if ground > NORMAL_GRAVITY_TOP_M:
        root.section("world").section("origin").error("altitude", f"is above {top}: {ground:g} m")
    elif ground + initial.height_m > NORMAL_GRAVITY_TOP_M:
        root.section("initial").error("altitude", f"is above {top}: {ground + initial.height_m:g} m MSL")


def _with_turbulence(world: World, wind: Section, initial: InitialState, duration_s: float) -> World:
    """``world`` with the Dryden turbulence of ``world.wind.turbulence`` (if given) described for this flight.

    The series itself is not generated here: :meth:`Scenario.flight_world` does it when the flight starts, so
    loading (and ``flightsim check``) costs the same for any length of series; its size is estimated instead
    (:meth:`Scenario.estimate`).
    """
    if not wind.has("turbulence"):
        return world
    if not isinstance(wind.data["turbulence"], dict):
        wind.section("turbulence")  # reports it
        return world
    turbulence = _read_turbulence(wind.section("turbulence"), initial, duration_s)
    return world if turbulence is None else replace(world, wind=replace(world.wind, turbulence=turbulence))


def _read_turbulence(section: Section, initial: InitialState, duration_s: float) -> DrydenTurbulence | None:
    """The Dryden parameters (MIL-F-8785C defaults, overridden field by field) of the series, or None on errors.

    The defaults are evaluated at the initial height and speed (or ``height`` and ``airspeed``); the series
    lies along the initial heading and covers the whole run.
    """
    section.check_keys(TURBULENCE)
    severity = read(section, TURBULENCE, "severity") if section.has("severity") else None
    seed = read(section, TURBULENCE, "seed")
    given = {
        key: read(section, TURBULENCE, key)
        for key in ("sigma_u", "sigma_v", "sigma_w", "scale_u", "scale_v", "scale_w")
        if section.has(key)
    }
    height = read(section, TURBULENCE, "height") if section.has("height") else initial.height_m
    airspeed = initial.speed_mps
    if section.has("airspeed"):
        airspeed = read(section, TURBULENCE, "airspeed")
    elif math.isfinite(airspeed) and airspeed <= 0.0:
        section.error(
            "airspeed", "is required: the frozen field moves past at the airspeed, and initial.speed is not positive"
        )
    step = read(section, TURBULENCE, "step")
    if severity is None and len({"sigma_u", "sigma_v", "sigma_w"} & set(given)) < 3:
        section.error("severity", "is required unless sigma_u, sigma_v and sigma_w are all given")
    values = [height, airspeed, step, duration_s, *given.values()]  # not the seed: a whole number of any size
    if section.document.errors or not all(math.isfinite(v) for v in values):
        return None
    defaults = mil_f_8785c_parameters(severity or "light", height, airspeed)  # scales do not depend on severity
    parameters = DrydenParameters(
        **{
            name: given.get(name.rsplit("_", 1)[0], getattr(defaults, name))
            for name in ("sigma_u_mps", "sigma_v_mps", "sigma_w_mps", "scale_u_m", "scale_v_m", "scale_w_m")
        },
        airspeed_mps=airspeed,
    )
    return DrydenTurbulence(parameters, initial.heading_rad, duration_s, step, seed)


MAX_AIRCRAFT_READS = 64  # aircraft kept read (a few kilobytes each): a sweep's runs share one, or a few
_AIRCRAFT_READS: dict[tuple[str, str, str, tuple[str, int, int] | None], tuple[Aircraft, str]] = {}


def _read_aircraft_once(root: Section, document: Document, model_name: str, aerodynamics: str) -> tuple[Aircraft, str]:
    """:func:`_read_aircraft`, kept for the next scenario whose aircraft is written the same way.

    A sweep's runs that vary no aircraft field share their aircraft section and preset: reading it again for
    each run took half a run's build. The key is the section's data as JSON, the model, and the preset file
    found (where the scenario's folder leads), by path, size and time of change, so an edited preset is read
    again; a read in a document with any problem is not kept (its messages name the lines of its file, and
    the engine's table is built only in a document without one).
    """
    key = _aircraft_key(root, document, model_name, aerodynamics)
    if key is not None and key in _AIRCRAFT_READS:
        return _AIRCRAFT_READS[key]
    read_once = _read_aircraft(root, document, model_name, aerodynamics)
    if key is not None and not document.errors:  # with problems before it, the engine table is not built
        if len(_AIRCRAFT_READS) >= MAX_AIRCRAFT_READS:
            _AIRCRAFT_READS.pop(next(iter(_AIRCRAFT_READS)))  # the oldest
        _AIRCRAFT_READS[key] = read_once
    return read_once


def _aircraft_key(
    root: Section, document: Document, model_name: str, aerodynamics: str
) -> tuple[str, str, str, tuple[str, int, int] | None] | None:
    """What :func:`_read_aircraft`'s result depends on, or None if it cannot be told (not kept then)."""
    value = root.data.get("aircraft")
    try:
        written = json.dumps(value, sort_keys=True)  # 1000 and 1000.0, true and "true" stay apart
    except (TypeError, ValueError):  # a YAML date, a key that is not text
        return None
    preset = None
    name = _preset_of(value)  # a name that is not text is an error: such a read is not kept
    if name is not None:
        found = _found_preset(name, document.path)
        if found is None:
            return None
        status = found.stat()
        preset = (str(found), status.st_mtime_ns, status.st_size)
    return written, model_name, aerodynamics, preset


def scenario_inputs(scenarios: Sequence[Scenario]) -> list[Path]:
    """The files the scenarios were read from, their aircraft presets too: what no output may replace."""
    paths = [path for s in scenarios for path in (s.path, s.preset_path()) if path is not None]
    return list(dict.fromkeys(paths))


def _preset_of(aircraft: object) -> str | None:
    """The preset an ``aircraft`` field names (``aircraft: c172p`` or ``{preset: c172p, ...}``), else None."""
    name = aircraft if isinstance(aircraft, str) else aircraft.get("preset") if isinstance(aircraft, dict) else None
    return name if isinstance(name, str) else None


def _read_aircraft(
    root: Section, document: Document, model_name: str, aerodynamics: str, preset_file: Path | None = None
) -> tuple[Aircraft, str]:
    """The aircraft mapping, or a preset name, or a mapping that starts from a preset and overrides fields.

    ``preset_file``: the file of the preset named, when it is given by its path (:func:`load_aircraft_preset`).

    Returned with its JSBSim name (``jsbsim``, '' when neither the scenario nor the preset gives one).
    A field given in the scenario is read (and reported) there; one taken from the preset, in the preset.
    The paper's C_L, C_D and A are required by the paper model (and the point-mass model with ``aerodynamics:
    fixed``), the polar by the point-mass model; fields that are given are checked whichever model flies.
    """
    value = root.data.get("aircraft")
    unknown = Aircraft("unknown", math.nan, math.nan, math.nan, math.nan, math.nan), ""
    if isinstance(value, str):
        section = Section(document, ("aircraft",), {"preset": value})
    elif not isinstance(value, dict):  # missing, or a number (737): one line, not one per field it lacks
        _aircraft_problem(root, value)
        return unknown
    else:
        section = root.section("aircraft")
    section.check_keys(AIRCRAFT)
    if section.has("preset") and not isinstance(section.data["preset"], str):
        section.string("preset")  # reported: a preset's name is text
        return unknown
    preset = _load_preset(section, document.path, preset_file) if section.has("preset") else None
    if section.has("preset") and preset is None:
        return unknown

    def get(key: str) -> float:
        owner = preset if preset is not None and not section.has(key) and key in preset.data else section
        if key in OUR_MODEL_FIELDS and not owner.has(key):  # model jsbsim: JSBSim's own (NaN: not ours to give)
            if model_name != "jsbsim":
                owner.error(key, "is required")
            return math.nan
        if key in needed and not owner.has(key):
            owner.error(key, f"is required by {needed[key]}")
            return math.nan
        return read(owner, AIRCRAFT, key)

    paper_aero = model_name == "paper" or aerodynamics == "fixed"
    needed = dict.fromkeys(PAPER_FIELDS, "the paper model" if model_name == "paper" else "aerodynamics: fixed")
    if model_name not in MODEL_NAMES or (model_name == "point-mass" and aerodynamics not in AERODYNAMICS):
        needed = {}  # the model is wrong already: no requirement to report on top
    elif model_name == "jsbsim":
        needed = {}  # JSBSim has its own aerodynamics (a polar, if given, lets the loader check a trim)
    elif not paper_aero:
        needed = dict.fromkeys(
            POLAR_FIELDS[:3] + POLAR_FIELDS[4:], "the point-mass model (or model.aerodynamics: fixed)"
        )
    name = section.data.get("name") or (preset.data.get("name") or preset.document.path.stem if preset else "aircraft")
    # a field null in the scenario is not given (README: Editor schema), so the preset's is taken
    jsbsim_owner = preset if preset is not None and not section.has("jsbsim") else section
    engine_owner = preset if preset is not None and not section.has("engine") else section
    aircraft = Aircraft(
        name=str(name),
        mass_kg=get("mass"),
        wing_area_m2=get("wing_area"),
        lift_coefficient=get("lift_coefficient"),
        drag_coefficient=get("drag_coefficient"),
        frontal_area_m2=get("frontal_area"),
        polar=_read_polar(get, section),
        engine=_read_engine(engine_owner),
    )
    jsbsim_name = str(read(jsbsim_owner, AIRCRAFT, "jsbsim") or "")
    if aircraft.engine is None and engine_owner.has("engine"):
        return unknown[0], jsbsim_name  # its engine is wrong (reported): not "needs an aircraft with an engine" on top
    return aircraft, jsbsim_name


def jsbsim_aircraft_folder() -> Path | None:
    """The folder of the aircraft the jsbsim package ships, found without importing it (None: not installed)."""
    spec = importlib.util.find_spec("jsbsim")
    if spec is None or spec.origin is None:
        return None
    return Path(spec.origin).parent / "aircraft"


def _check_jsbsim_aircraft(root: Section, name: str) -> None:
    """Model jsbsim needs an aircraft JSBSim ships (``aircraft/NAME/NAME.xml`` in the jsbsim package)."""
    given = root.data.get("aircraft")
    written = given.get("jsbsim") if isinstance(given, dict) else None
    if written is not None and not isinstance(written, str):
        return  # aircraft.jsbsim is given but is no name (a number): reported at its own line
    if not name and written is None:
        root.error(
            "model",
            "model jsbsim needs an aircraft that JSBSim has: give aircraft.jsbsim (e.g. c172p) or a preset with a "
            "jsbsim field",
        )
        return
    folder = jsbsim_aircraft_folder()
    shipped = shipped_jsbsim_aircraft(folder) if folder is not None else None
    if shipped is not None and name not in shipped:  # one of the names, not a path that may lead elsewhere
        where = root.section("aircraft") if isinstance(given, dict) else root
        where.error(
            "jsbsim" if where is not root else "aircraft",
            f"JSBSim has no aircraft {name!r} (the jsbsim package ships {', '.join(shipped)})",
        )


def shipped_jsbsim_aircraft(folder: Path) -> list[str]:
    """The aircraft in JSBSim's aircraft ``folder`` (sub-folders ``NAME/NAME.xml``), sorted."""
    return sorted(p.name for p in folder.iterdir() if (p / f"{p.name}.xml").is_file())


def _read_quantities(section: Section, key: str, kind: Kind) -> list[float]:
    """The list at ``key``, each entry a quantity of ``kind`` (NaN for an entry that is reported)."""
    values = []
    for path, value in section.items(key):
        try:
            values.append(parse_quantity(value, kind))
        except UnitError as error:
            section.document.error(path, str(error))
            values.append(math.nan)
    if isinstance(section.data.get(key), list) and not values:  # not a list at all: reported as that alone
        section.error(key, "must not be empty")
    return values


def _read_table(section: Section, key: str, kind: Kind, shape: tuple[int, ...]) -> list[Any]:
    """The nested list at ``key`` of the given shape, each number a quantity of ``kind``."""

    def read_level(path: tuple[str | int, ...], value: Any, depth: int) -> Any:
        if depth == len(shape):
            try:
                return parse_quantity(value, kind)
            except UnitError as error:
                section.document.error(path, str(error))
                return math.nan
        if not isinstance(value, list) or len(value) != shape[depth]:
            got = _entries(len(value)) if isinstance(value, list) else describe_value(value)
            section.document.error(path, f"must be a list of {_entries(shape[depth])} (the table's shape), got {got}")
            return None
        rows = [read_level((*path, i), item, depth + 1) for i, item in enumerate(value)]
        return None if any(row is None for row in rows) else rows

    return read_level((*section.path, key), section.data.get(key), 0) or []


def _entries(count: int) -> str:
    """``1 entry``, ``3 entries``."""
    return "1 entry" if count == 1 else f"{count} entries"


_ENGINES_READ: dict[int, tuple[object, ThrustTable]] = {}  # id(engine mapping) -> (it, its table), for presets
_ENGINES_KEPT = 16  # tables kept: a preset's table is thousands of numbers, read once per parsed preset


def _read_engine(owner: Section) -> ThrustTable | None:
    """The aircraft's thrust table (None when absent, or after reporting what is wrong with it).

    A table read without a problem is kept with the mapping it was read from (a cached preset's: every run
    of a sweep reads the same one), and that mapping gives the same table again without reading it.
    """
    data = owner.data.get("engine")
    kept = _ENGINES_READ.get(id(data))
    if kept is not None and kept[0] is data:
        return kept[1]
    table = _read_engine_table(owner)
    if table is not None and not owner.document.errors:
        if len(_ENGINES_READ) >= _ENGINES_KEPT:
            _ENGINES_READ.pop(next(iter(_ENGINES_READ)))
        _ENGINES_READ[id(data)] = (data, table)
    return table


def _read_engine_table(owner: Section) -> ThrustTable | None:
    if not owner.has("engine"):
        return None
    section = owner.section("engine")
    section.check_keys(ENGINE)
    axes = [
        _read_quantities(section, key, ENGINE[key].item_kind or "dimensionless")
        for key in ("throttle", "airspeed", "density")
    ]
    for key in ENGINE:
        if not section.has(key):
            section.error(key, "is required")
    if section.document.errors or not all(axes):
        return None
    thrust = _read_table(section, "thrust", "force", tuple(len(axis) for axis in axes))
    if not thrust or section.document.errors:
        return None
    try:
        return thrust_table(*axes, thrust)
    except EngineTableError as error:
        section.error(None, str(error))
        return None


def _read_polar(get: Any, section: Section) -> LiftDragPolar | None:
    """The lift curve and drag polar (None when a field is absent or wrong: reported already if it is needed)."""
    values = {
        key: get(key)
        for key in (
            "lift_slope",
            "zero_lift_angle",
            "max_lift_coefficient",
            "zero_lift_drag_coefficient",
            "induced_drag_factor",
        )
    }
    low = get("min_lift_coefficient")
    high = values["max_lift_coefficient"]
    if math.isfinite(low) and math.isfinite(high) and not low < high:
        section.error("min_lift_coefficient", f"must be below max_lift_coefficient ({high:g}), got {low:g}")
    if not all(math.isfinite(v) for v in values.values()):
        return None
    return LiftDragPolar.from_zero_lift_angle(
        values["lift_slope"],
        values["zero_lift_angle"],
        values["max_lift_coefficient"],
        values["zero_lift_drag_coefficient"],
        values["induced_drag_factor"],
        low if math.isfinite(low) else None,
    )


def load_aircraft_preset(path: Path) -> tuple[Aircraft, str]:
    """The aircraft of the preset file ``path`` (its polar required, as the point-mass model needs) and its ``jsbsim``.

    ``jsbsim`` is the JSBSim aircraft the preset was calibrated from ('' when it says none). Raises
    :class:`InputFileError` with every problem of the file.
    """
    holder = Document(path, "", {"aircraft": {"preset": path.stem}})  # a field missing from it is reported there
    aircraft, jsbsim = _read_aircraft(Section(holder, (), holder.data), holder, "point-mass", "polar", path)
    holder.raise_if_errors()
    return aircraft, jsbsim


def _aircraft_problem(root: Section, value: object) -> None:
    """Report an ``aircraft`` that is neither a preset's name nor a mapping of fields (or is missing)."""
    if value is None:
        root.error("aircraft", "is required: a preset's name (such as c172p) or a mapping of fields")
        return
    number = isinstance(value, int | float) and not isinstance(value, bool)
    hint = f" (quote it for a preset's name: '{value}')" if number else ""
    root.error("aircraft", f"must be a preset's name or a mapping of fields, got {describe_value(value)}{hint}")


def _load_preset(section: Section, scenario_path: Path, preset_file: Path | None = None) -> Section | None:
    """The preset file's root section; its name is looked up beside the scenario, then in the shipped set.

    ``preset_file``: the file to read instead, named by its path (:func:`load_aircraft_preset`), not looked up.
    """
    found = preset_file if preset_file is not None else _named_preset_file(section, scenario_path)
    if found is None:
        return None
    try:
        preset = _preset_document(found)
    except InputFileError as error:
        section.document.errors.extend(error.errors)
        return None
    root = preset.root("aircraft preset")
    # Problems inside the preset are reported against the preset file but raised with the scenario's: its
    # unknown fields too (checked before this, they went to a list of the preset's that nobody raised).
    preset.errors = section.document.errors
    root.check_keys([key for key in AIRCRAFT if key != "preset"])
    return root


def _named_preset_file(section: Section, scenario_path: Path) -> Path | None:
    """The file of the preset ``section`` names, or None after reporting a bad name or one not found."""
    name = section.string("preset")
    problem = preset_name_problem(name)
    if problem is not None:
        section.error("preset", problem)
        return None
    found = _found_preset(name, scenario_path)
    if found is None:
        available = _available_presets(scenario_path)
        hint = f"; available: {', '.join(available)}" if available else ""
        section.error("preset", f"no aircraft preset {name!r} (looked in {PRESET_FOLDER}/ beside the scenario){hint}")
    return found


def preset_name_problem(name: str) -> str | None:
    """What is wrong with ``name`` as a preset's name (the message for its ``aircraft`` line), or None.

    A preset is named as its file ``aircraft/NAME.yaml`` is: a plain file name (:func:`name_problem`), not a
    path (``../p`` read the scenario ``p.yaml`` itself as its preset, ``../../x/737`` a file of any folder).
    """
    problem = name_problem(name)
    if problem is None:
        return None
    where = f"{PRESET_FOLDER}/NAME.yaml beside the scenario, or a shipped one"
    return f"{shown_name(name)} is not a preset's name: it {problem} (a preset NAME is the file {where})"


def _preset_folders(scenario_path: Path) -> tuple[Path, Path]:
    """Where presets are looked for, in order: the presets folder beside the scenario, then ours."""
    return scenario_path.parent / PRESET_FOLDER, SHIPPED_PRESETS


def _preset_candidates(name: str, scenario_path: Path) -> list[Path]:
    """The files preset ``name`` may be, in order (:func:`_preset_folders`)."""
    return [folder / f"{name}.yaml" for folder in _preset_folders(scenario_path)]


def _found_preset(name: str, scenario_path: Path) -> Path | None:
    """The file of preset ``name`` for the scenario at ``scenario_path`` (:func:`_preset_candidates`), or None.

    None too for a name that is no preset's (:func:`preset_name_problem`): it is looked up nowhere.
    """
    if preset_name_problem(name) is not None:
        return None
    return next((path for path in _preset_candidates(name, scenario_path) if path.is_file()), None)  # not a FIFO


def _available_presets(scenario_path: Path) -> list[str]:
    """The names of the presets the scenario at ``scenario_path`` can name: those :func:`_found_preset` finds."""
    names = {
        path.stem
        for folder in _preset_folders(scenario_path)
        for path in folder.glob("*.yaml")
        if preset_name_problem(path.stem) is None and path.is_file()
    }
    return sorted(names)


def _preset_document(path: Path) -> Document:
    """The preset file's parsed YAML, read once per file and version (a sweep's runs share one preset)."""
    stat = path.stat()
    cached = _parsed_preset(path.resolve(), stat.st_mtime_ns, stat.st_size)
    return Document(cached.path, cached.text, cached.data, cached.lines)  # its own list of errors


@functools.lru_cache(maxsize=16)
def _parsed_preset(path: Path, _mtime_ns: int, _size: int) -> Document:
    return load_document(path)


def _read_initial(section: Section, world: World) -> tuple[InitialState, float, float | None]:
    """The initial state, thrust (N) and throttle (None when not given); with a trim, what it does not set."""
    section.check_keys(INITIAL)
    if section.has("trim"):
        for key in TRIM_SETS:
            if section.has(key):
                section.error(key, "is set by initial.trim: give one or the other")
    height = read_height(section, INITIAL["altitude"], world.ground_altitude_m)
    initial = InitialState(
        east_m=read(section, INITIAL, "east"),
        north_m=read(section, INITIAL, "north"),
        height_m=height,
        speed_mps=_read_initial_speed(section, world, height),
        vertical_speed_mps=read(section, INITIAL, "vertical_speed"),
        heading_rad=normalised_heading_rad(read(section, INITIAL, "heading")),
        pitch_rad=read(section, INITIAL, "pitch"),
        bank_rad=read(section, INITIAL, "bank"),
    )
    throttle = read(section, INITIAL, "throttle") if section.has("throttle") else None
    if throttle is not None and section.has("thrust"):
        section.error("throttle", "give initial.thrust or initial.throttle, not both")
    return initial, read(section, INITIAL, "thrust"), throttle


def _as_written(section: Section, condition: TrimCondition) -> str:
    """What a trim's message (in SI, from the core) reads as in the units written: the speed and the altitude.

    `` (initial.speed '95 kt' is 48.8722 m/s, initial.altitude '3000 ft' is 914.4 m above the ground)``, of
    those written with a unit other than the SI one; empty when there are none.
    """
    key = next((k for k in INITIAL_SPEEDS if section.has(k)), "speed")
    figures = ((key, condition.airspeed_mps, "m/s", ""), ("altitude", condition.height_m, "m", " above the ground"))
    shown = [
        f"initial.{name} {section.data[name]!r} is {value:g} {unit}{where}"
        for name, value, unit, where in figures
        if _written_in_other_units(section, name, unit)
    ]
    return f" ({', '.join(shown)})" if shown else ""


def _written_in_other_units(section: Section, key: str, si_unit: str) -> bool:
    """Whether field ``key`` is written as text with a unit that is not ``si_unit`` (``'95 kt'``, not ``'50 m/s'``)."""
    value = section.data.get(key)
    return isinstance(value, str) and has_unit(value) and value.split(maxsplit=1)[-1].strip() != si_unit


def _read_initial_speed(section: Section, world: World, height_m: float) -> float:
    """The initial speed (m/s): ``speed``, or the true airspeed of ``calibrated_airspeed`` or ``mach`` there."""
    given = [key for key in INITIAL_SPEEDS if section.has(key)]
    if len(given) != 1:
        section.error(
            given[1] if given else "speed",
            "give one of initial.speed, initial.calibrated_airspeed, initial.mach"
            if given
            else "is required (or initial.calibrated_airspeed, or initial.mach)",
        )
        return math.nan
    key = given[0]
    value = read(section, INITIAL, key)
    if key == "speed" or not math.isfinite(value):
        return value
    if not isinstance(world.atmosphere, StandardAtmosphere):
        section.error(key, NEEDS_STANDARD_AIR)
        return math.nan
    altitude = world.ground_altitude_m + height_m
    kind = "mach" if key == "mach" else "calibrated_airspeed"
    return true_airspeed_mps(kind, value, altitude, world.atmosphere.temperature_deviation_k)


def _check_paper_speed(section: Section, model_name: str, initial: InitialState) -> None:
    """The paper model must start flying forwards: its V at t = 0 greater than 0.

    Its V is the speed through the air along the heading, (v - w) . i (section 4.1), and its drag
    D = 1/2 rho V^2 A C_D, from V^2 alone, always acts backwards along the body: flown backwards (V < 0) it
    would push the aircraft ever faster backwards. The model stays as the paper writes it, so the loader
    refuses such a start (at V = 0 the airflow "from the front" it assumes is not there either). ``initial.speed``
    is that V at t = 0 in any wind: it is relative to the air, and the ground velocity starts as it plus the wind
    (:func:`~flightsim_cli.core.simulation.initial_state_vector`).
    """
    speed = initial.speed_mps
    if model_name != "paper" or not math.isfinite(speed) or speed > 0.0:
        return
    value = section.data.get("speed")
    shown = repr(value) if isinstance(value, str) else f"{speed:g} m/s"
    section.error(
        "speed",
        f"must be greater than 0 m/s in the paper model, got {shown}: its V is the speed through the air "
        "along the heading and its drag (from V^2) always pushes backwards; to fly the other way, turn the heading",
    )


def _thrust_mode(initial: Section, aircraft: Aircraft, use: AxisUse, throttle: float | None) -> float | None:
    """The initial throttle if the scenario flies by the engine's throttle, else None (it flies by thrust).

    By throttle: ``initial.throttle`` or a throttle command is given, or the scenario trims an aircraft with an
    engine and sets no thrust. Throttles need an engine.
    """
    by_throttle = throttle is not None or "throttle" in use.thrust_source
    if by_throttle and aircraft.engine is None and math.isfinite(aircraft.mass_kg):
        message = "needs an aircraft with an engine (aircraft.engine, e.g. a preset written by flightsim calibrate)"
        if throttle is not None:
            initial.error("throttle", message)
        else:
            initial.document.error(use.thrust_source["throttle"], message)
    if by_throttle and initial.has("thrust") and throttle is None:
        where = format_path(use.thrust_source["throttle"])
        initial.error("thrust", f"this scenario sets the throttle ({where}): give initial.throttle instead")
    trims_engine = initial.has("trim") and aircraft.engine is not None and "thrust" not in use.thrust_source
    if throttle is None and (by_throttle or trims_engine):
        return 0.0  # the trim, or the default throttle of a scenario that sets it later
    return throttle


def _check_jsbsim_flight(
    world_section: Section, world: World, aircraft: Aircraft, use: AxisUse, throttle: float | None
) -> None:
    """What model jsbsim does not fly (yet), known before JSBSim starts: reported at its field, as ``check`` does.

    JSBSim flies in its standard atmosphere on a standard day; a scenario that flies by thrust has its thrust
    turned into JSBSim's throttle through the aircraft's engine table, so it needs one.
    """
    document = world_section.document
    said = {error.field for error in document.errors}  # a value already refused is not refused twice
    if not isinstance(world.atmosphere, StandardAtmosphere) and "world.atmosphere" not in said:
        world_section.error("atmosphere", "model jsbsim flies in JSBSim's standard atmosphere (atmosphere: isa)")
    deviation = world.atmosphere.temperature_deviation_k if isinstance(world.atmosphere, StandardAtmosphere) else 0.0
    if math.isfinite(deviation) and deviation != 0.0:
        world_section.error(
            "temperature_deviation",
            "model jsbsim flies a standard day (JSBSim's temperature bias also changes the pressure at an altitude, "
            "where our models keep the standard pressure)",
        )
    if throttle is None and "thrust" in use.thrust_source and aircraft.engine is None:
        document.error(
            use.thrust_source["thrust"],
            "model jsbsim turns thrust into throttle through the aircraft's engine table: it has none (give "
            "aircraft.engine, e.g. a preset written by flightsim calibrate, or command the throttle)",
        )


def _apply_trim(
    section: Section,
    model: PaperModel | PointMassModel | None,
    initial: InitialState,
    limits: ControlLimits,
    use: AxisUse,
) -> tuple[TrimmedFlight | None, InitialState, float, float | None]:
    """Trim ``model`` as ``initial.trim`` asks: the trimmed initial state, thrust and throttle (or the error).

    ``model`` None: model jsbsim of an aircraft without a polar, which JSBSim alone trims (:func:`_jsbsim_trim`).
    """
    value = section.data["trim"]
    if value == "level":
        trim_section = Section(section.document, (*section.path, "trim"), {})
    elif isinstance(value, dict):
        trim_section = section.section("trim")
    else:
        section.error("trim", f"must be 'level' or a mapping of {', '.join(TRIM)}, got {value!r}")
        return None, initial, 0.0, None
    trim_section.check_keys(TRIM)
    throttle = read(trim_section, TRIM, "throttle") if trim_section.has("throttle") else None
    if throttle is not None and trim_section.has("flight_path"):
        trim_section.error("throttle", "give flight_path or throttle, not both: a climb at a throttle finds its gamma")
    condition = TrimCondition(
        airspeed_mps=initial.speed_mps,
        height_m=initial.height_m,
        flight_path_rad=read(trim_section, TRIM, "flight_path"),
        bank_rad=read(trim_section, TRIM, "bank", minimum=-limits.bank_limit_rad, maximum=limits.bank_limit_rad),
        throttle=throttle,
    )
    if section.document.errors or not initial.speed_mps > 0.0:
        if not initial.speed_mps > 0.0:
            section.error("speed", "must be a positive true airspeed to trim at")
        return None, initial, 0.0, None
    if model is None:
        return _jsbsim_trim(trim_section, condition, initial)
    try:
        flight = trim(model, condition, max_thrust_n=limits.max_thrust_n)
    except TrimError as error:
        section.error("trim", f"no trim: {error}{_as_written(section, condition)}")
        return None, initial, 0.0, None
    trimmed = flight.initial_state(condition, initial.heading_rad, initial.east_m, initial.north_m)
    by_throttle = model.aircraft.engine is not None and "thrust" not in use.thrust_source
    return flight, trimmed, flight.thrust_n, flight.throttle if by_throttle else None


def _jsbsim_trim(
    trim_section: Section, condition: TrimCondition, initial: InitialState
) -> tuple[TrimmedFlight | None, InitialState, float, float | None]:
    """The trim request as JSBSim will fly it, for an aircraft without a polar: its flight path and bank.

    Its pitch, thrust and coefficients are JSBSim's, known once JSBSim trims (NaN here). A climb at a throttle
    needs the polar to find its flight-path angle, so it is refused.
    """
    if condition.throttle is not None:
        trim_section.error(
            "throttle",
            "model jsbsim trims at a throttle through the aircraft's polar (it finds that climb's flight path): "
            "the aircraft has none; give flight_path",
        )
        return None, initial, 0.0, None
    nan = math.nan
    flight = TrimmedFlight(nan, condition.bank_rad, nan, nan, condition.flight_path_rad, nan, nan, nan)
    return flight, flight.initial_state(condition, initial.heading_rad, initial.east_m, initial.north_m), nan, None


def _read_controls_hold(
    controls: Section, world: World, model: ChosenModel, limits: ControlLimits, use: AxisUse
) -> list[HoldCommand]:
    """``controls.hold``: the holds engaged at t = 0."""
    if not controls.has("hold"):
        return []
    hold = read_hold(controls.section("hold"), 0.0, world, model, limits.bank_limit_rad)
    if hold is None:
        return []
    engage(use, hold, "controls.hold")
    return [hold]


def _read_limits(section: Section) -> ControlLimits:
    section.check_keys(LIMITS)
    return ControlLimits(
        pitch_limit_rad=read(section, LIMITS, "pitch"),
        bank_limit_rad=read(section, LIMITS, "bank"),
        max_thrust_n=read(section, LIMITS, "max_thrust"),
    )


def _read_keyboard(section: Section) -> Keyboard:
    section.check_keys(KEYBOARD)
    return Keyboard(
        thrust_rate_nps=read(section, KEYBOARD, "thrust_rate"),
        roll_rate_radps=read(section, KEYBOARD, "roll_rate"),
    )


def _check_initial_against_limits(root: Section, initial: InitialState, thrust: float, limits: ControlLimits) -> None:
    initial_section = root.section("initial")
    # Angles outside +-90 deg (pitch) and +-180 deg (bank) were reported already.
    if limits.pitch_limit_rad < abs(initial.pitch_rad) <= math.pi / 2:
        said = f"{math.degrees(initial.pitch_rad):g} deg is beyond controls.limits.pitch"
        initial_section.error("pitch", f"{said} ({math.degrees(limits.pitch_limit_rad):g} deg)")
    if limits.bank_limit_rad < abs(initial.bank_rad) <= math.pi:
        said = f"{math.degrees(initial.bank_rad):g} deg is beyond controls.limits.bank"
        initial_section.error("bank", f"{said} ({math.degrees(limits.bank_limit_rad):g} deg)")
    if thrust > limits.max_thrust_n:
        shown, limit = figures_apart(thrust, limits.max_thrust_n, significant_figures, least=6)
        initial_section.error("thrust", f"{shown} N is above controls.limits.max_thrust ({limit} N)")


def _read_script(
    controls: Section,
    duration_s: float,
    keyboard: Keyboard,
    use: AxisUse,
    flight: tuple[World, ChosenModel, ControlLimits],
) -> tuple[list[Command], list[HoldCommand]]:
    """The script's commands and its hold commands, checked for time order and the axes' rules."""
    commands: list[Command] = []
    holds: list[HoldCommand] = []
    held: set[str] = set()
    previous_time = 0.0
    for path, value in controls.items("script"):
        item = controls.child(path, value, "script command")
        if item is None:
            continue
        item.check_keys(COMMAND)
        problems = len(item.document.errors)
        time_s = read(item, COMMAND, "at")
        if len(item.document.errors) > problems:
            pass  # at's own problem (before 0 s, not a time) is reported: an order against it would contradict it
        elif time_s < previous_time:
            item.error("at", f"commands must be in time order: {time_s:g} s comes after {previous_time:g} s")
        elif math.isfinite(duration_s) and time_s > duration_s:
            item.error("at", f"is after the end of the run ({duration_s:g} s)")
        previous_time = max(previous_time, time_s) if math.isfinite(time_s) else previous_time
        actions = [key for key in COMMAND_ACTIONS if item.has(key)]  # a null is not given, as everywhere
        if len(actions) != 1:
            found = f"got {', '.join(actions)}" if actions else "got none"
            item.error(None, f"a command needs exactly one of {', '.join(COMMAND_ACTIONS)} ({found})")
            continue
        action = actions[0]
        if action == "hold":
            world, model, limits = flight
            hold = read_hold(item.section("hold"), time_s, world, model, limits.bank_limit_rad)
            if hold is not None:
                engage(use, hold, format_path(path))
                holds.append(hold)
            continue
        command = _read_command(item, action, time_s, held, keyboard)
        if command is None:
            continue
        for axis in command_axes(command):
            use.check_free(item, action, axis, time_s)
        if action in ("thrust", "throttle") or (action == "press" and command.key in "WS"):  # type: ignore[union-attr]
            use.use_thrust_by(item, action, "throttle" if action == "throttle" else "thrust")
        commands.append(command)
    return commands, holds


def _read_command(item: Section, action: str, time_s: float, held: set[str], keyboard: Keyboard) -> Command | None:
    if action == "throttle":
        return read_throttle_command(item, time_s)
    if action == "thrust" and isinstance(item.data["thrust"], dict):
        ramp = item.section("thrust")
        ramp.check_keys(RAMP)
        return RampThrust(time_s, read(ramp, RAMP, "to"), read(ramp, RAMP, "over"))
    if action == "thrust":
        return SetThrust(time_s, read(item, COMMAND, "thrust"))
    if action == "pitch_rate":
        return SetPitchRate(time_s, read(item, COMMAND, "pitch_rate"))
    if action == "roll_rate":
        return SetRollRate(time_s, read(item, COMMAND, "roll_rate"))
    return _read_key_command(item, action, time_s, held, keyboard)


def _read_key_command(item: Section, action: str, time_s: float, held: set[str], keyboard: Keyboard) -> Command | None:
    """A press or release of W, S, A or D; checks the key does something and presses pair with releases."""
    key = read(item, COMMAND, action)
    if key not in ("W", "S", "A", "D"):
        return None
    if action == "press":
        rate = keyboard.thrust_rate_nps if key in "WS" else keyboard.roll_rate_radps
        if rate == 0.0:
            setting = "thrust_rate" if key in "WS" else "roll_rate"
            item.error("press", f"key {key} does nothing: set controls.keyboard.{setting}")
        if key in held:
            item.error("press", f"key {key} is already held down")
        held.add(key)
        return KeyPress(time_s, key)
    if key not in held:
        item.error("release", f"key {key} is not held down (press it first)")
    held.discard(key)
    return KeyRelease(time_s, key)


def _read_outputs(section: Section, duration_s: float, dt_s: float) -> Outputs:
    section.check_keys(OUTPUTS)
    rate = read(section, OUTPUTS, "log_rate")
    if not section.has("log_rate") and math.isfinite(dt_s) and dt_s > 0.0:
        rate = _default_log_rate_hz(rate, duration_s, dt_s)
    if math.isfinite(rate) and math.isfinite(dt_s) and rate * dt_s > 1.0 + 1e-9:  # .12g: the digits that differ
        section.error("log_rate", f"must be at most 1/dt = {1.0 / dt_s:.12g} Hz, got {rate:.12g} Hz")
    elif section.has("log_rate") and (problem := _log_rate_problem(rate, duration_s, dt_s)) is not None:
        section.error("log_rate", problem)
    return Outputs(
        log=read(section, OUTPUTS, "log"),
        plot=read(section, OUTPUTS, "plot"),
        plot_format=read(section, OUTPUTS, "plot_format"),
        log_rate_hz=rate,
    )
