"""The command line through click's runner (and one real Ctrl-C): outputs, exit codes and messages."""

from __future__ import annotations

import errno
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from flightsim_cli.mcap_log import read_log, write_log
from flightsim_cli.runner import figure_title
from tests.conftest import MINIMAL_SCENARIO, SCENARIOS, describe, flat_trajectory, foxglove_check, invoke

WriteScenario = Callable[..., Path]


def test_run_writes_log_figure_and_summary(tmp_path: Path) -> None:
    result = invoke("run", SCENARIOS / "climb.yaml", "-o", tmp_path)
    assert result.exit_code == 0, describe(result)
    log, figure = tmp_path / "climb.mcap", tmp_path / "climb.png"
    assert log.is_file()
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    flight = read_log(log)
    assert flight.trajectory.time_s[-1] == pytest.approx(60.0)
    assert [e.kind for e in flight.events] == ["start", "control", "control", "control", "end"]
    final_altitude = flight.trajectory["altitude_m"][-1]
    assert f"final altitude        {final_altitude:.1f} m" in result.stdout
    assert "steps                 6000" in result.stdout
    assert str(log) in result.stdout
    assert sorted(p.name for p in tmp_path.iterdir()) == ["climb.mcap", "climb.png"]  # no temporary files left


def test_every_shipped_scenario_log_passes_foxglove_reader(tmp_path: Path) -> None:
    scenarios = sorted(SCENARIOS.glob("*.yaml"))
    result = invoke("run", *scenarios, "-o", tmp_path, "--no-plot", "-q")
    assert result.exit_code == 0, describe(result)
    for scenario in scenarios:
        log = tmp_path / f"{scenario.stem}.mcap"
        report = foxglove_check(log)
        assert report["stream"]["counts"]["/aircraft/state"] == len(read_log(log).trajectory), scenario


def test_several_scenarios_each_to_its_own_outputs(tmp_path: Path) -> None:
    scenarios = [SCENARIOS / f"{name}.yaml" for name in ("level", "turn", "keyboard")]
    result = invoke("run", *scenarios, "-o", tmp_path, "--summary-json", tmp_path / "summary.json", "-q")
    assert result.exit_code == 0, describe(result)
    assert result.stdout == ""
    runs = json.loads((tmp_path / "summary.json").read_text())["runs"]
    assert [r["scenario"] for r in runs] == ["level", "turn", "keyboard"]
    for run in runs:
        assert (tmp_path / f"{run['scenario']}.mcap").is_file()
        assert (tmp_path / f"{run['scenario']}.png").is_file()
    level, turn, _ = runs
    assert level["final_altitude_m"] == pytest.approx(1000.0, abs=1e-3)  # lift = weight: altitude holds
    assert level["termination"] == "duration"
    assert turn["termination"] == "ground_contact"
    assert turn["ground_contact_time_s"] == pytest.approx(turn["simulated_time_s"])
    assert turn["final_heading_deg"] == 0.0  # no yaw in the paper's model ...
    assert turn["final_track_deg"] > 30.0  # ... but the bank slides it to the right


def test_ground_contact_is_an_event_and_a_summary_line(tmp_path: Path) -> None:
    result = invoke("run", SCENARIOS / "turn.yaml", "-o", tmp_path, "--no-plot")
    assert result.exit_code == 0, describe(result)
    flight = read_log(tmp_path / "turn.mcap")
    contact = [e for e in flight.events if e.kind == "ground_contact"]
    assert len(contact) == 1
    assert contact[0].time_s == pytest.approx(flight.trajectory.time_s[-1])
    assert flight.trajectory["altitude_m"][-1] == pytest.approx(0.0, abs=1e-9)
    assert f"GROUND CONTACT at t = {contact[0].time_s:.2f} s" in result.stdout
    assert not (tmp_path / "turn.png").exists()


def test_same_input_same_bytes(tmp_path: Path) -> None:
    for folder in ("a", "b"):
        result = invoke("run", SCENARIOS / "keyboard.yaml", "-o", tmp_path / folder, "-q")
        assert result.exit_code == 0, describe(result)
    for name in ("keyboard.mcap", "keyboard.png"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes(), name


@pytest.mark.parametrize("fmt", ["svg", "pdf"])
def test_plot_format_option(tmp_path: Path, fmt: str) -> None:
    result = invoke("run", SCENARIOS / "level.yaml", "-o", tmp_path, "--no-log", "--plot-format", fmt, "-q")
    assert result.exit_code == 0, describe(result)
    assert [p.name for p in tmp_path.iterdir()] == [f"level.{fmt}"]


def test_plot_to_a_format_it_cannot_write_names_the_file_once_before_reading_the_log(tmp_path: Path) -> None:
    target = tmp_path / "p.jpg"
    result = invoke("plot", tmp_path / "missing.mcap", "-o", target)  # the suffix is checked first
    assert result.exit_code == 2, describe(result)
    assert result.stderr == f"error: {target}: cannot write a figure as '.jpg'; use one of .png, .svg, .pdf\n"
    assert list(tmp_path.iterdir()) == []


def test_plot_to_a_name_ending_in_a_dot_is_refused_as_compare_plot_is(tmp_path: Path) -> None:
    target = tmp_path / "p."  # a suffix left empty: not a PNG without a suffix
    result = invoke("plot", tmp_path / "missing.mcap", "-o", target)
    assert result.exit_code == 2, describe(result)
    assert result.stderr == f"error: {target}: cannot write a figure as '.'; use one of .png, .svg, .pdf\n"
    assert list(tmp_path.iterdir()) == []


def test_bad_scenario_exit_2_with_file_line_field(write_scenario: WriteScenario, tmp_path: Path) -> None:
    path = write_scenario(MINIMAL_SCENARIO.replace("mass: 1000 kg", "mass: -1 kg"))
    result = invoke("run", path, "-o", tmp_path / "out")
    assert result.exit_code == 2, describe(result)
    assert result.stderr.strip() == f"{path}:5: aircraft.mass: must be greater than 0 kg, got '-1 kg'"
    assert not (tmp_path / "out").exists()


SLOW_TURBULENCE = """\
name: slow
duration: 2 s
model: point-mass
aircraft: c172p
initial: {altitude: 800 ft, speed: 95 kt, heading: 270 deg, thrust: 945 N}
world:
  atmosphere: isa
  wind: {east: 15 kt, turbulence: {severity: light, airspeed: 0.1 m/s}}
"""


@pytest.mark.parametrize(
    "edits",
    [
        {},  # the fuzzer's case: L / V = 3000 s against the 0.02 s step
        {"airspeed: 0.1 m/s": "airspeed: 1e-300 m/s"},
        {"airspeed: 0.1 m/s": "airspeed: 1e300 m/s"},  # L / V far below the step: independent samples
        {"speed: 95 kt": "speed: 0.1 kt", ", airspeed: 0.1 m/s": ""},  # the default airspeed, the initial speed
        {", airspeed: 0.1 m/s": ", scale_u: 1e20 m, scale_v: 1e20 m, scale_w: 1e20 m"},
        {"airspeed: 0.1 m/s": "scale_u: 1e300 m, scale_v: 1e300 m, scale_w: 1e300 m, airspeed: 1e-300 m/s"},
        {", airspeed: 0.1 m/s": ", scale_u: 1e-300 m, scale_v: 1e-300 m, scale_w: 1e-300 m"},
    ],
)
def test_turbulence_flies_at_every_airspeed_and_scale(
    write_scenario: WriteScenario, tmp_path: Path, edits: dict[str, str]
) -> None:
    """Any airspeed and scale length the loader accepts flies (the gusts' covariance once failed below 0.12 m/s)."""
    text = SLOW_TURBULENCE
    for old, new in edits.items():
        assert old in text
        text = text.replace(old, new)
    result = invoke("run", write_scenario(text), "-o", tmp_path / "out", "--no-plot")
    assert result.exit_code == 0, describe(result)
    wind = read_log(tmp_path / "out" / "slow.mcap").trajectory["wind_east_mps"]
    assert np.all(np.isfinite(wind))


@pytest.mark.parametrize("command", ["{at: 1 s, thrust: {to: 1500 N, over: 1e-15 s}}",
    "{at: 1 s, thrust: {to: 1500 N, over: 1e-17 s}}", "{at: 5.1 s, thrust: {to: 1500 N, over: 0.1 s}}"])  # fmt: skip
def test_a_thrust_ramp_flies_to_exactly_its_target(write_scenario: WriteScenario, tmp_path: Path, command: str) -> None:
    """The fuzzer's ramps ended at 1566.13 N, 900 N and 1499.9999999999977 N."""
    text = "duration: 10 s\naircraft: c172p\ninitial: {altitude: 500 ft, speed: 95 kt, thrust: 900 N}\n"
    path = write_scenario(text + f"controls:\n  script:\n    - {command}\n", name="ramp")
    result = invoke("run", path, "-o", tmp_path / "out", "--no-plot")
    assert result.exit_code == 0, describe(result)
    thrust = read_log(tmp_path / "out" / "ramp.mcap").trajectory["thrust_n"]
    assert thrust[0] == 900.0
    assert thrust[-1] == 1500.0


def test_a_command_before_0_s_is_one_line_from_check_and_run(write_scenario: WriteScenario, tmp_path: Path) -> None:
    path = write_scenario(MINIMAL_SCENARIO + "controls:\n  script: [{at: -1 s, thrust: 1000 N}]\n")
    for command in (["check", path], ["run", path, "-o", tmp_path / "out"]):
        result = invoke(*command)
        assert result.exit_code == 2, describe(result)
        assert result.stderr == f"{path}:14: controls.script[0].at: must be at least 0 s, got '-1 s'\n"
    assert not (tmp_path / "out").exists()


def test_one_bad_scenario_stops_the_batch_before_running(write_scenario: WriteScenario, tmp_path: Path) -> None:
    bad = write_scenario("duration: 5\n", name="bad")
    result = invoke("run", SCENARIOS / "level.yaml", bad, "-o", tmp_path / "out")
    assert result.exit_code == 2, describe(result)
    assert f"{bad}:1: aircraft: is required" in result.stderr
    assert not (tmp_path / "out").exists()


def test_missing_file(tmp_path: Path) -> None:
    result = invoke("run", tmp_path / "missing.yaml")
    assert result.exit_code == 2, describe(result)
    assert result.stderr.strip() == f"{tmp_path / 'missing.yaml'}: no such file"


def test_duplicate_names_refused(tmp_path: Path) -> None:
    copy = tmp_path / "copy" / "level.yaml"  # one name, two files (one file given twice is said so: test_hostile_names)
    copy.parent.mkdir()
    shutil.copyfile(SCENARIOS / "level.yaml", copy)
    result = invoke("run", SCENARIOS / "level.yaml", copy, "-o", tmp_path / "out")
    assert result.exit_code == 2, describe(result)
    assert result.stderr == (
        f"error: {copy}: name 'level' is also the name of {SCENARIOS / 'level.yaml'}: "
        "their outputs would overwrite each other (give one a different 'name')\n"
    )
    assert not (tmp_path / "out").exists()


def test_diverging_run_exit_1_keeps_earlier_outputs(write_scenario: WriteScenario, tmp_path: Path) -> None:
    good = write_scenario(MINIMAL_SCENARIO, name="good")
    out = tmp_path / "out"
    assert invoke("run", good, "-o", out, "-q").exit_code == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    diverging = write_scenario(MINIMAL_SCENARIO.replace("speed: 50 m/s", "speed: 50 m/s\n  thrust: 1e300 N"))
    diverging.rename(tmp_path / "minimal.yaml")  # same scenario name "minimal": same output files
    result = invoke("run", tmp_path / "minimal.yaml", "-o", out)
    assert result.exit_code == 1, describe(result)
    assert "the simulation diverged at t = " in result.stderr
    assert "non-finite" in result.stderr
    assert "velocity_north_mps" in result.stderr or "north_m" in result.stderr
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before


def test_a_diverging_run_among_others_is_named_and_the_others_fly(
    write_scenario: WriteScenario, tmp_path: Path
) -> None:
    """The runs after a diverging one were never flown, unsaid, and --summary-json was not written."""
    first = write_scenario(MINIMAL_SCENARIO.replace("name: minimal", "name: first"), name="first")
    diverging = write_scenario(MINIMAL_SCENARIO.replace("speed: 50 m/s", "speed: 50 m/s\n  thrust: 1e300 N"))
    last = write_scenario(MINIMAL_SCENARIO.replace("name: minimal", "name: last"), name="last")
    out, summary = tmp_path / "out", tmp_path / "summary.json"
    result = invoke("run", first, diverging, last, "-o", out, "-q", "--no-plot", "--summary-json", summary)
    assert result.exit_code == 1, describe(result)
    lines = result.stderr.splitlines()
    assert len(lines) == 2, result.stderr
    assert lines[0].startswith(f"error: {diverging}: the simulation diverged at t = ")
    assert lines[0].endswith("; no output written")
    assert lines[1] == "error: 1 of the 3 runs diverged (above); the others flew"
    assert sorted(p.name for p in out.iterdir()) == ["first.mcap", "last.mcap"]
    assert [run["scenario"] for run in json.loads(summary.read_text(encoding="utf-8"))["runs"]] == ["first", "last"]


@pytest.mark.parametrize("command", ["run", "sweep"])
def test_an_output_folder_that_is_a_link_to_nothing_is_refused_before_the_run(tmp_path: Path, command: str) -> None:
    """A dangling link as -o was 'cannot write the sweep's table dangl: File exists', exit 1, after flying."""
    out = tmp_path / "dangl"
    out.symlink_to(tmp_path / "nowhere")
    given = SCENARIOS / ("level.yaml" if command == "run" else "sweeps/climb-dispersion.yaml")
    result = invoke(command, given, "-o", out, "-q")
    assert result.exit_code == 2, describe(result)
    problem = f"a link to nothing ({tmp_path / 'nowhere'}), not a folder"
    said = (
        f"{out / 'level.mcap'}: cannot be written: its folder {out} is {problem}"
        if command == "run"
        else f"{out}: is {problem}"
    )
    assert result.stderr == f"error: {said}\n"
    assert not (tmp_path / "nowhere").exists()


def test_an_output_folder_under_a_file_is_refused_before_the_run(tmp_path: Path) -> None:
    (tmp_path / "a-file").write_text("not a folder")
    out = tmp_path / "a-file" / "out"
    result = invoke("run", SCENARIOS / "level.yaml", "-o", out)
    assert result.exit_code == 2, describe(result)
    assert result.stderr.strip().splitlines() == [
        f"error: {out / 'level.mcap'}: is inside {tmp_path / 'a-file'}, which is not a folder"
    ]
    assert "scenario" not in result.stdout  # refused before flying: no summary


def test_a_summary_or_figure_whose_folder_is_a_file_is_refused_before_any_work(tmp_path: Path) -> None:
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    result = invoke("run", SCENARIOS / "level.yaml", "-o", tmp_path / "out", "-q", "--summary-json", blocker / "s.json")
    assert result.exit_code == 2, describe(result)
    assert result.stderr == f"error: {blocker / 's.json'}: cannot be written: its folder {blocker} is not a folder\n"
    assert not (tmp_path / "out").exists()
    assert invoke("run", SCENARIOS / "level.yaml", "-o", tmp_path / "out", "-q", "--no-plot").exit_code == 0
    result = invoke("plot", tmp_path / "out" / "level.mcap", "-o", blocker / "level.png")
    assert result.exit_code == 2, describe(result)
    assert result.stderr == f"error: {blocker / 'level.png'}: cannot be written: its folder {blocker} is not a folder\n"
    assert blocker.read_text() == "not a folder"


def test_an_output_that_fails_when_written_is_one_line_with_the_systems_reason_exit_1(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from flightsim_cli import summary

    def denied(path: Path, _summaries: object) -> None:
        raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), str(path))

    monkeypatch.setattr(summary, "write_summary_json", denied)
    target = tmp_path / "s.json"
    result = invoke("run", SCENARIOS / "level.yaml", "-o", tmp_path / "o", "-q", "--no-plot", "--summary-json", target)
    assert result.exit_code == 1, describe(result)
    assert result.stderr == f"error: cannot write the summary {target}: Permission denied\n"  # no [Errno 13]


def test_a_file_name_too_long_for_the_system_is_refused_before_any_work(tmp_path: Path) -> None:
    long_name = tmp_path / ("a" * 256 + ".json")
    result = invoke("run", SCENARIOS / "level.yaml", "-o", tmp_path / "out", "--summary-json", long_name)
    assert result.exit_code == 2, describe(result)
    assert result.stderr == f"error: {long_name}: its file name is too long for this system\n"
    assert not (tmp_path / "out").exists()


def test_check_command(write_scenario: WriteScenario) -> None:
    ok = invoke("check", SCENARIOS / "keyboard.yaml")
    assert ok.exit_code == 0, describe(ok)
    assert "keyboard.yaml: ok (keyboard: 40 s at dt 0.01 s, 8 script commands)" in ok.stdout
    bad = invoke("check", write_scenario(MINIMAL_SCENARIO + "controls: {scrpt: []}\n"))
    assert bad.exit_code == 2, describe(bad)
    assert "13: controls.scrpt: unknown field; did you mean 'script'?" in bad.stderr


def test_check_with_model_checks_the_scenario_as_run_with_model_flies_it(write_scenario: WriteScenario) -> None:
    # check had no --model: what run --model X refuses (or flies) could not be checked beforehand
    held = SCENARIOS / "held-climb-turn.yaml"  # model point-mass, turning to a heading at 90 s
    refused = invoke("check", held, "--model", "paper")
    assert refused.exit_code == 2, describe(refused)
    assert refused.stderr == (
        f"{held}:24: controls.script[1].hold.bank.heading: the paper's model cannot hold a heading: it has no yaw "
        "(use --model point-mass)\n"
    )
    paper = write_scenario(held.read_text(encoding="utf-8").replace("model: point-mass", "model: paper"))
    assert invoke("check", paper).exit_code == 2
    flown = invoke("check", paper, "--model", "point-mass")
    assert flown.exit_code == 0, describe(flown)
    assert flown.stdout.startswith(f"{paper}: ok (held-climb-turn: 240 s at dt 0.01 s, 2 script commands)")
    unknown = invoke("check", held, "--model", "six-dof")
    assert unknown.exit_code == 2, describe(unknown)
    assert "'six-dof' is not one of paper, point-mass, jsbsim" in unknown.stderr


def test_schema_validates_the_shipped_scenarios_and_rejects_a_typo() -> None:
    import jsonschema
    import yaml

    result = invoke("schema")
    assert result.exit_code == 0, describe(result)
    schema = json.loads(result.stdout)
    jsonschema.Draft7Validator.check_schema(schema)
    validator = jsonschema.Draft7Validator(schema)
    for path in sorted(SCENARIOS.glob("*.yaml")):
        assert list(validator.iter_errors(yaml.safe_load(path.read_text()))) == [], path
    typo = yaml.safe_load((SCENARIOS / "climb.yaml").read_text()) | {"duratoin": 5}
    assert any("duratoin" in error.message for error in validator.iter_errors(typo))
    climb = yaml.safe_load((SCENARIOS / "climb.yaml").read_text())
    world = next(form for form in schema["properties"]["world"]["anyOf"] if form.get("type") == "object")
    gravity = world["properties"]["gravity"]
    assert {"enum": ["wgs84"]} in gravity["anyOf"]  # offered for completion
    for value, valid in (("wgs84", True), ("32.174 ft/s^2", True), (9.81, True), (True, False), ([9.8], False)):
        scenario = climb | {"world": climb["world"] | {"gravity": value}}
        assert validator.is_valid(scenario) is valid, value


@pytest.mark.parametrize("name", ["level", "turn-point-mass"])
def test_plot_command_redraws_the_runs_figure_from_the_log(tmp_path: Path, name: str) -> None:
    """The same figure, byte for byte: its title too (plot's lacked the aircraft and dt, from the metadata)."""
    assert invoke("run", SCENARIOS / f"{name}.yaml", "-o", tmp_path, "-q").exit_code == 0
    original = (tmp_path / f"{name}.png").read_bytes()
    result = invoke("plot", tmp_path / f"{name}.mcap", "-o", tmp_path / "again.png")
    assert result.exit_code == 0, describe(result)
    assert original[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(original) > 10_000
    assert (tmp_path / "again.png").read_bytes() == original


def test_a_figure_title_leaves_out_what_a_logs_metadata_lacks() -> None:
    """A log of an earlier flightsim has no aircraft in its metadata; one with nothing is named by its file."""
    earlier = {"scenario": "climb", "model": "paper", "integrator": "rk4", "dt_s": "0.01"}
    assert figure_title(earlier, "file") == "climb: paper model, rk4, dt = 0.01 s"
    now = earlier | {"aircraft": "c172p", "model_options": "aerodynamics=fixed"}
    assert figure_title(now, "file") == "climb: c172p, paper model (aerodynamics=fixed), rk4, dt = 0.01 s"
    assert figure_title({}, "file") == "file: ? model"


@pytest.mark.parametrize("dt_s", ["abc", "nan", "-0.01", "0", "1e400", "x" * 1000])
def test_plot_of_a_log_whose_metadata_has_no_valid_dt_is_one_line(tmp_path: Path, dt_s: str) -> None:
    """A log altered by another tool: its dt_s, drawn in the title, was a traceback (float('abc'))."""
    log = tmp_path / "log.mcap"
    write_log(
        log,
        flat_trajectory([0.0, 1.0], altitude_m=[1.0, 2.0]),
        origin_latitude_deg=0.0,
        origin_longitude_deg=0.0,
        origin_altitude_m=0.0,
        metadata={"scenario": "s", "dt_s": dt_s},
    )
    result = invoke("plot", log, "-o", tmp_path / "log.png")
    assert result.exit_code == 2, describe(result)
    shown = repr(dt_s) if len(dt_s) <= 40 else "'xxxxxxxxxxxxxxxxxxxx'...'xxxxxxxxxx'"
    assert result.stderr == (
        f"error: {log}: its flightsim metadata's dt_s is {shown}, not a time step in seconds: the log is damaged\n"
    )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["log.mcap"]


def test_plot_of_a_file_that_is_not_a_log(tmp_path: Path) -> None:
    path = tmp_path / "notes.mcap"
    path.write_text("hello")
    result = invoke("plot", path)
    assert result.exit_code == 2, describe(result)
    assert result.stderr.startswith(f"error: {path}: ")
    assert not path.with_suffix(".png").exists()


def _cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs Linux /proc to see the run has started")
def test_ctrl_c_keeps_a_finished_partial_log_and_the_earlier_good_one(
    write_scenario: WriteScenario, tmp_path: Path
) -> None:
    out = tmp_path / "out"
    short = write_scenario(MINIMAL_SCENARIO.replace("lift_coefficient: 0.4", "lift_coefficient: 0.5"))
    assert invoke("run", short, "-o", out, "-q").exit_code == 0
    good = (out / "minimal.mcap").read_bytes()
    # Level flight (L = W, T = D) for 2500 hours: 900 million steps (the limit raised for it), some minutes of CPU,
    # far more than the test waits for (250 hours, 90 million steps, were once flown to the end first on a loaded
    # machine).
    level = "speed: 50.0169614088 m/s\n  thrust: 980.665 N"
    long_text = MINIMAL_SCENARIO.replace("duration: 10 s", "duration: 2500 h").replace("speed: 50 m/s", level)
    long_text += "outputs: {log_rate: 0.01 Hz}\n"
    long = write_scenario(long_text)
    process = subprocess.Popen(
        [sys.executable, "-m", "flightsim_cli", "run", str(long), "-o", str(out), "--max-steps", "1e9"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    for _ in range(1200):  # up to a minute of polling: wait until imports are done and the loop runs
        if _cpu_seconds(process.pid) >= 3.0:  # well after the flight's start, on a loaded machine too
            break
        time.sleep(0.05)
    process.send_signal(signal.SIGINT)
    stdout, stderr = process.communicate(timeout=60)
    assert process.returncode == 130, stdout + stderr
    assert "Traceback" not in stderr
    assert "interrupted at t = " in stdout
    assert (out / "minimal.mcap").read_bytes() == good
    partial = read_log(out / "minimal.partial.mcap")
    assert partial.events[-1].kind == "interrupted"
    assert 0.0 < partial.trajectory.time_s[-1] < 9_000_000.0
    assert sorted(p.name for p in out.iterdir()) == ["minimal.mcap", "minimal.partial.mcap", "minimal.png"]


@pytest.mark.parametrize(
    ("args", "line"),
    [
        (["check", "{s}/climb.yaml", "{s}", "{s}/level.yaml"], "{s}: is a directory, not a file"),
        (["plot", "{s}"], "error: {s}: is a directory, not a log file"),
        (["export", "{s}", "--to", "csv"], "error: {s}: is a directory, not a log file"),
        (["sweep", "{s}"], "{s}: is a directory, not a file"),
        (["plot", "{s}/baselines/level.mcap", "-o", "{s}"], "error: {s}: is a folder; give a file name"),
        (["calibrate", "c172p", "-o", "{s}"], "error: {s}: is a folder; give a file name"),
        (["regress", "{s}", "--baselines", "{s}/baselines", "-o", "{r}"], "error: {r}/climb.mcap: cannot be written: "
         "its folder {r} is not a folder"),
        (["regress", "{r}", "--baselines", "{s}/baselines"], "error: {r}: is not a folder of scenarios"),
    ],
    ids=["check", "plot", "export", "sweep", "plot-o", "calibrate-o", "regress-o", "regress-dir"],
)  # fmt: skip
def test_a_folder_for_a_file_or_a_file_for_a_folder_is_one_line_not_a_usage_dump(args: list[str], line: str) -> None:
    names = {"s": SCENARIOS, "r": SCENARIOS.parent / "README.md"}
    result = invoke(*(arg.format(**names) for arg in args))
    assert result.exit_code == 2, describe(result)
    assert result.stderr.splitlines() == [line.format(**names)]  # click's "Usage: ..." was four lines


@pytest.mark.parametrize(
    ("args", "line"),
    [
        (["frob"], "error: {p}: No such command 'frob'"),
        (["--frob"], "error: {p}: No such option '--frob'"),
        (["run"], "error: {p} run: Missing argument 'SCENARIOS...'"),
        (["run", "--frob", "x.yaml"], "error: {p} run: No such option '--frob'"),
        (["check", "--max-steps", "1.5", "x.yaml"], "error: {p} check: Invalid value for '--max-steps': '1.5' is "
         "not a whole number: a count of steps, commands, cases, runs or logs"),
        (["run", "x.yaml", "--model"], "error: {p} run: Option '--model' requires an argument"),
        (["--version=x"], "error: {p}: Option '--version' does not take a value"),
    ],
    ids=["command", "group option", "argument", "option", "value", "missing value", "group flag value"],
)  # fmt: skip
def test_a_usage_error_is_one_line_as_every_error(args: list[str], line: str) -> None:
    """click printed four lines (its usage, a hint, a blank line and the error); ``-h`` gives the usage."""
    program = [sys.executable, "-m", "flightsim_cli"]
    result = subprocess.run([*program, *args], capture_output=True, text=True, check=False, timeout=300)
    assert result.returncode == 2
    assert result.stdout == ""
    assert result.stderr == line.format(p="python -m flightsim_cli") + "\n"


def test_flightsim_alone_prints_its_usage_and_commands() -> None:
    """Not an error line: a bare ``flightsim`` shows what it can do (click's help, exit 2)."""
    result = subprocess.run([sys.executable, "-m", "flightsim_cli"], capture_output=True, text=True, check=False)
    assert result.returncode == 2
    output = result.stdout + result.stderr
    assert output.startswith("Usage: python -m flightsim_cli [OPTIONS] COMMAND [ARGS]...")
    assert "  run " in output
    assert "  sweep " in output


EMPTY_PATHS = {
    "run": ["run", "{s}/climb.yaml", "-o", ""],
    "run-summary-json": ["run", "{s}/climb.yaml", "--summary-json", ""],
    "check": ["check", ""],
    "plot": ["plot", ""],
    "plot-o": ["plot", "{s}/baselines/level.mcap", "-o", ""],
    "calibrate-o": ["calibrate", "c172p", "-o", ""],
    "validate": ["validate", ""],
    "validate-report": ["validate", "--report", ""],
    "validate-json": ["validate", "--json", ""],
    "validate-junit": ["validate", "--junit", ""],
    "validate-table": ["validate", "--table", ""],
    "compare": ["compare", "", "{s}/baselines/level.mcap"],
    "compare-json": ["compare", "{s}/baselines/level.mcap", "{s}/baselines/level.mcap", "--json", ""],
    "compare-junit": ["compare", "{s}/baselines/level.mcap", "{s}/baselines/level.mcap", "--junit", ""],
    "compare-plot": ["compare", "{s}/baselines/level.mcap", "{s}/baselines/level.mcap", "--plot", ""],
    "compare-tolerances": ["compare", "{s}/baselines/level.mcap", "{s}/baselines/level.mcap", "--tolerances", ""],
    "regress": ["regress", ""],
    "regress-baselines": ["regress", "{s}", "--baselines", ""],
    "regress-o": ["regress", "{s}", "-o", ""],
    "regress-json": ["regress", "{s}", "--json", ""],
    "export": ["export", "", "--to", "csv"],
    "export-o": ["export", "{s}/baselines/level.mcap", "-o", ""],
    "sweep": ["sweep", ""],
    "sweep-o": ["sweep", "{s}/sweeps/climb-dispersion.yaml", "-o", ""],
}


@pytest.mark.parametrize("args", EMPTY_PATHS.values(), ids=EMPTY_PATHS.keys())
def test_an_empty_path_is_bad_input_not_the_current_folder(
    args: list[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """click made ``Path("")``, which is ``.``: ``run -o ""`` wrote into the current folder, ``plot ""`` crashed."""
    monkeypatch.chdir(tmp_path)
    result = invoke(*(arg.format(s=SCENARIOS) for arg in args))
    assert result.exit_code == 2, describe(result)
    assert result.stderr.splitlines()[-1].endswith(
        ": an empty path names no file or folder (the current folder is '.')"
    ), describe(result)
    assert list(tmp_path.iterdir()) == []


FOLDER_OUTPUTS = {  # an output file written as a folder that does not exist: a file named 'new' was written
    "plot-o": ["plot", "{s}/baselines/level.mcap", "-o", "{t}"],
    "export-o": ["export", "{s}/baselines/level.mcap", "--to", "csv", "-o", "{t}"],
    "compare-json": ["compare", "{s}/baselines/level.mcap", "{s}/baselines/level.mcap", "--json", "{t}"],
    "compare-junit": ["compare", "{s}/baselines/level.mcap", "{s}/baselines/level.mcap", "--junit", "{t}"],
    "compare-plot": ["compare", "{s}/baselines/level.mcap", "{s}/baselines/level.mcap", "--plot", "{t}"],
    "run-summary-json": ["run", "{s}/level.yaml", "--no-log", "--no-plot", "--summary-json", "{t}"],
    "regress-junit": ["regress", "{s}", "--junit", "{t}"],
}


@pytest.mark.parametrize("ending", ["/", "/."])
@pytest.mark.parametrize("args", FOLDER_OUTPUTS.values(), ids=FOLDER_OUTPUTS.keys())
def test_an_output_file_written_as_a_missing_folder_is_bad_input_not_a_file(
    args: list[str], ending: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A Path drops the final '/': ``plot -o new/`` wrote the figure into a file ``new``."""
    monkeypatch.chdir(tmp_path)
    given = f"{tmp_path}/new{ending}"
    result = invoke(*(arg.format(s=SCENARIOS, t=given) for arg in args))
    assert result.exit_code == 2, describe(result)
    expected = f": {given!r} names a folder (it ends in {ending!r}); give a file name"
    assert result.stderr.splitlines()[-1].endswith(expected), describe(result)
    assert list(tmp_path.iterdir()) == []


def test_an_output_file_written_as_an_existing_folder_is_the_output_checks_one_line(tmp_path: Path) -> None:
    result = invoke("plot", SCENARIOS / "baselines" / "level.mcap", "-o", f"{tmp_path}/")
    assert result.exit_code == 2, describe(result)
    assert result.stderr == f"error: {tmp_path}: is a folder; give a file name\n"
    assert list(tmp_path.iterdir()) == []


def test_a_figure_plotted_to_the_standard_output_is_the_figure_alone(tmp_path: Path) -> None:
    """Its "figure: PATH" line went after the PNG, into the same stream."""
    through = tmp_path / "through.png"
    with through.open("wb") as stream:
        command = [sys.executable, "-m", "flightsim_cli", "plot", SCENARIOS / "baselines" / "level.mcap", "-o"]
        plotted = subprocess.run(
            [*command, "/dev/stdout"], stdout=stream, stderr=subprocess.PIPE, text=True, check=False, timeout=300
        )
    assert plotted.returncode == 0, plotted.stderr
    assert plotted.stderr == "figure: /dev/stdout\n"
    assert invoke("plot", SCENARIOS / "baselines" / "level.mcap", "-o", tmp_path / "direct.png").exit_code == 0
    assert through.read_bytes() == (tmp_path / "direct.png").read_bytes()


DASH_PATHS = {  # '-' where a file to read or a folder is wanted: it made a folder or file named '-'
    "run-o": (["run", "{s}/level.yaml", "-o", "-"], "a folder"),
    "sweep-o": (["sweep", "{s}/sweeps/climb-dispersion.yaml", "-o", "-"], "a folder"),
    "validate-report": (["validate", "--report", "-"], "a folder"),
    "check": (["check", "-"], "a file to read"),
    "compare": (["compare", "-", "{s}/baselines/level.mcap"], "a file to read"),
}


@pytest.mark.parametrize(("args", "what"), DASH_PATHS.values(), ids=DASH_PATHS.keys())
def test_a_dash_for_a_folder_or_an_input_is_bad_input(
    args: list[str], what: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    result = invoke(*(arg.format(s=SCENARIOS) for arg in args))
    assert result.exit_code == 2, describe(result)
    assert result.stderr.splitlines()[-1].endswith(
        f": '-' (a standard stream) cannot be {what} here; ./- names a file or folder '-'"
    ), describe(result)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "command",
    [
        ["compare", "{s}/baselines/level.mcap", "{s}/baselines/level.mcap", "--json", "-"],
        ["run", "{s}/level.yaml", "-o", "{o}", "--no-plot", "--summary-json", "-"],
    ],
    ids=["compare", "run without -q"],
)
def test_an_output_on_the_standard_output_is_alone_there(tmp_path: Path, command: list[str]) -> None:
    """``compare A B --json -`` put its table before the JSON: what a command prints then goes to stderr."""
    args = [arg.format(s=SCENARIOS, o=tmp_path) for arg in command]
    result = subprocess.run(
        [sys.executable, "-m", "flightsim_cli", *args], capture_output=True, text=True, check=False, timeout=300
    )
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["format"] >= 1  # the output alone
    assert result.stderr  # the table or summary, on stderr


def test_a_dash_given_for_two_outputs_is_named_the_standard_output() -> None:
    """``--json - --junit -`` was refused as ``/dev/stdout: is given for two outputs``."""
    log = SCENARIOS / "baselines" / "level.mcap"
    result = invoke("compare", log, log, "--json", "-", "--junit", "-")
    assert result.exit_code == 2, describe(result)
    assert result.stderr == (
        "error: the standard output: is given for two outputs: the second would replace the first; give each its own\n"
    )


def test_a_dash_for_an_output_file_is_the_standard_output(tmp_path: Path) -> None:
    """``--summary-json -`` wrote a file named '-' in the current folder."""
    command = ["run", str(SCENARIOS / "level.yaml"), "-o", str(tmp_path), "--no-plot", "-q", "--summary-json", "-"]
    result = subprocess.run(  # the standard output is the process's own: click's runner does not capture it
        [sys.executable, "-m", "flightsim_cli", *command], capture_output=True, text=True, check=False, timeout=300
    )
    assert (result.returncode, result.stderr) == (0, "")
    assert json.loads(result.stdout)["runs"][0]["scenario"] == "level"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["level.mcap"]
