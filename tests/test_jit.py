"""core/jit.py: kernels stay plain Python, loops compile with a cache in a folder the user can write."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from flightsim_cli.core import jit
from flightsim_cli.core.atmosphere import StandardAtmosphere, state_scalar
from tests.conftest import SCENARIOS


def test_a_kernel_is_the_plain_function() -> None:
    def twice(x: float) -> float:
        return 2.0 * x

    assert jit.kernel(twice) is twice
    jit._KERNELS.remove(twice)  # not one of the core's kernels


def test_a_compiled_loop_gives_what_its_kernel_gives_in_python() -> None:
    """The same source both ways: the 1976 atmosphere over an array (compiled) and at each altitude (Python)."""
    altitudes = np.linspace(-5000.0, 86000.0, 397)
    state = StandardAtmosphere().state(altitudes)
    scalar = np.array([state_scalar(float(z)) for z in altitudes]).T
    for got, expected in zip((state.temperature_k, state.pressure_pa, state.density_kgpm3), scalar, strict=False):
        assert np.array_equal(got, expected)


def test_the_cache_folder_is_the_users_named_after_the_core(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    folder = jit.cache_folder()
    assert folder is not None
    assert folder.parent == tmp_path / "flightsim"
    assert folder.name.startswith("numba-")
    assert folder.is_dir()


def test_no_cache_where_none_can_be_written(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    blocked = tmp_path / "a-file"
    blocked.write_text("not a folder\n", encoding="utf-8")
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(blocked))
    assert jit.cache_folder() is None


def test_outside_the_atmosphere_the_compiled_loop_gives_nan_too() -> None:
    state = StandardAtmosphere().state(np.array([90000.0, -6000.0]))
    assert np.isnan(state.density_kgpm3).all()
    assert all(math.isnan(v) for v in state_scalar(90000.0))


_LOADED_CHILD = """
import sys
import numpy as np
from flightsim_cli.core.atmosphere import StandardAtmosphere
altitudes = np.array([-5000.0, 0.0, 914.4, 11000.0, 20000.0, 86000.0])
print(repr(StandardAtmosphere().state(altitudes).density_kgpm3.tolist()))
print("numba.np.linalg" in sys.modules, "numba.np.arrayobj" in sys.modules)
"""


def _child(cache: Path | None, script: str = _LOADED_CHILD) -> list[str]:
    """The lines ``script`` prints in a fresh process, numba's cache in ``cache`` (None: the session's)."""
    environment = {**os.environ, **({"NUMBA_CACHE_DIR": str(cache)} if cache is not None else {})}
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True, env=environment)
    return done.stdout.splitlines()


def test_a_loop_loaded_from_the_cache_runs_without_numbas_compiler_set_up(tmp_path: Path) -> None:
    """The first process compiles (numba sets its compiler up); the second loads the loop and does not.

    Nor does it import numba's array implementation: the loop writes into an array it is given.
    """
    expected = repr(
        StandardAtmosphere().state(np.array([-5000.0, 0.0, 914.4, 11000.0, 20000.0, 86000.0])).density_kgpm3.tolist()
    )
    assert _child(tmp_path) == [expected, "True True"]
    assert _child(tmp_path) == [expected, "False False"]


_FLIGHT_CHILD = """
import sys
from pathlib import Path
from flightsim_cli.runner import simulate_scenario
from flightsim_cli.scenario import load_scenario
result = simulate_scenario(load_scenario(Path({path!r})))
print(len(result.trajectory), "numba.np.linalg" in sys.modules, "numba.np.arrayobj" in sys.modules)
"""


def test_a_flight_whose_loops_come_from_the_cache_needs_neither_numbas_set_up_nor_its_arrays() -> None:
    """The loops, the script's channels and the diagnostics of every logged sample, loaded from the cache.

    The first process fills the session's cache if an earlier test has not; the second loads every loop.
    """
    script = _FLIGHT_CHILD.format(path=str(SCENARIOS / "turn.yaml"))
    _child(None, script)
    samples, set_up, arrays = _child(None, script)[0].split()
    assert int(samples) > 100
    assert (set_up, arrays) == ("False", "False")


def test_a_numba_cache_without_what_the_loading_relies_on_is_left_as_it_is() -> None:
    cache = SimpleNamespace(load_overload=print)
    jit._loading_without_set_up(SimpleNamespace(_cache=cache))
    assert cache.load_overload is print
    jit._loading_without_set_up(SimpleNamespace())  # no cache at all: nothing to change, nothing raised


@pytest.mark.parametrize(("value", "absolute"), [("", False), ("relative/cache", False), ("/srv/cache", True)])
def test_the_users_cache_home_ignores_a_relative_xdg_cache_home(
    value: str, absolute: bool, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The XDG Base Directory Specification: a relative path is invalid, and ignored (it was the current folder)."""
    monkeypatch.setenv("XDG_CACHE_HOME", value)
    assert jit.user_cache_home() == (Path(value) if absolute else Path.home() / ".cache")
