"""assembly.step: the CS and the FS deformed at one WG angle, named and coloured, and the
overlap regions of the interference check as red solids."""

from __future__ import annotations

import math
import re

import pytest

from strainwave.cad.deformed_flexspline import deformed_flexspline_solid
from strainwave.cad.params import FlexsplineParams
from strainwave.profiles import REFERENCE_GEAR as GEAR
from strainwave.profiles import deformation_model


@pytest.fixture(scope="module")
def checked(interfering_assembly):
    """The reference gear with CS teeth 5 um too thick: its parts and a short check
    (tests/conftest.py)."""
    parts, report, _, _ = interfering_assembly
    return parts, report


@pytest.fixture(scope="module")
def assembly(interfering_assembly):
    """assembly.step of that check at WG 7.5 deg."""
    return interfering_assembly[2], interfering_assembly[1]


def test_deformed_flexspline_is_one_valid_solid():
    fs_dims = FlexsplineParams().resolve(GEAR)
    fs = deformed_flexspline_solid(deformation_model(GEAR, "exact"), 0.3, fs_dims.bore_radius,
                                   fs_dims.face_width)
    assert fs.is_valid
    # 160 teeth of 8 exact edges each (lines and circles) plus joints and the bore.
    assert len(fs.faces()) > 160 * 8


def test_assembly_step_holds_named_coloured_products(assembly):
    """The STEP text itself: one PRODUCT per part and per overlap region, under its name,
    and their colours (overlaps red).

    (FreeCAD imports the reference build's assembly.step in tests/test_freecad_gui.py, and
    an interfering build's, overlap solids and all, in its slow test.)
    """
    written, report = assembly
    regions = report.overlap_regions(written.angle)
    assert written.angle == pytest.approx(math.radians(7.5))
    assert written.overlaps == len(regions) > 10
    text = written.path.read_text()
    products = re.findall(r"PRODUCT\('([^']*)'", text)
    expected = ["circular_spline", "flexspline_deformed"] + [f"overlap_{i}" for i in
                                                             range(1, written.overlaps + 1)]
    assert sorted(products) == sorted(expected)
    colours = re.findall(r"COLOUR_RGB\('[^']*',([0-9.E+-]+),([0-9.E+-]+),([0-9.E+-]+)\)", text)
    rgb = {tuple(round(float(v), 2) for v in c) for c in colours}
    # OCCT writes pure red (1, 0, 0) as STEP's predefined colour 'red', not as COLOUR_RGB.
    named = re.findall(r"DRAUGHTING_PRE_DEFINED_COLOUR\('([^']*)'\)", text)
    assert rgb | {(1.0, 0.0, 0.0) for name in named if name == "red"} \
        == {(0.6, 0.6, 0.65), (0.2, 0.5, 0.9), (1.0, 0.0, 0.0)}
    # One style per product: every overlap solid carries the (shared) red.
    assert len(re.findall(r"=\s*STYLED_ITEM\(", text)) == len(expected)


def test_overlap_solids_are_the_2d_overlaps_over_the_width(checked):
    """The red solids hold the 2D overlap area of that angle times the band width (their
    outlines simplified to 0.05 um move it by about 0.2 %)."""
    from strainwave.cad.assembly import overlap_solids

    _, report = checked
    regions = report.overlap_regions(math.radians(7.5))
    solids = overlap_solids([r.contours for r in regions], report.face_width)
    assert len(solids) == len(regions)
    area = sum(r.area for r in regions)
    assert sum(s.volume for s in solids) == pytest.approx(area * report.face_width, rel=5e-3)
    assert all(s.is_valid for s in solids)


def test_overlap_regions_under_the_smallest_face_area_are_left_out(checked):
    """A 0.7 um square overlap (4.9e-7 mm^2) would give end faces below the 1e-6 mm^2 the
    topology rule allows (negative control); the assembly leaves it out, keeps the rest."""
    import numpy as np

    from strainwave.cad.assembly import overlap_solids
    from strainwave.cad.clearance import OverlapRegion
    from strainwave.cad.topology import solid_topology, topology_problems
    from strainwave.export.assembly_document import assembly_solids

    parts, report = checked
    theta = math.radians(7.5)
    side = 0.7e-3
    square = np.array([[0.0, 25.8], [side, 25.8], [side, 25.8 + side], [0.0, 25.8 + side]])
    tiny = OverlapRegion(fs_tooth=0, cs_tooth=0, area=side * side, contours=(square,))
    (alone,) = overlap_solids([tiny.contours], report.face_width)
    assert any("below 1e-06 mm^2" in p for p in topology_problems(solid_topology(alone), None))
    big = report.overlap_regions(theta)[0]
    fs_dims = parts.layout.flexspline
    solids = assembly_solids(report.model, [big, tiny], parts.circular_spline.solid, theta,
                             fs_dims.bore_radius, fs_dims.face_width, report.face_width)
    assert len(solids.overlaps) == 1
    assert solids.overlaps[0].volume == pytest.approx(big.area * report.face_width, rel=5e-3)
