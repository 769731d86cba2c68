"""The JSON Schema of the scenario format, generated from :mod:`flightsim_cli.scenario_fields`.

``flightsim schema > scenario.schema.json`` gives editors (e.g. VS Code with Red Hat's YAML extension, which
supports JSON Schema draft-07 and below) completion and checking. Everything comes from the field specs the
loader reads with: types, choices, defaults, required fields, bounds (for numbers), null as "not given", and
the rules between fields of one file that JSON Schema can say (one action per command, a trim or the angles
it sets, what each model requires of the aircraft...). A string with a unit is matched against the unit
spellings of its kind (:mod:`flightsim_cli.unit_spellings`), its sign against the lower bound (its number of
any exponent, as the loader reads it: a float's range is the loader's to check). What the
schema cannot check is listed in the README ("Editor schema") and in ``tests/test_schema_agreement.py``.
"""

from __future__ import annotations

import math
import re
from typing import Any

from flightsim_cli.aviation_conventions import FLIGHT_LEVEL_DIGITS
from flightsim_cli.file_names import MAX_NAME_BYTES, PARTIAL_SUFFIX, SEPARATORS, WINDOWS_DEVICES, WINDOWS_RESERVED
from flightsim_cli.quantity_syntax import MAX_QUANTITY_CHARS
from flightsim_cli.scenario_fields import (
    COMMAND_ACTIONS,
    FLIGHT_LEVEL_FIELDS,
    INITIAL_SPEEDS,
    MODEL,
    MODEL_OPTIONS,
    OUR_MODELS,
    PAPER_AERO,
    POLAR,
    SECTIONS,
    TRIM_SETS,
    FieldSpec,
)
from flightsim_cli.unit_spellings import FORMS, SPELLINGS
from flightsim_cli.units import SI_UNITS

DRAFT = "http://json-schema.org/draft-07/schema#"  # the newest draft the VS Code YAML extension supports
SCHEMA_ID = "https://flightsim.invalid/scenario.schema.json"  # an identifier, not a download address
NULL = {"type": "null"}

# Numbers in a quantity string, as the grammar reads them (flightsim_cli.quantity_syntax): an exponent of any
# length, as the loader reads it (-1e300 m/s, 1e-320 m^2). Whether the number in SI is a finite float, and not
# zero where it must be positive, the loader checks (1e400 m and 1e-400 m^2 match: README, "Editor schema").
_DIGITS = r"(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)"
_NONZERO = r"(?:0*[1-9][0-9]*(?:\.[0-9]*)?|0*\.0*[1-9][0-9]*)"
_EXPONENT = r"(?:[eE][+-]?[0-9]+)?"
_SPACE = r"[ \t]*"
_POWERS = {"2": "²", "3": "³", "-1": "⁻¹"}


FLIGHT_LEVEL_PATTERN = rf"^[ \t]*FL{FLIGHT_LEVEL_DIGITS}[ \t]*$"  # as flightsim_cli.aviation_conventions reads one


def _number_pattern(spec: FieldSpec) -> str:
    """The number of a quantity string: its sign as the lower bound requires (the rest is not checked)."""
    if spec.exclusive_minimum == 0.0:
        return rf"\+?{_NONZERO}{_EXPONENT}"
    if spec.minimum == 0.0:
        return rf"\+?{_DIGITS}{_EXPONENT}"
    return rf"[+-]?{_DIGITS}{_EXPONENT}"


def _group(names: tuple[str, ...]) -> str:
    return "(?:" + "|".join(re.escape(name) for name in sorted(names, key=len, reverse=True)) + ")"


def _form_pattern(form: str) -> str:
    """A unit form of :data:`~flightsim_cli.unit_spellings.FORMS` as a regular expression."""
    pattern = ""
    for token in re.findall(r"\{\w+\}|\^-?[0-9]|1/|[/()]", form):
        if token == "1/":  # a reciprocal unit, '1/s': no space between the 1 and its slash, as the loader reads it
            pattern += "1/" + _SPACE
        elif token == "{count}":
            pattern += _NONZERO + _SPACE
        elif token.startswith("{"):
            pattern += _group(SPELLINGS[token[1:-1]])
        elif token.startswith("^"):
            power = token[1:]
            pattern += rf"(?:{_SPACE}(?:\^|\*\*){_SPACE}{power}|{_POWERS[power]})"
        elif token == "(":
            pattern += r"\(" + _SPACE
        else:
            pattern += _SPACE + re.escape(token) + (_SPACE if token == "/" else "")
    return pattern


def quantity_pattern(spec: FieldSpec, kind: str) -> str:
    """The regular expression a quantity string of ``kind`` matches (anchored; JavaScript and Python alike)."""
    forms = "|".join(_form_pattern(form) for form in FORMS[kind])
    return rf"^{_SPACE}{_number_pattern(spec)}{_SPACE}(?:{forms})?{_SPACE}$"


def _quantity_string(spec: FieldSpec, kind: str) -> dict[str, Any]:
    return {"type": "string", "pattern": quantity_pattern(spec, kind), "maxLength": MAX_QUANTITY_CHARS}


def _number(spec: FieldSpec, integer: bool = False) -> dict[str, Any]:
    """A JSON number within the spec's bounds (SI; degrees for a _deg key)."""
    schema: dict[str, Any] = {"type": "integer" if integer else "number"}
    names = {"minimum": "minimum", "maximum": "maximum", "exclusive_minimum": "exclusiveMinimum"}
    for name, value in spec.bounds.items():
        if name == "unitless_limit":  # the number is the angle without a unit
            schema["minimum"], schema["maximum"] = -value, value
        else:
            schema[names[name]] = int(value) if integer else value
    return schema


def _example(spec: FieldSpec) -> str:
    return spec.example or SI_UNITS["angle" if spec.kind == "degrees" else spec.kind][2]


def _value(spec: FieldSpec, path: str) -> tuple[list[dict[str, Any]], str]:
    """The forms a field's value may take, and the text its description ends with (its unit)."""
    if spec.is_quantity or spec.kind == "degrees":
        kind = "angle" if spec.kind == "degrees" else spec.kind
        unit = "deg" if spec.kind == "degrees" else SI_UNITS[kind][1]
        forms = [_number(spec), _quantity_string(spec, kind)]
        if path.endswith(FLIGHT_LEVEL_FIELDS):
            forms.append({"type": "string", "pattern": FLIGHT_LEVEL_PATTERN})
        if spec.choices:
            forms.append({"enum": list(spec.choices)})  # editors offer the names as completions
        return forms, f"{unit}; a number is {unit}, or a string with a unit, e.g. '{_example(spec)}'"
    if spec.kind in ("quantities", "table"):
        kind = spec.item_kind or "dimensionless"
        item: dict[str, Any] = {"anyOf": [{"type": "number"}, _quantity_string(FieldSpec("", kind, ""), kind)]}
        for _ in range(3 if spec.kind == "table" else 1):
            item = {"type": "array", "items": item}
        unit = SI_UNITS[kind][1]
        return [item], f"{unit}; numbers or strings with a unit, e.g. '{SI_UNITS[kind][2]}'"
    return [_plain(spec, path)], ""


def _plain(spec: FieldSpec, path: str) -> dict[str, Any]:
    """The form of a field that is not a quantity: a choice, an integer, a string, a list, a mapping."""
    if spec.kind == "choice":
        return {"enum": list(spec.choices)}
    if spec.kind == "integer":
        return _number(spec, integer=True)
    if spec.kind == "string" and path in FILE_NAME_FIELDS:
        return _file_name_form()
    if spec.kind in ("string", "boolean"):
        return {"type": spec.kind}
    if spec.kind == "list":
        return {"type": "array", "items": section_schema(f"{path}[]")}
    return section_schema(path)


ALIASES = {"controls.script[].hold": "controls.hold"}  # sections that take the same fields as another
# Fields that take a short form instead of their mapping: model: NAME, aircraft: PRESET, trim: level.
SHORT_FORMS: dict[str, dict[str, Any]] = {
    "model": {"enum": list(MODEL["name"].choices)},
    "aircraft": {"type": "string", "minLength": 1, "description": "the name of an aircraft preset"},
    "initial.trim": {"const": "level"},
}
# Strings that name a file, and so are plain file names (flightsim_cli.file_names): a preset's name.
FILE_NAME_FIELDS = frozenset({"aircraft", "aircraft.preset"})


def field_schema(spec: FieldSpec, path: str) -> dict[str, Any]:
    """The schema of one field at ``path``: its forms (a mapping form too, if it has one), null if optional."""
    forms, unit = _value(spec, path)
    if path in SHORT_FORMS:
        forms.insert(0, SHORT_FORMS[path] | (_file_name_form() if path in FILE_NAME_FIELDS else {}))
    elif path in SECTIONS and spec.kind != "mapping":  # thrust: 500 N, or thrust: {to: ..., over: ...}
        forms.append(section_schema(path))
    if not spec.required:
        forms.append(NULL)  # a null is "not given": the default applies
    schema: dict[str, Any] = {"description": f"{spec.description} ({unit})" if unit else spec.description}
    schema |= forms[0] if len(forms) == 1 else {"anyOf": forms}
    if spec.is_quantity or spec.kind == "degrees":
        schema["examples"] = [_example(spec)]
    default = spec.default
    if isinstance(default, int | float | str | bool) and not spec.required and _is_finite_or_text(default):
        schema["default"] = default
    return schema


def _is_finite_or_text(value: float | str | bool) -> bool:
    return isinstance(value, str | bool) or math.isfinite(value)


def given(*keys: str) -> dict[str, Any]:
    """A mapping where each of ``keys`` is given (present and not null: a null is not given)."""
    return {"required": list(keys), "properties": {key: {"not": NULL} for key in keys}}


def _not_given(key: str) -> dict[str, Any]:
    return {"not": given(key)}


def _is(key: str, spec: FieldSpec, value: str) -> dict[str, Any]:
    """A mapping whose field ``key`` is ``value`` (absent or null count as the default)."""
    if value == spec.default:
        return {"properties": {key: {"anyOf": [{"const": value}, NULL]}}}
    return {"required": [key], "properties": {key: {"const": value}}}


def _section_rules() -> dict[str, list[dict[str, Any]]]:
    """The rules between the fields of one section that JSON Schema can state, by section."""
    model = SECTIONS["model"]["name"]
    rules = {
        "controls.script[]": [{"oneOf": [given(action) for action in COMMAND_ACTIONS]}],  # exactly one action
        "controls.hold": [{"anyOf": [given(axis) for axis in SECTIONS["controls.hold"]]}],  # at least one axis
        "initial": [
            {"if": given("trim"), "then": {"allOf": [_not_given(key) for key in TRIM_SETS]}},
            {"not": given("thrust", "throttle")},
            {"oneOf": [given(key) for key in INITIAL_SPEEDS]},  # the speed, one way
        ],
        "initial.trim": [{"not": given("throttle", "flight_path")}],
        "world.wind": [  # a mean wind from a direction at a speed, or its components
            {
                "if": {"anyOf": [given("from"), given("speed")]},
                "then": {"allOf": [given("from", "speed"), _not_given("east"), _not_given("north")]},
            }
        ],
        "world": [
            {"if": given("density"), "then": _is("atmosphere", SECTIONS["world"]["atmosphere"], "constant")},
            {"if": given("temperature_deviation"), "then": _is("atmosphere", SECTIONS["world"]["atmosphere"], "isa")},
        ],
        "world.wind.turbulence": [{"anyOf": [given("severity"), given("sigma_u", "sigma_v", "sigma_w")]}],
        "model": [  # each model's options, and no other model's
            {"if": _is("name", model, other), "then": _not_given(key)}
            for name, options in MODEL_OPTIONS.items()
            for other in model.choices
            if other != name
            for key in options
        ],
    }
    for path in ("controls.hold.pitch", "controls.hold.thrust"):  # exactly one quantity held
        rules[path] = [{"oneOf": [given(key) for key in SECTIONS[path]]}]
    return rules


def section_schema(path: str) -> dict[str, Any]:
    """The schema of the mapping at ``path`` in :data:`~flightsim_cli.scenario_fields.SECTIONS`."""
    path = ALIASES.get(path, path)
    specs = SECTIONS[path]
    properties = {key: field_schema(spec, f"{path}.{key}".lstrip(".")) for key, spec in specs.items()}
    schema: dict[str, Any] = {"type": "object", "properties": properties, "additionalProperties": False}
    required = [key for key, spec in specs.items() if spec.required]
    if required and path != "aircraft":  # an aircraft's may come from its preset (see _rules)
        schema["required"] = required
    rules = _section_rules().get(path)
    if rules:
        schema["allOf"] = rules
    return schema


def _model_is(name: str, aerodynamics: str = "") -> dict[str, Any]:
    """A scenario whose model is ``name`` (with ``aerodynamics``, if given): in its mapping or its short form."""
    mapping = _is("name", MODEL["name"], name)
    if aerodynamics:
        mapping = {"allOf": [mapping, _is("aerodynamics", MODEL["aerodynamics"], aerodynamics)]}
    forms: list[dict[str, Any]] = [{"type": "object", **mapping}]
    if not aerodynamics or aerodynamics == MODEL["aerodynamics"].default:
        forms.append({"const": name})  # model: NAME takes the default options
    condition = {"properties": {"model": {"anyOf": forms}}}
    if name != MODEL["name"].default:
        return {"required": ["model"], **condition}
    forms.append(NULL)
    return condition  # no model at all is the default model


def _aircraft_needs(required_for: str, *keys: str) -> dict[str, Any]:
    """An aircraft mapping without a preset gives every field ``required_for`` the model (a preset may instead)."""
    keys = keys or tuple(key for key, spec in SECTIONS["aircraft"].items() if spec.required_for == required_for)
    aircraft = {"if": {"type": "object", "not": given("preset")}, "then": given(*keys)}
    return {"properties": {"aircraft": aircraft}}


def _root_rules() -> list[dict[str, Any]]:
    """What each model requires of the aircraft (a mapping without a preset; a preset may give it instead).

    Our models: the mass and wing area, and the paper's fixed coefficients or the polar; model jsbsim: a
    JSBSim aircraft (``aircraft.jsbsim``).
    """
    paper = {"anyOf": [_model_is("paper"), _model_is("point-mass", "fixed")]}
    return [
        {"if": {"not": _model_is("jsbsim")}, "then": _aircraft_needs(OUR_MODELS)},
        {"if": _model_is("jsbsim"), "then": _aircraft_needs("", "jsbsim")},
        {"if": paper, "then": _aircraft_needs(PAPER_AERO)},
        {"if": _model_is("point-mass", "polar"), "then": _aircraft_needs(POLAR)},
    ]


def name_pattern() -> str:
    """What a run's name may be, as far as a pattern can say (:func:`flightsim_cli.file_names.name_problem`).

    Not said: the byte length in UTF-8 of a name that is not ASCII, and the invisible formatting characters.
    """
    refused = (SEPARATORS + WINDOWS_RESERVED).replace("\\", "\\\\") + r"\x00-\x1f\x7f-\x9f\u2028\u2029"
    devices = "|".join(_any_case(device) for device in sorted(WINDOWS_DEVICES))
    partial = _any_case(PARTIAL_SUFFIX)
    return rf"^(?![-. ])(?!(?:{devices}) *(?:\.|$))(?!.*{partial}$)[^{refused}]*[^{refused} ]$"


def _file_name_form() -> dict[str, Any]:
    """A string that is a plain file name (:func:`name_pattern`): a preset's name, ``aircraft/NAME.yaml``."""
    return {"type": "string", "pattern": name_pattern(), "maxLength": MAX_NAME_BYTES}


def _any_case(text: str) -> str:
    """A pattern of ``text`` in any case: ``con`` is ``[Cc][Oo][Nn]``."""
    return "".join(f"[{c.upper()}{c.lower()}]" if c.isalpha() else re.escape(c) for c in text)


# A whole scenario, as the schema's example (tests/test_schema_agreement.py flies it through the loader).
EXAMPLE = {
    "name": "turn-example",
    "description": "a trimmed level turn at 2000 ft, holding 100 kt",
    "duration": "2 min",
    "dt": "0.01 s",
    "model": "point-mass",
    "world": {"atmosphere": "isa", "origin": {"latitude_deg": 64.13, "longitude_deg": -21.94, "altitude": "50 ft"}},
    "aircraft": "c172p",
    "initial": {"altitude": "2000 ft", "speed": "100 kt", "heading": "90 deg", "trim": "level"},
    "controls": {
        "hold": {"pitch": {"altitude": "2000 ft"}, "thrust": {"true_airspeed": "100 kt"}},
        "script": [{"at": "10 s", "hold": {"bank": "20 deg"}}, {"at": "60 s", "hold": {"bank": "0 deg"}}],
    },
    "outputs": {"log_rate": "20 Hz", "plot_format": "svg"},
}


def scenario_json_schema() -> dict[str, Any]:
    """A JSON Schema (draft-07) of scenario files, with an example of a whole file."""
    root = section_schema("")
    root["properties"]["name"] |= {"pattern": name_pattern(), "maxLength": MAX_NAME_BYTES, "examples": ["climb"]}
    root["allOf"] = root.get("allOf", []) + _root_rules()
    return {"$schema": DRAFT, "$id": SCHEMA_ID, "title": "flightsim scenario", **root, "examples": [EXAMPLE]}


def _default_text(spec: FieldSpec) -> str:
    if spec.required:
        return "required"
    if spec.required_for:
        return f"required ({spec.required_for})"
    if spec.default is None or spec.kind in ("mapping", "list"):
        return ""
    if isinstance(spec.default, bool):
        return str(spec.default).lower()
    if not (isinstance(spec.default, float) and spec.kind in SI_UNITS):
        return f"{spec.default}"
    return _quantity_text(spec.default, spec.kind)


def _quantity_text(value: float, kind: str) -> str:
    if value == math.inf:
        return "none"
    if kind == "angle":
        return f"{math.degrees(value):g} deg"
    unit = SI_UNITS[kind][1]
    return f"{value:g}" if unit == "1" else f"{value:g} {unit}"


def _bounds_text(spec: FieldSpec) -> str:
    """The spec's bounds as the reference shows them: ``> 0 s``, ``-90 to 90``, ``>= 0 N``."""
    if spec.unitless_limit is not None:
        return f"-{spec.unitless_limit:g} to {spec.unitless_limit:g} rad without a unit (any angle with one)"
    kind = "dimensionless" if spec.kind in ("degrees", "integer") else spec.kind
    low = spec.exclusive_minimum if spec.exclusive_minimum is not None else spec.minimum
    shown = [None if value is None else _quantity_text(value, kind) for value in (low, spec.maximum)]
    if shown[0] is not None and shown[1] is not None:
        return f"> {shown[0]}, <= {shown[1]}" if spec.exclusive_minimum is not None else f"{shown[0]} to {shown[1]}"
    if shown[0] is not None:
        return f"{'>' if spec.exclusive_minimum is not None else '>='} {shown[0]}"
    return "" if shown[1] is None else f"<= {shown[1]}"


def _unit_text(spec: FieldSpec) -> str:
    if spec.kind in SI_UNITS:
        return " \\| ".join((SI_UNITS[spec.kind][1], *spec.choices))
    if spec.kind == "degrees":
        return "deg"
    if spec.kind in ("quantities", "table"):
        unit = SI_UNITS[spec.item_kind or "dimensionless"][1]
        return f"list of {unit}" if spec.kind == "quantities" else f"table of {unit}"
    if spec.kind == "choice":
        return " \\| ".join(spec.choices)
    return spec.kind


def scenario_reference_markdown() -> str:
    """The README's scenario reference: one table row per field (``tests/test_readme.py`` keeps them equal)."""
    lines = ["| field | unit or type | default | range | meaning |", "|---|---|---|---|---|"]
    for section, specs in SECTIONS.items():
        for key, spec in specs.items():
            name = f"{section}.{key}".lstrip(".")
            row = (f"`{name}`", _unit_text(spec), _default_text(spec), _bounds_text(spec), spec.description)
            lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines)
