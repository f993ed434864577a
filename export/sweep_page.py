"""``sweep.html``: one self-contained page for a sweep, like ``report.html`` for a build: the
counts, what was swept, the maps (PNG embedded as base64), the most common refusal and
failure reasons, links to the result files (relative, so the folder moves as a whole).
"""

from __future__ import annotations

import base64
import html
from collections import Counter
from pathlib import Path
from typing import Any

from .sweep_file import SweepPlan
from .sweep_maps import CLASS_COLOURS, CLASSES, feasibility

__all__ = ["render_sweep_page"]

_STYLE = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1200px; color: #222; }
h2 { border-bottom: 1px solid #ccc; padding-bottom: .2em; }
table { border-collapse: collapse; margin: .6em 0 1.2em; font-size: .92em; }
th, td { border: 1px solid #ccc; padding: .25em .6em; text-align: left; vertical-align: top; }
th { background: #f3f3f3; } td.n { text-align: right; }
img { max-width: 100%; border: 1px solid #ddd; } figure { margin: 1em 0; }
figcaption { font-size: .9em; color: #555; } .swatch { display: inline-block; width: .9em;
height: .9em; margin-right: .3em; vertical-align: middle; }
"""


def _e(value: Any) -> str:
    return html.escape(str(value))


def _table(header: list[str], rows: list[list[Any]]) -> str:
    head = "".join(f"<th>{_e(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(
        f'<td class="n">{_e(v)}</td>' if isinstance(v, (int, float)) else f"<td>{v}</td>"
        for v in row) + "</tr>" for row in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _axis_rows(plan: SweepPlan) -> list[list[Any]]:
    rows = []
    for i, axis in enumerate(plan.axes, start=1):
        if axis.kind == "sample":
            values = [step[0] for step in axis.steps]
            what = (f"{len(values)} random values, {min(values):g} to {max(values):g} "
                    f"(seed {plan.seed})")
        else:
            what = ", ".join(axis.step_label(k) for k in range(len(axis.steps)))
        rows.append([i, _e(" / ".join(axis.keys)), axis.kind, len(axis.steps), _e(what)])
    for tie in plan.ties:
        rows.append(["-", _e(tie.key), "tie", "-", _e(f"= {tie.expression}")])
    return rows


def _reasons(rows: list[dict[str, Any]], status: str, most: int = 8) -> list[list[Any]]:
    counts = Counter(r["reason"] for r in rows if r["status"] == status)
    return [[n, _e(reason)] for reason, n in counts.most_common(most)]


def render_sweep_page(plan: SweepPlan, rows: list[dict[str, Any]], summary: list[list[Any]],
                      images: list[tuple[Path, str]], files: list[tuple[str, str]]) -> str:
    """The page from the plan, the results rows, a summary table (label, value), the maps
    (path, caption) and the files to link (relative name, description)."""
    title = f"strainwave sweep: {plan.name}"
    classes = Counter(feasibility(r) for r in rows)
    parts = [f"<h1>{_e(title)}</h1>",
             f"<p>{len(rows)} of {len(plan.points)} designs, base {_e(plan.base_label)}, "
             f"stages {_e(', '.join(plan.stages))}</p>", "<h2>Summary</h2>",
             _table(["", "value"], [[_e(k), v] for k, v in summary]),
             _table(["class", "designs"], [
                 [f'<span class="swatch" style="background:{CLASS_COLOURS[c]}"></span>{c}',
                  classes.get(c, 0)] for c in CLASSES]),
             "<h2>What was swept</h2>",
             _table(["axis", "keys", "kind", "steps", "values"], _axis_rows(plan))]
    if images:
        parts.append("<h2>Maps</h2>")
        for path, caption in images:
            data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
            parts.append(f'<figure><img alt="{_e(caption)}" src="data:image/png;base64,{data}">'
                         f"<figcaption>{_e(caption)}</figcaption></figure>")
    for status, heading in (("refused", "Why designs were refused"),
                            ("failed", "Why designs failed")):
        found = _reasons(rows, status)
        if found:
            parts += [f"<h2>{heading}</h2>", _table(["designs", "reason"], found)]
    parts.append("<h2>Files</h2><ul>")
    parts += [f'<li><a href="{_e(name)}">{_e(name)}</a>: {_e(text)}</li>' for name, text in files]
    parts.append("</ul>")
    body = "\n".join(parts)
    return (f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
            f"<title>{_e(title)}</title><style>{_STYLE}</style></head>"
            f"<body>\n{body}\n</body></html>\n")
