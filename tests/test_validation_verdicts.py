"""Validation verdicts, recomputed: a figure just inside a band passes, just outside fails, at the band passes.

Each band is recomputed here from the limit's parts (``absolute + relative * |target|``, the case files'
documented rule), never read from the code's flag, and compared with it; for fidelity limits (model against
JSBSim) and regression bands (a flight against the committed reference), relative, absolute and both, on
either side of the target, and on a figure that is itself a difference from JSBSim.
"""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest

from flightsim_cli.core.trajectory import COLUMN_NAMES, Trajectory
from flightsim_cli.validation.cases import JSBSIM_FLIGHT, RegressionBands, Tolerance
from flightsim_cli.validation.figures import FIGURES, figures_for
from flightsim_cli.validation.reference import Reference
from flightsim_cli.validation.runner import Check, FlightResult, fidelity_checks, regression_checks
from tests.test_validation_cases import GOOD, load_case, write

EMPTY = Trajectory({name: np.zeros(1) for name in COLUMN_NAMES})
LIMITS = {  # name: (figure, tolerance, the target's value in SI)
    "relative": ("climb_rate", Tolerance(relative=0.05), 4.5),
    "absolute": ("flight_path_angle", Tolerance(absolute=math.radians(0.5)), math.radians(6.5)),
    "both": ("mean_speed", Tolerance(absolute=0.2, relative=0.01), 39.0),
    "negative target": ("speed_change", Tolerance(absolute=0.05, relative=0.1), -0.8),
    "a difference from JSBSim": ("altitude_rms_difference", Tolerance(absolute=3.0), 0.0),
}
FACTORS = (-1.01, -0.99, -1.0, 0.0, 0.99, 1.0, 1.01)  # the difference from the target, in bands


def recomputed_band(tolerance: Tolerance, target: float) -> float:
    """The rule the case files document: absolute + relative * |target|."""
    return tolerance.absolute + tolerance.relative * abs(target)


def every_figure(**values: float) -> dict[str, float]:
    """Every figure of a climb, NaN (not measured) but those given."""
    return {spec.name: math.nan for spec in figures_for("climb")} | values


def flight(name: str, figures: dict[str, float]) -> FlightResult:
    return FlightResult(name, EMPTY, every_figure(**figures))


def expected(factor: float) -> bool:
    return abs(factor) <= 1.0


@pytest.mark.parametrize("limit", list(LIMITS))
@pytest.mark.parametrize("factor", FACTORS)
def test_a_fidelity_limit_just_inside_passes_and_just_outside_fails(limit: str, factor: float) -> None:
    figure, tolerance, target = LIMITS[limit]
    comparison = figure.endswith("_difference")
    jsbsim_value = math.nan if comparison else target
    # a difference figure is measured against 0: its value is the difference itself
    base = 0.0 if comparison else target
    value = base + factor * recomputed_band(tolerance, base)
    flights = [flight(JSBSIM_FLIGHT, {figure: jsbsim_value}), flight("point_mass", {figure: value})]
    (check,) = fidelity_checks({"point_mass": {figure: tolerance}}, flights)
    within = abs(value - base) <= recomputed_band(tolerance, base)
    if not math.isclose(abs(factor), 1.0):
        assert within == expected(factor)  # 0.99 and 1.01 are well away from rounding at the band's edge
    assert check.passed == within
    assert (check.value, check.target) == (value, base)


@pytest.mark.parametrize("limit", [name for name in LIMITS if not LIMITS[name][0].endswith("_difference")])
@pytest.mark.parametrize("factor", FACTORS)
def test_a_regression_band_just_inside_passes_and_just_outside_fails(limit: str, factor: float, tmp_path) -> None:
    figure, tolerance, target = LIMITS[limit]
    case = load_case(write(tmp_path, GOOD, "climb"))
    bands = RegressionBands(default=Tolerance(relative=1e-4), per_flight={"point_mass": {figure: tolerance}})
    case = dataclasses.replace(case, regression=bands)
    value = target + factor * recomputed_band(tolerance, target)
    reference = Reference(tmp_path / "r.json", {"point_mass": every_figure(**{figure: target})}, "1.3.3")
    checks = regression_checks(case, [flight("point_mass", {figure: value})], reference)
    check = next(c for c in checks if c.figure == figure)
    assert check.passed == (abs(value - target) <= recomputed_band(tolerance, target))
    if not math.isclose(abs(factor), 1.0):
        assert check.passed == expected(factor)


def test_a_figure_not_measured_fails_its_limit_and_a_model_not_flown_fails_with_its_reason() -> None:
    tolerance = Tolerance(relative=0.05)
    flights = [flight(JSBSIM_FLIGHT, {"climb_rate": 4.5}), flight("point_mass", {"climb_rate": math.nan})]
    limits = {"point_mass": {"climb_rate": tolerance}, "paper": {"climb_rate": tolerance}}
    checks = fidelity_checks(limits, flights, {"paper": "no trim at the case's start: stall"})
    assert [(c.flight, c.passed) for c in checks] == [("point_mass", False), ("paper", False)]
    assert checks[1].note == "not flown: no trim at the case's start: stall"
    assert "not flown: no trim" in checks[1].describe()


def test_regression_of_an_unmeasured_figure_passes_only_against_an_unmeasured_reference(tmp_path) -> None:
    case = load_case(write(tmp_path, GOOD, "climb"))
    reference = Reference(tmp_path / "r.json", {"point_mass": every_figure()}, "1.3.3")
    same = regression_checks(case, [flight("point_mass", {"climb_rate": math.nan})], reference)
    changed = regression_checks(case, [flight("point_mass", {"climb_rate": 4.5})], reference)
    assert next(c for c in same if c.figure == "climb_rate").passed
    assert not next(c for c in changed if c.figure == "climb_rate").passed


READ_BESIDE_BAND = {  # name: (figure, tolerance, the target in SI, how the line writes the difference and band)
    "relative": (
        "climb_rate",
        Tolerance(relative=0.05),
        4.5,
        r"\((?P<figure>[-+][0-9.e+-]+)%\), allowed (?P<band>[0-9.e+-]+)% -> (?P<verdict>within|OUTSIDE)$",
    ),
    "absolute": (
        "flight_path_angle",
        Tolerance(absolute=math.radians(0.5)),
        math.radians(6.5),
        r"difference (?P<figure>[-0-9.e+]+) deg \([^)]*\), allowed (?P<band>[0-9.e+-]+) deg -> "
        r"(?P<verdict>within|OUTSIDE)$",
    ),
}
NEAR_THE_EDGE = (-1.0000001, -0.9999999, 0.9999999, 1.0000001, 1.0 + 1e-12, 1.0 - 1e-12)  # in bands


@pytest.mark.parametrize("limit", list(READ_BESIDE_BAND))
@pytest.mark.parametrize("factor", NEAR_THE_EDGE)
def test_a_verdict_line_reads_a_figure_near_its_band_on_the_side_it_is(limit: str, factor: float) -> None:
    figure, tolerance, target, pattern = READ_BESIDE_BAND[limit]
    value = target + factor * recomputed_band(tolerance, target)
    within = abs(value - target) <= recomputed_band(tolerance, target)
    line = Check("fidelity", "point_mass", figure, value, target, tolerance, within).describe()
    shown = re.search(pattern, line)
    assert shown is not None, line
    assert shown["verdict"] == ("within" if within else "OUTSIDE")
    # as read: a figure past its band reads larger than it, one inside reads no larger (never equal to it)
    assert (abs(float(shown["figure"])) > float(shown["band"])) == (not within), line
    assert abs(float(shown["figure"])) != float(shown["band"]), line


def test_a_figure_just_past_a_relative_band_reads_past_it() -> None:
    tolerance = Tolerance(relative=0.05)
    line = Check("fidelity", "point_mass", "climb_rate", 4.5 * 1.0500001, 4.5, tolerance, False).describe()
    assert line == (
        "fidelity point_mass climb_rate: 930.118 ft/min against JSBSim 885.827 ft/min, difference 44.2914 ft/min "
        "(+5.00001%), allowed 5% -> OUTSIDE"
    )


def test_a_figure_well_away_from_its_band_keeps_its_usual_figures() -> None:
    tolerance = Tolerance(absolute=math.radians(0.5))
    target = math.radians(6.5)
    line = Check("fidelity", "point_mass", "flight_path_angle", target + math.radians(0.75), target, tolerance, False)
    assert line.describe().endswith("difference 0.75 deg (+11.5%), allowed 0.5 deg -> OUTSIDE")


# An 8-s c172p climb (window 3-8 s) found by fuzzing: JSBSim's and the point-mass model's rates of climb (m/s),
# 171.83031579 ft/min apart (+21.0871431612%); each band below is within a hair of that difference.
FUZZED_CLIMB_RATES = (4.1394796703453975, 5.012377674561731)
FUZZED_LIMITS = {  # a fidelity limit as a case file writes it: the parts its line writes as given ("" for none)
    "171.8303 ft/min": "",
    "{absolute: 0.87289800421633 m/s}": "",
    "{absolute: 171.749 ft/min, relative: 0.01%}": "171.749 ft/min + 0.01% ",
    "{absolute: 171.7488 ft/min, relative: 0.01%}": "171.7488 ft/min + 0.01% ",
    "21.08714316124419%": "",
}
VERDICT_LINE = re.compile(
    r"difference (?P<difference>[-+0-9.e]+) ft/min \((?P<percentage>[-+0-9.e]+)%\), "
    r"allowed (?P<band>.+) -> (?P<verdict>within|OUTSIDE)$"
)


def at_the_edge(target: float, band: float, where: str) -> float:
    """The value of the model: the fuzzed one, or the float just inside (or just outside) ``band`` of ``target``."""
    if where == "fuzzed":
        return FUZZED_CLIMB_RATES[1]
    value = target + band
    while abs(value - target) > band:
        value = math.nextafter(value, -math.inf)
    while abs(math.nextafter(value, math.inf) - target) <= band:
        value = math.nextafter(value, math.inf)
    return value if where == "just inside" else math.nextafter(value, math.inf)


@pytest.mark.parametrize("limit", list(FUZZED_LIMITS))
@pytest.mark.parametrize("where", ["fuzzed", "just inside", "just outside"])
def test_a_difference_and_its_band_read_on_the_side_the_verdict_puts_them(tmp_path, limit: str, where: str) -> None:
    case = load_case(write(tmp_path, GOOD + f"fidelity:\n  paper: {{climb_rate: {limit}}}\n"))
    tolerance = case.fidelity["paper"]["climb_rate"]
    target = FUZZED_CLIMB_RATES[0]
    band = recomputed_band(tolerance, target)
    value = at_the_edge(target, band, where)
    within = abs(value - target) <= band
    assert within == (where == "just inside" or (where == "fuzzed" and "171.749 " in limit))
    flights = [flight(JSBSIM_FLIGHT, {"climb_rate": target}), flight("paper", {"climb_rate": value})]
    (check,) = fidelity_checks({"paper": {"climb_rate": tolerance}}, flights)
    line = check.describe()
    shown = VERDICT_LINE.search(line)
    assert shown is not None, line
    assert shown["verdict"] == ("within" if within else "OUTSIDE"), line
    factor = FIGURES["climb_rate"].display_factor  # ft/min in m/s
    if tolerance.absolute:  # the difference is read against the band's total, in ft/min
        parts, total = FUZZED_LIMITS[limit], re.fullmatch(r"(?:.*\()?([0-9.e+-]+) ft/min\)?", shown["band"])
        assert total is not None, line
        assert shown["band"].startswith(f"{parts}(" if parts else total[1]), line
        figure, figure_shown = abs(value - target) / factor, abs(float(shown["difference"]))
        band_true, band_shown = band / factor, float(total[1])
    else:  # the percentage is read against the band's
        assert shown["band"].endswith("%"), line
        figure, figure_shown = 100.0 * abs(value - target) / abs(target), abs(float(shown["percentage"]))
        band_true, band_shown = 100.0 * tolerance.relative, float(shown["band"][:-1])
    if abs(value - target) == band:  # at the band: both written the same
        assert figure_shown == band_shown, line
        return
    # each figure as written, against the other as written and as it is, reads on the verdict's side, not on it
    for a, b in ((figure_shown, band_shown), (figure_shown, band_true), (figure, band_shown)):
        assert (a > b) == (not within), line
        assert a != b, line
