"""The regression workflow: run every scenario of a folder and compare each log with its baseline log.

``flightsim regress SCENARIO_DIR --baselines DIR`` runs each ``SCENARIO_DIR/*.yaml`` (its log goes to the
output folder as ``NAME.mcap``) and compares it with ``DIR/NAME.mcap`` (:mod:`flightsim_cli.compare`), NAME
being the scenario's name. Scenarios run in worker processes (``jobs`` of them); the outcomes are gathered
in scenario order, so what is printed does not depend on the number of workers or on which finishes first,
and each log is the same bytes whichever process wrote it (runs are deterministic).

``--update`` writes the new log over a baseline that is *changed*, meaning:

* missing or unreadable (not a log) -> the baseline is created or replaced;
* beyond tolerance of the new log (a field, the span, the events or the final state) -> replaced;
* within tolerance but not the same bytes -> kept as it is: the difference is one of versions (the log's
  metadata records them) or of round-off, and rewriting it would only churn the repository;
* the same bytes -> nothing to do.

So ``--update`` rewrites exactly the baselines a plain run would fail on. Baselines are written atomically
(a temporary file renamed over the old one), so an interrupted update leaves every baseline whole.
"""

from __future__ import annotations

import contextlib
import math
import multiprocessing
import os
import signal
import stat
import threading
import time
from collections.abc import Iterator, Sequence
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Literal

import numpy as np

from flightsim_cli import interruption
from flightsim_cli.atomic_files import atomic_output, remove_stale_temporaries, write_failure
from flightsim_cli.cli_common import counted
from flightsim_cli.compare import (
    Comparison,
    ComparisonError,
    FieldComparison,
    compare_trajectories,
    comparison_dict,
    describe_nan,
    junit_cases,
    ratio_text,
)
from flightsim_cli.core.simulation import SimulationDivergedError
from flightsim_cli.interruption import HANDLED, quiet_swallowed_interrupts, record
from flightsim_cli.junit_report import JunitCase, JunitSuite
from flightsim_cli.mcap_log import LogError, LoggedFlight, read_log
from flightsim_cli.output_schemas import FORMATS
from flightsim_cli.runner import output_files, run_scenario
from flightsim_cli.scenario import Scenario
from flightsim_cli.tolerances import Tolerances

BASELINE_SUFFIX = ".mcap"

Status = Literal["identical", "within", "beyond", "no_baseline", "bad_baseline", "diverged", "not_written"]
Action = Literal["created", "replaced", "updated", "kept", "unchanged", "none"]
PASSED: frozenset[Status] = frozenset({"identical", "within"})
BAD_INPUT: frozenset[Status] = frozenset({"no_baseline", "bad_baseline"})


@dataclass(frozen=True)
class Task:
    """One scenario to run and compare: where its baseline is and where its new log goes."""

    scenario: Scenario
    baseline: Path
    output_dir: Path
    tolerances: Tolerances
    update: bool


@dataclass(frozen=True)
class Outcome:
    """What happened to one scenario: ``status`` of the comparison, ``action`` on its baseline (``--update``).

    ``detail`` is the one line printed after the status; ``comparison`` is None when there was nothing to
    compare (no baseline, a diverged run) or the logs were the same bytes. ``time_s``: the wall time (s) of its
    run and comparison, for the JUnit report.
    """

    name: str
    scenario_path: Path
    baseline: Path
    candidate: Path | None
    status: Status
    action: Action
    detail: str
    comparison: Comparison | None = None
    time_s: float = 0.0
    baseline_missing: bool = False  # a run that diverged had no baseline either (a plain run: bad input too)

    @property
    def passed(self) -> bool:
        """Within tolerance of the baseline (or made so by ``--update``)."""
        return self.status in PASSED or self.action in ("created", "replaced", "updated")


# --- finding the scenarios ---


def scenario_files(folder: Path) -> list[Path]:
    """The scenario files of ``folder``: every ``*.yaml`` and ``*.yml`` directly in it, sorted by name.

    Whatever the entry is: a folder, a dangling link, a FIFO of that name is kept, to be refused in one line
    (:func:`special_file_problem`, the loader), rather than silently not compared (a scenario a CI run would
    then never test).
    """
    return sorted(p for p in folder.iterdir() if p.suffix in (".yaml", ".yml"))


def special_file_problem(path: Path) -> str | None:
    """Why ``path`` of a scenario folder is not read: a FIFO, socket or device (reading it could wait forever).

    None for a file, a folder or a missing file (the loader says what those are). It is not opened. A FIFO
    given by name is read (as ``<(...)`` is): only a folder's entries are refused.
    """
    try:
        mode = path.stat().st_mode
    except OSError:
        return None
    kinds = ((stat.S_ISFIFO, "a FIFO"), (stat.S_ISSOCK, "a socket"), (stat.S_ISCHR, "a character device"))
    for test, kind in (*kinds, (stat.S_ISBLK, "a block device")):
        if test(mode):
            return f"{path}: is {kind}, not a scenario file: regress reads the regular files of its folder"
    return None


def baseline_path(baselines: Path, scenario: Scenario) -> Path:
    """Where the baseline of ``scenario`` is: ``BASELINES/NAME.mcap``."""
    return baselines / f"{scenario.name}{BASELINE_SUFFIX}"


def orphan_baselines(baselines: Path, scenarios: Sequence[Scenario]) -> list[Path]:
    """Baseline logs in ``baselines`` that belong to none of ``scenarios`` (left from a removed one?)."""
    if not baselines.is_dir():
        return []
    names = {f"{s.name}{BASELINE_SUFFIX}" for s in scenarios}
    return sorted(p for p in baselines.glob(f"*{BASELINE_SUFFIX}") if p.name not in names)


# --- one scenario ---


def run_task(task: Task) -> Outcome:
    """Run one scenario, compare its log with the baseline and, with ``update``, rewrite a changed baseline.

    The outcome's ``time_s`` is the wall time all of it took.
    """
    started = time.perf_counter()
    outcome = _run_and_judge(task)
    return replace(outcome, time_s=time.perf_counter() - started)


def _run_and_judge(task: Task) -> Outcome:
    """Run the task's scenario (its log alone) and judge the log; a stopped run writes none (``KeyboardInterrupt``)."""
    scenario = replace(task.scenario, outputs=replace(task.scenario.outputs, log=True, plot=False))
    base = Outcome(scenario.name, scenario.path, task.baseline, None, "not_written", "none", "")
    try:
        outcome = run_scenario(scenario, task.output_dir, log=True, plot=False, keep_partial=False)
    except SimulationDivergedError as error:
        diverged = replace(base, status="diverged", detail=f"{error}; no log written")
        return diverged if task.update else _without_baseline(diverged)
    except OSError as error:
        return replace(base, detail=write_failure(error, "the log"))
    assert outcome.log_path is not None  # a log is asked for; a stopped run raised KeyboardInterrupt, writing none
    judged = _judge(replace(base, candidate=outcome.log_path), task.tolerances)
    return _update(judged) if task.update else judged


def _without_baseline(outcome: Outcome) -> Outcome:
    """``outcome`` (a run that wrote no log) saying so if its baseline is missing too: that is bad input as well."""
    if outcome.baseline.exists():
        return outcome
    missing = f"; and no baseline {outcome.baseline} ({_UPDATE_HINT['no_baseline']})"
    return replace(outcome, detail=outcome.detail + missing, baseline_missing=True)


def _judge(outcome: Outcome, tolerances: Tolerances) -> Outcome:
    """``outcome`` with the status and detail of comparing its candidate log with its baseline."""
    assert outcome.candidate is not None
    try:
        baseline_bytes = outcome.baseline.read_bytes()
    except FileNotFoundError:
        return replace(outcome, status="no_baseline", detail=f"no baseline {outcome.baseline}")
    except OSError as error:
        return replace(outcome, status="bad_baseline", detail=f"{outcome.baseline}: cannot be read: {error}")
    if baseline_bytes == outcome.candidate.read_bytes():
        return replace(outcome, status="identical", detail="identical to the baseline (the same bytes)")
    return _compare_logs(outcome, outcome.candidate, tolerances)


def _compare_logs(outcome: Outcome, candidate_path: Path, tolerances: Tolerances) -> Outcome:
    """``outcome`` judged by comparing the two logs (which are not the same bytes)."""
    try:
        baseline = read_log(outcome.baseline)
    except LogError as error:
        return replace(outcome, status="bad_baseline", detail=str(error))
    try:
        candidate = read_log(candidate_path)
    except LogError as error:  # not expected: the log was just written
        return replace(outcome, status="not_written", detail=f"the new log cannot be read back: {error}")
    try:
        comparison = compare_trajectories(baseline.trajectory, candidate.trajectory, tolerances)
    except ComparisonError as error:
        return replace(outcome, status="beyond", detail=str(error))
    if comparison.passed:
        closest = comparison.fields[0]
        detail = (
            f"within tolerance, closest {closest.field} at {closest.worst_ratio:.3g} of its tolerance "
            f"(the bytes differ: {bytes_differ_because(baseline, candidate)})"
        )
        return replace(outcome, status="within", detail=detail, comparison=comparison)
    return replace(outcome, status="beyond", detail=failure_line(comparison), comparison=comparison)


def _how_far(f: FieldComparison, max_abs: float | None = None) -> str:
    """``1.5x its tolerance`` (after ``max |Δ| 3 m, `` given ``max_abs``), or ``the candidate is NaN at t = 5 s``.

    The ratio reads above 1 for a field beyond its tolerance (:func:`~flightsim_cli.compare.ratio_text`).
    """
    if f.nan_time_s is not None:
        return describe_nan(f)
    shown = "" if max_abs is None else f"max |Δ| {max_abs:.4g} {f.unit}, "
    return f"{shown}{ratio_text(f)}x" + ("" if max_abs is not None else " its tolerance")


def failure_line(comparison: Comparison) -> str:
    """One line on a failed comparison: the first field beyond tolerance, the largest, span and events."""
    parts = []
    failed = comparison.failed_fields
    if failed:
        first, largest = failed[0], comparison.largest
        parts.append(
            f"{len(failed)} of {len(comparison.fields)} fields beyond tolerance, first {first.field} at "
            f"t = {first.first_beyond_s:.6g} s ({_how_far(first)})"
        )
        if largest is not first:
            parts.append(f"largest {largest.field} ({_how_far(largest, largest.max_abs)})")
    if not comparison.span.passed:
        span = comparison.span
        parts.append(f"the run ends at {span.candidate_end_s:.6g} s, the baseline at {span.baseline_end_s:.6g} s")
    if comparison.event_differences:
        parts.append(f"events differ: {comparison.event_differences[0].describe()}")
    if comparison.failed_final and not failed:
        parts.append(f"the final state differs in {', '.join(f.field for f in comparison.failed_final)}")
    return "; ".join(parts)


def bytes_differ_because(baseline: LoggedFlight, candidate: LoggedFlight) -> str:
    """Why two logs within tolerance are not the same bytes: metadata entries, the scenario file, the values."""
    reasons = []
    old, new = baseline.metadata.get("flightsim", {}), candidate.metadata.get("flightsim", {})
    changed = sorted(key for key in old.keys() | new.keys() if old.get(key) != new.get(key))
    if changed:
        reasons.append(f"metadata {', '.join(changed)}")
    if baseline.attachments != candidate.attachments:
        reasons.append("the scenario file")
    values = differing_values(baseline, candidate)
    if values:
        reasons.append(f"values within tolerance ({values})")
    return ", ".join(reasons) if reasons else "only the file's encoding (the same metadata, scenario and values)"


SHOWN_COLUMNS = 3  # differing columns named in the line; the others are counted


def differing_values(baseline: LoggedFlight, candidate: LoggedFlight) -> str:
    """Which columns of two logs differ and by how much at most: ``altitude_m by up to 1.2e-13, ...``, or ``""``."""
    old, new = baseline.trajectory, candidate.trajectory
    if len(old) != len(new):
        return f"{len(old)} samples against {len(new)}"
    differing = []
    for name in old.columns:
        a, b = np.asarray(old[name]), np.asarray(new[name])
        same = (a == b) | (np.isnan(a) & np.isnan(b))
        if not same.all():
            differing.append((name, float(np.nanmax(np.abs(a - b)[~same])) if (~same).any() else math.nan))
    shown = ", ".join(f"{name} by up to {delta:.3g}" for name, delta in differing[:SHOWN_COLUMNS])
    more = len(differing) - SHOWN_COLUMNS
    return shown + (f", and {more} more columns" if more > 0 else "")


def _update(outcome: Outcome) -> Outcome:
    """With ``--update``: write the candidate over a missing, unreadable or beyond-tolerance baseline."""
    action: Action = {
        "identical": "unchanged",
        "within": "kept",
        "no_baseline": "created",
        "bad_baseline": "replaced",
        "beyond": "updated",
    }.get(outcome.status, "none")  # type: ignore[assignment]
    if action in ("created", "replaced", "updated"):
        assert outcome.candidate is not None
        data = outcome.candidate.read_bytes()
        try:
            with atomic_output(outcome.baseline) as stream:
                stream.write(data)
        except OSError as error:
            return replace(outcome, action="none", status="not_written", detail=write_failure(error, "the baseline"))
    return replace(outcome, action=action)


# --- many scenarios ---


def default_jobs() -> int:
    """The number of cores this process may use (its CPU affinity where the OS tells it)."""
    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return os.cpu_count() or 1


_busy = False  # in a worker process: whether it is running a task
_interrupted = False  # in a worker process: whether it has been interrupted (it then starts no more tasks)


def _worker_interrupt(signum: int, _frame: Any) -> None:
    """A worker's SIGINT and SIGTERM handler: stop the task it runs (its temporaries are removed).

    One interruption is enough: later ones are ignored while the task unwinds. The main process reports it
    and shuts the pool down, which ends every worker. An idle worker only notes it (it starts no task after),
    and waits for the pool's end as it waits for a task: ending it there could leave the pool's task queue
    locked (an idle worker waits for a task holding the queue's lock), and the worker still unwinding its
    task could then never take its end from the queue (measured: a regress -j 2 whose one worker had finished
    hung after Ctrl-C).
    """
    global _interrupted  # noqa: PLW0603 - per worker process, shared with _run_in_worker
    if _interrupted:
        return
    _interrupted = True
    record(signum)  # received(): what the interrupt leaves half made is not reported (quiet_swallowed_interrupts)
    if _busy:
        raise KeyboardInterrupt


def _init_worker() -> None:
    """A worker's start: its handlers, then the signals that were held back while it started (:func:`run_tasks`).

    A signal the command was started ignoring (a background job's SIGINT) the worker inherits ignored, and it
    stays so, as in the main process (:mod:`flightsim_cli.interruption`): a Ctrl-C to the group stopped some
    workers of a background regress and not the command, which then said a worker had ended abruptly.
    """
    for signum in HANDLED:  # SIGTERM too: a kill of the whole process group (a CI timeout) reaches the workers
        if signal.getsignal(signum) is not signal.SIG_IGN:
            signal.signal(signum, _worker_interrupt)
    quiet_swallowed_interrupts()  # one raised in numba's compile (an LLVM callback) is dropped: said nothing of
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, HANDLED)  # one that came meanwhile reaches the handler now


def _run_in_worker(task: Task) -> Outcome:
    """:func:`run_task` in a worker process; a task queued after an interruption is not started.

    A task that ends after the worker was interrupted is stopped too, whatever it ended with: the interrupt
    can be swallowed on its way (raised in a callback of numba's compile) or come out as another failure (an
    ``OSError`` is an outcome, "could not write the log"), which the main process would count as done.
    """
    global _busy  # noqa: PLW0603 - per worker process, read by its signal handler
    _busy = True  # before the check: a signal between the two would be noted only, and the task flown whole
    try:
        if _interrupted:
            raise KeyboardInterrupt
        outcome = run_task(task)
        if _interrupted:
            raise KeyboardInterrupt
        return outcome
    finally:
        _busy = False


STOP_WAIT_S = 10.0  # a stopped worker ends within milliseconds; one still starting first finishes its imports


class TasksInterrupted(KeyboardInterrupt):
    """Ctrl-C or a SIGTERM stopped :func:`run_tasks`; ``finished``: the outcomes done but not yet given.

    Those are tasks that ended while an earlier one, given first, was still running when the workers were stopped.
    """

    def __init__(self, finished: Sequence[Outcome]) -> None:
        super().__init__()
        self.finished = list(finished)


@contextlib.contextmanager
def _signals_held() -> Iterator[None]:
    """Within: the stopping signals are held back (blocked), then delivered; so the workers started here start.

    A process inherits its parent's blocked signals: a worker interrupted while it still imports (a terminal's
    Ctrl-C reaches the whole process group) printed a Python traceback and broke the pool, whose end then hung.
    Held, the signal reaches the worker's own handler once :func:`_init_worker` has set it.
    """
    if not hasattr(signal, "pthread_sigmask"):  # pragma: no cover - Windows
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, HANDLED)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def _stop_workers(pool: ProcessPoolExecutor) -> None:
    """End every worker now, and kill one not gone within :data:`STOP_WAIT_S`: nothing is left running.

    A worker flying a task stops it (its temporaries removed), one idle or still starting takes no task. Each
    is sent SIGTERM itself: a kill of the main process alone, or a signal the workers ignore (SIGINT for a
    background job's), does not reach them otherwise.

    Then the pool's threads (its manager, its queues' feeders) are joined, to their very end. The first
    ``shutdown`` lets go of the manager thread without waiting, so the second no longer joins it, and the
    manager frees the pool's queues as it ends, after ``threading`` counts it gone: the process, alone by that
    count, ended (``os._exit``, :mod:`flightsim_cli.process`) in the middle of a queue semaphore's clean-up,
    and multiprocessing's resource tracker printed "There appear to be 1 leaked semaphore objects" (one
    ``regress -j 2`` stop in seven here).
    """
    children = multiprocessing.active_children()
    threads = [thread for thread in threading.enumerate() if thread is not threading.current_thread()]
    with interruption.deferred():  # a second Ctrl-C is noted, not raised in the middle of this
        for child in children:
            child.terminate()  # SIGTERM (on Windows, its end); nothing for one already gone
        pool.shutdown(wait=False, cancel_futures=True)
        deadline = time.monotonic() + STOP_WAIT_S
        for child in children:
            child.join(max(0.0, deadline - time.monotonic()))
        for child in children:
            if child.is_alive():
                child.kill()
                child.join()
        pool.shutdown(wait=True)  # the pool's own end, now that no worker is left to wait for
        for thread in threads:
            thread.join(STOP_WAIT_S)


def _remove_temporaries(task: Task) -> None:
    """Remove the temporaries of the task's log and baseline whose writers are gone (a worker killed outright)."""
    for path in [*output_files(task.scenario, task.output_dir, plot=False), task.baseline]:
        remove_stale_temporaries(path)


def _finished(futures: Sequence[Future[Outcome]]) -> list[Outcome]:
    """The outcomes of the tasks among ``futures`` that were done (and not stopped)."""
    return [
        future.result() for future in futures if future.done() and not future.cancelled() and future.exception() is None
    ]


def run_tasks(tasks: Sequence[Task], jobs: int) -> Iterator[Outcome]:
    """The outcomes of ``tasks``, in their order, computed by up to ``jobs`` worker processes.

    With one job (or one task) everything runs in this process. Workers are started with ``spawn`` on every
    platform (no fork of a process that may hold threads), so a run behaves the same everywhere. On Ctrl-C
    (or SIGTERM) the workers are stopped and ended (:func:`_stop_workers`), and :class:`TasksInterrupted`
    reaches the caller with the outcomes that were done but not yet given.
    """
    workers = min(jobs, len(tasks))
    if workers <= 1:
        yield from map(run_task, tasks)
        return
    pool = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"), initializer=_init_worker)
    futures: list[Future[Outcome]] = []
    given = 0
    try:
        with _signals_held():
            futures = [pool.submit(_run_in_worker, task) for task in tasks]
        for future in futures:
            outcome = future.result()
            given += 1
            yield outcome
    except KeyboardInterrupt:
        _stop_workers(pool)
        with interruption.deferred():  # what a worker killed after STOP_WAIT_S was writing (none that stopped)
            for task in tasks[given:]:
                _remove_temporaries(task)
        raise TasksInterrupted(_finished(futures[given:])) from None
    except BaseException:  # the caller stopped early, or a task failed: the others end as they would
        pool.shutdown(wait=True)
        raise
    pool.shutdown(wait=True)


# --- what is printed and written ---

_LABELS: dict[str, str] = {
    "identical": "ok",
    "within": "ok",
    "beyond": "FAIL",
    "no_baseline": "ERROR",
    "bad_baseline": "ERROR",
    "diverged": "ERROR",
    "not_written": "ERROR",
}
_UPDATE_REASONS = {"created": "there was none", "replaced": "it was unreadable: {}", "updated": "it was beyond: {}"}
_UPDATE_HINT = {
    "no_baseline": "run with --update to create it",
    "bad_baseline": "run with --update to replace it",
}


def outcome_line(outcome: Outcome, name_width: int, *, update: bool) -> str:
    """``NAME  LABEL  detail``: the label is ok/FAIL/ERROR, or with ``--update`` what happened to the baseline."""
    label = outcome.action if update and outcome.action != "none" else _LABELS[outcome.status]
    detail = outcome.detail
    if not update and outcome.status in _UPDATE_HINT:
        detail += f" ({_UPDATE_HINT[outcome.status]})"
    elif update and outcome.action in _UPDATE_REASONS:
        detail = f"{outcome.baseline} ({_UPDATE_REASONS[outcome.action].format(detail)})"
    elif update and outcome.action == "kept":
        detail += ": not rewritten"
    return f"{outcome.name:<{name_width}}  {label:<9}  {detail}"


_FAILED_NAMES = {
    "beyond": "beyond tolerance",
    "no_baseline": "without a baseline",
    "bad_baseline": "with an unreadable baseline",
    "diverged": "diverged",
    "not_written": "not written",
}  # what a scenario that did not pass is counted as in the summary, in this order


def _counts(values: Sequence[str], names: dict[str, str]) -> str:
    """``2 identical, 1 within tolerance``: how many of ``values`` are each key of ``names``, in its order."""
    return ", ".join(f"{values.count(key)} {name}" for key, name in names.items() if values.count(key))


def summary_line(outcomes: Sequence[Outcome], *, update: bool) -> str:
    """``4 scenarios: 3 passed (2 identical, 1 within tolerance), 1 beyond tolerance`` or the update counts.

    With ``update``: ``3 scenarios: 1 created, 1 unchanged, 1 diverged`` (``no baseline written`` when none
    was created, replaced, updated, kept or unchanged). A scenario that did not pass is counted by what it
    was, in the same words in both modes, and once: ``1 diverged (1 without a baseline)`` for a run that
    diverged and has no baseline either (the counts add up to the scenarios; it said ``1 without a baseline,
    1 diverged`` of one scenario).
    """
    total = counted(len(outcomes), "scenario")
    if update:
        actions = ("created", "replaced", "updated", "kept", "unchanged")
        done = _counts([o.action for o in outcomes], dict(zip(actions, actions, strict=True)))
        failed = _counts([o.status for o in outcomes if o.action == "none"], _FAILED_NAMES)
        return f"{total}: " + ", ".join(part for part in (done or "no baseline written", failed) if part)
    statuses = [o.status for o in outcomes]
    passed = sum(1 for s in statuses if s in PASSED)
    detail = _counts(statuses, {"identical": "identical", "within": "within tolerance"})
    names = dict(_FAILED_NAMES)
    missing = sum(1 for o in outcomes if o.baseline_missing)  # diverged, and without a baseline too: counted once
    if missing:
        names["diverged"] += f" ({missing} without a baseline)"
    failed = _counts(statuses, names)
    return f"{total}: {passed} passed" + (f" ({detail})" if detail else "") + (f", {failed}" if failed else "")


def exit_code(outcomes: Sequence[Outcome], *, update: bool) -> int:
    """The exit code: 2 bad input, 1 failed, 0 passed.

    2 if a baseline is missing (of a run that diverged too) or unreadable (bad input, as for ``compare``;
    not with ``--update``, which writes them), 1 if a comparison failed or a run diverged or a log could not
    be written, else 0.
    """
    if not update and any(o.status in BAD_INPUT or o.baseline_missing for o in outcomes):
        return 2
    if any(not o.passed for o in outcomes):
        return 1
    return 0


def results_dict(outcomes: Sequence[Outcome], *, update: bool) -> dict[str, Any]:
    """The regression as JSON-ready data: a summary and, per scenario, status, action and comparison."""
    return {
        "format": FORMATS["regress"],
        "passed": exit_code(outcomes, update=update) == 0,
        "summary": summary_line(outcomes, update=update),
        "scenarios": [
            {
                "name": o.name,
                "scenario": str(o.scenario_path),
                "baseline": str(o.baseline),
                "candidate": None if o.candidate is None else str(o.candidate),
                "status": o.status,
                "action": o.action if update else None,
                "detail": o.detail,
                "comparison": None if o.comparison is None else comparison_dict(o.comparison),
            }
            for o in outcomes
        ],
    }


def junit_suites(outcomes: Sequence[Outcome], *, update: bool) -> list[JunitSuite]:
    """A JUnit testsuite per scenario, in scenario order, timed by its run and comparison.

    With ``update`` a scenario is one testcase, ``baseline``: passed when the baseline is as it should be
    (written, kept or unchanged), an error when it could not be.
    """
    suites = []
    for o in outcomes:
        properties = {"scenario": str(o.scenario_path), "baseline": str(o.baseline), "status": o.status}
        if o.candidate is not None:
            properties["candidate"] = str(o.candidate)
        suites.append(JunitSuite(o.name, scenario_junit_cases(o, update=update), o.time_s, properties))
    return suites


def scenario_junit_cases(o: Outcome, *, update: bool) -> list[JunitCase]:
    """The testcases of one scenario: a testcase per compared figure (as ``flightsim compare`` writes them).

    Logs of the same bytes are one passing testcase, ``identical``; a scenario that could not be compared one
    ``error``: ``baseline`` (none, or an unreadable one) or ``run`` (it diverged, its log was not written); logs
    that share no time one ``failure``, ``span``.
    """
    classname = f"regress.{o.name}"
    if update:
        if not o.passed:
            return [JunitCase("baseline", classname, "error", o.detail, o.detail, o.status)]
        return [JunitCase("baseline", classname, text=f"{o.action}: {o.detail}")]
    if o.comparison is not None:
        return junit_cases(o.comparison, classname)
    if o.status == "identical":
        return [JunitCase("identical", classname, text=o.detail)]
    if o.status == "beyond":
        return [JunitCase("span", classname, "failure", o.detail, o.detail, "beyond_tolerance")]
    name = "baseline" if o.status in BAD_INPUT else "run"  # what could not be compared: the baseline or the run
    return [JunitCase(name, classname, "error", o.detail, o.detail, o.status)]
