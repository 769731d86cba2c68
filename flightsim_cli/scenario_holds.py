"""Scenario files: holds, the throttle and the trim (``controls.hold``, script ``hold``/``throttle``, ``initial.trim``).

Read like the rest of a scenario (:mod:`flightsim_cli.scenario`): every problem is reported as
``FILE:LINE: field: message``. The rules (README, "Holds, throttle and trim"):

* each of the three axes (pitch, bank, thrust) is either scripted or held; a hold engaged on an axis keeps it
  to the end of the run, and a later script command on that axis is an error (a later ``hold`` retargets);
* the thrust axis flies by thrust (N) or, with an engine, by throttle, not both; W and S change thrust, so
  they need a scenario that flies by thrust;
* calibrated airspeed and Mach need the standard atmosphere, a heading hold a model that turns (point-mass, jsbsim).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from flightsim_cli.aviation_conventions import normalised_heading_rad, read_height
from flightsim_cli.core.atmosphere import StandardAtmosphere
from flightsim_cli.core.controls import (
    Command,
    KeyPress,
    KeyRelease,
    RampThrottle,
    RampThrust,
    SetPitchRate,
    SetRollRate,
    SetThrottle,
    SetThrust,
)
from flightsim_cli.core.holds import NEEDS_AIR_DATA, BankHold, HoldCommand, PitchHold, ThrustHold
from flightsim_cli.core.vehicle import World
from flightsim_cli.scenario_fields import (
    COMMAND,
    HOLD,
    HOLD_BANK,
    HOLD_PITCH,
    HOLD_THRUST,
    THROTTLE_RAMP,
    FieldSpec,
)
from flightsim_cli.yaml_source import FieldPath, Section, format_path

AXES = ("pitch", "bank", "thrust")

NEEDS_STANDARD_AIR = "needs world.atmosphere: isa (the standard atmosphere's pressure and temperature)"


@dataclass(frozen=True)
class ChosenModel:
    """The model a scenario flies, and what chose it: the command line, the file, or a sweep's ``vary`` entry.

    ``by_option``: ``--model``; ``varied_by``: the entry's path as the sweep file writes it (``model.name``).
    """

    name: str
    by_option: bool = False
    varied_by: str = ""

    def instead(self, name: str, without: str) -> str:
        """How to fly model ``name`` instead, where this one was chosen: ``use --model NAME``, ``use model: NAME``.

        A sweep's run whose model a ``vary`` entry sets: ``vary model.name to NAME only, or {without}``; the
        base scenario, which every run flies, need not change models, but ``without`` what this one refuses.
        """
        if self.varied_by:
            return f"vary {self.varied_by} to {name} only, or {without}"
        return f"use --model {name}" if self.by_option else f"use model: {name}"


@dataclass
class AxisUse:
    """Who flies each axis: where a hold engaged it (time and field), and how the thrust axis is set."""

    held: dict[str, tuple[float, str]] = field(default_factory=dict)  # axis -> (time s, where)
    thrust_source: dict[str, FieldPath] = field(default_factory=dict)  # "thrust" or "throttle" -> its first field

    def check_free(self, item: Section, key: str, axis: str, time_s: float) -> None:
        """Report a script command on ``axis`` at or after the time a hold took it."""
        if axis in self.held and math.isfinite(time_s) and time_s >= self.held[axis][0]:
            since, where = self.held[axis]
            item.error(
                key,
                f"the {axis} is held from t = {since:g} s ({where}): a hold keeps its axis to the end of the run "
                "(change its target with another hold)",
            )

    def use_thrust_by(self, item: Section, key: str, how: str) -> None:
        """Record that the thrust axis is set by ``how`` (thrust or throttle); report a mix of the two."""
        other = "throttle" if how == "thrust" else "thrust"
        if other in self.thrust_source:
            item.error(
                key,
                f"this scenario sets the {other} ({format_path(self.thrust_source[other])}): it flies by thrust or by "
                "the engine's throttle, not both",
            )
        self.thrust_source.setdefault(how, (*item.path, key))


def _one_of(section: Section, specs: dict[str, FieldSpec], world: World) -> tuple[str, float] | None:
    """The one quantity an axis holds (exactly one of ``specs``), read with its unit and bounds."""
    section.check_keys(specs)
    given = [key for key in specs if section.has(key)]
    if len(given) != 1:
        found = f"got {', '.join(given)}" if given else "got none"
        section.error(None, f"give exactly one of {', '.join(specs)} ({found})")
        return None
    key = given[0]
    spec = specs[key]
    if key == "altitude":
        value = read_height(section, spec, world.ground_altitude_m)
    else:
        value = section.quantity(key, spec.kind, **spec.bounds)  # type: ignore[arg-type]
    if key in NEEDS_AIR_DATA and not isinstance(world.atmosphere, StandardAtmosphere):
        section.error(key, NEEDS_STANDARD_AIR)
    return (key, value) if math.isfinite(value) else None


def read_hold(
    section: Section, time_s: float, world: World, model: ChosenModel, bank_limit_rad: float
) -> HoldCommand | None:
    """A ``hold`` mapping (``controls.hold`` or a script command's) as a :class:`HoldCommand` at ``time_s``.

    ``model``: the model that flies it, and where it was chosen (a refusal's advice names the same place).
    """
    section.check_keys(HOLD)
    if not any(section.has(axis) for axis in AXES):
        section.error(None, f"give at least one of {', '.join(AXES)}")
        return None
    pitch = bank = thrust = None
    if section.has("pitch"):
        held = _one_of(section.section("pitch"), HOLD_PITCH, world)
        pitch = PitchHold(held[0], held[1]) if held else None  # type: ignore[arg-type]
    if section.has("bank"):
        bank = _read_bank(section, model, bank_limit_rad)
    if section.has("thrust"):
        held = _one_of(section.section("thrust"), HOLD_THRUST, world)
        thrust = ThrustHold(held[0], held[1]) if held else None  # type: ignore[arg-type]
    return HoldCommand(time_s, pitch, bank, thrust)


def _read_bank(section: Section, model: ChosenModel, bank_limit_rad: float) -> BankHold | None:
    """``bank: ANGLE`` (the bank held) or ``bank: {heading: ANGLE}`` (a heading, through the bank)."""
    if isinstance(section.data["bank"], dict):
        inner = section.section("bank")
        inner.check_keys(HOLD_BANK)
        heading = inner.quantity("heading", "angle", **HOLD_BANK["heading"].bounds)
        if model.name == "paper":
            advice = model.instead("point-mass", "remove the heading hold")
            inner.error("heading", f"the paper's model cannot hold a heading: it has no yaw ({advice})")
        return BankHold("heading", normalised_heading_rad(heading)) if math.isfinite(heading) else None
    bank = section.quantity("bank", "angle", **HOLD["bank"].bounds)
    if math.isfinite(bank) and abs(bank) > bank_limit_rad:
        section.error("bank", f"is beyond controls.limits.bank ({math.degrees(bank_limit_rad):g} deg)")
    return BankHold("bank", bank) if math.isfinite(bank) else None


def engage(use: AxisUse, hold: HoldCommand, where: str) -> None:
    """Record the axes ``hold`` takes (the first time each is held)."""
    for axis in AXES:
        if getattr(hold, axis) is not None and axis not in use.held:
            use.held[axis] = (hold.time_s, where)


def command_axes(command: Command) -> tuple[str, ...]:
    """The axes a script command moves (for the held-axis rule)."""
    if isinstance(command, SetPitchRate):
        return ("pitch",)
    if isinstance(command, SetRollRate):
        return ("bank",)
    if isinstance(command, KeyPress | KeyRelease):
        return ("thrust",) if command.key in "WS" else ("bank",)
    if isinstance(command, SetThrust | RampThrust | SetThrottle | RampThrottle):
        return ("thrust",)
    return ()


def read_throttle_command(item: Section, time_s: float) -> Command | None:
    """``throttle: 0..1`` or ``throttle: {to: 0..1, over: TIME}``."""
    if isinstance(item.data["throttle"], dict):
        ramp = item.section("throttle")
        ramp.check_keys(THROTTLE_RAMP)
        target = ramp.quantity("to", "dimensionless", **THROTTLE_RAMP["to"].bounds)
        return RampThrottle(time_s, target, ramp.quantity("over", "time", **THROTTLE_RAMP["over"].bounds))
    return SetThrottle(time_s, item.quantity("throttle", "dimensionless", **COMMAND["throttle"].bounds))


def describe_hold(hold: HoldCommand) -> str:
    """A hold command as one line for the log's events (SI, angles in degrees)."""
    parts = []
    if hold.pitch is not None:
        parts.append(f"pitch holds {_describe(hold.pitch.quantity, hold.pitch.target)}")
    if hold.bank is not None:
        parts.append(f"bank holds {_describe(hold.bank.quantity, hold.bank.target)}")
    if hold.thrust is not None:
        parts.append(f"thrust holds {_describe(hold.thrust.quantity, hold.thrust.target)}")
    return "; ".join(parts)


def _describe(quantity: str, value: float) -> str:
    units: dict[str, tuple[float, str]] = {
        "true_airspeed": (1.0, "m/s"),
        "calibrated_airspeed": (1.0, "m/s"),
        "altitude": (1.0, "m"),
        "vertical_speed": (1.0, "m/s"),
        "bank": (math.pi / 180.0, "deg"),
        "heading": (math.pi / 180.0, "deg"),
    }
    if quantity == "mach":
        return f"Mach {value:g}"
    factor, unit = units[quantity]
    return f"{quantity.replace('_', ' ')} {value / factor:g} {unit}"
