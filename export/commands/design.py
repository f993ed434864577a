"""``strainwave design``: a DCA tooth and a deformation coefficient that work for the gear.

Keeps the gear keys of the design (module, tooth counts, wave-generator law), its part keys
and its check, searches the [tooth] keys and ``wave_generator.deformation_coefficient``
(:mod:`strainwave.profiles.synthesis`) and writes NEW.toml, a complete commented design file
that ``strainwave build`` accepts, atomically (:mod:`strainwave.export.design_file_output`).
Exit codes: 0 written; 3 the search completed but no tooth met the criteria (one line says
which criterion failed and the best figures; nothing is written); 2 bad input (nothing
written); 130 interrupted.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from .common import EXIT_CHECK_FAILED, EXIT_OK, InputError, add_design_arguments, read_design

NAME = "design"
HELP = "choose a DCA tooth and deformation coefficient that work for the gear"
DESCRIPTION = ("Keep the gear (module, tooth counts, wave generator, parts, check) and search "
               "the FS tooth (radii, offsets, pressure angle, tangent length, depth split) and "
               "the deformation coefficient for dual conjugation, no interference, non-negative "
               "backlash and accepted proportions; write NEW.toml. Exit 3 when no tooth meets "
               "the criteria.")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_design_arguments(parser)
    parser.add_argument("--output", type=Path, required=True, metavar="NEW.toml",
                        help="the design file to write")
    parser.add_argument("--json", action="store_true",
                        help="print the chosen values, the objective and every criterion as "
                             "one JSON object")
    parser.add_argument("--force", action="store_true", help="replace an existing NEW.toml")
    parser.add_argument("--evaluations", type=int, default=1500, metavar="N",
                        help="teeth the search judges at most (default 1500, about 0.06 s "
                             "each; it stops sooner once a tooth meets the criteria and stops "
                             "improving)")
    parser.add_argument("--keep-flank-offset", action="store_true",
                        help="keep circular_spline.flank_offset as the design gives it (by "
                             "default the search may add a backlash allowance of up to "
                             "0.005 modules where the CS flank would interfere)")


class _SearchProgress:
    """A line on stderr every 10 to 50 teeth judged: how many, the best so far."""

    def __init__(self, total: int) -> None:
        self.total, self.every = total, max(10, min(50, total // 10))
        self.started = time.perf_counter()

    def __call__(self, done: int, best: float, figures) -> None:
        if done % self.every and done != self.total:
            return
        seconds = time.perf_counter() - self.started
        state = "no tooth meets the criteria yet"
        if figures is not None and figures.complete:
            state = (f"best: backlash {figures.backlash_min_um:.3f} to "
                     f"{figures.backlash_max_um:.3f} um, {figures.teeth_in_mesh} teeth in mesh")
        print(f"strainwave design [{seconds:5.1f} s] {done}/{self.total} teeth judged; {state}",
              file=sys.stderr, flush=True)


def run(args: argparse.Namespace) -> int:
    from strainwave.profiles.synthesis import synthesize

    from ..design_file_output import design_file_problem, write_design_file
    from ..design_synthesis import (design_file_header, designed, failure_line,
                                    synthesis_options, synthesis_to_dict)
    from ..design_template import render_template, resolved_defaults

    problem = design_file_problem(args.output, args.force, "--output")
    if problem:
        raise InputError(problem)
    if args.evaluations < 1:
        raise InputError(f"--evaluations {args.evaluations}: must be a whole number >= 1")
    design = read_design(args)
    options = synthesis_options(design, args.evaluations, not args.keep_flank_offset)
    print(f"strainwave design: searching a tooth for m = {design.gear.module:g} mm, z1 = "
          f"{design.gear.flexspline_teeth}, z2 = {design.gear.circular_spline_teeth}, "
          f"{design.gear.wave_generator.law} wave generator (at most {args.evaluations} teeth)",
          file=sys.stderr, flush=True)
    result = synthesize(design.gear, options, _SearchProgress(args.evaluations))
    print(f"strainwave design [{result.seconds:5.1f} s] done: {result.evaluations} teeth "
          f"judged ({result.restarts} restarts), the best verified with the build's sampling: "
          f"{'every criterion met' if result.success else 'not every criterion met'}",
          file=sys.stderr, flush=True)
    if not result.success:
        if args.json:
            print(json.dumps(synthesis_to_dict(result, None, None), indent=1, allow_nan=False))
        print(f"strainwave: design: {failure_line(result)}", file=sys.stderr)
        return EXIT_CHECK_FAILED
    named = any(text.strip().startswith("name=") or text.strip().startswith("name =")
                for text in args.overrides)
    new = designed(design, result, design.name if named else args.output.stem)
    source = (f"{str(args.design)!r}" if args.design is not None
              else f'the preset "{args.preset or "reference"}"')
    text = render_template(new, args.preset or "reference", resolved_defaults(new),
                           header=design_file_header(result, source))
    try:
        write_design_file(args.output, text, new)
    except OSError as err:
        raise InputError(f"cannot write {str(args.output)!r}: {err.strerror or err}") from None
    if args.json:
        print(json.dumps(synthesis_to_dict(result, new, str(args.output)), indent=1,
                         allow_nan=False))
    else:
        f = result.figures
        print(f"wrote {args.output}: deformation_coefficient "
              f"{result.gear.wave_generator.deformation_coefficient:.5f}, backlash "
              f"{f.backlash_min_um:.3f} to {f.backlash_max_um:.3f} um over {f.teeth_in_mesh} "
              f"teeth in mesh, interference depth {f.interference_um:.3f} um, "
              f"{result.evaluations} teeth judged in {result.seconds:.1f} s; then: "
              f"strainwave build {args.output}")
    return EXIT_OK
