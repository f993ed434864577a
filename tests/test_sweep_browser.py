"""sweep.html in a real browser, tested the way report.html is (tests/chromium.py): headless
Chromium opens the page of a small sweep, every map decodes at its PNG's size, every link
resolves to a file of the sweep folder, nothing is wider than the window.

Without Chromium the tests skip, except in CI (CI=true), where a missing browser fails.
"""

from __future__ import annotations

import os
from pathlib import Path
from urllib.parse import unquote, urlparse

import pytest
from chromium import Chromium, find_chromium, png_size
from sweep_helpers import sweep_into

SWEEP = """
[fixed]
"solver.profile_samples" = 300
"solver.angle_grid_points" = 361
[grid]
"gear.module" = [0.3, 0.3175]
"wave_generator.deformation_coefficient" = [0.95, 1.0]
[sample]
n = 3
seed = 2
"tooth.pressure_angle_deg" = [11.5, 12.5]
"""


@pytest.fixture(scope="module")
def sweep_page(tmp_path_factory):
    return sweep_into(tmp_path_factory.mktemp("page"), SWEEP, "--workers", "2")[1]


@pytest.fixture(scope="module")
def chromium():
    if find_chromium() is None:
        if os.environ.get("CI") == "true":
            pytest.fail("chromium is missing in CI: .ci/run must install it")
        pytest.skip("chromium not found on PATH (Debian: apt-get install chromium)")
    with Chromium(width=1280, height=900, timeout=30, total_timeout=60) as browser:
        yield browser


def test_sweep_page_loads_in_chromium(chromium, sweep_page):
    page = chromium.load(sweep_page / "sweep.html")
    assert page.problems() == []
    assert page.ready_state == "complete"
    assert page.title == "strainwave sweep: page"
    maps = sorted(sweep_page.glob("map-*.png"))
    assert [p.name for p in maps] == ["map-1-2.png", "map-1-3.png", "map-2-3.png"]
    assert [(i["natural_width"], i["natural_height"]) for i in page.images] == \
        [png_size(p.read_bytes()) for p in maps]
    assert all(i["loaded"] and i["src"].startswith("data:image/png;base64,")
               for i in page.images)
    h2 = [text for tag, text in page.headings if tag == "h2"]
    assert h2[:3] == ["Summary", "What was swept", "Maps"]
    assert "Why designs were refused" in h2
    assert "not dual conjugate" in page.text
    targets = [Path(unquote(urlparse(link["href"]).path)) for link in page.links]
    assert {t.name for t in targets} >= {"results.csv", "map-1-2.png"}
    assert all(t.parent == sweep_page.resolve() and t.is_file() for t in targets)
    assert page.scroll_width <= page.viewport_width == 1280


def test_a_missing_result_file_is_seen(chromium, sweep_page, tmp_path):
    """Negative control: the page without its results.csv beside it has a dead link."""
    (tmp_path / "sweep.html").write_bytes((sweep_page / "sweep.html").read_bytes())
    page = chromium.load(tmp_path / "sweep.html")
    assert (tmp_path / "results.csv").resolve().as_uri() in page.missing_link_targets
    assert page.problems()
