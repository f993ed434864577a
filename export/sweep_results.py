"""The rows of a sweep: ``results.csv`` written whole and atomically after every batch (a
temporary file, then a rename), read back by ``--resume``, and ``results.parquet`` at the end
when pyarrow is installed.

Columns: ``design`` (its number, 1 to N in the order of the sweep file), the varied keys,
``status`` (ok, refused, failed), ``reason``, the figures of the stages, ``seconds``. Rows are
sorted by design number whatever order the workers finish in, so two runs of one sweep differ
only in ``seconds``. Varied values are written exactly (``repr``: a float reads back to the
same bits), figures to 10 significant digits, booleans as True/False, no value as an empty
cell.
"""

from __future__ import annotations

import csv
import fcntl
import io
import os
from collections import Counter
from pathlib import Path
from typing import Any, Iterable

from .staging import atomic_file

__all__ = ["STATUSES", "SweepResults", "ResumeError", "lock_folder", "RESULTS_CSV",
           "RESULTS_PARQUET"]

STATUSES = ("ok", "refused", "failed")
RESULTS_CSV = "results.csv"
RESULTS_PARQUET = "results.parquet"


class ResumeError(ValueError):
    """results.csv cannot be continued by this sweep (the message says why)."""


def _exact(value: Any) -> str:
    if value is None:
        return ""
    return repr(value) if isinstance(value, float) else str(value)


def _figure(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return format(value, ".10g")
    return str(value)


class SweepResults:
    """The rows of one sweep by design number, and their CSV form."""

    def __init__(self, keys: tuple[str, ...], figures: tuple[str, ...]) -> None:
        self.keys = keys
        self.figures = figures
        self.columns = ("design", *keys, "status", "reason", *figures, "seconds")
        self.rows: dict[int, dict[str, Any]] = {}
        self._lines: dict[int, str] = {}

    def line(self, row: dict[str, Any]) -> str:
        cells = [str(row["design"])] + [_exact(row.get(k)) for k in self.keys]
        cells += [row["status"], row.get("reason", "")]
        cells += [_figure(row.get(f)) for f in self.figures]
        cells.append(format(row["seconds"], ".3f") if row.get("seconds") is not None else "")
        out = io.StringIO()
        csv.writer(out, lineterminator="\n").writerow(cells)
        return out.getvalue()

    def add(self, rows: Iterable[dict[str, Any]]) -> None:
        for row in rows:
            self.rows[row["design"]] = row
            self._lines[row["design"]] = self.line(row)

    @property
    def counts(self) -> Counter:
        return Counter(row["status"] for row in self.rows.values())

    def text(self) -> str:
        header = io.StringIO()
        csv.writer(header, lineterminator="\n").writerow(self.columns)
        return header.getvalue() + "".join(self._lines[k] for k in sorted(self._lines))

    def write(self, folder: Path) -> Path:
        """results.csv in ``folder``, replaced atomically."""
        path = folder / RESULTS_CSV
        with atomic_file(path) as handle:
            handle.write(self.text().encode("utf-8"))
        return path

    def resume(self, path: Path, points: tuple[dict[str, Any], ...]) -> int:
        """Take the rows of an earlier run of this sweep from ``path``; returns how many.
        Raises :class:`ResumeError` when the file is not of this sweep (other columns, or a
        design whose varied values differ: the sweep file changed)."""
        with path.open(encoding="utf-8", newline="") as handle:
            reader = csv.reader(handle)
            header = next(reader, None)
            if tuple(header or ()) != self.columns:
                raise ResumeError(f"{str(path)!r} has the columns {header}, this sweep writes "
                                  f"{list(self.columns)}: it is another sweep's; choose "
                                  "another --out")
            rows = list(reader)
        for cells in rows:
            number = int(cells[0]) if cells and cells[0].isdigit() else 0
            if len(cells) != len(self.columns) or not 1 <= number <= len(points):
                raise ResumeError(f"{str(path)!r}: the row {cells[:3]}... is not a row of this "
                                  f"sweep of {len(points)} designs")
            values = dict(zip(self.columns, cells))
            expected = {k: _exact(points[number - 1].get(k)) for k in self.keys}
            changed = [k for k in self.keys if values[k] != expected[k]]
            if changed:
                raise ResumeError(f"{str(path)!r}: design {number} has {changed[0]} = "
                                  f"{values[changed[0]]}, the sweep file now gives "
                                  f"{expected[changed[0]]}: the sweep file changed; choose "
                                  "another --out")
            row = {"design": number, "status": values["status"], "reason": values["reason"],
                   "seconds": float(values["seconds"]) if values["seconds"] else None}
            row |= {k: points[number - 1].get(k) for k in self.keys}
            row |= {f: _parse(values[f]) for f in self.figures}
            self.rows[number] = row
            self._lines[number] = self.line(row)
        return len(rows)

    def write_parquet(self, folder: Path) -> Path | None:
        """results.parquet beside results.csv (same rows and columns), when pyarrow is
        installed; None when it is not."""
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError:
            return None
        ordered = [self.rows[k] for k in sorted(self.rows)]
        columns = {}
        for name in self.columns:
            values = [row.get(name) for row in ordered]
            if name == "reason":
                values = [v or "" for v in values]
            try:
                columns[name] = pa.array(values)
            except (pa.ArrowInvalid, pa.ArrowTypeError):
                columns[name] = pa.array([_exact(v) for v in values])
        path = folder / RESULTS_PARQUET
        with atomic_file(path) as handle:
            pq.write_table(pa.table(columns), handle)
        return path


def _parse(cell: str) -> Any:
    """A figure cell back to a value (what :func:`_figure` wrote)."""
    if cell == "":
        return None
    if cell in ("True", "False"):
        return cell == "True"
    for kind in (int, float):
        try:
            return kind(cell)
        except ValueError:
            pass
    return cell


def lock_folder(folder: Path):
    """An exclusive lock on ``folder`` for one sweep at a time (released when the returned
    file closes or the process ends, also on SIGKILL); None when another process holds it."""
    handle = open(folder / ".sweep.lock", "a+b")  # noqa: SIM115 - kept open as the lock
    try:
        fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        handle.close()
        return None
    os.set_inheritable(handle.fileno(), False)
    return handle
