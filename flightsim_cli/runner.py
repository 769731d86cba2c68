"""One run of a scenario: simulate it, then write its log and figure. The CLI calls this per scenario."""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from flightsim_cli import interruption
from flightsim_cli.atomic_files import outputs_in_turn, remove_outdated, remove_stale_temporaries
from flightsim_cli.core.channels import InputChannels
from flightsim_cli.core.controls import (
    Command,
    KeyPress,
    KeyRelease,
    RampThrottle,
    RampThrust,
    SetPitchRate,
    SetRollRate,
    SetThrottle,
    SetThrust,
)
from flightsim_cli.core.simulation import SimulationResult, simulate, simulate_outcome
from flightsim_cli.core.trajectory import Event
from flightsim_cli.file_names import PARTIAL_SUFFIX, shown_name
from flightsim_cli.scenario import Scenario
from flightsim_cli.scenario_fields import PLOT_FORMATS
from flightsim_cli.scenario_holds import describe_hold
from flightsim_cli.summary import RunSummary, summarize, summary_of


@dataclass(frozen=True)
class RunOutcome:
    """A finished run: its result, summary and the files it wrote."""

    scenario: Scenario
    result: SimulationResult
    summary: RunSummary
    log_path: Path | None
    figure_path: Path | None


_DESCRIPTIONS: dict[type, Callable[[Any], str]] = {
    SetThrust: lambda c: f"thrust set to {c.thrust_n:g} N",
    RampThrust: lambda c: f"thrust ramp to {c.target_n:g} N over {c.duration_s:g} s",
    SetThrottle: lambda c: f"throttle set to {c.throttle:g}",
    RampThrottle: lambda c: f"throttle ramp to {c.target:g} over {c.duration_s:g} s",
    SetPitchRate: lambda c: f"pitch rate {math.degrees(c.rate_radps):g} deg/s",
    SetRollRate: lambda c: f"roll rate {math.degrees(c.rate_radps):g} deg/s",
    KeyPress: lambda c: f"key {c.key} pressed",
    KeyRelease: lambda c: f"key {c.key} released",
}


def describe_command(command: Command) -> str:
    """A control command as one line for the log's events (SI, angles in degrees)."""
    return _DESCRIPTIONS[type(command)](command)


def run_events(scenario: Scenario, result: SimulationResult, warnings: tuple[Event, ...] = ()) -> tuple[Event, ...]:
    """Start, control (and ``warnings``: what a model could not fly) and end events of a run, in time order."""
    end_s = float(result.trajectory.time_s[-1])
    events = [Event(0.0, "start", f"start of {scenario.name}: model {scenario.model_name}, {integrator_of(scenario)}")]
    controls = [Event(c.time_s, "control", describe_command(c)) for c in scenario.commands]
    controls += [Event(h.time_s, "control", describe_hold(h)) for h in scenario.holds]
    events += [e for e in sorted([*controls, *warnings], key=lambda e: e.time_s) if e.time_s <= end_s]
    if result.termination == "ground_contact":
        speed = float(result.trajectory["speed_mps"][-1])
        events.append(Event(end_s, "ground_contact", f"ground contact at t = {end_s:.3f} s, speed {speed:.2f} m/s"))
    elif result.termination == "interrupted":
        said = interruption.stopped()  # interrupted (Ctrl-C), terminated (SIGTERM), ...
        events.append(Event(end_s, "interrupted", f"run {said} at t = {end_s:.3f} s: partial result"))
    else:
        events.append(Event(end_s, "end", f"end of the run at t = {end_s:.3f} s"))
    return tuple(events)


def integrator_of(scenario: Scenario) -> str:
    """The integrator that flies ``scenario``: the scenario's, or JSBSim's own for model jsbsim."""
    return "JSBSim" if scenario.model_name == "jsbsim" else scenario.integrator


def run_metadata(scenario: Scenario, result: SimulationResult) -> dict[str, str]:
    """The run's description for the log's metadata (the writer adds the versions and the origin).

    A JSBSim run adds JSBSim's version and aircraft (``jsbsim_version``, ``jsbsim_aircraft``).
    """
    jsbsim = {}
    if scenario.model_name == "jsbsim":
        from flightsim_cli.validation.jsbsim_flight import jsbsim_version  # noqa: PLC0415 - only JSBSim runs need it

        jsbsim = {"jsbsim_version": jsbsim_version(), "jsbsim_aircraft": scenario.jsbsim_aircraft}
    return {
        "scenario": scenario.name,
        "description": scenario.description,
        "aircraft": scenario.aircraft.name,
        "model": scenario.model_name,
        "model_options": ", ".join(f"{k}={v}" for k, v in scenario.model_options),
        **jsbsim,
        "integrator": integrator_of(scenario),
        "dt_s": repr(scenario.dt_s),
        "duration_s": repr(scenario.duration_s),
        "log_every_steps": str(scenario.log_every_steps),
        "termination": result.termination,
        "steps": str(result.steps),
    }


def simulate_scenario(scenario: Scenario, progress: Callable[[float], None] | None = None) -> SimulationResult:
    """Fly ``scenario``; raises ``SimulationDivergedError`` on a non-finite state.

    Model jsbsim is flown by JSBSim (:func:`flightsim_cli.validation.jsbsim_scenario.fly_scenario`, which also
    raises its ``ScenarioRefusedError``); its warnings join the events.
    """
    if scenario.model_name == "jsbsim":
        from flightsim_cli.validation.jsbsim_scenario import fly_scenario  # noqa: PLC0415 - imports jsbsim

        flown = fly_scenario(scenario)
        events = run_events(scenario, flown.result, flown.warnings)
        return replace(flown.result, trajectory=replace(flown.result.trajectory, events=events))
    inputs = scenario.inputs()
    result = simulate(*_flight(scenario, inputs), progress, scenario.controller(inputs))
    return replace(result, trajectory=replace(result.trajectory, events=run_events(scenario, result)))


def _flight(scenario: Scenario, inputs: InputChannels) -> tuple[Any, ...]:
    """The first arguments of :func:`simulate` and :func:`simulate_outcome` for ``scenario`` and its ``inputs``."""
    return (
        scenario.model(),
        inputs,
        scenario.initial,
        scenario.duration_s,
        scenario.dt_s,
        scenario.step,
        scenario.log_every_steps,
    )


def flown_summary(scenario: Scenario) -> RunSummary:
    """The summary figures of a flight of ``scenario`` (wall time 0), flown without a log.

    Our models fly :func:`~flightsim_cli.core.simulation.simulate_outcome`: the steps of :func:`simulate_scenario`,
    its memory independent of the duration, and the figures of :func:`run_summary` exactly (a test compares
    them). Model jsbsim is flown whole. Raises ``SimulationDivergedError`` as a flight does.
    """
    if scenario.model_name == "jsbsim":
        return run_summary(scenario, simulate_scenario(scenario), wall_time_s=0.0)
    inputs = scenario.inputs()
    outcome = simulate_outcome(*_flight(scenario, inputs), scenario.controller(inputs))
    extremes = outcome.max_climb_rate_mps, outcome.min_climb_rate_mps
    return summary_of(
        outcome.final,
        extremes,
        scenario=scenario.name,
        model=scenario.model_name,
        termination=outcome.termination,
        steps=outcome.steps,
        wall_time_s=0.0,
    )


def output_paths(scenario: Scenario, output_dir: Path, *, partial: bool) -> tuple[Path, Path]:
    """Where the log and the figure of ``scenario`` go; an interrupted run's log says it is partial."""
    stem = scenario.name + (PARTIAL_SUFFIX if partial else "")
    return output_dir / f"{stem}.mcap", output_dir / f"{scenario.name}.{scenario.outputs.plot_format}"


def output_files(scenario: Scenario, output_dir: Path, *, log: bool = True, plot: bool = True) -> list[Path]:
    """Every file a run of ``scenario`` may write: its log and partial log, and its figure (as asked for)."""
    log_path, figure_path = output_paths(scenario, output_dir, partial=False)
    partial_log, _ = output_paths(scenario, output_dir, partial=True)
    files = [log_path, partial_log] if log and scenario.outputs.log else []
    return files + ([figure_path] if plot and scenario.outputs.plot else [])


def write_outputs(
    scenario: Scenario, result: SimulationResult, output_dir: Path, *, log: bool, plot: bool
) -> tuple[Path | None, Path | None]:
    """Write the log and the figure that the scenario (and the command line) ask for.

    An interrupted run writes only its log, as a complete file named ``NAME.partial.mcap``; a complete run that
    writes its log, once every output is written, removes such a file of an earlier run (:func:`remove_stale_partials`).
    An interruption while they are written is :class:`~flightsim_cli.atomic_files.OutputsInterrupted`, which says
    which is new.
    """
    partial = result.termination == "interrupted"
    log_path, figure_path = output_paths(scenario, output_dir, partial=partial)
    logged, plotted = log and scenario.outputs.log, plot and scenario.outputs.plot and not partial
    with outputs_in_turn([path for path, asked in ((log_path, logged), (figure_path, plotted)) if asked]) as written:
        paths = _write_in_turn(
            scenario, result, (log_path if logged else None, figure_path if plotted else None), written
        )
        if logged and not partial:  # the complete log stands where an earlier interrupted run's partial one did
            remove_stale_partials(scenario, output_dir)
        return paths


def stale_partials(scenario: Scenario, output_dir: Path) -> list[Path]:
    """What an interrupted run of ``scenario`` leaves in ``output_dir``: ``NAME.partial.mcap``, and its figures.

    The figures are those ``flightsim plot`` draws of that log by default or with ``-o``: ``NAME.partial.png``,
    ``.svg``, ``.pdf``.
    """
    partial_log, _ = output_paths(scenario, output_dir, partial=True)
    return [partial_log, *(partial_log.with_suffix(f".{suffix}") for suffix in PLOT_FORMATS)]


def remove_stale_partials(scenario: Scenario, output_dir: Path) -> None:
    """Remove the :func:`stale_partials` of ``scenario`` that are regular files.

    For a complete run that has written its log: an earlier interrupted run's partial log would otherwise stay
    beside it, outdated. A link, a folder, the scenario file itself or a file that cannot be removed is left alone.
    """
    remove_outdated(stale_partials(scenario, output_dir), [scenario.path])


def _write_in_turn(
    scenario: Scenario, result: SimulationResult, paths: tuple[Path | None, Path | None], written: list[Path]
) -> tuple[Path | None, Path | None]:
    """The log and the figure at ``paths`` (None: not asked for), each appended to ``written`` once written."""
    log_path, figure_path = paths
    metadata = run_metadata(scenario, result)
    if log_path is not None:
        from flightsim_cli.mcap_log import attachment_name_of, write_log  # noqa: PLC0415 - only logs need mcap

        write_log(
            log_path,
            result.trajectory,
            origin_latitude_deg=scenario.origin.latitude_deg,
            origin_longitude_deg=scenario.origin.longitude_deg,
            origin_altitude_m=scenario.origin.altitude_m,
            metadata=metadata,
            attachment_name=attachment_name_of(scenario.path),
            attachment_text=scenario.text,
        )
        written.append(log_path)
    if figure_path is not None:
        from flightsim_cli.plotting import report_figure  # noqa: PLC0415 - matplotlib is slow to import

        report_figure(
            result.trajectory, figure_path, title=figure_title(metadata, scenario.name), subtitle=scenario.description
        )
        written.append(figure_path)
    return log_path, figure_path


def figure_title(metadata: Mapping[str, str], name: str) -> str:
    """Title of a run's report figure, from its log's metadata (:func:`run_metadata`): what ``run`` and ``plot`` draw.

    The scenario (``name`` where the metadata has none), the aircraft, the model and its options, the
    integrator and dt; a part the metadata lacks (a log of an earlier flightsim) is left out.

    Raises ``ValueError`` naming the entry if ``dt_s`` is not a positive finite number (s): a damaged log's.
    """
    options = metadata.get("model_options", "")
    model = f"{metadata.get('model', '?')} model" + (f" ({options})" if options else "")
    dt = metadata.get("dt_s")
    parts = [
        metadata.get("aircraft"),
        model,
        metadata.get("integrator"),
        f"dt = {_time_step_s(dt):g} s" if dt else None,
    ]
    return f"{metadata.get('scenario', name)}: " + ", ".join(part for part in parts if part)


def _time_step_s(text: str) -> float:
    """The metadata's ``dt_s`` (s) as a number; ``ValueError`` if it is not a positive finite one."""
    try:
        dt_s = float(text)
    except ValueError:
        dt_s = math.nan
    if not (math.isfinite(dt_s) and dt_s > 0.0):
        raise ValueError(f"dt_s is {shown_name(text)}, not a time step in seconds")
    return dt_s


def run_scenario(
    scenario: Scenario,
    output_dir: Path,
    *,
    log: bool = True,
    plot: bool = True,
    progress: Callable[[float], None] | None = None,
    keep_partial: bool = True,
) -> RunOutcome:
    """Simulate ``scenario`` and write its outputs into ``output_dir``.

    First the temporaries that an earlier run killed outright left of these outputs are removed. A run stopped
    by Ctrl-C (or SIGTERM) writes what it flew as ``NAME.partial.mcap``; with ``keep_partial`` False (``regress``,
    which compares whole runs only) it writes nothing and raises ``KeyboardInterrupt``.
    """
    for path in output_files(scenario, output_dir, log=log, plot=plot):
        remove_stale_temporaries(path)
    start = time.perf_counter()
    result = simulate_scenario(scenario, progress)
    if result.termination == "interrupted" and not keep_partial:
        raise KeyboardInterrupt
    log_path, figure_path = write_outputs(scenario, result, output_dir, log=log, plot=plot)
    summary = run_summary(scenario, result, time.perf_counter() - start)
    return RunOutcome(scenario, result, summary, log_path, figure_path)


def run_summary(scenario: Scenario, result: SimulationResult, wall_time_s: float) -> RunSummary:
    """The summary figures of ``scenario``'s flown ``result`` (``wall_time_s``: what the run took, s)."""
    return summarize(
        result.trajectory,
        scenario=scenario.name,
        model=scenario.model_name,
        termination=result.termination,
        steps=result.steps,
        wall_time_s=wall_time_s,
    )
