"""Run inside the FreeCAD GUI (tests/freecad_gui.py starts it): open files as a user does and
write what FreeCAD shows as JSON. FreeCAD's own Python, standard library and FreeCAD only.

The job (JSON, path in $SW_FREECAD_JOB) is a list of tasks, done in order in this one session:

* ``{"kind": "document", "path": P, "shots": [...]}``: File > Open of an FCStd file under the
  preferences the session started with;
* ``{"kind": "step", "path": P, "compound_merge": false, "shots": [...]}``: File > Import of a
  STEP file (ImportGui.insert into a new document) with "Enable STEP compound merge" set as
  given (Mod/Import/hSTEP ReadShapeCompoundMode);
* ``{"kind": "shape", "path": P}``: Part.read of a BREP or STEP file.

``"validity": true`` on a document or step task also runs BRepCheck on every solid (always on
a shape task).

A shot is ``{"png": PATH, "width": W, "height": H, "view": "isometric" | "top",
"focus": LABEL-PREFIX or null, "span_mm": S, "hide": [LABEL-PREFIX, ...]}``: the 3D view
fitted to everything, or, with a focus, looking down on the first object whose label starts
with it, S mm across; the objects named in ``hide`` hidden for this shot (as a user hides
them with Space).

For every object: name, label, type, visibility, its view's colours and display mode, and for
shapes the volume, validity and per solid the shells, the smallest face area and the wire
counts of the planar faces at the lowest and highest z (issue 17's rules, seen by FreeCAD).
The script always ends with os._exit (FreeCAD would otherwise stay open).
"""

import json
import math
import os
import time
import traceback


def _topology(shape, validity=True):
    """Per solid: shells, faces, smallest face, end-face wires, volume and (when asked:
    BRepCheck takes 2 s on the deformed FS) validity."""
    solids = []
    for solid in shape.Solids:
        faces = solid.Faces
        planes = []                                     # (z, wires) of planes normal to z
        for face in faces:
            surface = face.Surface
            if surface.TypeId == "Part::GeomPlane" and abs(abs(surface.Axis.z) - 1.0) < 1e-9:
                planes.append((surface.Position.z, len(face.Wires)))
        levels = [z for z, _ in planes] or [0.0]
        solids.append({
            "shells": len(solid.Shells), "faces": len(faces),
            "smallest_face_area": min(face.Area for face in faces),
            "end_face_wires": [[w for z, w in planes if abs(z - level) < 1e-7]
                               for level in (min(levels), max(levels))],
            "volume": solid.Volume, "valid": solid.isValid() if validity else None})
    return solids


def _describe(doc, validity):
    objects = []
    for obj in doc.Objects:
        entry = {"name": obj.Name, "label": obj.Label, "type": obj.TypeId}
        view = obj.ViewObject
        if view is not None:
            entry["visible"] = bool(view.Visibility)
            for prop in ("ShapeColor", "LineColor", "DisplayMode"):
                if hasattr(view, prop):
                    value = getattr(view, prop)
                    entry[prop] = list(value) if isinstance(value, tuple) else value
            if hasattr(view, "DiffuseColor"):
                entry["DiffuseColor"] = sorted({tuple(round(c, 4) for c in colour[:3])
                                                for colour in view.DiffuseColor})
        if obj.TypeId == "App::Link":
            entry["linked"] = obj.LinkedObject.Name if obj.LinkedObject else None
            entry["turn_deg"] = math.degrees(obj.Placement.Rotation.Angle) * (
                1 if obj.Placement.Rotation.Axis.z >= 0 else -1)
        if hasattr(obj, "Group"):
            entry["group"] = [member.Name for member in obj.Group]
        # A link's Shape is a transformed copy of its object's: not asked for.
        shape = getattr(obj, "Shape", None) if obj.TypeId == "Part::Feature" else None
        if shape is not None and not shape.isNull():
            entry["solids"] = _topology(shape, validity)
        objects.append(entry)
    return objects


def _process():
    from PySide2 import QtWidgets

    for _ in range(10):
        QtWidgets.QApplication.processEvents()


def _shot(doc, spec):
    import FreeCADGui as Gui

    gui_doc = Gui.getDocument(doc.Name)
    Gui.ActiveDocument = gui_doc
    view = gui_doc.ActiveView
    _process()
    if spec.get("view", "isometric") == "top":
        view.viewTop()
    else:
        view.viewIsometric()
    view.fitAll()
    hidden = [o for o in doc.Objects if o.ViewObject is not None
              and any(o.Label.startswith(prefix) for prefix in spec.get("hide", []))]
    # A STEP import shows its parts through an App::LinkGroup: hide them there too.
    groups = [o for o in doc.Objects if o.TypeId == "App::LinkGroup"]
    for obj in hidden:
        obj.ViewObject.Visibility = False
        for group in groups:
            if obj in group.ElementList:
                group.setElementVisible(obj.Name, False)
    focus = spec.get("focus")
    if focus:
        target = next(o for o in doc.Objects if o.Label.startswith(focus))
        box = target.Shape.BoundBox
        camera = view.getCameraNode()
        camera.position.setValue(box.Center.x, box.Center.y, box.ZMax + 50.0)
        camera.height.setValue(float(spec.get("span_mm", 1.0)))
    _process()
    view.saveImage(spec["png"], int(spec["width"]), int(spec["height"]), "White")
    for obj in hidden:
        obj.ViewObject.Visibility = True
        for group in groups:
            if obj in group.ElementList:
                group.setElementVisible(obj.Name, True)
    return spec["png"]


def _run(job):
    import FreeCAD as App

    results = []
    for task in job:
        kind, path = task["kind"], task["path"]
        entry = {"kind": kind, "path": path}
        started = time.perf_counter()
        try:
            if kind == "shape":
                import Part

                shape = Part.read(path)
                solids = _topology(shape)
                entry.update(valid=all(s["valid"] for s in solids), volume=shape.Volume,
                             solids=solids)
            else:
                if kind == "document":
                    doc = App.openDocument(path)
                else:
                    import ImportGui

                    App.ParamGet("User parameter:BaseApp/Preferences/Mod/Import/hSTEP").SetBool(
                        "ReadShapeCompoundMode", bool(task.get("compound_merge", True)))
                    doc = App.newDocument("step_import")
                    ImportGui.insert(path, doc.Name)
                    doc.recompute()
                _process()
                entry["open_seconds"] = time.perf_counter() - started
                entry["objects"] = _describe(doc, bool(task.get("validity", False)))
                entry["describe_seconds"] = time.perf_counter() - started
                entry["shots"] = [_shot(doc, spec) for spec in task.get("shots", [])]
                App.closeDocument(doc.Name)
        except Exception:
            entry["error"] = traceback.format_exc()
        entry["seconds"] = time.perf_counter() - started
        results.append(entry)
    return results


def main():
    with open(os.environ["SW_FREECAD_JOB"], encoding="utf-8") as handle:
        job = json.load(handle)
    try:
        result = {"tasks": _run(job)}
    except Exception:
        result = {"error": traceback.format_exc()}
    with open(os.environ["SW_FREECAD_RESULT"], "w", encoding="utf-8") as handle:
        json.dump(result, handle)


try:
    main()
finally:
    os._exit(0)
