"""A ``flightsim`` process's edges: its standard descriptors at its start, its end without the teardown.

A process started with a standard descriptor closed (``>&-``, ``2>&-``, a daemon's ``0<&-``) has
:func:`reserve_standard_descriptors` put ``/dev/null`` there first: otherwise the first file the command
opens would get that number, and ``/dev/stdout`` (``/proc/self/fd/1``) would name it, or, dangling, be taken
for a link to replace. A closed standard output is then an output that cannot be written: writing to it
fails (``EBADF``), one line and exit 1 as for ``/dev/full``.

When a command is done, every output is written and closed (:mod:`flightsim_cli.atomic_files`) and only the
interpreter's finalization is left: freeing every module and object one by one, numba's and LLVM's included.
For a command that flew a flight that is about 0.2 s of CPU, a fifth of a logged ten-minute run, for nothing a
user can see. So the process ends with ``os._exit`` once the standard streams are flushed (the precedent is
Instagram's "Dismissing Python Garbage Collection at Instagram", 2017, which ends its workers the same way).

It does so only where nothing else can still be running: no thread but the main one (a Dask client's, a
thread pool's) and no child process; otherwise the process ends as usual through ``SystemExit``. A standard
output that cannot take what is left to flush is reported as click reports what it cannot print (a closed pipe
quietly, another failure in one line with status 1). The ``atexit`` handlers
run first, as at any exit: a library's clean-up is kept (matplotlib removes the temporary configuration folder
it makes where the user's cannot be written), only the teardown after them is skipped. An interpreter without
CPython's ``atexit._run_exitfuncs`` ends as usual.

The program itself is :func:`program`: a Ctrl-C while its modules are still being imported (before a
command's own handling of it is in place) is the same line and status as one during a command, not a
traceback.
"""

from __future__ import annotations

import atexit
import contextlib
import errno
import io
import os
import sys
import threading
from typing import NoReturn

STANDARD_DESCRIPTORS = (0, 1, 2)
CLOSED_AT_START: set[int] = set()  # the standard descriptors the process was started without (now /dev/null)


class ClosedOutput(io.TextIOBase):
    """The standard output of a process started with it closed: every write fails, as it would on the descriptor."""

    def writable(self) -> bool:
        """Writable, so that a write is tried and fails."""
        return True

    def write(self, text: str) -> int:  # noqa: ARG002 - it fails whatever the text
        """Fail with ``EBADF``, naming no file (so it is reported as the standard output)."""
        raise OSError(errno.EBADF, "the standard output is closed")


def program() -> None:
    """The ``flightsim`` program (its console script and ``python -m flightsim_cli``).

    Imports the commands, then runs :func:`flightsim_cli.cli.command_line`. Interrupted while importing (a
    Ctrl-C in the first fraction of a second, nothing written yet), it says so in one line and ends with
    status 130, as a command interrupted later does.
    """
    try:
        from flightsim_cli import interruption  # noqa: PLC0415 - the signal module only

        interruption.quiet_swallowed_interrupts()
        from flightsim_cli.cli import command_line  # noqa: PLC0415 - the point: a Ctrl-C here is caught
    except KeyboardInterrupt:
        from flightsim_cli import interruption  # noqa: PLC0415 - again, if the first import was the one stopped

        with contextlib.suppress(OSError):  # a closed standard error: the status still says it
            os.write(2, f"error: {interruption.stopped()}\n".encode())
        os._exit(interruption.exit_code())
    command_line()


def reserve_standard_descriptors() -> None:
    """Put ``/dev/null`` on each standard descriptor the process was started without; a closed output fails.

    ``sys.stdout`` of a process without descriptor 1 is None (Python's choice), and click then prints nothing,
    silently: it becomes a :class:`ClosedOutput`.
    """
    for descriptor in STANDARD_DESCRIPTORS:
        try:
            os.fstat(descriptor)
        except OSError:
            null = os.open(os.devnull, os.O_RDONLY if descriptor == 0 else os.O_WRONLY)
            if null != descriptor:
                os.dup2(null, descriptor)
                os.close(null)
            CLOSED_AT_START.add(descriptor)
            if descriptor == 1:
                sys.stdout = ClosedOutput()


def exit_status(code: object) -> int:
    """The status a ``SystemExit(code)`` ends the process with: None is 0, an int itself, anything else 1.

    As the interpreter does, anything else is printed to the standard error first (``sys.exit("message")``).
    """
    if code is None:
        return 0
    if isinstance(code, int):
        return code
    print(code, file=sys.stderr)
    return 1


def alone() -> bool:
    """Whether only this process's main thread runs: no other thread, no child process it started."""
    if threading.active_count() > 1:
        return False
    processes = sys.modules.get("multiprocessing")
    return processes is None or not processes.active_children()


def end_process(status: int) -> NoReturn:
    """End the process with ``status``: its atexit handlers, then ``os._exit`` after flushing the standard streams.

    That when :func:`alone`; otherwise (or without ``atexit._run_exitfuncs``) through ``SystemExit``.
    """
    run_exit_handlers = getattr(atexit, "_run_exitfuncs", None)
    if alone() and callable(run_exit_handlers):
        run_exit_handlers()  # each one's exception is printed by it, as at any exit
        try:
            if sys.stdout is not None:
                sys.stdout.flush()
        except OSError as error:  # what was printed last could not be written
            os._exit(unwritten_output(error, status))
        with contextlib.suppress(OSError, ValueError):
            if sys.stderr is not None:
                sys.stderr.flush()
        os._exit(status)
    raise SystemExit(status)


def discard_standard_output() -> None:
    """Point the standard output (descriptor 1) at ``/dev/null``: nothing more reaches a reader that has gone."""
    with contextlib.suppress(OSError):
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, 1)
        os.close(null)


def unwritten_output(error: OSError, status: int) -> int:
    """The status of a process whose standard output could not be written, after saying why.

    As click does for what it cannot print: a pipe its reader closed (``| head``) is said nothing of, and the
    status stays; another failure (``ENOSPC``, ``> /dev/full``) is one line on the standard error and status
    1 (or the command's own failure's). The standard output is pointed at ``/dev/null``, so that nothing
    tries to write it again (the interpreter's last flush included). For a write that fails while a command
    runs (the group's ``main``) and for the last flush at the process's end.
    """
    discard_standard_output()
    if error.errno == errno.EPIPE:
        return status
    if sys.stderr is not None:
        with contextlib.suppress(OSError, ValueError):
            sys.stderr.write(f"error: cannot write to the standard output: {error.strerror or error}\n")
            sys.stderr.flush()
    return status or 1
