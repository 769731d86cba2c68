"""What a validation measures: the steady figures of a climb or a turn, and how far two flights drift apart.

Every function reads :class:`~flightsim_cli.core.trajectory.Trajectory` columns (SI) and returns SI: m, s,
m/s, rad, rad/s. The same function measures JSBSim's flight and each of our models', so a difference in a
figure is a difference in the flights, never in the measuring. Conversion to display units happens only
through :data:`FIGURES` (``display_factor``), in the reports.

Definitions (the validation README repeats them):

* *steady* figures are measured over the case's window ``[start, end]`` (s): climb rate and turn rate are
  least-squares slopes, the flight-path angle, load factor, bank and speed are means, the turn radius is a
  least-squares circle through the ground track (:func:`circle_fit`);
* *changes* (altitude gained, speed change, heading change) are last sample minus first, over the whole
  flight; heading is unwrapped first, so a full turn counts 2 pi;
* *differences* between a model and JSBSim are over the whole time the two flights share, the model
  interpolated linearly onto JSBSim's sample times.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from flightsim_cli.core.conversions import DEG_TO_RAD, FPM_TO_MPS, FT_TO_M, KT_TO_MPS, LBF_TO_N
from flightsim_cli.core.trajectory import Trajectory
from flightsim_cli.units import Kind

ManoeuvreKind = Literal["climb", "level_turn"]
MANOEUVRE_KINDS: tuple[ManoeuvreKind, ...] = ("climb", "level_turn")


@dataclass(frozen=True)
class FigureSpec:
    """One measured figure: its name, label, the kind of quantity (for tolerances) and how it is shown.

    ``manoeuvres`` are the manoeuvres it is measured for; ``comparison`` marks a figure that exists only
    for a model against JSBSim (a difference between two flights), not for a flight on its own.
    """

    name: str
    label: str
    kind: Kind
    display_unit: str
    display_factor: float  # display value = SI value / display_factor
    manoeuvres: tuple[ManoeuvreKind, ...]
    comparison: bool = False
    relative: bool = True  # whether a relative difference means something (not for nominally-zero changes)

    def to_display(self, value_si: float) -> float:
        """``value_si`` in the display unit."""
        return value_si / self.display_factor


_CLIMB: tuple[ManoeuvreKind, ...] = ("climb",)
_TURN: tuple[ManoeuvreKind, ...] = ("level_turn",)
_BOTH: tuple[ManoeuvreKind, ...] = MANOEUVRE_KINDS

# In table order. SI unit of each kind: speed m/s, angle rad, angular_rate rad/s, length m.
FIGURES: dict[str, FigureSpec] = {
    spec.name: spec
    for spec in (
        FigureSpec("climb_rate", "rate of climb (window)", "speed", "ft/min", FPM_TO_MPS, _CLIMB),
        FigureSpec("flight_path_angle", "flight-path angle (window mean)", "angle", "deg", DEG_TO_RAD, _CLIMB),
        FigureSpec("time_to_climb", "time to climb 1000 ft", "time", "s", 1.0, _CLIMB),
        FigureSpec("mean_speed", "speed (window mean)", "speed", "kt", KT_TO_MPS, _BOTH),
        FigureSpec("held_speed", "held airspeed (window mean)", "speed", "kt", KT_TO_MPS, _BOTH),
        FigureSpec("altitude_gain", "altitude gained (whole flight)", "length", "ft", FT_TO_M, _CLIMB),
        FigureSpec("speed_change", "speed change (whole flight)", "speed", "kt", KT_TO_MPS, _CLIMB, relative=False),
        FigureSpec("turn_rate", "turn rate (window)", "angular_rate", "deg/s", DEG_TO_RAD, _TURN),
        FigureSpec("turn_rate_coordinated", "g tan(phi)/V (window)", "angular_rate", "deg/s", DEG_TO_RAD, _TURN),
        FigureSpec("turn_radius", "turn radius, circle fit (window)", "length", "m", 1.0, _TURN),
        FigureSpec("turn_radius_coordinated", "V^2/(g tan(phi)) (window)", "length", "m", 1.0, _TURN),
        FigureSpec("mean_bank", "bank angle (window mean)", "angle", "deg", DEG_TO_RAD, _TURN),
        FigureSpec("load_factor", "load factor L/W (window mean)", "dimensionless", "-", 1.0, _TURN),
        FigureSpec("heading_change", "heading change (whole flight)", "angle", "deg", DEG_TO_RAD, _TURN),
        FigureSpec("altitude_change", "altitude change (whole flight)", "length", "ft", FT_TO_M, _TURN, relative=False),
        FigureSpec("trim_alpha", "angle of attack at trim", "angle", "deg", DEG_TO_RAD, _BOTH),
        FigureSpec("trim_pitch", "pitch attitude at trim", "angle", "deg", DEG_TO_RAD, _BOTH),
        FigureSpec("trim_thrust", "thrust at trim", "force", "lbf", LBF_TO_N, _BOTH),
        FigureSpec("trim_throttle", "throttle at trim", "dimensionless", "-", 1.0, _BOTH),
        FigureSpec("mean_thrust", "thrust (window mean)", "force", "lbf", LBF_TO_N, _BOTH),
        FigureSpec("mean_throttle", "throttle (window mean)", "dimensionless", "-", 1.0, _BOTH),
        FigureSpec("altitude_rms_difference", "altitude difference, RMS", "length", "ft", FT_TO_M, _BOTH, True),
        FigureSpec("altitude_final_difference", "altitude difference, final", "length", "ft", FT_TO_M, _BOTH, True),
        FigureSpec("speed_rms_difference", "speed difference, RMS", "speed", "kt", KT_TO_MPS, _BOTH, True),
        FigureSpec("speed_final_difference", "speed difference, final", "speed", "kt", KT_TO_MPS, _BOTH, True),
        FigureSpec("position_rms_difference", "position difference, RMS", "length", "m", 1.0, _BOTH, True),
        FigureSpec("position_final_difference", "position difference, final", "length", "m", 1.0, _BOTH, True),
    )
}


def figures_for(manoeuvre: ManoeuvreKind, *, comparison: bool | None = None) -> list[FigureSpec]:
    """The figures measured for ``manoeuvre``, in table order; ``comparison`` filters on that flag."""
    return [
        spec
        for spec in FIGURES.values()
        if manoeuvre in spec.manoeuvres and (comparison is None or spec.comparison == comparison)
    ]


# --- small measuring tools ---------------------------------------------------------------------------------


def window_mask(time_s: np.ndarray, start_s: float, end_s: float) -> np.ndarray:
    """Samples with ``start_s <= t <= end_s`` (a small allowance for rounding in accumulated sample times)."""
    slack = 1e-9 * max(1.0, abs(end_s))
    return (time_s >= start_s - slack) & (time_s <= end_s + slack)


def linear_slope(time_s: np.ndarray, values: np.ndarray) -> float:
    """Least-squares slope of ``values`` against ``time_s`` (units of values per second); NaN if < 2 samples."""
    if time_s.size < 2:
        return math.nan
    t = time_s - time_s.mean()
    denominator = float(np.dot(t, t))
    if denominator == 0.0:
        return math.nan
    return float(np.dot(t, values - values.mean()) / denominator)


def circle_fit(east_m: np.ndarray, north_m: np.ndarray) -> tuple[float, float, float]:
    """Centre (m, m) and radius (m) of the least-squares circle through the points, by Kasa's method.

    Minimises sum (x^2 + y^2 + D x + E y + F)^2, a linear least-squares problem (numpy ``lstsq``); the centre
    is (-D/2, -E/2) and r^2 = (D^2 + E^2)/4 - F (I. Kasa, "A circle fitting procedure and its error analysis",
    IEEE Trans. Instrum. Meas. IM-25(1), 1976). The points are centred on their mean first, for conditioning.
    Accurate for arcs of a few tens of degrees and more; NaN when there are fewer than 3 points or they are
    collinear (a straight track has no finite radius).
    """
    if east_m.size < 3:
        return math.nan, math.nan, math.nan
    x0, y0 = float(east_m.mean()), float(north_m.mean())
    x, y = east_m - x0, north_m - y0
    design = np.column_stack([x, y, np.ones_like(x)])
    target = -(x * x + y * y)
    (d, e, f), _, rank, _ = np.linalg.lstsq(design, target, rcond=None)
    if rank < 3:
        return math.nan, math.nan, math.nan
    radius_squared = 0.25 * (d * d + e * e) - f
    if not radius_squared > 0.0:
        return math.nan, math.nan, math.nan
    return x0 - 0.5 * float(d), y0 - 0.5 * float(e), math.sqrt(float(radius_squared))


def coordinated_turn_rate_radps(gravity_mps2: float, bank_rad: float, speed_mps: float) -> float:
    """Turn rate omega = g tan(phi) / V (rad/s) of a level, coordinated turn.

    Anderson, *Introduction to Flight*, sec. 6.17 (turning flight): omega = g sqrt(n^2 - 1) / V with the load
    factor n = 1/cos(phi) in a level turn, and sqrt(n^2 - 1) = tan(phi).
    """
    return gravity_mps2 * math.tan(bank_rad) / speed_mps


def coordinated_turn_radius_m(gravity_mps2: float, bank_rad: float, speed_mps: float) -> float:
    """Turn radius R = V^2 / (g |tan(phi)|) (m) of a level, coordinated turn (Anderson, sec. 6.17).

    A radius, positive in a left turn (phi < 0) too, as the circle fit's is.
    """
    return speed_mps * speed_mps / (gravity_mps2 * abs(math.tan(bank_rad)))


# --- figures of one flight ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class Window:
    """The measuring window (s from the start of the flight)."""

    start_s: float
    end_s: float


def _windowed(trajectory: Trajectory, window: Window, column: str) -> tuple[np.ndarray, np.ndarray]:
    mask = window_mask(trajectory.time_s, window.start_s, window.end_s)
    return trajectory.time_s[mask], trajectory[column][mask]


def _window_mean(trajectory: Trajectory, window: Window, column: str) -> float:
    _, values = _windowed(trajectory, window, column)
    return float(values.mean()) if values.size else math.nan


def _change(trajectory: Trajectory, column: str, *, angle: bool = False) -> float:
    values = trajectory[column]
    if angle:
        values = np.unwrap(values)
    return float(values[-1] - values[0])


def _reaches(trajectory: Trajectory, window: Window) -> bool:
    """Whether the flight lasts to the end of the window (a model may end early, on the ground)."""
    return bool(trajectory.time_s[-1] >= window.end_s - 1e-9 * max(1.0, window.end_s))


def climb_figures(trajectory: Trajectory, window: Window) -> dict[str, float]:
    """Rate of climb (m/s), flight-path angle (rad), mean speed (m/s), altitude gained (m), speed change (m/s)."""
    steady = _reaches(trajectory, window)
    time, altitude = _windowed(trajectory, window, "altitude_m")
    return {
        "climb_rate": linear_slope(time, altitude) if steady else math.nan,
        "flight_path_angle": _window_mean(trajectory, window, "flight_path_rad") if steady else math.nan,
        "mean_speed": _window_mean(trajectory, window, "speed_mps") if steady else math.nan,
        "altitude_gain": _change(trajectory, "altitude_m"),
        "speed_change": _change(trajectory, "speed_mps"),
    }


def turn_figures(trajectory: Trajectory, window: Window, gravity_mps2: float) -> dict[str, float]:
    """Turn rate (rad/s), radius (m), their coordinated-turn values, mean bank, load factor, heading change...

    The turn rate is the rate of change of the *track* (the direction of the horizontal velocity): that is
    what turns in a turn, and it is defined for a model whose nose never yaws (the paper's). The radius is a
    circle fitted to the ground track. ``turn_rate_coordinated`` and ``turn_radius_coordinated`` are the
    level coordinated-turn relations evaluated at this flight's own mean bank and mean speed, with
    ``gravity_mps2`` (the case's effective g).
    """
    figures = dict.fromkeys(
        (
            "turn_rate",
            "turn_rate_coordinated",
            "turn_radius",
            "turn_radius_coordinated",
            "mean_bank",
            "mean_speed",
            "load_factor",
        ),
        math.nan,
    )
    if _reaches(trajectory, window):
        time, track = _windowed(trajectory, window, "track_rad")
        _, east = _windowed(trajectory, window, "east_m")
        _, north = _windowed(trajectory, window, "north_m")
        bank = _window_mean(trajectory, window, "bank_rad")
        speed = _window_mean(trajectory, window, "speed_mps")
        figures.update(
            turn_rate=linear_slope(time, np.unwrap(track)),
            turn_rate_coordinated=coordinated_turn_rate_radps(gravity_mps2, bank, speed),
            turn_radius=circle_fit(east, north)[2],
            turn_radius_coordinated=coordinated_turn_radius_m(gravity_mps2, bank, speed),
            mean_bank=bank,
            mean_speed=speed,
            load_factor=_window_mean(trajectory, window, "load_factor"),
        )
    figures["heading_change"] = _change(trajectory, "heading_rad", angle=True)
    figures["altitude_change"] = _change(trajectory, "altitude_m")
    return figures


@dataclass(frozen=True)
class FlightExtras:
    """What a flight knows besides its trajectory (SI): its trim, its throttle and the airspeed it held.

    ``trim_*`` are the trimmed state the flight started from (NaN where there was no trim of its own, as in a
    replay); ``trim_pitch_rad`` is the Euler pitch attitude. ``throttle`` and ``held_airspeed_mps`` are
    arrays over the trajectory's samples (None, or NaN where the flight has no engine).
    """

    trim_alpha_rad: float = math.nan
    trim_pitch_rad: float = math.nan
    trim_thrust_n: float = math.nan
    trim_throttle: float = math.nan
    throttle: np.ndarray | None = None
    held_airspeed_mps: np.ndarray | None = None


CLIMB_FOR_TIME_M = 1000.0 * FT_TO_M  # m: the time to climb is the time to gain 1000 ft


def time_to_climb_s(trajectory: Trajectory, gain_m: float = CLIMB_FOR_TIME_M) -> float:
    """When the flight first stands ``gain_m`` above its start (s, linear between samples); NaN if never."""
    above = trajectory["altitude_m"] - trajectory["altitude_m"][0] - gain_m
    reached = np.flatnonzero(above >= 0.0)
    if not reached.size:
        return math.nan
    i = int(reached[0])
    if i == 0:
        return 0.0
    t0, t1, a0, a1 = trajectory.time_s[i - 1], trajectory.time_s[i], above[i - 1], above[i]
    return float(t0 + (t1 - t0) * (-a0) / (a1 - a0))


def _array_mean(trajectory: Trajectory, window: Window, values: np.ndarray | None) -> float:
    if values is None or not _reaches(trajectory, window):
        return math.nan
    mask = window_mask(trajectory.time_s, window.start_s, window.end_s)
    return float(values[mask].mean()) if mask.any() else math.nan


def power_figures(trajectory: Trajectory, window: Window, extras: FlightExtras) -> dict[str, float]:
    """Trimmed alpha, pitch, thrust and throttle; thrust, throttle and held airspeed over the window (SI)."""
    steady = _reaches(trajectory, window)
    return {
        "trim_alpha": extras.trim_alpha_rad,
        "trim_pitch": extras.trim_pitch_rad,
        "trim_thrust": extras.trim_thrust_n,
        "trim_throttle": extras.trim_throttle,
        "mean_thrust": _window_mean(trajectory, window, "thrust_n") if steady else math.nan,
        "mean_throttle": _array_mean(trajectory, window, extras.throttle),
        "held_speed": _array_mean(trajectory, window, extras.held_airspeed_mps),
    }


def flight_figures(
    manoeuvre: ManoeuvreKind,
    trajectory: Trajectory,
    window: Window,
    gravity_mps2: float,
    extras: FlightExtras | None = None,
) -> dict[str, float]:
    """The figures of one flight for ``manoeuvre`` (SI), keyed as in :data:`FIGURES`."""
    if manoeuvre == "climb":
        figures = climb_figures(trajectory, window)
        figures["time_to_climb"] = time_to_climb_s(trajectory)
    else:
        figures = turn_figures(trajectory, window, gravity_mps2)
    return figures | power_figures(trajectory, window, extras or FlightExtras())


# --- a model against JSBSim --------------------------------------------------------------------------------


def shared_mask(reference: Trajectory, other: Trajectory) -> np.ndarray:
    """The reference's samples within the time span of ``other``."""
    time = reference.time_s
    return (time >= other.time_s[0]) & (time <= other.time_s[-1])


def interpolated(other: Trajectory, time_s: np.ndarray, column: str) -> np.ndarray:
    """``other[column]`` interpolated linearly at ``time_s`` (s)."""
    return np.interp(time_s, other.time_s, other[column])


def difference_figures(reference: Trajectory, other: Trajectory) -> dict[str, float]:
    """RMS and final differences (other - reference) of altitude (m), speed (m/s) and position (m).

    Over the time the flights share; the position difference is the 3-D distance between the two aircraft.
    Final differences are at the last shared sample (which is the reference's last one unless ``other``
    ended early).
    """
    mask = shared_mask(reference, other)
    if not mask.any():
        return {spec.name: math.nan for spec in FIGURES.values() if spec.comparison}
    time = reference.time_s[mask]

    def difference(column: str) -> np.ndarray:
        return interpolated(other, time, column) - reference[column][mask]

    d_altitude = difference("altitude_m")
    d_speed = difference("speed_mps")
    distance = np.sqrt(difference("east_m") ** 2 + difference("north_m") ** 2 + d_altitude**2)

    def rms(x: np.ndarray) -> float:
        return float(np.sqrt(np.mean(x * x)))

    return {
        "altitude_rms_difference": rms(d_altitude),
        "altitude_final_difference": float(d_altitude[-1]),
        "speed_rms_difference": rms(d_speed),
        "speed_final_difference": float(d_speed[-1]),
        "position_rms_difference": rms(distance),
        "position_final_difference": float(distance[-1]),
    }
