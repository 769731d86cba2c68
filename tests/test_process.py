"""flightsim_cli/process.py: a command's process ends with its status, skipping teardown only when alone."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from importlib.metadata import entry_points
from pathlib import Path

import pytest

from flightsim_cli.core.jit import user_cache_home
from flightsim_cli.mcap_log import read_log
from flightsim_cli.process import exit_status

REPO = Path(__file__).resolve().parents[1]


def python(code: str, *args: str) -> subprocess.CompletedProcess[str]:
    """``code`` run by this Python in a fresh process, in the repository (its output captured)."""
    return subprocess.run(
        [sys.executable, "-c", code, *args], capture_output=True, text=True, cwd=REPO, check=False, timeout=300
    )


@pytest.mark.parametrize(("code", "status"), [(None, 0), (0, 0), (2, 2), (130, 130)])
def test_the_exit_status_of_a_number_or_none_is_the_interpreters(code: int | None, status: int) -> None:
    assert exit_status(code) == status


def test_the_exit_status_of_a_message_is_one_and_the_message_is_printed(capsys: pytest.CaptureFixture[str]) -> None:
    assert exit_status("stopped: no fuel") == 1
    assert capsys.readouterr().err == "stopped: no fuel\n"


ENDS = """
import atexit, sys, threading, time
from flightsim_cli.process import alone, end_process


class TornDown:
    def __del__(self):
        print("torn down")


kept = TornDown()  # freed by the interpreter's teardown of this module, which the fast path skips
atexit.register(print, "atexit ran")
if sys.argv[1] == "thread":
    threading.Thread(target=threading.Event().wait, daemon=True).start()
if sys.argv[1] == "child":
    import multiprocessing
    child = multiprocessing.get_context("spawn").Process(target=time.sleep, args=(600,), daemon=True)
    child.start()
sys.stdout.write(f"alone {alone()}, no newline ")
sys.stderr.write("and on stderr")
end_process(3)
"""


def test_a_process_alone_runs_its_atexit_handlers_and_skips_the_teardown() -> None:
    """No thread, no child: the status kept, buffered output out, atexit handlers run, no teardown."""
    ended = python(ENDS, "alone")
    assert (ended.returncode, ended.stdout, ended.stderr) == (3, "alone True, no newline atexit ran\n", "and on stderr")


@pytest.mark.parametrize("other", ["thread", "child"])
def test_a_process_with_a_thread_or_a_child_ends_as_usual(other: str) -> None:
    """The interpreter's own exit, its teardown included (a child is stopped, a thread left), the status kept."""
    ended = python(ENDS, other)
    assert ended.returncode == 3
    assert ended.stdout == "alone False, no newline atexit ran\ntorn down\n"


def test_the_command_keeps_its_exit_status_and_its_output(tmp_path: Path) -> None:
    """``python -m flightsim_cli`` (the program's own entry): bad input is 2 with its line, output is whole."""
    missing = python("from flightsim_cli.cli import command_line; command_line()", "check", str(tmp_path / "x.yaml"))
    assert missing.returncode == 2
    assert missing.stderr == f"{tmp_path / 'x.yaml'}: no such file\n"
    schema = subprocess.run(
        [sys.executable, "-m", "flightsim_cli", "schema"], capture_output=True, text=True, check=False, timeout=300
    )
    assert schema.returncode == 0
    assert json.loads(schema.stdout)["title"]


def test_a_librarys_atexit_clean_up_still_runs(tmp_path: Path) -> None:
    """matplotlib, with no configuration folder it can write, makes a temporary one and removes it at exit."""
    home = tmp_path / "home-is-a-file"
    home.write_text("", encoding="utf-8")
    temporary = tmp_path / "tmp"
    temporary.mkdir()
    environment = {
        **{k: v for k, v in os.environ.items() if k not in ("MPLCONFIGDIR", "XDG_CONFIG_HOME")},
        "HOME": str(home),
        "XDG_CACHE_HOME": str(user_cache_home()),  # numba's cached loops, as in every other test
        "TMPDIR": str(temporary),
    }
    command = [sys.executable, "-m", "flightsim_cli", "run", str(REPO / "scenarios" / "level.yaml")]
    command += ["-o", str(tmp_path / "out"), "-q"]
    ran = subprocess.run(command, env=environment, capture_output=True, text=True, timeout=300, check=False)
    assert ran.returncode == 0, ran.stderr
    assert "Matplotlib created a temporary cache directory" in ran.stderr  # the case this test is about
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["level.mcap", "level.png"]
    assert list(temporary.iterdir()) == []


def closed(descriptor: int, *args: str | Path) -> subprocess.CompletedProcess[str]:
    """``python -m flightsim_cli ARGS`` started with ``descriptor`` closed (as ``>&-`` or ``2>&-`` does)."""
    command = ["sh", "-c", f'exec "$@" {descriptor}>&-', "sh", sys.executable, "-m", "flightsim_cli"]
    return subprocess.run([*command, *map(str, args)], capture_output=True, text=True, check=False, timeout=300)


def test_a_closed_standard_output_is_an_output_that_cannot_be_written() -> None:
    """It was exit 0 with the whole schema lost, without a word."""
    schema = closed(1, "schema")
    assert (schema.returncode, schema.stderr) == (1, "error: cannot write to the standard output: the standard "
                                                     "output is closed\n")  # fmt: skip


def test_a_link_to_a_closed_standard_output_is_not_replaced(tmp_path: Path) -> None:
    """/dev/stdout is a link to /proc/self/fd/1: dangling with it closed, it was replaced by a regular file."""
    link = tmp_path / "stdout"
    link.symlink_to("/proc/self/fd/1")
    out = tmp_path / "out"
    ran = closed(1, "run", REPO / "scenarios" / "level.yaml", "-o", out, "-q", "--no-plot", "--summary-json", link)
    assert ran.returncode == 1, ran.stderr
    assert ran.stderr == f"error: cannot write the summary {link}: the standard output is closed\n"
    assert link.is_symlink()
    assert link.readlink() == Path("/proc/self/fd/1")
    assert sorted(p.name for p in out.iterdir()) == ["level.mcap"]  # the log, complete, in its own file
    assert read_log(out / "level.mcap").trajectory.time_s[-1] == 120.0


def test_a_dash_output_on_a_closed_standard_output_is_named_as_it(tmp_path: Path) -> None:
    """``-o - >&-`` said ``cannot write /dev/stdout: the standard output is closed``."""
    exported = closed(1, "export", REPO / "scenarios" / "baselines" / "level.mcap", "--to", "csv", "-o", "-")
    assert (exported.returncode, exported.stderr) == (1, "error: cannot write to the standard output: it is closed\n")
    ran = closed(1, "run", REPO / "scenarios" / "level.yaml", "-o", tmp_path, "-q", "--no-plot", "--summary-json", "-")
    assert (ran.returncode, ran.stderr) == (1, "error: cannot write the summary to the standard output: it is closed\n")


def test_with_the_standard_error_closed_bad_input_still_exits_2(tmp_path: Path) -> None:
    assert closed(2, "check", tmp_path / "missing.yaml").returncode == 2
    assert closed(2, "check", REPO / "scenarios" / "level.yaml").returncode == 0


BUFFERED = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}  # the output waits for a flush
LAST_WORDS = """
import sys
from flightsim_cli.process import end_process
sys.stdout.write("x" * 100)  # buffered: written by end_process's flush
end_process(int(sys.argv[1]))
"""


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="this platform has no /dev/full")
@pytest.mark.parametrize(("status", "ended"), [(0, 1), (2, 2)])
def test_a_last_output_that_cannot_be_written_is_one_line_and_a_failure(status: int, ended: int) -> None:
    with Path("/dev/full").open("w") as full:
        done = subprocess.run(
            [sys.executable, "-c", LAST_WORDS, str(status)], stdout=full, stderr=subprocess.PIPE, text=True,
            cwd=REPO, check=False, timeout=300, env=BUFFERED,
        )  # fmt: skip
    assert (done.returncode, done.stderr) == (ended, "error: cannot write to the standard output: No space left on "
                                                     "device\n")  # fmt: skip


def test_a_pipe_closed_by_its_reader_ends_the_process_quietly_with_its_status() -> None:
    """As click does (and ``| head`` wants): nothing said, the status kept."""
    reader, writer = os.pipe()
    os.close(reader)  # the reader is gone before anything is written
    try:
        done = subprocess.run(
            [sys.executable, "-c", LAST_WORDS, "0"], stdout=writer, stderr=subprocess.PIPE, text=True,
            cwd=REPO, check=False, timeout=300, env=BUFFERED,
        )  # fmt: skip
    finally:
        os.close(writer)
    assert (done.returncode, done.stderr) == (0, "")


INTERRUPTED_IMPORT = """
import sys

class CtrlC:  # a Ctrl-C that arrives while the program imports click, its first library
    def find_spec(self, name, path=None, target=None):
        if name == "click":
            raise KeyboardInterrupt
        return None

sys.meta_path.insert(0, CtrlC())
from flightsim_cli.process import program
program()
"""


def test_a_ctrl_c_while_the_program_imports_is_one_line_and_130() -> None:
    """A Ctrl-C before a command's own handling is in place was a traceback from the middle of an import."""
    stopped = python(INTERRUPTED_IMPORT, "check", "scenarios/climb.yaml")
    assert stopped.returncode == 130
    assert stopped.stderr == "error: interrupted\n"
    assert stopped.stdout == ""


def test_the_console_script_is_the_program() -> None:
    """The installed ``flightsim`` script runs :func:`program`, the entry that catches it."""
    (script,) = entry_points(group="console_scripts", name="flightsim")
    assert script.value == "flightsim_cli.process:program"


def test_an_output_file_on_a_pipe_its_reader_closed_is_quiet_and_the_command_goes_on(tmp_path: Path) -> None:
    """``flightsim export LOG -o - | head`` was 'error: cannot write /dev/stdout: Broken pipe', exit 1."""
    log = REPO / "scenarios" / "baselines" / "level.mcap"
    reader, writer = os.pipe()
    os.close(reader)
    try:
        done = subprocess.run(
            [sys.executable, "-m", "flightsim_cli", "export", str(log), "-o", "-", "--to", "csv"],
            stdout=writer, stderr=subprocess.PIPE, text=True, cwd=REPO, check=False, timeout=300,
        )  # fmt: skip
        run = subprocess.run(
            [sys.executable, "-m", "flightsim_cli", "run", "scenarios/level.yaml", "-o", str(tmp_path), "--no-plot",
             "--summary-json", "-", "-q"],
            stdout=writer, stderr=subprocess.PIPE, text=True, cwd=REPO, check=False, timeout=300,
        )  # fmt: skip
    finally:
        os.close(writer)
    assert (done.returncode, done.stderr) == (0, "csv: the standard output\n")
    assert (run.returncode, run.stderr) == (0, "")
    assert (tmp_path / "level.mcap").exists()  # the run's other outputs are written
