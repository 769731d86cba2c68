"""``flightsim export``: each format read back by its own reader and checked against the log's own values.

The log's values come from its messages, decoded with the protobuf library from the schemas the log stores (the
``/aircraft/state`` fields, the ``/gps`` fixes) and from ``/events``: not from the trajectory attachment the
exporter reads. Parquet is read back with pyarrow, CSV with the csv module, KML with xml.etree, ACMI with the
small parser below (the syntax of Tacview's ACMI 2.2 reference, https://www.tacview.net/documentation/acmi/en/).
"""

from __future__ import annotations

import csv
import errno
import json
import math
import os
import signal
import subprocess
import sys
import xml.etree.ElementTree as ET
from collections.abc import Iterator
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow.parquet as pq
import pytest

from flightsim_cli import exports
from flightsim_cli.core.trajectory import Event
from flightsim_cli.mcap_log import LOGGED_COLUMNS, read_log, write_log
from tests.conftest import MINIMAL_SCENARIO, SCENARIOS, describe, flat_trajectory, invoke, write_trajectory_log
from tests.test_mcap_log import _fields, _log_of_format_1, _raw_messages

BASELINE = SCENARIOS / "baselines" / "turn.mcap"  # a turn to ground contact: bank, heading, four events, commas
LEVEL = SCENARIOS / "baselines" / "level.mcap"  # 5.6 km straight and level at 1000 m
KML = "{http://www.opengis.net/kml/2.2}"
GX = "{http://www.google.com/kml/ext/2.2}"
NS_PER_S = 1_000_000_000


@dataclass(frozen=True)
class LogValues:
    """What the log's messages hold: the state fields by name, the /gps fixes, the events, times in ns."""

    times_ns: list[int]
    state: dict[str, np.ndarray]
    latitude_deg: np.ndarray
    longitude_deg: np.ndarray
    height_m: np.ndarray
    events: list[tuple[int, str]]  # (log time ns, "[kind] text")
    origin_altitude_m: float


def log_values(path: Path) -> LogValues:
    states = _raw_messages(path, "/aircraft/state")
    rows = [_fields(message) for _, _, message in states]
    fixes = [message for _, _, message in _raw_messages(path, "/gps")]
    events = [(log_time, message["message"]) for log_time, _, message in _raw_messages(path, "/events")]
    origin = read_log(path).metadata["flightsim"]["origin_altitude_m"]
    return LogValues(
        times_ns=[log_time for log_time, _, _ in states],
        state={name: np.array([row[name] for row in rows]) for name in rows[0]},
        latitude_deg=np.array([fix.latitude for fix in fixes]),
        longitude_deg=np.array([fix.longitude for fix in fixes]),
        height_m=np.array([fix.altitude for fix in fixes]),
        events=events,
        origin_altitude_m=float(origin),
    )


@pytest.fixture(scope="module")
def turn_log(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The shipped turn flown here: its ``/gps`` fixes come from this machine's numpy, as an export's positions do.

    The baseline's were computed where it was written: numpy's vector code for the ellipsoid's trigonometry
    differs between CPUs (AVX-512 or not) in the last bit, so they can differ from a fix computed here.
    """
    folder = tmp_path_factory.mktemp("turn")
    result = invoke("run", SCENARIOS / "turn.yaml", "-o", folder, "--no-plot", "-q")
    assert result.exit_code == 0, describe(result)
    return folder / "turn.mcap"


@pytest.fixture(scope="module")
def logged(turn_log: Path) -> LogValues:
    return log_values(turn_log)


def export(tmp_path: Path, log: Path, export_format: str, *options: str) -> Path:
    """``flightsim export LOG --to FORMAT -o tmp/NAME.FORMAT OPTIONS``: the file written (the command must succeed)."""
    target = tmp_path / f"{log.stem}.{export_format}"
    result = invoke("export", log, "--to", export_format, "-o", target, *options)
    assert result.exit_code == 0, describe(result)
    assert result.output == f"{export_format}: {target}\n"
    return target


def utc_ns(text: str) -> int:
    """ns since the Unix epoch of an ISO 8601 UTC time ``YYYY-MM-DDThh:mm:ss[.fraction]Z``."""
    assert text.endswith("Z"), text
    whole, _, fraction = text[:-1].partition(".")
    seconds = datetime.fromisoformat(whole).replace(tzinfo=UTC).timestamp()
    return int(seconds) * NS_PER_S + int(fraction.ljust(9, "0") or 0)


# --- CSV and Parquet ---------------------------------------------------------------------------------------


def test_csv_has_a_row_per_sample_and_the_logs_values_exactly(
    tmp_path: Path, turn_log: Path, logged: LogValues
) -> None:
    with export(tmp_path, turn_log, "csv").open(newline="", encoding="utf-8") as stream:
        header, *rows = list(csv.reader(stream))
    assert header == list(logged.state)  # the log's field names, units in them, in the log's order
    assert header[:4] == ["time_s", "east_m", "north_m", "altitude_m"]
    assert {"pitch_deg", "roll_rate_degps", "lift_coefficient", "density_kgpm3"} <= set(header)
    assert len(rows) == len(logged.times_ns)
    for index, name in enumerate(header):
        np.testing.assert_array_equal([float(row[index]) for row in rows], logged.state[name], err_msg=name)


def test_parquet_has_the_logs_columns_their_units_and_its_values_exactly(
    tmp_path: Path, turn_log: Path, logged: LogValues
) -> None:
    table = pq.read_table(export(tmp_path, turn_log, "parquet"))
    assert table.column_names == list(logged.state)
    assert table.num_rows == len(logged.times_ns)
    for column in LOGGED_COLUMNS:
        values = table.column(column.logged_name)
        assert str(values.type) == "double"
        np.testing.assert_array_equal(values.to_numpy(), logged.state[column.logged_name], err_msg=column.logged_name)
        metadata = table.schema.field(column.logged_name).metadata
        assert metadata[b"unit"].decode() == column.unit
    assert table.schema.field("bank_deg").metadata[b"unit"] == b"deg"
    assert table.schema.field("roll_rate_degps").metadata[b"unit"] == b"deg/s"
    assert table.schema.metadata[b"scenario"] == b"turn"
    assert table.schema.metadata[b"log_format"] == b"flightsim-mcap 2"


def test_csv_keeps_non_finite_values(tmp_path: Path) -> None:
    trajectory = flat_trajectory([0.0, 1.0], lift_coefficient=[math.nan, math.inf], drag_n=[-math.inf, 5e-324])
    log = write_trajectory_log(tmp_path / "odd.mcap", trajectory)
    with export(tmp_path, log, "csv").open(encoding="utf-8") as stream:
        rows = list(csv.DictReader(stream))
    assert [row["lift_coefficient"] for row in rows] == ["nan", "inf"]
    assert [float(row["drag_n"]) for row in rows] == [-math.inf, 5e-324]


# --- KML ---------------------------------------------------------------------------------------------------


def test_kml_track_has_each_samples_time_and_position_at_absolute_altitude(
    tmp_path: Path, turn_log: Path, logged: LogValues
) -> None:
    root = ET.parse(export(tmp_path, turn_log, "kml")).getroot()
    assert root.tag == f"{KML}kml"
    tracks = root.findall(f".//{GX}Track")
    assert len(tracks) == 1
    track = tracks[0]
    assert track.findtext(f"{KML}altitudeMode") == "absolute"
    whens = [utc_ns(element.text or "") for element in track.findall(f"{KML}when")]
    assert whens == logged.times_ns  # from 1970-01-01T00:00:00Z, the log's time 0
    coords = np.array([[float(v) for v in (e.text or "").split()] for e in track.findall(f"{GX}coord")])
    np.testing.assert_array_equal(coords[:, 0], logged.longitude_deg)
    np.testing.assert_array_equal(coords[:, 1], logged.latitude_deg)
    np.testing.assert_array_equal(coords[:, 2], logged.origin_altitude_m + logged.state["altitude_m"])


def test_kml_has_start_and_end_placemarks(tmp_path: Path, turn_log: Path, logged: LogValues) -> None:
    root = ET.parse(export(tmp_path, turn_log, "kml", "--start-time", "2024-06-01T14:00:00+02:00")).getroot()
    points = {p.findtext(f"{KML}name"): p for p in root.iter(f"{KML}Placemark") if p.find(f"{KML}Point") is not None}
    assert set(points) == {"start", "end"}
    start_ns = utc_ns("2024-06-01T12:00:00Z")
    for name, index in (("start", 0), ("end", -1)):
        point = points[name]
        assert utc_ns(point.findtext(f"{KML}TimeStamp/{KML}when") or "") == start_ns + logged.times_ns[index]
        assert point.findtext(f"{KML}Point/{KML}altitudeMode") == "absolute"
        longitude, latitude, altitude = map(float, (point.findtext(f"{KML}Point/{KML}coordinates") or "").split(","))
        assert (longitude, latitude) == (logged.longitude_deg[index], logged.latitude_deg[index])
        assert altitude == logged.origin_altitude_m + logged.state["altitude_m"][index]
    assert root.findtext(f"{KML}Document/{KML}name") == "turn"


def test_kml_of_a_log_whose_scenario_name_holds_control_characters_is_xml(tmp_path: Path) -> None:
    log = tmp_path / "log.mcap"
    trajectory = flat_trajectory([0.0, 1.0], altitude_m=[100.0, 101.0])
    name = "bad\x01name\x1f"  # found by fuzzing: ElementTree wrote them, and no XML parser read the file
    origin = {"origin_latitude_deg": 0.0, "origin_longitude_deg": 0.0, "origin_altitude_m": 0.0}
    write_log(log, trajectory, **origin, metadata={"scenario": name})
    result = invoke("export", log, "--to", "kml")
    assert result.exit_code == 0, describe(result)
    root = ET.parse(tmp_path / "log.kml").getroot()  # it parses
    assert root.findtext(f"{KML}Document/{KML}name") == "bad\\x01name\\x1f"


# --- ACMI --------------------------------------------------------------------------------------------------


@dataclass
class Acmi:
    """An ACMI text file as Tacview reads it: header, global properties, and per frame its object and event lines."""

    header: list[str]
    globals: dict[str, str] = field(default_factory=dict)
    frames: list[tuple[str, list[str]]] = field(default_factory=list)  # (time text, lines)

    def object_lines(self, object_id: str) -> Iterator[tuple[str, dict[str, str]]]:
        """(frame time, properties) of each line of ``object_id``."""
        for time, lines in self.frames:
            for line in lines:
                identifier, _, rest = line.partition(",")
                if identifier == object_id:
                    yield time, dict(split_property(p) for p in split_unescaped(rest))


def split_unescaped(text: str) -> list[str]:
    """``text`` split at the commas that no backslash escapes."""
    parts, current, escaped = [], "", False
    for character in text:
        if escaped:
            current, escaped = current + character, False
        elif character == "\\":
            escaped = True
        elif character == ",":
            parts, current = [*parts, current], ""
        else:
            current += character
    return [*parts, current]


def split_property(text: str) -> tuple[str, str]:
    name, equals, value = text.partition("=")
    assert equals, text
    return name, value


def parse_acmi(path: Path) -> Acmi:
    data = path.read_bytes()
    assert b"\r" not in data
    lines = data.decode("utf-8").split("\n")
    assert lines[-1] == ""  # every line ends with LF
    acmi = Acmi(header=lines[:2])
    for line in lines[2:-1]:
        if line.startswith("#"):
            acmi.frames.append((line[1:], []))
        elif line.startswith("0,") and not acmi.frames:
            acmi.globals.update(split_property(p) for p in split_unescaped(line[2:]))
        else:
            assert acmi.frames, f"an object line before the first frame: {line}"
            acmi.frames[-1][1].append(line)
    return acmi


def test_acmi_has_the_header_and_the_global_properties(tmp_path: Path) -> None:
    acmi = parse_acmi(export(tmp_path, BASELINE, "acmi", "--start-time", "2024-06-01T12:00:00"))
    assert acmi.header == ["FileType=text/acmi/tacview", "FileVersion=2.2"]
    assert acmi.globals["ReferenceTime"] == "2024-06-01T12:00:00Z"  # no offset: UTC
    assert acmi.globals["Title"] == "turn"
    assert acmi.globals["DataRecorder"].startswith("flightsim ")
    assert acmi.globals["Comments"] == "Roll to 30 deg right bank at 10 deg/s and hold it"


def test_a_backslash_in_an_acmi_text_is_doubled_so_it_escapes_nothing(tmp_path: Path) -> None:
    """A description ending in a backslash (fuzzing) escaped the line end: the first frame became comment text."""
    scenario = tmp_path / "s.yaml"
    scenario.write_text(MINIMAL_SCENARIO + "description: 'saved in C:\\flights\\, twice\\'\n", encoding="utf-8")
    assert invoke("run", scenario, "-o", tmp_path, "-q", "--no-plot").exit_code == 0
    target = export(tmp_path, tmp_path / "minimal.mcap", "acmi")
    lines = target.read_text(encoding="utf-8").split("\n")
    comment = next(line for line in lines if line.startswith("0,Comments="))
    assert comment == "0,Comments=saved in C:\\\\flights\\\\\\, twice\\\\"
    assert lines[lines.index(comment) + 1].startswith(("0,", "#"))  # the next line is its own
    acmi = parse_acmi(target)
    assert acmi.globals["Comments"] == "saved in C:\\flights\\, twice\\"
    assert acmi.frames


def test_acmi_places_the_aircraft_at_every_sample_as_the_log_does(
    tmp_path: Path, turn_log: Path, logged: LogValues
) -> None:
    acmi = parse_acmi(export(tmp_path, turn_log, "acmi"))
    assert acmi.globals["ReferenceTime"] == "1970-01-01T00:00:00Z"
    placed = list(acmi.object_lines(exports.AIRCRAFT_ID))
    assert len(placed) == len(logged.times_ns)
    assert placed[0][1]["Name"] == "turn"
    assert placed[0][1]["Type"] == "Air+FixedWing"
    assert all(set(properties) == {"T"} for _, properties in placed[1:])  # given once, kept by Tacview
    state = logged.state
    altitude_msl = logged.origin_altitude_m + state["altitude_m"]
    for index, (time, properties) in enumerate(placed):
        assert round(float(time) * NS_PER_S) == logged.times_ns[index]
        longitude, latitude, altitude, roll, pitch, yaw = properties["T"].split("|")
        assert longitude == f"{logged.longitude_deg[index]:.8f}"
        assert latitude == f"{logged.latitude_deg[index]:.8f}"
        assert altitude == f"{altitude_msl[index]:.3f}"
        # Tacview: roll positive right wing down, pitch nose up, yaw clockwise from true north
        assert (roll, pitch, yaw) == tuple(f"{state[n][index]:.3f}" for n in ("bank_deg", "pitch_deg", "heading_deg"))
    assert max(float(p["T"].split("|")[3]) for _, p in placed) == pytest.approx(30.0, abs=1e-3)  # a 30 deg bank


def test_acmi_has_the_logs_events_in_the_frames_of_their_times(
    tmp_path: Path, turn_log: Path, logged: LogValues
) -> None:
    acmi = parse_acmi(export(tmp_path, turn_log, "acmi"))
    found = [
        (round(float(time) * NS_PER_S), line)
        for time, lines in acmi.frames
        for line in lines
        if line.startswith("0,Event=")
    ]
    assert len(logged.events) == 4
    assert [time for time, _ in found] == [time for time, _ in logged.events]
    for (_, line), (_, text) in zip(found, logged.events, strict=True):
        kind, object_id, message = split_property(split_unescaped(line[2:])[0])[1].split("|", 2)
        assert (kind, object_id, message) == ("Message", exports.AIRCRAFT_ID, text)
    assert "\\," in found[-1][1]  # "ground contact at t = ..., speed ...": its comma escaped


def test_acmi_frames_are_in_time_order_with_events_between_samples(tmp_path: Path) -> None:
    events = (Event(0.0, "start", "go"), Event(0.25, "control", "a, b"), Event(1.0, "end", "done"))
    trajectory = flat_trajectory([0.0, 0.5, 1.0], events, altitude_m=[100.0, 110.0, 120.0])
    acmi = parse_acmi(export(tmp_path, write_trajectory_log(tmp_path / "between.mcap", trajectory), "acmi"))
    assert acmi.frames == [
        ("0", ["1,T=0.00000000|0.00000000|100.000|0.000|0.000|0.000,Name=between,Type=Air+FixedWing",
               "0,Event=Message|1|[start] go"]),
        ("0.25", ["0,Event=Message|1|[control] a\\, b"]),
        ("0.5", ["1,T=0.00000000|0.00000000|110.000|0.000|0.000|0.000"]),
        ("1", ["1,T=0.00000000|0.00000000|120.000|0.000|0.000|0.000", "0,Event=Message|1|[end] done"]),
    ]  # fmt: skip


def test_map_altitude_is_above_msl_where_the_gps_height_rises_off_the_tangent_plane(tmp_path: Path) -> None:
    """A level flight stays level on the map: the origin's altitude plus the log's, not /gps's height."""
    values = log_values(LEVEL)
    placed = list(parse_acmi(export(tmp_path, LEVEL, "acmi")).object_lines(exports.AIRCRAFT_ID))
    assert {properties["T"].split("|")[2] for _, properties in placed} == {"1000.000"}
    earth_radius_m = 6.371e6
    distance_m = float(np.hypot(values.state["east_m"][-1], values.state["north_m"][-1]))
    assert distance_m > 5000.0
    rise_m = values.height_m[-1] - values.height_m[0]  # the tangent plane leaves the ellipsoid: d^2 / 2R
    assert rise_m == pytest.approx(distance_m**2 / (2 * earth_radius_m), rel=0.01)


# --- every format --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("export_format", ["csv", "parquet", "kml", "acmi"])
def test_the_same_log_gives_the_same_bytes(tmp_path: Path, export_format: str) -> None:
    first = export(tmp_path / "a", BASELINE, export_format)
    second = export(tmp_path / "b", BASELINE, export_format)
    assert first.read_bytes() == second.read_bytes()


@pytest.mark.parametrize("export_format", ["csv", "parquet", "kml", "acmi"])
def test_default_output_is_beside_the_log_with_the_formats_suffix(tmp_path: Path, export_format: str) -> None:
    log = tmp_path / "flight.mcap"
    log.write_bytes(BASELINE.read_bytes())
    result = invoke("export", log, "--to", export_format)
    assert result.exit_code == 0, describe(result)
    suffix = {"csv": ".csv", "parquet": ".parquet", "kml": ".kml", "acmi": ".acmi"}[export_format]
    assert result.output == f"{export_format}: {log.with_suffix(suffix)}\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["flight.mcap", f"flight{suffix}"])


def test_the_format_comes_from_the_outputs_suffix_when_not_given(tmp_path: Path) -> None:
    result = invoke("export", BASELINE, "-o", tmp_path / "track.KML")
    assert result.exit_code == 0, describe(result)
    assert ET.parse(tmp_path / "track.KML").getroot().tag == f"{KML}kml"


@pytest.mark.parametrize(("asked", "name"), [("csv", "track.kml"), ("kml", "track.CSV"), ("parquet", "t.acmi")])
def test_a_format_that_the_outputs_suffix_contradicts_is_refused(tmp_path: Path, asked: str, name: str) -> None:
    """``--to csv -o track.kml`` wrote CSV into a file that Google Earth then failed to open as KML."""
    target = tmp_path / name
    result = invoke("export", BASELINE, "--to", asked, "-o", target)
    assert result.exit_code == 2, describe(result)
    suffix = target.suffix.lstrip(".").upper()
    wanted = {"csv": ".csv", "kml": ".kml", "parquet": ".parquet"}[asked]
    assert result.stderr == (
        f"error: --to {asked}: the output {target} is named as {suffix}, another format; "
        f"name it {wanted}, or leave out --to\n"
    )
    assert not target.exists()


def test_a_format_given_for_an_output_of_no_export_suffix_is_written(tmp_path: Path) -> None:
    result = invoke("export", BASELINE, "--to", "csv", "-o", tmp_path / "track.txt")
    assert result.exit_code == 0, describe(result)
    assert (tmp_path / "track.txt").read_text(encoding="utf-8").startswith("time_s,")


# --- bad input -----------------------------------------------------------------------------------------------


def _only_line(result: Any) -> str:
    lines = result.stderr.splitlines()
    assert len(lines) == 1, describe(result)
    return lines[0]


@pytest.mark.parametrize(
    ("make_log", "options", "message"),
    [
        (lambda tmp: tmp / "missing.mcap", ["--to", "csv"], "missing.mcap: no such file"),
        (lambda tmp: _text_file(tmp / "notes.mcap"), ["--to", "kml"], "not an MCAP file"),
        (lambda tmp: _log_of_format_1(tmp / "old.mcap"), ["--to", "acmi"], "'flightsim-mcap 1', which this flightsim"),
        (lambda _tmp: BASELINE, ["--to", "gpx"], "--to 'gpx': not an export format; choose one of csv, parquet"),
        (lambda _tmp: BASELINE, [], "give the format: --to csv|parquet|kml|acmi"),
        (lambda _tmp: BASELINE, ["--to", "csv", "--start-time", "noon"], "'noon' is not an ISO 8601 time"),
    ],
    ids=["missing", "not mcap", "older format", "unknown format", "no format", "bad start time"],
)
def test_bad_input_is_one_line_exit_2_and_writes_nothing(
    tmp_path: Path, make_log: Any, options: list[str], message: str
) -> None:
    log = make_log(tmp_path)
    target = tmp_path / "out" / "export.out"  # no format of its own
    result = invoke("export", log, "-o", target, *options)
    assert result.exit_code == 2, describe(result)
    assert message in result.stderr, describe(result)
    if "--start-time" not in options:  # click's own usage error is three lines; the others one
        assert _only_line(result).startswith("error: ")
    assert not target.parent.exists()


@pytest.mark.parametrize(
    ("make_output", "message"),
    [
        (lambda tmp: tmp, "is a folder; give a file name"),
        (lambda tmp: _text_file(tmp / "file") / "export.csv", "is not a folder"),
        (lambda _tmp: BASELINE, "is an input of this command"),
    ],
    ids=["folder", "under a file", "the log"],
)
def test_an_output_that_cannot_be_written_is_one_line_exit_2(tmp_path: Path, make_output: Any, message: str) -> None:
    before = BASELINE.read_bytes()
    result = invoke("export", BASELINE, "--to", "csv", "-o", make_output(tmp_path))
    assert result.exit_code == 2, describe(result)
    assert message in _only_line(result)
    assert BASELINE.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) in ([], ["file"])


def test_a_position_that_is_not_finite_is_refused_by_the_map_formats(tmp_path: Path) -> None:
    trajectory = flat_trajectory([0.0, 1.0, 2.0], east_m=[0.0, math.nan, 1.0])
    log = write_trajectory_log(tmp_path / "lost.mcap", trajectory)
    for export_format in ("kml", "acmi"):
        result = invoke("export", log, "--to", export_format)
        assert result.exit_code == 2, describe(result)
        assert "the sample at t = 1 s has no finite position or attitude" in _only_line(result)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["lost.mcap"]
    export(tmp_path, log, "csv")  # the tables keep it as it is


def test_a_failed_export_keeps_the_earlier_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    target = export(tmp_path, BASELINE, "acmi")
    good = target.read_bytes()
    for log in (tmp_path / "missing.mcap", _text_file(tmp_path / "bad.mcap")):  # bad input
        assert invoke("export", log, "--to", "acmi", "-o", target).exit_code == 2
    lines = exports.acmi_lines

    def full_disk(track: exports.Track) -> Iterator[str]:
        for number, line in enumerate(lines(track)):
            if number == 500:
                raise OSError(errno.ENOSPC, "No space left on device")
            yield line

    monkeypatch.setattr(exports, "acmi_lines", full_disk)
    result = invoke("export", BASELINE, "--to", "acmi", "-o", target)
    assert result.exit_code == 1, describe(result)
    assert _only_line(result) == f"error: cannot write {target}: No space left on device"
    assert target.read_bytes() == good
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.mcap", "turn.acmi"]  # no temporary left


@pytest.mark.parametrize("moment", ["after the rename", "before the rename"])
def test_an_export_stopped_says_whether_its_file_was_written(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, moment: str
) -> None:
    """A SIGTERM right after the export was renamed into place said "terminated (SIGTERM)" as if none was written."""
    complete = export(tmp_path / "clean", LEVEL, "csv").read_bytes()
    target = tmp_path / "level.csv"
    target.write_text("earlier\n", encoding="utf-8")
    renamed = Path.replace

    def terminated(self: Path, destination: Path) -> Path:  # the real handler raises where the signal comes
        if moment == "before the rename":
            os.kill(os.getpid(), signal.SIGTERM)
        done = renamed(self, destination)
        os.kill(os.getpid(), signal.SIGTERM)
        return done

    monkeypatch.setattr(Path, "replace", terminated)
    result = invoke("export", LEVEL, "--to", "csv", "-o", target)
    monkeypatch.undo()
    assert result.exit_code == 143, describe(result)
    if moment == "after the rename":
        assert result.stderr == f"error: terminated (SIGTERM) after the export was written: {target} is this run's\n"
        assert target.read_bytes() == complete
    else:
        assert result.stderr == (
            f"error: terminated (SIGTERM): {target} was not written (an earlier file, if any, is kept)\n"
        )
        assert target.read_text(encoding="utf-8") == "earlier\n"
    assert result.stdout == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == ["clean", "level.csv"]  # no temporary left


def test_a_start_that_would_end_after_the_year_9999_is_refused(tmp_path: Path) -> None:
    result = invoke("export", BASELINE, "--to", "kml", "-o", tmp_path / "x.kml", "--start-time", "9999-12-31T23:59:30Z")
    assert result.exit_code == 2, describe(result)
    assert "starting at 9999-12-31T23:59:30Z, the flight would end after the year 9999" in _only_line(result)


def _text_file(path: Path) -> Path:
    path.write_text(json.dumps({"not": "a log"}), encoding="utf-8")
    return path


def test_a_parquet_export_counts_pyarrow_in_its_memory_estimate(tmp_path: Path) -> None:
    """Within a limit between the CSV's estimate and the Parquet's (pyarrow's share more), one runs, one is refused."""
    from flightsim_cli.limits import PARQUET_BYTES, read_memory_bytes
    from flightsim_cli.mcap_log import logged_counts

    samples, events = logged_counts(BASELINE)
    csv_need = read_memory_bytes([float(samples or 0)], [float(events)])
    limit = f"{int(csv_need + PARQUET_BYTES / 2)}B"
    ok = invoke("export", BASELINE, "--to", "csv", "-o", tmp_path / "t.csv", "--max-memory", limit)
    assert ok.exit_code == 0, describe(ok)
    refused = invoke("export", BASELINE, "--to", "parquet", "-o", tmp_path / "t.parquet", "--max-memory", limit)
    assert refused.exit_code == 2, describe(refused)
    assert "would need about" in refused.stderr
    assert "--max-memory" in refused.stderr
    assert not (tmp_path / "t.parquet").exists()
    within = invoke("export", BASELINE, "--to", "parquet", "-o", tmp_path / "t.parquet", "--max-memory",
                    f"{int(csv_need + PARQUET_BYTES)}B")  # fmt: skip
    assert within.exit_code == 0, describe(within)


@pytest.mark.parametrize("fmt", ["csv", "parquet", "kml", "acmi"])
def test_an_export_to_the_standard_output_holds_the_export_alone(tmp_path: Path, fmt: str) -> None:
    """Its "FORMAT: PATH" line went after the data, into the same stream: Parquet unreadable, KML not XML."""
    log = SCENARIOS / "baselines" / "level.mcap"
    through = tmp_path / f"through.{fmt}"
    with through.open("wb") as stream:
        command = [sys.executable, "-m", "flightsim_cli", "export", log, "--to", fmt, "-o", "/dev/stdout"]
        exported = subprocess.run(command, stdout=stream, stderr=subprocess.PIPE, text=True, check=False, timeout=300)
    assert exported.returncode == 0, exported.stderr
    assert exported.stderr == f"{fmt}: /dev/stdout\n"
    direct = tmp_path / f"direct.{fmt}"
    assert invoke("export", log, "--to", fmt, "-o", direct).exit_code == 0
    assert through.read_bytes() == direct.read_bytes()


@pytest.mark.parametrize(
    ("start", "kept"),
    [("2024-06-01T12:00:00.123456Z", True), ("2024-06-01T12:00:00.123456000Z", True),
     ("2024-06-01T12:00:00.1234561Z", False), ("2024-06-01 12:00:00,123456789+02:00", False)],
)  # fmt: skip
def test_a_start_time_finer_than_a_microsecond_is_refused_not_cut(tmp_path: Path, start: str, kept: bool) -> None:
    """Python reads six decimals of a second and dropped the rest without a word."""
    result = invoke("export", SCENARIOS / "baselines" / "level.mcap", "-o", tmp_path / "a.kml", "--start-time", start)
    if kept:
        assert result.exit_code == 0, describe(result)
        assert "<when>2024-06-01T12:00:00.123456Z</when>" in (tmp_path / "a.kml").read_text(encoding="utf-8")
    else:
        assert result.exit_code == 2, describe(result)
        assert "a start time is kept to the microsecond (6 decimals of a second)" in result.stderr
        assert not (tmp_path / "a.kml").exists()
