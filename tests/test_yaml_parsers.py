"""libyaml's parser and PyYAML's own read every file alike (flightsim_cli.yaml_source): the same data, the same
line of every field, and for a file either refuses the same message, because PyYAML's parser reads it again."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from test_hostile_input import BAD_YAML

from flightsim_cli import yaml_source
from flightsim_cli.yaml_source import Document, InputFileError, load_document

REPO = Path(__file__).resolve().parents[1]
SHIPPED = sorted([*REPO.glob("scenarios/**/*.yaml"), *REPO.glob("validation/**/*.yaml")])

pytestmark = pytest.mark.skipif(not yaml.__with_libyaml__, reason="this PyYAML has no libyaml")


def load_in_python(path: Path, monkeypatch: pytest.MonkeyPatch) -> Document | str:
    """``path`` as PyYAML's pure-Python parser reads it (what a PyYAML without libyaml does), or its error."""
    with monkeypatch.context() as patch:
        patch.setattr(yaml_source, "_BoundedCLoader", None)
        return loaded(path)


def loaded(path: Path) -> Document | str:
    try:
        return load_document(path)
    except InputFileError as error:
        return str(error)


def same(first: Document | str, second: Document | str) -> bool:
    if isinstance(first, str) or isinstance(second, str):
        return first == second
    return (first.data, first.lines, first.errors) == (second.data, second.lines, second.errors)


def test_libyaml_reads_the_valid_files(monkeypatch: pytest.MonkeyPatch) -> None:
    def refuse(_text: str) -> None:
        raise AssertionError("the pure-Python parser was used")

    monkeypatch.setattr(yaml_source, "_BoundedLoader", refuse)
    assert isinstance(load_document(REPO / "scenarios" / "aircraft" / "c172p.yaml"), Document)


@pytest.mark.parametrize("path", SHIPPED, ids=[str(p.relative_to(REPO)) for p in SHIPPED])
def test_every_shipped_file_reads_the_same_with_either_parser(path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    fast = loaded(path)
    assert isinstance(fast, Document)
    assert same(fast, load_in_python(path, monkeypatch))


@pytest.mark.parametrize("text", [row[1] for row in BAD_YAML], ids=[row[0] for row in BAD_YAML])
def test_every_hostile_file_is_refused_alike_with_or_without_libyaml(
    text: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "hostile.yaml"
    path.write_text(text, encoding="utf-8")
    assert same(loaded(path), load_in_python(path, monkeypatch))


@pytest.mark.parametrize(
    "text",
    [
        "a: 1\n\tb: 2\n",  # a tab where indentation is expected
        "a: [1, 2\n",
        "a: 'unclosed\n",
        "a: b: c\n",
        "é: \x85\n",  # NEL, a line break to YAML 1.1
        "# a\u2028 b: 2\na: 1\n",  # LS, a line break to YAML 1.1 only: part of the comment
        'a: "x\u2029  y"\nb: x\x85y\nc: [1,\u2028 2]\nd: |\n  e\u2028f\n',
        "a: &x\u2028y 1\n",  # a message that shows the character
        "x: é\x07\n",  # a control character after a character of two bytes (libyaml counts bytes)
        "%YAML 1.3\n---\na: 1\n",
        "a: &x 1\nb: &x 2\nc: *x\n",
        "? [a, b]\n: 1\n",
        "a: !!binary aGVsbG8=\n",
        "<<: {a: 1}\nb: 2\n",
        "a: 0o17\nb: 0x1F\nc: 1_000\nd: .inf\ne: ~\nf: yes\ng: 2001-12-14t21:59:43.10-05:00\n",
    ],
)
def test_odd_yaml_reads_or_fails_alike(text: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "odd.yaml"
    path.write_text(text, encoding="utf-8")
    assert same(loaded(path), load_in_python(path, monkeypatch))
