"""Limits on the work of one command, estimated from its input before anything runs.

Every command that simulates, or reads what grows with its input, first estimates what the input will cost:
the integration steps of a flight (CPU time), its peak memory (the logged samples, the turbulence series,
the script, a log read back), the length of a scenario's script, the number of validation cases. Past a
limit it refuses with exit 2 and a message naming the figure and the limit, as ``FILE:LINE: field: message``
where a field is to blame, and nothing runs and nothing is written. Each limit has an option that changes it
(:data:`OPTION_NAMES`): ``--max-steps``, ``--max-memory``, ``--max-commands``, ``--max-cases``, ``--max-runs``,
``--max-logs``, ``--max-trims``.

The costs below were measured on the README's machine (2-core Xeon VM, CPython 3.11.7, numpy 2.4.6): peak
resident memory by ``/usr/bin/time -f %M`` over inputs of growing size (the slope is the cost per item),
CPU time by ``shared/tools/cputime``. Each is rounded up, so that an estimate errs on the high side; the
measured figure is beside each. The estimate of a run adds its parts (the turbulence series peaks while it
is generated, before the flight; the trajectory at the end of it), which errs high again.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from decimal import Decimal

KB = 1_000  # bytes: sizes are SI, as the messages print them
MB = 1_000_000
GB = 1_000_000_000

# --- the limits: defaults of the options ----------------------------------------------------------------------

MAX_STEPS = 100_000_000  # integration steps of one flight: 11.6 days of flight at dt = 0.01 s; with the compiled
#   loop (make bench prints its steps/s) well under a minute of CPU. A validation call counts every flight of every
#   case.
MAX_MEMORY_BYTES = 500 * MB  # estimated peak memory of one command (one flight, one regress worker, one
#   comparison, one validation call): the 500 MB a run must stay within, the estimates erring high (a 10-minute
#   flight logged at 100 Hz with its figure: 417 MB estimated, 262 MB measured).
MAX_COMMANDS = 10_000  # commands of one scenario's script: each costs its YAML and its units to read
MAX_CASES = 1_000  # validation cases of one call (a grid's every point): each flies JSBSim and our models
MAX_RUNS = 100_000  # runs of one sweep: every run's scenario is built and checked before the first flies,
#   and the table holds a row each
MAX_LOGS = 100  # runs of one sweep given a log of their own by --logs: each is a flightsim run of its scenario
#   (a 60-s flight at 20 Hz: a 0.2 MB log and about 0.3 s), so that min:/COLUMN=VALUE cannot write thousands
MAX_TRIMS = 2_000  # JSBSim trims of one calibration (flightsim calibrate): the envelope's sweeps, their stall
#   searches and the reference; about ten times the shipped calibrations' (c172p 208, 737 241), each a fresh JSBSim
#   trimmed in 10 to 50 ms (measured), so a minute or two at most

# --- measured costs --------------------------------------------------------------------------------------------

BASE_BYTES = 80 * MB  # a run without a figure: Python, numpy, pint, the log's libraries (foxglove-sdk, protobuf,
#   mcap) and a short flight (measured 73 MB; 56 MB without the log)
COMPILER_BYTES = 220 * MB  # a flight: numba, LLVM and the compiled loop, compiled on a first run with the cache
#   empty (measured 194 MB over a run's base; 113 MB when the loop is loaded from the cache)
FIGURE_BYTES = 50 * MB  # matplotlib and a report figure drawn (measured 47 MB)
PARQUET_BYTES = 80 * MB  # pyarrow imported and a table written (a Parquet export: measured 70 MB over a CSV's)
SAMPLE_BYTES = 1_000  # per logged sample of a scripted flight, at the peak: writing the log, the trajectory and
#   the record of its logged columns (measured 830 B; 660 B building the trajectory)
CONTROLLED_SAMPLE_BYTES = 2_000  # per logged sample under holds or a throttle, their inputs kept, at the peak
#   while the log is written (measured 1.8 kB: 316 MB for 60,001 samples held in turbulence)
FIGURE_SAMPLE_BYTES = 120  # per sample drawn in the report figure (measured 104 when every sample was drawn;
#   less since long lines are thinned, flightsim_cli/drawn_points.py: kept, an estimate on the safe side)
LOG_SAMPLE_BYTES = 600  # per sample in the MCAP log on disk, at most (measured in log format 1, zstd JSON: 147 B
#   steady, 550 B in turbulence; format 2 is smaller: 166 B steady)
GUST_SAMPLE_BYTES = 300  # per sample of a turbulence series while it is generated (measured 280: 2.8 GB for 1e7)
COMMAND_BYTES = 4_500  # per script command while the scenario is read (measured 4.1 kB)
KEPT_RUN_BYTES = 4_000  # a sweep's run, its scenario built and kept until it flies (measured 3.1 kB, 3 commands)
KEPT_COMMAND_BYTES = 120  # per script command of such a kept scenario (measured 98 B: 32 kB with 300 commands)
SWEEP_BASE_BYTES = 330 * MB  # a sweep's process before its runs: a flight's, pyarrow, the loop compiled with the
#   cache empty (measured 297 MB; 193 MB with the compiled loops loaded from the cache); FIGURE_BYTES more with
#   its figure
SWEEP_RUN_BYTES = 3_000  # per run of a sweep, all through it: its varied values, its row, the tables written
#   (measured 2.5 kB a run with three varied fields: 297 MB at 42,000 runs against 193 MB for 3 runs)
MAX_KEPT_BYTES = 100 * MB  # the most a sweep keeps of its runs' built scenarios; past it (30,000 runs of a few
#   commands) each chunk is built again when it flies, about 0.2 ms a run more, and the memory is that of a chunk
READ_SAMPLE_BYTES = 1_000  # per sample of a log read back, at the peak: the file, its trajectory attachment
#   decompressed, the columns (measured 790 B)
HELD_SAMPLE_BYTES = 400  # per sample of a log read before, its trajectory held (40 float64 columns: 320 B)
READ_EVENT_BYTES = 2_000  # per event of a log read back, at the peak: its /events message, its JSON decoded, the
#   Event (measured 1.8 kB: compare, plot and export of a log of 1,001 samples and 0, 100,000, 200,000 events)
HELD_EVENT_BYTES = 400  # per event of a log read before, its events held (measured 300 B: compare of two such logs)
READ_FILE_SAMPLE_BYTES = 100  # per sample of a log on disk, at the best compression: sizes a log without statistics
VALIDATION_BASE_BYTES = 150 * MB  # flightsim validate: JSBSim, the models, matplotlib (measured 96 MB, no report)
CASE_FLIGHT_STEP_BYTES = 1_000  # per step of each flight of the case flying: JSBSim's records, the prediction's
#   lists, the trajectories (measured 513 B on a 600-s case, 925 B over three 180-s cases)
KEPT_FLIGHT_STEP_BYTES = 80  # per step of each flight of a case judged: kept at the report's 20 Hz (measured 37 B)
CALIBRATION_BASE_BYTES = 100 * MB  # flightsim calibrate: JSBSim, numpy, the c172p's 208 trims and 6,765 thrusts
#   (measured 61 MB)
TRIM_BYTES = 1_000  # per JSBSim trim of a calibration: its sample and its line of the summary (measured 360 B: 61.6 MB
#   for 2,301 trims against 60.8 MB for 208)
THRUST_SAMPLE_BYTES = 100  # per steady-state thrust of a calibration's table: the samples, the table, the preset's
#   text (measured 72 B: 69.4 MB for 123,000 thrusts against 61 MB for 6,765)
PRESET_OTHER_VALUES = 40  # values of an aircraft preset besides its thrust table and axes (measured 31: c172p, 737)
JSBSIM_DT_S = 1.0 / 120.0  # s: JSBSim's default step, which the validation flights keep; ours fly at the same
INPUT_BASE_BYTES = 256 * 1024  # a scenario file is read only if at most this, plus COMMAND_TEXT_BYTES per command
COMMAND_TEXT_BYTES = 100  # bytes: a generous line of YAML for a script command
MAX_LOGGED_DURATION_S = 9.2e9  # s: a log stamps its times in int64 nanoseconds, 2^63 ns = 9.22e9 s (292 years)
INPUT_BASE_VALUES = 100_000  # values (scalars, lists, mappings) a YAML file may expand to: 10x the 737 preset's 9330
COMMAND_VALUES = 20  # more a scenario may hold per script command: a hold of both axes at a time is 13

OPTION_NAMES = {  # the option that changes each limit
    "max_steps": "--max-steps",
    "max_memory_bytes": "--max-memory",
    "max_commands": "--max-commands",
    "max_cases": "--max-cases",
    "max_runs": "--max-runs",
    "max_logs": "--max-logs",
    "max_trims": "--max-trims",
}


@dataclass(frozen=True)
class Limits:
    """The limits a command checks its input against: the defaults above, or what its options say."""

    max_steps: float = MAX_STEPS
    max_memory_bytes: float = MAX_MEMORY_BYTES
    max_commands: float = MAX_COMMANDS
    max_cases: float = MAX_CASES
    max_runs: float = MAX_RUNS
    max_logs: float = MAX_LOGS
    max_trims: float = MAX_TRIMS

    @property
    def max_input_bytes(self) -> float:
        """The largest scenario file that is read at all (bytes): room for ``max_commands`` commands and more."""
        return INPUT_BASE_BYTES + COMMAND_TEXT_BYTES * self.max_commands

    @property
    def max_input_values(self) -> float:
        """The most values a scenario file may expand to (aliases counted as copies): room for ``max_commands``."""
        return INPUT_BASE_VALUES + COMMAND_VALUES * self.max_commands


DEFAULT_LIMITS = Limits()


EXACT_COUNT = 2.0**53  # floats hold every whole number up to this, and a count beyond it only roughly


_BYTE_UNITS = (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3))  # the SI units sizes are written in


def _byte_unit(size: float) -> tuple[str, float]:
    """The largest SI unit that fits ``size`` (bytes) and its factor: ``("MB", 1e6)``; bytes below 1 kB."""
    return next(((unit, factor) for unit, factor in _BYTE_UNITS if size >= factor), ("B", 1.0))


def format_bytes(size: float, digits: int = 3) -> str:
    """``412 MB``, ``3.6 GB``, ``850 B``: ``digits`` significant figures in the largest SI unit that fits."""
    unit, factor = _byte_unit(size)
    try:
        number: float | Decimal = size / factor
    except OverflowError:  # a whole number of bytes beyond the largest float (a sweep of 10**400 runs)
        number = (Decimal(size) / Decimal(factor)).normalize()
    return f"{_general(number, digits)} {unit}"


def _general(number: float | Decimal, digits: int) -> str:
    """``number`` at ``digits`` significant figures (``g``), a whole number past the largest float too (``1e+400``)."""
    try:
        return f"{number:.{digits}g}"
    except OverflowError:  # an int that no float holds: Decimal writes it as a float would be written
        return f"{Decimal(number).normalize():.{digits}g}"


def size_digits(size: float) -> int:
    """The significant figures that :func:`format_bytes` writes ``size`` with in full, 3 at least.

    ``352.5 MB`` needs 4, ``1.610612736 GB`` (1.5 GiB) 10, ``500 MB`` 3: a limit is written as it was given.
    """
    number = size / _byte_unit(size)[1]
    if not math.isfinite(number) or number == 0.0:
        return 3
    return max(3, len(Decimal(repr(number)).normalize().as_tuple().digits))  # repr: the shortest that reads back


def format_count(count: float, digits: int = 3) -> str:
    """A count or the limit on one: a whole number exactly, with thousands separators (``100,000``).

    Beyond :data:`EXACT_COUNT`, or not finite, ``digits`` significant figures (``3.6e+17``); a limit that is not
    whole (``--max-steps 2.5``) as Python writes it, with separators.
    """
    if abs(count) > EXACT_COUNT or not math.isfinite(count):  # abs first: an int of any size compares exactly
        return _general(count, digits)
    return f"{int(count):,}" if count == int(count) else f"{count:,}"


def digits_where(reads_right: Callable[[int], bool], least: int = 3) -> int:
    """The fewest significant figures, from ``least`` up to a float's 17, at which ``reads_right`` holds.

    17 where none does: at 17 every float is written exactly.
    """
    return next((digits for digits in range(least, 17) if reads_right(digits)), 17)


def digits_apart(value: float, limit: float, shown: Callable[[float, int], str], least: int = 3) -> int:
    """The fewest significant figures at which ``shown`` writes ``value`` and ``limit`` differently.

    From ``least`` up to a float's 17; 17 where none does (they are the same number).
    """
    return digits_where(lambda digits: shown(value, digits) != shown(limit, digits), least)


def figures_apart(value: float, limit: float, shown: Callable[[float, int], str], least: int = 3) -> tuple[str, str]:
    """``value`` and the ``limit`` it passes as ``shown`` writes them, ``least`` significant figures or more.

    More figures, up to a float's 17, where ``least`` would write both the same (:func:`digits_apart`): a
    message never reads ``about 500 MB of memory, more than the limit 500 MB``.
    """
    digits = digits_apart(value, limit, shown, least)
    return shown(value, digits), shown(limit, digits)


def as_given(number: float, least: int = 4) -> str:
    """``number`` with the fewest significant figures, ``least`` or more, that read back as it to 1e-14.

    A tolerance read from ``171.7488 ft/min``, or ``9.999999999999``, is written so, not ``171.7`` or ``10``:
    to 1e-14, not exactly, so that the rounding of a unit's conversion there and back is not written out.
    """
    if not math.isfinite(number):
        return f"{number:g}"
    return next(
        (
            text
            for digits in range(least, 17)
            if math.isclose(float(text := f"{number:.{digits}g}"), number, rel_tol=1e-14)
        ),
        f"{number:.17g}",
    )


def side_of(value: float, limit: float) -> int:
    """1 where ``value`` is above ``limit``, -1 below it, 0 equal (or either is NaN)."""
    return (value > limit) - (value < limit)


def significant_figures(value: float, digits: int) -> str:
    """``value`` at ``digits`` significant figures (``g`` format)."""
    return f"{value:.{digits}g}"


def reads_on_its_side(size: float, band: float, size_digits: int, band_digits: int, side: int) -> bool:
    """Whether ``size`` and ``band``, written at these significant figures, read on ``side`` of each other.

    The written size against the written band, and each written one against the other's true value: a band of
    171.8303 written ``171.8`` beside a size written ``171.83`` reads on the right side of it, but the size
    then reads inside the true band. Where the two are equal (``side`` 0), they are written the same.
    """
    shown_size, shown_band = (
        float(significant_figures(size, size_digits)),
        float(significant_figures(band, band_digits)),
    )
    if side == 0:
        return shown_size == shown_band
    return side_of(shown_size, shown_band) == side_of(shown_size, band) == side_of(size, shown_band) == side


def digits_beside(
    figure: float, band: float, figure_digits: int, band_digits: int, side: int | None = None
) -> tuple[int, int]:
    """The significant figures to write ``figure`` (signed) and the ``band`` its size is checked against.

    ``figure_digits`` and ``band_digits``, unless the figure would then read equal to the band, or on its other
    side (``side``, the verdict's: that of the figure's size against the band unless given), or either would
    read on the other side of the other's true value (:func:`reads_on_its_side`): then as many for both as
    tell them apart, and at least the larger of the two (up to a float's 17, which write each exactly).
    """
    size = abs(figure)
    if not (math.isfinite(size) and math.isfinite(band)):
        return figure_digits, band_digits
    side = side_of(size, band) if side is None else side
    if reads_on_its_side(size, band, figure_digits, band_digits, side):
        return figure_digits, band_digits
    digits = digits_where(lambda d: reads_on_its_side(size, band, d, d, side), max(figure_digits, band_digits))
    return digits, digits


def too_much(what: str, limit: str, option: str) -> str:
    """``{what}, more than the limit {limit} ({option})``: the message of a refused input."""
    return f"{what}, more than the limit {limit} ({option})"


def too_many(what: Callable[[str], str], count: float, limit: float, option: str) -> str:
    """:func:`too_much` of ``what(count)`` past ``limit``, both written as counts (:func:`format_count`)."""
    count_text, limit_text = figures_apart(count, limit, format_count)
    return too_much(what(count_text), limit_text, option)


def too_large(what: Callable[[str], str], size: float, limit: float) -> str:
    """:func:`too_much` of ``what(size)`` past the memory ``limit``, both in bytes (:func:`format_bytes`).

    Both with the figures the limit is written with in full (:func:`size_digits`): ``--max-memory 352.5MB`` is
    ``the limit 352.5 MB``, not 352 MB.
    """
    size_text, limit_text = figures_apart(size, limit, format_bytes, size_digits(limit))
    return too_much(what(size_text), limit_text, OPTION_NAMES["max_memory_bytes"])


# --- a flight ----------------------------------------------------------------------------------------------


def flight_steps(duration_s: float, dt_s: float) -> float:
    """Integration steps of ``duration_s`` (s) at ``dt_s`` (s), as a float: inf rather than overflow."""
    steps = duration_s / dt_s
    return float(max(1, math.ceil(steps - 1e-9))) if math.isfinite(steps) else math.inf


def logged_samples(steps: float, log_rate_hz: float, dt_s: float) -> float:
    """Samples a flight of ``steps`` logs at ``log_rate_hz`` (Hz): every n-th step, the first and the last."""
    if not math.isfinite(steps):
        return math.inf
    every = max(1.0, round(min(1.0 / (log_rate_hz * dt_s), steps)))  # as Scenario.log_every_steps
    logged = math.floor(steps / every)
    return 1.0 + logged + (1.0 if steps > logged * every else 0.0)  # the first, every n-th, an unaligned last


@dataclass(frozen=True)
class RunEstimate:
    """What one flight will cost, estimated from its scenario before it starts.

    ``steps`` integration steps, ``samples`` logged samples (the trajectory), ``gust_samples`` samples of the
    turbulence series (0 in calm air), ``commands`` script commands. ``controlled``: holds or a throttle fly
    it (their inputs are kept per sample); ``figure``: the report figure is drawn; ``compared``: the log is
    read back and compared with a baseline (``flightsim regress``).
    """

    steps: float
    samples: float
    gust_samples: float = 0.0
    commands: float = 0.0
    controlled: bool = False
    figure: bool = True
    compared: bool = False

    def item_counts(self) -> dict[str, float]:
        """The items of the parts of :meth:`memory_parts`: samples, turbulence samples, commands."""
        return {"samples": self.samples, "gust_samples": self.gust_samples, "commands": self.commands}

    def item_bytes(self) -> dict[str, float]:
        """What each item of the parts of :meth:`memory_parts` costs (bytes): a sample, a gust sample, a command."""
        per_sample = CONTROLLED_SAMPLE_BYTES if self.controlled else SAMPLE_BYTES
        per_sample += FIGURE_SAMPLE_BYTES if self.figure else 0
        return {
            "samples": max(per_sample, READ_SAMPLE_BYTES if self.compared else 0),
            "gust_samples": GUST_SAMPLE_BYTES,
            "commands": COMMAND_BYTES,
        }

    def memory_parts(self) -> dict[str, float]:
        """The parts of the peak memory that grow with the input (bytes), by what they hold."""
        counts = self.item_counts()
        return {name: counts[name] * cost for name, cost in self.item_bytes().items()}

    @property
    def memory_bytes(self) -> float:
        """The estimated peak memory of the flight (bytes), the interpreter and its libraries included."""
        start = BASE_BYTES + COMPILER_BYTES + (FIGURE_BYTES if self.figure else 0)
        return start + sum(self.memory_parts().values())

    @property
    def logged_events(self) -> float:
        """The events its log will hold: the start, one a script command or hold, the end (JSBSim's warnings aside)."""
        return self.commands + 2

    @property
    def log_bytes(self) -> float:
        """The estimated size of its MCAP log on disk at most (bytes): noisy values compress worst."""
        return self.samples * LOG_SAMPLE_BYTES

    def largest_part(self) -> str:
        """Which part of :meth:`memory_parts` is the largest: ``samples``, ``gust_samples`` or ``commands``."""
        parts = self.memory_parts()
        return max(parts, key=lambda name: parts[name])

    def describe_parts(self) -> str:
        """``1e+07 logged samples at 870 B, ...``: the parts of at least 5% of the estimate, or its fixed part."""
        parts, counts, each = self.memory_parts(), self.item_counts(), self.item_bytes()
        labels = {"samples": "logged samples", "gust_samples": "turbulence samples", "commands": "script commands"}
        shown = [
            f"{counts[name]:.3g} {label} at {format_bytes(each[name])}"  # each's cost: an infinite count's too
            for name, label in labels.items()
            if counts[name] and parts[name] >= 0.05 * self.memory_bytes
        ]
        fixed = self.memory_bytes - sum(parts.values())
        return ", ".join(shown) or f"mostly the interpreter and its libraries, {format_bytes(fixed)}"


def steps_message(steps: float, dt_s: float, limits: Limits) -> str | None:
    """The refusal of a flight of ``steps`` of ``dt_s`` (s), or None within :attr:`Limits.max_steps`."""
    if steps <= limits.max_steps:
        return None
    return too_many(
        lambda n: f"the run would take {n} steps of dt = {dt_s:g} s", steps, limits.max_steps, OPTION_NAMES["max_steps"]
    )


def memory_message(estimate: RunEstimate, limits: Limits) -> str | None:
    """The refusal of a flight that needs more memory than :attr:`Limits.max_memory_bytes`, or None."""
    if estimate.memory_bytes <= limits.max_memory_bytes:
        return None
    what = too_large(
        lambda n: f"the run would need about {n} of memory", estimate.memory_bytes, limits.max_memory_bytes
    )
    log = f" (its log: up to {format_bytes(estimate.log_bytes)} on disk)"
    return f"{what}: {estimate.describe_parts()}{log if estimate.largest_part() == 'samples' else ''}"


def commands_message(commands: int, limits: Limits) -> str | None:
    """The refusal of a script of ``commands`` commands, or None within :attr:`Limits.max_commands`."""
    if commands <= limits.max_commands:
        return None
    return too_many(
        lambda n: f"the script holds {n} commands", commands, limits.max_commands, OPTION_NAMES["max_commands"]
    )


def input_size_message(size_bytes: int, limits: Limits) -> str | None:
    """The refusal of a scenario file of ``size_bytes`` before it is read, or None within its limit."""
    if size_bytes <= limits.max_input_bytes:
        return None
    size_text, limit_text = figures_apart(size_bytes, limits.max_input_bytes, format_bytes)
    what = (
        f"the file is {size_text}, more than a scenario of at most {format_count(limits.max_commands)} script "
        "commands needs; it is not read"
    )
    return f"{what} (the limit {limit_text}: {OPTION_NAMES['max_commands']})"


# --- logs read back (compare, plot, regress) -------------------------------------------------------------------


def read_memory_bytes(
    samples: Sequence[float], events: Sequence[float] = (), *, figure: bool = False, extra_bytes: float = 0.0
) -> float:
    """The estimated peak memory (bytes) of reading logs of ``samples`` samples and ``events`` events each, in turn.

    ``events``: the events of each log, in the order of ``samples`` (those not given: none). The costliest is
    read at the peak (:data:`READ_SAMPLE_BYTES`, :data:`READ_EVENT_BYTES`) while the others are held (a
    trajectory's columns and events, :data:`HELD_SAMPLE_BYTES`, :data:`HELD_EVENT_BYTES`). Two logs of 60,001
    samples: 164 MB (``make bench`` prints ``compare``'s measured peak on two such logs). ``extra_bytes``: what
    the command needs besides (an export's library).
    """
    if not samples:
        return BASE_BYTES + extra_bytes
    counts = [(n, events[i] if i < len(events) else 0.0) for i, n in enumerate(samples)]
    read = [n * READ_SAMPLE_BYTES + e * READ_EVENT_BYTES for n, e in counts]
    held = [n * HELD_SAMPLE_BYTES + e * HELD_EVENT_BYTES for n, e in counts]
    peak = sum(held) + max(r - h for r, h in zip(read, held, strict=True))  # the worst log read, the others held
    drawn = FIGURE_BYTES + FIGURE_SAMPLE_BYTES * sum(samples) if figure else 0
    return BASE_BYTES + peak + drawn + extra_bytes


def read_message(
    samples: Sequence[float],
    limits: Limits,
    events: Sequence[float] = (),
    *,
    figure: bool = False,
    extra_bytes: float = 0.0,
) -> str | None:
    """The refusal of reading logs of ``samples`` samples and ``events`` events (a comparison, a figure), or None.

    None within the limit; the events are named only where a log has some.
    """
    need = read_memory_bytes(samples, events, figure=figure, extra_bytes=extra_bytes)
    if need <= limits.max_memory_bytes:
        return None
    counts = " and ".join(f"{n:.3g}" for n in samples)
    if any(events):
        counts += f" logged samples ({' and '.join(f'{n:.3g}' for n in events)} events)"
    else:
        counts += " logged samples"
    return too_large(lambda n: f"reading {counts} would need about {n} of memory", need, limits.max_memory_bytes)


# --- validation --------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ValidationEstimate:
    """What flying validation cases will cost, estimated before they fly.

    ``cases``; ``steps``: the steps of all their flights (JSBSim's and our models', at JSBSim's step);
    ``case_steps``: those of the largest case.
    """

    cases: int
    steps: float
    case_steps: float

    @classmethod
    def of(cls, durations_s: Sequence[float], flights_per_case: Sequence[int]) -> ValidationEstimate:
        """The estimate of cases lasting ``durations_s`` (s), each flown by ``flights_per_case`` flights."""
        steps = [flight_steps(d, JSBSIM_DT_S) * n for d, n in zip(durations_s, flights_per_case, strict=True)]
        return cls(len(steps), sum(steps), max(steps, default=0.0))

    @classmethod
    def of_grid(cls, durations_s: Sequence[float], counts: Sequence[int], flights: int) -> ValidationEstimate:
        """The estimate of ``counts[i]`` cases lasting ``durations_s[i]`` (s), every case flown by ``flights`` flights.

        A grid's cases by their durations, without a case (or a point) for each: a grid of 10**12 points costs
        as little to estimate as one of 10.
        """
        steps = [flight_steps(d, JSBSIM_DT_S) * flights for d in durations_s]
        pairs = list(zip(steps, counts, strict=True))
        flown = [case_steps for case_steps, count in pairs if count]
        return cls(sum(counts), sum(case_steps * count for case_steps, count in pairs), max(flown, default=0.0))

    @property
    def memory_bytes(self) -> float:
        """The estimated peak memory (bytes): the case flying, at every step, and those judged, thinned."""
        return VALIDATION_BASE_BYTES + self.case_steps * CASE_FLIGHT_STEP_BYTES + self.steps * KEPT_FLIGHT_STEP_BYTES


def cases_message(what: str, cases: float, limits: Limits, detail: str = "") -> str | None:
    """``{what} {cases} cases{detail}, more than the limit ... (--max-cases)``, or None within the limit."""
    if cases <= limits.max_cases:
        return None
    return too_many(lambda n: f"{what} {n} cases{detail}", cases, limits.max_cases, OPTION_NAMES["max_cases"])


def validation_messages(subject: str, estimate: ValidationEstimate, limits: Limits) -> list[str]:
    """The refusals of the validation cases of ``estimate`` past ``limits`` (empty within them).

    ``subject`` names the cases: ``the case``, ``the grid's 20 cases``.
    """
    messages = []
    if estimate.steps > limits.max_steps:
        flown = f"steps (JSBSim's and our models' flights, at {JSBSIM_DT_S:.4g} s)"
        messages.append(
            too_many(
                lambda n: f"{subject} would fly {n} {flown}",
                estimate.steps,
                limits.max_steps,
                OPTION_NAMES["max_steps"],
            )
        )
    if estimate.memory_bytes > limits.max_memory_bytes:
        parts = (
            f"(the longest case's {estimate.case_steps:.3g} flight steps at {format_bytes(CASE_FLIGHT_STEP_BYTES)}, "
            f"{estimate.steps:.3g} in all kept at {format_bytes(KEPT_FLIGHT_STEP_BYTES)})"
        )
        need = estimate.memory_bytes
        messages.append(
            too_large(lambda n: f"{subject} would need about {n} of memory {parts}", need, limits.max_memory_bytes)
        )
    return messages


# --- calibration -------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class CalibrationEstimate:
    """What ``flightsim calibrate`` will cost, estimated from its envelope before JSBSim trims.

    Each of ``conditions`` (altitude x weight) is trimmed at ``speeds`` and then up to ``search_trims`` more
    (the bisection for its slowest trim); one more trim is the reference. The thrust table is ``throttles`` x
    ``airspeeds`` x ``altitudes`` steady-state thrusts, each a value of the preset written from it.
    """

    conditions: int
    speeds: int
    search_trims: int
    throttles: int
    airspeeds: int
    altitudes: int

    @property
    def trims(self) -> int:
        """JSBSim trims: every condition's sweep and stall search, and the reference."""
        return self.conditions * (self.speeds + self.search_trims) + 1

    @property
    def thrusts(self) -> int:
        """Steady-state thrusts of the table: one a grid point."""
        return self.throttles * self.airspeeds * self.altitudes

    @property
    def preset_values(self) -> int:
        """The values of the preset (YAML scalars, lists, mappings): the table's, its axes', the other fields'."""
        table = self.thrusts + self.throttles * self.airspeeds + self.throttles + 1  # thrust[throttle][airspeed]
        axes = self.throttles + self.airspeeds + self.altitudes + 3
        return table + axes + PRESET_OTHER_VALUES

    @property
    def memory_bytes(self) -> float:
        """The estimated peak memory (bytes): the interpreter and JSBSim, the trims kept, the table."""
        return CALIBRATION_BASE_BYTES + self.trims * TRIM_BYTES + self.thrusts * THRUST_SAMPLE_BYTES


def calibration_messages(subject: str, estimate: CalibrationEstimate, limits: Limits) -> list[str]:
    """The refusals of a calibration of ``estimate`` past ``limits``, or past what a preset can hold (empty: none).

    ``subject`` names the aircraft. A preset is read as every YAML file is, up to :data:`INPUT_BASE_VALUES`
    values whatever the options: a table past that would be a preset that no scenario can name.
    """
    messages = []
    if estimate.trims > limits.max_trims:
        sweeps = (
            f"{format_count(estimate.conditions)} x ({format_count(estimate.speeds)} + {estimate.search_trims}) + 1: "
            f"every speed at each altitude and weight, up to {estimate.search_trims} more in the stall search below "
            "them, and the reference"
        )
        messages.append(
            too_many(
                lambda n: f"{subject}: the calibration would take {n} JSBSim trims ({sweeps})",
                estimate.trims,
                limits.max_trims,
                OPTION_NAMES["max_trims"],
            )
        )
    if estimate.memory_bytes > limits.max_memory_bytes:
        parts = (
            f"{format_count(estimate.trims)} trims at {format_bytes(TRIM_BYTES)}, {format_count(estimate.thrusts)} "
            f"steady-state thrusts at {format_bytes(THRUST_SAMPLE_BYTES)}"
        )
        messages.append(
            too_large(
                lambda n: f"{subject}: the calibration would need about {n} of memory ({parts})",
                estimate.memory_bytes,
                limits.max_memory_bytes,
            )
        )
    if estimate.preset_values > INPUT_BASE_VALUES:
        grid = (
            f"{estimate.throttles} throttles x {format_count(estimate.airspeeds)} airspeeds x "
            f"{format_count(estimate.altitudes)} altitudes"
        )
        messages.append(
            f"{subject}: the thrust table would hold {format_count(estimate.thrusts)} steady-state thrusts ({grid}), "
            f"and its preset {format_count(estimate.preset_values)} values, more than the "
            f"{format_count(INPUT_BASE_VALUES)} that flightsim reads from a file: give fewer --table-altitude, or a "
            "larger --table-speed-step"
        )
    return messages
