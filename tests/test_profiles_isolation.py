"""strainwave.profiles is the pure math layer: numpy, scipy and the standard library only.

* In a fresh interpreter in which the CAD stack cannot be imported, the package imports,
  solves the reference gear and fits the CS flank, and pulls in no CAD or plotting module.
* Statically (ast), no file under profiles/ imports anything else.
"""

from __future__ import annotations

import ast
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import strainwave.profiles

PROFILES_DIR = Path(__file__).resolve().parents[1] / "profiles"
BLOCKED = ("build123d", "OCP", "cadquery", "manifold3d")
FORBIDDEN_LOADED = BLOCKED + ("matplotlib", "trimesh")
ALLOWED_THIRD_PARTY = {"numpy", "scipy"}

SCRIPT = textwrap.dedent(
    """
    import importlib.abc
    import sys

    BLOCKED = {blocked!r}
    FORBIDDEN = {forbidden!r}

    class Blocker(importlib.abc.MetaPathFinder):
        def find_spec(self, name, path=None, target=None):
            if name.split(".")[0] in BLOCKED:
                raise ImportError(f"{{name}} is blocked in this test")
            return None

    already = sorted(m for m in sys.modules if m.split(".")[0] in FORBIDDEN)
    assert not already, f"loaded before the test started: {{already}}"
    sys.meta_path.insert(0, Blocker())
    for name in BLOCKED:                      # the blocker works (negative control)
        try:
            __import__(name)
        except ImportError:
            pass
        else:
            raise AssertionError(f"{{name}} was importable despite the blocker")

    import strainwave.profiles as profiles
    import strainwave.profiles.fitting as fitting

    loaded = sorted(m for m in sys.modules if m.split(".")[0] in FORBIDDEN)
    assert not loaded, f"importing strainwave.profiles loaded {{loaded}}"

    solver = profiles.SolverParams(profile_samples=300, min_segment_samples=60,
                                   angle_grid_points=721)
    result = profiles.solve(profiles.REFERENCE_GEAR, "exact", "kinematic", solver)
    assert result.success, result.message
    assert result.root_count_histogram == {{2: 300}}, result.root_count_histogram
    flank = fitting.synthesize_cs_flank(result)
    assert flank.concave.rms_um < 1.0

    loaded = sorted(m for m in sys.modules if m.split(".")[0] in FORBIDDEN)
    assert not loaded, f"solving loaded {{loaded}}"
    assert "numpy" in sys.modules and "scipy" in sys.modules
    print("profiles at", profiles.__file__)
    print("ISOLATED-OK")
    """
).format(blocked=set(BLOCKED), forbidden=set(FORBIDDEN_LOADED))


def test_profiles_tested_from_this_repository():
    assert Path(strainwave.profiles.__file__).resolve().parent == PROFILES_DIR


def test_profiles_import_and_solve_without_cad_stack(tmp_path):
    proc = subprocess.run([sys.executable, "-c", SCRIPT], cwd=tmp_path, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "ISOLATED-OK" in proc.stdout
    assert str(PROFILES_DIR) in proc.stdout


def _imports(path: Path):
    """(lineno, module, relative) of every import statement in a file, plus dynamic imports."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, alias.name, False
        elif isinstance(node, ast.ImportFrom):
            yield node.lineno, node.module or "", node.level > 0
        elif isinstance(node, ast.Call):
            func = node.func
            name = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", "")
            if name in {"import_module", "__import__"}:
                yield node.lineno, "<dynamic import>", False


def test_profiles_import_only_stdlib_numpy_scipy():
    files = sorted(PROFILES_DIR.glob("*.py"))
    assert len(files) >= 9
    offenders = []
    for path in files:
        for lineno, module, relative in _imports(path):
            if relative:
                continue
            top = module.split(".")[0]
            if top in sys.stdlib_module_names or top in ALLOWED_THIRD_PARTY:
                continue
            offenders.append(f"{path.name}:{lineno}: {module}")
    assert not offenders, "profiles/ imports outside stdlib/numpy/scipy: " + ", ".join(offenders)


@pytest.mark.parametrize("source,bad", [
    ("import build123d", True), ("from OCP.gp import gp_Pnt", True),
    ("import strainwave.cad", True), ("from strainwave import export", True),
    ("import importlib\nimportlib.import_module('manifold3d')", True),
    ("import math\nimport numpy as np\nfrom scipy.optimize import brentq", False),
    ("from . import tooth\nfrom .params import DCAParams", False),
])
def test_static_checker_catches_bad_imports(tmp_path, source, bad):
    """Negative control of the static check above."""
    path = tmp_path / "sample.py"
    path.write_text(source)
    found = [m for _, m, rel in _imports(path)
             if not rel and m.split(".")[0] not in sys.stdlib_module_names | ALLOWED_THIRD_PARTY]
    assert bool(found) is bad
