"""``flightsim export LOG.mcap --to csv|parquet|kml|acmi [-o FILE]``: a log for other tools.

The writers are :mod:`flightsim_cli.exports`. Only the options are here, so that listing the commands stays
light: the log's reader, numpy and pyarrow are imported when the command runs.

Bad input is one line on stderr and exit 2, before anything is written: a missing or unreadable log, a file
that is not a flightsim log or is of an older log format, a format that is not one of :data:`SUFFIXES`, an
output that cannot be written (a folder, a name too long, a file where its folder should be) or that is the log
itself. A write that fails (no permission, a full disk) exits 1, as every command's does; a missing folder is
created, as every output's is. Either way the earlier file at the output is kept. Ctrl-C (or SIGTERM) says
whether the export was already in place (:func:`interrupted_export`), exit 130 (143).
"""

from __future__ import annotations

import re
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import click

from flightsim_cli import interruption
from flightsim_cli.atomic_files import OutputsInterrupted, not_written, outputs_in_turn, this_runs, write_failure
from flightsim_cli.cli_common import (
    EXIT_FAILED,
    InputFile,
    OutputFile,
    check_distinct,
    check_outputs,
    fail,
    limit_options,
)
from flightsim_cli.interruption import stopped
from flightsim_cli.limits import PARQUET_BYTES, Limits

SUFFIXES = {"csv": ".csv", "parquet": ".parquet", "kml": ".kml", "acmi": ".acmi"}  # format -> the default suffix
FORMATS = tuple(SUFFIXES)
BINARY_FORMATS = {"parquet": "Parquet"}  # format -> its name: not written to a terminal (the others are text)
START = "1970-01-01T00:00:00Z"  # the log's time 0 by default: MCAP's log time 0 (the Unix epoch), Foxglove's too


_SECONDS_FRACTION = re.compile(r"[Tt ]\d\d:?\d\d:?\d\d[.,](?P<digits>\d+)")  # Python reads 6 digits, cuts the rest


class UtcTime(click.ParamType):
    """A moment in ISO 8601: ``2024-06-01T12:00:00Z``, or with an offset (``+02:00``); without one, UTC."""

    name = "TIME"

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> datetime:
        """The moment, timezone-aware."""
        if isinstance(value, datetime):
            return value
        text = str(value).strip()
        fraction = _SECONDS_FRACTION.search(text)
        if fraction is not None and fraction["digits"][6:].strip("0"):
            self.fail(f"{value!r}: a start time is kept to the microsecond (6 decimals of a second)", param, ctx)
        try:  # Python 3.10's fromisoformat does not read "Z"
            moment = datetime.fromisoformat(text[:-1] + "+00:00" if text[-1:] in ("Z", "z") else text)
        except ValueError:
            self.fail(f"{value!r} is not an ISO 8601 time (e.g. 2024-06-01T12:00:00Z)", param, ctx)
        moment = moment if moment.tzinfo is not None else moment.replace(tzinfo=UTC)
        try:
            moment.astimezone(UTC)
        except OverflowError:  # 0001-01-01T00:00+14:00 is before year 1 in UTC
            self.fail(f"{value!r} is outside the years 1 to 9999 in UTC", param, ctx)
        return moment


@click.command()
@click.argument("log", type=InputFile)
@click.option(
    "--to",
    "export_format",
    metavar="|".join(FORMATS),
    default=None,
    help="The format (default: from the suffix of -o).",
)
@click.option(
    "-o",
    "--output",
    type=OutputFile,
    default=None,
    help="The file to write (default: beside the log, its name with the format's suffix: .csv .parquet .kml .acmi).",
)
@click.option(
    "--start-time",
    type=UtcTime(),
    default=START,
    show_default=True,
    help="The moment of the log's time 0, for KML's and ACMI's times (UTC unless an offset is given).",
)
@limit_options("max_memory_bytes")
def export(log: Path, export_format: str | None, output: Path | None, start_time: datetime, limits: Limits) -> None:
    """Write LOG (an MCAP file written by flightsim) as CSV, Parquet, KML (Google Earth) or Tacview ACMI.

    CSV and Parquet: a row per logged sample, a column per state field (named with its unit, as in the log).
    KML: the track with its times at absolute altitude, start and end placemarks. ACMI: the aircraft's position
    and attitude at every sample, the log's events as Tacview events.
    """
    from flightsim_cli.cli import check_logs_fit
    from flightsim_cli.exports import ExportError, export_log
    from flightsim_cli.mcap_log import LogError, read_log

    chosen = _chosen_format(export_format, output)
    target = output if output is not None else log.with_suffix(SUFFIXES[chosen])
    check_outputs([target], binary=BINARY_FORMATS.get(chosen, ""))
    check_distinct([target], [log])
    check_logs_fit([log], limits, extra_bytes=PARQUET_BYTES if chosen == "parquet" else 0.0)
    try:
        with outputs_in_turn([target]) as written:
            export_log(target, chosen, read_log(log, logged=True), log, start_time)
            written.append(target)
            click.echo(f"{chosen}: {target}")  # on stderr when the export is on stdout (check_outputs)
    except OutputsInterrupted as stop:
        fail(interrupted_export(stop), interruption.exit_code())
    except (LogError, ExportError) as error:
        fail(str(error))
    except OSError as error:
        fail(write_failure(error, "", target), EXIT_FAILED)


def interrupted_export(stop: OutputsInterrupted) -> str:
    """What an export stopped by a signal says: that its file is complete, or that it was not written.

    ``interrupted after the export was written: out/a.csv is this run's`` (the signal came once it was renamed into
    place), or ``interrupted: out/a.csv was not written (an earlier file, if any, is kept)``.
    """
    if stop.written:
        return f"{stopped()} after the export was written: {this_runs(stop.written)}"
    return f"{stopped()}: {not_written(stop.unwritten)}"


def _chosen_format(export_format: str | None, output: Path | None) -> str:
    """The format asked for, or the one the output's suffix names; exit 2 when there is none.

    An output whose suffix is another export format's (``--to csv -o track.kml``) is refused: the file would
    hold CSV under a name every program opens as KML.
    """
    suffix = output.suffix.lower().lstrip(".") if output is not None else ""
    if export_format is not None:
        if export_format.lower() not in FORMATS:
            fail(f"--to {export_format!r}: not an export format; choose one of {', '.join(FORMATS)}")
        if suffix in FORMATS and suffix != export_format.lower():
            fail(
                f"--to {export_format}: the output {output} is named as {suffix.upper()}, another format; "
                f"name it {SUFFIXES[export_format.lower()]}, or leave out --to"
            )
        return export_format.lower()
    if suffix not in FORMATS:
        fail(f"give the format: --to {'|'.join(FORMATS)} (or an -o FILE ending in .csv, .parquet, .kml or .acmi)")
    return suffix
