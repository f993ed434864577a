"""PNG plots of the conjugate solution (matplotlib, headless).

* ``ced.png``: conjugate existent domains, phi1 against s, both domains and three segments,
  exact principle solid, approximate dashed.
* ``ctp.png``: the CTP pieces in the CS frame with the fitted CS arcs and their tangent, next
  to the FS tooth at the major axis.
* ``trajectory.png``, ``backlash.png``: the meshing analysis.
* ``clearance.png``: the interference sweep, clearance and overlap area against the WG angle.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from strainwave.profiles import PRINCIPLES, ConjugateResult, solve


if TYPE_CHECKING:
    from strainwave.profiles.fitting import CSFlank

    from .design import Design

__all__ = ["plot_ced", "plot_ctp", "plot_trajectory", "plot_backlash", "plot_clearance",
           "write_solution_plots", "write_analysis_plots"]

_SEGMENT_COLOURS = {"convex": "tab:blue", "tangent": "tab:green", "concave": "tab:red"}
_PRINCIPLE_STYLE = {"exact": "-", "approximate": "--"}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_ced(results: dict[str, ConjugateResult], path: Path) -> Path:
    """phi1 (deg) against s (mm) for each principle in ``results`` ("exact", "approximate")."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 5.5), layout="constrained")
    for principle, result in results.items():
        for domain in result.domains:
            for piece in domain.pieces:
                if piece.size == 0:
                    continue
                label = f"{principle}: {piece.segment}" if domain.name == "CED-1" else None
                ax.plot(piece.s, np.degrees(piece.phi1), _PRINCIPLE_STYLE[principle],
                        color=_SEGMENT_COLOURS[piece.segment], lw=1.6, label=label)
        for domain in result.domains:
            pieces = [p for p in domain.pieces if p.size]
            if principle == "exact" and pieces:
                mid = pieces[1] if len(pieces) > 1 else pieces[0]
                k = mid.size // 2
                ax.annotate(domain.name, (mid.s[k], math.degrees(mid.phi1[k])),
                            xytext=(12, -4 if domain.name == "CED-1" else 10),
                            textcoords="offset points", fontsize=11, weight="bold")
    for b in next(iter(results.values())).profile.breakpoints[1:3]:
        ax.axvline(b, color="0.75", lw=0.8, zorder=0)
    ax.set_xlabel("arc length s on the FS right flank, tip A to root D (mm)")
    ax.set_ylabel("conjugate angle φ1 from the WG major axis (deg)")
    ax.set_title("Conjugate existent domains (solid: exact, dashed: approximate)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, ncol=2, loc="lower left")
    return _save(fig, path)


def plot_ctp(results: dict[str, ConjugateResult], flanks: dict[str, "CSFlank | None"],
             path: Path) -> Path:
    """Left: CTP pieces in the CS frame with the fitted CS flank and the FS tooth at the major
    axis. Right: normal deviation (um) of every piece from the fitted exact CS flank."""
    plt = _pyplot()
    fig, (ax, dev_ax) = plt.subplots(1, 2, figsize=(13, 7.5), layout="constrained",
                                     width_ratios=(1, 1.25))
    exact = results.get("exact") or next(iter(results.values()))
    flank = flanks.get("exact")
    # The FS tooth (both flanks) at the major axis, phi1 = 0, for orientation.
    s = np.linspace(0, exact.profile.length, 200)
    right = exact.profile.point(s)
    tooth = np.r_[right[::-1] * [-1, 1], right]
    placed = exact.model.transform(np.zeros(len(tooth)), tooth)
    ax.plot(placed[:, 0], placed[:, 1], color="0.6", lw=0.8, label="FS tooth at φ1 = 0")
    if flank is not None:
        span = (float(np.hypot(*flank.tip_point)), float(np.hypot(*flank.root_point)))
        for fit, start, end in ((flank.concave, flank.root_point, flank.tangent_start),
                                (flank.convex, flank.tangent_end, flank.tip_point)):
            a0 = math.atan2(*(start - fit.center)[::-1])
            a1 = a0 + math.remainder(math.atan2(*(end - fit.center)[::-1]) - a0, 2 * math.pi)
            t = np.linspace(a0, a1, 100)
            ax.plot(fit.center[0] + fit.radius * np.cos(t), fit.center[1] + fit.radius * np.sin(t),
                    color="k", lw=5, alpha=0.2)
        ax.plot(*np.c_[flank.tangent_start, flank.tangent_end], color="k", lw=5, alpha=0.2,
                label="fitted CS flank (exact): arcs + tangent")
    for principle, result in results.items():
        for domain in result.domains:
            for piece in domain.pieces:
                if piece.size == 0:
                    continue
                ls = ("-" if domain.name == "CED-1" else ":") if principle == "exact" else "--"
                label = f"{principle} {domain.name}: {piece.segment}"
                ax.plot(piece.points[:, 0], piece.points[:, 1], ls, lw=1.4,
                        color=_SEGMENT_COLOURS[piece.segment],
                        alpha=1.0 if principle == "exact" else 0.6, label=label)
                if flank is not None:
                    radius = np.hypot(*piece.points.T)
                    deviation = flank.signed_distance(piece.points) * 1e3
                    # Only where the flank spans this radius: a distance to an end point is
                    # not a normal deviation.
                    deviation[(radius < span[0]) | (radius > span[1])] = np.nan
                    dev_ax.plot(deviation, radius, ls, lw=1.4,
                                color=_SEGMENT_COLOURS[piece.segment],
                                alpha=1.0 if principle == "exact" else 0.6)
    ax.set_aspect("equal")
    # Framed on the CTP points of this gear (any module and tooth count), 8 % margin.
    ctp = np.vstack([p.points for r in results.values() for d in r.domains for p in d.pieces
                     if p.size])
    _frame(ax, ctp, 0.08)
    ax.set_xlabel("x2, CS frame (mm)")
    ax.set_ylabel("y2, CS frame (mm)")
    ax.set_title("CS conjugate tooth profiles, right flank\n"
                 "exact: solid CED-1, dotted CED-2; approximate: dashed")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower left")
    dev_ax.axvline(0, color="k", lw=0.8)
    dev_ax.set_xlim(-3, 3)
    dev_ax.set_xlabel("normal deviation from the fitted exact CS flank (um, + into the tooth space)")
    dev_ax.set_ylabel("distance from the gear centre (mm)")
    dev_ax.set_title("Deviation of each CTP piece from the fitted exact CS flank\n"
                     "(over the flank's radial span, tip to root)")
    dev_ax.grid(alpha=0.3)
    return _save(fig, path)


def _frame(ax, points: np.ndarray, margin: float) -> None:
    """Axis limits around ``points`` (n, 2) with ``margin`` of their extent on every side."""
    low, high = points.min(axis=0), points.max(axis=0)
    pad = margin * float(max(high - low))
    ax.set_xlim(low[0] - pad, high[0] + pad)
    ax.set_ylim(low[1] - pad, high[1] + pad)


def plot_clearance(sweep, settings, path: Path) -> Path:
    """The interference sweep over one WG turn: the smallest clearance between the deformed FS
    and the CS at every sampled angle (um, < 0 overlap depth) against the tolerance, and the
    overlap area (mm^2). ``sweep`` is a :class:`strainwave.cad.clearance.InterferenceSweep`
    made with ``settings`` (:class:`strainwave.cad.check.CheckSettings`).
    """
    plt = _pyplot()
    angles = np.degrees(np.asarray(sweep.angles, dtype=float))
    clearance = np.asarray(sweep.min_clearance, dtype=float) * 1e3
    area = np.asarray(sweep.overlap_area, dtype=float)
    tolerance_um = settings.tolerance * 1e3
    fig, (ax, ax_area) = plt.subplots(2, 1, figsize=(11, 6.5), layout="constrained",
                                      sharex=True, height_ratios=(2, 1))
    ax.plot(angles, clearance, ".-", ms=2.5, lw=0.8, color="tab:blue",
            label="smallest clearance, all tooth pairs")
    ax.axhline(-tolerance_um, color="tab:red", lw=1.2, ls="--",
               label=f"interference limit: overlap deeper than {tolerance_um:g} um")
    ax.axhline(0.0, color="k", lw=0.6)
    worst = sweep.worst_index
    ax.plot(angles[worst], clearance[worst], "o", mfc="none", mec="tab:red", ms=9,
            label=f"worst: {clearance[worst]:.3f} um at WG {angles[worst]:.2f} deg")
    verdict = "INTERFERENCE" if sweep.interferes(settings.tolerance) else "no interference"
    ax.set_ylabel("smallest clearance FS to CS (um)")
    ax.set_title(f"Interference sweep, {settings.principle} deformation, {len(angles)} WG angles: "
                 f"{verdict}")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    ax_area.plot(angles, area, "-", lw=1.0, color="tab:orange")
    ax_area.set_ylabel("overlap area (mm^2)")
    ax_area.set_xlabel("WG angle (deg)")
    ax_area.grid(alpha=0.3)
    ax_area.set_xlim(0.0, 360.0)
    return _save(fig, path)


def _save(fig, path: Path) -> Path:
    """Write the PNG atomically (temporary file in the same folder, then rename)."""
    from .staging import atomic_file

    try:
        with atomic_file(path) as handle:
            fig.savefig(handle, format="png", dpi=110)
    finally:
        _pyplot().close(fig)
    return Path(path)


def write_solution_plots(design: "Design", folder: Path, method: str = "kinematic") -> list[Path]:
    """Solve both principles and write ``ced.png`` and ``ctp.png`` into ``folder``; the CS
    flank drawn is the one fitted to the active CTP points, as the solid is made."""
    from strainwave.profiles import DesignError
    from strainwave.profiles.flank import fit_active_flank

    results = {p: solve(design.gear, p, method, design.solver) for p in PRINCIPLES}
    flanks = {}
    for p, r in results.items():
        try:
            flanks[p] = fit_active_flank(r).flank
        except DesignError:
            flanks[p] = None
    folder = Path(folder)
    return [plot_ced(results, folder / "ced.png"), plot_ctp(results, flanks, folder / "ctp.png")]


def plot_trajectory(analysis, path: Path) -> Path:
    """FS tooth #1 in the CS tooth space while the WG turns 0 -> 90 deg, both principles, and
    its clearance to the CS flank against the WG angle."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(16, 6.5), layout="constrained",
                             width_ratios=(1, 1, 1.1))
    for ax, principle in zip(axes[:2], PRINCIPLES):
        tr = analysis.trajectories[principle]
        curve = analysis.flank_curves[principle]
        cs = curve.points
        for side in (1.0, -1.0):
            ax.plot(side * cs[:, 0], cs[:, 1], color="k", lw=2.2,
                    label="CS flanks (fitted, active)" if side > 0 else None)
        step = max(1, len(tr.wave_generator_angle) // 18)
        cmap = plt.get_cmap("viridis")
        for j in range(0, len(tr.wave_generator_angle), step):
            colour = cmap(j / len(tr.wave_generator_angle))
            outline = np.r_[tr.left_flank[j][::-1], tr.right_flank[j]]
            ax.plot(outline[:, 0], outline[:, 1], color=colour, lw=0.8)
        ax.plot(tr.tip_center[:, 0], tr.tip_center[:, 1], "r-", lw=1.5, label="tip centre path")
        ax.set_aspect("equal")
        # The tooth space and the tip path of this gear (any module and tooth count).
        _frame(ax, np.vstack([cs, cs * [-1.0, 1.0], tr.tip_center]), 0.08)
        ax.set_xlabel("x2, CS frame (mm)")
        ax.set_ylabel("y2, CS frame (mm)")
        ax.set_title(f"{principle} principle: tooth #1, WG 0 to -90 deg\n"
                     f"(outline every {math.degrees(abs(tr.wave_generator_angle[step])):.0f} deg,"
                     " yellow = late)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="lower left")
    ax = axes[2]
    for principle, style in _PRINCIPLE_STYLE.items():
        tr = analysis.trajectories[principle]
        ax.plot(-np.degrees(tr.wave_generator_angle), tr.gap * 1e3, style, color="tab:blue",
                label=f"{principle}")
    ax.set_yscale("symlog", linthresh=1.0)
    ax.set_xlabel("WG angle from the major axis (deg, on the right flank's side)")
    ax.set_ylabel("clearance FS right flank to CS flank (um, symlog)")
    ax.set_title("Clearance of tooth #1 during the WG quarter turn")
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    return _save(fig, path)


def plot_backlash(analysis, path: Path) -> Path:
    """Normal and circumferential backlash per tooth, the four CS x kinematics combinations."""
    from .analysis_report import COMBINATIONS

    plt = _pyplot()
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(14, 5.5), layout="constrained")
    styles = {("exact", "exact"): ("tab:blue", "-o"), ("approximate", "approximate"): ("tab:red", "--s"),
              ("approximate", "exact"): ("tab:orange", ":^"), ("exact", "approximate"): ("tab:green", "-.v")}
    for combo in COMBINATIONS:
        table = analysis.backlash[combo]
        colour, style = styles[combo]
        label = f"CS {combo[0]}, {combo[1]} kinematics"
        ax.plot(table.tooth, table.normal * 1e3, style, color=colour, ms=4, label=label)
        ax2.plot(table.tooth, table.circumferential * 1e3, style, color=colour, ms=4, label=label)
    for a in (ax, ax2):
        a.axhline(0, color="k", lw=0.8)
        a.set_xlabel("FS tooth (1 = on the WG major axis, then along the engagement side)")
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    ax.set_ylabel("normal backlash (um, < 0 interference)")
    ax.set_title("Shortest signed distance FS flank to CS flank, WG at 0")
    band = analysis.backlash["exact", "exact"].band
    ax2.set_ylabel("circumferential backlash (um)")
    ax2.set_title(f"Circumferential clearance, r = {band[0]:.3f} to {band[1]:.3f} mm")
    return _save(fig, path)


def write_analysis_plots(analysis, folder: Path) -> list[Path]:
    """``ced.png``, ``ctp.png`` (with the active-point CS flank), ``trajectory.png`` and
    ``backlash.png`` of a :class:`~strainwave.profiles.analysis.MeshingAnalysis`."""
    folder = Path(folder)
    return [plot_ced(analysis.results, folder / "ced.png"),
            plot_ctp(analysis.results, analysis.flanks, folder / "ctp.png"),
            plot_trajectory(analysis, folder / "trajectory.png"),
            plot_backlash(analysis, folder / "backlash.png")]
