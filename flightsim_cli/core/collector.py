"""Python's cyclic garbage collector, paused while a process makes objects that live as long as it does.

Importing numba (and setting up its compiler) or matplotlib makes some hundreds of thousands of objects:
functions, classes, types, registries, which live until the process ends and hold no garbage. The cyclic
collector runs a full collection each time the objects it tracks grow by a quarter, so it traversed them all
again and again while they were made: about 0.1 s of CPU in a logged ten-minute run, a tenth of it, and 0.05 s
more with its figure (measured with ``gc.callbacks``). :func:`paused_collector` pauses it meanwhile and freezes
what was made (``gc.freeze``): those objects are left out of every later collection. Reference counting, which
frees almost everything, is not affected.
"""

from __future__ import annotations

import contextlib
import gc
from collections.abc import Iterator


@contextlib.contextmanager
def paused_collector() -> Iterator[None]:
    """The cyclic collector off inside, then every object then tracked frozen and the collector as it was.

    Frozen objects are never collected: use it only around imports and set-ups whose objects live as long as
    the process. A collector the caller had disabled stays disabled.
    """
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        gc.freeze()
        if enabled:
            gc.enable()
