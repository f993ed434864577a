"""What .ci/run needs from README.md: the two set-up commands, and the files a build writes.

    python .ci/readme.py commands          # the set-up commands, one per line
    python .ci/readme.py check-build DIR   # DIR holds every file of the README's table

CI runs the commands exactly as the README shows them (read from it here, so the two cannot
drift apart), then checks the reference build's folder against the README's table of files.
Standard library only: it runs before anything is installed.
"""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def _section(text: str, heading: str) -> str:
    match = re.search(rf"^## {re.escape(heading)}\n(.*?)(?=^## )", text, re.S | re.M)
    if match is None:
        raise SystemExit(f"README.md has no section '## {heading}'")
    return match.group(1)


def setup_commands(text: str) -> list[str]:
    """The indented command lines of '## Set up' (a code block of one line each)."""
    lines = _section(text, "Set up").splitlines()
    return [line.strip() for line in lines if line.startswith("    ") and line.strip()]


def table_files(text: str) -> list[str]:
    """The file names in the first column of the build's table of files."""
    names = []
    for line in _section(text, "The build: what `strainwave build` writes").splitlines():
        if line.startswith("| `"):
            first = line.split("|")[1]
            names += re.findall(r"`([^`]+)`", first)
    return names


def check_build(folder: Path, text: str) -> list[str]:
    """Problems with a build folder: files of the table missing or empty, files the table does
    not list, a report.json that does not parse or has a failing check."""
    expected = table_files(text)
    problems = [f"{name}: missing or empty" for name in expected
                if not (folder / name).is_file() or (folder / name).stat().st_size == 0]
    extra = sorted({p.name for p in folder.iterdir()} - set(expected))
    problems += [f"{name}: written, but not in the README's table" for name in extra]
    if (folder / "report.json").is_file():
        report = json.loads((folder / "report.json").read_text(encoding="utf-8"))
        problems += [f"report.json: check fails: {c['name']}" for c in report["checks"]
                     if not c["passed"]]
    return problems


def main(argv: list[str]) -> int:
    text = README.read_text(encoding="utf-8")
    if argv[:1] == ["commands"]:
        commands = setup_commands(text)
        if len(commands) != 2:
            print(f"README.md '## Set up' shows {len(commands)} commands, not 2: {commands}",
                  file=sys.stderr)
            return 1
        print("\n".join(commands))
        return 0
    if argv[:1] == ["check-build"] and len(argv) == 2:
        folder = Path(argv[1])
        problems = check_build(folder, text) if folder.is_dir() else [f"{folder}: no folder"]
        for problem in problems:
            print(f"{folder}/{problem}", file=sys.stderr)
        if not problems:
            print(f"{folder}: every file of the README's table ({len(table_files(text))}), "
                  "every check of report.json passes")
        return 1 if problems else 0
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
