"""Validate a JUnit XML file as CI servers read it, with libxml2's XML Schema validator (lxml).

The schema is ``tests/data/junit-10.xsd``, the JUnit schema of the Jenkins xUnit plugin
(github.com/jenkinsci/xunit-plugin, ``src/main/resources/org/jenkinsci/plugins/xunit/types/
model/xsd/junit-10.xsd``, MIT License, Copyright (c) 2014 Gregory Boissinot; the licence and
the commit are in the file's header), which describes the Ant/Surefire layout that Jenkins,
GitLab and the GitHub test reporters read.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

SCHEMA = Path(__file__).parent / "data" / "junit-10.xsd"


@dataclass(frozen=True)
class JUnitReport:
    """The test cases of a validated JUnit file by verdict (``classname`` is not kept)."""

    passes: list[str]
    failures: list[str]
    suites: int


def validate_junit(path: Path | bytes) -> JUnitReport:
    """Parse ``path`` (or the XML bytes) and validate it against :data:`SCHEMA`; raise
    ``AssertionError`` with the validator's messages when it does not conform."""
    from lxml import etree

    schema = etree.XMLSchema(etree.parse(str(SCHEMA)))
    document = etree.fromstring(path) if isinstance(path, bytes) else etree.parse(str(path))
    if not schema.validate(document):
        raise AssertionError("the JUnit file does not conform to junit-10.xsd:\n"
                             + "\n".join(str(e) for e in schema.error_log))
    root = document.getroot() if hasattr(document, "getroot") else document
    passes, failures = [], []
    for case in root.iter("testcase"):
        bad = case.find("failure") is not None or case.find("error") is not None
        (failures if bad else passes).append(case.get("name"))
    counted = sum(int(s.get("failures")) for s in root.iter("testsuite"))
    assert counted == len(failures), "testsuite failures= does not count the failed cases"
    return JUnitReport(passes=passes, failures=failures,
                       suites=len(list(root.iter("testsuite"))))
