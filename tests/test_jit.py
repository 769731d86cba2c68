"""core/jit.py: kernels stay plain Python, loops compile with a cache in a folder the user can write."""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from flightsim_cli.core import jit
from flightsim_cli.core.atmosphere import StandardAtmosphere, state_scalar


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


class _Context:
    def __init__(self) -> None:
        self.refreshed = 0

    def refresh(self) -> None:
        self.refreshed += 1


def test_the_compilers_set_up_refreshes_both_contexts_of_numbas_cpu_target() -> None:
    target = SimpleNamespace(typing_context=_Context(), target_context=_Context())
    jit._set_up_compiler(SimpleNamespace(core=SimpleNamespace(registry=SimpleNamespace(cpu_target=target))))
    assert (target.typing_context.refreshed, target.target_context.refreshed) == (1, 1)


def test_a_numba_without_that_target_is_left_to_set_itself_up() -> None:
    jit._set_up_compiler(SimpleNamespace())  # nothing to call, nothing raised


@pytest.mark.parametrize(("value", "absolute"), [("", False), ("relative/cache", False), ("/srv/cache", True)])
def test_the_users_cache_home_ignores_a_relative_xdg_cache_home(
    value: str, absolute: bool, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The XDG Base Directory Specification: a relative path is invalid, and ignored (it was the current folder)."""
    monkeypatch.setenv("XDG_CACHE_HOME", value)
    assert jit.user_cache_home() == (Path(value) if absolute else Path.home() / ".cache")
