"""The machining and exchange files of `strainwave build` (the session's reference build),
each proven by a reader that is not our writer: the DXF sections by ezdxf's audit and against
sections of the solids, the BREP files by OCCT against the STEP files, cs_flank_points.csv
against the solids, assembly.step by OCCT's XCAF reader (names, colours, issue 17's topology).
FreeCAD's own reading of these files is tests/test_freecad_gui.py."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import ezdxf
import numpy as np
import pytest
from OCP.BRep import BRep_Builder
from OCP.BRepAdaptor import BRepAdaptor_Curve, BRepAdaptor_Surface
from OCP.BRepClass3d import BRepClass3d_SolidClassifier
from OCP.BRepGProp import BRepGProp
from OCP.BRepTools import BRepTools
from OCP.GeomAbs import GeomAbs_CurveType, GeomAbs_SurfaceType
from OCP.GProp import GProp_GProps
from OCP.gp import gp_Pnt
from OCP.IFSelect import IFSelect_ReturnStatus
from OCP.Quantity import Quantity_Color, Quantity_TypeOfColor
from OCP.STEPCAFControl import STEPCAFControl_Reader
from OCP.TCollection import TCollection_ExtendedString
from OCP.TDataStd import TDataStd_Name
from OCP.TDF import TDF_Label
from OCP.TDocStd import TDocStd_Document
from OCP.TopAbs import TopAbs_EDGE, TopAbs_FACE, TopAbs_IN, TopAbs_OUT, TopAbs_SOLID
from OCP.TopoDS import TopoDS, TopoDS_Shape
from OCP.XCAFApp import XCAFApp_Application
from OCP.XCAFDoc import (XCAFDoc_ColorTool, XCAFDoc_ColorType, XCAFDoc_DocumentTool,
                         XCAFDoc_ShapeTool)
from OCP.collections import Sequence_TDF_Label

from strainwave.cad.topology import solid_topology, sub_shapes, topology_problems

UM = 1e-3


@pytest.fixture(scope="module")
def built(reference_build) -> Path:
    return reference_build[0]


def _volume(shape) -> float:
    props = GProp_GProps()
    BRepGProp.VolumeProperties_s(shape, props)
    return props.Mass()


@pytest.fixture(scope="module")
def breps(built) -> dict:
    shapes = {}
    for name in ("flexspline", "circular_spline"):
        shape = TopoDS_Shape()
        assert BRepTools.Read_s(shape, str(built / f"{name}.brep"), BRep_Builder())
        shapes[name] = shape
    return shapes


def _end_face_edges(shape) -> list:
    """The edges of the solid's planar face at z = 0, the open end of the toothed ring: the
    solid is its section extruded along +Z (tests/test_cad_files.py sections it at mid-face
    and checks the teeth and radii there), and this takes 0.02 s where a section of the
    solid takes 1.1 to 1.4 s."""
    (face,) = [TopoDS.Face(f) for f in sub_shapes(shape, TopAbs_FACE)
               if (surface := BRepAdaptor_Surface(TopoDS.Face(f))).GetType()
               == GeomAbs_SurfaceType.GeomAbs_Plane
               and abs(abs(surface.Plane().Axis().Direction().Z()) - 1.0) < 1e-12
               and abs(surface.Plane().Location().Z()) < 1e-9]
    return [BRepAdaptor_Curve(TopoDS.Edge(e)) for e in sub_shapes(face, TopAbs_EDGE)]


# -- BREP ------------------------------------------------------------------------------------

def test_brep_files_hold_the_built_solids(built, breps):
    """One solid each, with the volume report.json gives for the built part (OCCT's, to
    1e-9; FreeCAD compares them with the STEP files' in tests/test_freecad_gui.py)."""
    report = json.loads((built / "report.json").read_text(encoding="utf-8"))
    for name, shape in breps.items():
        assert len(sub_shapes(shape, TopAbs_SOLID)) == 1
        assert _volume(shape) == pytest.approx(report["parts"][name]["volume_mm3"], rel=1e-9)
        assert (built / f"{name}.brep").read_bytes().startswith(b"\nCASCADE Topology V2")


# -- DXF -------------------------------------------------------------------------------------

def _dxf_loops(path: Path):
    document = ezdxf.readfile(path)
    auditor = document.audit()
    entities = list(document.modelspace())
    return document, auditor, entities


@pytest.mark.parametrize("name, circles", [("flexspline", 1), ("circular_spline", 1)])
def test_dxf_sections_pass_the_audit_and_hold_only_arcs_lines_and_circles(built, name, circles):
    document, auditor, entities = _dxf_loops(built / f"{name}_section.dxf")
    assert auditor.has_errors is False, [str(e) for e in auditor.errors]
    assert document.header["$INSUNITS"] == 4                       # mm
    kinds = {e.dxftype() for e in entities}
    assert kinds == {"ARC", "LINE", "CIRCLE"}
    assert sum(e.dxftype() == "CIRCLE" for e in entities) == circles
    teeth = [e for e in entities if e.dxf.layer == "TEETH"]
    assert len(teeth) == 8 * (160 if name == "flexspline" else 162)
    # Closed: every end point of the toothed loop is the start of exactly one entity.
    ends = []
    for e in teeth:
        if e.dxftype() == "LINE":
            ends.append((np.array(e.dxf.start)[:2], np.array(e.dxf.end)[:2]))
        else:
            ends.append(tuple(np.array(p)[:2] for p in (e.start_point, e.end_point)))
    starts = np.array([a for a, _ in ends] + [b for _, b in ends])
    # Each point appears twice (the end of one entity, the start or end of the next).
    distance = np.hypot(*(starts[:, None, :] - starts[None]).transpose(2, 0, 1))
    assert np.all(np.sum(distance < 1e-9, axis=1) == 2)


@pytest.mark.parametrize("name", ["flexspline", "circular_spline"])
def test_dxf_arcs_and_lines_are_the_built_sections_to_a_tenth_of_a_micron(built, breps, name):
    """Every DXF arc matches a circle edge of the solid's own section (its end face at z = 0:
    centre, radius, both end points) within 0.1 um, and every line a line edge; a DXF arc
    moved by 0.2 um matches none (negative control)."""
    _, _, entities = _dxf_loops(built / f"{name}_section.dxf")
    edges = _end_face_edges(breps[name])
    circles, lines = [], []
    for curve in edges:
        ends = [[curve.Value(t).X(), curve.Value(t).Y()]
                for t in (curve.FirstParameter(), curve.LastParameter())]
        if curve.GetType() == GeomAbs_CurveType.GeomAbs_Circle:
            c = curve.Circle()
            circles.append([c.Location().X(), c.Location().Y(), c.Radius(), *ends[0], *ends[1]])
        else:
            assert curve.GetType() == GeomAbs_CurveType.GeomAbs_Line
            lines.append([*ends[0], *ends[1]])
    circles, lines = np.array(circles), np.array(lines)
    assert len(edges) == len(entities)

    def ends_match(edge_ends: np.ndarray, ends: np.ndarray) -> np.ndarray:
        """Edges (rows of x0 y0 x1 y1) with both end points within 0.1 um of ``ends``,
        either way round."""
        same = np.hypot(*(edge_ends[:, :2] - ends[0]).T), np.hypot(*(edge_ends[:, 2:] - ends[1]).T)
        swap = np.hypot(*(edge_ends[:, :2] - ends[1]).T), np.hypot(*(edge_ends[:, 2:] - ends[0]).T)
        return (np.maximum(*same) < 0.1 * UM) | (np.maximum(*swap) < 0.1 * UM)

    def arc_matches(centre, radius, ends) -> bool:
        """An edge on the same circle (0.1 um) with the same end points (0.1 um); for a
        full circle (``ends`` None) the circle alone."""
        near = (np.hypot(*(circles[:, :2] - centre).T) + np.abs(circles[:, 2] - radius)
                < 0.1 * UM)
        return bool(near.any() if ends is None else (near & ends_match(circles[:, 3:], ends))
                    .any())

    for e in entities:
        if e.dxftype() == "LINE":
            assert ends_match(lines, np.array([e.dxf.start, e.dxf.end])[:, :2]).any()
            continue
        ends = (None if e.dxftype() == "CIRCLE"
                else np.array([e.start_point, e.end_point])[:, :2])
        assert arc_matches(np.array(e.dxf.center)[:2], e.dxf.radius, ends), e.dxftype()
    arc = next(e for e in entities if e.dxftype() == "ARC")
    shift = np.array([0.2 * UM, 0.0])
    ends = np.array([arc.start_point, arc.end_point])[:, :2] + shift
    assert not arc_matches(np.array(arc.dxf.center)[:2] + shift, arc.dxf.radius, ends)


# -- cs_flank_points.csv ---------------------------------------------------------------------

def test_flank_points_lie_on_the_solids_with_outward_unit_normals(built, breps):
    with (built / "cs_flank_points.csv").open(newline="") as handle:
        rows = list(csv.DictReader(handle))
    parts = {r["part"] for r in rows}
    assert parts == {"circular_spline", "flexspline"}
    for part in parts:
        mine = [r for r in rows if r["part"] == part]
        assert [r["segment"] for r in mine][0] == "concave_arc"
        assert {r["segment"] for r in mine} == {"concave_arc", "common_tangent", "convex_arc"}
        s = np.array([float(r["s_mm"]) for r in mine])
        assert np.all(np.diff(s) >= 0) and s[-1] > 0.3
        points = np.array([[float(r["x_mm"]), float(r["y_mm"])] for r in mine])
        normals = np.array([[float(r["normal_x"]), float(r["normal_y"])] for r in mine])
        np.testing.assert_allclose(np.hypot(*normals.T), 1.0, atol=1e-12)
        tolerance = {r["segment"]: float(r["tolerance_um"]) for r in mine}
        if part == "flexspline":
            assert set(tolerance.values()) == {0.0}
        else:
            assert 0 < tolerance["concave_arc"] < 1 and 0 < tolerance["convex_arc"] < 1
        # 1 um along the normal: outside the material; 1 um against it: inside (mid-face).
        solid = breps[part]
        for point, normal in zip(points[::12], normals[::12]):
            for sign, state in ((1.0, TopAbs_OUT), (-1.0, TopAbs_IN)):
                x, y = point + sign * UM * normal
                classifier = BRepClass3d_SolidClassifier(solid, gp_Pnt(x, y, 4.0), 1e-9)
                assert classifier.State() == state, (part, point, sign)


# -- assembly.step through OCCT's XCAF reader ------------------------------------------------

@pytest.mark.slow
def test_assembly_step_reads_with_names_colours_and_clean_solids(built):
    """OCCT 8's XCAF reader (with its shape healing, as FreeCAD's importer uses it: FreeCAD
    0.20 on OCCT 7.6 reads the same file in the default run) gets the named, coloured
    products back, and the deformed FS is one shell with annular end faces (issue 17: it came
    back as a filled disc with a zero-thickness void). 10 to 35 s: slow."""
    document = TDocStd_Document(TCollection_ExtendedString("MDTV-XCAF"))
    XCAFApp_Application.GetApplication_s().InitDocument(document)
    reader = STEPCAFControl_Reader()
    reader.SetNameMode(True)
    reader.SetColorMode(True)
    assert reader.ReadFile(str(built / "assembly.step")) == IFSelect_ReturnStatus.IFSelect_RetDone
    assert reader.Transfer(document)
    shapes = XCAFDoc_DocumentTool.ShapeTool_s(document.Main())
    found = {}

    def colour_of(label):
        colour = Quantity_Color()
        for kind in (XCAFDoc_ColorType.XCAFDoc_ColorGen, XCAFDoc_ColorType.XCAFDoc_ColorSurf):
            if XCAFDoc_ColorTool.GetColor_s(label, kind, colour):
                return tuple(round(v, 2) for v in
                             colour.Values(Quantity_TypeOfColor.Quantity_TOC_sRGB))
        return None

    def walk(parent=None):
        labels = Sequence_TDF_Label()
        if parent is None:
            shapes.GetFreeShapes(labels)
        else:
            XCAFDoc_ShapeTool.GetComponents_s(parent, labels)
        for i in range(1, labels.Length() + 1):
            label = referred = labels.Value(i)
            if XCAFDoc_ShapeTool.IsReference_s(label):
                referred = TDF_Label()
                XCAFDoc_ShapeTool.GetReferredShape_s(label, referred)
            if XCAFDoc_ShapeTool.IsAssembly_s(referred):
                walk(referred)
                continue
            name = TDataStd_Name()
            assert referred.FindAttribute(TDataStd_Name.GetID_s(), name)
            found[name.Get().ToExtString()] = (colour_of(label) or colour_of(referred),
                                               XCAFDoc_ShapeTool.GetShape_s(referred))

    walk()
    assert set(found) == {"circular_spline", "flexspline_deformed"}
    assert found["circular_spline"][0] == (0.6, 0.6, 0.65)
    assert found["flexspline_deformed"][0] == (0.2, 0.5, 0.9)
    for name, (_, shape) in found.items():
        (solid,) = sub_shapes(shape, TopAbs_SOLID)
        topology = solid_topology(solid)
        assert topology_problems(topology, 2) == [], name
        assert topology.end_face_wires == ((2,), (2,))
        assert topology.smallest_face_area > 1e-6
