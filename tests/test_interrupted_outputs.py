"""An interruption between a command's outputs: the message names which are this run's and which were kept.

Each output is written atomically, one after the other, so Ctrl-C between them leaves this run's first ones
beside the earlier run's others. The message said the folder kept its earlier files; it now says which.
"""

from __future__ import annotations

import errno
import os
import signal
from pathlib import Path

import pytest
from conftest import MINIMAL_SCENARIO, describe, invoke

from flightsim_cli import plotting, sweep_run
from flightsim_cli.atomic_files import OutputsInterrupted


def interrupt(*_args: object, **_kwargs: object) -> None:
    raise KeyboardInterrupt


def small_sweep(folder: Path, masses: str) -> Path:
    """The sweep ``s.yaml`` in ``folder`` of 1-s flights of the minimal scenario, one a mass of ``masses``."""
    (folder / "base.yaml").write_text(MINIMAL_SCENARIO.replace("duration: 10 s", "duration: 1 s"), encoding="utf-8")
    sweep = folder / "s.yaml"
    sweep.write_text(f"scenario: base.yaml\nvary: {{aircraft.mass: [{masses}]}}\n", encoding="utf-8")
    return sweep


def test_a_run_stopped_at_its_figure_says_its_log_is_new_and_its_figure_the_earlier(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "s.yaml"
    path.write_text(MINIMAL_SCENARIO, encoding="utf-8")
    out = tmp_path / "out"
    assert invoke("run", path, "-o", out, "-q").exit_code == 0
    name = next(out.glob("*.mcap")).stem
    earlier = {p.name: p.read_bytes() for p in out.iterdir()}
    path.write_text(MINIMAL_SCENARIO.replace("duration: 10 s", "duration: 9 s"), encoding="utf-8")
    monkeypatch.setattr(plotting, "report_figure", interrupt)
    stopped = invoke("run", path, "-o", out, "-q")
    assert stopped.exit_code == 130, describe(stopped)
    log, figure = out / f"{name}.mcap", out / f"{name}.png"
    assert stopped.stderr == (
        f"error: {path}: interrupted while writing outputs: {log} is this run's; {figure} was not written (an "
        "earlier file, if any, is kept)\n"
    )
    assert log.read_bytes() != earlier[log.name]
    assert figure.read_bytes() == earlier[figure.name]


def test_a_sweep_stopped_at_its_figure_says_its_tables_are_new(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    sweep = small_sweep(tmp_path, "900 kg, 1000 kg")
    monkeypatch.setattr(sweep_run, "_figure", interrupt)
    stopped = invoke("sweep", sweep, "-o", tmp_path / "out")
    assert stopped.exit_code == 130, describe(stopped)
    csv, parquet, png = (tmp_path / "out" / f"s.{suffix}" for suffix in ("csv", "parquet", "png"))
    assert stopped.stderr.endswith(
        f"error: {sweep}: interrupted while writing outputs: {csv} and {parquet} are this run's; {png} was not "
        "written (an earlier file, if any, is kept)\n"
    )
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["s.csv", "s.parquet"]


@pytest.mark.parametrize(
    ("written", "unwritten", "said"),
    [
        ([], [Path("a"), Path("b")], "no output was replaced (an earlier file, if any, is kept)"),
        (
            [Path("a")],
            [Path("b"), Path("c")],
            "a is this run's; b and c were not written (an earlier file, if any, is kept)",
        ),
        ([Path("a"), Path("b")], [], "a and b are this run's"),
    ],
)
def test_what_an_interruption_between_outputs_left(written: list[Path], unwritten: list[Path], said: str) -> None:
    assert OutputsInterrupted(written, unwritten).describe() == said


def test_a_compare_stopped_at_its_figure_says_its_reports_are_new(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """It said only "terminated" where its JSON and JUnit reports were new and its figures the earlier run's."""
    path = tmp_path / "s.yaml"
    path.write_text(MINIMAL_SCENARIO, encoding="utf-8")
    assert invoke("run", path, "-o", tmp_path, "-q", "--no-plot").exit_code == 0
    log = next(tmp_path.glob("*.mcap"))
    reports = [tmp_path / "c.json", tmp_path / "c.xml"]
    monkeypatch.setattr(plotting, "overlay_figure", interrupt)
    stopped = invoke("compare", log, log, "--json", reports[0], "--junit", reports[1], "--plot", tmp_path / "c.png")
    assert stopped.exit_code == 130, describe(stopped)
    figures = f"{tmp_path / 'c.png'} and {tmp_path / 'c-difference.png'}"
    assert stopped.stderr == (
        f"error: interrupted while writing outputs: {reports[0]} and {reports[1]} are this run's; {figures} were "
        "not written (an earlier file, if any, is kept)\n"
    )
    assert all(report.exists() for report in reports)
    assert not (tmp_path / "c.png").exists()


def test_a_sweep_stopped_while_writing_its_logs_says_which_runs_are_new(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """It said only "interrupted" where some runs' files were new, one half written and the rest the earlier."""
    sweep = small_sweep(tmp_path, "900 kg, 950 kg, 1000 kg")
    flown = sweep_run.run_scenario

    def second_interrupted(scenario: object, *args: object, **kwargs: object) -> object:
        if str(getattr(scenario, "name", "")).endswith("-1"):
            raise KeyboardInterrupt
        return flown(scenario, *args, **kwargs)

    monkeypatch.setattr(sweep_run, "run_scenario", second_interrupted)
    out = tmp_path / "out"
    stopped = invoke("sweep", sweep, "-o", out, "--no-plot", "-q", "--logs", "0,1,2")
    assert stopped.exit_code == 130, describe(stopped)
    assert stopped.stderr == (
        f"error: {sweep}: interrupted while writing the logs: {out / 's.csv'} and {out / 's.parquet'} are this "
        f"run's; so are the files of run 0 in {out / 's-runs'}; run 1's scenario file and log may be this sweep's "
        "or earlier ones; run 2 not written (earlier files, if any, are kept)\n"
    )
    assert sorted(p.name for p in (out / "s-runs").iterdir()) == ["s-0.mcap", "s-0.yaml", "s-1.yaml"]


@pytest.mark.parametrize("failing", ["log", "scenario file"])
def test_a_sweep_whose_log_cannot_be_written_says_which_runs_are_new(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, failing: str
) -> None:
    """A full disk at run 1's files said only 'error: run 1: cannot write its scenario file or log ...'."""
    sweep = small_sweep(tmp_path, "900 kg, 950 kg, 1000 kg")
    out = tmp_path / "out"
    runs = out / "s-runs"
    flown, atomic = sweep_run.run_scenario, sweep_run.atomic_output

    def full_at_run_1_log(scenario: object, *args: object, **kwargs: object) -> object:
        if str(getattr(scenario, "name", "")).endswith("-1"):
            raise OSError(errno.ENOSPC, "No space left on device", str(runs / "s-1.mcap"))
        return flown(scenario, *args, **kwargs)

    def full_at_run_1_file(path: Path, *args: object) -> object:
        if path.name == "s-1.yaml":
            raise OSError(errno.ENOSPC, "No space left on device")
        return atomic(path, *args)  # type: ignore[arg-type]

    if failing == "log":
        monkeypatch.setattr(sweep_run, "run_scenario", full_at_run_1_log)
        left, files = "run 1's scenario file is this sweep's, its log", ["s-0.mcap", "s-0.yaml", "s-1.yaml"]
    else:
        monkeypatch.setattr(sweep_run, "atomic_output", full_at_run_1_file)
        left, files = "run 1's files", ["s-0.mcap", "s-0.yaml"]
    result = invoke("sweep", sweep, "-o", out, "--no-plot", "-q", "--logs", "0,1,2")
    suffix = ".mcap" if failing == "log" else ".yaml"
    assert result.exit_code == 1, describe(result)
    assert result.stderr == (
        f"error: {sweep}: cannot write run 1's {failing} {runs / ('s-1' + suffix)}: No space left on device; "
        f"{out / 's.csv'} and {out / 's.parquet'} are this run's; so are the files of run 0 in {runs}; {left} not "
        "written (earlier files, if any, are kept); run 2 not written (earlier files, if any, are kept)\n"
    )
    assert sorted(p.name for p in runs.iterdir()) == files


def test_a_stopped_sweep_that_cannot_keep_its_runs_says_it_was_stopped_and_what_it_wrote(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A full disk at the partial Parquet said only 'cannot write the sweep's table ...', not the stop or the CSV."""
    sweep = small_sweep(tmp_path, "900 kg, 1000 kg")
    out = tmp_path / "out"
    flown = sweep_run.fly_all
    monkeypatch.setattr(sweep_run, "fly_all", lambda *args: (flown(*args)[0], True))  # a Ctrl-C after the runs

    def full(path: Path, _table: object) -> None:
        raise OSError(errno.ENOSPC, "No space left on device", str(path))

    monkeypatch.setattr(sweep_run, "write_parquet", full)
    result = invoke("sweep", sweep, "-o", out, "-q")
    assert result.exit_code == 1, describe(result)
    assert result.stderr == (
        f"error: {sweep}: interrupted after 2 of 2 runs, and cannot keep the finished ones: cannot write "
        f"{out / 's.partial.parquet'}: No space left on device; {out / 's.partial.csv'} is this run's; "
        f"{out / 's.partial.parquet'} was not written (an earlier file, if any, is kept)\n"
    )
    assert sorted(p.name for p in out.iterdir()) == ["s.partial.csv"]


def test_a_second_ctrl_c_while_a_stopped_sweep_keeps_its_runs_does_not_lose_them(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Three Ctrl-C 30 ms apart: the second stopped the partial tables' writing, and no run was kept."""
    sweep = small_sweep(tmp_path, "900 kg, 1000 kg")
    flown, written = sweep_run.fly_all, sweep_run.write_csv
    monkeypatch.setattr(sweep_run, "fly_all", lambda *args: (flown(*args)[0], True))  # the first Ctrl-C
    monkeypatch.setattr(sweep_run, "write_csv", lambda *args: (os.kill(os.getpid(), signal.SIGINT), written(*args)))
    stopped = invoke("sweep", sweep, "-o", tmp_path / "out", "-q")
    assert stopped.exit_code == 130, describe(stopped)
    assert stopped.stderr.endswith("s.partial.csv and .parquet keep the finished ones\n"), stopped.stderr
    assert len((tmp_path / "out" / "s.partial.csv").read_text(encoding="utf-8").splitlines()) == 3  # header, 2 runs
    assert (tmp_path / "out" / "s.partial.parquet").exists()


def interrupted_then_plotted(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> tuple[Path, Path]:
    """A run of the minimal scenario (``tmp_path/s.yaml``) stopped at its start, and its partial log plotted.

    Returns the scenario file and the output folder, which holds minimal.partial.mcap and minimal.partial.png.
    """
    from flightsim_cli.core import simulation

    path = tmp_path / "s.yaml"
    path.write_text(MINIMAL_SCENARIO, encoding="utf-8")
    out = tmp_path / "out"
    with monkeypatch.context() as patched:
        patched.setattr(simulation._Flight, "fly", interrupt)  # Ctrl-C in the first chunk of the flight
        stopped = invoke("run", path, "-o", out, "-q")
    assert stopped.exit_code == 130, describe(stopped)
    plotted = invoke("plot", out / "minimal.partial.mcap")
    assert plotted.exit_code == 0, describe(plotted)
    assert sorted(p.name for p in out.iterdir()) == ["minimal.partial.mcap", "minimal.partial.png"]
    return path, out


def test_a_complete_run_removes_the_partial_outputs_an_interrupted_one_left_of_its_name_only(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """An interrupted run's minimal.partial.mcap (and its figure) stayed beside the later complete minimal.mcap."""
    path, out = interrupted_then_plotted(tmp_path, monkeypatch)
    decoys = [  # what the removal must leave alone: not a partial output of this scenario's name
        "minimal.partial.csv",  # a sweep named minimal, stopped, writes it
        "minimal.partial.mcap.notes",
        "minimal.partial",
        "other.partial.mcap",
        ".minimal.partial.mcap",
    ]
    for decoy in decoys:
        (out / decoy).write_text("keep me\n", encoding="utf-8")
    (out / "minimal.partial.svg").mkdir()  # a partial figure's name, but a folder
    (out / "minimal.partial.pdf").symlink_to(tmp_path / "target.pdf")  # and a link
    (tmp_path / "target.pdf").write_text("the link's target\n", encoding="utf-8")
    done = invoke("run", path, "-o", out, "-q")
    assert done.exit_code == 0, describe(done)
    assert done.stderr == ""
    assert sorted(p.name for p in out.iterdir()) == sorted(
        ["minimal.mcap", "minimal.png", "minimal.partial.svg", "minimal.partial.pdf", *decoys]
    )
    assert all((out / decoy).read_text(encoding="utf-8") == "keep me\n" for decoy in decoys)
    assert (out / "minimal.partial.svg").is_dir()
    assert (out / "minimal.partial.pdf").is_symlink()
    assert (tmp_path / "target.pdf").read_text(encoding="utf-8") == "the link's target\n"


@pytest.mark.parametrize("failure", ["figure not written", "run diverged", "figure interrupted"])
def test_a_run_that_fails_or_is_stopped_removes_no_partial_output(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, failure: str
) -> None:
    path, out = interrupted_then_plotted(tmp_path, monkeypatch)
    earlier = {p.name: p.read_bytes() for p in out.iterdir()}

    def full_disk(*_args: object, **_kwargs: object) -> None:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(out / "minimal.png"))

    if failure == "run diverged":
        path.write_text(MINIMAL_SCENARIO.replace("speed: 50 m/s", "speed: 50 m/s\n  thrust: 1e300 N"), encoding="utf-8")
    else:
        monkeypatch.setattr(plotting, "report_figure", full_disk if failure == "figure not written" else interrupt)
    failed = invoke("run", path, "-o", out, "-q")
    assert failed.exit_code == {"figure not written": 1, "run diverged": 1, "figure interrupted": 130}[failure], (
        describe(failed)
    )
    assert {p.name: p.read_bytes() for p in out.iterdir() if p.name.startswith("minimal.partial.")} == earlier


def test_a_run_stopped_right_after_its_log_was_renamed_into_place_says_the_log_is_new(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Ctrl-C between the log's rename and the note that it was written said "no output was replaced"."""
    path = tmp_path / "s.yaml"
    path.write_text(MINIMAL_SCENARIO, encoding="utf-8")
    out = tmp_path / "out"
    renamed = Path.replace

    def stopped_after(self: Path, destination: Path) -> Path:
        renamed(self, destination)
        raise KeyboardInterrupt

    monkeypatch.setattr(Path, "replace", stopped_after)
    stopped = invoke("run", path, "-o", out, "-q")
    monkeypatch.undo()
    assert stopped.exit_code == 130, describe(stopped)
    log, figure = out / "minimal.mcap", out / "minimal.png"
    assert stopped.stderr == (
        f"error: {path}: interrupted while writing outputs: {log} is this run's; {figure} was not written (an "
        "earlier file, if any, is kept)\n"
    )
    assert sorted(p.name for p in out.iterdir()) == ["minimal.mcap"]
