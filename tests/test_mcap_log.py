"""MCAP logs: what the writer puts in (checked with mcap's own reader and Foxglove's), and what read_log gives back.

Protobuf messages are decoded with the protobuf library from the schemas the log stores (ours generated, Foxglove's
from its SDK), independently of the vectorised encoder that wrote them.

The flight is a real simulation (paper model, RK4) with pitch and roll manoeuvres, so every column varies.
Geodesy is checked against the textbook radii of curvature of the WGS 84 ellipsoid, the orientation against
the body axes it must produce, and the reader's errors by their messages.
"""

from __future__ import annotations

import dataclasses
import io
import json
import math
import re
import time
from collections.abc import Callable
from importlib.metadata import version
from pathlib import Path
from typing import Any

import numpy as np
import pymap3d
import pytest
import zstandard
from foxglove.messages import FrameTransform, LocationFix
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from mcap.reader import make_reader
from mcap.records import Attachment, Channel, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import IndexType, Writer

from flightsim_cli import mcap_log
from flightsim_cli.core.controls import SetPitchRate, SetRollRate, compile_controls
from flightsim_cli.core.integrators import INTEGRATORS
from flightsim_cli.core.paper_model import PaperModel
from flightsim_cli.core.simulation import simulate
from flightsim_cli.core.trajectory import COLUMN_NAMES, COLUMNS, Event, Trajectory
from flightsim_cli.core.vehicle import Aircraft, InitialState, World
from flightsim_cli.mcap_log import STATE_TOPIC, TRAJECTORY_ATTACHMENT, LogError, LoggedFlight, read_log, write_log
from tests.conftest import (
    MINIMAL_SCENARIO,
    describe,
    flat_trajectory,
    foxglove_check,
    foxglove_decode,
    invoke,
    write_trajectory_log,
)

ORIGIN = {"origin_latitude_deg": 64.0, "origin_longitude_deg": -21.9, "origin_altitude_m": 30.0}
SCENARIO_NAME = "manoeuvres.yaml"
SCENARIO_TEXT = "name: manoeuvres\nduration: 20 s  # déjà vu: non-ASCII survives\n"
CALLER_METADATA = {"scenario": "manoeuvres", "model": "paper", "integrator": "rk4", "dt_s": "0.01"}

WGS84_A_M = 6378137.0  # m, WGS 84 semi-major axis (NIMA TR8350.2, table 3.1)
WGS84_F = 1 / 298.257223563  # WGS 84 flattening (NIMA TR8350.2, table 3.1)
WGS84_E2 = WGS84_F * (2 - WGS84_F)  # first eccentricity squared


def _simulated_trajectory(duration_s: float, log_every_steps: int) -> Trajectory:
    aircraft = Aircraft(
        "test", mass_kg=1000.0, wing_area_m2=16.2, lift_coefficient=0.4, drag_coefficient=0.03, frontal_area_m2=2.0
    )
    commands = [
        SetPitchRate(2.0, 0.05),
        SetPitchRate(4.0, 0.0),
        SetRollRate(5.0, 0.1),
        SetRollRate(8.0, -0.1),
        SetRollRate(11.0, 0.0),
    ]
    inputs = compile_controls(commands, 1500.0, 0.02, 0.0)
    initial = InitialState(height_m=800.0, speed_mps=55.0, heading_rad=0.7)
    result = simulate(
        PaperModel(aircraft, World()), inputs, initial, duration_s, 0.01, INTEGRATORS["rk4"], log_every_steps
    )
    assert result.termination == "duration"
    return result.trajectory


@pytest.fixture(scope="module")
def trajectory() -> Trajectory:
    flight = _simulated_trajectory(20.0, 5)
    end = float(flight.time_s[-1])
    events = (
        Event(0.0, "start", "manoeuvres: paper model, rk4"),
        Event(2.0, "control", "pitch rate 0.05 rad/s"),
        Event(5.123456789, "control", "roll rate 0.1 rad/s"),  # between two samples
        Event(end, "end", "duration reached"),
    )
    return dataclasses.replace(flight, events=events)


def _write(path: Path, trajectory: Trajectory, **overrides: Any) -> Path:
    arguments: dict[str, Any] = {
        **ORIGIN,
        "metadata": CALLER_METADATA,
        "attachment_name": SCENARIO_NAME,
        "attachment_text": SCENARIO_TEXT,
        **overrides,
    }
    write_log(path, trajectory, **arguments)
    return path


@pytest.fixture(scope="module")
def log_path(trajectory: Trajectory, tmp_path_factory: pytest.TempPathFactory) -> Path:
    return _write(tmp_path_factory.mktemp("log") / "flight.mcap", trajectory)


@pytest.fixture(scope="module")
def flight(log_path: Path) -> LoggedFlight:
    return read_log(log_path)


def _decoder(schema: Schema) -> Callable[[bytes], Any]:
    """Decodes a message of ``schema``: JSON, or protobuf by the protobuf library from the schema's descriptors."""
    if schema.encoding == "jsonschema":
        return json.loads
    assert schema.encoding == "protobuf"
    pool = descriptor_pool.DescriptorPool()
    for file in descriptor_pb2.FileDescriptorSet.FromString(schema.data).file:
        pool.Add(file)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(schema.name)).FromString


def _raw_messages(path: Path, topic: str) -> list[tuple[int, int, Any]]:
    """(log time, publish time, decoded message) of every message on ``topic``, read with mcap's own reader."""
    with path.open("rb") as stream:
        reader = make_reader(stream, validate_crcs=True)
        return [
            (m.log_time, m.publish_time, _decoder(schema)(m.data))
            for schema, _, m in reader.iter_messages(topics=[topic])
        ]


def _fields(message: Any) -> dict[str, Any]:
    """A protobuf message's fields by name, in the order of its descriptor."""
    return {field.name: getattr(message, field.name) for field in message.DESCRIPTOR.fields}


def _expected_logged_name(name: str) -> str:
    return re.sub(r"_rad(ps)?$", lambda match: "_deg" + (match[1] or ""), name)


def _expected_ns(time_s: float) -> int:
    return round(time_s * 1e9)


# --- what is in the file --------------------------------------------------------------------------------


def test_channels_schemas_and_message_counts(log_path: Path, trajectory: Trajectory) -> None:
    with log_path.open("rb") as stream:
        summary = make_reader(stream).get_summary()
    assert summary is not None
    assert summary.statistics is not None
    channels = {channel.topic: channel for channel in summary.channels.values()}
    counts = {summary.channels[i].topic: n for i, n in summary.statistics.channel_message_counts.items()}
    n = len(trajectory)
    assert counts == {STATE_TOPIC: n, "/tf": n, "/gps": n, "/events": len(trajectory.events)}
    schemas = {topic: summary.schemas[channel.schema_id] for topic, channel in channels.items()}
    assert {topic: schema.name for topic, schema in schemas.items()} == {
        STATE_TOPIC: "flightsim.AircraftState",
        "/tf": "foxglove.FrameTransform",
        "/gps": "foxglove.LocationFix",
        "/events": "foxglove.Log",
    }
    assert {topic: channel.message_encoding for topic, channel in channels.items()} == {
        STATE_TOPIC: "protobuf",
        "/tf": "protobuf",
        "/gps": "protobuf",
        "/events": "json",
    }
    assert {topic: schema.encoding for topic, schema in schemas.items()} == {
        STATE_TOPIC: "protobuf",
        "/tf": "protobuf",
        "/gps": "protobuf",
        "/events": "jsonschema",
    }
    assert summary.statistics.message_start_time == 0
    assert summary.statistics.message_end_time == _expected_ns(float(trajectory.time_s[-1]))
    assert len(summary.chunk_indexes) >= 1
    assert {index.compression for index in summary.chunk_indexes} == {"zstd"}
    assert all(index.message_index_offsets for index in summary.chunk_indexes)  # indexed by channel


def test_log_and_publish_times_are_simulated_time(log_path: Path, trajectory: Trajectory) -> None:
    for topic in (STATE_TOPIC, "/tf", "/gps"):
        messages = _raw_messages(log_path, topic)
        assert [log for log, _, _ in messages] == [_expected_ns(t) for t in trajectory.time_s.tolist()], topic
        assert all(log == publish for log, publish, _ in messages), topic
    for topic in ("/tf", "/gps"):
        for log_time, _, message in _raw_messages(log_path, topic):
            assert (message.timestamp.seconds, message.timestamp.nanos) == (log_time // 10**9, log_time % 10**9)


def test_state_messages_show_every_column_angles_in_degrees(log_path: Path, trajectory: Trajectory) -> None:
    messages = [message for _, _, message in _raw_messages(log_path, STATE_TOPIC)]
    expected_keys = [_expected_logged_name(name) for name in COLUMN_NAMES]
    assert "pitch_deg" in expected_keys
    assert "roll_rate_degps" in expected_keys
    assert len(messages) == len(trajectory)
    for index, message in enumerate(messages):
        fields = _fields(message)
        assert list(fields) == expected_keys
        for name in COLUMN_NAMES:
            value = trajectory[name][index]
            if name.endswith(("_rad", "_radps")):
                assert fields[_expected_logged_name(name)] == pytest.approx(math.degrees(value), rel=1e-15)
            else:
                assert fields[name] == value  # a double: the same float back
    assert max(abs(m.bank_deg) for m in messages) > 10.0  # the roll really is logged in degrees


def test_state_messages_and_the_trajectory_attachment_agree(log_path: Path, flight: LoggedFlight) -> None:
    """read_log reads the attachment; Foxglove the messages: the same values, bit for bit."""
    messages = [_fields(message) for _, _, message in _raw_messages(log_path, STATE_TOPIC)]
    for column in mcap_log.LOGGED_COLUMNS:
        logged = np.array([message[column.logged_name] for message in messages])
        back = flight.trajectory[column.name]
        np.testing.assert_array_equal(np.radians(logged) if column.in_degrees else logged, back, err_msg=column.name)


def test_every_state_message_has_every_field_at_the_same_place(log_path: Path) -> None:
    with log_path.open("rb") as stream:
        data = [m.data for _, _, m in make_reader(stream).iter_messages(topics=[STATE_TOPIC])]
    keys = [1 << 3 | 1 if number < 16 else None for number in range(1, len(COLUMNS) + 1)]  # double: wire type 1
    width = sum(1 + 8 if number < 16 else 2 + 8 for number in range(1, len(COLUMNS) + 1))
    assert {len(raw) for raw in data} == {width}
    assert [raw[0] for raw in data[:3]] == [keys[0]] * 3


def test_state_schema_is_generated_from_the_columns(log_path: Path) -> None:
    [file] = descriptor_pb2.FileDescriptorSet.FromString(mcap_log.state_schema()).file
    assert (file.package, file.syntax) == ("flightsim", "proto3")
    [message] = file.message_type
    assert message.name == "AircraftState"
    assert [field.name for field in message.field] == [_expected_logged_name(name) for name, _, _ in COLUMNS]
    assert [field.number for field in message.field] == list(range(1, len(COLUMNS) + 1))
    assert {field.type for field in message.field} == {descriptor_pb2.FieldDescriptorProto.TYPE_DOUBLE}
    comments = {tuple(location.path): location.leading_comments for location in file.source_code_info.location}
    for index, (_, unit, description) in enumerate(COLUMNS):
        logged_unit = {"rad": "deg", "rad/s": "deg/s"}.get(unit, unit)
        assert comments[(4, 0, 2, index)] == f" {description} ({logged_unit})"
    with log_path.open("rb") as stream:
        summary = make_reader(stream).get_summary()
    assert summary is not None
    stored = {s.name: s.data for s in summary.schemas.values()}
    assert stored["flightsim.AircraftState"] == mcap_log.state_schema()


@pytest.mark.parametrize(
    ("name", "unit", "logged_name", "logged_unit", "in_degrees"),
    [
        ("pitch_rad", "rad", "pitch_deg", "deg", True),
        ("roll_rate_radps", "rad/s", "roll_rate_degps", "deg/s", True),
        ("radius_m", "m", "radius_m", "m", False),
        ("thrust_n", "N", "thrust_n", "N", False),
    ],
)
def test_logged_column_names_and_units(
    name: str, unit: str, logged_name: str, logged_unit: str, in_degrees: bool
) -> None:
    column = mcap_log.logged_column(name, unit, "meaning")
    assert (column.logged_name, column.unit, column.in_degrees) == (logged_name, logged_unit, in_degrees)


def test_foxglove_schemas_have_foxglove_field_names(log_path: Path) -> None:
    with log_path.open("rb") as stream:
        summary = make_reader(stream).get_summary()
    assert summary is not None
    stored = {s.name: s.data for s in summary.schemas.values()}
    assert stored["foxglove.FrameTransform"] == FrameTransform.get_schema().data  # Foxglove's SDK's own
    assert stored["foxglove.LocationFix"] == LocationFix.get_schema().data
    schema = json.loads(stored["foxglove.Log"])
    fields = ["timestamp", "level", "message", "name", "file", "line"]
    assert schema["title"] == "foxglove.Log"
    assert list(schema["properties"]) == fields
    assert schema["required"] == fields
    timestamp = schema["properties"]["timestamp"]["properties"]
    assert {key: value["type"] for key, value in timestamp.items()} == {"sec": "integer", "nsec": "integer"}
    levels = schema["properties"]["level"]["oneOf"]
    assert {level["title"]: level["const"] for level in levels}["WARNING"] == 3


def test_tf_is_the_aircraft_pose_in_the_world(log_path: Path, trajectory: Trajectory) -> None:
    messages = [message for _, _, message in _raw_messages(log_path, "/tf")]
    assert {(m.parent_frame_id, m.child_frame_id) for m in messages} == {("world", "aircraft")}
    for index, message in enumerate(messages):
        translation = message.translation
        assert (translation.x, translation.y, translation.z) == (
            trajectory["east_m"][index],
            trajectory["north_m"][index],
            trajectory["altitude_m"][index],
        )
        q = message.rotation
        assert math.isclose(q.x**2 + q.y**2 + q.z**2 + q.w**2, 1.0, rel_tol=1e-14)
        body_x = _rotation_matrix(q.x, q.y, q.z, q.w)[:, 0]
        pitch, heading = trajectory["pitch_rad"][index], trajectory["heading_rad"][index]
        expected = [math.cos(pitch) * math.sin(heading), math.cos(pitch) * math.cos(heading), math.sin(pitch)]
        np.testing.assert_allclose(body_x, expected, atol=1e-12)


def _rotation_matrix(x: float, y: float, z: float, w: float) -> np.ndarray:
    """Columns: the body x, y, z axes in the world frame, from a unit quaternion (Hamilton convention)."""
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


ANGLES = [(h, p, b) for h in (0.0, 0.7, 2.0, 4.5) for p in (-0.4, 0.0, 0.3) for b in (-0.8, 0.0, 0.25, 1.2)]


@pytest.mark.parametrize(("heading", "pitch", "bank"), ANGLES)
def test_body_quaternion_axes(heading: float, pitch: float, bank: float) -> None:
    q = mcap_log.body_quaternion(np.array([heading]), np.array([pitch]), np.array([bank]))
    x, y, z, w = (float(component[0]) for component in q)
    assert math.isclose(x * x + y * y + z * z + w * w, 1.0, rel_tol=1e-14)
    axes = _rotation_matrix(x, y, z, w)
    forward, left, up = axes[:, 0], axes[:, 1], axes[:, 2]
    cp = math.cos(pitch)
    np.testing.assert_allclose(forward, [cp * math.sin(heading), cp * math.cos(heading), math.sin(pitch)], atol=1e-14)
    right = -left
    # Banking rotates about the nose: a positive bank drops the right wing (by sin(bank) when level) ...
    assert right[2] == pytest.approx(-math.sin(bank) * cp, abs=1e-14)
    if bank != 0.0:
        assert np.sign(right[2]) == -np.sign(bank)
    # ... and at zero bank the wings are level, the left wing pointing left of the heading, the top up.
    if bank == 0.0:
        np.testing.assert_allclose(left, [-math.cos(heading), math.sin(heading), 0.0], atol=1e-14)
    assert up[2] == pytest.approx(math.cos(pitch) * math.cos(bank), abs=1e-14)


def test_body_quaternion_known_values() -> None:
    east = mcap_log.body_quaternion(np.array([math.pi / 2]), np.array([0.0]), np.array([0.0]))
    np.testing.assert_allclose(np.ravel(east), [0.0, 0.0, 0.0, 1.0], atol=1e-16)  # body axes = ENU axes
    north = mcap_log.body_quaternion(np.array([0.0]), np.array([0.0]), np.array([0.0]))
    half = math.sqrt(0.5)
    np.testing.assert_allclose(np.ravel(north), [0.0, 0.0, half, half], atol=1e-16)  # +90 deg about up


def _offset_trajectory(east_m: float, north_m: float, up_m: float) -> Trajectory:
    columns = {name: np.zeros(2) for name in COLUMN_NAMES}
    columns["time_s"] = np.array([0.0, 1.0])
    columns["east_m"] = np.array([0.0, east_m])
    columns["north_m"] = np.array([0.0, north_m])
    columns["altitude_m"] = np.array([0.0, up_m])
    return Trajectory(columns)


def test_gps_north_and_east_offsets(tmp_path: Path) -> None:
    latitude = 64.0
    origin = {"origin_latitude_deg": latitude, "origin_longitude_deg": 10.0, "origin_altitude_m": 100.0}
    phi = math.radians(latitude)
    w = math.sqrt(1 - WGS84_E2 * math.sin(phi) ** 2)
    meridian_radius_m = WGS84_A_M * (1 - WGS84_E2) / w**3  # M, Torge & Mueller, Geodesy, eq. 6.32
    normal_radius_m = WGS84_A_M / w  # N, eq. 6.33
    m, n = meridian_radius_m + origin["origin_altitude_m"], normal_radius_m + origin["origin_altitude_m"]
    d = 1000.0  # m
    # Along the tangent plane: north, latitude grows by d / M; east, longitude by d / (N cos(lat)), and a
    # straight line east leaves the parallel towards the equator by d^2 tan(lat) / (2 N) (second order).
    cases = {
        "north": ((0.0, d, 0.0), (math.degrees(d / m), 0.0)),
        "east": (
            (d, 0.0, 0.0),
            (-math.degrees(d * d * math.tan(phi) / (2 * n * m)), math.degrees(d / (n * math.cos(phi)))),
        ),
    }
    for name, (enu, (d_latitude, d_longitude)) in cases.items():
        path = tmp_path / f"{name}.mcap"
        write_log(path, _offset_trajectory(*enu), **origin, metadata={})
        start, moved = (message for _, _, message in _raw_messages(path, "/gps"))
        # the origin itself, to the precision of pymap3d's round trip through ECEF (1e-12 deg: 0.1 um)
        assert (start.latitude, start.longitude) == pytest.approx((latitude, 10.0), abs=1e-12)
        assert start.altitude == pytest.approx(100.0, abs=1e-6)
        assert moved.latitude - latitude == pytest.approx(d_latitude, abs=1e-7)  # 1e-7 deg: 1 cm
        assert moved.longitude - 10.0 == pytest.approx(d_longitude, abs=1e-7)
        expected = pymap3d.enu2geodetic(*enu, latitude, 10.0, 100.0, deg=True)
        assert (moved.latitude, moved.longitude, moved.altitude) == pytest.approx(expected, rel=1e-15)
        assert moved.altitude == pytest.approx(100.0 + 1000.0**2 / (2 * 6.39e6), abs=0.005)  # tangent plane
        assert list(moved.position_covariance) == [0.0] * 9
        assert moved.position_covariance_type == 0
        assert moved.frame_id == "aircraft"
    assert cases["north"][1][0] == pytest.approx(0.00898, abs=2e-5)  # the figure in the issue


def test_gps_follows_the_flight(log_path: Path, trajectory: Trajectory) -> None:
    fixes = [message for _, _, message in _raw_messages(log_path, "/gps")]
    expected = pymap3d.enu2geodetic(
        trajectory["east_m"],
        trajectory["north_m"],
        trajectory["altitude_m"],
        ORIGIN["origin_latitude_deg"],
        ORIGIN["origin_longitude_deg"],
        ORIGIN["origin_altitude_m"],
    )
    logged = [[getattr(fix, key) for fix in fixes] for key in ("latitude", "longitude", "altitude")]
    for values, reference in zip(logged, expected, strict=True):
        np.testing.assert_array_equal(values, reference)


def test_events_are_foxglove_logs(log_path: Path, trajectory: Trajectory) -> None:
    messages = _raw_messages(log_path, "/events")
    assert len(messages) == len(trajectory.events)
    for (log_time, _, message), event in zip(messages, trajectory.events, strict=True):
        assert log_time == _expected_ns(event.time_s)
        assert message == {
            "timestamp": {"sec": log_time // 10**9, "nsec": log_time % 10**9},
            "level": 2,
            "message": f"[{event.kind}] {event.text}",
            "name": "flightsim",
            "file": "",
            "line": 0,
        }


@pytest.mark.parametrize(
    ("kind", "level"), [("start", 2), ("control", 2), ("end", 2), ("ground_contact", 3), ("interrupted", 3)]
)
def test_event_levels(tmp_path: Path, kind: str, level: int) -> None:
    flight = dataclasses.replace(_offset_trajectory(0.0, 0.0, 0.0), events=(Event(0.5, kind, "text"),))
    path = _write(tmp_path / "events.mcap", flight)
    [(_, _, message)] = _raw_messages(path, "/events")
    assert message["level"] == level
    assert read_log(path).events == (Event(0.5, kind, "text"),)


def test_attachment_and_metadata_records(log_path: Path, trajectory: Trajectory) -> None:
    with log_path.open("rb") as stream:
        reader = make_reader(stream)
        attachment, columns = list(reader.iter_attachments())
        [metadata] = list(reader.iter_metadata())
    assert (attachment.name, attachment.media_type) == (SCENARIO_NAME, "application/yaml")
    assert (attachment.create_time, attachment.log_time) == (0, 0)
    assert attachment.data == SCENARIO_TEXT.encode("utf-8")
    assert (columns.name, columns.media_type) == ("flightsim-trajectory.npy.zst", "application/zstd")
    assert (columns.create_time, columns.log_time) == (0, 0)
    record = np.load(io.BytesIO(zstandard.ZstdDecompressor().decompress(columns.data)), allow_pickle=False)
    assert record.dtype.names == tuple(_expected_logged_name(name) for name in COLUMN_NAMES)
    np.testing.assert_array_equal(record["time_s"], trajectory.time_s)
    np.testing.assert_array_equal(record["bank_deg"], np.degrees(trajectory["bank_rad"]))
    assert metadata.name == "flightsim"
    assert list(metadata.metadata) == sorted(metadata.metadata)  # the SDK writes a map in key order
    assert metadata.metadata == {
        **CALLER_METADATA,
        "log_format": "flightsim-mcap 2",
        "flightsim_version": metadata.metadata["flightsim_version"],
        "python_version": metadata.metadata["python_version"],
        "numpy_version": np.__version__,
        "foxglove_sdk_version": version("foxglove-sdk"),
        "protobuf_version": version("protobuf"),
        "zstandard_version": version("zstandard"),
        "pymap3d_version": version("pymap3d"),
        "origin_latitude_deg": "64.0",
        "origin_longitude_deg": "-21.9",
        "origin_altitude_m": "30.0",
        "samples": str(len(trajectory)),
        "events": "4",
    }
    assert re.fullmatch(r"3\.\d+\.\d+.*", metadata.metadata["python_version"])


def test_writer_entries_replace_callers_of_the_same_name(tmp_path: Path, trajectory: Trajectory) -> None:
    caller = {"scenario": "x", "foxglove_sdk_version": "stale", "termination": "duration"}
    path = _write(tmp_path / "clash.mcap", trajectory, metadata=caller)
    record = read_log(path).metadata["flightsim"]
    assert record["foxglove_sdk_version"] == version("foxglove-sdk")
    assert (record["scenario"], record["termination"]) == ("x", "duration")


def test_the_trajectory_attachment_name_is_reserved(tmp_path: Path, trajectory: Trajectory) -> None:
    with pytest.raises(ValueError, match="the log's own"):
        _write(tmp_path / "clash.mcap", trajectory, attachment_name=TRAJECTORY_ATTACHMENT)
    assert list(tmp_path.iterdir()) == []


def test_a_scenario_file_of_the_trajectory_attachments_name_is_attached_with_yaml_added(tmp_path: Path) -> None:
    # `flightsim run flightsim-trajectory.npy.zst` flew, then write_log refused the name: a traceback, exit 1
    scenario = tmp_path / TRAJECTORY_ATTACHMENT
    scenario.write_text(MINIMAL_SCENARIO.replace("duration: 10 s", "duration: 0.1 s"), encoding="utf-8")
    result = invoke("run", scenario, "-o", tmp_path / "out", "--no-plot", "-q")
    assert result.exit_code == 0, describe(result)
    flight = read_log(tmp_path / "out" / "minimal.mcap")
    assert flight.attachments == {f"{TRAJECTORY_ATTACHMENT}.yaml": scenario.read_bytes()}
    assert flight.trajectory.time_s[-1] == pytest.approx(0.1)


def test_log_without_attachment(tmp_path: Path, trajectory: Trajectory) -> None:
    path = _write(tmp_path / "bare.mcap", trajectory, attachment_name=None, attachment_text=None)
    assert read_log(path).attachments == {}


@pytest.mark.parametrize(
    ("overrides", "error", "message"),
    [
        ({"attachment_text": None}, ValueError, "given together"),
        ({"metadata": {"dt_s": 0.01}}, TypeError, "str to str"),
        ({"origin_latitude_deg": 91.0}, ValueError, "latitude"),
        ({"origin_altitude_m": math.nan}, ValueError, "altitude"),
    ],
)
def test_writer_rejects_bad_arguments(
    tmp_path: Path, trajectory: Trajectory, overrides: dict[str, Any], error: type[Exception], message: str
) -> None:
    with pytest.raises(error, match=message):
        _write(tmp_path / "bad.mcap", trajectory, **overrides)
    assert list(tmp_path.iterdir()) == []


def test_writer_rejects_times_it_cannot_log(tmp_path: Path) -> None:
    backwards = _offset_trajectory(0.0, 0.0, 0.0)
    backwards.columns["time_s"][:] = [1.0, 0.5]
    with pytest.raises(ValueError, match="must not decrease"):
        _write(tmp_path / "a.mcap", backwards)
    with pytest.raises(ValueError, match="no samples"):
        _write(tmp_path / "b.mcap", Trajectory({name: np.zeros(0) for name in COLUMN_NAMES}))
    bad_event = dataclasses.replace(_offset_trajectory(0.0, 0.0, 0.0), events=(Event(0.1, "[x]", "y"),))
    with pytest.raises(ValueError, match="event kind"):
        _write(tmp_path / "c.mcap", bad_event)
    assert list(tmp_path.iterdir()) == []


# --- reading back -----------------------------------------------------------------------------------------


def test_round_trip_of_every_column(flight: LoggedFlight, trajectory: Trajectory) -> None:
    assert list(flight.trajectory.columns) == list(COLUMN_NAMES)
    assert len(flight.trajectory) == len(trajectory)
    for name in COLUMN_NAMES:
        back, original = flight.trajectory[name], trajectory[name]
        assert back.dtype == np.float64
        np.testing.assert_allclose(back, original, rtol=1e-12, atol=0, err_msg=name)
        if not name.endswith(("_rad", "_radps")):
            np.testing.assert_array_equal(back, original, err_msg=name)  # no conversion: exact


def test_round_trip_of_events_metadata_and_attachments(flight: LoggedFlight, trajectory: Trajectory) -> None:
    assert flight.trajectory.events == flight.events
    assert [(e.kind, e.text) for e in flight.events] == [(e.kind, e.text) for e in trajectory.events]
    for back, original in zip(flight.events, trajectory.events, strict=True):
        assert back.time_s == pytest.approx(original.time_s, abs=0.5e-9)  # logged to the nanosecond
    assert flight.attachments == {SCENARIO_NAME: SCENARIO_TEXT.encode("utf-8")}
    assert set(flight.metadata) == {"flightsim"}
    assert flight.metadata["flightsim"]["scenario"] == "manoeuvres"


def test_non_finite_values_are_kept(tmp_path: Path) -> None:
    flight = _offset_trajectory(0.0, 0.0, 0.0)
    flight.columns["load_factor"][:] = [math.nan, -math.inf]
    flight.columns["pitch_rate_radps"][:] = [-0.0, 0.0]
    path = _write(tmp_path / "nan.mcap", flight)
    first, second = (message for _, _, message in _raw_messages(path, STATE_TOPIC))
    assert math.isnan(first.load_factor)
    assert second.load_factor == -math.inf
    assert math.copysign(1.0, first.pitch_rate_degps) == -1.0  # -0.0 keeps its sign
    back = read_log(path).trajectory
    assert math.isnan(back["load_factor"][0])
    assert back["load_factor"][1] == -math.inf
    assert math.copysign(1.0, back["pitch_rate_radps"][0]) == -1.0


def _copy_log(
    source: Path,
    path: Path,
    *,
    summary: bool,
    keep: Callable[[str, int], bool] = lambda _topic, _number: True,
    data: Callable[[str, bytes], bytes] = lambda _topic, data: data,
) -> Path:
    """Copy the log ``source`` record by record with mcap's own writer, with or without a summary.

    ``keep(topic, number)`` says whether the ``number``-th message of ``topic`` is copied, ``data(topic, data)``
    what it holds in the copy.
    """
    no_summary = {
        "index_types": IndexType.NONE,
        "repeat_channels": False,
        "repeat_schemas": False,
        "use_statistics": False,
        "use_summary_offsets": False,
    }
    schemas: dict[int, int] = {}
    channels: dict[int, tuple[int, str]] = {}
    counts: dict[str, int] = {}
    with source.open("rb") as original, path.open("wb") as stream:
        writer = Writer(stream, **({} if summary else no_summary))
        writer.start()
        for record in StreamReader(original).records:
            if isinstance(record, Schema):
                schemas[record.id] = writer.register_schema(record.name, record.encoding, record.data)
            elif isinstance(record, Channel):
                channel_id = writer.register_channel(record.topic, record.message_encoding, schemas[record.schema_id])
                channels[record.id] = (channel_id, record.topic)
            elif isinstance(record, Message):
                channel_id, topic = channels[record.channel_id]
                counts[topic] = counts.get(topic, -1) + 1
                if keep(topic, counts[topic]):
                    message = data(topic, record.data)
                    writer.add_message(channel_id, record.log_time, message, record.publish_time, record.sequence)
            elif isinstance(record, Attachment):
                writer.add_attachment(record.create_time, record.log_time, record.name, record.media_type, record.data)
            elif isinstance(record, Metadata):
                writer.add_metadata(record.name, record.metadata)
        writer.finish()
    return path


def test_log_without_summary_is_read_as_a_stream(tmp_path: Path, log_path: Path, flight: LoggedFlight) -> None:
    path = _copy_log(log_path, tmp_path / "stream.mcap", summary=False)
    with path.open("rb") as stream:
        assert make_reader(stream).get_summary() is None
    streamed = read_log(path)
    for name in COLUMN_NAMES:
        np.testing.assert_array_equal(streamed.trajectory[name], flight.trajectory[name], err_msg=name)
    assert streamed.events == flight.events
    assert streamed.metadata == flight.metadata
    assert streamed.attachments == flight.attachments


def test_same_inputs_give_the_same_bytes(tmp_path: Path, trajectory: Trajectory, log_path: Path) -> None:
    time.sleep(0.01)  # a wall-clock time in the file would now differ
    again = _write(tmp_path / "again.mcap", trajectory)
    assert again.read_bytes() == log_path.read_bytes()


def test_block_size_does_not_change_the_bytes(
    tmp_path: Path, trajectory: Trajectory, log_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(mcap_log, "BLOCK_SAMPLES", 7)  # events fall in many different blocks
    assert _write(tmp_path / "blocks.mcap", trajectory).read_bytes() == log_path.read_bytes()


def test_interrupted_write_keeps_the_earlier_log(
    tmp_path: Path, trajectory: Trajectory, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = _write(tmp_path / "flight.mcap", trajectory)
    good = path.read_bytes()
    calls = 0
    location_fixes = mcap_log.fox.location_fixes

    def interrupted(*args: Any) -> list[bytes]:
        nonlocal calls
        calls += 1
        if calls == 60:  # mid-way through the messages, after the first chunk went out
            raise KeyboardInterrupt
        return location_fixes(*args)

    monkeypatch.setattr(mcap_log, "BLOCK_SAMPLES", 4)
    monkeypatch.setattr(mcap_log.fox, "location_fixes", interrupted)
    longer = dataclasses.replace(trajectory, events=())
    with pytest.raises(KeyboardInterrupt):
        _write(path, longer, metadata={"scenario": "second"})
    assert calls == 60
    assert path.read_bytes() == good
    assert [p.name for p in tmp_path.iterdir()] == ["flight.mcap"]  # no temporary file left


def test_a_failed_write_raises_its_error_once(
    trajectory: Trajectory, capfd: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """/dev/full refuses every write (ENOSPC): the error comes out of write_log, and the SDK prints nothing."""
    if not Path("/dev/full").exists():
        pytest.skip("no /dev/full on this system")
    monkeypatch.setattr(mcap_log, "BLOCK_SAMPLES", 16)
    with pytest.raises(OSError, match="No space left") as caught:
        _write(Path("/dev/full"), trajectory)
    assert caught.value.errno == 28
    assert capfd.readouterr() == ("", "")


# --- errors ---------------------------------------------------------------------------------------------


def _log_without_state(path: Path) -> Path:
    with path.open("wb") as stream:
        writer = Writer(stream)
        writer.start()
        channel = writer.register_channel("/other", "json", writer.register_schema("x", "jsonschema", b"{}"))
        writer.add_message(channel, log_time=0, data=b"{}", publish_time=0)
        writer.finish()
    return path


def _log_of_another_tool(path: Path) -> Path:
    """An MCAP log of another tool that has a channel /aircraft/state: no flightsim metadata, no attachment."""
    with path.open("wb") as stream:
        writer = Writer(stream)
        writer.start("other-tool", "")
        channel = writer.register_channel(STATE_TOPIC, "json", writer.register_schema("x", "jsonschema", b"{}"))
        writer.add_message(channel, log_time=0, data=b'{"a": 1}', publish_time=0)
        writer.finish()
    return path


def _log_of_format_1(path: Path) -> Path:
    """A log as flightsim wrote it before format 2: JSON state messages, no trajectory attachment."""
    with path.open("wb") as stream:
        writer = Writer(stream)
        writer.start()
        channel = writer.register_channel(STATE_TOPIC, "json", writer.register_schema("x", "jsonschema", b"{}"))
        writer.add_message(channel, log_time=0, data=b'{"time_s": 0.0}', publish_time=0)
        writer.add_metadata("flightsim", {"log_format": "flightsim-mcap 1"})
        writer.finish()
    return path


def _log_with(log: Path, path: Path, name: str, media_type: str, data: bytes) -> Path:
    """``log`` with its trajectory attachment replaced by ``(name, media_type, data)``."""
    with log.open("rb") as original, path.open("wb") as stream:
        writer = Writer(stream)
        writer.start()
        for record in StreamReader(original).records:
            if isinstance(record, Attachment) and record.name == TRAJECTORY_ATTACHMENT:
                writer.add_attachment(0, 0, name, media_type, data)
            elif isinstance(record, Metadata):
                writer.add_metadata(record.name, record.metadata)
        channel = writer.register_channel(STATE_TOPIC, "protobuf", writer.register_schema("x", "protobuf", b""))
        writer.add_message(channel, log_time=0, data=b"", publish_time=0)
        writer.finish()
    return path


def _npy(record: np.ndarray) -> bytes:
    npy = io.BytesIO()
    np.lib.format.write_array(npy, record, allow_pickle=False)
    return zstandard.ZstdCompressor().compress(npy.getvalue())


def _file(path: Path, data: bytes) -> Path:
    path.write_bytes(data)
    return path


def _flip_byte(source: Path, path: Path, fraction: float) -> Path:
    data = bytearray(source.read_bytes())
    data[int(len(data) * fraction)] ^= 0x55
    return _file(path, bytes(data))


# name: (make the file from (tmp_path, a good log), what the error says)
BROKEN_LOGS: dict[str, tuple[Callable[[Path, Path], Path], str]] = {
    "missing": (lambda tmp, _log: tmp / "missing.mcap", "no such file"),
    "directory": (lambda tmp, _log: tmp, "is a directory"),
    "empty": (lambda tmp, _log: _file(tmp / "empty.mcap", b""), "empty file"),
    "yaml": (lambda tmp, _log: _file(tmp / "s.mcap", b"name: x\n"), "not an MCAP file"),
    "half": (lambda tmp, log: _file(tmp / "half.mcap", log.read_bytes()[: log.stat().st_size // 2]), "truncated MCAP"),
    "in-magic": (lambda tmp, log: _file(tmp / "m.mcap", log.read_bytes()[:5]), "truncated MCAP"),
    "no-footer": (lambda tmp, log: _file(tmp / "f.mcap", log.read_bytes()[:-9]), "truncated MCAP"),
    "flipped-data": (
        lambda tmp, log: _flip_byte(log, tmp / "d.mcap", 0.4),
        "corrupt MCAP file: the data section's CRC",
    ),
    "flipped-summary": (lambda tmp, log: _flip_byte(log, tmp / "s.mcap", 0.995), "corrupt MCAP file: the summary"),
    "no-state": (lambda tmp, _log: _log_without_state(tmp / "other.mcap"), "no /aircraft/state channel"),
    # it read "written in the log format 'of an early flightsim'": every flightsim log has its metadata record
    "another-tool": (
        lambda tmp, _log: _log_of_another_tool(tmp / "other-tool.mcap"),
        "no flightsim metadata and no flightsim-trajectory.npy.zst attachment: not a flightsim log (another tool's "
        "/aircraft/state?)",
    ),
    "format-1": (
        lambda tmp, _log: _log_of_format_1(tmp / "old.mcap"),
        "written in the log format 'flightsim-mcap 1', which this flightsim ('flightsim-mcap 2') does not read: "
        "run its scenario again",
    ),
    "no-columns": (
        lambda tmp, log: _log_with(log, tmp / "c.mcap", "other.bin", "application/zstd", b""),
        "no flightsim-trajectory.npy.zst attachment (application/zstd): the log is damaged",
    ),
    "columns-not-zstd": (
        lambda tmp, log: _log_with(log, tmp / "z.mcap", TRAJECTORY_ATTACHMENT, "application/zstd", b"not zstd"),
        "flightsim-trajectory.npy.zst is damaged",
    ),
    "columns-not-npy": (
        lambda tmp, log: _log_with(
            log, tmp / "n.mcap", TRAJECTORY_ATTACHMENT, "application/zstd", zstandard.ZstdCompressor().compress(b"x")
        ),
        "flightsim-trajectory.npy.zst is damaged",
    ),
    "columns-not-a-record": (
        lambda tmp, log: _log_with(log, tmp / "r.mcap", TRAJECTORY_ATTACHMENT, "application/zstd", _npy(np.zeros(3))),
        "flightsim-trajectory.npy.zst is not one record of columns of the same length",
    ),
    "columns-ragged": (
        lambda tmp, log: _log_with(
            log,
            tmp / "g.mcap",
            TRAJECTORY_ATTACHMENT,
            "application/zstd",
            _npy(np.zeros((), dtype=[("time_s", "<f8", (2,)), ("east_m", "<f8", (3,))])),
        ),
        "is not one record of columns of the same length",
    ),
}


@pytest.mark.parametrize("case", list(BROKEN_LOGS))
def test_unreadable_logs_give_a_log_error(tmp_path: Path, log_path: Path, case: str) -> None:
    make, message = BROKEN_LOGS[case]
    path = make(tmp_path, log_path)
    with pytest.raises(LogError) as caught:
        read_log(path)
    assert str(caught.value).startswith(f"{path}: ")
    assert message in str(caught.value)
    assert caught.value.path == path


def test_older_log_without_a_column(tmp_path: Path, trajectory: Trajectory, monkeypatch: pytest.MonkeyPatch) -> None:
    with monkeypatch.context() as patch:
        patch.setattr(mcap_log, "LOGGED_COLUMNS", mcap_log.LOGGED_COLUMNS[:-2])
        path = _write(tmp_path / "old.mcap", trajectory)
    with pytest.raises(LogError, match=r"npy.zst lacks load_factor, density_kgpm3: the log was written by"):
        read_log(path)


def test_a_log_whose_messages_were_removed_is_refused(tmp_path: Path, log_path: Path, trajectory: Trajectory) -> None:
    path = _copy_log(log_path, tmp_path / "cut.mcap", summary=True, keep=lambda topic, n: topic != STATE_TOPIC or n)
    with pytest.raises(LogError) as caught:
        read_log(path)
    n = len(trajectory)
    assert str(caught.value) == (
        f"{path}: flightsim-trajectory.npy.zst holds {n} samples but /aircraft/state {n - 1} messages: "
        "the log was altered after it was written"
    )


def test_an_event_that_is_not_json_is_named(tmp_path: Path, log_path: Path) -> None:
    path = _copy_log(
        log_path, tmp_path / "event.mcap", summary=True, data=lambda topic, data: b"{[" * (topic == "/events") or data
    )
    with pytest.raises(LogError, match=r"/events: message 0 \(t = 0 s\) is not valid JSON"):
        read_log(path)


def test_a_damaged_log_never_escapes_as_another_error(tmp_path: Path, log_path: Path) -> None:
    data = log_path.read_bytes()
    path = tmp_path / "damaged.mcap"
    rng = np.random.default_rng(7)
    cuts = [*range(0, 200, 7), *rng.integers(0, len(data), 60).tolist(), len(data) - 1]
    for cut in cuts:
        path.write_bytes(data[:cut])
        with pytest.raises(LogError):
            read_log(path)
    for position in rng.integers(0, len(data), 60).tolist():
        damaged = bytearray(data)
        damaged[position] ^= 0xFF
        path.write_bytes(bytes(damaged))
        with pytest.raises(LogError):
            read_log(path)


def test_foxglove_reader_accepts_the_log(log_path: Path, trajectory: Trajectory) -> None:
    report = foxglove_check(log_path)
    n, n_events = len(trajectory), len(trajectory.events)
    assert report["stream"]["counts"] == {STATE_TOPIC: n, "/tf": n, "/gps": n, "/events": n_events}
    assert report["stream"]["badJson"] == 0
    assert report["stream"]["nonMonotonic"] == 0
    assert report["indexed"]["messages"] == 3 * n + n_events
    assert report["indexed"]["statistics"] == 3 * n + n_events
    assert report["indexed"]["metadata"] == ["flightsim"]
    assert report["indexed"]["attachments"] == [SCENARIO_NAME, TRAJECTORY_ATTACHMENT]
    schemas = {channel["topic"]: channel["schema"] for channel in report["stream"]["channels"]}
    assert schemas["/tf"] == "foxglove.FrameTransform"


def test_foxglove_decodes_every_message_to_the_logged_values(log_path: Path, trajectory: Trajectory) -> None:
    """protobufjs (Foxglove's protobuf decoder), fed the log's own schemas, reads back what the trajectory holds."""
    topics = foxglove_decode(log_path)
    states = topics[STATE_TOPIC]
    assert len(states) == len(trajectory)
    for name, unit, _ in COLUMNS:
        logged = mcap_log.logged_column(name, unit, "")
        decoded = np.array([state[logged.logged_name] for state in states], dtype=float)
        expected = np.degrees(trajectory[name]) if logged.in_degrees else trajectory[name]
        np.testing.assert_array_equal(decoded, expected, err_msg=name)
    tf, gps = topics["/tf"], topics["/gps"]
    np.testing.assert_array_equal([m["translation"]["z"] for m in tf], trajectory["altitude_m"])
    assert {m["parent_frame_id"] for m in tf} == {"world"}
    assert {m["child_frame_id"] for m in tf} == {"aircraft"}
    norms = [math.hypot(*(m["rotation"][k] for k in "xyzw")) for m in tf]
    assert max(abs(n - 1.0) for n in norms) < 1e-12
    times = [m["timestamp"]["seconds"] + m["timestamp"]["nanos"] * 1e-9 for m in gps]
    np.testing.assert_allclose(times, trajectory.time_s, rtol=0, atol=1e-9)
    assert gps[0]["latitude"] == pytest.approx(ORIGIN["origin_latitude_deg"], abs=1e-6)
    assert [m["message"] for m in topics["/events"]] == [f"[{e.kind}] {e.text}" for e in trajectory.events]


def test_log_error_is_an_exception_with_file_and_message() -> None:
    error = LogError(Path("a/b.mcap"), "not an MCAP file")
    assert isinstance(error, Exception)
    assert str(error) == "a/b.mcap: not an MCAP file"
    assert (error.path, error.message) == (Path("a/b.mcap"), "not an MCAP file")


def test_each_event_comes_just_before_the_first_sample_at_or_after_it(tmp_path: Path) -> None:
    """In the file's order (not only by log time): before the first sample, between two, at one, after the last.

    The samples span two of the writer's blocks, and an event falls on the first sample of the second.
    """
    times = np.arange(mcap_log.BLOCK_SAMPLES + 10) * 0.01
    at_edge = times[mcap_log.BLOCK_SAMPLES]
    events = [(0.0, "start"), (0.015, "control"), (at_edge, "control"), (0.03, "control"), (times[-1] + 1, "end")]
    trajectory = flat_trajectory(times, [Event(t, kind, "text") for t, kind in events])
    path = write_trajectory_log(tmp_path / "e.mcap", trajectory)
    with path.open("rb") as stream:
        messages = make_reader(stream).iter_messages(log_time_order=False)
        order = [(m.log_time, channel.topic) for _, channel, m in messages if channel.topic != "/tf"]
    pending = sorted(_expected_ns(t) for t, _ in events)
    expected = []
    for sample_ns in (_expected_ns(t) for t in times):
        while pending and pending[0] <= sample_ns:
            expected.append((pending.pop(0), "/events"))
        expected += [(sample_ns, STATE_TOPIC), (sample_ns, "/gps")]
    expected += [(event_ns, "/events") for event_ns in pending]
    assert order == expected
