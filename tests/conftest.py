"""The session's shared fixtures: what is computed once and read by many tests.

The conjugate solutions of the reference gear (four (principle, method) combinations, each
well under a second), its meshing analysis, and one `strainwave build` of it; the build, the
interfering assembly and the FreeCAD session once for all the xdist workers of a run
(tests/worker_share.py).

The two solid builders of strainwave.cad.solids are memoised for the session (before any test
module imports them): they are pure (frozen parameters and a layout in, a new solid out), and
a dozen in-process tests (the check command, the interference and assembly fixtures) build the
same reference parts, 2-4 s each time. The first call for each input is the real build; a
build in a subprocess (the session's `strainwave build`, the interrupted builds) is never
memoised.
"""

from __future__ import annotations

import dataclasses
import functools
import pickle
from collections import OrderedDict

import pytest
import strainwave.cad.solids as _solids

from strainwave.profiles import (REFERENCE_GEAR, DCAProfile, WaveGeneratorParams,
                                 deformation_model, solve)
from strainwave.profiles.analysis import analyze

from worker_share import made_once


def _memoised(builder, keep: int = 4):
    """``builder`` with its last ``keep`` results kept (the slow selection builds a dozen
    other gears in-process: their solids are not kept for the whole session)."""
    built: OrderedDict[bytes, object] = OrderedDict()

    @functools.wraps(builder)
    def build(*args, **kwargs):
        key = pickle.dumps((args, sorted(kwargs.items())))
        if key in built:
            built.move_to_end(key)
        else:
            built[key] = builder(*args, **kwargs)
            if len(built) > keep:
                built.popitem(last=False)
        return built[key]

    return build


_solids.build_flexspline = _memoised(_solids.build_flexspline)
_solids.build_circular_spline = _memoised(_solids.build_circular_spline)

_PRINCIPLES = ("exact", "approximate")
_METHODS = ("kinematic", "envelope")
_LAWS = ("ellipse", "cosine")


@pytest.fixture(scope="session")
def reference_profile() -> DCAProfile:
    return DCAProfile(REFERENCE_GEAR.tooth)


@pytest.fixture(scope="session")
def reference_results():
    """{(principle, method): ConjugateResult} for the reference gear, default sampling."""
    return {(p, m): solve(REFERENCE_GEAR, principle=p, method=m)
            for p in _PRINCIPLES for m in _METHODS}


@pytest.fixture(scope="session")
def models():
    """{(principle, law): DeformationModel} of the reference gear (kappa = 1)."""
    models = {}
    for law in _LAWS:
        gear = dataclasses.replace(REFERENCE_GEAR, wave_generator=WaveGeneratorParams(1.0, law))
        for p in _PRINCIPLES:
            models[(p, law)] = deformation_model(gear, p)
    return models


@pytest.fixture(scope="session")
def reference_analysis():
    """The meshing analysis of the reference gear (strainwave.profiles.analysis.analyze), once
    per session: its fits are the CS flanks the parts are built with."""
    return analyze(REFERENCE_GEAR)


@pytest.fixture(scope="session")
def reference_build(tmp_path_factory):
    """`strainwave build` of the reference gear, run once per run (for every xdist worker:
    tests/worker_share.py) as a user runs it (a subprocess): (output folder, picture path,
    completed process, seconds)."""
    import subprocess
    import sys
    import time

    def build(root):
        out, picture = root / "out" / "reference", root / "pictures" / "parts.png"
        started = time.perf_counter()
        # --junit beside the output folder: tests/test_verify.py validates it.
        done = subprocess.run([sys.executable, "-m", "strainwave.export.cli", "build", "--out",
                               str(out), "--picture", str(picture), "--junit",
                               str(out.parent / "build-junit.xml")], capture_output=True,
                              text=True, timeout=600)
        seconds = time.perf_counter() - started
        assert done.returncode == 0, done.stderr[-3000:]
        return out, picture, done, seconds

    return made_once(tmp_path_factory, "reference-build", build)


@pytest.fixture(scope="session")
def interfering_assembly(tmp_path_factory):
    """The reference gear with CS teeth 5 um too thick (circular_spline.flank_offset =
    -0.005): its parts, a 4-angle check, and assembly.step and assembly.FCStd written at
    WG 7.5 deg (96 overlap solids): (parts, report, AssemblyFile, FCStd path), made once per
    run (for every xdist worker: tests/worker_share.py)."""
    import math

    from strainwave.cad.check import CheckSettings
    from strainwave.cad.flank import active_cs_flank
    from strainwave.cad.interference import interference_check
    from strainwave.cad.layout import drive_layout
    from strainwave.cad.params import (CheckParams, CircularSplineParams, ExportParams,
                                       FlexsplineParams)
    from strainwave.cad.solids import build_parts
    from strainwave.export.interference_files import write_interference_assembly
    from strainwave.profiles import SolverParams

    def assemble(folder):
        layout = drive_layout(REFERENCE_GEAR, active_cs_flank(REFERENCE_GEAR, SolverParams()),
                              FlexsplineParams(), CircularSplineParams(flank_offset=-0.005))
        parts = build_parts(layout)
        report = interference_check(parts, CheckSettings.of(
            CheckParams(angles=4, volume_angles=1), ExportParams()))
        written = write_interference_assembly(parts, report.settings, report.sweep,
                                              folder / "assembly.step",
                                              angle=math.radians(7.5),
                                              document=folder / "assembly.FCStd", name="thick")
        return parts, report, written, folder / "assembly.FCStd"

    return made_once(tmp_path_factory, "interfering-assembly", assemble)


@pytest.fixture(scope="session")
def freecad_session(reference_build, interfering_assembly, tmp_path_factory):
    """ONE FreeCAD GUI session (tests/freecad_gui.py) per run (for every xdist worker:
    tests/worker_share.py) over the files FreeCAD users open with the default preferences:
    the reference build's assembly.FCStd and both BREP files, and the interfering
    assembly.FCStd, with screenshots. {task name: the script's result}; fails, not skips,
    without FreeCAD in CI. (The STEP imports are the slow selection's.)"""
    import os

    from freecad_gui import find_freecad, run_freecad

    if find_freecad() is None:
        if os.environ.get("CI") == "true":
            pytest.fail("freecad or xvfb-run is missing in CI: .ci/run must install freecad "
                        "and xvfb")
        pytest.skip("freecad or xvfb-run not found (apt-get install freecad xvfb)")

    def session(folder):
        out = reference_build[0]
        shot = {"width": 1200, "height": 900}
        tasks = {
            "document": {"kind": "document", "path": str(out / "assembly.FCStd"),
                         "shots": [dict(shot, png=str(folder / "reference.png"))]},
            "interfering": {"kind": "document", "path": str(interfering_assembly[3]),
                            "shots": [dict(shot, png=str(folder / "interfering.png"),
                                           view="top", focus="overlap_1", span_mm=3.0)]},
        }
        for name in ("flexspline", "circular_spline"):
            tasks[f"{name}.brep"] = {"kind": "shape", "path": str(out / f"{name}.brep")}
        return dict(zip(tasks, run_freecad(list(tasks.values()), folder)))

    return made_once(tmp_path_factory, "freecad-gui", session)
