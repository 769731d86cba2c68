"""flightsim's MCAP logs: a :class:`~flightsim_cli.core.trajectory.Trajectory` as a file Foxglove opens, and back.

A log (:data:`LOG_FORMAT` ``flightsim-mcap 2``) has four channels; every message's log and publish time is the
simulated time in nanoseconds from 0 (no wall-clock time goes anywhere, so the same inputs give the same bytes):

* ``/aircraft/state`` (``flightsim.AircraftState``, protobuf): one message per logged sample with every column
  of :data:`~flightsim_cli.core.trajectory.COLUMNS` as a ``double`` field, in SI units except angles, which the
  log shows in degrees: ``pitch_rad`` is logged as ``pitch_deg`` and ``roll_rate_radps`` as
  ``roll_rate_degps``. Non-finite values are kept as they are (NaN, infinities). The schema (a protobuf
  FileDescriptorSet, each field's description and unit as its comment) is generated from ``COLUMNS``, so new
  columns appear by themselves; fields are numbered from 1 in the order of ``COLUMNS``.
* ``/tf`` (``foxglove.FrameTransform``, protobuf): the body frame ``aircraft`` (x forward, y left, z up) in the
  world frame ``world`` (ENU: x east, y north, z up; metres from the origin on the ground).
* ``/gps`` (``foxglove.LocationFix``, protobuf): WGS 84 latitude, longitude (deg) and ellipsoidal height (m) of
  the position, from the origin given to the writer; the flat world is the origin's ENU tangent plane.
* ``/events`` (``foxglove.Log``, JSON): the trajectory's events, each message ``"[kind] text"``.

The messages of a sample are encoded for thousands of samples at once (:mod:`flightsim_cli.protobuf_rows`) and
written by Foxglove's SDK (``foxglove-sdk``, whose MCAP writer is compiled): a few microseconds a sample.

Besides the messages a log holds two attachments and a metadata record ``flightsim`` (the caller's description
of the run plus the versions that produced the file, in key order: MCAP metadata is a map):

* the scenario file (``application/yaml``), when the caller gives one;
* :data:`TRAJECTORY_ATTACHMENT`, the same logged values as the ``/aircraft/state`` messages, column by column:
  a zstd-compressed ``.npy`` array (numpy's format) of one record whose fields are the logged columns, each a
  float64 array over the samples. It is what :func:`read_log` reads: the state messages are for Foxglove, and
  readers never decode them one by one. Both are written from the same arrays by :func:`write_log` (the
  messages are encoded from the very arrays the attachment holds), so they cannot disagree; the reader checks
  that the attachment has as many samples as the summary counts state messages.

The file is chunked, zstd-compressed, indexed and CRC-protected, and written atomically
(:func:`~flightsim_cli.atomic_files.atomic_output`).

:func:`read_log` is the one place logs are read (``plot``, ``compare``, validation): it gives the trajectory
back in SI units, or raises :class:`LogError` naming the file and what is wrong with it. A log of an older
format (``flightsim-mcap 1``: JSON state messages, no trajectory attachment) is refused with a message that
says so: run its scenario again.
"""

from __future__ import annotations

import io
import json
import math
import platform
import re
import struct
import zlib
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import IO, Any

import foxglove
import numpy as np
import pymap3d
import zstandard
from google.protobuf import descriptor_pb2
from mcap.exceptions import McapError
from mcap.opcode import Opcode

from flightsim_cli import __version__
from flightsim_cli import foxglove_schemas as fox
from flightsim_cli import protobuf_rows as pb
from flightsim_cli.atomic_files import atomic_output
from flightsim_cli.core.trajectory import COLUMNS, Event, Trajectory
from flightsim_cli.file_names import utf8_text
from flightsim_cli.limits import format_bytes

STATE_TOPIC = "/aircraft/state"
TF_TOPIC = "/tf"
GPS_TOPIC = "/gps"
EVENTS_TOPIC = "/events"
STATE_SCHEMA = "flightsim.AircraftState"
WORLD_FRAME = "world"
AIRCRAFT_FRAME = "aircraft"
METADATA_NAME = "flightsim"
LOG_SOURCE_NAME = "flightsim"  # the ``name`` field of every /events message
ATTACHMENT_MEDIA_TYPE = "application/yaml"
TRAJECTORY_ATTACHMENT = "flightsim-trajectory.npy.zst"  # the logged columns, read by read_log
TRAJECTORY_MEDIA_TYPE = "application/zstd"  # a zstd frame (RFC 8878) holding a .npy file
LOG_FORMAT = "flightsim-mcap 2"  # bump when the layout of a log changes
# 2: protobuf state, /tf and /gps; the trajectory attachment; Foxglove's SDK writes the file

NS_PER_S = 1_000_000_000  # ns per s
CHUNK_SIZE_BYTES = 1024 * 1024  # uncompressed bytes per chunk: mcap's default, a few chunks per minute of flight
BLOCK_SAMPLES = 4096  # samples encoded at a time: bounds the memory a long flight's messages take
_NPY_HEADER_BYTES = 65_536  # the most a .npy header of format 1.0 takes
TRAJECTORY_ZSTD_LEVEL = 3  # zstd's default level: 2.6x smaller than the raw columns, ~40 ms a 10-minute 100 Hz flight

# (suffix in the trajectory, suffix in the log, unit in the log): angles are shown in degrees
_ANGLE_SUFFIXES = (("_radps", "_degps", "deg/s"), ("_rad", "_deg", "deg"))

_EVENT_LEVELS = {
    "start": fox.LOG_LEVEL_INFO,
    "control": fox.LOG_LEVEL_INFO,
    "end": fox.LOG_LEVEL_INFO,
    "ground_contact": fox.LOG_LEVEL_WARNING,
    "interrupted": fox.LOG_LEVEL_WARNING,
}
_EVENT_KIND = re.compile(r"[a-z0-9_]+")
_EVENT_MESSAGE = re.compile(r"\[(?P<kind>[a-z0-9_]+)\] (?P<text>.*)", re.DOTALL)
_UNTAGGED_EVENT_KIND = "log"  # the kind given to an /events message without a "[kind] " prefix

_COMPACT = (",", ":")  # json.dumps separators

_FOOTER_BYTES = 1 + 8 + 8 + 8 + 4  # opcode, length, summary_start, summary_offset_start, summary_crc
_DATA_END_BYTES = 1 + 8 + 4  # opcode, length, data_section_crc

# What the mcap package raises on a damaged file (besides its own McapError): short reads, bad lengths,
# undecodable text (UnicodeDecodeError is a ValueError), CRC mismatches (CRCValidationError, a ValueError).
_MCAP_FAILURES = (
    McapError,
    ValueError,
    struct.error,
    KeyError,
    IndexError,
    EOFError,
    OverflowError,
    zstandard.ZstdError,
)


class LogError(Exception):
    """A log that cannot be read: ``str(error)`` is ``"FILE: message"``."""

    def __init__(self, path: Path, message: str) -> None:
        self.path = path
        self.message = message
        super().__init__(f"{path}: {message}")


@dataclass(frozen=True)
class LoggedColumn:
    """A trajectory column as the log shows it: ``name`` in the trajectory, ``logged_name`` and ``unit`` in the log.

    ``in_degrees`` says the log holds the value in degrees (or deg/s) where the trajectory has radians.
    """

    name: str
    logged_name: str
    unit: str
    description: str
    in_degrees: bool


def logged_column(name: str, unit: str, description: str) -> LoggedColumn:
    """How the column ``name`` (unit ``unit``) of :data:`COLUMNS` appears in the log: ``_rad`` -> ``_deg`` etc."""
    for trajectory_suffix, log_suffix, log_unit in _ANGLE_SUFFIXES:
        if name.endswith(trajectory_suffix):
            return LoggedColumn(name, name[: -len(trajectory_suffix)] + log_suffix, log_unit, description, True)
    return LoggedColumn(name, name, unit, description, False)


LOGGED_COLUMNS: tuple[LoggedColumn, ...] = tuple(logged_column(*column) for column in COLUMNS)


@dataclass(frozen=True)
class LoggedFlight:
    """What a log holds: the trajectory (SI, radians; with its events), metadata records and attachments.

    ``metadata`` maps each metadata record's name (``"flightsim"``) to its key/value pairs; ``attachments``
    maps each attachment's name (the scenario file's name) to its bytes, all but :data:`TRAJECTORY_ATTACHMENT`
    (which is the trajectory). ``logged``, when :func:`read_log` is asked for it, maps each logged name
    (:data:`LOGGED_COLUMNS`: ``pitch_deg``) to the column as the log holds it, bit for bit (degrees turned to
    radians and back would differ in the last bit now and then): what an export writes.
    """

    trajectory: Trajectory
    events: tuple[Event, ...]
    metadata: dict[str, dict[str, str]]
    attachments: dict[str, bytes]
    logged: dict[str, np.ndarray] | None = None


# ---------------------------------------------------------------------------------------------------------
# Writing


def write_log(
    path: Path,
    trajectory: Trajectory,
    *,
    origin_latitude_deg: float,
    origin_longitude_deg: float,
    origin_altitude_m: float,
    metadata: dict[str, str],
    attachment_name: str | None = None,
    attachment_text: str | None = None,
) -> None:
    """Write ``trajectory`` and its events to the MCAP log ``path``, atomically.

    Parameters
    ----------
    path
        The log file; an earlier file there is replaced only once the new one is complete.
    trajectory
        The flight, SI units; its ``time_s`` must be finite, non-negative and non-decreasing.
    origin_latitude_deg, origin_longitude_deg
        WGS 84 geodetic latitude and longitude (deg) of the world origin, for ``/gps``.
    origin_altitude_m
        Height of the world origin (the ground) above the WGS 84 ellipsoid (m).
    metadata
        Caller's description of the run (scenario, model, integrator, dt, termination ...), str -> str.
        Stored with the writer's own entries (versions, origin, sample count: :func:`log_metadata`) in the
        record ``flightsim``.
    attachment_name, attachment_text
        The scenario file's name and text, attached as ``application/yaml``; both or neither. The name
        must not be :data:`TRAJECTORY_ATTACHMENT`.

    """
    if (attachment_name is None) != (attachment_text is None):
        raise ValueError("attachment_name and attachment_text must be given together")
    if attachment_name == TRAJECTORY_ATTACHMENT:
        raise ValueError(f"the attachment name {TRAJECTORY_ATTACHMENT!r} is the log's own (the trajectory)")
    _check_origin(origin_latitude_deg, origin_longitude_deg, origin_altitude_m)
    origin = (origin_latitude_deg, origin_longitude_deg, origin_altitude_m)
    metadata_record = log_metadata(trajectory, metadata, *origin)
    times_ns = sample_times_ns(trajectory.time_s)
    events = _event_messages(trajectory.events)
    record = logged_record(trajectory)
    logged = {name: record[name] for name in record.dtype.names or ()}
    columns = _trajectory_attachment(record)
    with atomic_output(path) as stream, _McapLog(stream) as log:
        if attachment_name is not None and attachment_text is not None:
            log.attach(utf8_text(attachment_name), ATTACHMENT_MEDIA_TYPE, attachment_text.encode("utf-8"))
        log.attach(TRAJECTORY_ATTACHMENT, TRAJECTORY_MEDIA_TYPE, columns)
        log.writer.write_metadata(METADATA_NAME, metadata_record)
        log.add_samples(times_ns, _sample_messages(trajectory, logged, times_ns, origin), events)


def logged_record(trajectory: Trajectory) -> np.ndarray:
    """Every column as the log holds it (float64, angles in degrees): one record, a field per logged column.

    The one source of the state messages and of :data:`TRAJECTORY_ATTACHMENT` (0-d structured array, each
    field a float64 array over the samples).
    """
    samples = len(trajectory)
    record = np.zeros((), dtype=[(column.logged_name, "<f8", (samples,)) for column in LOGGED_COLUMNS])
    for column in LOGGED_COLUMNS:
        values = trajectory[column.name]
        record[column.logged_name] = np.degrees(values) if column.in_degrees else values
    return record


def _sample_messages(
    trajectory: Trajectory,
    logged: Mapping[str, np.ndarray],
    times_ns: np.ndarray,
    origin: tuple[float, float, float],
) -> Iterator[tuple[list[bytes], list[bytes], list[bytes]]]:
    """The ``/aircraft/state``, ``/tf`` and ``/gps`` messages of the samples, :data:`BLOCK_SAMPLES` at a time.

    The state and the translation of ``/tf`` are encoded from ``logged`` (what the trajectory attachment
    holds); the rotation and the fix are computed from the trajectory's radians and metres.
    """
    fields = [(number, logged[column.logged_name]) for number, column in enumerate(LOGGED_COLUMNS, start=1)]
    for start in range(0, len(times_ns), BLOCK_SAMPLES):
        block = slice(start, start + BLOCK_SAMPLES)
        states = pb.messages(pb.double_fields([(number, values[block]) for number, values in fields]))
        rotation = body_quaternion(
            trajectory["heading_rad"][block], trajectory["pitch_rad"][block], trajectory["bank_rad"][block]
        )
        translation = (logged["east_m"][block], logged["north_m"][block], logged["altitude_m"][block])
        stamps = pb.timestamps(times_ns[block])
        transforms = fox.frame_transforms(stamps, WORLD_FRAME, AIRCRAFT_FRAME, translation, rotation)
        fix = geodetic_position(*translation, origin)
        yield states, transforms, fox.location_fixes(stamps, AIRCRAFT_FRAME, *fix)


def geodetic_position(
    east_m: np.ndarray, north_m: np.ndarray, up_m: np.ndarray, origin: tuple[float, float, float]
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``/gps``'s fix of ENU positions (m): WGS 84 latitude, longitude (deg) and ellipsoidal height (m).

    ``origin`` is the world origin's latitude, longitude (deg) and height (m); the flat world is its ENU
    tangent plane (``pymap3d.enu2geodetic``). The one conversion from the world to the map (exports use it too).
    A position too far for that arithmetic (its squares overflow) has NaN for its fix, without a warning.
    """
    with np.errstate(all="ignore"):  # a position beyond the ellipsoid's arithmetic (1e300 m) has no fix: NaN
        fix = pymap3d.enu2geodetic(east_m, north_m, up_m, *origin, deg=True)
    latitude, longitude, height = (np.reshape(value, len(east_m)) for value in fix)
    return latitude, longitude, height


def log_origin(path: Path, metadata: Mapping[str, Mapping[str, str]]) -> tuple[float, float, float]:
    """The world origin a log's ``/gps`` was computed from: latitude, longitude (deg), height (m).

    Read back from the ``flightsim`` metadata record (:func:`log_metadata`); a :class:`LogError` if it is
    missing or not a valid origin.
    """
    record = metadata.get(METADATA_NAME, {})
    keys = ("origin_latitude_deg", "origin_longitude_deg", "origin_altitude_m")
    try:
        latitude_deg, longitude_deg, altitude_m = (float(record[key]) for key in keys)
        _check_origin(latitude_deg, longitude_deg, altitude_m)
    except KeyError as error:
        raise LogError(path, f"its {METADATA_NAME} metadata has no {error.args[0]}: the log is damaged") from error
    except ValueError as error:
        raise LogError(path, f"its {METADATA_NAME} metadata holds no valid origin: {error}") from error
    return latitude_deg, longitude_deg, altitude_m


def attachment_name_of(path: Path) -> str:
    """The name a log attaches the input file ``path`` under: its file name, as :func:`write_log` takes it.

    A file named :data:`TRAJECTORY_ATTACHMENT` (``flightsim run flightsim-trajectory.npy.zst``) is attached as
    that name with ``.yaml`` added: the log's own attachment has its name, and the reader tells them apart by it.
    """
    name = path.name
    return f"{name}.yaml" if name == TRAJECTORY_ATTACHMENT else name


def _trajectory_attachment(record: np.ndarray) -> bytes:
    """:data:`TRAJECTORY_ATTACHMENT`'s bytes: ``record`` as a ``.npy`` file, zstd-compressed (its size in the frame).

    The ``.npy`` header is numpy's own (format 1.0); the data, the record's bytes, is compressed where it lies.
    """
    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(header, np.lib.format.header_data_from_array_1_0(record))
    data = memoryview(record.reshape(1).view(np.uint8))
    compressor = zstandard.ZstdCompressor(level=TRAJECTORY_ZSTD_LEVEL).compressobj(size=header.tell() + data.nbytes)
    return compressor.compress(header.getvalue()) + compressor.compress(data) + compressor.flush()


def _check_origin(latitude_deg: float, longitude_deg: float, altitude_m: float) -> None:
    if not (math.isfinite(latitude_deg) and -90.0 <= latitude_deg <= 90.0):
        raise ValueError(f"origin latitude must be within [-90, 90] deg, got {latitude_deg}")
    if not math.isfinite(longitude_deg):
        raise ValueError(f"origin longitude must be finite, got {longitude_deg}")
    if not math.isfinite(altitude_m):
        raise ValueError(f"origin altitude must be finite, got {altitude_m}")


def log_metadata(
    trajectory: Trajectory,
    caller: Mapping[str, str],
    origin_latitude_deg: float,
    origin_longitude_deg: float,
    origin_altitude_m: float,
) -> dict[str, str]:
    """The ``flightsim`` metadata record: the caller's entries, then the writer's (all deterministic).

    The writer adds the log format, the versions of flightsim, Python and the libraries that shape the
    bytes (numpy, foxglove-sdk, protobuf, zstandard, pymap3d), the origin (deg, deg, m) and the sample and
    event counts; these replace a caller's entry of the same name (the writer knows them for certain).
    """
    own = {
        "log_format": LOG_FORMAT,
        "flightsim_version": __version__,
        "python_version": platform.python_version(),
        "numpy_version": np.__version__,
        "foxglove_sdk_version": _package_version("foxglove-sdk"),
        "protobuf_version": _package_version("protobuf"),
        "zstandard_version": _package_version("zstandard"),
        "pymap3d_version": _package_version("pymap3d"),
        "origin_latitude_deg": repr(float(origin_latitude_deg)),
        "origin_longitude_deg": repr(float(origin_longitude_deg)),
        "origin_altitude_m": repr(float(origin_altitude_m)),
        "samples": str(len(trajectory)),
        "events": str(len(trajectory.events)),
    }
    for key, value in caller.items():
        if not isinstance(key, str) or not isinstance(value, str):
            raise TypeError(f"metadata must map str to str, got {key!r}: {value!r}")
    return {**caller, **own}


def _package_version(name: str) -> str:
    try:
        return version(name)
    except PackageNotFoundError:
        return "unknown"


def sample_times_ns(time_s: np.ndarray) -> np.ndarray:
    """Sample times (s) as integer nanoseconds (int64), rounded to the nearest ns; MCAP's log time."""
    time_s = np.asarray(time_s, dtype=float)
    if time_s.size == 0:
        raise ValueError("the trajectory has no samples: nothing to log")
    if not np.isfinite(time_s).all() or (time_s < 0.0).any():
        raise ValueError("trajectory times must be finite and non-negative to be logged")
    times_ns = np.rint(time_s * NS_PER_S).astype(np.int64)
    if (np.diff(times_ns) < 0).any():
        raise ValueError("trajectory times must not decrease")
    return times_ns


def state_schema() -> bytes:
    """The protobuf schema of ``/aircraft/state`` (a serialized FileDescriptorSet), generated from :data:`COLUMNS`.

    Message ``flightsim.AircraftState``: one ``double`` field per logged column, numbered from 1 in the order
    of ``COLUMNS``, its description and unit as the field's comment.
    """
    package, name = STATE_SCHEMA.split(".")
    file = descriptor_pb2.FileDescriptorProto(name=f"{package}/{name}.proto", package=package, syntax="proto3")
    message = file.message_type.add(name=name)
    path_of_fields = (4, 0, 2)  # FileDescriptorProto.message_type[0].field: where SourceCodeInfo puts a comment
    for index, column in enumerate(LOGGED_COLUMNS):
        message.field.add(
            name=column.logged_name,
            number=index + 1,
            type=descriptor_pb2.FieldDescriptorProto.TYPE_DOUBLE,
            label=descriptor_pb2.FieldDescriptorProto.LABEL_OPTIONAL,
        )
        comment = file.source_code_info.location.add(path=[*path_of_fields, index], span=[0, 0, 0])
        comment.leading_comments = f" {column.description} ({column.unit})"
    message_comment = file.source_code_info.location.add(path=[4, 0], span=[0, 0, 0])
    message_comment.leading_comments = (
        " The full state of the aircraft at one logged sample: SI units, angles in degrees; world frame ENU"
        " (x east, y north, z up) from the origin on the ground."
    )
    return descriptor_pb2.FileDescriptorSet(file=[file]).SerializeToString(deterministic=True)


def body_quaternion(
    heading_rad: np.ndarray, pitch_rad: np.ndarray, bank_rad: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Orientation (x, y, z, w) of the body frame (x forward, y left, z up) in the ENU world frame.

    The body is turned from east-north-up by the yaw ``pi/2 - heading`` about z (heading is clockwise from
    north, yaw counter-clockwise from east), then about its y (left) axis by ``-pitch`` (nose up is a
    negative turn about a left-pointing axis), then about its x (forward) axis by ``bank`` (a positive turn
    about x lowers the right wing, -y): q = q_z(yaw) q_y(-pitch) q_x(bank), the z-y'-x'' (yaw, pitch, roll)
    sequence, composed with the Hamilton product (Kuipers, *Quaternions and Rotation Sequences*, 7.6).
    The body x axis is then (cos(pitch) sin(heading), cos(pitch) cos(heading), sin(pitch)) in ENU.
    """
    half_yaw = 0.5 * (0.5 * np.pi - np.asarray(heading_rad, dtype=float))
    half_pitch = -0.5 * np.asarray(pitch_rad, dtype=float)
    half_roll = 0.5 * np.asarray(bank_rad, dtype=float)
    cy, sy = np.cos(half_yaw), np.sin(half_yaw)
    cp, sp = np.cos(half_pitch), np.sin(half_pitch)
    cr, sr = np.cos(half_roll), np.sin(half_roll)
    x = sr * cp * cy - cr * sp * sy
    y = cr * sp * cy + sr * cp * sy
    z = cr * cp * sy - sr * sp * cy
    w = cr * cp * cy + sr * sp * sy
    return x, y, z, w


def _event_messages(events: Sequence[Event]) -> list[tuple[int, bytes]]:
    """(log time in ns, ``foxglove.Log`` message) for each event, in time order (stable)."""
    messages = []
    for event in events:
        if not _EVENT_KIND.fullmatch(event.kind):
            raise ValueError(f"event kind {event.kind!r} must be lowercase letters, digits and underscores")
        if not (math.isfinite(event.time_s) and event.time_s >= 0.0):
            raise ValueError(f"event time must be finite and non-negative, got {event.time_s} s ({event.text})")
        time_ns = round(event.time_s * NS_PER_S)
        seconds, nanoseconds = divmod(time_ns, NS_PER_S)
        message = {
            "timestamp": {"sec": seconds, "nsec": nanoseconds},
            "level": _EVENT_LEVELS.get(event.kind, fox.LOG_LEVEL_INFO),
            "message": f"[{event.kind}] {event.text}",
            "name": LOG_SOURCE_NAME,
            "file": "",
            "line": 0,
        }
        messages.append((time_ns, json.dumps(message, separators=_COMPACT).encode()))
    return sorted(messages, key=lambda item: item[0])


class _McapLog:
    """An MCAP file being written by Foxglove's SDK: attachments and metadata first, then the messages in time order.

    Its channels live in a context of their own, so nothing is logged anywhere else. Each event goes in just
    before the first sample at or after its time (the rest at the end). The SDK's writer is told not to seek
    and writes through :class:`_Forward`, so any stream will do (a pipe, a terminal).
    """

    def __init__(self, stream: IO[bytes]) -> None:
        self.output = _Forward(stream)
        self.context = foxglove.Context()
        options = foxglove.mcap.MCAPWriteOptions(
            compression=foxglove.mcap.MCAPCompression.Zstd,
            profile="",
            chunk_size=CHUNK_SIZE_BYTES,
            disable_seeking=True,
            compression_threads=0,  # zstd in this thread: the same bytes on any machine
        )
        self.writer = foxglove.open_mcap(self.output, context=self.context, writer_options=options)
        schemas = {
            STATE_TOPIC: (foxglove.Schema(name=STATE_SCHEMA, encoding="protobuf", data=state_schema()), "protobuf"),
            TF_TOPIC: (fox.frame_transform_schema(), "protobuf"),
            GPS_TOPIC: (fox.location_fix_schema(), "protobuf"),
            EVENTS_TOPIC: (
                foxglove.Schema(name=fox.LOG, encoding="jsonschema", data=json.dumps(fox.log_schema()).encode()),
                "json",
            ),
        }
        self.channels = {
            topic: foxglove.Channel(topic, schema=schema, message_encoding=encoding, context=self.context)
            for topic, (schema, encoding) in schemas.items()
        }

    def __enter__(self) -> _McapLog:
        return self

    def __exit__(self, *exception: object) -> None:
        """Finish the file (summary, footer), then raise what the stream raised while the SDK wrote to it."""
        self.writer.close()
        self.output.raise_failure()

    def attach(self, name: str, media_type: str, data: bytes) -> None:
        """An attachment, created and logged at time 0."""
        self.writer.attach(log_time=0, create_time=0, name=name, media_type=media_type, data=data)

    def add_samples(
        self,
        times_ns: np.ndarray,
        blocks: Iterator[tuple[list[bytes], list[bytes], list[bytes]]],
        events: list[tuple[int, bytes]],
    ) -> None:
        """The samples at ``times_ns``, their messages by block (state, tf, gps), and ``events``, in time order."""
        # The SDK's own BaseChannel.log (bytes, log time): Channel.log would check each message's type first
        log_state, log_tf, log_gps, log_event = (
            self.channels[topic].base.log for topic in (STATE_TOPIC, TF_TOPIC, GPS_TOPIC, EVENTS_TOPIC)
        )
        pending = iter([*events, (math.inf, b"")])  # ends with an event never due
        event_ns, event = next(pending)
        start = 0
        for states, transforms, fixes in blocks:
            block_ns = times_ns[start : start + len(states)].tolist()
            start += len(states)
            for state, transform, fix, time_ns in zip(states, transforms, fixes, block_ns, strict=True):
                while event_ns <= time_ns:
                    log_event(event, event_ns)
                    event_ns, event = next(pending)
                log_state(state, time_ns)
                log_tf(transform, time_ns)
                log_gps(fix, time_ns)
        while event_ns != math.inf:
            log_event(event, event_ns)
            event_ns, event = next(pending)


class _Forward:
    """The stream the SDK's writer writes to: ``stream``, and where it is in it (the SDK asks, with seeking off).

    An exception while writing (a full disk, Ctrl-C) is kept and raised by :meth:`raise_failure` once the SDK
    is done, and nothing more is written: raised inside the SDK it would be printed and lost.
    """

    def __init__(self, stream: IO[bytes]) -> None:
        self.stream = stream
        self.position = 0
        self.failure: BaseException | None = None

    def write(self, data: bytes) -> int:
        """Write ``data`` (unless an earlier write failed); its length, as a file's write returns."""
        if self.failure is None:
            try:
                self.stream.write(data)
            except BaseException as error:  # raised again by raise_failure
                self.failure = error
        self.position += len(data)
        return len(data)

    def flush(self) -> None:
        """Flush ``stream`` (unless a write failed)."""
        if self.failure is None:
            try:
                self.stream.flush()
            except BaseException as error:  # raised again by raise_failure
                self.failure = error

    def seek(self, offset: int, whence: int = io.SEEK_SET) -> int:
        """Where the writing is: the only seeks the SDK makes with seeking off are ``seek(0, SEEK_CUR)``."""
        if (offset, whence) not in ((0, io.SEEK_CUR), (self.position, io.SEEK_SET)):
            raise io.UnsupportedOperation(f"seek({offset}, {whence}) on a log being written")
        return self.position

    def raise_failure(self) -> None:
        """Raise the exception a write raised, if any."""
        if self.failure is not None:
            raise self.failure


# ---------------------------------------------------------------------------------------------------------
# Reading


@dataclass(frozen=True)
class _Contents:
    """The parts of a log the reader uses, still encoded."""

    encodings: dict[str, str]  # topic -> message encoding
    state_messages: int  # how many messages /aircraft/state holds (the summary's statistics, or counted)
    events: list[tuple[int, bytes]]  # /events: (log time ns, data), in time order
    metadata: dict[str, dict[str, str]]
    attachments: dict[str, tuple[str, bytes]]  # name -> (media type, data)


def read_log(path: Path, *, logged: bool = False) -> LoggedFlight:
    """Read a flightsim MCAP log: the trajectory in SI units (radians again), events, metadata, attachments.

    ``logged``: keep the columns as the log holds them too (:attr:`LoggedFlight.logged`).

    The trajectory comes from the :data:`TRAJECTORY_ATTACHMENT` (the state messages are not decoded), the
    events from ``/events``. The file's summary and indexes are used when present (else it is read as a
    stream). Chunk, summary and data-section CRCs are checked. Every failure is a :class:`LogError` naming
    the file: missing or unreadable, not an MCAP file, truncated or corrupt, no ``/aircraft/state`` channel or no
    ``flightsim`` metadata (another tool's log),
    an older log format, a trajectory attachment that is damaged or lacks one of the columns of
    :data:`COLUMNS`, or an event message that is not JSON.
    """
    data = _read_bytes(path)
    _check_integrity(path, data)
    try:
        contents = _read_indexed(data) or _read_stream(data)
    except _MCAP_FAILURES as error:
        raise LogError(path, f"corrupt MCAP file: {str(error) or type(error).__name__}") from error
    except MemoryError:  # a chunk that declares more than this machine holds: no flightsim log does
        raise LogError(path, "corrupt MCAP file: a chunk does not fit in memory when decompressed") from None
    if STATE_TOPIC not in contents.encodings:
        topics = ", ".join(sorted(contents.encodings)) or "none"
        raise LogError(path, f"no {STATE_TOPIC} channel: not a flightsim log (its topics: {topics})")
    attachments = dict(contents.attachments)
    stored = attachments.pop(TRAJECTORY_ATTACHMENT, None)
    log_format = contents.metadata.get(METADATA_NAME, {}).get("log_format")
    if stored is None or stored[0] != TRAJECTORY_MEDIA_TYPE:
        if METADATA_NAME not in contents.metadata:  # every flightsim log has held it, of any format
            raise LogError(
                path,
                f"no {METADATA_NAME} metadata and no {TRAJECTORY_ATTACHMENT} attachment: not a flightsim log "
                f"(another tool's {STATE_TOPIC}?)",
            )
        if log_format != LOG_FORMAT:
            raise LogError(
                path,
                f"written in the log format {log_format or 'of an early flightsim'!r}, which this flightsim "
                f"({LOG_FORMAT!r}) does not read: run its scenario again to get a log of this format",
            )
        raise LogError(path, f"no {TRAJECTORY_ATTACHMENT} attachment ({TRAJECTORY_MEDIA_TYPE}): the log is damaged")
    columns, logged_columns = _trajectory_columns(path, stored[1], contents.state_messages, keep_logged=logged)
    samples = len(columns["time_s"])
    if contents.state_messages != samples:
        raise LogError(
            path,
            f"{TRAJECTORY_ATTACHMENT} holds {samples} samples but {STATE_TOPIC} {contents.state_messages} "
            "messages: the log was altered after it was written",
        )
    events = _events(path, contents.events)
    trajectory = Trajectory(columns, events)
    kept = {name: item[1] for name, item in attachments.items()}
    return LoggedFlight(trajectory, events, contents.metadata, kept, logged_columns if logged else None)


def _read_bytes(path: Path) -> bytes:
    """The file's bytes; a device or a FIFO (``/dev/zero``) is refused before it is read, as no log is one."""
    try:
        if Path(path).exists() and not Path(path).is_file() and not Path(path).is_dir():
            raise LogError(path, "is not a regular file (a device, a FIFO): a log is a file")
        return Path(path).read_bytes()
    except FileNotFoundError as error:
        raise LogError(path, "no such file") from error
    except IsADirectoryError as error:
        raise LogError(path, "is a directory, not a log file") from error
    except OSError as error:
        raise LogError(path, f"cannot be read: {error.strerror or error}") from error


def _check_integrity(path: Path, data: bytes) -> None:
    """Magic bytes at both ends, a footer, and the summary and data-section CRCs (when the file has them).

    mcap's reader checks each chunk's CRC as it decompresses it, but not these: a truncated file would
    otherwise fail somewhere inside mcap with an unhelpful message.
    """
    from mcap.writer import MCAP0_MAGIC  # noqa: PLC0415 - with mcap's records: for reading only

    magic = MCAP0_MAGIC
    if not data:
        raise LogError(path, "empty file (0 bytes), not an MCAP log")
    if not data.startswith(magic):
        if magic.startswith(data):
            raise LogError(path, "truncated MCAP file: it ends inside the opening magic bytes")
        raise LogError(path, "not an MCAP file (it does not start with the MCAP magic bytes)")
    footer_start = len(data) - len(magic) - _FOOTER_BYTES
    if not data.endswith(magic) or footer_start < len(magic):
        raise LogError(path, "truncated MCAP file: it does not end with the MCAP footer and magic bytes (cut short?)")
    opcode, length, summary_start, _, summary_crc = struct.unpack_from("<BQQQI", data, footer_start)
    if opcode != Opcode.FOOTER or length != _FOOTER_BYTES - 9 or summary_start > footer_start:
        raise LogError(path, "corrupt MCAP file: no valid footer record before the closing magic bytes")
    summary_or_footer = summary_start or footer_start
    if summary_crc and zlib.crc32(data[summary_or_footer : footer_start + _FOOTER_BYTES - 4]) != summary_crc:
        raise LogError(path, "corrupt MCAP file: the summary section's CRC does not match")
    data_end = summary_or_footer - _DATA_END_BYTES
    if data_end >= len(magic) and data[data_end] == Opcode.DATA_END:
        length, data_crc = struct.unpack_from("<QI", data, data_end + 1)
        if length == 4 and data_crc and zlib.crc32(memoryview(data)[:data_end]) != data_crc:
            raise LogError(path, "corrupt MCAP file: the data section's CRC does not match")
    headers = list(chunk_headers(io.BytesIO(data)))
    unknown = sorted({name for _, name in headers} - CHUNK_COMPRESSIONS)
    if unknown:
        raise LogError(
            path,
            f"corrupt MCAP file: a chunk's compression is {unknown[0].decode('utf-8', 'replace')!r}, not one of "
            "MCAP's: '' (none), 'zstd', 'lz4'",
        )
    declared = sum(size for size, _ in headers)
    if declared > max(MIN_BOMB_BYTES, MAX_EXPANSION * len(data)):
        raise LogError(
            path,
            f"its chunks declare {format_bytes(declared)} decompressed from {format_bytes(len(data))}: more than "
            f"{MAX_EXPANSION} times its size, which no flightsim log is (a damaged or hostile file)",
        )


CHUNK_COMPRESSIONS = frozenset({b"", b"zstd", b"lz4"})  # the MCAP specification's (mcap reads others as none)
MAX_EXPANSION = 100  # a flightsim log's chunks decompress to a few times its size; 100x is a decompression bomb
MIN_BOMB_BYTES = 64 * 1_000_000  # below this, a chunk is read whatever its ratio (a log of constant values)


def chunk_headers(stream: IO[bytes]) -> Iterator[tuple[int, bytes]]:
    """The decompressed size (bytes) and the compression of each chunk record of an MCAP file, from its header.

    ``stream`` is at the file's start; the records are walked by their lengths, each chunk's header read and
    its body skipped, so a small file declaring gigabytes (a decompression bomb) is known before it is read.
    A compression name longer than any the MCAP specification knows is given cut to its first 64 bytes.
    """
    from mcap.writer import MCAP0_MAGIC  # noqa: PLC0415 - as _check_integrity's

    stream.seek(len(MCAP0_MAGIC))
    while len(head := stream.read(9)) == 9:
        opcode, length = struct.unpack("<BQ", head)
        if opcode == Opcode.FOOTER:
            break
        if opcode == Opcode.CHUNK:
            header = stream.read(32)  # start and end times, the uncompressed size and CRC, the name's length
            if len(header) < 32:
                break
            size, name_length = struct.unpack_from("<Q4xI", header, 16)
            name = stream.read(min(name_length, 64))
            yield size, name
            length -= 32 + len(name)
        stream.seek(length, io.SEEK_CUR)


def declared_chunk_bytes(stream: IO[bytes]) -> int:
    """The decompressed sizes (bytes) that an MCAP file's chunk records declare (:func:`chunk_headers`)."""
    return sum(size for size, _ in chunk_headers(stream))


def _read_indexed(data: bytes) -> _Contents | None:
    """The log through its summary and indexes; None when it has none to use."""
    from mcap.reader import SeekingReader  # noqa: PLC0415 - the readers are imported by the commands that read

    reader = SeekingReader(io.BytesIO(data), validate_crcs=True)
    summary = reader.get_summary()
    if summary is None or not summary.channels or not summary.chunk_indexes or summary.statistics is None:
        return None
    events = [(message.log_time, message.data) for _, _, message in reader.iter_messages(topics=[EVENTS_TOPIC])]
    state_ids = [channel.id for channel in summary.channels.values() if channel.topic == STATE_TOPIC]
    counts = summary.statistics.channel_message_counts
    return _Contents(
        encodings={channel.topic: channel.message_encoding for channel in summary.channels.values()},
        state_messages=sum(counts.get(i, 0) for i in state_ids),
        events=sorted(events, key=lambda item: item[0]),
        metadata={record.name: dict(record.metadata) for record in reader.iter_metadata()},
        attachments={record.name: (record.media_type, bytes(record.data)) for record in reader.iter_attachments()},
    )


def _read_stream(data: bytes) -> _Contents:
    """The log read from start to end (no summary), CRCs checked."""
    from mcap.records import Attachment, Channel, Message, Metadata  # noqa: PLC0415 - as _read_indexed's
    from mcap.stream_reader import StreamReader  # noqa: PLC0415

    channels: dict[int, Channel] = {}
    events: list[tuple[int, bytes]] = []
    state_messages = 0
    metadata: dict[str, dict[str, str]] = {}
    attachments: dict[str, tuple[str, bytes]] = {}
    for record in StreamReader(io.BytesIO(data), validate_crcs=True).records:
        if isinstance(record, Channel):
            channels[record.id] = record
        elif isinstance(record, Message):
            if record.channel_id not in channels:
                raise McapError(f"a message on channel {record.channel_id}, which no channel record defines")
            topic = channels[record.channel_id].topic
            state_messages += topic == STATE_TOPIC
            if topic == EVENTS_TOPIC:
                events.append((record.log_time, record.data))
        elif isinstance(record, Metadata):
            metadata[record.name] = dict(record.metadata)
        elif isinstance(record, Attachment):
            attachments[record.name] = (record.media_type, bytes(record.data))
    return _Contents(
        encodings={channel.topic: channel.message_encoding for channel in channels.values()},
        state_messages=state_messages,
        events=sorted(events, key=lambda item: item[0]),
        metadata=metadata,
        attachments=attachments,
    )


def _decode_json(path: Path, topic: str, messages: list[tuple[int, bytes]]) -> list[tuple[int, Any]]:
    decoded = []
    for number, (time_ns, data) in enumerate(messages):
        try:
            decoded.append((time_ns, json.loads(data)))
        except ValueError as error:  # JSONDecodeError and UnicodeDecodeError
            raise LogError(
                path, f"{topic}: message {number} (t = {time_ns / NS_PER_S:.9g} s) is not valid JSON: {error}"
            ) from error
        except RecursionError:  # JSON nested thousands deep: no flightsim event is
            raise LogError(
                path, f"{topic}: message {number} (t = {time_ns / NS_PER_S:.9g} s) is JSON nested too deep to read"
            ) from None
    return decoded


def _trajectory_columns(
    path: Path, data: bytes, samples: int, *, keep_logged: bool
) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """The trajectory's columns (SI, radians) from :data:`TRAJECTORY_ATTACHMENT`'s bytes, of a log of ``samples``.

    And with ``keep_logged`` the columns as logged, by logged name (those not in degrees are the trajectory's
    own arrays; the angles copies of the stored degrees), else an empty dict.

    The size the zstd frame declares is checked first, against what ``samples`` of every column take (and the
    header): a damaged or hostile attachment is refused before memory is taken for it.
    """
    most = samples * len(LOGGED_COLUMNS) * 8 + _NPY_HEADER_BYTES
    try:
        size = zstandard.frame_content_size(data)
        if not 0 <= size <= most:
            raise LogError(path, f"{TRAJECTORY_ATTACHMENT} declares {size} bytes, not up to the {most} of its samples")
        npy = zstandard.ZstdDecompressor().decompress(data)
        stream = io.BytesIO(npy)
        np.lib.format.read_magic(stream)
        shape, fortran_order, dtype = np.lib.format.read_array_header_1_0(stream)
        if shape != () or fortran_order or dtype.hasobject:
            raise LogError(path, f"{TRAJECTORY_ATTACHMENT} is not one record of columns of the same length")
        record = np.frombuffer(npy, dtype=dtype, count=1, offset=stream.tell())[0]  # the data where it lies
    except (zstandard.ZstdError, ValueError, EOFError, OSError) as error:
        raise LogError(path, f"{TRAJECTORY_ATTACHMENT} is damaged: {error}") from error
    names = record.dtype.names or ()
    if any(record.dtype[name].shape != record.dtype[names[0]].shape for name in names):
        raise LogError(path, f"{TRAJECTORY_ATTACHMENT} is not one record of columns of the same length")
    missing = [column.logged_name for column in LOGGED_COLUMNS if column.logged_name not in names]
    if missing:
        raise LogError(
            path,
            f"{TRAJECTORY_ATTACHMENT} lacks {', '.join(missing)}: the log was written by another (older?) "
            "flightsim; run the scenario again to get a complete log",
        )
    columns, logged = {}, {}
    for column in LOGGED_COLUMNS:
        if record.dtype[column.logged_name].base.kind != "f":
            raise LogError(path, f"{TRAJECTORY_ATTACHMENT}: {column.logged_name} holds no floats (written otherwise)")
        values = np.asarray(record[column.logged_name], dtype=np.float64)
        if values.ndim != 1 or values.size == 0:
            raise LogError(path, f"{TRAJECTORY_ATTACHMENT}: {column.logged_name} holds no samples")
        columns[column.name] = np.radians(values) if column.in_degrees else values.copy()
        if keep_logged:
            logged[column.logged_name] = values.copy() if column.in_degrees else columns[column.name]
    time_s = columns["time_s"]
    if not (np.all(np.isfinite(time_s)) and time_s[0] >= 0.0 and np.all(np.diff(time_s) >= 0.0)):
        raise LogError(
            path, f"{TRAJECTORY_ATTACHMENT}: time_s is not finite, from 0 and never falling: the log is damaged"
        )
    return columns, logged


def _events(path: Path, messages: list[tuple[int, bytes]]) -> tuple[Event, ...]:
    """The trajectory's events from ``/events`` (``foxglove.Log`` messages ``"[kind] text"``), time in s."""
    events = []
    for time_ns, message in _decode_json(path, EVENTS_TOPIC, messages):
        text = message.get("message") if isinstance(message, dict) else None
        if not isinstance(text, str):
            raise LogError(path, f"{EVENTS_TOPIC}: a message at t = {time_ns / NS_PER_S:.9g} s has no text")
        match = _EVENT_MESSAGE.fullmatch(text)
        kind, text = (match["kind"], match["text"]) if match else (_UNTAGGED_EVENT_KIND, text)
        events.append(Event(time_ns / NS_PER_S, kind, text))
    return tuple(events)


def logged_counts(path: Path) -> tuple[int | None, int]:
    """How many samples (``/aircraft/state`` messages) and events (``/events``) the log at ``path`` holds.

    By its summary's statistics, read once: only the footer and the summary, not the log (a size estimate
    before reading it: see :mod:`flightsim_cli.limits`). The samples are None, and the events 0, when the file
    cannot be opened or read so, or keeps no statistics, and for anything but a regular file (opening a FIFO
    would wait for a writer; its reader says what is wrong): such a log is sized by its file instead.
    """
    if not Path(path).is_file():
        return None, 0
    from mcap.reader import SeekingReader  # noqa: PLC0415 - as _read_indexed's

    try:
        with Path(path).open("rb") as stream:
            summary = SeekingReader(stream, validate_crcs=False).get_summary()
    except (OSError, *_MCAP_FAILURES):
        return None, 0
    if summary is None or summary.statistics is None:
        return None, 0
    counts = summary.statistics.channel_message_counts

    def count(topic: str) -> int | None:
        ids = [channel.id for channel in summary.channels.values() if channel.topic == topic]
        return sum(counts.get(channel_id, 0) for channel_id in ids) if ids else None

    return count(STATE_TOPIC), count(EVENTS_TOPIC) or 0


def decompressed_bytes(path: Path) -> int:
    """What the log's chunks take decompressed (bytes), as they declare: :func:`declared_chunk_bytes`.

    0 if the file is not a regular file or cannot be read (its reader says what is wrong).
    """
    if not Path(path).is_file():
        return 0
    try:
        with Path(path).open("rb") as stream:
            return declared_chunk_bytes(stream)
    except (OSError, struct.error, ValueError):
        return 0
