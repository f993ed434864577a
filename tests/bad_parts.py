"""Bad part files for the verify tests, made cheaply from the good ones: edited where that
is possible (an STL scaled, a STEP truncated, two solids in one STEP, one FS tooth cut away)
and built only where it is not (a CS with its flank offset, an FS of another design)."""

from __future__ import annotations

import os
from pathlib import Path

from strainwave.cad.params import CircularSplineParams, FlexsplineParams
from strainwave.export.design import load_design
from strainwave.export.verify import REQUIRED_FILES
from strainwave.profiles import REFERENCE_GEAR

GEAR = REFERENCE_GEAR


def write_offset_circular_spline(path: Path, offset: float = -0.005) -> Path:
    """The reference CS built with circular_spline.flank_offset = offset (mm)."""
    from strainwave.cad.outline import active_cs_flank
    from strainwave.cad.solids import build_circular_spline
    from strainwave.export.cad_files import write_step

    fs = FlexsplineParams().resolve(GEAR)
    cs = CircularSplineParams(flank_offset=offset).resolve(GEAR, fs)
    part = build_circular_spline(GEAR, active_cs_flank(GEAR).flank.offset(offset), cs)
    return write_step(part.solid, path, "circular_spline")


def write_other_flexspline(path: Path, module: float = 0.32) -> Path:
    """The flexspline of another design: the reference gear with another module (as a bare
    toothed ring, the cheapest to build: the checks measure the teeth)."""
    from strainwave.cad.solids import build_flexspline
    from strainwave.export.cad_files import write_step

    gear = load_design(overrides=[f"gear.module={module}"]).gear
    dims = FlexsplineParams(shape="ring").resolve(gear)
    return write_step(build_flexspline(gear, dims).solid, path, "flexspline")


def write_without_tooth_zero(solid, path: Path) -> Path:
    """The good flexspline solid with FS tooth 0 (on +Y) cut away 10 um above the root
    circle: 159 teeth."""
    from build123d import Box, Pos
    from OCP.BRepAlgoAPI import BRepAlgoAPI_Cut

    from strainwave.export.cad_files import write_step

    root = GEAR.neutral_radius + GEAR.tooth.root_distance
    box = Pos(0.0, root + 0.01 + 0.5, 4.0) * Box(0.9, 1.0, 20.0)      # x +-0.45, y up to +1
    cut = BRepAlgoAPI_Cut(solid, box.wrapped)
    assert cut.IsDone()
    return write_step(cut.Shape(), path, "flexspline")


def write_two_solids(solid, path: Path) -> Path:
    """The good part's solid and a stray 1 mm cube 100 mm aside, in one file."""
    from build123d import Box, Pos
    from OCP.BRep import BRep_Builder
    from OCP.TopoDS import TopoDS_Compound

    from strainwave.export.cad_files import write_step

    both, builder = TopoDS_Compound(), BRep_Builder()
    builder.MakeCompound(both)
    builder.Add(both, solid)
    builder.Add(both, (Pos(100.0, 0.0, 0.0) * Box(1.0, 1.0, 1.0)).wrapped)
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


def parts_folder(good: Path, folder: Path, **replaced: Path) -> Path:
    """A parts folder: links to the good files, ``replaced`` ones (name -> file) swapped."""
    folder.mkdir()
    for name in REQUIRED_FILES:
        source = replaced.get(name.replace(".", "_"), good / name)
        os.symlink(source.absolute(), folder / name)
    return folder
