"""`make measurements` (flightsim_cli/validation/measurements.py): the READMEs cite its labels; cheap checks only.

The whole command flies JSBSim for half a minute; these tests run none of its flights.
"""

from __future__ import annotations

import math
import re

import pytest

from flightsim_cli.core.conversions import FT_TO_M, KT_TO_MPS
from flightsim_cli.validation import measurements
from flightsim_cli.validation.measurements import (
    MEASUREMENTS,
    constant_density_overlift,
    kcas_with_latitude_first,
    kcas_with_latitude_last,
    labels,
    shipped_case,
)
from tests.conftest import REPO

READMES = ("README.md", "validation/README.md")
# A citation: `make measurements`: `part of a label`, `another` (a label's part may be wrapped over lines).
CITATION = re.compile(r"`make\s+measurements`:\s*((?:`[^`]+`(?:,\s*|\s+and\s+)?)+)")


def cited_labels(text: str) -> list[str]:
    """The label parts cited after `make measurements` in ``text``, their whitespace made single spaces."""
    return [" ".join(part.split()) for group in CITATION.findall(text) for part in re.findall(r"`([^`]+)`", group)]


def test_every_label_a_readme_cites_is_printed() -> None:
    printed = labels()
    for name in READMES:
        cited = cited_labels((REPO / name).read_text(encoding="utf-8"))
        assert cited, f"{name} cites no measurement"
        missing = [part for part in cited if not any(part in label for label in printed)]
        assert not missing, f"{name} cites labels that make measurements does not print: {missing}"


def test_the_citation_reader_takes_wrapped_lists() -> None:
    text = "(measured: `make\n  measurements`: `a b`, `c\n  d` and `e`), not `f`"
    assert cited_labels(text) == ["a b", "c d", "e"]


def test_labels_are_unique_and_every_format_formats_a_number() -> None:
    printed = labels()
    assert len(printed) == len(set(printed))
    for measurement in MEASUREMENTS:
        assert measurement.figures
        for figure in measurement.figures:
            assert figure.label == figure.label.strip()
            assert not figure.label.endswith(":")
            format(-1.25, figure.spec)


def test_make_measurements_runs_the_module() -> None:
    makefile = (REPO / "Makefile").read_text(encoding="utf-8")
    assert "\nmeasurements: $(STAMP)\n\t$(BIN)/python -m flightsim_cli.validation.measurements\n" in makefile
    assert measurements.__name__ == "flightsim_cli.validation.measurements"


def test_the_constant_density_overlift_is_the_troposphere_closed_form() -> None:
    # 1976 standard troposphere: rho / rho0 = (T / T0)^(g0 M / (R* L) - 1), T = T0 - L h (h geopotential).
    def density_ratio(altitude_m: float) -> float:
        radius, lapse, t0 = 6356766.0, 0.0065, 288.15
        exponent = 9.80665 * 0.0289644 / (8.31432 * lapse) - 1.0
        geopotential = radius * altitude_m / (radius + altitude_m)
        return (1.0 - lapse * geopotential / t0) ** exponent

    start, end = 10000.0 * FT_TO_M, 14763.0 * FT_TO_M
    expected = density_ratio(start) / density_ratio(end) - 1.0
    assert constant_density_overlift(start, end) == pytest.approx(expected, rel=1e-9)
    assert constant_density_overlift(start, start) == 0.0


def test_jsbsim_takes_the_airspeed_only_when_the_latitude_comes_first() -> None:
    """JSBSim's start order (jsbsim_flight.set_start): two JSBSim instances, no flight."""
    start = shipped_case("c172p-turn-30").start
    kcas = start.airspeed_mps / KT_TO_MPS
    assert kcas_with_latitude_first(start) == pytest.approx(kcas, abs=1e-6)
    assert not math.isclose(kcas_with_latitude_last(start), kcas, abs_tol=1.0)
