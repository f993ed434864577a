"""The docstring examples of strainwave.profiles, .cad and .export run and pass.

pytest's ``--doctest-modules`` would import ``profiles/fitting.py`` as a top-level module
``profiles.fitting`` (the folders are mapped to ``strainwave.*`` by pyproject.toml's
package-dir, not nested under ``strainwave/``), a second copy beside the installed
``strainwave.profiles.fitting``. So the examples are collected here from the installed modules,
one test per module, and every ``>>>`` line of the source must be among those run: an example
that no test reaches (a module not imported, a SKIP directive) fails the count.
"""

from __future__ import annotations

import doctest
import importlib
import inspect
import pkgutil
import re
from pathlib import Path

import pytest

_PACKAGES = ("strainwave.profiles", "strainwave.cad", "strainwave.export")
_PROMPT = re.compile(r"^\s*>>> ", re.MULTILINE)


def _module_names() -> list[str]:
    names = []
    for package in _PACKAGES:
        module = importlib.import_module(package)
        names.append(package)
        names += [info.name for info in pkgutil.walk_packages(module.__path__, package + ".")]
    return names


MODULES = _module_names()


def _examples(name: str) -> list[doctest.DocTest]:
    module = importlib.import_module(name)
    return [test for test in doctest.DocTestFinder().find(module, name) if test.examples]


def test_the_packages_have_examples_to_run():
    assert len(MODULES) >= 30
    assert sum(len(t.examples) for name in MODULES for t in _examples(name)) >= 30


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples_pass(name):
    module = importlib.import_module(name)
    tests = _examples(name)
    prompts = len(_PROMPT.findall(Path(inspect.getfile(module)).read_text(encoding="utf-8")))
    assert sum(len(t.examples) for t in tests) == prompts, \
        f"{name}: {prompts} '>>>' lines in the source, but the doctest finder reaches fewer"
    skipped = [t.name for t in tests for e in t.examples if e.options.get(doctest.SKIP)]
    assert not skipped, f"{name}: examples that never run (doctest: +SKIP) in {skipped}"
    runner = doctest.DocTestRunner()
    for test in tests:
        runner.run(test)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, f"{name}: {result.failed} of {result.attempted} examples fail"
