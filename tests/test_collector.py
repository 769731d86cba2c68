"""flightsim_cli/core/collector.py and its use: the cyclic collector paused while long-lived objects are made."""

from __future__ import annotations

import gc
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from flightsim_cli.core.collector import paused_collector

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture
def collector_enabled() -> Iterator[None]:
    """The collector enabled, and as it was after the test."""
    enabled = gc.isenabled()
    gc.enable()
    yield
    if not enabled:
        gc.disable()


@pytest.mark.usefixtures("collector_enabled")
def test_the_collector_is_off_inside_and_what_was_made_is_frozen_after() -> None:
    before = gc.get_freeze_count()
    with paused_collector():
        assert not gc.isenabled()
        made = [[index] for index in range(5000)]
    assert gc.isenabled()
    assert gc.get_freeze_count() >= before + len(made)


@pytest.mark.usefixtures("collector_enabled")
def test_a_collector_the_caller_disabled_stays_disabled() -> None:
    gc.disable()
    with paused_collector():
        pass
    assert not gc.isenabled()


@pytest.mark.usefixtures("collector_enabled")
def test_the_collector_is_back_after_an_exception() -> None:
    with pytest.raises(KeyError), paused_collector():
        raise KeyError("x")
    assert gc.isenabled()


NUMBA_SET_UP = """
import gc, sys
collections = []
gc.callbacks.append(lambda phase, info: collections.append(info["generation"]) if phase == "stop" else None)
from flightsim_cli.core import jit
collections.clear()
jit._prepare()
print(len(collections), gc.isenabled(), gc.get_freeze_count(), "numba.np.npyimpl" in sys.modules)
"""


def test_numbas_import_and_set_up_run_no_collection_and_are_frozen() -> None:
    """In a fresh process: no collection during numba's import and set-up, which leaves out its registries.

    They are left to a compile (a loop loaded from the cache needs none: ``tests/test_jit.py``).
    """
    done = subprocess.run(
        [sys.executable, "-c", NUMBA_SET_UP], capture_output=True, text=True, cwd=REPO, check=True, timeout=300
    )
    collections, enabled, frozen, registries = done.stdout.split()
    assert (collections, enabled, registries) == ("0", "True", "False")
    assert int(frozen) > 50_000  # numba's import alone makes some 80,000 objects
