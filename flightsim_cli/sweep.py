"""``flightsim sweep``: every run of a sweep file flown, its figures gathered in one table.

The runs are built and validated first, all of them (:mod:`flightsim_cli.sweep_file`), then flown in
chunks of :data:`CHUNK_RUNS`, in run order, each as ``flightsim run`` flies its scenario
(:func:`~flightsim_cli.runner.simulate_scenario`). A row holds ``run``, one column per varied field (its SI
value, named as the sweep file writes it), then the summary figures of ``flightsim run --summary-json``
(:data:`FIGURES`: the wall time and the scenario's name are left out, so that the table is the same bytes
for the same input). A run whose simulation diverges is a row with termination ``diverged``, its model and empty
figures; the sweep goes on.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import yaml

from flightsim_cli.atomic_files import atomic_output
from flightsim_cli.core.simulation import SimulationDivergedError
from flightsim_cli.file_names import one_line
from flightsim_cli.limits import (
    FIGURE_BYTES,
    KEPT_COMMAND_BYTES,
    KEPT_RUN_BYTES,
    MAX_KEPT_BYTES,
    SWEEP_BASE_BYTES,
    SWEEP_RUN_BYTES,
    Limits,
    format_bytes,
    format_count,
)
from flightsim_cli.runner import flown_summary
from flightsim_cli.scenario import Scenario, scenario_from_document
from flightsim_cli.summary import RunSummary
from flightsim_cli.sweep_file import SweepPlan, SweepRuns, run_errors
from flightsim_cli.yaml_source import ConfigError, Document, InputFileError

CHUNK_RUNS = 64  # runs flown between two progress reports (and kept whole when interrupted)
DASK_CHUNK_RUNS = 512  # runs of one Dask task: each task costs the scheduler and the workers some ms of CPU (when
#   measured, a 10,000-run sweep on two local workers was a sixth faster in chunks of 500 than in chunks of 64)
FIGURES = tuple(name for name in RunSummary.__dataclass_fields__ if name not in ("scenario", "wall_time_s"))
DIVERGED = "diverged"
MAX_REPORTED_RUNS = 3  # failing runs whose problems are listed; the others are counted


@dataclass(frozen=True)
class SweepTable:
    """The sweep's result: ``columns`` (names) and ``rows`` (one per finished run, in run order)."""

    columns: tuple[str, ...]
    rows: tuple[tuple[Any, ...], ...]

    def column(self, name: str) -> list[Any]:
        """The values of column ``name``, run by run."""
        index = self.columns.index(name)
        return [row[index] for row in self.rows]


class ChunkReport(NamedTuple):
    """What building a chunk's scenarios found.

    Each failing run with its problems (as the sweep file's), and the integration steps of the runs that built.
    """

    failures: tuple[tuple[int, tuple[ConfigError, ...]], ...]
    steps: int


@dataclass(frozen=True)
class BuiltChunk:
    """The runs of ``chunk`` built and checked, and the report.

    ``scenarios`` holds their scenarios (None for a run that failed), or is None when they are not kept
    (:func:`keeps_scenarios`): :func:`fly_built` builds them again, with ``limits``.
    """

    chunk: range
    scenarios: tuple[Scenario | None, ...] | None
    report: ChunkReport
    limits: Limits


def kept_bytes(plan: SweepPlan) -> int:
    """The estimated memory (bytes) of every run's scenario, kept from its check until it flies.

    :data:`~flightsim_cli.limits.KEPT_RUN_BYTES` a run and :data:`~flightsim_cli.limits.KEPT_COMMAND_BYTES` a
    command of the base's script.
    """
    controls = plan.base.data.get("controls") if isinstance(plan.base.data, dict) else None
    script = controls.get("script") if isinstance(controls, dict) else None
    commands = len(script) if isinstance(script, list) else 0
    return plan.run_count * (KEPT_RUN_BYTES + KEPT_COMMAND_BYTES * commands)


def sweep_memory(plan: SweepPlan, *, figure: bool, keep: bool) -> tuple[float, str]:
    """The estimated peak memory (bytes) of a sweep in this process, and what grows with it, for a message.

    :data:`~flightsim_cli.limits.SWEEP_BASE_BYTES` (and the figure's), then
    :data:`~flightsim_cli.limits.SWEEP_RUN_BYTES` a run, and with ``keep`` the runs' scenarios
    (:func:`kept_bytes`). Each run's own flight is checked on its own, as the sweep flies it.
    """
    fixed = SWEEP_BASE_BYTES + (FIGURE_BYTES if figure else 0)
    kept = kept_bytes(plan) if keep else 0
    parts = (
        f"{format_bytes(fixed)} for the process{' and its figure' if figure else ''}, "
        f"then {format_count(plan.run_count)} runs at {format_bytes(SWEEP_RUN_BYTES)}"
        + (f" and their scenarios kept, {format_bytes(kept)}" if kept else "")
    )
    return fixed + plan.run_count * SWEEP_RUN_BYTES + kept, parts


def keeps_scenarios(plan: SweepPlan, limits: Limits, *, figure: bool) -> bool:
    """Whether the sweep keeps its runs' scenarios from their check until they fly (else builds them twice).

    It does while they come to at most :data:`~flightsim_cli.limits.MAX_KEPT_BYTES` and the sweep with them is
    within ``--max-memory``; else each chunk is built again when it flies, and the sweep's memory grows only by
    its table however many runs it has.
    """
    need, _ = sweep_memory(plan, figure=figure, keep=True)
    return kept_bytes(plan) <= MAX_KEPT_BYTES and need <= limits.max_memory_bytes


def build_chunk(runs: SweepRuns, chunk: range, limits: Limits, *, keep: bool = True) -> BuiltChunk:
    """Build and check the scenario of every run of ``chunk``, as ``flightsim check`` checks a file.

    Its memory is checked as the sweep flies it, without a log (:func:`logged_run_failures` checks the runs
    of ``--logs`` with theirs). A failing run's problems are put at its ``vary`` line
    (:func:`~flightsim_cli.sweep_file.run_errors`). On Dask a worker does this, and with ``keep`` the chunk
    stays in that worker's memory for its flights.
    """
    scenarios: list[Scenario | None] = []
    failures: list[tuple[int, tuple[ConfigError, ...]]] = []
    steps = 0
    base: frozenset[ConfigError] | None = None  # the base scenario's own problems, found at the first failure
    model_entry = runs.plan.model_entry
    for run in chunk:
        try:
            scenario = scenario_from_document(
                runs.document(run), limits, plot=False, logged=False, model_varied_by=model_entry
            )
        except InputFileError as error:
            base = base_problems(runs, limits) if base is None else base
            failures.append((run, tuple(run_errors(runs, run, error, base))))
            scenarios.append(None)
        else:
            refused = jsbsim_refusal(runs, scenario)
            if refused is not None:
                failures.append((run, tuple(run_errors(runs, run, refused))))
                scenarios.append(None)
                continue
            scenarios.append(scenario)
            steps += scenario.estimate(figure=False).steps
    return BuiltChunk(chunk, tuple(scenarios) if keep else None, ChunkReport(tuple(failures), steps), limits)


def jsbsim_refusal(runs: SweepRuns, scenario: Scenario) -> InputFileError | None:
    """Why JSBSim cannot fly a model-jsbsim run (its set-up and trim, as the flight will do them), else None.

    The problem is put at the base scenario's line of the field to blame, as ``flightsim run`` says it of a single file
    (and :func:`~flightsim_cli.sweep_file.run_errors` then at the ``vary`` entry that varies it).
    """
    if scenario.model_name != "jsbsim":
        return None
    from flightsim_cli.validation.jsbsim_scenario import (  # noqa: PLC0415
        ScenarioRefusedError,
        check_scenario,
        refused_problem,
    )

    try:
        check_scenario(scenario)
    except ScenarioRefusedError as error:
        return InputFileError([refused_problem(error, runs.plan.base)])
    return None


def logged_run_failures(runs: SweepRuns, logged: Sequence[int], limits: Limits) -> ChunkReport:
    """The runs of ``--logs`` checked again with their logs (their memory), as :func:`build_chunk` reports them."""
    failures = []
    for run in logged:
        try:
            scenario_from_document(runs.document(run), limits, plot=False)
        except InputFileError as error:
            failures.append((run, tuple(run_errors(runs, run, error))))
    return ChunkReport(tuple(failures), 0)


def chunk_report(built: BuiltChunk) -> ChunkReport:
    """The report of a built chunk (on Dask, what comes back of it: the scenarios stay where they were built)."""
    return built.report


def base_problems(runs: SweepRuns, limits: Limits) -> frozenset[ConfigError]:
    """The problems of the sweep's base scenario as it is written (none if it is valid by itself)."""
    base = runs.plan.base
    try:  # a copy: the loader adds its problems to the document's list
        scenario_from_document(Document(base.path, base.text, base.data, base.lines), limits, plot=False, logged=False)
    except InputFileError as error:
        return frozenset(error.errors)
    return frozenset()


def raise_failures(runs: SweepRuns, reports: Sequence[ChunkReport]) -> None:
    """Raise :class:`InputFileError` if a run failed.

    The error holds the problems of the first :data:`MAX_REPORTED_RUNS` failing runs (in run order), then a
    line counting the others; a problem of the base scenario itself (every run's) is given once.
    """
    failures = [failure for report in reports for failure in report.failures]
    if not failures:
        return
    problems = list(
        dict.fromkeys(problem for _, run_problems in failures[:MAX_REPORTED_RUNS] for problem in run_problems)
    )
    if len(failures) > MAX_REPORTED_RUNS:
        more = f"{len(failures) - MAX_REPORTED_RUNS} more of the {len(runs.inserted)} runs fail too"
        problems.append(ConfigError(str(runs.plan.path), runs.plan.vary_line, "vary", more))
    raise InputFileError(problems)


def build_all(runs: SweepRuns, limits: Limits, *, keep: bool) -> tuple[list[BuiltChunk], list[ChunkReport]]:
    """Every run built and checked in this process, by chunks (``keep``: their scenarios kept), and their reports.

    The reports are for :func:`raise_failures`.
    """
    built = [build_chunk(runs, chunk, limits, keep=keep) for chunk in chunks(len(runs.inserted))]
    return built, [b.report for b in built]


def built_scenarios(built: BuiltChunk, runs: SweepRuns) -> tuple[Scenario | None, ...]:
    """The scenarios of a built chunk: kept, or built again (the same documents, so the same scenarios)."""
    if built.scenarios is not None:
        return built.scenarios
    again = build_chunk(runs, built.chunk, built.limits).scenarios
    assert again is not None  # built with keep
    return again


def fly(scenario: Scenario) -> tuple[Any, ...]:
    """The figures (:data:`FIGURES`) of one run, or a ``diverged`` row: its model, and empty figures.

    A flight stopped by Ctrl-C (or SIGTERM) ends as ``interrupted``, a partial flight: that stops the sweep
    (``KeyboardInterrupt``), whose finished chunks are kept; it is never a row.
    """
    try:
        figures = flown_summary(scenario).as_dict()  # its wall time 0: it is not in the table
    except SimulationDivergedError:
        known = {"termination": DIVERGED, "model": scenario.model_name}  # what the run is, without a flight
        return tuple(known.get(name) for name in FIGURES)
    if figures["termination"] == "interrupted":
        raise KeyboardInterrupt
    return tuple(figures[name] for name in FIGURES)


def column_names(runs: SweepRuns) -> tuple[str, ...]:
    """The table's columns: ``run``, the varied fields as written, then :data:`FIGURES`."""
    return ("run", *(v.written for v in runs.plan.variations), *FIGURES)


def chunks(run_count: int, size: int | None = None) -> list[range]:
    """The runs in chunks of ``size`` runs (default :data:`CHUNK_RUNS`), in order."""
    size = size or CHUNK_RUNS
    return [range(first, min(first + size, run_count)) for first in range(0, run_count, size)]


def row(runs: SweepRuns, run: int, scenario: Scenario) -> tuple[Any, ...]:
    """Run ``run``'s row: its number, its varied values (SI) and the figures of its flight."""
    return (run, *(column[run] for column in runs.columns), *fly(scenario))


def fly_built(runs: SweepRuns, built: BuiltChunk) -> list[tuple[Any, ...]]:
    """The rows of the runs of a built chunk, all of whose scenarios built (on Dask, where it was built)."""
    scenarios = built_scenarios(built, runs)
    return [row(runs, run, scenario) for run, scenario in zip(built.chunk, scenarios, strict=True) if scenario]


def fly_all(
    runs: SweepRuns, built: Sequence[BuiltChunk], progress: Callable[[int], None] | None = None
) -> tuple[SweepTable, bool]:
    """Fly every built chunk in order, in this process; returns the table and whether Ctrl-C stopped it.

    Stopped, the table holds the runs of the chunks finished before.
    """
    rows: list[tuple[Any, ...]] = []
    try:
        for chunk in built:
            rows.extend(fly_built(runs, chunk))
            if progress is not None:
                progress(len(rows))
    except KeyboardInterrupt:
        return SweepTable(column_names(runs), tuple(rows)), True
    return SweepTable(column_names(runs), tuple(rows)), False


def build_on_dask(
    runs: SweepRuns, limits: Limits, client: Any, *, keep: bool
) -> tuple[Any, list[Any], list[ChunkReport]]:
    """Build every chunk's scenarios on a Dask ``client``'s workers.

    Returns the plan's future, each built chunk's future and the chunks' reports (gathered; the scenarios stay
    on the workers that built them, for :func:`fly_on_dask`).
    """
    plan = client.scatter(runs, broadcast=True)
    tasks = chunks(len(runs.inserted), DASK_CHUNK_RUNS)
    built = [client.submit(build_chunk, plan, chunk, limits, keep=keep, pure=False) for chunk in tasks]
    reports = client.gather([client.submit(chunk_report, b, pure=False) for b in built])
    return plan, built, reports


def fly_on_dask(
    runs: SweepRuns, plan: Any, built: list[Any], client: Any, progress: Callable[[int], None] | None = None
) -> tuple[SweepTable, bool]:
    """Fly every built chunk (:func:`build_on_dask`) where it was built; returns the table and whether stopped.

    Rows come back per chunk and are put in run order, so the table is the same whatever the workers and the
    order in which they finish. Stopped by Ctrl-C, the table holds the chunks finished by then (in run order)
    and the others are cancelled.
    """
    from distributed import as_completed  # noqa: PLC0415 - Dask only for a sweep that asks for it

    futures = [client.submit(fly_built, plan, chunk, pure=False) for chunk in built]
    done: dict[int, list[tuple[Any, ...]]] = {}
    index = {future.key: i for i, future in enumerate(futures)}
    try:
        for future in as_completed(futures):
            done[index[future.key]] = future.result()
            if progress is not None:
                progress(sum(len(rows) for rows in done.values()))
    except KeyboardInterrupt:
        client.cancel(futures)
        rows = tuple(r for i in sorted(done) for r in done[i])
        return SweepTable(column_names(runs), rows), True
    return SweepTable(column_names(runs), tuple(r for i in sorted(done) for r in done[i])), False


def csv_text(table: SweepTable) -> str:
    """The table as CSV: floats as Python's shortest repr (they read back exactly), None as an empty field."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(table.columns)
    for row in table.rows:
        writer.writerow(["" if value is None else repr(value) if isinstance(value, float) else value for value in row])
    return buffer.getvalue()


def write_csv(path: Path, table: SweepTable) -> None:
    """Write the table as CSV to ``path`` (atomic)."""
    with atomic_output(path, "w") as stream:
        stream.write(csv_text(table))


def arrow_table(table: SweepTable) -> Any:
    """The table as a pyarrow table (what :func:`write_parquet` writes): built before any file is written.

    Numbers are float64, or int64 where every value is a whole number within int64; whole numbers beyond it
    (a grid of huge seeds) are text, exactly as the CSV writes them; text is text.
    """
    import pyarrow as pa  # noqa: PLC0415 - pyarrow is large: only a sweep that writes a table loads it

    declared = {"run": pa.int64(), **{name: _FIGURE_TYPES[name](pa) for name in FIGURES}}
    return pa.table(
        {
            name: _declared_array(pa, declared[name], table.column(name))
            if name in declared
            else _arrow_array(pa, table.column(name))
            for name in table.columns
        }
    )


# The Arrow type of each figure, by its type in RunSummary: the same whatever the values (a sweep in which no
# run touches the ground, or every run diverges, still has ground_contact_time_s and steps as numbers).
_ARROW_TYPES: dict[str, Callable[[Any], Any]] = {
    "str": lambda pa: pa.string(),
    "int": lambda pa: pa.int64(),
    "float": lambda pa: pa.float64(),
    "float | None": lambda pa: pa.float64(),
}
_FIGURE_TYPES = {name: _ARROW_TYPES[str(RunSummary.__dataclass_fields__[name].type)] for name in FIGURES}


def _declared_array(pa: Any, arrow_type: Any, values: list[Any]) -> Any:
    """``values`` (None for an empty figure) as an array of ``arrow_type``: a figure's, or the run number's."""
    if arrow_type == pa.float64():
        values = [None if v is None else float(v) for v in values]
    return pa.array(values, type=arrow_type)


def write_parquet(path: Path, arrow: Any) -> None:
    """Write :func:`arrow_table`'s table as Parquet to ``path`` (atomic)."""
    import pyarrow.parquet as pq  # noqa: PLC0415

    with atomic_output(path) as stream:
        pq.write_table(arrow, stream, compression="zstd")


INT64_RANGE = range(-(2**63), 2**63)


def _arrow_array(pa: Any, values: list[Any]) -> Any:
    present = [v for v in values if v is not None]
    if present and all(isinstance(v, int) and not isinstance(v, bool) for v in present):
        if all(v in INT64_RANGE for v in present):
            return pa.array(values, type=pa.int64())
        return pa.array([None if v is None else str(v) for v in values], type=pa.string())
    if present and all(isinstance(v, int | float) and not isinstance(v, bool) for v in present):
        return pa.array([None if v is None else float(v) for v in values], type=pa.float64())
    if present and all(isinstance(v, bool) for v in present):
        return pa.array(values, type=pa.bool_())
    return pa.array([None if v is None else str(v) for v in values], type=pa.string())


def run_document_text(runs: SweepRuns, run: int, name: str) -> str:
    """The YAML of run ``run``'s scenario as a file of its own, named ``name`` (for its log).

    Its first line is a comment of one line, whatever the sweep file's name holds (a newline: escaped).
    """
    data = dict(runs.document(run).data)
    data["name"] = name
    header = f"# run {run} of the sweep {one_line(runs.plan.path.name)}: {runs.describe(run)}\n"
    return header + yaml.safe_dump(data, sort_keys=False, allow_unicode=True, width=100)


def numeric(values: Sequence[Any]) -> list[float]:
    """``values`` as floats, NaN where a value is not a number (a diverged run's empty figure).

    A whole number beyond the largest float (a grid of huge seeds: ``10**400``) has no place on an axis: NaN.
    """
    return [_as_float(v) for v in values]


def _as_float(value: Any) -> float:
    """``value`` as a float; NaN for what is not a number or a whole number beyond the largest float."""
    if not isinstance(value, int | float) or isinstance(value, bool):
        return math.nan
    try:
        return float(value)
    except OverflowError:
        return math.nan
