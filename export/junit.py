"""JUnit XML of a run's checks, for the test-result views of CI servers (GitLab, Jenkins,
GitHub Actions test reporters).

One ``<testsuite>`` per command run inside ``<testsuites>``, one ``<testcase>`` per check:
``classname`` ``strainwave.<command>.<subject>`` (the part of the check's name before its
first ": ", e.g. ``flexspline.step``), ``name`` the check. A failing check holds a
``<failure>`` whose ``message`` (and text) is the figure against its tolerance and the
detail (the tooth, where); a passing one the same line in ``<system-out>``. The layout is the
one of Ant's JUnit task that those servers read; tests/test_junit.py validates it against the
Jenkins xUnit plugin's JUnit schema.
"""

from __future__ import annotations

import datetime as _datetime
import socket
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Iterable

from .report import Check
from .staging import atomic_file

__all__ = ["junit_xml", "write_junit", "check_message"]


def check_message(check: Check) -> str:
    """The figure, its rule and tolerance and the verdict, in one line."""
    verdict = "passes" if check.passed else "FAILS"
    return (f"{check.value:.6g} {check.unit} {check.rule} {check.limit:g} {check.unit}: "
            f"{verdict}")


def _subject(name: str) -> str:
    head, sep, _ = name.partition(": ")
    return head.replace(".", "_").replace(" ", "_") if sep else "checks"


def junit_xml(command: str, checks: Iterable[Check], seconds: float,
              properties: dict[str, str] | None = None,
              timestamp: _datetime.datetime | None = None) -> bytes:
    """The JUnit XML document (UTF-8 bytes) of one run of ``strainwave <command>``.

    Examples
    --------
    >>> xml = junit_xml("verify", [Check("a.step: teeth", 159, 160, "teeth", exact=True)], 1.5)
    >>> b'failures="1"' in xml and b'message="159 teeth == 160 teeth: FAILS"' in xml
    True
    """
    checks = list(checks)
    failures = sum(not c.passed for c in checks)
    stamp = (timestamp or _datetime.datetime.now()).replace(microsecond=0).isoformat()
    root = ET.Element("testsuites", name=f"strainwave {command}", tests=str(len(checks)),
                      failures=str(failures), errors="0", time=f"{seconds:.3f}")
    suite = ET.SubElement(root, "testsuite", name=f"strainwave {command}",
                          tests=str(len(checks)), failures=str(failures), errors="0",
                          skipped="0", time=f"{seconds:.3f}", timestamp=stamp,
                          hostname=socket.gethostname())
    if properties:
        block = ET.SubElement(suite, "properties")
        for key, value in properties.items():
            ET.SubElement(block, "property", name=key, value=str(value))
    for check in checks:
        case = ET.SubElement(suite, "testcase", name=check.name,
                             classname=f"strainwave.{command}.{_subject(check.name)}",
                             time="0.000")
        message = check_message(check) + (f"; {check.detail}" if check.detail else "")
        if check.passed:
            ET.SubElement(case, "system-out").text = message
        else:
            failure = ET.SubElement(case, "failure", message=message, type="CheckFailed")
            failure.text = message
    ET.indent(root)
    return ET.tostring(root, encoding="utf-8", xml_declaration=True) + b"\n"


def write_junit(path: Path, command: str, checks: Iterable[Check], seconds: float,
                properties: dict[str, str] | None = None) -> Path:
    """Write :func:`junit_xml` to ``path`` atomically (a temporary file, then a rename)."""
    data = junit_xml(command, checks, seconds, properties)
    with atomic_file(Path(path)) as handle:
        handle.write(data)
    return Path(path)
