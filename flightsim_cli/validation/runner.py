"""Running validation cases: JSBSim's flight, our models' flights of the same case, figures, checks.

For each case JSBSim flies it (:func:`flightsim_cli.validation.jsbsim_flight.fly`); if it trimmed and
settled, every model the case lists flies it too, in one of two modes:

* **prediction** (the default): each model trims itself at the case's start and flies the manoeuvre with its
  own holds, from the aircraft's committed preset (:mod:`flightsim_cli.validation.prediction`). Nothing of
  JSBSim's flight after t = 0 enters it (nor before: not even JSBSim's trim).
* **replay**, a kinematic check: each model flies from JSBSim's state at t = 0 with JSBSim's thrust and
  attitude histories, with parameters derived from JSBSim's trim and a point-mass polar fitted at the case
  (:mod:`flightsim_cli.validation.models`). Its figures echo JSBSim's inputs; they say what the equations
  do with a given attitude, not what the model predicts.

Then the same figures are measured on every flight (:mod:`flightsim_cli.validation.figures`) and checked:

* regression: every figure of every flight against the committed reference of its mode, within the case's
  band;
* fidelity: every limit a case sets for a model in that mode (``fidelity`` for predictions,
  ``replay_fidelity`` for replays), on ``|model - JSBSim|``.

A case *passes* when every check holds, *fails* when one does not (or there is no reference to check
against), and is an *error* when it could not be compared: JSBSim's set-up or trim failed, its flight was
lost, its autopilot did not settle in the window, a model could not be calibrated or predicted (no preset,
no trim), or a model's simulation diverged. Errors are never turned into comparisons.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Literal

import numpy as np

from flightsim_cli.atomic_files import outputs_in_turn
from flightsim_cli.core.atmosphere import StandardAtmosphere, calibrated_airspeed_mps
from flightsim_cli.core.holds import HoldError
from flightsim_cli.core.simulation import SimulationDivergedError
from flightsim_cli.core.trajectory import Trajectory
from flightsim_cli.limits import DEFAULT_LIMITS, Limits, digits_beside, side_of, significant_figures
from flightsim_cli.validation.calibration import CalibrationError
from flightsim_cli.validation.cases import JSBSIM_FLIGHT, Case, CaseFile, Tolerance, load_case_file
from flightsim_cli.validation.figures import FIGURES, FlightExtras, difference_figures, figures_for, flight_figures
from flightsim_cli.validation.jsbsim_flight import (
    JsbsimError,
    JsbsimFlight,
    aircraft_names,
    fly,
    jsbsim_version,
    missing_properties,
    trim_at,
)
from flightsim_cli.validation.models import MODELS, DerivedParameters, ModelContext, derive_parameters, fly_model
from flightsim_cli.validation.prediction import (
    PredictionError,
    case_aircraft,
    euler_pitch_rad,
    fly_prediction,
    preset_path,
)
from flightsim_cli.validation.reference import CaseReference, Reference, read_references, reference_document, write_json

Mode = Literal["prediction", "replay"]
MODES: tuple[Mode, ...] = ("prediction", "replay")
MODE_TEXT: dict[Mode, str] = {
    "prediction": "prediction: our models trim themselves at the case's start and fly their own holds from the "
    "aircraft's committed preset; nothing of JSBSim's flight enters them",
    "replay": "replay, a kinematic check: our models are fed JSBSim's state at t = 0 and its thrust and attitude "
    "at every step, with parameters from JSBSim's trim; their figures echo JSBSim's inputs and predict nothing",
}
Status = Literal["pass", "fail", "error"]
CheckKind = Literal["regression", "fidelity"]
SHIPPED_CASES = Path(__file__).resolve().parents[2] / "validation" / "cases"  # the repository's validation/ folder


def shipped_case_paths() -> list[Path]:
    """The case files shipped in ``validation/cases/``, sorted by name."""
    return sorted(SHIPPED_CASES.glob("*.yaml"))


def load_validation_file(path: Path, limits: Limits = DEFAULT_LIMITS) -> CaseFile:
    """A case file, checked against the registered models, JSBSim's aircraft and ``limits`` (InputFileError if bad)."""
    return load_case_file(
        path, models=list(MODELS), aircraft=aircraft_names(), limits=limits, missing_properties=missing_properties
    )


def reference_path(case: Case, mode: Mode) -> Path:
    """Where the committed reference of ``case`` in ``mode`` is (one file per case file and mode)."""
    if mode == "replay" and case.replay_reference_path is not None:
        return case.replay_reference_path
    return case.reference_path


@dataclass(frozen=True)
class FlightResult:
    """One flight of a case (``jsbsim`` or a model): its trajectory, figures (SI) and how it ended.

    ``note`` is empty for a flight that lasted the whole duration, else one line saying how it ended.
    ``parameters`` and ``description`` are what a model was built with (a calibration, a preset and its trim);
    empty for JSBSim. ``mode`` is the run's: how our models were flown beside JSBSim.
    """

    name: str
    trajectory: Trajectory
    figures: dict[str, float]
    note: str = ""
    parameters: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))
    description: str = ""
    mode: Mode = "prediction"


@dataclass(frozen=True)
class Check:
    """One figure of one flight checked against its target (the reference, or JSBSim's value), SI."""

    kind: CheckKind
    flight: str
    figure: str
    value: float
    target: float
    tolerance: Tolerance
    passed: bool
    note: str = ""

    @property
    def difference(self) -> float:
        """The value less the target (SI)."""
        return self.value - self.target

    def describe(self) -> str:
        """One line: what was checked, the values in display units, the band and the outcome.

        The difference (6 significant figures, its percentage 3) and the band (4) are given more figures where
        the difference would read equal to the band, or on its other side, or where either written figure would
        read on the other side of the other's true value: a figure just past its band never reads ``+5%,
        allowed 5% -> OUTSIDE``, nor ``171.83 ft/min, allowed 171.8 ft/min`` for a band of 171.8303 ft/min. A
        band of two parts is written with its parts as given and its total in the figure's unit, the figure
        compared with: ``allowed 171.7488 ft/min + 0.01% (171.8303 ft/min)``.
        """
        spec = FIGURES[self.figure]
        target = "reference" if self.kind == "regression" else "JSBSim"
        if self.note:
            return f"{self.kind} {self.flight} {self.figure}: {self.note}"
        unit = spec.display_unit
        tolerance = self.tolerance
        difference = spec.to_display(self.difference)
        side = side_of(abs(self.difference), tolerance.band(self.target))  # the verdict's, in SI
        percentage = math.nan
        if spec.relative and not spec.comparison and math.isfinite(self.difference) and self.target != 0.0:
            percentage = 100.0 * self.difference / abs(self.target)
        difference_digits, relative_digits = 6, 3
        band_percentage = 100.0 * tolerance.relative
        if tolerance.relative and not tolerance.absolute and side_of(abs(percentage), band_percentage) == side:
            # the band is its relative part alone, and the percentage is what is compared with it
            relative_digits, band_digits = digits_beside(percentage, band_percentage, relative_digits, 4, side)
            allowed = f"{significant_figures(band_percentage, band_digits)}%"
        else:
            band = spec.to_display(tolerance.band(self.target))
            difference_digits, band_digits = digits_beside(difference, band, difference_digits, 4, side)
            allowed = f"{_shown(band, band_digits)} {unit}"
            if tolerance.relative:  # the parts as given, then their total, which the difference is compared with
                allowed = f"{tolerance.describe(spec)} ({allowed})"
        relative = f" ({percentage:+.{relative_digits}g}%)" if math.isfinite(percentage) else ""
        return (
            f"{self.kind} {self.flight} {self.figure}: {_shown(spec.to_display(self.value))} {unit} against "
            f"{target} {_shown(spec.to_display(self.target))} {unit}, difference "
            f"{_shown(difference, difference_digits)} {unit}{relative}, allowed {allowed}"
            f" -> {'within' if self.passed else 'OUTSIDE'}"
        )


def _shown(value: float, digits: int = 6) -> str:
    """``value`` at ``digits`` significant figures, ``n/a`` where it is not finite (a figure not measured)."""
    return significant_figures(value, digits) if math.isfinite(value) else "n/a"


@dataclass(frozen=True)
class CaseResult:
    """The outcome of one case; ``problem`` is the one-line reason for an error or a failure ("" on a pass)."""

    case: Case
    status: Status
    problem: str
    wall_time_s: float
    parameters: DerivedParameters | None = None
    jsbsim: JsbsimFlight | None = None
    flights: tuple[FlightResult, ...] = ()
    checks: tuple[Check, ...] = ()
    mode: Mode = "prediction"
    notes: tuple[str, ...] = ()  # models that were not flown in this mode, and why

    def flight(self, name: str) -> FlightResult:
        """The flight called ``name``."""
        return next(flight for flight in self.flights if flight.name == name)

    @property
    def failed_checks(self) -> list[Check]:
        """The checks that did not hold."""
        return [check for check in self.checks if not check.passed]


@dataclass(frozen=True)
class SuiteResult:
    """All cases of one run, and its wall time (s)."""

    results: tuple[CaseResult, ...]
    wall_time_s: float
    jsbsim_version: str = field(default_factory=jsbsim_version)
    mode: Mode = "prediction"
    references_written: tuple[Path, ...] = ()

    def count(self, status: Status) -> int:
        """How many cases ended with ``status``."""
        return sum(1 for result in self.results if result.status == status)

    @property
    def passed(self) -> bool:
        """Whether every case passed."""
        return all(result.status == "pass" for result in self.results)


# --- one case ----------------------------------------------------------------------------------------------


def _model_note(termination: str, end_s: float, case: Case) -> str:
    if termination == "ground_contact":
        where = "before the window ended" if end_s < case.window.end_s else "after the window"
        return f"reached the ground at t = {end_s:.1f} s ({where}; steady figures need the whole window)"
    if termination != "duration":
        return f"ended at t = {end_s:.1f} s ({termination})"
    return ""


def held_airspeed_mps(case: Case, trajectory: Trajectory) -> np.ndarray:
    """The airspeed the case holds along one of our flights (m/s): true, or calibrated by the 1976 atmosphere.

    JSBSim's is recorded by JSBSim itself.
    """
    airspeed = trajectory["airspeed_mps"]
    if case.start.airspeed_kind == "true":
        return airspeed
    state = StandardAtmosphere().state(trajectory["altitude_m"])
    return np.asarray(calibrated_airspeed_mps(airspeed, state.pressure_pa, state.speed_of_sound_mps), dtype=float)


def fly_models(case: Case, flight: JsbsimFlight, parameters: DerivedParameters) -> list[FlightResult]:
    """Replay: every model of the case flown through JSBSim's flight, with its figures and differences."""
    context = ModelContext(
        case, parameters, lambda start, bank: trim_at(case.aircraft, start, bank, case.jsbsim_properties)
    )
    results = []
    for name in case.models:
        built, simulation = fly_model(MODELS[name], context, flight.trajectory, flight.dt_s)
        trajectory = simulation.trajectory
        extras = FlightExtras(held_airspeed_mps=held_airspeed_mps(case, trajectory))
        figures = flight_figures(case.manoeuvre.kind, trajectory, case.window, parameters.gravity_mps2, extras)
        figures.update(difference_figures(flight.trajectory, trajectory))
        note = _model_note(simulation.termination, float(trajectory.time_s[-1]), case)
        results.append(FlightResult(name, trajectory, figures, note, built.parameters, built.description, "replay"))
    return results


def predict_models(case: Case, flight: JsbsimFlight) -> tuple[list[FlightResult], dict[str, str]]:
    """Prediction: every model of the case flown on its own (module docstring), and those that could not be.

    Returns the flights and, per model not flown, why (no prediction of it exists, or it has no trim at the
    case's start). Raises :class:`PredictionError` when the aircraft has no usable preset.
    """
    aircraft = case_aircraft(case)
    results, unflown = [], {}
    for name in case.models:
        spec = MODELS[name]
        if spec.predict is None:
            unflown[name] = "a replay pairing only (it is defined by what JSBSim's flight feeds it): not predicted"
            continue
        try:
            model = spec.predict(aircraft, case)
            prediction = fly_prediction(case, model, flight.dt_s)
        except PredictionError as error:
            unflown[name] = str(error)
            continue
        except SimulationDivergedError as error:
            unflown[name] = f"its flight was lost: {error}"
            continue
        trajectory, trimmed = prediction.result.trajectory, prediction.trim
        throttle = None
        if aircraft.engine is not None:
            engine = aircraft.engine
            throttle = np.array(
                [
                    engine.throttle_for(t, v, rho)
                    for t, v, rho in zip(
                        trajectory["thrust_n"], trajectory["airspeed_mps"], trajectory["density_kgpm3"], strict=True
                    )
                ]
            )
        extras = FlightExtras(
            trim_alpha_rad=trimmed.alpha_rad,
            trim_pitch_rad=euler_pitch_rad(trimmed, model),
            trim_thrust_n=trimmed.thrust_n,
            trim_throttle=trimmed.throttle,
            throttle=throttle,
            held_airspeed_mps=held_airspeed_mps(case, trajectory),
        )
        gravity = float(model.world.gravity.gravity_mps2(case.start.altitude_m))  # for the turn relations
        figures = flight_figures(case.manoeuvre.kind, trajectory, case.window, gravity, extras)
        figures.update(difference_figures(flight.trajectory, trajectory))
        note = _model_note(prediction.result.termination, float(trajectory.time_s[-1]), case)
        description = (
            f"predicted from {preset_path(case.aircraft).name} at {aircraft.mass_kg:.6g} kg, trimmed at "
            f"{prediction.condition.airspeed_mps:.5g} m/s TAS: pitch {math.degrees(trimmed.pitch_rad):.4g} deg, "
            f"alpha {math.degrees(trimmed.alpha_rad):.4g} deg, thrust {trimmed.thrust_n:.5g} N, "
            f"throttle {trimmed.throttle:.3g}; {type(model.world.atmosphere).__name__}"
        )
        parameters = {
            "trim_pitch_rad": trimmed.pitch_rad,
            "trim_alpha_rad": trimmed.alpha_rad,
            "trim_thrust_n": trimmed.thrust_n,
        }
        results.append(FlightResult(name, trajectory, figures, note, MappingProxyType(parameters), description))
    return results, unflown


def jsbsim_result(case: Case, flight: JsbsimFlight, parameters: DerivedParameters, mode: Mode) -> FlightResult:
    """JSBSim's flight with its figures (its trim, throttle and held airspeed are JSBSim's own)."""
    trim = flight.trim
    extras = FlightExtras(
        trim_alpha_rad=trim.alpha_rad,
        trim_pitch_rad=trim.pitch_rad,
        trim_thrust_n=trim.thrust_n,
        trim_throttle=trim.throttle,
        throttle=flight.throttle,
        held_airspeed_mps=flight.held_airspeed_mps,
    )
    figures = flight_figures(case.manoeuvre.kind, flight.trajectory, case.window, parameters.gravity_mps2, extras)
    return FlightResult(JSBSIM_FLIGHT, flight.trajectory, figures, mode=mode)


def _same(value: float, target: float) -> bool:
    return math.isnan(value) and math.isnan(target)


def regression_checks(case: Case, flights: Sequence[FlightResult], reference: Reference) -> list[Check]:
    """Every figure of every flight against the reference, within the case's regression bands."""
    checks = []
    for flight in flights:
        stored = reference.flights.get(flight.name)
        for spec in figures_for(case.manoeuvre.kind):
            if flight.name == JSBSIM_FLIGHT and spec.comparison:
                continue
            tolerance = case.regression.band_for(flight.name, spec.name)
            value = flight.figures[spec.name]
            if stored is None or spec.name not in stored:
                what = "flight" if stored is None else "figure"
                note = f"the reference has no value for this {what} (flightsim validate --update-reference)"
                checks.append(Check("regression", flight.name, spec.name, value, math.nan, tolerance, False, note))
                continue
            target = stored[spec.name]
            passed = _same(value, target) or abs(value - target) <= tolerance.band(target)
            checks.append(Check("regression", flight.name, spec.name, value, target, tolerance, passed))
    return checks


def fidelity_checks(
    limits_by_model: Mapping[str, Mapping[str, Tolerance]],
    flights: Sequence[FlightResult],
    unflown: Mapping[str, str] = MappingProxyType({}),
) -> list[Check]:
    """Every fidelity limit: ``|model - JSBSim|`` (for a difference figure, ``|value|``).

    A model with limits that was not flown fails each of them, with the reason as the check's note.
    """
    jsbsim = next(flight for flight in flights if flight.name == JSBSIM_FLIGHT)
    checks = []
    for model, limits in limits_by_model.items():
        flight = next((f for f in flights if f.name == model), None)
        if flight is None:
            reason = f"not flown: {unflown.get(model, 'no flight')}"
            checks += [
                Check("fidelity", model, figure, math.nan, math.nan, t, False, reason) for figure, t in limits.items()
            ]
            continue
        for figure, tolerance in limits.items():
            value = flight.figures[figure]
            target = 0.0 if FIGURES[figure].comparison else jsbsim.figures[figure]
            passed = abs(value - target) <= tolerance.band(target)  # False for NaN: a limit needs a value
            checks.append(Check("fidelity", model, figure, value, target, tolerance, passed))
    return checks


def parameter_values(parameters: DerivedParameters) -> dict[str, float]:
    """The derived parameters as named SI numbers (for the reference file and the JSON output)."""
    trim = parameters.trim
    return {
        "mass_kg": parameters.mass_kg,
        "wing_area_m2": parameters.wing_area_m2,
        "lift_coefficient": parameters.lift_coefficient,
        "drag_coefficient": parameters.drag_coefficient,
        "frontal_area_m2": parameters.frontal_area_m2,
        "gravity_mps2": parameters.gravity_mps2,
        "density_kgpm3": parameters.density_kgpm3,
        "trim_true_airspeed_mps": trim.true_airspeed_mps,
        "trim_dynamic_pressure_pa": trim.dynamic_pressure_pa,
        "trim_lift_n": trim.lift_n,
        "trim_drag_n": trim.drag_n,
        "trim_thrust_n": trim.thrust_n,
        "trim_alpha_rad": trim.alpha_rad,
        "trim_pitch_rad": trim.pitch_rad,
        "trim_throttle": trim.throttle,
    }


def case_reference(result: CaseResult) -> CaseReference:
    """What the reference file keeps of a compared case."""
    if result.parameters is None:
        raise ValueError(f"case {result.case.name} was not compared: it has no results to keep as reference")
    return CaseReference(
        result.case.aircraft,
        {flight.name: flight.figures for flight in result.flights},
        parameter_values(result.parameters),
        {flight.name: dict(flight.parameters) for flight in result.flights if flight.parameters},
    )


def write_references(results: Sequence[CaseResult], mode: Mode) -> list[Path]:
    """Write the reference file of every case file run (all its compared cases), one per file and mode.

    A case that ended in error (JSBSim failed, a model's flight failed, JSBSim's autopilot did not settle) is
    left out: its figures are no reference. Each file is written whole or not at all; a stop or a failure
    between them is :func:`~flightsim_cli.atomic_files.outputs_in_turn`'s, which says which files are new.
    """
    by_path: dict[Path, dict[str, CaseReference]] = {}
    files: dict[Path, str] = {}
    for result in results:
        if result.status == "error" or result.parameters is None or not result.flights:
            continue
        path = reference_path(result.case, mode)
        by_path.setdefault(path, {})[result.case.name] = case_reference(result)
        files[path] = result.case.path.stem
    with outputs_in_turn(list(by_path)) as written:  # a stop or a failure between them says which are new
        for path, cases in by_path.items():
            write_json(path, reference_document(files[path], mode, jsbsim_version(), cases))
            written.append(path)
    return list(by_path)


def _fly_ours(
    case: Case, flight: JsbsimFlight, parameters: DerivedParameters, mode: Mode
) -> tuple[list[FlightResult], dict[str, str]]:
    if mode == "replay":
        return fly_models(case, flight, parameters), {}
    return predict_models(case, flight)


def run_case(
    case: Case, reference: Reference | None, mode: Mode = "prediction", *, update_reference: bool = False
) -> CaseResult:
    """Fly, measure and check one case in ``mode`` (see the module docstring); never raises for a JSBSim failure.

    With ``update_reference`` the case's own figures are the reference it is checked against (the suite then
    writes them).
    """
    started = time.perf_counter()

    def elapsed() -> float:
        return time.perf_counter() - started

    try:
        flight = fly(case)
    except JsbsimError as error:
        return CaseResult(case, "error", str(error), elapsed(), mode=mode)
    parameters = derive_parameters(case.aircraft, flight.trim)
    jsbsim = jsbsim_result(case, flight, parameters, mode)
    try:
        ours, unflown = _fly_ours(case, flight, parameters, mode)
    except (SimulationDivergedError, HoldError, CalibrationError, PredictionError) as error:
        what = {
            CalibrationError: "a model could not be calibrated",
            PredictionError: "no prediction",
        }.get(type(error), "a model's simulation failed")
        return CaseResult(case, "error", f"{what}: {error}", elapsed(), parameters, flight, (jsbsim,), mode=mode)
    flights = (jsbsim, *ours)
    notes = tuple(f"{name}: {why}" for name, why in unflown.items())
    if flight.unsettled:
        window = f"{case.window.start_s:g}-{case.window.end_s:g} s"
        problem = f"JSBSim's autopilot did not settle in the window {window}: " + "; ".join(flight.unsettled)
        return CaseResult(case, "error", problem, elapsed(), parameters, flight, flights, mode=mode, notes=notes)
    limits = case.fidelity if mode == "prediction" else case.replay_fidelity
    checks = fidelity_checks(limits, flights, unflown)
    if update_reference:
        reference = Reference(reference_path(case, mode), {f.name: dict(f.figures) for f in flights}, jsbsim_version())
    if reference is None:
        path = reference_path(case, mode)
        problem = f"no reference results for this case in {path} (flightsim validate --update-reference writes them)"
        return CaseResult(case, "fail", problem, elapsed(), parameters, flight, flights, tuple(checks), mode, notes)
    checks = regression_checks(case, flights, reference) + checks
    failed = [check for check in checks if not check.passed]
    status: Status = "fail" if failed else "pass"
    problem = ""
    if failed:
        kinds = sorted({check.kind for check in failed})
        problem = f"{len(failed)} check(s) outside tolerance ({', '.join(kinds)}): " + failed[0].describe()
    return CaseResult(case, status, problem, elapsed(), parameters, flight, flights, tuple(checks), mode, notes)


def run_suite(
    cases: Sequence[Case],
    references: Sequence[Reference | None],
    mode: Mode = "prediction",
    *,
    update_reference: bool = False,
    on_result: Callable[[CaseResult], None] | None = None,
    keep: Callable[[CaseResult], CaseResult] | None = None,
) -> SuiteResult:
    """Run every case against its reference (``references[i]`` for ``cases[i]``), timing the whole run.

    ``on_result`` is called with each case's result as soon as it is known (the CLI prints it). With
    ``update_reference`` the reference files of the cases run are rewritten at the end. ``keep`` (if given)
    is what the suite keeps of each result once it is judged and shown (the CLI keeps the flights at the
    report's rate, so that memory does not grow with every step of every case).
    """
    started = time.perf_counter()
    results = []
    for case, reference in zip(cases, references, strict=True):
        case_started = time.perf_counter()
        try:
            result = run_case(case, reference, mode, update_reference=update_reference)
        except Exception as error:  # one case's crash is that case's error, not the end of the suite
            problem = f"internal error: {type(error).__name__}: {error}"
            result = CaseResult(case, "error", problem, time.perf_counter() - case_started, mode=mode)
        if on_result is not None:
            on_result(result)
        results.append(result if keep is None else keep(result))
    written = tuple(write_references(results, mode)) if update_reference else ()
    return SuiteResult(tuple(results), time.perf_counter() - started, mode=mode, references_written=written)


def load_references(cases: Sequence[Case], mode: Mode) -> list[Reference | None]:
    """Each case's committed reference in ``mode`` (None when its file or its entry is absent).

    Raises :class:`~flightsim_cli.validation.reference.ReferenceError` for an unusable file.
    """
    files: dict[Path, dict[str, Reference] | None] = {}
    references = []
    for case in cases:
        path = reference_path(case, mode)
        if path not in files:
            files[path] = read_references(path, mode)
        found = files[path]
        references.append(None if found is None else found.get(case.name))
    return references
