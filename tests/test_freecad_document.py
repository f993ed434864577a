"""assembly.FCStd's writer on small shapes: the archive as FreeCAD 0.20 reads it (entry order,
Document.xml, GuiDocument.xml, packed colours, BREP entries OCCT reads back). That FreeCAD
itself opens the build's document is tests/test_freecad_gui.py."""

from __future__ import annotations

import io
import math
import struct
import zipfile
from xml.etree import ElementTree

import pytest
from build123d import Box, Cylinder, Solid
from OCP.BRep import BRep_Builder
from OCP.BRepTools import BRepTools
from OCP.TopoDS import TopoDS_Shape

from strainwave.export.freecad_document import (FreeCADGroup, FreeCADObject, packed_colour,
                                                write_fcstd)


def _document(tmp_path, name="doc.FCStd"):
    objects = [FreeCADObject("ring", "circular_spline", shape=Cylinder(5, 2),
                             colour=(0.6, 0.6, 0.65)),
               FreeCADObject("tooth", "overlap_1", shape=Box(1, 2, 3), colour=(1.0, 0.0, 0.0),
                             line_colour=(1.0, 0.0, 0.0), display_mode="Shaded"),
               FreeCADObject("step_1", "ring at 30 deg", link="ring", turn=math.radians(30),
                             visible=False)]
    groups = [FreeCADGroup("steps", "steps (hidden)", ("step_1",), visible=False)]
    return write_fcstd(tmp_path / name, objects, groups, label="test", comment="a test")


def _properties(element) -> dict:
    return {p.get("name"): p for p in element.iter("Property")}


def test_archive_entries_come_in_the_order_freecad_reads_them(tmp_path):
    path = _document(tmp_path)
    with zipfile.ZipFile(path) as archive:
        names = archive.namelist()
        assert names == ["Document.xml", "PartShape.brp", "PartShape1.brp", "GuiDocument.xml",
                         "DiffuseColor", "DiffuseColor1"]
        document = ElementTree.fromstring(archive.read("Document.xml"))
        gui = ElementTree.fromstring(archive.read("GuiDocument.xml"))
        colours = [archive.read(n) for n in ("DiffuseColor", "DiffuseColor1")]
        shapes = [archive.read(n) for n in ("PartShape.brp", "PartShape1.brp")]
    # Objects, in order, with the types FreeCAD makes of them.
    listed = [(o.get("name"), o.get("type")) for o in document.find("Objects")]
    assert listed == [("ring", "Part::Feature"), ("tooth", "Part::Feature"),
                      ("step_1", "App::Link"), ("steps", "App::DocumentObjectGroup")]
    data = {o.get("name"): o for o in document.find("ObjectData")}
    # Each shape property names its BREP entry, in the archive's order.
    files = [_properties(data[n])["Shape"].find("Part").get("file") for n in ("ring", "tooth")]
    assert files == ["PartShape.brp", "PartShape1.brp"]
    link = _properties(data["step_1"])
    assert link["LinkedObject"].find("XLink").get("name") == "ring"
    placement = link["Placement"].find("PropertyPlacement")
    assert float(placement.get("A")) == pytest.approx(math.radians(30))
    assert float(placement.get("Q2")) == pytest.approx(math.sin(math.radians(15)))
    assert link["Visibility"].find("Bool").get("value") == "false"
    group = _properties(data["steps"])["Group"].find("LinkList")
    assert [m.get("value") for m in group] == ["step_1"]
    # The view providers: colours packed as FreeCAD does, the colour files in order.
    views = {v.get("name"): _properties(v) for v in gui.iter("ViewProvider")}
    assert views["tooth"]["ShapeColor"].find("PropertyColor").get("value") == str(0xFF000000)
    assert views["tooth"]["DisplayMode"].find("Integer").get("value") == "1"     # Shaded
    assert [views[n]["DiffuseColor"].find("ColorList").get("file")
            for n in ("ring", "tooth")] == ["DiffuseColor", "DiffuseColor1"]
    assert colours[0] == struct.pack("<II", 1, packed_colour((0.6, 0.6, 0.65)))
    assert colours[1] == struct.pack("<II", 1, 0xFF000000)
    assert gui.find("Camera").get("settings").startswith("OrthographicCamera {")
    # Every BREP entry is a shape OCCT reads back, with its volume.
    volumes = []
    for text in shapes:
        shape = TopoDS_Shape()
        BRepTools.Read_s(shape, io.BytesIO(text), BRep_Builder())
        volumes.append(Solid(shape).volume)
    assert volumes == pytest.approx([math.pi * 25 * 2, 6.0], rel=1e-9)


def test_packed_colours():
    assert packed_colour((0.8, 0.8, 0.8)) == 0xCCCCCC00          # FreeCAD's default grey
    assert packed_colour((1.0, 0.0, 0.0), transparency=0.5) == 0xFF000080
    assert packed_colour((2.0, -1.0, 0.0)) == 0xFF000000          # clipped to 0..1


def test_one_document_gives_the_same_bytes(tmp_path):
    assert _document(tmp_path, "a.FCStd").read_bytes() == _document(tmp_path,
                                                                    "b.FCStd").read_bytes()


@pytest.mark.parametrize("kwargs, message", [
    ({"name": "2nd", "label": "x", "shape": Box(1, 1, 1)}, "starting with a letter"),
    ({"name": "a-b", "label": "x", "shape": Box(1, 1, 1)}, "letters, digits and _"),
    ({"name": "a", "label": "x"}, "give a shape or a link"),
    ({"name": "a", "label": "x", "shape": Box(1, 1, 1), "display_mode": "Flat"},
     "not one of"),
])
def test_bad_objects_are_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        FreeCADObject(**kwargs)


def test_a_link_to_nothing_or_a_repeated_name_is_refused(tmp_path):
    box = FreeCADObject("box", "box", shape=Box(1, 1, 1))
    with pytest.raises(ValueError, match="no object named"):
        write_fcstd(tmp_path / "x.FCStd", [box, FreeCADObject("l", "l", link="ghost")])
    with pytest.raises(ValueError, match="names repeat"):
        write_fcstd(tmp_path / "x.FCStd", [box, box])
    with pytest.raises(ValueError, match="no object named"):
        write_fcstd(tmp_path / "x.FCStd", [box], [FreeCADGroup("g", "g", ("ghost",))])
