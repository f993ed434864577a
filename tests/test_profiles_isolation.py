"""strainwave.profiles is the pure math layer: numpy, scipy and the standard library only;
the import graph of the whole package has no cycle and runs one way.

* In a fresh interpreter in which the CAD stack cannot be imported, the package imports,
  solves the reference gear and fits the CS flank, and pulls in no CAD or plotting module.
* Statically (ast), no file under profiles/ imports anything else.
* Statically, over every import statement of strainwave.* (those inside functions too): no
  import cycle, no import against the layers export -> cad -> profiles, and no module
  imports a private (``_name``) name of another module.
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


ROOT = PROFILES_DIR.parent
#: Source folder of every package of strainwave (the mapping of pyproject.toml).
PACKAGE_DIRS = {"strainwave": ROOT / "strainwave", "strainwave.profiles": ROOT / "profiles",
                "strainwave.cad": ROOT / "cad", "strainwave.export": ROOT / "export",
                "strainwave.export.commands": ROOT / "export" / "commands"}
#: The layers, lowest first: a module may import its own layer and those below.
LAYERS = ("strainwave.profiles", "strainwave.cad", "strainwave.export")


def project_sources() -> dict[str, tuple[str, bool]]:
    """{module name: (source text, is a package)} of every module of strainwave."""
    sources = {}
    for package, folder in PACKAGE_DIRS.items():
        for path in sorted(folder.glob("*.py")):
            name = package if path.stem == "__init__" else f"{package}.{path.stem}"
            sources[name] = (path.read_text(encoding="utf-8"), path.stem == "__init__")
    return sources


def import_graph(sources: dict[str, tuple[str, bool]]):
    """The static import graph of ``sources`` (as :func:`project_sources` gives them): every
    ``import`` and ``from ... import`` anywhere in a file, inside functions too.

    Returns (edges, private): edges {module: {imported project module, ...}}; private, the
    (module, line, what) of every name starting with one underscore that a module imports
    from another module or reads as an attribute of an imported project module.
    """
    edges: dict[str, set[str]] = {name: set() for name in sources}
    private: list[tuple[str, int, str]] = []

    def is_private(name: str) -> bool:
        return name.startswith("_") and not name.startswith("__")

    for name, (text, is_package) in sources.items():
        package = name if is_package else name.rpartition(".")[0]
        bound: dict[str, str] = {}             # local alias -> project module
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, ast.Import):
                for alias in node.names:
                    if alias.name in sources:
                        edges[name].add(alias.name)
                        bound[alias.asname or alias.name] = alias.name
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")[:len(package.split(".")) - node.level + 1]
                    module = ".".join(base + ([node.module] if node.module else []))
                else:
                    module = node.module or ""
                if module in sources and module != name:
                    edges[name].add(module)
                for alias in node.names:
                    if is_private(alias.name):
                        private.append((name, node.lineno, f"{module}.{alias.name}"))
                    if f"{module}.{alias.name}" in sources:
                        edges[name].add(f"{module}.{alias.name}")
                        bound[alias.asname or alias.name] = f"{module}.{alias.name}"
        for node in ast.walk(ast.parse(text)):
            if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                    and node.value.id in bound and is_private(node.attr)):
                private.append((name, node.lineno, f"{bound[node.value.id]}.{node.attr}"))
    return edges, private


def find_cycle(edges: dict[str, set[str]]) -> list[str] | None:
    """One import cycle (its modules, the first repeated at the end), or None."""
    state: dict[str, int] = {}               # 1: on the current path, 2: done
    path: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        path.append(node)
        for target in sorted(edges.get(node, ())):
            if state.get(target) == 1:
                return path[path.index(target):] + [target]
            if target not in state and (found := visit(target)):
                return found
        path.pop()
        state[node] = 2
        return None

    for node in sorted(edges):
        if node not in state and (found := visit(node)):
            return found
    return None


def layer(module: str) -> int:
    """Index of ``module``'s layer in :data:`LAYERS` (-1: the top package, below all)."""
    for index, prefix in enumerate(LAYERS):
        if module == prefix or module.startswith(prefix + "."):
            return index
    return -1


def against_the_layers(edges: dict[str, set[str]]) -> list[tuple[str, str]]:
    """Imports of a higher layer from a lower one (e.g. cad importing export)."""
    return sorted((a, b) for a, targets in edges.items() for b in targets
                  if layer(b) > layer(a))


def test_the_import_graph_has_no_cycle_and_runs_one_way():
    sources = project_sources()
    assert len(sources) >= 45 and "strainwave.cad.placement" in sources
    edges, private = import_graph(sources)
    # The graph is real: the layers do import each other downwards, from inside functions too.
    assert "strainwave.cad.placement" in edges["strainwave.cad.clearance"]
    assert "strainwave.export.pipeline" in edges["strainwave.export.commands.build"]
    assert any(layer(b) < layer(a) for a, targets in edges.items() for b in targets)
    assert find_cycle(edges) is None, " -> ".join(find_cycle(edges))
    assert against_the_layers(edges) == []
    assert private == []


@pytest.mark.parametrize(("sources", "cycle", "upward", "private"), [
    # A loop closed by an import inside a function (the kind that dodges the loop at run time).
    ({"strainwave.cad.a": ("from .b import f\n", False),
      "strainwave.cad.b": ("def f():\n    from strainwave.cad import a\n", False),
      "strainwave.cad": ("", True)}, ["strainwave.cad.a", "strainwave.cad.b",
                                      "strainwave.cad.a"], [], []),
    ({"strainwave.profiles.m": ("from ..cad.outline import Arc\n", False),
      "strainwave.cad.outline": ("Arc = 1\n", False)},
     None, [("strainwave.profiles.m", "strainwave.cad.outline")], []),
    ({"strainwave.export.x": ("from strainwave.cad.solids import _edge\n"
                              "import strainwave.cad.outline as outline\n"
                              "y = outline._rotation(1.0)\n", False),
      "strainwave.cad.solids": ("", False), "strainwave.cad.outline": ("", False)},
     None, [], [("strainwave.export.x", 1, "strainwave.cad.solids._edge"),
                ("strainwave.export.x", 3, "strainwave.cad.outline._rotation")]),
    ({"strainwave.cad.a": ("from . import b\nfrom .b import __all__\n", False),
      "strainwave.cad.b": ("from strainwave.profiles import x\n", False),
      "strainwave.profiles": ("", True)}, None, [], []),
])
def test_the_graph_checks_catch_what_they_look_for(sources, cycle, upward, private):
    """Negative controls of the graph test: a cycle, an upward import and private names are
    found in small synthetic packages; a clean one passes."""
    edges, found_private = import_graph(sources)
    assert find_cycle(edges) == cycle
    assert against_the_layers(edges) == upward
    assert found_private == private
