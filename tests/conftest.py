"""Shared fixtures of the math-layer tests (strainwave.profiles).

The conjugate solutions of the reference gear are computed once per session: four
(principle, method) combinations, each well under a second.
"""

from __future__ import annotations

import dataclasses

import pytest

from strainwave.profiles import (REFERENCE_GEAR, DCAProfile, WaveGeneratorParams,
                                 deformation_model, solve)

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
