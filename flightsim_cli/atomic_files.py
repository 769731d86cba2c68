"""Writing output files so that a failed or interrupted run never leaves a half-written one behind.

Every output is written to a temporary file in the destination's folder and renamed over the destination
only when complete (``os.replace`` is atomic on POSIX and Windows), so an earlier good file survives any
failure, including Ctrl-C.
"""

from __future__ import annotations

import contextlib
import errno
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _publish(temporary: Path, path: Path) -> None:
    """Give the temporary file ordinary permissions (mkstemp makes it private) and rename it to ``path``."""
    temporary.chmod(0o666 & ~_umask())
    temporary.replace(path)


def _temporary_beside(path: Path, suffix: str) -> Path:
    """A new, empty temporary file in ``path``'s folder (created if missing); errors name ``path`` itself."""
    if path.parent.exists() and not path.parent.is_dir():
        raise NotADirectoryError(errno.ENOTDIR, os.strerror(errno.ENOTDIR), str(path.parent))
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix, dir=path.parent)
    except OSError as error:
        raise OSError(error.errno, error.strerror, str(path)) from None
    os.close(handle)
    return Path(temporary)


@contextlib.contextmanager
def atomic_path(path: Path, suffix: str | None = None) -> Iterator[Path]:
    """A temporary path beside ``path``, renamed to ``path`` on success and deleted on any failure.

    For writers that want a file name (matplotlib's ``savefig``): by default it has ``path``'s suffix.
    """
    temporary = _temporary_beside(path, path.suffix if suffix is None else suffix)
    try:
        yield temporary
        _publish(temporary, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            temporary.unlink()
        raise


@contextlib.contextmanager
def atomic_output(path: Path, mode: str = "wb") -> Iterator[IO[Any]]:
    """Open a temporary file beside ``path``; on success rename it to ``path``, on any failure delete it."""
    with atomic_path(path, ".partial") as temporary, temporary.open(mode) as stream:
        yield stream
