"""Piecewise-linear input channels: thrust, pitch and bank as functions of time.

A channel is a list of segments; segment ``i`` starts at ``start_s[i]`` with value ``start_value[i]`` and
changes at ``slope[i]`` per second until the next segment starts. Evaluation is right-continuous, so a step
change at time t is already in effect at t. Units are those of the quantity (N, rad) and per second.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from flightsim_cli.core.jit import compiled, kernel

FloatArray = npt.NDArray[np.float64]


@kernel
def bisect_right(values: Any, lo: int, hi: int, x: float) -> int:
    """Where ``x`` goes in ``values[lo:hi]`` (sorted), after any equal to it: the standard library's bisection.

    ``values`` is a tuple or an array; written out so that the compiled loops run it too.
    """
    while lo < hi:
        mid = (lo + hi) // 2
        if x < values[mid]:
            hi = mid
        else:
            lo = mid + 1
    return lo


@kernel
def segment_value(
    start_s: np.ndarray, start_value: np.ndarray, slope: np.ndarray, lo: int, hi: int, t_s: float
) -> float:
    """The value at ``t_s`` (s) of the channel of segments ``lo`` to ``hi - 1`` of the arrays (:class:`Channel`).

    The segment is the last one starting at or before ``t_s`` (the first one before it): numpy's
    ``searchsorted(side="right") - 1``.
    """
    i = max(bisect_right(start_s, lo, hi, t_s) - 1, lo)
    dt = t_s - start_s[i]
    dt = max(dt, 0.0)
    return start_value[i] + slope[i] * dt


def _values(
    start_s: np.ndarray, start_value: np.ndarray, slope: np.ndarray, time_s: np.ndarray, out: np.ndarray
) -> None:
    """:func:`segment_value` of one channel at every time of ``time_s`` (s) into ``out``: a compiled loop."""
    for k in range(time_s.size):
        out[k] = segment_value(start_s, start_value, slope, 0, start_s.size, time_s[k])


@dataclass(frozen=True)
class Channel:
    """A right-continuous piecewise-linear function of time (units of the quantity, and per second)."""

    start_s: FloatArray
    start_value: FloatArray
    slope: FloatArray

    @staticmethod
    def constant(value: float) -> Channel:
        """A channel holding ``value`` for all time."""
        return Channel(np.array([0.0]), np.array([float(value)]), np.array([0.0]))

    @staticmethod
    def from_samples(time_s: npt.ArrayLike, value: npt.ArrayLike) -> Channel:
        """Linear interpolation between samples, held constant after the last one.

        ``time_s`` must be strictly increasing. Used to replay a recorded history (e.g. JSBSim's).
        """
        t = np.asarray(time_s, dtype=float)
        v = np.asarray(value, dtype=float)
        if t.ndim != 1 or t.shape != v.shape or t.size == 0:
            raise ValueError("time and value must be 1-D arrays of the same, non-zero length")
        if np.any(np.diff(t) <= 0.0):
            raise ValueError("sample times must be strictly increasing")
        slope = np.zeros_like(v)
        slope[:-1] = np.diff(v) / np.diff(t)
        return Channel(t, v, slope)

    def __call__(self, time_s: npt.ArrayLike) -> FloatArray:
        """Value at ``time_s`` (scalar or array); before the first segment the first value holds."""
        t = np.asarray(time_s, dtype=float)
        if t.ndim == 0:
            return np.asarray(segment_value(self.start_s, self.start_value, self.slope, 0, self.start_s.size, float(t)))
        times = np.ascontiguousarray(t.reshape(-1))
        values = np.empty(times.size)  # allocated here: see :func:`~flightsim_cli.core.jit.compiled`
        compiled(_values)(self.start_s, self.start_value, self.slope, times, values)
        return values.reshape(t.shape)

    def rate(self, time_s: npt.ArrayLike) -> FloatArray:
        """Slope at ``time_s`` (units per second), right-continuous like the value."""
        t = np.asarray(time_s, dtype=float)
        index = np.clip(np.searchsorted(self.start_s, t, side="right") - 1, 0, None)
        before = t < self.start_s[0]
        return np.where(before, 0.0, self.slope[index])


@dataclass(frozen=True)
class InputChannels:
    """The paper's player inputs as functions of time: thrust T (N), pitch alpha and bank phi (rad).

    ``throttle`` (0..1), when given, is the engine's throttle: the thrust is then the engine's at it (set step
    by step by :class:`flightsim_cli.core.holds.Controller`) and ``thrust_n`` only its value at the start.
    """

    thrust_n: Channel
    pitch_rad: Channel
    bank_rad: Channel
    throttle: Channel | None = None


CHANNEL_THRUST, CHANNEL_PITCH, CHANNEL_BANK, CHANNEL_THROTTLE = range(4)  # rows of channel_table's offsets


def channel_table(channels: Sequence[Channel]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The channels end to end for the compiled loop: their starts (s), values and slopes, and the offsets.

    Channel ``c``'s segments are the elements ``offsets[c]`` to ``offsets[c + 1] - 1`` (:func:`segment_value`).
    """
    start_s, start_value, slope = (
        np.concatenate([getattr(c, name) for c in channels]).astype(float)
        for name in ("start_s", "start_value", "slope")
    )
    offsets = np.cumsum([0, *(c.start_s.size for c in channels)]).astype(np.int64)
    return start_s, start_value, slope, offsets
