"""Parsed YAML kept on disk: the same data and lines as a parse, read back without composing; damage ignored."""

from __future__ import annotations

import marshal
import os
import shutil
from collections.abc import Iterator
from pathlib import Path

import pytest
from conftest import REPO, invoke

from flightsim_cli import document_cache, yaml_source
from flightsim_cli.yaml_source import InputFileError, parse_document

# A large document (more than MIN_CHARS): a table of numbers and quantities, nested, with an anchor.
ROWS = "\n".join(f"  - [{i}.5, {-i}e-3, '{i} kt', .nan, -0.0]" for i in range(800))
LARGE = f"name: big\nbase: &b {{x: 1, y: [true, null, ~]}}\ncopy: *b\ntable:\n{ROWS}\n"


@pytest.fixture
def cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    """A user cache folder of the test's own; the folder the documents are kept in."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    document_cache.cache_folder.cache_clear()
    yield tmp_path / "cache" / "flightsim" / "documents"
    document_cache.cache_folder.cache_clear()


def composed_nothing(monkeypatch: pytest.MonkeyPatch) -> None:
    """From now on, composing YAML fails the test: what is parsed must come from the kept file."""

    def refuse(*_args: object) -> None:
        raise AssertionError("composed again")

    monkeypatch.setattr(yaml_source, "_compose_into", refuse)


def test_a_large_document_is_parsed_once_and_read_back_equal(cache: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    assert len(LARGE) >= document_cache.MIN_CHARS
    parsed = parse_document(Path("a.yaml"), LARGE)
    assert len(list(cache.glob("*.marshal"))) == 1
    composed_nothing(monkeypatch)
    kept = parse_document(Path("b.yaml"), LARGE)
    assert kept.path == Path("b.yaml")
    assert repr(kept.data) == repr(parsed.data)  # repr: NaN and -0.0 compare as written
    assert kept.lines == parsed.lines
    assert kept.line(("table", 799, 2)) == 804
    assert kept.errors == []


def test_a_small_document_is_not_kept(cache: Path) -> None:
    parse_document(Path("s.yaml"), "name: small\nvalues: [1, 2, 3]\n")
    assert not cache.exists()


def test_another_text_is_another_document(cache: Path) -> None:
    first = parse_document(Path("a.yaml"), LARGE)
    second = parse_document(Path("a.yaml"), LARGE.replace("name: big", "name: bigger"))
    assert (first.data["name"], second.data["name"]) == ("big", "bigger")
    assert len(list(cache.glob("*.marshal"))) == 2


@pytest.mark.parametrize(
    "damage",
    [b"", b"not marshal at all", b"\xe3\x00\x00", "marshal-list", "marshal-lines", "int-key", "float-path",
     "a-set", "line-zero"],
    ids=["empty", "garbage", "truncated", "not-a-pair", "lines-not-ints", "a key not text (a traceback)",
         "a path of a float", "a set", "line 0"],
)  # fmt: skip
def test_a_damaged_file_is_ignored_and_written_again(cache: Path, damage: bytes | str) -> None:
    expected = parse_document(Path("a.yaml"), LARGE)
    (path,) = cache.glob("*.marshal")
    contents = {
        "marshal-list": marshal.dumps([1, 2]),
        "marshal-lines": marshal.dumps(({}, {("a",): "one"})),
        "int-key": marshal.dumps(({"name": "x", 5: 3}, {})),  # found by fuzzing: check_keys' traceback
        "float-path": marshal.dumps(({"name": "x"}, {(1.5,): 1})),
        "a-set": marshal.dumps(({"name": {1, 2}}, {})),
        "line-zero": marshal.dumps(({"name": "x"}, {("name",): 0})),
    }
    path.write_bytes(contents.get(damage, damage) if isinstance(damage, str) else damage)
    again = parse_document(Path("a.yaml"), LARGE)
    assert repr(again.data) == repr(expected.data)
    assert again.lines == expected.lines
    assert document_cache.stored(LARGE) is not None  # the parse wrote it again


def test_bad_yaml_is_reported_every_time_and_never_kept(cache: Path) -> None:
    bad = LARGE + "name: twice\n"
    for _ in range(2):
        with pytest.raises(InputFileError, match="name"):
            parse_document(Path("bad.yaml"), bad)
    assert not list(cache.glob("*.marshal"))


def test_a_document_marshal_cannot_hold_is_parsed_every_time(cache: Path) -> None:
    dated = LARGE + "when: 2026-12-17\n"
    assert str(parse_document(Path("d.yaml"), dated).data["when"]) == "2026-12-17"
    assert not list(cache.glob("*.marshal"))


def test_a_cache_folder_that_cannot_be_written_is_no_error(cache: Path) -> None:
    cache.parent.mkdir(parents=True)
    cache.write_text("a file where the folder would be", encoding="utf-8")
    assert parse_document(Path("a.yaml"), LARGE).data["name"] == "big"
    assert document_cache.stored(LARGE) is None


def test_only_the_most_recently_written_documents_are_kept(cache: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(document_cache, "MAX_FILES", 3)
    texts = [LARGE.replace("name: big", f"name: big{i}") for i in range(5)]
    for i, text in enumerate(texts):
        parse_document(Path("a.yaml"), text)
        written = document_cache._file_of(text)
        assert written is not None
        os.utime(written, ns=(i * 10**9, i * 10**9))  # distinct times, oldest first, whatever the clock's resolution
    assert len(list(cache.glob("*.marshal"))) == 3
    assert [document_cache.stored(text) is not None for text in texts] == [False, False, True, True, True]


def test_an_error_in_a_kept_preset_is_reported_at_its_line(cache: Path, tmp_path: Path) -> None:
    """A preset read from the kept file names the same file, line and field as when it was parsed."""
    presets = tmp_path / "aircraft"  # a scenario's own presets, found before the shipped ones
    presets.mkdir()
    shipped = (REPO / "scenarios" / "aircraft" / "c172p.yaml").read_text(encoding="utf-8")
    assert len(shipped) >= document_cache.MIN_CHARS
    text = shipped.replace("\nmass:", "\nmass: -1 kg  # was:", 1)
    line = text[: text.index("\nmass: -1 kg")].count("\n") + 2
    (presets / "c172p.yaml").write_text(text, encoding="utf-8")
    shutil.copy(REPO / "scenarios" / "climb.yaml", tmp_path / "climb.yaml")
    messages = [invoke("check", str(tmp_path / "climb.yaml")).output for _ in range(2)]
    assert len(list(cache.glob("*.marshal"))) == 1
    assert messages[0] == messages[1]
    assert f"c172p.yaml:{line}: mass" in messages[0]


@pytest.mark.parametrize("special", ["/dev/zero", "fifo", "folder"])
def test_a_special_file_in_the_cache_is_not_read(cache: Path, special: str) -> None:
    """A link to /dev/zero in its place ate 5 GB in seconds, a FIFO hung the command (fuzzing)."""
    expected = parse_document(Path("a.yaml"), LARGE)
    (path,) = cache.glob("*.marshal")
    path.unlink()
    if special == "fifo":
        os.mkfifo(path)
    elif special == "folder":
        path.mkdir()
    else:
        path.symlink_to(special)
    assert document_cache.stored(LARGE) is None
    again = parse_document(Path("a.yaml"), LARGE)
    assert again.lines == expected.lines


def test_a_document_beyond_the_fixed_value_limit_is_not_kept(cache: Path, tmp_path: Path) -> None:
    """One parsed within a limit raised by --max-commands was read back later, under the default, uncounted."""
    values = yaml_source.MAX_NODES + 1000
    path = tmp_path / "s.yaml"
    path.write_text(f"name: s\nx: [{','.join('0' * values)}]\n", encoding="utf-8")
    assert parse_document(path, path.read_text(encoding="utf-8"), 2 * values).data["x"] == [0] * values
    assert not cache.exists() or list(cache.iterdir()) == []
    with pytest.raises(InputFileError, match=f"expands to more than {yaml_source.MAX_NODES} values"):
        parse_document(path, path.read_text(encoding="utf-8"))
