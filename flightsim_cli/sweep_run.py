"""What ``flightsim sweep`` does once its options are read (:mod:`flightsim_cli.sweep_cli` holds the options).

Writes ``DIR/NAME.csv`` and ``DIR/NAME.parquet`` (a row per run: :mod:`flightsim_cli.sweep`), the figure
``DIR/NAME.png`` of ``--outcome`` over the varied fields, and with ``--logs`` the chosen runs' scenarios
and logs in ``DIR/NAME-runs/`` (each log what ``flightsim run`` writes for that scenario file; the runs by
number or by figure: :mod:`flightsim_cli.sweep_logs`).
"""

from __future__ import annotations

import os
import signal
import sys
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import Any, NoReturn, TypeVar

import click

from flightsim_cli import interruption
from flightsim_cli.atomic_files import (
    OutputsInterrupted,
    OutputWriteError,
    atomic_output,
    folder_problem,
    output_problem,
    outputs_in_turn,
    remove_outdated,
    this_runs,
    write_failure,
)
from flightsim_cli.cli_common import EXIT_FAILED, check_distinct, check_outputs, counted, fail, input_replaced
from flightsim_cli.file_names import PARTIAL_SUFFIX, name_problem, one_line, shown_name
from flightsim_cli.interruption import stopped
from flightsim_cli.limits import OPTION_NAMES, Limits, format_count, too_large, too_many
from flightsim_cli.runner import run_scenario
from flightsim_cli.scenario import load_scenario, scenario_from_document
from flightsim_cli.sweep import (
    FIGURES,
    ChunkReport,
    SweepTable,
    arrow_table,
    build_all,
    build_on_dask,
    column_names,
    fly_all,
    fly_on_dask,
    keeps_scenarios,
    logged_run_failures,
    numeric,
    raise_failures,
    run_document_text,
    sweep_memory,
    write_csv,
    write_parquet,
)
from flightsim_cli.sweep_file import SweepPlan, SweepRuns, expand, load_sweep
from flightsim_cli.sweep_logs import LogItem, LogsError, chosen_runs, numbered_runs, parse_logs, unmatched
from flightsim_cli.yaml_source import InputFileError, parse_document

_ENDINGS = {"duration": "flew the duration", "ground_contact": "reached the ground", "diverged": "diverged"}
SCHEDULER_TIMEOUT_S = 10  # s: how long to wait for a --scheduler to answer
WORKERS_PER_CPU = 4  # -j: the most local workers for each usable CPU (max_local_workers)
T = TypeVar("T")
OUTCOMES = tuple(f for f in FIGURES if f not in ("termination", "model"))  # what --outcome may plot


def run_sweep(
    sweep_file: Path,
    output_dir: Path,
    logs: str | None,
    outcome: str,
    jobs: int,
    scheduler: str | None,
    no_plot: bool,
    quiet: bool,
    limits: Limits,
) -> None:
    """``flightsim sweep``: build and check every run, fly them, write the tables, the figure and the logs."""
    if outcome not in OUTCOMES:
        fail(f"{sweep_file}: --outcome {outcome!r}: not a figure of a run; one of {', '.join(OUTCOMES)}")
    if scheduler is None and jobs > (most := max_local_workers()):
        fail(
            f"-j {jobs}: a local cluster has at most {most} workers here, {WORKERS_PER_CPU} for each of this "
            "machine's usable CPUs (each worker is a process that loads flightsim and numba)"
        )
    plan = _load(sweep_file, limits)
    keep = _memory_plan(plan, limits, figure=not no_plot)
    runs = expand(plan)
    _check_steps_early(plan, runs, limits)
    items = _log_items(sweep_file, logs, runs, limits)
    logged = numbered_runs(items)
    paths = _outputs(output_dir, plan.name)
    run_dir = output_dir / f"{plan.name}-runs"
    _check_folder(output_dir)
    tables = [paths[name] for name in _table_names(no_plot)]
    check_outputs(tables)
    check_distinct(tables, _inputs(plan))
    for problem in _run_file_problems(runs, logged, run_dir):
        fail(f"{sweep_file}: --logs {logs!r}: {problem}")
    if jobs == 1 and scheduler is None:
        with _stopped_before_flights(sweep_file, plan):
            built_chunks = _checked(plan, runs, limits, lambda: build_all(runs, limits, keep=keep))
            _check_logged(plan, runs, (logs, logged), run_dir, limits)
        with _progress(plan.run_count, quiet) as progress:
            table, interrupted = fly_all(runs, built_chunks, progress)
    else:
        try:
            with dask_client(jobs, scheduler) as client:
                with _stopped_before_flights(sweep_file, plan):
                    future_plan, built = _checked(
                        plan, runs, limits, lambda: _built_on_dask(runs, limits, client, keep)
                    )
                    _check_logged(plan, runs, (logs, logged), run_dir, limits)
                with _progress(plan.run_count, quiet) as progress:
                    table, interrupted = fly_on_dask(runs, future_plan, built, client, progress)
        except Exception as error:  # a cluster with no workers, or that lost one: one line, no traceback
            reason = f"{type(error).__name__}: {one_line(str(error))}" if str(error) else type(error).__name__
            fail(f"{sweep_file}: the Dask cluster failed, no output written: {reason}", EXIT_FAILED)
    if interrupted:
        _keep_finished(sweep_file, output_dir, plan, table)
    _write_outputs(sweep_file, paths, no_plot, table, lambda: _figure(paths["figure"], plan, runs, table, outcome))
    remove_outdated(_partial_tables(output_dir, plan.name), _inputs(plan))  # a stopped sweep's, of this name
    chosen = _chosen(sweep_file, logs, items, table, limits, paths["csv"])
    for note in [] if quiet else unmatched(items, table):
        click.echo(f"note: {sweep_file}: --logs {note}, so it writes no log", err=True)
    _check_chosen(sweep_file, logs, runs, [k for k in chosen if k not in logged], run_dir, limits, paths["csv"])
    written = _write_runs(sweep_file, runs, chosen, run_dir, limits, tables)
    if not quiet:
        _note_unlogged(sweep_file, written)
        _report(plan, table, paths, no_plot, [log for log in written.values() if isinstance(log, Path)])
    diverged = [f"run {k} {problem}" for k, problem in written.items() if isinstance(problem, str)]
    if diverged:
        fail(f"{sweep_file}: no log of {'; '.join(diverged)}", EXIT_FAILED)


def max_local_workers() -> int:
    """The most worker processes ``-j`` starts: :data:`WORKERS_PER_CPU` for each CPU this process may use.

    Flights keep a CPU busy, so more workers than CPUs only share them; far more (``-j 1000000``) was a
    process growing by 20 MB a second while it started them, until the system stopped it.
    """
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return WORKERS_PER_CPU * max(1, usable or 1)


def _built_on_dask(
    runs: SweepRuns, limits: Limits, client: Any, keep: bool
) -> tuple[tuple[Any, list[Any]], list[ChunkReport]]:
    """The plan's and the built chunks' futures (the scenarios stay on the workers), and the chunks' reports."""
    future_plan, built, reports = build_on_dask(runs, limits, client, keep=keep)
    return (future_plan, built), reports


def _checked(plan: SweepPlan, runs: SweepRuns, limits: Limits, build: Callable[[], tuple[T, list[ChunkReport]]]) -> T:
    """What ``build`` built, once every run's scenario is valid and all of them within ``--max-steps``.

    A failing run is exit 2 with its problems at its ``vary`` line; too many steps exit 2 too.
    """
    built, reports = build()
    try:
        raise_failures(runs, reports)
    except InputFileError as error:
        click.echo(str(error), err=True)
        raise SystemExit(2) from None
    _refuse_steps(plan, sum(report.steps for report in reports), limits)
    return built


@contextmanager
def dask_client(jobs: int, scheduler: str | None) -> Iterator[Any]:
    """A Dask client: of the cluster at ``scheduler``, or of a local cluster of ``jobs`` worker processes.

    Dask's own log lines are kept off the terminal (the cluster's start and stop, and what its scheduler says of
    workers lost when a signal reaches the whole process group): what fails is the sweep's own line. A
    scheduler that cannot be reached is one line and exit 2. A local cluster's workers are forked from a server
    started first (:func:`_start_fork_server`), where the platform has one.
    """
    forked = scheduler is None and _start_fork_server()  # before this process imports Dask: both import it at once
    import logging  # noqa: PLC0415

    import dask  # noqa: PLC0415 - Dask only for a sweep that asks for it
    from distributed import Client, LocalCluster  # noqa: PLC0415

    distributed_loggers = [n for n in logging.root.manager.loggerDict if n.startswith("distributed.")]
    for name in ["distributed", *distributed_loggers, CALLBACK_LOGGER]:  # some have a level of their own
        logging.getLogger(name).setLevel(logging.CRITICAL + 1)
    if scheduler is not None:
        with _scheduler_client(scheduler, Client) as client:
            yield client
        return
    quiet_workers = {f"distributed.nanny.pre-spawn-environ.{name}": v for name, v in WORKER_ENVIRON.items()}
    start = {"distributed.worker.multiprocessing-method": "forkserver"} if forked else {}
    with tempfile.TemporaryDirectory(prefix="flightsim-dask-") as scratch:  # the workers' space, removed after
        settings = {**quiet_workers, **start, "temporary-directory": scratch}  # no dask-scratch-space in TMPDIR
        with _silent_when_stopped(), _interrupts_ignored(), dask.config.set(settings):  # the workers ignore SIGINT
            cluster = LocalCluster(n_workers=jobs, **LOCAL_CLUSTER_OPTIONS)
        with cluster, Client(cluster) as client, _silent_when_stopped():
            yield client


# What a local cluster's workers start with: Dask's loggers quiet (theirs too), as Dask reads it when imported.
WORKER_ENVIRON = {"DASK_LOGGING__DISTRIBUTED": "critical"}
# What the server that a local cluster's workers are forked from imports once (_start_fork_server).
WORKER_PRELOAD = ("distributed", "flightsim_cli.sweep")


def _start_fork_server() -> bool:
    """Start the server that a local cluster's workers are forked from, with :data:`WORKER_PRELOAD` imported.

    Spawned, each worker imported Dask and flightsim itself once this process had imported Dask and started
    the cluster: most of what ``-j`` costs whatever the sweep (``make bench``'s "Dask's fixed cost"). The
    server imports them while this process imports Dask, and each worker is then a fork of it. It is started
    with SIGINT ignored (:func:`_interrupts_ignored`), which its forks keep, and with :data:`WORKER_ENVIRON`,
    which Dask reads as it is imported. Returns whether it runs: not where the platform has no fork server
    (Windows), nor where it cannot be started (a temporary folder that cannot be written); the workers are
    then spawned. In one process, later clusters fork from the same server.
    """
    import multiprocessing  # noqa: PLC0415 - only for a local cluster
    import multiprocessing.forkserver  # noqa: PLC0415

    if "forkserver" not in multiprocessing.get_all_start_methods():
        return False
    multiprocessing.set_forkserver_preload(list(WORKER_PRELOAD))
    try:
        with _interrupts_ignored(), _environment(WORKER_ENVIRON):
            multiprocessing.forkserver.ensure_running()
    except OSError:
        return False
    return True


@contextmanager
def _environment(values: dict[str, str]) -> Iterator[None]:
    """``values`` in this process's environment within the block (what a process started there inherits)."""
    before = {name: os.environ.get(name) for name in values}
    os.environ.update(values)
    try:
        yield
    finally:
        for name, value in before.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


# A local cluster's workers are processes of one thread each, with no dashboard. The scheduler still serves
# HTTP (its health and metrics routes), by default at port 8787: where another cluster holds that port, Dask
# moved to another one with a UserWarning of four lines on the terminal. ":0" lets the system choose a free port.
LOCAL_CLUSTER_OPTIONS: dict[str, Any] = {
    "threads_per_worker": 1,
    "processes": True,
    "dashboard_address": None,
    "scheduler_kwargs": {"dashboard_address": ":0"},
}
DASK_LOGGERS = ("distributed", "tornado", "asyncio")  # what Dask and its event loop log through
# Silenced from the start, with Dask's own: where the event loop logs an exception of a callback. A Ctrl-C while
# the client waits in Dask's sync() ran its cancel callback before the future it cancels was set (distributed
# 2026.11.0: NameError, free variable 'future'), a traceback on the terminal before the sweep's one line.
CALLBACK_LOGGER = "tornado.application"


@contextmanager
def _silent_when_stopped() -> Iterator[None]:
    """Dask's loggers silenced once the block is left by an exception (Ctrl-C, SIGTERM), before the cluster closes.

    Closing a cluster whose tasks were cancelled, or that was still starting, makes Dask and its event loop log
    errors and "Task exception was never retrieved" tracebacks by the dozen: what they say of the tasks this
    command cancelled is not the user's concern, and the command's own line says what happened. A cluster
    stopped while starting is closed here, so that Dask's own closing of it at exit does not fail noisily.
    """
    try:
        yield
    except BaseException:
        import logging  # noqa: PLC0415 - as dask_client's

        from distributed.deploy.spec import SpecCluster  # noqa: PLC0415 - first: importing Dask sets its log levels

        for name in DASK_LOGGERS:
            logging.getLogger(name).setLevel(logging.CRITICAL + 1)
        _close_unclosed_clusters(SpecCluster)
        raise


def _close_unclosed_clusters(spec_cluster: Any) -> None:
    """Close every local cluster not closed yet (its workers stop), quietly: what Dask's atexit would try.

    One stopped while its workers were starting cannot be closed (Dask asserts they have started): it is closed
    as far as it goes, and left out of Dask's atexit, which would fail the same way with a traceback. Its worker
    processes are daemonic: they are stopped when this process ends. ``spec_cluster``: Dask's ``SpecCluster``.
    """
    for cluster in list(spec_cluster._instances):
        if str(getattr(cluster, "status", "")) == "Status.closed":
            continue
        with suppress(Exception):
            cluster.close(timeout=10)
        cluster.shutdown_on_close = False  # closed as far as it can be: Dask's atexit would raise on it


@contextmanager
def _scheduler_client(scheduler: str, client_class: Any) -> Iterator[Any]:
    """A client of the scheduler at ``scheduler``; one line and exit 2 if it is not one that answers.

    The address is ``tcp://HOST:PORT`` (the option refuses any other before the sweep is read). Dask's own
    handshake is tried first, within :data:`SCHEDULER_TIMEOUT_S`: a server that is not Dask's could
    otherwise hold the client forever (one that never answers) or send what Dask reads as a frame of
    exabytes (a web server).
    """
    try:
        _handshake(scheduler)
        client = client_class(scheduler, timeout=SCHEDULER_TIMEOUT_S)
    except Exception as error:  # whatever a wrong address or a server not Dask's gives: one line
        reason = str(error) or type(error).__name__
        fail(f"--scheduler {scheduler}: cannot reach the Dask scheduler: {one_line(reason)}")
    with client:
        yield client


def _handshake(address: str) -> None:
    """Dask's handshake with ``address``, within :data:`SCHEDULER_TIMEOUT_S` whatever the other end does."""
    import asyncio  # noqa: PLC0415
    import socket  # noqa: PLC0415

    from distributed.comm import connect  # noqa: PLC0415
    from distributed.comm.addressing import parse_address, parse_host_port  # noqa: PLC0415

    scheme, location = parse_address(address)
    if scheme in ("tcp", "tls"):  # a port nothing listens on is refused at once: Dask would retry to the timeout
        try:
            socket.create_connection(parse_host_port(location), timeout=SCHEDULER_TIMEOUT_S).close()
        except OSError as error:
            raise ConnectionError(error.strerror or str(error)) from None

    async def shake() -> None:
        comm = await connect(address, timeout=SCHEDULER_TIMEOUT_S)
        await comm.close()

    try:
        asyncio.run(asyncio.wait_for(shake(), SCHEDULER_TIMEOUT_S))
    except TimeoutError:
        raise TimeoutError(f"no answer in {SCHEDULER_TIMEOUT_S} s") from None


@contextmanager
def _interrupts_ignored() -> Iterator[None]:
    """SIGINT ignored while the block runs: what the local cluster's worker processes start with, for good.

    A Ctrl-C at a terminal interrupts the whole foreground process group: the workers too, whose Dask event
    loops would each print a KeyboardInterrupt traceback. A process started while SIGINT is ignored keeps it
    ignored across exec, and Python then installs no handler of its own (nor does asyncio's runner, which
    Dask's workers run in): they never see a Ctrl-C. This process does, once the cluster is up: it stops the
    sweep and closes the cluster, which stops them. (Measured: the workers' masks are not this thread's, so
    blocking the signal instead does not reach them.) A Ctrl-C in the second or two the cluster takes to
    start is not seen; the next one is.
    """
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def _check_logged(plan: SweepPlan, runs: SweepRuns, logs: tuple[str, list[int]], run_dir: Path, limits: Limits) -> None:
    """Exit 2 if a run of ``--logs`` fails with its log (its memory) or cannot fly from a file of its own.

    ``logs``: the option as written and its numbered runs. Checked once every run has built without its log.
    """
    text, logged = logs
    _checked(plan, runs, limits, lambda: (None, [logged_run_failures(runs, logged, limits)]))
    for problem in _own_file_problems(runs, logged, run_dir, limits):
        fail(f"{plan.path}: --logs {text!r}: {problem}")


def _check_steps_early(plan: SweepPlan, runs: SweepRuns, limits: Limits) -> None:
    """Refuse a sweep past ``--max-steps`` before its runs are built, when every run takes the first one's steps.

    That is when neither ``duration`` nor ``dt`` is varied: then the first run's steps times the runs is the
    sweep's work, and a sweep too large is refused at once rather than after building every run (a 40,000-run
    sweep took 10 s to build). A first run that does not build is reported with the others, later.
    """
    if any(v.path[0] in ("duration", "dt") for v in plan.variations):
        return
    try:
        first = scenario_from_document(runs.document(0), limits, plot=False, logged=False)
    except InputFileError:
        return
    _refuse_steps(plan, first.estimate(figure=False).steps * plan.run_count, limits)


def _refuse_steps(plan: SweepPlan, total_steps: float, limits: Limits) -> None:
    """Exit 2 if the sweep's ``total_steps`` are past ``--max-steps``."""
    if total_steps > limits.max_steps:
        runs = f"its {format_count(plan.run_count)} runs"
        steps = too_many(
            lambda n: f"{runs} would take {n} integration steps",
            total_steps,
            limits.max_steps,
            OPTION_NAMES["max_steps"],
        )
        fail(f"{plan.path}: {steps}")


def _load(path: Path, limits: Limits) -> SweepPlan:
    try:
        return load_sweep(path, limits.max_runs)
    except InputFileError as error:
        click.echo(str(error), err=True)
        raise SystemExit(2) from None


def _memory_plan(plan: SweepPlan, limits: Limits, *, figure: bool) -> bool:
    """Whether the sweep keeps its runs' scenarios (:func:`~flightsim_cli.sweep.keeps_scenarios`).

    Exit 2, before its runs are expanded, if even without them its estimated memory is past ``--max-memory``.
    """
    if keeps_scenarios(plan, limits, figure=figure):
        return True
    need, parts = sweep_memory(plan, figure=figure, keep=False)
    if need > limits.max_memory_bytes:
        limit = too_large(lambda n: f"the sweep would need about {n} of memory", need, limits.max_memory_bytes)
        fail(f"{plan.path}: {limit}: {parts}")
    return False


def _log_items(path: Path, text: str | None, runs: SweepRuns, limits: Limits) -> list[LogItem]:
    """The items of ``--logs`` (:mod:`flightsim_cli.sweep_logs`), checked before anything flies; exit 2 if wrong.

    None: no ``--logs`` given, no items.
    """
    if text is None:
        return []
    numeric = ["run", *(v.written for v, c in zip(runs.plan.variations, runs.columns, strict=True) if _numbers(c))]
    try:
        items = parse_logs(text, column_names(runs), [*numeric, *OUTCOMES], runs.plan.run_count)
    except LogsError as error:
        fail(f"{path}: --logs {text!r}: {error}")
    _refuse_logs(path, text, len(numbered_runs(items)), limits)
    return items


def _chosen(
    path: Path, text: str, items: list[LogItem], table: SweepTable, limits: Limits, table_path: Path
) -> list[int]:
    """The runs ``--logs`` names, once the table is written; exit 2 past ``--max-logs``, with no log written."""
    chosen = chosen_runs(items, table)
    _refuse_logs(path, text, len(chosen), limits, _tables_kept(table_path))
    return chosen


def _check_chosen(
    path: Path, text: str, runs: SweepRuns, chosen: list[int], run_dir: Path, limits: Limits, table_path: Path
) -> None:
    """Exit 2 if a run chosen from the table cannot have its log (its memory, its files); the tables are written."""
    if not chosen:
        return
    try:
        raise_failures(runs, [logged_run_failures(runs, chosen, limits)])
    except InputFileError as error:
        click.echo(str(error), err=True)
        fail(f"{path}: --logs {text!r}: a run it chooses fails with its log (above){_tables_kept(table_path)}")
    for problem in [*_run_file_problems(runs, chosen, run_dir), *_own_file_problems(runs, chosen, run_dir, limits)]:
        fail(f"{path}: --logs {text!r}: {problem}{_tables_kept(table_path)}")


def _run_file_problems(runs: SweepRuns, logged: list[int], run_dir: Path) -> Iterator[str]:
    """What stops a run of ``logged`` from having its scenario file and log in ``run_dir``, before any is written.

    The folder, and each file's name and kind (:func:`~flightsim_cli.cli_common.check_outputs`'s).
    """
    if logged and (problem := folder_problem(run_dir)) is not None:
        yield f"{run_dir} {problem}"
    for run in logged:
        name = f"{runs.plan.name}-{run}"
        if (problem := name_problem(name)) is not None:
            yield f"run {run}'s file name {shown_name(name)} {problem}"
            continue
        files = (run_dir / f"{name}.yaml", run_dir / f"{name}.mcap", run_dir / f"{name}{PARTIAL_SUFFIX}.mcap")
        yield from (f"{file}: {problem}" for file in files if (problem := output_problem(file)) is not None)
        for file in files:
            if (replaced := input_replaced(file, _inputs(runs.plan))) is not None:
                yield f"{file}: {replaced}; give another -o"


def _inputs(plan: SweepPlan) -> list[Path]:
    """The files a sweep reads that none of its outputs may replace: the sweep file and its base scenario."""
    return [plan.path, plan.base.path]


def _own_file_problems(runs: SweepRuns, logged: list[int], run_dir: Path, limits: Limits) -> Iterator[str]:
    """What stops a run of ``logged``, valid as a run of the sweep, from flying from its own file in ``run_dir``.

    Its scenario is read as that file will be: a preset looked up beside the base scenario is not found there.
    """
    for run in logged:
        name = f"{runs.plan.name}-{run}"
        try:
            scenario_from_document(
                parse_document(run_dir / f"{name}.yaml", run_document_text(runs, run, name)), limits, plot=False
            )
        except InputFileError as error:
            yield f"run {run} cannot be flown from a file of its own in {run_dir} (its preset?): {one_line(str(error))}"


def _check_folder(folder: Path) -> None:
    """Exit 2 if files cannot be put in the output folder: found before the runs fly, not after."""
    if (problem := folder_problem(folder)) is not None:
        fail(f"{folder}: {problem}")


def _tables_kept(table_path: Path) -> str:
    """What a refusal of the runs chosen from the table adds: the tables are written, no log is."""
    return f"; {table_path} and {table_path.with_suffix('.parquet')} hold every run, no log is written"


def _refuse_logs(path: Path, text: str, count: int, limits: Limits, then: str = "") -> None:
    if count > limits.max_logs:
        what = too_many(lambda n: f"--logs {text!r} names {n} runs", count, limits.max_logs, OPTION_NAMES["max_logs"])
        fail(f"{path}: {what}{then}")


def _numbers(column: list[Any]) -> bool:
    return all(isinstance(x, int | float) and not isinstance(x, bool) for x in column)


def _outputs(output_dir: Path, name: str) -> dict[str, Path]:
    return {
        "csv": output_dir / f"{name}.csv",
        "parquet": output_dir / f"{name}.parquet",
        "figure": output_dir / f"{name}.png",
    }


@contextmanager
def _progress(total: int, quiet: bool) -> Iterator[Callable[[int], None] | None]:
    """A progress bar of ``total`` runs on a terminal's stderr while the block flies them: its update, else None.

    The bar is finished when the block ends, however it ends: its line ended and the terminal's cursor, which it
    hides while it draws, shown again (without, the summary followed the bar on its line, and the cursor stayed
    hidden after the command).
    """
    if quiet or not sys.stderr.isatty():
        yield None
        return
    with click.progressbar(length=total, label="runs", file=sys.stderr) as bar:
        yield lambda done: bar.update(done - bar.pos)


def _table_names(no_plot: bool) -> list[str]:
    """The keys of :func:`_outputs` that a sweep writes before its runs' logs."""
    return ["csv", "parquet", *([] if no_plot else ["figure"])]


def _write_runs(
    sweep_file: Path, runs: SweepRuns, chosen: list[int], run_dir: Path, limits: Limits, tables: list[Path]
) -> dict[int, Path | str | None]:
    """:func:`_write_run` of each chosen run, in turn; a stop or a write error says which runs' files are new."""
    written: dict[int, Path | str | None] = {}
    files: list[Path] = []  # the files of the run being written, once each is in place
    try:
        for run in chosen:
            files = []
            written[run] = _write_run(runs, run, run_dir, limits, files)
    except KeyboardInterrupt:
        stopped_at = chosen[len(written)]
        partial = run_dir / f"{runs.plan.name}-{stopped_at}{PARTIAL_SUFFIX}.mcap"
        flown = f" ({partial} may hold its flight up to the interruption)" if partial.exists() else ""
        now = f"run {stopped_at}'s scenario file and log may be this sweep's or earlier ones{flown}"
        left = _runs_left(tables, list(written), now, chosen[len(written) + 1 :], run_dir)
        fail(f"{sweep_file}: {stopped()} while writing the logs: {left}", interruption.exit_code())
    except OSError as error:  # a full disk: the run's scenario file, then its log, each written whole or not at all
        failed = chosen[len(written)]
        what, path = (f"run {failed}'s log", ".mcap") if files else (f"run {failed}'s scenario file", ".yaml")
        now = f"run {failed}'s scenario file is this sweep's, its log" if files else f"run {failed}'s files"
        now += " not written (earlier files, if any, are kept)"
        left = _runs_left(tables, list(written), now, chosen[len(written) + 1 :], run_dir)
        fail(f"{sweep_file}: {write_failure(error, what, run_dir / f'{runs.plan.name}-{failed}{path}')}; {left}",
             EXIT_FAILED)  # fmt: skip
    return written


def _runs_left(tables: list[Path], done: list[int], now: str, rest: list[int], run_dir: Path) -> str:
    """What writing the runs' logs left when it stopped at a run (``now`` says what of that run's files).

    The tables are this sweep's, so are the files of the runs ``done``; those of ``rest`` were not written.
    """
    parts = [this_runs(tables)]
    if done:
        parts.append(f"so are the files of run {', '.join(map(str, done))} in {run_dir}")
    parts.append(now)
    if rest:
        parts.append(f"run {', '.join(map(str, rest))} not written (earlier files, if any, are kept)")
    return "; ".join(parts)


@contextmanager
def _stopped_before_flights(sweep_file: Path, plan: SweepPlan) -> Iterator[None]:
    """A stop (Ctrl-C, SIGTERM) while the runs are built and checked, before any flies: one line, nothing written.

    Building a large sweep's runs takes seconds (40,000 runs: 10 s); a stop then said only ``interrupted``.
    """
    try:
        yield
    except KeyboardInterrupt:
        _stopped_before_any_run(sweep_file, plan)


def _stopped_before_any_run(sweep_file: Path, plan: SweepPlan) -> NoReturn:
    fail(f"{sweep_file}: {stopped()} before any of the {plan.run_count} runs finished; nothing written",
         interruption.exit_code())  # fmt: skip


def _partial_tables(output_dir: Path, name: str) -> list[Path]:
    """``NAME.partial.csv`` and ``NAME.partial.parquet``: the finished runs a stopped sweep keeps."""
    return [output_dir / f"{name}{PARTIAL_SUFFIX}.{suffix}" for suffix in ("csv", "parquet")]


def _keep_finished(sweep_file: Path, output_dir: Path, plan: SweepPlan, table: SweepTable) -> NoReturn:
    """After a stop: the finished runs as ``NAME.partial.csv`` and ``.parquet`` (none finished: nothing), then exit."""
    if not table.rows:  # tables of a header alone would keep nothing
        _stopped_before_any_run(sweep_file, plan)
    stem = f"{plan.name}{PARTIAL_SUFFIX}"
    partial = _partial_tables(output_dir, plan.name)
    with interruption.deferred():  # a second Ctrl-C does not lose the finished runs
        try:
            with outputs_in_turn(partial) as written:
                _write_tables(*partial, table, written)
        except OSError as error:  # a full disk: which of the two is this sweep's (outputs_in_turn's error)
            what = f"{stopped()} after {len(table.rows)} of {plan.run_count} runs, and cannot keep the finished ones"
            left = f"; {error.describe()}" if isinstance(error, OutputWriteError) else ""
            fail(f"{sweep_file}: {what}: {write_failure(error, '')}{left}", EXIT_FAILED)
    fail(
        f"{sweep_file}: {stopped()} after {len(table.rows)} of {plan.run_count} runs: "
        f"{output_dir / stem}.csv and .parquet keep the finished ones",
        interruption.exit_code(),
    )


def _write_outputs(
    sweep_file: Path, paths: dict[str, Path], no_plot: bool, table: SweepTable, figure: Callable[[], None]
) -> None:
    """The tables, then (unless ``no_plot``) the ``figure``; an interruption says which are this sweep's already."""
    names = _table_names(no_plot)
    try:
        with outputs_in_turn([paths[name] for name in names]) as written:
            _write_tables(paths["csv"], paths["parquet"], table, written)
            if not no_plot:
                figure()
                written.append(paths["figure"])
    except OutputsInterrupted as stop:
        fail(f"{sweep_file}: {stopped()} while writing outputs: {stop.describe()}", interruption.exit_code())
    except OutputWriteError as failure:  # a figure not written beside new tables: said, as the tables are
        what = "the figure" if failure.unwritten[:1] == [paths.get("figure")] else "the sweep's table"
        fail(f"{sweep_file}: {write_failure(failure, what)}; {failure.describe()}", EXIT_FAILED)


def _write_tables(csv_path: Path, parquet_path: Path, table: SweepTable, written: list[Path] | None = None) -> None:
    """The table as CSV, then Parquet; each path appended to ``written`` once written (an ``OSError`` raised)."""
    arrow = arrow_table(table)  # before either file is replaced
    done = [] if written is None else written
    csv_path.parent.mkdir(parents=True, exist_ok=True)
    write_csv(csv_path, table)
    done.append(csv_path)
    write_parquet(parquet_path, arrow)
    done.append(parquet_path)


def _figure(path: Path, plan: SweepPlan, runs: SweepRuns, table: SweepTable, outcome: str) -> None:
    from flightsim_cli.plotting import sweep_figure  # noqa: PLC0415 - matplotlib is slow to import

    varied = [
        (f"{v.written} ({v.shown_unit})" if v.shown_unit else v.written, numeric(column))
        for v, column in zip(plan.variations, runs.columns, strict=True)
        if _numbers(column)
    ]
    series = _text_series(plan, runs) if varied and not plan.draws else []  # a line or a marker for each
    if not varied and not plan.draws:  # a grid of text alone (world.atmosphere: [isa, constant]): by run number
        varied = [("run", numeric(table.column("run")))]
    title = f"{plan.name}: {outcome} over {counted(plan.run_count, 'run')}"
    outcomes = (outcome, numeric(table.column(outcome)))
    sweep_figure(path, outcomes, varied, drawn=bool(plan.draws), title=title, series=series)


def _text_series(plan: SweepPlan, runs: SweepRuns) -> list[str]:
    """Each run's values of the varied fields that are not numbers, ``world.atmosphere = isa`` (empty: none)."""
    texts = [(v, column) for v, column in zip(plan.variations, runs.columns, strict=True) if not _numbers(column)]
    if not texts:
        return []
    return [", ".join(f"{v.written} = {column[run]}" for v, column in texts) for run in range(plan.run_count)]


def _write_run(runs: SweepRuns, run: int, run_dir: Path, limits: Limits, files: list[Path]) -> Path | str | None:
    """Run ``run``'s scenario as a file of its own, then ``flightsim run`` of it (log only) into ``run_dir``.

    Its files were checked before (:func:`_run_file_problems`); each is appended to ``files`` once written (an
    ``OSError`` is raised: a full disk). Returns the log's path (None if the scenario asks for no log), or for a
    run whose simulation diverges (no log, as ``flightsim run`` writes none) what happened, its scenario file
    kept to fly it again.
    """
    from flightsim_cli.core.simulation import SimulationDivergedError  # noqa: PLC0415 - as the runner has it

    name = f"{runs.plan.name}-{run}"
    scenario_path = run_dir / f"{name}.yaml"
    try:
        run_dir.mkdir(parents=True, exist_ok=True)
        with atomic_output(scenario_path, "w") as stream:  # an earlier file there is replaced only when complete
            stream.write(run_document_text(runs, run, name))
        files.append(scenario_path)
        outcome = run_scenario(load_scenario(scenario_path, limits, plot=False), run_dir, plot=False)
        if outcome.result.termination == "interrupted":  # its partial log written, as flightsim run writes it
            raise KeyboardInterrupt
    except SimulationDivergedError as error:
        return f"({scenario_path}): {error}"
    except InputFileError as error:  # checked before (_own_file_problems): its preset changed since
        fail(f"run {run} cannot be flown from a file of its own: {one_line(str(error))}")
    return outcome.log_path


def _note_unlogged(sweep_file: Path, written: dict[int, Path | str | None]) -> None:
    """A note of the runs of ``--logs`` whose scenario asks for no log (``outputs.log: false``): it wrote none."""
    unlogged = [str(run) for run, log in written.items() if log is None]
    if unlogged:
        said = f"run {', '.join(unlogged)}: the scenario says outputs.log: false, so only its scenario file is written"
        click.echo(f"note: {sweep_file}: --logs {said}", err=True)


def _report(plan: SweepPlan, table: SweepTable, paths: dict[str, Path], no_plot: bool, logs: list[Path]) -> None:
    terminations = table.column("termination")
    counts = ", ".join(f"{terminations.count(t)} {_ENDINGS.get(t, t)}" for t in sorted(set(terminations)))
    click.echo(f"{one_line(str(plan.path))}: {counted(len(table.rows), 'run')} ({counts})")  # one line, as check's
    shown = [paths["csv"], paths["parquet"], *([] if no_plot else [paths["figure"]]), *logs]
    for path in shown:
        click.echo(f"  {one_line(str(path))}")
