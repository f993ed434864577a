"""CSV files of the per-point and per-tooth figures that report.json summarises.

Every column name carries its unit (``_mm``, ``_deg``, ``_um``); numbers are written with
``repr`` precision so that a file read back gives the computed floats bit for bit. Empty
cells mean "not defined here" (e.g. a flank that does not reach the circumferential band).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from .analysis_report import COMBINATIONS

__all__ = ["write_csv", "write_ctp_csv", "write_backlash_csv", "write_trajectory_csv"]


def _value(value: Any) -> Any:
    if isinstance(value, (float, np.floating)):
        return "" if not math.isfinite(value) else repr(float(value))
    if isinstance(value, np.integer):
        return int(value)
    return "" if value is None else value


def write_csv(path: str | Path, header: list[str], rows: Iterable[Iterable[Any]]) -> Path:
    """One CSV file: ``header`` then ``rows`` (floats at full precision, NaN/None empty)."""
    path = Path(path)
    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(header)
        for row in rows:
            writer.writerow([_value(v) for v in row])
    return path


def write_ctp_csv(result, path: str | Path) -> Path:
    """Every conjugate point of one principle: domain, FS segment, arc length s, angles and
    the CTP point in the CS frame (errata 4)."""
    deg = math.degrees(1.0)
    rows = []
    for domain in result.domains:
        for piece in domain.pieces:
            for k in range(piece.size):
                rows.append([domain.name, piece.segment, piece.s[k], piece.phi1[k] * deg,
                             piece.wave_generator_angle[k] * deg, piece.points[k, 0],
                             piece.points[k, 1], piece.residual[k]])
    return write_csv(path, ["domain", "fs_segment", "s_mm", "phi1_deg", "wg_deg", "x2_mm",
                            "y2_mm", "residual_mm_per_rad"], rows)


def write_backlash_csv(analysis, path: str | Path) -> Path:
    """Normal and circumferential backlash of every tooth in mesh, the four combinations of
    CS principle and kinematics (``<cs>_on_<kinematics>``)."""
    deg = math.degrees(1.0)
    first = analysis.backlash["exact", "exact"]
    header = ["tooth", "phi_deg"]
    header += [f"{cs}_on_{kin}_normal_um" for cs, kin in COMBINATIONS]
    header += [f"{cs}_on_{kin}_circumferential_um" for cs, kin in COMBINATIONS]
    rows = []
    for i in range(analysis.teeth):
        row: list[Any] = [int(first.tooth[i]), first.phi[i] * deg]
        row += [analysis.backlash[c].normal[i] * 1e3 for c in COMBINATIONS]
        row += [analysis.backlash[c].circumferential[i] * 1e3 for c in COMBINATIONS]
        rows.append(row)
    return write_csv(path, header, rows)


def write_trajectory_csv(analysis, path: str | Path) -> Path:
    """The motion of FS tooth #1 through its CS tooth space, both principles: tip-centre path
    and the clearance of its right flank to the fitted CS flank, per WG angle."""
    deg = math.degrees(1.0)
    rows = []
    for principle, tr in analysis.trajectories.items():
        for j, wg in enumerate(tr.wave_generator_angle):
            rows.append([principle, wg * deg, tr.phi1[j] * deg, tr.tip_center[j, 0],
                         tr.tip_center[j, 1], tr.nearest_s[j], tr.gap[j] * 1e3])
    return write_csv(path, ["principle", "wg_deg", "phi1_deg", "tip_x2_mm", "tip_y2_mm",
                            "nearest_s_mm", "clearance_um"], rows)
