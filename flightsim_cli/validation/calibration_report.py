"""What ``flightsim calibrate`` prints and writes: the terminal summary and the aircraft preset (YAML).

Both say the same things: where the aircraft was trimmed, the fits and their largest residuals per
condition, the stall limit and where it comes from, the reference trim, the thrust table's grid, where it
departs from JSBSim's samples, and how well it gives back JSBSim's thrust at the trims. The summary lists
every trim too. Display units are JSBSim's (ft, lb, kt); the preset's fields are SI numbers.
"""

from __future__ import annotations

import json
import math
import shlex
import textwrap
from collections.abc import Iterable, Sequence
from itertools import pairwise

import yaml

from flightsim_cli.core.conversions import DEG_TO_RAD, FT_TO_M, KT_TO_MPS, LB_TO_KG
from flightsim_cli.units import Kind, parse_quantity
from flightsim_cli.validation.envelope import (
    EnvelopeCalibration,
    Sweep,
    condition_residuals,
    largest_residuals,
)
from flightsim_cli.validation.jsbsim_calibration import (
    ENVELOPES,
    PRESET_NAMES,
    AircraftCalibration,
    Envelope,
    describe_condition,
    describe_speed,
)
from flightsim_cli.validation.thrust import SampledThrust, ThrustGrid, TrimThrustCheck

WIDTH = 116  # characters of a wrapped comment line in the preset


def _kt(speed_mps: float) -> str:
    return f"{speed_mps / KT_TO_MPS:g}"


def _list(values: Iterable[str]) -> str:
    return ", ".join(values)


def _sweep_speeds(envelope: Envelope) -> str:
    """``60-130 KCAS every 5 kt`` for an even sweep, else the list."""
    speeds = sorted(envelope.speeds_mps)
    steps = {round((b - a) / KT_TO_MPS, 6) for a, b in pairwise(speeds)}
    if len(speeds) > 2 and len(steps) == 1:
        return f"{_kt(speeds[0])}-{_kt(speeds[-1])} KCAS every {steps.pop():g} kt"
    return f"{_list(_kt(v) for v in speeds)} KCAS"


def _number(value: float) -> str:
    """``value`` in six digits where they read back as the same float, else with every digit (``0.1234567``)."""
    short = f"{value:g}"
    return short if float(short) == value else repr(value)


def _exact(value: float, kind: Kind, factor: float, unit: str, si_unit: str) -> str:
    """``value`` (SI) as text that reads back as the same float.

    In ``unit`` (``factor`` SI per unit) where its six digits do, else in the SI unit with every digit (a
    table altitude a third of a spacing up).
    """
    short = f"{value / factor:g} {unit}"
    return short if parse_quantity(short, kind) == value else f"{value!r} {si_unit}"


def command_line(aircraft: str, envelope: Envelope, name: str, grid: ThrustGrid | None = None) -> str:
    """The ``flightsim calibrate`` command that calibrates ``aircraft`` over ``envelope`` again.

    ``grid``: the thrust table's grid the calibration used. Its altitudes and speed step are written out where
    the envelope left them to the defaults (:func:`~flightsim_cli.validation.jsbsim_calibration.table_grid`),
    so that the command gives the same table after the defaults change (an aircraft's default envelope is its
    name alone: a test keeps the c172p's preset what ``flightsim calibrate c172p`` computes).
    """
    words = ["flightsim", "calibrate", aircraft]
    if envelope == ENVELOPES.get(aircraft):  # its default name is not written (c172p: Cessna 172P), another is
        return shlex.join(words + ([] if name == PRESET_NAMES.get(aircraft) else ["--name", name]))
    ref = envelope.reference
    words += [w for h in envelope.altitudes_m for w in ("--altitude", f"{h / FT_TO_M:g} ft")]
    words += [w for m in envelope.weights_kg for w in ("--weight", f"{m / LB_TO_KG:g} lb")]
    words += ["--loading", envelope.loading]
    words += [w for v in envelope.speeds_mps for w in ("--speed", f"{_kt(v)} kt")]
    words += ["--reference-altitude", f"{ref.altitude_m / FT_TO_M:g} ft"]
    words += ["--reference-weight", f"{ref.weight_kg / LB_TO_KG:g} lb"]
    words += ["--reference-speed", f"{_kt(ref.airspeed_mps)} kt", "--reference-airspeed", ref.airspeed_kind]
    words += [w for key, value in envelope.settings.items() for w in ("--set", f"{key}={_number(value)}")]
    altitudes = envelope.table_altitudes_m or (grid.altitude_m if grid is not None else ())
    words += [w for h in altitudes for w in ("--table-altitude", _exact(h, "length", FT_TO_M, "ft", "m"))]
    step = envelope.table_speed_step_mps or (grid.airspeed_mps[1] if grid is not None else None)
    if step:
        words += ["--table-speed-step", _exact(step, "speed", KT_TO_MPS, "kt", "m/s")]
    words += ["--name", name]
    return shlex.join(words)


# --- the pieces both texts share ------------------------------------------------------------------------------


def where_trimmed(result: AircraftCalibration) -> str:
    """How many trims where: altitudes x weights, loading, speeds, settings."""
    env, fit = result.envelope, result.fit
    settings = (
        f"; JSBSim properties set: {_list(f'{k} = {v:g}' for k, v in env.settings.items())}" if env.settings else ""
    )
    return (
        f"{len(fit.samples)} straight-and-level trims at {_list(f'{h / FT_TO_M:g}' for h in env.altitudes_m)} ft x "
        f"{_list(f'{m / LB_TO_KG:g}' for m in env.weights_kg)} lb (weight by {env.loading}), "
        f"{_sweep_speeds(env)} where they trim{settings}"
    )


def fit_lines(fit: EnvelopeCalibration) -> list[str]:
    """The lift curve and the drag polar."""
    return [
        f"lift curve  C_L = a (alpha - alpha_0), a = {fit.lift_slope_per_rad:.4f} /rad, "
        f"alpha_0 = {math.degrees(fit.zero_lift_angle_rad):.3f} deg",
        f"drag polar  C_D = C_D0 + k C_L^2, C_D0 = {fit.zero_lift_drag_coefficient:.5f}, "
        f"k = {fit.induced_drag_factor:.5f}",
    ]


def residual_lines(fit: EnvelopeCalibration) -> list[str]:
    """The largest residuals of each condition (signed, where), and of all trims."""
    lines = [
        f"{'condition':<19} {'trims':>5}  {'C_L - fit':>18}  {'C_D - fit':>19}  {'(C_D - fit) / C_D':>18}",
    ]
    for r in condition_residuals(fit):
        lines.append(
            f"{describe_condition(r.sweep.condition):<19} {len(r.sweep.samples):>5}  "
            f"{r.lift:+8.4f} at {_kt(r.lift_at.airspeed_mps):>3} KCAS  "
            f"{r.drag:+9.5f} at {_kt(r.drag_at.airspeed_mps):>3} KCAS  "
            f"{100 * r.relative_drag:+7.2f}% at {_kt(r.relative_drag_at.airspeed_mps):>3} KCAS"
        )
    lift, drag, relative = largest_residuals(fit)
    lines.append(
        f"{'all, largest':<19} {len(fit.samples):>5}  {lift:8.4f}{'':10}  {drag:9.5f}{'':10}  {100 * relative:7.2f}%"
    )
    return lines


def _slowest(s: Sweep) -> str:
    assert s.slowest is not None
    return f"{s.slowest.airspeed_mps / KT_TO_MPS:.2f} KCAS, C_L {s.slowest.lift_coefficient:.4f}"


def stall_lines(fit: EnvelopeCalibration) -> list[str]:
    """C_L,max, the condition it is from, why, and every condition's slowest trim."""
    chosen = fit.max_lift_sweep
    if fit.max_lift_is_lower_bound:
        why = (
            "the largest C_L of the slowest trims, ALL of them limited by thrust, not lift: "
            "a lower bound of the stall limit"
        )
    else:
        why = "the smallest C_L of the slowest trims limited by lift"
    lines = [
        f"stall limit C_L,max = {fit.max_lift_coefficient:.4f}: {why} "
        f"({describe_condition(chosen.condition)}: {_slowest(chosen)})",
        "slowest straight trims (bisection to 0.25 kt below each sweep):",
    ]
    for s in fit.sweeps:
        if s.slowest is None:
            lines.append(f"  {describe_condition(s.condition)}: no trim")
        else:
            lines.append(f"  {describe_condition(s.condition)}: {_slowest(s)}, limited by {s.slowest_limit}")
    return lines


def reference_line(fit: EnvelopeCalibration, result: AircraftCalibration) -> str:
    """The reference trim: the paper model's fixed coefficients and the preset's mass."""
    ref, where = fit.reference, result.envelope.reference
    true = f" ({ref.true_airspeed_mps / KT_TO_MPS:.1f} KTAS)" if where.airspeed_kind == "calibrated" else ""
    return (
        f"reference trim {describe_speed(where.airspeed_mps, where.airspeed_kind)}{true} "
        f"at {describe_condition(where.condition)}: C_L = "
        f"{ref.lift_coefficient:.4f}, C_D = {ref.drag_coefficient:.5f} (the paper model's fixed coefficients), "
        f"m = {ref.mass_kg:.3f} kg, S = {ref.wing_area_m2:.4f} m^2"
    )


def _grid_line(thrust: SampledThrust, engines: int) -> str:
    grid = thrust.grid
    return (
        f"thrust table: JSBSim's steady-state thrust (sum of {engines} engine{'s' if engines > 1 else ''}, "
        f"mixture command 1) at {len(grid.throttle)} throttles {grid.throttle[0]:g}-{grid.throttle[-1]:g} x "
        f"{len(grid.airspeed_mps)} true airspeeds {_kt(grid.airspeed_mps[0])}-{_kt(grid.airspeed_mps[-1])} kt x "
        f"{len(grid.altitude_m)} altitudes {_list(f'{h / FT_TO_M:g}' for h in grid.altitude_m)} ft (densities "
        f"{min(thrust.density_kgpm3):.4f}-{max(thrust.density_kgpm3):.4f} kg/m^3): {grid.size} points"
    )


def dead_altitude_lines(thrust: SampledThrust) -> list[str]:
    """A line for each table altitude where the engine gives no thrust at any throttle and speed."""
    return [
        f"no thrust at all at {h / FT_TO_M:g} ft (every throttle and speed): the engine does not run there as "
        "JSBSim sets it up (full rich mixture); between the altitudes the table is linear in density"
        for k, h in enumerate(thrust.grid.altitude_m)
        if not thrust.sampled_n[:, :, k].any()
    ]


def raised_lines(thrust: SampledThrust) -> list[str]:
    """Where the table departs from JSBSim's samples (the monotone envelope), or that it does not."""
    raised = thrust.raised
    if not raised:
        return ["JSBSim's thrust never falls as the throttle rises: the table is its samples"]
    worst = max(raised, key=lambda p: p.table_n - p.sampled_n)
    throttles = sorted({p.throttle for p in raised})
    speeds = sorted({p.airspeed_mps for p in raised})
    return [
        f"JSBSim's thrust falls as the throttle rises at {len(raised)} of {thrust.grid.size} points (throttles "
        f"{throttles[0]:g}-{throttles[-1]:g}, {_kt(speeds[0])}-{_kt(speeds[-1])} KTAS): there the table holds the "
        "largest thrust of a lower throttle (a monotone envelope),",
        f"  by up to {worst.table_n - worst.sampled_n:.1f} N ({worst.sampled_n:.1f} N raised to {worst.table_n:.1f} N "
        f"at throttle {worst.throttle:g}, {_kt(worst.airspeed_mps)} KTAS, {worst.altitude_m / FT_TO_M:g} ft)",
    ]


def _at(check: TrimThrustCheck) -> str:
    return f"{describe_condition(check.condition)}, {_kt(check.sample.airspeed_mps)} KCAS"


def agreement_lines(checks: Sequence[TrimThrustCheck]) -> list[str]:
    """How well the table gives back the trims' throttle and thrust: the largest differences and where."""
    throttle = max(checks, key=lambda c: abs(c.throttle_difference))
    thrust = max(checks, key=lambda c: abs(c.relative_thrust_difference))
    rms = math.sqrt(sum(c.relative_thrust_difference**2 for c in checks) / len(checks))
    return [
        f"against JSBSim's {len(checks)} trims (their throttle fcs/throttle-cmd-norm[0] and thrust, at their true "
        "airspeed and density):",
        f"  the table's throttle for the trim's thrust differs by at most {throttle.throttle_difference:+.4f} "
        f"({throttle.table_throttle:.4f} for {throttle.sample.throttle:.4f}; {_at(throttle)})",
        f"  the table's thrust at the trim's throttle differs by at most "
        f"{100 * thrust.relative_thrust_difference:+.2f}% ({thrust.thrust_difference_n:+.1f} N of "
        f"{thrust.sample.thrust_n:.1f} N; {_at(thrust)}); rms {100 * rms:.2f}%",
    ]


def thrust_lines(result: AircraftCalibration) -> list[str]:
    """The thrust table: grid, departures from JSBSim, agreement with the trims."""
    thrust = result.thrust
    return [
        _grid_line(thrust, result.engines),
        *dead_altitude_lines(thrust),
        *raised_lines(thrust),
        *agreement_lines(result.checks),
    ]


# --- the terminal -------------------------------------------------------------------------------------------


def trim_table(sweep: Sweep, fit: EnvelopeCalibration) -> list[str]:
    """One condition's trims: speeds, alpha, coefficients, throttle, thrust and the residuals."""
    lines = [
        f"{describe_condition(sweep.condition)}: {len(sweep.samples)} trims",
        "    KCAS    KTAS  alpha deg     C_L      C_D  throttle  thrust N   C_L - fit  C_D - fit",
    ]
    lines += [
        f"  {s.airspeed_mps / KT_TO_MPS:6.2f}  {s.true_airspeed_mps / KT_TO_MPS:6.2f}  {math.degrees(s.alpha_rad):9.3f}"
        f"  {s.lift_coefficient:6.4f}  {s.drag_coefficient:7.5f}  {s.throttle:8.4f}  {s.thrust_n:8.1f}"
        f"   {fit.lift_residual(s):+9.4f}  {fit.drag_residual(s):+9.5f}"
        for s in sweep.samples
    ]
    if sweep.failed_speeds_mps:
        lines.append(f"  no trim at {_list(_kt(v) for v in sweep.failed_speeds_mps)} KCAS (left out)")
    return lines


def summary_text(result: AircraftCalibration, seconds: float) -> str:
    """Everything, for the terminal: every trim, the fits and residuals, the stall limit and the thrust table."""
    fit = result.fit
    lines = [
        f"{result.aircraft} (JSBSim {result.jsbsim_version}): {where_trimmed(result)}",
        f"{result.trims} JSBSim trims (with the stall searches and the reference) and {result.thrust.grid.size} "
        f"steady-state thrusts in {seconds:.1f} s",
        "",
    ]
    for s in fit.sweeps:
        lines += [*trim_table(s, fit), ""]
    lines += fit_lines(fit)
    lines += ["largest residuals of the fits:", *(f"  {line}" for line in residual_lines(fit))]
    lines += stall_lines(fit)
    lines.append(reference_line(fit, result))
    lines += thrust_lines(result)
    return "\n".join(lines)


# --- the preset ---------------------------------------------------------------------------------------------


def _comment(lines: Iterable[str], indent: str = "") -> list[str]:
    """``lines`` as YAML comments, each wrapped at its spaces to :data:`WIDTH` under a hanging indent.

    Only at spaces: a command's ``--reference-airspeed`` or a path stays whole, so that the header's command,
    its lines joined with a space, reads back as the command (a hyphen break read ``--reference- airspeed``).
    """
    out = []
    for line in lines:
        hanging = len(line) - len(line.lstrip()) + 2
        wrapped = textwrap.wrap(
            line,
            WIDTH - len(indent),
            subsequent_indent=" " * hanging,
            break_on_hyphens=False,
            break_long_words=False,
        )
        out += [f"# {indent}{part}".rstrip() for part in wrapped or [""]]
    return out


def _scalar(text: str) -> str:
    """``text`` as a YAML scalar: plain where YAML reads it back as this string, else double-quoted."""
    try:
        plain = yaml.safe_load(f"x: {text}") == {"x": text}
    except yaml.YAMLError:  # '[x', 'a: b', '"q': not plain YAML
        plain = False
    return text if plain else json.dumps(text)


def _numbers(values: Iterable[float]) -> str:
    return "[" + ", ".join(repr(float(v)) for v in values) + "]"


def engine_yaml(thrust: SampledThrust) -> list[str]:
    """The ``engine:`` mapping: axes and thrust[throttle][airspeed][density], SI numbers (densities increasing)."""
    grid, table = thrust.grid, thrust.table
    lines = [
        "engine:",
        f"  throttle: {_numbers(table.throttle)}",
        f"  airspeed: {_numbers(table.airspeed_mps)}  # m/s: {_list(_kt(v) for v in grid.airspeed_mps)} kt",
        f"  density: {_numbers(table.density_kgpm3)}  # kg/m^3: "
        f"{_list(f'{h / FT_TO_M:g}' for h in reversed(grid.altitude_m))} ft",
        "  thrust:  # N: thrust[throttle][airspeed][density]",
    ]
    for throttle, plane in zip(table.throttle, table.thrust_n, strict=True):
        lines.append(f"    # throttle {throttle:g}")
        for j, (speed, row) in enumerate(zip(table.airspeed_mps, plane, strict=True)):
            lines.append(f"    {'- ' if j == 0 else '  '}- {_numbers(row)}  # {_kt(speed)} kt")
    return lines


def preset_yaml(result: AircraftCalibration, name: str) -> str:
    """The aircraft preset (``scenarios/aircraft/NAME.yaml``): paper and point-mass fields, engine, comments."""
    fit, ref = result.fit, result.fit.reference
    header = [
        f"{name}: JSBSim's {result.aircraft} ({result.jsbsim_name}), calibrated by "
        f"`{command_line(result.aircraft, result.envelope, name, result.thrust.grid)}` "
        f"with JSBSim {result.jsbsim_version}. "
        "Run it again (with -o) rather than edit this file.",
        "",
        f"Point-mass aerodynamics: least squares over {where_trimmed(result)}.",
        *(f"  {line}" for line in fit_lines(fit)),
        "Largest residuals:",
        *(f"  {line}" for line in residual_lines(fit)),
        *stall_lines(fit),
        f"Paper model (and the mass): {reference_line(fit, result)}. The drag coefficient is referred to the "
        "wing area, so frontal_area = wing_area and the paper's D = 1/2 rho V^2 A C_D is JSBSim's drag there.",
        *thrust_lines(result),
    ]
    fields = [
        f"name: {_scalar(name)}",
        f"jsbsim: {_scalar(result.aircraft)}",
        f"mass: {ref.mass_kg!r} kg",
        f"wing_area: {ref.wing_area_m2!r} m^2",
        f"lift_coefficient: {ref.lift_coefficient!r}",
        f"drag_coefficient: {ref.drag_coefficient!r}",
        f"frontal_area: {ref.wing_area_m2!r} m^2",
        f"lift_slope: {fit.lift_slope_per_rad!r} /rad",
        f"zero_lift_angle: {fit.zero_lift_angle_rad / DEG_TO_RAD!r} deg",
        f"max_lift_coefficient: {fit.max_lift_coefficient!r}",
        f"zero_lift_drag_coefficient: {fit.zero_lift_drag_coefficient!r}",
        f"induced_drag_factor: {fit.induced_drag_factor!r}",
    ]
    return "\n".join([*_comment(header), *fields, *engine_yaml(result.thrust)]) + "\n"
