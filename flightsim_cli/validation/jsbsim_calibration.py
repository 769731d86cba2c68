"""``flightsim calibrate``'s JSBSim side: an aircraft's envelope of straight trims and its steady-state thrust.

:func:`calibrate_aircraft` trims the aircraft over its :class:`Envelope` (altitudes x weights x calibrated
airspeeds, :mod:`flightsim_cli.validation.envelope`), trims it once more at the reference condition (the
paper model's fixed C_L and C_D, and the preset's mass), samples the thrust table
(:mod:`flightsim_cli.validation.thrust`) and checks the table against the trims.

**Thrust from JSBSim's propulsion** (:class:`JsbsimThrust`), at each (throttle, true airspeed, altitude):
``ic/h-sl-ft`` and ``ic/vt-kts``; ``reset_to_initial_conditions(0)`` (every model re-initialised, then
``run_ic``); the ``--set`` properties; all engines running (``propulsion/set-running = -1``), every engine's
``fcs/throttle-cmd-norm[i]`` and ``fcs/mixture-cmd-norm[i] = 1`` (full rich, as the trims fly: after
``run_ic`` the mixture is 1); one ``fdm.run()`` with the integration suspended, so that the flight control
system passes the commands to the engines without the aircraft moving (measured: otherwise the speed drifts
by up to 0.06 kt in the step at sea level); then ``get_propulsion().get_steady_state()`` (JSBSim's own engine
iteration, the one its trim uses) and the sum of ``propulsion/engine[i]/thrust-lbs``. The density is
``atmosphere/rho-slugs_ft3`` at the altitude.

Why the reset and not just ``run_ic``: the c172p's steady state above 130 KTAS at 0.85 throttle and more
depends on the engine state the previous point left (``run_ic`` does not reset it), and there the fixed-pitch
propeller has a second, over-speeding solution with about half the thrust (measured at 140 KTAS, 1000 ft,
full throttle: 2042 N from a fresh JSBSim, 1096 N after a point at 150 KTAS). After the reset every point is
what a fresh JSBSim instance gives, whatever came before (144 points in shuffled order, c172p and 737: to
2e-8 N, ``make measurements``), which is also the state each trim starts from. The c172p's 3075 points take about 1.1 s
(0.35 ms each; the 737's turbofans 0.14 ms).

The table's grid (:func:`table_grid`): throttle 0 to 1 every 0.025; true airspeed from 0 to one step beyond
the fastest trim; altitudes from sea level to one spacing above the highest calibration altitude, three
times finer than the calibration's (:func:`table_altitudes_m`), so that the table's densities cover every trim
and a margin above, and follow the engine where its thrust is not linear in density.
"""

from __future__ import annotations

import contextlib
import math
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from itertools import pairwise
from pathlib import Path
from types import MappingProxyType
from typing import Literal

from flightsim_cli.aviation_conventions import true_airspeed_mps
from flightsim_cli.core.conversions import FT_TO_M, KT_TO_MPS, LB_TO_KG, LBF_TO_N, SLUG_PER_FT3_TO_KG_PER_M3
from flightsim_cli.limits import CalibrationEstimate
from flightsim_cli.validation.calibration import (
    CalibrationError,
    TrimFn,
    TrimSample,
    TrimSetupError,
    stall_search_trims,
    trim_sample,
)
from flightsim_cli.validation.cases import Start
from flightsim_cli.validation.envelope import (
    EnvelopeCalibration,
    FlightCondition,
    calibrate_envelope,
    fastest_true_airspeed_mps,
)
from flightsim_cli.validation.jsbsim_flight import (
    JsbsimError,
    SetupError,
    apply_settings,
    engine_count,
    jsbsim_version,
    new_fdm,
    quiet_jsbsim,
    thrust_lbf,
    trim_at,
)
from flightsim_cli.validation.thrust import (
    SampledThrust,
    ThrustGrid,
    TrimThrustCheck,
    check_trims,
    sample_thrust,
    speed_axis,
    speed_axis_length,
    throttle_axis,
)

Loading = Literal["payload", "fuel"]
SPEED_STEP_QUANTUM_MPS = 5.0 * KT_TO_MPS  # the default table speed step is a multiple of 5 kt
SPEED_STEPS_TO_FASTEST = 15  # ... about this many steps up to the fastest trim (c172p: 10 kt)


@dataclass(frozen=True)
class Reference:
    """The trim whose C_L and C_D become the paper model's fixed coefficients, and whose mass the preset's."""

    altitude_m: float
    weight_kg: float
    airspeed_mps: float
    airspeed_kind: Literal["calibrated", "true"]

    @property
    def condition(self) -> FlightCondition:
        """The reference's altitude and weight."""
        return FlightCondition(self.altitude_m, self.weight_kg)


@dataclass(frozen=True)
class Envelope:
    """What an aircraft is calibrated over (SI): every altitude x weight, trimmed at every calibrated airspeed.

    ``settings`` are JSBSim properties set before every trim and the thrust table (``--set``).
    ``table_altitudes_m`` and ``table_speed_step_mps`` override the thrust table's grid (None: :func:`table_grid`).
    """

    altitudes_m: tuple[float, ...]
    weights_kg: tuple[float, ...]
    loading: Loading
    speeds_mps: tuple[float, ...]
    reference: Reference
    settings: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))
    table_altitudes_m: tuple[float, ...] | None = None
    table_speed_step_mps: float | None = None

    @property
    def conditions(self) -> tuple[FlightCondition, ...]:
        """Every (altitude, weight), altitude by altitude."""
        return tuple(FlightCondition(h, w) for h in self.altitudes_m for w in self.weights_kg)


def _knots(*speeds_kt: float) -> tuple[float, ...]:
    return tuple(v * KT_TO_MPS for v in speeds_kt)


# The 737 model has no payload stations: its weight is fuel, 83000 lb empty plus up to 35400 lb in three tanks
# (737.xml). Scaling the tanks as loaded (10000, 10000, 4000 lb) fills the wing tanks at 109233 lb; from full
# tanks every weight up to 118400 lb is reached.
FULL_TANKS_737 = MappingProxyType(
    {
        "propulsion/tank[0]/contents-lbs": 10200.0,
        "propulsion/tank[1]/contents-lbs": 10200.0,
        "propulsion/tank[2]/contents-lbs": 15000.0,
    }
)

# The validation aircraft (shared/docs/jsbsim-notes.md): where each trims at full rich mixture. The c172p's
# engine loses power above 8000 ft at full rich (33 hp at 9000 ft, none at 10000 ft: measured), and its trimmed
# lift curve bends over below 60 KCAS (with 50-55 KCAS in the fit the largest C_L residual is 0.12, not 0.04).
# The paper model's reference: the c172p's earlier preset (95 KTAS, 3000 ft, 1880 lb), the 737 turn case.
ENVELOPES: dict[str, Envelope] = {
    "c172p": Envelope(
        altitudes_m=tuple(h * FT_TO_M for h in (1000.0, 4000.0, 7000.0)),
        weights_kg=tuple(w * LB_TO_KG for w in (1880.0, 2140.0, 2400.0)),
        loading="payload",
        speeds_mps=_knots(*range(60, 131, 5)),
        reference=Reference(3000.0 * FT_TO_M, 1880.0 * LB_TO_KG, 95.0 * KT_TO_MPS, "true"),
    ),
    "737": Envelope(
        altitudes_m=tuple(h * FT_TO_M for h in (10000.0, 20000.0, 30000.0)),
        weights_kg=tuple(w * LB_TO_KG for w in (90000.0, 104000.0, 118000.0)),
        loading="fuel",
        speeds_mps=_knots(*range(180, 341, 10)),
        reference=Reference(30000.0 * FT_TO_M, 107000.0 * LB_TO_KG, 250.0 * KT_TO_MPS, "calibrated"),
        settings=FULL_TANKS_737,
    ),
}
PRESET_NAMES = {"c172p": "Cessna 172P", "737": "Boeing 737"}


def _start(altitude_m: float, weight_kg: float, loading: Loading, airspeed_mps: float, kind: str) -> Start:
    return Start(
        altitude_m=altitude_m,
        airspeed_mps=airspeed_mps,
        airspeed_kind=kind,  # type: ignore[arg-type]
        weight_kg=weight_kg,
        loading=loading,
        payload_stations=None,
        heading_rad=0.0,
        latitude_deg=0.0,
        longitude_deg=0.0,
    )


def condition_trim_function(
    aircraft: str, condition: FlightCondition, loading: Loading, settings: Mapping[str, float]
) -> TrimFn:
    """Straight-and-level JSBSim trims at ``condition``, at a calibrated airspeed (m/s): a fresh JSBSim each."""
    start = _start(condition.altitude_m, condition.weight_kg, loading, 0.0, "calibrated")

    def trim(airspeed_mps: float) -> TrimSample:
        try:
            point = trim_at(aircraft, replace(start, airspeed_mps=airspeed_mps), 0.0, settings)
        except SetupError as error:
            raise TrimSetupError(f"{aircraft} at {describe_condition(condition)}: {error}") from error
        return trim_sample(airspeed_mps, point)

    return trim


def describe_condition(condition: FlightCondition) -> str:
    """``3000 ft, 1880 lb``."""
    return f"{condition.altitude_m / FT_TO_M:g} ft, {condition.weight_kg / LB_TO_KG:g} lb"


def reference_trim(aircraft: str, envelope: Envelope) -> TrimSample:
    """JSBSim's straight trim at the reference; :class:`CalibrationError` if it does not trim."""
    ref = envelope.reference
    start = _start(ref.altitude_m, ref.weight_kg, envelope.loading, ref.airspeed_mps, ref.airspeed_kind)
    where = f"the reference {describe_speed(ref.airspeed_mps, ref.airspeed_kind)}, {describe_condition(ref.condition)}"
    try:
        return trim_sample(ref.airspeed_mps, trim_at(aircraft, start, 0.0, envelope.settings))
    except SetupError as error:
        raise TrimSetupError(f"{aircraft} at {where}: {error}") from error
    except JsbsimError as error:
        raise CalibrationError(f"{aircraft}: no trim at {where}: {error}") from error


def describe_speed(airspeed_mps: float, kind: str) -> str:
    """``95 KTAS`` or ``250 KCAS``."""
    return f"{airspeed_mps / KT_TO_MPS:g} {'KCAS' if kind == 'calibrated' else 'KTAS'}"


class JsbsimThrust:
    """One JSBSim instance of an aircraft that gives its steady-state thrust (module docstring); use in ``with``."""

    def __init__(self, aircraft: str, settings: Mapping[str, float]) -> None:
        self.aircraft = aircraft
        self.settings = settings
        self._stack = contextlib.ExitStack()

    def __enter__(self) -> JsbsimThrust:
        folder = self._stack.enter_context(tempfile.TemporaryDirectory(prefix="flightsim-jsbsim-"))
        self._stack.enter_context(quiet_jsbsim())
        self.fdm = new_fdm(self.aircraft, Path(folder))
        self.engines = engine_count(self.fdm)
        return self

    def __exit__(self, *exc: object) -> None:
        del self.fdm  # JSBSim's destructors may print too: inside the quiet block
        self._stack.close()

    def _initial(self, airspeed_mps: float, altitude_m: float) -> None:
        """Every model re-initialised at this speed and altitude (``run_ic`` included), then the settings."""
        self.fdm["ic/h-sl-ft"] = altitude_m / FT_TO_M
        self.fdm["ic/vt-kts"] = airspeed_mps / KT_TO_MPS
        self.fdm.reset_to_initial_conditions(0)
        apply_settings(self.fdm, self.settings)  # after the reset, which zeroes the FCS commands

    def density_kgpm3(self, altitude_m: float) -> float:
        """JSBSim's air density (kg/m^3) at ``altitude_m`` above mean sea level."""
        self._initial(0.0, altitude_m)
        return self.fdm["atmosphere/rho-slugs_ft3"] * SLUG_PER_FT3_TO_KG_PER_M3

    def thrust_n(self, throttle: float, airspeed_mps: float, altitude_m: float) -> float:
        """Total steady-state thrust (N) of all engines at ``throttle`` (0..1), full rich, true airspeed, altitude."""
        fdm = self.fdm
        self._initial(airspeed_mps, altitude_m)
        fdm["propulsion/set-running"] = -1
        for i in range(self.engines):
            fdm[f"fcs/throttle-cmd-norm[{i}]"] = throttle
            fdm[f"fcs/mixture-cmd-norm[{i}]"] = 1.0
        fdm.suspend_integration()
        fdm.run()
        fdm.resume_integration()
        fdm.get_propulsion().get_steady_state()
        thrust = thrust_lbf(fdm, self.engines) * LBF_TO_N
        if not math.isfinite(thrust):
            raise JsbsimError(
                f"JSBSim's steady-state thrust is not finite at throttle {throttle:g}, "
                f"{airspeed_mps / KT_TO_MPS:g} KTAS, {altitude_m / FT_TO_M:g} ft"
            )
        return thrust


TABLE_ALTITUDE_DIVISIONS = 3  # table altitudes this many times finer than the calibration's


def table_altitudes_m(altitudes_m: tuple[float, ...]) -> tuple[float, ...]:
    """From sea level to one spacing above the highest calibration altitude, a third of that spacing apart (m).

    Finer than the calibration altitudes because the thrust is not linear in density everywhere: the c172p's
    engine at full rich mixture loses 70% of its thrust from 7000 to 9000 ft and stops above about 9300 ft
    (measured with JSBSim 1.3.3), which a table every 3000 ft would smear over the 8000-ft climbs.
    """
    levels = sorted({0.0, *altitudes_m})
    spacing = max((b - a for a, b in pairwise(levels)), default=1000.0 * FT_TO_M)
    top = levels[-1] + spacing
    steps = math.ceil(TABLE_ALTITUDE_DIVISIONS * top / spacing - 1e-9)
    return tuple(top * i / steps for i in range(steps + 1))


def default_speed_step_mps(fastest_mps: float) -> float:
    """About :data:`SPEED_STEPS_TO_FASTEST` steps to the fastest trim, rounded up to a multiple of 5 kt."""
    return math.ceil(fastest_mps / SPEED_STEPS_TO_FASTEST / SPEED_STEP_QUANTUM_MPS) * SPEED_STEP_QUANTUM_MPS


def table_grid(envelope: Envelope, fit: EnvelopeCalibration) -> ThrustGrid:
    """The thrust table's grid: the envelope's own, or the defaults of the module docstring."""
    fastest = max(fastest_true_airspeed_mps(fit), fit.reference.true_airspeed_mps)
    altitudes = envelope.table_altitudes_m or table_altitudes_m(envelope.altitudes_m)
    return ThrustGrid(throttle_axis(), _speed_axis(envelope, fastest), tuple(sorted(altitudes)))


TRUE_AIRSPEED_MARGIN = 1e-3  # JSBSim's true airspeed of a calibrated one against our atmosphere's: within 1e-4
#   (130 KCAS at 1000 ft: 131.90 KTAS, ours 131.8993)


def estimate_calibration(envelope: Envelope) -> CalibrationEstimate:
    """What :func:`calibrate_aircraft` will cost over ``envelope``, before any trim (at most; limits.py).

    Each condition's stall search is counted from the sweep's fastest speed, where its slowest trim would be if
    no slower one trimmed. The table's airspeeds reach the fastest trim's true airspeed, which is our 1976
    atmosphere's for the fastest calibrated airspeed at the highest altitude (or the reference's if faster),
    :data:`TRUE_AIRSPEED_MARGIN` either side.
    """
    speeds = sorted(set(envelope.speeds_mps))
    fastest = _fastest_true_airspeed_mps(envelope)
    airspeeds = max(_speed_axis_length(envelope, fastest * (1.0 + side * TRUE_AIRSPEED_MARGIN)) for side in (-1, 1))
    altitudes = envelope.table_altitudes_m or table_altitudes_m(envelope.altitudes_m)
    return CalibrationEstimate(
        conditions=len(envelope.conditions),
        speeds=len(speeds),
        search_trims=stall_search_trims(speeds[-1]),
        throttles=len(throttle_axis()),
        airspeeds=airspeeds,
        altitudes=len(altitudes),
    )


def _fastest_true_airspeed_mps(envelope: Envelope) -> float:
    """The true airspeed (m/s) of the fastest trim asked, by our atmosphere (NaN above it, where none trims)."""
    reference, fastest = envelope.reference, max(envelope.speeds_mps)
    speeds = [true_airspeed_mps("calibrated_airspeed", fastest, altitude) for altitude in envelope.altitudes_m]
    kind = "true_airspeed" if reference.airspeed_kind == "true" else "calibrated_airspeed"
    speeds.append(true_airspeed_mps(kind, reference.airspeed_mps, reference.altitude_m))
    return max((speed for speed in speeds if math.isfinite(speed)), default=math.nan)


def _speed_axis(envelope: Envelope, fastest_mps: float) -> tuple[float, ...]:
    """The table's airspeeds (m/s) if the fastest trim is at ``fastest_mps`` (none if that is not finite)."""
    if not math.isfinite(fastest_mps):
        return ()
    return speed_axis(fastest_mps, _speed_step_mps(envelope, fastest_mps))


def _speed_axis_length(envelope: Envelope, fastest_mps: float) -> int:
    """How many airspeeds :func:`_speed_axis` gives, counted without building them (``--speed 1e12 kt``)."""
    if not math.isfinite(fastest_mps):
        return 0
    return speed_axis_length(fastest_mps, _speed_step_mps(envelope, fastest_mps))


def _speed_step_mps(envelope: Envelope, fastest_mps: float) -> float:
    """The table's airspeed step (m/s): the envelope's own, else the default for a fastest trim at ``fastest_mps``."""
    return envelope.table_speed_step_mps or default_speed_step_mps(fastest_mps)


@dataclass(frozen=True)
class AircraftCalibration:
    """Everything ``flightsim calibrate`` found for one JSBSim aircraft."""

    aircraft: str
    envelope: Envelope
    fit: EnvelopeCalibration
    thrust: SampledThrust
    checks: tuple[TrimThrustCheck, ...]
    trims: int  # JSBSim trims made: the sweeps, the stall bisections and the reference
    engines: int
    jsbsim_name: str  # the aircraft file's own name (c172p.xml: "c172")
    jsbsim_version: str


def _counted(trim: TrimFn, counter: list[int]) -> TrimFn:
    def counted(airspeed_mps: float) -> TrimSample:
        counter[0] += 1
        return trim(airspeed_mps)

    return counted


def calibrate_aircraft(aircraft: str, envelope: Envelope) -> AircraftCalibration:
    """Trim over the envelope, fit, sample the thrust table and check it against the trims (module docstring).

    Raises :class:`CalibrationError` (no trim at the reference, fewer than three trims) and
    :class:`~flightsim_cli.validation.jsbsim_flight.JsbsimError` (JSBSim could not be set up).
    """
    counter = [1]
    reference = reference_trim(aircraft, envelope)

    def trim_for(condition: FlightCondition) -> TrimFn:
        return _counted(condition_trim_function(aircraft, condition, envelope.loading, envelope.settings), counter)

    fit = calibrate_envelope(
        aircraft,
        trim_for,
        envelope.conditions,
        envelope.speeds_mps,
        reference,
        envelope.reference.condition,
    )
    grid = table_grid(envelope, fit)
    with JsbsimThrust(aircraft, envelope.settings) as source:
        thrust = sample_thrust(source.thrust_n, source.density_kgpm3, grid)
        engines, name = source.engines, str(source.fdm.get_aircraft().get_aircraft_name())
    checks = tuple(check_trims(thrust.table, fit.sweeps))
    return AircraftCalibration(aircraft, envelope, fit, thrust, checks, counter[0], engines, name, jsbsim_version())
