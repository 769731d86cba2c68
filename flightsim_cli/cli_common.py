"""What every flightsim command shares: exit codes, the one-line error, and loading a batch of input files.

Exit codes: 0 success; 1 a run or check failed, or an output could not be written; 2 bad input; 130
interrupted (Ctrl-C, the shell's code for SIGINT), 143 terminated (SIGTERM; :mod:`flightsim_cli.interruption`).
Errors are one line each on stderr, never a traceback.
"""

from __future__ import annotations

import functools
import math
import os
import re
import sys
import time
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any, Literal, NoReturn, Protocol, TypeVar, cast

import click

from flightsim_cli.atomic_files import STANDARD_OUTPUT, destination_kind, is_standard_output, output_problem
from flightsim_cli.file_names import folder_ending, one_line, same_file, same_file_key
from flightsim_cli.limits import (
    MAX_CASES,
    MAX_COMMANDS,
    MAX_LOGS,
    MAX_MEMORY_BYTES,
    MAX_RUNS,
    MAX_STEPS,
    MAX_TRIMS,
    OPTION_NAMES,
    Limits,
    format_bytes,
)

EXIT_FAILED = 1
EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130  # 128 + SIGINT (SIGTERM's 143: flightsim_cli.interruption)


PathKind = Literal["input", "folder", "output"]


class PathParameter(click.Path):
    """A path argument or option, given to the command as a :class:`~pathlib.Path`; an empty one is refused.

    click makes ``Path("")`` of an empty value, which is ``.``: ``-o ""`` wrote into the current folder, and
    ``plot ""`` read a folder named ``.``. An empty value names nothing, so it is bad input (click's usage
    error, exit 2), whatever the option; the current folder is ``.``. ``-`` is the standard output for an
    output file (``--json -``), as it is for most tools (:data:`~flightsim_cli.atomic_files.STANDARD_OUTPUT`,
    which messages name ``the standard output``); for an input or a folder, which cannot be a
    standard stream, it is a usage error (it made a file or folder named ``-``): ``./-`` names such a file.
    An output file written as a folder (``-o new/``, ``-o new/.``) that is no folder is a usage error too: a Path
    drops the ``/``, and a file ``new`` was written; an existing folder is refused by :func:`check_outputs`.
    """

    def __init__(self, kind: PathKind) -> None:
        super().__init__(path_type=Path)
        self.kind = kind

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> Any:
        """``value`` as a Path, unless it is empty; ``-`` as the standard output of an output file."""
        if isinstance(value, str | bytes) and not value:
            self.fail("an empty path names no file or folder (the current folder is '.')", param, ctx)
        if value in ("-", b"-"):
            if self.kind == "output":
                return STANDARD_OUTPUT
            what = "a folder" if self.kind == "folder" else "a file to read"
            self.fail(f"'-' (a standard stream) cannot be {what} here; ./- names a file or folder '-'", param, ctx)
        ending = folder_ending(os.fsdecode(value)) if self.kind == "output" and isinstance(value, str | bytes) else ""
        if ending and not Path(os.fsdecode(value)).is_dir():
            self.fail(f"{os.fsdecode(value)!r} names a folder (it ends in {ending!r}); give a file name", param, ctx)
        return super().convert(value, param, ctx)


InputFile = PathParameter("input")  # a file read; a folder is refused by the reader, in one line with the rest
FolderPath = PathParameter("folder")  # a folder argument or option (existing or not); a file is refused in one line
OutputFile = PathParameter("output")  # a file written ('-': the standard output); a folder is refused by check_outputs


def output_dir_option(what: str, default: Path = Path("out")) -> Callable[[F], F]:
    """The ``-o/--output-dir`` option of a command that writes files into a folder: ``what`` goes there."""
    return click.option(
        "-o", "--output-dir", type=FolderPath, default=default, show_default=True, help=f"Folder for {what}."
    )


class NamedInput(Protocol):
    """A loaded input file (scenario, validation case): its outputs are named after ``name``."""

    @property
    def name(self) -> str: ...  # noqa: D102

    @property
    def path(self) -> Path: ...  # noqa: D102


Loaded = TypeVar("Loaded", bound=NamedInput)
F = TypeVar("F", bound=Callable[..., Any])


class BadInput(SystemExit):
    """Exit 2 on bad input, once its problems are printed; ``problems`` are kept for a ``--junit`` report."""

    def __init__(self, problems: Sequence[str]) -> None:
        super().__init__(EXIT_BAD_INPUT)
        self.problems = tuple(problems)


def bad_input(problems: Sequence[str], prefix: str = "") -> NoReturn:
    """Print every problem to stderr, one line each after ``prefix``, and exit 2 (:class:`BadInput`).

    A problem may be several lines (a file's every problem): each is one problem of the report.
    """
    lines = [line for problem in problems for line in problem.splitlines()]
    click.echo("\n".join(f"{prefix}{line}" for line in lines), err=True)
    raise BadInput(lines)


def fail(message: str, code: int = EXIT_BAD_INPUT) -> NoReturn:
    """Print ``message`` to stderr as an error and exit with ``code`` (2: :func:`bad_input`).

    The message is kept to one line (:func:`~flightsim_cli.file_names.one_line`): a path in it may hold a newline.
    """
    message = one_line(message)
    if code == EXIT_BAD_INPUT:
        bad_input([message], "error: ")
    error_line(message)
    raise SystemExit(code)


def error_line(message: str) -> None:
    """Print ``error: MESSAGE`` to stderr, kept to one line, and go on (what :func:`fail` prints before it exits)."""
    click.echo(f"error: {one_line(message)}", err=True)


def junit_on_bad_input(option: str, command: str) -> Callable[[F], F]:
    """Let ``flightsim COMMAND`` stopped by bad input still write the JUnit report its ``option`` names.

    The report is one error testcase with the one-line message (:func:`~flightsim_cli.junit_report.error_suite`);
    the command still exits 2. Nothing is written when the option was not given, or when the report's own path
    is refused (a problem names it); a usage error in the options themselves (click's) is found before the
    command runs, and writes none.
    """

    def decorate(body: F) -> F:
        @functools.wraps(body)
        def reporting(*args: Any, **kwargs: Any) -> Any:
            started = time.perf_counter()
            try:
                return body(*args, **kwargs)
            except BadInput as stopped:
                path = kwargs.get(option)
                if path is not None and not _refused(path, stopped.problems):
                    _write_error_report(path, command, stopped.problems, time.perf_counter() - started)
                raise

        return cast(F, reporting)

    return decorate


JUNIT_MARK = b"<testsuites"  # what the head of a JUnit report holds: an earlier one may be replaced on bad input
JUNIT_HEAD_BYTES = 4096


def _refused(path: Path, problems: Sequence[str]) -> bool:
    """Whether the report's path is one flightsim does not write, or one that a problem is about.

    Or a file that is not a JUnit report already: the input that would tell what else the command reads is
    bad, so the report may not replace a scenario, a log or a case file (the check of outputs against inputs
    comes after the inputs are read). It says so in a line.
    """
    shown = one_line(str(path))  # as the problems name it
    if output_problem(path) is not None or any(shown in problem for problem in problems):
        return True
    try:
        if not path.is_file():
            return False  # new, or a stream (the standard output, a FIFO, a device)
        with path.open("rb") as stream:
            head = stream.read(JUNIT_HEAD_BYTES)
    except OSError:
        return False  # writing it says what is wrong
    if JUNIT_MARK in head:
        return False
    error_line(f"{shown}: not a JUnit report, so the bad-input report is not written over it")
    return True


def _write_error_report(path: Path, command: str, problems: Sequence[str], time_s: float) -> None:
    """Write the bad-input report; if it cannot be written, say so in one more line (the exit stays 2)."""
    from flightsim_cli.junit_report import error_suite, write_junit  # noqa: PLC0415 - only on bad input

    try:
        write_junit(path, [error_suite(command, problems, time_s)], f"flightsim {command}")
    except OSError as error:
        error_line(f"{path}: the JUnit report cannot be written: {error.strerror or error}")


def counted(count: int, noun: str) -> str:
    """``1 run``, ``2 runs``: ``count`` and ``noun``, plural (an ``s``) unless the count is one."""
    return f"{count} {noun}{'' if count == 1 else 's'}"


NAME_HINT = "give {which} a different 'name'"  # the advice on inputs of one name: {which} is one, or all but one


def load_inputs(
    paths: Sequence[Path],
    load: Callable[[Path], Loaded],
    what: str = "name",
    hint: str = NAME_HINT,
) -> list[Loaded]:
    """Load every file; if any is bad, print all their problems and exit 2 before anything runs.

    A file given twice is refused first; two files of the same name (``what``) are refused too, with ``hint``
    (:func:`check_distinct_names`): their outputs would overwrite each other.
    """
    from flightsim_cli.yaml_source import InputFileError  # noqa: PLC0415 - PyYAML is not needed to list commands

    check_given_once(paths)
    loaded, problems = [], []
    for path in paths:
        try:
            loaded.append(load(path))
        except InputFileError as error:
            problems.append(str(error))
    if problems:
        bad_input(problems)
    check_distinct_names([(item.name, item.path) for item in loaded], what, hint)
    return loaded


def check_given_once(paths: Sequence[Path]) -> None:
    """Exit 2 if one input file is given twice (``a.yaml a.yaml``, ``a.yaml ./a.yaml``, a link to it)."""
    seen: dict[tuple[int, int] | str, Path] = {}
    for path in paths:
        try:
            status = path.stat()
            key: tuple[int, int] | str = (status.st_dev, status.st_ino)
        except OSError:  # the loader says what is wrong with it
            key = same_file_key(str(path.absolute()))
        if (other := seen.get(key)) is not None:
            which = "" if str(path) == str(other) else f" (as {other})"
            fail(f"{path}: is given twice{which}: give each file once")
        seen[key] = path


def check_distinct_names(named: Sequence[tuple[str, Path]], what: str = "name", hint: str = NAME_HINT) -> None:
    """Exit 2 if two inputs have one name, or names that differ only in case (one file on macOS and Windows).

    Every such group of inputs is reported, one line each, in the order of their first inputs, with ``hint``
    (the advice, whose ``{which}`` is ``one`` for a pair and ``all but one`` for more).
    """
    groups: dict[str, list[tuple[str, Path]]] = {}
    for name, path in named:
        groups.setdefault(same_file_key(name), []).append((name, path))
    clashes = [group for group in groups.values() if len(group) > 1]
    if clashes:
        bad_input([one_line(_name_clash(group, what, hint)) for group in clashes], "error: ")


def _name_clash(group: Sequence[tuple[str, Path]], what: str, hint: str) -> str:
    """The line of inputs whose ``what`` (names) is one: a pair names the second against the first."""
    advice = hint.format(which="one" if len(group) == 2 else "all but one")
    overwrite = f"their outputs would overwrite each other ({advice})"
    (first, first_path), *others = group
    if len(others) == 1:
        name, path = others[0]
        same = "is also the" if first == name else f"differs only in case from {first!r}, the"
        return f"{path}: {what} {name!r} {same} {what} of {first_path}: {overwrite}"
    paths = ", ".join(str(path) for _, path in group)
    names = {name for name, _ in group}
    if len(names) == 1:
        return f"{paths}: {what} {first!r} is the {what} of each of these {len(group)}: {overwrite}"
    shown = ", ".join(repr(name) for name, _ in group)
    return f"{paths}: their {what}s {shown} are one {what} but for case: {overwrite}"


def check_outputs(paths: Iterable[Path | None], *, files_only: str = "", binary: str = "") -> None:
    """Exit 2 before any work if an output is one flightsim does not write (:mod:`flightsim_cli.atomic_files`).

    A folder, a block device, a socket, or a name too long for its temporary file. With ``files_only`` (why)
    a character device, a FIFO or a standard stream is refused too: the output must be a file, new or not.
    With ``binary`` (the outputs' binary format: ``Parquet``, ``PNG``), the standard output is refused while it
    is a terminal, which would show the bytes as garbage. An output that is the standard output (``--json -``)
    holds that output alone: what the command prints goes to the standard error from here on
    (:func:`print_to_standard_error`).
    """
    for path in paths:
        if path is None:
            continue
        problem = output_problem(path)
        if problem is None and files_only and _special(path):
            problem = f"is not a regular file: {files_only}"
        if problem is not None:
            fail(f"{path}: {problem}")
        if is_standard_output(path):
            if binary and standard_output_is_terminal():
                fail(f"refusing to write binary {binary} to a terminal: redirect the standard output or give -o FILE")
            print_to_standard_error()


def standard_output_is_terminal() -> bool:
    """Whether this process's standard output (descriptor 1, whatever ``sys.stdout`` is now) is a terminal."""
    return os.isatty(1)


def print_to_standard_error() -> None:
    """What the command prints (its tables, what it wrote) goes to the standard error: an output is on stdout."""
    sys.stdout.flush()
    sys.stdout = sys.stderr


def check_distinct(outputs: Iterable[Path | None], inputs: Iterable[Path | None] = ()) -> None:
    """Exit 2 before any work if an output is also an input, or if two outputs are one file.

    Writing such an output would replace that input (``compare a.mcap b.mcap --json a.mcap``), or the output
    written before it.
    """
    sources = [path for path in inputs if path is not None]
    written: list[Path] = []
    for path in outputs:
        if path is None:
            continue
        if (replaced := input_replaced(path, sources)) is not None:
            fail(f"{path}: {replaced}; give another path")
        for other in written:
            if same_file(path, other):
                fail(f"{path}: is given for two outputs: the second would replace the first; give each its own")
        written.append(path)


def input_replaced(path: Path, inputs: Iterable[Path]) -> str | None:
    """``is an input of this command (INPUT): writing it would replace it`` if ``path`` is one of ``inputs``.

    None if it is none of them.
    """
    for source in inputs:
        if same_file(path, source):
            which = "" if str(path) == str(source) else f" ({source})"
            return f"is an input of this command{which}: writing it would replace it"
    return None


def _special(path: Path) -> bool:
    """Whether ``path`` is written in place (a device, a FIFO) or to a standard stream, not replaced."""
    try:
        return destination_kind(path) != "replace"
    except OSError:
        return False


# --- the limits' options -------------------------------------------------------------------------------------------


class Count(click.ParamType):
    """A positive count, written as an integer or in e notation (``1e9``): steps, commands, cases."""

    name = "N"

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> float:
        """The count as a float (inf is allowed: no limit)."""
        try:
            number = float(value)
        except (TypeError, ValueError):
            self.fail(f"{value!r} is not a number (e.g. 1e9)", param, ctx)
        if math.isnan(number) or number <= 0:
            self.fail(f"{value!r} must be a positive number", param, ctx)
        if not number.is_integer() and not math.isinf(number):  # inf: no limit (1e400)
            self.fail(f"{value!r} is not a whole number: a count of steps, commands, cases, runs or logs", param, ctx)
        return number


_SIZE = re.compile(r"\s*(?P<number>[0-9.]+(?:[eE][+-]?[0-9]+)?)\s*(?P<unit>[a-zA-Z]*)\s*")
_BYTES = {"": 1, "b": 1, "kb": 1e3, "mb": 1e6, "gb": 1e9, "tb": 1e12, "kib": 2**10, "mib": 2**20, "gib": 2**30}


class Size(click.ParamType):
    """A size in bytes: a number with a unit, B, kB, MB, GB, TB (powers of 1000) or KiB, MiB, GiB; bare: bytes."""

    name = "SIZE"

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> float:
        """The size in bytes, finite and positive."""
        if isinstance(value, int | float):
            return float(value)
        match = _SIZE.fullmatch(str(value))
        factor = _BYTES.get(match["unit"].lower()) if match else None
        if match is None or factor is None:
            self.fail(f"{value!r} is not a size (e.g. 400MB, 2GB, 1.5GiB)", param, ctx)
        size = float(match["number"]) * factor
        if math.isinf(size):  # 1e400MB, or 1e300TB past the largest float: not taken as no limit
            self.fail(f"{value!r} is not a finite size (e.g. 400MB, 2GB, 1.5GiB)", param, ctx)
        if not size > 0:
            self.fail(f"{value!r} must be a positive size", param, ctx)
        if size < 1:  # '0.5': half a byte, no limit anything could be within
            self.fail(f"{value!r} is less than a byte: give the unit (e.g. 0.5GB)", param, ctx)
        return size


# tcp://HOST:PORT, HOST a name, an IPv4 address or an IPv6 one in brackets: the addresses the README documents
_SCHEDULER = re.compile(r"tcp://(?P<host>\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9._-]+):(?P<port>[0-9]+)")
MAX_PORT = 65_535  # the largest TCP port


class SchedulerAddress(click.ParamType):
    """A Dask scheduler's address, ``tcp://HOST:PORT`` (as ``dask scheduler`` prints it), checked before anything runs.

    Dask reads other schemes (``inproc://`` of its own process, ``ucx://``, ``tls://`` with certificates) that
    a sweep's separate cluster cannot be reached by, and says so in its internals' words.
    """

    name = "ADDRESS"

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> str:
        """The address as given, if it is ``tcp://HOST:PORT`` with a port from 1 to 65535."""
        text = str(value)
        match = _SCHEDULER.fullmatch(text)
        if match is None:
            self.fail(
                f"{text!r} is not a Dask scheduler's address: write tcp://HOST:PORT, e.g. tcp://10.0.0.5:8786",
                param,
                ctx,
            )
        if not 1 <= int(match["port"]) <= MAX_PORT:
            self.fail(f"{text!r}: the port must be from 1 to {MAX_PORT:,}, got {match['port']}", param, ctx)
        return text


_LIMIT_OPTIONS: dict[str, tuple[click.ParamType, Any, str]] = {
    "max_steps": (
        Count(),
        MAX_STEPS,
        "Refuse a flight of more integration steps (duration / dt) than this, before it runs "
        "(a validation call: the steps of all its flights).",
    ),
    "max_memory_bytes": (
        Size(),
        format_bytes(MAX_MEMORY_BYTES),
        "Refuse input whose estimated peak memory (logged samples, turbulence series, script, logs read back) "
        "is more than this, before anything runs or is written.",
    ),
    "max_commands": (Count(), MAX_COMMANDS, "Refuse a scenario whose script holds more commands than this."),
    "max_cases": (Count(), MAX_CASES, "Refuse to fly more validation cases than this (a grid's every point)."),
    "max_runs": (Count(), MAX_RUNS, "Refuse a sweep of more runs than this (grid points times samples)."),
    "max_logs": (Count(), MAX_LOGS, "Refuse to write more logs of a sweep's runs than this (--logs)."),
    "max_trims": (
        Count(),
        MAX_TRIMS,
        "Refuse a calibration of more JSBSim trims than this (every speed at every altitude and weight, the stall "
        "searches, the reference), before any.",
    ),
}


def limit_options(*names: str) -> Callable[[F], F]:
    """Options that change the limits ``names`` (fields of :class:`~flightsim_cli.limits.Limits`).

    The command receives them as one ``limits`` argument. Put this decorator nearest the function.
    """

    def decorate(command: F) -> F:
        @functools.wraps(command)
        def with_limits(*args: Any, **kwargs: Any) -> Any:
            values = {name: kwargs.pop(name) for name in names}
            return command(*args, limits=Limits(**values), **kwargs)

        wrapped: Any = with_limits
        for name in reversed(names):
            kind, default, text = _LIMIT_OPTIONS[name]
            option = click.option(OPTION_NAMES[name], name, type=kind, default=default, show_default=True, help=text)
            wrapped = option(wrapped)
        return cast(F, wrapped)

    return decorate
