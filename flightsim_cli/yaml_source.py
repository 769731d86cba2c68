"""YAML input files with line numbers, and typed field reading that reports every error it finds.

Scenarios, presets, validation cases and tolerance files are read the same way: :func:`load_document` parses
the YAML (safe loader only, within the limits below: size, aliases, expanded values, depth) and remembers the
line of every field; :class:`Section` reads typed fields from one mapping and
collects problems as ``FILE:LINE: field.path: what is wrong``. The caller raises :class:`InputFileError` when
any were found, so a user sees all of them at once.
"""

from __future__ import annotations

import difflib
import functools
import itertools
import math
import re
import sys
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

import yaml

from flightsim_cli import document_cache
from flightsim_cli.file_names import one_line
from flightsim_cli.limits import INPUT_BASE_VALUES, figures_apart, format_count, significant_figures
from flightsim_cli.quantity_syntax import number_and_unit
from flightsim_cli.units import Kind, UnitError, describe_value, has_unit, parse_degrees, parse_quantity, si_unit

FieldPath = tuple[str | int, ...]
T = TypeVar("T")

# Limits on what a YAML file may expand to, checked while PyYAML composes it (before anything is built), so that a
# file of nested aliases (a "billion laughs": ten lines that expand to 10^9 values) or of thousands of nested
# brackets is refused at once with its line instead of taking minutes, gigabytes or Python's stack.
MAX_ALIASES = 100  # aliases (*name) in one file; SnakeYAML allows 50 for collections by default
MAX_NODES = INPUT_BASE_VALUES  # values (scalars, lists, mappings) after expanding every alias (a scenario: more)
MAX_DEPTH = 50  # lists and mappings inside each other (the shipped files need 6); SnakeYAML's default is 50
MAX_FILE_BYTES = 4_000_000  # 40x the largest shipped file (the 737 preset, 0.1 MB), read by pure-Python PyYAML too


@dataclass(frozen=True)
class ConfigError:
    """One problem in an input file, with its line (1-based) and field path (``controls[2].thrust``)."""

    file: str
    line: int
    field: str
    message: str

    def __str__(self) -> str:
        """``FILE:LINE: FIELD: MESSAGE``; a problem of the whole file (line 0: missing, too large) has no line."""
        where = f"{self.field}: " if self.field else ""
        line = f":{self.line}" if self.line > 0 else ""
        return one_line(f"{self.file}{line}: {where}{self.message}")


class InputFileError(Exception):
    """All the problems found in one input file; ``str()`` is one line per problem."""

    def __init__(self, errors: list[ConfigError]) -> None:
        super().__init__("\n".join(str(error) for error in errors))
        self.errors = errors


def format_path(path: FieldPath) -> str:
    """``("controls", 2, "thrust")`` as ``controls[2].thrust``; a key that is not printable text as its repr.

    A message is one line, so a key with a line break in it (a quoted YAML key can have one) is shown quoted.
    """
    text = ""
    for part in path:
        if isinstance(part, int):
            text += f"[{part}]"
        elif not part.isprintable() or not part:
            text += f"[{part!r}]"
        else:
            text += f".{part}" if text else part
    return text


@dataclass
class Document:
    """A parsed YAML file: its data as plain Python values and the line where each field is written."""

    path: Path
    text: str
    data: Any
    lines: dict[FieldPath, int] = field(default_factory=dict)
    errors: list[ConfigError] = field(default_factory=list)
    names: dict[FieldPath, str] = field(default_factory=dict)  # a field reported by another name (a grid's value)

    @functools.cached_property
    def last_line(self) -> int:
        """The number of the file's last line, as :func:`last_line` counts."""
        return last_line(self.text)

    def mark_line(self, mark: yaml.Mark) -> int:
        """The 1-based line of a PyYAML mark, within the file (an empty value after ``---`` is past its end)."""
        return min(mark.line + 1, self.last_line)

    def line(self, path: FieldPath) -> int:
        """The line of ``path``, or of its nearest enclosing field that has one."""
        while path and path not in self.lines:
            path = path[:-1]
        return self.lines.get(path, 1)

    def error(self, path: FieldPath, message: str, line: int | None = None) -> None:
        """Record a problem at ``path`` (named as :attr:`names` says, else by its path), at its line or ``line``."""
        name = self.names.get(path) or format_path(path)
        self.errors.append(ConfigError(str(self.path), self.line(path) if line is None else line, name, message))

    def raise_if_errors(self) -> None:
        """Raise :class:`InputFileError` if any problem was recorded."""
        if self.errors:
            raise InputFileError(sorted(self.errors, key=lambda e: e.line))

    def root(self, what: str) -> Section:
        """The top-level mapping as a :class:`Section` (an error if the file is not a mapping)."""
        if not isinstance(self.data, dict):
            article = "an" if what[:1] in "aeiou" else "a"  # "an aircraft preset file"
            self.error((), f"{article} {what} file must be a YAML mapping of fields, not {describe_value(self.data)}")
            self.raise_if_errors()
        return Section(self, (), self.data)


def last_line(text: str) -> int:
    """The number of the last line of ``text`` as editors and ``grep -n`` count them (1 for an empty text).

    A line break ends a line: ``---`` is one line long with a line break after it or without.
    """
    return max(1, text.count("\n") + (0 if text.endswith("\n") else 1))


def load_document(path: Path, max_values: float = MAX_NODES, values_option: str = "") -> Document:
    """Read and parse ``path``; an unreadable file or bad YAML raises :class:`InputFileError` with the line.

    ``max_values``: the most values the file may expand to (a scenario's grows with its script's limit,
    ``values_option``, which the message then names).
    """
    try:
        text = _read_text(path)
    except FileNotFoundError:
        raise InputFileError([ConfigError(str(path), 0, "", "no such file")]) from None
    except IsADirectoryError:
        raise InputFileError([ConfigError(str(path), 0, "", "is a directory, not a file")]) from None
    except UnicodeDecodeError as error:  # at the line of the first byte that is not UTF-8
        line = error.object[: error.start].count(b"\n") + 1
        message = f"is not UTF-8 text: byte 0x{error.object[error.start]:02x} ({error.reason})"
        raise InputFileError([ConfigError(str(path), line, "", message)]) from None
    except OSError as error:
        raise InputFileError([ConfigError(str(path), 0, "", f"cannot read: {error.strerror or error}")]) from None
    if text is None:
        message = f"is larger than {MAX_FILE_BYTES // 1_000_000} MB, the most flightsim reads from an input file"
        raise InputFileError([ConfigError(str(path), 0, "", message)])
    return parse_document(path, text, max_values, values_option)


def parse_document(path: Path, text: str, max_values: float = MAX_NODES, values_option: str = "") -> Document:
    """Parse ``text`` as the YAML of a file at ``path`` (read or not); bad YAML raises :class:`InputFileError`.

    A large text parsed before, by any process, is read from :mod:`flightsim_cli.document_cache` instead; only a
    text within :data:`MAX_NODES` values is kept there, so that one read from it is within every limit (a text
    parsed under a raised ``--max-commands`` was read back later without its values counted).
    ``max_values`` and ``values_option`` as :func:`load_document` takes them.
    """
    kept = document_cache.stored(text)
    if kept is not None:
        return Document(path, text, kept[0], kept[1])
    document = Document(path, text, None)
    stand_ins = StandIns.of(text)
    limit = _ValueLimit(max_values, values_option)
    try:
        try:
            values = _compose_into(document, _fast_loader(stand_ins, limit))
        except _LimitExceeded:  # counted by the same composer whichever parser's events it counts
            raise
        except yaml.YAMLError:  # reported as PyYAML's own parser reports it: the same words and lines as ever
            document = Document(path, text, None)
            values = _compose_into(document, _BoundedLoader(stand_ins, limit))
    except _LimitExceeded as error:
        raise InputFileError([ConfigError(str(path), document.mark_line(error.mark), "", error.message)]) from None
    except yaml.MarkedYAMLError as error:
        mark = error.problem_mark or error.context_mark
        line = document.mark_line(mark) if mark is not None else 1
        problem = error.problem or error.context or "invalid YAML"
        if error.context and problem.startswith("but "):  # "expected a single document ..., but found another"
            problem = f"{error.context}, {problem}"
        message = f"invalid YAML: {stand_ins.restore_message(problem)}"
        raise InputFileError([ConfigError(str(path), line, "", message)]) from None
    except yaml.reader.ReaderError as error:  # a control character: YAML allows only printable ones
        line = text.count("\n", 0, error.position) + 1
        character = f"#x{error.character:04x}" if isinstance(error.character, int) else repr(error.character)
        message = f"invalid YAML: the character {character} is not allowed (only printable characters are)"
        raise InputFileError([ConfigError(str(path), line, "", message)]) from None
    except yaml.YAMLError as error:
        first = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
        message = f"invalid YAML: {stand_ins.restore_message(first)}"
        raise InputFileError([ConfigError(str(path), 1, "", message)]) from None
    document.raise_if_errors()
    if values <= MAX_NODES:
        document_cache.store(text, document.data, document.lines)
    return document


def _compose_into(document: Document, loader: _BoundedLoader | _BoundedCLoader) -> int:
    """Compose ``document.text`` with ``loader`` within the limits, and build its data with every field's line.

    Returns the values it expanded to (aliases counted as copies).
    """
    try:
        node = loader.get_single_node()
        document.data = _construct(loader, node, (), document) if node is not None else None
    finally:
        loader.dispose()
    return loader.nodes


def _read_text(path: Path) -> str | None:
    """The UTF-8 text of ``path``, or None if it holds more than :data:`MAX_FILE_BYTES` (read no further)."""
    with path.open("rb") as file:
        data = file.read(MAX_FILE_BYTES + 1)
    return None if len(data) > MAX_FILE_BYTES else data.decode("utf-8")


# YAML 1.1, which PyYAML and libyaml read, takes these for line breaks; YAML 1.2, editors and `grep -n` do not
UNICODE_BREAKS = "\x85\u2028\u2029"  # NEXT LINE, LINE SEPARATOR, PARAGRAPH SEPARATOR


@dataclass(frozen=True)
class StandIns:
    """A text to parse as YAML 1.2 reads it: NEL, LS and PS (:data:`UNICODE_BREAKS`) are not line breaks.

    Read as YAML 1.1 breaks, one in a comment made the rest of its line YAML (``# note``, U+2028, ``b: 2`` gave a
    field ``b``), one in a quoted string put every later line one line further than the file has it, and one
    after a value hid the rest of its line from the value. So each is parsed as a character that is none of
    those (one of the private use areas that the text does not hold), and every string and message built from
    the parse gets the character back: it is part of the comment or of the value it is written in, as in YAML 1.2.
    """

    text: str  # the text to parse: ``original`` with each of UNICODE_BREAKS replaced by its stand-in
    back: dict[int, str]  # a :meth:`str.translate` table: each stand-in's code point to the break it stands for

    @classmethod
    def of(cls, original: str) -> StandIns:
        """``original`` with a stand-in for each break it holds (itself where it holds none, the common case)."""
        written = [break_ for break_ in UNICODE_BREAKS if break_ in original]
        if not written:
            return cls(original, {})
        held = set(original)
        free = (chr(code) for code in itertools.chain(*_STAND_IN_RANGES) if chr(code) not in held)
        back = {ord(stand_in): break_ for break_, stand_in in zip(written, free, strict=False)}
        return cls(original.translate({ord(break_): code for code, break_ in back.items()}), back)

    def restore(self, value: str) -> str:
        """``value`` (a string of the parsed text) with the breaks its stand-ins stand for."""
        return value.translate(self.back) if self.back else value

    def restore_message(self, message: str) -> str:
        """A PyYAML message about the parsed text, with the breaks, also where it shows a character by repr."""
        for code, break_ in self.back.items():
            message = message.replace(repr(chr(code))[1:-1], repr(break_)[1:-1])
        return self.restore(message)


# Where stand-ins are looked for: the private use areas, then the rest of the planes above the first. A text of
# MAX_FILE_BYTES holds at most a million characters of four bytes, fewer than these ranges: three are always free.
_STAND_IN_RANGES = (range(0xE000, 0xF900), range(0xF0000, 0x110000), range(0x10000, 0xF0000))


class _LimitExceeded(yaml.YAMLError):
    """A file beyond :data:`MAX_ALIASES`, :data:`MAX_NODES` or :data:`MAX_DEPTH`, at ``mark``."""

    def __init__(self, mark: yaml.Mark, message: str) -> None:
        super().__init__(message)
        self.mark = mark
        self.message = message


_COLLECTION_STARTS = (yaml.SequenceStartEvent, yaml.MappingStartEvent)


@dataclass(frozen=True)
class _ValueLimit:
    """The most values a file may expand to, and the option that raises it (none: :data:`MAX_NODES`, fixed)."""

    values: float
    option: str = ""

    def message(self) -> str:
        """``the file expands to more than 100000 values (...)``, naming the option where there is one."""
        shown = f"{self.values:.0f}" if not self.option else format_count(self.values)
        raised = f"; the limit grows with {self.option}" if self.option else ""
        return f"the file expands to more than {shown} values (an alias counts as a copy of what it names{raised})"


class _BoundedComposer(yaml.composer.Composer):
    """PyYAML's composer, counting as it composes: aliases, values after expansion, and depth.

    Every alias counts as a copy of the node it names (its size and height were recorded when that node was
    composed), so the count is the size of the data that :func:`_construct` will walk. An alias inside the node
    it names (``&a [*a]``) would make that data infinite: it is refused too. The events come from the parser
    of the loader it is part of (:class:`_BoundedLoader` or :class:`_BoundedCLoader`).
    """

    def __init__(self, stand_ins: StandIns, limit: _ValueLimit) -> None:
        yaml.composer.Composer.__init__(self)
        self.stand_ins = stand_ins  # of the text parsed, for :func:`_scalar` to give back what they stand for
        self.limit = limit
        self.aliases = 0
        self.nodes = 0
        self.depth = 0
        self.heights: list[int] = [0]  # the tallest child so far of each collection being composed
        self.anchored: dict[int, tuple[int, int]] = {}  # id of an anchored node: its (size, height)
        self.reported_keys: set[int] = set()  # ids of the key nodes reported (:func:`_duplicate`, :func:`_key`)

    def compose_node(self, parent: yaml.Node | None, index: Any) -> yaml.Node:
        """Compose one node as PyYAML does, counting it (or, for an alias, what it names) against the limits."""
        event = self.peek_event()
        if isinstance(event, yaml.AliasEvent):
            return self._alias(parent, index, event)
        collection = isinstance(event, _COLLECTION_STARTS)
        self._count(1, 1 if collection else 0, event.start_mark)
        start = self.nodes
        if collection:
            self.depth += 1
            self.heights.append(0)
        node = super().compose_node(parent, index)
        height = 1 + self.heights.pop() if collection else 0
        self.depth -= 1 if collection else 0
        self.heights[-1] = max(self.heights[-1], height)
        if event.anchor is not None:
            self.anchored[id(node)] = (self.nodes - start + 1, height)
        return node

    def _alias(self, parent: yaml.Node | None, index: Any, event: yaml.AliasEvent) -> yaml.Node:
        self.aliases += 1
        if self.aliases > MAX_ALIASES:
            raise _LimitExceeded(event.start_mark, f"more than {MAX_ALIASES} aliases (*name): too many repeats")
        node = super().compose_node(parent, index)  # raises PyYAML's error for an undefined alias
        if id(node) not in self.anchored:
            message = f"the alias *{event.anchor} is inside the node it names (that would repeat it forever)"
            raise _LimitExceeded(event.start_mark, message)
        size, height = self.anchored[id(node)]
        self._count(size, height, event.start_mark)
        self.heights[-1] = max(self.heights[-1], height)
        return node

    def _count(self, size: int, height: int, mark: yaml.Mark) -> None:
        """Add ``size`` values at ``height`` levels below the current depth; raise beyond a limit."""
        self.nodes += size
        if self.nodes > self.limit.values:
            raise _LimitExceeded(mark, self.limit.message())
        if self.depth + height > MAX_DEPTH:
            raise _LimitExceeded(mark, f"lists and mappings nested more than {MAX_DEPTH} deep")


class _BoundedLoader(_BoundedComposer, yaml.SafeLoader):
    """PyYAML's safe loader, all in Python, within the limits: what reports a file that is not valid YAML."""

    def __init__(self, stand_ins: StandIns, limit: _ValueLimit) -> None:
        yaml.SafeLoader.__init__(self, stand_ins.text)
        _BoundedComposer.__init__(self, stand_ins, limit)


try:
    from yaml.cyaml import CParser
except ImportError:  # a PyYAML built without libyaml (yaml.__with_libyaml__ is False): Python parses every file
    _BoundedCLoader = None
else:

    class _BoundedCLoader(_BoundedComposer, CParser, yaml.constructor.SafeConstructor, yaml.resolver.Resolver):
        """The same loader over libyaml's parser (PyYAML's C extension): the c172p preset in 0.04 s, not 0.2 s.

        Only the scanning and parsing into events are libyaml's; composing (with the limits), resolving the
        tags of plain scalars and constructing the values are PyYAML's Python code, as in :class:`_BoundedLoader`.
        """

        def __init__(self, stand_ins: StandIns, limit: _ValueLimit) -> None:
            CParser.__init__(self, stand_ins.text)
            yaml.constructor.SafeConstructor.__init__(self)
            yaml.resolver.Resolver.__init__(self)
            _BoundedComposer.__init__(self, stand_ins, limit)


def _fast_loader(stand_ins: StandIns, limit: _ValueLimit) -> _BoundedLoader | _BoundedCLoader:
    """The loader over libyaml's parser where PyYAML has it, else the pure-Python one.

    A file beyond a limit is refused at once (the composer and its counts are the same); any other error
    libyaml finds :func:`load_document` reads again with :class:`_BoundedLoader`, so that every message keeps
    PyYAML's words and lines.
    """
    return _BoundedLoader(stand_ins, limit) if _BoundedCLoader is None else _BoundedCLoader(stand_ins, limit)


_COLLECTION_TAGS = ("tag:yaml.org,2002:map", "tag:yaml.org,2002:seq")


def _construct(loader: yaml.constructor.SafeConstructor, node: yaml.Node, path: FieldPath, document: Document) -> Any:
    """Plain Python values from a composed node, recording the line of every field and duplicate keys.

    Mappings and lists are built here, not by PyYAML, so a tag on one (``!!python/object/apply:os.system [ls]``)
    would be silently dropped: any but the plain ``!!map`` and ``!!seq`` is reported instead.
    """
    document.lines.setdefault(path, document.mark_line(node.start_mark))
    if isinstance(node, yaml.CollectionNode) and node.tag not in _COLLECTION_TAGS:
        document.error(path, f"invalid YAML: could not determine a constructor for the tag {node.tag!r}")
        return None
    if isinstance(node, yaml.MappingNode):
        _check_merges(loader, node, path, document)
        own = {id(key_node) for key_node, _ in node.value}  # the keys written here, not merged in by <<
        loader.flatten_mapping(node)  # the merged pairs first, so that a key written here overrides them
        mapping: dict[Any, Any] = {}
        written: set[str] = set()
        for key_node, value_node in node.value:
            key = _key(loader, key_node, path, document)
            if key is None:
                continue
            child = (*path, key)
            if id(key_node) in own and key in written:
                _duplicate(loader, document, child, key_node)
                continue
            if id(key_node) in own:
                written.add(key)
            document.lines[child] = document.mark_line(key_node.start_mark)
            mapping[key] = _construct(loader, value_node, child, document)
        return mapping
    if isinstance(node, yaml.SequenceNode):
        return [_construct(loader, item, (*path, i), document) for i, item in enumerate(node.value)]
    return _scalar(loader, node, path, document)


_MERGE_TAG = "tag:yaml.org,2002:merge"
_NULL_TAG = "tag:yaml.org,2002:null"


def _check_merges(
    loader: yaml.constructor.SafeConstructor, node: yaml.MappingNode, path: FieldPath, document: Document
) -> None:
    """Report a second ``<<`` in one mapping, and a key written twice in a mapping that ``<<`` merges.

    PyYAML keeps the last ``<<`` alone and merges a mapping's pairs without building it, so neither would be
    seen: the first merge was dropped, and a duplicate inside ``<<: {at: 1 s, at: 2 s}`` was taken as written.
    """
    merges = [(key_node, value_node) for key_node, value_node in node.value if key_node.tag == _MERGE_TAG]
    for key_node, _ in merges[1:]:
        _duplicate(loader, document, (*path, "<<"), key_node)
    for _, value_node in merges:
        sources = value_node.value if isinstance(value_node, yaml.SequenceNode) else [value_node]
        for source in sources:
            if not isinstance(source, yaml.MappingNode):
                continue  # PyYAML says what is wrong with it
            seen: set[str] = set()
            for key_node, _ in source.value:
                if key_node.tag == _MERGE_TAG:
                    continue  # checked where that mapping is merged into this one
                key = _key(loader, key_node, path, document)
                if key is None:
                    continue
                if key in seen:
                    _duplicate(loader, document, (*path, key), key_node)
                seen.add(key)


def _key(
    loader: yaml.constructor.SafeConstructor, key_node: yaml.Node, path: FieldPath, document: Document
) -> str | None:
    """A mapping's key as text, as fields are named: a string as it is, a null key (``null:``, ``~:``) ``null``.

    Other scalars as the file writes them (``true``, ``yes``, ``0x1F``, ``1.5``): as Python writes their values
    they were named ``True``, ``True``, ``31``, and ``str(None)`` named a null key ``None``. A list or a
    mapping (``? [a, b]``, ``{x: 1}: 2``) names no field: it is reported at its line, once, and None returned
    (it was named as Python writes it, ``['a', 'b']: unknown field``).
    """
    if isinstance(key_node, yaml.CollectionNode):
        if _first_report(loader, key_node):
            what = "a list" if isinstance(key_node, yaml.SequenceNode) else "a mapping"
            document.error(path, f"a key must be a name, got {what}", document.mark_line(key_node.start_mark))
        return None
    key = _scalar(loader, key_node, path, document)
    if key is None and key_node.tag == _NULL_TAG:
        return "null"
    return key if isinstance(key, str) else str(key_node.value)


def _duplicate(
    loader: yaml.constructor.SafeConstructor, document: Document, field: FieldPath, key_node: yaml.Node
) -> None:
    """Report ``field``'s key, written at ``key_node``, as given twice in one mapping: once per key written.

    A mapping written once is built, or merged, wherever an alias names it (``base: &b {...}`` merged by
    ``initial: {<<: *b}``): its duplicate is reported where it is first met, not again at each place it lands.
    """
    if not _first_report(loader, key_node):
        return
    document.lines[field] = document.mark_line(key_node.start_mark)
    document.error(field, "duplicate key (it is already given above)")


def _first_report(loader: yaml.constructor.SafeConstructor, key_node: yaml.Node) -> bool:
    """Whether ``key_node`` is reported for the first time (a mapping an alias names is built at each place)."""
    reported: set[int] = loader.reported_keys  # type: ignore[attr-defined]  # a _BoundedComposer's
    if id(key_node) in reported:
        return False
    reported.add(id(key_node))
    return True


# Plain scalars are built by PyYAML's constructor of their tag, called directly: construct_object's bookkeeping
# (which value each node became, for aliases and recursion) matters for collections only, and took a third of
# the time to build a preset's thrust table.
_PLAIN_SCALAR_TAGS = frozenset(f"tag:yaml.org,2002:{name}" for name in ("str", "int", "float", "bool", "null"))


def _scalar(loader: yaml.constructor.SafeConstructor, node: yaml.Node, path: FieldPath, document: Document) -> Any:
    """The value of a scalar (or of a key), or None after reporting one PyYAML cannot build.

    PyYAML's constructors fail with plain Python errors on some scalars its resolver or a tag let through: a
    date that does not exist (``2001-13-01``), ``!!float abc``, ``!!int ''``, ``!!timestamp ''``, an integer of
    more than the 4300 digits Python converts. A string has the line breaks of YAML 1.1 back (:class:`StandIns`).
    """
    stand_ins: StandIns = loader.stand_ins  # type: ignore[attr-defined]  # a _BoundedComposer's
    try:
        if node.tag in _PLAIN_SCALAR_TAGS and isinstance(node, yaml.ScalarNode):
            value = loader.yaml_constructors[node.tag](loader, node)
        else:
            value = loader.construct_object(node, deep=True)
    except (ValueError, OverflowError, TypeError, AttributeError, IndexError) as error:
        tag = str(node.tag).rsplit(":", 1)[-1]
        written = node.value if isinstance(node.value, str) else ""
        shown = repr(written) if len(written) <= 32 else f"{written[:32]!r}... ({len(written)} characters)"
        message = f"cannot read {shown} as a YAML {tag}: {_construct_problem(error, tag)}"
        document.error(path, stand_ins.restore_message(message))
        return None
    return stand_ins.restore(value) if stand_ins.back and isinstance(value, str) else value


def _construct_problem(error: Exception, tag: str) -> str:
    """What a PyYAML constructor's error says, for a message (its own words where they are meant for people)."""
    if not isinstance(error, ValueError | OverflowError):
        return f"not a valid {tag}"  # an AttributeError or IndexError inside PyYAML says nothing to a user
    reason = str(error).split(";")[0]
    if "Exceeds the limit" in reason:  # Python's guard against quadratic-time conversion of long integers
        return f"more than {sys.get_int_max_str_digits()} digits"
    return reason


def _octal_as_written(document: Document, path: FieldPath, value: Any) -> str | None:
    """How an integer was written, if YAML 1.1 read it as octal (``045`` is 37), from its line; else None."""
    if isinstance(value, bool) or not isinstance(value, int) or value == 0:
        return None
    lines = document.text.split("\n")  # as lines are counted (str.splitlines would split at U+2028 too)
    line = document.line(path)
    if not 0 < line <= len(lines):
        return None
    written = re.search(rf"(?<![\w.])[-+]?0+{format(abs(value), 'o')}(?![\w.:])", lines[line - 1])
    return written.group() if written else None


def unitless_angle_hint(value: Any, unit: str) -> str:
    """For an angle (or a rate of one) written as a bare number: that it is read in radians, and the fix."""
    if "rad" not in unit or isinstance(value, bool) or not isinstance(value, int | float):
        return ""
    return f" (a number without a unit is in {unit}: write the unit, e.g. '{value:g} {unit.replace('rad', 'deg')}')"


def _bound_and_value(bound: float, number: float, value: Any, unit: str) -> tuple[str, str]:
    """A bound and the value that passes it, for a message, each with its unit (``unit``, with its space).

    A number is written with the figures that set it apart from the bound (6 or more: ``must be at most 90
    deg, got 90.0000001 deg``, never ``got 90 deg``). A string is shown as written, and the bound also in the
    string's unit where that is not ``unit``: ``must be at most 1.5708 rad (90 deg), got '91 deg'``.
    """
    if isinstance(value, str):
        written = _in_written_unit(bound, number, value, unit) if bound != 0.0 else ""  # 0 is 0 in any unit
        return f"{bound:g}{unit}{written}", repr(value)
    bound_text, shown = figures_apart(bound, number, significant_figures, least=6)
    return f"{bound_text}{unit}", f"{shown}{unit}"


def _in_written_unit(bound: float, number: float, value: str, unit: str) -> str:
    """`` (90 deg)``: ``bound`` in the unit of ``value`` (a quantity string whose SI value is ``number``), or ''.

    '' where the string's unit is the SI unit (``/rad`` for ``1/rad`` too), it has none, or its number is 0
    (no factor to tell).
    """
    split = number_and_unit(value)
    if split is None or not split[1] or f" {split[1]}" == unit or split[0] == 0.0:
        return ""
    written_number, written = split
    per_unit = number / written_number  # the SI value of one of the written unit
    if not (math.isfinite(per_unit) and per_unit > 0.0) or math.isclose(per_unit, 1.0, rel_tol=1e-12):
        return ""
    return f" ({bound / per_unit:g} {written})"


MISSING: Any = object()  # marks a required field


class Section:
    """Typed reading of one YAML mapping; problems go to the document, reads return a safe placeholder."""

    def __init__(self, document: Document, path: FieldPath, data: dict[str, Any]) -> None:
        self.document = document
        self.path = path
        self.data = data

    def error(self, key: str | int | None, message: str) -> None:
        """Record a problem at this section's field ``key`` (or the section itself)."""
        self.document.error(self.path if key is None else (*self.path, key), message)

    def has(self, key: str) -> bool:
        """Whether ``key`` is given (and not null)."""
        return self.data.get(key) is not None

    def check_keys(self, allowed: Iterable[str]) -> None:
        """Report every key not in ``allowed``, with a "did you mean" suggestion when one is close."""
        allowed = list(allowed)
        for key in self.data:
            if key not in allowed:
                close = difflib.get_close_matches(key, allowed, n=1, cutoff=0.6)
                hint = f"; did you mean '{close[0]}'?" if close else f"; expected one of: {', '.join(allowed)}"
                self.error(key, f"unknown field{hint}")

    def _value(self, key: str, default: Any) -> Any:
        value = self.data.get(key)
        if value is None:
            if default is MISSING:
                self.error(key, "is required" if key not in self.data else "is required (it is empty here)")
            return MISSING
        return value

    def quantity(
        self,
        key: str,
        kind: Kind,
        default: float | None = MISSING,
        *,
        minimum: float | None = None,
        maximum: float | None = None,
        exclusive_minimum: float | None = None,
        unitless_limit: float | None = None,
    ) -> float:
        """A number in the SI unit of ``kind`` (strings with units accepted), checked against the bounds.

        ``unitless_limit`` bounds (either way) an angle written without a unit, whatever its value with one
        (a heading, normalised, has no bound to catch ``heading: 90`` as radians). Returns NaN after reporting
        a problem, so that reading can go on and collect the rest.
        """
        bounds = (minimum, maximum, exclusive_minimum)
        number = self._bounded(key, lambda value: parse_quantity(value, kind), default, si_unit(kind), bounds)
        value = self.data.get(key)
        if unitless_limit is not None and abs(number) > unitless_limit and not has_unit(value):
            self.error(key, self._unitless_problem(key, value, number, unitless_limit, si_unit(kind)))
        return number

    def _unitless_problem(self, key: str, value: Any, number: float, limit: float, unit: str) -> str:
        """Why ``number``, an angle written without a unit, is refused: beyond ``limit`` (``unit``) either way."""
        octal = _octal_as_written(self.document, (*self.path, key), value)
        meant = f"{number:g}" if octal is None else ("-" if number < 0 else "") + octal.lstrip("+-").lstrip("0")
        said = "" if octal is None else f" (YAML reads {octal} as an octal number)"
        shown, bound = figures_apart(abs(number), limit, significant_figures, least=6)
        shown = f"-{shown}" if number < 0 else shown
        return (
            f"a number without a unit is in {unit}, and {shown} {unit}{said} is more than a turn "
            f"({bound} {unit} either way): write the unit, e.g. '{meant} deg'"
        )

    def degrees(
        self, key: str, default: float | None = MISSING, *, minimum: float | None = None, maximum: float | None = None
    ) -> float:
        """An angle in degrees, as a ``_deg`` key says: a number is degrees, a string may carry any angle unit.

        ``latitude_deg: 64.13`` and ``latitude_deg: 64.13 deg`` are both 64.13; ``'1.12 rad'`` is 64.17. Returns
        NaN after reporting a problem.
        """
        return self._bounded(key, parse_degrees, default, "deg", (minimum, maximum, None))

    def _bounded(
        self,
        key: str,
        parse: Callable[[Any], float],
        default: float | None,
        unit: str,
        bounds: tuple[float | None, float | None, float | None],
    ) -> float:
        """The number ``parse`` reads from field ``key``, checked against ``bounds`` (in ``unit``).

        ``bounds`` are the minimum, the maximum and the exclusive minimum, each None where there is none.
        """
        minimum, maximum, exclusive_minimum = bounds
        value = self._value(key, default)
        if value is MISSING:
            return math.nan if default is MISSING or default is None else default
        try:
            number = parse(value)
        except UnitError as error:
            self.error(key, str(error))
            return math.nan
        hint = unitless_angle_hint(value, unit)
        unit = "" if unit == "1" else f" {unit}"  # a dimensionless number is shown bare
        for bound, passed, relation in (
            (exclusive_minimum, lambda bound: not number > bound, "greater than"),
            (minimum, lambda bound: number < bound, "at least"),
            (maximum, lambda bound: number > bound, "at most"),
        ):
            if bound is not None and passed(bound):
                bound_text, shown = _bound_and_value(bound, number, value, unit)
                self.error(key, f"must be {relation} {bound_text}, got {shown}{hint}")
                break
        return number

    def string(self, key: str, default: str | None = MISSING, choices: Iterable[str] | None = None) -> str:
        """A string; with ``choices`` it must be one of them (with a suggestion when it is close)."""
        value = self._value(key, default)
        if value is MISSING:
            return "" if default is MISSING or default is None else default
        if not isinstance(value, str):
            quoted = (
                f" (quote it for a name: '{value}')"
                if isinstance(value, int | float) and not isinstance(value, bool)
                else ""
            )
            self.error(key, f"must be a string, got {describe_value(value)}{quoted}")
            return ""
        if choices is not None:
            options = list(choices)
            if value not in options:
                close = difflib.get_close_matches(value, options, n=1, cutoff=0.6)
                hint = f"; did you mean '{close[0]}'?" if close else ""
                self.error(key, f"must be one of {', '.join(options)}, got {value!r}{hint}")
        return value

    def integer(self, key: str, default: int | None = MISSING, *, minimum: int | None = None) -> int:
        """An integer (a YAML int, not a float or a boolean), at least ``minimum``."""
        value = self._value(key, default)
        if value is MISSING:
            return 0 if default is MISSING or default is None else default
        if isinstance(value, bool) or not isinstance(value, int):
            self.error(key, f"must be an integer, got {describe_value(value)}")
            return 0
        if minimum is not None and value < minimum:
            self.error(key, f"must be at least {minimum}, got {value}")
        return value

    def boolean(self, key: str, default: bool | None = MISSING) -> bool:
        """A YAML boolean (true/false)."""
        value = self._value(key, default)
        if value is MISSING:
            return False if default is MISSING or default is None else default
        if not isinstance(value, bool):
            self.error(key, f"must be true or false, got {describe_value(value)}")
            return False
        return value

    def section(self, key: str, *, required: bool = False) -> Section:
        """The mapping at ``key`` (an empty one if absent and not required)."""
        value = self.data.get(key)
        if value is None:
            if required:
                self.error(key, "is required")
            return Section(self.document, (*self.path, key), {})
        if not isinstance(value, dict):
            self.error(key, f"must be a mapping of fields, got {describe_value(value)}")
            return Section(self.document, (*self.path, key), {})
        return Section(self.document, (*self.path, key), value)

    def items(self, key: str) -> list[tuple[FieldPath, Any]]:
        """The entries of the list at ``key`` with their paths (empty if absent)."""
        value = self.data.get(key)
        if value is None:
            return []
        if not isinstance(value, list):
            self.error(key, f"must be a list, got {describe_value(value)}")
            return []
        return [((*self.path, key, i), item) for i, item in enumerate(value)]

    def child(self, path: FieldPath, value: Any, what: str) -> Section | None:
        """A list entry as a :class:`Section`; reports and returns None if it is not a mapping."""
        if not isinstance(value, dict):
            self.document.error(path, f"each {what} must be a mapping of fields, got {describe_value(value)}")
            return None
        return Section(self.document, path, value)

    def custom(self, key: str, parse: Callable[[Any], T], default: T) -> T:
        """Parse ``key`` with ``parse``; a ``ValueError`` it raises becomes this field's message."""
        value = self.data.get(key)
        if value is None:
            return default
        try:
            return parse(value)
        except ValueError as error:
            self.error(key, str(error))
            return default
