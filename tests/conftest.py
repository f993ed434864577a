"""The session's shared fixtures: what is computed once and read by many tests.

The conjugate solutions of the reference gear (four (principle, method) combinations, each
well under a second), its meshing analysis, and one `strainwave build` of it.
"""

from __future__ import annotations

import dataclasses

import pytest

from strainwave.profiles import (REFERENCE_GEAR, DCAProfile, WaveGeneratorParams,
                                 deformation_model, solve)
from strainwave.profiles.analysis import analyze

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
    """`strainwave build` of the reference gear, run once per session as a user runs it (a
    subprocess): (output folder, picture path, completed process, seconds)."""
    import subprocess
    import sys
    import time

    root = tmp_path_factory.mktemp("reference-build")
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
