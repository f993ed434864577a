"""report.html in a real browser: headless Chromium (tests/chromium.py) opens the page built
from the reference gear's analysis and reports what it loaded.

Without Chromium the tests skip, except in CI (CI=true), where .ci/run installs Debian's
``chromium`` and a missing browser is a failure.
"""

from __future__ import annotations

import base64
import json
import os
import sys
import time
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlparse

import pytest

from chromium import Chromium, ChromiumError, find_chromium, png_size
from strainwave.export.design import design_to_mapping, load_design
from strainwave.export.plots import plot_backlash, plot_ced
from strainwave.export.report import analysis_report, render_html
from strainwave.profiles.analysis import analyze

TITLE = "strainwave report: reference gear"

# The sections a reader of the reference gear's report relies on (a subset: the page may grow).
CORE_HEADINGS = ("Checks", "Design", "Figures", "Files")


class _Headings(HTMLParser):
    """(tag, text) of every h1-h3 in the HTML source, to compare with the browser's DOM."""

    def __init__(self) -> None:
        super().__init__()
        self.headings: list[tuple[str, str]] = []
        self._open: str | None = None

    def handle_starttag(self, tag, attrs):
        if tag in ("h1", "h2", "h3"):
            self._open = tag
            self.headings.append((tag, ""))

    def handle_endtag(self, tag):
        if tag == self._open:
            self._open = None

    def handle_data(self, data):
        if self._open:
            tag, text = self.headings[-1]
            self.headings[-1] = (tag, text + data)


@pytest.fixture(scope="module")
def browser():
    if find_chromium() is None:
        if os.environ.get("CI") == "true":
            pytest.fail("chromium is missing in CI: .ci/run must install it (apt-get install"
                        " chromium)")
        pytest.skip("chromium not found on PATH (Debian: apt-get install chromium)")
    with Chromium(width=1280, height=900, timeout=30, total_timeout=60) as chromium:
        yield chromium


@pytest.fixture(scope="module")
def report_folder(tmp_path_factory):
    """An output folder as the build writes it: report.json, two real plots, report.html that
    embeds the plots and links every file."""
    folder = tmp_path_factory.mktemp("report")
    design = load_design()
    analysis = analyze(design.gear)
    report = analysis_report(design_to_mapping(design), analysis)
    (folder / "report.json").write_text(json.dumps(report, allow_nan=False), encoding="utf-8")
    images = [(plot_ced(analysis.results, folder / "ced.png"), "conjugate existent domains"),
              (plot_backlash(analysis, folder / "backlash.png"), "backlash of every tooth")]
    files = [("report.json", "every input and computed figure"),
             ("ced.png", "conjugate existent domains"),
             ("backlash.png", "backlash per tooth")]
    page = render_html(report, images, files, TITLE)
    (folder / "report.html").write_text(page, encoding="utf-8")
    return folder, [png_size(path.read_bytes()) for path, _ in images]


def test_report_loads_in_chromium(browser, report_folder):
    folder, sizes = report_folder
    page = browser.load(folder / "report.html")
    assert page.problems() == []
    assert page.missing_link_targets == []
    assert page.ready_state == "complete"
    assert page.title == TITLE
    assert page.url == (folder / "report.html").resolve().as_uri()
    # Every image decoded, at the plot's own pixel size, in the order of the page.
    assert [(i["natural_width"], i["natural_height"]) for i in page.images] == sizes
    assert all(i["loaded"] and i["src"].startswith("data:image/png;base64,") for i in page.images)
    assert [i["alt"] for i in page.images] == ["conjugate existent domains",
                                               "backlash of every tooth"]
    # The browser's document has the source's headings (nothing swallowed by bad markup).
    source = _Headings()
    source.feed((folder / "report.html").read_text(encoding="utf-8"))
    assert page.headings == [(tag, text.strip()) for tag, text in source.headings]
    assert page.headings[0] == ("h1", TITLE)
    h2 = [text for tag, text in page.headings if tag == "h2"]
    assert set(CORE_HEADINGS) <= set(h2), h2
    assert any(text.startswith("Conjugate existent domains: exact") for text in h2), h2
    assert "all checks pass" in page.text
    # The links are relative and resolve to files of the folder.
    targets = [Path(unquote(urlparse(link["href"]).path)) for link in page.links]
    assert [t.name for t in targets] == ["report.json", "ced.png", "backlash.png"]
    assert all(t.parent == folder.resolve() and t.is_file() for t in targets)
    # Nothing wider than the window: no horizontal scrolling at 1280 px.
    assert page.scroll_width <= page.viewport_width == 1280


def test_report_screenshot_is_the_page(browser, report_folder):
    folder, _ = report_folder
    browser.load(folder / "report.html")
    png = browser.screenshot()
    assert png_size(png) == (1280, 900)
    assert len(png) > 20_000            # a rendered page, not a blank viewport


def test_broken_images_are_detected(browser, tmp_path):
    """Negative control: the checks above can fail."""
    good = Path(__file__).parent.parent / "docs" / "images" / "ced.png"
    good_data = base64.b64encode(good.read_bytes()).decode("ascii")
    broken = base64.b64encode(b"\x89PNG\r\n\x1a\n" + b"not really a png").decode("ascii")
    (tmp_path / "bad.html").write_text(
        "<!DOCTYPE html><html><head><title>bad</title></head><body><h1>bad</h1>"
        f'<img alt="good" src="data:image/png;base64,{good_data}">'
        f'<img alt="broken data" src="data:image/png;base64,{broken}">'
        '<img alt="missing file" src="missing.png">'
        '<a href="bad.html">here</a> <a href="flexspline.step">gone</a></body></html>',
        encoding="utf-8")
    page = browser.load(tmp_path / "bad.html")
    assert page.ready_state == "complete" and page.title == "bad"
    assert [i["alt"] for i in page.broken_images] == ["broken data", "missing file"]
    assert page.images[0]["loaded"] and page.images[0]["natural_width"] == png_size(
        good.read_bytes())[0]
    assert any("missing.png" in r and "ERR_FILE_NOT_FOUND" in r for r in page.failed_requests)
    assert page.missing_link_targets == [(tmp_path / "flexspline.step").resolve().as_uri()]
    assert len(page.problems()) >= 4


def test_console_errors_are_detected(browser, tmp_path):
    (tmp_path / "script.html").write_text(
        "<!DOCTYPE html><html><head><title>s</title></head><body>"
        "<script>console.error('visible failure'); undefinedFunction();</script>"
        "</body></html>", encoding="utf-8")
    page = browser.load(tmp_path / "script.html")
    assert page.images == []
    assert "visible failure" in page.console_errors
    assert any("undefinedFunction" in e for e in page.console_errors), page.console_errors


def test_hung_browser_times_out_and_is_killed(tmp_path):
    """A browser that never answers fails within the timeout, and its process is gone."""
    fake = tmp_path / "hung-chromium"
    fake.write_text(f"#!/bin/sh\necho $$ > '{tmp_path / 'pid'}'\n"
                    f"exec '{sys.executable}' -c 'import time; time.sleep(600)'\n")
    fake.chmod(0o755)
    start = time.monotonic()
    with pytest.raises(ChromiumError, match="timed out"):
        with Chromium(str(fake), timeout=1.0, total_timeout=2.0):
            pass
    assert time.monotonic() - start < 10
    pid = int((tmp_path / "pid").read_text())
    with pytest.raises(ProcessLookupError):
        os.kill(pid, 0)
