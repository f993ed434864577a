"""Open files in the real FreeCAD GUI under Xvfb and read back what it shows (tests and tools).

One call of :func:`run_freecad` is one FreeCAD session (FreeCAD 0.20 takes seconds to start):
it runs tests/freecad_gui_script.py over a list of tasks (open an FCStd document, import a
STEP file, read a shape; screenshots) and returns that script's JSON. The session is started
as ``xvfb-run -a freecad -u USER.cfg SCRIPT.py`` with:

* a fresh HOME and a user configuration that changes one preference only,
  BaseApp/Preferences/General/AutoloadModule = PartWorkbench: the default Start workbench
  opens a web engine page that aborts when run as root;
* no PYTHON* variables (FreeCAD embeds the system Python);
* a 24-bit X screen (a screenshot is rendered off screen at the size asked for).

``QT_QPA_PLATFORM=offscreen`` instead of Xvfb hung in ``saveImage`` (FreeCAD 0.20.2).
:func:`colour_pixels` counts the pixels of a screenshot by colour.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
from pathlib import Path

import matplotlib.image
import numpy as np

__all__ = ["FreeCADError", "find_freecad", "run_freecad", "colour_pixels", "SCRIPT"]

SCRIPT = Path(__file__).with_name("freecad_gui_script.py")

_USER_CFG = """<?xml version="1.0" encoding="UTF-8" standalone="no" ?>
<FCParameters>
  <FCParamGroup Name="Root">
    <FCParamGroup Name="BaseApp">
      <FCParamGroup Name="Preferences">
        <FCParamGroup Name="General">
          <FCText Name="AutoloadModule">PartWorkbench</FCText>
        </FCParamGroup>
      </FCParamGroup>
    </FCParamGroup>
  </FCParamGroup>
</FCParameters>
"""


class FreeCADError(RuntimeError):
    """FreeCAD did not start, did not finish in time, or its script failed."""


def find_freecad() -> tuple[str, str] | None:
    """(freecad, xvfb-run) on PATH, or None when either is missing."""
    freecad, xvfb = shutil.which("freecad"), shutil.which("xvfb-run")
    return (freecad, xvfb) if freecad and xvfb else None


def run_freecad(tasks: list[dict], folder: Path, timeout: float = 300.0) -> list[dict]:
    """Run one FreeCAD GUI session over ``tasks`` (see tests/freecad_gui_script.py) in
    ``folder`` (its scratch files and HOME) and return one result per task.

    Raises
    ------
    FreeCADError
        When FreeCAD or Xvfb is missing, the session times out (its process group is killed),
        or the script wrote no result.
    """
    programs = find_freecad()
    if programs is None:
        raise FreeCADError("freecad or xvfb-run is not on PATH (apt-get install freecad xvfb)")
    folder = Path(folder)
    home = folder / "home"
    home.mkdir(parents=True, exist_ok=True)
    user_cfg, job, result = folder / "user.cfg", folder / "job.json", folder / "result.json"
    user_cfg.write_text(_USER_CFG, encoding="utf-8")
    job.write_text(json.dumps(tasks), encoding="utf-8")
    result.unlink(missing_ok=True)
    env = {k: v for k, v in os.environ.items()
           if not k.startswith("PYTHON") and k != "QT_QPA_PLATFORM"}
    env.update(HOME=str(home), SW_FREECAD_JOB=str(job), SW_FREECAD_RESULT=str(result),
               XDG_CONFIG_HOME=str(home / ".config"), XDG_DATA_HOME=str(home / ".local"),
               XDG_CACHE_HOME=str(home / ".cache"))
    freecad, xvfb = programs
    command = [xvfb, "-a", "-s", "-screen 0 1600x1200x24", freecad, "-u", str(user_cfg),
               str(SCRIPT)]
    log = folder / "freecad.log"
    with log.open("w") as output:
        process = subprocess.Popen(command, stdout=output, stderr=subprocess.STDOUT, env=env,
                                   cwd=folder, start_new_session=True)
        try:
            process.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
            raise FreeCADError(f"FreeCAD did not finish in {timeout:g} s: "
                               f"{log.read_text(errors='replace')[-2000:]}") from None
    if not result.exists():
        raise FreeCADError(f"FreeCAD wrote no result (exit {process.returncode}): "
                           f"{log.read_text(errors='replace')[-2000:]}")
    data = json.loads(result.read_text(encoding="utf-8"))
    if "error" in data:
        raise FreeCADError(data["error"])
    return data["tasks"]


def colour_pixels(png: Path, colours: dict[str, tuple[float, float, float]],
                  tolerance: float = 0.12) -> dict[str, int]:
    """How many pixels of ``png`` show each of ``colours`` (sRGB, 0..1), shaded or not.

    A pixel counts for the colour whose chromaticity (the colour divided by its largest
    channel) is nearest to its own, within ``tolerance``; pixels near white (the background)
    or near black (edges) count for none.
    """
    image = np.asarray(matplotlib.image.imread(png), dtype=float)[..., :3]
    if image.max() > 1.0:
        image = image / 255.0
    brightness = image.max(axis=-1)
    lit = (brightness > 0.12) & (image.min(axis=-1) < 0.97)
    chroma = image / np.maximum(brightness, 1e-9)[..., None]
    names = list(colours)
    targets = np.array([np.asarray(colours[n]) / max(colours[n]) for n in names])
    distance = np.linalg.norm(chroma[..., None, :] - targets, axis=-1)
    nearest = distance.argmin(axis=-1)
    close = lit & (distance.min(axis=-1) <= tolerance)
    return {name: int(np.count_nonzero(close & (nearest == k))) for k, name in enumerate(names)}
