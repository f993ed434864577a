"""Screenshot of a FreeCAD document as FreeCAD 0.20 draws it, for the README.

    python tools/screenshot_freecad.py DOCUMENT.FCStd PICTURE.png [--width 1200]
        [--height 900] [--view isometric|top] [--focus overlap_1 --span 3]

The document is opened in the real FreeCAD GUI under Xvfb with the default preferences (the
test machinery, tests/freecad_gui.py: one session, then FreeCAD is closed); ``--focus`` looks
down on the first object whose label starts with it, ``--span`` mm across. Nothing is written
and the exit code is 1 when FreeCAD fails. This folder is not part of the installed package.
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
import tempfile
from pathlib import Path

_DRIVER = Path(__file__).resolve().parent.parent / "tests" / "freecad_gui.py"


def _load_driver():
    """tests/freecad_gui.py as a module, without putting tests/ on sys.path."""
    spec = importlib.util.spec_from_file_location("strainwave_tests_freecad_gui", _DRIVER)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("document", type=Path, help="the FCStd file")
    parser.add_argument("png", type=Path, help="the PNG to write")
    parser.add_argument("--width", type=int, default=1200, help="pixels")
    parser.add_argument("--height", type=int, default=900, help="pixels")
    parser.add_argument("--view", choices=("isometric", "top"), default="isometric")
    parser.add_argument("--focus", help="label prefix of the object to look down on")
    parser.add_argument("--span", type=float, default=3.0, help="mm across, with --focus")
    parser.add_argument("--timeout", type=float, default=300.0, help="seconds (default 300)")
    args = parser.parse_args(argv)
    if not args.document.is_file():
        parser.error(f"{args.document}: no such file")
    if not (100 <= args.width <= 4000 and 100 <= args.height <= 4000):
        parser.error(f"--width and --height must be 100 to 4000 px "
                     f"(got {args.width} x {args.height})")
    driver = _load_driver()
    with tempfile.TemporaryDirectory() as scratch:
        shot = Path(scratch) / "shot.png"
        spec = {"png": str(shot), "width": args.width, "height": args.height,
                "view": "top" if args.focus else args.view, "focus": args.focus,
                "span_mm": args.span}
        try:
            (result,) = driver.run_freecad([{"kind": "document",
                                             "path": str(args.document.resolve()),
                                             "shots": [spec]}], Path(scratch) / "session",
                                           timeout=args.timeout)
        except driver.FreeCADError as err:
            print(f"screenshot_freecad: {err}", file=sys.stderr)
            return 1
        if "error" in result or not shot.is_file():
            print(f"screenshot_freecad: {result.get('error', 'no picture')}", file=sys.stderr)
            return 1
        from strainwave.export.staging import atomic_file

        with atomic_file(args.png) as handle:
            handle.write(shot.read_bytes())
    print(f"wrote {args.png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
