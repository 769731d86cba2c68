"""What a validation run shows and writes: terminal tables, a Markdown report, JUnit XML, JSON, logs, figures.

All of it reads :class:`flightsim_cli.validation.runner.CaseResult`; nothing here computes physics. Values are shown in
the display units of :data:`validation.figures.FIGURES` (ft/min, deg, kt, ft, m) and kept SI in the JSON.
Every file is written atomically (:mod:`flightsim_cli.atomic_files`); JUnit XML by :mod:`flightsim_cli.junit_report`.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, replace
from decimal import Decimal
from pathlib import Path
from typing import Any

import numpy as np

from flightsim_cli import __version__
from flightsim_cli.atomic_files import atomic_output
from flightsim_cli.core.conversions import DEG_TO_RAD, FT_TO_M, KT_TO_MPS
from flightsim_cli.core.trajectory import Trajectory
from flightsim_cli.junit_report import JunitCase, JunitSuite
from flightsim_cli.mcap_log import attachment_name_of, write_log
from flightsim_cli.output_schemas import FORMATS
from flightsim_cli.plotting import ErrorMap, difference_figure, error_map_figure, overlay_figure
from flightsim_cli.units import si_unit
from flightsim_cli.validation.cases import JSBSIM_FLIGHT, Case, Tolerance
from flightsim_cli.validation.figures import FIGURES, figures_for
from flightsim_cli.validation.jsbsim_flight import jsbsim_version
from flightsim_cli.validation.reference import json_number, write_json
from flightsim_cli.validation.runner import MODE_TEXT, CaseResult, FlightResult, SuiteResult, parameter_values

REPORT_NAME = "report.md"
STATUS_WORDS = {"pass": "PASS", "fail": "FAIL", "error": "ERROR"}
DIFFERENCE_FIELDS = ["altitude_m", "speed_mps", "east_m", "north_m", "track_rad"]
OUTPUT_RATE_HZ = 20.0  # samples per second in the logs and figures (flightsim's default log rate); checks use all
MISSING = "-"  # how a figure that could not be measured is shown
GROUPED_FROM = 10_000  # a table's numbers this large are written in digits with separators (20,900), not 2.09e+04


def display_name(flight: str) -> str:
    """``JSBSim`` for JSBSim's flight, the model's name otherwise."""
    return "JSBSim" if flight == JSBSIM_FLIGHT else flight


def _number(value: float, digits: int = 5) -> str:
    if not math.isfinite(value):
        return MISSING
    return f"{value:.{digits}g}" if abs(value) < 1e6 else f"{value:.4e}"


def table_number(value: float, digits: int, *, signed: bool = False) -> str:
    """``value`` at ``digits`` significant figures as the tables show it; ``signed``: with its sign, ``+`` too.

    Once rounded, below :data:`GROUPED_FROM` as the ``g`` format writes it (``885.1``, ``9999``, ``nan``); from
    it in plain digits with thousands separators (``20,900``, ``-1,235,000``), where ``g`` writes ``2.09e+04``.
    """
    sign = "+" if signed else ""
    if math.isfinite(value) and abs(rounded := Decimal(f"{value:.{digits}g}")) >= GROUPED_FROM:
        return f"{rounded:{sign},f}"
    return f"{value:{sign}.{digits}g}"


def _signed(value: float, digits: int = 4) -> str:
    if not math.isfinite(value):
        return MISSING
    return table_number(value, digits, signed=True)


def relative_difference(value: float, reference: float) -> float:
    """(value - reference) / |reference|; NaN when the reference is 0 or either is not finite."""
    if not (math.isfinite(value) and math.isfinite(reference)) or reference == 0.0:
        return math.nan
    return (value - reference) / abs(reference)


def _percent(fraction: float) -> str:
    return MISSING if not math.isfinite(fraction) else f"{table_number(100.0 * fraction, 3, signed=True)}%"


# --- the rows of a case's table (terminal and Markdown share them) -----------------------------------------


def table_rows(result: CaseResult) -> tuple[list[str], list[list[str]]]:
    """Header and rows: figure, unit, JSBSim, then per model its value, value - JSBSim and the relative difference.

    Comparison figures (RMS and final differences) have no JSBSim value: their value is the difference.
    """
    models = [flight for flight in result.flights if flight.name != JSBSIM_FLIGHT]
    jsbsim = result.flight(JSBSIM_FLIGHT)
    header = ["figure", "unit", "JSBSim"]
    for model in models:
        header += [model.name, f"{model.name}-JSBSim", "rel."]
    rows = []
    for spec in figures_for(result.case.manoeuvre.kind):
        row = [spec.label, spec.display_unit]
        reference = jsbsim.figures.get(spec.name, math.nan)
        row.append(MISSING if spec.comparison else _number(spec.to_display(reference)))
        for model in models:
            value = model.figures.get(spec.name, math.nan)
            row.append(_number(spec.to_display(value)))
            if spec.comparison:
                row += ["", ""]
            else:
                relative = relative_difference(value, reference) if spec.relative else math.nan
                row += [_signed(spec.to_display(value - reference)), _percent(relative) if spec.relative else ""]
        rows.append(row)
    return header, rows


def coordinated_turn_lines(result: CaseResult) -> list[str]:
    """Each flight's turn rate and radius against the level coordinated-turn relations (Anderson sec. 6.17)."""
    lines = []
    for flight in result.flights:
        f = flight.figures
        if "turn_rate" not in f or not math.isfinite(f["turn_rate"]):
            continue
        rate = relative_difference(f["turn_rate"], f["turn_rate_coordinated"])
        radius = relative_difference(f["turn_radius"], f["turn_radius_coordinated"])
        lines.append(
            f"{display_name(flight.name)}: turn rate {_percent(rate)} from g tan(phi)/V, "
            f"radius {_percent(radius)} from V^2/(g tan(phi))"
        )
    return lines


def parameter_line(result: CaseResult) -> str:
    """The derived parameters our models flew with, as one line (the paper's C_L, C_D, A and rho among them)."""
    p = result.parameters
    if p is None:
        return ""
    return (
        f"our models' parameters from JSBSim's trim: m = {p.mass_kg:.6g} kg, S = {p.wing_area_m2:.5g} m^2, "
        f"g = {p.gravity_mps2:.6g} m/s^2; the paper's C_L = {p.lift_coefficient:.5g}, C_D = {p.drag_coefficient:.5g}, "
        f"A = S = {p.frontal_area_m2:.5g} m^2, rho = {p.density_kgpm3:.5g} kg/m^3 (constant)"
    )


def model_parameter_lines(result: CaseResult) -> list[str]:
    """``MODEL: what it was built with`` for each model that says (a calibration), one line each."""
    return [f"{flight.name}: {flight.description}" for flight in result.flights if flight.description]


def check_lines(result: CaseResult) -> list[str]:
    """Every fidelity verdict (they are few and are the point), then every regression check that failed."""
    fidelity = [check.describe() for check in result.checks if check.kind == "fidelity"]
    return fidelity + [check.describe() for check in result.failed_checks if check.kind != "fidelity"]


def trim_line(result: CaseResult) -> str:
    """JSBSim's trimmed state and how well its autopilot held the manoeuvre in the window."""
    if result.jsbsim is None:
        return ""
    trim, errors = result.jsbsim.trim, result.jsbsim.settle_errors
    held = [
        f"bank {errors['bank_rad'] / DEG_TO_RAD:.2g} deg",
        f"airspeed {errors['airspeed_mps'] / KT_TO_MPS:.2g} kt",
        f"sideslip {errors['sideslip_rad'] / DEG_TO_RAD:.2g} deg",
    ]
    if "altitude_m" in errors:
        held.append(f"altitude {errors['altitude_m'] / FT_TO_M:.2g} ft")
    return (
        f"JSBSim trim: {trim.calibrated_airspeed_mps / KT_TO_MPS:.4g} KCAS "
        f"({trim.true_airspeed_mps / KT_TO_MPS:.4g} KTAS), "
        f"alpha {trim.alpha_rad / DEG_TO_RAD:.3g} deg, thrust {trim.thrust_n:.5g} N, throttle {trim.throttle:.3g}; "
        f"largest errors in the window: {', '.join(held)}"
    )


def regression_summary(result: CaseResult) -> str:
    """``regression: 31 of 31 figures within their bands`` and the fidelity counterpart."""
    parts = []
    for kind in ("regression", "fidelity"):
        checks = [check for check in result.checks if check.kind == kind]
        if not checks:
            if kind == "fidelity":
                parts.append("fidelity: no model of this case claims fidelity limits")
            continue
        within = sum(check.passed for check in checks)
        parts.append(f"{kind}: {within} of {len(checks)} within")
    return "; ".join(parts)


def _format_table(header: list[str], rows: list[list[str]]) -> list[str]:
    widths = [max(len(row[i]) for row in [header, *rows]) for i in range(len(header))]

    def line(cells: list[str]) -> str:
        first = cells[0].ljust(widths[0])
        rest = [cell.rjust(width) for cell, width in zip(cells[1:], widths[1:], strict=True)]
        return "  ".join([first, *rest]).rstrip()

    return [line(header), *(line(row) for row in rows)]


def per_model_tables(header: list[str], rows: list[list[str]]) -> list[tuple[list[str], list[list[str]]]]:
    """The side-by-side table cut into one table per model (figure, unit, JSBSim, then the model's 3 columns).

    The terminal gets these, so that a line stays about 90 characters wide whatever the number of models;
    the Markdown report keeps every model side by side.
    """
    shared, per_model = 3, 3
    starts = range(shared, len(header), per_model)
    return [
        (header[:shared] + header[i : i + per_model], [row[:shared] + row[i : i + per_model] for row in rows])
        for i in starts
    ]


def case_text(result: CaseResult) -> str:
    """The terminal report of one case: heading, trim, parameters, the table, notes, checks, status."""
    case = result.case
    lines = [f"{case.name}: {case.description}"]
    if result.jsbsim is not None:
        lines.append("  " + trim_line(result))
        if result.mode == "replay":
            lines.append("  " + parameter_line(result))
        lines += ["  " + line for line in model_parameter_lines(result)]
    if result.flights:
        for header, rows in per_model_tables(*table_rows(result)):
            lines += ["  " + line for line in _format_table(header, rows)]
        lines += ["  " + line for line in coordinated_turn_lines(result)]
        lines += [f"  {flight.name}: {flight.note}" for flight in result.flights if flight.note]
    if result.checks:
        lines.append("  " + regression_summary(result))
        lines += ["  " + line for line in check_lines(result)]
    lines += [f"  {note}" for note in result.notes]
    status = STATUS_WORDS[result.status]
    lines.append(f"  {status}: {result.problem}" if result.problem else f"  {status}")
    return "\n".join(lines)


def summary_line(result: CaseResult) -> str:
    """One line per case for the summary: status, name, wall time and the problem, if any."""
    text = f"{STATUS_WORDS[result.status]:5s} {result.case.name} ({result.wall_time_s:.2f} s)"
    return f"{text}: {result.problem}" if result.problem else text


def summary_text(suite: SuiteResult) -> str:
    """The run's summary: one line per case, then the counts and the wall time."""
    lines = [summary_line(result) for result in suite.results]
    lines.append(
        f"validation: {len(suite.results)} case(s): {suite.count('pass')} passed, {suite.count('fail')} failed, "
        f"{suite.count('error')} error(s); JSBSim {suite.jsbsim_version}; wall time {suite.wall_time_s:.2f} s"
    )
    return "\n".join(lines)


# --- JSON --------------------------------------------------------------------------------------------------


def case_json(result: CaseResult) -> dict[str, Any]:
    """One case's results as JSON-ready data (SI; null where not measured)."""
    return {
        "name": result.case.name,
        "file": str(result.case.path),
        "description": result.case.description,
        "aircraft": result.case.aircraft,
        "manoeuvre": result.case.manoeuvre.kind,
        "status": result.status,
        "problem": result.problem,
        "mode": result.mode,
        "notes": list(result.notes),
        "grid_point": dict(result.case.grid_point),
        "wall_time_s": result.wall_time_s,
        "parameters": (
            {k: json_number(v) for k, v in parameter_values(result.parameters).items()}
            if result.parameters is not None
            else None
        ),
        "settle_errors": (
            {k: json_number(v) for k, v in result.jsbsim.settle_errors.items()} if result.jsbsim is not None else None
        ),
        "flights": {
            flight.name: {
                "mode": flight.mode,
                "figures": {k: json_number(v) for k, v in flight.figures.items()},
                "note": flight.note,
                "parameters": {k: json_number(v) for k, v in flight.parameters.items()},
                "description": flight.description,
            }
            for flight in result.flights
        },
        "checks": [
            {
                "kind": check.kind,
                "flight": check.flight,
                "figure": check.figure,
                "value": json_number(check.value),
                "target": json_number(check.target),
                "absolute_tolerance": check.tolerance.absolute,
                "relative_tolerance": check.tolerance.relative,
                "passed": check.passed,
                "note": check.note,
            }
            for check in result.checks
        ],
    }


def suite_json(suite: SuiteResult) -> dict[str, Any]:
    """The whole run as JSON-ready data: versions, figure units, every case."""
    used = {name for result in suite.results for flight in result.flights for name in flight.figures}
    return {
        "format": FORMATS["validate"],
        "flightsim_version": __version__,
        "jsbsim_version": suite.jsbsim_version,
        "wall_time_s": suite.wall_time_s,
        "mode": suite.mode,
        "mode_description": MODE_TEXT[suite.mode],
        "passed": suite.passed,
        "figures": {
            name: {"label": spec.label, "unit": si_unit(spec.kind)} for name, spec in FIGURES.items() if name in used
        },
        "cases": [case_json(result) for result in suite.results],
    }


def write_results_json(path: Path, suite: SuiteResult) -> None:
    """``--json FILE``: every figure of every case (SI)."""
    write_json(path, suite_json(suite))


# --- JUnit XML ---------------------------------------------------------------------------------------------


def junit_suites(suite: SuiteResult) -> list[JunitSuite]:
    """A JUnit testsuite per case, timed by its flights and checks, with a testcase per check of the case.

    A check outside its band is a failure whose message (:meth:`~flightsim_cli.validation.runner.Check.describe`)
    names the figure, its value, the target and the band. A problem the checks do not show (the case could not
    be compared, or has no reference) is one more testcase, ``case``: an error or a failure; so is a case with
    no checks at all, which then passes. The case's terminal report is its testsuite's ``system-out``.
    """
    properties = {"jsbsim_version": suite.jsbsim_version, "flightsim_version": __version__, "mode": suite.mode}
    return [
        JunitSuite(result.case.name, case_junit_cases(result), result.wall_time_s, properties, case_text(result))
        for result in suite.results
    ]


def case_junit_cases(result: CaseResult) -> list[JunitCase]:
    """The testcases of one case: one per check, then ``case`` if its problem is not a failed check's."""
    classname = f"validate.{result.case.slug}"
    cases = []
    for check in result.checks:
        name = f"{check.kind} {check.flight} {check.figure}"
        if check.passed:
            cases.append(JunitCase(name, classname, text=check.describe()))
        else:
            cases.append(JunitCase(name, classname, "failure", check.describe(), kind="outside_tolerance"))
    if result.status == "error":
        cases.append(JunitCase("case", classname, "error", result.problem, kind="not_compared"))
    elif result.status == "fail" and not result.failed_checks:
        cases.append(JunitCase("case", classname, "failure", result.problem, kind="no_reference"))
    elif not cases:
        cases.append(JunitCase("case", classname, text=STATUS_WORDS[result.status]))
    return cases


# --- the Markdown report, its figures and logs -------------------------------------------------------------


def _markdown_table(header: list[str], rows: Iterable[list[str]], align: str) -> list[str]:
    """A Markdown table; ``align`` has an ``l`` or ``r`` per column (left or right)."""

    def escape(cell: str) -> str:
        return cell.replace("|", "\\|")

    lines = ["| " + " | ".join(escape(c) for c in header) + " |"]
    lines.append("|" + "|".join("---:" if a == "r" else "---" for a in align) + "|")
    lines += ["| " + " | ".join(escape(c) for c in row) + " |" for row in rows]
    return lines


def case_files(case: Case) -> dict[str, str]:
    """The names of the figures the report writes for ``case``.

    ``overlay`` and ``difference`` hold every flight; for each model that claims fidelity limits, a close-up
    of it alone against JSBSim, ``MODEL-overlay`` and ``MODEL-difference`` (in the figures of every flight
    the paper's models, kilometres off, set the scales).
    """
    names = {"overlay": f"{case.slug}-overlay.png", "difference": f"{case.slug}-difference.png"}
    for model in case.fidelity:
        names[f"{model}-overlay"] = f"{case.slug}-{model}-overlay.png"
        names[f"{model}-difference"] = f"{case.slug}-{model}-difference.png"
    return names


def log_name(case: Case, flight: str) -> str:
    """The MCAP log of one flight of a case: ``CASE-jsbsim.mcap``, ``CASE-paper.mcap``."""
    return f"{case.slug}-{flight}.mcap"


def flight_metadata(result: CaseResult, flight: FlightResult) -> dict[str, str]:
    """What a log says about its flight: case, aircraft, which flight, manoeuvre, versions, parameters."""
    case = result.case
    metadata = {
        "validation_case": case.name,
        "description": case.description,
        "aircraft": case.aircraft,
        "flight": flight.name,
        "mode": flight.mode,
        "manoeuvre": case.manoeuvre.kind,
        "jsbsim_package_version": jsbsim_version(),
        "flight_note": flight.note,
    }
    if flight.name == JSBSIM_FLIGHT:
        metadata["source"] = "JSBSim six-degree-of-freedom model, flown by validation.autopilot"
    elif flight.mode == "replay":
        metadata["source"] = "flightsim model fed JSBSim's thrust and attitude histories (replay: a kinematic check)"
        metadata["parameters"] = parameter_line(result)
    else:
        metadata["source"] = "flightsim model predicting the case on its own (its preset, trim and holds)"
        if flight.description:
            metadata["model_parameters"] = flight.description
    return metadata


def decimated(trajectory: Trajectory, rate_hz: float = OUTPUT_RATE_HZ) -> Trajectory:
    """Every n-th sample for about ``rate_hz`` samples per second, always keeping the last one."""
    time = trajectory.time_s
    if len(time) < 3:
        return trajectory
    step = max(1, round(1.0 / (rate_hz * float(np.median(np.diff(time))))))
    keep = np.zeros(len(time), dtype=bool)
    keep[::step] = True
    keep[-1] = True
    return Trajectory({name: values[keep] for name, values in trajectory.columns.items()}, trajectory.events)


def thinned(result: CaseResult, rate_hz: float = OUTPUT_RATE_HZ) -> CaseResult:
    """``result`` with its flights at the report's rate (:func:`decimated`), the per-step records of JSBSim dropped.

    What the report, the JSON, the JUnit XML, the table and the references use is kept: figures, checks,
    JSBSim's trim and settle errors, and flights that :func:`decimated` leaves as they are (every sample
    of a flight already at ``rate_hz`` is kept), so a suite thinned case by case writes the same outputs.
    """
    flights = tuple(replace(flight, trajectory=decimated(flight.trajectory, rate_hz)) for flight in result.flights)
    jsbsim = result.jsbsim
    if jsbsim is not None:
        shown = flights[0].trajectory if flights and flights[0].name == JSBSIM_FLIGHT else decimated(jsbsim.trajectory)
        empty = np.empty(0)
        jsbsim = replace(jsbsim, trajectory=shown, sideslip_rad=empty, held_airspeed_mps=empty, throttle=empty)
    return replace(result, flights=flights, jsbsim=jsbsim)


def write_logs(directory: Path, result: CaseResult) -> list[Path]:
    """One MCAP log per flight of the case (JSBSim's and each model's), same channels, for Foxglove overlays."""
    case = result.case
    paths = []
    for flight in result.flights:
        path = directory / log_name(case, flight.name)
        write_log(
            path,
            decimated(flight.trajectory),
            origin_latitude_deg=case.start.latitude_deg,
            origin_longitude_deg=case.start.longitude_deg,
            origin_altitude_m=0.0,  # the ground is at sea level; WGS 84 height of sea level taken as 0
            metadata=flight_metadata(result, flight),
            attachment_name=attachment_name_of(case.path),
            attachment_text=case.text,
        )
        paths.append(path)
    return paths


def write_figures(directory: Path, result: CaseResult) -> list[Path]:
    """The overlay of every flight and the difference of each model from JSBSim, as PNG; close-ups (case_files)."""
    if not result.flights:
        return []
    case = result.case
    names = case_files(case)
    flights = [(display_name(flight.name), decimated(flight.trajectory)) for flight in result.flights]
    overlay = directory / names["overlay"]
    overlay_figure(flights, overlay, title=f"{case.name}: {case.description}")
    paths = [overlay]
    if len(flights) > 1:
        difference = directory / names["difference"]
        difference_figure(
            flights[0], flights[1:], difference, title=f"{case.name}: models - JSBSim", fields=DIFFERENCE_FIELDS
        )
        paths.append(difference)
    by_name = dict(zip((flight.name for flight in result.flights), flights, strict=True))
    for model in fidelity_limits(result):
        if model not in by_name:
            continue
        close_up = directory / names[f"{model}-overlay"]
        overlay_figure([flights[0], by_name[model]], close_up, title=f"{case.name}: {model} and JSBSim")
        difference = directory / names[f"{model}-difference"]
        difference_figure(
            flights[0], [by_name[model]], difference, title=f"{case.name}: {model} - JSBSim", fields=DIFFERENCE_FIELDS
        )
        paths += [close_up, difference]
    return paths


def case_markdown(result: CaseResult) -> list[str]:
    """The report's section of one case."""
    case = result.case
    lines = [f"## {case.name}: {STATUS_WORDS[result.status]}", "", case.description, ""]
    lines.append(
        f"Case file `{case.path.name}`; aircraft `{case.aircraft}`; manoeuvre `{case.manoeuvre.kind}`; "
        f"window {case.window.start_s:g}-{case.window.end_s:g} s of {case.duration_s:g} s."
    )
    lines.append("")
    if result.problem:
        lines += [f"**{STATUS_WORDS[result.status]}:** {result.problem}", ""]
    if result.jsbsim is not None:
        lines += [f"- {trim_line(result)}"] + ([f"- {parameter_line(result)}"] if result.mode == "replay" else [])
        lines += [f"- {line}" for line in model_parameter_lines(result)]
        lines.append("")
    if result.flights:
        header, rows = table_rows(result)
        lines += [*_markdown_table(header, rows, "ll" + "r" * (len(header) - 2)), ""]
        notes = coordinated_turn_lines(result) + [f"{f.name}: {f.note}" for f in result.flights if f.note]
        lines += [f"- {note}" for note in notes]
        if notes:
            lines.append("")
        names = case_files(case)
        lines += [f"![{case.name} overlay]({names['overlay']})", ""]
        if len(result.flights) > 1:
            lines += [f"![{case.name} differences]({names['difference']})", ""]
        for model in case.fidelity:
            lines += [f"![{case.name}: {model} and JSBSim]({names[f'{model}-overlay']})", ""]
            lines += [f"![{case.name}: {model} - JSBSim]({names[f'{model}-difference']})", ""]
        logs = ", ".join(f"`{log_name(case, flight.name)}`" for flight in result.flights)
        lines += [f"Logs (open together in Foxglove to overlay): {logs}.", ""]
    if result.checks:
        lines += [f"Checks: {regression_summary(result)}.", ""]
        checks = check_lines(result)
        lines += [f"- {line}" for line in checks]
        if checks:
            lines.append("")
    return lines


def report_markdown(suite: SuiteResult, maps: Sequence[Path] = ()) -> str:
    """The whole Markdown report: summary table, then a section per case."""
    lines = [
        "# flightsim validation report",
        "",
        f"flightsim {__version__}, JSBSim {suite.jsbsim_version}; {len(suite.results)} case(s), "
        f"{suite.count('pass')} passed, {suite.count('fail')} failed, {suite.count('error')} error(s); "
        f"wall time {suite.wall_time_s:.2f} s.",
        "",
        f"Mode: {MODE_TEXT[suite.mode]}.",
        "",
        "Figures are defined in `validation/README.md`; differences are model minus JSBSim.",
        "",
    ]
    rows = [[r.case.name, STATUS_WORDS[r.status], f"{r.wall_time_s:.2f} s", r.problem or ""] for r in suite.results]
    lines += [*_markdown_table(["case", "status", "time", "problem"], rows, "llrl"), ""]
    if maps:
        lines += [
            "## Fidelity maps",
            "",
            "Relative error of each model against JSBSim over each grid (framed: beyond the limit).",
            "",
        ]
        lines += [f"![{path.stem}]({path.name})" for path in maps] + [""]
    for result in suite.results:
        lines += case_markdown(result)
    return "\n".join(lines).rstrip() + "\n"


def fidelity_limits(result: CaseResult) -> Mapping[str, Mapping[str, Tolerance]]:
    """The fidelity limits of the result's mode: the prediction's or the replay's."""
    return result.case.fidelity if result.mode == "prediction" else result.case.replay_fidelity


@dataclass(frozen=True)
class FidelityEntry:
    """One limited figure of one case: the JSBSim value, the model's, and the limit (SI)."""

    case: Case
    model: str
    figure: str
    jsbsim: float
    value: float
    tolerance: Tolerance

    @property
    def within(self) -> bool:
        """Whether ``|value - jsbsim|`` is within the limit's band (False for a figure not measured)."""
        return abs(self.value - self.jsbsim) <= self.tolerance.band(self.jsbsim)


def fidelity_entries(case: Case, figures: Mapping[str, Mapping[str, float]], mode: str) -> list[FidelityEntry]:
    """The fidelity entries of ``case`` from its flights' ``figures`` (a run's, or a reference file's)."""
    limits = case.fidelity if mode == "prediction" else case.replay_fidelity
    jsbsim = figures.get(JSBSIM_FLIGHT, {})
    return [
        FidelityEntry(
            case, model, figure, jsbsim.get(figure, math.nan), figures.get(model, {}).get(figure, math.nan), tolerance
        )
        for model, by_figure in limits.items()
        for figure, tolerance in by_figure.items()
    ]


def _span(values: Sequence[float], show: Callable[[float], str]) -> str:
    """``show`` of the one value, or ``LOWEST to HIGHEST`` of several (a case file's cases in one cell)."""
    return show(values[0]) if len(values) == 1 else f"{show(min(values))} to {show(max(values))}"


def _four_digits(value: float) -> str:
    """A value in a summary table: 4 significant digits (``885.1``, ``18.77``, ``20,910``); ``-`` if not finite."""
    return MISSING if not math.isfinite(value) else table_number(value, 4)


def fidelity_summary_markdown(entries: Sequence[FidelityEntry], *, per_case: bool = False) -> list[str]:
    """The README's table: per case file, model and limited figure, the largest error over its cases.

    A relative limit is shown with the relative error, an absolute one with the difference in the figure's
    display unit. Figures that could not be measured count as outside. ``per_case``: a row per case (a grid's
    point) instead of per case file.
    """
    groups: dict[tuple[str, str, str], list[FidelityEntry]] = {}
    for entry in entries:
        where = entry.case.name if per_case else entry.case.path.stem
        groups.setdefault((where, entry.model, entry.figure), []).append(entry)
    rows = []
    for (case_file, model, figure), group in groups.items():
        spec = FIGURES[figure]
        tolerance = group[0].tolerance
        if tolerance.relative and not tolerance.absolute:
            errors = [relative_difference(e.value, e.jsbsim) for e in group]
            worst = max(errors, key=lambda x: abs(x) if math.isfinite(x) else math.inf)
            shown = _percent(worst)
        else:
            errors = [spec.to_display(e.value - e.jsbsim) for e in group]
            worst = max(errors, key=lambda x: abs(x) if math.isfinite(x) else math.inf)
            shown = f"{_signed(worst)} {spec.display_unit}"
        span = _span([spec.to_display(e.jsbsim) for e in group], _four_digits)
        within = sum(e.within for e in group)
        rows.append(
            [
                case_file,
                model,
                spec.label,
                f"{span} {spec.display_unit}",
                shown,
                tolerance.describe(spec),
                f"{within} of {len(group)}",
            ]
        )
    header = ["case" if per_case else "case file", "model", "figure", "JSBSim", "largest error", "limit", "within"]
    return _markdown_table(header, rows, "lllrrrr")


def suite_fidelity_entries(suite: SuiteResult) -> list[FidelityEntry]:
    """The fidelity entries of every compared case of a run."""
    return [
        entry
        for result in suite.results
        if result.flights
        for entry in fidelity_entries(result.case, {f.name: f.figures for f in result.flights}, result.mode)
    ]


CaseFigures = tuple[Case, Mapping[str, Mapping[str, float]]]  # a case, its figures: flight -> figure -> value (SI)


def reference_fidelity_entries(cases: Sequence[CaseFigures], mode: str) -> list[FidelityEntry]:
    """The fidelity entries of cases' committed reference figures (what the READMEs' tables are rendered from)."""
    return [entry for case, figures in cases for entry in fidelity_entries(case, figures, mode)]


@dataclass(frozen=True)
class Relation:
    """A column of :func:`relations_markdown`: ``flight``'s ``figure`` relative to ``base_flight``'s ``base_figure``."""

    label: str
    flight: str
    figure: str
    base_flight: str
    base_figure: str

    def of(self, figures: Mapping[str, Mapping[str, float]]) -> float:
        """The relative difference in one case's ``figures`` (a fraction; NaN where a figure is missing)."""
        value = figures.get(self.flight, {}).get(self.figure, math.nan)
        return relative_difference(value, figures.get(self.base_flight, {}).get(self.base_figure, math.nan))


def relations_markdown(cases: Sequence[CaseFigures], relations: Sequence[Relation]) -> list[str]:
    """Per case file, its number of cases and each relation's relative difference over them (%, lowest to highest)."""
    groups: dict[str, list[Mapping[str, Mapping[str, float]]]] = {}
    for case, figures in cases:
        groups.setdefault(case.path.stem, []).append(figures)
    rows = [
        [case_file, str(len(group)), *(_span([r.of(figures) for figures in group], _percent) for r in relations)]
        for case_file, group in groups.items()
    ]
    return _markdown_table(
        ["case file", "cases", *(r.label for r in relations)], rows, "l" + "r" * (1 + len(relations))
    )


def _shown(figure: str, value_si: float) -> str:
    """A figure's value in its display unit, as the summary tables show it: ``885.1 ft/min``."""
    spec = FIGURES[figure]
    return f"{_four_digits(spec.to_display(value_si))} {spec.display_unit}"


def _altitude_change_words(change_m: float) -> str:
    """``gains 14 ft``, ``loses 6 ft``, or ``level`` (less than half a foot either way)."""
    feet = round(change_m / FT_TO_M)
    return "level" if feet == 0 else f"{'gains' if feet > 0 else 'loses'} {abs(feet)} ft"


def flight_summary(case: Case, figures: Mapping[str, float]) -> str:
    """One flight's steady figures in words: ``885.1 ft/min, gamma 6.497 deg``, ``6.351 deg/s, R 459.3 m, loses 6 ft``.

    A turn ends with the altitude changed over the whole flight; a turn whose heading never changed (the
    paper's models: a bank slides them sideways) says ``heading fixed`` instead of a radius, which a circle
    fitted to a slide is not. A flight without steady figures says that it ended before the window's end.
    """
    climb = case.manoeuvre.kind == "climb"
    rate = figures["climb_rate" if climb else "turn_rate"]
    if not math.isfinite(rate):
        return "ended before the window's end"
    if climb:
        return f"{_shown('climb_rate', rate)}, gamma {_shown('flight_path_angle', figures['flight_path_angle'])}"
    path = "heading fixed" if figures["heading_change"] == 0.0 else f"R {_shown('turn_radius', figures['turn_radius'])}"
    return f"{_shown('turn_rate', rate)}, {path}, {_altitude_change_words(figures['altitude_change'])}"


def flights_markdown(cases: Sequence[CaseFigures]) -> list[str]:
    """A row per case (its name and description), a column per flight: :func:`flight_summary`, ``-`` if not flown."""
    flights = list(dict.fromkeys(flight for case, _ in cases for flight in case.flights))
    rows = [
        [
            f"{case.name}: {case.description}",
            *(flight_summary(case, figures[flight]) if flight in figures else MISSING for flight in flights),
        ]
        for case, figures in cases
    ]
    return _markdown_table(["case", *(display_name(flight) for flight in flights)], rows, "l" * (1 + len(flights)))


def write_fidelity_table(path: Path, suite: SuiteResult) -> None:
    """``--table FILE``: the run's fidelity summary as a Markdown table (what the README shows)."""
    text = "\n".join(fidelity_summary_markdown(suite_fidelity_entries(suite))) + "\n"
    with atomic_output(path) as stream:
        stream.write(text.encode("utf-8"))


MAPPED_FIGURES = {"climb": ("climb_rate",), "level_turn": ("turn_rate", "turn_radius")}  # relative errors, mapped


def fidelity_map_name(case_file: str, model: str) -> str:
    """The file name of a grid's fidelity map of one model."""
    return f"{case_file}-{model}-fidelity-map.png"


def grid_groups(suite: SuiteResult) -> dict[Path, list[CaseResult]]:
    """The results of grid case files (two or more points), by case file, in the order they ran."""
    groups: dict[Path, list[CaseResult]] = {}
    for result in suite.results:
        if result.case.grid_point:
            groups.setdefault(result.case.path, []).append(result)
    return groups


def fidelity_map_panels(results: Sequence[CaseResult], model: str) -> tuple[list[ErrorMap], dict[str, Any]]:
    """The panels of a grid's fidelity map for ``model``: relative error (%) over the first two grid fields.

    Columns are the first field's values, rows the second's; every combination of the other fields is a panel
    of its own, for each mapped figure. A point that was not compared is NaN.
    """
    keys = [key for key, _ in results[0].case.grid_point]
    values = {key: list(dict.fromkeys(dict(r.case.grid_point)[key] for r in results)) for key in keys}
    columns, rows = values[keys[0]], (values[keys[1]] if len(keys) > 1 else [""])
    others = list(itertools.product(*[values[key] for key in keys[2:]]))
    manoeuvre = results[0].case.manoeuvre.kind
    panels = []
    for figure in MAPPED_FIGURES[manoeuvre]:
        limit = fidelity_limits(results[0]).get(model, {}).get(figure)
        for other in others:
            grid = np.full((len(rows), len(columns)), np.nan)
            for result in results:
                point = dict(result.case.grid_point)
                if tuple(point[key] for key in keys[2:]) != other or not result.flights:
                    continue
                flights = {f.name: f for f in result.flights}
                if model not in flights:
                    continue
                error = relative_difference(flights[model].figures[figure], flights[JSBSIM_FLIGHT].figures[figure])
                row = rows.index(point[keys[1]]) if len(keys) > 1 else 0
                grid[row, columns.index(point[keys[0]])] = 100.0 * error
            where = ", ".join(f"{key.rsplit('.', 1)[-1]} {value}" for key, value in zip(keys[2:], other, strict=True))
            title = FIGURES[figure].label + (f", {where}" if where else "")
            panels.append(ErrorMap(title, grid, 100.0 * limit.relative if limit else math.nan))
    axes = {
        "column_label": keys[0].rsplit(".", 1)[-1],
        "columns": columns,
        "row_label": keys[1].rsplit(".", 1)[-1] if len(keys) > 1 else "",
        "rows": rows,
    }
    return panels, axes


def write_fidelity_maps(directory: Path, suite: SuiteResult) -> list[Path]:
    """One fidelity map per grid case file and model flown: its error over the grid (framed beyond a limit)."""
    paths = []
    for case_path, results in grid_groups(suite).items():
        for model in results[0].case.models:
            if not any(model in {f.name for f in result.flights} for result in results):
                continue  # not flown in this mode (paper_gamma in a prediction)
            panels, axes = fidelity_map_panels(results, model)
            path = directory / fidelity_map_name(case_path.stem, model)
            title = f"{case_path.stem}: {model} against JSBSim ({suite.mode})"
            error_map_figure(path, title=title, panels=panels, **axes)
            paths.append(path)
    return paths


def write_report(directory: Path, suite: SuiteResult) -> Path:
    """``--report DIR``: ``report.md``, each case's figures and flights' logs, each grid's fidelity maps."""
    directory.mkdir(parents=True, exist_ok=True)
    for result in suite.results:
        write_figures(directory, result)
        write_logs(directory, result)
    maps = write_fidelity_maps(directory, suite)
    path = directory / REPORT_NAME
    with atomic_output(path) as stream:
        stream.write(report_markdown(suite, maps).encode("utf-8"))
    return path
