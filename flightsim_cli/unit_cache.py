"""pint's answers kept on disk, so that a later process converts the same units without importing pint.

Importing pint and building its registry costs 0.3-0.5 s of CPU (pint imports numpy and, where it is installed,
dask), most of what ``flightsim check`` would take. :mod:`flightsim_cli.units` asks pint for the factor of each
unit expression once and keeps it here: the file holds pint's answers, never unit definitions, each factor as
the exact float pint computed (``float.hex``), so a value read through the cache is the value pint gives, bit for
bit. It also keeps the answer "does not convert" (``null``) for units pint knows that are of another kind than the
one asked (``'891 N'`` asked as a length): the message then is flightsim's own, and a sweep file's values, whose
kind is found by trying each kind in turn, are read without pint. Anything else (a name pint does not know) asks
pint again, whose words the messages quote.

The file is ``$XDG_CACHE_HOME/flightsim/units-HASH.json`` (``~/.cache/flightsim/``, beside the compile cache of
:mod:`flightsim_cli.core.jit`), named after a hash of all its answers depend on: the sources of
:mod:`flightsim_cli.units` (how a factor is computed) and of this module (how it is written), pint's version
(the name of its ``dist-info`` folder) and pint's unit definitions (``default_en.txt``, ``constants_en.txt``).
Another pint or another flightsim uses another file. A file that cannot be read or does not hold what it should
is ignored, a folder that cannot be written is not written: pint answers then, as before, only slower to start.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import importlib.util
import json
import math
import os
from pathlib import Path

MAX_ENTRIES = 2048  # answers kept (the shipped files and the README use about 30 units, each asked as a few kinds)
UNITS_SOURCE = Path(__file__).resolve().with_name("units.py")
CACHE_SOURCE = Path(__file__).resolve()
PINT_DEFINITIONS = ("default_en.txt", "constants_en.txt")  # the files pint's default registry reads

Units = tuple[tuple[str, int], ...]  # unit names with their powers, as flightsim_cli.quantity_syntax reads them
FactorKey = tuple[Units, str]  # the units and the pint unit they convert to
Factor = float | None  # pint's factor, or None: the units do not convert to that unit


@functools.lru_cache(maxsize=1)
def cache_file() -> Path | None:
    """The cache file for this flightsim and this pint, or None where pint or the user's cache folder is unknown."""
    from flightsim_cli.core.jit import user_cache_home  # noqa: PLC0415 - `flightsim --help` imports no core module

    spec = importlib.util.find_spec("pint")  # finds pint without importing it
    if spec is None or not spec.submodule_search_locations:
        return None
    package = Path(next(iter(spec.submodule_search_locations)))
    try:
        versions = sorted(p.name for p in package.parent.iterdir() if p.name.lower().startswith("pint-"))
        digest = hashlib.sha256(UNITS_SOURCE.read_bytes() + b"\0" + CACHE_SOURCE.read_bytes())
        for name in PINT_DEFINITIONS:
            digest.update(b"\0" + (package / name).read_bytes())
        base = user_cache_home()
    except (OSError, RuntimeError):  # RuntimeError: no home folder
        return None
    if not any(name.endswith(".dist-info") for name in versions):
        return None  # pint's version is not known, so neither is whether the answers are still its answers
    digest.update("\0".join(versions).encode())
    return base / "flightsim" / f"units-{digest.hexdigest()[:16]}.json"


@functools.lru_cache(maxsize=1)
def stored_factors() -> dict[FactorKey, Factor]:
    """The answers kept in :func:`cache_file` (empty if there is none or it does not hold what it should)."""
    path = cache_file()
    if path is None:
        return {}
    try:
        entries = json.loads(path.read_text(encoding="utf-8"))
        factors = {_key(units, unit): _factor(factor) for units, unit, factor in entries}
    except (OSError, ValueError, TypeError, OverflowError):  # missing, unreadable, not JSON, not its shapes
        return {}
    return factors if len(factors) <= MAX_ENTRIES else {}


def known_names() -> frozenset[str]:
    """Every unit name of a kept answer: pint knows each of them (units are converted only once it does)."""
    return frozenset(name for units, _ in stored_factors() for name, _ in units)


def remember(key: FactorKey, factor: Factor) -> None:
    """Keep pint's ``factor`` (None: they do not convert) for ``key`` in memory and, where it can be, in the file.

    The file is replaced whole (written beside it, then renamed), so a process reading it at the same time sees
    the old or the new file, never a part; two processes writing at once may lose one answer, asked again later.
    """
    factors = stored_factors()
    path = cache_file()
    if path is None or len(factors) >= MAX_ENTRIES or not _keepable(factor):
        return
    factors[key] = factor
    entries = [[[list(part) for part in units], unit, _written(value)] for (units, unit), value in factors.items()]
    temporary = path.with_name(f".{path.name}.{os.getpid()}")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        temporary.write_text(json.dumps(entries), encoding="utf-8")
        temporary.replace(path)
    except OSError:  # a cache folder that cannot be written: pint is asked in every process
        with contextlib.suppress(OSError):
            temporary.unlink(missing_ok=True)


def _keepable(factor: Factor) -> bool:
    """Whether ``factor`` is one :func:`_factor` reads back: None, or positive and finite.

    pint's product of large powers can overflow or underflow (``m (((m/pc)^4)^4)^4`` is 0); kept, it would make
    every later read of the file ignore it whole.
    """
    return factor is None or (math.isfinite(factor) and factor > 0.0)


def _written(factor: Factor) -> str | None:
    return None if factor is None else factor.hex()


def _factor(written: object) -> Factor:
    """A factor read from the file: ``float.hex`` text of a positive finite number, or None.

    ``TypeError`` for anything else: no factor pint gives is 0, negative, infinite or NaN, so such an entry (and
    ``OverflowError`` for hex text beyond a float) is a damaged file, which would otherwise turn every value of
    its unit into one that is refused.
    """
    if written is None:
        return None
    if not isinstance(written, str):
        raise TypeError("not a cache entry")
    factor = float.fromhex(written)
    if not _keepable(factor):
        raise TypeError("not a factor that is kept")
    return factor


def _key(units: object, unit: object) -> FactorKey:
    """A key read from the file, checked to be what :func:`remember` wrote (else ``TypeError``)."""
    if not isinstance(units, list) or not isinstance(unit, str):
        raise TypeError("not a cache entry")
    parts = []
    for part in units:
        if not (isinstance(part, list) and len(part) == 2 and isinstance(part[0], str) and type(part[1]) is int):
            raise TypeError("not a cache entry")
        parts.append((part[0], part[1]))
    return tuple(parts), unit
