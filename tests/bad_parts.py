"""Bad part files for the verify tests, made cheaply from the good ones: edited where that
is possible (an STL scaled, a STEP truncated, two solids in one STEP, one FS tooth cut away)
and built only where it is not (a CS with its flank offset, an FS of another design); and
the helpers both verify test modules use (the design's figures, the checks of one STEP)."""

from __future__ import annotations

import json
import os
from pathlib import Path

from strainwave.cad.flank import active_cs_flank
from strainwave.cad.layout import drive_layout
from strainwave.cad.params import CircularSplineParams, FlexsplineParams
from strainwave.export.design import load_design
from strainwave.export.file_checks import design_figures, step_checks
from strainwave.export.verify import ASSEMBLY_FILE, REQUIRED_FILES
from strainwave.profiles import REFERENCE_GEAR

GEAR = REFERENCE_GEAR


def reference_figures():
    """(design, layout, DesignFigures) of the reference design, as verify makes them."""
    design = load_design()
    layout = drive_layout(design.gear, active_cs_flank(design.gear, design.solver),
                          design.flexspline, design.circular_spline)
    return design, layout, design_figures(design, layout)


def checks_of(part: str, step, expected) -> tuple[dict, object]:
    """The STEP checks of one file (a path or a StepPart) by name (the text after the file
    name), and its section; the design's default [verify] tolerances."""
    from strainwave.cad.part_files import read_step

    found: list = []
    figures: dict = {}
    step = read_step(step) if isinstance(step, Path) else step
    cut = step_checks(part, step, expected, load_design().verify, found, figures)
    # Whatever the file, --json can print it (no inf, no NaN).
    json.dumps([c.as_dict() for c in found] + [figures], allow_nan=False)
    return {c.name.split(": ", 1)[1]: c for c in found}, cut


def failed(checks: dict) -> set[str]:
    return {name for name, c in checks.items() if not c.passed}


def in_memory_part(path: Path, *solids):
    """A StepPart of solids in memory, as reading a file of them in mm would give it (each
    checked by BRepCheck): the checks without writing and reading the file back."""
    from OCP.BRepCheck import BRepCheck_Analyzer

    from strainwave.cad.part_files import StepPart, solid_volume

    return StepPart(path=path, solids=tuple(solids),
                    valid=tuple(bool(BRepCheck_Analyzer(s).IsValid()) for s in solids),
                    volumes=tuple(solid_volume(s) for s in solids),
                    length_units=("millimetre",))


def offset_circular_spline(offset: float = -0.005):
    """The reference CS solid built with circular_spline.flank_offset = offset (mm)."""
    from strainwave.cad.solids import build_circular_spline

    layout = drive_layout(GEAR, active_cs_flank(GEAR), FlexsplineParams(),
                          CircularSplineParams(flank_offset=offset))
    return build_circular_spline(layout).solid.wrapped


def write_offset_circular_spline(path: Path, offset: float = -0.005) -> Path:
    """The reference CS built with circular_spline.flank_offset = offset (mm), as a file."""
    from strainwave.export.cad_files import write_step

    return write_step(offset_circular_spline(offset), path, "circular_spline")


def write_other_flexspline(path: Path, module: float = 0.32) -> Path:
    """The flexspline of another design: the reference gear with another module (as a bare
    toothed ring, the cheapest to build: the checks measure the teeth)."""
    from strainwave.cad.solids import build_flexspline
    from strainwave.export.cad_files import write_step

    gear = load_design(overrides=[f"gear.module={module}"]).gear
    dims = FlexsplineParams(shape="ring").resolve(gear)
    return write_step(build_flexspline(gear, dims).solid, path, "flexspline")


def without_tooth_zero(solid):
    """The good flexspline solid with FS tooth 0 (on +Y) cut away 10 um above the root
    circle: 159 teeth."""
    from build123d import Box, Pos
    from OCP.BRepAlgoAPI import BRepAlgoAPI_Cut

    root = GEAR.neutral_radius + GEAR.tooth.root_distance
    box = Pos(0.0, root + 0.01 + 0.5, 4.0) * Box(0.9, 1.0, 20.0)      # x +-0.45, y up to +1
    cut = BRepAlgoAPI_Cut(solid, box.wrapped)
    assert cut.IsDone()
    return cut.Shape()


def write_without_tooth_zero(solid, path: Path) -> Path:
    from strainwave.export.cad_files import write_step

    return write_step(without_tooth_zero(solid), path, "flexspline")


def stray_cube():
    """A 1 mm cube 100 mm aside of the part."""
    from build123d import Box, Pos

    return (Pos(100.0, 0.0, 0.0) * Box(1.0, 1.0, 1.0)).wrapped


def self_intersecting_solid():
    """A prism on a bow-tie polygon: one solid whose faces cross themselves (BRepCheck calls
    it invalid, and reading it from STEP does not mend it)."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace, BRepBuilderAPI_MakePolygon
    from OCP.BRepPrimAPI import BRepPrimAPI_MakePrism
    from OCP.gp import gp_Pnt, gp_Vec

    polygon = BRepBuilderAPI_MakePolygon()
    for x, y in ((0.0, 0.0), (2.0, 2.0), (2.0, 0.0), (0.0, 2.0)):
        polygon.Add(gp_Pnt(x, y, 0.0))
    polygon.Close()
    face = BRepBuilderAPI_MakeFace(polygon.Wire(), True).Face()
    return BRepPrimAPI_MakePrism(face, gp_Vec(0.0, 0.0, 1.0)).Shape()


def write_two_solids(solid, path: Path) -> Path:
    """The good part's solid and a stray 1 mm cube 100 mm aside, in one file."""
    from OCP.BRep import BRep_Builder
    from OCP.TopoDS import TopoDS_Compound

    from strainwave.export.cad_files import write_step

    both, builder = TopoDS_Compound(), BRep_Builder()
    builder.MakeCompound(both)
    builder.Add(both, solid)
    builder.Add(both, stray_cube())
    return write_step(both, path, path.stem)


def write_scaled_stl(good: Path, path: Path, factor: float = 1.001) -> Path:
    import trimesh

    mesh = trimesh.load_mesh(good)
    mesh.apply_scale(factor)
    mesh.export(path, file_type="stl")
    return path


def write_truncated(good: Path, path: Path) -> Path:
    data = good.read_bytes()
    path.write_bytes(data[:len(data) // 2])
    return path


def parts_folder(good: Path, folder: Path, assembly: bool = False, **replaced: Path) -> Path:
    """A parts folder: links to the good files, ``replaced`` ones (name -> file) swapped;
    ``assembly``: the good assembly.step too."""
    folder.mkdir()
    for name in REQUIRED_FILES + ((ASSEMBLY_FILE,) if assembly else ()):
        source = replaced.get(name.replace(".", "_"), good / name)
        os.symlink(source.absolute(), folder / name)
    return folder
