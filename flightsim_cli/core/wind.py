"""Wind: a mean wind, a linear shear with height, and Dryden turbulence (MIL-F-8785C), in the world frame.

The wind ``w`` is the velocity of the air mass over the ground (m/s, ENU: east, north, up), the vector the
air moves *towards* (a wind "from 270 deg at 10 m/s" is ``east = +10``). A model's forces use the velocity
relative to the air, ``v - w``. Here

    w(t, z) = w_mean + s (z - z_ref) + w_gust(t)

with ``s`` the horizontal shear (change of the east and north components per metre of height, 1/s) about
the reference height ``z_ref`` (m above the ground), and ``w_gust`` a Dryden turbulence series.

Turbulence (:func:`dryden_gusts`) follows the Dryden spectra of MIL-F-8785C, section 3.7.2 (with the
transfer functions of MIL-HDBK-1797, appendix A): the longitudinal component u along a fixed direction
(the flight's initial heading), the lateral component v to its right, the vertical component w up. It is a
time series generated once per run, before the flight, from a seeded random generator, so a run is
deterministic. A loaded scenario holds only its description (:class:`DrydenTurbulence`: the parameters, the
seed, how many samples); :meth:`Wind.with_gusts` generates the series when the flight starts, so that
checking a scenario costs nothing however long its series would be.

*Frozen field (Taylor's hypothesis):* the turbulence is a field in space that does not change while the
aircraft crosses it at the nominal airspeed V, so a spatial frequency Omega (rad/m) is the temporal frequency
omega = Omega V. The series is therefore a function of time alone; it does not depend on where the aircraft
is, nor rotate with it when it turns (valid while the flight stays near the nominal airspeed and height, and
the intensity is small against the airspeed).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Literal, NamedTuple

import numpy as np

from flightsim_cli.core.conversions import FT_TO_M, KT_TO_MPS
from flightsim_cli.core.jit import compiled, kernel

WindFn = Callable[[float, float, float, float], tuple[float, float, float]]
Severity = Literal["light", "moderate", "severe"]
SEVERITIES: tuple[Severity, ...] = ("light", "moderate", "severe")

# MIL-F-8785C 3.7.2.3 (low altitude): the wind speed at 20 ft, W20 (kt), of each severity.
WIND_AT_20_FT_KT: dict[str, float] = {"light": 15.0, "moderate": 30.0, "severe": 45.0}
# MIL-F-8785C 3.7.2.1 (medium/high altitude): the curve of figure 7 (probability of exceedance of the
# intensity) that each severity uses: light 1e-2, moderate 1e-3, severe 1e-5.
EXCEEDANCE_CURVE: dict[str, int] = {"light": 2, "moderate": 3, "severe": 5}
# MIL-F-8785C figure 7: turbulence intensity sigma (ft/s) against altitude (ft), one row per probability of
# exceedance 2e-1, 1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6 (as transcribed in JSBSim's FGWinds.cpp).
EXCEEDANCE_ALTITUDE_FT = (500.0, 1750.0, 3750.0, 7500.0, 15000.0, 25000.0, 35000.0, 45000.0, 55000.0, 65000.0,
                          75000.0, 80000.0)  # fmt: skip
EXCEEDANCE_SIGMA_FTPS = (
    (3.2, 2.2, 1.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    (4.2, 3.6, 3.3, 1.6, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    (6.6, 6.9, 7.4, 6.7, 4.6, 2.7, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0),
    (8.6, 9.6, 10.6, 10.1, 8.0, 6.6, 5.0, 4.2, 2.7, 0.0, 0.0, 0.0),
    (11.8, 13.0, 16.0, 15.1, 11.6, 9.7, 8.1, 8.2, 7.9, 4.9, 3.2, 2.1),
    (15.6, 17.6, 23.0, 23.6, 22.1, 20.0, 16.0, 15.1, 12.1, 7.9, 6.2, 5.1),
    (18.7, 21.5, 28.4, 30.2, 30.7, 31.0, 25.2, 23.1, 17.5, 10.7, 8.4, 7.2),
)
LOW_ALTITUDE_FT = 1000.0  # ft: the low-altitude model holds below (MIL-F-8785C 3.7.2.3)
HIGH_ALTITUDE_FT = 2000.0  # ft: the medium/high-altitude model holds above (3.7.2.1); linear in between
MIN_HEIGHT_FT = 10.0  # ft: the low-altitude formulas are used no lower (they vanish at the ground)
HIGH_ALTITUDE_SCALE_FT = 1750.0  # ft: L_u = L_v = L_w above 2000 ft (3.7.2.1)


class GustsNotGeneratedError(RuntimeError):
    """A wind with turbulence was flown before its series was generated (:meth:`Wind.with_gusts`)."""


@dataclass(frozen=True)
class DrydenParameters:
    """Intensities sigma (m/s) and scale lengths L (m) of the u, v, w components, and the frozen field's V (m/s)."""

    sigma_u_mps: float
    sigma_v_mps: float
    sigma_w_mps: float
    scale_u_m: float
    scale_v_m: float
    scale_w_m: float
    airspeed_mps: float


def mil_f_8785c_parameters(severity: Severity, height_m: float, airspeed_mps: float) -> DrydenParameters:
    """Dryden intensities and scale lengths of MIL-F-8785C at ``height_m`` (m above the ground), SI.

    Low altitude, h < 1000 ft (3.7.2.3): L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2 (h in ft),
    sigma_w = 0.1 W20, sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4. Medium and high altitude,
    h > 2000 ft (3.7.2.1): L_u = L_v = L_w = 1750 ft, sigma_u = sigma_v = sigma_w from figure 7 at the
    severity's probability of exceedance. Between 1000 and 2000 ft both the scales and the intensities are
    interpolated linearly, as JSBSim does. Heights below 10 ft are taken as 10 ft.
    """
    h = max(height_m / FT_TO_M, MIN_HEIGHT_FT)
    sigma_w_low = 0.1 * WIND_AT_20_FT_KT[severity] * KT_TO_MPS / FT_TO_M  # ft/s
    curve = EXCEEDANCE_SIGMA_FTPS[EXCEEDANCE_CURVE[severity]]
    sigma_high = float(np.interp(h, EXCEEDANCE_ALTITUDE_FT, curve))  # ft/s, held beyond the table's ends
    if h <= LOW_ALTITUDE_FT:
        factor = 0.177 + 0.000823 * h
        scale_uv, scale_w = h / factor**1.2, h
        sigma_uv, sigma_w = sigma_w_low / factor**0.4, sigma_w_low
    elif h <= HIGH_ALTITUDE_FT:
        f = (h - LOW_ALTITUDE_FT) / (HIGH_ALTITUDE_FT - LOW_ALTITUDE_FT)
        scale_uv = scale_w = LOW_ALTITUDE_FT + f * (HIGH_ALTITUDE_SCALE_FT - LOW_ALTITUDE_FT)
        sigma_uv = sigma_w = sigma_w_low + f * (sigma_high - sigma_w_low)
    else:
        scale_uv = scale_w = HIGH_ALTITUDE_SCALE_FT
        sigma_uv = sigma_w = sigma_high
    return DrydenParameters(
        sigma_u_mps=sigma_uv * FT_TO_M,
        sigma_v_mps=sigma_uv * FT_TO_M,
        sigma_w_mps=sigma_w * FT_TO_M,
        scale_u_m=scale_uv * FT_TO_M,
        scale_v_m=scale_uv * FT_TO_M,
        scale_w_m=scale_w * FT_TO_M,
        airspeed_mps=airspeed_mps,
    )


MAX_STEP_PER_TAU = 800.0  # step / tau beyond which exp(-step / tau) is 0 in floats: independent samples


def _regularised_lower_gamma(k: int, x: float) -> float:
    """P(k, x) = 1 - exp(-x) sum_{n<k} x^n / n!, the regularised lower incomplete gamma function (integer k >= 1).

    Accurate to rounding for every finite x >= 0: below x = 1 summed as the tail exp(-x) sum_{n>=k} x^n / n!
    of the exponential series (P(k, x) ~ x^k / k! there, which the difference would lose to cancellation);
    from x = 1 as the difference, which loses no digit worth keeping (P(k, x) >= P(3, 1) = 0.08 for k <= 3).
    """
    if x < 1.0:
        term = math.exp(-x) * x**k / math.factorial(k)
        total, n = 0.0, k
        while term > 1e-17 * total:
            total += term
            n += 1
            term *= x / n
        return total
    head, term = 0.0, 1.0
    for n in range(k):
        head += term
        term *= x / (n + 1)
    return 1.0 - math.exp(-x) * head


class ShapingFilterStep(NamedTuple):
    """A shaping filter discretised over one sample interval, its time in units of tau (unit-variance output).

    x_{k+1} = phi x_k + noise_factor e_k, x_0 = state_factor e_0 (e_k independent standard normal vectors), and
    the output is output . x_k. ``noise_factor`` is a lower-triangular square root of the noise covariance Q.
    """

    phi: np.ndarray
    noise_factor: np.ndarray
    state_factor: np.ndarray
    output: np.ndarray


def _first_order(step_per_tau: float) -> ShapingFilterStep:
    """H_u(s) = 1 / (1 + tau s) over r = step / tau (1), its state scaled to unit variance (Ornstein-Uhlenbeck).

    With the time in units of tau, dx/dt = -x + sqrt(2) eta keeps the stationary variance P = 1; its exact
    discretisation is Phi = exp(-r), Q = 1 - exp(-2 r), written -expm1(-2 r) so that it stays exact (and
    positive) for r down to the smallest float, where the state hardly changes from one sample to the next.
    """
    r = step_per_tau
    return ShapingFilterStep(
        phi=np.array([[math.exp(-r)]]),
        noise_factor=np.array([[math.sqrt(-math.expm1(-2.0 * r))]]),
        state_factor=np.array([[1.0]]),
        output=np.array([1.0]),
    )


def _second_order(step_per_tau: float) -> ShapingFilterStep:
    """H(s) = (1 + sqrt(3) tau s) / (1 + tau s)^2 (the Dryden v and w form) over r = step / tau, unit variance.

    With the time in units of tau, the controllable canonical form x1' = x2, x2' = -x1 - 2 x2 + eta has the
    stationary covariance P = I / 4 (the Lyapunov equation A P + P A^T + B B^T = 0) and the output
    y = x1 + sqrt(3) x2 the variance (1 + 3) / 4 = 1. A has the double eigenvalue -1, so (Cayley-Hamilton)

        Phi(r) = exp(-r) [[1 + r, r], [-r, 1 - r]],   exp(A u) B = exp(-u) (u, 1 - u)

    and the noise covariance Q = int_0^r exp(A u) B B^T exp(A^T u) du (Van Loan's integral; equal to
    P - Phi P Phi^T) is, with I_n = int_0^r u^n exp(-2 u) du = n! / 2^(n+1) P(n + 1, 2 r),

        Q11 = I_2,   Q12 = I_1 - I_2,   Q22 = I_0 - 2 I_1 + I_2

    each accurate to rounding for every r: the difference P - Phi P Phi^T lost every digit of Q11 ~ r^3 / 3
    once r^3 fell below the rounding of P (r below about 1e-5: an airspeed of a few cm/s, or a scale length
    of thousands of km), and Q was then no covariance (the factorisation failed). Q's Cholesky factor is
    written out, its square roots of what rounding may leave just below 0 taken as 0 (r below 1e-100).
    """
    r = step_per_tau
    i0 = 0.5 * _regularised_lower_gamma(1, 2.0 * r)
    i1 = 0.25 * _regularised_lower_gamma(2, 2.0 * r)
    i2 = 0.25 * _regularised_lower_gamma(3, 2.0 * r)
    q11, q12, q22 = i2, i1 - i2, i0 - 2.0 * i1 + i2
    l11 = math.sqrt(max(q11, 0.0))
    l21 = q12 / l11 if l11 > 0.0 else 0.0
    l22 = math.sqrt(max(q22 - l21 * l21, 0.0))
    decay = math.exp(-r)
    return ShapingFilterStep(
        phi=decay * np.array([[1.0 + r, r], [-r, 1.0 - r]]),
        noise_factor=np.array([[l11, 0.0], [l21, l22]]),
        state_factor=0.5 * np.eye(2),
        output=np.array([1.0, math.sqrt(3.0)]),
    )


def shaping_filter_series(
    kind: Literal["first", "second"], tau_s: float, step_s: float, n: int, rng: np.random.Generator
) -> np.ndarray:
    """``n`` samples, ``step_s`` (s) apart, of a Dryden shaping filter's output: unit variance, stationary.

    Discretised exactly: x_{k+1} = Phi x_k + w_k with w_k ~ N(0, Q), Q the covariance that keeps the stationary
    covariance P (Van Loan's integral, in closed form: :func:`_first_order`, :func:`_second_order`), and
    x_0 ~ N(0, P). So the series has exactly the filter's autocorrelation at the sample times, whatever the
    step (no Tustin or Euler approximation), and it is defined for every time constant ``tau_s`` (s) in
    [0, inf]: as tau / step grows the series tends to a constant drawn once (at tau = inf it is one), as it
    falls to independent samples (from step / tau = 800 on, where exp(-step / tau) is 0, it is).
    """
    step_per_tau = step_s / tau_s if tau_s * MAX_STEP_PER_TAU > step_s else MAX_STEP_PER_TAU
    phi, noise_factor, state_factor, c = (_first_order if kind == "first" else _second_order)(step_per_tau)
    order = phi.shape[0]
    normals = rng.standard_normal((n, order))
    noise = normals[1:] @ noise_factor.T
    x = state_factor @ normals[0]
    if order == 1:
        p, xs, w = float(phi[0, 0]), float(x[0]), noise[:, 0].tolist()
        values = [xs]
        for wk in w:
            xs = p * xs + wk
            values.append(xs)
        return np.asarray(values) * c[0]
    p11, p12, p21, p22 = (float(v) for v in phi.reshape(-1))
    x1, x2 = float(x[0]), float(x[1])
    out1, out2 = [x1], [x2]
    for w1, w2 in noise.tolist():
        x1, x2 = p11 * x1 + p12 * x2 + w1, p21 * x1 + p22 * x2 + w2
        out1.append(x1)
        out2.append(x2)
    return c[0] * np.asarray(out1) + c[1] * np.asarray(out2)


@dataclass(frozen=True, eq=False)
class GustSeries:
    """A wind series sampled every ``step_s`` (s) from t = 0: ``velocity_mps`` has shape (3, N), ENU (m/s)."""

    step_s: float
    velocity_mps: np.ndarray


def gust_sample_count(duration_s: float, step_s: float) -> int:
    """Samples of a gust series over ``duration_s`` (s) every ``step_s`` (s): one past the end, for the last stage."""
    return max(2, math.ceil(duration_s / step_s - 1e-9) + 2)


def dryden_gusts(
    parameters: DrydenParameters, heading_rad: float, duration_s: float, step_s: float, seed: int
) -> GustSeries:
    """Dryden turbulence over ``duration_s`` (s), sampled every ``step_s`` (s), with the axes of ``heading_rad``.

    Transfer functions (MIL-HDBK-1797 appendix A, for MIL-F-8785C's spectra), tau = L / V:

        H_u(s) = sigma_u sqrt(2 L_u / (pi V)) / (1 + tau_u s)
        H_v(s) = sigma_v sqrt(L_v / (pi V)) (1 + sqrt(3) tau_v s) / (1 + tau_v s)^2     (w alike)

    Each component is scaled to have exactly the intensity sigma (the gains above give sigma^2 for the
    spectra's normalisation; scaling by the stationary covariance gives it independent of that convention).
    u lies along the horizontal heading i = (sin psi, cos psi, 0), v along r = (cos psi, -sin psi, 0) to its
    right, w up. The generator is numpy's PCG64 seeded with ``seed``; components use it in the order u, v, w.
    """
    n = gust_sample_count(duration_s, step_s)  # covers the last stage of the last step
    rng = np.random.Generator(np.random.PCG64(seed))
    v = parameters.airspeed_mps
    u_g = parameters.sigma_u_mps * shaping_filter_series("first", parameters.scale_u_m / v, step_s, n, rng)
    v_g = parameters.sigma_v_mps * shaping_filter_series("second", parameters.scale_v_m / v, step_s, n, rng)
    w_g = parameters.sigma_w_mps * shaping_filter_series("second", parameters.scale_w_m / v, step_s, n, rng)
    s, c = math.sin(heading_rad), math.cos(heading_rad)
    return GustSeries(step_s, np.array([u_g * s + v_g * c, u_g * c - v_g * s, w_g]))


@dataclass(frozen=True)
class DrydenTurbulence:
    """The Dryden turbulence of one flight, not yet generated: what :func:`dryden_gusts` is called with.

    ``duration_s`` and ``step_s`` (s) give the series' length (:attr:`samples`, known without generating it);
    ``heading_rad`` the direction of u; ``seed`` the generator's seed. :meth:`series` generates it.
    """

    parameters: DrydenParameters
    heading_rad: float
    duration_s: float
    step_s: float
    seed: int

    @property
    def samples(self) -> int:
        """Samples of the series (each three components, u, v and w in ENU)."""
        return gust_sample_count(self.duration_s, self.step_s)

    def series(self) -> GustSeries:
        """The gust series: :func:`dryden_gusts` of these settings (the same seed, the same series)."""
        return dryden_gusts(self.parameters, self.heading_rad, self.duration_s, self.step_s, self.seed)


@dataclass(frozen=True)
class Wind:
    """The air's velocity over the ground (m/s, ENU): mean + linear shear with height + a gust series.

    ``shear_east_per_s`` and ``shear_north_per_s`` are the change of the east and north components per metre
    of height above the ground (1/s), about ``reference_height_m``; the vertical component is not sheared.
    ``turbulence`` describes a Dryden series still to be generated; :meth:`with_gusts` generates it into
    ``gusts`` (a wind whose turbulence is not generated refuses to be evaluated, rather than fly calm).
    """

    east_mps: float = 0.0
    north_mps: float = 0.0
    up_mps: float = 0.0
    shear_east_per_s: float = 0.0
    shear_north_per_s: float = 0.0
    reference_height_m: float = 0.0
    gusts: GustSeries | None = field(default=None, compare=False)
    turbulence: DrydenTurbulence | None = None

    @property
    def is_calm(self) -> bool:
        """Whether the air is still everywhere and always (models then bind their windless equations)."""
        mean = (self.east_mps, self.north_mps, self.up_mps, self.shear_east_per_s, self.shear_north_per_s)
        return self.gusts is None and self.turbulence is None and not any(mean)

    def with_gusts(self) -> Wind:
        """The wind with its turbulence series generated (itself when it has none, or has it already)."""
        if self.turbulence is None or self.gusts is not None:
            return self
        return replace(self, gusts=self.turbulence.series())

    def _check_generated(self) -> None:
        if self.turbulence is not None and self.gusts is None:
            raise GustsNotGeneratedError("the turbulence series is not generated: fly in Wind.with_gusts()")

    def constants(self) -> tuple[WindConstants, np.ndarray]:
        """The wind as the kernel :func:`wind_mps` takes it: its constants and the gust samples, shape (3, N)."""
        self._check_generated()
        shear = (float(self.shear_east_per_s), float(self.shear_north_per_s), float(self.reference_height_m))
        if self.gusts is not None:
            samples = np.ascontiguousarray(self.gusts.velocity_mps, dtype=float)
            constants = (WIND_GUSTS, 1.0 / self.gusts.step_s, samples.shape[1] - 2)
        else:
            samples = NO_GUSTS
            kind = WIND_SHEAR if shear[:2] != (0.0, 0.0) else WIND_STEADY if not self.is_calm else WIND_CALM
            constants = (kind, 0.0, 0)
        mean = (float(self.east_mps), float(self.north_mps), float(self.up_mps))
        return WindConstants(constants[0], *mean, *shear, *constants[1:]), samples

    def velocity_mps(self, time_s: np.ndarray, height_m: np.ndarray) -> np.ndarray:
        """The wind (m/s) at times ``time_s`` (s) and heights ``height_m`` (m above the ground): shape (3, N).

        :func:`wind_mps` at every sample, in a compiled loop.
        """
        t, z = (np.ascontiguousarray(a, dtype=float).reshape(-1) for a in np.broadcast_arrays(time_s, height_m))
        out = np.empty((3, t.size))  # allocated here: see :func:`~flightsim_cli.core.jit.compiled`
        compiled(_wind_columns)(*self.constants(), t, z, out)
        return out

    def function(self) -> WindFn:
        """The wind as a function of plain floats ``(t, x, y, z) -> (east, north, up)`` (m/s): :func:`wind_mps`."""
        constants, gusts = self.constants()
        return lambda t, _x, _y, z: wind_mps(constants, gusts, t, z)


WIND_CALM, WIND_STEADY, WIND_SHEAR, WIND_GUSTS = 0, 1, 2, 3  # WindConstants.kind
NO_GUSTS = np.zeros((3, 2))  # the gust samples of a wind without turbulence (never read)


class WindConstants(NamedTuple):
    """A :class:`Wind` as numbers, for :func:`wind_mps`: its kind, mean (m/s), shear (1/s about m), gust grid."""

    kind: int  # WIND_CALM (no term evaluated), WIND_STEADY, WIND_SHEAR or WIND_GUSTS (shear and gusts)
    east_mps: float
    north_mps: float
    up_mps: float
    shear_east_per_s: float
    shear_north_per_s: float
    reference_height_m: float
    gust_rate_hz: float  # 1 / the gust series' step (1/s)
    last_gust_cell: int  # the last cell [i, i + 1] of the gust samples


@kernel
def wind_mps(wind: WindConstants, gusts: np.ndarray, t_s: float, height_m: float) -> tuple[float, float, float]:
    """The wind w(t, z) = w_mean + s (z - z_ref) + w_gust(t) (m/s, ENU) at ``t_s`` (s) and ``height_m`` (m).

    The gust series (``gusts``, shape (3, N), every 1 / ``gust_rate_hz`` s from t = 0) is interpolated linearly
    and held after its last sample. A kernel (:mod:`flightsim_cli.core.jit`): the loops inline it.
    """
    if wind.kind == WIND_CALM:
        return 0.0, 0.0, 0.0
    if wind.kind == WIND_STEADY:
        return wind.east_mps, wind.north_mps, wind.up_mps
    dz = height_m - wind.reference_height_m
    if wind.kind == WIND_SHEAR:
        return wind.east_mps + wind.shear_east_per_s * dz, wind.north_mps + wind.shear_north_per_s * dz, wind.up_mps
    k = t_s * wind.gust_rate_hz
    i = min(max(int(k), 0), wind.last_gust_cell)
    f = min(k - i, 1.0)
    return (
        wind.east_mps + wind.shear_east_per_s * dz + gusts[0, i] + f * (gusts[0, i + 1] - gusts[0, i]),
        wind.north_mps + wind.shear_north_per_s * dz + gusts[1, i] + f * (gusts[1, i + 1] - gusts[1, i]),
        wind.up_mps + gusts[2, i] + f * (gusts[2, i + 1] - gusts[2, i]),
    )


def _wind_columns(
    wind: WindConstants, gusts: np.ndarray, time_s: np.ndarray, height_m: np.ndarray, out: np.ndarray
) -> None:
    """:func:`wind_mps` at each sample into ``out``, shape (3, N). A compiled loop."""
    for i in range(time_s.size):
        out[0, i], out[1, i], out[2, i] = wind_mps(wind, gusts, time_s[i], height_m[i])


CALM = Wind()
