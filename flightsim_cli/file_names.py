r"""What a name that becomes a file name may be: a scenario's ``name``, a validation case's file name.

Outputs are named after the scenario (``-o DIR/NAME.mcap``), so a name is a *plain file name*, the same on
every platform, that cannot reach outside the output folder:

* 1 to :data:`MAX_NAME_BYTES` bytes in UTF-8 (128 ASCII characters). The longest file a name becomes is
  ``NAME.partial.mcap`` (a validation report's ``NAME-point-mass-difference.png``), and while it is written
  its temporary ``.NAME.partial.mcap.HOST-PID-RANDOM.partial`` (:mod:`flightsim_cli.atomic_files`) adds 38 more
  bytes; 128 keeps all of them within the 255 bytes that ext4, APFS and NTFS allow a file name.
* no path separator (``/``, ``\``), not ``.`` or ``..``, and not starting with ``.`` (a hidden file, and the
  start of flightsim's own temporaries) or ``-`` (a file name that commands read as an option);
* no control character (NUL, newline, tab, DEL, the C1 controls), no invisible formatting character
  (zero-width, bidirectional overrides), no line or paragraph separator, no lone surrogate;
* none of the characters Windows reserves in file names, ``< > : " | ? *``, and not a name Windows gives to a
  device (``CON``, ``PRN``, ``AUX``, ``NUL``, ``COM0``-``COM9``, ``LPT0``-``LPT9``, with any suffix, any case):
  a scenario, its baseline log and a report are committed and checked out on every platform;
* no space at the start or the end (easily typed, invisible in a listing);
* not ending in ``.partial`` (any case): an interrupted run of ``NAME`` writes ``NAME.partial.mcap`` (a sweep
  ``NAME.partial.csv``), which would replace the outputs of a run named ``NAME.partial``.

Letters of any script, digits, spaces inside, and ``_ - + = , ; ( ) [ ] { } ' ! @ # $ % & ~`` are all fine:
``a b``, ``c172p-climb_2000lb`` and ``Überflug`` are names. Two names that differ only in case (``Climb``,
``climb``) are one file on macOS and Windows; the loaders refuse such a pair too (:func:`same_file_key`).
"""

from __future__ import annotations

import os
import unicodedata
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from pathlib import Path

MAX_NAME_BYTES = 128  # bytes of UTF-8; see the module's docstring for the room it leaves
PARTIAL_SUFFIX = ".partial"  # an interrupted run's outputs: NAME.partial.mcap, a sweep's NAME.partial.csv
SEPARATORS = "/\\"
WINDOWS_RESERVED = '<>:"|?*'
WINDOWS_DEVICES = frozenset(
    ["CON", "PRN", "AUX", "NUL"]
    + [f"{device}{digit}" for device in ("COM", "LPT") for digit in "0123456789\u00b9\u00b2\u00b3"]
)
_HIDDEN_CATEGORIES = {  # Unicode general categories that a file name must not hold
    "Cc": "the control character",
    "Cf": "the invisible formatting character",
    "Cs": "the lone surrogate",
    "Zl": "the line separator",
    "Zp": "the paragraph separator",
}


def name_problem(name: str) -> str | None:
    r"""What is wrong with ``name`` as a file name (a phrase to follow the name: "must not ..."), or None.

    The phrase shows the characters it objects to escaped (``'\x00'``), so it stays one printable line.
    """
    if not name:
        return "must not be empty"
    if name in (".", ".."):
        return "names a folder ('.' or '..'), not a file"
    for check in (_length_problem, _character_problem, _edge_problem, _device_problem, _partial_problem):
        problem = check(name)
        if problem is not None:
            return problem
    return None


def _length_problem(name: str) -> str | None:
    size = len(name.encode("utf-8", "surrogatepass"))
    if size <= MAX_NAME_BYTES:
        return None
    characters = f"{len(name)} characters" + (f", {size} bytes in UTF-8" if size != len(name) else "")
    return (
        f"is too long ({characters}): a name is at most {MAX_NAME_BYTES} bytes in UTF-8 "
        f"({MAX_NAME_BYTES} ASCII characters), to leave room for its outputs' suffixes"
    )


def _character_problem(name: str) -> str | None:
    for character in name:
        if character in SEPARATORS:
            return f"must not contain {character!r}: a name is a file name, not a path"
        if character in WINDOWS_RESERVED:
            return f"must not contain {character!r} (Windows reserves {' '.join(WINDOWS_RESERVED)} in file names)"
        category = unicodedata.category(character)
        if category in _HIDDEN_CATEGORIES:
            return f"must not contain {_HIDDEN_CATEGORIES[category]} {_escaped(character)}"
    return None


def _edge_problem(name: str) -> str | None:
    if name[0] == ".":
        return "must not start with '.' (a hidden file, and how flightsim's temporary files start)"
    if name[0] == "-":
        return "must not start with '-' (commands would read its file names as options)"
    if name != name.strip():
        return "must not start or end with a space"
    return None


def _device_problem(name: str) -> str | None:
    base = name.split(".", 1)[0].rstrip(" ")
    if base.upper() in WINDOWS_DEVICES:
        return f"is reserved by Windows for a device ({base!r}, with or without a suffix)"
    return None


def _partial_problem(name: str) -> str | None:
    if name.casefold().endswith(PARTIAL_SUFFIX):
        stem = name[: -len(PARTIAL_SUFFIX)]
        return (
            f"must not end in {name[-len(PARTIAL_SUFFIX) :]!r}: an interrupted run of {stem!r} writes its outputs "
            f"as {stem + PARTIAL_SUFFIX!r}, which would replace the outputs of this name"
        )
    return None


def _escaped(character: str) -> str:
    r"""``U+0000 '\x00'``: a character's code point and the character as Python writes it escaped."""
    return f"U+{ord(character):04X} {character!a}"


def same_file_key(name: str) -> str:
    """The key under which two names are the same file on a case-insensitive file system (macOS, Windows)."""
    return unicodedata.normalize("NFC", name).casefold()


def same_file(a: Path, b: Path) -> bool:
    """Whether ``a`` and ``b`` name one file: the same existing file, or the same absolute path."""
    try:
        if a.exists() and b.exists():
            return a.samefile(b)
    except OSError:
        pass
    return same_file_key(str(a.absolute())) == same_file_key(str(b.absolute()))


def utf8_text(text: str) -> str:
    r"""``text`` as UTF-8 can hold it: a byte of a file name that is not UTF-8 written as ``\xff``.

    Python reads such a byte of a name as a lone surrogate (``surrogateescape``), which no UTF-8 file can hold:
    an MCAP string, an XML report. Other text is returned as it is.
    """
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        try:
            raw = text.encode("utf-8", "surrogateescape")
        except UnicodeEncodeError:  # a surrogate that came from no byte: written as Python's escape of it
            return text.encode("utf-8", "backslashreplace").decode("utf-8")
        return raw.decode("utf-8", "backslashreplace")
    return text


def path_problem(text: str) -> str | None:
    r"""What is wrong with ``text`` as a path written in a file (a phrase to follow it), or None.

    A NUL (``"\x00"`` in a double-quoted YAML string): no path can hold one, and opening it was a traceback.
    """
    return "holds a NUL character ('\\x00'), which no path can" if "\0" in text else None


def folder_ending(text: str) -> str:
    """How a path as written names a folder by its form: its ending ``/`` (``out/``) or ``/.`` (``out/.``), else ''.

    A Path drops that ending: ``Path('out/')`` is ``out``, and a file ``out`` would be written.
    """
    for separator in (s for s in (os.sep, os.altsep) if s):
        for ending in (separator, separator + "."):
            if text.endswith(ending):
                return ending
    return ""


def one_line(text: str) -> str:
    r"""``text`` with every character that is not printable (a newline, a tab, a control) escaped as Python writes it.

    ``a\nb.yaml`` stays ``a\nb.yaml`` on one line: a message that names a path keeps to one line, whatever it holds.
    """
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def shown_name(name: str, limit: int = 40) -> str:
    """``name`` quoted for a one-line message: escaped as Python writes it, its middle cut when it is long."""
    if len(name) > limit:
        return f"{name[: limit // 2]!r}...{name[-limit // 4 :]!r}"
    return repr(name)
