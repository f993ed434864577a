"""report.json and report.html: every input, every computed figure with its unit, every check
with its tolerance and verdict, in one self-contained page a person can read.

The page embeds its images (base64 PNG) and links the other output files by relative path, so
the output folder can be moved or mailed as a whole.
"""

from __future__ import annotations

import base64
import html
import math
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from strainwave.profiles.checks import Check
from strainwave.profiles.keys import KEYS

from .design import design_units

__all__ = ["Check", "analysis_checks", "analysis_report", "render_html"]


def analysis_checks(analysis) -> list[Check]:
    """The checks the math layer can answer for itself (solver, fit, undercut, backlash)."""
    checks = []
    for principle, result in analysis.results.items():
        histogram = result.root_count_histogram
        checks.append(Check(f"{principle}: sampled s with exactly two conjugate angles",
                            histogram.get(2, 0), int(result.s.size), "samples", at_least=True,
                            detail=f"histogram {histogram}"))
        checks.append(Check(f"{principle}: largest meshing residual", result.max_residual, 1e-10,
                            "mm/rad"))
        flank = analysis.flanks[principle]
        worst = max(flank.concave.max_um, flank.convex.max_um)
        checks.append(Check(f"{principle}: largest CS arc fit residual", worst, 1.0, "um"))
    exact_classes = {(c.domain, c.segment): c for c in analysis.classes["exact"]}
    kept = exact_classes["CED-1", "convex"]
    checks.append(Check("exact: CED-1 convex CTP (CS concave arc) on the swept boundary",
                        kept.max_depth_um, 0.1, "um", detail=kept.status))
    fit_residual = max(analysis.flanks["exact"].concave.max_um,
                       analysis.flanks["exact"].convex.max_um)
    table = analysis.backlash["exact", "exact"]
    checks.append(Check("exact: smallest normal backlash, teeth in mesh",
                        float(np.min(table.normal) * 1e3), -fit_residual, "um", at_least=True,
                        detail=f"teeth 1-{analysis.teeth}; interference beyond the fit residual"
                               " fails"))
    return checks


def _rows(values: Iterable[Iterable[Any]]) -> list[list[Any]]:
    return [list(v) for v in values]


def analysis_report(design_mapping: dict[str, Any], analysis) -> dict[str, Any]:
    """The report.json sections that the meshing analysis fills."""
    from .analysis_report import analysis_to_dict
    from .solution import solution_to_dict

    solutions = {}
    for principle, result in analysis.results.items():
        data = solution_to_dict(result, analysis.flanks[principle])
        for domain in data["domains"]:
            for segment in domain["segments"]:
                segment.pop("ctp_mm")          # the CTP points go to the CSV files
        solutions[principle] = data
    meshing = analysis_to_dict(analysis)
    meshing.pop("trajectory")                  # per-angle data: CSV
    return {
        "design": design_mapping,
        "design_units": design_units(design_mapping),
        "units": {"length": "mm", "angle": "deg", "clearance": "um"},
        "solve": solutions,
        "meshing": meshing,
        "checks": [c.as_dict() for c in analysis_checks(analysis)],
    }


_STYLE = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1200px; color: #222; }
h1 { font-size: 1.6em; } h2 { border-bottom: 1px solid #ccc; padding-bottom: .2em; }
table { border-collapse: collapse; margin: .6em 0 1.2em; font-size: .92em; }
th, td { border: 1px solid #ccc; padding: .25em .6em; text-align: right; }
td { white-space: nowrap; } td.text { white-space: normal; }
th { background: #f3f3f3; } td.text, th.text { text-align: left; }
.pass { color: #0a6b1f; font-weight: bold; } .fail { color: #b00020; font-weight: bold; }
figure { margin: 1em 0; } figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: .9em; color: #555; }
"""


def _cell(value: Any) -> str:
    if isinstance(value, float):
        if not math.isfinite(value):
            return "<td>-</td>"
        return f"<td>{value:.6g}</td>"
    if value is None:
        return "<td>-</td>"
    if isinstance(value, bool):
        cls = "pass" if value else "fail"
        return f'<td class="{cls}">{"pass" if value else "FAIL"}</td>'
    if isinstance(value, (int, np.integer)):
        return f"<td>{value}</td>"
    return f'<td class="text">{html.escape(str(value))}</td>'


def _is_text(value: Any) -> bool:
    return value is not None and not isinstance(value, (int, float, np.integer, np.floating))


def _table(header: list[str], rows: list[list[Any]]) -> str:
    # A header sits over its cells: left for columns of words, right for numbers.
    text = [i == 0 or (rows and all(_is_text(r[i]) for r in rows if i < len(r)))
            for i in range(len(header))]
    head = "".join(f'<th class="text">{html.escape(h)}</th>' if text[i] else
                   f"<th>{html.escape(h)}</th>" for i, h in enumerate(header))
    body = "".join("<tr>" + "".join(_cell(v) for v in row) + "</tr>" for row in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _figure(path: Path, caption: str) -> str:
    data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
    return (f'<figure><img alt="{html.escape(caption)}" src="data:image/png;base64,{data}">'
            f"<figcaption>{html.escape(caption)}</figcaption></figure>")


def _summary_section(report: dict[str, Any]) -> list[str]:
    """The gear in one table: what it is, and the answers a designer looks for first."""
    design = report.get("design")
    if not design:
        return []
    gear, wg = design["gear"], design["wave_generator"]
    z1, z2 = gear["flexspline_teeth"], gear["circular_spline_teeth"]
    rows = [["module", gear["module"], "mm"],
            ["teeth FS / CS", f"{z1} / {z2}", ""],
            ["reduction ratio (CS fixed, WG in, FS out)", f"-{z1}/{z2 - z1} = "
             f"{-z1 / (z2 - z1):.6g}", ""],
            ["wave generator", f"{wg['law']}, deformation coefficient "
             f"{wg['deformation_coefficient']:g}", ""]]
    meshing = report.get("meshing")
    if meshing:
        exact = [r["exact_on_exact_um"] for r in meshing["backlash"]
                 if r["exact_on_exact_um"] is not None]
        rows.append(["teeth in mesh at WG 0 (exact)", meshing["teeth_in_depth"], ""])
        if exact:
            rows.append(["smallest normal backlash (exact CS, exact kinematics)", min(exact),
                         "um"])
    data = report.get("interference")
    if data:
        rows.append(["interference over one WG turn",
                     ("INTERFERENCE" if data["interference"] else "none")
                     + f" (tolerance {data['tolerance_um']:g} um)", ""])
        rows.append(["smallest clearance FS/CS over the turn", min(data["min_clearance_um"]),
                     "um"])
    return ["<h2>Summary</h2>", _table(["", "value", "unit"], rows)]


def _interference_section(data: dict[str, Any] | None) -> list[str]:
    """The interference verdict, the worst angle and the 3D volume cross-check."""
    if not data:
        return []
    worst = data["worst"]
    clearance = data["min_clearance_um"]
    k = int(np.argmin(clearance))
    verdict = "INTERFERENCE" if data["interference"] else "no interference"
    out = ["<h2>Interference over one WG turn</h2>",
           f'<p class="{"fail" if data["interference"] else "pass"}">{verdict}: tolerance '
           f'{data["tolerance_um"]:g} um (overlap depth), {html.escape(data["principle"])} '
           f'deformation, {len(data["angles_deg"])} WG angles, face width '
           f'{data["face_width_mm"]:g} mm</p>']
    out.append(_table(["figure", "value", "unit"], [
        ["smallest clearance", clearance[k], "um"],
        ["at WG angle", data["angles_deg"][k], "deg"],
        ["between FS tooth / CS tooth", f"{data['worst_pair'][k][0]} / {data['worst_pair'][k][1]}",
         ""],
        ["largest overlap area", max(data["overlap_area_mm2"]), "mm^2"],
        ["worst angle (largest overlap, else smallest clearance)", worst["angle_deg"], "deg"],
        ["overlap volume at the worst angle", worst.get("overlap_volume_mm3"), "mm^3"],
    ]))
    rows = [[r["angle_deg"], r["overlap_volume_mm3"], r["area_times_width_mm3"]]
            for r in data.get("volume_check", [])]
    if rows:
        out.append("<p>3D check: overlap volume of the part meshes against the 2D overlap "
                   "area times the face width</p>")
        out.append(_table(["WG angle (deg)", "3D overlap volume (mm^3)",
                           "2D area x width (mm^3)"], rows))
    return out


def _parts_section(data: dict[str, Any] | None) -> list[str]:
    """The two solids: radii, volumes, meshes."""
    if not data:
        return []
    rows = []
    for name, p in data.items():
        stl = p.get("stl", {})
        rows.append([name, p["teeth"], p["tip_radius_mm"], p["root_radius_mm"],
                     p["face_width_mm"], p["volume_mm3"], p["expected_volume_mm3"],
                     bool(p["valid_solid"]), stl.get("triangles"), stl.get("watertight")])
    return ["<h2>Parts</h2>",
            _table(["part", "teeth", "tip radius (mm)", "root radius (mm)", "face width (mm)",
                    "B-rep volume (mm^3)", "closed-form volume (mm^3)", "valid solid",
                    "STL triangles", "STL watertight"], rows)]


def render_html(report: dict[str, Any], images: list[tuple[Path, str]],
                files: list[tuple[str, str]], title: str) -> str:
    """One self-contained HTML page from report.json data, PNG images (path, caption) and
    output files (relative link, description)."""
    parts = [f"<h1>{html.escape(title)}</h1>"]
    checks = report.get("checks", [])
    failed = [c for c in checks if not c["passed"]]
    verdict = ("all checks pass" if not failed
               else f"{len(failed)} of {len(checks)} checks FAIL")
    parts.append(f'<p class="{"pass" if not failed else "fail"}">{verdict}</p>')
    parts.extend(_summary_section(report))
    if images:
        parts.append("<h2>Figures</h2>")
        parts.extend(_figure(path, caption) for path, caption in images)
    parts.append("<h2>Checks</h2>")
    parts.append(_table(["check", "value", "rule", "tolerance", "unit", "verdict", "detail"],
                        [[c["name"], c["value"], c["rule"], c["tolerance"], c["unit"],
                          c["passed"], c["detail"]] for c in checks]))
    parts.append("<h2>Design</h2>")
    design_rows = []
    units = report.get("design_units", {})
    for section, values in report.get("design", {}).items():
        if isinstance(values, dict):
            for name, value in values.items():
                key = KEYS.get(f"{section}.{name}")
                unit = units.get(section, {}).get(name, key.unit if key else "")
                design_rows.append([f"{section}.{name}", value, unit])
        else:
            design_rows.append([section, values, ""])
    parts.append(_table(["key", "value", "unit"], design_rows))
    tooth = report.get("tooth")
    if tooth:
        parts.append("<h2>Tooth in mm and in modules</h2>")
        parts.append(_table(["tooth length", "mm", "modules"],
                            [[name, value, tooth["modules"][name]]
                             for name, value in tooth["mm"].items()]))
    for principle, sol in report.get("solve", {}).items():
        parts.append(f"<h2>Conjugate existent domains: {html.escape(principle)} principle</h2>")
        rows = [[d["name"], s["segment"], *(s["s_mm"] or [None, None]),
                 *(s["phi1_deg"] or [None, None]), s["points"]]
                for d in sol["domains"] for s in d["segments"]]
        parts.append(_table(["domain", "segment", "s from (mm)", "s to (mm)",
                             "phi1 from (deg)", "phi1 to (deg)", "points"], rows))
    meshing = report.get("meshing")
    if meshing:
        parts.append("<h2>Fitted CS flank (active CTP points)</h2>")
        rows = []
        for principle, flank in meshing["cs_flanks"].items():
            for arc in ("concave", "convex"):
                a = flank[arc]
                rows.append([f"{principle} {arc}", *a["center_mm"], a["radius_mm"], a["rms_um"],
                             a["max_um"], a["points"]])
        parts.append(_table(["arc", "centre x (mm)", "centre y (mm)", "radius (mm)", "rms (um)",
                             "max (um)", "points"], rows))
        parts.append("<h2>CTP pieces against the swept region</h2>")
        spans = "; ".join(f"{html.escape(p)}: r = {s['tip_radius_mm']:.4f} to "
                          + (f"{s['root_radius_mm']:.4f} mm" if s["root_radius_mm"] else "no limit")
                          for p, s in meshing["cs_tooth_span_mm"].items())
        parts.append(f"<p>Judged at the points within the CS tooth's radial span ({spans}); "
                     "depth: the distance to the swept boundary, &gt; 0 inside.</p>")
        parts.append(_table(["principle", "domain", "segment", "status", "max depth (um)",
                             "undercut share", "points in span"],
                            [[p["principle"], p["domain"], p["segment"], p["status"],
                              p["max_depth_um"], p["undercut_fraction"], p["points_in_span"]]
                             for p in meshing["ctp_pieces"]]))
        parts.append("<h2>Backlash of every tooth in mesh (um)</h2>")
        keys = ["exact_on_exact_um", "approximate_on_approximate_um", "approximate_on_exact_um",
                "exact_on_approximate_um"]
        parts.append(_table(["tooth", "phi (deg)", "CS exact / exact kin.",
                             "CS approx. / approx. kin.", "CS approx. / exact kin.",
                             "CS exact / approx. kin."],
                            [[r["tooth"], r["phi_deg"], *(r[k] for k in keys)]
                             for r in meshing["backlash"]]))
    parts.extend(_interference_section(report.get("interference")))
    parts.extend(_parts_section(report.get("parts")))
    if files:
        parts.append("<h2>Files</h2><ul>")
        parts.extend(f'<li><a href="{html.escape(link)}">{html.escape(link)}</a>: '
                     f"{html.escape(text)}</li>" for link, text in files)
        parts.append("</ul>")
    body = "\n".join(parts)
    return (f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
            f"<title>{html.escape(title)}</title><style>{_STYLE}</style></head>"
            f"<body>\n{body}\n</body></html>\n")
