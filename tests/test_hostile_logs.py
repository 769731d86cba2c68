"""Hostile logs that a fuzzing from outside turned into tracebacks or gigabytes: each is one line now.

JSON nested thousands deep in an event, trajectory columns that are not floats, times that are not finite,
from 0 and rising, a chunk that declares gigabytes (a decompression bomb), a device read as a log; and the
options around logs: a --start-time outside the years 1 to 9999 in UTC, a tolerance past the largest float.
"""

from __future__ import annotations

import io
import struct
import zlib
from pathlib import Path

import numpy as np
import pytest
import zstandard
from conftest import describe, flat_trajectory, invoke, write_trajectory_log

from flightsim_cli import mcap_log
from flightsim_cli.mcap_log import LOGGED_COLUMNS, TRAJECTORY_ATTACHMENT, LogError, read_log


def attachment(samples: int, time_s: np.ndarray | None = None, time_dtype: str = "<f8") -> bytes:
    """A trajectory attachment as the log stores it: one record of every logged column, zstd-compressed."""
    fields = [(c.logged_name, time_dtype if c.logged_name == "time_s" else "<f8", (samples,)) for c in LOGGED_COLUMNS]
    record = np.zeros((), dtype=fields)
    if time_s is not None:
        record["time_s"] = time_s
    buffer = io.BytesIO()
    np.save(buffer, record)
    return zstandard.ZstdCompressor().compress(buffer.getvalue())


def test_json_nested_too_deep_is_one_line_not_a_recursion_error(tmp_path: Path) -> None:
    with pytest.raises(LogError, match=r"/events: message 0 \(t = 0 s\) is JSON nested too deep to read"):
        mcap_log._decode_json(tmp_path / "log.mcap", "/events", [(0, b"[" * 100_000 + b"]" * 100_000)])


@pytest.mark.parametrize("dtype", ["S8", "V8", "<i8"])
def test_a_trajectory_column_that_is_not_floats_is_refused(tmp_path: Path, dtype: str) -> None:
    with pytest.raises(LogError, match=rf"{TRAJECTORY_ATTACHMENT}: time_s holds no floats"):
        mcap_log._trajectory_columns(tmp_path / "log.mcap", attachment(3, time_dtype=dtype), 3, keep_logged=False)


@pytest.mark.parametrize(
    "times",
    [[0.0, np.nan, 2.0], [0.0, 1.0, np.inf], [-1.0, 0.0, 1.0], [0.0, 2.0, 1.0]],
    ids=["nan", "inf", "<0", "falls"],
)
def test_times_not_finite_from_0_and_rising_are_refused(tmp_path: Path, times: list[float]) -> None:
    data = attachment(3, np.array(times))
    with pytest.raises(LogError, match=r"time_s is not finite, from 0 and never falling: the log is damaged"):
        mcap_log._trajectory_columns(tmp_path / "log.mcap", data, 3, keep_logged=False)
    kept = mcap_log._trajectory_columns(
        tmp_path / "log.mcap", attachment(3, np.array([0.0, 1.0, 1.0])), 3, keep_logged=False
    )
    assert kept[0]["time_s"].tolist() == [0.0, 1.0, 1.0]  # a time repeated (a contact at a sample) is a log's


def chunk_header_at(data: bytes) -> int:
    """The offset of the first chunk record's uncompressed-size field."""
    position = len(mcap_log.MCAP0_MAGIC)
    while True:
        opcode, length = struct.unpack_from("<BQ", data, position)
        if opcode == mcap_log.Opcode.CHUNK:
            return position + 9 + 16
        position += 9 + length


@pytest.mark.parametrize(("factor", "refused"), [(99, False), (101, True)])
def test_a_chunk_that_declares_far_more_than_its_file_is_refused_before_it_is_decompressed(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, factor: int, refused: bool
) -> None:
    log = write_trajectory_log(tmp_path / "log.mcap", flat_trajectory([0.0, 1.0, 2.0], altitude_m=[1.0, 2.0, 3.0]))
    data = bytearray(log.read_bytes())
    at = chunk_header_at(bytes(data))
    monkeypatch.setattr(mcap_log, "MIN_BOMB_BYTES", 0)
    declared = factor * len(data)  # just inside and just outside MAX_EXPANSION (100) times the file
    struct.pack_into("<Q", data, at, declared)
    footer = len(data) - len(mcap_log.MCAP0_MAGIC) - mcap_log._FOOTER_BYTES
    summary_start = struct.unpack_from("<BQQ", data, footer)[2]
    data_end = (summary_start or footer) - mcap_log._DATA_END_BYTES
    struct.pack_into("<I", data, data_end + 9, zlib.crc32(bytes(data[:data_end])))  # its CRC made good again
    (tmp_path / "bomb.mcap").write_bytes(bytes(data))
    if refused:
        with pytest.raises(LogError, match=r"its chunks declare .* decompressed from .*: more than 100 times its size"):
            read_log(tmp_path / "bomb.mcap")
    else:  # not refused for its size (what the reader makes of the altered header is its own affair)
        assert mcap_log.declared_chunk_bytes(io.BytesIO(bytes(data))) == declared
        mcap_log._check_integrity(tmp_path / "bomb.mcap", bytes(data))  # passes


def test_a_device_is_not_read_as_a_log() -> None:
    with pytest.raises(LogError, match=r"/dev/zero: is not a regular file \(a device, a FIFO\): a log is a file"):
        read_log(Path("/dev/zero"))


@pytest.mark.parametrize("moment", ["0001-01-01T00:00:00+14:00", "9999-12-31T23:00:00-14:00"])
def test_a_start_time_outside_the_years_of_utc_is_one_line(tmp_path: Path, moment: str) -> None:
    log = write_trajectory_log(tmp_path / "log.mcap", flat_trajectory([0.0, 1.0], altitude_m=[1.0, 2.0]))
    result = invoke("export", log, "--to", "kml", "--start-time", moment)
    assert result.exit_code == 2, describe(result)
    assert f"'{moment}' is outside the years 1 to 9999 in UTC" in result.stderr
    assert "Traceback" not in result.stderr
    assert not (tmp_path / "log.kml").exists()


def test_a_tolerance_past_the_largest_float_is_one_line(tmp_path: Path) -> None:
    log = write_trajectory_log(tmp_path / "log.mcap", flat_trajectory([0.0, 1.0], altitude_m=[1.0, 2.0]))
    (tmp_path / "t.yaml").write_text("altitude_m: 1" + "0" * 400 + "\n", encoding="utf-8")
    result = invoke("compare", log, log, "--tolerances", tmp_path / "t.yaml")
    assert result.exit_code == 2, describe(result)
    assert "t.yaml:1: altitude_m: 10000000000000000000... is not a finite number" in result.stderr


def test_a_log_whose_chunks_declare_more_than_the_memory_limit_is_refused_before_it_is_read(tmp_path: Path) -> None:
    log = write_trajectory_log(tmp_path / "log.mcap", flat_trajectory([0.0, 1.0, 2.0], altitude_m=[1.0, 2.0, 3.0]))
    data = bytearray(log.read_bytes())
    struct.pack_into("<Q", data, chunk_header_at(bytes(data)), 600_000_000)  # with no summary read, or with one
    (tmp_path / "bomb.mcap").write_bytes(bytes(data))
    assert mcap_log.decompressed_bytes(tmp_path / "bomb.mcap") == 600_000_000
    result = invoke("export", tmp_path / "bomb.mcap", "--to", "csv", "-o", tmp_path / "bomb.csv")
    assert result.exit_code == 2, describe(result)
    limit = "its chunks hold 600 MB decompressed, more than the limit 500 MB (--max-memory)"
    assert result.stderr == f"error: {tmp_path / 'bomb.mcap'}: {limit}\n"
    assert not (tmp_path / "bomb.csv").exists()
