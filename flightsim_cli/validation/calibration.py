"""Point-mass parameters of a JSBSim aircraft, from its straight-and-level trims at several speeds.

At each speed JSBSim trims the aircraft (:func:`flightsim_cli.validation.jsbsim_flight.trim_at`); the trim gives the
angle of attack alpha (``aero/alpha-rad``) and the wind-axis lift and drag coefficients C_L = L/(qS) and
C_D = D/(qS). Then, by linear least squares:

* the lift curve C_L = C_L0 + a alpha gives the slope a and the zero-lift angle alpha_0 = -C_L0 / a;
* the drag polar C_D = C_D0 + k C_L^2 gives C_D0 and k;
* the stall limit C_L,max is the lift coefficient of the slowest straight trim JSBSim finds, the speed found
  by bisection (to ``STALL_SPEED_RESOLUTION_MPS``) below the slowest speed of the sweep.

These are *trimmed* coefficients: they include the tail's and the elevator's share at each trim, which is
what a point mass that flies trimmed needs (not the wing-body table of the aircraft file). C_L,max is the
limit of what JSBSim can trim (elevator authority, the trim algorithm), which is at or below the aircraft
file's aerodynamic maximum.

The fitting is separate from JSBSim (:func:`calibrate` takes any trim function), so the tests recover known
parameters from a synthetic aircraft trimmed by the point-mass model itself. ``flightsim calibrate`` fits
the same curves over a whole envelope of altitudes and weights (:mod:`flightsim_cli.validation.envelope`).

A validation case calibrates its own point-mass model (:func:`calibrate_for_case`): straight trims at the
case's altitude, weight and loading, at true airspeeds within +-2% of the speed at which straight flight has
the case's lift coefficient (the case's own speed for a climb, V sqrt(cos(phi)) for a level turn at bank
phi, whose load factor is 1/cos(phi)). The fit is then a local tangent of JSBSim's trimmed aerodynamics
at the lift coefficient the case flies. A wide sweep is not: the c172p's lift table is piecewise linear in
alpha (its slope is 5.3 /rad below alpha = 0.09 rad, 10 /rad from 0.09 to 0.10, 4.5 from 0.10 to 0.12) and
its drag table has a row per degree, so a line through 60-125 KCAS misses the trims by up to 0.020 in C_L at
the 60-degree turn's condition (0.042 at the climb's), and +-10% about the case by up to 0.014, where +-2%
stays within 0.0030 (``make measurements``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from flightsim_cli.core.conversions import KT_TO_MPS
from flightsim_cli.validation.cases import Start

if TYPE_CHECKING:
    from flightsim_cli.validation.jsbsim_flight import TrimPoint

STALL_SPEED_RESOLUTION_MPS = 0.25 * KT_TO_MPS  # m/s: the bisection for the slowest trim stops within it
STALL_SEARCH_FLOOR = 0.3  # the bisection starts from this fraction of the slowest speed of the sweep
# A case's sweep: these fractions of the straight-flight speed with the case's lift coefficient (see above).
CASE_SPEED_FACTORS: tuple[float, ...] = (0.98, 0.99, 1.0, 1.01, 1.02)


@dataclass(frozen=True)
class TrimSample:
    """One straight-and-level trim: its speed (m/s, as asked), alpha (rad), C_L, C_D and the aircraft (SI).

    The last three are known for JSBSim's trims (NaN where a trim function does not say): the true airspeed
    (``velocities/vtrue-fps``), the density (``atmosphere/rho-slugs_ft3``) and the throttle
    (``fcs/throttle-cmd-norm[0]``), which the thrust table is checked against.
    """

    airspeed_mps: float
    alpha_rad: float
    lift_coefficient: float
    drag_coefficient: float
    mass_kg: float
    wing_area_m2: float
    thrust_n: float
    true_airspeed_mps: float = math.nan
    density_kgpm3: float = math.nan
    throttle: float = math.nan


class CalibrationError(Exception):
    """The calibration cannot be made: too few trims, or none at the reference speed."""


class TrimSetupError(Exception):
    """A trim function that cannot be set up at all (a weight out of reach, an unknown property).

    Not a failed trim: it is never taken for "no trim at this speed", it stops the calibration.
    """


TrimFn = Callable[[float], TrimSample]  # airspeed (m/s) -> trim; raises an Exception when it cannot trim


@dataclass(frozen=True)
class Calibration:
    """The point-mass parameters (SI, rad) fitted to the trims, with the fits' largest residuals."""

    aircraft: str
    samples: tuple[TrimSample, ...]
    reference: TrimSample
    lift_slope_per_rad: float
    zero_lift_angle_rad: float
    max_lift_coefficient: float
    stall_speed_mps: float
    zero_lift_drag_coefficient: float
    induced_drag_factor: float
    lift_residual: float  # largest |C_L - fit|
    drag_residual: float  # largest |C_D - fit|
    failed_speeds_mps: tuple[float, ...]


def fit_lift_curve(alpha_rad: np.ndarray, lift_coefficient: np.ndarray) -> tuple[float, float, float]:
    """Least-squares C_L = a (alpha - alpha_0): (a per rad, alpha_0 rad, largest |residual|)."""
    slope, intercept = np.polyfit(alpha_rad, lift_coefficient, 1)
    residual = float(np.max(np.abs(lift_coefficient - (intercept + slope * alpha_rad))))
    return float(slope), float(-intercept / slope), residual


def fit_drag_polar(lift_coefficient: np.ndarray, drag_coefficient: np.ndarray) -> tuple[float, float, float]:
    """Least-squares C_D = C_D0 + k C_L^2: (C_D0, k, largest |residual|)."""
    k, cd0 = np.polyfit(lift_coefficient**2, drag_coefficient, 1)
    residual = float(np.max(np.abs(drag_coefficient - (cd0 + k * lift_coefficient**2))))
    return float(cd0), float(k), residual


def slowest_trim_and_failure(trim: TrimFn, slowest_good: TrimSample) -> tuple[TrimSample, str]:
    """The slowest speed that still trims, by bisection below ``slowest_good`` (to the resolution).

    Also returns what the trim function said at the fastest speed that failed below it (the error's text;
    empty if no speed failed): JSBSim names the acceleration it could not zero there, which tells a stall
    (``wdot``) from a lack of thrust (``udot``).
    """
    good, low, said = slowest_good, STALL_SEARCH_FLOOR * slowest_good.airspeed_mps, ""
    while good.airspeed_mps - low > STALL_SPEED_RESOLUTION_MPS:
        middle = 0.5 * (low + good.airspeed_mps)
        try:
            good = trim(middle)
        except TrimSetupError:
            raise
        except Exception as error:  # any trim failure means "too slow" here (the trim function's own errors vary)
            low, said = middle, str(error)
    return good, said


def stall_search_trims(slowest_good_mps: float) -> int:
    """The trims :func:`slowest_trim_and_failure` makes below a slowest good trim at ``slowest_good_mps`` (m/s).

    Each halves the span from :data:`STALL_SEARCH_FLOOR` of that speed up to it, until it is within
    :data:`STALL_SPEED_RESOLUTION_MPS`.
    """
    span = (1.0 - STALL_SEARCH_FLOOR) * slowest_good_mps
    return math.ceil(math.log2(span / STALL_SPEED_RESOLUTION_MPS)) if span > STALL_SPEED_RESOLUTION_MPS else 0


def slowest_trim(trim: TrimFn, slowest_good: TrimSample) -> TrimSample:
    """The slowest speed that still trims, by bisection below ``slowest_good`` (to the resolution)."""
    return slowest_trim_and_failure(trim, slowest_good)[0]


def calibrate(aircraft: str, trim: TrimFn, speeds_mps: Sequence[float], reference_speed_mps: float) -> Calibration:
    """Trim at each speed, fit the lift curve and the drag polar, find the stall limit (module docstring).

    Speeds where the trim fails are left out (and listed); at least three must trim, the reference one among
    them. Raises :class:`CalibrationError`.
    """
    samples, failed = [], []
    for speed in sorted({*speeds_mps, reference_speed_mps}):
        try:
            samples.append(trim(speed))
        except Exception:  # the trim's own error type is the caller's (JsbsimError for JSBSim): left out, listed
            failed.append(speed)
    if len(samples) < 3:
        raise CalibrationError(f"{aircraft}: only {len(samples)} of the speeds trimmed; a fit needs three")
    reference = next((s for s in samples if s.airspeed_mps == reference_speed_mps), None)
    if reference is None:
        raise CalibrationError(f"{aircraft}: no trim at the reference speed {reference_speed_mps:g} m/s")
    alpha = np.array([s.alpha_rad for s in samples])
    cl = np.array([s.lift_coefficient for s in samples])
    cd = np.array([s.drag_coefficient for s in samples])
    slope, zero_lift_angle, lift_residual = fit_lift_curve(alpha, cl)
    cd0, k, drag_residual = fit_drag_polar(cl, cd)
    stall = slowest_trim(trim, samples[0])
    return Calibration(
        aircraft=aircraft,
        samples=tuple(samples),
        reference=reference,
        lift_slope_per_rad=slope,
        zero_lift_angle_rad=zero_lift_angle,
        max_lift_coefficient=max(stall.lift_coefficient, float(cl.max())),
        stall_speed_mps=stall.airspeed_mps,
        zero_lift_drag_coefficient=cd0,
        induced_drag_factor=k,
        lift_residual=lift_residual,
        drag_residual=drag_residual,
        failed_speeds_mps=tuple(failed),
    )


# --- JSBSim ------------------------------------------------------------------------------------------------


def trim_sample(airspeed_mps: float, point: TrimPoint) -> TrimSample:
    """The :class:`TrimSample` of JSBSim's trimmed state ``point``, trimmed at ``airspeed_mps`` (as asked)."""
    return TrimSample(
        airspeed_mps=airspeed_mps,
        alpha_rad=point.alpha_rad,
        lift_coefficient=point.lift_coefficient,
        drag_coefficient=point.drag_coefficient,
        mass_kg=point.mass_kg,
        wing_area_m2=point.wing_area_m2,
        thrust_n=point.thrust_n,
        true_airspeed_mps=point.true_airspeed_mps,
        density_kgpm3=point.density_kgpm3,
        throttle=point.throttle,
    )


def start_trim_function(trim_at: Callable[[Start, float], TrimPoint], start: Start) -> TrimFn:
    """A trim function for :func:`calibrate`: straight and level at ``start`` with its airspeed replaced.

    ``trim_at(start, bank)`` is :func:`flightsim_cli.validation.jsbsim_flight.trim_at` bound to an aircraft (or
    a :class:`flightsim_cli.validation.models.ModelContext`'s); the speed given to the trim function is of
    ``start``'s kind (calibrated or true).
    """

    def trim(airspeed_mps: float) -> TrimSample:
        point = trim_at(replace(start, airspeed_mps=airspeed_mps), 0.0)
        return trim_sample(airspeed_mps, point)

    return trim


def straight_equivalent_airspeed_mps(true_airspeed_mps: float, bank_rad: float) -> float:
    """True airspeed (m/s) of straight, level flight with the lift coefficient of a level turn at ``bank_rad``.

    Same altitude and weight: the turn's lift is W/cos(phi) (Anderson, *Introduction to Flight*, sec. 6.17),
    so q S C_L is the same in straight flight at V sqrt(cos(phi)). For a climb (bank 0) it is V itself: the
    climb's C_L is that of level flight at its speed within cos(gamma) and the thrust's share, about 2%
    (c172p at 6.5 deg), which the +-2% sweep covers.
    """
    return true_airspeed_mps * math.sqrt(math.cos(bank_rad))


def calibrate_for_case(
    aircraft: str, trim_at: Callable[[Start, float], TrimPoint], start: Start, true_airspeed_mps: float, bank_rad: float
) -> Calibration:
    """The point-mass parameters for one validation case: straight trims near the case's lift coefficient.

    ``start`` is the case's start (altitude, weight, loading, position); ``true_airspeed_mps`` the true
    airspeed of JSBSim's trim at it and ``bank_rad`` the case's bank (0 for a climb). The sweep is
    :data:`CASE_SPEED_FACTORS` times :func:`straight_equivalent_airspeed_mps`, in true airspeed, the middle
    one the reference; then :func:`calibrate` (five trims and the stall bisection: about 14 trims, 0.1 s).
    """
    centre = straight_equivalent_airspeed_mps(true_airspeed_mps, bank_rad)
    speeds = tuple(factor * centre for factor in CASE_SPEED_FACTORS)
    at = replace(start, airspeed_kind="true")
    return calibrate(aircraft, start_trim_function(trim_at, at), speeds, speeds[len(speeds) // 2])


def describe_calibration(calibration: Calibration) -> str:
    """One line: where the trims were, the fitted parameters and the fits' largest residuals (display units)."""
    samples = calibration.samples
    ref = calibration.reference
    return (
        f"{len(samples)} straight trims at {ref.airspeed_mps / KT_TO_MPS:.4g} KTAS "
        f"({samples[0].airspeed_mps / KT_TO_MPS:.4g}-{samples[-1].airspeed_mps / KT_TO_MPS:.4g}; C_L "
        f"{min(s.lift_coefficient for s in samples):.3f}-{max(s.lift_coefficient for s in samples):.3f}): "
        f"a = {calibration.lift_slope_per_rad:.4g} /rad, "
        f"alpha_0 = {math.degrees(calibration.zero_lift_angle_rad):.4g} deg, "
        f"C_D = {calibration.zero_lift_drag_coefficient:.4g} + {calibration.induced_drag_factor:.4g} C_L^2, "
        f"C_L,max = {calibration.max_lift_coefficient:.4g} (slowest trim "
        f"{calibration.stall_speed_mps / KT_TO_MPS:.4g} KTAS); largest residuals C_L "
        f"{calibration.lift_residual:.2g}, C_D {calibration.drag_residual:.2g}"
    )


def calibration_values(calibration: Calibration) -> dict[str, float]:
    """The fitted parameters as named SI numbers (for the reference file and the JSON output)."""
    return {
        "lift_slope_per_rad": calibration.lift_slope_per_rad,
        "zero_lift_angle_rad": calibration.zero_lift_angle_rad,
        "max_lift_coefficient": calibration.max_lift_coefficient,
        "stall_speed_mps": calibration.stall_speed_mps,
        "zero_lift_drag_coefficient": calibration.zero_lift_drag_coefficient,
        "induced_drag_factor": calibration.induced_drag_factor,
        "lift_residual": calibration.lift_residual,
        "drag_residual": calibration.drag_residual,
        "reference_airspeed_mps": calibration.reference.airspeed_mps,
        "slowest_sweep_airspeed_mps": calibration.samples[0].airspeed_mps,
        "fastest_sweep_airspeed_mps": calibration.samples[-1].airspeed_mps,
    }
