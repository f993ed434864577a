"""`strainwave init`: the commented template loads as the preset, every key is explained,
commented-out keys hold what they resolve to, and refusals write nothing."""

from __future__ import annotations

import dataclasses
import os
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from strainwave.cad.flank import active_cs_flank
from strainwave.cad.outline import circular_spline_outline
from strainwave.cad.params import FLEXSPLINE_SHAPES
from strainwave.export.cli import main
from strainwave.export.commands import COMMAND_MODULES
from strainwave.export.design import SCHEMA, design_to_mapping, load_design, preset_design
from strainwave.profiles import REFERENCE_GEAR, WAVE_GENERATOR_LAWS

PRESET = preset_design("reference")
_GIVEN = design_to_mapping(PRESET)
#: Keys the preset leaves to a default: the template shows them commented out.
OPEN_KEYS = [(s, k) for s in SCHEMA for k in SCHEMA[s] if k not in _GIVEN[s]]
CHOICES = {"wave_generator.law": WAVE_GENERATOR_LAWS, "flexspline.shape": FLEXSPLINE_SHAPES,
           "check.principle": ("exact", "approximate"), "tooth.unit": ("mm", "module")}
KEY_LINE = re.compile(r"^(# )?(\w+) = (.+)$")


@pytest.fixture(scope="module")
def template(tmp_path_factory) -> Path:
    """The template written by the command line, as a user runs it."""
    folder = tmp_path_factory.mktemp("init")
    done = subprocess.run([sys.executable, "-m", "strainwave.export.cli", "init", "gear.toml"],
                          cwd=folder, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stderr == "" and "gear.toml" in done.stdout
    assert os.listdir(folder) == ["gear.toml"]          # no temporary file left beside it
    return folder / "gear.toml"


@pytest.fixture(scope="module")
def lines_by_key(template) -> dict[tuple[str, str], tuple[str, str, str]]:
    """(section, key) -> (comment line above it, the key line, its value text)."""
    found: dict[tuple[str, str], tuple[str, str, str]] = {}
    section = ""
    lines = template.read_text(encoding="utf-8").splitlines()
    for above, line in zip([""] + lines, lines):
        if line.startswith("["):
            section = line.strip("[]")
            continue
        match = KEY_LINE.match(line)
        if match and section in SCHEMA and match[2] in SCHEMA[section]:
            assert (section, match[2]) not in found, f"{section}.{match[2]} twice"
            found[(section, match[2])] = (above, line, match[3])
    return found


def test_init_is_a_command():
    assert "init" in COMMAND_MODULES


def test_template_loads_as_exactly_the_preset(template):
    """The preset, named after the file (so that it builds into out/gear/)."""
    assert load_design(template) == dataclasses.replace(PRESET, name="gear")
    assert dataclasses.replace(load_design(template), name="reference") \
        == load_design(preset="reference")


def test_set_values_go_into_the_template(tmp_path, capsys):
    code, _, err = _run(capsys, str(tmp_path / "g.toml"), "--set", "gear.module=0.32",
                        "--set", "wave_generator.law=cosine", "--set", "name=mine")
    assert (code, err) == (0, "")
    design = load_design(tmp_path / "g.toml")
    assert design.gear.module == 0.32 and design.gear.wave_generator.law == "cosine"
    assert design.name == "mine"
    code, _, err = _run(capsys, str(tmp_path / "h.toml"), "--set", "gear.colour=red")
    assert code == 2 and "gear.colour" in err and not (tmp_path / "h.toml").exists()


def test_every_section_and_key_appears_once_in_schema_order(template, lines_by_key):
    text = template.read_text(encoding="utf-8")
    headers = re.findall(r"^\[(\w+)\]$", text, flags=re.M)
    assert headers == list(SCHEMA)
    assert list(lines_by_key) == [(s, k) for s in SCHEMA for k in SCHEMA[s]]
    assert re.search(r'^name = "gear"$', text, flags=re.M)


@pytest.mark.parametrize(("section", "key"), [(s, k) for s in SCHEMA for k in SCHEMA[s]],
                         ids=[f"{s}.{k}" for s in SCHEMA for k in SCHEMA[s]])
def test_every_key_has_a_comment_with_its_unit_and_what_is_allowed(lines_by_key, section, key):
    above, _, _ = lines_by_key[(section, key)]
    assert above.startswith("# ") and not KEY_LINE.match(above), above
    kind, unit = SCHEMA[section][key]
    if section == "tooth" and unit == "mm":
        # The preset's tooth is in modules: the comment says so, and the value in mm.
        assert re.search(r"\(x gear\.module = [\d.]+ mm", above), above
    elif unit:
        assert f"({unit}" in above, above
    if kind == "count":
        assert "whole number" in above, above
    if kind == "choice":
        assert all(f'"{option}"' in above for option in CHOICES[f"{section}.{key}"]), above
    if kind in ("length", "angle", "ratio"):
        assert re.search(r"[<>]|\bto\b|below|above|beyond|must", above), above


def test_given_keys_are_live_and_open_keys_commented_out(lines_by_key):
    for (section, key), (_, line, _) in lines_by_key.items():
        assert line.startswith("# ") == ((section, key) in OPEN_KEYS), line


@pytest.fixture(scope="module")
def flank():
    return active_cs_flank(REFERENCE_GEAR).flank


def _resolved(design, flank):
    """Every number the open keys resolve to, for comparing two designs."""
    fs = design.flexspline.resolve(design.gear)
    cs = design.circular_spline.resolve(design.gear, fs)
    outline = circular_spline_outline(design.gear, flank, cs)
    t = design.gear.tooth
    return {**dataclasses.asdict(fs), **{f"cs_{k}": v for k, v in dataclasses.asdict(cs).items()
                                         if k != "tip_radius"},
            "cs_tip_radius": outline.tip_radius, "concave_center": t.concave_center,
            "tangent_length": t.derived_tangent_length}


def test_commented_values_are_what_the_keys_resolve_to(lines_by_key, flank):
    resolved = _resolved(PRESET, flank)
    for section, key in OPEN_KEYS:
        value = tomllib.loads(f"v = {lines_by_key[(section, key)][2]}")["v"]
        if section == "tooth":
            # The preset's tooth is in modules (tooth.unit = "module").
            shift, offset = (PRESET.gear.tooth.derived_concave_shift,
                             PRESET.gear.tooth.derived_concave_offset)
            expected = (shift if key == "concave_shift" else offset) / PRESET.gear.module
        elif section == "flexspline":
            expected = resolved[key]
        else:
            expected = resolved[f"cs_{key}"]
        assert value == pytest.approx(expected, rel=1e-11, abs=1e-12), (section, key)


def _uncomment(text: str, section: str, keys: list[str]) -> str:
    """``text`` with ``# key = value`` made live for ``keys`` in ``[section]`` only."""
    out, current = [], ""
    for line in text.splitlines():
        if line.startswith("["):
            current = line.strip("[]")
        match = KEY_LINE.match(line)
        if match and match[1] and current == section and match[2] in keys:
            line = line[2:]
        out.append(line)
    return "\n".join(out) + "\n"


_UNCOMMENT = ([("tooth", ["concave_shift", "concave_offset"])]
              + [(s, [k]) for s, k in OPEN_KEYS if s != "tooth"])


@pytest.mark.parametrize(("section", "keys"), _UNCOMMENT,
                         ids=[f"{s}.{'+'.join(k)}" for s, k in _UNCOMMENT])
def test_uncommenting_a_key_fixes_it_and_still_loads(template, tmp_path, flank, section, keys):
    path = tmp_path / "fixed.toml"
    path.write_text(_uncomment(template.read_text(encoding="utf-8"), section, keys),
                    encoding="utf-8")
    design = load_design(path)
    part = design.gear.tooth if section == "tooth" else getattr(design, section)
    assert all(getattr(part, key) is not None for key in keys)
    fixed, default = _resolved(design, flank), _resolved(PRESET, flank)
    for name, value in default.items():
        if isinstance(value, str):          # flexspline.shape: approx takes numbers only
            assert fixed[name] == value, name
        else:
            assert fixed[name] == pytest.approx(value, rel=1e-11, abs=1e-12), name


def test_the_concave_centre_pair_goes_together(template, tmp_path):
    """Only one of X_f, l_f uncommented is refused, naming it (the template's comment says to
    give both)."""
    path = tmp_path / "half.toml"
    path.write_text(_uncomment(template.read_text(encoding="utf-8"), "tooth",
                               ["concave_shift"]), encoding="utf-8")
    with pytest.raises(ValueError, match=r"^tooth\.concave_shift = .*tooth\.concave_offset"):
        load_design(path)


# --------------------------------------------------------------------------------------------
# Writing and refusing


def _run(capsys, *args: str) -> tuple[int, str, str]:
    code = main(["init", *args])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def _snapshot(folder: Path) -> dict[str, bytes | None]:
    return {str(p.relative_to(folder)): (p.read_bytes() if p.is_file() else None)
            for p in sorted(folder.rglob("*"))}


def _refused(code: int, out: str, err: str, says: str) -> None:
    assert code == 2 and out == ""
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("strainwave: error: "), err
    assert says in lines[0], lines[0]


@pytest.mark.parametrize(("target", "says"), [
    ("gear.txt", "must end in .toml"),
    ("gear", "must end in .toml"),
    ("gear.toml.bak", "must end in .toml"),
    ("gear.TOML", "must end in .toml"),
    ("missing/gear.toml", "does not exist"),
    ("a_file/gear.toml", "is not a folder"),
    ("old.toml", "exists already; give --force"),
    ("folder.toml", "is a folder"),
    ("dangling.toml", "exists already"),
], ids=["suffix-txt", "no-suffix", "suffix-bak", "suffix-upper-case", "missing-folder",
        "folder-is-a-file", "exists", "is-a-folder", "dangling-link"])
def test_refusals_write_nothing(tmp_path, monkeypatch, capsys, target, says):
    (tmp_path / "a_file").write_text("not a folder")
    (tmp_path / "old.toml").write_text("# my own design\n")
    (tmp_path / "folder.toml").mkdir()
    (tmp_path / "dangling.toml").symlink_to(tmp_path / "nowhere")
    before = _snapshot(tmp_path)
    monkeypatch.chdir(tmp_path)
    _refused(*_run(capsys, target), says)
    assert _snapshot(tmp_path) == before


def test_a_folder_is_refused_even_with_force(tmp_path, capsys):
    (tmp_path / "g.toml").mkdir()
    _refused(*_run(capsys, str(tmp_path / "g.toml"), "--force"), "is a folder")


def test_an_unwritable_folder_is_refused(tmp_path, monkeypatch, capsys):
    # root may write anywhere, so the permission test asks os.access the way init does.
    real_access = os.access
    monkeypatch.setattr(os, "access", lambda path, mode, **kw: False if Path(path) == tmp_path
                        else real_access(path, mode, **kw))
    _refused(*_run(capsys, str(tmp_path / "g.toml")), "is not writable")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_a_read_only_folder_is_refused(tmp_path, capsys):
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o555)
    try:
        _refused(*_run(capsys, str(folder / "g.toml")), "is not writable")
        assert list(folder.iterdir()) == []
    finally:
        folder.chmod(0o755)


def test_an_unknown_preset_is_refused(tmp_path, capsys):
    _refused(*_run(capsys, str(tmp_path / "g.toml"), "--preset", "bogus"), "'bogus'")
    assert list(tmp_path.iterdir()) == []


def test_force_replaces_atomically_with_a_temporary_file_beside_it(tmp_path, monkeypatch,
                                                                    capsys):
    target = tmp_path / "g.toml"
    target.write_text("# old\n")
    renames = []
    real_replace = os.replace

    def replace(src, dst):
        renames.append((Path(src), Path(dst)))
        return real_replace(src, dst)

    monkeypatch.setattr(os, "replace", replace)
    code, out, err = _run(capsys, str(target), "--force", "--preset", "reference")
    assert (code, err) == (0, "") and str(target) in out
    (src, dst), = renames
    assert dst == target and src.parent == tmp_path and src.name.startswith(".g.toml.partial-")
    assert load_design(target) == dataclasses.replace(PRESET, name="g")
    assert os.listdir(tmp_path) == ["g.toml"]
    umask = os.umask(0)
    os.umask(umask)
    assert target.stat().st_mode & 0o777 == 0o666 & ~umask


def test_a_failed_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path, monkeypatch,
                                                                   capsys):
    target = tmp_path / "g.toml"
    target.write_text("# old\n")

    def disk_full(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", disk_full)
    _refused(*_run(capsys, str(target), "--force"), "No space left on device")
    assert target.read_text() == "# old\n" and os.listdir(tmp_path) == ["g.toml"]


def test_refusal_from_the_command_line_is_one_line(tmp_path):
    (tmp_path / "g.toml").write_text("# mine\n")
    done = subprocess.run([sys.executable, "-m", "strainwave.export.cli", "init", "g.toml"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr.splitlines() == [
        "strainwave: error: 'g.toml': exists already; give --force to replace it"]
    assert (tmp_path / "g.toml").read_text() == "# mine\n"
