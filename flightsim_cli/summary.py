"""The end-of-run summary: a few figures of a flight, as a terminal table and as JSON for CI."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from flightsim_cli import interruption
from flightsim_cli.atomic_files import atomic_output
from flightsim_cli.core.conversions import FPM_TO_MPS, FT_TO_M, KT_TO_MPS
from flightsim_cli.core.trajectory import Trajectory
from flightsim_cli.output_schemas import FORMATS


@dataclass(frozen=True)
class RunSummary:
    """What a run did, in SI (angles in degrees, named so): the figures the table and the JSON show."""

    scenario: str
    model: str
    termination: str
    simulated_time_s: float
    steps: int
    wall_time_s: float
    final_altitude_m: float
    final_speed_mps: float
    final_airspeed_mps: float
    final_pitch_deg: float
    final_bank_deg: float
    final_heading_deg: float
    final_track_deg: float
    max_climb_rate_mps: float
    min_climb_rate_mps: float
    ground_contact_time_s: float | None

    def as_dict(self) -> dict[str, object]:
        """The figures as a JSON-ready mapping (wall time included: it is the only non-deterministic one)."""
        return {name: getattr(self, name) for name in self.__dataclass_fields__}


def summarize(
    trajectory: Trajectory, *, scenario: str, model: str, termination: str, steps: int, wall_time_s: float
) -> RunSummary:
    """Figures of a finished (or interrupted) run from its logged trajectory."""
    climb = trajectory["velocity_up_mps"]
    extremes = float(np.max(climb)), float(np.min(climb))
    return summary_of(
        trajectory,
        extremes,
        scenario=scenario,
        model=model,
        termination=termination,
        steps=steps,
        wall_time_s=wall_time_s,
    )


def summary_of(
    final: Trajectory,
    climb_extremes_mps: tuple[float, float],
    *,
    scenario: str,
    model: str,
    termination: str,
    steps: int,
    wall_time_s: float,
) -> RunSummary:
    """Figures of a run from its last sample (the last row of ``final``) and its climb rate's extremes (m/s).

    What :func:`summarize` reads of a whole trajectory, and all that a flight without a log keeps
    (:func:`~flightsim_cli.core.simulation.simulate_outcome`).
    """
    end_s = float(final.time_s[-1])
    return RunSummary(
        scenario=scenario,
        model=model,
        termination=termination,
        simulated_time_s=end_s,
        steps=steps,
        wall_time_s=wall_time_s,
        final_altitude_m=float(final["altitude_m"][-1]),
        final_speed_mps=float(final["speed_mps"][-1]),
        final_airspeed_mps=float(final["airspeed_mps"][-1]),
        final_pitch_deg=math.degrees(final["pitch_rad"][-1]),
        final_bank_deg=math.degrees(final["bank_rad"][-1]),
        final_heading_deg=math.degrees(final["heading_rad"][-1]),
        final_track_deg=math.degrees(final["track_rad"][-1]),
        max_climb_rate_mps=climb_extremes_mps[0],
        min_climb_rate_mps=climb_extremes_mps[1],
        ground_contact_time_s=end_s if termination == "ground_contact" else None,
    )


LONGEST_FIXED = 1e15  # the summary writes numbers beyond this in magnitude with an exponent


def format_table(summary: RunSummary) -> str:
    """The summary as an aligned two-column table, SI first with aviation units beside."""
    rows = [
        ("scenario", summary.scenario),
        ("model", summary.model),
        ("stopped by", _termination_text(summary)),
        ("simulated time", f"{_fixed(summary.simulated_time_s, 2)} s"),
        ("steps", f"{summary.steps}"),
        ("wall time", f"{_fixed(summary.wall_time_s, 3)} s"),
        (
            "final altitude",
            f"{_fixed(summary.final_altitude_m, 1)} m ({_fixed(summary.final_altitude_m / FT_TO_M, 0)} ft)",
        ),
        (
            "final speed",
            f"{_fixed(summary.final_speed_mps, 2)} m/s ({_fixed(summary.final_speed_mps / KT_TO_MPS, 1)} kt)",
        ),
        (
            "final airspeed V",
            f"{_fixed(summary.final_airspeed_mps, 2)} m/s ({_fixed(summary.final_airspeed_mps / KT_TO_MPS, 1)} kt)",
        ),
        ("final pitch, bank", f"{_fixed(summary.final_pitch_deg, 2)} deg, {_fixed(summary.final_bank_deg, 2)} deg"),
        (
            "final heading, track",
            f"{_fixed(summary.final_heading_deg, 2)} deg, {_fixed(summary.final_track_deg, 2)} deg",
        ),
        ("max climb rate", _climb_text(summary.max_climb_rate_mps)),
        ("min climb rate", _climb_text(summary.min_climb_rate_mps)),
    ]
    width = max(len(label) for label, _ in rows)
    return "\n".join(f"  {label:<{width}}  {value}" for label, value in rows)


def _fixed(value: float, decimals: int) -> str:
    """``value`` with ``decimals`` decimals, or past :data:`LONGEST_FIXED` six digits and an exponent.

    A diverging flight's 1e200 m/s was a line of two hundred digits. A figure that rounds to zero is written
    without a sign: a level flight's least climb rate, -3e-12 m/s, read ``-0.00 m/s (-0 ft/min)``.
    """
    text = f"{value:.{decimals}f}" if abs(value) < LONGEST_FIXED else f"{value:.6g}"
    return text[1:] if text.startswith("-") and float(text) == 0.0 else text


def _climb_text(rate_mps: float) -> str:
    return f"{_fixed(rate_mps, 2)} m/s ({_fixed(rate_mps / FPM_TO_MPS, 0)} ft/min)"


def _termination_text(summary: RunSummary) -> str:
    if summary.termination == "ground_contact":
        return f"GROUND CONTACT at t = {summary.simulated_time_s:.2f} s"
    if summary.termination == "interrupted":  # by Ctrl-C, or SIGTERM: the signal that stopped it
        return f"{interruption.stopped()} at t = {summary.simulated_time_s:.2f} s (partial result)"
    return "end of the duration"


def write_summary_json(path: Path, summaries: list[RunSummary]) -> None:
    """Write the summaries of one call as JSON: ``{"format": 1, "runs": [...]}`` (atomic).

    Its schema: :func:`~flightsim_cli.output_schemas.run_summary_schema`.
    """
    data = {"format": FORMATS["run-summary"], "runs": [s.as_dict() for s in summaries]}
    text = json.dumps(data, indent=2, allow_nan=False) + "\n"
    with atomic_output(path, "w") as stream:
        stream.write(text)
