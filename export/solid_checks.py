"""The topology checks of every solid a build writes (report.json, issue 17).

Each solid is held to the rules of :mod:`strainwave.cad.topology`: one shell, no face below
:data:`~strainwave.cad.topology.MIN_FACE_AREA`, one planar end face at each end with the
expected number of wires, no self-intersecting end-face wire. Expected end-face wires: 2 for
the flexspline (teeth or outside, and the bore; the cup's bottom: outside and hub bore), 2
plus one per bolt hole for the circular spline, 2 for the deformed FS ring; an overlap solid
has the same wires at both ends.
"""

from __future__ import annotations

from strainwave.cad.topology import MIN_FACE_AREA, solid_topology, topology_problems

from .report import Check

__all__ = ["topology_check", "build_topology_checks"]

_RULE = (f"one shell, no face under {MIN_FACE_AREA:g} mm^2, one planar end face at each end "
         "with {wires}, no self-intersecting end-face wire")


def topology_check(name: str, solids, end_wires: int | None) -> Check:
    """One check over ``solids`` (one or more): the number of rule violations, 0 allowed."""
    problems = []
    for k, solid in enumerate(solids, 1):
        found = topology_problems(solid_topology(solid), end_wires)
        problems += [f"{k}: {p}" if len(solids) > 1 else p for p in found]
    wires = "the same wires at both ends" if end_wires is None else f"{end_wires} wires"
    return Check(f"{name}: topology ({len(solids)} solid{'s' if len(solids) != 1 else ''})",
                 len(problems), 0, "problems",
                 detail="; ".join(problems[:5]) or _RULE.format(wires=wires))


def build_topology_checks(parts, assembly, bolt_holes: int) -> list[Check]:
    """The checks of a build: both parts (:class:`~strainwave.cad.solids.PartSolid`), the
    deformed FS and the overlap solids of ``assembly``
    (:class:`~strainwave.export.assembly_document.AssemblySolids`)."""
    flexspline, circular_spline = parts
    checks = [topology_check(flexspline.name, [flexspline.solid], 2),
              topology_check(circular_spline.name, [circular_spline.solid], 2 + bolt_holes),
              topology_check("assembly: flexspline_deformed", [assembly.flexspline], 2)]
    if assembly.overlaps:
        checks.append(topology_check("assembly: overlap solids", list(assembly.overlaps), None))
    return checks
