"""The package installs as a plain wheel (not only editable) and its console script runs."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_wheel_installs_into_a_fresh_venv(tmp_path):
    wheels = tmp_path / "wheels"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps",
                    "-q", "-w", str(wheels), str(ROOT)], check=True, timeout=300,
                   capture_output=True)
    (wheel,) = wheels.glob("strainwave-*.whl")
    env_dir = tmp_path / "venv"
    # System site-packages give numpy, scipy, ...; the wheel itself goes into the venv.
    venv.EnvBuilder(system_site_packages=True, with_pip=False).create(env_dir)
    python = env_dir / "bin" / "python"
    subprocess.run([sys.executable, "-m", "pip", "--python", str(python), "install", "--no-deps",
                    "--force-reinstall", "-q", str(wheel)], check=True, timeout=300,
                   capture_output=True)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    where = subprocess.run(
        [str(python), "-c", "import strainwave.profiles as p, strainwave.export.cli as c;"
         "print(p.__file__); print(c.__file__)"],
        capture_output=True, text=True, check=True, cwd=tmp_path, env=env)
    for line in where.stdout.split():
        assert Path(line).is_relative_to(env_dir), f"imported from outside the venv: {line}"
    assert (Path(where.stdout.split()[0]).parent / "py.typed").exists()
    done = subprocess.run([str(env_dir / "bin" / "strainwave"), "solve", "--json"],
                          capture_output=True, text=True, cwd=tmp_path, env=env, timeout=120)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["roots_per_s"] == {"2": 1200}
