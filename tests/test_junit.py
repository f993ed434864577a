"""The JUnit XML writer against the Jenkins xUnit plugin's JUnit schema (tests/data), with
negative controls that show the validator rejects what those servers would not read."""

from __future__ import annotations

import pytest
from junit_schema import validate_junit

from strainwave.export.junit import junit_xml, write_junit
from strainwave.export.report import Check

CHECKS = [
    Check("flexspline.step: teeth counted on the section", 159, 160, "teeth", exact=True,
          detail="crossings of the circle r = 25.35 mm, two a tooth"),
    Check("circular_spline.step: flank <of every> tooth & \"more\"", 5.06, 1.0, "um",
          detail="largest normal deviation at CS tooth 17: +5.060 um, material added"),
    Check("interference: deepest overlap", 0.098, 0.5, "um"),
    Check("solids", 1, 1, "solids", at_least=True),
]


def test_a_failing_run_validates_and_lists_failures_and_passes(tmp_path):
    path = write_junit(tmp_path / "sub" / "result.xml", "verify", CHECKS, 12.3456,
                       {"design": "reference"})
    report = validate_junit(path)
    assert report.suites == 1
    assert report.failures == [CHECKS[0].name, CHECKS[1].name]
    assert report.passes == [CHECKS[2].name, CHECKS[3].name]
    text = path.read_text(encoding="utf-8")
    # The failure message holds the figure, the tolerance and the tooth.
    assert 'message="5.06 um &lt;= 1 um: FAILS; largest normal deviation at CS tooth 17: ' \
           '+5.060 um, material added"' in text
    assert 'classname="strainwave.verify.circular_spline_step"' in text
    assert 'time="12.346"' in text
    assert [p.name for p in (tmp_path / "sub").iterdir()] == ["result.xml"]   # atomic


def test_a_passing_run_and_an_empty_one_validate():
    assert validate_junit(junit_xml("build", CHECKS[2:], 0.0)).failures == []
    assert validate_junit(junit_xml("check", [], 0.0)).passes == []


@pytest.mark.parametrize("broken", [
    b'<testsuites><testsuite name="s" tests="1" failures="0"><testcase name="a"/></testsuite>'
    b'</testsuites>',                                                  # errors= is required
    b'<testsuites><testsuite name="s" tests="1" failures="0" errors="0">'
    b'<testcase classname="x"/></testsuite></testsuites>',             # a case needs its name
    b'<testsuites><testsuite name="s" tests="1" failures="0" errors="0" time="1e-3">'
    b'</testsuite></testsuites>',                                      # Surefire time format
    b'<testsuites><testsuite name="s" tests="1" failures="0" errors="0"><testcase name="a">'
    b'<verdict/></testcase></testsuite></testsuites>',                 # unknown element
])
def test_the_schema_rejects_what_ci_servers_would_not_read(broken):
    with pytest.raises(AssertionError, match="does not conform"):
        validate_junit(broken)
