"""``flightsim calibrate``: one calibration over an envelope of altitudes and weights, with a thrust table.

* The envelope fit recovers a synthetic aircraft (the point-mass model trimmed by
  :func:`flightsim_cli.core.point_mass_model.trim` at several ISA altitudes and masses) to rounding, and tells
  a lift-limited slowest trim from a thrust-limited one.
* A synthetic thrust function sampled on a grid is the table exactly at the grid points and linear between;
  where it falls with the throttle the table is its running maximum.
* JSBSim's c172p: the table gives back JSBSim's trim throttle and thrust within measured bounds, and the
  written preset loads and equals what was computed (the shipped presets: ``test_presets.py``).
* The command: its output, its one-line errors and exit codes.
"""

from __future__ import annotations

import dataclasses
import math
import re
import shlex
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from flightsim_cli.core.atmosphere import StandardAtmosphere
from flightsim_cli.core.conversions import FT_TO_M, KT_TO_MPS, LB_TO_KG
from flightsim_cli.core.gravity import ConstantGravity
from flightsim_cli.core.point_mass_model import PointMassModel, trim
from flightsim_cli.core.vehicle import Aircraft, LiftDragPolar, World
from flightsim_cli.scenario import load_scenario
from flightsim_cli.units import parse_quantity
from flightsim_cli.validation import calibration_report
from flightsim_cli.validation.calibration import STALL_SPEED_RESOLUTION_MPS, CalibrationError, TrimFn, TrimSample
from flightsim_cli.validation.calibration_report import preset_yaml
from flightsim_cli.validation.envelope import (
    LIFT_LIMIT,
    THRUST_LIMIT,
    EnvelopeCalibration,
    FlightCondition,
    calibrate_envelope,
    condition_residuals,
)
from flightsim_cli.validation.jsbsim_calibration import (
    AircraftCalibration,
    Envelope,
    Reference,
    table_altitudes_m,
)
from flightsim_cli.validation.thrust import (
    ThrustGrid,
    check_trims,
    monotone_envelope,
    sample_thrust,
    throttle_axis,
)
from tests.conftest import describe, invoke

POLAR = LiftDragPolar.from_zero_lift_angle(5.2, math.radians(-2.5), 1.45, 0.028, 0.06)
ISA = StandardAtmosphere()
ALTITUDES_M = (300.0, 1500.0, 3000.0)
MASSES_KG = (900.0, 1100.0)
SPEEDS_MPS = tuple(float(v) for v in range(40, 81, 5))
CONDITIONS = tuple(FlightCondition(h, m) for h in ALTITUDES_M for m in MASSES_KG)


def synthetic_trim_for(condition: FlightCondition, thrust_limit_mps: float = 0.0) -> TrimFn:
    """The point-mass model's straight trims at ``condition`` (true airspeed, ISA): exactly on POLAR.

    Below ``thrust_limit_mps`` the trim fails as JSBSim's does when the engine cannot balance the drag.
    """
    plane = Aircraft("synthetic", condition.weight_kg, 16.0, 0.4, 0.04, 16.0, POLAR)
    model = PointMassModel(plane, World(ConstantGravity(9.80665), ISA))

    def trim_at(airspeed_mps: float) -> TrimSample:
        if airspeed_mps < thrust_limit_mps:
            raise ValueError("JSBSim's straight and level trim failed (JSBSim: udot doesn't appear to be trimmable)")
        steady = trim(model, airspeed_mps, condition.altitude_m)
        density = float(ISA.density_kgpm3(condition.altitude_m))
        thrust_fraction = steady.thrust_n / 4000.0  # a synthetic throttle: 4000 N at full throttle
        return TrimSample(
            airspeed_mps,
            steady.alpha_rad,
            steady.lift_coefficient,
            steady.drag_coefficient,
            plane.mass_kg,
            plane.wing_area_m2,
            steady.thrust_n,
            airspeed_mps,
            density,
            thrust_fraction,
        )

    return trim_at


def synthetic_envelope(trim_for: Callable[[FlightCondition], TrimFn] = synthetic_trim_for) -> EnvelopeCalibration:
    reference = synthetic_trim_for(CONDITIONS[0])(50.0)
    return calibrate_envelope("synthetic", trim_for, CONDITIONS, SPEEDS_MPS, reference, CONDITIONS[0])


def test_the_envelope_fit_recovers_a_synthetic_aircraft() -> None:
    fit = synthetic_envelope()
    assert len(fit.sweeps) == 6
    assert len(fit.samples) == sum(len(s.samples) for s in fit.sweeps) > 30
    assert fit.lift_slope_per_rad == pytest.approx(POLAR.lift_slope_per_rad, rel=1e-9)
    assert fit.zero_lift_angle_rad == pytest.approx(POLAR.zero_lift_angle_rad, rel=1e-9)
    assert fit.zero_lift_drag_coefficient == pytest.approx(POLAR.zero_lift_drag_coefficient, rel=1e-9)
    assert fit.induced_drag_factor == pytest.approx(POLAR.induced_drag_factor, rel=1e-9)
    for r in condition_residuals(fit):
        assert abs(r.lift) < 1e-12
        assert abs(r.drag) < 1e-12
    # Every slowest trim is at the stall (lift-limited); C_L ~ 1/V^2 there, found within the bisection's dV.
    assert all(s.slowest_limit == LIFT_LIMIT for s in fit.sweeps)
    assert not fit.max_lift_is_lower_bound
    slowest = fit.max_lift_sweep.slowest
    assert slowest is not None
    assert fit.max_lift_coefficient == min(s.slowest.lift_coefficient for s in fit.sweeps)  # type: ignore[union-attr]
    bound = 2.0 * STALL_SPEED_RESOLUTION_MPS / slowest.airspeed_mps
    assert fit.max_lift_coefficient <= POLAR.max_lift_coefficient + 1e-12
    assert fit.max_lift_coefficient == pytest.approx(POLAR.max_lift_coefficient, rel=bound)
    assert fit.reference.airspeed_mps == 50.0


def test_a_thrust_limited_slowest_trim_does_not_set_the_stall_limit() -> None:
    heavy_low = CONDITIONS[1]  # 300 m, 1100 kg: its engine "cannot" fly slower than 50 m/s

    def trim_for(condition: FlightCondition) -> TrimFn:
        return synthetic_trim_for(condition, 50.0 if condition == heavy_low else 0.0)

    fit = synthetic_envelope(trim_for)
    limits = {s.condition: s.slowest_limit for s in fit.sweeps}
    assert limits[heavy_low] == THRUST_LIMIT
    assert [c for c, limit in limits.items() if limit == LIFT_LIMIT] == [c for c in CONDITIONS if c != heavy_low]
    thrust_limited = next(s for s in fit.sweeps if s.condition == heavy_low).slowest
    assert thrust_limited is not None
    assert thrust_limited.lift_coefficient < fit.max_lift_coefficient  # lower, but not taken
    assert fit.max_lift_coefficient == pytest.approx(POLAR.max_lift_coefficient, rel=0.02)

    everywhere = synthetic_envelope(lambda condition: synthetic_trim_for(condition, 50.0))
    assert everywhere.max_lift_is_lower_bound
    assert everywhere.max_lift_coefficient == max(s.slowest.lift_coefficient for s in everywhere.sweeps)  # type: ignore[union-attr]


def test_too_few_trims_is_a_calibration_error() -> None:
    with pytest.raises(CalibrationError, match="only 0 of the 54 straight-and-level trims succeeded"):
        synthetic_envelope(lambda condition: synthetic_trim_for(condition, 1000.0))


# --- the thrust table ---------------------------------------------------------------------------------------

GRID = ThrustGrid(throttle_axis(0.25), (0.0, 20.0, 40.0, 60.0), (0.0, 2000.0, 4000.0))


def bilinear_thrust(throttle: float, airspeed_mps: float, altitude_m: float) -> float:
    """Trilinear in (throttle, speed, density): what trilinear interpolation reproduces everywhere."""
    rho = float(ISA.density_kgpm3(altitude_m))
    return 3000.0 * throttle * (1.0 - airspeed_mps / 150.0) * (rho / 1.225) + 40.0 * (1.0 - airspeed_mps / 50.0)


def curved_thrust(throttle: float, airspeed_mps: float, altitude_m: float) -> float:
    """Not linear in any axis (a propeller-like lapse with speed, a throttle curve, density to a power)."""
    rho = float(ISA.density_kgpm3(altitude_m))
    return 2500.0 * throttle**1.7 * math.exp(-airspeed_mps / 70.0) * (rho / 1.225) ** 1.2 + 20.0


def test_a_sampled_thrust_is_the_table_at_the_grid_points_and_linear_between() -> None:
    sampled = sample_thrust(curved_thrust, lambda h: float(ISA.density_kgpm3(h)), GRID)
    table = sampled.table
    assert sampled.raised == ()
    assert table.density_kgpm3 == tuple(float(ISA.density_kgpm3(h)) for h in reversed(GRID.altitude_m))
    for t in GRID.throttle:
        for v in GRID.airspeed_mps:
            for h in GRID.altitude_m:
                rho = float(ISA.density_kgpm3(h))
                assert table.thrust(t, v, rho) == round(curved_thrust(t, v, h), 2)  # exactly, to the 0.01 N kept
    # halfway between two grid points along each axis: the mean of the two
    t0, t1, v0, v1, h0 = GRID.throttle[1], GRID.throttle[2], GRID.airspeed_mps[1], GRID.airspeed_mps[2], 2000.0
    rho0, rho1 = float(ISA.density_kgpm3(4000.0)), float(ISA.density_kgpm3(2000.0))
    rho_h0 = float(ISA.density_kgpm3(h0))
    mean = 0.5 * (table.thrust(t0, v0, rho_h0) + table.thrust(t1, v0, rho_h0))
    assert table.thrust(0.5 * (t0 + t1), v0, rho_h0) == pytest.approx(mean, rel=1e-12)
    mean = 0.5 * (table.thrust(t0, v0, rho_h0) + table.thrust(t0, v1, rho_h0))
    assert table.thrust(t0, 0.5 * (v0 + v1), rho_h0) == pytest.approx(mean, rel=1e-12)
    mean = 0.5 * (table.thrust(t1, v1, rho0) + table.thrust(t1, v1, rho1))
    assert table.thrust(t1, v1, 0.5 * (rho0 + rho1)) == pytest.approx(mean, rel=1e-12)
    # the edges are held
    assert table.thrust(1.0, 100.0, 0.5) == table.thrust(1.0, 60.0, table.density_kgpm3[0])


def test_a_thrust_linear_in_each_axis_is_reproduced_everywhere_in_the_grid() -> None:
    table = sample_thrust(bilinear_thrust, lambda h: float(ISA.density_kgpm3(h)), GRID).table
    rng = np.random.default_rng(3)
    for t, v, h in zip(rng.uniform(0, 1, 50), rng.uniform(0, 60, 50), rng.uniform(0, 4000, 50), strict=True):
        rho = float(ISA.density_kgpm3(h))
        # the density axis is linear between its points, so compare at the density, not the altitude
        expected = 3000.0 * t * (1.0 - v / 150.0) * (rho / 1.225) + 40.0 * (1.0 - v / 50.0)
        assert table.thrust(t, v, rho) == pytest.approx(expected, abs=0.01)  # the samples are kept to 0.01 N
        assert table.throttle_for(expected, v, rho) == pytest.approx(t, abs=1e-5)


def test_thrust_that_falls_with_the_throttle_is_held_at_its_running_maximum() -> None:
    def windmilling(throttle: float, airspeed_mps: float, altitude_m: float) -> float:
        dip = -300.0 * throttle if throttle <= 0.5 and airspeed_mps >= 40.0 else 0.0
        return curved_thrust(throttle, airspeed_mps, altitude_m) + dip

    sampled = sample_thrust(windmilling, lambda h: float(ISA.density_kgpm3(h)), GRID)
    expected = monotone_envelope(sampled.sampled_n)
    assert np.array_equal(expected, np.maximum.accumulate(sampled.sampled_n, axis=0))
    assert np.array_equal(np.array(sampled.table.thrust_n), expected[:, :, ::-1])
    raised = {(p.throttle, p.airspeed_mps, p.altitude_m) for p in sampled.raised}
    falling = {
        (GRID.throttle[i], GRID.airspeed_mps[j], GRID.altitude_m[k])
        for i, j, k in zip(*np.nonzero(expected > sampled.sampled_n), strict=True)
    }
    assert raised == falling
    assert raised  # the dip is there ...
    assert all(p.airspeed_mps >= 40.0 and 0.0 < p.throttle <= 0.5 for p in sampled.raised)  # ... and only there
    for p in sampled.raised:  # each holds the largest thrust of a lower throttle
        lower = [round(windmilling(t, p.airspeed_mps, p.altitude_m), 2) for t in GRID.throttle if t <= p.throttle]
        assert p.table_n == max(lower) > p.sampled_n


# --- a preset written and read back -------------------------------------------------------------------------


def synthetic_calibration() -> AircraftCalibration:
    fit = synthetic_envelope()
    grid = ThrustGrid(throttle_axis(0.25), (0.0, 30.0, 60.0, 90.0), (0.0, 1500.0, 3000.0, 4500.0))
    thrust = sample_thrust(curved_thrust, lambda h: float(ISA.density_kgpm3(h)), grid)
    envelope = Envelope(ALTITUDES_M, MASSES_KG, "payload", SPEEDS_MPS, Reference(300.0, 900.0, 50.0, "true"))
    checks = tuple(check_trims(thrust.table, fit.sweeps))
    return AircraftCalibration("synthetic", envelope, fit, thrust, checks, 99, 1, "Synthetic-1", "test")


def write_preset(folder: Path, text: str, name: str) -> Path:
    (folder / "aircraft").mkdir(exist_ok=True)
    (folder / "aircraft" / f"{name}.yaml").write_text(text, encoding="utf-8")
    scenario = folder / f"uses-{name}.yaml"
    scenario.write_text(
        f"duration: 1 s\nmodel: point-mass\naircraft: {name}\ninitial: {{altitude: 100 m, speed: 50 m/s}}\n",
        encoding="utf-8",
    )
    return scenario


def test_a_written_preset_loads_and_round_trips(tmp_path: Path) -> None:
    result = synthetic_calibration()
    loaded = load_scenario(write_preset(tmp_path, preset_yaml(result, "Synthetic One"), "synthetic")).aircraft
    fit, ref = result.fit, result.fit.reference
    assert loaded.name == "Synthetic One"
    assert loaded.engine == result.thrust.table  # every axis value and thrust, exactly
    assert (loaded.mass_kg, loaded.wing_area_m2, loaded.frontal_area_m2) == (ref.mass_kg, ref.wing_area_m2, 16.0)
    assert (loaded.lift_coefficient, loaded.drag_coefficient) == (ref.lift_coefficient, ref.drag_coefficient)
    polar = loaded.polar
    assert polar is not None
    assert polar.lift_slope_per_rad == fit.lift_slope_per_rad
    assert polar.zero_lift_angle_rad == pytest.approx(fit.zero_lift_angle_rad, rel=1e-15)  # written in degrees
    assert polar.max_lift_coefficient == fit.max_lift_coefficient
    assert polar.zero_lift_drag_coefficient == fit.zero_lift_drag_coefficient
    assert polar.induced_drag_factor == fit.induced_drag_factor


# --- JSBSim's c172p -----------------------------------------------------------------------------------------


# Measured on JSBSim 1.3.3 (README, "Calibration from JSBSim"): the table's throttle for a trim's thrust is within
# 0.0040 of the trim's, its thrust at the trim's throttle within 0.92% (the throttle and speed interpolation
# across the c172p's thrust kink near 130 KTAS at 0.85 throttle). The bounds leave a little room for that.
C172P_THROTTLE_BOUND = 0.005
C172P_THRUST_BOUND = 0.01


def test_the_c172p_table_gives_back_jsbsims_trim_throttle_and_thrust(c172p_calibration: AircraftCalibration) -> None:
    assert len(c172p_calibration.checks) == len(c172p_calibration.fit.samples) > 100
    for check in c172p_calibration.checks:
        assert abs(check.throttle_difference) <= C172P_THROTTLE_BOUND, check
        assert abs(check.relative_thrust_difference) <= C172P_THRUST_BOUND, check
    # the table spans every trim: speeds beyond the fastest, densities around every trim's
    table = c172p_calibration.thrust.table
    assert max(c.sample.true_airspeed_mps for c in c172p_calibration.checks) < table.airspeed_mps[-1]
    assert all(
        table.density_kgpm3[0] < c.sample.density_kgpm3 < table.density_kgpm3[-1] for c in c172p_calibration.checks
    )


def test_the_c172p_envelope(c172p_calibration: AircraftCalibration) -> None:
    fit = c172p_calibration.fit
    assert 4.5 < fit.lift_slope_per_rad < 5.5  # per rad: a straight wing of aspect ratio 7.5
    assert 0.025 < fit.zero_lift_drag_coefficient < 0.035  # jsbsim-notes' fit over 70-120 KTAS at 3000 ft: 0.0295
    assert 0.07 < fit.induced_drag_factor < 0.10  # jsbsim-notes': 0.0855
    assert 1.3 < fit.max_lift_coefficient < 1.5
    limits = {
        (round(s.condition.altitude_m / FT_TO_M), round(s.condition.weight_kg / LB_TO_KG)): s.slowest_limit
        for s in fit.sweeps
    }
    assert limits.pop((7000, 2400)) == THRUST_LIMIT  # full throttle at its slowest trim
    assert set(limits.values()) == {LIFT_LIMIT}
    # the paper's fixed coefficients: the reference trim at 95 KTAS, 3000 ft, 1880 lb (jsbsim-notes.md)
    assert fit.reference.lift_coefficient == pytest.approx(0.384, abs=5e-4)
    assert fit.reference.drag_coefficient == pytest.approx(0.0414, abs=5e-5)
    # JSBSim's mass-slugs is weight / 32.174049; the exact g0 / ft is 32.1740486: 1.4e-8 apart
    assert fit.reference.mass_kg == pytest.approx(1880 * LB_TO_KG, rel=3e-8)
    assert fit.reference.true_airspeed_mps == pytest.approx(95 * KT_TO_MPS, rel=1e-6)


def test_the_c172p_preset_round_trips(c172p_calibration: AircraftCalibration, tmp_path: Path) -> None:
    loaded = load_scenario(write_preset(tmp_path, preset_yaml(c172p_calibration, "Cessna 172P"), "c172p")).aircraft
    assert loaded.engine == c172p_calibration.thrust.table
    assert loaded.lift_coefficient == c172p_calibration.fit.reference.lift_coefficient


# --- the command ----------------------------------------------------------------------------------------------

SMALL = ("--altitude", "3000 ft", "--weight", "1880 lb", "--speed", "80 kt", "--speed", "90 kt", "--speed", "100 kt")


NAME = 'Small: [x "q" *a'  # not plain YAML: was a traceback once the trims were done


def test_flightsim_calibrate_prints_the_fit_and_writes_a_preset(tmp_path: Path) -> None:
    out = tmp_path / "aircraft" / "small.yaml"
    out.parent.mkdir()
    result = invoke("calibrate", "c172p", *SMALL, "--table-speed-step", "20 kt", "--name", NAME, "-o", out)
    assert result.exit_code == 0, describe(result)
    for text in (
        "3000 ft, 1880 lb: 3 trims",
        "lift curve",
        "drag polar",
        "largest residuals",
        "stall limit",
        "reference trim 95 KTAS at 3000 ft, 1880 lb",
        "thrust table",
        "against JSBSim's 3 trims",
    ):
        assert text in result.stdout, text
    preset = out.read_text(encoding="utf-8")
    assert "`flightsim calibrate c172p --altitude '3000 ft' --weight '1880 lb' --loading payload --speed '80 kt'" in (
        preset.replace("\n#   ", " ")
    )
    loaded = load_scenario(write_preset(tmp_path, preset, "small")).aircraft
    assert loaded.name == NAME
    assert loaded.engine is not None
    assert loaded.engine.airspeed_mps[1] == pytest.approx(20 * KT_TO_MPS)


def header_command(preset: str) -> str:
    """The command in a preset's first comment paragraph, its lines joined with a space as a reader would."""
    paragraph = preset.split("\n#\n", 1)[0].splitlines()
    text = " ".join([paragraph[0].removeprefix("# "), *(line.removeprefix("#   ") for line in paragraph[1:])])
    found = re.search(r"`([^`]*)`", text)
    assert found is not None, paragraph
    return found[1]


def test_the_presets_command_unwrapped_reads_back_as_the_command(tmp_path: Path) -> None:
    # the header was wrapped at hyphens too: '--reference-' ending one line, 'weight' starting the next
    first, again = tmp_path / "first.yaml", tmp_path / "again.yaml"
    result = invoke("calibrate", "c172p", *SMALL, "--table-speed-step", "20 kt", "--name", "Small", "-o", first)
    assert result.exit_code == 0, describe(result)
    preset = first.read_text(encoding="utf-8")
    words = shlex.split(header_command(preset))
    table = words.index("--table-altitude")
    assert words[:table] == [
        *("flightsim", "calibrate", "c172p", "--altitude", "3000 ft", "--weight", "1880 lb", "--loading", "payload"),
        *("--speed", "80 kt", "--speed", "90 kt", "--speed", "100 kt", "--reference-altitude", "3000 ft"),
        *("--reference-weight", "1880 lb", "--reference-speed", "95 kt", "--reference-airspeed", "true"),
    ]
    assert words[-4:] == ["--table-speed-step", "20 kt", "--name", "Small"]
    # the default table altitudes, written out (so that the command gives this table after the defaults change),
    # each as text that reads back as the very float the table was sampled at
    given = words[table:-4]
    assert given[::2] == ["--table-altitude"] * (len(given) // 2)
    written = [parse_quantity(text, "length") for text in given[1::2]]
    assert written == list(table_altitudes_m((parse_quantity("3000 ft", "length"),)))
    assert preset.split("\n#\n", 1)[0].count("\n") >= 2  # the command does wrap
    rerun = invoke(*words[1:], "-o", again)  # the command read back calibrates the same preset
    assert rerun.exit_code == 0, describe(rerun)
    assert again.read_text(encoding="utf-8") == preset


def test_calibrate_stopped_after_its_trims_says_that_its_preset_was_not_written(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # it said only "error: interrupted" (the signal itself, in test_signals.py: during the trims)
    def interrupt(*_args: object) -> str:
        raise KeyboardInterrupt

    out = tmp_path / "small.yaml"
    out.write_text("# an earlier preset\n", encoding="utf-8")
    monkeypatch.setattr(calibration_report, "summary_text", interrupt)  # the calibration done, its results next
    result = invoke("calibrate", "c172p", *SMALL, "--table-speed-step", "20 kt", "-o", out)
    assert result.exit_code == 130, describe(result)
    assert result.stderr == (
        f"error: interrupted after the calibration; {out} was not written (an earlier file, if any, is kept)\n"
    )
    assert out.read_text(encoding="utf-8") == "# an earlier preset\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["small.yaml"]


@pytest.mark.parametrize(
    ("args", "code", "message"),
    [
        (("c172x-nope",), 2, "error: no JSBSim aircraft 'c172x-nope'; JSBSim ships: "),
        (("c172p", "--name", "a\nb"), 2, "error: --name 'a\\nb': holds a control character (a newline, a tab)"),
        (("c172p", "--name", " "), 2, "error: --name ' ': is empty"),
        (("f16",), 2, "error: f16 has no default envelope: give --altitude, --weight and --speed"),
        (
            ("c172p", "--speed", "80 kg", "--speed", "90 kt", "--speed", "1 kt"),
            2,
            "error: --speed: '80 kg' is not a speed",
        ),
        (
            ("c172p", "--speed", "80 kt", "--speed", "90 kt"),
            2,
            "error: --speed: a fit needs at least three speeds, got 2",
        ),
        (  # it read "got 2", as if two had been given
            ("c172p", "--speed", "70 kt", "--speed", "80 kt", "--speed", "80 kt"),
            2,
            "error: --speed: a fit needs at least three speeds, got 2 distinct of 3 given "
            "('80 kt' repeats an earlier one)\n",
        ),
        (
            ("c172p", "--speed", "80 kt", "--speed", "80 kt", "--speed", "80 kt"),
            2,
            "error: --speed: a fit needs at least three speeds, got 1 distinct of 3 given "
            "('80 kt', '80 kt' repeat an earlier one)\n",
        ),
        (("c172p", "--altitude", "-3 ft"), 2, "error: --altitude: must be positive, got '-3 ft'"),
        (  # a traceback: the table's default altitudes reached one spacing above, an infinite one
            ("c172p", "--altitude", "1e308 m"),
            2,
            "error: --altitude: must be at most 86 km, the top of the standard atmosphere, got '1e308 m'\n",
        ),
        (  # after the trims: "JSBSim's steady-state thrust is not finite at throttle 0, 0 KTAS, inf ft"
            ("c172p", "--table-altitude", "0 ft", "--table-altitude", "1e308 m"),
            2,
            "error: --table-altitude: must be at most 86 km, the top of the standard atmosphere, got '1e308 m'\n",
        ),
        (  # a traceback after every trim: "the density axis must be strictly increasing", one density at both
            ("c172p", "--table-altitude", "0 ft", "--table-altitude", "1e-300 ft"),
            2,
            "error: --table-altitude: '0 ft' and '1e-300 ft' are less than 1 ft apart: the table's densities there "
            "would be one\n",
        ),
        (
            ("c172p", "--reference-altitude", "86.001 km"),
            2,
            "error: --reference-altitude: must be at most 86 km, the top of the standard atmosphere, got '86.001 km'\n",
        ),
        (("c172p", "--set", "fcs/advance-cmd-norm"), 2, "error: --set: expected PROPERTY=VALUE with a number"),
        (("c172p", "--set", "fcs/no-such-thing=1"), 2, "JSBSim's c172p has no property 'fcs/no-such-thing'"),
        (("c172p", "--set", "a b=1"), 2, "JSBSim's c172p has no property 'a b'"),  # a traceback of JSBSim's
        (("c172p", "--set", "fcs/=1"), 2, "error: --set 'fcs/=1': 'fcs/' is not a property's name"),  # was set
        (("c172p", "--weight", "1000 lb"), 2, "cannot load 1000.0 lb by payload"),
        (
            ("c172p", "--reference-speed", "20 kt"),
            1,
            "error: c172p: no trim at the reference 20 KTAS, 3000 ft, 1880 lb",
        ),
        (
            ("c172p", "--altitude", "20000 ft", "--weight", "1880 lb"),
            1,
            "error: c172p: only 0 of the 15 straight-and-level trims succeeded (1 conditions x 15 speeds)",
        ),
    ],
)
def test_flightsim_calibrate_errors_are_one_line(args: tuple[str, ...], code: int, message: str) -> None:
    result = invoke("calibrate", *args)
    assert result.exit_code == code, describe(result)
    assert message in result.stderr, describe(result)
    assert len(result.stderr.strip().splitlines()) == 1, describe(result)
    assert result.stderr.startswith("error: ")


# --- the command's limits: estimated before any trim ------------------------------------------------------------

# SMALL with 20-kt table steps: 1 x (3 speeds + 9 in the stall search below 100 kt) + 1 = 13 trims at most (12 made);
# 41 throttles x 7 airspeeds (0-120 kt: 100 KCAS at 3000 ft is 104.6 KTAS) x 7 altitudes (0-6000 ft) = 2009 thrusts;
# memory 100 MB + 13 x 1 kB + 2009 x 100 B = 100,213,900 B
SMALL_TABLE = (*SMALL, "--table-speed-step", "20 kt")
SMALL_TRIMS, SMALL_MEMORY = 13, 100_213_900


def yaml_values(text: str) -> int:
    """The values (scalars, lists, mappings) of a YAML text, as flightsim's reader counts them."""
    import yaml

    def count(node: yaml.Node) -> int:
        if isinstance(node, yaml.ScalarNode):
            return 1
        if isinstance(node, yaml.SequenceNode):
            return 1 + sum(count(item) for item in node.value)
        return 1 + sum(count(key) + count(value) for key, value in node.value)

    return count(yaml.compose(text))


@pytest.fixture
def no_trims(monkeypatch: pytest.MonkeyPatch) -> None:
    """Make any calibration fail the test: a refusal must come before JSBSim trims anything."""
    from flightsim_cli.validation import jsbsim_calibration

    def refused(*_: object) -> None:
        pytest.fail("the calibration started")

    monkeypatch.setattr(jsbsim_calibration, "calibrate_aircraft", refused)


@pytest.mark.usefixtures("no_trims")
@pytest.mark.parametrize(
    ("options", "message"),
    [
        (
            ("--max-trims", str(SMALL_TRIMS - 1)),
            "error: c172p: the calibration would take 13 JSBSim trims (1 x (3 + 9) + 1: every speed at each altitude "
            "and weight, up to 9 more in the stall search below them, and the reference), more than the limit 12 "
            "(--max-trims)\n",
        ),
        (
            ("--max-memory", str(SMALL_MEMORY - 1)),
            "error: c172p: the calibration would need about 100.2139 MB of memory (13 trims at 1 kB, 2,009 "
            "steady-state thrusts at 100 B), more than the limit 100.213899 MB (--max-memory)\n",
        ),
        (
            tuple(item for k in range(250) for item in ("--table-altitude", f"{40 * k} ft")),
            "error: c172p: the thrust table would hold 123,000 steady-state thrusts (41 throttles x 12 airspeeds x "
            "250 altitudes), and its preset 123,880 values, more than the 100,000 that flightsim reads from a file: "
            "give fewer --table-altitude, or a larger --table-speed-step\n",
        ),
    ],
    ids=["trims", "memory", "a table no preset holds"],
)
def test_calibrate_refuses_past_its_limits_before_any_trim(
    tmp_path: Path, options: tuple[str, ...], message: str
) -> None:
    # calibrate had no limits: 100 altitudes x 100 weights were 230,000 trims (hours), 200 table altitudes a minute
    # of thrusts for a preset that no scenario could read ('the file expands to more than 100000 values')
    out = tmp_path / "small.yaml"
    out.write_text("an earlier preset\n", encoding="utf-8")
    envelope = SMALL_TABLE if "--table-altitude" not in options else SMALL  # the table's default speed step
    result = invoke("calibrate", "c172p", *envelope, *options, "-o", out)
    assert result.exit_code == 2, describe(result)
    assert result.stderr == message
    assert result.stdout == ""
    assert out.read_text(encoding="utf-8") == "an earlier preset\n"


def test_calibrate_runs_just_within_its_limits(tmp_path: Path) -> None:
    out = tmp_path / "small.yaml"
    limits = ("--max-trims", str(SMALL_TRIMS), "--max-memory", str(SMALL_MEMORY))
    result = invoke("calibrate", "c172p", *SMALL_TABLE, *limits, "-o", out)
    assert result.exit_code == 0, describe(result)
    assert "12 JSBSim trims (with the stall searches and the reference) and 2009 steady-state thrusts" in result.stdout
    assert yaml_values(out.read_text(encoding="utf-8")) <= 2_436  # the estimate: 2009 + 287 rows + 41 planes + ...


def test_the_preset_estimate_is_not_below_the_shipped_presets() -> None:
    from flightsim_cli.validation.jsbsim_calibration import ENVELOPES, estimate_calibration

    for name, envelope in ENVELOPES.items():
        estimate = estimate_calibration(envelope)
        text = (Path(__file__).parents[1] / "scenarios" / "aircraft" / f"{name}.yaml").read_text(encoding="utf-8")
        assert yaml_values(text) <= estimate.preset_values <= yaml_values(text) + 600, name  # c172p: 7523, 8025
        assert estimate.trims >= {"c172p": 208, "737": 241}[name]  # the trims the shipped presets took (README)


@pytest.mark.usefixtures("no_trims")
@pytest.mark.parametrize(
    ("speed", "memory", "thrusts", "airspeeds", "values"),
    [
        ("1e12 kt", "2.87e+04 TB", "287,287,000,000,287", "1,001,000,000,001", "329,329,000,000,462"),
        # past 2**53 in three figures, as a count of steps is: they were written in full, 303 digits
        ("1e300 kt", "2.87e+292 TB", "2.87e+302", "1e+300", "3.29e+302"),
    ],
)
def test_a_huge_speed_is_refused_from_the_count_of_its_table_airspeeds(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, speed: str, memory: str, thrusts: str, airspeeds: str, values: str
) -> None:
    # the estimate built the table's airspeed axis to count it: a tuple of 10**12 floats (a MemoryError's traceback)
    from flightsim_cli.validation import jsbsim_calibration

    def built(*_: object) -> None:
        pytest.fail("the estimate built the airspeed axis")

    monkeypatch.setattr(jsbsim_calibration, "speed_axis", built)
    out = tmp_path / "small.yaml"
    result = invoke("calibrate", "c172p", *SMALL, "--reference-speed", speed, "--table-speed-step", "1 kt", "-o", out)
    assert result.exit_code == 2, describe(result)
    assert result.stderr.splitlines() == [
        f"error: c172p: the calibration would need about {memory} of memory (13 trims at 1 kB, "
        f"{thrusts} steady-state thrusts at 100 B), more than the limit 500 MB (--max-memory)",
        f"error: c172p: the thrust table would hold {thrusts} steady-state thrusts (41 throttles x "
        f"{airspeeds} airspeeds x 7 altitudes), and its preset {values} values, more than the "
        "100,000 that flightsim reads from a file: give fewer --table-altitude, or a larger --table-speed-step",
    ]
    assert not out.exists()


def test_the_header_command_of_a_default_envelope_keeps_another_name_and_every_digit_of_a_setting() -> None:
    """``calibrate c172p --name Foo`` was recorded as ``flightsim calibrate c172p`` (no name), and a ``--set``
    value in six digits (0.1234567 as 0.123457): neither command gave its preset back."""
    from flightsim_cli.validation.calibration_report import command_line
    from flightsim_cli.validation.jsbsim_calibration import ENVELOPES

    default = ENVELOPES["c172p"]
    assert command_line("c172p", default, "Cessna 172P") == "flightsim calibrate c172p"
    assert command_line("c172p", default, "Foo") == "flightsim calibrate c172p --name Foo"
    settings = dataclasses.replace(default, settings={"fcs/mixture-cmd-norm": 0.1234567, "a/b": 0.0})
    words = shlex.split(command_line("c172p", settings, "Foo"))
    assert [words[i + 1] for i, word in enumerate(words) if word == "--set"] == [
        "fcs/mixture-cmd-norm=0.1234567",
        "a/b=0",
    ]
