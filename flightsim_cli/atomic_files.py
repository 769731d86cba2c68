"""Writing output files so that a failed or interrupted run never leaves a half-written one behind.

How an output is written depends on what its path is when the writing starts (``os.stat``, which looks
through symbolic links):

* **a new path, a regular file, or a symbolic link to a regular file (or to nothing)**: written to a temporary
  file beside it and renamed over it only when complete (``os.replace``, atomic on POSIX and Windows), so an
  earlier good file survives any failure, Ctrl-C included. A link is replaced by the new file, like ``mv``
  does; the file it pointed to is not touched, so nothing is written outside the destination's folder.
* **this process's standard output or error** (``/dev/stdout``, ``/dev/fd/2``, ``/proc/self/fd/1``, or any
  path to the same file, pipe or terminal): written to that stream, after what the command printed before.
* **a character device** (``/dev/null``, a terminal, ``/dev/full``) **or a FIFO**, or a link to one: opened and
  written in place, never replaced or created. A FIFO waits for its reader, as a shell's ``>`` does. Such a
  write is not atomic: a reader may see part of an output when a later write fails.
* **a folder, a block device, a socket**, or a link to one: refused (:class:`RefusedOutputError`); commands check
  their outputs with :func:`output_problem` before doing any work.

A write error (``ENOSPC``, ``EIO``) is an ``OSError`` naming the destination, and leaves no temporary behind.

Temporary files are named ``.NAME.HOST-PID-RANDOM.partial``: NAME the destination's file name, HOST eight hex
digits of a hash of this machine's name, PID the writing process, RANDOM eight hex digits. A process killed
outright (``kill -9``, a power cut) cannot remove its temporary; :func:`remove_stale_temporaries` removes the
stale ones of a destination before it is written again: only names of exactly that pattern, regular files
owned by this user, written on this machine by a process that no longer runs.
"""

from __future__ import annotations

import contextlib
import errno
import functools
import hashlib
import io
import os
import re
import secrets
import socket
import stat
import sys
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import IO, Any, Literal

from flightsim_cli.file_names import same_file
from flightsim_cli.process import CLOSED_AT_START, discard_standard_output

TEMPORARY_SUFFIX = ".partial"
DEFAULT_NAME_MAX = 255  # bytes in a file name: ext4, XFS, APFS, NTFS (UTF-16 units); where pathconf cannot tell
_PID_DIGITS = 10  # the most a process id takes in a temporary's name (Linux's pid_max is 4194304)

Kind = Literal["replace", "stream", "in_place"]


STANDARD_OUTPUT_NAME = "the standard output"  # how messages name an output given as '-'


class StandardOutputPath(type(Path())):  # type: ignore[misc]  # PosixPath: the concrete Path of this system
    """An output given as ``-``: the system opens ``/dev/stdout``; messages name it ``the standard output``.

    ``os.fspath()`` is ``/dev/stdout``, so that it is looked at and written as that stream; ``str()``, what every
    message, table and error's file name shows, is :data:`STANDARD_OUTPUT_NAME` (the user wrote no path). It is
    used whole: a stream has no folder, and no figure is put beside it (such outputs must be regular files).
    """

    def __str__(self) -> str:
        """``the standard output``."""
        return STANDARD_OUTPUT_NAME

    def __fspath__(self) -> str:
        """``/dev/stdout``, the path the system opens."""
        return super().__str__()

    def __repr__(self) -> str:
        """``StandardOutputPath('/dev/stdout')``."""
        return f"{type(self).__name__}({os.fspath(self)!r})"


STANDARD_OUTPUT = StandardOutputPath("/dev/stdout")  # what an output file given as '-' is


class RefusedOutputError(OSError):
    """A destination flightsim does not write: a folder, a block device, a socket (``strerror`` says which)."""


class OutputsInterrupted(KeyboardInterrupt):
    """Ctrl-C (or SIGTERM) while a command wrote its outputs one after the other, each atomically.

    ``written`` are this run's files already, ``unwritten`` the rest, not written: each keeps the file it had,
    if any. :meth:`describe` says so, so that the message names what was replaced.
    """

    def __init__(self, written: list[Path], unwritten: list[Path]) -> None:
        super().__init__()
        self.written, self.unwritten = written, unwritten

    def describe(self) -> str:
        """``out/a.mcap is this run's; out/a.png was not written (an earlier file, if any, is kept)``."""
        return outputs_left(self.written, self.unwritten)


class OutputWriteError(OSError):
    """Writing one of a command's outputs, one after the other, failed (a full disk, a folder not writable).

    The error of that output, with ``written``, this run's files already, and ``unwritten``, the rest.
    """

    def __init__(self, error: OSError, written: list[Path], unwritten: list[Path]) -> None:
        super().__init__(error.errno, error.strerror, error.filename)
        self.error, self.written, self.unwritten = error, written, unwritten

    def describe(self) -> str:
        """``out/a.mcap is this run's; out/a.png was not written (...)``, or that none was replaced."""
        return outputs_left(self.written, self.unwritten)


def outputs_left(written: Sequence[Path], unwritten: Sequence[Path]) -> str:
    """What a command stopped between its outputs left: which are this run's, which were not written."""
    if not written:
        return "no output was replaced (an earlier file, if any, is kept)"
    return "; ".join(part for part in (this_runs(written), not_written(unwritten)) if part)


def this_runs(paths: Sequence[Path]) -> str:
    """``a and b are this run's`` (empty for no path): outputs written before an interruption."""
    return f"{' and '.join(map(str, paths))} {'is' if len(paths) == 1 else 'are'} this run's" if paths else ""


def not_written(paths: Sequence[Path]) -> str:
    """``a was not written (an earlier file, if any, is kept)`` (empty for no path): outputs an interruption left."""
    if not paths:
        return ""
    verb = "was" if len(paths) == 1 else "were"
    return f"{' and '.join(map(str, paths))} {verb} not written (an earlier file, if any, is kept)"


@contextlib.contextmanager
def outputs_in_turn(paths: list[Path]) -> Iterator[list[Path]]:
    """The list to append each of ``paths`` to once it is written.

    An interruption is :class:`OutputsInterrupted`, a failure to write one :class:`OutputWriteError`: each says
    which of ``paths`` are this run's. Those are the ones appended, and those whose name is another file than
    at the start: a file renamed into place counts as written even when the interruption came before its append.
    """
    before = {path: _named_file(path) for path in paths}
    written: list[Path] = []
    try:
        yield written
    except KeyboardInterrupt as interruption:
        if isinstance(interruption, OutputsInterrupted):
            raise
        raise OutputsInterrupted(*_split(paths, written, before)) from None
    except OSError as error:
        if isinstance(error, OutputWriteError):
            raise
        raise OutputWriteError(error, *_split(paths, written, before)) from error


def _split(
    paths: list[Path], written: list[Path], before: dict[Path, tuple[int, int] | None]
) -> tuple[list[Path], list[Path]]:
    """``paths`` as this run's (appended to ``written``, or another file than ``before``) and the others."""
    done = [path for path in paths if path in written or _named_file(path) != before[path]]
    return done, [path for path in paths if path not in done]


def _named_file(path: Path) -> tuple[int, int] | None:
    """The file that the name ``path`` is now (its device and inode; a link not followed), None for none."""
    try:
        status = path.lstat()
    except OSError:
        return None
    return status.st_dev, status.st_ino


# --- what a destination is ---------------------------------------------------------------------------------


def destination_kind(path: Path) -> Kind:
    """How ``path`` is written: ``replace`` (temporary and rename), ``stream`` (a standard stream), ``in_place``.

    Raises :class:`RefusedOutputError` for a folder, a block device or a socket (or a link to one).
    """
    try:
        status = path.stat()
    except (FileNotFoundError, NotADirectoryError):
        return "replace"  # a new file (or a dangling link, replaced), or a folder in the way: found when writing
    if _standard_stream(status) is not None:
        return "stream"
    mode = status.st_mode
    if stat.S_ISREG(mode):
        return "replace"
    if stat.S_ISCHR(mode) or stat.S_ISFIFO(mode):
        return "in_place"
    raise RefusedOutputError(errno.EINVAL, _refusal(mode), str(path))


def _refusal(mode: int) -> str:
    """Why a destination of file type ``mode`` is refused (a phrase after its path)."""
    if stat.S_ISDIR(mode):
        return "is a folder; give a file name"
    what = "a block device" if stat.S_ISBLK(mode) else "a socket" if stat.S_ISSOCK(mode) else "not a file"
    return f"is {what}: flightsim writes regular files, FIFOs and character devices only"


def _standard_stream(status: os.stat_result) -> int | None:
    """The descriptor (1 or 2) of this process's standard output or error if ``status`` is the same file."""
    for descriptor in (1, 2):
        try:
            stream = os.fstat(descriptor)
        except OSError:
            continue
        if (stream.st_dev, stream.st_ino) == (status.st_dev, status.st_ino):
            return descriptor
    return None


def is_standard_output(path: Path) -> bool:
    """Whether ``path`` is this process's standard output (``/dev/stdout``, or the file it is redirected to).

    A command with an output there prints what it says on the standard error instead, so that the stream
    holds the output alone (``export -o /dev/stdout > t.parquet``; :func:`~flightsim_cli.cli_common.check_outputs`).
    """
    try:
        return _standard_stream(path.stat()) == 1
    except OSError:
        return False


def output_problem(path: Path) -> str | None:
    """Why ``path`` cannot be written (a phrase after the path), or None: its kind, its name, or its folder.

    A refused kind, a name too long, or a file where its folder should be (:func:`folder_problem`). For
    commands to check before any work. Other problems (no permission) are found when writing, as a write error.
    """
    try:
        kind = destination_kind(path)
    except RefusedOutputError as refused:
        return refused.strerror
    except OSError as error:
        return "its file name is too long for this system" if error.errno == errno.ENAMETOOLONG else None
    if kind != "replace":
        return None
    if (problem := folder_problem(path.parent)) is not None:
        return problem if problem.startswith("is inside") else f"cannot be written: its folder {path.parent} {problem}"
    longest = len(os.fsencode(_temporary_prefix(path, "9" * _PID_DIGITS))) + 8 + len(TEMPORARY_SUFFIX)
    limit = _name_max(path.parent)
    if longest > limit:
        size = len(os.fsencode(path.name))
        return (
            f"its file name is too long: {size} bytes, and {longest} for the temporary file it is written to first "
            f"(this folder allows {limit})"
        )
    return None


def write_failure(error: OSError, what: str, path: Path | None = None) -> str:
    """The one line that says an output was not written: ``cannot write WHAT PATH: REASON``.

    ``what`` names the output (``the summary``; empty for a file named by its path alone); the path is the
    one the error names (this module's errors name the destination), else ``path``; an output given as ``-``
    is ``to the standard output`` (``cannot write the summary to the standard output: ...``); the reason is the
    system's words (``No space left on device``), not Python's ``[Errno 28]``.
    """
    where = error.filename if error.filename is not None else path
    if where is not None and str(where) == STANDARD_OUTPUT_NAME:  # '-': "the summary to the standard output"
        where = f"to {STANDARD_OUTPUT_NAME}"
    named = " ".join(str(part) for part in (what, where) if part not in (None, ""))
    return f"cannot write {named}: {error.strerror or error}"


def folder_problem(folder: Path) -> str | None:
    """Why files cannot be put in ``folder`` (it, or the nearest of its parents that exists, is not a folder).

    None when they can, as far as such a check can tell (permissions are found when writing). For commands
    that check their output folder before long work, rather than when writing at its end.
    """
    existing = folder
    while not existing.exists() and existing != existing.parent:
        if existing.is_symlink():  # a link to nothing: no folder can be made there
            where = "is" if existing == folder else f"is inside {existing}, which is"
            return f"{where} a link to nothing ({existing.readlink()}), not a folder"
        existing = existing.parent
    if existing.is_dir():
        return None
    return "is not a folder" if existing == folder else f"is inside {existing}, which is not a folder"


def _name_max(folder: Path) -> int:
    """The longest file name (bytes) the file system of ``folder`` (or its nearest existing parent) allows."""
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent
    try:
        return os.pathconf(folder, "PC_NAME_MAX")
    except (AttributeError, OSError, ValueError):  # no pathconf (Windows), or the system does not say
        return DEFAULT_NAME_MAX


# --- temporaries -------------------------------------------------------------------------------------------


@functools.cache
def _host_tag() -> str:
    """Eight hex digits naming this machine in temporaries' names (a hash of its host name)."""
    return hashlib.blake2s(socket.gethostname().encode("utf-8", "surrogateescape"), digest_size=4).hexdigest()


def _temporary_prefix(path: Path, pid: str) -> str:
    return f".{path.name}.{_host_tag()}-{pid}-"


def _temporary_pattern(path: Path) -> re.Pattern[str]:
    """The names of temporaries of ``path``; group 1 is the host tag, group 2 the process id."""
    suffix = re.escape(TEMPORARY_SUFFIX)
    return re.compile(rf"\.{re.escape(path.name)}\.([0-9a-f]{{8}})-([0-9]{{1,{_PID_DIGITS}}})-[0-9a-f]{{8}}{suffix}")


def _create_temporary(path: Path) -> tuple[Path, int]:
    """A new, empty temporary file beside ``path`` (its folder created if missing) and its open descriptor."""
    folder = path.parent
    if folder.exists() and not folder.is_dir():
        raise NotADirectoryError(errno.ENOTDIR, os.strerror(errno.ENOTDIR), str(folder))
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_BINARY", 0)
    prefix = _temporary_prefix(path, str(os.getpid()))
    try:
        folder.mkdir(parents=True, exist_ok=True)
        for _ in range(100):
            temporary = folder / f"{prefix}{secrets.token_hex(4)}{TEMPORARY_SUFFIX}"
            with contextlib.suppress(FileExistsError):
                return temporary, os.open(temporary, flags, 0o600)
    except OSError as error:  # named after the destination, not the temporary the user never asked for
        raise type(error)(error.errno, error.strerror, str(path)) from None
    raise FileExistsError(errno.EEXIST, "no free name for a temporary file", str(path))


def _running(pid: int) -> bool:
    """Whether process ``pid`` may still be running (and writing its temporary) on this machine."""
    if pid == os.getpid():
        return True
    if os.name != "posix":  # pragma: no cover - Windows cannot delete a file a live process holds open
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # EPERM: it runs, as another user
        return True
    return True


def remove_stale_temporaries(path: Path) -> list[Path]:
    """Remove the temporaries of ``path`` that their writers left behind (see the module's docstring).

    Returns the files removed. Anything that does not match the pattern exactly, another machine's or a
    running process's temporary, a link or a folder, another user's file is left alone.
    """
    pattern = _temporary_pattern(path)
    try:
        entries = list(os.scandir(path.parent))
    except OSError:
        return []
    removed = []
    for entry in entries:
        match = pattern.fullmatch(entry.name)
        if match is None or match[1] != _host_tag() or _running(int(match[2])):
            continue
        with contextlib.suppress(OSError):
            status = entry.stat(follow_symlinks=False)
            if not stat.S_ISREG(status.st_mode) or (hasattr(os, "getuid") and status.st_uid != os.getuid()):
                continue
            Path(entry.path).unlink()
            removed.append(Path(entry.path))
    return removed


def remove_outdated(paths: Sequence[Path], inputs: Sequence[Path]) -> None:
    """Remove the regular files of ``paths``: the outputs of an earlier, stopped run that a complete one outdates.

    A link, a folder, one of ``inputs`` or a file that cannot be removed is left alone.
    """
    for path in paths:
        with contextlib.suppress(OSError):
            if stat.S_ISREG(path.lstat().st_mode) and not any(same_file(path, given) for given in inputs):
                path.unlink()


# --- writing -----------------------------------------------------------------------------------------------


class _Sequential(io.RawIOBase):
    """A write-only stream on a descriptor that cannot seek (a FIFO, a terminal): ``tell()`` counts the bytes.

    Writers that record offsets (the MCAP writer, matplotlib's PDF) need ``tell()``; on a device the
    descriptor's own position is meaningless or an error.
    """

    def __init__(self, descriptor: int, *, close: bool = True) -> None:
        super().__init__()
        self._descriptor = descriptor
        self._close = close
        self._written = 0

    def writable(self) -> bool:
        """Always: this stream only writes."""
        return True

    def write(self, data: Any) -> int:
        """Write some of ``data`` (as ``os.write``); the buffered writer around it writes the rest.

        On the standard output, a pipe that its reader closed (``| head``) takes the rest quietly: it goes to
        ``/dev/null`` and the command goes on, as for what it prints (:func:`~flightsim_cli.process.unwritten_output`).
        """
        try:
            count = os.write(self._descriptor, data)
        except BrokenPipeError:
            if self._descriptor != 1:
                raise
            discard_standard_output()
            count = len(data)
        self._written += count
        return count

    def tell(self) -> int:
        """The number of bytes written so far."""
        return self._written

    def fileno(self) -> int:
        """The descriptor written to."""
        return self._descriptor

    def close(self) -> None:
        """Close the descriptor (unless it is a standard stream's duplicate kept open)."""
        if not self.closed:
            try:
                if self._close:
                    os.close(self._descriptor)
            finally:
                super().close()


@contextlib.contextmanager
def _replacing(path: Path) -> Iterator[IO[bytes]]:
    """A temporary file beside ``path``, renamed over it on success and deleted on any failure."""
    remove_stale_temporaries(path)
    temporary, descriptor = _create_temporary(path)
    stream = os.fdopen(descriptor, "wb")
    stream.raw.name = str(temporary)  # type: ignore[attr-defined]  # as open(temporary) would name it
    try:
        yield stream
        stream.close()
        temporary.chmod(0o666 & ~_umask())  # ordinary permissions (it was created private)
        temporary.replace(path)
    except BaseException:
        with contextlib.suppress(OSError):
            stream.close()
        with contextlib.suppress(FileNotFoundError):
            temporary.unlink()
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def _in_place(path: Path) -> Iterator[IO[bytes]]:
    """``path`` (a character device or a FIFO) opened for writing as it is: not created, truncated or replaced."""
    descriptor = os.open(path, os.O_WRONLY | getattr(os, "O_NOCTTY", 0) | getattr(os, "O_BINARY", 0))
    mode = os.fstat(descriptor).st_mode
    if not (stat.S_ISCHR(mode) or stat.S_ISFIFO(mode)):  # it was replaced since it was looked at
        os.close(descriptor)
        raise RefusedOutputError(errno.EINVAL, "changed while it was being opened; not written", str(path))
    with _sequential_stream(descriptor, close=True) as stream:
        yield stream


@contextlib.contextmanager
def _to_stream(path: Path) -> Iterator[IO[bytes]]:
    """The standard output or error that ``path`` is the same file as, after what was printed to it so far."""
    descriptor = _standard_stream(path.stat())
    if descriptor is None:  # it was changed since it was looked at
        raise RefusedOutputError(errno.EINVAL, "changed while it was being opened; not written", str(path))
    if descriptor in CLOSED_AT_START:  # /dev/null stands in for it (flightsim_cli.process)
        stream = f"the standard {'output' if descriptor == 1 else 'error'}"
        raise OSError(errno.EBADF, f"{'it' if str(path) == stream else stream} is closed", str(path))
    for printed in (sys.stdout, sys.stderr, sys.__stdout__, sys.__stderr__):
        with contextlib.suppress(AttributeError, OSError, ValueError):
            printed.flush()  # type: ignore[union-attr]
    with _sequential_stream(descriptor, close=False) as stream:
        yield stream


@contextlib.contextmanager
def _sequential_stream(descriptor: int, *, close: bool) -> Iterator[IO[bytes]]:
    """A buffered writer on ``descriptor``, flushed at the end (a failure to flush is the write error)."""
    stream = io.BufferedWriter(_Sequential(descriptor, close=close))
    try:
        yield stream  # type: ignore[misc]
        stream.close()
    except BaseException:
        with contextlib.suppress(OSError):
            stream.close()
        raise


_WRITERS = {"replace": _replacing, "stream": _to_stream, "in_place": _in_place}


@contextlib.contextmanager
def atomic_output(path: Path, mode: str = "wb") -> Iterator[IO[Any]]:
    """A stream for the output ``path`` (``wb``, or ``w`` for UTF-8 text), written as its kind wants.

    A regular file is replaced only when the stream is complete; see the module's docstring for the others.
    An ``OSError`` of the writing names ``path``.
    """
    with _named(path), _WRITERS[destination_kind(path)](path) as binary:
        if mode == "wb":
            yield binary
            return
        text = io.TextIOWrapper(binary, encoding="utf-8", write_through=True)  # type: ignore[type-var]
        try:
            yield text
        finally:
            with contextlib.suppress(OSError, ValueError):  # a failed flush fails again when the writer closes
                text.detach()  # the binary stream is closed by its writer, not by the text wrapper


@contextlib.contextmanager
def _named(path: Path) -> Iterator[None]:
    """Give an ``OSError`` that names no file the name of ``path`` (a failed write, flush or close)."""
    try:
        yield
    except OSError as error:
        if error.filename is not None or error.errno is None:
            raise
        raise type(error)(error.errno, error.strerror, str(path)) from None
