"""Screenshot of a report page (the top of it) in headless Chromium, for the README.

    python tools/screenshot_report.py out/reference/report.html docs/images/report.png \\
        [--width 1280] [--height 2000] [--full-page]

The page must load cleanly (every image decoded, no console error, no failed request);
otherwise nothing is written and the exit code is 1. The browser driver is tests/chromium.py
(standard library only); this folder is not part of the installed package.
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
from pathlib import Path

_DRIVER = Path(__file__).resolve().parent.parent / "tests" / "chromium.py"


def _load_driver():
    """tests/chromium.py as a module, without putting tests/ on sys.path."""
    spec = importlib.util.spec_from_file_location("strainwave_tests_chromium", _DRIVER)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module          # dataclasses look their module up here
    spec.loader.exec_module(module)
    return module


def _write_atomic(path: Path, data: bytes) -> None:
    from strainwave.export.staging import atomic_file

    with atomic_file(path) as handle:
        handle.write(data)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("page", type=Path, help="the HTML page, e.g. out/reference/report.html")
    parser.add_argument("png", type=Path, help="the PNG to write, e.g. docs/images/report.png")
    parser.add_argument("--width", type=int, default=1280, help="viewport width in pixels")
    parser.add_argument("--height", type=int, default=2000,
                        help="viewport height in pixels: the part of the page shown")
    parser.add_argument("--full-page", action="store_true",
                        help="the whole page instead of the top --height pixels")
    parser.add_argument("--timeout", type=float, default=60.0,
                        help="seconds for the whole run (default 60)")
    args = parser.parse_args(argv)
    if not args.page.is_file():
        parser.error(f"{args.page}: no such file")
    if not (100 <= args.width <= 8000 and 100 <= args.height <= 16000):
        parser.error(f"--width must be 100 to 8000 px and --height 100 to 16000 px"
                     f" (got {args.width} x {args.height})")
    driver = _load_driver()
    try:
        with driver.Chromium(width=args.width, height=args.height, timeout=args.timeout,
                             total_timeout=args.timeout) as browser:
            page = browser.load(args.page)
            problems = page.problems()
            if problems:
                print(f"{args.page}: the page did not load cleanly, nothing written:",
                      *problems, sep="\n  ", file=sys.stderr)
                return 1
            png = browser.screenshot(full_page=args.full_page)
    except driver.ChromiumError as err:
        print(f"{args.page}: {err}", file=sys.stderr)
        return 1
    _write_atomic(args.png, png)
    width, height = driver.png_size(png)
    print(f"{args.png}: {width} x {height} px, {len(png) / 1024:.0f} KiB"
          f" ({len(page.images)} images, page {page.scroll_width} x {page.scroll_height} px,"
          f" {browser.version})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
