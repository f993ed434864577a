"""report.json data and the self-contained report.html page."""

from __future__ import annotations

import json
from html.parser import HTMLParser

import pytest

from strainwave.export.analysis_report import analyze_design
from strainwave.export.design import design_to_mapping, load_design
from strainwave.export.plots import plot_backlash
from strainwave.export.report import Check, analysis_report, render_html
from strainwave.profiles.analysis import analyze


class _Collector(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.stack: list[str] = []
        self.images: list[str] = []
        self.links: list[str] = []
        self.errors: list[str] = []

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag == "img":
            self.images.append(attrs.get("src", ""))
        elif tag == "a":
            self.links.append(attrs.get("href", ""))
        if tag not in ("img", "meta", "br"):
            self.stack.append(tag)

    def handle_endtag(self, tag):
        if not self.stack or self.stack[-1] != tag:
            self.errors.append(f"</{tag}> closes {self.stack[-1:] or 'nothing'}")
        else:
            self.stack.pop()


@pytest.fixture(scope="module")
def report():
    design = load_design()
    return analysis_report(design_to_mapping(design), analyze(design.gear))


def test_check_verdicts():
    assert Check("x", 0.5, 1.0, "um").passed
    assert not Check("x", 1.5, 1.0, "um").passed
    assert Check("x", 1.5, 1.0, "um", at_least=True).passed
    assert Check("x", 1.5, 1.0, "um").as_dict()["passed"] is False


def test_report_json_is_complete(report):
    text = json.dumps(report, allow_nan=False)          # no NaN or inf sneaks into the file
    assert report["design"]["tooth"]["pressure_angle_deg"] == 12.0
    assert {c["name"].split(":")[0] for c in report["checks"]} == {"exact", "approximate"}
    assert all(c["passed"] for c in report["checks"]), [c for c in report["checks"] if not c["passed"]]
    assert all({"value", "tolerance", "unit", "passed"} <= set(c) for c in report["checks"])
    assert "ctp_mm" not in text


def test_html_is_self_contained_and_well_formed(report, tmp_path):
    from strainwave.profiles.analysis import analyze as run

    png = plot_backlash(run(load_design().gear), tmp_path / "backlash.png")
    page = render_html(report, [(png, "backlash")], [("report.json", "all figures")], "t <&>")
    parser = _Collector()
    parser.feed(page)
    assert parser.errors == [] and parser.stack == []
    assert len(parser.images) == 1 and parser.images[0].startswith("data:image/png;base64,")
    assert parser.links == ["report.json"]
    assert "t &lt;&amp;&gt;" in page and "all checks pass" in page


def test_the_span_follows_the_designs_circular_spline(report):
    """A CS tip radius given in the design widens the span below the fitted flank's end; a
    lower root radius narrows it at the top. Without part radii (``analyze(gear)``) the span
    runs from the end of the fitted flank with no root limit."""
    design = load_design(overrides=["circular_spline.tip_radius=25.55",
                                    "circular_spline.root_radius=25.8"])
    a = analyze_design(design)
    default = report["meshing"]
    for principle in ("exact", "approximate"):
        span = a.spans[principle]
        assert (span.tip_radius, span.root_radius) == (25.55, 25.8)
        assert default["cs_tooth_span_mm"][principle]["root_radius_mm"] is None
        assert default["cs_tooth_span_mm"][principle]["tip_radius_mm"] > 25.55
        counts = {(c.domain, c.segment): c.points_in_span for c in a.classes[principle]}
        before = {(p["domain"], p["segment"]): p["points_in_span"]
                  for p in default["ctp_pieces"] if p["principle"] == principle}
        assert counts["CED-2", "concave"] > before["CED-2", "concave"]     # reaches lower
        assert counts["CED-1", "convex"] < before["CED-1", "convex"]       # tops cut off
