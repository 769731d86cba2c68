"""The one door to numba: equations written once, plain Python where Python calls them, compiled in the loops.

An equation of the core is a *kernel*: a plain function of floats, tuples of floats (a ``NamedTuple`` of a
flight's constants) and numpy arrays, using only ``math`` and arithmetic, marked with :func:`kernel`. Called from
Python it runs as written (what ``flightsim check``, the trim and the tests do: numba is not even imported). The
loops over many steps or samples (the simulation's chunk of steps, the diagnostics of the logged samples, an
atmosphere over an array of altitudes) are plain functions too, compiled on their first call by
:func:`compiled`: that imports numba, registers every kernel with ``numba.extending.register_jitable`` (so the
compiled loop inlines the same source), and compiles the loop with ``cache=True``.

This module is the only one of the core that imports numba, and only inside :func:`compiled`: importing the
core (and so ``flightsim --help``, ``check``, ``schema``) stays as cheap as before.

The compile cache lives in the user's cache folder, ``$XDG_CACHE_HOME/flightsim/`` (``~/.cache/flightsim/``),
or under ``$NUMBA_CACHE_DIR`` when that is set, in a subfolder named after a hash of the core's source files and
the numba, Python and platform versions: numba checks only the file of the compiled loop itself for changes,
not the kernels it inlines from other files, so a changed kernel must change the folder. Where that folder
cannot be written the loops are compiled in every process (correct, only slower to start).
"""

from __future__ import annotations

import hashlib
import os
import platform
import signal
import sys
import tempfile
import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

from flightsim_cli.core.collector import paused_collector

F = TypeVar("F", bound=Callable[..., Any])

_KERNELS: list[Callable[..., Any]] = []
_INLINED: set[Callable[..., Any]] = set()  # the kernels numba inlines in its IR (see :func:`inlined_kernel`)
_COMPILED: dict[Callable[..., Any], Callable[..., Any]] = {}
_READY: list[bool] = []  # numba imported and the kernels registered (one element once done)
CORE = Path(__file__).resolve().parent


def kernel(function: F) -> F:
    """Mark ``function`` as a kernel: it stays the plain Python function, and compiled loops inline it."""
    _KERNELS.append(function)
    return function


def inlined_kernel(function: F) -> F:
    """A :func:`kernel` that numba inlines into its callers' IR (``inline="always"``), not calls.

    For the kernels of the step's hot path whose arguments (the tuples of a flight's constants) cost more to
    pass than their arithmetic: the integrators' steps, the acceleration, the script's channels, the step's
    times and sines. Each inlined copy is compiled again, so the kernels that call many others (the holds,
    the models' forces, the wind) stay called: inlining those too added 2 s to 45 s of CPU to the first
    compile for 2-3% of speed (measured; the README's compiled-loop section).
    """
    _INLINED.add(function)
    return kernel(function)


def user_cache_home() -> Path:
    """The user's cache folder: ``$XDG_CACHE_HOME``, or ``~/.cache`` where that is unset, empty or relative.

    A relative ``XDG_CACHE_HOME`` is ignored, as the XDG Base Directory Specification says (it would put the
    caches in whatever folder a command runs in). Raises RuntimeError where there is no home folder.
    """
    base = Path(os.environ.get("XDG_CACHE_HOME", ""))
    return base if base.is_absolute() else Path.home() / ".cache"


def cache_folder() -> Path | None:
    """Where the compiled loops are cached (created if needed), or None if no such folder can be written."""
    import numba  # noqa: PLC0415 - numba is imported only when a flight is flown

    base = os.environ.get("NUMBA_CACHE_DIR") or str(user_cache_home())
    digest = hashlib.sha256()
    for path in sorted(CORE.glob("*.py")):
        digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    versions = f"{numba.__version__} {sys.version} {platform.machine()} {platform.system()}"
    digest.update(versions.encode())
    folder = Path(base) / "flightsim" / f"numba-{digest.hexdigest()[:16]}"
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError:
        return None
    return folder


def _import_numba() -> Any:
    """numba, imported whole: Ctrl-C or SIGTERM during the import is held and delivered once it is done.

    A KeyboardInterrupt raised inside the import machinery can be swallowed ("Exception ignored in
    _get_module_lock") and leave numba half imported, which later fails as an AttributeError instead of
    stopping the command.
    """
    if threading.current_thread() is not threading.main_thread():
        import numba  # noqa: PLC0415

        return numba
    held: list[int] = []
    signals = (signal.SIGINT, signal.SIGTERM)
    previous = {number: signal.signal(number, lambda n, _frame: held.append(n)) for number in signals}
    try:
        import numba  # noqa: PLC0415
        import numba.extending  # noqa: PLC0415
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler)
    for number in held[:1]:
        signal.raise_signal(number)
    return numba


def _prepare() -> Any:
    """Import numba, point its cache at :func:`cache_folder` and register every kernel (once).

    Done with the cyclic garbage collector paused (:func:`~flightsim_cli.core.collector.paused_collector`).
    """
    if _READY:
        return _import_numba()
    with paused_collector():
        numba = _import_numba()
        from numba.extending import register_jitable  # noqa: PLC0415

        folder = cache_folder()
        numba.config.CACHE_DIR = str(folder) if folder is not None else ""
        for function in _KERNELS:
            register_jitable(inline="always" if function in _INLINED else "never")(function)
        _READY.append(folder is not None)
    return numba


def _loading_without_set_up(dispatcher: Any) -> None:
    """Let ``dispatcher`` load its compiled loop from numba's cache without numba's set-up of its compiler.

    Before it loads a compiled function from the cache, numba's cache ``refresh``-es its CPU target's typing
    and lowering contexts: it imports some fifty modules of its own and installs their registries (0.1 to
    0.2 s of CPU, measured with ``../shared/tools/cputime`` on the logged 10-minute run). The loaded machine
    code needs none of that, only numba's runtime (NRT: the arrays the loops return), which is started here
    instead. A cache miss still gets the whole set-up: numba's compiler refreshes the contexts itself before
    it compiles. A numba whose cache lacks what this relies on is left as it is (the set-up on loading).
    """
    cache = getattr(dispatcher, "_cache", None)
    guard = getattr(cache, "_guard_against_spurious_io_errors", None)
    load = getattr(cache, "_load_overload", None)
    if not (callable(guard) and callable(load)):
        return
    from numba.core.runtime import rtsys  # noqa: PLC0415 - numba is imported by then

    def load_overload(signature: Any, target_context: Any) -> Any:
        rtsys.initialize(target_context)
        with guard():
            return load(signature, target_context)
        return None  # the guard swallowed an error reading the cache: compile instead (numba's own behaviour)

    cache.load_overload = load_overload


def compiled(function: F) -> F:
    """``function`` (a loop over kernels) compiled by numba, with the cache of :func:`cache_folder`.

    The core's loops write into arrays their callers allocate and return nothing: loading a loop that
    allocates one from the cache imports numba's array implementation (``numba.np.arrayobj`` and the string
    types it takes: some 0.05 s of CPU) for the environment of its allocation, which a flight otherwise
    never needs (``tests/test_jit.py``).
    """
    if function not in _COMPILED:
        numba = _prepare()
        dispatcher = numba.njit(cache=_READY[0], error_model="numpy")(function)
        _loading_without_set_up(dispatcher)
        _COMPILED[function] = dispatcher
    return _COMPILED[function]  # type: ignore[return-value]
