"""`flightsim schema` agrees with the loader (issue 12, item 4): the same verdict on every edge case.

Each case is a small scenario built from a valid base by changing one field (or two that go together), run
through the loader (:func:`load_scenario`, as ``flightsim check`` runs it) and through the printed schema
(``flightsim schema``, validated with the ``jsonschema`` package as draft-07). Both must give the verdict the
table says, except in the cases marked with a gap: what JSON Schema cannot say (:data:`GAPS`, which the
README's "Editor schema" section lists); there the schema must accept what the loader refuses (or, for unit
spellings it does not know, refuse what the loader runs), so a gap that closes shows here. The shipped
scenarios and presets, the whole-file example, and the hostile and bad scenarios of the other tests' tables
run through both too.
"""

from __future__ import annotations

import copy
import json
import math
import os
import re
import shutil
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import jsonschema
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from flightsim_cli.scenario import load_scenario
from flightsim_cli.scenario_fields import SECTIONS, FieldSpec
from flightsim_cli.scenario_schema import DRAFT, EXAMPLE, field_schema, quantity_pattern
from flightsim_cli.unit_spellings import FORMS, SPELLINGS
from flightsim_cli.units import UnitError, parse_degrees, parse_quantity
from flightsim_cli.yaml_source import InputFileError, load_document
from tests.conftest import SCENARIOS, describe, invoke
from tests.test_hostile_input import BAD_QUANTITIES, MISREADINGS, _quoted, _set_field
from tests.test_scenario import BAD_SCENARIOS

# Why the schema cannot give the loader's verdict; the README's "Editor schema" section says the same.
GAPS = {
    "string bound": "bounds other than the sign, on a string with a unit ('1.6 rad' for a latitude)",
    "non-finite": "numbers beyond JSON: .inf, .nan",
    "whole float": "a whole number written as a float (2.0) where an integer is asked",
    "between fields": "relations between numbers of two fields (dt and duration, times of commands, limits)",
    "between sections": "rules across sections (Mach needs isa, throttle an engine, a held axis is not scripted)",
    "files": "files: the aircraft presets a scenario names",
    "keys": "the keyboard's state (a key pressed twice, released unpressed, or that does nothing)",
    "flight": "what needs the flight: a trim that exists, the paper model's airspeed against the wind",
    "run limits": "the run's limits: steps, memory (flightsim check --max-memory...)",
    "unit spelling": "a unit pint knows that the schema does not list (the schema refuses it, the loader runs it)",
    "float range": "a quantity's number beyond a float in SI: 1e400 m, 1e-400 m^2 (0, where it must be positive)",
}

PAPER = """\
name: base
description: every section of the format
duration: 20 s
dt: 0.01 s
integrator: rk4
model: {name: paper, forward_axis: body}
world:
  atmosphere: constant
  density: 1.225 kg/m^3
  gravity: 9.81
  origin: {latitude_deg: 45, longitude_deg: 7, altitude: 100 m}
  wind:
    east: 2 m/s
    north: 0
    up: 0
    shear: {east: 0.01, north: 0, reference_height: 10 m}
    turbulence: {severity: light, seed: 3, step: 0.05 s}
aircraft:
  name: test
  mass: 1000 kg
  wing_area: 16 m^2
  lift_coefficient: 0.4
  drag_coefficient: 0.04
  frontal_area: 2 m^2
initial: {altitude: 1000 m, speed: 50 m/s, heading: 90 deg, pitch: 2 deg, bank: 0, thrust: 800 N}
controls:
  limits: {pitch: 30 deg, bank: 60 deg, max_thrust: 5000 N}
  keyboard: {thrust_rate: 100 N/s, roll_rate: 5 deg/s}
  script:
    - {at: 1 s, thrust: 900 N}
    - {at: 2 s, thrust: {to: 1000 N, over: 3 s}}
    - {at: 6 s, pitch_rate: 1 deg/s}
    - {at: 7 s, pitch_rate: 0}
    - {at: 8 s, press: W}
    - {at: 9 s, release: W}
    - {at: 10 s, roll_rate: 2 deg/s}
outputs: {log: true, plot: false, plot_format: png, log_rate: 10 Hz}
"""
POLAR = """\
duration: 20 s
model: point-mass
aircraft:
  mass: 1000 kg
  wing_area: 16 m^2
  lift_slope: 5.7
  zero_lift_angle: -2 deg
  max_lift_coefficient: 1.5
  min_lift_coefficient: -1
  zero_lift_drag_coefficient: 0.03
  induced_drag_factor: 0.05
initial: {altitude: 1000 m, speed: 50 m/s}
"""
HELD = """\
duration: 60 s
model: {name: point-mass, aerodynamics: polar}
world: {atmosphere: isa, origin: {altitude: 50 m}}
aircraft: c172p
initial: {altitude: 1000 m, speed: 50 m/s, trim: level}
controls:
  hold:
    pitch: {altitude: 1000 m}
    thrust: {true_airspeed: 50 m/s}
  script:
    - {at: 10 s, hold: {bank: {heading: 90 deg}}}
"""
ENGINE = """\
duration: 30 s
model: point-mass
aircraft: c172p
initial: {altitude: 1000 m, speed: 50 m/s, throttle: 0.6}
controls:
  script:
    - {at: 5 s, throttle: 0.8}
    - {at: 10 s, throttle: {to: 0.5, over: 5 s}}
"""
JSBSIM = """\
duration: 20 s
model: jsbsim
world: {atmosphere: isa}
aircraft: {jsbsim: c172p}
initial: {altitude: 3000 ft, speed: 95 kt, heading: 0 deg}
"""
BASES = {"paper": PAPER, "polar": POLAR, "held": HELD, "engine": ENGINE, "jsbsim": JSBSIM}
DELETE = object()  # a change that removes the field
NO_COMPONENTS = {"world.wind.east": DELETE, "world.wind.north": DELETE}  # the base's wind, as components
ISA = {"world.atmosphere": "isa", "world.density": DELETE}


@dataclass(frozen=True)
class Case:
    """A base scenario with ``changes`` (dotted path, ``[i]`` for a list entry -> value; DELETE removes)."""

    name: str
    base: str
    changes: dict[str, Any]
    valid: bool  # the loader's verdict
    gap: str = ""  # a key of GAPS: the schema's verdict is the opposite
    extra: dict[str, Any] = field(default_factory=dict)


def case(name: str, base: str, path: str, value: Any, valid: bool, gap: str = "") -> Case:
    return Case(name, base, {path: value}, valid, gap)


S = "controls.script"
CASES = [
    # the bases themselves
    *(case(f"base {name}", name, "duration", "20 s", True) for name in BASES),
    # top level
    case("negative duration", "paper", "duration", "-5 s", False),
    case("negative duration as a number", "paper", "duration", -5, False),
    case("duration null", "paper", "duration", None, False),
    case("duration missing", "paper", "duration", DELETE, False),
    case("duration in minutes", "paper", "duration", "0.5 min", True),
    case("duration of a mass", "paper", "duration", "10 kg", False),
    case("duration infinite", "paper", "duration", math.inf, False, "non-finite"),
    case("dt 0", "paper", "dt", 0, False),
    case("dt '0 s'", "paper", "dt", "0 s", False),
    case("dt '0.0e5 s'", "paper", "dt", "0.0e5 s", False),
    case("dt in ms", "paper", "dt", "10 ms", True),
    case("dt above the duration", "paper", "dt", "30 s", False, "between fields"),
    case("description null", "paper", "description", None, True),
    case("description a number", "paper", "description", 5, False),
    case("name null", "paper", "name", None, True),
    case("name with a slash", "paper", "name", "a/b", False),
    case("name hidden", "paper", "name", ".base", False),
    case("name a Windows device", "paper", "name", "con.txt", False),
    case("name with spaces inside", "paper", "name", "a b", True),
    case("name ending in a space", "paper", "name", "ab ", False),
    case("name of an interrupted run's outputs", "paper", "name", "long.Partial", False),
    case("name with .partial inside", "paper", "name", "a.partial.b", True),
    case("unknown integrator", "paper", "integrator", "rk5", False),
    case("integrator null", "paper", "integrator", None, True),
    case("unknown top-level key", "paper", "durration", 5, False),
    case("log as the string 'yes'", "paper", "outputs.log", "yes", False),
    # model
    case("unknown model", "paper", "model", "papr", False),
    case("model null", "paper", "model", None, True),
    case("model name null", "paper", "model.name", None, True),
    case(
        "paper option on the point-mass model", "polar", "model", {"name": "point-mass", "forward_axis": "body"}, False
    ),
    case("point-mass option on the paper model", "paper", "model.aerodynamics", "fixed", False),
    case("unknown forward axis", "paper", "model.forward_axis", "nose", False),
    case("fixed aerodynamics with C_L", "paper", "model", {"name": "point-mass", "aerodynamics": "fixed"}, True),
    case("point-mass without a polar", "paper", "model", "point-mass", False),
    case("paper model without C_L", "polar", "model", "paper", False),
    case("fixed aerodynamics without C_L", "polar", "model", {"name": "point-mass", "aerodynamics": "fixed"}, False),
    # world
    case("unknown atmosphere", "paper", "world.atmosphere", "standard", False),
    Case("isa with a density", "paper", {"world.atmosphere": "isa"}, False),
    Case("isa without a density", "paper", {"world.atmosphere": "isa", "world.density": DELETE}, True),
    case("zero density", "paper", "world.density", 0, False),
    case("negative density string", "paper", "world.density", "-1 kg/m^3", False),
    case("density per area", "paper", "world.density", "1.2 kg/m^2", False),
    case("density in slug/ft^3", "paper", "world.density", "0.0023769 slug/ft³", True),
    case("gravity wgs84", "paper", "world.gravity", "wgs84", True),
    case("gravity misspelt", "paper", "world.gravity", "WGS-84", False),
    case("negative gravity", "paper", "world.gravity", -9.81, False),
    case("gravity in ft/s^2", "paper", "world.gravity", "32.174 ft/s^2", True),
    case("gravity as a speed", "paper", "world.gravity", "9.8 m/s", False),
    case("gravity null", "paper", "world.gravity", None, True),
    case("latitude 95", "paper", "world.origin.latitude_deg", 95, False),
    case("latitude -90", "paper", "world.origin.latitude_deg", -90, True),
    case("latitude with a unit", "paper", "world.origin.latitude_deg", "64 deg", True),
    case("latitude in metres", "paper", "world.origin.latitude_deg", "64 m", False),
    case("latitude beyond 90 in radians", "paper", "world.origin.latitude_deg", "1.6 rad", False, "string bound"),
    case("longitude -181", "paper", "world.origin.longitude_deg", -181, False),
    case("latitude null", "paper", "world.origin.latitude_deg", None, True),
    case("origin in the wrong unit", "paper", "world.origin.altitude", "100 s", False),
    case("wind in knots", "paper", "world.wind.east", "10 kt", True),
    case("wind of a mass", "paper", "world.wind.east", "10 kg", False),
    case("wind from without its speed", "paper", "world.wind.from", "270 deg", False),
    Case(
        "wind from and speed",
        "paper",
        {"world.wind.from": "270 deg", "world.wind.speed": "10 kt"} | NO_COMPONENTS,
        True,
    ),
    Case("wind from, speed and east", "paper", {"world.wind.from": "270 deg", "world.wind.speed": "10 kt"}, False),
    Case(
        "wind speed negative",
        "paper",
        {"world.wind.from": "90 deg", "world.wind.speed": "-3 kt"} | NO_COMPONENTS,
        False,
    ),
    Case("wind from far round", "paper", {"world.wind.from": "-90 deg", "world.wind.speed": 5} | NO_COMPONENTS, True),
    Case(
        "wind from in degrees without a unit",
        "paper",
        {"world.wind.from": 270, "world.wind.speed": 5} | NO_COMPONENTS,
        False,
    ),
    # aviation conventions: flight levels, NM and fpm, initial CAS and Mach
    case("altitude as a flight level", "paper", "initial.altitude", "FL050", True),
    case("altitude as a flight level of four digits", "paper", "initial.altitude", "FL1000", False),
    case("altitude as a flight level with a space", "paper", "initial.altitude", "FL 100", False),
    case("a flight level in lower case", "paper", "initial.altitude", "fl100", False),
    case("altitude in nautical miles", "paper", "initial.altitude", "0.5 NM", True),
    case("altitude in nm, ambiguous", "paper", "initial.altitude", "5e2 nm", False),
    case("vertical speed in fpm", "paper", "initial.vertical_speed", "500 fpm", True),
    # an exponent of three digits: the schema allowed two (fuzzing)
    case("vertical speed of -1e300 m/s", "paper", "initial.vertical_speed", "-1e300 m/s", True),
    case("vertical speed of 1e400 m/s", "paper", "initial.vertical_speed", "1e400 m/s", False, "float range"),
    case("a hold at a flight level", "held", "controls.hold.pitch.altitude", "FL045", True),
    Case("initial Mach", "paper", ISA | {"initial.speed": DELETE, "initial.mach": 0.15}, True),
    Case(
        "initial calibrated airspeed",
        "paper",
        ISA | {"initial.speed": DELETE, "initial.calibrated_airspeed": "95 kt"},
        True,
    ),
    Case("initial Mach and speed", "paper", ISA | {"initial.mach": 0.15}, False),
    Case("initial Mach of 0", "paper", ISA | {"initial.speed": DELETE, "initial.mach": 0}, False),
    Case("no initial speed", "paper", {"initial.speed": DELETE}, False),
    Case(
        "initial Mach in a constant atmosphere",
        "paper",
        {"initial.speed": DELETE, "initial.mach": 0.15},
        False,
        "between sections",
    ),
    case("heading far round", "paper", "initial.heading", "-90 deg", True),
    case("heading beyond a turn with a unit", "paper", "initial.heading", "450 deg", True),
    case("heading just within a turn without a unit", "paper", "initial.heading", -6.28, True),
    case("heading just beyond a turn without a unit", "paper", "initial.heading", 6.2832, False),
    case("heading in degrees without a unit", "paper", "initial.heading", 90, False),
    case("heading in degrees as text without a unit", "paper", "initial.heading", "90", False, "string bound"),
    case("held heading in degrees without a unit", "held", f"{S}[0].hold.bank.heading", 90, False),
    Case("a warm day", "paper", ISA | {"world.temperature_deviation": "15 K"}, True),
    Case("a cold day in delta_degF", "paper", ISA | {"world.temperature_deviation": "-18 delta_degF"}, True),
    Case("a deviation in degC", "paper", ISA | {"world.temperature_deviation": "15 degC"}, False),
    Case("a deviation beyond 80 K", "paper", ISA | {"world.temperature_deviation": 90}, False),
    case("a deviation in a constant atmosphere", "paper", "world.temperature_deviation", "15 K", False),
    case("shear per 1000 ft", "paper", "world.wind.shear.east", "2 kt / (1000 ft)", True),
    case("shear as a speed", "paper", "world.wind.shear.east", "5 m/s", False),
    case("shear height as a time", "paper", "world.wind.shear.reference_height", "10 s", False),
    case("unknown severity", "paper", "world.wind.turbulence.severity", "extreme", False),
    case("negative seed", "paper", "world.wind.turbulence.seed", -1, False),
    case("fractional seed", "paper", "world.wind.turbulence.seed", 1.5, False),
    case("seed 2.0", "paper", "world.wind.turbulence.seed", 2.0, False, "whole float"),
    case("zero step", "paper", "world.wind.turbulence.step", "0 s", False),
    case("turbulence without an intensity", "paper", "world.wind.turbulence.severity", None, False),
    Case(
        "turbulence by its sigmas",
        "paper",
        {"world.wind.turbulence": {"sigma_u": 1, "sigma_v": "1 m/s", "sigma_w": "2 kt", "seed": 1}},
        True,
    ),
    case("negative gust intensity", "paper", "world.wind.turbulence.sigma_u", -1, False),
    case("zero scale length", "paper", "world.wind.turbulence.scale_u", 0, False),
    case("turbulence not a mapping", "paper", "world.wind.turbulence", "light", False),
    case("world null", "polar", "world", None, True),
    # aircraft
    case("mass 0", "paper", "aircraft.mass", 0, False),
    case("mass in pounds", "paper", "aircraft.mass", "2400 lb", True),
    case("mass in pounds-force", "paper", "aircraft.mass", "2400 lbf", False),
    case("mass null", "paper", "aircraft.mass", None, False),
    case("JSBSim's aircraft at a mass", "jsbsim", "aircraft.mass", "2300 lb", True),  # without: JSBSim's own
    case("model jsbsim of no JSBSim aircraft", "jsbsim", "aircraft", {"mass": "1000 kg", "wing_area": "16 m^2"}, False),
    case("the paper model of JSBSim's aircraft alone", "jsbsim", "model", "paper", False),  # no mass, no C_L
    case("wing area in metres", "paper", "aircraft.wing_area", "16 m", False),
    case("wing area in ft^2", "paper", "aircraft.wing_area", "174 ft^2", True),
    case("wing area in ft²", "paper", "aircraft.wing_area", "174 ft²", True),
    case("wing area in ft**2", "paper", "aircraft.wing_area", "174 ft**2", True),
    case("wing area of 1e-320 m^2", "paper", "aircraft.wing_area", "1e-320 m^2", True),
    case("wing area of 1e-400 m^2", "paper", "aircraft.wing_area", "1e-400 m^2", False, "float range"),
    case("paper model without C_D", "paper", "aircraft.drag_coefficient", DELETE, False),
    case("negative drag coefficient", "paper", "aircraft.drag_coefficient", -0.1, False),
    case("drag coefficient in degrees", "paper", "aircraft.drag_coefficient", "0.04 deg", False),
    case("drag coefficient in percent", "paper", "aircraft.drag_coefficient", "4 %", True),
    case("unknown aircraft key", "paper", "aircraft.wingspan", "11 m", False),
    case("a preset by name", "paper", "aircraft", "c172p", True),
    case("a preset that does not exist", "paper", "aircraft", "cessna", False, "files"),
    case("an empty preset name", "paper", "aircraft", "", False),
    case("a preset named by a path", "paper", "aircraft", "../aircraft/c172p", False),  # a plain name (fuzzing)
    case("a preset's name with a backslash", "paper", "aircraft", {"preset": "..\\c172p"}, False),
    case("a hidden preset", "paper", "aircraft", {"preset": ".c172p"}, False),
    case("a preset with an override", "paper", "aircraft", {"preset": "c172p", "mass": "2000 lb"}, True),
    case("lift slope in hertz", "polar", "aircraft.lift_slope", "5 Hz", False),
    case("lift slope per degree", "polar", "aircraft.lift_slope", "0.1 /deg", True),
    case("negative lift slope", "polar", "aircraft.lift_slope", "-5 /rad", False),
    case("zero-lift angle 2 rad", "polar", "aircraft.zero_lift_angle", 2, False),
    case("zero-lift angle 100 deg", "polar", "aircraft.zero_lift_angle", "100 deg", False, "string bound"),
    case("max C_L 0", "polar", "aircraft.max_lift_coefficient", 0, False),
    case("min C_L above max C_L", "polar", "aircraft.min_lift_coefficient", 2, False, "between fields"),
    case("negative induced drag", "polar", "aircraft.induced_drag_factor", -1, False),
    case("polar without C_D0", "polar", "aircraft.zero_lift_drag_coefficient", DELETE, False),
    case("engine of one throttle", "polar", "aircraft.engine", {"throttle": [0.5]}, False),
    # initial
    case("altitude 0", "paper", "initial.altitude", 0, False),
    case("altitude in feet", "paper", "initial.altitude", "3000 ft", True),
    case("speed of a mass", "paper", "initial.speed", "50 kg", False),
    case("speed in knots", "paper", "initial.speed", "95 kt", True),
    case("speed in ft/min", "paper", "initial.speed", "6000 ft/min", True),
    case("paper model at rest", "paper", "initial.speed", 0, False, "flight"),
    case("pitch 2 rad", "paper", "initial.pitch", 2, False),
    case("pitch 100 deg", "paper", "initial.pitch", "100 deg", False, "string bound"),
    case("pitch beyond the limit", "paper", "initial.pitch", "40 deg", False, "between fields"),
    case("bank -4 rad", "paper", "initial.bank", -4, False),
    case("negative thrust", "paper", "initial.thrust", -1, False),
    case("heading null", "paper", "initial.heading", None, True),
    case("throttle 1.5", "engine", "initial.throttle", 1.5, False),
    case("throttle in percent", "engine", "initial.throttle", "60 %", True),
    case("thrust and throttle", "engine", "initial.thrust", "500 N", False),
    Case(
        "throttle without an engine",
        "paper",
        {"initial.throttle": 0.5, "initial.thrust": DELETE},
        False,
        "between sections",
    ),
    case("unknown trim", "held", "initial.trim", "cruise", False),
    case("trim null", "polar", "initial.trim", None, True),
    case("trim and a pitch", "held", "initial.pitch", "2 deg", False),
    case("trim climb", "held", "initial.trim", {"flight_path": "2 deg"}, True),
    case("trim climb too steep", "held", "initial.trim", {"flight_path": 1}, False),
    case("trim at a throttle and a gamma", "held", "initial.trim", {"throttle": 0.8, "flight_path": 0}, False),
    case("trim bank 4 rad", "held", "initial.trim", {"bank": 4}, False),
    case("trim that does not exist", "held", "initial.speed", "10 m/s", False, "flight"),
    # controls
    case("limit pitch 0", "paper", "controls.limits.pitch", 0, False),
    case("limit pitch 2 rad", "paper", "controls.limits.pitch", 2, False),
    case("limit bank 200 deg", "paper", "controls.limits.bank", "200 deg", False, "string bound"),
    case("negative thrust limit", "paper", "controls.limits.max_thrust", "-1 N", False),
    case("thrust limit null", "paper", "controls.limits.max_thrust", None, True),
    case("negative thrust rate", "paper", "controls.keyboard.thrust_rate", -1, False),
    case("roll rate in hertz", "paper", "controls.keyboard.roll_rate", "2 Hz", False),
    case("unknown controls key", "paper", "controls.scrpt", [], False),
    case("script null", "paper", "controls.script", None, True),
    # script commands
    case("command with two actions", "paper", f"{S}[0].pitch_rate", 0, False),
    case("command without an action", "paper", f"{S}[0].thrust", DELETE, False),
    case("command with a null action", "paper", f"{S}[0].thrust", None, False),
    case("command without a time", "paper", f"{S}[0].at", DELETE, False),
    case("command at a negative time", "paper", f"{S}[0].at", "-1 s", False),
    case("command after the end", "paper", f"{S}[6].at", "30 s", False, "between fields"),
    case("commands out of time order", "paper", f"{S}[0].at", "3 s", False, "between fields"),
    case("command not a mapping", "paper", f"{S}[0]", "thrust", False),
    case("negative thrust command", "paper", f"{S}[0].thrust", -1, False),
    case("ramp without duration", "paper", f"{S}[1].thrust.over", DELETE, False),
    case("ramp of zero duration", "paper", f"{S}[1].thrust.over", 0, False),
    case("ramp with an unknown key", "paper", f"{S}[1].thrust.rate", 5, False),
    case("unknown key pressed", "paper", f"{S}[4].press", "X", False),
    case("key released unpressed", "paper", f"{S}[4]", {"at": 8, "release": "S"}, False, "keys"),
    case("pitch rate as an angle", "paper", f"{S}[2].pitch_rate", "1 deg", False),
    case("roll rate in rpm-like units", "paper", f"{S}[6].roll_rate", "2 deg/min", True),
    case("throttle command 1.5", "engine", f"{S}[0].throttle", 1.5, False),
    case("throttle command in percent", "engine", f"{S}[0].throttle", "80 %", True),
    case("throttle ramp beyond 1", "engine", f"{S}[1].throttle.to", 2, False),
    case("throttle ramp without over", "engine", f"{S}[1].throttle.over", DELETE, False),
    # holds
    case("hold with nothing", "held", "controls.hold", {}, False),
    case("hold pitch with two targets", "held", "controls.hold.pitch.vertical_speed", 0, False),
    case("hold pitch with none", "held", "controls.hold.pitch", {}, False),
    case("hold pitch with a null target", "held", "controls.hold.pitch", {"altitude": None}, False),
    case("hold a Mach number", "held", "controls.hold.thrust", {"mach": 0.1}, True),
    case("hold Mach 1.2", "held", "controls.hold.thrust", {"mach": 1.2}, False),
    case("hold a calibrated airspeed", "held", "controls.hold.thrust", {"calibrated_airspeed": "95 kt"}, True),
    case("hold a vertical speed", "held", "controls.hold.pitch", {"vertical_speed": "500 ft/min"}, True),
    case("hold a zero airspeed", "held", "controls.hold.thrust", {"true_airspeed": 0}, False),
    case("hold an altitude by thrust", "held", "controls.hold.thrust", {"altitude": "1000 m"}, False),
    case("hold a bank from the start", "held", "controls.hold.bank", "10 deg", True),
    case("hold a bank of 4 rad", "held", f"{S}[0].hold.bank", 4, False),
    case("hold a heading in metres", "held", f"{S}[0].hold.bank.heading", "90 m", False),
    case("hold an unknown axis", "held", f"{S}[0].hold.yaw", 1, False),
    case("a held axis scripted", "held", S, [{"at": 20, "pitch_rate": 0}], False, "between sections"),
    Case(
        "Mach without the standard atmosphere",
        "held",
        {"world.atmosphere": "constant", "controls.hold.thrust": {"mach": 0.1}},
        False,
        "between sections",
    ),
    case("heading hold on the paper model", "held", "model", "paper", False, "between sections"),
    # outputs
    case("log rate 0", "paper", "outputs.log_rate", 0, False),
    case("log rate in hertz", "paper", "outputs.log_rate", "20 Hz", True),
    case("log rate per minute", "paper", "outputs.log_rate", "600 /min", True),
    case("log rate as an angular rate", "paper", "outputs.log_rate", "20 rad/s", False),
    case("log rate above 1/dt", "paper", "outputs.log_rate", "500 Hz", False, "between fields"),
    case("unknown plot format", "paper", "outputs.plot_format", "jpg", False),
    case("log not a boolean", "paper", "outputs.log", 1, False),
    case("outputs null", "paper", "outputs", None, True),
    # unit spellings
    case("a unit the schema does not list", "paper", "initial.altitude", "5 furlong", True, "unit spelling"),
    case("a unit nobody knows", "paper", "initial.altitude", "5 furlongz", False),
    case("a run too long", "paper", "duration", "1000 h", False, "run limits"),
]


def _set(data: dict[str, Any], path: str, value: Any) -> None:
    """Set (or with DELETE remove) the field at the dotted ``path`` of ``data``, creating mappings on the way."""
    parts = [int(p) if p.isdigit() else p for p in re.findall(r"[^.\[\]]+", path)]
    target: Any = data
    for part in parts[:-1]:
        if isinstance(part, str) and not isinstance(target.get(part), dict | list):
            target[part] = {}
        target = target[part]
    if value is DELETE:
        del target[parts[-1]]
    else:
        target[parts[-1]] = value


def _scenario_text(item: Case) -> str:
    data = yaml.safe_load(BASES[item.base])
    for path, value in item.changes.items():
        _set(data, path, value if value is DELETE else copy.deepcopy(value))
    return yaml.safe_dump(data, sort_keys=False, allow_unicode=True)


@pytest.fixture(scope="module")
def validator() -> jsonschema.Draft7Validator:
    """The schema ``flightsim schema`` prints, as the editor reads it (draft-07)."""
    result = invoke("schema")
    assert result.exit_code == 0, describe(result)
    schema = json.loads(result.stdout)
    assert schema["$schema"] == DRAFT == "http://json-schema.org/draft-07/schema#"
    jsonschema.Draft7Validator.check_schema(schema)
    return jsonschema.Draft7Validator(schema)


def verdicts(path: Path, validator: jsonschema.Draft7Validator) -> tuple[bool, bool, str]:
    """The loader's and the schema's verdict on the file (a file that is not YAML is refused by both)."""
    try:
        load_scenario(path)
        loader, message = True, ""
    except InputFileError as error:
        loader, message = False, str(error)
    try:
        data = load_document(path).data
    except InputFileError:
        return loader, False, message
    errors = [f"{'.'.join(map(str, e.absolute_path))}: {e.message[:160]}" for e in validator.iter_errors(data)]
    return loader, not errors, message + "\nschema: " + "; ".join(errors)


def test_the_table_covers_every_section_and_command() -> None:
    assert len(CASES) >= 40
    assert len({item.name for item in CASES}) == len(CASES)
    touched = {
        re.sub(r"\[\d+\]", "[]", path).replace("controls.script[].hold", "controls.hold")
        for item in CASES
        for path in item.changes
    }
    for section in SECTIONS:
        if section:
            assert any(path == section or path.startswith(f"{section}.") for path in touched), section
    for action in ("thrust", "throttle", "hold", "pitch_rate", "roll_rate", "press", "release"):
        assert any(action in BASES[item.base] or action in str(item.changes) for item in CASES), action
    assert {item.gap for item in CASES} - {""} <= set(GAPS)


@pytest.mark.parametrize("item", CASES, ids=[item.name for item in CASES])
def test_the_schema_gives_the_loaders_verdict(
    item: Case, tmp_path: Path, validator: jsonschema.Draft7Validator
) -> None:
    path = tmp_path / "scenario.yaml"
    path.write_text(_scenario_text(item), encoding="utf-8")
    loader, schema, messages = verdicts(path, validator)
    assert loader is item.valid, messages
    assert schema is (item.valid if not item.gap else not item.valid), messages


@pytest.mark.parametrize("path", sorted(SCENARIOS.glob("*.yaml")), ids=lambda path: path.name)
def test_every_shipped_scenario_is_valid_for_both(path: Path, validator: jsonschema.Draft7Validator) -> None:
    assert verdicts(path, validator)[:2] == (True, True)


@pytest.mark.parametrize("preset", sorted((SCENARIOS / "aircraft").glob("*.yaml")), ids=lambda path: path.stem)
def test_every_shipped_preset_written_out_in_a_scenario_is_valid_for_both(
    preset: Path, tmp_path: Path, validator: jsonschema.Draft7Validator
) -> None:
    """A preset's fields (its thrust table too) written into the scenario's aircraft mapping."""
    data = yaml.safe_load(POLAR) | {"aircraft": yaml.safe_load(preset.read_text(encoding="utf-8"))}
    path = tmp_path / "scenario.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    assert verdicts(path, validator)[:2] == (True, True)


def test_the_whole_file_example_flies_and_is_valid(tmp_path: Path, validator: jsonschema.Draft7Validator) -> None:
    assert validator.schema["examples"] == [EXAMPLE]
    path = tmp_path / "example.yaml"
    path.write_text(yaml.safe_dump(EXAMPLE), encoding="utf-8")
    assert verdicts(path, validator)[:2] == (True, True)


def _field_specs() -> list[tuple[str, FieldSpec]]:
    return [
        (f"{section}.{key}".lstrip("."), spec) for section, specs in SECTIONS.items() for key, spec in specs.items()
    ]


@pytest.mark.parametrize(("path", "spec"), _field_specs(), ids=[path for path, _ in _field_specs()])
def test_every_example_and_default_is_valid_for_its_field(path: str, spec: FieldSpec) -> None:
    """Each field's schema: its examples match it, and the loader reads them within the field's bounds."""
    schema = field_schema(spec, path)
    check = jsonschema.Draft7Validator(schema)
    for example in schema.get("examples", []):
        assert check.is_valid(example), (path, example)
        value = parse_degrees(example) if spec.kind == "degrees" else parse_quantity(example, spec.kind)
        low = spec.exclusive_minimum if spec.exclusive_minimum is not None else spec.minimum
        assert low is None or value >= low, (path, example)
        assert spec.maximum is None or value <= spec.maximum, (path, example)
    if "default" in schema:
        assert check.is_valid(schema["default"]), path
    if not spec.required:
        assert check.is_valid(None), path  # null is "not given"


@pytest.mark.parametrize("kind", sorted(FORMS))
def test_every_listed_unit_spelling_is_read_by_the_loader_as_its_kind(kind: str) -> None:
    """Each form of the kind with each spelling of each of its groups (the others at their first)."""
    for form in FORMS[kind]:
        groups = re.findall(r"\{(\w+)\}", form)
        for group in groups:
            if group == "count":
                continue
            for spelling in SPELLINGS[group]:
                text = form
                for other in groups:
                    name = "1000" if other == "count" else spelling if other == group else SPELLINGS[other][0]
                    text = text.replace(f"{{{other}}}", name, 1)
                text = "2 " + text
                assert re.fullmatch(quantity_pattern(FieldSpec("", kind, ""), kind), text), text
                assert parse_quantity(text, kind) > 0.0, text  # raises UnitError if the loader refuses it


POSITIVE = FieldSpec("", "time", "", exclusive_minimum=0.0)
ANY_SIGN = FieldSpec("", "time", "")


@settings(max_examples=300, deadline=None, derandomize=True, database=None)
@given(data=st.data())
def test_a_string_the_schema_accepts_the_loader_reads(data: st.DataObject) -> None:
    """Soundness of every generated pattern: a matching string is a quantity of its kind, positive if asked.

    Except where its exponent has three digits or more and its number so may be beyond a float ("float range").
    """
    kind = data.draw(st.sampled_from(sorted(FORMS)))
    spec = data.draw(st.sampled_from([POSITIVE, ANY_SIGN]))
    text = data.draw(st.from_regex(quantity_pattern(spec, kind), fullmatch=True).filter(lambda t: len(t) <= 64))
    large = re.search(r"[eE][+-]?0*[1-9][0-9]{2}", text) is not None
    try:
        value = parse_quantity(text, kind)  # type: ignore[arg-type]
    except UnitError as error:
        if not large:
            raise AssertionError(f"{kind}: {text!r}: {error}") from None
        return
    assert math.isfinite(value)
    assert spec is ANY_SIGN or value > 0.0 or large, (kind, text, value)


# The other tests' tables of bad input: every one is refused by the loader; the schema refuses it too, except
# where a gap says it cannot (the case's name -> the gap).
OTHER_GAPS = {
    "dt above duration": "between fields",
    "non-finite number": "non-finite",
    "infinite number": "non-finite",
    "a number beyond the largest float": "float range",
    "controls out of time order": "between fields",
    "control after the end": "between fields",
    "key without keyboard rate": "keys",
    "release of a key not held": "keys",
    "initial bank beyond limit": "between fields",
    "initial pitch beyond limit": "between fields",
    "initial thrust above limit": "between fields",
    "log rate above 1/dt": "between fields",
    "min C_L above max C_L": "between fields",
    "ground below the standard atmosphere": "between sections",
    "start above the standard atmosphere": "between sections",
    "turbulence series too fine": "run limits",
    "turbulence with no airspeed": "between sections",
    "a latitude beyond 90 deg": "string bound",
    "a pitch beyond 90 deg, in deg": "string bound",
    "a longitude beyond 180 deg": "string bound",
    "a paper-model start at rest": "flight",
    "a paper-model start backwards": "flight",
    "a paper-model start at -0": "flight",
    "a paper-model start backwards in knots": "flight",
    "a paper-model start in a tailwind faster than it": "flight",
}
OTHER_TABLES = [
    *((name, text) for name, text, _ in BAD_SCENARIOS),
    *((name, _set_field(path, _quoted(value))) for name, path, value, _ in BAD_QUANTITIES),
    *((name, _set_field(path, value)) for name, path, value, _ in MISREADINGS),
]


@pytest.mark.parametrize(("name", "text"), OTHER_TABLES, ids=[name for name, _ in OTHER_TABLES])
def test_the_other_tests_bad_scenarios_are_refused_by_both(
    name: str, text: str, tmp_path: Path, validator: jsonschema.Draft7Validator
) -> None:
    path = tmp_path / "scenario.yaml"
    path.write_text(text, encoding="utf-8")
    loader, schema, messages = verdicts(path, validator)
    assert loader is False, messages
    assert schema is bool(OTHER_GAPS.get(name)), messages
    assert OTHER_GAPS.get(name, "") in {"", *GAPS}


PATTERN_SAMPLES = [
    *("5 s", "-5 s", "0 s", "2 min", "95 kt", "174 ft²", "174 ft^2", "174 ft**2", "2 kt / (1000 ft)", "0.1 /deg"),
    *("5 s⁻¹", "10 µs", "-21.94 °", "50 kg", "1e99 m", "1e999 m", "4 %", " 5 s ", "5\ts", "+.5e-3 h", "6000 ft/min"),
    *("-1e300 m/s", "1e-320 m^2", "1E+0400 m"),
    *("climb", ".x", "-x", "con", "CON.txt", "com1 .yaml", "a b", "a/b", "a:b", "Überflug", "x\u2028y", "x\x7f"),
]
JS_PATTERNS = """
const [schema, samples] = JSON.parse(require('fs').readFileSync(0, 'utf8'));
const patterns = new Set();
(function walk(node) {
  if (node && typeof node === 'object') {
    if (typeof node.pattern === 'string') patterns.add(node.pattern);
    Object.values(node).forEach(walk);
  }
})(schema);
const out = {};
for (const pattern of patterns) out[pattern] = samples.map((s) => new RegExp(pattern, 'u').test(s));
console.log(JSON.stringify(out));
"""


def test_the_patterns_match_in_javascript_as_in_python(validator: jsonschema.Draft7Validator) -> None:
    """The editor matches the patterns with JavaScript's RegExp (with the u flag): the same verdicts as Python's."""
    if shutil.which("node") is None:
        pytest.skip("node is not installed: JavaScript's RegExp cannot be compared")
    stdin = json.dumps([validator.schema, PATTERN_SAMPLES])
    done = subprocess.run(["node", "-e", JS_PATTERNS], input=stdin, capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    javascript = json.loads(done.stdout)
    assert len(javascript) > 20  # one per kind and sign, the name's
    for pattern, verdicts_js in javascript.items():
        assert [re.search(pattern, text) is not None for text in PATTERN_SAMPLES] == verdicts_js, pattern


def test_the_printed_schema_is_the_same_bytes_whatever_the_hash_seed() -> None:
    """Nothing in it follows the order of a set (Python orders a set of strings by a per-process hash seed)."""
    printed = [
        subprocess.run(
            [sys.executable, "-m", "flightsim_cli", "schema"],
            capture_output=True,
            check=True,
            env={**os.environ, "PYTHONHASHSEED": seed},
        ).stdout
        for seed in ("1", "2")
    ]
    assert printed[0] == printed[1]
    assert json.loads(printed[0])["$schema"] == DRAFT
