"""The maps of a sweep (matplotlib, headless): for each pair of axes the feasibility map and
the chosen figures in colour, one PNG per pair (``map-1-2.png`` for axes 1 and 2).

Feasibility classes, best first: ``conjugating`` (ok, and no interference where checked),
``interfering`` (ok, but the check found an overlap deeper than its tolerance), ``refused``,
``failed``. Where two grid axes meet, a cell holds every design with those two values (the
other axes vary inside it): it shows the best class found there and, when it holds more than
one design, how many conjugate; a figure map shows the figure's median over the cell's ok
designs. Where a sampled axis takes part, every design is a point (the best classes drawn on
top). A sweep with one axis gets one PNG: the figures against that axis, coloured by class.
"""

from __future__ import annotations

import itertools
from pathlib import Path
from typing import Any

import numpy as np

from .staging import atomic_file
from .sweep_file import Axis, SweepPlan

__all__ = ["CLASSES", "CLASS_COLOURS", "feasibility", "default_maps", "map_problem",
           "write_maps"]

CLASSES = ("conjugating", "interfering", "refused", "failed")
CLASS_COLOURS = {"conjugating": "#2e7d32", "interfering": "#ef6c00", "refused": "#9e9e9e",
                 "failed": "#c62828"}
_MAX_TICKS = 12
_NO_VALUE = "#eeeeee"          # cells and points without an ok design


def _figure_colours():
    from matplotlib import colormaps

    return colormaps["viridis"].with_extremes(bad=_NO_VALUE)


def feasibility(row: dict[str, Any]) -> str:
    """The class of one results row."""
    if row["status"] == "ok":
        return "interfering" if row.get("interference") is True else "conjugating"
    return "refused" if row["status"] == "refused" else "failed"


def default_maps(figures: tuple[str, ...]) -> tuple[str, ...]:
    """The figures mapped when the sweep file names none (at most three)."""
    preferred = ("exact_backlash_min_um", "exact_backlash_max_um", "min_clearance_um",
                 "exact_ced1_span_deg", "exact_ced2_span_deg")
    return tuple(f for f in preferred if f in figures)[:3]


def map_problem(maps: tuple[str, ...], figures: tuple[str, ...]) -> str | None:
    """Why the sweep file's ``maps`` cannot be drawn (None when they can)."""
    numeric = [f for f in figures if f not in ("folder", "interference")]
    for name in maps:
        if name not in numeric:
            return (f"maps: {name!r} is not a figure these stages compute; they compute "
                    f"{numeric}")
    return None


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _position(plan: SweepPlan, axis_index: int, design: int) -> float:
    axis = plan.axes[axis_index]
    step = plan.steps[design - 1][axis_index]
    return float(axis.steps[step][0]) if axis.kind == "sample" else float(step)


def _label(axis: Axis) -> str:
    return " / ".join(axis.keys)


def _ticks(ax, axis: Axis, which: str) -> None:
    if axis.kind == "sample":
        return
    n = len(axis.steps)
    every = max(1, -(-n // _MAX_TICKS))
    positions = list(range(0, n, every))
    labels = [axis.step_label(i) for i in positions]
    if which == "x":
        ax.set_xticks(positions, labels, rotation=30 if n > 4 else 0, ha="right" if n > 4
                      else "center")
    else:
        ax.set_yticks(positions, labels)


def _cells(plan: SweepPlan, rows: list[dict], a: int, b: int):
    """(class rank, conjugating count, designs, rows) per cell of grid axes a (x) and b (y)."""
    na, nb = len(plan.axes[a].steps), len(plan.axes[b].steps)
    members: dict[tuple[int, int], list[dict]] = {}
    for row in rows:
        steps = plan.steps[row["design"] - 1]
        members.setdefault((steps[a], steps[b]), []).append(row)
    rank = np.full((nb, na), np.nan)
    good = np.zeros((nb, na), dtype=int)
    total = np.zeros((nb, na), dtype=int)
    for (i, j), cell in members.items():
        classes = [CLASSES.index(feasibility(r)) for r in cell]
        rank[j, i] = min(classes)
        good[j, i] = classes.count(0)
        total[j, i] = len(cell)
    return rank, good, total, members


def _class_legend(fig, plt) -> None:
    handles = [plt.Line2D([], [], marker="s", ls="", color=CLASS_COLOURS[c], label=c)
               for c in CLASSES]
    fig.legend(handles=handles, fontsize=8, loc="upper left", ncol=4, frameon=False,
               bbox_to_anchor=(0.0, 1.0))


def _grid_panels(fig, axes_row, plan, rows, a, b, maps) -> None:
    from matplotlib.colors import BoundaryNorm, ListedColormap

    rank, good, total, members = _cells(plan, rows, a, b)
    cmap = ListedColormap([CLASS_COLOURS[c] for c in CLASSES]).with_extremes(bad=_NO_VALUE)
    ax = axes_row[0]
    ax.imshow(np.ma.masked_invalid(rank), cmap=cmap, norm=BoundaryNorm(np.arange(-0.5, 4), 4),
              origin="lower", aspect="auto", interpolation="nearest")
    if total.max() > 1:
        for (i, j) in members:
            ax.text(i, j, f"{good[j, i]}/{total[j, i]}", ha="center", va="center", fontsize=7,
                    color="white")
    ax.set_title("feasibility (best in cell)", fontsize=9)
    for ax, name in zip(axes_row[1:], maps):
        values = np.full(rank.shape, np.nan)
        for (i, j), cell in members.items():
            found = [r[name] for r in cell if r["status"] == "ok" and r.get(name) is not None]
            if found:
                values[j, i] = float(np.median(found))
        shown = ax.imshow(np.ma.masked_invalid(values), cmap=_figure_colours(), origin="lower",
                          aspect="auto", interpolation="nearest")
        fig.colorbar(shown, ax=ax, shrink=0.9, pad=0.03).ax.tick_params(labelsize=7)
        ax.set_title(name + (" (median in cell)" if total.max() > 1 else ""), fontsize=9)
    for ax in axes_row:
        _ticks(ax, plan.axes[a], "x")
        _ticks(ax, plan.axes[b], "y")


def _point_panels(fig, axes_row, plan, rows, a, b, maps) -> None:
    x = {r["design"]: _position(plan, a, r["design"]) for r in rows}
    y = {r["design"]: _position(plan, b, r["design"]) for r in rows}
    ax = axes_row[0]
    for cls in reversed(CLASSES):                   # the best classes on top
        chosen = [r["design"] for r in rows if feasibility(r) == cls]
        if chosen:
            ax.scatter([x[d] for d in chosen], [y[d] for d in chosen], s=18,
                       color=CLASS_COLOURS[cls], label=cls)
    ax.set_title("feasibility", fontsize=9)
    for ax, name in zip(axes_row[1:], maps):
        ok = [r for r in rows if r["status"] == "ok" and r.get(name) is not None]
        if ok:
            shown = ax.scatter([x[r["design"]] for r in ok], [y[r["design"]] for r in ok],
                               c=[r[name] for r in ok], s=18, cmap="viridis")
            fig.colorbar(shown, ax=ax, shrink=0.9, pad=0.03).ax.tick_params(labelsize=7)
        ax.set_title(name, fontsize=9)
    for ax in axes_row:
        _ticks(ax, plan.axes[a], "x")
        _ticks(ax, plan.axes[b], "y")


def _line_panels(fig, axes_row, plan, rows, maps) -> None:
    x = {r["design"]: _position(plan, 0, r["design"]) for r in rows}
    ax = axes_row[0]
    for cls in CLASSES:
        chosen = [r["design"] for r in rows if feasibility(r) == cls]
        if chosen:
            ax.scatter([x[d] for d in chosen], [0.0] * len(chosen), s=40, marker="s",
                       color=CLASS_COLOURS[cls], label=cls)
    ax.set_yticks([])
    ax.set_title("feasibility", fontsize=9)
    for ax, name in zip(axes_row[1:], maps):
        for cls in CLASSES[:2]:
            ok = sorted((x[r["design"]], r[name]) for r in rows if feasibility(r) == cls
                        and r.get(name) is not None)
            if ok:
                ax.plot(*zip(*ok), "o-" if cls == "conjugating" else "o", ms=4,
                        color=CLASS_COLOURS[cls])
        ax.set_title(name, fontsize=9)
    for ax in axes_row:
        _ticks(ax, plan.axes[0], "x")


def write_maps(plan: SweepPlan, rows: list[dict[str, Any]], maps: tuple[str, ...],
               folder: Path) -> list[tuple[Path, str]]:
    """Write the PNGs into ``folder``; returns (path, caption) for each, in page order."""
    plt = _pyplot()
    pairs = list(itertools.combinations(range(len(plan.axes)), 2)) or [(0, None)]
    written = []
    for a, b in pairs:
        panels = 1 + len(maps)
        # A fixed layout: matplotlib's layout engines take seconds per figure here.
        width = 4.2 * panels
        fig, axes_row = plt.subplots(1, panels, figsize=(width, 3.9), squeeze=False)
        fig.subplots_adjust(left=1.0 / width, right=1 - 0.1 / width, bottom=0.24, top=0.84,
                            wspace=0.4)
        axes_row = list(axes_row[0])
        _class_legend(fig, plt)
        first = plan.axes[a]
        if b is None:
            _line_panels(fig, axes_row, plan, rows, maps)
            name, caption = "map-1.png", f"{_label(first)}: feasibility and figures"
        else:
            second = plan.axes[b]
            both_grid = first.kind == second.kind == "grid"
            (_grid_panels if both_grid else _point_panels)(fig, axes_row, plan, rows, a, b,
                                                           maps)
            axes_row[0].set_ylabel(_label(second), fontsize=8)
            name = f"map-{a + 1}-{b + 1}.png"
            caption = f"{_label(second)} against {_label(first)}: feasibility and figures"
        for ax in axes_row:
            ax.set_xlabel(_label(first), fontsize=8)
            ax.tick_params(labelsize=7)
        path = folder / name
        with atomic_file(path) as handle:
            fig.savefig(handle, format="png", dpi=100)
        plt.close(fig)
        written.append((path, caption))
    return written
