"""Real signals to real processes: SIGTERM stops run, regress (its workers too) and validate as Ctrl-C does; Ctrl-C
stops a sweep on a local Dask cluster.

A run stopped by SIGTERM writes its partial log and exits 143 (128 + 15, as a shell reports it; Ctrl-C is 130);
no traceback, no temporary, every earlier output whole. A process killed outright (kill -9) cannot clean up:
the next run into that folder removes the temporaries it left of the names it writes, and nothing else.
Each test polls a bounded number of times for the process to be busy (its CPU time, from /proc) before it
signals it; nothing asserts on wall-clock time.
"""

from __future__ import annotations

import contextlib
import csv
import os
import pty
import re
import select
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pytest

from flightsim_cli.mcap_log import read_log
from flightsim_cli.sweep import DASK_CHUNK_RUNS
from tests.conftest import MINIMAL_SCENARIO, REPO, describe, invoke
from tests.hostile import one_line_error, snapshot, temporaries

pytestmark = pytest.mark.skipif(
    not Path("/proc/self/task").exists() or os.name != "posix", reason="needs POSIX signals and Linux /proc"
)

LEVEL = "speed: 50.0169614088 m/s\n  thrust: 980.665 N"  # L = W, T = D: level flight
LONG = MINIMAL_SCENARIO.replace("duration: 10 s", "duration: 250 h").replace("speed: 50 m/s", LEVEL)
LONG += (
    "outputs: {log_rate: 0.01 Hz}\n"  # 90 million steps (the limit is 100 million): far more than any test waits for
)


# Two flights that must both still fly when they are signalled (a regression's two workers): ten times LONG, so
# that one worker's start delayed by a busy machine cannot let the other's flight end first; the steps' limit is
# raised for them. They are signalled as soon as both fly, whatever their length.
LONG_PAIR = LONG.replace("duration: 250 h", "duration: 2500 h")
LONG_PAIR_OPTIONS = ("--max-steps", "1e10")


def cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def children(pid: int) -> list[int]:
    """The child processes of every thread of ``pid`` (Dask's local cluster starts processes from a thread)."""
    found = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        with contextlib.suppress(FileNotFoundError):  # a thread that ended meanwhile
            found += [int(p) for p in (task / "children").read_text().split()]
    return found


def _command_line(pid: int) -> bytes:
    with contextlib.suppress(FileNotFoundError):  # one that ended meanwhile
        return Path(f"/proc/{pid}/cmdline").read_bytes()
    return b""


def workers(pid: int) -> list[int]:
    """The spawned pool's worker processes among the children of ``pid`` (not multiprocessing's resource tracker)."""
    return [c for c in children(pid) if b"spawn_main" in _command_line(c)]


def forked_workers(pid: int) -> list[int]:
    """A local Dask cluster's workers: the children of the fork server that ``pid`` started (sweep_run)."""
    servers = [c for c in children(pid) if b"multiprocessing.forkserver" in _command_line(c)]
    return [worker for server in servers for worker in children(server)]


def gone(pid: int) -> bool:
    status = Path(f"/proc/{pid}/status")
    return not status.exists() or "zombie" in status.read_text()


def start(*args: str | Path, **options: object) -> subprocess.Popen[str]:
    command = [sys.executable, "-m", "flightsim_cli", *map(str, args)]
    streams: dict[str, object] = {"stdout": subprocess.PIPE, "stderr": subprocess.PIPE}
    return subprocess.Popen(command, text=True, **{**streams, **options})  # type: ignore[call-overload]


def wait_until_busy(process: subprocess.Popen[str], pids: int = 1, cpu_s: float = 3.0) -> list[int]:
    """Poll (up to a minute) until the process (or its ``pids`` workers) has used ``cpu_s`` of CPU each.

    A run of :data:`LONG` starts flying after well under a second of CPU on an idle machine, and flies for
    some 12 s of CPU here: 3 s leaves room on both sides for a loaded machine, whose CPU time stretches too
    (two processes on one core's two hyperthreads).
    """
    busy = [process.pid]
    for _ in range(1200):
        busy = workers(process.pid) if pids > 1 else [process.pid]
        if len(busy) == pids and all(cpu_seconds(p) >= cpu_s for p in busy):
            break
        time.sleep(0.05)
    assert process.poll() is None, "the process ended before it was signalled"
    return busy


@pytest.mark.parametrize(
    ("signum", "code", "said"),
    [(signal.SIGTERM, 143, "terminated (SIGTERM)"), (signal.SIGHUP, 129, "hung up (SIGHUP)")],
)
def test_sigterm_or_a_hang_up_stops_a_run_with_its_partial_log(
    tmp_path: Path, signum: int, code: int, said: str
) -> None:
    """The summary says which signal stopped the run (it said "interrupted" for every signal)."""
    out = tmp_path / "out"
    short = tmp_path / "minimal.yaml"
    short.write_text(MINIMAL_SCENARIO, encoding="utf-8")
    assert invoke("run", short, "-o", out, "-q").exit_code == 0
    good = (out / "minimal.mcap").read_bytes()
    short.write_text(LONG, encoding="utf-8")
    before = snapshot(tmp_path)
    process = start("run", short, "-o", out)
    wait_until_busy(process)
    process.send_signal(signum)
    stdout, stderr = process.communicate(timeout=120)
    assert process.returncode == code, stdout + stderr
    assert "Traceback" not in stdout + stderr
    assert re.search(rf"^  stopped by +{re.escape(said)} at t = \d+\.\d\d s \(partial result\)$", stdout, re.M), stdout
    assert (out / "minimal.mcap").read_bytes() == good
    partial = read_log(out / "minimal.partial.mcap")
    assert partial.events[-1].kind == "interrupted"
    assert partial.events[-1].text.startswith(f"run {said} at t = ")  # the log's event names the signal too
    assert 0.0 < partial.trajectory.time_s[-1] < 900000.0
    assert sorted(p.name for p in out.iterdir()) == ["minimal.mcap", "minimal.partial.mcap", "minimal.png"]
    assert temporaries(tmp_path) == []
    after = snapshot(tmp_path)
    assert {k: v for k, v in after.items() if not k.startswith("out")} == {
        k: v for k, v in before.items() if not k.startswith("out")
    }


@pytest.mark.parametrize(("options", "kept"), [(["--no-log", "--no-plot"], "no log written"),
                                              (["-q"], "{out}/minimal.partial.mcap holds the flight up to it")],
                         ids=["no log", "quiet"])  # fmt: skip
def test_a_stopped_run_says_how_it_stopped_and_what_holds_its_flight(
    tmp_path: Path, options: list[str], kept: str
) -> None:
    """It said "interrupted: the log above holds the flight" after a SIGTERM with no log (fuzzing), nothing with -q."""
    scenario = tmp_path / "long.yaml"
    scenario.write_text(LONG, encoding="utf-8")
    second = tmp_path / "second.yaml"
    second.write_text(MINIMAL_SCENARIO.replace("name: minimal", "name: second"), encoding="utf-8")
    out = tmp_path / "out"
    process = start("run", scenario, second, "-o", out, *options)
    wait_until_busy(process)
    process.send_signal(signal.SIGTERM)
    stdout, stderr = process.communicate(timeout=120)
    assert process.returncode == 143, stdout + stderr
    said = re.fullmatch(rf"error: {re.escape(str(scenario))}: terminated \(SIGTERM\) at t = (\d+\.\d{{3}}) s: "
                        rf"{re.escape(kept.format(out=out))}; 1 later scenario not flown\n", stderr)  # fmt: skip
    assert said is not None, stderr
    assert 0.0 < float(said.group(1)) < 900000.0
    assert ("terminated (SIGTERM) at t = " in stdout) == ("-q" not in options)  # the summary table, unless quiet


def test_a_sigterm_ignored_by_the_parent_stays_ignored(tmp_path: Path) -> None:
    """As nohup asks: SIGTERM does nothing, Ctrl-C still stops the run (130)."""
    scenario = tmp_path / "long.yaml"
    scenario.write_text(LONG, encoding="utf-8")

    def ignore_sigterm() -> None:
        signal.signal(signal.SIGTERM, signal.SIG_IGN)

    process = start("run", scenario, "-o", tmp_path / "out", "-q", preexec_fn=ignore_sigterm)
    wait_until_busy(process)
    process.send_signal(signal.SIGTERM)
    used = cpu_seconds(process.pid)
    for _ in range(1200):  # until it has flown on for another half second of CPU: it was not stopped
        if process.poll() is not None or cpu_seconds(process.pid) >= used + 0.5:
            break
        time.sleep(0.05)
    assert process.poll() is None, "SIGTERM stopped a run that was told to ignore it"
    process.send_signal(signal.SIGINT)
    stdout, stderr = process.communicate(timeout=120)
    assert process.returncode == 130, stdout + stderr
    assert "Traceback" not in stderr


@pytest.mark.slow
@pytest.mark.parametrize("whom", ["the main process", "the process group"])
def test_sigterm_stops_a_regression_and_its_workers(tmp_path: Path, whom: str) -> None:
    # Two long flights (LONG_PAIR) in two workers, terminated while both fly: by a kill of the main process alone
    # (it passes the interruption on), or of the whole group, as a CI runner's timeout does.
    suite = suite_of(tmp_path, "ab", LONG_PAIR)
    baselines, out = tmp_path / "baselines", tmp_path / "out"
    options = ("--update", "-j", "2", "-o", out, *LONG_PAIR_OPTIONS)
    process = start("regress", suite, "--baselines", baselines, *options, start_new_session=True)
    pool = wait_until_busy(process, pids=2, cpu_s=1.0)
    if whom == "the main process":
        process.send_signal(signal.SIGTERM)
    else:
        os.killpg(process.pid, signal.SIGTERM)
    stdout, stderr = process.communicate(timeout=120)
    assert process.returncode == 143, stdout + stderr
    assert (stdout, stderr) == ("", "error: terminated (SIGTERM) after 0 of 2 scenarios; every baseline is whole\n")
    assert not baselines.exists() or list(baselines.iterdir()) == []
    # a stopped run keeps no partial log (they left a.partial.mcap and b.partial.mcap)
    assert not out.exists() or list(out.iterdir()) == []
    assert len(pool) == 2
    for _ in range(1200):  # the pool's workers end after the main process (they were told to stop)
        if all(gone(pid) for pid in pool):
            break
        time.sleep(0.05)
    assert all(gone(pid) for pid in pool)
    assert temporaries(tmp_path) == []


def wait_for_workers(process: subprocess.Popen[str], pids: int) -> list[int]:
    """Poll (up to a minute) until the process has started its ``pids`` workers: they may still be importing."""
    found: list[int] = []
    for _ in range(1200):
        found = workers(process.pid)
        if len(found) == pids:
            break
        time.sleep(0.01)
    assert process.poll() is None, "the process ended before it was signalled"
    return found


def suite_of(tmp_path: Path, names: str, text: str) -> Path:
    suite = tmp_path / "scenarios"
    suite.mkdir(exist_ok=True)
    for name in names:
        (suite / f"{name}.yaml").write_text(text.replace("name: minimal", f"name: {name}"), encoding="utf-8")
    return suite


@pytest.mark.slow
@pytest.mark.parametrize(("whom", "signum", "code"), [("the main process", signal.SIGTERM, 143),
                                                      ("the process group", signal.SIGINT, 130)])  # fmt: skip
def test_a_regression_stopped_while_its_workers_start_ends_at_once_in_one_line(
    tmp_path: Path, whom: str, signum: int, code: int
) -> None:
    """Stopped while the workers still imported, the pool broke: two tracebacks, and the command never ended.

    Now the workers start with the signals held back and take them once their handlers are set.
    """
    suite = suite_of(tmp_path, "abcd", LONG)
    baselines, out = tmp_path / "baselines", tmp_path / "out"
    process = start(
        "regress", suite, "--baselines", baselines, "--update", "-j", "2", "-o", out, start_new_session=True
    )
    pool = wait_for_workers(process, 2)
    if whom == "the main process":
        process.send_signal(signum)
    else:
        os.killpg(process.pid, signum)
    stdout, stderr = process.communicate(timeout=120)
    assert process.returncode == code, stdout + stderr
    said = "terminated (SIGTERM)" if signum == signal.SIGTERM else "interrupted"
    assert stderr == f"error: {said} after 0 of 4 scenarios; every baseline is whole\n"
    assert stdout == ""
    assert all(gone(pid) for pid in pool)  # ended before the main process, not after it
    assert not baselines.exists() or list(baselines.iterdir()) == []
    assert temporaries(tmp_path) == []


@pytest.mark.slow
def test_an_update_stopped_with_sigint_ignored_writes_no_baseline_after_it_says_so(tmp_path: Path) -> None:
    """A background job ignores SIGINT, and so did its workers while they started: stopped then, they flew on
    and rewrote baselines for seconds after the command had said "every baseline is whole" and ended.

    Now the workers take the held signal once started and fly nothing; the command ends after them.
    """
    flight = MINIMAL_SCENARIO.replace("duration: 10 s", "duration: 40 h") + "outputs: {log_rate: 0.01 Hz}\n"
    suite = suite_of(tmp_path, "abcd", flight)
    baselines, out = tmp_path / "baselines", tmp_path / "out"
    assert invoke("regress", suite, "--baselines", baselines, "--update", "-o", out, "-j", "1").exit_code == 0
    suite_of(tmp_path, "abcd", flight.replace("speed: 50 m/s", "speed: 51 m/s"))  # every baseline is now beyond
    before = {path.name: path.read_bytes() for path in baselines.iterdir()}

    command = [sys.executable, "-m", "flightsim_cli", "regress", str(suite), "--baselines", str(baselines),
               "--update", "-j", "2", "-o", str(out)]  # fmt: skip
    background = ["sh", "-c", 'trap "" INT; exec "$@"', "sh", *command]  # as `regress ... &` in a script starts
    process = subprocess.Popen(background, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    pool = wait_for_workers(process, 2)
    process.send_signal(signal.SIGTERM)
    stdout, stderr = process.communicate(timeout=120)
    assert process.returncode == 143, stdout + stderr
    assert stderr == "error: terminated (SIGTERM) after 0 of 4 scenarios; every baseline is whole\n"
    assert stdout == ""
    assert all(gone(pid) for pid in pool)
    for _ in range(100):  # nothing changes after the end (each flight takes a second or two)
        time.sleep(0.05)
        assert {path.name: path.read_bytes() for path in baselines.iterdir()} == before
    assert temporaries(tmp_path) == []


@pytest.mark.slow
def test_a_ctrl_c_to_a_background_regressions_group_is_ignored_by_its_workers_too(tmp_path: Path) -> None:
    """Started ignoring SIGINT, the command ignored a Ctrl-C to its group but its workers did not: "a worker
    process ended abruptly", exit 1 (fuzzing). The ignore now holds for all of them: the update finishes."""
    flight = LONG.replace("duration: 250 h", "duration: 150 h")
    suite = suite_of(tmp_path, "ab", flight)  # a flight of some seconds in each worker
    baselines, out = tmp_path / "baselines", tmp_path / "out"
    command = [sys.executable, "-m", "flightsim_cli", "regress", str(suite), "--baselines", str(baselines),
               "--update", "-j", "2", "-o", str(out)]  # fmt: skip
    background = ["sh", "-c", 'trap "" INT; exec "$@"', "sh", *command]
    process = subprocess.Popen(background, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               start_new_session=True)  # fmt: skip
    wait_until_busy(process, pids=2, cpu_s=1.0)
    os.killpg(process.pid, signal.SIGINT)
    stdout, stderr = process.communicate(timeout=300)
    assert process.returncode == 0, stdout + stderr
    assert stderr == ""
    assert sorted(p.name for p in baselines.iterdir()) == ["a.mcap", "b.mcap"]


CASE = REPO / "validation" / "cases" / "c172p-climb.yaml"
SIGNALS = [(signal.SIGTERM, 143, "terminated (SIGTERM)"), (signal.SIGINT, 130, "interrupted")]


@pytest.mark.slow
@pytest.mark.parametrize(("signum", "code", "said"), SIGNALS)
def test_a_signal_stops_validate_with_nothing_written(tmp_path: Path, signum: int, code: int, said: str) -> None:
    case = tmp_path / "cases" / "long-climb.yaml"
    case.parent.mkdir()
    # 600 s: within the limits (500 MB: 675 s), and long enough that a fast machine still flies when signalled
    text = CASE.read_text(encoding="utf-8").replace("duration: 60 s", "duration: 600 s")
    case.write_text(text.replace("reference: ../reference/c172p-climb.json", "reference: long.json"), encoding="utf-8")
    before = snapshot(tmp_path)
    outputs = ["--report", tmp_path / "report", "--json", tmp_path / "v.json", "--junit", tmp_path / "v.xml"]
    process = start("validate", case, "--update-reference", *outputs)
    assert process.stdout is not None
    # the mode line is flushed before the first flight: JSBSim's aircraft is read and the case loaded by then,
    # which on a fresh machine can take more CPU than wait_until_busy waits for
    first = process.stdout.readline()
    assert first.startswith("mode: prediction"), first
    wait_until_busy(process)
    process.send_signal(signum)
    stdout, stderr = process.communicate(timeout=120)
    assert process.returncode == code, first + stdout + stderr
    assert stderr == f"error: {said} after 0 of 1 cases; no reference, report or other output written\n"
    assert snapshot(tmp_path) == before  # no reference long.json, no report, no JSON or JUnit file, no temporary


@pytest.mark.slow
@pytest.mark.parametrize(("signum", "code", "said"), SIGNALS)
def test_a_signal_stops_calibrate_saying_that_the_preset_was_not_written(
    tmp_path: Path, signum: int, code: int, said: str
) -> None:
    # it said only "error: interrupted"
    preset = tmp_path / "c172p.yaml"
    preset.write_text("# an earlier preset\n", encoding="utf-8")
    before = snapshot(tmp_path)
    # a thrust table every 1 kt: some 19 s of CPU here, so that it still calibrates when signalled
    process = start("calibrate", "c172p", "-o", preset, "--table-speed-step", "1 kt")
    wait_until_busy(process)
    process.send_signal(signum)
    stdout, stderr = process.communicate(timeout=120)
    assert process.returncode == code, stdout + stderr
    assert stderr == (
        f"error: {said} during the calibration; {preset} was not written (an earlier file, if any, is kept)\n"
    )
    assert stdout == ""
    assert snapshot(tmp_path) == before  # the earlier preset whole, no temporary


# --- kill -9: the stale temporaries of the next run's names are removed, and nothing else ---

KILLED_WRITER = """
import os, signal, sys
from pathlib import Path
from flightsim_cli.atomic_files import atomic_output
with atomic_output(Path(sys.argv[1])) as stream:
    stream.write(b"half an output")
    stream.flush()
    os.kill(os.getpid(), signal.SIGKILL)  # as kill -9 would, while the output is being written
"""


def stale_temporary(path: Path) -> tuple[Path, int]:
    """The temporary a process killed (kill -9) while writing ``path`` left behind, and that process's id."""
    process = subprocess.Popen([sys.executable, "-c", KILLED_WRITER, str(path)], cwd=REPO)
    assert process.wait(timeout=120) == -signal.SIGKILL
    left = [p for p in temporaries(path.parent) if p.name.startswith(f".{path.name}.")]
    assert len(left) == 1, left
    return left[0], process.pid


def test_a_regression_stopped_removes_what_its_killed_workers_were_writing(tmp_path: Path) -> None:
    """A worker not gone within STOP_WAIT_S is killed outright: the temporaries it was writing were left."""
    from flightsim_cli.regress import Task, _remove_temporaries
    from flightsim_cli.scenario import load_scenario
    from flightsim_cli.tolerances import Tolerances

    path = tmp_path / "a.yaml"
    path.write_text(MINIMAL_SCENARIO.replace("name: minimal", "name: a"), encoding="utf-8")
    out, baselines = tmp_path / "out", tmp_path / "baselines"
    task = Task(load_scenario(path), baselines / "a.mcap", out, Tolerances(), update=True)
    stale = [stale_temporary(folder / name) for folder, name in [(out, "a.mcap"), (out, "a.partial.mcap"),
                                                                 (baselines, "a.mcap")]]  # fmt: skip
    other = stale_temporary(out / "b.mcap")  # another task's, given before the stop: not this one's to remove
    _remove_temporaries(task)
    assert temporaries(tmp_path) == [other[0]], [p for p, _ in stale]


@pytest.mark.parametrize("command", ["run", "regress"])
def test_the_next_run_removes_the_stale_temporaries_of_its_names_only(tmp_path: Path, command: str) -> None:
    out = tmp_path / "out"
    out.mkdir()
    name = "minimal" if command == "run" else "a"
    outputs = [f"{name}.mcap", f"{name}.partial.mcap"] + ([f"{name}.png"] if command == "run" else [])
    stale = [stale_temporary(out / output) for output in outputs]
    dead = stale[0][1]
    host = re.fullmatch(rf"\.{name}\.mcap\.([0-9a-f]{{8}})-{dead}-[0-9a-f]{{8}}\.partial", stale[0][0].name)
    assert host is not None, stale[0][0].name
    tag = host[1]
    other_host = f"{int(tag, 16) ^ 1:08x}"
    decoys = {  # what the cleaning must leave alone, each for its own reason
        f".other.mcap.{tag}-{dead}-0123abcd.partial": "not a name this run writes",
        f".{name}.mcap.{tag}-{os.getpid()}-0123abcd.partial": "its writer still runs",
        f".{name}.mcap.{other_host}-{dead}-0123abcd.partial": "written on another machine",
        f".{name}.mcap.{tag}-{dead}-0123ABCD.partial": "not the exact pattern (upper case)",
        f".{name}.mcap.{tag}-{dead}-0123abcd.partial.bak": "not the exact pattern (a suffix after it)",
        f"{name}.mcap.{tag}-{dead}-0123abcd.partial": "not the exact pattern (no leading dot)",
        f".{name}.mcap.notes": "a user's file",
        f"{name}.mcap.partial": "a user's file",
    }
    for decoy in decoys:
        (out / decoy).write_text("keep me\n", encoding="utf-8")
    (out / f".{name}.mcap.{tag}-{dead}-abcdef01.partial").mkdir()  # the pattern, but a folder
    (out / f".{name}.mcap.{tag}-{dead}-abcdef02.partial").symlink_to(tmp_path / "target")  # the pattern, but a link
    (tmp_path / "target").write_text("the link's target\n", encoding="utf-8")
    scenario = tmp_path / "scenarios" / f"{name}.yaml"
    scenario.parent.mkdir()
    scenario.write_text(MINIMAL_SCENARIO.replace("name: minimal", f"name: {name}"), encoding="utf-8")
    if command == "run":
        result = invoke("run", scenario, "-o", out, "-q")
    else:
        result = invoke("regress", scenario.parent, "--baselines", tmp_path / "baselines", "--update", "-o", out)
    assert result.exit_code == 0, describe(result)
    left = {p.name for p in out.iterdir()}
    assert not left & {path.name for path, _ in stale}, "a stale temporary of this run's names is still there"
    assert set(decoys) <= left
    assert (out / f".{name}.mcap.{tag}-{dead}-abcdef01.partial").is_dir()
    assert (out / f".{name}.mcap.{tag}-{dead}-abcdef02.partial").is_symlink()
    assert (tmp_path / "target").read_text(encoding="utf-8") == "the link's target\n"
    assert all((out / decoy).read_text(encoding="utf-8") == "keep me\n" for decoy in decoys)


# --- any command: a signal while it works is one line and 128 + its number (in-process, the real handler) ---


def _signalling(signum: int) -> object:
    def send(*_args: object, **_kwargs: object) -> None:
        os.kill(os.getpid(), signum)  # delivered to this (the main) thread: the handler raises right here
        raise AssertionError("the signal did not stop the command")

    return send


@pytest.mark.parametrize(
    ("signum", "code", "said"),
    [
        (signal.SIGTERM, 143, "terminated (SIGTERM)"),
        (signal.SIGINT, 130, "interrupted"),
        (signal.SIGHUP, 129, "hung up (SIGHUP)"),
    ],
)
@pytest.mark.parametrize(
    ("command", "where"),
    [
        ("compare", "flightsim_cli.mcap_log.read_log"),  # the commands import their work when they run
        ("plot", "flightsim_cli.mcap_log.read_log"),
        ("check", "flightsim_cli.scenario.load_scenario"),
        ("calibrate", "flightsim_cli.validation.jsbsim_calibration.calibrate_aircraft"),
    ],
)
def test_a_signal_stops_any_command_with_one_line(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, command: str, where: str, signum: int, code: int, said: str
) -> None:
    log = tmp_path / "a.mcap"
    log.write_bytes(b"not read: the signal comes first")
    args = {
        "compare": ["compare", log, log, "--json", tmp_path / "c.json"],
        "plot": ["plot", log, "-o", tmp_path / "a.png"],
        "check": ["check", REPO / "scenarios" / "climb.yaml"],
        "calibrate": ["calibrate", "c172p", "-o", tmp_path / "p.yaml"],
    }[command]
    handlers = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    monkeypatch.setattr(where, _signalling(signum))
    before = snapshot(tmp_path)
    result = invoke(*args)
    one_line_error(result, code, f"error: {said}")
    assert snapshot(tmp_path) == before
    assert {s: signal.getsignal(s) for s in handlers} == handlers  # the command put the handlers back


def read_terminal(
    master: int, process: subprocess.Popen[str], until: Callable[[str], bool] = lambda _text: False
) -> str:
    """What the process wrote to the terminal ``master`` (a pseudo-terminal's), up to ``until`` it, or to its end.

    Polls a bounded number of times (a few minutes), never on wall-clock time.
    """
    text = ""
    for _ in range(3000):
        if until(text):
            return text
        ready, _, _ = select.select([master], [], [], 0.1)
        if not ready:
            if process.poll() is not None:
                return text
            continue
        try:
            data = os.read(master, 65536)
        except OSError:  # EIO: the terminal's other end closed, every process that held it ended
            return text
        if not data:
            return text
        text += data.decode("utf-8", "replace")
    raise AssertionError(f"no end of the terminal's output: {text[-300:]!r}")


BAR = re.compile(r"\x1b\[\?25lruns  \[[#-]+\] +(\d+)%(?:  \d\d:\d\d:\d\d)?")  # click's, redrawn after a \r


def chunks_shown(text: str) -> bool:
    """Whether the sweep's progress bar shows runs finished (their chunk has come back to the main process)."""
    return any(int(percent) > 0 for percent in BAR.findall(text))


@pytest.mark.slow
def test_ctrl_c_stops_a_dask_sweep_with_one_line_keeping_its_finished_chunks(tmp_path: Path) -> None:
    """A terminal's Ctrl-C reaches the whole process group: the local cluster's workers must not print a word.

    On a terminal (a pseudo-terminal here), as a user sees it: the progress bar, then the one line on a line of
    its own, and the cursor the bar hid shown again (it stayed hidden, the line written on the bar's). The
    signal comes once the bar shows a finished chunk.
    """
    base = MINIMAL_SCENARIO.replace("duration: 10 s", "duration: 60 s").replace("speed: 50 m/s", LEVEL)
    (tmp_path / "base.yaml").write_text(base, encoding="utf-8")
    runs = 24_000  # each worker builds its half (about 3 s of CPU) before any chunk flies, then flies 10 s
    sweep = tmp_path / "mc.yaml"
    sweep.write_text(
        f"name: mc\nscenario: base.yaml\nsamples: {runs}\nseed: 1\nvary:\n"
        "  initial.thrust: {uniform: [970 N, 990 N]}\n",
        encoding="utf-8",
    )
    out = tmp_path / "out"
    master, terminal = pty.openpty()
    try:
        process = start(
            "sweep", sweep, "-j", "2", "--no-plot", "-o", out, "--max-steps", "1e9", start_new_session=True,
            stderr=terminal,
        )  # fmt: skip
        os.close(terminal)
        shown = read_terminal(master, process, until=chunks_shown)
        pool = forked_workers(process.pid)
        assert process.poll() is None, shown
        os.killpg(process.pid, signal.SIGINT)
        stdout, _ = process.communicate(timeout=120)
        written = shown + read_terminal(master, process)
    finally:
        os.close(master)
    assert process.returncode == 130, stdout + written
    bars, _, said = written.rpartition("\x1b[?25h\r\n")  # the bar ends: the cursor shown, a new line
    assert BAR.sub("", bars).replace("\r", "") == "", written  # nothing but the bar before the line
    kept = re.fullmatch(
        rf"error: {re.escape(str(sweep))}: interrupted after (\d+) of {runs} runs: "
        rf"{re.escape(str(out / 'mc.partial'))}\.csv and \.parquet keep the finished ones\r\n",
        said,
    )
    assert kept is not None, written  # one line: no worker's traceback or log line
    assert stdout == ""
    with (out / "mc.partial.csv").open(newline="") as table:
        flown = [int(row["run"]) for row in csv.DictReader(table)]
    assert len(flown) == int(kept.group(1))
    assert 0 < len(flown) < runs
    assert flown == sorted(flown)
    chunk = DASK_CHUNK_RUNS
    for first in {run // chunk * chunk for run in flown}:  # whole chunks, as they came back
        assert set(range(first, min(first + chunk, runs))) <= set(flown)
    assert not (out / "mc.csv").exists()
    assert len(pool) == 2
    for _ in range(1200):  # the workers end with the cluster the main process closed
        if all(gone(pid) for pid in pool):
            break
        time.sleep(0.05)
    assert all(gone(pid) for pid in pool)


# --- a Ctrl-C that does not come out as a KeyboardInterrupt of the command ---


def _wrapped(*_args: object, **_kwargs: object) -> None:
    try:
        raise KeyboardInterrupt
    except KeyboardInterrupt as interrupt:  # as Python wraps what __set_name__ raises while a class is made
        raise RuntimeError("Error calling __set_name__ on 'Field' instance 'gusts' in 'Wind'") from interrupt


def _swallowed(*_args: object, **_kwargs: object) -> list[object]:
    from flightsim_cli import interruption

    interruption.record(signal.SIGINT)  # what the handler notes before raising, then a library ignores it
    return []


def _while_parsing(*_args: object, **_kwargs: object) -> None:
    raise KeyboardInterrupt


@pytest.mark.parametrize(
    ("target", "stand_in"),
    [("flightsim_cli.cli.load_all", _wrapped), ("flightsim_cli.cli.load_all", _swallowed),
     ("click.Group.make_context", _while_parsing)],
    ids=["wrapped in a RuntimeError", "swallowed by a library", "while click parses the arguments"],
)  # fmt: skip
def test_a_ctrl_c_however_it_comes_out_is_one_line_and_130(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path, target: str, stand_in: object
) -> None:
    """A Ctrl-C in the first fraction of a second was a traceback, exit 0, or click's 'Aborted!' and 1."""
    monkeypatch.setattr(target, stand_in)
    result = invoke("run", REPO / "scenarios" / "level.yaml", "-o", tmp_path)
    assert result.exit_code == 130, describe(result)
    assert result.stderr == "error: interrupted\n"
    assert list(tmp_path.iterdir()) == []


SWALLOWED = """
import signal
import weakref
from flightsim_cli.interruption import quiet_swallowed_interrupts, record

quiet_swallowed_interrupts()

class Held:
    pass

def raising(error):
    def callback(_reference):
        raise error
    return callback

for error in (KeyboardInterrupt(), ValueError("kept")):  # what Python cannot raise: a weakref's callback
    held = Held()
    reference = weakref.ref(held, raising(error))
    del held

record(signal.SIGTERM)  # once a signal is received: what the interrupt left half made, an object's __del__
held = Held()
reference = weakref.ref(held, raising(AttributeError("'PassBuilder' object has no attribute '_as_parameter_'")))
del held
"""


def test_an_interrupt_python_cannot_raise_passes_unsaid_and_other_errors_are_reported() -> None:
    """A SIGTERM while numba compiled printed "Exception ignored on calling ctypes callback function" and its
    traceback (LLVM calls back into Python); the signal is noted all the same, and the command ends stopped."""
    done = subprocess.run(
        [sys.executable, "-c", SWALLOWED], capture_output=True, text=True, check=False, timeout=120, cwd=REPO
    )
    assert done.returncode == 0, done.stderr
    assert "KeyboardInterrupt" not in done.stderr
    assert "ValueError: kept" in done.stderr  # every other unraisable exception is reported as Python does
    assert "PassBuilder" not in done.stderr  # unless a signal has stopped the command
