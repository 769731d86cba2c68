"""``flightsim calibrate AIRCRAFT``: a JSBSim aircraft's point-mass parameters and thrust table, as a preset.

The work is :mod:`flightsim_cli.validation.jsbsim_calibration` (trims over the envelope, the fits, the thrust
table); this is its command line. Exit codes: 0 calibrated; 1 the calibration failed (no trim at the
reference, fewer than three trims) or the preset could not be written; 2 bad input (an option, an unknown
aircraft or JSBSim property, a weight JSBSim cannot be loaded to, an output flightsim does not write).
"""

from __future__ import annotations

import itertools
import math
import time
import unicodedata
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, NoReturn

import click

from flightsim_cli import interruption
from flightsim_cli.atomic_files import OutputsInterrupted, atomic_output, not_written, outputs_in_turn, write_failure
from flightsim_cli.cli_common import EXIT_FAILED, OutputFile, bad_input, check_outputs, fail, limit_options
from flightsim_cli.interruption import stopped
from flightsim_cli.limits import Limits, calibration_messages
from flightsim_cli.units import Kind, UnitError, parse_quantity

if TYPE_CHECKING:
    from flightsim_cli.validation.jsbsim_calibration import Envelope, Reference


def _quantity(text: str, kind: Kind, option: str, *, zero: bool = False) -> float:
    """``text`` in SI; a one-line error (exit 2) unless it is positive (or zero, where ``zero``)."""
    try:
        value = parse_quantity(text, kind)
    except UnitError as error:
        fail(f"{option}: {error}")
    if not (value >= 0.0 if zero else value > 0.0):
        fail(f"{option}: must be {'zero or ' if zero else ''}positive, got {text!r}")
    return value


def _altitudes(texts: tuple[str, ...], option: str, *, zero: bool = False) -> tuple[float, ...]:
    """Altitude options in m: each positive (or zero, where ``zero``) and up to the standard atmosphere's top.

    Above it (86 km) no aircraft trims, and the table's default altitudes, one spacing above the highest,
    would be infinite (``--altitude '1e308 m'`` was a traceback).
    """
    from flightsim_cli.core.atmosphere import TOP_GEOMETRIC_M  # here: --help imports no core module

    values = _quantities(texts, "length", option, zero=zero)
    for text, value in zip(texts, values, strict=True):
        if value > TOP_GEOMETRIC_M:
            top = f"{TOP_GEOMETRIC_M / 1000:g} km, the top of the standard atmosphere"
            fail(f"{option}: must be at most {top}, got {text!r}")
    return values


MIN_TABLE_SPEED_STEP_KT = 1.0  # kt: a finer thrust table is thousands of trims for nothing (0.001 kt: hours)
MIN_TABLE_ALTITUDE_STEP_FT = 1.0  # ft: JSBSim's densities at closer table altitudes may be one (0 and 1e-300 ft are)


def _table_altitudes(texts: tuple[str, ...]) -> tuple[float, ...]:
    """``--table-altitude`` options in m, each once and in order; exit 2 for fewer than two, or two too close.

    The table's density axis must increase: two altitudes less than :data:`MIN_TABLE_ALTITUDE_STEP_FT` apart
    were a traceback after every trim, their densities equal.
    """
    from flightsim_cli.core.conversions import FT_TO_M  # here: --help imports no core module

    values = _altitudes(texts, "--table-altitude", zero=True)
    written = dict(zip(values, texts, strict=True))  # a value given twice: its first text
    levels = tuple(sorted(written))
    if values and len(levels) < 2:
        fail("--table-altitude: the table needs at least two altitudes")
    for low, high in itertools.pairwise(levels):
        if high - low < MIN_TABLE_ALTITUDE_STEP_FT * FT_TO_M:
            fail(
                f"--table-altitude: {written[low]!r} and {written[high]!r} are less than "
                f"{MIN_TABLE_ALTITUDE_STEP_FT:g} ft apart: the table's densities there would be one"
            )
    return levels


def _table_speed_step(text: str | None) -> float | None:
    """``--table-speed-step`` in m/s (None: the default); exit 2 below :data:`MIN_TABLE_SPEED_STEP_KT`."""
    from flightsim_cli.core.conversions import KT_TO_MPS  # here: --help imports no core module

    if not text:
        return None
    step = _quantity(text, "speed", "--table-speed-step")
    if step < MIN_TABLE_SPEED_STEP_KT * KT_TO_MPS:
        fail(f"--table-speed-step: must be at least {MIN_TABLE_SPEED_STEP_KT:g} kt, got {text!r}")
    return step


def _quantities(texts: tuple[str, ...], kind: Kind, option: str, *, zero: bool = False) -> tuple[float, ...]:
    return tuple(_quantity(text, kind, option, zero=zero) for text in texts)


def _settings(texts: tuple[str, ...]) -> dict[str, float]:
    """``--set PROPERTY=VALUE`` options as a mapping (a one-line error for one that is not of that form)."""
    from flightsim_cli.validation.cases import property_name_problem

    settings = {}
    for text in texts:
        name, equals, value = text.partition("=")
        try:
            number = float(value)
        except ValueError:
            number = math.nan
        if not (equals and name.strip() and math.isfinite(number)):
            fail(f"--set: expected PROPERTY=VALUE with a number, e.g. fcs/advance-cmd-norm=0, got {text!r}")
        if (problem := property_name_problem(name.strip())) is not None:
            fail(f"--set {text!r}: {name.strip()!r} {problem}")
        settings[name.strip()] = number
    return settings


@dataclass(frozen=True)
class Options:
    """The command's options as given (text with units; empty or None where not given)."""

    altitude: tuple[str, ...]
    weight: tuple[str, ...]
    loading: str | None
    speed: tuple[str, ...]
    reference_altitude: str | None
    reference_weight: str | None
    reference_speed: str | None
    reference_airspeed: str | None
    settings: tuple[str, ...]
    table_altitude: tuple[str, ...]
    table_speed_step: str | None


def _reference(reference: Reference, options: Options) -> Reference:
    """The reference with the ``--reference-*`` options over it (a given speed is true unless said otherwise)."""
    if options.reference_altitude:
        (altitude,) = _altitudes((options.reference_altitude,), "--reference-altitude")
        reference = replace(reference, altitude_m=altitude)
    if options.reference_weight:
        reference = replace(reference, weight_kg=_quantity(options.reference_weight, "mass", "--reference-weight"))
    if options.reference_speed:
        speed = _quantity(options.reference_speed, "speed", "--reference-speed")
        reference = replace(reference, airspeed_mps=speed, airspeed_kind="true")
    if options.reference_airspeed:
        reference = replace(reference, airspeed_kind=options.reference_airspeed)  # type: ignore[arg-type]
    return reference


def _how_many(values: Sequence[float], texts: Sequence[str]) -> str:
    """``2`` or, where some are repeated, ``2 distinct of 3 given ('80 kt' repeats an earlier one)``.

    ``values`` are ``texts`` read as numbers (so ``80 kt`` and ``41.16 m/s`` may be one).
    """
    distinct = len(set(values))
    if distinct == len(values):
        return str(distinct)
    repeated = [text for index, (value, text) in enumerate(zip(values, texts, strict=True)) if value in values[:index]]
    verb = "repeats" if len(repeated) == 1 else "repeat"
    return f"{distinct} distinct of {len(values)} given ({', '.join(map(repr, repeated))} {verb} an earlier one)"


def _envelope(aircraft: str, options: Options) -> Envelope:
    """The envelope the options ask for: the aircraft's defaults (if it has them) with the options over them."""
    from flightsim_cli.validation.jsbsim_calibration import ENVELOPES, Envelope, Reference

    default = ENVELOPES.get(aircraft)
    altitudes = _altitudes(options.altitude, "--altitude")
    weights = _quantities(options.weight, "mass", "--weight")
    speeds = _quantities(options.speed, "speed", "--speed")
    if default is None:
        if not (altitudes and weights and speeds):
            fail(f"{aircraft} has no default envelope: give --altitude, --weight and --speed (several speeds)")
        middle = sorted(speeds)[len(speeds) // 2]
        default = Envelope(
            altitudes, weights, "payload", speeds, Reference(altitudes[0], weights[0], middle, "calibrated")
        )
    if speeds and len(set(speeds)) < 3:
        fail(f"--speed: a fit needs at least three speeds, got {_how_many(speeds, options.speed)}")
    table_altitudes = _table_altitudes(options.table_altitude)
    step = _table_speed_step(options.table_speed_step)
    return replace(
        default,
        altitudes_m=altitudes or default.altitudes_m,
        weights_kg=weights or default.weights_kg,
        loading=options.loading or default.loading,  # type: ignore[arg-type]
        speeds_mps=speeds or default.speeds_mps,
        reference=_reference(default.reference, options),
        settings={**default.settings, **_settings(options.settings)},  # the defaults' too, unless set again
        table_altitudes_m=table_altitudes or default.table_altitudes_m,
        table_speed_step_mps=step or default.table_speed_step_mps,
    )


@click.command()
@click.argument("aircraft")
@click.option(
    "-o",
    "--output",
    type=OutputFile,
    default=None,
    help="Write the aircraft preset YAML here (e.g. scenarios/aircraft/c172p.yaml); default: print only.",
)
@click.option("--altitude", multiple=True, help="A trim altitude above mean sea level, e.g. '3000 ft' (repeat).")
@click.option("--weight", multiple=True, help="A gross weight, e.g. '1880 lb' (repeat).")
@click.option(
    "--loading",
    type=click.Choice(["payload", "fuel"]),
    default=None,
    help="How the weights are reached: payload on the point masses, or fuel.",
)
@click.option("--speed", multiple=True, help="A calibrated airspeed of every sweep, e.g. '80 kt' (repeat).")
@click.option("--reference-altitude", default=None, help="Altitude of the trim that gives the paper model's C_L, C_D.")
@click.option("--reference-weight", default=None, help="Weight of that trim (and the preset's mass).")
@click.option("--reference-speed", default=None, help="Airspeed of that trim (true, unless --reference-airspeed).")
@click.option(
    "--reference-airspeed",
    type=click.Choice(["true", "calibrated"]),
    default=None,
    help="Whether --reference-speed is a true or a calibrated airspeed.",
)
@click.option(
    "--set",
    "settings",
    multiple=True,
    help="A JSBSim property set before every trim and the thrust table, e.g. fcs/advance-cmd-norm=0 (repeat; "
    "added to the aircraft's default settings).",
)
@click.option("--table-altitude", multiple=True, help="An altitude of the thrust table, e.g. '0 ft' (repeat).")
@click.option("--table-speed-step", default=None, help="True-airspeed spacing of the thrust table, e.g. '10 kt'.")
@click.option(
    "--name",
    default=None,
    help="The preset's aircraft name (default: Cessna 172P, Boeing 737, else JSBSim's name of it).",
)
@limit_options("max_trims", "max_memory_bytes")
def calibrate(
    aircraft: str,
    output: Path | None,
    altitude: tuple[str, ...],
    weight: tuple[str, ...],
    loading: str | None,
    speed: tuple[str, ...],
    reference_altitude: str | None,
    reference_weight: str | None,
    reference_speed: str | None,
    reference_airspeed: str | None,
    settings: tuple[str, ...],
    table_altitude: tuple[str, ...],
    table_speed_step: str | None,
    name: str | None,
    limits: Limits,
) -> None:
    """Calibrate the point-mass model and an engine thrust table for JSBSim's AIRCRAFT over its envelope.

    JSBSim trims the aircraft straight and level at every --speed (calibrated) at every --altitude and
    --weight; one lift curve C_L = a (alpha - alpha_0) and one drag polar C_D = C_D0 + k C_L^2 are fitted to
    all the trims, C_L,max comes from the slowest trims, and the paper model's fixed C_L and C_D from the
    reference trim. The engine's steady-state thrust is tabulated against throttle, true airspeed and
    density. Prints every trim, the fits and their largest residuals per condition, and how well the table
    gives back the trims' thrust; with -o writes an aircraft preset that scenarios can name. c172p and 737
    have default envelopes; other aircraft need --altitude, --weight and --speed. The trims and the memory are
    estimated first, and refused past --max-trims and --max-memory, as is a table too large for a preset.
    """
    from flightsim_cli.validation.calibration import CalibrationError, TrimSetupError  # lazily
    from flightsim_cli.validation.calibration_report import preset_yaml, summary_text
    from flightsim_cli.validation.jsbsim_calibration import PRESET_NAMES, calibrate_aircraft, estimate_calibration
    from flightsim_cli.validation.jsbsim_flight import JsbsimError, aircraft_names

    check_outputs([output])
    if name is not None and (problem := _name_problem(name)) is not None:
        fail(f"--name {name!r}: {problem}")
    known = aircraft_names()
    if aircraft not in known:
        fail(f"no JSBSim aircraft {aircraft!r}; JSBSim ships: {', '.join(known)}")
    options = Options(
        altitude,
        weight,
        loading,
        speed,
        reference_altitude,
        reference_weight,
        reference_speed,
        reference_airspeed,
        settings,
        table_altitude,
        table_speed_step,
    )
    envelope = _envelope(aircraft, options)
    problems = calibration_messages(aircraft, estimate_calibration(envelope), limits)
    if problems:
        bad_input(problems, "error: ")
    started = time.perf_counter()
    try:
        result = calibrate_aircraft(aircraft, envelope)
    except KeyboardInterrupt:
        _interrupted("during the calibration", output)
    except TrimSetupError as error:
        fail(str(error))
    except CalibrationError as error:
        fail(str(error), EXIT_FAILED)
    except JsbsimError as error:
        fail(f"{aircraft}: {error}")
    try:
        click.echo(summary_text(result, time.perf_counter() - started))
        named = name or PRESET_NAMES.get(aircraft) or result.jsbsim_name
        text = "" if output is None else preset_yaml(result, named)
    except KeyboardInterrupt:
        _interrupted("after the calibration", output)
    if output is not None:
        _write_preset(output, text)


def _interrupted(when: str, output: Path | None) -> NoReturn:
    """Exit 130 (143) for a calibration stopped ``when`` (before its preset): saying that ``output`` was not written."""
    left = not_written([output]) if output is not None else "nothing written"
    fail(f"{stopped()} {when}; {left}", interruption.exit_code())


def _write_preset(output: Path, text: str) -> None:
    """Write the preset ``text`` to ``output`` atomically, and say so; exit 1 (130, 143 if stopped) if it is not."""
    try:
        with outputs_in_turn([output]) as written:
            with atomic_output(output, "w") as file:
                file.write(text)
            written.append(output)
            click.echo(f"preset: {output}")
    except OutputsInterrupted as stop:
        fail(f"{stopped()} while writing the preset: {stop.describe()}", interruption.exit_code())
    except OSError as error:
        fail(write_failure(error, "the preset", output), EXIT_FAILED)


def _name_problem(name: str) -> str | None:
    """Why ``name`` cannot be a preset's aircraft name (empty, or a control character such as a newline), or None."""
    if not name.strip():
        return "is empty"
    if any(unicodedata.category(c).startswith("C") for c in name):
        return "holds a control character (a newline, a tab): an aircraft's name is one line of text"
    return None
