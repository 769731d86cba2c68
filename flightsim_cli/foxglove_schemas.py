"""The Foxglove message schemas flightsim's logs use, as JSON Schemas (schema encoding ``jsonschema``).

Field names, types and enum values are Foxglove's own (https://docs.foxglove.dev/docs/sdk/schemas, generated
from https://github.com/foxglove/foxglove-sdk, ``schemas/jsonschema``). Foxglove recognises a channel by the
schema *name* (``foxglove.FrameTransform`` ...), so the names must be exactly these. Only the fields flightsim
writes are described: newer optional fields (LocationFix ``heading``/``velocity``/``color``/``metadata``,
Log ``message_id``/``lineage``) are left out, which keeps the schemas valid for older Foxglove versions too.

In Foxglove's JSON encoding a time is ``{"sec": int, "nsec": int}``, with ``0 <= nsec <= 999999999``.
"""

from __future__ import annotations

from typing import Any

JsonSchema = dict[str, Any]

FRAME_TRANSFORM = "foxglove.FrameTransform"
LOCATION_FIX = "foxglove.LocationFix"
LOG = "foxglove.Log"

# foxglove.LogLevel
LOG_LEVEL_INFO = 2
LOG_LEVEL_WARNING = 3
LOG_LEVEL_ERROR = 4

# foxglove.PositionCovarianceType
POSITION_COVARIANCE_UNKNOWN = 0


def _time(description: str) -> JsonSchema:
    return {
        "type": "object",
        "title": "time",
        "properties": {
            "sec": {"type": "integer", "minimum": 0},
            "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999},
        },
        "description": description,
    }


def _numbers(title: str, description: str, fields: dict[str, str]) -> JsonSchema:
    """An object of required numbers, such as ``foxglove.Vector3`` (field name -> description)."""
    return {
        "title": title,
        "description": description,
        "type": "object",
        "properties": {name: {"type": "number", "description": text} for name, text in fields.items()},
        "required": list(fields),
    }


def _enum(title: str, description: str, values: tuple[tuple[str, int, str], ...]) -> JsonSchema:
    """A Foxglove enum: ``oneOf`` constants, each with its name as title."""
    return {
        "title": title,
        "description": description,
        "oneOf": [{"title": name, "const": value, "description": text} for name, value, text in values],
    }


def frame_transform_schema() -> JsonSchema:
    """``foxglove.FrameTransform``: the pose of a child frame in a parent frame (translation in m)."""
    return {
        "title": FRAME_TRANSFORM,
        "description": "A transform between two reference frames in 3D space",
        "type": "object",
        "properties": {
            "timestamp": _time("Timestamp of transform"),
            "parent_frame_id": {"type": "string", "description": "Name of the parent frame"},
            "child_frame_id": {"type": "string", "description": "Name of the child frame"},
            "translation": _numbers(
                "foxglove.Vector3",
                "Translation component of the transform",
                {"x": "x coordinate length", "y": "y coordinate length", "z": "z coordinate length"},
            ),
            "rotation": _numbers(
                "foxglove.Quaternion",
                "Rotation component of the transform",
                {"x": "x value", "y": "y value", "z": "z value", "w": "w value"},
            ),
        },
        "required": ["timestamp", "parent_frame_id", "child_frame_id", "translation", "rotation"],
    }


def location_fix_schema() -> JsonSchema:
    """``foxglove.LocationFix``: a satellite-navigation fix (degrees, metres above the WGS 84 ellipsoid)."""
    covariance_types = (
        ("UNKNOWN", 0, "Unknown position covariance type"),
        ("APPROXIMATED", 1, "Position covariance is approximated"),
        ("DIAGONAL_KNOWN", 2, "Position covariance is per-axis, so put it along the diagonal"),
        ("KNOWN", 3, "Position covariance of the fix is known"),
    )
    return {
        "title": LOCATION_FIX,
        "description": "A navigation satellite fix for any Global Navigation Satellite System",
        "type": "object",
        "properties": {
            "timestamp": _time("Timestamp of the message"),
            "frame_id": {
                "type": "string",
                "description": "Frame for the sensor. Latitude and longitude readings are at the origin of the frame.",
            },
            "latitude": {"type": "number", "description": "Latitude in degrees"},
            "longitude": {"type": "number", "description": "Longitude in degrees"},
            "altitude": {"type": "number", "description": "Altitude in meters"},
            "position_covariance": {
                "type": "array",
                "items": {"type": "number"},
                "minItems": 9,
                "maxItems": 9,
                "description": "Position covariance (m^2) defined relative to a tangential plane through the "
                "reported position. The components are East, North, and Up (ENU), in row-major order.",
            },
            "position_covariance_type": _enum(
                "foxglove.PositionCovarianceType",
                "If `position_covariance` is available, `position_covariance_type` must be set to indicate "
                "the type of covariance.",
                covariance_types,
            ),
        },
        "required": [
            "timestamp",
            "frame_id",
            "latitude",
            "longitude",
            "altitude",
            "position_covariance",
            "position_covariance_type",
        ],
    }


def log_schema() -> JsonSchema:
    """``foxglove.Log``: a log line with a level (``foxglove.LogLevel``) and its source."""
    levels = (
        ("UNKNOWN", 0, "Unknown log level"),
        ("DEBUG", 1, "Debug log level"),
        ("INFO", LOG_LEVEL_INFO, "Info log level"),
        ("WARNING", LOG_LEVEL_WARNING, "Warning log level"),
        ("ERROR", LOG_LEVEL_ERROR, "Error log level"),
        ("FATAL", 5, "Fatal log level"),
    )
    return {
        "title": LOG,
        "description": "A log message",
        "type": "object",
        "properties": {
            "timestamp": _time("Timestamp of log message"),
            "level": _enum("foxglove.LogLevel", "Log level", levels),
            "message": {"type": "string", "description": "Log message"},
            "name": {"type": "string", "description": "Process or node name"},
            "file": {"type": "string", "description": "Filename"},
            "line": {"type": "integer", "minimum": 0, "description": "Line number in the file"},
        },
        "required": ["timestamp", "level", "message", "name", "file", "line"],
    }
