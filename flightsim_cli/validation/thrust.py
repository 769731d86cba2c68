"""An engine's thrust table (:class:`flightsim_cli.core.engine.ThrustTable`) sampled from a thrust function.

The thrust function is JSBSim's steady-state propulsion (:mod:`flightsim_cli.validation.jsbsim_calibration`)
or, in the tests, a synthetic one. It is sampled at every (throttle, true airspeed, altitude) of a grid; the
table's density axis is the air density at each altitude (JSBSim's atmosphere is the 1976 standard, as ours),
so the altitudes are tabulated from the highest (least dense) to the lowest.

**Monotone in throttle.** :class:`ThrustTable` needs thrust that does not fall as the throttle rises (so that
the throttle for a thrust is unique). JSBSim's does not everywhere: the c172p's fixed-pitch propeller
windmills at low throttle above 90 KTAS, and there more throttle first gives more drag (at 140 KTAS, sea
level: -224.0 N at idle, -440.8 N at 0.35 throttle, then rising; 242 of its 3075 points, all at 0.45
throttle or below, and one at 0.875 throttle, 130 KTAS, 4000 ft, by 6.7 N). Where the sampled thrust falls, the table
holds **the largest thrust of this or any lower throttle** (the running maximum along the throttle axis,
:func:`monotone_envelope`): the most thrust the engine gives at a throttle no higher than this one, and
exactly JSBSim's wherever its thrust has not fallen. Every raised point is kept (:attr:`SampledThrust.raised`)
and reported. A table from a thrust function that never falls is the samples themselves (the 737's).

**Agreement with flight** (:func:`check_trims`): at each straight trim, the table's throttle for the trim's
thrust is compared with the trim's throttle, and the table's thrust at the trim's throttle with the trim's
thrust, at the trim's true airspeed and density.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from flightsim_cli.core.engine import ThrustTable, thrust_table
from flightsim_cli.validation.calibration import TrimSample
from flightsim_cli.validation.envelope import FlightCondition, Sweep

THROTTLE_STEP = 0.025  # the table's throttle spacing: the c172p's trim thrust is missed by 2.3% at 0.05, 0.9% at 0.025
THRUST_DECIMALS = 2  # sampled thrust is rounded to 0.01 N (JSBSim's steady state converges to 1e-4 lbf, 0.0004 N)

ThrustFn = Callable[[float, float, float], float]  # (throttle 0..1, true airspeed m/s, altitude m) -> thrust N
DensityFn = Callable[[float], float]  # altitude m above mean sea level -> density kg/m^3


@dataclass(frozen=True)
class ThrustGrid:
    """Where the thrust is sampled: throttles (0..1), true airspeeds (m/s) and altitudes (m), each increasing."""

    throttle: tuple[float, ...]
    airspeed_mps: tuple[float, ...]
    altitude_m: tuple[float, ...]

    @property
    def size(self) -> int:
        """Number of grid points."""
        return len(self.throttle) * len(self.airspeed_mps) * len(self.altitude_m)


@dataclass(frozen=True)
class RaisedPoint:
    """A grid point where the sampled thrust falls below that of a lower throttle, and what the table holds."""

    throttle: float
    airspeed_mps: float
    altitude_m: float
    sampled_n: float
    table_n: float


@dataclass(frozen=True)
class SampledThrust:
    """The samples on the grid (``sampled_n[throttle][speed][altitude]``), the densities and the table."""

    grid: ThrustGrid
    density_kgpm3: tuple[float, ...]  # at each grid altitude
    sampled_n: np.ndarray
    table: ThrustTable
    raised: tuple[RaisedPoint, ...]


@dataclass(frozen=True)
class TrimThrustCheck:
    """The table against one straight trim: throttles (0..1) and thrusts (N) of the trim and of the table."""

    condition: FlightCondition
    sample: TrimSample
    table_throttle: float  # the table's throttle for the trim's thrust
    table_thrust_n: float  # the table's thrust at the trim's throttle

    @property
    def throttle_difference(self) -> float:
        """Table's throttle less the trim's."""
        return self.table_throttle - self.sample.throttle

    @property
    def thrust_difference_n(self) -> float:
        """Table's thrust less the trim's (N)."""
        return self.table_thrust_n - self.sample.thrust_n

    @property
    def relative_thrust_difference(self) -> float:
        """Table's thrust less the trim's, relative to the trim's."""
        return self.thrust_difference_n / self.sample.thrust_n


def throttle_axis(step: float = THROTTLE_STEP) -> tuple[float, ...]:
    """0, step, ..., 1 (rounded to 1e-12, so that 0.15 is 0.15 and not 0.15000000000000002)."""
    count = round(1.0 / step)
    return tuple(round(i / count, 12) for i in range(count + 1))


def speed_axis(fastest_mps: float, step_mps: float) -> tuple[float, ...]:
    """0, step, ... up to the first multiple of ``step_mps`` above ``fastest_mps``, and one step more (m/s)."""
    return tuple(i * step_mps for i in range(speed_axis_length(fastest_mps, step_mps)))


def speed_axis_length(fastest_mps: float, step_mps: float) -> int:
    """How many airspeeds :func:`speed_axis` has, counted without building it (an estimate of a huge one)."""
    return math.floor(fastest_mps / step_mps) + 2


def monotone_envelope(sampled_n: np.ndarray) -> np.ndarray:
    """The running maximum along the throttle axis (axis 0): thrust that never falls as the throttle rises."""
    return np.maximum.accumulate(sampled_n, axis=0)


def sample_thrust(thrust_n: ThrustFn, density_kgpm3: DensityFn, grid: ThrustGrid) -> SampledThrust:
    """Sample ``thrust_n`` on ``grid`` (rounded to 0.01 N, :data:`THRUST_DECIMALS`) and build the monotone table."""
    sampled = np.array(
        [
            [[round(thrust_n(t, v, h), THRUST_DECIMALS) for h in grid.altitude_m] for v in grid.airspeed_mps]
            for t in grid.throttle
        ]
    )
    densities = tuple(float(density_kgpm3(h)) for h in grid.altitude_m)
    envelope = monotone_envelope(sampled)

    def raised_point(i: int, j: int, k: int) -> RaisedPoint:
        speed, altitude = grid.airspeed_mps[j], grid.altitude_m[k]
        return RaisedPoint(grid.throttle[i], speed, altitude, float(sampled[i, j, k]), float(envelope[i, j, k]))

    raised = tuple(raised_point(i, j, k) for i, j, k in zip(*np.nonzero(envelope > sampled), strict=True))
    # The table's density axis increases: the altitudes from the highest down.
    table = thrust_table(grid.throttle, grid.airspeed_mps, densities[::-1], envelope[:, :, ::-1].tolist())
    return SampledThrust(grid, densities, sampled, table, raised)


def check_trims(table: ThrustTable, sweeps: Sequence[Sweep]) -> list[TrimThrustCheck]:
    """The table's throttle and thrust at every trim of the sweeps (at the trim's true airspeed and density)."""
    return [
        TrimThrustCheck(
            s.condition,
            sample,
            table.throttle_for(sample.thrust_n, sample.true_airspeed_mps, sample.density_kgpm3),
            table.thrust(sample.throttle, sample.true_airspeed_mps, sample.density_kgpm3),
        )
        for s in sweeps
        for sample in s.samples
    ]
