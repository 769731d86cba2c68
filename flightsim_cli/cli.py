"""The ``flightsim`` command line: run, check, schema and plot (validate and compare plug in here too).

Exit codes: 0 success; 1 a run failed (the simulation diverged), an output could not be written or a check
found differences; 2 bad input (a scenario, log, option or output path); 130 interrupted (Ctrl-C), 143
terminated (SIGTERM: :mod:`flightsim_cli.interruption`). Errors are one clear line each, never a traceback.

Commands import what they need when they run, not when they are listed: ``flightsim --help``, ``check``
and ``schema`` never import matplotlib, mcap or JSBSim, and ``--help`` not even numpy or the model
(``tests/test_imports.py`` checks it). A module-level import here, or in a command module, is paid by every
command and by ``--help``: keep them to click and the light modules of this package. ``check`` imports numpy
(0.05-0.08 s of its CPU): a scenario is built from the core's objects, and eleven modules of the core import numpy
at their top; ``check`` reads YAML with libyaml and its units from pint's cached factors, without pint
(:mod:`flightsim_cli.yaml_source`, :mod:`flightsim_cli.unit_cache`).
"""

from __future__ import annotations

import functools
import importlib
import json
import os
import sys
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar

import click

from flightsim_cli import interruption
from flightsim_cli.atomic_files import OutputsInterrupted, OutputWriteError, write_failure
from flightsim_cli.cli_common import (
    EXIT_FAILED,
    F,
    InputFile,
    OutputFile,
    check_distinct,
    check_outputs,
    error_line,
    fail,
    limit_options,
    load_inputs,
    output_dir_option,
)
from flightsim_cli.file_names import one_line
from flightsim_cli.interruption import signals_interrupt, stopped
from flightsim_cli.limits import (
    DEFAULT_LIMITS,
    READ_FILE_SAMPLE_BYTES,
    Limits,
    RunEstimate,
    format_bytes,
    format_count,
    read_message,
    too_large,
)
from flightsim_cli.output_schemas import SCHEMA_NAMES
from flightsim_cli.process import end_process, exit_status, reserve_standard_descriptors, unwritten_output

if TYPE_CHECKING:
    from flightsim_cli.runner import RunOutcome
    from flightsim_cli.scenario import Scenario
    from flightsim_cli.summary import RunSummary

PROGRESS_MIN_STEPS = 200_000  # show a progress bar (on a terminal) for runs longer than this
RUN_LIMITS = ("max_steps", "max_memory_bytes", "max_commands")  # the limits a flight of a scenario checks


def load_all(
    paths: tuple[Path, ...],
    limits: Limits = DEFAULT_LIMITS,
    *,
    plot: bool = True,
    compared: bool = False,
    model: str | None = None,
) -> list[Scenario]:
    """Load every scenario (all problems of all files reported at once; exit 2 if any), each within ``limits``.

    ``plot``: the figure may be drawn; ``compared``: each log is read back and compared (their memory counts);
    ``model``: every scenario is flown by this model instead of its own.
    """
    from flightsim_cli.scenario import load_scenario

    load = functools.partial(load_scenario, work_limits=limits, plot=plot, compared=compared, model=model)
    return load_inputs(paths, load)


def check_logs_fit(
    paths: list[Path],
    limits: Limits,
    *,
    figure: bool = False,
    new_logs: Sequence[tuple[Path, RunEstimate]] = (),
    extra_bytes: float = 0.0,
) -> None:
    """Exit 2 before reading the logs ``paths`` if reading them would need more memory than ``limits`` allow.

    ``new_logs``: logs that are not written yet but will be read with them (a regression's new log), each by its
    path and its run's estimate, which gives its samples and events (:attr:`RunEstimate.logged_events`), and
    the message names it as estimated; ``extra_bytes``: what the command needs besides (an export's library,
    :data:`~flightsim_cli.limits.PARQUET_BYTES`).

    A log's samples and events come from its summary's statistics (read without reading the log), else its
    samples from its size at the best compression (:data:`~flightsim_cli.limits.READ_FILE_SAMPLE_BYTES`); a
    path that cannot be read is left for the reader to report.
    """
    from flightsim_cli.mcap_log import decompressed_bytes, logged_counts  # mcap is only needed for logs

    def samples(path: Path, count: int | None) -> float:
        if count is not None:
            return count
        try:
            return path.stat().st_size / READ_FILE_SAMPLE_BYTES
        except OSError:
            return 0.0

    logged = [logged_counts(path) for path in paths]
    counts = [*(samples(path, n) for path, (n, _) in zip(paths, logged, strict=True))]
    counts += [estimate.samples for _, estimate in new_logs]
    events = [*(float(e) for _, e in logged), *(estimate.logged_events for _, estimate in new_logs)]
    message = read_message(counts, limits, events, figure=figure, extra_bytes=extra_bytes)
    if message is not None:
        names = [*map(str, paths), *(f"{path} (not written yet: estimated from its scenario)" for path, _ in new_logs)]
        fail(f"{', '.join(names)}: {message}")
    for path in paths:  # what the chunks declare, whatever the statistics say (a decompression bomb)
        if (size := decompressed_bytes(path)) > limits.max_memory_bytes:
            fail(f"{path}: {too_large(lambda n: f'its chunks hold {n} decompressed', size, limits.max_memory_bytes)}")


@contextmanager
def progress_reporter(scenario: Scenario) -> Iterator[Callable[[float], None] | None]:
    """A progress bar on stderr for long runs when stderr is a terminal; nothing otherwise."""
    steps = scenario.duration_s / scenario.dt_s
    if steps < PROGRESS_MIN_STEPS or not sys.stderr.isatty():
        yield None
        return
    with click.progressbar(length=1000, label=scenario.name, file=sys.stderr) as bar:

        def update(time_s: float) -> None:
            bar.update(int(1000 * time_s / scenario.duration_s) - bar.pos)

        yield update


class UsageLineError(click.ClickException):
    """A usage error (an unknown option, a bad value, a missing argument) as one line on stderr, exit 2.

    click prints four: its usage line, a hint, a blank line and the error. As every other error, this is
    ``error: COMMAND: MESSAGE`` (``error: flightsim run: No such option '--frob'``); ``-h`` gives the usage.
    ``command_path`` names the command where click's error does not (an option missing its value).
    """

    exit_code = 2

    def __init__(self, error: click.UsageError, command_path: str) -> None:
        super().__init__(error.format_message())
        self.command_path = error.ctx.command_path if error.ctx is not None else command_path

    def show(self, file: Any = None) -> None:
        """Print the line to stderr (``file``, click's argument, is not used: errors go to stderr)."""
        del file
        click.echo(f"error: {self.command_path}: {one_line(self.message).removesuffix('.')}", err=True)


def _usage_line(error: click.UsageError, command_path: str) -> click.ClickException:
    """``error`` of ``command_path`` as :class:`UsageLineError`, except a bare command whose usage is its help."""
    no_args_is_help = getattr(click.exceptions, "NoArgsIsHelpError", ())
    return error if isinstance(error, no_args_is_help) else UsageLineError(error, command_path)


def _subcommand_path(ctx: click.Context) -> str:
    """The command path of the subcommand ``ctx`` (the group's context) invokes (``flightsim run``)."""
    return f"{ctx.command_path} {ctx.invoked_subcommand}" if ctx.invoked_subcommand else ctx.command_path


class LazyGroup(click.Group):
    """A group whose heavier commands are imported only when used (``flightsim run`` needs no jsbsim)."""

    lazy_commands: ClassVar[dict[str, str]] = {
        "calibrate": "flightsim_cli.calibrate_cli:calibrate",
        "validate": "flightsim_cli.validation.cli:validate",
        "compare": "flightsim_cli.compare_cli:compare",
        "regress": "flightsim_cli.compare_cli:regress",
        "sweep": "flightsim_cli.sweep_cli:sweep",
        "export": "flightsim_cli.export_cli:export",
        "layout": "flightsim_cli.layout_cli:layout",
    }

    def list_commands(self, ctx: click.Context) -> list[str]:
        """Every command name, the lazy ones included."""
        return sorted({*super().list_commands(ctx), *self.lazy_commands})

    def main(self, *args: Any, **kwargs: Any) -> Any:
        """The ``main`` of click; a standard output that cannot be written (``> /dev/full``) is one line, exit 1.

        click itself handles only a closed pipe. Such an error names no file (every output file's does):
        :func:`~flightsim_cli.process.unwritten_output` says so.
        """
        try:
            return super().main(*args, **kwargs)
        except OSError as error:
            if error.filename is not None:
                raise
            raise SystemExit(unwritten_output(error, EXIT_FAILED)) from None

    def make_context(self, info_name: str | None, args: list[str], *rest: Any, **kwargs: Any) -> click.Context:
        """The arguments parsed (click's); a Ctrl-C meanwhile is one line and 130 (click said 'Aborted!', 1).

        A usage error is one line too (:class:`UsageLineError`), naming the program ``info_name``.
        """
        try:
            return super().make_context(info_name, args, *rest, **kwargs)
        except KeyboardInterrupt:
            fail(stopped(), interruption.exit_code())
        except click.UsageError as error:
            raise _usage_line(error, info_name or "flightsim") from None

    def invoke(self, ctx: click.Context) -> Any:
        """Run the command; SIGTERM stops it as Ctrl-C does, with one line and exit 130 or 143 (interruption).

        A usage error of the command (its options and arguments are parsed here) is one line (:class:`UsageLineError`).

        Also a Ctrl-C that comes out wrapped (a ``RuntimeError`` of an import it stopped), or that a library
        swallowed ("Exception ignored in ..."), so that the command does not go on, or end 0, as if not stopped.
        """
        with signals_interrupt():
            try:
                done = super().invoke(ctx)
            except KeyboardInterrupt:
                fail(stopped(), interruption.exit_code())
            except click.UsageError as error:
                raise _usage_line(error, _subcommand_path(ctx)) from None
            except Exception as error:
                if not interruption.caused_by_interrupt(error):
                    raise
                fail(stopped(), interruption.exit_code())
            if interruption.received():
                fail(stopped(), interruption.exit_code())
            return done

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        """The command ``cmd_name``, importing its module if it is a lazy one."""
        if cmd_name in self.lazy_commands and cmd_name not in self.commands:
            module, name = self.lazy_commands[cmd_name].split(":")
            self.add_command(getattr(importlib.import_module(module), name), cmd_name)
        return super().get_command(ctx, cmd_name)


def _print_version(ctx: click.Context, _param: click.Parameter, value: bool) -> None:
    """``--version``: the package's version, looked up only when asked for (see :mod:`flightsim_cli`)."""
    if value and not ctx.resilient_parsing:
        from flightsim_cli import __version__

        click.echo(f"flightsim, version {__version__}")
        ctx.exit()


@click.group(cls=LazyGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.option(
    "--version",
    is_flag=True,
    expose_value=False,
    is_eager=True,
    callback=_print_version,
    help="Show the version and exit.",
)
def main() -> None:
    """flightsim: batch flight simulation of the simplified model of Folfas, Kwok & Toh.

    Scenarios are YAML files (see `flightsim schema` and the README); runs write an MCAP log (open it in
    Foxglove) and a report figure, and print a summary.
    """
    one_blas_thread()


def command_line() -> None:
    """The ``flightsim`` program: :func:`main` (click's standalone mode), then :func:`~process.end_process`.

    First :func:`~flightsim_cli.process.reserve_standard_descriptors`.
    """
    reserve_standard_descriptors()
    status = 0
    try:
        main()
    except SystemExit as done:
        status = exit_status(done.code)
    end_process(status)


BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "GOTO_NUM_THREADS", "OMP_NUM_THREADS")  # what OpenBLAS reads


def one_blas_thread() -> None:
    """Let numpy's OpenBLAS start no worker threads, unless the user chose a number (before numpy is imported).

    flightsim's matrices are 2x2 (turbulence) and its least squares a few hundred rows, which OpenBLAS
    computes in one thread anyway; but its threads start, and spin waiting for work, with numpy's import:
    0.04-0.06 s of CPU in every command that imports numpy, a sixth of a ``flightsim check``. Dask's workers
    are started with one BLAS thread each for the same reason. A child process (a Dask worker) inherits it.
    """
    if not any(name in os.environ for name in BLAS_THREAD_VARIABLES):
        os.environ["OPENBLAS_NUM_THREADS"] = "1"


def _model_name(_ctx: click.Context, _param: click.Parameter, value: str | None) -> str | None:
    """``--model``: one of the scenario format's model names (looked up only when given: they import the core)."""
    if value is None:
        return None
    from flightsim_cli.scenario_fields import MODEL_NAMES

    if value not in MODEL_NAMES:
        raise click.BadParameter(f"{value!r} is not one of {', '.join(MODEL_NAMES)}")
    return value


def model_option(does: str) -> Callable[[F], F]:
    """``--model NAME``: every scenario is flown by this model instead of its own (run's, and check's as run's).

    ``does``: what the command does with every scenario (``Fly every scenario``).
    """
    return click.option(
        "--model",
        default=None,
        callback=_model_name,
        help=f"{does} with this model instead of its own: a name of model.name (jsbsim: JSBSim's model of the "
        "aircraft, which must name a JSBSim aircraft).",
    )


@main.command()
@click.argument("scenarios", nargs=-1, required=True, type=InputFile)
@output_dir_option("the logs and figures")
@click.option("--no-log", is_flag=True, help="Do not write the MCAP log.")
@click.option("--no-plot", is_flag=True, help="Do not write the report figure.")
@click.option(
    "--plot-format",
    type=click.Choice(["png", "svg", "pdf"]),
    default=None,
    help="Figure format (overrides the scenario's outputs.plot_format).",
)
@click.option(
    "--summary-json",
    type=OutputFile,
    default=None,
    help="Also write the summary figures of every run to this JSON file.",
)
@click.option("-q", "--quiet", is_flag=True, help="Print only errors.")
@model_option("Fly every scenario")
@limit_options(*RUN_LIMITS)
def run(
    scenarios: tuple[Path, ...],
    output_dir: Path,
    no_log: bool,
    no_plot: bool,
    plot_format: str | None,
    summary_json: Path | None,
    quiet: bool,
    model: str | None,
    limits: Limits,
) -> None:
    """Run SCENARIOS (YAML files): write NAME.mcap and NAME.png into the output folder, print a summary.

    Each run is estimated first (steps, memory, script) and refused past the limits, before anything runs.
    """
    from flightsim_cli.runner import output_files
    from flightsim_cli.scenario import scenario_inputs
    from flightsim_cli.summary import write_summary_json

    loaded = load_all(scenarios, limits, plot=not no_plot, model=model)
    if plot_format is not None:
        from dataclasses import replace

        loaded = [replace(s, outputs=replace(s.outputs, plot_format=plot_format)) for s in loaded]
    outputs = [p for s in loaded for p in output_files(s, output_dir, log=not no_log, plot=not no_plot)]
    check_outputs([*outputs, summary_json])
    check_distinct([summary_json, *outputs], scenario_inputs(loaded))
    check_jsbsim_runs(loaded)
    summaries: list[RunSummary] = []  # a run's trajectory is let go once it is written and printed
    stop, code, diverged = "", 0, 0
    for index, scenario in enumerate(loaded):
        later = _later(len(loaded) - index - 1)
        try:
            outcome = _run_one(scenario, output_dir, log=not no_log, plot=not no_plot)
        except _RunStoppedError as stopped_run:  # the finished runs' summary is still written
            stop, code = stopped_run.message + later, stopped_run.code
            break
        if outcome is None:  # it diverged, and said so: the others fly
            diverged += 1
            continue
        summaries.append(outcome.summary)
        if not quiet:
            _print_outcome(outcome)
        if outcome.result.termination == "interrupted":
            stop, code = _stop_line(outcome) + later, interruption.exit_code()
        del outcome
        if stop:
            break
    if summary_json is not None:
        try:
            write_summary_json(summary_json, summaries)
        except OSError as error:
            fail(write_failure(error, "the summary", summary_json), EXIT_FAILED)
    if stop:
        fail(stop, code)
    if diverged:
        if len(loaded) > 1:
            others = "none flew" if diverged == len(loaded) else "the others flew"
            fail(f"{diverged} of the {len(loaded)} runs diverged (above); {others}", EXIT_FAILED)
        raise SystemExit(EXIT_FAILED)


def check_jsbsim_runs(scenarios: list[Scenario]) -> None:
    """Exit 2 before anything is flown or written if JSBSim cannot fly one of the model-jsbsim ``scenarios``.

    JSBSim is set up and trimmed for each (milliseconds), as its run will be: a trim that fails is bad input.
    """
    flown = [s for s in scenarios if s.model_name == "jsbsim"]
    if not flown:
        return
    from flightsim_cli.validation.jsbsim_scenario import ScenarioRefusedError, check_scenario, refused_problem
    from flightsim_cli.yaml_source import parse_document

    for scenario in flown:
        try:
            check_scenario(scenario)
        except ScenarioRefusedError as error:  # at its field's line in the file (read again: only when refused)
            fail(f"{refused_problem(error, parse_document(scenario.path, scenario.text))}; no output written")


class _RunStoppedError(Exception):
    """A run that ends the command: interrupted while its outputs were written, or one could not be written."""

    def __init__(self, message: str, code: int) -> None:
        super().__init__(message)
        self.message, self.code = message, code


def _run_one(scenario: Scenario, output_dir: Path, *, log: bool, plot: bool) -> RunOutcome | None:
    """Fly ``scenario`` and write its outputs; None (the error said) if its simulation diverged.

    :class:`_RunStoppedError` if it was stopped while its outputs were written, or one of them could not be.
    """
    from flightsim_cli.core.simulation import SimulationDivergedError
    from flightsim_cli.runner import run_scenario

    try:
        with progress_reporter(scenario) as progress:
            return run_scenario(scenario, output_dir, log=log, plot=plot, progress=progress)
    except SimulationDivergedError as error:
        error_line(f"{scenario.path}: {error}; no output written")
        return None
    except OutputsInterrupted as stop:
        message = f"{scenario.path}: {stopped()} while writing outputs: {stop.describe()}"
        raise _RunStoppedError(message, interruption.exit_code()) from None
    except OutputWriteError as failure:
        message = f"{scenario.path}: {write_failure(failure, '')}; {failure.describe()}"
        raise _RunStoppedError(message, EXIT_FAILED) from None
    except OSError as error:
        raise _RunStoppedError(f"{scenario.path}: {write_failure(error, '')}", EXIT_FAILED) from None


def _later(count: int) -> str:
    """``; 2 later scenarios not flown`` (empty for none): what a stop leaves of a run of several."""
    return f"; {count} later scenario{'s' if count != 1 else ''} not flown" if count else ""


def _print_outcome(outcome: RunOutcome) -> None:
    from flightsim_cli.summary import format_table

    click.echo(f"{outcome.scenario.path}:")
    click.echo(format_table(outcome.summary))
    for event in outcome.result.trajectory.events:
        if event.kind == "warning":
            click.echo(f"  warning at {event.time_s:.2f} s: {event.text}")
    for label, path in (("log", outcome.log_path), ("figure", outcome.figure_path)):
        if path is not None:
            click.echo(f"  {label:<20}  {path}")


def _stop_line(outcome: RunOutcome) -> str:
    """What a run stopped by a signal says, quiet or not: how it stopped, when, what holds its flight."""
    end_s = float(outcome.result.trajectory.time_s[-1])
    kept = f"{outcome.log_path} holds the flight up to it" if outcome.log_path is not None else "no log written"
    return f"{outcome.scenario.path}: {stopped()} at t = {end_s:.3f} s: {kept}"


@main.command()
@click.argument("scenarios", nargs=-1, required=True, type=InputFile)
@model_option("Load every scenario, as run --model does (no JSBSim started),")
@limit_options(*RUN_LIMITS)
def check(scenarios: tuple[Path, ...], model: str | None, limits: Limits) -> None:
    """Validate SCENARIOS without running them (exit 0 if all are valid, 2 otherwise).

    Nothing is simulated (a trim asked for is computed: a trim that does not exist is bad input). Each run is
    estimated as `flightsim run` estimates it, and refused past the same limits; with --model, loaded for that
    model as `flightsim run --model` loads it (JSBSim's own trim is found only when it flies).
    """
    for scenario in load_all(scenarios, limits, model=model):
        estimate = scenario.estimate()
        click.echo(
            f"{one_line(str(scenario.path))}: ok ({scenario.name}: {scenario.duration_s:g} s at dt "
            f"{scenario.dt_s:g} s, {scenario.script_commands} script commands): {format_count(estimate.steps)} steps, "
            f"{format_count(estimate.samples)} logged samples, about {format_bytes(estimate.memory_bytes)} of memory"
        )


@main.command()
@click.option(
    "--output",
    "name",
    type=click.Choice(SCHEMA_NAMES),
    default="scenario",
    show_default=True,
    help="Whose schema: the scenario files', or a command's JSON output (run --summary-json, compare, "
    "regress or validate --json).",
)
def schema(name: str) -> None:
    """Print the JSON Schema of the scenario format (for editor completion and validation), or of a JSON output."""
    from flightsim_cli.output_schemas import output_schema

    click.echo(json.dumps(output_schema(name), indent=2))


@main.command()
@click.argument("log", type=InputFile)
@click.option(
    "-o",
    "--output",
    type=OutputFile,
    default=None,
    help="Figure file (default: the log's name with .png); the suffix picks png, svg or pdf.",
)
@limit_options("max_memory_bytes")
def plot(log: Path, output: Path | None, limits: Limits) -> None:
    """Draw the report figure of an existing LOG (an MCAP file written by flightsim run)."""
    from flightsim_cli.mcap_log import LogError, read_log
    from flightsim_cli.plotting import BINARY_FIGURE_FORMATS, figure_format, report_figure
    from flightsim_cli.runner import figure_title

    target = output if output is not None else log.with_suffix(".png")
    try:
        fmt = figure_format(target)
    except ValueError as error:  # names the file and the suffix
        fail(str(error))
    check_outputs([target], binary=BINARY_FIGURE_FORMATS.get(fmt, ""))
    check_distinct([target], [log])
    check_logs_fit([log], limits, figure=True)
    try:
        flight = read_log(log)
    except LogError as error:
        fail(str(error))
    meta = flight.metadata.get("flightsim", {})
    try:
        title = figure_title(meta, log.stem)
    except ValueError as error:
        fail(f"{log}: its flightsim metadata's {error}: the log is damaged")
    try:
        report_figure(flight.trajectory, target, title=title, subtitle=meta.get("description", ""))
    except OSError as error:
        fail(write_failure(error, "the figure", target), EXIT_FAILED)
    click.echo(f"figure: {target}")  # on stderr when the figure is on stdout (check_outputs)
