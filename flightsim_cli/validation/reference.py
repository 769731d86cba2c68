"""Committed reference results: the figures of every flight of every case of a case file, as golden JSON.

``flightsim validate --update-reference`` writes them (``--replay`` those of the replay, in a file of their
own); every other run compares against them within the case's regression bands. A file holds one case file's
cases in one mode (a file with a grid has a case per point), and per case and flight (``jsbsim`` and each
model) every figure in SI (units listed in the file), plus the parameters (derived from JSBSim's trim, and
what a model was built or calibrated with, ``model_parameters``) and versions, for the reader: only figures
are checked.
Numbers are written with ``repr`` precision so a file read back gives the same floats; a figure that could
not be measured (a model that did not reach the window) is ``null``. Keys are sorted and the file ends with
a newline, so a regenerated reference that did not change is byte-identical and a changed one diffs readably.
"""

from __future__ import annotations

import json
import math
import stat
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from flightsim_cli.atomic_files import atomic_output
from flightsim_cli.units import describe_value, si_unit
from flightsim_cli.validation.figures import FIGURES

REFERENCE_FORMAT = "flightsim validation reference 2"
MAX_REFERENCE_BYTES = 4_000_000  # as an input YAML file; the shipped references are a few kilobytes each


class ReferenceError(Exception):
    """A reference file that exists but cannot be used: ``str()`` is ``FILE: what is wrong``."""


@dataclass(frozen=True)
class Reference:
    """One case's reference figures: ``flights[flight][figure]`` in SI (NaN where it could not be measured)."""

    path: Path
    flights: dict[str, dict[str, float]]
    jsbsim_version: str


def json_number(value: float) -> float | None:
    """``value`` for JSON: NaN and infinities become null (JSON has no such numbers)."""
    return float(value) if math.isfinite(value) else None


def read_references(path: Path, mode: str | None = None) -> dict[str, Reference] | None:
    """The references of every case in the file at ``path`` (by case name); None when there is no file.

    Raises :class:`ReferenceError` when the file is unusable, or holds the results of another ``mode`` than
    the one given (a replay's references are no prediction's).
    """
    data = _reference_data(path)
    if data is None:
        return None
    if mode is not None and data.get("mode") != mode:
        raise ReferenceError(f"{path}: holds the results of mode {data.get('mode')!r}, not of {mode!r}")
    cases = data.get("cases")
    if not isinstance(cases, dict):
        raise ReferenceError(f"{path}: 'cases' must map each case to its flights")
    version = str(data.get("jsbsim_version", "unknown"))
    return {name: Reference(path, _flights(path, name, case), version) for name, case in cases.items()}


def replacement_problem(path: Path, case_file: str) -> str | None:
    """Why ``--update-reference`` of case file ``case_file`` (its name without ``.yaml``) may not replace ``path``.

    None when there is no file there, when it is a reference file of that case file (or of none named), or a
    damaged ``.json`` one (what the update repairs): a file that is not a reference file (a case file, a
    scenario) or holds another case file's references is kept.
    """
    if not path.is_file():  # none, or a device or a FIFO, written in place (check_outputs refuses a folder)
        return None
    try:
        data = _reference_data(path)
    except ReferenceError as error:
        if path.suffix.lower() == ".json":
            return None
        return f"which is not a reference file ({str(error).removeprefix(f'{path}: ')})"
    owner = None if data is None else data.get("case_file")
    if isinstance(owner, str) and owner != case_file:
        return f"which holds the references of case file {owner!r}"
    return None


def _reference_data(path: Path) -> dict[str, Any] | None:
    """The JSON object of the reference file at ``path`` (None when there is none); :class:`ReferenceError` else."""
    try:
        if not stat.S_ISREG(path.stat().st_mode):  # opening a FIFO would wait for a writer; /dev/zero never ends
            raise ReferenceError(f"{path}: is not a regular file (a device, a FIFO, a folder): a reference is a file")
        with path.open("rb") as stream:
            data_bytes = stream.read(MAX_REFERENCE_BYTES + 1)
    except FileNotFoundError:
        return None
    except OSError as error:
        raise ReferenceError(f"{path}: cannot read the reference results: {error.strerror or error}") from None
    if len(data_bytes) > MAX_REFERENCE_BYTES:
        raise ReferenceError(f"{path}: is larger than {MAX_REFERENCE_BYTES // 1_000_000} MB: not a reference file")
    try:
        data = json.loads(data_bytes.decode("utf-8"))
    except UnicodeDecodeError as error:
        raise ReferenceError(f"{path}: cannot read the reference results: not UTF-8 ({error.reason})") from None
    except json.JSONDecodeError as error:
        raise ReferenceError(f"{path}:{error.lineno}: not valid JSON ({error.msg})") from None
    except RecursionError:
        raise ReferenceError(f"{path}: JSON nested too deep to read: not a reference file") from None
    if not isinstance(data, dict) or data.get("format") != REFERENCE_FORMAT:
        raise ReferenceError(f"{path}: not a reference file (its format is not {REFERENCE_FORMAT!r})")
    return data


def _flights(path: Path, case: str, data: Any) -> dict[str, dict[str, float]]:
    flights = data.get("flights") if isinstance(data, dict) else None
    if not isinstance(flights, dict):
        raise ReferenceError(f"{path}: cases.{case}.flights must map each flight to its figures")
    parsed: dict[str, dict[str, float]] = {}
    for flight, figures in flights.items():
        if not isinstance(figures, dict):
            raise ReferenceError(f"{path}: cases.{case}.flights.{flight} must map figures to numbers")
        parsed[flight] = {}
        for name, value in figures.items():
            number = _figure_value(value)
            if number is None:
                raise ReferenceError(
                    f"{path}: cases.{case}.flights.{flight}.{name} must be a finite number or null, "
                    f"got {describe_value(value)}"
                )
            parsed[flight][name] = number
    return parsed


def _figure_value(value: Any) -> float | None:
    """A reference figure as the float it is in SI (NaN for null, not measured); None if it is no such figure.

    JSON has no NaN or infinity, and the writer writes none: Python's reader takes ``NaN``, ``Infinity`` and
    ``1e400`` (an infinity) all the same, and a whole number of 400 digits that no float holds.
    """
    if value is None:
        return math.nan
    if isinstance(value, bool) or not isinstance(value, int | float):
        return None
    try:
        number = float(value)
    except OverflowError:
        return None
    return number if math.isfinite(number) else None


@dataclass(frozen=True)
class CaseReference:
    """What a reference file keeps of one case: its aircraft, every flight's figures and the parameters (SI)."""

    aircraft: str
    flights: dict[str, dict[str, float]]
    parameters: dict[str, float]
    model_parameters: dict[str, dict[str, float]]


def _numbers(values: dict[str, float]) -> dict[str, float | None]:
    return {name: json_number(value) for name, value in values.items()}


def reference_document(
    case_file: str, mode: str, jsbsim_version: str, cases: dict[str, CaseReference]
) -> dict[str, Any]:
    """The JSON document of a reference file: every case of a case file, in one mode (module docstring)."""
    used = sorted({name for case in cases.values() for figures in case.flights.values() for name in figures})
    return {
        "format": REFERENCE_FORMAT,
        "case_file": case_file,
        "mode": mode,
        "jsbsim_version": jsbsim_version,
        "regenerate_with": "flightsim validate --update-reference" + (" --replay" if mode == "replay" else ""),
        "units": {name: si_unit(FIGURES[name].kind) for name in used},
        "cases": {
            name: {
                "aircraft": case.aircraft,
                "flights": {flight: _numbers(figures) for flight, figures in case.flights.items()},
                "parameters": _numbers(case.parameters),
                **(
                    {"model_parameters": {flight: _numbers(v) for flight, v in case.model_parameters.items()}}
                    if case.model_parameters
                    else {}
                ),
            }
            for name, case in cases.items()
        },
    }


def write_json(path: Path, document: dict[str, Any]) -> None:
    """``document`` as indented, key-sorted JSON with a final newline, written atomically."""
    text = json.dumps(document, indent=2, sort_keys=True, allow_nan=False) + "\n"
    with atomic_output(path) as stream:
        stream.write(text.encode("utf-8"))
