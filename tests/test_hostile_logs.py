"""Hostile logs that a fuzzing from outside turned into tracebacks or gigabytes: each is one line now.

JSON nested thousands deep in an event, trajectory columns that are not floats, times that are not finite,
from 0 and rising, a chunk that declares gigabytes (a decompression bomb), a device read as a log; and the
options around logs: a --start-time outside the years 1 to 9999 in UTC, a tolerance past the largest float.
"""

from __future__ import annotations

import io
import math
import struct
import warnings
import zlib
from pathlib import Path

import numpy as np
import pytest
import zstandard
from conftest import describe, flat_trajectory, invoke, write_trajectory_log
from mcap.opcode import Opcode
from mcap.writer import MCAP0_MAGIC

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
    position = len(MCAP0_MAGIC)
    while True:
        opcode, length = struct.unpack_from("<BQ", data, position)
        if opcode == Opcode.CHUNK:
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
    footer = len(data) - len(MCAP0_MAGIC) - mcap_log._FOOTER_BYTES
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


def zero_data_crc(data: bytearray) -> None:
    """Zero the data section's CRC (the DataEnd record's): a reader then checks each chunk's own CRC only."""
    footer = len(data) - len(MCAP0_MAGIC) - mcap_log._FOOTER_BYTES
    summary_start = struct.unpack_from("<Q", data, footer + 9)[0] or footer
    data_end = summary_start - mcap_log._DATA_END_BYTES
    assert data[data_end] == Opcode.DATA_END
    struct.pack_into("<I", data, data_end + 9, 0)


@pytest.mark.parametrize(("name", "refused"), [(b"zstd", False), (b"zstx", True), (b"ZSTD", True)])
def test_a_chunk_of_a_compression_mcap_does_not_know_is_refused_not_read_as_none(
    tmp_path: Path, name: bytes, refused: bool
) -> None:
    log = write_trajectory_log(tmp_path / "log.mcap", flat_trajectory([0.0, 1.0, 2.0], altitude_m=[1.0, 2.0, 3.0]))
    data = bytearray(log.read_bytes())
    at = chunk_header_at(bytes(data)) + 8 + 4  # past the uncompressed size and CRC: the compression's length
    assert data[at : at + 8] == struct.pack("<I", 4) + b"zstd"
    data[at + 4 : at + 8] = name
    struct.pack_into("<I", data, at - 4, 0)  # the chunk's CRC zeroed, as a hostile file would
    zero_data_crc(data)
    (tmp_path / "odd.mcap").write_bytes(bytes(data))
    assert [n for _, n in mcap_log.chunk_headers(io.BytesIO(bytes(data)))] == [name]
    result = invoke("export", tmp_path / "odd.mcap", "--to", "csv", "-o", tmp_path / "odd.csv")
    if refused:  # the mcap package would take its bytes for uncompressed ones and lose every message
        assert result.exit_code == 2, describe(result)
        expected = f"corrupt MCAP file: a chunk's compression is {name.decode()!r}, not one of MCAP's"
        assert result.stderr.startswith(f"error: {tmp_path / 'odd.mcap'}: {expected}"), result.stderr
        assert not (tmp_path / "odd.csv").exists()
    else:
        assert result.exit_code == 0, describe(result)
        assert (tmp_path / "odd.csv").read_text().count("\n") == 4  # the header and the 3 samples


@pytest.mark.parametrize("east_m", [1e300, -1e300])
def test_a_position_too_far_for_a_latitude_is_refused_by_the_map_formats_without_warnings(
    tmp_path: Path, east_m: float
) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # its /gps fix is NaN, and numpy's overflow is not printed
        log = write_trajectory_log(tmp_path / "far.mcap", flat_trajectory([0.0, 1.0, 2.0], east_m=[0.0, 1e6, east_m]))
    for export_format in ("kml", "acmi"):
        result = invoke("export", log, "--to", export_format)
        assert result.exit_code == 2, describe(result)
        assert result.stderr == (
            f"error: {log}: the sample at t = 2 s is too far from the origin to have a latitude and longitude "
            f"(east {east_m:.6g} m, north 0 m, up 0 m)\n"
        )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["far.mcap"]
    assert invoke("export", log, "--to", "csv").exit_code == 0  # the tables keep it as it is


@pytest.mark.parametrize(("altitude_m", "drawn"), [(1e300, True), (1.1e300, False), (1.7e308, False)])
def test_values_matplotlib_cannot_scale_an_axis_to_are_refused_before_the_figure_is_written(
    tmp_path: Path, altitude_m: float, drawn: bool
) -> None:
    trajectory = flat_trajectory([0.0, 1.0, 2.0], altitude_m=[0.0, 1.0, altitude_m])
    log = write_trajectory_log(tmp_path / "tall.mcap", trajectory)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no RuntimeWarning of numpy or matplotlib either
        result = invoke("plot", log, "-o", tmp_path / "tall.png")
    if drawn:  # just inside DRAWABLE_MAX
        assert result.exit_code == 0, describe(result)
        assert (tmp_path / "tall.png").read_bytes().startswith(b"\x89PNG")
        return
    assert result.exit_code == 1, describe(result)  # an output not written
    assert result.stderr == (
        f"error: cannot write the figure {tmp_path / 'tall.png'}: 'altitude' would reach {altitude_m:.3g}, "
        "beyond +-1e+300, which matplotlib cannot scale an axis to\n"
    )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["tall.mcap"]
    result = invoke("compare", log, log, "--plot", tmp_path / "c.png")
    assert result.exit_code == 1, describe(result)
    assert "cannot write the figure" in result.stderr
    assert "would reach" in result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["tall.mcap"]


def test_the_rms_of_differences_whose_squares_overflow_is_their_rms_not_inf() -> None:
    from flightsim_cli.compare import root_mean_square

    assert root_mean_square(np.array([3e200, 4e200])) == pytest.approx(math.sqrt(12.5) * 1e200, rel=1e-15)
    ordinary = np.array([0.1, 0.25, 3.0])
    assert root_mean_square(ordinary) == float(np.sqrt(np.mean(np.square(ordinary))))  # the plain formula's bits
    assert root_mean_square(np.array([1.0, np.inf])) == math.inf
    assert math.isnan(root_mean_square(np.array([1.0, np.nan])))


@pytest.mark.parametrize("bad", [math.inf, math.nan], ids=["inf", "nan"])
def test_an_angle_that_is_not_finite_is_compared_and_drawn_without_warnings(tmp_path: Path, bad: float) -> None:
    """numpy's warnings came out on stderr (inf - inf while its turns were taken off, np.unwrap's remainder)."""
    times = [0.0, 0.5, 1.0, 1.5, 2.0]
    zero = write_trajectory_log(tmp_path / "zero.mcap", flat_trajectory(times))
    with np.errstate(invalid="ignore"):  # the /tf quaternion of that sample (no run logs one: it diverges)
        odd = write_trajectory_log(tmp_path / "odd.mcap", flat_trajectory(times, pitch_rad=[0.0, bad, 0, 0, 0]))
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # as pytest's configuration makes them: a warning was an exception
        itself = invoke("compare", odd, odd, "--json", tmp_path / "itself.json")
        against = invoke("compare", zero, odd, "--json", tmp_path / "against.json", "--plot", tmp_path / "c.png")
    assert itself.exit_code == 0, describe(itself)
    assert itself.exception is None, itself.exception
    assert against.exit_code == 1, describe(against)
    assert isinstance(against.exception, SystemExit), against.exception
    assert against.stderr == ""
    assert "pitch_deg" in against.stdout.split("result")[1]  # the one field beyond its tolerance
    assert (tmp_path / "c.png").is_file()
    assert (tmp_path / "c-difference.png").is_file()


def test_the_difference_figure_of_an_angle_goes_on_after_a_sample_that_is_not_finite() -> None:
    """np.unwrap made every sample after a NaN NaN, so the panel showed nothing from there on."""
    from flightsim_cli.plotting import field_difference

    times = [0.0, 1.0, 2.0, 3.0, 4.0]
    reference = flat_trajectory(times)
    other = flat_trajectory(times, heading_rad=np.radians([0.0, np.nan, 10.0, 20.0, 30.0]))
    _, difference_deg = field_difference(reference, other, "heading_rad")
    assert np.isnan(difference_deg[1])
    assert difference_deg[[0, 2, 3, 4]] == pytest.approx([0.0, 10.0, 20.0, 30.0], abs=1e-12)
