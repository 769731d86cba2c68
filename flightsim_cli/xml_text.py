r"""Text that XML 1.0 can hold, for the XML and text files flightsim writes (JUnit reports, KML, ACMI).

XML 1.0 allows no control character but tab, line feed and carriage return (and not U+FFFE, U+FFFF):
ElementTree writes them as they are, and the file is then no XML at all. A log's scenario name or an event's
text can hold one, so each such character is written as Python writes it, ``\x01``.
"""

from __future__ import annotations

import re

from flightsim_cli.file_names import utf8_text

XML_FORBIDDEN = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ufffe\uffff]")


def xml_safe(text: str) -> str:
    r"""``text`` with each character XML 1.0 forbids written as Python's escape of it (``\x01``, ``\ufffe``).

    A byte of a file name that is not UTF-8 is written as ``\xff`` (:func:`~flightsim_cli.file_names.utf8_text`).
    """
    return XML_FORBIDDEN.sub(lambda match: repr(match.group())[1:-1], utf8_text(text))
