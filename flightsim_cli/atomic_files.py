"""Writing output files so that a failed or interrupted run never leaves a half-written one behind.

Every output is written to a temporary file in the destination's folder and renamed over the destination
only when complete (``os.replace`` is atomic on POSIX and Windows), so an earlier good file survives any
failure, including Ctrl-C.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _publish(temporary: str, path: Path) -> None:
    """Give the temporary file ordinary permissions (mkstemp makes it private) and rename it to ``path``."""
    Path(temporary).chmod(0o666 & ~_umask())
    Path(temporary).replace(path)


@contextlib.contextmanager
def atomic_output(path: Path, mode: str = "wb") -> Iterator[IO[Any]]:
    """Open a temporary file beside ``path``; on success rename it to ``path``, on any failure delete it."""
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".partial", dir=path.parent)
    try:
        with os.fdopen(handle, mode) as stream:
            yield stream
        _publish(temporary, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            Path(temporary).unlink()
        raise


@contextlib.contextmanager
def atomic_path(path: Path) -> Iterator[Path]:
    """Like :func:`atomic_output`, for writers that want a file name (matplotlib's ``savefig``)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix, dir=path.parent)
    os.close(handle)
    try:
        yield Path(temporary)
        _publish(temporary, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            Path(temporary).unlink()
        raise
