"""`strainwave build` end to end: every output, the report, determinism, and interruption.

One full build of the reference gear runs first (a subprocess, as a user runs it); a build
interrupted by SIGINT and one killed by SIGKILL must leave it untouched, and the next run must
clean up after the killed one; a second full build into the same folder (slow) writes the same
report.json and tables.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from strainwave.export.pipeline import FILE_DESCRIPTIONS

BUILD = [sys.executable, "-m", "strainwave.export.cli", "build"]


def _snapshot(folder: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.iterdir())}


def _leftovers(parent: Path) -> list[str]:
    return sorted(p.name for p in parent.iterdir() if ".partial-" in p.name)


@pytest.fixture(scope="module")
def built(reference_build):
    out, _, done, seconds = reference_build
    return out.parent.parent, out, done, seconds


def test_build_writes_every_output_and_passes_every_check(built):
    root, out, done, seconds = built
    names = {p.name for p in out.iterdir()}
    assert names == set(FILE_DESCRIPTIONS), names ^ set(FILE_DESCRIPTIONS)
    assert all((out / n).stat().st_size > 0 for n in names)
    report = json.loads((out / "report.json").read_text())
    assert [f["name"] for f in report["files"]] == list(FILE_DESCRIPTIONS)
    failed = [c for c in report["checks"] if not c["passed"]]
    assert failed == []
    assert report["interference"]["interference"] is False
    assert report["interference"]["tolerance_um"] == 0.5
    assert len(report["interference"]["angles_deg"]) == 720
    assert set(report["solve"]) == {"exact", "approximate"}
    assert report["parts"]["flexspline"]["teeth"] == 160
    assert report["parts"]["circular_spline"]["teeth"] == 162
    assert "seconds" not in (out / "report.json").read_text()
    assert seconds < 120, f"build took {seconds:.1f} s"       # 60 s target: see the benchmark
    # The summary names every check with its verdict, and the time.
    assert "no interference" in done.stdout and f"{len(report['checks'])} of" in done.stdout
    assert done.stdout.count("  pass  ") == len(report["checks"])
    # Progress: stage lines with the elapsed time, and those the worker process ran beside.
    assert "in parallel: interference check: 2D sweep, exact deformation, 720/720" in done.stderr
    assert "in parallel: meshing analysis: backlash of every tooth" in done.stderr
    assert _leftovers(out.parent) == []


def test_ctp_pieces_are_judged_within_the_built_cs_tooth(built):
    """The span the CTP pieces are judged in is the CS as built: its tip and root radii."""
    report = json.loads((built[1] / "report.json").read_text())
    cs = report["parts"]["circular_spline"]
    span = report["meshing"]["cs_tooth_span_mm"]["exact"]
    assert span["tip_radius_mm"] == pytest.approx(cs["tip_radius_mm"], abs=1e-12)
    assert span["root_radius_mm"] == pytest.approx(cs["root_radius_mm"], abs=1e-12)
    assert "radial span" in report["meshing"]["definitions"]["ctp_pieces"]


def test_report_html_embeds_the_figures_and_links_the_files(built):
    _, out, _, _ = built
    page = (out / "report.html").read_text()
    assert page.count("data:image/png;base64,") == 6
    for name in FILE_DESCRIPTIONS:
        if name != "report.html":
            assert f'href="{name}"' in page, name
    for heading in ("Checks", "Design", "Interference over one WG turn", "Parts",
                    "Fitted CS flank", "Backlash of every tooth"):
        assert heading in page


def test_csv_tables_have_units_in_their_headers(built):
    _, out, _, _ = built
    ctp = (out / "ctp_exact.csv").read_text().splitlines()
    assert ctp[0] == "domain,fs_segment,s_mm,phi1_deg,wg_deg,x2_mm,y2_mm,residual_mm_per_rad"
    report = json.loads((out / "report.json").read_text())
    points = sum(s["points"] for d in report["solve"]["exact"]["domains"] for s in d["segments"])
    assert len(ctp) == 1 + points and points >= 2 * 1200   # two conjugate points per s at least
    backlash = (out / "backlash.csv").read_text().splitlines()
    assert len(backlash) == 1 + report["meshing"]["teeth_in_depth"]
    assert (out / "interference.csv").read_text().count("\n") == 721


def _default_sigint() -> None:
    # A test run started in the background (``cmd &``) ignores SIGINT, and a child inherits
    # that: give the build the default handler, as a terminal would.
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _start(root: Path) -> subprocess.Popen:
    return subprocess.Popen([*BUILD, "--out", "out/reference"], cwd=root,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=_default_sigint)


def _wait_for(process: subprocess.Popen, text: str, timeout: float = 120) -> str:
    """Read the build's stderr until ``text`` shows (the run is then mid-way)."""
    seen = ""
    deadline = time.monotonic() + timeout
    while text not in seen:
        assert time.monotonic() < deadline, seen[-2000:]
        char = process.stderr.read(1)
        assert char, f"build ended early: {seen[-2000:]}"
        seen += char
    return seen


def test_interrupted_and_killed_builds_leave_the_previous_output(built, tmp_path):
    # A copy of the session's build, so that the other tests keep theirs as it was.
    shutil.copytree(built[1], tmp_path / "out" / "reference")
    root, out = tmp_path, tmp_path / "out" / "reference"
    before = _snapshot(out)
    # SIGKILL while the worker process sweeps: nothing can clean up, the staging folder
    # stays for now...
    process = _start(root)
    _wait_for(process, "building the circular spline")
    process.kill()
    process.communicate(timeout=60)
    assert _snapshot(out) == before
    stale = _leftovers(out.parent)
    assert len(stale) == 1 and stale[0].startswith(f".reference.partial-{process.pid}-")
    # ...the next run removes it before it starts work, and SIGINT while it writes the solids
    # ends it with exit 130, its own staging folder removed by the run itself (the full second
    # build's figures are compared in the slow test below).
    process = _start(root)
    _wait_for(process, "writing flexspline.step")
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=120)
    assert process.returncode == 130, err[-2000:]
    assert "interrupted" in err and "Traceback" not in err
    assert _snapshot(out) == before
    assert _leftovers(out.parent) == []


@pytest.mark.slow
def test_a_second_build_into_the_folder_writes_the_same_figures(built, tmp_path):
    """Determinism: a second full build over a copy of the session's build writes the same
    report.json and CSV tables, byte for byte."""
    shutil.copytree(built[1], tmp_path / "out" / "reference")
    out = tmp_path / "out" / "reference"
    before = _snapshot(out)
    done = subprocess.run([*BUILD, "--out", "out/reference"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    assert _leftovers(out.parent) == []
    after = _snapshot(out)
    assert set(after) == set(before)
    assert after["report.json"] == before["report.json"]
    # The STL files are left out: OCCT places a few mesh nodes an ulp differently from one
    # process to the next (the interference check snaps them, see cad.meshing).
    for name in ("interference.csv", "ctp_exact.csv", "ctp_approximate.csv", "backlash.csv",
                 "trajectory.csv", "cs_flank_points.csv"):
        assert after[name] == before[name], name


def test_an_interrupt_while_the_cad_kernel_loads_waits_for_the_block_end():
    """Ctrl-C inside OCP's native set-up would surface as an ImportError traceback; held
    back, it arrives as the interrupt once the kernel has loaded (exit 130, clean up)."""
    from strainwave.export.staging import interrupts_held

    import threading

    # Another thread, as the build's worker pool has: a signal mask of the main thread alone
    # would let the signal in through it.
    other = threading.Thread(target=time.sleep, args=(0.5,))
    other.start()
    arrived = []
    # Python's own Ctrl-C handler, whatever started the test run (`cmd &` ignores SIGINT).
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt):
            with interrupts_held():
                os.kill(os.getpid(), signal.SIGINT)
                time.sleep(0.05)
                arrived.append("block ran to its end")
    finally:
        signal.signal(signal.SIGINT, previous)
    other.join()
    assert arrived == ["block ran to its end"]


def test_interrupts_held_off_the_main_thread_is_a_plain_block():
    """A build on a Dask worker's thread: signal.signal would raise ValueError there."""
    import threading

    from strainwave.export.staging import interrupts_held

    ran = []

    def block():
        with interrupts_held():
            ran.append(threading.current_thread().name)

    worker = threading.Thread(target=block, name="worker")
    worker.start()
    worker.join()
    assert ran == ["worker"]


def test_stale_staging_of_a_live_process_is_kept(tmp_path):
    from strainwave.export.staging import remove_stale_staging

    mine = tmp_path / f".reference.partial-{os.getpid()}-abc"
    mine.mkdir()
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True).stdout.strip()
    gone = tmp_path / f".reference.partial-{dead}-xyz"
    gone.mkdir()
    (gone / "flexspline.step").write_text("half")
    other = tmp_path / ".other.partial-1-x"
    other.mkdir()
    assert remove_stale_staging(tmp_path, "reference") == [gone]
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([mine.name, other.name])


def test_the_built_report_renders_in_chromium(built):
    """The report.html of the real build in headless Chromium: it loads, its six plots decode
    at their own pixel size, every link names a file of the folder, no console error."""
    from chromium import Chromium, find_chromium, png_size

    if find_chromium() is None:
        if os.environ.get("CI") == "true":
            pytest.fail("chromium is missing in CI: .ci/run must install it")
        pytest.skip("chromium not found on PATH (Debian: apt-get install chromium)")
    _, out, _, _ = built
    with Chromium(width=1280, height=900, timeout=30, total_timeout=90) as browser:
        page = browser.load(out / "report.html")
    assert page.problems() == []
    assert page.title == "strainwave: reference"
    sizes = [png_size((out / name).read_bytes()) for name in
             ("ced.png", "ctp.png", "trajectory.png", "backlash.png", "clearance.png",
              "parts.png")]
    assert [(i["natural_width"], i["natural_height"]) for i in page.images] == sizes
    assert {link["href"].rsplit("/", 1)[1] for link in page.links} \
        == set(FILE_DESCRIPTIONS) - {"report.html"}
    assert "all checks pass" in page.text and "none (tolerance 0.5 um)" in page.text
    assert page.scroll_width <= page.viewport_width
