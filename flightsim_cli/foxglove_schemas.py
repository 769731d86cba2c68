"""The Foxglove messages flightsim's logs hold: ``/tf`` and ``/gps`` in protobuf, ``/events`` in JSON.

``foxglove.FrameTransform`` and ``foxglove.LocationFix`` are protobuf messages whose schemas (FileDescriptorSets)
come from Foxglove's SDK (:func:`frame_transform_schema`, :func:`location_fix_schema`); the messages are
encoded here for all samples at once (:mod:`flightsim_cli.protobuf_rows`) with the field numbers of Foxglove's
``.proto`` files (https://github.com/foxglove/foxglove-sdk, ``schemas/proto/foxglove``), which the tests check
against those schemas by decoding with the protobuf library. Foxglove recognises a channel by the schema *name*
(``foxglove.FrameTransform`` ...), so the names must be exactly these.

``foxglove.Log`` (a few messages a flight) stays JSON: :func:`log_schema` is Foxglove's JSON Schema of it
(https://docs.foxglove.dev/docs/sdk/schemas, ``schemas/jsonschema``), with only the fields flightsim writes
(newer optional fields ``message_id``/``lineage`` are left out, which keeps it valid for older Foxglove
versions too). In Foxglove's JSON encoding a time is ``{"sec": int, "nsec": int}``, ``0 <= nsec <= 999999999``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from foxglove import Schema
from foxglove.messages import FrameTransform, LocationFix

from flightsim_cli import protobuf_rows as pb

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

# Field numbers (foxglove/FrameTransform.proto, Vector3.proto, Quaternion.proto, LocationFix.proto)
_TF_TIMESTAMP, _TF_PARENT, _TF_CHILD, _TF_TRANSLATION, _TF_ROTATION = 1, 2, 3, 4, 5
_XYZ = (1, 2, 3)  # Vector3 x, y, z
_XYZW = (1, 2, 3, 4)  # Quaternion x, y, z, w
_FIX_LATITUDE, _FIX_LONGITUDE, _FIX_ALTITUDE, _FIX_COVARIANCE, _FIX_COVARIANCE_TYPE = 1, 2, 3, 4, 5
_FIX_TIMESTAMP, _FIX_FRAME = 6, 7
_COVARIANCE_SIZE = 9  # 3 x 3, row-major (ENU)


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


def _enum(title: str, description: str, values: tuple[tuple[str, int, str], ...]) -> JsonSchema:
    """A Foxglove enum: ``oneOf`` constants, each with its name as title."""
    return {
        "title": title,
        "description": description,
        "oneOf": [{"title": name, "const": value, "description": text} for name, value, text in values],
    }


def frame_transform_schema() -> Schema:
    """``foxglove.FrameTransform`` (protobuf), from Foxglove's SDK."""
    return FrameTransform.get_schema()


def location_fix_schema() -> Schema:
    """``foxglove.LocationFix`` (protobuf), from Foxglove's SDK."""
    return LocationFix.get_schema()


def frame_transforms(
    times: pb.Timestamps,
    parent_frame: str,
    child_frame: str,
    translation_m: tuple[np.ndarray, np.ndarray, np.ndarray],
    rotation: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
) -> list[bytes]:
    """``foxglove.FrameTransform`` messages, one per time: the pose of ``child_frame`` in ``parent_frame``.

    ``translation_m`` is (x, y, z) in metres, ``rotation`` the unit quaternion (x, y, z, w), one value per time.
    """
    rows = len(times.lengths)
    fixed = np.hstack(
        [
            pb.constant(rows, pb.string_field(_TF_PARENT, parent_frame) + pb.string_field(_TF_CHILD, child_frame)),
            pb.embedded(_TF_TRANSLATION, pb.double_fields(list(zip(_XYZ, translation_m, strict=True)))),
            pb.embedded(_TF_ROTATION, pb.double_fields(list(zip(_XYZW, rotation, strict=True)))),
        ]
    )
    return pb.messages(fixed, pb.timestamp_field(_TF_TIMESTAMP, times))


def location_fixes(
    times: pb.Timestamps, frame: str, latitude_deg: np.ndarray, longitude_deg: np.ndarray, altitude_m: np.ndarray
) -> list[bytes]:
    """``foxglove.LocationFix`` messages, one per time: WGS 84 latitude, longitude (deg), height (m).

    The covariance is unknown: nine zeros, of type ``UNKNOWN``.
    """
    rows = len(times.lengths)
    covariance = bytes(8 * _COVARIANCE_SIZE)  # packed repeated double: 9 x 0.0
    constants = (
        pb.length_delimited(_FIX_COVARIANCE, covariance)
        + pb.key(_FIX_COVARIANCE_TYPE, pb.WIRE_VARINT)
        + pb.varint(POSITION_COVARIANCE_UNKNOWN)
        + pb.string_field(_FIX_FRAME, frame)
    )
    fix = [(_FIX_LATITUDE, latitude_deg), (_FIX_LONGITUDE, longitude_deg), (_FIX_ALTITUDE, altitude_m)]
    fixed = np.hstack([pb.double_fields(fix), pb.constant(rows, constants)])
    return pb.messages(fixed, pb.timestamp_field(_FIX_TIMESTAMP, times))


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
