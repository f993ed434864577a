"""STEP and STL files of the solids.

* STEP: AP214 (``AP214IS``), millimetres, one named product per file (the part's label, e.g.
  ``flexspline``), written through an XCAF document so the name reaches the PRODUCT entity.
* STL: binary, the triangles of :func:`strainwave.cad.meshing.mesh_part` (an *absolute*
  chordal deviation in mm and an angular deviation in rad), the ones the 3D interference
  check intersects.

Both write to the path given; :mod:`strainwave.export.commands.build` makes the whole set
atomic by writing into a temporary folder first.
"""

from __future__ import annotations

from pathlib import Path

from OCP.APIHeaderSection import APIHeaderSection_MakeHeader
from OCP.IFSelect import IFSelect_ReturnStatus
from OCP.Interface import Interface_Static
from OCP.Message import Message, Message_Gravity
from OCP.StlAPI import StlAPI_Writer
from OCP.STEPCAFControl import STEPCAFControl_Controller, STEPCAFControl_Writer
from OCP.STEPControl import STEPControl_Controller, STEPControl_StepModelType
from OCP.TCollection import TCollection_ExtendedString, TCollection_HAsciiString
from OCP.TDataStd import TDataStd_Name
from OCP.TDocStd import TDocStd_Document
from OCP.XCAFApp import XCAFApp_Application
from OCP.Quantity import Quantity_Color, Quantity_TypeOfColor
from OCP.XCAFDoc import XCAFDoc_ColorType, XCAFDoc_DocumentTool
from OCP.XSControl import XSControl_WorkSession

from strainwave.cad.meshing import MeshedSolid

__all__ = ["write_step", "write_assembly_step", "write_stl", "STEP_SCHEMA"]

#: The STEP application protocol written (OCCT's name for AP214 IS).
STEP_SCHEMA = "AP214IS"


def write_step(shape, path: str | Path, name: str) -> Path:
    """Write ``shape`` (a build123d shape or a TopoDS_Shape) as an AP214 STEP file in mm
    whose single product is called ``name``.

    Raises
    ------
    OSError
        When OCCT cannot write the file.
    """
    return _write_xcaf([(shape, name, None)], path, name)


def write_assembly_step(parts: list[tuple[object, str, tuple[float, float, float]]],
                        path: str | Path, name: str) -> Path:
    """Write several shapes into one AP214 STEP file (mm), each a named, coloured product
    (colour as sRGB in 0..1), e.g. the assembled drive for a visual check in FreeCAD."""
    return _write_xcaf(parts, path, name)


def _write_xcaf(parts, path: str | Path, name: str) -> Path:
    path = Path(path)
    document = TDocStd_Document(TCollection_ExtendedString("MDTV-XCAF"))
    XCAFApp_Application.GetApplication_s().InitDocument(document)
    XCAFDoc_DocumentTool.SetLengthUnit_s(document, 0.001)   # document length unit: mm
    shapes = XCAFDoc_DocumentTool.ShapeTool_s(document.Main())
    colours = XCAFDoc_DocumentTool.ColorTool_s(document.Main())
    coloured = False
    for shape, label_name, rgb in parts:
        label = shapes.AddShape(getattr(shape, "wrapped", shape), False)
        TDataStd_Name.Set_s(label, TCollection_ExtendedString(label_name))
        if rgb is not None:
            # sRGB: the values the user gives are the ones a viewer shows (and STEP stores).
            colours.SetColor(label, Quantity_Color(*rgb, Quantity_TypeOfColor.Quantity_TOC_sRGB),
                             XCAFDoc_ColorType.XCAFDoc_ColorGen)
            coloured = True

    # Only failures on the console: OCCT prints transfer statistics otherwise.
    for printer in Message.DefaultMessenger_s().Printers():
        printer.SetTraceLevel(Message_Gravity.Message_Fail)
    STEPControl_Controller.Init_s()
    STEPCAFControl_Controller.Init_s()
    Interface_Static.SetCVal_s("write.step.schema", STEP_SCHEMA)
    Interface_Static.SetCVal_s("write.step.unit", "MM")
    Interface_Static.SetIVal_s("write.surfacecurve.mode", 1)
    writer = STEPCAFControl_Writer(XSControl_WorkSession(), False)
    writer.SetNameMode(True)
    writer.SetColorMode(coloured)
    writer.SetLayerMode(False)
    if not writer.Transfer(document, STEPControl_StepModelType.STEPControl_AsIs):
        raise OSError(f"OCCT could not translate {name!r} to STEP")
    header = APIHeaderSection_MakeHeader(writer.Writer().Model())
    if header.IsDone():
        header.SetName(TCollection_HAsciiString(name))
        header.SetOriginatingSystem(TCollection_HAsciiString("strainwave"))
    if writer.Write(str(path)) != IFSelect_ReturnStatus.IFSelect_RetDone:
        raise OSError(f"OCCT could not write {str(path)!r}")
    return path


def write_stl(meshed: MeshedSolid, path: str | Path) -> Path:
    """Write the triangles of ``meshed`` (:func:`~strainwave.cad.meshing.mesh_part`: an
    absolute chordal and an angular tolerance) as a binary STL.

    OCCT meshes shared edges once for both faces, so the facets of a valid solid meet
    vertex to vertex: the STL is watertight.

    Raises
    ------
    OSError
        When the file cannot be written.
    """
    path = Path(path)
    writer = StlAPI_Writer()
    writer.ASCIIMode = False
    if not writer.Write(meshed.shape, str(path)):
        raise OSError(f"OCCT could not write {str(path)!r}")
    return path
