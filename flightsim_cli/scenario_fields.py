"""The scenario file format, declared once: every field, its unit, its default and what it means.

The loader (:mod:`flightsim_cli.scenario`) reads fields through these declarations, ``flightsim schema``
turns them into a JSON Schema, and the README's scenario reference is checked against them by a test.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace
from typing import Any

from flightsim_cli.core.conversions import STANDARD_GRAVITY_MPS2
from flightsim_cli.core.integrators import INTEGRATORS
from flightsim_cli.core.paper_model import FORWARD_AXES
from flightsim_cli.core.point_mass_model import AERODYNAMICS
from flightsim_cli.units import SI_UNITS, Kind

ONE_TURN_RAD = 2.0 * math.pi  # rad: the largest heading or wind direction written without a unit, either way
VALUE_KINDS = ("string", "choice", "integer", "boolean", "mapping", "list", "degrees", "quantities", "table")


@dataclass(frozen=True)
class FieldSpec:
    """One field: ``kind`` is a unit kind (see :mod:`flightsim_cli.units`) or one of :data:`VALUE_KINDS`."""

    key: str
    kind: Kind | str
    description: str
    default: Any = None  # None: required or optional without default (see ``required``)
    required: bool = False
    choices: tuple[str, ...] = ()  # a choice's values; for a quantity, the names it may be given instead
    required_for: str = ""  # required only in some setting (e.g. "point-mass"), named in the reference
    item_kind: Kind | None = None  # the unit kind of each number of a "quantities" list or a "table"
    # Bounds of the value, in SI (a _deg key: in degrees; an integer: the integer): the loader refuses a value
    # beyond them and ``flightsim schema`` writes them into the JSON Schema. None: no such bound.
    minimum: float | None = None
    maximum: float | None = None
    exclusive_minimum: float | None = None
    # An angle written without a unit (radians) must lie within +-this, whatever its value with a unit: a
    # heading is normalised, so no other bound catches degrees written bare (heading: 90). None: no such bound.
    unitless_limit: float | None = None
    example: str = ""  # a value shown in the schema's examples (default: the example of the kind, SI_UNITS)

    @property
    def is_quantity(self) -> bool:
        """Whether the field is a physical quantity (a number in SI or a string with a unit)."""
        return self.kind in SI_UNITS

    @functools.cached_property
    def bounds(self) -> dict[str, float]:
        """The bounds that are set, as keyword arguments of :meth:`~flightsim_cli.yaml_source.Section.quantity`.

        Cached (a sweep reads every field of every run); the caller must not change the mapping.
        """
        named = {
            "minimum": self.minimum,
            "maximum": self.maximum,
            "exclusive_minimum": self.exclusive_minimum,
            "unitless_limit": self.unitless_limit,
        }
        return {name: value for name, value in named.items() if value is not None}


def _specs(*fields: FieldSpec) -> dict[str, FieldSpec]:
    return {spec.key: spec for spec in fields}


INTEGRATOR_NAMES = tuple(INTEGRATORS)
MODEL_NAMES = ("paper", "point-mass", "jsbsim")
ATMOSPHERES = ("constant", "isa")
GRAVITY_MODELS = ("wgs84",)  # world.gravity: a constant acceleration, or one of these models
SEVERITIES = ("light", "moderate", "severe")
PLOT_FORMATS = ("png", "svg", "pdf")
KEYS = ("W", "S", "A", "D")

PAPER_AERO = "paper; point-mass with aerodynamics: fixed"
POLAR = "point-mass"
OUR_MODELS = "paper, point-mass; model jsbsim takes JSBSim's own"

TOP = _specs(
    FieldSpec(
        "name",
        "string",
        "name of the run; names its output files, so a plain file name (see Bad input; default: the file name "
        "without .yaml)",
    ),
    FieldSpec("description", "string", "free text, shown in the summary and the log", ""),
    FieldSpec("duration", "time", "simulated time to run", required=True, exclusive_minimum=0.0, example="2 min"),
    FieldSpec("dt", "time", "integration step", 0.01, exclusive_minimum=0.0, example="0.01 s"),
    FieldSpec("integrator", "choice", "fixed-step integrator", "rk4", choices=INTEGRATOR_NAMES),
    FieldSpec("model", "mapping", "the flight model and its options (or just its name)", "paper"),
    FieldSpec("world", "mapping", "gravity, the atmosphere, the wind and the map origin"),
    FieldSpec("aircraft", "mapping", "the aircraft (or the name of a preset in aircraft/)", required=True),
    FieldSpec("initial", "mapping", "the initial state", required=True),
    FieldSpec("controls", "mapping", "the script of player inputs, their limits and the keyboard"),
    FieldSpec("outputs", "mapping", "what to write"),
)
MODEL_OPTIONS = {"paper": ("forward_axis",), "point-mass": ("aerodynamics",)}  # which model.* each model takes
MODEL = _specs(
    FieldSpec("name", "choice", "the flight model", "paper", choices=MODEL_NAMES),
    FieldSpec(
        "forward_axis",
        "choice",
        "paper model: F_forward along the pitched body axis (section 4.2 literally) or the horizontal heading",
        "body",
        choices=FORWARD_AXES,
    ),
    FieldSpec(
        "aerodynamics",
        "choice",
        "point-mass model: C_L(alpha) and the drag polar of the aircraft, or the paper's fixed C_L and C_D",
        "polar",
        choices=AERODYNAMICS,
    ),
)
WORLD = _specs(
    FieldSpec(
        "atmosphere",
        "choice",
        "constant density (the paper) or the 1976 US Standard Atmosphere (ISA) at the MSL altitude",
        "constant",
        choices=ATMOSPHERES,
    ),
    FieldSpec(
        "density",
        "density",
        "air density rho, constant with altitude (paper section 4.1; constant only)",
        1.225,
        exclusive_minimum=0.0,
    ),
    FieldSpec(
        "gravity",
        "acceleration",
        "gravity g: a constant acceleration, or wgs84 (WGS 84 normal gravity at world.origin.latitude_deg, "
        "falling with the MSL altitude, up to 100 km)",
        STANDARD_GRAVITY_MPS2,
        choices=GRAVITY_MODELS,
        minimum=0.0,
    ),
    FieldSpec(
        "temperature_deviation",
        "temperature_difference",
        "ISA + dT: the standard atmosphere this much warmer at every altitude, its pressure unchanged (isa only)",
        0.0,
        minimum=-80.0,
        maximum=80.0,
        example="15 K",
    ),
    FieldSpec("origin", "mapping", "where the world origin is on the map (the log's LocationFix)"),
    FieldSpec("wind", "mapping", "the air's velocity over the ground: mean, shear with height, turbulence"),
)
WIND = _specs(
    FieldSpec("east", "speed", "mean wind, east component (the direction the air moves to)", 0.0),
    FieldSpec("north", "speed", "mean wind, north component (a wind from the south is positive)", 0.0),
    FieldSpec(
        "from",
        "angle",
        "direction the mean wind blows from, clockwise from north (with speed; not with east, north)",
        unitless_limit=ONE_TURN_RAD,
    ),
    FieldSpec("speed", "speed", "mean wind speed, with from", minimum=0.0),
    FieldSpec("up", "speed", "mean wind, vertical component (up positive)", 0.0),
    FieldSpec("shear", "mapping", "linear change of the horizontal wind with height above the ground"),
    FieldSpec("turbulence", "mapping", "Dryden turbulence (MIL-F-8785C), generated once per run from a seed"),
)
SHEAR = _specs(
    FieldSpec("east", "shear", "change of the east component per metre of height", 0.0),
    FieldSpec("north", "shear", "change of the north component per metre of height", 0.0),
    FieldSpec("reference_height", "length", "height above the ground where the wind is world.wind's mean", 0.0),
)
TURBULENCE = _specs(
    FieldSpec(
        "severity",
        "choice",
        "MIL-F-8785C intensity: W20 = 15/30/45 kt below 1000 ft, exceedance 1e-2/1e-3/1e-5 above 2000 ft",
        choices=SEVERITIES,
        required_for="unless sigma_u, sigma_v, sigma_w",
    ),
    FieldSpec(
        "seed", "integer", "seed of the random generator (numpy PCG64): the same seed, the same gusts", 0, minimum=0
    ),
    FieldSpec("sigma_u", "speed", "intensity of the longitudinal component (default: from severity)", minimum=0.0),
    FieldSpec("sigma_v", "speed", "intensity of the lateral component (default: from severity)", minimum=0.0),
    FieldSpec("sigma_w", "speed", "intensity of the vertical component (default: from severity)", minimum=0.0),
    FieldSpec("scale_u", "length", "scale length L_u (default: MIL-F-8785C at the height)", exclusive_minimum=0.0),
    FieldSpec("scale_v", "length", "scale length L_v (default: MIL-F-8785C at the height)", exclusive_minimum=0.0),
    FieldSpec("scale_w", "length", "scale length L_w (default: MIL-F-8785C at the height)", exclusive_minimum=0.0),
    FieldSpec(
        "height",
        "length",
        "height above the ground of the MIL-F-8785C intensities and scales (default: initial)",
        exclusive_minimum=0.0,
    ),
    FieldSpec(
        "airspeed",
        "speed",
        "airspeed V of the frozen field, omega = V Omega (default: initial speed)",
        exclusive_minimum=0.0,
    ),
    FieldSpec(
        "step", "time", "sample interval of the generated series (linear in between)", 0.02, exclusive_minimum=0.0
    ),
)
ORIGIN = _specs(
    FieldSpec(
        "latitude_deg",
        "degrees",
        "geodetic latitude of the origin, degrees north",
        0.0,
        minimum=-90.0,
        maximum=90.0,
        example="64.13",
    ),
    FieldSpec(
        "longitude_deg",
        "degrees",
        "longitude of the origin, degrees east",
        0.0,
        minimum=-180.0,
        maximum=180.0,
        example="-21.94 deg",
    ),
    FieldSpec("altitude", "length", "altitude above mean sea level of the origin and of the flat ground", 0.0),
)
AIRCRAFT = _specs(
    FieldSpec("preset", "string", "name of a preset file aircraft/NAME.yaml (beside the scenario) to start from"),
    FieldSpec("name", "string", "aircraft name (default: the preset's name, or 'aircraft')"),
    FieldSpec(
        "mass",
        "mass",
        "mass m (model jsbsim: JSBSim's as loaded, if not given)",
        required_for=OUR_MODELS,
        exclusive_minimum=0.0,
    ),
    FieldSpec("wing_area", "area", "wing area S (lift, eq. 1)", required_for=OUR_MODELS, exclusive_minimum=0.0),
    FieldSpec("lift_coefficient", "dimensionless", "fixed lift coefficient C_L (eq. 1)", required_for=PAPER_AERO),
    FieldSpec(
        "drag_coefficient",
        "dimensionless",
        "fixed drag coefficient C_D (eq. 2)",
        required_for=PAPER_AERO,
        minimum=0.0,
        example="0.04",
    ),
    FieldSpec("frontal_area", "area", "frontal area A (drag, eq. 2)", required_for=PAPER_AERO, minimum=0.0),
    FieldSpec("lift_slope", "lift_slope", "lift-curve slope a = dC_L/dalpha", required_for=POLAR, minimum=0.0),
    FieldSpec(
        "zero_lift_angle",
        "angle",
        "angle of attack alpha_0 where C_L = 0",
        required_for=POLAR,
        minimum=-math.pi / 2,
        maximum=math.pi / 2,
        example="-2 deg",
    ),
    FieldSpec(
        "max_lift_coefficient",
        "dimensionless",
        "C_L,max: C_L holds there beyond the stall",
        required_for=POLAR,
        exclusive_minimum=0.0,
        example="1.6",
    ),
    FieldSpec("min_lift_coefficient", "dimensionless", "C_L,min: the negative stall (default: -C_L,max)", example="-1"),
    FieldSpec(
        "zero_lift_drag_coefficient",
        "dimensionless",
        "C_D0 of the polar C_D = C_D0 + k C_L^2",
        required_for=POLAR,
        minimum=0.0,
        example="0.03",
    ),
    FieldSpec(
        "induced_drag_factor",
        "dimensionless",
        "k of the polar C_D = C_D0 + k C_L^2",
        required_for=POLAR,
        minimum=0.0,
        example="0.05",
    ),
    FieldSpec(
        "engine",
        "mapping",
        "the engine: steady-state thrust against throttle, true airspeed and density (a table; flightsim calibrate)",
    ),
    FieldSpec("jsbsim", "string", "the JSBSim aircraft these parameters were calibrated from, and model jsbsim flies"),
)
ENGINE = _specs(
    FieldSpec(
        "throttle",
        "quantities",
        "throttle settings of the table, increasing within 0..1",
        required=True,
        item_kind="dimensionless",
    ),
    FieldSpec("airspeed", "quantities", "true airspeeds of the table, increasing", required=True, item_kind="speed"),
    FieldSpec("density", "quantities", "air densities of the table, increasing", required=True, item_kind="density"),
    FieldSpec(
        "thrust",
        "table",
        "thrust T[throttle][airspeed][density], not falling with the throttle; linear in between, edges held",
        required=True,
        item_kind="force",
    ),
)
POLAR_FIELDS = (
    "lift_slope",
    "zero_lift_angle",
    "max_lift_coefficient",
    "min_lift_coefficient",
    "zero_lift_drag_coefficient",
    "induced_drag_factor",
)
PAPER_FIELDS = ("lift_coefficient", "drag_coefficient", "frontal_area")
OUR_MODEL_FIELDS = ("mass", "wing_area")  # what our models need of every aircraft, and model jsbsim need not
INITIAL = _specs(
    FieldSpec("east", "length", "position east of the origin", 0.0),
    FieldSpec("north", "length", "position north of the origin", 0.0),
    FieldSpec(
        "altitude",
        "length",
        "height above the ground; or a flight level, 'FL100' (pressure altitude)",
        required=True,
        exclusive_minimum=0.0,
    ),
    FieldSpec(
        "speed",
        "speed",
        "horizontal speed along the heading (the true airspeed in calm air); required unless calibrated_airspeed "
        "or mach gives it",
    ),
    FieldSpec(
        "calibrated_airspeed",
        "speed",
        "initial calibrated airspeed instead of speed (needs world.atmosphere: isa)",
        exclusive_minimum=0.0,
    ),
    FieldSpec(
        "mach",
        "dimensionless",
        "initial Mach number instead of speed (needs world.atmosphere: isa)",
        exclusive_minimum=0.0,
    ),
    FieldSpec("vertical_speed", "speed", "vertical speed, up positive", 0.0),
    FieldSpec(
        "heading",
        "angle",
        "heading, clockwise from north (normalised to 0..360 deg)",
        0.0,
        unitless_limit=ONE_TURN_RAD,
    ),
    FieldSpec("pitch", "angle", "pitch angle alpha, nose up positive", 0.0, minimum=-math.pi / 2, maximum=math.pi / 2),
    FieldSpec("bank", "angle", "bank angle phi, right wing down positive", 0.0, minimum=-math.pi, maximum=math.pi),
    FieldSpec("thrust", "force", "thrust T", 0.0, minimum=0.0),
    FieldSpec(
        "throttle",
        "dimensionless",
        "engine throttle 0..1 instead of thrust (needs aircraft.engine)",
        minimum=0.0,
        maximum=1.0,
        example="0.7",
    ),
    FieldSpec(
        "trim",
        "mapping",
        "trim the model here ('level', or a mapping): sets pitch, bank, thrust or throttle and the vertical speed; "
        "initial.speed is then the true airspeed",
    ),
)
TRIM_SETS = ("pitch", "bank", "thrust", "throttle", "vertical_speed")  # the initial.* a trim sets (give neither)
TRIM = _specs(
    FieldSpec(
        "flight_path",
        "angle",
        "flight-path angle gamma of a steady climb (up positive)",
        0.0,
        minimum=-math.pi / 4,
        maximum=math.pi / 4,
        example="3 deg",
    ),
    FieldSpec(
        "throttle",
        "dimensionless",
        "a steady climb at this throttle, gamma found by the trim (needs an engine)",
        minimum=0.0,
        maximum=1.0,
        example="0.8",
    ),
    FieldSpec(
        "bank",
        "angle",
        "bank of a steady level turn (right positive; within controls.limits.bank)",
        0.0,
        minimum=-math.pi,
        maximum=math.pi,
        example="30 deg",
    ),
)
CONTROLS = _specs(
    FieldSpec("hold", "mapping", "holds engaged from t = 0: what the pitch, bank and thrust hold"),
    FieldSpec("limits", "mapping", "bounds on pitch, bank and thrust"),
    FieldSpec("keyboard", "mapping", "what held keys do (W/S thrust, A/D roll)"),
    FieldSpec("script", "list", "time-ordered control commands", []),
)
LIMITS = _specs(
    FieldSpec(
        "pitch", "angle", "largest pitch angle either way", math.pi / 2, exclusive_minimum=0.0, maximum=math.pi / 2
    ),
    FieldSpec("bank", "angle", "largest bank angle either way", math.pi, exclusive_minimum=0.0, maximum=math.pi),
    FieldSpec("max_thrust", "force", "largest thrust (thrust is never below 0)", math.inf, minimum=0.0),
)
HOLD = _specs(
    FieldSpec(
        "pitch", "mapping", "the pitch holds one of: an airspeed (true, calibrated, Mach), altitude, vertical speed"
    ),
    FieldSpec(
        "bank",
        "angle",
        "the bank angle held; or {heading: ANGLE} to hold a heading through the bank (not in the paper's model)",
        minimum=-math.pi,
        maximum=math.pi,
        example="25 deg",
    ),
    FieldSpec("thrust", "mapping", "the thrust (or the engine's throttle) holds an airspeed: true, calibrated or Mach"),
)
MAX_HELD_MACH = 0.99  # subsonic: the pitot relation of the air data (flightsim_cli.core.holds)
HOLD_PITCH = _specs(
    FieldSpec("true_airspeed", "speed", "true airspeed held by pitch", exclusive_minimum=0.0),
    FieldSpec(
        "calibrated_airspeed",
        "speed",
        "calibrated airspeed held by pitch (needs world.atmosphere: isa)",
        exclusive_minimum=0.0,
        example="110 kt",
    ),
    FieldSpec(
        "mach",
        "dimensionless",
        "Mach number held by pitch (needs world.atmosphere: isa)",
        exclusive_minimum=0.0,
        maximum=MAX_HELD_MACH,
        example="0.78",
    ),
    FieldSpec(
        "altitude",
        "length",
        "height above the ground held by pitch, or a flight level (climbs at up to 5 m/s to reach it)",
        exclusive_minimum=0.0,
    ),
    FieldSpec("vertical_speed", "speed", "vertical speed held by pitch, up positive", example="500 ft/min"),
)
HOLD_BANK = _specs(
    FieldSpec(
        "heading",
        "angle",
        "heading held through the bank (at most 25 deg; point-mass and jsbsim: the paper's model has no yaw)",
        unitless_limit=ONE_TURN_RAD,
    ),
)
HOLD_THRUST = _specs(
    replace(HOLD_PITCH["true_airspeed"], description="true airspeed held by thrust"),
    replace(
        HOLD_PITCH["calibrated_airspeed"],
        description="calibrated airspeed held by thrust (needs world.atmosphere: isa)",
    ),
    replace(HOLD_PITCH["mach"], description="Mach number held by thrust (needs world.atmosphere: isa)"),
)
KEYBOARD = _specs(
    FieldSpec("thrust_rate", "force_rate", "how fast W raises and S lowers thrust while held", 0.0, minimum=0.0),
    FieldSpec("roll_rate", "angular_rate", "how fast D rolls right and A rolls left while held", 0.0, minimum=0.0),
)
COMMAND = _specs(
    FieldSpec("at", "time", "when the command takes effect", required=True, minimum=0.0, example="5 s"),
    FieldSpec("thrust", "force", "set thrust; or {to: FORCE, over: TIME} to ramp linearly", minimum=0.0),
    FieldSpec(
        "throttle",
        "dimensionless",
        "set the engine's throttle 0..1; or {to: 0..1, over: TIME} to ramp it",
        minimum=0.0,
        maximum=1.0,
        example="0.9",
    ),
    FieldSpec("hold", "mapping", "engage or retarget holds, as controls.hold (a held axis stays held to the end)"),
    FieldSpec("pitch_rate", "angular_rate", "set the pitch rate (held until changed)"),
    FieldSpec("roll_rate", "angular_rate", "set the roll rate (held until changed)"),
    FieldSpec("press", "choice", "press and hold a key", choices=KEYS),
    FieldSpec("release", "choice", "release a held key", choices=KEYS),
)
RAMP = _specs(
    FieldSpec("to", "force", "thrust at the end of the ramp", required=True, minimum=0.0),
    FieldSpec("over", "time", "duration of the ramp", required=True, exclusive_minimum=0.0, example="10 s"),
)
THROTTLE_RAMP = _specs(
    FieldSpec("to", "dimensionless", "throttle at the end of the ramp", required=True, minimum=0.0, maximum=1.0),
    RAMP["over"],
)
OUTPUTS = _specs(
    FieldSpec("log", "boolean", "write the MCAP log", True),
    FieldSpec("plot", "boolean", "write the report figure", True),
    FieldSpec("plot_format", "choice", "format of the report figure", "png", choices=PLOT_FORMATS),
    FieldSpec(
        "log_rate",
        "frequency",
        "samples per second in the log: every n-th step, so at most 1/dt and, as written, 1/(n dt) for a whole n "
        "within 0.01% (30 Hz at dt 0.01 s is refused, naming 33.3333 and 25 Hz; a rate below 1/duration logs the "
        "first and last states); by default 20 Hz as the nearest n-th step (dt 0.03 s: every 2, 16.6667 Hz), or "
        "every step where dt is longer than 0.05 s",
        20.0,
        exclusive_minimum=0.0,
    ),
)
INITIAL_SPEEDS = ("speed", "calibrated_airspeed", "mach")  # initial's ways of giving the speed: exactly one
FLIGHT_LEVEL_FIELDS = ("initial.altitude", "hold.pitch.altitude")  # heights that may be flight levels (FL100)
COMMAND_ACTIONS = ("thrust", "throttle", "hold", "pitch_rate", "roll_rate", "press", "release")

SECTIONS: dict[str, dict[str, FieldSpec]] = {
    "": TOP,
    "model": MODEL,
    "world": WORLD,
    "world.origin": ORIGIN,
    "world.wind": WIND,
    "world.wind.shear": SHEAR,
    "world.wind.turbulence": TURBULENCE,
    "aircraft": AIRCRAFT,
    "aircraft.engine": ENGINE,
    "initial": INITIAL,
    "initial.trim": TRIM,
    "controls": CONTROLS,
    "controls.hold": HOLD,
    "controls.hold.pitch": HOLD_PITCH,
    "controls.hold.bank": HOLD_BANK,
    "controls.hold.thrust": HOLD_THRUST,
    "controls.limits": LIMITS,
    "controls.keyboard": KEYBOARD,
    "controls.script[]": COMMAND,
    "controls.script[].thrust": RAMP,
    "controls.script[].throttle": THROTTLE_RAMP,
    "outputs": OUTPUTS,
}


def field_spec(path: tuple[str | int, ...]) -> FieldSpec | None:
    """The spec of the field at ``path`` (``("world", "wind", "shear", "east")``, ``("controls", "script", 2, "at")``).

    None where the reference declares no such field (an item of a list, a key no section has).
    """
    names: list[str] = []
    for part in path[:-1]:
        if isinstance(part, int):
            if not names:
                return None
            names[-1] += "[]"  # the items of a list: controls.script[]
        else:
            names.append(part)
    key = path[-1] if path else None
    return SECTIONS.get(".".join(names), {}).get(key) if isinstance(key, str) else None
