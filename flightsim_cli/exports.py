"""A flightsim log in the formats other tools read: CSV, Parquet, KML (Google Earth) and Tacview ACMI 2.2.

Every export is written from the log alone (:func:`~flightsim_cli.mcap_log.read_log`, with the columns as the
log holds them), atomically (:func:`~flightsim_cli.atomic_files.atomic_output`), and is the same bytes for the
same log and start time: nothing else goes in.

* **CSV** and **Parquet**: a row per logged sample of ``/aircraft/state``, a column per state field, named as the
  log names it, unit included (:data:`~flightsim_cli.mcap_log.LOGGED_COLUMNS`: ``time_s``, ``altitude_m``,
  ``pitch_deg``, ``roll_rate_degps``, ``lift_coefficient`` ...), in the log's order, each value the log's own
  float64. CSV writes each as Python's shortest repr (it reads back to the same float; ``nan``, ``inf``); Parquet
  (pyarrow, zstd) as ``double`` columns whose field metadata holds ``unit`` and ``description``, the schema's
  metadata the log's ``flightsim`` record.
* **KML** (OGC KML 2.2 with Google's ``gx`` extension, https://developers.google.com/kml/documentation/kmlreference):
  the flight as one ``gx:Track`` (a ``<when>`` and a ``<gx:coord>`` per sample), ``altitudeMode absolute``, and
  a start and an end placemark.
* **ACMI** (Tacview's text format 2.2, https://www.tacview.net/documentation/acmi/en/): the header
  ``FileType=text/acmi/tacview``, ``FileVersion=2.2``, the global properties ``ReferenceTime``, ``Title`` and
  ``DataRecorder``, then a time frame ``#SECONDS`` per sample in which the aircraft (object :data:`AIRCRAFT_ID`,
  hexadecimal as Tacview wants) is placed with ``T=Longitude|Latitude|Altitude|Roll|Pitch|Yaw`` (deg, deg, m,
  deg, deg, deg; Tacview's roll is positive right wing down, its pitch nose up and its yaw clockwise from true
  north: the log's ``bank_deg``, ``pitch_deg`` and ``heading_deg`` as they are), its ``Name`` (the scenario) and
  ``Type=Air+FixedWing`` given in the first frame; each of the log's ``/events`` is a generic Tacview event,
  ``0,Event=Message|AIRCRAFT_ID|[kind] text``, in the frame of its time. Positions are printed to
  :data:`ACMI_DEGREE_DECIMALS` decimals of a degree (1.1 mm of latitude) and :data:`ACMI_METRE_DECIMALS` of a
  metre, angles to :data:`ACMI_ANGLE_DECIMALS` decimals.

Positions on the map (KML and ACMI): latitude and longitude are the log's ``/gps`` fix, computed again as the
log computed it (:func:`~flightsim_cli.mcap_log.geodetic_position` of the logged east, north and altitude
from the log's origin). Of a log written on another machine they can differ from its fix in the last bit:
numpy's vector code for the ellipsoid's trigonometry is not the same on every CPU (AVX-512 or not). The altitude
is above mean sea level, the origin's altitude plus the log's ``altitude_m`` (the flat
world's ground is at the origin's altitude), not ``/gps``'s height over the tangent plane, which rises with
the distance from the origin (2.5 m after 5.6 km): a level flight stays level in Google Earth and Tacview.

Times: sample ``t`` (the log's time, whole nanoseconds) is the moment ``start + t``, written in ISO 8601 UTC
(``1970-01-01T00:00:10.05Z``). The caller gives the start; ``flightsim export`` takes 1970-01-01T00:00:00Z
unless told otherwise (``--start-time``): the log's time 0 as MCAP counts its log times (and Foxglove shows
them), since a flightsim log holds no date (nothing of the wall clock goes into it).
"""

from __future__ import annotations

import csv
import heapq
import xml.etree.ElementTree as ET
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from datetime import UTC, datetime, timedelta
from pathlib import Path
from typing import IO

import numpy as np

from flightsim_cli.atomic_files import atomic_output
from flightsim_cli.core.trajectory import Event
from flightsim_cli.mcap_log import (
    LOGGED_COLUMNS,
    METADATA_NAME,
    NS_PER_S,
    LoggedFlight,
    geodetic_position,
    log_origin,
    sample_times_ns,
)
from flightsim_cli.xml_text import xml_safe

KML_NAMESPACE = "http://www.opengis.net/kml/2.2"
GX_NAMESPACE = "http://www.google.com/kml/ext/2.2"
TRACK_COLOR = "ff00aaff"  # KML colour aabbggrr: opaque orange
TRACK_WIDTH_PX = 3

CSV_BLOCK_ROWS = 4096  # rows turned into text at a time

AIRCRAFT_ID = "1"  # the aircraft's Tacview object id (hexadecimal; 0 is the recording itself)
AIRCRAFT_TYPE = "Air+FixedWing"
ACMI_DEGREE_DECIMALS = 8  # longitude and latitude: 1e-8 deg is 1.1 mm of latitude
ACMI_METRE_DECIMALS = 3  # altitude: mm
ACMI_ANGLE_DECIMALS = 3  # roll, pitch, yaw (deg)


class ExportError(Exception):
    """A log that cannot be exported to a format (``str(error)`` is ``"FILE: message"``)."""


@dataclass(frozen=True)
class Track:
    """The flight on the map: what KML and ACMI show, sample by sample.

    ``times_ns`` from the start (int64); ``longitude_deg``, ``latitude_deg`` (WGS 84, the ``/gps`` fix),
    ``altitude_msl_m`` (the origin's altitude plus the log's altitude); ``roll_deg``, ``pitch_deg``, ``yaw_deg``
    (the log's bank, pitch and heading); the log's ``events``; ``start``, the moment of time 0 (UTC); ``name``
    and ``description``, the scenario's; ``recorder``, the flightsim that wrote the log.
    """

    name: str
    description: str
    recorder: str
    start: datetime
    times_ns: np.ndarray
    longitude_deg: np.ndarray
    latitude_deg: np.ndarray
    altitude_msl_m: np.ndarray
    roll_deg: np.ndarray
    pitch_deg: np.ndarray
    yaw_deg: np.ndarray
    events: tuple[Event, ...]


def export_log(path: Path, export_format: str, flight: LoggedFlight, log: Path, start: datetime) -> None:
    """Write ``flight`` (read from ``log`` with its logged columns) to ``path`` as ``export_format``.

    ``start``: the moment (timezone-aware) of the log's time 0, for KML and ACMI. Raises :class:`ExportError`
    for a log the format cannot show (a position that is not finite, a start so late that the flight would end
    after the year 9999), :class:`~flightsim_cli.mcap_log.LogError` for a log without a valid origin, and
    ``OSError`` for a failed write (the earlier file at ``path`` is kept).
    """
    logged = _logged(flight)
    if export_format == "csv":
        write_csv(path, logged)
    elif export_format == "parquet":
        write_parquet(path, logged, flight.metadata.get(METADATA_NAME, {}))
    elif export_format in ("kml", "acmi"):
        writer = write_kml if export_format == "kml" else write_acmi
        writer(path, flight_track(log, flight, start))
    else:
        raise ValueError(f"unknown export format {export_format!r}")


def _logged(flight: LoggedFlight) -> dict[str, np.ndarray]:
    if flight.logged is None:
        raise ValueError("an export needs the logged columns: read_log(path, logged=True)")
    return flight.logged


# --- tables ------------------------------------------------------------------------------------------------


def write_csv(path: Path, logged: Mapping[str, np.ndarray]) -> None:
    """The logged columns as CSV: a header of their names, then a row per sample, each value its repr.

    Written :data:`CSV_BLOCK_ROWS` rows at a time (as Python floats: 24 bytes each and more, a row 1 kB).
    """
    names = [column.logged_name for column in LOGGED_COLUMNS]
    samples = len(logged["time_s"])
    with atomic_output(path, "w") as stream:
        writer = csv.writer(stream, lineterminator="\n")
        writer.writerow(names)
        for start in range(0, samples, CSV_BLOCK_ROWS):
            block = (logged[name][start : start + CSV_BLOCK_ROWS].tolist() for name in names)
            writer.writerows(map(_reprs, zip(*block, strict=True)))


def _reprs(row: tuple[float, ...]) -> list[str]:
    return [repr(value) for value in row]


def write_parquet(path: Path, logged: Mapping[str, np.ndarray], metadata: Mapping[str, str]) -> None:
    """The logged columns as Parquet (zstd): ``double`` columns with their unit and description as field metadata."""
    import pyarrow as pa  # noqa: PLC0415 - pyarrow is large: only a Parquet export loads it
    import pyarrow.parquet as pq  # noqa: PLC0415

    fields = [
        pa.field(c.logged_name, pa.float64(), nullable=False, metadata={"unit": c.unit, "description": c.description})
        for c in LOGGED_COLUMNS
    ]
    arrays = [pa.array(logged[c.logged_name], type=pa.float64()) for c in LOGGED_COLUMNS]
    table = pa.Table.from_arrays(arrays, schema=pa.schema(fields, metadata=dict(sorted(metadata.items()))))
    with atomic_output(path) as stream:
        pq.write_table(table, stream, compression="zstd")


# --- the flight on the map ---------------------------------------------------------------------------------


def flight_track(log: Path, flight: LoggedFlight, start: datetime) -> Track:
    """The :class:`Track` of ``flight`` (read from ``log`` with its logged columns), time 0 at ``start``."""
    logged = _logged(flight)
    origin = log_origin(log, flight.metadata)
    east, north, altitude = logged["east_m"], logged["north_m"], logged["altitude_m"]
    angles = logged["bank_deg"], logged["pitch_deg"], logged["heading_deg"]
    times_ns = sample_times_ns(logged["time_s"])
    unplaced = ~np.isfinite(np.stack([east, north, altitude, *angles])).all(axis=0)
    if unplaced.any():
        first = int(np.argmax(unplaced))
        raise ExportError(
            f"{log}: the sample at t = {times_ns[first] / NS_PER_S:.9g} s has no finite position or attitude, "
            "which a map export needs at every sample"
        )
    try:
        utc_text(start, int(times_ns[-1]))
    except OverflowError as error:
        raise ExportError(
            f"{log}: starting at {utc_text(start, 0)}, the flight would end after the year 9999"
        ) from error
    latitude, longitude, _ = geodetic_position(east, north, altitude, origin)
    off_map = ~(np.isfinite(latitude) & np.isfinite(longitude))
    if off_map.any():
        at_origin = geodetic_position(np.zeros(1), np.zeros(1), np.zeros(1), origin)
        if not (np.isfinite(at_origin[0]).all() and np.isfinite(at_origin[1]).all()):
            raise ExportError(
                f"{log}: its world origin (altitude {origin[2]:.6g} m) is too far from the ellipsoid to have a "
                "latitude and longitude, which a map export needs"
            )
        first = int(np.argmax(off_map))
        raise ExportError(
            f"{log}: the sample at t = {times_ns[first] / NS_PER_S:.9g} s is too far from the origin to have a "
            f"latitude and longitude (east {east[first]:.6g} m, north {north[first]:.6g} m, up {altitude[first]:.6g} m)"
        )
    meta = flight.metadata.get(METADATA_NAME, {})
    return Track(
        name=meta.get("scenario", log.stem),
        description=meta.get("description", ""),
        recorder=f"flightsim {meta.get('flightsim_version', '')}".strip(),
        start=start,
        times_ns=times_ns,
        longitude_deg=longitude,
        latitude_deg=latitude,
        altitude_msl_m=origin[2] + altitude,
        roll_deg=angles[0],
        pitch_deg=angles[1],
        yaw_deg=angles[2],
        events=flight.events,
    )


def utc_text(start: datetime, offset_ns: int) -> str:
    """The moment ``offset_ns`` after ``start`` in ISO 8601 UTC: ``2024-06-01T12:00:10.05Z`` (to the ns, no zeros).

    Raises ``OverflowError`` past the year 9999.
    """
    utc = start.astimezone(UTC).replace(tzinfo=None)
    seconds, nanoseconds = divmod(offset_ns + utc.microsecond * 1000, NS_PER_S)
    moment = utc.replace(microsecond=0) + timedelta(seconds=seconds)
    fraction = f"{nanoseconds:09d}".rstrip("0")
    return f"{moment.isoformat(timespec='seconds')}{'.' + fraction if fraction else ''}Z"


def _seconds_text(time_ns: int) -> str:
    """A time in ns as seconds, exactly and without trailing zeros: ``0``, ``0.05``, ``12.345678901``."""
    seconds, nanoseconds = divmod(time_ns, NS_PER_S)
    fraction = f"{nanoseconds:09d}".rstrip("0")
    return f"{seconds}.{fraction}" if fraction else str(seconds)


# --- KML -----------------------------------------------------------------------------------------------------


def write_kml(path: Path, track: Track) -> None:
    """``track`` as KML: a ``gx:Track`` (absolute altitudes, a time per sample) and start and end placemarks."""
    ET.register_namespace("", KML_NAMESPACE)
    ET.register_namespace("gx", GX_NAMESPACE)
    root = ET.Element(_kml("kml"))
    document = _child(root, "Document")
    _child(document, "name", track.name)
    if track.description:
        _child(document, "description", track.description)
    style = _child(document, "Style", id="track")
    line = _child(style, "LineStyle")
    _child(line, "color", TRACK_COLOR)
    _child(line, "width", str(TRACK_WIDTH_PX))
    placemark = _child(document, "Placemark")
    _child(placemark, "name", track.name)
    _child(placemark, "styleUrl", "#track")
    flown = _child(placemark, f"{{{GX_NAMESPACE}}}Track")
    _child(flown, "altitudeMode", "absolute")
    for time_ns in track.times_ns.tolist():
        _child(flown, "when", utc_text(track.start, time_ns))
    for position in zip(*_positions(track), strict=True):
        _child(flown, f"{{{GX_NAMESPACE}}}coord", " ".join(map(repr, position)))
    for label, index in (("start", 0), ("end", len(track.times_ns) - 1)):
        _point(document, track, label, index)
    tree = ET.ElementTree(root)
    ET.indent(tree)
    with atomic_output(path) as stream:
        tree.write(stream, encoding="utf-8", xml_declaration=True)


def _kml(tag: str) -> str:
    return tag if tag.startswith("{") else f"{{{KML_NAMESPACE}}}{tag}"


def _child(parent: ET.Element, tag: str, text: str | None = None, **attributes: str) -> ET.Element:
    element = ET.SubElement(parent, _kml(tag), attributes)
    element.text = None if text is None else xml_safe(text)
    return element


def _positions(track: Track) -> tuple[list[float], list[float], list[float]]:
    """Longitudes, latitudes (deg) and altitudes above MSL (m) as Python floats: the order KML writes them."""
    return track.longitude_deg.tolist(), track.latitude_deg.tolist(), track.altitude_msl_m.tolist()


def _point(document: ET.Element, track: Track, label: str, index: int) -> None:
    """A placemark ``label`` at sample ``index``: its time and position."""
    placemark = _child(document, "Placemark")
    _child(placemark, "name", label)
    time_ns = int(track.times_ns[index])
    _child(placemark, "description", f"t = {_seconds_text(time_ns)} s, {track.altitude_msl_m[index]:.1f} m above MSL")
    _child(_child(placemark, "TimeStamp"), "when", utc_text(track.start, time_ns))
    point = _child(placemark, "Point")
    _child(point, "altitudeMode", "absolute")
    position = (track.longitude_deg[index], track.latitude_deg[index], track.altitude_msl_m[index])
    _child(point, "coordinates", ",".join(repr(float(value)) for value in position))


# --- ACMI ----------------------------------------------------------------------------------------------------


def write_acmi(path: Path, track: Track) -> None:
    """``track`` as Tacview ACMI 2.2 text (UTF-8, LF line ends)."""
    with atomic_output(path, "w") as stream:
        _write_lines(stream, acmi_lines(track))


def _write_lines(stream: IO[str], lines: Iterator[str]) -> None:
    for line in lines:
        stream.write(line)
        stream.write("\n")


def acmi_lines(track: Track) -> Iterator[str]:
    """The lines of the ACMI file of ``track``: header, global properties, then the frames in time order.

    A frame ``#SECONDS`` for each sample time and each event time (an event at a sample's time is in its frame,
    after the aircraft's line).
    """
    yield "FileType=text/acmi/tacview"
    yield "FileVersion=2.2"
    yield f"0,ReferenceTime={utc_text(track.start, 0)}"
    yield f"0,Title={acmi_text(track.name)}"
    yield f"0,DataRecorder={acmi_text(track.recorder)}"
    if track.description:
        yield f"0,Comments={acmi_text(track.description)}"
    transforms = list(map(_transform_formatter(), zip(*_positions(track), *_attitudes(track), strict=True)))
    events = sorted(((round(event.time_s * NS_PER_S), event) for event in track.events), key=lambda item: item[0])
    samples = ((time_ns, 0, index) for index, time_ns in enumerate(track.times_ns.tolist()))
    frame_ns = None
    for time_ns, is_event, index in heapq.merge(samples, ((t, 1, i) for i, (t, _) in enumerate(events))):
        if time_ns != frame_ns:
            yield f"#{_seconds_text(time_ns)}"
            frame_ns = time_ns
        if is_event:
            yield f"0,Event=Message|{AIRCRAFT_ID}|{acmi_text(f'[{events[index][1].kind}] {events[index][1].text}')}"
        elif index == 0:
            yield f"{AIRCRAFT_ID},T={transforms[index]},Name={acmi_text(track.name)},Type={AIRCRAFT_TYPE}"
        else:
            yield f"{AIRCRAFT_ID},T={transforms[index]}"


def _attitudes(track: Track) -> tuple[list[float], list[float], list[float]]:
    """Roll, pitch and yaw (deg) as Python floats: the order of Tacview's ``T``."""
    return track.roll_deg.tolist(), track.pitch_deg.tolist(), track.yaw_deg.tolist()


def _transform_formatter() -> Callable[[tuple[float, ...]], str]:
    """Formats ``(longitude, latitude, altitude, roll, pitch, yaw)`` as the value of ``T``."""
    decimals = (ACMI_DEGREE_DECIMALS,) * 2 + (ACMI_METRE_DECIMALS,) + (ACMI_ANGLE_DECIMALS,) * 3
    pattern = "|".join(f"{{{i}:.{n}f}}" for i, n in enumerate(decimals))
    return lambda values: pattern.format(*values)


def acmi_text(text: str) -> str:
    r"""``text`` as an ACMI text property: ``\`` doubled, ``,`` escaped (``\,``), each line end escaped by a ``\``.

    A backslash left as it is escaped what follows it: a description ending in one (``C:\flights\``) joined the
    next line, the first frame's, to the comment. Control characters (a NUL, an ESC) are written as Python writes
    them (:func:`~flightsim_cli.xml_text.xml_safe`).
    """
    escaped = xml_safe(text).replace("\\", "\\\\").replace(",", "\\,")
    return escaped.replace("\r\n", "\n").replace("\n", "\\\n")
