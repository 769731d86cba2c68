"""The package's layout: the validation code installs inside flightsim_cli, and its modules import no circle.

Issue 8, item 11. Imports are read with ``ast`` from every module (an import inside a function counts too),
so a circle hidden behind a lazy import is found as well.
"""

from __future__ import annotations

import ast
import tomllib
from pathlib import Path

import setuptools

import flightsim_cli.validation

REPO = Path(__file__).resolve().parents[1]
VALIDATION = Path(flightsim_cli.validation.__file__).resolve().parent
PACKAGE = "flightsim_cli.validation"


def imported_validation_modules(path: Path) -> set[str]:
    """The ``flightsim_cli.validation.*`` modules that ``path`` imports, anywhere in it."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        names = []
        if isinstance(node, ast.ImportFrom) and node.module:
            names = [node.module, *(f"{node.module}.{alias.name}" for alias in node.names)]
        elif isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        found |= {name for name in names if name.startswith(PACKAGE + ".") and name.count(".") == 2}
    return found


def test_the_validation_modules_import_no_circle() -> None:
    graph = {f"{PACKAGE}.{path.stem}": imported_validation_modules(path) for path in VALIDATION.glob("*.py")}
    graph = {module: {m for m in imports if m in graph and m != module} for module, imports in graph.items()}
    state: dict[str, str] = {}

    def visit(module: str, trail: list[str]) -> None:
        if state.get(module) == "done":
            return
        assert state.get(module) != "open", "import circle: " + " -> ".join([*trail, module])
        state[module] = "open"
        for imported in sorted(graph[module]):
            visit(imported, [*trail, module])
        state[module] = "done"

    for module in sorted(graph):
        visit(module, [])
    assert f"{PACKAGE}.runner" in graph  # the walk saw the package


def test_the_graph_reader_sees_a_lazy_import(tmp_path: Path) -> None:
    module = tmp_path / "m.py"
    module.write_text(
        "def f():\n    from flightsim_cli.validation.cases import Case\n    import flightsim_cli.validation.models\n"
    )
    assert imported_validation_modules(module) == {f"{PACKAGE}.cases", f"{PACKAGE}.models"}


def test_only_flightsim_cli_is_installed_no_top_level_validation_package() -> None:
    # The include list of [tool.setuptools.packages.find]
    project = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))
    include = project["tool"]["setuptools"]["packages"]["find"]["include"]
    packages = setuptools.find_packages(where=str(REPO), include=include)
    assert PACKAGE in packages
    assert all(name == "flightsim_cli" or name.startswith("flightsim_cli.") for name in packages), packages
