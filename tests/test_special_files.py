"""Outputs that are not regular files: written in place or refused, never replaced; write errors exit 1.

The table gives every command's every output a hostile destination: /dev/full (ENOSPC), /dev/null, a FIFO, a
link to a device or a FIFO, a socket, a block device, a folder, a link out of the folder, a dangling link. After
each: the exit code and the one line, the special file still what it was (file type, inode, device number,
link target), no temporary anywhere, nothing else under the test's folder changed. Where a platform lacks
/dev/full, mkfifo, AF_UNIX sockets or mknod, those rows are skipped and say why.
"""

from __future__ import annotations

import contextlib
import errno
import json
import os
import socket
import stat
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

from flightsim_cli import atomic_files, cli_common
from tests.conftest import MINIMAL_SCENARIO, REPO, describe, flat_trajectory, invoke, write_trajectory_log
from tests.hostile import file_type, one_line_error, snapshot, temporaries

ENOSPC = "No space left on device"
REFUSED = "flightsim writes regular files, FIFOs and character devices only"
CASE = REPO / "validation" / "cases" / "c172p-climb.yaml"
CALIBRATE = [
    *("calibrate", "c172p", "--altitude", "3000 ft", "--weight", "2400 lb"),
    *("--speed", "70 kt", "--speed", "80 kt", "--speed", "90 kt"),
    *("--table-altitude", "0 ft", "--table-altitude", "5000 ft", "--table-speed-step", "40 kt"),
]


# --- the hostile destinations ---


def _require(condition: bool, reason: str) -> None:
    if not condition:
        pytest.skip(reason)


def make_special(kind: str, path: Path, outside: Path) -> Path:
    """Make the destination ``kind`` at ``path`` (or return the device itself); returns the path to give."""
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.is_file():  # an earlier output there (a regression's baseline) makes way for the special file
        path.unlink()
    if kind in ("dev-full", "link-full"):
        _require(Path("/dev/full").exists(), "this platform has no /dev/full")
    if kind in ("fifo", "link-fifo"):
        _require(hasattr(os, "mkfifo"), "this platform has no mkfifo")
    devices = {"dev-full": Path("/dev/full"), "dev-null": Path(os.devnull)}
    if kind in devices:
        return devices[kind]
    links = {"link-full": "/dev/full", "link-null": os.devnull, "dangling": outside / "nothing-here"}
    if kind in links:
        path.symlink_to(links[kind])
    elif kind == "link-outside":
        (outside / "precious.txt").write_text("a user's file, outside the outputs\n", encoding="utf-8")
        path.symlink_to(outside / "precious.txt")
    else:
        _make_node(kind, path)
    return path


def _make_node(kind: str, path: Path) -> None:
    """A FIFO (or a link to one), a socket, a block device or a folder at ``path``."""
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "link-fifo":
        os.mkfifo(path.with_name(path.name + ".fifo"))
        path.symlink_to(path.name + ".fifo")
    elif kind == "socket":
        _require(hasattr(socket, "AF_UNIX") and len(str(path)) < 100, "no AF_UNIX sockets, or the path is too long")
        with socket.socket(socket.AF_UNIX) as listener:
            listener.bind(str(path))
    elif kind == "block":
        try:
            os.mknod(path, 0o600 | stat.S_IFBLK, os.makedev(240, 0))  # 240: local use, no driver: ENXIO if opened
        except (AttributeError, OSError) as error:
            pytest.skip(f"cannot make a block device node here: {error}")
    elif kind == "folder":
        path.mkdir()
    else:
        raise AssertionError(kind)


def identity(path: Path) -> tuple[object, ...]:
    """What a special file is: its type, inode and device number, and a link's target (not its contents)."""
    status = path.lstat()
    target = path.readlink() if stat.S_ISLNK(status.st_mode) else None
    return file_type(path), status.st_ino, status.st_rdev, target


@contextlib.contextmanager
def fifo_reader(path: Path) -> Iterator[list[bytes]]:
    """Read whatever is written into the FIFO at ``path`` (looked through a link) in a thread, until EOF."""
    data: list[bytes] = []
    fifo = path.resolve()

    def read() -> None:
        with fifo.open("rb") as stream:
            data.append(stream.read())

    thread = threading.Thread(target=read, daemon=True)
    thread.start()
    try:
        yield data
    finally:
        for _ in range(1200):  # nobody wrote: let the reader's open return, once it is in it (and read nothing)
            try:
                os.close(os.open(fifo, os.O_WRONLY | os.O_NONBLOCK))
                break
            except OSError:  # ENXIO: no reader yet, or it is done
                if not thread.is_alive():
                    break
                time.sleep(0.05)
        thread.join(timeout=60)
        assert not thread.is_alive(), "the FIFO's reader never got to the end"


# --- the commands' inputs ---


@dataclass
class Inputs:
    """The inputs of the commands, made under ``root`` when a row asks for them."""

    root: Path

    def scenario(self) -> Path:
        path = self.root / "in" / "minimal.yaml"
        if not path.exists():
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(MINIMAL_SCENARIO, encoding="utf-8")
        return path

    def log(self) -> Path:
        path = self.root / "in" / "flight.mcap"
        if not path.exists():
            write_trajectory_log(path, flat_trajectory([0.0, 1.0, 2.0], altitude_m=[100.0, 101.0, 102.0]))
        return path

    def suite(self) -> Path:
        """A regression suite of one scenario, ``a``, with its baseline in ``baselines/``."""
        folder = self.root / "suite"
        if not folder.exists():
            folder.mkdir()
            (folder / "a.yaml").write_text(MINIMAL_SCENARIO.replace("name: minimal", "name: a"), encoding="utf-8")
            baselines, out = self.root / "baselines", self.root / "o"
            result = invoke("regress", folder, "--baselines", baselines, "--update", "-o", out)
            assert result.exit_code == 0, describe(result)
        return folder


@dataclass(frozen=True)
class Row:
    """One hostile destination of one output: the command line (``{target}`` is the destination)."""

    id: str
    args: Callable[[Inputs], list[str | Path]]
    target: str  # where the destination is, relative to the test's folder
    kind: str
    code: int
    fragments: tuple[str, ...] = ()
    written: bytes = b""  # how what a FIFO or a link's new file receives starts (code 0)
    marks: tuple[pytest.MarkDecorator, ...] = ()


def run_args(*extra: str) -> Callable[[Inputs], list[str | Path]]:
    return lambda i: ["run", i.scenario(), "-o", i.root / "out", "-q", *extra]


def plot_args(i: Inputs) -> list[str | Path]:
    return ["plot", i.log(), "-o", "{target}"]


def compare_args(option: str) -> Callable[[Inputs], list[str | Path]]:
    return lambda i: ["compare", i.log(), i.log(), option, "{target}"]


def regress_args(*extra: str) -> Callable[[Inputs], list[str | Path]]:
    return lambda i: ["regress", i.suite(), "--baselines", i.root / "baselines", "-o", i.root / "out", *extra]


def validate_args(option: str) -> Callable[[Inputs], list[str | Path]]:
    return lambda _: ["validate", CASE, "-q", option, "{target}"]


SLOW = (pytest.mark.slow,)
REPLACED = ("link-outside", "dangling", "new")  # destinations that are regular files (or none): replaced
REPORT: Callable[[Inputs], list[str | Path]] = lambda i: ["validate", CASE, "-q", "--report", i.root / "report"]  # noqa: E731
SUMMARY = run_args("--no-log", "--no-plot", "--summary-json", "{target}")
SUMMARY_START = b'{\n  "format": 1,\n  "runs"'  # how the summary JSON begins
ROWS = [
    # flightsim run: --summary-json, the log and the figure (in -o, named after the scenario)
    Row("run-summary-dev-full", SUMMARY, "", "dev-full", 1, ("cannot write the summary", ENOSPC, "/dev/full")),
    Row("run-summary-dev-null", SUMMARY, "", "dev-null", 0),
    Row("run-summary-fifo", SUMMARY, "special/summary.json", "fifo", 0, written=SUMMARY_START),
    Row("run-summary-link-fifo", SUMMARY, "special/summary.json", "link-fifo", 0, written=SUMMARY_START),
    Row("run-summary-link-full", SUMMARY, "special/summary.json", "link-full", 1, (ENOSPC, "summary.json")),
    Row("run-summary-socket", SUMMARY, "special/summary.json", "socket", 2, ("is a socket", REFUSED)),
    Row("run-summary-block", SUMMARY, "special/summary.json", "block", 2, ("is a block device", REFUSED)),
    Row("run-summary-link-outside", SUMMARY, "special/summary.json", "link-outside", 0, written=SUMMARY_START),
    Row("run-summary-dangling", SUMMARY, "special/summary.json", "dangling", 0, written=SUMMARY_START),
    Row("run-summary-too-long", SUMMARY, "special/" + "s" * 220 + ".json", "new", 2, ("file name is too long",)),
    Row("run-log-link-full", run_args("--no-plot"), "out/minimal.mcap", "link-full", 1, (ENOSPC, "minimal.mcap")),
    Row("run-log-link-null", run_args("--no-plot"), "out/minimal.mcap", "link-null", 0),
    Row("run-log-fifo", run_args("--no-plot"), "out/minimal.mcap", "fifo", 0, written=b"\x89MCAP"),
    Row("run-log-socket", run_args("--no-plot"), "out/minimal.mcap", "socket", 2, ("is a socket",)),
    Row("run-log-folder", run_args(), "out/minimal.mcap", "folder", 2, ("is a folder",)),
    Row("run-log-link-outside", run_args("--no-plot"), "out/minimal.mcap", "link-outside", 0, written=b"\x89MCAP"),
    Row("run-partial-log-block", run_args(), "out/minimal.partial.mcap", "block", 2, ("is a block device",)),
    Row("run-figure-link-full", run_args("--no-log"), "out/minimal.png", "link-full", 1, (ENOSPC, "minimal.png")),
    Row("run-figure-folder", run_args("--no-log"), "out/minimal.png", "folder", 2, ("is a folder; give a file name",)),
    Row("run-figure-fifo", run_args("--no-log"), "out/minimal.png", "fifo", 0, written=b"\x89PNG"),
    # flightsim plot -o
    Row("plot-dev-full", plot_args, "", "dev-full", 1, ("cannot write the figure", ENOSPC)),
    Row("plot-link-full", plot_args, "special/f.png", "link-full", 1, (ENOSPC, "f.png")),
    Row("plot-fifo-svg", plot_args, "special/f.svg", "fifo", 0, written=b"<?xml"),
    Row("plot-link-fifo-pdf", plot_args, "special/f.pdf", "link-fifo", 0, written=b"%PDF-"),
    Row("plot-block", plot_args, "special/f.png", "block", 2, ("is a block device",)),
    # flightsim compare --json, --junit, --plot
    Row("compare-json-dev-full", compare_args("--json"), "", "dev-full", 1, ("cannot write /dev/full", ENOSPC)),
    Row("compare-json-socket", compare_args("--json"), "special/c.json", "socket", 2, ("is a socket",)),
    Row("compare-junit-fifo", compare_args("--junit"), "special/c.xml", "fifo", 0, written=b"<?xml"),
    Row("compare-junit-link-full", compare_args("--junit"), "special/c.xml", "link-full", 1, (ENOSPC,)),
    Row("compare-plot-link-null", compare_args("--plot"), "special/c.png", "link-null", 2, ("not a regular file",)),
    Row("compare-plot-fifo", compare_args("--plot"), "special/c.png", "fifo", 2, ("second figure beside it",)),
    Row(
        "compare-difference-fifo",
        lambda i: ["compare", i.log(), i.log(), "--plot", i.root / "special" / "c.png"],
        "special/c-difference.png",
        "fifo",
        2,
        ("not a regular file: --plot writes its difference figure here",),
    ),
    # flightsim regress: --json, --junit, the new logs in -o, the baselines
    Row("regress-json-dev-full", regress_args("--json", "{target}"), "", "dev-full", 1, ("cannot write", ENOSPC)),
    Row("regress-junit-fifo", regress_args("--junit", "{target}"), "special/r.xml", "fifo", 0, written=b"<?xml"),
    Row("regress-junit-block", regress_args("--junit", "{target}"), "special/r.xml", "block", 2, ("block device",)),
    Row("regress-log-link-null", regress_args(), "out/a.mcap", "link-null", 2, ("reads each new log back",)),
    Row("regress-log-fifo", regress_args(), "out/a.mcap", "fifo", 2, ("not a regular file",)),
    Row("regress-baseline-fifo", regress_args("--update"), "baselines/a.mcap", "fifo", 2, ("a baseline is read",)),
    # flightsim calibrate -o
    Row("calibrate-dev-full", lambda _: [*CALIBRATE, "-o", "{target}"], "", "dev-full", 1, ("/dev/full", ENOSPC)),
    Row("calibrate-fifo", lambda _: [*CALIBRATE, "-o", "{target}"], "special/p.yaml", "fifo", 0, written=b"#"),
    Row("calibrate-socket", lambda _: [*CALIBRATE, "-o", "{target}"], "special/p.yaml", "socket", 2, ("socket",)),
    # flightsim validate --json, --junit, --table, --report (JSBSim flies the c172p climb: a few seconds each)
    Row("validate-json-dev-full", validate_args("--json"), "", "dev-full", 1, ("/dev/full", ENOSPC), marks=SLOW),
    Row("validate-junit-link-full", validate_args("--junit"), "special/v.xml", "link-full", 1, (ENOSPC,), marks=SLOW),
    Row("validate-table-fifo", validate_args("--table"), "special/v.md", "fifo", 0, written=b"| ", marks=SLOW),
    Row("validate-json-socket", validate_args("--json"), "special/v.json", "socket", 2, ("socket",)),
    Row("validate-table-block", validate_args("--table"), "special/v.md", "block", 2, ("block device",)),
    Row("validate-report-link-full", REPORT, "report/report.md", "link-full", 1, ("report.md", ENOSPC), marks=SLOW),
]


def test_the_table_holds_enough_hostile_destinations() -> None:
    assert len(ROWS) >= 40
    assert {r.kind for r in ROWS} >= {"dev-full", "fifo", "link-fifo", "link-full", "socket", "block", "folder"}


@pytest.mark.parametrize("row", [pytest.param(r, id=r.id, marks=r.marks) for r in ROWS])
def test_a_special_destination_is_written_in_place_or_refused_never_replaced(tmp_path: Path, row: Row) -> None:
    inputs = Inputs(tmp_path)
    args = row.args(inputs)  # inputs first: a regression's baselines are written by a run of its own
    outside = tmp_path / "outside"
    outside.mkdir(exist_ok=True)
    target = make_special(row.kind, tmp_path / row.target, outside) if row.kind != "new" else tmp_path / row.target
    if row.kind == "new":
        target.parent.mkdir(parents=True, exist_ok=True)
    before = identity(target) if row.kind != "new" else None
    device = identity(target.resolve()) if row.kind.startswith(("link-full", "link-null", "dev-")) else None
    excluded = {"out", "report", "o"}
    if row.kind in REPLACED:  # a new file is renamed into the folder: its time changes, its other entries do not
        excluded.add(str(target.parent.relative_to(tmp_path)))
    untouched = {k: v for k, v in snapshot(tmp_path).items() if _kept(k, target, tmp_path, excluded)}
    filled = [str(a).replace("{target}", str(target)).replace("{root}", str(tmp_path)) for a in args]
    with fifo_reader(target) if row.kind in ("fifo", "link-fifo") else contextlib.nullcontext([]) as received:
        result = invoke(*filled)
    if row.code:
        one_line_error(result, row.code, *row.fragments)
    else:
        assert result.exit_code == 0, describe(result)
    _check_destination(row, target, before, device, received)
    assert temporaries(tmp_path) == []
    assert list(Path("/dev").glob(".*.partial")) == []
    after = {k: v for k, v in snapshot(tmp_path).items() if _kept(k, target, tmp_path, excluded)}
    assert after == untouched  # the link's outside target, the inputs, the FIFO's own folder: all as they were


def _kept(key: str, target: Path, root: Path, excluded: set[str]) -> bool:
    """Whether a snapshot entry must be unchanged: not inside an output folder, not the destination itself."""
    path = root / key
    fifo = target.with_name(target.name + ".fifo")
    if Path(key).parts[0] in excluded or key in excluded:
        return False
    return path not in (target, fifo) and not path.is_relative_to(target)


def _check_destination(
    row: Row, target: Path, before: tuple[object, ...] | None, device: tuple[object, ...] | None, received: list[bytes]
) -> None:
    """The destination after the command: replaced only where it was a regular file's link, else as it was."""
    if row.kind in ("link-outside", "dangling") and row.code == 0:
        assert file_type(target) == "file"  # the link was replaced by the new file ...
        assert target.read_bytes().startswith(row.written)
        assert not (target.parent.parent / "outside" / "nothing-here").exists()  # ... and nothing written through it
    elif before is not None:
        assert identity(target) == before, f"{target} was replaced"
    if device is not None:
        assert identity(target.resolve()) == device
    if row.kind in ("fifo", "link-fifo"):
        data = b"".join(received)
        assert data.startswith(row.written) if row.code == 0 else data == b""


# --- the standard streams (a real process: its stdout is a pipe, or a file the shell opened) ---


def _flightsim(*args: str | Path, stdout: int | object = subprocess.PIPE) -> subprocess.CompletedProcess[bytes]:
    command = [sys.executable, "-m", "flightsim_cli", *map(str, args)]
    return subprocess.run(command, stdout=stdout, stderr=subprocess.PIPE, timeout=300, check=False)  # type: ignore[call-overload]


@pytest.mark.skipif(not Path("/dev/stdout").exists(), reason="this platform has no /dev/stdout")
@pytest.mark.parametrize("stream", ["/dev/stdout", "/dev/fd/1", "/proc/self/fd/1"])
def test_the_summary_to_stdout_is_alone_in_the_pipe(tmp_path: Path, stream: str) -> None:
    """The summary is the pipe's only content; the table goes to stderr (it came first, so no JSON reader took it)."""
    _require(Path(stream).exists(), f"this platform has no {stream}")
    scenario = Inputs(tmp_path).scenario()
    before = identity(Path("/dev/stdout"))
    done = _flightsim("run", scenario, "-o", tmp_path / "out", "--no-plot", "--summary-json", stream)
    assert done.returncode == 0, done.stderr
    assert "final altitude" in done.stderr.decode()
    assert json.loads(done.stdout)["runs"][0]["scenario"] == "minimal"
    assert identity(Path("/dev/stdout")) == before
    assert temporaries(tmp_path) == []


@pytest.mark.skipif(not Path("/dev/stdout").exists(), reason="this platform has no /dev/stdout")
def test_stdout_redirected_to_a_file_is_written_in_it_not_replaced(tmp_path: Path) -> None:
    scenario = Inputs(tmp_path).scenario()
    redirected = tmp_path / "redirected.txt"
    with redirected.open("wb") as stdout:
        inode = os.fstat(stdout.fileno()).st_ino
        done = _flightsim("run", scenario, "-o", tmp_path / "out", "--summary-json", "/dev/stdout", stdout=stdout)
    assert done.returncode == 0, done.stderr
    assert redirected.stat().st_ino == inode  # the shell's file is the same file, not a new one renamed over it
    assert "final altitude" in done.stderr.decode()  # the table: on stderr, the file holds the summary alone
    assert json.loads(redirected.read_text(encoding="utf-8"))["runs"][0]["scenario"] == "minimal"
    assert temporaries(tmp_path) == []


@pytest.mark.skipif(not Path("/dev/stderr").exists(), reason="this platform has no /dev/stderr")
def test_a_preset_to_stderr_comes_out_on_stderr() -> None:
    done = _flightsim(*CALIBRATE, "-o", "/dev/stderr")
    assert done.returncode == 0, done.stderr
    assert b"lift_slope:" in done.stderr
    assert b"preset: /dev/stderr" in done.stdout


# --- write errors of the other kinds: EIO in place, EIO at the rename of a regular file ---


def test_eio_while_writing_in_place_is_one_line_exit_1(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def failing(_self: object, _data: object) -> int:
        raise OSError(errno.EIO, os.strerror(errno.EIO))

    monkeypatch.setattr(atomic_files._Sequential, "write", failing)  # the in-place writer's only way out
    result = invoke(*[str(a) for a in SUMMARY(Inputs(tmp_path))[:-1]], os.devnull)
    one_line_error(result, 1, "cannot write the summary", "Input/output error", os.devnull)
    assert identity(Path(os.devnull))[0] == "char"


def test_eio_at_the_rename_keeps_the_earlier_file_and_no_temporary(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    summary = tmp_path / "summary.json"
    summary.write_text("an earlier, good summary\n", encoding="utf-8")

    def failing(_self: Path, _target: Path) -> None:
        raise OSError(errno.EIO, os.strerror(errno.EIO))

    monkeypatch.setattr(Path, "replace", failing)
    result = invoke(*[str(a) for a in SUMMARY(Inputs(tmp_path))[:-1]], summary)
    one_line_error(result, 1, "cannot write the summary", "Input/output error", str(summary))
    assert summary.read_text(encoding="utf-8") == "an earlier, good summary\n"
    assert temporaries(tmp_path) == []


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs Linux's /dev/full")
def test_an_output_that_cannot_be_written_stops_the_runs_keeping_the_summary_of_those_done(tmp_path: Path) -> None:
    """A full disk at the second run's figure stopped the run of three in silence: no summary, nothing on its log."""
    scenarios = []
    for name in "abc":
        path = tmp_path / f"{name}.yaml"
        path.write_text(MINIMAL_SCENARIO.replace("name: minimal", f"name: {name}"), encoding="utf-8")
        scenarios.append(path)
    out = tmp_path / "out"
    out.mkdir()
    (out / "b.png").symlink_to("/dev/full")  # written in place, as a device is: "No space left on device"
    result = invoke("run", *scenarios, "-o", out, "-q", "--summary-json", tmp_path / "s.json")
    assert result.exit_code == 1, describe(result)
    assert result.stderr == (
        f"error: {scenarios[1]}: cannot write {out / 'b.png'}: No space left on device; {out / 'b.mcap'} is this "
        f"run's; {out / 'b.png'} was not written (an earlier file, if any, is kept); 1 later scenario not flown\n"
    )
    assert [run["scenario"] for run in json.loads((tmp_path / "s.json").read_text())["runs"]] == ["a"]
    assert sorted(p.name for p in out.iterdir()) == ["a.mcap", "a.png", "b.mcap", "b.png"]


# --- '-', the standard output: messages name it so, as the user wrote no path ---


def export_args(i: Inputs) -> list[str | Path]:
    return ["export", i.log(), "--to", "csv", "-o", "{target}"]


DASH_OUTPUTS = {  # every output that takes '-', and what its write failure calls it
    "run-summary": (SUMMARY, "the summary "),
    "plot": (plot_args, "the figure "),
    "export": (export_args, ""),
    "compare-json": (compare_args("--json"), ""),
    "compare-junit": (compare_args("--junit"), ""),
    "regress-json": (regress_args("--json", "{target}"), ""),
    "regress-junit": (regress_args("--junit", "{target}"), ""),
    "calibrate": (lambda _: [*CALIBRATE, "-o", "{target}"], "the preset "),
}


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="this platform has no /dev/full")
@pytest.mark.parametrize(("args", "what"), DASH_OUTPUTS.values(), ids=DASH_OUTPUTS.keys())
def test_a_dash_output_that_cannot_be_written_is_the_standard_output(
    tmp_path: Path, args: Callable[[Inputs], list[str | Path]], what: str
) -> None:
    """``-o - > /dev/full`` said ``cannot write /dev/stdout``: a path the user never wrote."""
    command = [str(arg).replace("{target}", "-") for arg in args(Inputs(tmp_path))]
    with Path("/dev/full").open("wb") as full:
        done = _flightsim(*command, stdout=full)
    stderr = done.stderr.decode()
    assert done.returncode == 1, stderr
    assert stderr.splitlines()[-1] == f"error: cannot write {what}to the standard output: {ENOSPC}"
    assert "/dev/stdout" not in stderr
    assert temporaries(tmp_path) == []


# --- a binary output to '-' while the standard output is a terminal: refused before any work ---


def _on_a_terminal(*args: str | Path) -> tuple[int, str, bytes]:
    """``flightsim ARGS`` with its standard output a pseudo-terminal: the exit code, stderr, what the terminal got."""
    import pty  # POSIX only

    master, slave = pty.openpty()
    command = [sys.executable, "-m", "flightsim_cli", *map(str, args)]
    shown, stderr = [], []
    with subprocess.Popen(command, stdout=slave, stderr=subprocess.PIPE) as process:
        os.close(slave)
        reader = threading.Thread(target=lambda: stderr.append(process.stderr.read()))  # type: ignore[union-attr]
        reader.start()
        with contextlib.suppress(OSError):  # EIO once the process, the slave's last holder, has ended
            while chunk := os.read(master, 65536):
                shown.append(chunk)
        os.close(master)
        reader.join()
    return process.returncode, stderr[0].decode(), b"".join(shown)


BINARY_ON_A_TERMINAL = {
    "export-parquet": (lambda i: ["export", i.log(), "--to", "parquet", "-o", "-"], "Parquet"),
    "plot-png": (lambda i: ["plot", i.log(), "-o", "-"], "PNG"),
}


@pytest.mark.skipif(not hasattr(os, "openpty"), reason="this platform has no pseudo-terminals")
@pytest.mark.parametrize(("args", "what"), BINARY_ON_A_TERMINAL.values(), ids=BINARY_ON_A_TERMINAL.keys())
def test_a_binary_output_to_a_terminal_is_refused(
    tmp_path: Path, args: Callable[[Inputs], list[str | Path]], what: str
) -> None:
    """``export LOG --to parquet -o -`` at a shell prompt filled the terminal with Parquet's bytes."""
    code, stderr, shown = _on_a_terminal(*args(Inputs(tmp_path)))
    assert (code, stderr) == (
        2,
        f"error: refusing to write binary {what} to a terminal: redirect the standard output or give -o FILE\n",
    )
    assert shown == b""
    assert sorted(p.name for p in (tmp_path / "in").iterdir()) == ["flight.mcap"]


@pytest.mark.skipif(not hasattr(os, "openpty"), reason="this platform has no pseudo-terminals")
def test_a_text_output_to_a_terminal_is_written_there(tmp_path: Path) -> None:
    log = Inputs(tmp_path).log()
    code, stderr, shown = _on_a_terminal("export", log, "--to", "csv", "-o", "-")
    assert (code, stderr) == (0, "csv: the standard output\n")
    assert invoke("export", log, "-o", tmp_path / "direct.csv").exit_code == 0
    assert shown.replace(b"\r\n", b"\n") == (tmp_path / "direct.csv").read_bytes()  # the terminal ends lines CR LF


@pytest.mark.parametrize(
    ("command", "output", "what"),
    [
        (["export", "--to", "parquet"], "/dev/stdout", "Parquet"),
        (["plot"], "/dev/stdout", "PNG"),
        (["plot"], "link/f.pdf", "PDF"),
    ],
    ids=["export-parquet", "plot-png", "plot-pdf"],
)
def test_every_binary_format_is_refused_on_a_terminal_by_any_name(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, command: list[str], output: str, what: str
) -> None:
    """The one check, as a terminal would answer it: ``/dev/stdout``, or a link to it named ``f.pdf``, too."""
    monkeypatch.setattr(cli_common, "standard_output_is_terminal", lambda: True)
    if output.startswith("link/"):
        (tmp_path / "link").mkdir()
        (tmp_path / output).symlink_to("/dev/stdout")
    name, *options = command
    result = invoke(name, Inputs(tmp_path).log(), *options, "-o", tmp_path / output if "link" in output else output)
    assert result.exit_code == 2, describe(result)
    assert result.stderr == (
        f"error: refusing to write binary {what} to a terminal: redirect the standard output or give -o FILE\n"
    )
