"""``flightsim validate``: fly climbs and turns with JSBSim and with our models, compare, report, exit code.

Exit codes: 0 every case within its tolerances; 1 a case failed a check, has no reference, or could not be
compared (trim failure, autopilot not settled...), or an output could not be written; 2 bad input (a case
file, a reference file, an output path refused before anything flies); 130 interrupted, 143 terminated
(SIGTERM), with nothing written. Problems are printed one per line on stderr, never as a traceback.
"""

from __future__ import annotations

import functools
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, NoReturn

import click

from flightsim_cli import interruption
from flightsim_cli.atomic_files import (
    OutputsInterrupted,
    OutputWriteError,
    not_written,
    outputs_in_turn,
    this_runs,
    write_failure,
)
from flightsim_cli.cli_common import (
    EXIT_FAILED,
    FolderPath,
    InputFile,
    OutputFile,
    bad_input,
    check_distinct,
    check_distinct_names,
    check_outputs,
    fail,
    junit_on_bad_input,
    limit_options,
    load_inputs,
)
from flightsim_cli.interruption import stopped
from flightsim_cli.limits import (
    DEFAULT_LIMITS,
    Limits,
    ValidationEstimate,
    cases_message,
    format_count,
    validation_messages,
)

if TYPE_CHECKING:  # the command imports these when it runs (JSBSim, matplotlib): flightsim --help lists it
    from flightsim_cli.validation.cases import Case
    from flightsim_cli.validation.reference import Reference
    from flightsim_cli.validation.runner import CaseResult, Mode, SuiteResult


def expand_case_paths(paths: list[Path]) -> list[Path]:
    """The case files named, with a folder standing for the ``*.yaml`` files in it (sorted)."""
    expanded: list[Path] = []
    for path in paths:
        expanded += sorted(path.glob("*.yaml")) if path.is_dir() else [path]
    return expanded


def load_cases(paths: list[Path], limits: Limits = DEFAULT_LIMITS) -> list[Case]:
    """Load every case file (a grid's every point); print every problem of every bad file and exit 2 if any.

    Each file is checked against ``limits``, and then all of them together (their flights are kept to the end).
    Two cases whose outputs would have one name (``a_b.yaml``'s grid point and a file ``a_b_bank-30deg.yaml``)
    are refused too.
    """
    from flightsim_cli.validation.runner import load_validation_file

    load = functools.partial(load_validation_file, limits=limits)
    named = ("case file name", "rename {which} of the files")  # a case file has no 'name': its file's names its outputs
    cases = [case for case_file in load_inputs(paths, load, *named) for case in case_file.cases]
    check_distinct_names([(case.slug, case.path) for case in cases], *named)
    estimate = ValidationEstimate.of([case.duration_s for case in cases], [len(case.flights) for case in cases])
    subject = f"the {format_count(len(cases))} cases of the {format_count(len(paths))} case files"
    held = cases_message("the case files hold", len(cases), limits, " in all")
    problems = [held, *validation_messages(subject, estimate, limits)]
    found = [problem for problem in problems if problem is not None]
    if found:
        bad_input(found, "error: ")
    return cases


def committed_references(cases: list[Case], mode: Mode, *, update: bool) -> list[Reference | None]:
    """Each case's committed reference (None when absent, or when it is about to be rewritten); exit 2 if unusable."""
    from flightsim_cli.validation.reference import ReferenceError
    from flightsim_cli.validation.runner import load_references

    if update:
        return [None] * len(cases)
    try:
        return load_references(cases, mode)
    except ReferenceError as error:
        fail(f"{error} (flightsim validate --update-reference rewrites it)")


def check_output_paths(report: Path | None, files: list[Path | None]) -> None:
    """Exit 2 before flying anything if an output cannot be written where it is asked for."""
    if report is not None and report.exists() and not report.is_dir():
        fail(f"--report {report}: exists and is not a folder")
    check_outputs(files)  # a path inside a file too (atomic_files.output_problem)


def check_distinct_outputs(
    cases: list[Case], mode: Mode, paths: list[Path], report: Path | None, files: list[Path | None], *, update: bool
) -> None:
    """Exit 2 before flying anything if an output is an input or another output (as ``regress`` refuses them).

    The inputs are the case files, the aircraft presets a prediction flies from (``--json`` on
    ``scenarios/aircraft/c172p.yaml`` replaced it) and, unless ``update`` rewrites them, their reference files;
    the outputs are ``files``, the report's files in ``report`` (its ``report.md``, each case's figures and logs)
    and, with ``update``, the reference files, checked as any output is (a folder, a path inside a file).
    """
    from flightsim_cli.validation.prediction import preset_path
    from flightsim_cli.validation.report import REPORT_NAME, case_files, log_name
    from flightsim_cli.validation.runner import reference_path

    references = list(dict.fromkeys(reference_path(case, mode) for case in cases))
    presets = list(dict.fromkeys(preset_path(case.aircraft) for case in cases)) if mode == "prediction" else []
    more: list[Path] = []  # the outputs check_output_paths has not checked yet
    if report is not None:
        more.append(report / REPORT_NAME)
        for case in cases:
            more.extend(report / name for name in case_files(case).values())
            more.extend(report / log_name(case, flight) for flight in case.flights)
    if update:
        more.extend(references)
    check_outputs(more)
    check_distinct([*files, *more], [*paths, *presets, *([] if update else references)])
    check_own_references(cases, mode, update=update)


def check_own_references(cases: list[Case], mode: Mode, *, update: bool) -> None:
    """Exit 2 before flying anything if a reference file is another case file's too.

    A reference file holds one case file's cases: two case files of the call naming one file would read each
    other's cases (or, with ``update``, write one over the other), and ``update`` would drop the references of
    the case file that the file already holds.
    """
    from flightsim_cli.validation.reference import replacement_problem
    from flightsim_cli.validation.runner import reference_path

    owners: dict[Path, tuple[Path, Path]] = {}  # a reference file's resolved path: it as given, its case file
    for case in cases:
        path = reference_path(case, mode)
        _, owner = owners.setdefault(path.resolve(), (path, case.path))
        if owner.resolve() != case.path.resolve():
            fail(f"{case.path}: its reference file {path} is also {owner}'s: give each case file its own")
    if not update:
        return
    for path, case_file in owners.values():
        if (problem := replacement_problem(path, case_file.stem)) is not None:
            fail(
                f"{case_file}: --update-reference would replace {path}, {problem}: give {case_file.name} a "
                "reference file of its own"
            )


def write_outputs(
    suite: SuiteResult, report: Path | None, junit: Path | None, json_file: Path | None, table: Path | None
) -> list[Path]:
    """Write the report, the JUnit XML, the JSON and the table asked for; exit 1 with one line if one cannot be."""
    from flightsim_cli.junit_report import write_junit
    from flightsim_cli.validation.report import (
        REPORT_NAME,
        junit_suites,
        write_fidelity_table,
        write_report,
        write_results_json,
    )

    report_file = None if report is None else report / REPORT_NAME
    try:
        with outputs_in_turn([p for p in (table, report_file, junit, json_file) if p is not None]) as written:
            if table is not None:
                write_fidelity_table(table, suite)
                written.append(table)
            if report is not None:
                written.append(write_report(report, suite))
            if junit is not None:
                write_junit(junit, junit_suites(suite), "flightsim validate")
                written.append(junit)
            if json_file is not None:
                write_results_json(json_file, suite)
                written.append(json_file)
    except OutputsInterrupted as stop:
        said = _interrupted_outputs(stop, report_file)
        fail(f"{stopped()} while writing outputs: {said}", interruption.exit_code())
    except OutputWriteError as failure:  # a full disk: which outputs are this run's, as for an interruption
        reason = write_failure(failure, "" if failure.filename else "an output")
        fail(f"{reason}; {_interrupted_outputs(failure, report_file)}", EXIT_FAILED)
    except OSError as error:
        fail(write_failure(error, "" if error.filename else "an output"), EXIT_FAILED)
    except ValueError as error:
        fail(f"cannot write the outputs: {error}", EXIT_FAILED)
    return written


def _interrupted_outputs(stop: OutputsInterrupted | OutputWriteError, report_file: Path | None) -> str:
    """What an interruption (or a failure to write one) between the outputs left.

    A report (``report_file``, in its folder) stopped while it was written is partly this run's.
    """
    if report_file is None or report_file not in stop.unwritten:
        return stop.describe()
    partly = (
        f"{report_file.parent} may hold some of this run's figures and logs beside earlier ones ({report_file.name} is "
    )
    partly += "not this run's)"
    others = not_written([path for path in stop.unwritten if path != report_file])
    return "; ".join(part for part in (partly, this_runs(stop.written), others) if part)


@click.command(context_settings={"help_option_names": ["-h", "--help"]})
@click.argument("cases", nargs=-1, type=InputFile)
@click.option(
    "--report",
    "report",
    type=FolderPath,
    default=None,
    metavar="DIR",
    help="Write a Markdown report, overlay and difference figures and every flight's MCAP log into this folder.",
)
@click.option(
    "--junit",
    type=OutputFile,
    default=None,
    metavar="FILE",
    help="Write JUnit XML: a testsuite per case, a testcase per check (also on bad input: one error).",
)
@click.option(
    "--json",
    "json_file",
    type=OutputFile,
    default=None,
    metavar="FILE",
    help="Write every figure as JSON.",
)
@click.option(
    "--table",
    type=OutputFile,
    default=None,
    metavar="FILE",
    help="Write the fidelity summary (per case file, model and limited figure: the largest error) as Markdown.",
)
@click.option(
    "--update-reference",
    is_flag=True,
    help="Rewrite the reference results of the cases run (the golden files in validation/reference/).",
)
@click.option(
    "--replay",
    is_flag=True,
    help="Replay JSBSim's flight into our models (a kinematic check: they are fed JSBSim's thrust and attitude) "
    "instead of predicting it.",
)
@click.option("-q", "--quiet", is_flag=True, help="Print only one line per case and the summary.")
@junit_on_bad_input("junit", "validate")
@limit_options("max_steps", "max_memory_bytes", "max_cases")
def validate(
    cases: tuple[Path, ...],
    report: Path | None,
    junit: Path | None,
    json_file: Path | None,
    table: Path | None,
    update_reference: bool,
    replay: bool,
    quiet: bool,
    limits: Limits,
) -> None:
    """Fly CASES (case YAML files or folders of them; default: every shipped case) with JSBSim and our models.

    By default our models predict each case: they trim themselves at its start and fly their own holds from
    the aircraft's committed preset, and nothing of JSBSim's flight enters them. With --replay they are fed
    JSBSim's flight instead (a kinematic check). Prints a table of figures per case (JSBSim, each model, and
    their differences) and a summary with the wall time. Exit 0 when every case is within its tolerances, 1
    when one is not, 2 on bad input (also: more cases, flight steps or memory than the limits allow, refused
    before anything flies).
    """
    from flightsim_cli.validation.report import case_text, summary_line, summary_text, thinned
    from flightsim_cli.validation.runner import MODE_TEXT, run_suite, shipped_case_paths

    paths = expand_case_paths(list(cases)) if cases else shipped_case_paths()
    if not paths:
        fail("no validation cases to run (a folder given holds no *.yaml files)")
    check_output_paths(report, [junit, json_file, table])
    shown: list[CaseResult] = []

    def show(result: CaseResult) -> None:
        shown.append(result)
        click.echo(summary_line(result) if quiet else case_text(result) + "\n")
        sys.stdout.flush()

    def interrupted(done: str) -> NoReturn:
        fail(f"{stopped()} {done}; no reference, report or other output written", interruption.exit_code())

    try:  # the cases are loaded (JSBSim's aircraft is read for them) and checked
        loaded = load_cases(paths, limits)
        mode: Mode = "replay" if replay else "prediction"
        check_distinct_outputs(loaded, mode, paths, report, [junit, json_file, table], update=update_reference)
        references = committed_references(loaded, mode, update=update_reference)
    except KeyboardInterrupt:
        interrupted("before any case flew")
    click.echo(f"mode: {MODE_TEXT[mode]}\n")
    sys.stdout.flush()  # before the first flight: a reader of a pipe sees that the cases have begun
    try:
        suite = run_suite(loaded, references, mode, update_reference=update_reference, on_result=show, keep=thinned)
    except KeyboardInterrupt as stop:
        if isinstance(stop, OutputsInterrupted) and stop.written:  # between --update-reference's files
            said = f"while writing the reference results: {stop.describe()}; no report or other output written"
            fail(f"{stopped()} {said}", interruption.exit_code())
        interrupted(f"after {len(shown)} of {len(loaded)} cases")
    except BrokenPipeError:  # the standard output's reader has gone (| head): said nothing of, as for every command
        raise
    except OSError as error:  # --update-reference's files (a full disk): each is written whole or not at all
        written = error.describe() if isinstance(error, OutputWriteError) and error.written else ""
        fail(f"{write_failure(error, 'the reference results')}{'; ' if written else ''}{written}", EXIT_FAILED)
    for path in suite.references_written:
        click.echo(f"reference written: {path}")
    started = time.perf_counter()
    written = write_outputs(suite, report, junit, json_file, table)
    if written and not quiet:
        click.echo("\n".join(f"wrote {path}" for path in written))
        click.echo(f"outputs written in {time.perf_counter() - started:.2f} s")
    click.echo(summary_text(suite).splitlines()[-1] if quiet else summary_text(suite))
    raise SystemExit(0 if suite.passed else EXIT_FAILED)
