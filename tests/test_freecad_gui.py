"""The files as FreeCAD 0.20 shows them: the real GUI under Xvfb, one session for all of them
(tests/conftest.py ``freecad_session``), opened as a user opens them.

* ``assembly.FCStd`` with the default preferences: the named, coloured objects, the hidden
  group of FS steps, the FS a ring (one shell, annular end faces), a screenshot with CS and FS
  pixels and, for the interfering design, red ones;
* the BREP files: one valid solid of one shell each, with the volumes of the STEP files
  (tests/test_cad_files.py, where OCCT reads those).

The STEP imports (15 to 45 s each in FreeCAD 0.20) are the slow test at the end: an
interfering design's own build, its assembly.FCStd, its assembly.step with "Enable STEP
compound merge" off (the same names and colours, the FS one shell, the red overlaps) and its
part STEP files (the volumes of its BREP files).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from freecad_gui import colour_pixels, find_freecad, run_freecad

CS, FS, RED = (0.6, 0.6, 0.65), (0.2, 0.5, 0.9), (1.0, 0.0, 0.0)
COLOURS = {"circular_spline": CS, "flexspline": FS, "overlap": RED}


def _objects(result) -> dict:
    assert "error" not in result, result.get("error")
    return {o["label"]: o for o in result["objects"]}


def _colour(entry) -> tuple:
    return tuple(round(c, 2) for c in entry["ShapeColor"][:3])


def _one_clean_ring(entry, end_wires: int = 2) -> None:
    (solid,) = entry["solids"]
    assert solid["shells"] == 1
    assert solid["end_face_wires"] == [[end_wires], [end_wires]]
    assert solid["smallest_face_area"] > 1e-6


def test_pixels_are_counted_by_colour_shaded_or_not(tmp_path):
    """The counter itself, on a picture with known blocks: each part colour lit and in shade,
    red, the white background, black edges and a colour none of them is (not counted)."""
    import matplotlib.image
    import numpy as np

    blocks = [(CS, 1.0, 100), (CS, 0.5, 50), (FS, 1.0, 80), (FS, 0.6, 40), (RED, 0.8, 30),
              ((1.0, 1.0, 1.0), 1.0, 200), ((0.0, 0.0, 0.0), 1.0, 70), ((0.1, 0.9, 0.1), 1.0, 60)]
    rows = np.vstack([np.tile(np.array(rgb) * light, (count, 1)) for rgb, light, count in blocks])
    image = np.repeat(rows[:, None, :], 10, axis=1)          # every block 10 px wide
    png = tmp_path / "blocks.png"
    matplotlib.image.imsave(png, image)
    assert colour_pixels(png, COLOURS) == {"circular_spline": 1500, "flexspline": 1200,
                                           "overlap": 300}


def test_document_opens_with_named_coloured_objects(freecad_session):
    objects = _objects(freecad_session["document"])
    cs, fs = objects["circular_spline"], objects["flexspline_deformed"]
    assert (cs["type"], fs["type"]) == ("Part::Feature", "Part::Feature")
    assert _colour(cs) == CS and cs["DiffuseColor"] == [[0.6, 0.6, 0.651]]
    assert _colour(fs) == FS and fs["DiffuseColor"] == [[0.2, 0.502, 0.902]]
    assert cs["visible"] and fs["visible"]
    _one_clean_ring(cs)
    _one_clean_ring(fs)
    # No overlap in the reference gear: no red object.
    assert not [label for label in objects if label.startswith("overlap")]


def test_document_holds_the_fs_at_twelve_more_wg_angles_hidden(freecad_session):
    objects = _objects(freecad_session["document"])
    group = next(o for o in objects.values() if o["type"] == "App::DocumentObjectGroup")
    assert not group["visible"] and len(group["group"]) == 12
    steps = [o for o in objects.values() if o["name"] in group["group"]]
    pitch = 360.0 / 162
    for k, step in enumerate(sorted(steps, key=lambda o: int(o["name"].rsplit("_", 1)[1])), 1):
        assert step["type"] == "App::Link" and not step["visible"]
        assert step["linked"] == "flexspline_deformed"
        assert step["turn_deg"] == pytest.approx(6 * k * pitch, abs=1e-6)
        assert _colour(step) == FS


def test_document_screenshot_shows_both_parts_and_no_red(freecad_session):
    (png,) = freecad_session["document"]["shots"]
    pixels = colour_pixels(png, COLOURS)
    assert pixels["circular_spline"] > 40_000 and pixels["flexspline"] > 10_000
    assert pixels["overlap"] < 50          # negative control: nothing red in the reference


def test_interfering_document_shows_red_overlap_solids(freecad_session, interfering_assembly):
    written = interfering_assembly[2]
    objects = _objects(freecad_session["interfering"])
    overlaps = [o for label, o in objects.items() if label.startswith("overlap_")]
    assert len(overlaps) == written.overlaps > 10
    for entry in overlaps:
        assert _colour(entry) == RED
        (solid,) = entry["solids"]
        assert solid["shells"] == 1 and solid["smallest_face_area"] > 1e-6
    (png,) = freecad_session["interfering"]["shots"]
    pixels = colour_pixels(png, COLOURS)
    assert pixels["circular_spline"] > 10_000 and pixels["flexspline"] > 10_000
    assert pixels["overlap"] > 30


@pytest.mark.slow
def test_interfering_build_in_freecad(tmp_path):
    """`strainwave build --set circular_spline.flank_offset=-0.005`, then FreeCAD opens its
    assembly.FCStd and imports its assembly.step (compound merge off, 96 overlap solids,
    25 MB): the parts named and coloured and the red overlaps in both, every solid of the
    STEP file valid; and reads its part files: each STEP file one valid solid with the
    volume of the BREP file to 1e-9."""
    if find_freecad() is None and os.environ.get("CI") != "true":
        pytest.skip("freecad or xvfb-run not found (apt-get install freecad xvfb)")
    out = tmp_path / "thick"
    done = subprocess.run([sys.executable, "-m", "strainwave.export.cli", "build", "--set",
                           "circular_spline.flank_offset=-0.005", "--out", str(out)],
                          capture_output=True, text=True, timeout=900)
    # Exit 3: completed, every file written, and the interference check failed, as it must;
    # every other check (the topology of the 96 overlap solids among them) passed.
    assert done.returncode == 3, done.stderr[-2000:]
    checks = json.loads((out / "report.json").read_text(encoding="utf-8"))["checks"]
    assert [c["name"].split(":")[0] for c in checks if not c["passed"]] == ["interference"]
    assert any(c["name"].startswith("assembly: overlap solids: topology") and c["passed"]
               for c in checks)
    shot = {"width": 900, "height": 900, "view": "top", "focus": "overlap_1", "span_mm": 3.0}
    # FreeCAD's STEP import takes the faces' colours, not the edges': the red faces lie on
    # the faces of both parts and lose to them, so the second STEP shot hides the parts and
    # comes 10 times closer (a 5 um sliver is 1.5 px wide at 3 mm, under its black edges).
    alone = dict(shot, png=str(tmp_path / "step_overlaps.png"), span_mm=0.3,
                 hide=["circular_spline", "flexspline"])
    results = run_freecad(
        [{"kind": "document", "path": str(out / "assembly.FCStd"),
          "shots": [dict(shot, png=str(tmp_path / "document.png"))]},
         {"kind": "step", "path": str(out / "assembly.step"), "compound_merge": False,
          "validity": True, "shots": [dict(shot, png=str(tmp_path / "step.png")), alone]},
         *({"kind": "shape", "path": str(out / f"{name}.{suffix}")}
           for name in ("flexspline", "circular_spline") for suffix in ("brep", "step"))],
        tmp_path / "gui", timeout=900)
    parts = results[2:]
    for brep, step in zip(parts[::2], parts[1::2]):
        for entry in (brep, step):
            assert "error" not in entry, entry.get("error")
            assert entry["valid"] and len(entry["solids"]) == 1
            assert entry["solids"][0]["shells"] == 1
        assert step["volume"] == pytest.approx(brep["volume"], rel=1e-9)
    results = results[:2]
    counts = []
    for result in results:
        objects = _objects(result)
        overlaps = [o for label, o in objects.items() if label.startswith("overlap_")]
        counts.append(len(overlaps))
        assert len(overlaps) > 10 and all(_colour(o) == RED for o in overlaps)
        assert _colour(objects["flexspline_deformed"]) == FS
        assert _colour(objects["circular_spline"]) == CS
        _one_clean_ring(objects["flexspline_deformed"])         # issue 17: was two shells
    assert counts[0] == counts[1]
    document, step, overlaps_only = (colour_pixels(png, COLOURS) for png in
                                     (*results[0]["shots"], *results[1]["shots"]))
    assert min(document.values()) > 30, document
    assert step["circular_spline"] > 10_000 and step["flexspline"] > 10_000
    assert overlaps_only["overlap"] > 30 and overlaps_only["flexspline"] == 0
    step = _objects(results[1])
    solids = [s for o in step.values() if o["type"] == "Part::Feature" for s in o["solids"]]
    assert len(solids) == 2 + counts[1] and all(s["valid"] and s["shells"] == 1
                                               for s in solids)
