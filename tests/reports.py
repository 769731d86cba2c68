"""What the tests of the CI reports share: Jenkins' JUnit schema, the printed JSON Schemas, reading reports back."""

from __future__ import annotations

import functools
import json
from pathlib import Path
from typing import Any
from xml.etree import ElementTree as ET

import jsonschema
import xmlschema
from click.testing import CliRunner

from flightsim_cli.cli import main

JENKINS_XSD = Path(__file__).resolve().parent / "data" / "jenkins-junit-10.xsd"  # jenkinsci/xunit-plugin's junit-10


@functools.cache
def jenkins_schema() -> xmlschema.XMLSchema:
    """Jenkins' JUnit XSD (the xUnit plugin's ``junit-10.xsd``, kept in tests/data with its source and licence)."""
    return xmlschema.XMLSchema(JENKINS_XSD)


def junit_root(path: Path) -> ET.Element:
    """The report at ``path``, validated against Jenkins' XSD (an assertion with the schema's reason if not)."""
    errors = [str(error.reason) for error in jenkins_schema().iter_errors(str(path))]
    assert not errors, f"{path} is not valid against {JENKINS_XSD.name}: {errors}"
    return ET.parse(path).getroot()


def printed_schema(name: str) -> dict[str, Any]:
    """``flightsim schema --output NAME``, checked to be a valid draft 2020-12 schema."""
    result = CliRunner().invoke(main, ["schema", "--output", name])
    assert result.exit_code == 0, result.output
    schema = json.loads(result.stdout)
    jsonschema.Draft202012Validator.check_schema(schema)
    return schema


def valid_output(path: Path, name: str) -> dict[str, Any]:
    """The JSON output at ``path``, validated against its printed schema ``name``."""
    data = json.loads(path.read_text(encoding="utf-8"))
    jsonschema.Draft202012Validator(printed_schema(name)).validate(data)
    return data


def without_times(path: Path) -> bytes:
    """The report at ``path`` with its ``time`` attributes (measured wall times) taken out: what runs repeat."""
    root = ET.parse(path).getroot()
    for element in root.iter():
        element.attrib.pop("time", None)
    return ET.tostring(root)
