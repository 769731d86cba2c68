"""The ``compare`` and ``regress`` commands; :mod:`flightsim_cli.cli` loads them when they are used.

They follow cli.py's conventions and use its :func:`~flightsim_cli.cli.fail`: exit 0 within tolerance, 1
beyond it (or a run failed, or an output could not be written), 2 bad input (a missing or damaged log, a bad
tolerance, a bad scenario, an output path refused), 130 interrupted (143 terminated by SIGTERM); errors are
one line each on stderr, never a traceback.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

import click

from flightsim_cli import interruption
from flightsim_cli.atomic_files import (
    OutputsInterrupted,
    OutputWriteError,
    atomic_output,
    not_written,
    outputs_in_turn,
    write_failure,
)
from flightsim_cli.cli import RUN_LIMITS, check_jsbsim_runs, check_logs_fit, load_all
from flightsim_cli.cli_common import (
    EXIT_FAILED,
    FolderPath,
    InputFile,
    OutputFile,
    bad_input,
    check_distinct,
    check_outputs,
    fail,
    junit_on_bad_input,
    limit_options,
    output_dir_option,
)
from flightsim_cli.file_names import one_line
from flightsim_cli.interruption import stopped
from flightsim_cli.limits import Limits

if TYPE_CHECKING:  # the commands import these when they run (numpy, mcap): flightsim --help lists them
    from flightsim_cli.compare import Comparison
    from flightsim_cli.mcap_log import LoggedFlight
    from flightsim_cli.regress import Outcome
    from flightsim_cli.scenario import Scenario
    from flightsim_cli.tolerances import Tolerances

PLOTTED_FIELDS = 4  # difference panels in the --plot figure

F = TypeVar("F", bound=Callable[..., Any])


def tolerance_options(command: F) -> F:
    """The ``--tolerance`` and ``--tolerances`` options shared by ``compare`` and ``regress``."""
    command = click.option(
        "--tolerances",
        "tolerance_file",
        type=InputFile,
        default=None,
        help="YAML file of tolerances: FIELD: ABS or FIELD: {abs: ..., rel: ...}, and a 'default' section.",
    )(command)
    return click.option(
        "-t",
        "--tolerance",
        "tolerance_options",
        metavar="FIELD=ABS[,REL]",
        multiple=True,
        help=(
            "Tolerance of one field as the log names it (altitude_m=0.5, 'pitch_deg=0.01 deg', "
            "speed_mps=0.01,1e-4; an empty ABS keeps the default). Repeatable; overrides --tolerances."
        ),
    )(command)


def build_tolerances(tolerance_file: Path | None, options: Sequence[str]) -> Tolerances:
    """Defaults, changed by the tolerance file, then by each ``--tolerance`` in order; exit 2 on a bad one."""
    from flightsim_cli.tolerances import DEFAULT_TOLERANCES, load_tolerances, parse_tolerance_option
    from flightsim_cli.yaml_source import InputFileError

    tolerances = DEFAULT_TOLERANCES
    if tolerance_file is not None:
        try:
            tolerances = load_tolerances(tolerance_file)
        except InputFileError as error:
            bad_input([str(error)])
    for text in options:
        try:
            name, change = parse_tolerance_option(text)
        except ValueError as error:
            fail(str(error))
        tolerances = tolerances.changed({name: change})
    return tolerances


def _check_figure_path(path: Path | None) -> None:
    """Refuse a ``--plot`` name, or its difference figure's, of no format before any work is done.

    A png, svg or pdf suffix, or none (a PNG, as ``plot -o`` writes it); ``fig.`` is refused.
    """
    if path is None:
        return
    from flightsim_cli.plotting import figure_format  # matplotlib is slow to import

    try:
        figure_format(path)
        figure_format(difference_path(path))
    except ValueError as error:
        fail(str(error))


def _write_text(path: Path, text: str | bytes) -> None:
    """Write an output file atomically; an ``OSError`` naming the file if it cannot be written."""
    data = text.encode("utf-8") if isinstance(text, str) else text
    with atomic_output(path) as stream:
        stream.write(data)


@contextmanager
def _outputs_or_exit(
    paths: Sequence[Path | None], figures: Sequence[Path | None] = (), *, after_others: bool = False
) -> Iterator[list[Path]]:
    """Write ``paths`` (those given) in turn, as :func:`outputs_in_turn` does; a stop ends the command in one line.

    Interrupted: exit 130 (143); one not written (a full disk): exit 1, naming it (``the figure`` if it is one
    of ``figures``). Either says which outputs are this run's and which were not written (of more than one).
    ``after_others``: the command wrote other outputs before these (regress's new logs and baselines).
    """
    given = [path for path in paths if path is not None]
    try:
        with outputs_in_turn(given) as written:
            yield written
    except OutputsInterrupted as stop:
        fail(f"{stopped()} while writing outputs: {_left(stop, after_others)}", interruption.exit_code())
    except OutputWriteError as failure:
        what = "the figure" if failure.unwritten[:1] and failure.unwritten[0] in figures else ""
        left = f"; {_left(failure, after_others)}" if len(given) > 1 else ""
        fail(f"{write_failure(failure, what)}{left}", EXIT_FAILED)


def _left(stop: OutputsInterrupted | OutputWriteError, after_others: bool) -> str:
    """Which of the outputs a stop left are this run's and which were not written.

    After other outputs (``after_others``) none of these written is said as such, not as "no output was
    replaced": the others were.
    """
    return not_written(stop.unwritten) if after_others and not stop.written else stop.describe()


def _json_text(data: dict[str, Any]) -> str:
    return json.dumps(data, indent=2, allow_nan=False) + "\n"


# --- compare ---


@click.command(context_settings={"help_option_names": ["-h", "--help"]})
@click.argument("baseline", type=InputFile)
@click.argument("candidate", type=InputFile)
@tolerance_options
@click.option("--json", "json_path", type=OutputFile, default=None, help="Also write the comparison as JSON.")
@click.option(
    "--junit",
    "junit_path",
    type=OutputFile,
    default=None,
    help="Also write a JUnit XML report: a testcase per field, then the span, the events and each final value.",
)
@click.option(
    "--plot",
    "plot_path",
    type=OutputFile,
    default=None,
    help=(
        "Draw the two runs overlaid into this figure (png, svg or pdf from the suffix) and the differences of "
        f"the {PLOTTED_FIELDS} worst fields against time into the same name with '-difference' before the suffix."
    ),
)
@junit_on_bad_input("junit_path", "compare")
@limit_options("max_memory_bytes")
def compare(
    baseline: Path,
    candidate: Path,
    tolerance_file: Path | None,
    tolerance_options: tuple[str, ...],
    json_path: Path | None,
    junit_path: Path | None,
    plot_path: Path | None,
    limits: Limits,
) -> None:
    """Compare the aircraft state of two logs, BASELINE and CANDIDATE, field by field over time.

    Per field (as the log names them: altitude_m, pitch_deg, ...): the largest absolute and relative
    difference, the RMS difference and the first time the tolerance is exceeded; then the time spans,
    the events (kinds in order, and their times) and the final states. Logs of different rates or lengths
    are compared over their common span, the finer interpolated onto the coarser's sample times; angles the
    short way round.

    A field passes where |candidate - baseline| <= abs + rel * |baseline| at every compared time (the rule
    of numpy.isclose). Defaults, in the log's units: positions 0.01 m + 1e-6 rel, speeds 1e-3 m/s + 1e-6,
    angles 1e-3 deg, rates 1e-3 deg/s + 1e-6, forces 0.1 N + 1e-6, accelerations 1e-4 m/s^2 + 1e-6, load
    factor and C_L, C_D 1e-5 + 1e-6, density 1e-6 kg/m^3 + 1e-6, and time_s (span ends, event times) 1e-3 s.

    The table lists the fields beyond tolerance first, in the order they went beyond it (the first is
    nearest the cause), then the others, closest to their tolerance first.

    Exit 0 within tolerance, 1 beyond it, 2 bad input (a missing, empty, truncated or corrupt log, a file
    that is not a flightsim log, a bad tolerance, logs too large to read within --max-memory).
    """
    from flightsim_cli.compare import (
        TOLERANCE_RULE,
        ComparisonError,
        compare_trajectories,
        comparison_dict,
        format_table,
        junit_cases,
    )
    from flightsim_cli.junit_report import JunitSuite, junit_xml
    from flightsim_cli.output_schemas import FORMATS

    tolerances = build_tolerances(tolerance_file, tolerance_options)
    _check_figure_path(plot_path)
    check_outputs([json_path, junit_path])
    check_outputs([plot_path], files_only="--plot also writes a second figure beside it (NAME-difference)")
    figures = [plot_path, None if plot_path is None else difference_path(plot_path)]
    check_outputs(figures[1:], files_only="--plot writes its difference figure here")  # a FIFO there hung compare
    check_distinct([json_path, junit_path, *figures], [baseline, candidate, tolerance_file])
    check_logs_fit([baseline, candidate], limits, figure=plot_path is not None)
    started = time.perf_counter()
    base, other = _read_logs(baseline, candidate)
    try:
        comparison = compare_trajectories(base.trajectory, other.trajectory, tolerances)
    except ComparisonError as error:
        fail(f"{candidate}: cannot be compared with {baseline}: {error}")
    elapsed_s = time.perf_counter() - started  # reading both logs and comparing them: the JUnit suite's time
    click.echo(f"baseline   {_describe_log(baseline, base)}")
    click.echo(f"candidate  {_describe_log(candidate, other)}")
    click.echo(f"rule       a field passes where {TOLERANCE_RULE} at every compared time")
    click.echo()
    click.echo(format_table(comparison))
    with _outputs_or_exit([json_path, junit_path, *figures], figures) as written:
        if json_path is not None:
            data = {
                "format": FORMATS["compare"],
                "baseline": str(baseline),
                "candidate": str(candidate),
                **comparison_dict(comparison),
            }
            _write_text(json_path, _json_text(data))
            written.append(json_path)
            click.echo(f"json       {json_path}")
        if junit_path is not None:
            properties = {"baseline": str(baseline), "candidate": str(candidate), "rule": TOLERANCE_RULE}
            cases = junit_cases(comparison, f"compare.{candidate.stem}")
            suite = JunitSuite(candidate.stem, cases, elapsed_s, properties)
            _write_text(junit_path, junit_xml([suite], "flightsim compare"))
            written.append(junit_path)
            click.echo(f"junit      {junit_path}")
        if plot_path is not None:
            _plot(plot_path, base, other, comparison, title=f"{candidate} against {baseline}", written=written)
    if not comparison.passed:
        raise SystemExit(EXIT_FAILED)


def _read_logs(baseline: Path, candidate: Path) -> tuple[LoggedFlight, LoggedFlight]:
    """Both logs; every problem with either is printed (one line each) before exiting with 2."""
    from flightsim_cli.mcap_log import LogError, read_log

    flights, problems = [], []
    for path in (baseline, candidate):
        try:
            flights.append(read_log(path))
        except LogError as error:
            problems.append(str(error))
    if problems:
        bad_input(problems, "error: ")
    return flights[0], flights[1]


def _describe_log(path: Path, flight: LoggedFlight) -> str:
    """``PATH (scenario climb, 1201 samples, 0 to 60 s)``."""
    scenario = flight.metadata.get("flightsim", {}).get("scenario")
    time = flight.trajectory.time_s
    named = f"scenario {one_line(scenario)}, " if scenario else ""
    return f"{one_line(str(path))} ({named}{len(time)} samples, {time[0]:.6g} to {time[-1]:.6g} s)"


def plotted_fields(comparison: Comparison, count: int = PLOTTED_FIELDS) -> list[str]:
    """The log names of the fields whose differences are drawn: the first ``count`` in table order.

    The field with the largest ratio to its tolerance takes the last place if it is not among them.
    """
    names = [f.field for f in comparison.fields[:count]]
    largest = comparison.largest.field
    if largest not in names:
        names[-1] = largest
    return names


def difference_path(plot_path: Path) -> Path:
    """Where the difference figure goes: ``cmp.png`` -> ``cmp-difference.png``."""
    return plot_path.with_name(f"{plot_path.stem}-difference{plot_path.suffix}")


def _label(role: str, flight: LoggedFlight) -> str:
    """A figure's name of a log: its role, with the model that flew it where the log says (``baseline: paper``)."""
    model = flight.metadata.get("flightsim", {}).get("model")
    return f"{role}: {model}" if model else role


def _plot(
    plot_path: Path, base: LoggedFlight, other: LoggedFlight, comparison: Comparison, *, title: str, written: list[Path]
) -> None:
    """The overlay figure into ``plot_path`` and the difference figure beside it, each appended to ``written``.

    An ``OSError`` naming the figure if one cannot be written.
    """
    from flightsim_cli.plotting import difference_figure, overlay_figure  # slow import
    from flightsim_cli.tolerances import field_named

    flights = [(_label("baseline", base), base.trajectory), (_label("candidate", other), other.trajectory)]
    columns = [field_named(name).column for name in plotted_fields(comparison)]
    differences = difference_path(plot_path)
    overlay_figure(flights, plot_path, title=title)
    written.append(plot_path)
    click.echo(f"figure     {plot_path}")
    difference_figure(flights[0], flights[1:], differences, title=f"{title}: differences", fields=columns)
    written.append(differences)
    click.echo(f"figure     {differences}")


# --- regress ---


@click.command(context_settings={"help_option_names": ["-h", "--help"]})
@click.argument("scenario_dir", type=FolderPath)
@click.option(
    "--baselines",
    type=FolderPath,
    required=True,
    help="Folder of the baseline logs, NAME.mcap for the scenario named NAME.",
)
@click.option(
    "--update",
    is_flag=True,
    help=(
        "Write the new log over every baseline that is missing, unreadable or beyond tolerance (those a "
        "plain run fails on); a baseline within tolerance is kept, even if its bytes differ."
    ),
)
@click.option(
    "-j",
    "--jobs",
    type=click.IntRange(min=1),
    default=None,
    show_default="all cores",
    help="Scenarios run at once, each in its own process; the output is the same for any number.",
)
@output_dir_option(
    "the new logs (kept for a look at what differs: flightsim compare BASELINE NEW --plot)", Path("out/regress")
)
@tolerance_options
@click.option("--json", "json_path", type=OutputFile, default=None, help="Also write the results as JSON.")
@click.option(
    "--junit",
    "junit_path",
    type=OutputFile,
    default=None,
    help="Also write a JUnit XML report: a testsuite per scenario, a testcase per compared figure.",
)
@junit_on_bad_input("junit_path", "regress")
@limit_options(*RUN_LIMITS)
def regress(
    scenario_dir: Path,
    baselines: Path,
    update: bool,
    jobs: int | None,
    output_dir: Path,
    tolerance_file: Path | None,
    tolerance_options: tuple[str, ...],
    json_path: Path | None,
    junit_path: Path | None,
    limits: Limits,
) -> None:
    """Run every scenario in SCENARIO_DIR (its *.yaml files) and compare each log with its baseline.

    Prints one line per scenario, in file-name order, and a summary. Comparisons are those of `flightsim
    compare` (same tolerances and options): a field passes where |candidate - baseline| <= abs + rel *
    |baseline|. The new logs are written to the output folder.

    Exit 0 if every scenario is within tolerance, 1 if one is beyond it or diverged, 2 bad input (a bad
    scenario, a missing or unreadable baseline), 130 interrupted (143 on SIGTERM). With --update, exit 0
    once the baselines are written.

    Each scenario's run and comparison is estimated first and refused past the limits, before any runs; the
    memory limit is per worker (-j N runs N at once).
    """
    from concurrent.futures.process import BrokenProcessPool

    from flightsim_cli.regress import (
        Task,
        baseline_path,
        default_jobs,
        exit_code,
        outcome_line,
        run_tasks,
        summary_line,
    )
    from flightsim_cli.runner import output_files, output_paths
    from flightsim_cli.scenario import scenario_inputs

    tolerances = build_tolerances(tolerance_file, tolerance_options)
    scenarios = _load_scenarios(scenario_dir, limits)
    check_jsbsim_runs(scenarios)
    if baselines.exists() and not baselines.is_dir():
        fail(f"{baselines}: is not a folder: --baselines names the folder of the baseline logs")
    if not update and not baselines.is_dir():
        fail(f"{baselines}: no such folder of baselines (create them with --update)")
    if output_dir.resolve() == baselines.resolve():
        fail(f"--output-dir {output_dir} is the baselines folder: the new logs would overwrite the baselines")
    tasks = [Task(s, baseline_path(baselines, s), output_dir, tolerances, update) for s in scenarios]
    check_outputs([json_path, junit_path])
    logs = [path for s in scenarios for path in output_files(s, output_dir, plot=False)]
    inputs = [*scenario_inputs(scenarios), *(task.baseline for task in tasks), tolerance_file]
    check_distinct([json_path, junit_path, *logs], inputs)
    check_outputs([task.baseline for task in tasks], files_only="a baseline is read, and rewritten by --update")
    check_outputs(logs, files_only="regress reads each new log back to compare it with its baseline")
    for scenario in scenarios:  # after the kinds of the files are known: the size of a regular file only
        new_log = output_paths(scenario, output_dir, partial=False)[0]
        check_logs_fit([baseline_path(baselines, scenario)], limits, new_logs=[(new_log, scenario.estimate())])
    width = max(len(s.name) for s in scenarios)
    outcomes = []
    try:
        for outcome in run_tasks(tasks, jobs or default_jobs()):
            outcomes.append(outcome)
            click.echo(outcome_line(outcome, width, update=update))
    except KeyboardInterrupt as stop:
        for outcome in getattr(stop, "finished", []):  # done while an earlier one still flew: said too
            outcomes.append(outcome)
            click.echo(outcome_line(outcome, width, update=update))
        done = f"{len(outcomes)} of {len(tasks)} scenarios"
        fail(f"{stopped()} after {done}; every baseline is whole", interruption.exit_code())
    except BrokenProcessPool:
        fail("a worker process ended abruptly (killed? out of memory?)", EXIT_FAILED)
    _report_orphans(baselines, scenarios)
    click.echo(summary_line(outcomes, update=update))
    _write_regress_reports(outcomes, json_path, junit_path, update=update)
    code = exit_code(outcomes, update=update)
    if code:
        raise SystemExit(code)


def _load_scenarios(folder: Path, limits: Limits) -> list[Scenario]:
    """Every scenario of ``folder``, loaded and checked before any runs (exit 2 listing all problems).

    Each within ``limits``, its log read back and compared (no figure is drawn).
    """
    from flightsim_cli.regress import scenario_files, special_file_problem

    if not folder.is_dir():
        fail(f"{folder}: {'is not a folder' if folder.exists() else 'no such folder'} of scenarios")
    paths = scenario_files(folder)
    if not paths:
        fail(f"{folder}: no scenario files (*.yaml) in it")
    special = [problem for problem in map(special_file_problem, paths) if problem is not None]
    if special:
        bad_input(special)
    # as flightsim run: all problems at once; two scenarios of one name refused
    return load_all(tuple(paths), limits, plot=False, compared=True)


def _report_orphans(baselines: Path, scenarios: Sequence[Scenario]) -> None:
    from flightsim_cli.regress import orphan_baselines

    orphans = orphan_baselines(baselines, scenarios)
    if orphans:
        names = ", ".join(p.name for p in orphans)
        click.echo(f"note: baselines of no scenario (removed or renamed?): {names}", err=True)


def _write_regress_reports(
    outcomes: Sequence[Outcome], json_path: Path | None, junit_path: Path | None, *, update: bool
) -> None:
    from flightsim_cli.junit_report import junit_xml
    from flightsim_cli.regress import junit_suites, results_dict

    with _outputs_or_exit([json_path, junit_path], after_others=True) as written:  # after the logs, baselines
        if json_path is not None:
            _write_text(json_path, _json_text(results_dict(outcomes, update=update)))
            written.append(json_path)
        if junit_path is not None:
            _write_text(junit_path, junit_xml(junit_suites(outcomes, update=update), "flightsim regress"))
            written.append(junit_path)
