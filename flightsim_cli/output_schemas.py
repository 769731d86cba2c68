"""The JSON outputs of the commands: each one's ``format`` version and its JSON Schema (draft 2020-12).

``flightsim schema --output NAME`` prints them; ``flightsim schema`` alone prints the scenario files' schema
(:mod:`flightsim_cli.scenario_schema`), as it always did. Every JSON output carries ``"format": N``, an integer
raised whenever a field is added, removed or changes its meaning, so that a consumer can refuse what it does
not know. Every object of fixed fields lists them all, each required and described, and allows no other
(``additionalProperties: false``); the tests validate each command's actual output against its schema.

This module imports nothing but the standard library (``flightsim schema`` stays light).
"""

from __future__ import annotations

from typing import Any

SCHEMA_DIALECT = "https://json-schema.org/draft/2020-12/schema"

FORMATS: dict[str, int] = {
    "run-summary": 1,  # flightsim run --summary-json
    "compare": 1,  # flightsim compare --json
    "regress": 1,  # flightsim regress --json
    "validate": 3,  # flightsim validate --json (format 2 was the string "flightsim validation results 2")
}

Schema = dict[str, Any]

STRING: Schema = {"type": "string"}
BOOLEAN: Schema = {"type": "boolean"}
INTEGER: Schema = {"type": "integer", "minimum": 0}
NUMBER: Schema = {"type": "number"}
NUMBER_OR_NULL: Schema = {"type": ["number", "null"]}
STRING_OR_NULL: Schema = {"type": ["string", "null"]}


def described(schema: Schema, description: str) -> Schema:
    """``schema`` with its ``description``."""
    return {**schema, "description": description}


def record(description: str, fields: dict[str, Schema]) -> Schema:
    """An object of exactly ``fields`` (each described), all required, no others."""
    return {
        "type": "object",
        "description": description,
        "properties": fields,
        "required": list(fields),
        "additionalProperties": False,
    }


def mapping(description: str, values: Schema, names: Schema | None = None) -> Schema:
    """An object of any keys (named as ``names`` says), each with a value of ``values``."""
    schema: Schema = {"type": "object", "description": description, "additionalProperties": values}
    if names is not None:
        schema["propertyNames"] = names
    return schema


def listing(description: str, items: Schema) -> Schema:
    """An array of ``items``."""
    return {"type": "array", "description": description, "items": items}


def document(name: str, title: str, description: str, fields: dict[str, Schema]) -> Schema:
    """A whole output's schema: its ``format`` first, then ``fields``."""
    format_field = described({"const": FORMATS[name]}, f"version of this output's format ({FORMATS[name]})")
    return {"$schema": SCHEMA_DIALECT, "title": title, **record(description, {"format": format_field, **fields})}


def _pair(description: str) -> Schema:
    return {**listing(description, NUMBER), "minItems": 2, "maxItems": 2}


# --- flightsim run --summary-json ------------------------------------------------------------------------------


def run_summary_schema() -> Schema:
    """``flightsim run --summary-json FILE``: the summary figures of every run of the call, in SI."""
    run = record(
        "the summary of one run (SI; angles in degrees, named so)",
        {
            "scenario": described(STRING, "the scenario's name"),
            "model": described(STRING, "the flight model flown: paper or point-mass"),
            "termination": described(
                {"enum": ["duration", "ground_contact", "interrupted"]},
                "what ended the run: its duration, ground contact, or Ctrl-C / SIGTERM (a partial result)",
            ),
            "simulated_time_s": described(NUMBER, "simulated time at the end of the run (s)"),
            "steps": described(INTEGER, "integration steps taken"),
            "wall_time_s": described(NUMBER, "wall time of the run (s): the only figure that differs run to run"),
            "final_altitude_m": described(NUMBER, "height above the ground at the end (m)"),
            "final_speed_mps": described(NUMBER, "speed over the ground at the end (m/s)"),
            "final_airspeed_mps": described(NUMBER, "true airspeed V at the end (m/s)"),
            "final_pitch_deg": described(NUMBER, "pitch angle at the end (deg, nose up positive)"),
            "final_bank_deg": described(NUMBER, "bank angle at the end (deg, right wing down positive)"),
            "final_heading_deg": described(NUMBER, "heading at the end (deg, clockwise from north)"),
            "final_track_deg": described(NUMBER, "track over the ground at the end (deg, clockwise from north)"),
            "max_climb_rate_mps": described(NUMBER, "largest vertical speed of the logged samples (m/s, up positive)"),
            "min_climb_rate_mps": described(NUMBER, "smallest vertical speed of the logged samples (m/s)"),
            "ground_contact_time_s": described(
                NUMBER_OR_NULL, "time of ground contact (s), interpolated within the step; null without one"
            ),
        },
    )
    return document(
        "run-summary",
        "flightsim run --summary-json",
        "the summary of every run of one call, in the order they ran",
        {"runs": listing("one entry per run", run)},
    )


# --- flightsim compare --json and regress --json -----------------------------------------------------------------


def comparison_fields() -> dict[str, Schema]:
    """The fields of a comparison of two logs (``compare --json``, and each comparison of ``regress --json``)."""
    tolerance = "tolerance: a value passes where |candidate - baseline| <= abs + rel * |baseline|"
    span = record(
        "the time spans of the two logs, and the times compared",
        {
            "passed": described(BOOLEAN, "whether both ends of the spans agree within the time tolerance"),
            "baseline_s": _pair("first and last sample time of the baseline (s)"),
            "candidate_s": _pair("first and last sample time of the candidate (s)"),
            "compared_s": _pair("the common span compared (s)"),
            "baseline_samples": described(INTEGER, "samples in the baseline log"),
            "candidate_samples": described(INTEGER, "samples in the candidate log"),
            "compared_times": described(INTEGER, "times compared in the common span"),
            "compared_at": described(
                {"enum": ["baseline", "candidate"]}, "whose sample times were compared (the other interpolated)"
            ),
            "abs_tolerance_s": described(NUMBER, f"absolute time {tolerance} (s)"),
            "rel_tolerance": described(NUMBER, f"relative time {tolerance}"),
        },
    )
    difference = record(
        "an event of one log without its match in the other, or matched at another time",
        {
            "kind": described(STRING, "the event's kind (ground_contact, interrupted, ...)"),
            "baseline_time_s": described(NUMBER_OR_NULL, "its time in the baseline (s); null if only in the candidate"),
            "candidate_time_s": described(
                NUMBER_OR_NULL, "its time in the candidate (s); null if only in the baseline"
            ),
            "text": described(STRING, "the event's text"),
        },
    )
    events = record(
        "the events of the two logs: same kinds in the same order, times within the time tolerance",
        {
            "passed": described(BOOLEAN, "whether the events match"),
            "compared": described(INTEGER, "events compared (the larger of the two logs' counts)"),
            "differences": listing("the events that differ, in time order", difference),
        },
    )
    field = record(
        "one logged field compared over the common span, in the log's unit (angles in degrees)",
        {
            "field": described(STRING, "the field as the log names it (altitude_m, pitch_deg, ...)"),
            "unit": described(STRING, "its unit"),
            "passed": described(BOOLEAN, "within tolerance at every compared time"),
            "abs_tolerance": described(NUMBER, f"absolute {tolerance}, in the field's unit"),
            "rel_tolerance": described(NUMBER, f"relative {tolerance}"),
            "max_abs_difference": described(NUMBER_OR_NULL, "largest |candidate - baseline|; null if infinite"),
            "max_rel_difference": described(
                NUMBER_OR_NULL, "largest |candidate - baseline| / |baseline|; null if infinite"
            ),
            "rms_difference": described(NUMBER_OR_NULL, "root mean square of candidate - baseline; null if infinite"),
            "worst_ratio": described(
                NUMBER_OR_NULL,
                "largest |difference| / (abs + rel |baseline|): beyond tolerance above 1; null if infinite",
            ),
            "worst_time_s": described(NUMBER, "time of the worst ratio (s)"),
            "first_beyond_s": described(NUMBER_OR_NULL, "first time beyond tolerance (s); null if never"),
        },
    )
    final = record(
        "one field at each log's last sample",
        {
            "field": described(STRING, "the field as the log names it"),
            "unit": described(STRING, "its unit"),
            "passed": described(BOOLEAN, "whether the two final values agree within the field's tolerance"),
            "baseline": described(NUMBER_OR_NULL, "the baseline's last value; null if not finite"),
            "candidate": described(NUMBER_OR_NULL, "the candidate's last value; null if not finite"),
            "difference": described(NUMBER_OR_NULL, "candidate - baseline (angles the short way); null if not finite"),
        },
    )
    return {
        "passed": described(BOOLEAN, "within tolerance everywhere: every field, the span, the events, the final state"),
        "rule": described(STRING, "the tolerance rule, as text"),
        "span": span,
        "events": events,
        "fields": listing("every field, worst first (those beyond tolerance in the order they went beyond)", field),
        "final": listing("every field at each log's last sample, in the log's order", final),
    }


def compare_schema() -> Schema:
    """``flightsim compare BASE CAND --json FILE``."""
    return document(
        "compare",
        "flightsim compare --json",
        "a field-by-field comparison of two logs over their common span",
        {
            "baseline": described(STRING, "path of the baseline log, as given"),
            "candidate": described(STRING, "path of the candidate log, as given"),
            **comparison_fields(),
        },
    )


def regress_schema() -> Schema:
    """``flightsim regress DIR --baselines DIR --json FILE``."""
    comparison = record("the comparison of the new log with its baseline", comparison_fields())
    scenario = record(
        "one scenario: its run, its comparison with its baseline and, with --update, what became of the baseline",
        {
            "name": described(STRING, "the scenario's name (its baseline is BASELINES/NAME.mcap)"),
            "scenario": described(STRING, "path of the scenario file"),
            "baseline": described(STRING, "path of its baseline log"),
            "candidate": described(STRING_OR_NULL, "path of the new log; null if the run wrote none"),
            "status": described(
                {"enum": ["identical", "within", "beyond", "no_baseline", "bad_baseline", "diverged", "not_written"]},
                "the outcome: the same bytes, within or beyond tolerance, no or an unreadable baseline, a diverged "
                "run, a log not written",
            ),
            "action": described(
                {"enum": ["created", "replaced", "updated", "kept", "unchanged", "none", None]},
                "with --update, what was done to the baseline; null without --update",
            ),
            "detail": described(STRING, "the line printed after the status"),
            "comparison": {
                "description": "the comparison; null when nothing was compared (the same bytes, no baseline, ...)",
                "anyOf": [comparison, {"type": "null"}],
            },
        },
    )
    return document(
        "regress",
        "flightsim regress --json",
        "every scenario of a folder run and compared with its baseline log",
        {
            "passed": described(BOOLEAN, "whether the command exits 0"),
            "summary": described(STRING, "the summary line printed at the end"),
            "scenarios": listing("one entry per scenario, in file-name order", scenario),
        },
    )


# --- flightsim validate --json ---------------------------------------------------------------------------------

_FIGURE_NAME: Schema = {"type": "string", "pattern": "^[a-z][a-z0-9_]*$"}  # a figure of validation/figures.py
_NUMBERS: Schema = mapping("named SI values (null where not finite)", NUMBER_OR_NULL, _FIGURE_NAME)


def validate_schema() -> Schema:
    """``flightsim validate --json FILE``: every figure of every case, in SI."""
    check = record(
        "one figure of one flight checked against its target",
        {
            "kind": described(
                {"enum": ["regression", "fidelity"]},
                "regression: against the committed reference; fidelity: a model against JSBSim",
            ),
            "flight": described(STRING, "the flight checked (jsbsim, paper, point_mass, ...)"),
            "figure": described(_FIGURE_NAME, "the figure (a key of the top-level figures)"),
            "value": described(NUMBER_OR_NULL, "its value (SI); null if not measured"),
            "target": described(NUMBER_OR_NULL, "the reference's or JSBSim's value (SI); null if not measured"),
            "absolute_tolerance": described(NUMBER, "absolute part of the band (SI)"),
            "relative_tolerance": described(
                NUMBER, "relative part of the band: |value - target| <= abs + rel |target|"
            ),
            "passed": described(BOOLEAN, "whether the value is within the band"),
            "note": described(STRING, "why the check could not be made as usual (empty otherwise)"),
        },
    )
    flight = record(
        "one flight of the case: JSBSim's, or a model's",
        {
            "mode": described({"enum": ["prediction", "replay"]}, "how the flight was flown beside JSBSim"),
            "figures": mapping(
                "every figure of the flight (SI; null where not measured)", NUMBER_OR_NULL, _FIGURE_NAME
            ),
            "note": described(STRING, "a remark on the flight (empty if none)"),
            "parameters": _NUMBERS | {"description": "what the model was built with (empty for JSBSim)"},
            "description": described(STRING, "the model's parameters, as text (empty for JSBSim)"),
        },
    )
    case = record(
        "one validation case (a grid's point is a case of its own)",
        {
            "name": described(STRING, "the case's name (with its grid point)"),
            "file": described(STRING, "path of its case file"),
            "description": described(STRING, "the case file's description"),
            "aircraft": described(STRING, "the JSBSim aircraft"),
            "manoeuvre": described({"enum": ["climb", "level_turn"]}, "the manoeuvre flown"),
            "status": described({"enum": ["pass", "fail", "error"]}, "the case's verdict"),
            "problem": described(STRING, "the one-line reason for a failure or an error (empty on a pass)"),
            "mode": described({"enum": ["prediction", "replay"]}, "how our models were flown"),
            "notes": listing("models not flown in this mode, and why", STRING),
            "grid_point": mapping("this case's values of its file's grid fields (empty if none)", STRING),
            "wall_time_s": described(NUMBER, "wall time of the case's flights and checks (s)"),
            "parameters": {
                "description": "the paper's parameters derived from JSBSim's trim (SI); null if JSBSim did not trim",
                "anyOf": [_NUMBERS, {"type": "null"}],
            },
            "settle_errors": {
                "description": "the largest errors of JSBSim's autopilot in the window (SI); null if it did not fly",
                "anyOf": [_NUMBERS, {"type": "null"}],
            },
            "flights": mapping("every flight of the case, by name", flight),
            "checks": listing("every check of the case: regression checks first, then fidelity", check),
        },
    )
    figure = record(
        "what a figure is",
        {"label": described(STRING, "its name in the reports"), "unit": described(STRING, "its SI unit")},
    )
    return document(
        "validate",
        "flightsim validate --json",
        "the cases flown with JSBSim and our models, every figure in SI",
        {
            "flightsim_version": described(STRING, "the flightsim that ran"),
            "jsbsim_version": described(STRING, "the JSBSim that flew"),
            "wall_time_s": described(NUMBER, "wall time of all the cases (s)"),
            "mode": described({"enum": ["prediction", "replay"]}, "prediction, or replay of JSBSim's flight"),
            "mode_description": described(STRING, "the mode, as a sentence"),
            "passed": described(BOOLEAN, "whether every case passed"),
            "figures": mapping("the figures the cases hold: label and SI unit", figure, _FIGURE_NAME),
            "cases": listing("every case, in the order flown", case),
        },
    )


OUTPUT_SCHEMAS = {
    "run-summary": run_summary_schema,
    "compare": compare_schema,
    "regress": regress_schema,
    "validate": validate_schema,
}
SCHEMA_NAMES = ("scenario", *OUTPUT_SCHEMAS)  # what flightsim schema --output prints; scenario by default


def output_schema(name: str) -> Schema:
    """The JSON Schema ``name`` of :data:`SCHEMA_NAMES`: a scenario file's, or a command's JSON output's."""
    if name == "scenario":
        from flightsim_cli.scenario_schema import scenario_json_schema  # noqa: PLC0415 - its own module's imports

        return scenario_json_schema()
    return OUTPUT_SCHEMAS[name]()
