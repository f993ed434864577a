"""strainwave.profiles: the math of strain wave gear tooth profiles (numpy and scipy only).

No CAD kernel is imported here, ever: the solids live in :mod:`strainwave.cad`.
"""

from .deformation import (ApproximateDeformation, DeformationModel, ExactDeformation,
                          Kinematics, NeutralCurve, deformation_model, rotate_to_cs_frame,
                          to_cs_frame)
from .errors import ConjugationError, DesignError, ParameterError
from .keys import KEYS, PRINCIPLES, Principle
from .meshing import METHODS, Method, envelope_equation, kinematic_equation, meshing_equation
from .params import (WAVE_GENERATOR_LAWS, DCAParams, GearParams, SolverParams,
                     WaveGeneratorLaw, WaveGeneratorParams)
from .presets import PRESETS, REFERENCE_GEAR
from .solver import DOMAINS, ConjugateResult, CTPPiece, DomainResult, find_roots, solve
from .tolerances import DEFAULT_TOLERANCES, Tolerances
from .tooth import SEGMENTS, DCAProfile, ProfileSample, Segment

__all__ = [
    "ApproximateDeformation", "ConjugateResult", "ConjugationError", "CTPPiece", "DCAParams",
    "DCAProfile", "DEFAULT_TOLERANCES", "DOMAINS", "DeformationModel", "DesignError", "DomainResult",
    "ExactDeformation", "GearParams", "KEYS", "Kinematics", "METHODS", "Method", "NeutralCurve",
    "PRESETS", "PRINCIPLES", "ParameterError", "Principle", "ProfileSample", "REFERENCE_GEAR",
    "SEGMENTS", "Segment", "SolverParams", "Tolerances", "WAVE_GENERATOR_LAWS",
    "WaveGeneratorLaw", "WaveGeneratorParams", "deformation_model", "envelope_equation",
    "find_roots", "kinematic_equation", "meshing_equation", "rotate_to_cs_frame", "solve",
    "to_cs_frame",
]
