"""Robustness of ``strainwave build`` over the design space, driven as a user drives it.

Every design is written as a TOML file and built by the real command in its own process
(``strainwave build DESIGN.toml --out DIR --set check.angles=N``, killed after 300 s so that a
hang fails the example). Each design must either

* build (exit 0): every file of :data:`~strainwave.export.pipeline.FILE_DESCRIPTIONS` is there
  and not empty; report.json parses, its interference section has one entry per sampled WG
  angle and a boolean verdict, its parts are valid solids; both STL files are watertight and
  hold the B-rep volume to 0.2 %; both STEP files read back (build123d) as one valid solid with
  the B-rep volume to 1e-6; report.html embeds the 6 plots; or
* be refused (exit 2): stderr is one line ``strainwave: error: ...`` naming a design key or
  the design file, and neither DIR nor a staging folder beside it is left.

Any other exit code, a traceback or a timeout is a failure.

The design space is that of test_robustness_profiles.py (z1 100-400 with z2 - z1 = 2, module
0.2-1.0, deformation coefficient 0.8-1.2, both WG laws, the reference DCA tooth scaled to the
module and varied around it). Only about 2 % of it builds (300 uniform draws): the reference-like tooth is dual
conjugate in a narrow band of the deformation coefficient that moves with z1 (kappa 1.0 at
z1 = 160, 0.98-0.99 at 200, 0.95-0.98 at 400). So half of the examples come from a band near
the reference tooth (spreads of 2 %, kappa 0.95-1.03) where some 15 % build, so that the
sweep exercises the CAD stages too, not only the refusals.

The interference check samples fewer WG angles than the default 720 to keep the time down:
36 in the seeded sweep, 180 in the long one. The builds are marked slow (20-70 s each);
the refusals run by default. Run with ``-s`` to see the tallies (built,
refused, failed) and the refusal messages grouped by kind.
"""

from __future__ import annotations

import collections
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import pytest
from hypothesis import HealthCheck, Phase, assume, given, seed, settings
from hypothesis import strategies as st

from strainwave.export.commands.common import design_error
from strainwave.export.design import SCHEMA_KEYS, preset_design
from strainwave.export.pipeline import FILE_DESCRIPTIONS
from strainwave.profiles import REFERENCE_GEAR, ConjugationError, DesignError

REF = REFERENCE_GEAR.tooth
TIMEOUT_S = 300
#: The tooth lengths (mm), scaled with the module from the reference tooth.
_LENGTH_KEYS = ("addendum", "whole_depth", "root_distance", "convex_radius", "convex_shift",
                "convex_offset", "concave_radius", "tangent_length")
#: report.html must embed ced, ctp, trajectory, backlash, clearance and parts.
_EMBEDDED_IMAGES = 6
_IMG = re.compile(r'<img\b[^>]*\bsrc="data:image/png;base64,')


def _strainwave() -> str:
    """The console script a user runs (the one installed beside this interpreter)."""
    beside = Path(sys.executable).with_name("strainwave")
    found = str(beside) if beside.exists() else shutil.which("strainwave")
    assert found, "the strainwave console script is not installed"
    return found


@dataclass(frozen=True)
class Candidate:
    """One design in the units of a design file (mm, degrees)."""

    z1: int
    module: float
    tooth: dict[str, float]
    kappa: float
    law: str

    def toml(self) -> str:
        # repr() of a float is valid TOML and round-trips exactly.
        lines = ['name = "sweep"', "", "[gear]", f"module = {self.module!r}",
                 f"flexspline_teeth = {self.z1}", f"circular_spline_teeth = {self.z1 + 2}",
                 "", "[tooth]"]
        lines += [f"{key} = {value!r}" for key, value in self.tooth.items()]
        lines += ["", "[wave_generator]", f"deformation_coefficient = {self.kappa!r}",
                  f'law = "{self.law}"']
        return "\n".join(lines) + "\n"

    def values(self) -> str:
        """Every value on one line, exactly (to rebuild the design from the report)."""
        tooth = ", ".join(f"{key}={value!r}" for key, value in self.tooth.items())
        return (f"z1={self.z1}, z2={self.z1 + 2}, module={self.module!r}, "
                f"kappa={self.kappa!r}, law={self.law}, {tooth}")

    def short(self) -> str:
        return (f"z1={self.z1} m={self.module:.4g} kappa={self.kappa:.4g} {self.law} "
                f"alpha={self.tooth['pressure_angle_deg']:.4g}deg")


def reference_like(module: float, z1: int, kappa: float, law: str = "ellipse") -> Candidate:
    """The reference tooth scaled to ``module`` (geometrically similar at z1 = 160)."""
    k = module / REF.module
    tooth = {key: getattr(REF, key) * k for key in _LENGTH_KEYS}
    tooth["pressure_angle_deg"] = math.degrees(REF.pressure_angle)
    return Candidate(z1, module, tooth, kappa, law)


def _candidates(spreads: dict[str, float], pressure_angle_deg: tuple[float, float],
                kappa: tuple[float, float]):
    @st.composite
    def draw_candidate(draw):
        z1 = draw(st.integers(50, 200)) * 2
        module = draw(st.floats(0.2, 1.0))
        k = module / REF.module
        tooth = {key: getattr(REF, key) * k * draw(st.floats(1 - s, 1 + s))
                 for key, s in spreads.items()}
        tooth["pressure_angle_deg"] = draw(st.floats(*pressure_angle_deg))
        return Candidate(z1, module, tooth, draw(st.floats(*kappa)),
                         draw(st.sampled_from(["ellipse", "cosine"])))
    return draw_candidate()


#: The whole space, with the spreads of test_robustness_profiles.py.
whole_space = _candidates({"addendum": 0.1, "whole_depth": 0.05, "root_distance": 0.1,
                           "convex_radius": 0.15, "convex_shift": 0.2, "convex_offset": 0.05,
                           "concave_radius": 0.15, "tangent_length": 0.6},
                          (6.0, 18.0), (0.8, 1.2))
#: Near the reference tooth, where a fair share of designs is dual conjugate.
near_reference = _candidates({key: 0.02 for key in _LENGTH_KEYS}, (11.5, 12.5), (0.95, 1.03))
design_space = st.one_of(whole_space, near_reference)


@dataclass
class Outcome:
    kind: str                       # "built" or "refused"
    seconds: float
    message: str = ""               # the refusal line, without "strainwave: error: "
    interference: bool | None = None
    min_clearance_um: float | None = None
    failed_checks: list[str] = field(default_factory=list)


def run_build(candidate: Candidate, workdir: Path, angles: int) -> Outcome:
    """Build ``candidate`` with the real command in ``workdir``; assert the property.

    Raises AssertionError (with the design in the message) when the property does not hold.
    """
    workdir.mkdir(parents=True)
    design_file, out = workdir / "design.toml", workdir / "out"
    design_file.write_text(candidate.toml(), encoding="utf-8")
    command = [_strainwave(), "build", str(design_file), "--out", str(out),
               "--set", f"check.angles={angles}"]
    start = time.perf_counter()
    # Its own session, so that a hung build and anything it started can be killed together.
    process = subprocess.Popen(command, cwd=workdir, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        stdout, stderr = process.communicate(timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        process.communicate()
        raise AssertionError(f"hang: no exit within {TIMEOUT_S} s") from None
    seconds = time.perf_counter() - start
    assert "Traceback" not in stderr, f"traceback (exit {process.returncode}):\n{stderr}"
    assert process.returncode in (0, 2, 3), \
        f"exit code {process.returncode}\nstderr tail:\n{stderr[-3000:]}"
    if process.returncode == 2:
        return _check_refusal(stderr, design_file, workdir, seconds)
    outcome = _check_build(out, angles, seconds)
    # 3: built, every file written, and a check failed; 0: every check passed.
    assert (process.returncode == 3) == bool(outcome.failed_checks), \
        f"exit code {process.returncode} with failed checks {outcome.failed_checks}"
    return outcome


class LateRefusal(AssertionError):
    """Exit 2 with the error line after progress lines: refused once work had started."""


def _check_refusal(stderr: str, design_file: Path, workdir: Path, seconds: float) -> Outcome:
    lines = stderr.splitlines()
    if len(lines) > 1 and lines[-1].startswith("strainwave: error: "):
        raise LateRefusal(f"refused after work started ({len(lines) - 1} progress lines "
                          f"before the error):\n{stderr[-3000:]}")
    assert len(lines) == 1 and lines[0].startswith("strainwave: error: "), \
        f"a refusal must be one error line on stderr, got {len(lines)} lines:\n{stderr[-3000:]}"
    message = lines[0].removeprefix("strainwave: error: ")
    assert any(key in message for key in SCHEMA_KEYS) or str(design_file) in message, \
        f"the refusal names no design key and not the design file: {message}"
    # Nothing written: no DIR, no staging folder (".out.partial-*") beside it.
    assert sorted(p.name for p in workdir.iterdir()) == ["design.toml"], \
        f"a refused build left {sorted(p.name for p in workdir.iterdir())}"
    return Outcome("refused", seconds, message=message)


def test_the_refusal_check_can_fail(tmp_path):
    """Negative control of _check_refusal: a refusal that names no design key fails it.
    design_error once appended gear.module to every refusal, so it could not fail; now it
    names keys only for a refusal that they decide (a conjugation failure)."""
    design_file = tmp_path / "design.toml"
    design_file.write_text("", encoding="utf-8")
    reference = preset_design("reference")
    unkeyed = design_error(reference, "built", DesignError("the toothed section does not close "
                                                           "into one wire"))
    with pytest.raises(AssertionError, match="names no design key"):
        _check_refusal(f"strainwave: error: {unkeyed}\n", design_file, tmp_path, 0.0)
    keyed = design_error(reference, "built", ConjugationError("the CED-2 convex CTP piece has 0 "
                                                              "points"))
    assert _check_refusal(f"strainwave: error: {keyed}\n", design_file, tmp_path,
                          0.0).kind == "refused"


def _check_build(out: Path, angles: int, seconds: float) -> Outcome:
    import trimesh
    from build123d import import_step

    for name in FILE_DESCRIPTIONS:
        path = out / name
        assert path.is_file() and path.stat().st_size > 0, f"{name} is missing or empty"
    assert not [p.name for p in out.parent.iterdir() if ".partial-" in p.name], \
        "a staging folder was left beside the output"
    report = json.loads((out / "report.json").read_text(encoding="utf-8"))
    interference = report["interference"]
    assert len(interference["angles_deg"]) == angles
    assert len(interference["min_clearance_um"]) == angles
    assert isinstance(interference["interference"], bool)
    for name, part in report["parts"].items():
        assert part["valid_solid"] is True, f"{name}: the B-rep is not a valid solid"
        volume = part["volume_mm3"]
        assert volume > 0
        mesh = trimesh.load_mesh(out / f"{name}.stl")
        assert mesh.is_watertight, f"{name}.stl is not watertight"
        assert mesh.volume == pytest.approx(volume, rel=2e-3), f"{name}.stl volume"
        shape = import_step(out / f"{name}.step")
        solids = shape.solids()
        assert len(solids) == 1 and solids[0].is_valid, \
            f"{name}.step: {len(solids)} solids, valid: {[s.is_valid for s in solids]}"
        assert solids[0].volume == pytest.approx(volume, rel=1e-6), f"{name}.step volume"
    html = (out / "report.html").read_text(encoding="utf-8")
    assert len(_IMG.findall(html)) == _EMBEDDED_IMAGES, "report.html: embedded images"
    failed = [c["name"] for c in report["checks"] if not c["passed"]]
    return Outcome("built", seconds, interference=interference["interference"],
                   min_clearance_um=min(interference["min_clearance_um"]),
                   failed_checks=failed)


def refusal_kind(message: str) -> str:
    """The kind of a refusal: its first clauses, without the design name, the values and the
    hint, so that refusals for the same reason fall together."""
    text = re.sub(r"^design '[^']*' cannot be \w+: ", "", message)
    text = re.sub(r"\s*\(conjugation is set by .*$", "", text)    # the same hint on all
    keyed = re.match(r"([a-z_]+\.[a-z_]+) = [^:]*: (.*)", text)
    if keyed:                               # "key = value: requirement" -> "key: requirement"
        text = f"{keyed.group(1)}: {keyed.group(2)}"
    text = re.sub(r"\s*\([^()]*\)", "", text)       # figures in brackets
    text = ": ".join(text.split(": ")[:2])
    # Numbers, but not those in names such as CED-2.
    return re.sub(r"(?<![\w.-])[-+]?\d[\d.]*(e[-+]?\d+)?", "#", text)


@dataclass
class Tally:
    """What a sweep found; printed at the end (pytest -s)."""

    title: str
    outcomes: list[tuple[Candidate, Outcome]] = field(default_factory=list)
    failures: list[tuple[Candidate, str]] = field(default_factory=list)

    def report(self, seconds: float) -> str:
        built = [(c, o) for c, o in self.outcomes if o.kind == "built"]
        refused = [(c, o) for c, o in self.outcomes if o.kind == "refused"]
        lines = [f"\n{self.title}: {len(built)} built, {len(refused)} refused, "
                 f"{len(self.failures)} failed, {seconds:.0f} s"]
        for c, o in built:
            verdict = (f"{'INTERFERENCE' if o.interference else 'no interference'} "
                       f"(smallest clearance {o.min_clearance_um:.3f} um)")
            extra = f"; failed checks: {o.failed_checks}" if o.failed_checks else ""
            lines.append(f"  built in {o.seconds:5.1f} s: {c.short()}: {verdict}{extra}")
            if o.interference:
                lines.append(f"    {c.values()}")
        kinds = collections.Counter(refusal_kind(o.message) for _, o in refused)
        for kind, count in kinds.most_common():
            lines.append(f"  refused x{count}: {kind}")
        for c, why in self.failures:
            lines.append(f"  FAILED: {c.short()}: {why.splitlines()[0]}")
        return "\n".join(lines)


def sweep(title: str, root: Path, angles: int, examples: int, seed_value: int) -> Tally:
    """Build ``examples`` designs drawn from the space; every failure is kept, not raised,
    so that one bad design does not hide the others and hypothesis does not shrink by
    rebuilding (half a minute a build)."""
    tally = Tally(title)
    seen: set[tuple] = set()

    @seed(seed_value)
    @settings(max_examples=examples, deadline=None, database=None,
              phases=[Phase.explicit, Phase.generate],
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
    @given(design_space)
    def one(candidate):
        # Hypothesis mutates the examples it has made, which gives near-copies (same teeth,
        # module and kappa to 3 digits); a copy would cost a build and teach nothing.
        key = (candidate.z1, candidate.law, round(candidate.module, 3),
               round(candidate.kappa, 3))
        assume(key not in seen)
        seen.add(key)
        workdir = root / f"design-{len(tally.outcomes) + len(tally.failures):03d}"
        try:
            outcome = run_build(candidate, workdir, angles)
        except AssertionError as err:
            tally.failures.append((candidate, f"{err}\n--- {workdir}/design.toml ---\n"
                                              f"{candidate.toml()}"))
            return                              # kept for inspection
        tally.outcomes.append((candidate, outcome))
        shutil.rmtree(workdir)                  # tens of MB a build

    # build123d raises the recursion limit on import; inside an example hypothesis takes
    # that for the test's doing and warns (an error here), so import it before.
    import build123d  # noqa: F401
    import trimesh  # noqa: F401

    start = time.perf_counter()
    one()
    print(tally.report(time.perf_counter() - start))
    return tally


def _assert_no_failures(tally: Tally) -> None:
    assert not tally.failures, "\n\n".join(why for _, why in tally.failures)


@pytest.mark.slow
def test_small_seeded_sweep(tmp_path):
    tally = sweep("seeded sweep (36 WG angles)", tmp_path, angles=36, examples=3,
                  seed_value=20261215)
    _assert_no_failures(tally)


@pytest.mark.slow
def test_long_sweep(tmp_path):
    # This seed draws SLIVER_OVERLAP (below), which once failed in assembly.step.
    tally = sweep("long sweep (180 WG angles)", tmp_path, angles=180, examples=64,
                  seed_value=6)
    _assert_no_failures(tally)


@pytest.mark.slow
def test_reference_tooth_at_module_05_z1_200_builds(tmp_path):
    # At z1 = 200 the reference tooth is dual conjugate for kappa 0.98-0.99 only (see the
    # refusal below); 0.985 sits inside that band.
    design = reference_like(0.5, 200, kappa=0.985)
    outcome = run_build(design, tmp_path / "build", angles=36)
    print(f"\n{design.short()}: built in {outcome.seconds:.1f} s, interference "
          f"{outcome.interference}, failed checks {outcome.failed_checks}")
    assert outcome.kind == "built"
    assert outcome.interference is False


@pytest.mark.parametrize("design, named", [
    # Geometrically the reference gear, but the deformation too large: no dual conjugation.
    (reference_like(REF.module, 160, kappa=1.2), "wave_generator.deformation_coefficient = 1.2"),
    # The reference tooth at z1 = 200 with kappa = 1: just outside its band (0.98-0.99).
    (reference_like(0.5, 200, kappa=1.0), "gear.flexspline_teeth = 200"),
], ids=["kappa-1.2", "module-0.5-z1-200-kappa-1"])
def test_refused_with_a_clear_error(tmp_path, design, named):
    outcome = run_build(design, tmp_path / "build", angles=36)
    assert outcome.kind == "refused"
    assert named in outcome.message
    assert "cannot be built: the CED-2 convex CTP piece has 0 points" in outcome.message


#: Found by the long sweep: the exact principle's flank fits, the approximate principle's
#: does not (its fitted arcs overlap). The refusal used to come out of the meshing analysis
#: after the build had started (progress lines before the error); fixed in 975b0a4.
LATE_REFUSAL = Candidate(
    z1=288, module=0.3333333333333333,
    tooth={"addendum": 0.19257417040349875, "whole_depth": 0.5091812598425197,
           "root_distance": 0.4100664877154049, "convex_radius": 0.6374017935144973,
           "convex_shift": 0.09905444703349084, "convex_offset": 0.45449341773474,
           "concave_radius": 0.655943553803976, "tangent_length": 0.04244668169350539,
           "pressure_angle_deg": 8.051917351151431},
    kappa=1.0632419707920544, law="cosine")


def test_refusal_of_an_unfittable_approximate_flank_comes_before_any_work(tmp_path):
    outcome = run_build(LATE_REFUSAL, tmp_path / "build", angles=36)
    assert outcome.kind == "refused"
    assert "approximate principle" in outcome.message
    assert "the fitted CS arcs overlap" in outcome.message


#: Found by the long sweep: the design builds and the check finds interference, but two of
#: the sliver overlaps at the worst WG angle (100 deg, 0.25 mm long, about 1 um thick) are
#: simplified by 0.05 um in cad/assembly.overlap_solids into outlines that OCCT does not take
#: as valid solids (unsimplified they are); that DesignError, raised while writing
#: assembly.step, used to refuse the whole build (now the unsimplified outline is used).
SLIVER_OVERLAP = Candidate(
    z1=368, module=0.99999,
    tooth={"addendum": 0.6102407475535111, "whole_depth": 1.5175509008102486,
           "root_distance": 1.2867450244384984, "convex_radius": 1.8897259844409449,
           "convex_shift": 0.3164242820640857, "convex_offset": 1.3004464316261104,
           "concave_radius": 2.0784628866661747, "tangent_length": 0.16022178618018723,
           "pressure_angle_deg": 11.679120330953019},
    kappa=0.9663990185960679, law="ellipse")


@pytest.mark.slow
def test_a_design_with_sliver_overlaps_builds_with_the_interference_verdict(tmp_path):
    outcome = run_build(SLIVER_OVERLAP, tmp_path / "build", angles=36)
    assert outcome.kind == "built"
    assert outcome.interference is True
