"""A flight as columns of samples: the one record every output (log, plot, summary, compare) reads.

Columns are numpy arrays in SI units, named with their unit (``altitude_m``, ``pitch_rad``). The world frame
is ENU (x east, y north, z up) with its origin on the ground, so ``altitude_m`` is height above the ground.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

# name, unit, meaning: the state record. Angles are radians here; the log shows them in degrees.
COLUMNS: tuple[tuple[str, str, str], ...] = (
    ("time_s", "s", "simulated time since the start"),
    ("east_m", "m", "position east of the origin"),
    ("north_m", "m", "position north of the origin"),
    ("altitude_m", "m", "height above the ground (the origin's altitude)"),
    ("velocity_east_mps", "m/s", "velocity over the ground, east component"),
    ("velocity_north_mps", "m/s", "velocity, north component"),
    ("velocity_up_mps", "m/s", "velocity, up component: the rate of climb"),
    ("speed_mps", "m/s", "magnitude of the velocity"),
    ("ground_speed_mps", "m/s", "magnitude of the horizontal velocity"),
    (
        "airspeed_mps",
        "m/s",
        "the speed V the model's forces use (paper: (v - w) . i along the heading; point-mass: |v - w|)",
    ),
    ("pitch_rad", "rad", "pitch angle, nose up positive (the paper's alpha)"),
    ("bank_rad", "rad", "bank angle, right wing down positive (the paper's phi)"),
    ("heading_rad", "rad", "heading of the nose, clockwise from north (point-mass: of the air-relative velocity)"),
    ("track_rad", "rad", "direction of the horizontal velocity, clockwise from north"),
    ("flight_path_rad", "rad", "flight-path angle: climb of the velocity above the horizontal"),
    (
        "angle_of_attack_rad",
        "rad",
        "angle of attack the model uses (paper: the pitch angle; point-mass: pitch - gamma)",
    ),
    ("pitch_rate_radps", "rad/s", "pitch input: rate of change of pitch"),
    ("roll_rate_radps", "rad/s", "roll input: rate of change of bank"),
    ("thrust_n", "N", "thrust T"),
    ("lift_n", "N", "lift L"),
    ("drag_n", "N", "drag D"),
    ("weight_n", "N", "weight W"),
    ("f_vertical_n", "N", "vertical resultant (paper eq. 15; point-mass: the resultant's up component)"),
    ("f_forward_n", "N", "forward resultant (paper eq. 16; point-mass: horizontal, along the heading)"),
    ("f_side_n", "N", "side resultant (paper eq. 17; point-mass: horizontal, to the right of the heading)"),
    ("accel_east_mps2", "m/s^2", "acceleration, east component"),
    ("accel_north_mps2", "m/s^2", "acceleration, north component"),
    ("accel_up_mps2", "m/s^2", "acceleration, up component"),
    ("wind_east_mps", "m/s", "wind (the air's velocity over the ground), east component"),
    ("wind_north_mps", "m/s", "wind, north component"),
    ("wind_up_mps", "m/s", "wind, up component"),
    ("lift_coefficient", "1", "lift coefficient L / (q S), referred to the wing area S"),
    ("drag_coefficient", "1", "drag coefficient D / (q S), referred to the wing area S (paper: C_D A / S)"),
    ("load_factor", "1", "lift over weight"),
    ("density_kgpm3", "kg/m^3", "air density"),
)
COLUMN_NAMES: tuple[str, ...] = tuple(name for name, _, _ in COLUMNS)


@dataclass(frozen=True)
class Event:
    """Something that happened at ``time_s`` (s): ``kind`` is start, control, ground_contact, end or interrupted."""

    time_s: float
    kind: str
    text: str


@dataclass(frozen=True)
class Trajectory:
    """Samples of a flight: ``columns[name]`` is an array over time for every name in :data:`COLUMN_NAMES`.

    Every column is required, whoever records the flight (our models, JSBSim's recorder, a log read back).
    """

    columns: dict[str, np.ndarray]
    events: tuple[Event, ...] = field(default=())

    def __post_init__(self) -> None:
        missing = [name for name in COLUMN_NAMES if name not in self.columns]
        if missing:
            raise ValueError(f"trajectory lacks columns: {', '.join(missing)}")
        lengths = {len(values) for values in self.columns.values()}
        if len(lengths) != 1:
            raise ValueError("trajectory columns differ in length")

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]

    def __len__(self) -> int:
        return len(self.columns["time_s"])

    @property
    def time_s(self) -> np.ndarray:
        """Sample times (s)."""
        return self.columns["time_s"]


def unwrap_angles(values: np.ndarray, turn: float = 360.0) -> np.ndarray:
    """Angles (a ``turn`` is 360 deg, or 2 pi rad) with jumps of more than half a turn between samples removed.

    A sample that is not finite is kept as it is: ``np.unwrap`` alone makes every sample after a NaN or an
    infinity NaN (its correction is a cumulative sum). What ``compare`` and its difference figure both unwrap.
    """
    finite = np.isfinite(values)
    if finite.all():
        return np.unwrap(values, period=turn)
    unwrapped = values.copy()
    unwrapped[finite] = np.unwrap(values[finite], period=turn)
    return unwrapped
