"""The one JUnit XML writer of ``validate``, ``compare`` and ``regress`` (``--junit FILE``).

A report is ``testsuites`` holding one ``testsuite`` per thing judged (a validation case, a comparison of two
logs, a scenario against its baseline), and in it one ``testcase`` per checked figure: a failure names the
figure, its value and its limit in its one-line ``message`` and gives the details in its text. Bad input found
by the command (a missing log, a malformed file) is a report too: one ``testsuite`` with one ``error``
testcase carrying the one-line message (:func:`error_suite`).

The files follow the schema of Jenkins' xUnit plugin (``junit-10.xsd``), which the tests validate them
against: ``tests``, ``failures``, ``errors`` and ``skipped`` on every testsuite and their totals on
``testsuites``; ``time`` in seconds with three decimals. Times are where the command measured them, and they
are wall times: each testsuite's (a case's flight and checks, a comparison, a scenario's run and comparison)
and their sum on ``testsuites``; a testcase of one figure has none. So a report, unlike the JSON outputs and
the logs, is not the same bytes from run to run: its ``time`` attributes differ.

Written with the standard library's ElementTree rather than ``junitparser`` (which would do as well): the
format needs six elements, and junitparser's output changes with whether lxml happens to be installed (it
uses lxml when it can import it), and its suites add up their testcases' times instead of the measured one.
Every file is written atomically (:mod:`flightsim_cli.atomic_files`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Literal
from xml.etree import ElementTree as ET

from flightsim_cli.atomic_files import atomic_output
from flightsim_cli.xml_text import xml_safe

Verdict = Literal["passed", "failure", "error"]


@dataclass(frozen=True)
class JunitCase:
    """One testcase: a checked figure (or a problem that stopped the checks).

    ``message`` is the one line of a failure or an error (empty when it passed); ``text`` the details: the
    failure's or error's body, or the testcase's ``system-out`` when it passed. ``kind`` is the ``type`` of the
    failure or error (``beyond_tolerance``, ``bad_input``, ...).
    """

    name: str
    classname: str
    verdict: Verdict = "passed"
    message: str = ""
    text: str = ""
    kind: str = ""


@dataclass(frozen=True)
class JunitSuite:
    """One testsuite: its testcases, its measured wall time (s), its properties and its ``system-out``."""

    name: str
    cases: Sequence[JunitCase]
    time_s: float
    properties: Mapping[str, str] = field(default_factory=lambda: MappingProxyType({}))
    output: str = ""

    def count(self, verdict: Verdict) -> int:
        """How many testcases ended with ``verdict``."""
        return sum(1 for case in self.cases if case.verdict == verdict)


def _seconds(time_s: float) -> str:
    """A time as the schema's SUREFIRE_TIME wants it: seconds with three decimals, never negative."""
    return f"{max(time_s, 0.0):.3f}"


def _counts(element: ET.Element, tests: int, failures: int, errors: int) -> None:
    for key, value in (("tests", tests), ("failures", failures), ("errors", errors)):
        element.set(key, str(value))


def suite_element(suite: JunitSuite) -> ET.Element:
    """The ``testsuite`` element of ``suite``: properties first, then the testcases, then its ``system-out``."""
    element = ET.Element("testsuite", name=suite.name)
    _counts(element, len(suite.cases), suite.count("failure"), suite.count("error"))
    element.set("skipped", "0")
    element.set("time", _seconds(suite.time_s))
    if suite.properties:
        holder = ET.SubElement(element, "properties")
        for key, value in suite.properties.items():
            ET.SubElement(holder, "property", name=key, value=value)
    for case in suite.cases:
        testcase = ET.SubElement(element, "testcase", name=case.name, classname=case.classname)
        if case.verdict == "passed":
            if case.text:
                ET.SubElement(testcase, "system-out").text = case.text
        else:
            detail = ET.SubElement(testcase, case.verdict, message=case.message, type=case.kind)
            detail.text = case.text or case.message
    if suite.output:
        ET.SubElement(element, "system-out").text = suite.output
    return element


def junit_xml(suites: Sequence[JunitSuite], name: str) -> bytes:
    """A JUnit XML file: ``testsuites`` named ``name`` with the totals of ``suites``; UTF-8, indented."""
    root = ET.Element("testsuites", name=name)
    tests = sum(len(s.cases) for s in suites)
    _counts(root, tests, sum(s.count("failure") for s in suites), sum(s.count("error") for s in suites))
    root.set("time", _seconds(sum(s.time_s for s in suites)))
    root.extend(suite_element(suite) for suite in suites)
    for element in root.iter():  # a control character in an event's text would make the file no XML
        element.text = None if element.text is None else xml_safe(element.text)
        element.attrib = {name: xml_safe(value) for name, value in element.attrib.items()}
    ET.indent(root)
    return ET.tostring(root, encoding="utf-8", xml_declaration=True) + b"\n"


def write_junit(path: Path, suites: Sequence[JunitSuite], name: str) -> None:
    """Write the report of ``suites`` to ``path`` atomically (an ``OSError`` if it cannot be written)."""
    data = junit_xml(suites, name)
    with atomic_output(path) as stream:
        stream.write(data)


def error_suite(command: str, problems: Sequence[str], time_s: float) -> JunitSuite:
    """The report of ``flightsim COMMAND`` stopped by bad input: one ``error`` testcase with the one-line message.

    ``problems`` are the lines the command printed (one per problem): the message is the first, with how many
    more there are; the error's text holds them all.
    """
    more = len(problems) - 1
    message = problems[0] + (f" (and {more} more problem{'s' if more > 1 else ''})" if more else "")
    case = JunitCase("input", command, "error", message, "\n".join(problems), "bad_input")
    return JunitSuite(f"flightsim {command}", [case], time_s)
