"""The vectorised protobuf encoder against the protobuf library: each row it builds decodes to the values it was given.

The messages are decoded with classes the protobuf library builds from descriptors written here (and, for
Foxglove's messages, from the schemas of Foxglove's SDK), so nothing of the encoder is trusted.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from foxglove.messages import FrameTransform, LocationFix
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from google.protobuf.message import Message

from flightsim_cli import foxglove_schemas as fox
from flightsim_cli import protobuf_rows as pb

EDGE_INTEGERS = [0, 1, 127, 128, 255, 16_383, 16_384, 999_999_999, 2**31, 2**35 - 1, 2**35, 2**62]


def _message_class(schema_data: bytes, name: str) -> type[Message]:
    pool = descriptor_pool.DescriptorPool()
    for file in descriptor_pb2.FileDescriptorSet.FromString(schema_data).file:
        pool.Add(file)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(name))


def _doubles_schema(fields: int) -> type[Message]:
    """``test.Doubles`` with ``double`` fields f1 ... fN numbered 1 ... N."""
    file = descriptor_pb2.FileDescriptorProto(name="test/doubles.proto", package="test", syntax="proto3")
    message = file.message_type.add(name="Doubles")
    for number in range(1, fields + 1):
        message.field.add(
            name=f"f{number}",
            number=number,
            type=descriptor_pb2.FieldDescriptorProto.TYPE_DOUBLE,
            label=descriptor_pb2.FieldDescriptorProto.LABEL_OPTIONAL,
        )
    return _message_class(descriptor_pb2.FileDescriptorSet(file=[file]).SerializeToString(), "test.Doubles")


@pytest.mark.parametrize("value", EDGE_INTEGERS)
def test_varint_of_one_value_is_protobufs(value: int) -> None:
    option = descriptor_pb2.UninterpretedOption(positive_int_value=value)  # a uint64 field, number 4
    assert pb.key(4, pb.WIRE_VARINT) + pb.varint(value) == option.SerializeToString()


def test_varints_of_many_values_are_the_scalar_encodings() -> None:
    matrix, lengths = pb.varints(np.array(EDGE_INTEGERS))
    for row, value in enumerate(EDGE_INTEGERS):
        assert bytes(matrix[row, : lengths[row]]) == pb.varint(value)
        assert not matrix[row, lengths[row] :].any()  # left-aligned, zeros after


def test_varints_refuse_negative_values() -> None:
    with pytest.raises(ValueError, match="non-negative"):
        pb.varints(np.array([1, -1]))
    with pytest.raises(ValueError, match="non-negative"):
        pb.varint(-1)


def test_double_fields_keep_every_value_bit_for_bit() -> None:
    values = np.array([0.0, -0.0, 1.5, -2.25e-300, math.inf, -math.inf, math.nan, 1e308])
    fields = [(number, np.roll(values, number)) for number in (1, 2, 15, 16, 17, 300)]  # 1- and 2-byte keys
    messages = pb.messages(pb.double_fields(fields))
    doubles = _doubles_schema(300)
    assert len(messages) == len(values)
    for row, data in enumerate(messages):
        decoded = doubles.FromString(data)
        for number, column in fields:
            got, expected = getattr(decoded, f"f{number}"), column[row]
            assert np.float64(got).tobytes() == expected.tobytes()  # the same bits: -0.0 and NaN included


def test_timestamps_are_seconds_and_nanoseconds() -> None:
    times_ns = np.array([0, 1, 999_999_999, 1_000_000_000, 5_123_456_789, 86_400 * 10**9 * 365 * 50 + 7])
    messages = pb.messages(np.zeros((len(times_ns), 0), dtype=np.uint8), pb.timestamp_field(1, pb.timestamps(times_ns)))
    transform = _message_class(FrameTransform.get_schema().data, "foxglove.FrameTransform")
    for data, time_ns in zip(messages, times_ns.tolist(), strict=True):
        stamp = transform.FromString(data).timestamp
        assert (stamp.seconds, stamp.nanos) == divmod(time_ns, 10**9)


def test_frame_transforms_decode_with_foxglove_schema() -> None:
    rng = np.random.default_rng(3)
    times_ns = np.array([0, 10_000_000, 2_500_000_000])
    translation = tuple(rng.normal(size=3) * 1e4 for _ in range(3))
    rotation = tuple(rng.normal(size=3) for _ in range(4))
    messages = fox.frame_transforms(pb.timestamps(times_ns), "world", "aircraft", translation, rotation)
    transform = _message_class(FrameTransform.get_schema().data, "foxglove.FrameTransform")
    for row, data in enumerate(messages):
        decoded = transform.FromString(data)
        assert (decoded.parent_frame_id, decoded.child_frame_id) == ("world", "aircraft")
        assert (decoded.timestamp.seconds, decoded.timestamp.nanos) == divmod(int(times_ns[row]), 10**9)
        assert [decoded.translation.x, decoded.translation.y, decoded.translation.z] == [v[row] for v in translation]
        quaternion = [decoded.rotation.x, decoded.rotation.y, decoded.rotation.z, decoded.rotation.w]
        assert quaternion == [v[row] for v in rotation]


def test_location_fixes_decode_with_foxglove_schema() -> None:
    times_ns = np.array([0, 123_456_789_012])
    latitude, longitude, altitude = np.array([64.1, -89.9]), np.array([-21.9, 179.9]), np.array([30.0, -5.5])
    messages = fox.location_fixes(pb.timestamps(times_ns), "aircraft", latitude, longitude, altitude)
    fix_class = _message_class(LocationFix.get_schema().data, "foxglove.LocationFix")
    for row, data in enumerate(messages):
        fix = fix_class.FromString(data)
        assert (fix.latitude, fix.longitude, fix.altitude) == (latitude[row], longitude[row], altitude[row])
        assert (fix.timestamp.seconds, fix.timestamp.nanos) == divmod(int(times_ns[row]), 10**9)
        assert list(fix.position_covariance) == [0.0] * 9
        assert fix.position_covariance_type == 0
        assert fix.frame_id == "aircraft"
