"""Protocol Buffers messages for many samples at once: one message per row, built by numpy, not in a Python loop.

A log holds three messages per sample (60,000 samples for ten minutes at 100 Hz); encoding them one by one
with a protobuf library costs microseconds each, more than the whole flight. These messages are all alike:
the same fields, mostly ``double`` (a key and 8 bytes, whatever the value), a few constant strings, and a
``google.protobuf.Timestamp`` whose two varints vary in length. So each field is written for all rows at
once into a byte matrix, one row per message: the fixed-width fields first, at the same offset in every
row, then the timestamp, the one field whose width varies. Fields may come in any order in the protobuf
wire format ("Message Structure", https://protobuf.dev/programming-guides/encoding/), and every field is
written, zeros included (proto3 parsers accept an explicit default value), so that the layout of a row
does not depend on its values. The tests decode the messages with the protobuf library and compare.

Wire format: a field is its key, the varint ``(field_number << 3) | wire_type``, then its value; a varint
holds 7 bits per byte, least significant first, the high bit set on every byte but the last.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

WIRE_VARINT = 0  # int32, int64, uint32, enum
WIRE_I64 = 1  # double, fixed64
WIRE_LEN = 2  # string, bytes, embedded message, packed repeated field

_VARINT_BITS = 7  # payload bits per varint byte
_VARINT_MORE = 0x80  # the continuation bit
MAX_VARINT_BYTES = 10  # a 64-bit value


def varint(value: int) -> bytes:
    """The varint encoding of the non-negative integer ``value``."""
    if value < 0:
        raise ValueError(f"a varint here holds a non-negative value, got {value}")
    out = bytearray()
    while value >= _VARINT_MORE:
        out.append((value & 0x7F) | _VARINT_MORE)
        value >>= _VARINT_BITS
    out.append(value)
    return bytes(out)


def key(field_number: int, wire_type: int) -> bytes:
    """A field's key: its number and wire type."""
    return varint((field_number << 3) | wire_type)


def length_delimited(field_number: int, content: bytes) -> bytes:
    """A length-delimited field (a string, or an embedded message) of constant ``content``."""
    return key(field_number, WIRE_LEN) + varint(len(content)) + content


def string_field(field_number: int, text: str) -> bytes:
    """A ``string`` field of constant ``text`` (UTF-8)."""
    return length_delimited(field_number, text.encode("utf-8"))


def constant(rows: int, data: bytes) -> np.ndarray:
    """The same ``data`` in each of ``rows`` rows: a (rows, len(data)) uint8 matrix."""
    return np.broadcast_to(np.frombuffer(data, dtype=np.uint8), (rows, len(data)))


def double_fields(fields: Sequence[tuple[int, np.ndarray]]) -> np.ndarray:
    """``double`` fields ``(field number, values)`` of each row: a (rows, width) uint8 matrix.

    Every value is written, NaN, infinities and -0.0 as they are (IEEE 754 binary64, little-endian). The rows
    are records of a packed numpy dtype, a key and a double per field, so each column is written whole.
    """
    rows = len(fields[0][1]) if fields else 0
    keys = [np.frombuffer(key(number, WIRE_I64), dtype=np.uint8) for number, _ in fields]
    layout = [part for n, k in enumerate(keys) for part in ((f"key{n}", "u1", (len(k),)), (f"value{n}", "<f8"))]
    out = np.empty(rows, dtype=np.dtype(layout))  # packed: no padding between the fields
    for n, (field_key, (_, values)) in enumerate(zip(keys, fields, strict=True)):
        out[f"key{n}"] = field_key
        out[f"value{n}"] = values
    return out.view(np.uint8).reshape(rows, out.dtype.itemsize)


def embedded(field_number: int, content: np.ndarray) -> np.ndarray:
    """An embedded message of the same width in every row (``content``, rows x width), as a field."""
    prefix = key(field_number, WIRE_LEN) + varint(content.shape[1])
    return np.hstack([constant(content.shape[0], prefix), content])


def varints(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The varints of non-negative integers: a (rows, widest) uint8 matrix, left-aligned, and each one's length."""
    values = np.asarray(values, dtype=np.int64)
    if values.size and int(values.min()) < 0:
        raise ValueError("a varint here holds a non-negative value")
    shifts = np.arange(MAX_VARINT_BYTES, dtype=np.uint64) * np.uint64(_VARINT_BITS)
    groups = (values.astype(np.uint64)[:, None] >> shifts) & np.uint64(0x7F)  # 7-bit groups, lowest first
    lengths = MAX_VARINT_BYTES - np.argmax(groups[:, ::-1] != 0, axis=1)  # up to the highest group not 0
    lengths[~groups.any(axis=1)] = 1  # zero: one byte
    widest = int(lengths.max(initial=1))
    more = np.arange(widest) < (lengths[:, None] - 1)
    return groups[:, :widest].astype(np.uint8) | (more * _VARINT_MORE).astype(np.uint8), lengths


@dataclass(frozen=True)
class Timestamps:
    """The contents of ``google.protobuf.Timestamp`` messages, one per row, for any field that holds them.

    ``content`` is a (rows, widest) uint8 matrix, left-aligned (``seconds`` = 1, ``nanos`` = 2), ``lengths``
    each row's length: computed once for the messages of several topics at the same times.
    """

    content: np.ndarray
    lengths: np.ndarray


def timestamps(times_ns: np.ndarray) -> Timestamps:
    """The ``google.protobuf.Timestamp`` of each time (int ns, >= 0)."""
    seconds, nanoseconds = np.divmod(np.asarray(times_ns, dtype=np.int64), 1_000_000_000)
    parts = [
        (constant(len(seconds), key(1, WIRE_VARINT)), np.ones(len(seconds), dtype=np.int64)),
        varints(seconds),
        (constant(len(seconds), key(2, WIRE_VARINT)), np.ones(len(seconds), dtype=np.int64)),
        varints(nanoseconds),
    ]
    return Timestamps(*join_ragged(parts))


def timestamp_field(field_number: int, stamps: Timestamps) -> tuple[np.ndarray, np.ndarray]:
    """A ``google.protobuf.Timestamp`` field of each row: the (rows, widest) uint8 matrix, left-aligned, and lengths."""
    rows = len(stamps.lengths)  # each content is under 128 bytes: its length is one varint byte
    head = np.hstack([constant(rows, key(field_number, WIRE_LEN)), stamps.lengths.astype(np.uint8)[:, None]])
    return np.hstack([head, stamps.content]), head.shape[1] + stamps.lengths  # the head's width is the same


def join_ragged(parts: Sequence[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
    """Each row's parts one after the other: parts are (rows x width matrix, left-aligned, length of each row)."""
    rows = parts[0][0].shape[0]
    out = np.zeros((rows, sum(matrix.shape[1] for matrix, _ in parts)), dtype=np.uint8)
    position = np.zeros(rows, dtype=np.int64)
    row_index = np.arange(rows)[:, None]
    for matrix, lengths in parts:
        columns = np.arange(matrix.shape[1])
        used = columns < lengths[:, None]
        out[np.broadcast_to(row_index, used.shape)[used], (position[:, None] + columns)[used]] = matrix[used]
        position += lengths
    return out, position


def messages(fixed: np.ndarray, tail: tuple[np.ndarray, np.ndarray] | None = None) -> list[bytes]:
    """One message per row: the row of ``fixed`` (the same width in every row), then its part of ``tail``."""
    if tail is None:
        data, width = np.ascontiguousarray(fixed).tobytes(), fixed.shape[1]
        return [data[start : start + width] for start in range(0, len(data), width)]
    matrix, lengths = tail
    rows = np.hstack([fixed, matrix])
    data, width = rows.tobytes(), rows.shape[1]
    sizes = (fixed.shape[1] + lengths).tolist()
    return [data[row * width : row * width + size] for row, size in enumerate(sizes)]
