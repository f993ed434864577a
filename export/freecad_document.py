"""FreeCAD documents (``.FCStd``) written without FreeCAD.

An FCStd file is a zip archive, as FreeCAD 0.20 writes and reads it (src/App/Document.cpp,
src/Base/Reader.cpp, src/Mod/Part/App/PropertyTopoShape.cpp, src/Gui/Document.cpp):

* ``Document.xml`` first: the objects (``<Objects>``: type and name of each) and then their
  properties (``<ObjectData>``). A ``Part::Feature`` holds its shape as
  ``<Part file="NAME.brp"/>``, an OCCT BREP text file in the archive; an
  ``App::DocumentObjectGroup`` lists its members in ``Group``; an ``App::Link`` shows another
  object (``LinkedObject``) at its own ``Placement``.
* the BREP files, in the order their properties appear in Document.xml: FreeCAD reads the
  archive once, front to back, and hands each entry to the property that asked for it;
* ``GuiDocument.xml``: one view provider per object with its ``ShapeColor``,
  ``DiffuseColor`` (a file: a little-endian uint32 count, then one packed colour per entry),
  ``Visibility`` and ``DisplayMode``, and the camera;
* the colour files, in the order of GuiDocument.xml.

A packed colour is ``r << 24 | g << 16 | b << 8 | a`` with 8 bits each, ``a`` the
transparency (0: opaque). Lengths are mm: FreeCAD's internal unit, and the unit of the BREP
coordinates. Entries carry a fixed time stamp, so one document gives the same bytes.
"""

from __future__ import annotations

import math
import struct
import zipfile
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import escape, quoteattr

from OCP.Bnd import Bnd_Box
from OCP.BRepBndLib import BRepBndLib

from .cad_files import brep_bytes

__all__ = ["FreeCADObject", "FreeCADGroup", "write_fcstd", "packed_colour"]

#: The zip time stamp of every entry (the earliest a zip can hold).
_STAMP = (1980, 1, 1, 0, 0, 0)
#: The display modes of a Part view provider, in FreeCAD's order.
_DISPLAY_MODES = ("Flat Lines", "Shaded", "Wireframe", "Points")
#: How finely FreeCAD draws the shapes: ``Deviation`` in % of the mean bounding-box edge
#: (0.01: 3.5 um on the reference gear; FreeCAD's default 0.2 draws each 0.6 mm flank arc
#: as one chord) and ``AngularDeflection`` (deg, default 28.65).
_DEVIATION = 0.01
_ANGULAR_DEFLECTION_DEG = 5.0
#: FreeCAD's isometric view: the camera orientation as a quaternion (x, y, z, w).
_ISOMETRIC = (0.424708, 0.17592, 0.339851, 0.820473)


@dataclass(frozen=True)
class FreeCADObject:
    """One object of the document.

    Attributes
    ----------
    name : str
        FreeCAD's internal name: letters, digits and ``_``, not starting with a digit.
    label : str
        The name the tree shows.
    shape : build123d shape or TopoDS_Shape, optional
        A ``Part::Feature`` with this shape; None for a link.
    link : str, optional
        Name of the object this ``App::Link`` shows, turned by ``turn``.
    turn : float
        Rotation of a link about +Z (rad).
    colour : tuple of 3 float
        sRGB in 0..1 (faces); links show their object's colour.
    line_colour : tuple of 3 float
        sRGB of the edges.
    visible : bool
    display_mode : str
        One of "Flat Lines" (faces and edges), "Shaded", "Wireframe", "Points".
    """

    name: str
    label: str
    shape: object | None = None
    link: str | None = None
    turn: float = 0.0
    colour: tuple[float, float, float] = (0.8, 0.8, 0.8)
    line_colour: tuple[float, float, float] = (0.1, 0.1, 0.1)
    visible: bool = True
    display_mode: str = "Flat Lines"

    def __post_init__(self) -> None:
        _check_name(self.name)
        if (self.shape is None) == (self.link is None):
            raise ValueError(f"FreeCAD object {self.name!r}: give a shape or a link, not both")
        if self.display_mode not in _DISPLAY_MODES:
            raise ValueError(f"FreeCAD object {self.name!r}: display mode "
                             f"{self.display_mode!r} is not one of {_DISPLAY_MODES}")


@dataclass(frozen=True)
class FreeCADGroup:
    """A folder of the tree (``App::DocumentObjectGroup``) holding ``members`` (names)."""

    name: str
    label: str
    members: tuple[str, ...]
    visible: bool = True

    def __post_init__(self) -> None:
        _check_name(self.name)


def _check_name(name: str) -> None:
    if not (name.replace("_", "a").isalnum() and name[:1].isalpha() and name.isascii()):
        raise ValueError(f"FreeCAD object name {name!r}: letters, digits and _ only, "
                         "starting with a letter")


def packed_colour(rgb: tuple[float, float, float], transparency: float = 0.0) -> int:
    """FreeCAD's packed colour of sRGB ``rgb`` in 0..1.

    >>> hex(packed_colour((1.0, 0.0, 0.0)))
    '0xff000000'
    """
    channels = [*rgb, transparency]
    return sum(int(round(min(max(c, 0.0), 1.0) * 255)) << shift
               for c, shift in zip(channels, (24, 16, 8, 0)))


def _prop(name: str, kind: str, body: str) -> str:
    return (f'<Property name="{name}" type="{kind}">\n{body}\n</Property>')


def _string(name: str, value: str) -> str:
    return _prop(name, "App::PropertyString", f"<String value={quoteattr(value)}/>")


def _bool(name: str, value: bool) -> str:
    return _prop(name, "App::PropertyBool", f'<Bool value="{str(value).lower()}"/>')


def _placement(name: str, turn: float) -> str:
    # Both forms FreeCAD writes: the quaternion and, read first, the axis and angle.
    q2, q3 = math.sin(turn / 2), math.cos(turn / 2)
    return _prop(name, "App::PropertyPlacement",
                 f'<PropertyPlacement Px="0" Py="0" Pz="0" Q0="0" Q1="0" Q2="{q2!r}" '
                 f'Q3="{q3!r}" A="{turn!r}" Ox="0" Oy="0" Oz="1"/>')


def _properties(items: list[str]) -> str:
    return f'<Properties Count="{len(items)}">\n' + "\n".join(items) + "\n</Properties>"


def _object_data(item, brep_file: str | None) -> str:
    if isinstance(item, FreeCADGroup):
        links = "".join(f"\n<Link value={quoteattr(m)}/>" for m in item.members)
        props = [_prop("Group", "App::PropertyLinkList",
                       f'<LinkList count="{len(item.members)}">{links}\n</LinkList>'),
                 _string("Label", item.label), _bool("Visibility", item.visible)]
        extension = "App::GroupExtension", "GroupExtension"
    elif item.link is not None:
        props = [_string("Label", item.label),
                 _prop("LinkedObject", "App::PropertyXLink",
                       f'<XLink file="" stamp="" name={quoteattr(item.link)}/>'),
                 _placement("LinkPlacement", item.turn), _placement("Placement", item.turn),
                 _bool("Visibility", item.visible)]
        extension = "App::LinkExtension", "LinkExtension"
    else:
        props = [_string("Label", item.label), _placement("Placement", 0.0),
                 _prop("Shape", "Part::PropertyPartShape", f'<Part file="{brep_file}"/>'),
                 _bool("Visibility", item.visible)]
        extension = None
    head = f"<Object name={quoteattr(item.name)}"
    if extension is None:
        return f"{head}>\n{_properties(props)}\n</Object>"
    return (f'{head} Extensions="True">\n<Extensions Count="1">\n<Extension '
            f'type="{extension[0]}" name="{extension[1]}">\n</Extension>\n</Extensions>\n'
            f"{_properties(props)}\n</Object>")


def _object_type(item) -> str:
    if isinstance(item, FreeCADGroup):
        return "App::DocumentObjectGroup"
    return "App::Link" if item.link is not None else "Part::Feature"


def _material(rgb: tuple[float, float, float]) -> str:
    return _prop("ShapeMaterial", "App::PropertyMaterial",
                 f'<PropertyMaterial ambientColor="{packed_colour((0.2, 0.2, 0.2))}" '
                 f'diffuseColor="{packed_colour(rgb)}" specularColor="0" emissiveColor="0" '
                 'shininess="0.2" transparency="0"/>')


def _view_provider(item, colour_file: str | None) -> str:
    props = []
    if colour_file is not None:
        mode = _DISPLAY_MODES.index(item.display_mode)
        props = [_prop("AngularDeflection", "App::PropertyAngle",
                       f'<Float value="{_ANGULAR_DEFLECTION_DEG!r}"/>'),
                 _prop("Deviation", "App::PropertyFloatConstraint",
                       f'<Float value="{_DEVIATION!r}"/>'),
                 _prop("DiffuseColor", "App::PropertyColorList",
                       f'<ColorList file="{colour_file}"/>'),
                 _prop("DisplayMode", "App::PropertyEnumeration", f'<Integer value="{mode}"/>'),
                 _prop("LineColor", "App::PropertyColor",
                       f'<PropertyColor value="{packed_colour(item.line_colour)}"/>'),
                 _prop("ShapeColor", "App::PropertyColor",
                       f'<PropertyColor value="{packed_colour(item.colour)}"/>'),
                 _material(item.colour)]
    props.append(_bool("Visibility", item.visible))
    return (f'<ViewProvider name={quoteattr(item.name)} expanded="0">\n{_properties(props)}\n'
            "</ViewProvider>")


def _camera(shapes) -> str:
    """An isometric orthographic camera that shows the bounding box of ``shapes``."""
    box = Bnd_Box()
    for shape in shapes:
        BRepBndLib.Add_s(getattr(shape, "wrapped", shape), box, False)
    low = (box.GetXMin(), box.GetYMin(), box.GetZMin())
    high = (box.GetXMax(), box.GetYMax(), box.GetZMax())
    centre = [(a + b) / 2 for a, b in zip(low, high)]
    radius = 0.5 * math.dist(low, high)
    x, y, z, w = _ISOMETRIC
    # The camera looks along its -Z axis: that axis turned by the quaternion.
    view = (-2 * (x * z + w * y), -2 * (y * z - w * x), -(1 - 2 * (x * x + y * y)))
    distance = 4 * radius
    position = [c - distance * v for c, v in zip(centre, view)]
    angle = 2 * math.acos(w)
    axis = [v / math.sin(angle / 2) for v in (x, y, z)]
    settings = ("OrthographicCamera {\n  viewportMapping ADJUST_CAMERA\n"
                f"  position {position[0]!r} {position[1]!r} {position[2]!r}\n"
                f"  orientation {axis[0]!r} {axis[1]!r} {axis[2]!r}  {angle!r}\n"
                f"  aspectRatio 1\n  focalDistance {distance!r}\n  height {2.2 * radius!r}\n"
                "\n}\n")
    return f"<Camera settings={quoteattr(settings, {chr(10): '&#10;'})}/>"


def write_fcstd(path: str | Path, objects: list[FreeCADObject],
                groups: list[FreeCADGroup] = (), label: str = "assembly",
                comment: str = "") -> Path:
    """Write a FreeCAD document of ``objects`` and ``groups`` (the tree shows every object
    at the top that no group holds) to ``path``.

    Raises
    ------
    ValueError
        When two items share a name, or a link or a group names an object that is not there.
    OSError
        When the file cannot be written.
    """
    items = [*objects, *groups]
    names = [item.name for item in items]
    if len(set(names)) != len(names):
        raise ValueError(f"FreeCAD document {label!r}: object names repeat: {names}")
    wanted = {o.link for o in objects if o.link} | {m for g in groups for m in g.members}
    if wanted - set(names):
        raise ValueError(f"FreeCAD document {label!r}: no object named "
                         f"{sorted(wanted - set(names))}")
    shaped = [o for o in objects if o.shape is not None]
    brep = {o.name: f"PartShape{i or ''}.brp" for i, o in enumerate(shaped)}
    colours = {o.name: f"DiffuseColor{i or ''}" for i, o in enumerate(shaped)}
    listing = "\n".join(f'<Object type="{_object_type(item)}" name={quoteattr(item.name)} '
                        f'id="{k}"/>' for k, item in enumerate(items, 1))
    document = (
        "<?xml version='1.0' encoding='utf-8'?>\n"
        f"<!--\n FreeCAD Document, written by strainwave: {escape(label)}\n-->\n"
        '<Document SchemaVersion="4" ProgramVersion="0.20R" FileVersion="1">\n'
        + _properties([_string("Comment", comment), _string("CreatedBy", "strainwave"),
                       _string("Label", label)])
        + f'\n<Objects Count="{len(items)}">\n{listing}\n</Objects>\n'
        f'<ObjectData Count="{len(items)}">\n'
        + "\n".join(_object_data(item, brep.get(item.name)) for item in items)
        + "\n</ObjectData>\n</Document>\n")
    gui = ("<?xml version='1.0' encoding='utf-8'?>\n"
           '<Document SchemaVersion="1">\n'
           f'<ViewProviderData Count="{len(items)}">\n'
           + "\n".join(_view_provider(item, colours.get(item.name)) for item in items)
           + "\n</ViewProviderData>\n"
           + _camera([o.shape for o in shaped if o.visible] or [o.shape for o in shaped])
           + "\n</Document>\n")
    path = Path(path)
    with zipfile.ZipFile(path, "w") as zf:
        def add(name: str, data: bytes) -> None:
            # Level 1: the BREP text shrinks 4 times (level 6: 5 times, in 4 times as long).
            zf.writestr(zipfile.ZipInfo(name, _STAMP), data, zipfile.ZIP_DEFLATED, 1)

        add("Document.xml", document.encode("utf-8"))
        for item in shaped:
            add(brep[item.name], brep_bytes(item.shape))
        add("GuiDocument.xml", gui.encode("utf-8"))
        for item in shaped:
            add(colours[item.name], struct.pack("<II", 1, packed_colour(item.colour)))
    return path
