"""The package installs as a plain wheel (not editable) into a clean virtual environment, with
nothing but what its own metadata asks for, and its console script builds the reference gear.

This proves the package-dir mapping of pyproject.toml (``strainwave.profiles`` = ``profiles/``
and so on), the package data (``py.typed``) and the dependency list for a non-editable
install: the venv has no system site packages, so a dependency missing from pyproject.toml
fails the build here as it would on a user's machine. It downloads (or takes from pip's cache)
every dependency and builds the gear, about a minute or two: marked slow, and run by .ci/run.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import venv
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_the_wheel_installs_into_a_clean_venv_and_builds_the_reference_gear(tmp_path):
    wheels = tmp_path / "wheels"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(wheels),
                    str(ROOT)], check=True, timeout=600, capture_output=True)
    (wheel,) = wheels.glob("strainwave-*.whl")
    env_dir = tmp_path / "venv"
    venv.EnvBuilder(system_site_packages=False, with_pip=False).create(env_dir)
    python = env_dir / "bin" / "python"
    # This interpreter's pip installs into the new venv (pip's --python), with the wheel's
    # own dependencies resolved from its metadata.
    installed = subprocess.run([sys.executable, "-m", "pip", "--python", str(python), "install",
                                "-q", str(wheel)], capture_output=True, text=True, timeout=1200)
    assert installed.returncode == 0, installed.stderr[-3000:]
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    where = subprocess.run(
        [str(python), "-c", "import strainwave.profiles as p, strainwave.cad.solids as s, "
         "strainwave.export.cli as c; print(p.__file__); print(s.__file__); print(c.__file__)"],
        capture_output=True, text=True, check=True, cwd=tmp_path, env=env)
    for line in where.stdout.split():
        assert Path(line).is_relative_to(env_dir), f"imported from outside the venv: {line}"
    assert (Path(where.stdout.split()[0]).parent / "py.typed").exists()

    done = subprocess.run([str(env_dir / "bin" / "strainwave"), "build", "--out", "gear"],
                          capture_output=True, text=True, cwd=tmp_path, env=env, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    report = json.loads((tmp_path / "gear" / "report.json").read_text())
    assert [c["name"] for c in report["checks"] if not c["passed"]] == []
    listed = {f["name"] for f in report["files"]}
    assert listed == {p.name for p in (tmp_path / "gear").iterdir()}
