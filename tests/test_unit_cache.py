"""pint's factors kept on disk (flightsim_cli.unit_cache): read back bit for bit, without pint, and never trusted
when the file is damaged or cannot be written."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from flightsim_cli import unit_cache, units
from flightsim_cli.quantity_syntax import QuantitySyntaxError, parse_quantity_text
from flightsim_cli.sweep_file import quantity_kind
from flightsim_cli.units import SI_UNITS, UnitError, parse_quantity
from flightsim_cli.yaml_source import load_document

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"

REPO = Path(__file__).resolve().parents[1]
TARGETS = sorted({unit for unit, _, _ in SI_UNITS.values()} | {"degree"})  # every unit flightsim converts to


def _strings(value: object) -> Iterator[str]:
    if isinstance(value, dict):
        for item in value.values():
            yield from _strings(item)
    elif isinstance(value, list):
        for item in value:
            yield from _strings(item)
    elif isinstance(value, str):
        yield value


def shipped_units() -> set[tuple[tuple[str, int], ...]]:
    """The unit expressions of every quantity string in the shipped scenarios, presets, sweeps and cases."""
    found = set()
    for path in [*REPO.glob("scenarios/**/*.yaml"), *REPO.glob("validation/cases/*.yaml")]:
        for text in _strings(load_document(path).data):
            try:
                parsed = parse_quantity_text(text)
            except QuantitySyntaxError:
                continue
            if parsed.has_unit:
                found.add(parsed.units)
    return found


SHIPPED = shipped_units()


def clear_memory() -> None:
    """Forget what this process knows, so that the next conversion reads the cache file (or pint) again."""
    unit_cache.stored_factors.cache_clear()
    units._cached_factor.cache_clear()
    units._known_unit.cache_clear()
    units._parse_string.cache_clear()  # a text read before gives its value without converting its unit again


@pytest.fixture
def cache_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    path = tmp_path / "cache" / "units.json"
    monkeypatch.setattr(unit_cache, "cache_file", lambda: path)
    clear_memory()
    yield path
    clear_memory()  # the other tests convert with this process's real cache again


def pint_factors() -> dict[tuple[tuple[tuple[str, int], ...], str], float]:
    """Every factor pint gives from a shipped unit expression to a unit flightsim converts to."""
    factors = {}
    for found in SHIPPED:
        for target in TARGETS:
            try:
                factors[found, target] = units._pint_factor(found, target)
            except units._WrongDimensionError:
                continue
    return factors


def no_pint() -> None:
    raise AssertionError("pint was asked")


def test_the_shipped_files_have_unit_strings_to_check() -> None:
    assert len(SHIPPED) >= 10
    assert {(("ft", 1),), (("kg",), 1)} & SHIPPED == {(("ft", 1),)}


def test_factors_read_back_from_the_file_are_pints_bit_for_bit_without_pint(
    cache_file: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    expected = pint_factors()
    assert len(expected) >= len(SHIPPED)
    read = {"500 ft": "length", "1 rad": "angle", "2 kt / (1000 ft)": "shear", "95 kt": "speed"}
    by_pint = {text: parse_quantity(text, kind).hex() for text, kind in read.items()}  # type: ignore[arg-type]
    for (found, target), factor in expected.items():  # pint answers, and each answer is written down
        assert units._cached_factor(found, target).hex() == factor.hex()
    assert cache_file.is_file()
    clear_memory()
    monkeypatch.setattr(units, "_registry", no_pint)  # a second process: everything from the file
    for (found, target), factor in expected.items():
        assert units._cached_factor(found, target).hex() == factor.hex()
    assert {text: parse_quantity(text, kind).hex() for text, kind in read.items()} == by_pint  # type: ignore[arg-type]
    assert all(units._known_unit(name) for found, _ in expected for name, _ in found)


def test_a_unit_pint_does_not_know_is_not_kept_and_keeps_pints_words(cache_file: Path) -> None:
    with pytest.raises(UnitError, match=r"'furlongz' is not defined in the unit registry"):
        parse_quantity("3 furlongz", "length")
    assert not cache_file.exists()  # pint is asked again next time: the message quotes its words
    assert parse_quantity("3 ft", "length") == pytest.approx(0.9144, rel=1e-15)
    factor = units._pint_factor((("ft", 1),), "meter")
    assert json.loads(cache_file.read_text(encoding="utf-8")) == [[[["ft", 1]], "meter", factor.hex()]]


def test_a_unit_of_another_kind_is_kept_as_not_converting_and_refused_again_without_pint(
    cache_file: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    with pytest.raises(UnitError, match=r"^'500 m' is not an angle \(expected a unit convertible to rad"):
        parse_quantity("500 m", "angle")
    assert json.loads(cache_file.read_text(encoding="utf-8")) == [[[["m", 1]], "radian", None]]
    clear_memory()
    monkeypatch.setattr(units, "_registry", no_pint)  # a second process: the answer from the file
    with pytest.raises(UnitError, match=r"^'500 m' is not an angle \(expected a unit convertible to rad"):
        parse_quantity("500 m", "angle")
    with pytest.raises(UnitError, match=r"^'2 m' is not an angle"):  # another text of the same unit, the same
        parse_quantity("2 m", "angle")


def test_a_sweep_files_quantity_of_a_later_kind_is_read_without_pint_the_second_time(
    cache_file: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # A sweep file's value has no field to give its kind: each kind is tried in turn (length, speed, mass, force,
    # ...), so a force is refused as three other kinds first, and those answers must be kept as well.
    assert quantity_kind("891.5 N") == "force"
    kept = {unit: factor for _, unit, factor in json.loads(cache_file.read_text(encoding="utf-8"))}
    assert kept == {"meter": None, "meter / second": None, "kilogram": None, "newton": (1.0).hex()}
    clear_memory()
    monkeypatch.setattr(units, "_registry", no_pint)
    assert quantity_kind("900.25 N") == "force"
    assert parse_quantity("900.25 N", "force") == 900.25


@pytest.mark.parametrize(
    "content",
    [
        "not json",
        "{}",
        '[[[["ft", 1]], "meter", 0.5]]',  # a factor not written by float.hex
        '[[[["ft", "1"]], "meter", "0x1.0p-1"]]',  # a power that is not an integer
        '[[[["ft", true]], "meter", "0x1.0p-1"]]',
        '[[["ft"], "meter", "0x1.0p-1"]]',
        '[[[["ft", 1]], 7, "0x1.0p-1"]]',
        '[[[["ft", 1]], "meter"]]',
        '[[[["ft", 1]], "meter", 0]]',  # neither a factor nor null
        '[[[["ft", 1]], "meter", true]]',
        '[[[["ft", 1]], "meter", "0x1.0p+2000"]]',  # beyond a float: every value was refused, not finite
        '[[[["ft", 1]], "meter", "nan"]]',  # no factor pint gives: not finite, not positive
        '[[[["ft", 1]], "meter", "inf"]]',
        '[[[["ft", 1]], "meter", "0x0.0p+0"]]',
        '[[[["ft", 1]], "meter", "-0x1.0p-1"]]',
        "\udcff",
    ],
)
def test_a_damaged_file_is_ignored_and_written_again(cache_file: Path, content: str) -> None:
    cache_file.parent.mkdir()
    cache_file.write_text(content, encoding="utf-8", errors="surrogateescape")
    assert parse_quantity("10 ft", "length") == pytest.approx(3.048, rel=1e-15)
    factor = units._pint_factor((("ft", 1),), "meter")
    assert json.loads(cache_file.read_text(encoding="utf-8")) == [[[["ft", 1]], "meter", factor.hex()]]


def test_a_factor_that_underflows_is_not_kept(cache_file: Path) -> None:
    # pint's factor of m (((m/pc)^4)^4)^4 to metres underflows to 0: kept, it made every later read ignore the file
    assert parse_quantity("1 m (((m/pc)^4)^4)^4", "length") == 0.0
    assert parse_quantity("10 ft", "length") == pytest.approx(3.048, rel=1e-15)
    kept = json.loads(cache_file.read_text(encoding="utf-8"))
    assert [units for units, _, _ in kept] == [[["ft", 1]]]
    clear_memory()
    assert len(unit_cache.stored_factors()) == 1  # the file is read


def test_a_file_larger_than_its_limit_is_ignored(cache_file: Path) -> None:
    cache_file.parent.mkdir()
    entries = [[[[f"unit{i}", 1]], "meter", "0x1.0p-1"] for i in range(unit_cache.MAX_ENTRIES + 1)]
    cache_file.write_text(json.dumps(entries), encoding="utf-8")
    assert unit_cache.stored_factors() == {}


def test_a_folder_that_cannot_be_written_only_asks_pint_every_time(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    blocker = tmp_path / "a file"
    blocker.write_text("", encoding="utf-8")
    monkeypatch.setattr(unit_cache, "cache_file", lambda: blocker / "units.json")
    clear_memory()
    try:
        assert parse_quantity("2 kt / (1000 ft)", "shear") == pytest.approx(2 * 1852 / 3600 / 304.8, rel=1e-15)
        assert list(tmp_path.iterdir()) == [blocker]  # nothing written, not even a temporary file
    finally:
        clear_memory()


def test_the_file_is_named_after_what_its_answers_depend_on(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    unit_cache.cache_file.cache_clear()
    try:
        first = unit_cache.cache_file()
        assert first is not None
        assert first.parent == tmp_path / "flightsim"
        assert first.name.startswith("units-")
        changed = tmp_path / "units.py"
        changed.write_bytes(unit_cache.UNITS_SOURCE.read_bytes() + b"\n# another way to convert\n")
        monkeypatch.setattr(unit_cache, "UNITS_SOURCE", changed)
        unit_cache.cache_file.cache_clear()
        second = unit_cache.cache_file()
        assert second is not None
        assert second.parent == first.parent
        assert second != first
    finally:
        unit_cache.cache_file.cache_clear()


def test_units_are_read_where_the_cache_folder_cannot_be_made(tmp_path: Path) -> None:
    """pint's own cache folder under a file: pint parses its definitions each time, and the units still read."""
    blocker = tmp_path / "a-file"
    blocker.write_text("", encoding="utf-8")
    environment = {**os.environ, "XDG_CACHE_HOME": str(blocker)}
    checked = subprocess.run(
        [sys.executable, "-m", "flightsim_cli", "check", str(SCENARIOS / "level.yaml")],
        env=environment,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert checked.returncode == 0, checked.stderr  # every unit was "not defined in the unit registry"
    assert checked.stderr == ""


def test_a_truncated_pint_cache_is_parsed_again_not_taken_for_a_registry_without_units(tmp_path: Path) -> None:
    """pint writes its cache in place: truncated (a full disk, two processes at once), it stopped every later run.

    Every unit read "'s' is not defined in the unit registry" until someone removed the cache by hand (fuzzing).
    """
    environment = {**os.environ, "XDG_CACHE_HOME": str(tmp_path)}
    command = [sys.executable, "-m", "flightsim_cli", "check", str(SCENARIOS / "level.yaml")]
    first = subprocess.run(command, env=environment, capture_output=True, text=True, timeout=300, check=False)
    assert first.returncode == 0, first.stderr
    pickles = list((tmp_path / "pint").glob("*.pickle"))
    assert pickles
    for pickle in pickles:
        pickle.write_bytes(pickle.read_bytes()[: len(pickle.read_bytes()) // 2])
    for kept in (tmp_path / "flightsim").glob("units-*.json"):  # so that pint is asked again
        kept.unlink()
    again = subprocess.run(command, env=environment, capture_output=True, text=True, timeout=300, check=False)
    assert again.returncode == 0, again.stderr
    assert again.stdout == first.stdout
