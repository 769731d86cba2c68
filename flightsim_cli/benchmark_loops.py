"""The loops of the benchmark's stepping note (:func:`flightsim_cli.benchmark.in_turn_timers`), compiled by numba.

The bare RK4 step of the core (:func:`~flightsim_cli.core.integrators.rk4_step`), its inputs held: one flight
alone, and four independent flights in turn, to measure what stepping aircraft together gains. Benchmark
code, not the simulation's: :mod:`flightsim_cli.core.simulation` flies the flights.
"""

from __future__ import annotations

from typing import Any

from flightsim_cli.core.integrators import rk4_step


def steps_alone(c: Any, gusts: Any, u: tuple[float, ...], dt_s: float, n: int, states: Any) -> None:
    """``n`` RK4 steps of the flight of ``states[0]`` (its inputs ``u`` held), its state written back."""
    s = (states[0, 0], states[0, 1], states[0, 2], states[0, 3], states[0, 4], states[0, 5])
    for _ in range(n):
        s = rk4_step(c, gusts, u, u, u, dt_s, s)
    for j in range(6):
        states[0, j] = s[j]


def steps_in_turn(c: Any, gusts: Any, u: tuple[float, ...], dt_s: float, n: int, states: Any) -> None:
    """``n`` RK4 steps of each of the four flights of ``states`` (the same inputs ``u``), one after the other."""
    a = (states[0, 0], states[0, 1], states[0, 2], states[0, 3], states[0, 4], states[0, 5])
    b = (states[1, 0], states[1, 1], states[1, 2], states[1, 3], states[1, 4], states[1, 5])
    d = (states[2, 0], states[2, 1], states[2, 2], states[2, 3], states[2, 4], states[2, 5])
    e = (states[3, 0], states[3, 1], states[3, 2], states[3, 3], states[3, 4], states[3, 5])
    for _ in range(n):
        a = rk4_step(c, gusts, u, u, u, dt_s, a)
        b = rk4_step(c, gusts, u, u, u, dt_s, b)
        d = rk4_step(c, gusts, u, u, u, dt_s, d)
        e = rk4_step(c, gusts, u, u, u, dt_s, e)
    for j in range(6):
        states[0, j], states[1, j], states[2, j], states[3, j] = a[j], b[j], d[j], e[j]
