"""Stopping on a signal: Ctrl-C (SIGINT), SIGTERM and SIGHUP stop a command the same way.

Python turns SIGINT into ``KeyboardInterrupt``; within :func:`signals_interrupt` SIGTERM (what ``kill``, a CI
runner's timeout, systemd and container runtimes send) raises it too, so everything that handles Ctrl-C
handles a termination: the simulation returns what it flew (``run`` writes it as ``NAME.partial.mcap``),
temporary files are removed, ``regress`` passes the interruption on to its workers, and the command prints
one line. The exit code says which signal it was, as a shell reports a process it signalled: 128 + the
signal's number, 130 for SIGINT and 143 for SIGTERM. A caller can thus tell a run stopped by its own
timeout (143) from one a user interrupted (130), and both from a failure (1). SIGHUP (the terminal or the ssh
session closed) stops it the same way, 129: the partial log is written, no temporary is left.

A signal that the parent process set to be ignored (``nohup``, a background job's SIGINT) stays ignored.
"""

from __future__ import annotations

import contextlib
import signal
import sys
import threading
from collections.abc import Callable, Iterator
from types import FrameType
from typing import Any

HANDLED = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
_NAMES = {signal.SIGINT: "interrupted", signal.SIGTERM: "terminated (SIGTERM)", signal.SIGHUP: "hung up (SIGHUP)"}
_received: list[int] = []  # the signals received within signals_interrupt, first first


def _interrupt(signum: int, _frame: FrameType | None) -> None:
    """The handler: note the signal and raise ``KeyboardInterrupt`` where the main thread is."""
    _received.append(signum)
    raise KeyboardInterrupt


def record(signum: int) -> None:
    """Note that ``signum`` stopped the command (for handlers that do not raise, e.g. a worker's)."""
    _received.append(signum)


@contextlib.contextmanager
def signals_interrupt() -> Iterator[None]:
    """Within: SIGINT, SIGTERM and SIGHUP raise ``KeyboardInterrupt`` in the main thread; the handlers are restored.

    Outside the main thread (where Python cannot set handlers) it does nothing.
    """
    _received.clear()
    with _handled_by(_interrupt):
        yield


@contextlib.contextmanager
def deferred() -> Iterator[None]:
    """Within: a further SIGINT, SIGTERM or SIGHUP is noted, not raised: the short work of keeping what a stop keeps.

    A second Ctrl-C, pressed while a stopped sweep writes its finished runs, lost them. Outside the main thread
    it does nothing.
    """
    with _handled_by(_note):
        yield


def _note(signum: int, _frame: FrameType | None) -> None:
    record(signum)


@contextlib.contextmanager
def _handled_by(handler: Callable[[int, FrameType | None], None]) -> Iterator[None]:
    """Within: :data:`HANDLED` signals go to ``handler`` (those ignored stay ignored); then the handlers before."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {signum: signal.getsignal(signum) for signum in HANDLED}
    for signum, before in previous.items():
        if before is not signal.SIG_IGN:
            signal.signal(signum, handler)
    try:
        yield
    finally:
        for signum, before in previous.items():
            signal.signal(signum, before if before is not None else signal.SIG_DFL)


def quiet_swallowed_interrupts() -> None:
    """Let a ``KeyboardInterrupt`` that Python cannot raise (in a ctypes callback, a weakref's) pass unsaid.

    Such an interrupt is reported as "Exception ignored in ..." with a traceback, then dropped: a Ctrl-C or a
    SIGTERM while numba compiles (LLVM calls back into Python) printed one. The signal is noted all the same
    (:func:`received`), and the command ends as interrupted. So, once a signal is received, does what the
    interrupt leaves half made: an llvmlite object whose ``__init__`` it cut short fails in its ``__del__``
    (``AttributeError: 'PassBuilder' object has no attribute '_as_parameter_'``, a regress worker stopped
    while numba compiled). Every other unraisable exception is reported as Python reports it. For the
    ``flightsim`` program and its worker processes, not for a library's caller.
    """
    previous = sys.unraisablehook

    def hook(unraisable: Any) -> None:
        if unraisable.exc_type is not None and issubclass(unraisable.exc_type, KeyboardInterrupt):
            return
        if received():  # the command ends as stopped: what the interrupt cut short is not its news
            return
        previous(unraisable)

    sys.unraisablehook = hook


def received() -> bool:
    """Whether a signal reached the command since :func:`signals_interrupt` began (raised or noted)."""
    return bool(_received)


def caused_by_interrupt(error: BaseException) -> bool:
    """Whether ``error`` was raised by or while handling a ``KeyboardInterrupt`` (its causes and contexts).

    Python wraps an exception raised while a class is made (``__set_name__``) in a ``RuntimeError``: a
    Ctrl-C during an import can come out as one.
    """
    seen: set[int] = set()
    cause: BaseException | None = error
    while cause is not None and id(cause) not in seen:
        if isinstance(cause, KeyboardInterrupt):
            return True
        seen.add(id(cause))
        cause = cause.__cause__ or cause.__context__
    return False


def stopping_signal() -> int:
    """The signal that stopped the command: the first one received, SIGINT if none was (a ``KeyboardInterrupt``)."""
    return _received[0] if _received else signal.SIGINT


def exit_code() -> int:
    """128 + the stopping signal's number: 130 after Ctrl-C, 143 after SIGTERM."""
    return 128 + stopping_signal()


def stopped() -> str:
    """``interrupted`` (Ctrl-C), ``terminated (SIGTERM)`` or ``hung up (SIGHUP)``: how the message says it stopped."""
    return _NAMES.get(stopping_signal(), "interrupted")
