"""Commands import only what they need (issue 10, item 3): ``flightsim --help``, ``check``, ``schema``, ``export``.

Each command runs in a fresh interpreter through the real ``main``; at exit the wrapper writes the names in
``sys.modules`` to a file, and the test reads them back. Listing the commands (``--help``, and every
command's own ``--help``) imports neither the model nor any library a command needs only when it works;
``check`` and ``schema`` import no plotting, log or JSBSim library; ``export`` no plotting, JSBSim or model
library, and pyarrow only for Parquet. This checks what is imported, not how
long it takes (speed is ``make bench``'s business).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from flightsim_cli.cli import BLAS_THREAD_VARIABLES, main

REPO = Path(__file__).resolve().parents[1]
CLIMB = REPO / "scenarios" / "climb.yaml"
CLIMB_LOG = REPO / "scenarios" / "baselines" / "climb.mcap"

# sys.argv[1] is the file for the names of the imported modules; the rest are flightsim's arguments
WRAPPER = """\
import atexit, sys
from pathlib import Path

out = Path(sys.argv.pop(1))
atexit.register(lambda: out.write_text("\\n".join(sorted(sys.modules)), encoding="utf-8"))
from click.testing import CliRunner

from flightsim_cli.cli import BLAS_THREAD_VARIABLES, main

main(sys.argv[1:], prog_name="flightsim")
"""

WORKING_LIBRARIES = frozenset({"matplotlib", "jsbsim", "mcap", "pymap3d", "PIL", "zstandard", "pyarrow"})  # files
MODEL_LIBRARIES = frozenset({"numpy", "pint", "yaml", "scipy", "numba", "flightsim_cli.core"})  # the model's


def imported_modules(
    tmp_path: Path, *args: str, env: dict[str, str] | None = None
) -> tuple[subprocess.CompletedProcess[str], set[str]]:
    """Run ``flightsim ARGS`` in a fresh interpreter: its result, and every module it had imported at exit.

    ``env``: variables set for it, on top of this process's environment.
    """
    names = tmp_path / "modules.txt"
    done = subprocess.run(
        [sys.executable, "-c", WRAPPER, str(names), *args],
        capture_output=True,
        text=True,
        check=False,
        cwd=tmp_path,
        timeout=120,
        env={**os.environ, **(env or {})},
    )
    return done, set(names.read_text(encoding="utf-8").split())


def packages(modules: set[str], of: frozenset[str]) -> set[str]:
    """The names of ``of`` that ``modules`` holds, themselves or by a submodule."""
    return {name for name in of if any(m == name or m.startswith(f"{name}.") for m in modules)}


def test_the_wrapper_sees_what_a_command_imports(tmp_path: Path) -> None:
    # guards the tests below against an empty list: plot's --help is light, but a real check imports numpy
    done, modules = imported_modules(tmp_path, "check", str(CLIMB))
    assert done.returncode == 0, done.stderr
    assert {"click", "numpy", "flightsim_cli.scenario", "flightsim_cli.core.paper_model"} <= modules


def test_help_imports_neither_the_model_nor_any_working_library(tmp_path: Path) -> None:
    done, modules = imported_modules(tmp_path, "--help")
    assert done.returncode == 0, done.stderr
    assert "Commands:" in done.stdout
    listed = {line.split()[0] for line in done.stdout.split("Commands:")[1].splitlines() if line.strip()}
    assert listed == set(main.list_commands(None))  # type: ignore[arg-type]
    assert {"validate", "compare", "regress", "calibrate", "plot", "export"} <= listed  # their modules were imported
    assert {"flightsim_cli.compare_cli", "flightsim_cli.validation.cli"} <= modules
    assert packages(modules, WORKING_LIBRARIES | MODEL_LIBRARIES) == set()


@pytest.mark.parametrize(
    "command",
    ["run", "check", "schema", "plot", "validate", "compare", "regress", "calibrate", "sweep", "layout", "export"],
)
def test_each_commands_help_imports_neither_the_model_nor_any_working_library(tmp_path: Path, command: str) -> None:
    done, modules = imported_modules(tmp_path, command, "--help")
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith(f"Usage: flightsim {command} ")
    assert packages(modules, WORKING_LIBRARIES | MODEL_LIBRARIES) == set()


def test_version_imports_nothing_heavy(tmp_path: Path) -> None:
    done, modules = imported_modules(tmp_path, "--version")
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("flightsim, version ")
    assert packages(modules, WORKING_LIBRARIES | MODEL_LIBRARIES) == set()


def test_check_imports_no_log_figure_or_jsbsim_library(tmp_path: Path) -> None:
    done, modules = imported_modules(tmp_path, "check", str(CLIMB))
    assert done.returncode == 0, done.stderr
    assert f"{CLIMB}: ok (climb: 60 s at dt 0.01 s" in done.stdout
    assert packages(modules, WORKING_LIBRARIES) == set()
    assert "flightsim_cli.runner" not in modules  # nothing is simulated


def test_a_logged_run_imports_no_figure_jsbsim_or_log_reading_library(tmp_path: Path) -> None:
    # the log is written by Foxglove's SDK: the mcap package's records and readers are for reading logs only
    done, modules = imported_modules(tmp_path, "run", str(CLIMB), "-o", str(tmp_path / "out"), "--no-plot", "-q")
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "out" / "climb.mcap").is_file()
    assert {"foxglove", "flightsim_cli.mcap_log", "numba"} <= modules
    assert packages(modules, frozenset({"matplotlib", "jsbsim", "mcap.records", "mcap.reader"})) == set()


def test_check_of_a_jsbsim_scenario_imports_no_jsbsim(tmp_path: Path) -> None:
    # model: jsbsim is checked (the aircraft JSBSim ships are found on disk) without importing jsbsim
    scenario = REPO / "scenarios" / "jsbsim-climb.yaml"
    done, modules = imported_modules(tmp_path, "check", str(scenario))
    assert done.returncode == 0, done.stderr
    assert f"{scenario}: ok (jsbsim-climb: 60 s" in done.stdout
    assert packages(modules, WORKING_LIBRARIES) == set()


def test_schema_imports_no_log_figure_jsbsim_or_unit_library(tmp_path: Path) -> None:
    done, modules = imported_modules(tmp_path, "schema")
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["type"] == "object"
    assert packages(modules, WORKING_LIBRARIES | {"pint", "yaml"}) == set()


@pytest.mark.parametrize(
    ("export_format", "pyarrow"), [("csv", False), ("kml", False), ("acmi", False), ("parquet", True)]
)
def test_export_imports_no_figure_jsbsim_or_model_library(tmp_path: Path, export_format: str, pyarrow: bool) -> None:
    target = tmp_path / f"climb.{export_format}"
    done, modules = imported_modules(tmp_path, "export", str(CLIMB_LOG), "--to", export_format, "-o", str(target))
    assert done.returncode == 0, done.stderr
    assert target.exists()
    assert {"mcap", "pymap3d", "flightsim_cli.exports"} <= modules
    assert packages(modules, frozenset({"matplotlib", "PIL", "jsbsim", "numba", "scipy", "pint", "yaml"})) == set()
    assert ("pyarrow" in modules) == pyarrow


def test_check_imports_pint_only_for_units_it_has_not_converted_before(tmp_path: Path) -> None:
    # pint's factors are kept in the user's cache folder (flightsim_cli.unit_cache): a second check of the same
    # scenario reads them there, and neither imports pint nor (through pint) dask
    cache = {"XDG_CACHE_HOME": str(tmp_path / "cache")}
    done, modules = imported_modules(tmp_path, "check", str(CLIMB), env=cache)
    assert done.returncode == 0, done.stderr
    assert "pint" in modules
    kept = sorted(path.name[:6] for path in (tmp_path / "cache" / "flightsim").iterdir())
    assert kept == ["docume", "units-"]  # and the c172p preset, parsed (flightsim_cli.document_cache)
    again, modules = imported_modules(tmp_path, "check", str(CLIMB), env=cache)
    assert again.stdout == done.stdout
    assert packages(modules, frozenset({"pint", "dask"})) == set()


@pytest.mark.parametrize(
    ("chosen", "threads"),
    [({}, "1"), ({"OPENBLAS_NUM_THREADS": "4"}, "4"), ({"OMP_NUM_THREADS": "2"}, None)],
    ids=["none chosen", "OpenBLAS's chosen", "OpenMP's chosen"],
)
def test_numpy_starts_no_blas_threads_unless_the_user_chose_a_number(
    chosen: dict[str, str], threads: str | None, monkeypatch: pytest.MonkeyPatch
) -> None:
    for name in BLAS_THREAD_VARIABLES:
        monkeypatch.setenv(name, "")  # so that the test's end restores what was there before
        monkeypatch.delenv(name)
    for name, value in chosen.items():
        monkeypatch.setenv(name, value)
    result = CliRunner().invoke(main, ["schema"])
    assert result.exit_code == 0, result.output
    assert os.environ.get("OPENBLAS_NUM_THREADS") == threads
