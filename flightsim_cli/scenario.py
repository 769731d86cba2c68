"""Scenario files: YAML in, a frozen, validated, SI :class:`Scenario` out.

The format is declared in :mod:`flightsim_cli.scenario_fields`. Every problem is reported as
``FILE:LINE: field.path: what is wrong`` (all of them at once) by raising
:class:`~flightsim_cli.yaml_source.InputFileError`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from flightsim_cli.core.atmosphere import ConstantAtmosphere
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
from flightsim_cli.core.integrators import INTEGRATORS, StepFn
from flightsim_cli.core.paper_model import PaperModel
from flightsim_cli.core.vehicle import Aircraft, InitialState, World
from flightsim_cli.scenario_fields import (
    AIRCRAFT,
    COMMAND,
    COMMAND_ACTIONS,
    CONTROLS,
    INITIAL,
    KEYBOARD,
    LIMITS,
    MODEL,
    ORIGIN,
    OUTPUTS,
    RAMP,
    TOP,
    WORLD,
    FieldSpec,
)
from flightsim_cli.yaml_source import MISSING, Document, InputFileError, Section, load_document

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

    def model(self) -> FlightModel:
        """The flight model the scenario names, with its options."""
        options = dict(self.model_options)
        return PaperModel(self.aircraft, self.world, forward_axis=options["forward_axis"])  # type: ignore[arg-type]

    def inputs(self) -> InputChannels:
        """The control script compiled into thrust, pitch and bank channels."""
        return compile_controls(
            list(self.commands),
            self.initial_thrust_n,
            self.initial.pitch_rad,
            self.initial.bank_rad,
            self.limits,
            self.keyboard,
        )

    @property
    def step(self) -> StepFn:
        """The integrator's step function."""
        return INTEGRATORS[self.integrator]

    @property
    def log_every_steps(self) -> int:
        """How many integration steps between logged samples (at least 1)."""
        return max(1, round(1.0 / (self.outputs.log_rate_hz * self.dt_s)))


def read(section: Section, specs: dict[str, FieldSpec], key: str, **bounds: float) -> Any:
    """Read field ``key`` of ``section`` as its :class:`FieldSpec` says (unit, default, choices)."""
    spec = specs[key]
    default = MISSING if spec.required else spec.default
    if spec.is_quantity:
        return section.quantity(key, spec.kind, default, **bounds)  # type: ignore[arg-type]
    if spec.kind == "degrees":
        return section.quantity(key, "dimensionless", default, shown_unit="deg", **bounds)
    if spec.kind == "choice":
        return section.string(key, default, spec.choices)
    if spec.kind == "boolean":
        return section.boolean(key, default)
    if spec.kind == "integer":
        return section.integer(key, default)
    return section.string(key, default)


def load_scenario(path: Path) -> Scenario:
    """Read, validate and convert a scenario file; raises :class:`InputFileError` listing every problem."""
    document = load_document(path)
    root = document.root("scenario")
    root.check_keys(TOP)
    duration = read(root, TOP, "duration", exclusive_minimum=0.0)
    dt = read(root, TOP, "dt", exclusive_minimum=0.0)
    if math.isfinite(duration) and math.isfinite(dt) and dt > duration > 0:
        root.error("dt", f"must not exceed the duration ({duration:g} s), got {dt:g} s")
    name = read(root, TOP, "name") if root.has("name") else path.stem
    model_name, model_options = _read_model(root)
    world, origin = _read_world(root.section("world"))
    aircraft = _read_aircraft(root, document)
    initial, thrust = _read_initial(root.section("initial", required=True))
    controls = root.section("controls")
    controls.check_keys(CONTROLS)
    limits = _read_limits(controls.section("limits"))
    keyboard = _read_keyboard(controls.section("keyboard"))
    commands = _read_script(controls, duration, keyboard)
    outputs = _read_outputs(root.section("outputs"), dt)
    _check_initial_against_limits(root, initial, thrust, limits)
    description = read(root, TOP, "description")
    integrator = read(root, TOP, "integrator")
    document.raise_if_errors()
    return Scenario(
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
    )


def _read_model(root: Section) -> tuple[str, tuple[tuple[str, str], ...]]:
    if isinstance(root.data.get("model"), str):  # the short form, model: NAME, reported as "model"
        section = Section(root.document, (), {"model": root.data["model"]})
        return read(section, {"model": MODEL["name"]}, "model"), (("forward_axis", MODEL["forward_axis"].default),)
    section = root.section("model")
    section.check_keys(MODEL)
    name = read(section, MODEL, "name")
    return name, (("forward_axis", read(section, MODEL, "forward_axis")),)


def _read_world(section: Section) -> tuple[World, Origin]:
    section.check_keys(WORLD)
    density = read(section, WORLD, "density", exclusive_minimum=0.0)
    gravity = read(section, WORLD, "gravity", minimum=0.0)
    origin_section = section.section("origin")
    origin_section.check_keys(ORIGIN)
    origin = Origin(
        latitude_deg=read(origin_section, ORIGIN, "latitude_deg", minimum=-90.0, maximum=90.0),
        longitude_deg=read(origin_section, ORIGIN, "longitude_deg", minimum=-180.0, maximum=180.0),
        altitude_m=read(origin_section, ORIGIN, "altitude"),
    )
    world = World(gravity, ConstantAtmosphere(density), ground_altitude_m=origin.altitude_m)
    return world, origin


def _read_aircraft(root: Section, document: Document) -> Aircraft:
    """The aircraft mapping, or a preset name, or a mapping that starts from a preset and overrides fields.

    A field given in the scenario is read (and reported) there; one taken from the preset, in the preset.
    """
    value = root.data.get("aircraft")
    if isinstance(value, str):
        section = Section(document, ("aircraft",), {"preset": value})
    else:
        section = root.section("aircraft", required=True)
    section.check_keys(AIRCRAFT)
    preset = _load_preset(section, document.path) if section.has("preset") else None
    if section.has("preset") and preset is None:
        return Aircraft("unknown", math.nan, math.nan, math.nan, math.nan, math.nan)

    def get(key: str, **bounds: float) -> float:
        owner = preset if preset is not None and key not in section.data and key in preset.data else section
        return read(owner, AIRCRAFT, key, **bounds)

    name = section.data.get("name") or (preset.data.get("name") or preset.document.path.stem if preset else "aircraft")
    return Aircraft(
        name=str(name),
        mass_kg=get("mass", exclusive_minimum=0.0),
        wing_area_m2=get("wing_area", exclusive_minimum=0.0),
        lift_coefficient=get("lift_coefficient"),
        drag_coefficient=get("drag_coefficient", minimum=0.0),
        frontal_area_m2=get("frontal_area", minimum=0.0),
    )


def _load_preset(section: Section, scenario_path: Path) -> Section | None:
    """The preset file's root section; its name is looked up beside the scenario, then in the shipped set."""
    name = section.string("preset")
    candidates = [scenario_path.parent / PRESET_FOLDER / f"{name}.yaml", SHIPPED_PRESETS / f"{name}.yaml"]
    if name.endswith((".yaml", ".yml")):
        candidates.insert(0, scenario_path.parent / name)
    found = next((path for path in candidates if path.is_file()), None)
    if found is None:
        available = sorted({p.stem for folder in {c.parent for c in candidates} for p in folder.glob("*.yaml")})
        hint = f"; available: {', '.join(available)}" if available else ""
        section.error("preset", f"no aircraft preset {name!r} (looked in {PRESET_FOLDER}/ beside the scenario){hint}")
        return None
    try:
        preset = load_document(found)
    except InputFileError as error:
        section.document.errors.extend(error.errors)
        return None
    root = preset.root("aircraft preset")
    root.check_keys([key for key in AIRCRAFT if key != "preset"])
    # Problems inside the preset are reported against the preset file but raised with the scenario's.
    preset.errors = section.document.errors
    return root


def _read_initial(section: Section) -> tuple[InitialState, float]:
    section.check_keys(INITIAL)
    initial = InitialState(
        east_m=read(section, INITIAL, "east"),
        north_m=read(section, INITIAL, "north"),
        height_m=read(section, INITIAL, "altitude", exclusive_minimum=0.0),
        speed_mps=read(section, INITIAL, "speed"),
        vertical_speed_mps=read(section, INITIAL, "vertical_speed"),
        heading_rad=read(section, INITIAL, "heading"),
        pitch_rad=read(section, INITIAL, "pitch", minimum=-math.pi / 2, maximum=math.pi / 2),
        bank_rad=read(section, INITIAL, "bank", minimum=-math.pi, maximum=math.pi),
    )
    return initial, read(section, INITIAL, "thrust", minimum=0.0)


def _read_limits(section: Section) -> ControlLimits:
    section.check_keys(LIMITS)
    return ControlLimits(
        pitch_limit_rad=read(section, LIMITS, "pitch", exclusive_minimum=0.0, maximum=math.pi / 2),
        bank_limit_rad=read(section, LIMITS, "bank", exclusive_minimum=0.0, maximum=math.pi),
        max_thrust_n=read(section, LIMITS, "max_thrust", minimum=0.0),
    )


def _read_keyboard(section: Section) -> Keyboard:
    section.check_keys(KEYBOARD)
    return Keyboard(
        thrust_rate_nps=read(section, KEYBOARD, "thrust_rate", minimum=0.0),
        roll_rate_radps=read(section, KEYBOARD, "roll_rate", minimum=0.0),
    )


def _check_initial_against_limits(root: Section, initial: InitialState, thrust: float, limits: ControlLimits) -> None:
    initial_section = root.section("initial")
    # Angles outside +-90 deg (pitch) and +-180 deg (bank) were reported already.
    if limits.pitch_limit_rad < abs(initial.pitch_rad) <= math.pi / 2:
        initial_section.error("pitch", "is beyond controls.limits.pitch")
    if limits.bank_limit_rad < abs(initial.bank_rad) <= math.pi:
        initial_section.error("bank", "is beyond controls.limits.bank")
    if thrust > limits.max_thrust_n:
        initial_section.error("thrust", "is above controls.limits.max_thrust")


def _read_script(controls: Section, duration_s: float, keyboard: Keyboard) -> list[Command]:
    commands: list[Command] = []
    held: set[str] = set()
    previous_time = 0.0
    for path, value in controls.items("script"):
        item = controls.child(path, value, "script command")
        if item is None:
            continue
        item.check_keys(COMMAND)
        time_s = read(item, COMMAND, "at", minimum=0.0)
        if time_s < previous_time:
            item.error("at", f"commands must be in time order: {time_s:g} s comes after {previous_time:g} s")
        elif math.isfinite(duration_s) and time_s > duration_s:
            item.error("at", f"is after the end of the run ({duration_s:g} s)")
        previous_time = max(previous_time, time_s) if math.isfinite(time_s) else previous_time
        actions = [key for key in COMMAND_ACTIONS if key in item.data]
        if len(actions) != 1:
            found = f"got {', '.join(actions)}" if actions else "got none"
            item.error(None, f"a command needs exactly one of {', '.join(COMMAND_ACTIONS)} ({found})")
            continue
        command = _read_command(item, actions[0], time_s, held, keyboard)
        if command is not None:
            commands.append(command)
    return commands


def _read_command(item: Section, action: str, time_s: float, held: set[str], keyboard: Keyboard) -> Command | None:
    if action == "thrust" and isinstance(item.data["thrust"], dict):
        ramp = item.section("thrust")
        ramp.check_keys(RAMP)
        target = read(ramp, RAMP, "to", minimum=0.0)
        return RampThrust(time_s, target, read(ramp, RAMP, "over", exclusive_minimum=0.0))
    if action == "thrust":
        return SetThrust(time_s, read(item, COMMAND, "thrust", minimum=0.0))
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


def _read_outputs(section: Section, dt_s: float) -> Outputs:
    section.check_keys(OUTPUTS)
    rate = read(section, OUTPUTS, "log_rate", exclusive_minimum=0.0)
    if math.isfinite(rate) and math.isfinite(dt_s) and rate * dt_s > 1.0 + 1e-9:
        section.error("log_rate", f"must be at most 1/dt = {1.0 / dt_s:g} Hz, got {rate:g} Hz")
    return Outputs(
        log=read(section, OUTPUTS, "log"),
        plot=read(section, OUTPUTS, "plot"),
        plot_format=read(section, OUTPUTS, "plot_format"),
        log_rate_hz=rate,
    )
